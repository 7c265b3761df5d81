//! `runs.parquet`: one row per run — id, index, grid, what the run was (always the
//! manoeuvre, kinematics, speed, h and amplitude, plus every swept parameter), the
//! vehicle's static stability measures, every summary metric, status and message. No
//! wall-clock values: the same spec gives the same content.
//!
//! The description and static-measure columns are shared with the threshold and
//! calibration tables ([`super::studies`]).

use super::table::{Cell, Column, Kind, TableDef};
use crate::integrate::Method as Integrator;
use crate::model::steady::StaticMeasures;
use crate::sim::{LaneSummary, RunInput, RunSummary};
use crate::stats::design::Method;
use crate::sweep::grid::{Axles, Param, Value, PAPER_TYRE};
use crate::sweep::plan::{Plan, PlannedRun};

/// What a row is about: its position, and the run (or combination) it describes.
#[derive(Debug, Clone, PartialEq)]
pub struct Described {
    /// Position in the plan.
    pub index: u64,
    /// The row's key, unique within the dataset ([`crate::sweep::plan::run_id`]).
    pub run_id: String,
    /// Content hash of the resolved run (`None` if it did not resolve).
    pub run_hash: Option<String>,
    /// The key of the earlier row with the same run hash, whose simulation (and trace)
    /// this row shares; `None` for a run's first appearance.
    pub same_as: Option<String>,
    /// Grid name.
    pub grid: String,
    /// The row's block of a Saltelli design (`A`, `AB_3`, ..., `B`).
    pub sample_block: Option<String>,
    /// Value of every swept parameter of the plan (`None` where it has none).
    pub swept: Vec<Option<Stated>>,
    /// Vehicle: library name or file.
    pub vehicle: String,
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
    /// The same as a handwheel angle (deg): amplitude × steering ratio.
    pub handwheel_amplitude_deg: f64,
    /// Static stability measures of the vehicle.
    pub statics: Option<StaticMeasures>,
}

/// A swept value as a row states it.
#[derive(Debug, Clone, PartialEq)]
pub enum Stated {
    /// A number.
    Num(f64),
    /// A name: a manoeuvre kind, a kinematics, a tyre.
    Name(String),
}

impl Stated {
    /// `v` as a row of `plan` states it.
    fn of(v: Value, plan: &Plan) -> Stated {
        match v {
            Value::Num(x) => Stated::Num(x),
            Value::Tyre(id) => Stated::Name(plan.tyres[id as usize].0.clone()),
            other => Stated::Name(other.to_string()),
        }
    }
}

/// The result of one run of a sweep, as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// What was run.
    pub run: Described,
    /// The summary, or why the run failed.
    pub result: Result<RunSummary, crate::sweep::error::RunError>,
}

/// The value of `p` in a resolved run, for rows whose grid does not sweep it.
fn value_in(input: &RunInput, plan: &Plan, p: Param) -> Option<Stated> {
    Some(Stated::of(
        match p {
            Param::SpeedKmh => Value::Num(input.speed_kmh),
            Param::AmplitudeDeg => Value::Num(steer_degrees_of(input, plan, |_| None).0),
            Param::Manoeuvre => Value::Kind(crate::scenario::ManoeuvreKind::parse(input.manoeuvre.kind())?),
            Param::Kinematics => Value::Kin(input.config.kinematics),
            Param::SpeedMode => Value::Speed(input.config.speed.mode),
            Param::ManoeuvreParam(name) => Value::Num(plan.base.manoeuvre.parameter(name)?),
            Param::HandwheelAmplitudeDeg => Value::Num(steer_degrees_of(input, plan, |_| None).1),
            Param::AmplitudeXDelta03g => Value::Num(plan.base.manoeuvre.amplitude_x_delta03g?),
            Param::DtS => match input.config.method {
                Integrator::Rk4 { dt_s } => Value::Num(dt_s),
                Integrator::Dopri5 { .. } => return None,
            },
            Param::Rtol => match input.config.method {
                Integrator::Dopri5 { rtol, .. } => Value::Num(rtol),
                Integrator::Rk4 { .. } => return None,
            },
            Param::TEndS => Value::Num(input.config.t_end_s),
            Param::VehicleParam(f) => Value::Num(f.get(&input.vehicle)),
            Param::Vehicle => return None, // stated in its own column, by name
            Param::Tyre(axles) => {
                let file =
                    if axles == Axles::Rear { &input.vehicle.tyre_rear } else { &input.vehicle.tyre_front };
                return Some(Stated::Name(file.as_ref().map_or(PAPER_TYRE.into(), |f| f.reference.clone())));
            }
        },
        plan,
    ))
}

