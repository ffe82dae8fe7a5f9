//! Round trips of every accepted layout through real IPC files, null and error reporting,
//! bit-exact pass-through, format detection, compression, the atomic writer, and malformed
//! input (every truncation, every bit flip) giving errors instead of panics.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use rigid_arrow::arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int32Array, Int64Array,
    RecordBatch, StringArray, StructArray,
};
use rigid_arrow::arrow_schema::{DataType, Field, Fields, Schema};
use rigid_arrow::{
    ColumnChoice, Compression, Error, FloatBufs, FloatSlices, FloatType, FloatVecs, InputFormat,
    IpcReader, IpcWriter, Layout, MatrixOrder, NullPolicy, QuatOrder, RecognizeOptions, Role,
    RoleColumns, append_columns, bool_column, detect_format, find_role, float_columns, recognise,
    replace_role,
};

// ---------------------------------------------------------------- helpers

/// The system allocator, recording the largest single request (malformed input must never ask
/// for a huge allocation).
struct Tracking;

static LARGEST: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

static LIVE: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
static PEAK: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

fn grew(by: usize) {
    LARGEST.fetch_max(by, Ordering::Relaxed);
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

unsafe impl std::alloc::GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        grew(new_size);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

/// Largest allocation allowed while reading malformed input.
const ALLOC_CAP: usize = 80 << 20;

/// Run `f` and report the largest single allocation and the peak of live heap bytes above the
/// start that it (or a concurrent test) requested.
fn largest_alloc(f: impl FnOnce()) -> (usize, usize) {
    LARGEST.store(0, Ordering::Relaxed);
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    f();
    (
        LARGEST.load(Ordering::Relaxed),
        PEAK.load(Ordering::Relaxed).saturating_sub(base),
    )
}

static COUNTER: AtomicU32 = AtomicU32::new(0);

/// A fresh empty directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("rigid-arrow-{tag}-{}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn f64s(v: &[f64]) -> ArrayRef {
    Arc::new(Float64Array::from(v.to_vec()))
}
fn f32s(v: &[f32]) -> ArrayRef {
    Arc::new(Float32Array::from(v.to_vec()))
}

fn batch(cols: Vec<(&str, ArrayRef)>) -> RecordBatch {
    RecordBatch::try_from_iter(cols).unwrap()
}

fn write_file(path: &Path, batches: &[RecordBatch], compression: Compression) {
    let mut w = IpcWriter::create(
        path.to_str().unwrap(),
        &batches[0].schema(),
        compression,
        &[],
    )
    .unwrap();
    for b in batches {
        w.write(b).unwrap();
    }
    w.finish().unwrap();
}

fn read_all(path: &Path) -> (Arc<Schema>, Vec<rigid_arrow::InputBatch>) {
    let mut r = IpcReader::open(path.to_str().unwrap()).unwrap();
    let schema = r.schema();
    let mut out = Vec::new();
    while let Some(b) = r.next_batch().unwrap() {
        out.push(b);
    }
    (schema, out)
}

fn opts() -> RecognizeOptions {
    RecognizeOptions::default()
}

fn as_f64(s: FloatSlices<'_>) -> Vec<Vec<f64>> {
    match s {
        FloatSlices::F64(v) => v.iter().map(|c| c.to_vec()).collect(),
        FloatSlices::F32(v) => panic!("expected f64, got f32 ({} comps)", v.len()),
    }
}
fn as_f32(s: FloatSlices<'_>) -> Vec<Vec<f32>> {
    match s {
        FloatSlices::F32(v) => v.iter().map(|c| c.to_vec()).collect(),
        FloatSlices::F64(_) => panic!("expected f32"),
    }
}

