//! Swept parameters, their values, and the mapping from a run index to the values of
//! every axis. Nothing is materialised per run: run i is decoded from i on demand.

use crate::model::params::{self, Field};
use crate::model::quantity::{Allowed, Quantity};
use crate::model::speed::SpeedMode;
use crate::model::vehicle::Kinematics;
use crate::scenario::ManoeuvreKind;
use crate::stats::design::{Block, Design};
use crate::stats::distribution::Distribution;
use serde::Serialize;
use std::fmt;

/// A parameter an axis can sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Param {
    /// Forward speed (km/h).
    SpeedKmh,
    /// Manoeuvre amplitude (road-wheel deg).
    AmplitudeDeg,
    /// Manoeuvre amplitude as a handwheel angle (deg).
    HandwheelAmplitudeDeg,
    /// Manoeuvre amplitude as a multiple of the vehicle's δ_0.3g.
    AmplitudeXDelta03g,
    /// Manoeuvre kind (categorical).
    Manoeuvre,
    /// Lateral kinematics (categorical).
    Kinematics,
    /// The speed program's mode, `manoeuvre.speed` (categorical).
    SpeedMode,
    /// A numeric manoeuvre parameter (`manoeuvre.start_s`, `manoeuvre.dwell_s`, ...).
    ManoeuvreParam(&'static Parameter),
    /// RK4 step (s).
    DtS,
    /// Dormand–Prince relative tolerance.
    Rtol,
    /// Simulated duration (s).
    TEndS,
    /// A vehicle parameter.
    VehicleParam(&'static Field),
    /// The vehicle (categorical: a library name or a vehicle file).
    Vehicle,
    /// The tyre of one axle or both (categorical: `paper`, the 1987 formula, or a
    /// property file).
    Tyre(Axles),
}

/// Which axles a tyre axis sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axles {
    /// The front wheels (`tyre_front`).
    Front,
    /// The rear wheels (`tyre_rear`).
    Rear,
    /// All four wheels (`tyres`).
    Both,
}

impl Axles {
    /// The parameter's path.
    pub fn path(self) -> &'static str {
        match self {
            Axles::Front => "tyre_front",
            Axles::Rear => "tyre_rear",
            Axles::Both => "tyres",
        }
    }

    /// Whether it sets the front wheels, and the rear.
    pub fn sets(self) -> (bool, bool) {
        (self != Axles::Rear, self != Axles::Front)
    }
}

/// The value of a tyre axis that names the 1987 formula.
pub const PAPER_TYRE: &str = "paper";

use crate::scenario::manoeuvre::{
    self, Parameter, AMPLITUDE_DEG, AMPLITUDE_X_DELTA03G, HANDWHEEL_AMPLITUDE_DEG,
};
use crate::sim::settings;

/// The run-level paths that are not a manoeuvre parameter, in the order messages list them.
const RUN_PATHS: [&str; 14] = [
    "speed_kmh",
    "amplitude_deg",
    "handwheel_amplitude_deg",
    "amplitude_x_delta03g",
    "manoeuvre",
    "kinematics",
    "manoeuvre.speed",
    "vehicle",
    "tyres",
    "tyre_front",
    "tyre_rear",
    "dt_s",
    "rtol",
    "t_end_s",
];

impl Param {
    /// Looks up a parameter path as written in a spec.
    pub fn parse(path: &str) -> Option<Param> {
        Some(match path {
            "speed_kmh" => Param::SpeedKmh,
            "amplitude_deg" => Param::AmplitudeDeg,
            "handwheel_amplitude_deg" => Param::HandwheelAmplitudeDeg,
            "amplitude_x_delta03g" => Param::AmplitudeXDelta03g,
            "manoeuvre" => Param::Manoeuvre,
            "kinematics" => Param::Kinematics,
            "manoeuvre.speed" => Param::SpeedMode,
            "dt_s" => Param::DtS,
            "rtol" => Param::Rtol,
            "t_end_s" => Param::TEndS,
            "vehicle" => Param::Vehicle,
            "tyre_front" => Param::Tyre(Axles::Front),
            "tyre_rear" => Param::Tyre(Axles::Rear),
            "tyres" => Param::Tyre(Axles::Both),
            _ => {
                if let Some(p) = path.strip_prefix("manoeuvre.") {
                    Param::ManoeuvreParam(manoeuvre::parameter(p)?)
                } else {
                    Param::VehicleParam(params::field(path)?)
                }
            }
        })
    }

    /// The run-level parameter paths a spec may name: every path but the vehicle's.
    pub fn run_paths() -> Vec<String> {
        let mut v: Vec<String> = RUN_PATHS.map(String::from).to_vec();
        v.extend(manoeuvre::PARAMETERS.iter().map(|p| format!("manoeuvre.{}", p.key())));
        v
    }

