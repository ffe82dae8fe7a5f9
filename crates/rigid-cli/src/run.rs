//! Running a parsed command: its option groups folded into the context ([`ctx_of`],
//! [`context`]), the output checked before anything is read, and the command called
//! ([`run`]). The binary calls [`run`] with the parsed command line; the Python package calls it
//! (and [`context`]) with in-memory inputs and outputs registered in the context's
//! [`Memory`](crate::memory::Memory).

use std::time::Instant;

use rigid_arrow::{ColumnChoice, Compression, MatrixOrder, NullPolicy, OutputFormat, QuatOrder};

use crate::cli::{
    self, Command, CompressionArg, InvalidArg, MatrixOrderArg, NullsArg, OutFormatArg, QuatOrderArg,
};
use crate::commands::{self, align, average, bench, demo, generate, inspect, validate};
use crate::common::{CliError, Ctx, Invalid, Res, print_out};
use crate::parse::{UsageError, parse_points, parse_quat, parse_translation};

/// The context of the global flags.
pub fn ctx_of(g: &cli::Global) -> Ctx {
    Ctx {
        quiet: g.quiet,
        threads: g.threads,
        ..Ctx::default()
    }
}

/// A group of per-command options, folded into the context of the command that takes it.
trait Apply {
    /// Sets the group's options in `ctx`.
    ///
    /// # Errors
    /// A column flag that does not parse (a usage error).
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError>;
}

impl Apply for cli::PointArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.recognize.points = self.points.as_deref().map(parse_points).transpose()?;
        Ok(())
    }
}

impl Apply for cli::QuatArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        let quat = self.quat.as_deref().map(parse_quat).transpose()?;
        if let Some(ColumnChoice::Flat(names)) = &quat
            && self.quat_order.is_none()
        {
            // Four flat columns mean nothing without their order; it is never guessed.
            return Err(UsageError(format!(
                "--quat {} names four flat columns: state their order with --quat-order wxyz|xyzw",
                names.join(",")
            )));
        }
        ctx.recognize.quat = quat;
        ctx.recognize.quat_order = self.quat_order.map(|o| match o {
            QuatOrderArg::Wxyz => QuatOrder::Wxyz,
            QuatOrderArg::Xyzw => QuatOrder::Xyzw,
        });
        Ok(())
    }
}

impl Apply for cli::PoseArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.recognize.translation = self
            .translation
            .as_deref()
            .map(parse_translation)
            .transpose()?;
        Ok(())
    }
}

impl Apply for cli::MatrixArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.recognize.matrix_column = self.matrix.clone();
        ctx.recognize.matrix_order = match self.matrix_order {
            MatrixOrderArg::RowMajor => MatrixOrder::RowMajor,
            MatrixOrderArg::ColumnMajor => MatrixOrder::ColumnMajor,
        };
        Ok(())
    }
}

fn null_policy(n: NullsArg) -> NullPolicy {
    match n {
        NullsArg::Error => NullPolicy::Error,
        NullsArg::Pass => NullPolicy::PassThrough,
    }
}

impl Apply for cli::ValueArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.invalid = match self.invalid {
            InvalidArg::Error => Invalid::Error,
            InvalidArg::Nan => Invalid::Nan,
        };
        ctx.nulls = null_policy(self.nulls);
        Ok(())
    }
}

impl Apply for cli::InvalidArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.invalid = match self.invalid {
            InvalidArg::Error => Invalid::Error,
            InvalidArg::Nan => Invalid::Nan,
        };
        Ok(())
    }
}

impl Apply for cli::PoseOpArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        self.quat.apply(ctx)?;
        self.pose.apply(ctx)?;
        self.values.apply(ctx)?;
        self.out.apply(ctx)
    }
}

impl Apply for cli::OutputArgs {
    fn apply(&self, ctx: &mut Ctx) -> Result<(), UsageError> {
        ctx.compression = self.compression.map(|c| match c {
            CompressionArg::None => Compression::None,
            CompressionArg::Lz4 => Compression::Lz4,
            CompressionArg::Zstd => Compression::Zstd,
            CompressionArg::Snappy => Compression::Snappy,
            CompressionArg::Gzip => Compression::Gzip,
        });
        Ok(())
    }
}

