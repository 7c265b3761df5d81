//! Integrators for the vehicle (or any fixed-size ODE system): classic fixed-step RK4 and
//! an adaptive Dormand–Prince 5(4) pair, with a common dense output, step-aligned
//! breakpoints and event location.
//!
//! The system is a pure right-hand side on fixed-size arrays ([`OdeSystem`]); the driver
//! ([`integrate`]) owns stepping, lands steps exactly on the system's breakpoints (kinks of
//! the input), and locates the zero crossings of the system's event functions inside a
//! step on the dense output, then re-takes the step so that it ends at the event. Nothing
//! in the loop allocates.

mod dopri5;
mod rk4;
pub mod roots;

use crate::model::lanes::Path;
use serde::{Deserialize, Serialize};

/// Most event functions a system may have active at once.
pub const MAX_EVENTS: usize = 8;

/// An event function g(t) = `scale` · y\[`component`\] + `offset`, linear in one state
/// component so that it can be evaluated on the dense output at no cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventFn {
    /// State component the event looks at.
    pub component: usize,
    /// Factor on the component.
    pub scale: f64,
    /// Added constant.
    pub offset: f64,
}

impl EventFn {
    /// g evaluated on a state.
    #[inline]
    pub fn value<const N: usize>(&self, y: &[f64; N]) -> f64 {
        self.scale * y[self.component] + self.offset
    }
}

/// What the driver does after the system has handled an event or breakpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Keep integrating.
    Continue,
    /// Stop here: the run is over (for example at rollover).
    Stop,
}

/// A system ẏ = f(t, y) with optional events and breakpoints.
pub trait OdeSystem<const N: usize> {
    /// Extra outputs of one evaluation (e.g. lateral acceleration), kept at step ends.
    type Aux: Copy + Default;

    /// Writes f(t, y) into `dy` and returns the auxiliary outputs. Must not allocate.
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Self::Aux;

    /// First instant strictly after `t` where f is not smooth in t (+∞ if none).
    fn next_breakpoint(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    /// Called when a step lands on a breakpoint.
    fn on_breakpoint(&mut self, _t: f64, _y: &[f64; N]) -> Action {
        Action::Continue
    }

    /// The event functions active now; a zero crossing of any of them is an event.
    fn events(&self) -> &[EventFn] {
        &[]
    }

    /// Called at an event of function `which` (index into [`OdeSystem::events`]), with
    /// `rising` true when g crossed from negative to positive.
    fn on_event(&mut self, _which: usize, _rising: bool, _t: f64, _y: &[f64; N]) -> Action {
        Action::Continue
    }

    /// A reason to stop with an error if the state has left the system's domain.
    fn out_of_domain(&self, _t: f64, _y: &[f64; N]) -> Option<String> {
        None
    }

    /// A factor on the adaptive tolerance now (1 = as set): a system can ask for more
    /// accuracy in a phase whose outcome is sensitive, such as a wheel in the air.
    fn tolerance_factor(&self) -> f64 {
        1.0
    }

    /// The instructions the integrator's own arithmetic (stage sums, error norm, dense
    /// output) runs on: a system whose right-hand side has a vector path asks for the same
    /// one. Every path gives the same bits (the same operations in the same order, no FMA).
    fn simd_path(&self) -> Path {
        Path::Sse2
    }

    /// Typical magnitude of each component for the adaptive error norm; 0 leaves a
    /// component out (pure integrals such as the path, which feed nothing back).
    fn error_scale(&self) -> [f64; N] {
        [1.0; N]
    }
}

/// Dense output over one step: y(t₀ + θh) = r₁ + θ(r₂ + (1 − θ)(r₃ + θ(r₄ + (1 − θ) r₅))).
///
/// With r₅ = 0 this is the cubic Hermite interpolant through (y₀, f₀) and (y₁, f₁), used
/// for RK4; Dormand–Prince fills r₅ for its fourth-order continuous extension.
#[derive(Debug, Clone, Copy)]
pub struct Dense<const N: usize> {
    /// Step start (s).
    pub t0: f64,
    /// Step size (s).
    pub h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    fn hermite(t0: f64, h: f64, y0: &[f64; N], f0: &[f64; N], y1: &[f64; N], f1: &[f64; N]) -> Self {
        let mut r = [[0.0; N]; 5];
        for i in 0..N {
            let dy = y1[i] - y0[i];
            let bspl = h * f0[i] - dy;
            r[0][i] = y0[i];
            r[1][i] = dy;
            r[2][i] = bspl;
            r[3][i] = dy - h * f1[i] - bspl;
        }
        Self { t0, h, r }
    }

