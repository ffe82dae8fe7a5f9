//! The timing loop, the run context, the seeded generator and the parallel loops of the
//! baselines.

use crate::{BenchConfig, Dtype, Entry, Impl, Skipped, Stat, entry_name};
use rayon::prelude::*;
use rigid_batch::{CHUNK, PARALLEL_THRESHOLD, Par};
use std::hint::black_box;
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

/// Forced extra iterations in the difference measurement of `average_iteration`.
pub(crate) const DIFF_STEPS: usize = 4;

/// The state of a run: what to run, how, and what was measured so far.
pub(crate) struct Ctx<'c> {
    config: &'c BenchConfig,
    /// The parallelism the rigid kernels get.
    pub(crate) par: Par,
    /// Whether the baselines run under rayon.
    pub(crate) parallel: bool,
    reps: usize,
    target: Duration,
    mem_available: Option<u64>,
    progress: Sender<String>,
    entries: Vec<Entry>,
    skipped: Vec<Skipped>,
    /// The first half of the current case's copy samples and its calls per sample.
    copy_first: Option<(Vec<f64>, usize)>,
}

impl<'c> Ctx<'c> {
    pub(crate) fn new(
        config: &'c BenchConfig,
        threads: usize,
        reps: usize,
        progress: Sender<String>,
    ) -> Self {
        Ctx {
            config,
            par: if threads > 1 { Par::Rayon(0) } else { Par::Seq },
            parallel: threads > 1,
            reps,
            target: if config.quick {
                Duration::from_micros(300)
            } else {
                Duration::from_millis(20)
            },
            mem_available: crate::meta::mem_available(),
            progress,
            entries: Vec::new(),
            skipped: Vec::new(),
            copy_first: None,
        }
    }

    /// Sends a progress line (the receiver may be gone: then it is dropped).
    fn say(&self, line: String) {
        let _ = self.progress.send(line);
    }

    pub(crate) fn finish(self) -> (Vec<Entry>, Vec<Skipped>) {
        (self.entries, self.skipped)
    }

    /// Whether the entry passes the filter.
    pub(crate) fn wants(&self, op: &str, imp: Impl, dtype: Dtype, n: usize) -> bool {
        self.config.runs_impl(imp, n) && self.config.matches(&entry_name(op, imp, dtype, n))
    }

    /// Whether the case runs at all: some impl passes the filter and `needed_bytes` fit in
    /// memory (otherwise the case is recorded as skipped).
    pub(crate) fn begin(
        &mut self,
        op: &'static str,
        dtype: Dtype,
        n: usize,
        needed_bytes: u64,
    ) -> bool {
        if !Impl::ALL.iter().any(|&i| self.wants(op, i, dtype, n)) {
            return false;
        }
        if let Some(avail) = self.mem_available
            && needed_bytes as f64 > 0.9 * avail as f64
        {
            self.say(format!(
                "{op}/*/{}/n={n}: skipped, needs {:.1} GB, {:.1} GB available",
                dtype.name(),
                needed_bytes as f64 / 1e9,
                avail as f64 / 1e9
            ));
            self.skipped.push(Skipped {
                op,
                dtype,
                n,
                needed_bytes,
                available_bytes: avail,
            });
            return false;
        }
        true
    }

    fn record(
        &mut self,
        op: &'static str,
        imp: Impl,
        dtype: Dtype,
        n: usize,
        bytes: f64,
        samples: Vec<f64>,
    ) {
        let (stat, m) = stat_of(samples);
        self.push(op, imp, dtype, n, bytes, stat, m, false);
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        op: &'static str,
        imp: Impl,
        dtype: Dtype,
        n: usize,
        bytes: f64,
        stat: Stat,
        m: usize,
        unstable: bool,
    ) {
        let e = Entry {
            op,
            imp,
            dtype,
            n,
            ns_per_element: stat,
            bytes_per_element: bytes,
            repetitions: m,
            unstable,
        };
        self.say(format!(
            "{:<44} {:>10.3} ns/elem  [{:.3} .. {:.3}]",
            e.name(),
            stat.value,
            stat.lower,
            stat.upper
        ));
        self.entries.push(e);
    }

