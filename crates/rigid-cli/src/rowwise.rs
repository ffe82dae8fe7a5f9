//! The row-wise, streaming commands: convert, transform, compose, invert, relative, accumulate,
//! integrate.

use std::cell::RefCell;

use arrow_array::{Array, ArrayRef, cast::AsArray, types};
use arrow_schema::{DataType, Schema};
use rigid_arrow::{
    Component, FloatBufs, FloatSlices, FloatType, FloatVecs, InputBatch, Layout, Role, RoleColumns,
    append_columns, bool_column, check_unique_name, describe_columns, find_role, float_columns,
    recognise, replace_role,
};

use crate::by_width;
use crate::cli::Rep;
use crate::common::{
    CliError, Ctx, Res, RowErr, Widened, float_vecs, narrow, open, read_role, role_label,
    row_error, slices_to_f64, stream, stream_checked,
};
use rigid_cli::parse::{parse_initial, parse_pose};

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

fn rot_of(r: Rep) -> crate::f64::ops::Rot {
    use crate::f64::ops::Rot;
    match r {
        Rep::Quat => Rot::Quat,
        Rep::Rotvec => Rot::RotVec,
        Rep::Matrix => Rot::Matrix,
        _ => Rot::Euler,
    }
}

fn rot32(r: crate::f64::ops::Rot) -> crate::f32::ops::Rot {
    use crate::f32::ops::Rot as R;
    use crate::f64::ops::Rot;
    match r {
        Rot::Quat => R::Quat,
        Rot::RotVec => R::RotVec,
        Rot::Matrix => R::Matrix,
        Rot::Euler => R::Euler,
    }
}

/// A [`RowErr`] of a batch as the one-line message.
fn at(file: &str, label: &str, b: &InputBatch) -> impl Fn(RowErr) -> CliError {
    let (file, label, first) = (file.to_owned(), label.to_owned(), b.first_row);
    move |e| row_error(&file, &label, first + e.row as u64, &e.what)
}

/// `rigid convert`.
pub fn convert(ctx: &Ctx, input: &str, output: &str, to: Rep, from: Option<Rep>) -> Res<u64> {
    let reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let src = match from {
        Some(r) => find_role(&schema, &file, role_of(r), &ctx.recognize)?,
        None => infer(&schema, &file, ctx)?,
    };
    let from = rep_of(src.role).expect("a representation");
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
            let w = by_width!(s, |w, c| w::ops::convert_se3(fp, tp, c, ctx.invalid));
            (float_vecs(w.lift().map_err(err)?), None)
        } else {
            let (fr, tr) = (rot_of(from), rot_of(to));
            let w = match s {
                FloatSlices::F32(v) => Widened::F32(crate::f32::ops::convert_rot(
                    rot32(fr),
                    rot32(tr),
                    &v,
                    ctx.invalid,
                )),
                FloatSlices::F64(v) => {
                    Widened::F64(crate::f64::ops::convert_rot(fr, tr, &v, ctx.invalid))
                }
            };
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

/// All poses of a file, checked and normalised, widened to f64.
fn read_pose_table(ctx: &Ctx, path: &str) -> Res<Vec<Vec<f64>>> {
    let mut reader = open(path)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Pose, &ctx.recognize)?;
    let label = role_label(&rc, &schema);
    let mut table: Vec<Vec<f64>> = vec![Vec::new(); 7];
    let mut scratch = FloatBufs::new();
    while let Some(b) = reader.next_batch()? {
        let s = read_role(ctx, &rc, &b, &mut scratch)?;
        let w = by_width!(s, |w, c| {
            let mut rej = w::ops::Rejected::default();
            w::ops::poses_checked(c, ctx.invalid, &mut rej).map(|mut v| {
                rej.apply(&mut v);
                v
            })
        });
        let v = match w.lift().map_err(at(&file, &label, &b))? {
            Widened::F32(v) => v
                .iter()
                .map(|c| c.iter().map(|&x| f64::from(x)).collect())
                .collect(),
            Widened::F64(v) => v,
        };
        for (t, c) in table.iter_mut().zip(v) {
            t.extend(c);
        }
    }
    Ok(table)
}

