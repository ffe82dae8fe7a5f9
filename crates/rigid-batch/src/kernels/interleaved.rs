//! Interleaved (array-of-structures) buffers: the copies between them and the SoA containers,
//! and transforms that work on them directly, with no structure-of-arrays copy at all.
//!
//! A buffer `buf: &[Real]` holds records of `stride` values; the `K` values used of record `i`
//! are `buf[offset + i·stride ..][..K]`, in the component order of `CONVENTIONS.md` (points
//! `x, y, z`). So `x y z intensity` records are `stride = 4, offset = 0`, and a packed `[x, y, z]`
//! array is `stride = 3`. The buffer holds `len.div_ceil(stride)` records; the last one may stop
//! right after its last used value (a view that ends at the last `z`), but not inside the used
//! values. Every other layout is refused with a [`LengthMismatch`], never a panic:
//! - `slice: "stride"` when a record cannot hold the values used (`stride < offset + K`, a zero
//!   stride included; `expected` is `offset + K`);
//! - `slice: "buf"` when the last record is cut inside its used values, or, where the element
//!   count is given (writing a container out, an out-of-place transform), when the buffer holds
//!   a different number of records (`expected` is the length `n` whole records take).
//!
//! The transforms apply one broadcast pose or rotation (the core value, valid by its type) to the
//! `x, y, z` of every record, `s_W = R s_B + p` world-from-body as in [`Se3::act`], and leave the
//! other values of each record as they are. The rotation is turned into a matrix once per call;
//! the loop runs at every SIMD level through the crate's dispatch, the common strides (3, 4, 6,
//! 8, at any offset) with constant indices, so LLVM vectorises their de-interleaving. Serial and parallel calls give bit-identical results: a
//! record is computed by the same operations wherever the chunk cuts fall.
//!
//! The element-wise kernels over packed records (`quat_exp`, `quat_log`, `quat_from_mats`,
//! `quat_to_mats`, `quat_compose`, `quat_act`, `se3_act`: the layout of a C-ordered `(N, k)`
//! array) run the SoA kernels over L1-sized blocks; see [`ROWS`].

#[path = "interleaved/rows.rs"]
mod rows;
pub use rows::*;

use super::core_width::{Se3, UnitQuat};
use super::{GlamQuat, Real, Vec3, rodrigues};
use crate::error::LengthMismatch;
use crate::exec::{Body, Par, Split, execute};
use crate::simd::Madd;
use core::mem::MaybeUninit;

/// The number of records of a buffer of `len` values (see the module docs), or the error that
/// names what is off.
pub(crate) fn record_count(
    len: usize,
    stride: usize,
    offset: usize,
    k: usize,
) -> Result<usize, LengthMismatch> {
    let used = offset.saturating_add(k);
    if stride < used {
        return Err(LengthMismatch {
            slice: "stride",
            len: stride,
            expected: used,
        });
    }
    let rem = len % stride;
    if rem != 0 && rem < used {
        return Err(LengthMismatch {
            slice: "buf",
            len,
            expected: (len - rem).saturating_add(used),
        });
    }
    Ok(len.div_ceil(stride))
}

/// [`record_count`], required to be `n`.
pub(crate) fn check_records(
    len: usize,
    stride: usize,
    offset: usize,
    k: usize,
    n: usize,
) -> Result<(), LengthMismatch> {
    if record_count(len, stride, offset, k)? == n {
        Ok(())
    } else {
        Err(LengthMismatch {
            slice: "buf",
            len,
            expected: n.saturating_mul(stride),
        })
    }
}

/// Calls `$f::<S>($args)` with the stride as a constant for the common strides, or `$dynamic`.
macro_rules! by_stride {
    ($stride:expr, $f:ident ($($a:expr),*), $dynamic:expr) => {
        match $stride {
            1 => $f::<1, K>($($a),*),
            2 => $f::<2, K>($($a),*),
            3 => $f::<3, K>($($a),*),
            4 => $f::<4, K>($($a),*),
            5 => $f::<5, K>($($a),*),
            6 => $f::<6, K>($($a),*),
            7 => $f::<7, K>($($a),*),
            8 => $f::<8, K>($($a),*),
            9 => $f::<9, K>($($a),*),
            12 => $f::<12, K>($($a),*),
            16 => $f::<16, K>($($a),*),
            _ => $dynamic,
        }
    };
}

