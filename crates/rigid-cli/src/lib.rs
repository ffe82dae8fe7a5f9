//! The command line of `rigid` as a library: the clap definition of every command and flag
//! ([`cli::Cli`]) and the parsing of the values that are more than one number ([`parse`]:
//! poses, quaternions, number lists, sizes, tolerances). The binary `rigid` (`src/main.rs`)
//! runs the commands; this library is what it parses its arguments with, and what the
//! `cli_parse` fuzz target drives in process.

pub mod cli;
pub mod parse;
