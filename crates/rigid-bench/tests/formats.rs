//! The suite end to end in quick mode: timing, entry names, the filter, and the shape of every
//! output format (BMF + meta, GAB, SVG), parsed back.

use rigid_bench::{BenchConfig, BenchError, BenchRun, Dtype, Impl, OPS, QUICK_SIZES};
use serde_json::Value;
use std::collections::HashSet;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const REV: &str = "test-rev-0123abc";

/// One quick run of the whole suite shared by the tests, with its wall time.
fn quick() -> &'static (BenchRun, Duration, Vec<String>) {
    static RUN: OnceLock<(BenchRun, Duration, Vec<String>)> = OnceLock::new();
    RUN.get_or_init(|| {
        let config = BenchConfig {
            quick: true,
            git_revision: Some(REV.to_owned()),
            ..BenchConfig::default()
        };
        let mut lines = Vec::new();
        let t = Instant::now();
        let run = rigid_bench::run(&config, &mut |l| lines.push(l.to_owned())).unwrap();
        (run, t.elapsed(), lines)
    })
}

#[test]
fn quick_mode_finishes_in_seconds() {
    let (run, took, lines) = quick();
    eprintln!(
        "quick suite: {:.2} s, {} entries",
        took.as_secs_f64(),
        run.entries.len()
    );
    // About a second in release; a few in the test profile; generous for a loaded machine.
    assert!(*took < Duration::from_secs(60), "quick mode took {took:?}");
    // One line per entry and skipped case, and one more per copy whose halves disagreed.
    let unstable = run.entries.iter().filter(|e| e.unstable).count();
    assert_eq!(
        lines.len(),
        run.entries.len() + run.skipped.len() + unstable
    );
    assert!(
        run.entries
            .iter()
            .all(|e| !e.unstable || e.imp == Impl::Copy)
    );
}

fn parse_name(name: &str) -> (String, String, String, usize) {
    let parts: Vec<&str> = name.split('/').collect();
    assert_eq!(parts.len(), 4, "{name}");
    let n = parts[3]
        .strip_prefix("n=")
        .unwrap_or_else(|| panic!("{name}"))
        .parse()
        .unwrap_or_else(|_| panic!("{name}"));
    (parts[0].into(), parts[1].into(), parts[2].into(), n)
}

#[test]
fn names_follow_the_pattern_and_cover_the_suite() {
    let (run, ..) = quick();
    let mut seen = HashSet::new();
    for e in &run.entries {
        let name = e.name();
        let (op, imp, dtype, n) = parse_name(&name);
        assert!(OPS.contains(&op.as_str()), "{name}");
        assert!(
            ["rigid", "glam", "scalar", "copy"].contains(&imp.as_str()),
            "{name}"
        );
        assert!(["f32", "f64"].contains(&dtype.as_str()), "{name}");
        assert_eq!(n, e.n);
        assert!(seen.insert(name.clone()), "duplicate {name}");
        let s = e.ns_per_element;
        assert!(s.value.is_finite() && s.lower > 0.0 && s.lower <= s.value && s.value <= s.upper);
        assert_eq!(e.repetitions, 3);
    }
    for op in OPS {
        for imp in Impl::ALL {
            for d in Dtype::ALL {
                for n in QUICK_SIZES {
                    assert!(run.find(op, imp, d, n).is_some(), "{op}/{imp:?}/{d:?}/{n}");
                }
            }
        }
    }
    assert_eq!(
        run.entries.len(),
        OPS.len() * Impl::ALL.len() * Dtype::ALL.len() * QUICK_SIZES.len()
    );
}

fn measure(v: &Value, what: &str) -> (f64, f64, f64) {
    let o = v
        .as_object()
        .unwrap_or_else(|| panic!("{what} is not an object"));
    assert_eq!(o.len(), 3, "{what}: {o:?}");
    let f = |k: &str| {
        o[k].as_f64()
            .unwrap_or_else(|| panic!("{what}.{k} is not a number"))
    };
    let (v, lo, hi) = (f("value"), f("lower_value"), f("upper_value"));
    assert!(lo > 0.0 && lo <= v && v <= hi, "{what}: {lo} {v} {hi}");
    (v, lo, hi)
}

