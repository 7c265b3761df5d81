//! The boundary of a metric's level set in 2 to 4 swept inputs, found by the
//! multi-dimensional bisection method (Bachrathy & Stépán, "Bisection method in higher
//! dimensions and the efficiency number", Periodica Polytechnica Mech. Eng. 56(2), 2012;
//! the MDBM.jl package): evaluate a coarse lattice, keep the cells whose corners lie on
//! both sides of the level, halve them evaluating only the new corners, repeat, then grow
//! the kept finest cells across the faces the boundary crosses until no new one appears.
//!
//! Generic over the evaluator: the caller gets each level of halving and each wave of the
//! neighbour check as one batch of lattice points sorted by index, and returns one value
//! per point (NaN for a failed evaluation). `docs/design/boundary.md` has the method, its
//! sign convention, what it can miss and its measured costs.

use crate::model::units::linspace_at;
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// The most numeric axes a lattice may have.
pub const MAX_AXES: usize = 4;
/// The fewest numeric axes a lattice may have.
pub const MIN_AXES: usize = 2;
/// The most halvings.
pub const MAX_LEVELS: u32 = 12;
/// The most initial cells per axis.
pub const MAX_CELLS: u32 = 1024;
/// The most finest-lattice cells per axis (`cells·2^levels`).
pub const MAX_FINEST_CELLS: u32 = 1 << 16;

/// A point's integer index on the finest lattice, one entry per axis (unused axes 0).
pub type Index = [u32; MAX_AXES];

/// The lattice a boundary is sought on: a box of 2 to 4 numeric axes, each split into
/// `cells` initial cells and halved `levels` times.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Lattice {
    /// Initial cells per axis.
    pub cells: Vec<u32>,
    /// Number of halvings: the finest lattice has `cells·2^levels` cells per axis.
    pub levels: u32,
    /// Each axis's first value, in the axis's unit.
    pub lo: Vec<f64>,
    /// Each axis's last value, in the axis's unit.
    pub hi: Vec<f64>,
}

/// One problem with a [`Lattice`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LatticeError {
    /// Too few or too many axes.
    #[error("{0} numeric axes: allowed is {MIN_AXES} to {MAX_AXES}")]
    Axes(usize),
    /// `cells`, `lo` and `hi` differ in length.
    #[error("cells, lo and hi have {cells}, {lo} and {hi} entries: one per axis is needed")]
    Lengths {
        /// Entries of `cells`.
        cells: usize,
        /// Entries of `lo`.
        lo: usize,
        /// Entries of `hi`.
        hi: usize,
    },
    /// Initial cells out of range.
    #[error("axis {axis}: cells = {cells} is out of range: allowed is 1 to {MAX_CELLS}")]
    Cells {
        /// The axis (0-based).
        axis: usize,
        /// The value given.
        cells: u32,
    },
    /// Halvings out of range.
    #[error("levels = {0} is out of range: allowed is 0 to {MAX_LEVELS}")]
    Levels(u32),
    /// The finest lattice is too fine.
    #[error("axis {axis}: cells·2^levels = {finest} finest cells: allowed is at most {MAX_FINEST_CELLS}")]
    Finest {
        /// The axis (0-based).
        axis: usize,
        /// `cells·2^levels`.
        finest: u64,
    },
    /// An axis's range is empty or not finite.
    #[error("axis {axis}: range {lo} to {hi}: two different finite values are needed")]
    Range {
        /// The axis (0-based).
        axis: usize,
        /// First value.
        lo: f64,
        /// Last value.
        hi: f64,
    },
}

impl Lattice {
    /// Every problem with the lattice, all at once (empty when it is valid).
    pub fn problems(&self) -> Vec<LatticeError> {
        let d = self.cells.len();
        let mut problems = Vec::new();
        if !(MIN_AXES..=MAX_AXES).contains(&d) {
            problems.push(LatticeError::Axes(d));
        }
        if self.lo.len() != d || self.hi.len() != d {
            let (cells, lo, hi) = (d, self.lo.len(), self.hi.len());
            problems.push(LatticeError::Lengths { cells, lo, hi });
        }
        if self.levels > MAX_LEVELS {
            problems.push(LatticeError::Levels(self.levels));
        }
        for (axis, &cells) in self.cells.iter().enumerate() {
            let finest = u64::from(cells) << self.levels.min(MAX_LEVELS);
            if !(1..=MAX_CELLS).contains(&cells) {
                problems.push(LatticeError::Cells { axis, cells });
            } else if finest > u64::from(MAX_FINEST_CELLS) {
                problems.push(LatticeError::Finest { axis, finest });
            }
        }
        for (axis, (&lo, &hi)) in self.lo.iter().zip(&self.hi).enumerate() {
            if !lo.is_finite() || !hi.is_finite() || lo == hi {
                problems.push(LatticeError::Range { axis, lo, hi });
            }
        }
        problems
    }