/// The road-wheel and handwheel amplitudes (deg) of a resolved run, as the user wrote
/// them (the run's own swept value, or the spec's base value) where they give the run's
/// angle exactly, and otherwise as the decimal the derived value names (12 significant
/// digits): `3`, not `3.0000000000000004`.
fn steer_degrees_of(input: &RunInput, plan: &Plan, own: impl Fn(Param) -> Option<Value>) -> (f64, f64) {
    let num = |v: Option<Value>| match v {
        Some(Value::Num(x)) => Some(x),
        _ => None,
    };
    let m = &plan.base.manoeuvre;
    crate::model::units::steer_degrees(
        input.manoeuvre.signed_amplitude_rad(),
        input.vehicle.steering_ratio,
        num(own(Param::AmplitudeDeg)).into_iter().chain(m.amplitude_deg),
        num(own(Param::HandwheelAmplitudeDeg)).into_iter().chain(m.handwheel_amplitude_deg),
    )
}

impl Described {
    /// Describes `run` of `plan`, with the static measures of its vehicle.
    pub fn new(plan: &Plan, run: &PlannedRun, statics: Option<StaticMeasures>) -> Self {
        let grid = plan.grids[run.grid].name.clone();
        let own = |p: Param| run.values.iter().find(|(q, _)| q.path() == p.path()).map(|(_, v)| *v);
        let own_number = |p: Param| match own(p) {
            Some(Value::Num(x)) => x,
            _ => f64::NAN,
        };
        match &run.input {
            Ok(input) => {
                let (amplitude_deg, handwheel_amplitude_deg) = steer_degrees_of(input, plan, own);
                Self {
                    index: run.index,
                    run_id: crate::sweep::plan::run_id(&plan.spec_hash, run.index),
                    run_hash: Some(crate::sweep::plan::run_hash(input)),
                    same_as: None,
                    grid,
                    sample_block: run.block.map(|b| b.to_string()),
                    swept: plan
                        .swept
                        .iter()
                        .map(|p| own(*p).map(|v| Stated::of(v, plan)).or_else(|| value_in(input, plan, *p)))
                        .collect(),
                    vehicle: plan.vehicle_name(&run.values).to_string(),
                    manoeuvre: input.manoeuvre.kind().to_string(),
                    kinematics: input.config.kinematics.name().to_string(),
                    speed_kmh: input.speed_kmh,
                    height_m: input.vehicle.height_m,
                    amplitude_deg,
                    handwheel_amplitude_deg,
                    statics,
                }
            }
            Err(_) => Self {
                index: run.index,
                run_id: crate::sweep::plan::run_id(&plan.spec_hash, run.index),
                run_hash: None,
                same_as: None,
                grid,
                sample_block: run.block.map(|b| b.to_string()),
                swept: plan.swept.iter().map(|p| own(*p).map(|v| Stated::of(v, plan))).collect(),
                vehicle: plan.vehicle_name(&run.values).to_string(),
                manoeuvre: String::new(),
                kinematics: String::new(),
                // What the row was to be run with, where it was swept (a failed row keeps
                // its inputs); NaN where it never resolved.
                speed_kmh: own_number(Param::SpeedKmh),
                height_m: Param::parse("height_m").map_or(f64::NAN, &own_number),
                amplitude_deg: own_number(Param::AmplitudeDeg),
                handwheel_amplitude_deg: own_number(Param::HandwheelAmplitudeDeg),
                statics,
            },
        }
    }
}

/// Parameters every row states whether swept or not, after `grid`.
const ALWAYS: [&str; 7] = [
    "vehicle",
    "manoeuvre",
    "kinematics",
    "speed_kmh",
    "height_m",
    "amplitude_deg",
    "handwheel_amplitude_deg",
];

/// How a table's rows give their description.
pub type DescribedOf<R> = fn(&R) -> &Described;

