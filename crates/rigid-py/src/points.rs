//! `rigid.points`: points `(N, 3)` moved by poses or rotated by rotations (the `act` kernels
//! of `rigid_batch::{f32,f64}::{se3, quat, so3}` under the user's names).

use crate::array::{Arr, Elem, Kind, array, map, output, run, same_dtype, widths, write};
use crate::func::binding;
use crate::se3::pose;
use numpy::PyUntypedArrayMethods;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rigid_batch::Par;

/// The module docstring.
pub(crate) const DOC: &str = "Points (N, 3) (x, y, z) moved by poses (world-from-body: \
s_W = R s_B + p) or rotated (s_W = R s_B) (CONVENTIONS.md). One pose or rotation is broadcast \
over every point; a batch of N is applied row by row. float32 stays float32, float64 stays \
float64. NaN points stay NaN. One pose or rotation over C-ordered points goes through the \
interleaved kernels (no copy at all).";

/// The error of a broadcast operand that is not a rotation or pose.
fn not_a(what: &str) -> PyErr {
    PyValueError::new_err(format!(
        "{what} (CONVENTIONS.md \"One policy for bad rotations\")"
    ))
}

/// One transform of every point, through the interleaved kernel when `points` and the output
/// are C-ordered (no copy at all), else through the SoA kernel `soa` over columns.
fn broadcast<'py, T: Elem>(
    py: Python<'py>,
    pts: &Arr<'py>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    inter: impl FnOnce(&[T], &mut [T], Par) -> Result<(), String> + Send,
    soa: impl Fn(
        &mut crate::views::In<'_, '_, T>,
        &mut crate::views::Out<'_, T>,
        Par,
    ) -> Result<(), String>
    + Sync,
) -> PyResult<Bound<'py, PyAny>> {
    let o = output::<T>(py, out, Kind::V(3), pts.n, pts.single, pts.fortran)?;
    if !pts.fortran && o.is_c_contiguous() {
        let r = pts.read::<T>()?;
        let src = r
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("points: {e}")))?;
        let mut w = write(&o)?;
        let dst = w
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
        run(py, threads, pts.n, move |par| inter(src, dst, par))?;
        return Ok(o.into_any());
    }
    map::<T>(
        py,
        &[pts],
        Some(o.as_any()),
        Kind::V(3),
        threads,
        |i, o, _, par| soa(i, o, par),
    )
}

/// One core value `g` acting on every point: `$m::act_one_interleaved` over C-ordered points
/// and output, else `$m::act_one` over columns.
macro_rules! one_act {
    ($py:expr, $pts:expr, $out:expr, $threads:expr, $g:expr, $($m:ident)::+) => {{
        let g = $g;
        broadcast::<T>(
            $py,
            &$pts,
            $out,
            $threads,
            move |s, d, par| {
                $($m)::+::act_one_interleaved(g, s, 3, 0, d, 3, 0, par).map_err(|e| e.to_string())
            },
            move |i, o, par| $($m)::+::act_one(g, i.next()?, o.next()?, par).map_err(|e| e.to_string()),
        )
    }};
}

binding! {
    /// Moves points by poses: `s_W = R(q) s_B + p` (`Se3::act`).
    ///
    /// pose: one pose ((7,) or a ((3,), (4,)) tuple), applied to every point (`se3::act_one`; a
    /// pose that is not finite or whose quaternion is zero is a ValueError), or (N, 7) / a
    /// ((N, 3), (N, 4)) tuple, pose i applied to point i (`se3::act`; a bad pose row gives a NaN
    /// row). points: (N, 3) or (3,), the dtype of the pose. Returns (N, 3) in the memory order of
    /// `points`, or into `out`. Copies: a C-ordered `points` with a C-ordered output under one pose
    /// goes through `se3::act_one_interleaved` (no copy), N poses as a C-ordered (N, 7) array
    /// through `interleaved::se3_act` (no copy); F-ordered points are three contiguous columns
    /// (no copy); otherwise C-ordered arrays are de-interleaved piece by piece.
    fn transform[py, out, threads](pose, points) -> Bound<'py, PyAny> {
        let p = self::pose(pose, "pose")?;
        let pts = array(points, "points", Kind::V(3), true)?;
        let dt = same_dtype(&[p.head(), &pts])?;
        widths!(dt, T, rb, rc, {
            if p.single {
                let mut v: Vec<T> = Vec::new();
                for a in &p.arrs {
                    v.extend(a.element::<T>()?);
                }
                let q = rc::quat::UnitQuat::try_from_wxyz(v[3], v[4], v[5], v[6])
                    .filter(|_| v[..3].iter().all(|x| x.is_finite()))
                    .ok_or_else(|| {
                        not_a(
                            "the pose is not a rigid motion: its translation must be finite and \
                             its quaternion finite and not zero",
                        )
                    })?;
                let g = rc::se3::Se3::new(rc::Vec3::new(v[0], v[1], v[2]), q);
                return one_act!(py, pts, out, threads, g, rb::se3);
            }
            let mut ins: Vec<&Arr<'_>> = p.arrs.iter().collect();
            ins.push(&pts);
            crate::array::same_rows(&ins)?;
            let job = rows_job(&ins, out, threads)?;
            if ins.len() == 2 {
                // Poses as one (N, 7) array: its records are the interleaved kernel's.
                let inter = |s: &[&[T]], d: &mut [T], par: rigid_batch::Par| match s {
                    [gs, ps] => rb::interleaved::se3_act(gs, ps, d, par).map_err(|e| e.to_string()),
                    _ => Err("internal error: operand count".to_string()),
                };
                if let Some(o) = crate::chunked::direct::<T>(py, &ins, &job, inter)? {
                    return Ok(o);
                }
            }
            crate::array::call::<T>(py, &ins, job, None, |i, o, _, par| {
                rb::se3::act(i.next()?, i.next()?, o.next()?, par).map_err(|e| e.to_string())
            })
        })
    }
}

