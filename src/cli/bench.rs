//! `rollsweep bench`: a fixed, built-in workload — the paper's model, 12 s runs of its three
//! cases over a speed × height grid — run through the real engine (Parquet output and
//! all) at one thread and at N, reporting throughput, real-time factor, cost per
//! right-hand-side evaluation, parallel efficiency beside the machine's own, the writer's
//! share and peak memory.

use crate::engine::{Options, Quiet, Report};
use crate::error::{Error, Result};
use crate::jobs::run_plan;
use crate::model::params::VehicleParams;
use crate::output::parquet::read_file;
use crate::sim::Kernel;
use crate::sweep::estimate::{measure_integrator_ns_per_rhs, measure_ns_per_rhs_with, VisitedStates};
use crate::sweep::plan::Plan;
use arrow_array::{Array, Float64Array, UInt64Array};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The workload: cases 1–3 (calibrated) × 40…135 km/h × h 0.45…1.00 m, 1 380 runs of 12 s.
pub const WORKLOAD: &str = r#"
name = "bench"
description = "paper cases 1-3 x speed 40..135 km/h step 5 x h 0.45..1.00 m step 0.025, 12 s runs"
[manoeuvre]
kind = "case1"
[[axis]]
param = "manoeuvre"
values = ["case1", "case2", "case3"]
[[axis]]
param = "speed_kmh"
start = 40
stop = 135
step = 5
[[axis]]
param = "height_m"
start = 0.45
stop = 1.00
step = 0.025
"#;

/// The benchmark's figures (JSON keys as in the README).
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// What was run.
    pub workload: Workload,
    /// Threads of the parallel pass.
    pub threads: usize,
    /// Rounds (each a one-thread, a scalar-kernel and a parallel pass, and the machine's own
    /// check); the figures are medians over them.
    pub repeat: usize,
    /// Runs per second on `threads` threads (wall clock, output included).
    pub runs_per_s: f64,
    /// Runs per second on one thread.
    pub runs_per_s_1_thread: f64,
    /// Simulated seconds per wall second per core (one-thread pass).
    pub rtf_per_core: f64,
    /// Mean right-hand-side evaluations per run.
    pub rhs_per_run: f64,
    /// Wall time per evaluation on one thread, integrator and output included (ns).
    pub ns_per_rhs: f64,
    /// Time of the bare right-hand side alone (ns), over the states that 24 of the
    /// workload's runs pass through.
    pub ns_per_rhs_kernel: f64,
    /// The integrator's own cost per evaluation (ns): the workload's method on as many
    /// states with a nearly free right-hand side, less that right-hand side's time, its
    /// arithmetic on the kernel's path (the baseline for the scalar kernel).
    pub ns_per_rhs_integrator: f64,
    /// Throughput on `threads` threads over `threads` × the one-thread throughput: the
    /// median over rounds of each round's ratio.
    pub parallel_efficiency: f64,
    /// The machine's own parallel efficiency, measured in the same rounds: as many
    /// evaluations of the bare right-hand side as a pass makes, on one thread and then
    /// split over `threads` threads (no output, nothing shared), the speed-up over
    /// `threads`. A host whose cores slow each other down gives less than 1.
    pub host_parallel_efficiency: f64,
    /// `parallel_efficiency` over `host_parallel_efficiency`, per round, then the median:
    /// what the engine keeps of what the machine gives.
    pub parallel_efficiency_vs_host: f64,
    /// Share of the parallel pass's capacity (wall time × threads) spent on output:
    /// encoding, writing and compacting, summed over threads.
    pub write_share: f64,
    /// Peak resident memory of the process (MB).
    pub peak_rss_mb: f64,
    /// The right-hand-side kernel of the passes (`simd` or `scalar`).
    pub kernel: String,
    /// The instructions the vector kernel ran on (`sse2` or `avx2`: the widest this CPU
    /// has, or `ROLLSWEEP_SIMD`); every path gives the same bits.
    pub simd_path: String,
    /// One-thread wall time of the scalar kernel's pass over the vector kernel's, the two
    /// alternating in this process: the median over rounds of each round's ratio (null
    /// when the kernel is `scalar`).
    pub speedup_vs_scalar: Option<f64>,
    /// The same for the bare right-hand side over the states of 24 of the workload's runs
    /// (null when the kernel is `scalar`).
    pub kernel_speedup_vs_scalar: Option<f64>,
    /// The bare scalar right-hand side over the same states (ns; null when the kernel is
    /// `scalar`).
    pub ns_per_rhs_kernel_scalar: Option<f64>,
    /// Every round's wall times, behind the medians.
    pub rounds: Vec<Round>,
    /// The cost of a tyre property file (`--tyre`), where one was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tyre: Option<TyreCost>,
}

