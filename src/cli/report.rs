//! Human-readable and JSON reports of single runs.

use crate::model::manoeuvre::{Manoeuvre, Target};
use crate::model::shown;
use crate::scenario::RunDescription;
use crate::sim::{RunInput, RunSummary};
use serde::Serialize;
use std::fmt::Write;

/// The JSON object `rollsweep sim --json` prints: the summary's keys at the top level
/// and the run's record under `input`.
#[derive(Debug, Serialize)]
pub struct SimReport<'a> {
    /// The summary (flattened: `peak_roll_deg`, `rollover`, `min_fz_n`, ...).
    #[serde(flatten)]
    pub summary: &'a RunSummary,
    /// What was run: the description and every flag.
    pub input: crate::request::RunRecord,
}

fn opt_time(t: Option<f64>) -> String {
    t.map_or_else(|| "none".to_string(), |t| format!("at {t:.4} s"))
}

/// A readable table of one run.
pub fn summary_table(input: &RunInput, vehicle: &str, s: &RunSummary) -> String {
    let d = RunDescription::of(input, vehicle);
    let mut out = String::new();
    let method = match d.method {
        crate::integrate::Method::Rk4 { dt_s } => format!("rk4, dt = {} ms", dt_s * 1e3),
        crate::integrate::Method::Dopri5 { rtol, .. } => format!("dopri5, rtol = {rtol:e}"),
    };
    let steer = match &input.manoeuvre {
        Manoeuvre::ClosedLoop { target: Target::Track { left_first, .. }, driver } => format!(
            "closed loop, first lane change {}, preview {} s, lead {} s",
            if *left_first { "left" } else { "right" },
            driver.preview_time_s,
            driver.lead_time_s
        ),
        _ => format!(
            "A = {:.4} deg road wheel, {:.2} deg handwheel",
            d.amplitude_deg,
            d.amplitude_deg * input.vehicle.steering_ratio
        ),
    };
    let _ = writeln!(
        out,
        "{}: {} ({steer}) at {} km/h, h = {} m, kinematics {}, {}, {} s",
        d.vehicle,
        d.manoeuvre,
        shown::as_written(d.speed_kmh),
        shown::as_written(d.height_m),
        d.kinematics.name(),
        method,
        shown::as_written(d.t_end_s)
    );
    let rows: [(&str, String); 12] = [
        ("peak roll", format!("{:.4} deg at {:.4} s", s.peak_roll_deg, s.peak_roll_time_s)),
        ("peak |RI|", format!("{:.5} at {:.4} s", s.peak_ri, s.peak_ri_time_s)),
        ("peak |LTR| front/rear", format!("{:.5} / {:.5}", s.peak_ltr_front, s.peak_ltr_rear)),
        (
            "min F_z FL FR RL RR",
            format!("{:.1} {:.1} {:.1} {:.1} N", s.min_fz_n[0], s.min_fz_n[1], s.min_fz_n[2], s.min_fz_n[3]),
        ),
        ("first wheel lift", opt_time(s.wheel_lift_time_s)),
        ("rollover", if s.rollover { format!("YES, {}", opt_time(s.rollover_time_s)) } else { "no".into() }),
        ("peak |a_y|", format!("{:.4} g", s.peak_ay_g)),
        ("peak |yaw rate|", format!("{:.3} deg/s", s.peak_yaw_rate_deg_s)),
        ("peak |side slip|", format!("{:.3} deg", s.peak_sideslip_deg)),
        ("steer reversal", opt_time(s.reversal_time_s)),
        ("ended at", format!("{:.4} s", s.t_final_s)),
        ("integration", format!("{} steps, {} rhs evaluations", s.steps, s.rhs_evals)),
    ];
    for (k, v) in rows {
        let _ = writeln!(out, "  {k:<22} {v}");
    }
    if let Some(l) = &s.lane {
        for (k, v) in lane_rows(l) {
            let _ = writeln!(out, "  {k:<22} {v}");
        }
    }
    for (k, v) in speed_rows(input, s) {
        let _ = writeln!(out, "  {k:<22} {v}");
    }
    out
}

