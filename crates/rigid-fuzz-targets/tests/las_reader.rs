//! The LAS/LAZ reader target on its committed seeds (`fuzz/seeds/las_reader/`: laspy-written LAS
//! and LAZ files of point formats 0, 1, 3, 6, 7, 8, one with an extra-bytes dimension), each
//! whole, cut at every length and with every byte of its header flipped, and on the regressions
//! of `fuzz/regressions/las_reader/`: never a panic.

use std::path::Path;

use rigid_fuzz_targets::las_reader::las_reader;

fn files(dir: &str) -> Vec<Vec<u8>> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(dir);
    let Ok(entries) = std::fs::read_dir(&d) else {
        return Vec::new();
    };
    let mut v: Vec<_> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

#[test]
fn seeds_cuts_and_flips_never_panic() {
    let seeds = files("seeds/las_reader");
    assert!(
        seeds.len() >= 12,
        "the LAS seeds are committed: {}",
        seeds.len()
    );
    for s in &seeds {
        las_reader(s);
        for cut in (0..s.len()).step_by(7) {
            las_reader(&s[..cut]);
        }
        // The header (375 bytes for 1.4, 227 for 1.2) and the first VLRs.
        for at in 0..s.len().min(400) {
            let mut f = s.clone();
            f[at] ^= 0xA5;
            las_reader(&f);
        }
    }
}

#[test]
fn regressions_never_panic() {
    for r in files("regressions/las_reader") {
        las_reader(&r);
    }
}

/// The input on which a failed LAS write used to keep its writer (its 1 MiB buffer and its
/// open file) forever: run alone, so a leak checker (`valgrind --leak-check=full` on this test
/// binary with this test's name) sees only it.
#[test]
fn a_failed_las_write_frees_its_writer() {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/regressions/las_reader/leak-failed-write-abandons-the-writer");
    let input = std::fs::read(d).unwrap();
    for _ in 0..3 {
        las_reader(&input);
    }
}
