//! Schema recognition: which roles a schema holds, and where each component comes from.

use arrow_schema::{DataType, Schema};

use crate::Result;
use crate::error::Error;
use crate::role::{FloatType, MatrixOrder, QuatOrder, Role};

mod find;

use find::Cx;

/// Where one float component of a role comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// A flat `Float32`/`Float64` column, by its index in the schema.
    Column {
        /// Column index in the schema.
        index: usize,
    },
    /// A float child of a `Struct` column.
    StructChild {
        /// Column index of the struct in the schema.
        index: usize,
        /// Index of the child among the struct's fields.
        child: usize,
    },
    /// One slot of a `FixedSizeList<float, width>` column (interleaved storage).
    ListSlot {
        /// Column index of the list in the schema.
        index: usize,
        /// List size.
        width: usize,
        /// Slot within each list entry that holds this component.
        slot: usize,
    },
}

impl Component {
    /// The top-level column index this component lives in.
    #[inline]
    #[must_use]
    pub fn column_index(&self) -> usize {
        match *self {
            Component::Column { index }
            | Component::StructChild { index, .. }
            | Component::ListSlot { index, .. } => index,
        }
    }
}

/// How a role is stored, for reports (`rigid inspect`). A pose reports its quaternion's
/// layout, or its translation's when the quaternion is flat.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Flat columns: the project's own (`x, y, z`, `qw, qx, qy, qz`, …) or named by an option.
    Flat,
    /// Upper-case flat `X, Y, Z` (PDAL).
    UpperCase,
    /// One `FixedSizeList<float, n>` column.
    FixedSizeList,
    /// One `Struct{x, y, z}` column.
    Struct,
    /// One `arrow.fixed_shape_tensor` column of shape `[3, 3]`.
    Tensor,
}

/// Columns a flag chooses for a role: one column holding every component, or one flat
/// column per component.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ColumnChoice {
    /// One column: a `FixedSizeList<float, n>` (points and translations also a
    /// `Struct{x, y, z}`).
    One(String),
    /// Flat Float32/Float64 columns, one per component, in the role's component order (`x, y,
    /// z` for points and translations; for a quaternion in the order `quat_order` states).
    Flat(Vec<String>),
}

/// Choices the caller states for recognition (the CLI's flags).
#[derive(Clone, Debug, Default)]
pub struct RecognizeOptions {
    /// The points (`--points COL` or `--points A,B,C`). Without it: `x, y, z`, else `X, Y, Z`,
    /// else the one `FixedSizeList<float, 3>` / `Struct{x, y, z}` column.
    pub points: Option<ColumnChoice>,
    /// The quaternions (`--quat COL`, a `FixedSizeList<float, 4>`, or `--quat A,B,C,D`, four
    /// flat columns); both need `quat_order`. Without it: `qw, qx, qy, qz`, else the one
    /// `FixedSizeList<float, 4>` column.
    pub quat: Option<ColumnChoice>,
    /// Component order of a list-of-4 quaternion or of the flat columns of `quat`
    /// (`--quat-order`); no default.
    pub quat_order: Option<QuatOrder>,
    /// A pose's translation (`--translation COL`, a `FixedSizeList<float, 3>` or
    /// `Struct{x, y, z}`, or `--translation A,B,C`). Without it: `tx, ty, tz`, else, when the
    /// file has no `tx`/`ty`/`tz` column and a quaternion, its one `FixedSizeList<float, 3>` /
    /// `Struct{x, y, z}` column (not the `points` column), as Rerun writes poses.
    pub translation: Option<ColumnChoice>,
    /// Column holding the matrices (`--matrix`): a `FixedSizeList<float, 9>` or tensor.
    pub matrix_column: Option<String>,
    /// Element order of a list-of-9 matrix (`--matrix-order`); row-major unless stated.
    pub matrix_order: MatrixOrder,
    /// Column holding the weights (`--weight`); the weight role is used only when named.
    pub weight_column: Option<String>,
}

