// The per-group adapters of the group-law suite and its width instantiations. Included by
// `group_laws.rs`.

/// The adapter methods that only forward to the group's own operation of the same name: one
/// set for every group (CONVENTIONS.md, "One set of operations per group").
macro_rules! uniform_ops {
    () => {
        fn identity() -> Self {
            Self::identity()
        }
        fn compose(&self, o: &Self) -> Self {
            Self::compose(*self, *o)
        }
        fn inverse(&self) -> Self {
            Self::inverse(*self)
        }
        fn exp(t: Self::T) -> Self {
            Self::exp(t)
        }
        fn log(&self) -> Self::T {
            Self::log(*self)
        }
        fn rplus(&self, t: Self::T) -> Self {
            Self::rplus(*self, t)
        }
        fn rminus(&self, o: &Self) -> Self::T {
            Self::rminus(*self, *o)
        }
        fn lplus(&self, t: Self::T) -> Self {
            Self::lplus(*self, t)
        }
        fn lminus(&self, o: &Self) -> Self::T {
            Self::lminus(*self, *o)
        }
        fn ominus(&self, o: &Self) -> Self {
            Self::ominus(*self, *o)
        }
        fn interpolate(&self, o: &Self, t: f64) -> Self {
            Self::interpolate(*self, *o, t as Real)
        }
        fn is_valid(&self, tol: f64) -> bool {
            Self::is_valid(*self, tol as Real)
        }
    };
}

/// The two tests (curated, generated) of each group of one width.
macro_rules! group_tests {
    ($w:ident; $($g:ident => $cur:ident, $gen:ident;)*) => {$(
        #[test]
        fn $cur() {
            curated::<$g>(stringify!($w));
        }
        #[test]
        fn $gen() {
            generated::<$g>(stringify!($w));
        }
    )*};
}

