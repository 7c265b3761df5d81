//! Sampling designs on the unit cube. Row `i` of a design is a pure function of the
//! design (method, base points, dimensions, seed) and `i`, so shards, resume and merge need
//! no stored state, and thread or shard count cannot change a value.
//!
//! - **Saltelli** (for Sobol' indices): base points `A` and `B` from one scrambled Sobol'
//!   sequence of 2·D dimensions (A the first D, B the next D). Rows in SALib's order: for
//!   each base point, `A`, then `AB_1 … AB_D` (A with column j from B), then
//!   `BA_1 … BA_D` with second order (B with column j from A), then `B`.
//! - **Sobol'**: the scrambled Sobol' points themselves.
//! - **LHS**: Latin hypercube; in each dimension the n rows fall one in each of n equal
//!   strata (a seeded permutation per dimension), jittered inside the stratum.
//! - **Random**: independent uniform coordinates.
//! - **Morris**: r trajectories of D + 1 points on a p-level grid, each step moving one
//!   coordinate by Δ = p / (2(p − 1)) (Morris 1991, as SALib samples it).
//!
//! Sobol' points come from `sobol_burley` (Joe–Kuo direction numbers, Owen scrambling by
//! Burley's hash, seeded), which supports 2¹⁶ points of up to 256 dimensions.

use super::rng::{Purpose, Stream};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Most base points of a Sobol' or Saltelli design (`sobol_burley`'s sequence length).
pub const MAX_SOBOL_POINTS: u64 = 1 << 16;

/// Most dimensions of a Sobol' design (Saltelli uses two per parameter).
pub const MAX_SOBOL_DIMS: usize = sobol_burley::NUM_DIMENSIONS as usize;

/// How the points are placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Method {
    /// Saltelli's cross-sampled design for Sobol' indices.
    Saltelli {
        /// Also the `BA_j` blocks, for second-order indices.
        second_order: bool,
    },
    /// Scrambled Sobol' points.
    Sobol,
    /// A Latin hypercube.
    Lhs,
    /// Independent uniform points.
    Random,
    /// Morris trajectories.
    Morris {
        /// Grid levels p (even, ≥ 2).
        levels: u32,
    },
}

impl Method {
    /// The method's name as written in a spec.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Saltelli { .. } => "saltelli",
            Method::Sobol => "sobol",
            Method::Lhs => "lhs",
            Method::Random => "random",
            Method::Morris { .. } => "morris",
        }
    }
}

/// Which block of a Saltelli design a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// The base point from A.
    A,
    /// A with column j (0-based) taken from B.
    AB(usize),
    /// B with column j (0-based) taken from A.
    BA(usize),
    /// The base point from B.
    B,
}

impl fmt::Display for Block {
    /// `A`, `B`, `AB_3`, `BA_1` (parameters numbered from 1, as SALib's papers do).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Block::A => f.write_str("A"),
            Block::B => f.write_str("B"),
            Block::AB(j) => write!(f, "AB_{}", j + 1),
            Block::BA(j) => write!(f, "BA_{}", j + 1),
        }
    }
}

/// A design: method, base points n (trajectories for Morris), dimensions and seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// How the points are placed.
    #[serde(flatten)]
    pub method: Method,
    /// Base points (Saltelli, Sobol', LHS, random) or trajectories (Morris).
    pub n: u64,
    /// Dimensions D (parameters).
    pub dims: usize,
    /// Seed of the scrambling, permutations and random numbers.
    pub seed: u32,
}

impl Design {
    /// Rows per base point: D + 2 (Saltelli), 2D + 2 (with second order), D + 1 (Morris), else 1.
    pub fn rows_per_point(&self) -> u64 {
        let d = self.dims as u64;
        match self.method {
            Method::Saltelli { second_order: false } => d + 2,
            Method::Saltelli { second_order: true } => 2 * d + 2,
            Method::Morris { .. } => d + 1,
            _ => 1,
        }
    }

    /// Number of rows.
    pub fn len(&self) -> u64 {
        self.n.saturating_mul(self.rows_per_point())
    }

