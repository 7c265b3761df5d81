//! Sobol' indices from the outputs of a Saltelli design, computed as SALib 1.6
//! (`SALib.analyze.sobol.analyze`) computes them, so that the same outputs give the same
//! indices: the outputs are standardised, then
//! - S1 after Saltelli et al. (2010): mean(B·(AB_j − A)) / var(A ∪ B);
//! - ST after Jansen (1999): ½·mean((A − AB_j)²) / var(A ∪ B);
//! - S2 after Saltelli (2002): mean(BA_j·AB_k − A·B) / var(A ∪ B) − S1_j − S1_k;
//!
//! each with a bootstrap confidence half-width z·sd over resamples of the base points
//! (SALib's definition; the resamples here are seeded ChaCha8 streams, so the intervals
//! are reproducible but not SALib's own draws).

use super::rng::{Purpose, Stream};

/// How the confidence intervals are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Number of resamples (SALib's `num_resamples`).
    pub resamples: usize,
    /// Confidence level in (0, 1).
    pub confidence: f64,
    /// Seed of the resamples.
    pub seed: u64,
}

/// First- and total-order indices per parameter, and second-order ones per pair.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// First-order index of each parameter.
    pub s1: Vec<f64>,
    /// Its confidence half-width.
    pub s1_conf: Vec<f64>,
    /// Total-order index of each parameter.
    pub st: Vec<f64>,
    /// Its confidence half-width.
    pub st_conf: Vec<f64>,
    /// Second-order indices (j, k, S2_jk, half-width) for j < k, if asked.
    pub s2: Vec<(usize, usize, f64, f64)>,
}

/// The outputs split by block: A, B, and AB_j, BA_j per parameter.
struct Blocks {
    a: Vec<f64>,
    b: Vec<f64>,
    ab: Vec<Vec<f64>>,
    ba: Vec<Vec<f64>>,
}

impl Blocks {
    /// SALib's `separate_output_values`.
    fn split(y: &[f64], dims: usize, second_order: bool) -> Blocks {
        let step = if second_order { 2 * dims + 2 } else { dims + 2 };
        let col = |k: usize| y.iter().skip(k).step_by(step).copied().collect::<Vec<f64>>();
        Blocks {
            a: col(0),
            b: col(step - 1),
            ab: (0..dims).map(|j| col(j + 1)).collect(),
            ba: if second_order { (0..dims).map(|j| col(j + 1 + dims)).collect() } else { Vec::new() },
        }
    }

    /// The blocks at base points `rows` (a bootstrap resample).
    fn take(&self, rows: &[usize], into: &mut Blocks) {
        let pick = |src: &[f64], dst: &mut Vec<f64>| {
            dst.clear();
            dst.extend(rows.iter().map(|&i| src[i]));
        };
        pick(&self.a, &mut into.a);
        pick(&self.b, &mut into.b);
        for (s, d) in self.ab.iter().zip(into.ab.iter_mut()) {
            pick(s, d);
        }
        for (s, d) in self.ba.iter().zip(into.ba.iter_mut()) {
            pick(s, d);
        }
    }

    fn empty_like(&self) -> Blocks {
        Blocks {
            a: Vec::new(),
            b: Vec::new(),
            ab: vec![Vec::new(); self.ab.len()],
            ba: vec![Vec::new(); self.ba.len()],
        }
    }

