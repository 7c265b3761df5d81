//! The page's sections, top to bottom: the header, the charts, the tables, the
//! vehicles and the spec as written.

use super::charts::Chart;
use super::html::{escape, table, Cell};
use super::Dataset;
use crate::plot::data::Frame;
use std::fmt::Write;

/// The most rows a results table shows (the dataset has them all).
const MAX_ROWS: usize = 500;
/// Rows nearest to rollover shown.
const TOP_ROWS: usize = 20;

/// The page's body.
pub fn body(d: &Dataset, state: &str, charts: &[Chart]) -> String {
    let m = &d.manifest;
    let mut s = format!("<h1>{}</h1>\n", escape(&m.name));
    if let Some(desc) = &m.description {
        let _ = writeln!(s, "<p>{}</p>", escape(desc));
    }
    let _ = writeln!(s, "<p class=\"state\" id=\"state\">{}</p>", escape(state));
    s.push_str(&summary(d));
    if !charts.is_empty() {
        s.push_str("<h2>Charts</h2>\n");
    }
    for c in charts {
        let _ = write!(
            s,
            "<figure class=\"chart\" aria-label=\"{}\">\n{}\n<p class=\"read\">{}</p></figure>\n",
            escape(&c.title),
            svg_body(&c.svg),
            escape(c.how_to_read)
        );
    }
    if let Some(t) = &d.table {
        s.push_str(&results(t, &m.table));
        s.push_str(&failures(t));
        s.push_str(&vehicles(t, &m.resolved));
    }
    if let Some(t) = &d.sensitivity {
        s.push_str("<h2>Sensitivity indices</h2>\n");
        s.push_str(&whole("sensitivity", t));
    }
    let _ = write!(s, "<h2>The spec as written</h2>\n<pre>{}</pre>\n", escape(&m.spec_text));
    s
}

/// The SVG document without its XML declaration, ready to sit inside HTML.
fn svg_body(svg: &str) -> &str {
    svg.find("<svg").map_or(svg, |i| &svg[i..])
}

/// Runs, failures, rollovers, time, version, hash, hosts.
fn summary(d: &Dataset) -> String {
    let m = &d.manifest;
    let failed = match m.failed {
        0 => Cell::count(0),
        n => Cell { href: Some("#failures".into()), ..Cell::count(n) },
    };
    let mut hosts: Vec<String> = m.sessions.iter().filter_map(|s| s.host.clone()).collect();
    hosts.dedup();
    let mut rows = vec![
        ("items in the plan", Cell::count(m.total)),
        ("done", Cell::count(m.completed)),
        ("failed", failed),
    ];
    rows.extend(outcomes(d));
    rows.extend([
        ("wall time (s)", Cell::number(Some(m.wall_time_s))),
        ("rollsweep", Cell::text(m.rollsweep_version.clone())),
        ("spec hash", Cell::text(m.spec_hash.clone())),
        ("hosts", Cell::text(if hosts.is_empty() { "not recorded".into() } else { hosts.join(", ") })),
    ]);
    let rows: Vec<Vec<Cell>> = rows.into_iter().map(|(k, v)| vec![Cell::text(k), v]).collect();
    table("summary", &["".into(), "".into()], &rows)
}

/// The summary's counts of what the items found, each saying what it counts: of runs,
/// those that rolled over; of searches, how each ended, and those whose run at the
/// threshold (or at the bound, below the range) rolled over — the runs a search spent on
/// its way are not stored, so they are not counted.
fn outcomes(d: &Dataset) -> Vec<(&'static str, Cell)> {
    let m = &d.manifest;
    match m.table.as_str() {
        "runs" => vec![("rolled over (runs)", Cell::count(m.rollovers))],
        "thresholds" => {
            let rolled = d.table.as_ref().and_then(|t| t.num("rollover_time_s_at_threshold").ok());
            let rolled = rolled.map(|v| v.iter().filter(|x| x.is_some()).count() as u64);
            vec![
                ("found (searches)", Cell::count(m.found)),
                ("below the range (searches)", Cell::count(m.below_range)),
                (
                    "rolled over at the threshold or bound (searches)",
                    rolled.map_or_else(|| Cell::text("—"), Cell::count),
                ),
            ]
        }
        _ => vec![("found (calibrations)", Cell::count(m.found))],
    }
}

