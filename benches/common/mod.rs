//! Shared pieces of the criterion benches: sizes, thread modes, criterion settings, the
//! memory-copy baseline, rayon helpers for the baselines, seeded inputs.
//!
//! Every bench id reads `<op>/<impl>/<dtype>/n=<N>/<threads>T`, e.g.
//! `so3_exp/glam/f32/n=1000000/1T`: `impl` is `rigid` (the batch kernel), `glam`, `nalgebra`,
//! `scalar` (the engine's own scalar reference, `rigid_core`, in a plain loop) or `copy` (a memory
//! copy moving the same traffic, `(bytes read + bytes written) / 2` per element). All of one
//! `<op>` sit in one criterion group, so their figures come from the same run.
//!
//! Environment:
//! - `RIGID_BENCH_LARGE=1` adds n = 50 000 000 (past the 480 MiB L3: the bandwidth bound;
//!   10 000 000 in `averaging.rs`, the size of the averaging goal);
//! - `RIGID_BENCH_SIZES=8192,1000000` replaces the size list (e.g. `=50000000` for the large
//!   size alone);
//! - `RIGID_SIMD=scalar|avx2|avx512` pins the kernels' SIMD level (read by rigid-batch).
//!
//! Under `cargo test --all-targets` (no `--bench` argument) criterion runs every bench once, as
//! a smoke test, at n = 8192 only.
#![allow(dead_code)] // each bench file uses a subset

use criterion::{BenchmarkGroup, BenchmarkId, Criterion, SamplingMode, Throughput};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use rigid::batch::{CHUNK, PARALLEL_THRESHOLD, Par};
use std::hint::black_box;
use std::time::Duration;

pub use criterion::measurement::WallTime;

/// The cache-resident sizes of a default run.
pub const DEFAULT_SIZES: [usize; 2] = [8192, 1_000_000];
/// The memory-bound size (`RIGID_BENCH_LARGE=1`).
pub const LARGE: usize = 50_000_000;
/// The seed of every input.
pub const SEED: u64 = 0x5EED_0001;

/// The sizes to run, from the environment (see the module docs).
pub fn sizes() -> Vec<usize> {
    sizes_with_large(LARGE)
}

/// [`sizes`] with `large` as the size `RIGID_BENCH_LARGE=1` adds (the averaging benches use
/// 10M, the size of the averaging goal).
pub fn sizes_with_large(large: usize) -> Vec<usize> {
    if let Ok(s) = std::env::var("RIGID_BENCH_SIZES") {
        let v: Vec<usize> = s
            .split(',')
            .filter_map(|t| t.trim().replace('_', "").parse().ok())
            .collect();
        if !v.is_empty() {
            return v;
        }
    }
    // Under `cargo test` (no `--bench` argument) criterion runs each bench once as a smoke
    // test: the smallest size is enough, and keeps the test suite fast.
    if !std::env::args().any(|a| a == "--bench") {
        return vec![DEFAULT_SIZES[0]];
    }
    let mut v = DEFAULT_SIZES.to_vec();
    if std::env::var("RIGID_BENCH_LARGE").is_ok_and(|s| s == "1") {
        v.push(large);
    }
    v
}

/// Whether the compute baselines run at `n`: at the memory-bound size only the kernel and the
/// copy run (as in `rotations.rs`).
pub fn baselines_at(n: usize) -> bool {
    n < LARGE
}

/// Adds the `rigid` entries (one per thread mode) of a group: `f(par)` is one call of the kernel
/// over the whole batch.
pub fn bench_rigid(
    g: &mut BenchmarkGroup<'_, WallTime>,
    dtype: &str,
    n: usize,
    mut f: impl FnMut(Par),
) {
    for t in Threads::modes(n) {
        g.bench_function(id("rigid", dtype, n, t), |b| b.iter(|| f(t.par())));
    }
}

/// Adds the entries of an element-wise AoS baseline `imp`: `out[i] = f(&src[i])`, under rayon
/// over chunks of [`CHUNK`] for [`Threads::All`].
pub fn bench_map<I: Sync, O: Send + Clone>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    imp: &str,
    dtype: &str,
    src: &[I],
    zero: O,
    f: impl Fn(&I) -> O + Sync + Send,
) {
    let n = src.len();
    let mut out = vec![zero; n];
    for t in Threads::modes(n) {
        g.bench_function(id(imp, dtype, n, t), |b| {
            b.iter(|| {
                zip_chunks(t, src, &mut out, |s, d| {
                    for (o, x) in d.iter_mut().zip(s) {
                        *o = f(x);
                    }
                });
                black_box(&mut out);
            })
        });
    }
}

