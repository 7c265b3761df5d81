//! The sweep runner: items (runs, or threshold searches) computed in parallel with rayon,
//! chunk by chunk, streamed through a bounded channel to one writer thread that writes
//! each chunk as a part file (temporary name, then rename). A chunk is done exactly when
//! its part exists, so a sweep killed at any moment resumes by computing only the chunks
//! that have no part. When every chunk is done the parts are compacted, in plan order,
//! into the final Parquet table. Parts are Arrow IPC files: a Parquet file costs about
//! 2 ms of fixed overhead to write, an IPC file almost none, and parts are read once. Results do not depend on the thread count: every item is a pure
//! function of its index, and the final file is written in index order.

pub mod environment;
pub mod error;
pub mod lock;
pub mod memory;
pub mod merge;
pub mod parts;
pub mod session;
pub mod shard;

pub use merge::{merge, MergeReport};
pub use session::Lifecycle;
use session::{Executed, Selection, Session};

use crate::engine::shard::Shard;
use crate::output::manifest::{Manifest, MANIFEST};
use crate::output::parquet::AtomicParquet;
use crate::output::table::TableDef;
use crate::output::{META_SPEC_HASH, META_SWEEP, META_VERSION, VERSION};
use crate::sim::Trace;
use arrow_array::RecordBatch;
pub use error::{Error, Result};
use parts::{encode_ipc, part_name, shard_manifests, trace_name, Counts, SHARDS_DIR};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::time::Instant;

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
    /// Whether the traces have a `speed_kmh` column (some runs' speed is a state).
    fn traces_speed(&self) -> bool {
        false
    }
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
    /// Compute only this shard's chunks, leaving parts for `rollsweep merge`.
    pub shard: Option<Shard>,
    /// Set (by a signal handler, say) to stop: the chunks under way are finished and
    /// written, no new one is started, and the session ends resumable.
    pub stop: Option<std::sync::Arc<AtomicBool>>,
}

impl Options {
    /// Into `out_dir` on `threads` workers (0 = all cores): every chunk of the plan, one
    /// process, refusing another spec's results.
    pub fn new(out_dir: impl Into<PathBuf>, threads: usize) -> Self {
        Self {
            out_dir: out_dir.into(),
            threads,
            overwrite: false,
            chunk_size: None,
            max_chunks: None,
            shard: None,
            stop: None,
        }
    }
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
    /// Runs of this invocation (of the whole dataset once it is complete) that evaluated a
    /// tyre outside its property file's ranges.
    pub tyre_outside_runs: u64,
    /// Items whose status is `found` (threshold searches and calibrations).
    pub found: u64,
    /// Searches whose status is `below_range`.
    pub below_range: u64,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Time spent on output, summed over threads: encoding parts and traces (workers),
    /// writing them (writer) and compacting (s).
    pub write_s: f64,
    /// Whether the dataset is complete (false when stopped by `max_chunks`); for a shard,
    /// whether the shard's chunks are all done.
    pub complete: bool,
    /// Worker threads used.
    pub threads: usize,
    /// The shard this session ran, if any (its counts are of this session's chunks).
    pub shard: Option<Shard>,
    /// Whether the session was stopped through [`Options::stop`] before it finished.
    pub interrupted: bool,
    /// Things the user should know (a lock taken over, temporary files removed).
    pub notes: Vec<String>,
}

/// Items per part file when not given: about 256 parts, of 16 to 2 048 items each (16
/// when traces are on, as each run carries its time history). Depends on the plan only,
/// never on the thread count, so a resumed sweep cuts its chunks the same way.
pub fn default_chunk_size(total: u64, traces: bool) -> u64 {
    let cap = if traces { 16 } else { 2048 };
    total.div_ceil(256).clamp(16, cap)
}

