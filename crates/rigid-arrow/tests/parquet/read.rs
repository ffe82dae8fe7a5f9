//! The reader: row groups streamed in batches, row numbers, projection, files from other
//! writers' settings (Hadoop LZ4, no embedded Arrow schema).

use std::fs::File;
use std::sync::Arc;

use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::basic::Compression as Codec;
use parquet::file::properties::WriterProperties;
use rigid_arrow::arrow_array::{Array, ArrayRef, Int64Array, RecordBatch};
use rigid_arrow::arrow_schema::{DataType, Field, Schema};
use rigid_arrow::{InputFormat, Reader};

use super::{Dir, col, f32s, f64s, fsl, read_all};

/// Write `b` with arrow-rs directly: `group` rows per row group, `codec`.
fn write_raw(path: &str, b: &RecordBatch, group: usize, codec: Codec, skip_arrow: bool) {
    let props = WriterProperties::builder()
        .set_max_row_group_row_count(Some(group))
        .set_compression(codec)
        .build();
    let mut w = ArrowWriter::try_new_with_options(
        File::create(path).unwrap(),
        b.schema(),
        ArrowWriterOptions::new()
            .with_properties(props)
            .with_skip_arrow_metadata(skip_arrow),
    )
    .unwrap();
    w.write(b).unwrap();
    w.close().unwrap();
}

fn points(n: usize) -> RecordBatch {
    let v = |k: f64| (0..n).map(|i| i as f64 + k).collect::<Vec<_>>();
    RecordBatch::try_from_iter([
        ("x", f64s(&v(0.0))),
        ("y", f64s(&v(0.5))),
        ("z", f64s(&v(0.25))),
        (
            "id",
            Arc::new(Int64Array::from((0..n as i64).collect::<Vec<_>>())) as ArrayRef,
        ),
    ])
    .unwrap()
}

#[test]
fn row_groups_are_streamed_in_batches_of_at_most_64_ki_rows() {
    let d = Dir::new();
    let p = d.path("rg.parquet");
    let b = points(3500);
    write_raw(&p, &b, 1000, Codec::SNAPPY, false);
    let mut r = Reader::open(&p).unwrap();
    assert_eq!(r.total_rows(), Some(3500));
    let mut sizes = Vec::new();
    let mut next = 0u64;
    while let Some(ib) = r.next_batch().unwrap() {
        assert_eq!(ib.first_row, next);
        assert_eq!(ib.index, sizes.len());
        assert_eq!(ib.part, 0);
        next += ib.batch.num_rows() as u64;
        sizes.push(ib.batch.num_rows());
        assert_eq!(r.rows_read(), next);
    }
    // A batch never spans two row groups.
    assert_eq!(sizes, vec![1000, 1000, 1000, 500]);
    assert!(r.next_batch().unwrap().is_none());

    let p = d.path("one.parquet");
    let b = points(100_000);
    write_raw(&p, &b, 1 << 20, Codec::UNCOMPRESSED, false);
    let (_, batches) = read_all(&p);
    let sizes: Vec<usize> = batches.iter().map(RecordBatch::num_rows).collect();
    assert_eq!(sizes, vec![65536, 100_000 - 65536]);
    assert_eq!(col(&batches, "y"), col(&[b], "y"));
}

#[test]
fn hadoop_lz4_lz4_raw_gzip_zstd_snappy_files_are_read() {
    let d = Dir::new();
    let b = points(2000);
    for (name, codec) in [
        ("lz4", Codec::LZ4),
        ("lz4raw", Codec::LZ4_RAW),
        ("gzip", Codec::GZIP(Default::default())),
        ("zstd", Codec::ZSTD(Default::default())),
        ("snappy", Codec::SNAPPY),
    ] {
        let p = d.path(&format!("{name}.parquet"));
        write_raw(&p, &b, 700, codec, false);
        let (_, got) = read_all(&p);
        assert_eq!(col(&got, "x"), col(std::slice::from_ref(&b), "x"), "{name}");
    }
}

