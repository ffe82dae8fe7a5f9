//! `rigid validate`: can a file of rotations or poses be trusted? A report per check
//! (quaternion norm, matrix orthogonality and determinant, pose quaternion norm, non-finite
//! values), streamed batch by batch; exit 0 when every row passes, 3 when rows fail.

use rigid_arrow::{
    Error as ArrowError, FloatBufs, FloatSlices, NullPolicy, Role, RoleColumns, find_role,
};
use rigid_validate::{Components, Report, Validator};

use crate::common::{CliError, Ctx, Progress, Res, open};

/// The roles `validate` checks, found strictly: absent roles are skipped, present but unusable
/// ones (wrong type, mixed floats, no quaternion order) are a data error. A pose's quaternion
/// columns are checked once, as the pose.
fn roles(ctx: &Ctx, schema: &arrow_schema::Schema, file: &str) -> Res<Vec<RoleColumns>> {
    let mut found = Vec::new();
    for role in [Role::Quaternion, Role::Matrix, Role::Pose] {
        match find_role(schema, file, role, &ctx.recognize) {
            Ok(rc) => found.push(rc),
            Err(ArrowError::NoRole { .. } | ArrowError::MissingColumn { .. }) => {}
            Err(e) => return Err(e.into()),
        }
    }
    if let Some(pose) = found.iter().find(|r| r.role == Role::Pose).cloned() {
        found.retain(|r| {
            !(r.role == Role::Quaternion && r.columns.iter().all(|c| pose.columns.contains(c)))
        });
    }
    Ok(found)
}

/// `rigid validate`: the report of `input` (nulls in a checked column are a data error).
pub fn validate(ctx: &Ctx, input: &str, tolerance: Option<f64>) -> Res<Report> {
    rigid_cli::parse::check_tolerance(tolerance)?;
    let mut reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let roles = roles(ctx, &schema, &file)?;
    let mut v = Validator::new(tolerance);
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
            match rc.role {
                Role::Quaternion => v.push_quaternions(b.first_row, c),
                Role::Matrix => v.push_matrices(b.first_row, c),
                _ => v.push_poses(b.first_row, c),
            }
            .map_err(|e| CliError::data(format!("{file}: {e}")))?;
        }
        let n = b.batch.num_rows() as u64;
        rows += n;
        progress.add(n);
    }
    v.note_total_rows(rows);
    Ok(v.finish())
}
