//! Command-line definitions (clap): every subcommand and flag, and their parsing into the
//! library's request types. The binary parses with these; nothing else in the library uses them.

use crate::analysis::threshold::CriterionKind;
use crate::integrate::{Integrator, Method};
use crate::model::course::Standard;
use crate::model::quantity::Choice;
use crate::model::vehicle::{Kernel, Kinematics};
use crate::scenario::{Direction, ManoeuvreKind, ManoeuvreSpec, ReversalKind, RunRequest};
use crate::sim::{SimConfig, DEFAULT_DT_S, DEFAULT_H_MAX_S, DEFAULT_RTOL, DEFAULT_TRACE_RATE_HZ};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// clap's parser of a library [`Choice`]: its names, each with its line of help, and its
/// aliases. Every flag that picks from a list reads through this one adapter.
pub fn choice<T: Choice>() -> impl TypedValueParser<Value = T> {
    let values = T::ALL.iter().map(|c| {
        PossibleValue::new(c.name()).help(c.doc().trim_end_matches('.')).aliases(c.aliases().iter().copied())
    });
    PossibleValuesParser::new(values).map(|name| T::from_name(&name).expect("clap checked the name"))
}

/// `--height-m`, `--friction-scale` and `--set`: the same on every command that takes a
/// vehicle.
#[derive(Debug, Clone, Args)]
pub struct VehicleTweaks {
    /// Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan].
    #[arg(long)]
    pub height_m: Option<f64>,
    /// Peak-friction scale of the tyre (λμ) [default 1].
    #[arg(long)]
    pub friction_scale: Option<f64>,
    /// Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g.
    /// --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them).
    #[arg(long = "set", value_name = "PARAM=VALUE")]
    pub set: Vec<String>,
}

impl VehicleTweaks {
    /// The vehicles of `references` (the one rule: none → paper_sedan, `all` → the
    /// library), library names or files, with these changes applied.
    pub fn vehicles(
        &self,
        references: &[String],
    ) -> Result<Vec<crate::scenario::vehicles::NamedVehicle>, String> {
        let mut v = crate::scenario::vehicles::resolve_all(references, std::path::Path::new("."))
            .map_err(|e| e.to_string())?;
        crate::scenario::vehicles::set_on_all(&mut v, &self.overrides()?).map_err(|e| e.to_string())?;
        Ok(v)
    }

    /// The changes as (parameter path, value), in the order given.
    pub fn overrides(&self) -> Result<Vec<(String, f64)>, String> {
        let mut overrides = Vec::new();
        if let Some(h) = self.height_m {
            overrides.push(("height_m".to_string(), h));
        }
        if let Some(f) = self.friction_scale {
            overrides.push(("friction_scale".to_string(), f));
        }
        for kv in &self.set {
            let (k, v) = kv.split_once('=').ok_or_else(|| format!("--set {kv}: expected PARAM=VALUE"))?;
            let v: f64 = v.trim().parse().map_err(|_| format!("--set {kv}: `{v}` is not a number"))?;
            overrides.push((k.trim().to_string(), v));
        }
        Ok(overrides)
    }
}

