//! One simulation run: vehicle + steering input + settings → summary (and trace).
//!
//! The vehicle is wrapped as an [`OdeSystem`] whose event functions are the four tyre
//! loads: a load reaching zero is a wheel lift, and the second lift on one side is a
//! rollover (|RI| = 1), where the run stops unless told to continue. Peaks are refined
//! between steps on the dense output (see [`summary`]).

pub mod lane;
pub mod settings;
pub mod summary;
pub mod trace;

use crate::integrate::{self, Action, EventFn, IntegrateError, Method, OdeSystem};
use crate::model::driver::{Driver, DELAY, DELTA, N_CLOSED};
pub use crate::model::lanes::Path;
use crate::model::manoeuvre::{Manoeuvre, Progress, RollRateTrigger};
use crate::model::params::{ParamError, VehicleParams};
use crate::model::speed::{Pedals, SpeedMode, SpeedProgram, STOP_SPEED_M_S};
pub use crate::model::vehicle::Kernel;
use crate::model::vehicle::{
    ix, Aux, Drive, Kinematics, State, Vehicle, DEFAULT_AIR_DENSITY_KG_M3, N_STATES,
};
pub use lane::LaneSummary;
use serde::{Deserialize, Serialize};
pub use summary::RunSummary;
pub use trace::Trace;

/// Default RK4 step (s), chosen by the convergence study in `tests/convergence.rs`: peak
/// roll and peak |RI| within 1e-6 relative of the dt/16 solution on all paper cases.
pub const DEFAULT_DT_S: f64 = 0.005;

/// Default relative tolerance of Dormand–Prince, the default integrator: its steps are
/// limited by the wheel-hop mode's stability (about 40 ms) more than by error, so at
/// 1e-6 it is within about 1e-7 of a 0.1 ms RK4 solution on the paper's cases with
/// about 2 200 evaluations per 12 s run, against 9 600 for RK4 at 5 ms.
pub const DEFAULT_RTOL: f64 = 1e-6;

/// Default largest Dormand–Prince step (s).
pub const DEFAULT_H_MAX_S: f64 = 0.1;

/// The default integration method.
pub const DEFAULT_METHOD: Method = Method::Dopri5 { rtol: DEFAULT_RTOL, h_max_s: DEFAULT_H_MAX_S };

/// Default trace output rate (Hz).
pub const DEFAULT_TRACE_RATE_HZ: f64 = 100.0;

/// Settings of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SimConfig {
    /// Simulated duration (s).
    pub t_end_s: f64,
    /// Integration method and accuracy.
    pub method: Method,
    /// Lateral kinematics (`body` or the paper-literal form).
    pub kinematics: Kinematics,
    /// Stop at rollover (both wheels of one side unloaded), where the model ends.
    pub stop_at_rollover: bool,
    /// Record a trace at this rate (Hz), or none.
    pub trace_rate_hz: Option<f64>,
    /// How the tyres are evaluated: the vectorised kernel (default) or the scalar
    /// reference. The two agree to about 1e-13 relative in each evaluation.
    #[serde(default)]
    pub kernel: Kernel,
    /// How forward speed evolves: `constant` (the default), or a program under which it
    /// is a state of the run.
    #[serde(default, skip_serializing_if = "is_constant")]
    pub speed: SpeedProgram,
    /// Air density ρ for the aerodynamic drag (kg/m³), where speed is a state.
    #[serde(default = "default_air_density", skip_serializing_if = "is_default_air_density")]
    pub air_density_kg_m3: f64,
}

fn is_constant(p: &SpeedProgram) -> bool {
    !p.is_state()
}

fn default_air_density() -> f64 {
    DEFAULT_AIR_DENSITY_KG_M3
}

