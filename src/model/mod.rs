//! The physics: pure numerics with no I/O, threads or serialisation of results.
//!
//! - [`quantity`]: what the parameter registry knows of a settable number (key, unit,
//!   range, default, doc, accessors);
//! - [`params`]: vehicle parameters (the paper's Table 1) and their validation;
//! - [`library`]: named vehicles (the paper's sedan, three CommonRoad/DOT sets);
//! - [`tyre`]: the 1987 Magic Formula;
//! - [`tir`]: tyres from `.tir` property files (MF 5.2, 6.1, 6.2), the reader and the lateral force;
//! - [`wheels`]: the tyres as the vehicle wears them (model per axle, camber, pressure);
//! - [`vehicle`]: state layout, per-run constants and the right-hand side;
//! - [`manoeuvre`]: steering inputs;
//! - [`speed`]: speed programs (constant, coast, brake, hold);
//! - [`course`], [`driver`]: the ISO 3888 tracks and the path-following driver;
//! - [`steady`]: steady-state equilibrium and the static stability measures;
//! - [`turn`]: steady turns of the full dynamic model (every rate zero);
//! - [`units`]: reporting values as the decimals the user wrote;
//! - [`shown`]: numbers as a person reads them (terminal, report tables, chart labels).

pub mod course;
pub mod driver;
pub mod lanes;
pub mod library;
pub mod manoeuvre;
pub mod params;
pub mod quantity;
pub mod shown;
pub mod speed;
pub mod steady;
pub mod steer_table;
pub mod tir;
pub mod turn;
pub mod tyre;
pub mod units;
pub mod vehicle;
pub mod wheels;
