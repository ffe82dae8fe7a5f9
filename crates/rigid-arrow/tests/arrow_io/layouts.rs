//! Round trips of every accepted layout (flat, upper-case, `FixedSizeList`, `Struct`, tensor,
//! pose) through real IPC files, and the output helpers that replace or append columns.

use super::*;

#[test]
fn flat_lowercase_f64_multi_batch_zero_copy() {
    let d = temp_dir("flat");
    let p = d.join("a.arrow");
    let b1 = batch(vec![
        ("id", Arc::new(Int64Array::from(vec![1, 2, 3])) as ArrayRef),
        ("x", f64s(&[1.0, 2.0, 3.0])),
        ("y", f64s(&[4.0, 5.0, 6.0])),
        ("z", f64s(&[7.0, 8.0, 9.0])),
    ]);
    let b2 = b1.slice(1, 2);
    write_file(&p, &[b1, b2], Compression::None);
    let (rc, v) = read_role_f64(&p, Role::Points, &opts());
    assert_eq!(rc.layout, Layout::Flat);
    assert_eq!(rc.float, FloatType::F64);
    assert!(rc.is_zero_copy());
    assert_eq!(v[0], [1.0, 2.0, 3.0, 2.0, 3.0]);
    assert_eq!(v[2], [7.0, 8.0, 9.0, 8.0, 9.0]);

    // The slices are the Arrow buffers themselves.
    let (_, batches) = read_all(&p);
    let mut scratch = FloatBufs::new();
    let s = rc
        .read(&batches[1].batch, 3, NullPolicy::Error, &mut scratch)
        .unwrap();
    let FloatSlices::F64(s) = s else { panic!() };
    let col = batches[1]
        .batch
        .column(1)
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap();
    assert_eq!(s[0].as_ptr(), col.values().as_ptr());
    assert_eq!(batches[1].first_row, 3);
}

#[test]
fn pdal_uppercase_f32_kept_in_place() {
    let d = temp_dir("pdal");
    let p = d.join("a.arrow");
    let b = batch(vec![
        ("X", f32s(&[1.0, 2.0])),
        ("Y", f32s(&[3.0, 4.0])),
        ("Z", f32s(&[5.0, 6.0])),
    ]);
    write_file(&p, &[b], Compression::None);
    let (schema, batches) = read_all(&p);
    let rc = find_role(&schema, "a", Role::Points, &opts()).unwrap();
    assert_eq!(rc.layout, Layout::UpperCase);
    let mut scratch = FloatBufs::new();
    let v = as_f32(
        rc.read(&batches[0].batch, 0, NullPolicy::Error, &mut scratch)
            .unwrap(),
    );
    assert_eq!(v, vec![vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0]]);
    let out = replace_role(
        &batches[0].batch,
        &rc,
        Role::Points,
        FloatVecs::F32(vec![vec![10.0, 20.0], vec![30.0, 40.0], vec![50.0, 60.0]]),
    )
    .unwrap();
    assert_eq!(out.schema().field(0).name(), "X");
    let x = out
        .column(0)
        .as_any()
        .downcast_ref::<Float32Array>()
        .unwrap();
    assert_eq!(x.values().as_ref(), &[10.0, 20.0]);
}

#[test]
fn fixed_size_list_points_deinterleave_and_write_back() {
    let d = temp_dir("fsl");
    let p = d.join("a.arrow");
    let b = batch(vec![
        (
            "name",
            Arc::new(StringArray::from(vec!["a", "b", "c"])) as ArrayRef,
        ),
        (
            "position",
            fsl(f32s(&[1., 2., 3., 4., 5., 6., 7., 8., 9.]), 3),
        ),
    ]);
    write_file(&p, &[b], Compression::None);
    let (schema, batches) = read_all(&p);
    let rc = find_role(&schema, "a", Role::Points, &opts()).unwrap();
    assert_eq!(rc.layout, Layout::FixedSizeList);
    assert!(!rc.is_zero_copy());
    let mut scratch = FloatBufs::new();
    let v = as_f32(
        rc.read(&batches[0].batch, 0, NullPolicy::Error, &mut scratch)
            .unwrap(),
    );
    assert_eq!(
        v,
        vec![vec![1., 4., 7.], vec![2., 5., 8.], vec![3., 6., 9.]]
    );
    let doubled = FloatVecs::F32(
        v.iter()
            .map(|c| c.iter().map(|x| x * 2.0).collect())
            .collect(),
    );
    let out = replace_role(&batches[0].batch, &rc, Role::Points, doubled).unwrap();
    assert_eq!(
        out.schema(),
        batches[0].batch.schema(),
        "layout and names kept"
    );
    let l = out
        .column(1)
        .as_any()
        .downcast_ref::<FixedSizeListArray>()
        .unwrap();
    let vals = l.values().as_any().downcast_ref::<Float32Array>().unwrap();
    assert_eq!(
        vals.values().as_ref(),
        &[2., 4., 6., 8., 10., 12., 14., 16., 18.]
    );
    assert!(
        Arc::ptr_eq(out.column(0), batches[0].batch.column(0)),
        "pass-through is the same array"
    );
}