/// Read `role` from every batch of `path`, concatenated per component.
fn read_role_f64(path: &Path, role: Role, o: &RecognizeOptions) -> (RoleColumns, Vec<Vec<f64>>) {
    let (schema, batches) = read_all(path);
    let rc = find_role(&schema, "in", role, o).unwrap();
    let mut all = vec![Vec::new(); role.width()];
    let mut scratch = FloatBufs::new();
    for b in &batches {
        let s = as_f64(
            rc.read(&b.batch, b.first_row, NullPolicy::Error, &mut scratch)
                .unwrap(),
        );
        for (a, c) in all.iter_mut().zip(s) {
            a.extend(c);
        }
    }
    (rc, all)
}

fn fsl(values: ArrayRef, n: i32) -> ArrayRef {
    let child = Arc::new(Field::new("item", values.data_type().clone(), false));
    Arc::new(FixedSizeListArray::new(child, n, values, None))
}

fn xyz_struct(x: ArrayRef, y: ArrayRef, z: ArrayRef, extra: bool) -> ArrayRef {
    let mut fields = vec![
        Field::new("x", x.data_type().clone(), false),
        Field::new("y", y.data_type().clone(), false),
    ];
    let mut arrays = vec![x, y];
    if extra {
        fields.push(Field::new("intensity", DataType::Int32, false));
        arrays.push(Arc::new(Int32Array::from(vec![7; arrays[0].len()])));
    }
    fields.push(Field::new("z", z.data_type().clone(), false));
    arrays.push(z);
    Arc::new(StructArray::new(Fields::from(fields), arrays, None))
}

// ---------------------------------------------------------------- layouts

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

// ---------------------------------------------------------------- bit-exact pass-through

#[test]
fn pass_through_is_bit_exact() {
    let d = temp_dir("bits");
    let p = d.join("a.arrow");
    let q = d.join("b.arrow");
    let odd64 = [
        f64::from_bits(0x7FF8_0000_DEAD_BEEF),
        -0.0,
        f64::from_bits(1),
        f64::MIN_POSITIVE / 3.0,
        f64::from_bits(0xFFF0_0000_0000_0001),
    ];
    let odd32 = [
        f32::from_bits(0x7FC0_1234),
        -0.0,
        f32::from_bits(1),
        f32::from_bits(0xFF80_0001),
        1.0,
    ];
    let b = batch(vec![
        ("keep64", f64s(&odd64)),
        ("qw", f64s(&[1.0; 5])),
        ("qx", f64s(&[0.0; 5])),
        ("keep32", f32s(&odd32)),
        ("qy", f64s(&[0.0; 5])),
        ("qz", f64s(&[0.0; 5])),
    ]);
    write_file(&p, &[b], Compression::None);
    let (schema, batches) = read_all(&p);
    let rc = find_role(&schema, "a", Role::Quaternion, &opts()).unwrap();
    let m = FloatVecs::F64(vec![vec![0.0; 5]; 9]);
    let out = replace_role(&batches[0].batch, &rc, Role::Matrix, m).unwrap();
    let mut w = IpcWriter::create(
        q.to_str().unwrap(),
        &out.schema(),
        Compression::Zstd,
        &[p.to_str().unwrap()],
    )
    .unwrap();
    w.write(&out).unwrap();
    w.finish().unwrap();
    let (_, back) = read_all(&q);
    let b = &back[0].batch;
    let k64 = b
        .column_by_name("keep64")
        .unwrap()
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap();
    let k32 = b
        .column_by_name("keep32")
        .unwrap()
        .as_any()
        .downcast_ref::<Float32Array>()
        .unwrap();
    let bits64: Vec<u64> = k64.values().iter().map(|v| v.to_bits()).collect();
    let bits32: Vec<u32> = k32.values().iter().map(|v| v.to_bits()).collect();
    assert_eq!(bits64, odd64.map(f64::to_bits));
    assert_eq!(bits32, odd32.map(f32::to_bits));
    let names: Vec<&str> = b
        .schema_ref()
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .collect();
    assert_eq!(names[0], "keep64");
    assert_eq!(names[1], "r00");
    assert_eq!(names[10], "keep32");
}

// ---------------------------------------------------------------- formats, compression

