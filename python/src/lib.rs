//! `import rollsweep`: the engine from Python, a thin layer over the library. Every
//! function takes what the command line takes and means the same: its keyword arguments
//! fill the library's typed requests (`rsw::request`) through serde under the flags' own
//! names, its specs go through the same loader, and results are built as Python objects
//! from the same reports the command line prints; tables come back as
//! `pyarrow.Table`s through the Arrow C stream interface, without a copy. Simulations run
//! with the GIL released, and Ctrl-C stops a sweep between chunks.

use arrow_array::ffi_stream::FFI_ArrowArrayStream;
use arrow_array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, RecordBatchIterator, StringArray};
use arrow_schema::{DataType, Field, Schema};
use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyCapsule, PyDict};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

pyo3::create_exception!(
    rollsweep,
    SpecError,
    PyValueError,
    "A sweep spec is invalid: every problem, with its key and allowed range."
);
pyo3::create_exception!(
    rollsweep,
    RollsweepError,
    PyRuntimeError,
    "The engine could not do what was asked (I/O, a failed run, a locked directory, ...)."
);

/// A library error as the Python exception that fits it, with the CLI's message.
fn py_err(e: rsw::Error) -> PyErr {
    match e {
        rsw::Error::Spec(e) => SpecError::new_err(e.to_string()),
        rsw::Error::Input(e) => PyValueError::new_err(e.to_string()),
        other => RollsweepError::new_err(other.to_string()),
    }
}

/// A request that cannot run, as a `ValueError` whose message names the keywords.
fn request_error(e: rsw::request::Error) -> PyErr {
    PyValueError::new_err(e.message(rsw::request::Surface::Python))
}

/// `batch` as a `pyarrow.Table`: exported through the Arrow C stream interface, so pyarrow
/// takes the buffers as they are.
fn to_table(py: Python<'_>, batch: RecordBatch) -> PyResult<Py<PyAny>> {
    let schema = batch.schema();
    let reader = RecordBatchIterator::new(vec![Ok(batch)], schema);
    let stream = FFI_ArrowArrayStream::new(Box::new(reader));
    let capsule = PyCapsule::new_with_value(py, stream, c"arrow_array_stream")?;
    let reader = py
        .import("pyarrow")?
        .getattr("RecordBatchReader")?
        .call_method1("_import_from_c_capsule", (capsule,))?;
    Ok(reader.call_method0("read_all")?.unbind())
}

/// JSON rows (objects with the same keys) as a record batch: numbers as float64, flags as
/// booleans, the rest as text.
fn rows_to_batch(rows: &[serde_json::Value]) -> PyResult<RecordBatch> {
    let Some(first) = rows.first().and_then(|r| r.as_object()) else {
        return Err(RollsweepError::new_err("no rows"));
    };
    let mut fields = Vec::new();
    let mut columns: Vec<ArrayRef> = Vec::new();
    for (key, sample) in first {
        let cells = rows.iter().map(|r| r.get(key).cloned().unwrap_or(serde_json::Value::Null));
        match sample {
            serde_json::Value::Number(_) => {
                fields.push(Field::new(key, DataType::Float64, true));
                columns.push(Arc::new(cells.map(|v| v.as_f64()).collect::<Float64Array>()));
            }
            serde_json::Value::Bool(_) => {
                fields.push(Field::new(key, DataType::Boolean, true));
                columns.push(Arc::new(cells.map(|v| v.as_bool()).collect::<BooleanArray>()));
            }
            _ => {
                fields.push(Field::new(key, DataType::Utf8, true));
                let text = cells.map(|v| match v {
                    serde_json::Value::Null => None,
                    serde_json::Value::String(s) => Some(s),
                    other => Some(other.to_string()),
                });
                columns.push(Arc::new(text.collect::<StringArray>()));
            }
        }
    }
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)
        .map_err(|e| RollsweepError::new_err(e.to_string()))
}

