//! `rigid deskew`: every point of a scan moved by the pose of a timed trajectory at the point's
//! own time stamp, `p' = T(t_i) p_i` (slerp of the rotation, linear translation: the batch
//! kernel `trajectory::deskew`).

use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type};
use arrow_array::{Array, ArrayRef};
use arrow_schema::{DataType, Schema};
use rigid_arrow::{
    FloatBufs, FloatSlices, FloatType, FloatVecs, Role, check_unique_name, describe_columns,
    find_role, replace_role,
};
use rigid_batch::{OutOfRange, Par};

use super::at;
use crate::common::{
    CliError, Ctx, Invalid, Res, geo_plan, narrow, open, read_role, role_label, row_error,
    slices_to_f64, stream,
};
use crate::ops::OpError;

/// The most poses TRAJ may hold: it is read whole (about 200 bytes a pose with the kernel's
/// segment table: 4 Mi poses are under 1 GiB).
pub const MAX_TRAJECTORY_POSES: usize = 1 << 22;

/// The options of `rigid deskew`.
#[derive(Clone, Copy, Debug)]
pub struct Options<'a> {
    /// `--time COL`: the points' time stamps (seconds, Float32 or Float64).
    pub time: &'a str,
    /// `--traj-time COL`: the trajectory's time stamps (seconds, strictly ascending).
    pub traj_time: &'a str,
    /// `--time-offset S`: seconds added to every point time first.
    pub offset: f64,
    /// `--clamp`: times outside the trajectory take its first or last pose.
    pub clamp: bool,
}

/// The trajectory, read whole: times (f64) and poses checked and normalised (f64).
struct Trajectory {
    file: String,
    times: Vec<f64>,
    poses: Vec<Vec<f64>>,
}

/// The index of the Float32/Float64 column `name` of `schema`, named by `flag`.
fn time_column(schema: &Schema, file: &str, name: &str, flag: &str) -> Res<usize> {
    let index = schema.index_of(name).map_err(|_| {
        CliError::data(format!(
            "{file}: missing time column '{name}' ({flag}); {}",
            describe_columns(schema)
        ))
    })?;
    check_unique_name(schema, file, index)?;
    match schema.field(index).data_type() {
        DataType::Float32 | DataType::Float64 => Ok(index),
        other => Err(CliError::wrong_type(format!(
            "{file}: column '{name}' has type {other}, expected time stamps in seconds as \
             Float64 or Float32"
        ))),
    }
}

/// A time column's values as f64 plus `offset`; a null or non-finite time is an error naming
/// the row (over the whole file).
fn times_of(file: &str, name: &str, a: &ArrayRef, first_row: u64, offset: f64) -> Res<Vec<f64>> {
    if let Some(r) = a.nulls().and_then(|n| n.iter().position(|v| !v)) {
        return Err(row_error(
            file,
            name,
            first_row + r as u64,
            "null time stamp",
        ));
    }
    let t: Vec<f64> = match a.data_type() {
        DataType::Float32 => a
            .as_primitive::<Float32Type>()
            .values()
            .iter()
            .map(|&v| f64::from(v) + offset)
            .collect(),
        _ => a
            .as_primitive::<Float64Type>()
            .values()
            .iter()
            .map(|&v| v + offset)
            .collect(),
    };
    if let Some(r) = t.iter().position(|v| !v.is_finite()) {
        return Err(row_error(
            file,
            name,
            first_row + r as u64,
            &format!("time stamp {} is not finite", t[r] - offset),
        ));
    }
    Ok(t)
}

/// Read the trajectory `path` whole: its pose role (checked: finite, non-zero quaternions,
/// normalised) and its time column, finite and strictly ascending over the file.
fn read_trajectory(ctx: &Ctx, path: &str, time: &str) -> Res<Trajectory> {
    let mut reader = open(ctx, path)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Pose, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    let t_idx = time_column(&schema, &file, time, "--traj-time")?;
    let mut times: Vec<f64> = Vec::new();
    let mut poses: Vec<Vec<f64>> = vec![Vec::new(); 7];
    let mut scratch = FloatBufs::new();
    while let Some(b) = reader.next_batch()? {
        let t = times_of(&file, time, b.batch.column(t_idx), b.first_row, 0.0)?;
        for (i, &x) in t.iter().enumerate() {
            if let Some(&p) = times.last().filter(|&&p| x <= p) {
                return Err(row_error(
                    &file,
                    time,
                    b.first_row + i as u64,
                    &format!(
                        "time stamp {x} is not greater than the one before ({p}): a \
                         trajectory's times must be strictly ascending"
                    ),
                ));
            }
            times.push(x);
        }
        if times.len() > MAX_TRAJECTORY_POSES {
            return Err(CliError::data(format!(
                "{file}: more than {MAX_TRAJECTORY_POSES} poses: a trajectory is read whole \
                 and this one is too long; split the scan and the trajectory in time"
            )));
        }
        let s = read_role(ctx, &rc, &b, &mut scratch)?;
        // Checked in f64 (exact for Float32 poses).
        let v = checked(&slices_to_f64(&s)).map_err(at(&file, &label, &b))?;
        for (d, c) in poses.iter_mut().zip(v) {
            d.extend(c);
        }
    }
    if times.is_empty() {
        return Err(CliError::data(format!(
            "{file}: the trajectory has no pose"
        )));
    }
    Ok(Trajectory { file, times, poses })
}

