//! A run described in a user's terms — manoeuvre kind by name, angles in degrees, speed in
//! km/h — and its checked resolution into model inputs. The CLI and sweep specs share it.

use crate::error::{Error, Result};
use crate::integrate::Method;
use crate::model::manoeuvre::{Manoeuvre, SteerTable};
use crate::model::params::{SetError, VehicleParams};
use crate::model::vehicle::Kinematics;
use crate::sim::{validate_config, validate_speed, RunInput, SimConfig, SimError};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Road-wheel amplitude (deg) of the paper's case 1 that gives its 4.84° peak roll at
/// 60 km/h, h = 0.55 m, body kinematics (reproduce: README, "Calibration").
pub const CASE1_AMPLITUDE_DEG: f64 = 5.049840;
/// Road-wheel amplitude (deg) of case 2 for its 5.47° peak roll at 60 km/h.
pub const CASE2_AMPLITUDE_DEG: f64 = 8.263338;
/// Road-wheel amplitude (deg) of case 3 for its 5.84° peak roll at 60 km/h.
pub const CASE3_AMPLITUDE_DEG: f64 = 6.662363;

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

/// Manoeuvre kinds by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum ManoeuvreKind {
    /// The paper's case 1 (J-turn, 1 s ramp).
    Case1,
    /// The paper's case 2 (J-turn, 0.5 s ramp).
    Case2,
    /// The paper's case 3 (one 0.5 Hz sine period).
    Case3,
    /// A ramp (J-turn) with its own start and duration.
    Ramp,
    /// A sine with its own frequency, start and number of cycles.
    Sine,
    /// A table of time/angle samples from a CSV file.
    Table,
}

impl ManoeuvreKind {
    /// Every kind, in a fixed order.
    pub const ALL: [ManoeuvreKind; 6] = [
        ManoeuvreKind::Case1,
        ManoeuvreKind::Case2,
        ManoeuvreKind::Case3,
        ManoeuvreKind::Ramp,
        ManoeuvreKind::Sine,
        ManoeuvreKind::Table,
    ];

    /// The kind's name in specs, flags and columns.
    pub fn name(self) -> &'static str {
        match self {
            ManoeuvreKind::Case1 => "case1",
            ManoeuvreKind::Case2 => "case2",
            ManoeuvreKind::Case3 => "case3",
            ManoeuvreKind::Ramp => "ramp",
            ManoeuvreKind::Sine => "sine",
            ManoeuvreKind::Table => "table",
        }
    }

    /// Parses a kind name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The names of all kinds, for messages.
    pub fn names() -> String {
        Self::ALL.map(|k| k.name()).join(", ")
    }

    /// The optional parameters this kind reads (besides `amplitude_deg`).
    pub fn parameters(self) -> &'static [&'static str] {
        match self {
            ManoeuvreKind::Case1 | ManoeuvreKind::Case2 | ManoeuvreKind::Case3 => &[],
            ManoeuvreKind::Ramp => &["start_s", "duration_s"],
            ManoeuvreKind::Sine => &["start_s", "frequency_hz", "cycles"],
            ManoeuvreKind::Table => &["table"],
        }
    }

    /// The amplitude used when none is given, if the kind has one.
    pub fn default_amplitude_deg(self) -> Option<f64> {
        match self {
            ManoeuvreKind::Case1 => Some(CASE1_AMPLITUDE_DEG),
            ManoeuvreKind::Case2 => Some(CASE2_AMPLITUDE_DEG),
            ManoeuvreKind::Case3 => Some(CASE3_AMPLITUDE_DEG),
            _ => None,
        }
    }
}

impl fmt::Display for ManoeuvreKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A steering input as a user writes it. Angles are road-wheel degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ManoeuvreSpec {
    /// The kind.
    pub kind: ManoeuvreKind,
    /// Peak road-wheel angle (deg), positive to the left. Cases default to their
    /// calibrated values; a table is rescaled to this peak if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_deg: Option<f64>,
    /// Start of the ramp or sine (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_s: Option<f64>,
    /// Ramp duration (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Sine frequency (Hz); default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Number of sine periods; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycles: Option<f64>,
    /// Path of the CSV table (columns `t_s`, `delta_deg`), for kind `table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<String>,
}

impl ManoeuvreSpec {
    /// A spec of `kind` with every parameter at its default.
    pub fn of_kind(kind: ManoeuvreKind) -> Self {
        Self {
            kind,
            amplitude_deg: None,
            start_s: None,
            duration_s: None,
            frequency_hz: None,
            cycles: None,
            table: None,
        }
    }