    /// The number of axes.
    pub fn dims(&self) -> usize {
        self.cells.len()
    }

    /// Finest-lattice cells along `axis`: `cells·2^levels`.
    pub fn finest_cells(&self, axis: usize) -> u32 {
        self.cells[axis] << self.levels
    }

    /// The `count` of the `start`/`stop`/`count` grid axis whose values are this axis's
    /// finest lattice: `cells·2^levels + 1`.
    pub fn count(&self, axis: usize) -> usize {
        self.finest_cells(axis) as usize + 1
    }

    /// The value of finest-lattice index `i` on `axis`, with the same bits as value `i` of
    /// the grid axis `start = lo`, `stop = hi`, `count = `[`Lattice::count`].
    pub fn value(&self, axis: usize, i: u32) -> f64 {
        linspace_at(self.lo[axis], self.hi[axis], self.count(axis), i as usize)
    }

    /// The point of the finest lattice at `index`.
    pub fn point(&self, index: Index) -> Point {
        let mut values = [0.0; MAX_AXES];
        for (axis, v) in values.iter_mut().enumerate().take(self.dims()) {
            *v = self.value(axis, index[axis]);
        }
        Point { index, values }
    }

    /// The points of the dense grid on the finest lattice: `Π (cells·2^levels + 1)`.
    pub fn dense_points(&self) -> u64 {
        (0..self.dims()).map(|k| self.count(k) as u64).product()
    }

    /// The most points a refinement can evaluate, for a cap planned before any run: the
    /// dense grid. No smaller bound holds without knowing the metric, since one that
    /// changes sign inside every coarse cell keeps every cell at every level.
    pub fn worst_case_points(&self) -> u64 {
        self.dense_points()
    }

    /// Whether `index` lies on the finest lattice.
    fn contains(&self, index: &Index) -> bool {
        (0..self.dims()).all(|k| index[k] <= self.finest_cells(k))
    }
}

/// One lattice point handed to the evaluator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// Its index on the finest lattice (unused axes 0).
    pub index: Index,
    /// Its value on each axis, in the axis's unit (unused axes 0).
    pub values: [f64; MAX_AXES],
}

/// What asked for a batch of points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum Stage {
    /// Level `k` of halving (0: the coarse lattice).
    Level(u32),
    /// Wave `w` (from 1) of the neighbour check.
    Wave(u32),
}

impl fmt::Display for Stage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stage::Level(k) => write!(f, "level {k}"),
            Stage::Wave(w) => write!(f, "neighbour wave {w}"),
        }
    }
}

/// One batch of points to evaluate, sorted by index (axis 0 slowest).
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    /// What asked for it.
    pub stage: Stage,
    /// The points, none evaluated before.
    pub points: Vec<Point>,
}

/// Which neighbours of a kept finest cell the neighbour check looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Neighbours {
    /// Across the faces whose own corners straddle the level (the default).
    CrossedFaces,
    /// Across every face.
    AllFaces,
    /// No neighbour check.
    Off,
}

/// How to refine.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Options {
    /// The metric's value on the boundary (default 1.0, the rollover level of `peak_ri`).
    pub level: f64,
    /// Also keep cells with a corner within this distance of the level, in the metric's
    /// unit (default off).
    pub margin: Option<f64>,
    /// The neighbour check (default across crossed faces).
    pub neighbours: Neighbours,
    /// Refuse a batch that would take the points evaluated above this (default none).
    pub max_points: Option<u64>,
}

impl Default for Options {
    fn default() -> Self {
        Options { level: 1.0, margin: None, neighbours: Neighbours::CrossedFaces, max_points: None }
    }
}

