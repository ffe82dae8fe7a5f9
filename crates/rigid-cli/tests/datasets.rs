//! Datasets: a directory of files read as one input in file-name order, and the directory a
//! row-wise command writes for one (one file per input file, atomic); `convert` without `--to`
//! changes only the format.

mod common;

use common::*;

const POSE: &str = "1,2,3,1,0,0,0";

/// Writes `parts` point files of `rows[k]` rows each into the folder `dir` of `t` (x = the
/// row's index over the whole dataset), plus a `_SUCCESS` marker and a hidden file.
fn dataset(t: &Tmp, dir: &str, rows: &[usize]) -> Vec<f64> {
    std::fs::create_dir_all(t.path(dir)).unwrap();
    let mut all = Vec::new();
    let mut next = 0.0;
    for (k, &n) in rows.iter().enumerate() {
        let x: Vec<f64> = (0..n).map(|i| next + i as f64).collect();
        next += n as f64;
        all.extend(&x);
        let b = batch(vec![
            ("x", f64s(&x)),
            ("y", f64s(&vec![0.5; n])),
            ("z", f64s(&vec![-1.0; n])),
        ]);
        // Names sort in reading order whatever their creation order.
        write1(&format!("{}/part-{k:05}.arrow", t.path(dir)), &b);
    }
    std::fs::write(format!("{}/_SUCCESS", t.path(dir)), b"").unwrap();
    std::fs::write(format!("{}/.part-00000.arrow.crc", t.path(dir)), b"junk").unwrap();
    all
}

fn dir_files(p: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(p)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_directory_is_one_input_and_a_row_wise_output_is_one_file_per_input_file() {
    let t = Tmp::new();
    let x = dataset(&t, "in", &[3, 0, 5, 2]);
    let out = t.path("out");
    ok(&rigid(&[
        "transform",
        &t.path("in"),
        &out,
        "--pose",
        POSE,
        "--quiet",
    ]));
    assert_eq!(
        dir_files(&out),
        [
            "part-00000.arrow",
            "part-00001.arrow",
            "part-00002.arrow",
            "part-00003.arrow"
        ]
    );
    let mut got = Vec::new();
    for (k, n) in [3usize, 0, 5, 2].into_iter().enumerate() {
        let (_, b) = read(&format!("{out}/part-{k:05}.arrow"));
        let xs = col(&b, "x");
        assert_eq!(xs.len(), n, "part {k}");
        got.extend(xs);
        assert!(col(&b, "y").iter().all(|&v| v == 2.5));
    }
    let want: Vec<f64> = x.iter().map(|v| v + 1.0).collect();
    assert_eq!(got, want);
    // Nothing else beside OUT (no temporary directory left).
    assert_eq!(t.files(), ["in", "out"]);

    // An aggregating command reads the whole dataset into one output: inspect counts every row.
    let o = rigid(&["inspect", &t.path("in"), "--json"]);
    ok(&o);
    let report = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        report.contains("\"rows\":10") || report.contains("\"rows\": 10"),
        "{report}"
    );
}

#[test]
fn the_dataset_output_format_follows_format_or_the_extension() {
    let t = Tmp::new();
    dataset(&t, "in", &[2, 2]);
    let out = t.path("out");
    ok(&rigid(&[
        "transform",
        &t.path("in"),
        &out,
        "--pose",
        POSE,
        "--format",
        "stream",
        "--quiet",
    ]));
    assert_eq!(dir_files(&out), ["part-00000.arrows", "part-00001.arrows"]);
    let (_, b) = read(&format!("{out}/part-00001.arrows"));
    assert_eq!(col(&b, "x"), [3.0, 4.0]);
}

#[test]
fn dataset_refusals_name_the_file_and_leave_nothing() {
    let t = Tmp::new();
    dataset(&t, "in", &[2, 2]);
    // OUT exists and is not empty; OUT is stdout.
    std::fs::create_dir_all(t.path("taken/x")).unwrap();
    let o = rigid(&["transform", &t.path("in"), &t.path("taken"), "--pose", POSE]);
    fails(&o, 2, &["taken", "exists"]);
    let o = rigid(&["transform", &t.path("in"), "-", "--pose", POSE]);
    fails(&o, 2, &["directory"]);
    // A part with other columns: an error naming it, no OUT.
    let b = batch(vec![("x", f64s(&[1.0])), ("y", f64s(&[1.0]))]);
    write1(&format!("{}/part-00009.arrow", t.path("in")), &b);
    let out = t.path("out");
    let o = rigid(&["transform", &t.path("in"), &out, "--pose", POSE]);
    fails(&o, 1, &["part-00009.arrow", "columns differ"]);
    assert!(!exists(&out));
    assert_eq!(t.files(), ["in", "taken"]);
    // A partition subdirectory is refused, never skipped; so is an empty directory.
    std::fs::create_dir_all(t.path("in/key=1")).unwrap();
    let o = rigid(&["transform", &t.path("in"), &out, "--pose", POSE]);
    fails(&o, 1, &["key=1", "partitioned"]);
    std::fs::create_dir_all(t.path("empty")).unwrap();
    let o = rigid(&["inspect", &t.path("empty")]);
    fails(&o, 1, &["empty", "without data files"]);
}

#[test]
fn convert_without_to_changes_only_the_format() {
    let t = Tmp::new();
    let (input, _) = cloud(&t, "in.arrow", 1000);
    let out = t.path("out.arrows");
    ok(&rigid(&["convert", &input, &out, "--quiet"]));
    let (s0, b0) = read(&input);
    let (s1, b1) = read(&out);
    assert_eq!(s0, s1);
    for c in ["x", "y", "z", "intensity"] {
        // Bit for bit (the generated cloud has NaN points).
        let bits = |b: &[arrow_array::RecordBatch]| -> Vec<u64> {
            col(b, c).iter().map(|v| v.to_bits()).collect()
        };
        assert_eq!(bits(&b0), bits(&b1), "{c}");
    }
    // --from alone is a usage error (it means nothing without --to).
    let o = rigid(&["convert", &input, &t.path("o.arrow"), "--from", "quat"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
