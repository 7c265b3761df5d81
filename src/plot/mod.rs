//! Charts of results directories (`rollsweep plot`): time histories as in the paper's
//! Figures 4–15, the steering inputs (its Figure 3), threshold envelopes and peak-|RI| maps
//! with the RI = 1 contour. Each chart is built from the tables (pure selection in this
//! module and its chart modules) and then drawn by plotters as PNG or SVG.

pub mod data;
pub mod envelope;
pub mod error;
pub mod handling;
pub mod lane_change;
pub mod map;
pub mod render;
pub mod rollover;
pub mod sensitivity;
pub mod time;
pub mod tyre;

use data::{Dataset, Frame};
pub use error::{Error, Result};
use std::path::PathBuf;

/// Chart kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Roll angle and RI against time, one line per run (needs traces).
    Time,
    /// The steering inputs against time, one line per distinct input (needs traces).
    Steering,
    /// A threshold against a parameter, one line per group (needs thresholds.parquet).
    Envelope,
    /// A metric (peak |RI|) over two axes with the RI = 1 contour (needs runs.parquet).
    Map,
    /// Sensitivity indices per metric, S1 and ST (or μ* and σ) bars with intervals (needs
    /// sensitivity.parquet).
    Sensitivity,
}

impl Kind {
    /// The kind's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Time => "time",
            Kind::Steering => "steering",
            Kind::Envelope => "envelope",
            Kind::Map => "map",
            Kind::Sensitivity => "sensitivity",
        }
    }
}

impl crate::model::quantity::Choice for Kind {
    const ALL: &'static [Self] = &[Kind::Time, Kind::Steering, Kind::Envelope, Kind::Map, Kind::Sensitivity];
    fn name(self) -> &'static str {
        Kind::name(self)
    }
    fn doc(self) -> &'static str {
        match self {
            Kind::Time => "Roll angle and RI against time, one line per run (the paper's Figures 4–15).",
            Kind::Steering => "The steering inputs against time (the paper's Figure 3).",
            Kind::Envelope => "A threshold against a parameter, one line per group.",
            Kind::Map => "A metric (peak |RI|) over two parameters, with the RI = 1 contour.",
            Kind::Sensitivity => {
                "Sensitivity indices: S1 and ST (or Morris μ* and σ) bars with their intervals, per metric."
            }
        }
    }
}

/// What to plot, as the command line gives it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Request {
    /// Results directories (their rows are put together, with a `sweep` column).
    pub dirs: Vec<PathBuf>,
    /// The image to write (.png or .svg); default `<first dir>/plot-<kind>.png`.
    pub out: Option<PathBuf>,
    /// The chart; default from what the directories hold.
    pub kind: Option<Kind>,
    /// Horizontal axis column (envelope, map).
    pub x: Option<String>,
    /// Vertical axis column (envelope, map), or the trace columns, one panel each, comma
    /// separated (time).
    pub y: Option<String>,
    /// The column whose values make the lines (time, envelope).
    pub colour_by: Option<String>,
    /// The metric a map colours (default `peak_ri`).
    pub metric: Option<String>,
    /// Row filters `column = value`.
    pub filters: Vec<(String, String)>,
    /// The grid of a multi-grid sweep (time, steering; default the first).
    pub grid: Option<String>,
    /// Image size in pixels.
    pub size: Option<(u32, u32)>,
    /// Only these runs (by `run_id`; time and steering charts); empty: every run selected.
    pub run_ids: Vec<String>,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    /// The image.
    pub path: PathBuf,
    /// Its kind.
    pub kind: Kind,
    /// Lines or cells drawn.
    pub items: usize,
    /// The chart's title.
    pub title: String,
}

/// The datasets of a request, with their rows put together.
pub struct Loaded {
    /// The directories.
    pub datasets: Vec<Dataset>,
    /// `runs.parquet` rows of every directory that has one (`sweep` column added).
    pub runs: Option<Frame>,
    /// `thresholds.parquet` rows likewise.
    pub thresholds: Option<Frame>,
}

impl Loaded {
    /// The columns of every directory's sweep axes, as their specs write them (a column
    /// twice where two directories sweep it): what a chart puts on its axes before any
    /// quantity derived from them.
    pub fn swept(&self) -> Vec<String> {
        self.datasets.iter().flat_map(|d| d.swept.iter().cloned()).collect()
    }

