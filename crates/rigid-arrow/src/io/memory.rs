//! In-memory input and output: record batches already in memory as an input
//! ([`MemorySource`], for [`Reader::from_source`](super::Reader::from_source)), and a sink that
//! collects the batches a command writes ([`MemorySink`], for
//! [`Writer::from_sink`](super::Writer::from_sink)) into a [`MemoryOutput`] the caller keeps.
//!
//! This is how a command runs on Arrow data handed over by another program (Python's Arrow C
//! stream interface, an `ArrowArrayStreamReader`) instead of on files. The rules are the files'
//! (`CONVENTIONS.md`, "Files"): rows are numbered 0-based over the whole input, every message
//! names the input by its label, and an output appears only complete — a [`MemoryOutput`] holds
//! batches only once its sink has been finished.

use std::sync::{Arc, Mutex, PoisonError};

use arrow_array::RecordBatch;
use arrow_schema::{ArrowError, Schema, SchemaRef};

use crate::Result;
use crate::error::Error;

use super::{BatchSink, BatchSource, InputBatch, InputFormat};

/// The batches of an in-memory input.
type Batches = Box<dyn Iterator<Item = std::result::Result<RecordBatch, ArrowError>> + Send>;

/// An input held in memory, or streamed by any iterator of record batches (an Arrow C stream):
/// a schema and its batches, under a label that stands for a file name in messages (`table`).
/// Its format is [`InputFormat::Stream`] (a stream of Arrow record batches).
pub struct MemorySource {
    name: String,
    schema: SchemaRef,
    batches: Batches,
    total: Option<u64>,
    rows: u64,
    index: usize,
    done: bool,
}

impl std::fmt::Debug for MemorySource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MemorySource")
            .field("name", &self.name)
            .field("rows", &self.rows)
            .finish_non_exhaustive()
    }
}

impl MemorySource {
    /// The input `name` of `schema`, its rows the batches `batches` (their number of rows is
    /// known up front).
    #[must_use]
    pub fn new(name: impl Into<String>, schema: SchemaRef, batches: Vec<RecordBatch>) -> Self {
        let total = batches.iter().map(|b| b.num_rows() as u64).sum();
        let mut s = Self::from_iter(name, schema, batches.into_iter().map(Ok));
        s.total = Some(total);
        s
    }

    /// The input `name` of `schema`, its batches read one by one from `batches` (an
    /// `ArrowArrayStreamReader`, a `RecordBatchReader`): the number of rows is not known before
    /// the end, and an error of the iterator is an error of the input naming the batch.
    #[must_use]
    pub fn from_iter(
        name: impl Into<String>,
        schema: SchemaRef,
        batches: impl Iterator<Item = std::result::Result<RecordBatch, ArrowError>> + Send + 'static,
    ) -> Self {
        Self {
            name: name.into(),
            schema,
            batches: Box::new(batches),
            total: None,
            rows: 0,
            index: 0,
            done: false,
        }
    }

    fn malformed(&self, reason: String) -> Error {
        Error::Malformed {
            file: self.name.clone(),
            reason,
        }
    }
}

impl BatchSource for MemorySource {
    fn schema(&self) -> SchemaRef {
        self.schema.clone()
    }

    fn file_name(&self) -> &str {
        &self.name
    }

    fn format(&self) -> InputFormat {
        InputFormat::Stream
    }

    fn total_rows(&self) -> Option<u64> {
        self.total
    }

    fn rows_read(&self) -> u64 {
        self.rows
    }

