//! The rollover envelope: a threshold (critical speed, amplitude, ...) against a parameter,
//! one line per group (manoeuvre and kinematics, vehicle, ...), with the searches that did
//! not reach the criterion within their range shown as such at the top of the range.

use super::data::{self, Frame};
use super::render::{
    axes, colour, draw_legend, err, extent, padded, text_scale, title_font, Chart, DrawError, Drawn, Mark,
};
use super::{check_column, fixed_description, input_columns, row_label, varying_inputs, Loaded, Request};
use crate::plot::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One point of a group: the parameter value and the threshold, if found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// The parameter.
    pub x: f64,
    /// The threshold; `None` when not reached within the range, or met already at its
    /// start.
    pub y: Option<f64>,
    /// Whether the criterion was met already at the start of the range (`below_range`),
    /// so that only a bound is known: the threshold is at or below the range's start.
    pub bound: bool,
}

/// One line.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// Legend entry.
    pub label: String,
    /// Points by increasing x (failed searches left out).
    pub points: Vec<Point>,
}

/// A threshold-against-parameter chart.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeChart {
    /// Title.
    pub title: String,
    /// Horizontal axis title.
    pub x_title: String,
    /// Vertical axis title.
    pub y_title: String,
    /// The lines.
    pub groups: Vec<Group>,
    /// The top of the searched range (where "not reached" is drawn).
    pub range_top: f64,
    /// The bottom of the searched range (where a bound is drawn).
    pub range_bottom: f64,
    /// The searched parameter's unit (`km/h`).
    pub unit: String,
    /// Searches that failed (not drawn).
    pub failed: usize,
}

/// The threshold column of a thresholds table (`threshold_speed_kmh`).
fn threshold_column(f: &Frame) -> Result<String> {
    f.columns
        .iter()
        .map(|(n, _)| n)
        .find(|n| n.starts_with("threshold_") && *n != "threshold_axis")
        .cloned()
        .ok_or_else(|| Error::Chart(format!("{}: no threshold_* column", f.source)))
}

/// Builds the envelope of the thresholds of `l`.
pub fn build(l: &Loaded, req: &Request) -> Result<EnvelopeChart> {
    let all = l.thresholds.as_ref().ok_or_else(|| {
        Error::Chart(format!(
            "{}: an envelope chart needs thresholds.parquet (a sweep with a [threshold] table)",
            l.dirs_text()
        ))
    })?;
    let f = all.filter(&req.filters)?;
    let (x_col, y_col) = columns(&f, req, &l.swept())?;
    let groups_by: Vec<String> = match &req.colour_by {
        Some(c) => {
            check_column(&f, c, "--colour-by")?;
            vec![c.clone()]
        }
        None => varying_inputs(&f, &[x_col.as_str()]),
    };
    let (groups, failed) = groups(&f, (&x_col, &y_col), &groups_by)?;
    if groups.is_empty() {
        return Err(Error::Chart(format!("{}: no threshold search to draw", f.source)));
    }
    let axis = y_col.strip_prefix("threshold_").unwrap_or(&y_col).to_string();
    let (range_bottom, range_top) = search_range(&f, &axis, f.num(&y_col)?);
    Ok(EnvelopeChart {
        title: title(&f, req, (&axis, &y_col), &groups_by),
        x_title: data::axis_title(&f, &x_col),
        y_title: format!("critical {}", data::titled(&axis, &data::shown_unit(&f, &y_col))),
        groups,
        range_top,
        range_bottom,
        unit: data::shown_unit(&f, &y_col),
        failed,
    })
}

/// The x column (`--x`, or the numeric input that varies most among the sweep's axes
/// `swept`, as written — never a quantity derived from them, such as the handwheel
/// amplitude a multiple of δ_0.3g gives — or among every input where no axis is known)
/// and the y column (`--y`, or the threshold).
fn columns(f: &Frame, req: &Request, swept: &[String]) -> Result<(String, String)> {
    let y_col = match &req.y {
        Some(y) => {
            check_column(f, y, "--y")?;
            y.clone()
        }
        None => threshold_column(f)?,
    };
    let x_col = match &req.x {
        Some(x) => {
            check_column(f, x, "--x")?;
            x.clone()
        }
        None => {
            let numeric = |c: &String| f.num(c).is_ok() && f.varies(c);
            let inputs = input_columns(f);
            let axes: Vec<&String> = swept.iter().filter(|c| inputs.contains(c) && numeric(c)).collect();
            let candidates: Vec<&String> =
                if axes.is_empty() { inputs.iter().filter(|c| numeric(c)).collect() } else { axes };
            // The first of the most varied, so that ties go to the axis written first.
            let most = candidates.iter().map(|c| f.distinct_text(c).len()).max();
            candidates.into_iter().find(|c| Some(f.distinct_text(c).len()) == most).cloned().ok_or_else(
                || Error::Chart(format!("{}: no numeric parameter varies: choose --x", f.source)),
            )?
        }
    };
    Ok((x_col, y_col))
}

