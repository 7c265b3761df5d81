//! `rollsweep merge DIR`: puts the shards of a sweep together. It checks that every
//! planned item is there exactly once — one part per chunk, each holding exactly its
//! chunk's indices — names the shards and runs that are missing if not, and otherwise
//! compacts the parts, in plan order, into the same final table and manifest a
//! single-machine run writes.

use super::parts::{self, part_files, shard_manifests, Counts, SHARDS_DIR};
use super::{PARTS_DIR, TRACES_DIR};
use crate::engine::shard::Shard;
use crate::engine::{Error, Result};
use crate::output::manifest::{Manifest, Session};
use crate::output::{META_SPEC_HASH, META_SWEEP, META_VERSION, VERSION};
use arrow_array::cast::AsArray;
use arrow_array::types::UInt64Type;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeReport {
    /// The directory.
    pub dir: PathBuf,
    /// The main table (`runs`, `thresholds`, `calibrations`).
    pub table: String,
    /// Items in the plan.
    pub total: u64,
    /// Shards merged (0 when the directory was merged already).
    pub shards: u64,
    /// Failed items.
    pub failed: u64,
    /// Rollovers.
    pub rollovers: u64,
    /// Items whose status is `found`.
    pub found: u64,
    /// Searches whose status is `below_range`.
    pub below_range: u64,
    /// Whether the directory was merged already (nothing was done).
    pub already_merged: bool,
}

fn fail(dir: &Path, message: String) -> Error {
    Error::Merge { path: dir.to_path_buf(), message }
}

/// `a–b` ranges of consecutive numbers: [1, 2, 3, 7] → "1–3, 7".
fn ranges(v: &[u64]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(if i == j { v[i].to_string() } else { format!("{}–{}", v[i], v[j]) });
        i = j + 1;
    }
    out.join(", ")
}

/// How the plan is cut: items, chunk size and chunks, as the shards' manifests say.
#[derive(Debug, Clone, Copy)]
struct Cut {
    total: u64,
    chunk_size: u64,
    chunks: u64,
}

impl Cut {
    fn items_in(&self, c: u64) -> u64 {
        self.chunk_size.min(self.total - c * self.chunk_size)
    }

    fn items(&self, c: u64) -> std::ops::Range<u64> {
        c * self.chunk_size..c * self.chunk_size + self.items_in(c)
    }
}

/// The shards' manifests, each with its path.
type ShardManifests = Vec<(PathBuf, Manifest)>;

/// Merges the shards in `dir`: checks that every planned item is there exactly once, then
/// compacts the parts into the final table and writes the merged manifest.
pub fn merge(dir: &Path) -> Result<MergeReport> {
    if !dir.is_dir() {
        return Err(fail(dir, "is not a directory".into()));
    }
    // No shard may still be writing: merging takes the directory alone.
    let _lock = super::lock::DirLock::exclusive(dir)?;
    super::lock::remove_stale_temporaries(dir, true);
    let main = Manifest::read(dir)?;
    let shards = shard_manifests(dir)?;
    let Some((_, base)) = shards.first() else {
        return nothing_to_merge(dir, main);
    };
    let n = check_shards_belong_together(dir, main.as_ref(), &shards)?;
    let cut = Cut { total: base.total, chunk_size: base.chunk_size, chunks: base.chunks };
    let parts = part_files(&dir.join(PARTS_DIR), &base.table, cut.chunks)?;
    check_no_chunk_twice(dir, &parts)?;
    check_no_chunk_missing(dir, &shards, n, cut, &parts)?;
    let schema = check_each_part_holds_its_items(dir, cut, &parts)?;
    check_traces(dir, cut.chunks)?;
    let counts = write_merged(dir, base, &shards, &parts, schema)?;
    Ok(MergeReport {
        dir: dir.to_path_buf(),
        table: base.table.clone(),
        total: cut.total,
        shards: n,
        failed: counts.failed,
        rollovers: counts.rollovers,
        found: counts.found,
        below_range: counts.below_range,
        already_merged: false,
    })
}

