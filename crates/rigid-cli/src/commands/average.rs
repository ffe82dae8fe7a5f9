//! `rigid average`: one average rotation per group, in ascending key order.
//!
//! Streams the input batch by batch and keeps only the columns the average needs, as flat
//! columns over the whole file: the four quaternion components in the input's width (checked
//! and normalised), the weights, and one key per row (integers as `i64`/`u64`, strings and
//! dictionary entries as ids into the distinct strings). Then one grouped call of the batch
//! kernel (`rigid_batch::…::average::average_grouped`, or `average_quats` without
//! `--group`) averages every group over the threads of the global pool (`--threads`).

use std::collections::HashMap;
use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, Float32Array, Float64Array, PrimitiveArray, RecordBatch,
    StringArray, UInt64Array, cast::AsArray, types,
};
use arrow_schema::{DataType, Field, Schema};
use rigid_arrow::{FloatBufs, FloatSlices, RecognizeOptions, Role, find_role};

use crate::common::{
    CliError, Ctx, Progress, Res, RowErr, Widened, open, read_role, role_label, row_error,
};
use crate::ops::{AverageFailure, AverageParams, KeyCol, OutKeys};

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

/// How the keys of a group column are collected.
#[derive(Clone, Copy, PartialEq, Eq)]
enum KeyKind {
    Signed,
    Unsigned,
    Names,
}

/// The output key type and how keys are collected, for a group column of type `dt`: integer
/// columns (and dictionaries of integers) keep their integer type, strings and dictionaries of
/// strings become Utf8.
fn key_kind(file: &str, name: &str, dt: &DataType) -> Res<(KeyKind, DataType)> {
    let v = match dt {
        DataType::Dictionary(_, v) => v.as_ref(),
        d => d,
    };
    let kind = match v {
        DataType::Int8 | DataType::Int16 | DataType::Int32 | DataType::Int64 => KeyKind::Signed,
        DataType::UInt8 | DataType::UInt16 | DataType::UInt32 | DataType::UInt64 => {
            KeyKind::Unsigned
        }
        DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View => KeyKind::Names,
        other => {
            return Err(CliError::wrong_type(format!(
                "{file}: column '{name}' has type {other}, expected an integer, string or \
                 dictionary column"
            )));
        }
    };
    let out = if kind == KeyKind::Names {
        DataType::Utf8
    } else {
        v.clone()
    };
    Ok((kind, out))
}

/// Collects the group keys batch by batch.
struct KeyCollector {
    file: String,
    name: String,
    kind: KeyKind,
    signed: Vec<i64>,
    unsigned: Vec<u64>,
    ids: Vec<u32>,
    names: Vec<String>,
    lookup: HashMap<String, u32>,
    /// The last dictionary seen and its entries' ids (batches usually share one dictionary).
    last_dict: Option<(ArrayRef, Vec<u32>)>,
}

/// The integer values of `a` (an integer array) widened, appended to `out`.
macro_rules! ints_into {
    ($a:expr, $out:expr, $conv:expr, $( $dt:ident => $t:ty ),*) => {
        match $a.data_type() {
            $( DataType::$dt => $out.extend($a.as_primitive::<$t>().values().iter().map($conv)), )*
            _ => return None,
        }
    };
}

/// The integer values of `a` as `i64` (`None` if `a` is not a signed integer array).
#[allow(clippy::useless_conversion)] // the 64-bit arm is the identity
fn signed_values(a: &dyn Array, out: &mut Vec<i64>) -> Option<()> {
    ints_into!(a, out, |&x| i64::from(x),
        Int8 => types::Int8Type, Int16 => types::Int16Type,
        Int32 => types::Int32Type, Int64 => types::Int64Type);
    Some(())
}

/// The integer values of `a` as `u64` (`None` if `a` is not an unsigned integer array).
#[allow(clippy::useless_conversion)] // the 64-bit arm is the identity
fn unsigned_values(a: &dyn Array, out: &mut Vec<u64>) -> Option<()> {
    ints_into!(a, out, |&x| u64::from(x),
        UInt8 => types::UInt8Type, UInt16 => types::UInt16Type,
        UInt32 => types::UInt32Type, UInt64 => types::UInt64Type);
    Some(())
}

