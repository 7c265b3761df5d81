//! Decides at build time which tests can run here, so that a test that cannot is
//! reported as *ignored* in the test summary, with the reason, rather than passing
//! without having compared anything:
//! - `slurm_test`: tests/cluster.rs needs root and Slurm's daemons;
//! - `browser_test`: tests/report.rs's browser check needs Chromium (Debian's `chromium`);
//! - `cpu_avx2`, `cpu_fma`: the tests that compare the AVX2 path with the SSE2 baseline,
//!   and glibc's FMA variants with its others, need a CPU that has them.
//!
//! The script tracks only what changes its output, so that nothing recompiles when it
//! would print the same: the programs it found (their removal), or, while one is missing,
//! the system folders an install puts it in. It reads neither `CI` nor `PATH`: a changed
//! environment variable would rerun it and recompile the whole crate. Under CI a missing
//! prerequisite still fails: tests/cluster.rs and tests/report.rs each hold a test that
//! fails at run time when `CI=true` and its test was built ignored.

use std::path::{Path, PathBuf};

/// Where Debian's packages put Slurm's and Chromium's programs (`/usr/sbin` for
/// `slurmctld` and `munged`, `/usr/bin` for the rest), and where a local install would.
const SYSTEM_DIRS: [&str; 6] =
    ["/usr/local/sbin", "/usr/local/bin", "/usr/sbin", "/usr/bin", "/sbin", "/bin"];

/// The program's path in the first system folder that has it.
fn find(name: &str) -> Option<PathBuf> {
    SYSTEM_DIRS.iter().map(|d| Path::new(d).join(name)).find(|p| p.is_file())
}

/// Whether every program is there; tracks the ones found, and the folders while any is
/// missing (an install changes them).
fn all_found(names: &[&str]) -> bool {
    let found: Vec<Option<PathBuf>> = names.iter().map(|n| find(n)).collect();
    for p in found.iter().flatten() {
        println!("cargo::rerun-if-changed={}", p.display());
    }
    let all = found.iter().all(Option::is_some);
    if !all {
        for d in SYSTEM_DIRS.iter().filter(|d| Path::new(d).is_dir()) {
            println!("cargo::rerun-if-changed={d}");
        }
    }
    all
}

/// Whether the build runs as root (the Slurm test starts daemons).
fn is_root() -> bool {
    std::process::Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rustc-check-cfg=cfg(slurm_test)");
    if all_found(&["sbatch", "slurmctld", "slurmd", "munged"]) && is_root() {
        println!("cargo::rustc-cfg=slurm_test");
    }
    println!("cargo::rustc-check-cfg=cfg(browser_test)");
    if all_found(&["chromium"]) {
        println!("cargo::rustc-cfg=browser_test");
    }
    println!("cargo::rustc-check-cfg=cfg(cpu_avx2)");
    println!("cargo::rustc-check-cfg=cfg(cpu_fma)");
    if std::env::var("CARGO_CFG_TARGET_ARCH").is_ok_and(|a| a == "x86_64") {
        cpu_features();
    }
}

/// The host's CPU features the tests need (the tests run where they are built).
#[cfg(target_arch = "x86_64")]
fn cpu_features() {
    if std::arch::is_x86_feature_detected!("avx2") {
        println!("cargo::rustc-cfg=cpu_avx2");
    }
    if std::arch::is_x86_feature_detected!("fma") {
        println!("cargo::rustc-cfg=cpu_fma");
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn cpu_features() {}
