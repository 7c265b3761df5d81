//! `rollsweep report`: one self-contained HTML page of a results directory — what was
//! run (the spec as written, the vehicles and their static measures), what it found (the
//! charts that fit the dataset, inline as SVG, each with a sentence on how to read it; the
//! thresholds, calibrations, sensitivity indices and the rows nearest to rollover) and
//! what state the dataset is in (complete, interrupted, a shard's part, merged).
//!
//! The page asks for nothing from the network and runs no script: its content security
//! policy forbids both, so it reads the same offline and from a mail attachment.

mod charts;
mod html;
mod sections;

use crate::output::manifest::Manifest;
use crate::plot::data::{self, Frame};
use std::path::{Path, PathBuf};

/// Why a page could not be made.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The directory holds no rollsweep dataset.
    #[error("{}: {reason}", .dir.display())]
    NotADataset {
        /// The directory.
        dir: PathBuf,
        /// Why, in one sentence.
        reason: String,
    },
    /// Reading the dataset or drawing a chart failed.
    #[error(transparent)]
    Plot(#[from] crate::plot::Error),
    /// Writing the page failed.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What happened.
        source: std::io::Error,
    },
}

/// Result with the report's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// The page written.
#[derive(Debug, Clone, PartialEq)]
pub struct Page {
    /// Where it is.
    pub path: PathBuf,
    /// Its size (bytes).
    pub bytes: usize,
    /// Charts on it.
    pub charts: usize,
    /// What the dataset is, in words (`complete`, `interrupted: 40 of 120 runs`, …).
    pub state: String,
}

/// A dataset as the page shows it.
pub(crate) struct Dataset {
    pub dir: PathBuf,
    pub manifest: Manifest,
    /// The main table (`runs`, `thresholds` or `calibrations`), if it has been written.
    pub table: Option<Frame>,
    /// `sensitivity.parquet`, if there is one.
    pub sensitivity: Option<Frame>,
    /// Whether the runs have traces.
    pub traces: bool,
    /// The shards that have finished their part, where the directory holds shards' parts.
    pub shards_done: usize,
}

impl Dataset {
    fn open(dir: &Path) -> Result<Dataset> {
        let not = |reason: &str| Error::NotADataset { dir: dir.to_path_buf(), reason: reason.to_string() };
        if !dir.is_dir() {
            return Err(not("is not a directory"));
        }
        let unreadable = |e: &dyn std::fmt::Display| not(&format!("its manifest cannot be read ({e})"));
        let shards = crate::engine::parts::shard_manifests(dir).map_err(|e| unreadable(&e))?;
        let shards_done = shards.iter().filter(|(_, m)| m.status == "complete").count();
        let manifest = match Manifest::read(dir).map_err(|e| unreadable(&e))? {
            Some(m) => m,
            None => shards
                .into_iter()
                .next()
                .map(|(_, m)| m)
                .ok_or_else(|| not("is not a rollsweep results directory: it has no manifest.json"))?,
        };
        let file = |name: &str| Some(dir.join(name)).filter(|p| p.is_file());
        let table = file(&format!("{}.parquet", manifest.table)).map(|p| data::read(&p, None)).transpose()?;
        let sensitivity = file(crate::sensitivity::SENSITIVITY).map(|p| data::read(&p, None)).transpose()?;
        let traces = dir.join("traces").is_dir();
        Ok(Dataset { dir: dir.to_path_buf(), manifest, table, sensitivity, traces, shards_done })
    }

    /// What the dataset is, in words.
    fn state(&self) -> String {
        let m = &self.manifest;
        let unit = if m.table == "runs" { "runs" } else { "searches" };
        let shards = m.sessions.iter().filter(|s| s.shard.is_some()).count();
        match (m.status.as_str(), m.shards, &self.table) {
            (_, Some(n), _) => format!(
                "a shard's part of a sweep split {n} ways ({} of {n} done): run `rollsweep merge` on the \
                 directory when every shard is done",
                self.shards_done
            ),
            ("complete", None, Some(_)) => {
                let merged =
                    if shards > 0 { format!(", merged from {shards} shard sessions") } else { String::new() };
                let failed = if m.failed > 0 {
                    format!("; {} of {} {unit} failed", m.failed, m.total)
                } else {
                    String::new()
                };
                format!("complete{merged}{failed}")
            }
            _ => format!(
                "interrupted: {} of {} {unit} done; run the sweep again to finish it",
                m.completed, m.total
            ),
        }
    }
}

/// Writes the page of the results directory `dir` to `out` (default `dir/report.html`).
pub fn write(dir: &Path, out: Option<&Path>) -> Result<Page> {
    let d = Dataset::open(dir)?;
    let state = d.state();
    let charts = charts::draw(&d)?;
    let body = sections::body(&d, &state, &charts);
    let text = html::page(&format!("rollsweep report: {}", d.manifest.name), &body);
    let path = out.map_or_else(|| dir.join("report.html"), Path::to_path_buf);
    crate::output::parquet::write_atomic(&path, text.as_bytes())
        .map_err(|e| Error::Io { path: path.clone(), source: std::io::Error::other(e.to_string()) })?;
    Ok(Page { path, bytes: text.len(), charts: charts.len(), state })
}
