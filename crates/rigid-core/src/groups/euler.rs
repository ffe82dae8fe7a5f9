//! Euler angles: the project's roll-pitch-yaw ([`EulerZyx`], `R = R_z(yaw) R_y(pitch) R_x(roll)`)
//! and all 24 axis sequences in scipy's naming ([`EulerSequence`]).
//!
//! Naming (scipy): upper case is intrinsic (rotations about the moving body axes, applied left to
//! right: `"XYZ"` is `R = R_x(a) R_y(b) R_z(c)`), lower case is extrinsic (rotations about the
//! fixed world axes: `"xyz"` is `R = R_z(c) R_y(b) R_x(a)`). Hence `"ZYX"` with `[a, b, c]` equals
//! `"xyz"` with `[c, b, a]`, and [`EulerZyx`] is `"ZYX"` with `[yaw, pitch, roll]`.
//! Rotations are world-from-body and right-handed: `R_z(θ) = [[c, −s, 0], [s, c, 0], [0, 0, 1]]`.
//!
//! Ranges (as scipy): first and third angle in `[−π, π]`, second in `[−π/2, π/2]` for Tait–Bryan
//! sequences (three distinct axes) and `[0, π]` for proper Euler sequences (first axis = third).
//!
//! Gimbal lock: when the second angle is at a limit (`|cos|` of a Tait–Bryan middle angle, or
//! `|sin|` of a proper one, at most `16 ε`), only the sum or the difference of the first and third
//! angles is determined. The conversions then set the THIRD angle of the sequence as written to 0
//! and put the whole rotation into the first one (scipy's rule; for `"ZYX"` = [`EulerZyx`]:
//! roll = 0, yaw takes everything), so the matrix is still reproduced, and report it through
//! [`GimbalLock`] instead of returning NaN.

use super::angle::wrap_angle;
use super::quat::UnitQuat;
use super::rodrigues::{canonical_quat, matrix_to_quat, quat_to_matrix};
use super::so3::So3;
use super::{GlamQuat, Mat3, Real, Vec3, consts};
pub use crate::types::{EulerAxis, EulerSequence, GimbalLock, ParseEulerSequenceError};

/// Gimbal lock threshold: `|cos(middle)|` (Tait–Bryan) or `|sin(middle)|` (proper) at most this.
pub const GIMBAL_LOCK_TOL: Real = 16.0 * Real::EPSILON;

/// extrinsic x-y-z), world-from-body. Extraction returns roll, yaw in `[−π, π]` and pitch in
/// `[−π/2, π/2]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EulerZyx {
    /// Rotation about the body x axis (applied first), φ.
    pub roll: Real,
    /// Rotation about the intermediate y axis, θ.
    pub pitch: Real,
    /// Rotation about the world z axis (applied last), ψ.
    pub yaw: Real,
}

/// The elementary rotation about coordinate axis `axis` (0 = x, 1 = y, 2 = z) by `a`.
#[inline]
fn elementary_matrix(axis: usize, a: Real) -> Mat3 {
    let (s, c) = a.sin_cos();
    match axis {
        0 => Mat3::from_cols(Vec3::X, Vec3::new(0.0, c, s), Vec3::new(0.0, -s, c)),
        1 => Mat3::from_cols(Vec3::new(c, 0.0, -s), Vec3::Y, Vec3::new(s, 0.0, c)),
        _ => Mat3::from_cols(Vec3::new(c, s, 0.0), Vec3::new(-s, c, 0.0), Vec3::Z),
    }
}

/// The elementary quaternion `[cos(a/2), sin(a/2) e_axis]`.
#[inline]
fn elementary_quat(axis: usize, a: Real) -> GlamQuat {
    let (s, c) = (0.5 * a).sin_cos();
    match axis {
        0 => GlamQuat::from_xyzw(s, 0.0, 0.0, c),
        1 => GlamQuat::from_xyzw(0.0, s, 0.0, c),
        _ => GlamQuat::from_xyzw(0.0, 0.0, s, c),
    }
}

impl EulerZyx {
    /// Angles `(roll, pitch, yaw)` in radians.
    #[inline]
    #[must_use]
    pub fn new(roll: Real, pitch: Real, yaw: Real) -> Self {
        Self { roll, pitch, yaw }
    }

