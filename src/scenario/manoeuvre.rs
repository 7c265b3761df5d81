//! A steering input as a user writes it ([`ManoeuvreSpec`]), the registry's table of the
//! numeric manoeuvre parameters ([`PARAMETERS`]: key, unit, range, default by kind, the
//! kinds that read it), and the checked resolution into the model's [`Manoeuvre`].

use super::kind::SINE_WITH_DWELL_MAX_HANDWHEEL_DEG;
use super::kind::{roll_rate_trigger_default_deg_s, ROLL_RATE_TRIGGER_DEFAULT_DEG_S};
use super::kind::{Direction, ManoeuvreKind, ReversalKind, NHTSA_AMPLITUDE_X_DELTA03G};
use super::FieldError;
use crate::model::course::Target;
use crate::model::driver::{self, DriverParams};
use crate::model::manoeuvre::{Manoeuvre, Reversal, SteerTable};
use crate::model::quantity::{Allowed, Quantity, Setting};
use crate::model::speed::{SpeedMode, SpeedProgram};
use serde::{Deserialize, Serialize};
use std::fmt;

/// One numeric manoeuvre parameter: its setting in a [`ManoeuvreSpec`], the kinds that
/// read it, and the defaults of the kinds whose default differs from the setting's.
#[derive(Clone, Copy)]
pub struct Parameter {
    /// Key, unit, range, the common default, and the field of the spec.
    pub setting: Setting<ManoeuvreSpec>,
    /// The kinds that read it.
    pub kinds: &'static [ManoeuvreKind],
    /// Defaults of particular kinds, where they differ from `setting.default`.
    pub kind_defaults: &'static [(ManoeuvreKind, f64)],
}

impl Parameter {
    /// The key (`dwell_s`); a sweep axis names it `manoeuvre.<key>`.
    pub fn key(&self) -> &'static str {
        self.setting.key()
    }

    /// Whether `kind` reads it.
    pub fn applies_to(&self, kind: ManoeuvreKind) -> bool {
        self.kinds.contains(&kind)
    }

    /// The default for `kind`.
    pub fn default_for(&self, kind: ManoeuvreKind) -> f64 {
        self.kind_defaults.iter().find(|(k, _)| *k == kind).map_or(self.setting.default, |(_, d)| *d)
    }

    /// The value in `spec`, or the default of its kind.
    pub fn value(&self, spec: &ManoeuvreSpec) -> f64 {
        (self.setting.get)(spec).unwrap_or_else(|| self.default_for(spec.kind))
    }

    /// The default in words: "720 (13.5 for slowly_increasing_steer, 500 for step_steer)".
    pub fn default_text(&self) -> String {
        let others: Vec<String> = self.kind_defaults.iter().map(|(k, d)| format!("{d} for {k}")).collect();
        match others.is_empty() {
            true => self.setting.default.to_string(),
            false => format!("{} ({})", self.setting.default, others.join(", ")),
        }
    }
}

impl fmt::Debug for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

impl PartialEq for Parameter {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}

use ManoeuvreKind as K;

/// The kinds that start at a time (`start_s`).
const TIMED: &[ManoeuvreKind] = &[
    K::Ramp,
    K::Sine,
    K::SlowlyIncreasingSteer,
    K::StepSteer,
    K::SineWithDwell,
    K::DoubleLaneChange,
    K::Fishhook,
    K::BrakingInTurn,
];
/// The closed-loop kinds, which read the driver's settings.
const CLOSED_LOOP: &[ManoeuvreKind] = &[K::Iso3888_1, K::Iso3888_2];

macro_rules! parameter {
    ($field:ident, $unit:literal, $allowed:expr, $default:expr, $doc:literal, $kinds:expr) => {
        parameter!($field, $unit, $allowed, $default, $doc, $kinds, &[])
    };
    ($field:ident, $unit:literal, $allowed:expr, $default:expr, $doc:literal, $kinds:expr, $by_kind:expr) => {
        Parameter {
            setting: Setting {
                quantity: Quantity { key: stringify!($field), unit: $unit, doc: $doc, allowed: $allowed },
                default: $default,
                get: |m| m.$field,
                set: |m, v| m.$field = Some(v),
            },
            kinds: $kinds,
            kind_defaults: $by_kind,
        }
    };
}

