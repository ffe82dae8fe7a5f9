//! The roofline picture: one panel per op, throughput (elements/s) against n, both axes log;
//! one `<polyline class="series …">` per op/impl/dtype (the `copy` ones are the bandwidth line)
//! and vertical marks where the op's working set (bytes read + written, times n) fills the L2
//! (per-core size times the thread count) and the L3.

use crate::{BenchRun, Dtype, Impl, OPS};
use std::fmt::Write;

const PANEL_W: f64 = 470.0;
const PANEL_H: f64 = 300.0;
const GAP: f64 = 20.0;
const HEAD: f64 = 86.0;
const COLS: usize = 2;
// Plot area inside a panel.
const LEFT: f64 = 62.0;
const RIGHT: f64 = 14.0;
const TOP: f64 = 28.0;
const BOTTOM: f64 = 44.0;

fn color(imp: Impl) -> &'static str {
    match imp {
        Impl::Rigid => "#d62728",
        Impl::Glam => "#1f77b4",
        Impl::Scalar => "#2ca02c",
        Impl::Copy => "#555555",
    }
}

fn dash(dtype: Dtype) -> &'static str {
    match dtype {
        Dtype::F32 => "none",
        Dtype::F64 => "7 4",
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `1000` → `1K`, `2^20`-ish → `1M`, … for tick labels of powers of ten.
fn si(x: f64) -> String {
    let (v, s) = if x >= 1e12 {
        (x / 1e12, "T")
    } else if x >= 1e9 {
        (x / 1e9, "G")
    } else if x >= 1e6 {
        (x / 1e6, "M")
    } else if x >= 1e3 {
        (x / 1e3, "K")
    } else {
        (x, "")
    };
    let v = if (v - v.round()).abs() < 1e-9 {
        format!("{}", v.round())
    } else {
        format!("{v:.1}")
    };
    format!("{v}{s}")
}

/// A log₁₀ range padded so a single value still spans something.
fn log_range(lo: f64, hi: f64, pad: f64) -> (f64, f64) {
    let (a, b) = (lo.log10(), hi.log10());
    if (b - a) < 1e-9 {
        (a - 0.5, b + 0.5)
    } else {
        (a - pad * (b - a).max(1.0), b + pad * (b - a).max(1.0))
    }
}

pub(crate) fn render(run: &BenchRun) -> String {
    let ops: Vec<&str> = OPS
        .iter()
        .copied()
        .filter(|op| run.entries.iter().any(|e| e.op == *op))
        .collect();
    let rows = ops.len().div_ceil(COLS).max(1);
    let width = COLS as f64 * PANEL_W + (COLS as f64 + 1.0) * GAP;
    let height = HEAD + rows as f64 * (PANEL_H + GAP);
    let mut o = String::new();
    let _ = writeln!(
        o,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\" font-size=\"11\">"
    );
    let _ = writeln!(
        o,
        "<title>rigid bench: throughput against n, with the copy bandwidth</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>"
    );
    let _ = writeln!(
        o,
        "<text x=\"{GAP}\" y=\"22\" font-size=\"15\" font-weight=\"bold\">rigid bench: elements per second against n (log-log); grey = memory copy of the same bytes (bandwidth bound)</text>"
    );
    let _ = writeln!(
        o,
        "<text x=\"{GAP}\" y=\"40\" fill=\"#444\">{}</text>",
        esc(&run.metadata.summary())
    );
    legend(&mut o);
    if run.entries.is_empty() {
        let _ = writeln!(
            o,
            "<text x=\"{GAP}\" y=\"{}\">no entries</text>",
            HEAD + 20.0
        );
    }
    // One x range for every panel, so panels line up.
    let (nmin, nmax) = run.entries.iter().fold((f64::MAX, 0.0f64), |(a, b), e| {
        (a.min(e.n as f64), b.max(e.n as f64))
    });
    let xr = if run.entries.is_empty() {
        (0.0, 1.0)
    } else {
        log_range(nmin, nmax, 0.08)
    };
    for (k, op) in ops.iter().enumerate() {
        let px = GAP + (k % COLS) as f64 * (PANEL_W + GAP);
        let py = HEAD + (k / COLS) as f64 * (PANEL_H + GAP);
        panel(&mut o, run, op, px, py, xr);
    }
    o.push_str("</svg>\n");
    o
}

fn legend(o: &mut String) {
    let y = 62.0;
    let mut x = GAP;
    let _ = writeln!(o, "<g class=\"legend\">");
    for imp in Impl::ALL {
        let label = match imp {
            Impl::Rigid => "rigid (batch kernel)",
            Impl::Glam => "glam loop",
            Impl::Scalar => "scalar core loop",
            Impl::Copy => "copy: bandwidth bound",
        };
        let w = if imp == Impl::Copy { 3.5 } else { 2.0 };
        let _ = writeln!(
            o,
            "<line x1=\"{x}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{}\" stroke-width=\"{w}\"/><text x=\"{}\" y=\"{}\">{label}</text>",
            x + 26.0,
            color(imp),
            x + 31.0,
            y + 4.0
        );
        x += 36.0 + 6.2 * label.len() as f64;
    }
    for d in Dtype::ALL {
        let _ = writeln!(
            o,
            "<line x1=\"{x}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#000\" stroke-width=\"1.5\" stroke-dasharray=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            x + 26.0,
            dash(d),
            x + 31.0,
            y + 4.0,
            d.name()
        );
        x += 70.0;
    }
    let _ = writeln!(
        o,
        "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"#999\" stroke-dasharray=\"2 3\"/><text x=\"{}\" y=\"{}\">working set = L2 / L3</text>\n</g>",
        y - 8.0,
        y + 8.0,
        x + 6.0,
        y + 4.0
    );
}

fn panel(o: &mut String, run: &BenchRun, op: &str, px: f64, py: f64, (x0, x1): (f64, f64)) {
    let es: Vec<_> = run.entries.iter().filter(|e| e.op == op).collect();
    let (tmin, tmax) = es.iter().fold((f64::MAX, 0.0f64), |(a, b), e| {
        let t = e.throughput().value;
        (a.min(t), b.max(t))
    });
    let (y0, y1) = log_range(tmin, tmax, 0.06);
    let (ax, ay) = (px + LEFT, py + TOP);
    let (aw, ah) = (PANEL_W - LEFT - RIGHT, PANEL_H - TOP - BOTTOM);
    let sx = |n: f64| ax + (n.log10() - x0) / (x1 - x0) * aw;
    let sy = |t: f64| ay + ah - (t.log10() - y0) / (y1 - y0) * ah;
    let _ = writeln!(o, "<g class=\"panel\" id=\"panel-{}\">", esc(op));
    let _ = writeln!(
        o,
        "<rect x=\"{ax:.1}\" y=\"{ay:.1}\" width=\"{aw:.1}\" height=\"{ah:.1}\" fill=\"none\" stroke=\"#333\"/>\n<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"13\" font-weight=\"bold\">{}</text>",
        ax,
        py + 18.0,
        esc(op)
    );
    // Ticks at powers of ten (and a grid).
    for k in (x0.ceil() as i32)..=(x1.floor() as i32) {
        let x = sx(10f64.powi(k));
        let _ = writeln!(
            o,
            "<line x1=\"{x:.1}\" y1=\"{ay:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#eee\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            ay + ah,
            ay + ah + 14.0,
            si(10f64.powi(k))
        );
    }
    for k in (y0.ceil() as i32)..=(y1.floor() as i32) {
        let y = sy(10f64.powi(k));
        let _ = writeln!(
            o,
            "<line x1=\"{ax:.1}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#eee\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{}/s</text>",
            ax + aw,
            ax - 4.0,
            y + 4.0,
            si(10f64.powi(k))
        );
    }
    let _ = writeln!(
        o,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">n (elements, log scale)</text>\n<text transform=\"translate({:.1},{:.1}) rotate(-90)\" text-anchor=\"middle\">elements per second (log scale)</text>",
        ax + aw / 2.0,
        ay + ah + 32.0,
        px + 14.0,
        ay + ah / 2.0
    );
    // Cache marks: n at which the op's working set fills the (aggregate) L2 and the L3.
    let threads = run.metadata.threads.max(1) as f64;
    for (label, bytes) in [
        ("L2", run.metadata.l2_bytes.map(|b| b as f64 * threads)),
        ("L3", run.metadata.l3_bytes.map(|b| b as f64)),
    ] {
        let Some(bytes) = bytes else { continue };
        for d in Dtype::ALL {
            let Some(e) = es.iter().find(|e| e.dtype == d) else {
                continue;
            };
            if e.bytes_per_element <= 0.0 {
                continue;
            }
            let n = bytes / e.bytes_per_element;
            let ln = n.log10();
            if ln < x0 || ln > x1 {
                continue;
            }
            let x = sx(n);
            let _ = writeln!(
                o,
                "<g class=\"cache-mark\"><line x1=\"{x:.1}\" y1=\"{ay:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#999\" stroke-dasharray=\"2 3\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"#777\" font-size=\"9\">{label} {}</text></g>",
                ay + ah,
                x + 2.0,
                ay + 10.0 + if d == Dtype::F64 { 10.0 } else { 0.0 },
                d.name()
            );
        }
    }
    // The series: copy first (underneath), then the implementations.
    for imp in [Impl::Copy, Impl::Scalar, Impl::Glam, Impl::Rigid] {
        for d in Dtype::ALL {
            let mut pts: Vec<_> = es.iter().filter(|e| e.imp == imp && e.dtype == d).collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by_key(|e| e.n);
            let name = format!("{op}/{}/{}", imp.name(), d.name());
            let coords: Vec<String> = pts
                .iter()
                .map(|e| format!("{:.1},{:.1}", sx(e.n as f64), sy(e.throughput().value)))
                .collect();
            let width = if imp == Impl::Copy { 3.5 } else { 2.0 };
            let class = if imp == Impl::Copy {
                "series bandwidth"
            } else {
                "series"
            };
            let _ = writeln!(
                o,
                "<polyline class=\"{class} impl-{} dtype-{}\" id=\"series-{}-{}-{}\" data-series=\"{}\" points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{width}\" stroke-dasharray=\"{}\" stroke-linejoin=\"round\"><title>{}</title></polyline>",
                imp.name(),
                d.name(),
                esc(op),
                imp.name(),
                d.name(),
                esc(&name),
                coords.join(" "),
                color(imp),
                dash(d),
                esc(&name)
            );
            for (e, c) in pts.iter().zip(&coords) {
                let (cx, cy) = c.split_once(',').unwrap_or(("0", "0"));
                let _ = writeln!(
                    o,
                    "<circle cx=\"{cx}\" cy=\"{cy}\" r=\"2.6\" fill=\"{}\"><title>{}: {:.3} ns/elem</title></circle>",
                    color(imp),
                    esc(&e.name()),
                    e.ns_per_element.value
                );
            }
        }
    }
    o.push_str("</g>\n");
}
