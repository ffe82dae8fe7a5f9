//! Writing: round trips bit for bit, KITTI matrices, f32 columns, and the refusals (no output
//! left behind).

use super::*;

/// Values whose shortest forms are awkward: many digits, tiny, huge, negative zero.
const AWKWARD: [f64; 6] = [
    1305031102.175304,
    0.1,
    -0.0,
    1e-300,
    -1.7976931348623157e308,
    std::f64::consts::PI,
];

#[test]
fn tum_round_trips_bit_for_bit() {
    let d = Dir::new();
    // evo-style input: 6 decimals, a comment header.
    let src = d.file(
        "evo.tum",
        "# timestamp x y z q_x q_y q_z q_w\n\
         1305031102.175304 1.340500 0.626600 1.657500 0.657400 0.612600 -0.294900 -0.324800\n\
         1305031102.211214 1.338600 0.626500 1.659000 0.656600 0.612100 -0.295600 -0.326900\n",
    );
    let (_, a) = read(&src).unwrap();
    let out = d.path("out.tum");
    write(&out, OutputFormat::Tum, &a).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248"
    );
    let (_, b) = read(&out).unwrap();
    assert_eq!(a, b, "the numbers read back are the numbers written");
    // Awkward values (in every column) survive bit for bit, and rigid's own TUM is a fixed point.
    let mut cols: Vec<(&str, ArrayRef)> = vec![("t", f64s(&AWKWARD))];
    for (k, name) in ["tx", "ty", "tz", "qw", "qx", "qy", "qz"]
        .iter()
        .enumerate()
    {
        let mut v = AWKWARD;
        v.rotate_left(k % AWKWARD.len());
        cols.push((name, f64s(&v)));
    }
    let awkward = batch(cols);
    let first = d.path("a.tum");
    write(&first, OutputFormat::Tum, std::slice::from_ref(&awkward)).unwrap();
    let (_, back) = read(&first).unwrap();
    for name in ["t", "tx", "ty", "tz", "qw", "qx", "qy", "qz"] {
        let want: Vec<u64> = col(std::slice::from_ref(&awkward), name)
            .iter()
            .map(|v| v.to_bits())
            .collect();
        let got: Vec<u64> = col(&back, name).iter().map(|v| v.to_bits()).collect();
        assert_eq!(got, want, "{name}");
    }
    let second = d.path("b.tum");
    write(&second, OutputFormat::Tum, &back).unwrap();
    assert_eq!(
        std::fs::read(&first).unwrap(),
        std::fs::read(&second).unwrap()
    );
    // Short lines: exponent form for the extremes.
    assert!(
        std::fs::read_to_string(&first)
            .unwrap()
            .contains(" 1e-300 ")
    );
}

#[test]
fn kitti_lines_hold_the_matrix_of_the_quaternion() {
    let d = Dir::new();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    let b = batch(vec![
        ("t", f64s(&[0.0, 1.0])),
        ("tx", f64s(&[1.0, 0.5])),
        ("ty", f64s(&[2.0, 0.0])),
        ("tz", f64s(&[3.0, -1.0])),
        ("qw", f64s(&[1.0, h])),
        ("qx", f64s(&[0.0, 0.0])),
        ("qy", f64s(&[0.0, 0.0])),
        ("qz", f64s(&[0.0, h])),
    ]);
    // KITTI has no time stamp: `t` is allowed and not written.
    let out = d.path("out.kitti");
    write(&out, OutputFormat::Kitti, std::slice::from_ref(&b)).unwrap();
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "1 0 0 1 0 1 0 2 0 0 1 3");
    let v: Vec<f64> = lines[1].split(' ').map(|s| s.parse().unwrap()).collect();
    let want = [0.0, -1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -1.0];
    assert_eq!(v.len(), 12);
    for (g, w) in v.iter().zip(want) {
        assert!((g - w).abs() < 1e-15, "{lines:?}");
    }
    assert!(text.ends_with('\n') && lines.len() == 2);
    // And back: the same poses (the quaternion canonical, within rounding).
    let (_, back) = read(&out).unwrap();
    assert_eq!(col(&back, "tx"), [1.0, 0.5]);
    assert!((col(&back, "qz")[1] - h).abs() < 1e-15);
    assert!((col(&back, "qw")[1] - h).abs() < 1e-15);
}

#[test]
fn float32_columns_are_printed_as_float32() {
    let d = Dir::new();
    let b = batch(vec![
        ("t", f32s(&[0.1])),
        ("tx", f32s(&[0.1])),
        ("ty", f32s(&[1.0 / 3.0])),
        ("tz", f32s(&[-2.5])),
        ("qw", f32s(&[1.0])),
        ("qx", f32s(&[0.0])),
        ("qy", f32s(&[0.0])),
        ("qz", f32s(&[0.0])),
    ]);
    let out = d.path("f.tum");
    write(&out, OutputFormat::Tum, std::slice::from_ref(&b)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "0.1 0.1 0.33333334 -2.5 0 0 0 1\n"
    );
    let out = d.path("f.kitti");
    write(&out, OutputFormat::Kitti, std::slice::from_ref(&b)).unwrap();
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "1 0 0 0.1 0 1 0 0.33333334 0 0 1 -2.5\n"
    );
}