    /// The optional parameters that are set, by name.
    pub fn set_parameters(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        let named = [
            ("start_s", self.start_s.is_some()),
            ("duration_s", self.duration_s.is_some()),
            ("frequency_hz", self.frequency_hz.is_some()),
            ("cycles", self.cycles.is_some()),
            ("table", self.table.is_some()),
        ];
        for (name, set) in named {
            if set {
                v.push(name);
            }
        }
        v
    }

    /// Errors for parameters that none of `kinds` reads (`prefix` goes before each key).
    pub fn check_applicable(&self, kinds: &[ManoeuvreKind], prefix: &str) -> Vec<FieldError> {
        self.set_parameters()
            .into_iter()
            .filter(|p| !kinds.iter().any(|k| k.parameters().contains(p)))
            .map(|p| {
                let names: Vec<_> = kinds.iter().map(|k| k.name()).collect();
                FieldError::new(
                    format!("{prefix}{p}"),
                    format!("does not apply to manoeuvre {}", names.join(", ")),
                )
            })
            .collect()
    }

    /// The amplitude this spec resolves to (deg), if it has one.
    pub fn resolved_amplitude_deg(&self, table: Option<&SteerTable>) -> Option<f64> {
        self.amplitude_deg
            .or_else(|| self.kind.default_amplitude_deg())
            .or_else(|| table.map(|t| t.peak_rad().to_degrees()))
    }

    /// Checks every parameter, including that each one set applies to this kind, and
    /// builds the model's [`Manoeuvre`]; `table` must be the loaded table when the kind
    /// is `table`. All problems are reported at once, keys prefixed with `prefix`.
    pub fn resolve(&self, table: Option<&SteerTable>, prefix: &str) -> Result<Manoeuvre, Vec<FieldError>> {
        let mut errors = self.check_applicable(&[self.kind], prefix);
        match self.build(table, prefix) {
            Ok(m) if errors.is_empty() => Ok(m),
            Ok(_) => Err(errors),
            Err(e) => {
                errors.splice(0..0, e);
                Err(errors)
            }
        }
    }

