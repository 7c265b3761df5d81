//! The engine's jobs: what one item of a plan is — a run, a threshold search, or a
//! calibration — and the static measures every row carries, computed once per vehicle.

pub mod runs;
pub mod studies;

use crate::engine::Result;
use crate::engine::{self, Identity, Options, Progress, Report};
use crate::model::params::VehicleParams;
use crate::model::steady::{static_measures, StaticMeasures};
use crate::sweep::plan::{Plan, Study};

/// Static measures by vehicle: a sweep over speed and amplitude has one vehicle, so the
/// equilibrium solves (about 0.1 ms) run once, not once per run.
#[derive(Default)]
pub struct StaticCache(crate::scenario::cache::PerVehicle<StaticMeasures>);

impl StaticCache {
    /// The static measures of `p`.
    pub fn get(&self, p: &VehicleParams) -> StaticMeasures {
        self.0.get(p, static_measures)
    }
}

/// The identity of a plan read from `spec_file` with text `spec_text`.
pub fn identity(plan: &Plan, spec_file: &str, spec_text: &str) -> Identity {
    Identity {
        name: plan.name.clone(),
        description: plan.description.clone(),
        spec_file: spec_file.to_string(),
        spec_text: spec_text.to_string(),
        spec_hash: plan.spec_hash.clone(),
        resolved: plan.resolved.clone(),
    }
}

/// Runs `plan` with the job its study calls for: runs, threshold searches or calibrations,
/// into `opts.out_dir` (resuming what is there), and reports what it did.
///
/// ```
/// let dir = std::env::temp_dir().join(format!("rollsweep-doctest-{}", std::process::id()));
/// let spec = dir.join("speeds.toml");
/// std::fs::create_dir_all(&dir).unwrap();
/// let text = "name = \"speeds\"\n[manoeuvre]\nkind = \"case2\"\n[sim]\nt_end_s = 3\n\
///             [[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 80]\n";
/// std::fs::write(&spec, text).unwrap();
/// let plan = rollsweep::load_sweep(&spec, 1000).unwrap();
/// assert_eq!(plan.total, 2);
/// let opts = rollsweep::Options::new(dir.join("out"), 1);
/// let report = rollsweep::run_plan(&plan, "speeds.toml", text, &opts, &rollsweep::engine::Quiet).unwrap();
/// assert!(report.complete && report.computed == 2);
/// assert!(dir.join("out/runs.parquet").exists());
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn run_plan(
    plan: &Plan,
    spec_file: &str,
    spec_text: &str,
    opts: &Options,
    progress: &dyn Progress,
) -> Result<Report> {
    match &plan.study {
        Study::Runs => engine::run(&runs::RunJob::new(plan, spec_file, spec_text), opts, progress),
        Study::Threshold { .. } => {
            engine::run(&studies::ThresholdJob::new(plan, spec_file, spec_text), opts, progress)
        }
        Study::Calibrate { .. } => {
            engine::run(&studies::CalibrationJob::new(plan, spec_file, spec_text), opts, progress)
        }
    }
}

/// The items `indices` of `plan` computed into memory on `threads` threads (0: every
/// core): the rows its table holds at those indices, with the same schema and values.
pub fn collect_items(
    plan: &Plan,
    spec_file: &str,
    spec_text: &str,
    indices: &[u64],
    threads: usize,
) -> Result<arrow_array::RecordBatch> {
    use engine::memory::collect_items as items;
    match &plan.study {
        Study::Runs => items(&runs::RunJob::new(plan, spec_file, spec_text), indices, threads),
        Study::Threshold { .. } => {
            items(&studies::ThresholdJob::new(plan, spec_file, spec_text), indices, threads)
        }
        Study::Calibrate { .. } => {
            items(&studies::CalibrationJob::new(plan, spec_file, spec_text), indices, threads)
        }
    }
}

/// [`run_plan`] into memory: every item of `plan` computed on `threads` threads (0: every
/// core), the main table returned with the schema and values its Parquet file would have.
/// Traces are not kept (a sweep with traces runs into a directory).
pub fn collect_plan(
    plan: &Plan,
    spec_file: &str,
    spec_text: &str,
    threads: usize,
    stop: Option<&std::sync::atomic::AtomicBool>,
    progress: &dyn Progress,
) -> Result<engine::memory::Collected> {
    use engine::memory::collect;
    match &plan.study {
        Study::Runs => collect(&runs::RunJob::new(plan, spec_file, spec_text), threads, stop, progress),
        Study::Threshold { .. } => {
            collect(&studies::ThresholdJob::new(plan, spec_file, spec_text), threads, stop, progress)
        }
        Study::Calibrate { .. } => {
            collect(&studies::CalibrationJob::new(plan, spec_file, spec_text), threads, stop, progress)
        }
    }
}