/// A value of the library (a report, a summary) as Python objects: dicts, lists, floats,
/// ints, strings, built by `pythonize` from its JSON data model, so that a result has the
/// shape and values `--json` prints (arrays as lists, a non-finite number as None).
fn to_py<T: serde::Serialize + ?Sized>(py: Python<'_>, v: &T) -> PyResult<Py<PyAny>> {
    let value = serde_json::to_value(v).map_err(|e| RollsweepError::new_err(e.to_string()))?;
    Ok(pythonize::pythonize(py, &value).map_err(|e| RollsweepError::new_err(e.to_string()))?.unbind())
}

/// The keyword arguments of `function` as the library's request `T`, through serde with
/// the flags' own names. A keyword that is not one of subcommand `command`'s is a
/// TypeError naming the closest; `None` leaves a keyword at its default; a value of the
/// wrong type is a ValueError naming its keyword.
fn request<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    (function, command): (&str, &str),
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    let given = PyDict::new(py);
    for (k, v) in kwargs.into_iter().flat_map(|d| d.iter()) {
        let key: String = k.extract()?;
        if let Some(message) = rsw::cli::stubs::unknown_keyword(function, command, &key) {
            return Err(PyTypeError::new_err(message));
        }
        if !v.is_none() {
            // A path may be any os.PathLike; serde reads it as its text.
            let v = match v.extract::<PathBuf>() {
                Ok(path) if !v.is_instance_of::<pyo3::types::PyString>() => {
                    pyo3::types::PyString::new(py, &path.to_string_lossy()).into_any()
                }
                _ => v,
            };
            given.set_item(rsw::cli::stubs::canonical_keyword(command, &key), v)?;
        }
    }
    pythonize::depythonize::<T>(given.as_any()).map_err(|whole| {
        // serde does not say which keyword of a flattened request was wrong: find it.
        let culprit = given.iter().find_map(|(k, v)| {
            let one = PyDict::new(py);
            one.set_item(&k, v).ok()?;
            pythonize::depythonize::<T>(one.as_any()).err().map(|e| format!("`{k}`: {e}"))
        });
        PyValueError::new_err(culprit.unwrap_or_else(|| whole.to_string()))
    })
}

/// What a call says when the engine panicked: the panic is caught, never crosses into
/// Python, and the interpreter goes on.
const PANICKED: &str =
    "internal error: rollsweep panicked during this call (please report it); nothing else is affected";

/// Runs `work` with the GIL released, a panic caught and raised as [`RollsweepError`].
fn detached<T: Send>(py: Python<'_>, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    py.detach(|| std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)))
        .map_err(|_| RollsweepError::new_err(PANICKED))
}

/// Runs `work` with the GIL released on its own thread, checking for Ctrl-C every 100 ms;
/// on an interrupt it sets `stop`, waits for the work to wind down and raises
/// `KeyboardInterrupt` with `resume`.
fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    resume: &str,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let handle = s.spawn(work);
        let mut interrupted = None;
        // Until the work ends, returning or panicking (a flag it set at its end would never
        // be set by a panic, and this loop would wait for ever).
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
            if interrupted.is_none() {
                if let Err(e) = py.check_signals() {
                    stop.store(true, Ordering::SeqCst);
                    interrupted = Some(e);
                }
            }
        }
        let result = py.detach(|| handle.join()).map_err(|_| RollsweepError::new_err(PANICKED))?;
        match interrupted {
            Some(e) if e.is_instance_of::<PyKeyboardInterrupt>(py) => Err(PyKeyboardInterrupt::new_err(
                format!("interrupted: the chunks under way were finished and kept; {resume}"),
            )),
            Some(e) => Err(e),
            None => Ok(result),
        }
    })
}