/// An integer column as u32 row numbers: nulls and negative values are errors naming the row;
/// values past u32 become `u32::MAX` (out of range for any table).
fn index_values(file: &str, name: &str, a: &ArrayRef, first_row: u64) -> Res<Vec<u32>> {
    if let Some(n) = a.nulls()
        && let Some(r) = n.iter().position(|v| !v)
    {
        return Err(row_error(file, name, first_row + r as u64, "null index"));
    }
    macro_rules! signed {
        ($t:ty) => {{
            let v = a.as_primitive::<$t>().values();
            let mut out = Vec::with_capacity(v.len());
            for (i, &x) in v.iter().enumerate() {
                if x < 0 {
                    return Err(row_error(
                        file,
                        name,
                        first_row + i as u64,
                        &format!("negative index {x}"),
                    ));
                }
                out.push(u32::try_from(x).unwrap_or(u32::MAX));
            }
            out
        }};
    }
    macro_rules! unsigned {
        ($t:ty) => {{
            let v = a.as_primitive::<$t>().values();
            v.iter()
                .map(|&x| u32::try_from(x).unwrap_or(u32::MAX))
                .collect()
        }};
    }
    Ok(match a.data_type() {
        DataType::Int8 => signed!(types::Int8Type),
        DataType::Int16 => signed!(types::Int16Type),
        DataType::Int32 => signed!(types::Int32Type),
        DataType::Int64 => signed!(types::Int64Type),
        DataType::UInt8 => unsigned!(types::UInt8Type),
        DataType::UInt16 => unsigned!(types::UInt16Type),
        DataType::UInt32 => unsigned!(types::UInt32Type),
        DataType::UInt64 => unsigned!(types::UInt64Type),
        other => {
            return Err(CliError::data(format!(
                "{file}: column '{name}' has type {other}, expected an integer column"
            )));
        }
    })
}

/// `rigid transform`.
pub fn transform(
    ctx: &Ctx,
    input: &str,
    output: &str,
    pose: Option<&str>,
    poses: Option<(&str, &str)>,
    inverse: bool,
) -> Res<u64> {
    let one = pose.map(parse_pose).transpose()?;
    if one.is_some() {
        let r = &ctx.recognize;
        if r.quat.is_some() || r.quat_order.is_some() || r.translation.is_some() {
            return Err(CliError::usage(
                "--quat, --quat-order and --translation choose the columns of --poses FILE; \
                 with --pose they would not be used",
            ));
        }
    }
    let reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = find_role(&schema, &file, Role::Points, &ctx.recognize)?;
    if let Some(p) = one
        && rc.float == FloatType::F32
        && p.iter().any(|v| !(*v as f32).is_finite())
    {
        return Err(CliError::usage(format!(
            "--pose {}: the translation does not fit the Float32 points of {file} \
             (largest finite Float32 is {:e})",
            pose.unwrap_or_default(),
            f32::MAX
        )));
    }
    let table = match poses {
        Some((path, index)) => {
            let idx = schema.index_of(index).map_err(|_| {
                CliError::data(format!(
                    "{file}: missing index column '{index}' (--index); {}",
                    describe_columns(&schema)
                ))
            })?;
            check_unique_name(&schema, &file, idx)?;
            if !schema.field(idx).data_type().is_integer() {
                return Err(CliError::data(format!(
                    "{file}: column '{index}' has type {}, expected an integer column",
                    schema.field(idx).data_type()
                )));
            }
            if path == input && path == "-" {
                return Err(CliError::usage("IN and POSES cannot both be stdin"));
            }
            let t = read_pose_table(ctx, path)?;
            Some((t, idx, index.to_owned(), path.to_owned()))
        }
        None => None,
    };
    let others: Vec<&str> = poses.map(|p| p.0).into_iter().collect();
    let t32 = table
        .as_ref()
        .map(|t| crate::f32::ops::pose_table(&t.0))
        .filter(|_| rc.float == FloatType::F32);
    let mut scratch = FloatBufs::new();
    stream(ctx, reader, output, &others, "transforming", |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let values = match (&one, &table) {
            (Some(p), _) => float_vecs(by_width!(s, |w, c| w::ops::transform_one(*p, inverse, c))),
            (None, Some((t64, idx, name, path))) => {
                let index = index_values(&file, name, b.batch.column(*idx), b.first_row)?;
                let oob = |(row, i): (usize, usize)| {
                    row_error(
                        &file,
                        name,
                        b.first_row + row as u64,
                        &format!(
                            "index {i} is out of range for {path} ({} poses)",
                            t64[0].len()
                        ),
                    )
                };
                let w = match s {
                    FloatSlices::F32(v) => Widened::F32(crate::f32::ops::transform_indexed(
                        t32.as_ref().expect("f32 table"),
                        &index,
                        inverse,
                        &v,
                    )),
                    FloatSlices::F64(v) => {
                        Widened::F64(crate::f64::ops::transform_indexed(t64, &index, inverse, &v))
                    }
                };
                float_vecs(w.lift().map_err(oob)?)
            }
            (None, None) => return Err(CliError::usage("transform needs --pose or --poses")),
        };
        Ok(replace_role(&b.batch, &rc, Role::Points, values)?)
    })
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

