//! A sweep's runs as an engine [`Job`]: run i is resolved from the plan, simulated, and
//! turned into a `runs.parquet` row (and a trace when traces are on).

use super::StaticCache;
use crate::engine::{Computed, Identity, Job};
use crate::output::runs::{table, Described, RunRow};
use crate::output::table::TableDef;
use crate::sim::{simulate, RunInput, RunOutput};
use crate::sweep::plan::Plan;

/// The runs of a plan.
pub struct RunJob<'a> {
    plan: &'a Plan,
    identity: Identity,
    statics: StaticCache,
}

impl<'a> RunJob<'a> {
    /// The runs of `plan`, read from `spec_file` whose text is `spec_text`.
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        Self { plan, identity: super::identity(plan, spec_file, spec_text), statics: StaticCache::default() }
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
        let out = match &run.input {
            Ok(input) => guarded(input),
            Err(e) => Err(e.clone()),
        };
        let statics = run.input.as_ref().ok().map(|i| self.statics.get(&i.vehicle));
        let (result, trace) = match out {
            Ok(o) => (Ok(o.summary), o.trace),
            Err(e) => (Err(e), None),
        };
        let row = RunRow { run: Described::new(self.plan, &run, statics), result };
        let trace = trace.map(|t| (row.run.run_id.clone(), t));
        Computed { row, trace }
    }

    fn traces(&self) -> bool {
        self.plan.base.config.trace_rate_hz.is_some()
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}