#[test]
fn bmf_has_the_bencher_shape() {
    let (run, ..) = quick();
    let text = run.to_bmf_json();
    let v: Value = serde_json::from_str(&text).expect("BMF is JSON");
    let o = v.as_object().expect("BMF is an object");
    assert_eq!(o.len(), run.entries.len());
    for (name, m) in o {
        let (op, _, _, _) = parse_name(name);
        assert!(OPS.contains(&op.as_str()));
        let m = m.as_object().unwrap();
        assert_eq!(m.len(), 2, "{name}");
        let (ns, ns_lo, ns_hi) = measure(&m["ns_per_element"], name);
        let (tp, tp_lo, tp_hi) = measure(&m["throughput"], name);
        assert!((tp * ns / 1e9 - 1.0).abs() < 1e-9, "{name}");
        assert!((tp_lo * ns_hi / 1e9 - 1.0).abs() < 1e-9, "{name}");
        assert!((tp_hi * ns_lo / 1e9 - 1.0).abs() < 1e-9, "{name}");
    }
    let meta: Value = serde_json::from_str(&run.meta_json()).expect("meta is JSON");
    assert_eq!(meta["git_revision"], REV);
    assert!(meta["cpu_model"].is_string());
    assert!(
        meta["rustc_version"].as_str().unwrap().starts_with("rustc")
            || meta["rustc_version"] == "unknown"
    );
    assert_eq!(
        meta["threads"].as_u64().unwrap() as usize,
        run.metadata.threads
    );
    assert!(meta["threads"].as_u64().unwrap() >= 1);
    assert!(meta["simd_level"].is_string());
    assert!(meta["l2_bytes"].is_u64() || meta["l2_bytes"].is_null());
    assert_eq!(
        rigid_bench::meta_path("out/x.json".as_ref()),
        std::path::PathBuf::from("out/x.json.meta.json")
    );
}

#[test]
fn gab_has_the_github_action_benchmark_shape() {
    let (run, ..) = quick();
    let v: Value = serde_json::from_str(&run.to_gab_json()).expect("GAB is JSON");
    let a = v.as_array().expect("GAB is an array");
    assert_eq!(a.len(), run.entries.len());
    for (x, e) in a.iter().zip(&run.entries) {
        let o = x.as_object().unwrap();
        assert_eq!(o.len(), 5);
        assert_eq!(o["name"].as_str().unwrap(), e.name());
        assert_eq!(o["unit"], "ns/element");
        let value = o["value"].as_f64().unwrap();
        assert!(value > 0.0 && (value - e.ns_per_element.value).abs() <= 1e-12 * value);
        assert!(o["range"].as_str().unwrap().starts_with("± "));
        let extra = o["extra"].as_str().unwrap();
        assert!(extra.contains(REV) && extra.contains("threads=") && extra.contains("rustc="));
        assert!(extra.contains("cpu="));
    }
}

