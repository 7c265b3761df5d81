//! The sweep runner: items (runs, or threshold searches) computed in parallel with rayon,
//! chunk by chunk, streamed through a bounded channel to one writer thread that writes
//! each chunk as a part file (temporary name, then rename). A chunk is done exactly when
//! its part exists, so a sweep killed at any moment resumes by computing only the chunks
//! that have no part. When every chunk is done the parts are compacted, in plan order,
//! into the final Parquet table. Parts are Arrow IPC files: a Parquet file costs about
//! 2 ms of fixed overhead to write, an IPC file almost none, and parts are read once. Results do not depend on the thread count: every item is a pure
//! function of its index, and the final file is written in index order.

use crate::error::{Error, Result};
use crate::output::manifest::{Manifest, Session, MANIFEST};
use crate::output::parquet::AtomicParquet;
use crate::output::table::TableDef;
use crate::output::{META_SPEC_HASH, META_SWEEP, META_VERSION, VERSION};
use crate::sim::Trace;
use arrow_array::{Array, BooleanArray, RecordBatch, StringArray};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::sync_channel;
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Sub-directory of part files while a sweep is under way.
pub const PARTS_DIR: &str = "parts";
/// Sub-directory of trace files.
pub const TRACES_DIR: &str = "traces";

/// What the spec says about itself, for the manifest and file metadata.
#[derive(Debug, Clone)]
pub struct Identity {
    /// Sweep name.
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// The spec file path as given.
    pub spec_file: String,
    /// The spec's text.
    pub spec_text: String,
    /// SHA-256 of the resolved spec.
    pub spec_hash: String,
    /// The resolved spec.
    pub resolved: serde_json::Value,
}

/// One computed item.
pub struct Computed<R> {
    /// The table row.
    pub row: R,
    /// Its trace, tagged with the run id, when traces are on.
    pub trace: Option<(String, Trace)>,
}

/// A set of independent items the engine can run: a sweep's runs, or threshold searches.
pub trait Job: Sync {
    /// The row type of the main table.
    type Row: Send;
    /// Name of the main table (`runs` → `runs.parquet`).
    fn table_name(&self) -> &'static str;
    /// Number of items.
    fn total(&self) -> u64;
    /// The main table's definition.
    fn table(&self) -> TableDef<Self::Row>;
    /// Computes item `index`. Must be a pure function of the index.
    fn compute(&self, index: u64) -> Computed<Self::Row>;
    /// Whether items carry traces.
    fn traces(&self) -> bool;
    /// The spec's identity.
    fn identity(&self) -> &Identity;
}

/// Reports progress (an indicatif bar in the CLI; nothing in tests).
pub trait Progress: Sync {
    /// Work starts: `todo` items to compute, `done` already in the directory.
    fn begin(&self, _todo: u64, _done: u64) {}
    /// `n` more items are done.
    fn advance(&self, _n: u64) {}
    /// Work ended.
    fn end(&self) {}
}

/// No progress output.
pub struct Quiet;
impl Progress for Quiet {}

/// How to run a sweep.
#[derive(Debug, Clone)]
pub struct Options {
    /// Results directory.
    pub out_dir: PathBuf,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// Replace results of another spec (or restart this one) instead of refusing.
    pub overwrite: bool,
    /// Items per part file (default: from the plan size).
    pub chunk_size: Option<u64>,
    /// Stop after this many chunks (for tests of interruption); `None` = all.
    pub max_chunks: Option<u64>,
}

/// What a sweep did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Results directory.
    pub out_dir: PathBuf,
    /// Items in the plan.
    pub total: u64,
    /// Items found already done (resumed).
    pub resumed: u64,
    /// Items computed now.
    pub computed: u64,
    /// Failed items in the whole dataset.
    pub failed: u64,
    /// Rollovers in the whole dataset.
    pub rollovers: u64,
    /// Items whose status is `found` (threshold searches and calibrations).
    pub found: u64,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Time spent on output, summed over threads: encoding parts and traces (workers),
    /// writing them (writer) and compacting (s).
    pub write_s: f64,
    /// Whether the dataset is complete (false when stopped by `max_chunks`).
    pub complete: bool,
    /// Worker threads used.
    pub threads: usize,
}

/// Items per part file when not given: about 256 parts, of 16 to 2 048 items each (16
/// when traces are on, as each run carries its time history). Depends on the plan only,
/// never on the thread count, so a resumed sweep cuts its chunks the same way.
pub fn default_chunk_size(total: u64, traces: bool) -> u64 {
    let cap = if traces { 16 } else { 2048 };
    total.div_ceil(256).clamp(16, cap)
}

