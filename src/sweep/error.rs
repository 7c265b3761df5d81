//! Errors of the sweep layer: a spec file that cannot be read into a plan. The files a
//! spec names (vehicle files, steering tables) fail with the scenario layer's errors,
//! which convert into these.

use crate::scenario::error::{format_located, SpecProblem};
use std::path::PathBuf;

/// Errors of reading and validating a sweep spec.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A sweep spec is invalid; every problem is listed with its key and position.
    #[error("{}", format_located(path, problems))]
    Spec {
        /// The spec file.
        path: PathBuf,
        /// The problems.
        problems: Vec<SpecProblem>,
    },
    /// What was given is not a spec file (a directory, say).
    #[error("{}: {message}", path.display())]
    NotASpec {
        /// What was given.
        path: PathBuf,
        /// What is wrong and what to give instead.
        message: String,
    },
    /// An input the spec names, or a value the command line gives, is invalid.
    #[error(transparent)]
    Input(#[from] crate::scenario::Error),
}

/// Why one run of a plan has no summary. Its text is the row's `error` column.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A swept value of the wrong type for its parameter (validation prevents it).
    #[error("value {value} does not fit parameter {param}")]
    Misfit {
        /// The value, as displayed.
        value: String,
        /// The parameter, as displayed.
        param: String,
    },
    /// The run's manoeuvre cannot be built for its vehicle (every problem, joined by `; `).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Manoeuvre(Vec<crate::scenario::FieldError>),
    /// The simulation could not be done.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// The simulation panicked (a bug): the run is reported, the sweep goes on.
    #[error("internal error: the simulation panicked (please report this run)")]
    Panicked,
}

/// Result with the sweep layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Input(crate::scenario::Error::io(path, source))
    }
}