fn is_default_air_density(rho: &f64) -> bool {
    *rho == DEFAULT_AIR_DENSITY_KG_M3
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            t_end_s: settings::DEFAULT_T_END_S,
            method: DEFAULT_METHOD,
            kinematics: Kinematics::Body,
            stop_at_rollover: true,
            trace_rate_hz: None,
            kernel: Kernel::default(),
            speed: SpeedProgram::CONSTANT,
            air_density_kg_m3: DEFAULT_AIR_DENSITY_KG_M3,
        }
    }
}

/// Why a run could not be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A vehicle parameter is out of range.
    #[error("invalid vehicle: {}", .0.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))]
    Params(Vec<ParamError>),
    /// A run setting is out of range.
    #[error("invalid setting `{field}` = {value}: allowed is {allowed}")]
    Setting {
        /// Setting name.
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Allowed range in words, with the unit.
        allowed: String,
    },
    /// The RK4 step is beyond the stability limit of the vehicle's fastest mode.
    #[error(
        "dt_s = {dt_s} s is above the RK4 stability limit of this vehicle (about {limit_s:.4} s, set by its {mode}): \
         use a smaller dt_s or the dopri5 integrator"
    )]
    Unstable {
        /// The step asked for (s).
        dt_s: f64,
        /// The largest stable step (s).
        limit_s: f64,
        /// Which mode sets it.
        mode: String,
    },
    /// A speed program on a vehicle with a tyre property file that lacks the
    /// coefficients of combined slip, without which its longitudinal limit is unknown.
    #[error(
        "speed = {mode} needs the tyre's combined slip, and the property file {file} lacks {}",
        missing.join(", ")
    )]
    SpeedWithoutCombinedSlip {
        /// The speed mode asked for.
        mode: &'static str,
        /// The file as written.
        file: String,
        /// The keys it lacks.
        missing: Vec<String>,
    },
    /// The integration failed (blow-up, non-finite state).
    #[error(transparent)]
    Integrate(#[from] IntegrateError),
}

/// Operating point of a run: what is not a vehicle parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct RunInput {
    /// Vehicle parameters.
    pub vehicle: VehicleParams,
    /// Steering input.
    pub manoeuvre: Manoeuvre,
    /// Constant forward speed (km/h).
    pub speed_kmh: f64,
    /// Settings.
    pub config: SimConfig,
}

/// A run's results.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput {
    /// Peaks, events and counters.
    pub summary: RunSummary,
    /// The trace, when one was asked for.
    pub trace: Option<Trace>,
    /// The state where the run ended.
    pub final_state: State,
}

/// The vehicle part of a state of `N` ≥ [`N_STATES`] components.
#[inline]
pub fn body<const N: usize>(y: &[f64; N]) -> &State {
    y.first_chunk::<N_STATES>().expect("a run's state holds the vehicle's")
}

/// The vehicle as an ODE system with wheel-lift events (and, for a fishhook with roll-rate
/// feedback, the reversal trigger). With `N` = [`N_CLOSED`] a driver steers: δ and the
/// driver's delay state follow the vehicle's nineteen.
pub struct RunSystem<'a, const N: usize = N_STATES> {
    /// Per-run constants.
    pub vehicle: &'a Vehicle,
    /// Steering input.
    pub manoeuvre: &'a Manoeuvre,
    /// What the manoeuvre has done (a fishhook's reversal).
    pub progress: Progress,
    trigger: Option<RollRateTrigger>,
    /// Four wheel-lift functions, the stop (where speed is a state), then the roll-rate
    /// trigger while it is armed.
    events: [EventFn; 6],
    active_events: usize,
    /// Where the trigger is in `events` (4, or 5 after the stop).
    trigger_at: usize,
    lifted: [bool; 4],
    /// Which wheels lifted at some point (their smallest load is then exactly 0).
    pub ever_lifted: [bool; 4],
    stop_at_rollover: bool,
    /// Time of the first wheel lift (s).
    pub first_lift_s: Option<f64>,
    /// Time of rollover (s).
    pub rollover_s: Option<f64>,
    /// The driver, for a closed-loop run.
    pub driver: Option<&'a Driver>,
    /// Forward speed as a state, where the speed program is not `constant`.
    pub speed: Option<SpeedState>,
    /// When the car came to rest (its speed fell to [`STOP_SPEED_M_S`]) (s).
    pub stopped_s: Option<f64>,
}

