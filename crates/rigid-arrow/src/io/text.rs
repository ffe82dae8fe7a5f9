//! TUM and KITTI trajectory text input and output (being built).

use std::io::Read;

use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::{BatchSink, BatchSource, OutputFormat};

/// Open `path` as a trajectory text file, `None` when it is not one.
pub(crate) fn open(_path: &str) -> Result<Option<Box<dyn BatchSource>>> {
    Ok(None)
}

/// Read a sequential input as a trajectory text, `None` when it is not one.
pub(crate) fn from_reader(
    _name: &str,
    _input: Box<dyn Read + Send>,
) -> Result<Option<Box<dyn BatchSource>>> {
    Ok(None)
}

/// Create the trajectory text OUT `out`.
pub(crate) fn create(
    out: &str,
    _schema: &Schema,
    _format: OutputFormat,
    _inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    Err(Error::Output {
        file: out.to_owned(),
        reason: "trajectory text output is not written yet".to_owned(),
    })
}
