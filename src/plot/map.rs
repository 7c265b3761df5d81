//! A map of a run metric (peak |RI| by default) over two swept parameters, with the
//! RI = 1 contour (where rollover begins) traced by marching squares between grid nodes.

use super::data::{self, Frame};
use super::render::{err, extent, font, series_legend, text_scale, title_font, Chart, Drawn};
use super::{check_column, input_columns, ok_rows, Loaded, Request};
use crate::plot::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A metric on a rectangular grid of two parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MapChart {
    /// Title.
    pub title: String,
    /// Horizontal parameter title.
    pub x_title: String,
    /// Vertical parameter title.
    pub y_title: String,
    /// The metric's title.
    pub z_title: String,
    /// Grid values of x, increasing.
    pub xs: Vec<f64>,
    /// Grid values of y, increasing.
    pub ys: Vec<f64>,
    /// The metric at (xs\[i\], ys\[j\]) as z\[j\]\[i\]; `None` where no run is.
    pub z: Vec<Vec<Option<f64>>>,
    /// Whether a run of cell (i, j) rolled over, as rolled\[j\]\[i\]. Such a run stopped at
    /// rollover, so its metric (a peak up to that moment) is not comparable with the
    /// others': the cell gets its own colour and stays out of the colour scale.
    pub rolled: Vec<Vec<bool>>,
    /// The colour scale's range (of the cells that did not roll over).
    pub z_range: (f64, f64),
    /// Segments of the RI = 1 contour (halfway between runs that stay up and runs that roll
    /// over), in data coordinates.
    pub contour: Vec<[(f64, f64); 2]>,
}

impl MapChart {
    /// Cells with a value.
    pub fn cells(&self) -> usize {
        self.z.iter().flatten().filter(|v| v.is_some()).count()
    }
}

/// The colour of rolled-over cells: outside the viridis scale, so it cannot be read as a
/// value of the metric.
pub const ROLLED_OVER: RGBColor = RGBColor(178, 24, 43);

/// The colour of cells without a run.
pub const NO_RUN: RGBColor = RGBColor(200, 200, 200);

/// The colour of `t` in [0, 1] on the viridis scale (five stops, linear between).
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 } * (STOPS.len() - 1) as f64;
    let k = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - k as f64;
    let mix = |a: f64, b: f64| (a + (b - a) * f).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The segments where `z` crosses `level`, by marching squares along cell edges (cells with
/// a missing corner are skipped; saddles are split one way). `interpolate`: place each
/// crossing by linear interpolation; otherwise halfway between the two nodes — for a
/// saturated field like peak |RI|, which is exactly 1 at every rollover, interpolation
/// would put the line on the rolled-over nodes, while the threshold lies between them.
pub fn contour(
    xs: &[f64],
    ys: &[f64],
    z: &[Vec<Option<f64>>],
    level: f64,
    interpolate: bool,
) -> Vec<[(f64, f64); 2]> {
    let mut out = Vec::new();
    for j in 0..ys.len().saturating_sub(1) {
        for i in 0..xs.len().saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let v: Vec<f64> = corners.iter().filter_map(|&(a, b)| z[b][a]).collect();
            if v.len() < 4 {
                continue;
            }
            let p = |k: usize| (xs[corners[k].0], ys[corners[k].1]);
            let mut crossings = Vec::new();
            for k in 0..4 {
                let (a, b) = (v[k], v[(k + 1) % 4]);
                if (a >= level) != (b >= level) {
                    let f = if interpolate { (level - a) / (b - a) } else { 0.5 };
                    let (pa, pb) = (p(k), p((k + 1) % 4));
                    crossings.push((pa.0 + f * (pb.0 - pa.0), pa.1 + f * (pb.1 - pa.1)));
                }
            }
            for pair in crossings.chunks_exact(2) {
                out.push([pair[0], pair[1]]);
            }
        }
    }
    out
}

/// Builds the map of `l`'s runs.
pub fn build(l: &Loaded, req: &Request) -> Result<MapChart> {
    let runs = l.runs(super::Kind::Map)?;
    let f = ok_rows(&runs.filter(&req.filters)?);
    if f.rows == 0 {
        return Err(Error::Chart(format!("{}: no successful run matches", l.dirs_text())));
    }
    let (x_col, y_col) = axes(&f, req, &l.swept())?;
    let metric = req.metric.clone().unwrap_or_else(|| "peak_ri".into());
    check_column(&f, &metric, "--metric")?;
    let cells = Cells::of(&f, &x_col, &y_col, &metric)?;
    let z_range = z_range(&metric, &cells);
    let contour = contour(&cells.xs, &cells.ys, &cells.ri, 1.0 - 1e-9, false);
    Ok(MapChart {
        title: title(&f, req, &metric, (&x_col, &y_col)),
        x_title: data::axis_title(&f, &x_col),
        y_title: data::axis_title(&f, &y_col),
        z_title: data::axis_title(&f, &metric),
        xs: cells.xs,
        ys: cells.ys,
        z: cells.z,
        rolled: cells.rolled,
        z_range,
        contour,
    })
}

