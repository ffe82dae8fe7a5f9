"""rigid.ray over a multi-file Parquet dataset on a local Ray (2 CPUs): the per-batch commands
equal the CLI's output bit for bit, the grouped average equals `rigid average --group`, and the
distributed one-set average equals `rigid average` in 1 + iterations + 1 passes."""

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
    ray_data,
    run_cli,
    stage,
)

import rigid.ray as rr

POSE = "0.5,-1.25,3,0.8,0.2,-0.5,0.3"


def read(ray, path):
    return ray.data.read_parquet(str(path), override_num_blocks=4)


def test_transform_equals_the_cli(ray_data, dataset, cli, tmp_path):
    t0 = time.monotonic()
    d, _ = dataset
    got = rr.transform(read(ray_data, d), pose=POSE).to_arrow_refs()
    got = pa.concat_tables(ray_data.get(got))
    run_cli(cli, "transform", str(d), str(tmp_path / "t.parquet"), "--pose", POSE)
    assert_bitwise_equal(got, pq.read_table(tmp_path / "t.parquet"))
    stage("ray transform", t0)


def test_grouped_average_equals_the_cli(ray_data, dataset, cli, tmp_path):
    t0 = time.monotonic()
    d, _ = dataset
    out = rr.grouped_average(read(ray_data, d), "key", weight="w")
    got = pa.concat_tables(ray_data.get(out.to_arrow_refs())).sort_by("key")
    run_cli(cli, "average", str(d), str(tmp_path / "g.parquet"), "--group", "key", "--weight", "w")
    want = pq.read_table(tmp_path / "g.parquet")
    assert got.column("key").to_pylist() == want.column("key").to_pylist()
    assert_reports_close(got, want)
    stage("ray grouped average", t0)


def test_distributed_average_equals_the_cli(ray_data, dataset, cli, tmp_path):
    t0 = time.monotonic()
    d, _ = dataset
    passes = rr.RayPasses(read(ray_data, d).repartition(5), rr.QUAT_COLUMNS, "w", threads=1)
    assert len(passes.refs) >= 2
    r = rr.distributed.average(passes)
    run_cli(cli, "average", str(d), str(tmp_path / "a.parquet"), "--weight", "w")
    got = pa.table(
        {
            **{c: [float(v)] for c, v in zip(("qw", "qx", "qy", "qz"), r["average"])},
            "iterations": pa.array([r["iterations"]], pa.uint64()),
            "residual": [r["residual"]],
            "converged": [r["converged"]],
            "unique": [r["unique"]],
        }
    )
    assert_reports_close(got, pq.read_table(tmp_path / "a.parquet"))
    assert r["iterations"] >= 2
    assert r["passes"] == passes.count == 1 + r["iterations"] + 1
    stage(f"ray distributed average ({r['passes']} passes)", t0)


def test_worker_errors_name_block_and_row(ray_data, dataset, tmp_path):
    _, whole = dataset
    t = whole.slice(0, 3000)
    qx = t.column("qx").to_numpy().copy()
    qx[2500] = np.nan
    bad = t.set_column(t.schema.get_field_index("qx"), "qx", pa.array(qx))
    pq.write_table(bad, tmp_path / "bad.parquet")
    ds = ray_data.data.read_parquet(str(tmp_path / "bad.parquet")).repartition(3)
    with pytest.raises(ValueError, match=r"quaternion at row 2500 \(Ray block \d+, row \d+ of the block\)"):
        rr.average(ds)


def test_distributed_angle_mean_equals_the_local_mean(ray_data, dataset):
    t0 = time.monotonic()
    import rigid

    d, whole = dataset
    passes = rr.RayAnglePasses(read(ray_data, d).repartition(5), "x", "w", threads=1)
    assert len(passes.refs) >= 2
    r = rr.distributed.angle_mean(passes, start=2.0)
    local = rigid.average.angle_mean(
        whole.column("x").to_numpy(), whole.column("w").to_numpy(), start=2.0
    )
    assert abs(np.angle(np.exp(1j * (r["mean"] - local["mean"])))) <= 1e-12
    assert r["iterations"] == local["iterations"] >= 2
    assert abs(r["residual"] - local["residual"]) <= 1e-12
    assert r["converged"] == local["converged"]
    assert r["passes"] == passes.count == 1 + r["iterations"] + 1
    stage(f"ray distributed angle mean ({r['passes']} passes)", t0)
