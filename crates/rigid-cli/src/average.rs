//! `rigid average`: one average rotation per group, in ascending key order.
//!
//! Holds the quaternion (and weight) columns in memory, grouped; never the whole file.

use std::collections::BTreeMap;
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float32Array, Float64Array, PrimitiveArray, RecordBatch,
    StringArray, UInt64Array, cast::AsArray, types,
};
use arrow_schema::{DataType, Field, Schema};
use rigid_arrow::{
    FloatBufs, FloatSlices, FloatType, IpcWriter, RecognizeOptions, Role, find_role,
};

use crate::common::{
    CliError, Ctx, Invalid, Progress, Res, Widened, open, read_role, role_label, row_error,
    slices_to_f64,
};

/// The options of `rigid average`.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// `--weight`.
    pub weight: Option<String>,
    /// `--group`.
    pub group: Option<String>,
    /// `--method chordal`.
    pub chordal: bool,
    /// `--tolerance`.
    pub tolerance: Option<f64>,
    /// `--max-iterations`.
    pub max_iterations: Option<usize>,
}

/// A group key.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Key {
    Int(i128),
    Str(String),
}

#[derive(Default)]
struct Group {
    q: [Vec<f64>; 4],
    w: Vec<f64>,
    invalid: bool,
}

/// The keys of a group column for one batch (nulls are an error naming the row).
fn keys(file: &str, name: &str, a: &dyn Array, first_row: u64) -> Res<Vec<Key>> {
    if let Some(n) = a.logical_nulls()
        && let Some(r) = n.iter().position(|v| !v)
    {
        return Err(row_error(
            file,
            name,
            first_row + r as u64,
            "null group key",
        ));
    }
    macro_rules! ints {
        ($t:ty) => {
            a.as_primitive::<$t>()
                .values()
                .iter()
                .map(|&x| Key::Int(i128::from(x)))
                .collect()
        };
    }
    Ok(match a.data_type() {
        DataType::Int8 => ints!(types::Int8Type),
        DataType::Int16 => ints!(types::Int16Type),
        DataType::Int32 => ints!(types::Int32Type),
        DataType::Int64 => ints!(types::Int64Type),
        DataType::UInt8 => ints!(types::UInt8Type),
        DataType::UInt16 => ints!(types::UInt16Type),
        DataType::UInt32 => ints!(types::UInt32Type),
        DataType::UInt64 => ints!(types::UInt64Type),
        DataType::Utf8 => a
            .as_string::<i32>()
            .iter()
            .map(|s| Key::Str(s.unwrap_or_default().to_owned()))
            .collect(),
        DataType::LargeUtf8 => a
            .as_string::<i64>()
            .iter()
            .map(|s| Key::Str(s.unwrap_or_default().to_owned()))
            .collect(),
        DataType::Utf8View => a
            .as_string_view()
            .iter()
            .map(|s| Key::Str(s.unwrap_or_default().to_owned()))
            .collect(),
        DataType::Dictionary(..) => {
            let d = a.as_any_dictionary_opt().ok_or_else(|| {
                CliError::data(format!("{file}: column '{name}': bad dictionary"))
            })?;
            let values = keys(file, name, d.values().as_ref(), 0)?;
            d.normalized_keys()
                .into_iter()
                .map(|k| values.get(k).cloned().unwrap_or(Key::Int(0)))
                .collect()
        }
        other => {
            return Err(CliError::data(format!(
                "{file}: column '{name}' has type {other}, expected an integer, string or \
                 dictionary column"
            )));
        }
    })
}