/// Where the stop is among a run's events, where speed is a state (after the four lifts).
const STOP_EVENT: usize = 4;
/// Where the end of the course is among a closed-loop run's events, after the stop.
const COURSE_END_EVENT: usize = STOP_EVENT + 1;

/// Forward speed as the last two states of a run: v_x, then the integral of the speed
/// error for `hold`'s controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedState {
    /// The program.
    pub program: SpeedProgram,
    /// The entry speed (m/s).
    pub vx0_m_per_s: f64,
    /// Index of v_x in the run's state; the error integral follows it.
    pub at: usize,
}

impl SpeedState {
    /// v_x (m/s) of state `y`.
    #[inline]
    pub fn vx<const N: usize>(&self, y: &[f64; N]) -> f64 {
        y[self.at]
    }
}

impl<'a, const N: usize> RunSystem<'a, N> {
    /// Wraps `vehicle` steered by `driver` (`manoeuvre` is the closed-loop input): `N` is
    /// [`N_CLOSED`], or two more with [`RunSystem::with_speed`].
    pub fn closed_loop(
        vehicle: &'a Vehicle,
        manoeuvre: &'a Manoeuvre,
        driver: &'a Driver,
        stop_at_rollover: bool,
    ) -> Self {
        Self { driver: Some(driver), ..Self::new(vehicle, manoeuvre, stop_at_rollover) }
    }

    /// Wraps `vehicle` driven by `manoeuvre`.
    pub fn new(vehicle: &'a Vehicle, manoeuvre: &'a Manoeuvre, stop_at_rollover: bool) -> Self {
        // g_k = K_T z_u,k − F_z0,k, exactly the negated unclipped tyre load (IEEE
        // subtraction is antisymmetric), so g > 0 exactly when the clipped load is 0.
        let mut events = [EventFn { component: 0, scale: 0.0, offset: 0.0 }; 6];
        for (k, e) in events.iter_mut().take(4).enumerate() {
            *e = EventFn {
                component: ix::ZU[k],
                scale: vehicle.tyre_stiffness_n_per_m(),
                offset: -vehicle.static_loads_n()[k],
            };
        }
        // The fishhook reverses when sign(A)·φ̇ falls to the trigger: g = sign·φ̇ − trigger.
        let trigger = manoeuvre.roll_rate_trigger();
        if let Some(tr) = trigger {
            events[4] = EventFn { component: ix::PHI_DOT, scale: tr.sign, offset: -tr.trigger_rad_s };
        }
        Self {
            vehicle,
            manoeuvre,
            progress: Progress::START,
            trigger,
            events,
            active_events: 4,
            trigger_at: 4,
            lifted: [false; 4],
            ever_lifted: [false; 4],
            stop_at_rollover,
            first_lift_s: None,
            rollover_s: None,
            driver: None,
            speed: None,
            stopped_s: None,
        }
    }

    /// The same run with forward speed a state under `program` from the vehicle's speed:
    /// v_x is state `N − 2` and the speed error's integral `N − 1`, after the vehicle's
    /// and the driver's. A run whose speed falls to [`STOP_SPEED_M_S`] ends there.
    ///
    /// # Panics
    /// If `N` leaves no room for the two states.
    pub fn with_speed(mut self, program: SpeedProgram) -> Self {
        let taken = if self.driver.is_some() { N_CLOSED } else { N_STATES };
        assert_eq!(N, taken + 2, "a run with speed as a state has two more states");
        let at = N - 2;
        self.speed = Some(SpeedState { program, vx0_m_per_s: self.vehicle.vx_m_per_s(), at });
        // g = STOP − v_x rises through 0 as the car slows to a stop.
        // The roll-rate trigger, if any, moves behind the stop.
        self.events[STOP_EVENT + 1] = self.events[STOP_EVENT];
        self.events[STOP_EVENT] = EventFn { component: at, scale: -1.0, offset: STOP_SPEED_M_S };
        (self.active_events, self.trigger_at) = (STOP_EVENT + 1, STOP_EVENT + 1);
        self
    }

