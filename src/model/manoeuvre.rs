//! Steering inputs: the road-wheel angle δ(t) a run is driven with (positive to the left).
//!
//! Every input is a pure function of time. Each also lists its *breakpoints* — the
//! instants where δ(t) has a kink — so the integrator can land a step exactly on them
//! instead of smearing the kink over a step (which would cost RK4 its order).
//!
//! The paper's three cases (its Figure 3) are presets of the ramp and sine inputs:
//! - case 1: ramp from 0 at t = 1.0 s to A at t = 2.0 s, then held;
//! - case 2: ramp from 0 at t = 1.5 s to A at t = 2.0 s, then held;
//! - case 3: one period of A·sin(2π·0.5·(t − 1)) for 1 ≤ t ≤ 3 s, 0 elsewhere.

use std::f64::consts::PI;
use std::sync::Arc;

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
}

/// Time/angle samples of a steering table: strictly increasing times, at least one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SteerTable {
    times_s: Arc<[f64]>,
    angles_rad: Arc<[f64]>,
}

/// Why a steering table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// No samples at all.
    #[error("the table has no samples")]
    Empty,
    /// Times must increase strictly; `row` is 1-based among the data rows.
    #[error("time {t_s} s at data row {row} is not greater than the previous time {prev_s} s (times must increase strictly)")]
    Unsorted {
        /// Data row (1-based) of the offending sample.
        row: usize,
        /// Its time (s).
        t_s: f64,
        /// The previous sample's time (s).
        prev_s: f64,
    },
    /// A time or angle is NaN or infinite.
    #[error("data row {row} holds a non-finite value")]
    NonFinite {
        /// Data row (1-based).
        row: usize,
    },
    /// Times and angles differ in length.
    #[error("{times} times but {angles} angles")]
    Length {
        /// Number of times.
        times: usize,
        /// Number of angles.
        angles: usize,
    },
}

impl SteerTable {
    /// Builds a table from times (s) and road-wheel angles (rad), checking them.
    pub fn new(times_s: Vec<f64>, angles_rad: Vec<f64>) -> Result<Self, TableError> {
        if times_s.len() != angles_rad.len() {
            return Err(TableError::Length { times: times_s.len(), angles: angles_rad.len() });
        }
        if times_s.is_empty() {
            return Err(TableError::Empty);
        }
        for (i, (&t, &a)) in times_s.iter().zip(&angles_rad).enumerate() {
            if !t.is_finite() || !a.is_finite() {
                return Err(TableError::NonFinite { row: i + 1 });
            }
            if i > 0 && t <= times_s[i - 1] {
                return Err(TableError::Unsorted { row: i + 1, t_s: t, prev_s: times_s[i - 1] });
            }
        }
        Ok(Self { times_s: times_s.into(), angles_rad: angles_rad.into() })
    }

    /// Sample times (s).
    pub fn times_s(&self) -> &[f64] {
        &self.times_s
    }

    /// Sample angles (rad).
    pub fn angles_rad(&self) -> &[f64] {
        &self.angles_rad
    }

    /// The same shape scaled so that its peak |δ| is `amplitude_rad`.
    pub fn scaled_to(&self, amplitude_rad: f64) -> Self {
        let peak = self.peak_rad();
        let k = if peak > 0.0 { amplitude_rad / peak } else { 0.0 };
        let angles: Vec<f64> = self.angles_rad.iter().map(|a| a * k).collect();
        Self { times_s: self.times_s.clone(), angles_rad: angles.into() }
    }

    /// Largest |δ| in the table (rad).
    pub fn peak_rad(&self) -> f64 {
        self.angles_rad.iter().fold(0.0, |m, a| m.max(a.abs()))
    }

    fn eval(&self, t: f64) -> f64 {
        let ts = &self.times_s;
        let n = ts.len();
        if t <= ts[0] {
            return self.angles_rad[0];
        }
        if t >= ts[n - 1] {
            return self.angles_rad[n - 1];
        }
        // First index with ts[i] > t; 1 ≤ i ≤ n − 1 here.
        let i = ts.partition_point(|&x| x <= t);
        let (t0, t1) = (ts[i - 1], ts[i]);
        let (a0, a1) = (self.angles_rad[i - 1], self.angles_rad[i]);
        a0 + (a1 - a0) * (t - t0) / (t1 - t0)
    }

    fn next_breakpoint(&self, t: f64) -> f64 {
        let i = self.times_s.partition_point(|&x| x <= t);
        self.times_s.get(i).copied().unwrap_or(f64::INFINITY)
    }
}

