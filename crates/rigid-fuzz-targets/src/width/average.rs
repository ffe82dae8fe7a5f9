// Averages: quaternion averages (one set and grouped) and angle means (ops 30-32).

/// Whether a quaternion row cannot be averaged (`Some(true)`: a component not finite, or all
/// zero) or can (`Some(false)`: any other size is a rotation, whatever its squared norm).
/// `None` is kept for a row whose validity is a matter of rounding (there is none now).
fn quat_invalid(q: [Real; 4]) -> Option<bool> {
    Some(!finite(&q) || q.iter().all(|c| *c == 0.0))
}

/// The rotation of the raw row `q` (finite, non-zero) as the kernels see it: normalised
/// after a scaling by its largest component (no folding into a domain, unlike `unit`).
fn unit_exact(q: [Real; 4]) -> GlamQuat {
    let m = q.iter().fold(0.0 as Real, |a, c| a.max(c.abs()));
    let g = GlamQuat::from_xyzw(q[1] / m, q[2] / m, q[3] / m, q[0] / m);
    g / g.length()
}

fn weight_invalid(w: Real) -> bool {
    !(w.is_finite() && w >= 0.0)
}

/// The options of an average from header bits: bit 1 chordal, bits 2-4 the iteration cap
/// (few: 0..=7), bit 5 the start (chordal or the first element).
fn avg_options(hb: u64) -> core::average::AverageOptions {
    use core::average::{AverageMethod, AverageOptions, AverageStart, DEFAULT_TOLERANCE};
    AverageOptions {
        method: if hb & 2 != 0 {
            AverageMethod::Chordal
        } else {
            AverageMethod::Geodesic
        },
        tolerance: DEFAULT_TOLERANCE,
        max_iterations: ((hb >> 2) & 7) as usize,
        start: if hb & 32 != 0 {
            AverageStart::First
        } else {
            AverageStart::Chordal
        },
    }
}

/// Checks a batch average against the core's on the same (valid) set: unit, finite, within the
/// iteration cap; and, where both are unique and converged, within the stopping rule's reach
/// of each other.
fn check_average(
    got: &core::average::QuatAverage,
    qs: &[[Real; 4]],
    w: Option<&[Real]>,
    opt: &core::average::AverageOptions,
    what: &str,
) {
    let ga = quat_arr(got.average.as_glam());
    assert_finite(&ga, what, &[]);
    assert_unit(q64(ga), what);
    assert!(
        got.residual.is_finite() && got.residual >= 0.0,
        "{what}: residual {}",
        got.residual
    );
    assert!(
        got.iterations <= opt.max_iterations,
        "{what}: {} iterations",
        got.iterations
    );
    let us: Vec<core::UnitQuat> = qs
        .iter()
        .map(|q| core::UnitQuat::try_from_glam(unit_exact(*q)).unwrap())
        .collect();
    // The core rejects only what the batch rejects (weights); both scale weights near the
    // width's overflow or underflow.
    let s = core::average::average(&us, w, opt).expect("the core averages a valid set");
    if opt.method == core::average::AverageMethod::Chordal {
        // The chordal average maximises qᵀMq, M = Σ αᵢ qᵢqᵢᵀ / Σ αᵢ (unit qᵢ): compare the
        // objective (well conditioned) rather than the maximiser.
        let f = |q: DQuat| -> f64 {
            let mut num = 0.0;
            let mut den = 0.0;
            for (i, u) in us.iter().enumerate() {
                let a = w.map_or(1.0, |w| w[i] as f64);
                let d = gq64(u.as_glam()).dot(q);
                num += a * d * d;
                den += a;
            }
            num / den
        };
        let (fb, fc) = (f(q64(ga)), f(gq64(s.average.as_glam())));
        assert!(
            fb >= fc - 64.0 * EPS,
            "{what}: chordal objective {fb} < core's {fc} ({got:?} / {s:?})"
        );
        return;
    }
    if got.unique && s.unique && got.converged && s.converged {
        let e = qdist(q64(ga), gq64(s.average.as_glam()));
        let tol = 4.0 * (opt.tolerance as f64) + 64.0 * TOL;
        assert!(
            close(e, tol),
            "{what}: {ga:?} vs core {:?}: {e:e} > {tol:e} ({got:?} / {s:?})",
            s.average
        );
    }
}