    /// Times `f` (one call over the whole buffer of `n` elements) if the entry passes the filter.
    pub(crate) fn bench(
        &mut self,
        op: &'static str,
        imp: Impl,
        dtype: Dtype,
        n: usize,
        bytes: f64,
        mut f: impl FnMut(),
    ) {
        if !self.wants(op, imp, dtype, n) {
            return;
        }
        let t = Instant::now();
        f();
        let k = calls_per_sample(t.elapsed(), self.target);
        if k > 1 {
            for _ in 0..k {
                f();
            }
        }
        let samples = (0..self.reps)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..k {
                    f();
                }
                ns_per(t.elapsed(), k, n)
            })
            .collect();
        self.record(op, imp, dtype, n, bytes, samples);
    }

    /// Times one iteration of `f(iterations)` by difference, `(t(1 + DIFF_STEPS) − t(1)) /
    /// DIFF_STEPS`: the value from the fastest sample of each (a difference of two noisy medians
    /// is noisier still), the range from the per-sample differences; floored at 1% of the mean
    /// time per pass so noise cannot make it zero or negative.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn bench_diff(
        &mut self,
        op: &'static str,
        imp: Impl,
        dtype: Dtype,
        n: usize,
        bytes: f64,
        mut f: impl FnMut(usize),
    ) {
        if !self.wants(op, imp, dtype, n) {
            return;
        }
        let long = 1 + DIFF_STEPS;
        f(1);
        let t = Instant::now();
        f(long);
        let k = calls_per_sample(t.elapsed(), self.target);
        let (mut shorts, mut longs) = (Vec::new(), Vec::new());
        for _ in 0..self.reps {
            let t = Instant::now();
            for _ in 0..k {
                f(1);
            }
            shorts.push(ns_per(t.elapsed(), k, n));
            let t = Instant::now();
            for _ in 0..k {
                f(long);
            }
            longs.push(ns_per(t.elapsed(), k, n));
        }
        let fastest = |v: &[f64]| v.iter().copied().fold(f64::MAX, f64::min);
        // `long` iterations plus the moment and residual passes.
        let floor = 0.01 * fastest(&longs) / (long + 2) as f64;
        let diff = |l: f64, s: f64| ((l - s) / DIFF_STEPS as f64).max(floor);
        let value = diff(fastest(&longs), fastest(&shorts));
        let mut samples: Vec<f64> = longs
            .iter()
            .zip(&shorts)
            .map(|(&l, &s)| diff(l, s))
            .collect();
        samples.sort_by(f64::total_cmp);
        let stat = Stat {
            value,
            lower: samples[0].min(value),
            upper: samples[samples.len() - 1].max(value),
        };
        self.push(op, imp, dtype, n, bytes, stat, samples.len(), false);
    }

    /// Times the `copy` entry of a case in two halves: `CopyHalf::Before` the op's other
    /// entries takes the first ⌈R/2⌉ samples, `CopyHalf::After` the rest and records the entry,
    /// [`Entry::unstable`] when the halves disagree. Each half allocates and pre-faults its own
    /// buffers (non-zero bytes, so every page is really written; a zeroed allocation may map the
    /// zero page), so neither holds memory while the op runs.
    pub(crate) fn copy(
        &mut self,
        op: &'static str,
        dtype: Dtype,
        n: usize,
        (read, write): (usize, usize),
        half: CopyHalf,
    ) {
        if !self.wants(op, Impl::Copy, dtype, n) {
            return;
        }
        let per = (read + write) * dtype.size() / 2;
        let len = n * per;
        let src = vec![0x5Au8; len];
        let mut dst = vec![0xA5u8; len];
        let parallel = self.parallel && n >= PARALLEL_THRESHOLD;
        let chunk = CHUNK * per;
        let bytes = ((read + write) * dtype.size()) as f64;
        let mut f = || {
            let s = black_box(&src[..]);
            if parallel {
                dst.par_chunks_mut(chunk)
                    .zip(s.par_chunks(chunk))
                    .for_each(|(d, s)| d.copy_from_slice(s));
            } else {
                dst.copy_from_slice(s);
            }
            black_box(&mut dst);
        };
        match half {
            CopyHalf::Before => {
                let t = Instant::now();
                f();
                let k = calls_per_sample(t.elapsed(), self.target);
                let samples = self.samples(n, k, self.reps.div_ceil(2), &mut f);
                self.copy_first = Some((samples, k));
            }
            CopyHalf::After => {
                let Some((first, k)) = self.copy_first.take() else {
                    return;
                };
                f();
                let second = self.samples(n, k, self.reps - first.len(), &mut f);
                let unstable = halves_disagree(&first, &second);
                let (stat, m) = stat_of(first.into_iter().chain(second).collect());
                let unstable = unstable || stat.upper - stat.lower > 0.5 * stat.value;
                self.push(op, Impl::Copy, dtype, n, bytes, stat, m, unstable);
                if unstable {
                    self.say(format!(
                        "{}: the copy's halves disagree; no ratio to it is reported",
                        entry_name(op, Impl::Copy, dtype, n)
                    ));
                }
            }
        }
    }

    /// `count` samples of `k` calls of `f` each (ns per element).
    fn samples(&self, n: usize, k: usize, count: usize, f: &mut impl FnMut()) -> Vec<f64> {
        (0..count)
            .map(|_| {
                let t = Instant::now();
                for _ in 0..k {
                    f();
                }
                ns_per(t.elapsed(), k, n)
            })
            .collect()
    }
}

/// Which half of a copy entry's samples [`Ctx::copy`] takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CopyHalf {
    /// Before the op's other entries.
    Before,
    /// After them; records the entry.
    After,
}

