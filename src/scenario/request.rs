//! One run as a user asks for it ([`RunRequest`]: a vehicle by name or file, a
//! manoeuvre spec, a speed, parameter changes, settings) and its checked resolution; and
//! the description every output carries of a run ([`RunDescription`]).

use super::manoeuvre::{ManoeuvreSpec, Steering};
use super::{vehicles, Error, FieldError, ManoeuvreKind, Result};
use crate::integrate::Method;
use crate::model::params::{SetError, VehicleParams};
use crate::model::vehicle::Kinematics;
use crate::sim::{validate_speed, RunInput, SimConfig, SimError};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One run requested in user terms (CLI flags): resolved by [`RunRequest::resolve`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunRequest {
    /// The vehicle: a library name or a vehicle file (default: the paper's sedan).
    pub vehicle: Option<String>,
    /// Steering input.
    pub manoeuvre: ManoeuvreSpec,
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// Vehicle parameter overrides by path, applied in order to the defaults.
    pub overrides: Vec<(String, f64)>,
    /// Settings (method, duration, kinematics, trace rate).
    pub config: SimConfig,
}

impl RunRequest {
    /// Checks everything, reads the steering table if there is one, and builds the run.
    /// Every problem is reported at once, attributed to `origin` (e.g. `command line`).
    pub fn resolve(&self, origin: &str) -> Result<RunInput> {
        let mut errors = Vec::new();
        let mut vehicle = match &self.vehicle {
            None => VehicleParams::default(),
            Some(reference) => crate::scenario::vehicles::resolve(reference, Path::new("."))?.params,
        };
        for (path, value) in &self.overrides {
            match vehicle.set(path, *value) {
                Ok(()) => {}
                Err(SetError::Unknown(p)) => {
                    let message = vehicles::not_a_parameter(&p);
                    errors.push(FieldError::new(p, message))
                }
                Err(SetError::Range(e)) => {
                    let allowed = e.allowed.with_unit(crate::model::params::unit_of(&e.field));
                    errors.push(FieldError::range(e.field, e.value, allowed))
                }
            }
        }
        let table = match (&self.manoeuvre.kind, &self.manoeuvre.table) {
            (ManoeuvreKind::Table, Some(path)) => {
                Some(crate::scenario::input::read_steer_table(Path::new(path))?)
            }
            _ => None,
        };
        let delta03g = |v: &VehicleParams| crate::scenario::nhtsa::delta_03g(v).map(|d| d.handwheel_deg);
        let circle =
            |radius_m| crate::scenario::manoeuvre::circle_steer_deg(&vehicle, self.speed_kmh, radius_m);
        let steering = Steering {
            ratio: vehicle.steering_ratio,
            delta03g_deg: &|| delta03g(&vehicle),
            circle_deg: &circle,
        };
        let manoeuvre =
            self.manoeuvre.resolve(table.as_ref(), &steering, "").map_err(|e| errors.extend(e)).ok();
        let mut config = self.config;
        errors.extend(self.manoeuvre.check_speed_applicable(&[self.manoeuvre.speed_mode()], ""));
        match self.manoeuvre.speed_program(self.speed_kmh, "") {
            Ok(program) => config.speed = program,
            Err(e) => errors.extend(e),
        }
        let speed = validate_speed(self.speed_kmh).err();
        for problem in speed.into_iter().chain(crate::sim::settings::problems(&self.config)) {
            if let SimError::Setting { field, value, allowed } = problem {
                errors.push(FieldError::range(field, value, allowed));
            }
        }
        match manoeuvre {
            Some(manoeuvre) if errors.is_empty() => {
                Ok(RunInput { vehicle, manoeuvre, speed_kmh: self.speed_kmh, config })
            }
            _ => Err(Error::Fields { origin: origin.to_string(), fields: errors }),
        }
    }
}

/// The settings a run is described by in every output: what a row needs to describe
/// itself. Angles are road-wheel degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunDescription {
    /// Vehicle: library name or file.
    pub vehicle: String,
    /// Manoeuvre kind.
    pub manoeuvre: String,
    /// Peak road-wheel angle of the input (deg).
    pub amplitude_deg: f64,
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// CG to roll axis h (m).
    pub height_m: f64,
    /// Lateral kinematics.
    pub kinematics: Kinematics,
    /// Integration method.
    pub method: Method,
    /// Simulated duration (s).
    pub t_end_s: f64,
}

impl RunDescription {
    /// Describes `input`, whose vehicle goes by `vehicle`.
    pub fn of(input: &RunInput, vehicle: &str) -> Self {
        Self {
            vehicle: vehicle.to_string(),
            manoeuvre: input.manoeuvre.kind().to_string(),
            amplitude_deg: crate::model::units::tidy(input.manoeuvre.amplitude_rad().to_degrees()),
            speed_kmh: input.speed_kmh,
            height_m: input.vehicle.height_m,
            kinematics: input.config.kinematics,
            method: input.config.method,
            t_end_s: crate::sim::duration_s(input),
        }
    }
}
