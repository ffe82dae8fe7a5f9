//! `rigid compose`: A ∘ B row by row (B of one row broadcasts), read in A's batch sizes.

use std::cell::{Cell, RefCell};

use rigid_arrow::{FloatBufs, FloatSlices, InputBatch, Role, RoleColumns, replace_role};

use super::{at, pose_or_quat};
use crate::common::{
    CliError, Ctx, Res, Widened, float_vecs, narrow, open, read_role, role_label, row_error,
    slices_to_f64, stream_checked,
};
use crate::ops::{Input, OpError, RowErr};

/// Rows of B, buffered so they can be handed out in A's batch sizes.
struct Rows {
    reader: rigid_arrow::Reader,
    rc: RoleColumns,
    label: String,
    buf: Vec<Vec<f64>>,
    /// Row number (over the whole file) of `buf`'s first row.
    first: u64,
    done: bool,
}

impl Rows {
    fn fill(&mut self, ctx: &Ctx, n: usize) -> Res<()> {
        let mut scratch = FloatBufs::new();
        while self.buf[0].len() < n && !self.done {
            match self.reader.next_batch()? {
                None => self.done = true,
                Some(b) => {
                    let s = read_role(ctx, &self.rc, &b, &mut scratch)?;
                    for (d, c) in self.buf.iter_mut().zip(slices_to_f64(&s)) {
                        d.extend(c);
                    }
                }
            }
        }
        Ok(())
    }

    /// The next `n` rows (fewer at the end) and the row number of the first.
    fn take(&mut self, ctx: &Ctx, n: usize) -> Res<(Vec<Vec<f64>>, u64)> {
        self.fill(ctx, n)?;
        let k = n.min(self.buf[0].len());
        let out: Vec<Vec<f64>> = self
            .buf
            .iter_mut()
            .map(|c| c.drain(..k).collect())
            .collect();
        let first = self.first;
        self.first += k as u64;
        Ok((out, first))
    }
}

/// `rigid compose`.
pub fn compose(ctx: &Ctx, a: &str, b: &str, output: &str) -> Res<u64> {
    if a == "-" && b == "-" {
        return Err(CliError::usage("A and B cannot both be stdin"));
    }
    let reader = open(ctx, a)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = pose_or_quat(ctx, &schema, &file)?;
    let is_pose = rc.role == Role::Pose;
    let label = role_label(&rc, &schema);
    let rb = open(ctx, b)?;
    let bschema = rb.schema();
    let bfile = rb.file_name().to_owned();
    let brc = pose_or_quat(ctx, &bschema, &bfile)?;
    if brc.role != rc.role {
        return Err(CliError::data(format!(
            "{file} holds {}s but {bfile} holds {}s: compose needs both of one kind",
            rc.role.name(),
            brc.role.name()
        )));
    }
    let blabel = role_label(&brc, &bschema);
    let mut rows = Rows {
        reader: rb,
        rc: brc.clone(),
        label: blabel,
        buf: vec![Vec::new(); brc.components.len()],
        first: 0,
        done: false,
    };
    rows.fill(ctx, 2)?;
    let broadcast = rows.done && rows.buf[0].len() == 1;
    let one = broadcast.then(|| rows.buf.clone());
    let rows = RefCell::new(rows);
    let mut scratch = FloatBufs::new();
    let a_rows = Cell::new(0u64);
    let f = |batch: &InputBatch| {
        let s = read_role(ctx, &rc, batch, &mut scratch)?;
        let n = batch.batch.num_rows();
        let mut rows = rows.borrow_mut();
        let (bv, bfirst) = match &one {
            Some(v) => (v.clone(), 0),
            None => {
                let (v, first) = rows.take(ctx, n)?;
                if v[0].len() < n {
                    return Err(CliError::data(format!(
                        "{bfile}: has {} rows, fewer than {file}",
                        first + v[0].len() as u64,
                    )));
                }
                (v, first)
            }
        };
        a_rows.set(batch.first_row + n as u64);
        let aerr = at(&file, &label, batch);
        let berr = |e: RowErr| {
            let row = if one.is_some() {
                0
            } else {
                bfirst + e.row as u64
            };
            row_error(&bfile, &rows.label, row, &e.what)
        };
        let w = match s {
            FloatSlices::F32(v) => {
                use crate::ops::f32 as w;
                let b32 = narrow(&bv);
                Widened::F32((|| -> Result<_, OpError> {
                    let va = w::PoseOrQuat::new(is_pose, &v)?;
                    let vb = w::PoseOrQuat::new(is_pose, &w::slices(&b32))?;
                    w::compose(va, vb, ctx.invalid)
                })())
            }
            FloatSlices::F64(v) => {
                use crate::ops::f64 as w;
                Widened::F64((|| -> Result<_, OpError> {
                    let va = w::PoseOrQuat::new(is_pose, &v)?;
                    let vb = w::PoseOrQuat::new(is_pose, &w::slices(&bv))?;
                    w::compose(va, vb, ctx.invalid)
                })())
            }
        };
        let values = float_vecs(w.lift().map_err(|e| match e {
            OpError::Row(Input::Second, e) => berr(e),
            e => aerr(e),
        })?);
        Ok(replace_role(&batch.batch, &rc, rc.role, values)?)
    };
    // B longer than A is found before OUT is renamed into place.
    let check = || {
        if one.is_none() {
            let mut rows = rows.borrow_mut();
            rows.fill(ctx, 1)?;
            if !rows.buf[0].is_empty() {
                return Err(CliError::data(format!(
                    "{bfile}: has more rows than {file} ({})",
                    a_rows.get()
                )));
            }
        }
        Ok(())
    };
    stream_checked(ctx, reader, output, &[b], "composing", f, check)
}
