//! From a unit coordinate u ∈ [0, 1] to a parameter value: uniform on [lo, hi], or
//! normal (mean, sd), truncated to [lo, hi] where bounds are given, by the inverse CDF
//! (so a stratified or low-discrepancy design stays stratified in the parameter).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

/// A parameter's distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "distribution", rename_all = "snake_case")]
pub enum Distribution {
    /// Uniform on [lo, hi].
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal, optionally truncated to [lo, hi].
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower truncation bound.
        lo: Option<f64>,
        /// Upper truncation bound.
        hi: Option<f64>,
    },
}

impl Distribution {
    /// The value at unit coordinate `u`: lo at 0 and hi at 1 exactly where bounded;
    /// `u·(hi − lo) + lo` in between for a uniform (SALib's scaling, bit for bit).
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Distribution::Uniform { lo, hi } => match u {
                0.0 => lo,
                1.0 => hi,
                _ => u * (hi - lo) + lo,
            },
            Distribution::Normal { mean, sd, lo, hi } => {
                let n = Normal::standard();
                let (a, b) =
                    (lo.map_or(0.0, |l| n.cdf((l - mean) / sd)), hi.map_or(1.0, |h| n.cdf((h - mean) / sd)));
                match (u, lo, hi) {
                    (0.0, Some(l), _) => return l,
                    (1.0, _, Some(h)) => return h,
                    _ => {}
                }
                // Kept inside the open interval, so an unbounded tail stays finite.
                let p = (a + u * (b - a)).clamp(f64::MIN_POSITIVE, 1.0 - f64::EPSILON / 2.0);
                let x = mean + sd * n.inverse_cdf(p);
                x.clamp(lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY))
            }
        }
    }

    /// The range the values fall in (infinite for an unbounded normal).
    pub fn bounds(&self) -> (f64, f64) {
        match *self {
            Distribution::Uniform { lo, hi } => (lo, hi),
            Distribution::Normal { lo, hi, .. } => {
                (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_scales_as_salib_does() {
        let d = Distribution::Uniform { lo: 0.45, hi: 0.85 };
        assert_eq!(d.quantile(0.0), 0.45);
        assert_eq!(d.quantile(1.0), 0.85);
        assert_eq!(d.quantile(0.3), 0.3 * (0.85 - 0.45) + 0.45);
    }

    #[test]
    fn a_truncated_normal_stays_in_its_bounds_and_keeps_its_median() {
        let d = Distribution::Normal { mean: 1.0, sd: 0.1, lo: Some(0.9), hi: Some(1.3) };
        assert_eq!(d.quantile(0.0), 0.9);
        assert_eq!(d.quantile(1.0), 1.3);
        for i in 1..100 {
            let x = d.quantile(i as f64 / 100.0);
            assert!((0.9..=1.3).contains(&x));
        }
        let sym = Distribution::Normal { mean: 1.0, sd: 0.1, lo: None, hi: None };
        assert!((sym.quantile(0.5) - 1.0).abs() < 1e-15);
        assert!((sym.quantile(0.975) - (1.0 + 0.1 * 1.959963984540054)).abs() < 1e-12);
        assert!(sym.quantile(0.0).is_finite());
    }
}
