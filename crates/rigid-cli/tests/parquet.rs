//! Parquet through the `rigid` binary: files pyarrow and polars write read by every command,
//! rigid's output read back by pyarrow, polars and DuckDB, datasets of Parquet part files,
//! GeoParquet bounding boxes, and malformed input (exit 1, the file named, no output).

mod common;

#[path = "parquet/bad.rs"]
mod bad;
#[path = "parquet/clients.rs"]
mod clients;

use std::process::Command;

use common::{Tmp, ok};

/// The Python of `RIGID_TEST_PYTHON`, or `None` (and a note) when it is not set.
fn python(test: &str) -> Option<std::ffi::OsString> {
    let py = std::env::var_os("RIGID_TEST_PYTHON");
    if py.is_none() {
        eprintln!("SKIPPED {test}: RIGID_TEST_PYTHON is not set (scripts/test.sh sets it)");
    }
    py
}

/// Run `script` with `py`; it must succeed. Returns its stdout.
#[track_caller]
fn run_py(py: &std::ffi::OsStr, script: &str) -> String {
    let o = Command::new(py).arg("-c").arg(script).output().unwrap();
    assert!(
        o.status.success(),
        "python: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A Parquet point cloud `name` of `n` rows written by rigid (generate, then convert through
/// transform with the identity pose).
fn rigid_parquet(t: &Tmp, name: &str, n: u64) {
    common::cloud(t, "src.arrow", n);
    ok(&t.run(
        "transform",
        &["src.arrow", name],
        &["--pose", "0,0,0,1,0,0,0", "--quiet"],
    ));
}

#[test]
fn parquet_output_is_the_same_bytes_with_one_thread_or_two() {
    // The column chunks are encoded on the threads of `--threads`: the file cannot depend on
    // how many there are.
    let t = Tmp::new();
    common::cloud(&t, "src.arrow", 300_000);
    let mut files = Vec::new();
    for n in ["1", "2"] {
        let out = format!("t{n}.parquet");
        ok(&t.run(
            "transform",
            &["src.arrow", &out],
            &["--pose", "1,2,3,1,0,0,0", "--threads", n, "--quiet"],
        ));
        files.push(std::fs::read(t.path(&out)).unwrap());
    }
    assert!(files[0].len() > 1000);
    assert!(
        files[0] == files[1],
        "--threads 1 and 2 wrote different files"
    );
}