/// Removes the files rollsweep writes (never anything else) from `dir`: its tables and
/// manifest, and in `parts/`, `traces/` and `shards/` the files named as rollsweep names
/// them; a sub-folder is removed only once it is empty, so a user's own file there stays.
fn clear(dir: &Path) -> Result<()> {
    for name in
        [MANIFEST, "runs.parquet", "thresholds.parquet", "calibrations.parquet", "sensitivity.parquet"]
    {
        let p = dir.join(name);
        if p.exists() {
            crate::output::fault::file_op();
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
        }
    }
    for sub in [PARTS_DIR, TRACES_DIR, SHARDS_DIR] {
        let p = dir.join(sub);
        let Ok(entries) = std::fs::read_dir(&p) else { continue };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().is_file() && is_ours(sub, &name) {
                crate::output::fault::file_op();
                std::fs::remove_file(e.path()).map_err(|err| Error::io(e.path(), err))?;
            }
        }
        // Left in place if it still holds something that is not rollsweep's.
        let _ = std::fs::remove_dir(&p);
    }
    Ok(())
}

/// Whether `name` in rollsweep's sub-folder `sub` is a file rollsweep writes there.
fn is_ours(sub: &str, name: &str) -> bool {
    let temporary = name.starts_with('.') && name.contains(".tmp-");
    temporary
        || match sub {
            PARTS_DIR => name.ends_with(parts::PART_EXT),
            TRACES_DIR => name.starts_with("chunk-") && name.ends_with(".parquet"),
            _ => name.starts_with("shard-") && name.ends_with(".json"),
        }
}

/// A refusal to write into `dir`, saying why.
fn refused<T>(dir: &Path, message: String) -> Result<T> {
    Err(Error::Refused { path: dir.to_path_buf(), message })
}

/// Checks that `dir` may receive this sweep's results; returns the previous manifest
/// when resuming the same sweep — the directory's own, or, where only shards have worked,
/// one of theirs (whose chunks are then part of the sweep).
fn prepare(
    dir: &Path,
    id: &Identity,
    table: &str,
    overwrite: bool,
    shard: Option<Shard>,
) -> Result<Option<Manifest>> {
    if !dir.exists() {
        // Shards of one sweep may start at once: creating an existing directory is fine.
        crate::output::fault::file_op();
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        if shard.is_none() {
            return Ok(None);
        }
    }
    let same_sweep = |m: &Manifest| m.spec_hash == id.spec_hash && m.table == table;
    match Manifest::read(dir)? {
        Some(m) if !overwrite && same_sweep(&m) => {
            check_version(dir, &m)?;
            Ok(Some(m))
        }
        Some(m) if !overwrite => Err(another_sweep(dir, "the results", &m, id)),
        Some(_) => {
            clear(dir)?;
            Ok(None)
        }
        None => match shard_manifests(dir)?.into_iter().next() {
            Some((_, m)) if !overwrite && same_sweep(&m) => {
                check_version(dir, &m)?;
                check_shard_count(dir, &m, shard)?;
                Ok(Some(m))
            }
            Some((_, m)) if !overwrite => Err(another_sweep(dir, "shards", &m, id)),
            Some(_) => {
                clear(dir)?;
                Ok(None)
            }
            None => prepare_unclaimed(dir, overwrite, shard),
        },
    }
}

/// Results of this sweep by another version of rollsweep are not resumed.
fn check_version(dir: &Path, m: &Manifest) -> Result<()> {
    if m.rollsweep_version != VERSION {
        return refused(
            dir,
            format!(
                "holds results of this sweep written by rollsweep {}, not {VERSION}; \
                 use --overwrite to recompute them",
                m.rollsweep_version
            ),
        );
    }
    Ok(())
}

/// A shard joins shards of this sweep only with the same shard count.
fn check_shard_count(dir: &Path, m: &Manifest, shard: Option<Shard>) -> Result<()> {
    match (shard, m.shards) {
        (Some(s), Some(n)) if s.count != n => refused(
            dir,
            format!(
                "holds {n} shards of this sweep, not {}: run the same shard count (--shard K/{n}), \
                 or finish the sweep unsharded",
                s.count
            ),
        ),
        _ => Ok(()),
    }
}

