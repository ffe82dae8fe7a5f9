//! Column errors and edge cases: type errors naming the column, sliced arrays, empty files and
//! zero-row batches, nulls reported by whole-file row or passed through.

use super::*;

#[test]
fn type_errors_name_the_column() {
    let b = batch(vec![
        ("x", Arc::new(Int32Array::from(vec![1])) as ArrayRef),
        ("y", f64s(&[0.0])),
        ("z", f64s(&[0.0])),
    ]);
    let e = find_role(&b.schema(), "pts.arrow", Role::Points, &opts()).unwrap_err();
    assert!(matches!(e, Error::WrongType { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("pts.arrow") && msg.contains("'x'") && msg.contains("Int32"),
        "{msg}"
    );

    let b = batch(vec![
        ("qw", f64s(&[1.0])),
        ("qx", f32s(&[0.0])),
        ("qy", f64s(&[0.0])),
        ("qz", f64s(&[0.0])),
    ]);
    let e = find_role(&b.schema(), "q.arrow", Role::Quaternion, &opts()).unwrap_err();
    assert!(matches!(e, Error::MixedFloatTypes { .. }), "{e}");
    assert!(e.to_string().contains("qx: Float32"), "{e}");

    let b = batch(vec![("x", f64s(&[0.0])), ("y", f64s(&[0.0]))]);
    let e = find_role(&b.schema(), "p", Role::Points, &opts()).unwrap_err();
    assert!(
        matches!(e, Error::MissingColumn { ref column, .. } if column == "z"),
        "{e}"
    );
    let e = find_role(&b.schema(), "p", Role::Twist, &opts()).unwrap_err();
    assert!(matches!(e, Error::NoRole { .. }), "{e}");

    // Flat points win over a list; two shaped candidates are ambiguous.
    let l = fsl(f64s(&[0.0; 3]), 3);
    let b = batch(vec![("n", l.clone()), ("p", l)]);
    let e = find_role(&b.schema(), "p", Role::Points, &opts()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Ambiguous {
                option: "--points",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn sliced_arrays_respect_offsets() {
    let n = 10;
    let xs: Vec<f64> = (0..n).map(f64::from).collect();
    let inter: Vec<f64> = (0..3 * n).map(f64::from).collect();
    let full = batch(vec![
        ("x", f64s(&xs)),
        ("y", f64s(&xs)),
        ("z", f64s(&xs)),
        ("s", xyz_struct(f64s(&xs), f64s(&xs), f64s(&xs), false)),
        ("l", fsl(f64s(&inter), 3)),
    ]);
    let b = full.slice(3, 4);
    let mut scratch = FloatBufs::new();
    let flat = find_role(&b.schema(), "s", Role::Points, &opts()).unwrap();
    assert_eq!(
        as_f64(flat.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap())[0],
        [3., 4., 5., 6.]
    );
    let o = RecognizeOptions {
        points: Some(ColumnChoice::One("s".into())),
        ..opts()
    };
    let st = find_role(&b.schema(), "s", Role::Points, &o).unwrap();
    assert_eq!(
        as_f64(st.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap())[2],
        [3., 4., 5., 6.]
    );
    let o = RecognizeOptions {
        points: Some(ColumnChoice::One("l".into())),
        ..opts()
    };
    let li = find_role(&b.schema(), "s", Role::Points, &o).unwrap();
    let v = as_f64(li.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap());
    assert_eq!(v[0], [9., 12., 15., 18.]);
    assert_eq!(v[2], [11., 14., 17., 20.]);

    // Written and read back, the slice is what the file holds.
    let d = temp_dir("slice");
    let p = d.join("a.arrow");
    write_file(&p, &[b], Compression::None);
    let (_, v) = read_role_f64(&p, Role::Points, &o);
    assert_eq!(v[0], [9., 12., 15., 18.]);
}

#[test]
fn empty_file_and_zero_row_batches() {
    let d = temp_dir("empty");
    let schema = Arc::new(Schema::new(vec![
        Field::new("x", DataType::Float32, false),
        Field::new("y", DataType::Float32, false),
        Field::new("z", DataType::Float32, false),
    ]));
    for name in ["a.arrow", "a.arrows"] {
        let p = d.join(name);
        let w = IpcWriter::create(p.to_str().unwrap(), &schema, Compression::None, &[]).unwrap();
        w.finish().unwrap();
        let (s, batches) = read_all(&p);
        assert_eq!(s, schema);
        assert!(batches.is_empty());
        assert!(find_role(&s, "a", Role::Points, &opts()).is_ok());
    }
    let p = d.join("z.arrow");
    let zero = RecordBatch::new_empty(schema.clone());
    let one = batch(vec![
        ("x", f32s(&[1.0])),
        ("y", f32s(&[2.0])),
        ("z", f32s(&[3.0])),
    ]);
    write_file(&p, &[zero.clone(), one, zero], Compression::None);
    let (s, batches) = read_all(&p);
    assert_eq!(batches.len(), 3);
    assert_eq!(
        batches.iter().map(|b| b.first_row).collect::<Vec<_>>(),
        [0, 0, 1]
    );
    let rc = find_role(&s, "z", Role::Points, &opts()).unwrap();
    let mut scratch = FloatBufs::new();
    assert_eq!(
        rc.read(&batches[0].batch, 0, NullPolicy::Error, &mut scratch)
            .unwrap()
            .rows(),
        0
    );
}

#[test]
fn nulls_report_whole_file_rows_or_pass_through() {
    let d = temp_dir("nulls");
    let p = d.join("a.arrow");
    let mk = |y: Vec<Option<f64>>| {
        let n = y.len();
        RecordBatch::try_from_iter_with_nullable(vec![
            ("x", f64s(&vec![0.0; n]), false),
            ("y", Arc::new(Float64Array::from(y)) as ArrayRef, true),
            ("z", f64s(&vec![0.0; n]), false),
        ])
        .unwrap()
    };
    let b0 = mk(vec![Some(1.0), Some(2.0), Some(3.0)]);
    let b1 = mk(vec![Some(1.0), Some(2.0)]);
    let b2 = mk(vec![Some(1.0), Some(2.0), None, None]);
    write_file(&p, &[b0, b1, b2], Compression::None);
    let (schema, batches) = read_all(&p);
    let rc = find_role(&schema, "a.arrow", Role::Points, &opts()).unwrap();
    let mut scratch = FloatBufs::new();
    for b in &batches[..2] {
        rc.read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)
            .unwrap();
    }
    let e = rc
        .read(
            &batches[2].batch,
            batches[2].first_row,
            NullPolicy::Error,
            &mut scratch,
        )
        .unwrap_err();
    assert!(
        matches!(e, Error::Null { row: 7, ref column, .. } if column == "y"),
        "{e}"
    );
    assert_eq!(e.to_string(), "a.arrow: column 'y' is null at row 7");
    // Pass-through: values read, nulls carried into a new representation.
    let s = rc
        .read(&batches[2].batch, 5, NullPolicy::PassThrough, &mut scratch)
        .unwrap();
    assert_eq!(s.rows(), 4);
    let out = replace_role(
        &batches[2].batch,
        &rc,
        Role::RotationVector,
        FloatVecs::F64(vec![vec![0.0; 4]; 3]),
    )
    .unwrap();
    assert_eq!(out.column(0).null_count(), 2);
    assert!(out.column(0).is_null(2));

    // Nulls inside a struct and inside list values.
    let s = Arc::new(StructArray::new(
        Fields::from(vec![
            Field::new("x", DataType::Float64, true),
            Field::new("y", DataType::Float64, false),
            Field::new("z", DataType::Float64, false),
        ]),
        vec![
            Arc::new(Float64Array::from(vec![Some(1.0), None])) as ArrayRef,
            f64s(&[0.0, 0.0]),
            f64s(&[0.0, 0.0]),
        ],
        None,
    )) as ArrayRef;
    let b = batch(vec![("g", s)]);
    let rc = find_role(&b.schema(), "s", Role::Points, &opts()).unwrap();
    let e = rc.check_nulls(&b, 100).unwrap_err();
    assert!(
        matches!(e, Error::Null { row: 101, ref column, .. } if column == "g.x"),
        "{e}"
    );

    let child = Arc::new(Field::new("item", DataType::Float32, true));
    let vals = Arc::new(Float32Array::from(vec![
        Some(0.0),
        Some(0.0),
        Some(0.0),
        Some(0.0),
        None,
        Some(0.0),
    ])) as ArrayRef;
    let l = Arc::new(FixedSizeListArray::new(child, 3, vals, None)) as ArrayRef;
    let b = batch(vec![("l", l)]);
    let rc = find_role(&b.schema(), "s", Role::Points, &opts()).unwrap();
    let e = rc.check_nulls(&b, 0).unwrap_err();
    assert!(matches!(e, Error::Null { row: 1, .. }), "{e}");
    assert_eq!(rc.row_nulls(&b).unwrap().null_count(), 1);
}
