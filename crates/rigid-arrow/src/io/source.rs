//! Format-neutral input: the [`BatchSource`] every input format implements, and [`Reader`],
//! which opens a path by what its bytes are (`CONVENTIONS.md`, "Files").

use std::fs::File;
use std::io::Read;
use std::path::Path;

use arrow_schema::SchemaRef;

use crate::Result;
use crate::error::Error;

use super::reader::read_prefix;
use super::{
    InputBatch, InputFormat, IpcReader, dataset, detect_format, io_err, las, parquet, text,
};

/// A streaming source of record batches: one input file (or dataset) in any format, its rows
/// numbered 0-based over the whole input.
pub trait BatchSource: Send {
    /// The schema of every batch.
    fn schema(&self) -> SchemaRef;
    /// The input's name as given (`-` for stdin).
    fn file_name(&self) -> &str;
    /// The input's format (a dataset gives the format of its files).
    fn format(&self) -> InputFormat;
    /// The number of rows of the whole input when known before reading it (an IPC file's
    /// footer, Parquet and LAS metadata), else `None`.
    fn total_rows(&self) -> Option<u64>;
    /// Rows handed out so far.
    fn rows_read(&self) -> u64;
    /// The next batch, or `None` at the end (also after an error).
    ///
    /// # Errors
    /// A malformed or truncated input, naming the file (and the batch, row group or chunk).
    fn next_batch(&mut self) -> Result<Option<InputBatch>>;
    /// Read only the top-level columns `keep` (0-based positions in [`BatchSource::schema`]);
    /// every other column comes back as an all-null array of its type, so the schema and the
    /// column positions stay as they were. A hint: a format that cannot skip columns (IPC, LAS,
    /// text) reads them all. Call it before the first [`BatchSource::next_batch`].
    ///
    /// # Errors
    /// A position out of range.
    fn project(&mut self, keep: &[usize]) -> Result<()> {
        let n = self.schema().fields().len();
        match keep.iter().find(|&&i| i >= n) {
            Some(&i) => Err(Error::Shape {
                reason: format!("column {i} projected from a schema of {n} columns"),
            }),
            None => Ok(()),
        }
    }
    /// The files of a dataset in reading order (an [`InputBatch::part`] indexes it); one entry,
    /// the input itself, otherwise.
    fn parts(&self) -> Vec<String> {
        vec![self.file_name().to_owned()]
    }
    /// Whether the input is a directory of files (a dataset), whose row-wise outputs are
    /// directories too.
    fn is_dataset(&self) -> bool {
        false
    }
}

/// An input of any format rigid reads, opened by what it is: a directory is a dataset of files
/// ([`InputFormat`] of each by its content), a file is Arrow IPC (file or stream), Parquet,
/// LAS/LAZ, or a TUM or KITTI trajectory, told apart by its first bytes (text by its
/// extension `.tum`/`.kitti`, or by the count of numbers on its first line). `-` is standard
/// input: IPC streams and files and text trajectories; Parquet, LAS and LAZ need seeking and
/// are refused there with a message saying so.
pub struct Reader {
    inner: Box<dyn BatchSource>,
}

impl std::fmt::Debug for Reader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reader")
            .field("file", &self.inner.file_name())
            .field("format", &self.inner.format())
            .finish_non_exhaustive()
    }
}

/// What a file's first bytes say it is, beyond IPC.
fn sniff(head: &[u8]) -> Option<InputFormat> {
    if head.starts_with(b"PAR1") {
        return Some(InputFormat::Parquet);
    }
    if head.starts_with(b"LASF") {
        return Some(InputFormat::Las);
    }
    detect_format(head)
}

/// The refusal of a format that needs seeking on standard input.
fn needs_seeking(format: InputFormat) -> Error {
    Error::Malformed {
        file: "-".to_owned(),
        reason: format!(
            "{} input needs seeking and cannot be read from standard input; name the file \
             instead (CONVENTIONS.md, \"Files\")",
            format.name()
        ),
    }
}

