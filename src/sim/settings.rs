//! The run settings of the parameter registry: speed, duration, integrator and trace
//! rate, each with its key, unit, range and default, and the checks of a [`SimConfig`]
//! that read them.

use super::{SimConfig, SimError, DEFAULT_DT_S, DEFAULT_H_MAX_S, DEFAULT_RTOL, DEFAULT_TRACE_RATE_HZ};
use crate::integrate::Method;
use crate::model::quantity::{Allowed, Quantity};

/// Forward speed (km/h); the entry speed of a run.
pub const SPEED_KMH: Quantity = Quantity {
    key: "speed_kmh",
    unit: "km/h",
    doc: "forward speed",
    allowed: Allowed::AboveUpTo(0.0, 500.0),
};
/// Simulated duration (s).
pub const T_END_S: Quantity = Quantity {
    key: "t_end_s",
    unit: "s",
    doc: "simulated duration",
    allowed: Allowed::AboveUpTo(0.0, 3600.0),
};
/// The RK4 step (s).
pub const DT_S: Quantity =
    Quantity { key: "dt_s", unit: "s", doc: "fixed RK4 step", allowed: Allowed::AboveUpTo(0.0, 0.1) };
/// Dormand–Prince's relative tolerance.
pub const RTOL: Quantity = Quantity {
    key: "rtol",
    unit: "1",
    doc: "Dormand-Prince relative tolerance",
    allowed: Allowed::Between(1e-14, 1e-2),
};
/// Dormand–Prince's largest step (s).
pub const H_MAX_S: Quantity = Quantity {
    key: "h_max_s",
    unit: "s",
    doc: "Dormand-Prince largest step",
    allowed: Allowed::AboveUpTo(0.0, 1.0),
};
/// The trace's sample rate (Hz).
pub const TRACE_RATE_HZ: Quantity = Quantity {
    key: "trace_rate_hz",
    unit: "Hz",
    doc: "trace sample rate",
    allowed: Allowed::AboveUpTo(0.0, 100_000.0),
};

/// Air density for the aerodynamic drag (kg/m³).
pub const AIR_DENSITY_KG_M3: Quantity = Quantity {
    key: "air_density_kg_m3",
    unit: "kg/m^3",
    doc: "air density for the aerodynamic drag, where speed is a state",
    allowed: Allowed::AboveUpTo(0.0, 10.0),
};

/// Forward speed of a run when none is given (km/h).
pub const DEFAULT_SPEED_KMH: f64 = 60.0;
/// Simulated duration of a run when none is given (s).
pub const DEFAULT_T_END_S: f64 = 12.0;

/// Every run setting with its default, in the order `rollsweep params` lists them.
pub const SETTINGS: [(Quantity, f64); 7] = [
    (SPEED_KMH, DEFAULT_SPEED_KMH),
    (T_END_S, DEFAULT_T_END_S),
    (DT_S, DEFAULT_DT_S),
    (RTOL, DEFAULT_RTOL),
    (H_MAX_S, DEFAULT_H_MAX_S),
    (TRACE_RATE_HZ, DEFAULT_TRACE_RATE_HZ),
    (AIR_DENSITY_KG_M3, crate::model::vehicle::DEFAULT_AIR_DENSITY_KG_M3),
];

/// The default of the run setting `q` (one of [`SETTINGS`]).
pub fn default_of(q: &Quantity) -> f64 {
    SETTINGS.iter().find(|(s, _)| s.key == q.key).map(|(_, d)| *d).expect("a run setting")
}

/// `value` of `q`, or the error that names its key, unit and range.
pub fn check(q: &Quantity, value: f64) -> Result<(), SimError> {
    match q.allowed.contains(value) {
        true => Ok(()),
        false => Err(SimError::Setting { field: q.key, value, allowed: q.allowed_text() }),
    }
}

/// Every setting of `cfg` that is out of range, in [`SETTINGS`] order.
pub fn problems(cfg: &SimConfig) -> Vec<SimError> {
    let mut checks = vec![(T_END_S, cfg.t_end_s)];
    match cfg.method {
        Method::Rk4 { dt_s } => checks.push((DT_S, dt_s)),
        Method::Dopri5 { rtol, h_max_s } => checks.extend([(RTOL, rtol), (H_MAX_S, h_max_s)]),
    }
    checks.extend(cfg.trace_rate_hz.map(|r| (TRACE_RATE_HZ, r)));
    checks.push((AIR_DENSITY_KG_M3, cfg.air_density_kg_m3));
    checks.iter().filter_map(|(q, v)| check(q, *v).err()).collect()
}
