//! Steering inputs: the road-wheel angle δ(t) a run is driven with (positive to the left).
//!
//! Every input is a function of time (and, for the fishhook with roll-rate feedback, of
//! when it reversed: see [`Progress`]). Each lists its *breakpoints* — the instants where
//! δ(t) has a kink — so the integrator can land a step exactly on them instead of
//! smearing the kink over a step (which would cost RK4 its order).
//!
//! The paper's three cases (its Figure 3) are presets of the ramp and sine inputs:
//! - case 1: ramp from 0 at t = 1.0 s to A at t = 2.0 s, then held;
//! - case 2: ramp from 0 at t = 1.5 s to A at t = 2.0 s, then held;
//! - case 3: one period of A·sin(2π·0.5·(t − 1)) for 1 ≤ t ≤ 3 s, 0 elsewhere.
//!
//! The standard rollover manoeuvres (docs/model.md, "Standard manoeuvres beyond the paper"), all from t₀ with a
//! left first steer, amplitudes and rates as road-wheel values here (the user-facing
//! handwheel values divide by the steering ratio):
//! - slowly increasing steer (NHTSA): a ramp at a constant rate up to a cap;
//! - step steer (ISO 7401): a ramp at a given rate to A, held;
//! - fishhook (NHTSA): at a rate to +A, a dwell (fixed, or until the roll rate falls to a
//!   trigger), at the rate to −A, held 3 s, back to 0 at the rate;
//! - sine with dwell (FMVSS 126): A·sin(2π f (t − t₀)) to its trough −A (¾ period), held
//!   for the dwell, then the last quarter back to 0;
//! - double lane change (open loop): one sine period, a pause, then the mirrored period.
//!
//! A closed-loop input ([`Manoeuvre::ClosedLoop`]: the ISO 3888 lane changes) has no δ(t):
//! a driver ([`super::driver`]) steers, and δ is a state of the run.

pub use super::course::Target;
pub use super::driver::DriverParams;
pub use super::steer_table::{SteerTable, TableError};
use std::f64::consts::PI;

/// How a fishhook decides when to reverse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reversal {
    /// After a fixed dwell at +A (s).
    Dwell {
        /// Dwell time (s).
        dwell_s: f64,
    },
    /// As soon as sign(A)·φ̇ falls to the trigger, armed when the first steer is complete.
    RollRate {
        /// Roll-rate trigger (rad/s).
        trigger_rad_s: f64,
    },
}

/// What a manoeuvre has done so far that its shape depends on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Progress {
    /// When a roll-rate-feedback fishhook reversed (s).
    pub reversal_s: Option<f64>,
}

impl Progress {
    /// Nothing has happened yet.
    pub const START: Progress = Progress { reversal_s: None };
}

/// When and how a roll-rate-feedback fishhook watches the roll rate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollRateTrigger {
    /// The instant the first steer completes and the trigger arms (s).
    pub arm_s: f64,
    /// sign(A): the roll rate is watched in the direction of the first steer.
    pub sign: f64,
    /// Trigger level (rad/s).
    pub trigger_rad_s: f64,
}

