//! Guards the standard manoeuvres beyond the paper (docs/model.md, "Standard manoeuvres beyond the paper"):
//! δ_0.3g against the steady state, the roll-rate-feedback reversal as a located event,
//! mirror symmetry of every new input, the inputs as sweep axes and threshold searches,
//! and the NHTSA-style rollover report.

mod common;

use rollsweep::analysis::rollover_test;
use rollsweep::integrate::{integrate, Method, Observer, OdeSystem, Step};
use rollsweep::model::library;
use rollsweep::model::manoeuvre::{Manoeuvre, Reversal};
use rollsweep::model::params::VehicleParams;
use rollsweep::model::vehicle::{ix, Aux, Kinematics, State, Vehicle, N_STATES};
use rollsweep::scenario::nhtsa::{delta_03g, delta_03g_at, steady_delta_03g_deg};
use rollsweep::scenario::vehicles::NamedVehicle;
use rollsweep::sim::{simulate, RunInput, RunSystem, SimConfig, DEFAULT_METHOD};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

/// Steady lateral acceleration (g) at road-wheel angle `delta_deg`: a slow ramp, held,
/// read at 30 s as v_x·r (v̇_y is zero in a steady turn).
fn steady_ay_g(p: &VehicleParams, speed_kmh: f64, delta_deg: f64) -> f64 {
    let m = Manoeuvre::Ramp { start_s: 1.0, duration_s: 5.0, amplitude_rad: delta_deg.to_radians() };
    let config = SimConfig {
        t_end_s: 30.0,
        method: Method::Dopri5 { rtol: 1e-9, h_max_s: 0.05 },
        ..Default::default()
    };
    let out = simulate(&RunInput { vehicle: p.clone(), manoeuvre: m, speed_kmh, config }).unwrap();
    speed_kmh / 3.6 * out.final_state[ix::R] / p.gravity_m_per_s2
}

/// The handwheel angle (deg) of a steady 0.3 g turn, by the secant method on the steady
/// lateral acceleration.
fn steady_delta03g_deg(p: &VehicleParams, speed_kmh: f64) -> f64 {
    let (mut x0, mut x1) = (1.0, 1.5);
    let (mut f0, mut f1) = (steady_ay_g(p, speed_kmh, x0) - 0.3, steady_ay_g(p, speed_kmh, x1) - 0.3);
    for _ in 0..20 {
        let x2 = x1 - f1 * (x1 - x0) / (f1 - f0);
        (x0, f0) = (x1, f1);
        x1 = x2;
        f1 = steady_ay_g(p, speed_kmh, x1) - 0.3;
        if f1.abs() < 1e-9 {
            break;
        }
    }
    assert!(f1.abs() < 1e-7, "secant did not converge: {f1}");
    x1 * p.steering_ratio
}

