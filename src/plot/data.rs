//! What a chart reads: the tables of a results directory (`runs.parquet`,
//! `thresholds.parquet`, traces) as columns of numbers, strings or flags, with filters and
//! the paper-style labels of values (`v = 60 km/h`, `h = 550 mm`).

use crate::plot::{Error, Result};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int64Type, UInt64Type};
use arrow_array::{Array, ArrayRef};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ProjectionMask;
use std::fs::File;
use std::path::{Path, PathBuf};

/// One column of a [`Frame`].
#[derive(Debug, Clone, PartialEq)]
pub enum Col {
    /// Numbers (unsigned and signed integers are widened to f64).
    Num(Vec<Option<f64>>),
    /// Strings (dictionary-encoded columns decoded).
    Str(Vec<Option<String>>),
    /// Flags.
    Bool(Vec<Option<bool>>),
}

impl Col {
    fn len(&self) -> usize {
        match self {
            Col::Num(v) => v.len(),
            Col::Str(v) => v.len(),
            Col::Bool(v) => v.len(),
        }
    }

    /// The value of row `i` as text (numbers in their shortest exact form), or `None`.
    pub fn text(&self, i: usize) -> Option<String> {
        match self {
            Col::Num(v) => v[i].map(|x| format!("{x}")),
            Col::Str(v) => v[i].clone(),
            Col::Bool(v) => v[i].map(|b| b.to_string()),
        }
    }

    fn take(&self, rows: &[usize]) -> Col {
        match self {
            Col::Num(v) => Col::Num(rows.iter().map(|&i| v[i]).collect()),
            Col::Str(v) => Col::Str(rows.iter().map(|&i| v[i].clone()).collect()),
            Col::Bool(v) => Col::Bool(rows.iter().map(|&i| v[i]).collect()),
        }
    }

    fn extend(&mut self, other: Col) -> bool {
        match (self, other) {
            (Col::Num(a), Col::Num(b)) => a.extend(b),
            (Col::Str(a), Col::Str(b)) => a.extend(b),
            (Col::Bool(a), Col::Bool(b)) => a.extend(b),
            _ => return false,
        }
        true
    }
}

/// A table read for plotting: named columns of equal length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Number of rows.
    pub rows: usize,
    /// Columns by name, in file order.
    pub columns: Vec<(String, Col)>,
    /// Where it was read from (for messages).
    pub source: String,
    /// Each column's unit, as its file's field metadata gives it (`unit`).
    pub units: Vec<(String, String)>,
}