/// The driver's setting `i` ([`driver::SETTINGS`]) as the closed-loop kinds' parameter,
/// held in the spec's field of the same key.
macro_rules! driver_parameter {
    ($i:expr, $field:ident) => {
        Parameter {
            setting: Setting {
                quantity: driver::SETTINGS[$i].quantity,
                default: driver::SETTINGS[$i].default,
                get: |m| m.$field,
                set: |m, v| m.$field = Some(v),
            },
            kinds: CLOSED_LOOP,
            kind_defaults: &[],
        }
    };
}

/// Start of the steering input (s).
pub const START_S: Parameter =
    parameter!(start_s, "s", Allowed::Between(0.0, 3600.0), 1.0, "start of the steering input", TIMED);
/// Duration of a ramp (s).
pub const DURATION_S: Parameter = parameter!(
    duration_s,
    "s",
    Allowed::Between(0.0, 3600.0),
    1.0,
    "ramp duration",
    &[K::Ramp, K::BrakingInTurn]
);
/// The steady circle's radius of braking in a turn (m).
pub const RADIUS_M: Parameter = parameter!(
    radius_m,
    "m",
    Allowed::AboveUpTo(0.0, 10_000.0),
    100.0,
    "radius of the steady circle braking in a turn starts from (ISO 7975 prefers 100 m)",
    &[K::BrakingInTurn]
);
/// Sine frequency (Hz).
pub const FREQUENCY_HZ: Parameter = parameter!(
    frequency_hz,
    "Hz",
    Allowed::AboveUpTo(0.0, 100.0),
    0.5,
    "sine frequency",
    &[K::Sine, K::SineWithDwell, K::DoubleLaneChange],
    &[(K::SineWithDwell, 0.7)]
);
/// Number of sine periods.
pub const CYCLES: Parameter =
    parameter!(cycles, "1", Allowed::AboveUpTo(0.0, 1000.0), 1.0, "number of sine periods", &[K::Sine]);
/// Handwheel rate of ramps and steers (deg/s).
pub const HANDWHEEL_RATE_DEG_S: Parameter = parameter!(
    handwheel_rate_deg_s,
    "deg/s",
    Allowed::AboveUpTo(0.0, 10_000.0),
    720.0,
    "handwheel rate of a ramp or steer",
    &[K::SlowlyIncreasingSteer, K::StepSteer, K::Fishhook],
    &[(K::SlowlyIncreasingSteer, 13.5), (K::StepSteer, 500.0)]
);
/// Dwell (s): the sine with dwell's, or a fixed-dwell fishhook's.
pub const DWELL_S: Parameter = parameter!(
    dwell_s,
    "s",
    Allowed::Between(0.0, 60.0),
    0.25,
    "dwell of the sine with dwell, or of a fixed-dwell fishhook",
    &[K::SineWithDwell, K::Fishhook],
    &[(K::SineWithDwell, 0.5)]
);
/// The fishhook's roll-rate trigger of the reversal (deg/s).
pub const ROLL_RATE_TRIGGER_DEG_S: Parameter = parameter!(
    roll_rate_trigger_deg_s,
    "deg/s",
    Allowed::Between(0.0, 100.0),
    ROLL_RATE_TRIGGER_DEFAULT_DEG_S,
    "roll rate at which the fishhook reverses",
    &[K::Fishhook]
);
/// The fishhook's hold at −A (s).
pub const HOLD_S: Parameter =
    parameter!(hold_s, "s", Allowed::Between(0.0, 3600.0), 3.0, "the fishhook's hold at -A", &[K::Fishhook]);
/// The double lane change's pause between its periods (s).
pub const PAUSE_S: Parameter = parameter!(
    pause_s,
    "s",
    Allowed::Between(0.0, 3600.0),
    1.0,
    "the double lane change's pause between its periods",
    &[K::DoubleLaneChange]
);

/// Every kind: a speed program goes with any steering input.
const EVERY: &[ManoeuvreKind] = &ManoeuvreKind::ALL;

/// When a coast releases the throttle or a brake begins (s): by default where the
/// steering input starts (1 s, case 2's 1.5 s, a timed kind's `start_s`, a table's 0), and
/// for the ISO 3888 lane changes where the car reaches gate 1.
pub const SPEED_START_S: Parameter = parameter!(
    speed_start_s,
    "s",
    Allowed::Between(0.0, 3600.0),
    1.0,
    "when the throttle is released (speed = coast) or braking begins (brake)",
    EVERY,
    &[(K::Case2, 1.5), (K::Table, 0.0), (K::BrakingInTurn, 5.0)]
);