/// The presets' shapes, and a ramp/sine as such.
#[derive(Clone, Copy)]
enum Shape {
    Ramp { start: f64, duration: f64, a: f64 },
    Sine { start: f64, freq: f64, cycles: f64, a: f64 },
}

impl Shape {
    fn eval(self, t: f64) -> f64 {
        match self {
            Shape::Ramp { start, duration, a } => {
                if t <= start {
                    0.0
                } else if t >= start + duration {
                    a
                } else {
                    a * (t - start) / duration
                }
            }
            Shape::Sine { start, freq, cycles, a } => {
                let end = start + cycles / freq;
                if t <= start || t >= end {
                    0.0
                } else {
                    a * (2.0 * PI * freq * (t - start)).sin()
                }
            }
        }
    }

    fn breakpoints(self) -> [f64; 2] {
        match self {
            Shape::Ramp { start, duration, .. } => [start, start + duration],
            Shape::Sine { start, freq, cycles, .. } => [start, start + cycles / freq],
        }
    }
}

impl Manoeuvre {
    /// Short name of the kind, as written in sweep specs and output columns.
    pub fn kind(&self) -> &'static str {
        match self {
            Manoeuvre::Case1 { .. } => "case1",
            Manoeuvre::Case2 { .. } => "case2",
            Manoeuvre::Case3 { .. } => "case3",
            Manoeuvre::Ramp { .. } => "ramp",
            Manoeuvre::Sine { .. } => "sine",
            Manoeuvre::Table(_) => "table",
        }
    }

    fn shape(&self) -> Option<Shape> {
        Some(match *self {
            Manoeuvre::Case1 { amplitude_rad } => Shape::Ramp { start: 1.0, duration: 1.0, a: amplitude_rad },
            Manoeuvre::Case2 { amplitude_rad } => Shape::Ramp { start: 1.5, duration: 0.5, a: amplitude_rad },
            Manoeuvre::Case3 { amplitude_rad } => {
                Shape::Sine { start: 1.0, freq: 0.5, cycles: 1.0, a: amplitude_rad }
            }
            Manoeuvre::Ramp { start_s, duration_s, amplitude_rad } => {
                Shape::Ramp { start: start_s, duration: duration_s, a: amplitude_rad }
            }
            Manoeuvre::Sine { start_s, frequency_hz, cycles, amplitude_rad } => {
                Shape::Sine { start: start_s, freq: frequency_hz, cycles, a: amplitude_rad }
            }
            Manoeuvre::Table(_) => return None,
        })
    }

    /// Road-wheel angle δ (rad) at time `t_s`.
    #[inline]
    pub fn road_wheel_angle_rad(&self, t_s: f64) -> f64 {
        match self {
            Manoeuvre::Table(table) => table.eval(t_s),
            _ => self.shape().map_or(0.0, |s| s.eval(t_s)),
        }
    }

    /// The first kink of δ(t) strictly after `t_s` (s), or +∞.
    pub fn next_breakpoint(&self, t_s: f64) -> f64 {
        match self {
            Manoeuvre::Table(table) => table.next_breakpoint(t_s),
            _ => {
                let bps = self.shape().map_or([f64::INFINITY; 2], Shape::breakpoints);
                bps.into_iter().filter(|&b| b > t_s).fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// Peak |δ| of the input (rad): the amplitude for every kind.
    pub fn amplitude_rad(&self) -> f64 {
        match self {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad }
            | Manoeuvre::Ramp { amplitude_rad, .. }
            | Manoeuvre::Sine { amplitude_rad, .. } => amplitude_rad.abs(),
            Manoeuvre::Table(t) => t.peak_rad(),
        }
    }

    /// The amplitude with its sign: the first steer's direction (for a table, the sign
    /// of its largest sample).
    pub fn signed_amplitude_rad(&self) -> f64 {
        match self {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad }
            | Manoeuvre::Ramp { amplitude_rad, .. }
            | Manoeuvre::Sine { amplitude_rad, .. } => *amplitude_rad,
            Manoeuvre::Table(t) => {
                t.angles_rad.iter().fold(0.0, |m: f64, a| if a.abs() > m.abs() { *a } else { m })
            }
        }
    }

    /// The same manoeuvre with its amplitude replaced (tables are rescaled to that peak).
    pub fn with_amplitude_rad(&self, a: f64) -> Manoeuvre {
        let mut m = self.clone();
        match &mut m {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad }
            | Manoeuvre::Ramp { amplitude_rad, .. }
            | Manoeuvre::Sine { amplitude_rad, .. } => *amplitude_rad = a,
            Manoeuvre::Table(t) => *t = t.scaled_to(a),
        }
        m
    }

    /// Every number that defines the input, as bit patterns (for stable run ids).
    pub fn parameter_bits(&self, out: &mut Vec<u64>) {
        match self {
            Manoeuvre::Case1 { amplitude_rad }
            | Manoeuvre::Case2 { amplitude_rad }
            | Manoeuvre::Case3 { amplitude_rad } => out.push(amplitude_rad.to_bits()),
            Manoeuvre::Ramp { start_s, duration_s, amplitude_rad } => {
                out.extend([start_s, duration_s, amplitude_rad].map(|x| x.to_bits()))
            }
            Manoeuvre::Sine { start_s, frequency_hz, cycles, amplitude_rad } => {
                out.extend([start_s, frequency_hz, cycles, amplitude_rad].map(|x| x.to_bits()))
            }
            Manoeuvre::Table(t) => {
                out.push(t.times_s.len() as u64);
                out.extend(t.times_s.iter().chain(t.angles_rad.iter()).map(|x| x.to_bits()));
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
            Manoeuvre::Case1 { amplitude_rad } => Manoeuvre::Case1 { amplitude_rad: -amplitude_rad },
            Manoeuvre::Case2 { amplitude_rad } => Manoeuvre::Case2 { amplitude_rad: -amplitude_rad },
            Manoeuvre::Case3 { amplitude_rad } => Manoeuvre::Case3 { amplitude_rad: -amplitude_rad },
            Manoeuvre::Ramp { start_s, duration_s, amplitude_rad } => {
                Manoeuvre::Ramp { start_s: *start_s, duration_s: *duration_s, amplitude_rad: -amplitude_rad }
            }
            Manoeuvre::Sine { start_s, frequency_hz, cycles, amplitude_rad } => Manoeuvre::Sine {
                start_s: *start_s,
                frequency_hz: *frequency_hz,
                cycles: *cycles,
                amplitude_rad: -amplitude_rad,
            },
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
    fn table_interpolates_and_holds_ends() {
        let t = SteerTable::new(vec![1.0, 2.0, 4.0], vec![0.0, 0.2, -0.2]).unwrap();
        let m = Manoeuvre::Table(t);
        assert_eq!(m.road_wheel_angle_rad(0.0), 0.0);
        assert_relative_eq!(m.road_wheel_angle_rad(1.5), 0.1);
        assert_relative_eq!(m.road_wheel_angle_rad(3.0), 0.0, epsilon = 1e-15);
        assert_eq!(m.road_wheel_angle_rad(9.0), -0.2);
        assert_eq!(m.next_breakpoint(0.0), 1.0);
        assert_eq!(m.next_breakpoint(2.0), 4.0);
        assert_eq!(m.next_breakpoint(4.0), f64::INFINITY);
        assert_relative_eq!(m.amplitude_rad(), 0.2);
        let scaled = m.with_amplitude_rad(0.4);
        assert_relative_eq!(scaled.road_wheel_angle_rad(2.0), 0.4);
    }

    #[test]
    fn table_errors_are_specific() {
        assert_eq!(SteerTable::new(vec![], vec![]), Err(TableError::Empty));
        assert_eq!(
            SteerTable::new(vec![0.0, 1.0, 1.0], vec![0.0; 3]),
            Err(TableError::Unsorted { row: 3, t_s: 1.0, prev_s: 1.0 })
        );
        assert_eq!(SteerTable::new(vec![0.0, f64::NAN], vec![0.0; 2]), Err(TableError::NonFinite { row: 2 }));
    }

    #[test]
    fn mirror_negates_every_kind() {
        let table = SteerTable::new(vec![0.0, 1.0], vec![0.0, 0.3]).unwrap();
        for m in [
            Manoeuvre::Case1 { amplitude_rad: 0.1 },
            Manoeuvre::Case3 { amplitude_rad: 0.1 },
            Manoeuvre::Sine { start_s: 0.5, frequency_hz: 1.0, cycles: 2.0, amplitude_rad: 0.2 },
            Manoeuvre::Table(table),
        ] {
            let mm = m.mirrored();
            for t in [0.3, 0.7, 1.2, 1.9, 2.6] {
                assert_eq!(mm.road_wheel_angle_rad(t), -m.road_wheel_angle_rad(t));
            }
        }
    }
}
