//! Zero-copy access to a role's component slices, and the null check.

use arrow_array::{
    Array, FixedSizeListArray, Float32Array, Float64Array, RecordBatch, StructArray,
};
use arrow_buffer::NullBuffer;

use crate::Result;
use crate::error::Error;
use crate::role::FloatType;
use crate::schema::{Component, RoleColumns};

/// A role's component slices for one batch, in the role's component order, borrowed from the
/// Arrow buffers (or from caller-owned [`FloatBufs`] for interleaved columns).
#[derive(Clone, Debug, PartialEq)]
pub enum FloatSlices<'a> {
    /// Float32 components.
    F32(Vec<&'a [f32]>),
    /// Float64 components.
    F64(Vec<&'a [f64]>),
}

impl FloatSlices<'_> {
    /// Number of rows (0 when there are no components).
    #[inline]
    #[must_use]
    pub fn rows(&self) -> usize {
        match self {
            FloatSlices::F32(v) => v.first().map_or(0, |s| s.len()),
            FloatSlices::F64(v) => v.first().map_or(0, |s| s.len()),
        }
    }

    /// The float type.
    #[inline]
    #[must_use]
    pub fn float_type(&self) -> FloatType {
        match self {
            FloatSlices::F32(_) => FloatType::F32,
            FloatSlices::F64(_) => FloatType::F64,
        }
    }
}

/// Owned component vectors, one per component, handed to the output builders.
#[derive(Clone, Debug, PartialEq)]
pub enum FloatVecs {
    /// Float32 components.
    F32(Vec<Vec<f32>>),
    /// Float64 components.
    F64(Vec<Vec<f64>>),
}

impl FloatVecs {
    /// The float type.
    #[inline]
    #[must_use]
    pub fn float_type(&self) -> FloatType {
        match self {
            FloatVecs::F32(_) => FloatType::F32,
            FloatVecs::F64(_) => FloatType::F64,
        }
    }

    /// Number of components.
    #[inline]
    #[must_use]
    pub fn width(&self) -> usize {
        match self {
            FloatVecs::F32(v) => v.len(),
            FloatVecs::F64(v) => v.len(),
        }
    }

    /// The length of every component, or an error if they differ.
    pub(crate) fn rows(&self) -> Result<usize> {
        let lens: Vec<usize> = match self {
            FloatVecs::F32(v) => v.iter().map(Vec::len).collect(),
            FloatVecs::F64(v) => v.iter().map(Vec::len).collect(),
        };
        let n = lens.first().copied().unwrap_or(0);
        if lens.iter().any(|&l| l != n) {
            return Err(Error::Shape {
                reason: format!("component lengths differ: {lens:?}"),
            });
        }
        Ok(n)
    }
}

/// Caller-owned scratch for de-interleaving FixedSizeList columns; reuse it across batches so
/// its allocations are kept.
#[derive(Clone, Debug, Default)]
pub struct FloatBufs {
    f32: Vec<Vec<f32>>,
    f64: Vec<Vec<f64>>,
}

impl FloatBufs {
    /// Empty scratch.
    #[inline]
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
}

/// What to do with nulls in a used column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NullPolicy {
    /// A null is an error naming the column and the row (the default).
    #[default]
    Error,
    /// Nulls pass through: the values under them are read as stored, and the output keeps the
    /// null bits.
    PassThrough,
}

fn shape_err(rc: &RoleColumns, what: &str) -> Error {
    Error::Malformed {
        file: rc.file.clone(),
        reason: format!("{} columns: {what}", rc.role),
    }
}

fn primitive<'a, A: 'static>(rc: &RoleColumns, k: usize, a: &'a dyn Array) -> Result<&'a A> {
    a.as_any()
        .downcast_ref::<A>()
        .ok_or_else(|| Error::WrongType {
            file: rc.file.clone(),
            column: rc.names[k].clone(),
            found: a.data_type().clone(),
            expected: match rc.float {
                FloatType::F32 => "Float32",
                FloatType::F64 => "Float64",
            },
        })
}

/// The column of `batch` at `index`, checked to exist.
fn column<'a>(rc: &RoleColumns, batch: &'a RecordBatch, index: usize) -> Result<&'a dyn Array> {
    batch
        .columns()
        .get(index)
        .map(AsRef::as_ref)
        .ok_or_else(|| shape_err(rc, &format!("batch has no column {index}")))
}

