//! The library's error type: every variant names what it was working on (file, key, run)
//! so the binary can print one clear line.

use crate::sim::SimError;
use std::fmt;
use std::path::PathBuf;

/// A problem with one input field, named by its key.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{key}`: {message}")]
pub struct FieldError {
    /// The key, as written by the user (`amplitude_deg`, `manoeuvre.frequency_hz`).
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl FieldError {
    /// A field error for `key`.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), message: message.into() }
    }

    /// "`value` is out of range: allowed is …".
    pub fn range(key: impl Into<String>, value: f64, allowed: impl fmt::Display) -> Self {
        Self::new(key, format!("{value} is out of range: allowed is {allowed}"))
    }
}

/// A problem in a spec file, located.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecProblem {
    /// The key (e.g. `grid[1].axis[0].step`), empty for the file as a whole.
    pub key: String,
    /// 1-based line and column, where known.
    pub line_col: Option<(usize, usize)>,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// Errors of the library's I/O and input handling.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: std::io::Error,
    },
    /// Parquet encoding or decoding failed.
    #[error("{}: {cause}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: parquet::errors::ParquetError,
    },
    /// Building an Arrow record batch failed (a bug if it happens).
    #[error("{}: {cause}", path.display())]
    Arrow {
        /// The file being written.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: arrow_schema::ArrowError,
    },
    /// A steering table CSV is unusable.
    #[error("{}: {message}", path.display())]
    Table {
        /// The CSV file.
        path: PathBuf,
        /// What is wrong (with the row where known).
        message: String,
    },
    /// Input values are out of range; every problem is listed.
    #[error("{}", format_fields(origin, fields))]
    Fields {
        /// Where they came from (a file, or `command line`).
        origin: String,
        /// The problems.
        fields: Vec<FieldError>,
    },
    /// A sweep spec is invalid; every problem is listed with its key and position.
    #[error("{}", format_spec(path, problems))]
    Spec {
        /// The spec file.
        path: PathBuf,
        /// The problems.
        problems: Vec<SpecProblem>,
    },
    /// A run could not be done.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A chart cannot be drawn as asked (unknown column, nothing selected, ...).
    #[error("plot: {0}")]
    Plot(String),
    /// A results directory or file is not what was expected.
    #[error("{}: {message}", path.display())]
    Dataset {
        /// The directory or file.
        path: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
}

fn format_fields(origin: &str, fields: &[FieldError]) -> String {
    let mut s =
        format!("{origin}: {} invalid value{}", fields.len(), if fields.len() == 1 { "" } else { "s" });
    for f in fields {
        s.push_str("\n  ");
        s.push_str(&f.to_string());
    }
    s
}

fn format_spec(path: &std::path::Path, problems: &[SpecProblem]) -> String {
    let n = problems.len();
    let mut s = format!("{}: {n} problem{}", path.display(), if n == 1 { "" } else { "s" });
    for p in problems {
        s.push_str("\n  ");
        s.push_str(&path.display().to_string());
        if let Some((line, col)) = p.line_col {
            s.push_str(&format!(":{line}:{col}"));
        }
        s.push_str(": ");
        if !p.key.is_empty() {
            s.push_str(&format!("`{}`: ", p.key));
        }
        s.push_str(&p.message);
    }
    s
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }

    /// A Parquet error on `path`.
    pub fn parquet(path: impl Into<PathBuf>, source: parquet::errors::ParquetError) -> Self {
        Error::Parquet { path: path.into(), cause: source }
    }
}
