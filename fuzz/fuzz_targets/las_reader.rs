//! Fuzz target `las_reader`: the body is `rigid_fuzz_targets::las_reader::las_reader`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| rigid_fuzz_targets::las_reader::las_reader(data));