/// `sim(**options) -> dict`: one simulation, the same keys and values as `rollsweep sim
/// --json`. Options are the `sim` flags with underscores (`case=2`, `speed_kmh=70`,
/// `height_m=0.6`, `vehicle="bmw_320i"`, `manoeuvre="fishhook"`, `set={...}`,
/// `integrator="rk4"`, ...). `trace=True` adds the time history under "trace" as a
/// pyarrow.Table (at `trace_rate_hz`, default 100).
#[pyfunction]
#[pyo3(signature = (*, trace=false, **options))]
fn sim(py: Python<'_>, trace: bool, options: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    let request: rsw::request::SimRequest = request(py, ("sim", "sim"), options)?;
    let (input, vehicle, out) = detached(py, || request.simulate(trace))?.map_err(request_error)?;
    let result = to_py(py, &rsw::cli::sim_json(&request, &input, &vehicle, &out))?;
    if let Some(t) = &out.trace {
        let batch = rsw::output::trace::single(t, Path::new("trace"))
            .map_err(|e| RollsweepError::new_err(e.to_string()))?;
        result.bind(py).set_item("trace", to_table(py, batch)?)?;
    }
    Ok(result)
}

/// `threshold(**options) -> dict`: one threshold search, the same keys and values as
/// `rollsweep threshold --json`. Options are the `threshold` flags with underscores: the
/// `sim` options for the fixed parameters, and `axis="speed_kmh"`, `range=[40, 200]`,
/// `tolerance=0.05`, `criterion="rollover"`, `ri_at_least=0.9`, `scan_points=17`.
#[pyfunction]
#[pyo3(signature = (**options))]
fn threshold(py: Python<'_>, options: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    let args: rsw::request::ThresholdRequest = request(py, ("threshold", "threshold"), options)?;
    let (plan, row) = detached(py, || rsw::request::threshold(&args))?.map_err(request_error)?;
    to_py(py, &rsw::cli::report::threshold_json(&plan, &row))
}

/// `calibrate(**options) -> dict`: the value of `parameter` in `range` that makes a run's
/// `metric` equal `target`, the same keys and values as `rollsweep calibrate --json`
/// (with `status` and `message` when none is found). Options are the `calibrate` flags
/// with underscores.
#[pyfunction]
#[pyo3(signature = (**options))]
fn calibrate(py: Python<'_>, options: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    let args: rsw::request::CalibrateRequest = request(py, ("calibrate", "calibrate"), options)?;
    let (plan, row) = detached(py, || rsw::request::calibrate(&args))?.map_err(request_error)?;
    to_py(py, &rsw::cli::report::calibration_result_json(&args, &plan, &row))
}

/// `lane_change(standard, **options) -> dict`: the highest entry speed at which the
/// closed-loop driver takes the vehicle through the ISO 3888 track (`"iso3888-1"` or
/// `"iso3888-2"`) without a cone strike or a rollover, with the runs either side of it,
/// the same keys as `rollsweep lane-change --json`. Each side's path comes as a
/// `pyarrow.Table` under `passing["trace"]` and `failing["trace"]`. `chart="x.png"` also
/// draws the path through the cones. Options are the `lane-change` flags with underscores.
#[pyfunction]
#[pyo3(signature = (standard, **options))]
fn lane_change(py: Python<'_>, standard: &str, options: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    use rsw::model::quantity::Choice;
    let standard = rsw::model::course::Standard::from_name(standard).ok_or_else(|| {
        let names = <rsw::model::course::Standard as Choice>::names();
        PyValueError::new_err(format!("standard `{standard}` is not one of: {names}"))
    })?;
    let keywords: LaneChangeKeywords = request(py, ("lane_change", "lane-change"), options)?;
    let args = rsw::request::LaneChangeRequest { standard, ..keywords.request };
    let report = detached(py, || rsw::request::lane_change(&args))?.map_err(request_error)?;
    if let Some(path) = &keywords.out {
        rsw::plot::render::render(&report, path, (1400, 900)).map_err(|e| py_err(e.into()))?;
    }
    let result = to_py(py, &report)?;
    for (key, drive) in [("passing", &report.passing), ("failing", &report.failing)] {
        if let Some(d) = drive {
            let batch = rsw::output::trace::single(&d.trace, Path::new("trace"))
                .map_err(|e| RollsweepError::new_err(e.to_string()))?;
            result.bind(py).get_item(key)?.set_item("trace", to_table(py, batch)?)?;
        }
    }
    Ok(result)
}

