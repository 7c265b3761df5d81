//! Time histories (the paper's Figures 4–15: roll angle and RI against time, one line per
//! value of the swept parameter, rollover marked) and the steering inputs (its Figure 3).

use super::data::{self, Col, Frame};
use super::render::{
    axes, colour, dash, draw_legend, err, extent, padded, simplify, text_scale, title_font, Chart, Drawn,
    Mark,
};
use super::{check_column, fixed_description, ok_rows, row_label, varying_inputs, Loaded, Request};
use crate::plot::{Error, Result};
use crate::sim::trace::TRACE_COLUMNS;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::collections::{HashMap, HashSet};

/// Most lines one time-history chart draws (beyond it, lines cannot be told apart).
pub const MAX_SERIES: usize = 24;

/// Most runs drawn without choosing: beyond, [`pick`] chooses the runs to draw.
pub const MAX_UNPICKED: usize = 20;

/// The rows of `f` to draw when more than [`MAX_UNPICKED`] are selected, with a sentence
/// that says which: those that rolled over (the [`MAX_UNPICKED`] with the largest peak
/// |RI| if more did), or, if none did, the three with the largest peak |RI|. `None`: draw
/// every row. The report's time histories are picked by the same rule.
pub fn pick(f: &Frame) -> Option<(Vec<usize>, String)> {
    if f.rows <= MAX_UNPICKED {
        return None;
    }
    let ri = |i: usize| f.num("peak_ri").ok().and_then(|v| v[i]).unwrap_or(f64::NEG_INFINITY);
    let mut by_ri: Vec<usize> = (0..f.rows).collect();
    by_ri.sort_by(|&a, &b| ri(b).total_cmp(&ri(a)).then(a.cmp(&b)));
    let rolled: Vec<usize> =
        by_ri.iter().copied().filter(|&i| f.text("rollover", i).as_deref() == Some("true")).collect();
    let (mut rows, said) = match rolled.len() {
        0 => (
            by_ri[..3].to_vec(),
            format!("the 3 of {} runs with the largest peak |RI| (none rolled over)", f.rows),
        ),
        n if n <= MAX_UNPICKED => (rolled, format!("the {n} of {} runs that rolled over", f.rows)),
        n => (
            rolled[..MAX_UNPICKED].to_vec(),
            format!(
                "{MAX_UNPICKED} of the {n} runs that rolled over (of {}), those with the largest peak |RI|",
                f.rows
            ),
        ),
    };
    rows.sort_unstable();
    Some((rows, said))
}

/// One line of every panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// (t, value) per panel.
    pub points: Vec<Vec<(f64, f64)>>,
    /// When the run rolled over (s), if it did.
    pub rollover_time_s: Option<f64>,
}

/// A chart of trace columns against time, one panel per column.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeChart {
    /// Title.
    pub title: String,
    /// The trace column of each panel.
    pub panels: Vec<String>,
    /// Each panel's axis title, and the time axis's, with the units the trace files give.
    pub titles: (Vec<String>, String),
    /// The lines.
    pub series: Vec<Series>,
    /// Which runs were drawn, when more were selected than one chart draws (see [`pick`]).
    pub picked: Option<String>,
}

/// Each run's trace columns by run_id.
type Traces = HashMap<String, Vec<Vec<f64>>>;

