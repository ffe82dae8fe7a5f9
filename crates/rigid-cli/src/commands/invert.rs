//! `rigid invert`: the inverse of every pose or quaternion.

use rigid_arrow::{FloatBufs, Role, replace_role};

use super::{at, pose_or_quat};
use crate::by_width;
use crate::common::{Ctx, Res, float_vecs, open, read_role, role_label, stream};
use crate::ops::OpError;

/// `rigid invert`.
pub fn invert(ctx: &Ctx, input: &str, output: &str) -> Res<u64> {
    let reader = open(ctx, input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = pose_or_quat(ctx, &schema, &file)?;
    let is_pose = rc.role == Role::Pose;
    let label = role_label(&rc, &schema);
    let mut scratch = FloatBufs::new();
    stream(ctx, reader, output, &[], "inverting", |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let w = by_width!(s, |w, c| (|| -> Result<_, OpError> {
            w::invert(w::PoseOrQuat::new(is_pose, c)?, ctx.invalid)
        })());
        let values = float_vecs(w.lift().map_err(at(&file, &label, b))?);
        Ok(replace_role(&b.batch, &rc, rc.role, values)?)
    })
}
