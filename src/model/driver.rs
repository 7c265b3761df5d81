//! A path-following driver: single-point preview (MacAdam, "Application of an optimal
//! preview control for simulation of closed-loop automobile driving", IEEE Trans. SMC
//! 11(6), 1981, in its simplest, one-point form), with a first-order steering lag, a
//! rate limit, a handwheel limit and an optional reaction delay. Its two states are
//! integrated with the vehicle's, so a run stays deterministic and as accurate as the
//! integrator, with no sampling of the driver.
//!
//! With v the forward speed and T_p the preview time, the driver predicts where the car
//! will be in T_p along its present velocity (ground axes, v_y included):
//!
//! X_p = X + T_p (v cos ψ − v_y sin ψ), Y_p = Y + T_p (v sin ψ + v_y cos ψ),
//!
//! measures e, how far the route lies to the left of that point (m), and asks for the
//! road-wheel angle
//!
//! δ_cmd = G e, G = k · 2 (L + K_us v²) / (v T_p)²,
//!
//! the steer of the steady turn (Ackermann L plus the linear understeer gradient K_us)
//! whose arc reaches the route at the preview point, scaled by the gain k (default 1).
//! The command is delayed by τ (first-order Padé, one state q: q̇ = 2(δ_cmd − q)/τ, the
//! delayed command 2q − δ_cmd; none when τ = 0), limited to the handwheel limit, and the
//! road wheels follow it through a lag T_n at a limited rate:
//!
//! δ̇ = clamp((δ_target − δ) / T_n, −δ̇_max, δ̇_max).
//!
//! Limits are given at the handwheel and divided by the steering ratio.

use super::course::Route;
use super::params::VehicleParams;
use super::quantity::{Allowed, Quantity, Setting};
use super::vehicle::{ix, State};

/// The driver's settings, as the user writes them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DriverParams {
    /// Preview time T_p (s).
    pub preview_time_s: f64,
    /// Gain k on the steady-turn preview gain (1).
    pub gain: f64,
    /// Lead time T_L on the preview error (s).
    pub lead_time_s: f64,
    /// Steering lag T_n (s).
    pub lag_s: f64,
    /// Largest handwheel rate (deg/s).
    pub handwheel_rate_limit_deg_s: f64,
    /// Largest handwheel angle either way (deg).
    pub handwheel_limit_deg: f64,
    /// Reaction delay τ (s); 0 for none.
    pub reaction_delay_s: f64,
}

impl Default for DriverParams {
    fn default() -> Self {
        let mut d = Self {
            preview_time_s: 0.0,
            gain: 0.0,
            lead_time_s: 0.0,
            lag_s: 0.0,
            handwheel_rate_limit_deg_s: 0.0,
            handwheel_limit_deg: 0.0,
            reaction_delay_s: 0.0,
        };
        for s in &SETTINGS {
            (s.set)(&mut d, s.default);
        }
        d
    }
}

macro_rules! setting {
    ($key:literal, $field:ident, $unit:literal, $allowed:expr, $default:expr, $doc:literal) => {
        Setting {
            quantity: Quantity { key: $key, unit: $unit, doc: $doc, allowed: $allowed },
            default: $default,
            get: |d| Some(d.$field),
            set: |d, v| d.$field = v,
        }
    };
}

/// Each setting: key, unit, allowed values, default, meaning. The driver's entries in the
/// parameter registry: the spec, the command line, Python and the docs read them.
pub const SETTINGS: [Setting<DriverParams>; 7] = [
    setting!("preview_time_s", preview_time_s, "s", Allowed::AboveUpTo(0.0, 5.0), 0.45, "preview time T_p"),
    setting!(
        "driver_gain",
        gain,
        "1",
        Allowed::AboveUpTo(0.0, 10.0),
        1.0,
        "gain k on the steady-turn preview gain"
    ),
    setting!(
        "lead_time_s",
        lead_time_s,
        "s",
        Allowed::Between(0.0, 2.0),
        0.2,
        "lead T_L on the preview error"
    ),
    setting!("steer_lag_s", lag_s, "s", Allowed::AboveUpTo(0.0, 1.0), 0.05, "steering lag T_n"),
    setting!(
        "handwheel_rate_limit_deg_s",
        handwheel_rate_limit_deg_s,
        "deg/s",
        Allowed::AboveUpTo(0.0, 5000.0),
        1000.0,
        "largest handwheel rate"
    ),
    setting!(
        "handwheel_limit_deg",
        handwheel_limit_deg,
        "deg",
        Allowed::AboveUpTo(0.0, 1440.0),
        540.0,
        "largest handwheel angle"
    ),
    setting!(
        "reaction_delay_s",
        reaction_delay_s,
        "s",
        Allowed::Between(0.0, 1.0),
        0.0,
        "reaction delay tau (first-order Pade)"
    ),
];

