use std::collections::HashMap;
use std::sync::Arc;

use arrow_schema::{DataType, Field, Fields, Schema};

use super::find::{EXT_META, EXT_NAME, TENSOR};
use super::*;

fn f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, false)
}

fn list(name: &str, n: i32, item: DataType) -> Field {
    Field::new(
        name,
        DataType::FixedSizeList(Arc::new(Field::new("item", item, false)), n),
        false,
    )
}

fn xyz(name: &str, item: DataType) -> Field {
    let children: Fields = ["x", "y", "z"]
        .iter()
        .map(|n| Field::new(*n, item.clone(), false))
        .collect();
    Field::new(name, DataType::Struct(children), false)
}

fn schema(fields: Vec<Field>) -> Schema {
    Schema::new(fields)
}

fn flat(names: &[&str]) -> Vec<Field> {
    names.iter().map(|n| f64_field(n)).collect()
}

fn xyzw() -> RecognizeOptions {
    RecognizeOptions {
        quat_order: Some(QuatOrder::Xyzw),
        ..RecognizeOptions::default()
    }
}

fn pose(s: &Schema, o: &RecognizeOptions) -> Result<RoleColumns> {
    find_role(s, "f", Role::Pose, o)
}

#[test]
fn rerun_layout_is_a_pose_in_both_widths() {
    for item in [DataType::Float32, DataType::Float64] {
        let s = schema(vec![
            f64_field("time"),
            list("translation", 3, item.clone()),
            list("quaternion", 4, item.clone()),
        ]);
        let rc = pose(&s, &xyzw()).unwrap();
        let slot = |index, width, slot| Component::ListSlot { index, width, slot };
        assert_eq!(
            rc.components,
            [
                slot(1, 3, 0),
                slot(1, 3, 1),
                slot(1, 3, 2),
                slot(2, 4, 3),
                slot(2, 4, 0),
                slot(2, 4, 1),
                slot(2, 4, 2),
            ]
        );
        assert_eq!(rc.columns, [1, 2]);
        assert_eq!(rc.layout, Layout::FixedSizeList);
        // Without the quaternion's order: asked for, not guessed.
        let e = pose(&s, &RecognizeOptions::default()).unwrap_err();
        assert!(matches!(e, Error::QuatOrderRequired { .. }), "{e}");
    }
    // A list of 3 without a quaternion is not a translation (points, maybe).
    let s = schema(vec![list("p", 3, DataType::Float32)]);
    assert!(matches!(pose(&s, &xyzw()), Err(Error::NoRole { .. })));
    // The points column is never the translation.
    let s = schema(vec![
        list("p", 3, DataType::Float64),
        list("t", 3, DataType::Float64),
        list("q", 4, DataType::Float64),
    ]);
    let e = pose(&s, &xyzw()).unwrap_err();
    assert!(
        matches!(&e, Error::Ambiguous { option: "--translation", candidates, .. }
            if candidates == &["p", "t"]),
        "{e}"
    );
    assert!(e.to_string().contains("pose's translation"), "{e}");
    let o = RecognizeOptions {
        points: Some(ColumnChoice::One("p".into())),
        ..xyzw()
    };
    assert_eq!(pose(&s, &o).unwrap().columns, [1, 2]);
    let o = RecognizeOptions {
        translation: Some(ColumnChoice::One("p".into())),
        ..xyzw()
    };
    assert_eq!(pose(&s, &o).unwrap().columns, [0, 2]);
}

#[test]
fn struct_and_flat_named_translations() {
    let mut fields = vec![xyz("pos", DataType::Float64)];
    fields.extend(flat(&["qw", "qx", "qy", "qz"]));
    let s = schema(fields);
    let rc = pose(&s, &RecognizeOptions::default()).unwrap();
    assert_eq!(rc.layout, Layout::Struct);
    assert_eq!(rc.names[..3], ["pos.x", "pos.y", "pos.z"]);
    assert!(matches!(
        rc.components[0],
        Component::StructChild { index: 0, child: 0 }
    ));

    let s = schema(flat(&["a", "b", "c", "i", "j", "k", "r"]));
    let o = RecognizeOptions {
        translation: Some(ColumnChoice::Flat(vec!["a".into(), "b".into(), "c".into()])),
        quat: Some(ColumnChoice::Flat(vec![
            "i".into(),
            "j".into(),
            "k".into(),
            "r".into(),
        ])),
        ..xyzw()
    };
    let rc = pose(&s, &o).unwrap();
    assert_eq!(rc.names, ["a", "b", "c", "r", "i", "j", "k"]);
    assert_eq!(rc.layout, Layout::Flat);
    // Four flat names without an order are refused, naming them.
    let o2 = RecognizeOptions {
        quat_order: None,
        ..o.clone()
    };
    let e = pose(&s, &o2).unwrap_err();
    assert!(
        matches!(&e, Error::QuatOrderRequired { column, .. } if column == "i,j,k,r"),
        "{e}"
    );
    // One column for both parts is refused.
    let o3 = RecognizeOptions {
        translation: Some(ColumnChoice::Flat(vec!["a".into(), "b".into(), "i".into()])),
        ..o.clone()
    };
    let e = pose(&s, &o3).unwrap_err();
    assert!(matches!(e, Error::BadChoice { .. }), "{e}");
    // A name given twice is refused.
    let o4 = RecognizeOptions {
        points: Some(ColumnChoice::Flat(vec!["a".into(), "a".into(), "b".into()])),
        ..RecognizeOptions::default()
    };
    let e = find_role(&s, "f", Role::Points, &o4).unwrap_err();
    assert!(matches!(e, Error::BadChoice { .. }), "{e}");
    // Points under other names.
    let o5 = RecognizeOptions {
        points: Some(ColumnChoice::Flat(vec!["c".into(), "a".into(), "b".into()])),
        ..RecognizeOptions::default()
    };
    let rc = find_role(&s, "f", Role::Points, &o5).unwrap();
    assert_eq!(rc.columns, [0, 1, 2]);
    assert_eq!(rc.names, ["c", "a", "b"]);
    assert_eq!(rc.components[0], Component::Column { index: 2 });
}

