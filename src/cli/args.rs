//! Command-line definitions (clap): every subcommand and flag, and their parsing into the
//! library's request types. The binary parses with these; nothing else in the library uses them.

use crate::integrate::Method;
use crate::model::vehicle::Kinematics;
use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, ReversalKind, RunRequest};
use crate::sim::{SimConfig, DEFAULT_DT_S, DEFAULT_H_MAX_S, DEFAULT_RTOL, DEFAULT_TRACE_RATE_HZ};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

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

/// Chart kinds of `rollsweep plot`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PlotKindArg {
    /// Roll angle and RI against time, one line per run (the paper's Figures 4–15).
    Time,
    /// The steering inputs against time (the paper's Figure 3).
    Steering,
    /// A threshold against a parameter, one line per group.
    Envelope,
    /// A metric (peak |RI|) over two parameters, with the RI = 1 contour.
    Map,
    /// Sensitivity indices: S1 and ST (or Morris μ* and σ) bars with their intervals, per metric.
    Sensitivity,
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
    #[arg(long, value_enum)]
    pub kind: Option<PlotKindArg>,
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

/// The two ISO 3888 tracks.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum StandardArg {
    /// ISO 3888-1, the double lane change.
    #[value(name = "iso3888-1", alias = "iso3888_1")]
    Iso3888_1,
    /// ISO 3888-2, the obstacle avoidance ("moose") test.
    #[value(name = "iso3888-2", alias = "iso3888_2")]
    Iso3888_2,
}

/// `rollsweep lane-change`.
#[derive(Debug, Args)]
pub struct LaneChangeArgs {
    /// The track.
    #[arg(long, value_enum)]
    pub standard: StandardArg,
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

/// Steering input kinds selectable with `--manoeuvre`.
#[derive(Debug, Clone, Copy, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum ManoeuvreArg {
    /// Ramp (J-turn): --start-s, --duration-s, --amplitude-deg.
    Ramp,
    /// Sine: --frequency-hz, --start-s, --cycles, --amplitude-deg.
    Sine,
    /// Time/angle samples from a CSV file (--table), columns t_s, delta_deg.
    Table,
    /// NHTSA slowly increasing steer: --handwheel-rate-deg-s (13.5) to a cap (270° handwheel).
    #[value(alias = "slowly-increasing-steer")]
    SlowlyIncreasingSteer,
    /// ISO 7401 step steer: --handwheel-rate-deg-s (500) to the amplitude, held.
    #[value(alias = "step-steer")]
    StepSteer,
    /// FMVSS 126 sine with dwell: --frequency-hz (0.7), --dwell-s (0.5); A = 6.5 δ_0.3g (≤ 270°).
    #[value(alias = "sine-with-dwell")]
    SineWithDwell,
    /// Open-loop double lane change: --frequency-hz (0.5), --pause-s (1).
    #[value(alias = "double-lane-change")]
    DoubleLaneChange,
    /// NHTSA fishhook: 720°/s, --reversal roll-rate|fixed, --dwell-s, --hold-s; A = 6.5 δ_0.3g.
    Fishhook,
    /// ISO 3888-1 double lane change, closed loop: a driver steers (--preview-time-s, ...).
    #[value(name = "iso3888-1", alias = "iso3888_1")]
    Iso3888_1,
    /// ISO 3888-2 obstacle avoidance ("moose"), closed loop: a driver steers.
    #[value(name = "iso3888-2", alias = "iso3888_2")]
    Iso3888_2,
}

/// Which way an ISO 3888 track turns first.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DirectionArg {
    /// The standard's layout.
    Left,
    /// Its mirror image.
    Right,
}

/// The closed-loop driver of the ISO 3888 manoeuvres (defaults in `rollsweep params`).
#[derive(Debug, Args, Default)]
pub struct DriverArgs {
    /// ISO 3888: the first lane change's direction [default: left].
    #[arg(long, value_enum)]
    pub direction: Option<DirectionArg>,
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
        spec.direction = self.direction.map(|d| match d {
            DirectionArg::Left => crate::scenario::Direction::Left,
            DirectionArg::Right => crate::scenario::Direction::Right,
        });
        spec.preview_time_s = self.preview_time_s;
        spec.driver_gain = self.driver_gain;
        spec.lead_time_s = self.lead_time_s;
        spec.steer_lag_s = self.steer_lag_s;
        spec.handwheel_rate_limit_deg_s = self.handwheel_rate_limit_deg_s;
        spec.handwheel_limit_deg = self.handwheel_limit_deg;
        spec.reaction_delay_s = self.reaction_delay_s;
    }
}

/// Fishhook reversal choices.
#[derive(Debug, Clone, Copy, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum ReversalArg {
    /// After a fixed dwell (--dwell-s, default 0.25 s).
    Fixed,
    /// When the roll rate falls to --roll-rate-trigger-deg-s (default 1.5°/s).
    #[value(alias = "roll-rate")]
    RollRate,
}

