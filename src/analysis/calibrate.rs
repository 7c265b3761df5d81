//! Calibration: the value of one parameter that makes a run's metric hit a target.
//!
//! A pure root finder over any metric function: bracket the target (scanning the range if
//! its ends do not), then the Illinois variant of regula falsi with a bisection safeguard,
//! until the bracket is narrower than the tolerance. Deterministic: the same inputs give
//! the same sequence of evaluations.

pub use super::threshold::Status;
use serde::Serialize;

/// A calibrated value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Calibration {
    /// The parameter value found.
    pub value: f64,
    /// The metric there.
    pub metric_value: f64,
    /// The final bracket [lo, hi] around the target.
    pub bracket: [f64; 2],
    /// Metric evaluations (simulations) spent.
    pub evaluations: u32,
}

/// How a calibration that found no value ended: [`Status::NotReached`] when the target
/// lies outside the metric's range, [`Status::Failed`] when a run failed; with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct Unmet {
    /// How it ended (never [`Status::Found`]).
    pub status: Status,
    /// Why, in words.
    pub message: String,
}

impl Unmet {
    /// A calibration whose run failed.
    pub fn failed(message: impl Into<String>) -> Self {
        Self { status: Status::Failed, message: message.into() }
    }
}

impl<E: std::fmt::Display> From<CalibrateError<E>> for Unmet {
    fn from(e: CalibrateError<E>) -> Self {
        let status = match e {
            CalibrateError::NotBracketed { .. } => Status::NotReached,
            _ => Status::Failed,
        };
        Self { status, message: e.to_string() }
    }
}

/// Why a calibration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrateError<E> {
    /// The target lies outside every metric value seen across the range.
    #[error("target {target} is not reached in [{lo}, {hi}]: the metric ranges over [{min}, {max}] there")]
    NotBracketed {
        /// Target.
        target: f64,
        /// Range start.
        lo: f64,
        /// Range end.
        hi: f64,
        /// Smallest metric value seen.
        min: f64,
        /// Largest metric value seen.
        max: f64,
    },
    /// The range or tolerance is unusable.
    #[error("invalid calibration setting: {0}")]
    Setting(String),
    /// An evaluation failed.
    #[error("evaluation at {at} failed: {source}")]
    Eval {
        /// Parameter value.
        at: f64,
        /// The cause.
        source: E,
    },
}

/// Points of the coarse scan when the range's ends do not bracket the target.
pub const DEFAULT_SCAN_POINTS: usize = 16;

/// Finds x in [`lo`, `hi`] with `metric(x) = target` to within `tolerance` in x.
pub fn calibrate<E>(
    mut metric: impl FnMut(f64) -> Result<f64, E>,
    target: f64,
    lo: f64,
    hi: f64,
    tolerance: f64,
) -> Result<Calibration, CalibrateError<E>> {
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(CalibrateError::Setting(format!("range [{lo}, {hi}] must have lo < hi")));
    }
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(CalibrateError::Setting(format!("tolerance {tolerance} must be > 0")));
    }
    let mut evaluations = 0u32;
    let mut eval = |x: f64| {
        evaluations += 1;
        metric(x).map(|m| m - target).map_err(|source| CalibrateError::Eval { at: x, source })
    };
    let start = bracket(&mut eval, target, lo, hi)?;
    let [(a, fa), (b, fb)] = illinois(&mut eval, start, tolerance)?;
    // The bracket end closest to the target, evaluated afresh (Illinois scales f values).
    let x = if fa.abs() <= fb.abs() { a } else { b };
    let fx = eval(x)?;
    Ok(Calibration { value: x, metric_value: fx + target, bracket: [a, b], evaluations })
}

/// Two points (x, f(x) − target) whose values differ in sign or are zero.
type Bracket = [(f64, f64); 2];

