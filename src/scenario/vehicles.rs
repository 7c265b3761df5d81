//! Vehicle references as users write them: a library name (`bmw_320i`) or a TOML file of
//! parameters (`cars/my_car.toml`: an optional `base = "<library name>"` and any
//! parameters of `rollsweep params`, checked with the same messages as a sweep spec).

use crate::model::library;
use crate::model::params::{self, VehicleParams};
use crate::scenario::error::SpecProblem;
use crate::scenario::input::locate::{nearest, KeyPath, Locator};
use crate::scenario::{Error, Result};
use std::path::Path;

pub use crate::model::library::NamedVehicle;

/// What to say of `name`, which is not a vehicle parameter: the nearest parameter's name
/// (by the whole path or its last part) as a suggestion where one is close, and where the
/// list is.
pub fn not_a_parameter(name: &str) -> String {
    let leaf = name.rsplit('.').next().unwrap_or(name);
    match nearest(&[name, leaf], params::FIELDS.iter().map(|f| f.name).chain([CG_HEIGHT_KEY])) {
        Some(n) => format!("is not a vehicle parameter: did you mean `{n}`? (`rollsweep params` lists them)"),
        None => "is not a vehicle parameter (`rollsweep params` lists them)".into(),
    }
}

/// The keys of a vehicle table that name tyre property files, front and rear.
pub const TYRE_KEYS: [&str; 2] = ["tyre_front", "tyre_rear"];

/// Tyre property files by the reference written in a spec or vehicle file.
pub type TyreFiles = std::collections::BTreeMap<String, crate::model::tir::TyreFile>;

/// The tyre files a vehicle table names (`tyre_front`, `tyre_rear`), as written.
pub fn tyre_references(table: &toml::Table) -> Vec<String> {
    TYRE_KEYS.iter().filter_map(|k| table.get(*k).and_then(|v| v.as_str()).map(str::to_string)).collect()
}

/// Reads every file of `references` (relative to the folder of `origin`, the file that
/// names them) that `files` does not hold yet.
pub fn read_tyres(origin: &Path, references: &[String], files: &mut TyreFiles) -> Result<()> {
    for r in references {
        if !files.contains_key(r) {
            let path = crate::scenario::input::relative_to(origin, r);
            files.insert(r.clone(), crate::scenario::input::read_tyre_file(&path, r)?);
        }
    }
    Ok(())
}

/// Whether a reference names a file rather than a library vehicle.
pub fn is_file(reference: &str) -> bool {
    reference.ends_with(".toml") || reference.contains('/')
}

/// The names of the library, for messages.
pub fn library_names() -> String {
    library::NAMES.join(", ")
}

/// Applies the parameter overrides of `table` (nested tables as dotted paths) to `p`,
/// collecting problems at `root`.
///
/// `tyre_front` and `tyre_rear` name property files, looked up in `tyres` (read
/// beforehand by the reference as written); without `tyres` only their type is checked.
pub fn apply_overrides(
    table: &toml::Table,
    root: &KeyPath,
    skip: &[&str],
    p: &mut VehicleParams,
    tyres: Option<&TyreFiles>,
) -> Vec<(KeyPath, String)> {
    let mut entries = Vec::new();
    flatten(table, "", &mut entries);
    let mut problems = Vec::new();
    let mut cg_height = None;
    for (path, value) in entries {
        if skip.contains(&path.as_str()) {
            continue;
        }
        if path == CG_HEIGHT_KEY {
            cg_height = Some((root.clone().key(CG_HEIGHT_KEY), value));
            continue;
        }
        let key = path.split('.').fold(root.clone(), |k, s| k.key(s));
        if let Some(axle) = TYRE_KEYS.iter().position(|k| *k == path) {
            match (value.as_str(), tyres) {
                (None, _) => problems
                    .push((key, format!("must be a tyre property file (.tir), not {}", value.type_str()))),
                (Some(reference), Some(files)) => match files.get(reference) {
                    Some(f) if axle == 0 => p.tyre_front = Some(f.clone()),
                    Some(f) => p.tyre_rear = Some(f.clone()),
                    None => problems.push((key, format!("`{reference}` was not read"))),
                },
                (Some(_), None) => {}
            }
            continue;
        }
        let Some(field) = params::field(&path) else {
            problems.push((key, not_a_parameter(&path)));
            continue;
        };
        let number = match &value {
            toml::Value::Integer(i) => Some(*i as f64),
            toml::Value::Float(f) => Some(*f),
            _ => None,
        };
        match number {
            Some(x) if field.allowed.contains(x) => field.set(p, x),
            Some(x) => problems.push((
                key,
                format!("{x} is out of range: allowed is {}", field.allowed.with_unit(field.unit)),
            )),
            None => {
                problems.push((key, format!("must be a number ({}), not {}", field.unit, value.type_str())))
            }
        }
    }
    if let Some((key, value)) = cg_height {
        let both = table.contains_key("height_m");
        problems.extend(set_cg_height(&value, both, p).err().map(|why| (key, why)));
    }
    problems
}

