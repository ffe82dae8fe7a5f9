//! Tests of `quat.rs` (its `tests` module).

use super::super::consts;
use super::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const F32: bool = Real::EPSILON > 1e-10;
/// Roundtrip bound (rad): f64 1e-12, f32 2e-6.
const TOL: Real = if F32 { 2e-6 } else { 1e-12 };

fn rq(rng: &mut StdRng) -> Quaternion {
    Quaternion::new(
        rng.random_range(-2.0..2.0),
        rng.random_range(-2.0..2.0),
        rng.random_range(-2.0..2.0),
        rng.random_range(-2.0..2.0),
    )
}

fn close(a: Quaternion, b: Quaternion, tol: Real) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm().max(b.norm()))
}

fn rows_to_mat3(r: [[Real; 3]; 3]) -> Mat3 {
    Mat3::from_cols_array_2d(&r).transpose()
}

fn mat_close(a: Mat3, b: Mat3, tol: Real) -> bool {
    (a - b).abs().to_cols_array().iter().all(|x| *x <= tol)
}

#[test]
fn algebra_laws() {
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..1000 {
        let (a, b, c) = (rq(&mut rng), rq(&mut rng), rq(&mut rng));
        let t = 20.0 * Real::EPSILON;
        assert!(close((a * b) * c, a * (b * c), 10.0 * t), "associative");
        assert!(((a * b).norm() - a.norm() * b.norm()).abs() <= t * 10.0 * a.norm() * b.norm());
        assert!(close(a * a.inverse(), Quaternion::IDENTITY, t));
        assert!(close(a.inverse() * a, Quaternion::IDENTITY, t));
        assert!(close((a * b).conjugate(), b.conjugate() * a.conjugate(), t));
        assert!(close(a * (b + c), a * b + a * c, t * 10.0));
        // exp(log q) = q for non-unit q.
        assert!(close(a.log().exp(), a, 100.0 * Real::EPSILON), "{a:?}");
        // log(exp p) = p when ‖p_v‖ < π.
        let p = Quaternion::new(a.w * 0.5, a.x * 0.4, a.y * 0.4, a.z * 0.4);
        if p.vector().length() < 3.0 {
            assert!(close(p.exp().log(), p, 100.0 * Real::EPSILON));
        }
    }
    // Basis: ij = k, jk = i, ki = j, i² = −1.
    let i = Quaternion::new(0.0, 1.0, 0.0, 0.0);
    let j = Quaternion::new(0.0, 0.0, 1.0, 0.0);
    let k = Quaternion::new(0.0, 0.0, 0.0, 1.0);
    assert_eq!(i * j, k);
    assert_eq!(j * k, i);
    assert_eq!(k * i, j);
    assert_eq!(i * i, -Quaternion::IDENTITY);
    // Degenerate logs.
    assert_eq!(
        Quaternion::new(2.0, 0.0, 0.0, 0.0).log(),
        Quaternion::new((2.0 as Real).ln(), 0.0, 0.0, 0.0)
    );
    let l = Quaternion::new(-2.0, 0.0, 0.0, 0.0).log();
    assert!(close(
        l.exp(),
        Quaternion::new(-2.0, 0.0, 0.0, 0.0),
        10.0 * Real::EPSILON
    ));
    let tiny = Quaternion::new(1.0, 1e-20, 0.0, 0.0);
    assert!(close(tiny.log().exp(), tiny, Real::EPSILON));
    assert!(Quaternion::ZERO.try_inverse().is_none());
    assert!(Quaternion::ZERO.try_normalize().is_none());
    // exp of a pure vector is the lecture's [cos, sin ξ].
    let e = Quaternion::pure(Vec3::new(0.0, 0.0, 0.5)).exp();
    assert!(close(
        e,
        Quaternion::new((0.5 as Real).cos(), 0.0, 0.0, (0.5 as Real).sin()),
        Real::EPSILON
    ));
}

fn matmul34x43(e: [[Real; 4]; 3], g: [[Real; 4]; 3]) -> Mat3 {
    let r =
        core::array::from_fn(|i| core::array::from_fn(|j| (0..4).map(|k| e[i][k] * g[j][k]).sum()));
    rows_to_mat3(r)
}

