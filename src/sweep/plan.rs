//! The validated plan: a spec checked completely (every problem collected, each with its
//! key path) and turned into grids whose runs are resolved on demand by index.

use super::grid::{arange, linspace, Axis, Dim, Grid, Param, Value, Values};
use super::locate::KeyPath;
use super::spec::{AxisSpec, SimSection, SpecFile};
use crate::analysis::threshold::{Criterion, Search, DEFAULT_SCAN_POINTS};
use crate::integrate::Method;
use crate::model::library;
use crate::model::manoeuvre::SteerTable;
use crate::model::params::{self, VehicleParams};
use crate::model::quantity::Quantity;
use crate::model::vehicle::{Kernel, Kinematics};
use crate::scenario::vehicles::{NamedVehicle, DEFAULT_VEHICLE};
use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, Steering};
use crate::sim::{settings, RunInput, SimConfig};
use crate::stats::design::Block;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

/// Default cap on the number of runs in one sweep (`--max-runs` lifts it).
pub const DEFAULT_MAX_RUNS: u64 = 10_000_000;

/// Most values one axis may have.
pub const MAX_AXIS_VALUES: usize = 1_000_000;

pub use super::problem::Problem;

/// Everything every run shares before the axes are applied.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Base {
    /// Name (library name or file) of the base vehicle.
    pub vehicle_name: String,
    /// Vehicle with the spec's overrides.
    pub vehicle: VehicleParams,
    /// Steering input as specified (resolved per run).
    pub manoeuvre: ManoeuvreSpec,
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// Settings of every run.
    pub config: SimConfig,
    /// The steering table, if the manoeuvre is a table.
    #[serde(skip)]
    pub table: Option<SteerTable>,
}

/// What each combination of the axes is: a run, a threshold search, or a calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "study", rename_all = "snake_case")]
pub enum Study {
    /// One simulation per combination.
    Runs,
    /// A threshold search per combination.
    Threshold {
        /// The searched parameter.
        #[serde(serialize_with = "param_path")]
        axis: Param,
        /// Range, tolerance, scan and criterion.
        search: Search,
    },
    /// A calibration per combination.
    Calibrate {
        /// The calibrated parameter.
        #[serde(serialize_with = "param_path")]
        parameter: Param,
        /// The metric's name.
        metric: String,
        /// Its target.
        target: f64,
        /// Search range [lo, hi].
        range: [f64; 2],
        /// Bracket width to stop at.
        tolerance: f64,
    },
}

fn param_path<S: serde::Serializer>(p: &Param, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&p.path())
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Sweep name.
    pub name: String,
    /// Free text from the spec.
    pub description: Option<String>,
    /// What every run shares.
    pub base: Base,
    /// The grids, in order; run indices run through them one after the other.
    pub grids: Vec<Grid>,
    /// Index of each grid's first run.
    pub offsets: Vec<u64>,
    /// Total number of runs.
    pub total: u64,
    /// Every swept parameter (union over grids, first appearance first).
    pub swept: Vec<Param>,
    /// What each combination is.
    pub study: Study,
    /// The indices to compute once a sampled sweep is complete.
    pub sensitivity: Option<super::sample::Sensitivity>,
    /// Every vehicle of a vehicle axis, by id, with the spec's overrides applied.
    pub vehicles: Vec<NamedVehicle>,
    /// δ_0.3g (handwheel deg) of each vehicle that needs it, computed once.
    pub delta03g: std::sync::Arc<crate::scenario::cache::PerVehicle<Result<f64, String>>>,
    /// SHA-256 of the resolved spec (hex): identifies the sweep's results.
    pub spec_hash: String,
    /// The resolved spec as JSON (what the hash covers).
    pub resolved: serde_json::Value,
}

/// One run of a plan.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Position in the plan.
    pub index: u64,
    /// Which grid it belongs to.
    pub grid: usize,
    /// The swept values, in the grid's axis order.
    pub values: Vec<(Param, Value)>,
    /// The row's block of a Saltelli design (`A`, `AB_j`, `BA_j`, `B`).
    pub block: Option<Block>,
    /// The resolved run, or why it could not be resolved.
    pub input: Result<RunInput, String>,
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// What a plan reads besides the spec: the steering table and vehicle files.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// The steering table, if the manoeuvre is a table.
    pub table: Option<SteerTable>,
    /// Vehicle files by the reference written in the spec.
    pub vehicle_files: BTreeMap<String, VehicleParams>,
}

/// Resolves vehicle references (library names, or files already read) and keeps the
/// list of every vehicle the plan uses, with the spec's overrides applied.
struct Vehicles<'a> {
    files: &'a BTreeMap<String, VehicleParams>,
    overrides: toml::Table,
    list: Vec<NamedVehicle>,
}

impl Vehicles<'_> {
    /// The id of `reference` in the list, adding it; `None` if it names nothing.
    fn id(&mut self, reference: &str) -> Option<u32> {
        if let Some(i) = self.list.iter().position(|v| v.name == reference) {
            return Some(i as u32);
        }
        let mut params = library::named(reference).or_else(|| self.files.get(reference).copied())?;
        // Problems in the overrides are reported once, for the base vehicle.
        let _ = crate::scenario::vehicles::apply_overrides(
            &self.overrides,
            &KeyPath::root(),
            &["base"],
            &mut params,
        );
        self.list.push(NamedVehicle { name: reference.to_string(), params });
        Some(self.list.len() as u32 - 1)
    }
}

fn unknown_vehicle(reference: &str) -> String {
    format!(
        "`{reference}` is not a library vehicle ({}) or a vehicle file (.toml)",
        crate::scenario::vehicles::library_names()
    )
}

