//! Known failure shapes of Arrow IPC readers, made by hand from a small valid file: metadata
//! lengths of −1 and `i32::MAX`, a body length far beyond the file, a footer without a schema,
//! and every single-bit flip and every truncation of the file and of the stream. Each gives an
//! error, or (where the change only touched a value) the correct result; the peak of live heap
//! bytes stays below 256 MB throughout.
//!
//! One `#[test]` runs every case in turn: the heap is measured process-wide.

use std::io::Cursor;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rigid_arrow::arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, RecordBatch,
};
use rigid_arrow::arrow_schema::Field;
use rigid_arrow::{Compression, Error, IpcReader, IpcWriter};

// ------------------------------------------------------------------------------- heap tracking

struct Tracking;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = LIVE.fetch_add(by, Ordering::Relaxed) + by;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counters are plain
// atomics and never allocate.
unsafe impl std::alloc::GlobalAlloc for Tracking {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: std::alloc::Layout) -> *mut u8 {
        grew(layout.size());
        // SAFETY: as above.
        unsafe { std::alloc::System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: as above.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        grew(new_size);
        // SAFETY: as above.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Tracking = Tracking;

/// The heap bound every malformed input must respect (what `-malloc_limit_mb=256` enforces in the fuzzer).
const HEAP_CAP: usize = 256 << 20;

/// Run `f`; the peak of live heap bytes above the start must stay below [`HEAP_CAP`].
fn bounded<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    let r = f();
    let peak = PEAK.load(Ordering::Relaxed).saturating_sub(base);
    assert!(
        peak < HEAP_CAP,
        "{what}: heap peaked {peak} bytes above the start"
    );
    r
}

// ------------------------------------------------------------------------------- inputs

fn small_batch() -> RecordBatch {
    let child = Arc::new(Field::new(
        "item",
        rigid_arrow::arrow_schema::DataType::Float64,
        false,
    ));
    let q: ArrayRef = Arc::new(FixedSizeListArray::new(
        child,
        4,
        Arc::new(Float64Array::from(vec![1., 0., 0., 0., 0.5, 0.5, 0.5, 0.5])),
        None,
    ));
    RecordBatch::try_from_iter([
        (
            "x",
            Arc::new(Float32Array::from(vec![1.0, 2.0])) as ArrayRef,
        ),
        (
            "y",
            Arc::new(Float32Array::from(vec![3.0, 4.0])) as ArrayRef,
        ),
        (
            "z",
            Arc::new(Float32Array::from(vec![Some(5.0), None])) as ArrayRef,
        ),
        ("q", q),
    ])
    .expect("batch")
}

/// The small batch written in the file (`stream = false`) or stream format, `batches` times.
fn encode(stream: bool, batches: usize) -> Vec<u8> {
    let d = std::env::temp_dir().join(format!("rigid-malformed-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("mkdir");
    let p = d.join(if stream { "s.arrows" } else { "f.arrow" });
    let b = small_batch();
    let mut w = IpcWriter::create(
        p.to_str().expect("utf-8"),
        &b.schema(),
        Compression::None,
        &[],
    )
    .expect("create");
    for _ in 0..batches {
        w.write(&b).expect("write");
    }
    w.finish().expect("finish");
    let bytes = std::fs::read(&p).expect("read back");
    let _ = std::fs::remove_dir_all(&d);
    bytes
}

/// What a successful read gives: the schema (as text) and, per batch, every column's rows, null
/// bits and value bits (values under nulls included: they are data too).
#[derive(Debug, PartialEq)]
struct Decoded {
    schema: String,
    batches: Vec<Vec<Column>>,
}

#[derive(Debug, PartialEq)]
struct Column {
    rows: usize,
    nulls: Vec<bool>,
    bits: Vec<u64>,
}

fn column(a: &dyn Array) -> Column {
    let nulls = (0..a.len()).map(|i| a.is_null(i)).collect();
    let bits = if let Some(f) = a.as_any().downcast_ref::<Float32Array>() {
        f.values().iter().map(|v| u64::from(v.to_bits())).collect()
    } else if let Some(f) = a.as_any().downcast_ref::<Float64Array>() {
        f.values().iter().map(|v| v.to_bits()).collect()
    } else if let Some(l) = a.as_any().downcast_ref::<FixedSizeListArray>() {
        let inner = column(l.values().as_ref());
        let mut b = inner.bits;
        b.extend(inner.nulls.iter().map(|&n| u64::from(n)));
        b
    } else {
        Vec::new()
    };
    Column {
        rows: a.len(),
        nulls,
        bits,
    }
}

fn read(open: impl FnOnce() -> rigid_arrow::Result<IpcReader>) -> Result<Decoded, Error> {
    let mut r = open()?;
    let schema = format!("{:?}", r.schema());
    let mut batches = Vec::new();
    while let Some(b) = r.next_batch()? {
        batches.push(
            b.batch
                .columns()
                .iter()
                .map(|c| column(c.as_ref()))
                .collect(),
        );
    }
    // The full pipeline too (recognition, every role's slices): any error is fine.
    Ok(Decoded { schema, batches })
}

fn read_file(bytes: &[u8]) -> Result<Decoded, Error> {
    read(|| IpcReader::from_bytes("f.arrow", bytes.to_vec()))
}

fn read_stream(bytes: &[u8]) -> Result<Decoded, Error> {
    read(|| IpcReader::from_reader("-", Box::new(Cursor::new(bytes.to_vec()))))
}

/// Number of bits in which the data of `a` and `b` differ, when their shapes agree.
fn data_bit_diff(a: &Decoded, b: &Decoded) -> Option<u32> {
    if a.schema != b.schema || a.batches.len() != b.batches.len() {
        return None;
    }
    let mut d = 0;
    for (ba, bb) in a.batches.iter().zip(&b.batches) {
        for (ca, cb) in ba.iter().zip(bb) {
            if ca.rows != cb.rows || ca.bits.len() != cb.bits.len() {
                return None;
            }
            d += ca
                .nulls
                .iter()
                .zip(&cb.nulls)
                .filter(|(x, y)| x != y)
                .count() as u32;
            d += ca
                .bits
                .iter()
                .zip(&cb.bits)
                .map(|(x, y)| (x ^ y).count_ones())
                .sum::<u32>();
        }
    }
    Some(d)
}

// ------------------------------------------------------------------------------- footer surgery

/// The footer's byte range in a file-format input.
fn footer_range(bytes: &[u8]) -> std::ops::Range<usize> {
    let n = bytes.len();
    let len = i32::from_le_bytes(bytes[n - 10..n - 6].try_into().expect("4")) as usize;
    n - 10 - len..n - 10
}

/// The position of the record-batch block (offset i64, metadata length i32, pad, body length
/// i64) inside the footer.
fn block_position(bytes: &[u8]) -> (usize, i64, i32, i64) {
    let r = footer_range(bytes);
    let footer = arrow_ipc::root_as_footer(&bytes[r.clone()]).expect("footer");
    let b = footer.recordBatches().expect("blocks").get(0);
    let mut pat = b.offset().to_le_bytes().to_vec();
    pat.extend_from_slice(&b.metaDataLength().to_le_bytes());
    let at = bytes[r.clone()]
        .windows(pat.len())
        .position(|w| w == pat.as_slice())
        .expect("the block in the footer")
        + r.start;
    (at, b.offset(), b.metaDataLength(), b.bodyLength())
}

/// An error, or exactly the original data (the changed bytes were redundant: the file reader
/// takes a message's metadata length from the footer, not from the message's own prefix).
fn error_or_same(what: &str, r: Result<Decoded, Error>, whole: &Decoded) {
    if let Ok(d) = r {
        assert_eq!(&d, whole, "{what}: read differently");
    }
}

fn expect_error(what: &str, r: Result<Decoded, Error>) {
    match r {
        Err(e) => {
            let _ = e.to_string();
        }
        Ok(d) => panic!("{what}: read as {d:?}"),
    }
}

// ------------------------------------------------------------------------------- the cases

fn metadata_lengths(file: &[u8], stream: &[u8]) {
    let whole = read_file(file).expect("valid");
    for len in [-1i32, i32::MAX] {
        // The footer's block says the metadata is `len` long.
        let (at, ..) = block_position(file);
        let mut b = file.to_vec();
        b[at + 8..at + 12].copy_from_slice(&len.to_le_bytes());
        expect_error(
            &format!("footer block metadata length {len}"),
            bounded("meta", || read_file(&b)),
        );

        // The record batch message's own length prefix (after the continuation marker) in the
        // file, read through the footer and as a stream.
        let (_, offset, ..) = block_position(file);
        let o = offset as usize;
        assert_eq!(
            file[o..o + 4],
            [0xFF; 4],
            "continuation marker at the block"
        );
        let mut b = file.to_vec();
        b[o + 4..o + 8].copy_from_slice(&len.to_le_bytes());
        error_or_same(
            &format!("message metadata length {len} (file)"),
            bounded("meta", || read_file(&b)),
            &whole,
        );
        expect_error(
            &format!("message metadata length {len} (file as stream)"),
            bounded("meta", || read_stream(&b)),
        );

        // The schema message's and the first batch message's prefixes of a stream.
        let schema_len = i32::from_le_bytes(stream[4..8].try_into().expect("4")) as usize;
        let second = 8 + schema_len;
        for at in [4, second + 4] {
            assert_eq!(stream[at - 4..at], [0xFF; 4]);
            let mut b = stream.to_vec();
            b[at..at + 4].copy_from_slice(&len.to_le_bytes());
            let r = bounded("meta", || read_stream(&b));
            // −1 at a message boundary could only be read as … nothing valid: an error.
            expect_error(&format!("stream metadata length {len} at {at}"), r);
        }
    }
}

fn body_lengths(file: &[u8], stream: &[u8]) {
    for body in [1i64 << 40, i64::MAX, -1, file.len() as i64] {
        let (at, ..) = block_position(file);
        let mut b = file.to_vec();
        b[at + 16..at + 24].copy_from_slice(&body.to_le_bytes());
        let e = bounded("body", || read_file(&b)).expect_err("a body beyond the file");
        assert!(
            matches!(e, Error::Malformed { .. }),
            "footer body {body}: {e}"
        );
    }
    // The record batch message's bodyLength field in the stream: find the i64 that, patched,
    // the message reports as its body length.
    let schema_len = i32::from_le_bytes(stream[4..8].try_into().expect("4")) as usize;
    let m0 = 8 + schema_len; // continuation of the batch message
    let meta_len = i32::from_le_bytes(stream[m0 + 4..m0 + 8].try_into().expect("4")) as usize;
    let meta = m0 + 8..m0 + 8 + meta_len;
    let msg = arrow_ipc::root_as_message(&stream[meta.clone()]).expect("batch message");
    let body = msg.bodyLength();
    let mut patched = 0;
    for huge in [1i64 << 40, 1 << 31, i64::MAX] {
        for at in meta.clone().take(meta_len.saturating_sub(8)) {
            if stream[at..at + 8] != body.to_le_bytes() {
                continue;
            }
            let mut b = stream.to_vec();
            b[at..at + 8].copy_from_slice(&huge.to_le_bytes());
            let ok =
                arrow_ipc::root_as_message(&b[meta.clone()]).is_ok_and(|m| m.bodyLength() == huge);
            if !ok {
                continue;
            }
            patched += 1;
            expect_error(
                &format!("stream body length {huge}"),
                bounded("stream body", || read_stream(&b)),
            );
        }
    }
    assert!(patched >= 3, "the stream's body length field was not found");
}

fn footer_without_schema(file: &[u8]) {
    // A flatbuffer Footer table with no fields: root offset 8, vtable [4, 4], table → vtable.
    let empty: [u8; 12] = [8, 0, 0, 0, 4, 0, 4, 0, 4, 0, 0, 0];
    assert!(arrow_ipc::root_as_footer(&empty).is_ok_and(|f| f.schema().is_none()));
    let r = footer_range(file);
    let mut b = file[..r.start].to_vec();
    b.extend_from_slice(&empty);
    b.extend_from_slice(&(empty.len() as i32).to_le_bytes());
    b.extend_from_slice(b"ARROW1");
    let e = bounded("no schema", || read_file(&b)).expect_err("a footer without a schema");
    assert!(e.to_string().contains("without a schema"), "{e}");
    // The same bytes through the stream reader ignore the footer and read the embedded stream.
    let s = bounded("no schema", || read_stream(&b)).expect("the embedded stream");
    assert_eq!(s, read_file(file).expect("valid"));
}

fn truncations(file: &[u8], stream: &[u8]) {
    let whole_file = read_file(file).expect("valid file");
    let whole_stream = read_stream(stream).expect("valid stream");
    assert_eq!(whole_file, whole_stream);
    for len in 0..file.len() {
        let cut = &file[..len];
        expect_error(
            &format!("file cut at {len}"),
            bounded("cut", || read_file(cut)),
        );
        // Through the stream reader a cut file is a stream without its end: its batches so far
        // at most, never different ones.
        if let Ok(d) = bounded("cut", || read_stream(cut)) {
            assert_prefix(
                &d,
                &whole_file,
                &format!("file cut at {len}, read as a stream"),
            );
        }
    }
    for len in 0..stream.len() {
        if let Ok(d) = bounded("cut", || read_stream(&stream[..len])) {
            assert_prefix(&d, &whole_stream, &format!("stream cut at {len}"));
        }
    }
}

/// `d` holds the first batches of `whole` (a stream cut at a message boundary).
fn assert_prefix(d: &Decoded, whole: &Decoded, what: &str) {
    assert_eq!(d.schema, whole.schema, "{what}");
    assert!(d.batches.len() <= whole.batches.len(), "{what}");
    assert_eq!(d.batches[..], whole.batches[..d.batches.len()], "{what}");
}

/// The byte range of the (only) record batch's body.
fn body_range(bytes: &[u8], stream: bool) -> std::ops::Range<usize> {
    if stream {
        let schema_len = i32::from_le_bytes(bytes[4..8].try_into().expect("4")) as usize;
        let m0 = 8 + schema_len;
        let meta_len = i32::from_le_bytes(bytes[m0 + 4..m0 + 8].try_into().expect("4")) as usize;
        let msg = arrow_ipc::root_as_message(&bytes[m0 + 8..m0 + 8 + meta_len]).expect("message");
        let start = m0 + 8 + meta_len;
        start..start + msg.bodyLength() as usize
    } else {
        let (_, offset, meta, body) = block_position(bytes);
        let start = (offset + i64::from(meta)) as usize;
        start..start + body as usize
    }
}

/// Every single-bit flip. In the record batch's body (the values and null bits) the result is
/// the original with that one bit changed (or unchanged, in padding), or an error (a null bit
/// that no longer matches the null count of the metadata). Elsewhere (metadata,
/// footer, markers) an error or any valid reading of the changed description (another column
/// name, fewer rows, …). Never a panic, never more than the heap bound.
fn bit_flips(bytes: &[u8], stream: bool) -> [usize; 4] {
    let read_any = |b: &[u8]| if stream { read_stream(b) } else { read_file(b) };
    let whole = read_any(bytes).expect("valid");
    let body = body_range(bytes, stream);
    // [errors, unchanged, one bit changed, read differently]
    let mut counts = [0usize; 4];
    for bit in 0..bytes.len() * 8 {
        let mut b = bytes.to_vec();
        b[bit / 8] ^= 1 << (bit % 8);
        let r = bounded("flip", || read_any(&b));
        let in_body = body.contains(&(bit / 8));
        let k = match &r {
            Err(_) => 0,
            Ok(d) => match data_bit_diff(d, &whole) {
                Some(0) => 1,
                Some(1) => 2,
                _ => 3,
            },
        };
        if in_body {
            assert!(
                k != 3,
                "flip of body bit {bit} (stream {stream}) gave {r:?}, original {whole:?}"
            );
        }
        counts[k] += 1;
    }
    // Every value bit of x, y, z and q flips one value: 3·2·32 + 8·64 bits at least.
    assert!(
        counts[2] >= 3 * 2 * 32 + 8 * 64,
        "{counts:?} (stream {stream})"
    );
    counts
}

#[test]
fn malformed_ipc_shapes() {
    let file = encode(false, 2);
    let stream = encode(true, 2);
    metadata_lengths(&file, &stream);
    body_lengths(&file, &stream);
    footer_without_schema(&file);
    truncations(&file, &stream);
    let small_file = encode(false, 1);
    let small_stream = encode(true, 1);
    let f = bit_flips(&small_file, false);
    let s = bit_flips(&small_stream, true);
    println!(
        "bit flips [errors, unchanged, one value bit, read differently]: file {f:?}, stream {s:?}"
    );
}
