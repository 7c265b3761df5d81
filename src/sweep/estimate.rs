//! What a plan will cost before it runs: right-hand-side evaluations per run (from the
//! method and duration), wall time (from a measured evaluation cost), and disk.

use super::plan::Plan;
use crate::integrate::{integrate, Method, Observer, OdeSystem, Step};
use crate::model::lanes::Path;
use crate::model::manoeuvre::Manoeuvre;
use crate::model::params::VehicleParams;
use crate::model::vehicle::{ix, Kernel, Kinematics, State, Vehicle, N_STATES};
use crate::sim::visited_states;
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
/// default kernel: 20 000 evaluations, a few milliseconds, enough for a plan's estimate.
pub fn measure_ns_per_rhs() -> f64 {
    measure_ns_per_rhs_with(Kernel::default(), 20_000)
}

/// Measures the cost of one right-hand-side evaluation with `kernel` (ns), over
/// `evaluations` of them at one cornering state.
pub fn measure_ns_per_rhs_with(kernel: Kernel, evaluations: usize) -> f64 {
    let v = Vehicle::new(&Default::default(), 70.0 / 3.6, Kinematics::Body).with_kernel(kernel);
    let mut y = v.initial_state();
    y[ix::PHI] = 0.05;
    y[ix::R] = 0.2;
    let mut dy = [0.0; N_STATES];
    let n = evaluations.max(1);
    let t = Instant::now();
    let mut acc = 0.0;
    for i in 0..n {
        acc += v.derivatives(&y, 0.05 + 1e-9 * i as f64, &mut dy).ay_m_per_s2;
    }
    std::hint::black_box(acc);
    t.elapsed().as_secs_f64() * 1e9 / n as f64
}

/// The states a sample of a plan's runs pass through, each run with its own vehicle: what
/// the right-hand side is timed on when its cost should be the one a sweep sees.
pub struct VisitedStates {
    runs: Vec<(Vehicle, Vec<(State, f64)>)>,
}

impl VisitedStates {
    /// The states of `runs` of `plan`'s runs spread evenly over it (open-loop runs that
    /// resolve; others are skipped), each kept with its vehicle.
    pub fn of(plan: &Plan, runs: u64) -> Self {
        let n = runs.min(plan.total);
        let runs = (0..n)
            .map(|j| j * plan.total / n)
            .filter_map(|i| plan.run(i).input.ok())
            .filter(|input| !matches!(input.manoeuvre, Manoeuvre::ClosedLoop { .. }))
            .filter_map(|input| {
                let c = &input.config;
                let vehicle = Vehicle::new(&input.vehicle, input.speed_kmh / 3.6, c.kinematics);
                let states = visited_states(&vehicle, &input.manoeuvre, c.method, c.t_end_s).ok()?;
                Some((vehicle, states))
            })
            .collect();
        Self { runs }
    }

    /// The same states, each run's vehicle changed by `refit` (to time another tyre on
    /// the states the workload passes through).
    pub fn refitted(&self, refit: impl Fn(&VehicleParams) -> VehicleParams) -> Self {
        let runs = self
            .runs
            .iter()
            .map(|(v, states)| {
                (Vehicle::new(&refit(v.params()), v.vx_m_per_s(), v.kinematics()), states.clone())
            })
            .collect();
        Self { runs }
    }

    /// States in all.
    pub fn len(&self) -> usize {
        self.runs.iter().map(|(_, s)| s.len()).sum()
    }

    /// Whether no run gave a state.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The cost of one evaluation of `kernel`'s right-hand side (ns): every state in turn,
    /// run by run with the run's vehicle, until at least `evaluations` are done (0 when
    /// there is no state).
    pub fn measure_ns_per_rhs(&self, kernel: Kernel, evaluations: usize) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let vehicles: Vec<Vehicle> = self.runs.iter().map(|(v, _)| v.clone().with_kernel(kernel)).collect();
        let mut dy = [0.0; N_STATES];
        let (mut done, mut acc) = (0, 0.0);
        let t = Instant::now();
        while done < evaluations.max(1) {
            for (v, (_, states)) in vehicles.iter().zip(&self.runs) {
                for (y, delta) in states {
                    acc += v.derivatives(y, *delta, &mut dy).ay_m_per_s2;
                }
                done += states.len();
            }
        }
        std::hint::black_box(acc);
        t.elapsed().as_secs_f64() * 1e9 / done as f64
    }
}