    /// Every parameter path a spec may name, vehicle parameters last.
    pub fn all_paths() -> Vec<String> {
        let mut v = Self::run_paths();
        v.extend(params::FIELDS.iter().map(|f| f.name.to_string()));
        v
    }

    /// What to say of `name`, which is not a parameter: the nearest one where it is
    /// close, and the names allowed (`numeric`: only those a search can vary).
    pub fn unknown(name: &str, numeric: bool) -> String {
        let all = Self::all_paths();
        let nearest = super::locate::nearest(&[name], all.iter().map(String::as_str));
        let mut listed: Vec<String> = Self::run_paths()
            .into_iter()
            .filter(|p| Param::parse(p).is_some_and(|p| !numeric || !p.is_categorical()))
            .collect();
        listed.push("or a vehicle parameter (`rollsweep params`)".into());
        let hint = nearest.map(|n| format!(": did you mean `{n}`?")).unwrap_or_default();
        format!("`{name}` is not a parameter{hint} (allowed: {})", listed.join(", "))
    }

    /// The path as written in a spec.
    pub fn path(&self) -> String {
        match self {
            Param::SpeedKmh => "speed_kmh".into(),
            Param::AmplitudeDeg => "amplitude_deg".into(),
            Param::HandwheelAmplitudeDeg => "handwheel_amplitude_deg".into(),
            Param::AmplitudeXDelta03g => "amplitude_x_delta03g".into(),
            Param::Manoeuvre => "manoeuvre".into(),
            Param::Kinematics => "kinematics".into(),
            Param::SpeedMode => "manoeuvre.speed".into(),
            Param::ManoeuvreParam(p) => format!("manoeuvre.{}", p.key()),
            Param::DtS => "dt_s".into(),
            Param::Rtol => "rtol".into(),
            Param::TEndS => "t_end_s".into(),
            Param::VehicleParam(f) => f.name.into(),
            Param::Vehicle => "vehicle".into(),
            Param::Tyre(a) => a.path().into(),
        }
    }

    /// The output column: the path with dots as underscores (Spark reads dots as nesting).
    pub fn column(&self) -> String {
        self.path().replace('.', "_")
    }

    /// The registry's description of a numeric parameter (`None` for categorical ones).
    pub fn quantity(&self) -> Option<Quantity> {
        Some(match self {
            Param::SpeedKmh => settings::SPEED_KMH,
            Param::AmplitudeDeg => AMPLITUDE_DEG,
            Param::HandwheelAmplitudeDeg => HANDWHEEL_AMPLITUDE_DEG,
            Param::AmplitudeXDelta03g => AMPLITUDE_X_DELTA03G,
            Param::Manoeuvre | Param::Kinematics | Param::SpeedMode | Param::Vehicle | Param::Tyre(_) => {
                return None
            }
            Param::ManoeuvreParam(p) => p.setting.quantity,
            Param::DtS => settings::DT_S,
            Param::Rtol => settings::RTOL,
            Param::TEndS => settings::T_END_S,
            Param::VehicleParam(f) => f.quantity(),
        })
    }

    /// Unit for the column's metadata ("" for categorical).
    pub fn unit(&self) -> &'static str {
        self.quantity().map_or("", |q| q.unit)
    }

    /// The values a numeric parameter may take (`None` for categorical ones).
    pub fn allowed(&self) -> Option<Allowed> {
        self.quantity().map(|q| q.allowed)
    }

    /// Whether the parameter takes names rather than numbers.
    pub fn is_categorical(&self) -> bool {
        self.allowed().is_none()
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.path())
    }
}

/// The values of one axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Values {
    /// Numbers.
    Num(Vec<f64>),
    /// Manoeuvre kinds.
    Kind(Vec<ManoeuvreKind>),
    /// Kinematics.
    Kin(Vec<Kinematics>),
    /// Speed modes.
    Speed(Vec<SpeedMode>),
    /// Vehicles: their ids in the plan's vehicle list, with the references as written.
    Veh(Vec<(u32, String)>),
    /// Tyres: their ids in the plan's tyre list, with the references as written.
    Tyre(Vec<(u32, String)>),
}

impl Values {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Values::Num(v) => v.len(),
            Values::Kind(v) => v.len(),
            Values::Kin(v) => v.len(),
            Values::Speed(v) => v.len(),
            Values::Veh(v) => v.len(),
            Values::Tyre(v) => v.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The i-th value.
    pub fn get(&self, i: usize) -> Value {
        match self {
            Values::Num(v) => Value::Num(v[i]),
            Values::Kind(v) => Value::Kind(v[i]),
            Values::Kin(v) => Value::Kin(v[i]),
            Values::Speed(v) => Value::Speed(v[i]),
            Values::Veh(v) => Value::Veh(v[i].0),
            Values::Tyre(v) => Value::Tyre(v[i].0),
        }
    }