    /// Whether the design has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Why the design cannot be built, if it cannot: each problem with the key it is about.
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        let d = self.dims;
        if d == 0 {
            out.push(("param", "a sample needs at least one `[[sample.param]]`".to_string()));
        }
        match self.method {
            Method::Sobol | Method::Saltelli { .. } => {
                if !self.n.is_power_of_two() || self.n > MAX_SOBOL_POINTS {
                    out.push((
                        "n",
                        format!(
                            "{} is not allowed for method {}: allowed is a power of 2 from 1 to {MAX_SOBOL_POINTS} (a Sobol' sequence is balanced only in blocks of 2^k)",
                            self.n,
                            self.method.name()
                        ),
                    ));
                }
                let used = if matches!(self.method, Method::Sobol) { d } else { 2 * d };
                if used > MAX_SOBOL_DIMS {
                    out.push(("param", format!("{d} parameters need {used} Sobol' dimensions; at most {MAX_SOBOL_DIMS} are available")));
                }
            }
            Method::Morris { levels } => {
                if levels < 2 || !levels.is_multiple_of(2) || levels > 1000 {
                    out.push((
                        "levels",
                        format!("{levels} is out of range: allowed is an even number from 2 to 1000"),
                    ));
                }
                if self.n < 2 {
                    out.push((
                        "n",
                        format!("{} is out of range: Morris needs at least 2 trajectories", self.n),
                    ));
                }
            }
            Method::Lhs | Method::Random => {
                if self.n == 0 || self.n > u32::MAX as u64 {
                    out.push(("n", format!("{} is out of range: allowed is 1 to {}", self.n, u32::MAX)));
                }
            }
        }
        out
    }

    /// The unit coordinates of row `index` (< `len()`) into `out` (length D), and its
    /// Saltelli block.
    pub fn point(&self, index: u64, out: &mut [f64]) -> Option<Block> {
        debug_assert_eq!(out.len(), self.dims);
        match self.method {
            Method::Saltelli { second_order } => Some(self.saltelli(index, second_order, out)),
            Method::Sobol => {
                for (d, x) in out.iter_mut().enumerate() {
                    *x = self.sobol(index, d);
                }
                None
            }
            Method::Lhs => {
                let mut jitter = Stream::new(self.seed as u64, Purpose::Jitter, index);
                for (d, x) in out.iter_mut().enumerate() {
                    let stratum = permute(index as u32, self.n as u32, strata_key(self.seed, d));
                    *x = (stratum as f64 + jitter.uniform()) / self.n as f64;
                }
                None
            }
            Method::Random => {
                let mut s = Stream::new(self.seed as u64, Purpose::Random, index);
                out.iter_mut().for_each(|x| *x = s.uniform());
                None
            }
            Method::Morris { levels } => {
                let per = self.dims as u64 + 1;
                Trajectory::new(self.seed, index / per, self.dims, levels).point((index % per) as usize, out);
                None
            }
        }
    }

    /// Dimension `d` of Sobol' point `i` (Owen-scrambled, seeded), widened to f64.
    fn sobol(&self, i: u64, d: usize) -> f64 {
        sobol_burley::sample(i as u32, d as u32, self.seed) as f64
    }

    fn saltelli(&self, index: u64, second_order: bool, out: &mut [f64]) -> Block {
        let d = self.dims;
        let step = self.rows_per_point();
        let (base, pos) = (index / step, (index % step) as usize);
        let block = match pos {
            0 => Block::A,
            p if p == step as usize - 1 => Block::B,
            p if p <= d => Block::AB(p - 1),
            p => {
                debug_assert!(second_order);
                Block::BA(p - 1 - d)
            }
        };
        for (j, x) in out.iter_mut().enumerate() {
            let from_b = match block {
                Block::A => false,
                Block::B => true,
                Block::AB(k) => j == k,
                Block::BA(k) => j != k,
            };
            *x = self.sobol(base, if from_b { d + j } else { j });
        }
        block
    }
}

/// The key of dimension `d`'s stratum permutation.
fn strata_key(seed: u32, d: usize) -> u32 {
    Stream::new(seed as u64, Purpose::Strata, d as u64).bits32()
}

/// A bijection of 0..l keyed by `p`: Kensler's hash-based permutation with cycle walking
/// ("Correlated Multi-Jittered Sampling", Pixar Technical Memo 13-01, 2013). Each index
/// maps to its own stratum without storing a permutation.
pub fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    let mut w = l.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    ((i as u64 + p as u64) % l as u64) as u32
}

/// One Morris trajectory: per dimension a lower grid level, a direction, and the step at
/// which it moves.
struct Trajectory {
    levels: u32,
    /// Lower level index k (the coordinate is k/(p−1) or (k + p/2)/(p−1)).
    lower: Vec<u32>,
    /// Whether the coordinate starts low and moves up.
    up: Vec<bool>,
    /// The step (0-based) at which each dimension moves.
    rank: Vec<usize>,
}

impl Trajectory {
    fn new(seed: u32, t: u64, dims: usize, levels: u32) -> Self {
        let mut s = Stream::new(seed as u64, Purpose::Trajectory, t);
        let lower = (0..dims).map(|_| s.below(levels as u64 / 2) as u32).collect();
        let up = (0..dims).map(|_| s.below(2) == 1).collect();
        // A uniformly random order of the dimensions (Fisher–Yates).
        let mut order: Vec<usize> = (0..dims).collect();
        for i in (1..dims).rev() {
            order.swap(i, s.below(i as u64 + 1) as usize);
        }
        let mut rank = vec![0; dims];
        for (step, &d) in order.iter().enumerate() {
            rank[d] = step;
        }
        Trajectory { levels, lower, up, rank }
    }

