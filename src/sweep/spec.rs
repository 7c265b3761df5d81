//! The sweep spec as written: a serde mirror of the TOML file. Unknown keys are collected
//! (all of them, with suggestions) by [`super::keys`] rather than refused one at a time.
//! Nothing here is checked beyond TOML types; [`super::plan`] validates and resolves it.

use crate::analysis::threshold::CriterionKind;
use crate::model::quantity::Named;
use crate::scenario::ManoeuvreSpec;
use serde::{Deserialize, Serialize};

/// A sweep spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecFile {
    /// Name of the sweep: the default output directory is `results/<name>/`.
    pub name: String,
    /// Free text, kept in the manifest.
    #[serde(default)]
    pub description: Option<String>,
    /// Forward speed of every run unless swept (km/h); default 60.
    #[serde(default)]
    pub speed_kmh: Option<f64>,
    /// The base vehicle: a name or file (`vehicle = "bmw_320i"`), or a table with an
    /// optional `base` (name or file) and parameter overrides (`height_m = 0.6`,
    /// `[vehicle.tyre] a3 = …`).
    #[serde(default)]
    pub vehicle: Option<toml::Value>,
    /// The steering input.
    pub manoeuvre: ManoeuvreSpec,
    /// Simulation settings.
    #[serde(default)]
    pub sim: SimSection,
    /// Trace output.
    #[serde(default)]
    pub trace: TraceSection,
    /// Axes of a single grid (shorthand for one `[[grid]]`).
    #[serde(default)]
    pub axis: Vec<AxisSpec>,
    /// Several grids, run one after the other (e.g. a speed sweep and a height sweep).
    #[serde(default)]
    pub grid: Vec<GridSpec>,
    /// A threshold search for every combination of the axes (instead of single runs).
    #[serde(default)]
    pub threshold: Option<ThresholdSection>,
    /// A calibration for every combination of the axes (instead of single runs).
    #[serde(default)]
    pub calibrate: Option<CalibrateSection>,
    /// A sampling design (instead of axes or grids).
    #[serde(default)]
    pub sample: Option<SampleSection>,
    /// Sensitivity indices computed when a sampled sweep is complete.
    #[serde(default)]
    pub sensitivity: Option<SensitivitySection>,
}

/// `[sample]`: the rows are the points of a sampling design over `[[sample.param]]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleSection {
    /// `saltelli` (for Sobol' indices), `sobol`, `lhs`, `random` or `morris`.
    pub method: String,
    /// Base points (a power of 2 for sobol and saltelli), or trajectories for morris.
    pub n: u64,
    /// Seed of the scrambling, permutations and random numbers (default 0).
    #[serde(default)]
    pub seed: Option<u32>,
    /// saltelli: also the BA blocks, for second-order indices (default false).
    #[serde(default)]
    pub second_order: Option<bool>,
    /// morris: grid levels p (even; default 4).
    #[serde(default)]
    pub levels: Option<u32>,
    /// The sampled parameters.
    #[serde(default)]
    pub param: Vec<SampleParamSpec>,
}

/// `[[sample.param]]`: one sampled parameter and its distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleParamSpec {
    /// Any numeric parameter an axis can sweep.
    pub name: String,
    /// `uniform` (default; needs lo and hi) or `normal` (needs mean and sd).
    #[serde(default)]
    pub distribution: Option<String>,
    /// Lower bound (a normal is truncated to it, if given).
    #[serde(default)]
    pub lo: Option<f64>,
    /// Upper bound (a normal is truncated to it, if given).
    #[serde(default)]
    pub hi: Option<f64>,
    /// Mean of a normal.
    #[serde(default)]
    pub mean: Option<f64>,
    /// Standard deviation of a normal.
    #[serde(default)]
    pub sd: Option<f64>,
}

/// `[sensitivity]`: indices of a sampled sweep, computed when it completes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SensitivitySection {
    /// The metrics (`peak_roll_deg`, `peak_ri`, a search's `value`, ...).
    #[serde(default)]
    pub metrics: Vec<String>,
    /// Bootstrap resamples for the confidence intervals (default 1000).
    #[serde(default)]
    pub resamples: Option<usize>,
    /// Confidence level of the intervals (default 0.95).
    #[serde(default)]
    pub confidence: Option<f64>,
}

/// `[threshold]`: the lowest value of `axis` in `range` where `criterion` is met.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdSection {
    /// The searched parameter (any numeric axis parameter).
    pub axis: String,
    /// [lo, hi] of the search.
    pub range: [f64; 2],
    /// Width of the final bracket, in the axis's unit.
    pub tolerance: f64,
    /// `rollover`, `wheel_lift`, `ri_at_least` or `cone_strike`, as written.
    pub criterion: Named<CriterionKind>,
    /// The |RI| level for `criterion = "ri_at_least"`.
    #[serde(default)]
    pub ri_at_least: Option<f64>,
    /// Points of the coarse scan that brackets the first crossing (default 17).
    #[serde(default)]
    pub scan_points: Option<usize>,
}

