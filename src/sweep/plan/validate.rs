//! The checks of a spec, part by part: each reads one part, pushes a [`Problem`] (with
//! its key path) for everything wrong and returns its best reading, so that every
//! problem of a spec is found in one pass.

use super::{Base, Problem, Study, MAX_AXIS_VALUES};
use crate::analysis::threshold::{Criterion, CriterionError, Search, DEFAULT_SCAN_POINTS};
use crate::integrate::Method;
use crate::model::library;
use crate::model::params::{self, VehicleParams};
use crate::model::quantity::Quantity;
use crate::model::speed::SpeedMode;
use crate::model::vehicle::{Kernel, Kinematics};
use crate::scenario::vehicles::{NamedVehicle, DEFAULT_VEHICLE};
use crate::scenario::{ManoeuvreKind, ManoeuvreSpec, Steering};
use crate::sim::{settings, SimConfig};
use crate::sweep::grid::{arange, linspace, Axis, Dim, Grid, Param, Values, PAPER_TYRE};
use crate::sweep::locate::KeyPath;
use crate::sweep::spec::{AxisSpec, SimSection, SpecFile};
use std::collections::BTreeMap;

pub(super) fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Resolves vehicle references (library names, or files already read) and keeps the
/// list of every vehicle the plan uses, with the spec's overrides applied.
pub(super) struct Vehicles<'a> {
    pub(super) files: &'a BTreeMap<String, VehicleParams>,
    pub(super) tyre_files: &'a crate::scenario::vehicles::TyreFiles,
    pub(super) overrides: toml::Table,
    pub(super) list: Vec<NamedVehicle>,
    /// The values of tyre axes, each once.
    pub(super) tyres: Vec<(String, Option<crate::model::tir::TyreFile>)>,
}

impl Vehicles<'_> {
    /// The id of `reference` in the list, adding it; `None` if it names nothing.
    fn id(&mut self, reference: &str) -> Option<u32> {
        if let Some(i) = self.list.iter().position(|v| v.name == reference) {
            return Some(i as u32);
        }
        let mut params = library::named(reference).or_else(|| self.files.get(reference).cloned())?;
        // Problems in the overrides are reported once, for the base vehicle.
        let _ = crate::scenario::vehicles::apply_overrides(
            &self.overrides,
            &KeyPath::root(),
            &["base"],
            &mut params,
            Some(self.tyre_files),
        );
        self.list.push(NamedVehicle { name: reference.to_string(), params });
        Some(self.list.len() as u32 - 1)
    }

    /// The id of tyre `reference` (`paper` or a file read beforehand), adding it; `None`
    /// if it names neither.
    fn tyre_id(&mut self, reference: &str) -> Option<u32> {
        if let Some(i) = self.tyres.iter().position(|(r, _)| r == reference) {
            return Some(i as u32);
        }
        let file = match reference {
            PAPER_TYRE => None,
            _ => Some(self.tyre_files.get(reference)?.clone()),
        };
        self.tyres.push((reference.to_string(), file));
        Some(self.tyres.len() as u32 - 1)
    }
}

pub(super) fn unknown_vehicle(reference: &str) -> String {
    format!(
        "`{reference}` is not a library vehicle ({}) or a vehicle file (.toml)",
        crate::scenario::vehicles::library_names()
    )
}

/// The base vehicle: `vehicle = "name"` or a `[vehicle]` table (`base` and overrides).
pub(super) fn base_vehicle(
    spec: &SpecFile,
    ctx: &mut Vehicles<'_>,
    problems: &mut Vec<Problem>,
) -> NamedVehicle {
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
        library::named(&reference).or_else(|| ctx.files.get(&reference).cloned()).unwrap_or_else(|| {
            problems.push(Problem::new(at, unknown_vehicle(&reference)));
            VehicleParams::default()
        });
    for (key, message) in crate::scenario::vehicles::apply_overrides(
        &ctx.overrides,
        &root,
        &["base"],
        &mut base,
        Some(ctx.tyre_files),
    ) {
        problems.push(Problem::new(key, message));
    }
    NamedVehicle { name: reference, params: base }
}

/// "`x` is out of range: allowed is …", with `q`'s range and unit.
pub(super) fn out_of_range(x: f64, q: &Quantity) -> String {
    format!("{x} is out of range: allowed is {}", q.allowed_text())
}

/// The `[sim]` and `[trace]` settings, checked.
pub(super) fn config(spec: &SpecFile, problems: &mut Vec<Problem>) -> SimConfig {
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
    let air_density_kg_m3 = check(&settings::AIR_DENSITY_KG_M3, s.air_density_kg_m3);
    SimConfig {
        t_end_s,
        method: method(s, (dt_s, rtol, h_max_s), problems),
        kinematics: kinematics(s, problems),
        stop_at_rollover: s.stop_at_rollover.unwrap_or(true),
        trace_rate_hz: trace_rate(spec, problems),
        kernel: kernel(s, problems),
        speed: crate::model::speed::SpeedProgram::CONSTANT,
        air_density_kg_m3,
    }
}

