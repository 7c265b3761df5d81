//! Steady turns of the full dynamic model: the state in which every rate of the 10-DOF
//! equations is zero while the car circles at constant speed, found directly by Newton's
//! method on the right-hand side instead of by integrating until the response settles.
//!
//! Unknowns: z_s, φ, θ, the four z_u, v_y, r and the road-wheel angle δ. Equations: the
//! nine accelerations of [`Vehicle::derivatives`] (heave, roll, pitch, four wheels,
//! lateral, yaw) are zero, and one condition fixes the turn — either δ itself or the
//! lateral acceleration a_y = r·v_x (v̇_y = 0 in a steady turn). The tyre slip angles,
//! Magic Formula forces and aligning moments, load transfers and every extension are
//! those of the dynamic model, so a held steer settles exactly here.
//!
//! The kinematics are the rigid body's (the default): the paper-literal form differs only in
//! the side-slip rate, so its steady turns are the same, but not its stability.

use super::params::VehicleParams;
use super::vehicle::{ix, roll_index, Kinematics, State, Vehicle, N_STATES};
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

const N: usize = 10;
/// The states whose motion decides stability: all but ψ, X and Y, which only integrate
/// (they come last in the layout).
const N_DYNAMIC: usize = 16;
const _: () = assert!(ix::PSI == N_DYNAMIC && ix::R == N_DYNAMIC - 1);
type Vec10 = SVector<f64, N>;
type Mat10 = SMatrix<f64, N, N>;

/// The positions in [`State`] of the first nine unknowns (the tenth is δ).
const UNKNOWN: [usize; 9] =
    [ix::ZS, ix::PHI, ix::THETA, ix::ZU[0], ix::ZU[1], ix::ZU[2], ix::ZU[3], ix::VY, ix::R];
/// The derivatives that vanish in a steady turn.
const RATE: [usize; 9] = [
    ix::ZS_DOT,
    ix::PHI_DOT,
    ix::THETA_DOT,
    ix::ZU_DOT[0],
    ix::ZU_DOT[1],
    ix::ZU_DOT[2],
    ix::ZU_DOT[3],
    ix::VY,
    ix::R,
];

/// What fixes the turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// A held road-wheel angle.
    RoadWheel {
        /// The angle (rad, positive = left).
        delta_rad: f64,
    },
    /// A lateral acceleration a_y = r·v_x.
    LateralAcceleration {
        /// The acceleration (m/s², positive = left turn).
        ay_m_per_s2: f64,
    },
}

/// A steady turn of the dynamic model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SteadyTurn {
    /// Forward speed v_x (m/s).
    pub vx_m_per_s: f64,
    /// Road-wheel angle δ (rad).
    pub delta_rad: f64,
    /// Lateral acceleration r·v_x (m/s²).
    pub ay_m_per_s2: f64,
    /// Yaw rate r (rad/s).
    pub yaw_rate_rad_s: f64,
    /// Lateral velocity v_y at the sprung-mass CG (m/s).
    pub vy_m_per_s: f64,
    /// Roll angle φ (rad).
    pub roll_rad: f64,
    /// Tyre loads FL FR RL RR (N).
    pub fz_n: [f64; 4],
    /// Roll index of those loads.
    pub ri: f64,
    /// The largest real part of the eigenvalues of the motion linearised about this turn
    /// (1/s): negative for a stable turn, positive for one a car departs from.
    pub growth_rate_1_s: f64,
}

impl SteadyTurn {
    /// Side-slip angle β = atan(v_y / v_x) (rad).
    pub fn sideslip_rad(&self) -> f64 {
        self.vy_m_per_s.atan2(self.vx_m_per_s)
    }
}

/// Residual of the steady-turn equations at unknowns `u` (nine state entries, then δ).
fn residual(v: &Vehicle, c: Condition, u: &Vec10) -> Vec10 {
    let mut y: State = [0.0; N_STATES];
    for (i, &at) in UNKNOWN.iter().enumerate() {
        y[at] = u[i];
    }
    let mut dy = [0.0; N_STATES];
    v.derivatives(&y, u[9], &mut dy);
    let mut res = Vec10::zeros();
    for (i, &at) in RATE.iter().enumerate() {
        res[i] = dy[at];
    }
    res[9] = match c {
        Condition::RoadWheel { delta_rad } => u[9] - delta_rad,
        Condition::LateralAcceleration { ay_m_per_s2 } => {
            (u[8] * v.vx_m_per_s() - ay_m_per_s2) / v.vx_m_per_s()
        }
    };
    res
}

