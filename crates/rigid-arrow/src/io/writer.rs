//! Atomic IPC output: [`IpcWriter`], over an [`OutputFile`].

use std::io::{BufWriter, IsTerminal, Write};
use std::path::Path;

use arrow_array::RecordBatch;
use arrow_ipc::writer::{FileWriter, StreamWriter};
use arrow_schema::Schema;

use crate::Result;

use super::atomic::{OutputFile, Writeback};
use super::output::{
    Compression, OutputFormat, directory_out, output_err, stdout_for_file_format, write_err,
    write_io_err,
};

type Sink = BufWriter<Box<dyn Write + Send>>;

enum WInner {
    File(FileWriter<BufWriter<Writeback>>),
    StreamFile(StreamWriter<BufWriter<Writeback>>),
    Stream(StreamWriter<Sink>),
    Done,
}

/// An IPC writer: a file OUT is written to a temporary file beside it and renamed over OUT
/// only by [`IpcWriter::finish`]; dropped without `finish`, the temporary file is removed. On
/// stdout (or any sink), dropping without `finish` leaves the stream without its end-of-stream
/// marker (the file format without its footer), so readers see it was cut short. Every write
/// failure is an [`Error::Write`](crate::Error::Write) naming OUT.
///
/// A file OUT is first resolved through its symlinks: the temporary file is written beside the
/// link's final target and renamed over that target, so the link stays a link and its target
/// is replaced atomically (a dangling link gets its target created). When the resolved OUT
/// exists and is not a regular file (a FIFO, a character device such as a terminal-less
/// `/dev/null`, a socket, `/dev/stdout` or `/dev/fd/N` on a pipe), it is opened for writing
/// and written directly, in the format its extension or the explicit choice gives: no
/// temporary file, no rename, so such an output is NOT atomic (an error or interrupt leaves
/// what was written, and the reader sees a stream without its end). A terminal is refused. A
/// directory OUT is an [`Error::Output`](crate::Error::Output) from [`IpcWriter::check_output`], before anything is
/// read or created.
pub struct IpcWriter {
    inner: WInner,
    name: String,
    out: Option<OutputFile>,
}

impl std::fmt::Debug for IpcWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IpcWriter")
            .field("name", &self.name)
            .field("out", &self.out)
            .finish_non_exhaustive()
    }
}

impl IpcWriter {
    /// Create the output `out` (`-` for stdout) for batches of `schema`, refusing any of
    /// `inputs` (paths; `-` is skipped) as OUT, in the format OUT's extension names
    /// ([`OutputFormat::resolve`]).
    ///
    /// # Errors
    /// As [`IpcWriter::create_as`].
    pub fn create(
        out: &str,
        schema: &Schema,
        compression: Compression,
        inputs: &[&str],
    ) -> Result<Self> {
        Self::create_as(out, None, schema, compression, inputs)
    }

