//! Guards sharding without a scheduler: shards run one after the other (or from the
//! Slurm / Kubernetes environment variables) into one directory, `rollsweep merge` gives
//! the bytes a single process writes (every table, traces, any thread count), and what
//! is missing, mixed or stopped is named.

use rollsweep::engine::shard::Shard;
use rollsweep::engine::{self, Options, Quiet};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn ok(out: Output) -> String {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn err(out: Output) -> String {
    assert!(!out.status.success(), "succeeded: {}", String::from_utf8_lossy(&out.stdout));
    String::from_utf8(out.stderr).unwrap()
}

const RUNS: &str = r#"name = "sharded"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[[axis]]
param = "speed_kmh"
start = 40
stop = 130
step = 10
[[axis]]
param = "height_m"
values = [0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0]
"#;

const THRESHOLDS: &str = r#"name = "sharded_thresholds"
[manoeuvre]
kind = "case3"
[threshold]
axis = "speed_kmh"
range = [40, 150]
tolerance = 1
criterion = "rollover"
[[axis]]
param = "height_m"
values = [0.7, 0.8, 0.9, 1.0, 1.1]
"#;

const CALIBRATIONS: &str = r#"name = "sharded_calibrations"
[manoeuvre]
kind = "case1"
[calibrate]
parameter = "amplitude_deg"
metric = "peak_roll_deg"
target = 4.0
range = [1, 15]
[[axis]]
param = "speed_kmh"
values = [50, 60, 70]
[[axis]]
param = "height_m"
values = [0.5, 0.55, 0.6, 0.65, 0.7]
"#;

/// Runs with 50 Hz traces.
const TRACED: &str = r#"name = "sharded_traces"
[manoeuvre]
kind = "case3"
[trace]
enabled = true
rate_hz = 50
[[axis]]
param = "speed_kmh"
values = [50, 70, 90]
[[axis]]
param = "height_m"
values = [0.6, 0.7, 0.8, 0.9, 1.0, 1.1]
"#;

/// Overlapping grids with duplicate values and an amplitude in two forms (48° at the
/// handwheel is 3° at the road wheel), traced: repeats name their first run in `same_as`,
/// and only the first has a trace, whichever shard holds either.
const REPEATED: &str = r#"name = "sharded_repeats"
[manoeuvre]
kind = "case1"
[sim]
t_end_s = 2
[trace]
enabled = true
rate_hz = 20
[[grid]]
[[grid.axis]]
param = "speed_kmh"
values = [50, 60, 60, 70]
[[grid.axis]]
param = "amplitude_deg"
values = [2, 3]
[[grid]]
[[grid.axis]]
param = "handwheel_amplitude_deg"
values = [48, 64]
[[grid.axis]]
param = "speed_kmh"
values = [70, 80, 60]
"#;

/// Every sampling method.
const SAMPLE_METHODS: [&str; 5] = ["saltelli", "sobol", "lhs", "random", "morris"];

/// A small sampled design by `method` over two parameters.
fn sampled(method: &str) -> String {
    format!(
        "name = \"sampled_{method}\"\n[manoeuvre]\nkind = \"case3\"\n[sample]\nmethod = \"{method}\"\n\
         n = 8\nseed = 3\n[[sample.param]]\nname = \"height_m\"\nlo = 0.5\nhi = 1.0\n\
         [[sample.param]]\nname = \"speed_kmh\"\nlo = 50\nhi = 90\n"
    )
}

struct Dirs {
    _tmp: tempfile::TempDir,
    root: PathBuf,
}

fn dirs() -> Dirs {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().to_path_buf();
    std::fs::write(root.join("runs.toml"), RUNS).unwrap();
    std::fs::write(root.join("thresholds.toml"), THRESHOLDS).unwrap();
    std::fs::write(root.join("calibrations.toml"), CALIBRATIONS).unwrap();
    std::fs::write(root.join("traced.toml"), TRACED).unwrap();
    std::fs::write(root.join("repeated.toml"), REPEATED).unwrap();
    for m in SAMPLE_METHODS {
        std::fs::write(root.join(format!("{m}.toml")), sampled(m)).unwrap();
    }
    Dirs { _tmp: tmp, root }
}

fn sweep(spec: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = bin();
    c.arg("sweep").arg(spec).arg("--out").arg(out).arg("--quiet").args(["--chunk-size", "8"]).args(extra);
    c
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Every file under `dir` but the manifest (relative path → bytes).
fn files(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut found = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else if e.file_name() != "manifest.json" {
                found.insert(e.path().strip_prefix(dir).unwrap().to_path_buf(), bytes(&e.path()));
            }
        }
    }
    found
}