/// The median and range of `samples` (not empty), and their count.
fn stat_of(mut samples: Vec<f64>) -> (Stat, usize) {
    samples.sort_by(f64::total_cmp);
    let m = samples.len();
    let median = if m % 2 == 1 {
        samples[m / 2]
    } else {
        0.5 * (samples[m / 2 - 1] + samples[m / 2])
    };
    (
        Stat {
            value: median,
            lower: samples[0],
            upper: samples[m - 1],
        },
        m,
    )
}

/// Whether two sample sets' medians differ by more than 25 % of the smaller (an empty set
/// agrees with anything).
fn halves_disagree(a: &[f64], b: &[f64]) -> bool {
    if a.is_empty() || b.is_empty() {
        return false;
    }
    let (ma, mb) = (stat_of(a.to_vec()).0.value, stat_of(b.to_vec()).0.value);
    (ma - mb).abs() > 0.25 * ma.min(mb)
}

fn calls_per_sample(one: Duration, target: Duration) -> usize {
    let one = one.as_secs_f64().max(1e-9);
    ((target.as_secs_f64() / one).ceil() as usize).clamp(1, 1 << 20)
}

/// Nanoseconds per element, never zero.
fn ns_per(t: Duration, calls: usize, n: usize) -> f64 {
    (t.as_secs_f64() * 1e9 / (calls as f64 * n as f64)).max(1e-6)
}

/// `out[i] = f(&src[i])`, under rayon over chunks of [`CHUNK`] when `parallel` and the batch is at
/// least [`PARALLEL_THRESHOLD`] long (the rule of the rigid kernels).
#[inline]
pub(crate) fn map_into<I: Sync, O: Send>(
    parallel: bool,
    src: &[I],
    out: &mut [O],
    f: impl Fn(&I) -> O + Sync,
) {
    if parallel && src.len() >= PARALLEL_THRESHOLD {
        out.par_chunks_mut(CHUNK)
            .zip(src.par_chunks(CHUNK))
            .for_each(|(o, s)| {
                for (o, s) in o.iter_mut().zip(s) {
                    *o = f(s);
                }
            });
    } else {
        for (o, s) in out.iter_mut().zip(src) {
            *o = f(s);
        }
    }
}

/// `out[i] = f(&a[i], &b[i])`, parallel as [`map_into`].
#[inline]
pub(crate) fn map2_into<A: Sync, B: Sync, O: Send>(
    parallel: bool,
    a: &[A],
    b: &[B],
    out: &mut [O],
    f: impl Fn(&A, &B) -> O + Sync,
) {
    if parallel && a.len() >= PARALLEL_THRESHOLD {
        out.par_chunks_mut(CHUNK)
            .zip(a.par_chunks(CHUNK).zip(b.par_chunks(CHUNK)))
            .for_each(|(o, (a, b))| {
                for ((o, a), b) in o.iter_mut().zip(a).zip(b) {
                    *o = f(a, b);
                }
            });
    } else {
        for ((o, a), b) in out.iter_mut().zip(a).zip(b) {
            *o = f(a, b);
        }
    }
}

/// `Σ f(chunk)` over chunks of [`CHUNK`] elements, in parallel as [`map_into`].
#[inline]
pub(crate) fn sum_chunks<I: Sync, const K: usize>(
    parallel: bool,
    src: &[I],
    f: impl Fn(&[I]) -> [f64; K] + Sync + Send,
) -> [f64; K] {
    let add = |mut a: [f64; K], b: [f64; K]| {
        for (x, y) in a.iter_mut().zip(b) {
            *x += y;
        }
        a
    };
    if parallel && src.len() >= PARALLEL_THRESHOLD {
        src.par_chunks(CHUNK).map(&f).reduce(|| [0.0; K], add)
    } else {
        src.chunks(CHUNK).map(f).fold([0.0; K], add)
    }
}

/// SplitMix64: a small seeded generator for the inputs (reproducible across platforms).
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Rng(seed)
    }

    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * u
    }
}

#[cfg(test)]
mod copy_tests {
    use super::*;

    /// Halves within 25 % of each other agree; 30 % apart they do not; an empty half agrees.
    #[test]
    fn copy_halves_disagree_beyond_a_quarter() {
        assert!(!halves_disagree(&[1.0, 1.1, 0.9], &[1.2, 1.2]));
        assert!(halves_disagree(&[1.0, 1.0, 1.0], &[1.3, 1.3]));
        assert!(halves_disagree(&[1.3, 1.3], &[1.0, 1.0, 1.0]));
        assert!(!halves_disagree(&[1.0], &[]));
        let (s, m) = stat_of(vec![3.0, 1.0, 2.0, 4.0]);
        assert_eq!((s.value, s.lower, s.upper, m), (2.5, 1.0, 4.0, 4));
    }
}