/// The range's ends if they bracket the target, else the first sign change of a
/// uniform scan; `NotBracketed`, with the metric's range seen, if there is none.
fn bracket<E>(
    eval: &mut impl FnMut(f64) -> Result<f64, CalibrateError<E>>,
    target: f64,
    lo: f64,
    hi: f64,
) -> Result<Bracket, CalibrateError<E>> {
    let (fa, fb) = (eval(lo)?, eval(hi)?);
    if fa.signum() != fb.signum() || fa == 0.0 || fb == 0.0 {
        return Ok([(lo, fa), (hi, fb)]);
    }
    let (mut min, mut max) = (fa.min(fb), fa.max(fb));
    let (mut xp, mut fp) = (lo, fa);
    for i in 1..DEFAULT_SCAN_POINTS {
        let x = lo + (hi - lo) * i as f64 / DEFAULT_SCAN_POINTS as f64;
        let fx = eval(x)?;
        min = min.min(fx);
        max = max.max(fx);
        if fx.signum() != fp.signum() || fx == 0.0 {
            return Ok([(xp, fp), (x, fx)]);
        }
        (xp, fp) = (x, fx);
    }
    Err(CalibrateError::NotBracketed { target, lo, hi, min: min + target, max: max + target })
}

/// Illinois regula falsi iterations with a bisection safeguard, until the bracket is
/// narrower than `tolerance` or an end hits the target.
fn illinois<E>(
    eval: &mut impl FnMut(f64) -> Result<f64, CalibrateError<E>>,
    [(mut a, mut fa), (mut b, mut fb)]: Bracket,
    tolerance: f64,
) -> Result<Bracket, CalibrateError<E>> {
    let mut side = 0i8;
    while b - a > tolerance && fa != 0.0 && fb != 0.0 {
        let width = b - a;
        let mut x = (a * fb - b * fa) / (fb - fa);
        if !(x > a && x < b) {
            x = 0.5 * (a + b);
        }
        let fx = eval(x)?;
        if fx == 0.0 {
            return Ok([(x, fx), (x, fx)]);
        }
        if fx.signum() == fa.signum() {
            (a, fa) = (x, fx);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (x, fx);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        if b - a > 0.5 * width {
            // Slow progress: bisect once.
            let m = 0.5 * (a + b);
            let fm = eval(m)?;
            if fm.signum() == fa.signum() {
                (a, fa) = (m, fm);
            } else {
                (b, fb) = (m, fm);
            }
            side = 0;
        }
    }
    Ok([(a, fa), (b, fb)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_smooth_monotone_metric() {
        let c = calibrate(|x: f64| Ok::<_, &str>(x.powi(3)), 8.0, 0.0, 10.0, 1e-9).unwrap();
        assert!((c.value - 2.0).abs() < 1e-8, "{c:?}");
        assert!((c.metric_value - 8.0).abs() < 1e-6);
        assert!(c.evaluations < 60);
    }

    #[test]
    fn scans_when_ends_do_not_bracket() {
        // Peaks in the middle: the ends are both below the target.
        let c = calibrate(|x: f64| Ok::<_, &str>(1.0 - (x - 5.0).powi(2)), 0.5, 0.0, 10.0, 1e-9).unwrap();
        assert!((c.value - (5.0 - 0.5_f64.sqrt())).abs() < 1e-8, "{c:?}");
    }

    #[test]
    fn reports_an_unreachable_target() {
        let e = calibrate(|x: f64| Ok::<_, &str>(x), 20.0, 0.0, 10.0, 1e-6).unwrap_err();
        assert!(matches!(e, CalibrateError::NotBracketed { .. }));
        assert!(e.to_string().contains("not reached in [0, 10]"), "{e}");
    }

    #[test]
    fn passes_evaluation_errors_through() {
        let e = calibrate(|_| Err::<f64, _>("boom"), 1.0, 0.0, 1.0, 1e-3).unwrap_err();
        assert_eq!(e, CalibrateError::Eval { at: 0.0, source: "boom" });
    }
}