#[test]
fn half_a_pose_is_an_error_and_no_translation_is_no_pose() {
    let s = schema(flat(&["tx", "ty", "tz"]));
    let e = pose(&s, &xyzw()).unwrap_err();
    assert!(matches!(e, Error::IncompletePose { .. }), "{e}");
    let m = e.to_string();
    assert!(
        m.contains("tx, ty, tz") && m.contains("no quaternion"),
        "{m}"
    );

    let s = schema(flat(&["tx", "ty", "qw", "qx", "qy", "qz"]));
    let e = pose(&s, &xyzw()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::IncompletePose { .. }), "{m}");
    assert!(m.contains("qw, qx, qy, qz") && m.contains("not tz"), "{m}");

    let s = schema(flat(&["tx", "ty", "tz", "qw", "qx", "qy"]));
    let e = pose(&s, &xyzw()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::IncompletePose { .. }), "{m}");
    assert!(m.contains("'qz'"), "{m}");

    let s = schema(flat(&["qw", "qx", "qy", "qz"]));
    assert!(matches!(pose(&s, &xyzw()), Err(Error::NoRole { .. })));
    // recognise reports half a pose as a problem.
    let s = schema(flat(&["tx", "ty", "tz", "x"]));
    let rec = recognise(&s, "f", &xyzw());
    assert!(rec.roles.is_empty());
    assert!(
        rec.problems
            .iter()
            .any(|p| matches!(p, Error::IncompletePose { .. }))
    );
}

#[test]
fn partial_flat_sets_never_fall_back() {
    // qw, qx, qy beside a list of 4: the missing qz, not the list.
    let mut fields = flat(&["qw", "qx", "qy"]);
    fields.push(list("q", 4, DataType::Float64));
    let e = find_role(&schema(fields), "f", Role::Quaternion, &xyzw()).unwrap_err();
    assert!(
        matches!(&e, Error::MissingColumn { column, .. } if column == "qz"),
        "{e}"
    );
    // x, y beside X, Y, Z.
    let e = find_role(
        &schema(flat(&["x", "y", "X", "Y", "Z"])),
        "f",
        Role::Points,
        &xyzw(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, Error::MissingColumn { column, .. } if column == "z"),
        "{e}"
    );
    assert!(e.to_string().contains("found x, y of x, y, z"), "{e}");
    // Partial r00..r22 beside a list of 9.
    let mut fields = flat(&["r00", "r01"]);
    fields.push(list("m", 9, DataType::Float64));
    let e = find_role(&schema(fields), "f", Role::Matrix, &xyzw()).unwrap_err();
    assert!(matches!(e, Error::MissingColumn { .. }), "{e}");
}

#[test]
fn lower_and_upper_case_points_are_ambiguous() {
    let s = schema(flat(&["x", "y", "z", "X", "Y", "Z"]));
    let e = find_role(&s, "f", Role::Points, &RecognizeOptions::default()).unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, Error::Ambiguous { .. }), "{m}");
    assert!(
        m.contains("'x, y, z'") && m.contains("'X, Y, Z'") && m.contains("--points"),
        "{m}"
    );
    let o = RecognizeOptions {
        points: Some(ColumnChoice::Flat(vec!["X".into(), "Y".into(), "Z".into()])),
        ..RecognizeOptions::default()
    };
    assert_eq!(
        find_role(&s, "f", Role::Points, &o).unwrap().columns,
        [3, 4, 5]
    );
    // A struct with both x and X children.
    let children: Fields = ["x", "X", "y", "z"]
        .iter()
        .map(|n| Field::new(*n, DataType::Float64, false))
        .collect();
    let s = schema(vec![Field::new("p", DataType::Struct(children), false)]);
    let e = find_role(&s, "f", Role::Points, &RecognizeOptions::default()).unwrap_err();
    assert!(matches!(e, Error::BadChoice { .. }), "{e}");
}

