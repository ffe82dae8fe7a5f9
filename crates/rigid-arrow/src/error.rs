//! The crate's one error type.

use std::fmt;
use std::path::PathBuf;

use arrow_schema::{ArrowError, DataType};

use crate::role::Role;

/// Everything that can go wrong reading, recognising or writing Arrow data.
///
/// Every message names the file (`-` for stdin/stdout), and where it applies the column and the
/// 0-based row over the whole file.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A role was asked for but none of its columns is present.
    NoRole {
        /// File name.
        file: String,
        /// The role asked for.
        role: Role,
        /// The file's columns, for the message ([`describe_columns`](crate::describe_columns)).
        found: String,
    },
    /// Some but not all columns of a role are present, or a column named by an option does not
    /// exist.
    MissingColumn {
        /// File name.
        file: String,
        /// What the column is for: the role and the columns of it that are present
        /// (`points: found x, y of x, y, z`), or the option that named it (`group (--group)`).
        what: String,
        /// The missing column (or struct child, as `parent.child`).
        column: String,
        /// The options that choose other columns for the role (`--points COL or --points
        /// A,B,C`); empty when none does.
        flags: &'static str,
        /// The file's columns, for the message ([`describe_columns`](crate::describe_columns)).
        found: String,
    },
    /// Half a pose: a translation without a usable quaternion, or a quaternion with a
    /// translation that is partial. A file is read as quaternions only when it has no
    /// translation-like column at all.
    IncompletePose {
        /// File name.
        file: String,
        /// What was found (`translation tx, ty, tz`).
        found: String,
        /// What is missing or unusable.
        missing: String,
        /// The file's columns, for the message ([`describe_columns`](crate::describe_columns)).
        columns: String,
    },
    /// Several top-level columns share the name of a column a command uses: columns are read by
    /// name, so which one is meant is not known.
    DuplicateName {
        /// File name.
        file: String,
        /// The shared name.
        column: String,
        /// The 0-based positions of the columns with that name.
        positions: Vec<usize>,
    },
    /// Columns chosen for a role cannot serve it as chosen: a name given twice, or one column
    /// chosen for two parts of a role.
    BadChoice {
        /// File name.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// A column has a type that cannot serve its role.
    WrongType {
        /// File name.
        file: String,
        /// Column name.
        column: String,
        /// The type found.
        found: DataType,
        /// What was expected, in words.
        expected: &'static str,
    },
    /// The columns of one role mix Float32 and Float64.
    MixedFloatTypes {
        /// File name.
        file: String,
        /// The role.
        role: Role,
        /// The role's columns with their types, e.g. `qw: Float32, qx: Float64`.
        columns: String,
    },
    /// A used column holds a null.
    Null {
        /// File name.
        file: String,
        /// Column name (struct children as `parent.child`).
        column: String,
        /// 0-based row over the whole file.
        row: u64,
    },
    /// More than one column could serve a role; the named option picks one.
    Ambiguous {
        /// File name.
        file: String,
        /// The role.
        role: Role,
        /// The candidate columns.
        candidates: Vec<String>,
        /// The option that names one (e.g. `--points`).
        option: &'static str,
    },
    /// A FixedSizeList quaternion column was found but its component order was not stated.
    QuatOrderRequired {
        /// File name.
        file: String,
        /// Column name.
        column: String,
    },
    /// A `fixed_shape_tensor` column whose shape or metadata is not a 3×3 matrix.
    BadTensor {
        /// File name.
        file: String,
        /// Column name.
        column: String,
        /// What is wrong.
        reason: String,
    },
    /// Values handed to a builder do not fit the batch (wrong count or length).
    Shape {
        /// What does not fit.
        reason: String,
    },
    /// The Arrow IPC reader failed (malformed or truncated input, bad batch).
    Ipc {
        /// File name.
        file: String,
        /// Arrow's error.
        source: ArrowError,
    },
    /// The input is not an Arrow IPC file or stream, or its structure is inconsistent.
    Malformed {
        /// File name.
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// The output path names the input file.
    SameFile {
        /// The input path.
        input: PathBuf,
        /// The output path.
        output: PathBuf,
    },
    /// OUT cannot be written as asked: its extension names no format written (yet), no format
    /// was given, or stdout cannot take the format (binary data to a terminal, the file format
    /// into a pipe). A usage error, found before any input is read or any file created.
    Output {
        /// The output as given (`-` for stdout).
        file: String,
        /// What is wrong and what to do instead.
        reason: String,
    },
    /// Writing an output failed: a full disk, a file-size limit, a closed pipe, … (never an
    /// input's fault). For a file OUT nothing is left behind.
    Write {
        /// The output as given (`-` for stdout).
        file: String,
        /// The underlying error (taken out of arrow-ipc's `ArrowError::IoError`).
        source: std::io::Error,
    },
    /// The data cannot be written in OUT's format as asked: a LAS coordinate outside the i32
    /// grid at the file's scale, a column a trajectory line has no place for, a value a format
    /// cannot hold. A data error; nothing is left behind.
    Unrepresentable {
        /// The output as given.
        file: String,
        /// What cannot be written and why.
        reason: String,
    },
    /// An I/O operation on a path failed.
    Io {
        /// The path (`-` for stdin/stdout).
        path: PathBuf,
        /// What was being done (`open`, `read`, `create`, `rename`, …).
        op: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NoRole { file, role, found } => {
                write!(
                    f,
                    "{file}: no {} columns: expected {}",
                    role.name(),
                    expected(*role)
                )?;
                let flags = role_flags(*role);
                if !flags.is_empty() {
                    write!(f, "; choose them with {flags}")?;
                }
                write!(f, "; {found}")
            }
            Error::MissingColumn {
                file,
                what,
                column,
                flags,
                found,
            } => {
                write!(f, "{file}: missing column '{column}' ({what})")?;
                if !flags.is_empty() {
                    write!(f, "; choose the columns with {flags}")?;
                }
                write!(f, "; {found}")
            }
            Error::IncompletePose {
                file,
                found,
                missing,
                columns,
            } => write!(
                f,
                "{file}: half a pose: found {found} but {missing}; a pose needs a translation \
                 (tx, ty, tz, or --translation COL or --translation A,B,C) and a quaternion \
                 (qw, qx, qy, qz, or --quat COL or --quat A,B,C,D with --quat-order wxyz|xyzw); \
                 {columns}"
            ),
            Error::BadChoice { file, reason } => write!(f, "{file}: {reason}"),
            Error::DuplicateName {
                file,
                column,
                positions,
            } => write!(
                f,
                "{file}: {} columns are named '{column}' (positions {}); columns are read by \
                 name, so rename all but one of them",
                positions.len(),
                positions
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Error::WrongType {
                file,
                column,
                found,
                expected,
            } => {
                write!(
                    f,
                    "{file}: column '{column}' has type {found}, expected {expected}"
                )
            }
            Error::MixedFloatTypes {
                file,
                role,
                columns,
            } => write!(
                f,
                "{file}: the {} columns mix Float32 and Float64 ({columns}); cast them to one type",
                role.name()
            ),
            Error::Null { file, column, row } => {
                write!(f, "{file}: column '{column}' is null at row {row}")
            }
            Error::Ambiguous {
                file,
                role,
                candidates,
                option,
            } => write!(
                f,
                "{file}: several columns could hold the {}: {}; name one with {option}",
                if *option == "--translation" {
                    "pose's translation"
                } else {
                    role.name()
                },
                candidates
                    .iter()
                    .map(|c| format!("'{c}'"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Error::QuatOrderRequired { file, column } => write!(
                f,
                "{file}: column '{column}' holds quaternions as a list of 4; \
                 state their order with --quat-order wxyz|xyzw"
            ),
            Error::BadTensor {
                file,
                column,
                reason,
            } => {
                write!(f, "{file}: column '{column}': {reason}")
            }
            Error::Shape { reason } => write!(f, "{reason}"),
            Error::Ipc { file, source } => write!(f, "{file}: {}", arrow_message(source)),
            Error::Malformed { file, reason } => write!(f, "{file}: {reason}"),
            Error::SameFile { input, output } => write!(
                f,
                "{}: output would overwrite the input {}",
                output.display(),
                input.display()
            ),
            Error::Output { file, reason } => write!(f, "{file}: {reason}"),
            Error::Unrepresentable { file, reason } => write!(f, "{file}: {reason}"),
            Error::Write { file, source } if file == "-" => {
                write!(f, "cannot write - (stdout): {source}")
            }
            Error::Write { file, source } => write!(f, "cannot write {file}: {source}"),
            Error::Io { path, op, source } => {
                write!(f, "{}: cannot {op}: {source}", path.display())
            }
        }
    }
}

/// What a role's columns look like, in words, for [`Error::NoRole`].
fn expected(role: Role) -> String {
    let flat = role.flat_names().join(", ");
    match role {
        Role::Points => format!(
            "{flat} (or X, Y, Z, or one FixedSizeList<float, 3> or Struct{{x, y, z}} column)"
        ),
        Role::Quaternion => {
            format!("{flat} (or one FixedSizeList<float, 4> column with --quat-order wxyz|xyzw)")
        }
        Role::Matrix => {
            format!("{flat} (or one FixedSizeList<float, 9> or arrow.fixed_shape_tensor column)")
        }
        Role::Pose => "a translation (tx, ty, tz, or one FixedSizeList<float, 3> or \
                       Struct{x, y, z} column) and a quaternion (qw, qx, qy, qz, or one \
                       FixedSizeList<float, 4> column)"
            .to_owned(),
        _ => flat,
    }
}

/// The options that choose a role's columns, in words (empty when none does).
pub(crate) fn role_flags(role: Role) -> &'static str {
    match role {
        Role::Points => "--points COL or --points A,B,C",
        Role::Quaternion => "--quat COL or --quat A,B,C,D, with --quat-order wxyz|xyzw",
        Role::Matrix => "--matrix COL (and --matrix-order)",
        Role::Pose => {
            "--translation COL or --translation A,B,C, and --quat COL or --quat A,B,C,D \
             with --quat-order wxyz|xyzw"
        }
        _ => "",
    }
}

/// Arrow's message without its variant prefix noise, on one line.
fn arrow_message(e: &ArrowError) -> String {
    let s = match e {
        ArrowError::IoError(msg, err) if msg.is_empty() => format!("I/O error: {err}"),
        other => other.to_string(),
    };
    format!("malformed Arrow data: {}", s.replace('\n', " "))
}

impl Error {
    /// Whether this is a usage error ([`Error::Output`]): the output was asked for in a way
    /// that cannot work, whatever the data.
    #[inline]
    #[must_use]
    pub fn is_usage(&self) -> bool {
        matches!(self, Error::Output { .. })
    }

    /// Whether this is a write to stdout that failed because its reader went away (EPIPE,
    /// `BrokenPipe`): `rigid … - | head` stops there, which is not a failure.
    #[inline]
    #[must_use]
    pub fn is_closed_stdout(&self) -> bool {
        matches!(self, Error::Write { file, source }
            if file == "-" && source.kind() == std::io::ErrorKind::BrokenPipe)
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Ipc { source, .. } => Some(source),
            Error::Io { source, .. } | Error::Write { source, .. } => Some(source),
            _ => None,
        }
    }
}