/// The description columns (`run_id` if asked, `index`, `grid`, the five always stated,
/// every other swept parameter), leaving out `skip` (a searched parameter).
pub fn described_columns<R: 'static>(
    plan: &Plan,
    of: DescribedOf<R>,
    run_id: bool,
    skip: Option<Param>,
) -> Vec<Column<R>> {
    let skipped = |name: &str| skip.is_some_and(|p| p.column() == name);
    let mut cols: Vec<Column<R>> = Vec::new();
    if run_id {
        cols.push(Column::new(
            "run_id",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(Some(of(r).run_id.clone()))),
        )
        .doc("The row's key: 16 hex digits hashing the spec hash and the index, unique within the dataset and across datasets."));
        cols.push(
            Column::new(
                "run_hash",
                "",
                Kind::Str,
                true,
                Box::new(move |r: &R| Cell::Str(of(r).run_hash.clone())),
            )
            .doc("16 hex digits hashing the fully resolved run: equal hashes are the same simulation."),
        );
        cols.push(Column::new(
            "same_as",
            "",
            Kind::Str,
            true,
            Box::new(move |r: &R| Cell::Str(of(r).same_as.clone())),
        )
        .doc("The `run_id` of the first row with the same `run_hash` (simulated once); null for a first appearance."));
    }
    cols.push(
        Column::new("index", "", Kind::U64, false, Box::new(move |r: &R| Cell::U64(Some(of(r).index))))
            .doc("Position of the row in the plan, from 0."),
    );
    cols.push(
        Column::new("grid", "", Kind::Str, false, Box::new(move |r: &R| Cell::Str(Some(of(r).grid.clone()))))
            .doc("Name of the grid (or sample) the row belongs to."),
    );
    if plan
        .grids
        .iter()
        .any(|g| g.sample.as_ref().is_some_and(|s| matches!(s.design.method, Method::Saltelli { .. })))
    {
        cols.push(Column::new(
            "sample_block",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(of(r).sample_block.clone())),
        )
        .doc("The row's block of a Saltelli design: `A`, `AB_j` (A with parameter j from B, numbered from 1), `BA_j` (second order), `B`."));
    }
    let always: [Column<R>; 7] = [
        Column::new(
            "vehicle",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(Some(of(r).vehicle.clone()))),
        )
        .doc("Vehicle: a library name or the vehicle file as given."),
        Column::new(
            "manoeuvre",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(Some(of(r).manoeuvre.clone()))),
        )
        .doc("Manoeuvre kind."),
        Column::new(
            "kinematics",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(Some(of(r).kinematics.clone()))),
        )
        .doc("Suspension kinematics: `paper` or `body`."),
        Column::new(
            "speed_kmh",
            "km/h",
            Kind::F64,
            false,
            Box::new(move |r: &R| Cell::F64(Some(of(r).speed_kmh))),
        )
        .doc("Forward speed."),
        Column::new(
            "height_m",
            "m",
            Kind::F64,
            false,
            Box::new(move |r: &R| Cell::F64(Some(of(r).height_m))),
        )
        .doc("Height of the sprung mass's centre of gravity above the roll axis, as swept."),
        Column::new(
            "amplitude_deg",
            "deg",
            Kind::F64,
            false,
            Box::new(move |r: &R| Cell::F64(Some(of(r).amplitude_deg))),
        )
        .doc("Signed road-wheel steering amplitude."),
        Column::new(
            "handwheel_amplitude_deg",
            "deg",
            Kind::F64,
            false,
            Box::new(move |r: &R| Cell::F64(Some(of(r).handwheel_amplitude_deg))),
        )
        .doc("The same amplitude at the handwheel, through the steering ratio."),
    ];
    cols.extend(always.into_iter().filter(|c| !skipped(&c.name)));
    for (i, p) in plan.swept.iter().enumerate() {
        if ALWAYS.contains(&p.column().as_str()) {
            continue;
        }
        let kind = if p.is_categorical() { Kind::Str } else { Kind::F64 };
        cols.push(
            Column::new(
                p.column(),
                p.unit(),
                kind,
                true,
                Box::new(move |r: &R| match &of(r).swept[i] {
                    Some(Stated::Num(x)) => Cell::F64(Some(*x)),
                    Some(Stated::Name(n)) => Cell::Str(Some(n.clone())),
                    None if kind == Kind::Str => Cell::Str(None),
                    None => Cell::F64(None),
                }),
            )
            .doc(p.quantity().map_or("A swept parameter, by name.", |q| q.doc)),
        );
    }
    cols
}