/// A steering input, in SI (road-wheel angle in rad, times in s).
#[derive(Debug, Clone, PartialEq)]
pub enum Manoeuvre {
    /// The paper's case 1: J-turn ramp 1.0 → 2.0 s to `amplitude_rad`.
    Case1 {
        /// Final road-wheel angle (rad).
        amplitude_rad: f64,
    },
    /// The paper's case 2: J-turn ramp 1.5 → 2.0 s to `amplitude_rad`.
    Case2 {
        /// Final road-wheel angle (rad).
        amplitude_rad: f64,
    },
    /// The paper's case 3: one 0.5 Hz sine period from 1 s.
    Case3 {
        /// Sine amplitude of the road-wheel angle (rad).
        amplitude_rad: f64,
    },
    /// Braking in a turn (ISO 7975): a ramp to the steer `amplitude_rad` that holds a
    /// steady circle of `radius_m` at the run's speed, held; the braking is the run's
    /// speed program.
    BrakingInTurn {
        /// Time the ramp starts (s).
        start_s: f64,
        /// Ramp duration (s).
        duration_s: f64,
        /// The steady circle's road-wheel angle (rad).
        amplitude_rad: f64,
        /// The circle's radius (m).
        radius_m: f64,
    },
    /// Ramp (J-turn): 0 until `start_s`, linear to `amplitude_rad` over `duration_s`, held.
    Ramp {
        /// Time the ramp starts (s).
        start_s: f64,
        /// Ramp duration (s); 0 gives a step.
        duration_s: f64,
        /// Final road-wheel angle (rad).
        amplitude_rad: f64,
    },
    /// A·sin(2π f (t − start)) for `cycles` periods from `start_s`, 0 elsewhere.
    Sine {
        /// Time the sine starts (s).
        start_s: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Number of periods (may be fractional).
        cycles: f64,
        /// Amplitude of the road-wheel angle (rad).
        amplitude_rad: f64,
    },
    /// Samples interpolated linearly; the end values are held outside the table.
    Table(SteerTable),
    /// Slowly increasing steer: a ramp at `rate_rad_s` from `start_s`, capped at `amplitude_rad`.
    SlowlyIncreasing {
        /// Start (s).
        start_s: f64,
        /// Road-wheel rate (rad/s, > 0).
        rate_rad_s: f64,
        /// The cap (rad).
        amplitude_rad: f64,
    },
    /// Step steer: a ramp at `rate_rad_s` to `amplitude_rad`, held.
    StepSteer {
        /// Start (s).
        start_s: f64,
        /// Road-wheel rate (rad/s, > 0).
        rate_rad_s: f64,
        /// Final angle (rad).
        amplitude_rad: f64,
    },
    /// Sine with dwell: ¾ of a sine period to −A, a dwell, the last quarter back to 0.
    SineWithDwell {
        /// Start (s).
        start_s: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Dwell at −A (s).
        dwell_s: f64,
        /// Amplitude (rad).
        amplitude_rad: f64,
    },
    /// Open-loop double lane change: a sine period, a pause, the mirrored period.
    DoubleLaneChange {
        /// Start (s).
        start_s: f64,
        /// Frequency of each period (Hz).
        frequency_hz: f64,
        /// Pause between the two periods (s).
        pause_s: f64,
        /// Amplitude (rad).
        amplitude_rad: f64,
    },
    /// Fishhook: to +A at the rate, a dwell or roll-rate reversal, to −A, held, back to 0.
    Fishhook {
        /// Start (s).
        start_s: f64,
        /// Road-wheel rate of every steer (rad/s, > 0).
        rate_rad_s: f64,
        /// Amplitude (rad); its sign is the first steer's direction.
        amplitude_rad: f64,
        /// When to reverse.
        reversal: Reversal,
        /// Time held at −A (s).
        hold_s: f64,
    },
    /// Closed loop: a driver steers along the target at constant speed. δ is then a state
    /// of the run, not a function of time: [`Manoeuvre::angle`] gives 0.
    ClosedLoop {
        /// What the driver follows.
        target: Target,
        /// The driver.
        driver: DriverParams,
    },
}

/// sin x from IEEE-exact operations ([`super::lanes::sin_cos1`]): the same bits on every
/// CPU, where libm's `sin` is picked by glibc per CPU.
fn sin(x: f64) -> f64 {
    super::lanes::sin_cos1(x).0
}

fn ramp(t: f64, start: f64, duration: f64, a: f64) -> f64 {
    if t <= start {
        0.0
    } else if t >= start + duration {
        a
    } else {
        a * (t - start) / duration
    }
}

fn sine(t: f64, start: f64, freq: f64, cycles: f64, a: f64) -> f64 {
    if t <= start || t >= start + cycles / freq {
        0.0
    } else {
        a * sin(2.0 * PI * freq * (t - start))
    }
}

