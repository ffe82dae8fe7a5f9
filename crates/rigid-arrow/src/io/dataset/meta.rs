//! The schema metadata of each file of a dataset OUT: its own input file's (the LAS header and
//! CRS, the GeoParquet `geo` key, …), with the command's changes to the first file's metadata
//! carried over where they apply, or a refusal naming both files where they cannot be.

use arrow_schema::Metadata;
use serde_json::Value;

use crate::Result;
use crate::error::Error;
use crate::geo::GEO_KEY;

/// The `geo` JSON without the `bbox` of any column: what the Parquet writer does not recompute.
fn geo_without_bbox(text: &str) -> Option<Value> {
    let mut v: Value = serde_json::from_str(text).ok()?;
    if let Some(Value::Object(cols)) = v.get_mut("columns") {
        for entry in cols.values_mut() {
            if let Value::Object(e) = entry {
                e.remove("bbox");
            }
        }
    }
    Some(v)
}

/// `out0` (the `geo` the command wrote for the first file) with each column's `bbox` taken
/// from `ink` (the part's own input `geo`) where `out0` kept one, and removed where the part
/// has none: never the first file's boxes on another file's points.
fn geo_with_part_bboxes(out0: &str, ink: &str) -> Option<String> {
    let mut out: Value = serde_json::from_str(out0).ok()?;
    let part: Value = serde_json::from_str(ink).ok()?;
    if let Some(Value::Object(cols)) = out.get_mut("columns") {
        for (name, entry) in cols.iter_mut() {
            if let Value::Object(e) = entry
                && e.contains_key("bbox")
            {
                match part.pointer(&format!("/columns/{}/bbox", escape_pointer(name))) {
                    Some(b) => {
                        e.insert("bbox".to_owned(), b.clone());
                    }
                    None => {
                        e.remove("bbox");
                    }
                }
            }
        }
    }
    serde_json::to_string(&out).ok()
}

/// A JSON pointer token for `s` (RFC 6901).
fn escape_pointer(s: &str) -> String {
    s.replace('~', "~0").replace('/', "~1")
}

/// The metadata of the output file of dataset part `file`: `out0` is the metadata the command
/// gave the output of the first part (`first`, whose input metadata is `in0`); `ink` is the
/// input metadata of `file`. For each key:
/// - the same in both inputs (or absent from both): as the command wrote it for `first`;
/// - `geo` (which a command that moves points refreshes, [`crate::refresh_geo`]): the command's
///   value for `first` when the two inputs' `geo` differ only in their bounding boxes, with
///   the part's own boxes where the command kept boxes (the Parquet writer recomputes them
///   anyway); any other difference is refused;
/// - any other key left unchanged by the command for `first`: the part's own value (absent if
///   it has none);
/// - otherwise the command's change cannot be known to apply to the part: an error naming both
///   files.
///
/// # Errors
/// [`Error::Malformed`] naming `file` and `first`.
pub(crate) fn part_metadata(
    out0: &Metadata,
    in0: &Metadata,
    ink: &Metadata,
    first: &str,
    file: &str,
) -> Result<Metadata> {
    let mut keys: Vec<&String> = out0.keys().chain(in0.keys()).chain(ink.keys()).collect();
    keys.sort();
    keys.dedup();
    let mut out = Metadata::new();
    for key in keys {
        let (a0, o0, ak) = (in0.get(key), out0.get(key), ink.get(key));
        let value = if a0 == ak {
            o0.cloned()
        } else if key == GEO_KEY {
            // The command may have refreshed the first file's `geo` for moved points
            // ([`crate::refresh_geo`]), even where that left it as it was: the part's `geo`
            // must be the first's up to the bounding boxes for the same plan to hold.
            let same_up_to_boxes = matches!(
                (a0.and_then(|a| geo_without_bbox(a)), ak.and_then(|a| geo_without_bbox(a))),
                (Some(n0), Some(nk)) if n0 == nk
            );
            match (same_up_to_boxes, o0, ak) {
                (true, Some(o0), Some(ak)) => {
                    Some(geo_with_part_bboxes(o0, ak).ok_or_else(|| differs(key, first, file))?)
                }
                (true, None, _) => None,
                _ => return Err(differs(key, first, file)),
            }
        } else if o0 == a0 {
            ak.cloned()
        } else {
            return Err(differs(key, first, file));
        };
        if let Some(v) = value {
            out.insert(key.clone(), v);
        }
    }
    Ok(out)
}

fn differs(key: &str, first: &str, file: &str) -> Error {
    Error::Malformed {
        file: file.to_owned(),
        reason: format!(
            "its schema metadata '{key}' differs from that of {first} (the dataset's first \
             file) in a way the command's rewrite of that key is not known to hold for, so \
             its output cannot be written faithfully; process the files one by one \
             (CONVENTIONS.md, \"Files\")"
        ),
    }
}

/// The error for a part whose column `name` carries other field metadata than in `first`.
pub(crate) fn field_differs(name: &str, first: &str, file: &str) -> Error {
    Error::Malformed {
        file: file.to_owned(),
        reason: format!(
            "the metadata of its column '{name}' differs from that of {first} (the dataset's \
             first file), which the output's column carries, so its output cannot be written \
             faithfully; process the files one by one (CONVENTIONS.md, \"Files\")"
        ),
    }
}
