//! `rollsweep sensitivity`: the indices as a terminal table (parameters by total effect,
//! largest first) or as JSON (the rows of `sensitivity.parquet`).

use crate::sensitivity::table::{rows, VALUE_COLUMNS};
use crate::sensitivity::{Analysis, Indices, MetricIndices};
use std::fmt::Write;

/// The analysis as text: one block per metric.
pub fn table(a: &Analysis) -> String {
    let mut out = String::new();
    for m in &a.metrics {
        let unit = if m.unit.is_empty() || m.unit == "1" { String::new() } else { format!(" ({})", m.unit) };
        let what = match m.indices {
            Indices::Sobol(_) => "Sobol' indices",
            Indices::Morris(_) => "Morris screening",
        };
        let _ = writeln!(
            out,
            "{}{unit}: {what} from {} samples, {} % intervals ({} resamples)",
            m.metric,
            m.runs,
            a.confidence * 100.0,
            a.resamples
        );
        match &m.indices {
            Indices::Sobol(s) => sobol_lines(&mut out, a, s),
            Indices::Morris(s) => morris_lines(&mut out, a, s),
        }
        censored_line(&mut out, m);
    }
    out
}

fn sobol_lines(out: &mut String, a: &Analysis, s: &crate::stats::sobol::SobolIndices) {
    let _ = writeln!(out, "  {:<28} {:>17} {:>17}", "parameter", "S1 (alone)", "ST (with interactions)");
    for j in largest_first(&s.st) {
        let _ = writeln!(
            out,
            "  {:<28} {:>8.3} ± {:<6.3} {:>8.3} ± {:<6.3}",
            a.params[j].0, s.s1[j], s.s1_conf[j], s.st[j], s.st_conf[j]
        );
    }
    if !s.s2.is_empty() {
        let _ = writeln!(out, "  {:<45} {:>17}", "pair", "S2");
        for &(j, k, v, c) in &s.s2 {
            let pair = format!("{} × {}", a.params[j].0, a.params[k].0);
            let _ = writeln!(out, "  {pair:<45} {v:>8.3} ± {c:<6.3}");
        }
    }
}

fn morris_lines(out: &mut String, a: &Analysis, s: &crate::stats::morris::MorrisIndices) {
    let _ = writeln!(out, "  {:<28} {:>21} {:>10} {:>10}", "parameter", "mu* (per step Δ)", "mu", "sigma");
    for j in largest_first(&s.mu_star) {
        let _ = writeln!(
            out,
            "  {:<28} {:>10.4} ± {:<8.4} {:>10.4} {:>10.4}",
            a.params[j].0, s.mu_star[j], s.mu_star_conf[j], s.mu[j], s.sigma[j]
        );
    }
}

/// The parameters' positions, the largest `effect` first.
fn largest_first(effect: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..effect.len()).collect();
    order.sort_by(|&i, &j| effect[j].total_cmp(&effect[i]));
    order
}

fn censored_line(out: &mut String, m: &MetricIndices) {
    if m.censored > 0 {
        let above = m.censored - m.censored_below;
        let _ = writeln!(
            out,
            "  censored: {} of {} searches: {above} did not reach the criterion in range and count at its upper bound, \
             {} met it already at its start and count at its lower bound",
            m.censored, m.runs, m.censored_below
        );
    }
}

/// `sensitivity --json`: the settings and the table's rows.
pub fn json(a: &Analysis) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = rows(a)
        .into_iter()
        .map(|r| {
            let mut o = serde_json::json!({
                "metric": r.metric,
                "metric_unit": r.metric_unit,
                "method": r.method,
                "parameter": r.parameter,
                "parameter_2": r.parameter_2,
                "runs": r.runs,
                "censored": r.censored,
                "censored_below_range": r.censored_below,
            });
            for ((name, ..), v) in VALUE_COLUMNS.iter().zip(r.values) {
                o[*name] = serde_json::json!(v);
            }
            o
        })
        .collect();
    serde_json::json!({
        "dir": a.dir.display().to_string(),
        "file": a.dir.join(crate::sensitivity::SENSITIVITY).display().to_string(),
        "method": a.method,
        "confidence": a.confidence,
        "resamples": a.resamples,
        "rows": rows,
    })
}
