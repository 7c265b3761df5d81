//! A run described in a user's terms — manoeuvre kind by name, angles in degrees, speed in
//! km/h — and its checked resolution into model inputs. The CLI and sweep specs share it.
//!
//! - [`kind`]: the manoeuvre kinds by name and their choices;
//! - [`manoeuvre`]: a steering input as written, its parameter table, its resolution;
//! - [`request`]: one run as asked for, and the description every output carries;
//! - [`registry`]: every settable quantity, gathered from the layers that own them;
//! - [`vehicles`]: the vehicle library by name, and vehicle files;
//! - [`input`]: steering tables (CSV), and where a key sits in a TOML file;
//! - [`nhtsa`]: δ_0.3g, the unit of the NHTSA manoeuvres' amplitudes;
//! - [`cache`]: values computed once per vehicle.

pub mod cache;
pub mod error;
pub mod input;
pub mod kind;
pub mod manoeuvre;
pub mod nhtsa;
pub mod registry;
pub mod request;
pub mod vehicles;

pub use error::{Delta03gError, Error, FieldError, Result};
pub use kind::{
    Direction, ManoeuvreKind, ReversalKind, CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG,
    NHTSA_AMPLITUDE_X_DELTA03G, SINE_WITH_DWELL_MAX_HANDWHEEL_DEG,
};
pub use manoeuvre::{ManoeuvreSpec, Steering};
pub use request::{RunDescription, RunRequest};
