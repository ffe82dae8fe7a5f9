//! Point kernels over SoA batches: rotate or transform points by one rotation or pose
//! (broadcast), by a pose per point, or by a pose picked per point from a table through an index
//! column; and the inverse of each.
//!
//! Conventions: a pose `(p, q)` is world-from-body, `s_W = R(q) s_B + p`; its inverse maps world
//! to body, `s_B = R(q)ᵀ (s_W − p)`. Quaternions are `[w, x, y, z]`. A broadcast rotation is
//! converted to a matrix once per call (a matrix–vector product per point is cheaper than a
//! quaternion rotation, and the kernel then streams at the memory bound). NaN points give NaN.

use super::soa::{PointsMut, PointsRef, PosesRef};
use super::{GlamQuat, Real, Vec3, rodrigues};
use crate::error::{IndexedError, LengthMismatch, check_len};
use crate::exec::{Body, Par, execute_aligned};
use crate::macros::lanewise;
use crate::simd::Madd;

/// A rigid map as `[r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz]`.
type Affine = [Real; 12];

/// `R s + t` for one point.
#[inline(always)]
fn affine_lane<M: Madd>(m: Affine, x: Real, y: Real, z: Real) -> [Real; 3] {
    [
        M::madd(m[0], x, M::madd(m[1], y, M::madd(m[2], z, m[9]))),
        M::madd(m[3], x, M::madd(m[4], y, M::madd(m[5], z, m[10]))),
        M::madd(m[6], x, M::madd(m[7], y, M::madd(m[8], z, m[11]))),
    ]
}

/// The affine map of (rotation, translation), the rotation normalised first.
fn affine(rotation: GlamQuat, translation: Vec3) -> Affine {
    let r = rodrigues::quat_to_matrix(rotation.normalize());
    let r = r.transpose().to_cols_array(); // row-major
    [
        r[0],
        r[1],
        r[2],
        r[3],
        r[4],
        r[5],
        r[6],
        r[7],
        r[8],
        translation.x,
        translation.y,
        translation.z,
    ]
}

/// The affine map of the inverse pose: `(Rᵀ, −Rᵀ t)`.
fn inverse_affine(rotation: GlamQuat, translation: Vec3) -> Affine {
    let r = rodrigues::quat_to_matrix(rotation.normalize());
    let t = -(r.transpose() * translation);
    let r = r.to_cols_array(); // column-major of R = row-major of Rᵀ
    [
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], t.x, t.y, t.z,
    ]
}

lanewise!(AffineBody { m: Affine }: PointsRef [x: ix, y: iy, z: iz] => PointsMut [x: ox, y: oy, z: oz], affine_lane);
lanewise!(AffineInPlace { m: Affine }: inplace PointsMut [x: x, y: y, z: z], affine_lane);

fn broadcast(
    m: Affine,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("out", out.len(), src.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, AffineBody { m }, (src, out), out_ptr);
    Ok(())
}

/// Rotates every point by one rotation: `R(q) s` (q is normalised first).
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn rotate(
    rotation: GlamQuat,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    broadcast(affine(rotation, Vec3::ZERO), src, out, par)
}

/// [`rotate`] in place.
#[inline]
pub fn rotate_in_place(rotation: GlamQuat, pts: PointsMut<'_>, par: Par) {
    let out_ptr = pts.x.as_ptr();
    execute_aligned(
        par,
        AffineInPlace {
            m: affine(rotation, Vec3::ZERO),
        },
        (pts,),
        out_ptr,
    );
}

/// Transforms every point by one pose (world-from-body): `s_W = R(q) s_B + p`.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn transform(
    rotation: GlamQuat,
    translation: Vec3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    broadcast(affine(rotation, translation), src, out, par)
}

/// [`transform`] in place.
#[inline]
pub fn transform_in_place(rotation: GlamQuat, translation: Vec3, pts: PointsMut<'_>, par: Par) {
    let out_ptr = pts.x.as_ptr();
    execute_aligned(
        par,
        AffineInPlace {
            m: affine(rotation, translation),
        },
        (pts,),
        out_ptr,
    );
}

/// Transforms every point by the inverse of one pose (world to body): `s_B = R(q)ᵀ (s_W − p)`.
///
/// # Errors
/// [`LengthMismatch`] (`out`) if `out` differs in length from `src`.
#[inline]
pub fn inverse_transform(
    rotation: GlamQuat,
    translation: Vec3,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    broadcast(inverse_affine(rotation, translation), src, out, par)
}

