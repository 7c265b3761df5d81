//! The Python environment of the tests that check our files with third-party readers
//! and with SALib: a venv under `target/`, prepared by the first test that needs it and
//! reused (rebuilt when the package list changes).

use std::path::{Path, PathBuf};
use std::process::Command;

/// The packages, pinned to major versions known to read arrow-rs output; SALib to the
/// minor version whose estimators rollsweep follows.
pub const PACKAGES: [&str; 5] = ["pyarrow>=14", "pandas>=2", "polars>=1", "duckdb>=1", "SALib>=1.6,<1.7"];

/// The venv's python. Tests of one file run in parallel threads: the first to get here
/// builds it, the others wait.
pub fn python() -> PathBuf {
    static PYTHON: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PYTHON.get_or_init(make_venv).clone()
}

fn make_venv() -> PathBuf {
    let venv = Path::new(env!("CARGO_MANIFEST_DIR")).join("target").join("py-readback");
    let py = venv.join("bin").join("python");
    let ready = venv.join(".rollsweep-ready");
    let wanted = PACKAGES.join("\n");
    if std::fs::read_to_string(&ready).is_ok_and(|have| have == wanted) {
        return py;
    }
    // Two test binaries may both get here: a lock file makes the second wait.
    let lock = venv.with_extension("lock");
    while std::fs::create_dir(&lock).is_err() {
        std::thread::sleep(std::time::Duration::from_millis(200));
        if std::fs::read_to_string(&ready).is_ok_and(|have| have == wanted) {
            return py;
        }
    }
    let system = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&system).args(["-m", "venv"]).arg(&venv).status().expect("python3 runs");
    assert!(ok.success(), "could not create a venv at {}", venv.display());
    let ok = Command::new(&py)
        .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check"])
        .args(PACKAGES)
        .status()
        .expect("pip runs");
    let _ = std::fs::remove_dir(&lock);
    assert!(
        ok.success(),
        "pip could not install {PACKAGES:?} into {}: the readback and SALib tests need the \
         package registry (PyPI, or a mirror named by PIP_INDEX_URL); pip's own message is above",
        venv.display()
    );
    std::fs::write(&ready, wanted).unwrap();
    py
}