/// A small XML well-formedness check: balanced, properly nested tags, quoted attributes, no raw
/// `<` or unescaped `&` in text. Returns the elements as (name, attributes).
fn parse_xml(s: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut stack: Vec<String> = Vec::new();
    let mut elems = Vec::new();
    let mut rest = s;
    let check_text = |t: &str| {
        let mut r = t;
        while let Some(i) = r.find('&') {
            let after = &r[i + 1..];
            let end = after.find(';').expect("& without ;");
            let ent = &after[..end];
            assert!(
                ["amp", "lt", "gt", "quot", "apos"].contains(&ent) || ent.starts_with('#'),
                "bad entity &{ent};"
            );
            r = &after[end + 1..];
        }
    };
    let mut roots = 0;
    while let Some(i) = rest.find('<') {
        check_text(&rest[..i]);
        if stack.is_empty() {
            assert!(rest[..i].trim().is_empty(), "text outside the root");
        }
        rest = &rest[i..];
        if let Some(r) = rest.strip_prefix("<?") {
            let e = r.find("?>").expect("unterminated <?");
            rest = &r[e + 2..];
            continue;
        }
        if let Some(r) = rest.strip_prefix("<!--") {
            let e = r.find("-->").expect("unterminated comment");
            rest = &r[e + 3..];
            continue;
        }
        let end = rest.find('>').expect("unterminated tag");
        let tag = &rest[1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().expect("close without open");
            assert_eq!(open, name.trim(), "mismatched close");
            continue;
        }
        let self_closing = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let name_end = tag.find(char::is_whitespace).unwrap_or(tag.len());
        let name = &tag[..name_end];
        assert!(
            !name.is_empty()
                && name
                    .chars()
                    .all(|c| c.is_alphanumeric() || c == '-' || c == ':' || c == '_'),
            "bad tag name {name:?}"
        );
        let mut attrs = Vec::new();
        let mut a = tag[name_end..].trim_start();
        while !a.is_empty() {
            let eq = a.find('=').expect("attribute without =");
            let key = a[..eq].trim();
            assert!(
                !key.is_empty() && !key.contains(char::is_whitespace),
                "bad attribute {key:?}"
            );
            let v = a[eq + 1..].trim_start();
            let q = v.chars().next().expect("attribute without value");
            assert!(q == '"' || q == '\'', "unquoted attribute {key}");
            let close = v[1..].find(q).expect("unterminated attribute value");
            let val = &v[1..1 + close];
            assert!(!val.contains('<'), "< in attribute");
            check_text(val);
            assert!(
                !attrs.iter().any(|(k, _): &(String, String)| k == key),
                "duplicate attribute {key}"
            );
            attrs.push((key.to_owned(), val.to_owned()));
            a = v[close + 2..].trim_start();
        }
        if stack.is_empty() {
            roots += 1;
        }
        elems.push((name.to_owned(), attrs));
        if !self_closing {
            stack.push(name.to_owned());
        }
    }
    assert!(rest.trim().is_empty(), "trailing text");
    assert!(stack.is_empty(), "unclosed {stack:?}");
    assert_eq!(roots, 1, "one root element");
    elems
}

#[test]
fn svg_is_well_formed_with_one_series_per_op_impl_dtype() {
    let (run, ..) = quick();
    let svg = run.to_svg();
    let elems = parse_xml(&svg);
    assert_eq!(elems[0].0, "svg");
    assert!(
        elems[0]
            .1
            .iter()
            .any(|(k, v)| k == "xmlns" && v == "http://www.w3.org/2000/svg")
    );
    let attr = |e: &(String, Vec<(String, String)>), k: &str| {
        e.1.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone())
    };
    let series: Vec<_> = elems
        .iter()
        .filter(|e| {
            e.0 == "polyline"
                && attr(e, "class").is_some_and(|c| c.split(' ').any(|c| c == "series"))
        })
        .collect();
    let names: HashSet<String> = series
        .iter()
        .filter_map(|e| attr(e, "data-series"))
        .collect();
    assert_eq!(names.len(), series.len(), "one element per series");
    for op in OPS {
        for imp in Impl::ALL {
            for d in Dtype::ALL {
                let name = format!("{op}/{}/{}", imp.name(), d.name());
                assert!(names.contains(&name), "missing series {name}");
            }
        }
    }
    assert_eq!(series.len(), OPS.len() * Impl::ALL.len() * Dtype::ALL.len());
    for s in &series {
        let pts = attr(s, "points").unwrap();
        assert_eq!(pts.split(' ').count(), QUICK_SIZES.len());
        for p in pts.split(' ') {
            let (x, y) = p.split_once(',').unwrap();
            assert!(x.parse::<f64>().unwrap().is_finite() && y.parse::<f64>().unwrap().is_finite());
        }
    }
    let bandwidth = series
        .iter()
        .filter(|e| attr(e, "class").unwrap().contains("bandwidth"))
        .count();
    assert_eq!(bandwidth, OPS.len() * Dtype::ALL.len());
    assert!(svg.contains("n (elements, log scale)") && svg.contains("elements per second"));
    assert!(
        elems
            .iter()
            .any(|e| attr(e, "class").as_deref() == Some("legend"))
    );
}

#[test]
fn table_has_the_columns_and_ratios() {
    let (run, ..) = quick();
    let t = run.table();
    let header = t.lines().find(|l| l.starts_with("| op")).unwrap();
    for col in [
        "op/impl/dtype",
        "n",
        "ns/elem",
        "Gelem/s",
        "GB/s",
        "of copy bw",
        "vs glam",
    ] {
        assert!(header.contains(col), "{col}");
    }
    assert_eq!(
        t.lines().filter(|l| l.starts_with('|')).count(),
        run.entries.len() + 2
    );
    let e = run.find("so3_exp", Impl::Glam, Dtype::F32, 1024).unwrap();
    assert_eq!(run.glam_speedup(e), Some(1.0));
    let c = run.find("so3_exp", Impl::Copy, Dtype::F32, 1024).unwrap();
    // No ratio to a copy whose two halves disagreed.
    let expected = (!c.unstable).then_some(1.0);
    assert_eq!(run.copy_fraction(c), expected);
    assert_eq!(c.bytes_per_element, e.bytes_per_element);
    assert_eq!(e.bytes_per_element, 28.0);
}

