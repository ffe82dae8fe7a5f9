"""Engine figures for BENCHMARKS.md: rigid inside Spark and Ray against an identity map over the
same Parquet dataset, the local CLI on the same files, and the time per pass of the distributed
average.

    .venv/bin/python crates/rigid-py/bench/engines.py [--points 20000000] [--files 8]
        [--repeat 3] [--engines spark,ray] [--dir /tmp/rigid-engines-bench]

Writes the dataset once (x, y, z float64 and qw..qz; kept in --dir), then for each engine:
`transform` (rigid per Arrow batch, threads=1 per task) vs an identity function of the same
shape, each run ending in a count of the rows (Spark: `mapInArrow(...).write.format("noop")`;
Ray: `map_batches(...).materialize()`), and the distributed average's passes. The CLI
(RIGID_CLI or target/debug/rigid; use a release build for figures) transforms the files into
a Parquet dataset. Prints the medians of --repeat runs, the command and `uptime`.
"""

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

POSE = "0.5,-1.25,3,0.8,0.2,-0.5,0.3"


def write_dataset(d: Path, points: int, files: int) -> None:
    if d.exists() and len(list(d.glob("*.parquet"))) == files:
        return
    d.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(0)
    per = points // files
    for i in range(files):
        n = per if i < files - 1 else points - per * (files - 1)
        q = np.array([0.8, 0.2, -0.5, 0.3]) + 0.1 * rng.normal(size=(n, 4))
        t = pa.table(
            {
                "x": rng.normal(size=n),
                "y": rng.normal(size=n),
                "z": rng.normal(size=n),
                "qw": q[:, 0],
                "qx": q[:, 1],
                "qy": q[:, 2],
                "qz": q[:, 3],
            }
        )
        pq.write_table(t, d / f"part-{i:03}.parquet", row_group_size=1 << 20, compression="none")


def median_time(f, repeat: int) -> float:
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def bench_spark(d: Path, repeat: int) -> dict:
    from pyspark.sql import SparkSession

    import rigid.spark as rs

    os.environ["PYSPARK_PYTHON"] = sys.executable

    spark = (
        SparkSession.builder.master("local[2]")
        .config("spark.ui.enabled", "false")
        .config("spark.driver.host", "127.0.0.1")
        .config("spark.driver.bindAddress", "127.0.0.1")
        .config("spark.driver.memory", "2g")
        .getOrCreate()
    )
    df = spark.read.parquet(str(d)).select("x", "y", "z")
    schema = rs.output_schema(df.schema, "transform", pose=POSE)
    fn = rs.transform_fn(pose=POSE)

    def identity(batches):
        yield from batches

    # Warm-up: the JVM's JIT and the Python workers start on the first job.
    df.mapInArrow(identity, df.schema).write.format("noop").mode("overwrite").save()
    out = {
        "spark identity mapInArrow": median_time(
            lambda: df.mapInArrow(identity, df.schema).write.format("noop").mode("overwrite").save(),
            repeat,
        ),
        "spark transform mapInArrow": median_time(
            lambda: df.mapInArrow(fn, schema).write.format("noop").mode("overwrite").save(),
            repeat,
        ),
    }
    q = spark.read.parquet(str(d)).select("qw", "qx", "qy", "qz").cache()
    q.count()
    passes = rs.SparkPasses(q, rs.QUAT_COLUMNS, None, threads=1)
    t0 = time.perf_counter()
    r = rs.distributed.average(passes)
    out["spark distributed average, per pass"] = (time.perf_counter() - t0) / r["passes"]
    out["spark distributed average passes"] = r["passes"]
    spark.stop()
    return out


def bench_ray(d: Path, repeat: int) -> dict:
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray

    import rigid.ray as rr

    ray.init(num_cpus=2, object_store_memory=1 << 30, include_dashboard=False, log_to_driver=False)
    ray.data.DataContext.get_current().enable_progress_bars = False
    ds = ray.data.read_parquet(str(d), columns=["x", "y", "z"])
    fn = rr.transform_fn(pose=POSE)
    ds.map_batches(lambda b: b, batch_format="pyarrow").materialize()  # warm-up
    out = {
        "ray identity map_batches": median_time(
            lambda: ds.map_batches(lambda b: b, batch_format="pyarrow").materialize(), repeat
        ),
        "ray transform map_batches": median_time(
            lambda: ds.map_batches(fn, batch_format="pyarrow").materialize(), repeat
        ),
    }
    q = ray.data.read_parquet(str(d), columns=["qw", "qx", "qy", "qz"])
    passes = rr.RayPasses(q, rr.QUAT_COLUMNS, None, threads=1)
    t0 = time.perf_counter()
    r = rr.distributed.average(passes)
    out["ray distributed average, per pass"] = (time.perf_counter() - t0) / r["passes"]
    out["ray distributed average passes"] = r["passes"]
    ray.shutdown()
    return out


def bench_cli(d: Path, repeat: int) -> dict:
    cli = os.environ.get("RIGID_CLI", "target/debug/rigid")
    dst = d.parent / "cli-out"

    def run():
        subprocess.run(
            [cli, "--quiet", "--threads", "2", "transform", str(d), str(dst), "--pose", POSE],
            check=True,
        )
        subprocess.run(["rm", "-rf", str(dst)], check=True)

    return {f"cli transform ({cli}, 2 threads, Parquet dataset out)": median_time(run, repeat)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=20_000_000)
    ap.add_argument("--files", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--engines", default="spark,ray,cli")
    ap.add_argument("--dir", default="/tmp/rigid-engines-bench")
    a = ap.parse_args()
    d = Path(a.dir) / f"points-{a.points}"
    t0 = time.perf_counter()
    write_dataset(d, a.points, a.files)
    print(f"dataset {d}: {a.points} points, {a.files} files ({time.perf_counter() - t0:.1f} s)")
    print("command:", " ".join([sys.executable, *sys.argv]))
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())
    for e in a.engines.split(","):
        r = {"spark": bench_spark, "ray": bench_ray, "cli": bench_cli}[e](d, a.repeat)
        for k, v in r.items():
            unit = "" if "passes" in k and "per pass" not in k else " s"
            print(f"{k}: {v:.3f}{unit}" if unit else f"{k}: {v}")
    print("uptime:", subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip())


if __name__ == "__main__":
    main()