/// The base vehicle: `vehicle = "name"` or a `[vehicle]` table (`base` and overrides).
fn base_vehicle(spec: &SpecFile, ctx: &mut Vehicles<'_>, problems: &mut Vec<Problem>) -> NamedVehicle {
    let root = KeyPath::root().key("vehicle");
    let (reference, at) = match &spec.vehicle {
        None => (DEFAULT_VEHICLE.to_string(), root.clone()),
        Some(toml::Value::String(s)) => (s.clone(), root.clone()),
        Some(toml::Value::Table(t)) => {
            ctx.overrides = t.clone();
            match t.get("base") {
                None => (DEFAULT_VEHICLE.to_string(), root.clone()),
                Some(toml::Value::String(s)) => (s.clone(), root.key("base")),
                Some(other) => {
                    problems.push(Problem::new(
                        root.key("base"),
                        format!("must be a vehicle name or file, not {}", other.type_str()),
                    ));
                    (DEFAULT_VEHICLE.to_string(), root.clone())
                }
            }
        }
        Some(other) => {
            problems.push(Problem::new(
                root.clone(),
                format!("must be a vehicle name, a file, or a table of parameters, not {}", other.type_str()),
            ));
            (DEFAULT_VEHICLE.to_string(), root.clone())
        }
    };
    let mut base =
        library::named(&reference).or_else(|| ctx.files.get(&reference).copied()).unwrap_or_else(|| {
            problems.push(Problem::new(at, unknown_vehicle(&reference)));
            VehicleParams::default()
        });
    for (key, message) in
        crate::scenario::vehicles::apply_overrides(&ctx.overrides, &root, &["base"], &mut base)
    {
        problems.push(Problem::new(key, message));
    }
    NamedVehicle { name: reference, params: base }
}

/// "`x` is out of range: allowed is …", with `q`'s range and unit.
fn out_of_range(x: f64, q: &Quantity) -> String {
    format!("{x} is out of range: allowed is {}", q.allowed_text())
}

/// The `[sim]` and `[trace]` settings, checked.
fn config(spec: &SpecFile, problems: &mut Vec<Problem>) -> SimConfig {
    let s = &spec.sim;
    let root = KeyPath::root().key("sim");
    let mut check = |q: &Quantity, v: Option<f64>| {
        let x = v.unwrap_or_else(|| settings::default_of(q));
        if !q.allowed.contains(x) {
            problems.push(Problem::new(root.key(q.key), out_of_range(x, q)));
        }
        x
    };
    let t_end_s = check(&settings::T_END_S, s.t_end_s);
    let dt_s = check(&settings::DT_S, s.dt_s);
    let rtol = check(&settings::RTOL, s.rtol);
    let h_max_s = check(&settings::H_MAX_S, s.h_max_s);
    SimConfig {
        t_end_s,
        method: method(s, (dt_s, rtol, h_max_s), problems),
        kinematics: kinematics(s, problems),
        stop_at_rollover: s.stop_at_rollover.unwrap_or(true),
        trace_rate_hz: trace_rate(spec, problems),
        kernel: kernel(s, problems),
    }
}

/// The integrator: Dormand–Prince unless a step is given (`dt_s` alone means RK4), and
/// only the settings that apply to it.
fn method(s: &SimSection, (dt_s, rtol, h_max_s): (f64, f64, f64), problems: &mut Vec<Problem>) -> Method {
    let root = KeyPath::root().key("sim");
    let default = if s.dt_s.is_some() { "rk4" } else { "dopri5" };
    match s.integrator.as_deref().unwrap_or(default) {
        "rk4" => {
            for (k, set) in [("rtol", s.rtol.is_some()), ("h_max_s", s.h_max_s.is_some())] {
                if set {
                    problems.push(Problem::new(root.key(k), "does not apply to integrator rk4 (use dt_s)"));
                }
            }
            Method::Rk4 { dt_s }
        }
        "dopri5" => {
            if s.dt_s.is_some() {
                problems
                    .push(Problem::new(root.key("dt_s"), "does not apply to integrator dopri5 (use rtol)"));
            }
            Method::Dopri5 { rtol, h_max_s }
        }
        other => {
            problems
                .push(Problem::new(root.key("integrator"), format!("`{other}` is not one of: rk4, dopri5")));
            Method::Rk4 { dt_s }
        }
    }
}

/// `sim.kinematics`: body (default) or paper.
fn kinematics(s: &SimSection, problems: &mut Vec<Problem>) -> Kinematics {
    match s.kinematics.as_deref() {
        None => Kinematics::Body,
        Some(k) => Kinematics::parse(k).unwrap_or_else(|| {
            let at = KeyPath::root().key("sim").key("kinematics");
            problems.push(Problem::new(at, format!("`{k}` is not one of: body, paper")));
            Kinematics::Body
        }),
    }
}

/// The trace rate (Hz) when `[trace]` is enabled.
fn trace_rate(spec: &SpecFile, problems: &mut Vec<Problem>) -> Option<f64> {
    if !spec.trace.enabled {
        return None;
    }
    let q = &settings::TRACE_RATE_HZ;
    let r = spec.trace.rate_hz.unwrap_or_else(|| settings::default_of(q));
    if !q.allowed.contains(r) {
        problems.push(Problem::new(KeyPath::root().key("trace").key("rate_hz"), out_of_range(r, q)));
    }
    Some(r)
}

/// `sim.kernel`: simd (default) or scalar.
fn kernel(s: &SimSection, problems: &mut Vec<Problem>) -> Kernel {
    match s.kernel.as_deref() {
        None | Some("simd") => Kernel::Simd,
        Some("scalar") => Kernel::Scalar,
        Some(k) => {
            let at = KeyPath::root().key("sim").key("kernel");
            problems.push(Problem::new(at, format!("`{k}` is not one of: simd, scalar")));
            Kernel::Simd
        }
    }
}