    /// var(A ∪ B) (population variance, numpy's `np.var`), or `None` where A ∪ B is
    /// constant (SALib then reports 0).
    fn variance(&self) -> Option<f64> {
        let all = || self.a.iter().chain(&self.b).copied();
        let (lo, hi) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| (l.min(x), h.max(x)));
        if hi - lo <= f64::EPSILON {
            return None;
        }
        let n = (self.a.len() + self.b.len()) as f64;
        let mean = all().sum::<f64>() / n;
        let var = all().map(|x| (x - mean).abs().powi(2)).sum::<f64>() / n;
        (var > f64::EPSILON).then_some(var)
    }

    fn first(&self, j: usize, var: Option<f64>) -> f64 {
        let Some(var) = var else { return 0.0 };
        let n = self.a.len() as f64;
        let s: f64 = (0..self.a.len()).map(|i| self.b[i] * (self.ab[j][i] - self.a[i])).sum();
        s / n / var
    }

    fn total(&self, j: usize, var: Option<f64>) -> f64 {
        let Some(var) = var else { return 0.0 };
        let n = self.a.len() as f64;
        let s: f64 = (0..self.a.len()).map(|i| (self.a[i] - self.ab[j][i]).powi(2)).sum();
        0.5 * (s / n) / var
    }

    fn second(&self, j: usize, k: usize, var: Option<f64>) -> f64 {
        let Some(v) = var else { return 0.0 };
        let n = self.a.len() as f64;
        let s: f64 = (0..self.a.len()).map(|i| self.ba[j][i] * self.ab[k][i] - self.a[i] * self.b[i]).sum();
        s / n / v - self.first(j, var) - self.first(k, var)
    }

    /// Every index of these blocks: S1 and ST of each parameter, S2 of each pair.
    fn all(&self, second_order: bool) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let d = self.ab.len();
        let var = self.variance();
        let s1 = (0..d).map(|j| self.first(j, var)).collect();
        let st = (0..d).map(|j| self.total(j, var)).collect();
        let s2 =
            if second_order { pairs(d).map(|(j, k)| self.second(j, k, var)).collect() } else { Vec::new() };
        (s1, st, s2)
    }

    fn constant(&self) -> bool {
        let all = || self.a.iter().chain(&self.b).copied();
        all().fold(f64::NEG_INFINITY, f64::max) - all().fold(f64::INFINITY, f64::min) == 0.0
    }
}

/// The pairs j < k of `d` parameters, in SALib's order.
fn pairs(d: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..d).flat_map(move |j| (j + 1..d).map(move |k| (j, k)))
}

/// Sobol' indices of outputs `y` in the row order of a Saltelli design of `dims`
/// parameters. `Err` says why they cannot be computed (a length that does not fit the
/// design, a non-finite output, an output that does not vary).
pub fn indices(
    y: &[f64],
    dims: usize,
    second_order: bool,
    boot: Bootstrap,
) -> Result<SobolIndices, super::error::Error> {
    use super::error::Error;
    let step = if second_order { 2 * dims + 2 } else { dims + 2 };
    if dims == 0 || y.is_empty() || !y.len().is_multiple_of(step) {
        return Err(Error::SaltelliLength { outputs: y.len(), dims, step });
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::NotFinite { row: i, value: y[i] });
    }
    let y = standardised(y).ok_or(Error::Constant)?;
    let blocks = Blocks::split(&y, dims, second_order);
    let (s1, st, s2) = blocks.all(second_order);
    let (s1_conf, st_conf, s2_conf) = bootstrap(&blocks, second_order, boot);
    Ok(SobolIndices {
        s1,
        s1_conf,
        st,
        st_conf,
        s2: pairs(dims).zip(s2.into_iter().zip(s2_conf)).map(|((j, k), (s, c))| (j, k, s, c)).collect(),
    })
}

/// (y − mean)/sd with numpy's population sd, as SALib standardises; `None` if y is constant.
fn standardised(y: &[f64]) -> Option<Vec<f64>> {
    let (mean, sd) = (super::mean(y.iter().copied()), super::std(y, 0));
    (sd > 0.0).then(|| y.iter().map(|v| (v - mean) / sd).collect())
}

