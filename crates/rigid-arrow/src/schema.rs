//! Schema recognition: which roles a schema holds, and where each component comes from.

use arrow_schema::{DataType, Field, Schema};

use crate::Result;
use crate::error::Error;
use crate::role::{FloatType, MatrixOrder, QuatOrder, Role};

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

/// Components found so far, before the float types are reconciled.
struct Parts {
    layout: Layout,
    components: Vec<Component>,
    names: Vec<String>,
    types: Vec<(String, FloatType)>,
}

struct Cx<'s> {
    schema: &'s Schema,
    file: &'s str,
    role: Role,
}

fn float_type(dt: &DataType) -> Option<FloatType> {
    match dt {
        DataType::Float32 => Some(FloatType::F32),
        DataType::Float64 => Some(FloatType::F64),
        _ => None,
    }
}

/// The float type and size of a `FixedSizeList<float, n>` field.
fn list_of_floats(field: &Field) -> Option<(FloatType, usize)> {
    match field.data_type() {
        DataType::FixedSizeList(child, n) => {
            Some((float_type(child.data_type())?, usize::try_from(*n).ok()?))
        }
        _ => None,
    }
}

const EXT_NAME: &str = "ARROW:extension:name";
const EXT_META: &str = "ARROW:extension:metadata";
const TENSOR: &str = "arrow.fixed_shape_tensor";

/// The `shape` and `permutation` (absent or `null`: `None`) of `arrow.fixed_shape_tensor`
/// metadata, read as the keys of its top-level JSON object.
fn tensor_shape(meta: &str) -> Result<(Vec<i64>, Option<Vec<i64>>), String> {
    let value: serde_json::Value = serde_json::from_str(meta)
        .map_err(|e| format!("tensor metadata is not valid JSON ({e}): {meta:?}"))?;
    let Some(object) = value.as_object() else {
        return Err(format!("tensor metadata is not a JSON object: {meta:?}"));
    };
    let ints = |key: &str, v: &serde_json::Value| -> Result<Vec<i64>, String> {
        v.as_array()
            .and_then(|a| a.iter().map(serde_json::Value::as_i64).collect())
            .ok_or_else(|| format!("tensor {key} is not an array of integers: {v}"))
    };
    let shape = match object.get("shape") {
        Some(v) => ints("shape", v)?,
        None => return Err(format!("tensor metadata without a shape: {meta:?}")),
    };
    let permutation = match object.get("permutation") {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => Some(ints("permutation", v)?),
    };
    Ok((shape, permutation))
}

/// What was found of a set of flat columns.
enum FlatFind {
    /// None of them.
    Absent,
    /// All of them.
    Whole(Parts),
    /// Some: the present and the missing names.
    Partial(Vec<String>, Vec<String>),
}