/// Rows of B, buffered so they can be handed out in A's batch sizes.
struct Rows {
    reader: rigid_arrow::IpcReader,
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
    let reader = open(a)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = pose_or_quat(ctx, &schema, &file)?;
    let is_pose = rc.role == Role::Pose;
    let label = role_label(&rc, &schema);
    let rb = open(b)?;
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
    let a_rows = std::cell::Cell::new(0u64);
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
                let b32 = narrow(&bv);
                let bs: Vec<&[f32]> = b32.iter().map(Vec::as_slice).collect();
                Widened::F32(crate::f32::ops::compose(is_pose, &v, &bs, ctx.invalid))
            }
            FloatSlices::F64(v) => {
                let bs: Vec<&[f64]> = bv.iter().map(Vec::as_slice).collect();
                Widened::F64(crate::f64::ops::compose(is_pose, &v, &bs, ctx.invalid))
            }
        };
        let values = float_vecs(
            w.lift()
                .map_err(|(e, in_b)| if in_b { berr(e) } else { aerr(e) })?,
        );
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

/// `rigid invert`.
pub fn invert(ctx: &Ctx, input: &str, output: &str) -> Res<u64> {
    let reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let rc = pose_or_quat(ctx, &schema, &file)?;
    let is_pose = rc.role == Role::Pose;
    let label = role_label(&rc, &schema);
    let mut scratch = FloatBufs::new();
    stream(ctx, reader, output, &[], "inverting", |b| {
        let s = read_role(ctx, &rc, b, &mut scratch)?;
        let w = by_width!(s, |w, c| w::ops::invert(is_pose, c, ctx.invalid));
        let values = float_vecs(w.lift().map_err(at(&file, &label, b))?);
        Ok(replace_role(&b.batch, &rc, rc.role, values)?)
    })
}

/// `rigid relative` (`accumulate = false`) and `rigid accumulate`.
pub fn trajectory(ctx: &Ctx, input: &str, output: &str, accumulate: bool) -> Res<u64> {
    let reader = open(input)?;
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
                let c = carry.map(|c| c.map(|x| x as f32));
                let r = if accumulate {
                    crate::f32::ops::accumulate(is_pose, &v, c, inv)
                } else {
                    crate::f32::ops::relative(is_pose, &v, c, inv)
                };
                Widened::F32(r.map(|(v, c)| (v, c.map(|c| c.map(f64::from)))))
            }
            FloatSlices::F64(v) => Widened::F64(if accumulate {
                crate::f64::ops::accumulate(is_pose, &v, carry, inv)
            } else {
                crate::f64::ops::relative(is_pose, &v, carry, inv)
            }),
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

/// Flat float columns by name, as a role-like handle so [`RoleColumns::read`] can borrow them.
/// `what` says what the columns are for in a missing-column message.
fn named_floats(
    schema: &Schema,
    file: &str,
    names: &[&str],
    role: Role,
    what: &str,
) -> Res<RoleColumns> {
    let mut components = Vec::new();
    let mut float = None;
    for name in names {
        let index = schema.index_of(name).map_err(|_| {
            CliError::data(format!(
                "{file}: missing column '{name}' ({what}); {}",
                describe_columns(schema)
            ))
        })?;
        check_unique_name(schema, file, index)?;
        let ft = match schema.field(index).data_type() {
            DataType::Float32 => FloatType::F32,
            DataType::Float64 => FloatType::F64,
            other => {
                return Err(CliError::data(format!(
                    "{file}: column '{name}' has type {other}, expected Float32 or Float64"
                )));
            }
        };
        if float.is_some_and(|f| f != ft) {
            return Err(CliError::data(format!(
                "{file}: the columns {} mix Float32 and Float64; cast them to one type",
                names.join(", ")
            )));
        }
        float = Some(ft);
        components.push(Component::Column { index });
    }
    let mut columns: Vec<usize> = components.iter().map(Component::column_index).collect();
    columns.sort_unstable();
    Ok(RoleColumns {
        role,
        float: float.unwrap_or(FloatType::F64),
        layout: Layout::Flat,
        components,
        columns,
        names: names.iter().map(|s| (*s).to_owned()).collect(),
        file: file.to_owned(),
    })
}

