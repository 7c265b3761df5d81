//! Repeated runs, found from the plan's structure rather than by hashing every run.
//!
//! Two runs repeat when their content, everything [`run_hash`](super::run_hash) covers, is
//! equal. That content falls into five parts: the speed, the settings, the vehicle, its
//! outline (which only closed-loop runs read) and the built manoeuvre. Each part is a
//! function of a few of a grid's dimensions, known from the parameters they sweep (the
//! manoeuvre also reads the steering ratio, and the vehicle's δ_0.3g where the amplitude is
//! a multiple of it). Dimensions that feed one part are joined into a component, so the
//! parts of a component depend on its own dimensions only.
//!
//! Each component's combinations are enumerated once, keyed by the content of its parts,
//! with the smallest index offset and the count of each key. A run's first appearance in
//! its grid is then the sum of its components' smallest offsets, and in an earlier grid
//! the same lookup in that grid's components. Memory is one entry per combination of a
//! component (the sum of the axis lengths when nothing couples), never one per run; a
//! sampled grid, which has no dimensions, is one component whose combinations are its rows.

use super::decode::State;
use super::{Plan, PlannedRun};
use crate::integrate::Method;
use crate::model::manoeuvre::Manoeuvre;
use crate::model::params::{self, VehicleParams};
use crate::model::speed::SpeedProgram;
use crate::scenario::ManoeuvreKind;
use crate::sim::SimConfig;
use crate::sweep::grid::{Grid, Param, Value, Values};
use rayon::prelude::*;
use sha2::{Digest, Sha256};
use std::collections::{HashMap, HashSet};

/// The parts of a run's content, by index.
const PARTS: usize = 5;
const SPEED: usize = 0;
const CONFIG: usize = 1;
const VEHICLE: usize = 2;
const OUTLINE: usize = 3;
const MANOEUVRE: usize = 4;

/// Where a run appears first, and whether it appears more than once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Occurrence {
    /// Index of the first run with the same content (the run itself if it is first).
    pub first: u64,
    /// Whether another run of the plan has the same content.
    pub repeated: bool,
}

/// Dimensions of a grid feeding the same parts, with every combination's key.
#[derive(Debug, Default)]
struct Component {
    /// The parts that are functions of its dimensions.
    parts: Vec<usize>,
    /// Each key → the smallest local-index offset with it, and how many combinations have it.
    keys: HashMap<u128, (u64, u64)>,
}

/// A grid's components and the parts no dimension varies.
#[derive(Debug)]
struct GridRepeats {
    components: Vec<Component>,
    /// Parts no dimension of the grid varies, with their one digest (`None`: every run of
    /// the grid fails).
    constant: Vec<(usize, Option<u128>)>,
    /// Every digest each part takes in the grid (to skip grids that share no run).
    values: Vec<HashSet<u128>>,
    /// Whether no two runs of the grid repeat.
    unique: bool,
}

/// The repeated runs of a plan, found from its structure.
#[derive(Debug)]
pub struct Repeats {
    grids: Vec<GridRepeats>,
    /// For each grid, the other grids that may share a run with it, in order.
    overlaps: Vec<Vec<usize>>,
}

impl Plan {
    /// The plan's repeated runs (see [`Repeats`]).
    pub fn repeats(&self) -> Repeats {
        let grids: Vec<GridRepeats> = self.grids.iter().map(|g| self.grid_repeats(g)).collect();
        let overlaps = (0..grids.len())
            .map(|g| (0..grids.len()).filter(|&h| h != g && may_share(&grids[g], &grids[h])).collect())
            .collect();
        Repeats { grids, overlaps }
    }

