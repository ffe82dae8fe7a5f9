//! Streaming IPC input and atomic IPC output.

use std::ffi::OsStr;
use std::fs::File;
use std::io::{
    BufRead, BufReader, BufWriter, Chain, Cursor, IsTerminal, Read, Seek, SeekFrom, Write,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, PoisonError};

use arrow_array::RecordBatch;
use arrow_ipc::CompressionType;
use arrow_ipc::reader::{FileReader, StreamReader};
use arrow_ipc::writer::{FileWriter, IpcWriteOptions, StreamWriter};
use arrow_schema::{ArrowError, Schema, SchemaRef};

use crate::Result;
use crate::error::Error;

const MAGIC: &[u8; 6] = b"ARROW1";
const CONTINUATION: [u8; 4] = [0xFF; 4];
/// Largest metadata length taken as the start of a legacy stream.
const LEGACY_MAX_META: i32 = 1 << 24;
/// Most zero padding skipped after the magic of a file-format input read as a stream.
const MAX_FILE_PADDING: usize = 4096;
/// Leading magic plus padding of the IPC file format.
const FILE_HEAD: u64 = 8;
/// Trailing footer length plus magic.
const FILE_TAIL: u64 = 10;

/// Which IPC format an input holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputFormat {
    /// The IPC file format (Feather v2, `.arrow`): starts with `ARROW1`.
    File,
    /// The IPC stream format (`.arrows`): starts with the continuation marker `0xFFFFFFFF` or,
    /// in the legacy form, with a positive little-endian metadata length (up to 16 MiB).
    Stream,
}

/// Tell the IPC format from an input's first (up to 8) bytes; `None` when they are neither.
#[inline]
#[must_use]
pub fn detect_format(prefix: &[u8]) -> Option<InputFormat> {
    if prefix.starts_with(MAGIC) {
        return Some(InputFormat::File);
    }
    let head: [u8; 4] = prefix.get(..4)?.try_into().ok()?;
    if head == CONTINUATION {
        return Some(InputFormat::Stream);
    }
    // Legacy stream (before 0.15): a positive metadata length (metadata is small: at most
    // 16 MiB here), then a flatbuffer.
    let len = i32::from_le_bytes(head);
    (len > 0 && len <= LEGACY_MAX_META).then_some(InputFormat::Stream)
}

/// One record batch and where it sits in the whole input.
#[derive(Clone, Debug)]
pub struct InputBatch {
    /// The batch.
    pub batch: RecordBatch,
    /// 0-based row of the batch's first row over the whole input.
    pub first_row: u64,
    /// 0-based index of the batch in the input.
    pub index: usize,
}

/// A sequential input: its first bytes put back before the rest.
type Prefixed = Chain<Cursor<Vec<u8>>, Box<dyn Read + Send>>;

/// A sequential input with its first bytes put back, buffered, counting the bytes it hands out
/// and noting when a read met the end of the input.
struct Sequential {
    inner: BufReader<Prefixed>,
    /// Bytes handed out so far.
    consumed: u64,
    /// A read asked for bytes and met the end of the input.
    hit_end: bool,
}

impl Read for Sequential {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        if n == 0 && !buf.is_empty() {
            self.hit_end = true;
        }
        self.consumed += n as u64;
        Ok(n)
    }
}

impl Sequential {
    /// Whether the input has no byte left (reads ahead into the buffer, consumes nothing).
    fn at_end(&mut self) -> std::io::Result<bool> {
        loop {
            match self.inner.fill_buf() {
                Ok(b) => return Ok(b.is_empty()),
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }
}

/// Largest footer of a file-format input read sequentially (a footer holds 24 bytes per record
/// batch: 16 MiB is some 700 000 batches).
const MAX_SEQUENTIAL_FOOTER: usize = 1 << 24;

/// A seekable byte source (a file, or bytes in memory).
trait Seekable: Read + Seek + Send {}
impl<T: Read + Seek + Send> Seekable for T {}

enum Inner {
    File(FileReader<BufReader<Box<dyn Seekable>>>),
    Stream(StreamReader<Sequential>),
}

/// A streaming reader of the IPC file or stream format: one record batch at a time, memory
/// bounded by a batch.
///
/// A regular file in the file format is read through its footer with arrow-ipc's
/// `FileReader`, after checking every footer offset against the file's size (so a corrupt
/// footer cannot ask for a huge allocation or a read past the end). Everything else (stdin,
/// pipes, streams) goes through arrow-ipc's `StreamReader`, which caps what it allocates before
/// the bytes have arrived; the file format arriving on a pipe is read as the stream it embeds.
///
/// Read sequentially, an input must end where its format ends: a stream at its end-of-stream
/// marker, or at the end of its last message when it has none (the Arrow spec allows both);
/// the file format after its end-of-stream marker, footer, footer length and trailing
/// `ARROW1`. A file-format input that stops before (cut short, no footer) is an error
/// ("truncated Arrow IPC file"), and so is any byte after the end ("data after the end of the
/// Arrow stream at byte N": two concatenated streams are not one stream). Both are reported by
/// [`IpcReader::next_batch`] in place of its final `None`.
pub struct IpcReader {
    inner: Inner,
    file: String,
    format: InputFormat,
    schema: SchemaRef,
    next_row: u64,
    next_index: usize,
    /// Ended (by an error, or at the checked end): `next_batch` returns `None`.
    failed: bool,
    total_rows: Option<u64>,
    /// Bytes of a sequential input before what its `Sequential` hands out (the file format's
    /// magic and padding, which are not put back).
    skipped: u64,
}

impl std::fmt::Debug for IpcReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IpcReader")
            .field("file", &self.file)
            .field("format", &self.format)
            .field("next_row", &self.next_row)
            .finish_non_exhaustive()
    }
}

fn io_err(path: impl Into<PathBuf>, op: &'static str) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.into();
    move |source| Error::Io { path, op, source }
}

fn ipc_err(file: &str) -> impl FnOnce(ArrowError) -> Error + '_ {
    move |source| Error::Ipc {
        file: file.to_owned(),
        source,
    }
}

fn malformed(file: &str, reason: impl Into<String>) -> Error {
    Error::Malformed {
        file: file.to_owned(),
        reason: reason.into(),
    }
}

