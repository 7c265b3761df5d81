//! Guards the physics: reference vectors of an independent implementation, invariants
//! (rest stays at rest, mirror symmetry, steady cornering against closed forms), the
//! integrator's order on the vehicle, rollover detection, and the paper's trends.

mod common;

use approx::assert_relative_eq;
use proptest::prelude::*;
use rollsweep::analysis::calibrate::calibrate;
use rollsweep::integrate::Method;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::vehicle::Kinematics;
use rollsweep::scenario::{CASE1_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG};
use rollsweep::sim::{simulate, RunInput, RunOutput, RunSummary, SimConfig};

const ACCURATE: Method = Method::Dopri5 { rtol: 1e-11, h_max_s: 0.05 };

fn run_with(manoeuvre: Manoeuvre, speed_kmh: f64, vehicle: VehicleParams, config: SimConfig) -> RunOutput {
    simulate(&RunInput { vehicle, manoeuvre, speed_kmh, config }).expect("run succeeds")
}

fn run(manoeuvre: Manoeuvre, speed_kmh: f64, h_m: f64, method: Method) -> RunSummary {
    let vehicle = VehicleParams { height_m: h_m, ..Default::default() };
    run_with(manoeuvre, speed_kmh, vehicle, SimConfig { method, ..Default::default() }).summary
}

fn deg(x: f64) -> f64 {
    x.to_radians()
}

#[test]
fn reference_vectors_of_an_independent_implementation() {
    // docs/model.md, "Reference values from an independent implementation": adaptive RK8 at 1e-9…1e-12, peaks refined.
    let s = run(Manoeuvre::Case1 { amplitude_rad: deg(5.04984) }, 60.0, 0.55, ACCURATE);
    assert_relative_eq!(s.peak_roll_deg, 4.839_999_8, max_relative = 1e-7);
    assert_relative_eq!(s.peak_ri, 0.525_569_7, max_relative = 1e-6);
    assert!(!s.rollover);
    // The reference used the unrounded case-3 amplitude (6.6624 in its table).
    let s = run(Manoeuvre::Case3 { amplitude_rad: deg(CASE3_AMPLITUDE_DEG) }, 85.0, 0.55, ACCURATE);
    assert_relative_eq!(s.peak_roll_deg, 6.012_509, max_relative = 1e-6);
    assert_relative_eq!(s.peak_ri, 0.709_457, max_relative = 1e-6);
    assert!(!s.rollover);
    let s = run(Manoeuvre::Case2 { amplitude_rad: deg(8.0) }, 85.0, 0.90, ACCURATE);
    assert!(s.rollover);
    assert_relative_eq!(s.rollover_time_s.unwrap(), 2.068_587, epsilon = 1e-5);
    assert_relative_eq!(s.peak_roll_deg, 8.624_913, max_relative = 1e-6);
    assert_eq!(s.peak_ri, 1.0);
}