/// The indices of a dictionary (an integer array) as `usize`; a negative index becomes
/// `usize::MAX` (out of range).
fn dictionary_indices(k: &dyn Array) -> Option<Vec<usize>> {
    let mut s = Vec::new();
    if signed_values(k, &mut s).is_some() {
        return Some(
            s.into_iter()
                .map(|x| usize::try_from(x).unwrap_or(usize::MAX))
                .collect(),
        );
    }
    let mut u = Vec::new();
    unsigned_values(k, &mut u)?;
    Some(
        u.into_iter()
            .map(|x| usize::try_from(x).unwrap_or(usize::MAX))
            .collect(),
    )
}

impl KeyCollector {
    fn bad_type(&self, dt: &DataType) -> CliError {
        CliError::wrong_type(format!(
            "{}: column '{}' has type {dt}, expected an integer, string or dictionary column",
            self.file, self.name
        ))
    }

    /// The id of string `s`, interned.
    fn intern(&mut self, s: &str) -> Res<u32> {
        if let Some(&id) = self.lookup.get(s) {
            return Ok(id);
        }
        let id = u32::try_from(self.names.len()).map_err(|_| {
            CliError::data(format!(
                "{}: column '{}': more than 2^32 distinct group keys",
                self.file, self.name
            ))
        })?;
        self.names.push(s.to_owned());
        self.lookup.insert(s.to_owned(), id);
        Ok(id)
    }

    /// The ids of the strings of `a` (a string array; nulls get a placeholder id, and are not
    /// referenced by any row once nulls were checked).
    fn intern_all(&mut self, a: &dyn Array) -> Res<Vec<u32>> {
        let mut ids = Vec::with_capacity(a.len());
        macro_rules! each {
            ($it:expr) => {
                for s in $it {
                    ids.push(match s {
                        Some(s) => self.intern(s)?,
                        None => u32::MAX,
                    });
                }
            };
        }
        match a.data_type() {
            DataType::Utf8 => each!(a.as_string::<i32>().iter()),
            DataType::LargeUtf8 => each!(a.as_string::<i64>().iter()),
            DataType::Utf8View => each!(a.as_string_view().iter()),
            dt => return Err(self.bad_type(dt)),
        }
        Ok(ids)
    }

    /// Appends the keys of one batch's group column (nulls are an error naming the row).
    fn push(&mut self, a: &dyn Array, first_row: u64) -> Res {
        if let Some(n) = a.logical_nulls()
            && let Some(r) = n.iter().position(|v| !v)
        {
            return Err(row_error(
                &self.file,
                &self.name,
                first_row + r as u64,
                "null group key",
            ));
        }
        let dt = a.data_type().clone();
        let Some(d) = a.as_any_dictionary_opt() else {
            let ok = match self.kind {
                KeyKind::Signed => signed_values(a, &mut self.signed),
                KeyKind::Unsigned => unsigned_values(a, &mut self.unsigned),
                KeyKind::Names => {
                    let ids = self.intern_all(a)?;
                    self.ids.extend(ids);
                    Some(())
                }
            };
            return ok.ok_or_else(|| self.bad_type(&dt));
        };
        // Not `normalized_keys`: it clamps indices past the end and panics on an empty
        // dictionary (a zero-row batch may well have one).
        let keys = dictionary_indices(d.keys()).ok_or_else(|| self.bad_type(&dt))?;
        let values = d.values();
        let len = values.len();
        if let Some(r) = keys.iter().position(|&k| k >= len) {
            return Err(row_error(
                &self.file,
                &self.name,
                first_row + r as u64,
                &format!(
                    "dictionary index {} is out of range for {len} entries",
                    keys[r]
                ),
            ));
        }
        match self.kind {
            KeyKind::Signed => {
                let mut v = Vec::with_capacity(len);
                signed_values(values.as_ref(), &mut v).ok_or_else(|| self.bad_type(&dt))?;
                self.signed.extend(keys.iter().map(|&k| v[k]));
            }
            KeyKind::Unsigned => {
                let mut v = Vec::with_capacity(len);
                unsigned_values(values.as_ref(), &mut v).ok_or_else(|| self.bad_type(&dt))?;
                self.unsigned.extend(keys.iter().map(|&k| v[k]));
            }
            KeyKind::Names => {
                let map = match self.last_dict.take() {
                    Some((prev, map)) if Arc::ptr_eq(&prev, values) => map,
                    _ => self.intern_all(values.as_ref())?,
                };
                self.ids.extend(keys.iter().map(|&k| map[k]));
                self.last_dict = Some((values.clone(), map));
            }
        }
        Ok(())
    }

    fn finish(self) -> KeyCol {
        match self.kind {
            KeyKind::Signed => KeyCol::Signed(self.signed),
            KeyKind::Unsigned => KeyCol::Unsigned(self.unsigned),
            KeyKind::Names => KeyCol::Names {
                names: self.names,
                ids: self.ids,
            },
        }
    }
}

