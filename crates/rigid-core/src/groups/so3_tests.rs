//! Tests of `so3.rs` (its `tests` module).

use super::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const F32: bool = Real::EPSILON > 1e-10;
/// Roundtrip bound (rad): f64 1e-12, f32 2e-6.
const TOL: Real = if F32 { 2e-6 } else { 1e-12 };
use super::super::consts::PI;

fn rv(rng: &mut StdRng, s: Real) -> Vec3 {
    Vec3::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

fn rm(rng: &mut StdRng) -> Mat3 {
    Mat3::from_cols(rv(rng, 1.0), rv(rng, 1.0), rv(rng, 1.0))
}

fn maxabs(m: Mat3) -> Real {
    m.abs()
        .to_cols_array()
        .iter()
        .fold(0.0, |a: Real, b| a.max(*b))
}

fn tr(m: Mat3) -> Real {
    m.x_axis.x + m.y_axis.y + m.z_axis.z
}

/// Independent reference: truncated power series with scaling and squaring, in f64.
#[allow(clippy::unnecessary_cast)] // f32 → f64 in the other width
fn expm_series(w: Vec3) -> [[f64; 3]; 3] {
    let w = [w.x as f64, w.y as f64, w.z as f64];
    let a = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let mut s = 0;
    while norm / (1u64 << s) as f64 > 0.125 {
        s += 1;
    }
    let k = 1.0 / (1u64 << s) as f64;
    let a: [[f64; 3]; 3] = core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] * k));
    let mul = |x: [[f64; 3]; 3], y: [[f64; 3]; 3]| -> [[f64; 3]; 3] {
        core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|l| x[i][l] * y[l][j]).sum()))
    };
    let mut sum = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut term = sum;
    for n in 1..20 {
        term = mul(term, a);
        for row in term.iter_mut() {
            for x in row.iter_mut() {
                *x /= n as f64;
            }
        }
        for i in 0..3 {
            for j in 0..3 {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        sum = mul(sum, sum);
    }
    sum
}

fn curated(rng: &mut StdRng) -> Vec<Vec3> {
    let mut out = Vec::new();
    for th in [0.0, 1e-12, 1e-8, 1e-4, PI / 2.0, PI - 1e-6, PI] {
        for _ in 0..5 {
            out.push(rv(rng, 1.0).normalize() * th);
        }
    }
    for a in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
        out.push(a * PI);
    }
    for _ in 0..300 {
        out.push(rv(rng, 1.0).normalize() * rng.random_range(0.0..PI));
    }
    out
}