    /// The same closed-loop run ending when its CG passes `x_m` (the end of the course,
    /// where a run whose speed is a state has cleared it however much it slowed).
    ///
    /// # Panics
    /// Unless speed is a state of the run and the manoeuvre has no roll-rate trigger.
    pub fn ending_at_x(mut self, x_m: f64) -> Self {
        assert!(self.speed.is_some() && self.trigger.is_none(), "a closed-loop run with speed as a state");
        self.events[COURSE_END_EVENT] = EventFn { component: ix::X, scale: 1.0, offset: -x_m };
        (self.active_events, self.trigger_at) = (COURSE_END_EVENT + 1, COURSE_END_EVENT + 1);
        self
    }

    /// The events that are always watched: the lifts, and the stop.
    fn base_events(&self) -> usize {
        self.trigger_at
    }

    /// The road-wheel angle δ (rad) at time `t` in state `y`: the driver's state in a
    /// closed-loop run, else the input's.
    #[inline]
    pub fn steer_rad(&self, t: f64, y: &[f64; N]) -> f64 {
        match self.driver {
            Some(_) => y[DELTA],
            None => self.manoeuvre.angle(t, &self.progress),
        }
    }
}

impl<const N: usize> OdeSystem<N> for RunSystem<'_, N> {
    type Aux = Aux;

    #[inline]
    fn rhs(&self, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Aux {
        if let Some(speed) = &self.speed {
            return self.rhs_driven(speed, t, y, dy);
        }
        let delta = self.steer_rad(t, y);
        let (dbody, driver_rates) =
            dy.split_first_chunk_mut::<N_STATES>().expect("a run's state holds the vehicle's");
        let aux = self.vehicle.derivatives(body(y), delta, dbody);
        if let Some(d) = self.driver {
            let (d_delta, dq) = d.rates(body(y), dbody, y[DELTA], y[DELAY]);
            driver_rates[0] = d_delta;
            driver_rates[1] = dq;
        }
        aux
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        let steer = self.manoeuvre.next_breakpoint_at(t, &self.progress);
        let next = self.speed.map_or(steer, |s| steer.min(s.program.next_breakpoint(t)));
        match self.trigger {
            // The instant the trigger arms is a breakpoint, so a step lands on it.
            Some(tr) if self.progress.reversal_s.is_none() && tr.arm_s > t => next.min(tr.arm_s),
            _ => next,
        }
    }

    fn on_breakpoint(&mut self, t: f64, y: &[f64; N]) -> Action {
        if let Some(tr) = self.trigger {
            if self.progress.reversal_s.is_none()
                && (t - tr.arm_s).abs() <= 1e-9 * t.max(1.0)
                && self.active_events == self.base_events()
            {
                if tr.sign * y[ix::PHI_DOT] <= tr.trigger_rad_s {
                    self.progress.reversal_s = Some(t); // already below the trigger: reverse now
                } else {
                    self.active_events = self.trigger_at + 1; // arm
                }
            }
        }
        Action::Continue
    }

    fn events(&self) -> &[EventFn] {
        &self.events[..self.active_events]
    }

    fn on_event(&mut self, which: usize, rising: bool, t: f64, _y: &[f64; N]) -> Action {
        if which == self.trigger_at {
            if !rising {
                self.progress.reversal_s = Some(t);
                self.active_events = self.base_events();
            }
            return Action::Continue;
        }
        if which == STOP_EVENT || which == COURSE_END_EVENT {
            // The stop, or the end of the course (the trigger, where there is no stop, was
            // handled above).
            if rising && which == STOP_EVENT {
                self.stopped_s = Some(t);
            }
            return if rising { Action::Stop } else { Action::Continue };
        }
        self.lifted[which] = rising;
        if !rising {
            return Action::Continue;
        }
        self.first_lift_s.get_or_insert(t);
        self.ever_lifted[which] = true;
        // The other wheel on the same side: FL ↔ RL, FR ↔ RR.
        let partner = which ^ 2;
        if self.lifted[partner] && self.rollover_s.is_none() {
            self.rollover_s = Some(t);
            if self.stop_at_rollover {
                return Action::Stop;
            }
        }
        Action::Continue
    }

    fn out_of_domain(&self, _t: f64, y: &[f64; N]) -> Option<String> {
        (y[ix::PHI].abs() > std::f64::consts::FRAC_PI_2).then(|| {
            "the body rolled past 90 deg: the vehicle is on its side and the model no longer applies"
                .to_string()
        })
    }

    /// Ten times the accuracy while a wheel is in the air: that phase decides whether
    /// and when the car rolls over, and it lasts tens of milliseconds.
    fn tolerance_factor(&self) -> f64 {
        if self.lifted.iter().any(|l| *l) {
            0.1
        } else {
            1.0
        }
    }

    /// The vehicle's: the integrator's arithmetic on the instructions of its right-hand side.
    fn simd_path(&self) -> Path {
        self.vehicle.kernel().runs_on(self.vehicle.path())
    }

    /// Typical magnitudes in the error norm. The wheels are weighted ten times looser than
    /// the body: their 12 Hz hop carries little of the roll and RI peaks, yet at equal
    /// weight it took most of the error budget. Measured on the 720 runs of the built-in
    /// benchmark against RK4 at 0.1 ms: worst peak error 2.3e-6 relative (4.5e-7 at equal
    /// weights) for 15 % fewer evaluations.
    fn error_scale(&self) -> [f64; N] {
        let mut s = [0.0; N];
        s[ix::ZS] = 0.01; // m
        for i in ix::ZU {
            s[i] = 0.1; // m
        }
        s[ix::PHI] = 0.02; // rad
        s[ix::THETA] = 0.005; // rad
        s[ix::ZS_DOT] = 0.05; // m/s
        for i in ix::ZU_DOT {
            s[i] = 0.5; // m/s
        }
        s[ix::PHI_DOT] = 0.1; // rad/s
        s[ix::THETA_DOT] = 0.03; // rad/s
        s[ix::VY] = 0.5; // m/s
        s[ix::R] = 0.2; // rad/s
        if self.driver.is_some() {
            // A closed loop feeds ψ, X and Y back through the driver.
            s[ix::PSI] = 0.01; // rad
            s[ix::X] = 1.0; // m
            s[ix::Y] = 0.05; // m
            s[DELTA] = 0.005; // rad
            s[DELAY] = 0.005; // rad
        }
        if let Some(speed) = &self.speed {
            s[speed.at] = 0.5; // m/s
            if speed.program.mode == SpeedMode::Hold {
                s[speed.at + 1] = 0.5; // m
            }
        }
        s // open loop: ψ, X, Y left out (pure integrals that feed nothing back)
    }
}

