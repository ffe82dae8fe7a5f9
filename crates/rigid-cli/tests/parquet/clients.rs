//! Real clients: pyarrow and polars write Parquet that rigid's commands read; rigid's Parquet
//! output read back by pyarrow, polars and DuckDB equals numpy's expectation.

use crate::common::{Tmp, ok, rigid};
use crate::{python, run_py};

/// The pose of the rotation checks: a turn of 90° about z (normalised as rigid does) and a
/// translation.
const TURN: &str = "1,2,3,0.7071067811865476,0,0,0.7071067811865476";

/// Writes the client files of the tests into `dir`.
const WRITE_INPUTS: &str = r#"
import sys, numpy as np, pyarrow as pa, pyarrow.parquet as pq, polars as pl
d = sys.argv[1]
rng = np.random.default_rng(7)
n = 3500
x, y, z = (rng.normal(0, 50, n) for _ in range(3))
base = pa.table({
    "x": x, "y": y, "z": z,
    "intensity": pa.array(rng.integers(0, 65535, n), pa.uint16()),
    "t": pa.array(np.arange(n, dtype="int64") + 1_700_000_000_000_000, pa.timestamp("us", tz="UTC")),
})
pq.write_table(base, f"{d}/snappy.parquet")                       # pyarrow's (and Spark's) default
pq.write_table(base, f"{d}/zstd.parquet", compression="zstd")
pq.write_table(base, f"{d}/gzip.parquet", compression="gzip")
pq.write_table(base, f"{d}/lz4.parquet", compression="lz4")
pq.write_table(base, f"{d}/groups.parquet", row_group_size=1000)   # four row groups
assert pq.ParquetFile(f"{d}/groups.parquet").num_row_groups == 4
xyz = np.stack([x, y, z], axis=1).astype(np.float32).reshape(-1)
fsl = pa.table({
    "id": pa.array(np.arange(n), pa.int64()),
    "xyz": pa.FixedSizeListArray.from_arrays(pa.array(xyz, pa.float32()), 3),
})
pq.write_table(fsl, f"{d}/fsl.parquet")
pl.DataFrame({"x": x.astype(np.float32), "y": y.astype(np.float32), "z": z.astype(np.float32),
              "k": np.arange(n)}).write_parquet(f"{d}/polars.parquet")
q = rng.normal(size=(n, 4))
q /= np.linalg.norm(q, axis=1, keepdims=True)
pq.write_table(pa.table({"group": pa.array(np.arange(n) % 5, pa.int64()),
                         "qw": q[:, 0], "qx": q[:, 1], "qy": q[:, 2], "qz": q[:, 3]}),
               f"{d}/q.parquet", row_group_size=1024)
np.save(f"{d}/q.npy", q)
"#;

/// Checks rigid's outputs in `dir` with pyarrow, polars and DuckDB against numpy.
const CHECK_OUTPUTS: &str = r#"
import sys, numpy as np, pyarrow as pa, pyarrow.parquet as pq, polars as pl, duckdb
d = sys.argv[1]
t = np.array([1.0, 2.0, 3.0])
def pts(tab, cols=("x", "y", "z")):
    return np.stack([tab.column(c).to_numpy() for c in cols], axis=1)
src = pq.read_table(f"{d}/snappy.parquet")
P = pts(src)
for name in ["snappy", "zstd", "gzip", "lz4", "groups"]:
    out = f"{d}/{name}.moved.parquet"
    a = pq.read_table(out)
    assert a.column_names == src.column_names, a.column_names
    assert a.schema.field("intensity").type == pa.uint16()
    assert a.column("intensity").equals(src.column("intensity")), name
    assert a.column("t").equals(src.column("t")), name
    # A pure translation is exact: equal to numpy's P @ I + t to the last bit.
    assert np.array_equal(pts(a), P @ np.eye(3).T + t), name
    pdf = pl.read_parquet(out)
    assert np.array_equal(pdf.select(["x", "y", "z"]).to_numpy(), P + t), name
    dd = duckdb.sql(f"select x, y, z from read_parquet('{out}')").fetchnumpy()
    assert np.array_equal(np.stack([dd["x"], dd["y"], dd["z"]], axis=1), P + t), name