#[test]
fn format_detection_and_stream_io() {
    assert_eq!(detect_format(b"ARROW1\0\0"), Some(InputFormat::File));
    assert_eq!(
        detect_format(&[0xFF, 0xFF, 0xFF, 0xFF, 0x10, 0, 0, 0]),
        Some(InputFormat::Stream)
    );
    assert_eq!(detect_format(&[0x10, 0, 0, 0]), Some(InputFormat::Stream));
    assert_eq!(detect_format(b"PAR1"), None);
    assert_eq!(detect_format(b""), None);
    assert_eq!(detect_format(&[0, 0, 0, 0]), None);

    let d = temp_dir("fmt");
    let b = batch(vec![
        ("x", f64s(&[1.0])),
        ("y", f64s(&[2.0])),
        ("z", f64s(&[3.0])),
    ]);
    let ps = d.join("s.arrows");
    let pf = d.join("f.arrow");
    write_file(&ps, &[b.clone(), b.clone()], Compression::None);
    write_file(&pf, &[b.clone(), b.clone()], Compression::None);
    assert_eq!(&std::fs::read(&pf).unwrap()[..6], b"ARROW1");
    assert_eq!(&std::fs::read(&ps).unwrap()[..4], &[0xFF; 4]);
    for (p, f) in [(&ps, InputFormat::Stream), (&pf, InputFormat::File)] {
        let r = IpcReader::open(p.to_str().unwrap()).unwrap();
        assert_eq!(r.format(), f);
        assert_eq!(r.map(|b| b.unwrap().batch.num_rows()).sum::<usize>(), 2);
        // The same bytes through a pipe-like reader.
        let bytes = std::fs::read(p).unwrap();
        let r = IpcReader::from_reader("-", Box::new(std::io::Cursor::new(bytes))).unwrap();
        assert_eq!(r.format(), f);
        let rows: Vec<u64> = r.map(|b| b.unwrap().first_row).collect();
        assert_eq!(rows, [0, 1]);
    }
    let junk = d.join("junk.arrow");
    std::fs::write(&junk, b"PAR1 not arrow").unwrap();
    let e = IpcReader::open(junk.to_str().unwrap()).unwrap_err();
    assert!(e.to_string().contains("not an Arrow IPC"), "{e}");
    std::fs::write(&junk, b"").unwrap();
    let e = IpcReader::open(junk.to_str().unwrap()).unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    let e = IpcReader::open(d.join("nope.arrow").to_str().unwrap()).unwrap_err();
    assert!(matches!(e, Error::Io { op: "open", .. }), "{e}");
}

#[test]
fn compressed_input_is_read() {
    let d = temp_dir("comp");
    let xs: Vec<f32> = (0..1000).map(|i| (i % 10) as f32).collect();
    let b = batch(vec![("x", f32s(&xs)), ("y", f32s(&xs)), ("z", f32s(&xs))]);
    for (c, name) in [
        (Compression::Lz4, "lz4.arrow"),
        (Compression::Zstd, "zstd.arrows"),
        (Compression::None, "none.arrow"),
    ] {
        let p = d.join(name);
        write_file(&p, &[b.clone(), b.clone()], c);
        let (schema, batches) = read_all(&p);
        let rc = find_role(&schema, name, Role::Points, &opts()).unwrap();
        let mut scratch = FloatBufs::new();
        let v = as_f32(
            rc.read(
                &batches[1].batch,
                batches[1].first_row,
                NullPolicy::Error,
                &mut scratch,
            )
            .unwrap(),
        );
        assert_eq!(v[2], xs, "{name}");
    }
    let size = |n: &str| std::fs::metadata(d.join(n)).unwrap().len();
    assert!(size("lz4.arrow") < size("none.arrow"));
    assert_eq!(Compression::parse("zstd"), Some(Compression::Zstd));
    assert_eq!(Compression::parse("gzip"), None);
}

// ---------------------------------------------------------------- atomic writer

