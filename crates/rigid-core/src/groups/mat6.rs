//! A small dense 6×6 matrix ([`Mat6`]) for the Jacobians and adjoints of SE(3), and the
//! 6-vectors they act on (plain `[Real; 6]`).
//!
//! Storage is ROW-MAJOR, `m.0[i][j]` is the entry in row `i`, column `j` (unlike glam's
//! column-major `Mat3`). Blocks are 3×3 glam matrices: `[[A, B], [C, D]]` with `A = block(0, 0)`
//! acting on the first three components (the linear part `v` of a twist) and `D = block(1, 1)` on
//! the last three (the angular part `ω`).

use core::ops::{Add, Mul, Neg, Sub};

use super::{Mat3, Real, Vec3};

/// A 6-vector, in the component order of whatever it describes (for twists: `vx, vy, vz, wx,
/// wy, wz`).
pub type Vec6 = [Real; 6];

/// A dense 6×6 matrix, row-major: `self.0[i][j]` is row `i`, column `j`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Mat6(pub [[Real; 6]; 6]);

impl Default for Mat6 {
    /// The zero matrix.
    #[inline]
    fn default() -> Self {
        Self::ZERO
    }
}

impl Mat6 {
    /// The zero matrix.
    pub const ZERO: Self = Self([[0.0; 6]; 6]);

    /// The identity matrix.
    pub const IDENTITY: Self = Self([
        [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
    ]);

    /// The matrix with the given rows.
    #[inline]
    #[must_use]
    pub const fn from_rows(rows: [[Real; 6]; 6]) -> Self {
        Self(rows)
    }

    /// The diagonal matrix with diagonal `d`.
    #[inline]
    #[must_use]
    pub fn from_diagonal(d: Vec6) -> Self {
        let mut m = Self::ZERO;
        for (i, di) in d.iter().enumerate() {
            m.0[i][i] = *di;
        }
        m
    }

    /// The block matrix `[[a, b], [c, d]]` of four 3×3 (glam, column-major) blocks: `a` is rows
    /// 0–2 × columns 0–2, `b` rows 0–2 × columns 3–5, `c` rows 3–5 × columns 0–2, `d` the rest.
    #[inline]
    #[must_use]
    pub fn from_blocks(a: Mat3, b: Mat3, c: Mat3, d: Mat3) -> Self {
        let mut m = Self::ZERO;
        m.set_block(0, 0, a);
        m.set_block(0, 1, b);
        m.set_block(1, 0, c);
        m.set_block(1, 1, d);
        m
    }

    /// The 3×3 block in block-row `i` and block-column `j` (each 0 or 1) as a glam `Mat3`.
    ///
    /// # Panics
    /// If `i > 1` or `j > 1`.
    #[inline]
    #[must_use]
    pub fn block(self, i: usize, j: usize) -> Mat3 {
        assert!(i < 2 && j < 2, "Mat6::block: block indices must be 0 or 1");
        let (r, c) = (3 * i, 3 * j);
        let col =
            |k: usize| Vec3::new(self.0[r][c + k], self.0[r + 1][c + k], self.0[r + 2][c + k]);
        Mat3::from_cols(col(0), col(1), col(2))
    }

    /// Overwrites the 3×3 block in block-row `i` and block-column `j` (each 0 or 1).
    ///
    /// # Panics
    /// If `i > 1` or `j > 1`.
    #[inline]
    pub fn set_block(&mut self, i: usize, j: usize, b: Mat3) {
        assert!(
            i < 2 && j < 2,
            "Mat6::set_block: block indices must be 0 or 1"
        );
        let (r, c) = (3 * i, 3 * j);
        for k in 0..3 {
            let col = b.col(k);
            self.0[r][c + k] = col.x;
            self.0[r + 1][c + k] = col.y;
            self.0[r + 2][c + k] = col.z;
        }
    }

    /// Row `i` (0–5).
    #[inline]
    #[must_use]
    pub fn row(self, i: usize) -> Vec6 {
        self.0[i]
    }

    /// Column `j` (0–5).
    #[inline]
    #[must_use]
    pub fn col(self, j: usize) -> Vec6 {
        core::array::from_fn(|i| self.0[i][j])
    }

    /// The transpose.
    #[inline]
    #[must_use]
    pub fn transpose(self) -> Self {
        Self(core::array::from_fn(|i| {
            core::array::from_fn(|j| self.0[j][i])
        }))
    }

    /// The trace (sum of the diagonal).
    #[inline]
    #[must_use]
    pub fn trace(self) -> Real {
        (0..6).map(|i| self.0[i][i]).sum()
    }

    /// The largest absolute entry-wise difference `max |a_ij − b_ij|` (NaN if any entry is NaN).
    #[inline]
    #[must_use]
    pub fn max_abs_diff(self, other: Self) -> Real {
        let mut m: Real = 0.0;
        for i in 0..6 {
            for j in 0..6 {
                let d = (self.0[i][j] - other.0[i][j]).abs();
                if d.is_nan() {
                    return Real::NAN;
                }
                m = m.max(d);
            }
        }
        m
    }

    /// The largest absolute entry `max |a_ij|`.
    #[inline]
    #[must_use]
    pub fn max_abs(self) -> Real {
        self.max_abs_diff(Self::ZERO)
    }

    /// `true` when every entry is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|r| r.iter().all(|x| x.is_finite()))
    }

