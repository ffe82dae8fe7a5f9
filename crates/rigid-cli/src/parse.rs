//! The values given on the command line that are more than one number: poses, quaternions,
//! comma-separated number lists, benchmark sizes and tolerances. Every function returns an
//! error naming the flag and the value for any input it refuses, and never panics.

use std::fmt;

use rigid_arrow::ColumnChoice;

/// A flag's value that does not parse, as one line naming the flag and the value (exit 2).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UsageError(pub String);

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// Parse a comma-separated list of exactly `n` finite numbers (Rust float syntax, spaces
/// around each number allowed), for the flag named `flag` in the message.
///
/// # Errors
/// [`UsageError`] when an item is not a number, is NaN or ±∞ (also by overflow, `1e309`), or
/// the count is not `n`.
pub fn parse_floats(s: &str, n: usize, flag: &str) -> Result<Vec<f64>, UsageError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(UsageError(format!(
            "{flag} expects {n} finite comma-separated numbers, got '{s}'"
        ))),
    }
}

/// The unit quaternion `[w, x, y, z]` (scalar first, CONVENTIONS.md at the repository root) of the finite `q` given
/// for `flag`: `q / ‖q‖` as the core's `UnitQuat::try_from_wxyz` computes it, which scales huge
/// (1e200) or tiny (1e-320) finite components first so that they neither overflow nor underflow.
///
/// # Errors
/// [`UsageError`] when `q` does not hold 4 finite components or has zero norm.
pub fn unit_quat(q: &[f64], flag: &str) -> Result<[f64; 4], UsageError> {
    let Ok(q) = <[f64; 4]>::try_from(q) else {
        return Err(UsageError(format!(
            "{flag}: a quaternion has 4 components, got {}",
            q.len()
        )));
    };
    if !q.iter().all(|v| v.is_finite()) {
        return Err(UsageError(format!(
            "{flag}: the quaternion has a non-finite component"
        )));
    }
    rigid_core::f64::UnitQuat::try_from_wxyz(q[0], q[1], q[2], q[3])
        .map(rigid_core::f64::UnitQuat::to_wxyz)
        .ok_or_else(|| UsageError(format!("{flag}: the quaternion has zero norm")))
}

/// Parse `--pose "tx,ty,tz,qw,qx,qy,qz"` (world-from-body, CONVENTIONS.md at the repository root): the translation
/// as given and the quaternion normalised by [`unit_quat`].
///
/// # Errors
/// [`UsageError`] as [`parse_floats`] (7 numbers) and [`unit_quat`].
pub fn parse_pose(s: &str) -> Result<[f64; 7], UsageError> {
    let v = parse_floats(s, 7, "--pose")?;
    let q = unit_quat(&v[3..], "--pose")?;
    Ok([v[0], v[1], v[2], q[0], q[1], q[2], q[3]])
}

/// Parse `integrate --initial "qw,qx,qy,qz"`: the initial orientation, normalised.
///
/// # Errors
/// [`UsageError`] as [`parse_floats`] (4 numbers) and [`unit_quat`].
pub fn parse_initial(s: &str) -> Result<[f64; 4], UsageError> {
    unit_quat(&parse_floats(s, 4, "--initial")?, "--initial")
}

/// Parse `bench --sizes N,N,…` (element counts with the suffixes of
/// [`rigid_bench::parse_sizes`]): at least one, every one positive.
///
/// # Errors
/// [`UsageError`] naming the item that is not a positive size, or the whole value when it
/// holds no size.
pub fn parse_sizes(s: &str) -> Result<Vec<usize>, UsageError> {
    let v = rigid_bench::parse_sizes(s).map_err(|e| UsageError(e.to_string()))?;
    if v.is_empty() {
        return Err(UsageError(format!(
            "--sizes expects comma-separated element counts, got '{s}'"
        )));
    }
    Ok(v)
}

/// Parse a column choice for `flag` (`--points`, `--translation`: `flat` = 3; `--quat`:
/// `flat` = 4): one name is one column (a `FixedSizeList` or `Struct`), `flat` comma-separated
/// names are flat columns in component order. Names are taken exactly as given (no trimming);
/// a name cannot contain a comma.
///
/// # Errors
/// [`UsageError`] for an empty name, a name given twice, or a count other than 1 and `flat`.
pub fn parse_columns(s: &str, flat: usize, flag: &str) -> Result<ColumnChoice, UsageError> {
    let names: Vec<&str> = s.split(',').collect();
    if names.iter().any(|n| n.is_empty()) {
        return Err(UsageError(format!("{flag}: empty column name in '{s}'")));
    }
    for (k, n) in names.iter().enumerate() {
        if names[..k].contains(n) {
            return Err(UsageError(format!("{flag}: column '{n}' is named twice")));
        }
    }
    match names.len() {
        1 => Ok(ColumnChoice::One(s.to_owned())),
        n if n == flat => Ok(ColumnChoice::Flat(
            names.into_iter().map(str::to_owned).collect(),
        )),
        n => Err(UsageError(format!(
            "{flag} takes one column or {flat} comma-separated flat columns, got {n} names in '{s}'"
        ))),
    }
}

