//! The API rules of CONVENTIONS.md ("The library API"), enumerated: for each of the six groups
//! and both widths,
//! - every method of the one operation set is called with the shape the rules give it (a
//!   missing or differently-shaped method fails to compile), and the composites are checked
//!   against `compose`, `inverse`, `exp` and `log`;
//! - every `try_*` constructor returns `None` for zero, NaN, ±∞, a reflection and `2·I`, while
//!   `project_matrix(2·I)` is the identity and `project_matrix(reflection)` is `None`;
//! - one seed gives one rotation in every type (`random`).

macro_rules! group_set {
    (
        $w:ident, $G:ident, $T:ty, $M:ty,
        tangents = ($t1:expr, $t2:expr),
        point = $p:expr,
        random = |$rng:ident| $random:expr,
        rotation = $rotation:tt
    ) => {{
        use rigid_core::$w::*;
        let tol: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-12 };
        let close = |x: $G, y: $G| x.to_matrix().abs_diff_eq(y.to_matrix(), 16.0 * tol);
        let id: $G = $G::identity();
        let b: $G = $G::exp($t1);
        let c: $G = $G::exp($t2);
        let tau: $T = $t1;

        // The primitives.
        assert!(close(id.compose(b), b), "{}: identity", stringify!($G));
        let _ = b.act($p);
        let _ = b.adjoint();
        let _: $T = b.log();
        assert!(close(b.compose(b.inverse()), id), "{}: inverse", stringify!($G));
        assert!(close($G::exp(b.log()), b), "{}: exp(log)", stringify!($G));

        // The composites, against compose / inverse / exp / log.
        let g: $G = b.oplus(c);
        assert!(close(g, b.compose(c)), "{}: oplus", stringify!($G));
        let g: $G = b.ominus(c);
        assert!(close(g, c.inverse().compose(b)), "{}: ominus", stringify!($G));
        let g: $G = b.rplus(tau);
        assert!(close(g, b.compose($G::exp(tau))), "{}: rplus", stringify!($G));
        let g: $G = b.lplus(tau);
        assert!(close(g, $G::exp(tau).compose(b)), "{}: lplus", stringify!($G));
        let r: $T = b.rminus(c);
        assert!(close($G::exp(r), c.inverse().compose(b)), "{}: rminus", stringify!($G));
        assert!(close(c.rplus(r), b), "{}: rplus(rminus)", stringify!($G));
        let l: $T = b.lminus(c);
        assert!(close($G::exp(l), b.compose(c.inverse())), "{}: lminus", stringify!($G));
        assert!(close(c.lplus(l), b), "{}: lplus(lminus)", stringify!($G));
        let g: $G = b.interpolate(c, 0.3);
        let want = b.compose($G::exp(b.inverse().compose(c).log() * 0.3));
        assert!(close(g, want), "{}: interpolate", stringify!($G));
        assert!(close(b.interpolate(c, 0.0), b), "{}: interpolate 0", stringify!($G));
        assert!(close(b.interpolate(c, 1.0), c), "{}: interpolate 1", stringify!($G));
        let a: Real = b.angle_to(c);
        let want = b.inverse().compose(c).log().angle().abs();
        assert!((a - want).abs() <= tol, "{}: angle_to", stringify!($G));
        assert!((0.0..=std::f64::consts::PI as Real).contains(&a));
        let _: Real = b.angle();
        group_set!(@slerp $rotation, b, c, close, $G);

        // Validity, normalisation, random.
        let _: bool = b.is_valid(tol);
        assert!(b.is_valid(16.0 * tol), "{}: is_valid", stringify!($G));
        let n: $G = b.normalize();
        assert!(close(n, b), "{}: normalize", stringify!($G));
        let mut $rng = rand::rngs::StdRng::seed_from_u64(7);
        let x: $G = $random;
        assert!(x.is_valid(16.0 * tol), "{}: random", stringify!($G));

        // Matrices.
        let m: $M = b.to_matrix();
        let back: Option<$G> = $G::try_from_matrix(m);
        assert!(close(back.expect("a rotation's matrix is one"), b));
        let back: Option<$G> = $G::project_matrix(m);
        assert!(close(back.expect("a rotation projects"), b));
        let back: $G = $G::from_matrix_unchecked(m);
        assert!(close(back, b));
    }};
    (@slerp rotation, $b:ident, $c:ident, $close:ident, $G:ident) => {
        let g: $G = $b.slerp($c, 0.3);
        assert!($close(g, $b.interpolate($c, 0.3)), "{}: slerp", stringify!($G));
    };
    (@slerp pose, $b:ident, $c:ident, $close:ident, $G:ident) => {};
}