impl Cx<'_> {
    fn err_type(&self, column: &str, found: &DataType, expected: &'static str) -> Error {
        Error::WrongType {
            file: self.file.to_owned(),
            column: column.to_owned(),
            found: found.clone(),
            expected,
        }
    }

    fn no_role(&self) -> Error {
        Error::NoRole {
            file: self.file.to_owned(),
            role: self.role,
            found: describe_columns(self.schema),
        }
    }

    fn missing(&self, what: String, column: String) -> Error {
        Error::MissingColumn {
            file: self.file.to_owned(),
            what,
            column,
            flags: crate::error::role_flags(self.role),
            found: describe_columns(self.schema),
        }
    }

    /// A column an option named is missing (no flag hint: the user chose it).
    fn missing_named(&self, what: &str, column: &str) -> Error {
        Error::MissingColumn {
            file: self.file.to_owned(),
            what: what.to_owned(),
            column: column.to_owned(),
            flags: "",
            found: describe_columns(self.schema),
        }
    }

    /// The error for a partial set of the role's flat columns.
    fn partial(&self, names: &[&str], present: &[String], missing: &[String]) -> Error {
        self.missing(
            format!(
                "{}: found {} of {}",
                self.role.name(),
                present.join(", "),
                names.join(", ")
            ),
            missing[0].clone(),
        )
    }

    /// Flat float columns `names`, as far as they are present.
    fn flat_find(&self, names: &[&str]) -> Result<FlatFind> {
        let found: Vec<Option<usize>> =
            names.iter().map(|n| self.schema.index_of(n).ok()).collect();
        if found.iter().all(Option::is_none) {
            return Ok(FlatFind::Absent);
        }
        if found.iter().any(Option::is_none) {
            let pick = |present: bool| -> Vec<String> {
                names
                    .iter()
                    .zip(&found)
                    .filter(|(_, i)| i.is_some() == present)
                    .map(|(n, _)| (*n).to_owned())
                    .collect()
            };
            return Ok(FlatFind::Partial(pick(true), pick(false)));
        }
        let mut parts = Parts {
            layout: Layout::Flat,
            components: Vec::new(),
            names: Vec::new(),
            types: Vec::new(),
        };
        for (name, idx) in names.iter().zip(&found) {
            let Some(index) = *idx else {
                continue;
            };
            let dt = self.schema.field(index).data_type();
            let ft = float_type(dt).ok_or_else(|| self.err_type(name, dt, "Float32 or Float64"))?;
            parts.components.push(Component::Column { index });
            parts.names.push((*name).to_owned());
            parts.types.push(((*name).to_owned(), ft));
        }
        Ok(FlatFind::Whole(parts))
    }

    /// The role's own flat columns `names`: `None` when none is present, an error naming the
    /// first missing one when only some are.
    fn flat_role(&self, names: &[&str]) -> Result<Option<Parts>> {
        match self.flat_find(names)? {
            FlatFind::Absent => Ok(None),
            FlatFind::Whole(p) => Ok(Some(p)),
            FlatFind::Partial(present, missing) => Err(self.partial(names, &present, &missing)),
        }
    }

    /// Flat columns named by an option (`what` says which): each must exist, once.
    fn flat_named(&self, names: &[&str], what: &str) -> Result<Parts> {
        for (k, n) in names.iter().enumerate() {
            if names[..k].contains(n) {
                return Err(Error::BadChoice {
                    file: self.file.to_owned(),
                    reason: format!("column '{n}' is named twice for the {what}"),
                });
            }
        }
        match self.flat_find(names)? {
            FlatFind::Whole(p) => Ok(p),
            FlatFind::Absent => Err(self.missing_named(what, names[0])),
            FlatFind::Partial(_, missing) => Err(self.missing_named(what, &missing[0])),
        }
    }

    fn index_of_named(&self, name: &str, what: &str) -> Result<usize> {
        self.schema
            .index_of(name)
            .map_err(|_| self.missing_named(what, name))
    }

    /// A list column of `width` floats, slot `perm[k]` holding component k.
    fn list(&self, index: usize, width: usize, perm: &[usize], layout: Layout) -> Result<Parts> {
        let field = self.schema.field(index);
        let name = field.name();
        let Some((ft, n)) = list_of_floats(field).filter(|&(_, n)| n == width) else {
            let expected = match width {
                3 => "FixedSizeList<Float32|Float64, 3> or Struct{x, y, z}",
                4 => "FixedSizeList<Float32|Float64, 4>",
                _ => "FixedSizeList<Float32|Float64, 9>",
            };
            return Err(self.err_type(name, field.data_type(), expected));
        };
        let components = perm
            .iter()
            .map(|&slot| Component::ListSlot {
                index,
                width: n,
                slot,
            })
            .collect();
        let names = perm.iter().map(|slot| format!("{name}[{slot}]")).collect();
        Ok(Parts {
            layout,
            components,
            names,
            types: vec![(name.clone(), ft)],
        })
    }

    /// A struct column with float children `x, y, z` (or `X, Y, Z`; both is ambiguous).
    fn strukt(&self, index: usize) -> Result<Parts> {
        let field = self.schema.field(index);
        let DataType::Struct(children) = field.data_type() else {
            return Err(self.err_type(field.name(), field.data_type(), "Struct{x, y, z}"));
        };
        let mut parts = Parts {
            layout: Layout::Struct,
            components: Vec::new(),
            names: Vec::new(),
            types: Vec::new(),
        };
        for n in ["x", "y", "z"] {
            let upper = n.to_uppercase();
            let find = |want: &str| children.iter().position(|f| f.name() == want);
            let child = match (find(n), find(&upper)) {
                (Some(_), Some(_)) => {
                    return Err(Error::BadChoice {
                        file: self.file.to_owned(),
                        reason: format!(
                            "struct column '{}' has both children '{n}' and '{upper}'; \
                             cannot tell which holds the {}",
                            field.name(),
                            self.role.name()
                        ),
                    });
                }
                (Some(c), None) | (None, Some(c)) => c,
                (None, None) => {
                    return Err(self.missing(
                        format!("{} struct", self.role.name()),
                        format!("{}.{n}", field.name()),
                    ));
                }
            };
            let f = &children[child];
            let full = format!("{}.{}", field.name(), f.name());
            let ft = float_type(f.data_type())
                .ok_or_else(|| self.err_type(&full, f.data_type(), "Float32 or Float64"))?;
            parts
                .components
                .push(Component::StructChild { index, child });
            parts.types.push((full.clone(), ft));
            parts.names.push(full);
        }
        Ok(parts)
    }

    fn is_xyz_struct(field: &Field) -> bool {
        let DataType::Struct(children) = field.data_type() else {
            return false;
        };
        let has = |n: &str| {
            children
                .iter()
                .any(|f| f.name().eq_ignore_ascii_case(n) && float_type(f.data_type()).is_some())
        };
        has("x") && has("y") && has("z")
    }

    /// A `FixedSizeList<float, 3>` or `Struct{x, y, z}` column (points, translations).
    fn shaped3(&self, index: usize) -> Result<Parts> {
        if matches!(self.schema.field(index).data_type(), DataType::Struct(_)) {
            self.strukt(index)
        } else {
            self.list(index, 3, &[0, 1, 2], Layout::FixedSizeList)
        }
    }

    /// The columns of the schema that could hold three components as one column.
    fn candidates3(&self) -> Vec<usize> {
        self.schema
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, f)| {
                list_of_floats(f).is_some_and(|(_, n)| n == 3) || Self::is_xyz_struct(f)
            })
            .map(|(i, _)| i)
            .collect()
    }

    /// One shaped candidate, or an ambiguity error naming `option`.
    fn single_candidate(
        &self,
        candidates: Vec<usize>,
        option: &'static str,
    ) -> Result<Option<usize>> {
        match candidates.len() {
            0 => Ok(None),
            1 => Ok(Some(candidates[0])),
            _ => Err(Error::Ambiguous {
                file: self.file.to_owned(),
                role: self.role,
                candidates: candidates
                    .iter()
                    .map(|&i| self.schema.field(i).name().clone())
                    .collect(),
                option,
            }),
        }
    }

    /// Three components chosen by an option (`--points`, `--translation`).
    fn chosen3(&self, choice: &ColumnChoice, what: &str) -> Result<Parts> {
        match choice {
            ColumnChoice::One(name) => self.shaped3(self.index_of_named(name, what)?),
            ColumnChoice::Flat(names) => {
                let names: Vec<&str> = names.iter().map(String::as_str).collect();
                if names.len() != 3 {
                    return Err(Error::BadChoice {
                        file: self.file.to_owned(),
                        reason: format!("the {what} needs 3 flat columns, got {}", names.len()),
                    });
                }
                self.flat_named(&names, what)
            }
        }
    }

    fn points(&self, options: &RecognizeOptions) -> Result<Parts> {
        if let Some(choice) = &options.points {
            return self.chosen3(choice, "points, named by --points");
        }
        let lower = self.flat_role(&["x", "y", "z"])?;
        let upper = self.flat_role(&["X", "Y", "Z"])?;
        match (lower, upper) {
            (Some(_), Some(_)) => Err(Error::Ambiguous {
                file: self.file.to_owned(),
                role: self.role,
                candidates: vec!["x, y, z".to_owned(), "X, Y, Z".to_owned()],
                option: "--points x,y,z or --points X,Y,Z",
            }),
            (Some(p), None) => Ok(p),
            (None, Some(mut p)) => {
                p.layout = Layout::UpperCase;
                Ok(p)
            }
            (None, None) => match self.single_candidate(self.candidates3(), "--points")? {
                Some(index) => self.shaped3(index),
                None => Err(self.no_role()),
            },
        }
    }

    fn quat(&self, options: &RecognizeOptions) -> Result<Parts> {
        let order_required = |column: String| Error::QuatOrderRequired {
            file: self.file.to_owned(),
            column,
        };
        let list = |index: usize| -> Result<Parts> {
            // Check the shape before asking for the order.
            self.list(index, 4, &[0, 1, 2, 3], Layout::FixedSizeList)?;
            let perm: [usize; 4] = match options.quat_order {
                Some(QuatOrder::Wxyz) => [0, 1, 2, 3],
                Some(QuatOrder::Xyzw) => [3, 0, 1, 2],
                None => return Err(order_required(self.schema.field(index).name().clone())),
            };
            self.list(index, 4, &perm, Layout::FixedSizeList)
        };
        match &options.quat {
            Some(ColumnChoice::One(name)) => {
                return list(self.index_of_named(name, "quaternion, named by --quat")?);
            }
            Some(ColumnChoice::Flat(names)) => {
                if names.len() != 4 {
                    return Err(Error::BadChoice {
                        file: self.file.to_owned(),
                        reason: format!(
                            "a quaternion needs 4 flat columns (--quat A,B,C,D), got {}",
                            names.len()
                        ),
                    });
                }
                // Component k (w, x, y, z) is the stored column perm[k].
                let perm: [usize; 4] = match options.quat_order {
                    Some(QuatOrder::Wxyz) => [0, 1, 2, 3],
                    Some(QuatOrder::Xyzw) => [3, 0, 1, 2],
                    None => return Err(order_required(names.join(","))),
                };
                let ordered: Vec<&str> = perm.iter().map(|&k| names[k].as_str()).collect();
                return self.flat_named(&ordered, "quaternion, named by --quat");
            }
            None => {}
        }
        if let Some(p) = self.flat_role(Role::Quaternion.flat_names())? {
            return Ok(p);
        }
        let candidates = self
            .schema
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, f)| list_of_floats(f).is_some_and(|(_, n)| n == 4))
            .map(|(i, _)| i)
            .collect();
        match self.single_candidate(candidates, "--quat")? {
            Some(index) => list(index),
            None => Err(self.no_role()),
        }
    }

    fn matrix(&self, options: &RecognizeOptions) -> Result<Parts> {
        let list = |index: usize| -> Result<Parts> {
            let field = self.schema.field(index);
            let mut column_major = options.matrix_order == MatrixOrder::ColumnMajor;
            let mut layout = Layout::FixedSizeList;
            if field.metadata().get(EXT_NAME).map(String::as_str) == Some(TENSOR) {
                layout = Layout::Tensor;
                let meta = field.metadata().get(EXT_META).map_or("", String::as_str);
                let bad = |reason: String| Error::BadTensor {
                    file: self.file.to_owned(),
                    column: field.name().clone(),
                    reason,
                };
                let (shape, permutation) = tensor_shape(meta).map_err(bad)?;
                if shape != [3, 3] {
                    return Err(bad(format!("tensor shape {shape:?} is not a 3x3 matrix")));
                }
                match permutation.as_deref() {
                    None | Some([0, 1]) => {}
                    // Stored transposed: the physical layout is column-major.
                    Some([1, 0]) => column_major = !column_major,
                    Some(p) => {
                        return Err(bad(format!(
                            "tensor permutation {p:?} is not [0, 1] or [1, 0]"
                        )));
                    }
                }
            }
            let perm: Vec<usize> = (0..9)
                .map(|k| if column_major { (k % 3) * 3 + k / 3 } else { k })
                .collect();
            self.list(index, 9, &perm, layout)
        };
        if let Some(name) = &options.matrix_column {
            return list(self.index_of_named(name, "rotation matrix, named by --matrix")?);
        }
        if let Some(p) = self.flat_role(Role::Matrix.flat_names())? {
            return Ok(p);
        }
        let candidates = self
            .schema
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, f)| list_of_floats(f).is_some_and(|(_, n)| n == 9))
            .map(|(i, _)| i)
            .collect();
        match self.single_candidate(candidates, "--matrix")? {
            Some(index) => list(index),
            None => Err(self.no_role()),
        }
    }

    fn incomplete(&self, found: String, missing: String) -> Error {
        Error::IncompletePose {
            file: self.file.to_owned(),
            found,
            missing,
            columns: describe_columns(self.schema),
        }
    }

    /// The quaternion of a pose whose translation (`found`, in words) is present.
    fn pose_quat(&self, options: &RecognizeOptions, found: &str) -> Result<Parts> {
        let qcx = Cx {
            role: Role::Quaternion,
            ..*self
        };
        match qcx.quat(options) {
            Ok(q) => Ok(q),
            Err(Error::NoRole { .. }) => {
                Err(self.incomplete(format!("translation {found}"), "no quaternion".to_owned()))
            }
            Err(Error::MissingColumn { column, what, .. }) => Err(self.incomplete(
                format!("translation {found}"),
                format!("the quaternion is missing column '{column}' ({what})"),
            )),
            Err(e) => Err(e),
        }
    }

    fn pose(&self, options: &RecognizeOptions) -> Result<Parts> {
        let words = |p: &Parts| p.names.join(", ");
        let (t, q) = if let Some(choice) = &options.translation {
            let t = self.chosen3(choice, "translation, named by --translation")?;
            let q = self.pose_quat(options, &words(&t))?;
            (t, q)
        } else {
            const T: [&str; 3] = ["tx", "ty", "tz"];
            match self.flat_find(&T)? {
                FlatFind::Whole(t) => {
                    let q = self.pose_quat(options, &words(&t))?;
                    (t, q)
                }
                FlatFind::Partial(present, missing) => {
                    let qcx = Cx {
                        role: Role::Quaternion,
                        ..*self
                    };
                    let quat = match qcx.quat(options) {
                        Ok(q) => format!("quaternion {} and ", words(&q)),
                        Err(_) => String::new(),
                    };
                    return Err(self.incomplete(
                        format!("{quat}translation column(s) {}", present.join(", ")),
                        format!("not {}", missing.join(", ")),
                    ));
                }
                FlatFind::Absent => {
                    let points = match &options.points {
                        Some(ColumnChoice::One(name)) => self.schema.index_of(name).ok(),
                        _ => None,
                    };
                    let candidates: Vec<usize> = self
                        .candidates3()
                        .into_iter()
                        .filter(|&i| Some(i) != points)
                        .collect();
                    if candidates.is_empty() {
                        return Err(self.no_role());
                    }
                    let qcx = Cx {
                        role: Role::Quaternion,
                        ..*self
                    };
                    // No quaternion: the list/struct columns are not a translation.
                    let q = match qcx.quat(options) {
                        Err(Error::NoRole { .. }) => return Err(self.no_role()),
                        other => other?,
                    };
                    let Some(index) = self.single_candidate(candidates, "--translation")? else {
                        return Err(self.no_role());
                    };
                    (self.shaped3(index)?, q)
                }
            }
        };
        if let Some(c) = t.components.iter().find(|c| q.components.contains(c)) {
            let name = self.schema.field(c.column_index()).name();
            return Err(Error::BadChoice {
                file: self.file.to_owned(),
                reason: format!(
                    "column '{name}' is chosen for both the translation and the quaternion"
                ),
            });
        }
        let layout = if q.layout == Layout::Flat {
            t.layout
        } else {
            q.layout
        };
        let mut p = t;
        p.layout = layout;
        p.components.extend(q.components);
        p.names.extend(q.names);
        p.types.extend(q.types);
        Ok(p)
    }

    fn finish(&self, parts: Parts) -> Result<RoleColumns> {
        let float = parts.types[0].1;
        if parts.types.iter().any(|(_, t)| *t != float) {
            let columns = parts
                .types
                .iter()
                .map(|(n, t)| format!("{n}: {}", t.data_type()))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(Error::MixedFloatTypes {
                file: self.file.to_owned(),
                role: self.role,
                columns,
            });
        }
        let mut columns: Vec<usize> = parts
            .components
            .iter()
            .map(Component::column_index)
            .collect();
        columns.sort_unstable();
        columns.dedup();
        for &c in &columns {
            check_unique_name(self.schema, self.file, c)?;
        }
        Ok(RoleColumns {
            role: self.role,
            float,
            layout: parts.layout,
            components: parts.components,
            columns,
            names: parts.names,
            file: self.file.to_owned(),
        })
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::sync::Arc;

    use arrow_schema::{DataType, Field, Fields, Schema};

    use super::*;

    fn f64_field(name: &str) -> Field {
        Field::new(name, DataType::Float64, false)
    }

    fn list(name: &str, n: i32, item: DataType) -> Field {
        Field::new(
            name,
            DataType::FixedSizeList(Arc::new(Field::new("item", item, false)), n),
            false,
        )
    }

    fn xyz(name: &str, item: DataType) -> Field {
        let children: Fields = ["x", "y", "z"]
            .iter()
            .map(|n| Field::new(*n, item.clone(), false))
            .collect();
        Field::new(name, DataType::Struct(children), false)
    }

    fn schema(fields: Vec<Field>) -> Schema {
        Schema::new(fields)
    }

    fn flat(names: &[&str]) -> Vec<Field> {
        names.iter().map(|n| f64_field(n)).collect()
    }

    fn xyzw() -> RecognizeOptions {
        RecognizeOptions {
            quat_order: Some(QuatOrder::Xyzw),
            ..RecognizeOptions::default()
        }
    }

    fn pose(s: &Schema, o: &RecognizeOptions) -> Result<RoleColumns> {
        find_role(s, "f", Role::Pose, o)
    }

    #[test]
    fn rerun_layout_is_a_pose_in_both_widths() {
        for item in [DataType::Float32, DataType::Float64] {
            let s = schema(vec![
                f64_field("time"),
                list("translation", 3, item.clone()),
                list("quaternion", 4, item.clone()),
            ]);
            let rc = pose(&s, &xyzw()).unwrap();
            let slot = |index, width, slot| Component::ListSlot { index, width, slot };
            assert_eq!(
                rc.components,
                [
                    slot(1, 3, 0),
                    slot(1, 3, 1),
                    slot(1, 3, 2),
                    slot(2, 4, 3),
                    slot(2, 4, 0),
                    slot(2, 4, 1),
                    slot(2, 4, 2),
                ]
            );
            assert_eq!(rc.columns, [1, 2]);
            assert_eq!(rc.layout, Layout::FixedSizeList);
            // Without the quaternion's order: asked for, not guessed.
            let e = pose(&s, &RecognizeOptions::default()).unwrap_err();
            assert!(matches!(e, Error::QuatOrderRequired { .. }), "{e}");
        }
        // A list of 3 without a quaternion is not a translation (points, maybe).
        let s = schema(vec![list("p", 3, DataType::Float32)]);
        assert!(matches!(pose(&s, &xyzw()), Err(Error::NoRole { .. })));
        // The points column is never the translation.
        let s = schema(vec![
            list("p", 3, DataType::Float64),
            list("t", 3, DataType::Float64),
            list("q", 4, DataType::Float64),
        ]);
        let e = pose(&s, &xyzw()).unwrap_err();
        assert!(
            matches!(&e, Error::Ambiguous { option: "--translation", candidates, .. }
                if candidates == &["p", "t"]),
            "{e}"
        );
        assert!(e.to_string().contains("pose's translation"), "{e}");
        let o = RecognizeOptions {
            points: Some(ColumnChoice::One("p".into())),
            ..xyzw()
        };
        assert_eq!(pose(&s, &o).unwrap().columns, [1, 2]);
        let o = RecognizeOptions {
            translation: Some(ColumnChoice::One("p".into())),
            ..xyzw()
        };
        assert_eq!(pose(&s, &o).unwrap().columns, [0, 2]);
    }

    #[test]
    fn struct_and_flat_named_translations() {
        let mut fields = vec![xyz("pos", DataType::Float64)];
        fields.extend(flat(&["qw", "qx", "qy", "qz"]));
        let s = schema(fields);
        let rc = pose(&s, &RecognizeOptions::default()).unwrap();
        assert_eq!(rc.layout, Layout::Struct);
        assert_eq!(rc.names[..3], ["pos.x", "pos.y", "pos.z"]);
        assert!(matches!(
            rc.components[0],
            Component::StructChild { index: 0, child: 0 }
        ));

        let s = schema(flat(&["a", "b", "c", "i", "j", "k", "r"]));
        let o = RecognizeOptions {
            translation: Some(ColumnChoice::Flat(vec!["a".into(), "b".into(), "c".into()])),
            quat: Some(ColumnChoice::Flat(vec![
                "i".into(),
                "j".into(),
                "k".into(),
                "r".into(),
            ])),
            ..xyzw()
        };
        let rc = pose(&s, &o).unwrap();
        assert_eq!(rc.names, ["a", "b", "c", "r", "i", "j", "k"]);
        assert_eq!(rc.layout, Layout::Flat);
        // Four flat names without an order are refused, naming them.
        let o2 = RecognizeOptions {
            quat_order: None,
            ..o.clone()
        };
        let e = pose(&s, &o2).unwrap_err();
        assert!(
            matches!(&e, Error::QuatOrderRequired { column, .. } if column == "i,j,k,r"),
            "{e}"
        );
        // One column for both parts is refused.
        let o3 = RecognizeOptions {
            translation: Some(ColumnChoice::Flat(vec!["a".into(), "b".into(), "i".into()])),
            ..o.clone()
        };
        let e = pose(&s, &o3).unwrap_err();
        assert!(matches!(e, Error::BadChoice { .. }), "{e}");
        // A name given twice is refused.
        let o4 = RecognizeOptions {
            points: Some(ColumnChoice::Flat(vec!["a".into(), "a".into(), "b".into()])),
            ..RecognizeOptions::default()
        };
        let e = find_role(&s, "f", Role::Points, &o4).unwrap_err();
        assert!(matches!(e, Error::BadChoice { .. }), "{e}");
        // Points under other names.
        let o5 = RecognizeOptions {
            points: Some(ColumnChoice::Flat(vec!["c".into(), "a".into(), "b".into()])),
            ..RecognizeOptions::default()
        };
        let rc = find_role(&s, "f", Role::Points, &o5).unwrap();
        assert_eq!(rc.columns, [0, 1, 2]);
        assert_eq!(rc.names, ["c", "a", "b"]);
        assert_eq!(rc.components[0], Component::Column { index: 2 });
    }

    #[test]
    fn half_a_pose_is_an_error_and_no_translation_is_no_pose() {
        let s = schema(flat(&["tx", "ty", "tz"]));
        let e = pose(&s, &xyzw()).unwrap_err();
        assert!(matches!(e, Error::IncompletePose { .. }), "{e}");
        let m = e.to_string();
        assert!(
            m.contains("tx, ty, tz") && m.contains("no quaternion"),
            "{m}"
        );

        let s = schema(flat(&["tx", "ty", "qw", "qx", "qy", "qz"]));
        let e = pose(&s, &xyzw()).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, Error::IncompletePose { .. }), "{m}");
        assert!(m.contains("qw, qx, qy, qz") && m.contains("not tz"), "{m}");

        let s = schema(flat(&["tx", "ty", "tz", "qw", "qx", "qy"]));
        let e = pose(&s, &xyzw()).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, Error::IncompletePose { .. }), "{m}");
        assert!(m.contains("'qz'"), "{m}");

        let s = schema(flat(&["qw", "qx", "qy", "qz"]));
        assert!(matches!(pose(&s, &xyzw()), Err(Error::NoRole { .. })));
        // recognise reports half a pose as a problem.
        let s = schema(flat(&["tx", "ty", "tz", "x"]));
        let rec = recognise(&s, "f", &xyzw());
        assert!(rec.roles.is_empty());
        assert!(
            rec.problems
                .iter()
                .any(|p| matches!(p, Error::IncompletePose { .. }))
        );
    }

    #[test]
    fn partial_flat_sets_never_fall_back() {
        // qw, qx, qy beside a list of 4: the missing qz, not the list.
        let mut fields = flat(&["qw", "qx", "qy"]);
        fields.push(list("q", 4, DataType::Float64));
        let e = find_role(&schema(fields), "f", Role::Quaternion, &xyzw()).unwrap_err();
        assert!(
            matches!(&e, Error::MissingColumn { column, .. } if column == "qz"),
            "{e}"
        );
        // x, y beside X, Y, Z.
        let e = find_role(
            &schema(flat(&["x", "y", "X", "Y", "Z"])),
            "f",
            Role::Points,
            &xyzw(),
        )
        .unwrap_err();
        assert!(
            matches!(&e, Error::MissingColumn { column, .. } if column == "z"),
            "{e}"
        );
        assert!(e.to_string().contains("found x, y of x, y, z"), "{e}");
        // Partial r00..r22 beside a list of 9.
        let mut fields = flat(&["r00", "r01"]);
        fields.push(list("m", 9, DataType::Float64));
        let e = find_role(&schema(fields), "f", Role::Matrix, &xyzw()).unwrap_err();
        assert!(matches!(e, Error::MissingColumn { .. }), "{e}");
    }

    #[test]
    fn lower_and_upper_case_points_are_ambiguous() {
        let s = schema(flat(&["x", "y", "z", "X", "Y", "Z"]));
        let e = find_role(&s, "f", Role::Points, &RecognizeOptions::default()).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, Error::Ambiguous { .. }), "{m}");
        assert!(
            m.contains("'x, y, z'") && m.contains("'X, Y, Z'") && m.contains("--points"),
            "{m}"
        );
        let o = RecognizeOptions {
            points: Some(ColumnChoice::Flat(vec!["X".into(), "Y".into(), "Z".into()])),
            ..RecognizeOptions::default()
        };
        assert_eq!(
            find_role(&s, "f", Role::Points, &o).unwrap().columns,
            [3, 4, 5]
        );
        // A struct with both x and X children.
        let children: Fields = ["x", "X", "y", "z"]
            .iter()
            .map(|n| Field::new(*n, DataType::Float64, false))
            .collect();
        let s = schema(vec![Field::new("p", DataType::Struct(children), false)]);
        let e = find_role(&s, "f", Role::Points, &RecognizeOptions::default()).unwrap_err();
        assert!(matches!(e, Error::BadChoice { .. }), "{e}");
    }

    #[test]
    fn missing_column_messages_list_the_file_and_the_flags() {
        let s = schema(vec![
            Field::new("id", DataType::Int64, false),
            f64_field("a"),
            list("l", 2, DataType::Float32),
        ]);
        let m = find_role(&s, "f.arrow", Role::Points, &RecognizeOptions::default())
            .unwrap_err()
            .to_string();
        for needle in [
            "f.arrow: no points columns: expected x, y, z",
            "id: Int64",
            "a: Float64",
            "l: FixedSizeList<Float32, 2>",
            "--points COL or --points A,B,C",
        ] {
            assert!(m.contains(needle), "{m:?} lacks {needle:?}");
        }
        let m = find_role(&s, "f", Role::Quaternion, &RecognizeOptions::default())
            .unwrap_err()
            .to_string();
        assert!(m.contains("--quat") && m.contains("--quat-order"), "{m}");
        let m = find_role(&s, "f", Role::Matrix, &RecognizeOptions::default())
            .unwrap_err()
            .to_string();
        assert!(m.contains("--matrix"), "{m}");
        let m = pose(&schema(flat(&["tx", "ty", "tz"])), &xyzw())
            .unwrap_err()
            .to_string();
        assert!(m.contains("--translation") && m.contains("--quat"), "{m}");

        // A named weight column that is missing is named.
        let o = RecognizeOptions {
            weight_column: Some("w".into()),
            ..RecognizeOptions::default()
        };
        let e = find_role(&s, "f", Role::Weight, &o).unwrap_err();
        assert!(
            matches!(&e, Error::MissingColumn { column, .. } if column == "w"),
            "{e}"
        );
        assert!(e.to_string().contains("'w'") && e.to_string().contains("--weight"));
        // So is a group column.
        let e = find_group_column(&s, "f", "g").unwrap_err();
        assert!(
            matches!(&e, Error::MissingColumn { column, .. } if column == "g"),
            "{e}"
        );
        assert!(e.to_string().contains("--group") && e.to_string().contains("id: Int64"));

        // Wide files: the first 16 columns and how many more.
        let wide = schema((0..100).map(|i| f64_field(&format!("c{i}"))).collect());
        let d = describe_columns(&wide);
        assert!(d.contains("c15: Float64") && !d.contains("c16") && d.ends_with("(and 84 more)"));
        assert_eq!(describe_columns(&schema(vec![])), "the file has no columns");
    }

    fn tensor(meta: &str) -> Schema {
        let mut md = HashMap::new();
        md.insert(EXT_NAME.to_owned(), TENSOR.to_owned());
        md.insert(EXT_META.to_owned(), meta.to_owned());
        schema(vec![list("R", 9, DataType::Float64).with_metadata(md)])
    }

    #[test]
    fn tensor_metadata_is_read_as_json() {
        let matrix = |meta: &str| {
            find_role(
                &tensor(meta),
                "f",
                Role::Matrix,
                &RecognizeOptions::default(),
            )
        };
        // "shape" elsewhere (a string, a nested key) does not fool the reader.
        for meta in [
            r#"{"dim_names": ["shape", "col"], "shape": [3, 3]}"#,
            r#"{"extra": {"shape": [9], "permutation": [7]}, "shape": [3, 3]}"#,
            r#"{"note": "\"shape\": [9]", "shape": [3, 3], "permutation": null}"#,
        ] {
            let rc = matrix(meta).unwrap_or_else(|e| panic!("{meta}: {e}"));
            assert_eq!(rc.layout, Layout::Tensor);
            assert_eq!(
                rc.components[1],
                Component::ListSlot {
                    index: 0,
                    width: 9,
                    slot: 1
                }
            );
        }
        // A top-level permutation [1, 0] is column-major storage.
        let rc = matrix(r#"{"permutation": [1, 0], "shape": [3, 3]}"#).unwrap();
        assert_eq!(
            rc.components[1],
            Component::ListSlot {
                index: 0,
                width: 9,
                slot: 3
            }
        );
        for (meta, needle) in [
            (r#"{"shape": [3, 3"#, "not valid JSON"),
            ("", "not valid JSON"),
            ("[3, 3]", "not a JSON object"),
            (r#"{"dims": [3, 3]}"#, "without a shape"),
            (r#"{"shape": "3x3"}"#, "not an array of integers"),
            (r#"{"shape": [9]}"#, "is not a 3x3 matrix"),
            (r#"{"shape": [3, 3], "permutation": [0, 2]}"#, "permutation"),
        ] {
            let e = matrix(meta).unwrap_err();
            assert!(matches!(e, Error::BadTensor { .. }), "{meta}: {e}");
            assert!(e.to_string().contains(needle), "{meta}: {e}");
            assert!(e.to_string().contains("'R'"), "{meta}: {e}");
        }
    }
}