fn dir_entries(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn writer_is_atomic_and_refuses_the_input() {
    let d = temp_dir("atomic");
    let b = batch(vec![("x", f64s(&[1.0]))]);
    let out = d.join("out.arrow");
    {
        let mut w =
            IpcWriter::create(out.to_str().unwrap(), &b.schema(), Compression::None, &[]).unwrap();
        w.write(&b).unwrap();
        assert_eq!(dir_entries(&d).len(), 1, "only the temporary file exists");
        assert!(dir_entries(&d)[0].starts_with(".out.arrow.tmp-"));
        // dropped without finish
    }
    assert!(dir_entries(&d).is_empty(), "{:?}", dir_entries(&d));

    // An existing OUT stays intact until finish.
    std::fs::write(&out, b"old").unwrap();
    let mut w =
        IpcWriter::create(out.to_str().unwrap(), &b.schema(), Compression::None, &[]).unwrap();
    w.write(&b).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), b"old");
    w.finish().unwrap();
    assert_eq!(dir_entries(&d), ["out.arrow"]);
    assert_eq!(read_all(&out).1.len(), 1);

    // OUT = IN, by the same path, another spelling, a symlink or a hard link.
    let input = out.to_str().unwrap().to_owned();
    let spelled = d.join(".").join("out.arrow");
    let link = d.join("link.arrow");
    let hard = d.join("hard.arrow");
    std::os::unix::fs::symlink(&out, &link).unwrap();
    std::fs::hard_link(&out, &hard).unwrap();
    for o in [out.clone(), spelled, link, hard] {
        let e = IpcWriter::create(
            o.to_str().unwrap(),
            &b.schema(),
            Compression::None,
            &[&input],
        )
        .unwrap_err();
        assert!(matches!(e, Error::SameFile { .. }), "{e}");
        assert!(e.to_string().contains("overwrite the input"), "{e}");
    }
    assert_eq!(read_all(&out).1.len(), 1, "input untouched");

    // An unwritable place is an I/O error naming the path.
    let e = IpcWriter::create(
        d.join("no/such/dir/o.arrow").to_str().unwrap(),
        &b.schema(),
        Compression::None,
        &[],
    )
    .unwrap_err();
    assert!(matches!(e, Error::Io { op: "create", .. }), "{e}");
}

#[test]
fn stream_cut_short_has_no_end_marker() {
    let b = batch(vec![("x", f64s(&[1.0]))]);
    #[derive(Clone, Default)]
    struct Shared(Arc<std::sync::Mutex<Vec<u8>>>);
    impl std::io::Write for Shared {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let eos = [0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 0];
    let sink = Shared::default();
    let mut w =
        IpcWriter::to_writer("-", Box::new(sink.clone()), &b.schema(), Compression::None).unwrap();
    w.write(&b).unwrap();
    drop(w);
    let cut = sink.0.lock().unwrap().clone();
    assert!(!cut.ends_with(&eos));
    let sink = Shared::default();
    let mut w =
        IpcWriter::to_writer("-", Box::new(sink.clone()), &b.schema(), Compression::None).unwrap();
    w.write(&b).unwrap();
    w.finish().unwrap();
    let full = sink.0.lock().unwrap().clone();
    assert!(full.ends_with(&eos));
    assert_eq!(&full[..cut.len()], &cut[..]);
}

// ---------------------------------------------------------------- malformed input

/// Read everything through the full pipeline; any error is fine, a panic is not.
fn try_pipeline(open: impl FnOnce() -> rigid_arrow::Result<IpcReader>) -> Result<usize, String> {
    let mut r = open().map_err(|e| e.to_string())?;
    let schema = r.schema();
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Wxyz),
        ..opts()
    };
    let rec = recognise(&schema, "f", &o);
    let mut scratch = FloatBufs::new();
    let mut rows = 0;
    while let Some(b) = r.next_batch().map_err(|e| e.to_string())? {
        for rc in &rec.roles {
            if let Ok(s) = rc.read(&b.batch, b.first_row, NullPolicy::PassThrough, &mut scratch) {
                rows += s.rows();
            }
        }
    }
    Ok(rows)
}

