//! The trace file: one column per traced quantity (units in the names and as field
//! metadata), optionally led by a `run_id` column when traces of many runs share a file.

use super::parquet::field;
use crate::output::{Error, Result};
use crate::sim::trace::{Trace, SPEED_COLUMNS, TRACE_COLUMNS};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Schema, SchemaRef};
use std::path::Path;
use std::sync::Arc;

/// The trace schema, with a leading `run_id` column if `with_run_id`, and the last
/// columns `speed_kmh` and `ax_g` if `speed` (null for the runs at constant speed).
pub fn schema(with_run_id: bool, speed: bool) -> SchemaRef {
    let mut fields = Vec::new();
    if with_run_id {
        fields.push(field("run_id", DataType::Utf8, false, ""));
    }
    for (name, unit, _) in TRACE_COLUMNS {
        fields.push(field(name, DataType::Float64, false, unit));
    }
    if speed {
        for (name, unit, _) in SPEED_COLUMNS {
            fields.push(field(name, DataType::Float64, true, unit));
        }
    }
    Arc::new(Schema::new(fields))
}

/// One record batch holding `traces`, each tagged with its run id if ids are given.
pub fn batch(traces: &[(&str, &Trace)], with_run_id: bool, speed: bool, path: &Path) -> Result<RecordBatch> {
    let mut columns: Vec<ArrayRef> = Vec::new();
    if with_run_id {
        let ids: Vec<&str> = traces.iter().flat_map(|(id, t)| std::iter::repeat_n(*id, t.len())).collect();
        columns.push(Arc::new(StringArray::from(ids)));
    }
    for c in 0..TRACE_COLUMNS.len() {
        let values: Vec<f64> = traces.iter().flat_map(|(_, t)| t.columns[c].iter().copied()).collect();
        columns.push(Arc::new(Float64Array::from(values)));
    }
    for (name, ..) in SPEED_COLUMNS.iter().filter(|_| speed) {
        let values: Vec<Option<f64>> = traces
            .iter()
            .flat_map(|(_, t)| match t.column(name) {
                Some(v) => v.iter().map(|x| Some(*x)).collect::<Vec<_>>(),
                None => vec![None; t.len()],
            })
            .collect();
        columns.push(Arc::new(Float64Array::from(values)));
    }
    RecordBatch::try_new(schema(with_run_id, speed), columns)
        .map_err(|e| Error::Arrow { path: path.to_path_buf(), cause: e })
}

/// One run's trace as a record batch (no `run_id` column; `speed_kmh` and `ax_g` where its
/// speed is a state), `path` naming it in errors.
pub fn single(trace: &Trace, path: &Path) -> Result<RecordBatch> {
    batch(&[("", trace)], false, trace.column(SPEED_COLUMNS[0].0).is_some(), path)
}

/// Writes one run's trace to `path` (no `run_id` column) with `metadata`.
pub fn write_single(path: &Path, trace: &Trace, metadata: &[(String, String)]) -> Result<()> {
    let b = single(trace, path)?;
    super::parquet::write_file(path, b.schema(), &[b], metadata)
}