/// The values of one axis spec, checked.
fn axis(
    spec: &AxisSpec,
    path: &KeyPath,
    ctx: &mut Vehicles<'_>,
    problems: &mut Vec<Problem>,
) -> Option<Axis> {
    let Some(param) = Param::parse(&spec.param) else {
        problems.push(Problem::new(path.key("param"), Param::unknown(&spec.param, false)));
        return None;
    };
    let forms = [spec.values.is_some(), spec.step.is_some(), spec.count.is_some()];
    if forms.iter().filter(|x| **x).count() != 1 {
        problems.push(Problem::new(
            path.clone(),
            "give exactly one of `values = [...]`, `start`/`stop`/`step`, or `start`/`stop`/`count`",
        ));
        return None;
    }
    let values = match &spec.values {
        Some(vals) => listed_values(spec, vals, param, path, ctx, problems)?,
        None => range_values(spec, param, path, problems)?,
    };
    check_allowed(spec, param, &values, path, problems);
    Some(Axis { param, values })
}

/// The values of an axis given as `values = [...]`: vehicles, names or numbers by the
/// parameter's kind (each bad one a problem).
fn listed_values(
    spec: &AxisSpec,
    vals: &[toml::Value],
    param: Param,
    path: &KeyPath,
    ctx: &mut Vehicles<'_>,
    problems: &mut Vec<Problem>,
) -> Option<Values> {
    if spec.start.is_some() || spec.stop.is_some() {
        problems.push(Problem::new(path.key("start"), "does not go with `values`"));
        return None;
    }
    if vals.is_empty() {
        problems.push(Problem::new(path.key("values"), "is empty: an axis needs at least one value"));
        return None;
    }
    let at = |i: usize| path.key("values").index(i);
    let mut each = |check: &mut dyn FnMut(&toml::Value) -> Result<(), String>| {
        for (i, v) in vals.iter().enumerate() {
            if let Err(message) = check(v) {
                problems.push(Problem::new(at(i), message));
            }
        }
    };
    Some(match param {
        Param::Vehicle => {
            let mut ids = Vec::new();
            each(&mut |v| {
                let reference = v.as_str().unwrap_or("");
                let id = ctx.id(reference).ok_or_else(|| unknown_vehicle(&v.to_string()))?;
                ids.push((id, reference.to_string()));
                Ok(())
            });
            Values::Veh(ids)
        }
        Param::Manoeuvre => {
            let mut kinds = Vec::new();
            each(&mut |v| {
                let k = ManoeuvreKind::parse(v.as_str().unwrap_or("")).ok_or_else(|| {
                    format!("{v} is not a manoeuvre: use one of {}", ManoeuvreKind::names())
                })?;
                kinds.push(k);
                Ok(())
            });
            Values::Kind(kinds)
        }
        Param::Kinematics => {
            let mut kins = Vec::new();
            each(&mut |v| {
                let k = Kinematics::parse(v.as_str().unwrap_or(""))
                    .ok_or_else(|| format!("{v} is not a kinematics: use body or paper"))?;
                kins.push(k);
                Ok(())
            });
            Values::Kin(kins)
        }
        _ => {
            let mut nums = Vec::new();
            each(&mut |v| {
                nums.push(number(v).ok_or_else(|| format!("{v} is not a number"))?);
                Ok(())
            });
            Values::Num(nums)
        }
    })
}

/// The values of an axis given as `start`/`stop` with `step` or `count`, each computed
/// from its index.
fn range_values(
    spec: &AxisSpec,
    param: Param,
    path: &KeyPath,
    problems: &mut Vec<Problem>,
) -> Option<Values> {
    let mut fail = |at: KeyPath, msg: String| {
        problems.push(Problem::new(at, msg));
        None
    };
    if param.is_categorical() {
        return fail(path.key("values"), format!("`{param}` takes `values = [...]` of names, not a range"));
    }
    let (Some(start), Some(stop)) = (spec.start, spec.stop) else {
        return fail(
            path.key(if spec.start.is_none() { "start" } else { "stop" }),
            "is required with step or count".into(),
        );
    };
    if !(start.is_finite() && stop.is_finite()) || stop < start {
        return fail(path.key("stop"), format!("{stop} must be a finite number >= start ({start})"));
    }
    if let Some(step) = spec.step {
        if !(step.is_finite() && step > 0.0) {
            let allowed = params::Allowed::Positive.with_unit(param.unit());
            return fail(path.key("step"), format!("{step} is out of range: allowed is {allowed}"));
        }
        if (stop - start) / step >= MAX_AXIS_VALUES as f64 {
            return fail(path.key("step"), format!("gives more than {MAX_AXIS_VALUES} values"));
        }
        return Some(Values::Num(arange(start, stop, step)));
    }
    let count = spec.count.unwrap_or(0);
    if count == 0 || count > MAX_AXIS_VALUES as u64 {
        return fail(
            path.key("count"),
            format!("{count} is out of range: allowed is 1 to {MAX_AXIS_VALUES}"),
        );
    }
    Some(Values::Num(linspace(start, stop, count as usize)))
}