/// `[calibrate]`: the value of `parameter` in `range` that makes `metric` equal `target`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrateSection {
    /// The calibrated parameter (any numeric axis parameter).
    pub parameter: String,
    /// The run metric (`peak_roll_deg`, `peak_ri`, ...).
    pub metric: String,
    /// Its target value.
    pub target: f64,
    /// [lo, hi] to search.
    pub range: [f64; 2],
    /// Bracket width to stop at, in the parameter's unit (default 1e-7 of the range).
    #[serde(default)]
    pub tolerance: Option<f64>,
}

/// `[sim]`: settings of every run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SimSection {
    /// Simulated duration (s); default 12.
    #[serde(default)]
    pub t_end_s: Option<f64>,
    /// `rk4` (default) or `dopri5`.
    #[serde(default)]
    pub integrator: Option<String>,
    /// RK4 step (s).
    #[serde(default)]
    pub dt_s: Option<f64>,
    /// Dormand–Prince relative tolerance.
    #[serde(default)]
    pub rtol: Option<f64>,
    /// Dormand–Prince largest step (s).
    #[serde(default)]
    pub h_max_s: Option<f64>,
    /// `body` (default) or `paper`.
    #[serde(default)]
    pub kinematics: Option<String>,
    /// Stop each run at rollover (default true).
    #[serde(default)]
    pub stop_at_rollover: Option<bool>,
    /// `simd` (default) or `scalar`: how the tyres are evaluated.
    #[serde(default)]
    pub kernel: Option<String>,
    /// Air density for the aerodynamic drag (kg/m³), where speed is a state; default 1.225.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub air_density_kg_m3: Option<f64>,
}

/// `[trace]`: time histories.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct TraceSection {
    /// Write traces (default false).
    #[serde(default)]
    pub enabled: bool,
    /// Output rate (Hz); default 100.
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// `[[grid]]`: one Cartesian product of axes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Name of the grid, kept in the `grid` column (default `grid<N>`).
    #[serde(default)]
    pub name: Option<String>,
    /// Its axes.
    #[serde(default)]
    pub axis: Vec<AxisSpec>,
}

/// `[[axis]]`: one swept parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisSpec {
    /// The parameter's path: `speed_kmh`, `amplitude_deg`, `manoeuvre`, `kinematics`,
    /// `manoeuvre.<param>`, `dt_s`, `rtol`, `t_end_s`, or any vehicle parameter.
    pub param: String,
    /// Explicit values (numbers, or names for `manoeuvre` and `kinematics`).
    #[serde(default)]
    pub values: Option<Vec<toml::Value>>,
    /// First value of a range.
    #[serde(default)]
    pub start: Option<f64>,
    /// Last value of a range (included when it falls on the grid).
    #[serde(default)]
    pub stop: Option<f64>,
    /// Spacing: value i = start + i·step.
    #[serde(default)]
    pub step: Option<f64>,
    /// Number of evenly spaced values from start to stop, both included.
    #[serde(default)]
    pub count: Option<u64>,
    /// Axes sharing a zip group vary together (equal lengths) instead of multiplying.
    #[serde(default)]
    pub zip: Option<String>,
}

impl SpecFile {
    /// The spec of a single run described by `request` (used by commands that run a
    /// threshold search or a calibration from flags instead of a file).
    pub fn single(name: &str, request: &crate::scenario::RunRequest) -> SpecFile {
        use crate::integrate::Method;
        let mut vehicle = toml::Table::new();
        if let Some(base) = &request.vehicle {
            vehicle.insert("base".into(), toml::Value::String(base.clone()));
        }
        for (k, v) in &request.overrides {
            vehicle.insert(k.clone(), toml::Value::Float(*v));
        }
        let c = &request.config;
        let (integrator, dt_s, rtol, h_max_s) = match c.method {
            Method::Rk4 { dt_s } => ("rk4", Some(dt_s), None, None),
            Method::Dopri5 { rtol, h_max_s } => ("dopri5", None, Some(rtol), Some(h_max_s)),
        };
        SpecFile {
            name: name.to_string(),
            description: None,
            speed_kmh: Some(request.speed_kmh),
            vehicle: Some(toml::Value::Table(vehicle)),
            manoeuvre: request.manoeuvre.clone(),
            sim: SimSection {
                t_end_s: Some(c.t_end_s),
                integrator: Some(integrator.to_string()),
                dt_s,
                rtol,
                h_max_s,
                kinematics: Some(c.kinematics.name().to_string()),
                stop_at_rollover: Some(c.stop_at_rollover),
                kernel: Some(c.kernel.name().to_string()),
                air_density_kg_m3: (c.air_density_kg_m3 != crate::model::vehicle::DEFAULT_AIR_DENSITY_KG_M3)
                    .then_some(c.air_density_kg_m3),
            },
            trace: TraceSection::default(),
            axis: Vec::new(),
            grid: Vec::new(),
            threshold: None,
            calibrate: None,
            sample: None,
            sensitivity: None,
        }
    }
}
