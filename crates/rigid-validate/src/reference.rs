//! Reference decompositions on faer, independent of the engine's own formulas.
//!
//! Every function takes and returns plain f64 arrays (matrices row-major, `m[i][j]` = row `i`,
//! column `j`; quaternions scalar-first `[w, x, y, z]`), so f32 engine results are compared after
//! widening. Nothing here calls `rigid-core` or `rigid-batch`: the SVD and the eigen solvers are
//! faer's, the matrix exponential is a scaling-and-squaring Padé approximant written here.
//!
//! | reference | method | checks |
//! |---|---|---|
//! | [`nearest_rotation`] | faer SVD, `U diag(1, 1, det(UVᵀ)) Vᵀ` | matrix→quaternion, re-orthonormalisation |
//! | [`singular_values3`], [`orthogonality_error`], [`determinant_error`] | faer SVD | matrix validity |
//! | [`chordal_average`] | top eigenvector of `Σ αᵢ qᵢqᵢᵀ`, faer self-adjoint eigen | quaternion averages |
//! | [`expm_faer`] ([`expm3`], [`expm4`]) | Padé 13 with scaling and squaring (Higham 2005) over faer matrices | SO(3)/SE(3) exp, and log via `expm(hat(log g)) = g` |
//! | [`rotation_log_eig`] | faer eigen decomposition of R: eigenvalue 1 → axis, `e^{±iθ}` → angle | SO(3) log |
//! | [`kabsch`] | faer SVD of the centred cross-covariance | point-set registration |

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// A 3×3 matrix, row-major.
pub type M3 = [[f64; 3]; 3];
/// A 4×4 matrix, row-major.
pub type M4 = [[f64; 4]; 4];

#[inline]
fn to_faer<const N: usize>(m: &[[f64; N]; N]) -> Mat<f64> {
    Mat::from_fn(N, N, |i, j| m[i][j])
}

#[inline]
fn from_faer<const N: usize>(m: &Mat<f64>) -> [[f64; N]; N] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

#[inline]
fn det3(m: &M3) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The full SVD `m = U diag(σ) Vᵀ` by faer (σ descending, ≥ 0); `None` when faer reports no
/// convergence (non-finite input).
#[inline]
#[must_use]
pub fn svd3(m: &M3) -> Option<(M3, [f64; 3], M3)> {
    if m.iter().flatten().any(|x| !x.is_finite()) {
        return None;
    }
    let svd = to_faer(m).svd().ok()?;
    let u = svd.U().to_owned();
    let v = svd.V().to_owned();
    let s = svd.S().column_vector();
    Some((from_faer(&u), [s[0], s[1], s[2]], from_faer(&v)))
}

/// The singular values of `m`, descending (faer); NaN for non-finite input.
#[inline]
#[must_use]
pub fn singular_values3(m: &M3) -> [f64; 3] {
    svd3(m).map_or([f64::NAN; 3], |(_, s, _)| s)
}

/// The rotation nearest to `m` in the Frobenius norm: `U diag(1, 1, det(UVᵀ)) Vᵀ` from faer's
/// SVD (a proper rotation also for det m ≤ 0); NaN for non-finite input.
#[inline]
#[must_use]
pub fn nearest_rotation(m: &M3) -> M3 {
    let Some((u, _, v)) = svd3(m) else {
        return [[f64::NAN; 3]; 3];
    };
    let d = (det3(&u) * det3(&v)).signum();
    core::array::from_fn(|i| {
        core::array::from_fn(|j| u[i][0] * v[j][0] + u[i][1] * v[j][1] + d * u[i][2] * v[j][2])
    })
}

/// `‖mᵀm − I‖_F` from the singular values: `sqrt(Σ (σᵢ² − 1)²)` (mᵀm = V diag(σ²) Vᵀ).
#[inline]
#[must_use]
pub fn orthogonality_error(m: &M3) -> f64 {
    singular_values3(m)
        .iter()
        .map(|s| (s * s - 1.0) * (s * s - 1.0))
        .sum::<f64>()
        .sqrt()
}