/// Why a refinement stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RefineError<E> {
    /// The lattice is invalid (every problem).
    #[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("; "))]
    Lattice(Vec<LatticeError>),
    /// The evaluator failed.
    #[error("{stage}: {source}")]
    Evaluator {
        /// The batch it failed on.
        stage: Stage,
        /// Its error.
        source: E,
    },
    /// The evaluator returned the wrong number of values.
    #[error("{stage}: the evaluator returned {got} values for {expected} points")]
    Length {
        /// The batch.
        stage: Stage,
        /// Points in the batch.
        expected: usize,
        /// Values returned.
        got: usize,
    },
    /// The next batch would exceed `max_points`.
    #[error("{stage}: {needed} points would exceed max_points = {cap}")]
    Cap {
        /// The batch refused.
        stage: Stage,
        /// Points evaluated with it.
        needed: u64,
        /// The cap.
        cap: u64,
    },
}

/// A finest-lattice cell kept by the refinement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// The index of its lower corner on the finest lattice.
    pub index: Index,
    /// Whether its corners straddle the level (false: kept only for the margin).
    pub crossed: bool,
    /// The crossing point in the axes' units: the point of the corners' least-squares
    /// plane at the level nearest the cell's centre, in the cell's own coordinates (it
    /// may lie a little outside the cell; NaN with an unknown corner, and for a cell not
    /// crossed).
    pub crossing: [f64; MAX_AXES],
    /// The metric's gradient per unit of each axis: the mean of the corner differences
    /// along that axis's edges over the cell's width (NaN with an unknown corner).
    pub gradient: [f64; MAX_AXES],
}

/// The points evaluated and cells kept by one batch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StageStats {
    /// The batch.
    pub stage: Stage,
    /// Points it evaluated.
    pub points: u64,
    /// Cells kept after a level; new cells found by a wave.
    pub cells: u64,
}

/// The outcome of a refinement.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// The kept finest cells, sorted by index.
    pub cells: Vec<Cell>,
    /// One entry per batch, in order (a wave with no new point evaluates nothing).
    pub stages: Vec<StageStats>,
    /// Points evaluated in all.
    pub points: u64,
    /// Points of the dense grid on the same finest lattice.
    pub dense_points: u64,
}

/// Finds the cells of `lattice` that the level set `metric = options.level` crosses.
/// `evaluate` gets each batch and returns one value per point, in order (NaN where the
/// evaluation failed: such a corner counts on neither side).
pub fn refine<E, F>(lattice: &Lattice, options: &Options, evaluate: F) -> Result<Boundary, RefineError<E>>
where
    F: FnMut(&Batch) -> Result<Vec<f64>, E>,
{
    let problems = lattice.problems();
    if !problems.is_empty() {
        return Err(RefineError::Lattice(problems));
    }
    let mut r = Refiner { lattice, options, evaluate, memo: BTreeMap::new(), stages: Vec::new() };
    let mut kept = r.coarse()?;
    for level in 1..=lattice.levels {
        kept = r.halve(&kept, level)?;
    }
    if options.neighbours != Neighbours::Off {
        r.neighbour_check(&mut kept)?;
    }
    let cells = kept.iter().map(|c| r.cell(c)).collect();
    let points = r.memo.len() as u64;
    Ok(Boundary { cells, stages: r.stages, points, dense_points: lattice.dense_points() })
}

/// Whether known values lie on both sides of `level`: some `>= level` and some `< level`.
pub fn straddles(values: impl IntoIterator<Item = f64>, level: f64) -> bool {
    let (mut above, mut below) = (false, false);
    for v in values {
        above |= v >= level;
        below |= v < level;
    }
    above && below
}

/// The offsets `{0, …, m}^d` times `step`, in index order.
fn offsets(d: usize, m: u32, step: u32) -> Vec<Index> {
    let mut out = vec![[0; MAX_AXES]];
    for k in 0..d {
        out = out.iter().flat_map(|o| (0..=m).map(move |t| with(*o, k, t * step))).collect();
    }
    out
}

fn with(mut index: Index, axis: usize, value: u32) -> Index {
    index[axis] = value;
    index
}

fn add(a: &Index, b: &Index) -> Index {
    std::array::from_fn(|k| a[k] + b[k])
}

/// The refinement's state: the lattice, the evaluator and every value evaluated so far.
struct Refiner<'a, F> {
    lattice: &'a Lattice,
    options: &'a Options,
    evaluate: F,
    memo: BTreeMap<Index, f64>,
    stages: Vec<StageStats>,
}

