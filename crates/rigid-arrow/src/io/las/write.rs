//! LAS/LAZ output: the plan of where each column goes (from the carried header, else from the
//! columns), then the records encoded batch by batch and written through the `las` crate
//! (LAZ compressed in parallel by `laz`), into an [`OutputFile`].

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;

use ::las::{Builder, Header, PointDataBuilder, Version, Vlr, Writer as LasWriter, WriterOptions};
use arrow_array::RecordBatch;
use arrow_schema::{DataType, Schema};

use super::abandon::{Abandon, SinkFile};
use super::encode::{coordinates, encode, first_null, grid};
use super::layout::{
    Col, DESCRIPTOR_LEN, Kind, Prim, base_columns, base_len, descriptor, parse_extra_bytes,
};
use super::meta::{Carried, HEADER_KEY, is_copc, is_extra_bytes, is_laszip};
use crate::Result;
use crate::error::Error;
use crate::io::sink::cannot_hold;
use crate::io::{BatchSink, OutputFile};

/// Scale of X, Y, Z in a header built from the columns (millimetres for metres).
pub(super) const DEFAULT_SCALE: f64 = 0.001;

/// Where the columns go and what the header says, before any point is seen.
struct Plan {
    /// The non-coordinate fields written, each with its column's position in the schema.
    fields: Vec<(usize, Col)>,
    /// Positions of the X, Y, Z columns.
    coords: [usize; 3],
    format: u8,
    version: (u8, u8),
    record_len: usize,
    scale: [f64; 3],
    /// The carried offset (kept when the first batch fits it).
    offset: Option<[f64; 3]>,
    carried: Option<Carried>,
    /// The VLRs to write (the Extra Bytes VLR made anew; no LASzip or COPC records).
    vlrs: Vec<Vlr>,
    evlrs: Vec<Vlr>,
}

fn find(schema: &Schema, name: &str) -> Option<usize> {
    schema.fields().iter().position(|f| f.name() == name)
}

/// The smallest point format holding the columns `has` names.
fn format_for(has: &dyn Fn(&str) -> bool, float_angle: bool) -> u8 {
    let time = has("GpsTime");
    let color = has("Red") || has("Green") || has("Blue");
    let nir = has("Infrared");
    let wave = has("WavePacketDescriptorIndex")
        || has("WaveformDataOffset")
        || has("WaveformPacketSize")
        || has("ReturnPointWaveformLocation")
        || has("WaveformXt")
        || has("WaveformYt")
        || has("WaveformZt");
    let extended = nir || has("Overlap") || has("ScanChannel") || float_angle;
    if extended {
        match (color || nir, wave) {
            (false, false) => 6,
            (true, false) if !nir => 7,
            (true, false) => 8,
            (false, true) => 9,
            (true, true) => 10,
        }
    } else {
        match (time, color, wave) {
            (false, false, false) => 0,
            (true, false, false) => 1,
            (false, true, false) => 2,
            (true, true, false) => 3,
            (_, false, true) => 4,
            (_, true, true) => 5,
        }
    }
}

