//! Morris screening: the elementary effects of each parameter along r trajectories, and
//! their statistics μ, μ* and σ, as SALib 1.6 (`SALib.analyze.morris.analyze`, unscaled)
//! defines them. An effect is the change of the output per step Δ of the unit-scaled
//! parameter: (y(x_j high) − y(x_j low)) / Δ.

use super::design::{morris_delta, Design, Method};
use super::rng::{Purpose, Stream};
use super::sobol::Bootstrap;

/// Morris statistics per parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisIndices {
    /// Mean elementary effect.
    pub mu: Vec<f64>,
    /// Mean absolute elementary effect.
    pub mu_star: Vec<f64>,
    /// Standard deviation of the effects (ddof = 1).
    pub sigma: Vec<f64>,
    /// Bootstrap confidence half-width of μ*.
    pub mu_star_conf: Vec<f64>,
}

/// The Morris statistics of outputs `y` in the row order of `design` (a Morris design).
pub fn indices(design: &Design, y: &[f64], boot: Bootstrap) -> Result<MorrisIndices, super::error::Error> {
    use super::error::Error;
    let Method::Morris { levels } = design.method else {
        return Err(Error::NotMorris(design.method.name()));
    };
    if y.len() as u64 != design.len() {
        return Err(Error::MorrisLength { outputs: y.len(), rows: design.len() });
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::NotFinite { row: i, value: y[i] });
    }
    let effects = effects(design, y, morris_delta(levels));
    let z = super::z_of(boot.confidence);
    let r = design.n as usize;
    let mut out = MorrisIndices { mu: vec![], mu_star: vec![], sigma: vec![], mu_star_conf: vec![] };
    for (j, ee) in effects.iter().enumerate() {
        out.mu.push(super::mean(ee.iter().copied()));
        out.mu_star.push(super::mean(ee.iter().map(|e| e.abs())));
        out.sigma.push(super::std(ee, 1));
        let resampled: Vec<f64> = (0..boot.resamples)
            .map(|k| {
                let mut s = Stream::new(boot.seed ^ ((j as u64) << 32), Purpose::Bootstrap, k as u64);
                (0..r).map(|_| ee[s.below(r as u64) as usize].abs()).sum::<f64>() / r as f64
            })
            .collect();
        out.mu_star_conf.push(z * super::std(&resampled, 1));
    }
    Ok(out)
}

/// The elementary effects, per parameter, one per trajectory.
fn effects(design: &Design, y: &[f64], delta: f64) -> Vec<Vec<f64>> {
    let d = design.dims;
    let mut ee = vec![Vec::with_capacity(design.n as usize); d];
    let (mut x0, mut x1) = (vec![0.0; d], vec![0.0; d]);
    for t in 0..design.n {
        let first = t * (d as u64 + 1);
        for step in 0..d as u64 {
            design.point(first + step, &mut x0);
            design.point(first + step + 1, &mut x1);
            let j = (0..d).find(|&k| x0[k] != x1[k]).expect("each step moves one coordinate");
            let (y0, y1) = (y[(first + step) as usize], y[(first + step + 1) as usize]);
            let rise = if x1[j] > x0[j] { y1 - y0 } else { y0 - y1 };
            ee[j].push(rise / delta);
        }
    }
    ee
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_model_has_its_slopes_as_effects_and_no_spread() {
        // y = 3 x1 − 2 x2 + 0 x3 on the unit cube: each effect is the slope.
        let design = Design { method: Method::Morris { levels: 4 }, n: 30, dims: 3, seed: 5 };
        let y: Vec<f64> = (0..design.len())
            .map(|i| {
                let mut x = [0.0; 3];
                design.point(i, &mut x);
                3.0 * x[0] - 2.0 * x[1]
            })
            .collect();
        let m = indices(&design, &y, Bootstrap { resamples: 100, confidence: 0.95, seed: 0 }).unwrap();
        for (j, slope) in [3.0, -2.0, 0.0].into_iter().enumerate() {
            assert!((m.mu[j] - slope).abs() < 1e-12);
            assert!((m.mu_star[j] - f64::abs(slope)).abs() < 1e-12);
            assert!(m.sigma[j] < 1e-12);
            assert!(m.mu_star_conf[j] < 1e-12);
        }
    }

    #[test]
    fn interactions_show_as_spread() {
        let design = Design { method: Method::Morris { levels: 6 }, n: 40, dims: 2, seed: 9 };
        let y: Vec<f64> = (0..design.len())
            .map(|i| {
                let mut x = [0.0; 2];
                design.point(i, &mut x);
                x[0] * x[1]
            })
            .collect();
        let m = indices(&design, &y, Bootstrap { resamples: 100, confidence: 0.95, seed: 0 }).unwrap();
        assert!(m.sigma[0] > 0.1 && m.sigma[1] > 0.1, "{m:?}");
    }
}
