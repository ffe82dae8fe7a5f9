//! Datasets: a directory of files read as one input (as Spark and Ray write them), and the
//! directory a row-wise command writes for one, with one file per input file.

use std::path::{Path, PathBuf};

use std::sync::Arc;

use arrow_array::{RecordBatch, RecordBatchOptions};
use arrow_schema::{Schema, SchemaRef};

use crate::Result;
use crate::error::Error;

mod meta;

use super::atomic::{create_temp_dir, remove_temp_dir};
use super::output::output_err;
use super::source::{BatchSource, Reader};
use super::{InputBatch, InputFormat, OutputFormat, WriteOptions, Writer, io_err};

/// A directory of data files read one after another in file-name order (byte order of the
/// names), as one input with rows numbered over all of them. Files whose names start with `.`
/// or `_` (Spark's `_SUCCESS`, checksum files) are skipped; every other entry must be a file
/// rigid reads, each opened by its content, all with the same columns (names, types and
/// nullability, in order). A subdirectory (a `key=value` partition) is an error, never skipped.
struct Dataset {
    dir: String,
    files: Vec<String>,
    /// The first file's schema, which every file's columns must match.
    columns: SchemaRef,
    /// The schema of the batches handed out: [`Dataset::columns`], or after a projection the
    /// first file's projected schema (the kept fields as they are, the others as its reader
    /// hands them out).
    schema: SchemaRef,
    format: InputFormat,
    current: Option<(usize, Reader)>,
    next_file: usize,
    rows: u64,
    batches: usize,
    keep: Option<Vec<usize>>,
    failed: bool,
}

/// The data files of the dataset directory `dir`, in reading order.
///
/// # Errors
/// [`Error::Io`] when it cannot be listed; [`Error::Malformed`] for a subdirectory or no data
/// file at all.
pub fn dataset_files(dir: &str) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err(dir, "read"))? {
        let entry = entry.map_err(io_err(dir, "read"))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || name.starts_with('_') {
            continue;
        }
        let path = Path::new(dir).join(&name);
        if path.is_dir() {
            return Err(Error::Malformed {
                file: path.to_string_lossy().into_owned(),
                reason: "a subdirectory in a dataset: partitioned datasets (key=value \
                         directories) are not read; give the partition's directory itself"
                    .to_owned(),
            });
        }
        names.push(name);
    }
    names.sort();
    if names.is_empty() {
        return Err(Error::Malformed {
            file: dir.to_owned(),
            reason: "a directory without data files (names starting with '.' or '_' are \
                     skipped): not a dataset"
                .to_owned(),
        });
    }
    Ok(names
        .into_iter()
        .map(|n| Path::new(dir).join(n).to_string_lossy().into_owned())
        .collect())
}

/// Open the dataset directory `dir` ([`Dataset`]).
pub(crate) fn open(dir: &str) -> Result<Box<dyn BatchSource>> {
    let files = dataset_files(dir)?;
    let first = Reader::open(&files[0])?;
    if first.is_dataset() {
        return Err(Error::Malformed {
            file: files[0].clone(),
            reason: "a dataset inside a dataset".to_owned(),
        });
    }
    Ok(Box::new(Dataset {
        dir: dir.to_owned(),
        columns: first.schema(),
        schema: first.schema(),
        format: first.format(),
        current: Some((0, first)),
        next_file: 1,
        files,
        rows: 0,
        batches: 0,
        keep: None,
        failed: false,
    }))
}

/// Whether two schemas have the same columns (names, types, nullability, in order); metadata
/// may differ between the files of a dataset.
fn same_columns(a: &Schema, b: &Schema) -> bool {
    a.fields().len() == b.fields().len()
        && a.fields().iter().zip(b.fields().iter()).all(|(x, y)| {
            x.name() == y.name()
                && x.data_type() == y.data_type()
                && x.is_nullable() == y.is_nullable()
        })
}

impl Dataset {
    fn open_next(&mut self) -> Result<bool> {
        if self.next_file >= self.files.len() {
            return Ok(false);
        }
        let k = self.next_file;
        self.next_file += 1;
        let mut r = Reader::open(&self.files[k])?;
        if !same_columns(&r.schema(), &self.columns) {
            return Err(Error::Malformed {
                file: self.files[k].clone(),
                reason: format!(
                    "its columns differ from those of {} (the dataset's first file): every \
                     file of a dataset must have the same columns",
                    self.files[0]
                ),
            });
        }
        if let Some(keep) = &self.keep {
            r.project(keep)?;
        }
        self.current = Some((k, r));
        Ok(true)
    }
}