impl Plan {
    fn new(out: &str, schema: &Schema) -> Result<Self> {
        let carried = match schema.metadata().get(HEADER_KEY) {
            Some(text) => Some(Carried::from_json(text).map_err(|r| {
                cannot_hold(
                    out,
                    format!("the schema's {HEADER_KEY} metadata is not a LAS header: {r}"),
                )
            })?),
            None => None,
        };
        let coords = match (find(schema, "X"), find(schema, "Y"), find(schema, "Z")) {
            (Some(x), Some(y), Some(z)) => [x, y, z],
            _ => match (find(schema, "x"), find(schema, "y"), find(schema, "z")) {
                (Some(x), Some(y), Some(z)) => [x, y, z],
                _ => {
                    return Err(cannot_hold(
                        out,
                        "LAS output needs the coordinate columns X, Y, Z (or x, y, z) \
                         (CONVENTIONS.md, \"Files\")",
                    ));
                }
            },
        };
        for &c in &coords {
            let f = schema.field(c);
            if !matches!(f.data_type(), DataType::Float64 | DataType::Float32) {
                return Err(cannot_hold(
                    out,
                    format!(
                        "coordinate column '{}' has type {}; LAS output takes Float64 or Float32",
                        f.name(),
                        f.data_type()
                    ),
                ));
            }
        }
        let has = |n: &str| find(schema, n).is_some();
        let (format, version, scale, offset, mut extra, vlrs, evlrs) = match &carried {
            Some(c) => {
                let base = base_len(c.point_format);
                let extra_len = usize::from(c.record_len).saturating_sub(base);
                let dims = match c.vlrs.iter().find(|v| is_extra_bytes(v)) {
                    Some(v) => parse_extra_bytes(&v.data, base, extra_len)
                        .map_err(|r| cannot_hold(out, format!("the carried LAS header: {r}")))?,
                    None => Vec::new(),
                };
                let keep = |v: &&Vlr| !is_laszip(v) && !is_copc(v) && !is_extra_bytes(v);
                (
                    c.point_format,
                    c.version,
                    c.scale,
                    Some(c.offset),
                    dims,
                    c.vlrs.iter().filter(keep).cloned().collect(),
                    c.evlrs.iter().filter(keep).cloned().collect(),
                )
            }
            None => {
                let float_angle = find(schema, "ScanAngleRank").is_some_and(|i| {
                    matches!(
                        schema.field(i).data_type(),
                        DataType::Float32 | DataType::Float64
                    )
                });
                let f = format_for(&has, float_angle);
                let v = if f >= 6 { (1, 4) } else { (1, 2) };
                (
                    f,
                    v,
                    [DEFAULT_SCALE; 3],
                    None,
                    Vec::new(),
                    Vec::new(),
                    Vec::new(),
                )
            }
        };
        // Carried extra bytes whose column is gone are not written.
        extra.retain(|d| has(&d.col.name));
        let base_cols = base_columns(format);
        let mut fields = Vec::new();
        let mut placed = vec![false; schema.fields().len()];
        for &c in &coords {
            placed[c] = true;
        }
        for col in base_cols
            .into_iter()
            .filter(|c| !matches!(c.kind, Kind::Coord(_)))
        {
            if let Some(i) = find(schema, &col.name) {
                placed[i] = true;
                fields.push((i, col));
            }
        }
        // Lay the extra bytes out anew after the base record: carried ones first, then every
        // other column of a type the Extra Bytes VLR describes.
        let mut offset_in_record = base_len(format);
        let mut descriptors = Vec::new();
        for d in extra {
            let i = find(schema, &d.col.name).expect("retained");
            if placed[i] {
                continue;
            }
            placed[i] = true;
            let kind = match d.col.kind {
                Kind::Num { prim, .. } => Kind::Num {
                    offset: offset_in_record,
                    prim,
                },
                Kind::Bytes { len, .. } => Kind::Bytes {
                    offset: offset_in_record,
                    len,
                },
                k => k,
            };
            offset_in_record += d.size;
            descriptors.extend_from_slice(&d.descriptor);
            fields.push((
                i,
                Col {
                    name: d.col.name,
                    kind,
                },
            ));
        }
        for (i, f) in schema.fields().iter().enumerate() {
            if placed[i] {
                continue;
            }
            let name = f.name();
            if name.is_empty() || name.len() > 32 || name.as_bytes().contains(&0) {
                return Err(cannot_hold(
                    out,
                    format!(
                        "column '{name}' is no LAS field, and an extra-bytes dimension needs a \
                         name of 1 to 32 bytes"
                    ),
                ));
            }
            let (kind, size, d) = match f.data_type() {
                DataType::FixedSizeBinary(w) if (1..=255).contains(w) => (
                    Kind::Bytes {
                        offset: offset_in_record,
                        len: *w as usize,
                    },
                    *w as usize,
                    descriptor(name, 0, *w as u8),
                ),
                t => match Prim::from_data_type(t) {
                    Some(prim) => (
                        Kind::Num {
                            offset: offset_in_record,
                            prim,
                        },
                        prim.size(),
                        descriptor(name, prim.extra_bytes_type(), 0),
                    ),
                    None => {
                        return Err(cannot_hold(
                            out,
                            format!(
                                "column '{name}' of type {t} is no LAS field and no type an \
                                 extra-bytes dimension holds (integers, floats, \
                                 FixedSizeBinary up to 255 bytes)"
                            ),
                        ));
                    }
                },
            };
            offset_in_record += size;
            descriptors.extend_from_slice(&d);
            fields.push((
                i,
                Col {
                    name: name.clone(),
                    kind,
                },
            ));
        }
        debug_assert_eq!(descriptors.len() % DESCRIPTOR_LEN, 0);
        let mut vlrs = vlrs;
        if !descriptors.is_empty() {
            vlrs.push(Vlr {
                user_id: "LASF_Spec".to_owned(),
                record_id: 4,
                description: "Extra Bytes Record".to_owned(),
                data: descriptors,
            });
        }
        if offset_in_record > usize::from(u16::MAX) {
            return Err(cannot_hold(
                out,
                format!("a point record of {offset_in_record} bytes is longer than LAS allows"),
            ));
        }
        Ok(Self {
            fields,
            coords,
            format,
            version,
            record_len: offset_in_record,
            scale,
            offset,
            carried,
            vlrs,
            evlrs,
        })
    }

