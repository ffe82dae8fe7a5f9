//! The command line as a user meets it: global options under their own heading, each command
//! listing (and accepting) only the options it uses, suggestions for misspelt commands.

mod common;

use common::rigid;

fn stdout(args: &[&str]) -> String {
    let o = rigid(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn global_options_have_their_own_heading() {
    for args in [
        &["--help"][..],
        &["transform", "--help"],
        &["bench", "--help"],
    ] {
        let h = stdout(args);
        let g = h
            .find("Global options:")
            .unwrap_or_else(|| panic!("{args:?}: {h}"));
        let tail = &h[g..];
        assert!(
            tail.contains("--quiet") && tail.contains("--threads"),
            "{args:?}: {h}"
        );
    }
    // The top level lists no per-command option (its closing notes may name them).
    let help = stdout(&["--help"]);
    let top = &help[..help.find("Example:").expect("an example section")];
    for flag in [
        "--compression",
        "--invalid",
        "--nulls",
        "--points",
        "--quat",
        "--matrix",
    ] {
        assert!(!top.contains(flag), "top-level help lists {flag}: {top}");
    }
}

#[test]
fn each_command_lists_only_the_options_it_uses() {
    // (command, flags it must list, flags it must not list)
    let cases: &[(&str, &[&str], &[&str])] = &[
        (
            "transform",
            &[
                "--points",
                "--quat",
                "--translation",
                "--invalid",
                "--nulls",
                "--compression",
                "--format",
            ],
            &["--matrix"],
        ),
        (
            "convert",
            &[
                "--quat",
                "--translation",
                "--matrix",
                "--invalid",
                "--compression",
            ],
            &["--points"],
        ),
        (
            "integrate",
            &["--invalid", "--compression"],
            &["--points", "--quat", "--translation", "--matrix"],
        ),
        (
            "average",
            &["--quat", "--invalid", "--compression", "--format"],
            &["--points", "--translation", "--matrix", "--nulls"],
        ),
        (
            "generate",
            &["--compression", "--format"],
            &["--points", "--quat", "--matrix", "--invalid", "--nulls"],
        ),
        (
            "validate",
            &["--quat", "--translation", "--matrix"],
            &["--points", "--compression", "--invalid", "--nulls"],
        ),
        (
            "inspect",
            &["--points", "--quat", "--matrix"],
            &["--compression", "--invalid"],
        ),
        (
            "align",
            &["--points", "--compression"],
            &["--quat", "--invalid", "--nulls"],
        ),
        (
            "bench",
            &["--sizes"],
            &["--points", "--quat", "--compression", "--invalid"],
        ),
    ];
    for (cmd, listed, absent) in cases {
        let h = stdout(&[cmd, "--help"]);
        for f in *listed {
            assert!(h.contains(&format!("{f} ")), "{cmd} --help lacks {f}: {h}");
        }
        for f in *absent {
            assert!(!h.contains(&format!("{f} ")), "{cmd} --help lists {f}: {h}");
        }
    }
}

#[test]
fn options_a_command_does_not_use_are_rejected() {
    let o = rigid(&["generate", "points", "x.arrow", "--n", "3", "--matrix", "m"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--matrix"), "{e}");
    let o = rigid(&["validate", "x.arrow", "--compression", "zstd"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn misspelt_commands_get_a_suggestion() {
    let o = rigid(&["transfrom", "a.arrow", "b.arrow"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("'transform'"), "{e}");
    let o = rigid(&["transform", "a.arrow", "b.arrow", "--inverze"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--inverse"), "{e}");
}
