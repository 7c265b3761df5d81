//! The command line: what the binary parses and prints.
//!
//! - [`args`]: the clap definitions of every subcommand;
//! - [`report`]: terminal tables and JSON of runs, sweeps, plans and merges;
//! - [`progress`]: the indicatif progress bar;
//! - [`bench`](mod@bench): `rollsweep bench`, the fixed throughput workload;
//! - [`figures`]: `rollsweep figures`, the documentation's charts;
//! - [`reference`](mod@reference): the generated pages of `docs/reference/`;
//! - [`session`]: around a command-line sweep: threads, shard, interrupts, resume;
//! - [`stubs`]: the Python module's keywords and its generated type stubs;
//! - [`terminal`]: stdout and stderr without a panic on a failed write.

pub mod args;
pub mod bench;
pub mod figures;
pub mod progress;
pub mod reference;
pub mod report;
pub mod sensitivity;
pub mod session;
pub mod stubs;
pub mod terminal;

/// Runs the sweep spec `file` into `opts.out_dir` (or `results_root/<name>/` when that is
/// empty), with a progress bar when `show_progress`; returns the sweep's name, what one
/// item is called (`runs`, `searches`, ...) and the report.
pub fn run_file(
    file: &std::path::Path,
    max_runs: u64,
    results_root: &std::path::Path,
    mut opts: crate::engine::Options,
    show_progress: bool,
) -> crate::error::Result<(String, &'static str, crate::engine::Report)> {
    let plan = crate::sweep::load(file, max_runs)?;
    let text = std::fs::read_to_string(file).map_err(|e| crate::error::Error::io(file, e))?;
    if opts.out_dir.as_os_str().is_empty() {
        opts.out_dir = results_root.join(&plan.name);
    }
    let unit = report::item_unit(&plan.study);
    let bar = progress::Bar::new(unit, show_progress);
    let report = crate::jobs::run_plan(&plan, &file.display().to_string(), &text, &opts, &bar)?;
    Ok((plan.name, unit, report))
}

/// What `rollsweep sim --json` prints for a run: its summary and description.
pub fn sim_json(
    input: &crate::sim::RunInput,
    vehicle: &str,
    out: &crate::sim::RunOutput,
) -> serde_json::Value {
    let report = report::SimReport {
        summary: &out.summary,
        input: crate::scenario::RunDescription::of(input, vehicle),
    };
    serde_json::to_value(&report).expect("JSON of plain data")
}
