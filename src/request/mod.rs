//! Typed requests: one simulation, a threshold search, a calibration and an ISO 3888
//! lane-change search, as a user asks for them. Each is a plain struct holding the command
//! line's defaults. The binary's parse is the request (they derive clap's `Args`), and the
//! Python module fills the same structs from its keyword arguments through serde, under
//! the same names (a flag's long name with underscores). Each is checked when it runs,
//! every problem of the run reported together.
//!
//! - [`run`]: one run's options ([`RunOptions`]), the driver's and the vehicle changes;
//! - [`sweep`]: how to run a sweep spec ([`SweepRequest`]) and the spec read into its plan;
//! - [`tyre`](mod@tyre): a `.tir` tyre evaluated over loads, slip angles, inclinations and pressures.

pub mod run;
pub mod sweep;
pub mod tyre;

pub use run::{DriverOptions, RunOptions, VehicleTweaks};
pub use sweep::SweepRequest;
pub use tyre::{tyre, TyreRequest};

/// `--threads N`: how many worker threads to use.
#[derive(Debug, Clone, Copy, Default, PartialEq, Args)]
pub struct Threads {
    /// Worker threads [default: all cores].
    #[arg(long = "threads", value_name = "N", value_parser = parse_threads)]
    pub count: Option<usize>,
}

/// `--threads N`: a count of at least 1.
fn parse_threads(s: &str) -> std::result::Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => {
            Err("0 threads cannot run anything: give 1 or more (leave --threads out for every core)".into())
        }
        Ok(n) => Ok(n),
        Err(_) => Err(format!("`{s}` is not a whole number of threads (1 or more)")),
    }
}

/// Why a request cannot be run: a flag (or keyword) that is missing, malformed or out of
/// range, or what the run itself reported. `Display` names inputs as the command line
/// writes them; [`Error::message`] names them as a given [`Surface`] does.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A range without exactly two numbers.
    #[error("{}: give two numbers, LO and HI (got {got})", flag(key))]
    Range {
        /// The range's key (`range_kmh`).
        key: &'static str,
        /// How many numbers it had.
        got: usize,
    },
    /// A `--case` other than the paper's.
    #[error("--case {0}: the paper's cases are 1, 2 and 3")]
    Case(u8),
    /// `--case` and `--manoeuvre` together.
    #[error("--case and --manoeuvre: give one of them")]
    CaseAndManoeuvre,
    /// An RK4 step with the Dormand–Prince integrator.
    #[error("--dt-s is the RK4 step; with --integrator dopri5 use --rtol")]
    StepWithDopri5,
    /// Flags the search refuses, each with what is allowed, one per line.
    #[error("{}", .0.join("\n"))]
    Flags(Vec<String>),
    /// The vehicle or the run, as the scenario layer checks it.
    #[error(transparent)]
    Scenario(#[from] crate::scenario::Error),
    /// The one-run spec of a search, as the sweep layer checks it.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::Error),
    /// The simulation could not be run. Its cause is in the message and not a `source`,
    /// which a printed chain (`{:#}`) would show twice.
    #[error("simulation failed: {0}")]
    Simulation(crate::sim::SimError),
    /// The lane-change search could not be run.
    #[error(transparent)]
    LaneChange(crate::analysis::Error),
    /// A run's record that cannot be read back into its request.
    #[error("{}: {message}", path.display())]
    Record {
        /// The record's file.
        path: std::path::PathBuf,
        /// What is wrong with it.
        message: String,
    },
}

impl From<crate::sim::SimError> for Error {
    fn from(e: crate::sim::SimError) -> Self {
        Error::Simulation(e)
    }
}

/// Where a request was written, which decides how an error names its inputs: a flag
/// (`--range-kmh`) of the command line, or a keyword (`range_kmh`) of Python.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Surface {
    /// `rollsweep`'s flags.
    CommandLine,
    /// The Python functions' keywords.
    Python,
}

/// The flag of `key`: `--range-kmh` for `range_kmh`.
pub fn flag(key: &str) -> String {
    format!("--{}", key.replace('_', "-"))
}

/// Where the command line's problems come from, as their list names it.
const COMMAND_LINE: &str = "command line";