/// The output group column, in the output key type `dt`.
fn key_array(dt: &DataType, keys: OutKeys) -> ArrayRef {
    macro_rules! prim {
        ($t:ty) => {
            match keys {
                OutKeys::Signed(k) => Arc::new(PrimitiveArray::<$t>::from_iter_values(
                    k.into_iter().map(|x| x as _),
                )) as ArrayRef,
                OutKeys::Unsigned(k) => Arc::new(PrimitiveArray::<$t>::from_iter_values(
                    k.into_iter().map(|x| x as _),
                )) as ArrayRef,
                OutKeys::Str(k) => Arc::new(StringArray::from_iter_values(k)) as ArrayRef,
            }
        };
    }
    // The keys came from a column of type `dt`: the casts are exact.
    match dt {
        DataType::Int8 => prim!(types::Int8Type),
        DataType::Int16 => prim!(types::Int16Type),
        DataType::Int32 => prim!(types::Int32Type),
        DataType::Int64 => prim!(types::Int64Type),
        DataType::UInt8 => prim!(types::UInt8Type),
        DataType::UInt16 => prim!(types::UInt16Type),
        DataType::UInt32 => prim!(types::UInt32Type),
        DataType::UInt64 => prim!(types::UInt64Type),
        _ => match keys {
            OutKeys::Str(k) => Arc::new(StringArray::from_iter_values(k)),
            OutKeys::Signed(k) => Arc::new(StringArray::from_iter_values(
                k.iter().map(ToString::to_string),
            )),
            OutKeys::Unsigned(k) => Arc::new(StringArray::from_iter_values(
                k.iter().map(ToString::to_string),
            )),
        },
    }
}

/// The rows held, in the input's width.
type Rows = Widened<crate::ops::f32::AverageRows, crate::ops::f64::AverageRows>;

