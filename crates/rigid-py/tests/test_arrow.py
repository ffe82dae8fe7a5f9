"""rigid.arrow: the CLI's commands over Arrow tables, equal to the `rigid` binary bit for bit.

Each comparison writes the input with pyarrow to an Arrow IPC file, runs the `rigid` binary on
it, reads its output back with pyarrow and compares it with the function's result (schema, and
every value by its bits, so NaN rows count too).

The binary: $RIGID_TEST_CLI when set (scripts/py_test.sh sets it), else `cargo build -p rigid-cli --bin rigid` (the dev profile,
the one `cargo test` shares) in this repository and the `rigid` of Cargo's target directory
(`cargo metadata`). A missing binary fails the tests that need it, saying how to get one.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import pyarrow as pa  # scripts/py_test.sh installs it: these tests never skip
import pyarrow.ipc as ipc

import rigid
import rigid.arrow as ra

REPO = pathlib.Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def rigid_bin():
    env = os.environ.get("RIGID_TEST_CLI")
    if env:
        if not os.access(env, os.X_OK):
            pytest.fail(f"RIGID_TEST_CLI={env} is not an executable")
        return env
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.fail("no `rigid` binary: set RIGID_TEST_CLI, or put cargo on PATH to build it")
    built = subprocess.run(
        [cargo, "build", "-q", "-p", "rigid-cli", "--bin", "rigid"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    if built.returncode != 0:
        pytest.fail(f"cannot build the rigid binary:\n{built.stderr}")
    meta = subprocess.run(
        [cargo, "metadata", "--format-version", "1", "--no-deps"],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    path = pathlib.Path(json.loads(meta.stdout)["target_directory"]) / "debug" / "rigid"
    if not path.exists():
        pytest.fail(f"no rigid binary at {path} after cargo build")
    return str(path)


def write_ipc(path, table):
    with ipc.new_file(path, table.schema) as w:
        w.write_table(table)


def cli(rigid_bin, tmp_path, command, inputs, flags=(), report=False):
    """Runs `rigid COMMAND IN… OUT FLAG…` on tables written as IPC files; the output table (or
    the parsed --json report and the exit code)."""
    paths = []
    for i, t in enumerate(inputs):
        p = tmp_path / f"in{i}.arrow"
        write_ipc(p, t)
        paths.append(str(p))
    args = [rigid_bin, command, *paths]
    out = tmp_path / "out.arrow"
    if not report:
        args.append(str(out))
    args += [str(f) for f in flags]
    if report:
        args.append("--json")
    r = subprocess.run(args, capture_output=True, text=True)
    if report:
        assert r.returncode in (0, 3), r.stderr
        return json.loads(r.stdout), r.returncode
    assert r.returncode == 0, r.stderr
    return ipc.open_file(out).read_all()


def bits(col):
    """A column's values as comparable bits: floats by their bit patterns (lists flattened)."""
    a = col.combine_chunks() if isinstance(col, pa.ChunkedArray) else col
    while pa.types.is_fixed_size_list(a.type) or pa.types.is_list(a.type):
        a = a.flatten()
    if pa.types.is_floating(a.type):
        n = a.to_numpy(zero_copy_only=False)
        return ("f", n.view(np.uint32 if n.dtype == np.float32 else np.uint64).tolist(), a.null_count)
    return ("v", a.to_pylist())


def assert_same(got, want):
    assert isinstance(got, pa.Table), type(got)
    assert got.schema.equals(want.schema, check_metadata=True), (got.schema, want.schema)
    assert got.num_rows == want.num_rows
    for name in want.column_names:
        assert bits(got[name]) == bits(want[name]), name


def rng(seed=0):
    return np.random.default_rng(seed)


def quats(n, seed=0, dtype=np.float64):
    q = rng(seed).normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return q.astype(dtype)


def quat_table(n, seed=0, dtype=np.float64, extra=True):
    q = quats(n, seed, dtype)
    cols = {k: q[:, i] for i, k in enumerate(["qw", "qx", "qy", "qz"])}
    if extra:
        cols["label"] = [f"r{i}" for i in range(n)]
    return pa.table(cols)


def pose_table(n, seed=0, dtype=np.float64):
    q = quats(n, seed, dtype)
    t = rng(seed + 1).normal(size=(n, 3)).astype(dtype)
    cols = {k: t[:, i] for i, k in enumerate(["tx", "ty", "tz"])}
    cols.update({k: q[:, i] for i, k in enumerate(["qw", "qx", "qy", "qz"])})
    cols["frame_id"] = np.arange(n, dtype=np.int32)
    return pa.table(cols)