/// A recognised role: its float type, layout and the source of every component.
#[derive(Clone, Debug, PartialEq)]
pub struct RoleColumns {
    /// The role.
    pub role: Role,
    /// The float type all of its components share.
    pub float: FloatType,
    /// How it is stored.
    pub layout: Layout,
    /// One entry per component, in the role's component order ([`Role::flat_names`]).
    pub components: Vec<Component>,
    /// The distinct top-level columns used, in schema order.
    pub columns: Vec<usize>,
    /// A name per component for messages (`qx`, `points.x`, `q[3]`).
    pub names: Vec<String>,
    /// The file the schema came from, for messages.
    pub file: String,
}

impl RoleColumns {
    /// True when every component can be borrowed without copying (no FixedSizeList part).
    #[inline]
    #[must_use]
    pub fn is_zero_copy(&self) -> bool {
        !self
            .components
            .iter()
            .any(|c| matches!(c, Component::ListSlot { .. }))
    }

    /// The names of the top-level columns used, in schema order.
    #[inline]
    #[must_use]
    pub fn column_names(&self, schema: &Schema) -> Vec<String> {
        self.columns
            .iter()
            .map(|&i| schema.field(i).name().clone())
            .collect()
    }
}

/// What [`recognise`] found in a schema.
#[derive(Debug)]
pub struct Recognition {
    /// Roles present and usable, in [`Role::ALL`] order.
    pub roles: Vec<RoleColumns>,
    /// Roles whose columns are present but unusable as they stand (wrong type, mixed float
    /// types, ambiguous, quaternion order not stated, bad tensor metadata, half a pose).
    pub problems: Vec<Error>,
}

impl Recognition {
    /// The recognised columns of `role`, if present.
    #[inline]
    #[must_use]
    pub fn get(&self, role: Role) -> Option<&RoleColumns> {
        self.roles.iter().find(|r| r.role == role)
    }
}

/// Every role the schema holds (the weight role only when `options.weight_column` names it).
///
/// A role whose columns are absent, or only partly present ([`Error::NoRole`],
/// [`Error::MissingColumn`]), is not reported; a role whose columns are present but unusable
/// (half a pose included) is reported in [`Recognition::problems`].
#[must_use]
pub fn recognise(schema: &Schema, file: &str, options: &RecognizeOptions) -> Recognition {
    let mut roles = Vec::new();
    let mut problems: Vec<Error> = Vec::new();
    for role in Role::ALL {
        if role == Role::Weight && options.weight_column.is_none() {
            continue;
        }
        match find_role(schema, file, role, options) {
            Ok(rc) => roles.push(rc),
            Err(Error::NoRole { .. } | Error::MissingColumn { .. }) => {}
            Err(e) => {
                let msg = e.to_string();
                if !problems.iter().any(|p| p.to_string() == msg) {
                    problems.push(e);
                }
            }
        }
    }
    Recognition { roles, problems }
}

/// The columns of `role` in `schema`, strictly.
///
/// The rules ("Arrow columns" in CONVENTIONS.md at the repository root):
/// - Columns named by `options` are used as named; a named column that is missing is
///   [`Error::MissingColumn`] naming it.
/// - Otherwise the role's flat columns by name (points: `x, y, z` or `X, Y, Z`); when only some
///   of them are present, the role is [`Error::MissingColumn`] (never half a role, never a
///   fallback to other columns). Both `x, y, z` and `X, Y, Z` is [`Error::Ambiguous`].
/// - Otherwise the one `FixedSizeList`/`Struct`/tensor column of the role's shape; two or more
///   are [`Error::Ambiguous`], naming the option that picks one.
/// - A pose is a translation and a quaternion. Its translation is `--translation`, else
///   `tx, ty, tz`, else — only when the file has no `tx`/`ty`/`tz` column but a quaternion —
///   the one `FixedSizeList<float, 3>` / `Struct{x, y, z}` column that is not the `points`
///   column. A pose with no translation-like column at all is [`Error::NoRole`] (the file may
///   hold quaternions); a translation without a usable quaternion, or a partial `tx, ty, tz`, is
///   [`Error::IncompletePose`].
///
/// # Errors
/// [`Error::NoRole`] when none of the role's columns is present; [`Error::MissingColumn`] when
/// some are (or a named column does not exist); [`Error::IncompletePose`]; [`Error::WrongType`],
/// [`Error::MixedFloatTypes`], [`Error::Ambiguous`] (naming the option that resolves it),
/// [`Error::QuatOrderRequired`], [`Error::BadTensor`], [`Error::BadChoice`].
pub fn find_role(
    schema: &Schema,
    file: &str,
    role: Role,
    options: &RecognizeOptions,
) -> Result<RoleColumns> {
    let cx = Cx { schema, file, role };
    let parts = match role {
        Role::Points => cx.points(options)?,
        Role::Quaternion => cx.quat(options)?,
        Role::Matrix => cx.matrix(options)?,
        Role::Pose => cx.pose(options)?,
        Role::Weight => match &options.weight_column {
            Some(name) => cx.flat_named(&[name.as_str()], "weight, named by --weight")?,
            None => cx
                .flat_role(role.flat_names())?
                .ok_or_else(|| cx.no_role())?,
        },
        Role::RotationVector | Role::Euler | Role::Twist | Role::PlanarPose => cx
            .flat_role(role.flat_names())?
            .ok_or_else(|| cx.no_role())?,
    };
    cx.finish(parts)
}