impl<const N: usize> RunSystem<'_, N> {
    /// The right-hand side where forward speed is a state: the pedals' demand at `t`,
    /// the vehicle at the state's v_x, then v̇_x = a_x + r v_y (0 while the speed is
    /// held) and the integral of the speed error.
    #[inline]
    fn rhs_driven(&self, speed: &SpeedState, t: f64, y: &[f64; N], dy: &mut [f64; N]) -> Aux {
        let delta = self.steer_rad(t, y);
        let vx = speed.vx(y);
        let error = speed.vx0_m_per_s - vx;
        let (m, g) = (self.vehicle.mass_kg(), self.vehicle.params().gravity_m_per_s2);
        let demand_n = match speed.program.pedals(t, m, g, error, y[speed.at + 1]) {
            Pedals::Held => None,
            Pedals::Demand(f) => Some(f),
        };
        let drive = Drive { vx_m_per_s: vx, demand_n };
        let (dbody, rest) =
            dy.split_first_chunk_mut::<N_STATES>().expect("a run's state holds the vehicle's");
        let aux = self.vehicle.derivatives_driven(body(y), delta, Some(drive), dbody);
        let vx_dot = match demand_n {
            Some(_) => aux.ax_m_per_s2 + y[ix::R] * y[ix::VY],
            None => 0.0,
        };
        if let Some(d) = self.driver {
            let moving = (vx, demand_n.map(|_| vx_dot));
            let (d_delta, dq) = d.rates_at(body(y), dbody, moving, y[DELTA], y[DELAY]);
            rest[0] = d_delta;
            rest[1] = dq;
        }
        let at = speed.at - N_STATES;
        rest[at] = vx_dot;
        rest[at + 1] = if speed.program.mode == SpeedMode::Hold { error } else { 0.0 };
        aux
    }
}