fn mat_t_vec(m: [[Real; 4]; 3], v: Vec3) -> Quaternion {
    let a: [Real; 4] = core::array::from_fn(|k| m[0][k] * v.x + m[1][k] * v.y + m[2][k] * v.z);
    Quaternion::from_array(a)
}

#[test]
fn e_g_matrices() {
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..500 {
        let u = UnitQuat::random(&mut rng);
        let q = u.as_quaternion();
        let r = matmul34x43(q.e_matrix(), q.g_matrix());
        assert!(mat_close(
            r,
            rodrigues::quat_to_matrix(u.q),
            10.0 * Real::EPSILON
        ));
        // q and −q give the same matrix.
        let r2 = matmul34x43((-q).e_matrix(), (-q).g_matrix());
        assert!(mat_close(r, r2, 10.0 * Real::EPSILON));
        assert!(mat_close(
            (-u.q).into_mat(),
            u.q.into_mat(),
            10.0 * Real::EPSILON
        ));
        // Rotation velocity identities.
        let w = Vec3::new(rng.random(), rng.random(), rng.random());
        assert!(close(
            mat_t_vec(q.e_matrix(), w) * 0.5,
            u.derivative_world(w),
            10.0 * Real::EPSILON
        ));
        assert!(close(
            mat_t_vec(q.g_matrix(), w) * 0.5,
            u.derivative_body(w),
            10.0 * Real::EPSILON
        ));
        // act = sandwich = matrix.
        let x = Vec3::new(rng.random(), rng.random(), rng.random());
        assert!((u.act(x) - u.act_sandwich(x)).length() <= 20.0 * Real::EPSILON);
        assert!((u.act(x) - r * x).length() <= 20.0 * Real::EPSILON);
        assert!((u.act(x) - u.q * x).length() <= 20.0 * Real::EPSILON);
    }
}

trait IntoMat {
    fn into_mat(self) -> Mat3;
}
impl IntoMat for GlamQuat {
    fn into_mat(self) -> Mat3 {
        rodrigues::quat_to_matrix(self)
    }
}