/// `tyre(file, **options) -> dict`: a tyre property file (.tir, MF 6.1/6.2) evaluated over
/// every combination of `fz_n`, `slip_deg`, `camber_deg` and `pressure_kpa` (lists), the
/// same keys as `rollsweep tyre --json`: `points` (F_y, M_x, M_z at each), `loads` (the
/// cornering stiffness and friction at each load). `chart="x.png"` also draws the curves.
#[pyfunction]
#[pyo3(signature = (file, **options))]
fn tyre(py: Python<'_>, file: PathBuf, options: Option<&Bound<'_, PyDict>>) -> PyResult<Py<PyAny>> {
    let keywords: TyreKeywords = request(py, ("tyre", "tyre"), options)?;
    let args = rsw::request::TyreRequest { file, ..keywords.request };
    let chart = keywords.chart.is_some();
    let (view, curves) = detached(py, || rsw::request::tyre(&args, chart))?.map_err(request_error)?;
    if let (Some(path), Some(curves)) = (&keywords.chart, curves) {
        rsw::plot::render::render(&rsw::plot::tyre::Curves(curves), path, (1200, 1000))
            .map_err(|e| py_err(e.into()))?;
    }
    to_py(py, &view)
}

/// The keywords of `tyre`: the points and where to draw the chart.
#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct TyreKeywords {
    #[serde(flatten)]
    request: rsw::request::TyreRequest,
    chart: Option<PathBuf>,
}

/// The keywords of `lane_change`: the request and where to draw its chart.
#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct LaneChangeKeywords {
    #[serde(flatten)]
    request: rsw::request::LaneChangeRequest,
    out: Option<PathBuf>,
}

/// The spec as (label, text): a path to a TOML file, TOML text, or a dict with the TOML's
/// structure.
fn spec_text(spec: &Bound<'_, PyAny>) -> PyResult<(PathBuf, String)> {
    if let Ok(s) = spec.extract::<String>() {
        let p = PathBuf::from(&s);
        if !s.contains('\n') && p.is_file() {
            let text = std::fs::read_to_string(&p)
                .map_err(|e| PyValueError::new_err(format!("{}: {e}", p.display())))?;
            return Ok((p, text));
        }
        if !s.contains('\n') && !s.contains('=') {
            return Err(PyValueError::new_err(format!(
                "{s}: no such spec file (give a path, TOML text or a dict)"
            )));
        }
        return Ok((PathBuf::from("<spec>"), s));
    }
    if let Ok(os) = spec.extract::<PathBuf>() {
        let text = std::fs::read_to_string(&os)
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", os.display())))?;
        return Ok((os, text));
    }
    let value: toml::Value =
        pythonize::depythonize(spec).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let text = toml::to_string(&value)
        .map_err(|e| PyValueError::new_err(format!("the dict is not a TOML table: {e}")))?;
    Ok((PathBuf::from("<spec>"), text))
}

/// The spec (see [`spec_text`]) and its validated plan: (label, text, plan).
fn planned(spec: &Bound<'_, PyAny>, max_runs: u64) -> PyResult<(PathBuf, String, rsw::Plan)> {
    let (path, text) = spec_text(spec)?;
    let plan = rsw::sweep::load_text(&path, &text, max_runs).map_err(|e| py_err(e.into()))?;
    Ok((path, text, plan))
}