# The rotation about z by 90 degrees (the quaternion normalised), within 1e-12.
w = 0.7071067811865476
qn = np.array([w, 0, 0, w]) / np.linalg.norm([w, 0, 0, w])
qw, qx, qy, qz = qn
R = np.array([[1 - 2*(qy*qy + qz*qz), 2*(qx*qy - qw*qz), 2*(qx*qz + qw*qy)],
              [2*(qx*qy + qw*qz), 1 - 2*(qx*qx + qz*qz), 2*(qy*qz - qw*qx)],
              [2*(qx*qz - qw*qy), 2*(qy*qz + qw*qx), 1 - 2*(qx*qx + qy*qy)]])
turned = pts(pq.read_table(f"{d}/snappy.turned.parquet"))
assert np.max(np.abs(turned - (P @ R.T + t))) < 1e-12 * max(1.0, np.max(np.abs(P)))
dd = duckdb.sql(f"select x, y, z from read_parquet('{d}/snappy.turned.parquet')").fetchnumpy()
assert np.array_equal(np.stack([dd["x"], dd["y"], dd["z"]], axis=1), turned)
# The FixedSizeList<float32, 3> column stays one, translated exactly in float32.
f_in = pq.read_table(f"{d}/fsl.parquet")
f_out = pq.read_table(f"{d}/fsl.moved.parquet")
assert f_out.schema.field("xyz").type == pa.list_(pa.float32(), 3), f_out.schema
Pi = f_in.column("xyz").combine_chunks().flatten().to_numpy().reshape(-1, 3)
Po = f_out.column("xyz").combine_chunks().flatten().to_numpy().reshape(-1, 3)
assert Po.dtype == np.float32
assert np.array_equal(Po, Pi + t.astype(np.float32))
assert f_out.column("id").equals(f_in.column("id"))
# polars' file (float32 columns), through rigid.
p_in = pl.read_parquet(f"{d}/polars.parquet")
p_out = pl.read_parquet(f"{d}/polars.moved.parquet")
assert p_out.schema["x"] == pl.Float32
assert np.array_equal(p_out.select(["x", "y", "z"]).to_numpy(),
                      p_in.select(["x", "y", "z"]).to_numpy() + t.astype(np.float32))
assert p_out["k"].to_list() == p_in["k"].to_list()
# convert --to matrix: the rotation matrix of each quaternion, within 1e-12.
q = np.load(f"{d}/q.npy")
m = pq.read_table(f"{d}/m.parquet")
assert m.num_rows == len(q)
qw, qx, qy, qz = q.T
assert np.max(np.abs(m.column("r00").to_numpy() - (1 - 2*(qy*qy + qz*qz)))) < 1e-12
assert np.max(np.abs(m.column("r12").to_numpy() - 2*(qy*qz - qw*qx))) < 1e-12
# average per group: one unit quaternion per group.
a = pq.read_table(f"{d}/mean.parquet")
assert a.column("group").to_pylist() == [0, 1, 2, 3, 4], a.column("group")
nq = np.sqrt(sum(a.column(c).to_numpy() ** 2 for c in ["qw", "qx", "qy", "qz"]))
assert np.max(np.abs(nq - 1)) < 1e-12
# rigid's Parquet: zstd, float columns byte-stream-split, the Arrow schema embedded.
md = pq.ParquetFile(f"{d}/snappy.moved.parquet").metadata
c = md.row_group(0).column(0)
assert c.compression == "ZSTD", c.compression
assert "BYTE_STREAM_SPLIT" in c.encodings, c.encodings
assert b"ARROW:schema" in md.metadata
print("pyarrow, polars and duckdb ok")
"#;

