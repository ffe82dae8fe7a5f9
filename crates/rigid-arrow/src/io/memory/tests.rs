//! Unit tests of [`MemorySource`] and [`MemorySink`].

use std::collections::HashMap;
use std::sync::Arc;

use arrow_array::{ArrayRef, Float64Array, Int32Array, RecordBatch};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};

use super::{MemoryOutput, MemorySource};
use crate::io::{BatchSink, BatchSource, InputFormat, Reader, Writer};

fn schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        Field::new("x", DataType::Float64, false),
        Field::new("id", DataType::Int32, false),
    ]))
}

fn batch(schema: &SchemaRef, xs: &[f64]) -> RecordBatch {
    let ids: Vec<i32> = (0..xs.len() as i32).collect();
    RecordBatch::try_new(
        schema.clone(),
        vec![
            Arc::new(Float64Array::from(xs.to_vec())) as ArrayRef,
            Arc::new(Int32Array::from(ids)),
        ],
    )
    .unwrap()
}

#[test]
fn a_source_numbers_rows_over_its_batches_and_knows_its_total() {
    let s = schema();
    let src = MemorySource::new(
        "table",
        s.clone(),
        vec![batch(&s, &[1.0, 2.0]), batch(&s, &[]), batch(&s, &[3.0])],
    );
    assert_eq!(src.total_rows(), Some(3));
    assert_eq!(src.format(), InputFormat::Stream);
    let mut r = Reader::from_source(Box::new(src));
    assert_eq!(r.file_name(), "table");
    assert_eq!(r.schema(), s);
    let got: Vec<(u64, usize, usize)> = (&mut r)
        .map(|b| {
            let b = b.unwrap();
            (b.first_row, b.index, b.batch.num_rows())
        })
        .collect();
    assert_eq!(got, vec![(0, 0, 2), (2, 1, 0), (2, 2, 1)]);
    assert_eq!(r.rows_read(), 3);
    assert!(r.next_batch().unwrap().is_none());
    assert!(!r.is_dataset());
    assert_eq!(r.parts(), vec!["table".to_owned()]);
}

#[test]
fn a_streamed_source_reports_the_failing_batch_and_then_ends() {
    let s = schema();
    let items = vec![
        Ok(batch(&s, &[1.0])),
        Err(ArrowError::ComputeError("the producer failed".to_owned())),
        Ok(batch(&s, &[2.0])),
    ];
    let mut src = MemorySource::from_iter("table", s, items.into_iter());
    assert_eq!(src.total_rows(), None);
    assert_eq!(src.next_batch().unwrap().unwrap().batch.num_rows(), 1);
    let e = src.next_batch().unwrap_err().to_string();
    assert!(e.starts_with("table: "), "{e}");
    assert!(
        e.contains("batch 1") && e.contains("the producer failed"),
        "{e}"
    );
    assert!(src.next_batch().unwrap().is_none());
}

#[test]
fn a_batch_with_other_columns_is_an_error_naming_it() {
    let s = schema();
    let other = Arc::new(Schema::new(vec![Field::new("y", DataType::Float64, false)]));
    let b = RecordBatch::try_new(
        other,
        vec![Arc::new(Float64Array::from(vec![1.0])) as ArrayRef],
    )
    .unwrap();
    let mut src = MemorySource::from_iter(
        "table",
        s.clone(),
        vec![Ok(batch(&s, &[1.0])), Ok(b)].into_iter(),
    );
    assert!(src.next_batch().unwrap().is_some());
    let e = src.next_batch().unwrap_err().to_string();
    assert!(
        e.contains("table") && e.contains("batch 1") && e.contains("\"y\""),
        "{e}"
    );
    assert!(src.next_batch().unwrap().is_none());
}

#[test]
fn a_batch_without_the_metadata_takes_the_inputs_schema() {
    let plain = schema();
    let meta = Arc::new(
        plain
            .as_ref()
            .clone()
            .with_metadata(HashMap::from([("k".to_owned(), "v".to_owned())])),
    );
    let mut src = MemorySource::new("table", meta.clone(), vec![batch(&plain, &[1.0])]);
    let b = src.next_batch().unwrap().unwrap();
    assert_eq!(b.batch.schema(), meta);
}

#[test]
fn the_output_is_there_only_once_the_sink_finished() {
    let s = schema();
    let out = MemoryOutput::new();
    let mut sink = out.sink("result", &s);
    sink.write(&batch(&s, &[1.0, 2.0])).unwrap();
    sink.write(&batch(&s, &[3.0])).unwrap();
    assert!(out.take().is_none());
    Box::new(sink).finish().unwrap();
    let (schema, batches) = out.take().unwrap();
    assert_eq!(schema, s);
    let rows: Vec<usize> = batches.iter().map(RecordBatch::num_rows).collect();
    assert_eq!(rows, vec![2, 1]);
    // Taken once.
    assert!(out.take().is_none());
}

#[test]
fn a_dropped_sink_leaves_nothing() {
    let s = schema();
    let out = MemoryOutput::new();
    assert!(out.created_schema().is_none());
    {
        let mut w = Writer::from_sink(Box::new(out.sink("result", &s)));
        w.write(&batch(&s, &[1.0])).unwrap();
    }
    assert!(out.take().is_none());
    // The schema it was created with is known all the same.
    assert_eq!(out.created_schema(), Some(s.clone()));
    let mut w = Writer::from_sink(Box::new(out.sink("result", &s)));
    w.write(&batch(&s, &[])).unwrap();
    w.finish().unwrap();
    let (schema, batches) = out.take().unwrap();
    assert_eq!((schema, batches.len()), (s, 1));
}

#[test]
fn a_sink_refuses_a_batch_of_other_columns() {
    let s = schema();
    let out = MemoryOutput::new();
    let mut sink = out.sink("result", &s);
    let other = Arc::new(Schema::new(vec![Field::new("y", DataType::Float64, false)]));
    let b = RecordBatch::try_new(
        other,
        vec![Arc::new(Float64Array::from(vec![1.0])) as ArrayRef],
    )
    .unwrap();
    let e = sink.write(&b).unwrap_err().to_string();
    assert!(e.contains("result") && e.contains("\"y\""), "{e}");
}
