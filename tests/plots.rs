//! Guards `rollsweep plot` (and the rollover-test and handling charts): every chart kind as PNG and SVG
//! from small results directories — the PNG has the requested size, lines in the series
//! colours inside the plot area and text pixels; the SVG carries the axis labels and legend
//! entries — and bad inputs get errors that say what is wrong.

use rollsweep::plot::render::PALETTE;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn run_ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{:?}: {}", cmd, String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn run_err(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(!out.status.success(), "{cmd:?} succeeded");
    String::from_utf8(out.stderr).unwrap()
}

/// Three small results directories, made once: a speed sweep with traces (case 2 at
/// h = 0.9 m rolls over at the top speed), a speed × height grid without traces, and a
/// threshold envelope whose lowest heights do not reach rollover.
struct Fixture {
    _dir: tempfile::TempDir,
    traces: PathBuf,
    grid: PathBuf,
    envelope: PathBuf,
    root: PathBuf,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let specs = [
            (
                "traces",
                r#"name = "traces"
[vehicle]
height_m = 0.9
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[trace]
enabled = true
rate_hz = 50
[[axis]]
param = "speed_kmh"
values = [60, 70, 85]
"#,
            ),
            (
                "grid",
                r#"name = "grid"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[[axis]]
param = "speed_kmh"
values = [50, 70, 90, 110]
[[axis]]
param = "height_m"
values = [0.6, 0.75, 0.9, 1.05]
"#,
            ),
            (
                "envelope",
                r#"name = "envelope"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[threshold]
axis = "speed_kmh"
range = [40, 150]
tolerance = 1
criterion = "rollover"
[[axis]]
param = "kinematics"
values = ["body", "paper"]
[[axis]]
param = "height_m"
values = [0.6, 0.9, 1.1]
"#,
            ),
        ];
        for (name, text) in specs {
            let spec = root.join(format!("{name}.toml"));
            std::fs::write(&spec, text).unwrap();
            run_ok(bin().arg("sweep").arg(&spec).arg("--out").arg(root.join(name)).arg("--quiet"));
        }
        Fixture {
            traces: root.join("traces"),
            grid: root.join("grid"),
            envelope: root.join("envelope"),
            root,
            _dir: dir,
        }
    })
}

/// Decoded RGB pixels of a PNG with its size.
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{}", path.display());
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// How many pixels inside the central region (10 %–90 % each way) have colour `c`.
fn count_colour(img: &(u32, u32, Vec<u8>), c: (u8, u8, u8)) -> usize {
    let (w, h, px) = img;
    let mut n = 0;
    for y in h / 10..h * 9 / 10 {
        for x in w / 10..w * 9 / 10 {
            let i = ((y * w + x) * 3) as usize;
            if (px[i], px[i + 1], px[i + 2]) == c {
                n += 1;
            }
        }
    }
    n
}

/// Dark pixels (text and axes) in the top 6 % of the image, where the title is.
fn title_pixels(img: &(u32, u32, Vec<u8>)) -> usize {
    let (w, h, px) = img;
    (0..h * 6 / 100)
        .flat_map(|y| (0..*w).map(move |x| ((y * w + x) * 3) as usize))
        .filter(|&i| px[i] < 100 && px[i + 1] < 100 && px[i + 2] < 100)
        .count()
}

fn plot(dir: &Path, out: &Path, args: &[&str]) -> String {
    run_ok(bin().arg("plot").arg(dir).arg("--out").arg(out).args(args))
}

