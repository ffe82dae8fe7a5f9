//! `rigid.euler`: Euler Z-Y-X angles `(N, 3)` = `(roll, pitch, yaw)`,
//! `R = R_z(yaw) R_y(pitch) R_x(roll)` (`rigid_batch::{f32,f64}::euler`).

use crate::array::{Elem, Kind, array, map, vmut, vref, widths};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The module docstring.
pub(crate) const DOC: &str = "Euler Z-Y-X angles (N, 3) = (roll, pitch, yaw) in radians, \
R = R_z(yaw) R_y(pitch) R_x(roll): roll first about the body x axis, yaw last about the world z \
axis (rigid_batch::{f32,f64}::euler; CONVENTIONS.md \"Euler angles\"). Extraction gives pitch in \
[-pi/2, pi/2] and roll, yaw in [-pi, pi]; at gimbal lock (|cos pitch| <= 16 eps) roll = 0 and \
yaw takes the whole rotation, and the lock array says so (0 none, 1 pitch +pi/2, 2 pitch -pi/2).";

/// The angles and lock flags of an extraction (`from_quats`, `from_mats`).
fn extract<'py, T: Elem>(
    py: Python<'py>,
    src: &crate::array::Arr<'py>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    k: impl FnOnce(
        &crate::array::Cols<'_, T>,
        Vec<&mut [T]>,
        &mut [u8],
        rigid_batch::Par,
    ) -> Result<(), String>
    + Send,
) -> PyResult<Bound<'py, PyTuple>> {
    let mut lock = vec![0u8; src.n];
    let lk = &mut lock;
    let angles = map::<T>(py, &[src], out, Kind::V(3), threads, move |c, o, par| {
        k(c, o, lk, par)
    })?;
    let lock: Bound<'py, PyAny> = if src.single {
        lock.first()
            .copied()
            .unwrap_or_default()
            .into_pyobject(py)?
            .into_any()
    } else {
        PyArray1::from_vec(py, lock).into_any()
    };
    PyTuple::new(py, [angles, lock])
}

/// Unit quaternions (w, x, y, z; normalised first) to Euler Z-Y-X angles
/// (`EulerZyx::from_quat`; q and −q give the same angles).
///
/// quats: (N, 4) or (4,). Returns `(angles, lock)`: angles (N, 3) (roll, pitch, yaw) of the
/// dtype of `quats` (or into `out`), lock (N,) uint8 (0 none, 1 pitch up, 2 pitch down; an int
/// for one quaternion). A zero or non-finite row gives NaN angles and lock 0.
#[pyfunction]
#[pyo3(signature = (quats, *, out=None, threads=None))]
pub fn from_quats<'py>(
    py: Python<'py>,
    quats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let a = array(quats, "quats", Kind::V(4), true)?;
    widths!(a.dtype, T, rb, rc, {
        extract::<T>(py, &a, out, threads, |c, o, lock, par| {
            let s = vref!(rb::QuatsRef<'_>, c[0], [w, x, y, z])?;
            let mut o = o.into_iter();
            let (roll, pitch, yaw) = (
                o.next().unwrap_or_default(),
                o.next().unwrap_or_default(),
                o.next().unwrap_or_default(),
            );
            rb::euler::from_quats(s, roll, pitch, yaw, lock, par).map_err(|e| e.to_string())
        })
    })
}

/// Rotation matrices (row-major) to Euler Z-Y-X angles (`EulerZyx::from_matrix`: pitch =
/// atan2(−r20, √(r00² + r10²)), never asin; accurate roll near lock).
///
/// mats: (N, 3, 3) or (3, 3). Returns `(angles, lock)` as `from_quats`. A matrix that is not
/// finite or has det ≤ 0 gives NaN angles and lock 0.
#[pyfunction]
#[pyo3(signature = (mats, *, out=None, threads=None))]
pub fn from_mats<'py>(
    py: Python<'py>,
    mats: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let a = array(mats, "mats", Kind::M, true)?;
    widths!(a.dtype, T, rb, rc, {
        extract::<T>(py, &a, out, threads, |c, o, lock, par| {
            let s = vref!(
                rb::MatsRef<'_>,
                c[0],
                [r00, r01, r02, r10, r11, r12, r20, r21, r22]
            )?;
            let mut o = o.into_iter();
            let (roll, pitch, yaw) = (
                o.next().unwrap_or_default(),
                o.next().unwrap_or_default(),
                o.next().unwrap_or_default(),
            );
            rb::euler::from_mats(s, roll, pitch, yaw, lock, par).map_err(|e| e.to_string())
        })
    })
}

/// Euler Z-Y-X angles (roll, pitch, yaw; radians, any values) to unit quaternions
/// `q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)` (`EulerZyx::to_quat`; not re-signed).
///
/// angles: (N, 3) or (3,). Returns (N, 4) (w, x, y, z).
#[pyfunction]
#[pyo3(signature = (angles, *, out=None, threads=None))]
pub fn to_quats<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(angles, "angles", Kind::V(3), true)?;
    widths!(a.dtype, T, rb, rc, {
        map::<T>(py, &[&a], out, Kind::V(4), threads, |c, o, par| {
            let [r, p, y] = [0, 1, 2].map(|j| c[0].get(j).map_or(&[][..], |s| &**s));
            let d = vmut!(rb::QuatsMut<'_>, o, [w, x, y, z])?;
            rb::euler::to_quats(r, p, y, d, par).map_err(|e| e.to_string())
        })
    })
}

/// Euler Z-Y-X angles (roll, pitch, yaw) to rotation matrices `R_z(yaw) R_y(pitch) R_x(roll)`
/// (`EulerZyx::to_matrix`). angles: (N, 3) or (3,). Returns (N, 3, 3) row-major.
#[pyfunction]
#[pyo3(signature = (angles, *, out=None, threads=None))]
pub fn to_mats<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    out: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(angles, "angles", Kind::V(3), true)?;
    widths!(a.dtype, T, rb, rc, {
        map::<T>(py, &[&a], out, Kind::M, threads, |c, o, par| {
            let [r, p, y] = [0, 1, 2].map(|j| c[0].get(j).map_or(&[][..], |s| &**s));
            let d = vmut!(
                rb::MatsMut<'_>,
                o,
                [r00, r01, r02, r10, r11, r12, r20, r21, r22]
            )?;
            rb::euler::to_mats(r, p, y, d, par).map_err(|e| e.to_string())
        })
    })
}

/// Registers the functions of `rigid.euler`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(from_quats, m)?)?;
    m.add_function(wrap_pyfunction!(from_mats, m)?)?;
    m.add_function(wrap_pyfunction!(to_quats, m)?)?;
    m.add_function(wrap_pyfunction!(to_mats, m)?)?;
    Ok(())
}