    fn grid_repeats(&self, grid: &Grid) -> GridRepeats {
        let mut values = vec![HashSet::new(); PARTS];
        let components: Vec<Component> = match &grid.sample {
            Some(_) => vec![self.sampled_component(grid, &mut values)],
            None => coupled(grid, &self.base.manoeuvre)
                .into_iter()
                .map(|(dims, parts)| self.component(grid, &dims, parts, &mut values))
                .collect(),
        };
        let owned: Vec<usize> = components.iter().flat_map(|c| c.parts.iter().copied()).collect();
        let zeroth = self.apply(&values_at(grid, &vec![0; grid.dims.len()]));
        let fixed: Vec<usize> = (0..PARTS).filter(|p| !owned.contains(p)).collect();
        let d = digests(self, &zeroth, &fixed);
        let constant: Vec<(usize, Option<u128>)> =
            fixed.iter().enumerate().map(|(i, &p)| (p, d.as_ref().map(|d| d[i]))).collect();
        for &(p, d) in &constant {
            values[p].extend(d);
        }
        let unique = components.iter().all(|c| c.keys.values().all(|&(_, n)| n == 1));
        GridRepeats { components, constant, values, unique }
    }

    /// The component of `grid` over `dims` (outermost first), feeding `parts`: every
    /// combination of its dimensions, the others at their first value.
    fn component(
        &self,
        grid: &Grid,
        dims: &[usize],
        parts: Vec<usize>,
        values: &mut [HashSet<u128>],
    ) -> Component {
        let lens: Vec<u64> = dims.iter().map(|&d| grid.dims[d].len() as u64).collect();
        let strides = strides(grid);
        let n: u64 = lens.iter().product();
        let rows: Vec<(u64, Option<Vec<u128>>)> = (0..n)
            .into_par_iter()
            .map(|mut combo| {
                let mut pos = vec![0usize; grid.dims.len()];
                let mut offset = 0;
                for (k, &d) in dims.iter().enumerate().rev() {
                    pos[d] = (combo % lens[k]) as usize;
                    combo /= lens[k];
                    offset += pos[d] as u64 * strides[d];
                }
                (offset, digests(self, &self.apply(&values_at(grid, &pos)), &parts))
            })
            .collect();
        keyed(parts, rows, values)
    }

    /// A sampled grid as one component: its rows.
    fn sampled_component(&self, grid: &Grid, values: &mut [HashSet<u128>]) -> Component {
        let all = vec![SPEED, CONFIG, VEHICLE, OUTLINE, MANOEUVRE];
        let rows: Vec<(u64, Option<Vec<u128>>)> = (0..grid.len())
            .into_par_iter()
            .map(|i| {
                let mut v = Vec::new();
                grid.decode(i, &mut v);
                (i, digests(self, &self.apply(&v), &all))
            })
            .collect();
        keyed(all, rows, values)
    }
}

impl Repeats {
    /// Where `run` of `plan` appears first, and whether it repeats.
    pub fn occurrence(&self, plan: &Plan, run: &PlannedRun) -> Occurrence {
        let alone = Occurrence { first: run.index, repeated: false };
        let g = run.grid;
        let Ok(input) = &run.input else { return alone };
        if self.grids[g].unique && self.overlaps[g].is_empty() {
            return alone;
        }
        let d = Content {
            vehicle: &input.vehicle,
            closed: input.manoeuvre.is_closed_loop(),
            manoeuvre: Some((&input.manoeuvre, &input.config.speed)),
            speed_kmh: input.speed_kmh,
            config: &input.config,
        }
        .all();
        let mut earlier = self.overlaps[g].iter().filter(|&&h| h < g);
        if let Some((h, (local, _))) = earlier.find_map(|&h| self.grids[h].find(&d).map(|f| (h, f))) {
            return Occurrence { first: plan.offsets[h] + local, repeated: true };
        }
        let Some((local, count)) = self.grids[g].find(&d) else { return alone };
        let first = plan.offsets[g] + local;
        let later = || self.overlaps[g].iter().any(|&h| h > g && self.grids[h].find(&d).is_some());
        Occurrence { first, repeated: first != run.index || count > 1 || later() }
    }
}

