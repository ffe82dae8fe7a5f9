//! Bit-exact pass-through of every column a run does not replace.

use super::*;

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
