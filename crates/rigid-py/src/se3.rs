//! `rigid.se3`: poses `(N, 7)` = `(tx, ty, tz, qw, qx, qy, qz)`, world-from-body, or a
//! `(t (N, 3), q (N, 4))` pair; twists `(N, 6)` = `(vx, vy, vz, wx, wy, wz)`, linear part first
//! (`rigid_batch::{f32,f64}::se3`).

use crate::array::{Arr, Cols, Kind, array, map, same_dtype, same_rows, unary, vmut, vref, widths};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The module docstring.
pub(crate) const DOC: &str = "Poses in SE(3), world-from-body (s_W = R s_B + p), as (N, 7) \
arrays (tx, ty, tz, qw, qx, qy, qz) or a (t (N, 3), q (N, 4)) tuple; twists (N, 6) (vx, vy, vz, \
wx, wy, wz), linear part first (rigid_batch::{f32,f64}::se3; CONVENTIONS.md). Outputs are \
(N, 7) arrays (split them with out[:, :3], out[:, 3:]). float32 stays float32, float64 stays \
float64. A pose whose quaternion is zero or not finite gives a NaN row.";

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
        let tr = array(&t.get_item(0)?, "t", Kind::V(3), true)?;
        let q = array(&t.get_item(1)?, "q", Kind::V(4), true)?;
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
    let a = array(obj, name, Kind::V(7), true)?;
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

/// The columns of the arrays `from..from + count` of `c`, concatenated.
pub(crate) fn take<'a, T>(c: &'a Cols<'_, T>, from: usize, count: usize) -> Vec<&'a [T]>
where
    [T]: ToOwned,
{
    c.iter()
        .skip(from)
        .take(count)
        .flatten()
        .map(|s| &**s)
        .collect()
}

/// The single pose of `p` as a core value: a quaternion that is zero or not finite, or a
/// translation that is not finite, is a `ValueError`.
macro_rules! one_pose {
    ($p:expr, $T:ty, $rc:ident) => {{
        let mut v: Vec<$T> = Vec::new();
        for a in &$p.arrs {
            v.extend(crate::array::element::<$T>(a)?);
        }
        let q = (v.len() == 7)
            .then(|| $rc::quat::UnitQuat::try_from_wxyz(v[3], v[4], v[5], v[6]))
            .flatten();
        match q {
            Some(q) if v[..3].iter().all(|x| x.is_finite()) => {
                Ok($rc::se3::Se3::new($rc::Vec3::new(v[0], v[1], v[2]), q))
            }
            _ => Err(PyValueError::new_err(
                "the pose is not a rigid motion: its translation must be finite and its \
                 quaternion finite and not zero (CONVENTIONS.md)",
            )),
        }
    }};
}
pub(crate) use one_pose;