fn average_quats(v: &[Real], par: Par) {
    // Header v[0]: bit 0 weighted, then the options of `avg_options`. Elements
    // [w, x, y, z, weight], raw.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let el = elements::<5>(&v[1..], |e| e);
    let qs: Vec<[Real; 4]> = el.iter().map(|e| [e[0], e[1], e[2], e[3]]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[4]).collect();
    let weighted = hb & 1 != 0;
    let opt = avg_options(hb);
    let q = soa!(Quats, qs, [0, 1, 2, 3]);
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::average(q.as_ref(), w, &opt, par);
    if qs.is_empty() {
        assert_eq!(r.map(|_| ()), Err(E::Empty), "average_quats of nothing");
        return;
    }
    if weighted && let Some(row) = ws.iter().position(|x| weight_invalid(*x)) {
        assert_eq!(
            r.map(|_| ()),
            Err(E::InvalidWeight { row }),
            "average_quats weights {ws:?}"
        );
        return;
    }
    let total: Real = ws.iter().sum();
    if weighted && total == 0.0 {
        assert_eq!(
            r.map(|_| ()),
            Err(E::ZeroTotalWeight),
            "average_quats weights {ws:?}"
        );
        return;
    }
    let inv: Vec<Option<bool>> = qs.iter().map(|q| quat_invalid(*q)).collect();
    match r {
        Err(E::InvalidQuaternion { row }) => {
            assert_ne!(
                inv[row],
                Some(false),
                "average_quats: row {row} {:?} rejected",
                qs[row]
            );
            assert!(
                inv[..row].iter().all(|x| *x != Some(true)),
                "average_quats: an earlier invalid row was not reported"
            );
        }
        Err(e) => panic!("average_quats: unexpected {e:?}"),
        Ok(a) => {
            assert!(
                inv.iter().all(|x| *x != Some(true)),
                "average_quats accepted an invalid quaternion"
            );
            if inv.iter().all(|x| *x == Some(false)) {
                check_average(&a, &qs, w, &opt, "average_quats");
            } else {
                assert_finite(&quat_arr(a.average.as_glam()), "average_quats", &[]);
            }
        }
    }
}