    /// Component `i` at time `t` (inside the step).
    #[inline]
    pub fn value(&self, i: usize, t: f64) -> f64 {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let r = &self.r;
        r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])))
    }

    /// Time derivative of component `i` at time `t`.
    #[inline]
    pub fn rate(&self, i: usize, t: f64) -> f64 {
        let th = (t - self.t0) / self.h;
        let r = &self.r;
        let (a, b, c, d, e) = (r[0][i], r[1][i], r[2][i], r[3][i], r[4][i]);
        let _ = a;
        // d/dθ of b θ + c θ(1−θ) + d θ²(1−θ) + e θ²(1−θ)².
        let dth = b
            + c * (1.0 - 2.0 * th)
            + d * (2.0 * th - 3.0 * th * th)
            + e * (2.0 * th - 6.0 * th * th + 4.0 * th * th * th);
        dth / self.h
    }

    /// Bounds [lo, hi] that component `i` stays within over the whole step, from its
    /// coefficients: y = r₁ + θ r₂ + θ(1−θ) r₃ + θ²(1−θ) r₄ + θ²(1−θ)² r₅ with the three
    /// weights in [0, ¼], [0, 4/27] and [0, 1/16]. Loose but safe (widened by 1e-12 of
    /// the coefficients' size for rounding): an observer can tell from them that a step
    /// cannot hold a new extreme without searching it.
    #[inline]
    pub fn bounds(&self, i: usize) -> (f64, f64) {
        let r = &self.r;
        let (c0, c1, c2, c3, c4) = (r[0][i], r[1][i], r[2][i], r[3][i], r[4][i]);
        let hi = c0 + c1.max(0.0) + 0.25 * c2.max(0.0) + (4.0 / 27.0) * c3.max(0.0) + 0.0625 * c4.max(0.0);
        let lo = c0 + c1.min(0.0) + 0.25 * c2.min(0.0) + (4.0 / 27.0) * c3.min(0.0) + 0.0625 * c4.min(0.0);
        let slack = 1e-12 * (c0.abs() + c1.abs() + c2.abs() + c3.abs() + c4.abs()) + f64::MIN_POSITIVE;
        (lo - slack, hi + slack)
    }

    /// The whole state at time `t`.
    #[inline]
    pub fn state(&self, t: f64, out: &mut [f64; N]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.value(i, t);
        }
    }

    /// Step end (s).
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }
}

/// One accepted step as the observer sees it.
pub struct Step<'a, const N: usize, A> {
    /// Start time (s).
    pub t0: f64,
    /// End time (s).
    pub t1: f64,
    /// State at the start.
    pub y0: &'a [f64; N],
    /// State at the end.
    pub y1: &'a [f64; N],
    /// Derivative at the start.
    pub f0: &'a [f64; N],
    /// Derivative at the end.
    pub f1: &'a [f64; N],
    /// Auxiliary outputs at the start.
    pub aux0: &'a A,
    /// Auxiliary outputs at the end.
    pub aux1: &'a A,
    /// Dense output over the step.
    pub dense: &'a Dense<N>,
}

/// Receives the solution step by step (for summaries and traces).
pub trait Observer<const N: usize, S: OdeSystem<N>> {
    /// The initial point.
    fn start(&mut self, sys: &S, t: f64, y: &[f64; N], f: &[f64; N], aux: &S::Aux);
    /// An accepted step.
    fn step(&mut self, sys: &S, step: &Step<'_, N, S::Aux>);
}

/// The integrators by name, without their settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Classic fixed-step RK4.
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
}

impl crate::model::quantity::Choice for Integrator {
    const ALL: &'static [Self] = &[Integrator::Rk4, Integrator::Dopri5];
    fn name(self) -> &'static str {
        match self {
            Integrator::Rk4 => "rk4",
            Integrator::Dopri5 => "dopri5",
        }
    }
    fn doc(self) -> &'static str {
        match self {
            Integrator::Rk4 => "Fixed-step classic RK4 (dt_s).",
            Integrator::Dopri5 => "Adaptive Dormand–Prince 5(4) (rtol, h_max_s).",
        }
    }
}