/// The linear two-degree-of-freedom bicycle model of the same car: the handwheel angle
/// (deg) at which a_y first reaches 0.3 g on a ramp of `rate_deg_s` from t = 0 (`None`:
/// steady).
fn bicycle_delta03g_deg(p: &VehicleParams, speed_kmh: f64, rate_deg_s: Option<f64>) -> f64 {
    let bicycle = common::Bicycle::of(p);
    let v = speed_kmh / 3.6;
    let g = p.gravity_m_per_s2;
    let level = 0.3 * g;
    let Some(rate) = rate_deg_s else {
        return bicycle.steady_steer_rad(level, v).to_degrees() * p.steering_ratio;
    };
    let k = (rate / p.steering_ratio).to_radians();
    // ẋ = f(t, x) for x = (v_y, r); a_y = v̇_y + v r.
    let f = |t: f64, x: [f64; 2]| bicycle.derivatives(v, k * t, x);
    let ay = |t: f64, x: [f64; 2]| f(t, x)[0] + v * x[1];
    let (mut t, mut x, dt) = (0.0, [0.0, 0.0], 1e-3);
    loop {
        let add = |x: [f64; 2], d: [f64; 2], h: f64| [x[0] + h * d[0], x[1] + h * d[1]];
        let k1 = f(t, x);
        let k2 = f(t + dt / 2.0, add(x, k1, dt / 2.0));
        let k3 = f(t + dt / 2.0, add(x, k2, dt / 2.0));
        let k4 = f(t + dt, add(x, k3, dt));
        let next = [
            x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        let (y0, y1) = (ay(t, x) - level, ay(t + dt, next) - level);
        if y1 >= 0.0 {
            return rate * (t + dt * (-y0 / (y1 - y0)));
        }
        (t, x) = (t + dt, next);
    }
}

#[test]
fn the_lag_of_the_delta03g_reading_is_the_bicycle_models_and_a_little_more() {
    // The linear bicycle model of this car lags as much: its 13.5°/s reading is 15.6 % above
    // its steady value and a ten times slower ramp's 1.56 %, so no reading of this car off a
    // ten times slower ramp can be within 1 % of the steady state. The full model adds the
    // roll and load-transfer dynamics on top (17.5 % and 1.8 %).
    let p = VehicleParams::default();
    let steady = bicycle_delta03g_deg(&p, 80.0, None);
    let fast = bicycle_delta03g_deg(&p, 80.0, Some(13.5)) / steady - 1.0;
    let slow = bicycle_delta03g_deg(&p, 80.0, Some(1.35)) / steady - 1.0;
    assert!((0.15..0.16).contains(&fast) && (0.015..0.016).contains(&slow), "bicycle lag {fast} {slow}");
    let full_steady = steady_delta03g_deg(&p, 80.0);
    assert!((full_steady / steady - 1.0).abs() < 5e-3, "steady: model {full_steady} vs bicycle {steady}");
    let full_fast = delta_03g(&p).unwrap().handwheel_deg / full_steady - 1.0;
    assert!(full_fast > fast && full_fast < fast + 0.03, "model lag {full_fast} vs bicycle {fast}");
}

#[test]
fn delta03g_on_a_slow_ramp_matches_the_steady_state_and_the_test_rate_reads_the_lag() {
    let p = VehicleParams::default();
    let steady = steady_delta03g_deg(&p, 80.0);
    // The steady-turn solver and holding the steer until the turn settles agree.
    let solved = steady_delta_03g_deg(&p, 80.0).unwrap();
    assert!((solved / steady - 1.0).abs() < 1e-6, "solver {solved} vs held steer {steady}");
    let slow = delta_03g_at(&p, 80.0, 1.35).unwrap().handwheel_deg;
    let test = delta_03g(&p).unwrap().handwheel_deg;
    let slow_err = slow / steady - 1.0;
    let lag = test / steady - 1.0;
    // This car lags about 0.23 s behind its steady state at 80 km/h: the test's reading
    // is 17.5 % above the steady value (15 % of the reading), a ten times slower ramp's
    // 1.8 % — a tenth, as a lag linear in the rate makes it.
    assert!((0.10..0.20).contains(&lag), "13.5 deg/s: {test} vs steady {steady} ({lag:+.4})");
    assert!(
        slow_err > 0.0 && slow_err < 0.025,
        "ten times slower: {slow} vs steady {steady} ({slow_err:+.4})"
    );
    assert!((slow_err / lag - 0.1).abs() < 0.015, "lag not linear in the rate: {slow_err} vs {lag}");
    // Removing the linear lag (Richardson extrapolation to rate 0) gives the steady state.
    let extrapolated = (10.0 * slow - test) / 9.0;
    assert!((extrapolated / steady - 1.0).abs() < 2e-3, "extrapolated {extrapolated} vs steady {steady}");
    // The reading is the handwheel angle where a_y first reaches 0.3 g.
    let d = delta_03g(&p).unwrap();
    assert!((d.handwheel_deg - 13.5 * (d.time_s - 1.0)).abs() < 1e-9);
}

#[test]
fn for_every_library_car_a_ramp_ten_times_slower_reads_a_tenth_of_the_lag() {
    // Where the car's lag at 13.5°/s is under 10 % (the Escort: 9.1 %), the slow ramp's
    // reading is within 1 % of the steady state; where it is more (the paper's sedan and
    // the Vanagon: 17.5 and 17.6 %), a tenth of it is more than 1 % and so is the reading's error.
    let mut within_1pct = 0;
    for name in library::NAMES {
        let p = library::named(name).unwrap();
        let steady = steady_delta_03g_deg(&p, 80.0).unwrap();
        let lag = delta_03g(&p).unwrap().handwheel_deg / steady - 1.0;
        let slow = delta_03g_at(&p, 80.0, 1.35).unwrap().handwheel_deg / steady - 1.0;
        assert!((0.05..0.25).contains(&lag), "{name}: lag {lag}");
        assert!((slow / lag - 0.1).abs() < 0.015, "{name}: slow ramp {slow:+.4} vs lag {lag:+.4}");
        assert_eq!(slow < 0.01, lag < 0.095, "{name}: slow ramp {slow:+.4} vs lag {lag:+.4}");
        within_1pct += usize::from(slow < 0.01);
    }
    assert!(within_1pct >= 1);
}

/// Records the roll rate and its rate of change at the located reversal.
#[derive(Default)]
struct AtReversal {
    found: Option<(f64, f64, f64)>,
    /// The smallest sign(A)·φ̇ seen between arming and the reversal, at step ends.
    min_before: f64,
}

impl<'a> Observer<N_STATES, RunSystem<'a>> for AtReversal {
    fn start(&mut self, _: &RunSystem<'a>, _: f64, _: &State, _: &State, _: &Aux) {
        self.min_before = f64::INFINITY;
    }

    fn step(&mut self, sys: &RunSystem<'a>, s: &Step<'_, N_STATES, Aux>) {
        match sys.progress.reversal_s {
            Some(t) if self.found.is_none() => {
                let mut y = [0.0; N_STATES];
                s.dense.state(t, &mut y);
                let mut dy = [0.0; N_STATES];
                sys.rhs(t, &y, &mut dy);
                self.found = Some((t, y[ix::PHI_DOT], dy[ix::PHI_DOT]));
            }
            // Armed when the first steer is complete, at 1 + 130/720 s.
            None if s.t1 > 1.0 + 130.0 / 720.0 + 1e-9 => {
                self.min_before = self.min_before.min(s.y1[ix::PHI_DOT]);
            }
            _ => {}
        }
    }
}

#[test]
fn the_roll_rate_reversal_happens_where_the_roll_rate_crosses_the_trigger() {
    let p = VehicleParams::default();
    let trigger = 1.5_f64.to_radians();
    let a = (130.0_f64 / 16.0).to_radians();
    let rate = (720.0_f64 / 16.0).to_radians();
    let m = Manoeuvre::Fishhook {
        start_s: 1.0,
        rate_rad_s: rate,
        amplitude_rad: a,
        reversal: Reversal::RollRate { trigger_rad_s: trigger },
        hold_s: 3.0,
    };
    let v = Vehicle::new(&p, 60.0 / 3.6, Kinematics::Body);
    let mut sys = RunSystem::new(&v, &m, true);
    let mut obs = AtReversal::default();
    integrate(&mut sys, DEFAULT_METHOD, 0.0, v.initial_state(), 8.0, &mut obs).unwrap();
    let (t, phi_dot, phi_ddot) = obs.found.expect("the fishhook reversed");
    // Armed when the first steer is complete; the roll rate is still above the trigger then.
    assert!(t > 1.0 + a / rate, "reversed at {t}");
    // No earlier crossing was missed (the step that ends at the event ends at the trigger).
    assert!(obs.min_before >= trigger - 1e-6, "roll rate fell to {} before the event", obs.min_before);
    // Located: φ̇(t) = trigger to within what 1e-4 s of timing error would make.
    assert!(phi_ddot < 0.0, "the roll rate is falling at the reversal");
    assert!(
        (phi_dot - trigger).abs() <= phi_ddot.abs() * 1e-4,
        "phi_dot {phi_dot} vs trigger {trigger} (phi_ddot {phi_ddot}) at {t}"
    );
    // The summary reports the same time, and the steer reverses there.
    let out = simulate(&RunInput { vehicle: p, manoeuvre: m, speed_kmh: 60.0, config: SimConfig::default() })
        .unwrap();
    let reported = out.summary.reversal_time_s.unwrap();
    assert!((reported - t).abs() < 1e-9, "{reported} vs {t}");
}

#[test]
fn every_new_manoeuvre_is_mirror_symmetric() {
    let p = VehicleParams { height_m: 0.7, ..Default::default() };
    let a = 6.0_f64.to_radians();
    let rate = (720.0_f64 / 16.0).to_radians();
    let kinds = [
        Manoeuvre::SlowlyIncreasing {
            start_s: 1.0,
            rate_rad_s: (13.5_f64 / 16.0).to_radians(),
            amplitude_rad: a,
        },
        Manoeuvre::StepSteer { start_s: 1.0, rate_rad_s: (500.0_f64 / 16.0).to_radians(), amplitude_rad: a },
        Manoeuvre::SineWithDwell { start_s: 1.0, frequency_hz: 0.7, dwell_s: 0.5, amplitude_rad: a },
        Manoeuvre::DoubleLaneChange { start_s: 1.0, frequency_hz: 0.5, pause_s: 1.0, amplitude_rad: a },
        Manoeuvre::Fishhook {
            start_s: 1.0,
            rate_rad_s: rate,
            amplitude_rad: a,
            reversal: Reversal::Dwell { dwell_s: 0.25 },
            hold_s: 3.0,
        },
        Manoeuvre::Fishhook {
            start_s: 1.0,
            rate_rad_s: rate,
            amplitude_rad: a,
            reversal: Reversal::RollRate { trigger_rad_s: 1.5_f64.to_radians() },
            hold_s: 3.0,
        },
    ];
    for m in kinds {
        // A fixed step: mirrored runs take the same steps and agree to rounding.
        let config = SimConfig {
            t_end_s: 10.0,
            method: Method::Rk4 { dt_s: 0.002 },
            trace_rate_hz: Some(20.0),
            ..Default::default()
        };
        let left = simulate(&RunInput { vehicle: p.clone(), manoeuvre: m.clone(), speed_kmh: 70.0, config })
            .unwrap();
        let right =
            simulate(&RunInput { vehicle: p.clone(), manoeuvre: m.mirrored(), speed_kmh: 70.0, config })
                .unwrap();
        let (l, r) = (&left.summary, &right.summary);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
        assert!(
            close(l.peak_roll_deg, r.peak_roll_deg),
            "{}: {} vs {}",
            m.kind(),
            l.peak_roll_deg,
            r.peak_roll_deg
        );
        assert!(close(l.peak_ri, r.peak_ri), "{}", m.kind());
        assert_eq!(l.rollover, r.rollover, "{}", m.kind());
        match (l.reversal_time_s, r.reversal_time_s) {
            (Some(a), Some(b)) => assert!(close(a, b), "{}: reversal {a} vs {b}", m.kind()),
            (a, b) => assert_eq!(a, b, "{}", m.kind()),
        }
        let (tl, tr) = (left.trace.unwrap(), right.trace.unwrap());
        for name in ["roll_deg", "ri", "ay_g", "delta_deg"] {
            let scale = tl.column(name).unwrap().iter().fold(1e-3_f64, |m, x| m.max(x.abs()));
            for (a, b) in tl.column(name).unwrap().iter().zip(tr.column(name).unwrap()) {
                assert!((a + b).abs() <= 1e-9 * scale, "{} {name}: {a} vs {b}", m.kind());
            }
        }
    }
}

fn named(name: &str) -> NamedVehicle {
    NamedVehicle { name: name.to_string(), params: library::named(name).unwrap() }
}

#[test]
fn the_rollover_report_flags_a_van_that_tips_and_not_the_sedan() {
    let van = rollover_test::run(&named("vw_vanagon"), rollover_test::Options::default()).unwrap();
    assert!(van.tip_up, "{}", rollover_test::table(&van));
    assert_eq!(van.runs.len(), 10);
    assert!(van.runs.iter().any(|r| r.reversal == "roll_rate" && r.two_wheel_lift));
    for r in van.runs.iter().filter(|r| r.two_wheel_lift) {
        let t = r.two_wheel_lift_time_s.unwrap();
        assert!(r.wheel_lift_time_s.unwrap() <= t && t > 1.0, "{r:?}");
    }
    let sedan = rollover_test::run(&named("paper_sedan"), rollover_test::Options::default()).unwrap();
    assert!(!sedan.tip_up, "{}", rollover_test::table(&sedan));
    assert!(sedan.runs.iter().all(|r| r.error.is_none() && r.reversal_time_s.is_some() && r.peak_ri < 1.0));
    assert!((sedan.ssf - 1.612).abs() < 5e-4, "SSF {}", sedan.ssf);
    // The speeds are the test's, in km/h exactly.
    let speeds: Vec<f64> = sedan.runs[..5].iter().map(|r| r.speed_kmh).collect();
    assert!((speeds[3] - 76.44384).abs() < 1e-9, "{speeds:?}");
    // Fixed dwell reverses 0.25 s after the first steer; roll-rate feedback later here.
    let amplitude = sedan.handwheel_amplitude_deg;
    let fixed = sedan.runs[0].reversal_time_s.unwrap();
    assert!((fixed - (1.0 + amplitude / 720.0 + 0.25)).abs() < 1e-12);
}

#[test]
fn the_rollover_test_command_prints_a_table_and_json() {
    let out = bin().args(["rollover-test", "--vehicle", "vw_vanagon"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("SSF 1.034"), "{text}");
    assert!(text.contains("result: TIP-UP"), "{text}");
    let out = bin().args(["rollover-test", "--vehicle", "paper_sedan", "--json"]).output().unwrap();
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["tip_up"], false);
    assert_eq!(json["runs"].as_array().unwrap().len(), 10);
    let out = bin().args(["rollover-test", "--vehicle", "trabant"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("`trabant` is neither a library vehicle"));
}

#[test]
fn delta03g_command_matches_the_library_and_the_vehicles_listing() {
    let out = bin().args(["delta03g", "--vehicle", "bmw_320i", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = delta_03g(&library::named("bmw_320i").unwrap()).unwrap();
    assert_eq!(json[0]["delta_03g_deg"].as_f64().unwrap(), d.handwheel_deg);
    let steady = steady_delta_03g_deg(&library::named("bmw_320i").unwrap(), 80.0).unwrap();
    assert_eq!(json[0]["steady_deg"].as_f64().unwrap(), steady);
    assert!((json[0]["lag_pct"].as_f64().unwrap() - 100.0 * (d.handwheel_deg / steady - 1.0)).abs() < 1e-9);
    let out = bin().args(["vehicles", "--json"]).output().unwrap();
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let bmw = json.as_array().unwrap().iter().find(|v| v["name"] == "bmw_320i").unwrap();
    assert_eq!(bmw["delta_03g_deg"].as_f64().unwrap(), d.handwheel_deg);
    let out = bin().args(["delta03g", "--vehicle", "bmw_320i", "--speed-kmh", "-5"]).output().unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("speed_kmh"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn new_manoeuvres_sweep_as_a_categorical_axis_and_in_threshold_searches() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("kinds.toml");
    std::fs::write(
        &spec,
        r#"
name = "kinds"
speed_kmh = 80.0
vehicle = "vw_vanagon"

[manoeuvre]
kind = "step_steer"

[[axis]]
param = "manoeuvre"
values = ["slowly_increasing_steer", "step_steer", "sine_with_dwell", "double_lane_change", "fishhook"]

[[axis]]
param = "amplitude_x_delta03g"
values = [2.0, 6.5]
"#,
    )
    .unwrap();
    let out =
        bin().arg("sweep").arg(&spec).arg("--out").arg(dir.path().join("r")).arg("--quiet").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("10 runs"), "{text}");

    let out = bin()
        .args(["threshold", "--vehicle", "vw_vanagon", "--manoeuvre", "fishhook", "--reversal", "roll-rate"])
        .args(["--axis", "amplitude_x_delta03g", "--range", "0.5", "6.5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json["status"], "found", "{json}");
    let at = json["value"].as_f64().unwrap_or_else(|| panic!("{json}"));
    assert!(at > 0.5 && at < 6.5, "{json}");
}
