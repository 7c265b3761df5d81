//! One run as a user asks for it on the command line or from Python: the steering input,
//! the vehicle and its changes, the closed-loop driver and the integrator, with the
//! command line's defaults, turned into the scenario layer's [`RunRequest`].

use super::{choice, name_of, name_of_some, named, named_one};
use crate::integrate::{Integrator, Method};
use crate::model::speed::SpeedMode;
use crate::model::vehicle::{Kernel, Kinematics};
use crate::scenario::{Direction, ManoeuvreKind, ManoeuvreSpec, ReversalKind, RunRequest};
use crate::sim::settings::{DEFAULT_SPEED_KMH, DEFAULT_T_END_S};
use crate::sim::{SimConfig, DEFAULT_DT_S, DEFAULT_H_MAX_S, DEFAULT_RTOL};
use clap::Args;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `--height-m`, `--friction-scale` and `--set`: the same on every command that takes a
/// vehicle.
#[derive(Debug, Clone, Default, PartialEq, Args, Deserialize, Serialize)]
#[serde(default)]
pub struct VehicleTweaks {
    /// Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan].
    #[arg(long)]
    pub height_m: Option<f64>,
    /// Peak-friction scale of the tyre (λμ) [default 1].
    #[arg(long)]
    pub friction_scale: Option<f64>,
    /// Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g.
    /// --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them).
    #[arg(long = "set", value_name = "PARAM=VALUE", value_parser = parse_set)]
    #[serde(deserialize_with = "settings_of_map", serialize_with = "map_of_settings")]
    pub set: Vec<(String, f64)>,
}

impl VehicleTweaks {
    /// The vehicles of `references` (the one rule: none → paper_sedan, `all` → the
    /// library), library names or files, with these changes applied.
    pub fn vehicles(
        &self,
        references: &[String],
    ) -> Result<Vec<crate::scenario::vehicles::NamedVehicle>, crate::scenario::Error> {
        let mut v = crate::scenario::vehicles::resolve_all(references, std::path::Path::new("."))?;
        crate::scenario::vehicles::set_on_all(&mut v, &self.overrides())?;
        Ok(v)
    }

    /// The changes as (parameter path, value), in the order given.
    pub fn overrides(&self) -> Vec<(String, f64)> {
        let mut overrides = Vec::new();
        if let Some(h) = self.height_m {
            overrides.push(("height_m".to_string(), h));
        }
        if let Some(f) = self.friction_scale {
            overrides.push(("friction_scale".to_string(), f));
        }
        overrides.extend(self.set.iter().cloned());
        overrides
    }
}

/// `PARAM=VALUE` of `--set`.
fn parse_set(kv: &str) -> Result<(String, f64), String> {
    let (k, v) = kv.split_once('=').ok_or_else(|| format!("{kv}: expected PARAM=VALUE"))?;
    let v: f64 = v.trim().parse().map_err(|_| format!("{kv}: `{v}` is not a number"))?;
    Ok((k.trim().to_string(), v))
}

/// `set={"height_m": 0.6, ...}` of the Python keywords: the pairs in the order given, each
/// value a number or a number's text.
fn settings_of_map<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<(String, f64)>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Number {
        Value(f64),
        Text(String),
    }
    struct Pairs;
    impl<'de> serde::de::Visitor<'de> for Pairs {
        type Value = Vec<(String, f64)>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a mapping of parameter names to numbers")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut pairs = Vec::new();
            while let Some((key, value)) = map.next_entry::<String, Number>()? {
                let value = match value {
                    Number::Value(v) => v,
                    Number::Text(t) => t
                        .trim()
                        .parse()
                        .map_err(|_| serde::de::Error::custom(format!("{key}={t}: `{t}` is not a number")))?,
                };
                pairs.push((key, value));
            }
            Ok(pairs)
        }
    }
    d.deserialize_map(Pairs)
}

/// The pairs of `--set` as the mapping [`settings_of_map`] reads, in the order given.
fn map_of_settings<S: serde::Serializer>(pairs: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeMap;
    let mut map = s.serialize_map(Some(pairs.len()))?;
    for (key, value) in pairs {
        map.serialize_entry(key, value)?;
    }
    map.end()
}