impl Error {
    /// The message, its inputs named as `surface` writes them. On the command line it is
    /// the `Display` text; from Python the flags a request names are its keywords, and
    /// the list of problems comes from the keywords, not the command line.
    pub fn message(&self, surface: Surface) -> String {
        if surface == Surface::CommandLine {
            return self.to_string();
        }
        match self {
            Error::Range { key, got } => format!("{key}: give two numbers, LO and HI (got {got})"),
            Error::Case(case) => format!("case={case}: the paper's cases are 1, 2 and 3"),
            Error::CaseAndManoeuvre => "case and manoeuvre: give one of them".into(),
            Error::StepWithDopri5 => "dt_s is the RK4 step; with integrator=\"dopri5\" use rtol".into(),
            Error::Scenario(crate::scenario::Error::Fields { origin, fields }) if origin == COMMAND_LINE => {
                crate::scenario::Error::Fields { origin: "keywords".into(), fields: fields.clone() }
                    .to_string()
            }
            other => other.to_string(),
        }
    }
}

/// The outcome of a request.
pub type Result<T, E = Error> = std::result::Result<T, E>;

use crate::analysis::threshold::CriterionKind;
use crate::jobs::studies::{CalibrationJob, ThresholdJob};
use crate::model::course::Standard;
use crate::model::quantity::Choice;
use crate::output::studies::{CalibrationRow, ThresholdRow};
use crate::scenario::FieldError;
use crate::sim::DEFAULT_TRACE_RATE_HZ;
use crate::sweep::plan::{Inputs, Plan};
use crate::sweep::spec::{CalibrateSection, SpecFile, ThresholdSection};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::Args;
use serde::{Deserialize, Serialize};

/// clap's parser of a library [`Choice`]: its names, each with its line of help, and its
/// aliases. Every flag that picks from a list reads through this one adapter.
pub fn choice<T: Choice>() -> impl TypedValueParser<Value = T> {
    let values = T::ALL.iter().map(|c| {
        PossibleValue::new(c.name()).help(c.doc().trim_end_matches('.')).aliases(c.aliases().iter().copied())
    });
    PossibleValuesParser::new(values).map(|name| T::from_name(&name).expect("clap checked the name"))
}

/// serde's reading of a [`Choice`] keyword: the same names and aliases as its flag.
fn named_one<'de, D: serde::Deserializer<'de>, T: Choice>(d: D) -> Result<T, D::Error> {
    let name = String::deserialize(d)?;
    T::from_name(&name).ok_or_else(|| serde::de::Error::custom(unknown_choice::<T>(&name)))
}

/// What to say of `name`, which names no `T`: every name once, and the nearest where one
/// is close (by the helper that answers unknown keys; a hyphen may stand for `_`).
pub fn unknown_choice<T: Choice>(name: &str) -> String {
    let spellings = [name, &name.replace('-', "_")];
    let names = T::ALL.iter().map(|c| c.name());
    let hint = crate::scenario::input::locate::nearest(&spellings, names)
        .map(|n| format!("; did you mean `{n}`?"))
        .unwrap_or_default();
    format!("`{name}` is not one of: {}{hint}", T::names())
}

/// [`named_one`] of an optional keyword (`None` leaves the default).
fn named<'de, D: serde::Deserializer<'de>, T: Choice>(d: D) -> Result<Option<T>, D::Error> {
    match Option::<String>::deserialize(d)? {
        None => Ok(None),
        Some(name) => {
            T::from_name(&name).map(Some).ok_or_else(|| serde::de::Error::custom(unknown_choice::<T>(&name)))
        }
    }
}

/// The name of a [`Choice`], as its keyword and flag take it (the record of a run writes it).
fn name_of<S: serde::Serializer, T: Choice>(choice: &T, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(choice.name())
}

/// [`name_of`] of an optional choice (`None`, the default, is written as null).
fn name_of_some<S: serde::Serializer, T: Choice>(choice: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
    match choice {
        Some(c) => s.serialize_some(c.name()),
        None => s.serialize_none(),
    }
}

/// `rollsweep sim`'s run, with the rate of its trace. Serialized, it is the run's record:
/// every flag under its keyword, null where the flag was left to its default, which
/// [`SimRequest::from_record`] reads back into the same run.
#[derive(Debug, Clone, PartialEq, Args, Deserialize, Serialize)]
#[serde(default)]
pub struct SimRequest {
    /// The run.
    #[command(flatten)]
    #[serde(flatten)]
    pub run: RunOptions,
    /// Trace output rate (Hz).
    #[arg(long, default_value_t = DEFAULT_TRACE_RATE_HZ)]
    pub trace_rate_hz: f64,
}