/// What a tyre property file costs the right-hand side.
#[derive(Debug, Clone, Serialize)]
pub struct TyreCost {
    /// The file, as given.
    pub file: String,
    /// The bare right-hand side with the file on every wheel (ns), over the same states
    /// as `ns_per_rhs_kernel_paper`.
    pub ns_per_rhs_kernel: f64,
    /// The bare right-hand side with the paper's 1987 tyre (ns).
    pub ns_per_rhs_kernel_paper: f64,
    /// The file's kernel over the 1987 tyre's, the median of five alternating rounds'
    /// ratios.
    pub ratio_to_paper: f64,
}

/// The bare right-hand side of `kernel` with the tyre file at `path` on every wheel
/// against the paper's tyre, on the states 24 of the workload's runs pass through (the
/// same states for both, so that only the tyre differs), alternating, five rounds.
pub fn tyre_cost(path: &Path, kernel: Kernel) -> Result<TyreCost> {
    let file = crate::scenario::input::read_tyre_file(path, &path.display().to_string())?;
    let paper = VisitedStates::of(&workload_plan(false, kernel)?, KERNEL_RUNS);
    let fitted = paper.refitted(|p| VehicleParams {
        tyre_front: Some(file.clone()),
        tyre_rear: Some(file.clone()),
        ..p.clone()
    });
    let (mut ours, mut theirs, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..5 {
        let (a, b) =
            (fitted.measure_ns_per_rhs(kernel, KERNEL_ROUND), paper.measure_ns_per_rhs(kernel, KERNEL_ROUND));
        ours.push(a);
        theirs.push(b);
        ratios.push(a / b);
    }
    Ok(TyreCost {
        file: file.reference,
        ns_per_rhs_kernel: median_of(ours),
        ns_per_rhs_kernel_paper: median_of(theirs),
        ratio_to_paper: median_of(ratios),
    })
}

/// The workload's description.
#[derive(Debug, Clone, Serialize)]
pub struct Workload {
    /// In words.
    pub description: String,
    /// Runs.
    pub runs: u64,
    /// Simulated seconds summed over the runs (runs that roll over stop early).
    pub simulated_s: f64,
    /// Integrator.
    pub integrator: String,
    /// Traces on (100 Hz) or off.
    pub traces: bool,
}

/// Peak resident set size of this process (MB), from /proc (0 where unavailable).
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("VmHWM:")).map(|l| l.to_string()))
        .and_then(|l| l.split_whitespace().nth(1).and_then(|kb| kb.parse::<f64>().ok()))
        .map_or(0.0, |kb| kb / 1024.0)
}

/// The workload's plan on `kernel`, with traces at 100 Hz if asked.
pub fn workload_plan(traces: bool, kernel: Kernel) -> Result<Plan> {
    let mut text = format!("{WORKLOAD}[sim]\nkernel = \"{}\"\n", kernel.name());
    if traces {
        text.push_str("[trace]\nenabled = true\nrate_hz = 100\n");
    }
    let path = Path::new("<built-in bench workload>");
    let (spec, inputs) = crate::sweep::parse(path, &text)?;
    Plan::from_spec(&spec, inputs, u64::MAX)
        .map_err(|_| Error::dataset(path, "the built-in workload does not validate (a bug)"))
}

fn scratch_dir(tag: &str) -> PathBuf {
    std::env::temp_dir().join(format!("rollsweep-bench-{}-{tag}", std::process::id()))
}

