//! Parquet output: [`create`] and the [`BatchSink`] over `ArrowWriter`.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::sync::Arc;

use ::parquet::arrow::ArrowSchemaConverter;
use ::parquet::arrow::arrow_writer::{ArrowWriter, ArrowWriterOptions};
use ::parquet::basic::{
    Compression as Codec, Encoding, GzipLevel, Type as PhysicalType, ZstdLevel,
};
use ::parquet::errors::ParquetError;
use ::parquet::file::metadata::KeyValue;
use ::parquet::file::properties::WriterProperties;
use arrow_array::RecordBatch;
use arrow_schema::{Schema, SchemaRef};

use super::one_line;
use crate::Result;
use crate::error::Error;
use crate::geo::{GEO_KEY, GeoBounds};
use crate::io::sink::cannot_hold;
use crate::io::{BatchSink, Compression, OutputFile};

/// Rows per row group.
pub(crate) const ROW_GROUP_ROWS: usize = 1 << 20;
/// The zstd level of Parquet output (level 1: as small as level 3 within a few percent on
/// float data, which byte-stream-split leaves to the entropy coder, and faster to write).
pub(crate) const ZSTD_LEVEL: i32 = 1;
/// Key of the Arrow schema arrow-rs embeds (never copied as plain metadata).
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// A Parquet OUT being written.
struct ParquetSink {
    out: String,
    /// The batches' schema (fields only are compared).
    schema: SchemaRef,
    writer: Option<ArrowWriter<Box<dyn Write + Send>>>,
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
    let writer = ArrowWriter::try_new_with_options(
        sink,
        plain,
        ArrowWriterOptions::new().with_properties(props),
    )
    .map_err(write_err(out))?;
    Ok(Box::new(ParquetSink {
        out: out.to_owned(),
        schema: Arc::new(schema.clone()),
        writer: Some(writer),
        file,
        geo,
    }))
}

impl BatchSink for ParquetSink {
    fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        if batch.schema().fields() != self.schema.fields() {
            return Err(Error::Shape {
                reason: format!("{}: a batch whose columns are not the output's", self.out),
            });
        }
        let Some(w) = self.writer.as_mut() else {
            return Err(cannot_hold(&self.out, "written after an error"));
        };
        if let Some(g) = self.geo.as_mut() {
            g.update(batch);
        }
        if let Err(e) = w.write(batch) {
            // A failed writer is not used again: dropping it (and the OutputFile) leaves no file.
            self.writer = None;
            return Err(write_err(&self.out)(e));
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<()> {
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
