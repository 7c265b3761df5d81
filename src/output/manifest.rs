//! `manifest.json`: what a results directory holds — the spec as given and as resolved,
//! its hash, the rollsweep version, counts and wall time. It is written when a sweep
//! starts (so a killed sweep can be recognised and resumed) and when it ends.

use crate::output::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the manifest inside a results directory.
pub const MANIFEST: &str = "manifest.json";

/// One invocation that worked on the directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Session {
    /// Start, seconds since the Unix epoch.
    pub started_unix_s: u64,
    /// Wall time of this invocation (s).
    pub wall_time_s: f64,
    /// Items computed by it.
    pub computed: u64,
    /// Worker threads.
    pub threads: usize,
    /// The shard it ran, `K/N`, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
}

/// The manifest of a results directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Version of rollsweep that wrote the results.
    pub rollsweep_version: String,
    /// What the directory's main table is: `runs` or `thresholds`.
    pub table: String,
    /// Sweep name.
    pub name: String,
    /// Free text from the spec.
    pub description: Option<String>,
    /// Path of the spec file as given.
    pub spec_file: String,
    /// The spec file's text.
    pub spec_text: String,
    /// SHA-256 of the resolved spec.
    pub spec_hash: String,
    /// The resolved spec.
    pub resolved: serde_json::Value,
    /// Items (runs or threshold searches) in the plan.
    pub total: u64,
    /// Items per part file.
    pub chunk_size: u64,
    /// Number of chunks.
    pub chunks: u64,
    /// How many shards work on the directory (in a shard's manifest; absent once merged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shards: Option<u64>,
    /// `running` or `complete`.
    pub status: String,
    /// Items done so far.
    pub completed: u64,
    /// Items that failed.
    pub failed: u64,
    /// Searches or calibrations that found their value.
    #[serde(default)]
    pub found: u64,
    /// Runs that rolled over.
    pub rollovers: u64,
    /// Total wall time over sessions (s).
    pub wall_time_s: f64,
    /// Every invocation.
    pub sessions: Vec<Session>,
    /// Files of the dataset, relative to the directory.
    pub files: Vec<String>,
}

impl Manifest {
    /// Reads the manifest of `dir`, if it has one.
    pub fn read(dir: &Path) -> Result<Option<Manifest>> {
        Self::read_path(&dir.join(MANIFEST))
    }

    /// Reads a manifest file (a directory's, or a shard's), if it exists.
    pub fn read_path(path: &Path) -> Result<Option<Manifest>> {
        let path = path.to_path_buf();
        match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text)
                .map(Some)
                .map_err(|e| Error::Dataset { path, message: format!("unreadable manifest: {e}") }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(Error::io(path, e)),
        }
    }

    /// Writes the manifest into `dir` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        self.write_path(&dir.join(MANIFEST))
    }

    /// Writes the manifest to `path` atomically (temporary name, then rename).
    pub fn write_path(&self, path: &Path) -> Result<()> {
        let tmp = super::parquet::temporary(path);
        let text = serde_json::to_string_pretty(self).expect("manifest serialises");
        super::fault::file_op();
        std::fs::write(&tmp, text + "\n").map_err(|e| super::parquet::discarded(&tmp, Error::io(&tmp, e)))?;
        super::fault::file_op();
        std::fs::rename(&tmp, path).map_err(|e| super::parquet::discarded(&tmp, Error::io(path, e)))
    }
}