/// Read up to `buf.len()` bytes, stopping early only at end of input.
fn read_prefix(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

impl IpcReader {
    /// Open `path` (`-` for stdin) and read its schema.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be opened or read; [`Error::Malformed`] when it is empty or
    /// not Arrow IPC, or its footer is inconsistent; [`Error::Ipc`] when arrow-ipc rejects it.
    pub fn open(path: &str) -> Result<Self> {
        if path == "-" {
            return Self::from_reader("-", Box::new(std::io::stdin()));
        }
        let mut file = File::open(path).map_err(io_err(path, "open"))?;
        let meta = file.metadata().map_err(io_err(path, "read"))?;
        if !meta.is_file() {
            return Self::from_reader(path, Box::new(file));
        }
        let mut head = [0u8; 8];
        let n = read_prefix(&mut file, &mut head).map_err(io_err(path, "read"))?;
        file.seek(SeekFrom::Start(0))
            .map_err(io_err(path, "read"))?;
        match detect_format(&head[..n]) {
            Some(InputFormat::File) => Self::from_seekable(path, Box::new(file), meta.len()),
            _ => Self::from_reader(path, Box::new(file)),
        }
    }

    /// Read an input held in memory (either format), naming it `name` in messages; the file
    /// format goes through its footer exactly as [`IpcReader::open`] reads a regular file.
    ///
    /// # Errors
    /// As [`IpcReader::open`].
    pub fn from_bytes(name: &str, bytes: Vec<u8>) -> Result<Self> {
        if detect_format(&bytes) == Some(InputFormat::File) {
            let size = bytes.len() as u64;
            Self::from_seekable(name, Box::new(Cursor::new(bytes)), size)
        } else {
            Self::from_reader(name, Box::new(Cursor::new(bytes)))
        }
    }

    fn from_seekable(name: &str, mut source: Box<dyn Seekable>, size: u64) -> Result<Self> {
        let blocks = check_file_footer(&mut source, size, name)?;
        let total_rows = count_rows(&mut source, &blocks);
        source
            .seek(SeekFrom::Start(0))
            .map_err(io_err(name, "read"))?;
        let reader = FileReader::try_new_buffered(source, None).map_err(ipc_err(name))?;
        let schema = reader.schema();
        let mut r = Self::new(Inner::File(reader), name, InputFormat::File, schema);
        r.total_rows = total_rows;
        Ok(r)
    }

    /// Read from any byte source (sequentially, as a stream), naming it `name` in messages.
    /// The IPC file format is accepted too: its embedded stream is read and the footer ignored.
    ///
    /// # Errors
    /// As [`IpcReader::open`].
    pub fn from_reader(name: &str, mut reader: Box<dyn Read + Send>) -> Result<Self> {
        let mut head = [0u8; 8];
        let n = read_prefix(&mut reader, &mut head).map_err(io_err(name, "read"))?;
        let format = match detect_format(&head[..n]) {
            Some(f) => f,
            None if n == 0 => {
                return Err(malformed(
                    name,
                    "empty input: not an Arrow IPC file or stream",
                ));
            }
            None => return Err(malformed(name, "not an Arrow IPC file or stream")),
        };
        // The file format is its magic and zero padding (to 8 bytes, or to the writer's
        // alignment: 64 for arrow-rs), then a stream, then the footer.
        let mut skipped = 0u64;
        let prefix = match format {
            InputFormat::File => {
                skipped = 8;
                loop {
                    let mut chunk = [0u8; 8];
                    let k = read_prefix(&mut reader, &mut chunk).map_err(io_err(name, "read"))?;
                    if k == 8 && chunk == [0; 8] && skipped < MAX_FILE_PADDING as u64 {
                        skipped += 8;
                        continue;
                    }
                    if k < 8 {
                        return Err(malformed(name, "truncated Arrow IPC file"));
                    }
                    break chunk.to_vec();
                }
            }
            InputFormat::Stream => head[..n].to_vec(),
        };
        let source = Sequential {
            inner: BufReader::with_capacity(1 << 16, Cursor::new(prefix).chain(reader)),
            consumed: 0,
            hit_end: false,
        };
        let stream = StreamReader::try_new(source, None).map_err(ipc_err(name))?;
        let schema = stream.schema();
        let mut r = Self::new(Inner::Stream(stream), name, format, schema);
        r.skipped = skipped;
        Ok(r)
    }

    fn new(inner: Inner, file: &str, format: InputFormat, schema: SchemaRef) -> Self {
        Self {
            inner,
            file: file.to_owned(),
            format,
            schema,
            next_row: 0,
            next_index: 0,
            failed: false,
            total_rows: None,
            skipped: 0,
        }
    }

    /// The schema of every batch.
    #[inline]
    #[must_use]
    pub fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    /// The input's name as given (`-` for stdin).
    #[inline]
    #[must_use]
    pub fn file_name(&self) -> &str {
        &self.file
    }

    /// Which IPC format the input is in.
    #[inline]
    #[must_use]
    pub fn format(&self) -> InputFormat {
        self.format
    }

    /// The number of rows of the whole input, when it is known before reading the batches: an
    /// IPC file read through its footer (the sum of the `length` of every record batch message
    /// the footer lists, read from the messages' metadata when the input was opened, without
    /// their bodies). `None` for streams, stdin and pipes, and for a file whose batch metadata
    /// could not be read then (reading its batches reports what is wrong).
    #[inline]
    #[must_use]
    pub fn total_rows(&self) -> Option<u64> {
        self.total_rows
    }

    /// Rows read so far.
    #[inline]
    #[must_use]
    pub fn rows_read(&self) -> u64 {
        self.next_row
    }

    /// The next batch, or `None` at the end. After an error it returns `None`.
    ///
    /// # Errors
    /// [`Error::Ipc`] for malformed or truncated input (naming the file and the batch);
    /// [`Error::Malformed`] at the end of a sequential input that does not end where its format
    /// ends (see [`IpcReader`]); [`Error::Io`] when reading fails.
    pub fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.failed {
            return Ok(None);
        }
        let next = match &mut self.inner {
            Inner::File(r) => r.next(),
            Inner::Stream(r) => {
                let src = r.get_mut();
                src.hit_end = false;
                let at_boundary_end = match src.at_end() {
                    Ok(end) => end,
                    Err(e) => {
                        self.failed = true;
                        return Err(io_err(&self.file, "read")(e));
                    }
                };
                let boundary = self.skipped + src.consumed;
                let next = if at_boundary_end { None } else { r.next() };
                if next.is_none() {
                    self.failed = true;
                    // The end-of-stream marker was read when the reader stopped without
                    // meeting the end of the input.
                    let marker = !at_boundary_end && !r.get_ref().hit_end;
                    self.check_sequential_end(marker, boundary)?;
                }
                next
            }
        };
        match next {
            None => Ok(None),
            Some(Err(source)) => {
                self.failed = true;
                Err(Error::Ipc {
                    file: format!("{} (batch {})", self.file, self.next_index),
                    source,
                })
            }
            Some(Ok(batch)) => {
                let item = InputBatch {
                    first_row: self.next_row,
                    index: self.next_index,
                    batch,
                };
                self.next_row += item.batch.num_rows() as u64;
                self.next_index += 1;
                Ok(Some(item))
            }
        }
    }
}

impl IpcReader {
    /// At the end of a sequential input (`marker`: its end-of-stream marker was just read;
    /// `boundary`: the byte where the last message read ended), check that nothing is missing
    /// and nothing follows (see [`IpcReader`]).
    fn check_sequential_end(&mut self, marker: bool, boundary: u64) -> Result<()> {
        let Inner::Stream(r) = &mut self.inner else {
            return Ok(());
        };
        let name = self.file.as_str();
        let src = r.get_mut();
        let at = self.skipped + src.consumed;
        match (self.format, marker) {
            (InputFormat::Stream, false) if src.hit_end => Err(malformed(
                name,
                format!(
                    "truncated Arrow IPC stream: {} bytes of an incomplete message at byte \
                     {boundary}",
                    at - boundary
                ),
            )),
            (InputFormat::Stream, false) => Ok(()),
            (InputFormat::Stream, true) => {
                if src.at_end().map_err(io_err(name, "read"))? {
                    Ok(())
                } else {
                    Err(malformed(
                        name,
                        format!(
                            "data after the end of the Arrow stream at byte {at}: concatenated \
                             streams are not one stream"
                        ),
                    ))
                }
            }
            (InputFormat::File, false) => Err(malformed(
                name,
                format!(
                    "truncated Arrow IPC file: it ends at byte {at} without its end-of-stream \
                     marker and footer"
                ),
            )),
            (InputFormat::File, true) => check_sequential_footer(src, name, at),
        }
    }
}

