//! Rotation averaging against its baselines, f32 and f64, one thread and all threads (ids
//! `<op>/<impl>/<dtype>/n=<N>/<threads>T`, see `benches/common/mod.rs`). Data: unit quaternions
//! within 20° of one seeded random centre, half of them negated (`common::clustered_quats`).
//!
//! - `average_iteration`: one geodesic iteration of the lecture's average over the whole set,
//!   per quaternion. `rigid` is measured as the suite of `rigid bench` does: the difference of
//!   `average::average` forced to 5 iterations (tolerance 0) and forced to 1, divided by
//!   4, so the moment pass (chordal start, validation) and the residual pass cancel. In the same
//!   group: `so3_log`, the batch so3 log kernel (`quat::log`) over the same
//!   quaternions, the iteration's floor (the goal is `rigid / so3_log ≤ 1.5`); `glam`, the loop a
//!   user writes over `Vec<Quat>` (`Σ (q̃⁻¹ qᵢ).to_scaled_axis()` with the sign flip, then the
//!   update); `scalar`, `rigid_core::average::average` measured by the same difference (serial:
//!   one thread only); `copy`, a memcpy of the 4 reals read per quaternion, halved (nothing is
//!   written).
//! - `chordal_average`: the whole chordal (Markley) call, `average_quats` with
//!   `AverageMethod::Chordal` (moment pass, 4×4 eigenvector, residual pass) vs a glam loop doing
//!   the same (moment, power iteration, residual pass), scalar `average` (one thread), `copy`.
//! - `average_grouped`: groups of 10 rows, `u64` keys shuffled over the rows (rows of a group
//!   are not contiguous); n counts rows, so 1M groups of 10 is n = 10M. Every impl does the same
//!   work: exactly 10 geodesic iterations from the group's first row (tolerance 0: glam's
//!   `to_scaled_axis` is an `acos`, which cannot reach the default 1e-12 in f64, so a
//!   convergence test would make the glam loop always run to its cap). `rigid` is the whole call
//!   from the keys (`GroupIndex::from_u64` + `average_quats_grouped`); `rigid_default` the same
//!   with the default options (chordal start, default ε: what users call); `rigid_sorted` the
//!   `rigid` call on the same groups with their rows contiguous (keys sorted), so the difference
//!   is the cost of gathering shuffled rows; `glam` sorts
//!   `(key, row)` and runs a per-group glam loop; `scalar` the same sort with
//!   `rigid_core::average::average` per group; `copy` moves the 4 reals and the 8-byte key read
//!   per row, halved (the averages written, a tenth of a row each, are left out).
//!
//! Sizes: 8192 and 1M; `RIGID_BENCH_LARGE=1` adds 10M (the size the averaging goals are stated at, for one set and for 1M
//! groups of 10; 10M rather than the 50M of the other benches). Before each size the bench
//! prints (stderr) how many iterations the default average takes on that set.
//!
//! Run: `cargo bench --bench averaging`; BENCHMARKS.md says what each ratio means.

// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]

mod common;

use common::{Threads, bench_copy, bench_rigid, bench_serial, configure, id};
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rayon::prelude::*;
use rigid::batch::CHUNK;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The size `RIGID_BENCH_LARGE=1` adds here.
const LARGE: usize = 10_000_000;
/// Rows per group of `average_grouped`.
const GROUP: usize = 10;
/// Iterations every impl makes per group in `average_grouped`.
const GROUP_ITERATIONS: usize = 10;
/// Extra forced iterations in the difference measurement of `average_iteration`.
const DIFF_STEPS: usize = 4;
/// The cluster radius: 20°.
const RADIUS: f64 = 20.0 * std::f64::consts::PI / 180.0;

/// Adds an entry timing one iteration of `f(k)` (which runs k iterations) by difference:
/// `(t(1 + DIFF_STEPS) − t(1)) / DIFF_STEPS`, per criterion iteration.
fn bench_diff(
    g: &mut BenchmarkGroup<'_, common::WallTime>,
    imp: &str,
    dtype: &str,
    n: usize,
    threads: &[Threads],
    mut f: impl FnMut(usize, Threads),
) {
    for &t in threads {
        g.bench_function(id(imp, dtype, n, t), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let s = Instant::now();
                    f(1 + DIFF_STEPS, t);
                    let long = s.elapsed();
                    let s = Instant::now();
                    f(1, t);
                    let short = s.elapsed();
                    total += long.saturating_sub(short) / DIFF_STEPS as u32;
                }
                total
            })
        });
    }
}

