//! `runs.parquet`: one row per run — id, index, grid, what the run was (always the
//! manoeuvre, kinematics, speed, h and amplitude, plus every swept parameter), every
//! summary metric, status and message. No wall-clock values: the same spec gives the
//! same content.

use super::table::{Cell, Column, Kind, TableDef};
use crate::integrate::Method;
use crate::sim::{RunInput, RunSummary};
use crate::sweep::grid::{Param, Value};
use crate::sweep::plan::{Plan, PlannedRun};

/// The result of one run of a sweep, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Position in the plan.
    pub index: u64,
    /// Stable id of the resolved run.
    pub run_id: String,
    /// Grid name.
    pub grid: String,
    /// Value of every swept parameter of the plan (`None` where it has none).
    pub swept: Vec<Option<Value>>,
    /// Manoeuvre kind.
    pub manoeuvre: String,
    /// Kinematics.
    pub kinematics: String,
    /// Speed (km/h).
    pub speed_kmh: f64,
    /// h (m).
    pub height_m: f64,
    /// Signed peak road-wheel angle of the input (deg).
    pub amplitude_deg: f64,
    /// The summary, or why the run failed.
    pub result: Result<RunSummary, String>,
}

/// The value of `p` in a resolved run, for rows whose grid does not sweep it.
fn value_in(input: &RunInput, plan: &Plan, p: Param) -> Option<Value> {
    Some(match p {
        Param::SpeedKmh => Value::Num(input.speed_kmh),
        Param::AmplitudeDeg => Value::Num(input.manoeuvre.signed_amplitude_rad().to_degrees()),
        Param::Manoeuvre => Value::Kind(crate::scenario::ManoeuvreKind::parse(input.manoeuvre.kind())?),
        Param::Kinematics => Value::Kin(input.config.kinematics),
        Param::ManoeuvreParam(name) => {
            let m = &plan.base.manoeuvre;
            let v = match name {
                "start_s" => m.start_s,
                "duration_s" => m.duration_s,
                "frequency_hz" => m.frequency_hz,
                _ => m.cycles,
            };
            Value::Num(v?)
        }
        Param::DtS => match input.config.method {
            Method::Rk4 { dt_s } => Value::Num(dt_s),
            Method::Dopri5 { .. } => return None,
        },
        Param::Rtol => match input.config.method {
            Method::Dopri5 { rtol, .. } => Value::Num(rtol),
            Method::Rk4 { .. } => return None,
        },
        Param::TEndS => Value::Num(input.config.t_end_s),
        Param::Vehicle(f) => Value::Num(f.get(&input.vehicle)),
    })
}

impl RunRow {
    /// The row of `run` with its `result`.
    pub fn new(plan: &Plan, run: &PlannedRun, result: Result<RunSummary, String>) -> Self {
        let grid = plan.grids[run.grid].name.clone();
        let own = |p: Param| run.values.iter().find(|(q, _)| q.path() == p.path()).map(|(_, v)| *v);
        match &run.input {
            Ok(input) => Self {
                index: run.index,
                run_id: crate::sweep::plan::run_id(input),
                grid,
                swept: plan.swept.iter().map(|p| own(*p).or_else(|| value_in(input, plan, *p))).collect(),
                manoeuvre: input.manoeuvre.kind().to_string(),
                kinematics: input.config.kinematics.name().to_string(),
                speed_kmh: input.speed_kmh,
                height_m: input.vehicle.height_m,
                amplitude_deg: input.manoeuvre.signed_amplitude_rad().to_degrees(),
                result,
            },
            Err(e) => Self {
                index: run.index,
                run_id: format!("unresolved-{}", run.index),
                grid,
                swept: plan.swept.iter().map(|p| own(*p)).collect(),
                manoeuvre: String::new(),
                kinematics: String::new(),
                speed_kmh: f64::NAN,
                height_m: f64::NAN,
                amplitude_deg: f64::NAN,
                result: Err(e.clone()),
            },
        }
    }
}

/// Parameters every row states whether swept or not (in this order, after `grid`).
const ALWAYS: [&str; 5] = ["manoeuvre", "kinematics", "speed_kmh", "height_m", "amplitude_deg"];

fn metric(name: &'static str, unit: &'static str, f: fn(&RunSummary) -> f64) -> Column<RunRow> {
    Column::new(
        name,
        unit,
        Kind::F64,
        true,
        Box::new(move |r: &RunRow| Cell::F64(r.result.as_ref().ok().map(f))),
    )
}

fn optional(name: &'static str, f: fn(&RunSummary) -> Option<f64>) -> Column<RunRow> {
    Column::new(
        name,
        "s",
        Kind::F64,
        true,
        Box::new(move |r: &RunRow| Cell::F64(r.result.as_ref().ok().and_then(f))),
    )
}

