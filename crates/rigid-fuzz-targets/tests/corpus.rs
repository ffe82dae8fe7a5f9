//! Replays every committed fuzz input through the target functions on the stable toolchain:
//! `fuzz/seeds/<target>/` (the generated seeds), `fuzz/corpus/<target>/` (the minimised corpus)
//! and `fuzz/regressions/<target>/` (every crash the fuzzer found, kept after its fix). Plus a
//! fixed-seed random sweep of the kernel target, so CI explores beyond the corpus too.

use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng, rngs::StdRng};

type Target = fn(&[u8]);

const TARGETS: [(&str, Target); 4] = [
    ("arrow_file", rigid_fuzz_targets::arrow_file),
    ("arrow_stream", rigid_fuzz_targets::arrow_stream),
    (
        "kernels_differential",
        rigid_fuzz_targets::kernels_differential,
    ),
    ("cli_parse", rigid_fuzz_targets::cli_parse),
];

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// Every regular file under `dir` (none when it does not exist), sorted.
fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// The kernel target sets the process-wide SIMD level per input (and compares kernels run at
/// it bit for bit): its tests take turns.
static LEVEL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn replay(target: &str, f: Target) -> usize {
    let _turn = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
    let mut n = 0;
    for sub in ["seeds", "corpus", "regressions"] {
        for p in files(&fuzz_dir().join(sub).join(target)) {
            let data = std::fs::read(&p).expect("read corpus file");
            let r = std::panic::catch_unwind(|| f(&data));
            assert!(r.is_ok(), "{target} panicked on {}", p.display());
            n += 1;
        }
    }
    n
}

#[test]
fn arrow_file_corpus() {
    let n = replay(TARGETS[0].0, TARGETS[0].1);
    assert!(n >= 20, "only {n} inputs for arrow_file");
}

#[test]
fn arrow_stream_corpus() {
    let n = replay(TARGETS[1].0, TARGETS[1].1);
    assert!(n >= 20, "only {n} inputs for arrow_stream");
}

#[test]
fn kernels_differential_corpus() {
    let n = replay(TARGETS[2].0, TARGETS[2].1);
    assert!(n >= 20, "only {n} inputs for kernels_differential");
}

#[test]
fn cli_parse_corpus() {
    let n = replay(TARGETS[3].0, TARGETS[3].1);
    assert!(n >= 20, "only {n} inputs for cli_parse");
}

/// A float of one of several shapes: raw bits (any value, NaN and ±∞ included), small angles,
/// angles near π, exact edge values, huge and tiny magnitudes.
fn float_bits(rng: &mut StdRng, f32: bool) -> Vec<u8> {
    let pi = std::f64::consts::PI;
    let v: f64 = match rng.random_range(0..7) {
        0 => {
            return if f32 {
                rng.random::<u32>().to_le_bytes().to_vec()
            } else {
                rng.random::<u64>().to_le_bytes().to_vec()
            };
        }
        1 => rng.random_range(-1.0..1.0),
        2 => rng.random_range(-4.0..4.0),
        3 => (pi - rng.random_range(0.0..1e-6)) * if rng.random() { 1.0 } else { -1.0 },
        4 => [0.0, -0.0, 1.0, -1.0, pi, -pi, 1e-8, 1e-12, 0.5][rng.random_range(0..9)],
        5 => rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-40..40)),
        _ => rng.random_range(-1e4..1e4),
    };
    if f32 {
        (v as f32).to_le_bytes().to_vec()
    } else {
        v.to_le_bytes().to_vec()
    }
}

#[test]
fn kernels_differential_random_sweep() {
    let _turn = LEVEL.lock().unwrap_or_else(|e| e.into_inner());
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..3000 {
        let op = rng.random_range(0..rigid_fuzz_targets::KERNEL_OPS);
        let flags: u8 = rng.random_range(0..6);
        let mut data = vec![op, flags];
        let n = rng.random_range(0..200);
        for _ in 0..n {
            data.extend(float_bits(&mut rng, flags & 1 == 1));
        }
        let r = std::panic::catch_unwind(|| rigid_fuzz_targets::kernels_differential(&data));
        if r.is_err() {
            let dir = std::env::temp_dir().join("rigid-kernels-sweep-failure");
            let _ = std::fs::write(&dir, &data);
            panic!(
                "kernels_differential failed on a random input (op {op}, flags {flags}); saved to {}",
                dir.display()
            );
        }
    }
}
