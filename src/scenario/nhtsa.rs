//! NHTSA's reference steering angle δ_0.3g: the handwheel angle at the first instant the
//! lateral acceleration reaches 0.3 g on a slowly increasing steer (13.5°/s handwheel from
//! t₀ = 1 s at 80 km/h), as the test reads it — including the car's lag behind a steady
//! state. It scales the fishhook's and the sine with dwell's amplitudes (6.5 × δ_0.3g).

use crate::integrate::{integrate, roots::first_crossing, Observer, Step};
use crate::model::manoeuvre::Manoeuvre;
use crate::model::params::VehicleParams;
use crate::model::turn::{steady_turn, Condition};
use crate::model::vehicle::{Aux, Kinematics, State, Vehicle, N_STATES};
use crate::scenario::error::Delta03gError;
use crate::sim::{check_stability, RunSystem, DEFAULT_METHOD};
use serde::Serialize;

/// The test's entry speed (km/h).
pub const SPEED_KMH: f64 = 80.0;
/// The test's handwheel rate (deg/s).
pub const RATE_DEG_S: f64 = 13.5;
/// Where the ramp starts (s).
pub const START_S: f64 = 1.0;
/// The lateral acceleration that defines δ_0.3g (g).
pub const LEVEL_G: f64 = 0.3;

/// A δ_0.3g reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Delta03g {
    /// The handwheel angle (deg).
    pub handwheel_deg: f64,
    /// The instant a_y first reached 0.3 g (s).
    pub time_s: f64,
}

/// Records the first instant a_y reaches a level, located on the dense output.
struct FirstAy {
    level: f64,
    found: Option<f64>,
}

impl<'a> Observer<N_STATES, RunSystem<'a>> for FirstAy {
    fn start(&mut self, _: &RunSystem<'a>, _: f64, _: &State, _: &State, _: &Aux) {}

    fn step(&mut self, sys: &RunSystem<'a>, s: &Step<'_, N_STATES, Aux>) {
        if self.found.is_some() || s.aux1.ay_m_per_s2 < self.level {
            return;
        }
        let ay_at = |t: f64| {
            let mut y = [0.0; N_STATES];
            s.dense.state(t, &mut y);
            let mut dy = [0.0; N_STATES];
            use crate::integrate::OdeSystem;
            sys.rhs(t, &y, &mut dy).ay_m_per_s2 - self.level
        };
        self.found = Some(first_crossing(&ay_at, s.t0, s.t1).map_or(s.t1, |(t, _)| t));
    }
}

/// δ_0.3g of `vehicle`, read on a ramp of `rate_deg_s` (handwheel) at `speed_kmh`.
pub fn delta_03g_at(
    vehicle: &VehicleParams,
    speed_kmh: f64,
    rate_deg_s: f64,
) -> Result<Delta03g, Delta03gError> {
    vehicle.validate().map_err(Delta03gError::Vehicle)?;
    crate::sim::validate_speed(speed_kmh)?;
    if !(rate_deg_s > 0.0 && rate_deg_s <= 1000.0) {
        return Err(Delta03gError::Rate(rate_deg_s));
    }
    let cap_deg = 720.0;
    let rate_rad_s = (rate_deg_s / vehicle.steering_ratio).to_radians();
    let m = Manoeuvre::SlowlyIncreasing {
        start_s: START_S,
        rate_rad_s,
        amplitude_rad: (cap_deg / vehicle.steering_ratio).to_radians(),
    };
    let v = Vehicle::new(vehicle, speed_kmh / 3.6, Kinematics::Body);
    check_stability(&v, DEFAULT_METHOD)?;
    let mut sys = RunSystem::new(&v, &m, false);
    let mut obs = FirstAy { level: LEVEL_G * vehicle.gravity_m_per_s2, found: None };
    let t_end = START_S + cap_deg / rate_deg_s;
    // The ramp goes on past 0.3 g to its cap; a tall car may tip over on the way there,
    // which ends the integration with an error. The crossing before that is the answer.
    let run = integrate(&mut sys, DEFAULT_METHOD, 0.0, v.initial_state(), t_end, &mut obs);
    let t = match (obs.found, run) {
        (Some(t), _) => t,
        (None, Err(e)) => return Err(e.into()),
        (None, Ok(_)) => return Err(Delta03gError::NeverReached { level_g: LEVEL_G, cap_deg }),
    };
    Ok(Delta03g { handwheel_deg: rate_deg_s * (t - START_S), time_s: t })
}

/// δ_0.3g of `vehicle` by the test's definition (13.5°/s at 80 km/h).
pub fn delta_03g(vehicle: &VehicleParams) -> Result<Delta03g, Delta03gError> {
    delta_03g_at(vehicle, SPEED_KMH, RATE_DEG_S)
}

/// The handwheel angle (deg) of a true steady 0.3 g turn of `vehicle` at `speed_kmh`: the
/// value δ_0.3g tends to as the ramp rate goes to zero. `None` if the car cannot corner
/// steadily at 0.3 g.
pub fn steady_delta_03g_deg(vehicle: &VehicleParams, speed_kmh: f64) -> Option<f64> {
    let ay_m_per_s2 = LEVEL_G * vehicle.gravity_m_per_s2;
    let turn = steady_turn(vehicle, speed_kmh, Condition::LateralAcceleration { ay_m_per_s2 })?;
    Some(turn.delta_rad.to_degrees() * vehicle.steering_ratio)
}

/// One line of `rollsweep delta03g`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reading {
    /// The vehicle as referenced.
    pub vehicle: String,
    /// Speed of the test (km/h).
    pub speed_kmh: f64,
    /// Handwheel rate of the ramp (deg/s).
    pub rate_deg_s: f64,
    /// δ_0.3g (handwheel deg).
    pub delta_03g_deg: f64,
    /// The same at the road wheel (deg).
    pub road_wheel_deg: f64,
    /// When a_y reached 0.3 g (s).
    pub time_s: f64,
    /// The handwheel angle of a true steady 0.3 g turn (deg); `None` if there is none.
    pub steady_deg: Option<f64>,
    /// How much δ_0.3g exceeds the steady value: the car's lag at this rate (%).
    pub lag_pct: Option<f64>,
    /// Steering ratio (handwheel per road wheel).
    pub steering_ratio: f64,
}