/// The context `ctx` with the option groups of one command applied.
///
/// # Errors
/// A column flag that does not parse (a usage error).
fn with(ctx: &Ctx, groups: &[&dyn Apply]) -> Result<Ctx, UsageError> {
    let mut c = ctx.clone();
    for g in groups {
        g.apply(&mut c)?;
    }
    Ok(c)
}

/// The context of `command`: `ctx` with the command's option groups applied (its column, value
/// and output flags).
///
/// # Errors
/// A column flag that does not parse (a usage error).
pub fn context(ctx: &Ctx, command: &Command) -> Res<Ctx> {
    Ok(with(ctx, &option_groups(command))?)
}

/// The option groups a command takes (see `cli`), to fold into its context.
fn option_groups(c: &Command) -> Vec<&dyn Apply> {
    match c {
        Command::Convert {
            quat,
            pose_args,
            matrix,
            values,
            out,
            ..
        } => vec![quat, pose_args, matrix, values, out],
        Command::Transform {
            points_args,
            quat,
            pose_args,
            values,
            out,
            ..
        } => vec![points_args, quat, pose_args, values, out],
        Command::Compose { opts, .. }
        | Command::Invert { opts, .. }
        | Command::Relative { opts, .. }
        | Command::Accumulate { opts, .. } => vec![opts],
        Command::Average {
            quat, values, out, ..
        } => vec![quat, values, out],
        Command::Integrate { values, out, .. } => vec![values, out],
        Command::Generate { out, .. } => vec![out],
        Command::Inspect {
            points_args,
            quat,
            pose_args,
            matrix,
            ..
        } => vec![points_args, quat, pose_args, matrix],
        Command::Validate {
            quat,
            pose_args,
            matrix,
            ..
        } => vec![quat, pose_args, matrix],
        Command::Align {
            points_args, out, ..
        } => vec![points_args, out],
        Command::Deskew {
            points_args,
            quat,
            pose_args,
            out,
            ..
        } => vec![points_args, quat, pose_args, out],
        Command::Bench { .. } | Command::Demo { .. } => Vec::new(),
    }
}