/// `--threads N`: a count of at least 1.
fn parse_threads(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => {
            Err("0 threads cannot run anything: give 1 or more (leave --threads out for every core)".into())
        }
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{s}` is not a whole number of threads (1 or more)")),
    }
}

/// rollsweep: where does a car roll over? Batch simulation of the 10-DOF vehicle of
/// Nguyen & Nguyen (2023) with the 1987 Magic Formula tyre.
#[derive(Debug, Parser)]
#[command(name = "rollsweep", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one simulation and print its summary (and optionally write its trace).
    #[command(allow_negative_numbers = true)]
    Sim(Box<SimArgs>),
    /// Run a sweep spec (TOML) into a results directory, resuming if it was interrupted.
    Sweep(SweepArgs),
    /// Merge the shards of a sweep in DIR into its final table, checking every run is there once.
    Merge(MergeArgs),
    /// Sobol' indices (saltelli) or Morris statistics (morris) of a finished sampled sweep
    /// in DIR, written to DIR/sensitivity.parquet and shown as a table.
    Sensitivity(SensitivityArgs),
    /// Validate a sweep spec and print its axes, run count and estimated cost, without running.
    Plan(PlanArgs),
    /// Find one rollover threshold: the lowest value of --axis where --criterion is met.
    #[command(allow_negative_numbers = true)]
    Threshold(Box<ThresholdArgs>),
    /// Find the value of --parameter that makes a run's --metric equal --target.
    #[command(allow_negative_numbers = true)]
    Calibrate(Box<CalibrateArgs>),
    /// Measure throughput on a fixed built-in workload (the paper's cases on a speed × height grid).
    Bench(BenchArgs),
    /// List every parameter (run, manoeuvre, driver, vehicle) with its unit, default,
    /// allowed range and the manoeuvres it applies to.
    Params {
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the vehicle library with mass, track, h_cg, SSF and steady-state limits.
    Vehicles {
        /// Print as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Find NHTSA's δ_0.3g: the handwheel angle where a_y first reaches 0.3 g on a slow ramp.
    #[command(allow_negative_numbers = true)]
    Delta03g(Delta03gArgs),
    /// Steady-state handling: understeer, roll and side-slip gradients, the steady limit and
    /// the handling diagram.
    #[command(allow_negative_numbers = true)]
    Handling(HandlingArgs),
    /// NHTSA-style rollover report: the fishhook (both reversals) at 35–50 mph, with the SSF.
    RolloverTest(RolloverTestArgs),
    /// ISO 3888 closed loop: the highest entry speed at which the driver gets the vehicle
    /// through the cones without a strike or a rollover, and the path through them.
    #[command(allow_negative_numbers = true)]
    LaneChange(LaneChangeArgs),
    /// Draw a chart (PNG or SVG) of one or more results directories.
    #[command(allow_negative_numbers = true)]
    Plot(PlotArgs),
    /// Regenerate the figures of the README and the guide from the shipped sweeps (runs what is missing).
    Figures(FiguresArgs),
    /// Write the Python module's type stubs, generated from these definitions and the
    /// parameter registry, or with --check say whether the file is stale.
    #[command(hide = true)]
    Stubs {
        /// The stub file.
        #[arg(default_value = "python/rollsweep/__init__.pyi")]
        file: std::path::PathBuf,
        /// Write nothing: exit 1 if the file differs from what the code generates.
        #[arg(long)]
        check: bool,
    },
    /// Write the generated reference pages (parameters, commands, datasets) into DIR, or
    /// with --check list the pages that differ from what the code generates.
    #[command(hide = true)]
    Reference {
        /// The reference directory.
        #[arg(default_value = "docs/reference")]
        dir: std::path::PathBuf,
        /// Write nothing: exit 1 naming every page that is stale.
        #[arg(long)]
        check: bool,
    },
}

/// `rollsweep plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// Results directories (several are drawn together; a `sweep` column tells them apart).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The image: .png or .svg [default: DIR/plot-KIND.png].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// The chart [default: envelope for thresholds, time with traces, map otherwise].
    #[arg(long, value_parser = choice::<crate::plot::Kind>())]
    pub kind: Option<crate::plot::Kind>,
    /// Horizontal axis column (envelope, map).
    #[arg(long)]
    pub x: Option<String>,
    /// Vertical axis column (envelope, map), or trace columns, comma separated, one panel each (time).
    #[arg(long)]
    pub y: Option<String>,
    /// The column whose values make the lines (time, steering, envelope).
    #[arg(long)]
    pub colour_by: Option<String>,
    /// The run metric a map colours [default: peak_ri], or the one metric of a sensitivity
    /// chart [default: every metric].
    #[arg(long)]
    pub metric: Option<String>,
    /// Keep only rows where COLUMN = VALUE (repeatable).
    #[arg(long = "where", value_name = "COLUMN=VALUE", value_parser = crate::plot::parse_filter)]
    pub filters: Vec<(String, String)>,
    /// The grid of a multi-grid sweep (time, steering) [default: the first].
    #[arg(long)]
    pub grid: Option<String>,
    /// Image width in pixels [default: 1200].
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels [default: by kind].
    #[arg(long)]
    pub height: Option<u32>,
}

