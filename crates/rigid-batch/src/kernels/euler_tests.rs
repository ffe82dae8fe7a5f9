//! Tests of the Euler Z-Y-X kernels against the scalar core, at every SIMD level and length,
//! serial against parallel, gimbal lock, bad rows and the unit-row blocks included.
#![allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths

use super::super::soa::{Mats, Quats};
use super::super::{GlamQuat, Mat3, consts};
use super::*;
use crate::testutil::{LENGTHS, each_level};
use rand::{Rng, SeedableRng, rngs::StdRng};

const F32: bool = Real::EPSILON > 1e-10;
/// The accuracy bound of the kernels against the scalar reference, in radians.
const TOL: f64 = if F32 { 2e-6 } else { 1e-12 };

/// The width's scalar reference `EulerZyx::from_quat` (both branches compile in both widths;
/// the casts are identities in the matching one).
fn scalar_from_quat(q: [Real; 4]) -> ([Real; 3], u8) {
    let [w, x, y, z] = q;
    if F32 {
        use rigid_core::f32 as c;
        let u = c::UnitQuat::from_wxyz_unchecked(w as f32, x as f32, y as f32, z as f32);
        let (e, l) = c::EulerZyx::from_quat(u);
        (e.to_array().map(|a| a as Real), l as u8)
    } else {
        use rigid_core::f64 as c;
        let u = c::UnitQuat::from_wxyz_unchecked(w as f64, x as f64, y as f64, z as f64);
        let (e, l) = c::EulerZyx::from_quat(u);
        (e.to_array().map(|a| a as Real), l as u8)
    }
}

/// The width's scalar `EulerZyx::from_matrix` of row-major entries.
fn scalar_from_matrix(m: [Real; 9]) -> ([Real; 3], u8) {
    if F32 {
        use rigid_core::f32 as c;
        let r = m.map(|v| v as f32);
        let s = c::So3::from_rows_unchecked([
            [r[0], r[1], r[2]],
            [r[3], r[4], r[5]],
            [r[6], r[7], r[8]],
        ]);
        let (e, l) = c::EulerZyx::from_matrix(s);
        (e.to_array().map(|a| a as Real), l as u8)
    } else {
        use rigid_core::f64 as c;
        let r = m.map(|v| v as f64);
        let s = c::So3::from_rows_unchecked([
            [r[0], r[1], r[2]],
            [r[3], r[4], r[5]],
            [r[6], r[7], r[8]],
        ]);
        let (e, l) = c::EulerZyx::from_matrix(s);
        (e.to_array().map(|a| a as Real), l as u8)
    }
}

/// The width's scalar `EulerZyx::to_quat` `[w, x, y, z]` and `to_matrix` (row-major).
fn scalar_to(a: [Real; 3]) -> ([Real; 4], [Real; 9]) {
    if F32 {
        use rigid_core::f32 as c;
        let e = c::EulerZyx::new(a[0] as f32, a[1] as f32, a[2] as f32);
        let q = e.to_quat().as_glam();
        let r = e.to_matrix().to_rows();
        (
            [q.w, q.x, q.y, q.z].map(|v| v as Real),
            core::array::from_fn(|k| r[k / 3][k % 3] as Real),
        )
    } else {
        use rigid_core::f64 as c;
        let e = c::EulerZyx::new(a[0] as f64, a[1] as f64, a[2] as f64);
        let q = e.to_quat().as_glam();
        let r = e.to_matrix().to_rows();
        (
            [q.w, q.x, q.y, q.z].map(|v| v as Real),
            core::array::from_fn(|k| r[k / 3][k % 3] as Real),
        )
    }
}

/// The rotation angle (f64) between the rotation of the angles `a` (evaluated in f64) and
/// the unit quaternion `q`.
fn reproduce_err(a: [Real; 3], q: [Real; 4]) -> f64 {
    use rigid_core::f64 as c;
    let e = c::EulerZyx::new(a[0] as f64, a[1] as f64, a[2] as f64)
        .to_quat()
        .as_glam();
    let q = glam::DQuat::from_xyzw(q[1] as f64, q[2] as f64, q[3] as f64, q[0] as f64).normalize();
    let d = e.conjugate() * q;
    2.0 * d.xyz().length().atan2(d.w.abs())
}