/// Adds the entries of a neighbour baseline `imp` (relative motions): `out[0] = first(&src[0])`,
/// `out[k] = f(&src[k − 1], &src[k])`, under rayon over chunks of [`CHUNK`] for
/// [`Threads::All`].
pub fn bench_neighbours<I: Sync, O: Send + Clone>(
    g: &mut BenchmarkGroup<'_, WallTime>,
    imp: &str,
    dtype: &str,
    src: &[I],
    zero: O,
    first: impl Fn(&I) -> O,
    f: impl Fn(&I, &I) -> O + Sync + Send,
) {
    let n = src.len();
    if n == 0 {
        return;
    }
    let mut out = vec![zero; n];
    for t in Threads::modes(n) {
        g.bench_function(id(imp, dtype, n, t), |b| {
            b.iter(|| {
                out[0] = first(&src[0]);
                let tail = &mut out[1..];
                let run = |k0: usize, d: &mut [O]| {
                    for (j, o) in d.iter_mut().enumerate() {
                        *o = f(&src[k0 + j - 1], &src[k0 + j]);
                    }
                };
                match t {
                    Threads::One => run(1, tail),
                    Threads::All => tail
                        .par_chunks_mut(CHUNK)
                        .enumerate()
                        .for_each(|(c, d)| run(1 + c * CHUNK, d)),
                }
                black_box(&mut out);
            })
        });
    }
}

/// Adds a one-thread entry `imp` (a baseline that is a serial chain, e.g. a scan a user writes
/// as a plain loop): `f()` is one call over the whole batch.
pub fn bench_serial(
    g: &mut BenchmarkGroup<'_, WallTime>,
    imp: &str,
    dtype: &str,
    n: usize,
    mut f: impl FnMut(),
) {
    g.bench_function(id(imp, dtype, n, Threads::One), |b| b.iter(&mut f));
}

/// How many threads a benchmark runs on: the kernel's [`Par`] and the baselines' loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Threads {
    /// The calling thread: `Par::Seq`, a plain loop.
    One,
    /// Rayon's whole pool: `Par::Rayon(0)`, the baselines under `par_chunks` of [`CHUNK`].
    All,
}

impl Threads {
    /// The kernel's parallelism.
    pub fn par(self) -> Par {
        match self {
            Threads::One => Par::Seq,
            Threads::All => Par::Rayon(0),
        }
    }

    /// `1T`, or the pool size for [`Threads::All`] (e.g. `2T`).
    pub fn label(self) -> String {
        match self {
            Threads::One => "1T".into(),
            Threads::All => format!("{}T", rayon::current_num_threads()),
        }
    }

    /// The thread modes worth running at `n`: below the kernels' parallel threshold they run
    /// serially whatever is asked, so only one thread is measured there.
    pub fn modes(n: usize) -> Vec<Threads> {
        if n < PARALLEL_THRESHOLD || rayon::current_num_threads() == 1 {
            vec![Threads::One]
        } else {
            vec![Threads::One, Threads::All]
        }
    }
}

/// Criterion settings short enough that a default run takes minutes on two cores.
pub fn criterion() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(1000))
        .sample_size(15)
        .configure_from_args()
}

/// Sets the group's throughput and sampling for `n` elements (flat sampling with few samples
/// at the sizes where one iteration takes milliseconds).
pub fn configure(g: &mut BenchmarkGroup<'_, WallTime>, n: usize) {
    g.throughput(Throughput::Elements(n as u64));
    if n >= 1_000_000 {
        g.sampling_mode(SamplingMode::Flat);
        g.sample_size(10);
        g.warm_up_time(Duration::from_millis(if n >= LARGE { 800 } else { 300 }));
        g.measurement_time(Duration::from_millis(if n >= LARGE { 2500 } else { 1000 }));
    } else {
        g.sampling_mode(SamplingMode::Auto);
        g.sample_size(15);
        g.warm_up_time(Duration::from_millis(300));
        g.measurement_time(Duration::from_millis(1000));
    }
}

/// `<impl>/<dtype>` and `n=<N>/<threads>`: with the group name, `<op>/<impl>/<dtype>/n=<N>/<T>`.
pub fn id(imp: &str, dtype: &str, n: usize, t: Threads) -> BenchmarkId {
    BenchmarkId::new(format!("{imp}/{dtype}"), format!("n={n}/{}", t.label()))
}

