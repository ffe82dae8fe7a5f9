//! LAS/LAZ input: the header checked against the file's size before anything is allocated,
//! then the point records read 64 Ki at a time (through the `las` crate, LAZ through `laz` in
//! parallel) and decoded from their bytes into columns.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::sync::Arc;

use ::las::{PointData, PointDataBuilder, Reader as LasReader, ReaderOptions, Vlr};
use arrow_array::{
    ArrayRef, FixedSizeBinaryArray, Float32Array, Float64Array, Int8Array, Int16Array, Int32Array,
    Int64Array, RecordBatch, UInt8Array, UInt16Array, UInt32Array, UInt64Array,
};
use arrow_schema::{Field, Schema, SchemaRef};

use super::layout::{Col, Kind, Prim, UNDESCRIBED, base_columns, base_len, parse_extra_bytes};
use super::meta::{Carried, HEADER_KEY, is_extra_bytes};
use crate::Result;
use crate::error::Error;
use crate::io::{BatchSource, InputBatch, InputFormat, io_err};

/// Points per record batch.
pub(super) const BATCH_POINTS: u64 = 64 * 1024;

/// Points decompressed at a time from a LAZ file (then handed out 64 Ki at a time): enough
/// whole LAZ chunks (50 000 points by default) for `laz` to decompress them in parallel.
const LAZ_SLAB_POINTS: u64 = 8 * BATCH_POINTS;

/// Largest fixed LAZ chunk accepted (points): a chunk is decompressed whole.
const MAX_LAZ_CHUNK: u64 = 1 << 24;

fn malformed(file: &str, reason: impl Into<String>) -> Error {
    Error::Malformed {
        file: file.to_owned(),
        reason: reason.into(),
    }
}

/// An open LAS or LAZ file being read batch by batch.
pub(super) struct LasSource {
    name: String,
    format: InputFormat,
    schema: SchemaRef,
    reader: LasReader,
    cols: Vec<Col>,
    scale: [f64; 3],
    offset: [f64; 3],
    record_len: usize,
    total: u64,
    read: u64,
    index: usize,
    /// The points read and not yet handed out: `data` holds `slab` records, of which the first
    /// `slab_used` are handed out.
    data: PointData,
    slab: u64,
    slab_used: u64,
    done: bool,
}

fn le_u16(b: &[u8], o: usize) -> u16 {
    u16::from_le_bytes([b[o], b[o + 1]])
}
fn le_u32(b: &[u8], o: usize) -> u32 {
    u32::from_le_bytes(b[o..o + 4].try_into().expect("4 bytes"))
}
fn le_u64(b: &[u8], o: usize) -> u64 {
    u64::from_le_bytes(b[o..o + 8].try_into().expect("8 bytes"))
}

/// Reads exactly `buf.len()` bytes at `pos`, or says the file is cut short there.
fn read_at(f: &mut File, name: &str, pos: u64, buf: &mut [u8], what: &str) -> Result<()> {
    f.seek(SeekFrom::Start(pos)).map_err(io_err(name, "read"))?;
    f.read_exact(buf).map_err(|e| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            malformed(
                name,
                format!("the file is cut short in {what} at byte {pos}"),
            )
        } else {
            Error::Io {
                path: name.into(),
                op: "read",
                source: e,
            }
        }
    })
}

/// What the fixed header says, checked against the file's `size` so that nothing it promises
/// lies beyond the end.
struct Checked {
    raw: ::las::raw::Header,
    points: u64,
    format: u8,
    compressed: bool,
    evlrs: Vec<Vlr>,
}

