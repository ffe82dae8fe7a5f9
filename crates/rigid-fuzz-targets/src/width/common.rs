// The shared part of the differential checks for one width: the input shaping, the f64
// metrics and the SoA helpers every operation file uses. Every file of `width/` is included
// (`include!`) into both width modules (`w32`, `w64` in `kernels.rs`) after the width's names
// (`Real`, `Vec3`, `Mat3`, `GlamQuat`, `batch`, `core`, `TOL`, `ROT_BOUND`, `LIN_BOUND`), like
// the width-neutral files of rigid-core and rigid-batch. Metrics are computed in f64.

use super::MAX_ELEMENTS;
use glam::{DMat3, DQuat, DVec3};
use rigid_batch::Par;

/// The width's machine epsilon, in f64.
const EPS: f64 = Real::EPSILON as f64;
/// A unit quaternion's norm, or an orthogonal matrix's `RᵀR`, within this of 1 / of `I`.
const UNIT_TOL: f64 = 32.0 * EPS;
/// Absolute floor of translation tolerances: a few of the smallest subnormals (a relative bound
/// means nothing at subnormal magnitudes).
const ABS_FLOOR: f64 = 64.0 * (Real::from_bits(1) as f64);

/// Tolerance of a translation or point of magnitude `scale`: 32 ε relative, plus the floor.
fn lin_tol(scale: f64) -> f64 {
    32.0 * EPS * scale + ABS_FLOOR
}

/// Quaternion components are folded into ±this before they are squared (no overflow).
const QUAT_BOUND: Real = 1e15;

// ------------------------------------------------------------------------------- input shaping

/// `v` when it is non-finite or within `±b`, else `v mod b` (exact).
fn fold(v: Real, b: Real) -> Real {
    if v.is_finite() && v.abs() > b { v % b } else { v }
}

fn finite(v: &[Real]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Elements of `K` floats (at most [`MAX_ELEMENTS`]), each passed through `shape`.
fn elements<const K: usize>(v: &[Real], shape: impl Fn([Real; K]) -> [Real; K]) -> Vec<[Real; K]> {
    v.chunks_exact(K)
        .take(MAX_ELEMENTS)
        .map(|c| shape(c.try_into().expect("K floats")))
        .collect()
}

/// A quaternion `[w, x, y, z]` scaled by a power of two (exact: its direction is unchanged) so
/// that its largest component lies in `[2^-30, 2^30]`; zero and non-finite ones unchanged.
fn scale_quat(q: [Real; 4]) -> [Real; 4] {
    let q = q.map(|c| fold(c, QUAT_BOUND));
    let m = q.iter().fold(0.0 as Real, |a, c| a.max(c.abs()));
    if !finite(&q) || m == 0.0 {
        return q;
    }
    let mut s: Real = 1.0;
    let mut mm = m;
    while mm < (2.0 as Real).powi(-30) {
        mm *= (2.0 as Real).powi(20);
        s *= (2.0 as Real).powi(20);
    }
    while mm > (2.0 as Real).powi(30) {
        mm *= (2.0 as Real).powi(-20);
        s *= (2.0 as Real).powi(-20);
    }
    q.map(|c| c * s)
}

/// The unit quaternion of `[w, x, y, z]` in this width (scaled, then divided by its norm), or
/// `None` for zero or non-finite input.
fn unit(q: [Real; 4]) -> Option<GlamQuat> {
    let q = scale_quat(q);
    if !finite(&q) || q.iter().all(|c| *c == 0.0) {
        return None;
    }
    let g = GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]);
    Some(g / g.length())
}