/// Runs `f(src_chunk, dst_chunk)` over the whole of `src`/`dst` (equal lengths): in one call, or
/// over chunks of [`CHUNK`] elements on rayon's pool.
#[inline]
pub fn zip_chunks<A: Sync, B: Send>(
    t: Threads,
    src: &[A],
    dst: &mut [B],
    f: impl Fn(&[A], &mut [B]) + Sync + Send,
) {
    match t {
        Threads::One => f(src, dst),
        Threads::All => dst
            .par_chunks_mut(CHUNK)
            .zip(src.par_chunks(CHUNK))
            .for_each(|(d, s)| f(s, d)),
    }
}

/// Runs `f(chunk)` over the whole of `buf`: in one call, or over chunks of [`CHUNK`] elements on
/// rayon's pool.
#[inline]
pub fn chunks<B: Send>(t: Threads, buf: &mut [B], f: impl Fn(&mut [B]) + Sync + Send) {
    match t {
        Threads::One => f(buf),
        Threads::All => buf.par_chunks_mut(CHUNK).for_each(f),
    }
}

/// The bandwidth baseline: a memory copy of `bytes_per_elem · n` bytes, `dst.copy_from_slice(src)`
/// (memcpy), whole or in per-thread chunks of `CHUNK` elements' worth.
pub struct MemCopy {
    src: Vec<u8>,
    dst: Vec<u8>,
    chunk: usize,
}

impl MemCopy {
    /// Buffers for `n` elements of `bytes_per_elem` bytes each, touched (no lazily mapped
    /// zero pages).
    pub fn new(n: usize, bytes_per_elem: usize) -> Self {
        let len = n * bytes_per_elem;
        MemCopy {
            src: (0..len).map(|i| i as u8).collect(),
            dst: vec![1u8; len],
            chunk: CHUNK * bytes_per_elem,
        }
    }

    /// One copy of the whole buffer.
    #[inline]
    pub fn run(&mut self, t: Threads) {
        match t {
            Threads::One => self.dst.copy_from_slice(&self.src),
            Threads::All => self
                .dst
                .par_chunks_mut(self.chunk)
                .zip(self.src.par_chunks(self.chunk))
                .for_each(|(d, s)| d.copy_from_slice(s)),
        }
        std::hint::black_box(&mut self.dst);
    }
}

/// Adds the copy baseline of `bytes_per_elem` bytes per element (`(read + written) / 2`) to `g`,
/// for each thread mode.
pub fn bench_copy(
    g: &mut BenchmarkGroup<'_, WallTime>,
    dtype: &str,
    n: usize,
    bytes_per_elem: usize,
) {
    let mut c = MemCopy::new(n, bytes_per_elem);
    for t in Threads::modes(n) {
        g.bench_function(id("copy", dtype, n, t), |b| b.iter(|| c.run(t)));
    }
}

/// The seeded generator of every input.
pub fn rng() -> StdRng {
    StdRng::seed_from_u64(SEED)
}

/// A uniformly random unit vector (rejection from the cube).
pub fn unit_vector(r: &mut StdRng) -> [f64; 3] {
    loop {
        let v: [f64; 3] = [
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
        ];
        let n2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if n2 > 1e-4 && n2 <= 1.0 {
            let k = n2.sqrt().recip();
            return [v[0] * k, v[1] * k, v[2] * k];
        }
    }
}

/// `n` points uniform in the cube [−10, 10]³.
pub fn points(n: usize) -> Vec<[f64; 3]> {
    let mut r = rng();
    (0..n)
        .map(|_| {
            [
                r.random_range(-10.0..10.0),
                r.random_range(-10.0..10.0),
                r.random_range(-10.0..10.0),
            ]
        })
        .collect()
}

/// `n` rotation vectors: uniform axis, angle uniform in [0, π).
pub fn rotvecs(n: usize) -> Vec<[f64; 3]> {
    let mut r = rng();
    (0..n)
        .map(|_| {
            let a = unit_vector(&mut r);
            let th = r.random_range(0.0..std::f64::consts::PI);
            [a[0] * th, a[1] * th, a[2] * th]
        })
        .collect()
}

/// `n` unit quaternions `[w, x, y, z]`, the exp of [`rotvecs`], half of them negated (both
/// hemispheres, so the canonical-sign branch of log is exercised).
pub fn quats(n: usize) -> Vec<[f64; 4]> {
    let mut r = rng();
    rotvecs(n)
        .into_iter()
        .map(|v| {
            let th = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let (s, c) = (0.5 * th).sin_cos();
            let k = if th > 0.0 { s / th } else { 0.5 };
            let q = [c, k * v[0], k * v[1], k * v[2]];
            if r.random_bool(0.5) { q.map(|e| -e) } else { q }
        })
        .collect()
}