/// One group of points per distinct value of the `groups_by` columns, sorted by x; and
/// the number of failed searches, which are not drawn.
fn groups(f: &Frame, (x_col, y_col): (&str, &str), groups_by: &[String]) -> Result<(Vec<Group>, usize)> {
    let (xs, ys) = (f.num(x_col)?, f.num(y_col)?);
    let status = |i: usize| f.text("status", i).unwrap_or_else(|| "found".into());
    let mut groups: Vec<(Vec<Option<String>>, Group)> = Vec::new();
    let mut failed = 0;
    for i in 0..f.rows {
        let st = status(i);
        let Some(x) = xs[i] else { continue };
        // Datasets written before `below_range` stored such a bound as `found`, with a note.
        let legacy_bound =
            st == "found" && f.text("message", i).is_some_and(|m| m.contains("start of the range"));
        let (y, bound) = match st.as_str() {
            "below_range" => (None, true),
            "found" if legacy_bound => (None, true),
            "found" => (ys[i], false),
            "not_reached" => (None, false),
            _ => {
                failed += 1;
                continue;
            }
        };
        let key: Vec<Option<String>> = groups_by.iter().map(|c| f.text(c, i)).collect();
        let label =
            if groups_by.is_empty() { data::axis_title(f, y_col) } else { row_label(f, groups_by, i) };
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, g)) => g.points.push(Point { x, y, bound }),
            None => groups.push((key, Group { label, points: vec![Point { x, y, bound }] })),
        }
    }
    let mut groups: Vec<Group> = groups.into_iter().map(|(_, g)| g).collect();
    for g in &mut groups {
        g.points.sort_by(|a, b| a.x.total_cmp(&b.x));
    }
    Ok((groups, failed))
}

/// The searched range of `axis` (bottom, top): the brackets' extent where stored (a
/// search below its range has only an upper end, the range's start), else that of the
/// thresholds `ys`.
fn search_range(f: &Frame, axis: &str, ys: &[Option<f64>]) -> (f64, f64) {
    let ends: Vec<f64> = [format!("bracket_lo_{axis}"), format!("bracket_hi_{axis}")]
        .iter()
        .filter_map(|c| f.num(c).ok())
        .flat_map(|v| v.iter().flatten().copied())
        .collect();
    let (bottom, top) = extent(ends);
    if bottom.is_finite() {
        (bottom, top)
    } else {
        extent(ys.iter().flatten().copied())
    }
}

/// "SWEEP: lowest AXIS with CRITERION [filters] (fixed inputs)".
fn title(f: &Frame, req: &Request, (axis, column): (&str, &str), groups_by: &[String]) -> String {
    let unit = data::shown_unit(f, column);
    let criterion = f
        .distinct_text("criterion")
        .iter()
        .map(|c| if c == "cone_strike" { "a cone strike or rollover".to_string() } else { c.clone() })
        .collect::<Vec<_>>()
        .join(", ");
    let fixed = fixed_description(f, groups_by);
    let names = f.distinct_text("sweep").join(", ");
    let mut title =
        format!("{names}: lowest {} with {}", data::titled(axis, &unit), criterion.replace('_', " "));
    title.push_str(&super::filters_text(&req.filters));
    if !fixed.is_empty() {
        title.push_str(&format!(" ({fixed})"));
    }
    title
}

