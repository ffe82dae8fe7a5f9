//! One generic group-law suite (in the manner of Sophus' and manif's common testers), run for
//! every group — `So2`, `Se2`, `So3`, `UnitQuat`, `Se3`, `Se3Mat` — in both widths.
//!
//! A test-local trait [`LieGroup`] adapts each concrete type to one uniform interface whose
//! matrices are dense `f64` ([`common::Dense`]); every law is then written once, generically,
//! and checked over curated examples (identity, θ = 1e-12, 1e-8, 1e-4, π/2, π − 1e-6, π, 180°
//! about each axis, large tangents, gimbal lock) and over proptest-generated elements and
//! tangents (fixed seed, no failure persistence).
//!
//! ## Tolerances
//! `TOL` is the project's round-trip bound, 1e-12 in f64 and 2e-6 in f32. Every comparison is
//! `err ≤ TOL · (1 + s)`, where `s` is the sum of the magnitudes of the operands: `‖p‖` of each
//! pose's translation and `‖τ‖` of each tangent. Why: an absolute error of a composition or an
//! action grows with the translations it carries (`R p` rounds to `‖p‖ ε`), and `sin θ`, `cos θ`
//! of a large angle, and the `J(ω) v` of an exponential, carry an error proportional to `θ` and
//! to `‖v‖`. No other factor is used anywhere, except for the Jacobian checks, which are
//! first-order statements with a residual bounded by `C h² (1 + ‖τ‖)²` (see `check_jacobians`).
//! The worst ratio err/bound per property is printed (`--nocapture`).

// `x as f64` is a no-op in the f64 instantiation.
#![allow(clippy::unnecessary_cast)]

mod common;

use common::{Dense, expm, norm, vdist};
use proptest::collection::vec as pvec;
use proptest::test_runner::{Config as ProptestConfig, RngSeed, TestCaseError, TestRunner};
use std::collections::BTreeMap;
use std::f64::consts::{FRAC_PI_2, PI};

// ---------------------------------------------------------------------------------------------
// The uniform interface
// ---------------------------------------------------------------------------------------------

/// One Lie group, seen through dense `f64` matrices and `f64` coordinate vectors.
trait LieGroup: Copy + core::fmt::Debug {
    /// The tangent type.
    type T: Copy + core::fmt::Debug;
    /// For messages.
    const NAME: &'static str;
    /// Degrees of freedom (tangent dimension).
    const DOF: usize;
    /// Size of the dense matrix representation (2 for SO(2), 3 for SE(2) and SO(3), 4 for SE(3)).
    const N: usize;
    /// Whether the matrix is homogeneous (points act as `[p; 1]`).
    const HOMOGENEOUS: bool;
    /// Machine epsilon of the width.
    const EPS: f64;
    /// The round-trip bound of the width.
    const TOL: f64;
    /// Scale of each tangent component for generated tangents (rotation: ~1.3π; translation: 10).
    const SCALES: &'static [f64];

    fn identity() -> Self;
    fn compose(&self, o: &Self) -> Self;
    fn inverse(&self) -> Self;
    fn exp(t: Self::T) -> Self;
    fn log(&self) -> Self::T;
    fn act(&self, p: &[f64]) -> Vec<f64>;
    fn matrix(&self) -> Dense;
    fn hat(t: Self::T) -> Dense;
    fn vee(m: &Dense) -> Self::T;
    fn tvec(t: Self::T) -> Vec<f64>;
    fn tfrom(v: &[f64]) -> Self::T;
    fn adjoint(&self) -> Dense;
    fn ad(t: Self::T) -> Dense;
    fn bracket(a: Self::T, b: Self::T) -> Self::T;
    fn rplus(&self, t: Self::T) -> Self;
    fn rminus(&self, o: &Self) -> Self::T;
    fn lplus(&self, t: Self::T) -> Self;
    fn lminus(&self, o: &Self) -> Self::T;
    fn ominus(&self, o: &Self) -> Self;
    fn interpolate(&self, o: &Self, t: f64) -> Self;
    fn is_valid(&self, tol: f64) -> bool;
    /// The translation magnitude (0 for rotation groups), for tolerance scaling.
    fn tscale(&self) -> f64;
    /// The rotation angle of a tangent (its injectivity domain is θ < π).
    fn angle(t: Self::T) -> f64;
    /// `[J_l, J_l⁻¹, J_r, J_r⁻¹]` where the group provides them.
    fn jacobians(_t: Self::T) -> Option<[Dense; 4]> {
        None
    }
    fn example_tangents() -> Vec<(String, Self::T)>;
    fn example_elements() -> Vec<(String, Self)>;
}

