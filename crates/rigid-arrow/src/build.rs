//! Building output batches: replace one role's columns, append columns; everything else passes
//! through as the same arrays.

use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, Float64Array, RecordBatch,
    RecordBatchOptions, StructArray,
};
use arrow_buffer::{NullBuffer, ScalarBuffer};
use arrow_schema::{DataType, Field, FieldRef, Schema};

use crate::Result;
use crate::access::FloatVecs;
use crate::error::Error;
use crate::role::Role;
use crate::schema::{Component, RoleColumns};

/// Component vectors moved into Arrow buffers (no copy; clones are reference counts).
enum Comps {
    F32(Vec<ScalarBuffer<f32>>),
    F64(Vec<ScalarBuffer<f64>>),
}

impl Comps {
    fn new(values: FloatVecs) -> Self {
        match values {
            FloatVecs::F32(v) => Comps::F32(v.into_iter().map(ScalarBuffer::from).collect()),
            FloatVecs::F64(v) => Comps::F64(v.into_iter().map(ScalarBuffer::from).collect()),
        }
    }
}

fn float_array(values: &Comps, k: usize, nulls: Option<NullBuffer>) -> ArrayRef {
    match values {
        Comps::F32(v) => Arc::new(Float32Array::new(v[k].clone(), nulls)),
        Comps::F64(v) => Arc::new(Float64Array::new(v[k].clone(), nulls)),
    }
}

/// Interleave the components (slot `s` of each entry holds component `by_slot[s]`).
#[allow(clippy::needless_range_loop)]
fn interleaved(values: &Comps, by_slot: &[usize], rows: usize) -> ArrayRef {
    let width = by_slot.len();
    match values {
        Comps::F32(v) => {
            let mut out = Vec::with_capacity(rows * width);
            for r in 0..rows {
                out.extend(by_slot.iter().map(|&k| v[k][r]));
            }
            Arc::new(Float32Array::from(out))
        }
        Comps::F64(v) => {
            let mut out = Vec::with_capacity(rows * width);
            for r in 0..rows {
                out.extend(by_slot.iter().map(|&k| v[k][r]));
            }
            Arc::new(Float64Array::from(out))
        }
    }
}

fn check_values(values: &FloatVecs, width: usize, rows: usize) -> Result<()> {
    if values.width() != width {
        return Err(Error::Shape {
            reason: format!("expected {width} components, got {}", values.width()),
        });
    }
    let n = values.rows()?;
    if width > 0 && n != rows {
        return Err(Error::Shape {
            reason: format!("expected {rows} rows, got {n}"),
        });
    }
    Ok(())
}

fn batch_from(schema: Schema, columns: Vec<ArrayRef>, rows: usize) -> Result<RecordBatch> {
    let options = RecordBatchOptions::new().with_row_count(Some(rows));
    RecordBatch::try_new_with_options(Arc::new(schema), columns, &options).map_err(|e| {
        Error::Shape {
            reason: format!("cannot build the output batch: {e}"),
        }
    })
}

/// Replace the columns of role `old` in `batch` by `values` (the components of `new_role`, in
/// its component order, one vector of `batch.num_rows()` values each).
///
/// - `new_role == old.role`: transformed in place; every used column keeps its name, layout
///   (flat, upper-case, FixedSizeList, Struct, tensor), field metadata and null bits. `values`
///   must have the old float type.
/// - otherwise: a new representation; the old columns are removed and `new_role`'s flat columns
///   ([`Role::flat_names`]) stand where the first removed column stood, carrying the old
///   row-level nulls (see [`RoleColumns::row_nulls`]).
///
/// All other columns pass through unchanged and in order (the same `Arc`'d arrays). The output
/// schema depends only on the input schema, `old`, `new_role` and the float type, so every batch
/// of a file gets the same one; call it on `RecordBatch::new_empty(schema)` with empty vectors
/// to get the schema before the first batch.
///
/// # Errors
/// [`Error::Shape`] when `values` has the wrong number of components or rows, when an in-place
/// replacement changes the float type, or when a new column's name is already taken.
pub fn replace_role(
    batch: &RecordBatch,
    old: &RoleColumns,
    new_role: Role,
    values: FloatVecs,
) -> Result<RecordBatch> {
    let rows = batch.num_rows();
    check_values(&values, new_role.width(), rows)?;
    let float = values.float_type();
    let values = Comps::new(values);
    let schema = batch.schema();
    if old.columns.iter().any(|&i| i >= schema.fields().len()) {
        return Err(Error::Shape {
            reason: "role columns outside the batch".into(),
        });
    }
    if new_role == old.role {
        if float != old.float {
            return Err(Error::Shape {
                reason: format!("in-place {} must keep its float type", old.role),
            });
        }
        let mut columns: Vec<ArrayRef> = batch.columns().to_vec();
        for &index in &old.columns {
            columns[index] = rebuild(batch.column(index), index, old, &values, rows)?;
        }
        return batch_from(schema.as_ref().clone(), columns, rows);
    }

    // A new representation, flat, where the first old column stood.
    let first = old.columns[0];
    let nullable = old
        .columns
        .iter()
        .any(|&i| field_has_nullable(schema.field(i)));
    let nulls = old.row_nulls(batch);
    let names = new_role.flat_names();
    for name in names {
        let clash = schema
            .fields()
            .iter()
            .enumerate()
            .any(|(i, f)| f.name() == name && !old.columns.contains(&i));
        if clash {
            return Err(Error::Shape {
                reason: format!("{}: output column '{name}' already exists", old.file),
            });
        }
    }
    let mut fields: Vec<FieldRef> = Vec::with_capacity(schema.fields().len() + names.len());
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(fields.capacity());
    for (i, f) in schema.fields().iter().enumerate() {
        if i == first {
            for (k, name) in names.iter().enumerate() {
                fields.push(Arc::new(Field::new(
                    *name,
                    float.data_type(),
                    nullable || nulls.is_some(),
                )));
                columns.push(float_array(&values, k, nulls.clone()));
            }
        }
        if !old.columns.contains(&i) {
            fields.push(f.clone());
            columns.push(batch.column(i).clone());
        }
    }
    let schema = Schema::new_with_metadata(fields, schema.metadata().clone());
    batch_from(schema, columns, rows)
}

