//! Errors of the analysis layer: a study of one vehicle (steady handling, the NHTSA-style
//! rollover test, an ISO 3888 lane change) that cannot be done. The messages say which
//! input is wrong and what is allowed.

use crate::model::params::ParamError;
use crate::scenario::{Delta03gError, FieldError};
use crate::sim::SimError;

/// Why a study of one vehicle could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A vehicle parameter is out of range (every problem, joined by `; `).
    #[error("{}", join(.0))]
    Vehicle(Vec<ParamError>),
    /// A run of the study could not be done.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// A run at one speed of the study could not be done.
    #[error("at {speed_kmh} km/h: {cause}")]
    SimAt {
        /// The run's speed (km/h).
        speed_kmh: f64,
        /// Why (in the message, so not a `source` that a chain would print twice).
        cause: SimError,
    },
    /// The speed is below the steady-state range of the handling diagram.
    #[error(
        "speed_kmh = {speed_kmh}: allowed is a number in [{min_kmh}, 500] km/h for steady-state \
         handling (slower, the turns near the tyres' limit need more steer than a steering lock gives: \
         34° road wheel for the paper's sedan at 20 km/h)"
    )]
    TooSlowForHandling {
        /// The speed asked for (km/h).
        speed_kmh: f64,
        /// The lowest allowed (km/h).
        min_kmh: f64,
    },
    /// The vehicle has no steady turn at this lateral acceleration and speed.
    #[error("no steady turn at {ay_g} g and {speed_kmh} km/h")]
    NoSteadyTurn {
        /// The lateral acceleration (g).
        ay_g: f64,
        /// The speed (km/h).
        speed_kmh: f64,
    },
    /// The vehicle's δ_0.3g, which the study's amplitude needs, could not be read.
    #[error("δ_0.3g of {vehicle}: {cause}")]
    Delta03g {
        /// The vehicle as referenced.
        vehicle: String,
        /// Why (in the message, so not a `source` that a chain would print twice).
        cause: Delta03gError,
    },
    /// The study's manoeuvre cannot be built (every problem, joined by `; `).
    #[error("{}", join(.0))]
    Manoeuvre(Vec<FieldError>),
    /// The manoeuvre is not one the study can use.
    #[error("{0}")]
    WrongManoeuvre(&'static str),
    /// The study's search failed at one of its runs.
    #[error("{0}")]
    Search(String),
}

fn join(errors: &[impl ToString]) -> String {
    errors.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; ")
}
