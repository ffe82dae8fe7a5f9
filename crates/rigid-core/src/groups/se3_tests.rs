//! Tests of SE(3): `Se3`, `Se3Mat` and `Twist` (the `tests` module of `se3.rs`).

use super::super::consts;
use super::super::twist::{SERIES_THETA_Q, q_coefficient_2, q_coefficient_3};
use super::*;
use rand::{Rng, SeedableRng, rngs::StdRng};

const F32: bool = Real::EPSILON > 1e-10;
/// The project's round-trip bound for the width.
const TOL: Real = if F32 { 2e-6 } else { 1e-12 };

// --- an independent 4×4 matrix exponential in f64 ------------------------------------------

type M4 = [[f64; 4]; 4];

fn m4_mul(a: &M4, b: &M4) -> M4 {
    core::array::from_fn(|i| core::array::from_fn(|j| (0..4).map(|k| a[i][k] * b[k][j]).sum()))
}

fn m4_identity() -> M4 {
    core::array::from_fn(|i| core::array::from_fn(|j| if i == j { 1.0 } else { 0.0 }))
}

/// `exp(A)` by scaling and squaring with a truncated Taylor series: `A / 2ˢ` has max row sum
/// ≤ 1/4, 30 terms (remainder far below f64 rounding), then `s` squarings.
fn expm(a: &M4) -> M4 {
    let norm = a
        .iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut s = 0;
    while norm / f64::powi(2.0, s) > 0.25 {
        s += 1;
    }
    let k = f64::powi(2.0, -s);
    let a_s: M4 = a.map(|r| r.map(|x| x * k));
    let mut result = m4_identity();
    let mut term = m4_identity();
    for n in 1..=30 {
        term = m4_mul(&term, &a_s).map(|r| r.map(|x| x / n as f64));
        for i in 0..4 {
            for j in 0..4 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        result = m4_mul(&result, &result);
    }
    result
}

/// `ζ̂` in f64, built from the components (not from `Twist::hat`).
fn hat64(z: Twist) -> M4 {
    let [vx, vy, vz, wx, wy, wz] = z.to_array().map(|x| x as f64);
    [
        [0.0, -wz, wy, vx],
        [wz, 0.0, -wx, vy],
        [-wy, wx, 0.0, vz],
        [0.0, 0.0, 0.0, 0.0],
    ]
}

fn glam_to_m4(m: Mat4) -> M4 {
    core::array::from_fn(|i| core::array::from_fn(|j| m.col(j)[i] as f64))
}

fn m4_max_diff(a: &M4, b: &M4) -> f64 {
    let mut d: f64 = 0.0;
    for i in 0..4 {
        for j in 0..4 {
            d = d.max((a[i][j] - b[i][j]).abs());
        }
    }
    d
}

// --- fixtures ---------------------------------------------------------------------------------

fn random_unit(rng: &mut StdRng) -> Vec3 {
    loop {
        let u = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = u.length();
        if n > 0.1 && n <= 1.0 {
            return u / n;
        }
    }
}

fn random_vec(rng: &mut StdRng, scale: Real) -> Vec3 {
    Vec3::new(
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
        rng.random_range(-scale..scale),
    )
}

/// Twists with θ at every edge: 0, tiny, the series/closed-form switches, π/2, near π, π, and
/// large tangents (θ ≈ 30.4 for (30, 5, −1)); each on several axes with random linear parts.
fn edge_twists(rng: &mut StdRng) -> Vec<Twist> {
    let thetas: [Real; 14] = [
        0.0,
        1e-12,
        1e-9,
        1e-8,
        1e-6,
        1e-4,
        0.3,
        0.99,
        1.01,
        consts::FRAC_PI_2,
        2.5,
        consts::PI - 1e-6,
        consts::PI,
        5.0,
    ];
    let mut out = Vec::new();
    for &th in &thetas {
        for axis in [
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            Vec3::new(1.0, -2.0, 0.5).normalize(),
        ] {
            out.push(Twist::new(random_vec(rng, 2.0), axis * th));
        }
        for _ in 0..4 {
            out.push(Twist::new(random_vec(rng, 2.0), random_unit(rng) * th));
        }
    }
    out.push(Twist::new(
        Vec3::new(0.5, -1.0, 2.0),
        Vec3::new(30.0, 5.0, -1.0),
    ));
    out.push(Twist::new(
        Vec3::new(-3.0, 1.0, 0.25),
        Vec3::new(-30.0, 5.0, 1.0),
    ));
    out.push(Twist::new(Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO));
    out
}

fn random_twists(rng: &mut StdRng, n: usize) -> Vec<Twist> {
    (0..n)
        .map(|_| {
            let th = rng.random_range(0.0..consts::PI);
            Twist::new(random_vec(rng, 2.0), random_unit(rng) * th)
        })
        .collect()
}

/// Rotation angle of `a⁻¹b`, or the translation gap relative to `1 + ‖p_a‖`, whichever larger.
fn pose_err(a: Se3, b: Se3) -> Real {
    a.angle_to(b).max(a.distance(b) / (1.0 + a.t.length()))
}

fn twist_err(a: Twist, b: Twist) -> Real {
    (a.v - b.v)
        .abs()
        .max_element()
        .max((a.w - b.w).abs().max_element())
}

fn pose_from_quat(t: Vec3, q: GlamQuat) -> Se3 {
    Se3::try_from_parts(t, q).unwrap()
}

// --- exp against the matrix exponential -------------------------------------------------------

#[test]
fn exp_matches_matrix_exponential() {
    let mut rng = StdRng::seed_from_u64(1);
    let mut twists = edge_twists(&mut rng);
    twists.extend(random_twists(&mut rng, 200));
    let mut worst: f64 = 0.0;
    for z in twists {
        let reference = expm(&hat64(z));
        let scale = (1.0 + z.v.length() as f64) * (1.0 + z.angle() as f64 / consts::PI as f64);
        let e_q = m4_max_diff(&glam_to_m4(Se3::exp(z).to_matrix()), &reference) / scale;
        let e_m = m4_max_diff(&glam_to_m4(Se3Mat::exp(z).to_matrix()), &reference) / scale;
        worst = worst.max(e_q).max(e_m);
        assert!(
            e_q <= TOL as f64 && e_m <= TOL as f64,
            "{z:?}: {e_q:e} {e_m:e}"
        );
    }
    assert!(worst > 0.0 || F32, "vacuous comparison");
}

#[test]
fn exp_at_zero_rotation_is_pure_translation() {
    let z = Twist::new(Vec3::new(1.0, -2.0, 3.0), Vec3::ZERO);
    let g = Se3::exp(z);
    assert_eq!(g.translation(), z.v);
    assert_eq!(g.quaternion(), GlamQuat::IDENTITY);
    assert_eq!(Se3::exp(Twist::ZERO), Se3::IDENTITY);
}

#[test]
fn exp_of_quarter_turn_screw() {
    // ω = (0, 0, π/2), v = (1, 0, 0): J v = (sin θ/θ, (1 − cos θ)/θ, 0) = (2/π, 2/π, 0).
    let g = Se3::exp(Twist::new(Vec3::X, Vec3::Z * consts::FRAC_PI_2));
    let expect = Vec3::new(2.0 / consts::PI, 2.0 / consts::PI, 0.0);
    assert!((g.translation() - expect).length() < TOL);
    assert!((g.act_vector(Vec3::X) - Vec3::Y).length() < TOL);
}

// --- log ----------------------------------------------------------------------------------------

#[test]
fn log_of_exp_is_identity_below_pi() {
    let mut rng = StdRng::seed_from_u64(2);
    let mut twists: Vec<Twist> = edge_twists(&mut rng)
        .into_iter()
        .filter(|z| z.angle() <= consts::PI - 1e-3)
        .collect();
    twists.extend(
        random_twists(&mut rng, 200)
            .into_iter()
            .filter(|z| z.angle() < 3.1),
    );
    for z in twists {
        let scale = 1.0 + z.v.length();
        let e = twist_err(Se3::exp(z).log(), z) / scale;
        let em = twist_err(Se3Mat::exp(z).log(), z) / scale;
        assert!(e <= TOL && em <= TOL, "{z:?}: {e:e} {em:e}");
    }
}

#[test]
fn log_of_exp_is_the_same_pose_at_every_angle() {
    // At π (and beyond) log may return another tangent of the same pose: compare poses.
    let mut rng = StdRng::seed_from_u64(3);
    for z in edge_twists(&mut rng) {
        let g = Se3::exp(z);
        let back = Se3::exp(g.log());
        let e = pose_err(g, back);
        assert!(e <= TOL, "{z:?}: {e:e}");
        let w = g.log().w.length();
        assert!(
            w <= consts::PI * (1.0 + Real::EPSILON),
            "angle {w} outside [0, π]"
        );
    }
}

#[test]
fn exp_of_log_is_identity() {
    let mut rng = StdRng::seed_from_u64(4);
    let mut poses: Vec<Se3> = (0..300).map(|_| Se3::random(&mut rng, 10.0)).collect();
    let t = Vec3::new(3.0, -4.0, 12.0);
    poses.push(Se3::IDENTITY);
    poses.push(Se3::from_translation(t));
    // θ = π exactly about several axes, and θ = π − 1e-7, 1e-8.
    poses.push(pose_from_quat(t, GlamQuat::from_xyzw(1.0, 0.0, 0.0, 0.0)));
    poses.push(pose_from_quat(t, GlamQuat::from_xyzw(0.0, 0.6, 0.8, 0.0)));
    poses.push(pose_from_quat(t, GlamQuat::from_xyzw(0.0, 0.0, -1.0, 0.0)));
    for th in [consts::PI - 1e-7, 1e-8, 1e-4] {
        let h: Real = 0.5 * th;
        let a = Vec3::new(2.0, -1.0, 2.0) / 3.0;
        poses.push(pose_from_quat(
            t,
            GlamQuat::from_xyzw(a.x * h.sin(), a.y * h.sin(), a.z * h.sin(), h.cos()),
        ));
    }
    for g in poses {
        let e = pose_err(g, Se3::exp(g.log()));
        assert!(e <= TOL, "{g:?}: {e:e}");
        let gm = Se3Mat::from(g);
        let em = pose_err(g, Se3::from(Se3Mat::exp(gm.log())));
        assert!(em <= TOL, "{g:?}: {em:e}");
    }
}

// --- adjoints and the bracket -------------------------------------------------------------------

#[test]
fn adjoint_is_conjugation_of_hat() {
    let mut rng = StdRng::seed_from_u64(5);
    for z in random_twists(&mut rng, 100) {
        let g = Se3::random(&mut rng, 3.0);
        let m = g.to_matrix() * z.hat() * g.inverse().to_matrix();
        let expect = Twist::from_hat(m);
        let scale = (1.0 + g.t.length()) * (1.0 + z.v.length() + z.w.length());
        assert!(twist_err(g.adjoint_act(z), expect) <= 4.0 * TOL * scale);
        let via_mat = Twist::from_array(g.adjoint() * z.to_array());
        assert!(twist_err(via_mat, expect) <= 4.0 * TOL * scale);
        let via_mat_form = Twist::from_array(Se3Mat::from(g).adjoint() * z.to_array());
        assert!(twist_err(via_mat_form, expect) <= 4.0 * TOL * scale);
        // The bottom row of g ζ̂ g⁻¹ is zero and its rotation block skew.
        assert!(m.row(3).abs().max_element() <= TOL * scale);
    }
}

#[test]
fn adjoint_is_a_homomorphism_and_conjugates_exp() {
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..50 {
        let a = Se3::random(&mut rng, 2.0);
        let b = Se3::random(&mut rng, 2.0);
        let s = 4.0 * TOL * 9.0;
        assert!(
            (a.compose(b))
                .adjoint()
                .max_abs_diff(a.adjoint() * b.adjoint())
                <= s
        );
        let inv = a.adjoint().inverse().unwrap();
        assert!(inv.max_abs_diff(a.inverse().adjoint()) <= s);
        let z = random_twists(&mut rng, 1)[0];
        let lhs = Se3::exp(a.adjoint_act(z));
        let rhs = a.compose(Se3::exp(z)).compose(a.inverse());
        assert!(pose_err(lhs, rhs) <= 4.0 * TOL * (1.0 + z.v.length()));
    }
}

#[test]
fn small_adjoint_is_the_bracket() {
    let mut rng = StdRng::seed_from_u64(7);
    let zs = random_twists(&mut rng, 100);
    for pair in zs.chunks(2) {
        let (z1, z2) = (pair[0], pair[1]);
        let (h1, h2) = (z1.hat(), z2.hat());
        let commutator = Twist::from_hat(h1 * h2 - h2 * h1);
        let b = z1.bracket(z2);
        let ad = Twist::from_array(z1.ad() * z2.to_array());
        assert!(twist_err(b, commutator) <= 20.0 * TOL);
        assert!(twist_err(ad, b) <= 20.0 * TOL);
        // Antisymmetry and [ζ, ζ] = 0.
        assert!(twist_err(b, -z2.bracket(z1)) <= 20.0 * TOL);
        assert_eq!(z1.bracket(z1).w, Vec3::ZERO);
    }
}

// --- group axioms and the two forms -------------------------------------------------------------

#[test]
fn group_axioms() {
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..100 {
        let a = Se3::random(&mut rng, 5.0);
        let b = Se3::random(&mut rng, 5.0);
        let c = Se3::random(&mut rng, 5.0);
        let s = 4.0 * TOL;
        assert!(pose_err(Se3::IDENTITY * a, a) <= s);
        assert!(pose_err(a * Se3::IDENTITY, a) <= s);
        assert!(pose_err(a * a.inverse(), Se3::IDENTITY) <= 8.0 * s);
        assert!(pose_err(a.inverse() * a, Se3::IDENTITY) <= 8.0 * s);
        assert!(pose_err((a * b) * c, a * (b * c)) <= 8.0 * s);
        // The action is a group action and agrees with the homogeneous matrix.
        let p = random_vec(&mut rng, 3.0);
        assert!(((a * b) * p - a * (b * p)).length() <= 20.0 * s * (1.0 + p.length()));
        let h = a.to_matrix() * p.extend(1.0);
        assert!((h.truncate() - a.act(p)).length() <= 20.0 * s * (1.0 + p.length()));
        assert!((a.inverse().act(a.act(p)) - p).length() <= 20.0 * s * (1.0 + p.length()));
        assert!((a.act_vector(p) - (a.act(p) - a.act(Vec3::ZERO))).length() <= 20.0 * s * 10.0);
    }
}

#[test]
fn oplus_ominus_are_the_lecture_formulas_and_round_trip() {
    let mut rng = StdRng::seed_from_u64(9);
    for _ in 0..100 {
        let a = Se3::random(&mut rng, 5.0);
        let b = Se3::random(&mut rng, 5.0);
        let s = 40.0 * TOL;
        let ra = a.rotation_matrix();
        // x_a ⊕ x_b = (p_a + R_a p_b, q_a q_b)
        let ab = a.oplus(b);
        assert!((ab.t - (a.t + ra * b.t)).length() <= s);
        assert!(
            ab.angle_to(Se3::from_rotation(UnitQuat {
                q: a.rot.q * b.rot.q
            })) <= s
        );
        // x_b ⊖ x_a = (R_aᵀ(p_b − p_a), q_a⁻¹ q_b) = x_a⁻¹ x_b
        let d = b.ominus(a);
        assert!((d.t - ra.transpose() * (b.t - a.t)).length() <= s);
        assert!(pose_err(d, a.inverse() * b) <= s);
        assert!(pose_err(d, b.ominus(a)) <= s);
        assert!(pose_err(a.oplus(b.ominus(a)), b) <= s);
        // tangent-space plus/minus round trip
        assert!(pose_err(a.rplus(b.rminus(a)), b) <= s);
        assert!(pose_err(a.lplus(b.lminus(a)), b) <= s);
        let tau = random_twists(&mut rng, 1)[0];
        assert!(twist_err(a.rplus(tau).rminus(a), tau) <= s * (1.0 + tau.v.length()));
        assert!(twist_err(a.lplus(tau).lminus(a), tau) <= s * (1.0 + a.t.length()) * 4.0);
    }
}

#[test]
fn quaternion_and_matrix_forms_agree() {
    let mut rng = StdRng::seed_from_u64(10);
    for _ in 0..100 {
        let a = Se3::random(&mut rng, 5.0);
        let b = Se3::random(&mut rng, 5.0);
        let (am, bm) = (Se3Mat::from(a), Se3Mat::from(b));
        let s = 40.0 * TOL;
        let close = |x: Mat4, y: Mat4| (x - y).abs().to_cols_array().iter().all(|d| *d <= s);
        assert!(close(a.to_matrix(), am.to_matrix()));
        assert!(close((a * b).to_matrix(), (am * bm).to_matrix()));
        assert!(close(a.oplus(b).to_matrix(), am.oplus(bm).to_matrix()));
        assert!(close(b.ominus(a).to_matrix(), bm.ominus(am).to_matrix()));
        assert!(close(a.inverse().to_matrix(), am.inverse().to_matrix()));
        assert!(am.is_valid(s) && a.is_valid(s));
        let p = random_vec(&mut rng, 2.0);
        assert!((a * p - am * p).length() <= s);
        assert!((a.act_vector(p) - am.act_vector(p)).length() <= s);
        assert!(twist_err(a.log(), am.log()) <= 1e3 * TOL);
        let z = random_twists(&mut rng, 1)[0];
        assert!(close(Se3::exp(z).to_matrix(), Se3Mat::exp(z).to_matrix()));
        assert!(pose_err(Se3::from(Se3Mat::from(a)), a) <= s);
        assert!(pose_err(Se3::project_matrix(a.to_matrix()).unwrap(), a) <= s);
        let mm = Se3Mat::from_matrix_unchecked(am.to_matrix());
        assert_eq!(mm, am);
        assert!(pose_err(Se3::from(am.normalize()), a) <= s);
    }
    assert_eq!(Se3Mat::default(), Se3Mat::IDENTITY);
    assert_eq!(Se3::default(), Se3::IDENTITY);
}

#[test]
fn array_round_trip_and_rejection() {
    let a: [Real; 7] = [1.0, 2.0, 3.0, 0.5, 0.5, -0.5, 0.5];
    let g = Se3::try_from_array(a).unwrap();
    assert_eq!(g.to_array(), a);
    assert_eq!(g.quaternion().w, 0.5);
    // Normalising: (2, 0, 0, 0) is the identity rotation.
    let g2 = Se3::try_from_array([0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(g2, Se3::IDENTITY);
    assert!(Se3::try_from_array([0.0; 7]).is_none());
    assert!(Se3::try_from_array([0.0, 0.0, 0.0, Real::NAN, 0.0, 0.0, 1.0]).is_none());
    assert!(Se3::try_from_array([Real::INFINITY, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]).is_none());
    assert!(Se3::try_from_array([0.0, 0.0, 0.0, Real::INFINITY, 0.0, 0.0, 0.0]).is_none());
    // Huge and tiny finite quaternions normalise without overflow or underflow.
    let big = Se3::try_from_array([0.0, 0.0, 0.0, Real::MAX, Real::MAX, 0.0, 0.0]).unwrap();
    assert!(big.is_valid(4.0 * Real::EPSILON));
    let tiny = Real::MIN_POSITIVE * Real::EPSILON;
    let small = Se3::try_from_array([0.0, 0.0, 0.0, 0.0, 0.0, tiny, 0.0]).unwrap();
    assert_eq!(small.quaternion(), GlamQuat::from_xyzw(0.0, 1.0, 0.0, 0.0));
    // normalize / is_valid
    let bad = Se3 {
        t: Vec3::ONE,
        rot: UnitQuat {
            q: GlamQuat::from_xyzw(0.0, 0.0, 0.6, 0.8) * 3.0,
        },
    };
    assert!(!bad.is_valid(1e-3));
    assert!(bad.normalize().is_valid(TOL));
    let zero = Se3 {
        t: Vec3::ONE,
        rot: UnitQuat {
            q: GlamQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        },
    };
    // A zero quaternion cannot be normalised: NaN, never the identity.
    let n = zero.normalize();
    assert_eq!(n.translation(), Vec3::ONE);
    assert!(n.quaternion().is_nan() && !n.is_valid(1.0));
    // Twist arrays
    let z = Twist::from_array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(z.v, Vec3::new(1.0, 2.0, 3.0));
    assert_eq!(z.w, Vec3::new(4.0, 5.0, 6.0));
    assert_eq!(z.to_array(), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(Twist::from_hat(z.hat()), z);
    assert_eq!((z + z - z) * 2.0, 2.0 * z);
}

// --- Jacobians ------------------------------------------------------------------------------------

/// Central finite differences of `δ ↦ minus(Exp(ζ + δ), Exp(ζ))`.
fn fd_jacobian(z: Twist, h: Real, left: bool) -> Mat6 {
    let g0 = Se3::exp(z);
    let mut m = Mat6::ZERO;
    for i in 0..6 {
        let mut e = [0.0; 6];
        e[i] = h;
        let d = Twist::from_array(e);
        let (gp, gm) = (Se3::exp(z + d), Se3::exp(z - d));
        let (p, q) = if left {
            (gp.lminus(g0), gm.lminus(g0))
        } else {
            (gp.rminus(g0), gm.rminus(g0))
        };
        let col = ((p - q) * (0.5 / h)).to_array();
        for (r, c) in col.iter().enumerate() {
            m.0[r][i] = *c;
        }
    }
    m
}

fn jacobian_twists(rng: &mut StdRng) -> Vec<Twist> {
    let mut out = Vec::new();
    for th in [
        0.0,
        1e-9,
        1e-6,
        1e-3,
        0.3,
        0.7,
        0.99,
        1.01,
        2.0,
        3.0,
        consts::PI - 1e-3,
    ] {
        for _ in 0..4 {
            out.push(Twist::new(random_vec(rng, 2.0), random_unit(rng) * th));
        }
    }
    out.push(Twist::new(
        Vec3::new(0.5, -1.0, 2.0),
        Vec3::new(30.0, 5.0, -1.0) * 0.1,
    ));
    out.push(Twist::new(
        Vec3::new(0.5, -1.0, 2.0),
        Vec3::new(30.0, 5.0, -1.0),
    ));
    out
}

#[test]
fn jacobians_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(11);
    // Measured: 9e-6 (f32), 9e-12 (f64).
    let (h, tol): (Real, Real) = if F32 { (5e-3, 5e-5) } else { (1e-5, 1e-9) };
    let mut worst: Real = 0.0;
    for z in jacobian_twists(&mut rng) {
        let scale = (1.0 + z.v.length()) * (1.0 + z.angle()).powi(2);
        let el = fd_jacobian(z, h, true).max_abs_diff(z.left_jacobian()) / scale;
        let er = fd_jacobian(z, h, false).max_abs_diff(z.right_jacobian()) / scale;
        worst = worst.max(el).max(er);
        assert!(el <= tol && er <= tol, "{z:?}: left {el:e} right {er:e}");
    }
    assert!(worst > 0.0);
}

#[test]
fn jacobian_small_angle_blocks() {
    // At ω = 0: J_l = [[I, ½v̂], [0, I]] exactly; J_r = [[I, −½v̂], [0, I]].
    let z = Twist::new(Vec3::new(1.0, -2.0, 3.0), Vec3::ZERO);
    let jl = z.left_jacobian();
    let vh = rodrigues::hat(z.v);
    assert_eq!(
        jl,
        Mat6::from_blocks(Mat3::IDENTITY, vh * 0.5, Mat3::ZERO, Mat3::IDENTITY)
    );
    let jr = z.right_jacobian();
    assert_eq!(
        jr,
        Mat6::from_blocks(Mat3::IDENTITY, vh * -0.5, Mat3::ZERO, Mat3::IDENTITY)
    );
    assert_eq!(q_matrix(z.v, Vec3::ZERO), vh * 0.5);
}

/// The series coefficients against their closed forms, evaluated in f64 where the closed form
/// is accurate (θ ∈ [0.5, 1): relative error of the closed form below 1e-12 there), and
/// their exact values at 0.
#[test]
fn q_series_coefficients_match_closed_forms() {
    assert_eq!(q_coefficient_2(0.0), 1.0 / 24.0);
    assert_eq!(q_coefficient_3(0.0), 1.0 / 120.0);
    let c2 = |t: f64| (t * t + 2.0 * t.cos() - 2.0) / (2.0 * t.powi(4));
    let c3 = |t: f64| (2.0 * t - 3.0 * t.sin() + t * t.cos()) / (2.0 * t.powi(5));
    let rel = if F32 { 1e-6 } else { 1e-11 };
    for th in [0.5, 0.6, 0.75, 0.9, 0.999_999] {
        let thr = th as Real;
        let t = thr as f64;
        let e2 = ((q_coefficient_2(thr) as f64 - c2(t)) / c2(t)).abs();
        let e3 = ((q_coefficient_3(thr) as f64 - c3(t)) / c3(t)).abs();
        assert!(e2 <= rel && e3 <= rel, "θ = {th}: {e2:e} {e3:e}");
    }
    // Continuity across the switch.
    let below = SERIES_THETA_Q * (1.0 - 4.0 * Real::EPSILON);
    let rel_r: Real = if F32 { 1e-5 } else { 1e-12 };
    assert!((q_coefficient_2(below) - q_coefficient_2(SERIES_THETA_Q)).abs() <= rel_r / 24.0);
    assert!((q_coefficient_3(below) - q_coefficient_3(SERIES_THETA_Q)).abs() <= rel_r / 120.0);
    // Leading behaviour with the derived signs: c2 ≈ 1/24 − θ²/720, c3 ≈ 1/120 − θ²/2520.
    let th: Real = 1e-2;
    let t2 = th * th;
    assert!((q_coefficient_2(th) - (1.0 / 24.0 - t2 / 720.0)).abs() <= 1e-10 + Real::EPSILON);
    assert!((q_coefficient_3(th) - (1.0 / 120.0 - t2 / 2520.0)).abs() <= 1e-10 + Real::EPSILON);
}

#[test]
fn jacobians_times_inverses_are_identity() {
    let mut rng = StdRng::seed_from_u64(12);
    let tol = if F32 { 1e-5 } else { 1e-12 };
    for z in jacobian_twists(&mut rng)
        .into_iter()
        .filter(|z| z.angle() < 3.2)
    {
        let scale = (1.0 + z.v.length()) * (1.0 + z.angle()).powi(2);
        let l = z.left_jacobian() * z.left_jacobian_inverse();
        let r = z.right_jacobian() * z.right_jacobian_inverse();
        assert!(l.max_abs_diff(Mat6::IDENTITY) <= tol * scale, "{z:?}");
        assert!(r.max_abs_diff(Mat6::IDENTITY) <= tol * scale, "{z:?}");
        let li = z.left_jacobian().inverse().unwrap();
        assert!(
            li.max_abs_diff(z.left_jacobian_inverse()) <= tol * scale,
            "{z:?}"
        );
    }
}

#[test]
fn left_and_right_jacobians_are_related_by_the_adjoint() {
    // J_l(ζ) = Ad(Exp ζ) J_r(ζ)
    let mut rng = StdRng::seed_from_u64(13);
    let tol = if F32 { 1e-5 } else { 1e-12 };
    for z in jacobian_twists(&mut rng) {
        let scale = (1.0 + z.v.length()).powi(2) * (1.0 + z.angle()).powi(2);
        let lhs = z.left_jacobian();
        let rhs = Se3::exp(z).adjoint() * z.right_jacobian();
        assert!(lhs.max_abs_diff(rhs) <= tol * scale, "{z:?}");
    }
}

// --- dynamics, interpolation, random ---------------------------------------------------------

#[test]
fn velocity_of_point_matches_finite_difference() {
    let mut rng = StdRng::seed_from_u64(14);
    let (h, tol): (Real, Real) = if F32 { (5e-3, 2e-4) } else { (1e-5, 1e-8) };
    for z in random_twists(&mut rng, 50) {
        let s_b = random_vec(&mut rng, 3.0);
        let t0: Real = 0.7;
        let s = |t: Real| Se3::exp(z * t).act(s_b);
        let fd = (s(t0 + h) - s(t0 - h)) / (2.0 * h);
        let v = z.velocity_of_point(s(t0));
        let scale = (1.0 + z.v.length() + z.angle() * (1.0 + s_b.length())).powi(2);
        assert!((fd - v).length() <= tol * scale, "{z:?}");
    }
}

#[test]
fn integration_steps() {
    let mut rng = StdRng::seed_from_u64(15);
    let s = 40.0 * TOL;
    for z in random_twists(&mut rng, 50) {
        let g = Se3::random(&mut rng, 3.0);
        let dt: Real = 0.1;
        assert_eq!(g.integrate_world(z, dt), Se3::exp(z * dt) * g);
        assert_eq!(g.integrate_body(z, dt), g * Se3::exp(z * dt));
        // A body twist ζ_B is the world twist Ad_g ζ_B.
        let wb = g.integrate_body(z, dt);
        let ww = g.integrate_world(g.adjoint_act(z), dt);
        assert!(pose_err(wb, ww) <= s * (1.0 + z.v.length()));
        // ġ = ζ̂ g at t = 0 (first order).
        let h: Real = if F32 { 1e-2 } else { 1e-6 };
        let gp = g.integrate_world(z, h).to_matrix();
        let gm = g.integrate_world(z, -h).to_matrix();
        let d = (gp - gm) * (0.5 / h) - z.hat() * g.to_matrix();
        let tol = if F32 { 1e-3 } else { 1e-8 };
        assert!(
            d.abs().to_cols_array().iter().all(|x| *x <= tol * 30.0),
            "{z:?}"
        );
    }
}

#[test]
fn interpolation_is_geodesic() {
    let mut rng = StdRng::seed_from_u64(16);
    let s = 40.0 * TOL;
    for _ in 0..50 {
        let a = Se3::random(&mut rng, 3.0);
        let b = Se3::random(&mut rng, 3.0);
        assert!(pose_err(a.interpolate(b, 0.0), a) <= s);
        if b.ominus(a).log().angle() < consts::PI - 1e-3 {
            assert!(pose_err(a.interpolate(b, 1.0), b) <= s * 10.0);
            let m = a.interpolate(b, 0.5);
            // Equal steps of one constant body twist.
            assert!(twist_err(m.ominus(a).log(), b.ominus(m).log()) <= s * 10.0);
            assert!((a.angle_to(m) - 0.5 * a.angle_to(b)).abs() <= s * 10.0);
        }
    }
}

#[test]
fn random_rotations_are_haar() {
    let mut rng = StdRng::seed_from_u64(17);
    let n = 20_000;
    let (mut tr, mut r00sq, mut max_t): (f64, f64, Real) = (0.0, 0.0, 0.0);
    for _ in 0..n {
        let g = Se3::random(&mut rng, 2.0);
        assert!(g.is_valid(4.0 * Real::EPSILON));
        let r = g.rotation_matrix();
        tr += (r.x_axis.x + r.y_axis.y + r.z_axis.z) as f64;
        r00sq += (r.x_axis.x * r.x_axis.x) as f64;
        max_t = max_t.max(g.t.abs().max_element());
    }
    // Haar: E[tr R] = 0 (std 1), E[r00²] = 1/3 (std ≈ 0.3).
    assert!((tr / n as f64).abs() < 0.03, "mean trace {}", tr / n as f64);
    assert!((r00sq / n as f64 - 1.0 / 3.0).abs() < 0.01);
    assert!(max_t <= 2.0 && max_t > 1.9);
}
