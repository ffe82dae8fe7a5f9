//! The laspy client check: laspy writes LAS and LAZ of point formats 0, 1, 2, 3, 6, 7, 8 (RGB,
//! GPS time, NIR where the format has them, two extra-bytes dimensions, a WKT CRS VLR); `rigid`
//! inspects them, reads them into Arrow (checked with pyarrow) and transforms them into the same
//! format, which laspy reads back: every attribute equal, the coordinates `R p + t` within half
//! the scale, the header's bounds the least and greatest coordinates, the point counts (total
//! and by return) and the CRS VLR kept.

use std::ffi::OsStr;
use std::process::Command;

use crate::common::{BIN, Tmp};

const SCRIPT: &str = r#"
import subprocess, sys
import numpy as np
import laspy
import pyarrow.ipc as ipc

rigid, tmp = sys.argv[1], sys.argv[2]
WKT = 'PROJCS["WGS 84 / UTM zone 33N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["central_meridian",15],PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],UNIT["metre",1],AUTHORITY["EPSG","32633"]]'
n = 70000
qw, qz = 0.9659258262890683, 0.25881904510252074  # 30 degrees about z
t = np.array([10.0, 20.0, 5.0])
R = np.array([[1 - 2 * qz * qz, -2 * qw * qz, 0], [2 * qw * qz, 1 - 2 * qz * qz, 0], [0, 0, 1]])
pose = "10,20,5,%r,0,0,%r" % (qw, qz)

def run(*args):
    r = subprocess.run([rigid, *args], capture_output=True, text=True)
    assert r.returncode == 0, (args, r.stderr)
    return r

