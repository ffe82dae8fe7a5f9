//! GeoParquet: the writer's recomputed bbox (one `geo` key), and `refresh_geo` plans.

use std::fs::File;
use std::sync::Arc;

use parquet::file::reader::{FileReader, SerializedFileReader};
use rigid_arrow::arrow_array::{Array, ArrayRef, BinaryArray, RecordBatch};
use rigid_arrow::arrow_schema::Schema;
use rigid_arrow::{Error, GEO_KEY, refresh_geo};
use serde_json::{Value, json};

use super::{Dir, f32s, f64s, read_all, with_meta, write_parquet, xyz_struct};

fn wkb_point_le(x: f64, y: f64, z: Option<f64>) -> Vec<u8> {
    let mut v = vec![1u8];
    v.extend_from_slice(&(if z.is_some() { 1001u32 } else { 1 }).to_le_bytes());
    for c in [Some(x), Some(y), z].into_iter().flatten() {
        v.extend_from_slice(&c.to_le_bytes());
    }
    v
}

fn wkb_point_be_ewkb_srid(x: f64, y: f64, z: f64) -> Vec<u8> {
    let mut v = vec![0u8];
    v.extend_from_slice(&(0x8000_0001u32 | 0x2000_0000).to_be_bytes());
    v.extend_from_slice(&4326u32.to_be_bytes());
    for c in [x, y, z] {
        v.extend_from_slice(&c.to_be_bytes());
    }
    v
}

fn binary(rows: Vec<Option<Vec<u8>>>) -> ArrayRef {
    Arc::new(BinaryArray::from_iter(rows))
}

/// The `geo` key-value entries of a Parquet file, as written.
fn geo_entries(path: &str) -> Vec<Value> {
    let r = SerializedFileReader::new(File::open(path).unwrap()).unwrap();
    r.metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .filter(|k| k.key == GEO_KEY)
                .map(|k| serde_json::from_str(k.value.as_deref().unwrap()).unwrap())
                .collect()
        })
        .unwrap_or_default()
}

fn geo_of(s: &Schema) -> Option<Value> {
    s.metadata()
        .get(GEO_KEY)
        .map(|g| serde_json::from_str(g).unwrap())
}

#[test]
fn native_point_bbox_is_recomputed_from_the_values_written_once() {
    let d = Dir::new();
    let p = d.path("native.parquet");
    let geo = json!({
        "version": "1.1.0",
        "primary_column": "geometry",
        "columns": {"geometry": {"encoding": "point", "geometry_types": ["Point Z"],
                                 "bbox": [0, 0, 0, 1, 1, 1], "crs": "EPSG:32633"}},
    });
    let mk = |xs: &[f64], ys: &[f64], zs: &[f64]| {
        let b =
            RecordBatch::try_from_iter([("geometry", xyz_struct(f64s(xs), f64s(ys), f64s(zs)))])
                .unwrap();
        with_meta(b, &[(GEO_KEY, &geo.to_string())])
    };
    let b1 = mk(&[5.0, -2.0], &[1.0, 7.5], &[f64::NAN, 3.0]);
    let b2 = mk(&[10.0], &[-4.0], &[100.0]);
    write_parquet(&p, &[b1, b2], None);
    let entries = geo_entries(&p);
    assert_eq!(entries.len(), 1, "{entries:?}");
    let col = &entries[0]["columns"]["geometry"];
    // Row 0's NaN z makes it an empty point: no extent.
    assert_eq!(col["bbox"], json!([-2.0, -4.0, 3.0, 10.0, 7.5, 100.0]));
    assert_eq!(col["crs"], json!("EPSG:32633"));
    // The reader hands the same `geo` to the commands.
    let (schema, _) = read_all(&p);
    assert_eq!(geo_of(&schema).unwrap(), entries[0]);
}

