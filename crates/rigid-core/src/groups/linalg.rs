//! Small dense solvers for the core: symmetric eigen-decompositions of 3×3 and 4×4 matrices
//! (cyclic Jacobi), the 3×3 SVD (one-sided Jacobi) and the nearest rotation in the Frobenius
//! norm.
//!
//! All of them run a bounded number of sweeps ([`MAX_SWEEPS`]) and never panic; non-finite input
//! gives non-finite output. Eigenvalues and singular values are sorted in descending order.
//! Convergence is "to rounding": a Jacobi rotation is skipped once the pair it would rotate is
//! already orthogonal (or diagonal) relative to the machine epsilon, which gives residuals of a
//! few ε‖A‖.

use super::{Mat3, Real, Vec3};

/// The most sweeps any Jacobi iteration of this module runs (3×3 and 4×4 converge in 4–8).
pub const MAX_SWEEPS: usize = 40;

/// Cyclic Jacobi on a symmetric N×N matrix stored as rows. Returns unsorted eigenvalues and
/// the eigenvector matrix (columns).
// Index loops read like the matrix algebra they implement.
#[allow(clippy::needless_range_loop)]
#[inline]
fn jacobi_sym<const N: usize>(mut a: [[Real; N]; N]) -> ([Real; N], [[Real; N]; N]) {
    let mut v = [[0.0; N]; N];
    for (i, row) in v.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    // Symmetrise (use the mean of the two triangles).
    for i in 0..N {
        for j in (i + 1)..N {
            let m = 0.5 * (a[i][j] + a[j][i]);
            a[i][j] = m;
            a[j][i] = m;
        }
    }
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..N {
            for q in (p + 1)..N {
                let apq = a[p][q];
                let app = a[p][p];
                let aqq = a[q][q];
                // Skip pairs that are diagonal to rounding (relative criterion, plus an absolute
                // floor for the zero and subnormal cases).
                if apq == 0.0
                    || apq.abs() <= Real::EPSILON * 0.5 * (app * aqq).abs().sqrt()
                    || apq.abs() <= Real::MIN_POSITIVE
                {
                    continue;
                }
                rotated = true;
                let theta = (aqq - app) / (2.0 * apq);
                // t = sign(θ) / (|θ| + √(θ² + 1)), the smaller root: |t| ≤ 1.
                let t = if theta.is_finite() {
                    let t = 1.0 / (theta.abs() + theta.hypot(1.0));
                    if theta < 0.0 { -t } else { t }
                } else {
                    0.0
                };
                let c = 1.0 / t.hypot(1.0);
                let s = t * c;
                // A ← Jᵀ A J with J the rotation in the (p, q) plane.
                for k in 0..N {
                    let akp = a[k][p];
                    let akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..N {
                    let apk = a[p][k];
                    let aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                a[p][q] = 0.0;
                a[q][p] = 0.0;
                for row in v.iter_mut() {
                    let vkp = row[p];
                    let vkq = row[q];
                    row[p] = c * vkp - s * vkq;
                    row[q] = s * vkp + c * vkq;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut lambda = [0.0; N];
    for (i, l) in lambda.iter_mut().enumerate() {
        *l = a[i][i];
    }
    (lambda, v)
}

/// Sorts eigenvalues descending and permutes the eigenvector columns alike.
#[inline]
fn sort_desc<const N: usize>(lambda: [Real; N], v: [[Real; N]; N]) -> ([Real; N], [[Real; N]; N]) {
    let mut idx: [usize; N] = core::array::from_fn(|i| i);
    idx.sort_by(|&i, &j| lambda[j].total_cmp(&lambda[i]));
    let l = core::array::from_fn(|k| lambda[idx[k]]);
    let vs = core::array::from_fn(|r| core::array::from_fn(|k| v[r][idx[k]]));
    (l, vs)
}

#[inline]
fn mat3_to_rows(m: Mat3) -> [[Real; 3]; 3] {
    // glam is column-major: m.col(j)[i] = M_ij.
    m.transpose().to_cols_array_2d()
}

#[inline]
fn rows_to_mat3(r: [[Real; 3]; 3]) -> Mat3 {
    Mat3::from_cols_array_2d(&r).transpose()
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi: returns the eigenvalues in
/// descending order and the orthonormal eigenvectors as the columns of the matrix, in the same
/// order, so `m = V diag(λ) Vᵀ`. The eigenvector matrix is made right-handed (det = +1) by the
/// sign of its last column; each eigenvector's sign is otherwise arbitrary. Only the symmetric
/// part `½(m + mᵀ)` is used.
#[inline]
#[must_use]
pub fn sym_eigen3(m: Mat3) -> (Vec3, Mat3) {
    let (l, v) = jacobi_sym(mat3_to_rows(m));
    let (l, v) = sort_desc(l, v);
    let mut vm = rows_to_mat3(v);
    if vm.determinant() < 0.0 {
        vm.z_axis = -vm.z_axis;
    }
    (Vec3::from_array(l), vm)
}

/// Eigen-decomposition of a symmetric 4×4 matrix (rows) by cyclic Jacobi: returns the
/// eigenvalues in descending order and the orthonormal eigenvectors as COLUMNS of the returned
/// row-major array (`v[i][k]` is component `i` of eigenvector `k`), so `m = V diag(λ) Vᵀ`.
/// Used e.g. for the chordal quaternion average (the eigenvector of the largest eigenvalue of
/// `Σ αᵢ qᵢqᵢᵀ` is column 0). Only the symmetric part of `m` is used.
#[inline]
#[must_use]
pub fn sym_eigen4(m: [[Real; 4]; 4]) -> ([Real; 4], [[Real; 4]; 4]) {
    let (l, v) = jacobi_sym(m);
    sort_desc(l, v)
}

/// The singular value decomposition `a = U diag(σ) Vᵀ` of a 3×3 matrix by one-sided (Hestenes)
/// Jacobi: σ descending and ≥ 0, `U` and `V` orthogonal (each may have det −1). Accurate to a
/// few ε‖a‖ in the residual, including rank-deficient and zero matrices (the null directions of
/// `U` are completed to an orthonormal basis; the zero matrix gives `U = V = I`, σ = 0).
#[inline]
#[must_use]
pub fn svd3(a: Mat3) -> (Mat3, Vec3, Mat3) {
    let scale = a
        .abs()
        .to_cols_array()
        .iter()
        .fold(0.0, |m: Real, x| m.max(*x));
    if scale == 0.0 {
        return (Mat3::IDENTITY, Vec3::ZERO, Mat3::IDENTITY);
    }
    let inv = if scale.is_finite() { 1.0 / scale } else { 1.0 };
    // Work on columns: W = a/scale, rotated from the right until its columns are orthogonal.
    let mut w = [a.x_axis * inv, a.y_axis * inv, a.z_axis * inv];
    let mut v = [Vec3::X, Vec3::Y, Vec3::Z];
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (i, j) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let alpha = w[i].length_squared();
            let beta = w[j].length_squared();
            let gamma = w[i].dot(w[j]);
            if gamma == 0.0 || gamma.abs() <= Real::EPSILON * 0.5 * (alpha * beta).sqrt() {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (2.0 * gamma);
            let t = if zeta.is_finite() {
                let t = 1.0 / (zeta.abs() + zeta.hypot(1.0));
                if zeta < 0.0 { -t } else { t }
            } else {
                0.0
            };
            let c = 1.0 / t.hypot(1.0);
            let s = t * c;
            let (wi, wj) = (w[i], w[j]);
            w[i] = wi * c - wj * s;
            w[j] = wi * s + wj * c;
            let (vi, vj) = (v[i], v[j]);
            v[i] = vi * c - vj * s;
            v[j] = vi * s + vj * c;
        }
        if !rotated {
            break;
        }
    }
    let mut sig = [w[0].length(), w[1].length(), w[2].length()];
    // Sort descending (a tiny 3-element network).
    for (i, j) in [(0usize, 1usize), (1, 2), (0, 1)] {
        if sig[j] > sig[i] {
            sig.swap(i, j);
            w.swap(i, j);
            v.swap(i, j);
        }
    }
    // U: normalised columns, re-orthogonalised; null directions completed.
    let tiny = |s: Real| !(s > Real::MIN_POSITIVE.sqrt() && s > sig[0] * Real::EPSILON * 1e-3);
    let u0 = if tiny(sig[0]) { Vec3::X } else { w[0] / sig[0] };
    let mut u1 = w[1] - u0 * u0.dot(w[1]);
    u1 -= u0 * u0.dot(u1);
    let n1 = u1.length();
    let u1 = if tiny(sig[1]) || tiny(n1) {
        u0.any_orthonormal_vector()
    } else {
        u1 / n1
    };
    let c = u0.cross(u1);
    let u2 = if tiny(sig[2]) {
        c
    } else {
        // Keep σ₂ ≥ 0: U's last column points along w₂.
        if c.dot(w[2]) < 0.0 { -c } else { c }
    };
    let s = Vec3::new(sig[0], sig[1], sig[2]) * scale;
    (
        Mat3::from_cols(u0, u1, u2),
        s,
        Mat3::from_cols(v[0], v[1], v[2]),
    )
}

/// The rotation nearest to `m` in the Frobenius norm: `U diag(1, 1, det(UVᵀ)) Vᵀ` from
/// [`svd3`]. For det m > 0 this is the orthogonal polar factor of `m`; for det m ≤ 0 it is still
/// the nearest PROPER rotation (the axis of the smallest singular value is flipped), which is
/// not unique when the two smallest singular values are equal. The zero matrix gives `I`.
#[inline]
#[must_use]
pub fn nearest_rotation(m: Mat3) -> Mat3 {
    let (u, _, v) = svd3(m);
    let d = if u.determinant() * v.determinant() < 0.0 {
        -1.0
    } else {
        1.0
    };
    let ud = Mat3::from_cols(u.x_axis, u.y_axis, u.z_axis * d);
    ud * v.transpose()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    const TOL: Real = if Real::EPSILON > 1e-10 { 2e-6 } else { 1e-13 };

    fn rand_mat(rng: &mut StdRng) -> Mat3 {
        Mat3::from_cols_array(&core::array::from_fn(|_| rng.random_range(-1.0..1.0)))
    }

    fn frob(m: Mat3) -> Real {
        m.to_cols_array().iter().map(|x| x * x).sum::<Real>().sqrt()
    }

    fn check_eigen3(m: Mat3) {
        let (l, v) = sym_eigen3(m);
        let s = frob(m).max(1.0);
        assert!(
            frob(v.transpose() * v - Mat3::IDENTITY) <= 10.0 * TOL,
            "orthonormal {v:?}"
        );
        assert!((v.determinant() - 1.0).abs() <= 10.0 * TOL);
        let rec = v * Mat3::from_diagonal(l) * v.transpose();
        assert!(
            frob(rec - m) <= 10.0 * TOL * s,
            "reconstruct {m:?} -> {l:?}"
        );
        assert!(l.x >= l.y && l.y >= l.z);
    }

    #[test]
    fn eigen3_random_and_degenerate() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..500 {
            let a = rand_mat(&mut rng);
            check_eigen3(a + a.transpose());
        }
        check_eigen3(Mat3::ZERO);
        check_eigen3(Mat3::IDENTITY);
        check_eigen3(Mat3::from_diagonal(Vec3::new(1.0, 3.0, 2.0)));
        // Repeated eigenvalues in a rotated basis.
        for _ in 0..100 {
            let r = nearest_rotation(rand_mat(&mut rng));
            let m = r * Mat3::from_diagonal(Vec3::new(2.0, 2.0, -1.0)) * r.transpose();
            check_eigen3(m);
            let (l, _) = sym_eigen3(m);
            assert!((l - Vec3::new(2.0, 2.0, -1.0)).abs().max_element() <= 10.0 * TOL);
            // Rank one.
            let x = Vec3::new(rng.random(), rng.random(), rng.random());
            check_eigen3(super::super::rodrigues::outer(x, x));
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn eigen4_random() {
        let mut rng = StdRng::seed_from_u64(8);
        for _ in 0..300 {
            let mut m = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in i..4 {
                    let x: Real = rng.random_range(-1.0..1.0);
                    m[i][j] = x;
                    m[j][i] = x;
                }
            }
            if rng.random::<bool>() {
                // Make two eigenvalues equal: m = q qᵀ + p pᵀ (rank two, two zero eigenvalues).
                let q: [Real; 4] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
                let p: [Real; 4] = core::array::from_fn(|_| rng.random_range(-1.0..1.0));
                m = core::array::from_fn(|i| core::array::from_fn(|j| q[i] * q[j] + p[i] * p[j]));
            }
            let (l, v) = sym_eigen4(m);
            for k in 0..3 {
                assert!(l[k] >= l[k + 1]);
            }
            for i in 0..4 {
                for j in 0..4 {
                    let vtv: Real = (0..4).map(|k| v[k][i] * v[k][j]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((vtv - want).abs() <= 10.0 * TOL);
                    let rec: Real = (0..4).map(|k| v[i][k] * l[k] * v[j][k]).sum();
                    assert!((rec - m[i][j]).abs() <= 20.0 * TOL, "{rec} vs {}", m[i][j]);
                }
            }
        }
        let (l, _) = sym_eigen4([[0.0; 4]; 4]);
        assert_eq!(l, [0.0; 4]);
    }

    fn check_svd(a: Mat3) {
        let (u, s, v) = svd3(a);
        let scale = frob(a).max(Real::MIN_POSITIVE);
        assert!(
            frob(u.transpose() * u - Mat3::IDENTITY) <= 10.0 * TOL,
            "U {a:?}"
        );
        assert!(
            frob(v.transpose() * v - Mat3::IDENTITY) <= 10.0 * TOL,
            "V {a:?}"
        );
        assert!(s.x >= s.y && s.y >= s.z && s.z >= 0.0, "{s:?}");
        let rec = u * Mat3::from_diagonal(s) * v.transpose();
        assert!(
            frob(rec - a) <= 10.0 * TOL * scale,
            "rec {a:?}: {}",
            frob(rec - a)
        );
    }

    #[test]
    fn svd_random_and_degenerate() {
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..1000 {
            check_svd(rand_mat(&mut rng));
        }
        check_svd(Mat3::ZERO);
        check_svd(Mat3::IDENTITY);
        check_svd(-Mat3::IDENTITY);
        check_svd(Mat3::from_diagonal(Vec3::new(1e-30, 1.0, 0.0)));
        check_svd(Mat3::from_diagonal(Vec3::new(1e30, 1e30, 1e-30)));
        // Graded singular values in a random basis.
        for _ in 0..100 {
            let u = nearest_rotation(rand_mat(&mut rng));
            let v = nearest_rotation(rand_mat(&mut rng));
            for s in [
                [1.0, 1e-8, 1e-16],
                [1.0, 1.0, 1e-12],
                [1.0, 1e-12, 1e-12],
                [1e-20, 1e-21, 0.0],
            ] {
                let a = u * Mat3::from_diagonal(Vec3::from_array(s)) * v.transpose();
                check_svd(a);
                let (_, got, _) = svd3(a);
                assert!((got - Vec3::from_array(s)).abs().max_element() <= 10.0 * TOL * s[0]);
            }
        }
        for _ in 0..200 {
            let x = Vec3::new(rng.random(), rng.random(), rng.random());
            let y = Vec3::new(rng.random(), rng.random(), rng.random());
            let z = Vec3::new(rng.random(), rng.random(), rng.random());
            check_svd(super::super::rodrigues::outer(x, y)); // rank 1
            check_svd(super::super::rodrigues::outer(x, y) + super::super::rodrigues::outer(z, x)); // rank 2
            // Rotations: σ = (1, 1, 1).
            let r = nearest_rotation(rand_mat(&mut rng));
            let (_, s, _) = svd3(r);
            assert!((s - Vec3::ONE).abs().max_element() <= 10.0 * TOL);
            check_svd(r);
        }
        // Known singular values.
        let a = Mat3::from_cols(
            Vec3::new(3.0, 0.0, 0.0),
            Vec3::new(0.0, -5.0, 0.0),
            Vec3::new(0.0, 0.0, 4.0),
        );
        let (_, s, _) = svd3(a);
        assert!((s - Vec3::new(5.0, 4.0, 3.0)).abs().max_element() <= 10.0 * TOL);
    }

    #[test]
    fn nearest_rotation_is_rotation() {
        let mut rng = StdRng::seed_from_u64(10);
        for _ in 0..500 {
            let a = rand_mat(&mut rng);
            let r = nearest_rotation(a);
            assert!(frob(r.transpose() * r - Mat3::IDENTITY) <= 10.0 * TOL);
            assert!((r.determinant() - 1.0).abs() <= 10.0 * TOL);
            // Nearest: no small rotation of it gets closer to a.
            let d0 = frob(r - a);
            for k in 0..3 {
                for sgn in [-1.0, 1.0] {
                    let mut w = Vec3::ZERO;
                    w[k] = sgn * 1e-3;
                    let r2 = super::super::rodrigues::exp_matrix(w) * r;
                    assert!(frob(r2 - a) >= d0 - 10.0 * TOL);
                }
            }
        }
        assert_eq!(nearest_rotation(Mat3::ZERO), Mat3::IDENTITY);
        let r = nearest_rotation(-Mat3::IDENTITY);
        assert!((r.determinant() - 1.0).abs() <= 10.0 * TOL);
    }
}