// ---------------------------------------------------------------------------------------------
// Bookkeeping
// ---------------------------------------------------------------------------------------------

/// Collects failures and the worst err/bound ratio of each property.
#[derive(Default)]
struct Ctx {
    fails: Vec<String>,
    worst: BTreeMap<&'static str, f64>,
}

impl Ctx {
    fn check(&mut self, prop: &'static str, err: f64, bound: f64, what: impl FnOnce() -> String) {
        let ratio = if err.is_nan() {
            f64::INFINITY
        } else {
            err / bound
        };
        let w = self.worst.entry(prop).or_insert(0.0);
        if ratio > *w {
            *w = ratio;
        }
        if err.is_nan() || err > bound {
            self.fails.push(format!(
                "{prop}: err {err:.3e} > bound {bound:.3e} at {}",
                what()
            ));
        }
    }

    fn truth(&mut self, prop: &'static str, ok: bool, what: impl FnOnce() -> String) {
        self.worst.entry(prop).or_insert(0.0);
        if !ok {
            self.fails.push(format!("{prop}: false at {}", what()));
        }
    }

    fn finish(self, label: &str) {
        eprintln!("== {label}: worst err/bound per property");
        for (k, v) in &self.worst {
            eprintln!("   {k:<34} {v:.2e}");
        }
        if !self.fails.is_empty() {
            let n = self.fails.len();
            let shown: Vec<_> = self.fails.into_iter().take(40).collect();
            panic!("{label}: {n} failures:\n{}", shown.join("\n"));
        }
    }
}

fn tol<G: LieGroup>(s: f64) -> f64 {
    G::TOL * (1.0 + s)
}

fn tnorm<G: LieGroup>(t: G::T) -> f64 {
    norm(&G::tvec(t))
}

fn tadd<G: LieGroup>(a: G::T, b: G::T, alpha: f64, beta: f64) -> G::T {
    let (x, y) = (G::tvec(a), G::tvec(b));
    G::tfrom(
        &x.iter()
            .zip(&y)
            .map(|(x, y)| alpha * x + beta * y)
            .collect::<Vec<_>>(),
    )
}

fn mdist<G: LieGroup>(a: &G, b: &G) -> f64 {
    a.matrix().dist(&b.matrix())
}

/// The geodesic distance `‖Log(a⁻¹ b)‖` (ω and −ω at π give the same number).
fn geodesic<G: LieGroup>(a: &G, b: &G) -> f64 {
    tnorm::<G>(a.inverse().compose(b).log())
}

/// A dense `DOF × DOF` matrix times a tangent.
fn dmul<G: LieGroup>(m: &Dense, t: G::T) -> G::T {
    G::tfrom(&m.mul_vec(&G::tvec(t)))
}

/// Test points of the acting space.
fn points<G: LieGroup>() -> Vec<Vec<f64>> {
    let d = if G::HOMOGENEOUS { G::N - 1 } else { G::N };
    let base = [
        [1.0, 0.0, 0.0],
        [0.3, -2.0, 0.7],
        [-10.0, 4.0, 6.0],
        [0.0, 0.0, 0.0],
    ];
    base.iter().map(|p| p[..d].to_vec()).collect()
}

// ---------------------------------------------------------------------------------------------
// The laws
// ---------------------------------------------------------------------------------------------

