//! The charts that fit a dataset, chosen from what it holds, drawn as SVG by the plot
//! layer and kept as text to go inline.

use super::{Dataset, Error, Result};
use crate::plot::{self, Kind, Request};
use std::path::Path;

/// One chart of the page.
pub struct Chart {
    /// The chart's title, as the plot layer gives it.
    pub title: String,
    /// The SVG document.
    pub svg: String,
    /// How to read it, in one sentence.
    pub how_to_read: &'static str,
}

/// Every chart that fits `d`.
pub fn draw(d: &Dataset) -> Result<Vec<Chart>> {
    let Some(table) = &d.table else { return Ok(Vec::new()) };
    let mut wanted: Vec<Request> = Vec::new();
    let request = |kind: Kind| Request { dirs: vec![d.dir.clone()], kind: Some(kind), ..Default::default() };
    match d.manifest.table.as_str() {
        "runs" => {
            if d.traces {
                // A large grid's runs are picked by the plot layer, which says which in the title.
                for grid in table.distinct_text("grid") {
                    wanted.push(Request { grid: Some(grid), ..request(Kind::Time) });
                }
            }
            for grid in table.distinct_text("grid") {
                if is_a_grid(table, &grid) {
                    let filters = vec![("grid".to_string(), grid)];
                    wanted.push(Request { filters, ..request(Kind::Map) });
                }
            }
        }
        "thresholds" => wanted.push(request(Kind::Envelope)),
        _ => {}
    }
    if d.sensitivity.is_some() {
        wanted.push(request(Kind::Sensitivity));
    }
    let scratch = Scratch::new()?;
    let mut charts: Vec<Chart> = wanted
        .into_iter()
        .enumerate()
        .filter_map(|(i, req)| one(req, &scratch.0.join(format!("{i}.svg"))))
        .collect::<Result<_>>()?;
    if let Some(lc) = lane_change(d, table) {
        charts.push(svg_of(&lc, &scratch.0.join("lane_change.svg"), lc.title(), LANE_CHANGE)?);
    }
    Ok(charts)
}

/// How to read the path through the cones.
const LANE_CHANGE: &str = "The track from above, for the first row's search: the path of the car at the \
    highest speed that passed and at the first that failed, with the gates, the driver's reference line, \
    the body every half second and, where it struck a cone, the body in black. The lateral axis is \
    stretched (its label says by how much).";

/// The first row's lane change of a search over closed-loop lane changes, driven again
/// with traces at the speeds the row found: `None` for other datasets, and where the spec
/// can no longer be planned here (a file it names has moved).
fn lane_change(
    d: &Dataset,
    t: &crate::plot::data::Frame,
) -> Option<crate::analysis::lane_change::LaneChange> {
    use crate::analysis::lane_change::{drives_at, Found, Options};
    use crate::analysis::threshold::Status;
    if d.manifest.table != "thresholds" || !t.text("manoeuvre", 0)?.starts_with("iso3888") {
        return None;
    }
    let m = &d.manifest;
    let (spec, inputs) = crate::sweep::parse(Path::new(&m.spec_file), &m.spec_text).ok()?;
    let plan = crate::sweep::plan::Plan::from_spec(&spec, inputs, u64::MAX).ok()?;
    let crate::sweep::plan::Study::Threshold { search, .. } = &plan.study else { return None };
    let input = plan.run(t.num("index").ok()?[0]? as u64).input.ok()?;
    let num = |c: &str| t.num(c).ok().and_then(|v| v[0]);
    let (status, passing, failing) = match t.text("status", 0)?.as_str() {
        "found" => (Status::Found, num("bracket_lo_speed_kmh"), num("bracket_hi_speed_kmh")),
        "below_range" => (Status::BelowRange, None, Some(search.lo)),
        "not_reached" => (Status::NotReached, Some(search.hi), None),
        _ => return None,
    };
    let found = Found { status, passing, failing, simulations: num("simulations").unwrap_or(0.0) as u32 };
    let vehicle =
        crate::scenario::vehicles::NamedVehicle { name: t.text("vehicle", 0)?, params: input.vehicle };
    let opts = Options {
        manoeuvre: input.manoeuvre,
        range_kmh: [search.lo, search.hi],
        tolerance_kmh: search.tolerance,
        config: input.config,
        release_at_gate_1: plan.base.manoeuvre.speed_start_s.is_none(),
    };
    drives_at(&vehicle, &opts, &found).ok()
}

/// `chart` drawn as SVG into `path` and read back.
fn svg_of<C: crate::plot::render::Chart>(
    chart: &C,
    path: &Path,
    title: String,
    how_to_read: &'static str,
) -> Result<Chart> {
    crate::plot::render::render(chart, path, (1400, 900))?;
    let svg = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    Ok(Chart { title, svg, how_to_read })
}

/// A directory of this process for the charts on their way into the page, removed when
/// the page is done.
struct Scratch(std::path::PathBuf);

impl Scratch {
    fn new() -> Result<Scratch> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static NEXT: AtomicU64 = AtomicU64::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("rollsweep-report-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| Error::Io { path: dir.clone(), source: e })?;
        Ok(Scratch(dir))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The most distinct values an axis of a map may have: more, and the rows are a sample
/// (each point its own value), not a grid.
const MAX_MAP_VALUES: usize = 200;

/// Whether `grid`'s rows vary over two inputs or more, each in few enough values to be
/// a grid's axis: what a map of it can show without gaps that are not in the data.
fn is_a_grid(table: &crate::plot::data::Frame, grid: &str) -> bool {
    let rows: Vec<usize> =
        (0..table.rows).filter(|&i| table.text("grid", i).as_deref() == Some(grid)).collect();
    let part = table.take(&rows);
    let inputs = plot::varying_inputs(&part, &["grid", "sample_block"]);
    inputs.len() >= 2 && inputs.iter().all(|c| part.distinct_text(c).len() <= MAX_MAP_VALUES)
}

/// `req` drawn into `path` and read back; `None` where the dataset cannot give that
/// chart (a grid with nothing to draw), an error where drawing or reading failed.
fn one(req: Request, path: &std::path::Path) -> Option<Result<Chart>> {
    let kind = req.kind.expect("the report names every chart's kind");
    let written = match plot::plot(&Request { out: Some(path.to_path_buf()), ..req }) {
        Ok(w) => w,
        Err(plot::Error::Chart(_)) => return None,
        Err(e) => return Some(Err(e.into())),
    };
    Some(
        std::fs::read_to_string(&written.path)
            .map(|svg| Chart { title: written.title, svg, how_to_read: how_to_read(kind) })
            .map_err(|e| Error::Io { path: written.path.clone(), source: e }),
    )
}

/// The sentence under a chart of `kind`.
fn how_to_read(kind: Kind) -> &'static str {
    match kind {
        Kind::Time | Kind::Steering => {
            "Each line is one run (of a large grid, those that rolled over, or else the three nearest to \
             it): its roll angle and roll index RI against time. |RI| = 1 means both wheels of one side \
             have lifted: the car rolls over."
        }
        Kind::Map => {
            "Each cell is one combination of the two inputs, coloured by its peak |RI| (the largest over \
             the other inputs); the black line is RI = 1, beyond which the car rolls over."
        }
        Kind::Envelope => {
            "Each line is the lowest value at which the criterion is met, against the swept input; a \
             triangle at the top means it was not met anywhere in the searched range."
        }
        Kind::Sensitivity => {
            "Each bar is a parameter's share of the metric's variance (S1 alone, ST with its \
             interactions, or Morris' mu* and sigma); the whiskers are the confidence intervals."
        }
    }
}
