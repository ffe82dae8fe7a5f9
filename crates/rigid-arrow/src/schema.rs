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

/// How a role is stored, for reports (`rigid inspect`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// The project's own flat columns (`x, y, z`, `qw, qx, qy, qz`, …).
    Flat,
    /// Upper-case flat `X, Y, Z` (PDAL).
    UpperCase,
    /// One `FixedSizeList<float, n>` column (for a pose: its quaternion part).
    FixedSizeList,
    /// One `Struct{x, y, z}` column.
    Struct,
    /// One `arrow.fixed_shape_tensor` column of shape `[3, 3]`.
    Tensor,
}

/// Choices the caller states for recognition (the CLI's flags).
#[derive(Clone, Debug, Default)]
pub struct RecognizeOptions {
    /// Column holding the points (`--points`): a `FixedSizeList<float, 3>` or `Struct{x, y, z}`.
    pub points_column: Option<String>,
    /// Column holding the quaternions (`--quat`): a `FixedSizeList<float, 4>`.
    pub quat_column: Option<String>,
    /// Order of a list-of-4 quaternion (`--quat-order`); no default.
    pub quat_order: Option<QuatOrder>,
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
    /// types, ambiguous, quaternion order not stated, bad tensor metadata).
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
/// A role whose columns are absent, or only partly present, is not reported; a role whose
/// columns are present but unusable is reported in [`Recognition::problems`].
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
/// Flat columns by name win; otherwise a FixedSizeList/Struct/tensor column is used when it is
/// the only candidate for the role or when `options` names it.
///
/// # Errors
/// [`Error::NoRole`] when none of the role's columns is present; [`Error::MissingColumn`] when
/// some are (or a named column does not exist); [`Error::WrongType`], [`Error::MixedFloatTypes`],
/// [`Error::Ambiguous`] (naming the option that resolves it), [`Error::QuatOrderRequired`],
/// [`Error::BadTensor`].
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
        Role::Pose => {
            let t = cx.flat(&["tx", "ty", "tz"])?;
            let q = cx.quat(options)?;
            let layout = q.layout;
            let mut p = t;
            p.layout = layout;
            p.components.extend(q.components);
            p.names.extend(q.names);
            p
        }
        Role::Weight => {
            let name = options.weight_column.as_deref().unwrap_or("weight");
            cx.flat(&[name])?
        }
        Role::RotationVector | Role::Euler | Role::Twist | Role::PlanarPose => {
            cx.flat(role.flat_names())?
        }
    };
    cx.finish(parts)
}