fn pass(plan: &Plan, threads: usize, tag: &str) -> Result<Pass> {
    let dir = scratch_dir(tag);
    let _ = std::fs::remove_dir_all(&dir);
    let opts = Options { overwrite: true, ..Options::new(dir.clone(), threads) };
    let report = run_plan(plan, "<bench>", WORKLOAD, &opts, &Quiet)?;
    let (_, batches, _) = read_file(&dir.join("runs.parquet"))?;
    let (mut simulated, mut evals) = (0.0, 0u64);
    for b in &batches {
        let t =
            b.column_by_name("t_final_s").and_then(|c| c.as_any().downcast_ref::<Float64Array>().cloned());
        let e = b.column_by_name("rhs_evals").and_then(|c| c.as_any().downcast_ref::<UInt64Array>().cloned());
        if let (Some(t), Some(e)) = (t, e) {
            simulated += t.iter().flatten().sum::<f64>();
            evals += e.iter().flatten().sum::<u64>();
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok((report, simulated, evals))
}

/// One pass: the engine's report, the simulated seconds and the evaluations.
type Pass = (Report, f64, u64);

/// The pass with the median wall time of `passes` (machines here are shared and noisy;
/// the median of each keeps the ratio between them honest).
fn median(mut passes: Vec<Pass>) -> Pass {
    passes.sort_by(|a, b| a.0.wall_s.total_cmp(&b.0.wall_s));
    passes.swap_remove(passes.len() / 2)
}

/// The median of `v` (not empty).
fn median_of(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One round's wall times (s), in the order they ran; `bench --json` lists them all, so
/// that the spread behind each median shows.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Round {
    /// The one-thread pass.
    pub one_thread_s: f64,
    /// The scalar kernel's one-thread pass (null when the kernel is `scalar`).
    pub scalar_s: Option<f64>,
    /// The pass on `threads` threads.
    pub threads_s: f64,
    /// The bare right-hand side on one thread, as many evaluations as the pass made.
    pub host_one_thread_s: f64,
    /// The same evaluations split over `threads` threads.
    pub host_threads_s: f64,
}

impl Round {
    /// The engine's speed-up on `threads` threads.
    fn speedup(&self) -> f64 {
        self.one_thread_s / self.threads_s
    }

    /// The bare right-hand side's speed-up on `threads` threads.
    fn host_speedup(&self) -> f64 {
        self.host_one_thread_s / self.host_threads_s
    }
}

/// The median pass of each kind, and the median over rounds of each round's ratio of
/// wall times (machines here are shared and noisy).
struct Passes {
    /// One thread, `kernel`.
    one: Pass,
    /// `threads` threads, `kernel`.
    many: Pass,
    /// Every round's times.
    rounds: Vec<Round>,
}

impl Passes {
    /// The median over rounds of `ratio` (`None` where a round has none).
    fn median(&self, ratio: impl Fn(&Round) -> Option<f64>) -> Option<f64> {
        let v: Vec<f64> = self.rounds.iter().filter_map(ratio).collect();
        (!v.is_empty()).then(|| median_of(v))
    }
}

/// The machine's own parallel speed-up on the work of a pass: `evaluations` of the bare
/// right-hand side of `kernel` on this thread, then the same number split over `threads`
/// threads released at once; the two wall times (s). Without output or anything shared,
/// their ratio is `threads` unless the cores slow each other down.
fn host_round(kernel: Kernel, threads: usize, evaluations: u64) -> (f64, f64) {
    let start = std::time::Instant::now();
    measure_ns_per_rhs_with(kernel, evaluations as usize);
    let one = start.elapsed().as_secs_f64();
    let share = evaluations.div_ceil(threads as u64) as usize;
    let go = std::sync::Barrier::new(threads + 1);
    let many = std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                go.wait();
                measure_ns_per_rhs_with(kernel, share)
            });
        }
        go.wait();
        std::time::Instant::now()
    })
    .elapsed()
    .as_secs_f64();
    (one, many)
}