fn check_header(f: &mut File, name: &str, size: u64) -> Result<Checked> {
    f.seek(SeekFrom::Start(0)).map_err(io_err(name, "read"))?;
    let raw = ::las::raw::Header::read_from(BufReader::new(&mut *f)).map_err(|e| {
        malformed(
            name,
            format!("not a readable LAS header ({e}); the file has {size} bytes"),
        )
    })?;
    if raw.version.major != 1 || raw.version.minor > 4 {
        return Err(malformed(
            name,
            format!("LAS version {} is not 1.0 to 1.4", raw.version),
        ));
    }
    let id = raw.point_data_record_format;
    let compressed = id & 0xC0 != 0;
    let format = id & 0x3F;
    if format > 10 {
        return Err(malformed(
            name,
            format!("point data record format {format} is not 0 to 10"),
        ));
    }
    let record_len = u64::from(raw.point_data_record_length);
    if record_len < base_len(format) as u64 {
        return Err(malformed(
            name,
            format!(
                "point records of {record_len} bytes are shorter than point format {format}'s {}",
                base_len(format)
            ),
        ));
    }
    let points = match &raw.large_file {
        Some(l) if l.number_of_point_records > 0 => l.number_of_point_records,
        _ => u64::from(raw.number_of_point_records),
    };
    let start = u64::from(raw.offset_to_point_data);
    if start < u64::from(raw.header_size) || start > size {
        return Err(malformed(
            name,
            format!(
                "the point data offset {start} lies outside the file ({size} bytes, header of {})",
                raw.header_size
            ),
        ));
    }
    // The EVLRs, walked within the file before any is read.
    let mut evlrs = Vec::new();
    let mut end_of_points = size;
    if let Some(e) = raw.evlr.filter(|e| e.number_of_evlrs > 0) {
        let mut pos = e.start_of_first_evlr;
        if pos < start || pos > size {
            return Err(malformed(
                name,
                format!("the first EVLR offset {pos} lies outside the point data and the file"),
            ));
        }
        end_of_points = pos;
        for i in 0..e.number_of_evlrs {
            let mut head = [0u8; 60];
            read_at(f, name, pos, &mut head, &format!("EVLR {i}"))?;
            let len = le_u64(&head, 20);
            if len > size - pos - 60 {
                return Err(malformed(
                    name,
                    format!(
                        "EVLR {i} at byte {pos} says it has {len} bytes but the file ends {} \
                         bytes later",
                        size - pos - 60
                    ),
                ));
            }
            let mut data = vec![0u8; len as usize];
            read_at(f, name, pos + 60, &mut data, &format!("EVLR {i}"))?;
            let text = |b: &[u8]| {
                let end = b.iter().position(|&c| c == 0).unwrap_or(b.len());
                String::from_utf8_lossy(&b[..end]).into_owned()
            };
            evlrs.push(Vlr {
                user_id: text(&head[2..18]),
                record_id: le_u16(&head, 18),
                description: text(&head[28..60]),
                data,
            });
            pos += 60 + len;
        }
    }
    if compressed {
        check_laz_tables(f, name, size, start, points)?;
    } else {
        let avail = (end_of_points - start) / record_len;
        if points > avail {
            return Err(malformed(
                name,
                format!(
                    "the header says {points} points but the file holds only {avail} point \
                     records of {record_len} bytes (a truncated file or a wrong point count)"
                ),
            ));
        }
    }
    Ok(Checked {
        raw,
        points,
        format,
        compressed,
        evlrs,
    })
}

/// The LAZ chunk table: its offset within the file and a plausible count of chunks.
fn check_laz_tables(f: &mut File, name: &str, size: u64, start: u64, points: u64) -> Result<()> {
    let mut b8 = [0u8; 8];
    read_at(f, name, start, &mut b8, "the LAZ chunk table offset")?;
    let mut table = i64::from_le_bytes(b8);
    if table <= start as i64 && size >= 8 {
        // A writer that could not seek back puts the offset at the end.
        read_at(f, name, size - 8, &mut b8, "the LAZ chunk table offset")?;
        table = i64::from_le_bytes(b8);
    }
    if table <= start as i64 || table as u64 > size.saturating_sub(8) {
        return Err(malformed(
            name,
            format!(
                "the LAZ chunk table offset {table} lies outside the file ({size} bytes): the \
                 file is cut short or not LAZ"
            ),
        ));
    }
    read_at(f, name, table as u64, &mut b8, "the LAZ chunk table")?;
    let chunks = u64::from(le_u32(&b8, 4));
    if chunks > size || chunks > points.saturating_add(1) {
        return Err(malformed(
            name,
            format!("the LAZ chunk table says {chunks} chunks for {points} points in {size} bytes"),
        ));
    }
    Ok(())
}

/// The columns of records of point format `format` and `record_len` bytes, with the extra
/// bytes the Extra Bytes VLR describes.
fn columns(format: u8, record_len: usize, vlrs: &[Vlr]) -> std::result::Result<Vec<Col>, String> {
    let mut cols = base_columns(format);
    let base = base_len(format);
    let extra = record_len - base;
    let mut used = 0;
    if let Some(v) = vlrs.iter().find(|v| is_extra_bytes(v)) {
        for d in parse_extra_bytes(&v.data, base, extra)? {
            if cols.iter().any(|c| c.name == d.col.name) {
                return Err(format!(
                    "two dimensions are named '{}' (an extra-bytes dimension has the name of \
                     another)",
                    d.col.name
                ));
            }
            used += d.size;
            cols.push(d.col);
        }
    }
    if used < extra {
        cols.push(Col {
            name: UNDESCRIBED.to_owned(),
            kind: Kind::Bytes {
                offset: base + used,
                len: extra - used,
            },
        });
    }
    Ok(cols)
}