fn strukt<'a>(rc: &RoleColumns, batch: &'a RecordBatch, index: usize) -> Result<&'a StructArray> {
    column(rc, batch, index)?
        .as_any()
        .downcast_ref::<StructArray>()
        .ok_or_else(|| shape_err(rc, "expected a struct column"))
}

fn list<'a>(
    rc: &RoleColumns,
    batch: &'a RecordBatch,
    index: usize,
) -> Result<&'a FixedSizeListArray> {
    column(rc, batch, index)?
        .as_any()
        .downcast_ref::<FixedSizeListArray>()
        .ok_or_else(|| shape_err(rc, "expected a FixedSizeList column"))
}

macro_rules! component_slice {
    ($rc:expr, $batch:expr, $k:expr, $arr:ty, $t:ty) => {{
        let rc: &RoleColumns = $rc;
        let batch: &RecordBatch = $batch;
        let k: usize = $k;
        let rows = batch.num_rows();
        let a: &dyn Array = match rc.components[k] {
            Component::Column { index } => column(rc, batch, index)?,
            Component::StructChild { index, child } => {
                let s = strukt(rc, batch, index)?;
                s.columns()
                    .get(child)
                    .map(AsRef::as_ref)
                    .ok_or_else(|| shape_err(rc, "struct child missing"))?
            }
            Component::ListSlot { .. } => unreachable!("list slots are copied"),
        };
        let values: &[$t] = primitive::<$arr>(rc, k, a)?.values();
        values
            .get(..rows)
            .ok_or_else(|| shape_err(rc, "a column is shorter than the batch"))?
    }};
}

macro_rules! deinterleave {
    ($rc:expr, $batch:expr, $k:expr, $arr:ty, $out:expr) => {{
        let rc: &RoleColumns = $rc;
        let Component::ListSlot { index, width, slot } = rc.components[$k] else {
            unreachable!("only list slots are copied")
        };
        let rows = $batch.num_rows();
        let l = list(rc, $batch, index)?;
        let values = primitive::<$arr>(rc, $k, l.values().as_ref())?.values();
        let need = rows
            .checked_mul(width)
            .ok_or_else(|| shape_err(rc, "list too long"))?;
        let values = values
            .get(..need)
            .ok_or_else(|| shape_err(rc, "list values shorter than the batch"))?;
        let out: &mut Vec<_> = $out;
        out.clear();
        out.extend(values.chunks_exact(width).map(|c| c[slot]));
    }};
}

