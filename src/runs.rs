//! A sweep's runs as an engine [`Job`]: run i is resolved from the plan, simulated, and
//! turned into a `runs.parquet` row (and a trace when traces are on).

use crate::engine::{Computed, Identity, Job};
use crate::output::runs::{table, RunRow};
use crate::output::table::TableDef;
use crate::sim::simulate;
use crate::sweep::plan::Plan;

/// The runs of a plan.
pub struct RunJob<'a> {
    plan: &'a Plan,
    identity: Identity,
}

impl<'a> RunJob<'a> {
    /// The runs of `plan`, read from `spec_file` whose text is `spec_text`.
    pub fn new(plan: &'a Plan, spec_file: &str, spec_text: &str) -> Self {
        let identity = Identity {
            name: plan.name.clone(),
            description: plan.description.clone(),
            spec_file: spec_file.to_string(),
            spec_text: spec_text.to_string(),
            spec_hash: plan.spec_hash.clone(),
            resolved: plan.resolved.clone(),
        };
        Self { plan, identity }
    }
}

/// Runs a simulation, turning a panic into a failure message instead of a crash.
fn guarded(input: &crate::sim::RunInput) -> Result<crate::sim::RunOutput, String> {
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
        let (summary, trace) = match out {
            Ok(o) => (Ok(o.summary), o.trace),
            Err(e) => (Err(e), None),
        };
        let row = RunRow::new(self.plan, &run, summary);
        let trace = trace.map(|t| (row.run_id.clone(), t));
        Computed { row, trace }
    }

    fn traces(&self) -> bool {
        self.plan.base.config.trace_rate_hz.is_some()
    }

    fn identity(&self) -> &Identity {
        &self.identity
    }
}