def point_table(n, seed=0, dtype=np.float64):
    p = rng(seed).normal(size=(n, 3)).astype(dtype)
    return pa.table(
        {
            "x": p[:, 0],
            "y": p[:, 1],
            "z": p[:, 2],
            "intensity": np.arange(n, dtype=np.uint16),
            "frame": (np.arange(n) % 5).astype(np.int64),
        }
    )


POSE = [0.5, -1.0, 2.0, 0.7071067811865476, 0.0, 0.0, 0.7071067811865476]
POSE_TEXT = "0.5,-1,2,0.7071067811865476,0,0,0.7071067811865476"


# --- every function equals the CLI -------------------------------------------------------------


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["f64", "f32"])
def test_transform_by_one_pose_equals_the_cli(rigid_bin, tmp_path, dtype):
    t = point_table(1000, dtype=dtype)
    want = cli(rigid_bin, tmp_path, "transform", [t], ["--pose", POSE_TEXT])
    assert_same(ra.transform(t, pose=POSE), want)
    assert_same(ra.transform(t, pose=POSE_TEXT), want)
    assert_same(ra.transform(t, pose=np.array(POSE)), want)
    want = cli(rigid_bin, tmp_path, "transform", [t], ["--pose", POSE_TEXT, "--inverse"])
    assert_same(ra.transform(t, pose=POSE, inverse=True), want)


def test_transform_by_a_pose_table_equals_the_cli(rigid_bin, tmp_path):
    t = point_table(500)
    poses = pose_table(5)
    # The CLI's second file is a table here.
    p = tmp_path / "poses.arrow"
    write_ipc(p, poses)
    want = cli(rigid_bin, tmp_path, "transform", [t], ["--poses", str(p), "--index", "frame"])
    assert_same(ra.transform(t, poses=poses, index="frame"), want)


@pytest.mark.parametrize("to", ["rotvec", "matrix", "euler-zyx", None])
def test_convert_equals_the_cli(rigid_bin, tmp_path, to):
    t = quat_table(300)
    flags = ["--to", to] if to else []
    want = cli(rigid_bin, tmp_path, "convert", [t], flags)
    assert_same(ra.convert(t, to=to), want)


def test_convert_poses_to_twists_with_from(rigid_bin, tmp_path):
    t = pose_table(200)
    want = cli(rigid_bin, tmp_path, "convert", [t], ["--to", "twist", "--from", "pose"])
    assert_same(ra.convert(t, to="twist", from_="pose"), want)


def test_compose_and_invert_equal_the_cli(rigid_bin, tmp_path):
    a, b = pose_table(400, seed=1), pose_table(400, seed=2)
    assert_same(ra.compose(a, b), cli(rigid_bin, tmp_path, "compose", [a, b]))
    one = pose_table(1, seed=3)
    assert_same(ra.compose(a, one), cli(rigid_bin, tmp_path, "compose", [a, one]))
    assert_same(ra.invert(a), cli(rigid_bin, tmp_path, "invert", [a]))
    q = quat_table(100)
    assert_same(ra.invert(q), cli(rigid_bin, tmp_path, "invert", [q]))


def test_relative_and_accumulate_equal_the_cli(rigid_bin, tmp_path):
    t = pose_table(300, seed=4)
    rel = cli(rigid_bin, tmp_path, "relative", [t])
    acc = cli(rigid_bin, tmp_path, "accumulate", [t])
    assert_same(ra.relative(t), rel)
    assert_same(ra.accumulate(t), acc)
    assert_same(ra.trajectory(t, "relative"), rel)
    assert_same(ra.trajectory(t, "accumulate"), acc)
    with pytest.raises(ValueError, match="mode"):
        ra.trajectory(t, "sideways")


def test_integrate_equals_the_cli(rigid_bin, tmp_path):
    n = 500
    w = rng(5).normal(size=(n, 3))
    t = pa.table({"wx": w[:, 0], "wy": w[:, 1], "wz": w[:, 2], "dt": np.full(n, 0.01)})
    want = cli(rigid_bin, tmp_path, "integrate", [t], ["--frame", "body"])
    assert_same(ra.integrate(t, frame="body"), want)
    stamps = t.drop(["dt"]).append_column("t", pa.array(np.arange(n) * 0.02))
    want = cli(
        rigid_bin, tmp_path, "integrate", [stamps], ["--frame", "world", "--time", "t",
                                                     "--initial", "0,1,0,0"]
    )
    assert_same(ra.integrate(stamps, frame="world", time="t", initial=[0, 1, 0, 0]), want)


