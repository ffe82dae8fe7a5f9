//! `rigid.euler`: Euler angles `(N, 3)`: Z-Y-X `(roll, pitch, yaw)` by default, or any of the
//! 24 sequences named as scipy names them (`rigid_batch::{f32,f64}::euler`,
//! `euler::sequence`).

use crate::array::{Arr, Job, Kind, array, call, widths};
use crate::chunked::Mode;
use crate::func::register;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rigid_core::EulerSequence;

/// The module docstring.
pub(crate) const DOC: &str = "Euler angles (N, 3) in radians (rigid_batch::{f32,f64}::euler; \
CONVENTIONS.md \"Euler angles\"). Without seq: Z-Y-X (roll, pitch, yaw), \
R = R_z(yaw) R_y(pitch) R_x(roll), extraction giving pitch in [-pi/2, pi/2] and roll, yaw in \
[-pi, pi]. With seq: one of the 24 sequences as scipy names them, upper case intrinsic (\"XYZ\" \
with [a, b, c] is R_x(a) R_y(b) R_z(c)), lower case extrinsic (\"xyz\" with [a, b, c] is \
R_z(c) R_y(b) R_x(a)), the angles in the order of the sequence as written; extraction gives the \
first and third wrapped to [-pi, pi) and the second in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] \
(proper). At gimbal lock (|cos| of a Tait-Bryan middle angle, |sin| of a proper one, <= 16 eps) \
the third angle (roll for Z-Y-X) is 0, the first takes the whole rotation, and the lock array \
says so (0 none, 1 middle angle at its upper end, 2 at its lower end): no warning, no NaN.";

/// The sequence named `seq`, or a `ValueError`.
fn sequence(seq: Option<&str>) -> PyResult<Option<EulerSequence>> {
    seq.map(|s| {
        EulerSequence::parse(s).ok_or_else(|| {
            PyValueError::new_err(format!(
                "seq {s:?} is not an Euler sequence: three axes of x, y, z, no two consecutive \
                 equal, all upper case (intrinsic) or all lower case (extrinsic), e.g. \"ZYX\" \
                 or \"xyz\" (CONVENTIONS.md \"Euler angles\")"
            ))
        })
    })
    .transpose()
}

/// The options of one `rigid.euler` call: matrices (else quaternions), the sequence, `out`
/// and `threads`.
struct Opts<'a, 'py> {
    mats: bool,
    seq: Option<&'a str>,
    out: Option<&'a Bound<'py, PyAny>>,
    threads: Option<usize>,
}

impl<'a, 'py> Opts<'a, 'py> {
    /// The parsed sequence and the element-wise job of `a` into `okind` elements.
    fn job(&self, a: &Arr<'py>, okind: Kind) -> PyResult<(Option<EulerSequence>, Job<'a, 'py>)> {
        let job = Job::of(&[a], okind, self.out, self.threads, Mode::Rows)?;
        Ok((sequence(self.seq)?, job))
    }
}

/// Angles and lock flags of quaternions (`mats = false`) or matrices.
fn extract<'py>(
    py: Python<'py>,
    src: &Bound<'py, PyAny>,
    o: Opts<'_, 'py>,
) -> PyResult<Bound<'py, PyTuple>> {
    let a = if o.mats {
        array(src, "mats", Kind::M, true)?
    } else {
        array(src, "quats", Kind::V(4), true)?
    };
    let (seq, job) = o.job(&a, Kind::V(3))?;
    let mats = o.mats;
    let mut lock = vec![0u8; a.n];
    let angles = widths!(a.dtype, T, rb, rc, {
        call::<T>(py, &[&a], job, Some(&mut lock), |i, o, lock, par| {
            let [a0, a1, a2]: [&mut [T]; 3] = [o.next()?, o.next()?, o.next()?];
            let r = match (seq, mats) {
                (None, false) => rb::euler::from_quats(i.next()?, a0, a1, a2, lock, par),
                (None, true) => rb::euler::from_mats(i.next()?, a0, a1, a2, lock, par),
                (Some(s), false) => {
                    rb::euler::sequence::from_quats(s, i.next()?, a0, a1, a2, lock, par)
                }
                (Some(s), true) => {
                    rb::euler::sequence::from_mats(s, i.next()?, a0, a1, a2, lock, par)
                }
            };
            r.map_err(|e| e.to_string())
        })
    })?;
    let lock: Bound<'py, PyAny> = if a.single {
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

