//! What a closed-loop lane change is judged by: cone strikes, the path error and the
//! driver's steer.
//!
//! The body outline (the four corners of a rectangle of the vehicle's length and width,
//! centred on the wheelbase, turned by ψ) is checked against every gate's two boundary
//! lines every [`CHECK_INTERVAL_S`] of simulated time, on the integrator's dense output:
//! the check does not depend on the trace rate or the step size. A corner beyond a
//! boundary while inside that gate's length strikes it. `cone_strikes` counts the
//! boundaries struck (gate × side, each once: at most 6). The path error is the CG's
//! distance across the reference line from gate 1's entry to gate 3's exit.

use crate::integrate::Dense;
use crate::model::course::{body_corners, Gate, Route};
use crate::model::driver::{Driver, DELTA};
use crate::model::params::VehicleParams;
use crate::model::vehicle::ix;
use serde::{Deserialize, Serialize};

/// How often the outline is checked against the gates (s of simulated time).
pub const CHECK_INTERVAL_S: f64 = 0.001;

/// How far past the last gate the rear of the car runs before an ISO 3888 run ends (m).
pub const EXIT_MARGIN_M: f64 = 5.0;

/// How a closed-loop run went.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LaneSummary {
    /// Gate boundaries struck (gate × side, each counted once).
    pub cone_strikes: u32,
    /// The gate (1, 2, 3) of the first strike.
    pub first_strike_gate: Option<u32>,
    /// When the first strike happened (s).
    pub first_strike_time_s: Option<f64>,
    /// Largest distance of the CG across the reference line inside the course (m).
    pub max_path_error_m: f64,
    /// No strike and no rollover.
    pub passed: bool,
    /// Peak |handwheel angle| (deg).
    pub peak_handwheel_deg: f64,
    /// Peak |handwheel rate| (deg/s).
    pub peak_handwheel_rate_deg_s: f64,
    /// Where each boundary was first struck, in order of time (for charts).
    #[serde(skip)]
    pub strikes: [Option<Strike>; 6],
}

/// The first strike of one gate boundary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Strike {
    /// Gate 1, 2 or 3.
    pub gate: u32,
    /// Its left boundary (else its right).
    pub left: bool,
    /// When (s).
    pub time_s: f64,
    /// Where the corner was (m, ground axes).
    pub x_m: f64,
    /// Where the corner was (m).
    pub y_m: f64,
    /// The CG's position and the heading then: (X m, Y m, ψ rad).
    pub pose: [f64; 3],
}

/// The body outline about the CG (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outline {
    /// CG to the front of the body.
    pub front_m: f64,
    /// CG to the rear of the body.
    pub rear_m: f64,
    /// Half the body width.
    pub half_width_m: f64,
}

impl Outline {
    /// The outline of `p`: its length centred on the wheelbase, its width.
    pub fn of(p: &VehicleParams) -> Self {
        let overhang = 0.5 * (p.body_length_m() - p.wheelbase_m());
        Self {
            front_m: p.cg_to_front_axle_m + overhang,
            rear_m: p.cg_to_rear_axle_m + overhang,
            half_width_m: 0.5 * p.body_width_m(),
        }
    }

    /// Its corners at (x, y) heading ψ: FL, FR, RL, RR.
    pub fn corners(&self, x_m: f64, y_m: f64, psi_rad: f64) -> [(f64, f64); 4] {
        body_corners(x_m, y_m, psi_rad, self.front_m, self.rear_m, self.half_width_m)
    }
}

/// How long an ISO 3888 run lasts at `vx_m_s` (s): until the rear of the body is
/// [`EXIT_MARGIN_M`] past the last gate. `None` for other routes (the run's own t_end).
pub fn run_duration_s(route: &Route, p: &VehicleParams, vx_m_s: f64) -> Option<f64> {
    clear_x_m(route, p).map(|x| x / vx_m_s)
}

/// Where the CG of a car of `p` has cleared a track's last gate, with the margin (m).
pub fn clear_x_m(route: &Route, p: &VehicleParams) -> Option<f64> {
    match route {
        Route::Track(c) => Some(c.end_x_m() + Outline::of(p).rear_m + EXIT_MARGIN_M),
        _ => None,
    }
}