/// The closed-loop driver of the ISO 3888 manoeuvres (defaults in `rollsweep params`).
#[derive(Debug, Clone, Default, PartialEq, Args, Deserialize, Serialize)]
#[serde(default)]
pub struct DriverOptions {
    /// ISO 3888: the first lane change's direction [default: left].
    #[arg(long, value_parser = choice::<Direction>())]
    #[serde(deserialize_with = "named", serialize_with = "name_of_some")]
    pub direction: Option<Direction>,
    /// ISO 3888 driver: preview time (s) [default: 0.45].
    #[arg(long)]
    pub preview_time_s: Option<f64>,
    /// ISO 3888 driver: gain on the steady-turn preview gain [default: 1].
    #[arg(long)]
    pub driver_gain: Option<f64>,
    /// ISO 3888 driver: lead time on the preview error (s) [default: 0.2].
    #[arg(long)]
    pub lead_time_s: Option<f64>,
    /// ISO 3888 driver: steering lag (s) [default: 0.05].
    #[arg(long)]
    pub steer_lag_s: Option<f64>,
    /// ISO 3888 driver: largest handwheel rate (deg/s) [default: 1000].
    #[arg(long)]
    pub handwheel_rate_limit_deg_s: Option<f64>,
    /// ISO 3888 driver: largest handwheel angle (deg) [default: 540].
    #[arg(long)]
    pub handwheel_limit_deg: Option<f64>,
    /// ISO 3888 driver: reaction delay (s) [default: 0].
    #[arg(long)]
    pub reaction_delay_s: Option<f64>,
}

impl DriverOptions {
    /// Writes the flags given into `spec`.
    pub fn apply(&self, spec: &mut ManoeuvreSpec) {
        spec.direction = self.direction;
        spec.preview_time_s = self.preview_time_s;
        spec.driver_gain = self.driver_gain;
        spec.lead_time_s = self.lead_time_s;
        spec.steer_lag_s = self.steer_lag_s;
        spec.handwheel_rate_limit_deg_s = self.handwheel_rate_limit_deg_s;
        spec.handwheel_limit_deg = self.handwheel_limit_deg;
        spec.reaction_delay_s = self.reaction_delay_s;
    }
}