fn pose_cols() -> Vec<(&'static str, ArrayRef)> {
    vec![
        ("tx", f64s(&[1.0, 2.0])),
        ("ty", f64s(&[0.0, 0.0])),
        ("tz", f64s(&[0.0, 0.0])),
        ("qw", f64s(&[1.0, 1.0])),
        ("qx", f64s(&[0.0, 0.0])),
        ("qy", f64s(&[0.0, 0.0])),
        ("qz", f64s(&[0.0, 0.0])),
    ]
}

/// Writing `b` as `format` fails with a data error naming every needle, and leaves no file.
#[track_caller]
fn refused(b: &RecordBatch, format: OutputFormat, needles: &[&str]) {
    let d = Dir::new();
    let out = d.path(&format!("out.{}", format.extension()));
    let e = write(&out, format, std::slice::from_ref(b)).unwrap_err();
    assert!(matches!(e, Error::Unrepresentable { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.starts_with(&out), "{msg}");
    for n in needles {
        assert!(msg.contains(n), "{msg:?} lacks {n:?}");
    }
    assert!(d.names().is_empty(), "left behind: {:?}", d.names());
}

#[test]
fn tum_needs_a_time_column_and_never_makes_one_up() {
    let b = batch(pose_cols());
    refused(&b, OutputFormat::Tum, &["needs a time column 't'", "KITTI"]);
    // KITTI takes the same data.
    let d = Dir::new();
    write(&d.path("ok.kitti"), OutputFormat::Kitti, &[b]).unwrap();
}

#[test]
fn other_columns_are_refused_by_name() {
    let mut cols = pose_cols();
    cols.insert(0, ("t", f64s(&[0.0, 1.0])));
    cols.push(("intensity", f64s(&[0.0, 1.0])));
    cols.insert(2, ("frame", f64s(&[0.0, 1.0])));
    let b = batch(cols);
    for f in [OutputFormat::Tum, OutputFormat::Kitti] {
        refused(
            &b,
            f,
            &[
                "'frame', 'intensity' are in the way",
                "no flag to drop columns",
            ],
        );
    }
    // No pose at all.
    let b = batch(vec![("x", f64s(&[1.0]))]);
    refused(&b, OutputFormat::Kitti, &["needs a pose", "x: Float64"]);
    // A time column of another type.
    let mut cols = pose_cols();
    cols.push((
        "t",
        Arc::new(rigid_arrow::arrow_array::Int64Array::from(vec![1, 2])) as ArrayRef,
    ));
    refused(
        &batch(cols),
        OutputFormat::Tum,
        &["column 't' has type Int64"],
    );
}

#[test]
fn rows_a_line_cannot_hold_are_refused_naming_the_row() {
    let mut cols = pose_cols();
    cols.insert(0, ("t", f64s(&[0.0, 1.0])));
    cols[1] = ("tx", f64s(&[1.0, f64::NAN]));
    refused(
        &batch(cols.clone()),
        OutputFormat::Tum,
        &["row 1", "'tx'", "NaN"],
    );
    cols[1] = ("tx", f64s(&[1.0, 2.0]));
    cols[4] = ("qw", f64s(&[0.0, 1.0]));
    refused(
        &batch(cols.clone()),
        OutputFormat::Kitti,
        &["row 0", "zero"],
    );
    cols[4] = ("qw", f64s(&[1.0, 1.0]));
    cols[0] = (
        "t",
        Arc::new(Float64Array::from(vec![Some(0.0), None])) as ArrayRef,
    );
    refused(&batch(cols), OutputFormat::Tum, &["row 1", "'t' is null"]);
}

#[test]
fn rows_are_numbered_over_the_batches_written() {
    let d = Dir::new();
    let out = d.path("two.tum");
    let mut cols = pose_cols();
    cols.insert(0, ("t", f64s(&[0.0, 1.0])));
    let good = batch(cols.clone());
    cols[1] = ("tx", f64s(&[1.0, f64::INFINITY]));
    let bad = batch(cols);
    let e = write(&out, OutputFormat::Tum, &[good, bad]).unwrap_err();
    assert!(e.to_string().contains("row 3"), "{e}");
    assert!(d.names().is_empty(), "{:?}", d.names());
}

#[test]
fn a_list_pose_is_refused_with_the_way_to_flatten_it() {
    use rigid_arrow::arrow_array::FixedSizeListArray;
    use rigid_arrow::arrow_schema::{DataType, Field};
    let list = FixedSizeListArray::try_new(
        Arc::new(Field::new("item", DataType::Float64, false)),
        3,
        f64s(&[1.0, 2.0, 3.0]),
        None,
    )
    .unwrap();
    let b = batch(vec![
        ("translation", Arc::new(list) as ArrayRef),
        ("qw", f64s(&[1.0])),
        ("qx", f64s(&[0.0])),
        ("qy", f64s(&[0.0])),
        ("qz", f64s(&[0.0])),
    ]);
    refused(&b, OutputFormat::Kitti, &["flat columns", "translation"]);
}
