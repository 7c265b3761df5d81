//! The physics: pure numerics with no I/O, threads or serialisation of results.
//!
//! - [`params`]: vehicle parameters (the paper's Table 1) and their validation;
//! - [`tyre`]: the 1987 Magic Formula;
//! - [`vehicle`]: state layout, per-run constants and the right-hand side;
//! - [`manoeuvre`]: steering inputs;
//! - [`steady`]: steady-state equilibrium and the static stability measures.

pub mod manoeuvre;
pub mod params;
pub mod steady;
pub mod tyre;
pub mod vehicle;
