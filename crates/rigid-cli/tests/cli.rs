//! Integration tests of the `rigid` binary on real files in temporary folders.
#![allow(clippy::needless_range_loop)]

mod common;

// The topics, one module each, in one test binary.
#[path = "cli/average.rs"]
mod average;
#[path = "cli/convert.rs"]
mod convert;
#[path = "cli/files.rs"]
mod files;
#[path = "cli/poses.rs"]
mod poses;
#[path = "cli/streams.rs"]
mod streams;
#[path = "cli/transform.rs"]
mod transform;
#[path = "cli/usage.rs"]
mod usage;

use std::sync::Arc;

use arrow_array::{
    Array, ArrayRef, BooleanArray, FixedSizeListArray, Float32Array, Float64Array, Int32Array,
    Int64Array, RecordBatch, StringArray, StructArray, UInt32Array,
};
use arrow_schema::{DataType, Field, Fields, Schema};
use common::*;
use rigid_core::f64::{EulerZyx, Mat3, So3, So3Tangent, UnitQuat, Vec3};

fn quats_of(n: usize, seed: u64) -> Vec<[f64; 4]> {
    // Deterministic, well spread rotations (including near π and identity).
    let mut out = vec![
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, -1.0],
    ];
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    while out.len() < n {
        let q = [next(), next(), next(), next()];
        let m = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        if m > 0.1 {
            out.push(q.map(|v| v / m));
        }
    }
    out.truncate(n);
    out
}

/// A Float64 column, or (`f32`) the same values rounded to a Float32 one.
fn floats(v: &[f64], f32: bool) -> ArrayRef {
    if f32 {
        f32s(&v.iter().map(|&x| x as f32).collect::<Vec<_>>())
    } else {
        f64s(v)
    }
}

/// A batch of Float64 columns of one length.
fn f64_batch<const N: usize>(cols: &[(&str, [f64; N])]) -> RecordBatch {
    batch(cols.iter().map(|(n, v)| (*n, f64s(v))).collect())
}

fn quat_batch(q: &[[f64; 4]], f32: bool) -> RecordBatch {
    let c = |k: usize| floats(&q.iter().map(|x| x[k]).collect::<Vec<_>>(), f32);
    let id: ArrayRef = Arc::new(Int64Array::from_iter_values(0..q.len() as i64));
    batch(vec![
        ("id", id),
        ("qw", c(0)),
        ("qx", c(1)),
        ("qy", c(2)),
        ("qz", c(3)),
    ])
}

fn uq(q: [f64; 4]) -> UnitQuat {
    UnitQuat::try_from_wxyz(q[0], q[1], q[2], q[3]).unwrap()
}

/// Row `i` of the columns qw, qx, qy, qz of a file's batches.
fn wxyz_at(b: &[RecordBatch], i: usize) -> [f64; 4] {
    ["qw", "qx", "qy", "qz"].map(|n| col(b, n)[i])
}

/// The quaternion of row `i` of the columns qw..qz.
fn quat_at(b: &[RecordBatch], i: usize) -> UnitQuat {
    uq(wxyz_at(b, i))
}

/// The pose (`tx,ty,tz,qw,qx,qy,qz`) the tests pass to `--pose`; `transform`'s `moved` is its
/// action.
const POSE: &str = "1,-2,0.5,0.5,0.5,0.5,0.5";
