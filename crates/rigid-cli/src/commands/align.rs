//! `rigid align`: the rigid (or similarity) transform B-from-A that best aligns corresponding
//! points (row i of A ↔ row i of B), Kabsch/Umeyama with the reflection fix, written as one row.
//!
//! Holds the points of both files (and the weights) in memory as whole columns.

use std::sync::Arc;

use arrow_array::{ArrayRef, Float32Array, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use rigid_arrow::{FloatBufs, FloatSlices, RecognizeOptions, Role, find_role};
use rigid_batch::Par;

use crate::common::{CliError, Ctx, Progress, Res, open, read_role};

/// Whole columns of one role, in the file's float type.
enum Columns {
    F32(Vec<Vec<f32>>),
    F64(Vec<Vec<f64>>),
}

impl Columns {
    fn rows(&self) -> usize {
        match self {
            Columns::F32(v) => v.first().map_or(0, Vec::len),
            Columns::F64(v) => v.first().map_or(0, Vec::len),
        }
    }

    fn into_f64(self) -> Vec<Vec<f64>> {
        match self {
            Columns::F32(v) => v
                .into_iter()
                .map(|c| c.into_iter().map(f64::from).collect())
                .collect(),
            Columns::F64(v) => v,
        }
    }

    fn into_f32(self) -> Vec<Vec<f32>> {
        match self {
            Columns::F32(v) => v,
            Columns::F64(v) => v
                .into_iter()
                .map(|c| c.into_iter().map(|x| x as f32).collect())
                .collect(),
        }
    }
}

/// Reads the points (and, from A, the weight column `weight`) of a whole file.
fn read_all(
    ctx: &Ctx,
    path: &str,
    weight: Option<&str>,
) -> Res<(String, Columns, Option<Columns>)> {
    let mut reader = open(ctx, path)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let prc = find_role(&schema, &file, Role::Points, &ctx.recognize)?;
    let wrc = match weight {
        Some(w) => {
            let opts = RecognizeOptions {
                weight_column: Some(w.to_owned()),
                ..ctx.recognize.clone()
            };
            Some(find_role(&schema, &file, Role::Weight, &opts)?)
        }
        None => None,
    };
    let empty = |f32: bool, k: usize| {
        if f32 {
            Columns::F32(vec![Vec::new(); k])
        } else {
            Columns::F64(vec![Vec::new(); k])
        }
    };
    // Only these columns are read (a Parquet input skips the others).
    let keep: Vec<usize> = prc
        .columns
        .iter()
        .chain(wrc.iter().flat_map(|w| w.columns.iter()))
        .copied()
        .collect();
    reader.project(&keep)?;
    let mut points = empty(prc.float == rigid_arrow::FloatType::F32, 3);
    let mut weights = wrc
        .as_ref()
        .map(|w| empty(w.float == rigid_arrow::FloatType::F32, 1));
    let mut scratch = FloatBufs::new();
    let mut progress = Progress::for_reader(ctx, "reading", &reader);
    let extend = |dst: &mut Columns, s: FloatSlices<'_>| match (dst, s) {
        (Columns::F32(d), FloatSlices::F32(s)) => d
            .iter_mut()
            .zip(s)
            .for_each(|(d, s)| d.extend_from_slice(s)),
        (Columns::F64(d), FloatSlices::F64(s)) => d
            .iter_mut()
            .zip(s)
            .for_each(|(d, s)| d.extend_from_slice(s)),
        _ => unreachable!("a role keeps its float type across batches"),
    };
    while let Some(b) = reader.next_batch()? {
        extend(&mut points, read_role(ctx, &prc, &b, &mut scratch)?);
        if let (Some(wrc), Some(w)) = (&wrc, weights.as_mut()) {
            extend(w, read_role(ctx, wrc, &b, &mut scratch)?);
        }
        progress.add(b.batch.num_rows() as u64);
    }
    Ok((file, points, weights))
}

/// The result of `rigid align`, widened to f64 (`f32`: write Float32 columns).
struct Aligned {
    t: [f64; 3],
    q: [f64; 4],
    scale: f64,
    f32: bool,
}

impl Aligned {
    /// Widens a registration result of either width (`f32`: it came from Float32 points).
    fn new<R: Into<f64>>(t: [R; 3], q: [R; 4], scale: R, f32: bool) -> Self {
        Aligned {
            t: t.map(Into::into),
            q: q.map(Into::into),
            scale: scale.into(),
            f32,
        }
    }
}

