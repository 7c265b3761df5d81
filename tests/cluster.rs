//! Runs a sweep on a real single-node Slurm: starts munged, slurmctld and slurmd from
//! Debian's `slurm-wlm` and `munge` (tests/slurm/start-slurm.sh; `.ci/run` installs the
//! packages), submits a 4-task array plus the dependent merge job with
//! `sweeps/slurm/submit.sh --wait`, and compares the merged dataset with a single-process
//! run. Then a shard that fails: the merge job is cancelled, and `rollsweep merge` names
//! the missing shard and exits non-zero. The daemons are stopped by their pid files.
//!
//! Where Slurm is not installed or the test is not root, `build.rs` marks the test
//! ignored, so the summary counts it as such and names the reason. Under CI (`CI=true`)
//! a missing prerequisite fails: `under_ci_the_slurm_test_is_built_to_run` checks at run
//! time that the build found Slurm, so `CI` need not reach the build.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rollsweep")
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn on_path(name: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join(name).is_file()))
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Under CI the cluster test must run, not be reported ignored: the build found Slurm's
/// programs and ran as root, or this fails with what is missing.
#[test]
fn under_ci_the_slurm_test_is_built_to_run() {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        let missing: Vec<&str> =
            ["sbatch", "slurmctld", "slurmd", "munged"].into_iter().filter(|b| !on_path(b)).collect();
        let built_to_run = cfg!(slurm_test);
        assert!(
            built_to_run,
            "CI=true but the Slurm cluster test was built ignored: {} (CI must install slurm-wlm and \
             munge and build as root)",
            if missing.is_empty() {
                "not root when built, or built before the install".to_string()
            } else {
                format!("missing {}", missing.join(", "))
            }
        );
    }
}

/// The single-node cluster, stopped when dropped (even when the test fails).
struct Cluster {
    base: PathBuf,
    conf: String,
}

impl Cluster {
    fn start(base: &Path) -> Cluster {
        let out =
            Command::new(repo("tests/slurm/start-slurm.sh")).env("SLURM_CI_BASE", base).output().unwrap();
        assert!(
            out.status.success(),
            "start-slurm.sh failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        Cluster { base: base.to_path_buf(), conf: base.join("etc/slurm.conf").display().to_string() }
    }

    fn command(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf).env("ROLLSWEEP", bin());
        c
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = Command::new(repo("tests/slurm/stop-slurm.sh")).env("SLURM_CI_BASE", &self.base).status();
    }
}

