//! Results never depend on batching: every row-wise and carried-state command, run on the same
//! rows written as batches of 1, 7 and 65536 rows, Float32 and Float64, clean and with bad rows
//! at batch boundaries (with `--invalid nan`, and without: the same error), gives the same
//! output values bit for bit.

mod common;

use std::path::Path;
use std::process::Output;
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::types::{Int64Type, UInt32Type};
use arrow_array::{Array, ArrayRef, Float32Array, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use common::*;

/// The batch sizes every input is written at; the last is the reference (one batch).
const SIZES: [usize; 3] = [1, 7, 65536];

/// Rows of the main inputs.
const N: usize = 40;

/// Rows made bad in the `-bad` inputs: the last row of a batch of 7 (6, 20), the first of the
/// next one (7, 21 … 7 is also next to 6), and the last row of the file.
const BAD: [usize; 4] = [6, 7, 20, N - 1];

/// `rigid ARGS` run in `dir` (so that messages name the same relative paths at every size).
fn rigid_in(dir: &Path, args: &[&str]) -> Output {
    std::process::Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .output()
        .unwrap()
}

/// The one batch of a file (written with a batch size above its rows).
fn one_batch(path: &str) -> RecordBatch {
    let (_, b) = read(path);
    assert_eq!(b.len(), 1, "{path}");
    b.into_iter().next().unwrap()
}

/// `b` with column `name` set to `v` in row `row` (Float32 or Float64 column).
fn set(b: &RecordBatch, name: &str, row: usize, v: f64) -> RecordBatch {
    let i = b.schema().index_of(name).unwrap();
    let a = b.column(i);
    let new: ArrayRef = match a.data_type() {
        DataType::Float64 => {
            let mut x = a
                .as_primitive::<arrow_array::types::Float64Type>()
                .values()
                .to_vec();
            x[row] = v;
            Arc::new(Float64Array::from(x))
        }
        DataType::Float32 => {
            let mut x = a
                .as_primitive::<arrow_array::types::Float32Type>()
                .values()
                .to_vec();
            x[row] = v as f32;
            Arc::new(Float32Array::from(x))
        }
        t => panic!("{name} is {t}"),
    };
    let mut cols = b.columns().to_vec();
    cols[i] = new;
    RecordBatch::try_new(b.schema(), cols).unwrap()
}

/// `b` with a Float64 column `name` appended.
fn append(b: &RecordBatch, name: &str, v: Vec<f64>) -> RecordBatch {
    let mut fields: Vec<Field> = b.schema().fields().iter().map(|f| (**f).clone()).collect();
    fields.push(Field::new(name, DataType::Float64, false));
    let mut cols = b.columns().to_vec();
    cols.push(Arc::new(Float64Array::from(v)));
    RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap()
}

/// Writes `b` into `dir/name` as batches of `size` rows.
fn write_sized(dir: &Path, name: &str, b: &RecordBatch, size: usize) {
    let n = b.num_rows();
    let parts: Vec<RecordBatch> = (0..n.div_ceil(size))
        .map(|k| b.slice(k * size, size.min(n - k * size)))
        .collect();
    let path = dir.join(name).to_string_lossy().into_owned();
    write_file(&path, &b.schema(), &parts);
}

/// Every value of every column of a file's batches, as bits, with the column names and types.
fn values(path: &Path) -> (Vec<(String, DataType)>, Vec<Vec<u64>>) {
    let (schema, batches) = read(&path.to_string_lossy());
    let fields: Vec<(String, DataType)> = schema
        .fields()
        .iter()
        .map(|f| (f.name().clone(), f.data_type().clone()))
        .collect();
    let mut cols = vec![Vec::new(); fields.len()];
    for b in &batches {
        for (k, a) in b.columns().iter().enumerate() {
            assert_eq!(a.null_count(), 0, "{path:?}: nulls in {}", fields[k].0);
            let c = &mut cols[k];
            match a.data_type() {
                DataType::Float64 => c.extend(
                    a.as_primitive::<arrow_array::types::Float64Type>()
                        .values()
                        .iter()
                        .map(|x| x.to_bits()),
                ),
                DataType::Float32 => c.extend(
                    a.as_primitive::<arrow_array::types::Float32Type>()
                        .values()
                        .iter()
                        .map(|x| u64::from(x.to_bits())),
                ),
                DataType::Int64 => c.extend(
                    a.as_primitive::<Int64Type>()
                        .values()
                        .iter()
                        .map(|&x| x as u64),
                ),
                DataType::UInt32 => c.extend(
                    a.as_primitive::<UInt32Type>()
                        .values()
                        .iter()
                        .map(|&x| u64::from(x)),
                ),
                DataType::Boolean => c.extend(a.as_boolean().iter().map(|x| u64::from(x.unwrap()))),
                t => panic!("{path:?}: column type {t}"),
            }
        }
    }
    (fields, cols)
}

/// One command: its name, inputs (`@stem` is written at each batch size, in its `-bad` form in
/// the bad runs; a plain name is one fixed file) and flags.
struct Case {
    what: &'static str,
    sub: &'static str,
    inputs: &'static [&'static str],
    flags: &'static [&'static str],
}

