//! `thresholds.parquet` and `calibrations.parquet`: one row per combination of the axes —
//! what it was (the searched parameter left out), the result with its final bracket and
//! the simulations spent, the vehicle's static measures, status and message.

use super::runs::{
    described_columns, static_columns, status_columns, summary_column, Described, DescribedOf,
};
use super::table::{Cell, Column, Kind, TableDef};
use crate::analysis::calibrate::{Calibration, Unmet};
use crate::analysis::threshold::Outcome;
use crate::sim::RunSummary;
use crate::sweep::grid::Param;
use crate::sweep::plan::Plan;

/// One threshold search, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdRow {
    /// The combination.
    pub combo: Described,
    /// Criterion, in words.
    pub criterion: String,
    /// The search's result.
    pub outcome: Outcome,
}

/// One calibration, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationRow {
    /// The combination.
    pub combo: Described,
    /// The result, or how it ended when none was found.
    pub result: Result<Calibration, Unmet>,
}

fn at_threshold(r: &ThresholdRow) -> Option<&RunSummary> {
    r.outcome.at_threshold.as_ref()
}

/// The table definition of `thresholds.parquet` for `plan`, searching `axis`.
pub fn thresholds_table(plan: &Plan, axis: Param) -> TableDef<ThresholdRow> {
    let of: DescribedOf<ThresholdRow> = |r| &r.combo;
    let col = axis.column();
    let unit = axis.unit();
    let path = axis.path();
    let mut cols = described_columns(plan, of, false, Some(axis));
    cols.extend([
        Column::new(
            "threshold_axis",
            "",
            Kind::Str,
            false,
            Box::new(move |_: &ThresholdRow| Cell::Str(Some(path.clone()))),
        )
        .doc("The searched parameter's key."),
        Column::new(
            "criterion",
            "",
            Kind::Str,
            false,
            Box::new(|r: &ThresholdRow| Cell::Str(Some(r.criterion.clone()))),
        )
        .doc("The criterion searched for, in words."),
        Column::new(
            format!("threshold_{col}"),
            unit,
            Kind::F64,
            true,
            Box::new(|r: &ThresholdRow| Cell::F64(r.outcome.value)),
        )
        .doc("The lowest value of the searched parameter found to meet the criterion (the bracket's upper end); null unless `status` is `found`: not reached in range, met already at the range's start (`below_range`), or failed. Named after the searched parameter."),
        Column::new(
            format!("bracket_lo_{col}"),
            unit,
            Kind::F64,
            true,
            Box::new(|r: &ThresholdRow| Cell::F64(Some(r.outcome.bracket[0]).filter(|x| x.is_finite()))),
        )
        .doc("Lower end of the final bracket, a value that does not meet the criterion (the range's start if not reached); null for `below_range`, where no value was seen not to meet it."),
        Column::new(
            format!("bracket_hi_{col}"),
            unit,
            Kind::F64,
            false,
            Box::new(|r: &ThresholdRow| Cell::F64(Some(r.outcome.bracket[1]))),
        )
        .doc("Upper end of the final bracket, a value that meets it (the range's end if not reached; for `below_range` the range's start, the bound the threshold is at or below)."),
        Column::new(
            "simulations",
            "",
            Kind::U64,
            false,
            Box::new(|r: &ThresholdRow| Cell::U64(Some(r.outcome.simulations as u64))),
        )
        .doc("Simulations the search spent."),
        summary_column("peak_ri_at_threshold", "1", at_threshold, |s| Some(s.peak_ri)).doc("peak_ri of the run at the threshold."),
        summary_column("peak_roll_deg_at_threshold", "deg", at_threshold, |s| Some(s.peak_roll_deg)).doc("peak_roll_deg of the run at the threshold."),
        summary_column("peak_ay_g_at_threshold", "g", at_threshold, |s| Some(s.peak_ay_g)).doc("peak_ay_g of the run at the threshold."),
        summary_column("wheel_lift_time_s_at_threshold", "s", at_threshold, |s| s.wheel_lift_time_s).doc("wheel_lift_time_s of the run at the threshold."),
        summary_column("rollover_time_s_at_threshold", "s", at_threshold, |s| s.rollover_time_s).doc("rollover_time_s of the run at the threshold."),
    ]);
    cols.extend(static_columns(of));
    let mut status = status_columns(|r: &ThresholdRow| (r.outcome.status.name(), r.outcome.message.clone()));
    let first = status.remove(0).doc(
        "How the search ended: `found` (threshold in range), `below_range` (met already at the range's start: \
         the threshold is at or below `bracket_hi_*`), `not_reached` (not met in range) or `failed`.",
    );
    cols.push(first);
    cols.extend(status);
    TableDef::new(cols)
}

/// The table definition of `calibrations.parquet` for `plan`, calibrating `parameter`
/// so that `metric` hits `target`.
pub fn calibrations_table(
    plan: &Plan,
    parameter: Param,
    metric: &str,
    target: f64,
) -> TableDef<CalibrationRow> {
    let of: DescribedOf<CalibrationRow> = |r| &r.combo;
    let col = parameter.column();
    let unit = parameter.unit();
    let (path, metric) = (parameter.path(), metric.to_string());
    let ok = |r: &CalibrationRow| r.result.as_ref().ok().copied();
    let mut cols = described_columns(plan, of, false, Some(parameter));
    cols.extend([
        Column::new(
            "parameter",
            "",
            Kind::Str,
            false,
            Box::new(move |_: &CalibrationRow| Cell::Str(Some(path.clone()))),
        )
        .doc("The calibrated parameter's key."),
        Column::new(
            "metric",
            "",
            Kind::Str,
            false,
            Box::new(move |_: &CalibrationRow| Cell::Str(Some(metric.clone()))),
        )
        .doc("The metric that was to hit the target."),
        Column::new(
            "target",
            "",
            Kind::F64,
            false,
            Box::new(move |_: &CalibrationRow| Cell::F64(Some(target))),
        )
        .doc("The target value of the metric, in the metric's unit."),
        Column::new(
            format!("calibrated_{col}"),
            unit,
            Kind::F64,
            true,
            Box::new(move |r: &CalibrationRow| Cell::F64(ok(r).map(|c| c.value))),
        )
        .doc("The value of the parameter at which the metric hits the target; null if none found. Named after the parameter."),
        Column::new(
            "metric_value",
            "",
            Kind::F64,
            true,
            Box::new(move |r: &CalibrationRow| Cell::F64(ok(r).map(|c| c.metric_value))),
        )
        .doc("The metric at the calibrated value."),
        Column::new(
            format!("bracket_lo_{col}"),
            unit,
            Kind::F64,
            true,
            Box::new(move |r: &CalibrationRow| Cell::F64(ok(r).map(|c| c.bracket[0]))),
        )
        .doc("Lower end of the final bracket around the target."),
        Column::new(
            format!("bracket_hi_{col}"),
            unit,
            Kind::F64,
            true,
            Box::new(move |r: &CalibrationRow| Cell::F64(ok(r).map(|c| c.bracket[1]))),
        )
        .doc("Upper end of the final bracket around the target."),
        Column::new(
            "simulations",
            "",
            Kind::U64,
            true,
            Box::new(move |r: &CalibrationRow| Cell::U64(ok(r).map(|c| c.evaluations as u64))),
        )
        .doc("Simulations the calibration spent."),
    ]);
    cols.extend(static_columns(of));
    cols.extend(status_columns(|r: &CalibrationRow| match &r.result {
        Ok(_) => ("found", None),
        Err(u) => (u.status.name(), Some(u.message.clone())),
    }));
    TableDef::new(cols)
}