/// Curated angles first (pitch at and near ±π/2, 0, roll/yaw at 0 and ±π, ±π/2), then
/// random ones; returns `(roll, pitch, yaw)` triples.
fn angles(n: usize, seed: u64) -> Vec<[Real; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let h = consts::FRAC_PI_2;
    let pitches = [
        h,
        -h,
        h - 1e-7,
        -(h - 1e-7),
        h - 1e-4,
        -(h - 1e-4),
        0.0,
        0.3,
        -1.2,
    ];
    let others = [0.0, consts::PI, -consts::PI, h, -h, 1.0, -2.5, 1e-7];
    let mut v = Vec::new();
    for &p in &pitches {
        for &r in &others {
            for &y in &[0.0, 0.7, -consts::PI, 3.0] {
                v.push([r, p, y]);
            }
        }
    }
    while v.len() < n {
        let p = if rng.random_bool(0.1) {
            // close to lock
            (h - 10f64.powf(rng.random_range(-9.0..-1.0)) as Real)
                * if rng.random_bool(0.5) { 1.0 } else { -1.0 }
        } else {
            rng.random_range(-h..h)
        };
        v.push([
            rng.random_range(-consts::PI..consts::PI),
            p,
            rng.random_range(-consts::PI..consts::PI),
        ]);
    }
    v.truncate(n);
    v
}

/// Runs `f(par)` for Seq and Rayon(0) and asserts bit-identical outputs.
fn seq_par_euler(
    n: usize,
    f: impl Fn(&mut [Real], &mut [Real], &mut [Real], &mut [u8], Par),
) -> (Vec<[Real; 3]>, Vec<u8>) {
    let mut out = Vec::new();
    for par in [Par::Seq, Par::Rayon(0)] {
        let (mut r, mut p, mut y, mut l) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![9u8; n]);
        f(&mut r, &mut p, &mut y, &mut l, par);
        out.push(((0..n).map(|i| [r[i], p[i], y[i]]).collect::<Vec<_>>(), l));
    }
    let b = out.pop().unwrap();
    let a = out.pop().unwrap();
    for i in 0..n {
        assert_eq!(
            a.0[i].map(Real::to_bits),
            b.0[i].map(Real::to_bits),
            "serial/parallel at {i}"
        );
    }
    assert_eq!(a.1, b.1);
    a
}