impl Default for SimRequest {
    fn default() -> Self {
        defaults()
    }
}

/// The request the command line parses from no flags: every default as clap holds it.
fn defaults<T: Args + clap::FromArgMatches>() -> T {
    let command = T::augment_args(clap::Command::new("defaults"));
    let matches = command.try_get_matches_from(["defaults"]).expect("no flag of a run is required");
    T::from_arg_matches(&matches).expect("every flag of a run has a default or is optional")
}

/// The record of one run, as `rollsweep sim --json` prints it under `input` and a trace
/// carries it in its `rollsweep.run` metadata: the run's description (the resolved
/// amplitude, height, method, duration) and, under `request`, every flag it was run with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// The resolved description.
    #[serde(flatten)]
    pub description: crate::scenario::RunDescription,
    /// Every input of the run, under its keyword (null: the flag's default).
    pub request: SimRequest,
}

impl SimRequest {
    /// The record of this request's run `input`, whose vehicle goes by `vehicle`.
    pub fn record(&self, input: &crate::sim::RunInput, vehicle: &str) -> RunRecord {
        RunRecord { description: crate::scenario::RunDescription::of(input, vehicle), request: self.clone() }
    }

    /// The request a run's record holds, read from `path`: the JSON `rollsweep sim --json`
    /// printed (its `input.request`), or the Parquet trace `rollsweep sim --trace` wrote
    /// (its `rollsweep.run` metadata). A key the request does not know is refused, so
    /// nothing the record holds is dropped.
    pub fn from_record(path: &std::path::Path) -> Result<Self> {
        let fail = |message: String| Error::Record { path: path.to_path_buf(), message };
        let text = if path.extension().is_some_and(|e| e == "parquet") {
            let (_, _, meta) = crate::output::parquet::read_file(path).map_err(|e| fail(e.to_string()))?;
            meta.get("rollsweep.run").cloned().ok_or_else(|| {
                fail("a Parquet file without `rollsweep.run` metadata: not a trace of `rollsweep sim`".into())
            })?
        } else {
            std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?
        };
        let record: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| fail(format!("not JSON: {e}")))?;
        let request =
            record.pointer("/input/request").or_else(|| record.get("request")).ok_or_else(|| {
                fail("no `input.request` (sim --json) or `request` (a trace's record) in it".into())
            })?;
        let known = serde_json::to_value(Self::default()).expect("JSON of plain data");
        let unknown: Vec<_> = request
            .as_object()
            .ok_or_else(|| fail("`request` is not an object of keywords".into()))?
            .keys()
            .filter(|k| known.get(k.as_str()).is_none())
            .map(|k| format!("`{k}`"))
            .collect();
        if !unknown.is_empty() {
            let message = format!("this version of rollsweep does not know {}", unknown.join(", "));
            return Err(fail(message));
        }
        serde_json::from_value(request.clone()).map_err(|e| fail(format!("`request`: {e}")))
    }

    /// Runs the simulation (with a trace at `trace_rate_hz` when `trace`): the input, the
    /// vehicle's name and the output. Errors are the command line's messages.
    pub fn simulate(&self, trace: bool) -> Result<(crate::sim::RunInput, String, crate::sim::RunOutput)> {
        let request = self.run.request(trace.then_some(self.trace_rate_hz))?;
        let input = request.resolve(COMMAND_LINE)?;
        let vehicle =
            request.vehicle.clone().unwrap_or_else(|| crate::scenario::vehicles::DEFAULT_VEHICLE.into());
        let out = crate::sim::simulate(&input)?;
        Ok((input, vehicle, out))
    }
}

/// `rollsweep threshold`: the lowest value of `axis` in `range` at which a run meets
/// `criterion`.
#[derive(Debug, Clone, PartialEq, Args, Deserialize)]
#[serde(default)]
pub struct ThresholdRequest {
    /// The fixed parameters of the run.
    #[command(flatten)]
    #[serde(flatten)]
    pub run: RunOptions,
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
    #[serde(deserialize_with = "named_one")]
    pub criterion: CriterionKind,
    /// The |RI| level for --criterion ri-at-least.
    #[arg(long)]
    pub ri_at_least: Option<f64>,
    /// Points of the coarse scan that brackets the first crossing.
    #[arg(long, default_value_t = crate::analysis::threshold::DEFAULT_SCAN_POINTS)]
    pub scan_points: usize,
}