/// Checks the settings of a run (the first problem; [`settings::problems`] lists all).
pub fn validate_config(cfg: &SimConfig) -> Result<(), SimError> {
    settings::problems(cfg).into_iter().next().map_or(Ok(()), Err)
}

/// Checks a speed (km/h).
pub fn validate_speed(speed_kmh: f64) -> Result<(), SimError> {
    settings::check(&settings::SPEED_KMH, speed_kmh)
}

/// RK4's stability region reaches |λ·h| ≈ 2.6–2.8 around the imaginary axis; this keeps
/// a margin.
const RK4_STABILITY: f64 = 2.5;

/// Refuses an RK4 step beyond the stability limit of the vehicle's fastest mode, where
/// the wheels would oscillate numerically and report lifts that do not happen.
pub fn check_stability(vehicle: &Vehicle, method: Method) -> Result<(), SimError> {
    if let Method::Rk4 { dt_s } = method {
        let (rate, mode) = vehicle.fastest_mode();
        let limit_s = RK4_STABILITY / rate;
        if dt_s > limit_s {
            return Err(SimError::Unstable { dt_s, limit_s, mode });
        }
    }
    Ok(())
}

/// Runs one simulation.
///
/// ```
/// use rollsweep::model::manoeuvre::Manoeuvre;
/// use rollsweep::{simulate, RunInput};
///
/// // The paper's case 1 at 60 km/h with its calibrated 5.0498° road-wheel amplitude.
/// let input = RunInput {
///     vehicle: Default::default(),
///     manoeuvre: Manoeuvre::Case1 { amplitude_rad: 5.04984_f64.to_radians() },
///     speed_kmh: 60.0,
///     config: Default::default(),
/// };
/// let out = simulate(&input).unwrap();
/// assert!((out.summary.peak_roll_deg - 4.84).abs() < 0.01); // the paper's Figure 4
/// assert!(!out.summary.rollover);
/// ```
pub fn simulate(input: &RunInput) -> Result<RunOutput, SimError> {
    simulate_on(input, Path::chosen())
}