/// Kinematics choices.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum KinematicsArg {
    /// m (v̇_y + r v_x) = ΣF_Y (default).
    Body,
    /// The paper-literal form with the side-slip rate counted twice.
    Paper,
}

/// Right-hand-side kernels.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum KernelArg {
    /// The four wheels as SIMD lanes (default).
    Simd,
    /// One wheel at a time with libm: the reference.
    Scalar,
}

impl KernelArg {
    /// The model's kernel.
    pub fn kernel(self) -> crate::sim::Kernel {
        match self {
            KernelArg::Simd => crate::sim::Kernel::Simd,
            KernelArg::Scalar => crate::sim::Kernel::Scalar,
        }
    }
}

/// Integrators.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum IntegratorArg {
    /// Fixed-step classic RK4 (--dt-s).
    Rk4,
    /// Adaptive Dormand–Prince 5(4) (--rtol, --h-max-s).
    Dopri5,
}

/// Flags that describe one run; shared by every command that runs simulations.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The paper's steering case (1, 2: J-turns; 3: sine); default 1.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=3), conflicts_with = "manoeuvre")]
    pub case: Option<u8>,
    /// A steering input other than the paper's cases.
    #[arg(long, value_enum)]
    pub manoeuvre: Option<ManoeuvreArg>,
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
    #[arg(long, value_enum)]
    pub reversal: Option<ReversalArg>,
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
    #[arg(long, value_enum, default_value = "body")]
    pub kinematics: KinematicsArg,
    /// How the tyres are evaluated.
    #[arg(long, value_enum, default_value = "simd")]
    pub kernel: KernelArg,
    /// Changes to the vehicle.
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Integration method [default: dopri5; rk4 if --dt-s is given].
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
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
    #[arg(long, value_enum, default_value = "simd")]
    pub kernel: KernelArg,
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
    #[arg(long, value_enum, default_value = "rollover")]
    pub criterion: CriterionArg,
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

/// Threshold criteria.
#[derive(Debug, Clone, Copy, ValueEnum)]
#[value(rename_all = "snake_case")]
pub enum CriterionArg {
    /// Both wheels of one side unloaded (|RI| = 1).
    Rollover,
    /// Some wheel unloaded.
    #[value(alias = "wheel-lift")]
    WheelLift,
    /// Peak |RI| at least --ri-at-least.
    #[value(alias = "ri-at-least")]
    RiAtLeast,
    /// An ISO 3888 run that strikes a cone or rolls over: the search gives the highest
    /// entry speed that passes (the bracket's lower end).
    #[value(name = "cone-strike", alias = "cone_strike")]
    ConeStrike,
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
            (_, Some(ManoeuvreArg::Ramp)) => ManoeuvreKind::Ramp,
            (_, Some(ManoeuvreArg::Sine)) => ManoeuvreKind::Sine,
            (_, Some(ManoeuvreArg::Table)) => ManoeuvreKind::Table,
            (_, Some(ManoeuvreArg::SlowlyIncreasingSteer)) => ManoeuvreKind::SlowlyIncreasingSteer,
            (_, Some(ManoeuvreArg::StepSteer)) => ManoeuvreKind::StepSteer,
            (_, Some(ManoeuvreArg::SineWithDwell)) => ManoeuvreKind::SineWithDwell,
            (_, Some(ManoeuvreArg::DoubleLaneChange)) => ManoeuvreKind::DoubleLaneChange,
            (_, Some(ManoeuvreArg::Fishhook)) => ManoeuvreKind::Fishhook,
            (_, Some(ManoeuvreArg::Iso3888_1)) => ManoeuvreKind::Iso3888_1,
            (_, Some(ManoeuvreArg::Iso3888_2)) => ManoeuvreKind::Iso3888_2,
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
            reversal: self.reversal.map(|r| match r {
                ReversalArg::Fixed => ReversalKind::Fixed,
                ReversalArg::RollRate => ReversalKind::RollRate,
            }),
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
        let integrator = self.integrator.unwrap_or(if self.dt_s.is_some() {
            IntegratorArg::Rk4
        } else {
            IntegratorArg::Dopri5
        });
        let method = match integrator {
            IntegratorArg::Rk4 => Method::Rk4 { dt_s: self.dt_s.unwrap_or(DEFAULT_DT_S) },
            IntegratorArg::Dopri5 => {
                if self.dt_s.is_some() {
                    return Err("--dt-s is the RK4 step; with --integrator dopri5 use --rtol".into());
                }
                Method::Dopri5 { rtol: self.rtol, h_max_s: self.h_max_s }
            }
        };
        let kinematics = match self.kinematics {
            KinematicsArg::Body => Kinematics::Body,
            KinematicsArg::Paper => Kinematics::Paper,
        };
        Ok(RunRequest {
            vehicle: self.vehicle.clone(),
            manoeuvre,
            speed_kmh: self.speed_kmh,
            overrides,
            config: SimConfig {
                t_end_s: self.t_end_s,
                method,
                kinematics,
                stop_at_rollover: !self.continue_after_rollover,
                trace_rate_hz,
                kernel: self.kernel.kernel(),
            },
        })
    }
}
