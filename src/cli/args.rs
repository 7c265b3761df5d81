//! Command-line definitions (clap): every subcommand and flag. The flags that describe a
//! computation are the library's typed requests ([`crate::request`]), flattened in; what
//! is defined here is the rest: output, files, threads. The binary parses with these.

use crate::model::vehicle::Kernel;
use crate::request::{
    choice, CalibrateRequest, LaneChangeRequest, SimRequest, ThresholdRequest, VehicleTweaks,
};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// `--json`: the command's answer as JSON instead of a table.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct Output {
    /// Print the result as JSON (one object) instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub use crate::request::Threads;

/// `--quiet`: no progress bar.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct Quiet {
    /// No progress bar.
    #[arg(long = "quiet", short = 'q')]
    pub set: bool,
}

impl Quiet {
    /// Whether to show progress.
    pub fn progress(self) -> bool {
        !self.set
    }
}

/// Parses a `--where COLUMN=VALUE` filter.
fn parse_filter(s: &str) -> Result<(String, String), String> {
    let (k, v) = s.split_once('=').ok_or_else(|| format!("`{s}`: expected COLUMN=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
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

impl Cli {
    /// The command line as clap defines it, with what derive cannot say: `sim
    /// --from-record` conflicts with every flag of the run (however many there come to be).
    pub fn command_checked() -> clap::Command {
        use clap::CommandFactory;
        let run = SimRequest::augment_args(clap::Command::new("run"));
        let ids: Vec<clap::Id> = run.get_arguments().map(|a| a.get_id().clone()).collect();
        Self::command().mut_subcommand("sim", |sim| sim.mut_arg("from_record", |a| a.conflicts_with_all(ids)))
    }

    /// Parses the process's arguments with [`Cli::command_checked`] (exits on a usage error).
    pub fn parse_checked() -> Self {
        use clap::FromArgMatches;
        let matches = Self::command_checked().get_matches();
        Self::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
    }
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
    /// List the vehicle library, or the vehicles of --vehicle, with mass, track, h_cg, SSF,
    /// tilt-table threshold, friction limit and δ_0.3g.
    Vehicles {
        /// Vehicles: vehicle files, library names, or `all` for the library (repeatable, or
        /// several after one flag) [default: the library].
        #[arg(long, num_args = 1..)]
        vehicle: Vec<String>,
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
    /// Show a tyre property file (.tir, MF 5.2/6.1/6.2): F_y, M_x and M_z over loads, slip
    /// angles, inclinations and pressures, its cornering stiffness and friction at each
    /// load, and with --chart its curves.
    #[command(allow_negative_numbers = true)]
    Tyre(TyreArgs),
    /// Draw a chart (PNG or SVG) of one or more results directories.
    #[command(allow_negative_numbers = true)]
    Plot(PlotArgs),
    /// Write one self-contained HTML page of a results directory: what was run, the charts
    /// that fit it, its tables, and what state it is in.
    Report(ReportArgs),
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
    #[arg(long = "where", value_name = "COLUMN=VALUE", value_parser = parse_filter)]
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
    /// Worker threads.
    #[command(flatten)]
    pub threads: Threads,
    /// No progress bars.
    #[command(flatten)]
    pub quiet: Quiet,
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
    #[command(flatten)]
    pub output: Output,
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
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
    /// Changes to the vehicle(s).
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Also draw the handling diagram (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}

/// `rollsweep tyre`.
#[derive(Debug, Args)]
pub struct TyreArgs {
    /// The file and the points to evaluate.
    #[command(flatten)]
    pub request: crate::request::TyreRequest,
    /// Print every point as JSON.
    #[command(flatten)]
    pub output: Output,
    /// Also draw F_y and M_z against slip angle, one line per load (.png or .svg; without
    /// --fz-n, at 0.5, 1, 1.5 and 2 × FNOMIN).
    #[arg(long, value_name = "F")]
    pub chart: Option<PathBuf>,
}

/// `rollsweep rollover-test`.
#[derive(Debug, Args)]
pub struct RolloverTestArgs {
    /// The vehicle: a library name or a vehicle file [default: paper_sedan].
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Fishhook amplitude as a multiple of δ_0.3g.
    #[arg(long, default_value_t = crate::scenario::NHTSA_AMPLITUDE_X_DELTA03G)]
    pub amplitude_x_delta03g: f64,
    /// Simulated duration of each run (s).
    #[arg(long, default_value_t = 12.0)]
    pub t_end_s: f64,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
    /// Changes to the vehicle(s).
    #[command(flatten)]
    pub tweaks: VehicleTweaks,
    /// Also draw the report as a chart (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}

/// `rollsweep sim`.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// The run and its trace rate.
    #[command(flatten)]
    pub request: SimRequest,
    /// Run again the run recorded in FILE: the JSON `sim --json` printed, or a trace
    /// `sim --trace` wrote. Takes no other flag of the run (only --json and --trace).
    #[arg(long, value_name = "FILE")]
    pub from_record: Option<PathBuf>,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
    /// Write the trace to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub trace: Option<PathBuf>,
}

/// `rollsweep sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweep specs (TOML), run one after the other.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// How to run them.
    #[command(flatten)]
    pub request: crate::request::SweepRequest,
    /// Write DIR/report.html when a sweep completes (as `rollsweep report DIR`).
    #[arg(long)]
    pub report: bool,
    /// No progress bar.
    #[command(flatten)]
    pub quiet: Quiet,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The results directory.
    pub dir: PathBuf,
    /// The page to write [default: DIR/report.html].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
}

/// `rollsweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The results directory the shards wrote into.
    pub dir: PathBuf,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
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
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Worker threads.
    #[command(flatten)]
    pub threads: Threads,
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
    /// Also time the bare right-hand side with this tyre property file (.tir) on every
    /// wheel against the paper's tyre, on the same states.
    #[arg(long, value_name = "FILE")]
    pub tyre: Option<PathBuf>,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// The sweep spec (TOML).
    pub file: PathBuf,
    /// Refuse plans with more runs than this.
    #[arg(long, default_value_t = crate::sweep::plan::DEFAULT_MAX_RUNS)]
    pub max_runs: u64,
    /// Worker threads.
    #[command(flatten)]
    pub threads: Threads,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep threshold`.
#[derive(Debug, Args)]
pub struct ThresholdArgs {
    /// The search.
    #[command(flatten)]
    pub request: ThresholdRequest,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// The calibration.
    #[command(flatten)]
    pub request: CalibrateRequest,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
}

/// `rollsweep lane-change`.
#[derive(Debug, Args)]
pub struct LaneChangeArgs {
    /// The search.
    #[command(flatten)]
    pub request: LaneChangeRequest,
    /// Print as JSON.
    #[command(flatten)]
    pub output: Output,
    /// Also draw the path through the cones (.png or .svg).
    #[arg(long, short, alias = "chart")]
    pub out: Option<PathBuf>,
}
