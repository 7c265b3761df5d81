//! One session of work on a results directory, as a sequence of named steps: open the
//! dataset (lock it, check it, find where it stands), select the chunks to compute,
//! execute them (in the engine's `execute`), and finish: compact the parts when the dataset is
//! complete, and record the session in the manifest.

use super::lock::DirLock;
use super::parts::{self, part_files, shard_manifest_name, shard_manifests, Counts, SHARDS_DIR};
use super::shard::Shard;
use super::{
    default_chunk_size, lock_directory, prepare, Identity, Job, Options, Report, PARTS_DIR, TRACES_DIR,
};
use crate::engine::{Error, Result};
use crate::output::manifest::{Manifest, Session as SessionRecord};
use crate::output::VERSION;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// Where a dataset stands when a session opens it (with or without a shard).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lifecycle {
    /// No chunk of this sweep is in the directory yet.
    New,
    /// Some chunks are done (by an interrupted session, or by shards): the rest is computed.
    Resuming,
    /// The final table holds every item: nothing is left to compute.
    Complete,
}

/// The chunks a session computes.
pub(super) struct Selection {
    /// Chunks to compute, in plan order.
    pub todo: Vec<u64>,
    /// Items already done (of this shard, for a shard).
    pub resumed: u64,
    /// Items to compute now.
    pub to_compute: u64,
}

/// What executing the selection gave.
pub(super) struct Executed {
    /// Rows and counts of the final table, when the chunks were streamed into it.
    pub streamed: Option<(u64, Counts)>,
    /// Time spent on output (s).
    pub write_s: f64,
    /// Counts of this session's chunks.
    pub counts: Counts,
    /// Whether [`Options::stop`] ended it early.
    pub interrupted: bool,
}

/// An open session on a results directory; holds its lock until dropped.
pub(super) struct Session<'a> {
    pub dir: &'a Path,
    pub table: &'static str,
    pub shard: Option<Shard>,
    pub total: u64,
    pub chunk_size: u64,
    pub n_chunks: u64,
    pub threads: usize,
    pub lifecycle: Lifecycle,
    /// Chunks whose part exists.
    pub done: BTreeMap<u64, Vec<PathBuf>>,
    manifest: Manifest,
    shard_path: Option<PathBuf>,
    notes: Vec<String>,
    started: Instant,
    _lock: DirLock,
}

fn now_unix_s() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// The chunk size of a session: the previous session's (a different `--chunk-size` is
/// refused), or the one asked for, or the plan's default.
fn chunk_size(
    dir: &Path,
    previous: &Option<Manifest>,
    asked: Option<u64>,
    total: u64,
    traces: bool,
) -> Result<u64> {
    match (previous, asked) {
        (Some(m), Some(c)) if c != m.chunk_size => Err(Error::Refused {
            path: dir.to_path_buf(),
            message: format!(
                "was started with chunk size {}, not {c}; resume without --chunk-size",
                m.chunk_size
            ),
        }),
        (Some(m), _) => Ok(m.chunk_size),
        (None, Some(c)) if c > 0 => Ok(c),
        // Shards cut the plan as one process would, so that the merged files are the
        // same; a shard may then get no chunk of a small sweep.
        _ => Ok(default_chunk_size(total, traces)),
    }
}

/// A new manifest for this sweep.
fn new_manifest(id: &Identity, table: &str, total: u64, chunk_size: u64, shard: Option<Shard>) -> Manifest {
    Manifest {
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
        chunks: total.div_ceil(chunk_size),
        shards: shard.map(|s| s.count),
        status: "running".into(),
        completed: 0,
        failed: 0,
        found: 0,
        below_range: 0,
        rollovers: 0,
        wall_time_s: 0.0,
        sessions: Vec::new(),
        files: Vec::new(),
    }
}

impl<'a> Session<'a> {
    /// Step 1: locks the directory, checks it may receive this sweep, and finds where the
    /// dataset stands.
    pub fn open<J: Job>(job: &J, opts: &'a Options) -> Result<Session<'a>> {
        let started = Instant::now();
        let dir = opts.out_dir.as_path();
        let (table, id, shard, total) = (job.table_name(), job.identity(), opts.shard, job.total());
        let (lock, notes) = lock_directory(dir, shard)?;
        let previous = prepare(dir, id, table, opts.overwrite, shard)?;
        let chunk_size = chunk_size(dir, &previous, opts.chunk_size, total, job.traces())?;
        let n_chunks = total.div_ceil(chunk_size);
        let threads = if opts.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            opts.threads
        };
        let shard_path = shard.map(|s| dir.join(SHARDS_DIR).join(shard_manifest_name(s)));
        // A shard's manifest starts from its own previous one; a shard's first session from
        // whatever the directory had (another shard's), with its own counts.
        let own_previous = match &shard_path {
            Some(p) => Manifest::read_path(p)?,
            None => previous
                .clone()
                .filter(|m| m.shards.is_none() || Manifest::read(dir).ok().flatten().is_some()),
        };
        let manifest = own_previous.unwrap_or_else(|| new_manifest(id, table, total, chunk_size, shard));
        let complete = Self::is_complete(dir, table, total, &previous)?;
        let done =
            if complete { BTreeMap::new() } else { part_files(&dir.join(PARTS_DIR), table, n_chunks)? };
        let lifecycle = match (complete, done.is_empty()) {
            (true, _) => Lifecycle::Complete,
            (false, true) => Lifecycle::New,
            (false, false) => Lifecycle::Resuming,
        };
        Ok(Session {
            dir,
            table,
            shard,
            total,
            chunk_size,
            n_chunks,
            threads,
            lifecycle,
            done,
            manifest,
            shard_path,
            notes,
            started,
            _lock: lock,
        })
    }

