//! A dataset of Parquet files whose metadata differ, written back as a dataset: each output
//! file keeps its own input's metadata and bounding boxes, and a `geo` that differs beyond its
//! boxes is refused naming both files.

use rigid_arrow::arrow_array::RecordBatch;
use rigid_arrow::{DatasetWriter, GEO_KEY, Reader, WriteOptions};
use serde_json::{Value, json};

use super::{Dir, f64s, read_all, with_meta, write_parquet, xyz_struct};

/// Read the dataset `dir` and write it back as the dataset `out`, as `convert` does.
fn copy_dataset(dir: &str, out: &str) -> rigid_arrow::Result<()> {
    let mut r = Reader::open(dir)?;
    let parts = r.parts();
    let mut w = DatasetWriter::create(
        out,
        &r.schema(),
        &WriteOptions::default(),
        r.format(),
        &parts,
    )?;
    while let Some(b) = r.next_batch()? {
        w.write(b.part, &b.batch)?;
    }
    w.finish()
}

/// A part of native points `xs` (y = 1, z = 2) with the GeoParquet CRS `crs` and the metadata
/// `note`.
fn part(d: &Dir, name: &str, xs: &[f64], crs: &str, note: &str) {
    let geo = json!({
        "version": "1.1.0",
        "primary_column": "geometry",
        "columns": {"geometry": {"encoding": "point", "geometry_types": ["Point Z"],
                                 "crs": crs}},
    });
    let n = xs.len();
    let b = RecordBatch::try_from_iter([(
        "geometry",
        xyz_struct(f64s(xs), f64s(&vec![1.0; n]), f64s(&vec![2.0; n])),
    )])
    .unwrap();
    let b = with_meta(b, &[(GEO_KEY, &geo.to_string()), ("note", note)]);
    write_parquet(&d.path(name), &[b], None);
}

fn geo_of(path: &str) -> Value {
    let (s, _) = read_all(path);
    serde_json::from_str(s.metadata().get(GEO_KEY).unwrap()).unwrap()
}

#[test]
fn each_file_of_a_parquet_dataset_output_keeps_its_own_metadata() {
    let d = Dir::new();
    std::fs::create_dir_all(d.path("in")).unwrap();
    part(&d, "in/a.parquet", &[0.0, 1.0], "EPSG:32633", "survey a");
    part(
        &d,
        "in/b.parquet",
        &[500.0, 700.0],
        "EPSG:32633",
        "survey b",
    );
    copy_dataset(&d.path("in"), &d.path("out")).unwrap();
    for (name, note, bbox) in [
        ("a", "survey a", json!([0.0, 1.0, 2.0, 1.0, 1.0, 2.0])),
        ("b", "survey b", json!([500.0, 1.0, 2.0, 700.0, 1.0, 2.0])),
    ] {
        let p = d.path(&format!("out/{name}.parquet"));
        let (s, _) = read_all(&p);
        assert_eq!(s.metadata().get("note").unwrap(), note, "{name}");
        assert_eq!(geo_of(&p)["columns"]["geometry"]["bbox"], bbox, "{name}");
    }
}

#[test]
fn a_part_whose_geo_differs_beyond_its_boxes_is_refused_naming_both_files() {
    let d = Dir::new();
    std::fs::create_dir_all(d.path("in")).unwrap();
    part(&d, "in/a.parquet", &[0.0], "EPSG:32633", "a");
    part(&d, "in/b.parquet", &[1.0], "EPSG:4326", "b");
    let e = copy_dataset(&d.path("in"), &d.path("out")).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("b.parquet") && m.contains("a.parquet") && m.contains("'geo'"),
        "{m}"
    );
    // Nothing left: no OUT, no temporary directory beside it.
    assert_eq!(d.files(), ["in"]);
}

/// Write the dataset `dir` as `out` under the output schema `f` makes of the first file's
/// schema (a command's rewrite of the metadata).
fn rewrite_dataset(
    dir: &str,
    out: &str,
    f: impl Fn(&rigid_arrow::arrow_schema::Schema) -> rigid_arrow::arrow_schema::Schema,
) -> rigid_arrow::Result<()> {
    let mut r = Reader::open(dir)?;
    let parts = r.parts();
    let schema = std::sync::Arc::new(f(&r.schema()));
    let mut w = DatasetWriter::create(out, &schema, &WriteOptions::default(), r.format(), &parts)?;
    while let Some(b) = r.next_batch()? {
        w.write(
            b.part,
            &RecordBatch::try_new(schema.clone(), b.batch.columns().to_vec()).unwrap(),
        )?;
    }
    w.finish()
}

#[test]
fn a_rewrite_of_the_first_file_s_metadata_carries_over_only_where_it_holds() {
    let d = Dir::new();
    std::fs::create_dir_all(d.path("in")).unwrap();
    part(&d, "in/a.parquet", &[0.0, 1.0], "EPSG:32633", "a");
    part(&d, "in/b.parquet", &[500.0, 700.0], "EPSG:32633", "b");
    // A plan that moved the points: `geo` without its boxes (recomputed per file); `note`
    // left as each file has it.
    let moved = |s: &rigid_arrow::arrow_schema::Schema| {
        rigid_arrow::refresh_geo(s, &[0]).schema().as_ref().clone()
    };
    rewrite_dataset(&d.path("in"), &d.path("out"), moved).unwrap();
    let p = d.path("out/b.parquet");
    assert_eq!(
        geo_of(&p)["columns"]["geometry"]["bbox"],
        json!([500.0, 1.0, 2.0, 700.0, 1.0, 2.0])
    );
    assert_eq!(geo_of(&p)["columns"]["geometry"]["crs"], "EPSG:32633");
    assert_eq!(read_all(&p).0.metadata().get("note").unwrap(), "b");
    // A command that rewrote `note`, which differs between the files: not known to hold for
    // b, refused naming both.
    let noted = |s: &rigid_arrow::arrow_schema::Schema| {
        let mut m = s.metadata().clone();
        m.insert("note".to_owned(), "rewritten".to_owned());
        rigid_arrow::arrow_schema::Schema::new_with_metadata(s.fields().clone(), m)
    };
    let m = rewrite_dataset(&d.path("in"), &d.path("out2"), noted)
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("b.parquet") && m.contains("a.parquet") && m.contains("'note'"),
        "{m}"
    );
    assert_eq!(d.files(), ["in", "out"]);
}

/// The output's columns carry the first file's field metadata: a later part whose column has
/// other field metadata is refused naming both files, nothing is left.
#[test]
fn a_part_whose_column_metadata_differs_is_refused_naming_both_files() {
    use rigid_arrow::arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let d = Dir::new();
    std::fs::create_dir_all(d.path("in")).unwrap();
    for (name, unit) in [("a", "m"), ("b", "ft")] {
        let meta: std::collections::HashMap<String, String> =
            [("unit".to_owned(), unit.to_owned())].into();
        let schema = Schema::new(vec![
            Field::new("x", DataType::Float64, false).with_metadata(meta),
        ]);
        let b = RecordBatch::try_new(Arc::new(schema), vec![f64s(&[1.0, 2.0])]).unwrap();
        write_parquet(&d.path(&format!("in/{name}.parquet")), &[b], None);
    }
    let e = copy_dataset(&d.path("in"), &d.path("out")).unwrap_err();
    let m = e.to_string();
    assert!(
        m.contains("b.parquet") && m.contains("a.parquet") && m.contains("'x'"),
        "{m}"
    );
    assert_eq!(d.files(), ["in"]);
}