/// Opens `path` (its first bytes are `LASF`).
pub(super) fn open(path: &str) -> Result<Box<dyn BatchSource>> {
    let mut f = File::open(path).map_err(io_err(path, "open"))?;
    let size = f.metadata().map_err(io_err(path, "read"))?.len();
    let checked = check_header(&mut f, path, size)?;
    f.seek(SeekFrom::Start(0)).map_err(io_err(path, "read"))?;
    // The las crate's header arithmetic can overflow on a header that lies (a panic where
    // overflow checks are on): a malformed file, never a panic.
    let opened = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        LasReader::with_options(
            BufReader::with_capacity(1 << 20, f),
            ReaderOptions::default(),
        )
    }))
    .map_err(|_| {
        malformed(
            path,
            "the LAS header's sizes overflow: not a LAS file as written",
        )
    })?;
    let reader = opened.map_err(|e| {
        let what = if checked.compressed {
            "the LAS header or the LAZ chunk table"
        } else {
            "the LAS header"
        };
        malformed(path, format!("cannot read {what} (a file cut short?): {e}"))
    })?;
    let header = reader.header();
    if header.number_of_points() != checked.points {
        return Err(malformed(path, "inconsistent point counts in the header"));
    }
    if checked.compressed {
        let vlr = header
            .laz_vlr()
            .map_err(|e| malformed(path, format!("LAZ without a usable LASzip VLR: {e}")))?;
        if !vlr.uses_variable_size_chunks() && u64::from(vlr.chunk_size()) > MAX_LAZ_CHUNK {
            return Err(malformed(
                path,
                format!(
                    "LAZ chunks of {} points (more than {MAX_LAZ_CHUNK} are not read)",
                    vlr.chunk_size()
                ),
            ));
        }
    }
    let raw = &checked.raw;
    let record_len = usize::from(raw.point_data_record_length);
    let vlrs = header.vlrs().clone();
    let cols = columns(checked.format, record_len, &vlrs).map_err(|r| malformed(path, r))?;
    let t = header.transforms();
    let scale = [t.x.scale, t.y.scale, t.z.scale];
    let offset = [t.x.offset, t.y.offset, t.z.offset];
    let carried = Carried {
        version: (raw.version.major, raw.version.minor),
        point_format: checked.format,
        record_len: raw.point_data_record_length,
        compressed: checked.compressed,
        scale,
        offset,
        global_encoding: raw.global_encoding,
        file_source_id: raw.file_source_id,
        guid: raw.guid,
        system_identifier: header.system_identifier().to_owned(),
        generating_software: header.generating_software().to_owned(),
        creation_day: raw.file_creation_day_of_year,
        creation_year: raw.file_creation_year,
        vlrs,
        evlrs: checked.evlrs,
    };
    let mut metadata = HashMap::new();
    metadata.insert(HEADER_KEY.to_owned(), carried.to_json());
    let schema = Arc::new(Schema::new_with_metadata(
        cols.iter()
            .map(|c| Field::new(&c.name, c.data_type(), false))
            .collect::<Vec<_>>(),
        metadata,
    ));
    let data = PointDataBuilder::new().for_header(header).build();
    Ok(Box::new(LasSource {
        name: path.to_owned(),
        format: if checked.compressed {
            InputFormat::Laz
        } else {
            InputFormat::Las
        },
        schema,
        reader,
        cols,
        scale,
        offset,
        record_len,
        total: checked.points,
        read: 0,
        index: 0,
        data,
        slab: 0,
        slab_used: 0,
        done: false,
    }))
}

macro_rules! nums {
    ($arr:ident, $t:ty, $recs:expr, $o:expr) => {{
        let n = std::mem::size_of::<$t>();
        Arc::new($arr::from(
            $recs
                .map(|r: &[u8]| <$t>::from_le_bytes(r[$o..$o + n].try_into().expect("width")))
                .collect::<Vec<$t>>(),
        )) as ArrayRef
    }};
}

