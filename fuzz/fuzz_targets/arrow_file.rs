//! Fuzz target `arrow_file`: the body is `rigid_fuzz_targets::arrow_file` (replayed over the committed
//! corpus by `cargo test -p rigid-fuzz-targets`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rigid_fuzz_targets::arrow_file(data));