const SPEC: &str = r#"name = "cluster"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[trace]
enabled = true
rate_hz = 20
[[axis]]
param = "speed_kmh"
start = 50
stop = 120
step = 10
[[axis]]
param = "height_m"
values = [0.6, 0.7, 0.8, 0.85, 0.9, 0.95, 1.0, 1.1]
"#;

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
#[cfg_attr(
    not(slurm_test),
    ignore = "SKIPPED: needs root and Slurm (Debian's slurm-wlm and munge); .ci/run installs them and runs it"
)]
fn cluster_slurm_array_matches_single_run() {
    let missing: Vec<&str> =
        ["sbatch", "slurmctld", "slurmd", "munged"].into_iter().filter(|b| !on_path(b)).collect();
    assert!(
        missing.is_empty() && is_root(),
        "the Slurm cluster test cannot run: {} (CI must install slurm-wlm and munge and run as root)",
        if missing.is_empty() { "not root".to_string() } else { format!("missing {}", missing.join(", ")) }
    );
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("cluster.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let single = dir.path().join("single");
    let out = Command::new(bin())
        .arg("sweep")
        .arg(&spec)
        .arg("--out")
        .arg(&single)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let cluster =
        Cluster::start(&std::env::temp_dir().join(format!("rollsweep-slurm-{}", std::process::id())));
    // Jobs start in the submission directory; their logs land there.
    let submit = |out_dir: &Path, rollsweep: &Path| {
        let mut c = cluster.command(repo("sweeps/slurm/submit.sh"));
        c.arg(&spec).arg(out_dir).arg("4").arg("--wait").current_dir(dir.path()).env("ROLLSWEEP", rollsweep);
        // A cluster that never schedules the jobs fails the test instead of hanging it.
        c.env("SUBMIT_WAIT_TIMEOUT_S", "600");
        c.output().unwrap()
    };

    // 1. Four shards and the merge: the same bytes as one process writes.
    let merged = dir.path().join("merged");
    let out = submit(&merged, Path::new(bin()));
    let logs = || {
        std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "out"))
            .map(|p| format!("{}:\n{}", p.display(), String::from_utf8_lossy(&read(&p))))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(
        out.status.success(),
        "submit failed: {}\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
        logs()
    );
    assert!(read(&merged.join("runs.parquet")) == read(&single.join("runs.parquet")), "merged table differs");
    let traces = |d: &Path| {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d.join("traces"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), read(&p)))
            .collect();
        v.sort();
        v
    };
    let (a, b) = (traces(&merged), traces(&single));
    assert_eq!(a.len(), b.len(), "trace files");
    assert!(a == b, "traces differ");
    let manifest: serde_json::Value = serde_json::from_slice(&read(&merged.join("manifest.json"))).unwrap();
    assert_eq!(manifest["status"], "complete");
    let shards: Vec<&str> =
        manifest["sessions"].as_array().unwrap().iter().filter_map(|s| s["shard"].as_str()).collect();
    assert_eq!(shards.len(), 4, "{manifest}");
    assert!(!merged.join("shards").exists() && !merged.join("parts").exists());

    // 2. Shard 2 fails: the merge job never runs, and `rollsweep merge` says what is missing.
    let failing = dir.path().join("fail-shard-2.sh");
    std::fs::write(
        &failing,
        format!("#!/bin/sh\n[ \"$SLURM_ARRAY_TASK_ID\" = 2 ] && {{ echo 'shard 2 fails on purpose' >&2; exit 1; }}\nexec {} \"$@\"\n", bin()),
    )
    .unwrap();
    std::process::Command::new("chmod").arg("+x").arg(&failing).status().unwrap();
    let broken = dir.path().join("broken");
    let out = submit(&broken, &failing);
    assert!(!out.status.success(), "the merge job ran although shard 2 failed: {}", logs());
    assert!(!broken.join("runs.parquet").exists());
    let out = Command::new(bin()).arg("merge").arg(&broken).output().unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "merge of an incomplete sweep succeeded");
    assert!(e.contains("1 of 4 shards have not finished") && e.contains("shard 2/4 (never started)"), "{e}");
    // Rerunning the failed shard by hand and merging completes it, equal to the single run.
    let out = Command::new(bin())
        .arg("sweep")
        .arg(&spec)
        .args(["--quiet", "--shard", "2/4", "--out"])
        .arg(&broken)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Command::new(bin()).arg("merge").arg(&broken).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        read(&broken.join("runs.parquet")) == read(&single.join("runs.parquet")),
        "re-merged table differs"
    );
    drop(cluster);
}

/// `submit.sh --wait` gives up after SUBMIT_WAIT_TIMEOUT_S, exits 2 and says where the
/// jobs are, rather than hanging on a queue that never runs them. Runs without Slurm: a
/// stand-in `sbatch` submits instantly and then waits forever.
#[test]
fn submit_wait_gives_up_after_its_timeout() {
    let dir = tempfile::tempdir().unwrap();
    let fake = dir.path().join("bin");
    std::fs::create_dir_all(&fake).unwrap();
    let sbatch = fake.join("sbatch");
    std::fs::write(
        &sbatch,
        "#!/bin/sh\ncase \"$*\" in *--wait*) echo 42; exec sleep 600;; *) echo 41;; esac\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&sbatch, std::fs::Permissions::from_mode(0o755)).unwrap();
    let spec = dir.path().join("s.toml");
    std::fs::write(&spec, "name = \"s\"\n[manoeuvre]\nkind = \"case1\"\n").unwrap();
    let path = format!("{}:{}", fake.display(), std::env::var("PATH").unwrap_or_default());
    let out = Command::new(repo("sweeps/slurm/submit.sh"))
        .arg(&spec)
        .arg(dir.path().join("out"))
        .args(["2", "--wait"])
        .env("PATH", path)
        .env("SUBMIT_WAIT_TIMEOUT_S", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("gave up waiting after 1 s") && err.contains("squeue -j 41"), "{err}");
}
