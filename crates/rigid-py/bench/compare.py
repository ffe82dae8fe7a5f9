"""rigid vs scipy's Rotation at 1M elements (f64, one thread, C and F order), the call overhead
against the same kernel called from Rust (on SoA columns, and on interleaved records: the
ratio C/il is a C-ordered call with out= over the interleaved kernel on the same layout), the
fixed cost of a call at 100 elements, and
`points.transform` at 10M points against numpy and Open3D.

Usage: python crates/rigid-py/bench/compare.py [--n 1000000] [--repeat 7] [--points 10000000]
Prints medians of `repeat` timings (time.perf_counter) in ms, and ratios. rigid runs with
threads=1 (scipy and numpy's matmul here are single-threaded; BLAS is pinned to one thread).
Build the package with the release profile first (RIGID_PY_PROFILE=release scripts/py_test.sh,
or maturin build --release) and say which. `uptime` is printed with the results.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial.transform import Rotation  # noqa: E402

import rigid  # noqa: E402
from rigid import _rigid  # noqa: E402


def median_ms(f, repeat):
    f()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return 1e3 * statistics.median(ts)


def per_call_us(f, repeat, calls=2000):
    """The median over `repeat` batches of the mean time of one call, in µs."""
    f()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(calls):
            f()
        ts.append((time.perf_counter() - t) / calls)
    return 1e6 * statistics.median(ts)


def data(n):
    rng = np.random.default_rng(0)
    rv = rng.normal(size=(n, 3))
    r = Rotation.from_rotvec(rv)
    return rv, r, r.as_quat(scalar_first=True), r.as_matrix(), rng.normal(size=(n, 3))


def rng_points(n):
    return np.random.default_rng(5).normal(size=(n, 3))


def scipy_table(n, repeat):
    rv, r, q, m, pts = data(n)
    one, q0 = r[0], q[0].copy()
    F = np.asfortranarray
    rows = [
        ("as_rotvec (quat.log)", lambda: r.as_rotvec(), rigid.quat.log, q),
        ("from_matrix (quat.from_mats)", lambda: Rotation.from_matrix(m), rigid.quat.from_mats, m),
        ("from_rotvec (quat.exp)", lambda: Rotation.from_rotvec(rv), rigid.quat.exp, rv),
        ("apply, one rotation (points.rotate)", lambda: one.apply(pts),
         lambda x, threads: rigid.points.rotate(q0, x, threads=threads), pts),
        ("apply, N rotations (points.rotate)", lambda: r.apply(pts),
         lambda x, threads: rigid.points.rotate(q, x, threads=threads), pts),
    ]
    print(f"\nN = {n}, float64, one thread (median of {repeat}, ms)")
    print(f"| operation | scipy | rigid C | × | rigid F | × |")
    print("|---|---:|---:|---:|---:|---:|")
    for name, s, g, x in rows:
        fx = F(x)
        ts = median_ms(s, repeat)
        tc = median_ms(lambda: g(x, threads=1), repeat)
        tf = median_ms(lambda: g(fx, threads=1), repeat)
        print(f"| {name} | {ts:.2f} | {tc:.2f} | {ts / tc:.1f} | {tf:.2f} | {ts / tf:.1f} |")


def overhead_table(n, repeat):
    rv, r, q, m, pts = data(n)
    q0 = np.array([0.9, 0.1, -0.3, 0.2])
    q0 /= np.linalg.norm(q0)
    q2 = Rotation.random(n, random_state=4).as_quat(scalar_first=True)
    poses = np.column_stack([rng_points(n), q2])
    F = np.asfortranarray

    fs = {id(q2): F(q2), id(poses): F(poses)}

    def like(x, a):
        """The second operand `a` in the memory order of the first, `x` (F copies made once)."""
        return a if x.flags.c_contiguous else fs[id(a)]

    # (name, kernel timed from Rust on SoA columns, binding (x, out), its first input, output
    # element shape, the interleaved kernel timed from Rust)
    rows = [
        ("quat.log", "quat.log", lambda x, o=None: rigid.quat.log(x, out=o, threads=1), q, (3,),
         "quat.log_interleaved"),
        ("quat.exp", "quat.exp", lambda x, o=None: rigid.quat.exp(x, out=o, threads=1), rv, (4,),
         "quat.exp_interleaved"),
        ("quat.from_mats", "quat.from_mats",
         lambda x, o=None: rigid.quat.from_mats(x, out=o, threads=1), m, (4,),
         "quat.from_mats_interleaved"),
        ("so3.from_quats (to_mats)", "quat.to_mats",
         lambda x, o=None: rigid.so3.from_quats(x, out=o, threads=1), q, (3, 3),
         "quat.to_mats_interleaved"),
        ("quat.compose", "quat.compose",
         lambda x, o=None: rigid.quat.compose(x, like(x, q2), out=o, threads=1), q, (4,),
         "quat.compose_interleaved"),
        ("points.rotate (one quat)", "quat.act_one",
         lambda x, o=None: rigid.points.rotate(q0, x, out=o, threads=1), pts, (3,),
         "quat.act_one_interleaved"),
        ("points.rotate (N quats)", "quat.act",
         lambda x, o=None: rigid.points.rotate(like(x, q2), x, out=o, threads=1), pts, (3,),
         "quat.act_interleaved"),
        ("points.transform (N poses)", "se3.act",
         lambda x, o=None: rigid.points.transform(like(x, poses), x, out=o, threads=1), pts,
         (3,), "se3.act_interleaved"),
    ]
    print(f"\nCall overhead at N = {n}: the binding vs the same f64 kernel called from Rust on one "
          f"thread on SoA columns and on interleaved records (median of {repeat}, ms; ×: binding "
          f"/ Rust SoA; C/il: binding C, out= / Rust interleaved)")
    print("| kernel | Rust SoA | binding F | × | binding F, out= | × | binding C | × | "
          "binding C, out= | × | Rust interleaved | C/il |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for name, op, g, x, k, il in rows:
        rust = 1e3 * _rigid._time_kernel(op, n, repeat)
        fx = F(x)
        of, oc = np.empty((n, *k), order="F"), np.empty((n, *k))
        tf = median_ms(lambda: g(fx), repeat)
        tfo = median_ms(lambda: g(fx, of), repeat)
        tc = median_ms(lambda: g(x), repeat)
        tco = median_ms(lambda: g(x, oc), repeat)
        ti = 1e3 * _rigid._time_kernel(il, n, repeat)
        cells = " | ".join(f"{t:.2f} | {t / rust:.2f}" for t in (tf, tfo, tc, tco))
        print(f"| {name} | {rust:.2f} | {cells} | {ti:.2f} | {tco / ti:.2f} |")
    print(f"\nFixed cost per call at N = 100 (µs, mean of 2000 calls, median of {repeat} batches)")
    print("| call | rigid C | rigid F | Rust kernel | scipy |")
    print("|---|---:|---:|---:|---:|")
    rv, r, q, m, pts = data(100)
    cases = [
        ("quat.log", "quat.log", lambda x: rigid.quat.log(x), q, lambda: r.as_rotvec()),
        ("quat.exp", "quat.exp", lambda x: rigid.quat.exp(x), rv, lambda: Rotation.from_rotvec(rv)),
        ("quat.from_mats", "quat.from_mats", lambda x: rigid.quat.from_mats(x), m,
         lambda: Rotation.from_matrix(m)),
    ]
    for name, op, g, x, s in cases:
        fx = F(x)
        rust = 1e6 * _rigid._time_kernel(op, 100, 2001)
        print(f"| {name} | {per_call_us(lambda: g(x), repeat):.2f} | "
              f"{per_call_us(lambda: g(fx), repeat):.2f} | {rust:.2f} | {per_call_us(s, repeat):.2f} |")


def points_table(n, repeat):
    rng = np.random.default_rng(1)
    pts = rng.normal(size=(n, 3))
    r = Rotation.random(random_state=2)
    R, t = r.as_matrix(), np.array([1.0, -2.0, 0.5])
    pose = np.r_[t, r.as_quat(scalar_first=True)]
    cases = [
        ("numpy P @ R.T + t", lambda: pts @ R.T + t),
        ("rigid.points.transform, threads=1", lambda: rigid.points.transform(pose, pts, threads=1)),
        ("rigid.points.transform, threads=None", lambda: rigid.points.transform(pose, pts)),
    ]
    try:
        import open3d as o3d

        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(pts))
        cases.append(("Open3D PointCloud.transform (in place)", lambda: pc.transform(T)))
    except Exception as e:  # noqa: BLE001 - report why the row is missing
        print(f"\n(Open3D not measured: {type(e).__name__}: {e})")
    print(f"\npoints.transform at N = {n} C-ordered f64 points (median of {repeat}, ms)")
    print("| implementation | ms | vs numpy |")
    print("|---|---:|---:|")
    base = None
    for name, f in cases:
        ms = median_ms(f, repeat)
        base = base or ms
        print(f"| {name} | {ms:.1f} | {base / ms:.1f}× |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--points", type=int, default=10_000_000)
    a = ap.parse_args()
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    scipy_table(a.n, a.repeat)
    overhead_table(a.n, a.repeat)
    points_table(a.points, a.repeat)
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())


if __name__ == "__main__":
    main()
