//! Apache Parquet input and output (`CONVENTIONS.md`, "Files"), on arrow-rs `parquet`.
//!
//! - `read`: [`open`] streams a Parquet file row group by row group as record batches of up to
//!   64 Ki rows, with the Arrow schema the writer embedded (`ARROW:schema`) and the file's
//!   key-value metadata (`geo`, …) as the schema's metadata; a projection reads only the kept
//!   top-level columns.
//! - `write`: [`create`] sets the file up with arrow-rs `ArrowWriter` (zstd level 1 by default,
//!   float columns `BYTE_STREAM_SPLIT` without dictionary, the Arrow schema embedded) and
//!   writes row groups of 1 Mi rows whose column chunks are encoded in parallel, into an
//!   [`OutputFile`](super::OutputFile) or stdout; the GeoParquet bounding boxes of the `geo`
//!   metadata are recomputed from the values written.

mod read;
mod write;

pub(crate) use read::open;
pub(crate) use write::create;

use ::parquet::errors::ParquetError;

/// One line of a Parquet error (arrow-rs messages can span lines).
fn one_line(e: &ParquetError) -> String {
    e.to_string().replace('\n', " ")
}