fn average_grouped(v: &[Real], par: Par) {
    // Header v[0] as in `average_quats`; bits 6-7 the key modulus − 1. Elements
    // [w, x, y, z, weight, key]: the key is the float's bits modulo the modulus.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let modulus = ((hb >> 6) & 3) + 1;
    let el = elements::<6>(&v[1..], |e| e);
    let qs: Vec<[Real; 4]> = el.iter().map(|e| [e[0], e[1], e[2], e[3]]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[4]).collect();
    let keys: Vec<u32> = el.iter().map(|e| (bits(e[5]) % modulus) as u32).collect();
    let weighted = hb & 1 != 0;
    let opt = avg_options(hb);
    let index = batch::average::GroupIndex::from_u32(&keys);
    assert_eq!(index.rows(), keys.len(), "GroupIndex rows");
    let q = soa!(Quats, qs, [0, 1, 2, 3]);
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::average_grouped(&index, q.as_ref(), w, &opt, par);
    let long = vec![1.0 as Real; ws.len() + 1];
    let rl = batch::average::average_grouped(&index, q.as_ref(), Some(&long), &opt, par);
    assert!(rl.is_err(), "average_quats_grouped took weights of the wrong length");
    if weighted && let Some(row) = ws.iter().position(|x| weight_invalid(*x)) {
        assert!(
            matches!(r, Err(E::InvalidWeight { row: r }) if r == row),
            "grouped: {:?}, want InvalidWeight at {row}",
            r.map(|_| ())
        );
        return;
    }
    let inv: Vec<Option<bool>> = qs.iter().map(|q| quat_invalid(*q)).collect();
    let r = match r {
        Err(E::InvalidQuaternion { row }) => {
            assert_ne!(
                inv[row],
                Some(false),
                "grouped: row {row} {:?} rejected",
                qs[row]
            );
            return;
        }
        Err(E::ZeroGroupWeight { row }) => {
            assert!(weighted, "ZeroGroupWeight without weights");
            let g = (0..index.groups()).find(|&g| index.group_rows(g).first() == Some(&row));
            let g = g.expect("the row of ZeroGroupWeight starts a group");
            assert!(
                index.group_rows(g).iter().all(|&i| ws[i] == 0.0),
                "ZeroGroupWeight for a group with a non-zero weight"
            );
            return;
        }
        Err(e) => panic!("average_quats_grouped: unexpected {e:?}"),
        Ok(r) => r,
    };
    assert!(
        inv.iter().all(|x| *x != Some(true)),
        "grouped accepted an invalid quaternion"
    );
    assert_eq!(r.averages.len(), index.groups(), "one average per group");
    for g in 0..index.groups() {
        let rows_g = index.group_rows(g);
        let gq: Vec<[Real; 4]> = rows_g.iter().map(|&i| qs[i]).collect();
        let gw: Vec<Real> = rows_g.iter().map(|&i| ws[i]).collect();
        let x = r.averages.row(g).expect("row");
        let a = core::average::QuatAverage {
            average: core::UnitQuat::from_wxyz_unchecked(x[0], x[1], x[2], x[3]),
            start: core::UnitQuat::default(),
            iterations: r.iterations[g],
            residual: r.residuals[g],
            converged: r.converged[g],
            unique: r.unique[g],
        };
        let valid = gq.iter().all(|q| quat_invalid(*q) == Some(false));
        if valid {
            let gw = weighted.then_some(&gw[..]);
            check_average(&a, &gq, gw, &opt, "average_quats_grouped");
        } else {
            assert_finite(&x, "average_quats_grouped", &[]);
        }
    }
}

