//! A sweep request: how to run a sweep spec (where to, on how many threads, which shard),
//! checked once with every problem reported together, and run.

use super::{Error, Result, Threads};
use crate::engine::shard::{Shard, ShardError};
use crate::engine::{Options, Progress, Report};
use crate::sweep::plan::Plan;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// How to run a sweep spec: `rollsweep sweep`'s flags, Python's `sweep()` keywords.
#[derive(Debug, Clone, PartialEq, Args)]
pub struct SweepRequest {
    /// Results directory [default: results/NAME/]; only with a single spec.
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Worker threads.
    #[command(flatten)]
    pub threads: Threads,
    /// Replace another sweep's results in the directory (or restart this one).
    #[arg(long)]
    pub overwrite: bool,
    /// Refuse plans with more runs than this.
    #[arg(long, default_value_t = crate::sweep::plan::DEFAULT_MAX_RUNS)]
    pub max_runs: u64,
    /// Runs per part file [default: from the plan size].
    #[arg(long)]
    pub chunk_size: Option<u64>,
    /// Compute only shard K of N (K from 0), leaving parts for `rollsweep merge`
    /// [default: from SLURM_ARRAY_TASK_ID/MIN/COUNT, or JOB_COMPLETION_INDEX with --shards].
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// The shard count of a Kubernetes indexed job (its completions; the index comes from
    /// JOB_COMPLETION_INDEX).
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
}

impl Default for SweepRequest {
    fn default() -> Self {
        super::defaults()
    }
}

/// A sweep spec read and validated into its plan, ready to run.
#[derive(Debug)]
pub struct Loaded {
    /// The spec file as the user named it.
    pub file: PathBuf,
    /// The spec's text, as written (the manifest keeps it).
    pub text: String,
    /// Its plan.
    pub plan: Plan,
}

impl Loaded {
    /// Reads and validates the spec `file`, refusing plans of more than `max_runs` runs.
    pub fn read(file: &Path, max_runs: u64) -> crate::Result<Self> {
        let plan = crate::sweep::load(file, max_runs)?;
        let text = std::fs::read_to_string(file).map_err(|e| crate::error::Error::io(file, e))?;
        Ok(Self { file: file.to_path_buf(), text, plan })
    }

    /// Runs the plan with `opts`, telling `progress` how far it is.
    pub fn run(&self, opts: &Options, progress: &dyn Progress) -> crate::Result<Report> {
        Ok(crate::jobs::run_plan(&self.plan, &self.file.display().to_string(), &self.text, opts, progress)?)
    }
}

impl SweepRequest {
    /// Every problem of running `files` spec files with this request, together; the
    /// shard to compute (from `--shard`, or a scheduler's environment read with `var`).
    pub fn check(&self, files: usize, var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>> {
        let mut problems = Vec::new();
        if self.out.is_some() && files > 1 {
            problems
                .push("--out takes a single spec; with several, each goes to results/<name>/".to_string());
        }
        let shard = match self.shard {
            Some(s) if self.shards.is_some_and(|n| n != s.count) => {
                Err(ShardError::Disagree { shard: s, shards: self.shards.unwrap_or(0) })
            }
            Some(s) => Ok(Some(s)),
            None => Shard::from_env(var, self.shards),
        };
        let shard = shard.map_err(|e| problems.push(e.to_string())).ok().flatten();
        if problems.is_empty() {
            Ok(shard)
        } else {
            Err(Error::Flags(problems))
        }
    }

    /// The engine's options for `plan`: its results go to `--out`, or else to
    /// `results_root/NAME/`; `threads` workers (the count resolved from `--threads`).
    pub fn options(
        &self,
        plan: &Plan,
        results_root: &Path,
        threads: usize,
        shard: Option<Shard>,
        stop: Arc<AtomicBool>,
    ) -> Options {
        Options {
            out_dir: self.out.clone().unwrap_or_else(|| results_root.join(&plan.name)),
            threads,
            overwrite: self.overwrite,
            chunk_size: self.chunk_size,
            max_chunks: None,
            shard,
            stop: Some(stop),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        request: SweepRequest,
    }

    fn parsed(flags: &[&str]) -> SweepRequest {
        Cli::parse_from(std::iter::once("sweep").chain(flags.iter().copied())).request
    }

    #[test]
    fn every_problem_of_a_sweep_request_is_reported_together() {
        let r = parsed(&["--out", "o", "--shard", "1/4", "--shards", "3"]);
        let e = r.check(2, |_| None).unwrap_err().to_string();
        assert_eq!(e.lines().count(), 2, "{e}");
        assert!(e.contains("--out takes a single spec"), "{e}");
        assert!(e.contains("1/4") && e.contains('3'), "{e}");
    }

    #[test]
    fn the_shard_comes_from_the_flag_or_else_the_scheduler() {
        assert_eq!(parsed(&["--shard", "1/4"]).check(1, |_| None).unwrap(), Shard::new(1, 4).ok());
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("3".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("5".to_string()),
            _ => None,
        };
        assert_eq!(SweepRequest::default().check(1, slurm).unwrap(), Shard::new(3, 5).ok());
        assert_eq!(SweepRequest::default().check(1, |_| None).unwrap(), None);
    }

    #[test]
    fn results_go_to_out_or_to_the_sweeps_own_directory() {
        let plan = crate::sweep::load(Path::new("sweeps/paper_case1.toml"), 1000).unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let default = SweepRequest::default().options(&plan, Path::new("results"), 2, None, stop.clone());
        assert_eq!(default.out_dir, Path::new("results").join(&plan.name));
        let given = parsed(&["--out", "elsewhere", "--overwrite"]).options(
            &plan,
            Path::new("results"),
            2,
            None,
            stop,
        );
        assert_eq!((given.out_dir, given.overwrite), (PathBuf::from("elsewhere"), true));
    }
}