impl Reader {
    /// Open `path` (`-` for stdin, a directory for a dataset) and read its schema.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be opened or read; [`Error::Malformed`] when it is empty,
    /// of no format rigid reads, or inconsistent; the format reader's errors otherwise.
    pub fn open(path: &str) -> Result<Self> {
        if path == "-" {
            return Self::open_stdin();
        }
        let meta = std::fs::metadata(path).map_err(io_err(path, "open"))?;
        if meta.is_dir() {
            return Ok(Self::from_source(dataset::open(path)?));
        }
        if !meta.is_file() {
            // A FIFO or device: read sequentially, as standard input is.
            let file = File::open(path).map_err(io_err(path, "open"))?;
            return Self::open_sequential(path, Box::new(file));
        }
        let mut file = File::open(path).map_err(io_err(path, "open"))?;
        let mut head = [0u8; 8];
        let n = read_prefix(&mut file, &mut head).map_err(io_err(path, "read"))?;
        drop(file);
        let source: Box<dyn BatchSource> = match sniff(&head[..n]) {
            Some(InputFormat::File | InputFormat::Stream) => Box::new(IpcReader::open(path)?),
            Some(InputFormat::Parquet) => parquet::open(path)?,
            Some(InputFormat::Las | InputFormat::Laz) => las::open(path)?,
            _ => match text::open(path)? {
                Some(s) => s,
                None => return Err(unknown_format(path, n)),
            },
        };
        Ok(Self::from_source(source))
    }

    fn open_stdin() -> Result<Self> {
        Self::open_sequential("-", Box::new(std::io::stdin()))
    }

    /// A sequential input (stdin, a FIFO): IPC or text; Parquet and LAS/LAZ refused.
    fn open_sequential(name: &str, mut input: Box<dyn Read + Send>) -> Result<Self> {
        let mut head = [0u8; 8];
        let n = read_prefix(&mut input, &mut head).map_err(io_err(name, "read"))?;
        let rest: Box<dyn Read + Send> =
            Box::new(std::io::Cursor::new(head[..n].to_vec()).chain(input));
        match sniff(&head[..n]) {
            Some(f @ (InputFormat::Parquet | InputFormat::Las | InputFormat::Laz)) => {
                let mut e = needs_seeking(f);
                if let Error::Malformed { file, .. } = &mut e {
                    name.clone_into(file);
                }
                Err(e)
            }
            Some(InputFormat::File | InputFormat::Stream) => Ok(Self::from_source(Box::new(
                IpcReader::from_reader(name, rest)?,
            ))),
            _ => match text::from_reader(name, rest)? {
                Some(s) => Ok(Self::from_source(s)),
                None => Err(unknown_format(name, n)),
            },
        }
    }

    /// A reader over any [`BatchSource`].
    #[must_use]
    pub fn from_source(inner: Box<dyn BatchSource>) -> Self {
        Self { inner }
    }

    /// The schema of every batch.
    #[inline]
    #[must_use]
    pub fn schema(&self) -> SchemaRef {
        self.inner.schema()
    }

    /// The input's name as given (`-` for stdin).
    #[inline]
    #[must_use]
    pub fn file_name(&self) -> &str {
        self.inner.file_name()
    }

    /// The input's format.
    #[inline]
    #[must_use]
    pub fn format(&self) -> InputFormat {
        self.inner.format()
    }

    /// The number of rows of the whole input when known up front ([`BatchSource::total_rows`]).
    #[inline]
    #[must_use]
    pub fn total_rows(&self) -> Option<u64> {
        self.inner.total_rows()
    }

    /// Rows read so far.
    #[inline]
    #[must_use]
    pub fn rows_read(&self) -> u64 {
        self.inner.rows_read()
    }

    /// The next batch, or `None` at the end.
    ///
    /// # Errors
    /// As [`BatchSource::next_batch`].
    pub fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        self.inner.next_batch()
    }

    /// Read only the columns `keep` ([`BatchSource::project`]).
    ///
    /// # Errors
    /// As [`BatchSource::project`].
    pub fn project(&mut self, keep: &[usize]) -> Result<()> {
        self.inner.project(keep)
    }

    /// The files of a dataset in reading order ([`BatchSource::parts`]).
    #[must_use]
    pub fn parts(&self) -> Vec<String> {
        self.inner.parts()
    }

    /// Whether the input is a dataset directory ([`BatchSource::is_dataset`]).
    #[must_use]
    pub fn is_dataset(&self) -> bool {
        self.inner.is_dataset()
    }
}

impl Iterator for Reader {
    type Item = Result<InputBatch>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_batch().transpose()
    }
}

fn unknown_format(name: &str, n: usize) -> Error {
    Error::Malformed {
        file: name.to_owned(),
        reason: if n == 0 {
            "empty input: not an Arrow IPC, Parquet, LAS/LAZ, TUM or KITTI file".to_owned()
        } else {
            "not an Arrow IPC, Parquet, LAS/LAZ, TUM or KITTI file (CONVENTIONS.md, \"Files\")"
                .to_owned()
        },
    }
}

/// Whether `path` names a directory (a dataset input or output).
#[must_use]
pub fn is_directory(path: &str) -> bool {
    path != "-" && Path::new(path).is_dir()
}