/// Watches a closed-loop run on a fixed time grid.
#[derive(Debug, Clone)]
pub struct Watch {
    route: Route,
    outline: Outline,
    ratio: f64,
    next: u64,
    strikes: [Option<Strike>; 6],
    count: usize,
    max_error_m: f64,
    peak_delta_rad: f64,
    peak_rate_rad_s: f64,
}

impl Watch {
    /// A watch of `driver`'s run in vehicle `p`.
    pub fn new(driver: &Driver, p: &VehicleParams) -> Self {
        Self {
            route: driver.route,
            outline: Outline::of(p),
            ratio: p.steering_ratio,
            next: 0,
            strikes: [None; 6],
            count: 0,
            max_error_m: 0.0,
            peak_delta_rad: 0.0,
            peak_rate_rad_s: 0.0,
        }
    }

    fn gates(&self) -> Option<&[Gate; 3]> {
        match &self.route {
            Route::Track(c) => Some(&c.gates),
            _ => None,
        }
    }

    /// One check at time `t` of position (x, y), heading ψ, steer δ and its rate.
    fn check(&mut self, t: f64, [x, y, psi]: [f64; 3], delta_rad: f64, rate_rad_s: f64) {
        self.peak_delta_rad = self.peak_delta_rad.max(delta_rad.abs());
        self.peak_rate_rad_s = self.peak_rate_rad_s.max(rate_rad_s.abs());
        // The path error counts inside the course (anywhere, for other routes).
        let gates = self.gates().copied();
        if gates.is_none_or(|g| x >= g[0].x_start_m && x <= g[2].x_end_m) {
            self.max_error_m = self.max_error_m.max(self.route.lateral_error_m(x, y).abs());
        }
        let Some(gates) = gates else { return };
        for (cx, cy) in self.outline.corners(x, y, psi) {
            for (g, gate) in gates.iter().enumerate() {
                if cx < gate.x_start_m || cx > gate.x_end_m {
                    continue;
                }
                for (left, out) in [(true, cy > gate.y_left_m), (false, cy < gate.y_right_m)] {
                    let gate = g as u32 + 1;
                    let seen =
                        self.strikes[..self.count].iter().flatten().any(|s| s.gate == gate && s.left == left);
                    if out && !seen {
                        let pose = [x, y, psi];
                        self.strikes[self.count] =
                            Some(Strike { gate, left, time_s: t, x_m: cx, y_m: cy, pose });
                        self.count += 1;
                    }
                }
            }
        }
    }

    /// The check at the start of the run, from the state and its rates.
    pub fn start<const N: usize>(&mut self, t: f64, y: &[f64; N], f: &[f64; N]) {
        self.check(t, [y[ix::X], y[ix::Y], y[ix::PSI]], y[DELTA], f[DELTA]);
        self.next = 1;
    }

    /// Every check inside the step that ends at `t1`, on its dense output.
    pub fn record_step<const N: usize>(&mut self, dense: &Dense<N>, t1: f64) {
        loop {
            let t = self.next as f64 * CHECK_INTERVAL_S;
            if t > t1 {
                break;
            }
            let at = |i: usize| dense.value(i, t);
            self.check(t, [at(ix::X), at(ix::Y), at(ix::PSI)], at(DELTA), dense.rate(DELTA, t));
            self.next += 1;
        }
    }

    /// The run's lane-change results.
    pub fn finish(&self, rollover: bool) -> LaneSummary {
        let strikes = self.count as u32;
        let first = self.strikes[0];
        LaneSummary {
            cone_strikes: strikes,
            first_strike_gate: first.map(|f| f.gate),
            first_strike_time_s: first.map(|f| f.time_s),
            max_path_error_m: self.max_error_m,
            passed: strikes == 0 && !rollover,
            peak_handwheel_deg: (self.peak_delta_rad * self.ratio).to_degrees(),
            peak_handwheel_rate_deg_s: (self.peak_rate_rad_s * self.ratio).to_degrees(),
            strikes: self.strikes,
        }
    }
}