    /// The inverse by Gauss-Jordan elimination with partial pivoting, or `None` when the matrix is
    /// singular to working precision (a pivot `|p| ≤ 6 ε max|a_ij|`) or has non-finite entries.
    #[inline]
    #[must_use]
    pub fn inverse(self) -> Option<Self> {
        if !self.is_finite() {
            return None;
        }
        let scale = self.max_abs();
        if scale == 0.0 {
            return None;
        }
        let tiny = 6.0 * Real::EPSILON * scale;
        let mut a = self.0;
        let mut inv = Self::IDENTITY.0;
        for k in 0..6 {
            // Partial pivoting: the largest |a_ik| for i ≥ k.
            let mut p = k;
            for i in (k + 1)..6 {
                if a[i][k].abs() > a[p][k].abs() {
                    p = i;
                }
            }
            if a[p][k].abs() <= tiny {
                return None;
            }
            a.swap(k, p);
            inv.swap(k, p);
            let d = 1.0 / a[k][k];
            for j in 0..6 {
                a[k][j] *= d;
                inv[k][j] *= d;
            }
            for i in 0..6 {
                if i == k {
                    continue;
                }
                let f = a[i][k];
                if f == 0.0 {
                    continue;
                }
                for j in 0..6 {
                    a[i][j] -= f * a[k][j];
                    inv[i][j] -= f * inv[k][j];
                }
            }
        }
        let out = Self(inv);
        out.is_finite().then_some(out)
    }
}

impl Mul for Mat6 {
    type Output = Self;
    /// The matrix product.
    #[inline]
    fn mul(self, rhs: Self) -> Self {
        Self(core::array::from_fn(|i| {
            core::array::from_fn(|j| (0..6).map(|k| self.0[i][k] * rhs.0[k][j]).sum())
        }))
    }
}

impl Mul<Vec6> for Mat6 {
    type Output = Vec6;
    /// The matrix-vector product.
    #[inline]
    fn mul(self, x: Vec6) -> Vec6 {
        core::array::from_fn(|i| (0..6).map(|k| self.0[i][k] * x[k]).sum())
    }
}

impl Mul<Real> for Mat6 {
    type Output = Self;
    /// Every entry times `s`.
    #[inline]
    fn mul(self, s: Real) -> Self {
        Self(self.0.map(|r| r.map(|x| x * s)))
    }
}

impl Mul<Mat6> for Real {
    type Output = Mat6;
    /// Every entry times `self`.
    #[inline]
    fn mul(self, m: Mat6) -> Mat6 {
        m * self
    }
}

impl Add for Mat6 {
    type Output = Self;
    /// Entry-wise sum.
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self(core::array::from_fn(|i| {
            core::array::from_fn(|j| self.0[i][j] + rhs.0[i][j])
        }))
    }
}

impl Sub for Mat6 {
    type Output = Self;
    /// Entry-wise difference.
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self(core::array::from_fn(|i| {
            core::array::from_fn(|j| self.0[i][j] - rhs.0[i][j])
        }))
    }
}

