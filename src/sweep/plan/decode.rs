//! Decoding: run `index` is located in its grid, its swept values are decoded from the
//! index, and they are applied to the base run. Nothing is stored per run.

use super::{Plan, PlannedRun};
use crate::integrate::Method;
use crate::model::manoeuvre::Manoeuvre;
use crate::model::params::VehicleParams;
use crate::scenario::ManoeuvreSpec;
use crate::scenario::Steering;
use crate::sim::{RunInput, SimConfig};
use crate::sweep::error::RunError;
use crate::sweep::grid::{Param, Value};

impl Plan {
    /// The grid holding run `index`, and the run's index inside it.
    pub fn locate(&self, index: u64) -> (usize, u64) {
        let g = self.offsets.partition_point(|&o| o <= index) - 1;
        (g, index - self.offsets[g])
    }

    /// Resolves run `index` (< `total`).
    pub fn run(&self, index: u64) -> PlannedRun {
        let (g, local) = self.locate(index);
        let mut values = Vec::new();
        let block = self.grids[g].decode(local, &mut values);
        let input = self.resolve(&values);
        PlannedRun { index, grid: g, values, block, input }
    }

    /// The vehicle name of a run with these swept values.
    pub fn vehicle_name(&self, values: &[(Param, Value)]) -> &str {
        match values.iter().find(|(p, _)| *p == Param::Vehicle) {
            Some((_, Value::Veh(id))) => &self.vehicles[*id as usize].name,
            _ => &self.base.vehicle_name,
        }
    }

    /// Applies swept values to the base run and builds its manoeuvre.
    pub fn resolve(&self, values: &[(Param, Value)]) -> Result<RunInput, RunError> {
        self.build(self.apply(values))
    }

    /// Applies swept values to the base run: the vehicle first (it replaces every vehicle
    /// parameter), then everything else.
    pub(super) fn apply(&self, values: &[(Param, Value)]) -> State {
        let b = &self.base;
        let mut vehicle = match values.iter().find(|(p, _)| *p == Param::Vehicle) {
            Some((_, Value::Veh(id))) => self.vehicles[*id as usize].params.clone(),
            _ => b.vehicle.clone(),
        };
        let mut m = b.manoeuvre.clone();
        let mut speed_kmh = b.speed_kmh;
        let mut config = b.config;
        let mut misfit = None;
        for (p, v) in values {
            match (p, v) {
                (Param::SpeedKmh, Value::Num(x)) => speed_kmh = *x,
                (Param::AmplitudeDeg, Value::Num(x)) => m.set_amplitude(Some(*x), None, None),
                (Param::HandwheelAmplitudeDeg, Value::Num(x)) => m.set_amplitude(None, Some(*x), None),
                (Param::AmplitudeXDelta03g, Value::Num(x)) => m.set_amplitude(None, None, Some(*x)),
                (Param::Manoeuvre, Value::Kind(k)) => m.kind = *k,
                (Param::Kinematics, Value::Kin(k)) => config.kinematics = *k,
                (Param::SpeedMode, Value::Speed(mode)) => m.speed = Some(*mode),
                (Param::ManoeuvreParam(p), Value::Num(x)) => m.set_parameter(p, *x),
                (Param::DtS, Value::Num(x)) => config.method = Method::Rk4 { dt_s: *x },
                (Param::Rtol, Value::Num(x)) => {
                    if let Method::Dopri5 { h_max_s, .. } = config.method {
                        config.method = Method::Dopri5 { rtol: *x, h_max_s };
                    }
                }
                (Param::TEndS, Value::Num(x)) => config.t_end_s = *x,
                (Param::VehicleParam(f), Value::Num(x)) => f.set(&mut vehicle, *x),
                (Param::Vehicle, Value::Veh(_)) => {}
                (Param::Tyre(axles), Value::Tyre(id)) => {
                    let file = &self.tyres[*id as usize].1;
                    let (front, rear) = axles.sets();
                    if front {
                        vehicle.tyre_front = file.clone();
                    }
                    if rear {
                        vehicle.tyre_rear = file.clone();
                    }
                }
                _ => {
                    misfit.get_or_insert_with(|| RunError::Misfit {
                        value: v.to_string(),
                        param: p.to_string(),
                    });
                }
            }
        }
        State { vehicle, manoeuvre: m, speed_kmh, config, misfit }
    }

    /// Builds a run's manoeuvre into the run's input.
    pub(super) fn build(&self, state: State) -> Result<RunInput, RunError> {
        let manoeuvre = self.manoeuvre(&state)?;
        let speed =
            state.manoeuvre.speed_program(state.speed_kmh, "manoeuvre.").map_err(RunError::Manoeuvre)?;
        let State { vehicle, speed_kmh, mut config, .. } = state;
        config.speed = speed;
        Ok(RunInput { vehicle, manoeuvre, speed_kmh, config })
    }

    /// The manoeuvre of a run in `state`, built with its vehicle's steering ratio and,
    /// where the amplitude needs it, its δ_0.3g.
    pub(super) fn manoeuvre(&self, state: &State) -> Result<Manoeuvre, RunError> {
        if let Some(e) = &state.misfit {
            return Err(e.clone());
        }
        let vehicle = &state.vehicle;
        let delta03g =
            || self.delta03g.get(vehicle, |v| crate::scenario::nhtsa::delta_03g(v).map(|d| d.handwheel_deg));
        let circle =
            |radius_m| crate::scenario::manoeuvre::circle_steer_deg(vehicle, state.speed_kmh, radius_m);
        let steering =
            Steering { ratio: vehicle.steering_ratio, delta03g_deg: &delta03g, circle_deg: &circle };
        state.manoeuvre.build(self.base.table.as_ref(), &steering, "manoeuvre.").map_err(RunError::Manoeuvre)
    }
}

/// A run with its swept values applied, before its manoeuvre is built.
pub(super) struct State {
    pub vehicle: VehicleParams,
    pub manoeuvre: ManoeuvreSpec,
    pub speed_kmh: f64,
    pub config: SimConfig,
    /// A value that does not fit its parameter (validation prevents it).
    pub misfit: Option<RunError>,
}