/// The main results: thresholds or calibrations in full (to [`MAX_ROWS`]), or the runs
/// nearest to rollover.
fn results(t: &Frame, kind: &str) -> String {
    let inputs = inputs_of(t);
    let outputs: Vec<String> = t
        .columns
        .iter()
        .map(|(n, _)| n.clone())
        .filter(|n| n.starts_with("threshold_") || n.starts_with("calibrated_") || n == "status")
        .collect();
    match kind {
        "runs" => {
            let columns: Vec<String> = ["run_id".to_string()]
                .into_iter()
                .chain(inputs)
                .chain(["peak_ri", "peak_roll_deg", "rollover"].map(String::from))
                .collect();
            let (order, rolled) = nearest_to_rollover(t);
            let rolled = match rolled {
                0 => String::new(),
                1 => "<p>1 run rolled over and is not listed.</p>\n".to_string(),
                n => format!("<p>{n} runs rolled over and are not listed.</p>\n"),
            };
            format!("<h2>The runs nearest to rollover</h2>\n{rolled}{}", rows_of("top", t, &columns, &order))
        }
        _ => {
            let rows: Vec<usize> = (0..t.rows.min(MAX_ROWS)).collect();
            let columns: Vec<String> = inputs.into_iter().chain(outputs).collect();
            let more = if t.rows > MAX_ROWS {
                format!("<p>The first {MAX_ROWS} of {} rows.</p>\n", t.rows)
            } else {
                String::new()
            };
            format!(
                "<h2>{}</h2>\n{more}{}",
                if kind == "thresholds" { "Thresholds" } else { "Calibrations" },
                rows_of(kind, t, &columns, &rows)
            )
        }
    }
}

/// The runs that did not roll over, the largest peak |RI| first (to [`TOP_ROWS`]), and
/// how many runs rolled over (left out: they are past rollover, not near it).
fn nearest_to_rollover(t: &Frame) -> (Vec<usize>, usize) {
    let rolled = |i: usize| t.text("rollover", i).as_deref() == Some("true");
    let ri = |i: usize| t.num("peak_ri").ok().and_then(|v| v[i]).unwrap_or(f64::NEG_INFINITY);
    let (mut order, over): (Vec<usize>, Vec<usize>) = (0..t.rows).partition(|&i| !rolled(i));
    order.sort_by(|&a, &b| ri(b).total_cmp(&ri(a)));
    order.truncate(TOP_ROWS);
    (order, over.len())
}

/// The inputs that vary in `t`: of a grid without those another determines (a handwheel
/// amplitude beside its road-wheel one); of a sample every varying one (each row of a
/// sample is unique, so any one column would seem to determine the rest).
fn inputs_of(t: &Frame) -> Vec<String> {
    if t.has("sample_block") || t.text("grid", 0).is_some_and(|g| g == "sample") {
        let all = crate::plot::input_columns(t);
        all.into_iter().filter(|c| c != "sample_block" && t.varies(c)).collect()
    } else {
        crate::plot::varying_inputs(t, &["sample_block"])
    }
}

/// The failed rows, each with an `id` to link to.
fn failures(t: &Frame) -> String {
    let failed: Vec<usize> =
        (0..t.rows).filter(|&i| t.text("status", i).as_deref() == Some("failed")).collect();
    if failed.is_empty() {
        return String::new();
    }
    let key = if t.has("run_id") { "run_id" } else { "index" };
    let rows: Vec<Vec<Cell>> = failed
        .iter()
        .take(MAX_ROWS)
        .map(|&i| {
            let id = t.text(key, i).unwrap_or_default();
            vec![
                Cell { value: Some(id.clone()), id: Some(format!("row-{id}")), ..Cell::text(id.clone()) },
                Cell::text(t.text("message", i).unwrap_or_default()),
            ]
        })
        .collect();
    format!(
        "<h2 id=\"failures\">Failures</h2>\n{}",
        table("failures", &[key.into(), "message".into()], &rows)
    )
}