def test_deskew_equals_the_cli(rigid_bin, tmp_path):
    scan = point_table(800).append_column("stamp", pa.array(np.linspace(0.1, 0.9, 800)))
    traj = pose_table(11).append_column("t", pa.array(np.linspace(0.0, 1.0, 11)))
    want = cli(rigid_bin, tmp_path, "deskew", [scan, traj], ["--time", "stamp"])
    assert_same(ra.deskew(scan, traj, time="stamp"), want)
    want = cli(
        rigid_bin, tmp_path, "deskew", [scan, traj],
        ["--time", "stamp", "--time-offset", "0.5", "--clamp"],
    )
    assert_same(ra.deskew(scan, traj, time="stamp", time_offset=0.5, clamp=True), want)


@pytest.mark.parametrize("dtype", [np.float64, np.float32], ids=["f64", "f32"])
def test_average_equals_the_cli(rigid_bin, tmp_path, dtype):
    t = quat_table(2000, dtype=dtype).append_column(
        "g", pa.array((np.arange(2000) % 7).astype(np.int32))
    ).append_column("w", pa.array(rng(6).uniform(0.1, 1.0, 2000)))
    assert_same(ra.average(t), cli(rigid_bin, tmp_path, "average", [t]))
    want = cli(
        rigid_bin, tmp_path, "average", [t], ["--group", "g", "--weight", "w", "--method", "chordal"]
    )
    assert_same(ra.average(t, group="g", weight="w", method="chordal"), want)
    want = cli(rigid_bin, tmp_path, "average", [t], ["--group", "label", "--tolerance", "1e-9",
                                                     "--max-iterations", "7"])
    assert_same(ra.average(t, group="label", tolerance=1e-9, max_iterations=7), want)


def test_align_equals_the_cli(rigid_bin, tmp_path):
    a = point_table(300, seed=7)
    b = ra.transform(a, pose=POSE)
    assert_same(ra.align(a, b), cli(rigid_bin, tmp_path, "align", [a, b]))
    want = cli(rigid_bin, tmp_path, "align", [a, b], ["--scale"])
    assert_same(ra.align(a, b, scale=True), want)


def test_validate_is_the_clis_json_report(rigid_bin, tmp_path):
    t = quat_table(100)
    want, code = cli(rigid_bin, tmp_path, "validate", [t], report=True)
    assert code == 0
    got = ra.validate(t)
    assert isinstance(got, dict)
    assert got == want
    q = np.array(t["qw"]).copy()
    q[17] = 3.0
    bad = t.set_column(0, "qw", pa.array(q))
    want, code = cli(rigid_bin, tmp_path, "validate", [bad], ["--tolerance", "1e-6"], report=True)
    assert code == 3
    # Failing rows are a report, not an exception.
    assert ra.validate(bad, tolerance=1e-6) == want


def test_inspect_is_the_clis_json_report_of_the_table(rigid_bin, tmp_path):
    t = pose_table(10)
    want, _ = cli(rigid_bin, tmp_path, "inspect", [t], report=True)
    got = ra.inspect(t)
    assert got["file"] == "table" and got["format"] == "stream"
    for k in ["rows", "columns", "roles", "problems"]:
        assert got[k] == want[k], k


# --- inputs -----------------------------------------------------------------------------------


def test_every_arrow_input_kind_gives_the_same_table():
    t = point_table(300)
    want = ra.transform(t, pose=POSE)
    batches = t.to_batches(max_chunksize=70)
    kinds = {
        "record batch": t.combine_chunks().to_batches()[0],
        "reader": pa.RecordBatchReader.from_batches(t.schema, batches),
        "chunked table": pa.Table.from_batches(batches),
    }
    pl = pytest.importorskip("polars")
    kinds["polars"] = pl.from_arrow(t)
    for kind, obj in kinds.items():
        got = ra.transform(obj, pose=POSE)
        if kind == "polars":
            # polars exports its own types (large strings, views): compare the values.
            for name in ["x", "y", "z"]:
                assert bits(got[name]) == bits(want[name]), (kind, name)
            assert got["intensity"].to_pylist() == want["intensity"].to_pylist()
        else:
            assert_same(got, want)


