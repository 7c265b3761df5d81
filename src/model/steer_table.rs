//! A steering table: time/angle samples interpolated linearly, the end values held.

use std::sync::Arc;

/// Time/angle samples of a steering table: strictly increasing times, at least one sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SteerTable {
    pub(crate) times_s: Arc<[f64]>,
    pub(crate) angles_rad: Arc<[f64]>,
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

    /// δ (rad) at `t` (s): linear between samples, the end values held outside.
    pub fn eval(&self, t: f64) -> f64 {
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

    /// The first sample time strictly after `t` (s), or +∞.
    pub fn next_breakpoint(&self, t: f64) -> f64 {
        let i = self.times_s.partition_point(|&x| x <= t);
        self.times_s.get(i).copied().unwrap_or(f64::INFINITY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::manoeuvre::Manoeuvre;
    use approx::assert_relative_eq;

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
}
