//! A run described in a user's terms — manoeuvre kind by name, angles in degrees, speed in
//! km/h — and its checked resolution into model inputs. The CLI and sweep specs share it.
//!
//! - [`vehicles`]: the vehicle library by name, and vehicle files;
//! - [`input`]: steering tables (CSV), and where a key sits in a TOML file;
//! - [`nhtsa`]: δ_0.3g, the unit of the NHTSA manoeuvres' amplitudes;
//! - [`cache`]: values computed once per vehicle.

pub mod cache;
pub mod error;
pub mod input;
pub mod nhtsa;
pub mod vehicles;

use crate::integrate::Method;
use crate::model::course::{Standard, Target};
use crate::model::driver::{self, DriverParams};
use crate::model::manoeuvre::{Manoeuvre, Reversal, SteerTable};
use crate::model::params::Allowed;
use crate::model::params::{SetError, VehicleParams};
use crate::model::vehicle::Kinematics;
use crate::sim::{validate_config, validate_speed, RunInput, SimConfig, SimError};
pub use error::{Error, FieldError, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// Road-wheel amplitude (deg) of the paper's case 1 that gives its 4.84° peak roll at
/// 60 km/h, h = 0.55 m, body kinematics (reproduce: README, "Calibration").
pub const CASE1_AMPLITUDE_DEG: f64 = 5.049840;
/// Road-wheel amplitude (deg) of case 2 for its 5.47° peak roll at 60 km/h.
pub const CASE2_AMPLITUDE_DEG: f64 = 8.263358;
/// Road-wheel amplitude (deg) of case 3 for its 5.84° peak roll at 60 km/h.
pub const CASE3_AMPLITUDE_DEG: f64 = 6.662363;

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
    /// NHTSA slowly increasing steer: a 13.5°/s handwheel ramp (to 270°).
    #[serde(alias = "slowly-increasing-steer")]
    SlowlyIncreasingSteer,
    /// ISO 7401 step steer: a fast ramp to the amplitude, held.
    #[serde(alias = "step-steer")]
    StepSteer,
    /// FMVSS 126 sine with dwell: 0.7 Hz, 0.5 s dwell at the second peak.
    #[serde(alias = "sine-with-dwell")]
    SineWithDwell,
    /// Open-loop double lane change: a sine period, a pause, the mirrored period.
    #[serde(alias = "double-lane-change")]
    DoubleLaneChange,
    /// NHTSA fishhook: 720°/s to +A, a dwell or roll-rate reversal, to −A, held 3 s.
    Fishhook,
    /// ISO 3888-1 double lane change, closed loop: a driver steers through the cones.
    #[serde(rename = "iso3888_1", alias = "iso3888-1")]
    Iso3888_1,
    /// ISO 3888-2 obstacle avoidance ("moose" test), closed loop.
    #[serde(rename = "iso3888_2", alias = "iso3888-2")]
    Iso3888_2,
}

/// The parameters of the closed-loop kinds: the direction, then the driver's.
const DRIVER_KEYS: [&str; 8] = [
    "direction",
    driver::DEFAULTS[0].0,
    driver::DEFAULTS[1].0,
    driver::DEFAULTS[2].0,
    driver::DEFAULTS[3].0,
    driver::DEFAULTS[4].0,
    driver::DEFAULTS[5].0,
    driver::DEFAULTS[6].0,
];