#[test]
fn hat_identities() {
    let mut rng = StdRng::seed_from_u64(11);
    let t = if F32 { 1e-4 } else { 1e-12 };
    let i3 = Mat3::IDENTITY;
    for _ in 0..500 {
        let x = rv(&mut rng, 2.0);
        let y = rv(&mut rng, 2.0);
        let a = rm(&mut rng) + i3 * 0.5;
        let xh = rodrigues::hat(x);
        let yh = rodrigues::hat(y);
        // 1. x̂y = −ŷx (= x × y)
        assert!((xh * y + yh * x).length() <= t);
        assert!((xh * y - x.cross(y)).length() <= t);
        // 2. x̂² = xxᵀ − xᵀx I
        assert!(maxabs(xh * xh - (rodrigues::outer(x, x) - i3 * x.dot(x))) <= t);
        // 3. x̂^(2k+1) = (−xᵀx)ᵏ x̂, k = 1, 2
        let x3 = xh * xh * xh;
        assert!(maxabs(x3 - xh * (-x.dot(x))) <= t * 10.0);
        let x5 = x3 * xh * xh;
        assert!(maxabs(x5 - xh * (x.dot(x) * x.dot(x))) <= t * 100.0);
        // 4. −½ tr(x̂ŷ) = xᵀy
        assert!((-0.5 * tr(xh * yh) - x.dot(y)).abs() <= t);
        // 5. x̂A + Aᵀx̂ = ((tr A · I − A) x)^
        let lhs = xh * a + a.transpose() * xh;
        let rhs = rodrigues::hat((i3 * tr(a) - a) * x);
        assert!(maxabs(lhs - rhs) <= t);
        // 6. tr(x̂A) = −xᵀ(A − Aᵀ)^∨
        let v = So3Tangent::from_hat(a - a.transpose()).0; // (A − Aᵀ)^∨ (skew already)
        assert!((tr(xh * a) + x.dot(v)).abs() <= t);
        // 7. (Ax)^ = det(A) A^(−T) x̂ A^(−1)
        if a.determinant().abs() > 0.1 {
            let ai = a.inverse();
            let rhs = ai.transpose() * xh * ai * a.determinant();
            let tol = t * 100.0 * (1.0 + maxabs(ai) * maxabs(ai));
            assert!(maxabs(rodrigues::hat(a * x) - rhs) <= tol);
        }
        // vee ∘ hat = id, bracket = vee of commutator.
        assert_eq!(So3Tangent::from_hat(xh).0, x);
        let c = So3Tangent::from_hat(xh * yh - yh * xh).0;
        assert!((So3Tangent(x).bracket(So3Tangent(y)).0 - c).length() <= t);
    }
    // Generators, as printed in the lecture.
    let [gx, gy, gz] = So3::generators();
    assert_eq!(
        So3 { m: gx }.to_rows(),
        [[0.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]
    );
    assert_eq!(
        So3 { m: gy }.to_rows(),
        [[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
    );
    assert_eq!(
        So3 { m: gz }.to_rows(),
        [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    );
    // G = dR/dφ at 0 (central difference).
    let h: Real = 1e-3;
    for (g, f) in [
        (gx, So3::rotation_x as fn(Real) -> So3),
        (gy, So3::rotation_y),
        (gz, So3::rotation_z),
    ] {
        let d = (f(h).m - f(-h).m) * (0.5 / h);
        assert!(maxabs(d - g) <= 1e-6 + 10.0 * Real::EPSILON / h);
    }
}

#[test]
#[allow(clippy::unnecessary_cast, clippy::needless_range_loop)]
fn exp_against_series_and_log_roundtrip() {
    let mut rng = StdRng::seed_from_u64(12);
    let mut worst_exp: Real = 0.0;
    let mut worst_rt: Real = 0.0;
    for w in curated(&mut rng) {
        let r = So3::exp(So3Tangent(w));
        let reference = expm_series(w);
        let got = r.to_rows();
        for i in 0..3 {
            for j in 0..3 {
                worst_exp = worst_exp.max((got[i][j] as f64 - reference[i][j]).abs() as Real);
            }
        }
        assert!(r.is_valid(10.0 * Real::EPSILON));
        // log ∘ exp: compare by geodesic distance (at π, ±ω are one rotation).
        let l = r.log();
        assert!(l.angle() <= PI + TOL);
        let d = So3::exp(l).angle_to(r);
        worst_rt = worst_rt.max(d);
        assert!((l.angle() - w.length()).abs() <= TOL, "{w:?}");
        if w.length() < PI - 1e-3 {
            assert!((l.0 - w).length() <= TOL, "{w:?} -> {:?}", l.0);
        }
        // exp ∘ log for the rotation from the quaternion route too.
        let q = UnitQuat::exp(So3Tangent(w));
        assert!(So3::from_quat(q).angle_to(r) <= TOL);
        assert!(r.to_quat().angle_to(q) <= TOL);
    }
    let exp_tol = if F32 { 2e-6 } else { 1e-14 };
    eprintln!("so3 exp vs series: {worst_exp:e}; exp∘log geodesic: {worst_rt:e}");
    assert!(worst_exp <= exp_tol, "exp vs series {worst_exp}");
    assert!(worst_rt <= TOL, "roundtrip {worst_rt}");
    // 180° about each axis: R_x(π) = diag(1, −1, −1) etc.
    for (k, a) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
        let r = So3::exp(So3Tangent(a * PI));
        let mut want = Vec3::splat(-1.0);
        want[k] = 1.0;
        assert!(maxabs(r.m - Mat3::from_diagonal(want)) <= 4.0 * Real::EPSILON);
        let l = r.log().0;
        assert!((l.abs() - a * PI).length() <= TOL);
    }
    // rotation_x/y/z agree with exp.
    for th in [0.3, -1.2, PI] {
        assert!(So3::rotation_x(th).angle_to(So3::exp(So3Tangent(Vec3::X * th))) <= TOL);
        assert!(So3::rotation_y(th).angle_to(So3::exp(So3Tangent(Vec3::Y * th))) <= TOL);
        assert!(So3::rotation_z(th).angle_to(So3::exp(So3Tangent(Vec3::Z * th))) <= TOL);
    }
    // Lecture's R_z: [[c, −s, 0], [s, c, 0], [0, 0, 1]].
    let r = So3::rotation_z(0.5).to_rows();
    let (s, c) = (0.5 as Real).sin_cos();
    assert!((r[0][1] + s).abs() <= Real::EPSILON && (r[1][0] - s).abs() <= Real::EPSILON);
    assert!((r[0][0] - c).abs() <= Real::EPSILON);
}

/// The rotation Exp-difference between two matrices as a rotation vector (left: A Bᵀ).
fn ldiff(a: So3, b: So3) -> Vec3 {
    a.lminus(b).0
}

#[test]
fn jacobians() {
    let mut rng = StdRng::seed_from_u64(13);
    let mut ws: Vec<Vec3> = Vec::new();
    for s in [1e-9, 1e-6, 1e-3, 0.3, 1.0, 2.0, 3.0] {
        for _ in 0..10 {
            ws.push(rv(&mut rng, 1.0).normalize() * s);
        }
    }
    let i3 = Mat3::IDENTITY;
    for w in ws {
        let t = So3Tangent(w);
        let jl = t.left_jacobian();
        let jr = t.right_jacobian();
        // J J⁻¹ = I.
        let jt = if F32 { 2e-5 } else { 1e-12 };
        assert!(maxabs(jl * t.left_jacobian_inverse() - i3) <= jt);
        assert!(maxabs(jr * t.right_jacobian_inverse() - i3) <= jt);
        assert!(maxabs(jr - jl.transpose()) <= jt);
        // Finite differences of the exponential: column k of J_l is the left difference
        // Log(exp(ω + h e_k) exp(ω)ᵀ)/h (central), of J_r the right one.
        let h: Real = if F32 { 1e-2 } else { 1e-6 };
        let fd_tol = if F32 { 2e-3 } else { 1e-8 };
        let r0 = So3::exp(t);
        for k in 0..3 {
            let mut e = Vec3::ZERO;
            e[k] = h;
            let rp = So3::exp(So3Tangent(w + e));
            let rmn = So3::exp(So3Tangent(w - e));
            let col_l = (ldiff(rp, r0) - ldiff(rmn, r0)) / (2.0 * h);
            let col_r = (rp.rminus(r0).0 - rmn.rminus(r0).0) / (2.0 * h);
            assert!(
                (col_l - jl.col(k)).length() <= fd_tol,
                "J_l fd at {w:?}: {col_l:?} vs {:?}",
                jl.col(k)
            );
            assert!((col_r - jr.col(k)).length() <= fd_tol, "J_r fd at {w:?}");
        }
        // First-order check: exp(ω + δ) ≈ exp(J_l δ) exp(ω) ≈ exp(ω) exp(J_r δ) with error
        // O(δ²); a wrong sign of any term would leave an O(δ·θ) or O(δ) error.
        let d: Real = if F32 { 1e-3 } else { 1e-6 };
        for _ in 0..3 {
            let delta = rv(&mut rng, 1.0).normalize() * d;
            let lhs = So3::exp(So3Tangent(w + delta));
            let l = So3::exp(So3Tangent(jl * delta)) * r0;
            let r = r0 * So3::exp(So3Tangent(jr * delta));
            let bound = 4.0 * d * d + 50.0 * Real::EPSILON;
            assert!(
                lhs.angle_to(l) <= bound,
                "J_l first order at {w:?}: {}",
                lhs.angle_to(l)
            );
            assert!(lhs.angle_to(r) <= bound, "J_r first order at {w:?}");
            // The identity (J = I) is NOT good enough away from 0: sanity of the test.
            if ((jl - i3) * delta).length() > 20.0 * bound {
                let naive = So3::exp(So3Tangent(delta)) * r0;
                assert!(lhs.angle_to(naive) > 10.0 * bound);
            }
        }
    }
    // Near 0 the series must give J ≈ I + ½ω̂ exactly to first order (sign test).
    for s in [1e-9, 1e-6] {
        let w = Vec3::new(0.3, -0.5, 0.8) * s;
        let jl = So3Tangent(w).left_jacobian();
        let want = i3 + rodrigues::hat(w) * 0.5;
        assert!(maxabs(jl - want) <= s * s + 4.0 * Real::EPSILON);
        let jli = So3Tangent(w).left_jacobian_inverse();
        assert!(maxabs(jli - (i3 - rodrigues::hat(w) * 0.5)) <= s * s + 4.0 * Real::EPSILON);
    }
}

#[test]
fn group_ops_and_interop() {
    let mut rng = StdRng::seed_from_u64(14);
    for _ in 0..300 {
        let a = So3::random(&mut rng);
        let b = So3::random(&mut rng);
        let tau = So3Tangent(rv(&mut rng, 1.0));
        assert!(a.is_valid(20.0 * Real::EPSILON));
        assert!((a * a.inverse()).angle() <= TOL);
        assert!(a.rplus(b.rminus(a)).angle_to(b) <= 4.0 * TOL);
        assert!(a.lplus(b.lminus(a)).angle_to(b) <= 4.0 * TOL);
        assert!((a.rplus(tau).rminus(a).0 - tau.0).length() <= 4.0 * TOL);
        assert!((a.lplus(tau).lminus(a).0 - tau.0).length() <= 4.0 * TOL);
        // Adjoint.
        let lhs = a * So3::exp(tau) * a.inverse();
        assert!(lhs.angle_to(So3::exp(So3Tangent(a.adjoint() * tau.0))) <= 4.0 * TOL);
        // Quaternion agreement.
        let qa = a.to_quat();
        let qb = b.to_quat();
        assert!(So3::from_quat(qa * qb).angle_to(a * b) <= 4.0 * TOL);
        let x = rv(&mut rng, 1.0);
        assert!((a.act(x) - qa.act(x)).length() <= 4.0 * TOL);
        assert!((a.angle_to(b) - qa.angle_to(qb)).abs() <= 4.0 * TOL);
        // Slerp vs quaternion slerp; endpoints; midpoint.
        assert!(a.slerp(b, 0.0).angle_to(a) <= TOL);
        assert!(a.slerp(b, 1.0).angle_to(b) <= 4.0 * TOL);
        let m = a.slerp(b, 0.5);
        assert!((m.angle_to(a) - 0.5 * a.angle_to(b)).abs() <= 4.0 * TOL);
        assert!(So3::from_quat(qa.slerp(qb, 0.3)).angle_to(a.slerp(b, 0.3)) <= 4.0 * TOL);
        // Rows roundtrip.
        assert_eq!(So3::from_rows_unchecked(a.to_rows()), a);
        assert_eq!(a.to_rows()[0][1], a.m.y_axis.x);
        assert_eq!(So3::try_from_matrix(a.m), Some(a));
    }
    assert!(So3::try_from_matrix(Mat3::IDENTITY * 2.0).is_none());
    assert!(So3::try_from_matrix(-Mat3::IDENTITY).is_none());
    assert!(So3::try_from_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, Real::NAN))).is_none());
    assert_eq!(So3::default(), So3::IDENTITY);
    assert!(
        So3::try_from_axis_angle(Vec3::new(0.0, 0.0, 2.0), PI / 2.0)
            .unwrap()
            .angle_to(So3::rotation_z(PI / 2.0))
            <= TOL
    );
}