    fn next_batch(&mut self) -> Result<Option<InputBatch>> {
        if self.done {
            return Ok(None);
        }
        let batch = match self.batches.next() {
            None => {
                self.done = true;
                return Ok(None);
            }
            Some(Err(e)) => {
                self.done = true;
                return Err(self.malformed(format!("batch {}: {e}", self.index)));
            }
            Some(Ok(b)) => b,
        };
        // A batch whose fields are not the input's (a stream that changes its schema) is an
        // error; one that only lacks the schema's metadata takes it.
        let batch = if batch.schema_ref() == &self.schema {
            batch
        } else if batch.schema_ref().fields() == self.schema.fields() {
            batch.with_schema(self.schema.clone()).map_err(|e| {
                self.done = true;
                self.malformed(format!("batch {}: {e}", self.index))
            })?
        } else {
            self.done = true;
            return Err(self.malformed(format!(
                "batch {} has the columns {:?}, not the input's {:?}",
                self.index,
                field_names(batch.schema_ref()),
                field_names(&self.schema)
            )));
        };
        let b = InputBatch {
            first_row: self.rows,
            index: self.index,
            part: 0,
            batch,
        };
        self.rows += b.batch.num_rows() as u64;
        self.index += 1;
        Ok(Some(b))
    }
}

fn field_names(schema: &Schema) -> Vec<String> {
    schema.fields().iter().map(|f| f.name().clone()).collect()
}

/// What a finished [`MemorySink`] holds: the output's schema and its batches in order.
type Collected = (SchemaRef, Vec<RecordBatch>);

/// Where a [`MemorySink`] leaves its batches: kept by the caller, filled only when the sink is
/// finished (a command that fails, or a sink dropped unfinished, leaves it empty). Clones share
/// one slot.
#[derive(Clone, Debug, Default)]
pub struct MemoryOutput {
    slot: Arc<Mutex<Option<Collected>>>,
    /// The schema of the last sink created, finished or not.
    created: Arc<Mutex<Option<SchemaRef>>>,
}

impl MemoryOutput {
    /// An empty output.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// A sink named `name` (in messages) for batches of `schema`, finishing into this output.
    #[must_use]
    pub fn sink(&self, name: impl Into<String>, schema: &Schema) -> MemorySink {
        let schema = Arc::new(schema.clone());
        *self.created.lock().unwrap_or_else(PoisonError::into_inner) = Some(schema.clone());
        MemorySink {
            name: name.into(),
            schema,
            batches: Vec::new(),
            slot: self.slot.clone(),
        }
    }

    /// The schema of the last sink created for this output, finished or not (what a command
    /// would write, known once it created its output).
    #[must_use]
    pub fn created_schema(&self) -> Option<SchemaRef> {
        self.created
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// The schema and batches of the finished sink, taken out (`None` when no sink of this
    /// output has finished, or they were taken already).
    #[must_use]
    pub fn take(&self) -> Option<(SchemaRef, Vec<RecordBatch>)> {
        self.slot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
    }
}

/// A [`BatchSink`] that keeps every batch in memory and hands them to its [`MemoryOutput`] when
/// finished. Every batch must have the sink's columns (names, types, nullability).
#[derive(Debug)]
pub struct MemorySink {
    name: String,
    schema: SchemaRef,
    batches: Vec<RecordBatch>,
    slot: Arc<Mutex<Option<Collected>>>,
}

impl BatchSink for MemorySink {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        if batch.schema_ref().fields() != self.schema.fields() {
            return Err(Error::Shape {
                reason: format!(
                    "{}: a batch with the columns {:?} written to an output of the columns {:?}",
                    self.name,
                    field_names(batch.schema_ref()),
                    field_names(&self.schema)
                ),
            });
        }
        // The output's schema (with its metadata) on every batch.
        let batch = if batch.schema_ref() == &self.schema {
            batch.clone()
        } else {
            batch
                .clone()
                .with_schema(self.schema.clone())
                .map_err(|e| Error::Shape {
                    reason: format!("{}: {e}", self.name),
                })?
        };
        self.batches.push(batch);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<()> {
        let this = *self;
        *this.slot.lock().unwrap_or_else(PoisonError::into_inner) =
            Some((this.schema, this.batches));
        Ok(())
    }
}

#[cfg(test)]
#[path = "memory/tests.rs"]
mod tests;
