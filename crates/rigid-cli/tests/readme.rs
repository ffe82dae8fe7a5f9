//! The README's tour of the `rigid` command runs as written.
//!
//! The fenced `sh` block under the heading "## The `rigid` command" of README.md is run line by
//! line, in order, in a fresh empty folder: each line through `bash -o pipefail -c`, with `rigid`
//! on `PATH` as the binary of this build, so pipes, `&&` and redirections work as in a shell and
//! every input must come from an earlier line. Each line must exit 0, unless its comment states
//! another code as `# exit N …`. A line whose comment starts with `# not run by the test: …`
//! (the reason) is skipped; only a line that needs a terminal or is too slow for a test may say
//! that. A backslash at the end of a line continues it on the next; blank lines and lines that
//! are only a comment are ignored.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};

/// The heading the block follows.
const HEADING: &str = "## The `rigid` command";
/// The comment that keeps a line from running.
const SKIP: &str = "not run by the test:";

static N: AtomicU64 = AtomicU64::new(0);

/// A fresh, empty folder, removed when dropped.
struct Dir(PathBuf);

impl Dir {
    fn new(what: &str) -> Self {
        let p = std::env::temp_dir().join(format!(
            "rigid-readme-{what}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        Dir(p)
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// One command of the block: its first line number in README.md (1-based) and its text.
#[derive(Debug, PartialEq)]
struct Line {
    number: usize,
    text: String,
}

/// The commands of the first ```` ```sh ```` block after [`HEADING`], continuation lines joined.
fn tour(readme: &str) -> Vec<Line> {
    let mut lines = readme.lines().enumerate();
    lines
        .by_ref()
        .find(|(_, l)| l.trim_end() == HEADING)
        .unwrap_or_else(|| panic!("README.md has no heading {HEADING:?}"));
    let (open, _) = lines
        .by_ref()
        .find(|(_, l)| l.trim_start().starts_with("```"))
        .unwrap_or_else(|| panic!("no code block after {HEADING:?}"));
    let fence = readme.lines().nth(open).unwrap().trim();
    assert_eq!(
        fence, "```sh",
        "the block after {HEADING:?} must be fenced as sh"
    );
    let mut out: Vec<Line> = Vec::new();
    let mut pending: Option<Line> = None;
    let mut closed = false;
    for (i, l) in lines {
        if l.trim_start().starts_with("```") {
            closed = true;
            break;
        }
        let (body, continues) = match l.trim_end().strip_suffix('\\') {
            Some(b) => (b, true),
            None => (l.trim_end(), false),
        };
        let line = match pending.take() {
            Some(mut p) => {
                p.text.push(' ');
                p.text.push_str(body.trim());
                p
            }
            None => Line {
                number: i + 1,
                text: body.trim().to_owned(),
            },
        };
        if continues {
            pending = Some(line);
        } else if !line.text.is_empty() && !line.text.starts_with('#') {
            out.push(line);
        }
    }
    assert!(closed, "the block after {HEADING:?} is not closed");
    assert!(pending.is_none(), "the block ends in a continuation line");
    out
}

/// The comment of a shell line: the text after the first `#` that starts a word outside quotes
/// (as bash reads it), without the `#` and leading spaces.
fn comment(line: &str) -> Option<&str> {
    let (mut single, mut double, mut prev_space) = (false, false, true);
    for (i, c) in line.char_indices() {
        match c {
            '\'' if !double => single = !single,
            '"' if !single => double = !double,
            '#' if !single && !double && prev_space => return Some(line[i + 1..].trim_start()),
            _ => {}
        }
        prev_space = c.is_whitespace();
    }
    None
}

/// The exit code a line must end with: `N` when its comment starts with `exit N`, else 0.
fn expected_exit(line: &str) -> i32 {
    comment(line)
        .and_then(|c| c.strip_prefix("exit "))
        .and_then(|rest| {
            let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
            digits.parse().ok()
        })
        .unwrap_or(0)
}

/// Whether the line's comment keeps it from running.
fn skipped(line: &str) -> bool {
    comment(line).is_some_and(|c| c.starts_with(SKIP))
}

/// A folder holding only `rigid`, a link to the binary under test.
fn bin_dir() -> Dir {
    let d = Dir::new("bin");
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_rigid"), d.0.join("rigid")).unwrap();
    d
}

fn run(line: &Line, work: &Path, path: &str) -> (i32, String) {
    let o = Command::new("bash")
        .args(["-o", "pipefail", "-c", &line.text])
        .current_dir(work)
        .env("PATH", path)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .expect("bash runs");
    let code = o.status.code().unwrap_or(-1);
    (code, String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn readme_tour_runs_in_an_empty_folder() {
    let readme_path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");
    let readme = std::fs::read_to_string(readme_path).expect("README.md");
    let lines = tour(&readme);
    assert!(
        lines.len() >= 10,
        "the tour has only {} commands",
        lines.len()
    );
    let bin = bin_dir();
    let work = Dir::new("work");
    let path = format!(
        "{}:{}",
        bin.0.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for line in &lines {
        if skipped(&line.text) {
            continue;
        }
        let want = expected_exit(&line.text);
        let (code, err) = run(line, &work.0, &path);
        assert!(
            code == want,
            "README.md line {}: `{}` exited {code}, expected {want}\nstderr:\n{err}",
            line.number,
            line.text
        );
        assert!(
            !err.contains("internal error") && !err.contains("panicked"),
            "README.md line {}: `{}` panicked:\n{err}",
            line.number,
            line.text
        );
        ran += 1;
    }
    assert!(
        ran + 2 >= lines.len(),
        "more than two lines of the tour are skipped"
    );
}

#[test]
fn comments_are_read_as_bash_reads_them() {
    assert_eq!(comment("rigid a b   # note"), Some("note"));
    assert_eq!(comment("rigid a b"), None);
    // Quoted or inside a word, `#` does not start a comment.
    assert_eq!(comment("rigid bench --filter '#x' # q"), Some("q"));
    assert_eq!(comment("rigid bench --filter \"#x\""), None);
    assert_eq!(comment("rigid a#b"), None);
    assert_eq!(
        expected_exit("rigid validate r.arrow   # exit 3 when rows fail"),
        3
    );
    assert_eq!(
        expected_exit("rigid validate r.arrow   # rows that exit 3"),
        0
    );
    assert_eq!(expected_exit("rigid validate r.arrow"), 0);
    assert_eq!(expected_exit("rigid x '# exit 3'"), 0);
    assert!(skipped(
        "rigid demo   # not run by the test: minutes of work"
    ));
    assert!(!skipped("rigid demo   # run by the test"));
}

#[test]
fn the_tour_is_the_block_after_the_heading() {
    let md = "# t\n```sh\nnot this\n```\n## The `rigid` command\ntext\n```sh\n\
              rigid a   # c\n\n# a comment line\nrigid b \\\n    --flag x\n```\nrigid after\n";
    assert_eq!(
        tour(md),
        [
            Line {
                number: 8,
                text: "rigid a   # c".into()
            },
            Line {
                number: 11,
                text: "rigid b --flag x".into()
            },
        ]
    );
}