fn quat_arr(q: GlamQuat) -> [Real; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Moves `v` by `k` ulps (k ∈ −1..=2).
fn ulps(v: Real, k: i32) -> Real {
    match k {
        -1 => v.next_down(),
        1 => v.next_up(),
        2 => v.next_up().next_up(),
        _ => v,
    }
}

/// The rotation matrix of a (not necessarily unit) quaternion, row-major, each entry then moved
/// by −1..=2 ulps as the bits of `sel` say. `None` when the quaternion is unusable.
fn near_rotation(q: [Real; 4], sel: Real) -> Option<[Real; 9]> {
    let u = unit(q)?;
    let m = core::rodrigues::quat_to_matrix(u).transpose().to_cols_array(); // row-major
    let bits = sel.to_bits() as u64;
    let mut out = [0.0 as Real; 9];
    for j in 0..9 {
        out[j] = ulps(m[j], ((bits >> (2 * j)) & 3) as i32 - 1);
    }
    Some(out)
}

fn mat_from_rows(r: [Real; 9]) -> Mat3 {
    Mat3::from_cols_array(&r).transpose()
}

// ------------------------------------------------------------------------------- f64 metrics

fn q64(q: [Real; 4]) -> DQuat {
    DQuat::from_xyzw(q[1] as f64, q[2] as f64, q[3] as f64, q[0] as f64)
}
fn gq64(q: GlamQuat) -> DQuat {
    DQuat::from_xyzw(q.x as f64, q.y as f64, q.z as f64, q.w as f64)
}
fn v64(v: [Real; 3]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}
fn gv64(v: Vec3) -> DVec3 {
    DVec3::new(v.x as f64, v.y as f64, v.z as f64)
}
fn m64(r: [Real; 9]) -> DMat3 {
    DMat3::from_cols_array(&r.map(|x| x as f64)).transpose()
}
fn gm64(m: Mat3) -> DMat3 {
    DMat3::from_cols_array(&m.to_cols_array().map(|x| x as f64))
}

/// Distance of two unit quaternions as rotations (`min ‖a ∓ b‖`, about half the angle between).
fn qdist(a: DQuat, b: DQuat) -> f64 {
    let d = |s: f64| {
        let e = a - b * s;
        (e.w * e.w + e.x * e.x + e.y * e.y + e.z * e.z).sqrt()
    };
    d(1.0).min(d(-1.0))
}

/// The rotation of a rotation vector, in f64.
fn rot64(w: DVec3) -> DQuat {
    rigid_core::f64::rodrigues::exp_quat(w)
}

fn max_abs_diff(a: DMat3, b: DMat3) -> f64 {
    (a - b)
        .to_cols_array()
        .iter()
        .fold(0.0, |m, x| m.max(x.abs()))
}

fn assert_unit(q: DQuat, what: &str) {
    let n = q.length();
    assert!((n - 1.0).abs() <= UNIT_TOL, "{what}: |q| = {n} ({q:?})");
}

fn assert_orthogonal(m: DMat3, what: &str) {
    let e = max_abs_diff(m.transpose() * m, DMat3::IDENTITY);
    assert!(e <= UNIT_TOL, "{what}: |RᵀR − I| = {e:e} ({m:?})");
    let d = m.determinant();
    assert!((d - 1.0).abs() <= UNIT_TOL, "{what}: det R = {d} ({m:?})");
}

fn assert_finite(v: &[Real], what: &str, input: &[Real]) {
    assert!(finite(v), "{what}: finite input {input:?} gave {v:?}");
}

fn close(a: f64, tol: f64) -> bool {
    a <= tol
}

// ------------------------------------------------------------------------------- SoA helpers

macro_rules! soa {
    ($T:ident, $rows:expr, [$($i:tt),+]) => {{
        let r = &$rows;
        batch::$T::from_slices($(&r.iter().map(|e| e[$i]).collect::<Vec<Real>>()),+)
            .expect("equal lengths")
    }};
}

fn rows<const K: usize>(n: usize, row: impl Fn(usize) -> Option<[Real; K]>) -> Vec<[Real; K]> {
    (0..n).map(|i| row(i).expect("row in range")).collect()
}

use rigid_batch::IndexedError;

/// The planar angle domain of the lane wrap (`planar.rs`: accurate for `|θ| ≤ 2¹⁹`, f32 2¹⁰).
const PLANAR_BOUND: Real = if EPS > 1e-10 { 1024.0 } else { 524_288.0 };

/// Where the lane wrap's round-to-integer quotient stops being exact (`2^(p−2) · 2π`).
const WRAP_ROUND_LIMIT: Real = if EPS > 1e-10 { 16_777_216.0 } else { 9_007_199_254_740_992.0 };

/// `|r(a − b)|` in f64: the distance of two angles on the circle.
fn adist(a: f64, b: f64) -> f64 {
    rigid_core::f64::wrap_angle(a - b).abs()
}

fn vlen<const K: usize>(v: &[Real; K]) -> f64 {
    v.iter()
        .map(|x| (*x as f64) * (*x as f64))
        .sum::<f64>()
        .sqrt()
}

/// The representation of a float (counts, flags and keys are taken from its low bits).
fn bits(x: Real) -> u64 {
    x.to_bits() as u64
}

/// A pose from 7 raw floats for the "one pose" kernels, or `None` when there are too few.
fn one_pose(e: &[Real]) -> Option<([Real; 7], bool)> {
    if e.len() < 7 {
        return None;
    }
    Some(pose_shape(e[..7].try_into().expect("7")))
}

/// The core pose of `tx, ty, tz, qw, qx, qy, qz`, unchecked: the caller's `ok` flag from
/// [`pose_shape`] says whether its quaternion is a rotation (results are checked only then).
fn glam_pose(p: [Real; 7]) -> core::Se3 {
    core::Se3::new(
        Vec3::new(p[0], p[1], p[2]),
        core::UnitQuat::from_wxyz_unchecked(p[3], p[4], p[5], p[6]),
    )
}

fn pi_w() -> Real {
    std::f64::consts::PI as Real
}

/// Whether `x` is in `[−π, π)` of this width (the wrap's range; the width's π rounds).
fn wrapped(x: Real) -> bool {
    x >= -pi_w() && x < pi_w()
}