/// Poses checked (finite, non-zero quaternion) and normalised, in f64.
fn checked(c: &[Vec<f64>]) -> Result<Vec<Vec<f64>>, OpError> {
    use crate::ops::f64 as w;
    let mut rej = w::Rejected::default();
    let view = w::poses(&w::slices(c))?;
    Ok(w::poses_checked(view, Invalid::Error, &mut rej)?)
}

/// The poses `[lo, hi]` of the trajectory that bracket the times `[t_lo, t_hi]`: the kernel
/// builds its segment table from these only, and picks for every time the same segment (and
/// so the same bits) as over the whole trajectory (segment `s` is the largest `k ≤ m − 2`
/// with `t_k ≤ t`, 0 when there is none).
fn window(tt: &[f64], t_lo: f64, t_hi: f64) -> (usize, usize) {
    let m = tt.len();
    if m == 1 {
        return (0, 0);
    }
    let seg = |t: f64| tt.partition_point(|&x| x <= t).saturating_sub(1).min(m - 2);
    (seg(t_lo), seg(t_hi) + 1)
}

/// `rigid deskew`.
pub fn deskew(ctx: &Ctx, scan: &str, traj: &str, output: &str, o: &Options<'_>) -> Res<u64> {
    if scan == "-" && traj == "-" {
        return Err(CliError::usage("SCAN and TRAJ cannot both be stdin"));
    }
    if !o.offset.is_finite() {
        return Err(CliError::usage(format!(
            "--time-offset {}: a finite number of seconds",
            o.offset
        )));
    }
    let reader = open(ctx, scan)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Points, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    let t_idx = time_column(&schema, &file, o.time, "--time")?;
    let tr = read_trajectory(ctx, traj, o.traj_time)?;
    let (start, end) = (tr.times[0], tr.times[tr.times.len() - 1]);
    let p32 = (rc.float == FloatType::F32).then(|| narrow(&tr.poses));
    let mut scratch = FloatBufs::new();
    // Moved points make GeoParquet geometry and bounding boxes stale: rewritten or dropped.
    let geo = geo_plan(ctx, &schema, &rc);
    stream(ctx, reader, output, &[traj], "de-skewing", |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let t = times_of(&file, o.time, b.batch.column(t_idx), b.first_row, o.offset)?;
        if !o.clamp
            && let Some(r) = t.iter().position(|&x| !(x >= start && x <= end))
        {
            let shown = if o.offset == 0.0 {
                format!("time {}", t[r])
            } else {
                format!("time {} (with --time-offset {})", t[r], o.offset)
            };
            return Err(row_error(
                &file,
                o.time,
                b.first_row + r as u64,
                &format!(
                    "{shown} is outside the time range [{start}, {end}] of {}; --clamp takes \
                     the end poses there",
                    tr.file
                ),
            ));
        }
        let n = t.len();
        let (lo, hi) = if n == 0 {
            (0, 0)
        } else {
            let t_lo = t.iter().copied().fold(f64::INFINITY, f64::min);
            let t_hi = t.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            window(&tr.times, t_lo, t_hi)
        };
        let tt = &tr.times[lo..=hi];
        let kernel = |e: rigid_batch::SampleError| CliError::data(format!("{file}: {e}"));
        // The kernel in the width `$w` of the points `$v`, over the trajectory's poses `$p`
        // in that width; `$V` the [`FloatVecs`] variant.
        macro_rules! deskew_as {
            ($w:ident, $V:ident, $v:expr, $p:expr) => {{
                use rigid_batch::$w as rb;
                let (v, p) = ($v, $p);
                let q: Vec<&[_]> = p.iter().map(|c| &c[lo..=hi]).collect();
                let traj = rb::PosesRef::new(q[0], q[1], q[2], q[3], q[4], q[5], q[6])
                    .map_err(|e| CliError::data(format!("{}: {e}", tr.file)))?;
                let pts = rb::PointsRef::new(v[0], v[1], v[2])
                    .map_err(|e| CliError::data(format!("{file}: columns {label}: {e}")))?;
                let (mut x, mut y, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let dst = rb::PointsMut::new(&mut x, &mut y, &mut z)
                    .map_err(|e| CliError::data(format!("{file}: {e}")))?;
                if n > 0 {
                    rb::trajectory::deskew(
                        tt,
                        traj,
                        pts,
                        &t,
                        dst,
                        OutOfRange::Clamp,
                        Par::default(),
                    )
                    .map_err(kernel)?;
                }
                FloatVecs::$V(vec![x, y, z])
            }};
        }
        let values = match (s, &p32) {
            (FloatSlices::F32(v), Some(p)) => deskew_as!(f32, F32, v, p),
            (FloatSlices::F64(v), _) => deskew_as!(f64, F64, v, &tr.poses),
            (FloatSlices::F32(_), None) => {
                return Err(CliError::data(format!(
                    "{file}: the points changed their float type"
                )));
            }
        };
        let moved = replace_role(&b.batch, &rc, Role::Points, values)?;
        Ok(geo.apply(&moved, &file, b.first_row)?)
    })
}