#[test]
fn struct_points_zero_copy_with_extra_child() {
    let d = temp_dir("struct");
    let p = d.join("a.arrow");
    let s = xyz_struct(f64s(&[1., 2.]), f64s(&[3., 4.]), f64s(&[5., 6.]), true);
    write_file(&p, &[batch(vec![("geometry", s)])], Compression::None);
    let (rc, v) = read_role_f64(&p, Role::Points, &opts());
    assert_eq!(rc.layout, Layout::Struct);
    assert!(rc.is_zero_copy());
    assert_eq!(v, vec![vec![1., 2.], vec![3., 4.], vec![5., 6.]]);
    let (_, batches) = read_all(&p);
    let out = replace_role(
        &batches[0].batch,
        &rc,
        Role::Points,
        FloatVecs::F64(vec![vec![0., 0.], vec![1., 1.], vec![2., 2.]]),
    )
    .unwrap();
    assert_eq!(out.schema(), batches[0].batch.schema());
    let s = out
        .column(0)
        .as_any()
        .downcast_ref::<StructArray>()
        .unwrap();
    let z = s
        .column_by_name("z")
        .unwrap()
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap();
    assert_eq!(z.values().as_ref(), &[2., 2.]);
    assert_eq!(s.column_by_name("intensity").unwrap().len(), 2);
}

fn tensor_field(name: &str, meta: &str, dt: DataType) -> Field {
    let child = Arc::new(Field::new("item", dt, false));
    Field::new(name, DataType::FixedSizeList(child, 9), false).with_metadata(HashMap::from([
        (
            "ARROW:extension:name".to_owned(),
            "arrow.fixed_shape_tensor".to_owned(),
        ),
        ("ARROW:extension:metadata".to_owned(), meta.to_owned()),
    ]))
}

fn tensor_batch(meta: &str) -> RecordBatch {
    let vals: Vec<f64> = (0..18).map(f64::from).collect();
    let field = tensor_field("rot", meta, DataType::Float64);
    let DataType::FixedSizeList(child, _) = field.data_type().clone() else {
        unreachable!()
    };
    let arr: ArrayRef = Arc::new(FixedSizeListArray::new(child, 9, f64s(&vals), None));
    RecordBatch::try_new(Arc::new(Schema::new(vec![field])), vec![arr]).unwrap()
}

