//! `rigid.quat`: unit quaternions `(N, 4)`, scalar first `(w, x, y, z)`, Hamilton product
//! (`rigid_batch::{f32,f64}::quat`).

use crate::func::{kernels, register};
use pyo3::prelude::*;

/// `kernels!` for the functions the batch crate has an interleaved kernel for
/// (`rigid_batch::{f32,f64}::interleaved::$inter`, taking the inputs' records in argument
/// order): all-C-ordered calls run it over the arrays' memory ([`crate::chunked::direct`]),
/// every other call the SoA kernel `$m::$f` as `kernels!` does.
macro_rules! direct_kernels {
    ($($(#[$doc:meta])* fn $name:ident($($arg:ident: $spec:ident),+) -> $ospec:ident = $m:ident::$f:ident, $inter:ident;)*) => {$(
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = ($($arg),+, *, out=None, threads=None))]
        pub fn $name<'py>(
            py: Python<'py>,
            $($arg: &Bound<'py, PyAny>,)+
            out: Option<&Bound<'py, PyAny>>,
            threads: Option<usize>,
        ) -> PyResult<Bound<'py, PyAny>> {
            use $crate::func::Spec;
            let arrs = $crate::func::operands(&[$(($arg, stringify!($arg), Spec::$spec)),+])?;
            let refs: Vec<&$crate::array::Arr<'py>> = arrs.iter().collect();
            let dt = $crate::array::same_dtype(&refs)?;
            let job = $crate::array::Job {
                out,
                shape: $crate::array::shape_of(&refs, Spec::$ospec.kind())?,
                threads,
                mode: $crate::chunked::Mode::Rows,
            };
            $crate::array::widths!(dt, T, rb, rc, {
                let inter = |s: &[&[T]], d: &mut [T], par: rigid_batch::Par| {
                    let [$($arg),+] = s else {
                        return Err("internal error: operand count".to_string());
                    };
                    rb::interleaved::$inter($($arg,)+ d, par).map_err(|e| e.to_string())
                };
                if let Some(o) = $crate::chunked::direct::<T>(py, &refs, &job, inter)? {
                    return Ok(o);
                }
                $crate::array::call::<T>(py, &refs, job, None, |i, o, _, par| {
                    rb::$m::$f($({ let _ = stringify!($arg); i.next()? },)+ o.next()?, par)
                        .map_err(|e| e.to_string())
                })
            })
        }
    )*};
}

/// The module docstring.
pub(crate) const DOC: &str = "Unit quaternions, scalar first (w, x, y, z), Hamilton product \
(rigid_batch::{f32,f64}::quat; CONVENTIONS.md). Arrays are (N, 4) (or one (4,) quaternion), \
rotation vectors (N, 3), matrices (N, 3, 3) row-major; float32 stays float32, float64 stays \
float64. A quaternion row that is zero or not finite gives a NaN row; any other is normalised. \
One element (or one row) is broadcast against the other argument's rows; a broadcast \
quaternion that is zero or not finite is a ValueError. exp, log, from_mats and compose over \
C-ordered arrays (none broadcast, C-ordered output) run the interleaved kernels over the arrays' \
memory; other C-ordered calls are read and written piece by piece through cache-sized scratch \
(no whole-array copy); F-ordered arrays directly.";

direct_kernels! {
    /// Rotation vectors to unit quaternions: `q = [cos(θ/2), sin(θ/2) ω/θ]`, θ = ‖ω‖
    /// (`UnitQuat::exp`; not re-signed, so θ > π gives w < 0).
    ///
    /// rotvecs: (N, 3) or (3,), float32 or float64 (radians). Returns (N, 4) (w, x, y, z) of the
    /// same dtype, in the memory order of `rotvecs`, or writes into `out` (shape and dtype
    /// checked). F order: no copy; C order (C-ordered output): the interleaved kernel over the
    /// arrays' memory, no copy.
    fn exp(rotvecs: Vec3) -> Quat = quat::exp, quat_exp;
    /// Unit quaternions to rotation vectors `ω = 2 log(q)_v`, angle in [0, π]; q and −q give
    /// the same vector (`UnitQuat::log`, through the canonical sign).
    ///
    /// quats: (N, 4) or (4,) (w, x, y, z), any non-zero norm (normalised). Returns (N, 3) of the
    /// same dtype (order and copies as `rigid.quat.exp`). A zero or non-finite row gives NaN.
    fn log(quats: Quat) -> Vec3 = quat::log, quat_log;
    /// Rotation matrices (world-from-body, row-major) to canonical unit quaternions by
    /// Shepperd's method (`UnitQuat::from_so3`; 180° rotations exact).
    ///
    /// mats: (N, 3, 3) or (3, 3). Returns (N, 4) (w, x, y, z), canonical sign (w > 0, or the
    /// first non-zero of x, y, z positive). A row that is not finite or has det ≤ 0 gives NaN.
    fn from_mats(mats: Mat) -> Quat = quat::from_mats, quat_from_mats;
    /// The Hamilton products a ∘ b, row by row (apply b first; `UnitQuat::compose`, each row
    /// normalised first; not re-signed).
    ///
    /// a, b: (N, 4), or one (4,) quaternion (or one row) broadcast against the other's rows (a
    /// broadcast quaternion that is zero or not finite is a ValueError). Row counts must be
    /// equal (ValueError); dtypes must match (TypeError). Returns (N, 4) in the memory order of
    /// the first batch argument.
    fn compose(a: Quat, b: Quat) -> Quat = quat::compose, quat_compose;
}

kernels! {
    /// Each quaternion divided by its norm (`UnitQuat::try_from_wxyz`; scaled first where the
    /// squared norm would under- or overflow). quats: (N, 4) or (4,). Returns (N, 4). A zero or
    /// non-finite row gives NaN.
    fn normalize(quats: Quat) -> Quat = quat::normalize;
    /// The canonical sign of each quaternion: w > 0, or when w = 0 the first non-zero of x, y,
    /// z positive (`UnitQuat::canonical`). quats: (N, 4) or (4,). Returns (N, 4).
    fn canonical(quats: Quat) -> Quat = quat::canonical;
    /// The inverse (conjugate) of each unit quaternion (`UnitQuat::inverse`; normalised
    /// first). quats: (N, 4) or (4,). Returns (N, 4).
    fn inverse(quats: Quat) -> Quat = quat::inverse;
    /// Spherical linear interpolation `a ∘ exp(t log(a⁻¹ ∘ b))` along the shorter arc,
    /// normalised (`UnitQuat::slerp`: a at t = 0, the rotation of b at t = 1; any real t
    /// extrapolates; for exactly opposite rotations one of the two arcs is taken).
    ///
    /// a, b: (N, 4) or one (4,) quaternion broadcast; t: (N,) or one number (a float, or a 0-d
    /// array), of the quaternions' dtype. Returns (N, 4) (`quat::slerp`).
    fn slerp(a: Quat, b: Quat, t: Scalar) -> Quat = quat::slerp;
    /// Sign continuity along a sequence: q_0 is kept and each later q_k negated where needed so
    /// that q_k · q_(k−1) ≥ 0 with its (already fixed) predecessor (`quat::sign_continuity`;
    /// only signs change, rows are not normalised). quats: (N, 4). Returns (N, 4).
    [whole] fn sign_continuity(quats: Quat) -> Quat = quat::sign_continuity;
}

/// Registers the functions of `rigid.quat`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(
        m,
        [
            exp,
            log,
            from_mats,
            normalize,
            canonical,
            inverse,
            compose,
            slerp,
            sign_continuity,
            crate::validate::quat_validate
        ]
    )
}
