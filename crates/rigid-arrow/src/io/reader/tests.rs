use super::*;
use arrow_array::Float64Array;
use arrow_ipc::writer::{FileWriter, StreamWriter};
use arrow_schema::{DataType, Field, Schema};
use std::sync::Arc;

fn batches(sizes: &[usize]) -> (SchemaRef, Vec<RecordBatch>) {
    let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
    let b = sizes
        .iter()
        .map(|&n| {
            let col = Float64Array::from_iter_values((0..n).map(|i| i as f64));
            RecordBatch::try_new(schema.clone(), vec![Arc::new(col)]).unwrap()
        })
        .collect();
    (schema, b)
}

fn file_bytes(sizes: &[usize]) -> Vec<u8> {
    let (schema, b) = batches(sizes);
    let mut w = FileWriter::try_new(Vec::new(), &schema).unwrap();
    for x in &b {
        w.write(x).unwrap();
    }
    w.into_inner().unwrap()
}

fn stream_bytes(sizes: &[usize]) -> Vec<u8> {
    let (schema, b) = batches(sizes);
    let mut w = StreamWriter::try_new(Vec::new(), &schema).unwrap();
    for x in &b {
        w.write(x).unwrap();
    }
    w.into_inner().unwrap()
}

fn read_all_rows(r: &mut IpcReader) -> u64 {
    let mut n = 0;
    while let Some(b) = r.next_batch().unwrap() {
        n += b.batch.num_rows() as u64;
    }
    n
}

#[test]
fn total_rows_of_files_is_the_sum_of_their_batches() {
    for sizes in [
        &[1000, 1, 4096][..],
        &[0, 7, 0, 0, 3, 0][..],
        &[0][..],
        &[][..],
        &[65_536; 5][..],
    ] {
        let mut r = IpcReader::from_bytes("t.arrow", file_bytes(sizes)).unwrap();
        let want: u64 = sizes.iter().map(|&n| n as u64).sum();
        assert_eq!(r.total_rows(), Some(want), "{sizes:?}");
        assert_eq!(read_all_rows(&mut r), want, "{sizes:?}");
        // Unchanged by reading.
        assert_eq!(r.total_rows(), Some(want), "{sizes:?}");
    }
}

