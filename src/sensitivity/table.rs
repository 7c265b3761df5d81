//! `sensitivity.parquet`: one row per metric and parameter (and per pair, for S2), with
//! the Sobol' or Morris columns the method gives and nulls in the others; the counts of
//! runs and censored rows beside the indices. Units are in the field metadata: indices are
//! fractions of the output variance ("1"); Morris effects are in the metric's unit per
//! step Δ of the unit-scaled parameter (`metric_unit` says which).

use super::{Analysis, Indices, MetricIndices};
use crate::output::table::{Cell, Column, Kind, TableDef};
use crate::output::{META_VERSION, VERSION};
use std::path::Path;

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IndexRow {
    /// Metric as asked.
    pub metric: String,
    /// Its unit.
    pub metric_unit: String,
    /// `saltelli` or `morris`.
    pub method: String,
    /// The parameter (the first of a pair for S2).
    pub parameter: String,
    /// The second parameter of an S2 row.
    pub parameter_2: Option<String>,
    /// Values by column name: s1, s1_conf, st, st_conf, s2, s2_conf, mu, mu_star, mu_star_conf, sigma.
    pub values: [Option<f64>; 10],
    /// Rows used, and how many were censored.
    pub runs: u64,
    /// Censored rows.
    pub censored: u64,
    /// Of the censored rows, those below the range.
    pub censored_below: u64,
}

/// The value columns, in order, with their units and meanings.
pub const VALUE_COLUMNS: [(&str, &str, &str); 10] = [
    ("s1", "1", "First-order Sobol' index (saltelli)."),
    ("s1_conf", "1", "Half-width of the bootstrap confidence interval of s1."),
    ("st", "1", "Total-order Sobol' index (saltelli)."),
    ("st_conf", "1", "Half-width of the bootstrap confidence interval of st."),
    ("s2", "1", "Second-order Sobol' index of the pair (saltelli, second_order)."),
    ("s2_conf", "1", "Half-width of the bootstrap confidence interval of s2."),
    ("mu", "metric_unit", "Mean elementary effect (morris), in the metric's unit."),
    ("mu_star", "metric_unit", "Mean absolute elementary effect (morris), in the metric's unit."),
    ("mu_star_conf", "metric_unit", "Half-width of the bootstrap confidence interval of mu_star."),
    ("sigma", "metric_unit", "Standard deviation of the elementary effects (morris), in the metric's unit."),
];

/// The rows of an analysis: per metric, each parameter, then each pair with S2.
pub fn rows(a: &Analysis) -> Vec<IndexRow> {
    a.metrics.iter().flat_map(|m| metric_rows(a, m)).collect()
}

fn metric_rows(a: &Analysis, m: &MetricIndices) -> Vec<IndexRow> {
    let row = |parameter: usize, parameter_2: Option<usize>, values: [Option<f64>; 10]| IndexRow {
        metric: m.metric.clone(),
        metric_unit: m.unit.clone(),
        method: a.method.to_string(),
        parameter: a.params[parameter].0.clone(),
        parameter_2: parameter_2.map(|k| a.params[k].0.clone()),
        values,
        runs: m.runs,
        censored: m.censored,
        censored_below: m.censored_below,
    };
    let n = None;
    match &m.indices {
        Indices::Sobol(s) => {
            let mut out: Vec<IndexRow> = (0..a.params.len())
                .map(|j| {
                    row(
                        j,
                        None,
                        [
                            Some(s.s1[j]),
                            Some(s.s1_conf[j]),
                            Some(s.st[j]),
                            Some(s.st_conf[j]),
                            n,
                            n,
                            n,
                            n,
                            n,
                            n,
                        ],
                    )
                })
                .collect();
            out.extend(
                s.s2.iter().map(|&(j, k, v, c)| row(j, Some(k), [n, n, n, n, Some(v), Some(c), n, n, n, n])),
            );
            out
        }
        Indices::Morris(s) => (0..a.params.len())
            .map(|j| {
                row(
                    j,
                    None,
                    [
                        n,
                        n,
                        n,
                        n,
                        n,
                        n,
                        Some(s.mu[j]),
                        Some(s.mu_star[j]),
                        Some(s.mu_star_conf[j]),
                        Some(s.sigma[j]),
                    ],
                )
            })
            .collect(),
    }
}

