//! Locating the first zero crossing of a scalar function on an interval, as the event
//! and peak finders need it on a step's dense output.

/// Samples taken across the interval before refining, so that a function that crosses
/// and comes back inside one step is still caught.
const SAMPLES: usize = 4;

/// The first point in `(lo, hi]` where `g` changes between `≤ 0` and `> 0`, to within
/// about 1e-12 relative in time, and whether it rose (`≤ 0` → `> 0`).
pub fn first_crossing(g: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> Option<(f64, bool)> {
    let mut a = lo;
    let mut ga = g(lo);
    for i in 1..=SAMPLES {
        let b = if i == SAMPLES { hi } else { lo + (hi - lo) * (i as f64) / (SAMPLES as f64) };
        let gb = g(b);
        if (gb > 0.0) != (ga > 0.0) {
            return Some((refine(g, a, ga, b, gb), ga <= 0.0));
        }
        a = b;
        ga = gb;
    }
    None
}

/// Illinois regula falsi on a bracket [a, b] with g(a), g(b) of opposite sides of zero,
/// falling back to bisection when it stalls: superlinear, and never leaves the bracket.
fn refine(g: &impl Fn(f64) -> f64, mut a: f64, mut ga: f64, mut b: f64, mut gb: f64) -> f64 {
    let tol = 1e-12 * a.abs().max(b.abs()).max(1.0);
    let a_side = ga > 0.0;
    let mut last = 0i8;
    for _ in 0..100 {
        if b - a <= tol {
            break;
        }
        let width = b - a;
        let mut m = if ga != gb { (a * gb - b * ga) / (gb - ga) } else { 0.5 * (a + b) };
        if !(m > a && m < b) {
            m = 0.5 * (a + b);
        }
        let gm = g(m);
        if (gm > 0.0) == a_side {
            a = m;
            ga = gm;
            if last == -1 {
                gb *= 0.5;
            }
            last = -1;
        } else {
            b = m;
            gb = gm;
            if last == 1 {
                ga *= 0.5;
            }
            last = 1;
        }
        if b - a > 0.5 * width {
            // Slow progress: bisect once.
            let m = 0.5 * (a + b);
            let gm = g(m);
            if (gm > 0.0) == a_side {
                (a, ga) = (m, gm);
            } else {
                (b, gb) = (m, gm);
            }
            last = 0;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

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

    #[test]
    fn converges_in_few_evaluations() {
        let n = Cell::new(0);
        let (t, rising) = first_crossing(
            &|t: f64| {
                n.set(n.get() + 1);
                (3.0 * t).tanh() - 0.2
            },
            0.0,
            1.0,
        )
        .unwrap();
        assert!((t - 0.2f64.atanh() / 3.0).abs() < 1e-12);
        assert!(rising);
        assert!(n.get() < 20, "{} evaluations", n.get());
    }
}