#[test]
fn client_files_are_read_by_every_command_and_the_output_by_every_client() {
    let Some(py) = python("client_files_are_read_by_every_command_and_the_output_by_every_client")
    else {
        return;
    };
    let t = Tmp::new();
    let d = t.0.to_string_lossy().into_owned();
    let o = std::process::Command::new(&py)
        .args(["-c", WRITE_INPUTS, &d])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for name in ["snappy", "zstd", "gzip", "lz4", "groups", "fsl", "polars"] {
        ok(&t.run(
            "transform",
            &[&format!("{name}.parquet"), &format!("{name}.moved.parquet")],
            &["--pose", "1,2,3,1,0,0,0"],
        ));
    }
    ok(&t.run(
        "transform",
        &["snappy.parquet", "snappy.turned.parquet"],
        &["--pose", TURN],
    ));
    ok(&t.run("convert", &["q.parquet", "m.parquet"], &["--to", "matrix"]));
    ok(&t.run(
        "average",
        &["q.parquet", "mean.parquet"],
        &["--group", "group"],
    ));
    ok(&t.run("validate", &["q.parquet"], &["--quiet"]));
    let o = t.run("inspect", &["groups.parquet"], &["--json"]);
    ok(&o);
    let report = String::from_utf8_lossy(&o.stdout);
    assert!(report.contains("\"rows\":3500"), "{report}");
    let o = std::process::Command::new(&py)
        .args(["-c", CHECK_OUTPUTS, &d])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_directory_of_parquet_parts_gives_a_directory_with_one_file_per_part() {
    let Some(py) = python("a_directory_of_parquet_parts_gives_a_directory_with_one_file_per_part")
    else {
        return;
    };
    let t = Tmp::new();
    let ds = t.path("ds");
    run_py(
        &py,
        &format!(
            r#"
import os, numpy as np, pyarrow as pa, pyarrow.parquet as pq
os.makedirs({ds:?})
for k, n in enumerate([1000, 1, 2500]):
    x = np.arange(n, dtype="float64") + 1000 * k
    pq.write_table(pa.table({{"x": x, "y": -x, "z": x / 2, "part": pa.array([k] * n, pa.int32())}}),
                   f"{ds}/part-{{k:05d}}.parquet", row_group_size=700)
open(f"{ds}/_SUCCESS", "w").close()
"#
        ),
    );
    let out = t.path("moved");
    ok(&rigid(&[
        "transform",
        &ds,
        &out,
        "--pose",
        "1,0,0,1,0,0,0",
        "--quiet",
    ]));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        vec![
            "part-00000.parquet",
            "part-00001.parquet",
            "part-00002.parquet"
        ]
    );
    run_py(
        &py,
        &format!(
            r#"
import numpy as np, pyarrow.parquet as pq
for k in range(3):
    a = pq.read_table(f"{ds}/part-{{k:05d}}.parquet")
    b = pq.read_table(f"{out}/part-{{k:05d}}.parquet")
    assert b.num_rows == a.num_rows
    assert np.array_equal(b.column("x").to_numpy(), a.column("x").to_numpy() + 1)
    assert b.column("y").equals(a.column("y")) and b.column("part").equals(a.column("part"))
"#
        ),
    );
}

#[test]
fn a_native_geoparquet_point_column_gets_the_bbox_of_the_moved_points() {
    let Some(py) = python("a_native_geoparquet_point_column_gets_the_bbox_of_the_moved_points")
    else {
        return;
    };
    let t = Tmp::new();
    let (src, out) = (t.path("geo.parquet"), t.path("geo.moved.parquet"));
    run_py(
        &py,
        &format!(
            r#"
import json, pyarrow as pa, pyarrow.parquet as pq
pts = pa.StructArray.from_arrays([pa.array([0.0, 1.0, 2.0]), pa.array([0.0, -1.0, 5.0]),
                                  pa.array([1.0, 1.0, 1.0])], ["x", "y", "z"])
geo = {{"version": "1.1.0", "primary_column": "geometry",
       "columns": {{"geometry": {{"encoding": "point", "geometry_types": ["Point Z"],
                                "bbox": [0, -1, 1, 2, 5, 1]}}}}}}
tab = pa.table({{"geometry": pts}}).replace_schema_metadata({{"geo": json.dumps(geo)}})
pq.write_table(tab, {src:?})
"#
        ),
    );
    ok(&rigid(&[
        "transform",
        &src,
        &out,
        "--pose",
        "10,20,30,1,0,0,0",
        "--quiet",
    ]));
    run_py(
        &py,
        &format!(
            r#"
import json, pyarrow.parquet as pq
md = pq.ParquetFile({out:?}).metadata.metadata
assert list(md).count(b"geo") == 1, md.keys()
g = json.loads(md[b"geo"])
assert g["columns"]["geometry"]["bbox"] == [10.0, 19.0, 31.0, 12.0, 25.0, 31.0], g
t = pq.read_table({out:?})
assert t.column("geometry").combine_chunks().field("x").to_pylist() == [10.0, 11.0, 12.0]
"#
        ),
    );
}

