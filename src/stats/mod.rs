//! Sampling designs and sensitivity estimators: pure numerics on the unit cube, with no
//! I/O and nothing from the rest of the crate.
//!
//! - [`design`]: where sample point `i` of a design lies, as a pure function of the
//!   design and `i` (Saltelli, scrambled Sobol', Latin hypercube, random, Morris);
//! - [`distribution`]: unit coordinates to parameter values (uniform, truncated normal);
//! - [`rng`]: counter-based random streams (ChaCha8), one per row or resample;
//! - [`sobol`]: Sobol' indices from a Saltelli design, as SALib computes them;
//! - [`morris`]: elementary effects of a Morris design;
//! - [`error`]: why indices cannot be computed from the outputs given.

pub mod design;
pub mod distribution;
pub mod error;
pub mod morris;
pub mod rng;
pub mod sobol;

/// The standard normal quantile that a two-sided interval of `confidence` (0 < c < 1)
/// spans on each side: 1.959964 for 0.95 (what SALib takes from `scipy.stats.norm.ppf`).
pub fn z_of(confidence: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().inverse_cdf(0.5 + confidence / 2.0)
}

/// Mean of `xs` (0 for none).
pub(crate) fn mean(xs: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = xs.len();
    if n == 0 {
        return 0.0;
    }
    xs.sum::<f64>() / n as f64
}

/// Standard deviation of `xs` with `ddof` degrees of freedom removed (numpy's `std`).
pub(crate) fn std(xs: &[f64], ddof: usize) -> f64 {
    if xs.len() <= ddof {
        return f64::NAN;
    }
    let m = mean(xs.iter().copied());
    (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (xs.len() - ddof) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    #[test]
    fn z_is_the_normal_quantile() {
        assert!((super::z_of(0.95) - 1.959963984540054).abs() < 1e-14);
        assert!((super::z_of(0.9) - 1.6448536269514722).abs() < 1e-14);
    }

    #[test]
    fn std_follows_numpy() {
        assert_eq!(super::std(&[1.0, 2.0, 3.0, 4.0], 0), 1.25f64.sqrt());
        assert!((super::std(&[1.0, 2.0, 3.0, 4.0], 1) - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}
