//! The file under the `las` writer, which can be abandoned.
//!
//! `las::Writer` closes itself when dropped (writing the header) and panics when that fails; a
//! failed output must instead be dropped silently, its file closed and its memory freed.
//! [`SinkFile`] passes writes and seeks to the file until [`Abandon::set`]; from then on it
//! closes the file and every write and seek succeeds without effect, so the writer's closing
//! does nothing that can fail on I/O.

use std::fs::File;
use std::io::{Result, Seek, SeekFrom, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// The switch shared by a [`SinkFile`] and its owner.
#[derive(Clone, Debug, Default)]
pub(super) struct Abandon(Arc<AtomicBool>);

impl Abandon {
    /// From now on the file is closed and written to no more.
    pub(super) fn set(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    fn is_set(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// A file that becomes a sink of no effect once its [`Abandon`] is set.
#[derive(Debug)]
pub(super) struct SinkFile {
    file: Option<File>,
    abandon: Abandon,
}

impl SinkFile {
    /// `file`, abandoned when `abandon` is set.
    pub(super) fn new(file: File, abandon: Abandon) -> Self {
        SinkFile {
            file: Some(file),
            abandon,
        }
    }

    /// The file, unless abandoned.
    pub(super) fn into_file(self) -> Option<File> {
        if self.abandon.is_set() {
            None
        } else {
            self.file
        }
    }

    /// The file to act on, `None` once abandoned (the file is then closed).
    fn live(&mut self) -> Option<&mut File> {
        if self.abandon.is_set() {
            self.file = None;
        }
        self.file.as_mut()
    }
}

impl Write for SinkFile {
    fn write(&mut self, buf: &[u8]) -> Result<usize> {
        match self.live() {
            Some(f) => f.write(buf),
            None => Ok(buf.len()),
        }
    }

    fn flush(&mut self) -> Result<()> {
        match self.live() {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

impl Seek for SinkFile {
    fn seek(&mut self, pos: SeekFrom) -> Result<u64> {
        match self.live() {
            Some(f) => f.seek(pos),
            None => Ok(0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// Writes reach the file until the switch is set; after it, writes and seeks succeed
    /// without touching the file, and the file is closed.
    #[test]
    fn an_abandoned_file_takes_writes_without_effect() {
        let dir = std::env::temp_dir().join(format!("rigid-abandon-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f");
        let abandon = Abandon::default();
        let mut f = SinkFile::new(File::create(&path).unwrap(), abandon.clone());
        f.write_all(b"kept").unwrap();
        abandon.set();
        f.write_all(b" dropped").unwrap();
        assert_eq!(f.seek(SeekFrom::Start(0)).unwrap(), 0);
        assert!(f.file.is_none(), "closed once abandoned");
        assert!(f.into_file().is_none());
        let mut s = String::new();
        File::open(&path).unwrap().read_to_string(&mut s).unwrap();
        assert_eq!(s, "kept");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