impl ManoeuvreKind {
    /// Every kind, in a fixed order.
    pub const ALL: [ManoeuvreKind; 13] = [
        ManoeuvreKind::Case1,
        ManoeuvreKind::Case2,
        ManoeuvreKind::Case3,
        ManoeuvreKind::Ramp,
        ManoeuvreKind::Sine,
        ManoeuvreKind::Table,
        ManoeuvreKind::SlowlyIncreasingSteer,
        ManoeuvreKind::StepSteer,
        ManoeuvreKind::SineWithDwell,
        ManoeuvreKind::DoubleLaneChange,
        ManoeuvreKind::Fishhook,
        ManoeuvreKind::Iso3888_1,
        ManoeuvreKind::Iso3888_2,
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
            ManoeuvreKind::SlowlyIncreasingSteer => "slowly_increasing_steer",
            ManoeuvreKind::StepSteer => "step_steer",
            ManoeuvreKind::SineWithDwell => "sine_with_dwell",
            ManoeuvreKind::DoubleLaneChange => "double_lane_change",
            ManoeuvreKind::Fishhook => "fishhook",
            ManoeuvreKind::Iso3888_1 => "iso3888_1",
            ManoeuvreKind::Iso3888_2 => "iso3888_2",
        }
    }

    /// The ISO 3888 track of a closed-loop kind.
    pub fn standard(self) -> Option<Standard> {
        match self {
            ManoeuvreKind::Iso3888_1 => Some(Standard::Iso3888_1),
            ManoeuvreKind::Iso3888_2 => Some(Standard::Iso3888_2),
            _ => None,
        }
    }

    /// Parses a kind name.
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.replace('-', "_");
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The names of all kinds, for messages.
    pub fn names() -> String {
        Self::ALL.map(|k| k.name()).join(", ")
    }

    /// The optional parameters this kind reads (besides the amplitude, which every kind
    /// takes as `amplitude_deg`, `handwheel_amplitude_deg` or `amplitude_x_delta03g`).
    pub fn parameters(self) -> &'static [&'static str] {
        match self {
            ManoeuvreKind::Case1 | ManoeuvreKind::Case2 | ManoeuvreKind::Case3 => &[],
            ManoeuvreKind::Ramp => &["start_s", "duration_s"],
            ManoeuvreKind::Sine => &["start_s", "frequency_hz", "cycles"],
            ManoeuvreKind::Table => &["table"],
            ManoeuvreKind::SlowlyIncreasingSteer | ManoeuvreKind::StepSteer => {
                &["start_s", "handwheel_rate_deg_s"]
            }
            ManoeuvreKind::SineWithDwell => &["start_s", "frequency_hz", "dwell_s"],
            ManoeuvreKind::DoubleLaneChange => &["start_s", "frequency_hz", "pause_s"],
            ManoeuvreKind::Fishhook => &[
                "start_s",
                "handwheel_rate_deg_s",
                "reversal",
                "dwell_s",
                "roll_rate_trigger_deg_s",
                "hold_s",
            ],
            ManoeuvreKind::Iso3888_1 | ManoeuvreKind::Iso3888_2 => &DRIVER_KEYS,
        }
    }

    /// The road-wheel amplitude used when none is given, if the kind has a fixed one.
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

/// The numeric manoeuvre parameters a sweep axis can set (`manoeuvre.<name>`), with
/// their units and allowed values.
pub const MANOEUVRE_PARAMETERS: [(&str, &str, Allowed); 16] = [
    ("start_s", "s", Allowed::Between(0.0, 3600.0)),
    ("duration_s", "s", Allowed::Between(0.0, 3600.0)),
    ("frequency_hz", "Hz", Allowed::AboveUpTo(0.0, 100.0)),
    ("cycles", "1", Allowed::AboveUpTo(0.0, 1000.0)),
    ("handwheel_rate_deg_s", "deg/s", Allowed::AboveUpTo(0.0, 10_000.0)),
    ("dwell_s", "s", Allowed::Between(0.0, 60.0)),
    ("roll_rate_trigger_deg_s", "deg/s", Allowed::Between(0.0, 100.0)),
    ("hold_s", "s", Allowed::Between(0.0, 3600.0)),
    ("pause_s", "s", Allowed::Between(0.0, 3600.0)),
    driver_parameter(0),
    driver_parameter(1),
    driver_parameter(2),
    driver_parameter(3),
    driver_parameter(4),
    driver_parameter(5),
    driver_parameter(6),
];

const fn driver_parameter(i: usize) -> (&'static str, &'static str, Allowed) {
    let (name, unit, allowed, _, _) = driver::DEFAULTS[i];
    (name, unit, allowed)
}

/// Which way an ISO 3888 track turns first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// First lane change to the left (the standard's layout).
    Left,
    /// The mirror image.
    Right,
}

/// NHTSA's default amplitude of the fishhook and the sine with dwell: 6.5 × δ_0.3g.
pub const NHTSA_AMPLITUDE_X_DELTA03G: f64 = 6.5;

/// The most handwheel amplitude FMVSS 126 uses for the sine with dwell (deg).
pub const SINE_WITH_DWELL_MAX_HANDWHEEL_DEG: f64 = 270.0;