const CASES: &[Case] = &[
    Case {
        what: "convert quat",
        sub: "convert",
        inputs: &["@rot"],
        flags: &["--to", "quat"],
    },
    Case {
        what: "convert rotvec",
        sub: "convert",
        inputs: &["@rot"],
        flags: &["--to", "rotvec"],
    },
    Case {
        what: "convert matrix",
        sub: "convert",
        inputs: &["@rot"],
        flags: &["--to", "matrix"],
    },
    Case {
        what: "convert euler",
        sub: "convert",
        inputs: &["@rot"],
        flags: &["--to", "euler-zyx"],
    },
    Case {
        what: "convert matrix to quat",
        sub: "convert",
        inputs: &["@mat"],
        flags: &["--to", "quat"],
    },
    Case {
        what: "convert matrix to euler",
        sub: "convert",
        inputs: &["@mat"],
        flags: &["--to", "euler-zyx"],
    },
    Case {
        what: "convert rotvec to matrix",
        sub: "convert",
        inputs: &["@rotvec"],
        flags: &["--to", "matrix"],
    },
    Case {
        what: "convert pose",
        sub: "convert",
        inputs: &["@poses"],
        flags: &["--to", "pose"],
    },
    Case {
        what: "convert twist",
        sub: "convert",
        inputs: &["@poses"],
        flags: &["--to", "twist"],
    },
    Case {
        what: "convert twist to pose",
        sub: "convert",
        inputs: &["@tw"],
        flags: &["--to", "pose"],
    },
    Case {
        what: "transform pose",
        sub: "transform",
        inputs: &["@points"],
        flags: &["--pose", "1,-2,3,0.9,0.1,-0.3,0.2"],
    },
    Case {
        what: "transform pose inverse",
        sub: "transform",
        inputs: &["@points"],
        flags: &["--pose", "1,-2,3,0.9,0.1,-0.3,0.2", "--inverse"],
    },
    Case {
        what: "transform poses",
        sub: "transform",
        inputs: &["@points"],
        flags: &["--poses", "table.arrow", "--index", "frame"],
    },
    Case {
        what: "transform poses inverse",
        sub: "transform",
        inputs: &["@points"],
        flags: &["--poses", "table.arrow", "--index", "frame", "--inverse"],
    },
    Case {
        what: "compose poses",
        sub: "compose",
        inputs: &["@poses", "@poses2"],
        flags: &[],
    },
    Case {
        what: "compose one pose",
        sub: "compose",
        inputs: &["@poses", "pose1.arrow"],
        flags: &[],
    },
    Case {
        what: "compose quaternions",
        sub: "compose",
        inputs: &["@rot", "@rot2"],
        flags: &[],
    },
    Case {
        what: "compose one quaternion",
        sub: "compose",
        inputs: &["@rot", "rot1.arrow"],
        flags: &[],
    },
    Case {
        what: "invert poses",
        sub: "invert",
        inputs: &["@poses"],
        flags: &[],
    },
    Case {
        what: "invert quaternions",
        sub: "invert",
        inputs: &["@rot"],
        flags: &[],
    },
    Case {
        what: "relative poses",
        sub: "relative",
        inputs: &["@poses"],
        flags: &[],
    },
    Case {
        what: "relative quaternions",
        sub: "relative",
        inputs: &["@rot"],
        flags: &[],
    },
    Case {
        what: "accumulate poses",
        sub: "accumulate",
        inputs: &["@poses"],
        flags: &[],
    },
    Case {
        what: "accumulate quaternions",
        sub: "accumulate",
        inputs: &["@rot"],
        flags: &[],
    },
    Case {
        what: "integrate world dt",
        sub: "integrate",
        inputs: &["@gyro"],
        flags: &["--frame", "world", "--initial", "0.9,0.1,-0.3,0.2"],
    },
    Case {
        what: "integrate body dt",
        sub: "integrate",
        inputs: &["@gyro"],
        flags: &["--frame", "body", "--dt", "dt"],
    },
    Case {
        what: "integrate world time",
        sub: "integrate",
        inputs: &["@gyro"],
        flags: &["--frame", "world", "--time", "t"],
    },
    Case {
        what: "integrate body time",
        sub: "integrate",
        inputs: &["@gyro"],
        flags: &[
            "--frame",
            "body",
            "--time",
            "t",
            "--initial",
            "0.9,0.1,-0.3,0.2",
        ],
    },
];

