//! GeoParquet: the `geo` key of a schema's metadata (GeoParquet 1.0/1.1), kept true after the
//! points moved (`CONVENTIONS.md`, "Files").
//!
//! - [`refresh_geo`]: for a command that moved the points (`transform`, `deskew`), the plan
//!   that keeps each geometry column true: a native `point` column that IS the points column
//!   stays; a WKB column of points (PDAL's `geoparquet=true`, beside `X, Y, Z`) is rewritten
//!   row by row from the moved points ([`GeoPlan::apply`]); any other geometry column, and a
//!   bbox `covering` column, is dropped with a warning. The stale `bbox` entries are removed
//!   from the metadata.
//! - The Parquet writer recomputes the `bbox` of every point geometry column (native `point` or
//!   WKB points) from the values it writes, and writes `geo` once, at the end of the file.

use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BinaryArray, FixedSizeListArray, Float32Array, Float64Array, LargeBinaryArray,
    RecordBatch, RecordBatchOptions, StructArray,
};
use arrow_schema::{DataType, Schema, SchemaRef};
use serde_json::{Map, Value};

use crate::Result;
use crate::error::Error;

/// The schema-metadata (and Parquet key-value metadata) key of GeoParquet.
pub const GEO_KEY: &str = "geo";

/// A WKB point: its header kept as it came, its coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
struct WkbPoint {
    little: bool,
    /// Bytes before the coordinates (byte order, type, an EWKB SRID).
    header: usize,
    has_z: bool,
    has_m: bool,
    coords: [f64; 4],
}

impl WkbPoint {
    fn dims(&self) -> usize {
        2 + usize::from(self.has_z) + usize::from(self.has_m)
    }
}

fn u32_at(b: &[u8], at: usize, little: bool) -> Option<u32> {
    let bytes: [u8; 4] = b.get(at..at + 4)?.try_into().ok()?;
    Some(if little {
        u32::from_le_bytes(bytes)
    } else {
        u32::from_be_bytes(bytes)
    })
}

fn f64_at(b: &[u8], at: usize, little: bool) -> Option<f64> {
    let bytes: [u8; 8] = b.get(at..at + 8)?.try_into().ok()?;
    Some(if little {
        f64::from_le_bytes(bytes)
    } else {
        f64::from_be_bytes(bytes)
    })
}

/// Parse `b` as exactly one WKB point (ISO WKB: types 1, 1001, 2001, 3001; EWKB: 1 with the
/// Z/M/SRID flags); `None` for anything else (another geometry, a malformed value).
fn wkb_point(b: &[u8]) -> Option<WkbPoint> {
    let little = match *b.first()? {
        0 => false,
        1 => true,
        _ => return None,
    };
    let code = u32_at(b, 1, little)?;
    let (mut has_z, mut has_m) = (code & 0x8000_0000 != 0, code & 0x4000_0000 != 0);
    let srid = code & 0x2000_0000 != 0;
    let base = code & 0x0FFF_FFFF;
    match base {
        1 => {}
        1001 => has_z = true,
        2001 => has_m = true,
        3001 => (has_z, has_m) = (true, true),
        _ => return None,
    }
    if base != 1 && (code & 0xF000_0000) != 0 {
        return None;
    }
    let header = if srid { 9 } else { 5 };
    let mut p = WkbPoint {
        little,
        header,
        has_z,
        has_m,
        coords: [0.0; 4],
    };
    if b.len() != header + 8 * p.dims() {
        return None;
    }
    for k in 0..p.dims() {
        p.coords[k] = f64_at(b, header + 8 * k, little)?;
    }
    Some(p)
}

/// The WKB point `old` with x, y (and z when it has one) replaced by `xyz`; M and the header
/// are kept.
fn rewrite_wkb(old: &[u8], p: &WkbPoint, xyz: [f64; 3], out: &mut Vec<u8>) {
    out.extend_from_slice(&old[..p.header]);
    let mut coords = p.coords;
    coords[0] = xyz[0];
    coords[1] = xyz[1];
    if p.has_z {
        coords[2] = xyz[2];
    }
    for c in &coords[..p.dims()] {
        if p.little {
            out.extend_from_slice(&c.to_le_bytes());
        } else {
            out.extend_from_slice(&c.to_be_bytes());
        }
    }
}