def test_fixed_size_list_columns_and_flat_ones_agree(rigid_bin, tmp_path):
    n = 200
    q = quats(n, seed=8)
    flat = pa.table({"qw": q[:, 0], "qx": q[:, 1], "qy": q[:, 2], "qz": q[:, 3]})
    xyzw = q[:, [1, 2, 3, 0]].reshape(-1)
    lists = pa.table({"q": pa.FixedSizeListArray.from_arrays(pa.array(xyzw), 4)})
    want = cli(rigid_bin, tmp_path, "convert", [lists], ["--to", "rotvec", "--quat-order", "xyzw"])
    got = ra.convert(lists, to="rotvec", quat_order="xyzw")
    assert_same(got, want)
    assert bits(got.column(0)) == bits(ra.convert(flat, to="rotvec").column(0))
    pts = rng(9).normal(size=(n, 3))
    listed = pa.table({"p": pa.FixedSizeListArray.from_arrays(pa.array(pts.reshape(-1)), 3)})
    want = cli(rigid_bin, tmp_path, "transform", [listed], ["--pose", POSE_TEXT])
    assert_same(ra.transform(listed, pose=POSE), want)


def test_empty_tables_give_the_clis_empty_output(rigid_bin, tmp_path):
    t = point_table(0)
    want = cli(rigid_bin, tmp_path, "transform", [t], ["--pose", POSE_TEXT])
    got = ra.transform(t, pose=POSE)
    assert got.num_rows == 0
    assert_same(got, want)
    q = quat_table(0)
    assert_same(ra.convert(q, to="matrix"), cli(rigid_bin, tmp_path, "convert", [q], ["--to", "matrix"]))
    with pytest.raises(ValueError, match="no rotations to average"):
        ra.average(q)


# --- errors -----------------------------------------------------------------------------------


def test_a_bad_row_is_a_value_error_naming_the_row():
    t = quat_table(50)
    cols = {k: np.array(t[k]).copy() for k in ["qw", "qx", "qy", "qz"]}
    for k in cols:
        cols[k][23] = 0.0
    bad = pa.table(cols)
    with pytest.raises(ValueError, match=r"^table: column 'qw\.\.qz', row 23: "):
        ra.convert(bad, to="rotvec")
    # Over several batches: the row counts over the whole table.
    pts = point_table(40)
    frame = np.array(pts["frame"]).copy()
    frame[31] = 9
    bad = pts.set_column(4, "frame", pa.array(frame))
    reader = pa.RecordBatchReader.from_batches(bad.schema, bad.to_batches(max_chunksize=8))
    with pytest.raises(
        ValueError, match=r"^table: column 'frame', row 31: index 9 is out of range for poses"
    ):
        ra.transform(reader, poses=pose_table(5), index="frame")


def test_wrong_types_are_type_errors():
    t = point_table(5)
    with pytest.raises(TypeError, match="Arrow table"):
        ra.transform([[1.0, 2.0, 3.0]], pose=POSE)
    with pytest.raises(TypeError, match="unexpected keyword argument 'bogus'"):
        ra.transform(t, pose=POSE, bogus=1)
    with pytest.raises(TypeError, match="compression"):
        ra.transform(t, pose=POSE, compression="zstd")
    with pytest.raises(TypeError, match="True or False"):
        ra.transform(t, pose=POSE, inverse="yes")
    ints = pa.table({"x": [1, 2], "y": [1, 2], "z": [1, 2]})
    with pytest.raises(TypeError, match="'x'"):
        ra.transform(ints, pose=POSE)
    with pytest.raises(TypeError, match="integer"):
        ra.transform(t, poses=pose_table(2), index="x")


def test_usage_errors_are_value_errors_with_the_clis_message():
    t = point_table(5)
    with pytest.raises(ValueError, match="--pose"):
        ra.transform(t, pose=POSE, poses=pose_table(2), index="frame")
    with pytest.raises(ValueError, match="--pose"):
        ra.transform(t, pose=[1, 2, 3])
    with pytest.raises(ValueError, match="--quat-order"):
        ra.transform(t, pose=POSE, quat_order="wxyz")
    with pytest.raises(ValueError, match="threads"):
        ra.transform(t, pose=POSE, threads=0)


# --- threads, the GIL, output_schema ----------------------------------------------------------


