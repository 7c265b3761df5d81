//! Guards `rollsweep handling`: the steady turns of the full model against the linear
//! bicycle model and the roll stiffness in the linear range, against a very slow ramp of
//! the dynamic model at the limit, against the static threshold for a car that tips, and
//! the command's table, JSON and errors.

mod common;

use approx::assert_relative_eq;
use rollsweep::handling::{handling, Handling, Limit};
use rollsweep::model::library;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::steady::static_measures;
use rollsweep::sim::{simulate, RunInput, SimConfig};
use rollsweep::vehicles::NamedVehicle;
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
        let h = of(name, p, 80.0);
        let b = common::Bicycle::of(&p);
        let g = p.gravity_m_per_s2;
        let k_deg_per_g = (b.understeer_rad_per_ms2() * g).to_degrees();
        assert_relative_eq!(h.understeer_gradient_deg_per_g, k_deg_per_g, max_relative = 1e-3);
        // β = v_y/v_x with the rear slip α_r = F_r/C_r = m a_y a'/(L' C_r) at the real axle.
        let ([_, c_r], [_, b_axle], [a_f, b_r]) = (b.c_n_per_rad, b.axle_m, b.force_arm_m);
        let v = 80.0 / 3.6;
        let beta = b_axle / (v * v) - b.mass_kg * a_f / ((a_f + b_r) * c_r);
        assert_relative_eq!(h.sideslip_gradient_deg_per_g, (beta * g).to_degrees(), max_relative = 1e-3);
        assert!(h.understeer_gradient_deg_per_g > 0.0 && h.characteristic_speed_kmh.is_some(), "{name}");
        assert!(h.critical_speed_kmh.is_none());
    }
}

#[test]
fn at_the_characteristic_speed_the_car_needs_twice_the_neutral_steer_angle() {
    let p = VehicleParams::default();
    let v_ch = of("sedan", p, 80.0).characteristic_speed_kmh.unwrap();
    let at = of("sedan", p, v_ch);
    let linear = at.points.iter().find(|q| (q.ay_g - 0.05).abs() < 1e-9).unwrap();
    assert_relative_eq!(linear.road_wheel_deg / linear.ackermann_deg, 2.0, max_relative = 0.01);
    // And the gradient is a property of the car, not of the speed.
    assert_relative_eq!(at.understeer_gradient_deg_per_g, 0.712, max_relative = 0.01);
}

#[test]
fn roll_gradient_is_the_springs_in_series_with_the_tyres() {
    let p = VehicleParams::default();
    let h = of("sedan", p, 80.0);
    let k_eff = common::series_roll_stiffness_nm_per_rad(&p);
    let ms_h = p.sprung_mass_kg * p.height_m;
    let g = p.gravity_m_per_s2;
    let expected = (ms_h * g / (k_eff - ms_h * g)).to_degrees();
    assert_relative_eq!(h.roll_gradient_deg_per_g, expected, max_relative = 1e-3);
}

#[test]
fn the_steady_limit_is_the_most_a_very_slow_ramp_reaches() {
    // A 2°/s handwheel ramp of the dynamic model to 400°: quasi-steady, so its peak a_y is
    // the steady limit.
    for name in ["paper_sedan", "vw_vanagon"] {
        let p = library_car(name);
        let h = of(name, p, 80.0);
        let m = Manoeuvre::SlowlyIncreasing {
            start_s: 1.0,
            rate_rad_s: (2.0 / p.steering_ratio).to_radians(),
            amplitude_rad: (400.0 / p.steering_ratio).to_radians(),
        };
        let config = SimConfig { t_end_s: 200.0, ..Default::default() };
        let out = simulate(&RunInput { vehicle: p, manoeuvre: m, speed_kmh: 80.0, config }).unwrap();
        let peak = out.summary.peak_ay_g;
        assert!(
            (h.steady_limit_g / peak - 1.0).abs() < 3e-3,
            "{name}: steady {} vs ramp {peak}",
            h.steady_limit_g
        );
        assert_eq!(h.limited_by, Limit::Slides);
        // The diagram follows one branch: the steer rises with a_y all the way.
        assert!(h
            .points
            .windows(2)
            .all(|w| w[1].road_wheel_deg > w[0].road_wheel_deg && w[1].ay_g > w[0].ay_g));
        assert!((h.points.last().unwrap().ay_g - h.steady_limit_g).abs() < 1e-12);
    }
}

#[test]
fn a_tall_car_tips_at_the_static_rollover_threshold() {
    let p = VehicleParams { height_m: 1.1, ..Default::default() };
    let h = of("tall", p, 80.0);
    let s = static_measures(&p);
    assert_eq!(h.limited_by, Limit::Tips);
    assert!((h.steady_limit_g - s.static_rollover_threshold_g).abs() < 1e-3, "{h:?} vs {s:?}");
    assert!(h.points.last().unwrap().ri > 0.999);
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

    let out = bin().args(["handling", "--speed-kmh", "-3"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("speed_kmh"), "{err}");
    let out = bin().args(["handling", "--vehicle", "no_such_car"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_car"));
}
