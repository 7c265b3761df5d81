//! The `rollsweep` binary: parse arguments, call the library, report errors.
//!
//! Exit codes: 0 success; 1 error (bad input, I/O, a failed run); 2 usage error (from
//! clap); 3 a sweep finished but some of its runs failed.

mod cli;

use anyhow::{Context, Result};
use clap::Parser;
use cli::{Cli, Command, SimArgs};
use rollsweep::output::{self, META_VERSION, VERSION};
use rollsweep::report::{summary_table, SimReport};
use rollsweep::scenario::RunDescription;
use rollsweep::sim::simulate;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Sim(args) => sim(*args),
        Command::Params => {
            print!("{}", rollsweep::model::params::parameter_table());
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn sim(args: SimArgs) -> Result<ExitCode> {
    let rate = args.trace.as_ref().map(|_| args.trace_rate_hz);
    let request = args.run.request(rate).map_err(anyhow::Error::msg)?;
    let input = request.resolve("command line")?;
    let out = simulate(&input).context("simulation failed")?;
    if let (Some(path), Some(trace)) = (&args.trace, &out.trace) {
        let description = serde_json::to_string(&RunDescription::of(&input))?;
        let meta =
            [(META_VERSION.to_string(), VERSION.to_string()), ("rollsweep.run".to_string(), description)];
        output::trace::write_single(path, trace, &meta)?;
        if !args.json {
            eprintln!("trace: {} ({} samples)", path.display(), trace.len());
        }
    }
    if args.json {
        let report = SimReport { summary: &out.summary, input: RunDescription::of(&input) };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", summary_table(&input, &out.summary));
    }
    Ok(ExitCode::SUCCESS)
}
