//! The commands, one file per command (`relative` and `accumulate` share `trajectory.rs`).
//! Each reads its inputs' role columns into slices, calls [`crate::ops`] in the columns' width
//! and writes the result; the errors of [`crate::ops`] become one-line [`CliError`]s here.

pub mod align;
pub mod average;
pub mod bench;
pub mod compose;
pub mod convert;
pub mod demo;
pub mod deskew;
pub mod generate;
pub mod inspect;
pub mod integrate;
pub mod invert;
pub mod trajectory;
pub mod transform;
pub mod validate;

use arrow_schema::Schema;
use rigid_arrow::{InputBatch, Role, RoleColumns, describe_columns, find_role};

use crate::common::{CliError, Ctx, Res, row_error};
use crate::ops::OpError;

/// An [`OpError`] of one batch as the one-line message: a bad row names `file`, the columns
/// `label` and the row over the whole file; a length mismatch names the columns.
pub(crate) fn at(file: &str, label: &str, b: &InputBatch) -> impl Fn(OpError) -> CliError {
    let (file, label, first) = (file.to_owned(), label.to_owned(), b.first_row);
    move |e| match e {
        OpError::Row(_, e) => row_error(&file, &label, first + e.row as u64, &e.what),
        OpError::IndexOutOfRange { row, index } => row_error(
            &file,
            &label,
            first + row as u64,
            &format!("index {index} is out of range"),
        ),
        OpError::Length(l) => CliError::data(format!("{file}: columns {label}: {l}")),
    }
}

/// The pose role of a schema, or else its quaternion role (for compose, invert, relative,
/// accumulate). The file is read as quaternions only when it has no translation-like column
/// at all (no `tx`/`ty`/`tz`, no `--translation`, no list/struct translation candidate beside
/// its quaternion, see [`find_role`]); half a pose is an error.
fn pose_or_quat(ctx: &Ctx, schema: &Schema, file: &str) -> Res<RoleColumns> {
    match find_role(schema, file, Role::Pose, &ctx.recognize) {
        Ok(rc) => Ok(rc),
        Err(rigid_arrow::Error::NoRole { .. }) => {
            match find_role(schema, file, Role::Quaternion, &ctx.recognize) {
                Ok(rc) => Ok(rc),
                Err(rigid_arrow::Error::NoRole { .. }) => Err(CliError::data(format!(
                    "{file}: no pose (tx, ty, tz, qw, qx, qy, qz) or quaternion \
                     (qw, qx, qy, qz) columns; other layouts and names with --translation, \
                     --quat and --quat-order; {}",
                    describe_columns(schema)
                ))),
                Err(e) => Err(e.into()),
            }
        }
        Err(e) => Err(e.into()),
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arrow_array::RecordBatch;
    use arrow_schema::Schema;
    use rigid_arrow::InputBatch;
    use rigid_batch::LengthMismatch;

    use super::at;
    use crate::ops::{Input, OpError, RowErr};

    fn batch(first_row: u64) -> InputBatch {
        InputBatch {
            batch: RecordBatch::new_empty(Arc::new(Schema::empty())),
            first_row,
            index: 0,
            part: 0,
        }
    }

    #[test]
    fn op_errors_become_one_line_data_errors() {
        let b = batch(100);
        let e = at("in.arrow", "qw..qz", &b)(OpError::Row(
            Input::First,
            RowErr {
                row: 2,
                what: "quaternion of zero norm".to_owned(),
            },
        ));
        assert_eq!(
            e.msg,
            "in.arrow: column 'qw..qz', row 102: quaternion of zero norm"
        );
        let e = at("in.arrow", "qw..qz", &b)(OpError::Length(LengthMismatch {
            slice: "qz",
            len: 2,
            expected: 3,
        }));
        assert_eq!(
            e.msg,
            "in.arrow: columns qw..qz: slice `qz` has 2 elements, expected 3"
        );
        assert_eq!(e.code, 1);
    }
}
