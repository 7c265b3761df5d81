//! Speed programs: what the driver's feet do while the hands steer.
//!
//! At `constant` speed (the default) forward speed v_x is a parameter, as in the paper: an
//! ideal controller holds it whatever the tyres' drag, and the pitch equation sees no
//! longitudinal acceleration. In every other mode v_x is a state of the run with the
//! longitudinal equation of the body (docs/model.md, "Planar dynamics", the speed programs),
//!
//! ```text
//! m (v̇_x − r v_y) = Σ F_X,ij − ½ ρ C_d A v_x |v_x|,
//! F_X,ij = F_x,ij cos δ_ij − F_y,ij sin δ_ij,   F_x,ij = F_x,demand,ij − f_r F_z,ij,
//! ```
//!
//! and the pitch equation gains m_s h_θ a_x with a_x = v̇_x − r v_y. The programs:
//!
//! - `coast`: speed held (ideally, as at `constant`) until `start_s`, then the throttle is
//!   released: no drive force, only rolling resistance, drag and the tyres' own drag;
//! - `brake`: held until `start_s`, then a braking demand ramping linearly over `ramp_s`
//!   to `decel_g` (in g, of the whole vehicle's weight), shared between the axles by the
//!   vehicle's brake-force distribution;
//! - `hold`: a test driver's speed controller from the start, a PI on the error to the
//!   entry speed, F = m (k_p e + k_i ∫e dt) with e = v_x,0 − v_x, shared by the drive
//!   distribution when it pushes and the brake distribution when it pulls.
//!
//! Each wheel's demanded force is limited by its tyre's friction ellipse (see
//! [`super::vehicle`]): at most the peak longitudinal force D_x, and the lateral force
//! falls by √(1 − (F_x / D_x)²).

use serde::{Deserialize, Serialize};

/// How forward speed evolves during a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpeedMode {
    /// Held constant by an ideal controller; not a state (the paper's model).
    #[default]
    Constant,
    /// Throttle released at `start_s`.
    Coast,
    /// A braking demand from `start_s`.
    Brake,
    /// A PI speed controller holds the entry speed against the tyres' drag.
    Hold,
}

impl SpeedMode {
    /// The name in specs, flags and columns.
    pub fn name(self) -> &'static str {
        match self {
            SpeedMode::Constant => "constant",
            SpeedMode::Coast => "coast",
            SpeedMode::Brake => "brake",
            SpeedMode::Hold => "hold",
        }
    }

    /// The mode called `s`.
    pub fn parse(s: &str) -> Option<Self> {
        <Self as super::quantity::Choice>::ALL.iter().copied().find(|m| m.name() == s)
    }
}

impl super::quantity::Choice for SpeedMode {
    const ALL: &'static [Self] = &[SpeedMode::Constant, SpeedMode::Coast, SpeedMode::Brake, SpeedMode::Hold];
    fn name(self) -> &'static str {
        SpeedMode::name(self)
    }
    fn doc(self) -> &'static str {
        match self {
            SpeedMode::Constant => "Forward speed held by an ideal controller (default).",
            SpeedMode::Coast => "Throttle released at speed_start_s.",
            SpeedMode::Brake => "Braking demand brake_decel_g from speed_start_s over brake_ramp_s.",
            SpeedMode::Hold => "A PI speed controller holds the entry speed.",
        }
    }
}

/// A run's speed program, in SI (times in s, the braking demand in g).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedProgram {
    /// The mode.
    pub mode: SpeedMode,
    /// When the throttle is released (`coast`) or braking begins (`brake`) (s).
    pub start_s: f64,
    /// Braking demand as a deceleration of the whole vehicle (g), `brake`.
    pub brake_decel_g: f64,
    /// Time for the braking demand to rise from 0 to full (s); 0 is a step.
    pub brake_ramp_s: f64,
    /// Proportional gain of `hold`: drive force per unit mass per speed error (1/s).
    pub hold_gain_per_s: f64,
    /// Integral gain of `hold` (1/s²).
    pub hold_integral_gain_per_s2: f64,
}

impl Default for SpeedProgram {
    fn default() -> Self {
        Self::CONSTANT
    }
}

/// Where forward speed stands at an instant of a run whose speed is a state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pedals {
    /// Held exactly, as at constant speed: v̇_x = 0, no longitudinal acceleration.
    Held,
    /// The tyres are asked for this longitudinal force in total (N, positive forward).
    Demand(f64),
}

