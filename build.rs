//! Decides one thing at build time: whether tests/cluster.rs can run here. It needs root
//! and Slurm's daemons; where they are missing the test is reported as *ignored* in the
//! test summary, with the reason, rather than passing without having run. Under CI
//! (`CI=true`, where `.ci/run` installs Slurm) it always runs, so a missing prerequisite
//! fails it.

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
}
