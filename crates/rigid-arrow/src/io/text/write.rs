//! Writing TUM and KITTI trajectory text: [`TextSink`], one line per row, every number in the
//! shortest form that reads back to the same value.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Stdout, Write};

use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::{DataType, Schema};
use rigid_core::f64::UnitQuat;

use super::Text;
use crate::Result;
use crate::error::Error;
use crate::io::BatchSink;
use crate::io::atomic::OutputFile;
use crate::io::output::write_io_err;
use crate::io::sink::cannot_hold;
use crate::{
    Component, FloatBufs, FloatSlices, NullPolicy, RecognizeOptions, Role, RoleColumns,
    check_unique_name, describe_columns, find_role,
};

/// The columns a trajectory line holds, for messages.
fn holds(kind: Text) -> &'static str {
    match kind {
        Text::Tum => "t and the pose tx, ty, tz, qw, qx, qy, qz",
        Text::Kitti => "the pose tx, ty, tz, qw, qx, qy, qz (and t, which KITTI does not write)",
    }
}

fn title(kind: Text) -> &'static str {
    match kind {
        Text::Tum => "TUM",
        Text::Kitti => "KITTI",
    }
}

/// A message of the schema layer without its leading `OUT: ` (the error is re-wrapped).
fn bare(out: &str, e: &Error) -> String {
    let s = e.to_string();
    s.strip_prefix(&format!("{out}: "))
        .map_or(s.clone(), str::to_owned)
}

/// Where the lines go.
enum Dest {
    /// A file OUT (its temporary file, or a special file written directly).
    File(BufWriter<File>),
    /// Standard output.
    Stdout(BufWriter<Stdout>),
}

/// The time column of a TUM output.
#[derive(Clone, Copy)]
struct Time {
    index: usize,
    f32: bool,
}

/// A TUM or KITTI writer. The schema is checked when it is created (before any file exists):
/// a flat pose `tx, ty, tz, qw, qx, qy, qz` (Float32 or Float64), for TUM a time column `t`
/// (Float32 or Float64 seconds), and no other column. Every row must be finite with a non-zero
/// quaternion (and no null); otherwise [`Error::Unrepresentable`] naming the row and column,
/// and no file is left. A file OUT goes through [`OutputFile`] (complete or absent).
pub(super) struct TextSink {
    out: String,
    kind: Text,
    pose: RoleColumns,
    time: Option<Time>,
    columns: usize,
    // Declared before `handle`: the file is closed before the temporary file is removed.
    dest: Option<Dest>,
    handle: Option<OutputFile>,
    rows: u64,
    scratch: FloatBufs,
    line: String,
}

impl TextSink {
    /// Check `schema` for `kind`, then create OUT (`-`: stdout).
    pub(super) fn create(out: &str, schema: &Schema, kind: Text, inputs: &[&str]) -> Result<Self> {
        let (pose, time) = check_schema(out, schema, kind)?;
        let (dest, handle) = if out == "-" {
            (
                Dest::Stdout(BufWriter::with_capacity(1 << 16, std::io::stdout())),
                None,
            )
        } else {
            let (file, handle) = OutputFile::create(out, inputs)?;
            (
                Dest::File(BufWriter::with_capacity(1 << 16, file)),
                Some(handle),
            )
        };
        Ok(Self {
            out: out.to_owned(),
            kind,
            pose,
            time,
            columns: schema.fields().len(),
            dest: Some(dest),
            handle,
            rows: 0,
            scratch: FloatBufs::new(),
            line: String::new(),
        })
    }

    fn row_err(&self, row: usize, what: impl std::fmt::Display) -> Error {
        cannot_hold(&self.out, format!("row {}: {what}", self.rows + row as u64))
    }
}

