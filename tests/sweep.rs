//! Guards the sweep engine: identical output whatever the thread count, resume after a
//! kill -9 with nothing lost or duplicated, refusal to mix two sweeps in one directory,
//! failed runs kept as rows with a non-zero exit, and the dataset's layout.

use arrow_array::{Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array};
use rollsweep::engine::{self, Options, Quiet};
use rollsweep::jobs::runs::RunJob;
use rollsweep::output::parquet::read_file;
use rollsweep::sweep::plan::DEFAULT_MAX_RUNS;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn write_spec(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// 40 runs of case 3: speed × height, with traces.
const SMALL: &str = r#"
name = "small"
[manoeuvre]
kind = "case3"
[trace]
enabled = true
rate_hz = 20
[[axis]]
param = "speed_kmh"
start = 50
stop = 140
step = 10
[[axis]]
param = "height_m"
values = [0.5, 0.7, 0.9, 1.1]
"#;

fn run_lib(spec: &Path, out: &Path, threads: usize, max_chunks: Option<u64>) -> engine::Report {
    let plan = rollsweep::sweep::load(spec, DEFAULT_MAX_RUNS).unwrap();
    let text = std::fs::read_to_string(spec).unwrap();
    let job = RunJob::new(&plan, &spec.display().to_string(), &text);
    let opts = Options {
        out_dir: out.to_path_buf(),
        threads,
        overwrite: false,
        chunk_size: Some(3),
        max_chunks,
        shard: None,
        stop: None,
    };
    engine::run(&job, &opts, &Quiet).unwrap()
}

/// The whole file as one batch.
fn table(path: &Path) -> RecordBatch {
    let (schema, batches, _) = read_file(path).unwrap();
    arrow_select::concat::concat_batches(&schema, &batches).unwrap()
}

fn col<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> &'a T {
    b.column_by_name(name).unwrap_or_else(|| panic!("no column {name}")).as_any().downcast_ref::<T>().unwrap()
}

#[test]
fn output_is_identical_at_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), "small", SMALL);
    let (a, b) = (tmp.path().join("t1"), tmp.path().join("t2"));
    let ra = run_lib(&spec, &a, 1, None);
    let rb = run_lib(&spec, &b, 2, None);
    assert!(ra.complete && rb.complete);
    assert_eq!((ra.total, ra.computed), (40, 40));
    // The very bytes agree, not just the values.
    assert_eq!(
        std::fs::read(a.join("runs.parquet")).unwrap(),
        std::fs::read(b.join("runs.parquet")).unwrap()
    );
    for c in 0..14 {
        let name = format!("traces/chunk-{c:08}.parquet");
        assert_eq!(std::fs::read(a.join(&name)).unwrap(), std::fs::read(b.join(&name)).unwrap(), "{name}");
    }
    assert!(!a.join("parts").exists(), "parts are compacted away");
}

