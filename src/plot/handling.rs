//! The chart of `rollsweep handling`: the handling diagram. Top, the understeer angle
//! δ − L/R (road wheel) against lateral acceleration — its slope is the understeer
//! gradient, zero is neutral steer; bottom, the roll angle. One line per vehicle and
//! speed, its steady limit marked (● slides, ○ spins, × tips).

use super::render::{axes, colour, err, extent, padded, series_legend, title_font, Chart, Drawn};
use crate::analysis::handling::{Handling, Limit, Point};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The handling diagrams of one or more vehicles at one or more speeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagram(pub Vec<Handling>);

type Panel = (&'static str, fn(&Point) -> f64);

const PANELS: [Panel; 2] = [
    ("understeer angle δ − L/R (deg, road wheel)", |p| p.road_wheel_deg - p.ackermann_deg),
    ("roll angle φ (deg)", |p| p.roll_deg),
];

impl Chart for Diagram {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let mut speeds: Vec<String> = Vec::new();
        for h in &self.0 {
            let s = format!("{}", h.speed_kmh);
            if !speeds.contains(&s) {
                speeds.push(s);
            }
        }
        let series_name = |h: &Handling| match speeds.len() {
            1 => h.vehicle.clone(),
            _ => format!("{} at {} km/h", h.vehicle, h.speed_kmh),
        };
        let title = format!(
            "Steady-state handling at {} km/h: every point a steady turn of the full model",
            speeds.join(", ")
        );
        let root = root.titled(&title, title_font(&title, w, 24.0)).map_err(err)?;
        let areas = root.split_evenly((PANELS.len(), 1));
        let (_, ay_max) = extent(self.0.iter().flat_map(|h| h.points.iter().map(|p| p.ay_g)));
        for (k, ((name, value), area)) in PANELS.iter().zip(areas.iter()).enumerate() {
            let (lo, hi) = extent(self.0.iter().flat_map(|h| h.points.iter().map(value)));
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(0.0..(ay_max * 1.05).max(0.1), padded(lo.min(0.0), hi, 0.08))
                .map_err(err)?;
            axes(&mut chart, "lateral acceleration a_y (g)", name, w)?;
            for (i, h) in self.0.iter().enumerate() {
                let c = colour(i);
                let lift = if h.wheel_lift_at_limit { " with a wheel lifted" } else { "" };
                let verdict = h.limited_by.name();
                chart
                    .draw_series(LineSeries::new(
                        h.points.iter().map(|p| (p.ay_g, value(p))),
                        c.stroke_width(2),
                    ))
                    .map_err(err)?
                    .label(format!(
                        "{}: K = {:.2} deg/g, {verdict} at {:.3} g{lift}",
                        series_name(h),
                        h.understeer_gradient_deg_per_g,
                        h.steady_limit_g
                    ))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
                if let Some(p) = h.points.last() {
                    let at = (p.ay_g, value(p));
                    match h.limited_by {
                        Limit::Slides => chart.draw_series([Circle::new(at, 7, c.filled())]),
                        Limit::Spins => chart.draw_series([Circle::new(at, 7, c.stroke_width(3))]),
                        Limit::Tips => chart.draw_series([Cross::new(at, 9, c.stroke_width(3))]),
                    }
                    .map_err(err)?;
                }
            }
            if k == 0 {
                chart
                    .draw_series(DashedLineSeries::new(
                        [(0.0, 0.0), (ay_max * 1.05, 0.0)],
                        6,
                        4,
                        BLACK.mix(0.6).stroke_width(1),
                    ))
                    .map_err(err)?;
                series_legend(&mut chart, SeriesLabelPosition::UpperLeft, w)?;
            }
        }
        Ok(())
    }
}
