//! Fuzz target `cli_parse`: the body is `rigid_fuzz_targets::cli_parse` (replayed over the committed
//! corpus by `cargo test -p rigid-fuzz-targets`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rigid_fuzz_targets::cli_parse(data));
