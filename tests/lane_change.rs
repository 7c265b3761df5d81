//! The closed-loop ISO 3888 lane changes (issue 17): the driver's convergence and steady
//! turn, the tracks, the passing speeds, mirror symmetry, independence of the output
//! rate, and the speed search against friction.

use rollsweep::analysis::lane_change::{run as lane_change, Options};
use rollsweep::model::course::{Standard, Target};
use rollsweep::model::driver::DriverParams;
use rollsweep::model::library::{self, NamedVehicle};
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::turn::{steady_turn, Condition};
use rollsweep::sim::{simulate, RunInput, RunOutput, SimConfig};

const LIBRARY: [&str; 4] = ["paper_sedan", "ford_escort", "bmw_320i", "vw_vanagon"];

/// The straight-line overshoot the README documents for the default driver: at most
/// 16 % of the initial offset from 20 to 120 km/h on every library vehicle.
const DOCUMENTED_OVERSHOOT: f64 = 0.16;

fn closed(target: Target) -> Manoeuvre {
    Manoeuvre::ClosedLoop { target, driver: DriverParams::default() }
}

fn track(standard: Standard, left_first: bool) -> Manoeuvre {
    closed(Target::Track { standard, left_first })
}

fn run(vehicle: &str, manoeuvre: Manoeuvre, speed_kmh: f64, config: SimConfig) -> RunOutput {
    let input = RunInput { vehicle: library::named(vehicle).unwrap(), manoeuvre, speed_kmh, config };
    simulate(&input).unwrap()
}

fn traced(t_end_s: f64, rate_hz: f64) -> SimConfig {
    SimConfig { t_end_s, trace_rate_hz: Some(rate_hz), ..SimConfig::default() }
}

#[test]
fn the_driver_closes_an_offset_without_overshoot_beyond_its_damping() {
    for vehicle in LIBRARY {
        for speed in [20.0, 60.0, 120.0] {
            let out = run(vehicle, closed(Target::Straight { offset_m: 1.0 }), speed, traced(12.0, 100.0));
            let trace = out.trace.unwrap();
            let y = trace.column("y_m").unwrap();
            let overshoot = y.iter().fold(f64::MIN, |m, v| m.max(*v)) - 1.0;
            assert!(overshoot <= DOCUMENTED_OVERSHOOT, "{vehicle} at {speed} km/h overshoots {overshoot} m");
            assert!(
                (y[y.len() - 1] - 1.0).abs() < 1e-3,
                "{vehicle} at {speed} km/h ends at {}",
                y[y.len() - 1]
            );
            // It gets there: 90 % of the way within 2 s.
            let t = trace.column("t_s").unwrap();
            let t90 = t[y.iter().position(|v| *v >= 0.9).unwrap()];
            assert!(t90 < 2.0, "{vehicle} at {speed} km/h: 90 % at {t90} s");
        }
    }
}

#[test]
fn on_a_circle_the_driver_settles_on_the_radius_with_the_steady_steer() {
    let radius = 60.0;
    for (vehicle, speed) in [("paper_sedan", 40.0), ("paper_sedan", 60.0), ("bmw_320i", 60.0)] {
        let out = run(vehicle, closed(Target::Circle { radius_m: radius }), speed, traced(30.0, 100.0));
        let y = &out.final_state;
        let ix = rollsweep::model::vehicle::ix::X;
        let r_now = (y[ix].powi(2) + (y[ix + 1] - radius).powi(2)).sqrt();
        assert!((r_now / radius - 1.0).abs() < 0.01, "{vehicle} at {speed} km/h on R {r_now}");
        // Settled: the yaw rate is that of the circle the CG is on.
        let trace = out.trace.unwrap();
        let delta_deg = *trace.column("delta_deg").unwrap().last().unwrap();
        let r = y[rollsweep::model::vehicle::ix::R];
        let vx = speed / 3.6;
        let steady = steady_turn(
            &library::named(vehicle).unwrap(),
            speed,
            Condition::LateralAcceleration { ay_m_per_s2: r * vx },
        )
        .unwrap();
        assert!(
            (delta_deg.to_radians() / steady.delta_rad - 1.0).abs() < 1e-4,
            "{vehicle} at {speed} km/h: driver {delta_deg} deg, steady solver {} deg",
            steady.delta_rad.to_degrees()
        );
        assert!((y[rollsweep::model::vehicle::ix::VY] - steady.vy_m_per_s).abs() < 1e-4);
    }
}