/// The example lists are non-empty and free of duplicates: elements are duplicates when their
/// matrices agree to 1e-14 (only in f64, where that is far above rounding) or exactly; tangents
/// when their components are equal.
fn check_examples<G: LieGroup>(ctx: &mut Ctx) {
    let el = G::example_elements();
    let ta = G::example_tangents();
    ctx.truth("examples non-empty", el.len() >= 5 && ta.len() >= 5, || {
        format!("{} elements, {} tangents", el.len(), ta.len())
    });
    let dup_tol = if G::EPS < 1e-10 { 1e-14 } else { 0.0 };
    for i in 0..el.len() {
        for j in i + 1..el.len() {
            let d = mdist(&el[i].1, &el[j].1);
            ctx.truth("no duplicate elements", d > dup_tol, || {
                format!("{} == {} (matrix distance {d:e})", el[i].0, el[j].0)
            });
        }
    }
    for i in 0..ta.len() {
        for j in i + 1..ta.len() {
            ctx.truth(
                "no duplicate tangents",
                G::tvec(ta[i].1) != G::tvec(ta[j].1),
                || format!("{} == {}", ta[i].0, ta[j].0),
            );
        }
    }
}

/// The laws of one element.
fn check_element<G: LieGroup>(ctx: &mut Ctx, name: &str, a: &G) {
    let s = a.tscale();
    let e = G::identity();
    let ai = a.inverse();
    let vtol = 4.0 * G::TOL;
    ctx.truth("closure (valid)", a.is_valid(vtol), || name.into());
    ctx.truth("closure inverse", ai.is_valid(vtol), || name.into());
    ctx.check(
        "identity left",
        mdist(&e.compose(a), a),
        tol::<G>(s),
        || name.into(),
    );
    ctx.check(
        "identity right",
        mdist(&a.compose(&e), a),
        tol::<G>(s),
        || name.into(),
    );
    ctx.check(
        "inverse right",
        mdist(&a.compose(&ai), &e),
        tol::<G>(s),
        || name.into(),
    );
    ctx.check(
        "inverse left",
        mdist(&ai.compose(a), &e),
        tol::<G>(s),
        || name.into(),
    );
    ctx.check(
        "inverse involution",
        mdist(&ai.inverse(), a),
        tol::<G>(s),
        || name.into(),
    );
    let id_m = Dense::identity(G::N);
    ctx.check(
        "inverse = matrix inverse",
        a.matrix().mul(&ai.matrix()).dist(&id_m),
        tol::<G>(s),
        || name.into(),
    );
    // exp∘log: compared as matrices and by geodesic distance.
    let l = a.log();
    let b = G::exp(l);
    ctx.truth("closure exp", b.is_valid(vtol), || name.into());
    ctx.check("exp(log g) = g", mdist(&b, a), tol::<G>(s), || name.into());
    ctx.check("exp(log g) geodesic", geodesic(&b, a), tol::<G>(s), || {
        name.into()
    });
    ctx.truth(
        "log angle in [0, π]",
        G::angle(l) <= PI + 4.0 * G::EPS,
        || format!("{name}: θ = {}", G::angle(l)),
    );
    // act agrees with the (homogeneous) matrix.
    let m = a.matrix();
    for p in points::<G>() {
        let mut ph = p.clone();
        if G::HOMOGENEOUS {
            ph.push(1.0);
        }
        let want = m.mul_vec(&ph);
        let got = a.act(&p);
        ctx.check(
            "act = matrix",
            vdist(&got, &want[..p.len()]),
            tol::<G>(s + norm(&p)),
            || format!("{name}, p = {p:?}"),
        );
    }
    // Adjoint through the dense matrices, for every basis tangent and the examples.
    let adj = a.adjoint();
    let mut taus: Vec<G::T> = (0..G::DOF)
        .map(|i| G::tfrom(&(0..G::DOF).map(|j| f64::from(i == j)).collect::<Vec<_>>()))
        .collect();
    taus.extend(G::example_tangents().into_iter().map(|(_, t)| t).take(6));
    for z in taus {
        let zs = tnorm::<G>(z);
        let want = m.mul(&G::hat(z)).mul(&ai.matrix());
        let got = G::hat(dmul::<G>(&adj, z));
        ctx.check(
            "Ad ζ = (g ζ^ g⁻¹)∨",
            got.dist(&want),
            tol::<G>(zs * (1.0 + s)),
            || format!("{name}, ζ = {z:?}"),
        );
        let lhs = G::exp(dmul::<G>(&adj, z));
        let rhs = a.compose(&G::exp(z)).compose(&ai);
        ctx.check(
            "exp(Ad ζ) = g exp(ζ) g⁻¹",
            mdist(&lhs, &rhs),
            tol::<G>((zs + 1.0) * (1.0 + s)),
            || format!("{name}, ζ = {z:?}"),
        );
    }
}

