//! `rigid` against an independent reference: scipy's `Rotation` and `scipy.linalg.expm`, on
//! hard inputs (θ at 0, 1e-12, 1e-8, π − 1e-7, π; non-unit and sign-flipped quaternions;
//! gimbal lock), in f64 and f32, through the command's files. The checks are in
//! `scripts/scipy_check.py`; this test runs it with the Python of scripts/test.sh's virtual
//! environment (`RIGID_TEST_PYTHON`) and fails when any check does.

use std::path::Path;
use std::process::Command;

#[test]
fn rigid_agrees_with_scipy_on_hard_inputs() {
    let Some(py) = std::env::var_os("RIGID_TEST_PYTHON") else {
        eprintln!("SKIPPED scipy check: RIGID_TEST_PYTHON is not set (scripts/test.sh sets it)");
        return;
    };
    let has_scipy = Command::new(&py)
        .args(["-c", "import scipy, pyarrow"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_scipy {
        eprintln!("SKIPPED scipy check: scipy or pyarrow does not import in {py:?}");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let work = std::env::temp_dir().join(format!("rigid-scipy-check-{}", std::process::id()));
    let out = Command::new(&py)
        .arg(root.join("scripts/scipy_check.py"))
        .arg(env!("CARGO_BIN_EXE_rigid"))
        .arg(&work)
        .output()
        .expect("run scripts/scipy_check.py");
    let _ = std::fs::remove_dir_all(&work);
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "scipy check failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("all checks passed"));
}