impl BatchSource for Dataset {
    fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }
    fn file_name(&self) -> &str {
        &self.dir
    }
    fn format(&self) -> InputFormat {
        self.format
    }
    fn total_rows(&self) -> Option<u64> {
        None
    }
    fn rows_read(&self) -> u64 {
        self.rows
    }
    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.failed {
            return Ok(None);
        }
        loop {
            let Some((part, reader)) = self.current.as_mut() else {
                return Ok(None);
            };
            let part = *part;
            match reader.next_batch() {
                Ok(Some(b)) => {
                    let item = InputBatch {
                        batch: b.batch,
                        first_row: self.rows,
                        index: self.batches,
                        part,
                    };
                    self.rows += item.batch.num_rows() as u64;
                    self.batches += 1;
                    return Ok(Some(item));
                }
                Ok(None) => {
                    self.current = None;
                    match self.open_next() {
                        Ok(true) => {}
                        Ok(false) => return Ok(None),
                        Err(e) => {
                            self.failed = true;
                            return Err(e);
                        }
                    }
                }
                Err(e) => {
                    self.failed = true;
                    return Err(e);
                }
            }
        }
    }
    fn project(&mut self, keep: &[usize]) -> Result<()> {
        if let Some((_, r)) = self.current.as_mut() {
            r.project(keep)?;
            self.schema = r.schema();
        }
        self.keep = Some(keep.to_vec());
        Ok(())
    }
    fn parts(&self) -> Vec<String> {
        self.files.clone()
    }
    fn is_dataset(&self) -> bool {
        true
    }
}

/// The output format for a file of input format `f` when nothing else says.
#[must_use]
pub fn same_format(f: InputFormat) -> OutputFormat {
    match f {
        InputFormat::File => OutputFormat::File,
        InputFormat::Stream => OutputFormat::Stream,
        InputFormat::Parquet => OutputFormat::Parquet,
        InputFormat::Las => OutputFormat::Las,
        InputFormat::Laz => OutputFormat::Laz,
        InputFormat::Tum => OutputFormat::Tum,
        InputFormat::Kitti => OutputFormat::Kitti,
    }
}

/// The directory OUT of a row-wise command over a dataset: one file per input file, named as
/// the input file with the output format's extension, written into a temporary directory
/// beside OUT and renamed to OUT when every file is complete (an error or a signal leaves no
/// OUT). OUT must not exist yet, or be an empty directory. Its format is `--format`, else
/// OUT's extension (`moved.parquet/`), else the input files' format.
///
/// Each file is written with its own input file's schema metadata (its LAS header and CRS,
/// its GeoParquet `geo`, …): the schema given is the command's output for the first file, and
/// what the command changed in that file's metadata is carried over to another file only where
/// it is known to hold there; otherwise that file is refused naming both files.
pub struct DatasetWriter {
    out: PathBuf,
    temp: Option<PathBuf>,
    names: Vec<PathBuf>,
    /// The input files.
    parts: Vec<String>,
    /// The schema of the first input file (read when a later part is opened).
    first_meta: Option<SchemaRef>,
    schema: SchemaRef,
    format: OutputFormat,
    compression: Option<super::Compression>,
    /// The part being written, its writer and its schema.
    current: Option<(usize, Writer, SchemaRef)>,
    next: usize,
}

impl std::fmt::Debug for DatasetWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DatasetWriter")
            .field("out", &self.out)
            .field("format", &self.format)
            .finish_non_exhaustive()
    }
}

impl DatasetWriter {
    /// The format of a dataset OUT ([`DatasetWriter`]), checked as a usage error before
    /// anything is read or created: OUT is not `-`, not a file, not a non-empty directory.
    ///
    /// # Errors
    /// [`Error::Output`].
    pub fn check_output(
        out: &str,
        format: Option<OutputFormat>,
        compression: Option<super::Compression>,
        input: InputFormat,
    ) -> Result<OutputFormat> {
        if out == "-" {
            return Err(output_err(
                "-",
                "a dataset (a directory input) is written as a directory, one file per input \
                 file, not to standard output; name an output directory",
            ));
        }
        let p = Path::new(out);
        if let Ok(m) = std::fs::metadata(p) {
            let empty_dir =
                m.is_dir() && std::fs::read_dir(p).is_ok_and(|mut d| d.next().is_none());
            if !empty_dir {
                return Err(output_err(
                    out,
                    "exists: a dataset output is a new directory (or an empty one); remove it \
                     or name another",
                ));
            }
        }
        let f = match format {
            Some(f) => f,
            None => p
                .extension()
                .and_then(|e| OutputFormat::from_extension(&e.to_string_lossy()))
                .unwrap_or(same_format(input)),
        };
        f.check_compression(out, compression)?;
        Ok(f)
    }

    /// Create the dataset OUT for batches of `schema`, one file per path of `parts` (the input
    /// dataset's files, [`Reader::parts`]).
    ///
    /// # Errors
    /// As [`DatasetWriter::check_output`]; [`Error::Io`] when the temporary directory cannot be
    /// created.
    pub fn create(
        out: &str,
        schema: &Schema,
        options: &WriteOptions<'_>,
        input: InputFormat,
        parts: &[String],
    ) -> Result<Self> {
        let format = Self::check_output(out, options.format, options.compression, input)?;
        let out_path = PathBuf::from(out);
        let temp = create_temp_dir(&out_path)?;
        let names = parts
            .iter()
            .map(|p| {
                let name = Path::new(p).file_stem().unwrap_or_default();
                let mut n = PathBuf::from(name);
                n.set_extension(format.extension());
                n
            })
            .collect();
        Ok(Self {
            out: out_path,
            temp: Some(temp),
            names,
            parts: parts.to_vec(),
            first_meta: None,
            schema: Arc::new(schema.clone()),
            format,
            compression: options.compression,
            current: None,
            next: 0,
        })
    }