/// The largest real part of the eigenvalues of ∂ẏ/∂y over the first [`N_DYNAMIC`] states at
/// `y` with steer `delta_rad` held (1/s), the Jacobian by central differences.
fn growth_rate_1_s(v: &Vehicle, y: &State, delta_rad: f64) -> f64 {
    let mut jac = SMatrix::<f64, N_DYNAMIC, N_DYNAMIC>::zeros();
    for j in 0..N_DYNAMIC {
        let h = 1e-7 * y[j].abs().max(1e-4);
        let (mut yp, mut ym) = (*y, *y);
        yp[j] += h;
        ym[j] -= h;
        let (mut dp, mut dm) = ([0.0; N_STATES], [0.0; N_STATES]);
        v.derivatives(&yp, delta_rad, &mut dp);
        v.derivatives(&ym, delta_rad, &mut dm);
        for i in 0..N_DYNAMIC {
            jac[(i, j)] = (dp[i] - dm[i]) / (2.0 * h);
        }
    }
    jac.complex_eigenvalues().iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

/// Newton's method from `guess`, the Jacobian by central differences. `None` if it does
/// not converge (no steady turn there: past the friction limit, or the car has tipped).
fn newton(v: &Vehicle, c: Condition, guess: Vec10) -> Option<Vec10> {
    let mut u = guess;
    for _ in 0..50 {
        let r = residual(v, c, &u);
        let mut jac = Mat10::zeros();
        for j in 0..N {
            let h = 1e-7 * u[j].abs().max(1e-5);
            let (mut up, mut um) = (u, u);
            up[j] += h;
            um[j] -= h;
            jac.set_column(j, &((residual(v, c, &up) - residual(v, c, &um)) / (2.0 * h)));
        }
        let du = jac.lu().solve(&(-r))?;
        u += du;
        if !u.iter().all(|x| x.is_finite()) || u[1].abs() > std::f64::consts::FRAC_PI_4 {
            return None;
        }
        if du.amax() < 1e-14 * (1.0 + u.amax()) {
            break;
        }
    }
    // Accept only a true root: every acceleration below 1e-9 (m/s² or rad/s²).
    (residual(v, c, &u).amax() < 1e-9).then_some(u)
}

/// Follows steady turns of one vehicle at one speed from straight running, each solve
/// starting from the last turn found, so it stays on the branch a slowly increasing steer
/// would reach.
pub struct Continuation {
    vehicle: Vehicle,
    u: Vec10,
}

impl Continuation {
    /// Starts at straight running of `params` at `speed_kmh`.
    pub fn new(params: &VehicleParams, speed_kmh: f64) -> Self {
        Self { vehicle: Vehicle::new(params, speed_kmh / 3.6, Kinematics::Body), u: Vec10::zeros() }
    }

    /// The steady turn under `c`, solved from the last turn found. On failure (`None`)
    /// the continuation stays where it was; steps small enough to stay in Newton's
    /// basin are the caller's to choose.
    pub fn solve(&mut self, c: Condition) -> Option<SteadyTurn> {
        self.solve_where(c, |_| true).ok()
    }

    /// As [`Continuation::solve`], but a turn that `accept` refuses (an unstable one, or
    /// one on another branch of the solution) counts as a failure: `Err(Some(turn))`, while
    /// `Err(None)` means Newton's method found no turn.
    pub fn solve_where(
        &mut self,
        c: Condition,
        accept: impl Fn(&SteadyTurn) -> bool,
    ) -> Result<SteadyTurn, Option<SteadyTurn>> {
        let u = newton(&self.vehicle, c, self.u).ok_or(None)?;
        let turn = self.turn(&u);
        if !accept(&turn) {
            return Err(Some(turn));
        }
        self.u = u;
        Ok(turn)
    }

    fn turn(&self, u: &Vec10) -> SteadyTurn {
        let mut y: State = [0.0; N_STATES];
        for (i, &at) in UNKNOWN.iter().enumerate() {
            y[at] = u[i];
        }
        let fz = self.vehicle.tyre_loads_n(&y);
        let vx = self.vehicle.vx_m_per_s();
        SteadyTurn {
            vx_m_per_s: vx,
            delta_rad: u[9],
            ay_m_per_s2: u[8] * vx,
            yaw_rate_rad_s: u[8],
            vy_m_per_s: u[7],
            roll_rad: u[1],
            fz_n: fz,
            ri: roll_index(&fz),
            growth_rate_1_s: growth_rate_1_s(&self.vehicle, &y, u[9]),
        }
    }
}

/// The steady turn of `params` at `speed_kmh` under condition `c`, if one exists,
/// reached from straight running in twenty steps of the condition.
pub fn steady_turn(params: &VehicleParams, speed_kmh: f64, c: Condition) -> Option<SteadyTurn> {
    let mut path = Continuation::new(params, speed_kmh);
    let steps = 20;
    let mut last = None;
    for i in 1..=steps {
        let f = i as f64 / steps as f64;
        let ci = match c {
            Condition::RoadWheel { delta_rad } => Condition::RoadWheel { delta_rad: f * delta_rad },
            Condition::LateralAcceleration { ay_m_per_s2 } => {
                Condition::LateralAcceleration { ay_m_per_s2: f * ay_m_per_s2 }
            }
        };
        last = Some(path.solve(ci)?);
    }
    last
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn straight_ahead_is_the_static_state() {
        let t =
            steady_turn(&VehicleParams::default(), 60.0, Condition::RoadWheel { delta_rad: 0.0 }).unwrap();
        assert_eq!((t.yaw_rate_rad_s, t.vy_m_per_s, t.roll_rad, t.ri), (0.0, 0.0, 0.0, 0.0));
    }

    #[test]
    fn matches_the_reference_steady_cornering_values() {
        // docs/model.md, "Reference values from an independent implementation": 1° held at 60 km/h.
        let p = VehicleParams::default();
        let t = steady_turn(&p, 60.0, Condition::RoadWheel { delta_rad: 1f64.to_radians() }).unwrap();
        assert_relative_eq!(t.yaw_rate_rad_s, 0.100_247, max_relative = 1e-5);
        assert_relative_eq!(t.roll_rad.to_degrees(), 1.081_31, max_relative = 1e-5);
        assert_relative_eq!(t.ay_m_per_s2, 1.670_78, max_relative = 1e-5);
    }

    #[test]
    fn the_two_conditions_describe_the_same_turn() {
        let p = VehicleParams::default();
        let by_ay =
            steady_turn(&p, 80.0, Condition::LateralAcceleration { ay_m_per_s2: 0.3 * 9.81 }).unwrap();
        let by_delta = steady_turn(&p, 80.0, Condition::RoadWheel { delta_rad: by_ay.delta_rad }).unwrap();
        assert_relative_eq!(by_delta.ay_m_per_s2, 0.3 * 9.81, max_relative = 1e-9);
        assert_relative_eq!(by_delta.roll_rad, by_ay.roll_rad, max_relative = 1e-9);
    }

    #[test]
    fn a_right_turn_mirrors_a_left_turn() {
        let p = VehicleParams::default();
        let l = steady_turn(&p, 70.0, Condition::RoadWheel { delta_rad: 0.02 }).unwrap();
        let r = steady_turn(&p, 70.0, Condition::RoadWheel { delta_rad: -0.02 }).unwrap();
        assert_relative_eq!(l.yaw_rate_rad_s, -r.yaw_rate_rad_s, max_relative = 1e-9);
        assert_relative_eq!(l.roll_rad, -r.roll_rad, max_relative = 1e-9);
        assert_relative_eq!(l.fz_n[0], r.fz_n[1], max_relative = 1e-9);
    }

    #[test]
    fn straight_running_turns_unstable_at_the_critical_speed_of_an_oversteering_car() {
        // Weight moved back: oversteer, K < 0, critical speed √(−L/K) from the linear range.
        let p = VehicleParams { cg_to_front_axle_m: 1.75, cg_to_rear_axle_m: 0.8, ..Default::default() };
        let small = steady_turn(&p, 60.0, Condition::LateralAcceleration { ay_m_per_s2: 0.01 }).unwrap();
        let v = small.vx_m_per_s;
        let k = small.delta_rad / 0.01 - p.wheelbase_m() / (v * v); // rad per m/s²
        assert!(k < 0.0);
        let critical_kmh = 3.6 * (-p.wheelbase_m() / k).sqrt();
        let straight =
            |kmh: f64| steady_turn(&p, kmh, Condition::RoadWheel { delta_rad: 0.0 }).unwrap().growth_rate_1_s;
        assert!(straight(0.995 * critical_kmh) < 0.0, "{critical_kmh}");
        assert!(straight(1.005 * critical_kmh) > 0.0, "{critical_kmh}");
        // The default car understeers: straight running stays stable at any speed.
        let q = VehicleParams::default();
        for kmh in [30.0, 80.0, 200.0] {
            let t = steady_turn(&q, kmh, Condition::RoadWheel { delta_rad: 0.0 }).unwrap();
            assert!(t.growth_rate_1_s < 0.0, "{kmh}: {}", t.growth_rate_1_s);
        }
    }

    #[test]
    fn past_the_friction_limit_there_is_no_steady_turn() {
        let p = VehicleParams::default();
        assert!(steady_turn(&p, 80.0, Condition::LateralAcceleration { ay_m_per_s2: 1.5 * 9.81 }).is_none());
    }
}