/// `|a − b|` of two angles, modulo 2π.
fn ang_diff(a: Real, b: Real) -> f64 {
    let d = (a as f64 - b as f64).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

fn check_all(n: usize) -> [f64; 3] {
    let e = angles(n, 300 + n as u64);
    let (roll, pitch, yaw): (Vec<Real>, Vec<Real>, Vec<Real>) = (
        e.iter().map(|a| a[0]).collect(),
        e.iter().map(|a| a[1]).collect(),
        e.iter().map(|a| a[2]).collect(),
    );
    // angles → quats, mats (against the scalar, componentwise)
    let mut q = Quats::zeros(n);
    let mut qp = Quats::zeros(n);
    to_quats(&roll, &pitch, &yaw, q.as_mut(), Par::Seq).unwrap();
    to_quats(&roll, &pitch, &yaw, qp.as_mut(), Par::Rayon(0)).unwrap();
    let mut m = Mats::zeros(n);
    let mut mp = Mats::zeros(n);
    to_mats(&roll, &pitch, &yaw, m.as_mut(), Par::Seq).unwrap();
    to_mats(&roll, &pitch, &yaw, mp.as_mut(), Par::Rayon(0)).unwrap();
    let comp_tol = if F32 { 1e-6 } else { 2e-15 };
    for i in 0..n {
        assert_eq!(q.row(i), qp.row(i));
        assert_eq!(m.row(i), mp.row(i));
        let (sq, sm) = scalar_to(e[i]);
        let gq = q.row(i).unwrap();
        let gm = m.row(i).unwrap();
        for k in 0..4 {
            assert!(
                (gq[k] as f64 - sq[k] as f64).abs() <= comp_tol,
                "to_quat {i} {:?}: {gq:?} vs {sq:?}",
                e[i]
            );
        }
        for k in 0..9 {
            assert!(
                (gm[k] as f64 - sm[k] as f64).abs() <= comp_tol,
                "to_matrix {i} {:?}: {gm:?} vs {sm:?}",
                e[i]
            );
        }
    }
    // quats → angles
    let (qa, ql) = seq_par_euler(n, |r, p, y, l, par| {
        from_quats(q.as_ref(), r, p, y, l, par).unwrap()
    });
    let (ma, ml) = seq_par_euler(n, |r, p, y, l, par| {
        from_mats(m.as_ref(), r, p, y, l, par).unwrap()
    });
    let (mut worst_q, mut worst_m, mut worst_lock) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..n {
        let qi = q.row(i).unwrap();
        let mi = m.row(i).unwrap();
        for (got, flag, (sref, sflag), cp_of, label) in [
            (qa[i], ql[i], scalar_from_quat(qi), cp_quat(qi), "quat"),
            (ma[i], ml[i], scalar_from_matrix(mi), cp_mat(mi), "matrix"),
        ] {
            assert!(got.iter().all(|a| a.is_finite()), "{label} {i}: {got:?}");
            assert!(flag <= 2);
            // the reproduced rotation: of the quaternion (both paths describe R(q) up to
            // the conversion's rounding)
            let err = reproduce_err(got, qi);
            // Inside the lock band (cos θ ≤ 16 ε, not exactly 0) the rule's roll = 0 costs
            // up to 2 cos θ: 3.8e-6 rad in f32 (7e-15 in f64), by the rule's design.
            let bound = if flag == GIMBAL_NONE {
                TOL
            } else {
                TOL + 2.0 * GIMBAL_LOCK_TOL as f64
            };
            assert!(err <= bound, "{label} {i} {:?} -> {got:?}: {err:e}", e[i]);
            let worst = match (label, flag) {
                (_, f) if f != GIMBAL_NONE => &mut worst_lock,
                ("quat", _) => &mut worst_q,
                _ => &mut worst_m,
            };
            *worst = worst.max(err);
            let tol16 = GIMBAL_LOCK_TOL as f64;
            let clear = (cp_of - tol16).abs() > 8.0 * Real::EPSILON as f64;
            if clear {
                assert_eq!(flag, sflag, "{label} flag {i} {:?} cp {cp_of:e}", e[i]);
                if flag != GIMBAL_NONE {
                    assert_eq!(got[0], 0.0);
                }
                // the angles themselves, away from the lock where they are determined
                // (roll and yaw alone carry an error ~ε/cos θ near the lock)
                if flag == GIMBAL_NONE {
                    let tol = TOL + 16.0 * Real::EPSILON as f64 / cp_of;
                    for k in 0..3 {
                        let d = ang_diff(got[k], sref[k]);
                        assert!(d <= tol, "{label} angle {k} at {i}: {got:?} vs {sref:?}");
                    }
                }
            }
            assert!(got[1].abs() <= consts::FRAC_PI_2 * (1.0 + Real::EPSILON));
            assert!(got[0].abs() <= consts::PI && got[2].abs() <= consts::PI);
        }
    }
    [worst_q, worst_m, worst_lock]
}

/// `√(r00² + r10²)` of `R(q)` in f64 (to tell clear lock decisions from borderline ones).
fn cp_quat(q: [Real; 4]) -> f64 {
    let [w, x, y, z] = q.map(|v| v as f64);
    let r00 = 1.0 - 2.0 * (y * y + z * z);
    let r10 = 2.0 * (x * y + w * z);
    r00.hypot(r10)
}

fn cp_mat(m: [Real; 9]) -> f64 {
    (m[0] as f64).hypot(m[3] as f64)
}

#[test]
fn kernels_match_scalar_reference_at_every_level() {
    each_level(|level| {
        let mut w = [0.0f64; 3];
        for &n in LENGTHS {
            let a = check_all(n);
            for k in 0..3 {
                w[k] = w[k].max(a[k]);
            }
        }
        println!(
            "{level:?}: euler reproduced rotation: from quats {:e} rad, from matrices {:e} rad, \
             in the lock band {:e} rad",
            w[0], w[1], w[2]
        );
    });
}

#[test]
fn gimbal_lock_exact() {
    // pitch exactly ±π/2 from the matrix: flags, roll 0, yaw takes everything.
    each_level(|_| {
        let h = consts::FRAC_PI_2 as f64;
        let mut rows = Vec::new();
        let mut expect = Vec::new();
        for (sgn, flag) in [(1.0f64, GIMBAL_PITCH_UP), (-1.0, GIMBAL_PITCH_DOWN)] {
            for (roll, yaw) in [(0.0f64, 0.0f64), (0.5, -1.0), (-2.0, 3.0), (3.1, 3.1)] {
                // R = Rz(yaw) Ry(±π/2) Rx(roll), exact zeros where they belong
                let (sr, cr) = roll.sin_cos();
                let (sy, cy) = yaw.sin_cos();
                let sp = sgn;
                let r = [
                    0.0,
                    cy * sp * sr - sy * cr,
                    cy * sp * cr + sy * sr,
                    0.0,
                    sy * sp * sr + cy * cr,
                    sy * sp * cr - cy * sr,
                    -sp,
                    0.0,
                    0.0,
                ];
                rows.push(r.map(|v| v as Real));
                // yaw − roll (up) or yaw + roll (down), wrapped
                let comb = if sgn > 0.0 { yaw - roll } else { yaw + roll };
                expect.push((flag, sgn * h, comb));
            }
        }
        let n = rows.len();
        let mats = Mats::from_glam(
            &rows
                .iter()
                .map(|r| Mat3::from_cols_array(r).transpose())
                .collect::<Vec<_>>(),
        );
        let (a, l) = seq_par_euler(n, |r, p, y, f, par| {
            from_mats(mats.as_ref(), r, p, y, f, par).unwrap()
        });
        for i in 0..n {
            let (flag, pitch, comb) = expect[i];
            assert_eq!(l[i], flag, "{i}");
            assert_eq!(l[i], scalar_from_matrix(rows[i]).1);
            assert_eq!(a[i][0], 0.0);
            assert!((a[i][1] as f64 - pitch).abs() <= 4.0 * Real::EPSILON as f64);
            assert!(
                ang_diff(a[i][2], comb as Real) <= 8.0 * Real::EPSILON as f64,
                "{i}: {:?} {comb}",
                a[i]
            );
        }
    });
}

#[test]
fn entries_past_one_give_no_nan() {
    // f32 (and f64) entries one ulp outside [−1, 1], and slightly non-unit quaternions.
    let up = 1.0 as Real + Real::EPSILON;
    let rows: Vec<[Real; 9]> = vec![
        [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -up, 0.0, 0.0],
        [0.0, 0.0, -1.0, 0.0, 1.0, 0.0, up, 0.0, 0.0],
        [up, 0.0, 0.0, 0.0, up, 0.0, 0.0, 0.0, up],
        [-up, 0.0, 0.0, 0.0, -up, 0.0, 0.0, 0.0, up],
        [1e-9, 0.0, 1.0, 0.0, 1.0, 0.0, -up, 0.0, 1e-9],
    ];
    let s = consts::FRAC_1_SQRT_2 * (1.0 + 2.0 * Real::EPSILON);
    let quats = [
        GlamQuat::from_xyzw(0.0, s, 0.0, s),
        GlamQuat::from_xyzw(0.0, -s, 0.0, s),
        GlamQuat::from_xyzw(s, 0.0, s, 0.0),
        GlamQuat::from_xyzw(0.0, 0.0, 0.0, up),
    ];
    each_level(|_| {
        let mats = Mats::from_glam(
            &rows
                .iter()
                .map(|r| Mat3::from_cols_array(r).transpose())
                .collect::<Vec<_>>(),
        );
        let (a, l) = seq_par_euler(rows.len(), |r, p, y, f, par| {
            from_mats(mats.as_ref(), r, p, y, f, par).unwrap()
        });
        for i in 0..rows.len() {
            assert!(a[i].iter().all(|v| v.is_finite()), "matrix {i}: {:?}", a[i]);
            assert_eq!(l[i], scalar_from_matrix(rows[i]).1, "matrix {i}");
        }
        let q = Quats::from_glam(&quats);
        let (a, _) = seq_par_euler(quats.len(), |r, p, y, f, par| {
            from_quats(q.as_ref(), r, p, y, f, par).unwrap()
        });
        for i in 0..quats.len() {
            assert!(a[i].iter().all(|v| v.is_finite()), "quat {i}: {:?}", a[i]);
            let qi = q.row(i).unwrap();
            assert!(reproduce_err(a[i], qi) <= TOL, "quat {i}");
        }
    });
}

#[test]
fn lengths_are_checked() {
    let q = Quats::zeros(3);
    let (mut r, mut p, mut y, mut l) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 2], vec![0u8; 3]);
    let e = from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l, Par::Seq).unwrap_err();
    assert_eq!(e.to_string(), "slice `yaw` has 2 elements, expected 3");
    let mut l4 = vec![0u8; 4];
    y.push(0.0);
    let e = from_quats(q.as_ref(), &mut r, &mut p, &mut y, &mut l4, Par::Seq).unwrap_err();
    assert_eq!(e.slice, "lock");
    let mut out = Quats::zeros(2);
    let e = to_quats(&r, &p, &y, out.as_mut(), Par::Seq).unwrap_err();
    assert_eq!(e.slice, "out");
}