/// The pose and (TUM) time columns of `schema`, or why `kind` cannot hold it.
fn check_schema(out: &str, schema: &Schema, kind: Text) -> Result<(RoleColumns, Option<Time>)> {
    let name = title(kind);
    let pose = match find_role(schema, out, Role::Pose, &RecognizeOptions::default()) {
        Ok(p) => p,
        Err(Error::NoRole { .. }) => {
            return Err(cannot_hold(
                out,
                format!(
                    "{name} output needs a pose, the flat columns tx, ty, tz, qw, qx, qy, qz; \
                     {}",
                    describe_columns(schema)
                ),
            ));
        }
        Err(e) => {
            return Err(cannot_hold(
                out,
                format!("{name} output: {}", bare(out, &e)),
            ));
        }
    };
    if !pose
        .components
        .iter()
        .all(|c| matches!(c, Component::Column { .. }))
    {
        return Err(cannot_hold(
            out,
            format!(
                "{name} output takes the pose as the flat columns tx, ty, tz, qw, qx, qy, qz, \
                 not as {}; write them flat first (`rigid convert --to pose`)",
                pose.column_names(schema).join(", ")
            ),
        ));
    }
    let time = match schema.index_of("t") {
        Ok(index) => {
            check_unique_name(schema, out, index)
                .map_err(|e| cannot_hold(out, format!("{name} output: {}", bare(out, &e))))?;
            let f32 = match schema.field(index).data_type() {
                DataType::Float64 => false,
                DataType::Float32 => true,
                other => {
                    return Err(cannot_hold(
                        out,
                        format!(
                            "{name} output: column 't' has type {other}; a TUM time stamp is \
                             seconds as Float64 (or Float32)"
                        ),
                    ));
                }
            };
            Some(Time { index, f32 })
        }
        Err(_) if kind == Text::Tum => {
            return Err(cannot_hold(
                out,
                "TUM output needs a time column 't' (seconds) and this data has none: rigid \
                 does not make up time stamps; write KITTI (.kitti, no time) or another format",
            ));
        }
        Err(_) => None,
    };
    let extra: Vec<String> = schema
        .fields()
        .iter()
        .enumerate()
        .filter(|(i, _)| !pose.columns.contains(i) && time.is_none_or(|t| t.index != *i))
        .map(|(_, f)| format!("'{}'", f.name()))
        .collect();
    if !extra.is_empty() {
        return Err(cannot_hold(
            out,
            format!(
                "a {name} line holds only {}; the column{} {} {} in the way: select only those \
                 columns first (rigid has no flag to drop columns; e.g. polars, duckdb or \
                 pyarrow `select`), or write a format that holds them (.arrow, .parquet)",
                holds(kind),
                if extra.len() == 1 { "" } else { "s" },
                extra.join(", "),
                if extra.len() == 1 { "is" } else { "are" },
            ),
        ));
    }
    let time = if kind == Text::Tum { time } else { None };
    Ok((pose, time))
}

/// A number in the shortest form that parses back to the same `f64` (Rust's `{}`; in
/// exponent form `{:e}` outside [1e-5, 1e16), so a line stays short).
fn push_f64(s: &mut String, v: f64) {
    let a = v.abs();
    let _ = if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(s, "{v:e}")
    } else {
        write!(s, "{v}")
    };
}

/// [`push_f64`] for `f32` (the shortest form of the f32 value).
fn push_f32(s: &mut String, v: f32) {
    let a = v.abs();
    let _ = if a != 0.0 && !(1e-5..1e16).contains(&a) {
        write!(s, "{v:e}")
    } else {
        write!(s, "{v}")
    };
}

/// One value of either width: printed in its own width.
#[derive(Clone, Copy)]
enum Num {
    F32(f32),
    F64(f64),
}

impl Num {
    fn get(s: &FloatSlices<'_>, c: usize, i: usize) -> Self {
        match s {
            FloatSlices::F32(v) => Num::F32(v[c][i]),
            FloatSlices::F64(v) => Num::F64(v[c][i]),
        }
    }
    fn wide(self) -> f64 {
        match self {
            Num::F32(v) => f64::from(v),
            Num::F64(v) => v,
        }
    }
    /// `v` computed in f64, narrowed to this value's width.
    fn like(self, v: f64) -> Self {
        match self {
            Num::F32(_) => Num::F32(v as f32),
            Num::F64(_) => Num::F64(v),
        }
    }
    fn push(self, s: &mut String) {
        match self {
            Num::F32(v) => push_f32(s, v),
            Num::F64(v) => push_f64(s, v),
        }
    }
}

const POSE_NAMES: [&str; 7] = ["tx", "ty", "tz", "qw", "qx", "qy", "qz"];

