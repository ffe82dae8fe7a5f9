// The differential checks for one width, included twice (`w32`, `w64` in `kernels.rs`) after
// the width's names (`Real`, `Vec3`, `Mat3`, `GlamQuat`, `batch`, `core`, `TOL`, `ROT_BOUND`,
// `LIN_BOUND`), like the width-neutral files of rigid-core and rigid-batch. Metrics are
// computed in f64.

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

// ------------------------------------------------------------------------------- the operations

/// Run operation `op` on the floats `v` (see `kernels.rs`).
pub(crate) fn run(op: u8, v: &[Real], par: Par) {
    match op {
        0 => exp_to_quats(v, par),
        1 => exp_to_mats(v, par),
        2 => log_from_quats(v, par),
        3 => log_from_mats(v, par),
        4 => quats_to_mats(v, par),
        5 => mats_to_quats(v, par),
        6 => normalize_quats(v, par),
        7 => canonicalize_quats(v, par),
        8 => transform_points(v, par),
        9 => transform_by_poses(v, par),
        10 => compose_poses(v, par),
        11 => inverse_poses(v, par),
        12 => exp_poses(v, par),
        13 => log_poses(v, par),
        _ => run_more(op, v, par),
    }
}

fn rotvec_shape(r: [Real; 3]) -> [Real; 3] {
    r.map(|c| fold(c, ROT_BOUND))
}

fn exp_to_quats(v: &[Real], par: Par) {
    let src = elements(v, rotvec_shape);
    let input = soa!(RotVecs, src, [0, 1, 2]);
    let mut out = batch::Quats::zeros(src.len());
    batch::rotations::exp_to_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (r, q) in src.iter().zip(&got) {
        if !finite(r) {
            continue;
        }
        assert_finite(q, "exp_to_quats", r);
        let theta = v64(*r).length();
        assert_unit(q64(*q), "exp_to_quats");
        let s = core::rodrigues::exp_quat(Vec3::new(r[0], r[1], r[2]));
        let e = (q64(*q) - gq64(s)).length();
        assert!(
            close(e, TOL * (1.0 + theta)),
            "exp_to_quats({r:?}) = {q:?}, scalar {s:?}: |Δ| = {e:e}"
        );
    }
}

fn exp_to_mats(v: &[Real], par: Par) {
    let src = elements(v, rotvec_shape);
    let input = soa!(RotVecs, src, [0, 1, 2]);
    let mut out = batch::Mats::zeros(src.len());
    batch::rotations::exp_to_mats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (r, m) in src.iter().zip(&got) {
        if !finite(r) {
            continue;
        }
        assert_finite(m, "exp_to_mats", r);
        let theta = v64(*r).length();
        assert_orthogonal(m64(*m), "exp_to_mats");
        let s = core::rodrigues::exp_matrix(Vec3::new(r[0], r[1], r[2]));
        let e = max_abs_diff(m64(*m), gm64(s));
        assert!(
            close(e, TOL * (1.0 + theta)),
            "exp_to_mats({r:?}) = {m:?}, scalar {s:?}: |Δ| = {e:e}"
        );
    }
}

/// Checks a rotation vector `w` from a log against the rotation it should be (`want`, unit,
/// f64) and the scalar reference `s`.
fn check_log(w: [Real; 3], want: DQuat, s: Vec3, what: &str, input: &[Real]) {
    assert_finite(&w, what, input);
    let w64 = v64(w);
    let theta = w64.length();
    assert!(
        theta <= std::f64::consts::PI * (1.0 + 4.0 * EPS),
        "{what}({input:?}): θ = {theta} > π"
    );
    let e = qdist(rot64(w64), want);
    assert!(close(e, TOL), "{what}({input:?}) = {w:?}: off the rotation by {e:e}");
    let s64 = gv64(s);
    let es = qdist(rot64(w64), rot64(s64));
    assert!(close(es, TOL), "{what}({input:?}) = {w:?}, scalar {s:?}: {es:e} apart");
    // Away from θ = π (where ±ω are both right) the vectors themselves agree.
    if s64.length() < 3.0 {
        let ev = (w64 - s64).length();
        assert!(close(ev, 2.0 * TOL), "{what}({input:?}) = {w:?}, scalar {s:?}: |Δ| = {ev:e}");
    }
}