/// One run as its flags (or keywords) describe it; shared by every command that runs
/// simulations.
#[derive(Debug, Clone, PartialEq, Args, Deserialize, Serialize)]
#[serde(default)]
pub struct RunOptions {
    /// The paper's steering case (1, 2: J-turns; 3: sine); default 1.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3), conflicts_with = "manoeuvre")]
    pub case: Option<u8>,
    /// The steering input (case1, case2 and case3 are the same as --case 1, 2 and 3).
    #[arg(long, value_parser = choice::<ManoeuvreKind>())]
    #[serde(deserialize_with = "named", serialize_with = "name_of_some")]
    pub manoeuvre: Option<ManoeuvreKind>,
    /// Peak road-wheel angle (deg, positive = left). Cases default to their calibrated values.
    #[arg(long)]
    pub amplitude_deg: Option<f64>,
    /// Start of the ramp or sine (s) [default 1].
    #[arg(long)]
    pub start_s: Option<f64>,
    /// Ramp duration (s) [default 1].
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Sine frequency (Hz) [default 0.5].
    #[arg(long)]
    pub frequency_hz: Option<f64>,
    /// Number of sine periods [default 1].
    #[arg(long)]
    pub cycles: Option<f64>,
    /// CSV steering table for --manoeuvre table (columns t_s, delta_deg).
    #[arg(long)]
    pub table: Option<PathBuf>,
    /// The amplitude as a handwheel angle (deg), instead of --amplitude-deg.
    #[arg(long)]
    pub handwheel_amplitude_deg: Option<f64>,
    /// The amplitude as a multiple of the vehicle's δ_0.3g (e.g. 6.5, the NHTSA default).
    #[arg(long)]
    pub amplitude_x_delta03g: Option<f64>,
    /// Handwheel rate of a ramp or steer (deg/s).
    #[arg(long)]
    pub handwheel_rate_deg_s: Option<f64>,
    /// Dwell (s): of the sine with dwell, or of a fixed-dwell fishhook.
    #[arg(long)]
    pub dwell_s: Option<f64>,
    /// How the fishhook reverses [default: roll-rate].
    #[arg(long, value_parser = choice::<ReversalKind>())]
    #[serde(deserialize_with = "named", serialize_with = "name_of_some")]
    pub reversal: Option<ReversalKind>,
    /// The fishhook's roll-rate trigger (deg/s); its help states the default.
    #[arg(long, help = concat!(
        "The fishhook's roll-rate trigger (deg/s) [default: ",
        crate::scenario::kind::roll_rate_trigger_default_deg_s!(),
        "]"
    ))]
    pub roll_rate_trigger_deg_s: Option<f64>,
    /// The fishhook's hold at −A (s) [default: 3].
    #[arg(long)]
    pub hold_s: Option<f64>,
    /// The double lane change's pause (s) [default: 1].
    #[arg(long)]
    pub pause_s: Option<f64>,
    /// How forward speed evolves [default: constant].
    #[arg(long, value_parser = choice::<SpeedMode>())]
    #[serde(deserialize_with = "named", serialize_with = "name_of_some")]
    pub speed: Option<SpeedMode>,
    /// When a coast releases the throttle or a brake begins (s) [default: 1].
    #[arg(long)]
    pub speed_start_s: Option<f64>,
    /// Braking demand, as a deceleration of the whole vehicle (g) [default: 0.5].
    #[arg(long)]
    pub brake_decel_g: Option<f64>,
    /// Time for the braking demand to reach full (s) [default: 0.2].
    #[arg(long)]
    pub brake_ramp_s: Option<f64>,
    /// Speed controller's proportional gain (1/s) [default: 2].
    #[arg(long)]
    pub hold_gain_per_s: Option<f64>,
    /// Speed controller's integral gain (1/s²) [default: 0.5].
    #[arg(long)]
    pub hold_integral_gain_per_s2: Option<f64>,
    /// Air density for the aerodynamic drag, where speed is a state (kg/m³).
    #[arg(long, default_value_t = crate::model::vehicle::DEFAULT_AIR_DENSITY_KG_M3)]
    pub air_density_kg_m3: f64,
    /// The ISO 3888 driver.
    #[command(flatten)]
    #[serde(flatten)]
    pub driver: DriverOptions,
    /// The vehicle: paper_sedan (default), ford_escort, bmw_320i, vw_vanagon, paper_sedan_mf61, vw_vanagon_mf52, or a .toml file.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Forward speed (km/h).
    #[arg(long, default_value_t = DEFAULT_SPEED_KMH)]
    pub speed_kmh: f64,
    /// Lateral kinematics.
    #[arg(long, value_parser = choice::<Kinematics>(), default_value = "body")]
    #[serde(deserialize_with = "named_one", serialize_with = "name_of")]
    pub kinematics: Kinematics,
    /// How the tyres are evaluated.
    #[arg(long, value_parser = choice::<Kernel>(), default_value = "simd")]
    #[serde(deserialize_with = "named_one", serialize_with = "name_of")]
    pub kernel: Kernel,
    /// Changes to the vehicle.
    #[command(flatten)]
    #[serde(flatten)]
    pub tweaks: VehicleTweaks,
    /// Integration method [default: dopri5; rk4 if --dt-s is given].
    #[arg(long, value_parser = choice::<Integrator>())]
    #[serde(deserialize_with = "named", serialize_with = "name_of_some")]
    pub integrator: Option<Integrator>,
    /// RK4 step (s) [default: 0.005].
    #[arg(long)]
    pub dt_s: Option<f64>,
    /// Dormand–Prince relative tolerance.
    #[arg(long, default_value_t = DEFAULT_RTOL)]
    pub rtol: f64,
    /// Dormand–Prince largest step (s).
    #[arg(long, default_value_t = DEFAULT_H_MAX_S)]
    pub h_max_s: f64,
    /// Simulated duration (s).
    #[arg(long, default_value_t = DEFAULT_T_END_S)]
    pub t_end_s: f64,
    /// Keep integrating after rollover (the model is not valid past it).
    #[arg(long)]
    pub continue_after_rollover: bool,
}