/// Extension of part files (Arrow IPC).
const PART_EXT: &str = ".arrow";

fn part_name(table: &str, chunk: u64) -> String {
    format!("{table}-{chunk:08}{PART_EXT}")
}

/// `batch` as the bytes of an Arrow IPC file.
fn encode_ipc(batch: &RecordBatch) -> std::result::Result<Vec<u8>, arrow_schema::ArrowError> {
    let mut w = arrow_ipc::writer::FileWriter::try_new(Vec::new(), &batch.schema())?;
    w.write(batch)?;
    w.finish()?;
    w.into_inner()
}

/// Reads the batches of an Arrow IPC part.
fn read_part(path: &Path) -> Result<Vec<RecordBatch>> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let reader = arrow_ipc::reader::FileReader::try_new(std::io::BufReader::new(file), None)
        .map_err(|e| Error::Arrow { path: path.to_path_buf(), source: e })?;
    reader
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| Error::Arrow { path: path.to_path_buf(), source: e })
}

fn trace_name(chunk: u64) -> String {
    format!("chunk-{chunk:08}.parquet")
}

/// Chunks whose part file exists.
fn done_chunks(parts: &Path, table: &str, n_chunks: u64) -> Result<BTreeSet<u64>> {
    let mut done = BTreeSet::new();
    let entries = match std::fs::read_dir(parts) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(done),
        Err(e) => return Err(Error::io(parts, e)),
    };
    let prefix = format!("{table}-");
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(parts, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if let Some(c) = name
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(PART_EXT))
            .and_then(|n| n.parse::<u64>().ok())
        {
            if c < n_chunks {
                done.insert(c);
            }
        }
    }
    Ok(done)
}

/// Removes the files rollsweep writes (never anything else) from `dir`.
fn clear(dir: &Path) -> Result<()> {
    for name in [MANIFEST, "runs.parquet", "thresholds.parquet", "calibrations.parquet"] {
        let p = dir.join(name);
        if p.exists() {
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
        }
    }
    for sub in [PARTS_DIR, TRACES_DIR] {
        let p = dir.join(sub);
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
        }
    }
    Ok(())
}

/// Checks that `dir` may receive this sweep's results; returns the previous manifest
/// when resuming the same sweep.
fn prepare(dir: &Path, id: &Identity, table: &str, overwrite: bool) -> Result<Option<Manifest>> {
    if !dir.exists() {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        return Ok(None);
    }
    let refuse = |message: String| Err(Error::Dataset { path: dir.to_path_buf(), message });
    match Manifest::read(dir)? {
        Some(m) if !overwrite && m.spec_hash == id.spec_hash && m.table == table => {
            if m.rollsweep_version != VERSION {
                return refuse(format!(
                    "holds results of this sweep written by rollsweep {}, not {VERSION}; \
                     use --overwrite to recompute them",
                    m.rollsweep_version
                ));
            }
            Ok(Some(m))
        }
        Some(m) if !overwrite => refuse(format!(
            "holds the results of another sweep (`{}`, spec hash {}…), not of this spec (`{}`, spec hash {}…); \
             use --overwrite to replace them, or --out to choose another directory",
            m.name,
            &m.spec_hash[..12.min(m.spec_hash.len())],
            id.name,
            &id.spec_hash[..12]
        )),
        Some(_) => {
            clear(dir)?;
            Ok(None)
        }
        None => {
            let mut entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
            if entries.next().is_some() && !overwrite {
                return refuse(
                    "is not empty and holds no manifest.json, so it is not a rollsweep results directory; \
                     choose another --out, or pass --overwrite to write into it anyway"
                        .into(),
                );
            }
            clear(dir)?;
            Ok(None)
        }
    }
}

/// Rows in a Parquet file, from its footer.
fn rows_in(path: &Path) -> Result<u64> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| Error::parquet(path, e))?;
    Ok(builder.metadata().file_metadata().num_rows() as u64)
}

fn now_unix_s() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

fn metadata(id: &Identity, table: &str) -> Vec<(String, String)> {
    vec![
        (META_VERSION.into(), VERSION.into()),
        (META_SPEC_HASH.into(), id.spec_hash.clone()),
        (META_SWEEP.into(), id.name.clone()),
        ("rollsweep.table".into(), table.into()),
    ]
}