/// One seeded pose: a unit quaternion `[w, x, y, z]` and a translation.
pub fn pose() -> ([f64; 4], [f64; 3]) {
    let mut r = StdRng::seed_from_u64(SEED ^ 0xABCD);
    let a = unit_vector(&mut r);
    let th: f64 = r.random_range(0.5..3.0);
    let (s, c) = (0.5 * th).sin_cos();
    (
        [c, s * a[0], s * a[1], s * a[2]],
        [
            r.random_range(-5.0..5.0),
            r.random_range(-5.0..5.0),
            r.random_range(-5.0..5.0),
        ],
    )
}

/// `n` poses `(unit quaternion [w, x, y, z], translation)` from the seed `SEED ^ salt`: uniform
/// axis, angle uniform in [0, π), half of the quaternions negated, translation uniform in
/// [−10, 10]³.
pub fn poses(n: usize, salt: u64) -> Vec<([f64; 4], [f64; 3])> {
    let mut r = StdRng::seed_from_u64(SEED ^ salt);
    (0..n)
        .map(|_| {
            let a = unit_vector(&mut r);
            let th: f64 = r.random_range(0.0..std::f64::consts::PI);
            let (s, c) = (0.5 * th).sin_cos();
            let q = [c, s * a[0], s * a[1], s * a[2]];
            let q = if r.random_bool(0.5) { q.map(|e| -e) } else { q };
            let t = [
                r.random_range(-10.0..10.0),
                r.random_range(-10.0..10.0),
                r.random_range(-10.0..10.0),
            ];
            (q, t)
        })
        .collect()
}

/// `n` twists `(v, ω)`: `v` uniform in [−5, 5]³, `ω` as [`rotvecs`] (angle in [0, π)).
pub fn twists(n: usize) -> Vec<([f64; 3], [f64; 3])> {
    let mut r = StdRng::seed_from_u64(SEED ^ 0x7715);
    rotvecs(n)
        .into_iter()
        .map(|w| {
            let v = [
                r.random_range(-5.0..5.0),
                r.random_range(-5.0..5.0),
                r.random_range(-5.0..5.0),
            ];
            (v, w)
        })
        .collect()
}

/// `n` triples `(a, b, θ)`: `a, b` uniform in [−10, 10], `θ` uniform in [−π, π) (planar poses
/// `(x, y, θ)` or se(2) tangents `(vx, vy, ω)`), from the seed `SEED ^ salt`.
pub fn planar(n: usize, salt: u64) -> Vec<[f64; 3]> {
    let mut r = StdRng::seed_from_u64(SEED ^ salt);
    let pi = std::f64::consts::PI;
    (0..n)
        .map(|_| {
            [
                r.random_range(-10.0..10.0),
                r.random_range(-10.0..10.0),
                r.random_range(-pi..pi),
            ]
        })
        .collect()
}

/// `n` unit quaternions `[w, x, y, z]` within `max_angle` radians of one random centre (seeded):
/// `q_i = c ∘ exp(θ_i u_i)`, `u_i` a uniform axis, `θ_i` uniform in [0, max_angle], half of them
/// negated (the average must treat q and −q as one rotation). Returns the centre too.
pub fn clustered_quats(n: usize, max_angle: f64) -> ([f64; 4], Vec<[f64; 4]>) {
    let mut r = StdRng::seed_from_u64(SEED ^ 0xC1u64);
    let a = unit_vector(&mut r);
    let th: f64 = r.random_range(0.0..std::f64::consts::PI);
    let (s, c) = (0.5 * th).sin_cos();
    let centre = [c, s * a[0], s * a[1], s * a[2]];
    let mul = |p: [f64; 4], q: [f64; 4]| {
        [
            p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
            p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
            p[0] * q[2] - p[1] * q[3] + p[2] * q[0] + p[3] * q[1],
            p[0] * q[3] + p[1] * q[2] - p[2] * q[1] + p[3] * q[0],
        ]
    };
    let qs = (0..n)
        .map(|_| {
            let u = unit_vector(&mut r);
            let t: f64 = r.random_range(0.0..=max_angle);
            let (s, c) = (0.5 * t).sin_cos();
            let q = mul(centre, [c, s * u[0], s * u[1], s * u[2]]);
            if r.random_bool(0.5) { q.map(|e| -e) } else { q }
        })
        .collect();
    (centre, qs)
}