/// The refusal to write over `what` ("the results", "shards") of another sweep.
fn another_sweep(dir: &Path, what: &str, m: &Manifest, id: &Identity) -> Error {
    Error::Refused {
        path: dir.to_path_buf(),
        message: format!(
            "holds {what} of another sweep (`{}`, spec hash {}…), not of this spec (`{}`, spec hash {}…); \
             use --overwrite to replace them, or --out to choose another directory",
            m.name,
            &m.spec_hash[..12.min(m.spec_hash.len())],
            id.name,
            &id.spec_hash[..12]
        ),
    }
}

/// A directory with no manifest, its own or a shard's: refused if it holds anything
/// rollsweep did not write (unless `overwrite`), cleared otherwise.
fn prepare_unclaimed(dir: &Path, overwrite: bool, shard: Option<Shard>) -> Result<Option<Manifest>> {
    // Another shard may have just created the directories it writes into.
    let ours = [PARTS_DIR, TRACES_DIR, SHARDS_DIR];
    let foreign = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .filter(|e| !e.file_name().to_string_lossy().starts_with(lock::LOCK_FILE))
        .any(|e| shard.is_none() || !ours.iter().any(|o| e.file_name() == *o));
    if foreign && !overwrite {
        return refused(
            dir,
            "is not empty and holds no manifest.json, so it is not a rollsweep results directory; \
             choose another --out, or pass --overwrite to write into it anyway"
                .into(),
        );
    }
    if shard.is_none() || overwrite {
        clear(dir)?;
    }
    Ok(None)
}

fn metadata(id: &Identity, table: &str) -> Vec<(String, String)> {
    vec![
        (META_VERSION.into(), VERSION.into()),
        (META_SPEC_HASH.into(), id.spec_hash.clone()),
        (META_SWEEP.into(), id.name.clone()),
        ("rollsweep.table".into(), table.into()),
    ]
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
            Err(e) => (None, Some(e.into())),
        };
        Self { writer, pending: BTreeMap::new(), next: 0, rows: 0, counts: Counts::default(), error }
    }

    fn push(&mut self, chunk: u64, batch: RecordBatch) -> Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.pending.insert(chunk, batch);
        while let Some(b) = self.pending.remove(&self.next) {
            self.counts.add(&b);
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
        let speed = job.traces_speed();
        let batch = crate::output::trace::batch(&traced, true, speed, &path)?;
        let props = crate::output::parquet::trace_properties(meta);
        Some(
            crate::output::parquet::encode(crate::output::trace::schema(true, speed), &[batch], props)
                .map_err(|e| Error::parquet(&path, e))?,
        )
    } else {
        None
    };
    let path = dir.join(PARTS_DIR).join(part_name(job.table_name(), chunk, None));
    let rows: Vec<J::Row> = items.into_iter().map(|c| c.row).collect();
    let arrow = |e| Error::arrow(&path, e);
    let batch = def.batch(&rows).map_err(arrow)?;
    let part = encode_ipc(&batch).map_err(arrow)?;
    Ok(Encoded { chunk, items: n, batch, part, trace, encode_s: started.elapsed().as_secs_f64() })
}

/// Writes one chunk: its traces (if any), then its part, whose appearance marks it done.
fn write_chunk(table: &str, dir: &Path, shard: Option<Shard>, e: &Encoded) -> Result<()> {
    if let Some(bytes) = &e.trace {
        crate::output::parquet::write_atomic(&dir.join(TRACES_DIR).join(trace_name(e.chunk)), bytes)?;
    }
    crate::output::parquet::write_atomic(
        &dir.join(PARTS_DIR).join(part_name(table, e.chunk, shard)),
        &e.part,
    )?;
    Ok(())
}

/// Creates `dir` if need be and takes the session's lock on it (refusing if another
/// writer holds it), then removes the temporary files that killed sessions left.
fn lock_directory(dir: &Path, shard: Option<Shard>) -> Result<(lock::DirLock, Vec<String>)> {
    if dir.exists() && !dir.is_dir() {
        return refused(dir, "is a file, not a directory: --out names the results directory".into());
    }
    crate::output::fault::file_op();
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let held = lock::DirLock::acquire(dir, shard)?;
    let mut notes = held.notes.clone();
    let removed = lock::remove_stale_temporaries(dir, held.alone);
    if removed > 0 {
        notes.push(format!(
            "{}: removed {removed} temporary file{} left by an interrupted session",
            dir.display(),
            if removed == 1 { "" } else { "s" }
        ));
    }
    Ok((held, notes))
}