#[test]
fn straight_running_stays_straight() {
    let cfg = SimConfig { trace_rate_hz: Some(50.0), ..Default::default() };
    let out = run_with(Manoeuvre::Case1 { amplitude_rad: 0.0 }, 80.0, VehicleParams::default(), cfg);
    let trace = out.trace.unwrap();
    let v = 80.0 / 3.6;
    for (name, ..) in rollsweep::sim::trace::TRACE_COLUMNS {
        let col = trace.column(name).unwrap();
        for (i, &x) in col.iter().enumerate() {
            let t = trace.column("t_s").unwrap()[i];
            let expect = match name {
                "t_s" => t,
                "x_m" => v * t,
                n if n.starts_with("fz_") => x, // static loads, checked below
                _ => 0.0,
            };
            assert!((x - expect).abs() <= 1e-9 * expect.abs().max(1.0), "{name} at t = {t}: {x}");
        }
    }
    assert_eq!(out.summary.peak_roll_deg, 0.0);
    assert_eq!(out.summary.peak_ri, 0.0);
    assert_eq!(
        trace.column("fz_fl_n").unwrap().iter().fold(0.0_f64, |m, x| m.max(*x)),
        out.summary.min_fz_n[0]
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]
    /// The model is mirror-symmetric. Tested at a fixed step, where mirrored runs take the
    /// same steps and agree to rounding; adaptive steps may differ between the two runs
    /// (rounding in the left/right sums touches the error estimate), within tolerance.
    #[test]
    fn mirror_symmetry(amp in 0.5f64..9.0, speed in 40.0f64..110.0, h in 0.4f64..1.0, case in 0usize..3) {
        let make = |a: f64| match case {
            0 => Manoeuvre::Case1 { amplitude_rad: deg(a) },
            1 => Manoeuvre::Case2 { amplitude_rad: deg(a) },
            _ => Manoeuvre::Case3 { amplitude_rad: deg(a) },
        };
        let vehicle = VehicleParams { height_m: h, ..Default::default() };
        // Fixed step: agreement to rounding, relative to each signal. Adaptive: to the
        // integration tolerance, relative to each signal or absolute in its unit (deg, g,
        // RI) for small signals, since the wheel states' tolerance is near-absolute.
        for (method, tol, floor) in [(Method::Rk4 { dt_s: 0.005 }, 1e-9, 1e-3), (rollsweep::sim::DEFAULT_METHOD, 1e-5, 1.0)] {
            let cfg = SimConfig { trace_rate_hz: Some(20.0), method, ..Default::default() };
            let left = run_with(make(amp), speed, vehicle.clone(), cfg);
            let right = run_with(make(-amp), speed, vehicle.clone(), cfg);
            let (tl, tr) = (left.trace.unwrap(), right.trace.unwrap());
            prop_assert_eq!(tl.len(), tr.len());
            for name in ["roll_deg", "ri", "ltr_front", "yaw_rate_deg_s", "ay_g", "y_m"] {
                let scale = tl.column(name).unwrap().iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(floor);
                for (a, b) in tl.column(name).unwrap().iter().zip(tr.column(name).unwrap()) {
                    prop_assert!((a + b).abs() <= tol * scale, "{:?} {} {} {}", method, name, a, b);
                }
            }
            prop_assert!((left.summary.peak_roll_deg - right.summary.peak_roll_deg).abs() <= tol * left.summary.peak_roll_deg);
            prop_assert_eq!(left.summary.rollover, right.summary.rollover);
        }
    }
}

/// A slow ramp to 1° at 60 km/h, read at 20 s (the steady-cornering vector of docs/model.md's reference values).
fn steady_turn(vehicle: VehicleParams) -> (f64, f64, f64) {
    let cfg = SimConfig { t_end_s: 20.0, trace_rate_hz: Some(10.0), method: ACCURATE, ..Default::default() };
    let m = Manoeuvre::Ramp { start_s: 1.0, duration_s: 5.0, amplitude_rad: deg(1.0) };
    let trace = run_with(m, 60.0, vehicle.clone(), cfg).trace.unwrap();
    let last = |c: &str| *trace.column(c).unwrap().last().unwrap();
    (
        last("yaw_rate_deg_s").to_radians(),
        last("roll_deg").to_radians(),
        last("ay_g") * vehicle.gravity_m_per_s2,
    )
}

#[test]
fn steady_cornering_matches_the_reference_values() {
    let (r, roll, ay) = steady_turn(VehicleParams::default());
    assert_relative_eq!(r, 0.100_247, max_relative = 1e-5);
    assert_relative_eq!(roll.to_degrees(), 1.081_31, max_relative = 1e-5);
    assert_relative_eq!(ay, 1.670_78, max_relative = 1e-5);
}

