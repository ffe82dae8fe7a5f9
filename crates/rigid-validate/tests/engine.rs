//! The batch kernels and the core against the faer references, in both widths, on random and
//! adversarial data (curated angles, 180° rotations about the axes and random axes, gimbal lock,
//! nearly-orthogonal matrices). Every input of the f32 suite is rounded to f32 first and the
//! reference computed from the rounded value, so the bounds measure the engine, not the input.
//!
//! Bounds asserted (measured values in the crate's report): f64 ≤ 1e-12-ish (stated per test),
//! f32 ≤ 2e-6 rad / 2e-6 per matrix entry.

// `!(e <= worst)` on purpose: a NaN error must become the worst. Index loops read like the
// matrix algebra of the references.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rigid_validate::reference as refr;
use std::f64::consts::PI;

type M3 = refr::M3;

/// The curated angles of the brief.
const ANGLES: [f64; 7] = [0.0, 1e-12, 1e-8, 1e-4, PI / 2.0, PI - 1e-6, PI];

fn rand_unit(rng: &mut StdRng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 && n < 1.0 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

fn matmul(a: &M3, b: &M3) -> M3 {
    core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// Rotation vectors: curated angles about x, y, z and 5 random axes (both signs), 180° about
/// random axes, and random rotations with θ up to π.
fn rotation_vectors(seed: u64) -> Vec<[f64; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut axes = vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..5 {
        axes.push(rand_unit(&mut rng));
    }
    let mut out = Vec::new();
    for ax in &axes {
        for &t in &ANGLES {
            for s in [1.0, -1.0] {
                out.push([ax[0] * t * s, ax[1] * t * s, ax[2] * t * s]);
            }
        }
    }
    for _ in 0..50 {
        let ax = rand_unit(&mut rng);
        out.push([ax[0] * PI, ax[1] * PI, ax[2] * PI]);
    }
    for _ in 0..2000 {
        let ax = rand_unit(&mut rng);
        let t = rng.random_range(0.0..PI);
        out.push([ax[0] * t, ax[1] * t, ax[2] * t]);
    }
    out
}

/// Rotation matrices: exp of [`rotation_vectors`] (by the reference expm, re-projected by the
/// reference SVD) plus gimbal-lock matrices `Rz(ψ) Ry(±π/2) Rx(φ)`.
fn rotation_matrices(seed: u64) -> Vec<M3> {
    let mut v: Vec<M3> = rotation_vectors(seed)
        .into_iter()
        .map(|w| refr::nearest_rotation(&refr::rotation_exp(w)))
        .collect();
    let mut rng = StdRng::seed_from_u64(seed + 1);
    for k in 0..40 {
        let pitch = if k % 2 == 0 { PI / 2.0 } else { -PI / 2.0 };
        let (roll, yaw) = (rng.random_range(-PI..PI), rng.random_range(-PI..PI));
        let r = matmul(
            &matmul(
                &refr::rotation_exp([0.0, 0.0, yaw]),
                &refr::rotation_exp([0.0, pitch, 0.0]),
            ),
            &refr::rotation_exp([roll, 0.0, 0.0]),
        );
        v.push(refr::nearest_rotation(&r));
    }
    v
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

macro_rules! width_suite {
    ($modname:ident, $w:ident, $Real:ty, $comp:ident, $tol:expr) => {
        mod $modname {
            use super::*;
            use rigid_batch::$w as bt;
            use rigid_batch::Par;
            use rigid_core::$w as rc;
            use rigid_core::$w::{GlamQuat, Mat3, Vec3};

            type Real = $Real;
            /// The bound: rad for angles, absolute for matrix entries and unit-scale vectors.
            const TOL: f64 = $tol;

            fn round3(v: [f64; 3]) -> [f64; 3] {
                v.map(|x| x as Real as f64)
            }
            fn round_m(m: &M3) -> M3 {
                m.map(|r| r.map(|x| x as Real as f64))
            }
            fn glam_m(m: &M3) -> Mat3 {
                Mat3::from_cols_array(&core::array::from_fn(|k| m[k % 3][k / 3] as Real))
            }
            fn from_glam_m(m: Mat3) -> M3 {
                core::array::from_fn(|i| core::array::from_fn(|j| m.col(j)[i] as f64))
            }
            fn mats_soa(ms: &[M3]) -> bt::Mats {
                let g: Vec<Mat3> = ms.iter().map(glam_m).collect();
                bt::Mats::from_glam(&g)
            }
            fn q64(q: GlamQuat) -> [f64; 4] {
                [q.w as f64, q.x as f64, q.y as f64, q.z as f64]
            }
            /// The worst of `f(i)` over `0..n`, with the index, for messages.
            fn worst(n: usize, f: impl Fn(usize) -> f64) -> (f64, usize) {
                (0..n).map(|i| (f(i), i)).fold((0.0, 0), |a, b| if b.0 > a.0 || b.0.is_nan() { b } else { a })
            }

            #[test]
            fn so3_exp_against_pade() {
                let ws: Vec<[f64; 3]> = rotation_vectors(1).into_iter().map(round3).collect();
                let g: Vec<Vec3> = ws.iter().map(|w| Vec3::new(w[0] as Real, w[1] as Real, w[2] as Real)).collect();
                let src = bt::RotVecs::from_glam(&g);
                let mut mats = bt::Mats::zeros(g.len());
                let mut quats = bt::Quats::zeros(g.len());
                bt::so3::exp(src.as_ref(), mats.as_mut(), Par::Seq).unwrap();
                bt::quat::exp(src.as_ref(), quats.as_mut(), Par::Seq).unwrap();
                let reference: Vec<M3> = ws.iter().map(|&w| refr::rotation_exp(w)).collect();
                let (e_mat, i1) = worst(ws.len(), |i| refr::max_abs_diff(&from_glam_m(mats.get(i).unwrap()), &reference[i]));
                let (e_quat, i2) = worst(ws.len(), |i| refr::max_abs_diff(&refr::quat_to_matrix(q64(quats.get(i).unwrap())), &reference[i]));
                // The core, element by element.
                let (e_core, i3) = worst(ws.len(), |i| refr::max_abs_diff(&from_glam_m(rc::rodrigues::exp_matrix(g[i])), &reference[i]));
                let (e_so3, i4) = worst(ws.len(), |i| {
                    let r = rc::So3::exp(rc::So3Tangent(g[i]));
                    refr::max_abs_diff(&from_glam_m(r.to_matrix()), &reference[i])
                });
                eprintln!("{}: exp_to_mats {e_mat:.2e} (#{i1}), exp_to_quats {e_quat:.2e} (#{i2}), rodrigues::exp_matrix {e_core:.2e} (#{i3}), So3::exp {e_so3:.2e} (#{i4})", stringify!($w));
                assert!(e_mat <= TOL && e_quat <= TOL && e_core <= TOL && e_so3 <= TOL);
            }

            #[test]
            fn so3_log_against_eigen() {
                let ms: Vec<M3> = rotation_matrices(2).iter().map(round_m).collect();
                let src = mats_soa(&ms);
                let n = ms.len();
                let mut from_mats = bt::RotVecs::zeros(n);
                bt::so3::log(src.as_ref(), from_mats.as_mut(), Par::Seq).unwrap();
                let mut quats = bt::Quats::zeros(n);
                bt::quat::from_mats(src.as_ref(), quats.as_mut(), Par::Seq).unwrap();
                let mut from_quats = bt::RotVecs::zeros(n);
                bt::quat::log(quats.as_ref(), from_quats.as_mut(), Par::Seq).unwrap();
                let check = |label: &str, get: &dyn Fn(usize) -> [f64; 3]| {
                    let mut worst_d = (0.0f64, 0usize);
                    let mut worst_w = (0.0f64, 0usize);
                    for i in 0..n {
                        let target = refr::nearest_rotation(&ms[i]);
                        let w = get(i);
                        let th = norm3(w);
                        assert!(th <= PI + 1e-6, "{label} #{i}: θ = {th} > π");
                        let d = refr::rotation_distance(&refr::rotation_exp(w), &target);
                        let wr = refr::rotation_log_eig(&target);
                        // Compare ω itself away from π (at π, ±ω are one rotation).
                        let dw = if norm3(wr) < PI - 1e-3 {
                            norm3([w[0] - wr[0], w[1] - wr[1], w[2] - wr[2]])
                        } else {
                            0.0
                        };
                        if !(d <= worst_d.0) { worst_d = (d, i); }
                        if !(dw <= worst_w.0) { worst_w = (dw, i); }
                    }
                    eprintln!("{} {label}: rotation error {:.2e} (#{}), ω vs eigen log {:.2e} (#{})", stringify!($w), worst_d.0, worst_d.1, worst_w.0, worst_w.1);
                    assert!(worst_d.0 <= TOL && worst_w.0 <= TOL, "{label}");
                };
                check("log_from_mats", &|i| from_mats.row(i).unwrap().map(|x| x as f64));
                check("mats_to_quats+log_from_quats", &|i| from_quats.row(i).unwrap().map(|x| x as f64));
                check("rodrigues::log_matrix", &|i| rc::rodrigues::log_matrix(glam_m(&ms[i])).to_array().map(|x| x as f64));
                check("So3::log", &|i| {
                    let r = rc::So3::from_matrix_unchecked(glam_m(&ms[i]));
                    assert!(r.is_valid(1e-3), "a rotation within 1e-3");
                    r.log().0.to_array().map(|x| x as f64)
                });
            }

            #[test]
            fn quats_to_mats_against_hamilton() {
                let ws = rotation_vectors(3);
                let qs: Vec<GlamQuat> = ws.iter().map(|&w| {
                    let th = norm3(w);
                    let s = if th > 0.0 { (th / 2.0).sin() / th } else { 0.5 };
                    GlamQuat::from_xyzw((w[0] * s) as Real, (w[1] * s) as Real, (w[2] * s) as Real, (th / 2.0).cos() as Real)
                }).collect();
                let src = bt::Quats::from_glam(&qs);
                let mut mats = bt::Mats::zeros(qs.len());
                bt::so3::from_quats(src.as_ref(), mats.as_mut(), Par::Seq).unwrap();
                let (e, i) = worst(qs.len(), |i| refr::max_abs_diff(&from_glam_m(mats.get(i).unwrap()), &refr::quat_to_matrix(q64(qs[i]))));
                eprintln!("{}: quats_to_mats {e:.2e} (#{i})", stringify!($w));
                assert!(e <= TOL);
            }

            #[test]
            fn nearly_orthogonal_matrices() {
                let mut rng = StdRng::seed_from_u64(4);
                for delta in [1e-7, 1e-4] {
                    let ms: Vec<M3> = rotation_matrices(5)
                        .iter()
                        .map(|r| round_m(&core::array::from_fn(|i| core::array::from_fn(|j| r[i][j] + delta * rng.random_range(-1.0..1.0)))))
                        .collect();
                    let n = ms.len();
                    let src = mats_soa(&ms);
                    let mut quats = bt::Quats::zeros(n);
                    bt::quat::from_mats(src.as_ref(), quats.as_mut(), Par::Seq).unwrap();
                    let mut worst_rel = 0.0f64;
                    let mut worst_nr = (0.0f64, 0usize);
                    for i in 0..n {
                        let target = refr::nearest_rotation(&ms[i]);
                        let off = refr::max_abs_diff(&ms[i], &target);
                        // Shepperd on a non-orthogonal matrix: an O(δ) error, bounded against the
                        // distance of the input from SO(3).
                        let d = refr::rotation_distance(&refr::quat_to_matrix(q64(quats.get(i).unwrap())), &target);
                        worst_rel = worst_rel.max(d / (off + TOL));
                        // The core's projection (svd3) equals faer's.
                        let nr = from_glam_m(rc::linalg::nearest_rotation(glam_m(&ms[i])));
                        let e = refr::max_abs_diff(&nr, &target);
                        if !(e <= worst_nr.0) { worst_nr = (e, i); }
                    }
                    eprintln!("{} δ={delta:e}: mats_to_quats distance ≤ {worst_rel:.2} × entry offset; linalg::nearest_rotation vs faer {:.2e} (#{})", stringify!($w), worst_nr.0, worst_nr.1);
                    assert!(worst_rel <= 4.0, "δ={delta}: {worst_rel}");
                    assert!(worst_nr.0 <= TOL * 4.0, "δ={delta}");
                }
            }

            #[test]
            fn svd_and_eigen_against_faer() {
                let mut rng = StdRng::seed_from_u64(6);
                let mut worst_s = 0.0f64;
                let mut worst_e = 0.0f64;
                for k in 0..500 {
                    let mut m: M3 = core::array::from_fn(|_| core::array::from_fn(|_| rng.random_range(-1.0..1.0)));
                    if k % 5 == 0 {
                        // Rank-deficient: the last row a combination of the first two.
                        m[2] = core::array::from_fn(|j| 0.3 * m[0][j] - 0.7 * m[1][j]);
                    }
                    let m = round_m(&m);
                    let (_, s, _) = rc::linalg::svd3(glam_m(&m));
                    let sr = refr::singular_values3(&m);
                    worst_s = worst_s.max((0..3).map(|i| (s[i] as f64 - sr[i]).abs()).fold(0.0, f64::max));
                    // Symmetric 4×4: eigenvalues.
                    let a: [[f64; 4]; 4] = core::array::from_fn(|_| core::array::from_fn(|_| rng.random_range(-1.0..1.0)));
                    let sym: [[f64; 4]; 4] = core::array::from_fn(|i| core::array::from_fn(|j| ((a[i][j] + a[j][i]) * 0.5) as Real as f64));
                    let (l, _) = rc::linalg::sym_eigen4(sym.map(|r| r.map(|x| x as Real)));
                    let lr = faer::Mat::from_fn(4, 4, |i, j| sym[i][j]).self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
                    // faer ascending, core descending.
                    worst_e = worst_e.max((0..4).map(|i| (l[i] as f64 - lr[3 - i]).abs()).fold(0.0, f64::max));
                }
                eprintln!("{}: svd3 singular values {worst_s:.2e}, sym_eigen4 eigenvalues {worst_e:.2e}", stringify!($w));
                assert!(worst_s <= TOL && worst_e <= TOL);
            }

            #[test]
            fn chordal_average_against_faer() {
                let mut rng = StdRng::seed_from_u64(7);
                let mut worst = 0.0f64;
                for _ in 0..100 {
                    let centre = rand_unit(&mut rng);
                    let spread = rng.random_range(0.01..1.0);
                    let qs: Vec<[f64; 4]> = (0..20).map(|_| {
                        let ax = rand_unit(&mut rng);
                        let t = rng.random_range(0.0..spread);
                        let w = [centre[0] + ax[0] * t, centre[1] + ax[1] * t, centre[2] + ax[2] * t];
                        let th = norm3(w);
                        let s = (th / 2.0).sin() / th;
                        // Random sign: the average is sign-blind.
                        let sg = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                        [(th / 2.0).cos() * sg, w[0] * s * sg, w[1] * s * sg, w[2] * s * sg].map(|x| x as Real as f64)
                    }).collect();
                    let wts: Vec<f64> = (0..20).map(|_| rng.random_range(0.1..2.0) as Real as f64).collect();
                    let (r, _) = refr::chordal_average(&qs, Some(&wts));
                    let uq: Vec<rc::UnitQuat> = qs.iter().map(|q| rc::UnitQuat::try_from_wxyz(q[0] as Real, q[1] as Real, q[2] as Real, q[3] as Real).unwrap()).collect();
                    let wr: Vec<Real> = wts.iter().map(|&x| x as Real).collect();
                    let (c, _) = rc::average::chordal_average(&uq, Some(&wr)).unwrap();
                    let c = q64(c.as_glam());
                    // Rotation angle ≈ 2‖c ∓ r‖ (free of the √ of a rounding that 1 − |c·r| has).
                    let dm = |sg: f64| (0..4).map(|i| (c[i] - sg * r[i]).powi(2)).sum::<f64>().sqrt();
                    let d = 2.0 * dm(1.0).min(dm(-1.0));
                    worst = worst.max(d);
                }
                eprintln!("{}: chordal_average vs faer eigenvector {worst:.2e} rad (bound)", stringify!($w));
                assert!(worst <= TOL * 10.0);
            }

            fn twists(seed: u64) -> Vec<([f64; 3], [f64; 3])> {
                let mut rng = StdRng::seed_from_u64(seed);
                rotation_vectors(seed)
                    .into_iter()
                    .map(|w| (round3(core::array::from_fn(|_| rng.random_range(-3.0..3.0))), round3(w)))
                    .collect()
            }

            fn pose_matrix(t: Vec3, q: GlamQuat) -> [[f64; 4]; 4] {
                let r = refr::quat_to_matrix(q64(q));
                let mut m = [[0.0; 4]; 4];
                for i in 0..3 {
                    m[i][..3].copy_from_slice(&r[i]);
                    m[i][3] = t[i] as f64;
                }
                m[3][3] = 1.0;
                m
            }

            #[test]
            fn se3_exp_log_compose_against_pade() {
                let tw = twists(8);
                let n = tw.len();
                let mut tws = bt::Twists::zeros(n);
                {
                    let mut m = tws.as_mut();
                    for (i, (v, w)) in tw.iter().enumerate() {
                        m.set_row(i, [v[0], v[1], v[2], w[0], w[1], w[2]].map(|x| x as Real));
                    }
                }
                let mut poses = bt::Poses::zeros(n);
                bt::se3::exp(tws.as_ref(), poses.as_mut(), Par::Seq).unwrap();
                let reference: Vec<[[f64; 4]; 4]> = tw.iter().map(|(v, w)| refr::expm4(&refr::twist_hat(*v, *w))).collect();
                let (e_exp, i1) = worst(n, |i| {
                    let poses_i = poses.get(i).unwrap();
                    let (t, q) = (poses_i.translation(), poses_i.quaternion());
                    refr::max_abs_diff(&pose_matrix(t, q), &reference[i])
                });
                let (e_core, i2) = worst(n, |i| {
                    let (v, w) = tw[i];
                    let g = rc::Se3::exp(rc::Twist { v: Vec3::new(v[0] as Real, v[1] as Real, v[2] as Real), w: Vec3::new(w[0] as Real, w[1] as Real, w[2] as Real) });
                    refr::max_abs_diff(&pose_matrix(g.translation(), g.quaternion()), &reference[i])
                });
                // log: exp(log g) = g through the reference expm, θ ∈ [0, π].
                let mut logs = bt::Twists::zeros(n);
                bt::se3::log(poses.as_ref(), logs.as_mut(), Par::Seq).unwrap();
                let (e_log, i3) = worst(n, |i| {
                    let r = logs.row(i).unwrap().map(|x| x as f64);
                    assert!(norm3([r[3], r[4], r[5]]) <= PI + 1e-6);
                    let poses_i = poses.get(i).unwrap();
                    let (t, q) = (poses_i.translation(), poses_i.quaternion());
                    let g = pose_matrix(t, q);
                    let tn = 1.0 + norm3([t[0] as f64, t[1] as f64, t[2] as f64]);
                    refr::max_abs_diff(&refr::expm4(&refr::twist_hat([r[0], r[1], r[2]], [r[3], r[4], r[5]])), &g) / tn
                });
                // compose: the 4×4 product.
                let mut rng = StdRng::seed_from_u64(9);
                let perm: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
                let mut b = bt::Poses::zeros(n);
                for i in 0..n {
                    let row = poses.row(perm[i]).unwrap();
                    b.as_mut().set_row(i, row);
                }
                let mut c = bt::Poses::zeros(n);
                bt::se3::compose(poses.as_ref(), b.as_ref(), c.as_mut(), Par::Seq).unwrap();
                let (e_comp, i4) = worst(n, |i| {
                    let poses_i = poses.get(i).unwrap();
                    let (ta, qa) = (poses_i.translation(), poses_i.quaternion());
                    let b_i = b.get(i).unwrap();
                    let (tb, qb) = (b_i.translation(), b_i.quaternion());
                    let c_i = c.get(i).unwrap();
                    let (tc, qc) = (c_i.translation(), c_i.quaternion());
                    let (ma, mb) = (pose_matrix(ta, qa), pose_matrix(tb, qb));
                    let prod: [[f64; 4]; 4] = core::array::from_fn(|i| core::array::from_fn(|j| (0..4).map(|k| ma[i][k] * mb[k][j]).sum()));
                    refr::max_abs_diff(&pose_matrix(tc, qc), &prod) / (1.0 + norm3(tc.to_array().map(|x| x as f64)))
                });
                eprintln!("{}: se3::exp {e_exp:.2e} (#{i1}), Se3::exp {e_core:.2e} (#{i2}), se3::log roundtrip {e_log:.2e} (#{i3}), se3::compose {e_comp:.2e} (#{i4})", stringify!($w));
                // Translations reach |t| ~ 3·θ: entries relative to 1 + |t|.
                assert!(e_exp <= TOL * 10.0 && e_core <= TOL * 10.0, "exp");
                assert!(e_log <= TOL * 4.0, "log");
                assert!(e_comp <= TOL * 4.0, "compose");
            }

            #[test]
            fn points_transform_against_matrix() {
                let mut rng = StdRng::seed_from_u64(10);
                let n = 10_000;
                let pts: Vec<Vec3> = (0..n).map(|_| Vec3::new(rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0), rng.random_range(-10.0..10.0))).collect();
                let src = bt::Points::from_glam(&pts);
                let mut worst_e = 0.0f64;
                for w in rotation_vectors(11).into_iter().step_by(37) {
                    let w = round3(w);
                    let th = norm3(w);
                    let s = if th > 0.0 { (th / 2.0).sin() / th } else { 0.5 };
                    let q = GlamQuat::from_xyzw((w[0] * s) as Real, (w[1] * s) as Real, (w[2] * s) as Real, (th / 2.0).cos() as Real);
                    let t = Vec3::new(1.5, -2.0, 0.25);
                    let mut out = bt::Points::zeros(n);
                    let pose = rc::Se3::new(t, rc::UnitQuat::try_from_glam(q).unwrap());
                    bt::se3::act_one(pose, src.as_ref(), out.as_mut(), Par::Rayon(0)).unwrap();
                    let r = refr::quat_to_matrix(q64(q));
                    for i in 0..n {
                        let p = pts[i];
                        let o = out.get(i).unwrap();
                        for k in 0..3 {
                            let e = r[k][0] * p.x as f64 + r[k][1] * p.y as f64 + r[k][2] * p.z as f64 + t[k] as f64;
                            worst_e = worst_e.max((o[k] as f64 - e).abs() / 10.0);
                        }
                    }
                }
                eprintln!("{}: se3::act_one {worst_e:.2e} (relative to |p| ≤ 10)", stringify!($w));
                assert!(worst_e <= TOL * 2.0);
            }

            #[test]
            fn registration_against_faer_kabsch() {
                let mut rng = StdRng::seed_from_u64(12);
                let mut worst_core = (0.0f64, 0.0f64);
                let mut worst_batch = (0.0f64, 0.0f64);
                for k in 0..100 {
                    let n = 3 + k * 7;
                    let with_scale = k % 2 == 1;
                    let w = rand_unit(&mut rng).map(|x| x * rng.random_range(0.0..PI));
                    let rt = refr::rotation_exp(w);
                    let tt = [1.0, -2.0, 0.5];
                    let s = if with_scale { 1.7 } else { 1.0 };
                    let a: Vec<[f64; 3]> = (0..n).map(|_| core::array::from_fn(|_| rng.random_range(-2.0..2.0) as Real as f64)).collect();
                    let b: Vec<[f64; 3]> = a.iter().map(|p| {
                        core::array::from_fn(|i| (s * (0..3).map(|j| rt[i][j] * p[j]).sum::<f64>() + tt[i] + 1e-2 * rng.random_range(-1.0..1.0)) as Real as f64)
                    }).collect();
                    let wts: Vec<f64> = (0..n).map(|_| rng.random_range(0.2..1.0) as Real as f64).collect();
                    let (rr, tr, sr) = refr::kabsch(&a, &b, Some(&wts), with_scale);
                    let ga: Vec<Vec3> = a.iter().map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real)).collect();
                    let gb: Vec<Vec3> = b.iter().map(|p| Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real)).collect();
                    let gw: Vec<Real> = wts.iter().map(|&x| x as Real).collect();
                    let reg = rc::registration::register(&ga, &gb, Some(&gw), with_scale).unwrap();
                    let d = refr::rotation_distance(&refr::quat_to_matrix(q64(reg.pose.quaternion())), &rr);
                    let tt_e = norm3(core::array::from_fn(|i| reg.pose.translation()[i] as f64 - tr[i]));
                    worst_core = (worst_core.0.max(d), worst_core.1.max(tt_e.max((reg.scale as f64 - sr).abs())));
                    let (pa, pb) = (bt::Points::from_glam(&ga), bt::Points::from_glam(&gb));
                    let rb = bt::registration::register(pa.as_ref(), pb.as_ref(), Some(&gw), with_scale, Par::Seq).unwrap();
                    let d = refr::rotation_distance(&refr::quat_to_matrix(q64(rb.pose.quaternion())), &rr);
                    let tb_e = norm3(core::array::from_fn(|i| rb.pose.translation()[i] as f64 - tr[i]));
                    worst_batch = (worst_batch.0.max(d), worst_batch.1.max(tb_e.max((rb.scale as f64 - sr).abs())));
                }
                eprintln!("{}: registration vs faer Kabsch: core rotation {:.2e} rad, translation/scale {:.2e}; batch {:.2e} rad, {:.2e}", stringify!($w), worst_core.0, worst_core.1, worst_batch.0, worst_batch.1);
                // The solve runs in f64 in both widths; f32 only rounds the result.
                let bound = if TOL > 1e-9 { 1e-6 } else { 1e-12 };
                assert!(worst_core.0 <= bound && worst_core.1 <= bound * 10.0);
                assert!(worst_batch.0 <= bound && worst_batch.1 <= bound * 10.0);
            }

            #[test]
            fn validator_against_singular_values() {
                // The report's direct ‖RᵀR − I‖_F and |det R − 1| agree with faer's singular values.
                let mut rng = StdRng::seed_from_u64(13);
                let ms: Vec<M3> = rotation_matrices(14).iter().take(300).map(|r| {
                    let d = 10f64.powi(-rng.random_range(1..8));
                    round_m(&core::array::from_fn(|i| core::array::from_fn(|j| r[i][j] + d * rng.random_range(-1.0..1.0))))
                }).collect();
                for m in &ms {
                    let cols: Vec<Vec<Real>> = (0..9).map(|k| vec![m[k / 3][k % 3] as Real]).collect();
                    let refs: Vec<&[Real]> = cols.iter().map(|c| c.as_slice()).collect();
                    let mut v = rigid_validate::Validator::new(None);
                    v.push_matrices(0, rigid_validate::Components::$comp(&refs)).unwrap();
                    let r = v.finish();
                    let (o, d) = (r.checks[0].max_error.unwrap(), r.checks[1].max_error.unwrap());
                    let (or, dr) = (refr::orthogonality_error(m), refr::determinant_error(m));
                    assert!((o - or).abs() <= 1e-14 + 1e-10 * or, "{o} vs {or}");
                    assert!((d - dr).abs() <= 1e-14 + 1e-10 * dr, "{d} vs {dr}");
                }
            }
        }
    };
}