#[test]
fn runs_table_describes_every_row() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), "small", SMALL);
    let out = tmp.path().join("out");
    run_lib(&spec, &out, 2, None);
    let (schema, batches, meta) = read_file(&out.join("runs.parquet")).unwrap();
    let b = &batches[0];
    assert_eq!(b.num_rows(), 40);
    let index = col::<UInt64Array>(b, "index");
    assert!((0..40).all(|i| index.value(i) == i as u64), "rows in plan order");
    let speed = col::<Float64Array>(b, "speed_kmh");
    let height = col::<Float64Array>(b, "height_m");
    assert_eq!((speed.value(5), height.value(5)), (60.0, 0.7));
    assert_eq!(col::<StringArray>(b, "manoeuvre").value(0), "case3");
    assert_eq!(col::<StringArray>(b, "kinematics").value(0), "body");
    let amp = col::<Float64Array>(b, "amplitude_deg").value(0);
    assert!((amp - rollsweep::scenario::CASE3_AMPLITUDE_DEG).abs() < 1e-12);
    assert!(col::<StringArray>(b, "status").iter().all(|s| s == Some("ok")));
    assert_eq!(col::<StringArray>(b, "message").null_count(), 40);
    // Units ride along as field metadata; spec hash and version as file metadata.
    assert_eq!(schema.field_with_name("peak_roll_deg").unwrap().metadata()["unit"], "deg");
    assert_eq!(schema.field_with_name("speed_kmh").unwrap().metadata()["unit"], "km/h");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(meta["rollsweep.spec_hash"], manifest["spec_hash"].as_str().unwrap());
    assert_eq!(meta["rollsweep.version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["total"], 40);
    assert!(manifest["spec_text"].as_str().unwrap().contains("name = \"small\""));
    // The same physics as a single `sim` run.
    let single = rollsweep::sim::simulate(&rollsweep::sim::RunInput {
        vehicle: rollsweep::model::params::VehicleParams { height_m: 0.7, ..Default::default() },
        manoeuvre: rollsweep::model::manoeuvre::Manoeuvre::Case3 {
            amplitude_rad: rollsweep::scenario::CASE3_AMPLITUDE_DEG.to_radians(),
        },
        speed_kmh: 60.0,
        config: rollsweep::sim::SimConfig::default(),
    })
    .unwrap();
    assert_eq!(col::<Float64Array>(b, "peak_roll_deg").value(5), single.summary.peak_roll_deg);
    // Traces: one file per chunk, each sample tagged with its run.
    let tb = table(&out.join("traces/chunk-00000001.parquet"));
    assert_eq!(tb.schema().field(0).name(), "run_id");
    // Runs 3, 4, 5, sampled at 20 Hz until they end (at rollover, or 12 s).
    let t_final = col::<Float64Array>(b, "t_final_s");
    let expected: usize = (3..6).map(|i| (t_final.value(i) * 20.0 + 1e-9).floor() as usize + 1).sum();
    assert_eq!(tb.num_rows(), expected);
    let ids = col::<StringArray>(&tb, "run_id");
    assert_eq!(ids.value(0), col::<StringArray>(b, "run_id").value(3));
    assert_eq!(ids.value(tb.num_rows() - 1), col::<StringArray>(b, "run_id").value(5));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), "small", SMALL);
    let (whole, split) = (tmp.path().join("whole"), tmp.path().join("split"));
    run_lib(&spec, &whole, 2, None);
    let first = run_lib(&spec, &split, 2, Some(5));
    assert!(!first.complete);
    assert_eq!(first.computed, 15);
    let second = run_lib(&spec, &split, 1, None);
    assert!(second.complete);
    assert_eq!((second.resumed, second.computed), (15, 25));
    // The uninterrupted sweep streamed its table; the resumed one compacted its parts:
    // the files are the same, byte for byte.
    assert_eq!(
        std::fs::read(whole.join("runs.parquet")).unwrap(),
        std::fs::read(split.join("runs.parquet")).unwrap()
    );
    let third = run_lib(&spec, &split, 2, None);
    assert_eq!(third.computed, 0, "a complete sweep computes nothing");
}

/// Enough runs that the sweep is still going when it is killed.
const LONG: &str = r#"
name = "long"
[manoeuvre]
kind = "case2"
[[axis]]
param = "speed_kmh"
start = 40
stop = 139
step = 1
[[axis]]
param = "height_m"
start = 0.4
stop = 1.3
step = 0.05
"#;