/// `repeat` rounds of a one-thread pass of `plan`, one of `scalar` when given, one of
/// `plan` on `threads`, and a [`host_round`] of `kernel` on as many evaluations as the
/// pass made. The ratios are taken within each round, then their median: a machine whose
/// speed drifts over the benchmark slows the passes of a round alike, so the ratios stay
/// honest where the medians of each kind would not.
fn alternating_passes(
    plan: &Plan,
    scalar: Option<&Plan>,
    kernel: Kernel,
    threads: usize,
    repeat: usize,
) -> Result<Passes> {
    let (mut one, mut many, mut rounds) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..repeat.max(1) {
        let ours = pass(plan, 1, &format!("1-{i}"))?;
        let theirs = scalar.map(|s| pass(s, 1, &format!("1s-{i}"))).transpose()?;
        let parallel = pass(plan, threads, &format!("n-{i}"))?;
        let (host_one_thread_s, host_threads_s) = host_round(kernel, threads, ours.2);
        rounds.push(Round {
            one_thread_s: ours.0.wall_s,
            scalar_s: theirs.map(|t| t.0.wall_s),
            threads_s: parallel.0.wall_s,
            host_one_thread_s,
            host_threads_s,
        });
        one.push(ours);
        many.push(parallel);
    }
    Ok(Passes { one: median(one), many: median(many), rounds })
}

/// Evaluations per round of the bare right-hand side's timing.
const KERNEL_ROUND: usize = 200_000;

/// Runs of the workload whose states the bare right-hand side is timed on.
const KERNEL_RUNS: u64 = 24;