impl Default for ThresholdRequest {
    fn default() -> Self {
        Self {
            run: RunOptions::default(),
            axis: "speed_kmh".into(),
            range: Vec::new(),
            tolerance: None,
            criterion: CriterionKind::Rollover,
            ri_at_least: None,
            scan_points: crate::analysis::threshold::DEFAULT_SCAN_POINTS,
        }
    }
}

/// `rollsweep calibrate`: the value of `parameter` in `range` that makes a run's `metric`
/// equal `target`.
#[derive(Debug, Clone, Default, PartialEq, Args, Deserialize)]
#[serde(default)]
pub struct CalibrateRequest {
    /// The fixed parameters of the run.
    #[command(flatten)]
    #[serde(flatten)]
    pub run: RunOptions,
    /// The calibrated parameter (any numeric parameter, e.g. amplitude_deg).
    #[arg(long, required = true)]
    pub parameter: Option<String>,
    /// The run metric to match (peak_roll_deg, peak_ri, peak_ay_g, ...).
    #[arg(long, required = true)]
    pub metric: Option<String>,
    /// Its target value.
    #[arg(long, required = true)]
    pub target: Option<f64>,
    /// Search range of the parameter.
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], required = true)]
    pub range: Vec<f64>,
    /// Bracket width to stop at [default: 1e-7 of the range].
    #[arg(long)]
    pub tolerance: Option<f64>,
}

/// `rollsweep lane-change`: the highest entry speed at which the closed-loop driver takes
/// the vehicle through an ISO 3888 track without a cone strike or a rollover.
#[derive(Debug, Clone, PartialEq, Args, Deserialize)]
#[serde(default)]
pub struct LaneChangeRequest {
    /// The track.
    #[arg(long, value_parser = choice::<Standard>())]
    #[serde(deserialize_with = "named_one")]
    pub standard: Standard,
    /// The vehicle: a library name or a vehicle file [default: paper_sedan].
    #[arg(long)]
    pub vehicle: Option<String>,
    /// The driver (and --direction).
    #[command(flatten)]
    #[serde(flatten)]
    pub driver: DriverOptions,
    /// Entry speeds searched (km/h).
    #[arg(long, num_args = 2, value_names = ["LO", "HI"], default_values_t = crate::analysis::lane_change::DEFAULT_RANGE_KMH)]
    pub range_kmh: Vec<f64>,
    /// Bracket width to stop at (km/h).
    #[arg(long, default_value_t = crate::analysis::lane_change::DEFAULT_TOLERANCE_KMH)]
    pub tolerance_kmh: f64,
    /// The speed: constant, or a coast from gate 1, as the standards' throttle release.
    #[arg(long, value_parser = choice::<LaneSpeed>(), default_value = "constant")]
    #[serde(deserialize_with = "named_one")]
    pub speed: LaneSpeed,
    /// Changes to the vehicle.
    #[command(flatten)]
    #[serde(flatten)]
    pub tweaks: VehicleTweaks,
}

impl Default for LaneChangeRequest {
    fn default() -> Self {
        Self {
            standard: Standard::Iso3888_1,
            vehicle: None,
            driver: DriverOptions::default(),
            range_kmh: crate::analysis::lane_change::DEFAULT_RANGE_KMH.to_vec(),
            tolerance_kmh: crate::analysis::lane_change::DEFAULT_TOLERANCE_KMH,
            speed: LaneSpeed::Constant,
            tweaks: VehicleTweaks::default(),
        }
    }
}

/// The speed of a lane-change search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LaneSpeed {
    /// The entry speed held through the track.
    #[default]
    Constant,
    /// The throttle released as the car reaches gate 1.
    Coast,
}

impl LaneSpeed {
    /// The speed program of every run.
    fn program(self) -> crate::model::speed::SpeedProgram {
        use crate::model::speed::{SpeedMode, SpeedProgram};
        match self {
            LaneSpeed::Constant => SpeedProgram::CONSTANT,
            LaneSpeed::Coast => SpeedProgram { mode: SpeedMode::Coast, ..SpeedProgram::CONSTANT },
        }
    }
}