/// [`inverse_transform`] in place.
#[inline]
pub fn inverse_transform_in_place(
    rotation: GlamQuat,
    translation: Vec3,
    pts: PointsMut<'_>,
    par: Par,
) {
    let out_ptr = pts.x.as_ptr();
    execute_aligned(
        par,
        AffineInPlace {
            m: inverse_affine(rotation, translation),
        },
        (pts,),
        out_ptr,
    );
}

/// `R(q) s + p` (or, `inverse`, `R(q)ᵀ (s − p)`) for a unit quaternion, with
/// `t = 2 q_v × s`, `R(q) s = s + w t + q_v × t`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pose_lane<M: Madd, const INVERSE: bool>(
    tx: Real,
    ty: Real,
    tz: Real,
    qw: Real,
    qx: Real,
    qy: Real,
    qz: Real,
    x: Real,
    y: Real,
    z: Real,
) -> [Real; 3] {
    let (x, y, z, ux, uy, uz) = if INVERSE {
        (x - tx, y - ty, z - tz, -qx, -qy, -qz)
    } else {
        (x, y, z, qx, qy, qz)
    };
    let cx = 2.0 * M::madd(uy, z, -(uz * y));
    let cy = 2.0 * M::madd(uz, x, -(ux * z));
    let cz = 2.0 * M::madd(ux, y, -(uy * x));
    let rx = M::madd(qw, cx, x) + M::madd(uy, cz, -(uz * cy));
    let ry = M::madd(qw, cy, y) + M::madd(uz, cx, -(ux * cz));
    let rz = M::madd(qw, cz, z) + M::madd(ux, cy, -(uy * cx));
    if INVERSE {
        [rx, ry, rz]
    } else {
        [rx + tx, ry + ty, rz + tz]
    }
}

#[derive(Clone, Copy)]
struct PerPose<const INVERSE: bool>;

impl<'a, 'b, 'c, const INVERSE: bool> Body<(PosesRef<'a>, PointsRef<'b>, PointsMut<'c>)>
    for PerPose<INVERSE>
{
    #[inline(always)]
    fn run<M: Madd>(self, (p, s, o): (PosesRef<'a>, PointsRef<'b>, PointsMut<'c>)) {
        let n = p.len();
        let (tx, ty, tz) = (&p.tx[..n], &p.ty[..n], &p.tz[..n]);
        let (qw, qx, qy, qz) = (&p.qw[..n], &p.qx[..n], &p.qy[..n], &p.qz[..n]);
        let (x, y, z) = (&s.x[..n], &s.y[..n], &s.z[..n]);
        let (ox, oy, oz) = (&mut o.x[..n], &mut o.y[..n], &mut o.z[..n]);
        for i in 0..n {
            [ox[i], oy[i], oz[i]] = pose_lane::<M, INVERSE>(
                tx[i], ty[i], tz[i], qw[i], qx[i], qy[i], qz[i], x[i], y[i], z[i],
            );
        }
    }
}

fn per_pose<const INVERSE: bool>(
    poses: PosesRef<'_>,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    check_len("points", src.len(), poses.len())?;
    check_len("out", out.len(), poses.len())?;
    let out_ptr = out.x.as_ptr();
    execute_aligned(par, PerPose::<INVERSE>, (poses, src, out), out_ptr);
    Ok(())
}

/// Transforms point `i` by pose `i` (world-from-body, unit quaternions): `R(q_i) s_i + p_i`.
///
/// # Errors
/// [`LengthMismatch`] (`points` or `out`) if the lengths differ from the number of poses.
#[inline]
pub fn transform_by_poses(
    poses: PosesRef<'_>,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    per_pose::<false>(poses, src, out, par)
}

/// Transforms point `i` by the inverse of pose `i`: `R(q_i)ᵀ (s_i − p_i)`.
///
/// # Errors
/// [`LengthMismatch`] (`points` or `out`) if the lengths differ from the number of poses.
#[inline]
pub fn inverse_transform_by_poses(
    poses: PosesRef<'_>,
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), LengthMismatch> {
    per_pose::<true>(poses, src, out, par)
}

/// A table of affine maps, padded to a power of two so `index & mask` is provably in bounds.
#[derive(Clone, Copy)]
struct Indexed<'t> {
    table: &'t [Affine],
    mask: usize,
}