fn log_from_quats(v: &[Real], par: Par) {
    let src = elements(v, scale_quat);
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::RotVecs::zeros(src.len());
    batch::rotations::log_from_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (q, w) in src.iter().zip(&got) {
        if !finite(q) || q.iter().all(|c| *c == 0.0) {
            continue;
        }
        let want = q64(*q).normalize();
        let s = core::rodrigues::log_quat(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
        check_log(*w, want, s, "log_from_quats", q);
    }
}

/// Elements `[qw, qx, qy, qz, sel]` → near-rotation matrices (or the raw floats, padded, when
/// the quaternion is unusable: those run for "no panic" only).
fn near_rotations(v: &[Real]) -> (Vec<[Real; 9]>, Vec<bool>) {
    let el = elements::<5>(v, |e| e);
    let mut mats = Vec::new();
    let mut ok = Vec::new();
    for e in el {
        match near_rotation([e[0], e[1], e[2], e[3]], e[4]) {
            Some(m) => {
                mats.push(m);
                ok.push(true);
            }
            None => {
                mats.push([e[0], e[1], e[2], e[3], e[4], e[0], e[1], e[2], e[3]]);
                ok.push(false);
            }
        }
    }
    (mats, ok)
}

fn log_from_mats(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let mut out = batch::RotVecs::zeros(src.len());
    batch::rotations::log_from_mats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for ((m, w), ok) in src.iter().zip(&got).zip(ok) {
        if !ok {
            continue;
        }
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(*m));
        let s = core::rodrigues::log_matrix(mat_from_rows(*m));
        check_log(*w, want, s, "log_from_mats", m);
    }
}

fn quats_to_mats(v: &[Real], par: Par) {
    let src: Vec<([Real; 4], bool)> = elements::<4>(v, |e| e)
        .into_iter()
        .map(|q| unit(q).map_or((q, false), |u| (quat_arr(u), true)))
        .collect();
    let qs: Vec<[Real; 4]> = src.iter().map(|e| e.0).collect();
    let input = soa!(Quats, qs, [0, 1, 2, 3]);
    let mut out = batch::Mats::zeros(qs.len());
    batch::rotations::quats_to_mats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(qs.len(), |i| out.row(i));
    for ((q, ok), m) in src.iter().zip(&got) {
        if !ok {
            continue;
        }
        assert_finite(m, "quats_to_mats", q);
        assert_orthogonal(m64(*m), "quats_to_mats");
        let s = core::rodrigues::quat_to_matrix(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
        let e = max_abs_diff(m64(*m), gm64(s));
        assert!(close(e, 8.0 * EPS), "quats_to_mats({q:?}) = {m:?}, scalar {s:?}: {e:e}");
    }
}

fn mats_to_quats(v: &[Real], par: Par) {
    let (src, ok) = near_rotations(v);
    let input = soa!(Mats, src, [0, 1, 2, 3, 4, 5, 6, 7, 8]);
    let mut out = batch::Quats::zeros(src.len());
    batch::rotations::mats_to_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for ((m, q), ok) in src.iter().zip(&got).zip(ok) {
        if !ok {
            continue;
        }
        assert_finite(q, "mats_to_quats", m);
        assert_unit(q64(*q), "mats_to_quats");
        let g = GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]);
        assert_eq!(
            quat_arr(core::rodrigues::canonical_quat(g)).map(Real::to_bits),
            q.map(Real::to_bits),
            "mats_to_quats({m:?}) = {q:?} is not canonical"
        );
        let s = core::rodrigues::matrix_to_quat(mat_from_rows(*m));
        let e = qdist(q64(*q), gq64(s));
        assert!(close(e, TOL), "mats_to_quats({m:?}) = {q:?}, scalar {s:?}: {e:e}");
        let want = rigid_core::f64::rodrigues::matrix_to_quat(m64(*m));
        let e = qdist(q64(*q), want);
        assert!(close(e, TOL), "mats_to_quats({m:?}) = {q:?}, f64 {want:?}: {e:e}");
    }
}

fn normalize_quats(v: &[Real], par: Par) {
    // Folded into the usual domain, and raw (any finite size normalises).
    normalize_quats_of(&elements(v, scale_quat), par);
    normalize_quats_of(&elements::<4>(v, |e| e), par);
}

