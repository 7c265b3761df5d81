//! Guards `rollsweep handling`: the steady turns of the full model against the linear
//! bicycle model and the roll stiffness in the linear range; the steady limit and what
//! ends it (sliding, spinning, tipping, with or without a wheel in the air) against very
//! slow ramps of the dynamic model and the static threshold; the command's table, JSON
//! and errors.

mod common;

use approx::assert_relative_eq;
use rollsweep::analysis::handling::{handling, Handling, Limit};
use rollsweep::model::library;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::steady::static_measures;
use rollsweep::scenario::vehicles::NamedVehicle;
use rollsweep::sim::{simulate, RunInput, RunSummary, SimConfig};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn of(name: &str, params: VehicleParams, speed_kmh: f64) -> Handling {
    handling(&NamedVehicle { name: name.to_string(), params }, speed_kmh).unwrap()
}

fn library_car(name: &str) -> VehicleParams {
    library::named(name).unwrap()
}

#[test]
fn linear_range_gradients_match_the_bicycle_model() {
    for name in library::NAMES {
        let p = library_car(name);
        let h = of(name, p.clone(), 80.0);
        let b = common::Bicycle::of(&p);
        let g = p.gravity_m_per_s2;
        let k_deg_per_g = (b.understeer_rad_per_ms2() * g).to_degrees();
        // A property file's aligning stiffness changes by about 5 % per milliradian of slip
        // near zero (its trail and residual torque are shifted), and the car's gradient,
        // a small difference of the two axles' terms, magnifies that: the bicycle's one
        // operating point holds it to 1 %.
        let files = p.tyre_front.is_some();
        let tolerance = if files { 1e-2 } else { 1e-3 };
        assert_relative_eq!(h.understeer_gradient_deg_per_g, k_deg_per_g, max_relative = tolerance);
        // β = v_y/v_x with the rear slip α_r = F_r/C_r = m a_y a'/(L' C_r) at the real axle.
        let ([_, c_r], [_, b_axle], [a_f, b_r]) = (b.c_n_per_rad, b.axle_m, b.force_arm_m);
        let v = 80.0 / 3.6;
        let beta = b_axle / (v * v) - b.mass_kg * a_f / ((a_f + b_r) * c_r);
        assert_relative_eq!(h.sideslip_gradient_deg_per_g, (beta * g).to_degrees(), max_relative = tolerance);
        assert!(h.understeer_gradient_deg_per_g > 0.0 && h.characteristic_speed_kmh.is_some(), "{name}");
        assert!(h.critical_speed_kmh.is_none());
    }
}

#[test]
fn at_the_characteristic_speed_the_car_needs_twice_the_neutral_steer_angle() {
    let p = VehicleParams::default();
    let v_ch = of("sedan", p.clone(), 80.0).characteristic_speed_kmh.unwrap();
    let at = of("sedan", p, v_ch);
    let linear = at.points.iter().find(|q| (q.ay_g - 0.05).abs() < 1e-9).unwrap();
    assert_relative_eq!(linear.road_wheel_deg / linear.ackermann_deg, 2.0, max_relative = 0.01);
    // And the gradient is a property of the car, not of the speed.
    assert_relative_eq!(at.understeer_gradient_deg_per_g, 0.712, max_relative = 0.01);
}

#[test]
fn roll_gradient_is_the_springs_in_series_with_the_tyres() {
    let p = VehicleParams::default();
    let h = of("sedan", p.clone(), 80.0);
    let k_eff = common::series_roll_stiffness_nm_per_rad(&p);
    let ms_h = p.sprung_mass_kg * p.height_m;
    let g = p.gravity_m_per_s2;
    let expected = (ms_h * g / (k_eff - ms_h * g)).to_degrees();
    assert_relative_eq!(h.roll_gradient_deg_per_g, expected, max_relative = 1e-3);
}

