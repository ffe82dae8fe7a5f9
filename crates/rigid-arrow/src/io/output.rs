//! What an output is written as and where: compression, [`OutputFormat`] from `--format` or
//! OUT's extension, the checks of stdout and OUT, and the resolution of a file OUT through its
//! symlinks.

use std::ffi::OsStr;
use std::fs::File;
use std::io::Seek;
use std::path::{Path, PathBuf};

use arrow_ipc::CompressionType;
use arrow_ipc::writer::IpcWriteOptions;
use arrow_schema::ArrowError;

use crate::Result;
use crate::error::Error;

use super::io_err;

/// Compression of output record batches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed (the default).
    #[default]
    None,
    /// LZ4 frame.
    Lz4,
    /// Zstandard.
    Zstd,
}

impl Compression {
    /// Parse `none`, `lz4` or `zstd`.
    #[inline]
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Compression::None),
            "lz4" => Some(Compression::Lz4),
            "zstd" => Some(Compression::Zstd),
            _ => None,
        }
    }

    pub(super) fn options(self) -> std::result::Result<IpcWriteOptions, ArrowError> {
        let kind = match self {
            Compression::None => None,
            Compression::Lz4 => Some(CompressionType::LZ4_FRAME),
            Compression::Zstd => Some(CompressionType::ZSTD),
        };
        IpcWriteOptions::default().try_with_compression(kind)
    }
}

/// The format an output is written in.
///
/// Chosen by [`OutputFormat::resolve`] from an explicit choice or OUT's extension (the table
/// [`OutputFormat::EXTENSIONS`]); a format to come is a new variant here and a row there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// The IPC file format (Feather v2): what `pyarrow.ipc.open_file`, `polars.read_ipc` and
    /// arrow-ipc's `FileReader` read.
    File,
    /// The IPC stream format: what `pyarrow.ipc.open_stream` reads; the only format a pipe can
    /// carry.
    Stream,
}

/// What an OUT extension stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputExtension {
    /// A format [`IpcWriter`](super::IpcWriter) writes.
    Written(OutputFormat),
    /// A format that will be written later (its name, for the message).
    NotYet(&'static str),
}

impl OutputFormat {
    /// The known OUT extensions (without the dot, matched ignoring ASCII case) and what they
    /// stand for.
    pub const EXTENSIONS: &'static [(&'static str, OutputExtension)] = &[
        ("arrow", OutputExtension::Written(OutputFormat::File)),
        ("feather", OutputExtension::Written(OutputFormat::File)),
        ("ipc", OutputExtension::Written(OutputFormat::File)),
        ("arrows", OutputExtension::Written(OutputFormat::Stream)),
        ("parquet", OutputExtension::NotYet("Parquet")),
        ("las", OutputExtension::NotYet("LAS")),
        ("laz", OutputExtension::NotYet("LAZ")),
        ("tum", OutputExtension::NotYet("TUM trajectory")),
        ("kitti", OutputExtension::NotYet("KITTI trajectory")),
    ];

    /// The name of the format as `--format` takes it (`file`, `stream`).
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::File => "file",
            OutputFormat::Stream => "stream",
        }
    }

    /// The format of the output `out`: `explicit` when given (`--format`), else the stream
    /// format for `-` (stdout), else the format of OUT's extension in
    /// [`OutputFormat::EXTENSIONS`]. Touches nothing (no file is read or created).
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error) when there is no explicit format and OUT has no
    /// extension, an unknown one, or one of a format not written yet; the message names OUT,
    /// the known extensions and `--format`.
    pub fn resolve(out: &str, explicit: Option<OutputFormat>) -> Result<Self> {
        if let Some(f) = explicit {
            return Ok(f);
        }
        if out == "-" {
            return Ok(OutputFormat::Stream);
        }
        let ext = Path::new(out).extension().map(OsStr::to_string_lossy);
        let found = ext.as_deref().and_then(|e| {
            Self::EXTENSIONS
                .iter()
                .find(|(k, _)| k.eq_ignore_ascii_case(e))
                .map(|(_, v)| *v)
        });
        let what = match (found, ext.as_deref()) {
            (Some(OutputExtension::Written(f)), _) => return Ok(f),
            (Some(OutputExtension::NotYet(name)), _) => {
                format!("{name} output is not supported yet")
            }
            (None, Some(e)) => format!("unknown output extension '.{e}'"),
            (None, None) => "no extension to tell the output format from".to_owned(),
        };
        Err(Error::Output {
            file: out.to_owned(),
            reason: format!(
                "{what}; use the extension {}, or --format file|stream",
                Self::written_extensions()
            ),
        })
    }

    /// `.arrow, .feather or .ipc (IPC file) or .arrows (IPC stream)`, from the table.
    fn written_extensions() -> String {
        let list = |format: OutputFormat| {
            let exts: Vec<String> = Self::EXTENSIONS
                .iter()
                .filter(|(_, v)| *v == OutputExtension::Written(format))
                .map(|(k, _)| format!(".{k}"))
                .collect();
            match exts.split_last() {
                Some((last, [])) => last.clone(),
                Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                None => String::new(),
            }
        };
        format!(
            "{} (IPC file) or {} (IPC stream)",
            list(OutputFormat::File),
            list(OutputFormat::Stream)
        )
    }
}

