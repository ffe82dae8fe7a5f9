//! `rigid validate`: can a file of rotations or poses be trusted? A report per check
//! (quaternion norm, matrix orthogonality and determinant, pose quaternion norm, non-finite
//! values), streamed batch by batch; exit 0 when every row passes, 3 when rows fail.
//!
//! There is no verdict on nothing: a file without any column `validate` checks (quaternion,
//! rotation matrix, pose), or with only part of one (`qw, qx, qy` without `qz`, a column named by
//! `--quat`/`--matrix` that is not there), is a data error (exit 1) listing the columns found
//! and the names and flags `validate` looks for. A file that has the columns but no rows gives a
//! report of its checks with `rows: 0` (exit 0; the table says that no row was checked).

use rigid_arrow::{
    Error as ArrowError, FloatBufs, FloatSlices, FloatType, NullPolicy, Role, RoleColumns,
    find_role,
};
use rigid_validate::{Components, Report, Validator};

use crate::common::{CliError, Ctx, Progress, Res, open};

/// What `validate` looks for, for the message of a file with nothing to check.
const LOOKS_FOR: &str = "a quaternion (qw, qx, qy, qz, or one FixedSizeList<float, 4> column \
     with --quat-order wxyz|xyzw, or --quat COL), a rotation matrix (r00 .. r22, or one \
     FixedSizeList<float, 9> or fixed_shape_tensor column, or --matrix COL) or a pose (tx, ty, \
     tz with a quaternion)";

/// At most this many columns are listed in the message of a file with nothing to check.
const MAX_LISTED_COLUMNS: usize = 20;

/// The columns of `schema` as `name (type)`, the first [`MAX_LISTED_COLUMNS`] of them.
fn columns_found(schema: &arrow_schema::Schema) -> String {
    let fields = schema.fields();
    if fields.is_empty() {
        return "no columns".to_owned();
    }
    let mut listed: Vec<String> = fields
        .iter()
        .take(MAX_LISTED_COLUMNS)
        .map(|f| format!("{} ({})", f.name(), f.data_type()))
        .collect();
    if fields.len() > MAX_LISTED_COLUMNS {
        listed.push(format!("and {} more", fields.len() - MAX_LISTED_COLUMNS));
    }
    format!("columns {}", listed.join(", "))
}

/// The roles `validate` checks, found strictly: absent roles are skipped; present but unusable
/// ones (wrong type, mixed floats, no quaternion order) and partly present ones (a missing
/// component column, a named column that does not exist) are a data error. A pose's quaternion
/// columns are checked once, as the pose. No role at all is a data error naming the columns
/// found and what `validate` looks for.
fn roles(ctx: &Ctx, schema: &arrow_schema::Schema, file: &str) -> Res<Vec<RoleColumns>> {
    let mut found = Vec::new();
    for role in [Role::Quaternion, Role::Matrix, Role::Pose] {
        match find_role(schema, file, role, &ctx.recognize) {
            Ok(rc) => found.push(rc),
            Err(ArrowError::NoRole { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    if let Some(pose) = found.iter().find(|r| r.role == Role::Pose).cloned() {
        found.retain(|r| {
            !(r.role == Role::Quaternion && r.columns.iter().all(|c| pose.columns.contains(c)))
        });
    }
    if found.is_empty() {
        return Err(CliError::data(format!(
            "{file}: nothing to validate: found {}; validate checks {LOOKS_FOR}",
            columns_found(schema)
        )));
    }
    Ok(found)
}

/// Registers the check of `rc` with no rows, so that the report lists it (with the width's
/// default tolerance) even when the file has no batches.
fn register(v: &mut Validator, rc: &RoleColumns) -> Res<()> {
    let e32: [&[f32]; 9] = [&[]; 9];
    let e64: [&[f64]; 9] = [&[]; 9];
    let k = rc.role.width();
    let c = match rc.float {
        FloatType::F32 => Components::F32(&e32[..k]),
        FloatType::F64 => Components::F64(&e64[..k]),
    };
    push(v, rc.role, 0, c).map_err(|e| CliError::data(format!("{}: {e}", rc.file)))
}

fn push(
    v: &mut Validator,
    role: Role,
    first_row: u64,
    c: Components<'_>,
) -> Result<(), rigid_validate::ShapeError> {
    match role {
        Role::Quaternion => v.push_quaternions(first_row, c),
        Role::Matrix => v.push_matrices(first_row, c),
        _ => v.push_poses(first_row, c),
    }
}

/// `rigid validate`: the report of `input` (nulls in a checked column are a data error; a file
/// with nothing to check is one too, see the module docs).
pub fn validate(ctx: &Ctx, input: &str, tolerance: Option<f64>) -> Res<Report> {
    crate::parse::check_tolerance(tolerance)?;
    let mut reader = open(ctx, input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let roles = roles(ctx, &schema, &file)?;
    let mut v = Validator::new(tolerance);
    for rc in &roles {
        register(&mut v, rc)?;
    }
    // Only the checked columns are read (a Parquet input skips the others).
    let keep: Vec<usize> = roles
        .iter()
        .flat_map(|r| r.columns.iter().copied())
        .collect();
    reader.project(&keep)?;
    let mut scratch = FloatBufs::new();
    let mut progress = Progress::for_reader(ctx, "validating", &reader);
    let mut rows = 0u64;
    while let Some(b) = reader.next_batch()? {
        for rc in &roles {
            let s = rc.read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)?;
            let c = match &s {
                FloatSlices::F32(x) => Components::F32(x),
                FloatSlices::F64(x) => Components::F64(x),
            };
            push(&mut v, rc.role, b.first_row, c)
                .map_err(|e| CliError::data(format!("{file}: {e}")))?;
        }
        let n = b.batch.num_rows() as u64;
        rows += n;
        progress.add(n);
    }
    v.note_total_rows(rows);
    Ok(v.finish())
}