/// Each vehicle once, with its static measures: a value where every row of the vehicle
/// has the same, its range where they differ (a swept height or spring changes them).
fn vehicles(t: &Frame, resolved: &serde_json::Value) -> String {
    const MEASURES: [&str; 4] = ["h_cg_m", "ssf", "static_rollover_threshold_g", "friction_limit_g"];
    if !t.has("vehicle") || !t.has("ssf") {
        return String::new();
    }
    let mut columns: Vec<(String, Vec<Option<f64>>)> =
        MEASURES.into_iter().filter_map(|c| t.num(c).ok().map(|v| (with_unit(t, c), v.to_vec()))).collect();
    if let Some(d) = delta_03g(t, resolved) {
        columns.push(("delta_03g (handwheel deg)".into(), d));
    }
    let rows: Vec<Vec<Cell>> = t
        .distinct_text("vehicle")
        .into_iter()
        .map(|name| {
            let own: Vec<usize> =
                (0..t.rows).filter(|&i| t.text("vehicle", i).as_deref() == Some(&name)).collect();
            let mut row = vec![Cell::text(name)];
            row.extend(columns.iter().map(|(_, v)| measure(v, &own)));
            row
        })
        .collect();
    let header: Vec<String> =
        ["vehicle".to_string()].into_iter().chain(columns.into_iter().map(|(h, _)| h)).collect();
    format!(
        "<h2>Vehicles</h2>\n{}<p class=\"read\">static_rollover_threshold_g is the tilt-table ratio: the \
         lateral acceleration at which the inner wheels lift in a steady equilibrium, friction ignored; \
         friction_limit_g the most the tyres hold; delta_03g, where the sweep computed it for an amplitude \
         in its multiples, NHTSA's reference steer. A range means the swept parameters change them.</p>\n",
        wide(table("vehicles", &header, &rows))
    )
}

/// Each row's δ_0.3g (handwheel deg), where the sweep gave its amplitude in multiples of
/// it (swept, or the spec's `amplitude_x_delta03g`): the handwheel amplitude over the
/// multiple.
fn delta_03g(t: &Frame, resolved: &serde_json::Value) -> Option<Vec<Option<f64>>> {
    let hw = t.num("handwheel_amplitude_deg").ok()?;
    let base = resolved["base"]["manoeuvre"]["amplitude_x_delta03g"].as_f64();
    let x: Vec<Option<f64>> = match t.num("amplitude_x_delta03g") {
        Ok(v) => v.to_vec(),
        Err(_) => vec![Some(base?); t.rows],
    };
    let per_row =
        x.iter().zip(hw).map(|(x, hw)| x.zip(*hw).filter(|(x, _)| *x != 0.0).map(|(x, hw)| (hw / x).abs()));
    Some(per_row.collect())
}

/// `values` over `rows`: one number, or its range where the rows differ.
fn measure(values: &[Option<f64>], rows: &[usize]) -> Cell {
    let values: Vec<f64> = rows.iter().filter_map(|&i| values[i]).collect();
    let (lo, hi) =
        values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    match values.len() {
        0 => Cell::text("—"),
        _ if lo == hi => Cell::number(Some(lo)),
        _ => Cell::text(format!("{} – {}", super::html::shown(lo), super::html::shown(hi))),
    }
}

/// `c` with its unit, as a table header.
fn with_unit(t: &Frame, c: &str) -> String {
    match t.unit(c).filter(|u| !u.is_empty()) {
        Some(u) => format!("{c} ({u})"),
        None => c.to_string(),
    }
}

/// `html` in a box that scrolls sideways where the table is wider than the page.
fn wide(html: String) -> String {
    format!("<div class=\"wide\">{html}</div>\n")
}

/// Every column and row of `t` (to [`MAX_ROWS`]).
fn whole(class: &str, t: &Frame) -> String {
    let columns: Vec<String> = t.columns.iter().map(|(n, _)| n.clone()).collect();
    rows_of(class, t, &columns, &(0..t.rows.min(MAX_ROWS)).collect::<Vec<_>>())
}

/// `rows` of `t` in `columns`, each header with its unit.
fn rows_of(class: &str, t: &Frame, columns: &[String], rows: &[usize]) -> String {
    let header: Vec<String> = columns.iter().map(|c| with_unit(t, c)).collect();
    let cells: Vec<Vec<Cell>> = rows
        .iter()
        .map(|&i| {
            columns
                .iter()
                .map(|c| match t.num(c) {
                    Ok(v) => Cell::number(v[i]),
                    Err(_) => Cell::text(t.text(c, i).unwrap_or_else(|| "—".into())),
                })
                .collect()
        })
        .collect();
    wide(table(class, &header, &cells))
}
