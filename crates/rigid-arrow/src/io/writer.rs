//! Atomic IPC output: [`IpcWriter`], the registry of live temporary files and
//! [`write_file_atomically`].

use std::ffi::OsStr;
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use arrow_array::RecordBatch;
use arrow_ipc::writer::{FileWriter, StreamWriter};
use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::io_err;
use super::output::{
    Compression, OutTarget, OutputFormat, check_not_same, dir_and_name, directory_out, output_err,
    resolve_out, stdout_for_file_format, write_err, write_io_err,
};

type Sink = BufWriter<Box<dyn Write + Send>>;

enum WInner {
    File(FileWriter<BufWriter<File>>),
    StreamFile(StreamWriter<BufWriter<File>>),
    Stream(StreamWriter<Sink>),
    Done,
}

/// An IPC writer: a file OUT is written to a temporary file beside it and renamed over OUT
/// only by [`IpcWriter::finish`]; dropped without `finish`, the temporary file is removed. On
/// stdout (or any sink), dropping without `finish` leaves the stream without its end-of-stream
/// marker (the file format without its footer), so readers see it was cut short. Every write
/// failure is an [`Error::Write`] naming OUT.
///
/// A file OUT is first resolved through its symlinks: the temporary file is written beside the
/// link's final target and renamed over that target, so the link stays a link and its target
/// is replaced atomically (a dangling link gets its target created). When the resolved OUT
/// exists and is not a regular file (a FIFO, a character device such as a terminal-less
/// `/dev/null`, a socket, `/dev/stdout` or `/dev/fd/N` on a pipe), it is opened for writing
/// and written directly, in the format its extension or the explicit choice gives: no
/// temporary file, no rename, so such an output is NOT atomic (an error or interrupt leaves
/// what was written, and the reader sees a stream without its end). A terminal is refused. A
/// directory OUT is an [`Error::Output`] from [`IpcWriter::check_output`], before anything is
/// read or created.
pub struct IpcWriter {
    inner: WInner,
    name: String,
    target: Option<PathBuf>,
    temp: Option<PathBuf>,
}

impl std::fmt::Debug for IpcWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IpcWriter")
            .field("name", &self.name)
            .field("temp", &self.temp)
            .finish_non_exhaustive()
    }
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary files of every live file writer of the process. A writer's file is created
/// and registered, renamed over OUT and unregistered, removed and unregistered, each under this
/// lock, so [`IpcWriter::abandon_all_and_exit`] (which takes it and never gives it back) sees
/// every temporary file that exists and no writer can rename one into place after it.
static LIVE_TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, also after a panic in another thread while it held the lock (the list itself
/// is always consistent: every change is a single push or remove).
fn live_temps() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE_TEMPS.lock().unwrap_or_else(PoisonError::into_inner)
}

fn unregister(live: &mut Vec<PathBuf>, temp: &Path) {
    if let Some(i) = live.iter().position(|p| p == temp) {
        live.swap_remove(i);
    }
}

