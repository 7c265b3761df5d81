//! What an analysis reads from a finished sampled dataset: the design (from the
//! manifest's resolved spec), and one metric's values in row-index order, with censored
//! searches set to their range bound and failed rows counted.

use super::{Error, Result};
use crate::output::manifest::Manifest;
use crate::stats::design::Design;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::{Array, RecordBatch};
use arrow_schema::DataType;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The design of a sampled dataset and the names of its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Sampled {
    /// The design.
    pub design: Design,
    /// Parameter paths, one per dimension.
    pub params: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
}

#[derive(Deserialize)]
struct StoredSample {
    design: Design,
    params: Vec<StoredParam>,
}

#[derive(Deserialize)]
struct StoredParam {
    param: String,
}

/// A finished dataset: its manifest, design and main table.
pub struct Dataset {
    /// The directory.
    pub dir: PathBuf,
    /// Its manifest.
    pub manifest: Manifest,
    /// The sampling design.
    pub sampled: Sampled,
    batches: Vec<RecordBatch>,
    schema: arrow_schema::SchemaRef,
}

/// One metric's values in index order.
#[derive(Debug, Clone, PartialEq)]
pub struct Metric {
    /// The column it was read from.
    pub column: String,
    /// Its unit.
    pub unit: String,
    /// The values, censored ones at their bound.
    pub values: Vec<f64>,
    /// Rows of a search censored at a bound of its range: not reached (taken at the upper
    /// bound) or `below_range` (taken at the lower bound).
    pub censored: u64,
    /// Of `censored`, the rows `below_range`.
    pub censored_below: u64,
}

impl Dataset {
    /// Opens the complete sampled dataset in `dir`.
    pub fn open(dir: &Path) -> Result<Dataset> {
        let refuse = |message: String| Error::Refused { dir: dir.to_path_buf(), message };
        let manifest = Manifest::read(dir)?.ok_or_else(|| {
            refuse("no manifest.json: not a results directory (run `rollsweep sweep` first)".into())
        })?;
        let stored = manifest.resolved.get("sample").cloned().ok_or_else(|| {
            refuse(
                "the sweep has no [sample] table: indices need a sampled sweep (method saltelli or morris)"
                    .into(),
            )
        })?;
        let stored: StoredSample = serde_json::from_value(stored)
            .map_err(|e| refuse(format!("unreadable sampling design in manifest.json: {e}")))?;
        if manifest.status != "complete" || manifest.shards.is_some() {
            return Err(refuse(format!(
                "the sweep is not complete ({} of {} done): finish it (run the same `rollsweep sweep` again, or `rollsweep merge` its shards) first",
                manifest.completed, manifest.total
            )));
        }
        let path = dir.join(format!("{}.parquet", manifest.table));
        let (schema, batches, _) = crate::output::parquet::read_file(&path)?;
        let units = stored.params.iter().map(|p| unit_in(&schema, &p.param.replace('.', "_"))).collect();
        let sampled = Sampled {
            design: stored.design,
            params: stored.params.into_iter().map(|p| p.param).collect(),
            units,
        };
        Ok(Dataset { dir: dir.to_path_buf(), manifest, sampled, batches, schema })
    }

    fn refuse(&self, message: String) -> Error {
        Error::Refused { dir: self.dir.clone(), message }
    }

    /// The column a metric name stands for: `value` is a search's result column.
    fn column_of(&self, metric: &str) -> Result<String> {
        let study = &self.manifest.resolved["study"];
        let column = match (metric, study["study"].as_str()) {
            ("value", Some("threshold")) => format!("threshold_{}", path_column(&study["axis"])),
            ("value", Some("calibrate")) => format!("calibrated_{}", path_column(&study["parameter"])),
            ("value", _) => {
                return Err(self.refuse(
                    "`value` is a search's result: this sweep has no [threshold] or [calibrate]".into(),
                ))
            }
            (m, _) => m.to_string(),
        };
        match self.schema.field_with_name(&column) {
            Ok(f) if matches!(f.data_type(), DataType::Float64 | DataType::UInt64) => Ok(column),
            _ => {
                let numeric: Vec<&str> = self
                    .schema
                    .fields()
                    .iter()
                    .filter(|f| f.data_type() == &DataType::Float64)
                    .map(|f| f.name().as_str())
                    .collect();
                Err(self.refuse(format!(
                    "`{metric}` is not a numeric column of {}.parquet (value, {})",
                    self.manifest.table,
                    numeric.join(", ")
                )))
            }
        }
    }