/// A 2°/s handwheel ramp of the dynamic model from t = 1 s: quasi-steady, the independent
/// check on the steady limit.
fn slow_ramp(p: VehicleParams, speed_kmh: f64, t_end_s: f64) -> RunSummary {
    let m = Manoeuvre::SlowlyIncreasing {
        start_s: 1.0,
        rate_rad_s: (2.0 / p.steering_ratio).to_radians(),
        amplitude_rad: (2.0 * (t_end_s - 1.0) / p.steering_ratio).to_radians(),
    };
    let config = SimConfig { t_end_s, ..Default::default() };
    simulate(&RunInput { vehicle: p, manoeuvre: m, speed_kmh, config }).unwrap().summary
}

#[test]
fn the_steady_limit_is_the_most_a_very_slow_ramp_reaches() {
    for name in ["paper_sedan", "vw_vanagon"] {
        let p = library_car(name);
        let h = of(name, p.clone(), 80.0);
        let peak = slow_ramp(p, 80.0, 200.0).peak_ay_g;
        assert!(
            (h.steady_limit_g / peak - 1.0).abs() < 3e-3,
            "{name}: steady {} vs ramp {peak}",
            h.steady_limit_g
        );
        assert_eq!((h.limited_by, h.wheel_lift_at_limit), (Limit::Slides, false));
        // The diagram follows one branch of stable turns: the steer rises with a_y all the way.
        assert!(h
            .points
            .windows(2)
            .all(|w| w[1].road_wheel_deg > w[0].road_wheel_deg && w[1].ay_g > w[0].ay_g));
        assert!(h.points.iter().all(|q| q.growth_rate_1_s < 0.0));
        assert!((h.points.last().unwrap().ay_g - h.steady_limit_g).abs() < 1e-12);
    }
}

#[test]
fn a_tall_car_tips_spins_or_slides_on_one_wheel_as_the_steady_turns_say() {
    let tall = VehicleParams { height_m: 1.1, ..Default::default() };
    let threshold = static_measures(&tall).static_rollover_threshold_g;

    // Extra grip at 30 km/h: the turns stay stable until both inner wheels lift, at the
    // static threshold, and the slow ramp rolls over there.
    let mut grippy = tall.clone();
    grippy.tyre.friction_scale = 1.5;
    let h = of("grippy", grippy.clone(), 30.0);
    assert_eq!((h.limited_by, h.wheel_lift_at_limit), (Limit::Tips, true));
    assert!((h.steady_limit_g - threshold).abs() < 1e-3, "{} vs {threshold}", h.steady_limit_g);
    let ramp = slow_ramp(grippy, 30.0, 350.0);
    assert!(ramp.rollover && (ramp.peak_ay_g / h.steady_limit_g - 1.0).abs() < 3e-3, "{ramp:?}");

    // At 80 km/h the turn goes unstable the moment the inner rear wheel lifts (that axle's
    // cornering stiffness drops and the car oversteers), below the static threshold; the
    // slow ramp lifts the wheel at the same handwheel angle and rolls over soon after.
    let h = of("tall", tall.clone(), 80.0);
    assert_eq!((h.limited_by, h.wheel_lift_at_limit), (Limit::Spins, true));
    assert!(h.steady_limit_g < threshold - 0.02, "{} vs {threshold}", h.steady_limit_g);
    let ramp = slow_ramp(tall.clone(), 80.0, 200.0);
    let lift_handwheel_deg = 2.0 * (ramp.wheel_lift_time_s.unwrap() - 1.0);
    let limit_handwheel_deg = h.points.last().unwrap().handwheel_deg;
    // The ramp reads a little later, by its lag (about 0.4 s near the limit: 2 %).
    let late = lift_handwheel_deg / limit_handwheel_deg - 1.0;
    assert!((0.0..0.03).contains(&late), "{lift_handwheel_deg} vs {limit_handwheel_deg}");
    // The guide: it "rolls over within 6 s" of the lift.
    assert!(ramp.rollover && ramp.rollover_time_s.unwrap() < ramp.wheel_lift_time_s.unwrap() + 6.0);

    // At 30 km/h with ordinary grip the tyres saturate first: the car slides with its
    // inner rear wheel in the air, and the slow ramp does not roll over.
    let h = of("tall", tall.clone(), 30.0);
    assert_eq!((h.limited_by, h.wheel_lift_at_limit), (Limit::Slides, true));
    let ramp = slow_ramp(tall, 30.0, 350.0);
    assert!(!ramp.rollover && ramp.wheel_lift_time_s.is_some(), "{ramp:?}");
    assert!(
        (ramp.peak_ay_g / h.steady_limit_g - 1.0).abs() < 3e-3,
        "{} vs {}",
        ramp.peak_ay_g,
        h.steady_limit_g
    );
}

