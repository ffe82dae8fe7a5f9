//! `rigid generate`: synthetic data of realistic shape.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float32Array, Float64Array, Int64Array, RecordBatch, UInt32Array};
use arrow_schema::{DataType, Field, Schema};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

use crate::cli::Kind;
use crate::common::{CliError, Ctx, Progress, Res};

/// What to generate.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The kind of data.
    pub kind: Kind,
    /// Rows.
    pub n: u64,
    /// Seed.
    pub seed: u64,
    /// Float32 instead of Float64.
    pub f32: bool,
    /// Rows per batch.
    pub batch_size: usize,
    /// Frames (points) or groups (rotations).
    pub groups: u32,
}

fn normal(rng: &mut StdRng) -> f64 {
    // Box-Muller.
    let u: f64 = rng.random::<f64>().max(f64::MIN_POSITIVE);
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// A uniformly random unit quaternion (Shoemake), canonical sign.
fn random_quat(rng: &mut StdRng) -> [f64; 4] {
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let t = std::f64::consts::TAU;
    let q = [
        b * (t * u3).cos(),
        a * (t * u2).sin(),
        a * (t * u2).cos(),
        b * (t * u3).sin(),
    ];
    if q[0] < 0.0 { q.map(|v| -v) } else { q }
}

fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// exp([0, v/2]) for a rotation vector v.
fn exp_q(v: [f64; 3]) -> [f64; 4] {
    let th = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let s = if th < 1e-8 {
        0.5 - th * th / 48.0
    } else {
        (th / 2.0).sin() / th
    };
    [(th / 2.0).cos(), v[0] * s, v[1] * s, v[2] * s]
}

fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let r = qmul(
        qmul(q, [0.0, v[0], v[1], v[2]]),
        [q[0], -q[1], -q[2], -q[3]],
    );
    [r[1], r[2], r[3]]
}

struct Cols {
    names: Vec<&'static str>,
    floats: Vec<Vec<f64>>,
}

fn float_array(f32: bool, v: &[f64]) -> ArrayRef {
    if f32 {
        Arc::new(Float32Array::from_iter_values(v.iter().map(|&x| x as f32)))
    } else {
        Arc::new(Float64Array::from(v.to_vec()))
    }
}