/// The `geo` JSON object of a schema, when it has one that parses as an object with
/// `columns`.
fn geo_object(schema: &Schema) -> Option<Map<String, Value>> {
    let text = schema.metadata().get(GEO_KEY)?;
    match serde_json::from_str::<Value>(text).ok()? {
        Value::Object(m) if m.get("columns").is_some_and(Value::is_object) => Some(m),
        _ => None,
    }
}

fn encoding(entry: &Value) -> String {
    entry
        .get("encoding")
        .and_then(Value::as_str)
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// How a geometry column's coordinates are read.
#[derive(Clone, Debug)]
enum Coords {
    /// Native `point`: a struct with float children x, y (and z): their child positions.
    Native {
        x: usize,
        y: usize,
        z: Option<usize>,
    },
    /// WKB in a Binary or LargeBinary column.
    Wkb,
}

fn float_child(t: &DataType) -> bool {
    matches!(t, DataType::Float32 | DataType::Float64)
}

/// How the column `field` of a geometry `entry` is read, when it holds points rigid reads.
fn coords_of(entry: &Value, t: &DataType) -> Option<Coords> {
    match (encoding(entry).as_str(), t) {
        ("wkb", DataType::Binary | DataType::LargeBinary) => Some(Coords::Wkb),
        ("point", DataType::Struct(children)) => {
            let find = |n: &str| {
                children
                    .iter()
                    .position(|c| c.name() == n && float_child(c.data_type()))
            };
            Some(Coords::Native {
                x: find("x")?,
                y: find("y")?,
                z: find("z"),
            })
        }
        _ => None,
    }
}

fn float_values(a: &ArrayRef) -> Option<Vec<f64>> {
    if let Some(v) = a.as_any().downcast_ref::<Float64Array>() {
        return Some(v.values().to_vec());
    }
    a.as_any()
        .downcast_ref::<Float32Array>()
        .map(|v| v.values().iter().map(|&x| f64::from(x)).collect())
}

/// The bounds of one geometry column, accumulated over the batches written.
#[derive(Clone, Debug)]
struct Bounds {
    name: String,
    index: usize,
    coords: Coords,
    min: [f64; 3],
    max: [f64; 3],
    /// Any point with a z seen / any point seen.
    z: bool,
    seen: bool,
    /// A value that is not a point (or malformed): no bbox can be given.
    unknown: bool,
}

impl Bounds {
    fn add(&mut self, p: [f64; 3], has_z: bool) {
        let dims = if has_z { 3 } else { 2 };
        if p[..dims].iter().any(|c| c.is_nan()) {
            // An empty point (GeoParquet writes it as NaN coordinates) has no extent.
            return;
        }
        for (k, &c) in p.iter().enumerate().take(dims) {
            self.min[k] = self.min[k].min(c);
            self.max[k] = self.max[k].max(c);
        }
        self.z |= has_z;
        self.seen = true;
    }

    fn update(&mut self, batch: &RecordBatch) {
        if self.unknown {
            return;
        }
        let col = batch.column(self.index);
        match &self.coords {
            Coords::Wkb => {
                let each = |b: &[u8], s: &mut Self| match wkb_point(b) {
                    Some(p) => s.add([p.coords[0], p.coords[1], p.coords[2]], p.has_z),
                    None => s.unknown = true,
                };
                if let Some(a) = col.as_any().downcast_ref::<BinaryArray>() {
                    a.iter().flatten().for_each(|b| each(b, self));
                } else if let Some(a) = col.as_any().downcast_ref::<LargeBinaryArray>() {
                    a.iter().flatten().for_each(|b| each(b, self));
                } else {
                    self.unknown = true;
                }
            }
            &Coords::Native { x, y, z } => {
                let Some(s) = col.as_any().downcast_ref::<StructArray>() else {
                    self.unknown = true;
                    return;
                };
                let (Some(xs), Some(ys)) = (float_values(s.column(x)), float_values(s.column(y)))
                else {
                    self.unknown = true;
                    return;
                };
                let zs = z.and_then(|z| float_values(s.column(z)));
                for r in 0..s.len() {
                    if s.is_null(r) {
                        continue;
                    }
                    let zr = zs.as_ref().map_or(0.0, |v| v[r]);
                    self.add([xs[r], ys[r], zr], zs.is_some());
                }
            }
        }
    }

    fn bbox(&self) -> Value {
        let v: Vec<f64> = if self.z {
            vec![
                self.min[0],
                self.min[1],
                self.min[2],
                self.max[0],
                self.max[1],
                self.max[2],
            ]
        } else {
            vec![self.min[0], self.min[1], self.max[0], self.max[1]]
        };
        Value::from(v)
    }
}

/// The `geo` metadata of a Parquet output, its bounding boxes recomputed from the values
/// written: every geometry column of points (native `point` or WKB points) gets the `bbox` of
/// what was written (none when it has no non-empty point); an entry whose column is not in
/// the output is removed, and the whole key when its primary column is; other entries pass as
/// they came.
#[derive(Clone, Debug)]
pub(crate) struct GeoBounds {
    geo: Map<String, Value>,
    columns: Vec<Bounds>,
}

impl GeoBounds {
    /// The bounds to track for `schema`, when its metadata has a `geo` object.
    pub(crate) fn from_schema(schema: &Schema) -> Option<Self> {
        let mut geo = geo_object(schema)?;
        let mut columns = Vec::new();
        if let Some(Value::Object(cols)) = geo.get_mut("columns") {
            cols.retain(|name, _| schema.index_of(name).is_ok());
            for (name, entry) in cols.iter() {
                let Ok(index) = schema.index_of(name) else {
                    continue;
                };
                if let Some(coords) = coords_of(entry, schema.field(index).data_type()) {
                    columns.push(Bounds {
                        name: name.clone(),
                        index,
                        coords,
                        min: [f64::INFINITY; 3],
                        max: [f64::NEG_INFINITY; 3],
                        z: false,
                        seen: false,
                        unknown: false,
                    });
                }
            }
        }
        Some(Self { geo, columns })
    }

    /// Take in one batch written.
    pub(crate) fn update(&mut self, batch: &RecordBatch) {
        for c in &mut self.columns {
            c.update(batch);
        }
    }

    /// The `geo` JSON to write, or `None` when the key is to be dropped (its primary column is
    /// not in the output, or no geometry column is left).
    pub(crate) fn finish(mut self) -> Option<String> {
        let primary = self
            .geo
            .get("primary_column")
            .and_then(Value::as_str)
            .map(str::to_owned);
        let Some(Value::Object(cols)) = self.geo.get_mut("columns") else {
            return None;
        };
        if cols.is_empty() || primary.is_some_and(|p| !cols.contains_key(&p)) {
            return None;
        }
        for b in &self.columns {
            let Some(Value::Object(entry)) = cols.get_mut(&b.name) else {
                continue;
            };
            if b.unknown {
                continue;
            }
            if b.seen {
                entry.insert("bbox".to_owned(), b.bbox());
            } else {
                entry.remove("bbox");
            }
        }
        serde_json::to_string(&Value::Object(self.geo)).ok()
    }
}

/// Where the moved points are in a batch: three flat float columns, or one
/// `FixedSizeList<float, 3>` or `Struct{x, y, z}` column.
#[derive(Clone, Debug)]
enum PointCols {
    Flat([usize; 3]),
    One(usize),
}

/// What [`refresh_geo`] decided for an output: the schema to write, the columns to drop, the
/// WKB point columns to rewrite from the moved points, and a warning for the user.
#[derive(Clone, Debug)]
pub struct GeoPlan {
    schema: SchemaRef,
    /// Positions (in the schema given to [`refresh_geo`]) of the columns kept, in order.
    keep: Vec<usize>,
    /// The schema given to [`refresh_geo`].
    input: SchemaRef,
    /// Positions (in [`GeoPlan::schema`]) of the WKB point columns to rewrite.
    rewrite: Vec<usize>,
    /// The points (positions in [`GeoPlan::schema`]).
    points: Option<PointCols>,
    warning: Option<String>,
}

impl GeoPlan {
    /// The schema of the batches [`GeoPlan::apply`] returns (what the writer is created with).
    #[must_use]
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// A message for the user (stderr) when geometry columns are dropped, else `None`.
    #[must_use]
    pub fn warning(&self) -> Option<&str> {
        self.warning.as_deref()
    }

    /// Whether [`GeoPlan::apply`] returns batches unchanged.
    #[must_use]
    pub fn is_identity(&self) -> bool {
        self.same_columns() && self.schema == self.input
    }

    fn same_columns(&self) -> bool {
        self.rewrite.is_empty() && self.keep.len() == self.input.fields().len()
    }

    /// One output batch (of the schema given to [`refresh_geo`], its points already moved)
    /// as the plan writes it: the dropped columns removed, each WKB point rewritten from its
    /// row's moved x, y (and z when the WKB has one; null rows stay null).
    ///
    /// # Errors
    /// [`Error::Malformed`] for a WKB value that is not a point (a file whose `geo` says
    /// points), [`Error::Shape`] for a batch of another schema.
    pub fn apply(&self, batch: &RecordBatch, file: &str, first_row: u64) -> Result<RecordBatch> {
        if self.is_identity() {
            return Ok(batch.clone());
        }
        if self.same_columns() {
            // Only the metadata changed.
            return RecordBatch::try_new_with_options(
                self.schema.clone(),
                batch.columns().to_vec(),
                &RecordBatchOptions::new().with_row_count(Some(batch.num_rows())),
            )
            .map_err(|e| Error::Shape {
                reason: format!("{file}: {e}"),
            });
        }
        let mut columns: Vec<ArrayRef> = Vec::with_capacity(self.keep.len());
        for &k in &self.keep {
            if k >= batch.num_columns() {
                return Err(Error::Shape {
                    reason: format!("{file}: a batch of {} columns", batch.num_columns()),
                });
            }
            columns.push(batch.column(k).clone());
        }
        if !self.rewrite.is_empty() {
            let xyz = self.read_points(&columns, file)?;
            for &c in &self.rewrite {
                let name = self.schema.field(c).name();
                columns[c] = rewrite_column(&columns[c], &xyz, file, name, first_row)?;
            }
        }
        RecordBatch::try_new_with_options(
            self.schema.clone(),
            columns,
            &RecordBatchOptions::new().with_row_count(Some(batch.num_rows())),
        )
        .map_err(|e| Error::Shape {
            reason: format!("{file}: {e}"),
        })
    }

    fn read_points(&self, columns: &[ArrayRef], file: &str) -> Result<[Vec<f64>; 3]> {
        let bad = || Error::Shape {
            reason: format!("{file}: the points columns are not float columns"),
        };
        match &self.points {
            Some(PointCols::Flat(p)) => Ok([
                float_values(&columns[p[0]]).ok_or_else(bad)?,
                float_values(&columns[p[1]]).ok_or_else(bad)?,
                float_values(&columns[p[2]]).ok_or_else(bad)?,
            ]),
            Some(PointCols::One(i)) => {
                let a = &columns[*i];
                if let Some(l) = a.as_any().downcast_ref::<FixedSizeListArray>() {
                    let v = float_values(l.values()).ok_or_else(bad)?;
                    let n = l.len();
                    let off = l.offset();
                    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
                    for r in 0..n {
                        for (k, o) in out.iter_mut().enumerate() {
                            o[r] = v.get((off + r) * 3 + k).copied().ok_or_else(bad)?;
                        }
                    }
                    Ok(out)
                } else if let Some(s) = a.as_any().downcast_ref::<StructArray>() {
                    let child = |names: [&str; 2]| {
                        names
                            .iter()
                            .find_map(|n| s.column_by_name(n))
                            .and_then(float_values)
                            .ok_or_else(bad)
                    };
                    Ok([child(["x", "X"])?, child(["y", "Y"])?, child(["z", "Z"])?])
                } else {
                    Err(bad())
                }
            }
            None => Err(bad()),
        }
    }
}

/// The WKB column `a` with every point rewritten from `xyz` (row by row).
fn rewrite_column(
    a: &ArrayRef,
    xyz: &[Vec<f64>; 3],
    file: &str,
    column: &str,
    first_row: u64,
) -> Result<ArrayRef> {
    let not_point = |r: usize| Error::Malformed {
        file: file.to_owned(),
        reason: format!(
            "column '{column}', row {}: not a WKB point, though the file's GeoParquet metadata \
             lists only points; the geometry cannot follow the moved points",
            first_row + r as u64
        ),
    };
    let mut buf = Vec::new();
    macro_rules! rewrite {
        ($arr:expr, $ty:ty) => {{
            let mut out: Vec<Option<Vec<u8>>> = Vec::with_capacity($arr.len());
            for (r, v) in $arr.iter().enumerate() {
                out.push(match v {
                    None => None,
                    Some(b) => {
                        let p = wkb_point(b).ok_or_else(|| not_point(r))?;
                        buf.clear();
                        rewrite_wkb(b, &p, [xyz[0][r], xyz[1][r], xyz[2][r]], &mut buf);
                        Some(buf.clone())
                    }
                });
            }
            Ok(Arc::new(<$ty>::from_iter(out)) as ArrayRef)
        }};
    }
    if let Some(b) = a.as_any().downcast_ref::<BinaryArray>() {
        rewrite!(b, BinaryArray)
    } else if let Some(b) = a.as_any().downcast_ref::<LargeBinaryArray>() {
        rewrite!(b, LargeBinaryArray)
    } else {
        Err(Error::Shape {
            reason: format!("{file}: column '{column}' is not a binary column"),
        })
    }
}

/// The geometry types GeoParquet names for points (an empty list means "not stated").
fn only_points(entry: &Value) -> bool {
    match entry.get("geometry_types") {
        None => true,
        Some(Value::Array(types)) => types.iter().all(|t| {
            matches!(
                t.as_str(),
                Some("Point" | "Point Z" | "Point M" | "Point ZM")
            )
        }),
        Some(_) => false,
    }
}

/// The plan that keeps the GeoParquet metadata and geometry of `schema` true after a command
/// moved the points in the columns `points` (positions in `schema`: three flat float columns
/// x, y, z, or one `FixedSizeList<float, 3>` / `Struct{x, y, z}` column). For each geometry
/// column of the `geo` metadata:
/// - the points column itself (native `point` encoding): kept; the Parquet writer recomputes
///   its `bbox`;
/// - a WKB column whose `geometry_types` are points (or not stated): kept, each row's point
///   rewritten from the moved x, y (and z for a 3D point) by [`GeoPlan::apply`];
/// - anything else (other geometry, another encoding): dropped, with a warning.
///
/// A `covering` bbox column is dropped too (its per-row boxes are stale). Every `bbox` is
/// removed from the metadata (the Parquet writer writes the recomputed one); the `geo` key is
/// removed when its primary column is dropped. Without a `geo` key the plan changes nothing; a
/// `geo` key that does not parse (not a JSON object with `columns`) is dropped, with a warning.
#[must_use]
pub fn refresh_geo(schema: &Schema, points: &[usize]) -> GeoPlan {
    let identity = || GeoPlan {
        schema: Arc::new(schema.clone()),
        keep: (0..schema.fields().len()).collect(),
        input: Arc::new(schema.clone()),
        rewrite: Vec::new(),
        points: None,
        warning: None,
    };
    let Some(mut geo) = geo_object(schema) else {
        if !schema.metadata().contains_key(GEO_KEY) {
            return identity();
        }
        // A `geo` that does not parse says nothing rigid can keep true: dropped, never left
        // stale beside the moved points.
        let mut metadata = schema.metadata().clone();
        metadata.remove(GEO_KEY);
        return GeoPlan {
            schema: Arc::new(Schema::new_with_metadata(schema.fields().clone(), metadata)),
            warning: Some(
                "dropped the 'geo' metadata: it is not GeoParquet metadata rigid can \
                 read (a JSON object with 'columns'), so it could not follow the moved points"
                    .to_owned(),
            ),
            ..identity()
        };
    };
    let point_name = match points {
        [one] => schema.fields().get(*one).map(|f| f.name().clone()),
        _ => None,
    };
    let mut drop: Vec<usize> = Vec::new();
    let mut rewrite_names: Vec<String> = Vec::new();
    let mut dropped: Vec<String> = Vec::new();
    let Some(Value::Object(cols)) = geo.get_mut("columns") else {
        return identity();
    };
    let names: Vec<String> = cols.keys().cloned().collect();
    for name in names {
        let Ok(index) = schema.index_of(&name) else {
            cols.remove(&name);
            continue;
        };
        let entry = cols.get_mut(&name).expect("listed");
        let t = schema.field(index).data_type();
        let keep = if point_name.as_deref() == Some(name.as_str()) {
            matches!(coords_of(entry, t), Some(Coords::Native { .. }))
        } else if matches!(coords_of(entry, t), Some(Coords::Wkb))
            && only_points(entry)
            && matches!(points.len(), 1 | 3)
        {
            rewrite_names.push(name.clone());
            true
        } else {
            false
        };
        if let Value::Object(e) = entry {
            e.remove("bbox");
            if let Some(cover) = e.remove("covering") {
                // The per-row boxes of a covering column would be stale: drop the column.
                if let Some(c) = cover
                    .pointer("/bbox/xmin/0")
                    .and_then(Value::as_str)
                    .and_then(|c| schema.index_of(c).ok())
                    && !drop.contains(&c)
                    && !points.contains(&c)
                {
                    drop.push(c);
                    dropped.push(format!("'{}' (its bbox covering)", schema.field(c).name()));
                }
            }
        }
        if !keep {
            cols.remove(&name);
            if !points.contains(&index) && !drop.contains(&index) {
                drop.push(index);
                dropped.push(format!("'{name}'"));
            }
        }
    }
    let primary = geo
        .get("primary_column")
        .and_then(Value::as_str)
        .map(str::to_owned);
    let cols_left = geo
        .get("columns")
        .and_then(Value::as_object)
        .map_or(0, Map::len);
    let keep_geo = cols_left > 0
        && primary.is_none_or(|p| {
            geo.get("columns")
                .and_then(Value::as_object)
                .is_some_and(|c| c.contains_key(&p))
        });
    let keep: Vec<usize> = (0..schema.fields().len())
        .filter(|i| !drop.contains(i))
        .collect();
    let new_pos = |old: usize| keep.iter().position(|&k| k == old);
    let fields: Vec<_> = keep.iter().map(|&k| schema.field(k).clone()).collect();
    let mut metadata = schema.metadata().clone();
    if keep_geo {
        metadata.insert(
            GEO_KEY.to_owned(),
            serde_json::to_string(&Value::Object(geo)).unwrap_or_default(),
        );
    } else {
        metadata.remove(GEO_KEY);
    }
    let out = Arc::new(Schema::new_with_metadata(fields, metadata));
    let rewrite: Vec<usize> = rewrite_names
        .iter()
        .filter_map(|n| out.index_of(n).ok())
        .collect();
    let point_cols = match points {
        [a, b, c] => match (new_pos(*a), new_pos(*b), new_pos(*c)) {
            (Some(a), Some(b), Some(c)) => Some(PointCols::Flat([a, b, c])),
            _ => None,
        },
        [one] => new_pos(*one).map(PointCols::One),
        _ => None,
    };
    let warning = (!dropped.is_empty()).then(|| {
        format!(
            "dropped the geometry column{} {} of the GeoParquet metadata: {} not \
             follow the moved points{}",
            if dropped.len() == 1 { "" } else { "s" },
            dropped.join(", "),
            if dropped.len() == 1 {
                "it would"
            } else {
                "they would"
            },
            if keep_geo {
                ""
            } else {
                " (the 'geo' metadata is dropped too)"
            }
        )
    });
    GeoPlan {
        schema: out,
        keep,
        input: Arc::new(schema.clone()),
        rewrite,
        points: point_cols,
        warning,
    }
}