#[test]
fn steady_yaw_rate_matches_the_linear_bicycle_model() {
    let p = VehicleParams::default();
    let (r, _, _) = steady_turn(p.clone());
    let bicycle = common::Bicycle::of(&p);
    let l = p.wheelbase_m();
    let v = 60.0 / 3.6;
    // δ = (L/v² + K) a_y with a_y = v r.
    let r_bicycle = v * deg(1.0) / (l + v * v * bicycle.understeer_rad_per_ms2());
    assert_relative_eq!(r, r_bicycle, max_relative = 5e-3);
    // Without the aligning moments the bicycle model is measurably off: the trail matters.
    let [c_f, c_r] = bicycle.c_n_per_rad;
    let k_no_trail = (p.cg_to_rear_axle_m / c_f - p.cg_to_front_axle_m / c_r) / l;
    let r_no_trail = v * deg(1.0) / (l + p.total_mass_kg() * v * v * k_no_trail);
    assert!((r - r_no_trail).abs() / r > 5e-3, "r {r} vs no-trail {r_no_trail}");
}

#[test]
fn steady_roll_matches_springs_in_series_with_tyres() {
    let p = VehicleParams::default();
    let (_, roll, ay) = steady_turn(p.clone());
    let k_eff = common::series_roll_stiffness_nm_per_rad(&p);
    let ms_h = p.sprung_mass_kg * p.height_m;
    let expected = ms_h * ay / (k_eff - ms_h * p.gravity_m_per_s2);
    assert_relative_eq!(roll, expected, max_relative = 5e-3);
}

#[test]
fn rk4_is_fourth_order_on_the_vehicle() {
    // Roll at t = 4 s, on step-aligned trace samples (no interpolation involved).
    let roll_at_4s = |dt: f64| {
        let cfg = SimConfig {
            t_end_s: 4.0,
            method: Method::Rk4 { dt_s: dt },
            trace_rate_hz: Some(10.0),
            ..Default::default()
        };
        let trace =
            run_with(Manoeuvre::Case3 { amplitude_rad: deg(6.0) }, 70.0, VehicleParams::default(), cfg)
                .trace
                .unwrap();
        *trace.column("roll_deg").unwrap().last().unwrap()
    };
    let exact = roll_at_4s(0.02 / 64.0);
    let e1 = (roll_at_4s(0.02) - exact).abs();
    let e2 = (roll_at_4s(0.01) - exact).abs();
    let ratio = e1 / e2;
    assert!((12.0..20.0).contains(&ratio), "error ratio {ratio} (e1 {e1}, e2 {e2})");
}

#[test]
fn rollover_stops_the_run_and_records_its_time() {
    for kinematics in [Kinematics::Paper, Kinematics::Body] {
        let vehicle = VehicleParams { height_m: 0.9, ..Default::default() };
        let cfg = SimConfig { kinematics, ..Default::default() };
        let s = run_with(Manoeuvre::Case2 { amplitude_rad: deg(8.0) }, 85.0, vehicle, cfg).summary;
        assert!(s.rollover, "{kinematics:?}");
        let t = s.rollover_time_s.unwrap();
        assert_eq!(s.t_final_s, t, "the run stops at rollover");
        assert!(s.wheel_lift_time_s.unwrap() < t);
        assert_eq!(s.peak_ri, 1.0);
        assert_eq!(s.min_fz_n[0], 0.0);
        assert_eq!(s.min_fz_n[2], 0.0);
        assert!((2.0..2.5).contains(&t), "{t}");
    }
    // Asked to continue, the run goes on until the body is on its side, where the model
    // ends and the run fails with that reason rather than report meaningless peaks.
    let input = RunInput {
        vehicle: VehicleParams { height_m: 0.9, ..Default::default() },
        manoeuvre: Manoeuvre::Case2 { amplitude_rad: deg(8.0) },
        speed_kmh: 85.0,
        config: SimConfig { stop_at_rollover: false, ..Default::default() },
    };
    match simulate(&input) {
        Err(rollsweep::sim::SimError::Integrate(rollsweep::integrate::IntegrateError::OutOfDomain {
            t_s,
            reason,
        })) => {
            assert!(t_s > 2.1 && t_s < 12.0, "{t_s}");
            assert!(reason.contains("rolled past 90 deg"), "{reason}");
        }
        other => panic!("expected the run to leave the model's domain, got {other:?}"),
    }
}