#[test]
fn every_library_vehicle_passes_both_tracks_at_40_kmh() {
    for vehicle in LIBRARY {
        for standard in Standard::ALL {
            let out = run(vehicle, track(standard, true), 40.0, SimConfig::default());
            let lane = out.summary.lane.unwrap();
            assert!(lane.passed && lane.cone_strikes == 0, "{vehicle} on {standard:?}: {lane:?}");
            assert!(lane.max_path_error_m < 0.6, "{vehicle} on {standard:?}: {lane:?}");
            assert!(lane.peak_handwheel_deg > 30.0 && lane.peak_handwheel_deg < 540.0);
        }
    }
}

#[test]
fn the_paper_sedan_strikes_cones_at_120_kmh_in_the_moose_test() {
    let out = run("paper_sedan", track(Standard::Iso3888_2, true), 120.0, SimConfig::default());
    let lane = out.summary.lane.unwrap();
    assert!(lane.cone_strikes > 0 && !lane.passed, "{lane:?}");
    let (gate, t) = (lane.first_strike_gate.unwrap(), lane.first_strike_time_s.unwrap());
    assert!((1..=3).contains(&gate) && t > 0.0 && t < out.summary.t_final_s);
    // The strikes listed are the count, first one first.
    let strikes: Vec<_> = lane.strikes.iter().flatten().collect();
    assert_eq!(strikes.len() as u32, lane.cone_strikes);
    assert_eq!(strikes[0].gate, gate);
    assert_eq!(strikes[0].time_s, t);
}

#[test]
fn a_right_first_track_mirrors_the_results() {
    for (standard, speed) in
        [(Standard::Iso3888_1, 70.0), (Standard::Iso3888_2, 58.0), (Standard::Iso3888_2, 90.0)]
    {
        let left = run("paper_sedan", track(standard, true), speed, traced(60.0, 50.0));
        let right = run("paper_sedan", track(standard, false), speed, traced(60.0, 50.0));
        let (l, r) = (left.summary.lane.unwrap(), right.summary.lane.unwrap());
        assert_eq!(l.cone_strikes, r.cone_strikes, "{standard:?} at {speed}");
        assert_eq!(l.first_strike_gate, r.first_strike_gate);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * a.abs().max(1.0);
        assert!(close(l.max_path_error_m, r.max_path_error_m));
        assert!(close(l.peak_handwheel_deg, r.peak_handwheel_deg));
        assert!(close(left.summary.peak_roll_deg, right.summary.peak_roll_deg));
        assert!(close(left.summary.peak_ri, right.summary.peak_ri));
        for (a, b) in left
            .trace
            .as_ref()
            .unwrap()
            .column("y_m")
            .unwrap()
            .iter()
            .zip(right.trace.unwrap().column("y_m").unwrap())
        {
            assert!(close(*a, -b), "y {a} against {b}");
        }
        for (a, b) in l.strikes.iter().flatten().zip(r.strikes.iter().flatten()) {
            assert_eq!((a.gate, a.left), (b.gate, !b.left));
            assert!(close(a.y_m, -b.y_m) && close(a.time_s, b.time_s));
        }
    }
}

#[test]
fn the_strikes_do_not_depend_on_the_output_rate() {
    for speed in [62.0, 75.0, 120.0] {
        let base = run("paper_sedan", track(Standard::Iso3888_2, true), speed, SimConfig::default()).summary;
        for rate in [10.0, 100.0, 1000.0, 2500.0] {
            let traced =
                run("paper_sedan", track(Standard::Iso3888_2, true), speed, traced(12.0, rate)).summary;
            assert_eq!(traced, base, "at {speed} km/h with a {rate} Hz trace");
        }
    }
}

fn highest_passing(vehicle: &str, standard: Standard, friction: f64) -> (f64, bool) {
    let mut params = library::named(vehicle).unwrap();
    params.tyre.friction_scale = friction;
    let v = NamedVehicle { name: vehicle.to_string(), params };
    let opts = Options {
        manoeuvre: track(standard, true),
        range_kmh: [20.0, 160.0],
        release_at_gate_1: false,
        tolerance_kmh: 0.1,
        config: SimConfig::default(),
    };
    let r = lane_change(&v, &opts).unwrap();
    let failing = r.failing.unwrap();
    (r.highest_passing_kmh.unwrap(), failing.rollover)
}

