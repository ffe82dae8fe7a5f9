//! Streaming input and atomic output in every format rigid reads and writes.
//!
//! - `source`, `sink`: the format-neutral [`Reader`] (opens a path by its content) and
//!   [`Writer`] (OUT's format from `--format` or its extension), over the [`BatchSource`] and
//!   [`BatchSink`] each format implements.
//! - `reader`, `writer`: Arrow IPC ([`IpcReader`] with its checks of where an input ends,
//!   [`IpcWriter`]).
//! - `parquet`, `las`, `text`: Parquet, LAS/LAZ, TUM and KITTI trajectories.
//! - `dataset`: a directory of files as one input, and the directory OUT written for it.
//! - `output`: [`Compression`], [`OutputFormat`] and the checks and resolution of OUT.
//! - `atomic`: [`OutputFile`] and [`write_file_atomically`], over a registry of live temporary
//!   files.

mod atomic;
mod dataset;
mod las;
pub mod memory;
mod output;
mod parquet;
mod reader;
mod sink;
mod source;
mod text;
mod writer;

use std::path::PathBuf;

use crate::error::Error;

pub use atomic::{OutputFile, abandon_all_and_exit, write_file_atomically};
pub use dataset::{DatasetWriter, dataset_files, same_format};
pub use output::{Compression, OutputFormat};
pub use reader::{InputBatch, InputFormat, IpcReader, detect_format};
pub use sink::{BatchSink, WriteOptions, Writer};
pub use source::{BatchSource, Reader, is_directory};
pub use writer::IpcWriter;

/// An I/O error naming `path` and the operation `op` that failed.
fn io_err(path: impl Into<PathBuf>, op: &'static str) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.into();
    move |source| Error::Io { path, op, source }
}
