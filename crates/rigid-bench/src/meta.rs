//! Where a run happened: git revision, CPU, threads, compiler, caches, memory.

/// The metadata of a run: recorded in BMF's sibling `FILE.meta.json` and in GAB's `extra`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Metadata {
    /// The git revision of the code measured: given by the caller, else the env var
    /// `RIGID_GIT_REV`, else `unknown`.
    pub git_revision: String,
    /// The CPU model (`model name` of `/proc/cpuinfo`), else `unknown`.
    pub cpu_model: String,
    /// Threads every implementation ran on.
    pub threads: usize,
    /// `rustc --version` of the compiler that built this crate, else `unknown`.
    pub rustc_version: String,
    /// The SIMD level the rigid kernels dispatched to (`Scalar`, `Avx2`, `Avx512`).
    pub simd_level: String,
    /// The target architecture (`x86_64`, `aarch64`, …).
    pub arch: String,
    /// Size of the L2 cache of one core in bytes, if known.
    pub l2_bytes: Option<u64>,
    /// Size of the L3 cache in bytes, if known.
    pub l3_bytes: Option<u64>,
}

impl Metadata {
    /// Collects the metadata of this machine for a run on `threads` threads; `git_revision`
    /// overrides the env var `RIGID_GIT_REV`.
    #[inline]
    #[must_use]
    pub fn collect(git_revision: Option<&str>, threads: usize) -> Metadata {
        let git_revision = git_revision
            .map(str::to_owned)
            .or_else(|| std::env::var("RIGID_GIT_REV").ok())
            .map(|s| s.trim().to_owned())
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "unknown".to_owned());
        Metadata {
            git_revision,
            cpu_model: cpu_model().unwrap_or_else(|| "unknown".to_owned()),
            threads,
            rustc_version: env!("RIGID_BENCH_RUSTC_VERSION").to_owned(),
            simd_level: format!("{:?}", rigid_batch::SimdLevel::current()),
            arch: std::env::consts::ARCH.to_owned(),
            l2_bytes: cache_bytes(2),
            l3_bytes: cache_bytes(3),
        }
    }

    /// One line: `git=… cpu="…" threads=… rustc="…" simd=… arch=…`.
    #[inline]
    #[must_use]
    pub fn summary(&self) -> String {
        format!(
            "git={} cpu=\"{}\" threads={} rustc=\"{}\" simd={} arch={}",
            self.git_revision,
            self.cpu_model,
            self.threads,
            self.rustc_version,
            self.simd_level,
            self.arch
        )
    }
}

fn cpu_model() -> Option<String> {
    let s = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    s.lines()
        .find(|l| l.starts_with("model name") || l.starts_with("Model"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_owned())
        .filter(|v| !v.is_empty())
}

/// Parses a sysfs cache size such as `2048K`, `480M` or `512` (bytes).
pub(crate) fn parse_cache_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let (num, mul) = match s.as_bytes().last()? {
        b'K' | b'k' => (&s[..s.len() - 1], 1u64 << 10),
        b'M' | b'm' => (&s[..s.len() - 1], 1 << 20),
        b'G' | b'g' => (&s[..s.len() - 1], 1 << 30),
        _ => (s, 1),
    };
    num.trim().parse::<u64>().ok()?.checked_mul(mul)
}

/// The size of the level-`level` data or unified cache of cpu0, from sysfs.
fn cache_bytes(level: u32) -> Option<u64> {
    let dir = std::fs::read_dir("/sys/devices/system/cpu/cpu0/cache").ok()?;
    let read = |p: &std::path::Path, f: &str| std::fs::read_to_string(p.join(f)).ok();
    dir.filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("index"))
        })
        .filter(|p| read(p, "level").and_then(|l| l.trim().parse::<u32>().ok()) == Some(level))
        .filter(|p| read(p, "type").is_some_and(|t| t.trim() != "Instruction"))
        .find_map(|p| read(&p, "size").and_then(|s| parse_cache_size(&s)))
}

/// `MemAvailable` of `/proc/meminfo` in bytes, if readable.
pub(crate) fn mem_available() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let l = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = l.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cache_sizes_parse() {
        assert_eq!(parse_cache_size("2048K\n"), Some(2 << 20));
        assert_eq!(parse_cache_size("491520K"), Some(480 << 20));
        assert_eq!(parse_cache_size("32M"), Some(32 << 20));
        assert_eq!(parse_cache_size("512"), Some(512));
        assert_eq!(parse_cache_size(""), None);
        assert_eq!(parse_cache_size("xK"), None);
    }

    #[test]
    fn git_revision_precedence() {
        let m = Metadata::collect(Some("abc123"), 3);
        assert_eq!(m.git_revision, "abc123");
        assert_eq!(m.threads, 3);
        assert!(!m.rustc_version.is_empty());
        assert!(!m.cpu_model.is_empty());
    }
}