impl<F> Refiner<'_, F> {
    fn d(&self) -> usize {
        self.lattice.dims()
    }

    /// The values at the corners of the cell at `corner` with `size` finest cells a side.
    fn corners(&self, corner: &Index, size: u32) -> impl Iterator<Item = f64> + '_ {
        let offs = offsets(self.d(), 1, size);
        let c = *corner;
        offs.into_iter().map(move |o| self.memo.get(&add(&c, &o)).copied().unwrap_or(f64::NAN))
    }

    /// Whether a cell is kept: it straddles, or a corner is within the margin.
    fn keeps(&self, corner: &Index, size: u32) -> bool {
        let level = self.options.level;
        let near = |v: f64| self.options.margin.is_some_and(|m| (v - level).abs() <= m);
        straddles(self.corners(corner, size), level) || self.corners(corner, size).any(near)
    }

    fn crossed(&self, corner: &Index) -> bool {
        straddles(self.corners(corner, 1), self.options.level)
    }

    /// The points of `cells` (each `size` a side) sampled every `step`, not evaluated yet.
    fn missing(&self, cells: &BTreeSet<Index>, size: u32, step: u32) -> BTreeSet<Index> {
        let offs = offsets(self.d(), size / step, step);
        let all = cells.iter().flat_map(|c| offs.iter().map(move |o| add(c, o)));
        all.filter(|i| !self.memo.contains_key(i)).collect()
    }

    /// The sub-cells `size` a side of `cells`, each `2·size` a side, that are kept.
    fn sub_cells(&self, cells: &BTreeSet<Index>, size: u32) -> BTreeSet<Index> {
        let offs = offsets(self.d(), 1, size);
        let all = cells.iter().flat_map(|c| offs.iter().map(move |o| add(c, o)));
        all.filter(|c| self.keeps(c, size)).collect()
    }

    /// The coarse lattice: every point evaluated, the cells that are kept.
    fn coarse<E>(&mut self) -> Result<BTreeSet<Index>, RefineError<E>>
    where
        F: FnMut(&Batch) -> Result<Vec<f64>, E>,
    {
        let size = 1 << self.lattice.levels;
        let d = self.d();
        let mut cells = vec![[0; MAX_AXES]];
        for k in 0..d {
            let n = self.lattice.cells[k];
            cells = cells.iter().flat_map(|c| (0..n).map(move |t| with(*c, k, t * size))).collect();
        }
        let cells: BTreeSet<Index> = cells.into_iter().collect();
        let points = self.missing(&cells, size, size);
        let n = self.run(Stage::Level(0), points)?;
        let kept: BTreeSet<Index> = cells.into_iter().filter(|c| self.keeps(c, size)).collect();
        self.record(Stage::Level(0), n, kept.len());
        Ok(kept)
    }

    /// Halving `level`: the kept cells of the level above split into 2^d, the new corners
    /// evaluated, the sub-cells that are kept.
    fn halve<E>(&mut self, kept: &BTreeSet<Index>, level: u32) -> Result<BTreeSet<Index>, RefineError<E>>
    where
        F: FnMut(&Batch) -> Result<Vec<f64>, E>,
    {
        let size = 1 << (self.lattice.levels - level);
        let points = self.missing(kept, 2 * size, size);
        let n = self.run(Stage::Level(level), points)?;
        let sub = self.sub_cells(kept, size);
        self.record(Stage::Level(level), n, sub.len());
        Ok(sub)
    }

    /// Waves of the neighbour check, until one finds no new cell.
    fn neighbour_check<E>(&mut self, kept: &mut BTreeSet<Index>) -> Result<(), RefineError<E>>
    where
        F: FnMut(&Batch) -> Result<Vec<f64>, E>,
    {
        let mut frontier: BTreeSet<Index> = kept.iter().filter(|c| self.crossed(c)).copied().collect();
        let mut rejected = BTreeSet::new();
        for wave in 1.. {
            let candidates: BTreeSet<Index> = frontier
                .iter()
                .flat_map(|c| self.neighbours(c))
                .filter(|n| !kept.contains(n) && !rejected.contains(n))
                .collect();
            if candidates.is_empty() {
                break;
            }
            let points = self.missing(&candidates, 1, 1);
            let n = self.run(Stage::Wave(wave), points)?;
            let (found, lost): (BTreeSet<Index>, BTreeSet<Index>) =
                candidates.into_iter().partition(|c| self.crossed(c));
            self.record(Stage::Wave(wave), n, found.len());
            rejected.extend(lost);
            kept.extend(found.iter().copied());
            frontier = found;
        }
        Ok(())
    }

    /// The face neighbours of a finest cell that the neighbour check looks at.
    fn neighbours(&self, cell: &Index) -> Vec<Index> {
        let mut out = Vec::new();
        for k in 0..self.d() {
            let below = cell[k].checked_sub(1).map(|i| (with(*cell, k, i), cell[k]));
            let above = (cell[k] + 1 < self.lattice.finest_cells(k))
                .then(|| (with(*cell, k, cell[k] + 1), cell[k] + 1));
            for (neighbour, face) in below.into_iter().chain(above) {
                if self.options.neighbours == Neighbours::AllFaces || self.face_crossed(cell, k, face) {
                    out.push(neighbour);
                }
            }
        }
        out
    }

    /// Whether the corners of the face at index `face` of axis `k` of `cell` straddle.
    fn face_crossed(&self, cell: &Index, k: usize, face: u32) -> bool {
        let corners = offsets(self.d(), 1, 1).into_iter().filter(|o| o[k] == 0);
        let values =
            corners.map(|o| self.memo.get(&with(add(cell, &o), k, face)).copied().unwrap_or(f64::NAN));
        straddles(values, self.options.level)
    }

    /// Evaluates one sorted batch, memoising every value.
    fn run<E>(&mut self, stage: Stage, points: BTreeSet<Index>) -> Result<u64, RefineError<E>>
    where
        F: FnMut(&Batch) -> Result<Vec<f64>, E>,
    {
        if points.is_empty() {
            return Ok(0);
        }
        let needed = self.memo.len() as u64 + points.len() as u64;
        if let Some(cap) = self.options.max_points.filter(|&cap| needed > cap) {
            return Err(RefineError::Cap { stage, needed, cap });
        }
        debug_assert!(points.iter().all(|p| self.lattice.contains(p)));
        let batch = Batch { stage, points: points.iter().map(|&i| self.lattice.point(i)).collect() };
        let values = (self.evaluate)(&batch).map_err(|source| RefineError::Evaluator { stage, source })?;
        if values.len() != points.len() {
            return Err(RefineError::Length { stage, expected: points.len(), got: values.len() });
        }
        self.memo.extend(points.into_iter().zip(values));
        Ok(batch.points.len() as u64)
    }

    fn record(&mut self, stage: Stage, points: u64, cells: usize) {
        self.stages.push(StageStats { stage, points, cells: cells as u64 });
    }

    /// A kept finest cell with its crossing point and gradient.
    fn cell(&self, index: &Index) -> Cell {
        let corners: Vec<f64> = self.corners(index, 1).collect();
        let (mut crossing, gradient) = fit(self.lattice, index, &corners, self.options.level);
        let crossed = self.crossed(index);
        if !crossed {
            crossing = [f64::NAN; MAX_AXES];
        }
        Cell { index: *index, crossed, crossing, gradient }
    }
}