/// The default of `speed_start_s` in words, for the registry.
pub const SPEED_START_DEFAULT: &str =
    "the steering input's start: 1 (1.5 for case2, start_s for the timed kinds, 0 for table); for iso3888_1 and iso3888_2 when the car reaches gate 1; 5 for braking_in_turn";
/// The braking demand (g).
pub const BRAKE_DECEL_G: Parameter = parameter!(
    brake_decel_g,
    "g",
    Allowed::Between(0.0, 3.0),
    0.5,
    "braking demand as a deceleration of the whole vehicle (speed = brake)",
    EVERY
);
/// The braking demand's ramp (s).
pub const BRAKE_RAMP_S: Parameter = parameter!(
    brake_ramp_s,
    "s",
    Allowed::Between(0.0, 60.0),
    0.2,
    "time for the braking demand to reach full (speed = brake; 0 is a step)",
    EVERY
);
/// The speed controller's proportional gain (1/s).
pub const HOLD_GAIN_PER_S: Parameter = parameter!(
    hold_gain_per_s,
    "1/s",
    Allowed::Between(0.0, 100.0),
    2.0,
    "speed controller: drive force per unit mass per unit speed error (speed = hold)",
    EVERY
);
/// The speed controller's integral gain (1/s²).
pub const HOLD_INTEGRAL_GAIN_PER_S2: Parameter = parameter!(
    hold_integral_gain_per_s2,
    "1/s^2",
    Allowed::Between(0.0, 100.0),
    0.5,
    "speed controller: integral gain on the speed error (speed = hold)",
    EVERY
);

/// The speed program's parameters, and the modes that read each.
pub const SPEED_PARAMETERS: [(Parameter, &[SpeedMode]); 5] = [
    (SPEED_START_S, &[SpeedMode::Coast, SpeedMode::Brake]),
    (BRAKE_DECEL_G, &[SpeedMode::Brake]),
    (BRAKE_RAMP_S, &[SpeedMode::Brake]),
    (HOLD_GAIN_PER_S, &[SpeedMode::Hold]),
    (HOLD_INTEGRAL_GAIN_PER_S2, &[SpeedMode::Hold]),
];

/// The closed-loop kinds' driver, in [`driver::SETTINGS`] order.
pub const DRIVER_PARAMETERS: [Parameter; 7] = [
    driver_parameter!(0, preview_time_s),
    driver_parameter!(1, driver_gain),
    driver_parameter!(2, lead_time_s),
    driver_parameter!(3, steer_lag_s),
    driver_parameter!(4, handwheel_rate_limit_deg_s),
    driver_parameter!(5, handwheel_limit_deg),
    driver_parameter!(6, reaction_delay_s),
];

/// Every numeric manoeuvre parameter, in the order of the spec's fields.
pub static PARAMETERS: [Parameter; 22] = [
    START_S,
    DURATION_S,
    RADIUS_M,
    FREQUENCY_HZ,
    CYCLES,
    HANDWHEEL_RATE_DEG_S,
    DWELL_S,
    ROLL_RATE_TRIGGER_DEG_S,
    HOLD_S,
    PAUSE_S,
    DRIVER_PARAMETERS[0],
    DRIVER_PARAMETERS[1],
    DRIVER_PARAMETERS[2],
    DRIVER_PARAMETERS[3],
    DRIVER_PARAMETERS[4],
    DRIVER_PARAMETERS[5],
    DRIVER_PARAMETERS[6],
    SPEED_START_S,
    BRAKE_DECEL_G,
    BRAKE_RAMP_S,
    HOLD_GAIN_PER_S,
    HOLD_INTEGRAL_GAIN_PER_S2,
];

/// The numeric manoeuvre parameter `key` (`dwell_s`).
pub fn parameter(key: &str) -> Option<&'static Parameter> {
    PARAMETERS.iter().find(|p| p.key() == key)
}