/// The key of the whole vehicle's CG height above the ground, an alternative to
/// `height_m` in a vehicle file or `[vehicle]` table.
pub const CG_HEIGHT_KEY: &str = "cg_height_m";

/// Sets `height_m` from `cg_height_m` = `value` (after every other parameter of the table,
/// whose masses, roll centres and wheel-centre height it depends on); why not, if not.
fn set_cg_height(value: &toml::Value, both: bool, p: &mut VehicleParams) -> Result<(), String> {
    if both {
        return Err("give `height_m` (sprung CG above the roll axis) or `cg_height_m` (whole vehicle's CG \
                    above the ground), not both"
            .into());
    }
    let h_cg = match value {
        toml::Value::Integer(i) => *i as f64,
        toml::Value::Float(f) => *f,
        other => return Err(format!("must be a number (m), not {}", other.type_str())),
    };
    let allowed = params::field("height_m").expect("height_m is a parameter").allowed;
    let h = p.height_for_cg_height_m(h_cg);
    if !h_cg.is_finite() || !allowed.contains(h) {
        return Err(format!(
            "{h_cg} m puts the sprung CG {h:.4} m above the roll axis (height_m), out of its range {}: \
             h = (m·h_cg − 2(m_u,1 + m_u,2)·r_w)/m_s − h_rc,cg",
            allowed.with_unit("m")
        ));
    }
    p.height_m = h;
    Ok(())
}

fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(t, &path, out),
            other => out.push((path, other.clone())),
        }
    }
}

/// Reads a vehicle file: `base` (a library name, default `paper_sedan`) and parameters.
/// Every problem is reported together, in line order, each with its key and position: a
/// tyre file that cannot be read among them, at the key that names it.
pub fn read_file(path: &Path) -> Result<VehicleParams> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| {
        let line_col = e.span().map(|s| {
            let lc = crate::scenario::input::locate::line_col(&text, s.start);
            (lc.line, lc.col)
        });
        let problem = SpecProblem { key: String::new(), line_col, message: e.message().trim().to_string() };
        Error::VehicleFile { path: path.to_path_buf(), problems: vec![problem] }
    })?;
    let (mut p, mut problems) = base_of(&table);
    let (tyres, unread) = read_tyres_of(path, &table);
    let skip: Vec<&str> = ["base"].into_iter().chain(unread.iter().map(|(k, _)| *k)).collect();
    problems.extend(unread.into_iter().map(|(k, why)| (KeyPath::root().key(k), why)));
    problems.extend(apply_overrides(&table, &KeyPath::root(), &skip, &mut p, Some(&tyres)));
    if problems.is_empty() {
        Ok(p)
    } else {
        Err(Error::VehicleFile { path: path.to_path_buf(), problems: located_in_order(&text, problems) })
    }
}

/// The vehicle a file's `base` names (the paper's sedan without one), and its problem.
fn base_of(table: &toml::Table) -> (VehicleParams, Vec<(KeyPath, String)>) {
    let at = KeyPath::root().key("base");
    match table.get("base") {
        None => (VehicleParams::default(), Vec::new()),
        Some(toml::Value::String(name)) => match library::named(name) {
            Some(p) => (p, Vec::new()),
            None => {
                let why = format!("`{name}` is not a library vehicle: use one of {}", library_names());
                (VehicleParams::default(), vec![(at, why)])
            }
        },
        Some(other) => {
            let why = format!("must be a library vehicle name, not {}", other.type_str());
            (VehicleParams::default(), vec![(at, why)])
        }
    }
}

