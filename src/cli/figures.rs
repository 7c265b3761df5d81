//! `rollsweep figures`: every figure of the README and the guide, regenerated from the shipped sweeps —
//! each sweep is run into its results directory (or resumed there, so a finished one costs
//! nothing), then charted into `results/figures/`.

use crate::error::Result;
use crate::plot::{self, Kind, Request};
use std::path::{Path, PathBuf};

/// Where things are.
#[derive(Debug, Clone)]
pub struct Options {
    /// The shipped sweep specs (`sweeps/`).
    pub sweeps_dir: PathBuf,
    /// Their results (`results/`, one directory per sweep name).
    pub results_dir: PathBuf,
    /// Where the images go (`results/figures/`).
    pub out_dir: PathBuf,
    /// Threads for the sweeps (0 = all cores).
    pub threads: usize,
    /// Show progress bars (when stderr is a terminal).
    pub show_progress: bool,
}

/// One README figure: its file, the sweeps it needs and the chart.
struct Figure {
    file: &'static str,
    sweeps: &'static [&'static str],
    kind: Kind,
    grid: Option<&'static str>,
    x: Option<&'static str>,
    filters: &'static [(&'static str, &'static str)],
}

const fn fig(file: &'static str, sweeps: &'static [&'static str], kind: Kind) -> Figure {
    Figure { file, sweeps, kind, grid: None, x: None, filters: &[] }
}

/// The README's figures.
const FIGURES: [Figure; 16] = [
    fig("paper_fig3_steering.png", &["paper_case1", "paper_case2", "paper_case3"], Kind::Steering),
    Figure { grid: Some("speed"), ..fig("paper_case1_speed.png", &["paper_case1"], Kind::Time) },
    Figure { grid: Some("height"), ..fig("paper_case1_height.png", &["paper_case1"], Kind::Time) },
    Figure { grid: Some("speed"), ..fig("paper_case2_speed.png", &["paper_case2"], Kind::Time) },
    Figure { grid: Some("height"), ..fig("paper_case2_height.png", &["paper_case2"], Kind::Time) },
    Figure { grid: Some("speed"), ..fig("paper_case3_speed.png", &["paper_case3"], Kind::Time) },
    Figure { grid: Some("height"), ..fig("paper_case3_height.png", &["paper_case3"], Kind::Time) },
    Figure {
        x: Some("height_m"),
        ..fig("envelope_speed_height.png", &["envelope_speed_height"], Kind::Envelope)
    },
    Figure {
        x: Some("amplitude_deg"),
        ..fig("vehicles_envelope.png", &["vehicles_envelope"], Kind::Envelope)
    },
    Figure { x: Some("amplitude_deg"), ..fig("tyres_case3.png", &["tyres_case3"], Kind::Envelope) },
    Figure { x: Some("height_m"), ..fig("coast_case3.png", &["coast_case3"], Kind::Envelope) },
    Figure {
        filters: &[("amplitude_deg", "8"), ("spring_front_n_per_m", "45000")],
        x: Some("speed_kmh"),
        ..fig("envelope_demo_map.png", &["envelope_demo"], Kind::Map)
    },
    Figure {
        filters: &[("spring_front_n_per_m", "45000"), ("height_m", "0.9")],
        x: Some("speed_kmh"),
        ..fig("envelope_demo_map_amplitude.png", &["envelope_demo"], Kind::Map)
    },
    fig("sensitivity_case3.png", &["sensitivity_case3"], Kind::Sensitivity),
    fig("sensitivity_critical_speed.png", &["sensitivity_critical_speed"], Kind::Sensitivity),
    Figure {
        x: Some("friction_scale"),
        ..fig("lane_change_friction.png", &["lane_change_friction"], Kind::Envelope)
    },
];

/// The ISO 3888 runs whose path through the cones is a figure: (track, vehicle).
const LANE_CHANGES: [(crate::model::course::Standard, &str); 2] = [
    (crate::model::course::Standard::Iso3888_2, "paper_sedan"),
    (crate::model::course::Standard::Iso3888_1, "vw_vanagon"),
];

/// The vehicles whose NHTSA-style rollover report is a figure.
const ROLLOVER_TESTS: [&str; 2] = ["paper_sedan", "vw_vanagon"];

/// Speed of the library's handling diagram (km/h): the NHTSA tests' 80 km/h.
const HANDLING_SPEED_KMH: f64 = 80.0;

/// The highest passing speed of `name` on `standard` and its path through the cones.
fn lane_change_figure(
    standard: crate::model::course::Standard,
    name: &str,
    opts: &Options,
) -> Result<String> {
    use crate::analysis::lane_change::{
        run, Options as LaneOptions, DEFAULT_RANGE_KMH, DEFAULT_TOLERANCE_KMH,
    };
    use crate::model::manoeuvre::{DriverParams, Manoeuvre, Target};
    let v = crate::scenario::vehicles::resolve(name, Path::new("."))?;
    let lane = LaneOptions {
        manoeuvre: Manoeuvre::ClosedLoop {
            target: Target::Track { standard, left_first: true },
            driver: DriverParams::default(),
        },
        range_kmh: DEFAULT_RANGE_KMH,
        tolerance_kmh: DEFAULT_TOLERANCE_KMH,
        config: crate::sim::SimConfig::default(),
        release_at_gate_1: false,
    };
    let report =
        run(&v, &lane).map_err(|m| crate::plot::Error::Chart(format!("lane change of {name}: {m}")))?;
    let path = opts.out_dir.join(format!("lane_change_{}_{name}.png", standard.name()));
    plot::render::render(&report, &path, (1400, 900))?;
    Ok(format!("{}: {}", path.display(), report.title()))
}

/// Runs (or resumes) the sweep `name` from `opts.sweeps_dir`; returns its results directory.
fn ensure_sweep(name: &str, opts: &Options) -> Result<PathBuf> {
    let file = opts.sweeps_dir.join(format!("{name}.toml"));
    let loaded = crate::request::sweep::Loaded::read(&file, crate::sweep::plan::DEFAULT_MAX_RUNS)?;
    let out_dir = opts.results_dir.join(&loaded.plan.name);
    let engine_opts = crate::engine::Options::new(out_dir, opts.threads);
    let bar = super::progress::Bar::new(loaded.plan.study.item_unit(), opts.show_progress);
    Ok(loaded.run(&engine_opts, &bar)?.out_dir)
}

/// Regenerates every figure; returns one line per image written.
pub fn regenerate(opts: &Options) -> Result<Vec<String>> {
    let mut lines = Vec::new();
    let mut done: Vec<(&str, PathBuf)> = Vec::new();
    for f in &FIGURES {
        let mut dirs = Vec::new();
        for s in f.sweeps {
            let dir = match done.iter().find(|(n, _)| n == s) {
                Some((_, d)) => d.clone(),
                None => {
                    let d = ensure_sweep(s, opts)?;
                    done.push((s, d.clone()));
                    d
                }
            };
            dirs.push(dir);
        }
        if f.kind == Kind::Sensitivity {
            // The indices its spec's [sensitivity] table asks for, from the dataset as it is.
            crate::sensitivity::run(&dirs[0], None)?;
        }
        let request = Request {
            dirs,
            out: Some(opts.out_dir.join(f.file)),
            kind: Some(f.kind),
            x: f.x.map(str::to_string),
            grid: f.grid.map(str::to_string),
            filters: f.filters.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
            ..Request::default()
        };
        let w = plot::plot(&request)?;
        lines.push(format!("{}: {}", w.path.display(), w.title));
    }
    for name in ROLLOVER_TESTS {
        let v = crate::scenario::vehicles::resolve(name, Path::new("."))?;
        let report =
            crate::analysis::rollover_test::run(&v, crate::analysis::rollover_test::Options::default())
                .map_err(|m| crate::plot::Error::Chart(format!("rollover test of {name}: {m}")))?;
        let path = opts.out_dir.join(format!("rollover_test_{name}.png"));
        plot::render::render(&report, &path, (1200, 800))?;
        lines.push(format!("{}: rollover test of {name}", path.display()));
    }
    for (standard, name) in LANE_CHANGES {
        lines.push(lane_change_figure(standard, name, opts)?);
    }
    let mut diagrams = Vec::new();
    for v in crate::scenario::vehicles::resolve_all(&[], Path::new("."))? {
        diagrams.push(
            crate::analysis::handling::handling(&v, HANDLING_SPEED_KMH)
                .map_err(|m| crate::plot::Error::Chart(format!("handling of {}: {m}", v.name)))?,
        );
    }
    let path = opts.out_dir.join("handling_library.png");
    plot::render::render(&plot::handling::Diagram(diagrams), &path, (1200, 1000))?;
    lines.push(format!("{}: handling diagram of the vehicle library", path.display()));
    lines.push(tyre_figure(opts)?);
    Ok(lines)
}

/// The guide's tyre chart: the shipped MF 6.1 file at four loads.
fn tyre_figure(opts: &Options) -> Result<String> {
    let request = crate::request::TyreRequest {
        file: opts.sweeps_dir.join("tyres").join("MagicFormula61_Parameters.tir"),
        fz_n: vec![2000.0, 4000.0, 6752.0, 9000.0],
        ..Default::default()
    };
    let (_, curves) = crate::request::tyre(&request, true)
        .map_err(|e| crate::plot::Error::Chart(format!("tyre {}: {e}", request.file.display())))?;
    let path = opts.out_dir.join("tyre_mf61.png");
    let curves = curves.expect("asked for");
    plot::render::render(&plot::tyre::Curves(curves), &path, (1200, 1000))?;
    Ok(format!("{}: the shipped MF 6.1 tyre at four loads", path.display()))
}
