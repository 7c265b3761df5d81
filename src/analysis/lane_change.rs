//! `rollsweep lane-change`: the highest entry speed at which the closed-loop driver takes
//! a vehicle through an ISO 3888 track without striking a cone or rolling over, found by
//! the threshold search with the `cone_strike` criterion (a scan that brackets the first
//! failing speed, then bisection), and the two runs either side of it with their paths.

use super::threshold::{search, Criterion, Search, Status};
use super::Error;
use crate::model::course::{Course, Standard};
use crate::model::library::NamedVehicle;
use crate::model::manoeuvre::{DriverParams, Manoeuvre, Target};
use crate::sim::lane::{LaneSummary, Outline};
use crate::sim::{simulate, RunInput, SimConfig, Trace};
use serde::Serialize;

/// Default search range (km/h).
pub const DEFAULT_RANGE_KMH: [f64; 2] = [20.0, 160.0];

/// Default bracket width (km/h).
pub const DEFAULT_TOLERANCE_KMH: f64 = 0.1;

/// Scan points over the default range: one every 5 km/h.
pub const SCAN_POINTS: usize = 29;

/// Trace rate of the two runs drawn (Hz).
pub const TRACE_RATE_HZ: f64 = 100.0;

/// One of the two runs either side of the highest passing speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Drive {
    /// Entry speed (km/h).
    pub speed_kmh: f64,
    /// How the lane change went.
    pub lane: LaneSummary,
    /// Every boundary struck, in order.
    pub strikes: Vec<crate::sim::lane::Strike>,
    /// Peak |φ| (deg).
    pub peak_roll_deg: f64,
    /// Peak |RI|.
    pub peak_ri: f64,
    /// Peak |a_y| (g).
    pub peak_ay_g: f64,
    /// Both wheels of a side lifted.
    pub rollover: bool,
    /// Forward speed as the centre of gravity reaches gates 1, 2 and 3 (km/h), read off
    /// the 100 Hz trace (to about 0.01 km/h across the kink of a release); `None` for a
    /// gate it did not reach.
    pub speed_at_gates_kmh: [Option<f64>; 3],
    /// Forward speed as the centre of gravity passes the end of gate 3 (km/h).
    pub speed_at_exit_kmh: Option<f64>,
    /// The path (x_m, y_m, yaw_deg, ...), for the chart.
    #[serde(skip)]
    pub trace: Trace,
}

/// The whole result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LaneChange {
    /// The vehicle as referenced.
    pub vehicle: String,
    /// `iso3888_1` or `iso3888_2`.
    pub standard: &'static str,
    /// Whether the first lane change is to the left.
    pub left_first: bool,
    /// Body width (m) that sets the gate widths.
    pub width_m: f64,
    /// Body length (m).
    pub length_m: f64,
    /// The driver's settings.
    pub driver: DriverParams,
    /// The speed program of every run: `constant`, or `coast` (the throttle released as
    /// the car reaches gate 1).
    pub speed_program: &'static str,
    /// The gates.
    pub course: Course,
    /// How the search ended.
    pub status: Status,
    /// The highest entry speed seen to pass (km/h): the bracket's lower end, or the
    /// range's upper end when every speed passed; `None` when the lowest failed.
    pub highest_passing_kmh: Option<f64>,
    /// The lowest speed seen to fail (km/h).
    pub first_failing_kmh: Option<f64>,
    /// Search range (km/h).
    pub range_kmh: [f64; 2],
    /// Simulations of the search.
    pub simulations: u32,
    /// The run at the highest passing speed.
    pub passing: Option<Drive>,
    /// The run at the first failing speed.
    pub failing: Option<Drive>,
    /// The body outline (for the chart).
    #[serde(skip)]
    pub outline: Outline,
}

/// What the search needs besides the vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The closed-loop input (an ISO 3888 track and its driver).
    pub manoeuvre: Manoeuvre,
    /// Search range (km/h).
    pub range_kmh: [f64; 2],
    /// Bracket width (km/h).
    pub tolerance_kmh: f64,
    /// Settings of every run (the duration is the track's).
    pub config: SimConfig,
    /// Whether the speed program (a coast or a brake) starts as the car reaches gate 1,
    /// whatever the entry speed, rather than at `config.speed.start_s`.
    pub release_at_gate_1: bool,
}