pub(super) fn output_err(file: &str, reason: impl Into<String>) -> Error {
    Error::Output {
        file: file.to_owned(),
        reason: reason.into(),
    }
}

/// A write error naming the output; arrow-ipc's I/O errors are unwrapped to the
/// `std::io::Error` inside.
pub(super) fn write_err(file: &str) -> impl FnOnce(ArrowError) -> Error + '_ {
    move |e| Error::Write {
        file: file.to_owned(),
        source: match e {
            ArrowError::IoError(_, source) => source,
            other => std::io::Error::other(other.to_string()),
        },
    }
}

pub(super) fn write_io_err(file: &str) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        file: file.to_owned(),
        source,
    }
}

/// Stdout as a file of its own (a duplicate of descriptor 1, sharing its offset), to ask what
/// it is and to write the IPC file format there.
#[cfg(unix)]
fn stdout_file() -> std::io::Result<File> {
    use std::os::fd::AsFd;
    Ok(File::from(std::io::stdout().as_fd().try_clone_to_owned()?))
}

#[cfg(not(unix))]
fn stdout_file() -> std::io::Result<File> {
    Err(std::io::Error::new(
        std::io::ErrorKind::Unsupported,
        "stdout as a file",
    ))
}

/// Stdout, checked for the IPC file format: a regular file, empty and at its start (the file
/// format must begin the file for file readers to find its magic and footer).
pub(super) fn stdout_for_file_format() -> Result<File> {
    let not_a_file = || {
        output_err(
            "-",
            "the IPC file format (--format file) on stdout needs stdout redirected into a \
                regular file (`> out.arrow`), not a pipe or a terminal; write the stream format \
                there (--format stream) or name an output file",
        )
    };
    let mut f = stdout_file().map_err(|_| not_a_file())?;
    let meta = f.metadata().map_err(|_| not_a_file())?;
    if !meta.is_file() {
        return Err(not_a_file());
    }
    let at = f.stream_position().map_err(|_| not_a_file())?;
    if at != 0 || meta.len() != 0 {
        return Err(output_err(
            "-",
            format!(
                "the IPC file format (--format file) on stdout needs an empty file, but \
                    stdout is a file of {} bytes (at byte {at}); redirect with `>`, or name an \
                    output file",
                meta.len()
            ),
        ));
    }
    Ok(f)
}

/// Refuse `output` when it names the same file as `input` (by canonical path, or by device and
/// inode, which also catches hard links).
///
/// # Errors
/// [`Error::SameFile`].
pub(super) fn check_not_same(input: &Path, output: &Path) -> Result<()> {
    let same_file = || Error::SameFile {
        input: input.to_owned(),
        output: output.to_owned(),
    };
    let (Ok(a), Ok(b)) = (std::fs::metadata(input), std::fs::metadata(output)) else {
        return Ok(());
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if a.dev() == b.dev() && a.ino() == b.ino() {
            return Err(same_file());
        }
    }
    let _ = (&a, &b);
    match (std::fs::canonicalize(input), std::fs::canonicalize(output)) {
        (Ok(x), Ok(y)) if x == y => Err(same_file()),
        _ => Ok(()),
    }
}

/// Where a file OUT is written, after following its symlinks.
pub(super) enum OutTarget {
    /// A regular file, or no file yet: written to a temporary file beside this path (OUT with
    /// every symlink resolved) and renamed over it.
    Replace(PathBuf),
    /// An existing file that is not a regular file (a FIFO, a character or block device, a
    /// socket): written in place, opened for writing as it is.
    Direct(File),
}

/// A directory OUT, refused before anything is read or created.
pub(super) fn directory_out(out: &Path) -> Error {
    output_err(
        &out.to_string_lossy(),
        "is a directory; name a file to write (e.g. DIR/out.arrow)",
    )
}

/// The last path of the chain of symlinks starting at `out` (`out` itself when it is not a
/// symlink), for a chain that ends at nothing yet (a dangling symlink).
fn follow_links(out: &Path) -> Result<PathBuf> {
    let mut p = out.to_owned();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(io_err(out, "create"))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::Io {
        path: out.to_owned(),
        op: "create",
        source: std::io::Error::other("too many levels of symbolic links"),
    })
}

/// Resolve the file OUT `out` (see [`IpcWriter`](super::IpcWriter)): through its symlinks to a
/// regular file or a new one to replace, or to a special file to write in place; a directory is
/// an error.
pub(super) fn resolve_out(out: &Path) -> Result<OutTarget> {
    match std::fs::metadata(out) {
        Ok(m) if m.is_dir() => Err(directory_out(out)),
        Ok(m) if m.is_file() => Ok(OutTarget::Replace(
            std::fs::canonicalize(out).map_err(io_err(out, "create"))?,
        )),
        Ok(_) => {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(out)
                .map_err(io_err(out, "open"))?;
            Ok(OutTarget::Direct(f))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Ok(OutTarget::Replace(follow_links(out)?))
        }
        Err(source) => Err(Error::Io {
            path: out.to_owned(),
            op: "create",
            source,
        }),
    }
}

/// The folder and file name of a path to replace, for `create_temp` (in the writer).
pub(super) fn dir_and_name(target: &Path) -> Result<(PathBuf, &OsStr)> {
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let Some(file_name) = target.file_name() else {
        return Err(Error::Io {
            path: target.to_owned(),
            op: "create",
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
        });
    };
    Ok((dir, file_name))
}