#[test]
fn the_filter_selects_entries() {
    let config = BenchConfig {
        quick: true,
        sizes: vec![1000],
        repetitions: Some(1),
        threads: Some(1),
        filter: Some("so3_exp/rigid/f64, */copy/f32/n=1000".to_owned()),
        ..BenchConfig::default()
    };
    let run = rigid_bench::run(&config, &mut |_| {}).unwrap();
    let names: Vec<String> = run.entries.iter().map(|e| e.name()).collect();
    let mut expected: Vec<String> = OPS
        .iter()
        .map(|op| format!("{op}/copy/f32/n=1000"))
        .collect();
    expected.push("so3_exp/rigid/f64/n=1000".to_owned());
    let (mut a, mut b) = (names.clone(), expected);
    a.sort();
    b.sort();
    assert_eq!(a, b);
    assert_eq!(run.metadata.threads, 1);
    // Baselines filtered out: the ratio columns are empty.
    let e = run.find("so3_exp", Impl::Rigid, Dtype::F64, 1000).unwrap();
    assert_eq!(run.glam_speedup(e), None);
    assert!(run.table().contains("| so3_exp/rigid/f64"));

    let none = BenchConfig {
        filter: Some("no_such_op".to_owned()),
        ..config.clone()
    };
    assert_eq!(
        rigid_bench::run(&none, &mut |_| {}).unwrap_err(),
        BenchError::NothingMatched {
            filter: "no_such_op".to_owned()
        }
    );
}

#[test]
fn bad_configs_are_errors() {
    let base = BenchConfig {
        quick: true,
        filter: Some("so3_exp/rigid/f32".to_owned()),
        ..BenchConfig::default()
    };
    let c = BenchConfig {
        sizes: vec![10, 0],
        ..base.clone()
    };
    assert!(matches!(
        rigid_bench::run(&c, &mut |_| {}),
        Err(BenchError::InvalidSize(_))
    ));
    let c = BenchConfig {
        threads: Some(0),
        ..base.clone()
    };
    assert_eq!(
        rigid_bench::run(&c, &mut |_| {}).unwrap_err(),
        BenchError::ZeroThreads
    );
    let c = BenchConfig {
        repetitions: Some(0),
        ..base
    };
    assert_eq!(
        rigid_bench::run(&c, &mut |_| {}).unwrap_err(),
        BenchError::ZeroRepetitions
    );
    assert_eq!(
        rigid_bench::parse_sizes("8192, 1M,50_000_000,16Ki,2k").unwrap(),
        vec![8192, 1_000_000, 50_000_000, 16384, 2000]
    );
    assert!(rigid_bench::parse_sizes("12,x").is_err());
    assert!(rigid_bench::parse_sizes("0").is_err());
    assert_eq!(
        rigid_bench::Format::parse("gab"),
        Ok(rigid_bench::Format::Gab)
    );
    assert!(rigid_bench::Format::parse("csv").is_err());
}

#[test]
fn sizes_are_deduplicated_and_matching_is_glob_or_substring() {
    let c = BenchConfig {
        sizes: vec![5, 3, 5],
        filter: Some("*/rigid/*/n=3".to_owned()),
        ..BenchConfig::default()
    };
    assert_eq!(c.effective_sizes(), vec![5, 3]);
    assert!(c.matches("so3_exp/rigid/f32/n=3"));
    assert!(!c.matches("so3_exp/rigid/f32/n=33"));
    assert!(!c.matches("so3_exp/glam/f32/n=3"));
    let c = BenchConfig {
        filter: Some("/f64/".to_owned()),
        ..BenchConfig::default()
    };
    assert!(c.matches("se3_log/copy/f64/n=8192") && !c.matches("se3_log/copy/f32/n=8192"));
    assert_eq!(
        BenchConfig::default().effective_sizes(),
        rigid_bench::DEFAULT_SIZES
    );
}