#[test]
fn fixed_shape_tensor_matrix_row_and_column_major() {
    let d = temp_dir("tensor");
    let p = d.join("a.arrow");
    write_file(&p, &[tensor_batch(r#"{"shape":[3,3]}"#)], Compression::None);
    let (rc, v) = read_role_f64(&p, Role::Matrix, &opts());
    assert_eq!(rc.layout, Layout::Tensor);
    // row-major: r01 of row 0 is element 1; of row 1 is element 10.
    assert_eq!(v[1], [1.0, 10.0]);
    let o = RecognizeOptions {
        matrix_order: MatrixOrder::ColumnMajor,
        ..opts()
    };
    let (_, v) = read_role_f64(&p, Role::Matrix, &o);
    // column-major: r01 is element 3.
    assert_eq!(v[1], [3.0, 12.0]);
    assert_eq!(v[3], [1.0, 10.0]);

    // A permuted tensor is stored transposed.
    let p2 = d.join("b.arrow");
    write_file(
        &p2,
        &[tensor_batch(r#"{"shape": [3, 3], "permutation": [1, 0]}"#)],
        Compression::None,
    );
    let (_, v) = read_role_f64(&p2, Role::Matrix, &opts());
    assert_eq!(v[1], [3.0, 12.0]);

    // Other shapes are refused with a message naming the column.
    let p3 = d.join("c.arrow");
    write_file(&p3, &[tensor_batch(r#"{"shape":[9]}"#)], Compression::None);
    let (schema, _) = read_all(&p3);
    let e = find_role(&schema, "c.arrow", Role::Matrix, &opts()).unwrap_err();
    assert!(matches!(e, Error::BadTensor { .. }), "{e}");
    assert!(e.to_string().contains("'rot'"), "{e}");

    // A plain list of 9 is a matrix too.
    let p4 = d.join("d.arrow");
    let vals: Vec<f32> = (0..9).map(|i| i as f32).collect();
    write_file(
        &p4,
        &[batch(vec![("m", fsl(f32s(&vals), 9))])],
        Compression::None,
    );
    let (schema, _) = read_all(&p4);
    let rc = find_role(&schema, "d", Role::Matrix, &opts()).unwrap();
    assert_eq!(
        (rc.layout, rc.float),
        (Layout::FixedSizeList, FloatType::F32)
    );
}

#[test]
fn quaternion_list_needs_an_order() {
    let q = fsl(f64s(&[0.1, 0.2, 0.3, 0.9, 1.1, 1.2, 1.3, 1.9]), 4);
    let b = batch(vec![("rotation", q.clone())]);
    let schema = b.schema();
    let e = find_role(&schema, "q.arrow", Role::Quaternion, &opts()).unwrap_err();
    assert!(matches!(e, Error::QuatOrderRequired { .. }));
    assert!(e.to_string().contains("--quat-order"), "{e}");
    let rec = recognise(&schema, "q.arrow", &opts());
    assert!(rec.roles.is_empty());
    assert_eq!(rec.problems.len(), 1, "{:?}", rec.problems);

    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Xyzw),
        ..opts()
    };
    let rc = find_role(&schema, "q", Role::Quaternion, &o).unwrap();
    let mut scratch = FloatBufs::new();
    let v = as_f64(rc.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap());
    assert_eq!(
        v,
        vec![
            vec![0.9, 1.9],
            vec![0.1, 1.1],
            vec![0.2, 1.2],
            vec![0.3, 1.3]
        ]
    );
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Wxyz),
        ..opts()
    };
    let rc = find_role(&schema, "q", Role::Quaternion, &o).unwrap();
    let v = as_f64(rc.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap());
    assert_eq!(v[0], [0.1, 1.1]);

    // Written back in place in the same order.
    let out = replace_role(&b, &rc, Role::Quaternion, FloatVecs::F64(v.clone())).unwrap();
    let l = out
        .column(0)
        .as_any()
        .downcast_ref::<FixedSizeListArray>()
        .unwrap();
    let vals = l.values().as_any().downcast_ref::<Float64Array>().unwrap();
    assert_eq!(
        vals.values().as_ref(),
        &[0.1, 0.2, 0.3, 0.9, 1.1, 1.2, 1.3, 1.9]
    );

    // Two candidates: ambiguous, naming the option; naming one resolves it.
    let b2 = batch(vec![("a", q.clone()), ("b", q)]);
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Wxyz),
        ..opts()
    };
    let e = find_role(&b2.schema(), "q", Role::Quaternion, &o).unwrap_err();
    assert!(
        matches!(
            e,
            Error::Ambiguous {
                option: "--quat",
                ..
            }
        ),
        "{e}"
    );
    let o = RecognizeOptions {
        quat: Some(ColumnChoice::One("b".into())),
        ..o
    };
    let rc = find_role(&b2.schema(), "q", Role::Quaternion, &o).unwrap();
    assert_eq!(rc.columns, [1]);
}

#[test]
fn pose_with_list_quaternion_in_place_and_recognition() {
    let b = batch(vec![
        ("tx", f32s(&[1.0])),
        ("ty", f32s(&[2.0])),
        ("tz", f32s(&[3.0])),
        ("q", fsl(f32s(&[0.0, 0.0, 0.0, 1.0]), 4)),
    ]);
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Xyzw),
        ..opts()
    };
    let rec = recognise(&b.schema(), "p", &o);
    let roles: Vec<Role> = rec.roles.iter().map(|r| r.role).collect();
    assert_eq!(roles, [Role::Quaternion, Role::Pose]);
    let rc = rec.get(Role::Pose).unwrap().clone();
    let mut scratch = FloatBufs::new();
    let v = as_f32(rc.read(&b, 0, NullPolicy::Error, &mut scratch).unwrap());
    assert_eq!(v, [[1.0], [2.0], [3.0], [1.0], [0.0], [0.0], [0.0]]);
    let out = replace_role(
        &b,
        &rc,
        Role::Pose,
        FloatVecs::F32(vec![
            vec![-1.0],
            vec![-2.0],
            vec![-3.0],
            vec![0.5],
            vec![0.5],
            vec![0.5],
            vec![0.5],
        ]),
    )
    .unwrap();
    assert_eq!(out.schema(), b.schema());
    let back = as_f32(rc.read(&out, 0, NullPolicy::Error, &mut scratch).unwrap());
    assert_eq!(back[0], [-1.0]);
    assert_eq!(back[3], [0.5]);
}