/// After the end-of-stream marker of a file-format input read sequentially (at byte `at`):
/// its footer (a flatbuffer), the footer's length and
/// `ARROW1`, then nothing.
fn check_sequential_footer(src: &mut Sequential, name: &str, at: u64) -> Result<()> {
    let mut rest: Vec<u8> = Vec::new();
    let mut chunk = [0u8; 1 << 13];
    let mut scanned = 0usize;
    loop {
        let k = read_prefix(src, &mut chunk).map_err(io_err(name, "read"))?;
        rest.extend_from_slice(&chunk[..k]);
        // The first place where `ARROW1` follows a length that spans exactly the bytes from the
        // marker to it ends the file.
        while scanned + FILE_TAIL as usize <= rest.len() {
            let m = scanned + 4;
            let len = i32::from_le_bytes(rest[scanned..m].try_into().unwrap_or([0; 4]));
            if &rest[m..m + MAGIC.len()] == MAGIC && usize::try_from(len).ok() == Some(scanned) {
                let end = m + MAGIC.len();
                if rest.len() > end || !src.at_end().map_err(io_err(name, "read"))? {
                    return Err(malformed(
                        name,
                        format!(
                            "data after the end of the Arrow IPC file at byte {}: concatenated \
                             files are not one file",
                            at + end as u64
                        ),
                    ));
                }
                arrow_ipc::root_as_footer(&rest[..scanned])
                    .map_err(|e| malformed(name, format!("unreadable footer: {e}")))?;
                return Ok(());
            }
            scanned += 1;
        }
        if k < chunk.len() {
            return Err(malformed(
                name,
                format!(
                    "truncated Arrow IPC file: no complete footer after its end-of-stream marker \
                     at byte {at}"
                ),
            ));
        }
        if rest.len() > MAX_SEQUENTIAL_FOOTER {
            return Err(malformed(
                name,
                format!(
                    "no Arrow IPC file footer within {} MiB after its end-of-stream marker at \
                     byte {at}",
                    MAX_SEQUENTIAL_FOOTER >> 20
                ),
            ));
        }
    }
}

impl Iterator for IpcReader {
    type Item = Result<InputBatch>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_batch().transpose()
    }
}

/// Where a record batch message sits in an IPC file: its offset and metadata length, from the
/// footer (checked to lie inside the file).
#[derive(Clone, Copy, Debug)]
struct BatchBlock {
    offset: u64,
    meta_len: u64,
}

/// Check the footer of an IPC file against the file's size before arrow-ipc allocates from it;
/// returns the record batch blocks it lists, in order.
fn check_file_footer(file: &mut dyn Seekable, size: u64, name: &str) -> Result<Vec<BatchBlock>> {
    if size < FILE_HEAD + FILE_TAIL {
        return Err(malformed(
            name,
            format!("truncated Arrow IPC file ({size} bytes)"),
        ));
    }
    let mut tail = [0u8; 10];
    file.seek(SeekFrom::End(-(FILE_TAIL as i64)))
        .map_err(io_err(name, "read"))?;
    file.read_exact(&mut tail).map_err(io_err(name, "read"))?;
    if &tail[4..] != MAGIC {
        return Err(malformed(
            name,
            "truncated Arrow IPC file: no footer magic at the end",
        ));
    }
    let footer_len = i32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let body_end = size - FILE_TAIL;
    let Ok(footer_len) = u64::try_from(footer_len) else {
        return Err(malformed(
            name,
            format!("invalid footer length {footer_len}"),
        ));
    };
    if footer_len == 0 || footer_len > body_end - FILE_HEAD {
        return Err(malformed(
            name,
            format!("footer length {footer_len} does not fit the file ({size} bytes)"),
        ));
    }
    let data_end = body_end - footer_len;
    let mut footer = vec![0u8; footer_len as usize];
    file.seek(SeekFrom::Start(data_end))
        .map_err(io_err(name, "read"))?;
    file.read_exact(&mut footer).map_err(io_err(name, "read"))?;
    let footer = arrow_ipc::root_as_footer(&footer)
        .map_err(|e| malformed(name, format!("unreadable footer: {e}")))?;
    if footer.schema().is_none() {
        return Err(malformed(name, "footer without a schema"));
    }
    let n_batches = footer.recordBatches().map_or(0, |b| b.len());
    let mut batch_blocks = Vec::with_capacity(n_batches);
    let blocks = footer
        .recordBatches()
        .into_iter()
        .flatten()
        .chain(footer.dictionaries().into_iter().flatten());
    for (i, b) in blocks.enumerate() {
        if i < n_batches {
            // A block that fails the check below fails the whole file.
            if let (Ok(offset), Ok(meta_len)) =
                (u64::try_from(b.offset()), u64::try_from(b.metaDataLength()))
            {
                batch_blocks.push(BatchBlock { offset, meta_len });
            }
        }
        let ok = u64::try_from(b.offset())
            .ok()
            .filter(|&o| o >= FILE_HEAD)
            .and_then(|o| {
                let meta = u64::try_from(b.metaDataLength()).ok().filter(|&m| m >= 8)?;
                let body = u64::try_from(b.bodyLength()).ok()?;
                o.checked_add(meta)?
                    .checked_add(body)
                    .filter(|&end| end <= data_end)
            });
        if ok.is_none() {
            return Err(malformed(
                name,
                format!(
                    "footer block {i} (offset {}, metadata {}, body {}) lies outside the file",
                    b.offset(),
                    b.metaDataLength(),
                    b.bodyLength()
                ),
            ));
        }
    }
    Ok(batch_blocks)
}

/// Largest record batch metadata read to count rows (real metadata is a few hundred bytes per
/// column at most).
const MAX_COUNTED_META: u64 = 1 << 24;

/// The `length` of one record batch message from its metadata bytes (the continuation marker
/// and length prefix, or the legacy length prefix, then the flatbuffer `Message`).
fn batch_length(meta: &[u8]) -> Option<u64> {
    let head: [u8; 4] = meta.get(..4)?.try_into().ok()?;
    let (len, start) = if head == CONTINUATION {
        let l: [u8; 4] = meta.get(4..8)?.try_into().ok()?;
        (i32::from_le_bytes(l), 8usize)
    } else {
        (i32::from_le_bytes(head), 4)
    };
    let len = usize::try_from(len).ok()?;
    let fb = meta.get(start..start.checked_add(len)?)?;
    let msg = arrow_ipc::root_as_message(fb).ok()?;
    u64::try_from(msg.header_as_record_batch()?.length()).ok()
}

