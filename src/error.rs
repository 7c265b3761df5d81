//! The library's top-level error: each layer's error converts into it (`#[from]`), so a
//! caller of several layers (the command line, a user of the crate) handles one type.
//! Every message names what it was working on (file, key, run), for one clear line.
//!
//! The layers' own errors, from the bottom up: [`crate::sim::SimError`] (one run),
//! [`crate::scenario::Error`] (a user's inputs), [`crate::sweep::Error`] (a spec),
//! [`crate::output::Error`] (results files), [`crate::engine::Error`] (running and
//! merging), [`crate::sensitivity::Error`] (indices of a dataset), [`crate::plot::Error`] (charts).

use crate::{engine, output, plot, scenario, sensitivity, sim, sweep};

/// Any error of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A run could not be done.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// An input (a vehicle file, a steering table, a value) is invalid.
    #[error(transparent)]
    Input(#[from] scenario::Error),
    /// A sweep spec is invalid.
    #[error(transparent)]
    Spec(#[from] sweep::Error),
    /// Reading or writing results failed.
    #[error(transparent)]
    Output(#[from] output::Error),
    /// A job could not run into its directory, or shards could not be merged.
    #[error(transparent)]
    Engine(#[from] engine::Error),
    /// A chart could not be drawn.
    #[error(transparent)]
    Plot(#[from] plot::Error),
    /// Sensitivity indices could not be computed.
    #[error(transparent)]
    Sensitivity(#[from] sensitivity::Error),
    /// A results directory's page could not be made.
    #[error(transparent)]
    Report(#[from] crate::report::Error),
}

/// Result with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

crate::output::error::output_error_builders!(Error);

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A lower layer's error reaches the top with its message unchanged, through every
    /// layer it crosses.
    #[test]
    fn messages_survive_the_conversions() {
        let io = || std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let from_output: Error = engine::Error::from(output::Error::io("a/runs.parquet", io())).into();
        assert_eq!(from_output.to_string(), "a/runs.parquet: gone");
        assert!(matches!(from_output, Error::Engine(engine::Error::Output(output::Error::Io { .. }))));

        let from_input: Error = sweep::Error::from(scenario::Error::io("car.toml", io())).into();
        assert_eq!(from_input.to_string(), "car.toml: gone");
        assert!(matches!(from_input, Error::Spec(sweep::Error::Input(scenario::Error::Io { .. }))));

        let chart: Error = plot::Error::Chart("no run matches".into()).into();
        assert_eq!(chart.to_string(), "plot: no run matches");
        assert_eq!(Error::dataset(Path::new("r"), "is empty").to_string(), "r: is empty");
    }
}