def test_one_thread_equals_two():
    t = quat_table(200_000, seed=10).append_column(
        "g", pa.array((np.arange(200_000) % 13).astype(np.int64))
    )
    assert_same(ra.average(t, group="g", threads=1), ra.average(t, group="g", threads=2))
    p = point_table(100_000)
    assert_same(ra.transform(p, pose=POSE, threads=1), ra.transform(p, pose=POSE, threads=2))


def test_the_gil_is_released_during_a_long_call():
    t = point_table(3_000_000, seed=11)
    ra.transform(point_table(10), pose=POSE, threads=1)  # warm up
    stamps = []
    stop = threading.Event()

    def spin():
        k = 0
        while not stop.is_set():
            k += 1
            if k % 100 == 0:
                stamps.append(time.perf_counter())

    th = threading.Thread(target=spin)
    th.start()
    time.sleep(0.05)
    start = time.perf_counter()
    ra.transform(t, pose=POSE, threads=1)
    end = time.perf_counter()
    stop.set()
    th.join()
    inside = [s for s in stamps if start + 0.015 < s < end - 0.005]
    assert end - start > 0.03, end - start
    assert len(inside) > 500, (len(inside), end - start)


def test_output_schema_is_the_schema_of_the_result():
    p = point_table(20)
    cases = [
        ("transform", p, p.schema, {"pose": POSE}),
        ("transform", p, p.schema, {"poses": pose_table(5).schema, "index": "frame"}),
        ("convert", quat_table(5), quat_table(5).schema, {"to": "matrix"}),
        ("convert", quat_table(5), quat_table(5).schema, {"to": "euler-zyx"}),
        ("average", quat_table(5), quat_table(5).schema, {}),
        ("average", quat_table(5), quat_table(5).schema, {"group": "label"}),
        ("invert", pose_table(4), pose_table(4).schema, {}),
    ]
    for command, table, schema, flags in cases:
        got = ra.output_schema(command, schema, **flags)
        run_flags = {k: (pose_table(5) if k == "poses" else v) for k, v in flags.items()}
        want = getattr(ra, command)(table, **run_flags).schema
        assert got.equals(want, check_metadata=True), (command, got, want)
    a = pose_table(3)
    assert ra.output_schema("compose", (a.schema, a.schema)).equals(ra.compose(a, a).schema)
    with pytest.raises(ValueError, match="no quaternion"):
        ra.output_schema("average", p.schema)
    with pytest.raises(TypeError, match="report"):
        ra.output_schema("inspect", p.schema)


def test_without_pyarrow_the_result_exports_an_arrow_stream():
    code = """
import sys
sys.modules['pyarrow'] = None
import numpy as np, polars as pl
import rigid.arrow as ra
df = pl.DataFrame({'x': [1.0, 2.0], 'y': [0.0, 0.0], 'z': [0.0, 0.0]})
out = ra.transform(df, pose=[1, 0, 0, 1, 0, 0, 0])
assert hasattr(out, '__arrow_c_stream__'), type(out)
back = pl.DataFrame(out)
print(back['x'].to_list())
"""
    pytest.importorskip("polars")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[2.0, 3.0]"


def test_import_rigid_arrow_starts_no_threads():
    code = "import os, rigid.arrow; print(len(os.listdir('/proc/self/task')))"
    n = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert int(n.stdout) == 1, n.stdout
    assert rigid.arrow is ra


def test_the_clis_warnings_are_python_warnings(rigid_bin, tmp_path):
    # A GeoParquet polygon column cannot be kept true when the points move: the CLI drops it
    # with a warning on stderr; here the same table comes back and the warning is a Python one.
    geo = {
        "version": "1.1.0",
        "primary_column": "geom",
        "columns": {"geom": {"encoding": "WKB", "geometry_types": ["Polygon"]}},
    }
    t = point_table(10).append_column("geom", pa.array([b"\x00"] * 10, pa.binary()))
    t = t.replace_schema_metadata({"geo": json.dumps(geo)})
    want = cli(rigid_bin, tmp_path, "transform", [t], ["--pose", POSE_TEXT])
    assert "geom" not in want.column_names
    with pytest.warns(UserWarning, match="^rigid transform: dropped the geometry column 'geom'"):
        got = ra.transform(t, pose=POSE)
    assert_same(got, want)
    # The CLI says it once: `warning: dropped …`.
    p = tmp_path / "geo.arrow"
    write_ipc(p, t)
    r = subprocess.run(
        [rigid_bin, "transform", str(p), str(tmp_path / "o.arrow"), "--pose", POSE_TEXT],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("warning: dropped the geometry column 'geom'"), r.stderr