/// Copies value `offset + k` of each record of `buf` into `cols[k]` (every column of length
/// `n`, every element written). `buf` holds `n` records of `stride` values as [`record_count`]
/// checked (the last possibly cut after its last used value).
pub(crate) fn gather<const K: usize>(
    buf: &[Real],
    stride: usize,
    offset: usize,
    cols: [&mut [MaybeUninit<Real>]; K],
) {
    let n = cols.first().map_or(0, |c| c.len());
    // Record i of the shifted buffer starts at i · stride with the used values first.
    let b = &buf[offset.min(buf.len())..];
    let full = (b.len() / stride.max(1)).min(n);
    let mut cols = cols;
    by_stride!(
        stride,
        gather_s(b, &mut cols, full),
        for i in 0..full {
            let r = &b[i * stride..i * stride + K];
            for k in 0..K {
                cols[k][i].write(r[k]);
            }
        }
    );
    // The last record when it stops short of a whole stride.
    for i in full..n {
        for k in 0..K {
            cols[k][i].write(b[i * stride + k]);
        }
    }
}

#[inline(always)]
fn gather_s<const S: usize, const K: usize>(
    b: &[Real],
    cols: &mut [&mut [MaybeUninit<Real>]; K],
    full: usize,
) {
    // Never taken (record_count requires stride ≥ K); keeps r[k] provably in bounds. A panic,
    // not a return: the callers take every element as written afterwards.
    assert!(S >= K, "stride {S} below the record size {K}");
    let (recs, _) = b[..full * S].as_chunks::<S>();
    let recs = &recs[..full];
    let c = cols.each_mut().map(|c| &mut c[..full]);
    for i in 0..full {
        let r = &recs[i];
        for k in 0..K {
            c[k][i].write(r[k]);
        }
    }
}

/// Writes `cols[k][i]` to value `offset + k` of record `i` of `buf` (the reverse of
/// [`gather`], with the same preconditions; the other values of each record are left as they
/// are).
pub(crate) fn scatter<const K: usize>(
    cols: [&[Real]; K],
    buf: &mut [Real],
    stride: usize,
    offset: usize,
) {
    let n = cols.first().map_or(0, |c| c.len());
    let at = offset.min(buf.len());
    let b = &mut buf[at..];
    let full = (b.len() / stride.max(1)).min(n);
    by_stride!(
        stride,
        scatter_s(&cols, b, full),
        for i in 0..full {
            let r = &mut b[i * stride..i * stride + K];
            for k in 0..K {
                r[k] = cols[k][i];
            }
        }
    );
    for i in full..n {
        for k in 0..K {
            b[i * stride + k] = cols[k][i];
        }
    }
}

#[inline(always)]
fn scatter_s<const S: usize, const K: usize>(cols: &[&[Real]; K], b: &mut [Real], full: usize) {
    // Never taken (record_count requires stride ≥ K); keeps r[k] provably in bounds.
    if S < K {
        return;
    }
    let (recs, _) = b[..full * S].as_chunks_mut::<S>();
    let recs = &mut recs[..full];
    let c = cols.map(|c| &c[..full]);
    for i in 0..full {
        let r = &mut recs[i];
        for k in 0..K {
            r[k] = c[k][i];
        }
    }
}

// --- transforms -------------------------------------------------------------------------------

/// A rigid map as `[r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz]`.
type Affine = [Real; 12];

/// The affine map of (rotation, translation); the unit quaternion is taken as it is, as
/// [`Se3::act`] takes it.
fn affine(rot: UnitQuat, t: Vec3) -> Affine {
    let [w, x, y, z] = rot.to_wxyz();
    let r = rodrigues::quat_to_matrix(GlamQuat::from_xyzw(x, y, z, w));
    let r = r.transpose().to_cols_array(); // row-major
    [
        r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8], t.x, t.y, t.z,
    ]
}

/// `R s + t` for one point.
#[inline(always)]
fn affine_lane<M: Madd>(m: &Affine, x: Real, y: Real, z: Real) -> [Real; 3] {
    [
        M::madd(m[0], x, M::madd(m[1], y, M::madd(m[2], z, m[9]))),
        M::madd(m[3], x, M::madd(m[4], y, M::madd(m[5], z, m[10]))),
        M::madd(m[6], x, M::madd(m[7], y, M::madd(m[8], z, m[11]))),
    ]
}