    /// The schema of the output file of part `k`: the command's fields, with part `k`'s own
    /// metadata ([`meta::part_metadata`]).
    fn part_schema(&mut self, k: usize) -> Result<SchemaRef> {
        if k == 0 || self.parts.len() <= k {
            return Ok(self.schema.clone());
        }
        let first = match &self.first_meta {
            Some(m) => m,
            None => self
                .first_meta
                .insert(Reader::open(&self.parts[0])?.schema()),
        };
        let own = Reader::open(&self.parts[k])?.schema();
        // The output's fields carry the first file's field metadata: a part whose own differs
        // cannot be written faithfully.
        for f in own.fields() {
            if let Ok(f0) = first.field_with_name(f.name())
                && f0.metadata() != f.metadata()
            {
                return Err(meta::field_differs(
                    f.name(),
                    &self.parts[0],
                    &self.parts[k],
                ));
            }
        }
        let metadata = meta::part_metadata(
            self.schema.metadata(),
            first.metadata(),
            own.metadata(),
            &self.parts[0],
            &self.parts[k],
        )?;
        if metadata == *self.schema.metadata() {
            return Ok(self.schema.clone());
        }
        Ok(Arc::new(Schema::new_with_metadata(
            self.schema.fields().clone(),
            metadata,
        )))
    }

    fn open_part(&mut self, k: usize) -> Result<(Writer, SchemaRef)> {
        let schema = self.part_schema(k)?;
        let Some(temp) = &self.temp else {
            return Err(output_err(
                &self.out.to_string_lossy(),
                "write after finish",
            ));
        };
        let path = temp.join(&self.names[k]);
        let w = Writer::create(
            &path.to_string_lossy(),
            &schema,
            &WriteOptions {
                format: Some(self.format),
                compression: self.compression,
                inputs: &[],
            },
        )?;
        Ok((w, schema))
    }

    /// Finish the current file and every file before part `k` (empty parts get a file with
    /// the schema and no rows).
    fn advance_to(&mut self, k: usize) -> Result<()> {
        while self.next < k {
            let w = match self.current.take() {
                Some((i, w, _)) if i == self.next => w,
                other => {
                    self.current = other;
                    self.open_part(self.next)?.0
                }
            };
            w.finish()?;
            self.next += 1;
        }
        Ok(())
    }

    /// Write a batch of input part `part` (parts come in ascending order).
    ///
    /// # Errors
    /// As [`Writer::write`]; a part out of order or out of range is [`Error::Shape`].
    pub fn write(&mut self, part: usize, batch: &RecordBatch) -> Result<()> {
        if part >= self.names.len() || part < self.next {
            return Err(Error::Shape {
                reason: format!("dataset part {part} written out of order"),
            });
        }
        self.advance_to(part)?;
        if self.current.is_none() {
            let (w, schema) = self.open_part(part)?;
            self.current = Some((part, w, schema));
        }
        if let Some((_, w, schema)) = self.current.as_mut() {
            if Arc::ptr_eq(schema, &batch.schema())
                || schema.metadata() == batch.schema().metadata()
            {
                w.write(batch)?;
            } else {
                // The part's own metadata on the command's columns.
                let b = RecordBatch::try_new_with_options(
                    schema.clone(),
                    batch.columns().to_vec(),
                    &RecordBatchOptions::new().with_row_count(Some(batch.num_rows())),
                )
                .map_err(|e| Error::Shape {
                    reason: format!("{}: {e}", self.out.display()),
                })?;
                w.write(&b)?;
            }
        }
        Ok(())
    }

    /// Finish every file, then rename the temporary directory to OUT.
    ///
    /// # Errors
    /// As [`Writer::finish`]; [`Error::Io`] when the rename fails. Nothing is left behind on
    /// failure.
    pub fn finish(mut self) -> Result<()> {
        self.advance_to(self.names.len())?;
        let temp = self.temp.take().unwrap_or_default();
        if self.out.is_dir() {
            std::fs::remove_dir(&self.out).map_err(io_err(&self.out, "replace"))?;
        }
        let r = std::fs::rename(&temp, &self.out).map_err(io_err(&self.out, "rename"));
        remove_temp_dir(&temp, r.is_err());
        r
    }
}

impl Drop for DatasetWriter {
    fn drop(&mut self) {
        self.current = None;
        if let Some(temp) = self.temp.take() {
            remove_temp_dir(&temp, true);
        }
    }
}
