//! Guards interoperability: a sweep's `runs.parquet` and traces are read, as they are, by
//! the real third-party readers — pyarrow, pandas, Polars and DuckDB — installed into a
//! virtual environment under `target/` that this test prepares itself. The readers must
//! see the schema, row count, metadata and values the Rust side wrote.

use arrow_array::{Array, Float64Array, StringArray};
use rollsweep::engine::{self, Options, Quiet};
use rollsweep::jobs::runs::RunJob;
use rollsweep::sweep::plan::DEFAULT_MAX_RUNS;
use std::path::Path;
use std::process::Command;

mod venv;
use venv::python;

#[test]
fn pyarrow_pandas_polars_and_duckdb_read_the_dataset() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("rb.toml");
    std::fs::write(
        &spec,
        "name = \"rb\"\n[vehicle]\nheight_m = 0.9\n[manoeuvre]\nkind = \"case2\"\namplitude_deg = 8\n\
         [trace]\nenabled = true\nrate_hz = 50\n[[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 70, 85]\n\
         [[axis]]\nparam = \"spring_front_n_per_m\"\nvalues = [40000, 60000]\n",
    )
    .unwrap();
    let plan = rollsweep::sweep::load(&spec, DEFAULT_MAX_RUNS).unwrap();
    let job = RunJob::new(&plan, "rb.toml", "");
    let out = tmp.path().join("out");
    let opts = Options { chunk_size: Some(2), ..Options::new(out.clone(), 2) };
    engine::run(&job, &opts, &Quiet).unwrap();

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/readback/read.py");
    let output = Command::new(python()).arg(&script).arg(&out).output().unwrap();
    assert!(output.status.success(), "reader script failed:\n{}", String::from_utf8_lossy(&output.stderr));
    let seen: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();

    // The Rust side's view.
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    let b = &batches[0];
    let roll: Vec<f64> = b
        .column_by_name("peak_roll_deg")
        .unwrap()
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap()
        .values()
        .to_vec();
    let ids: Vec<String> = b
        .column_by_name("run_id")
        .unwrap()
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap()
        .iter()
        .map(|s| s.unwrap().to_string())
        .collect();
    let columns: Vec<String> = b.schema().fields().iter().map(|f| f.name().clone()).collect();

    let pa = &seen["pyarrow"];
    assert_eq!(pa["rows"], 6);
    assert_eq!(pa["columns"], serde_json::json!(columns));
    assert_eq!(pa["types"]["index"], "uint64");
    assert_eq!(pa["types"]["rollover"], "bool");
    assert_eq!(pa["types"]["spring_front_n_per_m"], "double");
    assert_eq!(pa["metadata"]["rollsweep.spec_hash"], plan.spec_hash);
    assert_eq!(pa["metadata"]["rollsweep.version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(pa["units"]["speed_kmh"], "km/h");
    assert_eq!(pa["units"]["spring_front_n_per_m"], "N/m");
    assert_eq!(pa["peak_roll_deg"], serde_json::json!(roll), "values bit for bit");
    assert_eq!(pa["run_id"], serde_json::json!(ids));

    let pd = &seen["pandas"];
    assert_eq!(pd["rows"], 6);
    assert_eq!(pd["speeds"], serde_json::json!([60.0, 70.0, 85.0]));
    assert!(pd["rollovers"].as_u64().unwrap() >= 1, "case 2 at 85 km/h, h = 0.9 m rolls over");
    assert_eq!(pd["max_peak_ri"], 1.0);

    let pl = &seen["polars"];
    assert_eq!(pl["rows"], 6);
    let mean = roll.iter().sum::<f64>() / roll.len() as f64;
    assert!((pl["mean_peak_roll_deg"].as_f64().unwrap() - mean).abs() < 1e-12);
    assert_eq!(pl["status"], serde_json::json!(["ok"]));

    let dk = &seen["duckdb"];
    assert_eq!(dk["rows"], 6);
    assert_eq!(dk["spec_hash"], plan.spec_hash);
    assert_eq!(dk["trace_runs"], 6);
    let max = roll.iter().fold(0.0_f64, |m, x| m.max(*x));
    assert_eq!(dk["max_peak_roll_deg"].as_f64().unwrap(), max);
    // The trace's sampled peak can only be at or below the refined peak of the summary,
    // and close to it where the roll peaks smoothly (not at a rollover, where it is fast).
    let rollover =
        b.column_by_name("rollover").unwrap().as_any().downcast_ref::<arrow_array::BooleanArray>().unwrap();
    for (i, v) in dk["trace_peak_roll_deg"].as_array().unwrap().iter().enumerate() {
        let sampled = v.as_f64().unwrap();
        assert!(sampled <= roll[i] + 1e-9, "run {i}: trace {sampled} above summary {}", roll[i]);
        if !rollover.value(i) {
            assert!(sampled > roll[i] - 0.01, "run {i}: trace {sampled} vs summary {}", roll[i]);
        }
    }
    assert_eq!(seen["dataset"]["rows"], dk["trace_rows"]);
    assert_eq!(seen["dataset"]["columns"][0], "run_id");
    // Every reader decodes the traces to the values written.
    assert_eq!(pl["trace_rows"], dk["trace_rows"]);
    let roll_deg: Vec<f64> =
        seen["dataset"]["roll_deg"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(roll_deg, trace_roll_deg(&out.join("traces")), "pyarrow reads the bits written");
    let sum: f64 = roll_deg.iter().sum();
    for seen_sum in [&pl["trace_roll_sum"], &dk["trace_roll_sum"]] {
        assert!((seen_sum.as_f64().unwrap() - sum).abs() <= 1e-9 * sum.abs(), "{seen_sum} vs {sum}");
    }
}

/// Every trace file's `roll_deg` under `traces`, files in name order, as arrow-rs reads it.
fn trace_roll_deg(traces: &std::path::Path) -> Vec<f64> {
    let mut files: Vec<_> = std::fs::read_dir(traces).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
        .iter()
        .flat_map(|f| {
            let (_, batches, _) = rollsweep::output::parquet::read_file(f).unwrap();
            batches.into_iter().flat_map(|b| {
                let c = b.column_by_name("roll_deg").unwrap().clone();
                c.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().values().to_vec()
            })
        })
        .collect()
}

/// Every axis form (values, start/stop/step, start/stop/count) and every amplitude form
/// (road-wheel, handwheel, multiple of δ_0.3g), in two grids sharing a point.
const EXACT_SPEC: &str = r#"name = "exact"
speed_kmh = 60
[manoeuvre]
kind = "case2"
[sim]
t_end_s = 1.5
[trace]
enabled = true
rate_hz = 20
[[grid]]
name = "steps"
[[grid.axis]]
param = "height_m"
start = 0.55
stop = 0.65
step = 0.02
[[grid.axis]]
param = "amplitude_deg"
start = 2
stop = 10
step = 1
[[grid]]
name = "counts"
[[grid.axis]]
param = "speed_kmh"
start = 40
stop = 80
count = 5
[[grid.axis]]
param = "handwheel_amplitude_deg"
values = [48, 100, 130.3]
[[grid]]
name = "delta03g"
[[grid.axis]]
param = "amplitude_x_delta03g"
values = [0.7, 1.1]
[[grid]]
name = "shared"
[[grid.axis]]
param = "height_m"
values = [0.57, 0.61]
[[grid.axis]]
param = "amplitude_deg"
values = [3, 6]
"#;

#[test]
fn equality_filters_find_the_values_the_spec_wrote_and_keys_are_unique() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("exact.toml");
    std::fs::write(&spec, EXACT_SPEC).unwrap();
    let plan = rollsweep::sweep::load(&spec, DEFAULT_MAX_RUNS).unwrap();
    let out = tmp.path().join("out");
    engine::run(&RunJob::new(&plan, "exact.toml", EXACT_SPEC), &Options::new(out.clone(), 2), &Quiet)
        .unwrap();

    // (column, literal as written, rows that hold it): 54 + 15 + 2 + 4 runs.
    let checks = serde_json::json!([
        ["height_m", "0.57", 9 + 2],
        ["height_m", "0.59", 9],
        ["height_m", "0.61", 9 + 2],
        ["height_m", "0.63", 9],
        ["amplitude_deg", "3", 6 + 2 + 5],
        ["amplitude_deg", "6", 6 + 2],
        ["amplitude_deg", "7", 6],
        ["handwheel_amplitude_deg", "48", 6 + 2 + 5],
        ["handwheel_amplitude_deg", "96", 6 + 2],
        ["speed_kmh", "50", 3],
        ["speed_kmh", "70", 3],
        ["handwheel_amplitude_deg", "100", 5],
        ["handwheel_amplitude_deg", "130.3", 5],
        ["amplitude_x_delta03g", "1.1", 1],
    ]);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/readback/exact.py");
    let output = Command::new(python()).arg(&script).arg(&out).arg(checks.to_string()).output().unwrap();
    assert!(output.status.success(), "reader script failed:\n{}", String::from_utf8_lossy(&output.stderr));
    let seen: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    for (got, want) in seen["filters"].as_array().unwrap().iter().zip(checks.as_array().unwrap()) {
        assert_eq!(got[2], want[2], "DuckDB: WHERE {} = {}", want[0], want[1]);
        assert_eq!(got[3], want[2], "Polars: col({}) == {}", want[0], want[1]);
    }
    assert_eq!(seen["rows"], plan.total);
    assert_eq!(seen["distinct_run_id"], plan.total, "run_id is unique");
    // The shared grid repeats four runs of the first, and 60 km/h with 48° at the
    // handwheel is the first grid's 3° road-wheel run at h = 0.55 m.
    assert_eq!(seen["repeats"], 5, "repeated runs are found across grids and amplitude forms");
    assert_eq!(seen["repeats_resolved"], 5, "same_as names a row of the dataset");
    assert_eq!(seen["trace_samples"], seen["distinct_samples"], "each sample stored once");
    assert_eq!(seen["traced_runs"], plan.total - 5, "one trace per simulation");
    assert_eq!(seen["untraced_first_runs"], 0);
    assert_eq!(seen["orphan_samples"], 0);
    let meta = &seen["schema_metadata"];
    assert_eq!(meta["rollsweep.spec_hash"], plan.spec_hash, "metadata in the Arrow schema: {meta}");
    assert_eq!(meta["rollsweep.sweep"], "exact");
    assert_eq!(
        seen["trace_schema_metadata"],
        serde_json::json!(["rollsweep.spec_hash", "rollsweep.sweep", "rollsweep.table", "rollsweep.version"])
    );
}
