"""Engine fixtures of the Spark and Ray tests (imported by test_spark.py / test_ray.py).

Each engine starts once per pytest session (local, 2 cores, bound to 127.0.0.1, no UI or
dashboard); an engine that cannot start FAILS the test with the reason. The data is a
multi-file Parquet dataset written once per session, and the `rigid` command the outputs are
compared with is RIGID_TEST_CLI (scripts/py_test.sh sets it to target/debug/rigid).
Stage times are printed (pytest -s shows them; --durations lists the slowest).
"""

import os
import subprocess
import sys
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

#: Rows of each file of the dataset (odd sizes; batches of 1000 rows in Spark).
FILE_ROWS = (4001, 2999, 7, 5003)
GROUPS = 37


def stage(name, t0):
    print(f"\n== {name}: {time.monotonic() - t0:.1f} s", file=sys.stderr)


def make_table(n, seed, dtype=np.float64):
    rng = np.random.default_rng(seed)
    center = np.array([0.8, 0.2, -0.5, 0.3])
    q = center + 0.15 * rng.normal(size=(n, 4))
    q[::5] *= -1  # either sign
    pa_t = pa.float32() if dtype == np.float32 else pa.float64()
    cols = {
        "key": pa.array(rng.integers(0, GROUPS, n), pa.int64()),
        "x": pa.array(rng.normal(size=n).astype(dtype), pa_t),
        "y": pa.array(rng.normal(size=n).astype(dtype), pa_t),
        "z": pa.array(rng.normal(size=n).astype(dtype), pa_t),
        "qw": pa.array(q[:, 0].astype(dtype), pa_t),
        "qx": pa.array(q[:, 1].astype(dtype), pa_t),
        "qy": pa.array(q[:, 2].astype(dtype), pa_t),
        "qz": pa.array(q[:, 3].astype(dtype), pa_t),
        "w": pa.array(rng.uniform(0.0, 2.0, n).astype(dtype), pa_t),
    }
    return pa.table(cols)


@pytest.fixture(scope="session")
def cli():
    """The `rigid` command (RIGID_TEST_CLI) the engines' outputs are compared with."""
    path = os.environ.get("RIGID_TEST_CLI")
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"RIGID_TEST_CLI={path!r} is not an executable rigid (run scripts/py_test.sh)")
    return path


def assert_bitwise_equal(got, want, key="id"):
    """Two tables with the same columns, rows matched by `key`, values equal bit for bit."""
    got = got.sort_by(key)
    want = want.sort_by(key)
    assert got.column_names == want.column_names
    assert got.num_rows == want.num_rows
    for name in want.column_names:
        g = got.column(name).to_numpy()
        w = want.column(name).to_numpy()
        if w.dtype.kind == "f":
            assert g.dtype == w.dtype, name
            assert np.array_equal(g.view(f"u{g.itemsize}"), w.view(f"u{w.itemsize}")), name
        else:
            assert np.array_equal(g, w), name


def assert_reports_close(got, want, tol=1e-12):
    """Average reports (one row per group, or one row), rows in the same order."""
    assert got.num_rows == want.num_rows
    q = np.column_stack([got.column(c).to_numpy() for c in ("qw", "qx", "qy", "qz")])
    p = np.column_stack([want.column(c).to_numpy() for c in ("qw", "qx", "qy", "qz")])
    assert np.abs(q - p).max() <= tol
    for c in ("iterations", "converged", "unique"):
        assert got.column(c).to_pylist() == want.column(c).to_pylist(), c
    r = np.abs(got.column("residual").to_numpy() - want.column("residual").to_numpy())
    assert r.max() <= tol


def run_cli(cli, *args):
    r = subprocess.run([cli, "--quiet", *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


@pytest.fixture(scope="session")
def dataset(tmp_path_factory):
    """A directory of 4 Parquet files (row groups of 1000 rows), float64, and the whole table."""
    d = tmp_path_factory.mktemp("engines") / "points"
    d.mkdir()
    tables = []
    first = 0
    for i, n in enumerate(FILE_ROWS):
        t = make_table(n, 100 + i)
        t = t.add_column(0, "id", pa.array(np.arange(first, first + n), pa.int64()))
        first += n
        pq.write_table(t, d / f"part-{i}.parquet", row_group_size=1000)
        tables.append(t)
    return d, pa.concat_tables(tables)


@pytest.fixture(scope="session")
def spark(cli):
    t0 = time.monotonic()
    os.environ["PYSPARK_PYTHON"] = sys.executable
    os.environ["PYSPARK_DRIVER_PYTHON"] = sys.executable
    try:
        from pyspark.sql import SparkSession

        s = (
            SparkSession.builder.master("local[2]")
            .appName("rigid-tests")
            .config("spark.ui.enabled", "false")
            .config("spark.driver.host", "127.0.0.1")
            .config("spark.driver.bindAddress", "127.0.0.1")
            .config("spark.sql.shuffle.partitions", "4")
            .config("spark.default.parallelism", "2")
            .config("spark.sql.execution.arrow.maxRecordsPerBatch", "1000")
            .config("spark.sql.files.maxPartitionBytes", str(256 * 1024))
            .getOrCreate()
        )
        s.range(1).collect()
    except Exception as e:  # noqa: BLE001 - the reason is the test's failure message
        pytest.fail(f"Spark cannot start: {type(e).__name__}: {e}")
    stage("Spark started", t0)
    yield s
    s.stop()


@pytest.fixture(scope="session")
def ray_data(cli):
    t0 = time.monotonic()
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    try:
        import ray

        ray.init(
            num_cpus=2,
            object_store_memory=200 * 1024 * 1024,
            include_dashboard=False,
            log_to_driver=False,
        )
        import ray.data

        ray.data.DataContext.get_current().enable_progress_bars = False
    except Exception as e:  # noqa: BLE001
        pytest.fail(f"Ray cannot start: {type(e).__name__}: {e}")
    stage("Ray started", t0)
    yield ray
    ray.shutdown()
