//! Input and output streams: stdin and stdout, empty inputs, inputs that fail cleanly.

use super::*;

#[test]
fn streams_through_stdin_and_stdout() {
    let q = quats_of(50, 3);
    let b1 = quat_batch(&q[..20], false);
    let b0 = quat_batch(&[], false);
    let b2 = quat_batch(&q[20..], false);
    let bytes = stream_bytes(&b1.schema(), &[b1, b0, b2]);
    let o = rigid_stdin(&["--quiet", "convert", "-", "-", "--to", "rotvec"], &bytes);
    ok(&o);
    assert!(o.stderr.is_empty(), "--quiet: nothing on stderr");
    let (s, out) = read_bytes(o.stdout);
    assert_eq!(out.len(), 3, "batch by batch, zero-row batch kept");
    assert_eq!(out[1].num_rows(), 0);
    assert!(s.index_of("rx").is_ok());
    let ids = out
        .iter()
        .flat_map(|b| {
            b.column(0)
                .as_any()
                .downcast_ref::<Int64Array>()
                .unwrap()
                .values()
                .to_vec()
        })
        .collect::<Vec<_>>();
    let want: Vec<i64> = (0..20).chain(0..30).collect();
    assert_eq!(ids, want, "rows stay in order");
    // The file format on stdin is read too; inspect reports it.
    let t = Tmp::new();
    t.write1("q.arrow", &quat_batch(&q, true));
    let bytes = std::fs::read(t.path("q.arrow")).unwrap();
    let o = rigid_stdin(&["inspect", "-", "--json"], &bytes);
    ok(&o);
    let j = String::from_utf8_lossy(&o.stdout);
    assert!(
        j.contains("\"rows\":50") && j.contains("\"role\":\"quaternion\""),
        "{j}"
    );
}

#[test]
fn empty_inputs() {
    let t = Tmp::new();
    let b = quat_batch(&[], false);
    write_file(&t.path("e.arrow"), &b.schema(), &[]);
    let (s, m) = t.run_read("convert", &["e.arrow", "m.arrow"], &["--to", "matrix"]);
    assert!(m.is_empty() && s.index_of("r22").is_ok());
    ok(&t.run("accumulate", &["e.arrow", "a.arrow"], &[]));
    let (_, g) = t.run_read("average", &["e.arrow", "g.arrow"], &["--group", "id"]);
    assert_eq!(g.iter().map(|b| b.num_rows()).sum::<usize>(), 0);
    t.run_fails_no_output("average", &["e.arrow", "g2.arrow"], &[], &["no rotations"]);
    // A zero-byte file is not Arrow.
    std::fs::write(t.path("zero.arrow"), b"").unwrap();
    t.run_fails_no_output(
        "convert",
        &["zero.arrow", "x.arrow"],
        &["--to", "matrix"],
        &["zero.arrow"],
    );
}