/// The total rows of the record batches `blocks` (from [`check_file_footer`]): one read of
/// each block's metadata, no bodies. `None` when any block's metadata cannot be read or is not
/// a record batch message.
fn count_rows(file: &mut dyn Seekable, blocks: &[BatchBlock]) -> Option<u64> {
    let mut total = 0u64;
    let mut meta = Vec::new();
    for b in blocks {
        if b.meta_len > MAX_COUNTED_META {
            return None;
        }
        meta.resize(usize::try_from(b.meta_len).ok()?, 0);
        file.seek(SeekFrom::Start(b.offset)).ok()?;
        file.read_exact(&mut meta).ok()?;
        total = total.checked_add(batch_length(&meta)?)?;
    }
    Some(total)
}

#[cfg(test)]
mod reader_tests {
    use super::*;
    use arrow_array::Float64Array;
    use arrow_schema::{DataType, Field};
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
        let mut r =
            IpcReader::from_reader("pipe", Box::new(Cursor::new(file_bytes(&[4, 5])))).unwrap();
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
        let footer_len =
            i32::from_le_bytes(full[full.len() - 10..full.len() - 6].try_into().unwrap());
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
}

/// Compression of output record batches.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed (the default).
    #[default]
    None,
    /// LZ4 frame.
    Lz4,
    /// Zstandard.
    Zstd,
}

impl Compression {
    /// Parse `none`, `lz4` or `zstd`.
    #[inline]
    #[must_use]
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Compression::None),
            "lz4" => Some(Compression::Lz4),
            "zstd" => Some(Compression::Zstd),
            _ => None,
        }
    }

    fn options(self) -> std::result::Result<IpcWriteOptions, ArrowError> {
        let kind = match self {
            Compression::None => None,
            Compression::Lz4 => Some(CompressionType::LZ4_FRAME),
            Compression::Zstd => Some(CompressionType::ZSTD),
        };
        IpcWriteOptions::default().try_with_compression(kind)
    }
}

/// The format an output is written in.
///
/// Chosen by [`OutputFormat::resolve`] from an explicit choice or OUT's extension (the table
/// [`OutputFormat::EXTENSIONS`]); a format to come is a new variant here and a row there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputFormat {
    /// The IPC file format (Feather v2): what `pyarrow.ipc.open_file`, `polars.read_ipc` and
    /// arrow-ipc's `FileReader` read.
    File,
    /// The IPC stream format: what `pyarrow.ipc.open_stream` reads; the only format a pipe can
    /// carry.
    Stream,
}

/// What an OUT extension stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputExtension {
    /// A format [`IpcWriter`] writes.
    Written(OutputFormat),
    /// A format that will be written later (its name, for the message).
    NotYet(&'static str),
}

impl OutputFormat {
    /// The known OUT extensions (without the dot, matched ignoring ASCII case) and what they
    /// stand for.
    pub const EXTENSIONS: &'static [(&'static str, OutputExtension)] = &[
        ("arrow", OutputExtension::Written(OutputFormat::File)),
        ("feather", OutputExtension::Written(OutputFormat::File)),
        ("ipc", OutputExtension::Written(OutputFormat::File)),
        ("arrows", OutputExtension::Written(OutputFormat::Stream)),
        ("parquet", OutputExtension::NotYet("Parquet")),
        ("las", OutputExtension::NotYet("LAS")),
        ("laz", OutputExtension::NotYet("LAZ")),
        ("tum", OutputExtension::NotYet("TUM trajectory")),
        ("kitti", OutputExtension::NotYet("KITTI trajectory")),
    ];

    /// The name of the format as `--format` takes it (`file`, `stream`).
    #[inline]
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OutputFormat::File => "file",
            OutputFormat::Stream => "stream",
        }
    }

    /// The format of the output `out`: `explicit` when given (`--format`), else the stream
    /// format for `-` (stdout), else the format of OUT's extension in
    /// [`OutputFormat::EXTENSIONS`]. Touches nothing (no file is read or created).
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error) when there is no explicit format and OUT has no
    /// extension, an unknown one, or one of a format not written yet; the message names OUT,
    /// the known extensions and `--format`.
    pub fn resolve(out: &str, explicit: Option<OutputFormat>) -> Result<Self> {
        if let Some(f) = explicit {
            return Ok(f);
        }
        if out == "-" {
            return Ok(OutputFormat::Stream);
        }
        let ext = Path::new(out).extension().map(OsStr::to_string_lossy);
        let found = ext.as_deref().and_then(|e| {
            Self::EXTENSIONS
                .iter()
                .find(|(k, _)| k.eq_ignore_ascii_case(e))
                .map(|(_, v)| *v)
        });
        let what = match (found, ext.as_deref()) {
            (Some(OutputExtension::Written(f)), _) => return Ok(f),
            (Some(OutputExtension::NotYet(name)), _) => {
                format!("{name} output is not supported yet")
            }
            (None, Some(e)) => format!("unknown output extension '.{e}'"),
            (None, None) => "no extension to tell the output format from".to_owned(),
        };
        Err(Error::Output {
            file: out.to_owned(),
            reason: format!(
                "{what}; use the extension {}, or --format file|stream",
                Self::written_extensions()
            ),
        })
    }

    /// `.arrow, .feather or .ipc (IPC file) or .arrows (IPC stream)`, from the table.
    fn written_extensions() -> String {
        let list = |format: OutputFormat| {
            let exts: Vec<String> = Self::EXTENSIONS
                .iter()
                .filter(|(_, v)| *v == OutputExtension::Written(format))
                .map(|(k, _)| format!(".{k}"))
                .collect();
            match exts.split_last() {
                Some((last, [])) => last.clone(),
                Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
                None => String::new(),
            }
        };
        format!(
            "{} (IPC file) or {} (IPC stream)",
            list(OutputFormat::File),
            list(OutputFormat::Stream)
        )
    }
}

fn output_err(file: &str, reason: impl Into<String>) -> Error {
    Error::Output {
        file: file.to_owned(),
        reason: reason.into(),
    }
}

/// A write error naming the output; arrow-ipc's I/O errors are unwrapped to the
/// `std::io::Error` inside.
fn write_err(file: &str) -> impl FnOnce(ArrowError) -> Error + '_ {
    move |e| Error::Write {
        file: file.to_owned(),
        source: match e {
            ArrowError::IoError(_, source) => source,
            other => std::io::Error::other(other.to_string()),
        },
    }
}

fn write_io_err(file: &str) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Write {
        file: file.to_owned(),
        source,
    }
}

/// Stdout as a file of its own (a duplicate of descriptor 1, sharing its offset), to ask what
/// it is and to write the IPC file format there.
#[cfg(unix)]
fn stdout_file() -> std::io::Result<File> {
    use std::os::fd::AsFd;
    Ok(File::from(std::io::stdout().as_fd().try_clone_to_owned()?))
}

#[cfg(not(unix))]
fn stdout_file() -> std::io::Result<File> {
    Err(std::io::Error::new(
        std::io::ErrorKind::Unsupported,
        "stdout as a file",
    ))
}