/// A results table written to `path`, whole, as a pyarrow.Table.
fn table_file(py: Python<'_>, path: &Path) -> PyResult<Py<PyAny>> {
    let (schema, batches, _) = rsw::output::parquet::read_file(path).map_err(|e| py_err(e.into()))?;
    let batch = arrow_select::concat::concat_batches(&schema, &batches)
        .map_err(|e| RollsweepError::new_err(e.to_string()))?;
    to_table(py, batch)
}

/// `sweep(spec, out=None, threads=None, progress=True, max_runs=10_000_000) -> pyarrow.Table`:
/// a sweep spec (a path, TOML text, or a dict with the TOML's structure) run on every core
/// (or `threads`). With `out`, the dataset is written exactly as `rollsweep sweep --out`
/// writes it, resumable, and its main table returned; without it everything stays in
/// memory (no traces). Ctrl-C stops between chunks (what was written stays on disk).
#[pyfunction]
#[pyo3(signature = (spec, out=None, threads=None, progress=true, max_runs=10_000_000, shard=None))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    out: Option<PathBuf>,
    threads: Option<usize>,
    progress: bool,
    max_runs: u64,
    shard: Option<(u64, u64)>,
) -> PyResult<Py<PyAny>> {
    let shard = shard
        .map(|(k, n)| rsw::engine::shard::Shard::new(k, n))
        .transpose()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    if shard.is_some() && out.is_none() {
        return Err(PyValueError::new_err("shard= needs out=: a shard writes its part of the dataset there"));
    }
    let request = rsw::request::SweepRequest {
        out: out.clone(),
        threads: rsw::request::Threads { count: threads },
        max_runs,
        shard,
        ..Default::default()
    };
    // Python reads no scheduler environment: a shard is what shard= says.
    let shard = request.check(1, |_| None).map_err(request_error)?;
    let (path, text, plan) = planned(spec, max_runs)?;
    let stop = Arc::new(AtomicBool::new(false));
    let bar = rsw::cli::progress::Bar::new(plan.study.item_unit(), progress);
    let threads = threads.unwrap_or(0);
    match out {
        Some(dir) => {
            let resume = format!("call sweep again with out={:?} to resume", dir.display().to_string());
            let loaded = rsw::request::sweep::Loaded { file: path, text, plan };
            let opts = request.options(&loaded.plan, Path::new(""), threads, shard, stop.clone());
            let report = interruptible(py, &stop, &resume, || loaded.run(&opts, &bar))?.map_err(py_err)?;
            if shard.is_some() && report.complete {
                // A shard leaves its parts for merge(); it has no table of its own.
                return Ok(py.None());
            }
            if !report.complete {
                return Err(RollsweepError::new_err(format!("{}: the sweep is not complete", dir.display())));
            }
            // The table the engine wrote, as its manifest names it.
            let manifest = rsw::output::manifest::Manifest::read(&dir)
                .map_err(|e| py_err(e.into()))?
                .ok_or_else(|| RollsweepError::new_err(format!("{}: no manifest.json", dir.display())))?;
            table_file(py, &dir.join(format!("{}.parquet", manifest.table)))
        }
        None => {
            let collected =
                interruptible(py, &stop, "nothing was written (give out= to keep partial results)", || {
                    rsw::jobs::collect_plan(
                        &plan,
                        &path.display().to_string(),
                        &text,
                        threads,
                        Some(&stop),
                        &bar,
                    )
                })?
                .map_err(|e| py_err(e.into()))?;
            to_table(py, collected.batch)
        }
    }
}

/// A validated sweep spec, not run: what `rollsweep plan` reports, and its shards.
#[pyclass(frozen, module = "rollsweep")]
struct Plan {
    /// The sweep's name.
    #[pyo3(get)]
    name: String,
    /// Items in the plan (runs, or threshold searches, or calibrations).
    #[pyo3(get)]
    runs: u64,
    /// What one item is: `runs`, `searches` or `calibrations`.
    #[pyo3(get)]
    items: String,
    /// SHA-256 of the resolved spec, which names its datasets.
    #[pyo3(get)]
    spec_hash: String,
    /// The estimate of `rollsweep plan --json`: wall time, evaluations, bytes.
    #[pyo3(get)]
    estimate: Py<PyAny>,
}

