//! Malformed input: every truncation and every bit flip is an error, never a panic or a huge
//! allocation.

use super::*;

/// Read everything through the full pipeline; any error is fine, a panic is not.
fn try_pipeline(open: impl FnOnce() -> rigid_arrow::Result<IpcReader>) -> Result<usize, String> {
    let mut r = open().map_err(|e| e.to_string())?;
    let schema = r.schema();
    let o = RecognizeOptions {
        quat_order: Some(QuatOrder::Wxyz),
        ..opts()
    };
    let rec = recognise(&schema, "f", &o);
    let mut scratch = FloatBufs::new();
    let mut rows = 0;
    while let Some(b) = r.next_batch().map_err(|e| e.to_string())? {
        for rc in &rec.roles {
            if let Ok(s) = rc.read(&b.batch, b.first_row, NullPolicy::PassThrough, &mut scratch) {
                rows += s.rows();
            }
        }
    }
    Ok(rows)
}

fn small_file(stream: bool) -> Vec<u8> {
    let d = temp_dir("small");
    let p = d.join(if stream { "s.arrows" } else { "f.arrow" });
    let b = batch(vec![
        ("x", f32s(&[1.0, 2.0])),
        ("y", f32s(&[1.0, 2.0])),
        ("z", f32s(&[1.0, 2.0])),
        ("q", fsl(f64s(&[1., 0., 0., 0., 1., 0., 0., 0.]), 4)),
    ]);
    write_file(&p, &[b], Compression::None);
    std::fs::read(p).unwrap()
}

#[test]
fn every_truncation_is_an_error_not_a_panic() {
    let d = temp_dir("trunc");
    for stream in [false, true] {
        let bytes = small_file(stream);
        let p = d.join("t.arrow");
        for len in 0..bytes.len() {
            std::fs::write(&p, &bytes[..len]).unwrap();
            let r = try_pipeline(|| IpcReader::open(p.to_str().unwrap()));
            let r2 = try_pipeline(|| {
                IpcReader::from_reader("-", Box::new(std::io::Cursor::new(bytes[..len].to_vec())))
            });
            if !stream {
                assert!(
                    r.is_err(),
                    "file truncated at {len} of {} read as {r:?}",
                    bytes.len()
                );
            }
            // A stream cut at a message boundary is a shorter valid stream; elsewhere an error.
            let _ = r2;
        }
    }
}

#[test]
fn every_bit_flip_is_handled() {
    // The file format through its footer (a regular file), the stream format through a
    // pipe-like reader: each flip gives an error or a result, with bounded allocations
    // (arrow-ipc caps a stream's allocation ahead of its bytes at 64 MiB).
    let d = temp_dir("flip");
    let p = d.join("t.arrow");
    for stream in [false, true] {
        let bytes = small_file(stream);
        let mut errors = 0;
        for bit in 0..bytes.len() * 8 {
            let mut b = bytes.clone();
            b[bit / 8] ^= 1 << (bit % 8);
            let big = largest_alloc(|| {
                let r = if stream {
                    try_pipeline(|| IpcReader::from_reader("-", Box::new(std::io::Cursor::new(b))))
                } else if bit % 64 == 0 {
                    // A sample through a real file; the rest in memory through the same path.
                    std::fs::write(&p, &b).unwrap();
                    try_pipeline(|| IpcReader::open(p.to_str().unwrap()))
                } else {
                    try_pipeline(|| IpcReader::from_bytes("f", b))
                };
                errors += usize::from(r.is_err());
            });
            assert!(
                big.0 < ALLOC_CAP,
                "flip of bit {bit} (stream {stream}) allocated {big:?} bytes"
            );
            assert!(
                big.1 < ALLOC_CAP,
                "flip of bit {bit} (stream {stream}) peaked at {big:?} bytes"
            );
        }
        assert!(
            errors > bytes.len(),
            "{errors} errors from {} flips",
            bytes.len() * 8
        );
    }
}

#[test]
fn corrupt_footer_lengths_are_refused_before_allocating() {
    let d = temp_dir("footer");
    let bytes = small_file(false);
    let p = d.join("t.arrow");
    let n = bytes.len();
    for len in [i32::MAX, -1, i32::MIN, (n as i32) - 17, (n as i32) + 1] {
        let mut b = bytes.clone();
        b[n - 10..n - 6].copy_from_slice(&len.to_le_bytes());
        std::fs::write(&p, &b).unwrap();
        let e = IpcReader::open(p.to_str().unwrap()).unwrap_err();
        assert!(
            matches!(e, Error::Malformed { .. } | Error::Ipc { .. }),
            "{e}"
        );
    }
    // A stream whose metadata length says i32::MAX or -1.
    for len in [i32::MAX, -1] {
        let mut b = vec![0xFF; 4];
        b.extend_from_slice(&len.to_le_bytes());
        b.extend_from_slice(&[0; 64]);
        assert!(
            try_pipeline(|| IpcReader::from_reader("-", Box::new(std::io::Cursor::new(b))))
                .is_err()
        );
    }
}
