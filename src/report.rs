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

fn human_bytes(b: f64) -> String {
    let units = ["B", "kB", "MB", "GB", "TB"];
    let mut v = b;
    let mut u = 0;
    while v >= 1000.0 && u < units.len() - 1 {
        v /= 1000.0;
        u += 1;
    }
    format!("{v:.1} {}", units[u])
}

fn human_seconds(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

/// The final line of a sweep: counts, time, rate, and where the results are.
pub fn sweep_line(name: &str, r: &crate::engine::Report) -> String {
    if r.computed == 0 && r.complete {
        return format!(
            "{name}: already complete ({} runs, {} failed, {} rollovers); nothing to compute\nresults: {}",
            r.total,
            r.failed,
            r.rollovers,
            r.out_dir.display()
        );
    }
    let rate = if r.wall_s > 0.0 { r.computed as f64 / r.wall_s } else { 0.0 };
    let resumed = if r.resumed > 0 { format!(", {} resumed", r.resumed) } else { String::new() };
    let state = if r.complete { "" } else { " (incomplete)" };
    format!(
        "{name}: {} runs{state} ({} computed{resumed}), {} failed, {} rollovers; {} wall, {rate:.0} runs/s on {} threads\nresults: {}",
        r.total,
        r.computed,
        r.failed,
        r.rollovers,
        human_seconds(r.wall_s),
        r.threads,
        r.out_dir.display()
    )
}

/// The estimate printed by `rollsweep plan`.
pub fn estimate_line(e: &crate::sweep::estimate::Estimate, threads: usize) -> String {
    format!(
        "estimate: at most {:.0} rhs evaluations per run, about {} on {threads} threads; \
         runs.parquet at most {} before compression{}",
        e.rhs_per_run,
        human_seconds(e.wall_s),
        human_bytes(e.runs_bytes),
        if e.trace_bytes > 0.0 {
            format!(", traces at most {}", human_bytes(e.trace_bytes))
        } else {
            String::new()
        }
    )
}
