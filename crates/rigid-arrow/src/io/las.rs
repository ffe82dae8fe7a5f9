//! LAS and LAZ input and output (ASPRS LAS 1.0–1.4, point formats 0–10; LAZ through the `laz`
//! crate, decompressed and compressed in parallel).
//!
//! # Columns
//! One column per field, under PDAL's dimension names, in record order:
//!
//! | column | type | formats | field |
//! |---|---|---|---|
//! | `X`, `Y`, `Z` | Float64 | all | `raw · scale + offset` |
//! | `Intensity` | UInt16 | all | |
//! | `ReturnNumber`, `NumberOfReturns` | UInt8 | all | 3 bits (0–5), 4 bits (6–10) |
//! | `ScanDirectionFlag`, `EdgeOfFlightLine` | UInt8 | all | 0 or 1 |
//! | `Classification` | UInt8 | all | 5 bits (0–5: the flags are apart), 8 bits (6–10) |
//! | `Synthetic`, `KeyPoint`, `Withheld` | UInt8 | all | 0 or 1 |
//! | `Overlap` | UInt8 | 6–10 | 0 or 1 |
//! | `ScanChannel` | UInt8 | 6–10 | 0–3 |
//! | `ScanAngleRank` | Int8 | 0–5 | degrees, whole |
//! | `ScanAngleRank` | Float32 | 6–10 | degrees (the stored i16 · 0.006) |
//! | `UserData` | UInt8 | all | |
//! | `PointSourceId` | UInt16 | all | |
//! | `GpsTime` | Float64 | 1, 3–10 | |
//! | `Red`, `Green`, `Blue` | UInt16 | 2, 3, 5, 7, 8, 10 | |
//! | `Infrared` | UInt16 | 8, 10 | |
//! | `WavePacketDescriptorIndex` | UInt8 | 4, 5, 9, 10 | |
//! | `WaveformDataOffset` | UInt64 | 4, 5, 9, 10 | |
//! | `WaveformPacketSize` | UInt32 | 4, 5, 9, 10 | |
//! | `ReturnPointWaveformLocation` | Float32 | 4, 5, 9, 10 | |
//! | `WaveformXt`, `WaveformYt`, `WaveformZt` | Float32 | 4, 5, 9, 10 | |
//!
//! The flags are UInt8 (0 or 1) as in PDAL. PDAL has no waveform dimensions: those names are
//! the LAS specification's. Each dimension of the Extra Bytes VLR is a column under its name:
//! of its number type (the raw stored value; its scale and offset stay in the VLR), a
//! FixedSizeBinary of its bytes for the undocumented type 0 and the deprecated arrays; extra
//! bytes no descriptor covers are one FixedSizeBinary column `ExtraBytes`.
//!
//! # The carried header
//! The schema metadata key `rigid:las_header` holds the header as JSON: `version` ("1.2"),
//! `point_format`, `point_record_length`, `compressed`, `scale` and `offset` (3 numbers each),
//! `global_encoding`, `file_source_id`, `guid` (the 16 stored bytes in hex),
//! `system_identifier`, `generating_software`, `creation_day_of_year`, `creation_year`, and
//! `vlrs` and `evlrs` (each `{user_id, record_id, description, data}`, data in base64): the
//! CRS records (GeoTIFF keys, WKT), the Extra Bytes VLR, the LASzip VLR and any other.
//!
//! # Output
//! With the carried header, OUT has its version, point format, scale, VLRs and EVLRs (the CRS
//! among them), global encoding bits 0, 3, 4, GUID, identifiers and date; without it, a header
//! from the columns: the smallest point format that holds them (`GpsTime` → 1, `Red`/`Green`/
//! `Blue` → 2, both → 3, waveform columns → 4/5; `Overlap`, `ScanChannel`, `Infrared` or a
//! float `ScanAngleRank` → 6–10), version 1.4 for formats 6–10 and 1.2 otherwise, scale 0.001.
//! Every field of the point format whose column is absent is written 0; every column that is
//! no field of the format becomes an extra-bytes dimension (integers, floats, FixedSizeBinary
//! up to 255 bytes; a name of at most 32 bytes), any other is refused. A value that does not fit
//! its field (a flag of 2, a legacy classification of 32, a null) is refused naming the column
//! and row. The bounds and point counts (total and by return, legacy and 1.4) are recomputed.
//! The LASzip VLR is made anew for LAZ and dropped for LAS; a COPC input's COPC info VLR and
//! hierarchy EVLR are dropped (OUT is plain LAS/LAZ, its points in input order: never a
//! stale hierarchy).
//!
//! Coordinates: the offset is chosen at the first non-empty batch: the carried offset when
//! every coordinate of that batch fits the i32 grid at the kept scale with it, else the middle
//! of that batch's range (rounded to a whole unit). Any later coordinate off that grid
//! (`2³¹` steps of the scale either side of the offset), or not finite, is refused
//! ([`Error::Unrepresentable`](crate::Error::Unrepresentable) naming the row and coordinate),
//! and no file is left.

mod abandon;
mod encode;
mod layout;
mod meta;
mod read;
mod write;

use arrow_schema::Schema;

use crate::Result;

use super::{BatchSink, BatchSource};

/// Open the LAS or LAZ file `path` (its first bytes are `LASF`), reading 64 Ki points per
/// batch.
///
/// # Errors
/// [`crate::Error::Malformed`] naming the file for a header that is not LAS 1.0–1.4 of a point
/// format 0–10, a point count the file cannot hold, EVLRs or a LAZ chunk table outside the
/// file; [`crate::Error::Io`] when it cannot be read.
pub(crate) fn open(path: &str) -> Result<Box<dyn BatchSource>> {
    read::open(path)
}

/// Create the LAS (or, with `laz`, LAZ) OUT `out` for batches of `schema`, refusing `inputs`
/// as OUT.
///
/// # Errors
/// [`crate::Error::Unrepresentable`] for columns a LAS file cannot hold (no X, Y, Z; a type no
/// field or extra-bytes dimension takes; a carried header that is not one);
/// [`crate::Error::SameFile`], [`crate::Error::Io`] from [`super::OutputFile::create`].
pub(crate) fn create(
    out: &str,
    schema: &Schema,
    laz: bool,
    inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    write::create(out, schema, laz, inputs)
}