/// Runs `job` into `opts.out_dir`, resuming what a previous invocation left. With
/// `opts.shard`, computes only that shard's chunks and leaves them as parts for
/// [`merge()`]; without, finishes the whole sweep, including chunks shards left.
pub fn run<J: Job>(job: &J, opts: &Options, progress: &dyn Progress) -> Result<Report> {
    let mut session = Session::open(job, opts)?;
    if let (Lifecycle::Complete, Some(_)) = (session.lifecycle, session.shard) {
        return Ok(session.merged_already());
    }
    let selection = session.select(opts.max_chunks, job.traces())?;
    let executed = execute(job, &session, &selection, opts, progress)?;
    match session.shard {
        Some(s) => session.finish_shard(s, &selection, executed),
        None => session.finish(job, &selection, executed),
    }
}

/// Step 3: computes the selected chunks on `session.threads` rayon workers, taking them in
/// plan order from a shared counter, and writes each (one writer thread) as it arrives;
/// streams them into the final table too when the session computes the whole dataset.
fn execute<J: Job>(
    job: &J,
    session: &Session<'_>,
    selection: &Selection,
    opts: &Options,
    progress: &dyn Progress,
) -> Result<Executed> {
    let (dir, threads) = (session.dir, session.threads);
    let meta = metadata(job.identity(), session.table);
    let def = job.table();
    progress.begin(selection.to_compute, selection.resumed);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| Error::Threads {
        path: dir.to_path_buf(),
        threads,
        cause: e.to_string(),
    })?;
    let cancel = AtomicBool::new(false);
    let (tx, rx) = sync_channel::<Result<Encoded>>(2 * threads);
    let streamer = session.streams(selection).then(|| Streamer::new(dir, session.table, def.schema(), &meta));
    let (result, write_s, counts) = std::thread::scope(|s| {
        let writer = s.spawn(|| write_all(rx, session, streamer, &cancel, progress));
        let next = AtomicUsize::new(0);
        let work = Work { job, def: &def, session, selection, meta: &meta, stop: opts.stop.as_deref(), next };
        pool.broadcast(|_| work.compute_chunks(tx.clone(), &cancel));
        drop(tx);
        writer.join().expect("writer thread does not panic")
    });
    progress.end();
    Ok(Executed {
        streamed: result?,
        write_s,
        counts,
        interrupted: opts.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)),
    })
}

/// What the workers share: the job, the chunks to compute and when to stop.
struct Work<'a, J: Job> {
    job: &'a J,
    def: &'a TableDef<J::Row>,
    session: &'a Session<'a>,
    selection: &'a Selection,
    meta: &'a [(String, String)],
    stop: Option<&'a AtomicBool>,
    /// The position in `selection.todo` of the next chunk to take.
    next: AtomicUsize,
}

impl<J: Job> Work<'_, J> {
    /// One worker's loop: it takes chunks in plan order from a shared counter (so
    /// workers finish nearly in order and the writer's reorder buffer stays a few chunks
    /// long), computes and encodes each, and sends it to the writer, until none is left,
    /// the writer failed (`cancel`) or an interrupt asks to stop. A chunk's items are a
    /// rayon parallel iterator: while every worker has a chunk of its own they run in
    /// turn on it, and a worker that finds no chunk left takes items of the others'
    /// (work stealing), so the last chunks do not leave cores idle. A threshold sweep of
    /// 36 searches is three chunks; each chunk on one worker kept one of two cores idle
    /// for the last one.
    fn compute_chunks(&self, tx: SyncSender<Result<Encoded>>, cancel: &AtomicBool) {
        let (session, todo) = (self.session, &self.selection.todo);
        loop {
            let i = self.next.fetch_add(1, Ordering::Relaxed);
            let stopped = self.stop.is_some_and(|s| s.load(Ordering::Relaxed));
            if i >= todo.len() || cancel.load(Ordering::Relaxed) || stopped {
                break;
            }
            let c = todo[i];
            let start = c * session.chunk_size;
            let items: Vec<_> =
                (start..start + session.items_in(c)).into_par_iter().map(|i| self.job.compute(i)).collect();
            if tx.send(encode_chunk(self.job, self.def, session.dir, self.meta, c, items)).is_err() {
                break;
            }
        }
    }
}