impl crate::model::quantity::Choice for LaneSpeed {
    const ALL: &'static [Self] = &[LaneSpeed::Constant, LaneSpeed::Coast];
    fn name(self) -> &'static str {
        match self {
            LaneSpeed::Constant => "constant",
            LaneSpeed::Coast => "coast",
        }
    }
    fn doc(self) -> &'static str {
        match self {
            LaneSpeed::Constant => "The entry speed held through the track (default).",
            LaneSpeed::Coast => "The throttle released as the car reaches gate 1.",
        }
    }
}

/// The two numbers LO and HI of the range `key`.
fn pair(values: &[f64], key: &'static str) -> Result<[f64; 2]> {
    match values {
        [lo, hi] => Ok([*lo, *hi]),
        other => Err(Error::Range { key, got: other.len() }),
    }
}

/// The inputs of `request`'s run (its steering table and vehicle file), read while it is
/// checked as a run.
fn run_inputs(request: &crate::scenario::RunRequest) -> Result<Inputs> {
    let input = request.resolve(COMMAND_LINE)?;
    let table = match &input.manoeuvre {
        crate::model::manoeuvre::Manoeuvre::Table(t) => Some(t.clone()),
        _ => None,
    };
    let mut vehicle_files = std::collections::BTreeMap::new();
    if let Some(reference) = request.vehicle.as_ref().filter(|r| crate::scenario::vehicles::is_file(r)) {
        let file = crate::scenario::vehicles::resolve(reference, std::path::Path::new("."))?;
        vehicle_files.insert(reference.clone(), file.params);
    }
    Ok(Inputs { table, vehicle_files, tyre_files: Default::default() })
}

/// The plan of the one-run search `run` with the section `section` adds to its spec. The
/// run and the section are checked together: every problem is reported at once, each
/// named by its flag.
fn search_plan(run: &RunOptions, section: impl FnOnce(&mut SpecFile) -> Vec<FieldError>) -> Result<Plan> {
    let request = run.request(None)?;
    let (inputs, mut fields) = match run_inputs(&request) {
        Ok(inputs) => (inputs, Vec::new()),
        Err(Error::Scenario(crate::scenario::Error::Fields { fields, .. })) => (Inputs::default(), fields),
        Err(e) => return Err(e),
    };
    let run_ok = fields.is_empty();
    let mut spec = SpecFile::single("cli", &request);
    let missing = section(&mut spec);
    let section_ok = missing.is_empty();
    fields.extend(missing);
    if section_ok {
        match Plan::from_spec(&spec, inputs, 1) {
            Ok(plan) if run_ok => return Ok(plan),
            Ok(_) => {}
            // The run's own problems are already listed, under the run's flags.
            Err(problems) => fields.extend(problems.into_iter().filter_map(|p| flag_problem(p, run_ok))),
        }
    }
    Err(crate::scenario::Error::Fields { origin: COMMAND_LINE.into(), fields }.into())
}

/// A problem of a one-run search spec, named by the flag that sets its key: the search
/// section's keys are flags of their own, the run's keep their key (and are dropped
/// unless `with_run`).
fn flag_problem(p: crate::sweep::problem::Problem, with_run: bool) -> Option<FieldError> {
    let key = p.path.to_string();
    let (section, leaf) = key.split_once('.').unwrap_or(("", &key));
    match section {
        "threshold" | "calibrate" => {
            Some(FieldError::new(format!("--{}", leaf.replace('_', "-")), p.message))
        }
        _ => with_run.then(|| FieldError::new(key.clone(), p.message)),
    }
}

/// The two numbers of a range flag, or the problem with it.
fn pair_or(values: &[f64], flag: &'static str, problems: &mut Vec<FieldError>) -> [f64; 2] {
    match values {
        [lo, hi] => [*lo, *hi],
        _ => {
            problems
                .push(FieldError::new(flag, format!("give two numbers, LO and HI (got {})", values.len())));
            [0.0, 1.0]
        }
    }
}

/// A flag the search cannot go without, or the problem of its absence.
fn required_or<T: Clone>(
    value: &Option<T>,
    flag: &'static str,
    fallback: T,
    problems: &mut Vec<FieldError>,
) -> T {
    value.clone().unwrap_or_else(|| {
        problems.push(FieldError::new(flag, "is required"));
        fallback
    })
}