/// Checks an axis's numbers against the parameter's allowed range (the first one out of
/// it is the problem).
fn check_allowed(
    spec: &AxisSpec,
    param: Param,
    values: &Values,
    path: &KeyPath,
    problems: &mut Vec<Problem>,
) {
    let (Values::Num(nums), Some(allowed)) = (values, param.allowed()) else { return };
    if let Some((i, x)) = nums.iter().enumerate().find(|(_, x)| !allowed.contains(**x)) {
        let at = if spec.values.is_some() { path.key("values").index(i) } else { path.key("stop") };
        let allowed = allowed.with_unit(param.unit());
        problems.push(Problem::new(at, format!("`{param}` = {x} is out of range: allowed is {allowed}")));
    }
}

/// Groups the axes of one grid into dimensions (zip groups) and checks them.
fn grid(
    name: String,
    specs: &[AxisSpec],
    path: &KeyPath,
    ctx: &mut Vehicles<'_>,
    problems: &mut Vec<Problem>,
) -> Grid {
    let mut dims: Vec<(Option<String>, Dim, Vec<usize>)> = Vec::new();
    let mut seen: Vec<(String, usize)> = Vec::new();
    for (i, spec) in specs.iter().enumerate() {
        let apath = path.index(i);
        let Some(ax) = axis(spec, &apath, ctx, problems) else { continue };
        if let Some((_, j)) = seen.iter().find(|(p, _)| *p == ax.param.path()) {
            problems.push(Problem::new(
                apath.key("param"),
                format!("`{}` is already swept by axis {j} of this grid", ax.param),
            ));
            continue;
        }
        seen.push((ax.param.path(), i));
        match spec.zip.as_ref().and_then(|z| dims.iter_mut().find(|(g, _, _)| g.as_ref() == Some(z))) {
            Some((_, dim, members)) => {
                if dim.len() != ax.values.len() {
                    problems.push(Problem::new(
                        apath.key("zip"),
                        format!(
                            "zip group `{}`: this axis has {} values but axis {} has {}; zipped axes need equal lengths",
                            spec.zip.as_deref().unwrap_or(""),
                            ax.values.len(),
                            members[0],
                            dim.len()
                        ),
                    ));
                }
                dim.axes.push(ax);
                members.push(i);
            }
            None => dims.push((spec.zip.clone(), Dim { axes: vec![ax] }, vec![i])),
        }
    }
    Grid { name, dims: dims.into_iter().map(|(_, d, _)| d).collect(), sample: None }
}

/// Removes the body outline from every vehicle in a resolved spec: it changes no
/// open-loop run, so a sweep without lane changes keeps the hash it had before vehicles
/// had an outline (as [`run_hash`] leaves it out of such runs).
fn strip_outline(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            if map.contains_key("steering_ratio") {
                for key in params::OUTLINE_FIELDS {
                    map.remove(key);
                }
            }
            map.values_mut().for_each(strip_outline);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(strip_outline),
        _ => {}
    }
}

/// Every manoeuvre kind a plan's runs can have: the base's and the axes', sorted, once.
fn manoeuvre_kinds(base: &Base, grids: &[Grid]) -> Vec<ManoeuvreKind> {
    let mut kinds = vec![base.manoeuvre.kind];
    for a in grids.iter().flat_map(|g| g.axes()) {
        if let Values::Kind(ks) = &a.values {
            kinds.extend(ks.iter().copied());
        }
    }
    kinds.sort();
    kinds.dedup();
    kinds
}

impl Plan {
    /// Every manoeuvre kind its runs can have.
    pub fn manoeuvre_kinds(&self) -> Vec<ManoeuvreKind> {
        manoeuvre_kinds(&self.base, &self.grids)
    }

    /// Whether some of its runs are closed-loop lane changes.
    pub fn has_lane_changes(&self) -> bool {
        self.manoeuvre_kinds().iter().any(|k| k.standard().is_some())
    }
}

fn check_manoeuvres(base: &Base, grids: &[Grid], problems: &mut Vec<Problem>) {
    let kinds = manoeuvre_kinds(base, grids);
    let amplitude_swept = grids.iter().any(|g| {
        g.varied().iter().any(|p| {
            matches!(p, Param::AmplitudeDeg | Param::HandwheelAmplitudeDeg | Param::AmplitudeXDelta03g)
        })
    });
    let root = KeyPath::root().key("manoeuvre");
    for e in base.manoeuvre.check_applicable(&kinds, "") {
        problems.push(Problem::new(root.key(&e.key), e.message));
    }
    for k in &kinds {
        let mut m = ManoeuvreSpec { kind: *k, ..base.manoeuvre.clone() };
        if amplitude_swept {
            m.set_amplitude(Some(1.0), None, None); // stands for the swept values, checked on their axis
        }
        // A stand-in δ_0.3g: plan-time checks must not run simulations; the runs resolve
        // their own.
        let steering = Steering { ratio: base.vehicle.steering_ratio, delta03g_deg: &|| Ok(20.0) };
        if let Err(errs) = m.build(base.table.as_ref(), &steering, "") {
            for e in errs {
                let msg =
                    if kinds.len() > 1 { format!("{} (for manoeuvre {k})", e.message) } else { e.message };
                if !problems.iter().any(|p| p.path == root.key(&e.key) && p.message == msg) {
                    problems.push(Problem::new(root.key(&e.key), msg));
                }
            }
        }
    }
}

