//! What is computed from runs, beyond one run's summary.
//!
//! - [`boundary`]: the cells that a metric's level set crosses in 2 to 4 inputs, by
//!   multi-dimensional bisection of a lattice;
//! - [`threshold`]: the lowest value of one parameter at which a criterion is met
//!   (rollover, wheel lift, |RI| at least x), by scan and bisection;
//! - [`calibrate`]: the value of one parameter that makes a metric equal a target;
//! - [`handling`]: steady-state handling — gradients, the steady limit, the diagram;
//! - [`rollover_test`]: the NHTSA-style fishhook report;
//! - [`lane_change`]: the highest speed that passes an ISO 3888 track, closed loop;
//! - [`tyre`]: a `.tir` tyre's forces and moments over loads, slip angles, inclinations
//!   and pressures.

pub mod boundary;
pub mod calibrate;
pub mod error;
pub mod handling;
pub mod lane_change;
pub mod rollover_test;
pub mod threshold;
pub mod tyre;

pub use error::Error;
