//! The chart of `rollsweep rollover-test`: peak |RI| against entry speed for both fishhook
//! reversals, two-wheel lift (|RI| = 1) marked, with the SSF in the title.

use super::render::{colour, err, font, series_legend, title_font, Chart};
use crate::rollover_test::RolloverTest;
use plotters::coord::Shift;
use plotters::prelude::*;

impl Chart for RolloverTest {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> std::result::Result<(), String> {
        let (w, _) = root.dim_in_pixel();
        let font = |px: u32| font(w, px);
        let verdict = match self.lowest_tip_up_speed_mph {
            Some(mph) => format!("TIP-UP from {mph} mph"),
            None => "no tip-up".to_string(),
        };
        let title = format!(
            "{}: NHTSA-style fishhook, A = {:.1} δ0.3g = {:.0}° handwheel; SSF {:.3}: {verdict}",
            self.vehicle, self.amplitude_x_delta03g, self.handwheel_amplitude_deg, self.ssf
        );
        let root = root.titled(&title, title_font(&title, w, 22.0)).map_err(err)?;
        let speeds = crate::rollover_test::ENTRY_SPEEDS_MPH;
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(speeds[0] - 2.0..speeds[speeds.len() - 1] + 2.0, 0.0..1.1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("entry speed (mph)")
            .y_desc("peak |RI|")
            .label_style(font(16))
            .axis_desc_style(font(18))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(DashedLineSeries::new(
                [(speeds[0] - 2.0, 1.0), (speeds[4] + 2.0, 1.0)],
                8,
                5,
                BLACK.mix(0.6).stroke_width(1),
            ))
            .map_err(err)?;
        chart
            .draw_series([Text::new("two-wheel lift (|RI| = 1)", (speeds[0] - 1.5, 1.07), font(14))])
            .map_err(err)?;
        for (k, reversal) in ["fixed", "roll_rate"].iter().enumerate() {
            let c = colour(k);
            // The two variants side by side, so equal values stay visible.
            let dx = if k == 0 { -0.3 } else { 0.3 };
            let runs: Vec<_> =
                self.runs.iter().filter(|r| r.reversal == *reversal && r.error.is_none()).collect();
            let name =
                if *reversal == "fixed" { "fixed dwell reversal" } else { "roll-rate feedback reversal" };
            chart
                .draw_series(LineSeries::new(
                    runs.iter().map(|r| (r.speed_mph + dx, r.peak_ri)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
            chart
                .draw_series(runs.iter().map(|r| {
                    let style = if r.two_wheel_lift { c.filled() } else { c.stroke_width(2) };
                    Circle::new((r.speed_mph + dx, r.peak_ri), 7, style)
                }))
                .map_err(err)?;
            // The lift time beside each tip-up, above for one variant and below for the other.
            let dy = if k == 0 { 0.035 } else { -0.02 };
            chart
                .draw_series(runs.iter().filter_map(|r| {
                    r.two_wheel_lift_time_s.map(|t| {
                        Text::new(
                            format!("{t:.2} s"),
                            (r.speed_mph + dx - 0.6, r.peak_ri + dy),
                            font(13).into_font().color(&c),
                        )
                    })
                }))
                .map_err(err)?;
        }
        chart
            .draw_series([Text::new(
                "filled: two-wheel lift, with its time",
                (speeds[0] - 1.5, 0.06),
                font(14),
            )])
            .map_err(err)?;
        series_legend(&mut chart, SeriesLabelPosition::LowerRight, w)?;
        Ok(())
    }
}