#[test]
fn the_highest_passing_speed_grows_with_friction_where_grip_limits_it() {
    // The paper sedan slides before it tips (SSF 1.61): more grip, a faster pass.
    for standard in Standard::ALL {
        let speeds: Vec<f64> = [0.5, 0.7, 0.9, 1.0, 1.1, 1.3, 1.5]
            .iter()
            .map(|f| highest_passing("paper_sedan", standard, *f).0)
            .collect();
        assert!(speeds.windows(2).all(|w| w[1] >= w[0]), "{standard:?}: {speeds:?}");
        assert!(speeds[6] > speeds[0] + 10.0, "{standard:?}: {speeds:?}");
    }
}

#[test]
fn past_the_point_where_a_van_tips_more_grip_lowers_its_passing_speed() {
    // Not monotone, and rightly: with enough grip the tall VW Vanagon rolls over before
    // it slides, and a rollover fails the test at a lower speed than the cones did.
    let (at_1_1, rolled_1_1) = highest_passing("vw_vanagon", Standard::Iso3888_2, 1.1);
    let (at_1_5, rolled_1_5) = highest_passing("vw_vanagon", Standard::Iso3888_2, 1.5);
    assert!(!rolled_1_1 && rolled_1_5, "fails by cones at 1.1, by rollover at 1.5");
    assert!(at_1_5 < at_1_1 - 2.0, "{at_1_5} against {at_1_1}");
}

#[test]
fn the_search_brackets_the_first_failing_speed() {
    let v = NamedVehicle { name: "paper_sedan".into(), params: library::named("paper_sedan").unwrap() };
    let opts = Options {
        manoeuvre: track(Standard::Iso3888_2, true),
        range_kmh: [20.0, 160.0],
        release_at_gate_1: false,
        tolerance_kmh: 0.1,
        config: SimConfig::default(),
    };
    let r = lane_change(&v, &opts).unwrap();
    let (pass, fail) = (r.passing.unwrap(), r.failing.unwrap());
    assert!(pass.lane.passed && !fail.lane.passed);
    assert!(fail.speed_kmh > pass.speed_kmh && fail.speed_kmh - pass.speed_kmh <= 0.1);
    assert_eq!(r.course.gates[1].width_m(), v.params.body_width_m() + 1.0);
    assert!(!pass.trace.is_empty() && pass.trace.column("yaw_deg").is_some());
}

// ---- end to end, through the binary ----

mod cli {
    use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
    use std::path::Path;
    use std::process::{Command, Output};

    fn rollsweep(args: &[&str]) -> Output {
        Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().expect("binary runs")
    }

    fn ok(out: &Output) -> serde_json::Value {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    }

    fn table(path: &Path) -> RecordBatch {
        let (schema, batches, _) = rollsweep::output::parquet::read_file(path).unwrap();
        arrow_select::concat::concat_batches(&schema, &batches).unwrap()
    }

