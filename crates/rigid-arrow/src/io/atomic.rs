//! Atomic file outputs: [`OutputFile`] (a temporary file beside OUT, renamed over it on
//! success), [`write_file_atomically`] for whole files, and the registry of live temporary
//! files that [`abandon_all_and_exit`] clears on a signal. Every format's writer builds on
//! [`OutputFile`], so every file OUT appears only on success (`CONVENTIONS.md`, "Files").

use std::ffi::OsStr;
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use crate::Result;
use crate::error::Error;

use super::io_err;
use super::output::{
    OutTarget, check_not_same, dir_and_name, output_err, resolve_out, write_io_err,
};

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary files of every live file writer of the process. A writer's file is created
/// and registered, renamed over OUT and unregistered, removed and unregistered, each under this
/// lock, so [`abandon_all_and_exit`] (which takes it and never gives it back) sees
/// every temporary file that exists and no writer can rename one into place after it.
static LIVE_TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, also after a panic in another thread while it held the lock (the list itself
/// is always consistent: every change is a single push or remove).
pub(super) fn live_temps() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE_TEMPS.lock().unwrap_or_else(PoisonError::into_inner)
}

fn unregister(live: &mut Vec<PathBuf>, temp: &Path) {
    if let Some(i) = live.iter().position(|p| p == temp) {
        live.swap_remove(i);
    }
}