#[test]
fn missing_column_messages_list_the_file_and_the_flags() {
    let s = schema(vec![
        Field::new("id", DataType::Int64, false),
        f64_field("a"),
        list("l", 2, DataType::Float32),
    ]);
    let m = find_role(&s, "f.arrow", Role::Points, &RecognizeOptions::default())
        .unwrap_err()
        .to_string();
    for needle in [
        "f.arrow: no points columns: expected x, y, z",
        "id: Int64",
        "a: Float64",
        "l: FixedSizeList<Float32, 2>",
        "--points COL or --points A,B,C",
    ] {
        assert!(m.contains(needle), "{m:?} lacks {needle:?}");
    }
    let m = find_role(&s, "f", Role::Quaternion, &RecognizeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(m.contains("--quat") && m.contains("--quat-order"), "{m}");
    let m = find_role(&s, "f", Role::Matrix, &RecognizeOptions::default())
        .unwrap_err()
        .to_string();
    assert!(m.contains("--matrix"), "{m}");
    let m = pose(&schema(flat(&["tx", "ty", "tz"])), &xyzw())
        .unwrap_err()
        .to_string();
    assert!(m.contains("--translation") && m.contains("--quat"), "{m}");

    // A named weight column that is missing is named.
    let o = RecognizeOptions {
        weight_column: Some("w".into()),
        ..RecognizeOptions::default()
    };
    let e = find_role(&s, "f", Role::Weight, &o).unwrap_err();
    assert!(
        matches!(&e, Error::MissingColumn { column, .. } if column == "w"),
        "{e}"
    );
    assert!(e.to_string().contains("'w'") && e.to_string().contains("--weight"));
    // So is a group column.
    let e = find_group_column(&s, "f", "g").unwrap_err();
    assert!(
        matches!(&e, Error::MissingColumn { column, .. } if column == "g"),
        "{e}"
    );
    assert!(e.to_string().contains("--group") && e.to_string().contains("id: Int64"));

    // Wide files: the first 16 columns and how many more.
    let wide = schema((0..100).map(|i| f64_field(&format!("c{i}"))).collect());
    let d = describe_columns(&wide);
    assert!(d.contains("c15: Float64") && !d.contains("c16") && d.ends_with("(and 84 more)"));
    assert_eq!(describe_columns(&schema(vec![])), "the file has no columns");
}

fn tensor(meta: &str) -> Schema {
    let mut md = HashMap::new();
    md.insert(EXT_NAME.to_owned(), TENSOR.to_owned());
    md.insert(EXT_META.to_owned(), meta.to_owned());
    schema(vec![list("R", 9, DataType::Float64).with_metadata(md)])
}

#[test]
fn tensor_metadata_is_read_as_json() {
    let matrix = |meta: &str| {
        find_role(
            &tensor(meta),
            "f",
            Role::Matrix,
            &RecognizeOptions::default(),
        )
    };
    // "shape" elsewhere (a string, a nested key) does not fool the reader.
    for meta in [
        r#"{"dim_names": ["shape", "col"], "shape": [3, 3]}"#,
        r#"{"extra": {"shape": [9], "permutation": [7]}, "shape": [3, 3]}"#,
        r#"{"note": "\"shape\": [9]", "shape": [3, 3], "permutation": null}"#,
    ] {
        let rc = matrix(meta).unwrap_or_else(|e| panic!("{meta}: {e}"));
        assert_eq!(rc.layout, Layout::Tensor);
        assert_eq!(
            rc.components[1],
            Component::ListSlot {
                index: 0,
                width: 9,
                slot: 1
            }
        );
    }
    // A top-level permutation [1, 0] is column-major storage.
    let rc = matrix(r#"{"permutation": [1, 0], "shape": [3, 3]}"#).unwrap();
    assert_eq!(
        rc.components[1],
        Component::ListSlot {
            index: 0,
            width: 9,
            slot: 3
        }
    );
    for (meta, needle) in [
        (r#"{"shape": [3, 3"#, "not valid JSON"),
        ("", "not valid JSON"),
        ("[3, 3]", "not a JSON object"),
        (r#"{"dims": [3, 3]}"#, "without a shape"),
        (r#"{"shape": "3x3"}"#, "not an array of integers"),
        (r#"{"shape": [9]}"#, "is not a 3x3 matrix"),
        (r#"{"shape": [3, 3], "permutation": [0, 2]}"#, "permutation"),
    ] {
        let e = matrix(meta).unwrap_err();
        assert!(matches!(e, Error::BadTensor { .. }), "{meta}: {e}");
        assert!(e.to_string().contains(needle), "{meta}: {e}");
        assert!(e.to_string().contains("'R'"), "{meta}: {e}");
    }
}
