//! The sweep spec as written: a serde mirror of the TOML file with unknown keys rejected.
//! Nothing here is checked beyond TOML types; [`super::plan`] validates and resolves it.

use crate::scenario::ManoeuvreSpec;
use serde::{Deserialize, Serialize};

/// A sweep spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Name of the sweep: the default output directory is `results/<name>/`.
    pub name: String,
    /// Free text, kept in the manifest.
    #[serde(default)]
    pub description: Option<String>,
    /// Forward speed of every run unless swept (km/h); default 60.
    #[serde(default)]
    pub speed_kmh: Option<f64>,
    /// The base vehicle: parameter overrides by name (`height_m = 0.6`, `[vehicle.tyre] a3 = …`).
    #[serde(default)]
    pub vehicle: Option<toml::Table>,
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
}

/// `[sim]`: settings of every run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
}

/// `[trace]`: time histories.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
#[serde(deny_unknown_fields)]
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