#[test]
fn new_representation_goes_flat_where_the_first_column_stood() {
    let b = batch(vec![
        ("id", Arc::new(Int32Array::from(vec![1, 2])) as ArrayRef),
        ("qw", f64s(&[1.0, 0.0])),
        ("a", f64s(&[5.0, 6.0])),
        ("qx", f64s(&[0.0, 1.0])),
        ("qy", f64s(&[0.0, 0.0])),
        ("qz", f64s(&[0.0, 0.0])),
        ("b", f64s(&[7.0, 8.0])),
    ]);
    let rc = find_role(&b.schema(), "in", Role::Quaternion, &opts()).unwrap();
    let rv = FloatVecs::F64(vec![vec![0.0, 3.0], vec![0.0, 0.0], vec![0.0, 0.0]]);
    let out = replace_role(&b, &rc, Role::RotationVector, rv).unwrap();
    let names: Vec<&str> = out
        .schema_ref()
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .collect();
    assert_eq!(names, ["id", "rx", "ry", "rz", "a", "b"]);
    assert!(Arc::ptr_eq(out.column(0), b.column(0)));
    assert!(Arc::ptr_eq(out.column(4), b.column(2)));
    assert!(Arc::ptr_eq(out.column(5), b.column(6)));

    // A list quaternion becomes flat columns at its place.
    let b = batch(vec![
        ("t", f64s(&[0.0])),
        ("q", fsl(f64s(&[0.0, 0.0, 0.0, 1.0]), 4)),
        ("u", f64s(&[1.0])),
    ]);
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Xyzw),
        ..opts()
    };
    let rc = find_role(&b.schema(), "in", Role::Quaternion, &o).unwrap();
    let m = FloatVecs::F64(
        (0..9)
            .map(|k| vec![f64::from(u8::from(k % 4 == 0))])
            .collect(),
    );
    let out = replace_role(&b, &rc, Role::Matrix, m).unwrap();
    let names: Vec<&str> = out
        .schema_ref()
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .collect();
    assert_eq!(
        names,
        [
            "t", "r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22", "u"
        ]
    );

    // The output schema is known before any batch: replace on an empty batch.
    let empty = RecordBatch::new_empty(b.schema());
    let e = replace_role(
        &empty,
        &rc,
        Role::Matrix,
        FloatVecs::F64(vec![Vec::new(); 9]),
    )
    .unwrap();
    assert_eq!(e.schema(), out.schema());

    // Wrong component counts and clashing names are errors.
    assert!(matches!(
        replace_role(&b, &rc, Role::Matrix, FloatVecs::F64(vec![vec![0.0]; 3])),
        Err(Error::Shape { .. })
    ));
    let clash = batch(vec![
        ("rx", f64s(&[0.0])),
        ("qw", f64s(&[1.0])),
        ("qx", f64s(&[0.0])),
        ("qy", f64s(&[0.0])),
        ("qz", f64s(&[0.0])),
    ]);
    let rc = find_role(&clash.schema(), "in", Role::Quaternion, &opts()).unwrap();
    assert!(
        replace_role(
            &clash,
            &rc,
            Role::RotationVector,
            FloatVecs::F64(vec![vec![0.0]; 3])
        )
        .is_err()
    );
}

#[test]
fn append_helpers() {
    let b = batch(vec![
        ("roll", f64s(&[0.0, 1.0])),
        ("pitch", f64s(&[0.0, 1.0])),
        ("yaw", f64s(&[0.0, 1.0])),
    ]);
    let mut cols = float_columns(
        Role::Quaternion.flat_names(),
        FloatVecs::F64(vec![vec![1.0, 0.0]; 4]),
    )
    .unwrap();
    cols.push(bool_column("gimbal_lock", vec![false, true]));
    let out = append_columns(&b, cols).unwrap();
    let names: Vec<&str> = out
        .schema_ref()
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .collect();
    assert_eq!(
        names,
        [
            "roll",
            "pitch",
            "yaw",
            "qw",
            "qx",
            "qy",
            "qz",
            "gimbal_lock"
        ]
    );
    assert!(append_columns(&out, vec![bool_column("gimbal_lock", vec![true, true])]).is_err());
    assert!(append_columns(&b, vec![bool_column("g", vec![true])]).is_err());
}