    /// Whether the final table holds every item, also when a kill came after the
    /// compaction but before the manifest said so.
    fn is_complete(dir: &Path, table: &str, total: u64, previous: &Option<Manifest>) -> Result<bool> {
        let final_path = dir.join(format!("{table}.parquet"));
        let main_complete = previous.as_ref().is_some_and(|m| m.shards.is_none() || m.status == "complete")
            && final_path.exists()
            && (previous.as_ref().is_some_and(|m| m.status == "complete")
                || parts::rows_in(&final_path)? == total);
        Ok(main_complete && Manifest::read(dir)?.is_some())
    }

    /// Items in chunk `c`.
    pub fn items_in(&self, c: u64) -> u64 {
        self.chunk_size.min(self.total - c * self.chunk_size)
    }

    fn ours(&self, c: u64) -> bool {
        self.shard.is_none_or(|s| s.owns(c))
    }

    /// Step 2: the chunks to compute (at most `max_chunks`), with the manifest marked
    /// running and the directories the chunks go to in place.
    pub fn select(&mut self, max_chunks: Option<u64>, traces: bool) -> Result<Selection> {
        let complete = self.lifecycle == Lifecycle::Complete;
        if complete && self.dir.join(PARTS_DIR).exists() {
            let p = self.dir.join(PARTS_DIR);
            crate::output::fault::file_op();
            std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
        }
        let mut todo: Vec<u64> = if complete {
            Vec::new()
        } else {
            (0..self.n_chunks).filter(|&c| self.ours(c) && !self.done.contains_key(&c)).collect()
        };
        if let Some(m) = max_chunks {
            todo.truncate(m as usize);
        }
        let resumed = if complete {
            self.total
        } else {
            self.done.keys().filter(|&&c| self.ours(c)).map(|&c| self.items_in(c)).sum()
        };
        self.manifest.status = if complete { "complete".into() } else { "running".into() };
        self.write_manifest()?;
        for sub in [PARTS_DIR, TRACES_DIR] {
            if (sub == PARTS_DIR && !complete) || (sub == TRACES_DIR && traces) {
                let p = self.dir.join(sub);
                crate::output::fault::file_op();
                std::fs::create_dir_all(&p).map_err(|e| Error::io(&p, e))?;
            }
        }
        let to_compute = todo.iter().map(|&c| self.items_in(c)).sum();
        Ok(Selection { todo, resumed, to_compute })
    }

    /// Whether this session writes every chunk into the final table as it goes: a new,
    /// unsharded dataset computed whole (nearly in order), which then needs no compaction.
    pub fn streams(&self, selection: &Selection) -> bool {
        self.shard.is_none()
            && self.lifecycle == Lifecycle::New
            && selection.todo.len() as u64 == self.n_chunks
    }

    fn write_manifest(&self) -> Result<()> {
        match &self.shard_path {
            Some(p) => {
                let sdir = self.dir.join(SHARDS_DIR);
                crate::output::fault::file_op();
                std::fs::create_dir_all(&sdir).map_err(|e| Error::io(&sdir, e))?;
                self.manifest.write_path(p)?;
            }
            None => self.manifest.write(self.dir)?,
        }
        Ok(())
    }

    fn record(&self, computed: u64) -> SessionRecord {
        SessionRecord {
            started_unix_s: now_unix_s(),
            wall_time_s: self.started.elapsed().as_secs_f64(),
            computed,
            threads: self.threads,
            shard: self.shard.map(|s| s.to_string()),
            host: Some(crate::output::parquet::host()),
        }
    }

    fn report(
        &self,
        selection: &Selection,
        counts: Counts,
        write_s: f64,
        complete: bool,
        interrupted: bool,
    ) -> Report {
        Report {
            out_dir: self.dir.to_path_buf(),
            total: self.total,
            resumed: selection.resumed,
            computed: selection.to_compute,
            failed: counts.failed,
            rollovers: counts.rollovers,
            tyre_outside_runs: counts.tyre_outside_runs,
            found: counts.found,
            below_range: counts.below_range,
            wall_s: self.started.elapsed().as_secs_f64(),
            write_s,
            complete,
            threads: self.threads,
            shard: self.shard,
            interrupted: interrupted && !complete,
            notes: self.notes.clone(),
        }
    }

