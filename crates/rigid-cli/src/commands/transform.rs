//! `rigid transform`: points by one pose (`--pose`) or by the rows of a pose table
//! (`--poses FILE --index COL`).

use arrow_array::{Array, ArrayRef, cast::AsArray, types};
use arrow_schema::DataType;
use rigid_arrow::{
    FloatBufs, FloatSlices, FloatType, Role, check_unique_name, describe_columns, find_role,
    replace_role,
};

use super::at;
use crate::by_width;
use crate::common::{
    CliError, Ctx, Res, Widened, float_vecs, geo_plan, narrow, open, read_role, role_label,
    row_error, stream,
};
use crate::ops::OpError;
use crate::parse::parse_pose;

/// All poses of a file, checked and normalised, widened to f64.
fn read_pose_table(ctx: &Ctx, path: &str) -> Res<Vec<Vec<f64>>> {
    let mut reader = open(ctx, path)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Pose, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    let mut table: Vec<Vec<f64>> = vec![Vec::new(); 7];
    let mut scratch = FloatBufs::new();
    while let Some(b) = reader.next_batch()? {
        let s = read_role(ctx, &rc, &b, &mut scratch)?;
        let w = by_width!(s, |w, c| (|| -> Result<_, OpError> {
            let mut rej = w::Rejected::default();
            let mut v = w::poses_checked(w::poses(c)?, ctx.invalid, &mut rej)?;
            rej.apply(&mut v);
            Ok(v)
        })());
        let v = match w.lift().map_err(at(&file, &label, &b))? {
            Widened::F32(v) => v
                .iter()
                .map(|c| c.iter().map(|&x| f64::from(x)).collect())
                .collect(),
            Widened::F64(v) => v,
        };
        for (t, c) in table.iter_mut().zip(v) {
            t.extend(c);
        }
    }
    Ok(table)
}

/// An integer column as u32 row numbers: nulls and negative values are errors naming the row;
/// values past u32 become `u32::MAX` (out of range for any table).
fn index_values(file: &str, name: &str, a: &ArrayRef, first_row: u64) -> Res<Vec<u32>> {
    if let Some(n) = a.nulls()
        && let Some(r) = n.iter().position(|v| !v)
    {
        return Err(row_error(file, name, first_row + r as u64, "null index"));
    }
    macro_rules! signed {
        ($t:ty) => {{
            let v = a.as_primitive::<$t>().values();
            let mut out = Vec::with_capacity(v.len());
            for (i, &x) in v.iter().enumerate() {
                if x < 0 {
                    return Err(row_error(
                        file,
                        name,
                        first_row + i as u64,
                        &format!("negative index {x}"),
                    ));
                }
                out.push(u32::try_from(x).unwrap_or(u32::MAX));
            }
            out
        }};
    }
    macro_rules! unsigned {
        ($t:ty) => {{
            let v = a.as_primitive::<$t>().values();
            v.iter()
                .map(|&x| u32::try_from(x).unwrap_or(u32::MAX))
                .collect()
        }};
    }
    Ok(match a.data_type() {
        DataType::Int8 => signed!(types::Int8Type),
        DataType::Int16 => signed!(types::Int16Type),
        DataType::Int32 => signed!(types::Int32Type),
        DataType::Int64 => signed!(types::Int64Type),
        DataType::UInt8 => unsigned!(types::UInt8Type),
        DataType::UInt16 => unsigned!(types::UInt16Type),
        DataType::UInt32 => unsigned!(types::UInt32Type),
        DataType::UInt64 => unsigned!(types::UInt64Type),
        other => {
            return Err(CliError::wrong_type(format!(
                "{file}: column '{name}' has type {other}, expected an integer column"
            )));
        }
    })
}