impl<'a, 'b, 'c> Body<(&'a [u32], PointsRef<'b>, PointsMut<'c>)> for Indexed<'_> {
    #[inline(always)]
    fn run<M: Madd>(self, (idx, s, o): (&'a [u32], PointsRef<'b>, PointsMut<'c>)) {
        let n = idx.len();
        let (x, y, z) = (&s.x[..n], &s.y[..n], &s.z[..n]);
        let (ox, oy, oz) = (&mut o.x[..n], &mut o.y[..n], &mut o.z[..n]);
        let table = &self.table[..self.mask + 1];
        for i in 0..n {
            // Indices were checked against the table length; the mask only removes the bounds check.
            let m = table[idx[i] as usize & self.mask];
            [ox[i], oy[i], oz[i]] = affine_lane::<M>(m, x[i], y[i], z[i]);
        }
    }
}

fn indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
    inverse: bool,
) -> Result<(), IndexedError> {
    check_len("index", index.len(), src.len())?;
    check_len("out", out.len(), src.len())?;
    let t = table.len();
    if let Some(row) = index.iter().position(|&k| k as usize >= t) {
        return Err(IndexedError::IndexOutOfRange {
            row,
            index: index[row] as usize,
            table_len: t,
        });
    }
    if src.is_empty() {
        return Ok(());
    }
    let size = t.next_power_of_two();
    let mut maps = vec![[0.0; 12]; size];
    for (k, m) in maps.iter_mut().enumerate().take(t) {
        let [tx, ty, tz, w, x, y, z] = table.row(k).unwrap_or_default();
        let (q, p) = (GlamQuat::from_xyzw(x, y, z, w), Vec3::new(tx, ty, tz));
        *m = if inverse {
            inverse_affine(q, p)
        } else {
            affine(q, p)
        };
    }
    let out_ptr = out.x.as_ptr();
    execute_aligned(
        par,
        Indexed {
            table: &maps,
            mask: size - 1,
        },
        (index, src, out),
        out_ptr,
    );
    Ok(())
}

/// Transforms point `i` by the pose `table[index[i]]` (world-from-body): a point cloud that spans
/// many frames. The table's quaternions are normalised and converted to matrices once per call.
///
/// # Errors
/// [`IndexedError::Length`] if `index` or `out` differs in length from `src`;
/// [`IndexedError::IndexOutOfRange`] naming the first row whose index is past the table (nothing
/// is written then).
#[inline]
pub fn transform_indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), IndexedError> {
    indexed(table, index, src, out, par, false)
}

