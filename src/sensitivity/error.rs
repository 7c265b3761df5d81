//! Errors of the sensitivity layer: indices that cannot be computed from a dataset (with
//! why), and the output layer's errors of reading and writing it.

use crate::output;
use std::path::PathBuf;

/// Errors of computing sensitivity indices.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The dataset does not allow the indices (not sampled, incomplete, failed runs, ...).
    #[error("{}: sensitivity: {message}", dir.display())]
    Refused {
        /// The results directory.
        dir: PathBuf,
        /// What is wrong and what to do.
        message: String,
    },
    /// Reading the dataset or writing `sensitivity.parquet` failed.
    #[error(transparent)]
    Output(#[from] output::Error),
}

/// Result with the sensitivity layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