/// The index of the column named `name` for grouping: an integer, string or dictionary column.
///
/// # Errors
/// [`Error::MissingColumn`] (reported under the weight-free wording "group") or
/// [`Error::WrongType`].
pub fn find_group_column(schema: &Schema, file: &str, name: &str) -> Result<usize> {
    let Ok(index) = schema.index_of(name) else {
        return Err(Error::Malformed {
            file: file.to_owned(),
            reason: format!("missing group column '{name}'"),
        });
    };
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

/// The integers of the JSON array under `"key"` in a flat JSON object, if present.
fn json_int_array(json: &str, key: &str) -> Option<Result<Vec<i64>, ()>> {
    let quoted = format!("\"{key}\"");
    let at = json.find(&quoted)? + quoted.len();
    let rest = json[at..].trim_start();
    let Some(rest) = rest.strip_prefix(':') else {
        return Some(Err(()));
    };
    let rest = rest.trim_start();
    let Some(rest) = rest.strip_prefix('[') else {
        return Some(Err(()));
    };
    let Some(end) = rest.find(']') else {
        return Some(Err(()));
    };
    let inner = rest[..end].trim();
    if inner.is_empty() {
        return Some(Ok(Vec::new()));
    }
    Some(
        inner
            .split(',')
            .map(|s| s.trim().parse::<i64>().map_err(|_| ()))
            .collect(),
    )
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

    /// Flat columns `names`, all required. `NoRole` when none is present.
    fn flat(&self, names: &[&str]) -> Result<Parts> {
        let found: Vec<Option<usize>> =
            names.iter().map(|n| self.schema.index_of(n).ok()).collect();
        if found.iter().all(Option::is_none) {
            return Err(Error::NoRole {
                file: self.file.to_owned(),
                role: self.role,
            });
        }
        let mut parts = Parts {
            layout: Layout::Flat,
            components: Vec::new(),
            names: Vec::new(),
            types: Vec::new(),
        };
        for (name, idx) in names.iter().zip(&found) {
            let Some(index) = *idx else {
                return Err(Error::MissingColumn {
                    file: self.file.to_owned(),
                    role: self.role,
                    column: (*name).to_owned(),
                });
            };
            let dt = self.schema.field(index).data_type();
            let ft = float_type(dt).ok_or_else(|| self.err_type(name, dt, "Float32 or Float64"))?;
            parts.components.push(Component::Column { index });
            parts.names.push((*name).to_owned());
            parts.types.push(((*name).to_owned(), ft));
        }
        Ok(parts)
    }

    fn index_of_named(&self, name: &str) -> Result<usize> {
        self.schema
            .index_of(name)
            .map_err(|_| Error::MissingColumn {
                file: self.file.to_owned(),
                role: self.role,
                column: name.to_owned(),
            })
    }

    /// A list column of `width` floats, slot `perm[k]` holding component k.
    fn list(&self, index: usize, width: usize, perm: &[usize], layout: Layout) -> Result<Parts> {
        let field = self.schema.field(index);
        let name = field.name();
        let Some((ft, n)) = list_of_floats(field).filter(|&(_, n)| n == width) else {
            let expected = match width {
                3 => "FixedSizeList<Float32|Float64, 3>",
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

    /// A struct column with float children named `names` (or their upper-case forms).
    fn strukt(&self, index: usize, names: &[&str]) -> Result<Parts> {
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
        for n in names {
            let upper = n.to_uppercase();
            let Some((child, f)) = children
                .iter()
                .enumerate()
                .find(|(_, f)| f.name() == n)
                .or_else(|| {
                    children
                        .iter()
                        .enumerate()
                        .find(|(_, f)| *f.name() == upper)
                })
            else {
                return Err(Error::MissingColumn {
                    file: self.file.to_owned(),
                    role: self.role,
                    column: format!("{}.{n}", field.name()),
                });
            };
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

    fn points(&self, options: &RecognizeOptions) -> Result<Parts> {
        const IDENTITY: [usize; 3] = [0, 1, 2];
        let shaped = |index: usize| -> Result<Parts> {
            let field = self.schema.field(index);
            if matches!(field.data_type(), DataType::Struct(_)) {
                self.strukt(index, &["x", "y", "z"])
            } else {
                self.list(index, 3, &IDENTITY, Layout::FixedSizeList)
            }
        };
        if let Some(name) = &options.points_column {
            return shaped(self.index_of_named(name)?);
        }
        let lower = self.flat(&["x", "y", "z"]);
        if !matches!(
            lower,
            Err(Error::NoRole { .. } | Error::MissingColumn { .. })
        ) {
            return lower;
        }
        let upper = self.flat(&["X", "Y", "Z"]);
        if let Ok(mut p) = upper {
            p.layout = Layout::UpperCase;
            return Ok(p);
        }
        if !matches!(
            upper,
            Err(Error::NoRole { .. } | Error::MissingColumn { .. })
        ) {
            return upper;
        }
        let candidates = self
            .schema
            .fields()
            .iter()
            .enumerate()
            .filter(|(_, f)| {
                list_of_floats(f).is_some_and(|(_, n)| n == 3) || Self::is_xyz_struct(f)
            })
            .map(|(i, _)| i)
            .collect();
        match self.single_candidate(candidates, "--points")? {
            Some(index) => shaped(index),
            // Report the flat problem (missing z, …) or the absence of the role.
            None => match lower {
                Err(Error::MissingColumn { .. }) => lower,
                _ => upper,
            },
        }
    }

    fn quat(&self, options: &RecognizeOptions) -> Result<Parts> {
        let list = |index: usize| -> Result<Parts> {
            // Check the shape before asking for the order.
            self.list(index, 4, &[0, 1, 2, 3], Layout::FixedSizeList)?;
            let perm: [usize; 4] = match options.quat_order {
                Some(QuatOrder::Wxyz) => [0, 1, 2, 3],
                Some(QuatOrder::Xyzw) => [3, 0, 1, 2],
                None => {
                    return Err(Error::QuatOrderRequired {
                        file: self.file.to_owned(),
                        column: self.schema.field(index).name().clone(),
                    });
                }
            };
            self.list(index, 4, &perm, Layout::FixedSizeList)
        };
        if let Some(name) = &options.quat_column {
            return list(self.index_of_named(name)?);
        }
        let flat = self.flat(&["qw", "qx", "qy", "qz"]);
        if !matches!(
            flat,
            Err(Error::NoRole { .. } | Error::MissingColumn { .. })
        ) {
            return flat;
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
            None => flat,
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
                match json_int_array(meta, "shape") {
                    Some(Ok(s)) if s == [3, 3] => {}
                    Some(Ok(s)) => {
                        return Err(bad(format!("tensor shape {s:?} is not a 3x3 matrix")));
                    }
                    _ => return Err(bad(format!("tensor metadata without a shape: {meta:?}"))),
                }
                match json_int_array(meta, "permutation") {
                    None => {}
                    Some(Ok(p)) if p == [0, 1] => {}
                    // Stored transposed: the physical layout is column-major.
                    Some(Ok(p)) if p == [1, 0] => column_major = !column_major,
                    Some(_) => {
                        return Err(bad("tensor permutation is not [0, 1] or [1, 0]".into()));
                    }
                }
            }
            let perm: Vec<usize> = (0..9)
                .map(|k| if column_major { (k % 3) * 3 + k / 3 } else { k })
                .collect();
            self.list(index, 9, &perm, layout)
        };
        if let Some(name) = &options.matrix_column {
            return list(self.index_of_named(name)?);
        }
        let flat = self.flat(Role::Matrix.flat_names());
        if !matches!(
            flat,
            Err(Error::NoRole { .. } | Error::MissingColumn { .. })
        ) {
            return flat;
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
            None => flat,
        }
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