/// A system of [`N_STATES`] states whose right-hand side costs almost nothing: nine
/// damped oscillators at 60–68 rad/s (ζ ≈ 0.3, near the wheel-hop mode that sets the
/// vehicle's steps) and one integrator. For measuring the integrator alone.
/// On the integrator's arithmetic path `.0`.
struct FreeSystem(Path);

impl OdeSystem<N_STATES> for FreeSystem {
    type Aux = ();

    #[inline(never)]
    fn rhs(&self, _t: f64, y: &[f64; N_STATES], dy: &mut [f64; N_STATES]) {
        for i in 0..9 {
            let omega = 60.0 + i as f64;
            dy[i] = y[i + 9];
            dy[i + 9] = -omega * omega * y[i] - 40.0 * y[i + 9];
        }
        dy[18] = y[0];
    }

    fn simd_path(&self) -> Path {
        self.0
    }
}

/// Watches nothing: the integrator's cost without an observer's.
struct Unobserved;

impl Observer<N_STATES, FreeSystem> for Unobserved {
    fn start(&mut self, _: &FreeSystem, _: f64, _: &[f64; N_STATES], _: &[f64; N_STATES], _: &()) {}
    fn step(&mut self, _: &FreeSystem, _: &Step<'_, N_STATES, ()>) {}
}

/// The integrator's own cost per right-hand-side evaluation (ns) with `method` on
/// [`N_STATES`] states: 12 s runs of a system whose right-hand side is nearly free, less
/// the time of those evaluations alone. What every evaluation inside a run costs beyond
/// the kernel at the least (stage sums, error norm, dense output, step control), before
/// the observer's measurements, with the integrator's arithmetic on `path`. The median of
/// five rounds.
pub fn measure_integrator_ns_per_rhs(method: Method, path: Path) -> f64 {
    let mut y0 = [0.0; N_STATES];
    for (i, y) in y0.iter_mut().take(9).enumerate() {
        *y = 0.01 * (i as f64 + 1.0);
    }
    let mut rounds: Vec<f64> = (0..5).map(|_| integrator_round(method, path, &y0)).collect();
    rounds.sort_by(f64::total_cmp);
    rounds[2]
}

/// One round of [`measure_integrator_ns_per_rhs`].
fn integrator_round(method: Method, path: Path, y0: &[f64; N_STATES]) -> f64 {
    let runs = 40;
    let t = Instant::now();
    let mut evals = 0;
    for _ in 0..runs {
        let out = integrate(&mut FreeSystem(path), method, 0.0, *y0, 12.0, &mut Unobserved);
        evals += out.map_or(0, |o| o.stats.rhs_evals);
    }
    let integrated_ns = t.elapsed().as_secs_f64() * 1e9;
    // The same evaluations alone, each fed by the last, as the stages are.
    let (mut y, mut dy) = (*y0, [0.0; N_STATES]);
    let t = Instant::now();
    for _ in 0..evals {
        FreeSystem(path).rhs(0.0, &y, &mut dy);
        y[0] += 1e-300 * dy[9];
    }
    let rhs_ns = t.elapsed().as_secs_f64() * 1e9;
    std::hint::black_box(y);
    (integrated_ns - rhs_ns).max(0.0) / evals.max(1) as f64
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_free_system_takes_the_vehicles_kind_of_steps() {
        let y0 = [0.01; N_STATES];
        let method = Method::Dopri5 { rtol: 1e-6, h_max_s: 0.1 };
        let out = integrate(&mut FreeSystem(Path::Sse2), method, 0.0, y0, 12.0, &mut Unobserved).unwrap();
        // Held near the explicit stability limit of the 68 rad/s mode, as the vehicle's
        // wheel hop holds its steps: about 2 000 evaluations in 12 s, not a handful.
        assert!((1_000..5_000).contains(&out.stats.rhs_evals), "{:?}", out.stats);
        assert!(out.y.iter().all(|v| v.is_finite()));
        let ns = measure_integrator_ns_per_rhs(method, Path::chosen());
        assert!(ns.is_finite() && ns > 0.0, "{ns}");
    }
}