/// Runs one command; returns what to report on stderr. The output (its format from
/// `--format` or its extension, and stdout's fitness for it) is checked first, before any
/// input is read or any file created.
pub fn run(ctx: &Ctx, command: Command) -> Res<Option<String>> {
    let mut ctx = ctx.clone();
    if let Some((output, format)) = command.output() {
        let explicit = format.map(|f| match f {
            OutFormatArg::File => OutputFormat::File,
            OutFormatArg::Stream => OutputFormat::Stream,
            OutFormatArg::Parquet => OutputFormat::Parquet,
            OutFormatArg::Las => OutputFormat::Las,
            OutFormatArg::Laz => OutputFormat::Laz,
            OutFormatArg::Tum => OutputFormat::Tum,
            OutFormatArg::Kitti => OutputFormat::Kitti,
        });
        ctx.format = explicit;
        // A dataset OUT (a directory input's) is checked once its input's format is known; an
        // in-memory output takes any batches.
        if !command
            .row_input()
            .is_some_and(|i| !ctx.memory.has_input(i) && rigid_arrow::is_directory(i))
            && !ctx.memory.has_output(output)
        {
            let ctx = with(&ctx, &option_groups(&command))?;
            rigid_arrow::Writer::check_output(output, explicit, ctx.compression)?;
        }
    }
    let ctx = &ctx;
    let start = Instant::now();
    let done = |name: &str, rows: u64, out: &str| {
        Some(format!(
            "rigid {name}: {rows} rows -> {out} in {:.3} s",
            start.elapsed().as_secs_f64()
        ))
    };
    let ctx = &with(ctx, &option_groups(&command))?;
    Ok(match command {
        Command::Convert {
            input,
            output,
            to,
            from,
            ..
        } => done(
            "convert",
            commands::convert::convert(ctx, &input, &output, to, from)?,
            &output,
        ),
        Command::Transform {
            input,
            output,
            pose,
            poses,
            index,
            inverse,
            ..
        } => {
            let table = poses.as_deref().zip(index.as_deref());
            let rows = commands::transform::transform(
                ctx,
                &input,
                &output,
                pose.as_deref(),
                table,
                inverse,
            )?;
            done("transform", rows, &output)
        }
        Command::Compose { a, b, output, .. } => done(
            "compose",
            commands::compose::compose(ctx, &a, &b, &output)?,
            &output,
        ),
        Command::Invert { input, output, .. } => done(
            "invert",
            commands::invert::invert(ctx, &input, &output)?,
            &output,
        ),
        Command::Relative { input, output, .. } => done(
            "relative",
            commands::trajectory::trajectory(ctx, &input, &output, false)?,
            &output,
        ),
        Command::Accumulate { input, output, .. } => done(
            "accumulate",
            commands::trajectory::trajectory(ctx, &input, &output, true)?,
            &output,
        ),
        Command::Integrate {
            input,
            output,
            frame,
            time,
            dt,
            initial,
            ..
        } => done(
            "integrate",
            commands::integrate::integrate(
                ctx,
                &input,
                &output,
                frame == cli::FrameArg::Body,
                time.as_deref(),
                &dt,
                initial.as_deref(),
            )?,
            &output,
        ),
        Command::Average {
            input,
            output,
            weight,
            group,
            method,
            tolerance,
            max_iterations,
            ..
        } => {
            let opts = average::Options {
                weight,
                group,
                chordal: method == cli::MethodArg::Chordal,
                tolerance,
                max_iterations,
            };
            let (rows, groups, iterations) = average::average(ctx, &input, &output, &opts)?;
            let iterations = if groups > 1 {
                format!("at most {iterations} iterations per group")
            } else {
                format!("{iterations} iterations")
            };
            Some(format!(
                "rigid average: {rows} rows, {groups} group(s), {iterations} -> {output} in {:.3} s",
                start.elapsed().as_secs_f64()
            ))
        }
        Command::Generate {
            kind,
            output,
            n,
            seed,
            float,
            batch_size,
            groups,
            ..
        } => {
            let spec = generate::Spec {
                kind,
                n,
                seed,
                f32: float == cli::FloatArg::F32,
                batch_size,
                groups,
            };
            done(
                "generate",
                generate::generate(ctx, &output, &spec)?,
                &output,
            )
        }
        Command::Inspect { input, json, .. } => {
            inspect::inspect(ctx, &input, json)?;
            None
        }
        Command::Validate {
            input,
            tolerance,
            json,
            ..
        } => {
            let r = validate::validate(ctx, &input, tolerance)?;
            let report = if json {
                format!("{}\n", r.to_json())
            } else {
                r.to_table()
            };
            // A closed stdout ends the report, not the verdict: failing rows still exit 3.
            match print_out(&report) {
                Err(e) if e.is_closed_stdout() && !r.ok() => {}
                printed => printed?,
            }
            if !r.ok() {
                let failing: u64 = r.checks.iter().map(|c| c.failing_count).sum();
                return Err(CliError {
                    msg: format!("{input}: {failing} failing row-checks"),
                    code: u8::try_from(r.exit_code()).unwrap_or(3),
                    wrong_type: false,
                });
            }
            let secs = start.elapsed().as_secs_f64();
            Some(if r.rows == 0 {
                format!(
                    "rigid validate: 0 rows: the file has no rows, none was checked ({secs:.3} s)"
                )
            } else {
                format!(
                    "rigid validate: {} rows, every check passed in {secs:.3} s",
                    r.rows
                )
            })
        }
        Command::Align {
            a,
            b,
            output,
            weight,
            scale,
            ..
        } => done(
            "align",
            align::align(ctx, &a, &b, &output, weight.as_deref(), scale)?,
            &output,
        ),
        Command::Deskew {
            scan,
            traj,
            output,
            time,
            traj_time,
            time_offset,
            clamp,
            ..
        } => {
            let o = commands::deskew::Options {
                time: &time,
                traj_time: &traj_time,
                offset: time_offset,
                clamp,
            };
            done(
                "deskew",
                commands::deskew::deskew(ctx, &scan, &traj, &output, &o)?,
                &output,
            )
        }
        Command::Bench {
            sizes,
            filter,
            json,
            format,
            quick,
            full,
            table,
            plot,
        } => {
            let o = bench::Options {
                sizes,
                filter,
                json,
                format,
                quick,
                full,
                table,
                plot,
                threads: ctx.threads,
            };
            bench::bench(ctx, o)?;
            None
        }
        Command::Demo {
            points_n,
            rotations_n,
            poses_n,
            dir,
            keep,
        } => {
            demo::demo(ctx, points_n, rotations_n, poses_n, dir, keep)?;
            None
        }
    })
}
