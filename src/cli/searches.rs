//! `rollsweep threshold` and `rollsweep calibrate` as library calls: the one-run spec their
//! flags describe, validated (problems named by flag), searched, and reported as the
//! command prints it with `--json`. The binary and the Python API both call these.

use super::args::{CalibrateArgs, LaneChangeArgs, RunArgs, ThresholdArgs};
use crate::analysis::threshold::CriterionKind;
use crate::jobs::studies::{CalibrationJob, ThresholdJob};
use crate::model::course::Standard;
use crate::model::quantity::Choice;
use crate::output::studies::{CalibrationRow, ThresholdRow};
use crate::sweep::plan::{Inputs, Plan};
use crate::sweep::spec::{CalibrateSection, SpecFile, ThresholdSection};

/// The one-run spec of `run`, validated first as a run so its errors name the flags.
fn single_spec(run: &RunArgs) -> Result<(SpecFile, Inputs), String> {
    let request = run.request(None)?;
    let input = request.resolve("command line").map_err(|e| e.to_string())?;
    let table = match &input.manoeuvre {
        crate::model::manoeuvre::Manoeuvre::Table(t) => Some(t.clone()),
        _ => None,
    };
    let mut vehicle_files = std::collections::BTreeMap::new();
    if let Some(reference) = request.vehicle.as_ref().filter(|r| crate::scenario::vehicles::is_file(r)) {
        let file = crate::scenario::vehicles::resolve(reference, std::path::Path::new("."))
            .map_err(|e| e.to_string())?;
        vehicle_files.insert(reference.clone(), file.params);
    }
    Ok((SpecFile::single("cli", &request), Inputs { table, vehicle_files }))
}

/// The threshold search `args` describe, run: its plan and its row.
pub fn threshold(args: &ThresholdArgs) -> Result<(Plan, ThresholdRow), String> {
    let (mut spec, inputs) = single_spec(&args.run)?;
    let (lo, hi) = (args.range[0], args.range[1]);
    // --ri-at-least alone means that criterion (the default is rollover).
    let criterion = match (args.criterion, args.ri_at_least) {
        (CriterionKind::Rollover, Some(_)) => CriterionKind::RiAtLeast,
        (kind, _) => kind,
    };
    spec.threshold = Some(ThresholdSection {
        axis: args.axis.clone(),
        range: [lo, hi],
        tolerance: args.tolerance.unwrap_or((hi - lo).abs() / 1000.0),
        criterion: criterion.name().to_string(),
        ri_at_least: args.ri_at_least,
        scan_points: Some(args.scan_points),
    });
    let plan = crate::sweep::plan_from_flags(&spec, inputs).map_err(|e| e.to_string())?;
    let row = ThresholdJob::new(&plan, "", "").compute_row(0);
    Ok((plan, row))
}

/// The calibration `args` describe, run: its plan and its row.
pub fn calibrate(args: &CalibrateArgs) -> Result<(Plan, CalibrationRow), String> {
    let (mut spec, inputs) = single_spec(&args.run)?;
    spec.calibrate = Some(CalibrateSection {
        parameter: args.parameter.clone(),
        metric: args.metric.clone(),
        target: args.target,
        range: [args.range[0], args.range[1]],
        tolerance: args.tolerance,
    });
    let plan = crate::sweep::plan_from_flags(&spec, inputs).map_err(|e| e.to_string())?;
    let row = CalibrationJob::new(&plan, "", "").compute_row(0);
    Ok((plan, row))
}

/// What `calibrate --json` prints: the calibration, or its status and message.
pub fn calibration_json(args: &CalibrateArgs, plan: &Plan, row: &CalibrationRow) -> serde_json::Value {
    match &row.result {
        Ok(c) => super::report::calibration_json(plan, c),
        Err(u) => serde_json::json!({
            "status": u.status.name(),
            "message": u.message,
            "parameter": args.parameter,
            "metric": args.metric,
            "target": args.target,
        }),
    }
}

/// The `lane-change` search `args` describe, run. Problems are named by flag.
pub fn lane_change(args: &LaneChangeArgs) -> Result<crate::analysis::lane_change::LaneChange, String> {
    use crate::analysis::lane_change::{run, Options};
    use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, Steering};
    let vehicle = args.tweaks.vehicles(std::slice::from_ref(&args.vehicle))?.remove(0);
    let kind = match args.standard {
        Standard::Iso3888_1 => ManoeuvreKind::Iso3888_1,
        Standard::Iso3888_2 => ManoeuvreKind::Iso3888_2,
    };
    let mut spec = ManoeuvreSpec::of_kind(kind);
    args.driver.apply(&mut spec);
    let flag = |key: &str| format!("--{}", key.replace('_', "-"));
    let resolved = spec.resolve(None, &Steering::without_delta03g(vehicle.params.steering_ratio), "");
    let mut problems: Vec<String> = match &resolved {
        Ok(_) => Vec::new(),
        Err(e) => e.iter().map(|e| format!("{}: {}", flag(&e.key), e.message)).collect(),
    };
    let [lo, hi] = [args.range_kmh[0], args.range_kmh[1]];
    if !(lo > 0.0 && hi > lo && hi <= 500.0) {
        problems.push(format!("--range-kmh {lo} {hi}: allowed is 0 < LO < HI <= 500 km/h"));
    }
    if !(args.tolerance_kmh > 0.0 && args.tolerance_kmh.is_finite()) {
        problems.push(format!("--tolerance-kmh {}: allowed is a number > 0 km/h", args.tolerance_kmh));
    }
    let manoeuvre = match resolved {
        Ok(m) if problems.is_empty() => m,
        _ => return Err(problems.join("\n")),
    };
    let opts = Options {
        manoeuvre,
        range_kmh: [lo, hi],
        tolerance_kmh: args.tolerance_kmh,
        config: crate::sim::SimConfig::default(),
    };
    run(&vehicle, &opts)
}
