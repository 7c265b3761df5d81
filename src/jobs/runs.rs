//! A sweep's runs as an engine [`Job`]: run i is resolved from the plan, simulated, and
//! turned into a `runs.parquet` row (and a trace when traces are on).
//!
//! A run that appears more than once in a plan (the paper's speed and height sweeps share
//! their 60 km/h, 0.55 m point) is simulated once per process: every appearance keeps its
//! row, under its own `run_id`, and the later ones name the first in `same_as`. Only the
//! first stores a trace, so traces join runs 1:1 on `run_id`.

use super::StaticCache;
use crate::engine::{Computed, Identity, Job};
use crate::output::runs::{table, Described, RunRow};
use crate::output::table::TableDef;
use crate::sim::{simulate, RunInput, RunOutput};
use crate::sweep::plan::Plan;
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::OnceLock;

/// Plans up to this size are searched for repeated runs; larger ones are not (the search
/// resolves and hashes every run, about 2 µs each).
pub const MAX_DEDUP_RUNS: u64 = 2_000_000;

/// The runs of a plan.
pub struct RunJob<'a> {
    plan: &'a Plan,
    identity: Identity,
    statics: StaticCache,
    /// Each repeated run's index → the index of its first appearance.
    first_of: HashMap<u64, u64>,
    /// The one simulation of each first appearance that repeats.
    shared: HashMap<u64, OnceLock<Result<RunOutput, String>>>,
}

/// The repeated runs of `plan`: each later appearance's index → the first's.
pub fn repeats(plan: &Plan) -> HashMap<u64, u64> {
    if plan.total > MAX_DEDUP_RUNS {
        return HashMap::new();
    }
    let hashes: Vec<Option<String>> = (0..plan.total)
        .into_par_iter()
        .map(|i| plan.run(i).input.ok().map(|input| crate::sweep::plan::run_hash(&input)))
        .collect();
    let mut first: HashMap<&str, u64> = HashMap::new();
    let mut first_of = HashMap::new();
    for (i, h) in hashes.iter().enumerate() {
        if let Some(h) = h {
            let f = *first.entry(h.as_str()).or_insert(i as u64);
            if f != i as u64 {
                first_of.insert(i as u64, f);
            }
        }
    }
    first_of
}

impl<'a> RunJob<'a> {
    /// The runs of `plan`, read from `spec_file` whose text is `spec_text`.
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        let first_of = repeats(plan);
        let shared = first_of.values().map(|&f| (f, OnceLock::new())).collect();
        Self {
            plan,
            identity: super::identity(plan, spec_file, spec_text),
            statics: StaticCache::default(),
            first_of,
            shared,
        }
    }
}

/// Runs a simulation, turning a panic into a failure message instead of a crash.
pub fn guarded(input: &RunInput) -> Result<RunOutput, String> {
    match std::panic::catch_unwind(|| simulate(input)) {
        Ok(Ok(out)) => Ok(out),
        Ok(Err(e)) => Err(e.to_string()),
        Err(_) => Err("internal error: the simulation panicked (please report this run)".into()),
    }
}

impl Job for RunJob<'_> {
    type Row = RunRow;

    fn table_name(&self) -> &'static str {
        "runs"
    }

    fn total(&self) -> u64 {
        self.plan.total
    }

    fn table(&self) -> TableDef<RunRow> {
        table(self.plan)
    }

    fn compute(&self, index: u64) -> Computed<RunRow> {
        let run = self.plan.run(index);
        let first = self.first_of.get(&index).copied();
        let out = match (&run.input, self.shared.get(&first.unwrap_or(index))) {
            (Ok(input), Some(once)) => once.get_or_init(|| guarded(input)).clone(),
            (Ok(input), None) => guarded(input),
            (Err(e), _) => Err(e.clone()),
        };
        let statics = run.input.as_ref().ok().map(|i| self.statics.get(&i.vehicle));
        let (result, trace) = match out {
            Ok(o) => (Ok(o.summary), o.trace),
            Err(e) => (Err(e), None),
        };
        let mut described = Described::new(self.plan, &run, statics);
        described.same_as = first.map(|f| crate::sweep::plan::run_id(&self.plan.spec_hash, f));
        let row = RunRow { run: described, result };
        let trace = trace.filter(|_| first.is_none()).map(|t| (row.run.run_id.clone(), t));
        Computed { row, trace }
    }

    fn traces(&self) -> bool {
        self.plan.base.config.trace_rate_hz.is_some()
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}
