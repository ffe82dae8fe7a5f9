//! The row-wise commands end to end over files (ids `<op>/<impl>/f32/n=<rows>/<T>T`, the
//! group `<op>` one of `cli_transform/ipc`, `cli_convert/ipc`, `cli_compose/ipc`,
//! `cli_relative/ipc`, `cli_accumulate/ipc`, `cli_transform/parquet`, `cli_convert/parquet`, see
//! `rigid_bench::COMMAND_OPS`):
//!
//! - impl `rigid`: the command run in this process as the binary runs it (`rigid --quiet
//!   transform IN OUT --pose 1,2,3,1,0,0,0`, `rigid --quiet convert IN OUT`, `compose IN ONE
//!   OUT`, `relative IN OUT`, `accumulate IN OUT`), over a file of `rigid generate points
//!   --float f32` (`poses` for the pose commands) in a temporary directory (in the page cache), writing
//!   OUT beside it: read, compute, write, fsync and rename, all of it;
//! - impl `copy`: the baseline of the same bytes: `std::fs::copy` of the input (`cp`, no
//!   fsync) for IPC; for Parquet arrow-rs parquet's own decode of the file and encode back with
//!   the options rigid writes with (zstd 1, float columns `BYTE_STREAM_SPLIT`, row groups of
//!   1 Mi rows).
//!
//! The cases are those of `rigid bench`'s command entries (`rigid_cli::common::BenchCommands`),
//! so both report the same thing; the goal is the command at ≥ 50 % of its baseline's
//! throughput (`rigid_bench::COMMAND_GOAL`). Throughput is in rows per second.
//!
//! Sizes: 8192 and 2M rows (some 40 MB per IPC file: memory-bound); `RIGID_BENCH_SIZES`
//! replaces the list.
//!
//! Run: `cargo bench --bench commands`.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, configure, id};
use criterion::{Criterion, criterion_group, criterion_main};
use rigid_bench::{COMMAND_OPS, COMMAND_SIZES, CommandRunner};

fn benches(c: &mut Criterion) {
    let sizes = match std::env::var("RIGID_BENCH_SIZES") {
        Ok(_) => common::sizes(),
        Err(_) => COMMAND_SIZES.to_vec(),
    };
    let runner = rigid_cli::common::BenchCommands;
    for op in COMMAND_OPS {
        let mut g = c.benchmark_group(op);
        for &n in &sizes {
            let mut case = match runner.prepare(op, n) {
                Ok(case) => case,
                Err(e) => panic!("{op} at n = {n}: {e}"),
            };
            configure(&mut g, n);
            // The commands' threads are rayon's whole pool (and their reading and writing
            // threads); the baselines are serial.
            let t = Threads::All;
            g.bench_function(id("copy", "f32", n, t), |b| {
                b.iter(|| (case.baseline)().expect("baseline"));
            });
            g.bench_function(id("rigid", "f32", n, t), |b| {
                b.iter(|| (case.command)().expect("command"));
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = commands;
    config = common::criterion();
    targets = benches
}
criterion_main!(commands);