/// The lines of a run whose speed is a state: its program, its speeds and, braking in a
/// turn, the response 1 s after the onset of braking.
fn speed_rows(input: &crate::sim::RunInput, s: &crate::sim::RunSummary) -> Vec<(&'static str, String)> {
    let Some(sp) = &s.speed else { return Vec::new() };
    let p = &input.config.speed;
    let program = match p.mode {
        crate::model::speed::SpeedMode::Brake => {
            format!("brake {} g from {:.4} s over {} s", p.brake_decel_g, p.start_s, p.brake_ramp_s)
        }
        crate::model::speed::SpeedMode::Hold => {
            format!("hold, gains {} 1/s and {} 1/s^2", p.hold_gain_per_s, p.hold_integral_gain_per_s2)
        }
        mode => format!("{} from {:.4} s", mode.name(), p.start_s),
    };
    let stopped = sp.stopped_time_s.map(|t| format!(", stopped at {t:.4} s")).unwrap_or_default();
    let mut rows = vec![
        ("speed program", program),
        (
            "speed final/min",
            format!(
                "{:.2} / {:.2} km/h, {:.2} km/h at the roll peak{stopped}",
                sp.final_kmh, sp.min_kmh, sp.at_peak_roll_kmh
            ),
        ),
        ("peak a_x", format!("{:.3} g", sp.peak_ax_g)),
    ];
    if p.mode == crate::model::speed::SpeedMode::Brake {
        let g = input.vehicle.gravity_m_per_s2;
        let mfdd = match sp.mfdd_m_s2 {
            Some(d) => format!("{d:.3} m/s^2 ({:.3} g)", d / g),
            None => "none: the speed did not fall to 0.1 of the entry speed".into(),
        };
        rows.push(("MFDD", mfdd));
    }
    if let Some(b) = &s.braking {
        let at_1s = match (b.yaw_rate_1s_deg_s, b.yaw_rate_ratio_1s, b.path_deviation_1s_m) {
            (Some(r), Some(q), Some(d)) => {
                let side = if d < 0.0 { "inside" } else { "outside" };
                format!(
                    "yaw rate {r:.3} deg/s (ratio {q:.4}), {} m {side} the circle",
                    shown::sig(d.abs(), 2)
                )
            }
            _ => "the run ended sooner".into(),
        };
        rows.push((
            "circle at braking",
            format!("yaw rate {:.3} deg/s, a_y {:.4} g", b.yaw_rate_initial_deg_s, b.ay_initial_g),
        ));
        rows.push(("1 s after braking", at_1s));
    }
    rows
}