/// The CLI caps `--threads` at the core count, so on a small machine its 3- and 4-thread
/// runs use fewer. The engine itself takes any count: at 1, 4 and 7 worker threads (more
/// than this machine's cores, so chunks interleave in other orders) every table, traces
/// included, and every sampling design's rows are the same bytes.
#[test]
fn every_table_is_the_same_bytes_at_1_4_and_7_worker_threads() {
    let d = dirs();
    let sampled = SAMPLE_METHODS.map(|m| format!("{m}.toml"));
    let specs = ["runs.toml", "thresholds.toml", "calibrations.toml", "traced.toml"].map(String::from);
    for spec in specs.iter().chain(&sampled).map(String::as_str) {
        let path = d.root.join(spec);
        let text = std::fs::read_to_string(&path).unwrap();
        let plan = rollsweep::sweep::load(&path, 1_000_000).unwrap();
        let at = |threads: usize| {
            let out = d.root.join(format!("{spec}-{threads}-threads"));
            let opts = Options { chunk_size: Some(4), ..Options::new(&out, threads) };
            let report = rollsweep::jobs::run_plan(&plan, spec, &text, &opts, &Quiet).unwrap();
            assert!(report.complete, "{spec} at {threads} threads: {report:?}");
            files(&out)
        };
        let one = at(1);
        let expected = if spec == "traced.toml" { 1 + 5 } else { 1 }; // 18 traced runs in chunks of 4
        assert_eq!(one.len(), expected, "{spec}: {:?}", one.keys());
        for threads in [4, 7] {
            assert!(at(threads) == one, "{spec}: a file differs at {threads} threads");
        }
    }
}

/// Each table, traces included, and each sampling design's rows, merged from three shards
/// that run at 3, 4 and 2 threads, is byte for byte what one process writes at one thread.
#[test]
fn merged_shards_equal_a_single_process_for_every_table_and_thread_count() {
    let d = dirs();
    let sampled = SAMPLE_METHODS.map(|m| (format!("{m}.toml"), "runs.parquet"));
    let tables = [
        ("runs.toml", "runs.parquet"),
        ("thresholds.toml", "thresholds.parquet"),
        ("calibrations.toml", "calibrations.parquet"),
        ("traced.toml", "runs.parquet"),
        ("repeated.toml", "runs.parquet"),
    ]
    .map(|(s, t)| (s.to_string(), t));
    for (spec, table) in tables.iter().chain(&sampled) {
        let spec = d.root.join(spec);
        let stem = spec.file_stem().unwrap().to_string_lossy().into_owned();
        let single = d.root.join(format!("single-{stem}"));
        ok(sweep(&spec, &single, &["--threads", "1"]).output().unwrap());
        let sharded = d.root.join(format!("sharded-{stem}"));
        for (k, threads) in [(2, "3"), (0, "4"), (1, "2")] {
            let text = ok(sweep(&spec, &sharded, &["--shard", &format!("{k}/3"), "--threads", threads])
                .output()
                .unwrap());
            assert!(text.contains(&format!("shard {k}/3 done")), "{text}");
        }
        assert!(!sharded.join(table).exists(), "shards do not write the final table");
        let text = ok(bin().arg("merge").arg(&sharded).output().unwrap());
        assert!(text.contains("merged 3 shards"), "{text}");
        assert!(bytes(&sharded.join(table)) == bytes(&single.join(table)), "{table} differs");
        let (got, expected) = (files(&sharded), files(&single));
        assert_eq!(got.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>(), "{}", spec.display());
        assert!(got == expected, "{}: a file differs", spec.display());
        assert!(!sharded.join("parts").exists() && !sharded.join("shards").exists());
        let m: serde_json::Value = serde_json::from_slice(&bytes(&sharded.join("manifest.json"))).unwrap();
        assert_eq!(m["status"], "complete");
        assert_eq!(m["sessions"].as_array().unwrap().len(), 3);
        // Merging again, or resuming a shard, has nothing left to do.
        assert!(ok(bin().arg("merge").arg(&sharded).output().unwrap()).contains("merged already"));
        ok(sweep(&spec, &sharded, &["--shard", "1/3"]).output().unwrap());
        assert!(!sharded.join("shards").exists(), "a shard of a merged sweep writes nothing");
    }
}