/// [`simulate`] with the vector kernel on `path` rather than the one chosen for the
/// process (`ROLLSWEEP_SIMD`, else the widest this CPU has). Every path gives the same
/// bits; this is how the tests prove it.
///
/// # Panics
/// If this CPU cannot run `path` ([`Path::supported`]).
pub fn simulate_on(input: &RunInput, path: Path) -> Result<RunOutput, SimError> {
    input.vehicle.validate().map_err(SimError::Params)?;
    validate_config(&input.config)?;
    validate_speed(input.speed_kmh)?;
    let cfg = &input.config;
    if let (true, Some((file, missing))) =
        (cfg.speed.is_state(), input.vehicle.tyre_files_without_combined_slip().first())
    {
        let (file, missing) = (file.to_string(), missing.to_vec());
        return Err(SimError::SpeedWithoutCombinedSlip { mode: cfg.speed.mode.name(), file, missing });
    }
    let vehicle = Vehicle::new(&input.vehicle, input.speed_kmh / 3.6, cfg.kinematics)
        .with_kernel(cfg.kernel)
        .with_path(path)
        .with_air_density(cfg.air_density_kg_m3);
    check_stability(&vehicle, cfg.method)?;
    let tracker = |t_end_s| summary::Tracker::new(&vehicle, cfg.trace_rate_hz, t_end_s);
    let moving = cfg.speed.is_state();
    match &input.manoeuvre {
        Manoeuvre::ClosedLoop { target, driver } => {
            let p = &input.vehicle;
            let route = target.route(p.body_width_m());
            let vx = vehicle.vx_m_per_s();
            let driver = Driver::new(driver, route, p, vx, vehicle.understeer_gradient_rad_per_m_s2());
            let t_end_s = duration_s(input);
            let observer = tracker(t_end_s).with_lane(lane::Watch::new(&driver, p));
            let stop = cfg.stop_at_rollover;
            if moving {
                let system =
                    RunSystem::<{ N_CLOSED + 2 }>::closed_loop(&vehicle, &input.manoeuvre, &driver, stop)
                        .with_speed(cfg.speed);
                let system = match lane::clear_x_m(&target.route(p.body_width_m()), p) {
                    Some(x) => system.ending_at_x(x),
                    None => system,
                };
                return run(system, observer, &vehicle, cfg.method, t_end_s);
            }
            let system = RunSystem::<N_CLOSED>::closed_loop(&vehicle, &input.manoeuvre, &driver, stop);
            run(system, observer, &vehicle, cfg.method, t_end_s)
        }
        _ if moving => {
            let system = RunSystem::<{ N_STATES + 2 }>::new(&vehicle, &input.manoeuvre, cfg.stop_at_rollover)
                .with_speed(cfg.speed);
            let observer = match input.manoeuvre {
                Manoeuvre::BrakingInTurn { .. } => tracker(cfg.t_end_s).with_braking(cfg.speed.start_s),
                _ => tracker(cfg.t_end_s),
            };
            run(system, observer, &vehicle, cfg.method, cfg.t_end_s)
        }
        _ => {
            let system = RunSystem::<N_STATES>::new(&vehicle, &input.manoeuvre, cfg.stop_at_rollover);
            run(system, tracker(cfg.t_end_s), &vehicle, cfg.method, cfg.t_end_s)
        }
    }
}

/// How long `input` runs (s): an ISO 3888 run until the car has cleared the last gate
/// ([`lane::run_duration_s`]; where speed is a state, for as long as the car would take at
/// half its entry speed), any other its `t_end_s`.
pub fn duration_s(input: &RunInput) -> f64 {
    match &input.manoeuvre {
        Manoeuvre::ClosedLoop { target, .. } => {
            let route = target.route(input.vehicle.body_width_m());
            let slowest = if input.config.speed.is_state() { 0.5 } else { 1.0 };
            lane::run_duration_s(&route, &input.vehicle, slowest * input.speed_kmh / 3.6)
                .unwrap_or(input.config.t_end_s)
        }
        _ => input.config.t_end_s,
    }
}