/// The file's columns with their types, for messages: `the file's columns: id: Int64, tx:
/// Float64, …` (the first 16, then how many more; long type names shortened).
#[must_use]
pub fn describe_columns(schema: &Schema) -> String {
    const SHOWN: usize = 16;
    let fields = schema.fields();
    if fields.is_empty() {
        return "the file has no columns".to_owned();
    }
    let mut out = String::from("the file's columns: ");
    let listed: Vec<String> = fields
        .iter()
        .take(SHOWN)
        .map(|f| format!("{}: {}", f.name(), short_type(f.data_type())))
        .collect();
    out.push_str(&listed.join(", "));
    if fields.len() > SHOWN {
        out.push_str(&format!(" (and {} more)", fields.len() - SHOWN));
    }
    out
}

/// A data type in a few words (`FixedSizeList<Float32, 3>`, `Struct{x, y, z}`).
fn short_type(dt: &DataType) -> String {
    let s = match dt {
        DataType::FixedSizeList(child, n) => {
            format!("FixedSizeList<{}, {n}>", short_type(child.data_type()))
        }
        DataType::Struct(children) => {
            let names: Vec<&str> = children.iter().take(6).map(|c| c.name().as_str()).collect();
            let more = if children.len() > 6 { ", …" } else { "" };
            format!("Struct{{{}{more}}}", names.join(", "))
        }
        other => other.to_string(),
    };
    if s.chars().count() > 48 {
        let cut: String = s.chars().take(45).collect();
        format!("{cut}…")
    } else {
        s
    }
}

/// Refuses a schema in which the column at `index` shares its name with another top-level
/// column (columns are read by name, so a duplicate makes the choice silent).
///
/// # Errors
/// [`Error::DuplicateName`] listing the positions of the columns with that name.
pub fn check_unique_name(schema: &Schema, file: &str, index: usize) -> Result<()> {
    let name = schema.field(index).name();
    let positions: Vec<usize> = schema
        .fields()
        .iter()
        .enumerate()
        .filter(|(_, f)| f.name() == name)
        .map(|(i, _)| i)
        .collect();
    if positions.len() > 1 {
        return Err(Error::DuplicateName {
            file: file.to_owned(),
            column: name.clone(),
            positions,
        });
    }
    Ok(())
}

/// The index of the column named `name` for grouping: an integer, string or dictionary column.
///
/// # Errors
/// [`Error::MissingColumn`] naming `name` (and the file's columns), or [`Error::WrongType`].
pub fn find_group_column(schema: &Schema, file: &str, name: &str) -> Result<usize> {
    let Ok(index) = schema.index_of(name) else {
        return Err(Error::MissingColumn {
            file: file.to_owned(),
            what: "group, named by --group".to_owned(),
            column: name.to_owned(),
            flags: "",
            found: describe_columns(schema),
        });
    };
    check_unique_name(schema, file, index)?;
    let dt = schema.field(index).data_type();
    let ok = dt.is_integer()
        || matches!(
            dt,
            DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View | DataType::Dictionary(..)
        );
    if ok {
        Ok(index)
    } else {
        Err(Error::WrongType {
            file: file.to_owned(),
            column: name.to_owned(),
            found: dt.clone(),
            expected: "an integer, string or dictionary column",
        })
    }
}

#[cfg(test)]
mod tests;
