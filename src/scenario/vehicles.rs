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
    match nearest(&[name, leaf], params::FIELDS.iter().map(|f| f.name)) {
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
    for (path, value) in entries {
        if skip.contains(&path.as_str()) {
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
    problems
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
pub fn read_file(path: &Path) -> Result<VehicleParams> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let located = |problems: Vec<(KeyPath, String)>| {
        let loc = Locator::new(&text);
        Error::VehicleFile {
            path: path.to_path_buf(),
            problems: problems
                .into_iter()
                .map(|(key, message)| SpecProblem {
                    line_col: loc.find(&key).map(|lc| (lc.line, lc.col)),
                    key: key.to_string(),
                    message,
                })
                .collect(),
        }
    };
    let table: toml::Table = toml::from_str(&text).map_err(|e| {
        let line_col = e.span().map(|s| {
            let lc = crate::scenario::input::locate::line_col(&text, s.start);
            (lc.line, lc.col)
        });
        Error::VehicleFile {
            path: path.to_path_buf(),
            problems: vec![SpecProblem {
                key: String::new(),
                line_col,
                message: e.message().trim().to_string(),
            }],
        }
    })?;
    let mut problems = Vec::new();
    let mut p = match table.get("base") {
        None => VehicleParams::default(),
        Some(toml::Value::String(name)) => library::named(name).unwrap_or_else(|| {
            problems.push((
                KeyPath::root().key("base"),
                format!("`{name}` is not a library vehicle: use one of {}", library_names()),
            ));
            VehicleParams::default()
        }),
        Some(other) => {
            problems.push((
                KeyPath::root().key("base"),
                format!("must be a library vehicle name, not {}", other.type_str()),
            ));
            VehicleParams::default()
        }
    };
    let mut tyres = TyreFiles::new();
    read_tyres(path, &tyre_references(&table), &mut tyres)?;
    problems.extend(apply_overrides(&table, &KeyPath::root(), &["base"], &mut p, Some(&tyres)));
    if problems.is_empty() {
        Ok(p)
    } else {
        Err(located(problems))
    }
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
    /// Library name.
    pub name: String,
    /// Where the data come from.
    pub source: String,
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Front track (m).
    pub track_front_m: f64,
    /// Rear track (m).
    pub track_rear_m: f64,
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
    library::NAMES
        .iter()
        .map(|n| {
            let p = library::named(n).expect("library names resolve");
            Summary {
                name: n.to_string(),
                source: library::source(n).to_string(),
                mass_kg: p.total_mass_kg(),
                track_front_m: 2.0 * p.half_track_front_m,
                track_rear_m: 2.0 * p.half_track_rear_m,
                statics: crate::model::steady::static_measures(&p),
                delta_03g_deg: crate::scenario::nhtsa::delta_03g(&p).ok().map(|d| d.handwheel_deg),
                steering_ratio: p.steering_ratio,
            }
        })
        .collect()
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