impl BatchSink for TextSink {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        if batch.num_columns() != self.columns {
            return Err(cannot_hold(
                &self.out,
                format!(
                    "a batch of {} columns written to an output of {}",
                    batch.num_columns(),
                    self.columns
                ),
            ));
        }
        let n = batch.num_rows();
        let mut scratch = std::mem::take(&mut self.scratch);
        let pose = match self
            .pose
            .read(batch, self.rows, NullPolicy::Error, &mut scratch)
        {
            Ok(p) => p,
            Err(Error::Null { column, row, .. }) => {
                return Err(cannot_hold(
                    &self.out,
                    format!(
                        "row {row}: column '{column}' is null: a {} line has no place for a null",
                        title(self.kind)
                    ),
                ));
            }
            Err(e) => return Err(e),
        };
        let times: Option<Vec<Num>> = match self.time {
            None => None,
            Some(t) => {
                let a = batch.column(t.index);
                if let Some(r) = a.nulls().and_then(|nb| nb.iter().position(|v| !v)) {
                    return Err(self.row_err(r, "column 't' is null: a TUM line needs a time"));
                }
                Some(if t.f32 {
                    a.as_primitive::<Float32Type>()
                        .values()
                        .iter()
                        .map(|&v| Num::F32(v))
                        .collect()
                } else {
                    a.as_primitive::<Float64Type>()
                        .values()
                        .iter()
                        .map(|&v| Num::F64(v))
                        .collect()
                })
            }
        };
        let mut text = std::mem::take(&mut self.line);
        text.clear();
        for i in 0..n {
            let p: [Num; 7] = std::array::from_fn(|c| Num::get(&pose, c, i));
            if let Some(c) = p.iter().position(|v| !v.wide().is_finite()) {
                return Err(self.row_err(
                    i,
                    format!(
                        "column '{}' is {}: a {} line holds finite numbers",
                        POSE_NAMES[c],
                        p[c].wide(),
                        title(self.kind)
                    ),
                ));
            }
            let [w, x, y, z] = [p[3], p[4], p[5], p[6]].map(Num::wide);
            let Some(q) = UnitQuat::try_from_wxyz(w, x, y, z) else {
                return Err(self.row_err(i, "the quaternion qw..qz is zero: not a rotation"));
            };
            match (&times, self.kind) {
                (Some(t), Text::Tum) => {
                    let t = t[i];
                    if !t.wide().is_finite() {
                        return Err(self.row_err(
                            i,
                            format!("column 't' is {}: a TUM time is finite", t.wide()),
                        ));
                    }
                    // t tx ty tz qx qy qz qw: the quaternion as stored, scalar last.
                    for (k, v) in [t, p[0], p[1], p[2], p[4], p[5], p[6], p[3]]
                        .into_iter()
                        .enumerate()
                    {
                        if k > 0 {
                            text.push(' ');
                        }
                        v.push(&mut text);
                    }
                }
                _ => {
                    // r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz, R from the unit quaternion.
                    let r = q.to_so3().to_rows();
                    for (k, row) in r.iter().enumerate() {
                        for (j, &e) in row.iter().enumerate() {
                            if k + j > 0 {
                                text.push(' ');
                            }
                            p[0].like(e).push(&mut text);
                        }
                        text.push(' ');
                        p[k].push(&mut text);
                    }
                }
            }
            text.push('\n');
        }
        self.scratch = scratch;
        let out = self.out.clone();
        let r = match self.dest.as_mut() {
            Some(Dest::File(f)) => f.write_all(text.as_bytes()),
            Some(Dest::Stdout(s)) => s.write_all(text.as_bytes()),
            None => Err(std::io::Error::other("write after finish")),
        };
        self.line = text;
        r.map_err(write_io_err(&out))?;
        self.rows += n as u64;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        let out = self.out.clone();
        match self.dest.take() {
            Some(Dest::File(f)) => {
                let file = f
                    .into_inner()
                    .map_err(|e| write_io_err(&out)(e.into_error()))?;
                match self.handle.take() {
                    Some(h) => h.commit(file),
                    None => Ok(()),
                }
            }
            Some(Dest::Stdout(mut s)) => s.flush().map_err(write_io_err(&out)),
            None => Ok(()),
        }
    }
}
