//! The command line of `rigid` as a library: the clap definition of every command and flag
//! ([`cli::Cli`]), the parsing of the values that are more than one number ([`parse`]: poses,
//! quaternions, number lists, sizes, tolerances), and the commands themselves ([`run::run`]
//! runs a parsed command). The binary `rigid` (`src/main.rs`) parses its arguments, calls
//! [`run::run`] and turns the result into messages and exit codes; the `cli_parse` fuzz target
//! drives [`cli`] in process; the Python package runs the same commands on Arrow data in memory
//! ([`tables`], over the inputs and outputs of [`memory`]).
// The f32 and f64 operations include the same width-generic files (`src/ops/width/`).
#![allow(clippy::duplicate_mod)]
// Structure-of-arrays code indexes several component vectors by one row index.
#![allow(clippy::needless_range_loop, clippy::type_complexity)]

pub mod cli;
mod commands;
pub mod common;
pub mod memory;
mod ops;
pub mod parse;
pub mod run;
pub mod tables;