macro_rules! width_rules {
    ($name:ident, $w:ident) => {
        mod $name {
            use rand::SeedableRng;

            #[test]
            fn every_group_has_the_one_operation_set() {
                group_set!(
                    $w, So2, So2Tangent, Mat2,
                    tangents = (So2Tangent(0.7), So2Tangent(-2.9)),
                    point = Vec2::new(1.0, -2.0),
                    random = |rng| So2::random(&mut rng),
                    rotation = rotation
                );
                group_set!(
                    $w, Se2, Se2Tangent, Mat3,
                    tangents = (Se2Tangent::new(1.0, -2.0, 0.7), Se2Tangent::new(-0.5, 3.0, -2.9)),
                    point = Vec2::new(1.0, -2.0),
                    random = |rng| Se2::random(&mut rng),
                    rotation = pose
                );
                group_set!(
                    $w, So3, So3Tangent, Mat3,
                    tangents = (So3Tangent::new(0.3, -0.2, 0.5), So3Tangent::new(-1.0, 2.0, 0.4)),
                    point = Vec3::new(1.0, -2.0, 0.5),
                    random = |rng| So3::random(&mut rng),
                    rotation = rotation
                );
                group_set!(
                    $w, UnitQuat, So3Tangent, Mat3,
                    tangents = (So3Tangent::new(0.3, -0.2, 0.5), So3Tangent::new(-1.0, 2.0, 0.4)),
                    point = Vec3::new(1.0, -2.0, 0.5),
                    random = |rng| UnitQuat::random(&mut rng),
                    rotation = rotation
                );
                group_set!(
                    $w, Se3, Twist, Mat4,
                    tangents = (
                        Twist::new(Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.3, -0.2, 0.5)),
                        Twist::new(Vec3::new(-0.5, 3.0, 1.0), Vec3::new(-1.0, 2.0, 0.4))
                    ),
                    point = Vec3::new(1.0, -2.0, 0.5),
                    random = |rng| Se3::random(&mut rng, 10.0),
                    rotation = pose
                );
                group_set!(
                    $w, Se3Mat, Twist, Mat4,
                    tangents = (
                        Twist::new(Vec3::new(1.0, -2.0, 0.5), Vec3::new(0.3, -0.2, 0.5)),
                        Twist::new(Vec3::new(-0.5, 3.0, 1.0), Vec3::new(-1.0, 2.0, 0.4))
                    ),
                    point = Vec3::new(1.0, -2.0, 0.5),
                    random = |rng| Se3Mat::random(&mut rng, 10.0),
                    rotation = pose
                );
            }

            #[test]
            fn try_constructors_refuse_what_is_not_a_rotation() {
                use rigid_core::$w::*;
                let (nan, inf) = (Real::NAN, Real::INFINITY);
                let bad3 = [
                    Mat3::ZERO,
                    Mat3::from_diagonal(Vec3::new(nan, 1.0, 1.0)),
                    Mat3::from_diagonal(Vec3::new(inf, 1.0, 1.0)),
                    Mat3::from_diagonal(Vec3::new(-inf, 1.0, 1.0)),
                    Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0)),
                    Mat3::IDENTITY * 2.0,
                ];
                for m in bad3 {
                    assert!(So3::try_from_matrix(m).is_none(), "{m:?}");
                    assert!(UnitQuat::try_from_matrix(m).is_none(), "{m:?}");
                    assert!(So3::try_from(m).is_err(), "{m:?}");
                    let rows = m.transpose().to_cols_array_2d();
                    assert!(So3::try_from_rows(rows).is_none(), "{m:?}");
                    assert!(Se3Mat::try_from_parts(Vec3::ZERO, m).is_none(), "{m:?}");
                    // As a homogeneous planar pose.
                    assert!(Se2::try_from_matrix(m).is_none(), "{m:?}");
                }
                let bad2 = [
                    Mat2::ZERO,
                    Mat2::from_diagonal(Vec2::new(nan, 1.0)),
                    Mat2::from_diagonal(Vec2::new(inf, 1.0)),
                    Mat2::from_diagonal(Vec2::new(-inf, 1.0)),
                    Mat2::from_diagonal(Vec2::new(-1.0, 1.0)),
                    Mat2::IDENTITY * 2.0,
                ];
                for m in bad2 {
                    assert!(So2::try_from_matrix(m).is_none(), "{m:?}");
                }
                let bad4 = [
                    Mat4::ZERO,
                    Mat4::from_diagonal(Vec4::new(nan, 1.0, 1.0, 1.0)),
                    Mat4::from_diagonal(Vec4::new(inf, 1.0, 1.0, 1.0)),
                    Mat4::from_diagonal(Vec4::new(-inf, 1.0, 1.0, 1.0)),
                    Mat4::from_diagonal(Vec4::new(-1.0, 1.0, 1.0, 1.0)),
                    Mat4::IDENTITY * 2.0,
                ];
                for m in bad4 {
                    assert!(Se3::try_from_matrix(m).is_none(), "{m:?}");
                    assert!(Se3Mat::try_from_matrix(m).is_none(), "{m:?}");
                }
                // Zero, NaN and ±∞ quaternions, complex numbers, axes and arrays.
                for v in [0.0, nan, inf, -inf] {
                    let zero_or_bad = if v == 0.0 { 0.0 } else { v };
                    assert!(UnitQuat::try_from_wxyz(zero_or_bad, 0.0, 0.0, 0.0).is_none());
                    assert!(UnitQuat::try_from_xyzw(0.0, 0.0, 0.0, zero_or_bad).is_none());
                    let g = GlamQuat::from_xyzw(0.0, 0.0, 0.0, zero_or_bad);
                    assert!(UnitQuat::try_from_glam(g).is_none());
                    assert!(UnitQuat::try_from(g).is_err());
                    assert!(So3::try_from(g).is_err());
                    assert!(Se3::try_from_parts(Vec3::ZERO, g).is_none());
                    let a = [0.0, 0.0, 0.0, zero_or_bad, 0.0, 0.0, 0.0];
                    assert!(Se3::try_from_array(a).is_none());
                    assert!(So2::try_from_complex(Vec2::new(zero_or_bad, 0.0)).is_none());
                    let axis = Vec3::new(zero_or_bad, 0.0, 0.0);
                    assert!(UnitQuat::try_from_axis_angle(axis, 1.0).is_none());
                    assert!(So3::try_from_axis_angle(axis, 1.0).is_none());
                }
                // A rotation with a non-finite translation is not a pose.
                assert!(Se3::try_from_parts(Vec3::new(nan, 0.0, 0.0), GlamQuat::IDENTITY).is_none());
                assert!(Se3Mat::try_from_parts(Vec3::new(inf, 0.0, 0.0), Mat3::IDENTITY).is_none());

                // project_matrix: 2·I is the identity, a reflection is never a rotation.
                assert_eq!(So2::project_matrix(Mat2::IDENTITY * 2.0), Some(So2::identity()));
                assert!(So2::project_matrix(Mat2::from_diagonal(Vec2::new(-1.0, 1.0))).is_none());
                assert_eq!(Se2::project_matrix(Mat3::IDENTITY * 2.0), Some(Se2::identity()));
                let refl3 = Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0));
                assert!(Se2::project_matrix(refl3).is_none());
                let i3 = So3::project_matrix(Mat3::IDENTITY * 2.0).unwrap();
                assert!(i3.to_matrix().abs_diff_eq(Mat3::IDENTITY, 4.0 * Real::EPSILON));
                assert!(So3::project_matrix(refl3).is_none());
                let q = UnitQuat::project_matrix(Mat3::IDENTITY * 2.0).unwrap();
                assert!(q.angle() <= 4.0 * Real::EPSILON);
                assert!(UnitQuat::project_matrix(refl3).is_none());
                let refl4 = Mat4::from_diagonal(Vec4::new(-1.0, 1.0, 1.0, 1.0));
                for g in [
                    Se3Mat::project_matrix(Mat4::IDENTITY * 2.0).unwrap(),
                    Se3::project_matrix(Mat4::IDENTITY * 2.0).unwrap().into(),
                ] {
                    assert!(g.to_matrix().abs_diff_eq(Mat4::IDENTITY, 4.0 * Real::EPSILON));
                }
                assert!(Se3::project_matrix(refl4).is_none());
                assert!(Se3Mat::project_matrix(refl4).is_none());

                // A homogeneous matrix is a pose only with the last row [0, …, 0, 1]; the
                // projection ignores that row.
                let mut m4 = Se3::exp(Twist::new(Vec3::X, Vec3::new(0.1, 0.2, 0.3))).to_matrix();
                m4.x_axis.w = 0.5;
                assert!(Se3::try_from_matrix(m4).is_none());
                assert!(Se3Mat::try_from_matrix(m4).is_none());
                assert!(Se3::project_matrix(m4).is_some());
                let mut m3 = Se2::new(1.0, 2.0, 0.3).to_matrix();
                m3.z_axis.z = 2.0;
                assert!(Se2::try_from_matrix(m3).is_none());
                assert!(Se2::project_matrix(m3).is_some());
                // A non-finite translation is not a pose, even through the projection.
                let mut m4 = Mat4::IDENTITY;
                m4.w_axis.x = nan;
                assert!(Se3::try_from_matrix(m4).is_none());
                assert!(Se3::project_matrix(m4).is_none());
                let mut m3 = Mat3::IDENTITY;
                m3.z_axis.y = inf;
                assert!(Se2::project_matrix(m3).is_none());
            }

            #[test]
            fn one_seed_gives_one_rotation_in_every_type() {
                use rigid_core::$w::*;
                for seed in 0..20 {
                    let rng = || rand::rngs::StdRng::seed_from_u64(seed);
                    let q = UnitQuat::random(&mut rng());
                    assert_eq!(So3::random(&mut rng()), q.to_so3());
                    assert_eq!(Se3::random(&mut rng(), 5.0).rotation(), q);
                    assert_eq!(Se3Mat::random(&mut rng(), 5.0).rotation(), q.to_so3());
                }
            }
        }
    };
}