#[test]
fn an_oversteering_car_spins_and_above_its_critical_speed_has_no_stable_turn() {
    let p = VehicleParams { cg_to_front_axle_m: 1.75, cg_to_rear_axle_m: 0.8, ..Default::default() };
    let h = of("oversteer", p.clone(), 60.0);
    assert!(h.understeer_gradient_deg_per_g < 0.0 && h.characteristic_speed_kmh.is_none());
    let critical = h.critical_speed_kmh.unwrap();
    assert!((80.0..90.0).contains(&critical), "{critical}");
    // The limit is where the turn loses stability: the growth rate reaches zero.
    assert_eq!((h.limited_by, h.wheel_lift_at_limit), (Limit::Spins, false));
    assert!(h.steady_limit_g > 0.3);
    assert!(h.points.last().unwrap().growth_rate_1_s.abs() < 0.05, "{:?}", h.points.last());
    // And the slow ramp spins (the understeering default car never does).
    assert!(slow_ramp(p.clone(), 60.0, 40.0).peak_sideslip_deg.abs() > 45.0);
    assert!(slow_ramp(VehicleParams::default(), 60.0, 200.0).peak_sideslip_deg.abs() < 10.0);
    // The eigenvalues turn straight running unstable at the critical speed, to the
    // README's 0.5 %: stable just below, unstable just above.
    let fast = of("oversteer", p.clone(), 1.005 * critical);
    assert_eq!((fast.limited_by, fast.steady_limit_g, fast.points.len()), (Limit::Spins, 0.0, 1));
    let below = of("oversteer", p, 0.995 * critical);
    assert!(below.points[0].growth_rate_1_s < 0.0 && below.steady_limit_g > 0.0, "{:?}", below.points[0]);
}

#[test]
fn the_command_prints_a_table_json_and_clear_errors() {
    let out =
        bin().args(["handling", "--vehicle", "paper_sedan", "--vehicle", "vw_vanagon"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.lines().next().unwrap().contains("understeer deg/g"), "{text}");
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.contains("paper_sedan") && text.contains("slides"), "{text}");

    let out = bin().args(["handling", "--vehicle", "paper_sedan", "--speed-kmh", "40,120"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    let speeds: Vec<&str> = text.lines().skip(1).map(|l| l.split_whitespace().nth(1).unwrap()).collect();
    assert_eq!(speeds, ["40.0", "120.0"], "{text}");

    let out =
        bin().args(["handling", "--vehicle", "bmw_320i", "--speed-kmh", "100", "--json"]).output().unwrap();
    assert!(out.status.success());
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let h = of("bmw_320i", library_car("bmw_320i"), 100.0);
    assert_eq!(json[0]["understeer_gradient_deg_per_g"].as_f64().unwrap(), h.understeer_gradient_deg_per_g);
    assert_eq!(json[0]["steady_limit_g"].as_f64().unwrap(), h.steady_limit_g);
    assert_eq!(json[0]["limited_by"], "slides");
    assert_eq!(json[0]["points"].as_array().unwrap().len(), h.points.len());
    assert_eq!(json[0]["points"][0]["road_wheel_deg"].as_f64().unwrap(), 0.0);

    for bad in ["-3", "10"] {
        let out = bin().args(["handling", "--speed-kmh", bad]).output().unwrap();
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("speed_kmh") && err.contains("allowed is a number in"), "{err}");
    }
    let out = bin().args(["handling", "--vehicle", "no_such_car"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_car"));
}