/// Creates a new temporary file beside the output `target` (in `dir`, named after `file_name`)
/// and registers it, both under the registry's lock, so an interrupt cannot fall between the
/// two.
fn create_temp(dir: &Path, file_name: &OsStr, target: &Path) -> Result<(File, PathBuf)> {
    let mut live = live_temps();
    loop {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp = dir.join(format!(
            ".{}.tmp-{}-{n}",
            file_name.to_string_lossy(),
            std::process::id()
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(f) => {
                live.push(temp.clone());
                return Ok((f, temp));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(source) => {
                return Err(Error::Io {
                    path: target.to_owned(),
                    op: "create",
                    source,
                });
            }
        }
    }
}

/// Writes `bytes` to the file `path` atomically, for outputs that are not Arrow (a JSON
/// report, an SVG): a registered temporary file beside it (removed by
/// [`IpcWriter::abandon_all_and_exit`] on an interrupt), fsync, then a rename over `path`; on any
/// failure the temporary file is removed and a previous `path` stays as it was. `path` is
/// resolved as an [`IpcWriter`] OUT is: through its symlinks (the link's target is replaced),
/// and a FIFO or device is written directly (not atomically).
///
/// # Errors
/// [`Error::Output`] for a directory; [`Error::Io`] naming `path` (create, open, write,
/// rename).
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let target = match resolve_out(path)? {
        OutTarget::Replace(target) => target,
        OutTarget::Direct(mut f) => {
            return f
                .write_all(bytes)
                .and_then(|()| f.flush())
                .map_err(io_err(path, "write"));
        }
    };
    let (dir, file_name) = dir_and_name(&target)?;
    let (mut file, temp) = create_temp(&dir, file_name, path)?;
    let written = file
        .write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(io_err(path, "write"));
    drop(file);
    let mut live = live_temps();
    let result =
        written.and_then(|()| std::fs::rename(&temp, &target).map_err(io_err(path, "rename")));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    unregister(&mut live, &temp);
    result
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
    /// [`Error::Output`] (a usage error).
    pub fn check_output(out: &str, explicit: Option<OutputFormat>) -> Result<OutputFormat> {
        let format = OutputFormat::resolve(out, explicit)?;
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
    /// [`Error::Output`] as [`IpcWriter::check_output`] (nothing is created then), and for a
    /// directory or a terminal OUT; [`Error::SameFile`] (also through a symlink);
    /// [`Error::Io`] when the temporary file cannot be created or a special OUT cannot be
    /// opened; [`Error::Write`] when the schema cannot be written.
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
            let buf = BufWriter::with_capacity(1 << 16, stdout_for_file_format()?);
            return Ok(Self {
                inner: WInner::File(
                    FileWriter::try_new_with_options(buf, schema, options)
                        .map_err(write_err(out))?,
                ),
                name: out.to_owned(),
                target: None,
                temp: None,
            });
        }
        let out_path = PathBuf::from(out);
        for input in inputs.iter().filter(|i| **i != "-") {
            check_not_same(Path::new(input), &out_path)?;
        }
        let mut w = Self {
            inner: WInner::Done,
            name: out.to_owned(),
            target: None,
            temp: None,
        };
        let file = match resolve_out(&out_path)? {
            OutTarget::Direct(f) => {
                if f.is_terminal() {
                    return Err(output_err(
                        out,
                        "refusing to write binary Arrow data to a terminal; name an output \
                            file or redirect",
                    ));
                }
                f
            }
            OutTarget::Replace(target) => {
                let (dir, file_name) = dir_and_name(&target)?;
                let (file, temp) = create_temp(&dir, file_name, &out_path)?;
                w.target = Some(target);
                w.temp = Some(temp);
                file
            }
        };
        let buf = BufWriter::with_capacity(1 << 16, file);
        w.inner = match format {
            OutputFormat::File => WInner::File(
                FileWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
            OutputFormat::Stream => WInner::StreamFile(
                StreamWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
        };
        Ok(w)
    }

    /// Write the stream format to any sink (e.g. stdout), naming it `name` in messages.
    ///
    /// # Errors
    /// [`Error::Write`] when the schema cannot be written.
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
            target: None,
            temp: None,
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
        let live = live_temps();
        for temp in live.iter() {
            let _ = std::fs::remove_file(temp);
        }
        // The guard lives until the process is gone.
        std::mem::forget(live);
        std::process::exit(code)
    }

    /// Write one batch (its schema must be the writer's).
    ///
    /// # Errors
    /// [`Error::Write`] naming OUT (a full disk, a file-size limit, a closed pipe, a batch of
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
    /// [`Error::Write`] naming OUT when writing, flushing or syncing fails; [`Error::Io`] when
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
            .map_err(|e| write_io_err(&name)(e.into_error()))?;
        if let (Some(temp), Some(target)) = (self.temp.as_ref(), self.target.as_ref()) {
            f.sync_all().map_err(write_io_err(&name))?;
            drop(f);
            let mut live = live_temps();
            std::fs::rename(temp, target).map_err(io_err(target, "rename"))?;
            unregister(&mut live, temp);
            self.temp = None;
        }
        Ok(())
    }
}

impl Drop for IpcWriter {
    fn drop(&mut self) {
        // Drop the writer first so its file handle is closed before the file goes.
        self.inner = WInner::Done;
        if let Some(temp) = self.temp.take() {
            let mut live = live_temps();
            let _ = std::fs::remove_file(&temp);
            unregister(&mut live, &temp);
        }
    }
}

#[cfg(test)]
mod tests;
