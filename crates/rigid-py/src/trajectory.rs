//! `rigid.trajectory`: operations on a sequence of poses or quaternions that have no
//! one-element counterpart (`rigid_batch::{f32,f64}::trajectory`): relative motions, running
//! products (parallel prefix scans), integration of angular velocities, sampling at f64 time
//! stamps and de-skewing points.

use crate::array::{Arr, Dtype, Elem, Job, Kind, Shape, array, call, same_dtype, widths};
use crate::chunked::Mode;
use crate::func::{Spec, binding, choice, kernels, operands, register};
use crate::se3::pose;
use crate::views::{In, Out};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use rigid_batch::Par;
use rigid_batch::{Frame, OutOfRange};

/// The module docstring.
pub(crate) const DOC: &str = "Trajectories (rigid_batch::{f32,f64}::trajectory; \
CONVENTIONS.md \"SE(3)\", \"Time stamps\"): poses (N, 7) (tx, ty, tz, qw, qx, qy, qz) \
world-from-body or (t, q) tuples, quaternions (N, 4) (w, x, y, z). Time stamps are float64 \
seconds whatever the dtype of the poses (an f32 Unix time has a resolution of 128 s). The scans \
are parallel and give the same bits for every thread count.";

kernels! {
    /// Relative motions of a trajectory: `out[0] = x_0`, `out[k] = x_k ⊖ x_(k−1) =
    /// x_(k−1)⁻¹ x_k`, the motion from k−1 to k in the frame of k−1 (`trajectory::relative`).
    /// poses: (N, 7) or (t, q). Returns (N, 7); `accumulate` inverts it to rounding.
    [whole] fn relative(poses: Pose) -> Pose = trajectory::relative;
    /// Cumulative composition: row k becomes `r_0 r_1 ⋯ r_k` (from relative motions back to
    /// world-from-body poses; `trajectory::accumulate`, a parallel blocked prefix scan; every
    /// output quaternion unit to rounding). poses: (N, 7) or (t, q). Returns (N, 7).
    [whole] fn accumulate(poses: Pose) -> Pose = trajectory::accumulate;
}

/// One optional quaternion argument as a rotation (`None` stays `None`).
fn unit<'py, T: crate::array::Elem>(
    q: Option<&Bound<'py, PyAny>>,
    name: &'static str,
    dt: Dtype,
) -> PyResult<Option<[T; 4]>> {
    let Some(q) = q else { return Ok(None) };
    let a = array(q, name, Kind::V(4), true)?;
    if a.dtype != dt || !a.single {
        return Err(PyTypeError::new_err(format!(
            "{name} must be one quaternion (4,) of the dtype of the batch"
        )));
    }
    let v = a.element::<T>()?;
    let f: Vec<f64> = v.iter().map(|&x| x.into()).collect();
    if f.iter().all(|x| x.is_finite()) && f.iter().any(|&x| x != 0.0) {
        Ok(Some([v[0], v[1], v[2], v[3]]))
    } else {
        Err(PyValueError::new_err(format!(
            "{name} is not a rotation: a quaternion must be finite and not zero (CONVENTIONS.md)"
        )))
    }
}

