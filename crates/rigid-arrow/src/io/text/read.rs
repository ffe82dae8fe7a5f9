//! Reading TUM and KITTI trajectory text: the line reader, detection by content, the parsing of
//! one line, and the streaming [`TextSource`].

use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Read};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use rigid_core::f64::{So3, UnitQuat};

use crate::Result;
use crate::error::Error;

use super::{BATCH_ROWS, KITTI_ORTHOGONALITY_TOL, MAX_LINE, SNIFF_BYTES, Text};
use crate::io::{BatchSource, InputBatch, InputFormat};

/// Lines of a text input, numbered from 1 (comment and blank lines counted too).
pub(super) struct Lines {
    name: String,
    inner: BufReader<Box<dyn Read + Send>>,
    /// The number of the last line read.
    line: u64,
    buf: Vec<u8>,
    /// Data lines read ahead (by detection) and not yet handed out: number and bytes.
    pending: VecDeque<(u64, Vec<u8>)>,
}

/// What a line holds.
enum Line<'a> {
    /// A data line (not blank, not a `#` comment).
    Data(&'a [u8]),
    /// A blank or comment line.
    Skip,
}

fn classify(bytes: &[u8]) -> Line<'_> {
    match bytes.iter().position(|b| !b.is_ascii_whitespace()) {
        None => Line::Skip,
        Some(i) if bytes[i] == b'#' => Line::Skip,
        Some(_) => Line::Data(bytes),
    }
}

impl Lines {
    pub(super) fn new(name: &str, input: Box<dyn Read + Send>) -> Self {
        Self {
            name: name.to_owned(),
            inner: BufReader::with_capacity(1 << 16, input),
            line: 0,
            buf: Vec::new(),
            pending: VecDeque::new(),
        }
    }

    fn malformed(&self, line: u64, reason: impl std::fmt::Display) -> Error {
        Error::Malformed {
            file: self.name.clone(),
            reason: format!("line {line}: {reason}"),
        }
    }

    /// The next raw line into `self.buf` (without its `\n`); `false` at the end of the input.
    fn next_raw(&mut self) -> Result<bool> {
        self.buf.clear();
        let limit = MAX_LINE as u64 + 1;
        let n = loop {
            match (&mut self.inner)
                .take(limit)
                .read_until(b'\n', &mut self.buf)
            {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(source) => {
                    return Err(Error::Io {
                        path: self.name.clone().into(),
                        op: "read",
                        source,
                    });
                }
            }
        };
        if n == 0 {
            return Ok(false);
        }
        self.line += 1;
        if self.buf.last() == Some(&b'\n') {
            self.buf.pop();
        } else if self.buf.len() > MAX_LINE {
            return Err(self.malformed(
                self.line,
                format!("longer than {MAX_LINE} bytes: not a trajectory line"),
            ));
        }
        Ok(true)
    }

    /// The next data line and its number, skipping blank and `#` comment lines; `None` at the
    /// end.
    fn next_data(&mut self) -> Result<Option<(u64, Vec<u8>)>> {
        if let Some(p) = self.pending.pop_front() {
            return Ok(Some(p));
        }
        while self.next_raw()? {
            if let Line::Data(d) = classify(&self.buf) {
                return Ok(Some((self.line, d.to_vec())));
            }
        }
        Ok(None)
    }