#[test]
fn a_sweep_killed_with_sigkill_resumes_without_loss_or_duplicates() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write_spec(tmp.path(), "long", LONG);
    let (killed, whole) = (tmp.path().join("killed"), tmp.path().join("whole"));
    let args = |out: &Path| {
        let mut c = bin();
        c.args([
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--chunk-size",
            "20",
        ]);
        c
    };
    // Paused before its 20th file operation, with parts written and more to come, it is
    // killed at a known point rather than at a time.
    let mut child = args(&killed)
        .env("ROLLSWEEP_PAUSE_AT_FILE_OP", "20")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::BufRead;
    let stderr = std::io::BufReader::new(child.stderr.take().unwrap());
    let paused = stderr.lines().any(|l| l.unwrap().starts_with("rollsweep: paused before file operation"));
    assert!(paused, "the sweep ended without pausing");
    let parts = std::fs::read_dir(killed.join("parts")).map(|d| d.count()).unwrap_or(0);
    assert!(parts >= 3, "{parts} parts written before operation 20");
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!killed.join("runs.parquet").exists(), "the sweep was killed before it finished");
    let manifest = std::fs::read_to_string(killed.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"status\": \"running\""));

    let out = args(&killed).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("resumed"), "{text}");
    assert!(args(&whole).status().unwrap().success());
    let (a, b) = (table(&killed.join("runs.parquet")), table(&whole.join("runs.parquet")));
    assert_eq!(a.num_rows(), 1900);
    assert_eq!(a, b, "the resumed dataset equals an uninterrupted one");
    let index = col::<UInt64Array>(&a, "index");
    assert!((0..a.num_rows()).all(|i| index.value(i) == i as u64), "each planned run exactly once");
}

#[test]
fn another_sweeps_directory_is_refused_and_overwrite_replaces_it() {
    let tmp = tempfile::tempdir().unwrap();
    let a = write_spec(tmp.path(), "a", "name = \"a\"\n[manoeuvre]\nkind = \"case1\"\n");
    let b = write_spec(tmp.path(), "b", "name = \"b\"\n[manoeuvre]\nkind = \"case2\"\n");
    let out = tmp.path().join("out");
    let run = |spec: &Path, extra: &[&str]| {
        bin()
            .args(["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
            .args(extra)
            .output()
            .unwrap()
    };
    assert!(run(&a, &[]).status.success());
    let refused = run(&b, &[]);
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8(refused.stderr).unwrap();
    assert!(err.contains("holds the results of another sweep (`a`"), "{err}");
    assert!(err.contains("use --overwrite to replace them"), "{err}");
    let replaced = run(&b, &["--overwrite"]);
    assert!(replaced.status.success());
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"name\": \"b\""));
    let kinds = table(&out.join("runs.parquet"));
    assert_eq!(col::<StringArray>(&kinds, "manoeuvre").value(0), "case2");
}

#[test]
fn a_foreign_directory_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let a = write_spec(tmp.path(), "a", "name = \"a\"\n[manoeuvre]\nkind = \"case1\"\n");
    let out = tmp.path().join("photos");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("holiday.jpg"), b"not results").unwrap();
    let r = bin().args(["sweep", a.to_str().unwrap(), "--out", out.to_str().unwrap()]).output().unwrap();
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("holds no manifest.json"));
    assert!(out.join("holiday.jpg").exists());
}

