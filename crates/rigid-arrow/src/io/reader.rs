//! Streaming IPC input: format detection, [`IpcReader`] and the checks of where an input
//! ends.

use std::fs::File;
use std::io::{BufRead, BufReader, Chain, Cursor, Read, Seek, SeekFrom};

use arrow_array::RecordBatch;
use arrow_ipc::reader::{FileReader, StreamReader};
use arrow_schema::{ArrowError, SchemaRef};

use crate::Result;
use crate::error::Error;

use super::io_err;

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

/// Which format an input holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputFormat {
    /// The IPC file format (Feather v2, `.arrow`): starts with `ARROW1`.
    File,
    /// The IPC stream format (`.arrows`): starts with the continuation marker `0xFFFFFFFF` or,
    /// in the legacy form, with a positive little-endian metadata length (up to 16 MiB).
    Stream,
    /// Apache Parquet: starts (and ends) with `PAR1`.
    Parquet,
    /// ASPRS LAS: starts with `LASF`, points uncompressed.
    Las,
    /// LAZ: a LAS file (`LASF`) whose points are LASzip-compressed.
    Laz,
    /// TUM trajectory text (`t tx ty tz qx qy qz qw` per line).
    Tum,
    /// KITTI trajectory text (the 12 numbers of `[R | p]` per line).
    Kitti,
}

impl InputFormat {
    /// The format's name in messages and in `rigid inspect` (`Arrow IPC file`, `Parquet`, …).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            InputFormat::File => "Arrow IPC file",
            InputFormat::Stream => "Arrow IPC stream",
            InputFormat::Parquet => "Parquet",
            InputFormat::Las => "LAS",
            InputFormat::Laz => "LAZ",
            InputFormat::Tum => "TUM trajectory",
            InputFormat::Kitti => "KITTI trajectory",
        }
    }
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
    /// 0-based index of the file the batch comes from in a dataset's
    /// [`parts`](super::BatchSource::parts) (0 for a single file).
    pub part: usize,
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
pub(super) fn read_prefix(r: &mut impl Read, buf: &mut [u8]) -> std::io::Result<usize> {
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
            _ => head[..n].to_vec(),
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
                    part: 0,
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
            _ => Ok(()),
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

impl super::BatchSource for IpcReader {
    fn schema(&self) -> SchemaRef {
        IpcReader::schema(self)
    }
    fn file_name(&self) -> &str {
        IpcReader::file_name(self)
    }
    fn format(&self) -> InputFormat {
        IpcReader::format(self)
    }
    fn total_rows(&self) -> Option<u64> {
        IpcReader::total_rows(self)
    }
    fn rows_read(&self) -> u64 {
        IpcReader::rows_read(self)
    }
    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        IpcReader::next_batch(self)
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
mod tests;
