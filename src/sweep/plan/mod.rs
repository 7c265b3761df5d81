//! The validated plan: a spec checked completely (every problem collected, each with its
//! key path) and turned into grids whose runs are resolved on demand by index.
//! - `validate`: the checks of every part of a spec, each collecting its problems;
//! - `decode`: run `index` → its swept values → the run's inputs;
//! - `hash`: the resolved spec, its hash, and the keys and content hashes of runs;
//! - `repeats`: which runs repeat an earlier one, from the grids' structure.

mod decode;
mod hash;
mod repeats;
mod validate;

use super::grid::{Grid, Param, Value};
use super::locate::KeyPath;
use super::spec::SpecFile;
use crate::analysis::threshold::Search;
use crate::model::manoeuvre::SteerTable;
use crate::model::params::VehicleParams;
use crate::scenario::vehicles::NamedVehicle;
use crate::scenario::{ManoeuvreKind, ManoeuvreSpec};
use crate::sim::{RunInput, SimConfig};
use crate::stats::design::Block;
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

use hash::{add_sample, resolved_json, strip_outline};
pub use hash::{hex, run_hash, run_id};
pub use repeats::{Occurrence, Repeats};
pub use validate::metrics_of;
use validate::*;

/// Default cap on the number of runs in one sweep (`--max-runs` lifts it).
pub const DEFAULT_MAX_RUNS: u64 = 10_000_000;

/// Most values one axis may have.
pub const MAX_AXIS_VALUES: usize = 1_000_000;

pub use super::problem::Problem;

/// Everything every run shares before the axes are applied.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Base {
    /// Name (library name or file) of the base vehicle.
    pub vehicle_name: String,
    /// Vehicle with the spec's overrides.
    pub vehicle: VehicleParams,
    /// Steering input as specified (resolved per run).
    pub manoeuvre: ManoeuvreSpec,
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// Settings of every run.
    pub config: SimConfig,
    /// The steering table, if the manoeuvre is a table.
    #[serde(skip)]
    pub table: Option<SteerTable>,
}

/// What each combination of the axes is: a run, a threshold search, or a calibration.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "study", rename_all = "snake_case")]
pub enum Study {
    /// One simulation per combination.
    Runs,
    /// A threshold search per combination.
    Threshold {
        /// The searched parameter.
        #[serde(serialize_with = "param_path")]
        axis: Param,
        /// Range, tolerance, scan and criterion.
        search: Search,
    },
    /// A calibration per combination.
    Calibrate {
        /// The calibrated parameter.
        #[serde(serialize_with = "param_path")]
        parameter: Param,
        /// The metric's name.
        metric: String,
        /// Its target.
        target: f64,
        /// Search range [lo, hi].
        range: [f64; 2],
        /// Bracket width to stop at.
        tolerance: f64,
    },
}

impl Study {
    /// What one item of a plan with this study is called: `runs`, `searches` or
    /// `calibrations`.
    pub fn item_unit(&self) -> &'static str {
        match self {
            Study::Runs => "runs",
            Study::Threshold { .. } => "searches",
            Study::Calibrate { .. } => "calibrations",
        }
    }
}

fn param_path<S: serde::Serializer>(p: &Param, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&p.path())
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Sweep name.
    pub name: String,
    /// Free text from the spec.
    pub description: Option<String>,
    /// What every run shares.
    pub base: Base,
    /// The grids, in order; run indices run through them one after the other.
    pub grids: Vec<Grid>,
    /// Index of each grid's first run.
    pub offsets: Vec<u64>,
    /// Total number of runs.
    pub total: u64,
    /// Every swept parameter (union over grids, first appearance first).
    pub swept: Vec<Param>,
    /// What each combination is.
    pub study: Study,
    /// The indices to compute once a sampled sweep is complete.
    pub sensitivity: Option<super::sample::Sensitivity>,
    /// Every vehicle of a vehicle axis, by id, with the spec's overrides applied.
    pub vehicles: Vec<NamedVehicle>,
    /// Every value of a tyre axis, by id: the reference as written, and the file (`None`
    /// for the 1987 formula).
    pub tyres: Vec<(String, Option<crate::model::tir::TyreFile>)>,
    /// δ_0.3g (handwheel deg) of each vehicle that needs it, computed once.
    pub delta03g:
        std::sync::Arc<crate::scenario::cache::PerVehicle<Result<f64, crate::scenario::Delta03gError>>>,
    /// SHA-256 of the resolved spec (hex): identifies the sweep's results.
    pub spec_hash: String,
    /// The resolved spec as JSON (what the hash covers).
    pub resolved: serde_json::Value,
}

