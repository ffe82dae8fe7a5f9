#!/usr/bin/env python3
"""Turns one criterion run of `benches/` (and optionally a scripts/bench_scipy.py JSON) into the
tables of BENCHMARKS.md: ns per element per op/dtype/n/threads for rigid and each baseline, the
ratios, and the goals of the batch-engine issue with PASS/MISS.

    cargo bench --bench points && cargo bench --bench rotations
    python3 scripts/bench_table.py [--criterion target/criterion ...] [--scipy scipy.json] [--json out.json]

Reads criterion's per-benchmark `new/benchmark.json` and `new/estimates.json` (the median of the
samples, and its median absolute deviation as the noise figure). Standard library only.
"""

import argparse
import json
import os
import re
import sys

IMPLS = ["rigid", "glam", "glam_mat3", "nalgebra", "scalar", "copy"]
OPS = [
    "transform_points",
    "transform_points_in_place",
    "so3_exp",
    "so3_log",
    "quat_to_matrix",
    "matrix_to_quat",
]
ID = re.compile(r"^(?P<op>[^/]+)/(?P<imp>[^/]+)/(?P<dt>f32|f64)/n=(?P<n>\d+)/(?P<t>\d+)T$")


def load(root):
    """{(op, dt, n, threads): {impl: (ns_per_elem, mad_ns_per_elem)}}"""
    res = {}
    for dirpath, _dirs, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "benchmark.json" not in files:
            continue
        with open(os.path.join(dirpath, "benchmark.json")) as f:
            b = json.load(f)
        m = ID.match(b["full_id"])
        if not m:
            continue
        with open(os.path.join(dirpath, "estimates.json")) as f:
            e = json.load(f)
        n = int(m["n"])
        med = e["median"]["point_estimate"] / n
        mad = e["median_abs_dev"]["point_estimate"] / n
        res.setdefault((m["op"], m["dt"], n, int(m["t"])), {})[m["imp"]] = (med, mad)
    return res