/// A numeric parameter for a search, checked: known, numeric, not also an axis, and with
/// a range inside its allowed values.
fn search_param(
    name: &str,
    range: [f64; 2],
    at: &KeyPath,
    key: &str,
    grids: &[Grid],
    problems: &mut Vec<Problem>,
) -> Option<Param> {
    let [lo, hi] = range;
    let range_ok = lo < hi;
    if !range_ok {
        problems.push(Problem::new(at.key("range"), format!("[{lo}, {hi}] must have lo < hi")));
    }
    let Some(param) = Param::parse(name) else {
        problems.push(Problem::new(at.key(key), Param::unknown(name, true)));
        return None;
    };
    let Some(allowed) = param.allowed() else {
        problems.push(Problem::new(
            at.key(key),
            format!("`{name}` is categorical; a search needs a numeric parameter"),
        ));
        return None;
    };
    if let Some(g) = grids.iter().find(|g| g.varied().iter().any(|p| p.path() == param.path())) {
        let what = if g.sample.is_some() { "sampled" } else { "an axis" };
        problems
            .push(Problem::new(at.key(key), format!("`{name}` is also {what}; the search varies it itself")));
    }
    if range_ok && (!allowed.contains(lo) || !allowed.contains(hi)) {
        problems.push(Problem::new(
            at.key("range"),
            format!("[{lo}, {hi}] is out of range for `{name}`: allowed is {allowed}"),
        ));
    }
    Some(param)
}

/// Checks a search tolerance against the width of a valid range.
/// Checks a search tolerance against the width of a valid range, in the unit of the
/// searched parameter (`param`, when it is one).
fn check_tolerance(
    tolerance: f64,
    range: [f64; 2],
    param: Option<Param>,
    at: KeyPath,
    problems: &mut Vec<Problem>,
) {
    let width = range[1] - range[0];
    if width > 0.0 && !(tolerance.is_finite() && tolerance > 0.0 && tolerance < width) {
        let unit = param.map_or("", |p| p.unit());
        let unit = if unit.is_empty() || unit == "1" { String::new() } else { format!(" {unit}") };
        problems.push(Problem::new(
            at,
            format!("{tolerance} is out of range: allowed is a number in (0, {width}){unit}"),
        ));
    }
}

/// A `cone_strike` search needs every run to be a lane change.
fn check_cone_strike(study: &Study, kinds: &[ManoeuvreKind], problems: &mut Vec<Problem>) {
    let open: Vec<_> = kinds.iter().filter(|k| k.standard().is_none()).map(|k| k.name()).collect();
    if let Study::Threshold { search, .. } = study {
        if search.criterion == Criterion::ConeStrike && !open.is_empty() {
            problems.push(Problem::new(
                KeyPath::root().key("threshold").key("criterion"),
                format!(
                    "cone_strike needs a closed-loop manoeuvre (iso3888_1, iso3888_2), not {}",
                    open.join(", ")
                ),
            ));
        }
    }
}

fn study(spec: &SpecFile, grids: &[Grid], problems: &mut Vec<Problem>) -> Study {
    if spec.threshold.is_some() && spec.calibrate.is_some() {
        problems.push(Problem::new(
            KeyPath::root().key("calibrate"),
            "a spec has either [threshold] or [calibrate], not both",
        ));
    }
    if (spec.threshold.is_some() || spec.calibrate.is_some()) && spec.trace.enabled {
        problems.push(Problem::new(
            KeyPath::root().key("trace").key("enabled"),
            "traces are for runs; a search keeps none",
        ));
    }
    if let Some(t) = &spec.threshold {
        let at = KeyPath::root().key("threshold");
        let axis = search_param(&t.axis, t.range, &at, "axis", grids, problems);
        let criterion = Criterion::parse(&t.criterion, t.ri_at_least).unwrap_or_else(|e| {
            problems.push(Problem::new(at.key("criterion"), e));
            Criterion::Rollover
        });
        check_tolerance(t.tolerance, t.range, axis, at.key("tolerance"), problems);
        let scan_points = t.scan_points.unwrap_or(DEFAULT_SCAN_POINTS);
        if !(2..=10_000).contains(&scan_points) {
            problems.push(Problem::new(
                at.key("scan_points"),
                format!("{scan_points} is out of range: allowed is 2 to 10000"),
            ));
        }
        let search =
            Search { lo: t.range[0], hi: t.range[1], tolerance: t.tolerance, scan_points, criterion };
        return axis.map_or(Study::Runs, |axis| Study::Threshold { axis, search });
    }
    if let Some(c) = &spec.calibrate {
        let at = KeyPath::root().key("calibrate");
        let parameter = search_param(&c.parameter, c.range, &at, "parameter", grids, problems);
        if crate::sim::summary::METRICS.iter().all(|m| *m != c.metric) {
            problems.push(Problem::new(
                at.key("metric"),
                format!(
                    "`{}` is not a metric: use one of {}",
                    c.metric,
                    crate::sim::summary::METRICS.join(", ")
                ),
            ));
        }
        if !c.target.is_finite() {
            problems.push(Problem::new(at.key("target"), "must be a finite number"));
        }
        let tolerance = c.tolerance.unwrap_or(1e-7 * (c.range[1] - c.range[0]).abs());
        check_tolerance(tolerance, c.range, parameter, at.key("tolerance"), problems);
        return parameter.map_or(Study::Runs, |parameter| Study::Calibrate {
            parameter,
            metric: c.metric.clone(),
            target: c.target,
            range: c.range,
            tolerance,
        });
    }
    Study::Runs
}

/// The metrics a sensitivity analysis may name for a study.
pub fn metrics_of(study: &Study) -> Vec<&'static str> {
    match study {
        Study::Runs => crate::sim::summary::METRICS.to_vec(),
        Study::Threshold { .. } => {
            vec!["value", "peak_ri_at_threshold", "peak_roll_deg_at_threshold", "peak_ay_g_at_threshold"]
        }
        Study::Calibrate { .. } => vec!["value", "metric_value"],
    }
}

