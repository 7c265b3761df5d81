//! Sweep specs: TOML → serde mirror ([`spec`]) → validated [`plan::Plan`] whose runs are
//! decoded from their index ([`grid`]). Every problem is reported with its file, key path,
//! line and column ([`locate`]).

pub mod error;
pub mod estimate;
pub mod grid;
pub mod keys;
/// Key paths and their positions in a TOML file (from [`crate::scenario::input::locate`]).
pub use crate::scenario::input::locate;
pub mod plan;
pub mod problem;
pub mod sample;
pub mod spec;

pub use error::{Error, Result, RunError};
use locate::{line_col, KeyPath, Locator};
use plan::{Plan, Problem};
use spec::SpecFile;
use std::path::Path;

pub use crate::scenario::error::SpecProblem;

/// Reads, parses and validates a spec file into a plan. `max_runs` caps its size. Every
/// problem is reported at once: unknown keys (each with a suggestion) and every invalid
/// value.
///
/// ```
/// let plan = rollsweep::load_sweep(std::path::Path::new("sweeps/envelope_demo.toml"), 1_000_000).unwrap();
/// assert_eq!(plan.total, 10 * 12 * 9 * 10);
/// let run = plan.run(0).input.unwrap(); // runs are decoded from their index
/// assert_eq!(run.speed_kmh, 40.0);
///
/// let dir = std::env::temp_dir().join(format!("rollsweep-doctest-load-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// std::fs::write(dir.join("bad.toml"), "name = \"x\"\nspeeed_kmh = 60\n[manoeuvre]\nkind = \"case1\"\n").unwrap();
/// let e = rollsweep::load_sweep(&dir.join("bad.toml"), 1000).unwrap_err().to_string();
/// assert!(e.contains("did you mean `speed_kmh`?"), "{e}");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn load(path: &Path, max_runs: u64) -> Result<Plan> {
    if path.is_dir() {
        return Err(Error::NotASpec {
            path: path.to_path_buf(),
            message: "is a directory: give a sweep spec file (.toml), such as sweeps/paper_case1.toml".into(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    load_text(path, &text, max_runs)
}

/// [`load`] of a spec's `text`, as if read from `path` (which names it in messages; files
/// the spec names are read relative to its folder).
pub fn load_text(path: &Path, text: &str, max_runs: u64) -> Result<Plan> {
    let (spec, mut problems) = read_spec(path, text)?;
    let inputs = read_inputs(path, &spec)?;
    match Plan::from_spec(&spec, inputs, max_runs) {
        Ok(plan) if problems.is_empty() => Ok(plan),
        Ok(_) => Err(located(path, text, problems)),
        Err(more) => {
            problems.extend(more);
            Err(located(path, text, problems))
        }
    }
}

/// The spec in `text`, with a problem for each unknown key; an error if it does not parse
/// (naming the unknown keys found before that point too).
fn read_spec(path: &Path, text: &str) -> Result<(SpecFile, Vec<Problem>)> {
    let (spec, unknown) = keys::parse_collecting(text);
    let mut problems: Vec<Problem> =
        unknown.into_iter().map(|p| Problem::new(p.clone(), keys::unknown_message(&p))).collect();
    match spec {
        Ok(spec) => Ok((spec, problems)),
        Err(e) => {
            problems.extend(vehicle_problems(text));
            let Error::Spec { path, problems: mut located } = located(path, text, problems) else {
                unreachable!("located gives a spec error")
            };
            let line_col = e.span().map(|s| {
                let lc = line_col(text, s.start);
                (lc.line, lc.col)
            });
            located.push(SpecProblem {
                key: String::new(),
                line_col,
                message: e.message().trim().to_string(),
            });
            Err(Error::Spec { path, problems: located })
        }
    }
}

/// The `[vehicle]` table's problems, checked on their own: when the spec does not parse
/// (a required field is missing), its vehicle keys are still named with the rest.
fn vehicle_problems(text: &str) -> Vec<Problem> {
    let Ok(table) = text.parse::<toml::Table>() else { return Vec::new() };
    let Some(toml::Value::Table(vehicle)) = table.get("vehicle") else { return Vec::new() };
    let root = KeyPath::root().key("vehicle");
    let mut scratch = crate::model::params::VehicleParams::default();
    let problems = crate::scenario::vehicles::apply_overrides(vehicle, &root, &["base"], &mut scratch, None);
    problems.into_iter().map(|(key, message)| Problem::new(key, message)).collect()
}

/// Parses the text of a spec and reads the files it names (steering table, vehicle
/// files), relative to the spec's folder. Unknown keys are errors.
pub fn parse(path: &Path, text: &str) -> Result<(SpecFile, plan::Inputs)> {
    let (spec, problems) = read_spec(path, text)?;
    if !problems.is_empty() {
        return Err(located(path, text, problems));
    }
    let inputs = read_inputs(path, &spec)?;
    Ok((spec, inputs))
}

/// Reads the files a spec names (steering table, vehicle files), relative to its folder.
fn read_inputs(path: &Path, spec: &SpecFile) -> Result<plan::Inputs> {
    let table = match (&spec.manoeuvre.kind, &spec.manoeuvre.table) {
        (crate::scenario::ManoeuvreKind::Table, Some(file)) => {
            Some(crate::scenario::input::read_steer_table(&relative_to(path, file))?)
        }
        _ => None,
    };
    let mut vehicle_files = std::collections::BTreeMap::new();
    for reference in vehicle_references(spec) {
        if crate::scenario::vehicles::is_file(&reference) && !vehicle_files.contains_key(&reference) {
            let params = crate::scenario::vehicles::read_file(&relative_to(path, &reference))?;
            vehicle_files.insert(reference, params);
        }
    }
    let mut tyre_files = crate::scenario::vehicles::TyreFiles::new();
    crate::scenario::vehicles::read_tyres(path, &tyre_references(spec), &mut tyre_files)?;
    Ok(plan::Inputs { table, vehicle_files, tyre_files })
}

/// Every tyre file a spec names: in its `[vehicle]` table and as values of tyre axes.
fn tyre_references(spec: &SpecFile) -> Vec<String> {
    let mut refs = match &spec.vehicle {
        Some(toml::Value::Table(t)) => crate::scenario::vehicles::tyre_references(t),
        _ => Vec::new(),
    };
    for axis in spec.axis.iter().chain(spec.grid.iter().flat_map(|g| g.axis.iter())) {
        if matches!(grid::Param::parse(&axis.param), Some(grid::Param::Tyre(_))) {
            let named = axis.values.iter().flatten().filter_map(|v| v.as_str());
            refs.extend(named.filter(|v| *v != grid::PAPER_TYRE).map(str::to_string));
        }
    }
    refs
}

/// Every vehicle reference of a spec: its base vehicle and the values of vehicle axes.
fn vehicle_references(spec: &SpecFile) -> Vec<String> {
    let mut refs = Vec::new();
    match &spec.vehicle {
        Some(toml::Value::String(s)) => refs.push(s.clone()),
        Some(toml::Value::Table(t)) => {
            if let Some(toml::Value::String(s)) = t.get("base") {
                refs.push(s.clone());
            }
        }
        _ => {}
    }
    for axis in spec.axis.iter().chain(spec.grid.iter().flat_map(|g| g.axis.iter())) {
        if axis.param == "vehicle" {
            refs.extend(axis.values.iter().flatten().filter_map(|v| v.as_str().map(str::to_string)));
        }
    }
    refs
}

pub use crate::scenario::input::relative_to;

fn located(path: &Path, text: &str, problems: Vec<Problem>) -> Error {
    let loc = Locator::new(text);
    let mut problems: Vec<SpecProblem> = problems
        .into_iter()
        .map(|p| SpecProblem {
            key: p.path.to_string(),
            line_col: if p.path == KeyPath::root() {
                None
            } else {
                loc.find(&p.path).map(|lc| (lc.line, lc.col))
            },
            message: p.message,
        })
        .collect();
    // Top to bottom, as the file reads (a stable sort keeps a line's problems in order).
    problems.sort_by_key(|p| p.line_col);
    Error::Spec { path: path.to_path_buf(), problems }
}

/// A readable description of a plan: its grids and axes, and the run count.
pub fn describe(plan: &Plan) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let items = match &plan.study {
        plan::Study::Runs => "runs",
        plan::Study::Threshold { .. } => "threshold searches",
        plan::Study::Calibrate { .. } => "calibrations",
    };
    let _ =
        writeln!(out, "sweep `{}`: {} {items}, spec hash {}", plan.name, plan.total, &plan.spec_hash[..16]);
    match &plan.study {
        plan::Study::Runs => {}
        plan::Study::Threshold { axis, search } => {
            let _ = writeln!(
                out,
                "  each: the lowest {axis} in [{}, {}] {} where {} (scan of {} points, then bisection to {})",
                search.lo,
                search.hi,
                axis.unit(),
                search.criterion,
                search.scan_points,
                search.tolerance
            );
        }
        plan::Study::Calibrate { parameter, metric, target, range, tolerance } => {
            let _ = writeln!(
                out,
                "  each: the {parameter} in [{}, {}] {} where {metric} = {target} (to {tolerance})",
                range[0],
                range[1],
                parameter.unit()
            );
        }
    }
    for s in plan.grids.iter().filter_map(|g| g.sample.as_ref()) {
        describe_sample(&mut out, s, items);
    }
    for (g, grid) in plan.grids.iter().enumerate().filter(|(_, g)| g.sample.is_none()) {
        let _ = writeln!(
            out,
            "  grid `{}` (items {}..{}): {} {items}",
            grid.name,
            plan.offsets[g],
            plan.offsets[g] + grid.len(),
            grid.len()
        );
        for dim in &grid.dims {
            for (k, axis) in dim.axes.iter().enumerate() {
                let n = axis.values.len();
                let shown = match &axis.values {
                    grid::Values::Num(v) if n > 6 => format!("{} … {} ({} values)", v[0], v[n - 1], n),
                    v => {
                        let items: Vec<String> = (0..n).map(|i| v.describe(i)).collect();
                        format!("[{}]", items.join(", "))
                    }
                };
                let zip = if k > 0 { "  (zipped with the axis above)" } else { "" };
                let _ = writeln!(out, "    {:<28} {shown}{zip}", axis.param.path());
            }
        }
    }
    let b = &plan.base;
    let _ = writeln!(
        out,
        "  base: {}, manoeuvre {}, {} km/h, h = {} m, kinematics {}, {}, {}",
        b.vehicle_name,
        b.manoeuvre.kind,
        b.speed_kmh,
        b.vehicle.height_m,
        b.config.kinematics.name(),
        if plan.has_lane_changes() {
            format!("{} s (ISO 3888 runs: until the car clears the last gate)", b.config.t_end_s)
        } else {
            format!("{} s", b.config.t_end_s)
        },
        match b.config.method {
            crate::integrate::Method::Rk4 { dt_s } => format!("rk4 dt = {dt_s} s"),
            crate::integrate::Method::Dopri5 { rtol, .. } => format!("dopri5 rtol = {rtol:e}"),
        }
    );
    out
}

/// The lines of a sampling design: method, size, seed, and each parameter's distribution.
fn describe_sample(out: &mut String, s: &grid::Sample, items: &str) {
    use crate::stats::design::Method;
    use crate::stats::distribution::Distribution;
    use std::fmt::Write;
    let d = &s.design;
    let how = match d.method {
        Method::Saltelli { second_order } => format!(
            "{} base points x {} rows ({}){}",
            d.n,
            d.rows_per_point(),
            if second_order { "A, AB_j, BA_j, B" } else { "A, AB_j, B" },
            if second_order { ", second order" } else { "" }
        ),
        Method::Morris { levels } => {
            format!("{} trajectories of {} points, {levels} levels", d.n, d.rows_per_point())
        }
        _ => format!("{} points", d.n),
    };
    let _ = writeln!(out, "  sample `{}`: {how}, seed {}: {} {items}", d.method.name(), d.seed, d.len());
    for p in &s.params {
        let unit = p.param.unit();
        let dist = match p.distribution {
            Distribution::Uniform { lo, hi } => format!("uniform [{lo}, {hi}] {unit}"),
            Distribution::Normal { mean, sd, lo, hi } => {
                let cut = match (lo, hi) {
                    (None, None) => String::new(),
                    (l, h) => format!(
                        ", truncated to [{}, {}]",
                        l.map_or("-inf".into(), |x| x.to_string()),
                        h.map_or("inf".into(), |x| x.to_string())
                    ),
                };
                format!("normal mean {mean} sd {sd} {unit}{cut}")
            }
        };
        let _ = writeln!(out, "    {:<28} {dist}", p.param.path());
    }
}
