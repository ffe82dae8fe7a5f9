//! The LAS/LAZ reader target: arbitrary bytes as a `.las` file, opened by content through
//! [`rigid_arrow::Reader`] (the LAS reader checks the header against the file's size, then
//! decodes the records, LAZ through `laz`), every batch read, and what was read written back as
//! LAS through [`rigid_arrow::Writer`] (the carried header from the input's metadata).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};

use rigid_arrow::{Reader, WriteOptions, Writer};

/// Most batches read from one input (64 Ki points each).
const MAX_BATCHES: usize = 64;

static N: AtomicU64 = AtomicU64::new(0);

/// A file of this process in the temporary folder, removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(ext: &str) -> Self {
        Self(std::env::temp_dir().join(format!(
            "rigid-fuzz-las-{}-{}.{ext}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        )))
    }
    fn name(&self) -> String {
        self.0.to_string_lossy().into_owned()
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Read `data` as a LAS/LAZ file: errors are fine; a panic, a batch of the wrong shape, more
/// rows than the header promised, or an output left behind by a failed write are not.
pub fn las_reader(data: &[u8]) {
    let input = TempFile::new("las");
    if std::fs::write(&input.0, data).is_err() {
        return;
    }
    let name = input.name();
    let Ok(mut reader) = Reader::open(&name) else {
        return;
    };
    let schema = reader.schema();
    let total = reader.total_rows();
    let mut batches = Vec::new();
    let mut rows = 0u64;
    let mut complete = false;
    for _ in 0..MAX_BATCHES {
        match reader.next_batch() {
            Ok(Some(b)) => {
                assert_eq!(b.batch.schema(), schema, "a batch of another schema");
                assert_eq!(b.first_row, rows, "rows out of order");
                assert!(b.batch.num_rows() <= 64 * 1024, "an oversized batch");
                rows += b.batch.num_rows() as u64;
                assert_eq!(reader.rows_read(), rows);
                if let Some(t) = total {
                    assert!(rows <= t, "{rows} rows read of {t} promised");
                }
                batches.push(b.batch);
            }
            Ok(None) => {
                complete = true;
                break;
            }
            Err(e) => {
                assert!(
                    e.to_string().contains(&name),
                    "an error not naming the file: {e}"
                );
                return;
            }
        }
    }
    if complete && let Some(t) = total {
        assert_eq!(rows, t, "ended after {rows} rows of {t}");
    }
    // Write what was read back, as a command does.
    let out = TempFile::new("las");
    let written =
        Writer::create(&out.name(), &schema, &WriteOptions::default()).and_then(|mut w| {
            for b in &batches {
                w.write(b)?;
            }
            w.finish()
        });
    if written.is_err() {
        assert!(!out.0.exists(), "a failed write left its output");
    }
}
