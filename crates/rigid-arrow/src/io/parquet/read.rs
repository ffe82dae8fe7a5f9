//! Parquet input: [`open`] and the [`BatchSource`] over one file.

use std::fs::File;
use std::sync::Arc;

use ::parquet::arrow::ProjectionMask;
use ::parquet::arrow::arrow_reader::{
    ArrowReaderMetadata, ArrowReaderOptions, ParquetRecordBatchReader,
    ParquetRecordBatchReaderBuilder,
};
use ::parquet::basic::Compression as Codec;
use ::parquet::file::metadata::ParquetMetaData;
use arrow_array::{ArrayRef, RecordBatch, RecordBatchOptions, new_null_array};
use arrow_schema::{Field, Schema, SchemaRef};

use super::one_line;
use crate::Result;
use crate::error::Error;
use crate::io::{BatchSource, InputBatch, InputFormat, io_err};

/// Rows per record batch handed out (as many as a row group has, at most).
const BATCH_ROWS: usize = 1 << 16;

fn malformed(file: &str, reason: impl Into<String>) -> Error {
    Error::Malformed {
        file: file.to_owned(),
        reason: reason.into(),
    }
}

/// Open the Parquet file `path`: its footer is read and checked here (a bad magic, a
/// truncated or corrupt footer, a codec rigid does not read are [`Error::Malformed`] naming the
/// file, and the row group and column for a codec); the data when batches are asked for.
pub(crate) fn open(path: &str) -> Result<Box<dyn BatchSource>> {
    let file = File::open(path).map_err(io_err(path, "open"))?;
    let meta = ArrowReaderMetadata::load(&file, ArrowReaderOptions::new()).map_err(|e| {
        malformed(
            path,
            format!("not a readable Parquet file: {}", one_line(&e)),
        )
    })?;
    check_codecs(path, meta.metadata())?;
    let parquet = meta.metadata();
    let mut total = 0u64;
    for (g, rg) in parquet.row_groups().iter().enumerate() {
        let n = u64::try_from(rg.num_rows())
            .map_err(|_| malformed(path, format!("row group {g}: negative row count")))?;
        total = total
            .checked_add(n)
            .ok_or_else(|| malformed(path, "row count overflows"))?;
    }
    let schema = meta.schema().clone();
    Ok(Box::new(ParquetSource {
        file: path.to_owned(),
        handle: file,
        meta,
        full_schema: schema.clone(),
        schema,
        total,
        keep: None,
        current: None,
        next_group: 0,
        rows: 0,
        index: 0,
        failed: false,
    }))
}

/// The codecs rigid's Parquet reader decodes (the build's `parquet` features).
fn supported(c: Codec) -> bool {
    matches!(
        c,
        Codec::UNCOMPRESSED
            | Codec::SNAPPY
            | Codec::GZIP(_)
            | Codec::LZ4
            | Codec::LZ4_RAW
            | Codec::ZSTD(_)
    )
}

/// A codec's name in messages.
fn codec_name(c: Codec) -> &'static str {
    match c {
        Codec::UNCOMPRESSED => "none",
        Codec::SNAPPY => "snappy",
        Codec::GZIP(_) => "gzip",
        Codec::LZO => "lzo",
        Codec::BROTLI(_) => "brotli",
        Codec::LZ4 => "lz4 (Hadoop)",
        Codec::ZSTD(_) => "zstd",
        Codec::LZ4_RAW => "lz4",
    }
}