/// A directory without shard manifests: merged already, or not a sharded sweep.
fn nothing_to_merge(dir: &Path, main: Option<Manifest>) -> Result<MergeReport> {
    match main {
        Some(m) if m.status == "complete" => Ok(MergeReport {
            dir: dir.to_path_buf(),
            table: m.table.clone(),
            total: m.total,
            shards: 0,
            failed: m.failed,
            rollovers: m.rollovers,
            found: m.found,
            below_range: m.below_range,
            already_merged: true,
        }),
        Some(_) => Err(fail(
            dir,
            "holds an unfinished unsharded sweep, not shards: resume it with `rollsweep sweep SPEC --out DIR`".into(),
        )),
        None => Err(fail(dir, format!("holds no shards to merge (no {SHARDS_DIR}/shard-*.json)"))),
    }
}

/// Checks that every shard manifest is of one sweep, cut one way, by this version;
/// returns the shard count.
fn check_shards_belong_together(dir: &Path, main: Option<&Manifest>, shards: &ShardManifests) -> Result<u64> {
    let base = &shards[0].1;
    if let Some(m) = main {
        if m.spec_hash != base.spec_hash {
            return Err(fail(
                dir,
                format!("mixes a merged sweep (`{}`) with shards of another (`{}`)", m.name, base.name),
            ));
        }
    }
    let n = base
        .shards
        .ok_or_else(|| fail(dir, "a shard manifest does not say how many shards there are".into()))?;
    for (path, m) in shards {
        let same = m.spec_hash == base.spec_hash
            && m.table == base.table
            && m.chunk_size == base.chunk_size
            && m.total == base.total
            && m.shards == base.shards;
        if !same {
            return Err(fail(
                dir,
                format!(
                    "{} does not belong with the other shards (spec hash {}…, {} shards, chunk size {}, \
                     against {}…, {n}, {}): shards of different sweeps or shard counts were mixed",
                    path.display(),
                    &m.spec_hash[..12.min(m.spec_hash.len())],
                    m.shards.unwrap_or(0),
                    m.chunk_size,
                    &base.spec_hash[..12.min(base.spec_hash.len())],
                    base.chunk_size
                ),
            ));
        }
        if m.rollsweep_version != VERSION {
            return Err(fail(
                dir,
                format!("{} was written by rollsweep {}, not {VERSION}", path.display(), m.rollsweep_version),
            ));
        }
    }
    Ok(n)
}