/// How a fishhook reverses, as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReversalKind {
    /// After a fixed dwell (`dwell_s`, default 0.25 s).
    Fixed,
    /// When the roll rate falls to `roll_rate_trigger_deg_s` (default 1.5°/s).
    #[serde(alias = "roll-rate")]
    RollRate,
}

/// What resolving a manoeuvre needs to know of the vehicle: its steering ratio, and its
/// δ_0.3g (handwheel deg), computed only if an amplitude is a multiple of it.
pub struct Steering<'a> {
    /// Handwheel angle per road-wheel angle.
    pub ratio: f64,
    /// The vehicle's δ_0.3g (handwheel deg).
    pub delta03g_deg: &'a dyn Fn() -> Result<f64, String>,
}

impl Steering<'_> {
    /// A steering context that must not need δ_0.3g (it reports an error if asked).
    pub fn without_delta03g(ratio: f64) -> Steering<'static> {
        Steering { ratio, delta03g_deg: &|| Err("δ_0.3g is not available here".to_string()) }
    }
}

/// A steering input as a user writes it. Angles are road-wheel degrees unless their
/// name says handwheel. Unknown keys are reported by the spec reader
/// (`sweep::keys`), every one at once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManoeuvreSpec {
    /// The kind.
    pub kind: ManoeuvreKind,
    /// Peak road-wheel angle (deg), positive to the left. Cases default to their
    /// calibrated values; a table is rescaled to this peak if given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_deg: Option<f64>,
    /// The amplitude as a handwheel angle (deg), divided by the steering ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub handwheel_amplitude_deg: Option<f64>,
    /// The amplitude as a multiple of the vehicle's δ_0.3g (handwheel), e.g. 6.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_x_delta03g: Option<f64>,
    /// Start (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_s: Option<f64>,
    /// Ramp duration (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Sine frequency (Hz); default 0.5 (0.7 for the sine with dwell).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    /// Number of sine periods; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycles: Option<f64>,
    /// Handwheel rate of ramps and steers (deg/s): 13.5 (slowly increasing steer), 500
    /// (step steer), 720 (fishhook).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub handwheel_rate_deg_s: Option<f64>,
    /// Dwell (s): the sine with dwell's at −A (0.5), the fishhook's fixed dwell (0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dwell_s: Option<f64>,
    /// How the fishhook reverses; default roll rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reversal: Option<ReversalKind>,
    /// The fishhook's roll-rate trigger (deg/s); default 1.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_rate_trigger_deg_s: Option<f64>,
    /// The fishhook's hold at −A (s); default 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_s: Option<f64>,
    /// The double lane change's pause between its periods (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pause_s: Option<f64>,
    /// Path of the CSV table (columns `t_s`, `delta_deg`), for kind `table`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<String>,
    /// ISO 3888: the first lane change's direction; default left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<Direction>,
    /// ISO 3888 driver: preview time (s); default 0.45.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preview_time_s: Option<f64>,
    /// ISO 3888 driver: gain on the steady-turn preview gain; default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driver_gain: Option<f64>,
    /// ISO 3888 driver: lead time on the preview error (s); default 0.2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lead_time_s: Option<f64>,
    /// ISO 3888 driver: steering lag (s); default 0.05.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steer_lag_s: Option<f64>,
    /// ISO 3888 driver: largest handwheel rate (deg/s); default 1000.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub handwheel_rate_limit_deg_s: Option<f64>,
    /// ISO 3888 driver: largest handwheel angle (deg); default 540.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub handwheel_limit_deg: Option<f64>,
    /// ISO 3888 driver: reaction delay (s); default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reaction_delay_s: Option<f64>,
}

/// A numeric manoeuvre parameter: its name and allowed values.
struct Check {
    errors: Vec<FieldError>,
    prefix: String,
}

