//! The engine's jobs: what one item of a plan is — a run, a threshold search, or a
//! calibration — and the static measures every row carries, computed once per vehicle.

pub mod runs;
pub mod studies;

use crate::engine::{self, Identity, Options, Progress, Report};
use crate::error::Result;
use crate::model::params::{VehicleParams, FIELDS};
use crate::model::steady::{static_measures, StaticMeasures};
use crate::sweep::plan::{Plan, Study};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Static measures by vehicle: a sweep over speed and amplitude has one vehicle, so the
/// equilibrium solves (about 0.6 ms) run once, not once per run. Each entry is computed
/// by the first thread that asks; others asking meanwhile wait for it instead of
/// solving it again. A pure function, so the results do not depend on which thread.
#[derive(Default)]
pub struct StaticCache {
    map: Mutex<HashMap<Vec<u64>, Arc<OnceLock<StaticMeasures>>>>,
}

impl StaticCache {
    /// The static measures of `p`.
    pub fn get(&self, p: &VehicleParams) -> StaticMeasures {
        let key: Vec<u64> = FIELDS.iter().map(|f| f.get(p).to_bits()).collect();
        let entry = self.map.lock().expect("cache lock").entry(key).or_default().clone();
        *entry.get_or_init(|| static_measures(p))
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
