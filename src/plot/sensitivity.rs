//! The chart of `sensitivity.parquet`: one panel per metric, a horizontal bar per
//! parameter, largest total effect on top. Sobol' panels draw S1 (alone, dark) and ST
//! (with interactions, light) with their confidence intervals as whiskers, on an axis
//! that always includes 0 and 1, so a small index looks small; Morris panels draw μ*
//! with its interval, and σ beside it. The title says how many samples, the confidence
//! level, and how many searches were censored at their bound.

use super::data::{read, Frame};
use super::render::{colour, err, font, title_font, Chart, Drawn};
use super::{Error, Result};
use plotters::coord::ranged1d::SegmentedCoord;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Values across, a segment per parameter down.
type Rows = Cartesian2d<
    plotters::coord::types::RangedCoordf64,
    SegmentedCoord<plotters::coord::types::RangedCoordusize>,
>;

/// One parameter's bars: (value, half-width) of the first and second bar.
#[derive(Debug, Clone, PartialEq)]
struct Bar {
    parameter: String,
    first: (f64, f64),
    second: (f64, f64),
}

/// One metric's panel.
#[derive(Debug, Clone, PartialEq)]
struct Panel {
    metric: String,
    unit: String,
    morris: bool,
    runs: u64,
    censored: u64,
    /// Of `censored`, the searches below their range (0 in files written before the
    /// column).
    censored_below: u64,
    bars: Vec<Bar>,
}

/// The chart.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityChart {
    /// Title.
    pub title: String,
    panels: Vec<Panel>,
}

impl SensitivityChart {
    /// Number of bars drawn.
    pub fn bars(&self) -> usize {
        self.panels.iter().map(|p| 2 * p.bars.len()).sum()
    }

    /// The image height that gives each parameter's pair of bars about 56 pixels.
    pub fn height_px(&self) -> u32 {
        80 + self.panels.iter().map(|p| 110 + 56 * p.bars.len() as u32).sum::<u32>()
    }
}

/// The chart of `dir/sensitivity.parquet`, for the metrics in `only` (all if empty).
pub fn build(dir: &Path, only: Option<&str>, sweep: &str) -> Result<SensitivityChart> {
    let path = dir.join("sensitivity.parquet");
    if !path.is_file() {
        return Err(Error::Chart(format!(
            "{}: no sensitivity.parquet: run `rollsweep sensitivity {}` first (a sampled sweep with method saltelli or morris)",
            dir.display(),
            dir.display()
        )));
    }
    let f = read(&path, None)?;
    let mut metrics = f.distinct_text("metric");
    if let Some(m) = only {
        if !metrics.iter().any(|x| x == m) {
            return Err(Error::Chart(format!(
                "{}: no indices of `{m}` (metrics: {})",
                path.display(),
                metrics.join(", ")
            )));
        }
        metrics.retain(|x| x == m);
    }
    let panels = metrics.iter().map(|m| panel(&f, m)).collect::<Result<Vec<_>>>()?;
    let p = &panels[0];
    let what = if p.morris { "Morris screening" } else { "Sobol' indices" };
    let conf = read_confidence(&path).map_or(String::new(), |c| format!(", {} % intervals", c * 100.0));
    let title = format!("{sweep}: {what} from {} samples{conf}", p.runs);
    Ok(SensitivityChart { title, panels })
}

