//! An NHTSA-style dynamic rollover report: the fishhook, with both reversal variants, at
//! the test's entry speeds, with the amplitude 6.5 × δ_0.3g of the vehicle, and for each
//! run whether two-wheel lift (|RI| = 1) occurs and when — next to the static stability
//! factor. NHTSA's star rating combines the two through a statistical risk model fit to
//! crash data; that model is not part of this report.

use super::Error;
use crate::model::manoeuvre::Manoeuvre;
use crate::model::steady::static_measures;
use crate::scenario::nhtsa::{delta_03g, Delta03g};
use crate::scenario::vehicles::NamedVehicle;
use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, ReversalKind, Steering, NHTSA_AMPLITUDE_X_DELTA03G};
use crate::sim::{simulate, RunInput, SimConfig};
use rayon::prelude::*;
use serde::Serialize;

/// The test's entry speeds (mph).
pub const ENTRY_SPEEDS_MPH: [f64; 5] = [35.0, 40.0, 45.0, 47.5, 50.0];

/// km/h per mph (exact: 1 mile = 1.609 344 km).
pub const KMH_PER_MPH: f64 = 1.609_344;

/// The report's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Fishhook amplitude as a multiple of δ_0.3g (NHTSA: 6.5).
    pub amplitude_x_delta03g: f64,
    /// Simulated duration of each run (s).
    pub t_end_s: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self { amplitude_x_delta03g: NHTSA_AMPLITUDE_X_DELTA03G, t_end_s: 12.0 }
    }
}

/// One fishhook run of the report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestRun {
    #[doc = concat!(
        "`fixed` (0.25 s dwell) or `roll_rate` (reverse when the roll rate falls to ",
        crate::scenario::kind::roll_rate_trigger_default_deg_s!(),
        "°/s)."
    )]
    pub reversal: &'static str,
    /// Entry speed (mph).
    pub speed_mph: f64,
    /// Entry speed (km/h).
    pub speed_kmh: f64,
    /// Whether both wheels of one side lifted (|RI| = 1).
    pub two_wheel_lift: bool,
    /// When they did (s).
    pub two_wheel_lift_time_s: Option<f64>,
    /// When the first single wheel lifted (s).
    pub wheel_lift_time_s: Option<f64>,
    /// When the steer reversed (s), if it did before the run ended.
    pub reversal_time_s: Option<f64>,
    /// Peak |φ| (deg).
    pub peak_roll_deg: f64,
    /// Peak |RI|.
    pub peak_ri: f64,
    /// Peak |a_y| (g).
    pub peak_ay_g: f64,
    /// Why the run failed, if it did.
    pub error: Option<String>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RolloverTest {
    /// The vehicle as referenced.
    pub vehicle: String,
    /// Static stability factor.
    pub ssf: f64,
    /// Height of the whole vehicle's CG (m).
    pub h_cg_m: f64,
    /// δ_0.3g (handwheel deg) and when it was read.
    pub delta_03g: Delta03g,
    /// The multiple of δ_0.3g used.
    pub amplitude_x_delta03g: f64,
    /// Fishhook handwheel amplitude (deg).
    pub handwheel_amplitude_deg: f64,
    /// Steering ratio (handwheel per road wheel).
    pub steering_ratio: f64,
    /// The runs, fixed-dwell first, by speed.
    pub runs: Vec<TestRun>,
    /// Whether any run lifted two wheels.
    pub tip_up: bool,
    /// The lowest entry speed with two-wheel lift (mph).
    pub lowest_tip_up_speed_mph: Option<f64>,
}

/// The fishhook of the report for `vehicle`, with `delta03g_deg` already known.
fn fishhook(
    vehicle: &NamedVehicle,
    reversal: ReversalKind,
    delta03g_deg: f64,
    x: f64,
) -> Result<Manoeuvre, Error> {
    let spec = ManoeuvreSpec {
        reversal: Some(reversal),
        amplitude_x_delta03g: Some(x),
        ..ManoeuvreSpec::of_kind(ManoeuvreKind::Fishhook)
    };
    let steering = Steering {
        ratio: vehicle.params.steering_ratio,
        delta03g_deg: &|| Ok(delta03g_deg),
        circle_deg: &|_| Err("the rollover test has no circle".into()),
    };
    spec.resolve(None, &steering, "").map_err(Error::Manoeuvre)
}