for fmt in [0, 1, 2, 3, 6, 7, 8]:
    for ext in ["las", "laz"]:
        name = f"{tmp}/f{fmt}.{ext}"
        h = laspy.LasHeader(point_format=fmt, version="1.4" if fmt >= 6 else "1.2")
        h.scales = np.array([0.001, 0.001, 0.001])
        h.offsets = np.array([500000.0, 4000000.0, 100.0])
        h.add_extra_dim(laspy.ExtraBytesParams(name="height", type=np.float64))
        h.add_extra_dim(laspy.ExtraBytesParams(name="tag", type=np.uint16))
        h.vlrs.append(laspy.vlrs.known.WktCoordinateSystemVlr(WKT))
        las = laspy.LasData(h)
        rng = np.random.default_rng(fmt)
        las.x = 500000 + rng.uniform(-500, 500, n)
        las.y = 4000000 + rng.uniform(-500, 500, n)
        las.z = 100 + rng.uniform(-20, 20, n)
        las.intensity = rng.integers(0, 65536, n)
        las.return_number = rng.integers(1, 4, n)
        las.number_of_returns = np.full(n, 3)
        las.scan_direction_flag = rng.integers(0, 2, n)
        las.edge_of_flight_line = rng.integers(0, 2, n)
        las.classification = rng.integers(0, 32, n)
        las.synthetic = rng.integers(0, 2, n).astype(bool)
        las.key_point = rng.integers(0, 2, n).astype(bool)
        las.withheld = rng.integers(0, 2, n).astype(bool)
        las.user_data = rng.integers(0, 256, n)
        las.point_source_id = rng.integers(0, 65536, n)
        if fmt >= 6:
            las.scan_angle = rng.integers(-15000, 15000, n)
            las.overlap = rng.integers(0, 2, n).astype(bool)
            las.scanner_channel = rng.integers(0, 4, n)
        else:
            las.scan_angle_rank = rng.integers(-90, 91, n)
        if fmt in (1, 3, 6, 7, 8):
            las.gps_time = rng.uniform(0, 6e5, n)
        if fmt in (2, 3, 7, 8):
            las.red = rng.integers(0, 65536, n)
            las.green = rng.integers(0, 65536, n)
            las.blue = rng.integers(0, 65536, n)
        if fmt == 8:
            las.nir = rng.integers(0, 65536, n)
        las.height = rng.normal(size=n)
        las.tag = rng.integers(0, 65536, n)
        las.write(name)
        a = laspy.read(name)

        out = run("inspect", name).stdout
        assert f"{n} rows" in out, out
        assert ext in out.lower(), out

        # Read into Arrow (identity pose), checked with pyarrow.
        arrow = f"{name}.arrow"
        run("transform", name, arrow, "--pose", "0,0,0,1,0,0,0", "--quiet")
        tb = ipc.open_file(arrow).read_all()
        assert b"rigid:las_header" in tb.schema.metadata, tb.schema.metadata
        pairs = {"Intensity": "intensity", "ReturnNumber": "return_number",
                 "NumberOfReturns": "number_of_returns", "Classification": "classification",
                 "UserData": "user_data", "PointSourceId": "point_source_id",
                 "Synthetic": "synthetic", "KeyPoint": "key_point", "Withheld": "withheld",
                 "ScanDirectionFlag": "scan_direction_flag",
                 "EdgeOfFlightLine": "edge_of_flight_line", "height": "height", "tag": "tag"}
        if fmt in (1, 3, 6, 7, 8):
            pairs["GpsTime"] = "gps_time"
        if fmt in (2, 3, 7, 8):
            pairs.update(Red="red", Green="green", Blue="blue")
        if fmt == 8:
            pairs["Infrared"] = "nir"
        if fmt >= 6:
            pairs.update(Overlap="overlap", ScanChannel="scanner_channel")
        else:
            pairs["ScanAngleRank"] = "scan_angle_rank"
        for col, dim in pairs.items():
            got = tb.column(col).to_numpy()
            assert np.array_equal(got, np.asarray(a[dim]).astype(got.dtype)), (name, col)
        if fmt >= 6:
            sa = tb.column("ScanAngleRank").to_numpy()
            assert sa.dtype == np.float32
            assert np.abs(sa - np.asarray(a.scan_angle) * 0.006).max() < 1e-4, name
        for col, v in [("X", a.x), ("Y", a.y), ("Z", a.z)]:
            assert np.abs(tb.column(col).to_numpy() - np.asarray(v)).max() < 1e-9, (name, col)

        # Transform into the same format; laspy reads it back.
        moved = f"{tmp}/moved{fmt}.{ext}"
        run("transform", name, moved, "--pose", pose, "--quiet")
        b = laspy.read(moved)
        assert b.header.point_format.id == fmt, (name, b.header.point_format.id)
        assert str(b.header.version) == str(a.header.version), (name, b.header.version)
        assert b.header.point_count == n
        assert list(b.header.number_of_points_by_return) == list(a.header.number_of_points_by_return), name
        for d in a.point_format.dimension_names:
            if d in ("X", "Y", "Z"):
                continue
            assert np.array_equal(np.asarray(a[d]), np.asarray(b[d])), (name, d)
        p = np.vstack([a.x, a.y, a.z])
        want = R @ p + t[:, None]
        got = np.vstack([b.x, b.y, b.z])
        err = np.abs(want - got).max(axis=1)
        assert (err <= 0.0005 + 1e-9).all(), (name, err)
        assert np.array_equal(b.header.mins, got.min(axis=1)), (name, b.header.mins, got.min(axis=1))
        assert np.array_equal(b.header.maxs, got.max(axis=1)), (name, b.header.maxs, got.max(axis=1))
        wkts = [v for v in b.header.vlrs if isinstance(v, laspy.vlrs.known.WktCoordinateSystemVlr)]
        assert wkts and wkts[0].string.rstrip("\0") == WKT, (name, b.header.vlrs)
print("laspy checks passed")
"#;

/// Runs the laspy check with `py`; panics with its output when a check fails.
pub fn run(py: &OsStr) {
    let t = Tmp::new();
    let out = Command::new(py)
        .arg("-c")
        .arg(SCRIPT)
        .arg(BIN)
        .arg(&t.0)
        .output()
        .expect("run python");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "laspy check failed:\n{text}");
    assert!(text.contains("laspy checks passed"), "{text}");
}