/// Piecewise-linear through (time, angle) corners, 0 before the first, the last held.
fn corners(t: f64, pts: &[(f64, f64)]) -> f64 {
    if t <= pts[0].0 {
        return pts[0].1;
    }
    for w in pts.windows(2) {
        let ((t0, a0), (t1, a1)) = (w[0], w[1]);
        if t <= t1 {
            return if t1 > t0 { a0 + (a1 - a0) * (t - t0) / (t1 - t0) } else { a1 };
        }
    }
    pts[pts.len() - 1].1
}

impl Manoeuvre {
    /// Short name of the kind, as written in sweep specs and output columns.
    pub fn kind(&self) -> &'static str {
        match self {
            Manoeuvre::Case1 { .. } => "case1",
            Manoeuvre::Case2 { .. } => "case2",
            Manoeuvre::Case3 { .. } => "case3",
            Manoeuvre::Ramp { .. } => "ramp",
            Manoeuvre::BrakingInTurn { .. } => "braking_in_turn",
            Manoeuvre::Sine { .. } => "sine",
            Manoeuvre::Table(_) => "table",
            Manoeuvre::SlowlyIncreasing { .. } => "slowly_increasing_steer",
            Manoeuvre::StepSteer { .. } => "step_steer",
            Manoeuvre::SineWithDwell { .. } => "sine_with_dwell",
            Manoeuvre::DoubleLaneChange { .. } => "double_lane_change",
            Manoeuvre::Fishhook { .. } => "fishhook",
            Manoeuvre::ClosedLoop { target, .. } => target.name(),
        }
    }

    /// The fishhook's corner points (time, angle), given when it reverses.
    fn fishhook_corners(start: f64, rate: f64, a: f64, reversal_s: f64, hold: f64) -> [(f64, f64); 7] {
        let one = a.abs() / rate;
        let t1 = start + one;
        let t2 = reversal_s + 2.0 * one;
        let t3 = t2 + hold;
        [(start, 0.0), (t1, a), (reversal_s, a), (t2, -a), (t3, -a), (t3 + one, 0.0), (t3 + one, 0.0)]
    }

    /// When a fishhook reverses: known for a fixed dwell, from `progress` for roll-rate
    /// feedback (∞ until it happens).
    fn reversal_time(start: f64, rate: f64, a: f64, reversal: Reversal, progress: &Progress) -> f64 {
        match reversal {
            Reversal::Dwell { dwell_s } => start + a.abs() / rate + dwell_s,
            Reversal::RollRate { .. } => progress.reversal_s.unwrap_or(f64::INFINITY),
        }
    }

    /// When a fishhook reversed (s) given what it has done: fixed for a dwell, the
    /// located event for roll-rate feedback; `None` for other inputs or no reversal yet.
    pub fn reversal_time_s(&self, progress: &Progress) -> Option<f64> {
        match *self {
            Manoeuvre::Fishhook { start_s, rate_rad_s, amplitude_rad, reversal, .. } => {
                Some(Self::reversal_time(start_s, rate_rad_s, amplitude_rad, reversal, progress))
                    .filter(|t| t.is_finite())
            }
            _ => None,
        }
    }

    /// Road-wheel angle δ (rad) at time `t_s` given what the manoeuvre has done so far.
    #[inline]
    pub fn angle(&self, t_s: f64, progress: &Progress) -> f64 {
        let t = t_s;
        match *self {
            Manoeuvre::Case1 { amplitude_rad } => ramp(t, 1.0, 1.0, amplitude_rad),
            Manoeuvre::Case2 { amplitude_rad } => ramp(t, 1.5, 0.5, amplitude_rad),
            Manoeuvre::Case3 { amplitude_rad } => sine(t, 1.0, 0.5, 1.0, amplitude_rad),
            Manoeuvre::Ramp { start_s, duration_s, amplitude_rad }
            | Manoeuvre::BrakingInTurn { start_s, duration_s, amplitude_rad, .. } => {
                ramp(t, start_s, duration_s, amplitude_rad)
            }
            Manoeuvre::Sine { start_s, frequency_hz, cycles, amplitude_rad } => {
                sine(t, start_s, frequency_hz, cycles, amplitude_rad)
            }
            Manoeuvre::Table(ref table) => table.eval(t),
            Manoeuvre::SlowlyIncreasing { start_s, rate_rad_s, amplitude_rad }
            | Manoeuvre::StepSteer { start_s, rate_rad_s, amplitude_rad } => {
                ramp(t, start_s, amplitude_rad.abs() / rate_rad_s, amplitude_rad)
            }
            Manoeuvre::SineWithDwell { start_s, frequency_hz, dwell_s, amplitude_rad } => {
                let tt = t - start_s;
                let period = 1.0 / frequency_hz;
                if tt <= 0.0 || tt >= period + dwell_s {
                    0.0
                } else if tt <= 0.75 * period {
                    amplitude_rad * sin(2.0 * PI * frequency_hz * tt)
                } else if tt <= 0.75 * period + dwell_s {
                    -amplitude_rad
                } else {
                    amplitude_rad * sin(2.0 * PI * frequency_hz * (tt - dwell_s))
                }
            }
            Manoeuvre::DoubleLaneChange { start_s, frequency_hz, pause_s, amplitude_rad } => {
                let period = 1.0 / frequency_hz;
                sine(t, start_s, frequency_hz, 1.0, amplitude_rad)
                    + sine(t, start_s + period + pause_s, frequency_hz, 1.0, -amplitude_rad)
            }
            Manoeuvre::Fishhook { start_s, rate_rad_s, amplitude_rad, reversal, hold_s } => {
                let t_rev = Self::reversal_time(start_s, rate_rad_s, amplitude_rad, reversal, progress);
                if t_rev.is_infinite() {
                    return ramp(t, start_s, amplitude_rad.abs() / rate_rad_s, amplitude_rad);
                }
                corners(t, &Self::fishhook_corners(start_s, rate_rad_s, amplitude_rad, t_rev, hold_s))
            }
            Manoeuvre::ClosedLoop { .. } => 0.0,
        }
    }

    /// Road-wheel angle δ (rad) at time `t_s`, for a manoeuvre that has not yet done
    /// anything state-dependent (a roll-rate fishhook then holds its first steer).
    #[inline]
    pub fn road_wheel_angle_rad(&self, t_s: f64) -> f64 {
        self.angle(t_s, &Progress::START)
    }

    /// The kinks of δ(t), padded with +∞ (a fixed array: called every step, so nothing
    /// here may allocate).
    fn breakpoints(&self, progress: &Progress) -> [f64; 7] {
        let mut b = [f64::INFINITY; 7];
        let mut set = |xs: &[f64]| b[..xs.len()].copy_from_slice(xs);
        match *self {
            Manoeuvre::Case1 { .. } => set(&[1.0, 2.0]),
            Manoeuvre::Case2 { .. } => set(&[1.5, 2.0]),
            Manoeuvre::Case3 { .. } => set(&[1.0, 3.0]),
            Manoeuvre::Ramp { start_s, duration_s, .. }
            | Manoeuvre::BrakingInTurn { start_s, duration_s, .. } => set(&[start_s, start_s + duration_s]),
            Manoeuvre::Sine { start_s, frequency_hz, cycles, .. } => {
                set(&[start_s, start_s + cycles / frequency_hz])
            }
            Manoeuvre::Table(_) | Manoeuvre::ClosedLoop { .. } => {}
            Manoeuvre::SlowlyIncreasing { start_s, rate_rad_s, amplitude_rad }
            | Manoeuvre::StepSteer { start_s, rate_rad_s, amplitude_rad } => {
                set(&[start_s, start_s + amplitude_rad.abs() / rate_rad_s])
            }
            Manoeuvre::SineWithDwell { start_s, frequency_hz, dwell_s, .. } => {
                let p = 1.0 / frequency_hz;
                set(&[start_s, start_s + 0.75 * p, start_s + 0.75 * p + dwell_s, start_s + p + dwell_s])
            }
            Manoeuvre::DoubleLaneChange { start_s, frequency_hz, pause_s, .. } => {
                let p = 1.0 / frequency_hz;
                set(&[start_s, start_s + p, start_s + p + pause_s, start_s + 2.0 * p + pause_s])
            }
            Manoeuvre::Fishhook { start_s, rate_rad_s, amplitude_rad, reversal, hold_s } => {
                let t_rev = Self::reversal_time(start_s, rate_rad_s, amplitude_rad, reversal, progress);
                if t_rev.is_infinite() {
                    set(&[start_s, start_s + amplitude_rad.abs() / rate_rad_s])
                } else {
                    set(&Self::fishhook_corners(start_s, rate_rad_s, amplitude_rad, t_rev, hold_s)
                        .map(|c| c.0))
                }
            }
        }
        b
    }

    /// The first kink of δ(t) strictly after `t_s` (s), or +∞.
    pub fn next_breakpoint_at(&self, t_s: f64, progress: &Progress) -> f64 {
        match self {
            Manoeuvre::Table(table) => table.next_breakpoint(t_s),
            _ => self.breakpoints(progress).into_iter().filter(|&b| b > t_s).fold(f64::INFINITY, f64::min),
        }
    }

    /// The first kink of δ(t) strictly after `t_s` (s), before anything state-dependent.
    pub fn next_breakpoint(&self, t_s: f64) -> f64 {
        self.next_breakpoint_at(t_s, &Progress::START)
    }

    /// For a roll-rate-feedback fishhook: when its trigger arms and what it watches.
    pub fn roll_rate_trigger(&self) -> Option<RollRateTrigger> {
        match *self {
            Manoeuvre::Fishhook {
                start_s,
                rate_rad_s,
                amplitude_rad,
                reversal: Reversal::RollRate { trigger_rad_s },
                ..
            } => Some(RollRateTrigger {
                arm_s: start_s + amplitude_rad.abs() / rate_rad_s,
                sign: amplitude_rad.signum(),
                trigger_rad_s,
            }),
            _ => None,
        }
    }

    fn amplitude_mut(&mut self) -> Option<&mut f64> {
        match self {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad }
            | Manoeuvre::Ramp { amplitude_rad, .. }
            | Manoeuvre::BrakingInTurn { amplitude_rad, .. }
            | Manoeuvre::Sine { amplitude_rad, .. }
            | Manoeuvre::SlowlyIncreasing { amplitude_rad, .. }
            | Manoeuvre::StepSteer { amplitude_rad, .. }
            | Manoeuvre::SineWithDwell { amplitude_rad, .. }
            | Manoeuvre::DoubleLaneChange { amplitude_rad, .. }
            | Manoeuvre::Fishhook { amplitude_rad, .. } => Some(amplitude_rad),
            Manoeuvre::Table(_) | Manoeuvre::ClosedLoop { .. } => None,
        }
    }

    /// The amplitude with its sign: the first steer's direction (for a table, the sign
    /// of its largest sample).
    pub fn signed_amplitude_rad(&self) -> f64 {
        match self {
            Manoeuvre::Table(t) => {
                t.angles_rad.iter().fold(0.0, |m: f64, a| if a.abs() > m.abs() { *a } else { m })
            }
            Manoeuvre::ClosedLoop { .. } => 0.0,
            other => *other.clone().amplitude_mut().expect("every other kind has an amplitude"),
        }
    }

    /// Peak |δ| of the input (rad): the amplitude for every kind.
    pub fn amplitude_rad(&self) -> f64 {
        self.signed_amplitude_rad().abs()
    }

    /// Whether a driver steers (δ is a state of the run).
    pub fn is_closed_loop(&self) -> bool {
        matches!(self, Manoeuvre::ClosedLoop { .. })
    }

    /// The same manoeuvre with its amplitude replaced (tables are rescaled to that peak;
    /// a closed-loop input, which has none, is returned as it is).
    pub fn with_amplitude_rad(&self, a: f64) -> Manoeuvre {
        let mut m = self.clone();
        match m.amplitude_mut() {
            Some(amp) => *amp = a,
            None => {
                if let Manoeuvre::Table(t) = &mut m {
                    *t = t.scaled_to(a);
                }
            }
        }
        m
    }

    /// Every number that defines the input, as bit patterns (for stable run ids).
    pub fn parameter_bits(&self, out: &mut Vec<u64>) {
        let mut push = |xs: &[f64]| out.extend(xs.iter().map(|x| x.to_bits()));
        match *self {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad } => push(&[amplitude_rad]),
            Manoeuvre::Ramp { start_s, duration_s, amplitude_rad } => {
                push(&[start_s, duration_s, amplitude_rad])
            }
            Manoeuvre::BrakingInTurn { start_s, duration_s, amplitude_rad, radius_m } => {
                push(&[start_s, duration_s, amplitude_rad, radius_m])
            }
            Manoeuvre::Sine { start_s, frequency_hz, cycles, amplitude_rad } => {
                push(&[start_s, frequency_hz, cycles, amplitude_rad])
            }
            Manoeuvre::Table(ref t) => {
                push(&[t.times_s.len() as f64]);
                push(&t.times_s);
                push(&t.angles_rad);
            }
            Manoeuvre::SlowlyIncreasing { start_s, rate_rad_s, amplitude_rad }
            | Manoeuvre::StepSteer { start_s, rate_rad_s, amplitude_rad } => {
                push(&[start_s, rate_rad_s, amplitude_rad])
            }
            Manoeuvre::SineWithDwell { start_s, frequency_hz, dwell_s, amplitude_rad } => {
                push(&[start_s, frequency_hz, dwell_s, amplitude_rad])
            }
            Manoeuvre::DoubleLaneChange { start_s, frequency_hz, pause_s, amplitude_rad } => {
                push(&[start_s, frequency_hz, pause_s, amplitude_rad])
            }
            Manoeuvre::Fishhook { start_s, rate_rad_s, amplitude_rad, reversal, hold_s } => {
                let (tag, x) = match reversal {
                    Reversal::Dwell { dwell_s } => (0.0, dwell_s),
                    Reversal::RollRate { trigger_rad_s } => (1.0, trigger_rad_s),
                };
                push(&[start_s, rate_rad_s, amplitude_rad, hold_s, tag, x])
            }
            Manoeuvre::ClosedLoop { target, driver } => {
                push(&target.numbers());
                push(&driver.values());
            }
        }
    }

    /// The mirror image: δ → −δ (a right turn for a left one).
    pub fn mirrored(&self) -> Manoeuvre {
        match self {
            Manoeuvre::Table(t) => Manoeuvre::Table(SteerTable {
                times_s: t.times_s.clone(),
                angles_rad: t.angles_rad.iter().map(|a| -a).collect::<Vec<_>>().into(),
            }),
            Manoeuvre::ClosedLoop { target, driver } => {
                Manoeuvre::ClosedLoop { target: target.mirrored(), driver: *driver }
            }
            other => {
                let a = other.signed_amplitude_rad();
                other.with_amplitude_rad(-a)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn case1_ramps_from_one_to_two_seconds() {
        let m = Manoeuvre::Case1 { amplitude_rad: 0.1 };
        assert_eq!(m.road_wheel_angle_rad(0.5), 0.0);
        assert_eq!(m.road_wheel_angle_rad(1.0), 0.0);
        assert_relative_eq!(m.road_wheel_angle_rad(1.5), 0.05);
        assert_eq!(m.road_wheel_angle_rad(2.0), 0.1);
        assert_eq!(m.road_wheel_angle_rad(11.0), 0.1);
        assert_eq!(m.next_breakpoint(0.0), 1.0);
        assert_eq!(m.next_breakpoint(1.0), 2.0);
        assert_eq!(m.next_breakpoint(2.0), f64::INFINITY);
    }

    #[test]
    fn case2_ramps_in_half_a_second() {
        let m = Manoeuvre::Case2 { amplitude_rad: 0.1 };
        assert_eq!(m.road_wheel_angle_rad(1.5), 0.0);
        assert_relative_eq!(m.road_wheel_angle_rad(1.75), 0.05);
        assert_eq!(m.road_wheel_angle_rad(2.0), 0.1);
    }

    #[test]
    fn case3_is_one_sine_period() {
        let m = Manoeuvre::Case3 { amplitude_rad: 0.1 };
        assert_eq!(m.road_wheel_angle_rad(0.9), 0.0);
        assert_relative_eq!(m.road_wheel_angle_rad(1.5), 0.1, max_relative = 1e-12);
        assert_relative_eq!(m.road_wheel_angle_rad(2.5), -0.1, max_relative = 1e-12);
        assert_eq!(m.road_wheel_angle_rad(3.0), 0.0);
        assert_eq!(m.road_wheel_angle_rad(5.0), 0.0);
        assert_eq!(m.next_breakpoint(1.2), 3.0);
    }

    #[test]
    fn slowly_increasing_and_step_steer_ramp_at_their_rate_and_hold() {
        let sis = Manoeuvre::SlowlyIncreasing { start_s: 1.0, rate_rad_s: 0.1, amplitude_rad: 0.3 };
        assert_eq!(sis.road_wheel_angle_rad(1.0), 0.0);
        assert_relative_eq!(sis.road_wheel_angle_rad(2.5), 0.15, max_relative = 1e-12);
        assert_eq!(sis.road_wheel_angle_rad(9.0), 0.3);
        assert_relative_eq!(sis.next_breakpoint(1.0), 4.0, max_relative = 1e-12);
        let step = Manoeuvre::StepSteer { start_s: 1.0, rate_rad_s: 1.0, amplitude_rad: -0.05 };
        assert_relative_eq!(step.road_wheel_angle_rad(1.025), -0.025, max_relative = 1e-12);
        assert_eq!(step.road_wheel_angle_rad(2.0), -0.05);
    }

    #[test]
    fn sine_with_dwell_holds_the_trough() {
        let m =
            Manoeuvre::SineWithDwell { start_s: 1.0, frequency_hz: 0.7, dwell_s: 0.5, amplitude_rad: 0.2 };
        let p = 1.0 / 0.7;
        assert_relative_eq!(m.road_wheel_angle_rad(1.0 + 0.25 * p), 0.2, max_relative = 1e-12);
        assert_relative_eq!(m.road_wheel_angle_rad(1.0 + 0.75 * p), -0.2, max_relative = 1e-12);
        assert_eq!(m.road_wheel_angle_rad(1.0 + 0.75 * p + 0.3), -0.2);
        assert_relative_eq!(
            m.road_wheel_angle_rad(1.0 + 0.875 * p + 0.5),
            -0.2 * (PI / 4.0).sin(),
            max_relative = 1e-9
        );
        assert_eq!(m.road_wheel_angle_rad(1.0 + p + 0.5), 0.0);
        assert_eq!(m.next_breakpoint(1.0 + 0.75 * p), 1.0 + 0.75 * p + 0.5);
    }

    #[test]
    fn double_lane_change_mirrors_its_second_period() {
        let m =
            Manoeuvre::DoubleLaneChange { start_s: 1.0, frequency_hz: 0.5, pause_s: 1.0, amplitude_rad: 0.1 };
        assert_relative_eq!(m.road_wheel_angle_rad(1.5), 0.1, max_relative = 1e-12);
        assert_eq!(m.road_wheel_angle_rad(3.5), 0.0);
        assert_relative_eq!(m.road_wheel_angle_rad(4.5), -0.1, max_relative = 1e-12);
        assert_relative_eq!(m.road_wheel_angle_rad(5.5), 0.1, max_relative = 1e-12);
        assert_eq!(m.road_wheel_angle_rad(6.5), 0.0);
    }

    #[test]
    fn fishhook_with_a_fixed_dwell() {
        // 720°/s handwheel at ratio 16 is 45°/s road wheel; A = 5° takes 1/9 s.
        let rate = 45f64.to_radians();
        let a = 5f64.to_radians();
        let m = Manoeuvre::Fishhook {
            start_s: 1.0,
            rate_rad_s: rate,
            amplitude_rad: a,
            reversal: Reversal::Dwell { dwell_s: 0.25 },
            hold_s: 3.0,
        };
        let one = 1.0 / 9.0;
        assert_relative_eq!(m.road_wheel_angle_rad(1.0 + one), a, max_relative = 1e-12);
        assert_relative_eq!(m.road_wheel_angle_rad(1.0 + one + 0.2), a, max_relative = 1e-12);
        let t_rev = 1.0 + one + 0.25;
        assert_relative_eq!(m.road_wheel_angle_rad(t_rev + one), 0.0, epsilon = 1e-12);
        assert_relative_eq!(m.road_wheel_angle_rad(t_rev + 2.0 * one + 1.0), -a, max_relative = 1e-12);
        assert_relative_eq!(
            m.road_wheel_angle_rad(t_rev + 2.0 * one + 3.0 + 0.5 * one),
            -0.5 * a,
            max_relative = 1e-9
        );
        assert_eq!(m.road_wheel_angle_rad(t_rev + 3.0 * one + 3.1), 0.0);
        // Every steer at the same rate.
        let slope = |t: f64| (m.road_wheel_angle_rad(t + 1e-6) - m.road_wheel_angle_rad(t - 1e-6)) / 2e-6;
        assert_relative_eq!(slope(1.0 + 0.5 * one), rate, max_relative = 1e-6);
        assert_relative_eq!(slope(t_rev + one), -rate, max_relative = 1e-6);
        assert!(m.roll_rate_trigger().is_none());
    }

    #[test]
    fn roll_rate_fishhook_holds_until_it_reverses() {
        let m = Manoeuvre::Fishhook {
            start_s: 1.0,
            rate_rad_s: 1.0,
            amplitude_rad: -0.1,
            reversal: Reversal::RollRate { trigger_rad_s: 0.02 },
            hold_s: 3.0,
        };
        let trig = m.roll_rate_trigger().unwrap();
        assert_relative_eq!(trig.arm_s, 1.1, max_relative = 1e-12);
        assert_eq!(trig.sign, -1.0);
        assert_eq!(m.road_wheel_angle_rad(5.0), -0.1, "no reversal yet");
        let after = Progress { reversal_s: Some(2.0) };
        assert_relative_eq!(m.angle(2.1, &after), 0.0, epsilon = 1e-12);
        assert_relative_eq!(m.angle(2.2, &after), 0.1, max_relative = 1e-12);
        assert_eq!(m.next_breakpoint_at(1.5, &after), 2.0);
        assert_eq!(m.next_breakpoint(1.5), f64::INFINITY);
    }

    #[test]
    fn mirror_negates_every_kind() {
        let table = SteerTable::new(vec![0.0, 1.0], vec![0.0, 0.3]).unwrap();
        for m in [
            Manoeuvre::Case1 { amplitude_rad: 0.1 },
            Manoeuvre::Case3 { amplitude_rad: 0.1 },
            Manoeuvre::Sine { start_s: 0.5, frequency_hz: 1.0, cycles: 2.0, amplitude_rad: 0.2 },
            Manoeuvre::Table(table),
            Manoeuvre::SineWithDwell { start_s: 0.5, frequency_hz: 0.7, dwell_s: 0.5, amplitude_rad: 0.1 },
            Manoeuvre::DoubleLaneChange { start_s: 0.2, frequency_hz: 1.0, pause_s: 0.3, amplitude_rad: 0.1 },
            Manoeuvre::Fishhook {
                start_s: 0.5,
                rate_rad_s: 1.0,
                amplitude_rad: 0.1,
                reversal: Reversal::Dwell { dwell_s: 0.3 },
                hold_s: 1.0,
            },
        ] {
            let mm = m.mirrored();
            for t in [0.3, 0.7, 1.2, 1.9, 2.6] {
                assert_eq!(mm.road_wheel_angle_rad(t), -m.road_wheel_angle_rad(t));
            }
        }
    }
}
