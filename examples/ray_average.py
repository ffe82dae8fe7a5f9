"""The average rotation of a Parquet dataset with Ray Data: per group, and over the whole set.

    python examples/ray_average.py IN_DIR [GROUP_COLUMN] [WEIGHT_COLUMN]

The quaternions are the columns qw, qx, qy, qz (CONVENTIONS.md "Arrow columns"). The one-set
average runs as passes (1 moment pass, one per iteration, 1 residual pass), each one Ray task
per block, summed on the driver; it equals `rigid average IN OUT` to rounding. Every worker needs
the `rigid` package: `ray.init(runtime_env={"pip": ["rigid-motion"]})` or the wheel's path (see
the README, "Scale-out").
"""

import sys

import ray

import rigid.ray


def main(src: str, group: str | None = None, weight: str | None = None) -> None:
    ray.init()
    ds = ray.data.read_parquet(src)
    r = rigid.ray.average(ds, weight=weight)
    print(
        f"average (w, x, y, z) {r['average']}: {r['iterations']} iterations, residual "
        f"{r['residual']:.3g}, converged {r['converged']}, unique {r['unique']}, "
        f"{r['passes']} passes"
    )
    if group:
        for row in rigid.ray.grouped_average(ds, group, weight=weight).iter_rows():
            print(row)


if __name__ == "__main__":
    if not 2 <= len(sys.argv) <= 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