impl DriverParams {
    /// The settings as numbers in [`SETTINGS`] order (a run's hash reads them so).
    pub fn values(&self) -> [f64; 7] {
        std::array::from_fn(|i| SETTINGS[i].value(self))
    }
}

/// Index of the road-wheel angle δ (rad) in a closed-loop state.
pub const DELTA: usize = super::vehicle::N_STATES;
/// Index of the delay state q (rad).
pub const DELAY: usize = DELTA + 1;
/// Length of a closed-loop state: the vehicle's and the driver's two.
pub const N_CLOSED: usize = DELAY + 1;

/// A driver for one run: the route, the gain and the limits in road-wheel radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Driver {
    /// What it follows.
    pub route: Route,
    /// Preview time (s).
    pub preview_s: f64,
    /// Preview gain G (rad per m of error).
    pub gain_rad_per_m: f64,
    lead_s: f64,
    lag_s: f64,
    delay_s: f64,
    rate_max_rad_s: f64,
    delta_max_rad: f64,
    vx: f64,
}

impl Driver {
    /// The driver of `params` for `vehicle` at `vx_m_s`, whose linear understeer gradient
    /// is `understeer_rad_per_m_s2`, following `route`.
    pub fn new(
        params: &DriverParams,
        route: Route,
        vehicle: &VehicleParams,
        vx_m_s: f64,
        understeer_rad_per_m_s2: f64,
    ) -> Self {
        let d = vx_m_s * params.preview_time_s;
        let steady = vehicle.wheelbase_m() + understeer_rad_per_m_s2 * vx_m_s * vx_m_s;
        let ratio = vehicle.steering_ratio;
        Self {
            route,
            preview_s: params.preview_time_s,
            gain_rad_per_m: params.gain * 2.0 * steady / (d * d),
            lead_s: params.lead_time_s,
            lag_s: params.lag_s,
            delay_s: params.reaction_delay_s,
            rate_max_rad_s: params.handwheel_rate_limit_deg_s.to_radians() / ratio,
            delta_max_rad: params.handwheel_limit_deg.to_radians() / ratio,
            vx: vx_m_s,
        }
    }

    /// The route's lateral error e at the preview point of vehicle state `y` (m), and its
    /// rate ė (m/s) given the state's rates `dy`.
    #[inline]
    pub fn preview_error(&self, y: &State, dy: &State) -> (f64, f64) {
        self.preview_error_at(y, dy, (self.vx, None))
    }

    /// [`Driver::preview_error`] at forward speed `v` (m/s) changing at `v_dot` (m/s²),
    /// where speed is a state (`None`: constant).
    #[inline]
    fn preview_error_at(&self, y: &State, dy: &State, (v, v_dot): (f64, Option<f64>)) -> (f64, f64) {
        let (s, c) = super::lanes::sin_cos1(y[ix::PSI]);
        let (vy, r, vy_dot) = (y[ix::VY], y[ix::R], dy[ix::VY]);
        let tp = self.preview_s;
        // Ground-frame velocity and acceleration of the CG.
        let (xd, yd) = (v * c - vy * s, v * s + vy * c);
        let (mut xdd, mut ydd) = (-(v * s + vy * c) * r - vy_dot * s, (v * c - vy * s) * r + vy_dot * c);
        if let Some(a) = v_dot {
            (xdd, ydd) = (xdd + a * c, ydd + a * s);
        }
        let (e, ex, ey) = self.route.lateral_error_with_gradient(y[ix::X] + tp * xd, y[ix::Y] + tp * yd);
        (e, ex * (xd + tp * xdd) + ey * (yd + tp * ydd))
    }