impl GridRepeats {
    /// The smallest local index of a run with content `d` in this grid, and how many
    /// runs of the grid have it.
    fn find(&self, d: &[u128; PARTS]) -> Option<(u64, u64)> {
        if !self.constant.iter().all(|&(p, v)| v == Some(d[p])) {
            return None;
        }
        self.components.iter().try_fold((0, 1), |(local, count), c| {
            let key = key(c.parts.iter().map(|&p| d[p]));
            c.keys.get(&key).map(|&(o, n)| (local + o, count * n))
        })
    }
}

/// Whether grids `a` and `b` can hold runs of equal content: every part takes a value in
/// both.
fn may_share(a: &GridRepeats, b: &GridRepeats) -> bool {
    (0..PARTS).all(|p| !a.values[p].is_disjoint(&b.values[p]))
}

/// A component from the digests of its combinations (`None`: the run fails).
fn keyed(parts: Vec<usize>, rows: Vec<(u64, Option<Vec<u128>>)>, values: &mut [HashSet<u128>]) -> Component {
    let mut keys: HashMap<u128, (u64, u64)> = HashMap::new();
    for (offset, d) in rows {
        let Some(d) = d else { continue };
        for (&p, &x) in parts.iter().zip(&d) {
            values[p].insert(x);
        }
        let e = keys.entry(key(d.iter().copied())).or_insert((offset, 0));
        e.0 = e.0.min(offset);
        e.1 += 1;
    }
    Component { parts, keys }
}

/// The local-index stride of each dimension of a Cartesian grid (the last varies fastest).
fn strides(grid: &Grid) -> Vec<u64> {
    let mut strides = vec![1u64; grid.dims.len()];
    for d in (0..grid.dims.len().saturating_sub(1)).rev() {
        strides[d] = strides[d + 1] * grid.dims[d + 1].len() as u64;
    }
    strides
}

/// The swept values of a Cartesian grid at positions `pos`, in axis order.
fn values_at(grid: &Grid, pos: &[usize]) -> Vec<(Param, Value)> {
    let mut out = Vec::new();
    for (dim, &i) in grid.dims.iter().zip(pos) {
        out.extend(dim.axes.iter().map(|a| (a.param, a.values.get(i))));
    }
    out
}

/// The grid's dimensions joined into components by the parts they feed: each component's
/// dimensions (outermost first) and parts.
fn coupled(grid: &Grid, base: &crate::scenario::ManoeuvreSpec) -> Vec<(Vec<usize>, Vec<usize>)> {
    let delta03g = reads_delta03g(grid, base);
    let mut groups: Vec<(Vec<usize>, Vec<usize>)> = Vec::new();
    for (d, dim) in grid.dims.iter().enumerate() {
        let mut parts: Vec<usize> = dim.axes.iter().flat_map(|a| feeds(a.param, delta03g)).collect();
        let mut dims = vec![d];
        // Join every group that shares a part with this dimension.
        let (joined, rest): (Vec<_>, Vec<_>) =
            groups.into_iter().partition(|(_, ps)| ps.iter().any(|p| parts.contains(p)));
        for (ds, ps) in joined {
            dims.extend(ds);
            parts.extend(ps);
        }
        dims.sort_unstable();
        parts.sort_unstable();
        parts.dedup();
        groups = rest;
        groups.push((dims, parts));
    }
    groups
}

/// The parts a swept parameter feeds (`delta03g`: whether the grid's manoeuvre reads the
/// vehicle's δ_0.3g, a function of every vehicle parameter).
fn feeds(param: Param, delta03g: bool) -> Vec<usize> {
    let steering = |f: &params::Field| f.name == "steering_ratio" || delta03g;
    match param {
        Param::SpeedKmh => vec![SPEED],
        Param::TEndS | Param::DtS | Param::Rtol | Param::Kinematics => vec![CONFIG],
        Param::VehicleParam(f) => {
            let own = if params::OUTLINE_FIELDS.contains(&f.name) { OUTLINE } else { VEHICLE };
            if steering(f) {
                vec![own, MANOEUVRE]
            } else {
                vec![own]
            }
        }
        Param::Vehicle => vec![VEHICLE, OUTLINE, MANOEUVRE],
        // The tyres change the vehicle's δ_0.3g where the manoeuvre reads it.
        Param::Tyre(_) if delta03g => vec![VEHICLE, MANOEUVRE],
        Param::Tyre(_) => vec![VEHICLE],
        Param::AmplitudeDeg
        | Param::HandwheelAmplitudeDeg
        | Param::AmplitudeXDelta03g
        | Param::ManoeuvreParam(_) => vec![MANOEUVRE],
        Param::Manoeuvre => vec![MANOEUVRE, OUTLINE],
        Param::SpeedMode => vec![MANOEUVRE],
    }
}