/// Which integration method to use, with its accuracy setting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "lowercase", deny_unknown_fields)]
pub enum Method {
    /// Classic fixed-step fourth-order Runge–Kutta with step `dt_s` (s).
    Rk4 {
        /// Step size (s).
        dt_s: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with relative tolerance `rtol` and step cap `h_max_s`.
    Dopri5 {
        /// Relative tolerance of the error control.
        rtol: f64,
        /// Largest step (s).
        h_max_s: f64,
    },
}

/// Counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<const N: usize> {
    /// Time reached (s).
    pub t: f64,
    /// State there.
    pub y: [f64; N],
    /// True if the system stopped the run before `t_end`.
    pub stopped: bool,
    /// Counters.
    pub stats: Stats,
}

/// Why an integration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// The state became NaN or infinite.
    #[error("state became non-finite at t = {t_s:.6} s (component {component})")]
    NonFinite {
        /// Time of the last good step (s).
        t_s: f64,
        /// First offending component.
        component: usize,
    },
    /// The adaptive step shrank below what the time resolution allows.
    #[error("step size underflow at t = {t_s:.6} s (h = {h_s:e} s): the system is too stiff or singular")]
    StepUnderflow {
        /// Time (s).
        t_s: f64,
        /// Step size (s).
        h_s: f64,
    },
    /// The state left the system's domain.
    #[error("at t = {t_s:.4} s: {reason}")]
    OutOfDomain {
        /// Time (s).
        t_s: f64,
        /// Why.
        reason: String,
    },
    /// More steps than the limit.
    #[error("more than {0} steps")]
    TooManySteps(u64),
    /// The method's settings are unusable.
    #[error("invalid integrator setting: {0}")]
    Setting(String),
}

/// A value on a 64-byte boundary. The right-hand side reads a state in groups of four
/// (the wheels' states, as SIMD lanes); on this boundary no group straddles two cache
/// lines, whatever else shares the stack frame.
#[repr(C, align(64))]
#[derive(Clone, Copy)]
pub(crate) struct CacheAligned<T>(pub T);

/// Upper bound on accepted steps in one run, against runaway step-size collapse.
pub const MAX_STEPS: u64 = 50_000_000;

/// A trial step from (t, y, f) of size h, as a method computes it. The new state comes
/// first, on a cache line of its own (see [`CacheAligned`]).
#[repr(C, align(64))]
pub(crate) struct Trial<const N: usize, A> {
    pub y1: [f64; N],
    pub f1: [f64; N],
    pub aux1: A,
    pub dense: Dense<N>,
    /// Error norm (≤ 1 accepts); 0 for fixed-step methods.
    pub err: f64,
}

/// A stepping method: makes trial steps and proposes the next step size.
pub(crate) trait Stepper<const N: usize> {
    /// Nominal size of the first step from `t0`, and the evaluations spent on it.
    fn first_step<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, y0: &[f64; N], f0: &[f64; N]) -> (f64, u64);
    /// A trial step; returns the right-hand-side evaluations it spent.
    fn attempt<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        f: &[f64; N],
        h: f64,
        out: &mut Trial<N, S::Aux>,
    ) -> u64;
    /// After a trial: the next step size, and whether the trial is accepted.
    fn control(&mut self, h: f64, err: f64) -> (f64, bool);
    /// Called when a step had to be cut (breakpoint or event): restart the controller.
    fn restart(&mut self);
}

/// Integrates `sys` from (`t0`, `y0`) to `t_end`, feeding every accepted step to `obs`.
pub fn integrate<const N: usize, S: OdeSystem<N>, O: Observer<N, S>>(
    sys: &mut S,
    method: Method,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    obs: &mut O,
) -> Result<Outcome<N>, IntegrateError> {
    match method {
        Method::Rk4 { dt_s } => {
            if !(dt_s.is_finite() && dt_s > 0.0) {
                return Err(IntegrateError::Setting(format!("dt_s = {dt_s} must be > 0")));
            }
            drive(sys, &mut rk4::Rk4 { dt: dt_s }, t0, y0, t_end, obs)
        }
        Method::Dopri5 { rtol, h_max_s } => {
            if !(rtol.is_finite() && rtol > 0.0 && h_max_s.is_finite() && h_max_s > 0.0) {
                return Err(IntegrateError::Setting(format!(
                    "rtol = {rtol} and h_max_s = {h_max_s} must be > 0"
                )));
            }
            let scale = sys.error_scale();
            let stepper = &mut dopri5::Dopri5::new(rtol, h_max_s, scale, sys.simd_path());
            drive(sys, stepper, t0, y0, t_end, obs)
        }
    }
}