impl Reading {
    /// The line for `vehicle` read at `speed_kmh` and `rate_deg_s`, beside the steady
    /// value `steady_deg` (handwheel deg).
    pub fn new(
        vehicle: &crate::model::library::NamedVehicle,
        speed_kmh: f64,
        rate_deg_s: f64,
        d: Delta03g,
        steady_deg: Option<f64>,
    ) -> Self {
        let ratio = vehicle.params.steering_ratio;
        Self {
            vehicle: vehicle.name.clone(),
            speed_kmh,
            rate_deg_s,
            delta_03g_deg: d.handwheel_deg,
            road_wheel_deg: d.handwheel_deg / ratio,
            time_s: d.time_s,
            steady_deg,
            lag_pct: steady_deg.map(|s| 100.0 * (d.handwheel_deg / s - 1.0)),
            steering_ratio: ratio,
        }
    }
}

/// Readings as a table.
pub fn table(rows: &[Reading]) -> String {
    let w = rows.iter().map(|r| r.vehicle.len()).chain([14]).max().unwrap_or(14);
    let mut out = format!(
        "{:<w$} {:>6} {:>10} {:>17} {:>15} {:>7} {:>13} {:>6} {:>6}\n",
        "vehicle",
        "km/h",
        "rate deg/s",
        "delta_0.3g (deg)",
        "road wheel deg",
        "at s",
        "steady (deg)",
        "lag %",
        "ratio"
    );
    let or_dash = |x: Option<f64>, prec: usize| x.map_or("-".to_string(), |x| format!("{x:.prec$}"));
    for r in rows {
        out.push_str(&format!(
            "{:<w$} {:>6.1} {:>10.2} {:>17.2} {:>15.3} {:>7.3} {:>13} {:>6} {:>6.1}\n",
            r.vehicle,
            r.speed_kmh,
            r.rate_deg_s,
            r.delta_03g_deg,
            r.road_wheel_deg,
            r.time_s,
            or_dash(r.steady_deg, 2),
            or_dash(r.lag_pct, 1),
            r.steering_ratio
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_car_that_tips_later_in_the_ramp_still_has_its_delta_03g() {
        // A Vanagon 0.15 m taller with more grip reaches 0.3 g, then rolls over further up
        // the ramp: δ_0.3g is the crossing before that, not an error.
        let mut v = crate::model::library::named("vw_vanagon").unwrap();
        v.height_m = 0.95;
        v.tyre.friction_scale = 1.17;
        let d = delta_03g(&v).unwrap();
        assert!((15.0..25.0).contains(&d.handwheel_deg), "{d:?}");
    }
}
