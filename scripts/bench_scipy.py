#!/usr/bin/env python3
"""scipy baseline for BENCHMARKS.md: the ops of the criterion benches, at n = 1M, one thread.

The same kind of data as `benches/common/mod.rs` (seeded, not the same generator): rotation
vectors with a uniform axis and angle uniform in [0, pi); unit quaternions, their exp, half of them
negated; their rotation matrices; points uniform in [-10, 10]^3; one pose for `apply`. Each op is
timed on float64 arrays and on the same data as float32 arrays (what a user holding f32 data passes
to scipy), median of --reps repetitions after one warm-up, in ns per element.

Setup (once, at the repository root; `.venv` is git-ignored):

    python3 -m venv .venv && .venv/bin/pip install numpy scipy

Run (one thread: scipy's loops are single-threaded, and BLAS is pinned to one thread too):

    .venv/bin/python scripts/bench_scipy.py [--n 1000000] [--reps 7] [--json FILE]

Prints a table and then the same figures as JSON (to FILE with --json, else to stdout):
`{"meta": {...}, "results": [{"op", "dtype", "n", "ns_per_element", "min", "max", "out_dtype"}]}`.
"""

import os

# Pin every BLAS/OpenMP pool to one thread before numpy loads.
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

try:
    from scipy.spatial.transform import RigidTransform  # scipy >= 1.16
except ImportError:  # pragma: no cover - older scipy
    RigidTransform = None

SEED = 0x5EED0001


def data(n):
    """Seeded float64 inputs: rotation vectors, quaternions [w, x, y, z], matrices, points."""
    rng = np.random.default_rng(SEED)
    axis = rng.normal(size=(n, 3))
    axis /= np.linalg.norm(axis, axis=1, keepdims=True)
    theta = rng.uniform(0.0, np.pi, size=(n, 1))
    rotvec = axis * theta
    half = 0.5 * theta
    quat = np.hstack([np.cos(half), np.sin(half) * axis])  # scalar first
    quat[rng.random(n) < 0.5] *= -1.0
    wxyz = quat
    xyzw = np.ascontiguousarray(quat[:, [1, 2, 3, 0]])
    mats = Rotation.from_quat(xyzw).as_matrix()
    points = rng.uniform(-10.0, 10.0, size=(n, 3))
    translations = rng.uniform(-5.0, 5.0, size=(n, 3))
    return {
        "rotvec": rotvec,
        "wxyz": wxyz,
        "xyzw": xyzw,
        "matrix": mats,
        "points": points,
        "translations": translations,
    }


def timeit(fn, reps):
    """Median, min and max seconds of `reps` calls after one warm-up; and the warm-up's result."""
    out = fn()
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), max(ts), out


def out_dtype(x):
    if isinstance(x, np.ndarray):
        return str(x.dtype)
    for attr in ("as_quat", "as_matrix"):
        if hasattr(x, attr):
            return str(np.asarray(getattr(x, attr)()).dtype)
    return "?"


def ops(d, dt):
    """(name, callable) pairs over the inputs cast to dtype `dt` (built outside the timing)."""
    rv = d["rotvec"].astype(dt)
    xyzw = d["xyzw"].astype(dt)
    wxyz = d["wxyz"].astype(dt)
    mats = d["matrix"].astype(dt)
    pts = d["points"].astype(dt)
    trans = d["translations"].astype(dt)
    rot = Rotation.from_quat(xyzw)
    rot2 = Rotation.from_rotvec(rv[::-1].copy())
    one = Rotation.from_quat(xyzw[12345])
    t_one = trans[999]
    res = [
        ("so3_exp (Rotation.from_rotvec)", lambda: Rotation.from_rotvec(rv)),
        # as_rotvec is timed on an existing Rotation: the log alone.
        ("so3_log (Rotation.as_rotvec)", lambda: rot.as_rotvec()),
        (
            "so3_log from quaternion arrays (from_quat(scalar_first).as_rotvec)",
            lambda: Rotation.from_quat(wxyz, scalar_first=True).as_rotvec(),
        ),
        ("quat_to_matrix (Rotation.as_matrix)", lambda: rot.as_matrix()),
        ("matrix_to_quat (Rotation.from_matrix)", lambda: Rotation.from_matrix(mats)),
        (
            "matrix_to_quat arrays (from_matrix(m).as_quat(scalar_first))",
            lambda: Rotation.from_matrix(mats).as_quat(scalar_first=True),
        ),
        ("rotate_points (one Rotation.apply)", lambda: one.apply(pts)),
        ("compose_rotations (Rotation * Rotation, elementwise)", lambda: rot * rot2),
    ]
    if RigidTransform is not None:
        tf_one = RigidTransform.from_components(t_one, one)
        tfs = RigidTransform.from_components(trans, rot)
        tfs2 = RigidTransform.from_components(trans[::-1].copy(), rot2)
        res += [
            ("transform_points (one RigidTransform.apply)", lambda: tf_one.apply(pts)),
            ("compose_poses (RigidTransform * RigidTransform, elementwise)", lambda: tfs * tfs2),
        ]
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--json", help="write the JSON here instead of stdout")
    a = ap.parse_args()

    d = data(a.n)
    results = []
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, n = {a.n}, median of {a.reps}, ns/element")
    print(f"| {'op':<66} | dtype in | out     | ns/elem | min    | max    |")
    print(f"|{'-' * 68}|----------|---------|---------|--------|--------|")
    for dt in (np.float64, np.float32):
        for name, fn in ops(d, dt):
            med, lo, hi, out = timeit(fn, a.reps)
            r = {
                "op": name,
                "dtype": np.dtype(dt).name,
                "n": a.n,
                "ns_per_element": med * 1e9 / a.n,
                "min": lo * 1e9 / a.n,
                "max": hi * 1e9 / a.n,
                "out_dtype": out_dtype(out),
            }
            results.append(r)
            print(
                f"| {name:<66} | {r['dtype']:<8} | {r['out_dtype']:<7} | {r['ns_per_element']:7.1f} "
                f"| {r['min']:6.1f} | {r['max']:6.1f} |",
                flush=True,
            )
    doc = {
        "meta": {
            "scipy": scipy.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "machine": platform.processor() or platform.machine(),
            "n": a.n,
            "reps": a.reps,
            "threads": 1,
        },
        "results": results,
    }
    if a.json:
        with open(a.json, "w") as f:
            json.dump(doc, f, indent=1)
        print(f"JSON written to {a.json}")
    else:
        print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
