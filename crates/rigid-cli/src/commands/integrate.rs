//! `rigid integrate`: orientations from angular velocities and time steps or time stamps.

use arrow_schema::{DataType, Schema};
use rigid_arrow::{
    Component, FloatBufs, FloatSlices, FloatType, FloatVecs, Layout, Role, RoleColumns,
    append_columns, check_unique_name, describe_columns, float_columns,
};

use crate::common::{
    CliError, Ctx, Invalid, Res, Widened, open, read_role, row_error, slices_to_f64, stream,
};
use crate::ops::{Input, OpError, RowErr};
use crate::parse::parse_initial;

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
                return Err(CliError::wrong_type(format!(
                    "{file}: column '{name}' has type {other}, expected Float32 or Float64"
                )));
            }
        };
        if float.is_some_and(|f| f != ft) {
            return Err(CliError::wrong_type(format!(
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
    let reader = open(ctx, input)?;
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
        let Some(t) = slices_to_f64(&read_role(ctx, &t_rc, b, &mut s2)?).pop() else {
            return Err(CliError::data(format!("{file}: no column '{step_name}'")));
        };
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
                    if ctx.invalid == Invalid::Nan {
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
                use crate::ops::f32 as w;
                let d: Vec<f32> = steps.iter().map(|&x| x as f32).collect();
                let q = carry_q.map(|x| x as f32);
                Widened::F32(
                    (|| -> Result<_, OpError> {
                        w::integrate(w::points(&v)?, &d, body, q, ctx.invalid)
                    })()
                    .map(|(v, c)| (v, c.map(f64::from))),
                )
            }
            FloatSlices::F64(v) => {
                use crate::ops::f64 as w;
                Widened::F64((|| -> Result<_, OpError> {
                    w::integrate(w::points(&v)?, &steps, body, carry_q, ctx.invalid)
                })())
            }
        };
        let at =
            |label: &str, e: RowErr| row_error(&file, label, b.first_row + e.row as u64, &e.what);
        let values = match r.lift().map_err(|e| match e {
            OpError::Row(Input::First, e) => at("wx..wz", e),
            OpError::Row(Input::Second, e) => at(step_name, e),
            OpError::IndexOutOfRange { row, index } => at(
                "wx..wz",
                RowErr {
                    row,
                    what: format!("index {index} is out of range"),
                },
            ),
            OpError::Length(l) => CliError::data(format!("{file}: {l}")),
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