binding! {
    /// Rotates points: `s_W = R s_B` (`UnitQuat::act`, `So3::act`).
    ///
    /// rotation: one unit quaternion (4,) (w, x, y, z; normalised; zero or not finite is a
    /// ValueError) or one rotation matrix (3, 3) (row-major; it must be a rotation within 64 ε,
    /// else ValueError), applied to every point (`quat::act_one`, `so3::act_one`); or (N, 4)
    /// quaternions, quaternion i applied to point i (`quat::act`; a bad row gives a NaN row).
    /// points: (N, 3) or (3,), the dtype of the rotation. Returns (N, 3) in the memory order of
    /// `points`, or into `out`. Copies: one quaternion over C-ordered points and output goes
    /// through `quat::act_one_interleaved` (no copy), N quaternions with C-ordered points and
    /// output through `interleaved::quat_act` (no copy); F-ordered points are three contiguous
    /// columns (no copy); otherwise C-ordered arrays are de-interleaved piece by piece.
    fn rotate[py, out, threads](rotation, points) -> Bound<'py, PyAny> {
        let pts = array(points, "points", Kind::V(3), true)?;
        let ndim = rotation
            .getattr("ndim")
            .ok()
            .and_then(|d| d.extract::<usize>().ok());
        let shape: Option<Vec<usize>> = rotation
            .getattr("shape")
            .ok()
            .and_then(|s| s.extract().ok());
        if ndim == Some(2) && shape.as_deref().is_some_and(|s| s == [3, 3]) {
            let r = array(rotation, "rotation", Kind::M, true)?;
            let dt = same_dtype(&[&r, &pts])?;
            return widths!(dt, T, rb, rc, {
                let v = r.element::<T>()?;
                let rows = [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]];
                let g = rc::so3::So3::try_from_rows(rows).ok_or_else(|| {
                    not_a(
                        "rotation is not a rotation matrix: it must be finite, orthogonal within \
                         64 ε and have det > 0",
                    )
                })?;
                map::<T>(py, &[&pts], out, Kind::V(3), threads, |i, o, _, par| {
                    rb::so3::act_one(g, i.next()?, o.next()?, par).map_err(|e| e.to_string())
                })
            });
        }
        if ndim == Some(3) {
            return Err(PyTypeError::new_err(
                "rotation: per-point matrices (N, 3, 3) are not taken; convert them with \
                 rigid.quat.from_mats first",
            ));
        }
        let q = array(rotation, "rotation", Kind::V(4), true)?;
        let dt = same_dtype(&[&q, &pts])?;
        widths!(dt, T, rb, rc, {
            if q.single {
                let v = q.element::<T>()?;
                let g = rc::quat::UnitQuat::try_from_wxyz(v[0], v[1], v[2], v[3]).ok_or_else(|| {
                    not_a("rotation is not a rotation: a quaternion must be finite and not zero")
                })?;
                return one_act!(py, pts, out, threads, g, rb::quat);
            }
            crate::array::same_rows(&[&q, &pts])?;
            let ins = [&q, &pts];
            let job = rows_job(&ins, out, threads)?;
            let inter = |s: &[&[T]], d: &mut [T], par: rigid_batch::Par| match s {
                [qs, ps] => rb::interleaved::quat_act(qs, ps, d, par).map_err(|e| e.to_string()),
                _ => Err("internal error: operand count".to_string()),
            };
            if let Some(o) = crate::chunked::direct::<T>(py, &ins, &job, inter)? {
                return Ok(o);
            }
            crate::array::call::<T>(py, &ins, job, None, |i, o, _, par| {
                rb::quat::act(i.next()?, i.next()?, o.next()?, par).map_err(|e| e.to_string())
            })
        })
    }
}

/// The element-wise job of a call giving points `(N, 3)` from `inputs`.
fn rows_job<'a, 'py>(
    inputs: &[&Arr<'py>],
    out: Option<&'a Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<crate::array::Job<'a, 'py>> {
    Ok(crate::array::Job {
        out,
        shape: crate::array::shape_of(inputs, Kind::V(3))?,
        threads,
        mode: crate::chunked::Mode::Rows,
    })
}

/// Registers the functions of `rigid.points`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    crate::func::register!(m, [transform, rotate])
}