/// The laws of a pair of elements.
fn check_pair<G: LieGroup>(ctx: &mut Ctx, na: &str, a: &G, nb: &str, b: &G) {
    let s = a.tscale() + b.tscale();
    let what = || format!("a = {na}, b = {nb}");
    let ab = a.compose(b);
    ctx.truth("closure compose", ab.is_valid(8.0 * G::TOL), what);
    ctx.check(
        "compose = matrix product",
        ab.matrix().dist(&a.matrix().mul(&b.matrix())),
        tol::<G>(s),
        what,
    );
    ctx.check(
        "(ab)⁻¹ = b⁻¹a⁻¹",
        mdist(&ab.inverse(), &b.inverse().compose(&a.inverse())),
        tol::<G>(s),
        what,
    );
    ctx.check(
        "ominus: b ⊖ a = a⁻¹b",
        mdist(&b.ominus(a), &a.inverse().compose(b)),
        tol::<G>(s),
        what,
    );
    // rplus/rminus and lplus/lminus, element side: a ⊕ (b ⊖ a) = b.
    let r = b.rminus(a);
    ctx.check(
        "a.rplus(b.rminus(a)) = b",
        mdist(&a.rplus(r), b),
        tol::<G>(2.0 * s),
        what,
    );
    let l = b.lminus(a);
    ctx.check(
        "a.lplus(b.lminus(a)) = b",
        mdist(&a.lplus(l), b),
        tol::<G>(2.0 * s),
        what,
    );
    ctx.check(
        "rminus = log(a⁻¹b)",
        vdist(&G::tvec(r), &G::tvec(b.ominus(a).log())),
        tol::<G>(s),
        what,
    );
    // interpolate: endpoints.
    ctx.check(
        "interpolate t=0",
        mdist(&a.interpolate(b, 0.0), a),
        tol::<G>(s),
        what,
    );
    ctx.check(
        "interpolate t=1",
        mdist(&a.interpolate(b, 1.0), b),
        tol::<G>(2.0 * s),
        what,
    );
    let mid = a.interpolate(b, 0.5);
    ctx.check(
        "interpolate midpoint",
        (geodesic(a, &mid) - geodesic(&mid, b)).abs(),
        tol::<G>(2.0 * s),
        what,
    );
}

fn check_triple<G: LieGroup>(ctx: &mut Ctx, names: [&str; 3], a: &G, b: &G, c: &G) {
    let s = a.tscale() + b.tscale() + c.tscale();
    ctx.check(
        "associativity",
        mdist(&a.compose(b).compose(c), &a.compose(&b.compose(c))),
        tol::<G>(s),
        || format!("{names:?}"),
    );
}