/// The integrator: Dormand–Prince unless a step is given (`dt_s` alone means RK4), and
/// only the settings that apply to it.
pub(super) fn method(
    s: &SimSection,
    (dt_s, rtol, h_max_s): (f64, f64, f64),
    problems: &mut Vec<Problem>,
) -> Method {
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
pub(super) fn kinematics(s: &SimSection, problems: &mut Vec<Problem>) -> Kinematics {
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
pub(super) fn trace_rate(spec: &SpecFile, problems: &mut Vec<Problem>) -> Option<f64> {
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
pub(super) fn kernel(s: &SimSection, problems: &mut Vec<Problem>) -> Kernel {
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
pub(super) fn axis(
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
pub(super) fn listed_values(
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
        Param::Tyre(_) => {
            let mut ids = Vec::new();
            each(&mut |v| {
                let reference =
                    v.as_str().ok_or_else(|| format!("{v} is not `{PAPER_TYRE}` or a tyre property file"))?;
                let id = ctx.tyre_id(reference).ok_or_else(|| format!("`{reference}` was not read"))?;
                ids.push((id, reference.to_string()));
                Ok(())
            });
            Values::Tyre(ids)
        }
        Param::Manoeuvre => {
            let mut kinds = Vec::new();
            each(&mut |v| {
                let k = ManoeuvreKind::parse(v.as_str().unwrap_or("")).ok_or_else(|| match v.as_str() {
                    Some(s) => ManoeuvreKind::unknown(s),
                    None => format!("{v} is not a manoeuvre: use one of {}", ManoeuvreKind::names()),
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
        Param::SpeedMode => {
            let mut modes = Vec::new();
            each(&mut |v| {
                let m = SpeedMode::parse(v.as_str().unwrap_or(""))
                    .ok_or_else(|| format!("{v} is not a speed mode: use constant, coast, brake or hold"))?;
                modes.push(m);
                Ok(())
            });
            Values::Speed(modes)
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
pub(super) fn range_values(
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
pub(super) fn check_allowed(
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
pub(super) fn grid(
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

/// Every manoeuvre kind a plan's runs can have: the base's and the axes', sorted, once.
pub(super) fn manoeuvre_kinds(base: &Base, grids: &[Grid]) -> Vec<ManoeuvreKind> {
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

/// The speed modes the runs of a plan can have: the spec's (or its kind's), `brake` for
/// a braking-in-a-turn kind on an axis where the spec sets none, and a speed axis's values.
pub(super) fn speed_modes(base: &Base, grids: &[Grid]) -> Vec<SpeedMode> {
    let m = &base.manoeuvre;
    let mut modes = vec![m.speed_mode()];
    if m.speed.is_none() && manoeuvre_kinds(base, grids).contains(&ManoeuvreKind::BrakingInTurn) {
        modes.push(SpeedMode::Brake);
    }
    for axis in grids.iter().flat_map(|g| g.axes()) {
        if let Values::Speed(v) = &axis.values {
            modes.extend(v);
        }
    }
    modes
}

pub(super) fn check_manoeuvres(base: &Base, grids: &[Grid], problems: &mut Vec<Problem>) {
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
    let modes = speed_modes(base, grids);
    if modes.iter().any(|m| *m != SpeedMode::Constant) {
        for (file, missing) in base.vehicle.tyre_files_without_combined_slip() {
            let why = format!(
                "a speed program needs the tyre's combined slip, and the property file {file} lacks {}",
                missing.join(", ")
            );
            problems.push(Problem::new(root.key("speed"), why));
        }
    }
    let speed = base.manoeuvre.check_speed_applicable(&modes, "");
    let ranges = base.manoeuvre.speed_program(base.speed_kmh, "").err().unwrap_or_default();
    problems.extend(speed.into_iter().chain(ranges).map(|e| Problem::new(root.key(&e.key), e.message)));
    for k in &kinds {
        let mut m = ManoeuvreSpec { kind: *k, ..base.manoeuvre.clone() };
        if amplitude_swept {
            m.set_amplitude(Some(1.0), None, None); // stands for the swept values, checked on their axis
        }
        // A stand-in δ_0.3g: plan-time checks must not run simulations; the runs resolve
        // their own.
        let steering = Steering {
            ratio: base.vehicle.steering_ratio,
            delta03g_deg: &|| Ok(20.0),
            circle_deg: &|_| Ok(1.0),
        };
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
pub(super) fn search_param(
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
pub(super) fn check_tolerance(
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
pub(super) fn check_cone_strike(study: &Study, kinds: &[ManoeuvreKind], problems: &mut Vec<Problem>) {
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

pub(super) fn study(spec: &SpecFile, grids: &[Grid], problems: &mut Vec<Problem>) -> Study {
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
        let kind = t.criterion.value.ok_or_else(|| CriterionError::Unknown(t.criterion.text.clone()));
        let criterion = kind.and_then(|k| Criterion::new(k, t.ri_at_least)).unwrap_or_else(|e| {
            problems.push(Problem::new(at.key("criterion"), e.to_string()));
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
pub(super) fn speed(spec: &SpecFile, problems: &mut Vec<Problem>) -> f64 {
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
pub(super) fn grids(spec: &SpecFile, ctx: &mut Vehicles<'_>, problems: &mut Vec<Problem>) -> Vec<Grid> {
    if let Some(s) = &spec.sample {
        if !spec.axis.is_empty() || !spec.grid.is_empty() {
            let key = if spec.axis.is_empty() { "grid" } else { "axis" };
            problems.push(Problem::new(
                KeyPath::root().key(key),
                "a spec has either a [sample] or axes and grids, not both",
            ));
        }
        return crate::sweep::sample::grid(s, problems).into_iter().collect();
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
pub(super) fn check_integrator_axes(
    spec: &SpecFile,
    base: &Base,
    grids: &[Grid],
    problems: &mut Vec<Problem>,
) {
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

pub(super) fn check_name(name: &str, problems: &mut Vec<Problem>) {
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
