//! Guards what happens when a sweep is stopped or doubled, with real processes: Ctrl-C
//! (SIGINT) and SIGTERM stop cleanly (exit 130, what was kept, the command that resumes,
//! no temporary file), `kill -9` at any point is resumed and its leftovers removed, and a
//! second writer on the same directory refuses at once, naming the first. Every outcome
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

fn start(spec: &Path, out: &Path) -> Child {
    bin()
        .args(["sweep", "-q", "--chunk-size", "12", "--threads", "1"])
        .arg(spec)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn finish(spec: &Path, out: &Path) -> Output {
    let o = bin().args(["sweep", "-q"]).arg(spec).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Waits until `path` exists (or the child ended).
fn wait_for(child: &mut Child, path: &Path) {
    while !path.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the sweep ended before {} appeared", path.display());
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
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

fn first_part(out: &Path) -> PathBuf {
    out.join("parts").join("runs-00000000.arrow")
}

#[test]
fn sigint_and_sigterm_stop_cleanly_and_say_how_to_resume() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    for sig in ["-INT", "-TERM"] {
        let out = tmp.path().join(format!("out{sig}"));
        let mut child = start(&spec, &out);
        wait_for(&mut child, &first_part(&out));
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(130), "{sig}: {err}");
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

#[test]
fn kill_9_leftovers_are_removed_at_the_next_start() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = spec(tmp.path());
    let want = reference(tmp.path(), &spec);
    let out = tmp.path().join("out");
    let mut child = start(&spec, &out);
    wait_for(&mut child, &first_part(&out));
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
    let mut first = start(&spec, &out);
    wait_for(&mut first, &first_part(&out));
    let second = bin().args(["sweep", "-q"]).arg(&spec).arg("--out").arg(&out).output().unwrap();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("pid {}", first.id())) && err.contains("is in use by another rollsweep"),
        "{err}"
    );
    assert_eq!(err.matches("error:").count(), 1, "one error, said once: {err}");
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "the first writer is undisturbed: {}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(out.join("runs.parquet")).unwrap(), want);
    assert!(!out.join("parts").exists() && temporaries(&out).is_empty());
}