/// The x and y columns: `--x` and `--y`, or the numeric inputs that vary most, the
/// sweep's axes `swept` (as written) before any input derived from them, such as the
/// handwheel amplitude a multiple of δ_0.3g gives.
fn axes(f: &Frame, req: &Request, swept: &[String]) -> Result<(String, String)> {
    let numeric_axes: Vec<String> = {
        let mut v: Vec<String> =
            input_columns(f).into_iter().filter(|c| f.num(c).is_ok() && f.varies(c)).collect();
        v.sort_by_key(|c| (!swept.contains(c), std::cmp::Reverse(f.distinct_text(c).len())));
        v
    };
    let pick = |given: &Option<String>, flag: &str, other: Option<&String>| -> Result<String> {
        match given {
            Some(c) => {
                check_column(f, c, flag)?;
                f.num(c)?;
                Ok(c.clone())
            }
            None => numeric_axes.iter().find(|c| Some(*c) != other).cloned().ok_or_else(|| {
                Error::Chart(format!(
                    "{}: a map needs two numeric parameters that vary (varying: {}): choose {flag}",
                    f.source,
                    numeric_axes.join(", ")
                ))
            }),
        }
    };
    let x_col = pick(&req.x, "--x", req.y.as_ref())?;
    let y_col = pick(&req.y, "--y", Some(&x_col))?;
    if x_col == y_col {
        return Err(Error::Chart(format!("--x and --y are both `{x_col}`")));
    }
    Ok((x_col, y_col))
}

/// The map's cells: the metric, peak RI and rollover at each (x, y) of the grid, each
/// `[j][i]` for (xs\[i\], ys\[j\]); runs that share a cell are reduced by the maximum.
struct Cells {
    xs: Vec<f64>,
    ys: Vec<f64>,
    z: Vec<Vec<Option<f64>>>,
    ri: Vec<Vec<Option<f64>>>,
    rolled: Vec<Vec<bool>>,
}

impl Cells {
    fn of(f: &Frame, x_col: &str, y_col: &str, metric: &str) -> Result<Cells> {
        let (xv, yv, zv) = (f.num(x_col)?, f.num(y_col)?, f.num(metric)?);
        let ri = f.num("peak_ri").ok();
        let rollover = f.col("rollover").ok().cloned();
        let grid_of = |v: &[Option<f64>]| {
            let mut g: Vec<f64> = v.iter().flatten().copied().collect();
            g.sort_by(f64::total_cmp);
            g.dedup();
            g
        };
        let (xs, ys) = (grid_of(xv), grid_of(yv));
        let mut c = Cells {
            z: vec![vec![None; xs.len()]; ys.len()],
            ri: vec![vec![None; xs.len()]; ys.len()],
            rolled: vec![vec![false; xs.len()]; ys.len()],
            xs,
            ys,
        };
        for r in 0..f.rows {
            let (Some(x), Some(y)) = (xv[r], yv[r]) else { continue };
            let i = c.xs.partition_point(|v| *v < x);
            let j = c.ys.partition_point(|v| *v < y);
            let max = |cell: &mut Option<f64>, v: Option<f64>| {
                if let Some(v) = v {
                    *cell = Some(cell.map_or(v, |c: f64| c.max(v)));
                }
            };
            max(&mut c.z[j][i], zv[r]);
            if let Some(ri) = ri {
                max(&mut c.ri[j][i], ri[r]);
            }
            if let Some(data::Col::Bool(b)) = &rollover {
                c.rolled[j][i] |= b[r] == Some(true);
            }
        }
        Ok(c)
    }
}

/// The colour scale: 0…1 for RI, else the extent of the cells that did not roll over
/// (rolled-over cells are drawn apart, out of scale).
fn z_range(metric: &str, c: &Cells) -> (f64, f64) {
    if metric == "peak_ri" {
        return (0.0, 1.0);
    }
    let standing = c.z.iter().zip(&c.rolled).flat_map(|(zr, rr)| zr.iter().zip(rr).filter(|(_, r)| !**r));
    let (lo, hi) = extent(standing.filter_map(|(v, _)| *v));
    if hi > lo {
        (lo, hi)
    } else {
        (lo - 0.5, hi + 0.5)
    }
}