/// Smallest meaningful step at time `t` (s): below it, t + h == t in practice.
#[inline]
fn time_resolution(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

fn first_non_finite<const N: usize>(y: &[f64; N]) -> Option<usize> {
    y.iter().position(|v| !v.is_finite())
}

/// The earliest zero crossing of the active event functions inside a trial step.
fn find_event<const N: usize>(
    events: &[EventFn],
    dense: &Dense<N>,
    ends: [(&[f64; N], &[f64; N]); 2],
    just_fired: Option<(usize, f64)>,
) -> Option<(usize, f64, bool)> {
    let (t0, t1) = (dense.t0, dense.t1());
    let [(y0, f0), (y1, f1)] = ends;
    let mut best: Option<(usize, f64, bool)> = None;
    for (k, ev) in events.iter().enumerate() {
        // A function that stays on one side by more than its rates can carry it over the
        // step cannot cross: skip the dense-output search (the common case).
        let (g0, g1) = (ev.value(y0), ev.value(y1));
        let reach = (t1 - t0) * ev.scale.abs() * f0[ev.component].abs().max(f1[ev.component].abs());
        if (g0 > 0.0) == (g1 > 0.0)
            && g0.abs().min(g1.abs()) > 2.0 * reach
            && just_fired.is_none_or(|(j, _)| j != k)
        {
            continue;
        }
        // Right after an event of this function its value is ~0 with either sign; look
        // from a hair later so the same crossing is not found twice.
        let lo = match just_fired {
            Some((j, te)) if j == k && te == t0 => t0 + (1e-9_f64).min(0.5 * (t1 - t0)),
            _ => t0,
        };
        let g = |t: f64| {
            if t == t0 {
                ev.value(y0)
            } else if t == t1 {
                ev.value(y1)
            } else {
                ev.scale * dense.value(ev.component, t) + ev.offset
            }
        };
        let hi = best.map_or(t1, |b| b.1);
        if lo >= hi {
            continue;
        }
        if let Some((t, rising)) = roots::first_crossing(&g, lo, hi) {
            if best.is_none_or(|b| t < b.1) {
                best = Some((k, t, rising));
            }
        }
    }
    best
}

/// The step to try from `t`: `h`, or shorter so that it ends on the next breakpoint of the
/// input (or `t_end`); says whether it does, and where that breakpoint is.
#[inline]
fn step_toward_breakpoint<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t: f64,
    h: f64,
    t_end: f64,
) -> (f64, bool, f64) {
    let bp = sys.next_breakpoint(t).min(t_end);
    if t + h >= bp - time_resolution(bp) {
        (bp - t, true, bp)
    } else {
        (h, false, bp)
    }
}

/// The integration loop's state: the systems it drives and the accepted point
/// (`t`, `y`, `f` = y′(t), `aux`), with the next step size and the trial step's buffers.
struct Driver<'a, const N: usize, S: OdeSystem<N>, M: Stepper<N>, O: Observer<N, S>> {
    sys: &'a mut S,
    method: &'a mut M,
    obs: &'a mut O,
    t: f64,
    y: [f64; N],
    f: [f64; N],
    aux: S::Aux,
    /// The step size to try next (s).
    h: f64,
    trial: Trial<N, S::Aux>,
    /// The event fired last and its time, so that the same crossing is not found twice.
    just_fired: Option<(usize, f64)>,
    stats: Stats,
}

/// An event inside a trial step: its index, time (s) and direction.
type Crossing = (usize, f64, bool);

fn drive<const N: usize, S: OdeSystem<N>, M: Stepper<N>, O: Observer<N, S>>(
    sys: &mut S,
    method: &mut M,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    obs: &mut O,
) -> Result<Outcome<N>, IntegrateError> {
    let mut d = Driver::start(sys, method, obs, t0, y0);
    let mut stopped = false;
    while d.t < t_end - time_resolution(d.t) {
        if d.step(t_end)? == Action::Stop {
            stopped = true;
            break;
        }
    }
    Ok(Outcome { t: d.t, y: d.y, stopped, stats: d.stats })
}