/// Transforms point `i` by the inverse of the pose `table[index[i]]`: `R_kᵀ (s_i − p_k)`.
///
/// # Errors
/// As [`transform_indexed`].
#[inline]
pub fn inverse_transform_indexed(
    table: PosesRef<'_>,
    index: &[u32],
    src: PointsRef<'_>,
    out: PointsMut<'_>,
    par: Par,
) -> Result<(), IndexedError> {
    indexed(table, index, src, out, par, true)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::super::soa::{Points, Poses};
    use super::super::{Mat3, consts};
    use super::*;
    use crate::testutil::{LARGE, LENGTHS, each_level};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 1e-5 } else { 1e-13 };

    fn rand_quat(rng: &mut StdRng) -> GlamQuat {
        let axis = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        rodrigues::exp_quat(axis.normalize_or(Vec3::X) * rng.random_range(0.0..consts::PI))
    }

    /// Random points plus NaN points (every 97th) and the 180° rotations about each axis.
    fn points(n: usize, rng: &mut StdRng) -> Vec<Vec3> {
        (0..n)
            .map(|i| {
                if i % 97 == 5 {
                    Vec3::new(Real::NAN, 1.0, 2.0)
                } else {
                    Vec3::new(
                        rng.random_range(-50.0..50.0),
                        rng.random_range(-50.0..50.0),
                        rng.random_range(-50.0..50.0),
                    )
                }
            })
            .collect()
    }

    fn as_se3(v: &[(Vec3, GlamQuat)]) -> Vec<super::super::core_width::Se3> {
        use super::super::core_width::{Se3, UnitQuat};
        v.iter()
            .map(|(t, q)| Se3::new(*t, UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z)))
            .collect()
    }

    fn close(a: Vec3, b: Vec3, what: &str, i: usize) {
        if b.is_nan() {
            assert!(a.is_nan(), "{what} {i}: NaN point must stay NaN, got {a:?}");
        } else {
            let scale = 1.0 + b.length();
            assert!(
                (a - b).length() <= TOL * scale,
                "{what} {i}: {a:?} vs {b:?}"
            );
        }
    }

    fn bits(p: &Points) -> Vec<[u64; 3]> {
        (0..p.len())
            .map(|i| p.row(i).unwrap().map(|v| v.to_bits() as u64))
            .collect()
    }

    fn check(n: usize) {
        let mut rng = StdRng::seed_from_u64(n as u64 + 77);
        let v = points(n, &mut rng);
        let src = Points::from_glam(&v);
        let specials = [
            GlamQuat::from_xyzw(1.0, 0.0, 0.0, 0.0),
            GlamQuat::from_xyzw(0.0, 1.0, 0.0, 0.0),
            GlamQuat::from_xyzw(0.0, 0.0, 1.0, 0.0),
            rand_quat(&mut rng),
        ];
        for q in specials {
            let t = Vec3::new(3.0, -4.0, 5.0);
            let r = Mat3::from_quat(q);
            let run = |f: &dyn Fn(PointsMut<'_>, Par)| {
                let mut s = Points::zeros(n);
                let mut p = Points::zeros(n);
                f(s.as_mut(), Par::Seq);
                f(p.as_mut(), Par::Rayon(0));
                assert_eq!(bits(&s), bits(&p), "serial == parallel");
                s
            };
            let a = run(&|o, par| rotate(q, src.as_ref(), o, par).unwrap());
            let b = run(&|o, par| transform(q, t, src.as_ref(), o, par).unwrap());
            let c = run(&|o, par| inverse_transform(q, t, src.as_ref(), o, par).unwrap());
            let mut ia = src.clone();
            rotate_in_place(q, ia.as_mut(), Par::Rayon(0));
            let mut ib = src.clone();
            transform_in_place(q, t, ib.as_mut(), Par::Seq);
            let mut ic = src.clone();
            inverse_transform_in_place(q, t, ic.as_mut(), Par::Rayon(2));
            assert_eq!(bits(&ia), bits(&a));
            assert_eq!(bits(&ib), bits(&b));
            assert_eq!(bits(&ic), bits(&c));
            for i in 0..n {
                close(a.get(i).unwrap(), q * v[i], "rotate", i);
                close(b.get(i).unwrap(), r * v[i] + t, "transform", i);
                close(c.get(i).unwrap(), r.transpose() * (v[i] - t), "inverse", i);
            }
        }
        // per-point poses
        let poses: Vec<(Vec3, GlamQuat)> = (0..n)
            .map(|i| {
                let q = if i % 3 == 0 {
                    specials[i % 4]
                } else {
                    rand_quat(&mut rng)
                };
                (
                    Vec3::new(rng.random_range(-9.0..9.0), 1.0, i as Real * 1e-3),
                    q,
                )
            })
            .collect();
        let ps = Poses::from_glam(&as_se3(&poses));
        for inverse in [false, true] {
            let f = if inverse {
                inverse_transform_by_poses
            } else {
                transform_by_poses
            };
            let mut s = Points::zeros(n);
            let mut p = Points::zeros(n);
            f(ps.as_ref(), src.as_ref(), s.as_mut(), Par::Seq).unwrap();
            f(ps.as_ref(), src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
            assert_eq!(bits(&s), bits(&p));
            for i in 0..n {
                let (t, q) = poses[i];
                let e = if inverse {
                    q.conjugate() * (v[i] - t)
                } else {
                    q * v[i] + t
                };
                close(s.get(i).unwrap(), e, "per-pose", i);
            }
        }
        // indexed by a table
        let tn = 1 + n % 13;
        let table: Vec<(Vec3, GlamQuat)> = (0..tn)
            .map(|k| (Vec3::new(k as Real, -2.0, 0.5), rand_quat(&mut rng)))
            .collect();
        let tb = Poses::from_glam(&as_se3(&table));
        let index: Vec<u32> = (0..n).map(|_| rng.random_range(0..tn as u32)).collect();
        for inverse in [false, true] {
            let f = if inverse {
                inverse_transform_indexed
            } else {
                transform_indexed
            };
            let mut s = Points::zeros(n);
            let mut p = Points::zeros(n);
            f(tb.as_ref(), &index, src.as_ref(), s.as_mut(), Par::Seq).unwrap();
            f(tb.as_ref(), &index, src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
            assert_eq!(bits(&s), bits(&p));
            for i in 0..n {
                let (t, q) = table[index[i] as usize];
                let r = Mat3::from_quat(q);
                let e = if inverse {
                    r.transpose() * (v[i] - t)
                } else {
                    r * v[i] + t
                };
                close(s.get(i).unwrap(), e, "indexed", i);
            }
        }
    }

    #[test]
    fn kernels_match_glam_at_every_level() {
        each_level(|_| {
            for &n in LENGTHS {
                check(n);
            }
        });
    }

    #[test]
    fn large_transform() {
        let _g = crate::testutil::lock();
        let mut rng = StdRng::seed_from_u64(3);
        let v = points(LARGE, &mut rng);
        let src = Points::from_glam(&v);
        let q = rand_quat(&mut rng);
        let t = Vec3::new(1.0, 2.0, 3.0);
        let mut s = Points::zeros(LARGE);
        let mut p = Points::zeros(LARGE);
        transform(q, t, src.as_ref(), s.as_mut(), Par::Seq).unwrap();
        transform(q, t, src.as_ref(), p.as_mut(), Par::Rayon(0)).unwrap();
        assert_eq!(bits(&s), bits(&p));
        let r = Mat3::from_quat(q);
        for i in (0..LARGE).step_by(11) {
            close(s.get(i).unwrap(), r * v[i] + t, "large", i);
        }
    }

    #[test]
    fn errors_name_the_offender() {
        let src = Points::zeros(4);
        let mut out = Points::zeros(4);
        let table = Poses::zeros(2);
        let e = transform_indexed(
            table.as_ref(),
            &[0, 1, 2, 0],
            src.as_ref(),
            out.as_mut(),
            Par::Seq,
        )
        .unwrap_err();
        assert_eq!(
            e,
            IndexedError::IndexOutOfRange {
                row: 2,
                index: 2,
                table_len: 2
            }
        );
        assert_eq!(
            e.to_string(),
            "row 2: index 2 is out of range for a table of 2 entries"
        );
        let e = transform_indexed(
            table.as_ref(),
            &[0, 1],
            src.as_ref(),
            out.as_mut(),
            Par::Seq,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "slice `index` has 2 elements, expected 4");
        let poses = Poses::zeros(3);
        let e =
            transform_by_poses(poses.as_ref(), src.as_ref(), out.as_mut(), Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `points` has 4 elements, expected 3");
        let mut short = Points::zeros(3);
        assert!(rotate(GlamQuat::IDENTITY, src.as_ref(), short.as_mut(), Par::Seq).is_err());
    }

    #[test]
    fn unaligned_views_match_aligned_containers() {
        let mut rng = StdRng::seed_from_u64(4);
        let n = 40_003 + 3;
        let cols: Vec<Vec<Real>> = (0..3)
            .map(|_| (0..n).map(|_| rng.random_range(-10.0..10.0)).collect())
            .collect();
        let q = GlamQuat::from_xyzw(0.3, -0.2, 0.5, 0.8).normalize();
        let t = Vec3::new(1.0, -2.0, 3.0);
        each_level(|_| {
            for off in 0..3 {
                let m = n - off;
                let view =
                    PointsRef::new(&cols[0][off..], &cols[1][off..], &cols[2][off..]).unwrap();
                let aligned = Points::from_view(view);
                let (mut ox, mut oy, mut oz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                let out = PointsMut::new(&mut ox[off..], &mut oy[off..], &mut oz[off..]).unwrap();
                transform(q, t, view, out, Par::Rayon(0)).unwrap();
                let mut expect = Points::zeros(m);
                transform(q, t, aligned.as_ref(), expect.as_mut(), Par::Seq).unwrap();
                assert_eq!(&ox[off..], expect.x());
                assert_eq!(&oy[off..], expect.y());
                assert_eq!(&oz[off..], expect.z());
            }
        });
    }
}
