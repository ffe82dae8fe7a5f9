//! Whole files: `generate` and `inspect`, a 1M-row bit-exact round trip, Python readers.

use super::*;

#[test]
fn generate_and_inspect() {
    let t = Tmp::new();
    // `rigid generate KIND NAME` (1000 rows, seed 3, batches of 300, f32), read back.
    let generate = |kind: &str, name: &str| {
        let p = t.path(name);
        ok(&rigid(&[
            "generate",
            kind,
            &p,
            "--n",
            "1000",
            "--seed",
            "3",
            "--batch-size",
            "300",
            "--float",
            "f32",
        ]));
        read(&p)
    };
    for (kind, cols) in [
        ("points", &["x", "y", "z", "intensity", "frame"][..]),
        ("rotations", &["group", "qw", "qx", "qy", "qz"][..]),
        (
            "poses",
            &["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"][..],
        ),
        ("twists", &["vx", "vy", "vz", "wx", "wy", "wz", "dt"][..]),
    ] {
        let name = format!("{kind}.arrow");
        let (s, b) = generate(kind, &name);
        assert_eq!(names(&s), cols, "{kind}");
        assert_eq!(b.len(), 4);
        assert_eq!(b.iter().map(|x| x.num_rows()).sum::<usize>(), 1000);
        let o = t.run("inspect", &[name.as_str()], &[]);
        ok(&o);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("1000 rows in 4 batches"), "{text}");
        // Same seed, same data.
        assert_eq!(generate(kind, "again.arrow").1, b);
    }
    let o = t.run("inspect", &["poses.arrow"], &["--json"]);
    ok(&o);
    let j = String::from_utf8_lossy(&o.stdout);
    assert!(
        j.contains("\"role\":\"pose\"") && j.contains("\"batches\":4"),
        "{j}"
    );
    // generate + convert + average on generated rotations.
    let (_, a) = t.run_read(
        "average",
        &["rotations.arrow", "avg.arrow"],
        &["--group", "group"],
    );
    assert!(a[0].num_rows() > 1);
}

/// A 1M-row round trip: pass-through columns bit-exact (NaN payloads, −0.0, subnormals), and
/// the identity pose leaves the points' bits too.
#[test]
fn million_rows_pass_through_bit_exact() {
    let t = Tmp::new();
    let n = 1_000_000usize;
    let specials: [u64; 6] = [
        0x7ff8_0000_dead_beef, // quiet NaN with payload
        0xfff0_0000_0000_0001, // signalling NaN, sign set
        0x8000_0000_0000_0000, // -0.0
        0x0000_0000_0000_0001, // smallest subnormal
        0x000f_ffff_ffff_ffff, // largest subnormal
        0x3ff0_0000_0000_0000,
    ];
    let bits: Vec<u64> = (0..n).map(|i| specials[i % 6]).collect();
    let extra = Float64Array::from(bits.iter().map(|&b| f64::from_bits(b)).collect::<Vec<_>>());
    let f32bits: Vec<u32> = (0..n)
        .map(|i| [0x7fc0_1234u32, 0x8000_0000, 0x0000_0001, 0x7f80_0001][i % 4])
        .collect();
    let extra32 = Float32Array::from(
        f32bits
            .iter()
            .map(|&b| f32::from_bits(b))
            .collect::<Vec<_>>(),
    );
    let xs: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
    let mk = |lo: usize, hi: usize| {
        batch(vec![
            ("payload", Arc::new(extra.slice(lo, hi - lo)) as ArrayRef),
            ("x", f64s(&xs[lo..hi])),
            ("y", f64s(&xs[lo..hi])),
            ("z", f64s(&xs[lo..hi])),
            ("p32", Arc::new(extra32.slice(lo, hi - lo)) as ArrayRef),
        ])
    };
    let batches: Vec<RecordBatch> = (0..n)
        .step_by(250_000)
        .map(|lo| mk(lo, lo + 250_000))
        .collect();
    t.write("big.arrow", &batches);
    let (_, out) = t.run_read(
        "transform",
        &["big.arrow", "out.arrow"],
        &["--pose", "0,0,0,1,0,0,0", "--compression", "zstd"],
    );
    let mut got = Vec::with_capacity(n);
    let mut got32 = Vec::with_capacity(n);
    for b in &out {
        let p = b
            .column_by_name("payload")
            .unwrap()
            .as_any()
            .downcast_ref::<Float64Array>()
            .unwrap();
        got.extend(p.values().iter().map(|v| v.to_bits()));
        let p = b
            .column_by_name("p32")
            .unwrap()
            .as_any()
            .downcast_ref::<Float32Array>()
            .unwrap();
        got32.extend(p.values().iter().map(|v| v.to_bits()));
    }
    assert!(got == bits, "f64 pass-through bit-exact");
    assert!(got32 == f32bits, "f32 pass-through bit-exact");
    let x = col(&out, "x");
    assert!(
        x.iter().zip(&xs).all(|(a, b)| a.to_bits() == b.to_bits()),
        "identity pose is exact"
    );
}

#[test]
fn python_clients_read_the_output() {
    let Some(py) = std::env::var_os("RIGID_TEST_PYTHON") else {
        eprintln!(
            "SKIPPED python_clients_read_the_output: RIGID_TEST_PYTHON is not set (scripts/test.sh sets it)"
        );
        return;
    };
    let t = Tmp::new();
    let q = quats_of(100, 2);
    t.write1("q.arrow", &quat_batch(&q, false));
    ok(&t.run("convert", &["q.arrow", "m.arrow"], &["--to", "matrix"]));
    ok(&t.run(
        "convert",
        &["q.arrow", "v.arrows"],
        &["--to", "rotvec", "--compression", "lz4"],
    ));
    let script = format!(
        r#"
import math, sys
import pyarrow as pa, pyarrow.ipc as ipc
m = ipc.open_file({m:?}).read_all()
assert m.column_names == ["id", "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"], m.column_names
assert m.num_rows == 100
assert m.column("id").to_pylist() == list(range(100))
qs = {q:?}
for i, (w, x, y, z) in enumerate(qs):
    r00 = 1 - 2 * (y * y + z * z)
    r01 = 2 * (x * y - w * z)
    assert abs(m.column("r00")[i].as_py() - r00) < 1e-12, i
    assert abs(m.column("r01")[i].as_py() - r01) < 1e-12, i
v = ipc.open_stream({v:?}).read_all()
for i in range(100):
    th = math.sqrt(sum(v.column(c)[i].as_py() ** 2 for c in ["rx", "ry", "rz"]))
    assert 0 <= th <= math.pi + 1e-12
    w = abs(qs[i][0])
    assert abs(math.cos(th / 2) - w) < 1e-9, (i, th, w)
try:
    import polars as pl
except ImportError:
    print("polars not installed: skipped the polars check")
else:
    df = pl.read_ipc({m:?})
    assert df.height == 100 and df["id"].to_list() == list(range(100))
    assert abs(df["r22"][5] - m.column("r22")[5].as_py()) == 0
    print("polars ok")
print("pyarrow ok")
"#,
        m = t.path("m.arrow"),
        v = t.path("v.arrows"),
        q = q.iter().map(|x| x.to_vec()).collect::<Vec<_>>(),
    );
    let o = std::process::Command::new(py)
        .arg("-c")
        .arg(&script)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "python: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("{}", String::from_utf8_lossy(&o.stdout));
}