/// `--points COL` or `--points A,B,C` ([`parse_columns`]).
///
/// # Errors
/// [`UsageError`] as [`parse_columns`].
pub fn parse_points(s: &str) -> Result<ColumnChoice, UsageError> {
    parse_columns(s, 3, "--points")
}

/// `--translation COL` or `--translation A,B,C` ([`parse_columns`]).
///
/// # Errors
/// [`UsageError`] as [`parse_columns`].
pub fn parse_translation(s: &str) -> Result<ColumnChoice, UsageError> {
    parse_columns(s, 3, "--translation")
}

/// `--quat COL` or `--quat A,B,C,D` ([`parse_columns`]).
///
/// # Errors
/// [`UsageError`] as [`parse_columns`].
pub fn parse_quat(s: &str) -> Result<ColumnChoice, UsageError> {
    parse_columns(s, 4, "--quat")
}

/// Check `validate --tolerance` (finite, ≥ 0): a NaN tolerance would let every row pass.
///
/// # Errors
/// [`UsageError`] for a NaN, infinite or negative tolerance.
pub fn check_tolerance(tolerance: Option<f64>) -> Result<(), UsageError> {
    match tolerance {
        Some(t) if !(t.is_finite() && t >= 0.0) => Err(UsageError(format!(
            "--tolerance must be a finite number ≥ 0, got {t}"
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_and_quaternions() {
        assert_eq!(
            parse_pose(" 1, -2 ,3e0,2,0,0,0").unwrap(),
            [1.0, -2.0, 3.0, 1.0, 0.0, 0.0, 0.0]
        );
        let h = std::f64::consts::FRAC_1_SQRT_2;
        for s in [
            "0,0,0,1e200,1e200,0,0",
            "0,0,0,1e-320,1e-320,0,0",
            "0,0,0,3,3,0,0",
        ] {
            let p = parse_pose(s).unwrap();
            assert!(
                (p[3] - h).abs() < 1e-15 && (p[4] - h).abs() < 1e-15,
                "{s}: {p:?}"
            );
        }
        assert_eq!(parse_initial("0,0,0,-5").unwrap(), [0.0, 0.0, 0.0, -1.0]);
        for s in [
            "",
            "1,2,3,1,0,0",
            "1,2,3,1,0,0,0,0",
            "1,2,3,nan,0,0,0",
            "1e309,0,0,1,0,0,0",
            "0,0,0,0,-0,0,0",
            "1;2;3;1;0;0;0",
        ] {
            let e = parse_pose(s).unwrap_err();
            assert!(
                e.0.starts_with("--pose") && e.0.lines().count() == 1,
                "{s}: {e}"
            );
        }
        assert!(unit_quat(&[1.0, 0.0, 0.0], "--q").is_err());
        assert!(unit_quat(&[f64::INFINITY, 0.0, 0.0, 0.0], "--q").is_err());
    }

    #[test]
    fn column_choices() {
        assert_eq!(parse_points("p").unwrap(), ColumnChoice::One("p".into()));
        assert_eq!(
            parse_points("lon,lat,alt").unwrap(),
            ColumnChoice::Flat(vec!["lon".into(), "lat".into(), "alt".into()])
        );
        assert_eq!(
            parse_quat("a,b,c,d").unwrap(),
            ColumnChoice::Flat(vec!["a".into(), "b".into(), "c".into(), "d".into()])
        );
        for (s, flat) in [
            ("a,b", 3),
            ("a,b,c,d", 3),
            ("a,b,c", 4),
            ("", 3),
            ("a,,b", 3),
        ] {
            let e = parse_columns(s, flat, "--x").unwrap_err();
            assert!(e.0.starts_with("--x"), "{s}: {e}");
        }
        assert!(
            parse_translation("a,b,a")
                .unwrap_err()
                .0
                .contains("'a' is named twice")
        );
    }

    #[test]
    fn sizes_and_tolerances() {
        assert_eq!(parse_sizes("1k, 2Ki,3_000").unwrap(), [1000, 2048, 3000]);
        for s in ["", ",", "0", "abc", "-1", "99999999999999999999M"] {
            assert!(parse_sizes(s).is_err(), "{s}");
        }
        assert!(check_tolerance(None).is_ok() && check_tolerance(Some(0.0)).is_ok());
        for t in [f64::NAN, -1e-300, f64::INFINITY] {
            assert!(check_tolerance(Some(t)).is_err(), "{t}");
        }
    }
}
