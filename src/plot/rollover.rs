//! The chart of `rollsweep rollover-test`, at the test's nominal entry speeds: the peak
//! roll angle of each run (filled where both wheels of a side lifted), and below it the
//! time of that two-wheel lift, for both fishhook reversals. Peak |RI| is not drawn: every
//! tip-up has |RI| = 1, so it could not tell the runs apart.

use super::render::{colour, err, extent, font, padded, series_legend, title_font, Chart, Drawn};
use crate::analysis::rollover_test::{RolloverTest, TestRun, ENTRY_SPEEDS_MPH};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The two reversals: as stored, and as the legend names them.
const REVERSALS: [(&str, &str); 2] =
    [("fixed", "fixed dwell reversal (circles)"), ("roll_rate", "roll-rate feedback reversal (triangles)")];

/// The roll-rate feedback runs' mark, in pixels around the point (a triangle, where the
/// fixed dwell has circles, so equal values of the two stay visible at one speed).
const TRIANGLE: [(i32, i32); 3] = [(0, -8), (7, 5), (-7, 5)];

fn runs_of<'a>(t: &'a RolloverTest, reversal: &str) -> Vec<&'a TestRun> {
    t.runs.iter().filter(|r| r.reversal == reversal && r.error.is_none()).collect()
}

/// The x range: the nominal speeds with a margin.
fn speed_range() -> std::ops::Range<f64> {
    ENTRY_SPEEDS_MPH[0] - 1.5..ENTRY_SPEEDS_MPH[ENTRY_SPEEDS_MPH.len() - 1] + 1.5
}

impl RolloverTest {
    fn title(&self) -> String {
        let verdict = match self.lowest_tip_up_speed_mph {
            Some(mph) => format!("TIP-UP from {mph} mph"),
            None => "no tip-up".to_string(),
        };
        format!(
            "{}: NHTSA-style fishhook, A = {:.1} δ0.3g = {:.0}° handwheel; SSF {:.3}: {verdict}",
            self.vehicle, self.amplitude_x_delta03g, self.handwheel_amplitude_deg, self.ssf
        )
    }

    /// Peak roll angle against entry speed, filled at a tip-up.
    fn draw_roll<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, w: u32) -> Drawn {
        let (lo, hi) = extent(self.runs.iter().filter(|r| r.error.is_none()).map(|r| r.peak_roll_deg));
        // Room below the points for the legend.
        let span = (hi - lo).max(0.5);
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(80)
            .build_cartesian_2d(speed_range(), lo - 0.9 * span..hi + 0.15 * span)
            .map_err(err)?;
        chart
            .configure_mesh()
            .y_desc("peak roll angle |φ| (deg)")
            .label_style(font(w, 16))
            .axis_desc_style(font(w, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, (reversal, name)) in REVERSALS.iter().enumerate() {
            let c = colour(k);
            let runs = runs_of(self, reversal);
            chart
                .draw_series(LineSeries::new(
                    runs.iter().map(|r| (r.speed_mph, r.peak_roll_deg)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(*name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
            for r in runs {
                let style = if r.two_wheel_lift { c.filled() } else { c.stroke_width(2) };
                let at = (r.speed_mph, r.peak_roll_deg);
                if k == 0 {
                    chart.draw_series([Circle::new(at, 9, style)]).map_err(err)?;
                } else if r.two_wheel_lift {
                    chart
                        .draw_series([EmptyElement::at(at) + Polygon::new(TRIANGLE.to_vec(), c.filled())])
                        .map_err(err)?;
                } else {
                    let outline = [TRIANGLE[0], TRIANGLE[1], TRIANGLE[2], TRIANGLE[0]];
                    chart
                        .draw_series([
                            EmptyElement::at(at) + PathElement::new(outline.to_vec(), c.stroke_width(2))
                        ])
                        .map_err(err)?;
                }
            }
        }
        for (text, filled) in
            [("filled: two-wheel lift (tip-up)", true), ("hollow: no two-wheel lift", false)]
        {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(err)?
                .label(text)
                .legend(move |(x, y)| {
                    let style = if filled { BLACK.filled() } else { BLACK.stroke_width(2) };
                    Circle::new((x + 12, y), 6, style)
                });
        }
        series_legend(&mut chart, SeriesLabelPosition::LowerRight, w)
    }

    /// Time of the two-wheel lift against entry speed ("none" where the car stayed up).
    fn draw_lift<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, w: u32) -> Drawn {
        let times: Vec<f64> = self.runs.iter().filter_map(|r| r.two_wheel_lift_time_s).collect();
        let (lo, hi) = if times.is_empty() { (0.0, 1.0) } else { extent(times.iter().copied()) };
        let y = padded(lo, hi, 0.15);
        let mut chart = ChartBuilder::on(area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(speed_range(), y.clone())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("entry speed (mph): the test's nominal 35, 40, 45, 47.5 and 50")
            .y_desc("two-wheel lift at (s)")
            .x_label_formatter(&|v| format!("{v}"))
            .label_style(font(w, 16))
            .axis_desc_style(font(w, 18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, (reversal, _)) in REVERSALS.iter().enumerate() {
            let c = colour(k);
            for r in runs_of(self, reversal) {
                match r.two_wheel_lift_time_s {
                    Some(t) if k == 0 => chart.draw_series([Circle::new((r.speed_mph, t), 9, c.filled())]),
                    Some(t) => {
                        chart
                            .draw_series([EmptyElement::at((r.speed_mph, t))
                                + Polygon::new(TRIANGLE.to_vec(), c.filled())])
                    }
                    None => chart.draw_series([Text::new(
                        "none",
                        (r.speed_mph - 0.4, y.start + (0.06 + 0.08 * k as f64) * (y.end - y.start)),
                        font(w, 13).into_font().color(&c),
                    )]),
                }
                .map_err(err)?;
            }
        }
        Ok(())
    }
}

impl Chart for RolloverTest {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (w, h) = root.dim_in_pixel();
        let title = self.title();
        let root = root.titled(&title, title_font(&title, w, 22.0)).map_err(err)?;
        let (upper, lower) = root.split_vertically(h * 55 / 100);
        self.draw_roll(&upper, w)?;
        self.draw_lift(&lower, w)
    }
}