/// Reads the `columns` of the runs in `wanted` from trace files: run_id → columns, and
/// the columns' units (as a frame without rows).
fn read_traces(
    files: &[std::path::PathBuf],
    wanted: &HashSet<String>,
    columns: &[String],
) -> Result<(Traces, Frame)> {
    let mut units = Frame::default();
    let mut names: Vec<&str> = vec!["run_id", "t_s"];
    names.extend(columns.iter().map(String::as_str));
    let mut out: HashMap<String, Vec<Vec<f64>>> = HashMap::new();
    for file in files {
        let f = data::read(file, Some(&names))?;
        if units.units.is_empty() {
            units.units = f.units.clone();
        }
        let Col::Str(ids) = f.col("run_id")? else {
            return Err(Error::Chart(format!("{}: run_id is not a string column", file.display())));
        };
        let cols: Vec<&[Option<f64>]> = std::iter::once("t_s")
            .chain(columns.iter().map(String::as_str))
            .map(|c| f.num(c))
            .collect::<Result<_>>()?;
        for (i, id) in ids.iter().enumerate() {
            let Some(id) = id.as_ref().filter(|id| wanted.contains(*id)) else { continue };
            let entry = out.entry(id.clone()).or_insert_with(|| vec![Vec::new(); cols.len()]);
            for (k, c) in cols.iter().enumerate() {
                entry[k].push(c[i].unwrap_or(f64::NAN));
            }
        }
    }
    // A run in two grids (the paper's 60 km/h, 550 mm run) has two identical traces: keep
    // the first, which ends where time stops increasing.
    for cols in out.values_mut() {
        if let Some(end) = cols[0].windows(2).position(|w| w[1] <= w[0]) {
            for c in cols.iter_mut() {
                c.truncate(end + 1);
            }
        }
    }
    Ok((out, units))
}

/// The selected runs: filters, one grid, the chosen run ids (if any), successful runs only.
fn select(l: &Loaded, req: &Request, kind: super::Kind) -> Result<(Frame, Option<String>)> {
    let runs = l.runs(kind)?;
    if !l.has_traces() {
        return Err(Error::Chart(format!(
            "{}: a {} chart needs traces: run the sweep with [trace] enabled = true",
            l.dirs_text(),
            kind.name()
        )));
    }
    let mut f = ok_rows(&runs.filter(&req.filters)?);
    let mut grid = None;
    if f.has("grid") && (f.varies("grid") || req.grid.is_some()) {
        let g = match &req.grid {
            Some(g) => g.clone(),
            None => f.distinct_text("grid")[0].clone(),
        };
        f = f.filter(&[("grid".to_string(), g.clone())]).map_err(|e| match e {
            Error::Chart(m) => Error::Chart(format!("--grid: {m}")),
            e => e,
        })?;
        grid = Some(g);
    }
    if !req.run_ids.is_empty() {
        let keep: Vec<usize> = (0..f.rows)
            .filter(|&i| f.text("run_id", i).is_some_and(|id| req.run_ids.contains(&id)))
            .collect();
        f = f.take(&keep);
    }
    if f.rows == 0 {
        return Err(Error::Chart(format!("{}: no successful run matches", l.dirs_text())));
    }
    Ok((f, grid))
}

/// Builds a time-history chart (`steering`: the steering inputs, one line per distinct input).
pub fn build(l: &Loaded, req: &Request, steering: bool) -> Result<TimeChart> {
    let kind = if steering { super::Kind::Steering } else { super::Kind::Time };
    let (f, grid) = select(l, req, kind)?;
    let picked = if steering || !req.run_ids.is_empty() { None } else { pick(&f) };
    let (f, picked) = match picked {
        Some((rows, said)) => (f.take(&rows), Some(said)),
        None => (f, None),
    };
    let panels = panels(req, steering)?;
    let (rows, legend) = if steering { steering_rows(&f, req)? } else { run_rows(&f, req)? };
    if rows.len() > MAX_SERIES {
        return Err(Error::Chart(format!(
            "{} runs selected; a time-history chart draws at most {MAX_SERIES}: narrow them with --where COLUMN=VALUE \
             (varying: {})",
            rows.len(),
            varying_inputs(&f, &["grid"]).join(", ")
        )));
    }
    let (series, units) = series(l, &f, (&rows, &legend), &panels, steering)?;
    let titles: Vec<String> = panels.iter().map(|p| data::axis_title(&units, p)).collect();
    let mut title = title(&f.take(&rows), grid, &legend, &titles, steering);
    if let Some(said) = &picked {
        title.push_str(&format!(" — {said}"));
    }
    let titles = (titles, data::axis_title(&units, "t_s"));
    Ok(TimeChart { title, panels, titles, series, picked })
}

