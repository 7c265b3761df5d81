//! Parquet plumbing shared by every file rollsweep writes: typed field builders that
//! carry units as field metadata, zstd writer properties, and an atomic write (temp
//! file, then rename) so that a killed process never leaves a half-written file.

use crate::output::{Error, Result};
use arrow_array::RecordBatch;
use arrow_schema::{DataType, Field, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};

/// Field-metadata key holding a column's unit.
pub const UNIT_KEY: &str = "unit";

/// A column field with its unit as metadata (`unit` = "" for none).
pub fn field(name: &str, data_type: DataType, nullable: bool, unit: &str) -> Field {
    let f = Field::new(name, data_type, nullable);
    if unit.is_empty() {
        f
    } else {
        f.with_metadata(HashMap::from([(UNIT_KEY.to_string(), unit.to_string())]))
    }
}

/// Rows per row group: large enough for good compression, small enough to stream.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// zstd-compressed writer properties carrying `metadata` as key-value metadata, without
/// dictionary encoding. A table's values are nearly all distinct (run ids, hashes, peaks,
/// times) or repeat in runs that zstd takes as well: plain encoding gave envelope_demo's
/// `runs.parquet` in 1.15 MB against 1.40 MB, and the writer thread's time fell by a
/// quarter (it hashed every value into a dictionary that never paid off).
pub fn properties(metadata: &[(String, String)]) -> WriterProperties {
    builder(metadata).build()
}

fn builder(metadata: &[(String, String)]) -> parquet::file::properties::WriterPropertiesBuilder {
    let kv = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(3).expect("zstd level 3 is valid")))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_dictionary_enabled(false)
        .set_key_value_metadata(Some(kv))
}

/// Properties for time histories: zstd level 1, and dictionary encoding for `run_id`,
/// which repeats on every sample of a run. Level 1 encodes the sampled floats about
/// twice as fast as level 3 (measured files a few percent larger).
pub fn trace_properties(metadata: &[(String, String)]) -> WriterProperties {
    builder(metadata)
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(1).expect("zstd level 1 is valid")))
        .set_column_dictionary_enabled(parquet::schema::types::ColumnPath::from("run_id"), true)
        .build()
}

/// `schema` carrying `metadata` as its own (Arrow schema) metadata: pyarrow's
/// `read_table(...).schema.metadata`, Polars and Arrow readers look there, while
/// Parquet tools (DuckDB's `parquet_kv_metadata`) read the file's key-value metadata.
/// Every file carries both.
pub fn annotated(schema: &SchemaRef, metadata: &[(String, String)]) -> SchemaRef {
    let mut meta = schema.metadata().clone();
    meta.extend(metadata.iter().cloned());
    std::sync::Arc::new(schema.as_ref().clone().with_metadata(meta))
}

fn props_metadata(props: &WriterProperties) -> Vec<(String, String)> {
    props
        .key_value_metadata()
        .map(|kvs| kvs.iter().map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default()
}

/// `batch` under `schema` (the same fields, with the file's metadata).
fn rebased(
    batch: &RecordBatch,
    schema: &SchemaRef,
) -> std::result::Result<RecordBatch, arrow_schema::ArrowError> {
    batch.clone().with_schema(schema.clone())
}

/// A whole Parquet file in memory: output as a pure function of its batches, so it can
/// be encoded on any thread and written by one.
pub fn encode(
    schema: SchemaRef,
    batches: &[RecordBatch],
    props: WriterProperties,
) -> std::result::Result<Vec<u8>, parquet::errors::ParquetError> {
    let schema = annotated(&schema, &props_metadata(&props));
    let mut w = ArrowWriter::try_new(Vec::new(), schema.clone(), Some(props))?;
    for b in batches {
        w.write(&rebased(b, &schema)?)?;
    }
    w.into_inner()
}

/// This machine's host name (`localhost` where it cannot be read).
pub fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into())
}

/// The temporary name under which `path` is written by this process.
pub fn temporary(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp-{}-{}", host(), std::process::id()))
}

/// Whether temporary files may still be created: false once a process stopping at once
/// has removed its own ([`forbid_temporaries`]).
static TEMPORARIES_ALLOWED: std::sync::RwLock<bool> = std::sync::RwLock::new(true);

/// Runs `create`, which creates a temporary file, unless the process is stopping at once,
/// in which case the thread waits here for the exit. Creations hold a read lock, so none
/// is under way while [`forbid_temporaries`] removes them.
fn creating<T>(create: impl FnOnce() -> T) -> T {
    let allowed = TEMPORARIES_ALLOWED.read().unwrap_or_else(std::sync::PoisonError::into_inner);
    if !*allowed {
        drop(allowed);
        loop {
            std::thread::park();
        }
    }
    create()
}

/// Creates the temporary file `tmp` holding `bytes`, unless the process is stopping at
/// once ([`forbid_temporaries`]): then the thread waits for the exit.
pub fn write_temporary(tmp: &Path, bytes: &[u8]) -> std::io::Result<()> {
    creating(|| std::fs::write(tmp, bytes))
}

