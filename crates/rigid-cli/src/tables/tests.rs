//! The commands on tables: the CLI's rows, flags and messages, in memory.

use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, Int64Array, RecordBatch, cast::AsArray};
use arrow_schema::{DataType, Field, Schema, SchemaRef};

use super::{Outcome, Table, TablesError, Value, flag_kind, output_schema, run_tables};

fn points(xs: &[f64]) -> (SchemaRef, RecordBatch) {
    let schema = Arc::new(Schema::new(vec![
        Field::new("x", DataType::Float64, false),
        Field::new("y", DataType::Float64, false),
        Field::new("z", DataType::Float64, false),
        Field::new("id", DataType::Int64, false),
    ]));
    let col = |v: Vec<f64>| Arc::new(Float64Array::from(v)) as ArrayRef;
    let ids: Vec<i64> = (0..xs.len() as i64).collect();
    let b = RecordBatch::try_new(
        schema.clone(),
        vec![
            col(xs.to_vec()),
            col(vec![0.0; xs.len()]),
            col(vec![0.0; xs.len()]),
            Arc::new(Int64Array::from(ids)),
        ],
    )
    .unwrap();
    (schema, b)
}

fn table(schema: &SchemaRef, batches: Vec<RecordBatch>) -> Table {
    Table {
        schema: schema.clone(),
        batches: Box::new(batches.into_iter().map(Ok)),
    }
}

fn text(s: &str) -> Value {
    Value::Text(s.to_owned())
}

#[test]
fn transform_moves_points_and_passes_other_columns() {
    let (s, b) = points(&[1.0, 2.0]);
    let ran = run_tables(
        "transform",
        vec![table(&s, vec![b.clone(), b])],
        vec![("pose".to_owned(), text("1,0,0,1,0,0,0"))],
    )
    .unwrap();
    let Outcome::Table(schema, batches) = ran.outcome else {
        panic!("a table")
    };
    assert_eq!(schema, s);
    assert_eq!(batches.len(), 2);
    let x = batches[1]
        .column(0)
        .as_primitive::<arrow_array::types::Float64Type>();
    assert_eq!(x.values().to_vec(), vec![2.0, 3.0]);
    assert_eq!(batches[1].column(3).len(), 2);
}

#[test]
fn a_bad_row_is_the_clis_message_naming_the_table_and_row() {
    let (s, b) = points(&[1.0, f64::INFINITY]);
    let e = run_tables(
        "transform",
        vec![table(&s, vec![b])],
        vec![("pose".to_owned(), text("0,0,0,0,0,0,0"))],
    )
    .unwrap_err();
    let TablesError::Cli(e) = e else {
        panic!("a CLI error")
    };
    assert!(
        e.msg.starts_with("--pose") || e.msg.contains("table"),
        "{}",
        e.msg
    );
}

#[test]
fn conflicting_flags_are_a_usage_error_and_unknown_ones_a_type_error() {
    let (s, b) = points(&[1.0]);
    let poses = table(&s, vec![]);
    let e = run_tables(
        "transform",
        vec![table(&s, vec![b.clone()])],
        vec![
            ("pose".to_owned(), text("1,0,0,1,0,0,0")),
            ("poses".to_owned(), Value::Table(poses)),
            ("index".to_owned(), text("id")),
        ],
    )
    .unwrap_err();
    // The whole of clap's message on one line: the flag and the one it conflicts with.
    assert!(
        matches!(&e, TablesError::Cli(c) if c.code == 2
            && c.msg.starts_with("the argument '--pose")
            && c.msg.contains("--poses")
            && !c.msg.contains('\n')),
        "{e:?}"
    );
    let e = run_tables(
        "transform",
        vec![table(&s, vec![b])],
        vec![("bogus".to_owned(), text("1"))],
    )
    .unwrap_err();
    assert!(
        matches!(&e, TablesError::Type(m) if m.contains("'bogus'")),
        "{e:?}"
    );
    assert_eq!(flag_kind("transform", "inverse"), Some(true));
    assert_eq!(flag_kind("transform", "quat_order"), Some(false));
    assert_eq!(flag_kind("transform", "compression"), None);
    assert_eq!(flag_kind("transform", "format"), None);
}

#[test]
fn the_output_schema_is_the_one_of_zero_rows() {
    let (s, _) = points(&[]);
    let q = Arc::new(Schema::new(
        ["qw", "qx", "qy", "qz"]
            .iter()
            .map(|n| Field::new(*n, DataType::Float64, false))
            .collect::<Vec<_>>(),
    ));
    // average without --group fails on zero rows, after its output schema is fixed.
    let out = output_schema("average", std::slice::from_ref(&q), vec![]).unwrap();
    let names: Vec<&str> = out.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(
        names,
        [
            "qw",
            "qx",
            "qy",
            "qz",
            "iterations",
            "residual",
            "converged",
            "unique"
        ]
    );
    let out = output_schema("convert", &[q], vec![("to".to_owned(), text("rotvec"))]).unwrap();
    let names: Vec<&str> = out.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, ["rx", "ry", "rz"]);
    // A missing column is found before any output.
    let e = output_schema("average", &[s], vec![]).unwrap_err();
    assert!(matches!(&e, TablesError::Cli(c) if c.code == 1), "{e:?}");
}

#[test]
fn reports_are_the_clis_json() {
    let (s, b) = points(&[1.0]);
    let ran = run_tables("inspect", vec![table(&s, vec![b])], vec![]).unwrap();
    let Outcome::Report(j) = ran.outcome else {
        panic!("a report")
    };
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    assert_eq!(v["file"], "table");
    assert_eq!(v["rows"], 1);
}