    /// Detection by content: the number of fields of the first data line when every one is a
    /// number (8: TUM, 12: KITTI), reading at most [`SNIFF_BYTES`] to find it. The line is kept
    /// to be read again. `None` when it is neither (or there is no data line in reach).
    pub(super) fn sniff(&mut self) -> Result<Option<Text>> {
        let mut seen = 0usize;
        loop {
            let more = match self.next_raw() {
                Ok(m) => m,
                // A line too long is no trajectory line: not ours.
                Err(Error::Malformed { .. }) => return Ok(None),
                Err(e) => return Err(e),
            };
            if !more {
                return Ok(None);
            }
            seen += self.buf.len() + 1;
            if let Line::Data(d) = classify(&self.buf) {
                let fields: Vec<&[u8]> = d
                    .split(u8::is_ascii_whitespace)
                    .filter(|t| !t.is_empty())
                    .collect();
                let numbers = fields.iter().all(|t| number(t).is_some());
                let kind = match fields.len() {
                    8 if numbers => Text::Tum,
                    12 if numbers => Text::Kitti,
                    _ => return Ok(None),
                };
                let d = d.to_vec();
                self.pending.push_back((self.line, d));
                return Ok(Some(kind));
            }
            if seen > SNIFF_BYTES {
                return Ok(None);
            }
        }
    }
}

/// A field as a number (Rust's `f64` syntax, `inf` and `nan` included); `None` when it is not.
fn number(field: &[u8]) -> Option<f64> {
    std::str::from_utf8(field).ok()?.parse::<f64>().ok()
}

/// The fields of one data line as `N` finite numbers.
fn fields<const N: usize>(lines: &Lines, line: u64, d: &[u8], what: &str) -> Result<[f64; N]> {
    let mut out = [0.0; N];
    let mut k = 0usize;
    for (i, field) in d
        .split(u8::is_ascii_whitespace)
        .filter(|t| !t.is_empty())
        .enumerate()
    {
        if i < N {
            let Some(v) = number(field) else {
                return Err(lines.malformed(
                    line,
                    format!(
                        "field {} ({}) is not a number: '{}'",
                        i + 1,
                        what.split(' ').nth(i).unwrap_or("?"),
                        String::from_utf8_lossy(field)
                    ),
                ));
            };
            if !v.is_finite() {
                return Err(lines.malformed(
                    line,
                    format!(
                        "field {} ({}) is not finite: {v}",
                        i + 1,
                        what.split(' ').nth(i).unwrap_or("?")
                    ),
                ));
            }
            out[i] = v;
        }
        k = i + 1;
    }
    if k != N {
        return Err(lines.malformed(line, format!("expected {N} numbers ({what}), found {k}")));
    }
    Ok(out)
}

/// The fields of a TUM line, in file order.
const TUM_FIELDS: &str = "t tx ty tz qx qy qz qw";
/// The fields of a KITTI line, in file order.
const KITTI_FIELDS: &str = "r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz";

/// One TUM line as `t, tx, ty, tz, qw, qx, qy, qz` (the quaternion as written, scalar moved
/// first; a zero quaternion is an error).
fn tum_row(lines: &Lines, line: u64, d: &[u8]) -> Result<[f64; 8]> {
    let [t, tx, ty, tz, qx, qy, qz, qw] = fields::<8>(lines, line, d, TUM_FIELDS)?;
    if UnitQuat::try_from_wxyz(qw, qx, qy, qz).is_none() {
        return Err(lines.malformed(line, "the quaternion qx qy qz qw is zero: not a rotation"));
    }
    Ok([t, tx, ty, tz, qw, qx, qy, qz])
}

/// One KITTI line as `tx, ty, tz, qw, qx, qy, qz`: R as a rotation within the core's 64 ε
/// (`UnitQuat::try_from_matrix`), else projected to the nearest rotation when
/// ‖RᵀR − I‖_F ≤ [`KITTI_ORTHOGONALITY_TOL`] and det R > 0; refused beyond. The quaternion is
/// canonical.
fn kitti_row(lines: &Lines, line: u64, d: &[u8]) -> Result<[f64; 7]> {
    let v = fields::<12>(lines, line, d, KITTI_FIELDS)?;
    let rows = [[v[0], v[1], v[2]], [v[4], v[5], v[6]], [v[8], v[9], v[10]]];
    let r = So3::from_rows_unchecked(rows);
    let m = r.to_matrix();
    let det = m.determinant();
    // Every entry is finite (checked above), so det is a number.
    if det <= 0.0 {
        return Err(lines.malformed(
            line,
            format!("the rotation R has determinant {det} (≤ 0): not a rotation"),
        ));
    }
    let err = r.orthogonality_error();
    let q = match UnitQuat::try_from_matrix(m) {
        Some(q) => q,
        None if err <= KITTI_ORTHOGONALITY_TOL => UnitQuat::project_matrix(m)
            .ok_or_else(|| lines.malformed(line, "the rotation R has no nearest rotation"))?,
        None => {
            return Err(lines.malformed(
                line,
                format!(
                    "R is not a rotation: ‖RᵀR − I‖_F = {err:e} exceeds the tolerance \
                     {KITTI_ORTHOGONALITY_TOL:e} (CONVENTIONS.md, \"Files\")"
                ),
            ));
        }
    };
    let [w, x, y, z] = q.to_wxyz();
    Ok([v[3], v[7], v[11], w, x, y, z])
}

