//! las input and output (being built).

use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::{BatchSink, BatchSource};

/// Open the las file `path`.
pub(crate) fn open(path: &str) -> Result<Box<dyn BatchSource>> {
    Err(Error::Malformed {
        file: path.to_owned(),
        reason: "las input is not read yet".to_owned(),
    })
}

/// Create the LAS/LAZ OUT `out`.
pub(crate) fn create(
    out: &str,
    _schema: &Schema,
    _laz: bool,
    _inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    Err(Error::Output {
        file: out.to_owned(),
        reason: "LAS output is not written yet".to_owned(),
    })
}