    /// Like [`ManoeuvreSpec::resolve`] but ignoring parameters this kind does not read
    /// (a sweep over several kinds checks applicability once, over all of them).
    pub fn build(&self, table: Option<&SteerTable>, prefix: &str) -> Result<Manoeuvre, Vec<FieldError>> {
        let mut errors = Vec::new();
        let check = |errors: &mut Vec<FieldError>,
                     key: &str,
                     v: Option<f64>,
                     default: f64,
                     ok: fn(f64) -> bool,
                     allowed: &str| {
            let x = v.unwrap_or(default);
            if !ok(x) {
                errors.push(FieldError::range(format!("{prefix}{key}"), x, allowed));
            }
            x
        };
        let amplitude_default = self.kind.default_amplitude_deg().unwrap_or(f64::NAN);
        let amp_deg = match (self.kind, self.amplitude_deg) {
            (ManoeuvreKind::Table, None) => 0.0,
            (ManoeuvreKind::Ramp | ManoeuvreKind::Sine, None) => {
                errors.push(FieldError::new(
                    format!("{prefix}amplitude_deg"),
                    format!("is required for manoeuvre {}", self.kind),
                ));
                0.0
            }
            _ => check(
                &mut errors,
                "amplitude_deg",
                self.amplitude_deg,
                amplitude_default,
                |a| a.abs() <= 90.0,
                "a number in [-90, 90] deg",
            ),
        };
        let start = check(
            &mut errors,
            "start_s",
            self.start_s,
            1.0,
            |t| (0.0..=3600.0).contains(&t),
            "a number in [0, 3600] s",
        );
        let duration = check(
            &mut errors,
            "duration_s",
            self.duration_s,
            1.0,
            |t| (0.0..=3600.0).contains(&t),
            "a number in [0, 3600] s",
        );
        let freq = check(
            &mut errors,
            "frequency_hz",
            self.frequency_hz,
            0.5,
            |f| f > 0.0 && f <= 100.0,
            "a number in (0, 100] Hz",
        );
        let cycles = check(
            &mut errors,
            "cycles",
            self.cycles,
            1.0,
            |c| c > 0.0 && c <= 1000.0,
            "a number in (0, 1000]",
        );
        let a = amp_deg.to_radians();
        let m = match self.kind {
            ManoeuvreKind::Case1 => Manoeuvre::Case1 { amplitude_rad: a },
            ManoeuvreKind::Case2 => Manoeuvre::Case2 { amplitude_rad: a },
            ManoeuvreKind::Case3 => Manoeuvre::Case3 { amplitude_rad: a },
            ManoeuvreKind::Ramp => Manoeuvre::Ramp { start_s: start, duration_s: duration, amplitude_rad: a },
            ManoeuvreKind::Sine => {
                Manoeuvre::Sine { start_s: start, frequency_hz: freq, cycles, amplitude_rad: a }
            }
            ManoeuvreKind::Table => match (table, &self.table) {
                (Some(t), _) => {
                    let m = Manoeuvre::Table(t.clone());
                    match self.amplitude_deg {
                        Some(_) => m.with_amplitude_rad(a),
                        None => m,
                    }
                }
                (None, _) => {
                    errors.push(FieldError::new(
                        format!("{prefix}table"),
                        "is required for manoeuvre table (a CSV file)",
                    ));
                    Manoeuvre::Case1 { amplitude_rad: 0.0 }
                }
            },
        };
        if errors.is_empty() {
            Ok(m)
        } else {
            Err(errors)
        }
    }
}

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
            Some(reference) => crate::vehicles::resolve(reference, Path::new("."))?.params,
        };
        for (path, value) in &self.overrides {
            match vehicle.set(path, *value) {
                Ok(()) => {}
                Err(SetError::Unknown(p)) => errors.push(FieldError::new(
                    p,
                    "is not a vehicle parameter (see `rollsweep params` for the list)",
                )),
                Err(SetError::Range(e)) => errors.push(FieldError::range(e.field, e.value, e.allowed)),
            }
        }
        let table = match (&self.manoeuvre.kind, &self.manoeuvre.table) {
            (ManoeuvreKind::Table, Some(path)) => Some(crate::input::read_steer_table(Path::new(path))?),
            _ => None,
        };
        let manoeuvre = self.manoeuvre.resolve(table.as_ref(), "").map_err(|e| errors.extend(e)).ok();
        for check in [validate_speed(self.speed_kmh), validate_config(&self.config)] {
            if let Err(SimError::Setting { field, value, allowed }) = check {
                errors.push(FieldError::range(field, value, allowed));
            }
        }
        match manoeuvre {
            Some(manoeuvre) if errors.is_empty() => {
                Ok(RunInput { vehicle, manoeuvre, speed_kmh: self.speed_kmh, config: self.config })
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
            amplitude_deg: input.manoeuvre.amplitude_rad().to_degrees(),
            speed_kmh: input.speed_kmh,
            height_m: input.vehicle.height_m,
            kinematics: input.config.kinematics,
            method: input.config.method,
            t_end_s: input.config.t_end_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_default_to_calibrated_amplitudes() {
        let m = ManoeuvreSpec::of_kind(ManoeuvreKind::Case2).resolve(None, "").unwrap();
        assert_eq!(m, Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() });
    }

    #[test]
    fn every_problem_is_reported_with_its_key() {
        let spec = ManoeuvreSpec {
            frequency_hz: Some(-1.0),
            duration_s: Some(2.0),
            ..ManoeuvreSpec::of_kind(ManoeuvreKind::Sine)
        };
        let errs = spec.resolve(None, "manoeuvre.").unwrap_err();
        let text: Vec<_> = errs.iter().map(|e| e.to_string()).collect();
        assert_eq!(
            text,
            [
                "`manoeuvre.amplitude_deg`: is required for manoeuvre sine",
                "`manoeuvre.frequency_hz`: -1 is out of range: allowed is a number in (0, 100] Hz",
                "`manoeuvre.duration_s`: does not apply to manoeuvre sine",
            ]
        );
    }

    #[test]
    fn table_kind_needs_a_table() {
        let errs = ManoeuvreSpec::of_kind(ManoeuvreKind::Table).resolve(None, "").unwrap_err();
        assert_eq!(errs[0].key, "table");
    }

    #[test]
    fn kinds_round_trip_by_name() {
        for k in ManoeuvreKind::ALL {
            assert_eq!(ManoeuvreKind::parse(k.name()), Some(k));
        }
        assert_eq!(ManoeuvreKind::parse("case4"), None);
    }
}
