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

/// Compression of an output: of the record batches of an IPC output, of the column chunks of
/// a Parquet one. Each format takes its own set ([`OutputFormat::check_compression`]) and has
/// its own default ([`OutputFormat::default_compression`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed (the IPC default).
    #[default]
    None,
    /// LZ4: the LZ4 frame in IPC, `LZ4_RAW` in Parquet.
    Lz4,
    /// Zstandard (the Parquet default).
    Zstd,
    /// Snappy (Parquet only; what pyarrow, Spark and PDAL write by default).
    Snappy,
    /// Gzip (Parquet only).
    Gzip,
}

impl Compression {
    /// Parse `none`, `lz4`, `zstd`, `snappy` or `gzip`.
    #[inline]
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Compression::None),
            "lz4" => Some(Compression::Lz4),
            "zstd" => Some(Compression::Zstd),
            "snappy" => Some(Compression::Snappy),
            "gzip" => Some(Compression::Gzip),
            _ => None,
        }
    }

    /// The name as `--compression` takes it.
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Compression::None => "none",
            Compression::Lz4 => "lz4",
            Compression::Zstd => "zstd",
            Compression::Snappy => "snappy",
            Compression::Gzip => "gzip",
        }
    }

    pub(super) fn options(self) -> std::result::Result<IpcWriteOptions, ArrowError> {
        let kind = match self {
            Compression::None => None,
            Compression::Lz4 => Some(CompressionType::LZ4_FRAME),
            Compression::Zstd => Some(CompressionType::ZSTD),
            Compression::Snappy | Compression::Gzip => {
                return Err(ArrowError::InvalidArgumentError(format!(
                    "Arrow IPC has no {} compression (it takes lz4 or zstd)",
                    self.name()
                )));
            }
        };
        IpcWriteOptions::default().try_with_compression(kind)
    }
}

/// The format an output is written in.
///
/// Chosen by [`OutputFormat::resolve`] from an explicit choice (`--format`) or OUT's extension
/// (the table [`OutputFormat::EXTENSIONS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// The IPC file format (Feather v2): what `pyarrow.ipc.open_file`, `polars.read_ipc` and
    /// arrow-ipc's `FileReader` read.
    File,
    /// The IPC stream format: what `pyarrow.ipc.open_stream` reads; the only IPC format a pipe
    /// can carry.
    Stream,
    /// Apache Parquet (zstd by default), with the Arrow schema embedded.
    Parquet,
    /// ASPRS LAS point cloud.
    Las,
    /// LAZ (LASzip-compressed LAS).
    Laz,
    /// TUM trajectory text: `t tx ty tz qx qy qz qw` per line.
    Tum,
    /// KITTI trajectory text: the 12 numbers of `[R | p]` row-major per line.
    Kitti,
}