impl Options {
    /// The run of `vehicle` at `speed_kmh` with `config`.
    fn input(&self, vehicle: &NamedVehicle, speed_kmh: f64, mut config: SimConfig) -> RunInput {
        if self.release_at_gate_1 {
            config.speed.start_s = crate::model::course::ENTRY_X_M / (speed_kmh / 3.6);
        }
        RunInput { vehicle: vehicle.params.clone(), manoeuvre: self.manoeuvre.clone(), speed_kmh, config }
    }
}

/// The forward speed (km/h) of a run entering at `entry_kmh` as its centre of gravity
/// first reaches `x_m`, interpolated linearly in X between the trace's samples (the entry
/// speed where speed is not a state); `None` if it never did.
fn speed_at_x(trace: &Trace, entry_kmh: f64, x_m: f64) -> Option<f64> {
    let x = trace.column("x_m")?;
    let k = x.iter().position(|x| *x >= x_m)?;
    let Some(v) = trace.column("speed_kmh") else { return Some(entry_kmh) };
    if k == 0 {
        return Some(v[0]);
    }
    let f = (x_m - x[k - 1]) / (x[k] - x[k - 1]);
    Some(v[k - 1] + f * (v[k] - v[k - 1]))
}

fn drive(vehicle: &NamedVehicle, opts: &Options, speed_kmh: f64, course: &Course) -> Result<Drive, Error> {
    let config = SimConfig { trace_rate_hz: Some(TRACE_RATE_HZ), ..opts.config };
    let out = simulate(&opts.input(vehicle, speed_kmh, config))
        .map_err(|cause| Error::SimAt { speed_kmh, cause })?;
    let s = out.summary;
    let lane = s.lane.ok_or(Error::WrongManoeuvre("not a closed-loop run"))?;
    let trace = out.trace.unwrap_or_default();
    Ok(Drive {
        speed_at_gates_kmh: course.gates.map(|g| speed_at_x(&trace, speed_kmh, g.x_start_m)),
        speed_at_exit_kmh: speed_at_x(&trace, speed_kmh, course.end_x_m()),
        speed_kmh,
        strikes: lane.strikes.iter().flatten().copied().collect(),
        lane,
        peak_roll_deg: s.peak_roll_deg,
        peak_ri: s.peak_ri,
        peak_ay_g: s.peak_ay_g,
        rollover: s.rollover,
        trace,
    })
}

/// Searches `vehicle`'s highest passing speed and runs both sides of it again with
/// traces. Sequential and deterministic.
pub fn run(vehicle: &NamedVehicle, opts: &Options) -> Result<LaneChange, Error> {
    let Manoeuvre::ClosedLoop { target: Target::Track { standard, left_first }, driver } = opts.manoeuvre
    else {
        return Err(Error::WrongManoeuvre("lane-change needs an ISO 3888 manoeuvre"));
    };
    let [lo, hi] = opts.range_kmh;
    let s = Search {
        lo,
        hi,
        tolerance: opts.tolerance_kmh,
        scan_points: SCAN_POINTS,
        criterion: Criterion::ConeStrike,
    };
    let at = |speed_kmh: f64| simulate(&opts.input(vehicle, speed_kmh, opts.config)).map(|o| o.summary);
    let outcome = search(&s, at);
    let (passing, failing) = match outcome.status {
        Status::Failed => return Err(Error::Search(outcome.message.unwrap_or_default())),
        Status::NotReached => (Some(hi), None),
        Status::BelowRange => (None, Some(lo)), // failed at the range's start
        Status::Found => (Some(outcome.bracket[0]), Some(outcome.bracket[1])),
    };
    let found = Found { status: outcome.status, passing, failing, simulations: outcome.simulations };
    at_speeds(vehicle, opts, &found, (standard, left_first, driver))
}

/// What a search found: its status, the highest passing and the first failing speed
/// (km/h), and the simulations it took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// The search's status.
    pub status: Status,
    /// The highest speed that passed, if any did.
    pub passing: Option<f64>,
    /// The lowest speed that failed, if any did.
    pub failing: Option<f64>,
    /// Simulations the search took.
    pub simulations: u32,
}

/// The lane change of `vehicle` driven again, with traces, at the speeds a search found
/// (`rollsweep lane-change`'s own, or a dataset's row).
pub fn drives_at(vehicle: &NamedVehicle, opts: &Options, found: &Found) -> Result<LaneChange, Error> {
    let Manoeuvre::ClosedLoop { target: Target::Track { standard, left_first }, driver } = opts.manoeuvre
    else {
        return Err(Error::WrongManoeuvre("lane-change needs an ISO 3888 manoeuvre"));
    };
    at_speeds(vehicle, opts, found, (standard, left_first, driver))
}

