//! # rollsweep
//!
//! A batch engine for vehicle rollover maps. It simulates the 10-DOF vehicle of Nguyen &
//! Nguyen, "Investigate the Relationship between the Vehicle Roll Angle and Other Factors
//! When Steering", *Modelling and Simulation in Engineering* (2023), doi:10.1155/2023/6069078
//! — sprung-mass heave, roll and pitch, four wheel masses, lateral and yaw motion — with
//! the 1987 Magic Formula tyre, over grids of thousands of runs.
//!
//! Layers, from the bottom up ([`stats`], sampling designs and sensitivity estimators,
//! sits beside [`model`] at the bottom). Each folder imports only from the ones above it in this
//! list (there is no import circle; `docs/architecture.md` draws the graph and follows
//! one run from the command line to the right-hand side and back to Parquet):
//! - [`model`]: the physics (parameters, tyre, vehicle, steering inputs, steady turns),
//!   pure numerics;
//! - [`integrate`]: RK4 and Dormand–Prince with dense output and event location;
//! - [`sim`]: one run, inputs → summary (+ trace);
//! - [`scenario`]: a run as the user describes it — manoeuvres by name, the vehicle
//!   library and vehicle files, steering tables, δ_0.3g — resolved into model inputs;
//! - [`analysis`]: what is computed from runs — threshold searches, calibration, steady
//!   handling, the NHTSA-style rollover test;
//! - [`sweep`]: sweep specs, their validation and the plan of runs decoded by index;
//! - [`output`]: Parquet schemas in one place, atomic writes, the manifest;
//! - [`engine`]: chunks on rayon, part files, resume, locks, shards and merge;
//! - [`jobs`]: what one item of a plan is (a run, a search, a calibration);
//! - [`sensitivity`]: Sobol' and Morris indices of a finished sampled dataset;
//! - [`plot`]: the charts of results directories;
//! - [`report`]: one self-contained HTML page of a results directory;
//! - [`request`]: typed requests (a simulation, a threshold search, a calibration, a
//!   lane change, a sweep) that the command line parses into and Python fills from keywords;
//! - [`error`]: the library's top-level error, into which each layer's own error
//!   converts (`#[from]`): [`sim::SimError`], [`scenario::Error`], [`sweep::Error`],
//!   [`output::Error`], [`engine::Error`], [`plot::Error`];
//! - [`cli`]: the command line — clap definitions, terminal reports, the progress bar,
//!   the benchmark, the README's figures. The binary only parses, calls and maps errors.
//!
//! The main entry points: [`sim::simulate`] runs one simulation, [`sweep::load`] reads and
//! validates a sweep spec into a [`sweep::plan::Plan`], [`jobs::run_plan`] runs a plan
//! into a results directory, and [`scenario::vehicles::resolve`] finds a library vehicle
//! or reads a vehicle file.

#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod engine;
pub mod error;
pub mod integrate;
pub mod jobs;
pub mod model;
pub mod output;
pub mod plot;
pub mod report;
pub mod request;
pub mod scenario;
pub mod sensitivity;
pub mod sim;
pub mod stats;
pub mod sweep;

pub use engine::{Options, Report};
pub use error::{Error, Result};
pub use jobs::run_plan;
pub use model::library;
pub use scenario::vehicles::{resolve as resolve_vehicle, NamedVehicle};
pub use sim::{simulate, RunInput, RunOutput, SimConfig};
pub use sweep::{load as load_sweep, plan::Plan};
