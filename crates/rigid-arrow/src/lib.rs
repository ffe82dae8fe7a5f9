//! Arrow IPC input and output for rigid.
//!
//! This crate reads the Arrow files other tools write and hands their float columns to the batch
//! engine as plain `&[f32]` / `&[f64]` slices, following "Arrow columns" in CONVENTIONS.md at the repository root:
//!
//! - [`Role`]: what a group of columns means (points, quaternion, pose, …) and its flat column
//!   names (`x, y, z`; `qw, qx, qy, qz`; …).
//! - [`find_role`] / [`recognise`]: which roles a [`Schema`](arrow_schema::Schema) holds and in
//!   which layout (flat columns, upper-case `X, Y, Z`, one `FixedSizeList` column, one `Struct`
//!   column, the `arrow.fixed_shape_tensor` extension), as a [`RoleColumns`].
//! - [`RoleColumns::read`]: the role's component slices for one record batch, borrowed from the
//!   Arrow buffers without copying (flat columns and struct children), or de-interleaved into
//!   caller-owned [`FloatBufs`] (FixedSizeList columns).
//! - [`replace_role`], [`append_columns`]: output batches in which one role's columns are
//!   replaced and every other column passes through unchanged (the same arrays).
//! - [`IpcReader`], [`IpcWriter`]: streaming IPC file and stream formats, `-` for
//!   stdin/stdout, LZ4/ZSTD input, an atomic file writer, OUT = IN refused; the output format
//!   from `--format` or OUT's extension ([`OutputFormat::resolve`]), an unknown one refused.
//! - [`Error`]: one structured error whose messages name the file, the column and the row.
//!
//! Row numbers are 0-based over the whole file: [`IpcReader`] tracks the row offset of every
//! batch ([`InputBatch::first_row`]).

mod access;
mod build;
mod error;
mod geo;
mod io;
mod role;
mod schema;

pub use access::{FloatBufs, FloatSlices, FloatVecs, NullPolicy};
pub use build::{append_columns, bool_column, float_columns, replace_role};
pub use error::Error;
pub use geo::{GEO_KEY, GeoPlan, refresh_geo};
pub use io::memory::{MemoryOutput, MemorySink, MemorySource};
pub use io::{
    BatchSink, BatchSource, Compression, DatasetWriter, InputBatch, InputFormat, IpcReader,
    IpcWriter, OutputFile, OutputFormat, Reader, WriteOptions, Writer, abandon_all_and_exit,
    dataset_files, detect_format, is_directory, same_format, write_file_atomically,
};
pub use role::{FloatType, MatrixOrder, QuatOrder, Role};
pub use schema::{
    ColumnChoice, Component, Layout, Recognition, RecognizeOptions, RoleColumns, check_unique_name,
    describe_columns, find_group_column, find_role, recognise,
};

/// Arrow crates this crate builds on, re-exported so users name the same versions.
pub use arrow_array;
/// Arrow crates this crate builds on, re-exported so users name the same versions.
pub use arrow_schema;

/// Result type of this crate.
pub type Result<T, E = Error> = core::result::Result<T, E>;