/// One run of a plan.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Position in the plan.
    pub index: u64,
    /// Which grid it belongs to.
    pub grid: usize,
    /// The swept values, in the grid's axis order.
    pub values: Vec<(Param, Value)>,
    /// The row's block of a Saltelli design (`A`, `AB_j`, `BA_j`, `B`).
    pub block: Option<Block>,
    /// The resolved run, or why it could not be resolved.
    pub input: Result<RunInput, crate::sweep::error::RunError>,
}

/// What a plan reads besides the spec: the steering table and vehicle files.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// The steering table, if the manoeuvre is a table.
    pub table: Option<SteerTable>,
    /// Vehicle files by the reference written in the spec.
    pub vehicle_files: BTreeMap<String, VehicleParams>,
    /// Tyre property files by the reference written in the spec.
    pub tyre_files: crate::scenario::vehicles::TyreFiles,
}

impl Plan {
    /// Every manoeuvre kind its runs can have.
    pub fn manoeuvre_kinds(&self) -> Vec<ManoeuvreKind> {
        manoeuvre_kinds(&self.base, &self.grids)
    }

    /// Whether some of its runs use a tyre property file.
    pub fn has_tyre_files(&self) -> bool {
        self.base.vehicle.has_tyre_files()
            || self.vehicles.iter().any(|v| v.params.has_tyre_files())
            || self.tyres.iter().any(|(_, f)| f.is_some())
    }

    /// Whether some of its runs have forward speed as a state: a speed program other than
    /// constant, in the spec, by its kind or on an axis.
    pub fn has_speed_states(&self) -> bool {
        speed_modes(&self.base, &self.grids).iter().any(|m| *m != crate::model::speed::SpeedMode::Constant)
    }

    /// Whether some of its runs are closed-loop lane changes.
    pub fn has_lane_changes(&self) -> bool {
        self.manoeuvre_kinds().iter().any(|k| k.standard().is_some())
    }
}

impl Plan {
    /// Validates `spec` (with the files it names already read into `inputs`) into a plan;
    /// returns every problem found otherwise.
    pub fn from_spec(spec: &SpecFile, inputs: Inputs, max_runs: u64) -> Result<Plan, Vec<Problem>> {
        let Inputs { table, vehicle_files, tyre_files } = inputs;
        let mut ctx = Vehicles {
            files: &vehicle_files,
            tyre_files: &tyre_files,
            overrides: toml::Table::new(),
            list: Vec::new(),
            tyres: Vec::new(),
        };
        let mut problems = Vec::new();
        check_name(&spec.name, &mut problems);
        let speed_kmh = speed(spec, &mut problems);
        let base_vehicle = base_vehicle(spec, &mut ctx, &mut problems);
        let base = Base {
            vehicle_name: base_vehicle.name,
            vehicle: base_vehicle.params,
            manoeuvre: spec.manoeuvre.clone(),
            speed_kmh,
            config: config(spec, &mut problems),
            table,
        };
        let grids = grids(spec, &mut ctx, &mut problems);
        check_manoeuvres(&base, &grids, &mut problems);
        let study = study(spec, &grids, &mut problems);
        check_cone_strike(&study, &manoeuvre_kinds(&base, &grids), &mut problems);
        let sensitivity = super::sample::sensitivity(spec, &grids, &metrics_of(&study), &mut problems);
        check_integrator_axes(spec, &base, &grids, &mut problems);
        let total = grids.iter().fold(0u64, |n, g| n.saturating_add(g.len()));
        if total > max_runs {
            problems.push(Problem::new(
                KeyPath::root(),
                format!(
                    "the sweep has {total} runs, more than the cap of {max_runs} (use --max-runs to lift it)"
                ),
            ));
        }
        if !problems.is_empty() {
            return Err(problems);
        }
        let (vehicles, tyres) = (ctx.list, ctx.tyres);
        let mut resolved = resolved_json(spec, &base, &grids, &study, &vehicles);
        if !manoeuvre_kinds(&base, &grids).iter().any(|k| k.standard().is_some()) {
            strip_outline(&mut resolved);
        }
        add_sample(&mut resolved, &grids, sensitivity.as_ref());
        if !tyres.is_empty() {
            resolved["tyres"] = serde_json::to_value(&tyres).expect("JSON of plain data");
        }
        let spec_hash = hex(&Sha256::digest(serde_json::to_vec(&resolved).expect("JSON of plain data")));
        Ok(Plan {
            name: spec.name.clone(),
            description: spec.description.clone(),
            offsets: offsets(&grids),
            swept: swept(&grids),
            base,
            grids,
            total,
            study,
            sensitivity,
            vehicles,
            tyres,
            delta03g: Default::default(),
            spec_hash,
            resolved,
        })
    }
}