/// The laws of one tangent.
fn check_tangent<G: LieGroup>(ctx: &mut Ctx, name: &str, t: G::T) {
    let s = tnorm::<G>(t);
    let g = G::exp(t);
    ctx.truth("closure exp", g.is_valid(4.0 * G::TOL), || name.into());
    // exp equals the reference matrix exponential of the dense hat.
    ctx.check(
        "exp = expm(hat)",
        g.matrix().dist(&expm(&G::hat(t))),
        tol::<G>(s),
        || name.into(),
    );
    // vee∘hat.
    ctx.check(
        "vee(hat τ) = τ",
        vdist(&G::tvec(G::vee(&G::hat(t))), &G::tvec(t)),
        tol::<G>(s),
        || name.into(),
    );
    // log∘exp: inside the injectivity domain the tangent comes back; on or beyond θ = π only
    // the element (ω and −ω at π are one rotation).
    let l = G::exp(t).log();
    if G::angle(t) < PI - 4.0 * G::EPS {
        ctx.check(
            "log(exp τ) = τ (θ < π)",
            vdist(&G::tvec(l), &G::tvec(t)),
            tol::<G>(s),
            || name.into(),
        );
    } else {
        ctx.check(
            "exp(log(exp τ)) = exp τ (θ ≥ π)",
            mdist(&G::exp(l), &g),
            tol::<G>(s),
            || name.into(),
        );
    }
    // rplus/rminus, tangent side, from a fixed base element.
    if G::angle(t) < PI - 4.0 * G::EPS {
        for (bn, base) in G::example_elements().into_iter().take(4) {
            let sb = s + base.tscale();
            ctx.check(
                "a.rplus(τ).rminus(a) = τ",
                vdist(&G::tvec(base.rplus(t).rminus(&base)), &G::tvec(t)),
                tol::<G>(2.0 * sb),
                || format!("{name}, a = {bn}"),
            );
            ctx.check(
                "a.lplus(τ).lminus(a) = τ",
                vdist(&G::tvec(base.lplus(t).lminus(&base)), &G::tvec(t)),
                tol::<G>(2.0 * sb),
                || format!("{name}, a = {bn}"),
            );
        }
    }
    check_jacobians::<G>(ctx, name, t);
}

/// `exp(τ + δ) ≈ exp(J_l δ) exp(τ) ≈ exp(τ) exp(J_r δ)` to second order, and `J J⁻¹ = I`.
///
/// With `h = ‖δ‖` (1e-6 in f64, 1e-3 in f32) the residual of a correct Jacobian is
/// `O(h²(1 + ‖τ‖)²)`; the bound is `4 h² (1 + ‖τ‖)² + 16 ε (1 + ‖τ‖)` (ε the machine epsilon).
/// A wrong Jacobian leaves an `O(h)` residual: in f64 the identity in place of `J` must do
/// at least 10× worse whenever `J` differs from `I` by more than 1e-3.
fn check_jacobians<G: LieGroup>(ctx: &mut Ctx, name: &str, t: G::T) {
    let Some([jl, jli, jr, jri]) = G::jacobians(t) else {
        return;
    };
    let s = tnorm::<G>(t);
    let th = G::angle(t);
    let id = Dense::identity(G::DOF);
    // J J⁻¹ = I where J is invertible (away from θ = 2πk).
    if th < 1.0 || (0.5 * th).sin().abs() > 0.2 {
        let c = 1.0 + s * s;
        ctx.check(
            "J_l J_l⁻¹ = I",
            jl.mul(&jli).dist(&id),
            tol::<G>(c),
            || name.into(),
        );
        ctx.check(
            "J_r J_r⁻¹ = I",
            jr.mul(&jri).dist(&id),
            tol::<G>(c),
            || name.into(),
        );
    }
    let h = if G::EPS < 1e-10 { 1e-6 } else { 1e-3 };
    let bound = 4.0 * h * h * (1.0 + s) * (1.0 + s) + 16.0 * G::EPS * (1.0 + s);
    let g = G::exp(t);
    let (mut worst_l, mut worst_r, mut worst_il, mut worst_ir) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for i in 0..G::DOF {
        for sign in [1.0, -1.0] {
            let d: Vec<f64> = (0..G::DOF)
                .map(|j| {
                    if i == j {
                        sign * h
                    } else {
                        0.3 * h * (j as f64 - 1.5) / G::DOF as f64
                    }
                })
                .collect();
            let dt = G::tfrom(&d);
            let moved = G::exp(tadd::<G>(t, dt, 1.0, 1.0));
            let lhs_l = G::exp(dmul::<G>(&jl, dt)).compose(&g);
            let lhs_r = g.compose(&G::exp(dmul::<G>(&jr, dt)));
            worst_l = worst_l.max(mdist(&moved, &lhs_l));
            worst_r = worst_r.max(mdist(&moved, &lhs_r));
            worst_il = worst_il.max(mdist(&moved, &G::exp(dt).compose(&g)));
            worst_ir = worst_ir.max(mdist(&moved, &g.compose(&G::exp(dt))));
        }
    }
    ctx.check("exp(τ+δ) = exp(J_l δ) exp(τ)", worst_l, bound, || {
        name.into()
    });
    ctx.check("exp(τ+δ) = exp(τ) exp(J_r δ)", worst_r, bound, || {
        name.into()
    });
    if G::EPS < 1e-10 {
        if jl.dist(&id) > 1e-3 {
            ctx.truth("J_l has teeth", worst_il > 10.0 * worst_l, || {
                format!("{name}: with I {worst_il:e}, with J_l {worst_l:e}")
            });
        }
        if jr.dist(&id) > 1e-3 {
            ctx.truth("J_r has teeth", worst_ir > 10.0 * worst_r, || {
                format!("{name}: with I {worst_ir:e}, with J_r {worst_r:e}")
            });
        }
    }
}

