//! What a command-line sweep needs around the engine: the worker count, the interrupt
//! handler, and the command that resumes an interrupted sweep. The binary only calls these.

use super::terminal::errln;
use crate::engine::Report;
use crate::request::SweepRequest;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The worker count for `--threads`: every core by default; more threads than cores
/// run no faster (each run is one thread's work), so a larger count is capped, with a
/// warning.
pub fn threads(n: Option<usize>) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match n {
        None => cores,
        Some(n) if n > cores => {
            errln(format_args!("warning: --threads {n} is more than the {cores} cores here: using {cores}"));
            cores
        }
        Some(n) => n,
    }
}

/// The command that resumes an interrupted sweep of `file`.
pub fn resume_command(args: &SweepRequest, file: &Path, report: &Report) -> String {
    let mut cmd = format!("rollsweep sweep {} --out {}", file.display(), report.out_dir.display());
    if let Some(s) = report.shard {
        cmd.push_str(&format!(" --shard {s}"));
    }
    if args.max_runs != crate::sweep::plan::DEFAULT_MAX_RUNS {
        cmd.push_str(&format!(" --max-runs {}", args.max_runs));
    }
    cmd
}

/// Ctrl-C and SIGTERM during a sweep into `out` (or `results/<name>/`): the first asks
/// the engine to stop after the chunks under way (they are written, so nothing computed
/// is lost); a second exits at once, removing this process's temporary files first.
/// Returns the flag the first sets.
pub fn install_interrupts(out: Option<PathBuf>) -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    let installed = ctrlc::set_handler(move || {
        // A sweep paused by the test hook at a known point goes on from there.
        crate::output::fault::release();
        if flag.swap(true, Ordering::SeqCst) {
            // Held until the exit: no thread creates a temporary file after these go.
            let _no_more = crate::output::parquet::forbid_temporaries();
            for dir in candidate_dirs(&out) {
                crate::engine::lock::remove_own_temporaries(&dir);
            }
            errln("\nstopped at once: run the same command again to resume");
            std::process::exit(130);
        }
        errln("\ninterrupt: finishing the chunks under way (interrupt again to stop at once)");
    });
    if let Err(e) = installed {
        errln(format_args!("warning: cannot catch interrupts ({e}); an interrupted sweep still resumes"));
    }
    stop
}

/// The directories this process may be writing into.
fn candidate_dirs(out: &Option<PathBuf>) -> Vec<PathBuf> {
    match out {
        Some(d) => vec![d.clone()],
        None => std::fs::read_dir("results")
            .map(|r| r.flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect())
            .unwrap_or_default(),
    }
}
