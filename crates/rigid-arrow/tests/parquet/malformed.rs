//! Malformed Parquet files: errors naming the file (and the row group), never a panic.

use std::fs::File;

use parquet::file::reader::{FileReader, SerializedFileReader};
use rigid_arrow::arrow_array::RecordBatch;
use rigid_arrow::{Compression, Error, Reader};

use super::{Dir, f32s, f64s, write_parquet};

fn small(n: usize) -> RecordBatch {
    let v: Vec<f64> = (0..n).map(|i| i as f64 * 1.5).collect();
    let w: Vec<f32> = (0..n).map(|i| i as f32).collect();
    RecordBatch::try_from_iter([("x", f64s(&v)), ("w", f32s(&w))]).unwrap()
}

/// Open and read all of `path`: the first error, or `None`.
fn read_error(path: &str) -> Option<Error> {
    let mut r = match Reader::open(path) {
        Ok(r) => r,
        Err(e) => return Some(e),
    };
    loop {
        match r.next_batch() {
            Ok(Some(_)) => {}
            Ok(None) => return None,
            Err(e) => {
                // After an error the reader ends.
                assert!(matches!(r.next_batch(), Ok(None)));
                return Some(e);
            }
        }
    }
}

#[test]
fn truncated_footer_and_bad_magic_name_the_file() {
    let d = Dir::new();
    let p = d.path("ok.parquet");
    write_parquet(&p, &[small(100)], None);
    let bytes = std::fs::read(&p).unwrap();

    let cut = d.path("cut.parquet");
    std::fs::write(&cut, &bytes[..bytes.len() - 20]).unwrap();
    let e = read_error(&cut).expect("an error");
    assert!(matches!(e, Error::Malformed { .. }), "{e:?}");
    assert!(e.to_string().contains("cut.parquet"), "{e}");

    let magic = d.path("magic.parquet");
    let mut m = bytes.clone();
    let n = m.len();
    m[n - 4..].copy_from_slice(b"PARX");
    std::fs::write(&magic, &m).unwrap();
    let e = read_error(&magic).expect("an error");
    assert!(e.to_string().contains("magic.parquet"), "{e}");
    assert!(e.to_string().contains("Parquet"), "{e}");
}

#[test]
fn a_corrupt_page_names_the_row_group() {
    let d = Dir::new();
    let p = d.path("ok.parquet");
    write_parquet(&p, &[small(5000)], Some(Compression::Zstd));
    let meta = SerializedFileReader::new(File::open(&p).unwrap()).unwrap();
    let c = meta.metadata().row_group(0).column(0);
    let start = c.data_page_offset() as usize;
    let mut bytes = std::fs::read(&p).unwrap();
    // Garbage over the first page's header and data.
    for b in &mut bytes[start..start + 64] {
        *b = 0xA5;
    }
    let bad = d.path("page.parquet");
    std::fs::write(&bad, &bytes).unwrap();
    let e = read_error(&bad).expect("an error");
    assert!(matches!(e, Error::Malformed { .. }), "{e:?}");
    let s = e.to_string();
    assert!(
        s.contains("page.parquet") && s.contains("row group 0"),
        "{s}"
    );
}

#[test]
fn every_truncation_and_byte_flip_is_an_error_or_a_read_never_a_panic() {
    let d = Dir::new();
    let p = d.path("ok.parquet");
    write_parquet(&p, &[small(40)], Some(Compression::Snappy));
    let bytes = std::fs::read(&p).unwrap();
    let f = d.path("f.parquet");
    for len in 0..bytes.len() {
        std::fs::write(&f, &bytes[..len]).unwrap();
        assert!(
            read_error(&f).is_some(),
            "truncated to {len} bytes read fine"
        );
    }
    for i in 0..bytes.len() {
        let mut m = bytes.clone();
        m[i] ^= 0xFF;
        std::fs::write(&f, &m).unwrap();
        if let Some(e) = read_error(&f) {
            let s = e.to_string();
            assert!(s.contains("f.parquet"), "{s}");
            assert!(!s.contains('\n'), "{s}");
        }
    }
}