/// The output group column, in the input's integer type, or Utf8 for strings.
fn key_array(dt: &DataType, keys: &[Key]) -> ArrayRef {
    macro_rules! prim {
        ($t:ty) => {
            Arc::new(PrimitiveArray::<$t>::from_iter_values(keys.iter().map(
                |k| match k {
                    Key::Int(i) => *i as _,
                    Key::Str(_) => 0 as _,
                },
            ))) as ArrayRef
        };
    }
    let strings = || -> ArrayRef {
        Arc::new(StringArray::from_iter_values(keys.iter().map(
            |k| match k {
                Key::Str(s) => s.clone(),
                Key::Int(i) => i.to_string(),
            },
        )))
    };
    match dt {
        DataType::Int8 => prim!(types::Int8Type),
        DataType::Int16 => prim!(types::Int16Type),
        DataType::Int32 => prim!(types::Int32Type),
        DataType::Int64 => prim!(types::Int64Type),
        DataType::UInt8 => prim!(types::UInt8Type),
        DataType::UInt16 => prim!(types::UInt16Type),
        DataType::UInt32 => prim!(types::UInt32Type),
        DataType::UInt64 => prim!(types::UInt64Type),
        DataType::Dictionary(_, v) if v.is_integer() => key_array(v, keys),
        _ => strings(),
    }
}