#[test]
fn a_geo_entry_whose_column_is_gone_is_removed_and_a_gone_primary_drops_the_key() {
    let d = Dir::new();
    let p = d.path("gone.parquet");
    let geo = json!({"version": "1.1.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "WKB", "geometry_types": []}}});
    let b = RecordBatch::try_from_iter([("x", f32s(&[1.0]))]).unwrap();
    write_parquet(&p, &[with_meta(b, &[(GEO_KEY, &geo.to_string())])], None);
    assert!(geo_entries(&p).is_empty());
}

/// PDAL's layout: X, Y, Z and a WKB point geometry.
fn pdal_batch(
    geo: &Value,
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    wkb: Vec<Option<Vec<u8>>>,
) -> RecordBatch {
    let b = RecordBatch::try_from_iter([
        ("X", f64s(xs)),
        ("Y", f64s(ys)),
        ("Z", f64s(zs)),
        ("geometry", binary(wkb)),
    ])
    .unwrap();
    with_meta(b, &[(GEO_KEY, &geo.to_string()), ("other", "kept")])
}

#[test]
fn wkb_points_are_rewritten_from_the_moved_points_and_their_bbox_recomputed() {
    let geo = json!({"version": "1.0.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "WKB",
                                              "geometry_types": ["Point Z", "Point"],
                                              "bbox": [0, 0, 0, 1, 1, 1]}}});
    let input = pdal_batch(
        &geo,
        &[0.0, 1.0, 2.0, 3.0],
        &[0.0; 4],
        &[0.0; 4],
        vec![
            Some(wkb_point_le(0.0, 0.0, Some(0.0))),
            Some(wkb_point_le(1.0, 0.0, None)),
            None,
            Some(wkb_point_be_ewkb_srid(3.0, 0.0, 0.0)),
        ],
    );
    let plan = refresh_geo(&input.schema(), &[0, 1, 2]);
    assert!(plan.warning().is_none());
    assert!(!plan.is_identity());
    // The stale bbox is gone from the plan's schema; everything else stays.
    let g = geo_of(plan.schema()).unwrap();
    assert!(g["columns"]["geometry"].get("bbox").is_none(), "{g}");
    assert_eq!(
        plan.schema().metadata().get("other").map(String::as_str),
        Some("kept")
    );
    assert_eq!(plan.schema().fields(), input.schema().fields());
    // The command moved the points: +10 in x, y = 2x, z = -1.
    let moved = pdal_batch(
        &geo,
        &[10.0, 11.0, 12.0, 13.0],
        &[0.0, 2.0, 4.0, 6.0],
        &[-1.0; 4],
        vec![
            Some(wkb_point_le(0.0, 0.0, Some(0.0))),
            Some(wkb_point_le(1.0, 0.0, None)),
            None,
            Some(wkb_point_be_ewkb_srid(3.0, 0.0, 0.0)),
        ],
    );
    let out = plan.apply(&moved, "in.parquet", 0).unwrap();
    let wkb = out
        .column(3)
        .as_any()
        .downcast_ref::<BinaryArray>()
        .unwrap();
    assert_eq!(wkb.value(0), wkb_point_le(10.0, 0.0, Some(-1.0)).as_slice());
    // A 2D point stays 2D.
    assert_eq!(wkb.value(1), wkb_point_le(11.0, 2.0, None).as_slice());
    assert!(wkb.is_null(2));
    // Big-endian EWKB with its SRID kept.
    assert_eq!(
        wkb.value(3),
        wkb_point_be_ewkb_srid(13.0, 6.0, -1.0).as_slice()
    );
    // Written: the bbox of the rewritten geometry (the 2D point has no z).
    let d = Dir::new();
    let p = d.path("pdal.parquet");
    write_parquet(&p, &[out], None);
    let entries = geo_entries(&p);
    assert_eq!(entries.len(), 1);
    assert_eq!(
        entries[0]["columns"]["geometry"]["bbox"],
        json!([10.0, 0.0, -1.0, 13.0, 6.0, -1.0])
    );
}

#[test]
fn a_wkb_row_that_is_not_a_point_is_an_error_naming_column_and_row() {
    let geo = json!({"version": "1.1.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "WKB", "geometry_types": []}}});
    // A LINESTRING with one point.
    let mut line = vec![1u8];
    line.extend_from_slice(&2u32.to_le_bytes());
    line.extend_from_slice(&1u32.to_le_bytes());
    line.extend_from_slice(&[0u8; 16]);
    let b = pdal_batch(
        &geo,
        &[0.0, 1.0],
        &[0.0; 2],
        &[0.0; 2],
        vec![Some(wkb_point_le(0.0, 0.0, None)), Some(line)],
    );
    let plan = refresh_geo(&b.schema(), &[0, 1, 2]);
    let e = plan.apply(&b, "in.parquet", 100).unwrap_err();
    assert!(matches!(e, Error::Malformed { .. }));
    let s = e.to_string();
    assert!(
        s.contains("in.parquet") && s.contains("'geometry'") && s.contains("row 101"),
        "{s}"
    );
}

#[test]
fn other_geometry_is_dropped_with_a_warning_and_the_key_with_its_primary() {
    let geo = json!({"version": "1.1.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "WKB",
                                              "geometry_types": ["Polygon"]}}});
    let b = pdal_batch(
        &geo,
        &[0.0],
        &[0.0],
        &[0.0],
        vec![Some(vec![1, 3, 0, 0, 0])],
    );
    let plan = refresh_geo(&b.schema(), &[0, 1, 2]);
    let w = plan.warning().expect("a warning");
    assert!(w.contains("'geometry'") && w.contains("geo"), "{w}");
    let names: Vec<&str> = plan
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().as_str())
        .collect();
    assert_eq!(names, vec!["X", "Y", "Z"]);
    assert!(plan.schema().metadata().get(GEO_KEY).is_none());
    let out = plan.apply(&b, "in.parquet", 0).unwrap();
    assert_eq!(out.num_columns(), 3);
    assert_eq!(out.column(0).to_data(), b.column(0).to_data());
}