#[test]
fn total_rows_of_an_opened_file_and_unknown_for_streams() {
    let d = std::env::temp_dir().join(format!("rigid-arrow-total-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let f = d.join("three.arrow");
    std::fs::write(&f, file_bytes(&[10, 20, 30])).unwrap();
    let r = IpcReader::open(f.to_str().unwrap()).unwrap();
    assert_eq!(r.total_rows(), Some(60));
    // The same stream on disk, in memory, and a file read sequentially (as from a pipe):
    // the rows are not known before reading them.
    let s = d.join("three.arrows");
    std::fs::write(&s, stream_bytes(&[10, 20, 30])).unwrap();
    let mut r = IpcReader::open(s.to_str().unwrap()).unwrap();
    assert_eq!(r.total_rows(), None);
    assert_eq!(read_all_rows(&mut r), 60);
    let r = IpcReader::from_bytes("s", stream_bytes(&[5])).unwrap();
    assert_eq!(r.total_rows(), None);
    let mut r = IpcReader::from_reader("pipe", Box::new(Cursor::new(file_bytes(&[4, 5])))).unwrap();
    assert_eq!(r.format(), InputFormat::File);
    assert_eq!(r.total_rows(), None);
    assert_eq!(read_all_rows(&mut r), 9);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn unreadable_batch_metadata_leaves_the_total_unknown() {
    let mut bytes = file_bytes(&[10, 20]);
    // The first record batch message follows the schema message; its flatbuffer (after
    // the continuation marker and length) is overwritten, the footer left intact.
    let footer_len =
        i32::from_le_bytes(bytes[bytes.len() - 10..bytes.len() - 6].try_into().unwrap());
    let start = bytes.len() - 10 - footer_len as usize;
    let footer = arrow_ipc::root_as_footer(&bytes[start..bytes.len() - 10]).unwrap();
    let b0 = footer.recordBatches().unwrap().get(0);
    let (off, meta) = (b0.offset() as usize, b0.metaDataLength() as usize);
    assert_eq!(&bytes[off..off + 4], &CONTINUATION);
    for x in &mut bytes[off + 8..off + meta] {
        *x = 0xAB;
    }
    // Opening reads only the footer and schema, so it succeeds; the batch then fails.
    let mut r = IpcReader::from_bytes("bad.arrow", bytes).unwrap();
    assert_eq!(r.total_rows(), None);
    assert!(r.next_batch().is_err());
}

fn seq(bytes: Vec<u8>) -> Result<u64> {
    let mut r = IpcReader::from_reader("pipe", Box::new(Cursor::new(bytes)))?;
    let mut n = 0;
    while let Some(b) = r.next_batch()? {
        n += b.batch.num_rows() as u64;
    }
    // The end stays the end.
    assert!(r.next_batch()?.is_none());
    Ok(n)
}

fn err_of(bytes: Vec<u8>) -> String {
    seq(bytes).unwrap_err().to_string()
}

#[test]
fn a_file_read_sequentially_must_end_with_its_footer() {
    let full = file_bytes(&[100; 10]);
    assert_eq!(seq(full.clone()).unwrap(), 1000);
    // Cut anywhere (at a message boundary or not, in the footer, in the trailing magic):
    // an error, never a part of the rows.
    for cut in (0..full.len()).step_by(37).chain([full.len() - 1]) {
        assert!(seq(full[..cut].to_vec()).is_err(), "{cut}");
    }
    // Cut where the sixth batch begins (the footer's block 5), the message names the end.
    let footer_len = i32::from_le_bytes(full[full.len() - 10..full.len() - 6].try_into().unwrap());
    let start = full.len() - 10 - footer_len as usize;
    let footer = arrow_ipc::root_as_footer(&full[start..full.len() - 10]).unwrap();
    let sixth = footer.recordBatches().unwrap().get(5).offset() as usize;
    assert_eq!(
        err_of(full[..sixth].to_vec()),
        format!(
            "pipe: truncated Arrow IPC file: it ends at byte {sixth} without its \
             end-of-stream marker and footer"
        )
    );
    // Cut in the footer.
    let e = err_of(full[..full.len() - 1].to_vec());
    assert!(
        e.starts_with("pipe: truncated Arrow IPC file: no complete footer"),
        "{e}"
    );
}

#[test]
fn data_after_the_end_is_an_error() {
    let s1 = stream_bytes(&[3]);
    let s2 = stream_bytes(&[4]);
    let both = [s1.clone(), s2].concat();
    assert_eq!(
        err_of(both),
        format!(
            "pipe: data after the end of the Arrow stream at byte {}: concatenated streams \
             are not one stream",
            s1.len()
        )
    );
    // One stray byte after the marker, read from memory (as a stream on disk is read).
    let mut r = IpcReader::from_bytes("s.arrows", [s1.clone(), vec![0]].concat()).unwrap();
    assert!(r.next_batch().unwrap().is_some());
    let e = r.next_batch().unwrap_err().to_string();
    assert!(
        e.starts_with("s.arrows: data after the end of the Arrow stream"),
        "{e}"
    );
    assert!(r.next_batch().unwrap().is_none());
    // The file format followed by anything (another file, garbage).
    let f = file_bytes(&[2, 3]);
    for tail in [&b"garbage"[..], &b"\0"[..], &f[..]] {
        assert_eq!(
            err_of([f.clone(), tail.to_vec()].concat()),
            format!(
                "pipe: data after the end of the Arrow IPC file at byte {}: concatenated \
                 files are not one file",
                f.len()
            )
        );
    }
}

#[test]
fn a_stream_may_end_without_its_marker_at_a_message_boundary() {
    let s = stream_bytes(&[5, 6, 7]);
    // Without the 8-byte end-of-stream marker: every row.
    let cut = s[..s.len() - 8].to_vec();
    assert_eq!(seq(cut.clone()).unwrap(), 18);
    assert_eq!(seq(s.clone()).unwrap(), 18);
    // The legacy 4-byte marker.
    let legacy = [cut.clone(), vec![0; 4]].concat();
    assert_eq!(seq(legacy).unwrap(), 18);
    // 1 to 3 bytes of a next message are not an end.
    for k in 1..4 {
        let e = err_of(s[..s.len() - 8 + k].to_vec());
        assert_eq!(
            e,
            format!(
                "pipe: truncated Arrow IPC stream: {k} bytes of an incomplete message at byte {}",
                s.len() - 8
            )
        );
    }
}

#[test]
fn batch_length_rejects_short_and_foreign_metadata() {
    assert_eq!(batch_length(&[]), None);
    assert_eq!(batch_length(&CONTINUATION), None);
    assert_eq!(
        batch_length(&[0xFF, 0xFF, 0xFF, 0xFF, 200, 0, 0, 0, 1, 2]),
        None
    );
    assert_eq!(
        batch_length(&[0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]),
        None
    );
    // The schema message of a stream is not a record batch.
    let s = stream_bytes(&[]);
    let len = i32::from_le_bytes(s[4..8].try_into().unwrap()) as usize;
    assert_eq!(batch_length(&s[..8 + len]), None);
}