    /// The i-th value in words.
    pub fn describe(&self, i: usize) -> String {
        match self {
            Values::Veh(v) | Values::Tyre(v) => v[i].1.clone(),
            other => other.get(i).to_string(),
        }
    }
}

/// One value of a swept parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A manoeuvre kind.
    Kind(ManoeuvreKind),
    /// A kinematics choice.
    Kin(Kinematics),
    /// A speed mode.
    Speed(SpeedMode),
    /// A vehicle: its id in the plan's vehicle list.
    Veh(u32),
    /// A tyre: its id in the plan's tyre list.
    Tyre(u32),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(x) => write!(f, "{x}"),
            Value::Kind(k) => write!(f, "{}", k.name()),
            Value::Kin(k) => write!(f, "{}", k.name()),
            Value::Speed(m) => write!(f, "{}", m.name()),
            Value::Veh(i) => write!(f, "vehicle #{i}"),
            Value::Tyre(i) => write!(f, "tyre #{i}"),
        }
    }
}

pub use crate::model::units::{linspace, linspace_at, tidy};

/// `n` values `start + i·step`, i = 0…n−1, with n the most that stay ≤ `stop` (allowing
/// for rounding of a stop that falls on the grid). Each value from its index.
pub fn arange(start: f64, stop: f64, step: f64) -> Vec<f64> {
    let n = ((stop - start) / step * (1.0 + 1e-12) + 1e-9).floor() as usize + 1;
    (0..n).map(|i| tidy(start + i as f64 * step)).collect()
}

/// One swept parameter with its values.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter.
    pub param: Param,
    /// Its values.
    pub values: Values,
}

/// A dimension of a grid: one axis, or several zipped axes of equal length.
#[derive(Debug, Clone, PartialEq)]
pub struct Dim {
    /// The axes varying together.
    pub axes: Vec<Axis>,
}

impl Dim {
    /// Number of positions along this dimension.
    pub fn len(&self) -> usize {
        self.axes.first().map_or(1, |a| a.values.len())
    }

    /// Whether the dimension is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A sampled parameter: which one, and how its values are distributed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledParam {
    /// The parameter.
    #[serde(serialize_with = "param_path")]
    pub param: Param,
    /// Its distribution.
    #[serde(flatten)]
    pub distribution: Distribution,
}

fn param_path<S: serde::Serializer>(p: &Param, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&p.path())
}

/// A sampling design over parameters: row i is the design's point i, each coordinate
/// mapped through its parameter's distribution.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// The design on the unit cube.
    pub design: Design,
    /// The parameters, one per dimension of the design.
    pub params: Vec<SampledParam>,
}

impl Sample {
    /// The values of row `i` (< `design.len()`), and its Saltelli block.
    pub fn decode(&self, i: u64, out: &mut Vec<(Param, Value)>) -> Option<Block> {
        let mut unit = vec![0.0; self.params.len()];
        let block = self.design.point(i, &mut unit);
        out.clear();
        out.extend(
            self.params.iter().zip(unit).map(|(p, u)| (p.param, Value::Num(p.distribution.quantile(u)))),
        );
        block
    }
}

/// A Cartesian product of dimensions, the last varying fastest; or a sampling design.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Name, written into the `grid` column.
    pub name: String,
    /// Dimensions, outermost first (none for a sample).
    pub dims: Vec<Dim>,
    /// The sampling design whose points are the rows, instead of dimensions.
    pub sample: Option<Sample>,
}

impl Grid {
    /// Number of runs (1 for a grid without axes), saturating at `u64::MAX`.
    pub fn len(&self) -> u64 {
        if let Some(s) = &self.sample {
            return s.design.len();
        }
        self.dims.iter().fold(1u64, |n, d| n.saturating_mul(d.len() as u64))
    }

    /// Whether the grid has no runs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of every axis (or sampled parameter) at local index `i` (< `len()`), in
    /// axis order, and the row's Saltelli block if it has one.
    pub fn decode(&self, mut i: u64, out: &mut Vec<(Param, Value)>) -> Option<Block> {
        if let Some(s) = &self.sample {
            return s.decode(i, out);
        }
        out.clear();
        let mut pos = vec![0usize; self.dims.len()];
        for (d, dim) in self.dims.iter().enumerate().rev() {
            let n = dim.len() as u64;
            pos[d] = (i % n) as usize;
            i /= n;
        }
        for (d, dim) in self.dims.iter().enumerate() {
            for axis in &dim.axes {
                out.push((axis.param, axis.values.get(pos[d])));
            }
        }
        None
    }