macro_rules! width_suite {
    ($modname:ident, $w:ident, $real:ty) => {
        mod $modname {
            use super::*;
            use rigid_core::$w::{
                Mat2, Mat3, Mat4, Mat6, Se2, Se2Tangent, Se3, Se3Mat, So2, So2Tangent, So3,
                So3Tangent, Twist, UnitQuat, Vec2, Vec3,
            };
            type Real = $real;
            const EPS: f64 = Real::EPSILON as f64;
            const TOL: f64 = if EPS > 1e-10 { 2e-6 } else { 1e-12 };
            const ROT: f64 = 1.3 * PI;
            const TR: f64 = 10.0;

            fn d2(m: Mat2) -> Dense {
                Dense::from_fn(2, |i, j| m.col(j)[i] as f64)
            }
            fn d3(m: Mat3) -> Dense {
                Dense::from_fn(3, |i, j| m.col(j)[i] as f64)
            }
            fn d4(m: Mat4) -> Dense {
                Dense::from_fn(4, |i, j| m.col(j)[i] as f64)
            }
            fn d6(m: Mat6) -> Dense {
                Dense::from_fn(6, |i, j| m.0[i][j] as f64)
            }
            fn m2(d: &Dense) -> Mat2 {
                Mat2::from_cols_slice(&colmajor(d))
            }
            fn m3(d: &Dense) -> Mat3 {
                Mat3::from_cols_slice(&colmajor(d))
            }
            fn m4(d: &Dense) -> Mat4 {
                Mat4::from_cols_slice(&colmajor(d))
            }
            fn colmajor(d: &Dense) -> Vec<Real> {
                (0..d.n)
                    .flat_map(|j| (0..d.n).map(move |i| d.get(i, j) as Real))
                    .collect()
            }
            fn v3(p: &[f64]) -> Vec3 {
                Vec3::new(p[0] as Real, p[1] as Real, p[2] as Real)
            }
            fn f3(v: Vec3) -> Vec<f64> {
                vec![v.x as f64, v.y as f64, v.z as f64]
            }
            fn rows(r: [[f64; 3]; 3]) -> So3 {
                So3::from_rows_unchecked(r.map(|row| row.map(|x| x as Real)))
            }

            // --- SO(2) ---------------------------------------------------------------------
            impl LieGroup for So2 {
                type T = So2Tangent;
                const NAME: &'static str = "So2";
                const DOF: usize = 1;
                const N: usize = 2;
                const HOMOGENEOUS: bool = false;
                const EPS: f64 = EPS;
                const TOL: f64 = TOL;
                const SCALES: &'static [f64] = &[ROT];
                uniform_ops!();
                fn act(&self, p: &[f64]) -> Vec<f64> {
                    let q = So2::act(*self, Vec2::new(p[0] as Real, p[1] as Real));
                    vec![q.x as f64, q.y as f64]
                }
                fn matrix(&self) -> Dense {
                    d2(So2::to_matrix(*self))
                }
                fn hat(t: So2Tangent) -> Dense {
                    d2(t.hat())
                }
                fn vee(m: &Dense) -> So2Tangent {
                    So2Tangent::vee(m2(m))
                }
                fn tvec(t: So2Tangent) -> Vec<f64> {
                    vec![t.0 as f64]
                }
                fn tfrom(v: &[f64]) -> So2Tangent {
                    So2Tangent(v[0] as Real)
                }
                fn adjoint(&self) -> Dense {
                    Dense {
                        n: 1,
                        a: vec![So2::adjoint(*self) as f64],
                    }
                }
                fn ad(t: So2Tangent) -> Dense {
                    Dense {
                        n: 1,
                        a: vec![t.ad() as f64],
                    }
                }
                fn bracket(a: So2Tangent, b: So2Tangent) -> So2Tangent {
                    a.bracket(b)
                }
                fn tscale(&self) -> f64 {
                    0.0
                }
                fn angle(t: So2Tangent) -> f64 {
                    (t.0 as f64).abs()
                }
                fn example_tangents() -> Vec<(String, So2Tangent)> {
                    planar_angles()
                        .into_iter()
                        .map(|(n, t)| (n, So2Tangent(t as Real)))
                        .collect()
                }
                fn example_elements() -> Vec<(String, Self)> {
                    let mut out = vec![("identity".to_string(), So2::IDENTITY)];
                    for (n, t) in planar_angles() {
                        if !skip_for_elements(&n) {
                            out.push((n, So2::new(t as Real)));
                        }
                    }
                    out
                }
            }

            // --- SE(2) ---------------------------------------------------------------------
            fn se2_tangents() -> Vec<(String, Se2Tangent)> {
                let mut out = vec![("ζ=0".to_string(), Se2Tangent::ZERO)];
                for (k, (n, w)) in planar_angles().into_iter().enumerate().skip(1) {
                    let v = TRANSLATIONS[k % TRANSLATIONS.len()];
                    out.push((
                        format!("{n}, v={:?}", &v[..2]),
                        Se2Tangent::new(v[0] as Real, v[1] as Real, w as Real),
                    ));
                }
                out.push(("pure v=(10,-3)".into(), Se2Tangent::new(10.0, -3.0, 0.0)));
                out
            }

            impl LieGroup for Se2 {
                type T = Se2Tangent;
                const NAME: &'static str = "Se2";
                const DOF: usize = 3;
                const N: usize = 3;
                const HOMOGENEOUS: bool = true;
                const EPS: f64 = EPS;
                const TOL: f64 = TOL;
                const SCALES: &'static [f64] = &[TR, TR, ROT];
                uniform_ops!();
                fn act(&self, p: &[f64]) -> Vec<f64> {
                    let q = Se2::act(*self, Vec2::new(p[0] as Real, p[1] as Real));
                    vec![q.x as f64, q.y as f64]
                }
                fn matrix(&self) -> Dense {
                    d3(self.to_matrix())
                }
                fn hat(t: Se2Tangent) -> Dense {
                    d3(t.hat())
                }
                fn vee(m: &Dense) -> Se2Tangent {
                    Se2Tangent::vee(m3(m))
                }
                fn tvec(t: Se2Tangent) -> Vec<f64> {
                    t.to_array().iter().map(|x| *x as f64).collect()
                }
                fn tfrom(v: &[f64]) -> Se2Tangent {
                    Se2Tangent::new(v[0] as Real, v[1] as Real, v[2] as Real)
                }
                fn adjoint(&self) -> Dense {
                    d3(Se2::adjoint(*self))
                }
                fn ad(t: Se2Tangent) -> Dense {
                    d3(t.ad())
                }
                fn bracket(a: Se2Tangent, b: Se2Tangent) -> Se2Tangent {
                    a.bracket(b)
                }
                fn tscale(&self) -> f64 {
                    self.t.length() as f64
                }
                fn angle(t: Se2Tangent) -> f64 {
                    (t.w as f64).abs()
                }
                fn example_tangents() -> Vec<(String, Se2Tangent)> {
                    se2_tangents()
                }
                fn example_elements() -> Vec<(String, Self)> {
                    let mut out = vec![("identity".to_string(), Se2::IDENTITY)];
                    for (n, t) in se2_tangents() {
                        if !skip_for_elements(&n) {
                            out.push((format!("exp({n})"), Se2::exp(t)));
                        }
                    }
                    out.push(("(10,-3,π) direct".into(), Se2::new(10.0, -3.0, PI as Real)));
                    out
                }
            }

            // --- SO(3), matrix and quaternion ------------------------------------------------
            fn so3_tangents() -> Vec<(String, So3Tangent)> {
                rotation_vectors()
                    .into_iter()
                    .map(|(n, w)| (n, So3Tangent(v3(&w))))
                    .collect()
            }

            fn so3_elements() -> Vec<(String, So3)> {
                let mut out = vec![("identity".to_string(), So3::IDENTITY)];
                for (n, t) in so3_tangents() {
                    if !skip_for_elements(&n) && n != "π about y" {
                        out.push((format!("exp({n})"), So3::exp(t)));
                    }
                }
                for (n, r) in rotation_rows() {
                    out.push((n, rows(r)));
                }
                out
            }

            fn so3_jacobians(t: So3Tangent) -> Option<[Dense; 4]> {
                Some([
                    d3(t.left_jacobian()),
                    d3(t.left_jacobian_inverse()),
                    d3(t.right_jacobian()),
                    d3(t.right_jacobian_inverse()),
                ])
            }

            macro_rules! so3_common {
                () => {
                    type T = So3Tangent;
                    const DOF: usize = 3;
                    const N: usize = 3;
                    const HOMOGENEOUS: bool = false;
                    const EPS: f64 = EPS;
                    const TOL: f64 = TOL;
                    const SCALES: &'static [f64] = &[ROT, ROT, ROT];
                    fn hat(t: So3Tangent) -> Dense {
                        d3(t.hat())
                    }
                    fn vee(m: &Dense) -> So3Tangent {
                        So3Tangent::vee(m3(m))
                    }
                    fn tvec(t: So3Tangent) -> Vec<f64> {
                        f3(t.0)
                    }
                    fn tfrom(v: &[f64]) -> So3Tangent {
                        So3Tangent(v3(v))
                    }
                    fn ad(t: So3Tangent) -> Dense {
                        d3(t.ad())
                    }
                    fn bracket(a: So3Tangent, b: So3Tangent) -> So3Tangent {
                        a.bracket(b)
                    }
                    fn tscale(&self) -> f64 {
                        0.0
                    }
                    fn angle(t: So3Tangent) -> f64 {
                        t.0.length() as f64
                    }
                    fn jacobians(t: So3Tangent) -> Option<[Dense; 4]> {
                        so3_jacobians(t)
                    }
                    fn example_tangents() -> Vec<(String, So3Tangent)> {
                        so3_tangents()
                    }
                    uniform_ops!();
                    fn act(&self, p: &[f64]) -> Vec<f64> {
                        f3(Self::act(*self, v3(p)))
                    }
                    fn adjoint(&self) -> Dense {
                        d3(Self::adjoint(*self))
                    }
                };
            }

            impl LieGroup for So3 {
                so3_common!();
                const NAME: &'static str = "So3";
                fn matrix(&self) -> Dense {
                    d3(So3::to_matrix(*self))
                }
                fn example_elements() -> Vec<(String, Self)> {
                    so3_elements()
                }
            }

            impl LieGroup for UnitQuat {
                so3_common!();
                const NAME: &'static str = "UnitQuat";
                fn matrix(&self) -> Dense {
                    d3(self.to_matrix())
                }
                fn example_elements() -> Vec<(String, Self)> {
                    let mut out: Vec<(String, UnitQuat)> = so3_elements()
                        .into_iter()
                        .map(|(n, r)| (format!("q({n})"), r.to_quat()))
                        .collect();
                    // Non-canonical signs (w < 0), which exp produces beyond θ = π.
                    let q = UnitQuat::try_from_wxyz(-0.5, 0.5, -0.5, 0.5).unwrap();
                    out.push(("w<0 quaternion".into(), q));
                    out.push((
                        "-q(θ=1e-8)".into(),
                        UnitQuat::try_from_wxyz(-1.0, -5e-9, 0.0, 0.0).unwrap(),
                    ));
                    out
                }
            }

            // --- SE(3), quaternion and matrix ------------------------------------------------
            fn twists() -> Vec<(String, Twist)> {
                let mut out = vec![("ζ=0".to_string(), Twist::ZERO)];
                for (k, (n, w)) in rotation_vectors().into_iter().enumerate().skip(1) {
                    let v = TRANSLATIONS[k % TRANSLATIONS.len()];
                    out.push((format!("{n}, v={v:?}"), Twist::new(v3(&v), v3(&w))));
                }
                out.push((
                    "pure v=(10,-3,7)".into(),
                    Twist::new(v3(&[10.0, -3.0, 7.0]), Vec3::ZERO),
                ));
                out.push((
                    "v=1e-9, ω=1e-9".into(),
                    Twist::new(v3(&[1e-9, 0.0, -1e-9]), v3(&[0.0, 1e-9, 0.0])),
                ));
                out
            }

            fn se3mat_elements() -> Vec<(String, Se3Mat)> {
                let mut out = vec![("identity".to_string(), Se3Mat::IDENTITY)];
                for (n, t) in twists() {
                    if !n.starts_with("-π") && !skip_for_elements(&n) {
                        out.push((format!("exp({n})"), Se3Mat::exp(t)));
                    }
                }
                for (k, (n, r)) in rotation_rows().into_iter().enumerate() {
                    let p = TRANSLATIONS[(k + 2) % TRANSLATIONS.len()];
                    out.push((format!("{n}, p={p:?}"), Se3Mat::new(v3(&p), rows(r))));
                }
                out
            }

            fn se3_jacobians(t: Twist) -> Option<[Dense; 4]> {
                Some([
                    d6(t.left_jacobian()),
                    d6(t.left_jacobian_inverse()),
                    d6(t.right_jacobian()),
                    d6(t.right_jacobian_inverse()),
                ])
            }

            macro_rules! se3_common {
                () => {
                    type T = Twist;
                    const DOF: usize = 6;
                    const N: usize = 4;
                    const HOMOGENEOUS: bool = true;
                    const EPS: f64 = EPS;
                    const TOL: f64 = TOL;
                    const SCALES: &'static [f64] = &[TR, TR, TR, ROT, ROT, ROT];
                    fn hat(t: Twist) -> Dense {
                        d4(t.hat())
                    }
                    fn vee(m: &Dense) -> Twist {
                        Twist::vee(m4(m))
                    }
                    fn tvec(t: Twist) -> Vec<f64> {
                        t.to_array().iter().map(|x| *x as f64).collect()
                    }
                    fn tfrom(v: &[f64]) -> Twist {
                        Twist::new(v3(&v[..3]), v3(&v[3..]))
                    }
                    fn ad(t: Twist) -> Dense {
                        d6(t.ad())
                    }
                    fn bracket(a: Twist, b: Twist) -> Twist {
                        a.bracket(b)
                    }
                    fn tscale(&self) -> f64 {
                        self.translation().length() as f64
                    }
                    fn angle(t: Twist) -> f64 {
                        t.w.length() as f64
                    }
                    fn jacobians(t: Twist) -> Option<[Dense; 4]> {
                        se3_jacobians(t)
                    }
                    fn example_tangents() -> Vec<(String, Twist)> {
                        twists()
                    }
                    uniform_ops!();
                    fn act(&self, p: &[f64]) -> Vec<f64> {
                        f3(Self::act(*self, v3(p)))
                    }
                    fn matrix(&self) -> Dense {
                        d4(self.to_matrix())
                    }
                    fn adjoint(&self) -> Dense {
                        d6(Self::adjoint(*self))
                    }
                };
            }

            impl LieGroup for Se3 {
                se3_common!();
                const NAME: &'static str = "Se3";
                fn example_elements() -> Vec<(String, Self)> {
                    se3mat_elements()
                        .into_iter()
                        .map(|(n, g)| (n, Se3::from(g)))
                        .collect()
                }
            }

            impl LieGroup for Se3Mat {
                se3_common!();
                const NAME: &'static str = "Se3Mat";
                fn example_elements() -> Vec<(String, Self)> {
                    se3mat_elements()
                }
            }

            // --- the tests -----------------------------------------------------------------
            agreement_tests!($w);


            group_tests! {
                $w;
                So2 => so2_curated, so2_generated;
                Se2 => se2_curated, se2_generated;
                So3 => so3_curated, so3_generated;
                UnitQuat => unit_quat_curated, unit_quat_generated;
                Se3 => se3_curated, se3_generated;
                Se3Mat => se3mat_curated, se3mat_generated;
            }
        }
    };
}

width_suite!(f64_laws, f64, f64);
width_suite!(f32_laws, f32, f32);