    /// The angles as `[roll, pitch, yaw]`.
    #[inline]
    #[must_use]
    pub fn to_array(self) -> [Real; 3] {
        [self.roll, self.pitch, self.yaw]
    }

    /// The rotation matrix `R_z(yaw) R_y(pitch) R_x(roll)` (closed form).
    #[inline]
    #[must_use]
    pub fn to_matrix(self) -> So3 {
        let (sr, cr) = self.roll.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        let (sy, cy) = self.yaw.sin_cos();
        // Columns of R (glam is column-major).
        let m = Mat3::from_cols(
            Vec3::new(cy * cp, sy * cp, -sp),
            Vec3::new(cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr),
            Vec3::new(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr),
        );
        So3 { m }
    }

    /// The unit quaternion `q_z(yaw) ∘ q_y(pitch) ∘ q_x(roll)` (the direct product of the
    /// half-angle quaternions; not re-signed, so `w` may be negative for large angles).
    #[inline]
    #[must_use]
    pub fn to_quat(self) -> UnitQuat {
        let (sr, cr) = (0.5 * self.roll).sin_cos();
        let (sp, cp) = (0.5 * self.pitch).sin_cos();
        let (sy, cy) = (0.5 * self.yaw).sin_cos();
        let q = GlamQuat::from_xyzw(
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        );
        UnitQuat { q }
    }

    /// The angles of a rotation matrix, with the gimbal-lock flag.
    ///
    /// `pitch = atan2(−r20, √(r00² + r10²))` (never `asin`, so entries a rounding error outside
    /// [−1, 1] are harmless) and `yaw = atan2(r10, r00)`. Roll is
    /// `atan2(sin ψ r02 − cos ψ r12, cos ψ r11 − sin ψ r01)`, which equals `atan2(r21, r22)` in
    /// exact arithmetic but stays accurate near gimbal lock, where `r21, r22` are tiny and carry
    /// only absolute accuracy (the rows it uses are O(1)). At gimbal lock
    /// (`√(r00² + r10²) ≤ 16 ε`): roll = 0, yaw = `atan2(−r01, r11)`, which reproduces R.
    #[inline]
    #[must_use]
    pub fn from_matrix(r: So3) -> (Self, GimbalLock) {
        let m = r.m;
        let (r00, r10, r20) = (m.x_axis.x, m.x_axis.y, m.x_axis.z);
        let (r01, r11) = (m.y_axis.x, m.y_axis.y);
        let (r02, r12) = (m.z_axis.x, m.z_axis.y);
        let cp = r00.hypot(r10);
        let pitch = (-r20).atan2(cp);
        if cp <= GIMBAL_LOCK_TOL {
            let yaw = (-r01).atan2(r11);
            let lock = if r20 < 0.0 {
                GimbalLock::PitchUp
            } else {
                GimbalLock::PitchDown
            };
            (Self::new(0.0, pitch, yaw), lock)
        } else {
            let yaw = r10.atan2(r00);
            let (sy, cy) = yaw.sin_cos();
            let roll = (sy * r02 - cy * r12).atan2(cy * r11 - sy * r01);
            (Self::new(roll, pitch, yaw), GimbalLock::None)
        }
    }

    /// The angles of a unit quaternion: exactly [`EulerZyx::from_matrix`] of `R(q)`, so `q` and
    /// `−q` give the same angles.
    #[inline]
    #[must_use]
    pub fn from_quat(q: UnitQuat) -> (Self, GimbalLock) {
        Self::from_matrix(So3 {
            m: quat_to_matrix(q.q),
        })
    }
}

// ---------------------------------------------------------------------------------------------
// The 24 sequences (the width-neutral `EulerSequence` lives at the crate root)
// ---------------------------------------------------------------------------------------------

/// The rotation of the angles `[a, b, c]` (radians): intrinsic `R_1(a) R_2(b) R_3(c)`,
/// extrinsic `R_3(c) R_2(b) R_1(a)`, with `R_k` the elementary rotation about the k-th axis
/// of the sequence.
#[inline]
#[must_use]
pub fn to_matrix(seq: EulerSequence, angles: [Real; 3]) -> So3 {
    let r: [Mat3; 3] =
        core::array::from_fn(|k| elementary_matrix(seq.axes()[k].index(), angles[k]));
    let m = if seq.is_intrinsic() {
        r[0] * r[1] * r[2]
    } else {
        r[2] * r[1] * r[0]
    };
    So3 { m }
}

