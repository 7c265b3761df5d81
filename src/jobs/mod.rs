//! The engine's jobs: what one item of a plan is — a run, a threshold search, or a
//! calibration — and the static measures every row carries, computed once per vehicle.

pub mod runs;
pub mod studies;

use crate::engine::{self, Identity, Options, Progress, Report};
use crate::error::Result;
use crate::model::params::VehicleParams;
use crate::model::steady::{static_measures, StaticMeasures};
use crate::sweep::plan::{Plan, Study};

/// Static measures by vehicle: a sweep over speed and amplitude has one vehicle, so the
/// equilibrium solves (about 0.6 ms) run once, not once per run.
#[derive(Default)]
pub struct StaticCache(crate::cache::PerVehicle<StaticMeasures>);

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

/// Runs `plan` with the job its study calls for: runs, threshold searches or calibrations.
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

/// Runs the sweep spec `file` into `opts.out_dir` (or `results_root/<name>/` when that is
/// empty), with a progress bar when `show_progress`; returns the sweep's name, what one
/// item is called (`runs`, `searches`, ...) and the report.
pub fn run_file(
    file: &std::path::Path,
    max_runs: u64,
    results_root: &std::path::Path,
    mut opts: Options,
    show_progress: bool,
) -> Result<(String, &'static str, Report)> {
    let plan = crate::sweep::load(file, max_runs)?;
    let text = std::fs::read_to_string(file).map_err(|e| crate::error::Error::io(file, e))?;
    if opts.out_dir.as_os_str().is_empty() {
        opts.out_dir = results_root.join(&plan.name);
    }
    let unit = crate::report::item_unit(&plan.study);
    let bar = crate::progress::Bar::new(unit, show_progress);
    let report = run_plan(&plan, &file.display().to_string(), &text, &opts, &bar)?;
    Ok((plan.name, unit, report))
}