#[test]
fn flag_codes_match_core() {
    use rigid_core::f64::GimbalLock;
    assert_eq!(GimbalLock::None as u8, GIMBAL_NONE);
    assert_eq!(GimbalLock::PitchUp as u8, GIMBAL_PITCH_UP);
    assert_eq!(GimbalLock::PitchDown as u8, GIMBAL_PITCH_DOWN);
    assert_eq!(
        GIMBAL_LOCK_TOL,
        if F32 {
            rigid_core::f32::euler::GIMBAL_LOCK_TOL as Real
        } else {
            rigid_core::f64::euler::GIMBAL_LOCK_TOL as Real
        }
    );
}

/// Random unit quaternions `[w, x, y, z]`, every seventh at or next to gimbal lock.
fn unit_quats(n: usize, seed: u64) -> Vec<[Real; 4]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let h = consts::FRAC_1_SQRT_2;
    (0..n)
        .map(|i| {
            let q = if i % 7 == 3 {
                // a rotation about y by ±π/2 (up to 1e-9) composed with one about z
                let t: Real = rng.random_range(-consts::PI..consts::PI);
                let e: Real = if i % 2 == 0 { 0.0 } else { 1e-9 };
                let s = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                GlamQuat::from_rotation_z(t)
                    * GlamQuat::from_xyzw(0.0, s * (h + e), 0.0, h - e).normalize()
            } else {
                GlamQuat::from_xyzw(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )
                .normalize()
            };
            [q.w, q.x, q.y, q.z]
        })
        .collect()
}

