//! A sweep's runs as an engine [`Job`]: run i is resolved from the plan, simulated, and
//! turned into a `runs.parquet` row (and a trace when traces are on).
//!
//! A run that appears more than once in a plan (the paper's speed and height sweeps share
//! their 60 km/h, 0.55 m point) is simulated once per process: every appearance keeps its
//! row, under its own `run_id`, and the later ones name the first in `same_as`. Only the
//! first stores a trace, so traces join runs 1:1 on `run_id`. Repeats are found from the
//! plan's structure ([`Repeats`]), so they are the same at every plan size and in every
//! shard.

use super::StaticCache;
use crate::engine::{Computed, Identity, Job};
use crate::output::runs::{table, Described, RunRow};
use crate::output::table::TableDef;
use crate::sim::{simulate, RunInput, RunOutput};
use crate::sweep::error::RunError;
use crate::sweep::plan::{Plan, Repeats};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// The one simulation of a repeated run, shared by its appearances in this process.
type Shared = Arc<OnceLock<Result<RunOutput, RunError>>>;

/// The runs of a plan.
pub struct RunJob<'a> {
    plan: &'a Plan,
    identity: Identity,
    statics: StaticCache,
    /// Which runs repeat which, from the plan's structure.
    repeats: Repeats,
    /// The simulation of each repeated run's first appearance, made when first needed.
    shared: Mutex<HashMap<u64, Shared>>,
}

impl<'a> RunJob<'a> {
    /// The runs of `plan`, read from `spec_file` whose text is `spec_text`.
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        Self {
            plan,
            identity: super::identity(plan, spec_file, spec_text),
            statics: StaticCache::default(),
            repeats: plan.repeats(),
            shared: Mutex::default(),
        }
    }

    /// The shared simulation of the run whose first appearance is `first`.
    fn shared(&self, first: u64) -> Shared {
        self.shared.lock().expect("no panic while the lock is held").entry(first).or_default().clone()
    }
}

/// Runs a simulation, turning a panic into a failure message instead of a crash.
pub fn guarded(input: &RunInput) -> Result<RunOutput, RunError> {
    match std::panic::catch_unwind(|| simulate(input)) {
        Ok(result) => Ok(result?),
        Err(_) => Err(RunError::Panicked),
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
        let seen = self.repeats.occurrence(self.plan, &run);
        let first = (seen.first != index).then_some(seen.first);
        let out = match &run.input {
            Ok(input) if seen.repeated => self.shared(seen.first).get_or_init(|| guarded(input)).clone(),
            Ok(input) => guarded(input),
            Err(e) => Err(e.clone()),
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

    fn traces_speed(&self) -> bool {
        self.plan.has_speed_states()
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}