fn field_has_nullable(f: &Field) -> bool {
    f.is_nullable()
        || match f.data_type() {
            DataType::Struct(children) => children.iter().any(|c| c.is_nullable()),
            DataType::FixedSizeList(child, _) => child.is_nullable(),
            _ => false,
        }
}

/// The new array for top-level column `index` of role `old`, in its own layout.
fn rebuild(
    array: &ArrayRef,
    index: usize,
    old: &RoleColumns,
    values: &Comps,
    rows: usize,
) -> Result<ArrayRef> {
    let mine: Vec<(usize, Component)> = old
        .components
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, c)| c.column_index() == index)
        .collect();
    match mine.first().map(|m| m.1) {
        Some(Component::Column { .. }) => {
            Ok(float_array(values, mine[0].0, array.nulls().cloned()))
        }
        Some(Component::StructChild { .. }) => {
            let s = array
                .as_any()
                .downcast_ref::<StructArray>()
                .ok_or_else(|| Error::Shape {
                    reason: "expected a struct column".into(),
                })?;
            let mut children: Vec<ArrayRef> = s.columns().to_vec();
            for &(k, c) in &mine {
                if let Component::StructChild { child, .. } = c {
                    let n = children[child].nulls().cloned();
                    children[child] = float_array(values, k, n);
                }
            }
            let out = StructArray::try_new(s.fields().clone(), children, s.nulls().cloned())
                .map_err(|e| Error::Shape {
                    reason: e.to_string(),
                })?;
            Ok(Arc::new(out))
        }
        Some(Component::ListSlot { width, .. }) => {
            let l = array
                .as_any()
                .downcast_ref::<FixedSizeListArray>()
                .ok_or_else(|| Error::Shape {
                    reason: "expected a FixedSizeList column".into(),
                })?;
            let mut by_slot = vec![usize::MAX; width];
            for &(k, c) in &mine {
                if let Component::ListSlot { slot, .. } = c {
                    by_slot[slot] = k;
                }
            }
            if by_slot.contains(&usize::MAX) {
                return Err(Error::Shape {
                    reason: "list slot without a component".into(),
                });
            }
            let DataType::FixedSizeList(child, size) = l.data_type() else {
                return Err(Error::Shape {
                    reason: "expected a FixedSizeList column".into(),
                });
            };
            let flat = interleaved(values, &by_slot, rows);
            let out = FixedSizeListArray::try_new(child.clone(), *size, flat, l.nulls().cloned())
                .map_err(|e| Error::Shape {
                reason: e.to_string(),
            })?;
            Ok(Arc::new(out))
        }
        None => Ok(array.clone()),
    }
}

/// `columns` appended at the end of `batch` (all other columns unchanged).
///
/// # Errors
/// [`Error::Shape`] when a column has the wrong length or its name is already taken.
pub fn append_columns(
    batch: &RecordBatch,
    columns: Vec<(FieldRef, ArrayRef)>,
) -> Result<RecordBatch> {
    let schema = batch.schema();
    let mut fields: Vec<FieldRef> = schema.fields().iter().cloned().collect();
    let mut arrays: Vec<ArrayRef> = batch.columns().to_vec();
    for (f, a) in columns {
        if fields.iter().any(|g| g.name() == f.name()) {
            return Err(Error::Shape {
                reason: format!("output column '{}' already exists", f.name()),
            });
        }
        if a.len() != batch.num_rows() {
            return Err(Error::Shape {
                reason: format!(
                    "column '{}' has {} rows, the batch {}",
                    f.name(),
                    a.len(),
                    batch.num_rows()
                ),
            });
        }
        fields.push(f);
        arrays.push(a);
    }
    let schema = Schema::new_with_metadata(fields, schema.metadata().clone());
    batch_from(schema, arrays, batch.num_rows())
}

/// Flat non-nullable float columns named `names` from `values` (one name per component), for
/// [`append_columns`] (e.g. `Role::Quaternion.flat_names()`).
///
/// # Errors
/// [`Error::Shape`] when the counts or lengths disagree.
pub fn float_columns(names: &[&str], values: FloatVecs) -> Result<Vec<(FieldRef, ArrayRef)>> {
    let rows = values.rows()?;
    check_values(&values, names.len(), rows)?;
    let float = values.float_type();
    let values = Comps::new(values);
    Ok(names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let f: FieldRef = Arc::new(Field::new(*name, float.data_type(), false));
            (f, float_array(&values, k, None))
        })
        .collect())
}

/// A non-nullable Boolean column (e.g. `gimbal_lock`) for [`append_columns`].
#[inline]
#[must_use]
pub fn bool_column(name: &str, values: Vec<bool>) -> (FieldRef, ArrayRef) {
    let f: FieldRef = Arc::new(Field::new(name, DataType::Boolean, false));
    (f, Arc::new(BooleanArray::from(values)))
}