/// The trace columns to draw, one panel each: `--y`, or the chart's defaults.
fn panels(req: &Request, steering: bool) -> Result<Vec<String>> {
    let panels: Vec<String> = match (&req.y, steering) {
        (Some(y), _) => y.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect(),
        (None, true) => vec!["delta_deg".into()],
        (None, false) => vec!["roll_deg".into(), "ri".into()],
    };
    for p in &panels {
        if !TRACE_COLUMNS.iter().any(|(n, ..)| n == p) || p == "t_s" {
            let names: Vec<&str> = TRACE_COLUMNS.iter().map(|(n, ..)| *n).filter(|n| *n != "t_s").collect();
            return Err(Error::Chart(format!(
                "--y: `{p}` is not a trace column (trace columns: {})",
                names.join(", ")
            )));
        }
    }
    Ok(panels)
}

/// Rows and legend columns of a steering chart: one row per distinct steering input.
fn steering_rows(f: &Frame, req: &Request) -> Result<(Vec<usize>, Vec<String>)> {
    let mut key_cols: Vec<String> = ["sweep", "manoeuvre", "amplitude_deg", "handwheel_amplitude_deg"]
        .iter()
        .map(|s| s.to_string())
        .chain(f.columns.iter().map(|(n, _)| n.clone()).filter(|n| n.starts_with("manoeuvre_")))
        .filter(|c| f.has(c))
        .collect();
    if let Some(c) = &req.colour_by {
        check_column(f, c, "--colour-by")?;
        key_cols = vec![c.clone()];
    }
    let mut seen = HashSet::new();
    let rows: Vec<usize> = (0..f.rows)
        .filter(|&i| seen.insert(key_cols.iter().map(|c| f.text(c, i)).collect::<Vec<_>>()))
        .collect();
    let picked = f.take(&rows);
    let mut legend = varying_inputs(&picked, &["grid", "speed_kmh", "height_m"]);
    if req.colour_by.is_some() {
        legend = key_cols;
    } else if legend.iter().any(|c| c == "manoeuvre") && picked.has("amplitude_deg") {
        legend.retain(|c| c == "manoeuvre");
        legend.push("amplitude_deg".into());
    }
    Ok((rows, legend))
}

/// Rows and legend columns of a time-history chart: every selected run.
fn run_rows(f: &Frame, req: &Request) -> Result<(Vec<usize>, Vec<String>)> {
    let legend = match &req.colour_by {
        Some(c) => {
            check_column(f, c, "--colour-by")?;
            vec![c.clone()]
        }
        None => varying_inputs(f, &["grid"]),
    };
    Ok(((0..f.rows).collect(), legend))
}

/// One series per row, its points read from the traces.
fn series(
    l: &Loaded,
    f: &Frame,
    (rows, legend): (&[usize], &[String]),
    panels: &[String],
    steering: bool,
) -> Result<(Vec<Series>, Frame)> {
    let ids: Vec<String> = rows
        .iter()
        .map(|&i| {
            // A repeated run's trace is stored once, under its first appearance's key.
            f.text("same_as", i)
                .or_else(|| f.text("run_id", i))
                .ok_or_else(|| Error::Chart(format!("{}: rows without run_id", f.source)))
        })
        .collect::<Result<_>>()?;
    let wanted: HashSet<String> = ids.iter().cloned().collect();
    let files: Vec<std::path::PathBuf> = l.datasets.iter().flat_map(|d| d.traces.iter().cloned()).collect();
    let (traces, units) = read_traces(&files, &wanted, panels)?;
    let rollover_times = f.num("rollover_time_s").ok();
    let mut series = Vec::new();
    for (&i, id) in rows.iter().zip(&ids) {
        let Some(cols) = traces.get(id) else {
            return Err(Error::Chart(format!("run {id} has no trace in {}", l.dirs_text())));
        };
        let label = if legend.is_empty() {
            row_label(f, &["manoeuvre".into(), "speed_kmh".into()], i)
        } else {
            row_label(f, legend, i)
        };
        let points =
            (1..cols.len()).map(|k| cols[0].iter().copied().zip(cols[k].iter().copied()).collect()).collect();
        let rollover_time_s = if steering { None } else { rollover_times.and_then(|r| r[i]) };
        series.push(Series { label, points, rollover_time_s });
    }
    Ok((series, units))
}