/// Counts of one table: failed and found statuses, true rollovers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Counts {
    failed: u64,
    found: u64,
    rollovers: u64,
}

/// Counts a batch (columns looked up by name).
fn count(batch: &RecordBatch) -> Counts {
    let status = |want: &str| {
        batch
            .column_by_name("status")
            .and_then(|c| c.as_any().downcast_ref::<StringArray>())
            .map_or(0, |s| s.iter().filter(|v| *v == Some(want)).count() as u64)
    };
    let rollovers = batch
        .column_by_name("rollover")
        .and_then(|c| c.as_any().downcast_ref::<BooleanArray>())
        .map_or(0, |b| b.iter().filter(|v| *v == Some(true)).count() as u64);
    Counts { failed: status("failed"), found: status("found"), rollovers }
}

/// Writes the final table while chunks arrive: each chunk's rows go in as soon as every
/// earlier chunk is in; later ones wait in a small reorder buffer.
struct Streamer {
    writer: Option<AtomicParquet>,
    pending: BTreeMap<u64, RecordBatch>,
    next: u64,
    rows: u64,
    counts: Counts,
    error: Option<Error>,
}

impl Streamer {
    fn new(dir: &Path, table: &str, schema: arrow_schema::SchemaRef, meta: &[(String, String)]) -> Self {
        let path = dir.join(format!("{table}.parquet"));
        let (writer, error) = match AtomicParquet::create(&path, schema, meta) {
            Ok(w) => (Some(w), None),
            Err(e) => (None, Some(e)),
        };
        Self { writer, pending: BTreeMap::new(), next: 0, rows: 0, counts: Counts::default(), error }
    }

    fn push(&mut self, chunk: u64, batch: RecordBatch) -> Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.pending.insert(chunk, batch);
        while let Some(b) = self.pending.remove(&self.next) {
            let c = count(&b);
            self.counts.failed += c.failed;
            self.counts.found += c.found;
            self.counts.rollovers += c.rollovers;
            self.rows += b.num_rows() as u64;
            self.writer.as_mut().expect("writer open").write(&b)?;
            self.next += 1;
        }
        Ok(())
    }

    /// Closes the table if every chunk went in; otherwise drops it (a later session
    /// compacts from the parts).
    fn finish(mut self, n_chunks: u64) -> Result<Option<(u64, Counts)>> {
        if self.next < n_chunks {
            return Ok(None);
        }
        self.writer.take().expect("writer open").finish()?;
        Ok(Some((self.rows, self.counts)))
    }
}

/// Streams the parts, in chunk order, into the final table; returns its rows and counts.
fn compact(
    dir: &Path,
    table: &str,
    n_chunks: u64,
    def_schema: arrow_schema::SchemaRef,
    meta: &[(String, String)],
) -> Result<(u64, Counts)> {
    let parts = dir.join(PARTS_DIR);
    let out = dir.join(format!("{table}.parquet"));
    let mut writer = AtomicParquet::create(&out, def_schema, meta)?;
    let (mut rows, mut counts) = (0, Counts::default());
    for c in 0..n_chunks {
        let path = parts.join(part_name(table, c));
        let batches = read_part(&path)?;
        for b in &batches {
            let c = count(b);
            counts.failed += c.failed;
            counts.found += c.found;
            counts.rollovers += c.rollovers;
            rows += b.num_rows() as u64;
            writer.write(b)?;
        }
    }
    writer.finish()?;
    std::fs::remove_dir_all(&parts).map_err(|e| Error::io(&parts, e))?;
    Ok((rows, counts))
}

/// One chunk's files, encoded (by a worker) and ready to be written (by the writer).
struct Encoded {
    chunk: u64,
    items: u64,
    /// The rows, for streaming into the final table.
    batch: RecordBatch,
    /// The part (Arrow IPC).
    part: Vec<u8>,
    /// The trace file (Parquet), when traces are on.
    trace: Option<Vec<u8>>,
    /// Time spent encoding (s).
    encode_s: f64,
}