/// The unit quaternion of the angles, the same product as [`to_matrix`] of
/// elementary half-angle quaternions (not re-signed).
#[inline]
#[must_use]
pub fn to_quat(seq: EulerSequence, angles: [Real; 3]) -> UnitQuat {
    let q: [GlamQuat; 3] =
        core::array::from_fn(|k| elementary_quat(seq.axes()[k].index(), angles[k]));
    let q = if seq.is_intrinsic() {
        q[0] * q[1] * q[2]
    } else {
        q[2] * q[1] * q[0]
    };
    UnitQuat { q }
}

/// The angles of a rotation matrix (through its quaternion, [`matrix_to_quat`], which is
/// robust to entries slightly outside [−1, 1]); see [`from_quat`].
#[inline]
#[must_use]
pub fn from_matrix(seq: EulerSequence, r: So3) -> ([Real; 3], GimbalLock) {
    angles_of(seq, matrix_to_quat(r.m))
}

/// The angles of a unit quaternion, by the direct method of Bernardes & Viollet (2022), as
/// scipy computes them; `q` and `−q` give the same angles. Ranges and the gimbal-lock rule as
/// in the module docs.
#[inline]
#[must_use]
pub fn from_quat(seq: EulerSequence, q: UnitQuat) -> ([Real; 3], GimbalLock) {
    angles_of(seq, q.q)
}

fn angles_of(seq: EulerSequence, q: GlamQuat) -> ([Real; 3], GimbalLock) {
    let q = canonical_quat(q);
    let qv = [q.x, q.y, q.z];
    // The method is written for extrinsic sequences; an intrinsic one is the reversed
    // extrinsic sequence with reversed angles.
    let (i, j, mut k) = if seq.is_intrinsic() {
        (
            seq.axes()[2].index(),
            seq.axes()[1].index(),
            seq.axes()[0].index(),
        )
    } else {
        (
            seq.axes()[0].index(),
            seq.axes()[1].index(),
            seq.axes()[2].index(),
        )
    };
    let symmetric = i == k;
    if symmetric {
        k = 3 - i - j;
    }
    // +1 for an even permutation (i, j, k), −1 for odd.
    let sign: Real = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
    let (a, b, c, d) = if symmetric {
        (q.w, qv[i], qv[j], qv[k] * sign)
    } else {
        (
            q.w - qv[j],
            qv[i] + qv[k] * sign,
            qv[j] + q.w,
            qv[k] * sign - qv[i],
        )
    };
    let hab = a.hypot(b);
    let hcd = c.hypot(d);
    let mut middle = 2.0 * hcd.atan2(hab);
    // sin(middle) = 2 hab hcd / (a² + b² + c² + d²), scale-free.
    let n2 = a * a + b * b + c * c + d * d;
    let locked = 2.0 * hab * hcd <= GIMBAL_LOCK_TOL * n2;
    let half_sum = b.atan2(a);
    let half_diff = d.atan2(c);
    // Index of the method's first and third angle in the output (the output follows the
    // sequence as written).
    let (first, third) = if seq.is_intrinsic() { (2, 0) } else { (0, 2) };
    let mut angles = [0.0; 3];
    let lock = if locked {
        // The third angle of the sequence as written is 0; the other takes everything.
        let near_zero = hcd <= hab;
        let free = if near_zero {
            2.0 * half_sum
        } else if seq.is_intrinsic() {
            2.0 * half_diff
        } else {
            -2.0 * half_diff
        };
        angles[0] = free;
        angles[2] = 0.0;
        if near_zero {
            GimbalLock::PitchDown
        } else {
            GimbalLock::PitchUp
        }
    } else {
        angles[first] = half_sum - half_diff;
        angles[third] = half_sum + half_diff;
        GimbalLock::None
    };
    if !symmetric {
        angles[third] *= sign;
        middle -= consts::FRAC_PI_2;
    }
    angles[1] = middle;
    angles[0] = wrap_angle(angles[0]);
    angles[2] = wrap_angle(angles[2]);
    (angles, lock)
}

