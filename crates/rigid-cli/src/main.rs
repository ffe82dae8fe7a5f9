//! `rigid`: rigid-body motion on Arrow files, from the command line.
//!
//! Data goes to stdout only, messages to stderr; exit 0 on success, 1 on a data or I/O error,
//! 2 on a usage error (`validate`: 3 when rows fail). Errors are one line naming the file, column and row.
#![allow(clippy::duplicate_mod)]
// Structure-of-arrays code indexes several component vectors by one row index.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

mod align;
mod average;
mod bench;
mod common;
mod demo;
mod f32;
mod f64;
mod generate;
mod inspect;
mod rowwise;
mod validate;

use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use rigid_arrow::{Compression, MatrixOrder, NullPolicy, QuatOrder, RecognizeOptions};
use rigid_cli::cli;

use cli::{Cli, Command, CompressionArg, InvalidArg, MatrixOrderArg, NullsArg, QuatOrderArg};
use common::{CliError, Ctx, Invalid, Res, note};

fn ctx_of(g: &cli::Global) -> Ctx {
    Ctx {
        quiet: g.quiet,
        compression: match g.compression {
            CompressionArg::None => Compression::None,
            CompressionArg::Lz4 => Compression::Lz4,
            CompressionArg::Zstd => Compression::Zstd,
        },
        invalid: match g.invalid {
            InvalidArg::Error => Invalid::Error,
            InvalidArg::Nan => Invalid::Nan,
        },
        nulls: match g.nulls {
            NullsArg::Error => NullPolicy::Error,
            NullsArg::Pass => NullPolicy::PassThrough,
        },
        recognize: RecognizeOptions {
            points_column: g.points.clone(),
            quat_column: g.quat.clone(),
            quat_order: g.quat_order.map(|o| match o {
                QuatOrderArg::Wxyz => QuatOrder::Wxyz,
                QuatOrderArg::Xyzw => QuatOrder::Xyzw,
            }),
            matrix_column: g.matrix.clone(),
            matrix_order: match g.matrix_order {
                MatrixOrderArg::RowMajor => MatrixOrder::RowMajor,
                MatrixOrderArg::ColumnMajor => MatrixOrder::ColumnMajor,
            },
            weight_column: None,
        },
        threads: g.threads,
    }
}

/// Runs one command; returns what to report on stderr.
pub fn run(ctx: &Ctx, command: Command) -> Res<Option<String>> {
    let start = Instant::now();
    let done = |name: &str, rows: u64, out: &str| {
        Some(format!(
            "rigid {name}: {rows} rows -> {out} in {:.3} s",
            start.elapsed().as_secs_f64()
        ))
    };
    Ok(match command {
        Command::Convert {
            input,
            output,
            to,
            from,
        } => done(
            "convert",
            rowwise::convert(ctx, &input, &output, to, from)?,
            &output,
        ),
        Command::Transform {
            input,
            output,
            pose,
            poses,
            index,
            inverse,
        } => {
            let table = poses.as_deref().zip(index.as_deref());
            let rows = rowwise::transform(ctx, &input, &output, pose.as_deref(), table, inverse)?;
            done("transform", rows, &output)
        }
        Command::Compose { a, b, output } => {
            done("compose", rowwise::compose(ctx, &a, &b, &output)?, &output)
        }
        Command::Invert { input, output } => {
            done("invert", rowwise::invert(ctx, &input, &output)?, &output)
        }
        Command::Relative { input, output } => done(
            "relative",
            rowwise::trajectory(ctx, &input, &output, false)?,
            &output,
        ),
        Command::Accumulate { input, output } => done(
            "accumulate",
            rowwise::trajectory(ctx, &input, &output, true)?,
            &output,
        ),
        Command::Integrate {
            input,
            output,
            frame,
            time,
            dt,
            initial,
        } => done(
            "integrate",
            rowwise::integrate(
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
        Command::Inspect { input, json } => {
            inspect::inspect(ctx, &input, json)?;
            None
        }
        Command::Validate {
            input,
            tolerance,
            json,
        } => {
            let r = validate::validate(ctx, &input, tolerance)?;
            if json {
                println!("{}", r.to_json());
            } else {
                print!("{}", r.to_table());
            }
            if !r.ok() {
                let failing: u64 = r.checks.iter().map(|c| c.failing_count).sum();
                return Err(CliError {
                    msg: format!("{input}: {failing} failing row-checks"),
                    code: u8::try_from(r.exit_code()).unwrap_or(3),
                });
            }
            Some(format!(
                "rigid validate: {} rows, every check passed in {:.3} s",
                r.rows,
                start.elapsed().as_secs_f64()
            ))
        }
        Command::Align {
            a,
            b,
            output,
            weight,
            scale,
        } => done(
            "align",
            align::align(ctx, &a, &b, &output, weight.as_deref(), scale)?,
            &output,
        ),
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
                rigid_arrow::IpcWriter::abandon_all_and_exit(128 + sig);
            }
        });
    if let Err(e) = spawned {
        eprintln!("warning: no SIGINT/SIGTERM clean-up: {e}");
    }
}

fn main() -> ExitCode {
    // A last resort: a bug must still end in one line and exit code 1, not a backtrace.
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
        eprintln!(
            "error: internal error (please report): {}{at}",
            msg.replace('\n', " ")
        );
        std::process::exit(1);
    }));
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
        Err(CliError { msg, code }) => {
            eprintln!("error: {}", msg.replace('\n', " "));
            ExitCode::from(code)
        }
    }
}
