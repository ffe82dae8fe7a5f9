//! `rigid bench`: the JSON shapes (BMF + meta, GAB), the SVG, the filter, usage errors. Kept
//! fast: --quick, one op, small sizes.

mod common;

use common::*;
use serde_json::Value;
use std::process::Command;

const FAST: [&str; 6] = [
    "bench",
    "--quick",
    "--filter",
    "so3_exp",
    "--sizes",
    "1024,4096",
];

fn args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v: Vec<&str> = FAST.to_vec();
    v.extend_from_slice(extra);
    v
}

fn parse(path: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn name_ok(name: &str) -> bool {
    let p: Vec<&str> = name.split('/').collect();
    p.len() == 4
        && p[0] == "so3_exp"
        && ["rigid", "glam", "scalar", "copy", "nalgebra"].contains(&p[1])
        && ["f32", "f64"].contains(&p[2])
        && ["n=1024", "n=4096"].contains(&p[3])
}

#[test]
fn bmf_with_meta() {
    let t = Tmp::new();
    let f = t.path("b.json");
    let o = rigid(&args(&["--json", &f, "--format", "bmf", "--threads", "1"]));
    ok(&o);
    // stdout is the summary: one row per op and width, the goals line; no progress on a
    // redirected stderr.
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("| so3_exp | f32 "), "{out}");
    assert!(out.contains("| so3_exp | f64 "), "{out}");
    assert!(out.contains("goals met:"), "{out}");
    assert!(!out.contains("so3_exp/rigid/f32"), "{out}");
    assert!(!stderr(&o).contains("ns/elem"), "{}", stderr(&o));
    let v = parse(&f);
    let m = v.as_object().unwrap();
    assert!(!m.is_empty());
    assert!(m.contains_key("so3_exp/rigid/f64/n=4096"), "{v}");
    for (name, e) in m {
        assert!(name_ok(name), "{name}");
        for measure in ["ns_per_element", "throughput"] {
            let s = &e[measure];
            let (val, lo, hi) = (
                s["value"].as_f64().unwrap(),
                s["lower_value"].as_f64().unwrap(),
                s["upper_value"].as_f64().unwrap(),
            );
            assert!(lo > 0.0 && lo <= val && val <= hi, "{name} {measure}: {s}");
        }
    }
    let meta = parse(&format!("{f}.meta.json"));
    for k in ["git_revision", "cpu_model", "threads", "rustc_version"] {
        assert!(meta.get(k).is_some(), "{k} missing: {meta}");
    }
    assert_eq!(meta["threads"], 1);
    assert!(meta["rustc_version"].as_str().unwrap().starts_with("rustc"));
    assert_eq!(t.files(), ["b.json", "b.json.meta.json"]);
}

#[test]
fn gab_and_svg() {
    let t = Tmp::new();
    let f = t.path("g.json");
    let svg = t.path("r.svg");
    ok(&rigid(&args(&[
        "--json", &f, "--format", "gab", "--plot", &svg, "-q",
    ])));
    let v = parse(&f);
    let a = v.as_array().unwrap();
    assert!(!a.is_empty());
    let mut series = std::collections::BTreeSet::new();
    for e in a {
        let name = e["name"].as_str().unwrap();
        assert!(name_ok(name), "{name}");
        let p: Vec<&str> = name.split('/').collect();
        series.insert(format!("{}/{}/{}", p[0], p[1], p[2]));
        assert!(e["unit"].as_str().unwrap().contains("ns"));
        assert!(e["value"].as_f64().unwrap() > 0.0);
        assert!(e["range"].is_string());
        let extra = e["extra"].as_str().unwrap();
        for k in ["git", "cpu", "threads", "rustc"] {
            assert!(extra.contains(k), "{k} not in {extra}");
        }
    }
    assert!(!t.files().contains(&"g.json.meta.json".to_owned()));
    // The SVG: one document, balanced, one polyline or path per series.
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.trim_start().starts_with("<?xml") || s.trim_start().starts_with("<svg"));
    assert!(s.trim_end().ends_with("</svg>"));
    assert_eq!(s.matches("<svg").count(), s.matches("</svg>").count());
    let lines = s.matches("<polyline").count() + s.matches("<path").count();
    assert!(
        lines >= series.len(),
        "{lines} lines for {} series",
        series.len()
    );
    for sr in &series {
        assert!(s.contains(sr.as_str()), "series {sr} not named in the SVG");
    }
}

