//! How one role's columns are found in a schema: flat column sets, `FixedSizeList`, `Struct`
//! and `arrow.fixed_shape_tensor` columns, and the errors that name what is missing.

use arrow_schema::{DataType, Field, Schema};

use crate::Result;
use crate::error::Error;
use crate::role::{FloatType, MatrixOrder, QuatOrder, Role};

use super::{
    ColumnChoice, Component, Layout, RecognizeOptions, RoleColumns, check_unique_name,
    describe_columns,
};

/// Components found so far, before the float types are reconciled.
pub(super) struct Parts {
    layout: Layout,
    components: Vec<Component>,
    names: Vec<String>,
    types: Vec<(String, FloatType)>,
}

pub(super) struct Cx<'s> {
    pub(super) schema: &'s Schema,
    pub(super) file: &'s str,
    pub(super) role: Role,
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

pub(super) const EXT_NAME: &str = "ARROW:extension:name";
pub(super) const EXT_META: &str = "ARROW:extension:metadata";
pub(super) const TENSOR: &str = "arrow.fixed_shape_tensor";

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

    pub(super) fn no_role(&self) -> Error {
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
    pub(super) fn flat_role(&self, names: &[&str]) -> Result<Option<Parts>> {
        match self.flat_find(names)? {
            FlatFind::Absent => Ok(None),
            FlatFind::Whole(p) => Ok(Some(p)),
            FlatFind::Partial(present, missing) => Err(self.partial(names, &present, &missing)),
        }
    }

    /// Flat columns named by an option (`what` says which): each must exist, once.
    pub(super) fn flat_named(&self, names: &[&str], what: &str) -> Result<Parts> {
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

    pub(super) fn points(&self, options: &RecognizeOptions) -> Result<Parts> {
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

    pub(super) fn quat(&self, options: &RecognizeOptions) -> Result<Parts> {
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

    pub(super) fn matrix(&self, options: &RecognizeOptions) -> Result<Parts> {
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

    pub(super) fn pose(&self, options: &RecognizeOptions) -> Result<Parts> {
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

    pub(super) fn finish(&self, parts: Parts) -> Result<RoleColumns> {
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
