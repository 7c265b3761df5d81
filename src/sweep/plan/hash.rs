//! The resolved spec (the base run in full and every axis's values), whose hash
//! identifies a sweep, and the per-run keys: `run_id` (row key) and `run_hash` (content).

use super::{Base, Study};
use crate::integrate::Method;
use crate::model::params;
use crate::scenario::vehicles::NamedVehicle;
use crate::sim::RunInput;
use crate::sweep::grid::Grid;
use crate::sweep::spec::SpecFile;
use sha2::{Digest, Sha256};

/// Removes the body outline from every vehicle in a resolved spec: it changes no
/// open-loop run, so a sweep without lane changes keeps the hash it had before vehicles
/// had an outline (as [`run_hash`] leaves it out of such runs).
pub(super) fn strip_outline(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(map) => {
            if map.contains_key("steering_ratio") {
                for key in params::OUTLINE_FIELDS {
                    map.remove(key);
                }
            }
            map.values_mut().for_each(strip_outline);
        }
        serde_json::Value::Array(items) => items.iter_mut().for_each(strip_outline),
        _ => {}
    }
}

/// The spec as resolved: the base run in full and every axis's values. Its hash
/// identifies the sweep, so editing comments or formatting does not change it.
pub(super) fn resolved_json(
    spec: &SpecFile,
    base: &Base,
    grids: &[Grid],
    study: &Study,
    vehicles: &[NamedVehicle],
) -> serde_json::Value {
    let grids: Vec<_> = grids
        .iter()
        .map(|g| {
            let dims: Vec<Vec<serde_json::Value>> = g
                .dims
                .iter()
                .map(|d| {
                    d.axes
                        .iter()
                        .map(|a| serde_json::json!({ "param": a.param.path(), "values": a.values }))
                        .collect()
                })
                .collect();
            serde_json::json!({ "name": g.name, "dims": dims })
        })
        .collect();
    let table = base
        .table
        .as_ref()
        .map(|t| serde_json::json!({ "times_s": t.times_s(), "angles_rad": t.angles_rad() }));
    serde_json::json!({
        "name": spec.name,
        "base": base,
        "table": table,
        "grids": grids,
        "study": study,
        "vehicles": vehicles,
    })
}

/// Adds the sampling design and the sensitivity settings to the resolved spec, where the
/// spec has them (so the hash of a spec without them is what it always was).
pub(super) fn add_sample(
    resolved: &mut serde_json::Value,
    grids: &[Grid],
    sensitivity: Option<&crate::sweep::sample::Sensitivity>,
) {
    if let Some(sample) = grids.iter().find_map(|g| g.sample.as_ref()) {
        resolved["sample"] = serde_json::to_value(sample).expect("JSON of plain data");
    }
    if let Some(s) = sensitivity {
        resolved["sensitivity"] = serde_json::to_value(s).expect("JSON of plain data");
    }
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The key of row `index` of the sweep whose resolved spec hashes to `spec_hash`: the
/// first 64 bits of SHA-256 over both, as 16 hex digits. Unique within a dataset (and,
/// as it covers the spec, across datasets), and the same in every session and shard.
pub fn run_id(spec_hash: &str, index: u64) -> String {
    let mut h = Sha256::new();
    h.update(spec_hash.as_bytes());
    h.update(index.to_le_bytes());
    hex(&h.finalize()[..8])
}

/// The content hash of a fully resolved run: the first 64 bits of SHA-256 over every
/// input that changes the physics (not the trace rate), as 16 hex digits. Two rows with
/// the same hash are the same simulation.
pub fn run_hash(input: &RunInput) -> String {
    let mut h = Sha256::new();
    // The body outline changes only closed-loop runs; leaving it out keeps every
    // open-loop hash what it was before the outline existed.
    let closed = input.manoeuvre.is_closed_loop();
    let v = &input.vehicle;
    let defaults = params::VehicleParams::default();
    // Likewise the longitudinal parameters change only runs whose speed is a state.
    let moving = input.config.speed.is_state();
    let counts = |f: &&params::Field| {
        (closed || !params::OUTLINE_FIELDS.contains(&f.name))
            && (moving || !params::LONGITUDINAL_FIELDS.contains(&f.name))
    };
    for f in params::FIELDS.iter().filter(counts) {
        // The tyre files' parameters count where they are set, and so do the files:
        // a run without them keeps the hash it had before they existed.
        if params::is_tyre_extension(f.name) {
            if f.get(v).to_bits() == f.get(&defaults).to_bits() {
                continue;
            }
            h.update(f.name.as_bytes());
        }
        h.update(f.get(v).to_bits().to_le_bytes());
    }
    for (axle, digest) in [b"tyre_front", b"tyre_rear\0"].into_iter().zip(v.tyre_digests()) {
        if let Some(digest) = digest {
            h.update(axle);
            h.update(digest.as_bytes());
        }
    }
    let mut bits = Vec::new();
    input.manoeuvre.parameter_bits(&mut bits);
    h.update(input.manoeuvre.kind().as_bytes());
    for b in bits {
        h.update(b.to_le_bytes());
    }
    h.update(input.speed_kmh.to_bits().to_le_bytes());
    let c = &input.config;
    h.update(c.t_end_s.to_bits().to_le_bytes());
    match c.method {
        Method::Rk4 { dt_s } => {
            h.update(b"rk4");
            h.update(dt_s.to_bits().to_le_bytes());
        }
        Method::Dopri5 { rtol, h_max_s } => {
            h.update(b"dopri5");
            h.update(rtol.to_bits().to_le_bytes());
            h.update(h_max_s.to_bits().to_le_bytes());
        }
    }
    h.update(c.kinematics.name().as_bytes());
    h.update([c.stop_at_rollover as u8]);
    if moving {
        h.update(b"speed");
        h.update(c.speed.mode.name().as_bytes());
        let mut bits = Vec::new();
        c.speed.parameter_bits(&mut bits);
        bits.push(c.air_density_kg_m3.to_bits());
        for b in bits {
            h.update(b.to_le_bytes());
        }
    }
    hex(&h.finalize()[..8])
}