/// The base speed (default 60 km/h), checked.
fn speed(spec: &SpecFile, problems: &mut Vec<Problem>) -> f64 {
    let speed_kmh = spec.speed_kmh.unwrap_or(60.0);
    if let Err(crate::sim::SimError::Setting { allowed, .. }) = crate::sim::validate_speed(speed_kmh) {
        problems.push(Problem::new(
            KeyPath::root().key("speed_kmh"),
            format!("{speed_kmh} is out of range: allowed is {allowed}"),
        ));
    }
    speed_kmh
}

/// The grids: the top-level `[[axis]]` tables as one grid named `main`, or each
/// `[[grid]]` (named `gridI` unless it has a name); not both. A `[sample]` instead is one
/// grid named `sample`, whose rows are the design's points.
fn grids(spec: &SpecFile, ctx: &mut Vehicles<'_>, problems: &mut Vec<Problem>) -> Vec<Grid> {
    if let Some(s) = &spec.sample {
        if !spec.axis.is_empty() || !spec.grid.is_empty() {
            let key = if spec.axis.is_empty() { "grid" } else { "axis" };
            problems.push(Problem::new(
                KeyPath::root().key(key),
                "a spec has either a [sample] or axes and grids, not both",
            ));
        }
        return super::sample::grid(s, problems).into_iter().collect();
    }
    let mut grids = Vec::new();
    if !spec.axis.is_empty() && !spec.grid.is_empty() {
        problems.push(Problem::new(
            KeyPath::root().key("grid"),
            "use either top-level [[axis]] or [[grid]] tables, not both",
        ));
    }
    if spec.grid.is_empty() {
        grids.push(grid("main".into(), &spec.axis, &KeyPath::root().key("axis"), ctx, problems));
    }
    for (i, g) in spec.grid.iter().enumerate() {
        let path = KeyPath::root().key("grid").index(i);
        let name = g.name.clone().unwrap_or_else(|| format!("grid{i}"));
        grids.push(grid(name, &g.axis, &path.key("axis"), ctx, problems));
    }
    grids
}

/// A `dt_s` axis needs RK4, an `rtol` axis Dormand–Prince.
fn check_integrator_axes(spec: &SpecFile, base: &Base, grids: &[Grid], problems: &mut Vec<Problem>) {
    for (i, g) in grids.iter().enumerate() {
        let uses = |p: Param| g.varied().contains(&p);
        let at = if spec.grid.is_empty() {
            KeyPath::root().key("axis")
        } else {
            KeyPath::root().key("grid").index(i)
        };
        if uses(Param::DtS) && !matches!(base.config.method, Method::Rk4 { .. }) {
            problems.push(Problem::new(at.clone(), "a `dt_s` axis needs sim.integrator = \"rk4\""));
        }
        if uses(Param::Rtol) && !matches!(base.config.method, Method::Dopri5 { .. }) {
            problems.push(Problem::new(at, "an `rtol` axis needs sim.integrator = \"dopri5\""));
        }
    }
}

/// The index of each grid's first run.
fn offsets(grids: &[Grid]) -> Vec<u64> {
    grids
        .iter()
        .scan(0u64, |acc, g| {
            let first = *acc;
            *acc += g.len();
            Some(first)
        })
        .collect()
}

/// The swept parameters, each once, in the order they first appear.
fn swept(grids: &[Grid]) -> Vec<Param> {
    let mut swept: Vec<Param> = Vec::new();
    for p in grids.iter().flat_map(|g| g.varied()) {
        if !swept.iter().any(|q| q.path() == p.path()) {
            swept.push(p);
        }
    }
    swept
}

fn check_name(name: &str, problems: &mut Vec<Problem>) {
    let ok = !name.is_empty()
        && name != "."
        && name != ".."
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c));
    if !ok {
        problems.push(Problem::new(
            KeyPath::root().key("name"),
            format!("{name:?} must be a non-empty directory name of letters, digits, `_`, `-` and `.`"),
        ));
    }
}