/// The static-measure columns: `h_cg_m`, `ssf`, `static_rollover_threshold_g`,
/// `friction_limit_g`, `steady_state_limit` (`tips` or `slides`).
pub fn static_columns<R: 'static>(of: DescribedOf<R>) -> Vec<Column<R>> {
    let f = |name: &'static str, unit: &'static str, get: fn(&StaticMeasures) -> f64| {
        Column::new(
            name,
            unit,
            Kind::F64,
            true,
            Box::new(move |r: &R| Cell::F64(of(r).statics.as_ref().map(get).filter(|v| v.is_finite()))),
        )
    };
    vec![
        f("h_cg_m", "m", |s| s.h_cg_m)
            .doc("Height of the whole vehicle's centre of gravity above the ground."),
        f("ssf", "1", |s| s.ssf).doc("Static stability factor (t_front + t_rear) / (2 h_cg)."),
        f("static_rollover_threshold_g", "g", |s| s.static_rollover_threshold_g)
            .doc("Quasi-static rollover threshold, friction ignored; null if none below 10 g."),
        f("friction_limit_g", "g", |s| s.friction_limit_g)
            .doc("Most lateral acceleration the tyres hold in steady cornering."),
        Column::new(
            "steady_state_limit",
            "",
            Kind::Str,
            true,
            Box::new(move |r: &R| {
                Cell::Str(
                    of(r).statics.map(|s| if s.tips_before_sliding { "tips" } else { "slides" }.to_string()),
                )
            }),
        )
        .doc("`tips` when the rollover threshold is below the friction limit, else `slides`."),
    ]
}

/// A nullable float column read from a summary found through `get`.
pub fn summary_column<R: 'static>(
    name: &str,
    unit: &'static str,
    get: fn(&R) -> Option<&RunSummary>,
    f: fn(&RunSummary) -> Option<f64>,
) -> Column<R> {
    Column::new(name, unit, Kind::F64, true, Box::new(move |r: &R| Cell::F64(get(r).and_then(f))))
}

fn ok(r: &RunRow) -> Option<&RunSummary> {
    r.result.as_ref().ok()
}

