//! Parquet output: [`create`] and the [`BatchSink`] over `ArrowWriter`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::sync::Arc;

use ::parquet::arrow::ArrowSchemaConverter;
use ::parquet::arrow::arrow_writer::{
    ArrowColumnChunk, ArrowColumnWriter, ArrowLeafColumn, ArrowRowGroupWriterFactory, ArrowWriter,
    ArrowWriterOptions, compute_leaves,
};
use ::parquet::basic::{
    Compression as Codec, Encoding, GzipLevel, Type as PhysicalType, ZstdLevel,
};
use ::parquet::errors::ParquetError;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::writer::SerializedFileWriter;
use arrow_array::RecordBatch;
use arrow_schema::{Schema, SchemaRef};
use rayon::iter::{IndexedParallelIterator, IntoParallelIterator, ParallelIterator};

use super::one_line;
use crate::Result;
use crate::error::Error;
use crate::geo::{GEO_KEY, GeoBounds};
use crate::io::sink::cannot_hold;
use crate::io::{BatchSink, Compression, OutputFile};

/// Rows per row group.
pub(crate) const ROW_GROUP_ROWS: usize = 1 << 20;
/// The zstd level of Parquet output. Level 1: on 10 M byte-stream-split f32 points level 3
/// was 0.5 % smaller and 28 % slower to write.
pub(crate) const ZSTD_LEVEL: i32 = 1;
/// Key of the Arrow schema arrow-rs embeds (never copied as plain metadata).
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// The file writer under a [`ParquetSink`].
type FileWriter = SerializedFileWriter<Box<dyn Write + Send>>;

/// A Parquet OUT being written: the batches of a row group are gathered, then its column
/// chunks encoded in parallel (one column per thread at a time, `ArrowColumnWriter`s of
/// arrow-rs) and appended in order.
struct ParquetSink {
    out: String,
    /// The batches' schema (fields only are compared).
    schema: SchemaRef,
    /// The schema the file is written with (the fields, no metadata).
    plain: SchemaRef,
    /// `None` after an error: the sink is not used again (and leaves no file).
    writer: Option<FileWriter>,
    factory: ArrowRowGroupWriterFactory,
    /// The batches of the row group being gathered, and their rows.
    pending: Vec<RecordBatch>,
    pending_rows: usize,
    /// Row groups written.
    groups: usize,
    /// The file OUT (a handle to the file written, for the fsync) and its commit; `None` for
    /// stdout.
    file: Option<(File, OutputFile)>,
    /// The GeoParquet bounding boxes, recomputed from every batch written.
    geo: Option<GeoBounds>,
}

/// The parquet codec of `--compression` (zstd when not given).
fn codec(c: Option<Compression>) -> Codec {
    match c.unwrap_or(Compression::Zstd) {
        Compression::None => Codec::UNCOMPRESSED,
        Compression::Snappy => Codec::SNAPPY,
        Compression::Gzip => Codec::GZIP(GzipLevel::default()),
        Compression::Lz4 => Codec::LZ4_RAW,
        Compression::Zstd => Codec::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL).unwrap_or_default()),
    }
}

/// A write error naming OUT: an I/O error as such, anything else (a value Parquet cannot hold
/// as the schema says) as [`Error::Unrepresentable`].
fn write_err(out: &str) -> impl FnOnce(ParquetError) -> Error + '_ {
    move |e| match e {
        ParquetError::External(inner) => match inner.downcast::<std::io::Error>() {
            Ok(io) => Error::Write {
                file: out.to_owned(),
                source: *io,
            },
            Err(other) => cannot_hold(out, other.to_string()),
        },
        other => cannot_hold(out, format!("cannot write Parquet: {}", one_line(&other))),
    }
}

/// The writer properties: `codec`, row groups of [`ROW_GROUP_ROWS`], every Float32/Float64 leaf
/// column `BYTE_STREAM_SPLIT` without dictionary, `metadata` as the file's key-value metadata.
fn properties(
    out: &str,
    schema: &Schema,
    codec: Codec,
    metadata: Vec<KeyValue>,
) -> Result<WriterProperties> {
    let descr = ArrowSchemaConverter::new().convert(schema).map_err(|e| {
        cannot_hold(
            out,
            format!("Parquet cannot hold the columns: {}", one_line(&e)),
        )
    })?;
    let mut b = WriterProperties::builder()
        .set_compression(codec)
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_created_by(format!("rigid {}", env!("CARGO_PKG_VERSION")))
        .set_key_value_metadata((!metadata.is_empty()).then_some(metadata));
    for col in descr.columns() {
        if matches!(
            col.physical_type(),
            PhysicalType::FLOAT | PhysicalType::DOUBLE
        ) {
            let path = col.path().clone();
            b = b
                .set_column_encoding(path.clone(), Encoding::BYTE_STREAM_SPLIT)
                .set_column_dictionary_enabled(path, false);
        }
    }
    Ok(b.build())
}

