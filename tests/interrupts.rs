//! Guards what happens when a sweep is stopped or doubled, with real processes: Ctrl-C
//! (SIGINT) and SIGTERM stop cleanly (exit 130, what was kept, the command that resumes,
//! no temporary file), `kill -9` is resumed and its leftovers removed, and a second
//! writer on the same directory refuses at once, naming the first and touching nothing.
//! The last two act on a sweep paused at a known file operation
//! (`ROLLSWEEP_PAUSE_AT_FILE_OP`), not at a time. A sweep, and
//! a shard, ended abruptly just before each of its file operations in turn (every N, by
//! the test hook `ROLLSWEEP_EXIT_AT_FILE_OP`) is finished by the next run. Every outcome
//! is compared byte for byte with an uninterrupted run. No test decides on timing: they
//! wait for a file to appear, then act.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};

/// 1 200 runs in chunks of 12: long enough to be caught mid-way, short enough for CI.
const SPEC: &str = "name = \"stopme\"\n[manoeuvre]\nkind = \"case2\"\n\
    [[axis]]\nparam = \"speed_kmh\"\nstart = 40\nstop = 130\nstep = 10\n\
    [[axis]]\nparam = \"height_m\"\nstart = 0.5\nstop = 0.95\nstep = 0.05\n\
    [[axis]]\nparam = \"amplitude_deg\"\nvalues = [3, 6, 9]\n\
    [[axis]]\nparam = \"spring_front_n_per_m\"\nvalues = [30000, 45000, 60000, 75000]\n";

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn spec(dir: &Path) -> PathBuf {
    let p = dir.join("stopme.toml");
    std::fs::write(&p, SPEC).unwrap();
    p
}

fn finish(spec: &Path, out: &Path) -> Output {
    let o = bin().args(["sweep", "-q"]).arg(spec).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn signal(child: &Child, sig: &str) {
    assert!(Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap().success());
}

/// Every temporary file under `dir`.
fn temporaries(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else if e.file_name().to_string_lossy().contains(".tmp-") {
                found.push(e.path());
            }
        }
    }
    found
}

fn reference(tmp: &Path, spec: &Path) -> Vec<u8> {
    let out = tmp.join("reference");
    finish(spec, &out);
    std::fs::read(out.join("runs.parquet")).unwrap()
}

/// Starts the sweep paused before its `n`-th file operation (until an interrupt, which
/// these callers never send), and returns once it says so: whatever the test does next
/// happens at that point, not at a time.
fn start_paused(spec: &Path, out: &Path, n: u64) -> Child {
    Paused::start(spec, out, &n.to_string()).child
}

fn first_part(out: &Path) -> PathBuf {
    out.join("parts").join("runs-00000000.arrow")
}

/// A sweep started with `ROLLSWEEP_PAUSE_AT_FILE_OP=pauses`, and its stderr, read up to
/// the first pause: the caller acts at that point, then reads on.
struct Paused {
    child: Child,
    stderr: std::io::Lines<std::io::BufReader<std::process::ChildStderr>>,
}

impl Paused {
    fn start(spec: &Path, out: &Path, pauses: &str) -> Paused {
        let mut child = bin()
            .args(["sweep", "-q", "--chunk-size", "12", "--threads", "1"])
            .arg(spec)
            .arg("--out")
            .arg(out)
            .env("ROLLSWEEP_PAUSE_AT_FILE_OP", pauses)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        use std::io::BufRead;
        let stderr = std::io::BufReader::new(child.stderr.take().unwrap()).lines();
        let mut p = Paused { child, stderr };
        p.wait_for_pause();
        p
    }

    /// Reads stderr up to the next pause.
    fn wait_for_pause(&mut self) {
        for line in self.stderr.by_ref() {
            if line.unwrap().starts_with("rollsweep: paused before file operation") {
                return;
            }
        }
        panic!("the sweep ended without pausing");
    }

    /// The rest of stderr and the exit status.
    fn finish(mut self) -> (String, Option<i32>) {
        let rest: Vec<String> = self.stderr.by_ref().map(Result::unwrap).collect();
        (rest.join("\n"), self.child.wait().unwrap().code())
    }
}

#[test]
fn sigint_and_sigterm_stop_cleanly_and_say_how_to_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    for sig in ["-INT", "-TERM"] {
        let out = tmp.path().join(format!("out{sig}"));
        // Paused before its 12th file operation, with parts written and more to come: the
        // signal comes mid-sweep, not at a time.
        let paused = Paused::start(&spec, &out, "12");
        assert!(first_part(&out).exists());
        signal(&paused.child, sig);
        let (err, code) = paused.finish();
        assert_eq!(code, Some(130), "{sig}: {err}");
        assert!(err.contains("interrupted;") && err.contains("nothing computed is lost"), "{err}");
        let resume = format!("resume with: rollsweep sweep {} --out {}", spec.display(), out.display());
        assert!(err.contains(&resume), "{err}");
        assert!(temporaries(&out).is_empty(), "{sig} left {:?}", temporaries(&out));
        assert!(!out.join(".rollsweep.lock").exists(), "{sig} left the lock file");
        let resumed = finish(&spec, &out);
        assert!(String::from_utf8_lossy(&resumed.stdout).contains("resumed"));
        assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), want, "{sig}: resumed file differs");
    }
}