#[test]
fn filter_limits_and_usage_errors() {
    let t = Tmp::new();
    let f = t.path("f.json");
    ok(&rigid(&args(&["--json", &f, "-q"])));
    let v = parse(&f);
    assert!(
        v.as_object()
            .unwrap()
            .keys()
            .all(|k| k.starts_with("so3_exp/"))
    );
    for bad in [
        vec!["bench", "--quick", "--format", "csv"],
        vec!["bench", "--quick", "--sizes", "0"],
        vec!["bench", "--quick", "--sizes", "abc"],
        vec!["bench", "--quick", "--filter", "no_such_op"],
        // The scalar entries run only up to 1M without --full: this selects nothing.
        vec!["bench", "--filter", "*/scalar/*", "--sizes", "2000000"],
        vec!["bench", "--quick", "--threads", "0"],
    ] {
        let o = rigid(&bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
    assert!(!exists(&t.path("x.json")));
}

#[test]
fn table_prints_every_entry_before_the_summary() {
    let o = rigid(&args(&["--table", "--threads", "1"]));
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    let table = out.find("so3_exp/rigid/f32").expect("the table");
    let summary = out.find("| so3_exp | f32 ").expect("the summary");
    assert!(table < summary, "{out}");
    assert!(out.contains("so3_exp/copy/f64"), "{out}");
}

#[test]
fn quick_and_full_conflict() {
    let o = rigid(&["bench", "--quick", "--full"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn the_whole_quick_suite_runs_in_seconds() {
    // `rigid bench --quick` as CI runs it: every op of the suite, its default quick sizes,
    // BMF and the plot.
    let t = Tmp::new();
    let f = t.path("all.json");
    let svg = t.path("all.svg");
    let start = std::time::Instant::now();
    ok(&rigid(&[
        "bench", "--quick", "-q", "--json", &f, "--plot", &svg,
    ]));
    let secs = start.elapsed().as_secs_f64();
    println!("rigid bench --quick: {secs:.1} s");
    assert!(secs < 120.0, "--quick took {secs:.1} s");
    let v = parse(&f);
    let names: Vec<&String> = v.as_object().unwrap().keys().collect();
    for op in rigid_bench::OPS {
        for imp in ["rigid", "copy"] {
            let prefix = format!("{op}/{imp}/");
            assert!(
                names.iter().any(|n| n.starts_with(&prefix)),
                "no {prefix} entry in the quick suite"
            );
        }
    }
    assert!(std::fs::read_to_string(&svg).unwrap().contains("</svg>"));
}

/// `--filter cli_` runs only the command entries: every command over IPC and Parquet, run in
/// the process on a generated file, with its baseline, in the JSON and judged in the summary;
/// their temporary directories (in TMPDIR) are gone afterwards.
#[test]
fn command_entries_run_over_files_and_are_judged() {
    let t = Tmp::new();
    let tmp = t.path("tmpdir");
    std::fs::create_dir(&tmp).unwrap();
    let f = t.path("c.json");
    let o = Command::new(BIN)
        .args([
            "bench", "--quick", "--filter", "cli_", "--sizes", "3000", "--json", &f,
        ])
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    ok(&o);
    let out = String::from_utf8_lossy(&o.stdout);
    for op in rigid_bench::COMMAND_OPS {
        assert!(out.contains(&format!("| {op} ")), "{out}");
        let v = parse(&f);
        for imp in ["rigid", "copy"] {
            let name = format!("{op}/{imp}/f32/n=3000");
            let ns = v[&name]["ns_per_element"]["value"].as_f64();
            assert!(ns.is_some_and(|x| x > 0.0), "{name}: {v}");
        }
    }
    // 3000 rows are in cache: shown, not judged; no kernel entry ran.
    assert!(out.contains("- (in cache)"), "{out}");
    assert!(!out.contains("| so3_exp "), "{out}");
    assert!(out.contains("goals met: 0 of 0 judged"), "{out}");
    assert_eq!(std::fs::read_dir(&tmp).unwrap().count(), 0);
}
