//! `rigid`: rigid-body motion on Arrow files, from the command line.
//!
//! Data goes to stdout only, messages to stderr; exit 0 on success (also when the reader of
//! stdout goes away early), 1 on a data or I/O error, 2 on a usage error (`validate`: 3 when
//! rows fail). Errors are one line naming the file, column and row.
#![allow(clippy::duplicate_mod)]
// Structure-of-arrays code indexes several component vectors by one row index.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod commands;
mod common;
mod ops;

use commands::{align, average, bench, demo, generate, inspect, validate};

use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use rigid_arrow::{ColumnChoice, Compression, MatrixOrder, NullPolicy, OutputFormat, QuatOrder};
use rigid_cli::cli;
use rigid_cli::parse::{UsageError, parse_points, parse_quat, parse_translation};

use cli::{
    Cli, Command, CompressionArg, InvalidArg, MatrixOrderArg, NullsArg, OutFormatArg, QuatOrderArg,
};
use common::{CliError, Ctx, Invalid, Res, note, print_out};

/// The context of the global flags.
fn ctx_of(g: &cli::Global) -> Ctx {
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
        // A dataset OUT (a directory input's) is checked once its input's format is known.
        if !command.row_input().is_some_and(rigid_arrow::is_directory) {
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
            plot,
        } => {
            let o = bench::Options {
                sizes,
                filter,
                json,
                format,
                quick,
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

/// SIGINT and SIGTERM (Ctrl-C, `kill`): remove every unfinished output file (the temporary
/// files of the open writers; a previous OUT stays as it was) and exit with 128 + the signal
/// number (130, 143). Handled on a thread of its own (signal-hook's self-pipe), so the clean-up
/// runs outside signal context. A later signal during the clean-up waits for it.
fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("warning: no SIGINT/SIGTERM clean-up: {e}");
            return;
        }
    };
    let spawned = std::thread::Builder::new()
        .name("rigid-signals".to_owned())
        .spawn(move || {
            if let Some(sig) = signals.forever().next() {
                let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                eprintln!("error: interrupted by {name}; unfinished output removed");
                rigid_arrow::abandon_all_and_exit(128 + sig);
            }
        });
    if let Err(e) = spawned {
        eprintln!("warning: no SIGINT/SIGTERM clean-up: {e}");
    }
}

/// The message of the last panic, kept by the panic hook for [`main`]'s report.
static LAST_PANIC: std::sync::Mutex<Option<String>> = std::sync::Mutex::new(None);

fn main() -> ExitCode {
    // A last resort: a bug must still end in one line and exit code 1, not a backtrace, with
    // the temporary outputs removed. The hook only keeps the message: a panic that code inside
    // rigid catches on purpose (a dependency's assertion on corrupt input, turned into a data
    // error) must stay silent; one that reaches `main` unwinds (destructors remove temporary
    // files) and is reported there.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".to_owned());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let text = format!("{}{at}", msg.replace('\n', " "));
        *LAST_PANIC
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(text);
    }));
    match std::panic::catch_unwind(real_main) {
        Ok(code) => code,
        Err(_) => {
            let msg = LAST_PANIC
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take()
                .unwrap_or_else(|| "unknown".to_owned());
            eprintln!("error: internal error (please report): {msg}");
            ExitCode::from(1)
        }
    }
}

fn real_main() -> ExitCode {
    install_signal_handler();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // clap prints help/version on stdout (exit 0) and usage errors on stderr (exit 2).
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let ctx = ctx_of(&cli.global);
    if let Some(n) = cli.global.threads {
        if n == 0 {
            eprintln!("error: --threads must be at least 1");
            return ExitCode::from(2);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot start {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    match run(&ctx, cli.command) {
        Ok(msg) => {
            if let Some(m) = msg {
                note(&ctx, m);
            }
            ExitCode::SUCCESS
        }
        // The reader of stdout went away: stop quietly.
        Err(e) if e.is_closed_stdout() => ExitCode::SUCCESS,
        Err(CliError { msg, code }) => {
            eprintln!("error: {}", msg.replace('\n', " "));
            ExitCode::from(code)
        }
    }
}