/// The schema of a trajectory read as Arrow: `t` (TUM only) and the pose `tx, ty, tz, qw, qx,
/// qy, qz`, all Float64, not nullable.
pub(super) fn schema(kind: Text) -> SchemaRef {
    let names: &[&str] = match kind {
        Text::Tum => &["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"],
        Text::Kitti => &["tx", "ty", "tz", "qw", "qx", "qy", "qz"],
    };
    Arc::new(Schema::new(
        names
            .iter()
            .map(|n| Field::new(*n, DataType::Float64, false))
            .collect::<Vec<_>>(),
    ))
}

/// A TUM or KITTI trajectory read line by line, [`BATCH_ROWS`] rows per batch.
pub(super) struct TextSource {
    lines: Lines,
    kind: Text,
    schema: SchemaRef,
    rows: u64,
    index: usize,
    done: bool,
}

impl TextSource {
    pub(super) fn new(lines: Lines, kind: Text) -> Self {
        Self {
            lines,
            kind,
            schema: schema(kind),
            rows: 0,
            index: 0,
            done: false,
        }
    }

    fn read_batch(&mut self) -> Result<Option<InputBatch>> {
        let width = self.schema.fields().len();
        let mut cols: Vec<Vec<f64>> = (0..width).map(|_| Vec::new()).collect();
        let mut n = 0usize;
        while n < BATCH_ROWS {
            let Some((line, d)) = self.lines.next_data()? else {
                break;
            };
            match self.kind {
                Text::Tum => {
                    let row = tum_row(&self.lines, line, &d)?;
                    for (c, v) in cols.iter_mut().zip(row) {
                        c.push(v);
                    }
                }
                Text::Kitti => {
                    let row = kitti_row(&self.lines, line, &d)?;
                    for (c, v) in cols.iter_mut().zip(row) {
                        c.push(v);
                    }
                }
            }
            n += 1;
        }
        if n == 0 {
            return Ok(None);
        }
        let arrays: Vec<ArrayRef> = cols
            .into_iter()
            .map(|c| Arc::new(Float64Array::from(c)) as ArrayRef)
            .collect();
        let batch =
            RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| Error::Malformed {
                file: self.lines.name.clone(),
                reason: e.to_string(),
            })?;
        let b = InputBatch {
            batch,
            first_row: self.rows,
            index: self.index,
            part: 0,
        };
        self.rows += n as u64;
        self.index += 1;
        Ok(Some(b))
    }
}

impl BatchSource for TextSource {
    fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    fn file_name(&self) -> &str {
        &self.lines.name
    }

    fn format(&self) -> InputFormat {
        match self.kind {
            Text::Tum => InputFormat::Tum,
            Text::Kitti => InputFormat::Kitti,
        }
    }

    fn total_rows(&self) -> Option<u64> {
        None
    }

    fn rows_read(&self) -> u64 {
        self.rows
    }

    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.done {
            return Ok(None);
        }
        let r = self.read_batch();
        if !matches!(r, Ok(Some(_))) {
            self.done = true;
        }
        r
    }
}