impl RoleColumns {
    /// The role's component slices for `batch`, in the role's component order.
    ///
    /// Flat columns and struct children are borrowed from the Arrow buffers (zero copy, array
    /// offsets of sliced arrays applied); FixedSizeList slots are de-interleaved into `scratch`.
    /// With [`NullPolicy::Error`], a null is an error naming the column and its row
    /// `first_row + i` over the whole file.
    ///
    /// # Errors
    /// [`Error::Null`]; [`Error::WrongType`] / [`Error::Malformed`] when `batch` does not have the
    /// schema this role was recognised in.
    pub fn read<'a>(
        &self,
        batch: &'a RecordBatch,
        first_row: u64,
        nulls: NullPolicy,
        scratch: &'a mut FloatBufs,
    ) -> Result<FloatSlices<'a>> {
        if nulls == NullPolicy::Error {
            self.check_nulls(batch, first_row)?;
        }
        let n = self.components.len();
        match self.float {
            FloatType::F32 => {
                scratch.f32.resize_with(n, Vec::new);
                for k in 0..n {
                    if matches!(self.components[k], Component::ListSlot { .. }) {
                        deinterleave!(self, batch, k, Float32Array, &mut scratch.f32[k]);
                    }
                }
                let scratch: &'a FloatBufs = scratch;
                let mut out = Vec::with_capacity(n);
                for k in 0..n {
                    out.push(match self.components[k] {
                        Component::ListSlot { .. } => scratch.f32[k].as_slice(),
                        _ => component_slice!(self, batch, k, Float32Array, f32),
                    });
                }
                Ok(FloatSlices::F32(out))
            }
            FloatType::F64 => {
                scratch.f64.resize_with(n, Vec::new);
                for k in 0..n {
                    if matches!(self.components[k], Component::ListSlot { .. }) {
                        deinterleave!(self, batch, k, Float64Array, &mut scratch.f64[k]);
                    }
                }
                let scratch: &'a FloatBufs = scratch;
                let mut out = Vec::with_capacity(n);
                for k in 0..n {
                    out.push(match self.components[k] {
                        Component::ListSlot { .. } => scratch.f64[k].as_slice(),
                        _ => component_slice!(self, batch, k, Float64Array, f64),
                    });
                }
                Ok(FloatSlices::F64(out))
            }
        }
    }

    /// Error on the first null in any used column of `batch` (the lowest row; rows counted from
    /// `first_row`).
    ///
    /// # Errors
    /// [`Error::Null`] naming the column and the 0-based row over the whole file.
    pub fn check_nulls(&self, batch: &RecordBatch, first_row: u64) -> Result<()> {
        let mut first: Option<(usize, String)> = None;
        let mut note = |row: Option<usize>, name: &str| {
            if let Some(r) = row
                && first.as_ref().is_none_or(|(f, _)| r < *f)
            {
                first = Some((r, name.to_owned()));
            }
        };
        let first_null = |n: Option<&NullBuffer>| -> Option<usize> {
            n.filter(|n| n.null_count() > 0)
                .and_then(|n| n.iter().position(|valid| !valid))
        };
        let rows = batch.num_rows();
        for (k, c) in self.components.iter().enumerate() {
            match *c {
                Component::Column { index } => {
                    note(
                        first_null(column(self, batch, index)?.nulls()),
                        &self.names[k],
                    );
                }
                Component::StructChild { index, child } => {
                    let s = strukt(self, batch, index)?;
                    note(
                        first_null(s.nulls()),
                        batch.schema_ref().field(index).name(),
                    );
                    if let Some(ch) = s.columns().get(child) {
                        note(first_null(ch.nulls()), &self.names[k]);
                    }
                }
                Component::ListSlot { index, width, slot } => {
                    let l = list(self, batch, index)?;
                    let name = batch.schema_ref().field(index).name();
                    note(first_null(l.nulls()), name);
                    if let Some(n) = l.values().nulls().filter(|n| n.null_count() > 0) {
                        let row = (0..rows).find(|r| {
                            r.checked_mul(width)
                                .and_then(|i| i.checked_add(slot))
                                .is_some_and(|i| i < n.len() && n.is_null(i))
                        });
                        note(row, &self.names[k]);
                    }
                }
            }
        }
        match first {
            Some((row, column)) => Err(Error::Null {
                file: self.file.clone(),
                column,
                row: first_row + row as u64,
            }),
            None => Ok(()),
        }
    }

    /// The row-level nulls of the role in `batch`: a row is null when any used value or its
    /// parent struct/list entry is null. `None` when there are none.
    #[must_use]
    pub fn row_nulls(&self, batch: &RecordBatch) -> Option<NullBuffer> {
        let rows = batch.num_rows();
        let mut acc: Option<NullBuffer> = None;
        let mut add = |n: Option<&NullBuffer>| {
            if let Some(n) = n.filter(|n| n.null_count() > 0 && n.len() >= rows) {
                let n = n.slice(0, rows);
                acc = NullBuffer::union(acc.as_ref(), Some(&n));
            }
        };
        for c in &self.components {
            let Some(col) = batch.columns().get(c.column_index()) else {
                continue;
            };
            add(col.nulls());
            match *c {
                Component::Column { .. } => {}
                Component::StructChild { child, .. } => {
                    if let Some(s) = col.as_any().downcast_ref::<StructArray>()
                        && let Some(ch) = s.columns().get(child)
                    {
                        add(ch.nulls());
                    }
                }
                Component::ListSlot { width, slot, .. } => {
                    if let Some(l) = col.as_any().downcast_ref::<FixedSizeListArray>()
                        && let Some(n) = l.values().nulls().filter(|n| n.null_count() > 0)
                    {
                        let valid: Vec<bool> = (0..rows)
                            .map(|r| r * width + slot < n.len() && n.is_valid(r * width + slot))
                            .collect();
                        let nb = NullBuffer::from(valid);
                        add(Some(&nb));
                    }
                }
            }
        }
        acc
    }
}