/// `rigid align`: returns the number of correspondences.
pub fn align(
    ctx: &Ctx,
    a: &str,
    b: &str,
    output: &str,
    weight: Option<&str>,
    with_scale: bool,
) -> Res<u64> {
    let (fa, pa, wa) = read_all(ctx, a, weight)?;
    let (fb, pb, _) = read_all(ctx, b, None)?;
    let (na, nb) = (pa.rows(), pb.rows());
    if na != nb {
        return Err(CliError::data(format!(
            "{fa} has {na} points but {fb} has {nb}: row i of A must correspond to row i of B"
        )));
    }
    let fail = |e: rigid_batch::f64::registration::RegistrationError| {
        let w = weight.map_or(String::new(), |w| format!(" (weights: column '{w}')"));
        CliError::data(format!("{fa}, {fb}: cannot align{w}: {e}"))
    };
    let both_f32 = matches!((&pa, &pb), (Columns::F32(_), Columns::F32(_)));
    // Registers in the width `$w` (`$V` its `Columns` variant, `$into` the conversion to it):
    // the result, and the points and weights in f64 for the exact residual (a move for f64).
    macro_rules! register_as {
        ($w:ident, $V:ident, $into:ident) => {{
            let (ax, bx) = (pa.$into(), pb.$into());
            let w = wa.map(Columns::$into).map(|mut v| v.swap_remove(0));
            use rigid_batch::$w::{PointsRef, registration::register};
            let r = register(
                PointsRef::new(&ax[0], &ax[1], &ax[2])
                    .map_err(|e| CliError::data(format!("{fa}: {e}")))?,
                PointsRef::new(&bx[0], &bx[1], &bx[2])
                    .map_err(|e| CliError::data(format!("{fb}: {e}")))?,
                w.as_deref(),
                with_scale,
                Par::Rayon(0),
            )
            .map_err(fail)?;
            let q = r.pose.quaternion();
            let t = r.pose.translation().to_array();
            let res = Aligned::new(t, [q.w, q.x, q.y, q.z], r.scale, both_f32);
            let wide = |v| Columns::$V(v).into_f64();
            let w64 = w.map(|w| wide(vec![w]).swap_remove(0));
            (res, wide(ax), wide(bx), w64)
        }};
    }
    let (res, a64, b64, w64) = if both_f32 {
        register_as!(f32, F32, into_f32)
    } else {
        register_as!(f64, F64, into_f64)
    };
    let rmsd = exact_rmsd(&a64, &b64, w64.as_deref(), &res);
    write(ctx, output, &[a, b], &res, rmsd, with_scale)?;
    Ok(na as u64)
}

/// `sqrt(Σ α_i ‖b_i − (s R a_i + t)‖² / Σ α_i)` recomputed from the points (one more pass; the
/// moment form of the batch registration is only about `√ε · σ_b` accurate).
fn exact_rmsd(a: &[Vec<f64>], b: &[Vec<f64>], w: Option<&[f64]>, r: &Aligned) -> f64 {
    use rigid_core::f64::{GlamQuat, Vec3, registration::residual_rmsd, se3::Se3};
    let aos = |c: &[Vec<f64>]| -> Vec<Vec3> {
        (0..c[0].len())
            .map(|i| Vec3::new(c[0][i], c[1][i], c[2][i]))
            .collect()
    };
    let q = GlamQuat::from_xyzw(r.q[1], r.q[2], r.q[3], r.q[0]);
    let Some(pose) = Se3::try_from_parts(Vec3::from_array(r.t), q) else {
        return f64::NAN;
    };
    residual_rmsd(&aos(a), &aos(b), w, pose, r.scale)
}

fn write(
    ctx: &Ctx,
    output: &str,
    inputs: &[&str],
    r: &Aligned,
    rmsd: f64,
    with_scale: bool,
) -> Res {
    let mut names = vec!["tx", "ty", "tz", "qw", "qx", "qy", "qz", "rmsd"];
    let mut values: Vec<f64> = r.t.iter().chain(&r.q).copied().collect();
    values.push(rmsd);
    if with_scale {
        names.push("scale");
        values.push(r.scale);
    }
    let dt = if r.f32 {
        DataType::Float32
    } else {
        DataType::Float64
    };
    let schema = Arc::new(Schema::new(
        names
            .iter()
            .map(|n| Field::new(*n, dt.clone(), false))
            .collect::<Vec<_>>(),
    ));
    let arrays: Vec<ArrayRef> = values
        .iter()
        .map(|&v| -> ArrayRef {
            if r.f32 {
                Arc::new(Float32Array::from(vec![v as f32]))
            } else {
                Arc::new(Float64Array::from(vec![v]))
            }
        })
        .collect();
    let batch = RecordBatch::try_new(schema.clone(), arrays)
        .map_err(|e| CliError::data(format!("{output}: {e}")))?;
    let mut w = crate::common::create_output(ctx, output, &schema, inputs)?;
    w.write(&batch)?;
    w.finish()?;
    Ok(())
}