/// `rigid transform`.
pub fn transform(
    ctx: &Ctx,
    input: &str,
    output: &str,
    pose: Option<&str>,
    poses: Option<(&str, &str)>,
    inverse: bool,
) -> Res<u64> {
    let one = pose.map(parse_pose).transpose()?;
    if one.is_some() {
        let r = &ctx.recognize;
        if r.quat.is_some() || r.quat_order.is_some() || r.translation.is_some() {
            return Err(CliError::usage(
                "--quat, --quat-order and --translation choose the columns of --poses FILE; \
                 with --pose they would not be used",
            ));
        }
    }
    let reader = open(ctx, input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Points, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    if let Some(p) = one
        && rc.float == FloatType::F32
        && p.iter().any(|v| !(*v as f32).is_finite())
    {
        return Err(CliError::usage(format!(
            "--pose {}: the translation does not fit the Float32 points of {file} \
             (largest finite Float32 is {:e})",
            pose.unwrap_or_default(),
            f32::MAX
        )));
    }
    let table = match poses {
        Some((path, index)) => {
            let idx = schema.index_of(index).map_err(|_| {
                CliError::data(format!(
                    "{file}: missing index column '{index}' (--index); {}",
                    describe_columns(&schema)
                ))
            })?;
            check_unique_name(&schema, &file, idx)?;
            if !schema.field(idx).data_type().is_integer() {
                return Err(CliError::wrong_type(format!(
                    "{file}: column '{index}' has type {}, expected an integer column",
                    schema.field(idx).data_type()
                )));
            }
            if path == input && path == "-" {
                return Err(CliError::usage("IN and POSES cannot both be stdin"));
            }
            let t = read_pose_table(ctx, path)?;
            Some((t, idx, index.to_owned(), path.to_owned()))
        }
        None => None,
    };
    let others: Vec<&str> = poses.map(|p| p.0).into_iter().collect();
    let t32 = table
        .as_ref()
        .map(|t| narrow(&t.0))
        .filter(|_| rc.float == FloatType::F32);
    let mut scratch = FloatBufs::new();
    // Moved points make GeoParquet geometry and bounding boxes stale: rewritten or dropped.
    let geo = geo_plan(ctx, &schema, &rc);
    stream(ctx, reader, output, &others, "transforming", |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let values = match (&one, &table) {
            (Some(p), _) => {
                let w = by_width!(s, |w, c| (|| -> Result<_, OpError> {
                    w::transform_one(*p, inverse, w::points(c)?)
                })());
                float_vecs(w.lift().map_err(at(&file, &label, b))?)
            }
            (None, Some((t64, idx, name, path))) => {
                let index = index_values(&file, name, b.batch.column(*idx), b.first_row)?;
                let err = |e: OpError| match e {
                    OpError::IndexOutOfRange { row, index } => row_error(
                        &file,
                        name,
                        b.first_row + row as u64,
                        &format!(
                            "index {index} is out of range for {path} ({} poses)",
                            t64.first().map_or(0, Vec::len)
                        ),
                    ),
                    e => at(&file, &label, b)(e),
                };
                let w = match (s, &t32) {
                    (FloatSlices::F32(v), Some(t32)) => Widened::F32((|| -> Result<_, OpError> {
                        use crate::ops::f32 as w;
                        let table = w::poses(&w::slices(t32))?;
                        w::transform_indexed(table, &index, inverse, w::points(&v)?)
                    })()),
                    (FloatSlices::F64(v), _) => Widened::F64((|| -> Result<_, OpError> {
                        use crate::ops::f64 as w;
                        let table = w::poses(&w::slices(t64))?;
                        w::transform_indexed(table, &index, inverse, w::points(&v)?)
                    })()),
                    (FloatSlices::F32(_), None) => {
                        return Err(CliError::data(format!(
                            "{file}: the points changed their float type"
                        )));
                    }
                };
                float_vecs(w.lift().map_err(err)?)
            }
            (None, None) => return Err(CliError::usage("transform needs --pose or --poses")),
        };
        let moved = replace_role(&b.batch, &rc, Role::Points, values)?;
        Ok(geo.apply(&moved, &file, b.first_row)?)
    })
}
