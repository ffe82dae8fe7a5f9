//! parquet input and output (being built).

use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::{BatchSink, BatchSource};

/// Open the parquet file `path`.
pub(crate) fn open(path: &str) -> Result<Box<dyn BatchSource>> {
    Err(Error::Malformed {
        file: path.to_owned(),
        reason: "parquet input is not read yet".to_owned(),
    })
}

/// Create the Parquet OUT `out`.
pub(crate) fn create(
    out: &str,
    _schema: &Schema,
    _compression: Option<super::Compression>,
    _inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    Err(Error::Output {
        file: out.to_owned(),
        reason: "Parquet output is not written yet".to_owned(),
    })
}