#[test]
fn failed_runs_become_rows_and_the_exit_code_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    // Past rollover the body keeps rolling; beyond 90° the model has no meaning, so the
    // run fails. The 60 km/h run stays upright and succeeds.
    let spec = write_spec(
        tmp.path(),
        "f",
        "name = \"f\"\n[vehicle]\nheight_m = 0.9\n[manoeuvre]\nkind = \"case2\"\namplitude_deg = 8\n\
         [sim]\nstop_at_rollover = false\n[[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 85]\n",
    );
    let out = tmp.path().join("out");
    let r = bin()
        .args(["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(3), "{}", String::from_utf8_lossy(&r.stderr));
    let text = String::from_utf8(r.stdout).unwrap();
    assert!(text.contains("1 failed"), "{text}");
    let b = table(&out.join("runs.parquet"));
    let status = col::<StringArray>(&b, "status");
    assert_eq!((status.value(0), status.value(1)), ("ok", "failed"));
    assert!(col::<StringArray>(&b, "message").value(1).contains("rolled past 90 deg"));
    assert!(col::<Float64Array>(&b, "peak_roll_deg").is_null(1));
    assert!(!col::<BooleanArray>(&b, "rollover").value(0));
}

#[test]
fn unstable_steps_fail_per_run_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    // A stiffer tyre raises the wheel-hop frequency above what dt = 25 ms can follow.
    let spec = write_spec(
        tmp.path(),
        "u",
        "name = \"u\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\ndt_s = 0.025\n[[axis]]\nparam = \"tyre_vertical_stiffness_n_per_m\"\nvalues = [178000, 400000]\n",
    );
    let out = tmp.path().join("out");
    let r = bin()
        .args(["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(3));
    let b = table(&out.join("runs.parquet"));
    let msg = col::<StringArray>(&b, "message");
    assert!(msg.is_null(0));
    assert!(msg.value(1).contains("above the RK4 stability limit"), "{}", msg.value(1));
}

#[test]
fn plan_prints_axes_count_and_estimate() {
    let r = bin().args(["plan", "sweeps/paper_case1.toml"]).output().unwrap();
    assert!(r.status.success());
    let text = String::from_utf8(r.stdout).unwrap();
    for needle in [
        "sweep `paper_case1`: 12 runs",
        "grid `speed`",
        "[60, 65, 70, 75, 80, 85]",
        "[0.55, 0.57, 0.59, 0.61, 0.63, 0.65]",
        "estimate:",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    let bad = bin().args(["plan", "no/such/spec.toml"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("no/such/spec.toml"));
}

#[test]
fn overwrite_deletes_only_what_rollsweep_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let a =
        write_spec(tmp.path(), "a", "name = \"a\"\n[manoeuvre]\nkind = \"case1\"\n[trace]\nenabled = true\n");
    let b = write_spec(tmp.path(), "b", "name = \"b\"\n[manoeuvre]\nkind = \"case2\"\n");
    let out = tmp.path().join("out");
    let run = |spec: &Path, extra: &[&str]| {
        let o = bin()
            .args(["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&a, &[]);
    // A user's own files beside and inside rollsweep's folders, written after the sweep.
    let mine = [out.join("notes.txt"), out.join("traces").join("my_selection.csv"), out.join("analysis.py")];
    for f in &mine {
        std::fs::write(f, "mine").unwrap();
    }
    run(&b, &["--overwrite"]);
    for f in &mine {
        assert_eq!(std::fs::read_to_string(f).unwrap(), "mine", "{} was deleted", f.display());
    }
    let traces: Vec<String> = std::fs::read_dir(out.join("traces"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(traces, ["my_selection.csv"], "a's traces are gone, the user's file stays");
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"name\": \"b\""));
}

#[test]
fn a_sweep_collected_in_memory_is_the_table_the_directory_gets() {
    let spec = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper_case1.toml");
    let plan = rollsweep::sweep::load(&spec, 1_000_000).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let opts = rollsweep::Options::new(tmp.path().join("out"), 2);
    rollsweep::run_plan(&plan, "paper_case1.toml", "", &opts, &rollsweep::engine::Quiet).unwrap();
    let (schema, batches, _) =
        rollsweep::output::parquet::read_file(&tmp.path().join("out/runs.parquet")).unwrap();
    let on_disk = arrow_select::concat::concat_batches(&schema, &batches).unwrap();
    let got =
        rollsweep::jobs::collect_plan(&plan, "paper_case1.toml", "", 2, None, &rollsweep::engine::Quiet)
            .unwrap();
    assert!(!got.interrupted);
    assert_eq!(got.batch.num_rows(), on_disk.num_rows());
    assert_eq!(got.batch.schema().fields(), on_disk.schema().fields());
    for (a, b) in got.batch.columns().iter().zip(on_disk.columns()) {
        assert_eq!(a.to_data(), b.to_data());
    }
    for key in ["rollsweep.spec_hash", "rollsweep.table"] {
        assert_eq!(got.batch.schema().metadata()[key], on_disk.schema().metadata()[key]);
    }
}