/// Peak road-wheel angle of the input (deg), positive to the left.
pub const AMPLITUDE_DEG: Quantity = Quantity {
    key: "amplitude_deg",
    unit: "deg",
    doc: "peak road-wheel angle, positive to the left (cases: their calibrated values)",
    allowed: Allowed::Between(-90.0, 90.0),
};
/// The amplitude as a handwheel angle (deg).
pub const HANDWHEEL_AMPLITUDE_DEG: Quantity = Quantity {
    key: "handwheel_amplitude_deg",
    unit: "deg",
    doc: "the amplitude as a handwheel angle, divided by the steering ratio",
    allowed: Allowed::Between(-1440.0, 1440.0),
};
/// The amplitude as a multiple of the vehicle's δ_0.3g (handwheel).
pub const AMPLITUDE_X_DELTA03G: Quantity = Quantity {
    key: "amplitude_x_delta03g",
    unit: "1",
    doc: "the amplitude as a multiple of the vehicle's delta_0.3g (handwheel)",
    allowed: Allowed::Between(-100.0, 100.0),
};

/// What resolving a manoeuvre needs to know of the vehicle: its steering ratio, its
/// δ_0.3g (handwheel deg), computed only if an amplitude is a multiple of it, and the
/// road-wheel angle (deg) that holds a steady circle of a radius (m) at the run's speed,
/// computed only for braking in a turn.
pub struct Steering<'a> {
    /// Handwheel angle per road-wheel angle.
    pub ratio: f64,
    /// The vehicle's δ_0.3g (handwheel deg).
    pub delta03g_deg: &'a dyn Fn() -> Result<f64, crate::scenario::error::Delta03gError>,
    /// The steady steer (road-wheel deg) of a circle of the radius given (m), or why
    /// there is none.
    pub circle_deg: &'a dyn Fn(f64) -> Result<f64, String>,
}

impl Steering<'_> {
    /// A steering context that must not need δ_0.3g or a steady circle (it reports an
    /// error if asked).
    pub fn without_delta03g(ratio: f64) -> Steering<'static> {
        Steering {
            ratio,
            delta03g_deg: &|| Err(crate::scenario::error::Delta03gError::Unavailable),
            circle_deg: &|_| Err("no vehicle to solve the steady circle of".to_string()),
        }
    }
}