#[test]
fn project_and_renormalize() {
    let mut rng = StdRng::seed_from_u64(15);
    for _ in 0..300 {
        let r = So3::random(&mut rng);
        // Perturb every entry by up to 1e-7 (and 1e-4): the projection recovers R to first
        // order.
        for eps in [1e-7, 1e-4] {
            let noisy = r.m + rm(&mut rng) * eps;
            let p = So3::project_matrix(noisy).unwrap();
            assert!(p.is_valid(20.0 * Real::EPSILON));
            assert!(p.angle_to(r) <= 3.0 * eps + TOL);
            // Against the SVD form, written out here.
            let (u, _, v) = linalg::svd3(noisy);
            let d = (u * v.transpose()).determinant().signum();
            let want = u * Mat3::from_diagonal(Vec3::new(1.0, 1.0, d)) * v.transpose();
            assert!(maxabs(p.m - want) <= 20.0 * Real::EPSILON);
            // renormalize of the rounding-drifted matrix.
            let rn = So3 { m: noisy }.normalize();
            assert!(rn.is_valid(20.0 * Real::EPSILON));
            assert!(rn.angle_to(r) <= 3.0 * eps + TOL);
            assert!(So3 { m: noisy }.orthogonality_error() > 0.0);
            // Independent reference: Newton's polar iteration X ← ½(X + X⁻ᵀ).
            let mut x = noisy;
            for _ in 0..20 {
                x = (x + x.inverse().transpose()) * 0.5;
            }
            assert!(maxabs(p.m - x) <= 20.0 * Real::EPSILON);
        }
        // A general matrix with det > 0 against the polar iteration too.
        let a = rm(&mut rng);
        let a = if a.determinant() < 0.0 { -a } else { a };
        if a.determinant() > 0.05 {
            let mut x = a;
            for _ in 0..60 {
                x = (x + x.inverse().transpose()) * 0.5;
            }
            assert!(maxabs(So3::project_matrix(a).unwrap().m - x) <= 1e3 * Real::EPSILON);
        }
        // A scaled rotation projects to itself.
        assert!(So3::project_matrix(r.m * 3.0).unwrap().angle_to(r) <= TOL);
    }
    // det ≤ 0 is never a rotation: no projection (a reflection does not silently become a
    // rotation), and neither for a non-finite matrix.
    assert!(So3::project_matrix(-Mat3::IDENTITY).is_none());
    assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, -0.5))).is_none());
    assert!(So3::project_matrix(Mat3::ZERO).is_none());
    assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, Real::NAN, 1.0))).is_none());
    assert!(So3::project_matrix(Mat3::from_diagonal(Vec3::new(1.0, 1.0, 1e-3))).is_some());
}