fn normalize_quats_of(src: &[[Real; 4]], par: Par) {
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::Quats::zeros(src.len());
    batch::rotations::normalize_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let got = rows(src.len(), |i| out.row(i));
    for (q, n) in src.iter().zip(&got) {
        if !finite(q) || q.iter().all(|c| *c == 0.0) {
            continue;
        }
        assert_finite(n, "normalize_quats", q);
        assert_unit(q64(*n), "normalize_quats");
        // In f64, scaled by the largest component first (the row may be of any size).
        let m = q.iter().fold(0.0f64, |a, c| a.max((*c as f64).abs()));
        let want = DQuat::from_xyzw(
            q[1] as f64 / m,
            q[2] as f64 / m,
            q[3] as f64 / m,
            q[0] as f64 / m,
        )
        .normalize();
        let e = (q64(*n) - want).length();
        assert!(close(e, 8.0 * EPS), "normalize_quats({q:?}) = {n:?}, want {want:?}: {e:e}");
    }
}

fn canonicalize_quats(v: &[Real], par: Par) {
    // Every value as it comes (NaN, ±0, ±∞ included): the result is bit for bit the scalar's.
    let src = elements::<4>(v, |e| e);
    let input = soa!(Quats, src, [0, 1, 2, 3]);
    let mut out = batch::Quats::zeros(src.len());
    batch::rotations::canonicalize_quats(input.as_ref(), out.as_mut(), par).expect("lengths");
    let mut inplace = batch::Quats::from_view(input.as_ref());
    batch::rotations::canonicalize_quats_in_place(inplace.as_mut(), par);
    for i in 0..src.len() {
        let q = src[i];
        let s = core::rodrigues::canonical_quat(GlamQuat::from_xyzw(q[1], q[2], q[3], q[0]));
        let want = quat_arr(s).map(Real::to_bits);
        let got = out.row(i).expect("row").map(Real::to_bits);
        assert_eq!(got, want, "canonicalize_quats({q:?})");
        assert_eq!(inplace.row(i).expect("row").map(Real::to_bits), want, "in place ({q:?})");
    }
}

fn lin_shape(p: [Real; 3]) -> [Real; 3] {
    p.map(|c| fold(c, LIN_BOUND))
}

fn transform_points(v: &[Real], par: Par) {
    if v.len() < 7 {
        return;
    }
    let t = lin_shape([v[0], v[1], v[2]]);
    let qraw = scale_quat([v[3], v[4], v[5], v[6]]);
    let pts = elements(&v[7..], lin_shape);
    let input = soa!(Points, pts, [0, 1, 2]);
    let q = GlamQuat::from_xyzw(qraw[1], qraw[2], qraw[3], qraw[0]);
    let tv = Vec3::new(t[0], t[1], t[2]);
    let mut fwd = batch::Points::zeros(pts.len());
    let mut inv = batch::Points::zeros(pts.len());
    batch::points::transform(q, tv, input.as_ref(), fwd.as_mut(), par).expect("lengths");
    batch::points::inverse_transform(q, tv, input.as_ref(), inv.as_mut(), par).expect("lengths");
    let mut inplace = batch::Points::from_view(input.as_ref());
    batch::points::transform_in_place(q, tv, inplace.as_mut(), par);
    let Some(u) = unit(qraw).filter(|_| finite(&t)) else {
        return;
    };
    let r = gq64(u);
    let t64 = v64(t);
    for i in 0..pts.len() {
        let p = pts[i];
        if !finite(&p) {
            continue;
        }
        let f = fwd.row(i).expect("row");
        let b = inv.row(i).expect("row");
        assert_finite(&f, "transform", &p);
        assert_finite(&b, "inverse_transform", &p);
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            f.map(Real::to_bits),
            "transform_in_place differs from transform"
        );
        let p64 = v64(p);
        let scale = p64.length() + t64.length() + f64::MIN_POSITIVE;
        let want = r * p64 + t64;
        let e = (v64(f) - want).length();
        assert!(close(e, lin_tol(scale)), "transform({u:?}, {t:?}, {p:?}) = {f:?}, want {want:?}");
        let want = r.conjugate() * (p64 - t64);
        let e = (v64(b) - want).length();
        assert!(
            close(e, lin_tol(scale)),
            "inverse_transform({u:?}, {t:?}, {p:?}) = {b:?}, want {want:?}"
        );
    }
}

/// Pose elements `[tx, ty, tz, qw, qx, qy, qz]` with the quaternion made unit by the harness
/// (the kernels take unit quaternions); `false` where that was impossible.
fn pose_shape(e: [Real; 7]) -> ([Real; 7], bool) {
    let t = lin_shape([e[0], e[1], e[2]]);
    match unit([e[3], e[4], e[5], e[6]]) {
        Some(u) if finite(&t) => ([t[0], t[1], t[2], u.w, u.x, u.y, u.z], true),
        _ => (e, false),
    }
}

