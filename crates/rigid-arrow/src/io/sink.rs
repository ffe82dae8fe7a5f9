//! Format-neutral output: the [`BatchSink`] every output format implements, and [`Writer`],
//! which creates OUT in the format `--format` or OUT's extension names (`CONVENTIONS.md`,
//! "Files").

use arrow_array::RecordBatch;
use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::output::output_err;
use super::{Compression, IpcWriter, OutputFormat, las, parquet, text};

/// A streaming sink of record batches: one output in one format. A file OUT appears only when
/// [`BatchSink::finish`] succeeds (every format writes through an
/// [`OutputFile`](super::OutputFile)); dropped unfinished, it leaves no file.
pub trait BatchSink: Send {
    /// Write one batch (its schema must be the sink's).
    ///
    /// # Errors
    /// [`Error::Write`] naming OUT; [`Error::Unrepresentable`] for a value the format cannot hold.
    fn write(&mut self, batch: &RecordBatch) -> Result<()>;
    /// Finish the output (footer, header update, fsync, rename into place).
    ///
    /// # Errors
    /// [`Error::Write`] or [`Error::Io`] naming OUT; nothing is left behind on failure.
    fn finish(self: Box<Self>) -> Result<()>;
}

impl BatchSink for IpcWriter {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        IpcWriter::write(self, batch)
    }
    fn finish(self: Box<Self>) -> Result<()> {
        IpcWriter::finish(*self)
    }
}

/// How an output is written: its format (`None`: OUT's extension), its compression (`None`:
/// the format's default), and the inputs OUT must not overwrite.
#[derive(Clone, Copy, Debug, Default)]
pub struct WriteOptions<'a> {
    /// `--format`.
    pub format: Option<OutputFormat>,
    /// `--compression`.
    pub compression: Option<Compression>,
    /// Paths OUT must not name (`-` is skipped).
    pub inputs: &'a [&'a str],
}

/// An output of any format rigid writes ([`OutputFormat`]).
pub struct Writer {
    inner: Box<dyn BatchSink>,
    format: OutputFormat,
}

impl std::fmt::Debug for Writer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Writer")
            .field("format", &self.format)
            .finish_non_exhaustive()
    }
}

impl Writer {
    /// Check, before anything is read or created, that `out` can be written in the format
    /// `format` or its extension names, with `compression`: the format resolves
    /// ([`OutputFormat::resolve`]), the format takes the compression
    /// ([`OutputFormat::check_compression`]), a file OUT is not a directory, and stdout can take
    /// the format. Returns the format.
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error).
    pub fn check_output(
        out: &str,
        format: Option<OutputFormat>,
        compression: Option<Compression>,
    ) -> Result<OutputFormat> {
        let f = OutputFormat::resolve(out, format)?;
        f.check_compression(out, compression)?;
        match f {
            OutputFormat::File | OutputFormat::Stream => IpcWriter::check_output(out, Some(f)),
            _ => {
                if out != "-" && std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
                    return Err(super::output::directory_out(std::path::Path::new(out)));
                }
                if out == "-" && !f.streams() {
                    return Err(output_err(
                        "-",
                        format!(
                            "{} output needs seeking and cannot go to standard output; name an \
                             output file",
                            f.title()
                        ),
                    ));
                }
                if out == "-" && std::io::IsTerminal::is_terminal(&std::io::stdout()) && f.binary()
                {
                    return Err(output_err(
                        "-",
                        "refusing to write binary data to a terminal; redirect stdout or name \
                         an output file",
                    ));
                }
                Ok(f)
            }
        }
    }

    /// Create OUT (`-` for stdout) for batches of `schema`.
    ///
    /// # Errors
    /// As [`Writer::check_output`], then the format writer's: [`Error::SameFile`],
    /// [`Error::Io`], [`Error::Write`], or a schema the format cannot hold.
    pub fn create(out: &str, schema: &Schema, options: &WriteOptions<'_>) -> Result<Self> {
        let format = Self::check_output(out, options.format, options.compression)?;
        let inner: Box<dyn BatchSink> = match format {
            OutputFormat::File | OutputFormat::Stream => Box::new(IpcWriter::create_as(
                out,
                Some(format),
                schema,
                options.compression.unwrap_or(Compression::None),
                options.inputs,
            )?),
            OutputFormat::Parquet => {
                parquet::create(out, schema, options.compression, options.inputs)?
            }
            OutputFormat::Las | OutputFormat::Laz => {
                las::create(out, schema, format == OutputFormat::Laz, options.inputs)?
            }
            OutputFormat::Tum | OutputFormat::Kitti => {
                text::create(out, schema, format, options.inputs)?
            }
        };
        Ok(Self { inner, format })
    }

    /// A writer over any [`BatchSink`] (an in-memory
    /// [`MemorySink`](super::memory::MemorySink)); its [`Writer::format`] is
    /// [`OutputFormat::Stream`], a stream of Arrow record batches.
    #[must_use]
    pub fn from_sink(inner: Box<dyn BatchSink>) -> Self {
        Self {
            inner,
            format: OutputFormat::Stream,
        }
    }

    /// The format being written.
    #[inline]
    #[must_use]
    pub fn format(&self) -> OutputFormat {
        self.format
    }

    /// Write one batch.
    ///
    /// # Errors
    /// As [`BatchSink::write`].
    pub fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        self.inner.write(batch)
    }

    /// Finish OUT.
    ///
    /// # Errors
    /// As [`BatchSink::finish`].
    pub fn finish(self) -> Result<()> {
        self.inner.finish()
    }
}

/// [`Error::Unrepresentable`]: OUT's format cannot hold what a batch has.
pub(crate) fn cannot_hold(out: &str, reason: impl Into<String>) -> Error {
    Error::Unrepresentable {
        file: out.to_owned(),
        reason: reason.into(),
    }
}