/// `|det m − 1|` from the singular values: `det m = sign · σ₀σ₁σ₂` with the sign of
/// `det U · det V` (±1 for the orthogonal factors).
#[inline]
#[must_use]
pub fn determinant_error(m: &M3) -> f64 {
    let Some((u, s, v)) = svd3(m) else {
        return f64::NAN;
    };
    let sign = (det3(&u) * det3(&v)).signum();
    (sign * s[0] * s[1] * s[2] - 1.0).abs()
}

/// The chordal (Markley) average: the unit eigenvector of the largest eigenvalue of
/// `Σ αᵢ qᵢqᵢᵀ` (faer's self-adjoint eigen decomposition), as `[w, x, y, z]` with w ≥ 0; the
/// second value is the gap between the two largest eigenvalues divided by the largest (0 means
/// the average is not unique). Weights default to 1; quaternions need not be unit.
#[inline]
#[must_use]
pub fn chordal_average(quats: &[[f64; 4]], weights: Option<&[f64]>) -> ([f64; 4], f64) {
    let mut m = [[0.0; 4]; 4];
    for (k, q) in quats.iter().enumerate() {
        let a = weights.map_or(1.0, |w| w[k]);
        for i in 0..4 {
            for j in 0..4 {
                m[i][j] += a * q[i] * q[j];
            }
        }
    }
    let Ok(evd) = to_faer(&m).self_adjoint_eigen(Side::Lower) else {
        return ([f64::NAN; 4], 0.0);
    };
    // Eigenvalues ascending: the last column is the top eigenvector.
    let s = evd.S().column_vector();
    let u = evd.U();
    let mut q: [f64; 4] = core::array::from_fn(|i| u[(i, 3)]);
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    let sign = if q[0] < 0.0 { -1.0 } else { 1.0 };
    for x in &mut q {
        *x *= sign / n;
    }
    let gap = if s[3] > 0.0 {
        (s[3] - s[2]) / s[3]
    } else {
        0.0
    };
    (q, gap)
}

const PADE13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];

/// The matrix exponential of a square faer matrix by scaling and squaring with the degree-13
/// Padé approximant (Higham, "The scaling and squaring method for the matrix exponential
/// revisited", 2005: θ₁₃ = 5.37, `A/2^s` with ‖A/2^s‖₁ ≤ θ₁₃, then `r₁₃(A/2^s)^(2^s)`). Backward
/// error ≤ u for the 1-norm bound; forward error for the well-conditioned rotation generators
/// here is a few ε.
#[must_use]
pub fn expm_faer(a: &Mat<f64>) -> Mat<f64> {
    let n = a.nrows();
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let theta13 = 5.371920351148152;
    let s = if norm1 > theta13 {
        (norm1 / theta13).log2().ceil() as i32
    } else {
        0
    };
    let a = a * faer::Scale(0.5f64.powi(s));
    let id = Mat::<f64>::identity(n, n);
    let a2 = &a * &a;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let b = &PADE13;
    let u_inner = &a6
        * (&a6 * faer::Scale(b[13]) + &a4 * faer::Scale(b[11]) + &a2 * faer::Scale(b[9]))
        + &a6 * faer::Scale(b[7])
        + &a4 * faer::Scale(b[5])
        + &a2 * faer::Scale(b[3])
        + &id * faer::Scale(b[1]);
    let u = &a * &u_inner;
    let v = &a6 * (&a6 * faer::Scale(b[12]) + &a4 * faer::Scale(b[10]) + &a2 * faer::Scale(b[8]))
        + &a6 * faer::Scale(b[6])
        + &a4 * faer::Scale(b[4])
        + &a2 * faer::Scale(b[2])
        + &id * faer::Scale(b[0]);
    let p = &v + &u;
    let q = &v - &u;
    let mut r = q.partial_piv_lu().solve(&p);
    for _ in 0..s {
        r = &r * &r;
    }
    r
}