/// The tyre files a vehicle file names, read, and a problem at the key of each that
/// could not be (missing, or not a good property file: its own problems, indented).
fn read_tyres_of(path: &Path, table: &toml::Table) -> (TyreFiles, Vec<(&'static str, String)>) {
    let (mut files, mut problems) = (TyreFiles::new(), Vec::new());
    for key in TYRE_KEYS {
        let Some(reference) = table.get(key).and_then(|v| v.as_str()) else { continue };
        if files.contains_key(reference) {
            continue;
        }
        let file = crate::scenario::input::relative_to(path, reference);
        match crate::scenario::input::read_tyre_file(&file, reference) {
            Ok(f) => {
                files.insert(reference.to_string(), f);
            }
            Err(e) => {
                let why = format!("the tyre property file could not be read: {e}");
                problems.push((key, why.replace('\n', "\n    ")));
            }
        }
    }
    (files, problems)
}

/// `problems` at their positions in `text`, in line order (those of the whole file first).
fn located_in_order(text: &str, problems: Vec<(KeyPath, String)>) -> Vec<SpecProblem> {
    let loc = Locator::new(text);
    let mut located: Vec<SpecProblem> = problems
        .into_iter()
        .map(|(key, message)| SpecProblem {
            line_col: loc.find(&key).map(|lc| (lc.line, lc.col)),
            key: key.to_string(),
            message,
        })
        .collect();
    located.sort_by_key(|p| p.line_col);
    located
}

/// Resolves a reference: a library name, or a file relative to `dir`.
///
/// ```
/// let van = rollsweep::resolve_vehicle("vw_vanagon", std::path::Path::new(".")).unwrap();
/// assert_eq!(van.name, "vw_vanagon");
/// let sedan = rollsweep::resolve_vehicle("paper_sedan", std::path::Path::new(".")).unwrap();
/// assert!(van.params.height_m > sedan.params.height_m, "the van is the tall one");
/// assert!(rollsweep::resolve_vehicle("trabant", std::path::Path::new(".")).is_err());
/// ```
pub fn resolve(reference: &str, dir: &Path) -> Result<NamedVehicle> {
    if let Some(params) = library::named(reference) {
        return Ok(NamedVehicle { name: reference.to_string(), params });
    }
    if is_file(reference) {
        let path = if Path::new(reference).is_absolute() {
            Path::new(reference).to_path_buf()
        } else {
            dir.join(reference)
        };
        return Ok(NamedVehicle { name: reference.to_string(), params: read_file(&path)? });
    }
    Err(Error::Fields {
        origin: "vehicle".into(),
        fields: vec![crate::scenario::FieldError::new(
            "vehicle",
            format!("`{reference}` is neither a library vehicle ({}) nor a .toml file", library_names()),
        )],
    })
}

/// The vehicle every command uses when none is named: the paper's car.
pub const DEFAULT_VEHICLE: &str = "paper_sedan";

/// Resolves the `--vehicle` flags of a command, by the one rule every command follows:
/// none means [`DEFAULT_VEHICLE`], `all` means the whole library, anything else is a
/// library name or a vehicle file.
pub fn resolve_all(references: &[String], dir: &Path) -> Result<Vec<NamedVehicle>> {
    let mut out = Vec::new();
    if references.is_empty() {
        out.push(resolve(DEFAULT_VEHICLE, dir)?);
    }
    for r in references {
        if r == "all" {
            for n in library::NAMES {
                out.push(resolve(n, dir)?);
            }
        } else {
            out.push(resolve(r, dir)?);
        }
    }
    Ok(out)
}

/// Sets `overrides` (parameter path, value) on every vehicle, reporting every unknown
/// name and out-of-range value at once (`--height-m`, `--friction-scale`, `--set`).
pub fn set_on_all(vehicles: &mut [NamedVehicle], overrides: &[(String, f64)]) -> Result<()> {
    let mut problems = Vec::new();
    for v in vehicles.iter_mut() {
        for (path, value) in overrides {
            match v.params.set(path, *value) {
                Ok(()) => {}
                Err(params::SetError::Unknown(p)) => {
                    problems.push(crate::scenario::FieldError::new(p.clone(), not_a_parameter(&p)))
                }
                Err(params::SetError::Range(e)) => problems.push(crate::scenario::FieldError::range(
                    e.field.clone(),
                    e.value,
                    e.allowed.with_unit(params::unit_of(&e.field)),
                )),
            }
        }
    }
    problems.dedup();
    if problems.is_empty() {
        Ok(())
    } else {
        Err(Error::Fields { origin: "command line".into(), fields: problems })
    }
}

/// One line of `rollsweep vehicles`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Library name, or the vehicle file as given.
    pub name: String,
    /// Where the data come from.
    pub source: String,
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Front track (m).
    pub track_front_m: f64,
    /// Rear track (m).
    pub track_rear_m: f64,
    /// Sprung CG above the roll axis, h (m): the model's `height_m` (given, or from
    /// `cg_height_m`).
    pub height_m: f64,
    /// The static measures (h_cg, SSF, thresholds).
    #[serde(flatten)]
    pub statics: crate::model::steady::StaticMeasures,
    /// NHTSA's δ_0.3g (handwheel deg), `None` if it could not be found.
    pub delta_03g_deg: Option<f64>,
    /// Steering ratio (handwheel per road wheel).
    pub steering_ratio: f64,
}

