//! Threshold searches and calibrations as engine [`Job`]s: one item per combination of
//! the axes, each a sequential, deterministic search over its own parameter.

use super::runs::guarded;
use super::StaticCache;
use crate::analysis::calibrate::{calibrate, Unmet};
use crate::analysis::threshold::search;
use crate::engine::{Computed, Identity, Job};
use crate::output::runs::Described;
use crate::output::studies::{calibrations_table, thresholds_table, CalibrationRow, ThresholdRow};
use crate::output::table::TableDef;
use crate::sim::RunSummary;
use crate::sweep::error::RunError;
use crate::sweep::grid::{Param, Value};
use crate::sweep::plan::{Plan, PlannedRun, Study};

/// Simulates combination `run` with `param` set to `x`.
fn run_at(plan: &Plan, run: &PlannedRun, param: Param, x: f64) -> Result<RunSummary, RunError> {
    let mut values = run.values.clone();
    values.push((param, Value::Num(x)));
    let input = plan.resolve(&values)?;
    guarded(&input).map(|o| o.summary)
}

/// The vehicle of combination `run` with `param` set to `x` (for its static measures).
fn vehicle_at(
    plan: &Plan,
    run: &PlannedRun,
    param: Param,
    x: Option<f64>,
) -> Option<crate::model::params::VehicleParams> {
    match (param, x) {
        (Param::VehicleParam(_), Some(x)) => {
            let mut values = run.values.clone();
            values.push((param, Value::Num(x)));
            plan.resolve(&values).ok().map(|i| i.vehicle)
        }
        _ => run.input.as_ref().ok().map(|i| i.vehicle.clone()),
    }
}

/// Threshold searches, one per combination.
pub struct ThresholdJob<'a> {
    plan: &'a Plan,
    identity: Identity,
    statics: StaticCache,
}

impl<'a> ThresholdJob<'a> {
    /// The searches of `plan` (whose study must be a threshold).
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        Self { plan, identity: super::identity(plan, spec_file, spec_text), statics: StaticCache::default() }
    }
}

impl Job for ThresholdJob<'_> {
    type Row = ThresholdRow;

    fn table_name(&self) -> &'static str {
        "thresholds"
    }

    fn total(&self) -> u64 {
        self.plan.total
    }

    fn table(&self) -> TableDef<ThresholdRow> {
        let Study::Threshold { axis, .. } = self.plan.study else { unreachable!("a threshold plan") };
        thresholds_table(self.plan, axis)
    }

    fn compute(&self, index: u64) -> Computed<ThresholdRow> {
        Computed { row: self.compute_row(index), trace: None }
    }

    fn traces(&self) -> bool {
        false
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}

impl ThresholdJob<'_> {
    /// The search of combination `index`.
    pub fn compute_row(&self, index: u64) -> ThresholdRow {
        let Study::Threshold { axis, search: s } = self.plan.study else { unreachable!("a threshold plan") };
        let run = self.plan.run(index);
        let outcome = match &run.input {
            Ok(_) => search(&s, |x| run_at(self.plan, &run, axis, x)),
            Err(e) => crate::analysis::threshold::Outcome {
                status: crate::analysis::threshold::Status::Failed,
                value: None,
                bracket: [s.lo, s.hi],
                simulations: 0,
                at_threshold: None,
                message: Some(e.to_string()),
            },
        };
        let statics = vehicle_at(self.plan, &run, axis, outcome.lowest_met()).map(|v| self.statics.get(&v));
        ThresholdRow {
            combo: Described::new(self.plan, &run, statics),
            criterion: s.criterion.to_string(),
            outcome,
        }
    }
}

/// Calibrations, one per combination.
pub struct CalibrationJob<'a> {
    plan: &'a Plan,
    identity: Identity,
    statics: StaticCache,
}

impl<'a> CalibrationJob<'a> {
    /// The calibrations of `plan` (whose study must be a calibration).
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        Self { plan, identity: super::identity(plan, spec_file, spec_text), statics: StaticCache::default() }
    }
}

impl Job for CalibrationJob<'_> {
    type Row = CalibrationRow;

    fn table_name(&self) -> &'static str {
        "calibrations"
    }

    fn total(&self) -> u64 {
        self.plan.total
    }

    fn table(&self) -> TableDef<CalibrationRow> {
        let Study::Calibrate { parameter, metric, target, .. } = &self.plan.study else {
            unreachable!("a calibration plan")
        };
        calibrations_table(self.plan, *parameter, metric, *target)
    }

    fn compute(&self, index: u64) -> Computed<CalibrationRow> {
        Computed { row: self.compute_row(index), trace: None }
    }

    fn traces(&self) -> bool {
        false
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}

impl CalibrationJob<'_> {
    /// The calibration of combination `index`.
    pub fn compute_row(&self, index: u64) -> CalibrationRow {
        let Study::Calibrate { parameter, metric, target, range, tolerance } = &self.plan.study else {
            unreachable!("a calibration plan")
        };
        let run = self.plan.run(index);
        let result = match &run.input {
            Err(e) => Err(Unmet::failed(e.to_string())),
            Ok(_) => calibrate(
                |x| run_at(self.plan, &run, *parameter, x).map(|s| s.metric(metric).unwrap_or(f64::NAN)),
                *target,
                range[0],
                range[1],
                *tolerance,
            )
            .map_err(Unmet::from),
        };
        let value = result.as_ref().ok().map(|c| c.value);
        let statics = vehicle_at(self.plan, &run, *parameter, value).map(|v| self.statics.get(&v));
        CalibrationRow { combo: Described::new(self.plan, &run, statics), result }
    }
}