/// The table definition.
pub fn definition() -> TableDef<IndexRow> {
    let text = |name: &'static str, nullable: bool, get: fn(&IndexRow) -> Option<String>, doc| {
        Column::new(name, "", Kind::Str, nullable, Box::new(move |r: &IndexRow| Cell::Str(get(r)))).doc(doc)
    };
    let mut cols = vec![
        text(
            "metric",
            false,
            |r| Some(r.metric.clone()),
            "The metric analysed, a column of the runs or thresholds.",
        ),
        text("metric_unit", false, |r| Some(r.metric_unit.clone()), "The metric's unit."),
        text("method", false, |r| Some(r.method.clone()), "`saltelli` or `morris`."),
        text(
            "parameter",
            false,
            |r| Some(r.parameter.clone()),
            "The sampled parameter (the first of the pair of an s2 row).",
        ),
        text(
            "parameter_2",
            true,
            |r| r.parameter_2.clone(),
            "The second parameter of an s2 row; null otherwise.",
        ),
    ];
    for (i, (name, unit, doc)) in VALUE_COLUMNS.into_iter().enumerate() {
        cols.push(
            Column::new(name, unit, Kind::F64, true, Box::new(move |r: &IndexRow| Cell::F64(r.values[i])))
                .doc(doc),
        );
    }
    cols.push(
        Column::new("runs", "", Kind::U64, false, Box::new(|r: &IndexRow| Cell::U64(Some(r.runs))))
            .doc("Rows of the design the estimate used."),
    );
    cols.push(
        Column::new("censored", "", Kind::U64, false, Box::new(|r: &IndexRow| Cell::U64(Some(r.censored))))
            .doc("Rows of a search censored at a bound of its range: not reached in range (taken at the range's upper bound) or met already at its start (`below_range`, taken at its lower bound)."),
    );
    cols.push(
        Column::new(
            "censored_below_range",
            "",
            Kind::U64,
            false,
            Box::new(|r: &IndexRow| Cell::U64(Some(r.censored_below))),
        )
        .doc("Of `censored`, the rows met already at the range's start, taken at its lower bound."),
    );
    TableDef::new(cols)
}

/// Writes the analysis to `path` atomically, with the settings in the file metadata.
pub fn write(a: &Analysis, path: &Path) -> crate::output::Result<()> {
    let def = definition();
    let batch = def
        .batch(&rows(a))
        .map_err(|e| crate::output::Error::Arrow { path: path.to_path_buf(), cause: e })?;
    let settings = serde_json::json!({
        "method": a.method,
        "resamples": a.resamples,
        "confidence": a.confidence,
        "parameters": a.params.iter().map(|(p, u)| serde_json::json!({"name": p, "unit": u})).collect::<Vec<_>>(),
        "estimators": if a.method == "saltelli" {
            "S1 Saltelli (2010), ST Jansen (1999), S2 Saltelli (2002); outputs standardised as SALib 1.6; half-widths z*sd over bootstrap resamples of the base points"
        } else {
            "Morris (1991) elementary effects per step delta = p/(2(p-1)) of the unit-scaled parameter, as SALib 1.6 (unscaled); mu_star half-width z*sd over bootstrap resamples"
        },
    });
    let meta = [
        (META_VERSION.to_string(), VERSION.to_string()),
        ("rollsweep.sensitivity".to_string(), settings.to_string()),
    ];
    crate::output::parquet::write_file(path, def.schema(), &[batch], &meta)
}