impl<'a, const N: usize, S: OdeSystem<N>, M: Stepper<N>, O: Observer<N, S>> Driver<'a, N, S, M, O> {
    /// Evaluates y′(t0), tells the observer, and has the method choose the first step.
    fn start(sys: &'a mut S, method: &'a mut M, obs: &'a mut O, t0: f64, y0: [f64; N]) -> Self {
        let mut stats = Stats::default();
        let mut f = [0.0; N];
        let aux = sys.rhs(t0, &y0, &mut f);
        stats.rhs_evals += 1;
        obs.start(sys, t0, &y0, &f, &aux);
        let (h, evals) = method.first_step(sys, t0, &y0, &f);
        stats.rhs_evals += evals;
        let trial =
            Trial { y1: y0, f1: f, aux1: aux, dense: Dense::hermite(t0, 1.0, &y0, &f, &y0, &f), err: 0.0 };
        Driver { sys, method, obs, t: t0, y: y0, f, aux, h, trial, just_fired: None, stats }
    }

    /// One step toward `t_end`: a trial step, rejected (smaller `h`) or accepted; an
    /// accepted step ends on the first event inside it, or on the input's next breakpoint.
    fn step(&mut self, t_end: f64) -> Result<Action, IntegrateError> {
        if self.stats.steps >= MAX_STEPS {
            return Err(IntegrateError::TooManySteps(MAX_STEPS));
        }
        let (mut h_try, mut to_bp, bp) = step_toward_breakpoint(self.sys, self.t, self.h, t_end);
        self.stats.rhs_evals +=
            self.method.attempt(self.sys, self.t, &self.y, &self.f, h_try, &mut self.trial);
        let (h_next, accepted) = self.method.control(h_try, self.trial.err);
        if !accepted {
            return self.reject(h_next);
        }
        if let Some(c) = first_non_finite(&self.trial.y1) {
            return Err(IntegrateError::NonFinite { t_s: self.t, component: c });
        }
        // An event inside the step: re-take the step so that it ends on the event.
        let mut event = self.event_in_trial();
        if let Some((k, te, rising)) = event {
            if te - self.t <= time_resolution(self.t) {
                // At the current point already (the state sits on the zero): fire here.
                return Ok(self.fire_now(k, rising));
            }
            event = self.retake_to_event(&mut h_try, &mut to_bp, (k, te, rising));
        }
        let t1 = if to_bp { bp } else { self.t + h_try };
        self.accept(t1, h_next)?;
        Ok(self.after_accept(event, to_bp))
    }

    /// A rejected trial: retry with `h_next`, unless that is below the time resolution.
    fn reject(&mut self, h_next: f64) -> Result<Action, IntegrateError> {
        self.stats.rejected += 1;
        if h_next < time_resolution(self.t) {
            return Err(IntegrateError::StepUnderflow { t_s: self.t, h_s: h_next });
        }
        self.h = h_next;
        Ok(Action::Continue)
    }

    /// The earliest event crossing inside the trial step.
    fn event_in_trial(&self) -> Option<Crossing> {
        let ends = [(&self.y, &self.f), (&self.trial.y1, &self.trial.f1)];
        find_event(self.sys.events(), &self.trial.dense, ends, self.just_fired)
    }

    /// Fires event `k` at the current point, where the state already sits on its zero.
    fn fire_now(&mut self, k: usize, rising: bool) -> Action {
        let action = self.fire((k, rising, self.t));
        self.just_fired = Some((k, self.t));
        action
    }

    /// Shows the trial step to the observer and moves to its end `t1`, with `h_next` the
    /// step to try next; an error if the new state is outside the system's domain.
    fn accept(&mut self, t1: f64, h_next: f64) -> Result<(), IntegrateError> {
        let trial = &self.trial;
        let step = Step {
            t0: self.t,
            t1,
            y0: &self.y,
            y1: &trial.y1,
            f0: &self.f,
            f1: &trial.f1,
            aux0: &self.aux,
            aux1: &trial.aux1,
            dense: &trial.dense,
        };
        self.obs.step(self.sys, &step);
        self.stats.steps += 1;
        if let Some(reason) = self.sys.out_of_domain(t1, &trial.y1) {
            return Err(IntegrateError::OutOfDomain { t_s: t1, reason });
        }
        self.t = t1;
        self.y = trial.y1;
        self.f = trial.f1;
        self.aux = trial.aux1;
        self.h = h_next;
        self.just_fired = None;
        Ok(())
    }

    /// After a step that ended on an event or a breakpoint: the system's action there.
    fn after_accept(&mut self, event: Option<Crossing>, to_bp: bool) -> Action {
        let mut action = Action::Continue;
        if let Some((k, te, rising)) = event {
            action = self.fire((k, rising, te));
            self.just_fired = Some((k, self.t));
        }
        if to_bp && action == Action::Continue {
            // δ is continuous at a kink, so f from the left is still right here.
            action = self.sys.on_breakpoint(self.t, &self.y);
            self.method.restart();
        }
        action
    }