    fn col<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> &'a T {
        b.column_by_name(name)
            .unwrap_or_else(|| panic!("no column {name}"))
            .as_any()
            .downcast_ref::<T>()
            .unwrap()
    }

    #[test]
    fn sim_runs_a_lane_change_and_reports_it() {
        let v = ok(&rollsweep(&["sim", "--manoeuvre", "iso3888-2", "--speed-kmh", "50", "--json"]));
        assert_eq!(v["input"]["manoeuvre"], "iso3888_2");
        let lane = &v["lane"];
        assert_eq!(lane["passed"], true);
        assert_eq!(lane["cone_strikes"], 0);
        assert!(lane["max_path_error_m"].as_f64().unwrap() > 0.0);
        // The run lasts until the rear clears the last gate, not the 12 s default.
        let t = v["t_final_s"].as_f64().unwrap();
        assert_eq!(v["input"]["t_end_s"].as_f64().unwrap(), t);
        assert!(t > 4.0 && t < 7.0, "{t}");
        let right = ok(&rollsweep(&[
            "sim",
            "--manoeuvre",
            "iso3888-2",
            "--speed-kmh",
            "50",
            "--direction",
            "right",
            "--json",
        ]));
        let (l, r) = (v["peak_roll_deg"].as_f64().unwrap(), right["peak_roll_deg"].as_f64().unwrap());
        assert!((l - r).abs() < 1e-9 * l, "mirrored: {l} against {r}");
        let text = rollsweep(&["sim", "--manoeuvre", "iso3888-1", "--speed-kmh", "120"]);
        let text = String::from_utf8_lossy(&text.stdout);
        assert!(text.contains("passed                 NO") && text.contains("cone strikes"), "{text}");
    }

    #[test]
    fn bad_driver_settings_are_named_all_at_once() {
        let out = rollsweep(&[
            "sim",
            "--manoeuvre",
            "iso3888-2",
            "--preview-time-s",
            "0",
            "--steer-lag-s",
            "-1",
            "--amplitude-deg",
            "3",
            "--pause-s",
            "1",
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        for needle in [
            "`amplitude_deg`: does not apply to manoeuvre iso3888_2: its driver steers",
            "`preview_time_s`: 0 is out of range: allowed is a number in (0, 5] s",
            "`steer_lag_s`: -1 is out of range: allowed is a number in (0, 1] s",
            "`pause_s`: does not apply to manoeuvre iso3888_2",
        ] {
            assert!(err.contains(needle), "missing {needle:?} in\n{err}");
        }
        let out = rollsweep(&[
            "lane-change",
            "--standard",
            "iso3888-1",
            "--preview-time-s",
            "-1",
            "--steer-lag-s",
            "0",
            "--range-kmh",
            "50",
            "40",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        for needle in [
            "--preview-time-s: -1 is out of range: allowed is a number in (0, 5] s",
            "--steer-lag-s: 0 is out of range",
            "--range-kmh 50 40: allowed is 0 < LO < HI <= 500 km/h",
        ] {
            assert!(err.contains(needle), "missing {needle:?} in\n{err}");
        }
        let open = rollsweep(&["sim", "--case", "1", "--preview-time-s", "0.5"]);
        assert!(String::from_utf8_lossy(&open.stderr)
            .contains("`preview_time_s`: does not apply to manoeuvre case1"));
    }

    #[test]
    fn lane_change_finds_the_highest_passing_speed_and_draws_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let chart = dir.path().join("lc.png");
        let out = rollsweep(&[
            "lane-change",
            "--standard",
            "iso3888-1",
            "--vehicle",
            "bmw_320i",
            "--json",
            "--chart",
            chart.to_str().unwrap(),
        ]);
        let v = ok(&out);
        assert_eq!(v["standard"], "iso3888_1");
        assert_eq!(v["width_m"], 1.61);
        let (pass, fail) =
            (v["highest_passing_kmh"].as_f64().unwrap(), v["first_failing_kmh"].as_f64().unwrap());
        assert!(pass > 40.0 && fail > pass && fail - pass <= 0.1, "{pass} {fail}");
        assert_eq!(v["passing"]["lane"]["passed"], true);
        assert_eq!(v["failing"]["lane"]["passed"], false);
        assert_eq!(v["course"]["gates"].as_array().unwrap().len(), 3);
        assert_eq!(v["course"]["gates"][1]["y_right_m"], 3.5);
        // The same search as a threshold with the cone-strike criterion.
        let t = ok(&rollsweep(&[
            "threshold",
            "--manoeuvre",
            "iso3888-1",
            "--vehicle",
            "bmw_320i",
            "--axis",
            "speed_kmh",
            "--range",
            "20",
            "160",
            "--tolerance",
            "0.1",
            "--scan-points",
            "29",
            "--criterion",
            "cone-strike",
            "--json",
        ]));
        assert_eq!(t["bracket"][0].as_f64().unwrap(), pass);
        assert_eq!(t["value"].as_f64().unwrap(), fail);
        let png = std::fs::read(&chart).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn a_sweep_of_lane_changes_has_their_columns_and_a_cone_strike_threshold() {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("lc.toml");
        std::fs::write(
            &spec,
            r#"
name = "lc"
[manoeuvre]
kind = "case1"
[[axis]]
param = "manoeuvre"
values = ["case1", "iso3888_2"]
[[axis]]
param = "speed_kmh"
values = [40, 120]
"#,
        )
        .unwrap();
        let out = dir.path().join("out");
        let status = rollsweep(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        let b = table(&out.join("runs.parquet"));
        let kind = col::<StringArray>(&b, "manoeuvre");
        let passed = col::<BooleanArray>(&b, "passed");
        let strikes = col::<UInt64Array>(&b, "cone_strikes");
        let err = col::<Float64Array>(&b, "max_path_error_m");
        for i in 0..b.num_rows() {
            let lane = kind.value(i) == "iso3888_2";
            assert_eq!(passed.is_valid(i), lane, "row {i}");
            assert_eq!(err.is_valid(i), lane);
        }
        assert_eq!((passed.value(2), strikes.value(2)), (true, 0), "40 km/h passes");
        assert!(!passed.value(3) && strikes.value(3) > 0, "120 km/h strikes");
        let schema = b.schema();
        assert_eq!(schema.field_with_name("max_path_error_m").unwrap().metadata()["unit"], "m");

        std::fs::write(
            &spec,
            r#"
name = "lc_threshold"
[manoeuvre]
kind = "iso3888_2"
[threshold]
axis = "speed_kmh"
range = [20, 160]
tolerance = 0.5
criterion = "cone_strike"
[[axis]]
param = "vehicle"
values = ["paper_sedan", "vw_vanagon"]
"#,
        )
        .unwrap();
        let out = dir.path().join("thr");
        let status = rollsweep(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"]);
        assert!(status.status.success(), "{}", String::from_utf8_lossy(&status.stderr));
        let b = table(&out.join("thresholds.parquet"));
        let v = col::<Float64Array>(&b, "threshold_speed_kmh");
        assert!((0..2).all(|i| v.value(i) > 40.0 && v.value(i) < 80.0), "{v:?}");
    }

    #[test]
    fn cone_strike_needs_a_lane_change() {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("bad.toml");
        std::fs::write(
            &spec,
            "name = \"bad\"\n[manoeuvre]\nkind = \"case3\"\n[threshold]\naxis = \"speed_kmh\"\nrange = [40, 200]\ntolerance = 1\ncriterion = \"cone_strike\"\n",
        )
        .unwrap();
        let out = rollsweep(&["plan", spec.to_str().unwrap()]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("threshold.criterion") && err.contains("cone_strike needs a closed-loop manoeuvre"),
            "{err}"
        );
    }
}

/// The cone lines of both tracks for a 2.16 m wide vehicle, typed from Project Chrono's
/// `ISO3888_Helper` (projectchrono/chrono, src/demos/vehicle/demo_HMMWV/
/// demo_VEH_HMMWV_DoubleLaneChange.cpp, whose HMMWV is 2.16 m wide): its left and right
/// lines P1…P6, left turn, X measured from gate A's entry. The numbers are Chrono's, not
/// the formulas of `model::course` restated.
#[test]
fn the_gates_are_the_cone_lines_of_chronos_iso3888_helper() {
    use rollsweep::model::course::{Course, ENTRY_X_M};
    // (x start, x end, right line y, left line y) of gates A, B, C.
    let chrono = [
        (
            Standard::Iso3888_1,
            [(0.0, 15.0, -1.313, 1.313), (45.0, 70.0, 3.5, 6.342), (95.0, 110.0, -1.313, 1.745)],
        ),
        (
            Standard::Iso3888_2,
            [(0.0, 12.0, -1.313, 1.313), (25.5, 36.5, 2.313, 5.473), (49.0, 61.0, -1.313, 1.687)],
        ),
    ];
    for (standard, gates) in chrono {
        let course = Course::new(standard, 2.16, true);
        for (k, (g, want)) in course.gates.iter().zip(gates).enumerate() {
            let got = (g.x_start_m - ENTRY_X_M, g.x_end_m - ENTRY_X_M, g.y_right_m, g.y_left_m);
            let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
            assert!(
                close(got.0, want.0) && close(got.1, want.1) && close(got.2, want.2) && close(got.3, want.3),
                "{standard:?} gate {}: {got:?}, Chrono {want:?}",
                k + 1
            );
        }
    }
}

/// With the throttle released at gate 1 the car reaches gate 2 slower, so it passes at a
/// higher entry speed than at constant speed, by the few tenths the guide quotes.
#[test]
fn a_coast_from_gate_1_passes_faster_than_constant_speed() {
    use rollsweep::model::speed::{SpeedMode, SpeedProgram};
    let v = NamedVehicle { name: "paper_sedan".into(), params: library::named("paper_sedan").unwrap() };
    let at = |speed: SpeedProgram| {
        let opts = Options {
            manoeuvre: track(Standard::Iso3888_2, true),
            range_kmh: [20.0, 160.0],
            tolerance_kmh: 0.1,
            config: SimConfig { speed, ..SimConfig::default() },
            release_at_gate_1: true,
        };
        lane_change(&v, &opts).unwrap().highest_passing_kmh.unwrap()
    };
    let constant = at(SpeedProgram::CONSTANT);
    let coast = at(SpeedProgram { mode: SpeedMode::Coast, ..SpeedProgram::CONSTANT });
    assert!(coast > constant && coast < constant + 1.0, "coast {coast}, constant {constant}");
}

/// `lane-change --speed coast` says so: the text, the chart and the JSON name the speed
/// program and give the speed at each gate and at the exit, falling from the entry speed
/// at gate 1, where the throttle is released; at constant speed they are the entry speed.
#[test]
fn a_coasting_lane_change_names_its_program_and_its_speeds_at_the_gates() {
    use rollsweep::request::{LaneChangeRequest, LaneSpeed};
    let request =
        LaneChangeRequest { standard: Standard::Iso3888_2, speed: LaneSpeed::Coast, ..Default::default() };
    let coast = rollsweep::request::lane_change(&request).unwrap();
    assert_eq!(coast.speed_program, "coast");
    for d in [coast.passing.as_ref().unwrap(), coast.failing.as_ref().unwrap()] {
        let [g1, g2, g3] = d.speed_at_gates_kmh.map(Option::unwrap);
        let exit = d.speed_at_exit_kmh.unwrap();
        // Read off the 100 Hz trace, across the kink of the release: to 0.01 km/h.
        assert!((g1 - d.speed_kmh).abs() < 0.01, "released at gate 1: {g1} vs {}", d.speed_kmh);
        assert!(g1 > g2 && g2 > g3 && g3 > exit && exit > 0.8 * g1, "{g1} {g2} {g3} {exit}");
    }
    let text = coast.table();
    assert!(
        text.lines().next().unwrap().contains("paper_sedan coasting from gate 1: passes up to"),
        "{text}"
    );
    let d = coast.passing.as_ref().unwrap();
    let speeds = format!(
        "speed {:.2}, {:.2}, {:.2} km/h at gates 1, 2, 3; {:.2} km/h at the exit",
        d.speed_kmh,
        d.speed_at_gates_kmh[1].unwrap(),
        d.speed_at_gates_kmh[2].unwrap(),
        d.speed_at_exit_kmh.unwrap()
    );
    assert!(text.contains(&speeds), "{text}");
    let json = serde_json::to_value(&coast).unwrap();
    assert_eq!(json["speed_program"], "coast");
    assert_eq!(
        json["failing"]["speed_at_exit_kmh"],
        serde_json::json!(coast.failing.as_ref().unwrap().speed_at_exit_kmh)
    );
    let dir = tempfile::tempdir().unwrap();
    let chart = dir.path().join("path.svg");
    rollsweep::plot::render::render(&coast, &chart, (1400, 900)).unwrap();
    let svg = std::fs::read_to_string(&chart).unwrap();
    assert!(svg.contains("coasting from gate 1") && svg.contains("km/h at the exit"), "the chart says so");

    let constant =
        rollsweep::request::lane_change(&LaneChangeRequest { speed: LaneSpeed::Constant, ..request })
            .unwrap();
    assert_eq!(constant.speed_program, "constant");
    assert!(constant.title().contains("paper_sedan at constant speed"));
    let d = constant.passing.unwrap();
    assert_eq!(d.speed_at_gates_kmh, [Some(d.speed_kmh); 3]);
    assert_eq!(d.speed_at_exit_kmh, Some(d.speed_kmh));
}