#[test]
fn bad_inputs_fail_cleanly() {
    let t = Tmp::new();
    let q = quat_batch(&quats_of(10, 5), false);
    t.write("good.arrow", &[q.clone(), q.clone()]);
    let good = t.path("good.arrow");
    let out = t.path("out.arrow");
    let check = |o: std::process::Output, needles: &[&str]| {
        fails(&o, 1, needles);
        assert!(!exists(&out), "no output for {needles:?}");
        assert_eq!(
            t.files().iter().filter(|f| f.contains("tmp")).count(),
            0,
            "no temp files"
        );
    };
    // `rigid convert NAME out.arrow FLAG…`, NAME a file of the folder.
    let convert = |input: &str, flags: &[&str]| t.run("convert", &[input, "out.arrow"], flags);
    // Missing column.
    let b = f64_batch(&[("qw", [1.0]), ("qx", [0.0]), ("qy", [0.0])]);
    t.write1("miss.arrow", &b);
    check(
        convert("miss.arrow", &["--to", "matrix", "--from", "quat"]),
        &["miss.arrow", "'qz'"],
    );
    check(
        t.run("invert", &["miss.arrow", "out.arrow"], &[]),
        &["miss.arrow", "qz"],
    );
    // Mistyped column.
    let x: ArrayRef = Arc::new(Int32Array::from(vec![1]));
    let b = batch(vec![("x", x), ("y", f64s(&[0.0])), ("z", f64s(&[0.0]))]);
    t.write1("type.arrow", &b);
    check(
        t.run("transform", &["type.arrow", "out.arrow"], &["--pose", POSE]),
        &["type.arrow", "'x'", "Int32"],
    );
    // Nulls.
    let qy: ArrayRef = Arc::new(Float64Array::from(vec![Some(0.0), None, Some(0.0)]));
    let b = batch(vec![
        ("qw", f64s(&[1.0; 3])),
        ("qx", f64s(&[0.0; 3])),
        ("qy", qy),
        ("qz", f64s(&[0.0; 3])),
    ]);
    t.write("null.arrow", &[b.clone(), b.clone()]);
    check(
        convert("null.arrow", &["--to", "rotvec"]),
        &["null.arrow", "'qy'", "row 1", "null"],
    );
    // ... or passed through on request, keeping the null bit.
    let (_, r) = t.run_read(
        "convert",
        &["null.arrow", "out.arrow"],
        &["--to", "rotvec", "--nulls", "pass"],
    );
    assert!(r[0].column_by_name("rx").unwrap().is_null(1));
    std::fs::remove_file(&out).unwrap();
    // Truncated and corrupted files.
    let bytes = std::fs::read(&good).unwrap();
    std::fs::write(t.path("trunc.arrow"), &bytes[..bytes.len() / 2]).unwrap();
    check(
        convert("trunc.arrow", &["--to", "matrix"]),
        &["trunc.arrow"],
    );
    let mut corrupt = bytes.clone();
    let mid = corrupt.len() / 3;
    for b in &mut corrupt[mid..mid + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(t.path("corrupt.arrow"), &corrupt).unwrap();
    let o = convert("corrupt.arrow", &["--to", "matrix"]);
    // Flipped bits inside float data are valid floats; elsewhere they are an error. Either way:
    // no panic, one line, and no output unless it succeeded.
    if !o.status.success() {
        check(o, &["corrupt.arrow"]);
    } else {
        std::fs::remove_file(&out).unwrap();
    }
    let stream = stream_bytes(&q.schema(), &[q.clone(), q.clone()]);
    let o = rigid_stdin(
        &["convert", "-", &out, "--to", "matrix"],
        &stream[..stream.len() - 100],
    );
    check(o, &["-"]);
    std::fs::write(t.path("text.arrow"), b"hello, this is not arrow").unwrap();
    check(
        convert("text.arrow", &["--to", "matrix"]),
        &["text.arrow", "not"],
    );
    check(
        convert("nope.arrow", &["--to", "matrix"]),
        &["nope.arrow", "cannot open"],
    );
    // OUT = IN.
    t.run_fails(
        "convert",
        &["good.arrow", "good.arrow"],
        &["--to", "matrix"],
        &["overwrite the input"],
    );
    assert_eq!(std::fs::read(&good).unwrap(), bytes);
    // An unwritable folder (a file standing where the folder should be; chmod does not stop root).
    let o = rigid(&[
        "convert",
        &good,
        &format!("{good}/out.arrow"),
        "--to",
        "matrix",
    ]);
    fails(&o, 1, &["out.arrow", "cannot create"]);
    // Mid-stream failure on stdout: the stream ends without its end-of-stream marker.
    let bad = quat_batch(&[[0.0; 4]], false);
    let bytes = stream_bytes(&q.schema(), &[q.clone(), bad]);
    let o = rigid_stdin(&["convert", "-", "-", "--to", "matrix"], &bytes);
    fails(&o, 1, &["row 10", "zero norm"]);
    assert!(!o.stdout.ends_with(&[0xff, 0xff, 0xff, 0xff, 0, 0, 0, 0]));
}