/// The table definition of `runs.parquet` for `plan`.
pub fn table(plan: &Plan) -> TableDef<RunRow> {
    let of: DescribedOf<RunRow> = |r| &r.run;
    let mut cols = described_columns(plan, of, true, None);
    let m =
        |name: &str, unit: &'static str, f: fn(&RunSummary) -> Option<f64>| summary_column(name, unit, ok, f);
    cols.extend([
        m("peak_roll_deg", "deg", |s| Some(s.peak_roll_deg)).doc("Largest absolute roll angle of the sprung mass."),
        m("peak_roll_time_s", "s", |s| Some(s.peak_roll_time_s)).doc("Time of the roll peak."),
        m("peak_ri", "1", |s| Some(s.peak_ri)).doc("Largest absolute roll index RI, the whole vehicle's load-transfer ratio (1: both wheels of one side lifted)."),
        m("peak_ri_time_s", "s", |s| Some(s.peak_ri_time_s)).doc("Time of the RI peak."),
        m("peak_ltr_front", "1", |s| Some(s.peak_ltr_front)).doc("Largest absolute load-transfer ratio of the front axle."),
        m("peak_ltr_rear", "1", |s| Some(s.peak_ltr_rear)).doc("Largest absolute load-transfer ratio of the rear axle."),
        m("min_fz_fl_n", "N", |s| Some(s.min_fz_n[0])).doc("Smallest vertical tyre force, front left."),
        m("min_fz_fr_n", "N", |s| Some(s.min_fz_n[1])).doc("Smallest vertical tyre force, front right."),
        m("min_fz_rl_n", "N", |s| Some(s.min_fz_n[2])).doc("Smallest vertical tyre force, rear left."),
        m("min_fz_rr_n", "N", |s| Some(s.min_fz_n[3])).doc("Smallest vertical tyre force, rear right."),
        Column::new(
            "wheel_lift",
            "",
            Kind::Bool,
            true,
            Box::new(|r: &RunRow| Cell::Bool(ok(r).map(|s| s.wheel_lift_time_s.is_some()))),
        )
        .doc("Whether a wheel lifted off the ground."),
        m("wheel_lift_time_s", "s", |s| s.wheel_lift_time_s).doc("Time the first wheel lifted (a vertical tyre force reached 0); null if none did."),
        Column::new(
            "rollover",
            "",
            Kind::Bool,
            true,
            Box::new(|r: &RunRow| Cell::Bool(ok(r).map(|s| s.rollover))),
        )
        .doc("Whether both wheels of one side lifted (absolute RI reached 1)."),
        m("rollover_time_s", "s", |s| s.rollover_time_s).doc("Time of rollover; null if the run did not roll over."),
        m("peak_ay_g", "g", |s| Some(s.peak_ay_g)).doc("Largest absolute lateral acceleration."),
        m("peak_yaw_rate_deg_s", "deg/s", |s| Some(s.peak_yaw_rate_deg_s)).doc("Largest absolute yaw rate."),
        m("peak_sideslip_deg", "deg", |s| Some(s.peak_sideslip_deg)).doc("Largest absolute side-slip angle atan(v_y/v_x)."),
        m("reversal_time_s", "s", |s| s.reversal_time_s).doc("Time of a fishhook's steer reversal; null for other manoeuvres or if it rolled over first."),
        m("t_final_s", "s", |s| Some(s.t_final_s)).doc("Time the run ended: `t_end_s`, or earlier at rollover."),
        Column::new(
            "rhs_evals",
            "",
            Kind::U64,
            true,
            Box::new(|r: &RunRow| Cell::U64(ok(r).map(|s| s.rhs_evals))),
        )
        .doc("Right-hand-side evaluations the run spent."),
        Column::new("steps", "", Kind::U64, true, Box::new(|r: &RunRow| Cell::U64(ok(r).map(|s| s.steps))))
        .doc("Accepted integration steps."),
    ]);
    if plan.has_tyre_files() {
        cols.push(
            Column::new(
                "tyre_outside_steps",
                "",
                Kind::U64,
                true,
                Box::new(|r: &RunRow| Cell::U64(ok(r).and_then(|s| s.tyre_outside_steps))),
            )
            .doc("Accepted steps ending with a loaded wheel outside its tyre property file's ranges (the inputs are then held at the range's edge); null without property files."),
        );
    }
    if plan.has_speed_states() {
        let sp = |name: &str, f: fn(&RunSummary) -> Option<f64>| summary_column(name, "km/h", ok, f);
        cols.extend([
            sp("speed_final_kmh", |s| s.speed.map(|v| v.final_kmh))
                .doc("Forward speed where the run ended; null at constant speed (it stays speed_kmh)."),
            sp("speed_min_kmh", |s| s.speed.map(|v| v.min_kmh))
                .doc("Lowest forward speed at the end of an integration step; null at constant speed."),
            sp("speed_at_peak_roll_kmh", |s| s.speed.map(|v| v.at_peak_roll_kmh))
                .doc("Forward speed at the roll peak; null at constant speed."),
            summary_column("stopped_time_s", "s", ok, |s| s.speed.and_then(|v| v.stopped_time_s))
                .doc("When the car slowed below 3.6 km/h, ending the run; null if it did not."),
            summary_column("peak_ax_g", "g", ok, |s| s.speed.map(|v| v.peak_ax_g))
                .doc("Largest absolute longitudinal acceleration of the body, a_x = v̇_x − r v_y (0 while the speed is held); null at constant speed."),
            summary_column("mfdd_m_s2", "m/s^2", ok, |s| s.speed.and_then(|v| v.mfdd_m_s2))
                .doc("A braking run's mean fully developed deceleration (UN ECE R13): the deceleration averaged over distance from 0.8 to 0.1 times the speed where braking begins; null for the other speed programs and where the speed did not fall to 0.1 times it."),
        ]);
    }
    if plan.manoeuvre_kinds().contains(&crate::scenario::ManoeuvreKind::BrakingInTurn) {
        cols.extend(braking_columns());
    }
    if plan.has_lane_changes() {
        cols.extend(lane_columns(ok));
    }
    cols.extend(static_columns(of));
    cols.extend(status_columns(|r: &RunRow| {
        (if r.result.is_ok() { "ok" } else { "failed" }, r.result.as_ref().err().map(|e| e.to_string()))
    }));
    TableDef::new(cols)
}