    /// Point j (0..=D) of the trajectory: after j steps.
    fn point(&self, j: usize, out: &mut [f64]) {
        let last = (self.levels - 1) as f64;
        for (d, x) in out.iter_mut().enumerate() {
            let moved = j > self.rank[d];
            let high = moved == self.up[d];
            let level = self.lower[d] + if high { self.levels / 2 } else { 0 };
            *x = level as f64 / last;
        }
    }
}

/// Δ of a Morris design with `levels` levels: p / (2(p − 1)), as SALib computes it.
pub fn morris_delta(levels: u32) -> f64 {
    levels as f64 / (2.0 * (levels as f64 - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(d: &Design) -> Vec<Vec<f64>> {
        (0..d.len())
            .map(|i| {
                let mut x = vec![0.0; d.dims];
                d.point(i, &mut x);
                x
            })
            .collect()
    }

    #[test]
    fn saltelli_rows_follow_salib_layout() {
        let d = Design { method: Method::Saltelli { second_order: true }, n: 4, dims: 3, seed: 7 };
        assert_eq!(d.len(), 4 * 8);
        let r = rows(&d);
        let blocks: Vec<String> = (0..8).map(|i| d.point(i, &mut [0.0; 3]).unwrap().to_string()).collect();
        assert_eq!(blocks, ["A", "AB_1", "AB_2", "AB_3", "BA_1", "BA_2", "BA_3", "B"]);
        for base in 0..4 {
            let at = |k: usize| &r[base * 8 + k];
            let (a, b) = (at(0), at(7));
            assert!(a.iter().zip(b).all(|(x, y)| x != y));
            for j in 0..3 {
                for k in 0..3 {
                    assert_eq!(at(1 + j)[k], if j == k { b[k] } else { a[k] });
                    assert_eq!(at(4 + j)[k], if j == k { a[k] } else { b[k] });
                }
            }
        }
    }

    #[test]
    fn sobol_points_are_balanced_in_every_half() {
        for seed in [0, 7, 123] {
            let d = Design { method: Method::Sobol, n: 256, dims: 6, seed };
            let r = rows(&d);
            for k in 0..6 {
                let low = r.iter().filter(|x| x[k] < 0.5).count();
                assert_eq!(low, 128, "dimension {k}, seed {seed}");
                let quarter = r.iter().filter(|x| x[k] < 0.25).count();
                assert_eq!(quarter, 64, "dimension {k}, seed {seed}");
            }
        }
    }

    #[test]
    fn every_lhs_stratum_of_every_dimension_holds_one_point() {
        for n in [1u64, 2, 7, 100, 1000, 4096, 5000] {
            let d = Design { method: Method::Lhs, n, dims: 5, seed: 3 };
            let r = rows(&d);
            for k in 0..5 {
                let mut count = vec![0u32; n as usize];
                for x in &r {
                    assert!((0.0..1.0).contains(&x[k]));
                    count[(x[k] * n as f64) as usize] += 1;
                }
                assert!(count.iter().all(|&c| c == 1), "n = {n}, dimension {k}");
            }
        }
    }

    #[test]
    fn permute_is_a_bijection_for_any_length() {
        for l in [1u32, 2, 3, 31, 64, 1000, 65_537] {
            let mut seen = vec![false; l as usize];
            for i in 0..l {
                let j = permute(i, l, 0xdead_beef) as usize;
                assert!(!seen[j]);
                seen[j] = true;
            }
        }
    }

    #[test]
    fn morris_trajectories_move_one_coordinate_by_delta_per_step() {
        let d = Design { method: Method::Morris { levels: 4 }, n: 20, dims: 5, seed: 11 };
        let r = rows(&d);
        let delta = morris_delta(4);
        for t in 0..20 {
            let traj = &r[t * 6..t * 6 + 6];
            let mut moved = [false; 5];
            for w in traj.windows(2) {
                let changed: Vec<usize> = (0..5).filter(|&k| w[0][k] != w[1][k]).collect();
                assert_eq!(changed.len(), 1);
                let k = changed[0];
                assert!(((w[1][k] - w[0][k]).abs() - delta).abs() < 1e-15);
                assert!(!moved[k]);
                moved[k] = true;
            }
            for x in traj.iter().flatten() {
                assert!([0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0].contains(x), "{x}");
            }
        }
    }

    #[test]
    fn bad_designs_are_explained() {
        let d = Design { method: Method::Saltelli { second_order: false }, n: 1000, dims: 3, seed: 0 };
        assert!(d.problems()[0].1.contains("power of 2"));
        let m = Design { method: Method::Morris { levels: 5 }, n: 10, dims: 3, seed: 0 };
        assert!(m.problems()[0].1.contains("even"));
    }
}