fn read_confidence(path: &Path) -> Option<f64> {
    let (_, _, kv) = crate::output::parquet::read_file(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(kv.get("rollsweep.sensitivity")?).ok()?;
    v["confidence"].as_f64()
}

fn panel(f: &Frame, metric: &str) -> Result<Panel> {
    let rows: Vec<usize> = (0..f.rows)
        .filter(|&i| f.text("metric", i).as_deref() == Some(metric) && f.text("parameter_2", i).is_none())
        .collect();
    let num = |c: &str, i: usize| f.num(c).map(|v| v[i].unwrap_or(f64::NAN));
    let morris = f.text("method", rows[0]).as_deref() == Some("morris");
    let (a, b) = if morris {
        (("mu_star", "mu_star_conf"), ("sigma", ""))
    } else {
        (("s1", "s1_conf"), ("st", "st_conf"))
    };
    let mut bars = Vec::new();
    for &i in &rows {
        let conf = |c: &str| if c.is_empty() { Ok(0.0) } else { num(c, i) };
        bars.push(Bar {
            parameter: f.text("parameter", i).unwrap_or_default(),
            first: (num(a.0, i)?, conf(a.1)?),
            second: (num(b.0, i)?, conf(b.1)?),
        });
    }
    // Largest total effect (ST, or μ*) on top: drawn last, at the highest row.
    let key = |b: &Bar| if morris { b.first.0 } else { b.second.0 };
    bars.sort_by(|x, y| key(x).total_cmp(&key(y)));
    Ok(Panel {
        metric: metric.to_string(),
        unit: f.text("metric_unit", rows[0]).unwrap_or_default(),
        morris,
        runs: num("runs", rows[0])? as u64,
        censored: num("censored", rows[0])? as u64,
        censored_below: num("censored_below_range", rows[0]).unwrap_or(0.0) as u64,
        bars,
    })
}

impl Panel {
    /// The x range: Sobol' indices on at least [0, 1] (wider only where an estimate or
    /// its interval lies outside), Morris from 0.
    fn x_range(&self) -> std::ops::Range<f64> {
        let ends = self
            .bars
            .iter()
            .flat_map(|b| [b.first.0 - b.first.1, b.first.0 + b.first.1, b.second.0 + b.second.1]);
        let (lo, hi) = ends.fold((0.0f64, 0.0f64), |(l, h), x| (l.min(x), h.max(x)));
        if self.morris {
            0.0..hi * 1.08
        } else {
            lo.min(0.0) - 0.02..hi.max(1.0) + 0.02
        }
    }

    fn caption(&self) -> String {
        let unit = if self.unit.is_empty() || self.unit == "1" {
            String::new()
        } else {
            format!(" ({})", self.unit)
        };
        let censored = match (self.censored, self.censored_below) {
            (0, _) => String::new(),
            (n, 0) => format!("; {n} of {} censored at the range's top", self.runs),
            (n, b) if b == n => format!("; {n} of {} censored at the range's bottom", self.runs),
            (n, b) => {
                format!("; {n} of {} censored: {} at the range's top, {b} at its bottom", self.runs, n - b)
            }
        };
        format!("{}{unit}{censored}", self.metric)
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, w: u32) -> Drawn {
        let n = self.bars.len();
        let names: Vec<String> = self.bars.iter().map(|b| b.parameter.clone()).collect();
        let mut chart = ChartBuilder::on(area)
            .caption(self.caption(), font(w, 18))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(w / 4)
            .build_cartesian_2d(self.x_range(), (0..n - 1).into_segmented())
            .map_err(err)?;
        let x_desc = if self.morris {
            "μ* (dark, with interval) and σ (light): change of the metric per step Δ of the scaled parameter"
        } else {
            "S1: alone (dark)   ST: with interactions (light); whiskers: confidence interval"
        };
        chart
            .configure_mesh()
            .disable_y_mesh()
            .x_desc(x_desc)
            .y_labels(n)
            .y_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => names.get(*i).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .label_style(font(w, 15))
            .axis_desc_style(font(w, 16))
            .x_labels(12)
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()
            .map_err(err)?;
        let (dark, light) = (colour(0), colour(0).mix(0.35));
        for (i, b) in self.bars.iter().enumerate() {
            let bar = |v: f64, upper: bool, style: ShapeStyle| {
                let (y0, y1) = if upper {
                    (SegmentValue::CenterOf(i), SegmentValue::Exact(i + 1))
                } else {
                    (SegmentValue::Exact(i), SegmentValue::CenterOf(i))
                };
                let mut r = Rectangle::new([(0.0, y0), (v, y1)], style);
                r.set_margin(if upper { 3 } else { 1 }, if upper { 1 } else { 3 }, 0, 0);
                r
            };
            // The first bar (S1 or μ*) in the upper half, the second below it.
            chart
                .draw_series([bar(b.first.0, true, dark.filled()), bar(b.second.0, false, light.filled())])
                .map_err(err)?;
            for (value, half, upper) in [(b.first.0, b.first.1, true), (b.second.0, b.second.1, false)] {
                if half > 0.0 {
                    self.whisker(&mut chart, i, value, half, upper)?;
                }
            }
        }
        Ok(())
    }

    /// An interval value ± half as a horizontal line with end ticks, across the middle of
    /// its half of row `i`.
    fn whisker<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<DB, Rows>,
        i: usize,
        value: f64,
        half: f64,
        upper: bool,
    ) -> Drawn {
        let row = chart.backend_coord(&(0.0, SegmentValue::Exact(i))).1
            - chart.backend_coord(&(0.0, SegmentValue::Exact(i + 1))).1;
        let dy = if upper { -row / 4 } else { row / 4 };
        let (x0, x1) = (
            chart.backend_coord(&(value - half, SegmentValue::CenterOf(i))).0,
            chart.backend_coord(&(value + half, SegmentValue::CenterOf(i))).0,
        );
        let style = BLACK.stroke_width(2);
        let tick = (row / 6).max(3);
        chart
            .draw_series([EmptyElement::at((value - half, SegmentValue::CenterOf(i)))
                + PathElement::new(vec![(0, dy), (x1 - x0, dy)], style)
                + PathElement::new(vec![(0, dy - tick), (0, dy + tick)], style)
                + PathElement::new(vec![(x1 - x0, dy - tick), (x1 - x0, dy + tick)], style)])
            .map_err(err)?;
        Ok(())
    }
}

impl Chart for SensitivityChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let root = root.titled(&self.title, title_font(&self.title, w, 22.0)).map_err(err)?;
        let areas = root.split_evenly((self.panels.len(), 1));
        for (p, area) in self.panels.iter().zip(&areas) {
            p.draw(area, w)?;
        }
        Ok(())
    }
}