/// A second interrupt, while the first is finishing the chunks under way, stops at once,
/// removing the process's temporary files first; the directory still resumes.
#[test]
fn a_second_interrupt_stops_at_once_and_removes_the_temporaries() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    // Which thread reaches operation 13 first depends on the schedule: the writer, with
    // the table's temporary file open (the case under test), or the main thread, with
    // none yet. A run that pauses without a temporary file is ended and tried again.
    let (out, paused) = (0..20)
        .find_map(|attempt| {
            let out = tmp.path().join(format!("out{attempt}"));
            let mut paused = Paused::start(&spec, &out, "12,13");
            signal(&paused.child, "-INT");
            // The first interrupt let it go on to operation 13, finishing the chunk under way.
            paused.wait_for_pause();
            if temporaries(&out).is_empty() {
                signal(&paused.child, "-KILL");
                let _ = paused.finish();
                return None;
            }
            Some((out, paused))
        })
        .expect("a sweep under way has a temporary file");
    signal(&paused.child, "-INT");
    let (err, code) = paused.finish();
    assert_eq!(code, Some(130), "{err}");
    assert!(err.contains("stopped at once: run the same command again to resume"), "{err}");
    assert!(temporaries(&out).is_empty(), "left {:?}", temporaries(&out));
    finish(&spec, &out);
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), want, "resumed file differs");
}

#[test]
fn kill_9_leftovers_are_removed_at_the_next_start() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    let out = tmp.path().join("out");
    // Paused before its 12th file operation, some parts are written and the table is
    // being streamed.
    let mut child = start_paused(&spec, &out, 12);
    assert!(first_part(&out).exists());
    signal(&child, "-KILL");
    child.wait().unwrap();
    let left = temporaries(&out);
    assert!(!left.is_empty(), "a fresh sweep streams into a temporary runs.parquet, which kill -9 leaves");
    let o = finish(&spec, &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("took over the lock") && err.contains("removed"), "{err}");
    assert!(temporaries(&out).is_empty(), "{:?}", temporaries(&out));
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), want);
}

#[test]
fn a_second_writer_refuses_at_once_naming_the_first() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    let out = tmp.path().join("out");
    let mut first = start_paused(&spec, &out, 12);
    let before = files_with_manifest(&out);
    let second = bin().args(["sweep", "-q"]).arg(&spec).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("pid {}", first.id())) && err.contains("is in use by another rollsweep"),
        "{err}"
    );
    assert_eq!(err.matches("error:").count(), 1, "one error, said once: {err}");
    assert!(files_with_manifest(&out) == before, "the second writer touched nothing");
    // The first, ended where it was, is resumed into the uninterrupted result.
    signal(&first, "-KILL");
    first.wait().unwrap();
    finish(&spec, &out);
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), want);
    assert!(!out.join("parts").exists() && temporaries(&out).is_empty());
}

/// A small sweep with traces: 8 runs in 4 chunks, so that every kind of file operation
/// (parts, traces, the streamed table, compaction, the manifest, the lock) comes up.
const SMALL: &str = "name = \"crash\"\n[manoeuvre]\nkind = \"case3\"\n[sim]\nt_end_s = 4\n\
    [trace]\nenabled = true\nrate_hz = 20\n\
    [[axis]]\nparam = \"speed_kmh\"\nvalues = [50, 80]\n\
    [[axis]]\nparam = \"height_m\"\nvalues = [0.5, 0.6, 0.7, 0.8]\n";

/// Every file under `dir` (relative path → bytes), the manifest included.
fn files_with_manifest(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut all = files(dir);
    if let Ok(m) = std::fs::read(dir.join("manifest.json")) {
        all.insert("manifest.json".into(), m);
    }
    all
}

/// Every file under `dir` (relative path → bytes), the manifest aside (it records wall
/// times and sessions).
fn files(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut found = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let path = e.path();
            if path.is_dir() {
                stack.push(path);
            } else if e.file_name() != "manifest.json" {
                found.insert(path.strip_prefix(dir).unwrap().to_path_buf(), std::fs::read(&path).unwrap());
            }
        }
    }
    found
}

fn sweep_small(spec: &Path, out: &Path, extra: &[&str], exit_at: Option<u64>) -> Output {
    let mut c = bin();
    c.args(["sweep", "-q", "--chunk-size", "2", "--threads", "2"])
        .args(extra)
        .arg(spec)
        .arg("--out")
        .arg(out);
    if let Some(n) = exit_at {
        c.env("ROLLSWEEP_EXIT_AT_FILE_OP", n.to_string());
    }
    c.output().unwrap()
}

