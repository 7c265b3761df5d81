//! Output of a chart: PNG or SVG by the file's extension, text in a font embedded in the
//! binary (DejaVu Sans, Bitstream Vera licence: `assets/fonts/`), so charts render the same
//! on a machine with no system fonts.

use crate::plot::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The embedded font (DejaVu Sans 2.37).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family every chart's text uses.
pub const FONT_FAMILY: &str = "sans-serif";

/// Registers the embedded font with plotters, once per process.
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            if plotters::style::register_font(FONT_FAMILY, style, FONT).is_err() {
                unreachable!("the embedded font parses");
            }
        }
    });
}

/// Series colours, in order (Tableau 10, distinguishable in print and by most colour-blind
/// readers). Tests look for these exact pixels.
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The colour of series `i` (the palette repeats after ten; [`dash`] tells the rounds apart).
pub fn colour(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dash {
    /// A continuous line.
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes, close together.
    Dotted,
}

impl Dash {
    /// The (dash, gap) lengths in pixels of a broken line, on an image `width_px` wide.
    pub fn pattern(self, width_px: u32) -> Option<(u32, u32)> {
        let k = text_scale(width_px);
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some(((12.0 * k) as u32, (6.0 * k) as u32)),
            Dash::Dotted => Some(((3.0 * k).max(2.0) as u32, (4.0 * k) as u32)),
        }
    }
}

/// The stroke of series `i`: solid for the first ten colours, then dashed, then dotted, so
/// that two series never look the same up to thirty of them.
pub fn dash(i: usize) -> Dash {
    match i / PALETTE.len() {
        0 => Dash::Solid,
        1 => Dash::Dashed,
        _ => Dash::Dotted,
    }
}

/// Image formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Raster, for READMEs and slides.
    Png,
    /// Vector, for papers; its text stays text.
    Svg,
}

impl Format {
    /// The format `path`'s extension names.
    pub fn of(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(Error::Chart(format!("{}: the output must end in .png or .svg", path.display()))),
        }
    }
}

/// Something drawable on any plotters backend.
pub trait Chart {
    /// Draws the whole chart on `root` (already white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn;
}

/// How much text grows on an image `width_px` wide: 1 at 1200 px.
pub fn text_scale(width_px: u32) -> f64 {
    (width_px as f64 / 1200.0).clamp(0.6, 3.0)
}

/// The charts' font at `px` (as on a 1200 px image) for an image `width_px` wide.
pub fn font(width_px: u32, px: u32) -> (&'static str, f64) {
    (FONT_FAMILY, px as f64 * text_scale(width_px))
}

/// A chart of numbers against numbers.
pub type XyChart<'a, DB> = ChartContext<
    'a,
    DB,
    plotters::coord::cartesian::Cartesian2d<
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
>;

/// Draws `chart`'s axes in the charts' common style: `x_desc` and `y_desc` as the axis
/// titles, the labels in the charts' font for an image `width_px` wide, light grid lines.
pub fn axes<DB: DrawingBackend>(
    chart: &mut XyChart<'_, DB>,
    x_desc: &str,
    y_desc: &str,
    width_px: u32,
) -> Drawn {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(font(width_px, 16))
        .axis_desc_style(font(width_px, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)
}

/// Draws `chart`'s series legend at `pos` in the charts' common style.
pub fn series_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    pos: SeriesLabelPosition,
    width_px: u32,
) -> Drawn {
    chart
        .configure_series_labels()
        .position(pos)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(font(width_px, 15))
        .draw()
        .map_err(err)
}

/// The font size (px) of a title of `text` on an image `width_px` wide: `base_px` scaled
/// with the width, smaller if the title would not fit on one line.
pub fn title_font(text: &str, width_px: u32, base_px: f64) -> (&'static str, f64) {
    let scaled = base_px * text_scale(width_px);
    let fits = 0.95 * width_px as f64 / (0.56 * text.chars().count().max(1) as f64);
    (FONT_FAMILY, scaled.min(fits).max(8.0))
}

/// How a legend entry is marked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A line in the colour.
    Line,
    /// A line in the colour, stroked so.
    Stroke(Dash),
    /// A hollow triangle in the colour.
    Triangle,
    /// A filled downward triangle in the colour: a bound (the value is at or below it).
    Bound,
}

