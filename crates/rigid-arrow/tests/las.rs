//! LAS/LAZ through the format-neutral `Reader` and `Writer`: columns and header written and read
//! back, the refusals of values a LAS file cannot hold, and malformed inputs.

#[path = "las/dataset.rs"]
mod dataset;
#[path = "las/timing.rs"]
mod timing;
#[path = "las/util.rs"]
mod util;

use util::*;

use arrow_array::{Array, UInt8Array, UInt16Array};
use arrow_schema::DataType;
use rigid_arrow::{Error, InputFormat, Reader};

#[test]
fn header_from_the_columns_round_trips_every_value() {
    let t = Tmp::new();
    for (name, format) in [("a.las", InputFormat::Las), ("a.laz", InputFormat::Laz)] {
        let out = t.path(name);
        let b = [cloud(5000, 3.5e5)];
        write(&out, &b).unwrap();
        let (schema, batches, fmt) = read_all(&out);
        assert_eq!(fmt, format);
        // GpsTime and Red/Green/Blue: point format 3, LAS 1.2.
        let h = header_json(&schema);
        assert_eq!(h["point_format"], 3, "{h}");
        assert_eq!(h["version"], "1.2");
        assert_eq!(h["scale"][0], 0.001);
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        for want in [
            "X",
            "Y",
            "Z",
            "Intensity",
            "Classification",
            "GpsTime",
            "Red",
            "Blue",
            "height",
        ] {
            assert!(names.contains(&want), "{want} missing from {names:?}");
        }
        let got = &batches[..];
        for c in ["Intensity", "Red", "Green", "Blue"] {
            assert_eq!(u16s(got, c), u16s(&b, c), "{c}");
        }
        assert_eq!(u8s(got, "Classification"), u8s(&b, "Classification"));
        assert_eq!(f64s(got, "GpsTime"), f64s(&b, "GpsTime"));
        // The extra column became an extra-bytes dimension of its type.
        assert_eq!(f64s(got, "height"), f64s(&b, "height"));
        for c in ["X", "Y", "Z"] {
            let (w, g) = (f64s(&b, c), f64s(got, c));
            let worst = w
                .iter()
                .zip(&g)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(worst <= 0.0005 + 1e-9, "{c}: {worst}");
        }
    }
}

#[test]
fn header_bounds_are_the_least_and_greatest_coordinates() {
    let t = Tmp::new();
    let out = t.path("b.las");
    // Values whose grid steps the las crate's outward rounding would overshoot.
    let b = batch(vec![
        ("X", f64a(&[2282.26, 2141.67, 2200.01])),
        ("Y", f64a(&[0.29, 0.57, 0.58])),
        ("Z", f64a(&[1.1, 2.2, 3.3])),
    ]);
    write(&out, &[b]).unwrap();
    let bytes = std::fs::read(&out).unwrap();
    let f = |o: usize| f64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let (_, batches, _) = read_all(&out);
    let got = &batches[..];
    for (a, c) in ["X", "Y", "Z"].iter().enumerate() {
        let v = f64s(got, c);
        let hi = v.iter().copied().fold(f64::MIN, f64::max);
        let lo = v.iter().copied().fold(f64::MAX, f64::min);
        assert_eq!((f(179 + 16 * a), f(187 + 16 * a)), (hi, lo), "{c}");
    }
    // Point count and counts by return (all return number 0 here: none counted).
    assert_eq!(u32::from_le_bytes(bytes[107..111].try_into().unwrap()), 3);
}