impl Frame {
    /// The column called `name`, or an error listing the columns there are.
    pub fn col(&self, name: &str) -> Result<&Col> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c).ok_or_else(|| {
            let names: Vec<&str> = self.columns.iter().map(|(n, _)| n.as_str()).collect();
            Error::Chart(format!("{}: no column `{name}` (columns: {})", self.source, names.join(", ")))
        })
    }

    /// Whether there is a column called `name`.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|(n, _)| n == name)
    }

    /// A numeric column's values, or an error if it is missing or not numeric.
    pub fn num(&self, name: &str) -> Result<&[Option<f64>]> {
        match self.col(name)? {
            Col::Num(v) => Ok(v),
            _ => Err(Error::Chart(format!("{}: column `{name}` is not numeric", self.source))),
        }
    }

    /// Row `i` of column `name` as text.
    pub fn text(&self, name: &str, i: usize) -> Option<String> {
        self.col(name).ok().and_then(|c| c.text(i))
    }

    /// The rows listed, in that order.
    pub fn take(&self, rows: &[usize]) -> Frame {
        Frame {
            rows: rows.len(),
            columns: self.columns.iter().map(|(n, c)| (n.clone(), c.take(rows))).collect(),
            source: self.source.clone(),
            units: self.units.clone(),
        }
    }

    /// Appends `other`'s rows; columns missing on either side are filled with nulls.
    pub fn append(&mut self, other: Frame) -> Result<()> {
        let (n, m) = (self.rows, other.rows);
        for (name, unit) in &other.units {
            if self.unit(name).is_none() {
                self.units.push((name.clone(), unit.clone()));
            }
        }
        for (name, col) in other.columns {
            match self.columns.iter_mut().find(|(k, _)| *k == name) {
                Some((_, mine)) => {
                    if !mine.extend(col) {
                        return Err(Error::Chart(format!(
                            "column `{name}` has different types in {} and {}",
                            self.source, other.source
                        )));
                    }
                }
                None => {
                    let mut filled = nulls_like(&col, n);
                    filled.extend(col);
                    self.columns.push((name, filled));
                }
            }
        }
        for (_, col) in &mut self.columns {
            if col.len() < n + m {
                let missing = n + m - col.len();
                col.extend(nulls_like(col, missing));
            }
        }
        self.rows = n + m;
        if self.source.is_empty() {
            self.source = other.source;
        } else {
            self.source = format!("{} + {}", self.source, other.source);
        }
        Ok(())
    }

    /// The unit of column `name` as its file says, if it says one.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.units.iter().find(|(n, _)| n == name).map(|(_, u)| u.as_str())
    }

    /// Adds a constant string column.
    pub fn with_constant(mut self, name: &str, value: &str) -> Frame {
        let col = Col::Str(vec![Some(value.to_string()); self.rows]);
        self.columns.retain(|(n, _)| n != name);
        self.columns.push((name.to_string(), col));
        self
    }

    /// The rows where every `column = value` filter holds (values compared as text, numbers
    /// also numerically: `height_m=0.55` matches 0.55).
    pub fn filter(&self, filters: &[(String, String)]) -> Result<Frame> {
        let mut keep: Vec<usize> = (0..self.rows).collect();
        for (name, want) in filters {
            let col = self.col(name)?;
            let want_num: Option<f64> = want.parse().ok();
            keep.retain(|&i| match (col, want_num) {
                (Col::Num(v), Some(w)) => v[i].is_some_and(|x| (x - w).abs() <= 1e-9 * w.abs().max(1.0)),
                _ => col.text(i).as_deref() == Some(want.as_str()),
            });
            if keep.is_empty() {
                let values = self.distinct_text(name);
                return Err(Error::Chart(format!(
                    "{}: no row has {name} = {want} (values: {})",
                    self.source,
                    values.join(", ")
                )));
            }
        }
        Ok(self.take(&keep))
    }

    /// Distinct values of a column as text, in order of first appearance.
    pub fn distinct_text(&self, name: &str) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        if let Ok(col) = self.col(name) {
            for i in 0..self.rows {
                if let Some(t) = col.text(i) {
                    if !out.contains(&t) {
                        out.push(t);
                    }
                }
            }
        }
        out
    }

    /// Whether a column takes more than one value.
    pub fn varies(&self, name: &str) -> bool {
        self.distinct_text(name).len() > 1
    }
}

fn nulls_like(col: &Col, n: usize) -> Col {
    match col {
        Col::Num(_) => Col::Num(vec![None; n]),
        Col::Str(_) => Col::Str(vec![None; n]),
        Col::Bool(_) => Col::Bool(vec![None; n]),
    }
}

fn convert(array: &ArrayRef) -> Option<Col> {
    let n = array.len();
    let valid = |i: usize| array.is_valid(i);
    Some(match array.data_type() {
        DataType::Float64 => {
            let a = array.as_primitive::<Float64Type>();
            Col::Num((0..n).map(|i| valid(i).then(|| a.value(i))).collect())
        }
        DataType::UInt64 => {
            let a = array.as_primitive::<UInt64Type>();
            Col::Num((0..n).map(|i| valid(i).then(|| a.value(i) as f64)).collect())
        }
        DataType::Int64 => {
            let a = array.as_primitive::<Int64Type>();
            Col::Num((0..n).map(|i| valid(i).then(|| a.value(i) as f64)).collect())
        }
        DataType::Utf8 => {
            let a = array.as_string::<i32>();
            Col::Str((0..n).map(|i| valid(i).then(|| a.value(i).to_string())).collect())
        }
        DataType::Boolean => {
            let a = array.as_boolean();
            Col::Bool((0..n).map(|i| valid(i).then(|| a.value(i))).collect())
        }
        DataType::Dictionary(_, value) if **value == DataType::Utf8 => {
            let d = array.as_any_dictionary();
            let values = d.values().as_string::<i32>();
            let keys = d.normalized_keys();
            Col::Str((0..n).map(|i| valid(i).then(|| values.value(keys[i]).to_string())).collect())
        }
        _ => return None,
    })
}