/// The threshold search `args` asks for, run: its plan and its row.
pub fn threshold(args: &ThresholdRequest) -> Result<(Plan, ThresholdRow)> {
    let plan = search_plan(&args.run, |spec| {
        let mut problems = Vec::new();
        let [lo, hi] = pair_or(&args.range, "--range", &mut problems);
        // --ri-at-least alone means that criterion (the default is rollover).
        let criterion = match (args.criterion, args.ri_at_least) {
            (CriterionKind::Rollover, Some(_)) => CriterionKind::RiAtLeast,
            (kind, _) => kind,
        };
        spec.threshold = Some(ThresholdSection {
            axis: args.axis.clone(),
            range: [lo, hi],
            tolerance: args.tolerance.unwrap_or((hi - lo).abs() / 1000.0),
            criterion: crate::model::quantity::Named::of(criterion),
            ri_at_least: args.ri_at_least,
            scan_points: Some(args.scan_points),
        });
        problems
    })?;
    let row = ThresholdJob::new(&plan, "", "").compute_row(0);
    Ok((plan, row))
}

/// The calibration `args` asks for, run: its plan and its row.
pub fn calibrate(args: &CalibrateRequest) -> Result<(Plan, CalibrationRow)> {
    let plan = search_plan(&args.run, |spec| {
        let mut problems = Vec::new();
        spec.calibrate = Some(CalibrateSection {
            parameter: required_or(&args.parameter, "--parameter", String::new(), &mut problems),
            metric: required_or(&args.metric, "--metric", String::new(), &mut problems),
            target: required_or(&args.target, "--target", 0.0, &mut problems),
            range: pair_or(&args.range, "--range", &mut problems),
            tolerance: args.tolerance,
        });
        problems
    })?;
    let row = CalibrationJob::new(&plan, "", "").compute_row(0);
    Ok((plan, row))
}

/// The lane-change search `args` asks for, run. Problems are named by flag.
pub fn lane_change(args: &LaneChangeRequest) -> Result<crate::analysis::lane_change::LaneChange> {
    use crate::analysis::lane_change::{run, Options};
    use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, Steering};
    // --set takes the driver's parameters as well as the vehicle's.
    let is_driver = |k: &str| crate::scenario::manoeuvre::parameter(k).is_some();
    let (driver_set, vehicle_set): (Vec<_>, Vec<_>) =
        args.tweaks.set.iter().cloned().partition(|(k, _)| is_driver(k));
    let tweaks = VehicleTweaks { set: vehicle_set, ..args.tweaks.clone() };
    let vehicle = tweaks.vehicles(args.vehicle.as_slice())?.remove(0);
    let kind = match args.standard {
        Standard::Iso3888_1 => ManoeuvreKind::Iso3888_1,
        Standard::Iso3888_2 => ManoeuvreKind::Iso3888_2,
    };
    let mut spec = ManoeuvreSpec::of_kind(kind);
    args.driver.apply(&mut spec);
    for (key, value) in &driver_set {
        let p = crate::scenario::manoeuvre::parameter(key).expect("partitioned on it");
        spec.set_parameter(p, *value);
    }
    let flag = |key: &str| format!("--{}", key.replace('_', "-"));
    let resolved = spec.resolve(None, &Steering::without_delta03g(vehicle.params.steering_ratio), "");
    let mut problems: Vec<String> = match &resolved {
        Ok(_) => Vec::new(),
        Err(e) => e.iter().map(|e| format!("{}: {}", flag(&e.key), e.message)).collect(),
    };
    problems.extend(not_the_drivers(&driver_set));
    let [lo, hi] = pair(&args.range_kmh, "range_kmh")?;
    if !(lo > 0.0 && hi > lo && hi <= 500.0) {
        problems.push(format!("--range-kmh {lo} {hi}: allowed is 0 < LO < HI <= 500 km/h"));
    }
    if !(args.tolerance_kmh > 0.0 && args.tolerance_kmh.is_finite()) {
        problems.push(format!("--tolerance-kmh {}: allowed is a number > 0 km/h", args.tolerance_kmh));
    }
    let manoeuvre = match resolved {
        Ok(m) if problems.is_empty() => m,
        _ => return Err(Error::Flags(problems)),
    };
    let opts = Options {
        manoeuvre,
        range_kmh: [lo, hi],
        tolerance_kmh: args.tolerance_kmh,
        config: crate::sim::SimConfig { speed: args.speed.program(), ..Default::default() },
        release_at_gate_1: true,
    };
    run(&vehicle, &opts).map_err(Error::LaneChange)
}