/// `rigid integrate`: `--dt COL` (the default `dt`) takes durations, each finite and ≥ 0;
/// `--time COL` takes time stamps, each finite and strictly greater than the one before (across
/// batches too; row 0 of the file starts the integration, a step of 0). A row that breaks
/// either rule, or has a non-finite ω, is an error naming the file, the column and its 0-based
/// row over the file; under `--invalid nan` it and every later orientation are NaN instead.
pub fn integrate(
    ctx: &Ctx,
    input: &str,
    output: &str,
    body: bool,
    time: Option<&str>,
    dt: &str,
    initial: Option<&str>,
) -> Res<u64> {
    let q0 = match initial {
        Some(s) => parse_initial(s)?,
        None => [1.0, 0.0, 0.0, 0.0],
    };
    let reader = open(input)?;
    let schema = reader.schema();
    let file = reader.file_name().to_owned();
    let w_rc = named_floats(
        &schema,
        &file,
        &["wx", "wy", "wz"],
        Role::Points,
        "angular velocity wx, wy, wz",
    )?;
    let step_name = time.unwrap_or(dt);
    let step_flag = if time.is_some() { "--time" } else { "--dt" };
    let t_rc = named_floats(&schema, &file, &[step_name], Role::Weight, step_flag)?;
    let mut carry_q = q0;
    // The last good time stamp before this batch (`--time`).
    let mut last_t: Option<f64> = None;
    let (mut s1, mut s2) = (FloatBufs::new(), FloatBufs::new());
    stream(ctx, reader, output, &[], "integrating", |b| {
        let w = read_role(ctx, &w_rc, b, &mut s1)?;
        let t = slices_to_f64(&read_role(ctx, &t_rc, b, &mut s2)?)
            .pop()
            .expect("one column");
        let steps: Vec<f64> = match time {
            None => t,
            Some(_) => {
                let mut steps = Vec::with_capacity(t.len());
                for (i, &x) in t.iter().enumerate() {
                    let ok = x.is_finite() && last_t.is_none_or(|p| x > p);
                    if ok {
                        steps.push(last_t.map_or(0.0, |p| x - p));
                        last_t = Some(x);
                        continue;
                    }
                    if ctx.invalid == crate::common::Invalid::Nan {
                        steps.push(f64::NAN);
                        continue;
                    }
                    let what = match last_t {
                        Some(p) if x.is_finite() => format!(
                            "time stamp {x} is not greater than the one before ({p}); --time \
                             takes increasing time stamps, --dt takes durations"
                        ),
                        _ => format!("time stamp {x} is not finite"),
                    };
                    return Err(row_error(&file, step_name, b.first_row + i as u64, &what));
                }
                steps
            }
        };
        let r = match w {
            FloatSlices::F32(v) => {
                let d: Vec<f32> = steps.iter().map(|&x| x as f32).collect();
                let q = carry_q.map(|x| x as f32);
                Widened::F32(
                    crate::f32::ops::integrate(&v, &d, body, q, ctx.invalid)
                        .map(|(v, c)| (v, c.map(f64::from))),
                )
            }
            FloatSlices::F64(v) => Widened::F64(crate::f64::ops::integrate(
                &v,
                &steps,
                body,
                carry_q,
                ctx.invalid,
            )),
        };
        let values = match r.lift().map_err(|(e, in_step)| {
            let label = if in_step { step_name } else { "wx..wz" };
            row_error(&file, label, b.first_row + e.row as u64, &e.what)
        })? {
            Widened::F32((v, c)) => {
                carry_q = c;
                FloatVecs::F32(v)
            }
            Widened::F64((v, c)) => {
                carry_q = c;
                FloatVecs::F64(v)
            }
        };
        let cols = float_columns(Role::Quaternion.flat_names(), values)?;
        Ok(append_columns(&b.batch, cols)?)
    })
}
