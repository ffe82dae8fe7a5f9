//! The command-line target: the `rigid` argument parser (clap) and the value parsers of
//! `rigid_cli::parse` on arbitrary bytes.
//!
//! Input layout: the bytes split on NUL are an argument vector (after the program name), given
//! to clap as raw OS strings (so invalid UTF-8 reaches it too); each argument that is UTF-8 is
//! also given to every value parser directly (as a pose, an initial quaternion, a list of 0 to
//! 8 numbers, benchmark sizes). The first 32 bytes, when there are that many, are also four raw
//! f64 components for `unit_quat`, so every bit pattern (NaN, ±∞, subnormals, ±0) reaches it.
//!
//! Properties: nothing panics (clap's own checks of the command definition included, under
//! debug assertions); an accepted pose or quaternion is finite, unit-norm within `UNIT_TOL` and
//! points the way of what was given; an accepted number list has the asked length, finite
//! entries, each one what `str::parse::<f64>` makes of its item; accepted sizes are positive;
//! what clap accepts passes through the same value parsers the commands call.

use std::ffi::OsString;
use std::os::unix::ffi::OsStringExt;

use clap::Parser;
use rigid_cli::cli::{Cli, Command};
use rigid_cli::parse::{
    check_tolerance, parse_floats, parse_initial, parse_pose, parse_sizes, unit_quat,
};

/// An accepted quaternion's norm is within this of 1 (the parsers work in f64; a handful of
/// roundings on components of magnitude ≤ 1).
const UNIT_TOL: f64 = 1e-14;
/// Most arguments taken from one input (bounds the time per input).
const MAX_ARGS: usize = 256;

/// A quaternion accepted from `given` (4 finite components, not all zero): unit norm, and each
/// component has the sign of the given one (or is zero), and the largest given component stays
/// at least 1/2 (it is 1 after the scaling, and the scaled norm is at most 2).
fn check_quat(q: &[f64; 4], given: &[f64], what: &str) {
    assert!(q.iter().all(|v| v.is_finite()), "{what}: {q:?} not finite");
    let n2: f64 = q.iter().map(|v| v * v).sum();
    assert!((n2 - 1.0).abs() <= UNIT_TOL, "{what}: ‖q‖² = {n2}");
    assert_eq!(
        given.len(),
        4,
        "{what}: accepted {} components",
        given.len()
    );
    let mut k = 0;
    for i in 0..4 {
        assert!(
            q[i] == 0.0 || q[i].signum() == given[i].signum(),
            "{what}: component {i} is {} from {}",
            q[i],
            given[i]
        );
        if given[i].abs() > given[k].abs() {
            k = i;
        }
    }
    assert!(
        q[k].abs() >= 0.5,
        "{what}: largest component {k} became {}",
        q[k]
    );
}

/// `unit_quat` on `given`: accepted exactly when it is 4 finite components not all zero.
fn quat_case(given: &[f64], what: &str) {
    let r = unit_quat(given, what);
    let valid =
        given.len() == 4 && given.iter().all(|v| v.is_finite()) && given.iter().any(|&v| v != 0.0);
    match r {
        Ok(q) => {
            assert!(valid, "{what}: accepted {given:?}");
            check_quat(&q, given, what);
        }
        Err(e) => {
            assert!(!valid, "{what}: refused {given:?}: {e}");
            assert_eq!(e.0.lines().count(), 1, "{what}: message {e:?}");
        }
    }
}

/// Every value parser on one argument.
fn values(s: &str) {
    for n in 0..=8 {
        match parse_floats(s, n, "--x") {
            Ok(v) => {
                assert_eq!(v.len(), n, "parse_floats({s:?}, {n})");
                let items: Vec<&str> = s.split(',').collect();
                assert_eq!(items.len(), n, "parse_floats({s:?}, {n})");
                for (x, t) in v.iter().zip(&items) {
                    assert!(x.is_finite(), "parse_floats({s:?}): {x}");
                    assert_eq!(Ok(x.to_bits()), t.trim().parse::<f64>().map(f64::to_bits));
                }
                if n == 4 {
                    quat_case(&v, "--x");
                }
            }
            Err(e) => assert!(e.0.starts_with("--x"), "{e}"),
        }
    }
    match parse_pose(s) {
        Ok(p) => {
            let v = parse_floats(s, 7, "--pose").expect("a pose is 7 numbers");
            assert_eq!(p[..3], v[..3], "the translation of {s:?}");
            let q = [p[3], p[4], p[5], p[6]];
            check_quat(&q, &v[3..], "--pose");
        }
        Err(e) => assert!(e.0.starts_with("--pose"), "{e}"),
    }
    match parse_initial(s) {
        Ok(q) => {
            let v = parse_floats(s, 4, "--initial").expect("an initial quaternion is 4 numbers");
            check_quat(&q, &v, "--initial");
        }
        Err(e) => assert!(e.0.starts_with("--initial"), "{e}"),
    }
    if let Ok(v) = parse_sizes(s) {
        assert!(
            !v.is_empty() && v.iter().all(|&n| n > 0),
            "--sizes {s:?}: {v:?}"
        );
    }
}

/// What clap accepted, through the parsers the commands call first.
fn accepted(cli: &Cli) {
    match &cli.command {
        Command::Transform { pose: Some(s), .. }
        | Command::Integrate {
            initial: Some(s), ..
        } => values(s),
        Command::Validate { tolerance, .. } => {
            let ok = check_tolerance(*tolerance).is_ok();
            assert_eq!(ok, tolerance.is_none_or(|t| t.is_finite() && t >= 0.0));
        }
        Command::Bench { sizes: Some(s), .. } => {
            let _ = parse_sizes(s);
        }
        _ => {}
    }
}

/// The `cli_parse` fuzz target (see the module docs).
pub fn cli_parse(data: &[u8]) {
    if let Some(raw) = data.get(..32) {
        let q: Vec<f64> = raw
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        quat_case(&q, "--raw");
    }
    let args: Vec<&[u8]> = data.split(|&b| b == 0).take(MAX_ARGS).collect();
    for a in &args {
        if let Ok(s) = std::str::from_utf8(a) {
            values(s);
        }
    }
    let argv = std::iter::once(OsString::from("rigid"))
        .chain(args.iter().map(|a| OsString::from_vec(a.to_vec())));
    match Cli::try_parse_from(argv) {
        Ok(cli) => accepted(&cli),
        // Help, version and usage errors all render (naming what was given).
        Err(e) => {
            let _ = e.render().to_string();
        }
    }
}
