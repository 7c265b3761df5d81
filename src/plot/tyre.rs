//! The chart of `rollsweep tyre --chart`: the lateral force and the aligning moment
//! against slip angle, one line per load, at one inclination and pressure. Slip angles
//! beyond the file's range are shaded: the formula is saturated there (the curve is flat
//! by construction, not by measurement).

use super::render::{axes, colour, err, extent, padded, series_legend, title_font, Chart, Drawn};
use crate::analysis::tyre::{Point, TyreView};
use plotters::coord::Shift;
use plotters::prelude::*;

/// The curves of one tyre.
#[derive(Debug, Clone, PartialEq)]
pub struct Curves(pub TyreView);

type Panel = (&'static str, fn(&Point) -> f64);

const PANELS: [Panel; 2] =
    [("lateral force F_y (N)", |p| p.fy_n), ("aligning moment M_z (N·m)", |p| p.mz_nm)];

impl Chart for Curves {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let v = &self.0;
        let (w, _) = root.dim_in_pixel();
        let first = v.points.first().copied();
        let (camber, pressure) = first.map_or((0.0, 0.0), |p| (p.camber_deg, p.pressure_kpa));
        // MF 5.2 has no pressure terms: naming a pressure would suggest it mattered.
        let pressure = match v.fittyp {
            52 => "no pressure terms".to_string(),
            _ => format!("{pressure} kPa"),
        };
        let title = format!(
            "{}: MF {}.{} at inclination {camber}°, {pressure} (ISO-W signs)",
            v.file,
            v.fittyp / 10,
            v.fittyp % 10
        );
        let root = root.titled(&title, title_font(&title, w, 22.0)).map_err(err)?;
        let areas = root.split_evenly((PANELS.len(), 1));
        let (x_lo, x_hi) = extent(v.points.iter().map(|p| p.slip_deg));
        for (k, ((name, value), area)) in PANELS.iter().zip(areas.iter()).enumerate() {
            let (lo, hi) = extent(v.points.iter().map(value));
            let y = padded(lo.min(0.0), hi.max(0.0), 0.08);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(80)
                .build_cartesian_2d(x_lo..x_hi, y.clone())
                .map_err(err)?;
            axes(&mut chart, "slip angle α (deg)", name, w)?;
            if let Some([a_lo, a_hi]) = v.slip_range_deg {
                let grey = RGBColor(215, 215, 215).mix(0.6).filled();
                for (from, to) in [(x_lo, a_lo.max(x_lo)), (a_hi.min(x_hi), x_hi)] {
                    if to > from {
                        chart
                            .draw_series([Rectangle::new([(from, y.start), (to, y.end)], grey)])
                            .map_err(err)?;
                    }
                }
            }
            chart
                .draw_series(LineSeries::new([(x_lo, 0.0), (x_hi, 0.0)], BLACK.mix(0.5).stroke_width(1)))
                .map_err(err)?;
            // One line per load, in the order asked for (a load given twice is drawn once).
            let mut drawn: Vec<f64> = Vec::new();
            for at in &v.loads {
                let fz = at.fz_n;
                if drawn.contains(&fz) {
                    continue;
                }
                let c = colour(drawn.len());
                drawn.push(fz);
                let line = v.points.iter().filter(|p| p.fz_n == fz).map(|p| (p.slip_deg, value(p)));
                let series = chart.draw_series(LineSeries::new(line, c.stroke_width(2))).map_err(err)?;
                if k == 0 {
                    let (stiffness, mu) = (at.cornering_stiffness_n_per_deg, at.mu_y);
                    series
                        .label(format!("Fz = {fz:.0} N: K = {stiffness:.0} N/deg, μ_y = {mu:.3}"))
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3)));
                }
            }
            if k == 0 {
                series_legend(&mut chart, SeriesLabelPosition::UpperRight, w)?;
            }
        }
        Ok(())
    }
}