/// Whether some run of a Cartesian grid may read its vehicle's δ_0.3g: its amplitude (the
/// last amplitude axis's form, or the spec's) is a multiple of δ_0.3g, or it has none and a
/// kind that defaults to one.
fn reads_delta03g(grid: &Grid, base: &crate::scenario::ManoeuvreSpec) -> bool {
    let last_form = grid.axes().filter_map(|a| match a.param {
        Param::AmplitudeDeg | Param::HandwheelAmplitudeDeg => Some(false),
        Param::AmplitudeXDelta03g => Some(true),
        _ => None,
    });
    let form = last_form.last().map(Some).unwrap_or_else(|| {
        let given = base.amplitude_deg.is_some() || base.handwheel_amplitude_deg.is_some();
        (given || base.amplitude_x_delta03g.is_some()).then_some(base.amplitude_x_delta03g.is_some())
    });
    let mut kinds: Vec<ManoeuvreKind> = vec![base.kind];
    for a in grid.axes() {
        if let (Param::Manoeuvre, Values::Kind(ks)) = (a.param, &a.values) {
            kinds = ks.clone();
        }
    }
    let defaults = kinds.iter().any(|k| matches!(k, ManoeuvreKind::Fishhook | ManoeuvreKind::SineWithDwell));
    form.unwrap_or(defaults)
}

/// The digests of `parts` of a run in state `s` (`None`: its manoeuvre cannot be built).
fn digests(plan: &Plan, s: &State, parts: &[usize]) -> Option<Vec<u128>> {
    if s.misfit.is_some() {
        return None;
    }
    let manoeuvre = match parts.contains(&MANOEUVRE) {
        true => Some((plan.manoeuvre(s).ok()?, s.manoeuvre.speed_program(s.speed_kmh, "").ok()?)),
        false => None,
    };
    let closed = s.manoeuvre.kind.standard().is_some();
    let c = Content {
        vehicle: &s.vehicle,
        closed,
        manoeuvre: manoeuvre.as_ref().map(|(m, p)| (m, p)),
        speed_kmh: s.speed_kmh,
        config: &s.config,
    };
    Some(parts.iter().map(|&p| c.part(p)).collect())
}

/// What a run's content is made of, each part digested only when asked for.
struct Content<'a> {
    vehicle: &'a VehicleParams,
    /// Whether it is a closed-loop run (which reads the body outline).
    closed: bool,
    /// The built manoeuvre and the speed program, where they are needed.
    manoeuvre: Option<(&'a Manoeuvre, &'a SpeedProgram)>,
    speed_kmh: f64,
    config: &'a SimConfig,
}

