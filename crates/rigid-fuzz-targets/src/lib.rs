//! The bodies of rigid's fuzz targets, as plain functions of the fuzzer's bytes.
//!
//! `fuzz/fuzz_targets/<name>.rs` (cargo-fuzz, nightly features) is one line calling the function
//! of the same name here; `tests/corpus.rs` replays every committed file of `fuzz/corpus/<name>/`
//! and `fuzz/regressions/<name>/` through the same function under a plain `cargo test`, so the
//! corpora are exercised on the stable toolchain and every crash found stays a regression test.
//!
//! Every function returns normally for any input; a failed property is a panic (which the fuzzer
//! reports as a crash and the replay test as a failure).
//!
//! - [`arrow_file`]: bytes → [`rigid_arrow::IpcReader::from_bytes`] (the IPC file format through
//!   its footer when the bytes start with `ARROW1`, else the stream reader) → schema recognition
//!   → every recognised role's slices of every batch.
//! - [`arrow_stream`]: the same through the stream reader ([`rigid_arrow::IpcReader::from_reader`]).
//! - [`kernels_differential`]: floats → batch kernels against their scalar `rigid_core`
//!   references (same result within tolerance, finite in → finite out, outputs on the manifold).
//! - [`cli_parse`]: NUL-separated arguments → the `rigid` clap parser and the value parsers of
//!   `rigid_cli::parse` (poses, quaternions, number lists, sizes): accepted poses and
//!   quaternions are finite and unit-norm.

mod arrow;
mod cli;
mod kernels;
pub mod las_reader;
pub mod parquet_reader;

pub use arrow::{arrow_file, arrow_stream};
pub use cli::cli_parse;
pub use kernels::{MAX_ELEMENTS, OPS as KERNEL_OPS, kernels_differential};