/// Creates a new temporary entry beside the output `target` (in `dir`, named after
/// `file_name`) with `make` (a file or a directory) and registers it, both under the registry's
/// lock, so an interrupt cannot fall between the two.
fn create_registered<T>(
    dir: &Path,
    file_name: &OsStr,
    target: &Path,
    make: impl Fn(&Path) -> std::io::Result<T>,
) -> Result<(T, PathBuf)> {
    let mut live = live_temps();
    loop {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp = dir.join(format!(
            ".{}.tmp-{}-{n}",
            file_name.to_string_lossy(),
            std::process::id()
        ));
        match make(&temp) {
            Ok(made) => {
                live.push(temp.clone());
                return Ok((made, temp));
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

/// A new registered temporary file beside the output `target` ([`create_registered`]).
fn create_temp(dir: &Path, file_name: &OsStr, target: &Path) -> Result<(File, PathBuf)> {
    create_registered(dir, file_name, target, |temp| {
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(temp)
    })
}

/// Writes `bytes` to the file `path` atomically, for outputs that are not Arrow (a JSON
/// report, an SVG): a registered temporary file beside it (removed by
/// [`abandon_all_and_exit`] on an interrupt), fsync, then a rename over `path`; on any
/// failure the temporary file is removed and a previous `path` stays as it was. `path` is
/// resolved as an [`IpcWriter`](super::IpcWriter) OUT is: through its symlinks (the link's target is replaced),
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

/// For a signal handler (SIGINT, SIGTERM): remove the temporary file of every file output
/// still open in this process (every format), then exit the process with status `code`,
/// leaving no partial output. OUT is either untouched (a previous OUT stays as it was) or,
/// when a writer had already renamed its complete file into place, the complete output; the
/// lock held until the exit keeps any writer from creating, renaming or removing a temporary
/// file meanwhile. Nothing else is cleaned up (destructors of other threads do not run); a
/// stream on stdout is left without its end.
pub fn abandon_all_and_exit(code: i32) -> ! {
    let live = live_temps();
    for temp in live.iter() {
        if temp.is_dir() {
            let _ = std::fs::remove_dir_all(temp);
        } else {
            let _ = std::fs::remove_file(temp);
        }
    }
    // The guard lives until the process is gone.
    std::mem::forget(live);
    std::process::exit(code)
}

/// Creates and registers a new temporary directory beside `out` (a dataset OUT), removed by
/// [`abandon_all_and_exit`] on a signal.
pub(super) fn create_temp_dir(out: &Path) -> Result<PathBuf> {
    let (dir, file_name) = dir_and_name(out)?;
    Ok(create_registered(&dir, file_name, out, |temp| std::fs::create_dir(temp))?.1)
}

/// Unregisters a temporary directory of [`create_temp_dir`], removing it (and what it holds)
/// when `remove`.
pub(super) fn remove_temp_dir(temp: &Path, remove: bool) {
    let mut live = live_temps();
    if remove {
        let _ = std::fs::remove_dir_all(temp);
    }
    unregister(&mut live, temp);
}

/// A file OUT being written (never `-`): the file a writer writes to is a registered temporary
/// file beside OUT's final target (OUT resolved through its symlinks), renamed over it by
/// [`OutputFile::commit`]; dropped without `commit`, the temporary file is removed, so OUT
/// appears only complete and an earlier OUT stays as it was. An OUT that exists and is not a
/// regular file (a FIFO, a device) is opened and written directly: not atomic
/// ([`OutputFile::is_atomic`] is false), and a terminal is refused.
#[derive(Debug)]
pub struct OutputFile {
    name: String,
    target: Option<PathBuf>,
    temp: Option<PathBuf>,
}

impl OutputFile {
    /// Open the file OUT `out` for writing, refusing any of `inputs` (paths; `-` is skipped)
    /// as OUT. Returns the file to write and the handle that commits it.
    ///
    /// # Errors
    /// [`Error::SameFile`] (also through a symlink or hard link); [`Error::Output`] for a
    /// directory or a terminal; [`Error::Io`] when the temporary file cannot be created or a
    /// special OUT cannot be opened.
    pub fn create(out: &str, inputs: &[&str]) -> Result<(File, Self)> {
        let out_path = PathBuf::from(out);
        for input in inputs.iter().filter(|i| **i != "-") {
            check_not_same(Path::new(input), &out_path)?;
        }
        let mut handle = Self {
            name: out.to_owned(),
            target: None,
            temp: None,
        };
        let file = match resolve_out(&out_path)? {
            OutTarget::Direct(f) => {
                if f.is_terminal() {
                    return Err(output_err(
                        out,
                        "refusing to write binary data to a terminal; name an output file or \
                            redirect",
                    ));
                }
                f
            }
            OutTarget::Replace(target) => {
                let (dir, file_name) = dir_and_name(&target)?;
                let (file, temp) = create_temp(&dir, file_name, &out_path)?;
                handle.target = Some(target);
                handle.temp = Some(temp);
                file
            }
        };
        Ok((file, handle))
    }

    /// OUT as given.
    #[inline]
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The temporary file being written, while there is one.
    #[cfg(test)]
    pub(crate) fn temp_path(&self) -> Option<PathBuf> {
        self.temp.clone()
    }

    /// Whether OUT is replaced atomically (false for a FIFO or device written directly).
    #[inline]
    #[must_use]
    pub fn is_atomic(&self) -> bool {
        self.temp.is_some()
    }

    /// Finish OUT with the (flushed) file written through: fsync and rename the temporary file
    /// over OUT (nothing more for a special file written directly).
    ///
    /// # Errors
    /// [`Error::Write`] when the sync fails, [`Error::Io`] when the rename fails; the temporary
    /// file is removed then.
    pub fn commit(mut self, file: File) -> Result<()> {
        if let (Some(temp), Some(target)) = (self.temp.as_ref(), self.target.as_ref()) {
            file.sync_all().map_err(write_io_err(&self.name))?;
            drop(file);
            let mut live = live_temps();
            std::fs::rename(temp, target).map_err(io_err(target, "rename"))?;
            unregister(&mut live, temp);
            self.temp = None;
        }
        Ok(())
    }
}

/// Bytes written between two starts of writeback in [`Writeback`]: large enough that the
/// system call is rare (one per 8 MiB), small enough that the disk starts early.
pub(crate) const WRITEBACK_STEP: u64 = 8 << 20;

/// The temporary file of an atomic OUT, written through: every [`WRITEBACK_STEP`] bytes it asks
/// the kernel to start writing what was written since the last start to the disk (on Linux
/// `sync_file_range(SYNC_FILE_RANGE_WRITE)`, which queues the pages and does not wait), so the
/// disk works while the command still reads and computes and the fsync of
/// [`OutputFile::commit`] waits only for the last pages. Durability is unchanged: the commit's
/// fsync is still what makes OUT durable, and reports any write error (the writeback start is a
/// hint, its own failure is not an error). Elsewhere than Linux a plain file.
#[derive(Debug)]
pub(crate) struct Writeback {
    file: File,
    /// Bytes written.
    written: u64,
    /// Bytes whose writeback was started.
    started: u64,
    /// Whether writeback is started at all (not for a FIFO or device written directly).
    enabled: bool,
}

impl Writeback {
    /// `file` (a regular file just created, written from its start), its writeback started
    /// every [`WRITEBACK_STEP`] bytes when `enabled` (the temporary file of an atomic OUT;
    /// not a FIFO or device, where it means nothing).
    pub(crate) fn new(file: File, enabled: bool) -> Self {
        Self {
            file,
            written: 0,
            started: 0,
            enabled,
        }
    }

    /// The file, to commit.
    pub(crate) fn into_inner(self) -> File {
        self.file
    }

    /// Bytes whose writeback was started so far.
    #[cfg(test)]
    pub(crate) fn started(&self) -> u64 {
        self.started
    }

    /// Start writing back the bytes from `started` to `written`.
    fn start_writeback(&mut self) {
        #[cfg(target_os = "linux")]
        {
            use std::os::fd::AsRawFd;
            let (Ok(offset), Ok(len)) = (
                i64::try_from(self.started),
                i64::try_from(self.written - self.started),
            ) else {
                return;
            };
            // SAFETY: sync_file_range takes a file descriptor and two integers and touches no
            // memory of this process; the descriptor is `self.file`'s, open for writing for as
            // long as `self` lives. Its result is ignored on purpose: it only starts writeback
            // early, and any I/O error is reported by the fsync of `OutputFile::commit`.
            let _ = unsafe {
                libc::sync_file_range(
                    self.file.as_raw_fd(),
                    offset,
                    len,
                    libc::SYNC_FILE_RANGE_WRITE,
                )
            };
        }
        self.started = self.written;
    }
}

impl Write for Writeback {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        self.written += n as u64;
        if self.enabled && self.written - self.started >= WRITEBACK_STEP {
            self.start_writeback();
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if let Some(temp) = self.temp.take() {
            let mut live = live_temps();
            let _ = std::fs::remove_file(&temp);
            unregister(&mut live, &temp);
        }
    }
}

#[cfg(test)]
mod writeback_tests {
    use super::*;

    /// The writeback of an atomic OUT's temporary file is started every `WRITEBACK_STEP` bytes
    /// (not for a file written directly), and what is written is the file's content.
    #[test]
    fn writeback_starts_every_step_and_keeps_the_bytes() {
        let dir = std::env::temp_dir().join(format!("rigid-writeback-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let chunk: Vec<u8> = (0..1 << 20).map(|i| (i % 251) as u8).collect();
        let steps = WRITEBACK_STEP / (1 << 20);
        for enabled in [true, false] {
            let path = dir.join(format!("out-{enabled}"));
            let mut w = Writeback::new(File::create(&path).unwrap(), enabled);
            for i in 0..2 * steps + 3 {
                w.write_all(&chunk).unwrap();
                let want = if enabled {
                    (i + 1) / steps * WRITEBACK_STEP
                } else {
                    0
                };
                assert_eq!(w.started(), want, "after {} MiB", i + 1);
            }
            w.flush().unwrap();
            let f = w.into_inner();
            f.sync_all().unwrap();
            drop(f);
            let back = std::fs::read(&path).unwrap();
            assert_eq!(back.len() as u64, (2 * steps + 3) << 20);
            assert!(back.chunks(1 << 20).all(|c| c == &chunk[..]));
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