macro_rules! averaging_width {
    ($name:ident, $w:ident, $R:ty, $dt:literal, $V3:ty, $Q:ty) => {
        fn $name(c: &mut Criterion, n: usize) {
            use rigid::batch::$w::average::{GroupIndex, average as batch_average, average_grouped};
            use rigid::batch::$w::{Quats, RotVecs, quat};
            use rigid::core::$w::UnitQuat;
            use rigid::core::$w::average::{
                AverageMethod, AverageOptions, AverageStart, average,
            };
            type R = $R;
            type V3 = $V3;
            type Q = $Q;
            const S: usize = size_of::<R>();

            let forced = |k: usize, start: AverageStart| AverageOptions {
                tolerance: 0.0,
                max_iterations: k,
                start,
                ..AverageOptions::default()
            };
            let (_, raw) = common::clustered_quats(n, RADIUS);
            let qs: Vec<Q> = raw
                .iter()
                .map(|q| Q::from_xyzw(q[1] as R, q[2] as R, q[3] as R, q[0] as R))
                .collect();
            drop(raw);
            let soa = Quats::from_glam(&qs);
            let units: Vec<UnitQuat> = qs
                .iter()
                .map(|q| UnitQuat::from_wxyz_unchecked(q.w, q.x, q.y, q.z))
                .collect();
            {
                let r = batch_average(
                    soa.as_ref(),
                    None,
                    &AverageOptions::default(),
                    rigid::batch::Par::Rayon(0),
                )
                .unwrap();
                eprintln!(
                    "average {} n={n}: {} iterations from the chordal start, residual {:.3e}, \
                     converged {}",
                    $dt, r.iterations, r.residual, r.converged
                );
            }
            // One pass of the straightforward glam iteration: Σ 2 log(q̃⁻¹ qᵢ) (sign-flipped to
            // the short way), summed per chunk in R and over chunks in f64, then the update.
            let glam_iteration = |t: Threads, q: &[Q], mean: Q| -> Q {
                let inv = mean.conjugate();
                let part = |c: &[Q]| {
                    let mut acc = V3::ZERO;
                    for &qi in c {
                        let d = inv * qi;
                        let d = if d.w < 0.0 { -d } else { d };
                        acc += d.to_scaled_axis();
                    }
                    [acc.x as f64, acc.y as f64, acc.z as f64]
                };
                let add = |a: [f64; 3], b: [f64; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
                let e = match t {
                    Threads::One => q.chunks(CHUNK).map(part).fold([0.0; 3], add),
                    Threads::All => q.par_chunks(CHUNK).map(part).reduce(|| [0.0; 3], add),
                };
                let k = 1.0 / q.len() as f64;
                let e = V3::new((e[0] * k) as R, (e[1] * k) as R, (e[2] * k) as R);
                (mean * Q::from_scaled_axis(e)).normalize()
            };

            // --- one geodesic iteration, and the so3 log floor ------------------------------
            {
                let mut g = c.benchmark_group("average_iteration");
                configure(&mut g, n);
                bench_diff(&mut g, "rigid", $dt, n, &Threads::modes(n), |k, t| {
                    let r = batch_average(
                        black_box(soa.as_ref()),
                        None,
                        &forced(k, AverageStart::Chordal),
                        t.par(),
                    )
                    .unwrap();
                    black_box(r);
                });
                {
                    let mut out = RotVecs::zeros(n);
                    for t in Threads::modes(n) {
                        g.bench_function(id("so3_log", $dt, n, t), |b| {
                            b.iter(|| {
                                quat::log(soa.as_ref(), out.as_mut(), t.par())
                                    .unwrap();
                                black_box(&mut out);
                            })
                        });
                    }
                }
                for t in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, t), |b| {
                        b.iter(|| black_box(glam_iteration(t, black_box(&qs), qs[0])))
                    });
                }
                bench_diff(&mut g, "scalar", $dt, n, &[Threads::One], |k, _| {
                    let r = average(black_box(&units), None, &forced(k, AverageStart::Chordal))
                        .unwrap();
                    black_box(r);
                });
                bench_copy(&mut g, $dt, n, 2 * S);
                g.finish();
            }

            // --- the chordal average ---------------------------------------------------------
            {
                let chordal = AverageOptions {
                    method: AverageMethod::Chordal,
                    ..AverageOptions::default()
                };
                let mut g = c.benchmark_group("chordal_average");
                configure(&mut g, n);
                bench_rigid(&mut g, $dt, n, |par| {
                    black_box(batch_average(black_box(soa.as_ref()), None, &chordal, par).unwrap());
                });
                // The moment Σ q qᵀ (10 sums), its top eigenvector by power iteration, then the
                // residual pass (as the rigid call does).
                let glam_chordal = |t: Threads, q: &[Q]| {
                    let part = |c: &[Q]| {
                        let mut a = [0.0 as R; 10];
                        for qi in c {
                            let v = [qi.w, qi.x, qi.y, qi.z];
                            let mut k = 0;
                            for i in 0..4 {
                                for j in i..4 {
                                    a[k] += v[i] * v[j];
                                    k += 1;
                                }
                            }
                        }
                        a.map(|x| x as f64)
                    };
                    let add = |a: [f64; 10], b: [f64; 10]| std::array::from_fn(|k| a[k] + b[k]);
                    let m = match t {
                        Threads::One => q.chunks(CHUNK).map(part).fold([0.0; 10], add),
                        Threads::All => q.par_chunks(CHUNK).map(part).reduce(|| [0.0; 10], add),
                    };
                    let mut full = [[0.0f64; 4]; 4];
                    let mut k = 0;
                    for i in 0..4 {
                        for j in i..4 {
                            full[i][j] = m[k];
                            full[j][i] = m[k];
                            k += 1;
                        }
                    }
                    let mut v = [1.0f64, 0.5, 0.25, 0.125];
                    for _ in 0..64 {
                        let w: [f64; 4] =
                            std::array::from_fn(|i| (0..4).map(|j| full[i][j] * v[j]).sum());
                        let l = w.iter().map(|a| a * a).sum::<f64>().sqrt().max(1e-300);
                        v = w.map(|a| a / l);
                    }
                    let mean = Q::from_xyzw(v[1] as R, v[2] as R, v[3] as R, v[0] as R);
                    glam_iteration(t, q, mean)
                };
                for t in Threads::modes(n) {
                    g.bench_function(id("glam", $dt, n, t), |b| {
                        b.iter(|| black_box(glam_chordal(t, black_box(&qs))))
                    });
                }
                bench_serial(&mut g, "scalar", $dt, n, || {
                    black_box(average(black_box(&units), None, &chordal).unwrap());
                });
                bench_copy(&mut g, $dt, n, 2 * S);
                g.finish();
            }
            drop(soa);

            // --- many groups of 10 -------------------------------------------------------------
            {
                let groups = (n / GROUP).max(1);
                let rows = groups * GROUP;
                let mut keys: Vec<u64> = (0..rows)
                    .map(|r| ((r / GROUP) as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
                    .collect();
                keys.shuffle(&mut rand::rngs::StdRng::seed_from_u64(common::SEED ^ 0x6E));
                let qs = &qs[..rows];
                let units = &units[..rows];
                let gq = Quats::from_glam(qs);
                let first = forced(GROUP_ITERATIONS, AverageStart::First);
                let mut g = c.benchmark_group("average_grouped");
                configure(&mut g, rows);
                bench_rigid(&mut g, $dt, rows, |par| {
                    let index = GroupIndex::from_u64(black_box(&keys));
                    black_box(average_grouped(&index, gq.as_ref(), None, &first, par).unwrap());
                });
                for t in Threads::modes(rows) {
                    g.bench_function(id("rigid_default", $dt, rows, t), |b| {
                        b.iter(|| {
                            let index = GroupIndex::from_u64(black_box(&keys));
                            let opts = AverageOptions::default();
                            black_box(
                                average_grouped(&index, gq.as_ref(), None, &opts, t.par())
                                    .unwrap(),
                            );
                        })
                    });
                }
                // The same groups with each group's rows contiguous (keys sorted): against
                // `rigid`, the cost of gathering the rows of shuffled groups.
                {
                    let mut order: Vec<usize> = (0..rows).collect();
                    order.sort_by_key(|&r| keys[r]);
                    let sorted_keys: Vec<u64> = order.iter().map(|&r| keys[r]).collect();
                    let sorted: Vec<Q> = order.iter().map(|&r| qs[r]).collect();
                    let sq = Quats::from_glam(&sorted);
                    for t in Threads::modes(rows) {
                        g.bench_function(id("rigid_sorted", $dt, rows, t), |b| {
                            b.iter(|| {
                                let index = GroupIndex::from_u64(black_box(&sorted_keys));
                                black_box(
                                    average_grouped(&index, sq.as_ref(), None, &first, t.par())
                                        .unwrap(),
                                );
                            })
                        });
                    }
                }
                // What a user writes: sort (key, row), cut at key changes, average each group.
                let grouped = |t: Threads| -> (Vec<(u64, u32)>, Vec<usize>) {
                    let mut kr: Vec<(u64, u32)> =
                        keys.iter().enumerate().map(|(r, &k)| (k, r as u32)).collect();
                    match t {
                        Threads::One => kr.sort_unstable(),
                        Threads::All => kr.par_sort_unstable(),
                    }
                    let mut starts: Vec<usize> = (0..kr.len())
                        .filter(|&i| i == 0 || kr[i].0 != kr[i - 1].0)
                        .collect();
                    starts.push(kr.len());
                    (kr, starts)
                };
                let glam_group = |rows: &[(u64, u32)]| -> Q {
                    let mut mean = qs[rows[0].1 as usize];
                    for _ in 0..GROUP_ITERATIONS {
                        let inv = mean.conjugate();
                        let mut e = V3::ZERO;
                        for &(_, r) in rows {
                            let d = inv * qs[r as usize];
                            let d = if d.w < 0.0 { -d } else { d };
                            e += d.to_scaled_axis();
                        }
                        e /= rows.len() as R;
                        mean = (mean * Q::from_scaled_axis(e)).normalize();
                    }
                    mean
                };
                let scalar_group = |buf: &mut Vec<UnitQuat>, rows: &[(u64, u32)]| {
                    buf.clear();
                    buf.extend(rows.iter().map(|&(_, r)| units[r as usize]));
                    average(buf, None, &first).unwrap().average
                };
                for t in Threads::modes(rows) {
                    g.bench_function(id("glam", $dt, rows, t), |b| {
                        b.iter(|| {
                            let (kr, s) = grouped(t);
                            let out: Vec<Q> = match t {
                                Threads::One => {
                                    s.windows(2).map(|w| glam_group(&kr[w[0]..w[1]])).collect()
                                }
                                Threads::All => s
                                    .par_windows(2)
                                    .map(|w| glam_group(&kr[w[0]..w[1]]))
                                    .collect(),
                            };
                            black_box(out);
                        })
                    });
                }
                for t in Threads::modes(rows) {
                    g.bench_function(id("scalar", $dt, rows, t), |b| {
                        b.iter(|| {
                            let (kr, s) = grouped(t);
                            let out: Vec<UnitQuat> = match t {
                                Threads::One => {
                                    let mut buf = Vec::new();
                                    s.windows(2)
                                        .map(|w| scalar_group(&mut buf, &kr[w[0]..w[1]]))
                                        .collect()
                                }
                                Threads::All => s
                                    .par_windows(2)
                                    .map_init(Vec::new, |buf, w| {
                                        scalar_group(buf, &kr[w[0]..w[1]])
                                    })
                                    .collect(),
                            };
                            black_box(out);
                        })
                    });
                }
                bench_copy(&mut g, $dt, rows, (4 * S + 8) / 2);
                g.finish();
            }
        }
    };
}

averaging_width!(averaging_f32, f32, f32, "f32", glam::Vec3, glam::Quat);
averaging_width!(averaging_f64, f64, f64, "f64", glam::DVec3, glam::DQuat);

fn benches(c: &mut Criterion) {
    for n in common::sizes_with_large(LARGE) {
        averaging_f32(c, n);
        averaging_f64(c, n);
    }
}

criterion_group! {
    name = averaging;
    config = common::criterion();
    targets = benches
}
criterion_main!(averaging);