    /// The header of the output, with X, Y, Z `offset`.
    fn header(&self, offset: [f64; 3], laz: bool) -> std::result::Result<Header, String> {
        let mut raw = ::las::raw::Header {
            version: Version::new(self.version.0, self.version.1),
            point_data_record_format: self.format,
            point_data_record_length: self.record_len as u16,
            x_scale_factor: self.scale[0],
            y_scale_factor: self.scale[1],
            z_scale_factor: self.scale[2],
            x_offset: offset[0],
            y_offset: offset[1],
            z_offset: offset[2],
            ..Default::default()
        };
        let put = |dst: &mut [u8; 32], s: &str| {
            let b = s.as_bytes();
            let n = b.len().min(32);
            dst[..n].copy_from_slice(&b[..n]);
        };
        match &self.carried {
            Some(c) => {
                // Bits the las crate keeps: GPS time type, synthetic return numbers, WKT.
                raw.global_encoding = c.global_encoding & (1 | 8 | 16);
                raw.file_source_id = c.file_source_id;
                raw.guid = c.guid;
                put(&mut raw.system_identifier, &c.system_identifier);
                put(&mut raw.generating_software, &c.generating_software);
                raw.file_creation_day_of_year = c.creation_day;
                raw.file_creation_year = c.creation_year;
            }
            None => {
                put(&mut raw.generating_software, "rigid");
                let (day, year) = today();
                raw.file_creation_day_of_year = day;
                raw.file_creation_year = year;
            }
        }
        let mut b = Builder::new(raw).map_err(|e| e.to_string())?;
        b.point_format.is_compressed = laz;
        b.vlrs = self.vlrs.clone();
        b.evlrs = self.evlrs.clone();
        b.into_header().map_err(|e| e.to_string())
    }
}

/// Today's day of the year (1-based) and year (UTC), from the system clock.
fn today() -> (u16, u16) {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut days = secs / 86_400;
    let mut year = 1970u64;
    loop {
        let leap =
            (year.is_multiple_of(4) && !year.is_multiple_of(100)) || year.is_multiple_of(400);
        let n = if leap { 366 } else { 365 };
        if days < n {
            return ((days + 1) as u16, year as u16);
        }
        days -= n;
        year += 1;
    }
}

type Inner = LasWriter<BufWriter<SinkFile>>;

/// A LAS/LAZ OUT being written.
pub(super) struct LasSink {
    out: String,
    laz: bool,
    plan: Plan,
    handle: Option<OutputFile>,
    /// The file until the writer takes it (at the first point, when the offset is chosen).
    file: Option<File>,
    /// `las::Writer` closes itself on drop and panics when that fails: a failed output is
    /// abandoned instead ([`LasSink::abandon`]: its file closed and written to no more, the
    /// temporary file removed by the [`OutputFile`]).
    writer: Option<Inner>,
    /// The switch of the [`SinkFile`] under `writer`.
    abandon: Abandon,
    rows: u64,
    /// The records of the batch being encoded.
    records: Vec<u8>,
    /// Encoded records not yet handed to the writer.
    pending: Vec<u8>,
    /// Scale and offset of X, Y, Z in the header written.
    writer_transforms: [(f64, f64); 3],
    /// Least and greatest i32 grid value of X, Y, Z written.
    grid_min: [i32; 3],
    grid_max: [i32; 3],
}

fn las_err(out: &str, e: ::las::Error) -> Error {
    match e {
        ::las::Error::Io(source) => Error::Write {
            file: out.to_owned(),
            source,
        },
        other => cannot_hold(out, format!("the LAS writer refused the data: {other}")),
    }
}

/// Rows encoded at a time: their records (4096 × at most a few hundred bytes) stay in cache
/// while every field is written into them.
const ENCODE_BLOCK: usize = 4096;

/// Points handed to the LAZ compressor at a time (8 chunks of the default 50 000 points).
const LAZ_FLUSH_POINTS: usize = 400_000;