#[test]
fn paper_trends_with_speed_and_height() {
    let method = Method::Rk4 { dt_s: 0.005 };
    let peak = |a: f64, v: f64, h: f64| run(Manoeuvre::Case1 { amplitude_rad: deg(a) }, v, h, method);
    let cal = calibrate(|a| Ok::<_, ()>(peak(a, 60.0, 0.55).peak_roll_deg), 4.84, 1.0, 15.0, 1e-7).unwrap();
    assert_relative_eq!(cal.metric_value, 4.84, max_relative = 1e-6);
    assert_relative_eq!(cal.value, CASE1_AMPLITUDE_DEG, max_relative = 1e-5);
    let by_speed: Vec<RunSummary> = (0..6).map(|i| peak(cal.value, 60.0 + 5.0 * i as f64, 0.55)).collect();
    let by_height: Vec<RunSummary> = (0..6).map(|i| peak(cal.value, 60.0, 0.55 + 0.02 * i as f64)).collect();
    for series in [&by_speed, &by_height] {
        for w in series.windows(2) {
            assert!(
                w[1].peak_roll_deg > w[0].peak_roll_deg,
                "{} -> {}",
                w[0].peak_roll_deg,
                w[1].peak_roll_deg
            );
            assert!(w[1].peak_ri > w[0].peak_ri);
        }
    }
    // The paper's height trend (4.84° → 5.82° over 0.55 → 0.65 m) is matched closely...
    assert!((by_height[5].peak_roll_deg - 5.82).abs() < 0.15, "{}", by_height[5].peak_roll_deg);
    // ...while its speed trend (→ 7.47° at 85 km/h) is not: the tyres saturate near 0.9 g.
    assert!(by_speed[5].peak_roll_deg < 6.0);
    assert!(by_speed[5].peak_ay_g < 0.95);
}

#[test]
fn the_tyre_is_the_formula_docs_model_states_with_its_coefficients_and_check_values() {
    let p = VehicleParams::default();
    assert_eq!(
        (p.tyre.a, p.tyre.c),
        (common::DOC_A, common::DOC_C),
        "the default tyre is the documented set"
    );
    // The page's check values at 4 kN.
    assert_relative_eq!(common::DOC_A[0] * 16.0 + common::DOC_A[1] * 4.0, 3690.4, max_relative = 1e-12);
    assert!((p.tyre.cornering_stiffness_n_per_deg(4.0) - 1027.3).abs() < 0.05);
    let mut worst = 0.0f64;
    for scale in [1.0, 0.8] {
        let tyre = rollsweep::model::tyre::MagicFormula { friction_scale: scale, ..p.tyre };
        for i in 1..=40 {
            let fz = 0.2 * i as f64;
            for j in -60..=60 {
                let alpha = 0.5 * j as f64;
                for gamma in [0.0, 2.0, -3.0] {
                    let (fy, mz) = tyre.lateral_and_aligning(fz, alpha, gamma);
                    let (fy0, mz0) = common::magic_formula_from_the_docs(
                        &common::DOC_A,
                        &common::DOC_C,
                        scale,
                        fz,
                        alpha,
                        gamma,
                    );
                    for (got, want) in [(fy, fy0), (mz, mz0)] {
                        worst = worst.max((got - want).abs() / want.abs().max(1.0));
                    }
                }
            }
        }
        // M_z opposes the slip.
        assert!(tyre.lateral_and_aligning(4.0, 3.0, 0.0).1 < 0.0);
    }
    assert!(worst < 1e-12, "the library's tyre differs from the documented formula by {worst:e}");
}