/// MDBM's first-order interpolation in one finest cell: the least-squares plane
/// `f ≈ a + n·ξ` through the corner values over the cell's coordinates ξ ∈ [−1, 1]^d (the
/// corners' ±1 columns are orthogonal, so `a` is the corners' mean and `n_k` half the
/// difference of the mean over the upper and the lower face of axis k), then the point of
/// `f = level` nearest the centre, `ξ = (level − a)·n/|n|²` (MDBM.jl's
/// `interpolationorder = 1`).
/// Returns the crossing point and the gradient, both in the axes' units.
fn fit(lattice: &Lattice, index: &Index, corners: &[f64], level: f64) -> ([f64; MAX_AXES], [f64; MAX_AXES]) {
    let d = lattice.dims();
    let mut crossing = [0.0; MAX_AXES];
    let mut gradient = [0.0; MAX_AXES];
    let count = corners.len() as f64;
    let mean = corners.iter().sum::<f64>() / count;
    // Corner j's offset on axis k is bit (d − 1 − k) of j: `offsets` puts axis 0 slowest.
    let bit = |j: usize, k: usize| (j >> (d - 1 - k)) & 1 == 1;
    let slope: Vec<f64> = (0..d)
        .map(|k| {
            corners.iter().enumerate().map(|(j, v)| if bit(j, k) { *v } else { -v }).sum::<f64>() / count
        })
        .collect();
    let norm2: f64 = slope.iter().map(|s| s * s).sum();
    for k in 0..d {
        let (x0, x1) = (lattice.value(k, index[k]), lattice.value(k, index[k] + 1));
        let xi = (level - mean) * slope[k] / norm2;
        crossing[k] = x0 + (xi + 1.0) / 2.0 * (x1 - x0);
        gradient[k] = 2.0 * slope[k] / (x1 - x0);
    }
    (crossing, gradient)
}
