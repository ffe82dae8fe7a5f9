//! The top-level flags and the subcommands' help: `--version`, `--help`, usage errors, `--threads`
//! and a small `rigid demo`.

use super::*;

#[test]
fn version_and_help() {
    let o = rigid(&["--version"]);
    ok(&o);
    let v = String::from_utf8_lossy(&o.stdout);
    assert!(v.starts_with("rigid 0.1.0 (git "), "{v}");
    let o = rigid(&["--help"]);
    ok(&o);
    assert!(String::from_utf8_lossy(&o.stdout).contains("Example"));
    for sub in [
        "convert",
        "transform",
        "compose",
        "invert",
        "relative",
        "accumulate",
        "integrate",
        "average",
        "generate",
        "inspect",
        "demo",
    ] {
        let o = rigid(&[sub, "--help"]);
        ok(&o);
        let h = String::from_utf8_lossy(&o.stdout);
        assert!(h.contains("Example:") && h.contains("rigid"), "{sub}: {h}");
    }
    // Usage errors exit 2.
    for args in [
        &["convert", "a.arrow"][..],
        &["frobnicate"],
        &["convert", "a", "b", "--to", "quaternion"],
    ] {
        assert_eq!(rigid(args).status.code(), Some(2), "{args:?}");
    }
}

#[test]
fn threads_flag_and_demo_small() {
    let o = rigid(&[
        "--threads",
        "1",
        "demo",
        "--points-n",
        "20000",
        "--rotations-n",
        "5000",
        "--poses-n",
        "10",
    ]);
    ok(&o);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("transform") && s.contains("average") && s.contains("convert"),
        "{s}"
    );
    assert!(s.contains("(1 threads)"), "{s}");
    let o = rigid(&["--threads", "0", "inspect", "x"]);
    assert_eq!(o.status.code(), Some(2));
}