    /// Every axis of the grid, outermost first.
    pub fn axes(&self) -> impl Iterator<Item = &Axis> {
        self.dims.iter().flat_map(|d| d.axes.iter())
    }

    /// Every parameter the grid varies: its axes', or its sample's.
    pub fn varied(&self) -> Vec<Param> {
        let sampled = self.sample.iter().flat_map(|s| s.params.iter().map(|p| p.param));
        self.axes().map(|a| a.param).chain(sampled).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn arange_computes_each_value_from_its_index() {
        let v = arange(0.55, 0.65, 0.02);
        assert_eq!(v, [0.55, 0.57, 0.59, 0.61, 0.63, 0.65]);
        assert_eq!(arange(60.0, 85.0, 5.0), [60.0, 65.0, 70.0, 75.0, 80.0, 85.0]);
        assert_eq!(arange(0.0, 1.0, 0.3), [0.0, 0.3, 0.6, 0.9]);
        // A million steps of 0.1: no drift, as each value comes from its index.
        assert_eq!(*arange(0.0, 100_000.0, 0.1).last().unwrap(), 100_000.0);
        // 0.1 + 0.2 style rounding of the stop must not drop the last value.
        assert_eq!(arange(0.1, 0.7, 0.1).len(), 7);
    }

    #[test]
    fn linspace_hits_both_ends() {
        assert_eq!(linspace(1.0, 2.0, 3), [1.0, 1.5, 2.0]);
        assert_eq!(linspace(1.0, 2.0, 1), [1.0]);
        assert_eq!(*linspace(0.1, 0.7, 7).last().unwrap(), 0.7);
    }

    #[test]
    fn an_unknown_parameter_lists_every_run_level_path_the_registry_has() {
        let message = Param::unknown("sped_kmh", false);
        let allowed = message.split("(allowed: ").nth(1).unwrap();
        let (paths, rest) = allowed.rsplit_once(", ").unwrap();
        assert_eq!(rest, "or a vehicle parameter (`rollsweep params`))");
        let mut expected: Vec<String> = RUN_PATHS.map(String::from).to_vec();
        expected.extend(manoeuvre::PARAMETERS.iter().map(|p| format!("manoeuvre.{}", p.key())));
        assert_eq!(paths.split(", ").collect::<Vec<_>>(), expected);
        assert!(message.contains("did you mean `speed_kmh`?"), "{message}");
    }

    #[test]
    fn params_parse_and_name_their_columns() {
        assert_eq!(Param::parse("speed_kmh"), Some(Param::SpeedKmh));
        assert_eq!(
            Param::parse("manoeuvre.frequency_hz"),
            Some(Param::ManoeuvreParam(crate::scenario::manoeuvre::parameter("frequency_hz").unwrap()))
        );
        let p = Param::parse("tyre.a3").unwrap();
        assert_eq!(p.column(), "tyre_a3");
        assert_eq!(Param::parse("spring_front_n_per_m").unwrap().unit(), "N/m");
        assert_eq!(Param::parse("manoeuvre.colour"), None);
        assert_eq!(Param::parse("wheel_mass"), None);
    }

    fn grid(lens: &[usize]) -> Grid {
        let dims = lens
            .iter()
            .map(|&n| Dim {
                axes: vec![Axis {
                    param: Param::SpeedKmh,
                    values: Values::Num((0..n).map(|i| i as f64).collect()),
                }],
            })
            .collect();
        Grid { name: "g".into(), dims, sample: None }
    }

    #[test]
    fn last_axis_varies_fastest() {
        let g = grid(&[2, 3]);
        let mut out = Vec::new();
        let seq: Vec<(f64, f64)> = (0..6)
            .map(|i| {
                g.decode(i, &mut out);
                match (out[0].1, out[1].1) {
                    (Value::Num(a), Value::Num(b)) => (a, b),
                    _ => unreachable!(),
                }
            })
            .collect();
        assert_eq!(seq, [(0.0, 0.0), (0.0, 1.0), (0.0, 2.0), (1.0, 0.0), (1.0, 1.0), (1.0, 2.0)]);
    }

    proptest! {
        #[test]
        fn plan_size_is_the_product_of_axis_lengths(lens in proptest::collection::vec(1usize..7, 0..5)) {
            let g = grid(&lens);
            prop_assert_eq!(g.len(), lens.iter().product::<usize>() as u64);
            // Every combination appears exactly once.
            let mut seen = std::collections::HashSet::new();
            let mut out = Vec::new();
            for i in 0..g.len() {
                g.decode(i, &mut out);
                let key: Vec<u64> = out.iter().map(|(_, v)| match v { Value::Num(x) => *x as u64, _ => 0 }).collect();
                prop_assert!(seen.insert(key));
            }
        }
    }
}