    /// (δ̇, q̇) given the vehicle state `y` and its rates `dy`, the road-wheel angle
    /// `delta_rad` and the delay state `q_rad`.
    #[inline]
    pub fn rates(&self, y: &State, dy: &State, delta_rad: f64, q_rad: f64) -> (f64, f64) {
        self.rates_at(y, dy, (self.vx, None), delta_rad, q_rad)
    }

    /// [`Driver::rates`] where forward speed is a state: `speed` is v_x (m/s) and v̇_x
    /// (m/s²). The driver previews along the velocity the car has; its gain stays the one
    /// tuned to the entry speed.
    #[inline]
    pub fn rates_at(
        &self,
        y: &State,
        dy: &State,
        speed: (f64, Option<f64>),
        delta_rad: f64,
        q_rad: f64,
    ) -> (f64, f64) {
        let (e, e_rate) = self.preview_error_at(y, dy, speed);
        let command = self.gain_rad_per_m * (e + self.lead_s * e_rate);
        let (delayed, dq) = if self.delay_s > 0.0 {
            (2.0 * q_rad - command, 2.0 * (command - q_rad) / self.delay_s)
        } else {
            (command, 0.0)
        };
        let target = delayed.clamp(-self.delta_max_rad, self.delta_max_rad);
        let d_delta = ((target - delta_rad) / self.lag_s).clamp(-self.rate_max_rad_s, self.rate_max_rad_s);
        (d_delta, dq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn driver(params: DriverParams) -> Driver {
        Driver::new(&params, Route::Straight { offset_m: 1.0 }, &VehicleParams::default(), 20.0, 0.0)
    }

    #[test]
    fn the_gain_is_the_steady_turn_that_reaches_the_preview_point() {
        let d = driver(DriverParams::default());
        let l = VehicleParams::default().wheelbase_m();
        let preview_m = 20.0 * 0.45;
        assert_relative_eq!(d.gain_rad_per_m, 2.0 * l / (preview_m * preview_m), max_relative = 1e-12);
        let y = [0.0; super::super::vehicle::N_STATES];
        assert_eq!(d.preview_error(&y, &y), (1.0, 0.0));
    }

    #[test]
    fn the_rate_and_the_handwheel_angle_are_limited() {
        let d = driver(DriverParams { gain: 20.0, lead_time_s: 0.0, ..DriverParams::default() });
        let y = [0.0; super::super::vehicle::N_STATES];
        let (rate, dq) = d.rates(&y, &y, 0.0, 0.0);
        assert_relative_eq!(rate, 1000f64.to_radians() / 16.0, max_relative = 1e-12);
        assert_eq!(dq, 0.0);
        // At the handwheel limit the target is the limit: no further steer.
        let at_limit = 540f64.to_radians() / 16.0;
        assert_eq!(d.rates(&y, &y, at_limit, 0.0).0, 0.0);
    }

    #[test]
    fn the_delay_starts_the_wrong_way_as_pade_does() {
        let d = driver(DriverParams {
            reaction_delay_s: 0.2,
            lag_s: 1.0,
            lead_time_s: 0.0,
            ..DriverParams::default()
        });
        let y = [0.0; super::super::vehicle::N_STATES];
        let (rate, dq) = d.rates(&y, &y, 0.0, 0.0);
        assert!(rate < 0.0, "a first-order Padé delay first answers with −δ_cmd");
        assert_relative_eq!(dq, 2.0 * d.gain_rad_per_m / 0.2, max_relative = 1e-12);
        let d = DriverParams::default();
        for s in &SETTINGS {
            assert!(s.quantity.allowed.contains(s.default), "{}", s.key());
            assert_eq!((s.get)(&d), Some(s.default), "{}", s.key());
        }
        assert_eq!(d.preview_time_s, 0.45);
        assert_eq!(d.lag_s, 0.05);
        assert_eq!(d.handwheel_limit_deg, 540.0);
    }
}