impl LasSink {
    /// Writes the pending records (none is fine).
    fn flush(&mut self) -> Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let writer = self.writer.as_mut().expect("started");
        let data = PointDataBuilder::new()
            .for_header(writer.header())
            .build_from_bytes(std::mem::take(&mut self.pending))
            .map_err(|e| las_err(&self.out, e))?;
        writer
            .write_points(&data)
            .map_err(|e| las_err(&self.out, e))
    }

    fn start(&mut self, offset: [f64; 3]) -> Result<()> {
        let header = self
            .plan
            .header(offset, self.laz)
            .map_err(|r| cannot_hold(&self.out, format!("cannot make a LAS header: {r}")))?;
        let file = self.file.take().expect("the file until the writer starts");
        let w = LasWriter::with_options(
            BufWriter::with_capacity(1 << 20, SinkFile::new(file, self.abandon.clone())),
            header,
            WriterOptions::default(),
        )
        .map_err(|e| las_err(&self.out, e))?;
        let t = w.header().transforms();
        self.writer_transforms = [
            (t.x.scale, t.x.offset),
            (t.y.scale, t.y.offset),
            (t.z.scale, t.z.offset),
        ];
        self.writer = Some(w);
        Ok(())
    }

    /// Writes the header's bounds (bytes 179–226: max X, min X, max Y, min Y, max Z, min Z) as
    /// the exact least and greatest coordinates written, `raw · scale + offset` (the las crate
    /// rounds them outwards, which can overshoot by a step); zeros for no points.
    fn write_bounds(&self, file: &mut File) -> Result<()> {
        use std::io::{Seek, SeekFrom, Write};
        let mut b = Vec::with_capacity(48);
        for (a, &(s, o)) in self.writer_transforms.iter().enumerate() {
            let (lo, hi) = if self.rows == 0 {
                (0.0, 0.0)
            } else {
                (
                    f64::from(self.grid_min[a]) * s + o,
                    f64::from(self.grid_max[a]) * s + o,
                )
            };
            b.extend_from_slice(&hi.to_le_bytes());
            b.extend_from_slice(&lo.to_le_bytes());
        }
        file.seek(SeekFrom::Start(179))
            .and_then(|_| file.write_all(&b))
            .map_err(|source| Error::Write {
                file: self.out.clone(),
                source,
            })
    }

    /// The offset for the first batch's coordinates: the carried one when they all fit it,
    /// else the middle of their range, rounded.
    fn choose_offset(&self, xyz: &[Cow<'_, [f64]>; 3]) -> [f64; 3] {
        let mut o = [0.0; 3];
        for a in 0..3 {
            let s = self.plan.scale[a];
            if let Some(c) = self.plan.offset
                && xyz[a].iter().all(|&v| grid(v, s, c[a]).is_some())
            {
                o[a] = c[a];
                continue;
            }
            let (lo, hi) = xyz[a]
                .iter()
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            o[a] = if lo <= hi {
                let mid = lo / 2.0 + hi / 2.0;
                if s >= 1.0 {
                    (mid / s).round() * s
                } else {
                    mid.round()
                }
            } else {
                self.plan.offset.map_or(0.0, |c| c[a])
            };
        }
        o
    }
}