    /// Opens every directory and reads its tables.
    pub fn open(dirs: &[PathBuf]) -> Result<Loaded> {
        if dirs.is_empty() {
            return Err(Error::Chart("no results directory given".into()));
        }
        let datasets = dirs.iter().map(|d| Dataset::open(d)).collect::<Result<Vec<_>>>()?;
        let mut runs: Option<Frame> = None;
        let mut thresholds: Option<Frame> = None;
        for d in &datasets {
            for (file, into) in [(&d.runs, &mut runs), (&d.thresholds, &mut thresholds)] {
                if let Some(path) = file {
                    let f = data::read(path, None)?.with_constant("sweep", &d.name);
                    match into {
                        Some(all) => all.append(f)?,
                        None => *into = Some(f),
                    }
                }
            }
        }
        Ok(Loaded { datasets, runs, thresholds })
    }

    /// Whether any directory has traces.
    pub fn has_traces(&self) -> bool {
        self.datasets.iter().any(|d| !d.traces.is_empty())
    }

    /// The runs table, or an error saying which chart kinds need it.
    pub fn runs(&self, kind: Kind) -> Result<&Frame> {
        self.runs.as_ref().ok_or_else(|| {
            Error::Chart(format!(
                "{}: a {} chart needs runs.parquet (a sweep without [threshold]); these hold only thresholds",
                self.dirs_text(),
                kind.name()
            ))
        })
    }

    /// The directories as text, for messages.
    pub fn dirs_text(&self) -> String {
        self.datasets.iter().map(|d| d.dir.display().to_string()).collect::<Vec<_>>().join(", ")
    }
}

/// The default chart for what the directories hold.
pub fn default_kind(l: &Loaded) -> Kind {
    if l.runs.is_none() {
        Kind::Envelope
    } else if l.has_traces() {
        Kind::Time
    } else {
        Kind::Map
    }
}

/// The input columns of a table: what each row was run with (everything before the first
/// result column), without bookkeeping (`run_id`, `index`).
pub fn input_columns(f: &Frame) -> Vec<String> {
    const FIRST_RESULT: [&str; 3] = ["peak_roll_deg", "threshold_axis", "parameter"];
    let mut out = Vec::new();
    for (name, _) in &f.columns {
        if FIRST_RESULT.contains(&name.as_str()) {
            break;
        }
        if !["run_id", "run_hash", "same_as", "index"].contains(&name.as_str()) {
            out.push(name.clone());
        }
    }
    // Last: the sweep explains nothing its inputs do not (see `varying_inputs`).
    if f.has("sweep") {
        out.retain(|n| n != "sweep");
        out.push("sweep".into());
    }
    out
}

/// The input columns that vary in `f`, without those another varying column determines
/// (a handwheel amplitude beside its road-wheel amplitude, an amplitude zipped with its
/// manoeuvre), except when nothing else would remain.
pub fn varying_inputs(f: &Frame, exclude: &[&str]) -> Vec<String> {
    let vary: Vec<String> = input_columns(f).into_iter().filter(|c| f.varies(c)).collect();
    let mut keep: Vec<String> = vary.iter().filter(|c| !exclude.contains(&c.as_str())).cloned().collect();
    // Later columns go first: a manoeuvre explains its zipped amplitude, not the reverse.
    for c in vary.iter().rev().filter(|c| !exclude.contains(&c.as_str())) {
        let others: Vec<&String> =
            vary.iter().filter(|o| *o != c && (keep.contains(o) || exclude.contains(&o.as_str()))).collect();
        if !others.is_empty() && determined_by(f, c, &others) {
            keep.retain(|k| k != c);
        }
    }
    keep
}

/// Whether `col` has one value for each combination of `by`.
fn determined_by(f: &Frame, col: &str, by: &[&String]) -> bool {
    let mut seen: std::collections::HashMap<Vec<Option<String>>, Option<String>> = Default::default();
    for i in 0..f.rows {
        let key: Vec<Option<String>> = by.iter().map(|b| f.text(b, i)).collect();
        let v = f.text(col, i);
        match seen.get(&key) {
            Some(prev) if *prev != v => return false,
            Some(_) => {}
            None => {
                seen.insert(key, v);
            }
        }
    }
    true
}

