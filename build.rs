//! Decides at build time which tests can run here, so that a test that cannot is
//! reported as *ignored* in the test summary, with the reason, rather than passing
//! without having compared anything:
//! - `slurm_test`: tests/cluster.rs needs root and Slurm's daemons. Under CI (`CI=true`,
//!   where `.ci/run` installs Slurm) it always runs, so a missing prerequisite fails it.
//! - `browser_test`: tests/report.rs's browser check needs Chromium (Debian's `chromium`,
//!   which `.ci/run` installs); under CI it always runs.
//! - `cpu_avx2`, `cpu_fma`: the tests that compare the AVX2 path with the SSE2 baseline,
//!   and glibc's FMA variants with its others, need a CPU that has them.

fn path_dirs() -> Vec<std::path::PathBuf> {
    std::env::var_os("PATH").map(|p| std::env::split_paths(&p).collect()).unwrap_or_default()
}

fn on_path(name: &str) -> bool {
    path_dirs().iter().any(|d| d.join(name).is_file())
}

fn is_root() -> bool {
    std::process::Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=PATH");
    println!("cargo::rerun-if-env-changed=CI");
    println!("cargo::rustc-check-cfg=cfg(slurm_test)");
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let slurm = ["sbatch", "slurmctld", "slurmd", "munged"].iter().all(|b| on_path(b));
    if !slurm {
        // Decide again once Slurm is installed: an install changes these folders.
        for d in path_dirs().iter().filter(|d| d.is_dir()) {
            println!("cargo::rerun-if-changed={}", d.display());
        }
    }
    if ci || (slurm && is_root()) {
        println!("cargo::rustc-cfg=slurm_test");
    }
    println!("cargo::rustc-check-cfg=cfg(browser_test)");
    let chromium = on_path("chromium");
    if !chromium && slurm {
        for d in path_dirs().iter().filter(|d| d.is_dir()) {
            println!("cargo::rerun-if-changed={}", d.display());
        }
    }
    if ci || chromium {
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