/// The index of each grid's first run.
fn offsets(grids: &[Grid]) -> Vec<u64> {
    grids
        .iter()
        .scan(0u64, |acc, g| {
            let first = *acc;
            *acc += g.len();
            Some(first)
        })
        .collect()
}

/// The swept parameters, each once, in the order they first appear.
fn swept(grids: &[Grid]) -> Vec<Param> {
    let mut swept: Vec<Param> = Vec::new();
    for p in grids.iter().flat_map(|g| g.varied()) {
        if !swept.iter().any(|q| q.path() == p.path()) {
            swept.push(p);
        }
    }
    swept
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::vehicle::Kernel;

    fn plan(text: &str) -> Result<Plan, Vec<Problem>> {
        let spec: SpecFile = toml::from_str(text).unwrap();
        Plan::from_spec(&spec, Inputs::default(), 1_000_000)
    }

    const TWO_GRIDS: &str = "name = \"t\"\n[manoeuvre]\nkind = \"case1\"\n\
        [[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [40, 60, 80]\n\
        [[grid]]\nname = \"tall\"\n[[grid.axis]]\nparam = \"height_m\"\nvalues = [0.5, 0.9]\n\
        [[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [50, 70]\n";

    #[test]
    fn grids_are_numbered_in_order_and_runs_located_in_them() {
        let p = plan(TWO_GRIDS).unwrap();
        assert_eq!(p.total, 3 + 4);
        assert_eq!(p.offsets, vec![0, 3]);
        assert_eq!(p.grids[0].name, "grid0");
        assert_eq!(p.grids[1].name, "tall");
        assert_eq!((p.locate(2), p.locate(3), p.locate(6)), ((0, 2), (1, 0), (1, 3)));
        // Each swept parameter once, in the order it first appears.
        let paths: Vec<String> = p.swept.iter().map(|s| s.path()).collect();
        assert_eq!(paths, ["speed_kmh", "height_m"]);
    }

    #[test]
    fn every_problem_is_reported_at_once() {
        let text = "name = \"a b\"\nspeed_kmh = 900\n[manoeuvre]\nkind = \"case1\"\n[sim]\nintegrator = \"dopri5\"\n\
            [[axis]]\nparam = \"dt_s\"\nvalues = [0.001]\n[[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [40]\n";
        let keys: Vec<String> = plan(text).unwrap_err().iter().map(|p| p.path.to_string()).collect();
        for key in ["name", "speed_kmh", "grid"] {
            assert!(keys.iter().any(|k| k == key), "{key} missing in {keys:?}");
        }
    }

    #[test]
    fn an_integrator_axis_needs_its_integrator() {
        let text = "name = \"r\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nintegrator = \"rk4\"\n\
            [[axis]]\nparam = \"rtol\"\nvalues = [1e-6, 1e-8]\n";
        let problems = plan(text).unwrap_err();
        assert!(
            problems.iter().any(|p| p.message.contains("needs sim.integrator = \"dopri5\"")),
            "{problems:?}"
        );
    }

    #[test]
    fn sim_settings_are_checked_each_with_its_key() {
        let text = "name = \"k\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nkernel = \"avx\"\nkinematics = \"sideways\"\n\
            integrator = \"rk4\"\nrtol = 1e-8\n";
        let problems = plan(text).unwrap_err();
        let said: Vec<String> = problems.iter().map(|p| format!("{}: {}", p.path, p.message)).collect();
        assert_eq!(
            said,
            [
                "sim.rtol: does not apply to integrator rk4 (use dt_s)",
                "sim.kinematics: `sideways` is not one of: body, paper",
                "sim.kernel: `avx` is not one of: simd, scalar",
            ]
        );
        let ok = plan("name = \"k\"\n[manoeuvre]\nkind = \"case1\"\n[sim]\nkernel = \"scalar\"\n").unwrap();
        assert_eq!(ok.base.config.kernel, Kernel::Scalar);
    }

    #[test]
    fn the_run_cap_is_a_problem_with_the_way_out() {
        let spec: SpecFile = toml::from_str(TWO_GRIDS).unwrap();
        let problems = Plan::from_spec(&spec, Inputs::default(), 6).unwrap_err();
        assert!(
            problems[0].message.contains("7 runs, more than the cap of 6 (use --max-runs"),
            "{problems:?}"
        );
    }
}