/// The laws of a pair of tangents: hat is linear, ad and the bracket are the commutator.
fn check_tangent_pair<G: LieGroup>(ctx: &mut Ctx, na: &str, a: G::T, nb: &str, b: G::T) {
    let (sa, sb) = (tnorm::<G>(a), tnorm::<G>(b));
    let what = || format!("ζ₁ = {na}, ζ₂ = {nb}");
    let (ha, hb) = (G::hat(a), G::hat(b));
    let lin = G::hat(tadd::<G>(a, b, 2.0, -0.5));
    ctx.check(
        "hat linear",
        lin.dist(&ha.scale(2.0).add(&hb.scale(-0.5))),
        tol::<G>(sa + sb),
        what,
    );
    let comm = ha.commutator(&hb);
    let s2 = (1.0 + sa) * (1.0 + sb);
    ctx.check(
        "ad ζ₁ ζ₂ = [ζ̂₁, ζ̂₂]",
        G::hat(dmul::<G>(&G::ad(a), b)).dist(&comm),
        tol::<G>(s2),
        what,
    );
    ctx.check(
        "bracket = [ζ̂₁, ζ̂₂]",
        G::hat(G::bracket(a, b)).dist(&comm),
        tol::<G>(s2),
        what,
    );
}

/// Every law over the curated examples.
fn curated<G: LieGroup>(width: &str) {
    let label = &format!("{width} {} curated", G::NAME);
    let mut ctx = Ctx::default();
    check_examples::<G>(&mut ctx);
    let el = G::example_elements();
    let ta = G::example_tangents();
    for (n, a) in &el {
        check_element(&mut ctx, n, a);
    }
    for (na, a) in &el {
        for (nb, b) in &el {
            check_pair(&mut ctx, na, a, nb, b);
        }
    }
    // Associativity over a stride of the triples (every element appears in every slot).
    let k = el.len();
    for i in 0..k {
        for j in 0..k {
            let c = (i * 7 + j * 3 + 1) % k;
            check_triple(
                &mut ctx,
                [&el[i].0, &el[j].0, &el[c].0],
                &el[i].1,
                &el[j].1,
                &el[c].1,
            );
        }
    }
    for (n, t) in &ta {
        check_tangent::<G>(&mut ctx, n, *t);
    }
    for (na, a) in &ta {
        for (nb, b) in &ta {
            check_tangent_pair::<G>(&mut ctx, na, *a, nb, *b);
        }
    }
    ctx.finish(label);
}