#[test]
fn time_histories_have_lines_legends_and_rollover_marks() {
    let f = fixture();
    let png = f.root.join("time.png");
    let text = plot(&f.traces, &png, &["--kind", "time", "--width", "900", "--height", "700"]);
    assert!(text.contains("time chart, 3"), "{text}");
    let img = decode(&png);
    assert_eq!((img.0, img.1), (900, 700));
    for c in &PALETTE[..3] {
        assert!(count_colour(&img, *c) > 200, "series colour {c:?} missing");
    }
    assert_eq!(count_colour(&img, PALETTE[3]), 0, "only three runs");
    assert!(title_pixels(&img) > 200, "no title text");
    let svg = f.root.join("time.svg");
    plot(&f.traces, &svg, &["--kind", "time"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "time (s)",
        "roll angle φ (deg)",
        "RI",
        "v = 60 km/h",
        "v = 85 km/h",
        "rollover",
        "h = 900 mm above roll axis",
    ] {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
    // The default kind with traces is the time history; --y picks other trace columns.
    let out = plot(&f.traces, &f.root.join("ay.svg"), &["--y", "ay_g,yaw_rate_deg_s"]);
    assert!(out.contains("time chart"), "{out}");
    let s = std::fs::read_to_string(f.root.join("ay.svg")).unwrap();
    assert!(s.contains("ay (g)") && s.contains("yaw rate (deg/s)"), "axis titles");
}

#[test]
fn steering_inputs_draw_one_line_per_distinct_input() {
    let f = fixture();
    let png = f.root.join("steer.png");
    let text = plot(&f.traces, &png, &["--kind", "steering", "--width", "800", "--height", "500"]);
    assert!(text.contains("steering chart, 1"), "the three runs share one input: {text}");
    let img = decode(&png);
    assert_eq!((img.0, img.1), (800, 500));
    assert!(count_colour(&img, PALETTE[0]) > 200);
    let svg = f.root.join("steer.svg");
    plot(&f.traces, &svg, &["--kind", "steering"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("road-wheel angle δ (deg)") && s.contains("case 2"), "SVG text");
}

#[test]
fn the_envelope_shows_found_thresholds_and_not_reached() {
    let f = fixture();
    let png = f.root.join("env.png");
    let text = plot(&f.envelope, &png, &["--width", "1000", "--height", "700"]);
    assert!(text.contains("envelope chart, 2"), "default kind, one line per kinematics: {text}");
    let img = decode(&png);
    assert_eq!((img.0, img.1), (1000, 700));
    assert!(count_colour(&img, PALETTE[0]) > 100 && count_colour(&img, PALETTE[1]) > 100);
    let svg = f.root.join("env.svg");
    plot(&f.envelope, &svg, &["--kind", "envelope", "--x", "height_m"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "h: sprung CG above roll axis (m)",
        "critical speed (km/h)",
        "body kinematics",
        "paper kinematics",
        "not reached up to 150",
    ] {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
    // --colour-by regroups the lines.
    let text = plot(&f.envelope, &f.root.join("env2.svg"), &["--x", "height_m", "--colour-by", "kinematics"]);
    assert!(text.contains("envelope chart, 2"), "{text}");
}

#[test]
fn the_map_colours_peak_ri_and_draws_the_rollover_contour() {
    let f = fixture();
    let png = f.root.join("map.png");
    let text = plot(&f.grid, &png, &["--width", "900", "--height", "700"]);
    assert!(text.contains("map chart, 16"), "default kind without traces: {text}");
    let img = decode(&png);
    assert_eq!((img.0, img.1), (900, 700));
    assert!(count_colour(&img, (0, 0, 0)) > 300, "no contour");
    // Rolled-over cells have their own colour, outside the scale, named in the legend.
    assert!(count_colour(&img, (178, 24, 43)) > 1000, "no rolled-over cells");
    let svg = f.root.join("map.svg");
    plot(&f.grid, &svg, &["--kind", "map", "--x", "speed_kmh", "--y", "height_m"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "speed (km/h)",
        "h: sprung CG above roll axis (m)",
        "RI = 1 (rollover)",
        "peak |RI|",
        "rolled over (run stopped",
    ] {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
    // Another metric, with its own colour scale; the contour still marks RI = 1.
    let svg = f.root.join("map2.svg");
    plot(&f.grid, &svg, &["--metric", "peak_roll_deg"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("peak roll (deg)") && s.contains("RI = 1 (rollover)"));
    // A rolled-over run stopped at rollover, so its peak roll is below its neighbours':
    // it must not take part in the colour scale. The colour bar's top is the largest
    // peak roll of the runs that stayed up.
    let loaded = rollsweep::plot::Loaded::open(std::slice::from_ref(&f.grid)).unwrap();
    let req = rollsweep::plot::Request { metric: Some("peak_roll_deg".into()), ..Default::default() };
    let map = rollsweep::plot::map::build(&loaded, &req).unwrap();
    let (mut standing, mut all) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (zr, rr) in map.z.iter().zip(&map.rolled) {
        for (z, r) in zr.iter().zip(rr) {
            all = all.max(z.unwrap_or(f64::NEG_INFINITY));
            if !r {
                standing = standing.max(z.unwrap_or(f64::NEG_INFINITY));
            }
        }
    }
    assert!(map.rolled.iter().flatten().any(|r| *r), "the fixture rolls over");
    assert_eq!(map.z_range.1, standing, "the scale ends at the runs that stayed up");
    assert!(all >= standing);
    // The title names the filters.
    let svg = f.root.join("map3.svg");
    plot(&f.grid, &svg, &["--where", "kinematics=body"]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("[where kinematics = body]"));
    // With one height left, only speed varies: a map needs two.
    let e = run_err(bin().arg("plot").arg(&f.grid).args(["--where", "height_m=0.9"]));
    assert!(e.contains("a map needs two numeric parameters that vary (varying: speed_kmh)"), "{e}");
}

#[test]
fn bad_inputs_say_what_is_wrong() {
    let f = fixture();
    let empty = f.root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = run_err(bin().arg("plot").arg(&empty));
    assert!(e.contains("holds no results"), "{e}");
    let e = run_err(bin().arg("plot").arg(f.root.join("nowhere")));
    assert!(e.contains("is not a directory"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.envelope).args(["--x", "wingspan_m"]));
    assert!(e.contains("--x `wingspan_m` is not a column") && e.contains("height_m"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.grid).args(["--kind", "time"]));
    assert!(e.contains("needs traces"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.traces).args(["--y", "roll_rad"]));
    assert!(e.contains("`roll_rad` is not a trace column"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.traces).args(["--out", "x.jpg"]));
    assert!(e.contains("must end in .png or .svg"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.grid).args(["--where", "height_m=3"]));
    assert!(e.contains("no row has height_m = 3 (values: 0.6, 0.75, 0.9, 1.05)"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.grid).args(["--kind", "envelope"]));
    assert!(e.contains("needs thresholds.parquet"), "{e}");
    let e = run_err(bin().arg("plot").arg(&f.grid).args(["--x", "speed_kmh", "--y", "speed_kmh"]));
    assert!(e.contains("--x and --y are both"), "{e}");
}

#[test]
fn the_rollover_test_draws_its_chart() {
    let f = fixture();
    let png = f.root.join("rt.png");
    run_ok(bin().args(["rollover-test", "--vehicle", "vw_vanagon", "--chart"]).arg(&png));
    let img = decode(&png);
    assert_eq!((img.0, img.1), (1200, 800));
    assert!(count_colour(&img, PALETTE[0]) > 100 && count_colour(&img, PALETTE[1]) > 100);
    let svg = f.root.join("rt.svg");
    run_ok(bin().args(["rollover-test", "--vehicle", "paper_sedan", "--chart"]).arg(&svg));
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "entry speed (mph)",
        "nominal 35, 40, 45, 47.5 and 50",
        "peak roll angle |φ| (deg)",
        "two-wheel lift at (s)",
        "fixed dwell reversal",
        "roll-rate feedback reversal",
        "SSF 1.612",
        "no tip-up",
    ] {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
}

#[test]
fn the_handling_diagram_draws_a_line_per_vehicle_in_both_panels() {
    let f = fixture();
    let png = f.root.join("handling.png");
    run_ok(
        bin().args(["handling", "--vehicle", "paper_sedan", "--vehicle", "ford_escort", "--chart"]).arg(&png),
    );
    let img = decode(&png);
    assert_eq!((img.0, img.1), (1200, 1000));
    assert!(count_colour(&img, PALETTE[0]) > 200 && count_colour(&img, PALETTE[1]) > 200);
    assert!(count_colour(&img, PALETTE[2]) == 0, "a third series where two were asked");
    assert!(title_pixels(&img) > 200);
    let svg = f.root.join("handling.svg");
    run_ok(bin().args(["handling", "--vehicle", "vw_vanagon", "--speed-kmh", "60", "--chart"]).arg(&svg));
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in
        ["lateral acceleration a_y (g)", "understeer angle", "roll angle", "at 60 km/h", "vw_vanagon: K = "]
    {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
    assert!(!s.contains("wheel lifted"));
    // A car whose turns end as its inner rear wheel lifts says so in the legend.
    let tall = f.root.join("tall.toml");
    std::fs::write(&tall, "base = \"paper_sedan\"\nheight_m = 1.1\n").unwrap();
    let svg = f.root.join("handling_tall.svg");
    run_ok(bin().args(["handling", "--vehicle"]).arg(&tall).arg("--chart").arg(&svg));
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("spins at 0.613 g with a wheel lifted"), "the tall car's legend");
    // Several speeds: a line each, named by speed.
    let svg = f.root.join("handling_speeds.svg");
    run_ok(
        bin().args(["handling", "--vehicle", "paper_sedan", "--speed-kmh", "40,120", "--chart"]).arg(&svg),
    );
    let s = std::fs::read_to_string(&svg).unwrap();
    for label in ["at 40, 120 km/h", "paper_sedan at 40 km/h: K", "paper_sedan at 120 km/h: K"] {
        assert!(s.contains(label), "SVG lacks {label:?}");
    }
}

#[test]
fn figures_regenerates_every_image_the_readme_and_the_guide_show() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figures");
    let text = run_ok(
        bin().arg("figures").arg("--out-dir").arg(&out).arg("--results").arg(dir.path()).arg("--quiet"),
    );
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut docs = vec![root.join("README.md")];
    docs.extend(std::fs::read_dir(root.join("docs/guide")).unwrap().map(|e| e.unwrap().path()));
    let docs_text: String = docs.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect();
    let shown: Vec<&str> = docs_text
        .split("results/figures/")
        .skip(1)
        .filter_map(|s| s.split(')').next())
        .filter(|n| n.ends_with(".png"))
        .collect();
    assert!(shown.len() >= 17, "the README and the guide show {} figures", shown.len());
    for name in shown {
        let path = out.join(name);
        assert!(path.is_file(), "the docs show {name}, which `rollsweep figures` did not write:\n{text}");
        let img = decode(&path);
        assert!(img.0 >= 800 && img.1 >= 500, "{name}: {}x{}", img.0, img.1);
        // The committed copy exists too.
        let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/figures").join(name);
        assert!(committed.is_file(), "{name} is not committed under results/figures/");
    }
}

/// The x coordinates of the SVG's `<text>` elements whose content contains `needle`.
fn text_x(svg: &str, needle: &str) -> Vec<f64> {
    svg.split("<text")
        .skip(1)
        .filter(|t| t.split("</text>").next().is_some_and(|t| t.contains(needle)))
        .map(|t| {
            let x = t.split("x=\"").nth(1).and_then(|r| r.split('"').next()).unwrap();
            x.parse().unwrap()
        })
        .collect()
}

/// How many polylines of the SVG are stroked in `c`.
fn polylines(svg: &str, c: (u8, u8, u8)) -> usize {
    let stroke = format!("stroke=\"#{:02X}{:02X}{:02X}\"", c.0, c.1, c.2).to_ascii_uppercase();
    svg.split("<polyline")
        .skip(1)
        .filter(|p| p.split("/>").next().unwrap().to_ascii_uppercase().contains(&stroke))
        .count()
}

/// A speed sweep of 30 runs with traces: `plot` picks the runs to draw as the report does,
/// and its title says which; the legend stands beside the panels, never over a line; the
/// eleventh line, the first colour again, is dashed.
#[test]
fn a_large_sweeps_time_histories_pick_their_runs_and_keep_the_legend_off_the_lines() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("many.toml");
    std::fs::write(
        &spec,
        "name = \"many\"\n[vehicle]\nheight_m = 0.9\n[manoeuvre]\nkind = \"case2\"\namplitude_deg = 8\n\
         [trace]\nenabled = true\nrate_hz = 20\n[[axis]]\nparam = \"speed_kmh\"\nstart = 40\nstop = 97\ncount = 30\n",
    )
    .unwrap();
    let out = dir.path().join("many");
    run_ok(bin().arg("sweep").arg(&spec).arg("--out").arg(&out).arg("--quiet"));
    let svg = dir.path().join("many.svg");
    let text = plot(&out, &svg, &["--kind", "time"]);
    let (n, of) = text
        .split("— the ")
        .nth(1)
        .and_then(|t| t.split(" runs that rolled over").next())
        .and_then(|t| t.split_once(" of "))
        .unwrap_or_else(|| panic!("the title says which runs were drawn: {text}"));
    assert_eq!(of, "30", "{text}");
    let n: usize = n.parse().unwrap();
    assert!((11..=20).contains(&n), "{n} rolled-over runs drawn: {text}");
    assert!(text.contains(&format!("time chart, {n}")), "{text}");
    let s = std::fs::read_to_string(&svg).unwrap();
    // The time axis's last tick label marks the panels' right edge.
    let ticks: Vec<f64> = s
        .split("<text")
        .skip(1)
        .filter(|t| {
            t.split('>')
                .nth(1)
                .and_then(|c| c.split('<').next())
                .is_some_and(|c| c.trim().parse::<f64>().is_ok())
        })
        .map(|t| t.split("x=\"").nth(1).and_then(|r| r.split('"').next()).unwrap().parse().unwrap())
        .collect();
    let right = ticks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(right.is_finite(), "no tick labels in the SVG");
    let labels = text_x(&s, "rollover at");
    assert_eq!(labels.len(), n, "one legend entry per line");
    assert!(
        labels.iter().all(|&x| x > right),
        "a legend entry over the panels (right edge {right}): {labels:?}"
    );
    // Series 0 is solid (one polyline per panel, one legend sample); series 10, the same
    // colour, is dashed: many short polylines.
    assert!(polylines(&s, PALETTE[0]) > 10, "the eleventh line is not dashed");
}

/// A fishhook steered at 6.5 δ_0.3g of each height, searched for its critical speed over
/// `height_m`: the handwheel amplitude differs per row (δ_0.3g changes with the height),
/// and the two tallest cars roll over already at the range's start.
const FISHHOOK_OVER_HEIGHT: &str = r#"name = "fishhook_h"
vehicle = "vw_vanagon"
[manoeuvre]
kind = "fishhook"
amplitude_x_delta03g = 6.5
[threshold]
axis = "speed_kmh"
range = [45, 130]
tolerance = 2
criterion = "rollover"
scan_points = 5
[[axis]]
param = "height_m"
values = [0.8, 1.0, 1.6]
"#;

/// The text of every `<text>` element of an SVG document, trimmed.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split("</text>").next()?.trim().to_string()))
        .collect()
}

#[test]
fn the_envelope_x_axis_is_the_swept_parameter_and_a_bound_is_drawn_as_one() {
    let f = fixture();
    let spec = f.root.join("fishhook_h.toml");
    std::fs::write(&spec, FISHHOOK_OVER_HEIGHT).unwrap();
    let dir = f.root.join("fishhook_h");
    run_ok(bin().arg("sweep").arg(&spec).arg("--out").arg(&dir).arg("--quiet"));
    let svg = f.root.join("fishhook_h.svg");
    plot(&dir, &svg, &[]);
    let s = std::fs::read_to_string(&svg).unwrap();
    let swept = rollsweep::plot::data::titled("height_m", "m");
    assert!(svg_texts(&s).contains(&swept), "the x-axis is the swept {swept:?}");
    assert!(!s.contains("handwheel amplitude"), "not the handwheel amplitude derived from it");
    assert!(s.contains("below the range: ≤ 45 km/h"), "the bound's legend entry");
    // --x still lets a user choose the derived quantity.
    plot(&dir, &svg, &["--x", "handwheel_amplitude_deg"]);
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_texts(&s).iter().any(|t| t == "handwheel amplitude (deg)"), "--x handwheel_amplitude_deg");
}