impl Content<'_> {
    /// Every part's digest.
    fn all(&self) -> [u128; PARTS] {
        [SPEED, CONFIG, VEHICLE, OUTLINE, MANOEUVRE].map(|p| self.part(p))
    }

    /// The digest of part `p` (the manoeuvre's 0 when it is not given).
    fn part(&self, p: usize) -> u128 {
        match p {
            SPEED => self.speed_kmh.to_bits() as u128,
            CONFIG => digest(|h| {
                let c = self.config;
                h.update(c.t_end_s.to_bits().to_le_bytes());
                match c.method {
                    Method::Rk4 { dt_s } => {
                        h.update([0u8]);
                        h.update(dt_s.to_bits().to_le_bytes());
                    }
                    Method::Dopri5 { rtol, h_max_s } => {
                        h.update([1u8]);
                        h.update(rtol.to_bits().to_le_bytes());
                        h.update(h_max_s.to_bits().to_le_bytes());
                    }
                }
                h.update(c.kinematics.name().as_bytes());
                h.update([c.stop_at_rollover as u8]);
            }),
            VEHICLE => self.fields(false),
            OUTLINE if self.closed => self.fields(true),
            OUTLINE => 1,
            _ => self.manoeuvre.map_or(0, |(m, speed)| {
                digest(|h| {
                    let mut bits = Vec::new();
                    m.parameter_bits(&mut bits);
                    h.update(m.kind().as_bytes());
                    h.update([0u8]);
                    bits.iter().for_each(|b| h.update(b.to_le_bytes()));
                    if speed.is_state() {
                        // The longitudinal parameters go with the program: they act only with it.
                        let mut bits = Vec::new();
                        speed.parameter_bits(&mut bits);
                        h.update(speed.mode.name().as_bytes());
                        bits.iter().for_each(|b| h.update(b.to_le_bytes()));
                    }
                })
            }),
        }
    }

    /// The digest of the vehicle's outline fields (`outline`) or of all its others.
    fn fields(&self, outline: bool) -> u128 {
        digest(|h| {
            for f in params::FIELDS.iter().filter(|f| params::OUTLINE_FIELDS.contains(&f.name) == outline) {
                h.update(f.get(self.vehicle).to_bits().to_le_bytes());
            }
            if !outline {
                for digest in self.vehicle.tyre_digests() {
                    h.update(digest.unwrap_or("paper").as_bytes());
                }
            }
        })
    }
}

/// The first 128 bits of SHA-256 over what `feed` writes.
fn digest(feed: impl FnOnce(&mut Sha256)) -> u128 {
    let mut h = Sha256::new();
    feed(&mut h);
    u128::from_le_bytes(h.finalize()[..16].try_into().expect("16 bytes"))
}

