//! What a plan will cost before it runs: right-hand-side evaluations per run (from the
//! method and duration), wall time (from a measured evaluation cost), and disk.

use super::plan::Plan;
use crate::integrate::Method;
use crate::model::vehicle::{ix, Kernel, Kinematics, Vehicle, N_STATES};
use std::time::Instant;

/// Dormand–Prince evaluations per simulated second at rtol = 1e-6, measured on the paper's
/// cases (about 2 200 per 12 s run); grows about as rtol^(−1/7) (the steps are mostly
/// limited by stability, not error).
const DOPRI5_EVALS_PER_S_AT_1E6: f64 = 185.0;

/// An estimate of a plan's cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Simulations per item: 1 for runs, the scan and bisection steps for a search.
    pub sims_per_item: f64,
    /// Right-hand-side evaluations per run (runs that roll over stop early).
    pub rhs_per_run: f64,
    /// Wall time on `threads` threads (s).
    pub wall_s: f64,
    /// Size of `runs.parquet` before compression (bytes).
    pub runs_bytes: f64,
    /// Size of the traces before compression (bytes).
    pub trace_bytes: f64,
}

/// Measures the cost of one right-hand-side evaluation on this machine (ns), with the
/// default kernel.
pub fn measure_ns_per_rhs() -> f64 {
    measure_ns_per_rhs_with(Kernel::default())
}

/// Measures the cost of one right-hand-side evaluation with `kernel` (ns).
pub fn measure_ns_per_rhs_with(kernel: Kernel) -> f64 {
    let v = Vehicle::new(&Default::default(), 70.0 / 3.6, Kinematics::Body).with_kernel(kernel);
    let mut y = v.initial_state();
    y[ix::PHI] = 0.05;
    y[ix::R] = 0.2;
    let mut dy = [0.0; N_STATES];
    let n = 20_000;
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        acc += v.derivatives(&y, 0.05 + 1e-9 * i as f64, &mut dy).ay_m_per_s2;
    }
    std::hint::black_box(acc);
    t.elapsed().as_secs_f64() * 1e9 / n as f64
}

/// Estimates `plan` on `threads` threads given the cost of one evaluation.
pub fn estimate(plan: &Plan, threads: usize, ns_per_rhs: f64) -> Estimate {
    let c = &plan.base.config;
    let mut rhs_per_run = match c.method {
        Method::Rk4 { dt_s } => 4.0 * c.t_end_s / dt_s,
        // Plus the start and the manoeuvre, where steps are held by accuracy (~150).
        Method::Dopri5 { rtol, .. } => {
            (150.0 + DOPRI5_EVALS_PER_S_AT_1E6 * c.t_end_s) * (1e-6 / rtol).powf(1.0 / 7.0)
        }
    };
    let samples = c.trace_rate_hz.map_or(0.0, |r| c.t_end_s * r + 1.0);
    rhs_per_run += samples; // each trace sample off the step grid costs one evaluation
    let sims_per_item = match &plan.study {
        super::plan::Study::Runs => 1.0,
        super::plan::Study::Threshold { search, .. } => {
            let cell = (search.hi - search.lo) / (search.scan_points.max(2) - 1) as f64;
            search.scan_points as f64 + (cell / search.tolerance).log2().ceil().max(0.0)
        }
        super::plan::Study::Calibrate { range, tolerance, .. } => {
            2.0 + 2.0 * ((range[1] - range[0]) / tolerance).log2().ceil()
        }
    };
    let runs = plan.total as f64;
    let columns = 30.0 + plan.swept.len() as f64;
    Estimate {
        sims_per_item,
        rhs_per_run,
        wall_s: runs * sims_per_item * rhs_per_run * ns_per_rhs * 1e-9 / threads.max(1) as f64,
        runs_bytes: runs * columns * 8.0,
        trace_bytes: runs * samples * 19.0 * 8.0,
    }
}
