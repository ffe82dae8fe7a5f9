//! The writer: exact round trips (types, field metadata, extension columns, schema
//! metadata), encodings, codecs, row groups, atomic output.

use std::collections::HashMap;
use std::fs::File;
use std::sync::Arc;

use parquet::basic::{Compression as Codec, Encoding};
use parquet::file::reader::{FileReader, SerializedFileReader};
use rigid_arrow::arrow_array::{
    Array, ArrayRef, Decimal128Array, Float32Array, Int32Array, RecordBatch, StringArray,
    TimestampMicrosecondArray, UInt8Array, UInt64Array,
};
use rigid_arrow::arrow_schema::{DataType, Field, Schema, TimeUnit};
use rigid_arrow::{Compression, Error, InputFormat, OutputFormat, Reader, WriteOptions, Writer};

use super::{Dir, col, f32s, f64s, fsl, read_all, with_meta, write_parquet, xyz_struct};

/// A batch of every layout and of columns that are not roles.
fn every_layout(n: usize) -> RecordBatch {
    let v = |k: f32| -> Vec<f32> { (0..n).map(|i| i as f32 * 0.5 + k).collect() };
    let inter: Vec<f32> = (0..3 * n).map(|i| i as f32 * 0.25 - 3.0).collect();
    let tensor_vals: Vec<f64> = (0..9 * n).map(|i| (i % 9) as f64).collect();
    let tensor_field = Field::new("rot", super::fsl_type(DataType::Float64, 9), false)
        .with_metadata(HashMap::from([
            (
                "ARROW:extension:name".to_owned(),
                "arrow.fixed_shape_tensor".to_owned(),
            ),
            (
                "ARROW:extension:metadata".to_owned(),
                r#"{"shape":[3,3]}"#.to_owned(),
            ),
        ]));
    let columns: Vec<(Field, ArrayRef)> = vec![
        (Field::new("x", DataType::Float32, false), f32s(&v(0.0))),
        (Field::new("y", DataType::Float32, false), f32s(&v(1.0))),
        (Field::new("z", DataType::Float32, false), f32s(&v(2.0))),
        (
            Field::new("xyz", super::fsl_type(DataType::Float32, 3), false),
            fsl(f32s(&inter), 3),
        ),
        (
            Field::new(
                "pos",
                xyz_struct(f64s(&[0.0]), f64s(&[0.0]), f64s(&[0.0]))
                    .data_type()
                    .clone(),
                false,
            )
            .with_metadata(HashMap::from([("unit".to_owned(), "m".to_owned())])),
            xyz_struct(
                f64s(&(0..n).map(|i| i as f64).collect::<Vec<_>>()),
                f64s(&(0..n).map(|i| -(i as f64)).collect::<Vec<_>>()),
                f64s(&(0..n).map(|i| 1e300 * i as f64).collect::<Vec<_>>()),
            ),
        ),
        (tensor_field, fsl(f64s(&tensor_vals), 9)),
        (
            Field::new("id", DataType::UInt64, false),
            Arc::new(UInt64Array::from(
                (0..n as u64).map(|i| u64::MAX - i).collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("class", DataType::UInt8, false),
            Arc::new(UInt8Array::from(
                (0..n).map(|i| (i % 7) as u8).collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("money", DataType::Decimal128(20, 4), true),
            Arc::new(
                Decimal128Array::from(
                    (0..n)
                        .map(|i| (i % 3 != 0).then_some(i as i128 * 12345))
                        .collect::<Vec<_>>(),
                )
                .with_precision_and_scale(20, 4)
                .unwrap(),
            ),
        ),
        (
            Field::new(
                "t",
                DataType::Timestamp(TimeUnit::Microsecond, Some("UTC".into())),
                false,
            ),
            Arc::new(
                TimestampMicrosecondArray::from(
                    (0..n as i64)
                        .map(|i| 1_700_000_000_000_000 + i)
                        .collect::<Vec<_>>(),
                )
                .with_timezone("UTC"),
            ),
        ),
        (
            Field::new("name", DataType::Utf8, true),
            Arc::new(StringArray::from(
                (0..n)
                    .map(|i| (i % 2 == 0).then(|| format!("p{i}")))
                    .collect::<Vec<_>>(),
            )),
        ),
        (
            Field::new("nan", DataType::Float32, true),
            Arc::new(Float32Array::from(
                (0..n)
                    .map(|i| match i % 4 {
                        0 => None,
                        1 => Some(f32::NAN),
                        2 => Some(-0.0),
                        _ => Some(f32::from_bits(1)),
                    })
                    .collect::<Vec<_>>(),
            )),
        ),
    ];
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) = columns.into_iter().unzip();
    RecordBatch::try_new(Arc::new(Schema::new(fields)), arrays).unwrap()
}

/// Bit-level equality of two batches (NaN payloads and signed zeros included).
fn assert_same_bits(a: &RecordBatch, b: &RecordBatch) {
    assert_eq!(a.num_columns(), b.num_columns());
    for (c, (x, y)) in a.columns().iter().zip(b.columns()).enumerate() {
        assert_eq!(x.to_data(), y.to_data(), "column {c}");
    }
    let (fa, fb) = (
        a.column_by_name("nan").unwrap(),
        b.column_by_name("nan").unwrap(),
    );
    // The bits of the valid slots (a null slot's value is not stored).
    let bits = |a: &ArrayRef| -> Vec<Option<u32>> {
        a.as_any()
            .downcast_ref::<Float32Array>()
            .unwrap()
            .iter()
            .map(|v| v.map(f32::to_bits))
            .collect()
    };
    assert_eq!(bits(fa), bits(fb));
}

#[test]
fn every_layout_round_trips_exactly() {
    let d = Dir::new();
    let p = d.path("all.parquet");
    let b = with_meta(every_layout(1000), &[("note", "kept"), ("geo-not", "x")]);
    write_parquet(&p, std::slice::from_ref(&b), None);
    let r = Reader::open(&p).unwrap();
    assert_eq!(r.format(), InputFormat::Parquet);
    assert_eq!(r.total_rows(), Some(1000));
    let (schema, batches) = read_all(&p);
    // Types, nullability and field metadata (the extension type's too) as written.
    assert_eq!(schema.fields(), b.schema().fields());
    assert_eq!(
        schema.metadata().get("note").map(String::as_str),
        Some("kept")
    );
    assert_eq!(batches.len(), 1);
    assert_same_bits(&batches[0], &b);
}

#[test]
fn schema_metadata_is_the_files_key_value_metadata_once() {
    let d = Dir::new();
    let p = d.path("m.parquet");
    let b = with_meta(every_layout(3), &[("note", "kept")]);
    write_parquet(&p, &[b], None);
    let r = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
    let kv = r.metadata().file_metadata().key_value_metadata().unwrap();
    let keys: Vec<&str> = kv.iter().map(|k| k.key.as_str()).collect();
    assert_eq!(keys.iter().filter(|k| **k == "note").count(), 1, "{keys:?}");
    assert_eq!(keys.iter().filter(|k| **k == "ARROW:schema").count(), 1);
}

#[test]
fn floats_are_byte_stream_split_without_dictionary_and_zstd_by_default() {
    let d = Dir::new();
    let p = d.path("e.parquet");
    write_parquet(&p, &[every_layout(100)], None);
    let r = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
    let rg = r.metadata().row_group(0);
    let mut floats = 0;
    for c in rg.columns() {
        assert!(
            matches!(c.compression(), Codec::ZSTD(_)),
            "{}",
            c.column_path()
        );
        let path = c.column_path().string();
        let is_float = matches!(
            c.column_type(),
            parquet::basic::Type::FLOAT | parquet::basic::Type::DOUBLE
        );
        let encodings: Vec<Encoding> = c.encodings().collect();
        if is_float {
            floats += 1;
            assert!(
                encodings.contains(&Encoding::BYTE_STREAM_SPLIT),
                "{path}: {encodings:?}"
            );
            assert!(
                c.dictionary_page_offset().is_none(),
                "{path} has a dictionary"
            );
            assert!(!encodings.contains(&Encoding::RLE_DICTIONARY), "{path}");
        } else {
            assert!(!encodings.contains(&Encoding::BYTE_STREAM_SPLIT), "{path}");
        }
    }
    // x, y, z, xyz.item, pos.{x,y,z}, rot.item, nan.
    assert_eq!(floats, 9);
}

#[test]
fn each_codec_is_written_as_asked_and_read_back() {
    let d = Dir::new();
    for (c, want) in [
        (Compression::None, Codec::UNCOMPRESSED),
        (Compression::Snappy, Codec::SNAPPY),
        (Compression::Lz4, Codec::LZ4_RAW),
    ] {
        let p = d.path(&format!("{}.parquet", c.name()));
        let b = every_layout(500);
        write_parquet(&p, std::slice::from_ref(&b), Some(c));
        let r = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
        for col in r.metadata().row_group(0).columns() {
            assert_eq!(col.compression(), want);
        }
        let (_, got) = read_all(&p);
        assert_same_bits(&got[0], &b);
    }
    let p = d.path("gzip.parquet");
    let b = every_layout(500);
    write_parquet(&p, std::slice::from_ref(&b), Some(Compression::Gzip));
    let r = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
    assert!(matches!(
        r.metadata().row_group(0).column(0).compression(),
        Codec::GZIP(_)
    ));
    assert_same_bits(&read_all(&p).1[0], &b);
}

#[test]
fn row_groups_hold_one_mebirow() {
    let d = Dir::new();
    let p = d.path("big.parquet");
    let n = (1 << 20) + 5;
    let x: Vec<f32> = (0..n).map(|i| i as f32).collect();
    let b = RecordBatch::try_from_iter([("x", f32s(&x))]).unwrap();
    // In batches of 64 Ki rows, as a command writes.
    let mut w = Writer::create(
        &p,
        &b.schema(),
        &WriteOptions {
            format: None,
            compression: None,
            inputs: &[],
        },
    )
    .unwrap();
    let mut at = 0;
    while at < n {
        let len = (n - at).min(1 << 16);
        w.write(&b.slice(at, len)).unwrap();
        at += len;
    }
    w.finish().unwrap();
    let r = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
    let groups: Vec<i64> = r
        .metadata()
        .row_groups()
        .iter()
        .map(|g| g.num_rows())
        .collect();
    assert_eq!(groups, vec![1 << 20, 5]);
    let (_, batches) = read_all(&p);
    assert_eq!(
        col(&batches, "x"),
        x.iter().map(|&v| f64::from(v)).collect::<Vec<_>>()
    );
}

#[test]
fn an_unfinished_or_failed_write_leaves_no_file() {
    let d = Dir::new();
    let p = d.path("gone.parquet");
    let b = every_layout(10);
    {
        let mut w = Writer::create(&p, &b.schema(), &WriteOptions::default()).unwrap();
        w.write(&b).unwrap();
        // Dropped without finish.
    }
    assert!(d.files().is_empty(), "{:?}", d.files());
    // A batch of other columns is refused and nothing is left either.
    let mut w = Writer::create(&p, &b.schema(), &WriteOptions::default()).unwrap();
    let other = RecordBatch::try_from_iter([("q", f32s(&[1.0]))]).unwrap();
    assert!(w.write(&other).is_err());
    drop(w);
    assert!(d.files().is_empty(), "{:?}", d.files());
    // An earlier OUT stays as it was.
    write_parquet(&p, std::slice::from_ref(&b), None);
    let before = std::fs::read(&p).unwrap();
    {
        let mut w = Writer::create(&p, &b.schema(), &WriteOptions::default()).unwrap();
        w.write(&every_layout(20)).unwrap();
    }
    assert_eq!(std::fs::read(&p).unwrap(), before);
    assert_eq!(d.files(), vec!["gone.parquet".to_owned()]);
}

#[test]
fn out_naming_the_input_is_refused() {
    let d = Dir::new();
    let p = d.path("in.parquet");
    let b = every_layout(10);
    write_parquet(&p, std::slice::from_ref(&b), None);
    let e = Writer::create(
        &p,
        &b.schema(),
        &WriteOptions {
            format: Some(OutputFormat::Parquet),
            compression: None,
            inputs: &[&p],
        },
    )
    .unwrap_err();
    assert!(matches!(e, Error::SameFile { .. }), "{e}");
}

#[test]
fn a_column_parquet_cannot_hold_is_a_data_error_naming_out() {
    let d = Dir::new();
    let p = d.path("u.parquet");
    let t = DataType::Interval(rigid_arrow::arrow_schema::IntervalUnit::MonthDayNano);
    let schema = Arc::new(Schema::new(vec![Field::new("i", t, false)]));
    let e = match Writer::create(&p, &schema, &WriteOptions::default()) {
        Err(e) => e,
        Ok(mut w) => {
            let a = rigid_arrow::arrow_array::IntervalMonthDayNanoArray::from(vec![
                rigid_arrow::arrow_array::types::IntervalMonthDayNano::new(1, 2, 3),
            ]);
            let b = RecordBatch::try_new(schema.clone(), vec![Arc::new(a)]).unwrap();
            w.write(&b).and_then(|()| w.finish()).unwrap_err()
        }
    };
    assert!(matches!(e, Error::Unrepresentable { .. }), "{e:?}");
    assert!(e.to_string().contains("u.parquet"), "{e}");
    assert!(d.files().is_empty());
}

#[test]
fn nulls_in_a_nullable_int_column_pass() {
    let d = Dir::new();
    let p = d.path("n.parquet");
    let b = RecordBatch::try_from_iter([(
        "k",
        Arc::new(Int32Array::from(vec![Some(1), None, Some(3)])) as ArrayRef,
    )])
    .unwrap();
    write_parquet(&p, std::slice::from_ref(&b), None);
    let (_, got) = read_all(&p);
    assert_eq!(got[0].column(0).null_count(), 1);
    assert_eq!(got[0].column(0).to_data(), b.column(0).to_data());
}