/// Create the Parquet OUT `out` (`-`: stdout) for batches of `schema`, compressed with
/// `compression` (zstd when `None`), refusing any of `inputs` as OUT.
pub(crate) fn create(
    out: &str,
    schema: &Schema,
    compression: Option<Compression>,
    inputs: &[&str],
) -> Result<Box<dyn BatchSink>> {
    // The schema's metadata goes into the file's key-value metadata (where pyarrow, DuckDB and
    // GeoParquet readers look), the `geo` key last, once, with its bounding boxes recomputed;
    // the embedded Arrow schema carries the fields (types, field metadata) only.
    let geo = GeoBounds::from_schema(schema);
    let mut metadata: Vec<KeyValue> = schema
        .metadata()
        .iter()
        .filter(|(k, _)| k.as_str() != ARROW_SCHEMA_KEY && (geo.is_none() || k.as_str() != GEO_KEY))
        .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
        .collect();
    metadata.sort_by(|a, b| a.key.cmp(&b.key));
    let plain = Arc::new(Schema::new(schema.fields().clone()));
    let props = properties(out, &plain, codec(compression), metadata)?;
    let (sink, file): (Box<dyn Write + Send>, _) = if out == "-" {
        (
            Box::new(BufWriter::with_capacity(1 << 20, std::io::stdout())),
            None,
        )
    } else {
        let (f, handle) = OutputFile::create(out, inputs)?;
        let dup = f.try_clone().map_err(|source| Error::Write {
            file: out.to_owned(),
            source,
        })?;
        (
            Box::new(BufWriter::with_capacity(1 << 20, f)),
            Some((dup, handle)),
        )
    };
    // ArrowWriter sets the file up (the Arrow schema embedded in the properties); its file
    // writer and row-group factory then write the row groups column-parallel.
    let (writer, factory) = ArrowWriter::try_new_with_options(
        sink,
        plain.clone(),
        ArrowWriterOptions::new().with_properties(props),
    )
    .and_then(ArrowWriter::into_serialized_writer)
    .map_err(write_err(out))?;
    Ok(Box::new(ParquetSink {
        out: out.to_owned(),
        schema: Arc::new(schema.clone()),
        plain,
        writer: Some(writer),
        factory,
        pending: Vec::new(),
        pending_rows: 0,
        groups: 0,
        file,
        geo,
    }))
}

/// Encode each leaf column's pieces with its writer, a column at a time per thread of the
/// current rayon pool (the CLI's `--threads`; the global pool otherwise); the chunks in column
/// order.
fn encode_columns(
    writers: Vec<ArrowColumnWriter>,
    leaves: Vec<Vec<ArrowLeafColumn>>,
) -> std::result::Result<Vec<ArrowColumnChunk>, ParquetError> {
    fn one(
        (mut w, pieces): (ArrowColumnWriter, Vec<ArrowLeafColumn>),
    ) -> std::result::Result<ArrowColumnChunk, ParquetError> {
        for p in &pieces {
            w.write(p)?;
        }
        w.close()
    }
    if rayon::current_num_threads() <= 1 || writers.len() <= 1 {
        return writers.into_iter().zip(leaves).map(one).collect();
    }
    // One column per task (with_max_len(1)): the columns of a row group are few and uneven.
    writers
        .into_par_iter()
        .zip(leaves)
        .with_max_len(1)
        .map(one)
        .collect()
}

impl ParquetSink {
    /// Encode and write the gathered batches as one row group.
    fn flush_group(&mut self) -> std::result::Result<(), ParquetError> {
        if self.pending_rows == 0 {
            return Ok(());
        }
        let batches = std::mem::take(&mut self.pending);
        self.pending_rows = 0;
        let writers = self.factory.create_column_writers(self.groups)?;
        let mut leaves: Vec<Vec<ArrowLeafColumn>> = (0..writers.len())
            .map(|_| Vec::with_capacity(batches.len()))
            .collect();
        for b in &batches {
            let mut k = 0;
            for (field, col) in self.plain.fields().iter().zip(b.columns()) {
                for leaf in compute_leaves(field, col)? {
                    leaves
                        .get_mut(k)
                        .ok_or_else(|| {
                            ParquetError::General("more leaf columns than the schema's".into())
                        })?
                        .push(leaf);
                    k += 1;
                }
            }
        }
        drop(batches);
        let chunks = encode_columns(writers, leaves)?;
        let w = self
            .writer
            .as_mut()
            .ok_or_else(|| ParquetError::General("written after an error".into()))?;
        let mut rg = w.next_row_group()?;
        for c in chunks {
            c.append_to_row_group(&mut rg)?;
        }
        rg.close()?;
        self.groups += 1;
        Ok(())
    }

    /// [`ParquetSink::flush_group`], the sink ended on an error.
    fn flush_or_fail(&mut self) -> Result<()> {
        self.flush_group().map_err(|e| {
            self.writer = None;
            write_err(&self.out)(e)
        })
    }
}

impl BatchSink for ParquetSink {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        if batch.schema().fields() != self.schema.fields() {
            return Err(Error::Shape {
                reason: format!("{}: a batch whose columns are not the output's", self.out),
            });
        }
        if self.writer.is_none() {
            return Err(cannot_hold(&self.out, "written after an error"));
        }
        if let Some(g) = self.geo.as_mut() {
            g.update(batch);
        }
        let mut rest = batch.clone();
        while rest.num_rows() > 0 {
            let take = (ROW_GROUP_ROWS - self.pending_rows).min(rest.num_rows());
            self.pending.push(rest.slice(0, take));
            self.pending_rows += take;
            rest = rest.slice(take, rest.num_rows() - take);
            if self.pending_rows == ROW_GROUP_ROWS {
                self.flush_or_fail()?;
            }
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
        if self.writer.is_none() {
            return Err(cannot_hold(&self.out, "finished after an error"));
        }
        self.flush_or_fail()?;
        let Some(mut w) = self.writer.take() else {
            return Err(cannot_hold(&self.out, "finished after an error"));
        };
        if let Some(g) = self.geo.take()
            && let Some(json) = g.finish()
        {
            w.append_key_value_metadata(KeyValue::new(GEO_KEY.to_owned(), json));
        }
        w.finish().map_err(write_err(&self.out))?;
        w.inner_mut().flush().map_err(|source| Error::Write {
            file: self.out.clone(),
            source,
        })?;
        drop(w);
        if let Some((file, handle)) = self.file.take() {
            handle.commit(file)?;
        }
        Ok(())
    }
}
