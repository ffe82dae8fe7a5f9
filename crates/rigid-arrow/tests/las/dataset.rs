//! A dataset of LAS files whose headers differ, written back as a dataset: each output file
//! keeps its own input's header (scale, offset, CRS record).

use std::sync::Arc;

use arrow_schema::Schema;
use rigid_arrow::{DatasetWriter, Reader, WriteOptions};

use super::util::*;

/// `schema` with its carried LAS header changed by `edit`.
fn with_header(schema: &Schema, edit: impl FnOnce(&mut serde_json::Value)) -> Arc<Schema> {
    let mut h = header_json(schema);
    edit(&mut h);
    let mut meta = schema.metadata().clone();
    meta.insert("rigid:las_header".to_owned(), h.to_string());
    Arc::new(Schema::new_with_metadata(schema.fields().clone(), meta))
}

/// Read the dataset `dir` and write it back as the dataset `out` in its own format, as a
/// row-wise command that changes nothing does.
pub fn copy_dataset(dir: &str, out: &str) -> rigid_arrow::Result<()> {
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

#[test]
fn each_file_of_a_las_dataset_output_keeps_its_own_header() {
    let t = Tmp::new();
    std::fs::create_dir_all(t.path("in")).unwrap();
    // Two surveys 200 km apart: their own scale, offset and CRS record each.
    let a = cloud(100, 1000.0);
    write(&t.path("in/a.las"), std::slice::from_ref(&a)).unwrap();
    write(&t.path("b0.las"), &[cloud(100, 2.0e5)]).unwrap();
    let (s0, b, _) = read_all(&t.path("b0.las"));
    let schema = with_header(&s0, |h| {
        h["scale"] = serde_json::json!([0.01, 0.01, 0.01]);
        h["offset"] = serde_json::json!([200000.0, 4000000.0, 0.0]);
        // A WKT CRS record ("WKT B").
        h["vlrs"] = serde_json::json!([{"user_id": "LASF_Projection", "record_id": 2112,
            "description": "", "data": "V0tUIEI="}]);
    });
    write_schema(&t.path("in/b.las"), &schema, &b).unwrap();
    let (sa, _, _) = read_all(&t.path("in/a.las"));
    let (sb, _, _) = read_all(&t.path("in/b.las"));
    assert_eq!(header_json(&sb)["scale"][0], 0.01);

    copy_dataset(&t.path("in"), &t.path("out")).unwrap();
    for (name, input) in [("a.las", &sa), ("b.las", &sb)] {
        let (s, got, _) = read_all(&t.path(&format!("out/{name}")));
        let (h, want) = (header_json(&s), header_json(input));
        for k in ["scale", "offset", "point_format", "vlrs"] {
            assert_eq!(h[k], want[k], "{name}: {k}");
        }
        let (_, batches, _) = read_all(&t.path(&format!("in/{name}")));
        assert_eq!(f64s(&got, "X"), f64s(&batches, "X"), "{name}");
    }
}