/// The unit a parameter name ends in (`_deg_s` → deg/s), for error messages.
fn unit_of(key: &str) -> &'static str {
    [("_deg_s", "deg/s"), ("_hz", "Hz"), ("_deg", "deg"), ("_s", "s")]
        .iter()
        .find(|(suffix, _)| key.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

impl Check {
    fn num(&mut self, key: &str, v: Option<f64>, default: f64, allowed: Allowed) -> f64 {
        let x = v.unwrap_or(default);
        if !allowed.contains(x) {
            let allowed = format!("{allowed} {}", unit_of(key));
            self.errors.push(FieldError::range(format!("{}{key}", self.prefix), x, allowed.trim_end()));
        }
        x
    }

    fn fail(&mut self, key: &str, message: impl Into<String>) {
        self.errors.push(FieldError::new(format!("{}{key}", self.prefix), message));
    }
}

impl ManoeuvreSpec {
    /// A spec of `kind` with every parameter at its default.
    pub fn of_kind(kind: ManoeuvreKind) -> Self {
        Self {
            kind,
            amplitude_deg: None,
            handwheel_amplitude_deg: None,
            amplitude_x_delta03g: None,
            start_s: None,
            duration_s: None,
            frequency_hz: None,
            cycles: None,
            handwheel_rate_deg_s: None,
            dwell_s: None,
            reversal: None,
            roll_rate_trigger_deg_s: None,
            hold_s: None,
            pause_s: None,
            table: None,
            direction: None,
            preview_time_s: None,
            driver_gain: None,
            lead_time_s: None,
            steer_lag_s: None,
            handwheel_rate_limit_deg_s: None,
            handwheel_limit_deg: None,
            reaction_delay_s: None,
        }
    }

    /// The optional parameters that are set, by name.
    pub fn set_parameters(&self) -> Vec<&'static str> {
        [
            ("start_s", self.start_s.is_some()),
            ("duration_s", self.duration_s.is_some()),
            ("frequency_hz", self.frequency_hz.is_some()),
            ("cycles", self.cycles.is_some()),
            ("handwheel_rate_deg_s", self.handwheel_rate_deg_s.is_some()),
            ("dwell_s", self.dwell_s.is_some()),
            ("reversal", self.reversal.is_some()),
            ("roll_rate_trigger_deg_s", self.roll_rate_trigger_deg_s.is_some()),
            ("hold_s", self.hold_s.is_some()),
            ("pause_s", self.pause_s.is_some()),
            ("table", self.table.is_some()),
            ("direction", self.direction.is_some()),
            ("preview_time_s", self.preview_time_s.is_some()),
            ("driver_gain", self.driver_gain.is_some()),
            ("lead_time_s", self.lead_time_s.is_some()),
            ("steer_lag_s", self.steer_lag_s.is_some()),
            ("handwheel_rate_limit_deg_s", self.handwheel_rate_limit_deg_s.is_some()),
            ("handwheel_limit_deg", self.handwheel_limit_deg.is_some()),
            ("reaction_delay_s", self.reaction_delay_s.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, set)| set.then_some(name))
        .collect()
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

    /// The numeric parameter called `name` (one of [`MANOEUVRE_PARAMETERS`]).
    pub fn parameter_mut(&mut self, name: &str) -> &mut Option<f64> {
        match name {
            "start_s" => &mut self.start_s,
            "duration_s" => &mut self.duration_s,
            "frequency_hz" => &mut self.frequency_hz,
            "cycles" => &mut self.cycles,
            "handwheel_rate_deg_s" => &mut self.handwheel_rate_deg_s,
            "dwell_s" => &mut self.dwell_s,
            "roll_rate_trigger_deg_s" => &mut self.roll_rate_trigger_deg_s,
            "hold_s" => &mut self.hold_s,
            "pause_s" => &mut self.pause_s,
            "preview_time_s" => &mut self.preview_time_s,
            "driver_gain" => &mut self.driver_gain,
            "lead_time_s" => &mut self.lead_time_s,
            "steer_lag_s" => &mut self.steer_lag_s,
            "handwheel_rate_limit_deg_s" => &mut self.handwheel_rate_limit_deg_s,
            "handwheel_limit_deg" => &mut self.handwheel_limit_deg,
            "reaction_delay_s" => &mut self.reaction_delay_s,
            other => unreachable!("not a manoeuvre parameter: {other}"),
        }
    }

    /// The numeric parameter called `name`.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.clone().parameter_mut(name).as_ref().copied()
    }

    /// Sets the amplitude in one of its three forms, clearing the other two (an axis
    /// value replaces whatever form the base spec used).
    pub fn set_amplitude(
        &mut self,
        road_deg: Option<f64>,
        handwheel_deg: Option<f64>,
        x_delta03g: Option<f64>,
    ) {
        self.amplitude_deg = road_deg;
        self.handwheel_amplitude_deg = handwheel_deg;
        self.amplitude_x_delta03g = x_delta03g;
    }

    /// Checks every parameter, including that each one set applies to this kind, and
    /// builds the model's [`Manoeuvre`]; `table` must be the loaded table when the kind
    /// is `table`. All problems are reported at once, keys prefixed with `prefix`.
    pub fn resolve(
        &self,
        table: Option<&SteerTable>,
        steering: &Steering<'_>,
        prefix: &str,
    ) -> Result<Manoeuvre, Vec<FieldError>> {
        let mut errors = self.check_applicable(&[self.kind], prefix);
        match self.build(table, steering, prefix) {
            Ok(m) if errors.is_empty() => Ok(m),
            Ok(_) => Err(errors),
            Err(e) => {
                errors.splice(0..0, e);
                Err(errors)
            }
        }
    }

    /// The road-wheel amplitude (deg) from whichever form is given, or the kind's default.
    fn amplitude(&self, c: &mut Check, steering: &Steering<'_>) -> f64 {
        let forms = [
            self.amplitude_deg.is_some(),
            self.handwheel_amplitude_deg.is_some(),
            self.amplitude_x_delta03g.is_some(),
        ];
        if forms.iter().filter(|f| **f).count() > 1 {
            c.fail(
                "amplitude_deg",
                "give one of amplitude_deg, handwheel_amplitude_deg and amplitude_x_delta03g",
            );
            return 0.0;
        }
        let ratio = steering.ratio;
        let from_delta03g = |c: &mut Check, x: f64| match (steering.delta03g_deg)() {
            Ok(d) => x * d,
            Err(e) => {
                c.fail(
                    "amplitude_x_delta03g",
                    format!("needs the vehicle's δ_0.3g, which could not be found: {e}"),
                );
                0.0
            }
        };
        let kind = self.kind;
        if kind.standard().is_some() {
            for (key, set) in [
                ("amplitude_deg", self.amplitude_deg.is_some()),
                ("handwheel_amplitude_deg", self.handwheel_amplitude_deg.is_some()),
                ("amplitude_x_delta03g", self.amplitude_x_delta03g.is_some()),
            ] {
                if set {
                    c.fail(key, format!("does not apply to manoeuvre {kind}: its driver steers"));
                }
            }
            return 0.0;
        }
        let handwheel = if let Some(a) = self.amplitude_deg {
            return c.num("amplitude_deg", Some(a), 0.0, Allowed::Between(-90.0, 90.0));
        } else if let Some(h) = self.handwheel_amplitude_deg {
            c.num("handwheel_amplitude_deg", Some(h), 0.0, Allowed::Between(-1440.0, 1440.0))
        } else if let Some(x) = self.amplitude_x_delta03g {
            let x = c.num("amplitude_x_delta03g", Some(x), 0.0, Allowed::Between(-100.0, 100.0));
            from_delta03g(c, x)
        } else {
            match kind {
                ManoeuvreKind::Table => return 0.0,
                ManoeuvreKind::SlowlyIncreasingSteer => 270.0,
                ManoeuvreKind::Fishhook | ManoeuvreKind::SineWithDwell => {
                    from_delta03g(c, NHTSA_AMPLITUDE_X_DELTA03G)
                }
                _ => match kind.default_amplitude_deg() {
                    Some(a) => return a,
                    None => {
                        c.fail("amplitude_deg", format!("is required for manoeuvre {kind} (or handwheel_amplitude_deg, amplitude_x_delta03g)"));
                        return 0.0;
                    }
                },
            }
        };
        // FMVSS 126 caps the sine with dwell at 270° when the amplitude comes from δ_0.3g.
        let handwheel = if kind == ManoeuvreKind::SineWithDwell && self.handwheel_amplitude_deg.is_none() {
            handwheel.clamp(-SINE_WITH_DWELL_MAX_HANDWHEEL_DEG, SINE_WITH_DWELL_MAX_HANDWHEEL_DEG)
        } else {
            handwheel
        };
        let road = handwheel / ratio;
        if road.abs() > 90.0 {
            c.fail(
                "handwheel_amplitude_deg",
                format!(
                    "{handwheel} deg handwheel is {road:.1} deg at the road wheel: allowed is at most 90"
                ),
            );
        }
        road
    }

    /// Like [`ManoeuvreSpec::resolve`] but ignoring parameters this kind does not read
    /// (a sweep over several kinds checks applicability once, over all of them).
    pub fn build(
        &self,
        table: Option<&SteerTable>,
        steering: &Steering<'_>,
        prefix: &str,
    ) -> Result<Manoeuvre, Vec<FieldError>> {
        let mut c = Check { errors: Vec::new(), prefix: prefix.to_string() };
        let a = self.amplitude(&mut c, steering).to_radians();
        let t = self.timing(&mut c, steering.ratio);
        let m = self.assemble(a, &t, table, &mut c);
        if c.errors.is_empty() {
            Ok(m)
        } else {
            Err(c.errors)
        }
    }

    /// The timing parameters, checked, with the kind's defaults where not given.
    fn timing(&self, c: &mut Check, ratio: f64) -> Timing {
        let k = self.kind;
        let start_s = c.num("start_s", self.start_s, 1.0, Allowed::Between(0.0, 3600.0));
        let duration_s = c.num("duration_s", self.duration_s, 1.0, Allowed::Between(0.0, 3600.0));
        let default_freq = if k == ManoeuvreKind::SineWithDwell { 0.7 } else { 0.5 };
        let frequency_hz =
            c.num("frequency_hz", self.frequency_hz, default_freq, Allowed::AboveUpTo(0.0, 100.0));
        let cycles = c.num("cycles", self.cycles, 1.0, Allowed::AboveUpTo(0.0, 1000.0));
        let default_rate = match k {
            ManoeuvreKind::SlowlyIncreasingSteer => 13.5,
            ManoeuvreKind::StepSteer => 500.0,
            _ => 720.0,
        };
        let rate = c.num(
            "handwheel_rate_deg_s",
            self.handwheel_rate_deg_s,
            default_rate,
            Allowed::AboveUpTo(0.0, 10_000.0),
        );
        let default_dwell = if k == ManoeuvreKind::SineWithDwell { 0.5 } else { 0.25 };
        let dwell_s = c.num("dwell_s", self.dwell_s, default_dwell, Allowed::Between(0.0, 60.0));
        let trigger =
            c.num("roll_rate_trigger_deg_s", self.roll_rate_trigger_deg_s, 1.5, Allowed::Between(0.0, 100.0));
        Timing {
            start_s,
            duration_s,
            frequency_hz,
            cycles,
            rate_rad_s: (rate / ratio).to_radians(),
            dwell_s,
            trigger_rad_s: trigger.to_radians(),
            hold_s: c.num("hold_s", self.hold_s, 3.0, Allowed::Between(0.0, 3600.0)),
            pause_s: c.num("pause_s", self.pause_s, 1.0, Allowed::Between(0.0, 3600.0)),
        }
    }

    /// The manoeuvre of this kind with road-wheel amplitude `a` (rad) and timing `t`.
    fn assemble(&self, a: f64, t: &Timing, table: Option<&SteerTable>, c: &mut Check) -> Manoeuvre {
        let start_s = t.start_s;
        match self.kind {
            ManoeuvreKind::Case1 => Manoeuvre::Case1 { amplitude_rad: a },
            ManoeuvreKind::Case2 => Manoeuvre::Case2 { amplitude_rad: a },
            ManoeuvreKind::Case3 => Manoeuvre::Case3 { amplitude_rad: a },
            ManoeuvreKind::Ramp => Manoeuvre::Ramp { start_s, duration_s: t.duration_s, amplitude_rad: a },
            ManoeuvreKind::Sine => {
                Manoeuvre::Sine { start_s, frequency_hz: t.frequency_hz, cycles: t.cycles, amplitude_rad: a }
            }
            ManoeuvreKind::SlowlyIncreasingSteer => {
                Manoeuvre::SlowlyIncreasing { start_s, rate_rad_s: t.rate_rad_s, amplitude_rad: a }
            }
            ManoeuvreKind::StepSteer => {
                Manoeuvre::StepSteer { start_s, rate_rad_s: t.rate_rad_s, amplitude_rad: a }
            }
            ManoeuvreKind::SineWithDwell => Manoeuvre::SineWithDwell {
                start_s,
                frequency_hz: t.frequency_hz,
                dwell_s: t.dwell_s,
                amplitude_rad: a,
            },
            ManoeuvreKind::DoubleLaneChange => Manoeuvre::DoubleLaneChange {
                start_s,
                frequency_hz: t.frequency_hz,
                pause_s: t.pause_s,
                amplitude_rad: a,
            },
            ManoeuvreKind::Fishhook => Manoeuvre::Fishhook {
                start_s,
                rate_rad_s: t.rate_rad_s,
                amplitude_rad: a,
                reversal: match self.reversal.unwrap_or(ReversalKind::RollRate) {
                    ReversalKind::Fixed => Reversal::Dwell { dwell_s: t.dwell_s },
                    ReversalKind::RollRate => Reversal::RollRate { trigger_rad_s: t.trigger_rad_s },
                },
                hold_s: t.hold_s,
            },
            ManoeuvreKind::Table => self.table_manoeuvre(a, table, c),
            ManoeuvreKind::Iso3888_1 | ManoeuvreKind::Iso3888_2 => self.closed_loop(c),
        }
    }

    /// An ISO 3888 run: the track and the driver, each setting checked.
    fn closed_loop(&self, c: &mut Check) -> Manoeuvre {
        let standard = self.kind.standard().expect("a closed-loop kind");
        let mut values = [0.0; 7];
        for (v, (name, _, allowed, default, _)) in values.iter_mut().zip(driver::DEFAULTS) {
            *v = c.num(name, self.parameter(name), default, allowed);
        }
        Manoeuvre::ClosedLoop {
            target: Target::Track { standard, left_first: self.direction != Some(Direction::Right) },
            driver: DriverParams::from_values(values),
        }
    }

    /// The steering table, scaled to amplitude `a` (rad) when one is given.
    fn table_manoeuvre(&self, a: f64, table: Option<&SteerTable>, c: &mut Check) -> Manoeuvre {
        let Some(t) = table else {
            c.fail("table", "is required for manoeuvre table (a CSV file)");
            return Manoeuvre::Case1 { amplitude_rad: 0.0 };
        };
        let m = Manoeuvre::Table(t.clone());
        let scaled = self.amplitude_deg.is_some()
            || self.handwheel_amplitude_deg.is_some()
            || self.amplitude_x_delta03g.is_some();
        if scaled {
            m.with_amplitude_rad(a)
        } else {
            m
        }
    }
}

