//! The chart of `rollsweep lane-change`: the track seen from above, once for the run at
//! the highest passing speed and once for the first failing speed. Each panel has the
//! gates (boundary lines, cones at their ends and middles), the driver's reference line
//! (dashed), the CG's path, the body outline every half second, and at every struck
//! boundary the body in black where it struck, with a cross on the corner that did. The lateral axis is
//! stretched to make a 3 m lane change visible over 60–110 m; the factor is on the axis
//! label, and the outlines are stretched with it.

use super::render::{colour, err, font, title_font, Chart, Drawn};
use crate::analysis::lane_change::{Drive, LaneChange};
use crate::model::course::Course;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Interval of the outlines drawn along a path (s).
const OUTLINE_EVERY_S: f64 = 0.5;

/// Cone orange.
const CONE: RGBColor = RGBColor(255, 127, 14);

/// The chart's x and y ranges (m) for `course`.
fn ranges(course: &Course) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let g = &course.gates;
    let lo = g.iter().map(|g| g.y_right_m).fold(f64::INFINITY, f64::min);
    let hi = g.iter().map(|g| g.y_left_m).fold(f64::NEG_INFINITY, f64::max);
    (-2.0..course.end_x_m() + 12.0, lo - 1.5..hi + 1.5)
}

fn column<'a>(d: &'a Drive, name: &str) -> &'a [f64] {
    d.trace.column(name).unwrap_or(&[])
}

impl LaneChange {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        drive: &Drive,
        failing: bool,
        w: u32,
    ) -> Drawn {
        let (xr, yr) = ranges(&self.course);
        let (aw, ah) = area.dim_in_pixel();
        let (left, bottom) = (70u32, 45u32);
        // Pixels per metre along and across: their ratio is the lateral stretch.
        let px_x = (aw.saturating_sub(left + 30)) as f64 / (xr.end - xr.start);
        let px_y = (ah.saturating_sub(bottom + 50)) as f64 / (yr.end - yr.start);
        let stretch = px_y / px_x;
        let verdict = if drive.lane.passed {
            "passes: no cone struck, no rollover".to_string()
        } else {
            let roll = if drive.rollover { ", ROLLS OVER" } else { "" };
            format!(
                "{} gate {} struck{roll}",
                drive.lane.cone_strikes,
                if drive.lane.cone_strikes == 1 { "boundary" } else { "boundaries" }
            )
        };
        let kmh = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2}"));
        let caption = match self.speed_program {
            "constant" => format!("{:.2} km/h: {verdict}", drive.speed_kmh),
            _ => {
                let gates: Vec<String> = drive.speed_at_gates_kmh.iter().map(|v| kmh(*v)).collect();
                let exit = kmh(drive.speed_at_exit_kmh);
                format!(
                    "{:.2} km/h entry; {} km/h at gates 1-3, {exit} km/h at the exit; {verdict}",
                    drive.speed_kmh,
                    gates.join(" / ")
                )
            }
        };
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .caption(caption, font(w, 18))
            .x_label_area_size(bottom)
            .y_label_area_size(left)
            .build_cartesian_2d(xr, yr)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("X along the track (m)")
            .y_desc(format!("Y (m), stretched x{stretch:.1}"))
            .label_style(font(w, 14))
            .axis_desc_style(font(w, 15))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()
            .map_err(err)?;
        self.draw_track(&mut chart)?;
        let c = if failing { colour(3) } else { colour(0) };
        let (x, y, yaw, t) =
            (column(drive, "x_m"), column(drive, "y_m"), column(drive, "yaw_deg"), column(drive, "t_s"));
        chart
            .draw_series(LineSeries::new(x.iter().zip(y).map(|(a, b)| (*a, *b)), c.stroke_width(2)))
            .map_err(err)?;
        let every = (OUTLINE_EVERY_S * crate::analysis::lane_change::TRACE_RATE_HZ).round() as usize;
        for i in (0..x.len().min(y.len()).min(yaw.len()).min(t.len())).step_by(every.max(1)) {
            let corners = self.outline.corners(x[i], y[i], yaw[i].to_radians());
            let ring = [corners[0], corners[1], corners[3], corners[2], corners[0]];
            chart.draw_series([PathElement::new(ring.to_vec(), c.stroke_width(1))]).map_err(err)?;
        }
        for s in &drive.strikes {
            // The body where it struck, and the corner that did.
            let [x, y, psi] = s.pose;
            let c = self.outline.corners(x, y, psi);
            let ring = [c[0], c[1], c[3], c[2], c[0]];
            chart.draw_series([PathElement::new(ring.to_vec(), BLACK.stroke_width(2))]).map_err(err)?;
            chart.draw_series([Cross::new((s.x_m, s.y_m), 9, BLACK.stroke_width(3))]).map_err(err)?;
        }
        Ok(())
    }

    /// The gates' boundaries and cones, and the reference line.
    fn draw_track<DB: DrawingBackend>(
        &self,
        chart: &mut ChartContext<
            '_,
            DB,
            Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
        >,
    ) -> Drawn {
        let grey = RGBColor(120, 120, 120);
        for g in &self.course.gates {
            for y in [g.y_left_m, g.y_right_m] {
                chart
                    .draw_series([PathElement::new(
                        vec![(g.x_start_m, y), (g.x_end_m, y)],
                        grey.stroke_width(1),
                    )])
                    .map_err(err)?;
                let mid = 0.5 * (g.x_start_m + g.x_end_m);
                chart
                    .draw_series([g.x_start_m, mid, g.x_end_m].map(|x| Circle::new((x, y), 4, CONE.filled())))
                    .map_err(err)?;
            }
        }
        let end = self.course.end_x_m() + 10.0;
        let steps = (end / 0.25) as usize;
        let line: Vec<(f64, f64)> =
            (0..=steps).map(|k| k as f64 * 0.25).map(|x| (x, self.course.reference(x).0)).collect();
        // Dashed: every other short piece.
        for piece in line.chunks(4).step_by(2) {
            chart.draw_series([PathElement::new(piece.to_vec(), grey.stroke_width(1))]).map_err(err)?;
        }
        Ok(())
    }
}

impl Chart for LaneChange {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, _) = root.dim_in_pixel();
        let title = self.title();
        let root = root.titled(&title, title_font(&title, w, 22.0)).map_err(err)?;
        let drives: Vec<(&Drive, bool)> = [(self.passing.as_ref(), false), (self.failing.as_ref(), true)]
            .into_iter()
            .filter_map(|(d, f)| d.map(|d| (d, f)))
            .collect();
        let areas = root.split_evenly((drives.len().max(1), 1));
        for ((d, failing), area) in drives.into_iter().zip(areas.iter()) {
            self.draw_panel(area, d, failing, w)?;
        }
        Ok(())
    }
}