#[pymethods]
impl Plan {
    /// The `n` shards of the sweep as `(i, n)` pairs, each what `sweep(..., shard=(i, n))`
    /// takes: shard i computes every n-th chunk from chunk i.
    fn shards(&self, n: u64) -> PyResult<Vec<(u64, u64)>> {
        rsw::engine::shard::Shard::new(0, n).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok((0..n).map(|k| (k, n)).collect())
    }

    fn __repr__(&self) -> String {
        format!(
            "<rollsweep.Plan {:?}: {} {}, spec hash {}>",
            self.name,
            self.runs,
            self.items,
            &self.spec_hash[..16]
        )
    }
}

/// `plan(spec, threads=None, max_runs=10_000_000) -> Plan`: the spec checked and planned,
/// as `rollsweep plan` does, without running anything: its item count, spec hash and
/// estimated cost, and `shards(n)`.
#[pyfunction]
#[pyo3(signature = (spec, threads=None, max_runs=10_000_000))]
fn plan(py: Python<'_>, spec: &Bound<'_, PyAny>, threads: Option<usize>, max_runs: u64) -> PyResult<Plan> {
    let (_, _, plan) = planned(spec, max_runs)?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads.unwrap_or(cores).max(1);
    let est = detached(py, || {
        rsw::sweep::estimate::estimate(&plan, threads, rsw::sweep::estimate::measure_ns_per_rhs())
    })?;
    let json = rsw::cli::report::plan_json(&plan, &est, threads);
    Ok(Plan {
        name: plan.name.clone(),
        runs: plan.total,
        items: plan.study.item_unit().to_string(),
        spec_hash: plan.spec_hash.clone(),
        estimate: to_py(py, &json["estimate"])?,
    })
}

/// `merge(out) -> pyarrow.Table`: the shards of a sweep in `out` merged into its final
/// table, as `rollsweep merge` does (every item checked to be there once), returned.
#[pyfunction]
fn merge(py: Python<'_>, out: PathBuf) -> PyResult<Py<PyAny>> {
    let report = detached(py, || rsw::engine::merge::merge(&out))?.map_err(|e| py_err(e.into()))?;
    table_file(py, &out.join(format!("{}.parquet", report.table)))
}

/// `report(dir, out=None) -> str`: the self-contained HTML page of the results directory
/// `dir`, as `rollsweep report` writes it (default `dir/report.html`); returns its path.
#[pyfunction]
#[pyo3(signature = (dir, out=None))]
fn report(py: Python<'_>, dir: PathBuf, out: Option<PathBuf>) -> PyResult<String> {
    let page = detached(py, || rsw::report::write(&dir, out.as_deref()))?.map_err(|e| py_err(e.into()))?;
    Ok(page.path.display().to_string())
}

/// `runs(spec, indices, threads=None, max_runs=10_000_000) -> pyarrow.Table`: the items
/// `indices` of the spec's plan computed in memory, without a directory: the rows its
/// table would hold at those indices, in the order given. What a `dask.dataframe` or a
/// Ray Data pipeline maps over.
#[pyfunction]
#[pyo3(signature = (spec, indices, threads=None, max_runs=10_000_000))]
fn runs(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    indices: Vec<u64>,
    threads: Option<usize>,
    max_runs: u64,
) -> PyResult<Py<PyAny>> {
    let (path, text, plan) = planned(spec, max_runs)?;
    let label = path.display().to_string();
    let batch =
        detached(py, || rsw::jobs::collect_items(&plan, &label, &text, &indices, threads.unwrap_or(0)))?
            .map_err(|e| py_err(e.into()))?;
    to_table(py, batch)
}