/// `rigid generate`: returns the rows written.
pub fn generate(ctx: &Ctx, output: &str, spec: &Spec) -> Res<u64> {
    if spec.batch_size == 0 {
        return Err(CliError::usage("--batch-size must be at least 1"));
    }
    if spec.groups == 0 {
        return Err(CliError::usage("--groups must be at least 1"));
    }
    let ft = if spec.f32 {
        DataType::Float32
    } else {
        DataType::Float64
    };
    let float_names: &[&'static str] = match spec.kind {
        Kind::Points => &["x", "y", "z"],
        Kind::Rotations => &["qw", "qx", "qy", "qz"],
        Kind::Poses => &["tx", "ty", "tz", "qw", "qx", "qy", "qz"],
        Kind::Twists => &["vx", "vy", "vz", "wx", "wy", "wz", "dt"],
    };
    let mut fields: Vec<Field> = Vec::new();
    match spec.kind {
        Kind::Points => {}
        Kind::Rotations => fields.push(Field::new("group", DataType::Int64, false)),
        Kind::Poses => fields.push(Field::new("t", DataType::Float64, false)),
        Kind::Twists => {}
    }
    for n in float_names {
        fields.push(Field::new(*n, ft.clone(), false));
    }
    if spec.kind == Kind::Points {
        fields.push(Field::new("intensity", DataType::Float32, false));
        fields.push(Field::new("frame", DataType::UInt32, false));
    }
    let schema = Arc::new(Schema::new(fields));
    let mut writer = crate::common::create_output(ctx, output, &schema, &[])?;
    let mut rng = StdRng::seed_from_u64(spec.seed);
    let mut progress = Progress::with_total(ctx, "generating", Some(spec.n));
    // Per-kind state.
    let centres: Vec<[f64; 4]> = (0..spec.groups).map(|_| random_quat(&mut rng)).collect();
    let mut pose_p = [0.0f64; 3];
    let mut pose_q = [1.0, 0.0, 0.0, 0.0];
    let mut omega = [0.0f64; 3];
    let dt_pose = 0.1;
    let mut row = 0u64;
    while row < spec.n {
        let m = (spec.n - row).min(spec.batch_size as u64) as usize;
        let mut cols = Cols {
            names: float_names.to_vec(),
            floats: vec![Vec::with_capacity(m); float_names.len()],
        };
        let mut extra: Vec<ArrayRef> = Vec::new();
        match spec.kind {
            Kind::Points => {
                // A spinning lidar: per frame, 64 rings of azimuth sweeps; ranges 1-80 m; the
                // odd return is missing (NaN), as organised clouds mark it.
                let mut intensity = Vec::with_capacity(m);
                let mut frame = Vec::with_capacity(m);
                let per_frame = spec.n.div_ceil(u64::from(spec.groups)).max(1);
                for i in 0..m as u64 {
                    let k = row + i;
                    let az: f64 = rng.random::<f64>() * std::f64::consts::TAU;
                    let ring = (k % 64) as f64;
                    let el = (-25.0 + ring * 40.0 / 63.0).to_radians();
                    let r = 1.0 + 79.0 * rng.random::<f64>().powi(2);
                    let missing = rng.random::<f64>() < 0.01;
                    let p = if missing {
                        [f64::NAN; 3]
                    } else {
                        [
                            r * el.cos() * az.cos(),
                            r * el.cos() * az.sin(),
                            r * el.sin(),
                        ]
                    };
                    for c in 0..3 {
                        cols.floats[c].push(p[c]);
                    }
                    intensity.push(rng.random::<f32>());
                    frame.push(((k / per_frame) as u32).min(spec.groups - 1));
                }
                extra.push(Arc::new(Float32Array::from(intensity)));
                extra.push(Arc::new(UInt32Array::from(frame)));
            }
            Kind::Rotations => {
                let mut group = Vec::with_capacity(m);
                for _ in 0..m {
                    let g = rng.random_range(0..spec.groups);
                    let noise = [
                        0.05 * normal(&mut rng),
                        0.05 * normal(&mut rng),
                        0.05 * normal(&mut rng),
                    ];
                    let mut q = qmul(centres[g as usize], exp_q(noise));
                    if q[0] < 0.0 {
                        q = q.map(|v| -v);
                    }
                    for c in 0..4 {
                        cols.floats[c].push(q[c]);
                    }
                    group.push(i64::from(g));
                }
                extra.insert(0, Arc::new(Int64Array::from(group)));
            }
            Kind::Poses => {
                let mut t = Vec::with_capacity(m);
                for i in 0..m as u64 {
                    // A vehicle: mostly forward at ~10 m/s, slowly varying yaw rate, small
                    // roll/pitch wobble.
                    for (c, s) in omega.iter_mut().zip([0.02, 0.02, 0.1]) {
                        *c = 0.95 * *c + s * normal(&mut rng);
                    }
                    let step = exp_q(omega.map(|w| w * dt_pose));
                    pose_q = qmul(pose_q, step);
                    let n = pose_q.iter().map(|v| v * v).sum::<f64>().sqrt();
                    pose_q = pose_q.map(|v| v / n);
                    let fwd = rotate(pose_q, [10.0 * dt_pose, 0.0, 0.0]);
                    for c in 0..3 {
                        pose_p[c] += fwd[c];
                    }
                    let q = if pose_q[0] < 0.0 {
                        pose_q.map(|v| -v)
                    } else {
                        pose_q
                    };
                    for c in 0..3 {
                        cols.floats[c].push(pose_p[c]);
                    }
                    for c in 0..4 {
                        cols.floats[3 + c].push(q[c]);
                    }
                    t.push((row + i) as f64 * dt_pose);
                }
                extra.insert(0, Arc::new(Float64Array::from(t)));
            }
            Kind::Twists => {
                for _ in 0..m {
                    let v = [
                        10.0 + normal(&mut rng),
                        0.3 * normal(&mut rng),
                        0.1 * normal(&mut rng),
                        0.05 * normal(&mut rng),
                        0.05 * normal(&mut rng),
                        0.3 * normal(&mut rng),
                        0.01,
                    ];
                    for c in 0..7 {
                        cols.floats[c].push(v[c]);
                    }
                }
            }
        }
        let mut arrays: Vec<ArrayRef> = Vec::new();
        match spec.kind {
            Kind::Points | Kind::Twists => {
                arrays.extend(cols.floats.iter().map(|v| float_array(spec.f32, v)));
                arrays.extend(extra);
            }
            Kind::Rotations | Kind::Poses => {
                arrays.extend(extra);
                arrays.extend(cols.floats.iter().map(|v| float_array(spec.f32, v)));
            }
        }
        let _ = &cols.names;
        let batch = RecordBatch::try_new(schema.clone(), arrays)
            .map_err(|e| CliError::data(format!("{output}: {e}")))?;
        writer.write(&batch)?;
        row += m as u64;
        progress.add(m as u64);
    }
    writer.finish()?;
    Ok(spec.n)
}
