//! Values computed once per vehicle (static measures, δ_0.3g) and shared by every run of
//! that vehicle. Each entry is computed by the first thread that asks; others asking
//! meanwhile wait for it instead of computing it again. The values are pure functions of
//! the vehicle, so results do not depend on which thread computed them.

use crate::model::params::{VehicleParams, FIELDS};
use std::collections::HashMap;
use std::fmt;
use std::sync::{Arc, Mutex, OnceLock};

/// What identifies a vehicle: every scalar parameter's bits and its tyre files' digests.
type Key = (Vec<u64>, [Option<String>; 2]);

/// A per-vehicle memo of `T`.
pub struct PerVehicle<T> {
    map: Mutex<HashMap<Key, Arc<OnceLock<T>>>>,
}

impl<T> Default for PerVehicle<T> {
    fn default() -> Self {
        Self { map: Mutex::new(HashMap::new()) }
    }
}

impl<T> fmt::Debug for PerVehicle<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.map.lock().map(|m| m.len()).unwrap_or(0);
        write!(f, "PerVehicle({n} vehicles)")
    }
}

impl<T: Clone> PerVehicle<T> {
    /// The value for `p`, computing it with `compute` the first time.
    pub fn get(&self, p: &VehicleParams, compute: impl FnOnce(&VehicleParams) -> T) -> T {
        let files = p.tyre_digests().map(|d| d.map(str::to_string));
        let key: Key = (FIELDS.iter().map(|f| f.get(p).to_bits()).collect(), files);
        let entry = self.map.lock().expect("cache lock").entry(key).or_default().clone();
        entry.get_or_init(|| compute(p)).clone()
    }
}