    /// The values of `metric` in index order. Failed rows refuse the analysis (with their
    /// count and the first message); a threshold not reached in range counts as its
    /// range's upper bound, one met already at the range's start (`below_range`) as its
    /// lower bound, and both are counted as censored.
    pub fn metric(&self, metric: &str) -> Result<Metric> {
        let column = self.column_of(metric)?;
        let index = self.u64s("index")?;
        let values = self.f64s(&column)?;
        let status = self.strings("status")?;
        let message = self.strings("message")?;
        let n = self.sampled.design.len();
        if index.len() as u64 != n {
            return Err(self.refuse(format!(
                "{} rows for a design of {n}: the dataset is not this design's",
                index.len()
            )));
        }
        let search = &self.manifest.resolved["study"]["search"];
        let (lo, hi) = (search["lo"].as_f64(), search["hi"].as_f64());
        let mut out = vec![f64::NAN; n as usize];
        let (mut censored, mut censored_below, mut failed) = (0u64, 0u64, Vec::new());
        for (row, &i) in index.iter().enumerate() {
            let bound = match status[row].as_deref() {
                Some("not_reached") => hi,
                Some("below_range") => lo,
                _ => None,
            };
            // A search below its range keeps its run at the bound, so its `*_at_threshold`
            // metrics hold that run's values; its `value` is null and taken at the bound.
            let v = match (values[row], status[row].as_deref(), bound) {
                (Some(v), Some("ok" | "found" | "below_range"), _) => v,
                (None, Some(s @ ("not_reached" | "below_range")), Some(b)) if metric == "value" => {
                    censored += 1;
                    censored_below += u64::from(s == "below_range");
                    b
                }
                _ => {
                    failed.push((
                        i,
                        status[row].clone().unwrap_or_default(),
                        message[row].clone().unwrap_or_default(),
                    ));
                    continue;
                }
            };
            out[i as usize] = v;
        }
        if let Some((i, status, msg)) = failed.iter().min_by_key(|f| f.0) {
            return Err(self.refuse(format!(
                "{} of {n} rows have no `{column}` (first: index {i}, status {status}: {msg}); indices are not computed on a shortened sample: fix the inputs or narrow the ranges, and rerun",
                failed.len()
            )));
        }
        Ok(Metric { unit: unit_in(&self.schema, &column), column, values: out, censored, censored_below })
    }

    fn column(&self, name: &str) -> Result<Vec<std::sync::Arc<dyn Array>>> {
        let i = self
            .schema
            .index_of(name)
            .map_err(|_| self.refuse(format!("no column `{name}` in {}.parquet", self.manifest.table)))?;
        Ok(self.batches.iter().map(|b| b.column(i).clone()).collect())
    }

    fn u64s(&self, name: &str) -> Result<Vec<u64>> {
        Ok(self.column(name)?.iter().flat_map(|a| a.as_primitive::<UInt64Type>().values().to_vec()).collect())
    }

    fn f64s(&self, name: &str) -> Result<Vec<Option<f64>>> {
        let mut out = Vec::new();
        for a in self.column(name)? {
            match a.data_type() {
                DataType::UInt64 => {
                    out.extend(a.as_primitive::<UInt64Type>().iter().map(|v| v.map(|x| x as f64)))
                }
                _ => out.extend(a.as_primitive::<Float64Type>().iter()),
            }
        }
        Ok(out)
    }

    fn strings(&self, name: &str) -> Result<Vec<Option<String>>> {
        Ok(self
            .column(name)?
            .iter()
            .flat_map(|a| a.as_string::<i32>().iter().map(|s| s.map(str::to_string)).collect::<Vec<_>>())
            .collect())
    }
}

/// A parameter path in the resolved spec, as its column name.
fn path_column(v: &serde_json::Value) -> String {
    v.as_str().unwrap_or_default().replace('.', "_")
}

/// The unit stored with column `name` ("" if none).
fn unit_in(schema: &arrow_schema::Schema, name: &str) -> String {
    schema.field_with_name(name).ok().and_then(|f| f.metadata().get("unit").cloned()).unwrap_or_default()
}
