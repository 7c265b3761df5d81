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

/// What `rollsweep sim --json` prints for a run of `request`: its summary and record.
pub fn sim_json(
    request: &crate::request::SimRequest,
    input: &crate::sim::RunInput,
    vehicle: &str,
    out: &crate::sim::RunOutput,
) -> serde_json::Value {
    let report = report::SimReport { summary: &out.summary, input: request.record(input, vehicle) };
    serde_json::to_value(&report).expect("JSON of plain data")
}
