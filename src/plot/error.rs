//! Errors of the plot layer: a chart that cannot be drawn as asked, and the output
//! layer's errors of reading a results directory, which convert into these.

use crate::output;
use std::path::PathBuf;

/// Errors of drawing charts.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A chart cannot be drawn as asked (unknown column, nothing selected, ...).
    #[error("plot: {0}")]
    Chart(String),
    /// Reading the results or writing the image failed.
    #[error(transparent)]
    Output(#[from] output::Error),
}

/// Result with the plot layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        output::Error::io(path, source).into()
    }

    /// A Parquet error on `path`.
    pub fn parquet(path: impl Into<PathBuf>, source: parquet::errors::ParquetError) -> Self {
        output::Error::parquet(path, source).into()
    }

    /// An Arrow error on `path`.
    pub fn arrow(path: impl Into<PathBuf>, source: arrow_schema::ArrowError) -> Self {
        output::Error::arrow(path, source).into()
    }

    /// `path` is not a results directory as expected: `message` says why.
    pub fn dataset(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        output::Error::dataset(path, message).into()
    }
}