/// Reads `path` (all columns, or only `only` when given) into a frame.
pub fn read(path: &Path, only: Option<&[&str]>) -> Result<Frame> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| Error::parquet(path, e))?;
    let builder = match only {
        Some(names) => {
            let schema = builder.parquet_schema();
            let roots: Vec<usize> =
                (0..schema.num_columns()).filter(|&i| names.contains(&schema.column(i).name())).collect();
            let mask = ProjectionMask::roots(schema, roots);
            builder.with_projection(mask)
        }
        None => builder,
    };
    let reader = builder.build().map_err(|e| Error::parquet(path, e))?;
    let mut columns: Vec<(String, Col)> = Vec::new();
    let units = arrow_array::RecordBatchReader::schema(&reader)
        .fields()
        .iter()
        .filter_map(|f| f.metadata().get("unit").map(|u| (f.name().clone(), u.clone())))
        .collect();
    let mut rows = 0;
    for batch in reader {
        let batch = batch.map_err(|e| Error::arrow(path, e))?;
        rows += batch.num_rows();
        let schema = batch.schema();
        for (i, field) in schema.fields().iter().enumerate() {
            let Some(col) = convert(batch.column(i)) else { continue };
            match columns.iter_mut().find(|(n, _)| n == field.name()) {
                Some((_, c)) => {
                    c.extend(col);
                }
                None => columns.push((field.name().clone(), col)),
            }
        }
    }
    Ok(Frame { rows, columns, source: path.display().to_string(), units })
}

/// What a results directory holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    /// The directory.
    pub dir: PathBuf,
    /// The sweep's name (from the manifest, else the directory name).
    pub name: String,
    /// `runs.parquet`, if there is one.
    pub runs: Option<PathBuf>,
    /// `thresholds.parquet`, if there is one.
    pub thresholds: Option<PathBuf>,
    /// Trace files.
    pub traces: Vec<PathBuf>,
    /// The columns of the sweep's axes, in the order the spec writes them (empty where the
    /// manifest does not say: a sample, or no manifest).
    pub swept: Vec<String>,
}

/// The columns of the axes of every grid of a resolved spec, in the order written (each
/// once): `height_m` for `[[axis]] param = "height_m"`.
fn swept_columns(resolved: &serde_json::Value) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let grids = resolved["grids"].as_array().map(Vec::as_slice).unwrap_or_default();
    let dims = grids.iter().filter_map(|g| g["dims"].as_array()).flatten();
    let axes = dims.filter_map(|d| d.as_array()).flatten();
    for param in axes.filter_map(|a| a["param"].as_str()) {
        let column = param.replace('.', "_");
        if !out.contains(&column) {
            out.push(column);
        }
    }
    out
}

impl Dataset {
    /// Looks at `dir`; an error if it holds no results.
    pub fn open(dir: &Path) -> Result<Dataset> {
        if !dir.is_dir() {
            return Err(Error::dataset(dir, "is not a directory"));
        }
        let file = |name: &str| Some(dir.join(name)).filter(|p| p.is_file());
        let mut traces: Vec<PathBuf> = match std::fs::read_dir(dir.join("traces")) {
            Ok(entries) => entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
                .collect(),
            Err(_) => Vec::new(),
        };
        traces.sort();
        let manifest = crate::output::manifest::Manifest::read(dir).ok().flatten();
        let swept = manifest.as_ref().map(|m| swept_columns(&m.resolved)).unwrap_or_default();
        let name = manifest.map(|m| m.name).unwrap_or_else(|| {
            dir.file_name().map_or("results".into(), |n| n.to_string_lossy().into_owned())
        });
        let d = Dataset {
            dir: dir.to_path_buf(),
            name,
            runs: file("runs.parquet"),
            thresholds: file("thresholds.parquet"),
            traces,
            swept,
        };
        if d.runs.is_none() && d.thresholds.is_none() {
            return Err(Error::dataset(
                dir,
                "holds no results (no runs.parquet or thresholds.parquet): run `rollsweep sweep` into it first, \
                 or finish an interrupted sweep by running it again",
            ));
        }
        Ok(d)
    }
}