width_rules!(f32_rules, f32);
width_rules!(f64_rules, f64);

/// An `f32` call fails with the same error type and value as the `f64` call (the errors live
/// at the crate root), lengths are `LengthMismatch` and rows are `row`.
#[test]
fn errors_are_width_neutral() {
    use rigid_core::{AverageError, LengthMismatch, RegistrationError};
    let weights = LengthMismatch {
        slice: "weights",
        len: 1,
        expected: 2,
    };
    let q32 = [rigid_core::f32::UnitQuat::IDENTITY; 2];
    let q64 = [rigid_core::f64::UnitQuat::IDENTITY; 2];
    let e32 = rigid_core::f32::average::average(&q32, Some(&[1.0]), &Default::default());
    let e64 = rigid_core::f64::average::average(&q64, Some(&[1.0]), &Default::default());
    assert_eq!(e32.unwrap_err(), AverageError::Length(weights));
    assert_eq!(e64.unwrap_err(), AverageError::Length(weights));
    let e32 = rigid_core::f32::angle::angle_mean(&[0.0, f32::NAN], None, Default::default());
    let e64 =
        rigid_core::f64::angle::angle_mean(&[0.0, 1.0], Some(&[1.0, -1.0]), Default::default());
    assert_eq!(e32.unwrap_err(), AverageError::InvalidAngle { row: 1 });
    assert_eq!(e64.unwrap_err(), AverageError::InvalidWeight { row: 1 });
    let p32 = [rigid_core::f32::Vec3::ZERO; 3];
    let p64 = [rigid_core::f64::Vec3::ZERO; 3];
    let b = LengthMismatch {
        slice: "b",
        len: 2,
        expected: 3,
    };
    let r32 = rigid_core::f32::registration::register(&p32, &p32[..2], None, false);
    let r64 = rigid_core::f64::registration::register(&p64, &p64[..2], None, false);
    assert_eq!(r32.unwrap_err(), RegistrationError::Length(b));
    assert_eq!(r64.unwrap_err(), RegistrationError::Length(b));
    assert_eq!(
        AverageError::Length(weights).to_string(),
        "slice `weights` has 1 elements, expected 2"
    );
}