/// The writer thread: writes each encoded chunk (traces, then its part) and streams it
/// into the final table when `streamer` is given. After the first error it sets `cancel`
/// and only drains the channel, so that no worker blocks. Returns the streamed table's
/// row count and counts (if it was completed), the time spent writing (s) and the counts
/// of what was written.
fn write_all(
    rx: Receiver<Result<Encoded>>,
    session: &Session<'_>,
    mut streamer: Option<Streamer>,
    cancel: &AtomicBool,
    progress: &dyn Progress,
) -> (Result<Option<(u64, Counts)>>, f64, Counts) {
    let (mut first_error, mut busy, mut counted) = (None, 0.0, Counts::default());
    for encoded in rx {
        if first_error.is_some() {
            continue;
        }
        let t = Instant::now();
        let written = encoded.and_then(|e| {
            busy += e.encode_s;
            write_chunk(session.table, session.dir, session.shard, &e)?;
            counted.add(&e.batch);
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
        (true, Some(st)) => st.finish(session.n_chunks),
        _ => Ok(None),
    };
    busy += t.elapsed().as_secs_f64();
    (first_error.map_or(streamed, Err), busy, counted)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::table::{Cell, Column, Kind};
    use std::collections::HashSet;
    use std::sync::Mutex;

    /// Items that take a while and note which worker computed them.
    struct Slow {
        identity: Identity,
        total: u64,
        workers: Mutex<HashSet<Option<usize>>>,
    }

    impl Job for Slow {
        type Row = u64;
        fn table_name(&self) -> &'static str {
            "runs"
        }
        fn total(&self) -> u64 {
            self.total
        }
        fn table(&self) -> TableDef<u64> {
            TableDef::new(vec![Column::new(
                "item",
                "",
                Kind::U64,
                false,
                Box::new(|r: &u64| Cell::U64(Some(*r))),
            )])
        }
        fn compute(&self, index: u64) -> Computed<u64> {
            std::thread::sleep(std::time::Duration::from_millis(5));
            self.workers.lock().unwrap().insert(rayon::current_thread_index());
            Computed { row: index, trace: None }
        }
        fn traces(&self) -> bool {
            false
        }
        fn identity(&self) -> &Identity {
            &self.identity
        }
    }

    #[test]
    fn idle_workers_share_the_last_chunk() {
        let identity = Identity {
            name: "slow".into(),
            description: None,
            spec_file: "slow.toml".into(),
            spec_text: String::new(),
            spec_hash: "0".repeat(64),
            resolved: serde_json::Value::Null,
        };
        let job = Slow { identity, total: 16, workers: Mutex::new(HashSet::new()) };
        let dir = tempfile::tempdir().unwrap();
        let opts = Options { chunk_size: Some(16), ..Options::new(dir.path(), 2) };
        let report = run(&job, &opts, &Quiet).unwrap();
        assert!(report.complete);
        let (_, batches, _) = crate::output::parquet::read_file(&dir.path().join("runs.parquet")).unwrap();
        let items: Vec<u64> = batches
            .iter()
            .flat_map(|b| {
                b.column(0).as_any().downcast_ref::<arrow_array::UInt64Array>().unwrap().values().to_vec()
            })
            .collect();
        assert_eq!(items, (0..16).collect::<Vec<_>>(), "rows in plan order");
        let workers = job.workers.lock().unwrap();
        assert_eq!(workers.len(), 2, "one chunk, 80 ms of work, computed on {workers:?}");
    }
}
