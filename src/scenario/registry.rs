//! The parameter registry: every settable quantity of a run — the run settings, the
//! manoeuvre's parameters, the ISO 3888 driver's and the vehicle's — in one list, each
//! with its key, unit, allowed range, default, doc, the kinds it applies to, and where
//! it is written in a spec. The tables themselves live with the layer that owns the
//! values ([`crate::sim::settings`], [`super::manoeuvre::PARAMETERS`],
//! [`crate::model::driver::SETTINGS`], [`crate::model::params::FIELDS`]); this module
//! gathers them for everything that lists, documents or checks parameters.

use super::manoeuvre::{self, AMPLITUDE_DEG, AMPLITUDE_X_DELTA03G, HANDWHEEL_AMPLITUDE_DEG};
use super::ManoeuvreKind;
use crate::model::params::{VehicleParams, FIELDS};
use crate::model::quantity::Quantity;
use serde::Serialize;

/// Which part of a run a quantity belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Group {
    /// Speed, duration and integrator settings.
    Run,
    /// The steering input.
    Manoeuvre,
    /// The ISO 3888 closed-loop driver (a manoeuvre parameter of the closed-loop kinds).
    Driver,
    /// The speed program (a manoeuvre parameter of every kind).
    Speed,
    /// The vehicle and its tyre.
    Vehicle,
}

impl Group {
    /// The group's name in listings.
    pub fn name(self) -> &'static str {
        match self {
            Group::Run => "run",
            Group::Manoeuvre => "manoeuvre",
            Group::Driver => "driver",
            Group::Speed => "speed",
            Group::Vehicle => "vehicle",
        }
    }
}

/// One settable quantity as the registry lists it.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The part of the run it belongs to.
    pub group: Group,
    /// Key, unit, range and doc.
    pub quantity: Quantity,
    /// The default in words (kind-dependent defaults are spelled out; "by kind" where the
    /// kind decides, as for the amplitude).
    pub default: String,
    /// The default as a number, where there is one.
    pub default_value: Option<f64>,
    /// The manoeuvre kinds that read it; empty: every kind.
    pub kinds: Vec<ManoeuvreKind>,
    /// Where a spec writes it: `speed_kmh`, `[sim] t_end_s`, `[manoeuvre] dwell_s`,
    /// `[vehicle] height_m`.
    pub toml: String,
    /// The name an axis, a `[sample]` parameter or a search gives it (`manoeuvre.dwell_s`),
    /// if it can be swept.
    pub axis: Option<String>,
}

impl Entry {
    /// The key.
    pub fn key(&self) -> &'static str {
        self.quantity.key
    }
}

/// Every entry: run settings, manoeuvre parameters, the driver's, the vehicle's.
pub fn entries() -> Vec<Entry> {
    let mut all = run_entries();
    all.extend(manoeuvre_entries());
    all.extend(vehicle_entries());
    all
}

/// The entry whose key (or axis name) is `key`.
pub fn find(key: &str) -> Option<Entry> {
    entries().into_iter().find(|e| e.key() == key || e.axis.as_deref() == Some(key))
}

fn run_entries() -> Vec<Entry> {
    use crate::sim::settings::{SETTINGS, SPEED_KMH, TRACE_RATE_HZ};
    SETTINGS
        .iter()
        .map(|(q, default)| {
            let toml = match q.key {
                k if k == SPEED_KMH.key => k.to_string(),
                k if k == TRACE_RATE_HZ.key => "[trace] rate_hz".to_string(),
                k => format!("[sim] {k}"),
            };
            let sweepable = ["speed_kmh", "t_end_s", "dt_s", "rtol"].contains(&q.key);
            Entry {
                group: Group::Run,
                quantity: *q,
                default: default.to_string(),
                default_value: Some(*default),
                kinds: Vec::new(),
                toml,
                axis: sweepable.then(|| q.key.to_string()),
            }
        })
        .collect()
}

fn manoeuvre_entries() -> Vec<Entry> {
    let amplitude = [AMPLITUDE_DEG, HANDWHEEL_AMPLITUDE_DEG, AMPLITUDE_X_DELTA03G].map(|q| Entry {
        group: Group::Manoeuvre,
        quantity: q,
        default: "by kind".to_string(),
        default_value: None,
        kinds: Vec::new(),
        toml: format!("[manoeuvre] {}", q.key),
        axis: Some(q.key.to_string()),
    });
    let speed = |p: &manoeuvre::Parameter| manoeuvre::SPEED_PARAMETERS.iter().any(|(q, _)| q == p);
    let parameters = manoeuvre::PARAMETERS.iter().map(move |p| Entry {
        group: match (manoeuvre::DRIVER_PARAMETERS.contains(p), speed(p)) {
            (true, _) => Group::Driver,
            (_, true) => Group::Speed,
            _ => Group::Manoeuvre,
        },
        quantity: p.setting.quantity,
        default: match p == &manoeuvre::SPEED_START_S {
            true => manoeuvre::SPEED_START_DEFAULT.to_string(),
            false => p.default_text(),
        },
        default_value: Some(p.setting.default),
        kinds: match p.kinds.len() == ManoeuvreKind::ALL.len() {
            true => Vec::new(),
            false => p.kinds.to_vec(),
        },
        toml: format!("[manoeuvre] {}", p.key()),
        axis: Some(format!("manoeuvre.{}", p.key())),
    });
    amplitude.into_iter().chain(parameters).collect()
}

fn vehicle_entries() -> Vec<Entry> {
    let d = VehicleParams::default();
    FIELDS
        .iter()
        .map(|f| Entry {
            group: Group::Vehicle,
            quantity: f.quantity(),
            default: f.get(&d).to_string(),
            default_value: Some(f.get(&d)),
            kinds: Vec::new(),
            toml: match f.name.strip_prefix("tyre.") {
                Some(coefficient) => format!("[vehicle.tyre] {coefficient}"),
                None => format!("[vehicle] {}", f.name),
            },
            axis: Some(f.name.to_string()),
        })
        .collect()
}

/// The kinds an entry applies to, in words ("all" for every kind).
pub fn kinds_text(e: &Entry) -> String {
    match e.kinds.is_empty() {
        true => "all".to_string(),
        false => e.kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(", "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_and_defaults_allowed() {
        let all = entries();
        let mut keys: Vec<_> = all.iter().map(|e| e.key()).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), all.len(), "one entry per key");
        for e in &all {
            if let Some(d) = e.default_value {
                assert!(e.quantity.allowed.contains(d), "{}: default {d} outside its range", e.key());
            }
        }
    }

    #[test]
    fn kind_defaults_are_listed() {
        let e = find("manoeuvre.handwheel_rate_deg_s").expect("an entry");
        assert_eq!(e.default, "720 (13.5 for slowly_increasing_steer, 500 for step_steer)");
        assert_eq!(find("preview_time_s").map(|e| e.group), Some(Group::Driver));
    }
}