/// The unit-row lane (no normalisation, atan2 without guards) gives the bits of the full lane
/// on every row the as-is test passes, with and without fused multiply-adds.
#[test]
fn unit_quat_lane_is_the_full_lane_on_unit_rows() {
    use crate::simd::{Fused, Plain};
    let mut rows = unit_quats(100_000, 41);
    // exact lock, identity, half turns, signed zeros
    for q in [
        [consts::FRAC_1_SQRT_2, 0.0, consts::FRAC_1_SQRT_2, 0.0],
        [consts::FRAC_1_SQRT_2, 0.0, -consts::FRAC_1_SQRT_2, 0.0],
        [0.5, 0.5, 0.5, 0.5],
        [0.5, -0.5, 0.5, -0.5],
        [1.0, 0.0, 0.0, 0.0],
        [-1.0, -0.0, 0.0, -0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, 1.0, 0.0],
    ] {
        rows.push(q);
    }
    let bits = |(a, f): ([Real; 3], u8)| (a.map(Real::to_bits), f);
    let mut passed = 0;
    for q in rows {
        let [w, x, y, z] = q;
        if !quat_reads_as_is::<Plain>(w, x, y, z) {
            continue;
        }
        passed += 1;
        assert_eq!(
            bits(euler_from_unit_quat_lane::<Plain>(w, x, y, z)),
            bits(euler_from_quat_lane::<Plain>(w, x, y, z)),
            "{q:?}"
        );
        if quat_reads_as_is::<Fused>(w, x, y, z) {
            assert_eq!(
                bits(euler_from_unit_quat_lane::<Fused>(w, x, y, z)),
                bits(euler_from_quat_lane::<Fused>(w, x, y, z)),
                "fused {q:?}"
            );
        }
    }
    assert!(passed > 99_000, "{passed}");
}