impl SpeedProgram {
    /// Constant speed: the default.
    pub const CONSTANT: SpeedProgram = SpeedProgram {
        mode: SpeedMode::Constant,
        start_s: 1.0,
        brake_decel_g: 0.5,
        brake_ramp_s: 0.2,
        hold_gain_per_s: 2.0,
        hold_integral_gain_per_s2: 0.5,
    };

    /// Whether forward speed is a state of the run (every mode but `constant`).
    pub fn is_state(&self) -> bool {
        self.mode != SpeedMode::Constant
    }

    /// The pedals at time `t_s` for a vehicle of mass `mass_kg` under gravity `g`, at
    /// speed error `error_m_s` = v_x,0 − v_x and its integral `integral_m` (m).
    #[inline]
    pub fn pedals(&self, t_s: f64, mass_kg: f64, g: f64, error_m_s: f64, integral_m: f64) -> Pedals {
        match self.mode {
            SpeedMode::Constant => Pedals::Held,
            SpeedMode::Coast | SpeedMode::Brake if t_s < self.start_s => Pedals::Held,
            SpeedMode::Coast => Pedals::Demand(0.0),
            SpeedMode::Brake => {
                let ramp = match self.brake_ramp_s > 0.0 {
                    true => ((t_s - self.start_s) / self.brake_ramp_s).min(1.0),
                    false => 1.0,
                };
                Pedals::Demand(-mass_kg * g * self.brake_decel_g * ramp)
            }
            SpeedMode::Hold => Pedals::Demand(
                mass_kg * (self.hold_gain_per_s * error_m_s + self.hold_integral_gain_per_s2 * integral_m),
            ),
        }
    }

    /// The first instant after `t_s` where the pedals have a kink (s), or +∞.
    pub fn next_breakpoint(&self, t_s: f64) -> f64 {
        let kinks: &[f64] = match self.mode {
            SpeedMode::Coast => &[self.start_s],
            SpeedMode::Brake => &[self.start_s, self.start_s + self.brake_ramp_s],
            SpeedMode::Constant | SpeedMode::Hold => &[],
        };
        kinks.iter().copied().filter(|k| *k > t_s).fold(f64::INFINITY, f64::min)
    }

    /// The parameters that enter the run's physics, as bits, for the run hash.
    pub fn parameter_bits(&self, out: &mut Vec<u64>) {
        let numbers = match self.mode {
            SpeedMode::Constant => vec![],
            SpeedMode::Coast => vec![self.start_s],
            SpeedMode::Brake => vec![self.start_s, self.brake_decel_g, self.brake_ramp_s],
            SpeedMode::Hold => vec![self.hold_gain_per_s, self.hold_integral_gain_per_s2],
        };
        out.extend(numbers.into_iter().map(f64::to_bits));
    }
}

/// A run ends when its forward speed falls below this (m/s): the car has stopped, and the
/// slip angles of a wheel at rest are undefined.
pub const STOP_SPEED_M_S: f64 = 1.0;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_brake_demand_ramps_to_full_and_holds_before() {
        let p = SpeedProgram {
            mode: SpeedMode::Brake,
            start_s: 2.0,
            brake_decel_g: 0.4,
            brake_ramp_s: 0.5,
            ..SpeedProgram::CONSTANT
        };
        assert_eq!(p.pedals(1.9, 1000.0, 10.0, 0.0, 0.0), Pedals::Held);
        assert_eq!(p.pedals(2.25, 1000.0, 10.0, 0.0, 0.0), Pedals::Demand(-2000.0));
        assert_eq!(p.pedals(9.0, 1000.0, 10.0, 0.0, 0.0), Pedals::Demand(-4000.0));
        assert_eq!(p.next_breakpoint(0.0), 2.0);
        assert_eq!(p.next_breakpoint(2.0), 2.5);
        assert_eq!(p.next_breakpoint(2.5), f64::INFINITY);
    }

    #[test]
    fn hold_pushes_when_slow_and_modes_round_trip() {
        let p = SpeedProgram { mode: SpeedMode::Hold, ..SpeedProgram::CONSTANT };
        assert_eq!(p.pedals(0.0, 1000.0, 9.81, 1.0, 2.0), Pedals::Demand(1000.0 * (2.0 + 0.5 * 2.0)));
        for m in <SpeedMode as crate::model::quantity::Choice>::ALL {
            assert_eq!(SpeedMode::parse(m.name()), Some(*m));
        }
        assert!(!SpeedProgram::CONSTANT.is_state());
    }
}
