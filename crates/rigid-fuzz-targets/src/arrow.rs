//! The Arrow IPC targets: reading, recognising and slicing arbitrary bytes.

use std::io::Cursor;

use rigid_arrow::{
    FloatBufs, FloatSlices, IpcReader, MatrixOrder, NullPolicy, QuatOrder, RecognizeOptions,
    find_role, recognise,
};

/// Most batches read from one input (bounds the time per input; a batch costs at least a few
/// bytes of input, so real inputs stay far below).
const MAX_BATCHES: usize = 4096;

/// The option sets every schema is recognised under: the defaults, both quaternion orders, the
/// column-major matrix order and a named weight column.
fn option_sets() -> [RecognizeOptions; 3] {
    [
        RecognizeOptions::default(),
        RecognizeOptions {
            quat_order: Some(QuatOrder::Wxyz),
            weight_column: Some("weight".to_owned()),
            ..RecognizeOptions::default()
        },
        RecognizeOptions {
            quat_order: Some(QuatOrder::Xyzw),
            matrix_order: MatrixOrder::ColumnMajor,
            ..RecognizeOptions::default()
        },
    ]
}

/// Read everything `open` gives: recognition under every option set, then each role of each
/// batch with both null policies. Errors are fine; panics, and slices that disagree with the
/// batch, are not.
fn pipeline(open: impl FnOnce() -> rigid_arrow::Result<IpcReader>) {
    let Ok(mut reader) = open() else { return };
    let schema = reader.schema();
    let name = reader.file_name().to_owned();
    let mut roles = Vec::new();
    for o in option_sets() {
        let rec = recognise(&schema, &name, &o);
        // Messages of problems must format (they name columns and types from the input).
        for p in &rec.problems {
            let _ = p.to_string();
        }
        for rc in rec.roles {
            // `recognise` and `find_role` agree.
            let again = find_role(&schema, &name, rc.role, &o)
                .unwrap_or_else(|e| panic!("recognised {} but find_role says {e}", rc.role));
            assert_eq!(again, rc, "recognise and find_role differ");
            assert_eq!(rc.components.len(), rc.role.width());
            assert_eq!(rc.names.len(), rc.role.width());
            let _ = rc.column_names(&schema);
            if !roles.contains(&rc) {
                roles.push(rc);
            }
        }
    }
    let mut scratch = FloatBufs::new();
    let mut rows = 0u64;
    for _ in 0..MAX_BATCHES {
        let b = match reader.next_batch() {
            Ok(Some(b)) => b,
            Ok(None) => break,
            Err(e) => {
                let _ = e.to_string();
                // After an error the reader ends.
                assert!(matches!(reader.next_batch(), Ok(None)));
                break;
            }
        };
        assert_eq!(b.first_row, rows, "row offsets of batches");
        rows += b.batch.num_rows() as u64;
        for rc in &roles {
            let _ = rc.row_nulls(&b.batch);
            let strict = rc.check_nulls(&b.batch, b.first_row);
            for policy in [NullPolicy::Error, NullPolicy::PassThrough] {
                match rc.read(&b.batch, b.first_row, policy, &mut scratch) {
                    Ok(s) => {
                        assert_eq!(s.float_type(), rc.float);
                        check_slices(&s, rc.role.width(), b.batch.num_rows());
                        if policy == NullPolicy::Error {
                            assert!(strict.is_ok(), "read passed a null that check_nulls found");
                        }
                    }
                    Err(e) => {
                        let _ = e.to_string();
                    }
                }
            }
        }
    }
    assert_eq!(reader.rows_read(), rows);
}

/// Every component slice has one value per row (and reading them touches every byte).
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

/// Fuzz body: arbitrary bytes as an in-memory input ([`IpcReader::from_bytes`]: the IPC file
/// format through its checked footer when the bytes start with `ARROW1`, the stream reader
/// otherwise), then recognition and every role's slices of every batch.
pub fn arrow_file(data: &[u8]) {
    pipeline(|| IpcReader::from_bytes("fuzz.arrow", data.to_vec()));
}

/// Fuzz body: arbitrary bytes through the sequential stream reader
/// ([`IpcReader::from_reader`], as stdin or a pipe is read; the file format's embedded stream
/// is read and its footer ignored), then recognition and every role's slices of every batch.
pub fn arrow_stream(data: &[u8]) {
    pipeline(|| IpcReader::from_reader("-", Box::new(Cursor::new(data.to_vec()))));
}