impl Neg for Mat6 {
    type Output = Self;
    /// Entry-wise negation.
    #[inline]
    fn neg(self) -> Self {
        Self(self.0.map(|r| r.map(|x| -x)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng, rngs::StdRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-5 } else { 1e-12 };

    fn random(rng: &mut StdRng) -> Mat6 {
        Mat6(core::array::from_fn(|_| {
            core::array::from_fn(|_| rng.random_range(-1.0..1.0))
        }))
    }

    #[test]
    fn blocks_round_trip_and_layout() {
        let a = Mat3::from_cols(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(4.0, 5.0, 6.0),
            Vec3::new(7.0, 8.0, 9.0),
        );
        let b = a * 10.0;
        let c = a * 100.0;
        let d = a * 1000.0;
        let m = Mat6::from_blocks(a, b, c, d);
        assert_eq!(m.block(0, 0), a);
        assert_eq!(m.block(0, 1), b);
        assert_eq!(m.block(1, 0), c);
        assert_eq!(m.block(1, 1), d);
        // Row-major: row 0 of A is (1, 4, 7) (glam columns are (1,2,3), ...).
        assert_eq!(m.0[0][..3], [1.0, 4.0, 7.0]);
        assert_eq!(m.0[1][3], 20.0);
        assert_eq!(m.0[5][0], 300.0);
        assert_eq!(m.transpose().block(0, 1), c.transpose());
        assert_eq!(m.col(3), m.transpose().row(3));
    }

    #[test]
    fn block_products_agree_with_glam() {
        let mut rng = StdRng::seed_from_u64(6);
        let m = random(&mut rng);
        let n = random(&mut rng);
        let p = m * n;
        for i in 0..2 {
            for j in 0..2 {
                let expect = m.block(i, 0) * n.block(0, j) + m.block(i, 1) * n.block(1, j);
                let got = p.block(i, j);
                assert!(
                    (got - expect)
                        .abs()
                        .to_cols_array()
                        .iter()
                        .all(|d| *d < TOL)
                );
            }
        }
        let x: Vec6 = [1.0, -2.0, 0.5, 3.0, 0.25, -1.0];
        let y = m * x;
        let top =
            m.block(0, 0) * Vec3::new(1.0, -2.0, 0.5) + m.block(0, 1) * Vec3::new(3.0, 0.25, -1.0);
        assert!((Vec3::new(y[0], y[1], y[2]) - top).abs().max_element() < TOL);
    }

    #[test]
    fn arithmetic() {
        let mut rng = StdRng::seed_from_u64(7);
        let m = random(&mut rng);
        let n = random(&mut rng);
        assert!(((m + n) - n).max_abs_diff(m) < TOL);
        assert_eq!((m * 2.0).0[3][4], 2.0 * m.0[3][4]);
        assert_eq!(2.0 * m, m * 2.0);
        assert_eq!(-m + m, Mat6::ZERO);
        assert_eq!(Mat6::IDENTITY * m, m);
        assert_eq!(Mat6::IDENTITY.trace(), 6.0);
        assert_eq!(Mat6::from_diagonal([1.0; 6]), Mat6::IDENTITY);
        assert_eq!(Mat6::default(), Mat6::ZERO);
    }

    #[test]
    fn inverse_of_random_and_permuted_matrices() {
        let mut rng = StdRng::seed_from_u64(8);
        for _ in 0..50 {
            let m = random(&mut rng) + Mat6::IDENTITY * 3.0;
            let inv = m.inverse().expect("well-conditioned");
            assert!((m * inv).max_abs_diff(Mat6::IDENTITY) < TOL);
            assert!((inv * m).max_abs_diff(Mat6::IDENTITY) < TOL);
        }
        // A permutation matrix has zeros on the diagonal: needs pivoting.
        let mut p = Mat6::ZERO;
        for i in 0..6 {
            p.0[i][(i + 1) % 6] = 1.0;
        }
        assert_eq!(p.inverse().unwrap(), p.transpose());
    }

    #[test]
    fn inverse_of_singular_matrices_is_none() {
        assert!(Mat6::ZERO.inverse().is_none());
        let mut m = Mat6::IDENTITY;
        m.0[4] = m.0[2];
        assert!(m.inverse().is_none());
        let mut n = Mat6::IDENTITY;
        n.0[0][0] = Real::NAN;
        assert!(n.inverse().is_none());
        n.0[0][0] = Real::INFINITY;
        assert!(n.inverse().is_none());
    }
}