impl BatchSink for LasSink {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        let n = batch.num_rows();
        if n == 0 {
            return Ok(());
        }
        let first_row = self.rows;
        let xyz: [Cow<'_, [f64]>; 3] = std::array::from_fn(|a| {
            coordinates(batch.column(self.plan.coords[a]).as_ref()).unwrap_or_default()
        });
        for (a, vals) in xyz.iter().enumerate() {
            let c = batch.column(self.plan.coords[a]);
            if vals.len() != n {
                return Err(cannot_hold(&self.out, "coordinate column of a wrong type"));
            }
            if let Some(i) = first_null(c.as_ref()) {
                return Err(cannot_hold(
                    &self.out,
                    format!(
                        "coordinate column '{}' is null at row {}; a LAS point has no nulls",
                        batch.schema().field(self.plan.coords[a]).name(),
                        first_row + i as u64
                    ),
                ));
            }
        }
        if self.writer.is_none() {
            let o = self.choose_offset(&xyz);
            self.start(o)?;
        }
        let len = self.plan.record_len;
        self.records.clear();
        self.records.resize(n * len, 0);
        let writer = self.writer.as_mut().expect("started");
        let t = writer.header().transforms();
        let tr = [t.x, t.y, t.z];
        // Block by block of rows, every field of a block while its records are in cache
        // (field by field over a whole batch streamed the records through memory once per
        // field).
        for r0 in (0..n).step_by(ENCODE_BLOCK) {
            let m = ENCODE_BLOCK.min(n - r0);
            let recs = &mut self.records[r0 * len..(r0 + m) * len];
            for a in 0..3 {
                let (s, o) = (tr[a].scale, tr[a].offset);
                let (mut lo, mut hi) = (self.grid_min[a], self.grid_max[a]);
                for (i, (r, &v)) in recs
                    .chunks_exact_mut(len)
                    .zip(&xyz[a][r0..r0 + m])
                    .enumerate()
                {
                    let Some(g) = grid(v, s, o) else {
                        let schema = batch.schema();
                        let name = schema.field(self.plan.coords[a]).name();
                        return Err(cannot_hold(
                            &self.out,
                            format!(
                                "row {}: {name} = {v} cannot be stored at scale {s} and offset \
                                 {o} (LAS keeps coordinates as i32 steps of the scale: {} to {}) \
                                 (CONVENTIONS.md, \"Files\")",
                                first_row + (r0 + i) as u64,
                                f64::from(i32::MIN) * s + o,
                                f64::from(i32::MAX) * s + o
                            ),
                        ));
                    };
                    r[4 * a..4 * a + 4].copy_from_slice(&g.to_le_bytes());
                    lo = lo.min(g);
                    hi = hi.max(g);
                }
                self.grid_min[a] = lo;
                self.grid_max[a] = hi;
            }
            for (i, col) in &self.plan.fields {
                let c = batch.column(*i);
                let c = if m == n { c.clone() } else { c.slice(r0, m) };
                encode(col, c.as_ref(), recs, len, first_row + r0 as u64)
                    .map_err(|r| cannot_hold(&self.out, r))?;
            }
        }
        if self.laz {
            // Whole LAZ chunks are compressed in parallel: hand several at once.
            self.pending.extend_from_slice(&self.records);
            if self.pending.len() >= LAZ_FLUSH_POINTS * len {
                self.flush()?;
            }
        } else {
            std::mem::swap(&mut self.pending, &mut self.records);
            self.flush()?;
        }
        self.rows += n as u64;
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        if self.writer.is_none() {
            let o = self.plan.offset.unwrap_or([0.0; 3]);
            self.start(o)?;
        }
        self.flush()?;
        let w = self.writer.as_mut().expect("started");
        if let Err(e) = w.close() {
            // Abandoned when `self` drops (see `LasSink::writer`).
            return Err(las_err(&self.out, e));
        }
        let w = self.writer.take().expect("started");
        let inner = w.into_inner().map_err(|e| las_err(&self.out, e))?;
        let sink = inner.into_inner().map_err(|e| Error::Write {
            file: self.out.clone(),
            source: e.into_error(),
        })?;
        let Some(mut file) = sink.into_file() else {
            return Err(cannot_hold(
                &self.out,
                "the output was abandoned".to_owned(),
            ));
        };
        self.write_bounds(&mut file)?;
        let handle = self.handle.take().expect("the output file");
        handle.commit(file)
    }
}

impl LasSink {
    /// Drops a writer that did not finish: its file closed, its closing a no-op on I/O. The
    /// header it would still build cannot fail for a header the writer took at the start; should
    /// it fail all the same, the writer's panic is caught here (a failed output is an error
    /// already, never a crash).
    fn abandon(&mut self) {
        self.abandon.set();
        if let Some(w) = self.writer.take() {
            let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || drop(w)));
        }
    }
}

impl Drop for LasSink {
    fn drop(&mut self) {
        self.abandon();
    }
}

/// Plans the columns of `schema` into a LAS/LAZ record and creates OUT's temporary file.
pub(super) fn create(
    out: &str,
    schema: &Schema,
    laz: bool,
    inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    let plan = Plan::new(out, schema)?;
    // The header must be one the las crate takes before anything is created.
    plan.header(plan.offset.unwrap_or([0.0; 3]), laz)
        .map_err(|r| cannot_hold(out, format!("cannot make a LAS header: {r}")))?;
    let (file, handle) = OutputFile::create(out, inputs)?;
    Ok(Box::new(LasSink {
        out: out.to_owned(),
        laz,
        plan,
        handle: Some(handle),
        file: Some(file),
        writer: None,
        abandon: Abandon::default(),
        rows: 0,
        records: Vec::new(),
        pending: Vec::new(),
        writer_transforms: [(1.0, 0.0); 3],
        grid_min: [i32::MAX; 3],
        grid_max: [i32::MIN; 3],
    }))
}