fn se3(p: [Real; 7]) -> core::Se3 {
    core::Se3::try_from_array(p).expect("a valid pose")
}

/// Checks a pose `got` against the scalar `want`: translation within `32 ε · scale`, rotation
/// within the tolerance, unit quaternion.
fn check_pose(got: [Real; 7], want: core::Se3, scale: f64, what: &str) {
    assert_finite(&got, what, &[]);
    let gq = q64([got[3], got[4], got[5], got[6]]);
    assert_unit(gq, what);
    let e = qdist(gq, gq64(want.quaternion()));
    assert!(close(e, TOL), "{what}: rotation {got:?} vs scalar {want:?}: {e:e}");
    let et = (v64([got[0], got[1], got[2]]) - gv64(want.translation())).length();
    assert!(
        close(et, lin_tol(scale)),
        "{what}: translation {got:?} vs scalar {want:?}: {et:e} (scale {scale:e})"
    );
}

fn tlen(p: &[Real; 7]) -> f64 {
    v64([p[0], p[1], p[2]]).length()
}

fn transform_by_poses(v: &[Real], par: Par) {
    let el = elements::<10>(v, |e| e);
    let poses: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape([e[0], e[1], e[2], e[3], e[4], e[5], e[6]]))
        .collect();
    let pts: Vec<[Real; 3]> = el.iter().map(|e| lin_shape([e[7], e[8], e[9]])).collect();
    let pr: Vec<[Real; 7]> = poses.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let input = soa!(Points, pts, [0, 1, 2]);
    let mut fwd = batch::Points::zeros(pts.len());
    let mut inv = batch::Points::zeros(pts.len());
    batch::points::transform_by_poses(ps.as_ref(), input.as_ref(), fwd.as_mut(), par)
        .expect("lengths");
    batch::points::inverse_transform_by_poses(ps.as_ref(), input.as_ref(), inv.as_mut(), par)
        .expect("lengths");
    for i in 0..pts.len() {
        let ((pose, ok), p) = (poses[i], pts[i]);
        if !ok || !finite(&p) {
            continue;
        }
        let g = se3(pose);
        let f = fwd.row(i).expect("row");
        let b = inv.row(i).expect("row");
        assert_finite(&f, "transform_by_poses", &p);
        assert_finite(&b, "inverse_transform_by_poses", &p);
        let scale = v64(p).length() + tlen(&pose) + f64::MIN_POSITIVE;
        let want = gv64(g.act(Vec3::new(p[0], p[1], p[2])));
        let e = (v64(f) - want).length();
        assert!(close(e, lin_tol(scale)), "transform_by_poses({pose:?}, {p:?}) = {f:?}, scalar {want:?}");
        let want = gv64(g.inverse().act(Vec3::new(p[0], p[1], p[2])));
        let e = (v64(b) - want).length();
        assert!(
            close(e, lin_tol(scale)),
            "inverse_transform_by_poses({pose:?}, {p:?}) = {b:?}, scalar {want:?}"
        );
    }
}

fn compose_poses(v: &[Real], par: Par) {
    let el = elements::<14>(v, |e| e);
    let a: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[..7].try_into().expect("7")))
        .collect();
    let b: Vec<([Real; 7], bool)> = el
        .iter()
        .map(|e| pose_shape(e[7..].try_into().expect("7")))
        .collect();
    let ar: Vec<[Real; 7]> = a.iter().map(|p| p.0).collect();
    let br: Vec<[Real; 7]> = b.iter().map(|p| p.0).collect();
    let pa = soa!(Poses, ar, [0, 1, 2, 3, 4, 5, 6]);
    let pb = soa!(Poses, br, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Poses::zeros(ar.len());
    batch::poses::compose(pa.as_ref(), pb.as_ref(), out.as_mut(), par).expect("lengths");
    let mut minus = batch::Poses::zeros(ar.len());
    batch::poses::ominus(pb.as_ref(), pa.as_ref(), minus.as_mut(), par).expect("lengths");
    for i in 0..ar.len() {
        if !(a[i].1 && b[i].1) {
            continue;
        }
        let (ga, gb) = (se3(ar[i]), se3(br[i]));
        let scale = tlen(&ar[i]) + tlen(&br[i]) + f64::MIN_POSITIVE;
        check_pose(out.row(i).expect("row"), ga.compose(&gb), scale, "compose");
        check_pose(minus.row(i).expect("row"), gb.ominus(&ga), scale, "ominus");
    }
}