    /// Check that `out` can be written in the format `explicit` or its extension names, before
    /// anything is read or created: [`OutputFormat::resolve`], that a file OUT is not a
    /// directory, and for `-` that stdout is not a terminal and, for the file format, an empty
    /// regular file. Returns the format.
    ///
    /// # Errors
    /// [`Error::Output`](crate::Error::Output) (a usage error).
    pub fn check_output(out: &str, explicit: Option<OutputFormat>) -> Result<OutputFormat> {
        let format = OutputFormat::resolve(out, explicit)?;
        if !matches!(format, OutputFormat::File | OutputFormat::Stream) {
            return Err(output_err(
                out,
                format!(
                    "{} is not Arrow IPC: write it with rigid_arrow::Writer",
                    format.title()
                ),
            ));
        }
        if out != "-" && std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
            return Err(directory_out(Path::new(out)));
        }
        if out == "-" {
            if std::io::stdout().is_terminal() {
                return Err(output_err(
                    "-",
                    "refusing to write binary Arrow data to a terminal; redirect stdout or \
                        name an output file",
                ));
            }
            if format == OutputFormat::File {
                stdout_for_file_format()?;
            }
        }
        Ok(format)
    }

    /// [`IpcWriter::create`] in the format `explicit` when given (else as OUT's extension
    /// says). A file OUT (resolved through its symlinks) is written to a temporary file beside
    /// it, renamed over it by [`IpcWriter::finish`]; an OUT that exists and is not a regular
    /// file (a FIFO, a device) is written directly, not atomically (see [`IpcWriter`]); `-`
    /// writes to stdout (the file format only when stdout is an empty regular file, see
    /// [`IpcWriter::check_output`]).
    ///
    /// # Errors
    /// [`Error::Output`](crate::Error::Output) as [`IpcWriter::check_output`] (nothing is created then), and for a
    /// directory or a terminal OUT; [`Error::SameFile`](crate::Error::SameFile) (also through a symlink);
    /// [`Error::Io`](crate::Error::Io) when the temporary file cannot be created or a special OUT cannot be
    /// opened; [`Error::Write`](crate::Error::Write) when the schema cannot be written.
    pub fn create_as(
        out: &str,
        explicit: Option<OutputFormat>,
        schema: &Schema,
        compression: Compression,
        inputs: &[&str],
    ) -> Result<Self> {
        let format = Self::check_output(out, explicit)?;
        let options = compression.options().map_err(write_err(out))?;
        if out == "-" {
            if format == OutputFormat::Stream {
                return Self::to_writer("-", Box::new(std::io::stdout()), schema, compression);
            }
            let buf =
                BufWriter::with_capacity(1 << 16, Writeback::new(stdout_for_file_format()?, false));
            return Ok(Self {
                inner: WInner::File(
                    FileWriter::try_new_with_options(buf, schema, options)
                        .map_err(write_err(out))?,
                ),
                name: out.to_owned(),
                out: None,
            });
        }
        let (file, handle) = OutputFile::create(out, inputs)?;
        // The temporary file's writeback starts as it is written (not a FIFO's or device's).
        let file = Writeback::new(file, handle.is_atomic());
        let mut w = Self {
            inner: WInner::Done,
            name: out.to_owned(),
            out: Some(handle),
        };
        let buf = BufWriter::with_capacity(1 << 16, file);
        w.inner = match format {
            OutputFormat::File => WInner::File(
                FileWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
            // check_output let only the two IPC formats through.
            _ => WInner::StreamFile(
                StreamWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
        };
        Ok(w)
    }

    /// Write the stream format to any sink (e.g. stdout), naming it `name` in messages.
    ///
    /// # Errors
    /// [`Error::Write`](crate::Error::Write) when the schema cannot be written.
    pub fn to_writer(
        name: &str,
        sink: Box<dyn Write + Send>,
        schema: &Schema,
        compression: Compression,
    ) -> Result<Self> {
        let options = compression.options().map_err(write_err(name))?;
        let buf: Sink = BufWriter::with_capacity(1 << 16, sink);
        let writer =
            StreamWriter::try_new_with_options(buf, schema, options).map_err(write_err(name))?;
        Ok(Self {
            inner: WInner::Stream(writer),
            name: name.to_owned(),
            out: None,
        })
    }

    /// For a signal handler (SIGINT, SIGTERM): remove the temporary file of every file writer
    /// still open in this process, then exit the process with status `code`, leaving no partial
    /// output. OUT is either untouched (a previous OUT stays as it was) or, when a writer had
    /// already renamed its complete file into place, the complete output; the lock it holds
    /// until the exit keeps any writer from creating, renaming or removing a temporary file
    /// meanwhile. Nothing else is cleaned up (destructors of other threads do not run); a
    /// stream on stdout is left without its end-of-stream marker.
    pub fn abandon_all_and_exit(code: i32) -> ! {
        super::atomic::abandon_all_and_exit(code)
    }

    /// Write one batch (its schema must be the writer's).
    ///
    /// # Errors
    /// [`Error::Write`](crate::Error::Write) naming OUT (a full disk, a file-size limit, a closed pipe, a batch of
    /// another schema).
    pub fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        let r = match &mut self.inner {
            WInner::File(w) => w.write(batch),
            WInner::StreamFile(w) => w.write(batch),
            WInner::Stream(w) => w.write(batch),
            WInner::Done => {
                return Err(write_io_err(&self.name)(std::io::Error::other(
                    "write after finish",
                )));
            }
        };
        r.map_err(write_err(&self.name))
    }

    /// Finish the output: the footer or end-of-stream marker, flush, and for a file OUT fsync
    /// and rename the temporary file over OUT.
    ///
    /// # Errors
    /// [`Error::Write`](crate::Error::Write) naming OUT when writing, flushing or syncing fails; [`Error::Io`](crate::Error::Io) when
    /// the rename fails. The temporary file is removed on failure.
    pub fn finish(mut self) -> Result<()> {
        let name = self.name.clone();
        let buf = match std::mem::replace(&mut self.inner, WInner::Done) {
            WInner::File(w) => w.into_inner().map_err(write_err(&name))?,
            WInner::StreamFile(w) => w.into_inner().map_err(write_err(&name))?,
            WInner::Stream(w) => {
                let mut sink = w.into_inner().map_err(write_err(&name))?;
                sink.flush().map_err(write_io_err(&name))?;
                return Ok(());
            }
            WInner::Done => return Ok(()),
        };
        let f = buf
            .into_inner()
            .map_err(|e| write_io_err(&name)(e.into_error()))?
            .into_inner();
        match self.out.take() {
            Some(handle) => handle.commit(f),
            None => Ok(()),
        }
    }
}

impl Drop for IpcWriter {
    fn drop(&mut self) {
        // Drop the writer first so its file handle is closed before the file goes.
        self.inner = WInner::Done;
        self.out = None;
    }
}

#[cfg(test)]
mod tests;
