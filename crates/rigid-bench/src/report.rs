//! The table and the two JSON formats (serialised by serde_json: every string escaped, every
//! non-finite number — which the timing never produces — written as `null`).

use crate::{BenchRun, Entry, Metadata};
use serde::Serialize;
use serde::ser::Serializer;
use std::fmt::Write;

/// A number for the text inside a JSON string (`min=…`, `± …`): Rust's shortest round-trip
/// decimal (never an exponent); `NaN`/`inf` as Rust prints them (it is text, not a JSON number).
fn text_num(x: f64) -> String {
    format!("{x}")
}

/// `{"value", "lower_value", "upper_value"}` of BMF.
#[derive(Serialize)]
struct Measure {
    value: f64,
    lower_value: f64,
    upper_value: f64,
}

/// One BMF entry: `{"ns_per_element": Measure, "throughput": Measure}`.
#[derive(Serialize)]
struct BmfEntry {
    ns_per_element: Measure,
    throughput: Measure,
}

/// The BMF object: entry name → [`BmfEntry`], in run order.
struct Bmf<'a>(&'a [Entry]);

impl Serialize for Bmf<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_map(self.0.iter().map(|e| {
            let (n, t) = (e.ns_per_element, e.throughput());
            (
                e.name(),
                BmfEntry {
                    ns_per_element: Measure {
                        value: n.value,
                        lower_value: n.lower,
                        upper_value: n.upper,
                    },
                    throughput: Measure {
                        value: t.value,
                        lower_value: t.lower,
                        upper_value: t.upper,
                    },
                },
            )
        }))
    }
}

/// Pretty JSON (two-space indent) ending in a newline.
fn pretty<T: Serialize>(v: &T) -> String {
    // Serialising plain structs, strings and numbers into a String cannot fail.
    let mut o = serde_json::to_string_pretty(v).unwrap_or_default();
    o.push('\n');
    o
}

pub(crate) fn bmf(run: &BenchRun) -> String {
    pretty(&Bmf(&run.entries))
}

/// The BMF sibling file's object, keys in this order.
#[derive(Serialize)]
struct Meta<'a> {
    tool: String,
    git_revision: &'a str,
    cpu_model: &'a str,
    threads: usize,
    rustc_version: &'a str,
    simd_level: &'a str,
    arch: &'a str,
    l2_bytes: Option<u64>,
    l3_bytes: Option<u64>,
}

pub(crate) fn meta_json(m: &Metadata) -> String {
    pretty(&Meta {
        tool: format!("rigid-bench {}", env!("CARGO_PKG_VERSION")),
        git_revision: &m.git_revision,
        cpu_model: &m.cpu_model,
        threads: m.threads,
        rustc_version: &m.rustc_version,
        simd_level: &m.simd_level,
        arch: &m.arch,
        l2_bytes: m.l2_bytes,
        l3_bytes: m.l3_bytes,
    })
}

/// One github-action-benchmark entry, keys in this order.
#[derive(Serialize)]
struct GabEntry {
    name: String,
    unit: &'static str,
    value: f64,
    range: String,
    extra: String,
}

pub(crate) fn gab(run: &BenchRun) -> String {
    let meta = run.metadata.summary();
    let entries: Vec<GabEntry> = run
        .entries
        .iter()
        .map(|e| {
            let s = e.ns_per_element;
            let half = (s.upper - s.value).max(s.value - s.lower);
            GabEntry {
                name: e.name(),
                unit: "ns/element",
                value: s.value,
                range: format!("± {}", text_num(half)),
                extra: format!(
                    "{meta} repetitions={} min={} max={}",
                    e.repetitions,
                    text_num(s.lower),
                    text_num(s.upper)
                ),
            }
        })
        .collect();
    pretty(&entries)
}

fn opt_ratio(r: Option<f64>) -> String {
    r.map_or_else(|| "-".to_owned(), |r| format!("{r:.2}"))
}

/// The "of copy bw" cell: the fraction, `unstable` when the copy entry's halves disagree, `-`
/// when it did not run.
fn copy_cell(run: &BenchRun, e: &Entry) -> String {
    match run.find(e.op, crate::Impl::Copy, e.dtype, e.n) {
        Some(c) if c.unstable => "unstable".to_owned(),
        _ => opt_ratio(run.copy_fraction(e)),
    }
}

/// Engineering formatting for ns per element: 3 significant digits.
pub(crate) fn sig3(x: f64) -> String {
    if x >= 100.0 {
        format!("{x:.0}")
    } else if x >= 10.0 {
        format!("{x:.1}")
    } else if x >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    }
}