binding! {
    /// The running products of quaternions: `q_k ← q_0 q_1 ⋯ q_k` (or with `reversed`,
    /// `q_k ⋯ q_1 q_0`), each then times `init` on the left (resp. right; identity when None)
    /// (`trajectory::quat_product_scan_in_place`, run on a copy).
    ///
    /// quats: (N, 4) (w, x, y, z). init: None or one (4,) quaternion of the same dtype (zero or not
    /// finite: ValueError). Returns (N, 4), each row unit to rounding.
    fn quat_product_scan[py, out, threads](quats; reversed: bool = false, init: Option<&Bound<'py, PyAny>> = None) -> Bound<'py, PyAny> {
        let a = array(quats, "quats", Kind::V(4), false)?;
        let job = Job::of(&[&a], Kind::V(4), out, threads, Mode::Whole)?;
        widths!(a.dtype, T, rb, rc, {
            let init = unit::<T>(init, "init", a.dtype)?
                .and_then(|v| rc::quat::UnitQuat::try_from_wxyz(v[0], v[1], v[2], v[3]));
            call::<T>(py, &[&a], job, None, |i, o, _, par| {
                let q = o.next_copy(i.all())?;
                rb::trajectory::quat_product_scan_in_place(q, reversed, init, par);
                Ok(())
            })
        })
    }
}

binding! {
    /// Integrates angular velocities ω_k (rad/s), each constant over its step dt_k, into
    /// orientations: `q_k = exp([0, ω_k dt_k/2]) ∘ q_(k−1)` (frame "world") or
    /// `q_(k−1) ∘ exp([0, ω_k dt_k/2])` ("body", a gyroscope), `q_(−1) = q0`
    /// (`trajectory::integrate_angular_velocity`).
    ///
    /// omega: (N, 3); dt: (N,) seconds or one number, of omega's dtype; q0: None (identity) or one
    /// (4,) quaternion. Returns (N, 4).
    fn integrate_angular_velocity[py, out, threads](omega, dt; frame: &str = "world", q0: Option<&Bound<'py, PyAny>> = None) -> Bound<'py, PyAny> {
        let fr = choice(
            "frame",
            frame,
            &[("world", Frame::World), ("body", Frame::Body)],
        )?;
        let arrs = operands(&[(omega, "omega", Spec::Vec3), (dt, "dt", Spec::Scalar)])?;
        let refs: Vec<&Arr<'py>> = arrs.iter().collect();
        let dtype = same_dtype(&refs)?;
        let job = Job::of(&refs, Kind::V(4), out, threads, Mode::Whole)?;
        widths!(dtype, T, rb, rc, {
            let q0 = unit::<T>(q0, "q0", dtype)?
                .and_then(|v| rc::quat::UnitQuat::try_from_wxyz(v[0], v[1], v[2], v[3]));
            call::<T>(py, &refs, job, None, |i, o, _, par| {
                let (w, dt) = (i.next()?, i.next()?);
                rb::trajectory::integrate_angular_velocity(w, dt, fr, q0, o.next()?, par)
                    .map_err(|e| e.to_string())
            })
        })
    }
}

/// A time-stamp column: (N,) float64, contiguous.
fn times<'py>(obj: &Bound<'py, PyAny>, name: &'static str) -> PyResult<Arr<'py>> {
    let a = array(obj, name, Kind::S, false)?;
    if a.dtype != Dtype::F64 {
        return Err(PyTypeError::new_err(format!(
            "{name} must be float64 seconds (time stamps are f64 in every width: CONVENTIONS.md \
             \"Time stamps\"), got float32"
        )));
    }
    Ok(a)
}

/// The checked arguments of `sample` and `deskew`.
struct Timed<'py> {
    oor: OutOfRange,
    traj_times: Arr<'py>,
    times: Arr<'py>,
    traj: crate::se3::Pose<'py>,
}

/// Checks the arguments of `sample` and `deskew`.
fn timed<'py>(
    traj_times: &Bound<'py, PyAny>,
    traj: &Bound<'py, PyAny>,
    times: &Bound<'py, PyAny>,
    out_of_range: &str,
) -> PyResult<Timed<'py>> {
    let oor = choice(
        "out_of_range",
        out_of_range,
        &[("error", OutOfRange::Error), ("clamp", OutOfRange::Clamp)],
    )?;
    let traj = pose(traj, "traj")?;
    if traj.single {
        return Err(PyTypeError::new_err(
            "traj must be a batch of poses: (M, 7) or ((M, 3), (M, 4))",
        ));
    }
    Ok(Timed {
        oor,
        traj_times: self::times(traj_times, "traj_times")?,
        times: self::times(times, "times")?,
        traj,
    })
}