/// Refuse, before any data is read, a column chunk compressed with a codec the reader lacks
/// (brotli, LZO).
fn check_codecs(file: &str, meta: &ParquetMetaData) -> Result<()> {
    for (g, rg) in meta.row_groups().iter().enumerate() {
        for c in rg.columns() {
            if !supported(c.compression()) {
                return Err(malformed(
                    file,
                    format!(
                        "row group {g}, column '{}': compression {} is not read (rigid reads \
                         Parquet uncompressed, snappy, gzip, lz4 and zstd; CONVENTIONS.md, \
                         \"Files\")",
                        c.column_path().string(),
                        codec_name(c.compression())
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The reader of the row group being read.
struct Group {
    index: usize,
    reader: ParquetRecordBatchReader,
    /// Rows the footer gives the group, and rows read of it so far.
    expected: u64,
    read: u64,
}

/// One Parquet file read row group by row group (memory bounded by a row group's pages and a
/// batch), in record batches of up to [`BATCH_ROWS`] rows.
struct ParquetSource {
    file: String,
    handle: File,
    meta: ArrowReaderMetadata,
    /// The file's schema as read (before a projection).
    full_schema: SchemaRef,
    /// The schema of the batches handed out: the file's, with the fields not kept by a
    /// projection nullable (they come back all null).
    schema: SchemaRef,
    total: u64,
    keep: Option<Vec<usize>>,
    current: Option<Group>,
    next_group: usize,
    rows: u64,
    index: usize,
    failed: bool,
}

impl ParquetSource {
    fn fail(&mut self, e: Error) -> Error {
        self.failed = true;
        self.current = None;
        e
    }

    /// The reader of row group `g` (the kept columns only).
    fn group_reader(&self, g: usize) -> Result<ParquetRecordBatchReader> {
        let handle = self
            .handle
            .try_clone()
            .map_err(io_err(&self.file, "read"))?;
        let mut builder =
            ParquetRecordBatchReaderBuilder::new_with_metadata(handle, self.meta.clone())
                .with_batch_size(BATCH_ROWS)
                .with_row_groups(vec![g]);
        if let Some(keep) = &self.keep {
            // An empty projection still decodes the first column, for the row counts.
            let read: Vec<usize> = if keep.is_empty() {
                vec![0]
            } else {
                keep.clone()
            };
            builder =
                builder.with_projection(ProjectionMask::roots(self.meta.parquet_schema(), read));
        }
        builder
            .build()
            .map_err(|e| malformed(&self.file, format!("row group {g}: {}", one_line(&e))))
    }

    /// A decoded batch (of the kept columns) as a batch of the whole schema.
    fn widen(&self, b: RecordBatch) -> Result<RecordBatch> {
        let n = b.num_rows();
        let columns: Vec<ArrayRef> = match &self.keep {
            None => b.columns().to_vec(),
            Some(keep) => {
                let mut got = b.columns().iter();
                if keep.is_empty() {
                    got.next();
                }
                self.schema
                    .fields()
                    .iter()
                    .enumerate()
                    .map(|(i, f)| {
                        if keep.contains(&i) {
                            got.next().cloned().ok_or(())
                        } else {
                            Ok(new_null_array(f.data_type(), n))
                        }
                    })
                    .collect::<std::result::Result<_, ()>>()
                    .map_err(|()| malformed(&self.file, "a projected batch lacks columns"))?
            }
        };
        RecordBatch::try_new_with_options(
            self.schema.clone(),
            columns,
            &RecordBatchOptions::new().with_row_count(Some(n)),
        )
        .map_err(|e| malformed(&self.file, e.to_string().replace('\n', " ")))
    }
}

impl BatchSource for ParquetSource {
    fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    fn file_name(&self) -> &str {
        &self.file
    }

    fn format(&self) -> InputFormat {
        InputFormat::Parquet
    }

    fn total_rows(&self) -> Option<u64> {
        Some(self.total)
    }

    fn rows_read(&self) -> u64 {
        self.rows
    }

    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.failed {
            return Ok(None);
        }
        let groups = self.meta.metadata().num_row_groups();
        loop {
            let Some(group) = self.current.as_mut() else {
                if self.next_group >= groups {
                    return Ok(None);
                }
                let g = self.next_group;
                self.next_group += 1;
                let expected =
                    u64::try_from(self.meta.metadata().row_group(g).num_rows()).unwrap_or(0);
                if expected == 0 {
                    continue;
                }
                let reader = self.group_reader(g).map_err(|e| self.fail(e))?;
                self.current = Some(Group {
                    index: g,
                    reader,
                    expected,
                    read: 0,
                });
                continue;
            };
            let g = group.index;
            match group.reader.next() {
                Some(Ok(b)) => {
                    group.read += b.num_rows() as u64;
                    if group.read > group.expected {
                        let e = malformed(
                            &self.file,
                            format!(
                                "row group {g}: more rows than the {} of its metadata",
                                group.expected
                            ),
                        );
                        return Err(self.fail(e));
                    }
                    if b.num_rows() == 0 {
                        continue;
                    }
                    let batch = self.widen(b).map_err(|e| self.fail(e))?;
                    let out = InputBatch {
                        first_row: self.rows,
                        index: self.index,
                        part: 0,
                        batch,
                    };
                    self.rows += out.batch.num_rows() as u64;
                    self.index += 1;
                    return Ok(Some(out));
                }
                Some(Err(e)) => {
                    let e = malformed(
                        &self.file,
                        format!(
                            "row group {g}: cannot decode: {}",
                            e.to_string().replace('\n', " ")
                        ),
                    );
                    return Err(self.fail(e));
                }
                None => {
                    if group.read != group.expected {
                        let e = malformed(
                            &self.file,
                            format!(
                                "row group {g}: {} rows decoded of the {} of its metadata",
                                group.read, group.expected
                            ),
                        );
                        return Err(self.fail(e));
                    }
                    self.current = None;
                }
            }
        }
    }

    fn project(&mut self, keep: &[usize]) -> Result<()> {
        let n = self.full_schema.fields().len();
        if let Some(&i) = keep.iter().find(|&&i| i >= n) {
            return Err(Error::Shape {
                reason: format!("column {i} projected from a schema of {n} columns"),
            });
        }
        if self.rows > 0 || self.current.is_some() || n == 0 {
            return Ok(());
        }
        let mut keep: Vec<usize> = keep.to_vec();
        keep.sort_unstable();
        keep.dedup();
        if keep.len() == n {
            self.keep = None;
            self.schema = self.full_schema.clone();
            return Ok(());
        }
        let fields: Vec<Field> = self
            .full_schema
            .fields()
            .iter()
            .enumerate()
            .map(|(i, f)| {
                if keep.contains(&i) {
                    f.as_ref().clone()
                } else {
                    f.as_ref().clone().with_nullable(true)
                }
            })
            .collect();
        self.schema = Arc::new(Schema::new_with_metadata(
            fields,
            self.full_schema.metadata().clone(),
        ));
        self.keep = Some(keep);
        Ok(())
    }
}