/// "SWEEP, GRID grid: SUBJECT (the inputs held fixed)".
fn title(
    picked: &Frame,
    grid: Option<String>,
    legend: &[String],
    panels: &[String],
    steering: bool,
) -> String {
    let mut what = Vec::new();
    let names = picked.distinct_text("sweep").join(", ");
    if !names.is_empty() {
        what.push(names);
    }
    if let Some(g) = grid {
        what.push(format!("{g} grid"));
    }
    let fixed = fixed_description(picked, legend);
    let subject = if steering { "steering inputs".to_string() } else { panels.join(" and ") };
    let mut title = format!("{}: {subject}", what.join(", "));
    if !fixed.is_empty() && !steering {
        title.push_str(&format!(" ({fixed})"));
    }
    title
}

impl Chart for TimeChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let root = root.titled(&self.title, title_font(&self.title, w, 24.0)).map_err(err)?;
        let font_px = 15.0 * text_scale(w);
        let (root, legend_area) =
            root.split_horizontally(root.dim_in_pixel().0.saturating_sub(self.legend_width(w)));
        draw_legend(&legend_area, &self.legend(), font_px)?;
        let areas = root.split_evenly((self.panels.len(), 1));
        let all_t: Vec<f64> = self.series.iter().flat_map(|s| s.points[0].iter().map(|p| p.0)).collect();
        let (t0, t1) = extent(all_t);
        for (k, (panel, area)) in self.panels.iter().zip(areas.iter()).enumerate() {
            let (lo, hi) = extent(self.series.iter().flat_map(|s| s.points[k].iter().map(|p| p.1)));
            let y =
                if panel == "ri" { padded(lo.min(-0.05), hi.max(1.0), 0.05) } else { padded(lo, hi, 0.08) };
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(t0.min(0.0)..t1, y)
                .map_err(err)?;
            axes(&mut chart, &self.titles.1, &self.titles.0[k], w)?;
            // Pixels per data unit, for drawing each line simplified to within 0.4 px.
            let (px, py) = chart.plotting_area().get_pixel_range();
            let (xr, yr) = (chart.x_range(), chart.y_range());
            let sx = (px.end - px.start) as f64 / (xr.end - xr.start);
            let sy = (py.end - py.start) as f64 / (yr.end - yr.start);
            for (i, s) in self.series.iter().enumerate() {
                let c = colour(i);
                let finite: Vec<(f64, f64)> =
                    s.points[k].iter().copied().filter(|p| p.1.is_finite()).collect();
                let line = simplify(&finite, sx, sy, 0.4);
                match dash(i).pattern(w) {
                    None => chart.draw_series(LineSeries::new(line, c.stroke_width(2))).map(|_| ()),
                    Some((on, off)) => {
                        chart.draw_series(DashedLineSeries::new(line, on, off, c.stroke_width(2))).map(|_| ())
                    }
                }
                .map_err(err)?;
                if let (Some(_), Some(&(t, v))) = (s.rollover_time_s, s.points[k].last()) {
                    chart.draw_series([Cross::new((t, v), 9, c.stroke_width(3))]).map_err(err)?;
                }
            }
            if panel == "ri" {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(t0.min(0.0), 1.0), (t1, 1.0)],
                        6,
                        4,
                        BLACK.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
            }
        }
        Ok(())
    }
}

impl TimeChart {
    /// The legend's entries: each line's label, colour and stroke, and when it rolled over.
    fn legend(&self) -> Vec<(String, RGBColor, Mark)> {
        let entries = self.series.iter().enumerate().map(|(i, s)| {
            let label = match s.rollover_time_s {
                Some(t) => format!("{} — rollover at {t:.2} s (×)", s.label),
                None => s.label.clone(),
            };
            (label, colour(i), Mark::Stroke(dash(i)))
        });
        entries.collect()
    }

    /// The legend's width on an image `width_px` wide: its longest entry, at most 40 %.
    fn legend_width(&self, width_px: u32) -> u32 {
        let font_px = 15.0 * text_scale(width_px);
        let longest = self.legend().iter().map(|e| e.0.chars().count()).max().unwrap_or(0);
        let want = 50.0 + 0.56 * font_px * longest as f64;
        want.min(0.4 * f64::from(width_px)) as u32
    }
}