    /// Fires `event` = (which, rising, its time) at the current point: the system's
    /// action, with the stepper restarted and `f`, `aux` evaluated again (the event may
    /// have changed the input, e.g. a steering reversal).
    #[inline]
    fn fire(&mut self, (k, rising, te): (usize, bool, f64)) -> Action {
        let action = self.sys.on_event(k, rising, te, &self.y);
        self.method.restart();
        self.aux = self.sys.rhs(self.t, &self.y, &mut self.f);
        self.stats.rhs_evals += 1;
        action
    }

    /// Re-takes the step so that it ends on the event's time `te` where that lies inside
    /// it (`h_try` then becomes `te − t`, no longer ending on a breakpoint). The event
    /// stays only once the discrete solution has crossed: the dense output and the
    /// re-taken step differ by the local error, and the next (tiny) step then finds the
    /// crossing again, closer.
    #[inline]
    fn retake_to_event(
        &mut self,
        h_try: &mut f64,
        to_bp: &mut bool,
        (k, te, rising): Crossing,
    ) -> Option<Crossing> {
        let t = self.t;
        if te < t + *h_try - time_resolution(t) {
            let h_event = te - t;
            self.stats.rhs_evals +=
                self.method.attempt(self.sys, t, &self.y, &self.f, h_event, &mut self.trial);
            *h_try = h_event;
            *to_bp = false;
        }
        let ev = self.sys.events()[k];
        ((ev.value(&self.trial.y1) > 0.0) == rising).then_some((k, te, rising))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// ẍ = −ω² x: y = [x, v].
    struct Oscillator {
        omega: f64,
        events: Vec<EventFn>,
        fired: Vec<(f64, bool)>,
        stop_after: usize,
    }

    impl OdeSystem<2> for Oscillator {
        type Aux = ();
        fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -self.omega * self.omega * y[0];
        }
        fn events(&self) -> &[EventFn] {
            &self.events
        }
        fn on_event(&mut self, _w: usize, rising: bool, t: f64, _y: &[f64; 2]) -> Action {
            self.fired.push((t, rising));
            if self.fired.len() >= self.stop_after {
                Action::Stop
            } else {
                Action::Continue
            }
        }
    }

    struct Null;
    impl<const N: usize, S: OdeSystem<N>> Observer<N, S> for Null {
        fn start(&mut self, _: &S, _: f64, _: &[f64; N], _: &[f64; N], _: &S::Aux) {}
        fn step(&mut self, _: &S, _: &Step<'_, N, S::Aux>) {}
    }

    fn osc() -> Oscillator {
        Oscillator { omega: 2.0, events: vec![], fired: vec![], stop_after: usize::MAX }
    }

    /// Nine damped oscillators (20–68 rad/s, stiff enough to hold the steps at the
    /// stability limit, where steps are rejected) and an integral: 19
    /// states, as the vehicle has, so that the stage sums fill whole vectors and a
    /// remainder, with its arithmetic on path `.0`.
    struct Nineteen(Path);

    impl OdeSystem<19> for Nineteen {
        type Aux = ();
        fn rhs(&self, t: f64, y: &[f64; 19], dy: &mut [f64; 19]) {
            for i in 0..9 {
                let omega = 20.0 + 6.0 * i as f64;
                dy[i] = y[i + 9];
                dy[i + 9] = -omega * omega * y[i] - 40.0 * y[i + 9] + (t * omega).sin() * y[(i + 1) % 9];
            }
            dy[18] = y[0] * y[1];
        }
        fn simd_path(&self) -> Path {
            self.0
        }
    }

    /// The integrator's arithmetic gives the same bits on the AVX2 path as on SSE2.
    #[test]
    #[cfg_attr(not(cpu_avx2), ignore = "SKIPPED: this CPU has no AVX2 path to compare with SSE2")]
    fn every_path_integrates_to_the_same_bits() {
        let run = |path| {
            let y0 = std::array::from_fn(|i| 0.1 * (i as f64 + 1.0).sqrt());
            let method = Method::Dopri5 { rtol: 1e-7, h_max_s: 0.05 };
            integrate(&mut Nineteen(path), method, 0.0, y0, 5.0, &mut Null).unwrap()
        };
        let base = run(Path::Sse2);
        assert!(base.stats.rejected > 0, "{:?}: the step control is exercised", base.stats);
        assert!(Path::all_supported().contains(&Path::Avx2), "built for a CPU with AVX2, run on one without");
        for path in Path::all_supported() {
            let out = run(path);
            assert_eq!(out.stats, base.stats, "{}", path.name());
            assert_eq!(out.y.map(f64::to_bits), base.y.map(f64::to_bits), "{}", path.name());
        }
    }