/// Angles to quaternions (`mats = false`) or matrices.
fn build<'py>(
    py: Python<'py>,
    angles: &Bound<'py, PyAny>,
    o: Opts<'_, 'py>,
) -> PyResult<Bound<'py, PyAny>> {
    let a = array(angles, "angles", Kind::V(3), true)?;
    let mats = o.mats;
    let (seq, job) = o.job(&a, if mats { Kind::M } else { Kind::V(4) })?;
    widths!(a.dtype, T, rb, rc, {
        call::<T>(py, &[&a], job, None, |i, o, _, par| {
            let [a0, a1, a2]: [&[T]; 3] = [i.next()?, i.next()?, i.next()?];
            let r = match (seq, mats) {
                (None, false) => rb::euler::to_quats(a0, a1, a2, o.next()?, par),
                (None, true) => rb::euler::to_mats(a0, a1, a2, o.next()?, par),
                (Some(s), false) => rb::euler::sequence::to_quats(s, a0, a1, a2, o.next()?, par),
                (Some(s), true) => rb::euler::sequence::to_mats(s, a0, a1, a2, o.next()?, par),
            };
            r.map_err(|e| e.to_string())
        })
    })
}

/// One binding of `rigid.euler`: its argument, its result and which of [`extract`] / [`build`]
/// (quaternions or matrices) it calls.
macro_rules! euler_fn {
    ($(#[$doc:meta])* $name:ident($arg:ident) -> $R:ty = $how:ident($mats:expr)) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = ($arg, seq=None, *, out=None, threads=None))]
        pub fn $name<'py>(
            py: Python<'py>,
            $arg: &Bound<'py, PyAny>,
            seq: Option<&str>,
            out: Option<&Bound<'py, PyAny>>,
            threads: Option<usize>,
        ) -> PyResult<$R> {
            let o = Opts {
                mats: $mats,
                seq,
                out,
                threads,
            };
            $how(py, $arg, o)
        }
    };
}

euler_fn! {
    /// Unit quaternions (w, x, y, z; normalised first) to Euler angles; q and −q give the same
    /// angles (`EulerZyx::from_quat`, or `euler::sequence::from_quats` with `seq`).
    ///
    /// quats: (N, 4) or (4,). seq: None (Z-Y-X, columns roll, pitch, yaw) or one of the 24
    /// sequences ("XYZ" intrinsic, "xyz" extrinsic, …; angles in the order written, as scipy's
    /// `Rotation.as_euler(seq)`). Returns `(angles, lock)`: angles (N, 3) of the dtype of `quats`
    /// (or into `out`), lock (N,) uint8 (0 none, 1 upper, 2 lower end of the middle angle; an int
    /// for one quaternion). A zero or non-finite row gives NaN angles and lock 0.
    from_quats(quats) -> Bound<'py, PyTuple> = extract(false)
}

euler_fn! {
    /// Rotation matrices (row-major) to Euler angles (`EulerZyx::from_matrix`: pitch =
    /// atan2(−r20, √(r00² + r10²)), never asin; or `euler::sequence::from_mats` with `seq`,
    /// through the canonical quaternion).
    ///
    /// mats: (N, 3, 3) or (3, 3); seq as `from_quats`. Returns `(angles, lock)` as `from_quats`.
    /// A matrix that is not finite or has det ≤ 0 gives NaN angles and lock 0.
    from_mats(mats) -> Bound<'py, PyTuple> = extract(true)
}

euler_fn! {
    /// Euler angles (radians, any values) to unit quaternions: without seq
    /// `q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)` from (roll, pitch, yaw) (`EulerZyx::to_quat`), with
    /// seq the sequence's product (`euler::sequence::to_quats`, scipy's
    /// `Rotation.from_euler(seq)`); not re-signed. angles: (N, 3) or (3,). Returns (N, 4).
    to_quats(angles) -> Bound<'py, PyAny> = build(false)
}

euler_fn! {
    /// Euler angles to rotation matrices: without seq `R_z(yaw) R_y(pitch) R_x(roll)` from
    /// (roll, pitch, yaw) (`EulerZyx::to_matrix`), with seq the sequence's product
    /// (`euler::sequence::to_mats`). angles: (N, 3) or (3,). Returns (N, 3, 3) row-major.
    to_mats(angles) -> Bound<'py, PyAny> = build(true)
}

/// Registers the functions of `rigid.euler`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(m, [from_quats, from_mats, to_quats, to_mats])
}