#[cfg(test)]
mod tests {
    use super::super::so2::standard_normal;
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-12 };

    /// A matrix from its rows (written row-major, as on paper).
    fn rows(r: [[Real; 3]; 3]) -> Mat3 {
        Mat3::from_cols_array_2d(&r).transpose()
    }

    /// Elementary rotations written out by hand, independent of the module's helper.
    fn hand(axis: char, a: Real) -> Mat3 {
        let (s, c) = (a.sin(), a.cos());
        match axis {
            'x' => rows([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]),
            'y' => rows([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]),
            _ => rows([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
        }
    }

    /// The reference product for a sequence name (scipy's rule).
    fn hand_product(name: &str, a: [Real; 3]) -> Mat3 {
        let ch: Vec<char> = name.chars().map(|c| c.to_ascii_lowercase()).collect();
        let r: Vec<Mat3> = (0..3).map(|k| hand(ch[k], a[k])).collect();
        if name.chars().next().unwrap().is_ascii_uppercase() {
            r[0] * r[1] * r[2]
        } else {
            r[2] * r[1] * r[0]
        }
    }

    fn max_diff(a: Mat3, b: Mat3) -> Real {
        (a - b)
            .to_cols_array()
            .iter()
            .fold(0.0, |m: Real, x| m.max(x.abs()))
    }

    fn random_quat(rng: &mut StdRng) -> GlamQuat {
        let mut z = || standard_normal(rng);
        GlamQuat::from_xyzw(z(), z(), z(), z()).normalize()
    }

    fn names() -> Vec<String> {
        let v: Vec<String> = EulerSequence::all().iter().map(|s| s.to_string()).collect();
        assert_eq!(v.len(), 24);
        let mut u = v.clone();
        u.sort();
        u.dedup();
        assert_eq!(u.len(), 24, "duplicate sequences");
        v
    }

    #[test]
    fn parse_and_display() {
        for n in names() {
            let s = EulerSequence::parse(&n).unwrap();
            assert_eq!(s.to_string(), n);
            assert_eq!(n.parse::<EulerSequence>(), Ok(s));
        }
        for bad in ["", "xy", "xyzx", "xXy", "xxy", "xyy", "XYY", "abc", "XyZ"] {
            assert!(EulerSequence::parse(bad).is_none(), "{bad}");
        }
        assert_eq!(EulerSequence::parse("ZYX"), Some(EulerSequence::ZYX));
        assert!(EulerSequence::parse("zxz").unwrap().is_proper());
        assert!(!EulerSequence::parse("zxy").unwrap().is_proper());
    }

    #[test]
    fn to_matrix_matches_hand_products() {
        let mut rng = StdRng::seed_from_u64(21);
        for n in names() {
            let s = EulerSequence::parse(&n).unwrap();
            for _ in 0..50 {
                let a: [Real; 3] = core::array::from_fn(|_| rng.random_range(-4.0..4.0));
                let m = to_matrix(s, a).m;
                assert!(max_diff(m, hand_product(&n, a)) < 8.0 * TOL, "{n}");
                assert!(
                    max_diff(quat_to_matrix(to_quat(s, a).q), m) < 8.0 * TOL,
                    "{n}"
                );
            }
        }
        // intrinsic ZYX [a, b, c] == extrinsic xyz [c, b, a]
        let (a, b, c) = (0.3, -1.1, 2.4);
        let zyx = to_matrix(EulerSequence::parse("ZYX").unwrap(), [a, b, c]).m;
        let xyz = to_matrix(EulerSequence::parse("xyz").unwrap(), [c, b, a]).m;
        assert!(max_diff(zyx, xyz) < 4.0 * TOL);
        // EulerZyx closed forms agree with the sequence
        let e = EulerZyx::new(c, b, a);
        assert!(max_diff(e.to_matrix().m, zyx) < 4.0 * TOL);
        assert!(max_diff(quat_to_matrix(e.to_quat().q), zyx) < 4.0 * TOL);
    }

    #[test]
    #[allow(clippy::excessive_precision)]
    fn scipy_published_value() {
        // scipy docs: Rotation.from_euler('zyx', [45, 60, 30], degrees=True).as_quat()
        // = [0.39190384, 0.36042341, 0.43967974, 0.72331741] (x, y, z, w).
        let d = consts::PI / 180.0;
        let s = EulerSequence::parse("zyx").unwrap();
        let q = canonical_quat(to_quat(s, [45.0 * d, 60.0 * d, 30.0 * d]).q);
        let expect = [0.39190384, 0.36042341, 0.43967974, 0.72331741];
        for (got, want) in [q.x, q.y, q.z, q.w].iter().zip(expect) {
            assert!((got - want).abs() < 1e-6, "{q:?}");
        }
        let (back, lock) = from_quat(s, UnitQuat { q });
        assert_eq!(lock, GimbalLock::None);
        for (got, want) in back.iter().zip([45.0 * d, 60.0 * d, 30.0 * d]) {
            assert!((got - want).abs() < 4.0 * TOL);
        }
    }

    #[test]
    fn roundtrip_random_rotations_every_sequence() {
        let mut rng = StdRng::seed_from_u64(22);
        let mut worst: Real = 0.0;
        for n in names() {
            let s = EulerSequence::parse(&n).unwrap();
            for _ in 0..300 {
                let q = random_quat(&mut rng);
                let m = quat_to_matrix(q);
                let (a, lock) = from_matrix(s, So3 { m });
                assert_eq!(lock, GimbalLock::None);
                let mid = if s.is_proper() {
                    0.0..=consts::PI
                } else {
                    -consts::FRAC_PI_2..=consts::FRAC_PI_2
                };
                assert!(mid.contains(&a[1]), "{n} {a:?}");
                assert!(a[0].abs() <= consts::PI && a[2].abs() <= consts::PI);
                let err = max_diff(to_matrix(s, a).m, m);
                worst = worst.max(err);
                // q and −q give the same angles
                let (b, _) = from_quat(s, UnitQuat { q: -q });
                let (c, _) = from_quat(s, UnitQuat { q });
                assert_eq!(b, c);
            }
            // angles in range come back
            for _ in 0..100 {
                let mid = if s.is_proper() {
                    rng.random_range(0.05..3.09)
                } else {
                    rng.random_range(-1.52..1.52)
                };
                let a = [
                    rng.random_range(-3.1..3.1),
                    mid,
                    rng.random_range(-3.1..3.1),
                ];
                let (b, _) = from_matrix(s, to_matrix(s, a));
                for k in 0..3 {
                    assert!((a[k] - b[k]).abs() < 64.0 * TOL, "{n} {a:?} {b:?}");
                }
            }
        }
        assert!(worst < 8.0 * TOL, "{worst}");
    }

    #[test]
    fn gimbal_lock_every_sequence() {
        let mut rng = StdRng::seed_from_u64(23);
        for n in names() {
            let s = EulerSequence::parse(&n).unwrap();
            let limits = if s.is_proper() {
                [
                    (0.0, GimbalLock::PitchDown),
                    (consts::PI, GimbalLock::PitchUp),
                ]
            } else {
                [
                    (-consts::FRAC_PI_2, GimbalLock::PitchDown),
                    (consts::FRAC_PI_2, GimbalLock::PitchUp),
                ]
            };
            for (mid, want) in limits {
                for _ in 0..20 {
                    let a = [
                        rng.random_range(-3.0..3.0),
                        mid,
                        rng.random_range(-3.0..3.0),
                    ];
                    let r = to_matrix(s, a);
                    let (b, lock) = from_matrix(s, r);
                    assert_eq!(lock, want, "{n} {a:?} {b:?}");
                    assert!(lock.is_locked());
                    assert_eq!(b[2], 0.0);
                    assert!(b.iter().all(|x| x.is_finite()));
                    assert!(
                        max_diff(to_matrix(s, b).m, r.m) < 8.0 * TOL,
                        "{n} {a:?} {b:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn zyx_struct_equals_sequence_api() {
        let mut rng = StdRng::seed_from_u64(24);
        let s = EulerSequence::ZYX;
        for _ in 0..500 {
            let q = random_quat(&mut rng);
            let r = So3 {
                m: quat_to_matrix(q),
            };
            let (e, lock) = EulerZyx::from_matrix(r);
            let (a, lock2) = from_matrix(s, r);
            assert_eq!(lock, lock2);
            assert!((e.yaw - a[0]).abs() < 16.0 * TOL);
            assert!((e.pitch - a[1]).abs() < 16.0 * TOL);
            assert!((e.roll - a[2]).abs() < 16.0 * TOL);
            assert!(max_diff(e.to_matrix().m, r.m) < 8.0 * TOL);
            let (eq, _) = EulerZyx::from_quat(UnitQuat { q });
            let (eqn, _) = EulerZyx::from_quat(UnitQuat { q: -q });
            assert_eq!(eq, eqn);
            assert!((eq.yaw - e.yaw).abs() < 16.0 * TOL);
        }
        // at gimbal lock both put everything into yaw
        for (pitch, want, yaw) in [
            (consts::FRAC_PI_2, GimbalLock::PitchUp, 0.5 - 0.3),
            (-consts::FRAC_PI_2, GimbalLock::PitchDown, 0.5 + 0.3),
        ] {
            let r = EulerZyx::new(0.3, pitch, 0.5).to_matrix();
            let (e, lock) = EulerZyx::from_matrix(r);
            assert_eq!(lock, want);
            assert_eq!(e.roll, 0.0);
            assert!((e.yaw - yaw).abs() < 8.0 * TOL, "{e:?}");
            assert!((e.pitch - pitch).abs() < 8.0 * TOL);
            let (a, lock2) = from_matrix(s, r);
            assert_eq!(lock2, want);
            assert!((a[0] - yaw).abs() < 8.0 * TOL && a[2] == 0.0);
        }
    }

    #[test]
    fn no_nan_just_outside_unit_range() {
        // Ry(π/2) with r20 rounded past −1.
        let m = rows([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.000_000_1, 0.0, 0.0]]);
        let r = So3 { m };
        let (e, lock) = EulerZyx::from_matrix(r);
        assert!(e.to_array().iter().all(|x| x.is_finite()));
        assert_eq!(lock, GimbalLock::PitchUp);
        assert!((e.pitch - consts::FRAC_PI_2).abs() < 4.0 * TOL);
        for n in names() {
            let s = EulerSequence::parse(&n).unwrap();
            let (a, _) = from_matrix(s, r);
            assert!(a.iter().all(|x| x.is_finite()), "{n}");
            assert!(max_diff(to_matrix(s, a).m, m) < 1e-6, "{n}");
        }
        // a matrix entry above 1 on the diagonal
        let m = rows([[1.000_000_1, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        let (e, _) = EulerZyx::from_matrix(So3 { m });
        assert!(e.to_array().iter().all(|x| x.is_finite()));
    }

    #[test]
    fn near_gimbal_lock_accuracy() {
        let mut worst: Real = 0.0;
        let mut rng = StdRng::seed_from_u64(25);
        for &delta in &[1e-7, 1e-5, 1e-3] {
            for &sgn in &[1.0, -1.0] {
                for _ in 0..50 {
                    let pitch = sgn * (consts::FRAC_PI_2 - delta);
                    let e = EulerZyx::new(
                        rng.random_range(-3.0..3.0),
                        pitch,
                        rng.random_range(-3.0..3.0),
                    );
                    let r = e.to_matrix();
                    let (back, _) = EulerZyx::from_matrix(r);
                    worst = worst.max(max_diff(back.to_matrix().m, r.m));
                    for n in names() {
                        let s = EulerSequence::parse(&n).unwrap();
                        let (a, _) = from_matrix(s, r);
                        worst = worst.max(max_diff(to_matrix(s, a).m, r.m));
                    }
                    // also a matrix carrying only absolute accuracy (renormalised product)
                    let m = quat_to_matrix(matrix_to_quat(r.m));
                    let (back, _) = EulerZyx::from_matrix(So3 { m });
                    worst = worst.max(max_diff(back.to_matrix().m, m));
                }
            }
        }
        assert!(worst < 8.0 * TOL, "{worst}");
    }
}
