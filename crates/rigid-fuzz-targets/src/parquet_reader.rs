//! The Parquet reader target: arbitrary bytes as a Parquet file read through
//! [`rigid_arrow::Reader`] (the path rigid's commands take), then schema recognition and every
//! recognised role's slices of every batch, and a projected read.
//!
//! The Parquet reader needs a file it can seek in, so the bytes are written to a scratch file
//! of this process and thread (in `/dev/shm` when there is one, the temporary folder
//! otherwise), overwritten by each input.

use std::path::PathBuf;

use rigid_arrow::{
    FloatBufs, FloatSlices, NullPolicy, QuatOrder, Reader, RecognizeOptions, recognise,
};

/// Most batches read from one input.
const MAX_BATCHES: usize = 4096;
/// Most rows in one batch handed out by the Parquet reader.
const BATCH_ROWS: usize = 1 << 16;

thread_local! {
    static SCRATCH: PathBuf = {
        let dir = std::path::Path::new("/dev/shm");
        let dir = if dir.is_dir() { dir.to_owned() } else { std::env::temp_dir() };
        let id = format!("{:?}", std::thread::current().id())
            .chars()
            .filter(char::is_ascii_digit)
            .collect::<String>();
        dir.join(format!("rigid-fuzz-parquet-{}-{id}.parquet", std::process::id()))
    };
}

/// Every slice has one value per row (reading them touches every byte).
fn check_slices(s: &FloatSlices<'_>, width: usize, rows: usize) {
    match s {
        FloatSlices::F32(v) => {
            assert_eq!(v.len(), width);
            for c in v {
                assert_eq!(c.len(), rows);
                std::hint::black_box(c.iter().fold(0u32, |a, x| a ^ x.to_bits()));
            }
        }
        FloatSlices::F64(v) => {
            assert_eq!(v.len(), width);
            for c in v {
                assert_eq!(c.len(), rows);
                std::hint::black_box(c.iter().fold(0u64, |a, x| a ^ x.to_bits()));
            }
        }
    }
}

/// Read all of `path` (projected to `keep` when given): row numbers, batch sizes, the row
/// count of the footer, the roles' slices. Errors are fine; panics and inconsistencies not.
fn read(path: &str, keep: Option<&[usize]>) {
    let Ok(mut reader) = Reader::open(path) else {
        return;
    };
    let total = reader.total_rows();
    let schema = reader.schema();
    if let Some(k) = keep {
        let k: Vec<usize> = k
            .iter()
            .copied()
            .filter(|&i| i < schema.fields().len())
            .collect();
        reader.project(&k).expect("in-range projection");
        assert_eq!(reader.schema().fields().len(), schema.fields().len());
    }
    let options = RecognizeOptions {
        quat_order: Some(QuatOrder::Wxyz),
        ..RecognizeOptions::default()
    };
    let rec = recognise(&reader.schema(), path, &options);
    for p in &rec.problems {
        let _ = p.to_string();
    }
    let mut scratch = FloatBufs::new();
    let mut rows = 0u64;
    for _ in 0..MAX_BATCHES {
        let b = match reader.next_batch() {
            Ok(Some(b)) => b,
            Ok(None) => {
                if keep.is_none() {
                    assert_eq!(Some(rows), total, "rows read and the footer's count");
                }
                break;
            }
            Err(e) => {
                let _ = e.to_string();
                assert!(
                    matches!(reader.next_batch(), Ok(None)),
                    "read after an error"
                );
                break;
            }
        };
        assert_eq!(b.first_row, rows);
        assert!(b.batch.num_rows() <= BATCH_ROWS && b.batch.num_rows() > 0);
        assert_eq!(b.batch.schema().fields(), reader.schema().fields());
        rows += b.batch.num_rows() as u64;
        for rc in &rec.roles {
            for policy in [NullPolicy::Error, NullPolicy::PassThrough] {
                match rc.read(&b.batch, b.first_row, policy, &mut scratch) {
                    Ok(s) => check_slices(&s, rc.role.width(), b.batch.num_rows()),
                    Err(e) => {
                        let _ = e.to_string();
                    }
                }
            }
        }
    }
    assert_eq!(reader.rows_read(), rows);
    assert!(total.is_some_and(|t| rows <= t));
}

/// Fuzz body: `data` as a Parquet file through [`Reader::open`], read whole and projected to
/// its first and last columns.
pub fn parquet_reader(data: &[u8]) {
    let path = SCRATCH.with(Clone::clone);
    if std::fs::write(&path, data).is_err() {
        return;
    }
    let p = path.to_string_lossy().into_owned();
    read(&p, None);
    read(&p, Some(&[0, usize::MAX >> 1]));
    let _ = std::fs::remove_file(&path);
}
