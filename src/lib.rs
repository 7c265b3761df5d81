//! # rollsweep
//!
//! A batch engine for vehicle rollover maps. It simulates the 10-DOF vehicle of Nguyen &
//! Nguyen, "Investigate the Relationship between the Vehicle Roll Angle and Other Factors
//! When Steering", *Modelling and Simulation in Engineering* (2023), doi:10.1155/2023/6069078
//! — sprung-mass heave, roll and pitch, four wheel masses, lateral and yaw motion — with
//! the 1987 Magic Formula tyre, over grids of thousands of runs.
//!
//! Layout:
//! - [`model`]: the physics (parameters, tyre, vehicle, steering inputs), pure numerics;
//! - [`integrate`]: RK4 and Dormand–Prince with dense output and event location;
//! - [`sim`]: one run, inputs → summary (+ trace).

pub mod error;
pub mod input;
pub mod integrate;
pub mod model;
pub mod output;
pub mod scenario;
pub mod shard;
pub mod sim;

pub use error::{Error, Result};
pub mod bench;
pub mod cache;
pub mod calibrate;
pub mod engine;
pub mod figures;
pub mod handling;
pub mod jobs;
pub mod nhtsa;
pub mod plot;
pub mod progress;
pub mod report;
pub mod rollover_test;
pub mod sweep;
pub mod threshold;
pub mod vehicles;