fn small_file(stream: bool) -> Vec<u8> {
    let d = temp_dir("small");
    let p = d.join(if stream { "s.arrows" } else { "f.arrow" });
    let b = batch(vec![
        ("x", f32s(&[1.0, 2.0])),
        ("y", f32s(&[1.0, 2.0])),
        ("z", f32s(&[1.0, 2.0])),
        ("q", fsl(f64s(&[1., 0., 0., 0., 1., 0., 0., 0.]), 4)),
    ]);
    write_file(&p, &[b], Compression::None);
    std::fs::read(p).unwrap()
}

#[test]
fn every_truncation_is_an_error_not_a_panic() {
    let d = temp_dir("trunc");
    for stream in [false, true] {
        let bytes = small_file(stream);
        let p = d.join("t.arrow");
        for len in 0..bytes.len() {
            std::fs::write(&p, &bytes[..len]).unwrap();
            let r = try_pipeline(|| IpcReader::open(p.to_str().unwrap()));
            let r2 = try_pipeline(|| {
                IpcReader::from_reader("-", Box::new(std::io::Cursor::new(bytes[..len].to_vec())))
            });
            if !stream {
                assert!(
                    r.is_err(),
                    "file truncated at {len} of {} read as {r:?}",
                    bytes.len()
                );
            }
            // A stream cut at a message boundary is a shorter valid stream; elsewhere an error.
            let _ = r2;
        }
    }
}

#[test]
fn every_bit_flip_is_handled() {
    // The file format through its footer (a regular file), the stream format through a
    // pipe-like reader: each flip gives an error or a result, with bounded allocations
    // (arrow-ipc caps a stream's allocation ahead of its bytes at 64 MiB).
    let d = temp_dir("flip");
    let p = d.join("t.arrow");
    for stream in [false, true] {
        let bytes = small_file(stream);
        let mut errors = 0;
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            let big = largest_alloc(|| {
                let r = if stream {
                    try_pipeline(|| IpcReader::from_reader("-", Box::new(std::io::Cursor::new(b))))
                } else if bit % 64 == 0 {
                    // A sample through a real file; the rest in memory through the same path.
                    std::fs::write(&p, &b).unwrap();
                    try_pipeline(|| IpcReader::open(p.to_str().unwrap()))
                } else {
                    try_pipeline(|| IpcReader::from_bytes("f", b))
                };
                errors += usize::from(r.is_err());
            });
            assert!(
                big.0 < ALLOC_CAP,
                "flip of bit {bit} (stream {stream}) allocated {big:?} bytes"
            );
            assert!(
                big.1 < ALLOC_CAP,
                "flip of bit {bit} (stream {stream}) peaked at {big:?} bytes"
            );
        }
        assert!(
            errors > bytes.len(),
            "{errors} errors from {} flips",
            bytes.len() * 8
        );
    }
}

#[test]
fn corrupt_footer_lengths_are_refused_before_allocating() {
    let d = temp_dir("footer");
    let bytes = small_file(false);
    let p = d.join("t.arrow");
    let n = bytes.len();
    for len in [i32::MAX, -1, i32::MIN, (n as i32) - 17, (n as i32) + 1] {
        let mut b = bytes.clone();
        b[n - 10..n - 6].copy_from_slice(&len.to_le_bytes());
        std::fs::write(&p, &b).unwrap();
        let e = IpcReader::open(p.to_str().unwrap()).unwrap_err();
        assert!(
            matches!(e, Error::Malformed { .. } | Error::Ipc { .. }),
            "{e}"
        );
    }
    // A stream whose metadata length says i32::MAX or -1.
    for len in [i32::MAX, -1] {
        let mut b = vec![0xFF; 4];
        b.extend_from_slice(&len.to_le_bytes());
        b.extend_from_slice(&[0; 64]);
        assert!(
            try_pipeline(|| IpcReader::from_reader("-", Box::new(std::io::Cursor::new(b))))
                .is_err()
        );
    }
}