/// "SWEEP: METRIC over X and Y [filters] (fixed inputs) — max over the others".
fn title(f: &Frame, req: &Request, metric: &str, (x_col, y_col): (&str, &str)) -> String {
    // Other parameters that vary are reduced by the maximum, and the title says so.
    let others = super::varying_inputs(f, &[x_col, y_col, "grid"]);
    let names = f.distinct_text("sweep").join(", ");
    let mut title = format!("{names}: {} over {} and {}", data::axis_title(f, metric), x_col, y_col);
    title.push_str(&super::filters_text(&req.filters));
    let fixed = super::fixed_description(f, &[x_col.to_string(), y_col.to_string()]);
    if !fixed.is_empty() {
        title.push_str(&format!(" ({fixed})"));
    }
    if !others.is_empty() {
        title.push_str(&format!(" — max over {}", others.join(", ")));
    }
    title
}

/// Cell edges around grid values: midpoints between neighbours, half a step outside the ends.
fn edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        let d = if v[0] != 0.0 { v[0].abs() * 0.05 } else { 0.5 };
        return vec![v[0] - d, v[0] + d];
    }
    let mut e = vec![v[0] - (v[1] - v[0]) / 2.0];
    e.extend(v.windows(2).map(|w| (w[0] + w[1]) / 2.0));
    e.push(v[v.len() - 1] + (v[v.len() - 1] - v[v.len() - 2]) / 2.0);
    e
}

impl Chart for MapChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let scale = text_scale(w);
        let font = |px: u32| font(w, px);
        let root = root.titled(&self.title, title_font(&self.title, w, 22.0)).map_err(err)?;
        let bar_w = (150.0 * scale) as u32;
        let (main, bar) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(bar_w));
        let (ex, ey) = (edges(&self.xs), edges(&self.ys));
        let mut chart = ChartBuilder::on(&main)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_title)
            .y_desc(&self.y_title)
            .label_style(font(16))
            .axis_desc_style(font(18))
            .draw()
            .map_err(err)?;
        let (lo, hi) = self.z_range;
        let cells = (0..self.ys.len()).flat_map(|j| (0..self.xs.len()).map(move |i| (i, j)));
        chart
            .draw_series(cells.map(|(i, j)| {
                let style = match self.z[j][i] {
                    _ if self.rolled[j][i] => ROLLED_OVER.filled(),
                    Some(v) => viridis((v - lo) / (hi - lo)).filled(),
                    None => NO_RUN.filled(),
                };
                Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], style)
            }))
            .map_err(err)?;
        let any_rolled = self.rolled.iter().flatten().any(|r| *r);
        let any_missing = self.z.iter().flatten().any(|v| v.is_none());
        let swatches = [
            (any_rolled, "rolled over (run stopped: not on the colour scale)", ROLLED_OVER),
            (any_missing, "no successful run", NO_RUN),
        ];
        for (_, label, colour) in swatches.into_iter().filter(|(shown, _, _)| *shown) {
            // An empty series, only for its legend entry.
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(err)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], colour.filled()));
        }
        if !self.contour.is_empty() {
            chart
                .draw_series(self.contour.iter().map(|s| PathElement::new(s.to_vec(), WHITE.stroke_width(6))))
                .map_err(err)?;
            chart
                .draw_series(self.contour.iter().map(|s| PathElement::new(s.to_vec(), BLACK.stroke_width(3))))
                .map_err(err)?
                .label("RI = 1 (rollover)")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.stroke_width(3)));
        }
        if any_rolled || any_missing || !self.contour.is_empty() {
            series_legend(&mut chart, SeriesLabelPosition::UpperLeft, w)?;
        }
        // The colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(15)
            .margin_bottom(65)
            .margin_right(10)
            .y_label_area_size(70)
            .caption(&self.z_title, font(16))
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(err)?;
        cb.configure_mesh().disable_mesh().disable_x_axis().label_style(font(14)).draw().map_err(err)?;
        let n = 100;
        cb.draw_series((0..n).map(|k| {
            let a = lo + (hi - lo) * k as f64 / n as f64;
            let b = lo + (hi - lo) * (k + 1) as f64 / n as f64;
            Rectangle::new([(0.0, a), (1.0, b)], viridis((k as f64 + 0.5) / n as f64).filled())
        }))
        .map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contour_lies_between_the_nodes_on_either_side() {
        // z = x: the level 0.5 crosses every row between x = 0 and x = 1, at 0.5.
        let xs = [0.0, 1.0, 2.0];
        let ys = [0.0, 1.0];
        let z = vec![vec![Some(0.0), Some(1.0), Some(2.0)]; 2];
        let segs = contour(&xs, &ys, &z, 0.25, true);
        assert_eq!(segs.len(), 1);
        for p in segs[0] {
            assert!((p.0 - 0.25).abs() < 1e-12);
        }
        // Halfway placement ignores the values.
        let segs = contour(&xs, &ys, &z, 0.25, false);
        assert!(segs[0].iter().all(|p| (p.0 - 0.5).abs() < 1e-12));
        // A missing corner leaves the cell out.
        let mut z2 = z.clone();
        z2[0][0] = None;
        assert!(contour(&xs, &ys, &z2, 0.25, true).is_empty());
    }

    #[test]
    fn viridis_runs_dark_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }
}