/// `rigid average`: returns (rows read, groups written).
pub fn average(ctx: &Ctx, input: &str, output: &str, o: &Options) -> Res<(u64, usize)> {
    let mut reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Quaternion, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    let wrc = match &o.weight {
        Some(w) => {
            let opts = RecognizeOptions {
                weight_column: Some(w.clone()),
                ..ctx.recognize.clone()
            };
            Some(find_role(&schema, &file, Role::Weight, &opts)?)
        }
        None => None,
    };
    let gidx = match &o.group {
        Some(g) => Some(rigid_arrow::find_group_column(&schema, &file, g)?),
        None => None,
    };
    // Fail on an unwritable OUT (or OUT = IN) before reading everything: the output schema
    // is known now.
    let float = rc.float;
    let mut fields = Vec::new();
    if let (Some(i), Some(g)) = (gidx, &o.group) {
        let dt = match schema.field(i).data_type() {
            DataType::Dictionary(_, v) if v.is_integer() => v.as_ref().clone(),
            d if d.is_integer() => d.clone(),
            _ => DataType::Utf8,
        };
        fields.push(Field::new(g, dt, false));
    }
    for n in Role::Quaternion.flat_names() {
        fields.push(Field::new(*n, float.data_type(), false));
    }
    fields.push(Field::new("iterations", DataType::UInt64, false));
    fields.push(Field::new("residual", float.data_type(), false));
    fields.push(Field::new("converged", DataType::Boolean, false));
    fields.push(Field::new("unique", DataType::Boolean, false));
    let out_schema = Arc::new(Schema::new(fields));
    let mut writer = IpcWriter::create(output, &out_schema, ctx.compression, &[input])?;

    let mut groups: BTreeMap<Key, Group> = BTreeMap::new();
    let (mut s1, mut s2) = (FloatBufs::new(), FloatBufs::new());
    let mut progress = Progress::new(ctx, "reading");
    let mut rows = 0u64;
    while let Some(b) = reader.next_batch()? {
        let n = b.batch.num_rows();
        let s = read_role(ctx, &rc, &b, &mut s1)?;
        // Check and normalise in the input's width.
        let checked = match s {
            FloatSlices::F32(v) => {
                let mut rej = crate::f32::ops::Rejected::default();
                Widened::F32(
                    crate::f32::ops::quats_checked(&v, ctx.invalid, &mut rej).map(|q| (q, rej.0)),
                )
            }
            FloatSlices::F64(v) => {
                let mut rej = crate::f64::ops::Rejected::default();
                Widened::F64(
                    crate::f64::ops::quats_checked(&v, ctx.invalid, &mut rej).map(|q| (q, rej.0)),
                )
            }
        };
        let (q, rejected): (Vec<Vec<f64>>, Vec<usize>) = match checked
            .lift()
            .map_err(|e| row_error(&file, &label, b.first_row + e.row as u64, &e.what))?
        {
            Widened::F32((q, r)) => (
                q.iter()
                    .map(|c| c.iter().map(|&x| f64::from(x)).collect())
                    .collect(),
                r,
            ),
            Widened::F64((q, r)) => (q, r),
        };
        let w = match &wrc {
            Some(wrc) => {
                let w = slices_to_f64(&read_role(ctx, wrc, &b, &mut s2)?)
                    .pop()
                    .expect("one column");
                if let Some(i) = w.iter().position(|x| !x.is_finite() || *x < 0.0) {
                    return Err(row_error(
                        &file,
                        o.weight.as_deref().unwrap_or("weight"),
                        b.first_row + i as u64,
                        &format!("weight {} is negative, NaN or infinite", w[i]),
                    ));
                }
                Some(w)
            }
            None => None,
        };
        let ks = match (gidx, &o.group) {
            (Some(i), Some(g)) => Some(keys(&file, g, b.batch.column(i).as_ref(), b.first_row)?),
            _ => None,
        };
        let mut rej = rejected.into_iter().peekable();
        for i in 0..n {
            let key = ks.as_ref().map_or(Key::Int(0), |k| k[i].clone());
            let g = groups.entry(key).or_default();
            for c in 0..4 {
                g.q[c].push(q[c][i]);
            }
            if let Some(w) = &w {
                g.w.push(w[i]);
            }
            if rej.peek() == Some(&i) {
                rej.next();
                g.invalid = true;
            }
        }
        rows += n as u64;
        progress.add(n as u64);
    }
    drop(progress);
    if groups.is_empty() && o.group.is_none() {
        return Err(CliError::data(format!(
            "{file}: no rotations to average (0 rows)"
        )));
    }
    let mut out_keys = Vec::with_capacity(groups.len());
    let mut res: [Vec<f64>; 4] = Default::default();
    let (mut iters, mut resid, mut conv, mut uniq) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (key, g) in groups {
        let weights = wrc.is_some().then_some(g.w.as_slice());
        let r = if g.invalid && ctx.invalid == Invalid::Nan {
            Ok(([f64::NAN; 4], 0, f64::NAN, false, false))
        } else {
            match float {
                FloatType::F64 => crate::f64::ops::average(
                    &g.q,
                    weights,
                    o.chordal,
                    o.tolerance,
                    o.max_iterations,
                ),
                FloatType::F32 => {
                    let q: Vec<Vec<f32>> =
                        g.q.iter()
                            .map(|c| c.iter().map(|&x| x as f32).collect())
                            .collect();
                    let w: Option<Vec<f32>> =
                        weights.map(|w| w.iter().map(|&x| x as f32).collect());
                    crate::f32::ops::average(
                        &q,
                        w.as_deref(),
                        o.chordal,
                        o.tolerance,
                        o.max_iterations,
                    )
                    .map(|(a, i, r, c, u)| (a.map(f64::from), i, f64::from(r), c, u))
                }
            }
        };
        let (a, i, r, c, u) = r.map_err(|e| {
            let which = match (&key, &o.group) {
                (Key::Int(k), Some(g)) => format!(" (group {g} = {k})"),
                (Key::Str(k), Some(g)) => format!(" (group {g} = {k:?})"),
                _ => String::new(),
            };
            CliError::data(format!("{file}: cannot average{which}: {e}"))
        })?;
        out_keys.push(key);
        for k in 0..4 {
            res[k].push(a[k]);
        }
        iters.push(i as u64);
        resid.push(r);
        conv.push(c);
        uniq.push(u);
    }
    let fa = |v: &[f64]| -> ArrayRef {
        match float {
            FloatType::F32 => Arc::new(Float32Array::from_iter_values(v.iter().map(|&x| x as f32))),
            FloatType::F64 => Arc::new(Float64Array::from(v.to_vec())),
        }
    };
    let mut arrays: Vec<ArrayRef> = Vec::new();
    if let Some(i) = gidx {
        arrays.push(key_array(schema.field(i).data_type(), &out_keys));
    }
    for c in &res {
        arrays.push(fa(c));
    }
    arrays.push(Arc::new(UInt64Array::from(iters)));
    arrays.push(fa(&resid));
    arrays.push(Arc::new(BooleanArray::from(conv)));
    arrays.push(Arc::new(BooleanArray::from(uniq)));
    let n = out_keys.len();
    let batch = RecordBatch::try_new(out_schema, arrays)
        .map_err(|e| CliError::data(format!("{output}: {e}")))?;
    writer.write(&batch)?;
    writer.finish()?;
    Ok((rows, n))
}