impl<'py> Timed<'py> {
    /// Runs `kern(traj_times, times, out_of_range, inputs, output, par)` over the trajectory
    /// (and `points`) into `(n, okind)`, in the order of `order`.
    fn run<T: Elem>(
        &self,
        py: Python<'py>,
        points: Option<&Arr<'py>>,
        out: Option<&Bound<'py, PyAny>>,
        threads: Option<usize>,
        kern: impl Fn(
            &[f64],
            &[f64],
            OutOfRange,
            &mut In<'_, '_, T>,
            &mut Out<'_, T>,
            Par,
        ) -> Result<(), String>
        + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut refs: Vec<&Arr<'py>> = self.traj.arrs.iter().collect();
        let order = points.unwrap_or(self.traj.head());
        if let Some(p) = points {
            same_dtype(&[self.traj.head(), p])?;
            refs.push(p);
        }
        let okind = if points.is_some() {
            Kind::V(3)
        } else {
            Kind::V(7)
        };
        let shape = Shape {
            kind: okind,
            n: self.times.n,
            single: false,
            fortran: order.fortran && order.n > 1,
        };
        let job = Job {
            out,
            shape,
            threads,
            mode: Mode::Whole,
        };
        let (rt, rm) = (self.traj_times.read::<f64>()?, self.times.read::<f64>()?);
        let (st, sm) = (slice(&rt, "traj_times")?, slice(&rm, "times")?);
        let oor = self.oor;
        call::<T>(py, &refs, job, None, |i, o, _, par| {
            kern(st, sm, oor, i, o, par)
        })
    }
}

/// The data of a float64 time column (borrowed for the call).
fn slice<'a>(r: &'a numpy::PyReadonlyArrayDyn<'_, f64>, name: &str) -> PyResult<&'a [f64]> {
    r.as_slice()
        .map_err(|e| PyValueError::new_err(format!("{name} is not contiguous: {e}")))
}

binding! {
    /// Samples a timed trajectory at `times`: the pose at each time, interpolated between the
    /// bracketing trajectory poses k, k+1 with u = (t − t_k)/(t_(k+1) − t_k) computed in f64:
    /// rotation by slerp (shorter arc), translation linear (`trajectory::sample`; not along the
    /// screw, the usual LiDAR/IMU convention).
    ///
    /// traj_times: (M,) float64, finite and strictly ascending; traj: (M, 7) or (t, q); times: (N,)
    /// float64. out_of_range: "error" (a time outside [t_first, t_last] or NaN is a ValueError
    /// naming its row) or "clamp" (the end pose). Returns (N, 7) of the dtype of traj.
    fn sample[py, out, threads](traj_times, traj, times; out_of_range: &str = "error") -> Bound<'py, PyAny> {
        let t = timed(traj_times, traj, times, out_of_range)?;
        widths!(t.traj.head().dtype, T, rb, rc, {
            t.run::<T>(py, None, out, threads, |tt, tm, oor, i, o, par| {
                rb::trajectory::sample(tt, i.next()?, tm, o.next()?, oor, par)
                    .map_err(|e| e.to_string())
            })
        })
    }
}

binding! {
    /// De-skews a point cloud: each body-frame point s_i, taken at `times[i]`, mapped to the world
    /// frame by the trajectory pose at its own time, `R(t_i) s_i + p(t_i)`, the pose interpolated
    /// as `sample` does (`trajectory::deskew`). NaN points stay NaN.
    ///
    /// traj_times: (M,) float64 ascending; traj: (M, 7) or (t, q); points: (N, 3) of traj's dtype;
    /// times: (N,) float64; out_of_range as `sample`. Returns (N, 3) in the order of points.
    fn deskew[py, out, threads](traj_times, traj, points, times; out_of_range: &str = "error") -> Bound<'py, PyAny> {
        let t = timed(traj_times, traj, times, out_of_range)?;
        let pts = array(points, "points", Kind::V(3), false)?;
        if pts.n != t.times.n {
            return Err(PyValueError::new_err(format!(
                "points has {} rows, times has {} (one time per point)",
                pts.n, t.times.n
            )));
        }
        widths!(pts.dtype, T, rb, rc, {
            t.run::<T>(py, Some(&pts), out, threads, |tt, tm, oor, i, o, par| {
                let (traj, pts) = (i.next()?, i.next()?);
                rb::trajectory::deskew(tt, traj, pts, tm, o.next()?, oor, par)
                    .map_err(|e| e.to_string())
            })
        })
    }
}

/// Registers the functions of `rigid.trajectory`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    register!(
        m,
        [
            relative,
            accumulate,
            quat_product_scan,
            integrate_angular_velocity,
            sample,
            deskew
        ]
    )
}