    #[test]
    fn a_step_that_would_pass_the_end_ends_on_it() {
        assert_eq!(step_toward_breakpoint(&osc(), 0.0, 0.5, 0.3), (0.3, true, 0.3));
        assert_eq!(step_toward_breakpoint(&osc(), 0.0, 0.1, 3.0), (0.1, false, 3.0));
    }

    fn error_at(method: Method) -> f64 {
        let mut sys = osc();
        let out = integrate(&mut sys, method, 0.0, [1.0, 0.0], 3.0, &mut Null).unwrap();
        (out.y[0] - (2.0_f64 * 3.0).cos()).abs()
    }

    #[test]
    fn rk4_is_fourth_order() {
        let e1 = error_at(Method::Rk4 { dt_s: 0.02 });
        let e2 = error_at(Method::Rk4 { dt_s: 0.01 });
        let ratio = e1 / e2;
        assert!((14.0..18.0).contains(&ratio), "error ratio {ratio}");
    }

    /// The global error after about one period is the tolerance asked for: measured
    /// 0.86–1.41 × rtol from 1e-5 to 1e-10.
    #[test]
    fn dopri5_meets_its_tolerance() {
        for rtol in [1e-5, 1e-6, 1e-8, 1e-10] {
            let e = error_at(Method::Dopri5 { rtol, h_max_s: 1.0 });
            assert!(e < 2.0 * rtol, "rtol {rtol}: error {e}");
        }
    }

    proptest::proptest! {
        /// The bounds of a step's dense output hold every value inside the step.
        #[test]
        fn dense_bounds_hold_the_whole_step(
            r in proptest::array::uniform5(-1e3f64..1e3),
            scale in -6i32..6,
        ) {
            let k = 10f64.powi(scale);
            let mut d = Dense::<1> { t0: 2.0, h: 0.05, r: [[0.0]; 5] };
            for (row, v) in d.r.iter_mut().zip(r) {
                row[0] = v * k;
            }
            let (lo, hi) = d.bounds(0);
            for j in 0..=200 {
                let v = d.value(0, 2.0 + 0.05 * j as f64 / 200.0);
                proptest::prop_assert!(lo <= v && v <= hi, "{} not in [{}, {}]", v, lo, hi);
            }
        }
    }

    #[test]
    fn events_are_located_on_the_dense_output() {
        for method in [Method::Rk4 { dt_s: 0.01 }, Method::Dopri5 { rtol: 1e-8, h_max_s: 0.5 }] {
            let mut sys = osc();
            sys.events = vec![EventFn { component: 0, scale: 1.0, offset: 0.0 }];
            sys.stop_after = 3;
            let out = integrate(&mut sys, method, 0.0, [1.0, 0.0], 10.0, &mut Null).unwrap();
            assert!(out.stopped);
            // x = cos 2t crosses zero at t = π/4 + kπ/2, falling first.
            let expect = [
                std::f64::consts::FRAC_PI_4,
                3.0 * std::f64::consts::FRAC_PI_4,
                5.0 * std::f64::consts::FRAC_PI_4,
            ];
            for (i, (t, rising)) in sys.fired.iter().enumerate() {
                assert_relative_eq!(*t, expect[i], epsilon = 1e-6);
                assert_eq!(*rising, i % 2 == 1);
            }
            assert_relative_eq!(out.t, expect[2], epsilon = 1e-6);
            // Located on the discrete solution to the time resolution (1e-12 s per second
            // of t, at least 1e-12 s): x(t_e) / ẋ(t_e) is the distance to the zero.
            let off_s = (out.y[0] / out.y[1]).abs();
            assert!(off_s <= time_resolution(out.t), "{method:?}: {off_s:e} s from the zero");
        }
        // At a tight tolerance the located times are the exact ones, to the global error.
        let mut sys = osc();
        sys.events = vec![EventFn { component: 0, scale: 1.0, offset: 0.0 }];
        sys.stop_after = 1;
        let out = integrate(
            &mut sys,
            Method::Dopri5 { rtol: 1e-12, h_max_s: 0.5 },
            0.0,
            [1.0, 0.0],
            10.0,
            &mut Null,
        )
        .unwrap();
        assert!((sys.fired[0].0 - std::f64::consts::FRAC_PI_4).abs() < 1e-12, "{:e}", sys.fired[0].0);
        assert!((out.y[0] / out.y[1]).abs() <= time_resolution(out.t));
    }

