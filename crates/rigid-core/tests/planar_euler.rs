//! Public-API checks of the planar groups, angle averages and Euler sequences, in both widths.

macro_rules! planar_suite {
    ($width:ident, $tol:expr) => {
        mod $width {
            use core::$width::consts::{FRAC_PI_2, PI};
            use rigid_core::$width::Vec2;
            use rigid_core::$width::angle::{
                AngleMeanOptions, AngleMeanStart, angle_mean, circular_mean, wrap_angle,
            };
            use rigid_core::$width::euler::{self, EulerSequence, EulerZyx, GimbalLock};
            use rigid_core::$width::se2::{Se2, Se2Tangent};
            use rigid_core::$width::so2::So2;

            const TOL: $width = $tol;
            const DEG: $width = PI / 180.0;

            #[test]
            fn lecture_angle_mean() {
                let a = [170.0 * DEG, -101.0 * DEG, 270.0 * DEG];
                let c = circular_mean(&a, None).unwrap();
                assert!((c / DEG + 123.0).abs() < 0.5);
                let r = angle_mean(&a, None, AngleMeanOptions::default()).unwrap();
                assert!(r.converged && (r.mean / DEG + 127.0).abs() < 1e3 * TOL);
                let opts = AngleMeanOptions {
                    start: AngleMeanStart::Given(0.0),
                    ..Default::default()
                };
                let r = angle_mean(&a, None, opts).unwrap();
                assert!(r.converged && (r.mean / DEG + 7.0).abs() < 1e3 * TOL);
                assert_eq!(wrap_angle(PI), -PI);
            }

            #[test]
            fn planar_poses() {
                let a = Se2::new(1.0, 2.0, 0.5);
                let b = Se2::new(-0.5, 0.25, -2.9);
                let d = b.ominus(a);
                let back = a.oplus(d);
                assert!((back.t - b.t).length() < 8.0 * TOL);
                assert!((back.theta() - b.theta()).abs() < 8.0 * TOL);
                let tau = Se2Tangent::new(0.3, -0.2, 1e-8);
                let g = Se2::exp(tau);
                assert!((g.log() - tau).to_vec3().length() < 4.0 * TOL);
                assert!((So2::new(FRAC_PI_2) * Vec2::X - Vec2::Y).length() < 4.0 * TOL);
            }

            #[test]
            fn euler_public() {
                let s = EulerSequence::parse("ZYX").unwrap();
                let e = EulerZyx::new(0.1, 0.2, 0.3);
                let (a, lock) = euler::from_quat(s, e.to_quat());
                assert_eq!(lock, GimbalLock::None);
                assert!((a[0] - 0.3).abs() < 4.0 * TOL);
                assert!((a[1] - 0.2).abs() < 4.0 * TOL);
                assert!((a[2] - 0.1).abs() < 4.0 * TOL);
                let (e2, _) = EulerZyx::from_matrix(e.to_matrix());
                assert!((e2.yaw - 0.3).abs() < 4.0 * TOL);
                assert_eq!(format!("{}", EulerSequence::parse("zxz").unwrap()), "zxz");
            }
        }
    };
}

planar_suite!(f32, 2e-6);
planar_suite!(f64, 1e-12);