/// A run of whole records of one buffer (the last possibly cut after its point), cut at record
/// boundaries for the parallel split.
struct Records<'a> {
    buf: &'a mut [Real],
    stride: usize,
    offset: usize,
    n: usize,
}

impl Split for Records<'_> {
    #[inline]
    fn len(&self) -> usize {
        self.n
    }
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let at = (mid * self.stride).min(self.buf.len());
        let (a, b) = self.buf.split_at_mut(at);
        let (stride, offset) = (self.stride, self.offset);
        (
            Records {
                buf: a,
                stride,
                offset,
                n: mid,
            },
            Records {
                buf: b,
                stride,
                offset,
                n: self.n - mid,
            },
        )
    }
}

/// The read-only side of an out-of-place transform.
#[derive(Clone, Copy)]
struct SrcRecords<'a> {
    buf: &'a [Real],
    stride: usize,
    offset: usize,
    n: usize,
}

impl Split for SrcRecords<'_> {
    #[inline]
    fn len(&self) -> usize {
        self.n
    }
    #[inline]
    fn split_at(self, mid: usize) -> (Self, Self) {
        let at = (mid * self.stride).min(self.buf.len());
        let (a, b) = self.buf.split_at(at);
        (
            SrcRecords {
                buf: a,
                n: mid,
                ..self
            },
            SrcRecords {
                buf: b,
                n: self.n - mid,
                ..self
            },
        )
    }
}

/// The in-place transform of the first `full` records of a constant stride `S`, the point
/// first in each.
#[inline(always)]
fn in_place_s<M: Madd, const S: usize>(m: &Affine, b: &mut [Real], full: usize) {
    const { assert!(S >= 3) };
    let (recs, _) = b[..full * S].as_chunks_mut::<S>();
    for r in recs.iter_mut() {
        [r[0], r[1], r[2]] = affine_lane::<M>(m, r[0], r[1], r[2]);
    }
}

#[derive(Clone, Copy)]
struct InPlace {
    m: Affine,
}

