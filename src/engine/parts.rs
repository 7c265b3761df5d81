//! The files of a results directory while a sweep is under way: one part per chunk (Arrow
//! IPC, named by its chunk and, for a shard, by the shard that wrote it), one trace file
//! per chunk, and one manifest per shard; and the compaction of the parts, in chunk
//! order, into the final table.

use super::{PARTS_DIR, TRACES_DIR};
use crate::engine::shard::Shard;
use crate::engine::{Error, Result};
use crate::output::manifest::Manifest;
use crate::output::parquet::AtomicParquet;
use arrow_array::{Array, BooleanArray, RecordBatch, StringArray};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Sub-directory of the shards' manifests.
pub const SHARDS_DIR: &str = "shards";

/// Extension of part files (Arrow IPC).
pub const PART_EXT: &str = ".arrow";

/// The part of `chunk`: `runs-00000012.arrow`, or `runs-00000012.shard-00002-of-00004.arrow`
/// when a shard wrote it.
pub fn part_name(table: &str, chunk: u64, shard: Option<Shard>) -> String {
    match shard {
        None => format!("{table}-{chunk:08}{PART_EXT}"),
        Some(s) => format!("{table}-{chunk:08}.shard-{:05}-of-{:05}{PART_EXT}", s.index, s.count),
    }
}

/// The trace file of `chunk`.
pub fn trace_name(chunk: u64) -> String {
    format!("chunk-{chunk:08}.parquet")
}

/// The manifest file of a shard.
pub fn shard_manifest_name(s: Shard) -> String {
    format!("shard-{:05}-of-{:05}.json", s.index, s.count)
}

/// `batch` as the bytes of an Arrow IPC file.
pub fn encode_ipc(batch: &RecordBatch) -> std::result::Result<Vec<u8>, arrow_schema::ArrowError> {
    let mut w = arrow_ipc::writer::FileWriter::try_new(Vec::new(), &batch.schema())?;
    w.write(batch)?;
    w.finish()?;
    w.into_inner()
}

/// Reads the batches of an Arrow IPC part.
pub fn read_part(path: &Path) -> Result<Vec<RecordBatch>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = arrow_ipc::reader::FileReader::try_new(std::io::BufReader::new(file), None)
        .map_err(|e| Error::arrow(path, e))?;
    reader.collect::<std::result::Result<Vec<_>, _>>().map_err(|e| Error::arrow(path, e))
}

/// The part files present, by chunk (a chunk with two files means two shard layouts were
/// mixed: [`super::merge()`] refuses that).
pub fn part_files(parts: &Path, table: &str, n_chunks: u64) -> Result<BTreeMap<u64, Vec<PathBuf>>> {
    let mut done: BTreeMap<u64, Vec<PathBuf>> = BTreeMap::new();
    let entries = match std::fs::read_dir(parts) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(Error::io(parts, e)),
    };
    let prefix = format!("{table}-");
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(parts, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(&prefix).and_then(|r| r.strip_suffix(PART_EXT)) else { continue };
        let number = rest.split('.').next().unwrap_or("");
        if let Ok(c) = number.parse::<u64>() {
            if c < n_chunks && number.len() == 8 {
                done.entry(c).or_default().push(entry.path());
            }
        }
    }
    for files in done.values_mut() {
        files.sort();
    }
    Ok(done)
}

/// The shards' manifests in `dir`, by file name.
pub fn shard_manifests(dir: &Path) -> Result<Vec<(PathBuf, Manifest)>> {
    let sdir = dir.join(SHARDS_DIR);
    let entries = match std::fs::read_dir(&sdir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::io(&sdir, e)),
    };
    let mut out = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(&sdir, e))?.path();
        let is_manifest = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("shard-") && n.ends_with(".json"));
        if is_manifest {
            out.push((path.clone(), Manifest::read_path(&path)?.expect("listed file exists")));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok(out)
}

/// Counts of one table: failed and found statuses, true rollovers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// Items whose status is `failed`.
    pub failed: u64,
    /// Items whose status is `found`.
    pub found: u64,
    /// Searches met already at their range's start (status `below_range`).
    pub below_range: u64,
    /// Runs that rolled over.
    pub rollovers: u64,
    /// Runs that evaluated a tyre outside its property file's ranges.
    pub tyre_outside_runs: u64,
}

impl Counts {
    /// Adds a batch's counts (columns looked up by name).
    pub fn add(&mut self, batch: &RecordBatch) {
        let status = |want: &str| {
            batch
                .column_by_name("status")
                .and_then(|c| c.as_any().downcast_ref::<StringArray>())
                .map_or(0, |s| s.iter().filter(|v| *v == Some(want)).count() as u64)
        };
        self.failed += status("failed");
        self.found += status("found");
        self.below_range += status("below_range");
        self.rollovers += batch
            .column_by_name("rollover")
            .and_then(|c| c.as_any().downcast_ref::<BooleanArray>())
            .map_or(0, |b| b.iter().filter(|v| *v == Some(true)).count() as u64);
        self.tyre_outside_runs += batch
            .column_by_name("tyre_outside_steps")
            .and_then(|c| c.as_any().downcast_ref::<arrow_array::UInt64Array>())
            .map_or(0, |n| n.iter().filter(|v| v.is_some_and(|n| n > 0)).count() as u64);
    }
}

/// Streams `parts` (one file per chunk, in chunk order) into the final table of `dir`,
/// then removes the parts directory; returns the rows and counts.
pub fn compact(
    dir: &Path,
    table: &str,
    parts: &BTreeMap<u64, Vec<PathBuf>>,
    schema: arrow_schema::SchemaRef,
    meta: &[(String, String)],
) -> Result<(u64, Counts)> {
    let out = dir.join(format!("{table}.parquet"));
    let mut writer = AtomicParquet::create(&out, schema, meta)?;
    let (mut rows, mut counts) = (0, Counts::default());
    for files in parts.values() {
        for b in &read_part(&files[0])? {
            counts.add(b);
            rows += b.num_rows() as u64;
            writer.write(b)?;
        }
    }
    writer.finish()?;
    let p = dir.join(PARTS_DIR);
    crate::output::fault::file_op();
    std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
    Ok((rows, counts))
}

/// Rows in a Parquet file, from its footer.
pub fn rows_in(path: &Path) -> Result<u64> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| Error::parquet(path, e))?;
    Ok(builder.metadata().file_metadata().num_rows() as u64)
}

/// Whether `dir` has the trace file of every chunk in `0..n_chunks`; the missing ones.
pub fn missing_traces(dir: &Path, n_chunks: u64) -> Vec<u64> {
    (0..n_chunks).filter(|&c| !dir.join(TRACES_DIR).join(trace_name(c)).is_file()).collect()
}