/// Batches by name.
type Named = Vec<(&'static str, RecordBatch)>;

/// The clean inputs of one width, one batch each: `(stem, batch)`; and the fixed files written
/// into every size's folder.
fn inputs(t: &Tmp, f32: bool) -> (Named, Named) {
    let float = if f32 { "f32" } else { "f64" };
    let make = |kind: &str, name: &str, n: usize, seed: &str, extra: &[&str]| {
        let p = t.path(name);
        let ns = n.to_string();
        let mut args = vec![
            "-q",
            "generate",
            kind,
            p.as_str(),
            "--n",
            &ns,
            "--seed",
            seed,
            "--float",
            float,
            "--batch-size",
            "65536",
        ];
        args.extend(extra);
        ok(&rigid(&args));
        one_batch(&p)
    };
    let rot = make("rotations", "rot.arrow", N, "1", &["--groups", "3"]);
    let rot2 = make("rotations", "rot2.arrow", N, "2", &[]);
    let poses = make("poses", "poses.arrow", N, "3", &[]);
    let poses2 = make("poses", "poses2.arrow", N, "4", &[]);
    let points = make("points", "points.arrow", N, "5", &["--groups", "5"]);
    let table = make("poses", "table.arrow", 5, "6", &[]);
    let twists = make("twists", "tw.arrow", N, "7", &[]);
    // The generator itself does not depend on the batch size either.
    for size in ["1", "7"] {
        let p = t.path(&format!("rot-{size}.arrow"));
        let ns = N.to_string();
        ok(&rigid(&[
            "-q",
            "generate",
            "rotations",
            &p,
            "--n",
            &ns,
            "--seed",
            "1",
            "--float",
            float,
            "--groups",
            "3",
            "--batch-size",
            size,
        ]));
        assert_eq!(
            values(Path::new(&p)),
            values(Path::new(&t.path("rot.arrow"))),
            "generate --batch-size {size}"
        );
    }
    let derived = |sub: &str, to: &str, name: &str| {
        let p = t.path(name);
        ok(&rigid(&["-q", sub, &t.path("rot.arrow"), &p, "--to", to]));
        one_batch(&p)
    };
    let mat = derived("convert", "matrix", "mat.arrow");
    let rotvec = derived("convert", "rotvec", "rotvec.arrow");
    let tw = {
        let p = t.path("tw-pose.arrow");
        ok(&rigid(&[
            "-q",
            "convert",
            &t.path("poses.arrow"),
            &p,
            "--to",
            "twist",
        ]));
        one_batch(&p)
    };
    // A gyro: twists' wx..wz and dt, with time stamps t (f64 seconds) whose steps are dt.
    let dt = col(std::slice::from_ref(&twists), "dt");
    let mut time = vec![0.0; N];
    for i in 1..N {
        time[i] = time[i - 1] + dt[i] * (1.0 + 0.01 * i as f64);
    }
    let gyro = append(&twists, "t", time);
    let batched = vec![
        ("rot", rot),
        ("rot2", rot2.clone()),
        ("poses", poses),
        ("poses2", poses2.clone()),
        ("points", points),
        ("mat", mat),
        ("rotvec", rotvec),
        ("tw", tw),
        ("gyro", gyro),
    ];
    let fixed = vec![
        ("table.arrow", table),
        ("pose1.arrow", poses2.slice(3, 1)),
        ("rot1.arrow", rot2.slice(5, 1)),
    ];
    (batched, fixed)
}

/// The bad form of an input: invalid values in rows [`BAD`] of its role.
fn bad(stem: &str, b: &RecordBatch) -> RecordBatch {
    let nan = f64::NAN;
    let mut b = b.clone();
    match stem {
        "rot" | "rot2" => {
            // Zero, NaN, infinite and zero quaternions.
            for c in ["qw", "qx", "qy", "qz"] {
                b = set(&b, c, BAD[0], 0.0);
                b = set(&b, c, BAD[3], 0.0);
            }
            b = set(&b, "qx", BAD[1], nan);
            b = set(&b, "qz", BAD[2], f64::INFINITY);
        }
        "poses" | "poses2" => {
            b = set(&b, "tx", BAD[0], nan);
            for c in ["qw", "qx", "qy", "qz"] {
                b = set(&b, c, BAD[1], 0.0);
            }
            b = set(&b, "qw", BAD[2], nan);
            b = set(&b, "ty", BAD[3], f64::NEG_INFINITY);
        }
        "points" => {
            for &r in &BAD {
                b = set(&b, "y", r, nan);
            }
        }
        "mat" => {
            // det = −1, NaN, det = 0, NaN.
            for c in ["r00", "r01", "r02"] {
                let v = col(std::slice::from_ref(&b), c)[BAD[0]];
                b = set(&b, c, BAD[0], -v);
                b = set(&b, c, BAD[2], 0.0);
            }
            b = set(&b, "r11", BAD[1], nan);
            b = set(&b, "r22", BAD[3], nan);
        }
        "rotvec" => {
            for &r in &BAD {
                b = set(&b, "ry", r, nan);
            }
        }
        "tw" => {
            for &r in &BAD {
                b = set(&b, "vz", r, f64::INFINITY);
            }
        }
        "gyro" => {
            // A negative duration at the end of a batch of 7 and a repeated time stamp at the
            // start of the next (every later orientation is NaN under --invalid nan).
            b = set(&b, "dt", 20, -0.01);
            let t20 = col(std::slice::from_ref(&b), "t")[20];
            b = set(&b, "t", 21, t20);
        }
        s => panic!("no bad form of {s}"),
    }
    b
}

fn run_all(f32: bool) {
    let t = Tmp::new();
    let (batched, fixed) = inputs(&t, f32);
    let dirs: Vec<std::path::PathBuf> = SIZES
        .iter()
        .map(|s| {
            let d = t.0.join(format!("b{s}"));
            std::fs::create_dir_all(&d).unwrap();
            d
        })
        .collect();
    for (dir, &size) in dirs.iter().zip(&SIZES) {
        for (stem, b) in &batched {
            write_sized(dir, &format!("{stem}.arrow"), b, size);
            write_sized(dir, &format!("{stem}-bad.arrow"), &bad(stem, b), size);
        }
        for (name, b) in &fixed {
            write_sized(dir, name, b, size);
        }
    }
    let mut failures = Vec::new();
    let mut compared = 0;
    for case in CASES {
        for (mode, suffix, invalid) in [
            ("clean", "", None),
            ("bad, --invalid nan", "-bad", Some("nan")),
            ("bad", "-bad", None),
        ] {
            let files: Vec<String> = case
                .inputs
                .iter()
                .map(|i| match i.strip_prefix('@') {
                    Some(stem) => format!("{stem}{suffix}.arrow"),
                    None => (*i).to_owned(),
                })
                .chain(std::iter::once("out.arrow".to_owned()))
                .collect();
            let mut args = vec!["-q", case.sub];
            args.extend(files.iter().map(String::as_str));
            args.extend(case.flags);
            if let Some(v) = invalid {
                args.extend(["--invalid", v]);
            }
            let mut runs = Vec::new();
            for dir in &dirs {
                let _ = std::fs::remove_file(dir.join("out.arrow"));
                let o = rigid_in(dir, &args);
                let out = o.status.success().then(|| values(&dir.join("out.arrow")));
                runs.push((o.status.code(), stderr(&o), out));
            }
            let want = &runs[SIZES.len() - 1];
            if mode != "bad" {
                assert_eq!(
                    want.0,
                    Some(0),
                    "{} ({mode}, f32 {f32}): {}",
                    case.what,
                    want.1
                );
            }
            for ((code, err, out), size) in runs.iter().zip(SIZES) {
                compared += 1;
                if (code, err, out) != (&want.0, &want.1, &want.2) {
                    let detail = match (out, &want.2) {
                        (Some((_, got)), Some((fields, w))) => {
                            let mut d = String::new();
                            for (k, (g, w)) in got.iter().zip(w).enumerate() {
                                if let Some(r) = (0..g.len().min(w.len())).find(|&r| g[r] != w[r]) {
                                    d = format!("column {} first differs at row {r}", fields[k].0);
                                    break;
                                }
                            }
                            d
                        }
                        _ => format!("exit {code:?} {err:?} vs exit {:?} {:?}", want.0, want.1),
                    };
                    failures.push(format!(
                        "{} ({mode}, f32 {f32}) at batch size {size}: {detail}",
                        case.what
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {compared} runs differ from one batch:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn outputs_do_not_depend_on_batch_sizes_f64() {
    run_all(false);
}

#[test]
fn outputs_do_not_depend_on_batch_sizes_f32() {
    run_all(true);
}