impl Default for RunOptions {
    /// The command line's defaults.
    fn default() -> Self {
        super::defaults()
    }
}

impl RunOptions {
    /// The run these flags ask for, unchecked (the library checks it).
    pub fn request(&self, trace_rate_hz: Option<f64>) -> super::Result<RunRequest> {
        use super::Error;
        if let Some(c) = self.case.filter(|c| !(1..=3).contains(c)) {
            return Err(Error::Case(c));
        }
        if self.case.is_some() && self.manoeuvre.is_some() {
            return Err(Error::CaseAndManoeuvre);
        }
        let kind = match (self.case, self.manoeuvre) {
            (Some(2), _) => ManoeuvreKind::Case2,
            (Some(3), _) => ManoeuvreKind::Case3,
            (_, Some(kind)) => kind,
            _ => ManoeuvreKind::Case1,
        };
        let mut manoeuvre = ManoeuvreSpec {
            kind,
            amplitude_deg: self.amplitude_deg,
            handwheel_amplitude_deg: self.handwheel_amplitude_deg,
            amplitude_x_delta03g: self.amplitude_x_delta03g,
            start_s: self.start_s,
            duration_s: self.duration_s,
            frequency_hz: self.frequency_hz,
            cycles: self.cycles,
            handwheel_rate_deg_s: self.handwheel_rate_deg_s,
            dwell_s: self.dwell_s,
            reversal: self.reversal,
            roll_rate_trigger_deg_s: self.roll_rate_trigger_deg_s,
            hold_s: self.hold_s,
            pause_s: self.pause_s,
            speed: self.speed,
            speed_start_s: self.speed_start_s,
            brake_decel_g: self.brake_decel_g,
            brake_ramp_s: self.brake_ramp_s,
            hold_gain_per_s: self.hold_gain_per_s,
            hold_integral_gain_per_s2: self.hold_integral_gain_per_s2,
            table: self.table.as_ref().map(|p| p.display().to_string()),
            ..ManoeuvreSpec::of_kind(kind)
        };
        self.driver.apply(&mut manoeuvre);
        let mut overrides = Vec::new();
        for (key, value) in self.tweaks.overrides() {
            let name = key.strip_prefix("manoeuvre.").unwrap_or(&key);
            match (name, crate::scenario::manoeuvre::parameter(name)) {
                (_, Some(p)) => manoeuvre.set_parameter(p, value),
                ("amplitude_deg", _) => manoeuvre.set_amplitude(Some(value), None, None),
                ("handwheel_amplitude_deg", _) => manoeuvre.set_amplitude(None, Some(value), None),
                ("amplitude_x_delta03g", _) => manoeuvre.set_amplitude(None, None, Some(value)),
                _ => overrides.push((key, value)),
            }
        }
        let integrator =
            self.integrator.unwrap_or(if self.dt_s.is_some() { Integrator::Rk4 } else { Integrator::Dopri5 });
        let method = match integrator {
            Integrator::Rk4 => Method::Rk4 { dt_s: self.dt_s.unwrap_or(DEFAULT_DT_S) },
            Integrator::Dopri5 => {
                if self.dt_s.is_some() {
                    return Err(Error::StepWithDopri5);
                }
                Method::Dopri5 { rtol: self.rtol, h_max_s: self.h_max_s }
            }
        };
        Ok(RunRequest {
            vehicle: self.vehicle.clone(),
            manoeuvre,
            speed_kmh: self.speed_kmh,
            overrides,
            config: SimConfig {
                t_end_s: self.t_end_s,
                method,
                kinematics: self.kinematics,
                stop_at_rollover: !self.continue_after_rollover,
                trace_rate_hz,
                kernel: self.kernel,
                speed: crate::model::speed::SpeedProgram::CONSTANT,
                air_density_kg_m3: self.air_density_kg_m3,
            },
        })
    }
}