#[test]
fn the_points_column_itself_is_kept_and_a_covering_column_dropped() {
    let geo = json!({"version": "1.1.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "point", "geometry_types": ["Point Z"],
                                              "bbox": [0, 0, 0, 0, 0, 0],
                                              "covering": {"bbox": {
                                                  "xmin": ["bbox", "xmin"], "ymin": ["bbox", "ymin"],
                                                  "xmax": ["bbox", "xmax"], "ymax": ["bbox", "ymax"]}}}}});
    let bbox = xyz_struct(f64s(&[0.0]), f64s(&[0.0]), f64s(&[0.0]));
    let b = RecordBatch::try_from_iter([
        (
            "geometry",
            xyz_struct(f64s(&[1.0]), f64s(&[2.0]), f64s(&[3.0])),
        ),
        ("bbox", bbox),
    ])
    .unwrap();
    let b = with_meta(b, &[(GEO_KEY, &geo.to_string())]);
    let plan = refresh_geo(&b.schema(), &[0]);
    let w = plan.warning().expect("a warning");
    assert!(w.contains("'bbox'"), "{w}");
    let g = geo_of(plan.schema()).unwrap();
    assert!(g["columns"]["geometry"].get("covering").is_none());
    assert!(g["columns"]["geometry"].get("bbox").is_none());
    assert_eq!(plan.schema().fields().len(), 1);
    let out = plan.apply(&b, "in.parquet", 0).unwrap();
    assert_eq!(out.column(0).to_data(), b.column(0).to_data());
}

#[test]
fn without_geo_the_plan_changes_nothing() {
    let b = RecordBatch::try_from_iter([
        ("x", f32s(&[1.0])),
        ("y", f32s(&[1.0])),
        ("z", f32s(&[1.0])),
    ])
    .unwrap();
    let plan = refresh_geo(&b.schema(), &[0, 1, 2]);
    assert!(plan.is_identity());
    assert!(plan.warning().is_none());
    assert_eq!(plan.schema().as_ref(), b.schema().as_ref());
    let out = plan.apply(&b, "in.parquet", 0).unwrap();
    assert_eq!(out, b);
}

#[test]
fn a_plan_that_only_drops_the_stale_bbox_gives_batches_of_its_schema() {
    let geo = json!({"version": "1.1.0", "primary_column": "geometry",
                     "columns": {"geometry": {"encoding": "point", "geometry_types": ["Point Z"],
                                              "bbox": [0, 0, 0, 0, 0, 0]}}});
    let b = RecordBatch::try_from_iter([(
        "geometry",
        xyz_struct(f64s(&[1.0]), f64s(&[2.0]), f64s(&[3.0])),
    )])
    .unwrap();
    let b = with_meta(b, &[(GEO_KEY, &geo.to_string())]);
    let plan = refresh_geo(&b.schema(), &[0]);
    assert!(plan.warning().is_none());
    assert!(!plan.is_identity());
    let out = plan.apply(&b, "in.parquet", 0).unwrap();
    assert_eq!(out.schema().as_ref(), plan.schema().as_ref());
    assert!(
        geo_of(&out.schema()).unwrap()["columns"]["geometry"]
            .get("bbox")
            .is_none()
    );
    assert_eq!(out.column(0).to_data(), b.column(0).to_data());
}

#[test]
fn a_geo_value_that_does_not_parse_is_dropped_with_a_warning() {
    for bad in ["{not json", "[1, 2]", "{\"version\": \"1.1.0\"}"] {
        let b = RecordBatch::try_from_iter([
            ("x", f64s(&[1.0])),
            ("y", f64s(&[2.0])),
            ("z", f64s(&[3.0])),
        ])
        .unwrap();
        let b = with_meta(b, &[(GEO_KEY, bad), ("other", "kept")]);
        let plan = refresh_geo(&b.schema(), &[0, 1, 2]);
        let w = plan.warning().expect("a warning");
        assert!(w.contains("'geo'") && !w.starts_with("warning"), "{w}");
        assert!(plan.schema().metadata().get(GEO_KEY).is_none(), "{bad}");
        assert_eq!(plan.schema().metadata().get("other").unwrap(), "kept");
        let out = plan.apply(&b, "in.parquet", 0).unwrap();
        assert!(out.schema().metadata().get(GEO_KEY).is_none());
        assert_eq!(out.column(0).to_data(), b.column(0).to_data());
    }
    // A plan over a schema without `geo` changes nothing.
    let b = RecordBatch::try_from_iter([("x", f64s(&[1.0]))]).unwrap();
    assert!(refresh_geo(&b.schema(), &[0]).is_identity());
}
