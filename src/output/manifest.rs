//! `manifest.json`: what a results directory holds — the spec as given and as resolved,
//! its hash, the rollsweep version, counts and wall time. It is written when a sweep
//! starts (so a killed sweep can be recognised and resumed) and when it ends.

use crate::output::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the manifest inside a results directory.
pub const MANIFEST: &str = "manifest.json";

/// The fields of [`Manifest`] as the reference states them: key, JSON type, meaning. A
/// test holds the list to the fields the manifest serialises.
pub const MANIFEST_FIELDS: &[(&str, &str, &str)] = &[
    ("rollsweep_version", "string", "Version of rollsweep that wrote the results."),
    ("table", "string", "The directory's main table: `runs`, `thresholds` or `calibrations`."),
    ("name", "string", "The sweep's name."),
    ("description", "string or null", "The spec's free text."),
    ("spec_file", "string", "Path of the spec file as given."),
    ("spec_text", "string", "The spec file's text, as written."),
    ("spec_hash", "string", "SHA-256 (hex) of the resolved spec: equal hashes are the same sweep."),
    ("resolved", "object", "The resolved spec: the base run in full and every axis's values."),
    ("total", "integer", "Items (runs, searches or calibrations) in the plan."),
    ("chunk_size", "integer", "Items per part file."),
    ("chunks", "integer", "Number of chunks."),
    (
        "shards",
        "integer",
        "How many shards work on the directory (a shard's manifest only; absent once merged).",
    ),
    ("status", "string", "`running` or `complete`."),
    ("completed", "integer", "Items done so far."),
    ("failed", "integer", "Items that failed."),
    ("found", "integer", "Searches or calibrations that found their value."),
    (
        "below_range",
        "integer",
        "Searches met already at their range's start, so that only a bound is known (not among `found`).",
    ),
    ("rollovers", "integer", "Runs that rolled over."),
    ("wall_time_s", "number", "Total wall time over every session (s)."),
    ("sessions", "array", "Every invocation that worked on the directory (below)."),
    ("files", "array of strings", "Files of the dataset, relative to the directory."),
];

/// The fields of [`Session`], as [`MANIFEST_FIELDS`] states the manifest's.
pub const SESSION_FIELDS: &[(&str, &str, &str)] = &[
    ("started_unix_s", "integer", "Start, seconds since the Unix epoch."),
    ("wall_time_s", "number", "Wall time of this invocation (s)."),
    ("computed", "integer", "Items it computed."),
    ("threads", "integer", "Worker threads."),
    ("shard", "string", "The shard it ran, `K/N` (absent when not sharded)."),
    ("host", "string", "The machine's host name (absent in datasets written before it was recorded)."),
];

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
    /// The machine's host name (`None` in datasets written before it was recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub host: Option<String>,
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
    /// Searches met already at their range's start (not among `found`).
    #[serde(default)]
    pub below_range: u64,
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
        super::parquet::write_temporary(&tmp, (text + "\n").as_bytes())
            .map_err(|e| super::parquet::discarded(&tmp, Error::io(&tmp, e)))?;
        super::fault::file_op();
        std::fs::rename(&tmp, path).map_err(|e| super::parquet::discarded(&tmp, Error::io(path, e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(v: &serde_json::Value) -> Vec<String> {
        v.as_object().unwrap().keys().cloned().collect()
    }

    fn listed(fields: &[(&str, &str, &str)]) -> Vec<String> {
        let mut names: Vec<String> = fields.iter().map(|(k, ..)| k.to_string()).collect();
        names.sort();
        names
    }

    #[test]
    fn the_reference_lists_exactly_the_fields_a_manifest_has() {
        let session = Session {
            started_unix_s: 1,
            wall_time_s: 1.0,
            computed: 1,
            threads: 1,
            shard: Some("1/2".into()),
            host: Some("h".into()),
        };
        let m = Manifest {
            rollsweep_version: "v".into(),
            table: "runs".into(),
            name: "n".into(),
            description: None,
            spec_file: "f".into(),
            spec_text: "t".into(),
            spec_hash: "h".into(),
            resolved: serde_json::json!({}),
            total: 1,
            chunk_size: 1,
            chunks: 1,
            shards: Some(2),
            status: "complete".into(),
            completed: 1,
            failed: 0,
            found: 0,
            below_range: 0,
            rollovers: 0,
            wall_time_s: 1.0,
            sessions: vec![session.clone()],
            files: vec![],
        };
        let mut got = keys(&serde_json::to_value(&m).unwrap());
        got.sort();
        assert_eq!(got, listed(MANIFEST_FIELDS));
        let mut got = keys(&serde_json::to_value(&session).unwrap());
        got.sort();
        assert_eq!(got, listed(SESSION_FIELDS));
    }
}
