//! The convergence studies behind the integrators' defaults: at `DEFAULT_DT_S`, RK4's peak
//! roll and peak |RI| of every paper case at 60 and 85 km/h lie within 1e-6 relative of
//! the solution at a sixteenth of that step; and the default integrator (Dormand–Prince
//! at `DEFAULT_RTOL`) lies within 1e-6 of RK4 at 0.1 ms.

use rollsweep::integrate::Method;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::scenario::{CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG};
use rollsweep::sim::{simulate, RunInput, RunSummary, SimConfig, DEFAULT_DT_S};

fn peaks(manoeuvre: &Manoeuvre, speed_kmh: f64, dt_s: f64) -> RunSummary {
    let config = SimConfig { method: Method::Rk4 { dt_s }, ..Default::default() };
    let input =
        RunInput { vehicle: VehicleParams::default(), manoeuvre: manoeuvre.clone(), speed_kmh, config };
    simulate(&input).unwrap().summary
}

#[test]
fn default_step_is_converged_to_one_part_per_million() {
    let cases = [
        Manoeuvre::Case1 { amplitude_rad: CASE1_AMPLITUDE_DEG.to_radians() },
        Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() },
        Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() },
    ];
    let mut worst: f64 = 0.0;
    for m in &cases {
        for v in [60.0, 85.0] {
            let coarse = peaks(m, v, DEFAULT_DT_S);
            let fine = peaks(m, v, DEFAULT_DT_S / 16.0);
            for (what, a, b) in [
                ("peak roll", coarse.peak_roll_deg, fine.peak_roll_deg),
                ("peak |RI|", coarse.peak_ri, fine.peak_ri),
            ] {
                let rel = (a - b).abs() / b.abs();
                worst = worst.max(rel);
                assert!(rel <= 1e-6, "{} at {v} km/h: {what} {a} vs {b} (rel {rel:e})", m.kind());
            }
        }
    }
    eprintln!("worst relative difference at dt = {DEFAULT_DT_S} s: {worst:e}");
}

#[test]
fn twice_the_default_step_is_not_enough() {
    // Guards the choice: the study would fail at 2·dt, so dt is not needlessly small.
    let m = Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() };
    let coarse = peaks(&m, 85.0, 2.0 * DEFAULT_DT_S);
    let fine = peaks(&m, 85.0, 2.0 * DEFAULT_DT_S / 16.0);
    let rel = (coarse.peak_ri - fine.peak_ri).abs() / fine.peak_ri;
    assert!(rel > 1e-6, "{rel:e}");
}

#[test]
fn default_integrator_matches_a_fine_rk4_solution() {
    // The default (Dormand–Prince, rtol 1e-6) against RK4 at 0.1 ms: peak roll, peak |RI|
    // and rollover time within 1e-6 relative (the performance target asks for 1e-5).
    let cases = [
        (Manoeuvre::Case1 { amplitude_rad: CASE1_AMPLITUDE_DEG.to_radians() }, 0.55),
        (Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() }, 0.55),
        (Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() }, 0.55),
        (Manoeuvre::Case2 { amplitude_rad: 8f64.to_radians() }, 0.9),
    ];
    for (m, h) in &cases {
        for v in [60.0, 85.0] {
            let run = |config: SimConfig| {
                let vehicle = VehicleParams { height_m: *h, ..Default::default() };
                simulate(&RunInput { vehicle, manoeuvre: m.clone(), speed_kmh: v, config }).unwrap().summary
            };
            let default = run(SimConfig::default());
            let fine = run(SimConfig { method: Method::Rk4 { dt_s: 1e-4 }, ..Default::default() });
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
            assert!(rel(default.peak_roll_deg, fine.peak_roll_deg) < 1e-6, "{} {v} h={h}: roll", m.kind());
            assert!(rel(default.peak_ri, fine.peak_ri) < 1e-6, "{} {v} h={h}: RI", m.kind());
            assert_eq!(default.rollover, fine.rollover);
            if let (Some(a), Some(b)) = (default.rollover_time_s, fine.rollover_time_s) {
                assert!((a - b).abs() < 1e-6, "rollover at {a} vs {b}");
            }
            assert!(default.rhs_evals < fine.rhs_evals / 100);
        }
    }
}
