// Cross-representation checks of the group-law suite: So3 against UnitQuat, Se3 against
// Se3Mat, and near-valid inputs. Included by `group_laws.rs`; the macro expands inside each
// width module of `width_suite!` and uses its helpers.

/// The agreement tests of one width, as a child module of the width's suite.
macro_rules! agreement_tests {
    ($w:ident) => {
        mod agreement {
            use super::*;

            // --- cross-representation checks ------------------------------------------------
            /// The curated rotation vectors plus 200 seeded random ones (components in ±4).
            fn many_rotation_vectors() -> Vec<(String, So3Tangent)> {
                use rand::{Rng, SeedableRng};
                let mut rng = rand::rngs::StdRng::seed_from_u64(0x5167_0002);
                let mut out = so3_tangents();
                for k in 0..200 {
                    let w = [0; 3].map(|_| rng.random_range(-4.0..4.0));
                    out.push((format!("random #{k} {w:?}"), So3Tangent(v3(&w))));
                }
                out
            }

            fn neg(q: UnitQuat) -> UnitQuat {
                UnitQuat::from_wxyz_unchecked(-q.w(), -q.x(), -q.y(), -q.z())
            }

            #[test]
            fn so3_and_unit_quat_agree() {
                use rigid_core::$w::EulerZyx;
                let mut ctx = Ctx::default();
                let tv = many_rotation_vectors();
                let margin = 1e-3;
                for (n, t) in &tv {
                    let s = t.0.length() as f64;
                    let (r, q) = (So3::exp(*t), UnitQuat::exp(*t));
                    let (rm, qm) = (d3(r.to_matrix()), d3(q.to_so3().to_matrix()));
                    ctx.check("exp: R(q) = R", rm.dist(&qm), TOL * (1.0 + s), || n.clone());
                    let (lr, lq) = (r.log(), q.log());
                    ctx.check(
                        "log: exp(log R) = exp(log q)",
                        d3(So3::exp(lr).to_matrix()).dist(&d3(So3::exp(lq).to_matrix())),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                    if (lq.0.length() as f64) < PI - margin {
                        ctx.check(
                            "log: same vector (θ < π)",
                            vdist(&f3(lr.0), &f3(lq.0)),
                            TOL * (1.0 + s),
                            || n.clone(),
                        );
                    }
                    ctx.check(
                        "R.to_quat() = q (as rotations)",
                        d3(r.to_quat().to_so3().to_matrix()).dist(&rm),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                    ctx.check(
                        "From<UnitQuat> for So3",
                        d3(So3::from(q).to_matrix()).dist(&qm),
                        0.0,
                        || n.clone(),
                    );
                    for p in points::<So3>() {
                        ctx.check(
                            "act: R p = q p",
                            vdist(&f3(r.act(v3(&p))), &f3(q.act(v3(&p)))),
                            TOL * (1.0 + s + norm(&p)),
                            || n.clone(),
                        );
                        ctx.check(
                            "act: q p = sandwich",
                            vdist(&f3(q.act(v3(&p))), &f3(q.act_sandwich(v3(&p)))),
                            TOL * (1.0 + norm(&p)),
                            || n.clone(),
                        );
                    }
                    // q and −q: one rotation, one matrix, one action, one log, one Euler triple.
                    let nq = neg(q);
                    ctx.check(
                        "−q: same matrix",
                        d3(nq.to_so3().to_matrix()).dist(&qm),
                        4.0 * EPS,
                        || n.clone(),
                    );
                    ctx.check(
                        "−q: same act",
                        vdist(
                            &f3(nq.act(Vec3::new(0.3, -2.0, 0.7))),
                            &f3(q.act(Vec3::new(0.3, -2.0, 0.7))),
                        ),
                        8.0 * EPS,
                        || n.clone(),
                    );
                    ctx.check(
                        "−q: exp(log(−q)) = exp(log q)",
                        d3(So3::exp(nq.log()).to_matrix()).dist(&d3(So3::exp(lq).to_matrix())),
                        TOL,
                        || n.clone(),
                    );
                    ctx.check("−q: angle_to = 0", q.angle_to(nq) as f64, TOL, || {
                        n.clone()
                    });
                    let (e1, l1) = EulerZyx::from_quat(q);
                    let (e2, l2) = EulerZyx::from_quat(nq);
                    ctx.truth("−q: same gimbal flag", l1 == l2, || n.clone());
                    ctx.check(
                        "−q: same Euler angles",
                        vdist(
                            &e1.to_array().map(|x| x as f64),
                            &e2.to_array().map(|x| x as f64),
                        ),
                        TOL,
                        || format!("{n}: {e1:?} vs {e2:?}"),
                    );
                    let (e3, _) = EulerZyx::from_matrix(r);
                    ctx.check(
                        "Euler(R) rebuilds R",
                        d3(e3.to_matrix().to_matrix()).dist(&rm),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                }
                // Compose and ominus agree over pairs (a stride of them).
                for (i, (na, ta)) in tv.iter().enumerate() {
                    for (nb, tb) in tv.iter().skip(i % 7).step_by(7) {
                        let s = (ta.0.length() + tb.0.length()) as f64;
                        let rab = So3::exp(*ta).compose(So3::exp(*tb));
                        let qab = UnitQuat::exp(*ta).compose(UnitQuat::exp(*tb));
                        ctx.check(
                            "compose: R₁R₂ = R(q₁q₂)",
                            d3(rab.to_matrix()).dist(&d3(qab.to_so3().to_matrix())),
                            TOL * (1.0 + s),
                            || format!("{na} · {nb}"),
                        );
                        let rb = So3::exp(*tb).ominus(So3::exp(*ta));
                        let qb = UnitQuat::exp(*tb).ominus(UnitQuat::exp(*ta));
                        ctx.check(
                            "ominus agrees",
                            d3(rb.to_matrix()).dist(&d3(qb.to_so3().to_matrix())),
                            TOL * (1.0 + s),
                            || format!("{na}, {nb}"),
                        );
                    }
                }
                ctx.finish(concat!(stringify!($w), " So3 ↔ UnitQuat"));
            }

            #[test]
            fn se3_and_se3mat_agree() {
                let mut ctx = Ctx::default();
                let mut tw = twists();
                for (k, (n, w)) in many_rotation_vectors().into_iter().enumerate().skip(40) {
                    let v = TRANSLATIONS[k % TRANSLATIONS.len()];
                    tw.push((format!("{n}, v={v:?}"), Twist::new(v3(&v), w.0)));
                }
                let margin = 1e-3;
                for (n, t) in &tw {
                    let s = <Se3 as LieGroup>::tvec(*t)
                        .iter()
                        .map(|x| x.abs())
                        .sum::<f64>();
                    let (g, h) = (Se3::exp(*t), Se3Mat::exp(*t));
                    let (gm, hm) = (d4(g.to_matrix()), d4(h.to_matrix()));
                    ctx.check("exp agrees", gm.dist(&hm), TOL * (1.0 + s), || n.clone());
                    ctx.check(
                        "From<Se3> for Se3Mat",
                        d4(Se3Mat::from(g).to_matrix()).dist(&gm),
                        4.0 * EPS * (1.0 + s),
                        || n.clone(),
                    );
                    ctx.check(
                        "From<Se3Mat> for Se3",
                        d4(Se3::from(h).to_matrix()).dist(&hm),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                    ctx.check(
                        "inverse agrees",
                        d4(g.inverse().to_matrix()).dist(&d4(h.inverse().to_matrix())),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                    ctx.check(
                        "adjoint agrees",
                        d6(g.adjoint()).dist(&d6(h.adjoint())),
                        TOL * (1.0 + s) * (1.0 + s),
                        || n.clone(),
                    );
                    let (lg, lh) = (g.log(), h.log());
                    if (lg.w.length() as f64) < PI - margin {
                        ctx.check(
                            "log agrees (θ < π)",
                            vdist(&<Se3 as LieGroup>::tvec(lg), &<Se3 as LieGroup>::tvec(lh)),
                            TOL * (1.0 + s),
                            || n.clone(),
                        );
                    }
                    ctx.check(
                        "exp(log) agrees",
                        d4(Se3::exp(lg).to_matrix()).dist(&d4(Se3Mat::exp(lh).to_matrix())),
                        TOL * (1.0 + s),
                        || n.clone(),
                    );
                    let p = Vec3::new(-10.0, 4.0, 6.0);
                    ctx.check(
                        "act agrees",
                        vdist(&f3(g.act(p)), &f3(h.act(p))),
                        TOL * (1.0 + s + 13.0),
                        || n.clone(),
                    );
                    ctx.check(
                        "act_vector agrees",
                        vdist(&f3(g.act_vector(p)), &f3(h.act_vector(p))),
                        TOL * (1.0 + s + 13.0),
                        || n.clone(),
                    );
                    let z = Twist::new(Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.1, 0.2, -0.3));
                    ctx.check(
                        "adjoint_act agrees with adjoint",
                        vdist(
                            &<Se3 as LieGroup>::tvec(g.adjoint_act(z)),
                            &d6(h.adjoint()).mul_vec(&<Se3 as LieGroup>::tvec(z)),
                        ),
                        TOL * (1.0 + s) * 4.0,
                        || n.clone(),
                    );
                }
                for (i, (na, ta)) in tw.iter().enumerate() {
                    for (nb, tb) in tw.iter().skip(i % 11).step_by(11) {
                        let s: f64 = [ta, tb]
                            .iter()
                            .flat_map(|t| <Se3 as LieGroup>::tvec(**t))
                            .map(f64::abs)
                            .sum();
                        let (ga, gb) = (Se3::exp(*ta), Se3::exp(*tb));
                        let (ha, hb) = (Se3Mat::exp(*ta), Se3Mat::exp(*tb));
                        ctx.check(
                            "compose agrees",
                            d4(ga.compose(gb).to_matrix()).dist(&d4(ha.compose(hb).to_matrix())),
                            TOL * (1.0 + s),
                            || format!("{na} · {nb}"),
                        );
                        ctx.check(
                            "ominus agrees",
                            d4(ga.ominus(gb).to_matrix()).dist(&d4(ha.ominus(hb).to_matrix())),
                            TOL * (1.0 + s),
                            || format!("{na} ⊖ {nb}"),
                        );
                        ctx.check(
                            "rminus agrees (as elements)",
                            d4(Se3::exp(ga.rminus(gb)).to_matrix())
                                .dist(&d4(Se3Mat::exp(ha.rminus(hb)).to_matrix())),
                            TOL * (1.0 + s),
                            || format!("{na}, {nb}"),
                        );
                    }
                }
                ctx.finish(concat!(stringify!($w), " Se3 ↔ Se3Mat"));
            }

            /// Inputs within an ulp of valid (a rotation entry of −1.0000001 in f32, a unit
            /// quaternion of norm 1 ± ε) give finite results from every map.
            #[test]
            fn near_valid_inputs_stay_finite() {
                let e = Real::EPSILON;
                let up = 1.0 + e;
                let mut bad = Vec::new();
                let mats: Vec<[[Real; 3]; 3]> = vec![
                    [[-up, 0.0, 0.0], [0.0, -up, 0.0], [0.0, 0.0, up]],
                    [[up, 0.0, 0.0], [0.0, up, 0.0], [0.0, 0.0, up]],
                    [[up, 0.0, 0.0], [0.0, -up, 0.0], [0.0, 0.0, -up]],
                    [[-1.0, e, 0.0], [e, -up, 0.0], [0.0, 0.0, up]],
                    [[0.0, up, 0.0], [up, 0.0, 0.0], [0.0, 0.0, -up]],
                    [[1.0 - e, 0.0, 0.0], [0.0, 1.0 - e, -e], [0.0, e, 1.0 - e]],
                ];
                for m in mats {
                    let r = So3::from_rows_unchecked(m);
                    let l = r.log();
                    let h = Se3Mat::from_parts_unchecked(Vec3::new(1.0, 2.0, 3.0), r.to_matrix());
                    let q = r.to_quat();
                    let (eu, _) = rigid_core::$w::EulerZyx::from_matrix(r);
                    let ok = l.0.is_finite()
                        && h.log().v.is_finite()
                        && h.log().w.is_finite()
                        && q.as_glam().is_finite()
                        && eu.to_array().iter().all(|x| x.is_finite())
                        && r.angle().is_finite();
                    if !ok {
                        bad.push(format!("matrix {m:?}: log {l:?}, q {q:?}, euler {eu:?}"));
                    }
                }
                let quats: [[Real; 4]; 5] = [
                    [up, 0.0, 0.0, 0.0],
                    [-up, 0.0, 0.0, 0.0],
                    [0.0, up, 0.0, 0.0],
                    [e, -up, 0.0, 0.0],
                    [1.0 - e, 0.0, 0.0, e],
                ];
                for [w, x, y, z] in quats {
                    let q = UnitQuat::from_wxyz_unchecked(w, x, y, z);
                    let g = Se3::new(Vec3::new(1.0, 2.0, 3.0), q);
                    let (eu, _) = rigid_core::$w::EulerZyx::from_quat(q);
                    let ok = q.log().0.is_finite()
                        && q.angle().is_finite()
                        && q.axis_angle().0.is_finite()
                        && g.log().v.is_finite()
                        && g.log().w.is_finite()
                        && q.to_so3().log().0.is_finite()
                        && eu.to_array().iter().all(|x| x.is_finite())
                        && q.slerp(UnitQuat::IDENTITY, 0.5).as_glam().is_finite();
                    if !ok {
                        bad.push(format!(
                            "quat {:?}: log {:?}, euler {eu:?}",
                            [w, x, y, z],
                            q.log()
                        ));
                    }
                }
                // Jacobians: finite for every finite tangent (J⁻¹ is singular only at 2πk).
                for w in [0.0, 1e-30, 1e-20, 1e-10, PI, 2.0 * PI, 1e6] {
                    let t = So3Tangent(Vec3::new(w as Real, 0.0, 0.0));
                    let z = Twist::new(Vec3::new(1.0, 0.0, 0.0), t.0);
                    let ok = t.left_jacobian().is_finite()
                        && t.right_jacobian().is_finite()
                        && z.left_jacobian().is_finite()
                        && So3::exp(t).to_matrix().is_finite()
                        && Se3::exp(z).log().v.is_finite()
                        && Se2::exp(Se2Tangent::new(1.0, 0.0, w as Real))
                            .log()
                            .v
                            .is_finite();
                    if !ok {
                        bad.push(format!("tangent θ = {w}"));
                    }
                }
                assert!(bad.is_empty(), "non-finite results:\n{}", bad.join("\n"));
            }
        }
    };
}
