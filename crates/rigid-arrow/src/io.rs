//! Streaming IPC input and atomic IPC output.
//!
//! - `reader`: format detection and [`IpcReader`], with its checks of where an input ends.
//! - `output`: [`Compression`], [`OutputFormat`] and the checks and resolution of OUT.
//! - `writer`: [`IpcWriter`] and [`write_file_atomically`], over a registry of live temporary
//!   files.

mod output;
mod reader;
mod writer;

use std::path::PathBuf;

use crate::error::Error;

pub use output::{Compression, OutputExtension, OutputFormat};
pub use reader::{InputBatch, InputFormat, IpcReader, detect_format};
pub use writer::{IpcWriter, write_file_atomically};

/// An I/O error naming `path` and the operation `op` that failed.
fn io_err(path: impl Into<PathBuf>, op: &'static str) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.into();
    move |source| Error::Io { path, op, source }
}
