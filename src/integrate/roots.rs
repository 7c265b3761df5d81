//! Locating the first zero crossing of a scalar function on an interval, as the event
//! and peak finders need it on a step's dense output.

/// Samples taken across the interval before bisecting, so that a function that crosses
/// and comes back inside one step is still caught.
const SAMPLES: usize = 4;

/// The first point in `(lo, hi]` where `g` changes between `≤ 0` and `> 0`, to within
/// about 1e-12 relative in time, and whether it rose (`≤ 0` → `> 0`).
pub fn first_crossing(g: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<(f64, bool)> {
    let mut a = lo;
    let mut ga = g(lo) > 0.0;
    for i in 1..=SAMPLES {
        let b = if i == SAMPLES { hi } else { lo + (hi - lo) * (i as f64) / (SAMPLES as f64) };
        let gb = g(b) > 0.0;
        if gb != ga {
            return Some((bisect(g, a, b, ga), !ga));
        }
        a = b;
        ga = gb;
    }
    None
}

/// Bisection on a bracket whose left end has sign `left_positive`.
fn bisect(g: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, left_positive: bool) -> f64 {
    let tol = 1e-13 * a.abs().max(b.abs()).max(1.0);
    while b - a > tol {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            break;
        }
        if (g(m) > 0.0) == left_positive {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_first_of_several_roots() {
        let (t, rising) = first_crossing(&|t: f64| (t - 0.3) * (t - 0.7), 0.0, 1.0).unwrap();
        assert!((t - 0.3).abs() < 1e-12);
        assert!(!rising);
    }

    #[test]
    fn catches_a_dip_between_the_ends() {
        // Positive at both ends, negative in (0.4, 0.6).
        let (t, rising) = first_crossing(&|t: f64| (t - 0.5).powi(2) - 0.01, 0.0, 1.0).unwrap();
        assert!((t - 0.4).abs() < 1e-12);
        assert!(!rising);
    }

    #[test]
    fn none_without_a_crossing() {
        assert!(first_crossing(&|t: f64| t + 1.0, 0.0, 1.0).is_none());
    }
}
