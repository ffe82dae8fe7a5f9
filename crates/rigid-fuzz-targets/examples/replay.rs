//! Runs one fuzz target on the given files (a crash reproducer without cargo-fuzz):
//! `cargo run -p rigid-fuzz-targets --example replay -- TARGET FILE...`.

fn main() {
    let mut args = std::env::args().skip(1);
    let target = args.next().expect("a target name");
    let f: fn(&[u8]) = match target.as_str() {
        "arrow_file" => rigid_fuzz_targets::arrow_file,
        "arrow_stream" => rigid_fuzz_targets::arrow_stream,
        "kernels_differential" => rigid_fuzz_targets::kernels_differential,
        "cli_parse" => rigid_fuzz_targets::cli_parse,
        other => panic!("unknown target {other}"),
    };
    for path in args {
        let data = std::fs::read(&path).expect("read input");
        f(&data);
        println!("{path}: ok");
    }
}
