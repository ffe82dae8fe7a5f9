"""rigid vs scipy's Rotation at 1M elements, f64, one thread; and the call overhead at 100.

Usage: python crates/rigid-py/bench/compare.py [--n 1000000] [--repeat 7]
Prints the median of `repeat` timings (time.perf_counter) per operation, in ms, and the ratio.
rigid runs with threads=1; scipy is single-threaded. Build the package with scripts/py_test.sh
(profile py-test) or pip install (release) first, and say which.
"""

import argparse
import os
import statistics
import time

import numpy as np
from scipy.spatial.transform import Rotation

import rigid


def median_ms(f, repeat):
    f()
    ts = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t)
    return 1e3 * statistics.median(ts)


def cases(n):
    rng = np.random.default_rng(0)
    rv = rng.normal(size=(n, 3))
    r = Rotation.from_rotvec(rv)
    q = r.as_quat(scalar_first=True)
    m = r.as_matrix()
    pts = rng.normal(size=(n, 3))
    one = r[0]
    q0 = q[0].copy()
    return [
        ("as_rotvec (quat -> rotvec)", lambda: r.as_rotvec(), lambda: rigid.quat.log(q, threads=1)),
        ("from_matrix (mat -> quat)", lambda: Rotation.from_matrix(m), lambda: rigid.quat.from_mats(m, threads=1)),
        ("from_rotvec (rotvec -> quat)", lambda: Rotation.from_rotvec(rv), lambda: rigid.quat.exp(rv, threads=1)),
        ("apply, one rotation, C points", lambda: one.apply(pts), lambda: rigid.points.rotate(q0, pts, threads=1)),
        ("apply, one rotation, F points", lambda: one.apply(pts),
         lambda f=np.asfortranarray(pts): rigid.points.rotate(q0, f, threads=1)),
        ("apply, N rotations", lambda: r.apply(pts), lambda: rigid.points.rotate(q, pts, threads=1)),
    ]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=7)
    a = ap.parse_args()
    print(f"load: {os.getloadavg()}")
    for n in (a.n, 100):
        print(f"\nN = {n}, float64, threads=1 (median of {a.repeat}, ms)")
        print(f"{'operation':34} {'scipy':>10} {'rigid':>10} {'ratio':>7}")
        for name, s, g in cases(n):
            ts, tg = median_ms(s, a.repeat), median_ms(g, a.repeat)
            print(f"{name:34} {ts:10.3f} {tg:10.3f} {ts / tg:7.1f}x")


if __name__ == "__main__":
    main()