#[test]
fn a_file_without_an_embedded_arrow_schema_reads_by_its_parquet_types() {
    let d = Dir::new();
    let p = d.path("plain.parquet");
    let inter: Vec<f32> = (0..30).map(|i| i as f32).collect();
    let b = RecordBatch::try_from_iter([("xyz", fsl(f32s(&inter), 3))]).unwrap();
    write_raw(&p, &b, 1 << 20, Codec::SNAPPY, true);
    let (schema, got) = read_all(&p);
    // Without ARROW:schema a fixed-size list comes back as a List (Parquet has no fixed size).
    assert!(
        matches!(schema.field(0).data_type(), DataType::List(_)),
        "{schema:?}"
    );
    assert_eq!(got[0].num_rows(), 10);
}

#[test]
fn projection_reads_the_kept_columns_and_nulls_the_others_in_place() {
    let d = Dir::new();
    let p = d.path("proj.parquet");
    let b = points(5000);
    write_raw(&p, &b, 2000, Codec::ZSTD(Default::default()), false);
    let mut r = Reader::open(&p).unwrap();
    let full = r.schema();
    r.project(&[2, 0]).unwrap();
    let schema = r.schema();
    assert_eq!(schema.fields().len(), 4);
    for (a, b) in schema.fields().iter().zip(full.fields()) {
        assert_eq!(a.name(), b.name());
        assert_eq!(a.data_type(), b.data_type());
    }
    let batches: Vec<RecordBatch> = r.map(|b| b.unwrap().batch).collect();
    assert_eq!(
        batches.iter().map(RecordBatch::num_rows).sum::<usize>(),
        5000
    );
    for bt in &batches {
        assert_eq!(bt.column(1).null_count(), bt.num_rows());
        assert_eq!(bt.column(3).null_count(), bt.num_rows());
        assert_eq!(bt.column(0).null_count(), 0);
    }
    assert_eq!(col(&batches, "x"), col(std::slice::from_ref(&b), "x"));
    assert_eq!(col(&batches, "z"), col(std::slice::from_ref(&b), "z"));
    // Nothing kept: the row count still comes.
    let mut r = Reader::open(&p).unwrap();
    r.project(&[]).unwrap();
    let n: usize = r.map(|b| b.unwrap().batch.num_rows()).sum();
    assert_eq!(n, 5000);
    // Out of range.
    let mut r = Reader::open(&p).unwrap();
    assert!(r.project(&[4]).is_err());
}

#[test]
fn an_empty_file_has_the_schema_and_no_batch() {
    let d = Dir::new();
    let p = d.path("empty.parquet");
    let b = points(0);
    write_raw(&p, &b, 100, Codec::SNAPPY, false);
    let mut r = Reader::open(&p).unwrap();
    assert_eq!(r.format(), InputFormat::Parquet);
    assert_eq!(r.total_rows(), Some(0));
    assert_eq!(r.schema().fields(), b.schema().fields());
    assert!(r.next_batch().unwrap().is_none());
}

#[test]
fn a_projection_keeps_the_kept_fields_non_nullable_in_files_and_datasets() {
    let d = Dir::new();
    std::fs::create_dir_all(d.path("set")).unwrap();
    let b = points(100);
    let fields: Vec<Field> = b
        .schema()
        .fields()
        .iter()
        .map(|f| f.as_ref().clone().with_nullable(false))
        .collect();
    let b = RecordBatch::try_new(Arc::new(Schema::new(fields)), b.columns().to_vec()).unwrap();
    for name in ["one.parquet", "set/a.parquet", "set/b.parquet"] {
        write_raw(&d.path(name), &b, 40, Codec::SNAPPY, false);
    }
    for input in ["one.parquet", "set"] {
        let mut r = Reader::open(&d.path(input)).unwrap();
        r.project(&[0, 2]).unwrap();
        let schema = r.schema();
        let nullable: Vec<bool> = schema.fields().iter().map(|f| f.is_nullable()).collect();
        // The kept x and z as the file has them; y and id come back all null.
        assert_eq!(nullable, [false, true, false, true], "{input}");
        let mut rows = 0;
        for item in r {
            let got = item.unwrap().batch;
            assert_eq!(got.schema().fields(), schema.fields(), "{input}");
            rows += got.num_rows();
        }
        assert_eq!(rows, if input == "set" { 200 } else { 100 });
    }
}