/// The body states an open-loop run of `vehicle` under `manoeuvre` passes through, each
/// with its road-wheel angle δ (rad): the initial state and the end of every accepted
/// step to `t_end_s` (or to rollover). `rollsweep bench` times the right-hand side over these, so
/// that each kernel meets the arguments a sweep gives it rather than one chosen state
/// (libm's cost depends on its arguments).
///
/// # Panics
/// On a closed-loop manoeuvre (a driver's run has more states).
pub fn visited_states(
    vehicle: &Vehicle,
    manoeuvre: &Manoeuvre,
    method: Method,
    t_end_s: f64,
) -> Result<Vec<(State, f64)>, SimError> {
    assert!(!matches!(manoeuvre, Manoeuvre::ClosedLoop { .. }), "an open-loop manoeuvre");
    let mut system = RunSystem::<N_STATES>::new(vehicle, manoeuvre, true);
    let mut visits = Visits(Vec::new());
    integrate::integrate(&mut system, method, 0.0, vehicle.initial_state(), t_end_s, &mut visits)?;
    Ok(visits.0)
}

/// Keeps every state an integration passes through, with its road-wheel angle.
struct Visits(Vec<(State, f64)>);

impl integrate::Observer<N_STATES, RunSystem<'_, N_STATES>> for Visits {
    fn start(&mut self, sys: &RunSystem<'_>, t: f64, y: &State, _: &State, _: &Aux) {
        self.0.push((*y, sys.steer_rad(t, y)));
    }

    fn step(&mut self, sys: &RunSystem<'_>, step: &integrate::Step<'_, N_STATES, Aux>) {
        self.0.push((*step.y1, sys.steer_rad(step.t1, step.y1)));
    }
}

/// Integrates `system` from rest to `t_end_s` under `observer` (which also follows the
/// forward speed where it is a state of `system`).
fn run<'a, const N: usize>(
    mut system: RunSystem<'a, N>,
    observer: summary::Tracker<'a>,
    vehicle: &Vehicle,
    method: Method,
    t_end_s: f64,
) -> Result<RunOutput, SimError> {
    let mut y0 = [0.0; N];
    y0[..N_STATES].copy_from_slice(&vehicle.initial_state());
    let mut observer = match &system.speed {
        Some(speed) => {
            y0[speed.at] = speed.vx0_m_per_s;
            observer.with_speed(speed)
        }
        None => observer,
    };
    let outcome = integrate::integrate(&mut system, method, 0.0, y0, t_end_s, &mut observer)?;
    let (summary, trace) = observer.finish(&system, &outcome);
    Ok(RunOutput { summary, trace, final_state: *body(&outcome.y) })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Case 1 at 60 km/h stays up; case 2 at 85 km/h with h = 0.9 m rolls over.
    fn inputs() -> [RunInput; 2] {
        let case1 = Manoeuvre::Case1 { amplitude_rad: 5.04984_f64.to_radians() };
        let case2 = Manoeuvre::Case2 { amplitude_rad: 8f64.to_radians() };
        let tall = VehicleParams { height_m: 0.9, ..Default::default() };
        let config = SimConfig::default();
        [
            RunInput { vehicle: Default::default(), manoeuvre: case1, speed_kmh: 60.0, config },
            RunInput { vehicle: tall, manoeuvre: case2, speed_kmh: 85.0, config },
        ]
    }

    #[test]
    fn the_visited_states_are_the_runs_own_steps() {
        for (i, input) in inputs().into_iter().enumerate() {
            let out = simulate(&input).unwrap();
            assert_eq!(out.summary.rollover, i == 1);
            let c = &input.config;
            let vehicle = Vehicle::new(&input.vehicle, input.speed_kmh / 3.6, c.kinematics);
            let states = visited_states(&vehicle, &input.manoeuvre, c.method, c.t_end_s).unwrap();
            assert_eq!(states.len() as u64, out.summary.steps + 1, "{:?}", input.manoeuvre);
            assert_eq!(states[0], (vehicle.initial_state(), 0.0));
            let (last, delta) = states.last().unwrap();
            assert_eq!(*last, out.final_state, "the run ends where its last step does");
            assert_eq!(*delta, input.manoeuvre.road_wheel_angle_rad(out.summary.t_final_s));
        }
    }
}