/// Stdout, checked for the IPC file format: a regular file, empty and at its start (the file
/// format must begin the file for file readers to find its magic and footer).
fn stdout_for_file_format() -> Result<File> {
    let not_a_file = || {
        output_err(
            "-",
            "the IPC file format (--format file) on stdout needs stdout redirected into a \
                regular file (`> out.arrow`), not a pipe or a terminal; write the stream format \
                there (--format stream) or name an output file",
        )
    };
    let mut f = stdout_file().map_err(|_| not_a_file())?;
    let meta = f.metadata().map_err(|_| not_a_file())?;
    if !meta.is_file() {
        return Err(not_a_file());
    }
    let at = f.stream_position().map_err(|_| not_a_file())?;
    if at != 0 || meta.len() != 0 {
        return Err(output_err(
            "-",
            format!(
                "the IPC file format (--format file) on stdout needs an empty file, but \
                    stdout is a file of {} bytes (at byte {at}); redirect with `>`, or name an \
                    output file",
                meta.len()
            ),
        ));
    }
    Ok(f)
}

type Sink = BufWriter<Box<dyn Write + Send>>;

enum WInner {
    File(FileWriter<BufWriter<File>>),
    StreamFile(StreamWriter<BufWriter<File>>),
    Stream(StreamWriter<Sink>),
    Done,
}

/// An IPC writer: a file OUT is written to a temporary file beside it and renamed over OUT
/// only by [`IpcWriter::finish`]; dropped without `finish`, the temporary file is removed. On
/// stdout (or any sink), dropping without `finish` leaves the stream without its end-of-stream
/// marker (the file format without its footer), so readers see it was cut short. Every write
/// failure is an [`Error::Write`] naming OUT.
///
/// A file OUT is first resolved through its symlinks: the temporary file is written beside the
/// link's final target and renamed over that target, so the link stays a link and its target
/// is replaced atomically (a dangling link gets its target created). When the resolved OUT
/// exists and is not a regular file (a FIFO, a character device such as a terminal-less
/// `/dev/null`, a socket, `/dev/stdout` or `/dev/fd/N` on a pipe), it is opened for writing
/// and written directly, in the format its extension or the explicit choice gives: no
/// temporary file, no rename, so such an output is NOT atomic (an error or interrupt leaves
/// what was written, and the reader sees a stream without its end). A terminal is refused. A
/// directory OUT is an [`Error::Output`] from [`IpcWriter::check_output`], before anything is
/// read or created.
pub struct IpcWriter {
    inner: WInner,
    name: String,
    target: Option<PathBuf>,
    temp: Option<PathBuf>,
}

impl std::fmt::Debug for IpcWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IpcWriter")
            .field("name", &self.name)
            .field("temp", &self.temp)
            .finish_non_exhaustive()
    }
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary files of every live file writer of the process. A writer's file is created
/// and registered, renamed over OUT and unregistered, removed and unregistered, each under this
/// lock, so [`IpcWriter::abandon_all_and_exit`] (which takes it and never gives it back) sees
/// every temporary file that exists and no writer can rename one into place after it.
static LIVE_TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The registry, also after a panic in another thread while it held the lock (the list itself
/// is always consistent: every change is a single push or remove).
fn live_temps() -> MutexGuard<'static, Vec<PathBuf>> {
    LIVE_TEMPS.lock().unwrap_or_else(PoisonError::into_inner)
}

fn unregister(live: &mut Vec<PathBuf>, temp: &Path) {
    if let Some(i) = live.iter().position(|p| p == temp) {
        live.swap_remove(i);
    }
}

/// Refuse `output` when it names the same file as `input` (by canonical path, or by device and
/// inode, which also catches hard links).
///
/// # Errors
/// [`Error::SameFile`].
pub(crate) fn check_not_same(input: &Path, output: &Path) -> Result<()> {
    let same_file = || Error::SameFile {
        input: input.to_owned(),
        output: output.to_owned(),
    };
    let (Ok(a), Ok(b)) = (std::fs::metadata(input), std::fs::metadata(output)) else {
        return Ok(());
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if a.dev() == b.dev() && a.ino() == b.ino() {
            return Err(same_file());
        }
    }
    let _ = (&a, &b);
    match (std::fs::canonicalize(input), std::fs::canonicalize(output)) {
        (Ok(x), Ok(y)) if x == y => Err(same_file()),
        _ => Ok(()),
    }
}

/// Where a file OUT is written, after following its symlinks.
enum OutTarget {
    /// A regular file, or no file yet: written to a temporary file beside this path (OUT with
    /// every symlink resolved) and renamed over it.
    Replace(PathBuf),
    /// An existing file that is not a regular file (a FIFO, a character or block device, a
    /// socket): written in place, opened for writing as it is.
    Direct(File),
}

/// A directory OUT, refused before anything is read or created.
fn directory_out(out: &Path) -> Error {
    output_err(
        &out.to_string_lossy(),
        "is a directory; name a file to write (e.g. DIR/out.arrow)",
    )
}

/// The last path of the chain of symlinks starting at `out` (`out` itself when it is not a
/// symlink), for a chain that ends at nothing yet (a dangling symlink).
fn follow_links(out: &Path) -> Result<PathBuf> {
    let mut p = out.to_owned();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p).map_err(io_err(out, "create"))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::Io {
        path: out.to_owned(),
        op: "create",
        source: std::io::Error::other("too many levels of symbolic links"),
    })
}

/// Resolve the file OUT `out` (see [`IpcWriter`]): through its symlinks to a regular file or a
/// new one to replace, or to a special file to write in place; a directory is an error.
fn resolve_out(out: &Path) -> Result<OutTarget> {
    match std::fs::metadata(out) {
        Ok(m) if m.is_dir() => Err(directory_out(out)),
        Ok(m) if m.is_file() => Ok(OutTarget::Replace(
            std::fs::canonicalize(out).map_err(io_err(out, "create"))?,
        )),
        Ok(_) => {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(out)
                .map_err(io_err(out, "open"))?;
            Ok(OutTarget::Direct(f))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Ok(OutTarget::Replace(follow_links(out)?))
        }
        Err(source) => Err(Error::Io {
            path: out.to_owned(),
            op: "create",
            source,
        }),
    }
}

/// The folder and file name of a path to replace, for [`create_temp`].
fn dir_and_name(target: &Path) -> Result<(PathBuf, &OsStr)> {
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let Some(file_name) = target.file_name() else {
        return Err(Error::Io {
            path: target.to_owned(),
            op: "create",
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"),
        });
    };
    Ok((dir, file_name))
}