/// Ends `args`' run before its N-th file operation for N = 1, 2, ... until a run gets
/// through; after each, runs again without the hook and hands the directory to `check`.
/// Returns how many operations were interrupted.
fn exit_at_every_file_op(spec: &Path, root: &Path, args: &[&str], check: impl Fn(&Path)) -> u64 {
    for n in 1.. {
        let out = root.join(format!("at-{n}"));
        let cut = sweep_small(spec, &out, args, Some(n));
        if cut.status.success() {
            return n - 1;
        }
        assert_eq!(cut.status.code(), Some(137), "op {n}: {}", String::from_utf8_lossy(&cut.stderr));
        let again = sweep_small(spec, &out, args, None);
        assert!(again.status.success(), "op {n}: {}", String::from_utf8_lossy(&again.stderr));
        assert!(temporaries(&out).is_empty(), "op {n}: left {:?}", temporaries(&out));
        check(&out);
        std::fs::remove_dir_all(&out).unwrap();
    }
    unreachable!()
}

#[test]
fn ended_before_any_file_operation_the_next_run_finishes_identically() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("crash.toml");
    std::fs::write(&spec, SMALL).unwrap();
    let reference = tmp.path().join("reference");
    assert!(sweep_small(&spec, &reference, &[], None).status.success());
    let expected = files(&reference);
    assert!(expected.keys().any(|p| p.starts_with("traces")), "{:?}", expected.keys());
    let ops = exit_at_every_file_op(&spec, tmp.path(), &[], |out| {
        let got = files(out);
        assert_eq!(got.keys().collect::<Vec<_>>(), expected.keys().collect::<Vec<_>>());
        for (path, bytes) in &got {
            assert!(bytes == &expected[path], "{} differs", path.display());
        }
        let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
        assert!(manifest.contains("\"status\": \"complete\""), "{manifest}");
    });
    // The lock, 4 chunks x (trace, part: write and rename; a streamed batch), the
    // table's close and rename, the manifest, the parts' removal: some thirty.
    // The guide states the counts: 33 for this sweep, 21 for the shard.
    assert_eq!(ops, 33, "file operations interrupted");

    // A shard, too: it resumes its own chunks, and the merged result is the reference.
    let shard_ops = exit_at_every_file_op(&spec, tmp.path(), &["--shard", "1/2"], |out| {
        assert!(sweep_small(&spec, out, &["--shard", "0/2"], None).status.success());
        let merged = bin().arg("merge").arg(out).output().unwrap();
        assert!(merged.status.success(), "{}", String::from_utf8_lossy(&merged.stderr));
        let got = files(out);
        for (path, bytes) in &expected {
            assert!(got.get(path) == Some(bytes), "{} differs after the merge", path.display());
        }
    });
    assert_eq!(shard_ops, 21, "file operations of the shard interrupted");
}

/// A tmpfs of `size` mounted on `dir` (root only), unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> Option<SmallDisk> {
        std::fs::create_dir_all(dir).unwrap();
        let mut mount = Command::new("mount");
        mount.args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"]).arg(dir).stderr(Stdio::null());
        let mounted = mount.status().is_ok_and(|s| s.success());
        mounted.then(|| SmallDisk(dir.to_path_buf()))
    }

    fn grow(&self, size: &str) {
        let o = format!("remount,size={size}");
        assert!(Command::new("mount").args(["-o", &o]).arg(&self.0).status().unwrap().success());
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_stops_the_sweep_leaves_no_temporary_and_resumes_once_freed() {
    let tmp = tempfile::tempdir().unwrap();
    let traced = format!("{SPEC}[trace]\nenabled = true\nrate_hz = 100\n");
    let spec = tmp.path().join("traced.toml");
    std::fs::write(&spec, traced).unwrap();
    let Some(disk) = SmallDisk::mount(&tmp.path().join("disk"), "400k") else {
        assert!(std::env::var_os("CI").is_none(), "under CI this test needs root to mount a small tmpfs");
        eprintln!("SKIPPED: mounting a tmpfs needs root");
        return;
    };
    let out = disk.0.join("out");
    let full =
        bin().args(["sweep", "-q", "--chunk-size", "12"]).arg(&spec).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked") && err.contains("No space left"), "{err}");
    assert_eq!(temporaries(&out), Vec::<PathBuf>::new(), "a failed write removes its temporary file");
    disk.grow("256m");
    finish(&spec, &out);
    let reference = tmp.path().join("reference");
    let whole =
        bin().args(["sweep", "-q", "--chunk-size", "12"]).arg(&spec).arg("--out").arg(&reference).output();
    assert!(whole.unwrap().status.success());
    let tables = parquet_files(&reference);
    assert!(tables.len() > 1, "runs and traces: {tables:?}");
    assert_eq!(parquet_files(&out), tables);
    for t in tables {
        assert!(std::fs::read(out.join(&t)).unwrap() == std::fs::read(reference.join(&t)).unwrap(), "{t:?}");
    }
}

/// Every Parquet file under `dir`, relative to it, sorted.
fn parquet_files(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            match e.path().is_dir() {
                true => stack.push(e.path()),
                false if e.path().extension().is_some_and(|x| x == "parquet") => {
                    found.push(e.path().strip_prefix(dir).unwrap().to_path_buf())
                }
                false => {}
            }
        }
    }
    found.sort();
    found
}