/// The column `col` of the records `bytes` (`len` bytes each).
pub(super) fn decode(
    col: &Col,
    bytes: &[u8],
    len: usize,
    scale: &[f64; 3],
    offset: &[f64; 3],
) -> ArrayRef {
    let recs = bytes.chunks_exact(len);
    match col.kind {
        Kind::Coord(a) => {
            let (s, o) = (scale[a], offset[a]);
            Arc::new(Float64Array::from(
                recs.map(|r| {
                    f64::from(i32::from_le_bytes(
                        r[4 * a..4 * a + 4].try_into().expect("4"),
                    )) * s
                        + o
                })
                .collect::<Vec<f64>>(),
            ))
        }
        Kind::Bits {
            offset,
            shift,
            width,
        } => {
            let mask = (1u8 << width) - 1;
            Arc::new(UInt8Array::from(
                recs.map(|r| (r[offset] >> shift) & mask)
                    .collect::<Vec<u8>>(),
            ))
        }
        Kind::ScanAngle { offset } => Arc::new(Float32Array::from(
            recs.map(|r| {
                (f64::from(i16::from_le_bytes([r[offset], r[offset + 1]])) * 0.006) as f32
            })
            .collect::<Vec<f32>>(),
        )),
        Kind::Bytes { offset, len: n } => Arc::new(
            FixedSizeBinaryArray::try_from_iter(recs.map(|r| &r[offset..offset + n]))
                .unwrap_or_else(|_| FixedSizeBinaryArray::new_null(n as i32, 0)),
        ),
        Kind::Num { offset: o, prim } => match prim {
            Prim::U8 => nums!(UInt8Array, u8, recs, o),
            Prim::I8 => nums!(Int8Array, i8, recs, o),
            Prim::U16 => nums!(UInt16Array, u16, recs, o),
            Prim::I16 => nums!(Int16Array, i16, recs, o),
            Prim::U32 => nums!(UInt32Array, u32, recs, o),
            Prim::I32 => nums!(Int32Array, i32, recs, o),
            Prim::U64 => nums!(UInt64Array, u64, recs, o),
            Prim::I64 => nums!(Int64Array, i64, recs, o),
            Prim::F32 => nums!(Float32Array, f32, recs, o),
            Prim::F64 => nums!(Float64Array, f64, recs, o),
        },
    }
}

// SAFETY: `las::Reader` keeps its point reader as a `Box<dyn ReadPoints>` without a `Send`
// bound, so it is not `Send` by type alone; the reader made in `open` is the `las` crate's LAS
// point reader or its parallel LAZ point reader (`laz::ParLasZipDecompressor`) over a
// `BufReader<File>`, with the header: every part of it is owned data that is `Send` (no `Rc`,
// no thread-bound handle), and a `LasSource` is only ever used from one thread at a time.
unsafe impl Send for LasSource {}

impl LasSource {
    /// Reads the next slab of points (64 Ki from LAS, [`LAZ_SLAB_POINTS`] from LAZ).
    fn fill_slab(&mut self) -> Result<()> {
        let cap = if self.format == InputFormat::Laz {
            LAZ_SLAB_POINTS
        } else {
            BATCH_POINTS
        };
        let n = cap.min(self.total - self.read);
        let first = self.read;
        let got = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            self.reader.fill_points(n, &mut self.data)
        })) {
            Ok(r) => r,
            Err(_) => {
                self.done = true;
                return Err(malformed(
                    &self.name,
                    format!("corrupt point data at points {first}.."),
                ));
            }
        };
        let got = got.map_err(|e| {
            self.done = true;
            malformed(
                &self.name,
                format!(
                    "cannot read points {first}..{}: {e} (a truncated file or a wrong point count)",
                    first + n
                ),
            )
        })?;
        if got != n || self.data.raw_bytes().len() != n as usize * self.record_len {
            self.done = true;
            return Err(malformed(
                &self.name,
                format!("the point data ends after point {}", first + got),
            ));
        }
        self.slab = n;
        self.slab_used = 0;
        Ok(())
    }
}

impl BatchSource for LasSource {
    fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }
    fn file_name(&self) -> &str {
        &self.name
    }
    fn format(&self) -> InputFormat {
        self.format
    }
    fn total_rows(&self) -> Option<u64> {
        Some(self.total)
    }
    fn rows_read(&self) -> u64 {
        self.read
    }
    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.done || self.read >= self.total {
            self.done = true;
            return Ok(None);
        }
        if self.slab_used == self.slab {
            self.fill_slab()?;
        }
        let first = self.read;
        let n = BATCH_POINTS.min(self.slab - self.slab_used);
        let len = self.record_len;
        let at = self.slab_used as usize * len;
        let bytes = &self.data.raw_bytes()[at..at + n as usize * len];
        let arrays: Vec<ArrayRef> = self
            .cols
            .iter()
            .map(|c| decode(c, bytes, len, &self.scale, &self.offset))
            .collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| {
            self.done = true;
            malformed(&self.name, e.to_string())
        })?;
        self.read += n;
        self.slab_used += n;
        let index = self.index;
        self.index += 1;
        Ok(Some(InputBatch {
            batch,
            first_row: first,
            index,
            part: 0,
        }))
    }
}