/// Creates a new temporary file beside the output `target` (in `dir`, named after `file_name`)
/// and registers it, both under the registry's lock, so an interrupt cannot fall between the
/// two.
fn create_temp(dir: &Path, file_name: &OsStr, target: &Path) -> Result<(File, PathBuf)> {
    let mut live = live_temps();
    loop {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temp = dir.join(format!(
            ".{}.tmp-{}-{n}",
            file_name.to_string_lossy(),
            std::process::id()
        ));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
        {
            Ok(f) => {
                live.push(temp.clone());
                return Ok((f, temp));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(source) => {
                return Err(Error::Io {
                    path: target.to_owned(),
                    op: "create",
                    source,
                });
            }
        }
    }
}

/// Writes `bytes` to the file `path` atomically, for outputs that are not Arrow (a JSON
/// report, an SVG): a registered temporary file beside it (removed by
/// [`IpcWriter::abandon_all_and_exit`] on an interrupt), fsync, then a rename over `path`; on any
/// failure the temporary file is removed and a previous `path` stays as it was. `path` is
/// resolved as an [`IpcWriter`] OUT is: through its symlinks (the link's target is replaced),
/// and a FIFO or device is written directly (not atomically).
///
/// # Errors
/// [`Error::Output`] for a directory; [`Error::Io`] naming `path` (create, open, write,
/// rename).
pub fn write_file_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let target = match resolve_out(path)? {
        OutTarget::Replace(target) => target,
        OutTarget::Direct(mut f) => {
            return f
                .write_all(bytes)
                .and_then(|()| f.flush())
                .map_err(io_err(path, "write"));
        }
    };
    let (dir, file_name) = dir_and_name(&target)?;
    let (mut file, temp) = create_temp(&dir, file_name, path)?;
    let written = file
        .write_all(bytes)
        .and_then(|()| file.sync_all())
        .map_err(io_err(path, "write"));
    drop(file);
    let mut live = live_temps();
    let result =
        written.and_then(|()| std::fs::rename(&temp, &target).map_err(io_err(path, "rename")));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    unregister(&mut live, &temp);
    result
}

impl IpcWriter {
    /// Create the output `out` (`-` for stdout) for batches of `schema`, refusing any of
    /// `inputs` (paths; `-` is skipped) as OUT, in the format OUT's extension names
    /// ([`OutputFormat::resolve`]).
    ///
    /// # Errors
    /// As [`IpcWriter::create_as`].
    pub fn create(
        out: &str,
        schema: &Schema,
        compression: Compression,
        inputs: &[&str],
    ) -> Result<Self> {
        Self::create_as(out, None, schema, compression, inputs)
    }

    /// Check that `out` can be written in the format `explicit` or its extension names, before
    /// anything is read or created: [`OutputFormat::resolve`], that a file OUT is not a
    /// directory, and for `-` that stdout is not a terminal and, for the file format, an empty
    /// regular file. Returns the format.
    ///
    /// # Errors
    /// [`Error::Output`] (a usage error).
    pub fn check_output(out: &str, explicit: Option<OutputFormat>) -> Result<OutputFormat> {
        let format = OutputFormat::resolve(out, explicit)?;
        if out != "-" && std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
            return Err(directory_out(Path::new(out)));
        }
        if out == "-" {
            if std::io::stdout().is_terminal() {
                return Err(output_err(
                    "-",
                    "refusing to write binary Arrow data to a terminal; redirect stdout or \
                        name an output file",
                ));
            }
            if format == OutputFormat::File {
                stdout_for_file_format()?;
            }
        }
        Ok(format)
    }

    /// [`IpcWriter::create`] in the format `explicit` when given (else as OUT's extension
    /// says). A file OUT (resolved through its symlinks) is written to a temporary file beside
    /// it, renamed over it by [`IpcWriter::finish`]; an OUT that exists and is not a regular
    /// file (a FIFO, a device) is written directly, not atomically (see [`IpcWriter`]); `-`
    /// writes to stdout (the file format only when stdout is an empty regular file, see
    /// [`IpcWriter::check_output`]).
    ///
    /// # Errors
    /// [`Error::Output`] as [`IpcWriter::check_output`] (nothing is created then), and for a
    /// directory or a terminal OUT; [`Error::SameFile`] (also through a symlink);
    /// [`Error::Io`] when the temporary file cannot be created or a special OUT cannot be
    /// opened; [`Error::Write`] when the schema cannot be written.
    pub fn create_as(
        out: &str,
        explicit: Option<OutputFormat>,
        schema: &Schema,
        compression: Compression,
        inputs: &[&str],
    ) -> Result<Self> {
        let format = Self::check_output(out, explicit)?;
        let options = compression.options().map_err(write_err(out))?;
        if out == "-" {
            if format == OutputFormat::Stream {
                return Self::to_writer("-", Box::new(std::io::stdout()), schema, compression);
            }
            let buf = BufWriter::with_capacity(1 << 16, stdout_for_file_format()?);
            return Ok(Self {
                inner: WInner::File(
                    FileWriter::try_new_with_options(buf, schema, options)
                        .map_err(write_err(out))?,
                ),
                name: out.to_owned(),
                target: None,
                temp: None,
            });
        }
        let out_path = PathBuf::from(out);
        for input in inputs.iter().filter(|i| **i != "-") {
            check_not_same(Path::new(input), &out_path)?;
        }
        let mut w = Self {
            inner: WInner::Done,
            name: out.to_owned(),
            target: None,
            temp: None,
        };
        let file = match resolve_out(&out_path)? {
            OutTarget::Direct(f) => {
                if f.is_terminal() {
                    return Err(output_err(
                        out,
                        "refusing to write binary Arrow data to a terminal; name an output \
                            file or redirect",
                    ));
                }
                f
            }
            OutTarget::Replace(target) => {
                let (dir, file_name) = dir_and_name(&target)?;
                let (file, temp) = create_temp(&dir, file_name, &out_path)?;
                w.target = Some(target);
                w.temp = Some(temp);
                file
            }
        };
        let buf = BufWriter::with_capacity(1 << 16, file);
        w.inner = match format {
            OutputFormat::File => WInner::File(
                FileWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
            OutputFormat::Stream => WInner::StreamFile(
                StreamWriter::try_new_with_options(buf, schema, options).map_err(write_err(out))?,
            ),
        };
        Ok(w)
    }

    /// Write the stream format to any sink (e.g. stdout), naming it `name` in messages.
    ///
    /// # Errors
    /// [`Error::Write`] when the schema cannot be written.
    pub fn to_writer(
        name: &str,
        sink: Box<dyn Write + Send>,
        schema: &Schema,
        compression: Compression,
    ) -> Result<Self> {
        let options = compression.options().map_err(write_err(name))?;
        let buf: Sink = BufWriter::with_capacity(1 << 16, sink);
        let writer =
            StreamWriter::try_new_with_options(buf, schema, options).map_err(write_err(name))?;
        Ok(Self {
            inner: WInner::Stream(writer),
            name: name.to_owned(),
            target: None,
            temp: None,
        })
    }

    /// For a signal handler (SIGINT, SIGTERM): remove the temporary file of every file writer
    /// still open in this process, then exit the process with status `code`, leaving no partial
    /// output. OUT is either untouched (a previous OUT stays as it was) or, when a writer had
    /// already renamed its complete file into place, the complete output; the lock it holds
    /// until the exit keeps any writer from creating, renaming or removing a temporary file
    /// meanwhile. Nothing else is cleaned up (destructors of other threads do not run); a
    /// stream on stdout is left without its end-of-stream marker.
    pub fn abandon_all_and_exit(code: i32) -> ! {
        let live = live_temps();
        for temp in live.iter() {
            let _ = std::fs::remove_file(temp);
        }
        // The guard lives until the process is gone.
        std::mem::forget(live);
        std::process::exit(code)
    }

    /// Write one batch (its schema must be the writer's).
    ///
    /// # Errors
    /// [`Error::Write`] naming OUT (a full disk, a file-size limit, a closed pipe, a batch of
    /// another schema).
    pub fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        let r = match &mut self.inner {
            WInner::File(w) => w.write(batch),
            WInner::StreamFile(w) => w.write(batch),
            WInner::Stream(w) => w.write(batch),
            WInner::Done => {
                return Err(write_io_err(&self.name)(std::io::Error::other(
                    "write after finish",
                )));
            }
        };
        r.map_err(write_err(&self.name))
    }

    /// Finish the output: the footer or end-of-stream marker, flush, and for a file OUT fsync
    /// and rename the temporary file over OUT.
    ///
    /// # Errors
    /// [`Error::Write`] naming OUT when writing, flushing or syncing fails; [`Error::Io`] when
    /// the rename fails. The temporary file is removed on failure.
    pub fn finish(mut self) -> Result<()> {
        let name = self.name.clone();
        let buf = match std::mem::replace(&mut self.inner, WInner::Done) {
            WInner::File(w) => w.into_inner().map_err(write_err(&name))?,
            WInner::StreamFile(w) => w.into_inner().map_err(write_err(&name))?,
            WInner::Stream(w) => {
                let mut sink = w.into_inner().map_err(write_err(&name))?;
                sink.flush().map_err(write_io_err(&name))?;
                return Ok(());
            }
            WInner::Done => return Ok(()),
        };
        let f = buf
            .into_inner()
            .map_err(|e| write_io_err(&name)(e.into_error()))?;
        if let (Some(temp), Some(target)) = (self.temp.as_ref(), self.target.as_ref()) {
            f.sync_all().map_err(write_io_err(&name))?;
            drop(f);
            let mut live = live_temps();
            std::fs::rename(temp, target).map_err(io_err(target, "rename"))?;
            unregister(&mut live, temp);
            self.temp = None;
        }
        Ok(())
    }
}

