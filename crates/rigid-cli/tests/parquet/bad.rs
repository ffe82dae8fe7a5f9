//! Malformed Parquet input: exit 1, one line naming the file (and the row group), no output.

use crate::common::{Tmp, fails, rigid_stdin};
use crate::{python, rigid_parquet, run_py};

#[test]
fn truncated_footer_corrupt_page_and_wrong_magic_exit_1_naming_the_file() {
    let t = Tmp::new();
    rigid_parquet(&t, "ok.parquet", 5000);
    let bytes = std::fs::read(t.path("ok.parquet")).unwrap();

    std::fs::write(t.path("cut.parquet"), &bytes[..bytes.len() - 100]).unwrap();
    t.run_fails_no_output(
        "transform",
        &["cut.parquet", "out.parquet"],
        &["--pose", "1,0,0,1,0,0,0"],
        &["cut.parquet", "Parquet"],
    );

    let mut m = bytes.clone();
    let n = m.len();
    m[n - 4..].copy_from_slice(b"PAR2");
    std::fs::write(t.path("magic.parquet"), &m).unwrap();
    t.run_fails_no_output(
        "convert",
        &["magic.parquet", "out.arrow"],
        &["--to", "quat"],
        &["magic.parquet"],
    );

    // Garbage over the header of the first page (the first column chunk starts after the
    // leading magic).
    let mut c = bytes.clone();
    for b in &mut c[4..68] {
        *b = 0x5A;
    }
    std::fs::write(t.path("page.parquet"), &c).unwrap();
    t.run_fails_no_output(
        "transform",
        &["page.parquet", "out.parquet"],
        &["--pose", "1,0,0,1,0,0,0"],
        &["page.parquet", "row group 0"],
    );
    let files = t.files();
    assert!(
        !files
            .iter()
            .any(|f| f.starts_with("out") || f.starts_with(".out")),
        "{files:?}"
    );
}

#[test]
fn parquet_on_stdin_is_refused_naming_stdin() {
    let t = Tmp::new();
    rigid_parquet(&t, "ok.parquet", 10);
    let bytes = std::fs::read(t.path("ok.parquet")).unwrap();
    let out = t.path("out.parquet");
    let o = rigid_stdin(&["transform", "-", &out, "--pose", "1,0,0,1,0,0,0"], &bytes);
    fails(&o, 1, &["-:", "Parquet", "seeking"]);
    assert!(!t.has("out.parquet"));
}

#[test]
fn a_brotli_file_is_refused_naming_the_row_group_and_column() {
    let Some(py) = python("a_brotli_file_is_refused_naming_the_row_group_and_column") else {
        return;
    };
    let t = Tmp::new();
    run_py(
        &py,
        &format!(
            r#"
import pyarrow as pa, pyarrow.parquet as pq
pq.write_table(pa.table({{"x": [1.0, 2.0], "y": [0.0, 0.0], "z": [0.0, 0.0]}}), {p:?},
               compression="brotli")
"#,
            p = t.path("b.parquet")
        ),
    );
    t.run_fails_no_output(
        "transform",
        &["b.parquet", "out.parquet"],
        &["--pose", "1,0,0,1,0,0,0"],
        &["b.parquet", "row group 0", "column 'x'", "brotli"],
    );
}
