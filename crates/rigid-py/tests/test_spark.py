"""rigid.spark over a multi-file Parquet dataset in Spark local mode: the per-batch commands
equal the CLI's output bit for bit, the grouped average equals `rigid average --group`, and the
distributed one-set average equals `rigid average` in 1 + iterations + 1 jobs."""

import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest_engines import (  # noqa: F401 - fixtures
    assert_bitwise_equal,
    assert_reports_close,
    cli,
    dataset,
    run_cli,
    spark,
    stage,
)

import rigid.spark as rs

POSE = "0.5,-1.25,3,0.8,0.2,-0.5,0.3"


def test_transform_equals_the_cli(spark, dataset, cli, tmp_path):
    t0 = time.monotonic()
    d, _ = dataset
    df = spark.read.parquet(str(d))
    assert df.rdd.getNumPartitions() >= 2
    got = rs.transform(df, pose=POSE).toArrow()
    run_cli(cli, "transform", str(d), str(tmp_path / "t.parquet"), "--pose", POSE)
    assert_bitwise_equal(got, pq.read_table(tmp_path / "t.parquet"))
    # The schema Spark is given is the one the batches have.
    assert rs.output_schema(df.schema, "transform", pose=POSE) == rs.transform(df, pose=POSE).schema
    stage("spark transform", t0)


def test_convert_equals_the_cli(spark, dataset, cli, tmp_path):
    d, _ = dataset
    df = spark.read.parquet(str(d))
    got = rs.convert(df, to="matrix").toArrow()
    run_cli(cli, "convert", str(d), str(tmp_path / "c.parquet"), "--to", "matrix")
    assert_bitwise_equal(got, pq.read_table(tmp_path / "c.parquet"))


def test_grouped_average_equals_the_cli(spark, dataset, cli, tmp_path):
    t0 = time.monotonic()
    d, _ = dataset
    df = spark.read.parquet(str(d))
    got = rs.grouped_average(df, "key", weight="w").toArrow().sort_by("key")
    run_cli(cli, "average", str(d), str(tmp_path / "g.parquet"), "--group", "key", "--weight", "w")
    want = pq.read_table(tmp_path / "g.parquet")
    assert got.column("key").to_pylist() == want.column("key").to_pylist()
    assert_reports_close(got, want)
    stage("spark grouped average", t0)


def test_distributed_average_equals_the_cli_in_one_job_per_pass(spark, dataset, cli, tmp_path):
    t0 = time.monotonic()
    weight = "w"
    d, _ = dataset
    df = spark.read.parquet(str(d))
    passes = rs.SparkPasses(df, rs.QUAT_COLUMNS, weight, threads=1)
    jobs_before = len(spark.sparkContext.statusTracker().getJobIdsForGroup())
    r = rs.distributed.average(passes)
    jobs = len(spark.sparkContext.statusTracker().getJobIdsForGroup()) - jobs_before
    args = ["--weight", weight] if weight else []
    run_cli(cli, "average", str(d), str(tmp_path / "a.parquet"), *args)
    want = pq.read_table(tmp_path / "a.parquet")
    got = pa.table(
        {
            **{c: [float(v)] for c, v in zip(("qw", "qx", "qy", "qz"), r["average"])},
            "iterations": pa.array([r["iterations"]], pa.uint64()),
            "residual": [r["residual"]],
            "converged": [r["converged"]],
            "unique": [r["unique"]],
        }
    )
    assert_reports_close(got, want)
    assert r["iterations"] >= 2
    assert r["passes"] == passes.count == 1 + r["iterations"] + 1
    assert jobs == passes.count, (jobs, passes.count)
    stage(f"spark distributed average ({r['passes']} passes)", t0)


def test_worker_errors_name_partition_and_row(spark, dataset, tmp_path):
    d, whole = dataset
    t = whole.slice(0, 3000)
    qx = t.column("qx").to_numpy().copy()
    qx[2500] = np.nan
    bad = t.set_column(t.schema.get_field_index("qx"), "qx", pa.array(qx))
    pq.write_table(bad, tmp_path / "bad.parquet", row_group_size=1000)
    df = spark.read.parquet(str(tmp_path / "bad.parquet"))
    with pytest.raises(ValueError, match=r"quaternion at row 2500 \(Spark partition \d+, row \d+ of the partition\)"):
        rs.average(df)
    x = t.column("x").to_pylist()
    x[1700] = None
    nulls = t.set_column(t.schema.get_field_index("x"), "x", pa.array(x, pa.float64()))
    pq.write_table(nulls, tmp_path / "nulls.parquet", row_group_size=1000)
    df = spark.read.parquet(str(tmp_path / "nulls.parquet"))
    with pytest.raises(Exception, match=r"(?s)Spark partition \d+, batch \d+ \(first row \d+ of the partition\):.*null"):
        rs.transform(df, pose=POSE).collect()


def test_distributed_angle_mean_equals_the_local_mean(spark, dataset):
    t0 = time.monotonic()
    from pyspark.sql import functions as F

    import rigid

    d, whole = dataset
    # Angles spread over several turns (x · 3 radians): the mean needs several iterations.
    df = spark.read.parquet(str(d)).withColumn("a", F.col("x") * 3.0)
    assert df.rdd.getNumPartitions() >= 2
    passes = rs.SparkAnglePasses(df, "a", "w", threads=1)
    r = rs.distributed.angle_mean(passes)
    a = whole.column("x").to_numpy() * 3.0
    local = rigid.average.angle_mean(a, whole.column("w").to_numpy())
    assert abs(np.angle(np.exp(1j * (r["mean"] - local["mean"])))) <= 1e-12
    assert r["iterations"] == local["iterations"] >= 2
    assert abs(r["residual"] - local["residual"]) <= 1e-12
    assert r["converged"] == local["converged"]
    assert r["passes"] == passes.count == 1 + r["iterations"] + 1
    assert rs.angle_mean(df, "a", "w")["mean"] == r["mean"]
    # The row of the DataFrame in partition order (Spark packs files by size, not by name).
    row = df.select("id").toArrow().column("id").to_pylist().index(5000)
    bad = df.withColumn("a", F.when(F.col("id") == 5000, float("nan")).otherwise(F.col("a")))
    with pytest.raises(ValueError, match=rf"angle at row {row} \(Spark partition \d+, row \d+ of the partition\) is NaN"):
        rs.angle_mean(bad, "a")
    stage(f"spark distributed angle mean ({r['passes']} passes)", t0)