impl<'a> Body<(Records<'a>,)> for InPlace {
    #[inline(always)]
    fn run<M: Madd>(self, (r,): (Records<'a>,)) {
        let m = &self.m;
        let (s, n) = (r.stride, r.n);
        // Record i of the shifted buffer starts at i · s with the point first.
        let at = r.offset.min(r.buf.len());
        let b = &mut r.buf[at..];
        let full = (b.len() / s).min(n);
        match s {
            3 => in_place_s::<M, 3>(m, b, full),
            4 => in_place_s::<M, 4>(m, b, full),
            6 => in_place_s::<M, 6>(m, b, full),
            8 => in_place_s::<M, 8>(m, b, full),
            _ => {
                for i in 0..full {
                    let p = &mut b[i * s..i * s + 3];
                    [p[0], p[1], p[2]] = affine_lane::<M>(m, p[0], p[1], p[2]);
                }
            }
        }
        for i in full..n {
            let p = &mut b[i * s..i * s + 3];
            [p[0], p[1], p[2]] = affine_lane::<M>(m, p[0], p[1], p[2]);
        }
    }
}

#[derive(Clone, Copy)]
struct OutOfPlace {
    m: Affine,
}

/// The out-of-place transform of the first `full` records of constant strides `S` (source)
/// and `T` (output), the point first in each.
#[inline(always)]
fn out_s<M: Madd, const S: usize, const T: usize>(
    m: &Affine,
    a: &[Real],
    b: &mut [Real],
    full: usize,
) {
    const { assert!(S >= 3 && T >= 3) };
    let (a, _) = a[..full * S].as_chunks::<S>();
    let (b, _) = b[..full * T].as_chunks_mut::<T>();
    let a = &a[..full];
    let b = &mut b[..full];
    for i in 0..full {
        let r = &a[i];
        [b[i][0], b[i][1], b[i][2]] = affine_lane::<M>(m, r[0], r[1], r[2]);
    }
}

impl<'a, 'b> Body<(SrcRecords<'a>, Records<'b>)> for OutOfPlace {
    #[inline(always)]
    fn run<M: Madd>(self, (s, d): (SrcRecords<'a>, Records<'b>)) {
        let m = &self.m;
        let n = s.n;
        let (ss, ds) = (s.stride, d.stride);
        let a = &s.buf[s.offset.min(s.buf.len())..];
        let at = d.offset.min(d.buf.len());
        let b = &mut d.buf[at..];
        let full = (a.len() / ss).min(b.len() / ds).min(n);
        match (ss, ds) {
            (3, 3) => out_s::<M, 3, 3>(m, a, b, full),
            (4, 4) => out_s::<M, 4, 4>(m, a, b, full),
            (4, 3) => out_s::<M, 4, 3>(m, a, b, full),
            (3, 4) => out_s::<M, 3, 4>(m, a, b, full),
            (8, 8) => out_s::<M, 8, 8>(m, a, b, full),
            (8, 3) => out_s::<M, 8, 3>(m, a, b, full),
            _ => {
                for i in 0..full {
                    let p = affine_lane::<M>(m, a[i * ss], a[i * ss + 1], a[i * ss + 2]);
                    b[i * ds..i * ds + 3].copy_from_slice(&p);
                }
            }
        }
        for i in full..n {
            let p = affine_lane::<M>(m, a[i * ss], a[i * ss + 1], a[i * ss + 2]);
            b[i * ds..i * ds + 3].copy_from_slice(&p);
        }
    }
}

fn in_place(
    m: Affine,
    buf: &mut [Real],
    stride: usize,
    offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    let n = record_count(buf.len(), stride, offset, 3)?;
    execute(
        par,
        InPlace { m },
        (Records {
            buf,
            stride,
            offset,
            n,
        },),
    );
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn out_of_place(
    m: Affine,
    src: &[Real],
    src_stride: usize,
    src_offset: usize,
    out: &mut [Real],
    out_stride: usize,
    out_offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    let n = record_count(src.len(), src_stride, src_offset, 3)?;
    match record_count(out.len(), out_stride, out_offset, 3) {
        Ok(m) if m == n => {}
        Ok(_) => {
            return Err(LengthMismatch {
                slice: "out",
                len: out.len(),
                expected: n.saturating_mul(out_stride),
            });
        }
        Err(e) => {
            let slice = if e.slice == "stride" {
                "out_stride"
            } else {
                "out"
            };
            return Err(LengthMismatch { slice, ..e });
        }
    }
    let s = SrcRecords {
        buf: src,
        stride: src_stride,
        offset: src_offset,
        n,
    };
    let d = Records {
        buf: out,
        stride: out_stride,
        offset: out_offset,
        n,
    };
    execute(par, OutOfPlace { m }, (s, d));
    Ok(())
}

/// Transforms the point `x, y, z` of every record of `buf` in place by one pose
/// (world-from-body): `s_W = R s_B + p`, as [`Se3::act`]. The other values of each record are
/// left as they are.
///
/// # Errors
/// [`LengthMismatch`] (`stride` or `buf`) when the layout does not fit the buffer (see the
/// module docs); nothing is written then.
#[inline]
pub fn se3_act_one_interleaved_in_place(
    pose: Se3,
    buf: &mut [Real],
    stride: usize,
    offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    in_place(
        affine(pose.rotation(), pose.translation()),
        buf,
        stride,
        offset,
        par,
    )
}

/// [`se3_act_one_interleaved_in_place`] out of place: the point of record `i` of `src` (layout `src_stride`,
/// `src_offset`), transformed, is written to record `i` of `out` (layout `out_stride`,
/// `out_offset`); the other values of `out` are left as they are.
///
/// # Errors
/// [`LengthMismatch`] (`stride` or `buf` for `src`; `out_stride` or `out` for `out`) when a
/// layout does not fit its buffer or `out` holds a different number of records than `src`;
/// nothing is written then.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn se3_act_one_interleaved(
    pose: Se3,
    src: &[Real],
    src_stride: usize,
    src_offset: usize,
    out: &mut [Real],
    out_stride: usize,
    out_offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    let m = affine(pose.rotation(), pose.translation());
    out_of_place(
        m, src, src_stride, src_offset, out, out_stride, out_offset, par,
    )
}

/// Rotates the vector `x, y, z` of every record of `buf` in place by one rotation: `R(q) v`, as
/// [`UnitQuat::act`]. The other values of each record are left as they are.
///
/// # Errors
/// As [`se3_act_one_interleaved_in_place`].
#[inline]
pub fn quat_act_one_interleaved_in_place(
    rotation: UnitQuat,
    buf: &mut [Real],
    stride: usize,
    offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    in_place(affine(rotation, Vec3::ZERO), buf, stride, offset, par)
}

/// [`quat_act_one_interleaved_in_place`] out of place, with the layouts of [`se3_act_one_interleaved`].
///
/// # Errors
/// As [`se3_act_one_interleaved`].
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn quat_act_one_interleaved(
    rotation: UnitQuat,
    src: &[Real],
    src_stride: usize,
    src_offset: usize,
    out: &mut [Real],
    out_stride: usize,
    out_offset: usize,
    par: Par,
) -> Result<(), LengthMismatch> {
    let m = affine(rotation, Vec3::ZERO);
    out_of_place(
        m, src, src_stride, src_offset, out, out_stride, out_offset, par,
    )
}

#[cfg(test)]
#[allow(clippy::needless_range_loop, clippy::unnecessary_cast)] // shared by both widths
mod tests {
    use super::*;
    use crate::testutil::{LENGTHS, each_level};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 1e-5 } else { 1e-13 };

