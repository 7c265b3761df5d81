//! Errors of the scenario layer: reading a user's input files (vehicle files, steering
//! tables) and resolving a run. Every problem is listed, each naming its key.

use std::fmt;
use std::path::{Path, PathBuf};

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

/// A problem at a key of a TOML input file (a vehicle file, a sweep spec), located.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecProblem {
    /// The key (e.g. `grid[1].axis[0].step`), empty for the file as a whole.
    pub key: String,
    /// 1-based line and column, where known.
    pub line_col: Option<(usize, usize)>,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// Errors of reading and resolving a user's inputs.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading an input file failed.
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (in the message, not a separate `source()`, so that a report of the
        /// error chain says it once).
        cause: std::io::Error,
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
    /// A tyre property file (`.tir`) is unusable; every problem is listed with its key
    /// and line.
    #[error("{}", format_located(path, problems))]
    TyreFile {
        /// The `.tir` file.
        path: PathBuf,
        /// The problems.
        problems: Vec<SpecProblem>,
    },
    /// A file given as a tyre property file is not one at all (a TOML file, a CSV, a
    /// binary).
    #[error("{} is not a tyre property file: {why}", path.display())]
    NotATyreFile {
        /// The file.
        path: PathBuf,
        /// Why it is not one.
        why: String,
    },
    /// A vehicle file is invalid; every problem is listed with its key and position.
    #[error("{}", format_located(path, problems))]
    VehicleFile {
        /// The vehicle file.
        path: PathBuf,
        /// The problems.
        problems: Vec<SpecProblem>,
    },
}

/// Why a vehicle's δ_0.3g could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Delta03gError {
    /// A vehicle parameter is out of range (every problem, joined by `; `).
    #[error("{}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Vehicle(Vec<crate::model::params::ParamError>),
    /// The test speed is out of range, or the vehicle cannot be integrated stably.
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    /// The handwheel rate is out of range.
    #[error("rate_deg_s = {0}: allowed is a number in (0, 1000] deg/s")]
    Rate(f64),
    /// The ramp ended (the car tipped over, or the state blew up) before reaching the level.
    #[error(transparent)]
    Integrate(#[from] crate::integrate::IntegrateError),
    /// The ramp reached its cap without reaching the level.
    #[error("the lateral acceleration never reached {level_g} g below {cap_deg} deg of handwheel")]
    NeverReached {
        /// The level (g).
        level_g: f64,
        /// The ramp's handwheel cap (deg).
        cap_deg: f64,
    },
    /// The context of a resolution cannot compute δ_0.3g.
    #[error("δ_0.3g is not available here")]
    Unavailable,
}

/// Result with the scenario layer's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }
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

/// "FILE: N problems", then one line per problem: `FILE:LINE:COL: `key`: message`.
pub fn format_located(path: &Path, problems: &[SpecProblem]) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn located_problems_read_top_to_bottom_with_positions() {
        let problems = vec![
            SpecProblem { key: String::new(), line_col: None, message: "whole file".into() },
            SpecProblem { key: "height_m".into(), line_col: Some((3, 1)), message: "too high".into() },
        ];
        let s = format_located(Path::new("car.toml"), &problems);
        assert_eq!(s, "car.toml: 2 problems\n  car.toml: whole file\n  car.toml:3:1: `height_m`: too high");
    }

    #[test]
    fn fields_count_their_problems() {
        let e = Error::Fields { origin: "command line".into(), fields: vec![FieldError::new("--x", "bad")] };
        assert_eq!(e.to_string(), "command line: 1 invalid value\n  `--x`: bad");
    }
}