/// Stops every later creation of a temporary file, once those under way are done, and
/// returns the guard that keeps it so: a process that stops at once then removes its
/// temporary files knowing that no thread makes a new one before it exits.
pub fn forbid_temporaries() -> std::sync::RwLockWriteGuard<'static, bool> {
    let mut allowed = TEMPORARIES_ALLOWED.write().unwrap_or_else(std::sync::PoisonError::into_inner);
    *allowed = false;
    allowed
}

/// Writes `bytes` to `path` under a temporary name, then renames it into place. A write
/// that fails (a full disk) removes its temporary file before the error is returned.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temporary(path);
    super::fault::file_op();
    write_temporary(&tmp, bytes).map_err(|e| discarded(&tmp, Error::io(&tmp, e)))?;
    super::fault::file_op();
    std::fs::rename(&tmp, path).map_err(|e| discarded(&tmp, Error::io(path, e)))
}

/// `error`, after removing the temporary file `tmp` whose write it ended: a partial file
/// is not left on a full disk until the next start cleans up.
pub fn discarded(tmp: &Path, error: Error) -> Error {
    let _ = std::fs::remove_file(tmp);
    error
}

/// A Parquet file being written under a temporary name, renamed into place on `finish`.
pub struct AtomicParquet {
    path: PathBuf,
    tmp: PathBuf,
    schema: SchemaRef,
    writer: Option<ArrowWriter<File>>,
}

impl AtomicParquet {
    /// Starts writing `path` (via a temporary sibling) with `schema` and `metadata`.
    pub fn create(path: &Path, schema: SchemaRef, metadata: &[(String, String)]) -> Result<Self> {
        let tmp = temporary(path);
        let schema = annotated(&schema, metadata);
        super::fault::file_op();
        let file = creating(|| File::create(&tmp)).map_err(|e| Error::io(&tmp, e))?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(properties(metadata)))
            .map_err(|e| discarded(&tmp, Error::parquet(path, e)))?;
        Ok(Self { path: path.to_path_buf(), tmp, schema, writer: Some(writer) })
    }

    /// Appends a batch.
    pub fn write(&mut self, batch: &RecordBatch) -> Result<()> {
        let batch =
            rebased(batch, &self.schema).map_err(|e| Error::Arrow { path: self.path.clone(), cause: e })?;
        let w = self.writer.as_mut().expect("writer open until finish");
        super::fault::file_op();
        w.write(&batch).map_err(|e| Error::parquet(&self.path, e))
    }

    /// Closes the file and moves it into place.
    pub fn finish(mut self) -> Result<()> {
        let w = self.writer.take().expect("writer open until finish");
        super::fault::file_op();
        w.close().map_err(|e| discarded(&self.tmp, Error::parquet(&self.path, e)))?;
        super::fault::file_op();
        std::fs::rename(&self.tmp, &self.path).map_err(|e| discarded(&self.tmp, Error::io(&self.path, e)))
    }
}

impl Drop for AtomicParquet {
    fn drop(&mut self) {
        if self.writer.is_some() {
            // Abandoned before finish: leave nothing behind.
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Writes `batches` to `path` atomically.
pub fn write_file(
    path: &Path,
    schema: SchemaRef,
    batches: &[RecordBatch],
    metadata: &[(String, String)],
) -> Result<()> {
    let mut w = AtomicParquet::create(path, schema, metadata)?;
    for b in batches {
        w.write(b)?;
    }
    w.finish()
}

/// Reads a whole Parquet file into batches, with its key-value metadata.
pub fn read_file(path: &Path) -> Result<(SchemaRef, Vec<RecordBatch>, HashMap<String, String>)> {
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| Error::parquet(path, e))?;
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kvs| kvs.iter().map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let schema = builder.schema().clone();
    let reader = builder.build().map_err(|e| Error::parquet(path, e))?;
    let batches = reader
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| Error::Arrow { path: path.to_path_buf(), cause: e })?;
    Ok((schema, batches, kv))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Float64Array, StringArray};
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use std::sync::Arc;

    /// Whether each column of the Parquet file `bytes` has a dictionary page.
    fn dictionaries(bytes: Vec<u8>) -> Vec<bool> {
        let mut file = tempfile::tempfile().unwrap();
        std::io::Write::write_all(&mut file, &bytes).unwrap();
        let reader = SerializedFileReader::new(file).unwrap();
        let rg = reader.metadata().row_group(0);
        rg.columns().iter().map(|c| c.dictionary_page_offset().is_some()).collect()
    }

    fn batch() -> RecordBatch {
        let ids: Vec<String> = (0..100).map(|i| format!("run-{}", i / 10)).collect();
        let schema = Arc::new(arrow_schema::Schema::new(vec![
            field("run_id", DataType::Utf8, false, ""),
            field("x_m", DataType::Float64, false, "m"),
        ]));
        let x = Float64Array::from_iter_values((0..100).map(|i| i as f64 * 0.1));
        RecordBatch::try_new(schema, vec![Arc::new(StringArray::from(ids)), Arc::new(x)]).unwrap()
    }

    #[test]
    fn tables_are_plain_and_traces_keep_the_run_id_dictionary() {
        let b = batch();
        let table = encode(b.schema(), std::slice::from_ref(&b), properties(&[])).unwrap();
        assert_eq!(dictionaries(table), [false, false]);
        let trace = encode(b.schema(), &[b], trace_properties(&[])).unwrap();
        assert_eq!(dictionaries(trace), [true, false]);
    }
}