/// The road-wheel angle (deg) of `vehicle`'s steady circle of `radius_m` at `speed_kmh`
/// (lateral acceleration v² / R), by the steady-turn solver of the dynamic model.
pub fn circle_steer_deg(
    vehicle: &crate::model::params::VehicleParams,
    speed_kmh: f64,
    radius_m: f64,
) -> Result<f64, String> {
    use crate::model::turn::{steady_turn, Condition};
    let v = speed_kmh / 3.6;
    let ay = v * v / radius_m;
    match steady_turn(vehicle, speed_kmh, Condition::LateralAcceleration { ay_m_per_s2: ay }) {
        Some(turn) => Ok(turn.delta_rad.to_degrees()),
        None => Err(format!(
            "no steady circle of {radius_m} m at {speed_kmh} km/h ({:.2} g): past the tyres' limit",
            ay / vehicle.gravity_m_per_s2
        )),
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
    /// Braking in a turn: the steady circle's radius (m); default 100.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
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
    #[doc = concat!("The fishhook's roll-rate trigger (deg/s); default ", roll_rate_trigger_default_deg_s!(), ".")]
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
    /// How forward speed evolves: constant (default), coast, brake or hold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedMode>,
    /// When a coast releases the throttle or a brake begins (s); default 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_start_s: Option<f64>,
    /// Braking demand (g); default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brake_decel_g: Option<f64>,
    /// Time for the braking demand to reach full (s); default 0.2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub brake_ramp_s: Option<f64>,
    /// Speed controller's proportional gain (1/s); default 2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_gain_per_s: Option<f64>,
    /// Speed controller's integral gain (1/s²); default 0.5.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_integral_gain_per_s2: Option<f64>,
}

/// Collects every problem of a manoeuvre, keys prefixed (`manoeuvre.`).
struct Check {
    errors: Vec<FieldError>,
    prefix: String,
}

impl Check {
    /// `v` checked against `q`'s range, with `q`'s unit in the message.
    fn num(&mut self, q: &Quantity, v: f64) -> f64 {
        if !q.allowed.contains(v) {
            self.errors.push(FieldError::range(format!("{}{}", self.prefix, q.key), v, q.allowed_text()));
        }
        v
    }

    /// Parameter `p` of `spec`, or its default for `spec`'s kind, checked.
    fn param(&mut self, p: &Parameter, spec: &ManoeuvreSpec) -> f64 {
        self.num(&p.setting.quantity, p.value(spec))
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
            radius_m: None,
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
            speed: None,
            speed_start_s: None,
            brake_decel_g: None,
            brake_ramp_s: None,
            hold_gain_per_s: None,
            hold_integral_gain_per_s2: None,
        }
    }

    /// The optional parameters that are set, by name: the numeric ones in registry
    /// order, then the choices.
    pub fn set_parameters(&self) -> Vec<&'static str> {
        let numeric = PARAMETERS.iter().filter(|p| (p.setting.get)(self).is_some()).map(|p| p.key());
        let choices = [
            ("reversal", self.reversal.is_some()),
            ("table", self.table.is_some()),
            ("direction", self.direction.is_some()),
            ("speed", self.speed.is_some()),
        ];
        numeric.chain(choices.into_iter().filter_map(|(name, set)| set.then_some(name))).collect()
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

    /// The numeric parameter `p`, if set.
    pub fn parameter(&self, p: &Parameter) -> Option<f64> {
        (p.setting.get)(self)
    }

    /// Sets the numeric parameter `p` (unchecked: resolving checks it).
    pub fn set_parameter(&mut self, p: &Parameter, value: f64) {
        (p.setting.set)(self, value)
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

    /// The speed mode: as given, else `brake` for braking in a turn and `constant` for
    /// every other kind.
    pub fn speed_mode(&self) -> SpeedMode {
        match (self.speed, self.kind) {
            (Some(m), _) => m,
            (None, ManoeuvreKind::BrakingInTurn) => SpeedMode::Brake,
            (None, _) => SpeedMode::Constant,
        }
    }

    /// Errors for the speed program's parameters that none of `modes` reads (a braking
    /// demand does not apply to a coast), keys prefixed with `prefix`.
    pub fn check_speed_applicable(&self, modes: &[SpeedMode], prefix: &str) -> Vec<FieldError> {
        let mut c = Check { errors: Vec::new(), prefix: prefix.to_string() };
        for (p, reads) in &SPEED_PARAMETERS {
            if self.parameter(p).is_some() && !modes.iter().any(|m| reads.contains(m)) {
                let names: Vec<_> = reads.iter().map(|m| m.name()).collect();
                let asked: Vec<_> = modes.iter().map(|m| m.name()).collect();
                let message =
                    format!("applies to speed = {} only, not {}", names.join(" or "), asked.join(", "));
                c.fail(p.key(), message);
            }
        }
        c.errors
    }

    /// The speed program, each parameter checked against its range (all problems at
    /// once, keys prefixed with `prefix`); [`ManoeuvreSpec::check_speed_applicable`] checks
    /// that each one set is read.
    ///
    /// Where `speed_start_s` is not given, the program starts with the steering input (a
    /// timed kind's `start_s`) or, on an ISO 3888 track, when the car at its entry speed
    /// `speed_kmh` reaches gate 1.
    pub fn speed_program(&self, speed_kmh: f64, prefix: &str) -> Result<SpeedProgram, Vec<FieldError>> {
        let mut c = Check { errors: Vec::new(), prefix: prefix.to_string() };
        let mode = self.speed_mode();
        let start_s = match (self.speed_start_s, self.kind.standard()) {
            (None, Some(_)) => crate::model::course::ENTRY_X_M / (speed_kmh / 3.6),
            (None, None) if self.kind == ManoeuvreKind::BrakingInTurn => SPEED_START_S.value(self),
            // Checked with the steering input's parameters.
            (None, None) if TIMED.contains(&self.kind) => START_S.value(self),
            _ => c.param(&SPEED_START_S, self),
        };
        let program = SpeedProgram {
            mode,
            start_s,
            brake_decel_g: c.param(&BRAKE_DECEL_G, self),
            brake_ramp_s: c.param(&BRAKE_RAMP_S, self),
            hold_gain_per_s: c.param(&HOLD_GAIN_PER_S, self),
            hold_integral_gain_per_s2: c.param(&HOLD_INTEGRAL_GAIN_PER_S2, self),
        };
        match c.errors.is_empty() {
            true => Ok(program),
            false => Err(c.errors),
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
        if kind == ManoeuvreKind::BrakingInTurn {
            return self.circle_amplitude(c, steering);
        }
        if kind.standard().is_some() {
            self.refuse_amplitudes(c, "its driver steers");
            return 0.0;
        }
        let handwheel = if let Some(a) = self.amplitude_deg {
            return c.num(&AMPLITUDE_DEG, a);
        } else if let Some(h) = self.handwheel_amplitude_deg {
            c.num(&HANDWHEEL_AMPLITUDE_DEG, h)
        } else if let Some(x) = self.amplitude_x_delta03g {
            let x = c.num(&AMPLITUDE_X_DELTA03G, x);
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

    /// An error for each form of the amplitude that is given, for a kind whose steer is
    /// not an amplitude (`why`).
    fn refuse_amplitudes(&self, c: &mut Check, why: &str) {
        for (key, set) in [
            ("amplitude_deg", self.amplitude_deg.is_some()),
            ("handwheel_amplitude_deg", self.handwheel_amplitude_deg.is_some()),
            ("amplitude_x_delta03g", self.amplitude_x_delta03g.is_some()),
        ] {
            if set {
                c.fail(key, format!("does not apply to manoeuvre {}: {why}", self.kind));
            }
        }
    }

    /// Braking in a turn's steer: the steady circle's (deg), no amplitude being given.
    fn circle_amplitude(&self, c: &mut Check, steering: &Steering<'_>) -> f64 {
        self.refuse_amplitudes(c, "its steer holds the circle of radius_m");
        let radius = c.param(&RADIUS_M, self);
        match (steering.circle_deg)(radius) {
            Ok(deg) => deg,
            Err(e) => {
                c.fail("radius_m", e);
                0.0
            }
        }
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
        let start_s = c.param(&START_S, self);
        let duration_s = c.param(&DURATION_S, self);
        let frequency_hz = c.param(&FREQUENCY_HZ, self);
        let cycles = c.param(&CYCLES, self);
        let rate = c.param(&HANDWHEEL_RATE_DEG_S, self);
        Timing {
            start_s,
            duration_s,
            frequency_hz,
            cycles,
            rate_rad_s: (rate / ratio).to_radians(),
            dwell_s: c.param(&DWELL_S, self),
            trigger_rad_s: c.param(&ROLL_RATE_TRIGGER_DEG_S, self).to_radians(),
            hold_s: c.param(&HOLD_S, self),
            pause_s: c.param(&PAUSE_S, self),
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
            ManoeuvreKind::BrakingInTurn => Manoeuvre::BrakingInTurn {
                start_s,
                duration_s: t.duration_s,
                amplitude_rad: a,
                radius_m: RADIUS_M.value(self),
            },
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
        let mut driver = DriverParams::default();
        for (p, d) in DRIVER_PARAMETERS.iter().zip(&driver::SETTINGS) {
            (d.set)(&mut driver, c.param(p, self));
        }
        Manoeuvre::ClosedLoop {
            target: Target::Track { standard, left_first: self.direction != Some(Direction::Right) },
            driver,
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

/// What each kind reads, from the parameter registry (here, beside it, so that the kinds
/// need nothing of this module).
impl ManoeuvreKind {
    /// The optional parameters this kind reads (besides the amplitude, which every kind
    /// takes as `amplitude_deg`, `handwheel_amplitude_deg` or `amplitude_x_delta03g`): the
    /// numeric ones of the registry that apply to it, then its choices.
    pub fn parameters(self) -> Vec<&'static str> {
        let numeric = PARAMETERS.iter().filter(|p| p.applies_to(self)).map(|p| p.key());
        let choices: &[&str] = match self {
            ManoeuvreKind::Iso3888_1 | ManoeuvreKind::Iso3888_2 => &["direction"],
            ManoeuvreKind::Table => &["table"],
            ManoeuvreKind::Fishhook => &["reversal"],
            _ => &[],
        };
        // Every kind takes a speed program.
        numeric.chain(choices.iter().copied()).chain(["speed"]).collect()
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
        assert_eq!(
            m,
            Manoeuvre::Case2 { amplitude_rad: super::super::kind::CASE2_AMPLITUDE_DEG.to_radians() }
        );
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