/// The lines of a closed-loop run's results.
fn lane_rows(l: &crate::sim::LaneSummary) -> [(&'static str, String); 5] {
    let first = match (l.first_strike_gate, l.first_strike_time_s) {
        (Some(g), Some(t)) => format!(", the first at gate {g}, {t:.3} s"),
        _ => String::new(),
    };
    [
        ("passed", if l.passed { "yes".into() } else { "NO".into() }),
        ("cone strikes", format!("{}{first}", l.cone_strikes)),
        ("max path error", format!("{:.3} m", l.max_path_error_m)),
        ("peak |handwheel|", format!("{:.1} deg", l.peak_handwheel_deg)),
        ("peak |handwheel rate|", format!("{:.0} deg/s", l.peak_handwheel_rate_deg_s)),
    ]
}

fn human_bytes(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1000.0 && u < units.len() - 1 {
        v /= 1000.0;
        u += 1;
    }
    format!("{v:.1} {}", units[u])
}

fn human_seconds(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The final line of a sweep: counts, time, rate, and where the results are.
pub fn sweep_line(name: &str, unit: &str, r: &crate::engine::Report) -> String {
    let outcome = if unit == "runs" {
        let outside = match r.tyre_outside_runs {
            0 => String::new(),
            n => format!(", {n} outside a tyre file's ranges"),
        };
        format!("{} failed, {} rollovers{outside}", r.failed, r.rollovers)
    } else {
        let below = match r.below_range {
            0 => String::new(),
            n => format!(", {n} below the range"),
        };
        format!("{} found{below}, {} failed", r.found, r.failed)
    };
    if let Some(s) = r.shard {
        let rate = if r.wall_s > 0.0 { r.computed as f64 / r.wall_s } else { 0.0 };
        let resumed = if r.resumed > 0 { format!(", {} resumed", r.resumed) } else { String::new() };
        let empty = if r.computed == 0 && r.resumed == 0 {
            "; no chunk of this sweep falls to this shard"
        } else {
            ""
        };
        let state = if r.complete { "done" } else { "incomplete" };
        return format!(
            "{name}: shard {s} {state} ({} {unit} computed{resumed} of the sweep's {}), {outcome} in this shard{empty}; {} wall, \
             {rate:.0} {unit}/s on {} threads\nparts: {} (run `rollsweep merge {}` when every shard is done)",
            r.computed,
            r.total,
            human_seconds(r.wall_s),
            r.threads,
            r.out_dir.display(),
            r.out_dir.display()
        );
    }
    if r.computed == 0 && r.complete {
        return format!(
            "{name}: already complete ({} {unit}, {outcome}); nothing to compute\nresults: {}",
            r.total,
            r.out_dir.display()
        );
    }
    let rate = if r.wall_s > 0.0 { r.computed as f64 / r.wall_s } else { 0.0 };
    let resumed = if r.resumed > 0 { format!(", {} resumed", r.resumed) } else { String::new() };
    let state = if r.complete { "" } else { " (incomplete)" };
    format!(
        "{name}: {} {unit}{state} ({} computed{resumed}), {outcome}; {} wall, {rate:.0} {unit}/s on {} threads\nresults: {}",
        r.total,
        r.computed,
        human_seconds(r.wall_s),
        r.threads,
        r.out_dir.display()
    )
}

/// What an interrupted sweep kept, and the command that resumes it.
pub fn interrupted_line(name: &str, unit: &str, r: &crate::engine::Report, resume: &str) -> String {
    let kept = r.resumed + r.computed;
    format!(
        "{name}: interrupted; {kept} of {} {unit} are kept in {} ({} computed now), nothing computed is lost\nresume with: {resume}",
        r.total,
        r.out_dir.display(),
        r.computed
    )
}

/// `params --json`: every entry of the parameter registry with its group, unit, default,
/// allowed range, the kinds it applies to, where a spec writes it, and its meaning.
pub fn params_json() -> serde_json::Value {
    use crate::scenario::registry::{entries, kinds_text};
    entries()
        .iter()
        .map(|e| {
            serde_json::json!({
                "parameter": e.key(),
                "group": e.group.name(),
                "unit": e.quantity.unit,
                "default": e.default_value,
                "default_text": e.default,
                "allowed": e.quantity.allowed.to_string(),
                "applies_to": kinds_text(e),
                "spec": e.toml,
                "axis": e.axis,
                "meaning": e.quantity.doc,
            })
        })
        .collect()
}

/// `params`: the registry as a table, one section per group.
pub fn params_table() -> String {
    use crate::scenario::registry::{entries, kinds_text};
    let mut out = String::new();
    let mut group = None;
    for e in entries() {
        if group != Some(e.group) {
            group = Some(e.group);
            out.push_str(&format!(
                "{}{:<32} {:<9} {:>12}  {:<28} {}\n",
                if out.is_empty() { "" } else { "\n" },
                format!("[{}]", e.group.name()),
                "unit",
                "default",
                "allowed",
                "meaning"
            ));
        }
        let applies = match e.kinds.is_empty() {
            true => String::new(),
            false => format!(" ({})", kinds_text(&e)),
        };
        out.push_str(&format!(
            "{:<32} {:<9} {:>12}  {:<28} {}{applies}\n",
            e.key(),
            e.quantity.unit,
            e.default,
            e.quantity.allowed.to_string(),
            e.quantity.doc
        ));
    }
    out
}

/// `plan --json`: the plan's grids, their axes and sizes, and the estimate.
pub fn plan_json(
    plan: &crate::sweep::plan::Plan,
    e: &crate::sweep::estimate::Estimate,
    threads: usize,
) -> serde_json::Value {
    let grids: Vec<_> = plan
        .grids
        .iter()
        .map(|g| {
            let axes: Vec<_> = g
                .dims
                .iter()
                .flat_map(|d| d.axes.iter())
                .map(|a| serde_json::json!({ "param": a.param.path(), "values": a.values.len() }))
                .collect();
            let mut grid = serde_json::json!({ "name": g.name, "runs": g.len(), "axes": axes });
            if let Some(s) = &g.sample {
                grid["sample"] = serde_json::to_value(s).expect("JSON of plain data");
            }
            grid
        })
        .collect();
    serde_json::json!({
        "name": plan.name,
        "unit": plan.study.item_unit(),
        "total": plan.total,
        "spec_hash": plan.spec_hash,
        "grids": grids,
        "estimate": {
            "threads": threads,
            "simulations_per_item": e.sims_per_item,
            "rhs_per_run": e.rhs_per_run,
            "wall_s": e.wall_s,
            "runs_bytes": e.runs_bytes,
            "trace_bytes": e.trace_bytes,
        },
    })
}

/// `merge --json`: what the merge did.
pub fn merge_json(r: &crate::engine::MergeReport) -> serde_json::Value {
    serde_json::json!({
        "dir": r.dir.display().to_string(),
        "table": r.table,
        "total": r.total,
        "shards": r.shards,
        "failed": r.failed,
        "rollovers": r.rollovers,
        "found": r.found,
        "below_range": r.below_range,
        "already_merged": r.already_merged,
    })
}

/// `sweep --json`: the final line's facts as one object.
pub fn sweep_json(name: &str, unit: &str, r: &crate::engine::Report) -> serde_json::Value {
    serde_json::json!({
        "name": name,
        "unit": unit,
        "out_dir": r.out_dir.display().to_string(),
        "total": r.total,
        "computed": r.computed,
        "resumed": r.resumed,
        "failed": r.failed,
        "rollovers": r.rollovers,
        "found": r.found,
        "below_range": r.below_range,
        "complete": r.complete,
        "shard": r.shard.map(|s| s.to_string()),
        "threads": r.threads,
        "wall_s": r.wall_s,
        "notes": r.notes,
    })
}

/// The estimate printed by `rollsweep plan`.
pub fn estimate_line(e: &crate::sweep::estimate::Estimate, threads: usize) -> String {
    let sims = if e.sims_per_item > 1.0 {
        format!("at most {:.0} simulations per item, ", e.sims_per_item)
    } else {
        String::new()
    };
    format!(
        "estimate: {sims}about {:.0} rhs evaluations per run, about {} on {threads} threads; \
         the table at most {} before compression{}",
        e.rhs_per_run,
        human_seconds(e.wall_s),
        human_bytes(e.runs_bytes),
        if e.trace_bytes > 0.0 {
            format!(", traces at most {}", human_bytes(e.trace_bytes))
        } else {
            String::new()
        }
    )
}

fn statics_json(s: &Option<crate::model::steady::StaticMeasures>) -> serde_json::Value {
    match s {
        None => serde_json::Value::Null,
        Some(s) => serde_json::json!({
            "h_cg_m": s.h_cg_m,
            "ssf": s.ssf,
            "static_rollover_threshold_g": s.static_rollover_threshold_g,
            "friction_limit_g": s.friction_limit_g,
            "steady_state_limit": if s.tips_before_sliding { "tips" } else { "slides" },
        }),
    }
}

fn study_axis(plan: &crate::sweep::plan::Plan) -> (String, &'static str) {
    match &plan.study {
        crate::sweep::plan::Study::Threshold { axis, .. } => (axis.path(), axis.unit()),
        crate::sweep::plan::Study::Calibrate { parameter, .. } => (parameter.path(), parameter.unit()),
        crate::sweep::plan::Study::Runs => (String::new(), ""),
    }
}

/// The JSON object of `rollsweep threshold --json`.
pub fn threshold_json(
    plan: &crate::sweep::plan::Plan,
    row: &crate::output::studies::ThresholdRow,
) -> serde_json::Value {
    let (axis, unit) = study_axis(plan);
    let o = &row.outcome;
    let at = o.at_threshold.as_ref();
    serde_json::json!({
        "status": o.status.name(),
        "value": o.value,
        // Below the range, nothing was seen not to meet the criterion: the lower end is null.
        "bracket": o.bracket.map(|x| Some(x).filter(|x| x.is_finite())),
        "simulations": o.simulations,
        "axis": axis,
        "unit": unit,
        "criterion": row.criterion,
        "peak_ri": at.map(|s| s.peak_ri),
        "peak_roll_deg": at.map(|s| s.peak_roll_deg),
        "peak_ay_g": at.map(|s| s.peak_ay_g),
        "wheel_lift_time_s": at.and_then(|s| s.wheel_lift_time_s),
        "rollover_time_s": at.and_then(|s| s.rollover_time_s),
        "message": o.message,
        "static": statics_json(&row.combo.statics),
    })
}

fn statics_line(s: &Option<crate::model::steady::StaticMeasures>) -> String {
    match s {
        None => String::new(),
        Some(s) => format!(
            "  vehicle: h_cg {:.4} m, SSF {:.3}, quasi-static rollover threshold {:.3} g, friction limit {:.3} g: {}\n",
            s.h_cg_m,
            s.ssf,
            s.static_rollover_threshold_g,
            s.friction_limit_g,
            if s.tips_before_sliding { "tips before it slides in steady cornering" } else { "slides before it tips in steady cornering" }
        ),
    }
}

/// The readable report of `rollsweep threshold`.
pub fn threshold_text(plan: &crate::sweep::plan::Plan, row: &crate::output::studies::ThresholdRow) -> String {
    let (axis, unit) = study_axis(plan);
    let o = &row.outcome;
    let mut out = match (o.status, o.value) {
        (crate::analysis::threshold::Status::Found, Some(v)) => format!(
            "{} threshold of {axis}: {} {unit} (bracket [{}, {}], {})\n",
            row.criterion,
            shown::to_step(v, o.bracket[1] - o.bracket[0]),
            shown::to_step(o.bracket[0], o.bracket[1] - o.bracket[0]),
            shown::to_step(o.bracket[1], o.bracket[1] - o.bracket[0]),
            shown::count(o.simulations.into(), "simulation")
        ),
        (crate::analysis::threshold::Status::BelowRange, _) => format!(
            "{} below the range of {axis}: met already at its start, so the threshold is at or below {} {unit} \
             ({} simulation{})\n",
            row.criterion,
            o.bracket[1],
            o.simulations,
            if o.simulations == 1 { "" } else { "s" }
        ),
        (crate::analysis::threshold::Status::NotReached, _) => format!(
            "{} not reached for {axis} in [{}, {}] {unit} ({})\n",
            row.criterion,
            shown::as_written(o.bracket[0]),
            shown::as_written(o.bracket[1]),
            shown::count(o.simulations.into(), "simulation")
        ),
        _ => format!("search failed: {}\n", o.message.as_deref().unwrap_or("")),
    };
    if let Some(s) = &o.at_threshold {
        let below = o.status == crate::analysis::threshold::Status::BelowRange;
        let at = if below { "at the bound" } else { "at the threshold" };
        out.push_str(&format!(
            "  {at}: peak |RI| {:.4}, peak roll {:.3} deg, peak a_y {:.3} g, rollover {}\n",
            s.peak_ri,
            s.peak_roll_deg,
            s.peak_ay_g,
            s.rollover_time_s.map_or("no".to_string(), |t| format!("at {t:.4} s"))
        ));
    }
    out.push_str(&statics_line(&row.combo.statics));
    out
}

/// The JSON object of `rollsweep calibrate --json`.
pub fn calibration_json(
    plan: &crate::sweep::plan::Plan,
    c: &crate::analysis::calibrate::Calibration,
) -> serde_json::Value {
    let (parameter, unit) = study_axis(plan);
    let (metric, target) = match &plan.study {
        crate::sweep::plan::Study::Calibrate { metric, target, .. } => (metric.clone(), *target),
        _ => (String::new(), f64::NAN),
    };
    serde_json::json!({
        "parameter": parameter,
        "unit": unit,
        "metric": metric,
        "target": target,
        "value": c.value,
        "metric_value": c.metric_value,
        "bracket": c.bracket,
        "simulations": c.evaluations,
    })
}

/// The readable line of `rollsweep calibrate`.
pub fn calibration_text(
    plan: &crate::sweep::plan::Plan,
    c: &crate::analysis::calibrate::Calibration,
) -> String {
    let j = calibration_json(plan, c);
    let step = c.bracket[1] - c.bracket[0];
    format!(
        "{} = {} {} gives {} = {} (target {}; bracket [{}, {}], {})",
        j["parameter"].as_str().unwrap_or(""),
        shown::to_step(c.value, step),
        j["unit"].as_str().unwrap_or(""),
        j["metric"].as_str().unwrap_or(""),
        shown::sig(c.metric_value, 4),
        j["target"],
        shown::to_step(c.bracket[0], step),
        shown::to_step(c.bracket[1], step),
        shown::count(c.evaluations.into(), "simulation")
    )
}

/// What `calibrate --json` prints: the calibration, or its status and message.
pub fn calibration_result_json(
    args: &crate::request::CalibrateRequest,
    plan: &crate::sweep::plan::Plan,
    row: &crate::output::studies::CalibrationRow,
) -> serde_json::Value {
    match &row.result {
        Ok(c) => calibration_json(plan, c),
        Err(u) => serde_json::json!({
            "status": u.status.name(),
            "message": u.message,
            "parameter": args.parameter,
            "metric": args.metric,
            "target": args.target,
        }),
    }
}