/// Encodes one chunk's part and traces: pure, so any thread can do it.
fn encode_chunk<J: Job>(
    job: &J,
    def: &TableDef<J::Row>,
    dir: &Path,
    meta: &[(String, String)],
    chunk: u64,
    items: Vec<Computed<J::Row>>,
) -> Result<Encoded> {
    let started = Instant::now();
    let n = items.len() as u64;
    let trace = if job.traces() {
        let path = dir.join(TRACES_DIR).join(trace_name(chunk));
        let traced: Vec<(&str, &Trace)> =
            items.iter().filter_map(|c| c.trace.as_ref().map(|(id, t)| (id.as_str(), t))).collect();
        let batch = crate::output::trace::batch(&traced, true, &path)?;
        let props = crate::output::parquet::trace_properties(meta);
        Some(
            crate::output::parquet::encode(crate::output::trace::schema(true), &[batch], props)
                .map_err(|e| Error::parquet(&path, e))?,
        )
    } else {
        None
    };
    let path = dir.join(PARTS_DIR).join(part_name(job.table_name(), chunk));
    let rows: Vec<J::Row> = items.into_iter().map(|c| c.row).collect();
    let arrow = |e| Error::Arrow { path: path.clone(), source: e };
    let batch = def.batch(&rows).map_err(arrow)?;
    let part = encode_ipc(&batch).map_err(arrow)?;
    Ok(Encoded { chunk, items: n, batch, part, trace, encode_s: started.elapsed().as_secs_f64() })
}

/// Writes one chunk: its traces (if any), then its part, whose appearance marks it done.
fn write_chunk(table: &str, dir: &Path, e: &Encoded) -> Result<()> {
    if let Some(bytes) = &e.trace {
        crate::output::parquet::write_atomic(&dir.join(TRACES_DIR).join(trace_name(e.chunk)), bytes)?;
    }
    crate::output::parquet::write_atomic(&dir.join(PARTS_DIR).join(part_name(table, e.chunk)), &e.part)
}

