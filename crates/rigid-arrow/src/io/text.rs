//! TUM and KITTI trajectory text, read as Arrow and written from Arrow (`CONVENTIONS.md`,
//! "Files").
//!
//! - TUM (the TUM RGB-D benchmark, evo): one pose per line, `t tx ty tz qx qy qz qw`, the
//!   quaternion scalar LAST; read as the Float64 columns `t, tx, ty, tz, qw, qx, qy, qz` (the
//!   project's pose columns, scalar first), the quaternion as written (not normalised: a
//!   round trip gives the same numbers; a zero quaternion is an error).
//! - KITTI (odometry ground truth): the 12 numbers of the 3×4 `[R | p]` row-major per line, no
//!   time; read as `tx, ty, tz, qw, qx, qy, qz`, R converted by the core: taken as it is when a
//!   rotation within 64 ε (`UnitQuat::try_from_matrix`), else projected to the nearest rotation
//!   when ‖RᵀR − I‖_F ≤ [`KITTI_ORTHOGONALITY_TOL`] (1e-5: KITTI files carry 6–9 significant
//!   digits) and det R > 0, else an error naming the line.
//!
//! Fields are separated by ASCII whitespace; blank lines and lines whose first non-blank
//! character is `#` are skipped (line numbers in messages count them). A bad line (a wrong
//! count of numbers, a field that is not a number, a non-finite value, a zero quaternion, a
//! matrix that is no rotation) is an error naming the file and its 1-based line, never a
//! skipped line. Read in batches of [`BATCH_ROWS`] rows.
//!
//! A file is one of them by its extension `.tum` / `.kitti` (any case; then every line must be
//! of that format), else — `.txt`, no extension, or standard input — by its first data line:
//! 8 numbers are TUM, 12 KITTI, anything else is not a trajectory (`Ok(None)`, so the
//! [`Reader`](super::Reader) reports a format rigid does not read).

use std::fs::File;
use std::io::Read;
use std::path::Path;

use arrow_schema::Schema;

use crate::Result;
use crate::error::Error;

use super::{BatchSink, BatchSource, OutputFormat, io_err};

mod read;
mod write;

/// Rows per batch read from a trajectory text (64 Ki).
pub(crate) const BATCH_ROWS: usize = 1 << 16;
/// The longest line read (64 KiB); a longer one is an error (or, when detecting, not text).
pub(crate) const MAX_LINE: usize = 1 << 16;
/// How far detection reads to find the first data line (64 KiB of comments at most).
pub(crate) const SNIFF_BYTES: usize = 1 << 16;
/// The largest ‖RᵀR − I‖_F of a KITTI rotation that is projected to the nearest rotation
/// rather than refused (1e-5: six significant digits give errors of a few 1e-6).
pub(crate) const KITTI_ORTHOGONALITY_TOL: f64 = 1e-5;

/// Which trajectory text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Text {
    /// `t tx ty tz qx qy qz qw`.
    Tum,
    /// `r00 r01 r02 tx r10 r11 r12 ty r20 r21 r22 tz`.
    Kitti,
}

/// The format an input name's extension states (`.tum`, `.kitti`), `Err(())` for an
/// extension that rules text detection out (anything but `.txt`), `Ok(None)` to detect.
fn by_extension(name: &str) -> std::result::Result<Option<Text>, ()> {
    if name == "-" {
        return Ok(None);
    }
    match Path::new(name).extension().map(|e| e.to_string_lossy()) {
        None => Ok(None),
        Some(e) if e.eq_ignore_ascii_case("tum") => Ok(Some(Text::Tum)),
        Some(e) if e.eq_ignore_ascii_case("kitti") => Ok(Some(Text::Kitti)),
        Some(e) if e.eq_ignore_ascii_case("txt") => Ok(None),
        Some(_) => Err(()),
    }
}

/// Open `path` as a trajectory text file, `None` when it is not one.
pub(crate) fn open(path: &str) -> Result<Option<Box<dyn BatchSource>>> {
    let Ok(stated) = by_extension(path) else {
        return Ok(None);
    };
    let file = File::open(path).map_err(io_err(path, "open"))?;
    from_lines(read::Lines::new(path, Box::new(file)), stated)
}

/// Read a sequential input (stdin, a FIFO) as a trajectory text, `None` when it is not one.
pub(crate) fn from_reader(
    name: &str,
    input: Box<dyn Read + Send>,
) -> Result<Option<Box<dyn BatchSource>>> {
    let Ok(stated) = by_extension(name) else {
        return Ok(None);
    };
    from_lines(read::Lines::new(name, input), stated)
}

fn from_lines(
    mut lines: read::Lines,
    stated: Option<Text>,
) -> Result<Option<Box<dyn BatchSource>>> {
    let kind = match stated {
        Some(k) => k,
        None => match lines.sniff()? {
            Some(k) => k,
            None => return Ok(None),
        },
    };
    Ok(Some(Box::new(read::TextSource::new(lines, kind))))
}

/// Create the trajectory text OUT `out` (`-`: stdout) for batches of `schema`: TUM from `t`
/// and a flat pose, KITTI from a flat pose (a `t` column is not written). Any other column is
/// refused, naming them.
pub(crate) fn create(
    out: &str,
    schema: &Schema,
    format: OutputFormat,
    inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    let kind = match format {
        OutputFormat::Tum => Text::Tum,
        OutputFormat::Kitti => Text::Kitti,
        other => {
            return Err(Error::Output {
                file: out.to_owned(),
                reason: format!("{} is not trajectory text", other.title()),
            });
        }
    };
    Ok(Box::new(write::TextSink::create(
        out, schema, kind, inputs,
    )?))
}