/// The confidence half-widths z·sd(ddof = 1) of every index over `boot.resamples`
/// resamples of the base points (with replacement).
fn bootstrap(blocks: &Blocks, second_order: bool, boot: Bootstrap) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = blocks.a.len();
    let d = blocks.ab.len();
    let mut rows = vec![0usize; n];
    let mut scratch = blocks.empty_like();
    let (mut s1, mut st, mut s2) = (vec![Vec::new(); d], vec![Vec::new(); d], vec![Vec::new(); d * d]);
    let mut varies = false;
    for r in 0..boot.resamples {
        let mut s = Stream::new(boot.seed, Purpose::Bootstrap, r as u64);
        rows.iter_mut().for_each(|i| *i = s.below(n as u64) as usize);
        blocks.take(&rows, &mut scratch);
        varies |= !scratch.constant();
        let (a, b, c) = scratch.all(second_order);
        for j in 0..d {
            s1[j].push(a[j]);
            st[j].push(b[j]);
        }
        for (p, v) in c.into_iter().enumerate() {
            s2[p].push(v);
        }
    }
    let z = super::z_of(boot.confidence);
    // SALib reports 0 where every resample is constant.
    let half = |v: &Vec<f64>| if varies { z * super::std(v, 1) } else { 0.0 };
    let pair_count = if second_order { d * (d - 1) / 2 } else { 0 };
    (
        s1.iter().map(half).collect(),
        st.iter().map(half).collect(),
        s2[..pair_count].iter().map(half).collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::design::{Design, Method};
    use crate::stats::distribution::Distribution;
    use std::f64::consts::PI;

    fn ishigami(x: &[f64]) -> f64 {
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    fn run(n: u64, second_order: bool) -> SobolIndices {
        let design = Design { method: Method::Saltelli { second_order }, n, dims: 3, seed: 42 };
        let dist = Distribution::Uniform { lo: -PI, hi: PI };
        let y: Vec<f64> = (0..design.len())
            .map(|i| {
                let mut u = [0.0; 3];
                design.point(i, &mut u);
                ishigami(&u.map(|x| dist.quantile(x)))
            })
            .collect();
        indices(&y, 3, second_order, Bootstrap { resamples: 1000, confidence: 0.95, seed: 1 }).unwrap()
    }

    #[test]
    fn ishigami_indices_hold_to_their_intervals_which_shrink_like_one_over_root_n() {
        let (s1, st) = ([0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]);
        let big = run(1 << 14, false);
        for j in 0..3 {
            assert!(
                (big.s1[j] - s1[j]).abs() <= big.s1_conf[j],
                "S1[{j}] = {} ± {}",
                big.s1[j],
                big.s1_conf[j]
            );
            assert!(
                (big.st[j] - st[j]).abs() <= big.st_conf[j],
                "ST[{j}] = {} ± {}",
                big.st[j],
                big.st_conf[j]
            );
        }
        // 16 times the points: intervals 4 times narrower (±35 %).
        let small = run(1 << 10, false);
        for j in 0..3 {
            for (s, b) in [(small.s1_conf[j], big.s1_conf[j]), (small.st_conf[j], big.st_conf[j])] {
                let ratio = s / b;
                assert!((2.6..5.4).contains(&ratio), "interval ratio {ratio} for parameter {j}");
            }
        }
    }

    #[test]
    fn ishigami_second_order_finds_the_x1_x3_interaction() {
        let r = run(1 << 12, true);
        // Analytic S2: only (1, 3) interacts, 0.2437 (= ST3).
        let s13 = r.s2.iter().find(|p| (p.0, p.1) == (0, 2)).unwrap();
        assert!((s13.2 - 0.2437).abs() < 2.0 * s13.3 + 0.02, "{s13:?}");
        for p in r.s2.iter().filter(|p| (p.0, p.1) != (0, 2)) {
            assert!(p.2.abs() < 2.0 * p.3 + 0.02, "{p:?}");
        }
    }

    #[test]
    fn outputs_that_do_not_fit_or_do_not_vary_are_refused() {
        let boot = Bootstrap { resamples: 10, confidence: 0.95, seed: 0 };
        assert!(indices(&[1.0; 7], 3, false, boot).unwrap_err().to_string().contains("do not fill"));
        assert!(indices(&[1.0; 10], 3, false, boot)
            .unwrap_err()
            .to_string()
            .contains("same for every sample"));
        let mut y = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        y[2] = f64::NAN;
        assert!(indices(&y, 3, false, boot).unwrap_err().to_string().contains("row 2"));
    }
}