impl OutputFormat {
    /// The known OUT extensions (without the dot, matched ignoring ASCII case) and the format
    /// each stands for.
    pub const EXTENSIONS: &'static [(&'static str, OutputFormat)] = &[
        ("arrow", OutputFormat::File),
        ("feather", OutputFormat::File),
        ("ipc", OutputFormat::File),
        ("arrows", OutputFormat::Stream),
        ("parquet", OutputFormat::Parquet),
        ("pq", OutputFormat::Parquet),
        ("las", OutputFormat::Las),
        ("laz", OutputFormat::Laz),
        ("tum", OutputFormat::Tum),
        ("kitti", OutputFormat::Kitti),
    ];

    /// Every format, in the order `--format` lists them.
    pub const ALL: [OutputFormat; 7] = [
        OutputFormat::File,
        OutputFormat::Stream,
        OutputFormat::Parquet,
        OutputFormat::Las,
        OutputFormat::Laz,
        OutputFormat::Tum,
        OutputFormat::Kitti,
    ];

    /// The name of the format as `--format` takes it (`file`, `stream`, `parquet`, `las`,
    /// `laz`, `tum`, `kitti`).
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::File => "file",
            OutputFormat::Stream => "stream",
            OutputFormat::Parquet => "parquet",
            OutputFormat::Las => "las",
            OutputFormat::Laz => "laz",
            OutputFormat::Tum => "tum",
            OutputFormat::Kitti => "kitti",
        }
    }

    /// The format by its `--format` name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The format's name in messages (`Arrow IPC file`, `Parquet`, …).
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            OutputFormat::File => "Arrow IPC file",
            OutputFormat::Stream => "Arrow IPC stream",
            OutputFormat::Parquet => "Parquet",
            OutputFormat::Las => "LAS",
            OutputFormat::Laz => "LAZ",
            OutputFormat::Tum => "TUM trajectory",
            OutputFormat::Kitti => "KITTI trajectory",
        }
    }

    /// The extension rigid gives a file of this format (in a dataset directory OUT).
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            OutputFormat::File => "arrow",
            OutputFormat::Stream => "arrows",
            OutputFormat::Parquet => "parquet",
            OutputFormat::Las => "las",
            OutputFormat::Laz => "laz",
            OutputFormat::Tum => "tum",
            OutputFormat::Kitti => "kitti",
        }
    }

    /// Whether the format can be written to a pipe (no seeking back): IPC streams, Parquet
    /// (written front to back, footer last) and the text formats; not LAS/LAZ (their header
    /// is updated at the end) nor the IPC file format on a pipe (checked by the IPC writer).
    #[must_use]
    pub fn streams(self) -> bool {
        !matches!(self, OutputFormat::Las | OutputFormat::Laz)
    }

    /// Whether the format is binary (refused on a terminal).
    #[must_use]
    pub fn binary(self) -> bool {
        !matches!(self, OutputFormat::Tum | OutputFormat::Kitti)
    }

    /// The compressions the format takes: IPC none, lz4, zstd; Parquet none, snappy, gzip,
    /// lz4, zstd; LAS, LAZ and the text formats none (LAZ is its own compression).
    #[must_use]
    pub fn compressions(self) -> &'static [Compression] {
        match self {
            OutputFormat::File | OutputFormat::Stream => {
                &[Compression::None, Compression::Lz4, Compression::Zstd]
            }
            OutputFormat::Parquet => &[
                Compression::None,
                Compression::Snappy,
                Compression::Gzip,
                Compression::Lz4,
                Compression::Zstd,
            ],
            _ => &[Compression::None],
        }
    }

    /// The compression used when none is asked for: zstd for Parquet, none otherwise
    /// (`CONVENTIONS.md`, "Files").
    #[must_use]
    pub fn default_compression(self) -> Compression {
        match self {
            OutputFormat::Parquet => Compression::Zstd,
            _ => Compression::None,
        }
    }

    /// Check that the format takes `compression` (`None`: its default).
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error) naming OUT, the format and what it takes.
    pub fn check_compression(self, out: &str, compression: Option<Compression>) -> Result<()> {
        let Some(c) = compression else {
            return Ok(());
        };
        if self.compressions().contains(&c) {
            return Ok(());
        }
        let takes: Vec<&str> = self.compressions().iter().map(|c| c.name()).collect();
        Err(Error::Output {
            file: out.to_owned(),
            reason: format!(
                "{} output takes --compression {}, not {}",
                self.title(),
                takes.join("|"),
                c.name()
            ),
        })
    }

    /// The format of the output `out`: `explicit` when given (`--format`), else the IPC stream
    /// format for `-` (stdout), else the format of OUT's extension in
    /// [`OutputFormat::EXTENSIONS`]. Touches nothing (no file is read or created).
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error) when there is no explicit format and OUT has no
    /// extension or an unknown one; the message names OUT, the known extensions and
    /// `--format`.
    pub fn resolve(out: &str, explicit: Option<OutputFormat>) -> Result<Self> {
        if let Some(f) = explicit {
            return Ok(f);
        }
        if out == "-" {
            return Ok(OutputFormat::Stream);
        }
        let ext = Path::new(out).extension().map(OsStr::to_string_lossy);
        if let Some(f) = ext.as_deref().and_then(Self::from_extension) {
            return Ok(f);
        }
        let what = match ext.as_deref() {
            Some(e) => format!("unknown output extension '.{e}'"),
            None => "no extension to tell the output format from".to_owned(),
        };
        Err(Error::Output {
            file: out.to_owned(),
            reason: format!(
                "{what}; use one of the extensions {}, or --format {}",
                Self::EXTENSIONS
                    .iter()
                    .map(|(k, _)| format!(".{k}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                Self::ALL.map(OutputFormat::name).join("|")
            ),
        })
    }

    /// The format an extension (without the dot, any ASCII case) stands for.
    #[must_use]
    pub fn from_extension(ext: &str) -> Option<Self> {
        Self::EXTENSIONS
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(ext))
            .map(|(_, v)| *v)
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