/// A problem for each `--set` key of a lane change that is a manoeuvre parameter but not
/// the driver's: the track fixes the steering, and `--speed` the speed program, so such a
/// key would change nothing.
fn not_the_drivers(set: &[(String, f64)]) -> Vec<String> {
    use crate::scenario::manoeuvre::{parameter, DRIVER_PARAMETERS};
    set.iter()
        .filter(|(k, _)| parameter(k).is_some_and(|p| !DRIVER_PARAMETERS.contains(p)))
        .map(|(k, _)| {
            format!(
                "--set {k}: is not a driver parameter; a lane change takes the driver's and the vehicle's \
                 (its track fixes the steering, and --speed its speed program)"
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[test]
    fn a_lane_change_refuses_a_manoeuvre_or_speed_key_it_would_ignore() {
        let set = vec![("speed_start_s".into(), f64::NAN), ("preview_time_s".into(), 0.5)];
        let tweaks = VehicleTweaks { set, ..Default::default() };
        let e = lane_change(&LaneChangeRequest { tweaks, ..Default::default() }).unwrap_err().to_string();
        assert!(e.contains("--set speed_start_s: is not a driver parameter"), "{e}");
        assert!(!e.contains("preview_time_s"), "a driver key is taken: {e}");
    }

    #[derive(Parser)]
    struct One<T: Args> {
        #[command(flatten)]
        request: T,
    }

    fn parsed<T: Args>(args: &[&str]) -> T {
        One::<T>::try_parse_from(std::iter::once("t").chain(args.iter().copied())).unwrap().request
    }

    /// What the binary prints for `e` (`{:#}` of anyhow): its message, then each source's.
    fn chain(e: &dyn std::error::Error) -> String {
        let mut text = e.to_string();
        let mut next = e.source();
        while let Some(cause) = next {
            text = format!("{text}: {cause}");
            next = cause.source();
        }
        text
    }

    #[test]
    fn a_printed_error_chain_shows_each_cause_once() {
        use crate::analysis::Error as Study;
        let sim = crate::sim::SimError::Setting { field: "dt_s", value: 0.0, allowed: "(0, 1] s".into() };
        let delta = crate::scenario::Delta03gError::Rate(0.0);
        let errors: [Error; 3] = [
            sim.clone().into(),
            Error::LaneChange(Study::SimAt { speed_kmh: 80.0, cause: sim }),
            Error::LaneChange(Study::Delta03g { vehicle: "sedan".into(), cause: delta }),
        ];
        for e in &errors {
            assert_eq!(chain(e), e.to_string());
        }
    }

    #[test]
    fn the_trigger_flags_help_states_the_registrys_default() {
        use clap::CommandFactory;
        let command = One::<SimRequest>::command();
        let flag = command.get_arguments().find(|a| a.get_id() == "roll_rate_trigger_deg_s").unwrap();
        let help = flag.get_help().unwrap().to_string();
        let default = crate::scenario::manoeuvre::ROLL_RATE_TRIGGER_DEG_S.setting.default;
        assert!(help.ends_with(&format!("[default: {default}]")), "{help}");
    }

    #[test]
    fn a_python_error_names_the_keyword_where_the_command_line_names_the_flag() {
        let short = LaneChangeRequest { range_kmh: vec![50.0], ..Default::default() };
        let e = lane_change(&short).unwrap_err();
        assert_eq!(e.message(Surface::CommandLine), "--range-kmh: give two numbers, LO and HI (got 1)");
        assert_eq!(e.to_string(), e.message(Surface::CommandLine));
        assert_eq!(e.message(Surface::Python), "range_kmh: give two numbers, LO and HI (got 1)");
        let slow =
            SimRequest { run: RunOptions { speed_kmh: -3.0, ..Default::default() }, ..Default::default() };
        let e = slow.simulate(false).unwrap_err();
        assert!(e.to_string().starts_with("command line: 1 invalid value"), "{e}");
        let python = e.message(Surface::Python);
        assert!(
            python.starts_with("keywords: 1 invalid value") && python.contains("`speed_kmh`"),
            "{python}"
        );
        for e in [Error::Case(4), Error::CaseAndManoeuvre, Error::StepWithDopri5] {
            let python = e.message(Surface::Python);
            assert!(!python.contains("--") && !python.contains("command line"), "{python}");
        }
    }

    #[test]
    fn each_request_has_the_command_lines_defaults() {
        assert_eq!(parsed::<SimRequest>(&[]), SimRequest::default());
        let threshold = ThresholdRequest { range: vec![40.0, 200.0], ..Default::default() };
        assert_eq!(parsed::<ThresholdRequest>(&["--range", "40", "200"]), threshold);
        let calibrate = CalibrateRequest {
            parameter: Some("amplitude_deg".into()),
            metric: Some("peak_roll_deg".into()),
            target: Some(4.0),
            range: vec![1.0, 15.0],
            ..Default::default()
        };
        let flags = [
            "--parameter",
            "amplitude_deg",
            "--metric",
            "peak_roll_deg",
            "--target",
            "4",
            "--range",
            "1",
            "15",
        ];
        assert_eq!(parsed::<CalibrateRequest>(&flags), calibrate);
        let lane = LaneChangeRequest { standard: Standard::Iso3888_2, ..Default::default() };
        assert_eq!(parsed::<LaneChangeRequest>(&["--standard", "iso3888-2"]), lane);
    }

    #[test]
    fn keywords_and_flags_give_the_same_request() {
        let flags = parsed::<ThresholdRequest>(&[
            "--manoeuvre",
            "sine-with-dwell",
            "--speed-kmh",
            "70",
            "--set",
            "dwell_s=0.3",
            "--range",
            "1",
            "2",
            "--criterion",
            "ri-at-least",
            "--ri-at-least",
            "0.9",
            "--kinematics",
            "paper",
            "--preview-time-s",
            "0.5",
        ]);
        let keywords: ThresholdRequest = serde_json::from_value(serde_json::json!({
            "manoeuvre": "sine_with_dwell", "speed_kmh": 70, "set": {"dwell_s": "0.3"}, "range": [1, 2],
            "criterion": "ri_at_least", "ri_at_least": 0.9, "kinematics": "paper", "preview_time_s": 0.5,
        }))
        .unwrap();
        assert_eq!(keywords, flags);
    }

    #[test]
    fn a_bad_choice_or_number_names_what_is_allowed() {
        let e =
            serde_json::from_value::<SimRequest>(serde_json::json!({"kinematics": "sideways"})).unwrap_err();
        assert!(e.to_string().contains("`sideways` is not one of: body, paper"), "{e}");
        let e = serde_json::from_value::<SimRequest>(serde_json::json!({"set": {"height_m": "tall"}}))
            .unwrap_err();
        assert!(e.to_string().contains("height_m=tall: `tall` is not a number"), "{e}");
        let short = ThresholdRequest { range: vec![40.0], ..Default::default() };
        assert!(threshold(&short)
            .unwrap_err()
            .to_string()
            .contains("`--range`: give two numbers, LO and HI (got 1)"));
        let e = calibrate(&CalibrateRequest { range: vec![1.0, 2.0], ..Default::default() }).unwrap_err();
        let e = e.to_string();
        for flag in ["--parameter", "--metric", "--target"] {
            assert!(e.contains(&format!("`{flag}`: is required")), "{e}");
        }
        let tweaks = VehicleTweaks { set: vec![("preview_time_s".into(), -1.0)], ..Default::default() };
        let e = lane_change(&LaneChangeRequest { tweaks, ..Default::default() }).unwrap_err().to_string();
        assert!(e.contains("--preview-time-s: -1 is out of range"), "--set reaches the driver: {e}");
        // The run's problems and the search's, together, each by its flag.
        let run = RunOptions { speed_kmh: 900.0, ..Default::default() };
        let both =
            ThresholdRequest { run, axis: "speed".into(), range: vec![1.0, 2.0], ..Default::default() };
        let e = threshold(&both).unwrap_err().to_string();
        assert!(e.starts_with("command line: 2 invalid values"), "{e}");
        assert!(
            e.contains("`speed_kmh`: 900 is out of range")
                && e.contains("`--axis`: `speed` is not a parameter"),
            "{e}"
        );
        let wrong = RunOptions { case: Some(4), ..Default::default() };
        assert!(wrong
            .request(None)
            .unwrap_err()
            .to_string()
            .contains("--case 4: the paper's cases are 1, 2 and 3"));
    }
}