/// Every law over proptest-generated elements and tangents (256 cases, fixed seed).
fn generated<G: LieGroup>(width: &str) {
    let label = &format!("{width} {} generated", G::NAME);
    let config = ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(0x5167_0001),
        failure_persistence: None,
        ..ProptestConfig::default()
    };
    let mut runner = TestRunner::new(config);
    let v = || pvec(-1.0f64..1.0, G::DOF);
    let strategy = (v(), v(), v());
    let worst = std::cell::RefCell::new(BTreeMap::<&'static str, f64>::new());
    let scaled = |x: &[f64]| {
        G::tfrom(
            &x.iter()
                .zip(G::SCALES)
                .map(|(x, s)| x * s)
                .collect::<Vec<_>>(),
        )
    };
    let result = runner.run(&strategy, |(x, y, z)| {
        let mut ctx = Ctx::default();
        let (tx, ty, tz) = (scaled(&x), scaled(&y), scaled(&z));
        let (a, b, c) = (G::exp(tx), G::exp(ty), G::exp(tz));
        check_element(&mut ctx, "a", &a);
        check_pair(&mut ctx, "a", &a, "b", &b);
        check_triple(&mut ctx, ["a", "b", "c"], &a, &b, &c);
        check_tangent::<G>(&mut ctx, &format!("{tx:?}"), tx);
        // Smaller tangents, scaled by 10^(−8|x₀|), where the series branches are taken.
        let small = tadd::<G>(ty, ty, 10f64.powf(-8.0 * x[0].abs()), 0.0);
        check_tangent::<G>(&mut ctx, &format!("{small:?}"), small);
        check_tangent_pair::<G>(&mut ctx, "x", tx, "y", ty);
        let mut w = worst.borrow_mut();
        for (k, v) in &ctx.worst {
            let e = w.entry(k).or_insert(0.0);
            *e = e.max(*v);
        }
        if ctx.fails.is_empty() {
            Ok(())
        } else {
            Err(TestCaseError::fail(ctx.fails.join("\n")))
        }
    });
    let ctx = Ctx {
        fails: result
            .err()
            .map(|e| vec![e.to_string()])
            .unwrap_or_default(),
        worst: worst.into_inner(),
    };
    ctx.finish(label);
}

// ---------------------------------------------------------------------------------------------
// Curated fixtures, in f64, shared by both widths
// ---------------------------------------------------------------------------------------------

/// The edge angles, plus one angle inside each series band of the library (its series switch at
/// 1e-3, 0.25, 0.5 and 1).
const EDGE_ANGLES: [(&str, f64); 11] = [
    ("θ=1e-12", 1e-12),
    ("θ=1e-8", 1e-8),
    ("θ=1e-4", 1e-4),
    ("θ=0.01", 0.01),
    ("θ=0.2", 0.2),
    ("θ=0.4", 0.4),
    ("θ=0.7", 0.7),
    ("θ=π/2", FRAC_PI_2),
    ("θ=π-1e-6", PI - 1e-6),
    ("θ=π", PI),
    ("θ=1", 1.0),
];

/// Rotation vectors: the edge angles about varied axes, 180° about each axis, −π about x (a
/// distinct tangent, the same rotation as +π), beyond π, and the large ω = (30, 5, −1).
fn rotation_vectors() -> Vec<(String, [f64; 3])> {
    let axes = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.6, 0.0, 0.8],
        [0.0, 0.0, 1.0],
        [1.0, 2.0, 3.0],
        [-1.0, 1.0, 1.0],
        [0.0, -0.6, 0.8],
    ];
    let mut out = vec![("ω=0".to_string(), [0.0; 3])];
    for (k, (n, th)) in EDGE_ANGLES.iter().enumerate() {
        let a = axes[k % axes.len()];
        let l = norm(&a);
        out.push((format!("{n} about {a:?}"), a.map(|x| x / l * th)));
    }
    out.push(("π about x".into(), [PI, 0.0, 0.0]));
    out.push(("π about y".into(), [0.0, PI, 0.0]));
    out.push(("-π about x".into(), [-PI, 0.0, 0.0]));
    out.push(("2π-1e-3 about y".into(), [0.0, 2.0 * PI - 1e-3, 0.0]));
    out.push((
        "4 about (1,1,0)/√2".into(),
        [4.0 / 2f64.sqrt(), 4.0 / 2f64.sqrt(), 0.0],
    ));
    out.push(("ω=(30,5,-1)".into(), [30.0, 5.0, -1.0]));
    out
}