fn inverse_poses(v: &[Real], par: Par) {
    let el: Vec<([Real; 7], bool)> = elements::<7>(v, |e| e).into_iter().map(pose_shape).collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Poses::zeros(pr.len());
    batch::poses::inverse(ps.as_ref(), out.as_mut(), par).expect("lengths");
    let mut inplace = batch::Poses::from_view(ps.as_ref());
    batch::poses::inverse_in_place(inplace.as_mut(), par);
    for i in 0..pr.len() {
        if !el[i].1 {
            continue;
        }
        let got = out.row(i).expect("row");
        let scale = tlen(&pr[i]) + f64::MIN_POSITIVE;
        check_pose(got, se3(pr[i]).inverse(), scale, "inverse");
        assert_eq!(
            inplace.row(i).expect("row").map(Real::to_bits),
            got.map(Real::to_bits),
            "inverse_in_place differs from inverse"
        );
    }
}

fn exp_poses(v: &[Real], par: Par) {
    let tw: Vec<[Real; 6]> = elements::<6>(v, |e| {
        let l = lin_shape([e[0], e[1], e[2]]);
        let r = rotvec_shape([e[3], e[4], e[5]]);
        [l[0], l[1], l[2], r[0], r[1], r[2]]
    });
    let ts = soa!(Twists, tw, [0, 1, 2, 3, 4, 5]);
    let mut out = batch::Poses::zeros(tw.len());
    batch::poses::exp(ts.as_ref(), out.as_mut(), par).expect("lengths");
    for (i, z) in tw.iter().enumerate() {
        if !finite(z) {
            continue;
        }
        let got = out.row(i).expect("row");
        let want = core::Se3::exp(core::Twist::from_array(*z));
        let theta = v64([z[3], z[4], z[5]]).length();
        let vlen = v64([z[0], z[1], z[2]]).length();
        // The rotation error of the inputs themselves (θ·ε) moves the translation by θ·ε·|v|.
        assert_finite(&got, "exp", z);
        let gq = q64([got[3], got[4], got[5], got[6]]);
        assert_unit(gq, "exp");
        let e = (gq - gq64(want.quaternion())).length();
        assert!(close(e, TOL * (1.0 + theta)), "exp({z:?}) = {got:?}, scalar {want:?}: {e:e}");
        let et = (v64([got[0], got[1], got[2]]) - gv64(want.translation())).length();
        assert!(
            close(et, lin_tol((1.0 + TOL / EPS) * (1.0 + theta) * vlen)),
            "exp({z:?}) = {got:?}, scalar {want:?}: translation {et:e}"
        );
    }
}

fn log_poses(v: &[Real], par: Par) {
    let el: Vec<([Real; 7], bool)> = elements::<7>(v, |e| e).into_iter().map(pose_shape).collect();
    let pr: Vec<[Real; 7]> = el.iter().map(|p| p.0).collect();
    let ps = soa!(Poses, pr, [0, 1, 2, 3, 4, 5, 6]);
    let mut out = batch::Twists::zeros(pr.len());
    batch::poses::log(ps.as_ref(), out.as_mut(), par).expect("lengths");
    for i in 0..pr.len() {
        if !el[i].1 {
            continue;
        }
        let z = out.row(i).expect("row");
        let p = pr[i];
        assert_finite(&z, "log", &p);
        let g = se3(p);
        let s = g.log();
        let w = Vec3::new(z[3], z[4], z[5]);
        check_log([z[3], z[4], z[5]], gq64(g.quaternion()), s.w, "log (rotation)", &p);
        let scale = tlen(&p) + f64::MIN_POSITIVE;
        // exp(log g) = g (this holds at θ = π too, whichever of ±ω came back).
        let back = core::Se3::exp(core::Twist::new(Vec3::new(z[0], z[1], z[2]), w));
        check_pose(
            [
                back.translation().x,
                back.translation().y,
                back.translation().z,
                back.quaternion().w,
                back.quaternion().x,
                back.quaternion().y,
                back.quaternion().z,
            ],
            g,
            scale,
            "exp(log)",
        );
        if gv64(s.w).length() < 3.0 {
            let ev = (v64([z[0], z[1], z[2]]) - gv64(s.v)).length();
            assert!(
                close(ev, lin_tol(4.0 * (1.0 + TOL / EPS) * scale)),
                "log({p:?}) = {z:?}, scalar {s:?}: v off by {ev:e}"
            );
        }
    }
}