/// PDAL's `geoparquet=true` layout: X, Y, Z beside a WKB point column. After `transform` the
/// WKB points are the moved points (read back by pyarrow and decoded with `struct`), the bbox
/// is theirs, and a polygon column that cannot follow is dropped with a warning.
#[test]
fn wkb_point_geometry_follows_the_moved_points_and_other_geometry_is_dropped() {
    let Some(py) =
        python("wkb_point_geometry_follows_the_moved_points_and_other_geometry_is_dropped")
    else {
        return;
    };
    let t = Tmp::new();
    let (src, out) = (t.path("pdal.parquet"), t.path("pdal.moved.parquet"));
    run_py(
        &py,
        &format!(
            r#"
import json, struct, pyarrow as pa, pyarrow.parquet as pq
X, Y, Z = [0.0, 1.0, 2.0], [0.0, -1.0, 5.0], [1.0, 1.0, 1.0]
wkb = [struct.pack("<BIddd", 1, 1001, x, y, z) for x, y, z in zip(X, Y, Z)]
square = struct.pack("<BIII" + "dd" * 5, 1, 3, 1, 5, 0, 0, 1, 0, 1, 1, 0, 1, 0, 0)
geo = {{"version": "1.1.0", "primary_column": "geometry",
       "columns": {{"geometry": {{"encoding": "WKB", "geometry_types": ["Point Z"],
                                "bbox": [0, -1, 1, 2, 5, 1]}},
                   "footprint": {{"encoding": "WKB", "geometry_types": ["Polygon"]}}}}}}
tab = pa.table({{"X": X, "Y": Y, "Z": Z, "geometry": pa.array(wkb, pa.binary()),
                "footprint": pa.array([square] * 3, pa.binary())}})
pq.write_table(tab.replace_schema_metadata({{"geo": json.dumps(geo)}}), {src:?})
"#
        ),
    );
    let o = rigid(&["transform", &src, &out, "--pose", "10,20,30,0,0,0,1"]);
    ok(&o);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("footprint") && e.contains("warning"), "{e}");
    run_py(
        &py,
        &format!(
            r#"
import json, struct, pyarrow.parquet as pq
t = pq.read_table({out:?})
assert "footprint" not in t.column_names, t.column_names
X, Y, Z = (t.column(c).to_pylist() for c in "XYZ")
# (0,0,0,1) is 180° about z: (x, y, z) -> (-x, -y, z), then + (10, 20, 30).
assert X == [10.0, 9.0, 8.0] and Y == [20.0, 21.0, 15.0] and Z == [31.0] * 3, (X, Y, Z)
for b, x, y, z in zip(t.column("geometry").to_pylist(), X, Y, Z):
    assert struct.unpack("<BIddd", b) == (1, 1001, x, y, z), struct.unpack("<BIddd", b)
g = json.loads(pq.ParquetFile({out:?}).metadata.metadata[b"geo"])
assert set(g["columns"]) == {{"geometry"}}, g
assert g["columns"]["geometry"]["bbox"] == [8.0, 15.0, 31.0, 10.0, 21.0, 31.0], g
"#
        ),
    );
}