    /// ẏ = 1 until `nan_after_s`, NaN after it: a model whose state stops being a number.
    struct TurnsNan {
        nan_after_s: f64,
    }

    impl OdeSystem<1> for TurnsNan {
        type Aux = ();
        fn rhs(&self, t: f64, _y: &[f64; 1], dy: &mut [f64; 1]) {
            dy[0] = if t > self.nan_after_s { f64::NAN } else { 1.0 };
        }
    }

    fn run_nan(method: Method, t_end: f64) -> Result<Outcome<1>, IntegrateError> {
        struct Null1;
        impl Observer<1, TurnsNan> for Null1 {
            fn start(&mut self, _: &TurnsNan, _: f64, _: &[f64; 1], _: &[f64; 1], _: &()) {}
            fn step(&mut self, _: &TurnsNan, _: &Step<'_, 1, ()>) {}
        }
        integrate(&mut TurnsNan { nan_after_s: 0.5 }, method, 0.0, [0.0], t_end, &mut Null1)
    }

    #[test]
    fn a_state_that_is_not_a_number_fails_with_the_time_and_component() {
        let e = run_nan(Method::Rk4 { dt_s: 0.01 }, 1.0).unwrap_err();
        let IntegrateError::NonFinite { t_s, component } = e else { panic!("{e:?}") };
        assert_eq!(component, 0);
        assert!((0.49..0.51).contains(&t_s), "{t_s}");
        assert!(e.to_string().contains("non-finite"), "{e}");
    }

    #[test]
    fn an_adaptive_step_that_cannot_pass_underflows_instead_of_spinning() {
        // Dormand–Prince rejects every step into the NaN region and shrinks toward it.
        let e = run_nan(Method::Dopri5 { rtol: 1e-6, h_max_s: 0.1 }, 1.0).unwrap_err();
        let IntegrateError::StepUnderflow { t_s, h_s } = e else { panic!("{e:?}") };
        assert!((t_s - 0.5).abs() < 1e-9 && h_s < time_resolution(t_s), "{t_s} {h_s}");
        assert!(e.to_string().contains("step size underflow"), "{e}");
    }

    #[test]
    fn a_run_that_needs_too_many_steps_stops_at_the_cap() {
        let e = run_nan(Method::Rk4 { dt_s: 1e-9 }, 0.4).unwrap_err();
        assert_eq!(e, IntegrateError::TooManySteps(MAX_STEPS));
        assert!(e.to_string().contains("steps"), "{e}");
    }

    #[test]
    fn dense_output_matches_solution_inside_steps() {
        struct Check(f64);
        impl Observer<2, Oscillator> for Check {
            fn start(&mut self, _: &Oscillator, _: f64, _: &[f64; 2], _: &[f64; 2], _: &()) {}
            fn step(&mut self, _: &Oscillator, s: &Step<'_, 2, ()>) {
                let tm = 0.5 * (s.t0 + s.t1);
                self.0 = self.0.max((s.dense.value(0, tm) - (2.0 * tm).cos()).abs());
                self.0 = self.0.max((s.dense.rate(0, tm) + 2.0 * (2.0 * tm).sin()).abs());
            }
        }
        for method in [Method::Rk4 { dt_s: 0.01 }, Method::Dopri5 { rtol: 1e-9, h_max_s: 0.2 }] {
            let mut c = Check(0.0);
            integrate(&mut osc(), method, 0.0, [1.0, 0.0], 5.0, &mut c).unwrap();
            assert!(c.0 < 1e-6, "{method:?}: {}", c.0);
        }
    }

    #[test]
    fn bad_settings_are_refused() {
        assert!(integrate(&mut osc(), Method::Rk4 { dt_s: 0.0 }, 0.0, [1.0, 0.0], 1.0, &mut Null).is_err());
        assert!(integrate(
            &mut osc(),
            Method::Dopri5 { rtol: -1.0, h_max_s: 1.0 },
            0.0,
            [1.0, 0.0],
            1.0,
            &mut Null
        )
        .is_err());
    }
}
