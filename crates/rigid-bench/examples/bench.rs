//! The suite without the CLI: `cargo run --release -p rigid-bench --example bench -- [--quick]
//! [--sizes N,N] [--filter P] [--threads N] [--json FILE] [--format bmf|gab] [--plot FILE.svg]`.
//! (The `rigid bench` subcommand does the same.)

use rigid_bench::{BenchConfig, Format};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = BenchConfig::default();
    let (mut json, mut plot, mut format) = (None, None, Format::Bmf);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--quick" => config.quick = true,
            "--sizes" => config.sizes = rigid_bench::parse_sizes(&val()?)?,
            "--filter" => config.filter = Some(val()?),
            "--threads" => config.threads = Some(val()?.parse()?),
            "--json" => json = Some(val()?),
            "--format" => format = Format::parse(&val()?)?,
            "--plot" => plot = Some(val()?),
            _ => return Err(format!("unknown argument {a}").into()),
        }
    }
    let t = std::time::Instant::now();
    let run = rigid_bench::run(&config, &mut |l| eprintln!("{l}"))?;
    eprintln!("suite took {:.2} s", t.elapsed().as_secs_f64());
    print!("{}", run.table());
    if let Some(j) = json {
        std::fs::write(&j, run.to_json(format))?;
        if format == Format::Bmf {
            std::fs::write(rigid_bench::meta_path(j.as_ref()), run.meta_json())?;
        }
    }
    if let Some(p) = plot {
        std::fs::write(p, run.to_svg())?;
    }
    Ok(())
}
