//! Inputs read from files: steering tables (CSV).

pub mod locate;

use crate::model::manoeuvre::SteerTable;
use crate::scenario::{Error, Result};
use std::path::Path;

/// Reads a steering table: a CSV file with a header row holding `t_s` (time, s) and
/// `delta_deg` (road-wheel angle, deg, positive left); other columns are ignored.
pub fn read_steer_table(path: &Path) -> Result<SteerTable> {
    let fail = |message: String| Error::Table { path: path.to_path_buf(), message };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_path(path)
        .map_err(|e| fail(e.to_string()))?;
    let headers = reader.headers().map_err(|e| fail(e.to_string()))?.clone();
    let col = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            fail(format!(
                "no `{name}` column (the header must name `t_s` and `delta_deg`; found: {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            ))
        })
    };
    let (it, ia) = (col("t_s")?, col("delta_deg")?);
    let mut times = Vec::new();
    let mut angles = Vec::new();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| fail(e.to_string()))?;
        let line = record.position().map_or(row + 2, |p| p.line() as usize);
        let num = |i: usize, name: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            text.parse::<f64>().map_err(|_| fail(format!("line {line}: `{name}` = {text:?} is not a number")))
        };
        times.push(num(it, "t_s")?);
        angles.push(num(ia, "delta_deg")?.to_radians());
    }
    SteerTable::new(times, angles).map_err(|e| fail(e.to_string()))
}

/// Reads the tyre property file `path` (MF 5.2, 6.1 or 6.2) into its lateral model: every
/// problem of the file is reported together, each with its key and line.
pub fn read_tyre(path: &Path) -> Result<crate::model::tir::Lateral> {
    use crate::model::tir::{read_bytes, Lateral};
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let file = read_bytes(&bytes).map_err(|e| located(path, e))?;
    Lateral::of(&file).map_err(|e| located(path, e.into()))
}

/// A tyre file's problems as this layer's error, each with its line.
fn located(path: &Path, e: crate::model::tir::ReadError) -> Error {
    use crate::model::tir::ReadError;
    let e = match e {
        ReadError::NotATyreFile(why) => return Error::NotATyreFile { path: path.to_path_buf(), why },
        ReadError::Problems(e) => e,
    };
    Error::TyreFile {
        path: path.to_path_buf(),
        problems: e
            .problems
            .into_iter()
            .map(|p| crate::scenario::error::SpecProblem {
                key: p.key,
                line_col: p.line.map(|l| (l, 1)),
                message: p.message,
            })
            .collect(),
    }
}

/// Reads the tyre property file at `path`, named `reference` where it was written, with
/// the SHA-256 of its bytes.
pub fn read_tyre_file(path: &Path, reference: &str) -> Result<crate::model::tir::TyreFile> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    crate::model::tir::TyreFile::of_bytes(reference, &bytes).map_err(|e| located(path, e))
}

/// `file` relative to the folder of `origin` (absolute paths stay as they are).
pub fn relative_to(origin: &Path, file: &str) -> std::path::PathBuf {
    let f = Path::new(file);
    if f.is_absolute() {
        f.to_path_buf()
    } else {
        origin.parent().unwrap_or(Path::new(".")).join(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;

    fn csv(text: &str) -> tempfile::NamedTempFile {
        let mut f = tempfile::NamedTempFile::new().unwrap();
        f.write_all(text.as_bytes()).unwrap();
        f
    }

    #[test]
    fn reads_a_table() {
        let f = csv("# recorded steer\nt_s,delta_deg,note\n0,0,a\n1, 2.5 ,b\n2,0,c\n");
        let t = read_steer_table(f.path()).unwrap();
        assert_eq!(t.times_s(), [0.0, 1.0, 2.0]);
        assert!((t.angles_rad()[1] - 2.5_f64.to_radians()).abs() < 1e-15);
    }

    #[test]
    fn names_the_problem() {
        let f = csv("time,delta_deg\n0,0\n");
        let e = read_steer_table(f.path()).unwrap_err().to_string();
        assert!(e.contains("no `t_s` column"), "{e}");
        let f = csv("t_s,delta_deg\n0,0\n1,x\n");
        let e = read_steer_table(f.path()).unwrap_err().to_string();
        assert!(e.contains("line 3: `delta_deg` = \"x\" is not a number"), "{e}");
        let f = csv("t_s,delta_deg\n0,0\n2,1\n1,1\n");
        let e = read_steer_table(f.path()).unwrap_err().to_string();
        assert!(e.contains("not greater than the previous time"), "{e}");
        let f = csv("t_s,delta_deg\n");
        let e = read_steer_table(f.path()).unwrap_err().to_string();
        assert!(e.contains("no samples"), "{e}");
    }
}