impl Chart for EnvelopeChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let mut title = self.title.clone();
        if self.failed > 0 {
            title.push_str(&format!(" — {} failed searches not shown", self.failed));
        }
        let root = root.titled(&title, title_font(&title, w, 24.0)).map_err(err)?;
        let legend_w = (w as f64 * 0.26) as u32;
        let (root, legend_area) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(legend_w));
        let (x0, x1) = extent(self.groups.iter().flat_map(|g| g.points.iter().map(|p| p.x)));
        let has_bounds = self.groups.iter().any(|g| g.points.iter().any(|p| p.bound));
        let bottom = has_bounds.then_some(self.range_bottom);
        let (y0, y1) =
            extent(self.groups.iter().flat_map(|g| g.points.iter().filter_map(|p| p.y)).chain(bottom));
        let (y0, y1) = if y0.is_finite() {
            (y0, y1.max(self.range_top))
        } else {
            (self.range_top * 0.5, self.range_top)
        };
        // "Not reached" markers sit in a band above the range's top, one row per group.
        let step = (y1 - y0).max(1e-9) * 0.025;
        let y1 = y1 + step * (self.groups.len() as f64 + 0.5);
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(padded(x0, x1, 0.04), y0 - 0.06 * (y1 - y0)..y1)
            .map_err(err)?;
        axes(&mut chart, &self.x_title, &self.y_title, w)?;
        let top = self.range_top;
        // The search range's top, where "not reached" points sit: drawn only when some do.
        if self.groups.iter().any(|g| g.points.iter().any(|p| p.y.is_none() && !p.bound)) {
            chart
                .draw_series(DashedLineSeries::new(
                    [(padded(x0, x1, 0.04).start, top), (padded(x0, x1, 0.04).end, top)],
                    8,
                    5,
                    BLACK.mix(0.5).stroke_width(1),
                ))
                .map_err(err)?;
        }
        let mut any_not_reached = false;
        let mut any_bound = false;
        let mut legend = Vec::new();
        for (i, g) in self.groups.iter().enumerate() {
            let c = colour(i);
            let (bound, not_reached) = self.draw_group(&mut chart, g, c, top + step * (i as f64 + 1.0))?;
            any_bound |= bound;
            any_not_reached |= not_reached;
            legend.push((g.label.clone(), c, Mark::Line));
        }
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        if any_not_reached {
            legend.push((format!("not reached up to {}{unit}", fmt_value(top)), BLACK, Mark::Triangle));
        }
        if any_bound {
            legend.push((
                format!("below the range: ≤ {}{unit}", fmt_value(self.range_bottom)),
                BLACK,
                Mark::Bound,
            ));
        }
        draw_legend(&legend_area, &legend, 15.0 * text_scale(w))?;
        Ok(())
    }
}

impl EnvelopeChart {
    /// Draws one group: lines through neighbouring found points, a dot at each, a
    /// downward marker at the range's bottom where only a bound is known, and a triangle
    /// in the band row `not_reached_y` where the criterion was not reached. Says whether
    /// it drew bounds and not-reached markers, for the legend.
    fn draw_group<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        g: &Group,
        c: RGBColor,
        not_reached_y: f64,
    ) -> std::result::Result<(bool, bool), DrawError> {
        // Lines join neighbouring found points only: a gap is a stretch not reached, or
        // where only a bound is known.
        for run in g.points.split(|p| p.y.is_none()).filter(|r| !r.is_empty()) {
            chart
                .draw_series(LineSeries::new(
                    run.iter().map(|p| (p.x, p.y.unwrap_or(f64::NAN))),
                    c.stroke_width(2),
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(
                g.points
                    .iter()
                    .filter(|p| !p.bound)
                    .filter_map(|p| p.y.map(|y| Circle::new((p.x, y), 4, c.filled()))),
            )
            .map_err(err)?;
        let bounds: Vec<&Point> = g.points.iter().filter(|p| p.bound).collect();
        chart
            .draw_series(bounds.iter().map(|p| {
                EmptyElement::at((p.x, self.range_bottom))
                    + Polygon::new(vec![(-7, -5), (7, -5), (0, 8)], c.filled())
            }))
            .map_err(err)?;
        let missing: Vec<&Point> = g.points.iter().filter(|p| p.y.is_none() && !p.bound).collect();
        chart
            .draw_series(
                missing.iter().map(|p| TriangleMarker::new((p.x, not_reached_y), 6, c.stroke_width(2))),
            )
            .map_err(err)?;
        Ok((!bounds.is_empty(), !missing.is_empty()))
    }
}

fn fmt_value(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