/// The products a ∘ b of poses, row by row (`Se3::compose` = `oplus`: apply b first;
/// world-from-a · a-from-b = world-from-b; `(p_a + R_a p_b, q_a q_b)`).
///
/// a, b: (N, 7) or (t, q) tuples, or one pose ((7,) or ((3,), (4,))) broadcast against the
/// other's rows (a broadcast pose that is not finite, or whose quaternion is zero, is a
/// ValueError). Returns (N, 7) of the dtype of the inputs, in the memory order of the first
/// batch operand's (first) array.
#[pyfunction]
#[pyo3(signature = (a, b, *, out=None, threads=None))]
pub fn compose<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = pose(a, "a")?;
    let b = pose(b, "b")?;
    let dt = same_dtype(&[a.head(), b.head()])?;
    widths!(dt, T, rb, rc, {
        match (a.single, b.single) {
            (true, false) => {
                let g = one_pose!(a, T, rc)?;
                let ins: Vec<&Arr<'_>> = b.arrs.iter().collect();
                let nb = ins.len();
                map::<T>(py, &ins, out, Kind::V(7), threads, move |c, o, par| {
                    let s = vref!(
                        rb::PosesRef<'_>,
                        take(c, 0, nb),
                        [a0, a1, a2, a3, a4, a5, a6]
                    )?;
                    let d = vmut!(rb::PosesMut<'_>, o, [a0, a1, a2, a3, a4, a5, a6])?;
                    rb::se3::compose_one_left(g, s, d, par).map_err(|e| e.to_string())
                })
            }
            (false, true) => {
                let g = one_pose!(b, T, rc)?;
                let ins: Vec<&Arr<'_>> = a.arrs.iter().collect();
                let na = ins.len();
                map::<T>(py, &ins, out, Kind::V(7), threads, move |c, o, par| {
                    let s = vref!(
                        rb::PosesRef<'_>,
                        take(c, 0, na),
                        [a0, a1, a2, a3, a4, a5, a6]
                    )?;
                    let d = vmut!(rb::PosesMut<'_>, o, [a0, a1, a2, a3, a4, a5, a6])?;
                    rb::se3::compose_one_right(s, g, d, par).map_err(|e| e.to_string())
                })
            }
            _ => {
                let ins: Vec<&Arr<'_>> = a.arrs.iter().chain(&b.arrs).collect();
                let na = a.arrs.len();
                let nb = b.arrs.len();
                map::<T>(py, &ins, out, Kind::V(7), threads, move |c, o, par| {
                    let sa = vref!(
                        rb::PosesRef<'_>,
                        take(c, 0, na),
                        [a0, a1, a2, a3, a4, a5, a6]
                    )?;
                    let sb = vref!(
                        rb::PosesRef<'_>,
                        take(c, na, nb),
                        [a0, a1, a2, a3, a4, a5, a6]
                    )?;
                    let d = vmut!(rb::PosesMut<'_>, o, [a0, a1, a2, a3, a4, a5, a6])?;
                    rb::se3::compose(sa, sb, d, par).map_err(|e| e.to_string())
                })
            }
        }
    })
}

/// The inverse of each pose: `(−Rᵀp, q⁻¹)`, body-from-world (`Se3::inverse`).
/// poses: (N, 7), (7,) or a (t, q) tuple. Returns (N, 7).
#[pyfunction]
#[pyo3(signature = (poses, *, out=None, threads=None))]
pub fn inverse<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = pose(poses, "poses")?;
    let ins: Vec<&Arr<'_>> = p.arrs.iter().collect();
    let np = ins.len();
    widths!(p.head().dtype, T, rb, rc, {
        map::<T>(py, &ins, out, Kind::V(7), threads, move |c, o, par| {
            let s = vref!(
                rb::PosesRef<'_>,
                take(c, 0, np),
                [a0, a1, a2, a3, a4, a5, a6]
            )?;
            let d = vmut!(rb::PosesMut<'_>, o, [a0, a1, a2, a3, a4, a5, a6])?;
            rb::se3::inverse(s, d, par).map_err(|e| e.to_string())
        })
    })
}

/// The exponential of each twist ζ = (v, ω): `[exp(ω̂), J(ω) v; 0, 1]` with the left Jacobian
/// of SO(3) (`Se3::exp`; every θ accepted).
///
/// twists: (N, 6) or (6,) (vx, vy, vz, wx, wy, wz). Returns (N, 7) poses (tx..qz).
#[pyfunction]
#[pyo3(signature = (twists, *, out=None, threads=None))]
pub fn exp<'py>(
    py: Python<'py>,
    twists: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(twists, "twists", Kind::V(6), true)?;
    unary!(py, a, out, threads, Kind::V(7),
        TwistsRef [vx, vy, vz, wx, wy, wz] => PosesMut [a0, a1, a2, a3, a4, a5, a6], se3::exp)
}

/// The logarithm of each pose: ω = log(R) with θ ∈ [0, π], v = J(ω)⁻¹ p (`Se3::log`), so
/// `exp(log g) = g`.
///
/// poses: (N, 7), (7,) or a (t, q) tuple. Returns (N, 6) twists (vx, vy, vz, wx, wy, wz).
#[pyfunction]
#[pyo3(signature = (poses, *, out=None, threads=None))]
pub fn log<'py>(
    py: Python<'py>,
    poses: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let p = pose(poses, "poses")?;
    let ins: Vec<&Arr<'_>> = p.arrs.iter().collect();
    let np = ins.len();
    widths!(p.head().dtype, T, rb, rc, {
        map::<T>(py, &ins, out, Kind::V(6), threads, move |c, o, par| {
            let s = vref!(
                rb::PosesRef<'_>,
                take(c, 0, np),
                [a0, a1, a2, a3, a4, a5, a6]
            )?;
            let d = vmut!(rb::TwistsMut<'_>, o, [vx, vy, vz, wx, wy, wz])?;
            rb::se3::log(s, d, par).map_err(|e| e.to_string())
        })
    })
}

/// Registers the functions of `rigid.se3`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(compose, m)?)?;
    m.add_function(wrap_pyfunction!(inverse, m)?)?;
    m.add_function(wrap_pyfunction!(exp, m)?)?;
    m.add_function(wrap_pyfunction!(log, m)?)?;
    Ok(())
}
