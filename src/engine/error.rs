//! Errors of the engine layer: a results directory it will not write into, shards it
//! cannot merge, and the output layer's file errors, which convert into these.

use crate::output;
use std::path::PathBuf;

/// Errors of running a job into a results directory, and of merging shards.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The directory may not receive these results (another process holds it, it holds
    /// another sweep, the chunk size differs from the one it was started with, ...).
    #[error("{}: {message}", path.display())]
    Refused {
        /// The results directory.
        path: PathBuf,
        /// Why, and what to do.
        message: String,
    },
    /// The shards of a sweep cannot be merged.
    #[error("{}: {message}", path.display())]
    Merge {
        /// The results directory.
        path: PathBuf,
        /// What is missing or inconsistent, and what to do.
        message: String,
    },
    /// The worker threads could not be started.
    #[error("{}: cannot start {threads} threads: {cause}", path.display())]
    Threads {
        /// The results directory.
        path: PathBuf,
        /// The thread count asked for.
        threads: usize,
        /// Rayon's reason.
        cause: String,
    },
    /// Reading or writing a file failed.
    #[error(transparent)]
    Output(#[from] output::Error),
}

/// Result with the engine layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

crate::output::error::output_error_builders!(Error);
