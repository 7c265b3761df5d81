//! Sensitivity indices of a finished sampled dataset, written to `sensitivity.parquet`:
//! Sobol' indices (S1, ST, and S2 with second order) of a Saltelli design, or Morris
//! statistics (μ, μ*, σ) of a Morris design, for each metric asked, with bootstrap
//! confidence half-widths. The estimators are [`crate::stats`]'s; this layer reads the
//! dataset, checks it (complete, no failed rows, censored searches counted) and stores
//! the result.

mod dataset;
pub mod error;
pub mod table;

pub use dataset::{Dataset, Metric, Sampled};
pub use error::{Error, Result};

use crate::stats::design::Method;
use crate::stats::morris::{self, MorrisIndices};
use crate::stats::sobol::{self, Bootstrap, SobolIndices};
use crate::sweep::sample::{Sensitivity, DEFAULT_CONFIDENCE, DEFAULT_RESAMPLES};
use std::path::{Path, PathBuf};

/// File name of the indices inside a results directory.
pub const SENSITIVITY: &str = "sensitivity.parquet";

/// The indices of one metric.
#[derive(Debug, Clone, PartialEq)]
pub enum Indices {
    /// Sobol' indices.
    Sobol(SobolIndices),
    /// Morris statistics.
    Morris(MorrisIndices),
}

/// One metric's indices, with what they were computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricIndices {
    /// The metric as asked (`peak_roll_deg`, `value`, ...).
    pub metric: String,
    /// The column read, and its unit.
    pub column: String,
    /// The metric's unit.
    pub unit: String,
    /// Rows used (every row of the design).
    pub runs: u64,
    /// Rows whose search was censored at a bound of its range: not reached in range (at
    /// the upper bound) or met already at its start (`below_range`, at the lower bound).
    pub censored: u64,
    /// Of `censored`, the rows met already at the range's start.
    pub censored_below: u64,
    /// The indices.
    pub indices: Indices,
}

/// The sensitivity analysis of a dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The results directory.
    pub dir: PathBuf,
    /// The design's method (`saltelli` or `morris`).
    pub method: &'static str,
    /// Parameter paths and units, in design order.
    pub params: Vec<(String, String)>,
    /// Bootstrap resamples and confidence level.
    pub resamples: usize,
    /// Confidence level of the half-widths.
    pub confidence: f64,
    /// One entry per metric.
    pub metrics: Vec<MetricIndices>,
}

/// The `[sensitivity]` settings stored with the dataset in `dir`, if its spec had them.
pub fn configured(dir: &Path) -> Result<Option<Sensitivity>> {
    let Some(m) = crate::output::manifest::Manifest::read(dir)? else { return Ok(None) };
    Ok(m.resolved.get("sensitivity").and_then(|s| serde_json::from_value(s.clone()).ok()))
}

/// Computes the indices of the dataset in `dir`: the metrics and settings of `request`,
/// where given, else those of its spec's `[sensitivity]` table.
pub fn analyze(dir: &Path, request: Option<Sensitivity>) -> Result<Analysis> {
    let data = Dataset::open(dir)?;
    let refuse = |message: String| Error::Refused { dir: dir.to_path_buf(), message };
    let settings = match request.or(configured(dir)?) {
        Some(s) if !s.metrics.is_empty() => s,
        _ => {
            return Err(refuse(
                "name the metrics (--metric peak_roll_deg ...) or give the spec a [sensitivity] table".into(),
            ))
        }
    };
    let bad: Vec<String> = settings.problems().into_iter().map(|(key, m)| format!("{key}: {m}")).collect();
    if !bad.is_empty() {
        return Err(refuse(bad.join("; ")));
    }
    let design = data.sampled.design;
    let boot = Bootstrap {
        resamples: settings.resamples,
        confidence: settings.confidence,
        seed: design.seed as u64,
    };
    let mut metrics = Vec::new();
    for name in &settings.metrics {
        let m = data.metric(name)?;
        let indices = match design.method {
            Method::Saltelli { second_order } => {
                Indices::Sobol(sobol::indices(&m.values, design.dims, second_order, boot).map_err(|e| refuse(format!("{name}: {e}")))?)
            }
            Method::Morris { .. } => Indices::Morris(morris::indices(&design, &m.values, boot).map_err(|e| refuse(format!("{name}: {e}")))?),
            other => {
                return Err(refuse(format!(
                    "a `{}` design has no sensitivity estimator: sample with method saltelli (Sobol' indices) or morris (screening)",
                    other.name()
                )))
            }
        };
        metrics.push(MetricIndices {
            metric: name.clone(),
            column: m.column,
            unit: m.unit,
            runs: design.len(),
            censored: m.censored,
            censored_below: m.censored_below,
            indices,
        });
    }
    let params = data.sampled.params.iter().cloned().zip(data.sampled.units.iter().cloned()).collect();
    Ok(Analysis {
        dir: dir.to_path_buf(),
        method: design.method.name(),
        params,
        resamples: settings.resamples,
        confidence: settings.confidence,
        metrics,
    })
}

/// A request for `metrics` with the default bootstrap, or the values given.
pub fn request(metrics: Vec<String>, resamples: Option<usize>, confidence: Option<f64>) -> Sensitivity {
    Sensitivity {
        metrics,
        resamples: resamples.unwrap_or(DEFAULT_RESAMPLES),
        confidence: confidence.unwrap_or(DEFAULT_CONFIDENCE),
    }
}

/// Computes the indices of `dir` and writes them to `dir/sensitivity.parquet`.
pub fn run(dir: &Path, request: Option<Sensitivity>) -> Result<Analysis> {
    let analysis = analyze(dir, request)?;
    table::write(&analysis, &dir.join(SENSITIVITY))?;
    Ok(analysis)
}