/// The key of a combination: its parts' digests together.
fn key(parts: impl Iterator<Item = u128>) -> u128 {
    digest(|h| parts.for_each(|p| h.update(p.to_le_bytes())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::plan::{run_hash, Inputs};
    use crate::sweep::spec::SpecFile;
    use proptest::prelude::*;

    /// Axes to draw from: parameters whose values repeat each other in other forms
    /// (handwheel 48° is road-wheel 3° at ratio 16), that open-loop runs ignore (the
    /// outline), or that couple (the ratio, δ_0.3g, the kind).
    const POOL: [(&str, [&str; 3]); 11] = [
        ("speed_kmh", ["40", "60", "80"]),
        ("height_m", ["0.5", "0.55", "0.6"]),
        ("amplitude_deg", ["2", "3", "4"]),
        ("handwheel_amplitude_deg", ["32", "48", "64"]),
        ("amplitude_x_delta03g", ["0.5", "1", "1.5"]),
        ("steering_ratio", ["16", "18", "16"]),
        ("width_m", ["1.7", "1.8", "1.9"]),
        ("manoeuvre", ["\"case1\"", "\"fishhook\"", "\"iso3888_1\""]),
        ("vehicle", ["\"paper_sedan\"", "\"ford_escort\"", "\"paper_sedan\""]),
        ("kinematics", ["\"body\"", "\"paper\"", "\"body\""]),
        ("manoeuvre.dwell_s", ["0.25", "0.5", "0.25"]),
    ];

    /// An axis: a pool entry, its values' indices, and whether it zips with the next.
    type AxisDraw = (usize, Vec<usize>, bool);

    fn spec_text(base: usize, grids: &[Vec<AxisDraw>]) -> String {
        let bases = ["kind = \"case1\"", "kind = \"fishhook\"", "kind = \"case2\"\namplitude_deg = 3"];
        let mut t = format!("name = \"r\"\nspeed_kmh = 60\n[manoeuvre]\n{}\n", bases[base]);
        for (g, axes) in grids.iter().enumerate() {
            t += "[[grid]]\n";
            let mut zip_len = None;
            for (a, (entry, picks, zip)) in axes.iter().enumerate() {
                let (param, values) = POOL[*entry];
                let n = zip_len.take().unwrap_or(picks.len());
                let listed: Vec<&str> = picks.iter().cycle().take(n).map(|&i| values[i]).collect();
                t += &format!("[[grid.axis]]\nparam = \"{param}\"\nvalues = [{}]\n", listed.join(", "));
                if *zip && a + 1 < axes.len() {
                    t += &format!("zip = \"z{g}_{a}\"\n");
                    zip_len = Some(n);
                } else if a > 0 && axes[a - 1].2 {
                    t += &format!("zip = \"z{g}_{}\"\n", a - 1);
                }
            }
        }
        t
    }

    /// Every run's first appearance by comparing content hashes: the definition.
    fn by_hash(plan: &Plan) -> Vec<Occurrence> {
        let hashes: Vec<Option<String>> =
            (0..plan.total).map(|i| plan.run(i).input.ok().map(|input| run_hash(&input))).collect();
        let mut first: HashMap<&str, u64> = HashMap::new();
        let mut count: HashMap<&str, u64> = HashMap::new();
        for (i, h) in hashes.iter().enumerate() {
            if let Some(h) = h {
                first.entry(h).or_insert(i as u64);
                *count.entry(h).or_default() += 1;
            }
        }
        hashes
            .iter()
            .enumerate()
            .map(|(i, h)| match h {
                Some(h) => Occurrence { first: first[h.as_str()], repeated: count[h.as_str()] > 1 },
                None => Occurrence { first: i as u64, repeated: false },
            })
            .collect()
    }

    fn check(text: &str) -> Result<usize, TestCaseError> {
        let spec: SpecFile = toml::from_str(text).unwrap();
        let Ok(plan) = Plan::from_spec(&spec, Inputs::default(), 100_000) else { return Ok(0) };
        let repeats = plan.repeats();
        let expected = by_hash(&plan);
        for (i, want) in expected.iter().enumerate() {
            let got = repeats.occurrence(&plan, &plan.run(i as u64));
            prop_assert_eq!(got, *want, "run {} of\n{}", i, text);
        }
        Ok(expected.iter().filter(|o| o.repeated).count())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(300))]
        #[test]
        fn structure_finds_exactly_the_runs_whose_content_repeats(
            base in 0usize..3,
            grids in proptest::collection::vec(
                proptest::collection::vec(
                    (0usize..POOL.len(), proptest::collection::vec(0usize..3, 1..4), any::<bool>()),
                    0..4,
                ),
                1..4,
            ),
        ) {
            check(&spec_text(base, &grids))?;
        }
    }

    #[test]
    fn repeats_across_grids_and_amplitude_forms_are_found() {
        // Road-wheel 3° and handwheel 48° at ratio 16 are one run; the outline changes
        // no open-loop run; duplicates in a list and a zip group repeat within a grid.
        let text = "name = \"r\"\nspeed_kmh = 60\n[manoeuvre]\nkind = \"case1\"\n\
            [[grid]]\n[[grid.axis]]\nparam = \"amplitude_deg\"\nvalues = [2, 3, 3]\n\
            [[grid]]\n[[grid.axis]]\nparam = \"handwheel_amplitude_deg\"\nvalues = [48, 64]\n\
            [[grid.axis]]\nparam = \"width_m\"\nvalues = [1.7, 1.8]\n\
            [[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [60, 60, 70]\nzip = \"z\"\n\
            [[grid.axis]]\nparam = \"amplitude_deg\"\nvalues = [3, 3, 3]\nzip = \"z\"\n";
        assert_eq!(check(text).unwrap(), 8);
    }
}