/// The table definition of `runs.parquet` for `plan`.
pub fn table(plan: &Plan) -> TableDef<RunRow> {
    let mut cols: Vec<Column<RunRow>> = vec![
        Column::new("run_id", "", Kind::Str, false, Box::new(|r: &RunRow| Cell::Str(Some(r.run_id.clone())))),
        Column::new("index", "", Kind::U64, false, Box::new(|r: &RunRow| Cell::U64(Some(r.index)))),
        Column::new("grid", "", Kind::Str, false, Box::new(|r: &RunRow| Cell::Str(Some(r.grid.clone())))),
        Column::new(
            "manoeuvre",
            "",
            Kind::Str,
            false,
            Box::new(|r: &RunRow| Cell::Str(Some(r.manoeuvre.clone()))),
        ),
        Column::new(
            "kinematics",
            "",
            Kind::Str,
            false,
            Box::new(|r: &RunRow| Cell::Str(Some(r.kinematics.clone()))),
        ),
        Column::new(
            "speed_kmh",
            "km/h",
            Kind::F64,
            false,
            Box::new(|r: &RunRow| Cell::F64(Some(r.speed_kmh))),
        ),
        Column::new("height_m", "m", Kind::F64, false, Box::new(|r: &RunRow| Cell::F64(Some(r.height_m)))),
        Column::new(
            "amplitude_deg",
            "deg",
            Kind::F64,
            false,
            Box::new(|r: &RunRow| Cell::F64(Some(r.amplitude_deg))),
        ),
    ];
    for (i, p) in plan.swept.iter().enumerate() {
        if ALWAYS.contains(&p.column().as_str()) {
            continue;
        }
        let kind = if p.is_categorical() { Kind::Str } else { Kind::F64 };
        cols.push(Column::new(
            p.column(),
            p.unit(),
            kind,
            true,
            Box::new(move |r: &RunRow| match r.swept[i] {
                Some(Value::Num(x)) => Cell::F64(Some(x)),
                Some(v) => Cell::Str(Some(v.to_string())),
                None if kind == Kind::Str => Cell::Str(None),
                None => Cell::F64(None),
            }),
        ));
    }
    cols.extend([
        metric("peak_roll_deg", "deg", |s| s.peak_roll_deg),
        metric("peak_roll_time_s", "s", |s| s.peak_roll_time_s),
        metric("peak_ri", "1", |s| s.peak_ri),
        metric("peak_ri_time_s", "s", |s| s.peak_ri_time_s),
        metric("peak_ltr_front", "1", |s| s.peak_ltr_front),
        metric("peak_ltr_rear", "1", |s| s.peak_ltr_rear),
        metric("min_fz_fl_n", "N", |s| s.min_fz_n[0]),
        metric("min_fz_fr_n", "N", |s| s.min_fz_n[1]),
        metric("min_fz_rl_n", "N", |s| s.min_fz_n[2]),
        metric("min_fz_rr_n", "N", |s| s.min_fz_n[3]),
        Column::new(
            "wheel_lift",
            "",
            Kind::Bool,
            true,
            Box::new(|r: &RunRow| Cell::Bool(r.result.as_ref().ok().map(|s| s.wheel_lift_time_s.is_some()))),
        ),
        optional("wheel_lift_time_s", |s| s.wheel_lift_time_s),
        Column::new(
            "rollover",
            "",
            Kind::Bool,
            true,
            Box::new(|r: &RunRow| Cell::Bool(r.result.as_ref().ok().map(|s| s.rollover))),
        ),
        optional("rollover_time_s", |s| s.rollover_time_s),
        metric("peak_ay_g", "g", |s| s.peak_ay_g),
        metric("peak_yaw_rate_deg_s", "deg/s", |s| s.peak_yaw_rate_deg_s),
        metric("peak_sideslip_deg", "deg", |s| s.peak_sideslip_deg),
        metric("t_final_s", "s", |s| s.t_final_s),
        Column::new(
            "rhs_evals",
            "",
            Kind::U64,
            true,
            Box::new(|r: &RunRow| Cell::U64(r.result.as_ref().ok().map(|s| s.rhs_evals))),
        ),
        Column::new(
            "steps",
            "",
            Kind::U64,
            true,
            Box::new(|r: &RunRow| Cell::U64(r.result.as_ref().ok().map(|s| s.steps))),
        ),
        Column::new(
            "status",
            "",
            Kind::Str,
            false,
            Box::new(|r: &RunRow| {
                Cell::Str(Some(if r.result.is_ok() { "ok" } else { "failed" }.to_string()))
            }),
        ),
        Column::new(
            "message",
            "",
            Kind::Str,
            true,
            Box::new(|r: &RunRow| Cell::Str(r.result.as_ref().err().cloned())),
        ),
    ]);
    TableDef::new(cols)
}