/// The label of one value of `f`'s `column` in the paper's style: `v = 60 km/h`,
/// `h = 550 mm`, `A = 5.05°`.
pub fn value_label(f: &Frame, column: &str, text: &str) -> String {
    let num: Option<f64> = text.parse().ok();
    let short = crate::model::shown::as_written;
    match (column, num) {
        ("speed_kmh", Some(x)) => format!("v = {} km/h", short(x)),
        ("height_m", Some(x)) => format!("h = {} mm above roll axis", short(x * 1000.0)),
        ("h_cg_m" | "cg_height_m", Some(x)) => format!("h_cg = {} mm above ground", short(x * 1000.0)),
        ("amplitude_deg", Some(x)) => format!("A = {}°", short(x)),
        ("handwheel_amplitude_deg", Some(x)) => format!("A = {}° handwheel", short(x)),
        ("amplitude_x_delta03g", Some(x)) => format!("A = {} δ0.3g", short(x)),
        ("manoeuvre", _) => match (text.strip_prefix("case"), text.strip_prefix("iso3888_")) {
            (Some(n), _) => format!("case {n}"),
            (_, Some(part)) => format!("ISO 3888-{part}"),
            _ => text.replace('_', " "),
        },
        ("kinematics", _) => format!("{text} kinematics"),
        ("vehicle", _) | ("sweep", _) => text.to_string(),
        (_, Some(x)) => {
            let (name, unit) = (split_unit(column).0, shown_unit(f, column));
            format!(
                "{name} = {}{}",
                short(x),
                if unit.is_empty() { String::new() } else { format!(" {unit}") }
            )
        }
        (_, None) => format!("{column} = {text}"),
    }
}

/// An axis title for `f`'s `column`: `speed_kmh` → `speed (km/h)`, `roll_deg` → `roll (deg)`.
pub fn axis_title(f: &Frame, column: &str) -> String {
    titled(column, &shown_unit(f, column))
}

/// [`axis_title`] of a column whose unit is `unit` ("" for none).
pub fn titled(column: &str, unit: &str) -> String {
    match column {
        "ri" => "RI".into(),
        "peak_ri" => "peak |RI|".into(),
        "delta_deg" => "road-wheel angle δ (deg)".into(),
        "roll_deg" => "roll angle φ (deg)".into(),
        "height_m" => "h: sprung CG above roll axis (m)".into(),
        "h_cg_m" | "cg_height_m" => "h_cg: whole vehicle's CG above ground (m)".into(),
        "pitch_height_m" => "h_θ: sprung CG above pitch axis (m)".into(),
        "wheel_centre_height_m" => "r_w: wheel centre above ground (m)".into(),
        "t_s" => "time (s)".into(),
        "speed_kmh" => "speed (km/h)".into(),
        "amplitude_deg" => "road-wheel amplitude (deg)".into(),
        "handwheel_amplitude_deg" => "handwheel amplitude (deg)".into(),
        "amplitude_x_delta03g" => "amplitude (× δ_0.3g, handwheel)".into(),
        _ => {
            let name = split_unit(column).0;
            if unit.is_empty() {
                name.replace('_', " ")
            } else {
                format!("{} ({unit})", name.replace('_', " "))
            }
        }
    }
}