pub(crate) fn table(run: &BenchRun) -> String {
    let head = [
        "op/impl/dtype",
        "n",
        "ns/elem",
        "Gelem/s",
        "GB/s",
        "of copy bw",
        "vs glam",
    ];
    let rows: Vec<[String; 7]> = run
        .entries
        .iter()
        .map(|e: &Entry| {
            [
                format!("{}/{}/{}", e.op, e.imp.name(), e.dtype.name()),
                e.n.to_string(),
                sig3(e.ns_per_element.value),
                sig3(e.throughput().value / 1e9),
                sig3(e.gbytes_per_second()),
                copy_cell(run, e),
                opt_ratio(run.glam_speedup(e)),
            ]
        })
        .collect();
    let mut w = head.map(str::len);
    for r in &rows {
        for (wi, c) in w.iter_mut().zip(r) {
            *wi = (*wi).max(c.chars().count());
        }
    }
    let mut o = format!("rigid bench: {}\n\n", run.metadata.summary());
    let line = |o: &mut String, cells: &[&str]| {
        o.push('|');
        for (i, (c, wi)) in cells.iter().zip(&w).enumerate() {
            if i == 0 {
                let _ = write!(o, " {c:<wi$} |");
            } else {
                let _ = write!(o, " {c:>wi$} |");
            }
        }
        o.push('\n');
    };
    line(&mut o, &head);
    o.push('|');
    for (i, wi) in w.iter().enumerate() {
        let dashes = "-".repeat(*wi);
        if i == 0 {
            let _ = write!(o, " {dashes} |");
        } else {
            let _ = write!(o, " {}: |", &dashes[1..]);
        }
    }
    o.push('\n');
    for r in &rows {
        let cells: Vec<&str> = r.iter().map(String::as_str).collect();
        line(&mut o, &cells);
    }
    skipped_lines(run, &mut o);
    o
}

/// One line per case skipped for lack of memory (the table's and the summary's last lines).
pub(crate) fn skipped_lines(run: &BenchRun, o: &mut String) {
    for s in &run.skipped {
        let _ = writeln!(
            o,
            "skipped {}/*/{}/n={}: needs {:.1} GB, {:.1} GB available",
            s.op,
            s.dtype.name(),
            s.n,
            s.needed_bytes as f64 / 1e9,
            s.available_bytes as f64 / 1e9
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Dtype, Impl, Stat};

    fn run_with(op: &'static str, rev: &str, value: f64) -> BenchRun {
        let mut metadata = Metadata::collect(None, 1);
        metadata.git_revision = rev.to_owned();
        metadata.cpu_model = "cpu \"x\" \\ \t\u{1f}".to_owned();
        BenchRun {
            entries: vec![Entry {
                op,
                imp: Impl::Rigid,
                dtype: Dtype::F64,
                n: 3,
                ns_per_element: Stat {
                    value,
                    lower: value,
                    upper: value,
                },
                bytes_per_element: 8.0,
                repetitions: 3,
                unstable: false,
            }],
            skipped: Vec::new(),
            metadata,
        }
    }

    /// Names and metadata with quotes, backslashes and control characters come back intact
    /// from every JSON output; a non-finite number is `null`, never invalid JSON.
    #[test]
    fn strings_and_numbers_round_trip_through_serde_json() {
        let op = "a\"b\\c\nd\u{1}e\u{7f}";
        let rev = "rev \"1\" \\ \r\n";
        let run = run_with(op, rev, 1.5);
        let v: serde_json::Value = serde_json::from_str(&run.to_bmf_json()).unwrap();
        let name = run.entries[0].name();
        assert!(name.starts_with(op));
        assert_eq!(v[&name]["ns_per_element"]["value"], 1.5);
        assert_eq!(v.as_object().unwrap().len(), 1);
        let m: serde_json::Value = serde_json::from_str(&run.meta_json()).unwrap();
        assert_eq!(m["git_revision"], rev);
        assert_eq!(m["cpu_model"], run.metadata.cpu_model.as_str());
        let keys: Vec<&String> = m.as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), 9);
        let g: serde_json::Value = serde_json::from_str(&run.to_gab_json()).unwrap();
        assert_eq!(g[0]["name"], name.as_str());
        assert!(g[0]["extra"].as_str().unwrap().contains(rev));
        for value in [f64::NAN, f64::INFINITY] {
            let run = run_with(op, rev, value);
            let v: serde_json::Value = serde_json::from_str(&run.to_bmf_json()).unwrap();
            assert!(v[&name]["ns_per_element"]["value"].is_null());
            let g: serde_json::Value = serde_json::from_str(&run.to_gab_json()).unwrap();
            assert!(g[0]["value"].is_null());
        }
        let empty = BenchRun {
            entries: Vec::new(),
            ..run
        };
        assert_eq!(empty.to_bmf_json(), "{}\n");
        assert_eq!(empty.to_gab_json(), "[]\n");
    }
}