/// A row's label from several columns: `case 1, v = 60 km/h`.
pub fn row_label(f: &Frame, columns: &[String], i: usize) -> String {
    columns
        .iter()
        .filter_map(|c| f.text(c, i).map(|t| data::value_label(f, c, &t)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What is the same in every row, among the columns a reader cares about: `case 1, h = 550 mm above roll axis`.
pub fn fixed_description(f: &Frame, skip: &[String]) -> String {
    let wanted = ["vehicle", "manoeuvre", "kinematics", "speed_kmh", "height_m", "amplitude_deg"];
    // A closed-loop lane change has no amplitude: its driver steers.
    let closed_loop = f.distinct_text("manoeuvre").iter().all(|m| m.starts_with("iso3888"));
    wanted
        .iter()
        .filter(|c| !(closed_loop && **c == "amplitude_deg"))
        .filter(|c| f.has(c) && !skip.iter().any(|s| s == *c) && f.distinct_text(c).len() == 1)
        .filter_map(|c| f.text(c, 0).map(|t| data::value_label(f, c, &t)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// What `--where` kept, for a chart's title: " [where height_m = 0.9, …]" (empty without
/// filters), so that a chart of a slice says which slice it is.
pub fn filters_text(filters: &[(String, String)]) -> String {
    if filters.is_empty() {
        return String::new();
    }
    let parts: Vec<String> = filters.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    format!(" [where {}]", parts.join(", "))
}

/// Only the rows whose `status` is `ok` (or that have no status).
pub fn ok_rows(f: &Frame) -> Frame {
    let rows: Vec<usize> = (0..f.rows).filter(|&i| f.text("status", i).is_none_or(|s| s == "ok")).collect();
    f.take(&rows)
}

/// The image a chart goes to without `--out`: named by its kind and what it shows
/// (`plot-map-peak_ri.png`, `plot-time-roll_deg.png`), so that two charts of one
/// directory do not overwrite each other.
pub fn default_file(kind: Kind, req: &Request) -> String {
    let what = match kind {
        Kind::Map | Kind::Envelope | Kind::Sensitivity => req.metric.clone().or_else(|| req.y.clone()),
        Kind::Time | Kind::Steering => req.y.clone(),
    };
    let mut name = format!("plot-{}", kind.name());
    if let Some(w) = what {
        name.push('-');
        name.extend(w.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }));
    }
    if let Some(x) = &req.x {
        name.push_str("-vs-");
        name.extend(x.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }));
    }
    for (k, v) in &req.filters {
        name.push_str(
            &format!("-{k}_{v}").replace(|c: char| !c.is_ascii_alphanumeric() && c != '_' && c != '-', "_"),
        );
    }
    name + ".png"
}

/// Draws what `req` asks for.
pub fn plot(req: &Request) -> Result<Written> {
    if req.kind == Some(Kind::Sensitivity) {
        return plot_sensitivity(req);
    }
    let loaded = Loaded::open(&req.dirs)?;
    let kind = req.kind.unwrap_or_else(|| default_kind(&loaded));
    let out = req.out.clone().unwrap_or_else(|| req.dirs[0].join(default_file(kind, req)));
    render::Format::of(&out)?;
    let (title, items) = match kind {
        Kind::Time | Kind::Steering => {
            let chart = time::build(&loaded, req, kind == Kind::Steering)?;
            let size = req.size.unwrap_or((1200, if chart.panels.len() > 1 { 1000 } else { 700 }));
            render::render(&chart, &out, size)?;
            (chart.title.clone(), chart.series.len())
        }
        Kind::Envelope => {
            let chart = envelope::build(&loaded, req)?;
            render::render(&chart, &out, req.size.unwrap_or((1200, 800)))?;
            (chart.title.clone(), chart.groups.len())
        }
        Kind::Map => {
            let chart = map::build(&loaded, req)?;
            render::render(&chart, &out, req.size.unwrap_or((1200, 900)))?;
            (chart.title.clone(), chart.cells())
        }
        Kind::Sensitivity => unreachable!("drawn by plot_sensitivity"),
    };
    Ok(Written { path: out, kind, items, title })
}

/// The sensitivity chart of one directory (`--metric` picks one metric's panel).
fn plot_sensitivity(req: &Request) -> Result<Written> {
    let [dir] = req.dirs.as_slice() else {
        return Err(Error::Chart("a sensitivity chart is of one results directory".into()));
    };
    let name = Dataset::open(dir).map(|d| d.name).unwrap_or_else(|_| dir.display().to_string());
    let chart = sensitivity::build(dir, req.metric.as_deref(), &name)?;
    let out = req.out.clone().unwrap_or_else(|| dir.join(default_file(Kind::Sensitivity, req)));
    render::Format::of(&out)?;
    render::render(&chart, &out, req.size.unwrap_or((1200, chart.height_px())))?;
    Ok(Written { path: out, kind: Kind::Sensitivity, items: chart.bars(), title: chart.title.clone() })
}

/// Checks that `column` exists in `f`, naming the allowed columns if not.
pub fn check_column(f: &Frame, column: &str, what: &str) -> Result<()> {
    if f.has(column) {
        Ok(())
    } else {
        let names: Vec<&str> = f.columns.iter().map(|(n, _)| n.as_str()).collect();
        Err(Error::Chart(format!(
            "{what} `{column}` is not a column of {} (columns: {})",
            f.source,
            names.join(", ")
        )))
    }
}