/// The library with each vehicle's mass, track and static measures.
pub fn library_summary() -> Vec<Summary> {
    let of = |n: &&str| summary(n, library::source(n), &library::named(n).expect("library names resolve"));
    library::NAMES.iter().map(of).collect()
}

/// The static measures of the vehicles `references` name (library names, vehicle files
/// relative to `dir`, `all`), as `rollsweep vehicles --vehicle`; none: the library.
pub fn summaries(references: &[String], dir: &Path) -> Result<Vec<Summary>> {
    if references.is_empty() {
        return Ok(library_summary());
    }
    let source = |name: &str| match library::named(name) {
        Some(_) => library::source(name).to_string(),
        None => "vehicle file".to_string(),
    };
    Ok(resolve_all(references, dir)?.iter().map(|v| summary(&v.name, &source(&v.name), &v.params)).collect())
}

/// One vehicle's line: its mass, track, static measures and δ_0.3g.
pub fn summary(name: &str, source: &str, p: &VehicleParams) -> Summary {
    Summary {
        name: name.to_string(),
        source: source.to_string(),
        mass_kg: p.total_mass_kg(),
        track_front_m: 2.0 * p.half_track_front_m,
        track_rear_m: 2.0 * p.half_track_rear_m,
        height_m: p.height_m,
        statics: crate::model::steady::static_measures(p),
        delta_03g_deg: crate::scenario::nhtsa::delta_03g(p).ok().map(|d| d.handwheel_deg),
        steering_ratio: p.steering_ratio,
    }
}

/// The library as a table.
pub fn summary_table(rows: &[Summary]) -> String {
    let w = rows.iter().map(|r| r.name.len()).chain([12]).max().unwrap_or(12);
    let mut out = format!(
        "{:<w$} {:>8} {:>13} {:>7} {:>6} {:>14} {:>13}  {:<7} {:>16}  source\n",
        "vehicle",
        "mass kg",
        "track f/r m",
        "h_cg m",
        "SSF",
        "tips at (g)",
        "slides at (g)",
        "limit",
        "delta_0.3g (deg)"
    );
    for r in rows {
        let s = &r.statics;
        out.push_str(&format!(
            "{:<w$} {:>8.0} {:>6.3}/{:<6.3} {:>7.3} {:>6.3} {:>14.3} {:>13.3}  {:<7} {:>16}  {}\n",
            r.name,
            r.mass_kg,
            r.track_front_m,
            r.track_rear_m,
            s.h_cg_m,
            s.ssf,
            s.static_rollover_threshold_g,
            s.friction_limit_g,
            if s.tips_before_sliding { "tips" } else { "slides" },
            r.delta_03g_deg.map_or("-".to_string(), |d| format!("{d:.2}")),
            r.source
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn files_override_a_base_and_report_located_problems() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.toml");
        std::fs::write(&good, "base = \"bmw_320i\"\nheight_m = 0.7\n[tyre]\na3 = 1100\n").unwrap();
        let p = resolve("good.toml", dir.path()).unwrap().params;
        assert_eq!(p.height_m, 0.7);
        assert_eq!(p.tyre.a[2], 1100.0);
        assert_eq!(p.sprung_mass_kg, library::named("bmw_320i").unwrap().sprung_mass_kg);

        let bad = dir.path().join("bad.toml");
        std::fs::write(&bad, "base = \"trabant\"\nsprung_mass_kg = -1\nwings = 2\n").unwrap();
        let e = resolve("bad.toml", dir.path()).unwrap_err().to_string();
        assert!(e.contains("bad.toml:1:8: `base`: `trabant` is not a library vehicle"), "{e}");
        assert!(
            e.contains("bad.toml:2:18: `sprung_mass_kg`: -1 is out of range: allowed is a finite number > 0"),
            "{e}"
        );
        assert!(e.contains("bad.toml:3:9: `wings`: is not a vehicle parameter"), "{e}");
        let e = resolve("zeppelin", dir.path()).unwrap_err().to_string();
        assert!(e.contains("`zeppelin` is neither a library vehicle"), "{e}");
    }
}
