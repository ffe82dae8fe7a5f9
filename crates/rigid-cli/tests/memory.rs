//! Streaming keeps memory bounded: an input many times larger than its batches is processed
//! through stdin/stdout with a peak RSS that does not grow with the input (measured with wait4's
//! rusage of the child, so no other process counts). The reading, computing and writing stages
//! run on three threads with a few batches queued between them; the allocator's per-thread
//! arenas keep some freed batches, a constant of the run, not of the input.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, RecordBatch, UInt32Array};
use arrow_ipc::writer::StreamWriter;
use arrow_schema::{DataType, Field, Schema};
use common::BIN;

/// Run `rigid args` with `input` on stdin, stdout discarded; returns (exit code, peak RSS bytes).
/// The child is reaped by `wait4` (not by `Child::wait`), which also returns its rusage.
#[allow(clippy::zombie_processes)]
fn run_measured(args: &[&str], input: std::fs::File) -> (i32, u64) {
    let child = Command::new(BIN)
        .args(args)
        .stdin(Stdio::from(input))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: plain FFI call with valid pointers; the child is ours and not yet waited for.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(r, pid);
    let code = if libc::WIFEXITED(status) {
        libc::WEXITSTATUS(status)
    } else {
        -1
    };
    // ru_maxrss is in KiB on Linux.
    (code, usage.ru_maxrss as u64 * 1024)
}

#[test]
fn peak_memory_does_not_grow_with_the_input() {
    let dir = std::env::temp_dir().join(format!("rigid-mem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 200 batches of 16 Ki rows: x, y, z (f64) and frame (u32) = 28 B/row → 0.46 MB per batch,
    // 92 MB in all; and the same rows cut after 50 batches (a quarter of the input).
    let rows = 16 * 1024;
    let schema = Arc::new(Schema::new(vec![
        Field::new("x", DataType::Float64, false),
        Field::new("y", DataType::Float64, false),
        Field::new("z", DataType::Float64, false),
        Field::new("frame", DataType::UInt32, false),
    ]));
    let write = |name: &str, batches: usize| {
        let path = dir.join(name);
        let f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        let mut w = StreamWriter::try_new(f, &schema).unwrap();
        for k in 0..batches {
            let v: Vec<f64> = (0..rows).map(|i| (k * rows + i) as f64).collect();
            let a: ArrayRef = Arc::new(Float64Array::from(v));
            let frame: ArrayRef = Arc::new(UInt32Array::from(vec![0u32; rows]));
            let b =
                RecordBatch::try_new(schema.clone(), vec![a.clone(), a.clone(), a, frame]).unwrap();
            w.write(&b).unwrap();
        }
        w.finish().unwrap();
        w.into_inner().unwrap().flush().unwrap();
        path
    };
    let batches = 200;
    let path = write("big.arrows", batches);
    let quarter = write("quarter.arrows", batches / 4);
    let small = write("small.arrows", 1);
    let input_size = std::fs::metadata(&path).unwrap().len();
    let args = ["--quiet", "transform", "-", "-", "--pose", "1,2,3,0,0,0,1"];
    let (code, base) = run_measured(&args, std::fs::File::open(&small).unwrap());
    assert_eq!(code, 0);
    let (code, part) = run_measured(&args, std::fs::File::open(&quarter).unwrap());
    assert_eq!(code, 0);
    let (code, peak) = run_measured(&args, std::fs::File::open(&path).unwrap());
    assert_eq!(code, 0);
    let _ = std::fs::remove_dir_all(&dir);
    let batch_bytes = input_size / batches as u64;
    eprintln!(
        "input {:.1} MB in {batches} batches of {:.2} MB; peak RSS {:.1} MB (a quarter of the \
         input {:.1} MB, one batch {:.1} MB)",
        input_size as f64 / 1e6,
        batch_bytes as f64 / 1e6,
        peak as f64 / 1e6,
        part as f64 / 1e6,
        base as f64 / 1e6
    );
    // Four times the input (69 MB more) costs no more than a few batches more (how many the
    // threads' arenas hold varies from run to run by a few MB), and the whole stays far below
    // the input.
    assert!(
        peak < part + 16 * batch_bytes,
        "peak {peak} vs a quarter of the input's {part} + 16 batches of {batch_bytes}"
    );
    assert!(peak < input_size / 3, "peak {peak} vs input {input_size}");
}