/// The bare right-hand side of `kernel` and of the scalar kernel (ns) over the states
/// that 24 of the workload's runs pass through (`states`), measured in alternation, five
/// rounds of 200 000 evaluations (0.03–0.1 s each: shorter rounds put the ratio at the
/// mercy of a shared machine's hiccups): the median of each, and the median of the
/// rounds' ratios (scalar over `kernel`). libm's cost depends on its arguments: at the
/// one state of a plan's estimate the scalar kernel takes 0.43 µs, over a run's states
/// 0.51 µs; the vector kernel has no branch and takes the same at either.
fn kernel_costs(kernel: Kernel, states: &VisitedStates) -> (f64, Option<(f64, f64)>) {
    let (mut ours, mut scalar, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..5 {
        let ns = states.measure_ns_per_rhs(kernel, KERNEL_ROUND);
        ours.push(ns);
        if kernel != Kernel::Scalar {
            let ns_scalar = states.measure_ns_per_rhs(Kernel::Scalar, KERNEL_ROUND);
            scalar.push(ns_scalar);
            ratios.push(ns_scalar / ns);
        }
    }
    (median_of(ours), (!scalar.is_empty()).then(|| (median_of(scalar), median_of(ratios))))
}

/// Runs the benchmark on `kernel`, on one thread and on `threads`, `repeat` passes each,
/// alternating with each other and (with the vector kernel) with the scalar kernel's
/// one-thread passes.
pub fn run(threads: usize, traces: bool, repeat: usize, kernel: Kernel) -> Result<BenchReport> {
    let plan = workload_plan(traces, kernel)?;
    let scalar = if kernel == Kernel::Scalar { None } else { Some(workload_plan(traces, Kernel::Scalar)?) };
    let threads =
        if threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { threads };
    let passes = alternating_passes(&plan, scalar.as_ref(), kernel, threads, repeat)?;
    let speedup = passes.median(|r| Some(r.speedup())).expect("at least one round");
    let host_speedup = passes.median(|r| Some(r.host_speedup())).expect("at least one round");
    let engine_over_host =
        passes.median(|r| Some(r.speedup() / r.host_speedup())).expect("at least one round");
    let speedup_vs_scalar = passes.median(|r| r.scalar_s.map(|s| s / r.one_thread_s));
    let ((one, simulated, evals), (many, _, _)) = (passes.one, passes.many);
    let (ns_kernel, ns_kernel_scalar) = kernel_costs(kernel, &VisitedStates::of(&plan, KERNEL_RUNS));
    let path = kernel.runs_on(crate::sim::Path::chosen());
    let ns_integrator = measure_integrator_ns_per_rhs(plan.base.config.method, path);
    let runs = plan.total as f64;
    let integrator = match plan.base.config.method {
        crate::integrate::Method::Rk4 { dt_s } => format!("rk4, dt = {dt_s} s"),
        crate::integrate::Method::Dopri5 { rtol, h_max_s } => {
            format!("dopri5, rtol = {rtol:e}, h_max = {h_max_s} s")
        }
    };
    let rate_1 = runs / one.wall_s;
    let rate_n = runs / many.wall_s;
    Ok(BenchReport {
        workload: Workload {
            description: plan.description.clone().unwrap_or_default(),
            runs: plan.total,
            simulated_s: simulated,
            integrator,
            traces,
        },
        threads,
        repeat,
        runs_per_s: rate_n,
        runs_per_s_1_thread: rate_1,
        rtf_per_core: simulated / one.wall_s,
        rhs_per_run: evals as f64 / runs,
        ns_per_rhs: one.wall_s * 1e9 / evals as f64,
        ns_per_rhs_kernel: ns_kernel,
        ns_per_rhs_integrator: ns_integrator,
        parallel_efficiency: speedup / threads as f64,
        host_parallel_efficiency: host_speedup / threads as f64,
        parallel_efficiency_vs_host: engine_over_host,
        write_share: many.write_s / (many.wall_s * threads as f64),
        peak_rss_mb: peak_rss_mb(),
        kernel: kernel.name().to_string(),
        simd_path: crate::sim::Path::chosen().name().to_string(),
        speedup_vs_scalar,
        kernel_speedup_vs_scalar: ns_kernel_scalar.map(|(_, ratio)| ratio),
        ns_per_rhs_kernel_scalar: ns_kernel_scalar.map(|(ns, _)| ns),
        rounds: passes.rounds,
        tyre: None,
    })
}

/// The benchmark as a table.
pub fn table(r: &BenchReport) -> String {
    let kernel = match (r.speedup_vs_scalar, r.kernel_speedup_vs_scalar) {
        (Some(run), Some(rhs)) => {
            format!(
                "{} on {}: {run:.2}x the scalar kernel per run, {rhs:.2}x per bare evaluation",
                r.kernel, r.simd_path
            )
        }
        _ => r.kernel.clone(),
    };
    let rows: [(&str, String); 10] = [
        (
            "workload",
            format!(
                "{} ({} runs, {:.0} simulated s)",
                r.workload.description, r.workload.runs, r.workload.simulated_s
            ),
        ),
        (
            "integrator",
            format!(
                "{}{}",
                r.workload.integrator,
                if r.workload.traces { ", traces at 100 Hz" } else { ", traces off" }
            ),
        ),
        (
            "runs/s",
            format!("{:.0} on {} threads, {:.0} on 1", r.runs_per_s, r.threads, r.runs_per_s_1_thread),
        ),
        ("kernel", kernel),
        ("real-time factor per core", format!("{:.0}x", r.rtf_per_core)),
        ("rhs evaluations per run", format!("{:.0}", r.rhs_per_run)),
        (
            "ns per evaluation",
            format!(
                "{:.0} (the bare right-hand side: {:.0}; the integrator alone: {:.0})",
                r.ns_per_rhs, r.ns_per_rhs_kernel, r.ns_per_rhs_integrator
            ),
        ),
        (
            "parallel efficiency",
            format!(
                "{:.1} % at {} threads (this machine's for the bare right-hand side: {:.1} %; \
                 the engine keeps {:.1} % of it)",
                100.0 * r.parallel_efficiency,
                r.threads,
                100.0 * r.host_parallel_efficiency,
                100.0 * r.parallel_efficiency_vs_host
            ),
        ),
        ("writing output", format!("{:.2} % of wall time", 100.0 * r.write_share)),
        ("peak memory", format!("{:.1} MB", r.peak_rss_mb)),
    ];
    let mut out = String::new();
    for (k, v) in &rows {
        out.push_str(&format!("{k:<28} {v}\n"));
    }
    if let Some(t) = &r.tyre {
        out.push_str(&format!(
            "{:<28} {}: {:.0} ns per bare evaluation on every wheel, {:.2}x the 1987 tyre's {:.0} ns\n",
            "tyre file", t.file, t.ns_per_rhs_kernel, t.ratio_to_paper, t.ns_per_rhs_kernel_paper
        ));
    }
    out
}
