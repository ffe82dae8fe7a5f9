//! Test-only dense linear algebra in `f64`: square row-major matrices and an independent
//! reference matrix exponential (scaling and squaring with a truncated Taylor series).
//!
//! Both widths of the library are checked against these `f64` references.

#![allow(dead_code)]

/// A dense square matrix, row-major: `a[i * n + j]` is row `i`, column `j`.
#[derive(Clone, Debug, PartialEq)]
pub struct Dense {
    /// The size.
    pub n: usize,
    /// The entries, row-major.
    pub a: Vec<f64>,
}

impl Dense {
    /// The `n × n` zero matrix.
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
        }
    }

    /// The `n × n` identity.
    pub fn identity(n: usize) -> Self {
        Self::from_fn(n, |i, j| if i == j { 1.0 } else { 0.0 })
    }

    /// The matrix with entries `f(i, j)`.
    pub fn from_fn(n: usize, f: impl Fn(usize, usize) -> f64) -> Self {
        let mut a = Vec::with_capacity(n * n);
        for i in 0..n {
            for j in 0..n {
                a.push(f(i, j));
            }
        }
        Self { n, a }
    }

    /// Entry `(i, j)`.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.n + j]
    }

    /// The product `self · o`.
    pub fn mul(&self, o: &Self) -> Self {
        assert_eq!(self.n, o.n);
        let n = self.n;
        Self::from_fn(n, |i, j| (0..n).map(|k| self.get(i, k) * o.get(k, j)).sum())
    }

    /// The product with a vector.
    pub fn mul_vec(&self, x: &[f64]) -> Vec<f64> {
        assert_eq!(self.n, x.len());
        (0..self.n)
            .map(|i| (0..self.n).map(|k| self.get(i, k) * x[k]).sum())
            .collect()
    }

    /// `self + o`.
    pub fn add(&self, o: &Self) -> Self {
        assert_eq!(self.n, o.n);
        Self {
            n: self.n,
            a: self.a.iter().zip(&o.a).map(|(x, y)| x + y).collect(),
        }
    }

    /// `self − o`.
    pub fn sub(&self, o: &Self) -> Self {
        assert_eq!(self.n, o.n);
        Self {
            n: self.n,
            a: self.a.iter().zip(&o.a).map(|(x, y)| x - y).collect(),
        }
    }

    /// `s · self`.
    pub fn scale(&self, s: f64) -> Self {
        Self {
            n: self.n,
            a: self.a.iter().map(|x| x * s).collect(),
        }
    }

    /// The commutator `self · o − o · self`.
    pub fn commutator(&self, o: &Self) -> Self {
        self.mul(o).sub(&o.mul(self))
    }

    /// The largest absolute entry (NaN propagates as infinity).
    pub fn max_abs(&self) -> f64 {
        self.a
            .iter()
            .map(|x| if x.is_nan() { f64::INFINITY } else { x.abs() })
            .fold(0.0, f64::max)
    }

    /// `max |self − o|` entry-wise.
    pub fn dist(&self, o: &Self) -> f64 {
        self.sub(o).max_abs()
    }

    /// The induced 1-norm (largest column sum).
    pub fn norm1(&self) -> f64 {
        (0..self.n)
            .map(|j| (0..self.n).map(|i| self.get(i, j).abs()).sum::<f64>())
            .fold(0.0, f64::max)
    }
}

/// The reference matrix exponential `e^A`: scale `A` by `2⁻ˢ` until its 1-norm is at most 1/8,
/// sum the Taylor series until the terms fall below 1e-20 relative (at most 30 terms), then
/// square `s` times. Independent of the library (no Rodrigues, no closed forms).
pub fn expm(a: &Dense) -> Dense {
    let norm = a.norm1();
    let mut s = 0;
    while norm / f64::from(1u32 << s) > 0.125 && s < 30 {
        s += 1;
    }
    let x = a.scale(1.0 / f64::from(1u32 << s));
    let mut sum = Dense::identity(a.n);
    let mut term = Dense::identity(a.n);
    for k in 1..30 {
        term = term.mul(&x).scale(1.0 / k as f64);
        sum = sum.add(&term);
        if term.max_abs() < 1e-20 {
            break;
        }
    }
    for _ in 0..s {
        sum = sum.mul(&sum);
    }
    sum
}

/// The Euclidean norm of a vector.
pub fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// `max |x − y|` component-wise.
pub fn vdist(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len());
    x.iter()
        .zip(y)
        .map(|(a, b)| {
            let d = (a - b).abs();
            if d.is_nan() { f64::INFINITY } else { d }
        })
        .fold(0.0, f64::max)
}

#[test]
fn expm_matches_closed_forms() {
    // Rotation by 1 rad about z, and a nilpotent matrix whose exponential is I + N + N²/2.
    let (s, c) = 1.0f64.sin_cos();
    let mut r = Dense::zeros(2);
    r.a = vec![0.0, -1.0, 1.0, 0.0];
    let e = expm(&r);
    assert!(
        e.dist(&Dense {
            n: 2,
            a: vec![c, -s, s, c]
        }) < 1e-15
    );
    let mut n = Dense::zeros(3);
    n.a = vec![0.0, 2.0, 3.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.0];
    let want = Dense::identity(3).add(&n).add(&n.mul(&n).scale(0.5));
    assert!(expm(&n).dist(&want) < 1e-14);
    // A large rotation angle: 30 rad.
    let e = expm(&r.scale(30.0));
    let (s, c) = 30.0f64.sin_cos();
    assert!(
        e.dist(&Dense {
            n: 2,
            a: vec![c, -s, s, c]
        }) < 1e-13
    );
}
