//! `rigid.se3`: poses `(N, 7)` = `(tx, ty, tz, qw, qx, qy, qz)`, world-from-body, or a
//! `(t (N, 3), q (N, 4))` pair; twists `(N, 6)` = `(vx, vy, vz, wx, wy, wz)`, linear part first
//! (`rigid_batch::{f32,f64}::se3`).

use crate::array::{Arr, Check, Kind, array, same_dtype, same_rows};
use crate::func::{kernels, register};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The module docstring.
pub(crate) const DOC: &str = "Poses in SE(3), world-from-body (s_W = R s_B + p), as (N, 7) \
arrays (tx, ty, tz, qw, qx, qy, qz) or a (t (N, 3), q (N, 4)) tuple; twists (N, 6) (vx, vy, vz, \
wx, wy, wz), linear part first (rigid_batch::{f32,f64}::se3; CONVENTIONS.md). Outputs are \
(N, 7) arrays (split them with out[:, :3], out[:, 3:]). float32 stays float32, float64 stays \
float64. A pose whose quaternion is zero or not finite gives a NaN row; one pose broadcast \
against many that is not a rigid motion is a ValueError.";

/// A pose operand: one `(N, 7)` / `(7,)` array, or a `(t, q)` tuple of two arrays.
pub(crate) struct Pose<'py> {
    /// The arrays: `[poses]` or `[t, q]`.
    pub arrs: Vec<Arr<'py>>,
    /// One pose (no leading axis).
    pub single: bool,
}

/// Reads a pose operand named `name`.
pub(crate) fn pose<'py>(obj: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Pose<'py>> {
    if let Ok(t) = obj.cast::<PyTuple>() {
        if t.len() != 2 {
            return Err(PyTypeError::new_err(format!(
                "{name} as a tuple must be (t, q): t (N, 3), q (N, 4); got {} items",
                t.len()
            )));
        }
        let tr = array(&t.get_item(0)?, "t", Kind::V(3), true)?.checked(Check::Finite);
        let q = array(&t.get_item(1)?, "q", Kind::V(4), true)?.checked(Check::Quat);
        same_dtype(&[&tr, &q])?;
        if tr.single != q.single {
            return Err(PyTypeError::new_err(format!(
                "{name}: t and q must both be one element ((3,), (4,)) or both batches"
            )));
        }
        same_rows(&[&tr, &q])?;
        let single = tr.single;
        return Ok(Pose {
            arrs: vec![tr, q],
            single,
        });
    }
    let a = array(obj, name, Kind::V(7), true)?.checked(Check::Pose);
    let single = a.single;
    Ok(Pose {
        arrs: vec![a],
        single,
    })
}

impl Pose<'_> {
    /// The first array (its dtype, memory order and row count stand for the operand).
    pub(crate) fn head(&self) -> &Arr<'_> {
        &self.arrs[0]
    }
}

kernels! {
    /// The products a ∘ b of poses, row by row (`Se3::compose` = `oplus`: apply b first;
    /// world-from-a · a-from-b = world-from-b; `(p_a + R_a p_b, q_a q_b)`).
    ///
    /// a, b: (N, 7) or (t, q) tuples, or one pose ((7,) or ((3,), (4,))) broadcast against the
    /// other's rows (a broadcast pose that is not finite, or whose quaternion is zero, is a
    /// ValueError). Returns (N, 7) of the dtype of the inputs, in the memory order of the first
    /// batch operand's (first) array.
    fn compose(a: Pose, b: Pose) -> Pose = se3::compose;
    /// The inverse of each pose: `(−Rᵀp, q⁻¹)`, body-from-world (`Se3::inverse`).
    /// poses: (N, 7), (7,) or a (t, q) tuple. Returns (N, 7).
    fn inverse(poses: Pose) -> Pose = se3::inverse;
    /// The exponential of each twist ζ = (v, ω): `[exp(ω̂), J(ω) v; 0, 1]` with the left
    /// Jacobian of SO(3) (`Se3::exp`; every θ accepted).
    ///
    /// twists: (N, 6) or (6,) (vx, vy, vz, wx, wy, wz). Returns (N, 7) poses (tx..qz).
    fn exp(twists: Twist) -> Pose = se3::exp;
    /// The logarithm of each pose: ω = log(R) with θ ∈ [0, π], v = J(ω)⁻¹ p (`Se3::log`), so
    /// `exp(log g) = g`.
    ///
    /// poses: (N, 7), (7,) or a (t, q) tuple. Returns (N, 6) twists (vx, vy, vz, wx, wy, wz).
    fn log(poses: Pose) -> Twist = se3::log;
    /// The smart minus `b ⊖ a = a⁻¹ b = (R_aᵀ(p_b − p_a), q_a⁻¹ q_b)`, the pose of b seen from
    /// a, row by row (`Se3::ominus` with `self = b`: minuend first). b, a: (N, 7), (t, q) or one
    /// pose broadcast. Returns (N, 7).
    fn ominus(b: Pose, a: Pose) -> Pose = se3::ominus;
    /// SE(3) geodesic interpolation `a Exp(t Log(a⁻¹ b))` (`Se3::interpolate`: a constant body
    /// twist from a at t = 0 to b at t = 1; rotation and translation coupled along the screw).
    ///
    /// a, b: (N, 7), (t, q) or one pose broadcast; t: (N,) or one number (float or 0-d array)
    /// of the poses' dtype. Returns (N, 7) (`se3::interpolate`).
    fn interpolate(a: Pose, b: Pose, t: Scalar) -> Pose = se3::interpolate;
    /// The adjoint action `Ad_g ζ = (R v + p × R ω, R ω)`: a body-frame twist of pose g in the
    /// world frame (`Se3::adjoint_act`). poses: (N, 7), (t, q) or one pose broadcast; twists:
    /// (N, 6) or (6,). Returns (N, 6).
    fn adjoint_act(poses: Pose, twists: Twist) -> Twist = se3::adjoint_act;
}

/// Registers the functions of `rigid.se3`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(
        m,
        [
            compose,
            inverse,
            exp,
            log,
            ominus,
            interpolate,
            adjoint_act,
            crate::validate::se3_validate
        ]
    )
}
