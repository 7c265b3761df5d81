//! Errors of the plot layer: a chart that cannot be drawn as asked, and the output
//! layer's errors of reading a results directory, which convert into these.

use crate::output;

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

crate::output::error::output_error_builders!(Error);