#[test]
fn no_nan_just_outside_unit_entries() {
    // Matrices whose entries are 1 ulp outside [−1, 1] (rounding): log, angle and the
    // quaternion must stay finite.
    let up = |x: Real| Real::from_bits(x.to_bits() + 1); // |x| one ulp further from 0
    let mats = [
        Mat3::from_diagonal(Vec3::new(up(1.0), up(-1.0), up(-1.0))),
        Mat3::from_diagonal(Vec3::new(up(-1.0), up(1.0), up(-1.0))),
        Mat3::from_diagonal(Vec3::new(up(-1.0), up(-1.0), up(1.0))),
        Mat3::from_diagonal(Vec3::splat(up(1.0))),
        Mat3::from_cols(
            Vec3::new(0.0, up(1.0), 0.0),
            Vec3::new(up(-1.0), 0.0, 0.0),
            Vec3::new(0.0, 0.0, up(1.0)),
        ),
    ];
    for m in mats {
        let r = So3 { m };
        let l = r.log();
        assert!(l.0.is_finite(), "{m:?}");
        assert!(r.to_quat().as_glam().is_finite());
        assert!(r.angle().is_finite());
        assert!(r.normalize().m.is_finite());
        assert!(
            So3::project_matrix(m)
                .unwrap()
                .is_valid(20.0 * Real::EPSILON)
        );
        assert!(r.angle_to(So3::IDENTITY).is_finite());
    }
}
