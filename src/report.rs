//! Human-readable and JSON reports of single runs.

use crate::scenario::RunDescription;
use crate::sim::{RunInput, RunSummary};
use serde::Serialize;
use std::fmt::Write;

/// The JSON object `rollsweep sim --json` prints: the summary's keys at the top level
/// and the run's description under `input`.
#[derive(Debug, Serialize)]
pub struct SimReport<'a> {
    /// The summary (flattened: `peak_roll_deg`, `rollover`, `min_fz_n`, ...).
    #[serde(flatten)]
    pub summary: &'a RunSummary,
    /// What was run.
    pub input: RunDescription,
}

fn opt_time(t: Option<f64>) -> String {
    t.map_or_else(|| "none".to_string(), |t| format!("at {t:.4} s"))
}

/// A readable table of one run.
pub fn summary_table(input: &RunInput, s: &RunSummary) -> String {
    let d = RunDescription::of(input);
    let mut out = String::new();
    let method = match d.method {
        crate::integrate::Method::Rk4 { dt_s } => format!("rk4, dt = {} ms", dt_s * 1e3),
        crate::integrate::Method::Dopri5 { rtol, .. } => format!("dopri5, rtol = {rtol:e}"),
    };
    let _ = writeln!(
        out,
        "{} (A = {:.4} deg road wheel) at {} km/h, h = {} m, kinematics {}, {}, {} s",
        d.manoeuvre,
        d.amplitude_deg,
        d.speed_kmh,
        d.height_m,
        d.kinematics.name(),
        method,
        d.t_end_s
    );
    let rows: [(&str, String); 11] = [
        ("peak roll", format!("{:.4} deg at {:.4} s", s.peak_roll_deg, s.peak_roll_time_s)),
        ("peak |RI|", format!("{:.5} at {:.4} s", s.peak_ri, s.peak_ri_time_s)),
        ("peak |LTR| front/rear", format!("{:.5} / {:.5}", s.peak_ltr_front, s.peak_ltr_rear)),
        (
            "min F_z FL FR RL RR",
            format!("{:.1} {:.1} {:.1} {:.1} N", s.min_fz_n[0], s.min_fz_n[1], s.min_fz_n[2], s.min_fz_n[3]),
        ),
        ("first wheel lift", opt_time(s.wheel_lift_time_s)),
        ("rollover", if s.rollover { format!("YES, {}", opt_time(s.rollover_time_s)) } else { "no".into() }),
        ("peak |a_y|", format!("{:.4} g", s.peak_ay_g)),
        ("peak |yaw rate|", format!("{:.3} deg/s", s.peak_yaw_rate_deg_s)),
        ("peak |side slip|", format!("{:.3} deg", s.peak_sideslip_deg)),
        ("ended at", format!("{:.4} s", s.t_final_s)),
        ("integration", format!("{} steps, {} rhs evaluations", s.steps, s.rhs_evals)),
    ];
    for (k, v) in rows {
        let _ = writeln!(out, "  {k:<22} {v}");
    }
    out
}
