//! `rigid convert`: between the SO(3) representations, between poses and twists, and between
//! file formats.

use arrow_schema::Schema;
use rigid_arrow::{
    FloatBufs, FloatVecs, Role, RoleColumns, append_columns, bool_column, describe_columns,
    find_role, recognise, replace_role,
};

use super::at;
use crate::by_width;
use crate::cli::Rep;
use crate::common::{CliError, Ctx, Res, Widened, float_vecs, open, read_role, role_label, stream};
use crate::ops::{OpError, Rot};

/// The role of a representation.
fn role_of(r: Rep) -> Role {
    match r {
        Rep::Quat => Role::Quaternion,
        Rep::Rotvec => Role::RotationVector,
        Rep::Matrix => Role::Matrix,
        Rep::EulerZyx => Role::Euler,
        Rep::Pose => Role::Pose,
        Rep::Twist => Role::Twist,
    }
}

fn rep_name(r: Rep) -> &'static str {
    match r {
        Rep::Quat => "quat",
        Rep::Rotvec => "rotvec",
        Rep::Matrix => "matrix",
        Rep::EulerZyx => "euler-zyx",
        Rep::Pose => "pose",
        Rep::Twist => "twist",
    }
}

fn rep_of(r: Role) -> Option<Rep> {
    Some(match r {
        Role::Quaternion => Rep::Quat,
        Role::RotationVector => Rep::Rotvec,
        Role::Matrix => Rep::Matrix,
        Role::Euler => Rep::EulerZyx,
        Role::Pose => Rep::Pose,
        Role::Twist => Rep::Twist,
        _ => return None,
    })
}

fn is_se3(r: Rep) -> bool {
    matches!(r, Rep::Pose | Rep::Twist)
}

/// The one representation the schema holds (a pose's quaternion is part of the pose; a
/// quaternion with translation-like columns is half a pose, an error).
fn infer(schema: &Schema, file: &str, ctx: &Ctx) -> Res<RoleColumns> {
    // Part of a representation beside a whole one (`qw, qx, qy` beside `rx, ry, rz`, `rx`
    // alone beside `qw..qz`) is never skipped: which one was meant is not known.
    for role in [
        Role::Quaternion,
        Role::RotationVector,
        Role::Matrix,
        Role::Euler,
        Role::Twist,
    ] {
        if let Err(e @ rigid_arrow::Error::MissingColumn { .. }) =
            find_role(schema, file, role, &ctx.recognize)
        {
            return Err(CliError::data(format!(
                "{e}; name the representation to convert with --from"
            )));
        }
    }
    let rec = recognise(schema, file, &ctx.recognize);
    let has_pose = rec.get(Role::Pose).is_some();
    if !has_pose && rec.get(Role::Quaternion).is_some() {
        match find_role(schema, file, Role::Pose, &ctx.recognize) {
            Err(rigid_arrow::Error::NoRole { .. }) | Ok(_) => {}
            Err(e) => return Err(e.into()),
        }
    }
    let found: Vec<&RoleColumns> = rec
        .roles
        .iter()
        .filter(|r| rep_of(r.role).is_some() && !(has_pose && r.role == Role::Quaternion))
        .collect();
    match found.len() {
        1 => Ok(found[0].clone()),
        0 => match rec.problems.into_iter().next() {
            Some(p) => Err(p.into()),
            None => Err(CliError::data(format!(
                "{file}: no rotation or pose columns found (expected qw..qz, rx..rz, r00..r22, \
                 roll/pitch/yaw, tx..tz with qw..qz, or vx..vz with wx..wz; other layouts and \
                 names with --quat and --quat-order, --matrix, --translation); {}",
                describe_columns(schema)
            ))),
        },
        _ => {
            let names: Vec<&str> = found
                .iter()
                .filter_map(|r| rep_of(r.role).map(rep_name))
                .collect();
            Err(CliError::data(format!(
                "{file}: several representations present ({}); name one with --from",
                names.join(", ")
            )))
        }
    }
}

/// The SO(3) representation of `r` (an SO(3) one: the caller checked).
fn rot_of(r: Rep) -> Rot {
    match r {
        Rep::Quat => Rot::Quat,
        Rep::Rotvec => Rot::RotVec,
        Rep::Matrix => Rot::Matrix,
        _ => Rot::Euler,
    }
}

/// `rigid convert`: to the representation `to`, or (`None`) only to OUT's format, every column
/// as it is.
pub fn convert(
    ctx: &Ctx,
    input: &str,
    output: &str,
    to: Option<Rep>,
    from: Option<Rep>,
) -> Res<u64> {
    let reader = open(ctx, input)?;
    let Some(to) = to else {
        return stream(ctx, reader, output, &[], "converting", |b| {
            Ok(b.batch.clone())
        });
    };
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let src = match from {
        Some(r) => find_role(&schema, &file, role_of(r), &ctx.recognize)?,
        None => infer(&schema, &file, ctx)?,
    };
    let Some(from) = rep_of(src.role) else {
        return Err(CliError::data(format!(
            "{file}: the columns found are not a rotation or pose representation"
        )));
    };
    if is_se3(from) != is_se3(to) {
        return Err(CliError::data(format!(
            "{file}: cannot convert {} to {}: SO(3) representations (quat, rotvec, matrix, \
             euler-zyx) and SE(3) ones (pose, twist) do not convert into each other",
            rep_name(from),
            rep_name(to)
        )));
    }
    let label = role_label(&src, &schema);
    let to_role = role_of(to);
    // A stale gimbal_lock column is replaced by the new one.
    let drop_lock = to == Rep::EulerZyx;
    let mut scratch = FloatBufs::new();
    stream(ctx, reader, output, &[], "converting", |b| {
        let s = read_role(ctx, &src, b, &mut scratch)?;
        let err = at(&file, &label, b);
        let (values, lock) = if is_se3(from) {
            let (fp, tp) = (from == Rep::Pose, to == Rep::Pose);
            let w = by_width!(s, |w, c| (|| -> Result<_, OpError> {
                w::convert_se3(w::Se3In::new(fp, c)?, tp, ctx.invalid)
            })());
            (float_vecs(w.lift().map_err(err)?), None)
        } else {
            let (fr, tr) = (rot_of(from), rot_of(to));
            let w = by_width!(s, |w, c| (|| -> Result<_, OpError> {
                w::convert_rot(w::RotIn::new(fr, c)?, tr, ctx.invalid)
            })());
            match w.lift().map_err(err)? {
                Widened::F32((v, l)) => (FloatVecs::F32(v), l),
                Widened::F64((v, l)) => (FloatVecs::F64(v), l),
            }
        };
        let mut out = replace_role(&b.batch, &src, to_role, values)?;
        if drop_lock && let Ok(i) = out.schema().index_of("gimbal_lock") {
            let keep: Vec<usize> = (0..out.num_columns()).filter(|&k| k != i).collect();
            out = out
                .project(&keep)
                .map_err(|e| CliError::data(e.to_string()))?;
        }
        if let Some(lock) = lock {
            out = append_columns(&out, vec![bool_column("gimbal_lock", lock)])?;
        } else if drop_lock {
            let n = out.num_rows();
            out = append_columns(&out, vec![bool_column("gimbal_lock", vec![false; n])])?;
        }
        Ok(out)
    })
}