/// Checks that no chunk has a part from two shards.
fn check_no_chunk_twice(dir: &Path, parts: &BTreeMap<u64, Vec<PathBuf>>) -> Result<()> {
    let doubled: Vec<String> = parts
        .iter()
        .filter(|(_, f)| f.len() > 1)
        .map(|(c, f)| {
            let names: Vec<String> =
                f.iter().filter_map(|p| p.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
            format!("chunk {c} ({})", names.join(", "))
        })
        .collect();
    if doubled.is_empty() {
        Ok(())
    } else {
        Err(fail(dir, format!("holds some chunks twice: {}", doubled.join("; "))))
    }
}

/// Checks that every chunk has a part; otherwise names, by the shard that owns them, the
/// missing chunks and items and how far each of those shards got.
fn check_no_chunk_missing(
    dir: &Path,
    shards: &ShardManifests,
    n: u64,
    cut: Cut,
    parts: &BTreeMap<u64, Vec<PathBuf>>,
) -> Result<()> {
    let missing: Vec<u64> = (0..cut.chunks).filter(|c| !parts.contains_key(c)).collect();
    if missing.is_empty() {
        return Ok(());
    }
    let mut lines = Vec::new();
    for k in 0..n {
        let s = Shard { index: k, count: n };
        let chunks: Vec<u64> = missing.iter().copied().filter(|c| s.owns(*c)).collect();
        if chunks.is_empty() {
            continue;
        }
        let runs: Vec<u64> = chunks.iter().flat_map(|&c| cut.items(c)).collect();
        let name = parts::shard_manifest_name(s);
        let state = match shards.iter().find(|(p, _)| p.file_name().is_some_and(|f| f == name.as_str())) {
            None => "never started".to_string(),
            Some((_, m)) => format!("stopped with {} of its items done", m.completed),
        };
        lines.push(format!(
            "shard {s} ({state}): {} chunk{} missing ({}), items {}",
            chunks.len(),
            if chunks.len() == 1 { "" } else { "s" },
            ranges(&chunks),
            ranges(&runs)
        ));
    }
    Err(fail(
        dir,
        format!(
            "is incomplete: {} of {n} shards have not finished ({} of {} items missing)\n  {}\n  \
             rerun each with `rollsweep sweep SPEC --out DIR --shard K/{n}` (it resumes), then merge again",
            lines.len(),
            missing.iter().map(|&c| cut.items_in(c)).sum::<u64>(),
            cut.total,
            lines.join("\n  ")
        ),
    ))
}

/// Checks that every part holds exactly its chunk's items, in order, so that each planned
/// item is there once; returns the parts' schema.
fn check_each_part_holds_its_items(
    dir: &Path,
    cut: Cut,
    parts: &BTreeMap<u64, Vec<PathBuf>>,
) -> Result<arrow_schema::SchemaRef> {
    let mut schema = None;
    for (&c, files) in parts {
        let batches = parts::read_part(&files[0])?;
        let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
        if rows as u64 != cut.items_in(c) {
            return Err(fail(
                dir,
                format!("{} holds {rows} rows, not {}", files[0].display(), cut.items_in(c)),
            ));
        }
        let indices: Vec<u64> = batches
            .iter()
            .filter_map(|b| {
                b.column_by_name("index")
                    .and_then(|a| a.as_primitive_opt::<UInt64Type>().map(|a| a.values().to_vec()))
            })
            .flatten()
            .collect();
        let items = cut.items(c);
        if !indices.is_empty() && indices != items.clone().collect::<Vec<_>>() {
            return Err(fail(
                dir,
                format!("{} does not hold items {}–{}", files[0].display(), items.start, items.end - 1),
            ));
        }
        if schema.is_none() {
            schema = batches.first().map(|b| b.schema());
        }
    }
    schema.ok_or_else(|| fail(dir, "has no parts".into()))
}

/// Checks that a sweep with traces has the traces of every chunk.
fn check_traces(dir: &Path, chunks: u64) -> Result<()> {
    let traces_dir = dir.join(TRACES_DIR);
    if traces_dir.is_dir()
        && std::fs::read_dir(&traces_dir).map_err(|e| Error::io(&traces_dir, e))?.next().is_some()
    {
        let gaps = parts::missing_traces(dir, chunks);
        if !gaps.is_empty() {
            return Err(fail(dir, format!("lacks the traces of chunks {}", ranges(&gaps))));
        }
    }
    Ok(())
}

/// Compacts the parts into the final table, writes the merged manifest (every shard's
/// sessions in time order) and removes the shard manifests; returns the table's counts.
fn write_merged(
    dir: &Path,
    base: &Manifest,
    shards: &ShardManifests,
    parts: &BTreeMap<u64, Vec<PathBuf>>,
    schema: arrow_schema::SchemaRef,
) -> Result<Counts> {
    let table = &base.table;
    let meta = vec![
        (META_VERSION.into(), VERSION.into()),
        (META_SPEC_HASH.into(), base.spec_hash.clone()),
        (META_SWEEP.into(), base.name.clone()),
        ("rollsweep.table".into(), table.clone()),
    ];
    let (rows, counts): (u64, Counts) = parts::compact(dir, table, parts, schema, &meta)?;
    let mut sessions: Vec<Session> = shards.iter().flat_map(|(_, m)| m.sessions.iter().cloned()).collect();
    sessions.sort_by_key(|s| s.started_unix_s);
    let has_traces = dir.join(TRACES_DIR).is_dir();
    let merged = Manifest {
        shards: None,
        status: "complete".into(),
        completed: rows,
        failed: counts.failed,
        found: counts.found,
        below_range: counts.below_range,
        rollovers: counts.rollovers,
        wall_time_s: sessions.iter().map(|s| s.wall_time_s).sum(),
        sessions,
        files: std::iter::once(format!("{table}.parquet"))
            .chain(has_traces.then(|| format!("{TRACES_DIR}/chunk-*.parquet")))
            .collect(),
        ..base.clone()
    };
    merged.write(dir)?;
    let p = dir.join(SHARDS_DIR);
    crate::output::fault::file_op();
    std::fs::remove_dir_all(&p).map_err(|e| Error::io(&p, e))?;
    Ok(counts)
}

#[cfg(test)]
mod tests {
    #[test]
    fn chunks_cut_the_plan_with_a_short_last_one() {
        let cut = super::Cut { total: 10, chunk_size: 4, chunks: 3 };
        assert_eq!((cut.items(0), cut.items(2), cut.items_in(2)), (0..4, 8..10, 2));
    }

    #[test]
    fn ranges_are_compact() {
        assert_eq!(super::ranges(&[1, 2, 3, 7, 9, 10]), "1–3, 7, 9–10");
        assert_eq!(super::ranges(&[]), "");
    }
}