    fn rand_rot(rng: &mut StdRng) -> UnitQuat {
        let q = GlamQuat::from_xyzw(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(0.1..1.0),
        )
        .normalize();
        UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z)
    }

    fn close(a: [Real; 3], b: Vec3, what: &str, i: usize) {
        let a = Vec3::from_array(a);
        assert!(
            (a - b).length() <= TOL * (1.0 + b.length()),
            "{what} {i}: {a:?} vs {b:?}"
        );
    }

    /// The layouts tested: (stride, offset); the constant-stride paths and the general one.
    const LAYOUTS: [(usize, usize); 7] = [(3, 0), (4, 0), (4, 1), (8, 0), (8, 5), (5, 2), (7, 0)];

    /// A buffer of `n` records; with `cut`, the last record stops after its point.
    fn buffer(n: usize, stride: usize, offset: usize, cut: bool, rng: &mut StdRng) -> Vec<Real> {
        let mut len = n * stride;
        if cut && n > 0 {
            len -= stride - offset - 3;
        }
        (0..len).map(|_| rng.random_range(-50.0..50.0)).collect()
    }

    fn point(buf: &[Real], stride: usize, offset: usize, i: usize) -> [Real; 3] {
        let b = i * stride + offset;
        [buf[b], buf[b + 1], buf[b + 2]]
    }

    fn bits(v: &[Real]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits() as u64).collect()
    }

    fn check(n: usize, rng: &mut StdRng) {
        let rot = rand_rot(rng);
        let t = Vec3::new(3.0, -4.0, 5.0);
        let pose = Se3::new(t, rot);
        for (stride, offset) in LAYOUTS {
            for cut in [false, true] {
                let src = buffer(n, stride, offset, cut, rng);
                let run = |f: &dyn Fn(&mut [Real], Par)| {
                    let mut s = src.clone();
                    let mut p = src.clone();
                    f(&mut s, Par::Seq);
                    f(&mut p, Par::Rayon(0));
                    assert_eq!(
                        bits(&s),
                        bits(&p),
                        "serial == parallel ({stride}, {offset})"
                    );
                    s
                };
                let a = run(&|b, par| {
                    se3_act_one_interleaved_in_place(pose, b, stride, offset, par).unwrap()
                });
                let r = run(&|b, par| {
                    quat_act_one_interleaved_in_place(rot, b, stride, offset, par).unwrap()
                });
                for i in 0..src.len() {
                    let k = i % stride;
                    if k < offset || k >= offset + 3 {
                        assert_eq!(a[i].to_bits(), src[i].to_bits(), "other values untouched");
                        assert_eq!(r[i].to_bits(), src[i].to_bits(), "other values untouched");
                    }
                }
                for i in 0..n {
                    let v = Vec3::from_array(point(&src, stride, offset, i));
                    close(point(&a, stride, offset, i), pose.act(v), "act", i);
                    close(point(&r, stride, offset, i), rot.act(v), "rotate", i);
                }
                // Out of place, into packed points and into the same layout: the same bits.
                for (os, oo) in [(3, 0), (stride, offset), (4, 1)] {
                    let mut o = vec![7.0 as Real; n * os];
                    let mut q = o.clone();
                    se3_act_one_interleaved(pose, &src, stride, offset, &mut o, os, oo, Par::Seq)
                        .unwrap();
                    se3_act_one_interleaved(
                        pose,
                        &src,
                        stride,
                        offset,
                        &mut q,
                        os,
                        oo,
                        Par::Rayon(0),
                    )
                    .unwrap();
                    assert_eq!(bits(&o), bits(&q), "serial == parallel, out of place");
                    let mut ro = vec![7.0 as Real; n * os];
                    quat_act_one_interleaved(rot, &src, stride, offset, &mut ro, os, oo, Par::Seq)
                        .unwrap();
                    for i in 0..n {
                        let p = bits(&point(&o, os, oo, i));
                        assert_eq!(p, bits(&point(&a, stride, offset, i)), "out == in place");
                        let p = bits(&point(&ro, os, oo, i));
                        assert_eq!(p, bits(&point(&r, stride, offset, i)), "out == in place");
                    }
                    for i in 0..o.len() {
                        let k = i % os;
                        if k < oo || k >= oo + 3 {
                            assert_eq!(o[i], 7.0, "other values of out untouched");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn interleaved_transforms_match_the_core_at_every_level() {
        let mut rng = StdRng::seed_from_u64(11);
        each_level(|_| {
            for &n in LENGTHS {
                check(n, &mut rng);
            }
        });
    }

    #[test]
    fn bad_layouts_are_errors_and_write_nothing() {
        let pose = Se3::new(
            Vec3::new(1.0, 2.0, 3.0),
            UnitQuat::from_wxyz_unchecked(1.0, 0.0, 0.0, 0.0),
        );
        let mut buf = vec![1.0 as Real; 10];
        let e = se3_act_one_interleaved_in_place(pose, &mut buf, 2, 0, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `stride` has 2 elements, expected 3");
        let e = se3_act_one_interleaved_in_place(pose, &mut buf, 0, 0, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `stride` has 0 elements, expected 3");
        let e = se3_act_one_interleaved_in_place(pose, &mut buf, 4, 2, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `stride` has 4 elements, expected 5");
        let e =
            se3_act_one_interleaved_in_place(pose, &mut buf, 4, usize::MAX, Par::Seq).unwrap_err();
        assert_eq!(e.slice, "stride");
        // 10 values of stride 4: the third record is cut inside its point (2 of 3 values).
        let e = se3_act_one_interleaved_in_place(pose, &mut buf, 4, 0, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `buf` has 10 elements, expected 11");
        let e = quat_act_one_interleaved_in_place(pose.rotation(), &mut buf, 4, 0, Par::Seq)
            .unwrap_err();
        assert_eq!(e.slice, "buf");
        assert!(buf.iter().all(|v| *v == 1.0), "nothing written");
        // 11 values: the last record stops after its point, which is allowed.
        let mut ok = vec![1.0 as Real; 11];
        se3_act_one_interleaved_in_place(pose, &mut ok, 4, 0, Par::Seq).unwrap();
        assert_eq!(&ok[8..11], &[2.0, 3.0, 4.0]);
        assert_eq!(ok[7], 1.0);
        // Out of place: a different record count, a bad output stride.
        let src = vec![1.0 as Real; 12];
        let mut out = vec![0.0 as Real; 8];
        let e = se3_act_one_interleaved(pose, &src, 4, 0, &mut out, 4, 0, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `out` has 8 elements, expected 12");
        let e = se3_act_one_interleaved(pose, &src, 4, 0, &mut out, 2, 0, Par::Seq).unwrap_err();
        assert_eq!(
            e.to_string(),
            "slice `out_stride` has 2 elements, expected 3"
        );
        let mut cut = vec![0.0 as Real; 9];
        let e = se3_act_one_interleaved(pose, &src, 4, 0, &mut cut, 4, 0, Par::Seq).unwrap_err();
        assert_eq!(e.to_string(), "slice `out` has 9 elements, expected 11");
        let e = se3_act_one_interleaved(pose, &src, 3, 1, &mut cut, 3, 0, Par::Seq).unwrap_err();
        assert_eq!(e.slice, "stride");
        assert!(out.iter().chain(&cut).all(|v| *v == 0.0), "nothing written");
        se3_act_one_interleaved(pose, &src, 4, 0, &mut cut, 3, 0, Par::Seq).unwrap();
        assert_eq!(cut, vec![2.0, 3.0, 4.0, 2.0, 3.0, 4.0, 2.0, 3.0, 4.0]);
        // Empty buffers are zero records.
        se3_act_one_interleaved_in_place(pose, &mut [], 4, 0, Par::Seq).unwrap();
    }
}