/// `rigid average`: returns (rows read, groups written, the most iterations any group took).
pub fn average(ctx: &Ctx, input: &str, output: &str, o: &Options) -> Res<(u64, usize, u64)> {
    let mut reader = open(ctx, input)?;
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
    let wlabel = o.weight.as_deref().unwrap_or("weight");
    let group = match &o.group {
        Some(g) => {
            let i = rigid_arrow::find_group_column(&schema, &file, g)?;
            let (kind, dt) = key_kind(&file, g, schema.field(i).data_type())?;
            Some((i, g.clone(), kind, dt))
        }
        None => None,
    };
    // Fail on an unwritable OUT (or OUT = IN) before reading everything: the output schema
    // is known now.
    let float = rc.float;
    let mut fields = Vec::new();
    if let Some((_, g, _, dt)) = &group {
        fields.push(Field::new(g, dt.clone(), false));
    }
    for n in Role::Quaternion.flat_names() {
        fields.push(Field::new(*n, float.data_type(), false));
    }
    fields.push(Field::new("iterations", DataType::UInt64, false));
    fields.push(Field::new("residual", float.data_type(), false));
    fields.push(Field::new("converged", DataType::Boolean, false));
    fields.push(Field::new("unique", DataType::Boolean, false));
    let out_schema = Arc::new(Schema::new(fields));
    let mut writer = crate::common::create_output(ctx, output, &out_schema, &[input])?;

    // Only the averaged, weight and group columns are read (a Parquet input skips the others).
    let keep: Vec<usize> = rc
        .columns
        .iter()
        .chain(wrc.iter().flat_map(|w| w.columns.iter()))
        .copied()
        .chain(group.iter().map(|g| g.0))
        .collect();
    reader.project(&keep)?;
    let weighted = wrc.is_some();
    let mut rows_held: Rows = match float {
        rigid_arrow::FloatType::F32 => Widened::F32(crate::ops::f32::AverageRows::new(weighted)),
        rigid_arrow::FloatType::F64 => Widened::F64(crate::ops::f64::AverageRows::new(weighted)),
    };
    let mut keys = group.as_ref().map(|(_, g, kind, _)| KeyCollector {
        file: file.clone(),
        name: g.clone(),
        kind: *kind,
        signed: Vec::new(),
        unsigned: Vec::new(),
        ids: Vec::new(),
        names: Vec::new(),
        lookup: HashMap::new(),
        last_dict: None,
    });
    let (mut s1, mut s2) = (FloatBufs::new(), FloatBufs::new());
    let mut progress = Progress::for_reader(ctx, "reading", &reader);
    let mut rows = 0u64;
    while let Some(b) = reader.next_batch()? {
        let n = b.batch.num_rows();
        let at =
            |label: &str, e: RowErr| row_error(&file, label, b.first_row + e.row as u64, &e.what);
        // Checked and normalised in the input's width.
        let s = read_role(ctx, &rc, &b, &mut s1)?;
        let viewed = |e: rigid_batch::LengthMismatch| {
            CliError::data(format!("{file}: columns {label}: {e}"))
        };
        match (&mut rows_held, s) {
            (Widened::F32(r), FloatSlices::F32(c)) => {
                r.push_quats(crate::ops::f32::quats(&c).map_err(viewed)?, ctx.invalid)
            }
            (Widened::F64(r), FloatSlices::F64(c)) => {
                r.push_quats(crate::ops::f64::quats(&c).map_err(viewed)?, ctx.invalid)
            }
            _ => {
                return Err(CliError::data(format!(
                    "{file}: column '{label}' changed its float type"
                )));
            }
        }
        .map_err(|e| at(&label, e))?;
        if let Some(wrc) = &wrc {
            let s = read_role(ctx, wrc, &b, &mut s2)?;
            match &mut rows_held {
                Widened::F32(r) => {
                    let w = crate::ops::f32::weights_checked(&s).map_err(|e| at(wlabel, e))?;
                    r.push_weights(&w);
                }
                Widened::F64(r) => {
                    let w = crate::ops::f64::weights_checked(&s).map_err(|e| at(wlabel, e))?;
                    r.push_weights(&w);
                }
            }
        }
        if let (Some(k), Some((i, ..))) = (&mut keys, &group) {
            k.push(b.batch.column(*i).as_ref(), b.first_row)?;
        }
        rows += n as u64;
        progress.add(n as u64);
    }
    if rows == 0 && group.is_none() {
        return Err(CliError::data(format!(
            "{file}: no rotations to average (0 rows)"
        )));
    }
    let params = AverageParams {
        chordal: o.chordal,
        tolerance: o.tolerance,
        max_iterations: o.max_iterations,
    };
    let keys = keys.map(KeyCollector::finish);
    progress.phase(match (&keys, &o.group) {
        (Some(KeyCol::Names { names, .. }), _) => {
            format!("averaging {rows} rotations in {} groups", names.len())
        }
        (_, Some(g)) => format!("averaging {rows} rotations grouped by '{g}'"),
        (_, None) => format!("averaging {rows} rotations"),
    });
    let fail = |e: AverageFailure| match e {
        AverageFailure::Group { key, what } => CliError::data(format!(
            "{file}: cannot average (group {} = {key}): {what}",
            o.group.as_deref().unwrap_or("")
        )),
        AverageFailure::Set(what) => CliError::data(format!("{file}: cannot average: {what}")),
    };
    let mut arrays: Vec<ArrayRef> = Vec::new();
    let (n, out_keys, iterations, converged, unique) = match rows_held {
        Widened::F32(r) => {
            let t = r.average(keys, &params).map_err(fail)?;
            let n = t.iterations.len();
            for c in t.q {
                arrays.push(Arc::new(Float32Array::from(c)));
            }
            arrays.push(Arc::new(Float32Array::from(t.residual)));
            (n, t.keys, t.iterations, t.converged, t.unique)
        }
        Widened::F64(r) => {
            let t = r.average(keys, &params).map_err(fail)?;
            let n = t.iterations.len();
            for c in t.q {
                arrays.push(Arc::new(Float64Array::from(c)));
            }
            arrays.push(Arc::new(Float64Array::from(t.residual)));
            (n, t.keys, t.iterations, t.converged, t.unique)
        }
    };
    let most_iterations = iterations.iter().copied().max().unwrap_or(0);
    // arrays: qw, qx, qy, qz, residual; now in schema order.
    let residual = arrays.pop().expect("residual column");
    arrays.push(Arc::new(UInt64Array::from(iterations)));
    arrays.push(residual);
    arrays.push(Arc::new(BooleanArray::from(converged)));
    arrays.push(Arc::new(BooleanArray::from(unique)));
    if let (Some((_, _, _, dt)), Some(k)) = (&group, out_keys) {
        arrays.insert(0, key_array(dt, k));
    }
    let batch = RecordBatch::try_new(out_schema, arrays)
        .map_err(|e| CliError::data(format!("{output}: {e}")))?;
    progress.phase(format!("writing {output}"));
    writer.write(&batch)?;
    writer.finish()?;
    Ok((rows, n, most_iterations))
}