/// `from_quats` runs blocks of unit rows through the unit-row lane and any other block through
/// the full one: a row that needs normalising (scaled by 2) or is no rotation (zero), first, in
/// the middle, last or at a block edge, changes its own output only (every other row bit for bit
/// as in the clean batch); the scaled row gives its unit row's angles, the zero row NaN.
#[test]
fn from_quats_gives_the_same_bits_whichever_lane_a_block_takes() {
    use crate::exec::AS_IS_BLOCK;
    each_level(|level| {
        for &n in &[1usize, 9, AS_IS_BLOCK + 5, 2 * AS_IS_BLOCK + 3] {
            let rows = unit_quats(n, n as u64);
            let run = |rows: &[[Real; 4]]| {
                let col = |k: usize| rows.iter().map(|r| r[k]).collect::<Vec<_>>();
                let q = Quats::from_vecs(col(0), col(1), col(2), col(3)).unwrap();
                seq_par_euler(n, |r, p, y, l, par| {
                    from_quats(q.as_ref(), r, p, y, l, par).unwrap()
                })
            };
            let (clean, clean_flags) = run(&rows);
            let mut at = vec![0, n / 2, n - 1];
            at.extend(
                [AS_IS_BLOCK - 1, AS_IS_BLOCK]
                    .into_iter()
                    .filter(|&k| k < n),
            );
            for &row in &at {
                for bad in [false, true] {
                    let mut spoiled = rows.clone();
                    spoiled[row] = if bad {
                        [0.0; 4]
                    } else {
                        rows[row].map(|v| 2.0 * v)
                    };
                    let (got, flags) = run(&spoiled);
                    for i in 0..n {
                        let what = format!("{level:?} n {n}, row {row} (zero: {bad}): {i}");
                        if i != row {
                            assert_eq!(
                                got[i].map(Real::to_bits),
                                clean[i].map(Real::to_bits),
                                "{what}"
                            );
                            assert_eq!(flags[i], clean_flags[i], "{what}");
                        } else if bad {
                            assert!(got[i].iter().all(|a| a.is_nan()), "{what}");
                            assert_eq!(flags[i], GIMBAL_NONE, "{what}");
                        } else {
                            let err = reproduce_err(got[i], rows[i]);
                            let lock = if flags[i] == GIMBAL_NONE { 0.0 } else { 1.0 };
                            let bound = TOL + lock * 2.0 * GIMBAL_LOCK_TOL as f64;
                            assert!(err <= bound, "{what}: {:?} {err:e}", got[i]);
                        }
                    }
                }
            }
        }
    });
}