fn at_speeds(
    vehicle: &NamedVehicle,
    opts: &Options,
    found: &Found,
    (standard, left_first, driver): (Standard, bool, DriverParams),
) -> Result<LaneChange, Error> {
    let &Found { status, passing, failing, simulations } = found;
    let p = &vehicle.params;
    let course = Course::new(standard, p.body_width_m(), left_first);
    let drive_at = |v: f64| drive(vehicle, opts, v, &course);
    Ok(LaneChange {
        vehicle: vehicle.name.clone(),
        standard: standard.name(),
        left_first,
        width_m: p.body_width_m(),
        length_m: p.body_length_m(),
        driver,
        speed_program: opts.config.speed.mode.name(),
        course,
        status,
        highest_passing_kmh: passing,
        first_failing_kmh: failing,
        range_kmh: opts.range_kmh,
        simulations,
        passing: passing.map(drive_at).transpose()?,
        failing: failing.map(drive_at).transpose()?,
        outline: Outline::of(p),
    })
}

impl LaneChange {
    /// Its title: the standard, the vehicle and the verdict.
    pub fn title(&self) -> String {
        let std = Standard::parse(self.standard).map_or(self.standard, Standard::title);
        let verdict = match (self.highest_passing_kmh, self.first_failing_kmh) {
            (Some(v), Some(f)) => format!("passes up to {v:.2} km/h, fails at {f:.2} km/h"),
            (Some(v), None) => format!("passes at every speed up to {v:.2} km/h"),
            (None, _) => format!("fails already at {:.1} km/h", self.range_kmh[0]),
        };
        format!("{std}, {} {}: {verdict}", self.vehicle, self.speed_phrase())
    }

    /// The speed program in words.
    pub fn speed_phrase(&self) -> &'static str {
        match self.speed_program {
            "constant" => "at constant speed",
            "coast" => "coasting from gate 1",
            other => other,
        }
    }

    /// The speeds of `d` at the gates and at the exit, in words (km/h).
    pub fn gate_speeds(d: &Drive) -> String {
        let kmh = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2}"));
        let gates: Vec<String> = d.speed_at_gates_kmh.iter().map(|v| kmh(*v)).collect();
        format!("{} km/h at gates 1, 2, 3; {} km/h at the exit", gates.join(", "), kmh(d.speed_at_exit_kmh))
    }

    /// The result as text.
    pub fn table(&self) -> String {
        let mut out = format!(
            "{}\n  body {:.3} m wide, {:.3} m long; first lane change to the {}; driver preview {} s, lead {} s\n",
            self.title(),
            self.width_m,
            self.length_m,
            if self.left_first { "left" } else { "right" },
            self.driver.preview_time_s,
            self.driver.lead_time_s
        );
        for (g, gate) in self.course.gates.iter().enumerate() {
            out.push_str(&format!(
                "  gate {}: x {:.2} to {:.2} m, width {:.3} m, y {:.3} to {:.3} m\n",
                g + 1,
                gate.x_start_m,
                gate.x_end_m,
                gate.width_m(),
                gate.y_right_m,
                gate.y_left_m
            ));
        }
        for (name, d) in [("passing", &self.passing), ("failing", &self.failing)] {
            let Some(d) = d else { continue };
            let first = d.strikes.first().map_or(String::new(), |s| {
                format!(
                    ", first at gate {} ({}) at {:.3} s",
                    s.gate,
                    if s.left { "left" } else { "right" },
                    s.time_s
                )
            });
            out.push_str(&format!(
                "  {name:<8} {:>6.2} km/h: {}{first}; path error {:.3} m; peak handwheel {:.0} deg, \
                 {:.0} deg/s; roll {:.2} deg, |RI| {}{}\n",
                d.speed_kmh,
                crate::model::shown::count(d.lane.cone_strikes.into(), "cone strike"),
                d.lane.max_path_error_m,
                d.lane.peak_handwheel_deg,
                d.lane.peak_handwheel_rate_deg_s,
                d.peak_roll_deg,
                crate::model::shown::short_of(d.peak_ri, 1.0, 3),
                if d.rollover { ", ROLLOVER" } else { "" }
            ));
            if self.speed_program != "constant" {
                out.push_str(&format!("  {:<8} speed {}\n", "", Self::gate_speeds(d)));
            }
        }
        out.push_str(&format!("  {}\n", crate::model::shown::count(self.simulations.into(), "simulation")));
        out
    }
}