#[test]
fn constructors_and_interop() {
    let q = UnitQuat::try_from_wxyz(2.0, 0.0, 0.0, 0.0).unwrap();
    assert_eq!(q, UnitQuat::IDENTITY);
    assert!(UnitQuat::try_from_wxyz(0.0, 0.0, 0.0, 0.0).is_none());
    // Finite quaternions whose squared norm over- or underflows are rotations too.
    for s in [Real::MAX / 2.0, Real::MIN_POSITIVE * Real::EPSILON * 3.0] {
        let q = UnitQuat::try_from_wxyz(s, -s, 0.0, s).expect("finite, non-zero");
        assert!(q.is_valid(4.0 * Real::EPSILON), "{s:e}: {q:?}");
        let k = 1.0 / (3.0 as Real).sqrt();
        assert!(
            (q.to_wxyz()[0] - k).abs() < 4.0 * Real::EPSILON,
            "{s:e}: {q:?}"
        );
    }
    assert!(UnitQuat::try_from_wxyz(Real::MAX, Real::NAN, 0.0, 0.0).is_none());
    assert!(UnitQuat::try_from_wxyz(Real::NAN, 0.0, 0.0, 1.0).is_none());
    assert!(UnitQuat::try_from_wxyz(Real::INFINITY, 0.0, 0.0, 1.0).is_none());
    // Zero and NaN never become the identity: the fallible conversions refuse them, and
    // normalize of an unchecked zero gives NaN.
    assert!(UnitQuat::try_from(GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
    assert!(UnitQuat::try_from(Quaternion::new(Real::NAN, 0.0, 0.0, 1.0)).is_err());
    assert!(So3::try_from(GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0)).is_err());
    let zero = UnitQuat::from_wxyz_unchecked(0.0, 0.0, 0.0, 0.0).normalize();
    assert!(zero.w().is_nan() && !zero.is_valid(1.0));
    let q = UnitQuat::try_from_wxyz(1.0, 2.0, 3.0, 4.0).unwrap();
    let n = (30.0 as Real).sqrt();
    assert!((q.w() - 1.0 / n).abs() < 4.0 * Real::EPSILON);
    assert!((q.z() - 4.0 / n).abs() < 4.0 * Real::EPSILON);
    let xyzw = q.to_xyzw();
    let back = UnitQuat::try_from_xyzw(xyzw[0], xyzw[1], xyzw[2], xyzw[3]).unwrap();
    assert!(close(
        back.as_quaternion(),
        q.as_quaternion(),
        2.0 * Real::EPSILON
    ));
    assert_eq!(xyzw, [q.x(), q.y(), q.z(), q.w()]);
    assert_eq!(q.to_wxyz(), [q.w(), q.x(), q.y(), q.z()]);
    let g: GlamQuat = q.into();
    assert!(close(
        UnitQuat::try_from(g).unwrap().as_quaternion(),
        q.as_quaternion(),
        2.0 * Real::EPSILON
    ));
    assert_eq!(g.w, q.w());
    assert_eq!(UnitQuat::default(), UnitQuat::IDENTITY);
    assert!(q.is_valid(4.0 * Real::EPSILON));
    assert!(!UnitQuat::from_wxyz_unchecked(1.0, 1.0, 0.0, 0.0).is_valid(1e-3));
    assert_eq!(
        UnitQuat::from_wxyz_unchecked(2.0, 0.0, 0.0, 0.0).normalize(),
        UnitQuat::IDENTITY
    );
}

#[test]
fn exp_log_axis_angle() {
    let mut rng = StdRng::seed_from_u64(3);
    let pi = consts::PI;
    let mut thetas: Vec<Real> = vec![0.0, 1e-12, 1e-8, 1e-4, 0.5, pi / 2.0, pi - 1e-6, pi];
    for _ in 0..200 {
        thetas.push(rng.random_range(0.0..pi));
    }
    for &th in &thetas {
        let axis = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let q = UnitQuat::exp(So3Tangent(axis * th));
        assert!(q.is_valid(4.0 * Real::EPSILON));
        assert!((q.angle() - th).abs() <= TOL, "angle {th}");
        let w = q.log().0;
        assert!((w.length() - th).abs() <= TOL);
        // Compare by geodesic distance (±ω at π).
        assert!(UnitQuat::exp(So3Tangent(w)).angle_to(q) <= TOL, "{th}");
        let (a, t) = q.axis_angle();
        assert!((t - th).abs() <= TOL);
        assert!(UnitQuat::try_from_axis_angle(a, t).unwrap().angle_to(q) <= TOL);
        // q and −q: same angle, log and matrix.
        let nq = UnitQuat { q: -q.q };
        assert!(nq.angle_to(q) <= TOL);
        assert!((nq.angle() - q.angle()).abs() <= TOL);
        assert!(nq.canonical().is_canonical());
        // Matrix roundtrip.
        let back = UnitQuat::from_so3(q.to_so3());
        assert!(back.angle_to(q) <= TOL * 2.0);
        assert!(back.is_canonical());
    }
    // No axis, no rotation: a zero or non-finite axis or angle is refused, not the identity.
    assert!(UnitQuat::try_from_axis_angle(Vec3::ZERO, 1.0).is_none());
    assert!(UnitQuat::try_from_axis_angle(Vec3::new(Real::NAN, 0.0, 1.0), 1.0).is_none());
    assert!(UnitQuat::try_from_axis_angle(Vec3::Z, Real::INFINITY).is_none());
    assert!(So3::try_from_axis_angle(Vec3::ZERO, 1.0).is_none());
    let tiny = UnitQuat::try_from_axis_angle(Vec3::new(0.0, 0.0, 1e-30), 0.5).unwrap();
    assert!(tiny.angle_to(UnitQuat::exp(So3Tangent::new(0.0, 0.0, 0.5))) <= TOL);
    assert_eq!(UnitQuat::IDENTITY.axis_angle(), (Vec3::X, 0.0));
    // The angle is 2 atan2, not 2 acos: exact for tiny angles.
    let q = UnitQuat::exp(So3Tangent(Vec3::new(1e-9, 0.0, 0.0)));
    assert!((q.angle() - 1e-9).abs() <= 1e-9 * 4.0 * Real::EPSILON);
}

#[test]
fn plus_minus_between() {
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..300 {
        let a = UnitQuat::random(&mut rng);
        let b = UnitQuat::random(&mut rng);
        let tau = So3Tangent(Vec3::new(rng.random(), rng.random(), rng.random()));
        assert!(a.rplus(b.rminus(a)).angle_to(b) <= 4.0 * TOL);
        assert!(a.lplus(b.lminus(a)).angle_to(b) <= 4.0 * TOL);
        assert!((a * b.ominus(a)).angle_to(b) <= 4.0 * TOL);
        assert!((a.rplus(tau).rminus(a).0 - tau.0).length() <= 4.0 * TOL);
        assert!((a.lplus(tau).lminus(a).0 - tau.0).length() <= 4.0 * TOL);
        // Adjoint: q Exp(τ) q⁻¹ = Exp(Ad τ).
        let lhs = a * UnitQuat::exp(tau) * a.inverse();
        let rhs = UnitQuat::exp(So3Tangent(a.adjoint() * tau.0));
        assert!(lhs.angle_to(rhs) <= 4.0 * TOL);
        assert!((a * a.inverse()).angle() <= 4.0 * TOL);
        // angle_to is symmetric and the geodesic distance.
        assert!((a.angle_to(b) - b.angle_to(a)).abs() <= 4.0 * TOL);
        assert!((a.angle_to(b) - b.rminus(a).0.length()).abs() <= 4.0 * TOL);
    }
}

#[test]
fn slerp_cases() {
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..300 {
        let a = UnitQuat::random(&mut rng);
        let b = UnitQuat::random(&mut rng);
        assert!(a.slerp(b, 0.0).angle_to(a) <= TOL);
        assert!(a.slerp(b, 1.0).angle_to(b) <= 4.0 * TOL);
        // Shortest path: use −b, same result.
        let nb = UnitQuat { q: -b.q };
        assert!(a.slerp(nb, 0.3).angle_to(a.slerp(b, 0.3)) <= 4.0 * TOL);
        // Midpoint on the geodesic: half the distance from both ends.
        let m = a.slerp(b, 0.5);
        let d = a.angle_to(b);
        assert!((a.angle_to(m) - d / 2.0).abs() <= 4.0 * TOL);
        assert!((b.angle_to(m) - d / 2.0).abs() <= 4.0 * TOL);
        // Against glam's slerp (an independent implementation; its near-equal branch lerps).
        let g = a.q.slerp(b.q, 0.37);
        assert!(
            a.slerp(b, 0.37)
                .angle_to(UnitQuat::try_from_glam(g).unwrap())
                <= 1e3 * TOL
        );
        // Almost equal inputs.
        let c = a.rplus(So3Tangent(Vec3::new(1e-9, -2e-9, 0.5e-9)));
        let s = a.slerp(c, 0.5);
        assert!(s.is_valid(4.0 * Real::EPSILON));
        assert!((s.angle_to(a) - 0.5 * a.angle_to(c)).abs() <= TOL);
        assert!(s.angle_to(a.rplus(So3Tangent(Vec3::new(0.5e-9, -1e-9, 0.25e-9)))) <= TOL);
        assert!(a.slerp(a, 0.5).angle_to(a) <= TOL);
    }
}

#[test]
fn integration_and_derivatives() {
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..100 {
        let q = UnitQuat::random(&mut rng);
        let w = Vec3::new(
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
            rng.random_range(-2.0..2.0),
        );
        let dt: Real = 0.25;
        // Constant world ω: exact exponential.
        let n = 10;
        let mut p = q;
        for _ in 0..n {
            p = p.integrate_world(w, dt / n as Real);
        }
        assert!(p.angle_to(UnitQuat::exp(So3Tangent(w * dt)) * q) <= 10.0 * TOL);
        let mut p = q;
        for _ in 0..n {
            p = p.integrate_body(w, dt / n as Real);
        }
        assert!(p.angle_to(q * UnitQuat::exp(So3Tangent(w * dt))) <= 10.0 * TOL);
        // Body ω_B = Rᵀ ω gives the same motion.
        let wb = q.inverse().act(w);
        assert!(q.integrate_body(wb, dt).angle_to(q.integrate_world(w, dt)) <= 10.0 * TOL);
        assert!(close(
            q.derivative_body(wb),
            q.derivative_world(w),
            20.0 * Real::EPSILON
        ));
        // Derivative vs central finite difference of the world integration.
        let h: Real = if F32 { 1e-2 } else { 1e-5 };
        let fd = (q.integrate_world(w, h).as_quaternion()
            - q.integrate_world(w, -h).as_quaternion())
            * (0.5 / h);
        let tol = if F32 { 1e-3 } else { 1e-8 };
        assert!(close(fd, q.derivative_world(w), tol), "{fd:?}");
        // q̇ ⟂ q (unit norm preserved).
        assert!(q.derivative_world(w).dot(q.as_quaternion()).abs() <= 20.0 * Real::EPSILON);
    }
}

#[test]
fn haar_angle_distribution() {
    // Kolmogorov–Smirnov test of the rotation angle against F(θ) = (θ − sin θ)/π.
    let mut rng = StdRng::seed_from_u64(20_000);
    let n = 20_000;
    let mut angles: Vec<Real> = (0..n).map(|_| UnitQuat::random(&mut rng).angle()).collect();
    angles.sort_by(|a, b| a.total_cmp(b));
    let mut d: Real = 0.0;
    for (i, &t) in angles.iter().enumerate() {
        let f = (t - t.sin()) / consts::PI;
        d = d
            .max((f - i as Real / n as Real).abs())
            .max(((i + 1) as Real / n as Real - f).abs());
    }
    // Critical value at α = 0.001: 1.95/√n ≈ 0.0138.
    assert!(d < 1.95 / (n as Real).sqrt(), "KS statistic {d}");
    // The axis is uniform too: mean of the axis ≈ 0 and of each component² ≈ 1/3.
    let mut m = Vec3::ZERO;
    let mut m2 = Vec3::ZERO;
    for _ in 0..n {
        let (a, _) = UnitQuat::random(&mut rng).axis_angle();
        m += a;
        m2 += a * a;
    }
    let m = m / n as Real;
    let m2 = m2 / n as Real;
    assert!(m.abs().max_element() < 0.03, "{m:?}");
    assert!(
        (m2 - Vec3::splat(1.0 / 3.0)).abs().max_element() < 0.02,
        "{m2:?}"
    );
}

#[test]
fn matrix_to_quat_180_references() {
    // Rotations by π about x, y, z (R_x(π) = diag(1, −1, −1), …): q = (0, ξ).
    let cases: [([Real; 3], [Real; 4]); 3] = [
        ([1.0, -1.0, -1.0], [0.0, 1.0, 0.0, 0.0]),
        ([-1.0, 1.0, -1.0], [0.0, 0.0, 1.0, 0.0]),
        ([-1.0, -1.0, 1.0], [0.0, 0.0, 0.0, 1.0]),
    ];
    for (d, want) in cases {
        let r = So3 {
            m: Mat3::from_diagonal(Vec3::from_array(d)),
        };
        let q = UnitQuat::from_so3(r);
        assert_eq!(q.to_wxyz(), want);
        assert!((q.angle() - consts::PI).abs() <= TOL);
    }
    // Textbook example: 120° about (1, 1, 1)/√3 is the cyclic permutation x→y→z,
    // R = [[0, 0, 1], [1, 0, 0], [0, 1, 0]], q = (1/2, 1/2, 1/2, 1/2)
    // (scipy: Rotation.from_matrix(...).as_quat() = [0.5, 0.5, 0.5, 0.5]).
    let r = So3 {
        m: rows_to_mat3([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]),
    };
    let q = UnitQuat::from_so3(r);
    for c in q.to_wxyz() {
        assert!((c - 0.5).abs() <= 4.0 * Real::EPSILON);
    }
    assert!((q.act(Vec3::X) - Vec3::Y).length() <= 8.0 * Real::EPSILON);
    // 180° about (1, 1, 0)/√2: R = [[0, 1, 0], [1, 0, 0], [0, 0, −1]], q = (0, 1/√2, 1/√2, 0).
    let r = So3 {
        m: rows_to_mat3([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
    };
    let q = UnitQuat::from_so3(r);
    let h = consts::FRAC_1_SQRT_2;
    let want = [0.0, h, h, 0.0];
    for (c, w) in q.to_wxyz().iter().zip(want) {
        assert!((c - w).abs() <= 4.0 * Real::EPSILON);
    }
    // 90° about z: q = (cos 45°, 0, 0, sin 45°).
    let q = UnitQuat::try_from_axis_angle(Vec3::Z, consts::FRAC_PI_2).unwrap();
    assert!((q.w() - h).abs() <= 4.0 * Real::EPSILON && (q.z() - h).abs() <= 4.0 * Real::EPSILON);
    assert!((q.act(Vec3::X) - Vec3::Y).length() <= 8.0 * Real::EPSILON);
}