mod w64 {
    use super::*;
    width_suite!(inner, f64, f64, F64, 1e-12);
}
mod w32 {
    use super::*;
    width_suite!(inner, f32, f32, F32, 2e-6);
}

#[test]
fn pade_reference_sanity() {
    // expm of a rotation generator about z is [[c, −s, 0], [s, c, 0], [0, 0, 1]]; of a diagonal
    // matrix, exp of the entries (a large one exercises the squaring).
    for t in [0.0, 1e-8, 0.5, 3.0, 20.0] {
        let r = refr::rotation_exp([0.0, 0.0, t]);
        let e = [
            [t.cos(), -t.sin(), 0.0],
            [t.sin(), t.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ];
        assert!(refr::max_abs_diff(&r, &e) < 1e-14 * (1.0 + t), "t={t}");
    }
    let d = refr::expm3(&[[3.0, 0.0, 0.0], [0.0, -2.0, 0.0], [0.0, 0.0, 10.0]]);
    assert!((d[0][0] / 3f64.exp() - 1.0).abs() < 1e-14);
    assert!((d[2][2] / 10f64.exp() - 1.0).abs() < 1e-13);
    // The eigen log recovers a known rotation vector.
    let w = [0.3, -1.2, 2.0];
    let l = refr::rotation_log_eig(&refr::rotation_exp(w));
    assert!((0..3).all(|i| (l[i] - w[i]).abs() < 1e-13));
}