impl Plan {
    /// Validates `spec` (with the files it names already read into `inputs`) into a plan;
    /// returns every problem found otherwise.
    pub fn from_spec(spec: &SpecFile, inputs: Inputs, max_runs: u64) -> Result<Plan, Vec<Problem>> {
        let Inputs { table, vehicle_files } = inputs;
        let mut ctx = Vehicles { files: &vehicle_files, overrides: toml::Table::new(), list: Vec::new() };
        let mut problems = Vec::new();
        check_name(&spec.name, &mut problems);
        let speed_kmh = speed(spec, &mut problems);
        let base_vehicle = base_vehicle(spec, &mut ctx, &mut problems);
        let base = Base {
            vehicle_name: base_vehicle.name,
            vehicle: base_vehicle.params,
            manoeuvre: spec.manoeuvre.clone(),
            speed_kmh,
            config: config(spec, &mut problems),
            table,
        };
        let grids = grids(spec, &mut ctx, &mut problems);
        check_manoeuvres(&base, &grids, &mut problems);
        let study = study(spec, &grids, &mut problems);
        check_cone_strike(&study, &manoeuvre_kinds(&base, &grids), &mut problems);
        let sensitivity = super::sample::sensitivity(spec, &grids, &metrics_of(&study), &mut problems);
        check_integrator_axes(spec, &base, &grids, &mut problems);
        let total = grids.iter().fold(0u64, |n, g| n.saturating_add(g.len()));
        if total > max_runs {
            problems.push(Problem::new(
                KeyPath::root(),
                format!(
                    "the sweep has {total} runs, more than the cap of {max_runs} (use --max-runs to lift it)"
                ),
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let vehicles = ctx.list;
        let mut resolved = resolved_json(spec, &base, &grids, &study, &vehicles);
        if !manoeuvre_kinds(&base, &grids).iter().any(|k| k.standard().is_some()) {
            strip_outline(&mut resolved);
        }
        add_sample(&mut resolved, &grids, sensitivity.as_ref());
        let spec_hash = hex(&Sha256::digest(serde_json::to_vec(&resolved).expect("JSON of plain data")));
        Ok(Plan {
            name: spec.name.clone(),
            description: spec.description.clone(),
            offsets: offsets(&grids),
            swept: swept(&grids),
            base,
            grids,
            total,
            study,
            sensitivity,
            vehicles,
            delta03g: Default::default(),
            spec_hash,
            resolved,
        })
    }

    /// The grid holding run `index`, and the run's index inside it.
    pub fn locate(&self, index: u64) -> (usize, u64) {
        let g = self.offsets.partition_point(|&o| o <= index) - 1;
        (g, index - self.offsets[g])
    }

    /// Resolves run `index` (< `total`).
    pub fn run(&self, index: u64) -> PlannedRun {
        let (g, local) = self.locate(index);
        let mut values = Vec::new();
        let block = self.grids[g].decode(local, &mut values);
        let input = self.resolve(&values);
        PlannedRun { index, grid: g, values, block, input }
    }

    /// The vehicle name of a run with these swept values.
    pub fn vehicle_name(&self, values: &[(Param, Value)]) -> &str {
        match values.iter().find(|(p, _)| *p == Param::Vehicle) {
            Some((_, Value::Veh(id))) => &self.vehicles[*id as usize].name,
            _ => &self.base.vehicle_name,
        }
    }

    /// Applies swept values to the base run: the vehicle first (it replaces every vehicle
    /// parameter), then everything else.
    pub fn resolve(&self, values: &[(Param, Value)]) -> Result<RunInput, String> {
        let b = &self.base;
        let mut vehicle = match values.iter().find(|(p, _)| *p == Param::Vehicle) {
            Some((_, Value::Veh(id))) => self.vehicles[*id as usize].params,
            _ => b.vehicle,
        };
        let mut m = b.manoeuvre.clone();
        let mut speed_kmh = b.speed_kmh;
        let mut config = b.config;
        for (p, v) in values {
            match (p, v) {
                (Param::SpeedKmh, Value::Num(x)) => speed_kmh = *x,
                (Param::AmplitudeDeg, Value::Num(x)) => m.set_amplitude(Some(*x), None, None),
                (Param::HandwheelAmplitudeDeg, Value::Num(x)) => m.set_amplitude(None, Some(*x), None),
                (Param::AmplitudeXDelta03g, Value::Num(x)) => m.set_amplitude(None, None, Some(*x)),
                (Param::Manoeuvre, Value::Kind(k)) => m.kind = *k,
                (Param::Kinematics, Value::Kin(k)) => config.kinematics = *k,
                (Param::ManoeuvreParam(p), Value::Num(x)) => m.set_parameter(p, *x),
                (Param::DtS, Value::Num(x)) => config.method = Method::Rk4 { dt_s: *x },
                (Param::Rtol, Value::Num(x)) => {
                    if let Method::Dopri5 { h_max_s, .. } = config.method {
                        config.method = Method::Dopri5 { rtol: *x, h_max_s };
                    }
                }
                (Param::TEndS, Value::Num(x)) => config.t_end_s = *x,
                (Param::VehicleParam(f), Value::Num(x)) => f.set(&mut vehicle, *x),
                (Param::Vehicle, Value::Veh(_)) => {}
                _ => return Err(format!("value {v} does not fit parameter {p}")),
            }
        }
        let delta03g =
            || self.delta03g.get(&vehicle, |v| crate::scenario::nhtsa::delta_03g(v).map(|d| d.handwheel_deg));
        let steering = Steering { ratio: vehicle.steering_ratio, delta03g_deg: &delta03g };
        let manoeuvre = m
            .build(b.table.as_ref(), &steering, "manoeuvre.")
            .map_err(|errs| errs.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))?;
        Ok(RunInput { vehicle, manoeuvre, speed_kmh, config })
    }
}

/// The spec as resolved: the base run in full and every axis's values. Its hash
/// identifies the sweep, so editing comments or formatting does not change it.
fn resolved_json(
    spec: &SpecFile,
    base: &Base,
    grids: &[Grid],
    study: &Study,
    vehicles: &[NamedVehicle],
) -> serde_json::Value {
    let grids: Vec<_> = grids
        .iter()
        .map(|g| {
            let dims: Vec<Vec<serde_json::Value>> = g
                .dims
                .iter()
                .map(|d| {
                    d.axes
                        .iter()
                        .map(|a| serde_json::json!({ "param": a.param.path(), "values": a.values }))
                        .collect()
                })
                .collect();
            serde_json::json!({ "name": g.name, "dims": dims })
        })
        .collect();
    let table = base
        .table
        .as_ref()
        .map(|t| serde_json::json!({ "times_s": t.times_s(), "angles_rad": t.angles_rad() }));
    serde_json::json!({
        "name": spec.name,
        "base": base,
        "table": table,
        "grids": grids,
        "study": study,
        "vehicles": vehicles,
    })
}

/// Adds the sampling design and the sensitivity settings to the resolved spec, where the
/// spec has them (so the hash of a spec without them is what it always was).
fn add_sample(
    resolved: &mut serde_json::Value,
    grids: &[Grid],
    sensitivity: Option<&super::sample::Sensitivity>,
) {
    if let Some(sample) = grids.iter().find_map(|g| g.sample.as_ref()) {
        resolved["sample"] = serde_json::to_value(sample).expect("JSON of plain data");
    }
    if let Some(s) = sensitivity {
        resolved["sensitivity"] = serde_json::to_value(s).expect("JSON of plain data");
    }
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The key of row `index` of the sweep whose resolved spec hashes to `spec_hash`: the
/// first 64 bits of SHA-256 over both, as 16 hex digits. Unique within a dataset (and,
/// as it covers the spec, across datasets), and the same in every session and shard.
pub fn run_id(spec_hash: &str, index: u64) -> String {
    let mut h = Sha256::new();
    h.update(spec_hash.as_bytes());
    h.update(index.to_le_bytes());
    hex(&h.finalize()[..8])
}

/// The content hash of a fully resolved run: the first 64 bits of SHA-256 over every
/// input that changes the physics (not the trace rate), as 16 hex digits. Two rows with
/// the same hash are the same simulation.
pub fn run_hash(input: &RunInput) -> String {
    let mut h = Sha256::new();
    // The body outline changes only closed-loop runs; leaving it out keeps every
    // open-loop hash what it was before the outline existed.
    let closed = input.manoeuvre.is_closed_loop();
    for f in params::FIELDS.iter().filter(|f| closed || !params::OUTLINE_FIELDS.contains(&f.name)) {
        h.update(f.get(&input.vehicle).to_bits().to_le_bytes());
    }
    let mut bits = Vec::new();
    input.manoeuvre.parameter_bits(&mut bits);
    h.update(input.manoeuvre.kind().as_bytes());
    for b in bits {
        h.update(b.to_le_bytes());
    }
    h.update(input.speed_kmh.to_bits().to_le_bytes());
    let c = &input.config;
    h.update(c.t_end_s.to_bits().to_le_bytes());
    match c.method {
        Method::Rk4 { dt_s } => {
            h.update(b"rk4");
            h.update(dt_s.to_bits().to_le_bytes());
        }
        Method::Dopri5 { rtol, h_max_s } => {
            h.update(b"dopri5");
            h.update(rtol.to_bits().to_le_bytes());
            h.update(h_max_s.to_bits().to_le_bytes());
        }
    }
    h.update(c.kinematics.name().as_bytes());
    h.update([c.stop_at_rollover as u8]);
    hex(&h.finalize()[..8])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> Result<Plan, Vec<Problem>> {
        let spec: SpecFile = toml::from_str(text).unwrap();
        Plan::from_spec(&spec, Inputs::default(), 1_000_000)
    }

    const TWO_GRIDS: &str = "name = \"t\"\n[manoeuvre]\nkind = \"case1\"\n\
        [[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [40, 60, 80]\n\
        [[grid]]\nname = \"tall\"\n[[grid.axis]]\nparam = \"height_m\"\nvalues = [0.5, 0.9]\n\
        [[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [50, 70]\n";

    #[test]
    fn grids_are_numbered_in_order_and_runs_located_in_them() {
        let p = plan(TWO_GRIDS).unwrap();
        assert_eq!(p.total, 3 + 4);
        assert_eq!(p.offsets, vec![0, 3]);
        assert_eq!(p.grids[0].name, "grid0");
        assert_eq!(p.grids[1].name, "tall");
        assert_eq!((p.locate(2), p.locate(3), p.locate(6)), ((0, 2), (1, 0), (1, 3)));
        // Each swept parameter once, in the order it first appears.
        let paths: Vec<String> = p.swept.iter().map(|s| s.path()).collect();
        assert_eq!(paths, ["speed_kmh", "height_m"]);
    }

    #[test]
    fn every_problem_is_reported_at_once() {
        let text = "name = \"a b\"\nspeed_kmh = 900\n[manoeuvre]\nkind = \"case1\"\n[sim]\nintegrator = \"dopri5\"\n\
            [[axis]]\nparam = \"dt_s\"\nvalues = [0.001]\n[[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [40]\n";
        let keys: Vec<String> = plan(text).unwrap_err().iter().map(|p| p.path.to_string()).collect();
        for key in ["name", "speed_kmh", "grid"] {
            assert!(keys.iter().any(|k| k == key), "{key} missing in {keys:?}");
        }
    }

    #[test]
    fn an_integrator_axis_needs_its_integrator() {
        let text = "name = \"r\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nintegrator = \"rk4\"\n\
            [[axis]]\nparam = \"rtol\"\nvalues = [1e-6, 1e-8]\n";
        let problems = plan(text).unwrap_err();
        assert!(
            problems.iter().any(|p| p.message.contains("needs sim.integrator = \"dopri5\"")),
            "{problems:?}"
        );
    }

    #[test]
    fn sim_settings_are_checked_each_with_its_key() {
        let text = "name = \"k\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nkernel = \"avx\"\nkinematics = \"sideways\"\n\
            integrator = \"rk4\"\nrtol = 1e-8\n";
        let problems = plan(text).unwrap_err();
        let said: Vec<String> = problems.iter().map(|p| format!("{}: {}", p.path, p.message)).collect();
        assert_eq!(
            said,
            [
                "sim.rtol: does not apply to integrator rk4 (use dt_s)",
                "sim.kinematics: `sideways` is not one of: body, paper",
                "sim.kernel: `avx` is not one of: simd, scalar",
            ]
        );
        let ok = plan("name = \"k\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nkernel = \"scalar\"\n").unwrap();
        assert_eq!(ok.base.config.kernel, Kernel::Scalar);
    }

    #[test]
    fn the_run_cap_is_a_problem_with_the_way_out() {
        let spec: SpecFile = toml::from_str(TWO_GRIDS).unwrap();
        let problems = Plan::from_spec(&spec, Inputs::default(), 6).unwrap_err();
        assert!(
            problems[0].message.contains("7 runs, more than the cap of 6 (use --max-runs"),
            "{problems:?}"
        );
    }
}