/// Rotation matrices (rows) for elements not reached through `exp`: exact 180° about y and
/// about (1, 1, 0)/√2, and two gimbal-lock orientations R_z(ψ) R_y(±π/2) R_x(φ).
fn rotation_rows() -> Vec<(String, [[f64; 3]; 3])> {
    let rz = |a: f64| {
        [
            [a.cos(), -a.sin(), 0.0],
            [a.sin(), a.cos(), 0.0],
            [0.0, 0.0, 1.0],
        ]
    };
    let ry = |a: f64| {
        [
            [a.cos(), 0.0, a.sin()],
            [0.0, 1.0, 0.0],
            [-a.sin(), 0.0, a.cos()],
        ]
    };
    let rx = |a: f64| {
        [
            [1.0, 0.0, 0.0],
            [0.0, a.cos(), -a.sin()],
            [0.0, a.sin(), a.cos()],
        ]
    };
    let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
        let mut m = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
            }
        }
        m
    };
    // Gimbal lock with exact ±π/2 pitch: cos = 0, sin = ±1.
    let ry_up = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]];
    let ry_down = [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]];
    vec![
        (
            "exact 180° about y".into(),
            [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]],
        ),
        (
            "exact 180° about z".into(),
            [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]],
        ),
        (
            "exact 180° about (1,1,0)/√2".into(),
            [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
        ),
        (
            "gimbal lock pitch=+π/2".into(),
            mul(mul(rz(0.3), ry_up), rx(-0.7)),
        ),
        (
            "gimbal lock pitch=-π/2".into(),
            mul(mul(rz(-2.0), ry_down), rx(1.0)),
        ),
        (
            "gimbal lock pitch=π/2 (float)".into(),
            mul(mul(rz(1.1), ry(FRAC_PI_2)), rx(0.4)),
        ),
    ]
}

/// Translations cycled over the SE fixtures: zero, tiny, unit-size and size ~10.
const TRANSLATIONS: [[f64; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [0.3, -0.2, 0.1],
    [10.0, -3.0, 7.0],
    [1e-9, -2e-9, 0.0],
    [-4.0, 8.0, -6.0],
];

/// Planar angles for SO(2) and SE(2).
fn planar_angles() -> Vec<(String, f64)> {
    let mut out = vec![("θ=0".to_string(), 0.0)];
    out.extend(EDGE_ANGLES.iter().map(|(n, t)| (n.to_string(), *t)));
    out.push(("θ=-π/2".into(), -FRAC_PI_2));
    out.push(("θ=-(π-1e-6)".into(), -(PI - 1e-6)));
    out.push(("θ=-π".into(), -PI));
    out.push(("θ=3π/2".into(), 1.5 * PI));
    out.push(("θ=30".into(), 30.0));
    out
}

/// Element fixtures are tangent fixtures minus the ones that name an element twice (−π is +π,
/// 3π/2 is −π/2; ω = 0 is the identity, listed first). The duplicate check enforces this.
fn skip_for_elements(name: &str) -> bool {
    name.starts_with("-π")
        || name.starts_with("θ=-π,")
        || name == "θ=-π"
        || name.starts_with("θ=3π/2")
        || name == "ω=0"
        || name == "θ=0"
        || name == "ζ=0"
}

// ---------------------------------------------------------------------------------------------
// The adapters, stamped per width
// ---------------------------------------------------------------------------------------------

// The per-width adapters and the cross-representation checks (split by topic).
include!("group_laws/agreement.rs");
include!("group_laws/adapters.rs");