/// Runs the report for `vehicle` (ten runs, in parallel; the result does not depend on
/// the thread count).
pub fn run(vehicle: &NamedVehicle, opts: Options) -> Result<RolloverTest, Error> {
    let p = &vehicle.params;
    let statics = static_measures(p);
    let d = delta_03g(p).map_err(|cause| Error::Delta03g { vehicle: vehicle.name.clone(), cause })?;
    let variants = [(ReversalKind::Fixed, "fixed"), (ReversalKind::RollRate, "roll_rate")];
    let mut jobs = Vec::new();
    for (kind, name) in variants {
        let m = fishhook(vehicle, kind, d.handwheel_deg, opts.amplitude_x_delta03g)?;
        jobs.extend(ENTRY_SPEEDS_MPH.iter().map(|&mph| (name, mph, m.clone())));
    }
    let config = SimConfig { t_end_s: opts.t_end_s, ..SimConfig::default() };
    let runs: Vec<TestRun> = jobs
        .into_par_iter()
        .map(|(reversal, mph, manoeuvre)| {
            let speed_kmh = mph * KMH_PER_MPH;
            let input = RunInput { vehicle: p.clone(), manoeuvre, speed_kmh, config };
            match simulate(&input) {
                Ok(out) => {
                    let s = out.summary;
                    TestRun {
                        reversal,
                        speed_mph: mph,
                        speed_kmh,
                        two_wheel_lift: s.rollover,
                        two_wheel_lift_time_s: s.rollover_time_s,
                        wheel_lift_time_s: s.wheel_lift_time_s,
                        reversal_time_s: s.reversal_time_s,
                        peak_roll_deg: s.peak_roll_deg,
                        peak_ri: s.peak_ri,
                        peak_ay_g: s.peak_ay_g,
                        error: None,
                    }
                }
                Err(e) => TestRun {
                    reversal,
                    speed_mph: mph,
                    speed_kmh,
                    two_wheel_lift: false,
                    two_wheel_lift_time_s: None,
                    wheel_lift_time_s: None,
                    reversal_time_s: None,
                    peak_roll_deg: f64::NAN,
                    peak_ri: f64::NAN,
                    peak_ay_g: f64::NAN,
                    error: Some(e.to_string()),
                },
            }
        })
        .collect();
    let lowest = runs.iter().filter(|r| r.two_wheel_lift).map(|r| r.speed_mph).reduce(f64::min);
    Ok(RolloverTest {
        vehicle: vehicle.name.clone(),
        ssf: statics.ssf,
        h_cg_m: statics.h_cg_m,
        delta_03g: d,
        amplitude_x_delta03g: opts.amplitude_x_delta03g,
        handwheel_amplitude_deg: (opts.amplitude_x_delta03g * d.handwheel_deg),
        steering_ratio: p.steering_ratio,
        tip_up: lowest.is_some(),
        lowest_tip_up_speed_mph: lowest,
        runs,
    })
}

/// The report as a table.
pub fn table(r: &RolloverTest) -> String {
    let mut out = format!(
        "vehicle {}: SSF {:.3} (h_cg {:.3} m), delta_0.3g {:.2} deg handwheel (at {:.3} s), \
         fishhook amplitude {:.1} x delta_0.3g = {:.1} deg handwheel ({:.2} deg road wheel)\n\n",
        r.vehicle,
        r.ssf,
        r.h_cg_m,
        r.delta_03g.handwheel_deg,
        r.delta_03g.time_s,
        r.amplitude_x_delta03g,
        r.handwheel_amplitude_deg,
        r.handwheel_amplitude_deg / r.steering_ratio
    );
    out.push_str(&format!(
        "{:<10} {:>6} {:>7}  {:<14} {:>10} {:>11} {:>9} {:>7} {:>7}\n",
        "reversal", "mph", "km/h", "two-wheel lift", "1st lift s", "reversal s", "roll deg", "|RI|", "a_y g"
    ));
    let t = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.4}"));
    for run in &r.runs {
        let lift = match (&run.error, run.two_wheel_lift_time_s) {
            (Some(_), _) => "run failed".to_string(),
            (None, Some(at)) => format!("yes at {at:.3} s"),
            (None, None) => "no".to_string(),
        };
        out.push_str(&format!(
            "{:<10} {:>6.1} {:>7.2}  {:<14} {:>10} {:>11} {:>9.2} {:>7.3} {:>7.3}\n",
            run.reversal,
            run.speed_mph,
            run.speed_kmh,
            lift,
            t(run.wheel_lift_time_s),
            t(run.reversal_time_s),
            run.peak_roll_deg,
            run.peak_ri,
            run.peak_ay_g
        ));
        if let Some(e) = &run.error {
            out.push_str(&format!("           error: {e}\n"));
        }
    }
    out.push_str(&match r.lowest_tip_up_speed_mph {
        Some(mph) => format!("\nresult: TIP-UP (two-wheel lift from {mph} mph)\n"),
        None => "\nresult: no tip-up at any entry speed\n".to_string(),
    });
    out
}