/// Runs `job` into `opts.out_dir`, resuming what a previous invocation left.
pub fn run<J: Job>(job: &J, opts: &Options, progress: &dyn Progress) -> Result<Report> {
    let started = Instant::now();
    let dir = opts.out_dir.as_path();
    let table = job.table_name();
    let id = job.identity();
    let previous = prepare(dir, id, table, opts.overwrite)?;
    let total = job.total();
    let chunk_size = match (&previous, opts.chunk_size) {
        (Some(m), Some(c)) if c != m.chunk_size => {
            return Err(Error::Dataset {
                path: dir.to_path_buf(),
                message: format!(
                    "was started with chunk size {}, not {c}; resume without --chunk-size",
                    m.chunk_size
                ),
            })
        }
        (Some(m), _) => m.chunk_size,
        (None, Some(c)) if c > 0 => c,
        _ => default_chunk_size(total, job.traces()),
    };
    let n_chunks = total.div_ceil(chunk_size);
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        opts.threads
    };
    let mut manifest = previous.clone().unwrap_or_else(|| Manifest {
        rollsweep_version: VERSION.into(),
        table: table.into(),
        name: id.name.clone(),
        description: id.description.clone(),
        spec_file: id.spec_file.clone(),
        spec_text: id.spec_text.clone(),
        spec_hash: id.spec_hash.clone(),
        resolved: id.resolved.clone(),
        total,
        chunk_size,
        chunks: n_chunks,
        status: "running".into(),
        completed: 0,
        failed: 0,
        found: 0,
        rollovers: 0,
        wall_time_s: 0.0,
        sessions: Vec::new(),
        files: Vec::new(),
    });
    let final_path = dir.join(format!("{table}.parquet"));
    // Complete if the final table holds every item — also when a kill came after the
    // compaction but before the manifest said so.
    let already_complete =
        final_path.exists() && (manifest.status == "complete" || rows_in(&final_path)? == total);
    if already_complete && dir.join(PARTS_DIR).exists() {
        let p = dir.join(PARTS_DIR);
        std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
    }
    let done = if already_complete {
        (0..n_chunks).collect()
    } else {
        done_chunks(&dir.join(PARTS_DIR), table, n_chunks)?
    };
    let mut todo: Vec<u64> = (0..n_chunks).filter(|c| !done.contains(c)).collect();
    if let Some(m) = opts.max_chunks {
        todo.truncate(m as usize);
    }
    let items_in = |c: u64| (chunk_size.min(total - c * chunk_size)) as u64;
    let resumed: u64 = done.iter().map(|&c| items_in(c)).sum();
    manifest.status = if already_complete { "complete".into() } else { "running".into() };
    manifest.write(dir)?;
    for sub in [PARTS_DIR, TRACES_DIR] {
        if (sub == PARTS_DIR && !already_complete) || (sub == TRACES_DIR && job.traces()) {
            let p = dir.join(sub);
            std::fs::create_dir_all(&p).map_err(|e| Error::io(&p, e))?;
        }
    }

    let meta = metadata(id, table);
    let def = job.table();
    let to_compute: u64 = todo.iter().map(|&c| items_in(c)).sum();
    progress.begin(to_compute, resumed);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Dataset {
        path: dir.to_path_buf(),
        message: format!("cannot start {threads} threads: {e}"),
    })?;
    let cancel = AtomicBool::new(false);
    let (tx, rx) = sync_channel::<Result<Encoded>>(2 * threads);
    let mut write_s = 0.0;
    // A fresh session computes every chunk, nearly in order: it streams them straight
    // into the final table instead of compacting the parts afterwards.
    let stream = done.is_empty() && todo.len() as u64 == n_chunks;
    let write_result: Result<Option<(u64, Counts)>> = std::thread::scope(|s| {
        let writer = s.spawn(|| {
            let mut first_error = None;
            let mut busy = 0.0;
            let mut streamer =
                if stream { Some(Streamer::new(dir, table, def.schema(), &meta)) } else { None };
            for encoded in rx {
                if first_error.is_some() {
                    continue; // keep draining so no worker blocks
                }
                let t = Instant::now();
                let written = encoded.and_then(|e| {
                    busy += e.encode_s;
                    write_chunk(table, dir, &e)?;
                    if let Some(st) = streamer.as_mut() {
                        st.push(e.chunk, e.batch)?;
                    }
                    Ok(e.items)
                });
                match written {
                    Ok(n) => progress.advance(n),
                    Err(e) => {
                        first_error = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                }
                busy += t.elapsed().as_secs_f64();
            }
            let t = Instant::now();
            let streamed = match (first_error.is_none(), streamer) {
                (true, Some(st)) => st.finish(n_chunks),
                _ => Ok(None),
            };
            busy += t.elapsed().as_secs_f64();
            (first_error.map_or(streamed, Err), busy)
        });
        // Workers take chunks in plan order from a shared counter, so they finish nearly
        // in order and the writer's reorder buffer stays a few chunks long.
        let next = AtomicUsize::new(0);
        pool.broadcast(|_| {
            let tx = tx.clone();
            loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= todo.len() || cancel.load(Ordering::Relaxed) {
                    break;
                }
                let c = todo[i];
                let start = c * chunk_size;
                let items: Vec<_> = (start..start + items_in(c)).map(|i| job.compute(i)).collect();
                if tx.send(encode_chunk(job, &def, dir, &meta, c, items)).is_err() {
                    break;
                }
            }
        });
        drop(tx);
        let (result, busy) = writer.join().expect("writer thread does not panic");
        write_s = busy;
        result
    });
    progress.end();
    let streamed = write_result?;

    let now_done = done_chunks(&dir.join(PARTS_DIR), table, n_chunks)?.len() as u64;
    let complete = already_complete || now_done == n_chunks;
    let mut counts = Counts { failed: manifest.failed, found: manifest.found, rollovers: manifest.rollovers };
    if complete && !already_complete {
        let t = Instant::now();
        let (rows, c) = match streamed {
            Some(done) => {
                let parts = dir.join(PARTS_DIR);
                std::fs::remove_dir_all(&parts).map_err(|e| Error::io(&parts, e))?;
                done
            }
            None => compact(dir, table, n_chunks, def.schema(), &meta)?,
        };
        write_s += t.elapsed().as_secs_f64();
        debug_assert_eq!(rows, total);
        counts = c;
        manifest.status = "complete".into();
        manifest.completed = rows;
        manifest.files = std::iter::once(format!("{table}.parquet"))
            .chain(job.traces().then(|| format!("{TRACES_DIR}/chunk-*.parquet")))
            .collect();
    } else if !complete {
        manifest.completed = resumed + to_compute;
    }
    let wall_s = started.elapsed().as_secs_f64();
    manifest.failed = counts.failed;
    manifest.found = counts.found;
    manifest.rollovers = counts.rollovers;
    manifest.wall_time_s += wall_s;
    manifest.sessions.push(Session {
        started_unix_s: now_unix_s(),
        wall_time_s: wall_s,
        computed: to_compute,
        threads,
        shard: None,
    });
    manifest.write(dir)?;
    Ok(Report {
        out_dir: dir.to_path_buf(),
        total,
        resumed,
        computed: to_compute,
        failed: counts.failed,
        rollovers: counts.rollovers,
        found: counts.found,
        wall_s,
        write_s,
        complete,
        threads,
    })
}