/// Braking in a turn's columns (null for other manoeuvres, and at 1 s for runs that
/// ended sooner).
fn braking_columns() -> Vec<Column<RunRow>> {
    let b =
        |name: &str, unit: &'static str, f: fn(&RunSummary) -> Option<f64>| summary_column(name, unit, ok, f);
    vec![
        b("braking_yaw_rate_initial_deg_s", "deg/s", |s| s.braking.map(|b| b.yaw_rate_initial_deg_s)).doc("Braking in a turn: yaw rate at the onset of braking (the steady circle's)."),
        b("braking_ay_initial_g", "g", |s| s.braking.map(|b| b.ay_initial_g)).doc("Braking in a turn: lateral acceleration at the onset of braking."),
        b("braking_yaw_rate_1s_deg_s", "deg/s", |s| s.braking.and_then(|b| b.yaw_rate_1s_deg_s)).doc("Braking in a turn: yaw rate 1 s after the onset of braking."),
        b("braking_yaw_rate_ratio_1s", "1", |s| s.braking.and_then(|b| b.yaw_rate_ratio_1s)).doc("Braking in a turn: the yaw rate 1 s after the onset over the one that keeps the initial radius at the speed then (above 1: the car turns in)."),
        b("braking_path_deviation_1s_m", "m", |s| s.braking.and_then(|b| b.path_deviation_1s_m)).doc("Braking in a turn: distance of the CG outside the initial circle 1 s after the onset (negative: inside)."),
        b("braking_speed_1s_kmh", "km/h", |s| s.braking.and_then(|b| b.speed_1s_kmh)).doc("Braking in a turn: forward speed 1 s after the onset of braking."),
    ]
}

/// The closed-loop lane change's columns (null for other manoeuvres): `passed`,
/// `cone_strikes`, `first_strike_gate`, `first_strike_time_s`, `max_path_error_m`,
/// `peak_handwheel_deg`, `peak_handwheel_rate_deg_s`.
pub fn lane_columns<R: 'static>(get: fn(&R) -> Option<&RunSummary>) -> Vec<Column<R>> {
    let lane = move |r: &R| get(r).and_then(|s| s.lane);
    let f = |name: &str, unit: &'static str, f: fn(&LaneSummary) -> Option<f64>| {
        Column::new(
            name,
            unit,
            Kind::F64,
            true,
            Box::new(move |r: &R| Cell::F64(lane(r).as_ref().and_then(f))),
        )
    };
    let u = |name: &str, f: fn(&LaneSummary) -> Option<u32>| {
        Column::new(
            name,
            "",
            Kind::U64,
            true,
            Box::new(move |r: &R| Cell::U64(lane(r).as_ref().and_then(f).map(u64::from))),
        )
    };
    vec![
        Column::new(
            "passed",
            "",
            Kind::Bool,
            true,
            Box::new(move |r: &R| Cell::Bool(lane(r).map(|l| l.passed))),
        )
        .doc("Whether the lane change passed: no cone struck and no rollover."),
        u("cone_strikes", |l| Some(l.cone_strikes))
            .doc("Gate boundaries struck (gate and side, each counted once)."),
        u("first_strike_gate", |l| l.first_strike_gate)
            .doc("The gate (1, 2 or 3) of the first strike; null if none."),
        f("first_strike_time_s", "s", |l| l.first_strike_time_s)
            .doc("Time of the first cone strike; null if none."),
        f("max_path_error_m", "m", |l| Some(l.max_path_error_m))
            .doc("Largest distance of the centre of gravity across the course's reference line."),
        f("peak_handwheel_deg", "deg", |l| Some(l.peak_handwheel_deg))
            .doc("Largest absolute handwheel angle the driver applied."),
        f("peak_handwheel_rate_deg_s", "deg/s", |l| Some(l.peak_handwheel_rate_deg_s))
            .doc("Largest absolute handwheel rate the driver applied."),
    ]
}

/// `status` and `message`, from a function giving both.
pub fn status_columns<R: 'static>(get: fn(&R) -> (&'static str, Option<String>)) -> Vec<Column<R>> {
    vec![
        Column::new(
            "status",
            "",
            Kind::Str,
            false,
            Box::new(move |r: &R| Cell::Str(Some(get(r).0.to_string()))),
        )
        .doc("`ok` or `failed` for a run; a search's or calibration's outcome for those tables."),
        Column::new("message", "", Kind::Str, true, Box::new(move |r: &R| Cell::Str(get(r).1)))
            .doc("Why the row failed; null when it did not."),
    ]
}