    /// A shard's session on a dataset merged already: nothing of it is left to do, and
    /// nothing is written.
    pub fn merged_already(&self) -> Report {
        let selection = Selection { todo: Vec::new(), resumed: self.total, to_compute: 0 };
        self.report(&selection, Counts::default(), 0.0, true, false)
    }

    /// Step 4, for a shard: records its own chunks; `merge` puts the shards together.
    pub fn finish_shard(mut self, s: Shard, selection: &Selection, executed: Executed) -> Result<Report> {
        let now_done = part_files(&self.dir.join(PARTS_DIR), self.table, self.n_chunks)?;
        let owned_done = now_done.keys().filter(|c| s.owns(**c)).count() as u64;
        let owned = (0..self.n_chunks).filter(|c| s.owns(*c)).count() as u64;
        let complete = owned_done == owned;
        let record = self.record(selection.to_compute);
        let m = &mut self.manifest;
        m.status = if complete { "complete".into() } else { "running".into() };
        m.completed = now_done
            .keys()
            .filter(|c| s.owns(**c))
            .map(|&c| self.chunk_size.min(self.total - c * self.chunk_size))
            .sum();
        m.failed += executed.counts.failed;
        m.found += executed.counts.found;
        m.below_range += executed.counts.below_range;
        m.rollovers += executed.counts.rollovers;
        m.wall_time_s += record.wall_time_s;
        m.sessions.push(record);
        self.write_manifest()?;
        Ok(self.report(selection, executed.counts, executed.write_s, complete, executed.interrupted))
    }

    /// Step 4, without a shard: when every chunk is done, compacts the parts (unless they
    /// were streamed) into the final table and takes in the history of the shards that
    /// worked here; records the session either way.
    pub fn finish<J: Job>(mut self, job: &J, selection: &Selection, executed: Executed) -> Result<Report> {
        let was_complete = self.lifecycle == Lifecycle::Complete;
        let now_done = if was_complete {
            BTreeMap::new()
        } else {
            part_files(&self.dir.join(PARTS_DIR), self.table, self.n_chunks)?
        };
        let complete = was_complete || now_done.len() as u64 == self.n_chunks;
        let m = &self.manifest;
        let mut counts = Counts {
            failed: m.failed,
            found: m.found,
            below_range: m.below_range,
            rollovers: m.rollovers,
            tyre_outside_runs: 0,
        };
        let mut write_s = executed.write_s;
        if complete && !was_complete {
            let t = Instant::now();
            let (rows, c) = self.compact(job, &now_done, executed.streamed)?;
            write_s += t.elapsed().as_secs_f64();
            counts = c;
            self.take_in_shard_history()?;
            let m = &mut self.manifest;
            m.shards = None;
            m.status = "complete".into();
            m.completed = rows;
            m.files = std::iter::once(format!("{}.parquet", self.table))
                .chain(job.traces().then(|| format!("{TRACES_DIR}/chunk-*.parquet")))
                .collect();
        } else if !complete {
            self.manifest.completed = now_done.keys().map(|&c| self.items_in(c)).sum();
        }
        let record = self.record(selection.to_compute);
        let m = &mut self.manifest;
        m.failed = counts.failed;
        m.found = counts.found;
        m.below_range = counts.below_range;
        m.rollovers = counts.rollovers;
        m.wall_time_s += record.wall_time_s;
        m.sessions.push(record);
        self.manifest.write(self.dir)?;
        Ok(self.report(selection, counts, write_s, complete, executed.interrupted))
    }

    /// The final table: the streamed one (its parts are then removed), or the parts
    /// compacted in plan order.
    fn compact<J: Job>(
        &self,
        job: &J,
        now_done: &BTreeMap<u64, Vec<PathBuf>>,
        streamed: Option<(u64, Counts)>,
    ) -> Result<(u64, Counts)> {
        let (rows, counts) = match streamed {
            Some(done) => {
                let parts = self.dir.join(PARTS_DIR);
                crate::output::fault::file_op();
                std::fs::remove_dir_all(&parts).map_err(|e| Error::io(&parts, e))?;
                done
            }
            None => {
                let meta = super::metadata(job.identity(), self.table);
                parts::compact(self.dir, self.table, now_done, job.table().schema(), &meta)?
            }
        };
        debug_assert_eq!(rows, self.total);
        Ok((rows, counts))
    }

    /// Shards that worked here before are part of this dataset's history.
    fn take_in_shard_history(&mut self) -> Result<()> {
        let mut history: Vec<SessionRecord> =
            shard_manifests(self.dir)?.into_iter().flat_map(|(_, m)| m.sessions).collect();
        history.sort_by_key(|s| s.started_unix_s);
        if !history.is_empty() {
            self.manifest.wall_time_s += history.iter().map(|s| s.wall_time_s).sum::<f64>();
            self.manifest.sessions.splice(0..0, history);
            let p = self.dir.join(SHARDS_DIR);
            crate::output::fault::file_op();
            std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
        }
        Ok(())
    }
}