/// `rollsweep figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Where the images go.
    #[arg(long, short, alias = "out-dir", default_value = "results/figures")]
    pub out: PathBuf,
    /// The shipped sweep specs.
    #[arg(long, default_value = "sweeps")]
    pub sweeps: PathBuf,
    /// Where the sweeps' results are (or go, when missing).
    #[arg(long, default_value = "results")]
    pub results: PathBuf,
    /// Threads for the sweeps [default: all cores].
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `rollsweep delta03g`.
#[derive(Debug, Args)]
pub struct Delta03gArgs {
    /// Vehicles: library names, vehicle files, or `all` for the library (repeatable)
    /// [default: paper_sedan].
    #[arg(long)]
    pub vehicle: Vec<String>,
    /// Speed of the test (km/h).
    #[arg(long, default_value_t = crate::scenario::nhtsa::SPEED_KMH)]
    pub speed_kmh: f64,
    /// Handwheel rate of the ramp (deg/s).
    #[arg(long, default_value_t = crate::scenario::nhtsa::RATE_DEG_S)]
    pub rate_deg_s: f64,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
    /// Changes to the vehicle(s).
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
}

/// `rollsweep handling`.
#[derive(Debug, Args)]
pub struct HandlingArgs {
    /// Vehicles: library names, vehicle files, or `all` for the library (repeatable)
    /// [default: paper_sedan].
    #[arg(long)]
    pub vehicle: Vec<String>,
    /// Forward speeds (km/h), repeated or comma separated: one analysis per vehicle and speed.
    #[arg(long, value_delimiter = ',', default_value = "80")]
    pub speed_kmh: Vec<f64>,
    /// Print as JSON, with every point of the diagram.
    #[arg(long)]
    pub json: bool,
    /// Changes to the vehicle(s).
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Also draw the handling diagram (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}

/// `rollsweep rollover-test`.
#[derive(Debug, Args)]
pub struct RolloverTestArgs {
    /// The vehicle: a library name or a vehicle file.
    #[arg(long, default_value = crate::scenario::vehicles::DEFAULT_VEHICLE)]
    pub vehicle: String,
    /// Fishhook amplitude as a multiple of δ_0.3g.
    #[arg(long, default_value_t = crate::scenario::NHTSA_AMPLITUDE_X_DELTA03G)]
    pub amplitude_x_delta03g: f64,
    /// Simulated duration of each run (s).
    #[arg(long, default_value_t = 12.0)]
    pub t_end_s: f64,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
    /// Changes to the vehicle(s).
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Also draw the report as a chart (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}

/// `rollsweep lane-change`.
#[derive(Debug, Args)]
pub struct LaneChangeArgs {
    /// The track.
    #[arg(long, value_parser = choice::<Standard>())]
    pub standard: Standard,
    /// The vehicle: a library name or a vehicle file.
    #[arg(long, default_value = crate::scenario::vehicles::DEFAULT_VEHICLE)]
    pub vehicle: String,
    /// The driver (and --direction).
    #[command(flatten)]
    pub driver: DriverArgs,
    /// Entry speeds searched (km/h).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], default_values_t = crate::analysis::lane_change::DEFAULT_RANGE_KMH)]
    pub range_kmh: Vec<f64>,
    /// Bracket width to stop at (km/h).
    #[arg(long, default_value_t = crate::analysis::lane_change::DEFAULT_TOLERANCE_KMH)]
    pub tolerance_kmh: f64,
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
    /// Changes to the vehicle.
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Also draw the path through the cones (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}

/// The closed-loop driver of the ISO 3888 manoeuvres (defaults in `rollsweep params`).
#[derive(Debug, Args, Default)]
pub struct DriverArgs {
    /// ISO 3888: the first lane change's direction [default: left].
    #[arg(long, value_parser = choice::<Direction>())]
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

impl DriverArgs {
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

/// Flags that describe one run; shared by every command that runs simulations.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The paper's steering case (1, 2: J-turns; 3: sine); default 1.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3), conflicts_with = "manoeuvre")]
    pub case: Option<u8>,
    /// The steering input (case1, case2 and case3 are the same as --case 1, 2 and 3).
    #[arg(long, value_parser = choice::<ManoeuvreKind>())]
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
    pub reversal: Option<ReversalKind>,
    /// The fishhook's roll-rate trigger (deg/s) [default: 1.5].
    #[arg(long)]
    pub roll_rate_trigger_deg_s: Option<f64>,
    /// The fishhook's hold at −A (s) [default: 3].
    #[arg(long)]
    pub hold_s: Option<f64>,
    /// The double lane change's pause (s) [default: 1].
    #[arg(long)]
    pub pause_s: Option<f64>,
    /// The ISO 3888 driver.
    #[command(flatten)]
    pub driver: DriverArgs,
    /// The vehicle: paper_sedan (default), ford_escort, bmw_320i, vw_vanagon, or a .toml file.
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Forward speed (km/h).
    #[arg(long, default_value_t = 60.0)]
    pub speed_kmh: f64,
    /// Lateral kinematics.
    #[arg(long, value_parser = choice::<Kinematics>(), default_value = "body")]
    pub kinematics: Kinematics,
    /// How the tyres are evaluated.
    #[arg(long, value_parser = choice::<Kernel>(), default_value = "simd")]
    pub kernel: Kernel,
    /// Changes to the vehicle.
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Integration method [default: dopri5; rk4 if --dt-s is given].
    #[arg(long, value_parser = choice::<Integrator>())]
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
    #[arg(long, default_value_t = 12.0)]
    pub t_end_s: f64,
    /// Keep integrating after rollover (the model is not valid past it).
    #[arg(long)]
    pub continue_after_rollover: bool,
}

/// `rollsweep sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// The run.
    #[command(flatten)]
    pub run: RunArgs,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Write the trace to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub trace: Option<PathBuf>,
    /// Trace output rate (Hz).
    #[arg(long, default_value_t = DEFAULT_TRACE_RATE_HZ)]
    pub trace_rate_hz: f64,
}

/// `rollsweep sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweep specs (TOML), run one after the other.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Results directory [default: results/NAME/]; only with a single spec.
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Print the final line as one JSON object (the report's fields).
    #[arg(long)]
    pub json: bool,
    /// Replace another sweep's results in the directory (or restart this one).
    #[arg(long)]
    pub overwrite: bool,
    /// Refuse plans with more runs than this.
    #[arg(long, default_value_t = crate::sweep::plan::DEFAULT_MAX_RUNS)]
    pub max_runs: u64,
    /// Runs per part file [default: from the plan size].
    #[arg(long)]
    pub chunk_size: Option<u64>,
    /// Compute only shard K of N (K from 0), leaving parts for `rollsweep merge`
    /// [default: from SLURM_ARRAY_TASK_ID/MIN/COUNT, or JOB_COMPLETION_INDEX with --shards].
    #[arg(long, value_name = "K/N", value_parser = crate::engine::shard::Shard::parse)]
    pub shard: Option<crate::engine::shard::Shard>,
    /// The shard count of a Kubernetes indexed job (its completions; the index comes from
    /// JOB_COMPLETION_INDEX).
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
}

/// `rollsweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The results directory the shards wrote into.
    pub dir: PathBuf,
    /// Print the report as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `rollsweep sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The results directory of a complete sampled sweep.
    pub dir: PathBuf,
    /// A metric (a numeric column such as peak_roll_deg, or `value` for a search's result);
    /// repeat for several [default: the spec's `[sensitivity]` metrics].
    #[arg(long = "metric", value_name = "M")]
    pub metrics: Vec<String>,
    /// Bootstrap resamples of the confidence intervals [default: the spec's, else 1000].
    #[arg(long, value_name = "N")]
    pub resamples: Option<usize>,
    /// Confidence level of the intervals, in (0, 1) [default: the spec's, else 0.95].
    #[arg(long, value_name = "C")]
    pub confidence: Option<f64>,
    /// Print the indices as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `rollsweep bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Threads of the parallel pass [default: all cores].
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Write 100 Hz traces of every run too.
    #[arg(long)]
    pub traces: bool,
    /// Rounds, each a one-thread pass, a scalar-kernel pass, a parallel pass and the
    /// machine's own parallel check; the medians are reported, `--json` lists every round.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// The right-hand-side kernel; with simd the one-thread passes alternate with the
    /// scalar kernel's, for `speedup_vs_scalar`.
    #[arg(long, value_parser = choice::<Kernel>(), default_value = "simd")]
    pub kernel: Kernel,
    /// Print the figures as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `rollsweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep spec (TOML).
    pub file: PathBuf,
    /// Refuse plans with more runs than this.
    #[arg(long, default_value_t = crate::sweep::plan::DEFAULT_MAX_RUNS)]
    pub max_runs: u64,
    /// Threads to assume for the time estimate [default: all cores].
    #[arg(long, value_name = "N", value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Print the plan and the estimate as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `rollsweep threshold`.
#[derive(Debug, Args)]
pub struct ThresholdArgs {
    /// The fixed parameters of the run.
    #[command(flatten)]
    pub run: RunArgs,
    /// The searched parameter: speed_kmh, amplitude_deg, height_m, or any numeric parameter.
    #[arg(long, default_value = "speed_kmh")]
    pub axis: String,
    /// Search range.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], required = true)]
    pub range: Vec<f64>,
    /// Width of the final bracket, in the axis's unit [default: 1/1000 of the range].
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// What counts as reaching the threshold.
    #[arg(long, value_parser = choice::<CriterionKind>(), default_value = "rollover")]
    pub criterion: CriterionKind,
    /// The |RI| level for --criterion ri-at-least.
    #[arg(long)]
    pub ri_at_least: Option<f64>,
    /// Points of the coarse scan that brackets the first crossing.
    #[arg(long, default_value_t = crate::analysis::threshold::DEFAULT_SCAN_POINTS)]
    pub scan_points: usize,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// `rollsweep calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The fixed parameters of the run.
    #[command(flatten)]
    pub run: RunArgs,
    /// The calibrated parameter (any numeric parameter, e.g. amplitude_deg).
    #[arg(long)]
    pub parameter: String,
    /// The run metric to match (peak_roll_deg, peak_ri, peak_ay_g, ...).
    #[arg(long)]
    pub metric: String,
    /// Its target value.
    #[arg(long)]
    pub target: f64,
    /// Search range of the parameter.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], required = true)]
    pub range: Vec<f64>,
    /// Bracket width to stop at [default: 1e-7 of the range].
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

impl RunArgs {
    /// The run these flags ask for, unchecked (the library checks it).
    pub fn request(&self, trace_rate_hz: Option<f64>) -> Result<RunRequest, String> {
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
            table: self.table.as_ref().map(|p| p.display().to_string()),
            ..ManoeuvreSpec::of_kind(kind)
        };
        self.driver.apply(&mut manoeuvre);
        let mut overrides = Vec::new();
        for (key, value) in self.tweaks.overrides()? {
            match crate::scenario::manoeuvre::parameter(key.strip_prefix("manoeuvre.").unwrap_or(&key)) {
                Some(p) => manoeuvre.set_parameter(p, value),
                None => overrides.push((key, value)),
            }
        }
        let integrator =
            self.integrator.unwrap_or(if self.dt_s.is_some() { Integrator::Rk4 } else { Integrator::Dopri5 });
        let method = match integrator {
            Integrator::Rk4 => Method::Rk4 { dt_s: self.dt_s.unwrap_or(DEFAULT_DT_S) },
            Integrator::Dopri5 => {
                if self.dt_s.is_some() {
                    return Err("--dt-s is the RK4 step; with --integrator dopri5 use --rtol".into());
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
            },
        })
    }
}