/// [`expm_faer`] of a 3×3 matrix (row-major).
#[inline]
#[must_use]
pub fn expm3(a: &M3) -> M3 {
    from_faer(&expm_faer(&to_faer(a)))
}

/// [`expm_faer`] of a 4×4 matrix (row-major), e.g. the twist hat `[[ω̂, v], [0, 0]]`.
#[inline]
#[must_use]
pub fn expm4(a: &M4) -> M4 {
    from_faer(&expm_faer(&to_faer(a)))
}

/// `ω̂` as a row-major matrix (`CONVENTIONS.md` at the repository root:
/// `[[0, −ω₃, ω₂], [ω₃, 0, −ω₁], [−ω₂, ω₁, 0]]`).
#[inline]
#[must_use]
pub fn hat(w: [f64; 3]) -> M3 {
    [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]]
}

/// The twist hat `[[ω̂, v], [0, 0]]` of `(v, ω)` (linear part first).
#[inline]
#[must_use]
pub fn twist_hat(v: [f64; 3], w: [f64; 3]) -> M4 {
    let h = hat(w);
    let mut m = [[0.0; 4]; 4];
    for i in 0..3 {
        m[i][..3].copy_from_slice(&h[i]);
        m[i][3] = v[i];
    }
    m
}

/// The rotation vector of a rotation matrix from faer's (general, complex) eigen decomposition
/// of R: the axis ξ is the eigenvector of the eigenvalue nearest 1, the angle θ ∈ [0, π] is the
/// argument of the complex pair `e^{±iθ}` (`atan2(|Im λ|, Re λ)`, well conditioned at both
/// ends), and the sign of ξ is chosen so that `ξ · vee(R − Rᵀ) ≥ 0` (sin θ ≥ 0). At θ = π either
/// sign may come back; at θ = 0 the axis is arbitrary and ω = 0 to rounding. NaN when faer
/// fails.
#[must_use]
pub fn rotation_log_eig(r: &M3) -> [f64; 3] {
    let Ok(e) = to_faer(r).eigen() else {
        return [f64::NAN; 3];
    };
    let s = e.S().column_vector();
    let u = e.U();
    // The eigenvalue nearest 1 is the axis one; the other two are the pair.
    let k = (0..3)
        .min_by(|&i, &j| {
            let di = (s[i].re - 1.0).hypot(s[i].im);
            let dj = (s[j].re - 1.0).hypot(s[j].im);
            di.total_cmp(&dj)
        })
        .unwrap_or(0);
    // θ from the pair: the mean of their arguments' magnitudes (they are conjugate).
    let others: Vec<usize> = (0..3).filter(|&i| i != k).collect();
    let theta = others
        .iter()
        .map(|&i| s[i].im.abs().atan2(s[i].re))
        .sum::<f64>()
        / 2.0;
    // The axis eigenvector is real up to a complex phase: rotate it to real.
    let c: [faer::c64; 3] = core::array::from_fn(|i| u[(i, k)]);
    let big = (0..3)
        .max_by(|&i, &j| c[i].norm().total_cmp(&c[j].norm()))
        .unwrap_or(0);
    let phase = c[big].conj() / c[big].norm();
    let mut xi: [f64; 3] = core::array::from_fn(|i| (c[i] * phase).re);
    let n = xi.iter().map(|x| x * x).sum::<f64>().sqrt();
    let skew = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let dot: f64 = (0..3).map(|i| xi[i] * skew[i]).sum();
    let sign = if dot < 0.0 { -1.0 } else { 1.0 };
    for x in &mut xi {
        *x *= sign * theta / n;
    }
    xi
}

/// The rotation matrix of a rotation vector through [`expm3`] of its hat.
#[inline]
#[must_use]
pub fn rotation_exp(w: [f64; 3]) -> M3 {
    expm3(&hat(w))
}