#[test]
fn the_carried_header_is_written_back() {
    let t = Tmp::new();
    let a = t.path("a.las");
    let b = t.path("b.laz");
    write(&a, &[cloud(100, 1000.0)]).unwrap();
    let (schema, batches, _) = read_all(&a);
    // Rewrite with the carried header, as a command does.
    write_schema(&b, &schema, &batches).unwrap();
    let (schema2, batches2, fmt) = read_all(&b);
    assert_eq!(fmt, InputFormat::Laz);
    let (h1, h2) = (header_json(&schema), header_json(&schema2));
    for k in [
        "version",
        "point_format",
        "point_record_length",
        "scale",
        "offset",
        "guid",
        "generating_software",
    ] {
        assert_eq!(h1[k], h2[k], "{k}");
    }
    // The extra-bytes VLR is kept; the LASzip VLR is added for LAZ.
    let ids = |h: &serde_json::Value| -> Vec<(String, u64)> {
        h["vlrs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| {
                (
                    v["user_id"].as_str().unwrap().to_owned(),
                    v["record_id"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    assert!(ids(&h2).contains(&("LASF_Spec".to_owned(), 4)), "{h2}");
    assert!(ids(&h2).iter().any(|(u, _)| u == "laszip encoded"), "{h2}");
    assert_eq!(columns(&batches), columns(&batches2));
}

#[test]
fn a_coordinate_off_the_i32_grid_is_refused_naming_the_row() {
    let t = Tmp::new();
    let out = t.path("far.las");
    let first = batch(vec![
        ("X", f64a(&[0.0, 1.0])),
        ("Y", f64a(&[0.0, 0.0])),
        ("Z", f64a(&[0.0, 0.0])),
    ]);
    // 10⁷ m is 10¹⁰ steps of 0.001 from the offset chosen for the first batch.
    let second = batch(vec![
        ("X", f64a(&[2.0, 1.0e7])),
        ("Y", f64a(&[0.0, 0.0])),
        ("Z", f64a(&[0.0, 0.0])),
    ]);
    let e = write(&out, &[first, second]).unwrap_err();
    assert!(matches!(e, Error::Unrepresentable { .. }), "{e:?}");
    let m = e.to_string();
    assert!(
        m.contains("row 3") && m.contains("X = 10000000") && m.contains("far.las"),
        "{m}"
    );
    assert!(t.files().is_empty(), "left behind: {:?}", t.files());
    // NaN too.
    let nan = batch(vec![
        ("X", f64a(&[f64::NAN])),
        ("Y", f64a(&[0.0])),
        ("Z", f64a(&[0.0])),
    ]);
    let m = write(&out, &[nan]).unwrap_err().to_string();
    assert!(m.contains("row 0") && m.contains("NaN"), "{m}");
    assert!(t.files().is_empty());
}

#[test]
fn a_large_translation_moves_the_offset_with_the_points() {
    let t = Tmp::new();
    let a = t.path("a.las");
    let b = t.path("b.las");
    write(&a, &[cloud(100, 0.0)]).unwrap();
    let (schema, batches, _) = read_all(&a);
    // Every X moved by 5·10⁶ m: off the carried offset's grid, so the offset follows.
    let moved: Vec<_> = batches
        .iter()
        .map(|b| {
            let x = f64s(std::slice::from_ref(b), "X")
                .iter()
                .map(|v| v + 5.0e6)
                .collect::<Vec<_>>();
            replace(b, "X", f64a(&x))
        })
        .collect();
    write_schema(&b, &schema, &moved).unwrap();
    let (s2, got, _) = read_all(&b);
    let worst = f64s(&got, "X")
        .iter()
        .zip(f64s(&moved, "X"))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 0.0005 + 1e-6, "{worst}");
    assert!(header_json(&s2)["offset"][0].as_f64().unwrap() > 4.0e6);
}

#[test]
fn a_value_that_does_not_fit_its_field_is_refused() {
    let t = Tmp::new();
    let out = t.path("flags.las");
    let xyz = || {
        vec![
            ("X", f64a(&[0.0, 0.0])),
            ("Y", f64a(&[0.0, 0.0])),
            ("Z", f64a(&[0.0, 0.0])),
        ]
    };
    let mut cols = xyz();
    cols.push((
        "Synthetic",
        std::sync::Arc::new(UInt8Array::from(vec![1u8, 2])) as _,
    ));
    let m = write(&out, &[batch(cols)]).unwrap_err().to_string();
    assert!(
        m.contains("'Synthetic' row 1") && m.contains("0 to 1"),
        "{m}"
    );
    // A legacy classification has 5 bits.
    let mut cols = xyz();
    cols.push((
        "Classification",
        std::sync::Arc::new(UInt8Array::from(vec![31u8, 32])) as _,
    ));
    let m = write(&out, &[batch(cols)]).unwrap_err().to_string();
    assert!(
        m.contains("'Classification' row 1") && m.contains("0 to 31"),
        "{m}"
    );
    // A null.
    let mut cols = xyz();
    cols.push((
        "Intensity",
        std::sync::Arc::new(UInt16Array::from(vec![Some(1u16), None])) as _,
    ));
    let m = write(&out, &[batch(cols)]).unwrap_err().to_string();
    assert!(m.contains("'Intensity' is null at row 1"), "{m}");
    // No coordinates.
    let only = batch(vec![(
        "Intensity",
        std::sync::Arc::new(UInt16Array::from(vec![1u16])) as _,
    )]);
    let m = write(&out, &[only]).unwrap_err().to_string();
    assert!(m.contains("X, Y, Z"), "{m}");
    // A column no field or extra-bytes dimension holds.
    let mut cols = xyz();
    cols.push((
        "label",
        std::sync::Arc::new(arrow_array::StringArray::from(vec!["a", "b"])) as _,
    ));
    let m = write(&out, &[batch(cols)]).unwrap_err().to_string();
    assert!(m.contains("'label'") && m.contains("Utf8"), "{m}");
    assert!(t.files().is_empty(), "left behind: {:?}", t.files());
}

#[test]
fn extended_columns_choose_format_6_to_10_and_scan_angles_keep_their_steps() {
    let t = Tmp::new();
    let out = t.path("e.las");
    let angles = [-30.0f32, 0.006, 12.342];
    let b = batch(vec![
        ("X", f64a(&[0.0, 1.0, 2.0])),
        ("Y", f64a(&[0.0, 1.0, 2.0])),
        ("Z", f64a(&[0.0, 1.0, 2.0])),
        (
            "ReturnNumber",
            std::sync::Arc::new(UInt8Array::from(vec![1u8, 9, 15])) as _,
        ),
        (
            "Overlap",
            std::sync::Arc::new(UInt8Array::from(vec![0u8, 1, 0])) as _,
        ),
        (
            "ScanAngleRank",
            std::sync::Arc::new(arrow_array::Float32Array::from(angles.to_vec())) as _,
        ),
        (
            "Infrared",
            std::sync::Arc::new(UInt16Array::from(vec![7u16, 8, 9])) as _,
        ),
    ]);
    write(&out, &[b]).unwrap();
    let (schema, batches, _) = read_all(&out);
    let h = header_json(&schema);
    assert_eq!(
        (h["point_format"].as_u64(), h["version"].as_str()),
        (Some(8), Some("1.4"))
    );
    let got = &batches[..];
    assert_eq!(u8s(got, "ReturnNumber"), vec![1, 9, 15]);
    assert_eq!(u8s(got, "Overlap"), vec![0, 1, 0]);
    assert_eq!(u16s(got, "Infrared"), vec![7, 8, 9]);
    let a = got[0].column_by_name("ScanAngleRank").unwrap();
    assert_eq!(a.data_type(), &DataType::Float32);
    let a = a
        .as_any()
        .downcast_ref::<arrow_array::Float32Array>()
        .unwrap();
    for (g, w) in a.values().iter().zip(angles) {
        assert!((g - w).abs() <= 0.003, "{g} vs {w}");
    }
}

#[test]
fn malformed_files_are_errors_naming_the_file() {
    let t = Tmp::new();
    let good = t.path("good.las");
    write(&good, &[cloud(1000, 0.0)]).unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let check = |name: &str, data: &[u8], needle: &str| {
        let p = t.path(name);
        std::fs::write(&p, data).unwrap();
        let e = match Reader::open(&p) {
            Err(e) => e,
            Ok(mut r) => loop {
                match r.next_batch() {
                    Err(e) => break e,
                    Ok(Some(_)) => {}
                    Ok(None) => panic!("{name} was read without an error"),
                }
            },
        };
        let m = e.to_string();
        assert!(matches!(e, Error::Malformed { .. }), "{name}: {e:?}");
        assert!(m.contains(name) && m.contains(needle), "{name}: {m}");
    };
    check("only.las", b"LASF", "not a readable LAS header");
    // A header that claims more points than the file holds.
    let mut lie = bytes.clone();
    lie[107..111].copy_from_slice(&2000u32.to_le_bytes());
    check(
        "lie.las",
        &lie,
        "says 2000 points but the file holds only 1000",
    );
    // A point record cut in the middle.
    check("cut.las", &bytes[..bytes.len() - 7], "holds only 999");
    // A LAZ whose chunk table is cut short.
    let laz = t.path("good.laz");
    write(&laz, &[cloud(1000, 0.0)]).unwrap();
    let z = std::fs::read(&laz).unwrap();
    check("cut.laz", &z[..z.len() - 4], "chunk table");
    // A LAZ whose point data is cut short.
    let start = u32::from_le_bytes(z[96..100].try_into().unwrap()) as usize;
    let mut short = z[..start + 8 + (z.len() - start) / 3].to_vec();
    short.extend_from_slice(&z[z.len() - 8..]);
    check("short.laz", &short, "");
    // A point format that does not exist.
    let mut fmt = bytes.clone();
    fmt[104] = 11;
    check("fmt.las", &fmt, "point data record format 11");
}

#[test]
fn a_laz_of_several_slabs_reads_back_in_batches_of_64_ki_points() {
    // More than the 8·64 Ki points decompressed at a time, and than the 400 000 points handed
    // to the compressor at a time.
    let t = Tmp::new();
    let out = t.path("big.laz");
    let n = 8 * 65536 + 70_000;
    let b = [cloud(n, 0.0)];
    write(&out, &b).unwrap();
    let mut r = Reader::open(&out).unwrap();
    assert_eq!(r.total_rows(), Some(n as u64));
    let mut batches = Vec::new();
    let mut next = 0u64;
    while let Some(ib) = r.next_batch().unwrap() {
        assert_eq!(ib.first_row, next);
        assert!(ib.batch.num_rows() == 65536 || next + ib.batch.num_rows() as u64 == n as u64);
        next += ib.batch.num_rows() as u64;
        batches.push(ib.batch);
    }
    assert_eq!(next, n as u64);
    assert_eq!(f64s(&batches, "GpsTime"), f64s(&b, "GpsTime"));
    assert_eq!(u16s(&batches, "Intensity"), u16s(&b, "Intensity"));
    assert_eq!(f64s(&batches, "height"), f64s(&b, "height"));
}

#[test]
fn a_refusal_deep_in_a_batch_names_its_row_over_the_whole_input() {
    // The records are encoded block by block: the row named is still the input's.
    let t = Tmp::new();
    let out = t.path("deep.las");
    let n = 10_000;
    let first = batch(vec![
        ("X", f64a(&[0.0, 1.0])),
        ("Y", f64a(&[0.0, 0.0])),
        ("Z", f64a(&[0.0, 0.0])),
    ]);
    let mut x = vec![5.0; n];
    x[9_000] = -1.0e8;
    let flags: Vec<u8> = (0..n).map(|i| u8::from(i == 7_000) * 2).collect();
    let second = batch(vec![
        ("X", f64a(&x)),
        ("Y", f64a(&vec![0.0; n])),
        ("Z", f64a(&vec![0.0; n])),
    ]);
    let m = write(&out, &[first.clone(), second.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("row 9002") && m.contains("X = -100000000"),
        "{m}"
    );
    // A field's value that does not fit, in a later block than the first.
    x[9_000] = 5.0;
    let third = batch(vec![
        ("X", f64a(&x)),
        ("Y", f64a(&vec![0.0; n])),
        ("Z", f64a(&vec![0.0; n])),
        ("Synthetic", std::sync::Arc::new(UInt8Array::from(flags))),
    ]);
    let first = batch(vec![
        ("X", f64a(&[0.0, 1.0])),
        ("Y", f64a(&[0.0, 0.0])),
        ("Z", f64a(&[0.0, 0.0])),
        (
            "Synthetic",
            std::sync::Arc::new(UInt8Array::from(vec![0u8, 1])),
        ),
    ]);
    let m = write(&out, &[first, third]).unwrap_err().to_string();
    assert!(m.contains("'Synthetic' row 7002"), "{m}");
    assert!(t.files().is_empty(), "left behind: {:?}", t.files());
}