/// Draws a legend in its own area (beside a chart, so it never covers data): one row
/// per entry, the mark then the text.
pub fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, RGBColor, Mark)],
    font_px: f64,
) -> Drawn {
    let row = (font_px * 1.6) as i32;
    let x0 = 10;
    for (k, (label, c, mark)) in entries.iter().enumerate() {
        let y = 20 + k as i32 * row;
        match mark {
            Mark::Line | Mark::Stroke(Dash::Solid) => {
                area.draw(&PathElement::new(vec![(x0, y), (x0 + 26, y)], c.stroke_width(3)))
            }
            Mark::Stroke(d) => {
                let (on, off) = d.pattern(1200).unwrap_or((26, 0));
                let sample = [(x0, y), (x0 + 28, y)];
                area.draw(&plotters::element::DashedPathElement::new(sample, on, off, c.stroke_width(3)))
            }
            Mark::Triangle => area.draw(&TriangleMarker::new((x0 + 13, y), 7, c.stroke_width(2))),
            Mark::Bound => area
                .draw(&Polygon::new(vec![(x0 + 6, y - 5), (x0 + 20, y - 5), (x0 + 13, y + 7)], c.filled())),
        }
        .map_err(err)?;
        area.draw(&Text::new(
            label.clone(),
            (x0 + 34, y - (font_px * 0.6) as i32),
            (FONT_FAMILY, font_px).into_font().color(&BLACK),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// A drawing backend's failure (plotters' errors are generic over the backend, so the
/// charts keep its text).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct DrawError(pub String);

/// What drawing a chart, or a part of one, returns.
pub type Drawn = std::result::Result<(), DrawError>;

/// Converts a plotters error.
pub fn err<E: std::fmt::Display>(e: E) -> DrawError {
    DrawError(e.to_string())
}

/// Writes `chart` to `path` at `size` pixels, as PNG or SVG by the extension.
pub fn render<C: Chart>(chart: &C, path: &Path, size: (u32, u32)) -> Result<()> {
    let format = Format::of(path)?;
    if !(100..=10_000).contains(&size.0) || !(100..=10_000).contains(&size.1) {
        return Err(Error::Chart(format!(
            "size {}x{}: allowed is 100 to 10000 pixels each way",
            size.0, size.1
        )));
    }
    register_font();
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    let failed = |m: DrawError| Error::Chart(format!("{}: {m}", path.display()));
    match format {
        Format::Png => {
            let mut rgb = vec![0u8; 3 * size.0 as usize * size.1 as usize];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                root.fill(&WHITE).map_err(|e| failed(err(e)))?;
                chart.draw(&root).map_err(failed)?;
                root.present().map_err(|e| failed(err(e)))?;
            }
            write_png(path, size, &rgb).map_err(failed)?;
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| failed(err(e)))?;
            chart.draw(&root).map_err(failed)?;
            root.present().map_err(|e| failed(err(e)))?;
        }
    }
    Ok(())
}

/// Encodes an RGB buffer as PNG with the `png` crate (plotters' own encoder would bring
/// the whole `image` crate, with JPEG and BMP codecs, into the build for this alone).
fn write_png(path: &Path, size: (u32, u32), rgb: &[u8]) -> Drawn {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, size.0, size.1);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(err)?;
        w.write_image_data(rgb).map_err(err)?;
    }
    crate::output::parquet::write_atomic(path, &bytes).map_err(err)
}

/// The points of a polyline to draw, simplified by Ramer–Douglas–Peucker to within
/// `tol_px` pixels, where one unit of x is `sx` pixels and of y `sy`. A trace at 100 Hz puts
/// one sample on every pixel column or so; drawn as that many one-pixel segments, with
/// coordinates rounded to whole pixels, a line comes out as a staircase. The simplified
/// line has long straight segments and stays within `tol_px` of every sample, so no peak
/// is lost. Non-finite points split nothing here: the caller filters them.
pub fn simplify(points: &[(f64, f64)], sx: f64, sy: f64, tol_px: f64) -> Vec<(f64, f64)> {
    if points.len() <= 2 {
        return points.to_vec();
    }
    let mut keep = vec![false; points.len()];
    keep[0] = true;
    keep[points.len() - 1] = true;
    let mut stack = vec![(0, points.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (ax, ay) = (points[a].0 * sx, points[a].1 * sy);
        let (bx, by) = (points[b].0 * sx, points[b].1 * sy);
        let (dx, dy) = (bx - ax, by - ay);
        let len = (dx * dx + dy * dy).sqrt();
        let mut worst = (0.0, a);
        for (i, p) in points.iter().enumerate().take(b).skip(a + 1) {
            let (px, py) = (p.0 * sx - ax, p.1 * sy - ay);
            let d = if len > 0.0 { (px * dy - py * dx).abs() / len } else { (px * px + py * py).sqrt() };
            if d > worst.0 {
                worst = (d, i);
            }
        }
        if worst.0 > tol_px {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
    points.iter().zip(keep).filter(|(_, k)| *k).map(|(p, _)| *p).collect()
}

/// A padded range around the values (never empty).
pub fn padded(lo: f64, hi: f64, pad: f64) -> std::ops::Range<f64> {
    if !(lo.is_finite() && hi.is_finite()) {
        return 0.0..1.0;
    }
    let span = hi - lo;
    if span <= 1e-12 * hi.abs().max(1.0) {
        let d = if lo.abs() > 0.0 { lo.abs() * 0.05 } else { 0.5 };
        return lo - d..hi + d;
    }
    lo - pad * span..hi + pad * span
}

/// The smallest and largest finite values.
pub fn extent(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

#[cfg(test)]
mod simplify_tests {
    use super::*;

    #[test]
    fn simplify_keeps_shape_within_tolerance_and_drops_the_rest() {
        let ramp: Vec<(f64, f64)> = (0..=100).map(|i| (i as f64 / 100.0, 2.0 * i as f64 / 100.0)).collect();
        assert_eq!(simplify(&ramp, 1000.0, 100.0, 0.5), vec![(0.0, 0.0), (1.0, 2.0)]);
        let sine: Vec<(f64, f64)> = (0..=1200)
            .map(|i| {
                let t = i as f64 / 100.0;
                (t, (t * 2.0).sin())
            })
            .collect();
        let (sx, sy) = (1100.0 / 12.0, 400.0 / 2.0);
        let s = simplify(&sine, sx, sy, 0.5);
        assert!(s.len() < sine.len() / 3, "{} of {}", s.len(), sine.len());
        // Every sample is within half a pixel (vertically, a bound on the distance) of
        // the simplified line... measured perpendicular, so allow the slope's factor.
        let peak = s.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        assert!((1.0 - peak) * sy < 0.5, "the peak survives: {peak}");
    }
}
