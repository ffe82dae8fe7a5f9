//! The table and the two JSON formats (hand-written: every number finite, every string escaped).

use crate::{BenchRun, Entry, Metadata};
use std::fmt::Write;

/// A finite JSON number (non-finite values, which the timing never produces, become 0).
pub(crate) fn num(x: f64) -> String {
    if x.is_finite() {
        // Display of f64 is the shortest round-trip decimal, never an exponent: valid JSON.
        format!("{x}")
    } else {
        "0".to_owned()
    }
}

/// A JSON string literal.
pub(crate) fn string(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            '\r' => o.push_str("\\r"),
            '\t' => o.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

fn measure(v: f64, lo: f64, hi: f64) -> String {
    format!(
        "{{\"value\": {}, \"lower_value\": {}, \"upper_value\": {}}}",
        num(v),
        num(lo),
        num(hi)
    )
}

pub(crate) fn bmf(run: &BenchRun) -> String {
    let mut o = String::from("{");
    for (i, e) in run.entries.iter().enumerate() {
        let s = e.ns_per_element;
        let t = e.throughput();
        let _ = write!(
            o,
            "{}\n  {}: {{\"ns_per_element\": {}, \"throughput\": {}}}",
            if i == 0 { "" } else { "," },
            string(&e.name()),
            measure(s.value, s.lower, s.upper),
            measure(t.value, t.lower, t.upper)
        );
    }
    o.push_str(if run.entries.is_empty() {
        "}\n"
    } else {
        "\n}\n"
    });
    o
}

pub(crate) fn meta_json(m: &Metadata) -> String {
    let opt = |v: Option<u64>| v.map_or_else(|| "null".to_owned(), |b| b.to_string());
    format!(
        "{{\n  \"tool\": \"rigid-bench {}\",\n  \"git_revision\": {},\n  \"cpu_model\": {},\n  \"threads\": {},\n  \"rustc_version\": {},\n  \"simd_level\": {},\n  \"arch\": {},\n  \"l2_bytes\": {},\n  \"l3_bytes\": {}\n}}\n",
        env!("CARGO_PKG_VERSION"),
        string(&m.git_revision),
        string(&m.cpu_model),
        m.threads,
        string(&m.rustc_version),
        string(&m.simd_level),
        string(&m.arch),
        opt(m.l2_bytes),
        opt(m.l3_bytes),
    )
}

pub(crate) fn gab(run: &BenchRun) -> String {
    let meta = run.metadata.summary();
    let mut o = String::from("[");
    for (i, e) in run.entries.iter().enumerate() {
        let s = e.ns_per_element;
        let half = (s.upper - s.value).max(s.value - s.lower);
        let extra = format!(
            "{meta} repetitions={} min={} max={}",
            e.repetitions,
            num(s.lower),
            num(s.upper)
        );
        let _ = write!(
            o,
            "{}\n  {{\"name\": {}, \"unit\": \"ns/element\", \"value\": {}, \"range\": {}, \"extra\": {}}}",
            if i == 0 { "" } else { "," },
            string(&e.name()),
            num(s.value),
            string(&format!("± {}", num(half))),
            string(&extra)
        );
    }
    o.push_str(if run.entries.is_empty() {
        "]\n"
    } else {
        "\n]\n"
    });
    o
}

fn opt_ratio(r: Option<f64>) -> String {
    r.map_or_else(|| "-".to_owned(), |r| format!("{r:.2}"))
}

/// Engineering formatting for ns per element: 3 significant digits.
fn sig3(x: f64) -> String {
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
                opt_ratio(run.copy_fraction(e)),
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
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_strings_are_json() {
        assert_eq!(num(1.5), "1.5");
        assert_eq!(num(3.0), "3");
        assert_eq!(num(1e-7), "0.0000001");
        assert_eq!(num(f64::NAN), "0");
        assert_eq!(num(f64::INFINITY), "0");
        assert_eq!(string("a\"b\\c\n\u{1}"), "\"a\\\"b\\\\c\\n\\u0001\"");
    }
}
