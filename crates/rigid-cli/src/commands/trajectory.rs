//! `rigid relative` (the steps of a trajectory) and `rigid accumulate` (their running product).

use rigid_arrow::{FloatBufs, FloatSlices, FloatVecs, Role, replace_role};

use super::{at, pose_or_quat};
use crate::common::{Ctx, Res, Widened, open, read_role, role_label, stream};
use crate::ops::OpError;

/// `rigid relative` (`accumulate = false`) and `rigid accumulate`.
pub fn trajectory(ctx: &Ctx, input: &str, output: &str, accumulate: bool) -> Res<u64> {
    let reader = open(ctx, input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = pose_or_quat(ctx, &schema, &file)?;
    let is_pose = rc.role == Role::Pose;
    let label = role_label(&rc, &schema);
    let mut scratch = FloatBufs::new();
    let mut carry: Option<[f64; 7]> = None;
    let what = if accumulate {
        "accumulating"
    } else {
        "differencing"
    };
    stream(ctx, reader, output, &[], what, |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let inv = ctx.invalid;
        let w = match s {
            FloatSlices::F32(v) => {
                use crate::ops::f32 as w;
                let c = carry.map(|c| c.map(|x| x as f32));
                let r = (|| -> Result<_, OpError> {
                    let v = w::PoseOrQuat::new(is_pose, &v)?;
                    if accumulate {
                        w::accumulate(v, c, inv)
                    } else {
                        w::relative(v, c, inv)
                    }
                })();
                Widened::F32(r.map(|(v, c)| (v, c.map(|c| c.map(f64::from)))))
            }
            FloatSlices::F64(v) => {
                use crate::ops::f64 as w;
                Widened::F64((|| -> Result<_, OpError> {
                    let v = w::PoseOrQuat::new(is_pose, &v)?;
                    if accumulate {
                        w::accumulate(v, carry, inv)
                    } else {
                        w::relative(v, carry, inv)
                    }
                })())
            }
        };
        let values = match w.lift().map_err(at(&file, &label, b))? {
            Widened::F32((v, c)) => {
                carry = c;
                FloatVecs::F32(v)
            }
            Widened::F64((v, c)) => {
                carry = c;
                FloatVecs::F64(v)
            }
        };
        Ok(replace_role(&b.batch, &rc, rc.role, values)?)
    })
}