impl Drop for IpcWriter {
    fn drop(&mut self) {
        // Drop the writer first so its file handle is closed before the file goes.
        self.inner = WInner::Done;
        if let Some(temp) = self.temp.take() {
            let mut live = live_temps();
            let _ = std::fs::remove_file(&temp);
            unregister(&mut live, &temp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_schema::{DataType, Field};
    use std::sync::Arc;

    fn registered(p: &Path) -> bool {
        live_temps().iter().any(|q| q == p)
    }

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rigid-arrow-io-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn temp_files_are_registered_while_the_writer_lives() {
        let d = dir("registry");
        let schema = Schema::new(vec![Field::new("x", DataType::Float64, false)]);
        for finish in [true, false] {
            let out = d.join(format!("out-{finish}.arrow"));
            let w =
                IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[]).unwrap();
            let temp = w.temp.clone().unwrap();
            assert!(temp.exists() && registered(&temp));
            if finish {
                w.finish().unwrap();
                assert!(out.exists());
            } else {
                drop(w);
                assert!(!out.exists());
            }
            assert!(!temp.exists() && !registered(&temp), "finish {finish}");
        }
        // A failed rename (the folder became a non-empty folder named OUT after the writer
        // was created) removes and unregisters it too.
        let out = d.join("taken.arrow");
        let w = IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[]).unwrap();
        std::fs::create_dir_all(out.join("inside")).unwrap();
        let temp = w.temp.clone().unwrap();
        assert!(w.finish().is_err());
        assert!(!temp.exists() && !registered(&temp));
        let _ = std::fs::remove_dir_all(&d);
    }

    fn one_batch() -> RecordBatch {
        let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
        let col = arrow_array::Float64Array::from(vec![1.0, 2.0, 3.0]);
        RecordBatch::try_new(schema, vec![Arc::new(col)]).unwrap()
    }

    fn write_one(out: &Path, format: Option<OutputFormat>) -> Result<()> {
        let b = one_batch();
        let mut w = IpcWriter::create_as(
            out.to_str().unwrap(),
            format,
            &b.schema(),
            Compression::None,
            &[],
        )?;
        w.write(&b)?;
        w.finish()
    }

    fn rows_of(bytes: Vec<u8>) -> u64 {
        let mut r = IpcReader::from_reader("x", Box::new(Cursor::new(bytes))).unwrap();
        let mut n = 0;
        while let Some(b) = r.next_batch().unwrap() {
            n += b.batch.num_rows() as u64;
        }
        n
    }

    fn mkfifo(p: &Path) -> bool {
        std::process::Command::new("mkfifo")
            .arg(p)
            .status()
            .is_ok_and(|s| s.success())
    }

    #[test]
    fn a_symlink_out_keeps_the_link_and_replaces_its_target() {
        use std::os::unix::fs::symlink;
        let d = dir("symlink");
        std::fs::create_dir_all(d.join("sub")).unwrap();
        let real = d.join("sub/real.arrow");
        std::fs::write(&real, b"old").unwrap();
        // A relative link to a relative link.
        symlink("sub/real.arrow", d.join("mid.arrow")).unwrap();
        symlink("mid.arrow", d.join("link.arrow")).unwrap();
        write_one(&d.join("link.arrow"), None).unwrap();
        for l in ["link.arrow", "mid.arrow"] {
            let m = std::fs::symlink_metadata(d.join(l)).unwrap();
            assert!(m.file_type().is_symlink(), "{l}");
        }
        let bytes = std::fs::read(&real).unwrap();
        assert_eq!(detect_format(&bytes), Some(InputFormat::File));
        assert_eq!(rows_of(bytes), 3);
        // A dangling link: its target is created, the link stays.
        symlink("sub/new.arrows", d.join("dangling.arrows")).unwrap();
        write_one(&d.join("dangling.arrows"), None).unwrap();
        assert!(
            std::fs::symlink_metadata(d.join("dangling.arrows"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(rows_of(std::fs::read(d.join("sub/new.arrows")).unwrap()), 3);
        // No temporary file is left in either folder.
        for (sub, want) in [
            (
                "",
                vec!["dangling.arrows", "link.arrow", "mid.arrow", "sub"],
            ),
            ("sub", vec!["new.arrows", "real.arrow"]),
        ] {
            let mut names: Vec<_> = std::fs::read_dir(d.join(sub))
                .unwrap()
                .map(|e| e.unwrap().file_name().into_string().unwrap())
                .collect();
            names.sort();
            assert_eq!(names, want);
        }
        // An OUT that is a symlink to an input is refused.
        let b = one_batch();
        let e = IpcWriter::create(
            d.join("link.arrow").to_str().unwrap(),
            &b.schema(),
            Compression::None,
            &[real.to_str().unwrap()],
        )
        .unwrap_err();
        assert!(matches!(e, Error::SameFile { .. }), "{e}");
        // write_file_atomically follows the link too.
        symlink("sub/report.json", d.join("report.json")).unwrap();
        write_file_atomically(&d.join("report.json"), b"{}").unwrap();
        assert!(
            std::fs::symlink_metadata(d.join("report.json"))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(d.join("sub/report.json")).unwrap(), b"{}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_fifo_out_is_written_in_place() {
        use std::os::unix::fs::FileTypeExt;
        let d = dir("fifo");
        for (name, format, want) in [
            ("f.arrows", None, InputFormat::Stream),
            ("f.arrow", None, InputFormat::File),
            ("f.bin", Some(OutputFormat::File), InputFormat::File),
        ] {
            let fifo = d.join(name);
            assert!(mkfifo(&fifo), "mkfifo");
            let reader = {
                let fifo = fifo.clone();
                std::thread::spawn(move || std::fs::read(fifo).unwrap())
            };
            write_one(&fifo, format).unwrap();
            let bytes = reader.join().unwrap();
            assert!(
                std::fs::symlink_metadata(&fifo)
                    .unwrap()
                    .file_type()
                    .is_fifo(),
                "{name}"
            );
            assert_eq!(detect_format(&bytes), Some(want), "{name}");
            assert_eq!(rows_of(bytes), 3, "{name}");
        }
        // write_file_atomically too.
        let fifo = d.join("report.json");
        assert!(mkfifo(&fifo));
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_file_atomically(&fifo, b"{\"a\": 1}").unwrap();
        assert_eq!(reader.join().unwrap(), b"{\"a\": 1}");
        assert!(
            std::fs::symlink_metadata(&fifo)
                .unwrap()
                .file_type()
                .is_fifo()
        );
        // Only the FIFOs are there.
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 4);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_directory_out_is_refused_before_anything_is_created() {
        let d = dir("dirout");
        let out = d.join("folder.arrow");
        std::fs::create_dir_all(&out).unwrap();
        let e = IpcWriter::check_output(out.to_str().unwrap(), None).unwrap_err();
        assert!(e.is_usage(), "{e}");
        assert!(e.to_string().contains("is a directory"), "{e}");
        let e = write_one(&out, None).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        // Through a symlink too.
        std::os::unix::fs::symlink("folder.arrow", d.join("link.arrow")).unwrap();
        assert!(IpcWriter::check_output(d.join("link.arrow").to_str().unwrap(), None).is_err());
        let e = write_file_atomically(&out, b"x").unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let mut names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["folder.arrow", "link.arrow"]);
        assert!(std::fs::read_dir(&out).unwrap().next().is_none());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn output_format_follows_the_extension_or_the_choice() {
        use OutputFormat::{File as F, Stream as S};
        for (out, want) in [
            ("a.arrow", F),
            ("dir.x/a.feather", F),
            ("a.ipc", F),
            ("A.ARROW", F),
            ("a.arrows", S),
            ("-", S),
        ] {
            assert_eq!(OutputFormat::resolve(out, None).unwrap(), want, "{out}");
        }
        // An explicit choice wins over any extension (or none).
        for out in ["a.arrow", "a.arrows", "a.bin", "a", "-", "a.parquet"] {
            for f in [F, S] {
                assert_eq!(OutputFormat::resolve(out, Some(f)).unwrap(), f, "{out}");
            }
        }
        for (out, says) in [
            ("a.parquet", "Parquet output is not supported yet"),
            ("a.las", "LAS output is not supported yet"),
            ("a.laz", "LAZ output is not supported yet"),
            ("a.tum", "TUM trajectory output is not supported yet"),
            ("a.kitti", "KITTI trajectory output is not supported yet"),
            ("a.csv", "unknown output extension '.csv'"),
            ("a", "no extension"),
            ("dir.arrow/a", "no extension"),
        ] {
            let e = OutputFormat::resolve(out, None).unwrap_err();
            assert!(e.is_usage(), "{e}");
            let m = e.to_string();
            assert!(m.starts_with(&format!("{out}: {says}")), "{m}");
            assert!(
                m.contains(".arrow, .feather or .ipc (IPC file) or .arrows (IPC stream)")
                    && m.contains("--format file|stream"),
                "{m}"
            );
        }
    }

    #[test]
    fn a_refused_output_creates_nothing() {
        let d = dir("refused");
        let schema = Schema::new(vec![Field::new("x", DataType::Float64, false)]);
        for name in ["out.parquet", "out.csv", "out"] {
            let out = d.join(name);
            let e = IpcWriter::create(out.to_str().unwrap(), &schema, Compression::None, &[])
                .unwrap_err();
            assert!(matches!(e, Error::Output { .. }), "{e}");
        }
        assert!(std::fs::read_dir(&d).unwrap().next().is_none());
        // With an explicit format the same names are written in it.
        let out = d.join("out.bin");
        let w = IpcWriter::create_as(
            out.to_str().unwrap(),
            Some(OutputFormat::Stream),
            &schema,
            Compression::None,
            &[],
        )
        .unwrap();
        w.finish().unwrap();
        let bytes = std::fs::read(&out).unwrap();
        assert_eq!(detect_format(&bytes), Some(InputFormat::Stream));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn write_failures_are_write_errors_naming_the_output() {
        struct Full;
        impl Write for Full {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::Error::from_raw_os_error(28)) // ENOSPC
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Err(std::io::Error::from_raw_os_error(28))
            }
        }
        struct Closed;
        impl Write for Closed {
            fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
                Err(std::io::ErrorKind::BrokenPipe.into())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Err(std::io::ErrorKind::BrokenPipe.into())
            }
        }
        let schema = Arc::new(Schema::new(vec![Field::new("x", DataType::Float64, false)]));
        let big = RecordBatch::try_new(
            schema.clone(),
            vec![Arc::new(arrow_array::Float64Array::from(vec![
                1.0;
                1 << 17
            ]))],
        )
        .unwrap();
        // The schema fits the buffer; the batch (1 MiB) does not.
        let mut w = IpcWriter::to_writer("-", Box::new(Full), &schema, Compression::None).unwrap();
        let e = w.write(&big).unwrap_err();
        assert!(
            matches!(e, Error::Write { .. }) && !e.is_closed_stdout(),
            "{e:?}"
        );
        let m = e.to_string();
        assert!(
            m.starts_with("cannot write - (stdout): No space left"),
            "{m}"
        );
        assert!(!m.contains("malformed"), "{m}");
        let w =
            IpcWriter::to_writer("out.arrows", Box::new(Full), &schema, Compression::None).unwrap();
        let m = w.finish().unwrap_err().to_string();
        assert!(
            m.starts_with("cannot write out.arrows: No space left"),
            "{m}"
        );
        let mut w =
            IpcWriter::to_writer("-", Box::new(Closed), &schema, Compression::None).unwrap();
        assert!(w.write(&big).unwrap_err().is_closed_stdout());
        // A closed pipe that is not stdout is an ordinary write failure.
        let mut w =
            IpcWriter::to_writer("fifo", Box::new(Closed), &schema, Compression::None).unwrap();
        assert!(!w.write(&big).unwrap_err().is_closed_stdout());
    }

    #[test]
    fn atomic_file_writes_replace_or_leave_alone() {
        let d = dir("atomic");
        let out = d.join("report.json");
        write_file_atomically(&out, b"first").unwrap();
        write_file_atomically(&out, b"second").unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), b"second");
        // A folder OUT: an error naming OUT, nothing left behind.
        let taken = d.join("taken");
        std::fs::create_dir_all(taken.join("inside")).unwrap();
        let e = write_file_atomically(&taken, b"x").unwrap_err().to_string();
        assert!(e.contains("taken") && e.contains("is a directory"), "{e}");
        let mut names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["report.json", "taken"]);
        assert!(live_temps().iter().all(|p| !p.starts_with(&d)));
        assert!(write_file_atomically(Path::new("/"), b"x").is_err());
        let _ = std::fs::remove_dir_all(&d);
    }
}