fn angle_means(v: &[Real], par: Par) {
    // Header v[0]: bit 0 weighted, bits 1-3 the iteration cap, bits 4-5 the key modulus − 1.
    // Elements [angle, weight, key], raw.
    use batch::average::BatchAverageError as E;
    let Some(h) = v.first() else { return };
    let hb = bits(*h);
    let el = elements::<3>(&v[1..], |e| e);
    let an: Vec<Real> = el.iter().map(|e| e[0]).collect();
    let ws: Vec<Real> = el.iter().map(|e| e[1]).collect();
    let modulus = ((hb >> 4) & 3) + 1;
    let keys: Vec<u32> = el.iter().map(|e| (bits(e[2]) % modulus) as u32).collect();
    let weighted = hb & 1 != 0;
    let opt = core::angle::AngleMeanOptions {
        max_iterations: ((hb >> 1) & 7) as usize,
        ..Default::default()
    };
    let w = weighted.then_some(&ws[..]);
    let r = batch::average::angle_mean(&an, w, &opt, par);
    let s = core::angle::angle_mean(&an, w, opt);
    // Known bug (reported; `average.rs` is not changed here): the batch's lane wrap has the
    // same round-to-integer limit as the planar one, so an angle beyond `WRAP_ROUND_LIMIT`
    // gives a NaN or wrong circular start and steps. Such sets run for "no panic" only.
    let huge = an.iter().any(|a| a.abs() >= WRAP_ROUND_LIMIT);
    match (&r, &s) {
        _ if huge => {}
        (Ok(b), Ok(c)) => {
            assert!(
                b.mean.is_finite() && b.residual.is_finite(),
                "angle_mean_batch: {b:?}, core {c:?}, hb {hb:x}"
            );
            assert!(wrapped(b.mean), "angle_mean_batch: mean {} not wrapped", b.mean);
            assert!(
                b.iterations <= opt.max_iterations,
                "angle_mean_batch: {} iterations",
                b.iterations
            );
            // Against the core only within a few turns: beyond, the core's `rem_euclid` by the
            // rounded 2π drifts (in f32 by ≈ 1.7e-7 rad per turn) while the batch's Cody–Waite
            // reduction does not, so the two sets of wrapped angles differ.
            let few_turns = an.iter().all(|a| (a.abs() as f64) <= 8.0 * std::f64::consts::PI);
            // r(·) jumps by 2π at ±π: an angle that close to the antipode of a mean or start counts
            // as +π in one rounding and −π in the other, moving both "fixed points" apart by
            // 2π·αⱼ. Such sets are not compared.
            let pi = std::f64::consts::PI;
            let at_jump = [b.mean, b.start, c.mean, c.start].iter().any(|m| {
                an.iter().any(|a| {
                    let d = (*a as f64 - *m as f64).rem_euclid(2.0 * pi);
                    (d - pi).abs() < 1e-3
                })
            });
            // A (nearly) balanced set — resultant |Σ αⱼ e^{iβⱼ}| near 0 — has no well-defined
            // circular start: its sign is rounding, and the two means may land on different,
            // equally valid fixed points. Such sets are not compared either.
            let (mut rs, mut rc, mut rt) = (0.0f64, 0.0f64, 0.0f64);
            for (j, a) in an.iter().enumerate() {
                let wj = w.map_or(1.0, |w| w[j] as f64);
                rs += wj * (*a as f64).sin();
                rc += wj * (*a as f64).cos();
                rt += wj;
            }
            let balanced = rs.hypot(rc) <= 1e-3 * rt;
            if few_turns
                && !at_jump
                && !balanced
                && b.converged
                && c.converged
                && adist(b.start as f64, c.start as f64) < 1e-3
            {
                // Each stopped within its own residual (< tol) of the fixed point, and the two
                // residuals come from differently rounded wraps and sums: a few tol apart.
                let e = adist(b.mean as f64, c.mean as f64);
                assert!(
                    close(e, 8.0 * (opt.tol as f64) + 64.0 * TOL),
                    "angle_mean_batch {b:?} vs core {c:?}"
                );
            }
        }
        (Err(_), Err(_)) => {}
        // Both scale weights near the width's overflow the same way: they agree on errors.
        _ => panic!("angle_mean_batch {r:?} vs core {s:?}"),
    }
    let index = batch::average::GroupIndex::from_u32(&keys);
    match batch::average::angle_mean_grouped(&index, &an, w, &opt, par) {
        Ok(g) => {
            assert_eq!(g.means.len(), index.groups(), "one mean per group");
            for k in 0..index.groups() {
                let rows_g = index.group_rows(k);
                let ga: Vec<Real> = rows_g.iter().map(|&i| an[i]).collect();
                let gw: Vec<Real> = rows_g.iter().map(|&i| ws[i]).collect();
                let c = core::angle::angle_mean(&ga, weighted.then_some(&gw[..]), opt)
                    .expect("the core accepts a group the batch averaged");
                assert_eq!(
                    g.means[k].to_bits(),
                    c.mean.to_bits(),
                    "angle_mean_grouped group {k}: {} vs core {}",
                    g.means[k],
                    c.mean
                );
                assert_eq!(g.iterations[k], c.iterations, "angle_mean_grouped iterations");
            }
        }
        Err(E::InvalidAngle { row }) => {
            assert!(!an[row].is_finite(), "InvalidAngle at finite row {row}")
        }
        Err(E::InvalidWeight { row }) => assert!(
            weighted && weight_invalid(ws[row]),
            "InvalidWeight at row {row}"
        ),
        Err(E::ZeroGroupWeight { .. }) => assert!(weighted, "ZeroGroupWeight without weights"),
        Err(other) => panic!("angle_mean_grouped: unexpected {other:?}"),
    }
}
