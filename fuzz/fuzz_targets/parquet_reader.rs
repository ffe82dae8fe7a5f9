//! Fuzz target `parquet_reader`: the body is `rigid_fuzz_targets::parquet_reader::parquet_reader`
//! (arbitrary bytes as a Parquet file through `rigid_arrow::Reader`; its seeds are checked by
//! `cargo test -p rigid-fuzz-targets --test parquet_reader`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    rigid_fuzz_targets::parquet_reader::parquet_reader(data)
});