/// The rotation matrix of a quaternion `[w, x, y, z]` (any non-zero norm), from the Hamilton
/// product written out: `R(q) v = q ∘ [0, v] ∘ q̄ / |q|²` applied to the basis vectors.
#[must_use]
pub fn quat_to_matrix(q: [f64; 4]) -> M3 {
    let mul = |a: [f64; 4], b: [f64; 4]| -> [f64; 4] {
        [
            a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
            a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
            a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
        ]
    };
    let n2: f64 = q.iter().map(|x| x * x).sum();
    let qc = [q[0], -q[1], -q[2], -q[3]];
    let mut m = [[0.0; 3]; 3];
    for j in 0..3 {
        let mut e = [0.0; 4];
        e[j + 1] = 1.0;
        let r = mul(mul(q, e), qc);
        for i in 0..3 {
            m[i][j] = r[i + 1] / n2;
        }
    }
    m
}

/// The rotation angle between two rotation matrices, `‖log(Aᵀ B)‖` by [`rotation_log_eig`].
#[inline]
#[must_use]
pub fn rotation_distance(a: &M3, b: &M3) -> f64 {
    let atb: M3 =
        core::array::from_fn(|i| core::array::from_fn(|j| (0..3).map(|k| a[k][i] * b[k][j]).sum()));
    let w = rotation_log_eig(&atb);
    (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
}

/// The largest entry-wise difference of two matrices.
#[inline]
#[must_use]
pub fn max_abs_diff<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> f64 {
    a.iter()
        .flatten()
        .zip(b.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// The reference Kabsch/Umeyama registration by faer's SVD: returns `(R, t, s)` with
/// `b ≈ s R a + t` minimising `Σ αᵢ ‖bᵢ − (s R aᵢ + t)‖²` (R proper; `s = 1` unless
/// `with_scale`). Centroids and the centred cross-covariance are summed in order, in f64.
#[must_use]
pub fn kabsch(
    a: &[[f64; 3]],
    b: &[[f64; 3]],
    weights: Option<&[f64]>,
    with_scale: bool,
) -> (M3, [f64; 3], f64) {
    let n = a.len();
    let wt = |i: usize| weights.map_or(1.0, |w| w[i]);
    let w_sum: f64 = (0..n).map(wt).sum();
    let mean = |p: &[[f64; 3]]| -> [f64; 3] {
        core::array::from_fn(|k| (0..n).map(|i| wt(i) * p[i][k]).sum::<f64>() / w_sum)
    };
    let (ma, mb) = (mean(a), mean(b));
    let mut h = Mat::<f64>::zeros(3, 3);
    let mut var_a = 0.0;
    for i in 0..n {
        let da: [f64; 3] = core::array::from_fn(|k| a[i][k] - ma[k]);
        let db: [f64; 3] = core::array::from_fn(|k| b[i][k] - mb[k]);
        for j in 0..3 {
            for k in 0..3 {
                h[(j, k)] += wt(i) * da[j] * db[k];
            }
            var_a += wt(i) * da[j] * da[j];
        }
    }
    let svd = h.svd().expect("finite covariance");
    let (u, v) = (
        from_faer::<3>(&svd.U().to_owned()),
        from_faer::<3>(&svd.V().to_owned()),
    );
    let s = svd.S().column_vector();
    let d = (det3(&u) * det3(&v)).signum();
    // R = V D Uᵀ.
    let r: M3 = core::array::from_fn(|i| {
        core::array::from_fn(|j| v[i][0] * u[j][0] + v[i][1] * u[j][1] + d * v[i][2] * u[j][2])
    });
    let scale = if with_scale {
        (s[0] + s[1] + d * s[2]) / var_a
    } else {
        1.0
    };
    let t: [f64; 3] =
        core::array::from_fn(|i| mb[i] - scale * (0..3).map(|k| r[i][k] * ma[k]).sum::<f64>());
    (r, t, scale)
}