#[test]
fn the_scheduler_environment_picks_the_shard() {
    let d = dirs();
    let spec = d.root.join("runs.toml");
    let out = d.root.join("env");
    // Slurm: a 1-based array 1-2.
    for id in ["1", "2"] {
        let text = ok(sweep(&spec, &out, &[])
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "2")
            .output()
            .unwrap());
        let k = id.parse::<u64>().unwrap() - 1;
        assert!(text.contains(&format!("shard {k}/2 done")), "{text}");
    }
    ok(bin().arg("merge").arg(&out).output().unwrap());
    // Kubernetes: JOB_COMPLETION_INDEX with --shards.
    let k8s = d.root.join("k8s");
    for i in ["0", "1", "2"] {
        ok(sweep(&spec, &k8s, &["--shards", "3"]).env("JOB_COMPLETION_INDEX", i).output().unwrap());
    }
    ok(bin().arg("merge").arg(&k8s).output().unwrap());
    assert!(bytes(&k8s.join("runs.parquet")) == bytes(&out.join("runs.parquet")));
    let e = err(sweep(&spec, &d.root.join("x"), &[]).env("JOB_COMPLETION_INDEX", "0").output().unwrap());
    assert!(e.contains("pass --shards N"), "{e}");
    let e = err(sweep(&spec, &d.root.join("x"), &["--shard", "3/3"]).output().unwrap());
    assert!(e.contains("allowed is 0 to 2"), "{e}");
}

#[test]
fn merge_names_what_is_missing_and_mixing_is_refused() {
    let d = dirs();
    let spec = d.root.join("runs.toml");
    let out = d.root.join("partial");
    ok(sweep(&spec, &out, &["--shard", "0/4"]).output().unwrap());
    ok(sweep(&spec, &out, &["--shard", "3/4"]).output().unwrap());
    let e = err(bin().arg("merge").arg(&out).output().unwrap());
    assert!(e.contains("is incomplete: 2 of 4 shards have not finished"), "{e}");
    assert!(e.contains("shard 1/4 (never started): 2 chunks missing (1, 5), items 8–15, 40–47"), "{e}");
    assert!(e.contains("shard 2/4 (never started)"), "{e}");
    // Another shard count, or another spec, in the same directory is refused.
    let e = err(sweep(&spec, &out, &["--shard", "1/3"]).output().unwrap());
    assert!(e.contains("holds 4 shards of this sweep, not 3"), "{e}");
    let e = err(sweep(&d.root.join("thresholds.toml"), &out, &["--shard", "1/4"]).output().unwrap());
    assert!(e.contains("holds shards of another sweep"), "{e}");
    // An unsharded run finishes what the shards left, and equals a single run.
    let text = ok(sweep(&spec, &out, &[]).output().unwrap());
    assert!(text.contains("resumed"), "{text}");
    let single = d.root.join("single");
    ok(sweep(&spec, &single, &[]).output().unwrap());
    assert!(bytes(&out.join("runs.parquet")) == bytes(&single.join("runs.parquet")));
    assert!(!out.join("shards").exists());
    let e = err(bin().arg("merge").arg(d.root.join("nothing")).output().unwrap());
    assert!(e.contains("is not a directory"), "{e}");
    std::fs::create_dir_all(d.root.join("empty")).unwrap();
    let e = err(bin().arg("merge").arg(d.root.join("empty")).output().unwrap());
    assert!(e.contains("holds no shards to merge"), "{e}");
}

/// A shard stopped after two chunks resumes only its own. (A shard ended abruptly
/// before each of its file operations is resumed in `tests/interrupts.rs`.)
#[test]
fn a_stopped_shard_resumes_its_own_chunks() {
    let d = dirs();
    let spec = d.root.join("runs.toml");
    let text = std::fs::read_to_string(&spec).unwrap();
    let plan = rollsweep::sweep::load(&spec, 1_000_000).unwrap();
    let out = d.root.join("stopped");
    let opts = |max_chunks| Options {
        out_dir: out.clone(),
        threads: 2,
        overwrite: false,
        chunk_size: Some(8),
        max_chunks,
        shard: Some(Shard::new(1, 2).unwrap()),
        stop: None,
    };
    let job = rollsweep::jobs::runs::RunJob::new(&plan, "runs.toml", &text);
    let first = engine::run(&job, &opts(Some(2)), &Quiet).unwrap();
    assert!(!first.complete && first.computed == 16, "{first:?}");
    let second = engine::run(&job, &opts(None), &Quiet).unwrap();
    assert!(second.complete, "{second:?}");
    assert_eq!(second.resumed, 16);
    // Shard 1/2 of 9 chunks of 8 owns chunks 1, 3, 5, 7: 32 runs.
    assert_eq!(first.computed + second.computed, 32);
    let e = err(bin().arg("merge").arg(&out).output().unwrap());
    assert!(e.contains("shard 0/2 (never started): 5 chunks missing (0, 2, 4, 6, 8)"), "{e}");
}