/// `sensitivity(dir, metrics=None, resamples=None, confidence=None) -> pyarrow.Table`: the
/// Sobol' or Morris indices of a finished sampled dataset, as `rollsweep sensitivity`
/// computes them (and writes `dir/sensitivity.parquet`); defaults from the spec's
/// `[sensitivity]` table.
#[pyfunction]
#[pyo3(signature = (dir, metrics=None, resamples=None, confidence=None))]
fn sensitivity(
    py: Python<'_>,
    dir: PathBuf,
    metrics: Option<Vec<String>>,
    resamples: Option<usize>,
    confidence: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let configured = rsw::sensitivity::configured(&dir).map_err(|e| py_err(e.into()))?;
    let metrics = metrics.or(configured.as_ref().map(|c| c.metrics.clone())).unwrap_or_default();
    let request = rsw::sensitivity::request(
        metrics,
        resamples.or(configured.as_ref().map(|c| c.resamples)),
        confidence.or(configured.as_ref().map(|c| c.confidence)),
    );
    let analysis =
        detached(py, || rsw::sensitivity::run(&dir, Some(request)))?.map_err(|e| py_err(e.into()))?;
    let rows = rsw::sensitivity::table::rows(&analysis);
    let batch = rsw::sensitivity::table::definition()
        .batch(&rows)
        .map_err(|e| RollsweepError::new_err(e.to_string()))?;
    to_table(py, batch)
}

/// `vehicles(vehicle=None) -> pyarrow.Table`: the vehicle library, or the static measures
/// of `vehicle` (a vehicle file or library name, or a list of them), as `rollsweep
/// vehicles [--vehicle FILE ...] --json`.
#[pyfunction]
#[pyo3(signature = (vehicle=None))]
fn vehicles(py: Python<'_>, vehicle: Option<&Bound<'_, PyAny>>) -> PyResult<Py<PyAny>> {
    let references: Vec<PathBuf> = match vehicle {
        None => Vec::new(),
        Some(v) => match v.extract::<PathBuf>() {
            Ok(one) => vec![one],
            Err(_) => v.extract::<Vec<PathBuf>>().map_err(|_| {
                PyTypeError::new_err("vehicles() `vehicle` must be a str, a path, or a list of them")
            })?,
        },
    };
    let references: Vec<String> = references.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let summaries = detached(py, || rsw::scenario::vehicles::summaries(&references, Path::new(".")))?
        .map_err(|e| match e {
            rsw::scenario::Error::Io { ref cause, .. } if cause.kind() == std::io::ErrorKind::NotFound => {
                PyFileNotFoundError::new_err(e.to_string())
            }
            other => PyValueError::new_err(other.to_string()),
        })?;
    let rows = serde_json::to_value(summaries).expect("JSON of plain data");
    to_table(py, rows_to_batch(rows.as_array().expect("a list"))?)
}

/// `params() -> pyarrow.Table`: every vehicle parameter with its unit, default and allowed
/// range, as `rollsweep params --json`.
#[pyfunction]
fn params(py: Python<'_>) -> PyResult<Py<PyAny>> {
    let rows = rsw::cli::report::params_json();
    to_table(py, rows_to_batch(rows.as_array().expect("a list"))?)
}

/// The module.
#[pymodule]
fn rollsweep(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // An environment variable that would silently do nothing is refused at import.
    rsw::engine::environment::check().map_err(|e| PyValueError::new_err(e.to_string()))?;
    m.add("SpecError", m.py().get_type::<SpecError>())?;
    m.add("RollsweepError", m.py().get_type::<RollsweepError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(sim, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(threshold, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(lane_change, m)?)?;
    m.add_function(wrap_pyfunction!(tyre, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(vehicles, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(runs, m)?)?;
    m.add_class::<Plan>()?;
    Ok(())
}