def fmt(x):
    if x is None:
        return "—"
    return f"{x:.2f}" if x < 100 else f"{x:.0f}"


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def table(res):
    keys = sorted(res, key=lambda k: (OPS.index(k[0]) if k[0] in OPS else 99, k[1], k[2], k[3]))
    out = [
        "| op | dtype | n | threads | rigid | glam | glam_mat3 | nalgebra | scalar | copy "
        "| glam / rigid | rigid / copy |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for k in keys:
        r = res[k]
        v = {i: (r[i][0] if i in r else None) for i in IMPLS}
        gr = ratio(v["glam"], v["rigid"])
        rc = ratio(v["rigid"], v["copy"])
        out.append(
            f"| {k[0]} | {k[1]} | {k[2]:,} | {k[3]} | "
            + " | ".join(fmt(v[i]) for i in IMPLS)
            + f" | {fmt(gr)}{'×' if gr else ''} | {fmt(rc)}{'×' if rc else ''} |"
        )
    return "\n".join(out)


def get(res, op, dt, n, t, imp):
    r = res.get((op, dt, n, t), {})
    return r[imp][0] if imp in r else None


def goals(res, scipy):
    threads = sorted({k[3] for k in res})
    tall = max(threads) if threads else 1
    lines = []

    def goal(name, value, target, ge=True, why=""):
        if value is None:
            lines.append(f"| {name} | not measured | {'≥' if ge else '≤'} {target} | — |")
            return
        ok = value >= target if ge else value <= target
        digits = 3 if abs(value - target) < 0.01 else 2
        lines.append(
            f"| {name} | {value:.{digits}f}× | {'≥' if ge else '≤'} {target}× | {'PASS' if ok else 'MISS'} |"
        )

    lines.append("| goal | measured | target | |")
    lines.append("|---|---:|---:|---|")
    big = 50_000_000
    for op in OPS:
        for dt in ("f32", "f64"):
            goal(
                f"bandwidth: {op} {dt}, n=50M, {tall}T: rigid / copy",
                ratio(get(res, op, dt, big, tall, "rigid"), get(res, op, dt, big, tall, "copy")),
                1.25,
                ge=False,
            )
    for op, dt, tgt in [
        ("so3_exp", "f32", 8),
        ("so3_log", "f32", 10),
        ("so3_exp", "f64", 4),
        ("so3_log", "f64", 4),
    ]:
        goal(
            f"compute: {op} {dt}, n=1M, 1T: glam / rigid",
            ratio(get(res, op, dt, 1_000_000, 1, "glam"), get(res, op, dt, 1_000_000, 1, "rigid")),
            tgt,
        )
    for dt in ("f32", "f64"):
        for t in threads:
            goal(
                f"compute: transform_points {dt}, n=50M, {t}T: glam `Quat*Vec3` / rigid",
                ratio(
                    get(res, "transform_points", dt, big, t, "glam"),
                    get(res, "transform_points", dt, big, t, "rigid"),
                ),
                2,
            )
    if scipy:
        sp = {(r["op"].split(" ")[0], r["dtype"]): r["ns_per_element"] for r in scipy["results"]}
        for op, sop, dt, sdt, tgt in [
            ("so3_exp", "so3_exp", "f32", "float32", 20),
            ("so3_log", "so3_log", "f32", "float32", 100),
            ("so3_exp", "so3_exp", "f64", "float64", 8),
            ("so3_log", "so3_log", "f64", "float64", 50),
            ("matrix_to_quat", "matrix_to_quat", "f64", "float64", 50),
        ]:
            goal(
                f"scipy: {op} {dt}, n=1M, 1T: scipy / rigid",
                ratio(sp.get((sop, sdt)), get(res, op, dt, 1_000_000, 1, "rigid")),
                tgt,
            )
        goal("scipy: compose_poses f64, n=1M, 1T: scipy / rigid", None, 50)
    for op in ("so3_exp", "so3_log", "quat_to_matrix", "matrix_to_quat"):
        for dt in ("f32", "f64"):
            goal(
                f"parallel: {op} {dt}, n=1M: rigid 1T / rigid {tall}T",
                ratio(
                    get(res, op, dt, 1_000_000, 1, "rigid"),
                    get(res, op, dt, 1_000_000, tall, "rigid"),
                ),
                1.8,
            )
    for dt in ("f32", "f64"):
        for n in (1_000_000, big):
            goal(
                f"(machine) copy {dt} n={n:,} (transform traffic): 1T / {tall}T",
                ratio(
                    get(res, "transform_points", dt, n, 1, "copy"),
                    get(res, "transform_points", dt, n, tall, "copy"),
                ),
                1.8,
            )
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--criterion",
        action="append",
        help="criterion output directory (repeatable; default target/criterion)",
    )
    ap.add_argument("--scipy", help="JSON written by scripts/bench_scipy.py --json")
    ap.add_argument("--json", help="also write {id: [ns_per_elem, mad]} here")
    a = ap.parse_args()
    dirs = a.criterion or ["target/criterion"]
    res = {}
    for d in dirs:
        for k, v in load(d).items():
            res.setdefault(k, {}).update(v)
    if not res:
        sys.exit(f"no criterion results under {dirs}")
    scipy = None
    if a.scipy:
        with open(a.scipy) as f:
            scipy = json.load(f)
    print("ns per element (median of the criterion samples)\n")
    print(table(res))
    print()
    print(goals(res, scipy))
    if a.json:
        flat = {
            f"{op}/{imp}/{dt}/n={n}/{t}T": list(v)
            for (op, dt, n, t), r in res.items()
            for imp, v in r.items()
        }
        with open(a.json, "w") as f:
            json.dump(flat, f, indent=1, sort_keys=True)


if __name__ == "__main__":
    main()