/// The unit to show for `f`'s `column`: the one its file's metadata gives (none for a
/// dimensionless `1` or `-`, or a unit that another column names), else the one its
/// name ends in, for files written elsewhere.
pub fn shown_unit(f: &Frame, column: &str) -> String {
    match f.unit(column) {
        Some("1" | "-" | "" | "metric_unit") => String::new(),
        Some(unit) => unit.replace('*', " "),
        None => split_unit(column).1.to_string(),
    }
}

/// Splits a unit suffix off a column name: `peak_roll_deg` → (`peak_roll`, `deg`).
fn split_unit(column: &str) -> (&str, &'static str) {
    const UNITS: [(&str, &str); 11] = [
        ("_deg_s", "deg/s"),
        ("_kmh", "km/h"),
        ("_m_s", "m/s"),
        ("_n_per_m", "N/m"),
        ("_ns_per_m", "N s/m"),
        ("_kg_m2", "kg m²"),
        ("_deg", "deg"),
        ("_kg", "kg"),
        ("_hz", "Hz"),
        ("_n", "N"),
        ("_g", "g"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(name) = column.strip_suffix(suffix) {
            return (name, unit);
        }
    }
    if let Some(name) = column.strip_suffix("_m") {
        return (name, "m");
    }
    if let Some(name) = column.strip_suffix("_s") {
        return (name, "s");
    }
    (column, "")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_the_paper() {
        let f = Frame::default();
        assert_eq!(value_label(&f, "speed_kmh", "60"), "v = 60 km/h");
        assert_eq!(value_label(&f, "height_m", "0.55"), "h = 550 mm above roll axis");
        assert_eq!(value_label(&f, "height_m", "0.57"), "h = 570 mm above roll axis");
        assert_eq!(value_label(&f, "manoeuvre", "case2"), "case 2");
        assert_eq!(value_label(&f, "spring_front_n_per_m", "50000"), "spring_front = 50000 N/m");
        assert_eq!(axis_title(&f, "threshold_speed_kmh"), "threshold speed (km/h)");
        assert_eq!(axis_title(&f, "peak_roll_deg"), "peak roll (deg)");
    }

    #[test]
    fn units_come_from_the_files_metadata() {
        let units =
            [("damper_front_ns_per_m", "N*s/m"), ("peak_ltr_front", "1"), ("peak_ay_g_at_threshold", "g")];
        let f =
            Frame { units: units.map(|(c, u)| (c.to_string(), u.to_string())).to_vec(), ..Frame::default() };
        assert_eq!(axis_title(&f, "damper_front_ns_per_m"), "damper front (N s/m)");
        assert_eq!(axis_title(&f, "peak_ltr_front"), "peak ltr front");
        assert_eq!(axis_title(&f, "peak_ay_g_at_threshold"), "peak ay g at threshold (g)");
        assert_eq!(value_label(&f, "peak_ay_g_at_threshold", "0.5"), "peak_ay_g_at_threshold = 0.5 g");
    }

    #[test]
    fn frames_append_filter_and_say_what_is_missing() {
        let mut a = Frame {
            rows: 2,
            columns: vec![("x".into(), Col::Num(vec![Some(0.55), Some(0.6)]))],
            source: "a".into(),
            units: vec![("x".into(), "m".into())],
        };
        let b = Frame {
            rows: 1,
            columns: vec![("y".into(), Col::Str(vec![Some("q".into())]))],
            source: "b".into(),
            units: vec![("y".into(), "s".into())],
        };
        a.append(b).unwrap();
        assert_eq!(a.rows, 3);
        assert_eq!((a.unit("x"), a.unit("y")), (Some("m"), Some("s")), "units survive an append");
        assert_eq!(a.num("x").unwrap(), &[Some(0.55), Some(0.6), None]);
        let f = a.filter(&[("x".into(), "0.55".into())]).unwrap();
        assert_eq!(f.rows, 1);
        let e = a.filter(&[("x".into(), "0.7".into())]).unwrap_err().to_string();
        assert!(e.contains("no row has x = 0.7 (values: 0.55, 0.6)"), "{e}");
        let e = a.col("zz").unwrap_err().to_string();
        assert!(e.contains("no column `zz` (columns: x, y)"), "{e}");
    }
}