/// A manoeuvre's timing parameters, checked: times (s), frequency (Hz), rates (rad/s at
/// the road wheel).
struct Timing {
    start_s: f64,
    duration_s: f64,
    frequency_hz: f64,
    cycles: f64,
    rate_rad_s: f64,
    dwell_s: f64,
    trigger_rad_s: f64,
    hold_s: f64,
    pause_s: f64,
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
        let steering = Steering { ratio: vehicle.steering_ratio, delta03g_deg: &|| delta03g(&vehicle) };
        let manoeuvre =
            self.manoeuvre.resolve(table.as_ref(), &steering, "").map_err(|e| errors.extend(e)).ok();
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
            amplitude_deg: crate::model::units::tidy(input.manoeuvre.amplitude_rad().to_degrees()),
            speed_kmh: input.speed_kmh,
            height_m: input.vehicle.height_m,
            kinematics: input.config.kinematics,
            method: input.config.method,
            t_end_s: crate::sim::duration_s(input),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_default_to_calibrated_amplitudes() {
        let m = ManoeuvreSpec::of_kind(ManoeuvreKind::Case2)
            .resolve(None, &Steering::without_delta03g(16.0), "")
            .unwrap();
        assert_eq!(m, Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() });
    }

    #[test]
    fn every_problem_is_reported_with_its_key() {
        let spec = ManoeuvreSpec {
            frequency_hz: Some(-1.0),
            duration_s: Some(2.0),
            ..ManoeuvreSpec::of_kind(ManoeuvreKind::Sine)
        };
        let errs = spec.resolve(None, &Steering::without_delta03g(16.0), "manoeuvre.").unwrap_err();
        let text: Vec<_> = errs.iter().map(|e| e.to_string()).collect();
        assert_eq!(
            text,
            [
                "`manoeuvre.amplitude_deg`: is required for manoeuvre sine (or handwheel_amplitude_deg, amplitude_x_delta03g)",
                "`manoeuvre.frequency_hz`: -1 is out of range: allowed is a number in (0, 100] Hz",
                "`manoeuvre.duration_s`: does not apply to manoeuvre sine",
            ]
        );
    }

    #[test]
    fn table_kind_needs_a_table() {
        let errs = ManoeuvreSpec::of_kind(ManoeuvreKind::Table)
            .resolve(None, &Steering::without_delta03g(16.0), "")
            .unwrap_err();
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
