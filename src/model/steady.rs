//! Static stability measures from the model itself: the steady-state equilibrium of the
//! sprung and unsprung masses under a constant lateral acceleration, with the suspension
//! and tyre compliance and every load-transfer path of the vehicle model.
//!
//! - **Static stability factor** SSF = (t_w1 + t_w2)/(2 h_cg) with the whole vehicle's CG.
//! - **Quasi-static rollover threshold**: the lateral acceleration (g) at which both inner
//!   tyre loads reach zero (|RI| = 1) in that equilibrium, friction ignored (a tilt table).
//! - **Friction limit**: the lateral acceleration (g) at which either axle's required side
//!   force first exceeds the sum of its tyres' Magic Formula peaks at their transferred
//!   loads. Below the rollover threshold, the car slides before it tips.
//!
//! The lateral force is shared between the axles by moment balance about the CG
//! (F_Y,1 = m a_y a₂/L, F_Y,2 = m a_y a₁/L), aligning moments neglected. The equilibrium is
//! solved by Newton's method on the 7 vertical unknowns (z_s, φ, θ, four z_u).

use super::params::VehicleParams;
use super::vehicle::{roll_index, Corners, FRONT, SIDE};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

type Vec7 = SVector<f64, 7>;
type Mat7 = SMatrix<f64, 7, 7>;

/// The equilibrium at one lateral acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Equilibrium {
    /// Roll angle φ (rad).
    pub roll_rad: f64,
    /// Tyre loads FL FR RL RR (N), clipped at zero.
    pub fz_n: [f64; 4],
    /// Unclipped tyre loads (N): negative once a wheel hangs in the air.
    pub fz_raw_n: [f64; 4],
    /// Roll index.
    pub ri: f64,
}

/// The static measures of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticMeasures {
    /// Height of the whole vehicle's CG above the ground (m).
    pub h_cg_m: f64,
    /// Static stability factor (t_w1 + t_w2)/(2 h_cg).
    pub ssf: f64,
    /// Quasi-static rollover threshold (g), friction ignored; NaN if not found below 10 g.
    pub static_rollover_threshold_g: f64,
    /// Most lateral acceleration the tyres hold in steady cornering (g).
    pub friction_limit_g: f64,
    /// Whether the car tips before it slides in steady cornering (threshold < friction limit).
    pub tips_before_sliding: bool,
}

/// Newton iterations before a solve is taken to have no equilibrium. With the exact
/// Jacobian, the solves that converge take at most 7 (4 845 solves: the library vehicles
/// at 12 heights and 160 random variants of their springs, tyres, bars and roll centres);
/// past the tip, where none exists, Newton wanders until the cap, so the cap is most of
/// the searches' cost.
const MAX_NEWTON_ITERATIONS: usize = 20;

struct Model {
    corners: Corners,
    ms_h: f64,
    mass: f64,
    g: f64,
    share: [f64; 2],
    /// ∂(spring terms)/∂x: the residual's part that is linear in the state, as a matrix.
    springs_jacobian: Mat7,
}

impl Model {
    fn new(p: &VehicleParams) -> Self {
        let l = p.wheelbase_m();
        let g = p.gravity_m_per_s2;
        let mut m = Self {
            corners: Corners::of(p),
            ms_h: p.sprung_mass_kg * p.height_m,
            mass: p.total_mass_kg(),
            g,
            share: [p.cg_to_rear_axle_m / l, p.cg_to_front_axle_m / l],
            springs_jacobian: Mat7::zeros(),
        };
        // The spring terms are linear and homogeneous in x: column j is their value at the
        // j-th unit vector.
        for j in 0..7 {
            let col = m.spring_terms(&Vec7::ith(j, 1.0));
            m.springs_jacobian.set_column(j, &col);
        }
        m
    }

    /// The residual's terms in the spring and anti-roll-bar forces F_b at state
    /// x = [z_s, φ, θ, z_u×4]: vertical force, roll and pitch moments on the body, and
    /// −F_b on each wheel. Linear and homogeneous in x.
    fn spring_terms(&self, x: &Vec7) -> Vec7 {
        let (zs, phi, theta) = (x[0], x[1], x[2]);
        let zu = [x[3], x[4], x[5], x[6]];
        let mut fb = [0.0; 4];
        for k in 0..4 {
            fb[k] = -self.corners.k[k]
                * (zs + SIDE[k] * self.corners.tw[k] * phi + self.corners.x[k] * theta - zu[k]);
        }
        for axle in 0..2 {
            let (l, r) = (2 * axle, 2 * axle + 1);
            let two_t = 2.0 * self.corners.tw[l];
            let pair = self.corners.arb[axle] * (phi - (zu[l] - zu[r]) / two_t) / two_t;
            fb[l] -= pair;
            fb[r] += pair;
        }
        let mut res = Vec7::zeros();
        res[0] = fb.iter().sum();
        for k in 0..4 {
            res[1] += SIDE[k] * self.corners.tw[k] * fb[k];
            res[2] += self.corners.x[k] * fb[k];
            res[3 + k] = -fb[k];
        }
        res
    }

    /// Tyre load F_z = max(F_z0 − k_t z_u, 0) of corner `k` (N).
    fn tyre_load(&self, k: usize, zu: f64) -> f64 {
        (self.corners.fz0[k] - self.corners.kt * zu).max(0.0)
    }

    /// Residual of the static equations at state x = [z_s, φ, θ, z_u×4] and lateral
    /// acceleration `ay` (the vehicle model's equations with every rate zero).
    fn residual(&self, x: &Vec7, ay: f64) -> Vec7 {
        let mut res = self.spring_terms(x);
        let (sin_phi, cos_phi) = super::lanes::sin_cos1(x[1]);
        res[1] += self.ms_h * (ay * cos_phi + self.g * sin_phi);
        for k in 0..4 {
            let axle = if FRONT[k] { 0 } else { 1 };
            let fy_axle = self.mass * ay * self.share[axle];
            let q_geo = SIDE[k] * fy_axle * self.corners.rc[axle] / (2.0 * self.corners.tw[k]);
            let q_u = if self.corners.rw != 0.0 {
                SIDE[k] * 2.0 * self.corners.mu[k] * ay * (self.corners.rw - self.corners.rc[axle])
                    / (2.0 * self.corners.tw[k])
            } else {
                0.0
            };
            res[3 + k] += (self.tyre_load(k, x[3 + k]) - self.corners.fz0[k]) + q_geo + q_u;
        }
        res
    }

    /// ∂residual/∂x at x: the spring terms' constant matrix, the body's gravity and
    /// inertia moment in φ, and −k_t for each tyre still in contact.
    fn jacobian(&self, x: &Vec7, ay: f64) -> Mat7 {
        let mut jac = self.springs_jacobian;
        let (sin_phi, cos_phi) = super::lanes::sin_cos1(x[1]);
        jac[(1, 1)] += self.ms_h * (self.g * cos_phi - ay * sin_phi);
        for k in 0..4 {
            if self.tyre_load(k, x[3 + k]) > 0.0 {
                jac[(3 + k, 3 + k)] -= self.corners.kt;
            }
        }
        jac
    }

    /// Newton's method from `guess`, with the exact Jacobian (the equations are linear
    /// but for sin φ, cos φ and the clipped tyre loads). `None` where it diverges or has
    /// not converged within [`MAX_NEWTON_ITERATIONS`]: no equilibrium (past the tip).
    fn solve(&self, ay: f64, guess: &Vec7) -> Option<Vec7> {
        let mut x = *guess;
        for _ in 0..MAX_NEWTON_ITERATIONS {
            let r = self.residual(&x, ay);
            let dx = self.jacobian(&x, ay).lu().solve(&(-r))?;
            x += dx;
            if !x.iter().all(|v| v.is_finite()) || x[1].abs() > std::f64::consts::FRAC_PI_2 {
                return None;
            }
            if dx.amax() < 1e-13 * (1.0 + x.amax()) {
                let r = self.residual(&x, ay);
                return (r.amax() < 1e-6 * self.corners.fz0[0]).then_some(x);
            }
        }
        None
    }

    fn equilibrium(&self, x: &Vec7) -> Equilibrium {
        let raw = [0, 1, 2, 3].map(|k| self.corners.fz0[k] - self.corners.kt * x[3 + k]);
        let fz = raw.map(|f| f.max(0.0));
        Equilibrium { roll_rad: x[1], fz_n: fz, fz_raw_n: raw, ri: roll_index(&fz) }
    }
}

/// The steady-state equilibrium at lateral acceleration `ay_m_per_s2` (positive = left turn),
/// if one exists.
pub fn equilibrium(p: &VehicleParams, ay_m_per_s2: f64) -> Option<Equilibrium> {
    let m = Model::new(p);
    let x = m.solve(ay_m_per_s2, &Vec7::zeros())?;
    Some(m.equilibrium(&x))
}

/// Bisects the first a_y in (0, `hi_g`] (in g) where `crossed(a_y_g, equilibrium)` holds,
/// to 1e-7 g. `None` is passed where no equilibrium exists (past the tip). NaN if not
/// crossed by `hi_g`.
fn first_crossing_g(m: &Model, hi_g: f64, crossed: impl Fn(f64, Option<&Equilibrium>) -> bool) -> f64 {
    let zero = Vec7::zeros();
    let at = |ay_g: f64, guess: &Vec7| -> (bool, Option<Vec7>) {
        let sol = m.solve(ay_g * m.g, guess);
        let eq = sol.as_ref().map(|x| m.equilibrium(x));
        (crossed(ay_g, eq.as_ref()), sol)
    };
    if !at(hi_g, &zero).0 {
        return f64::NAN;
    }
    let (mut lo, mut hi) = (0.0, hi_g);
    let mut guess = zero;
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        match at(mid, &guess) {
            (true, _) => hi = mid,
            (false, sol) => {
                lo = mid;
                guess = sol.unwrap_or(zero); // continuation: the next solve starts here
            }
        }
    }
    hi
}

/// Highest lateral acceleration searched for either measure (g).
const SEARCH_LIMIT_G: f64 = 10.0;

/// SSF, the quasi-static rollover threshold and the friction limit of `p`.
pub fn static_measures(p: &VehicleParams) -> StaticMeasures {
    let m = Model::new(p);
    let tyres = super::wheels::Tyres::of(p);
    let peak = |axle: usize, fz_n: f64| match &tyres {
        Some(t) => t.peak_lateral_force_n(axle, fz_n),
        None => p.tyre.peak_lateral_force_n(fz_n * 1e-3),
    };
    // Both inner (left, in a left turn) wheels unloaded: |RI| = 1. No equilibrium at all
    // means the body has tipped (it turns freely about the outer tyres).
    let threshold = first_crossing_g(&m, SEARCH_LIMIT_G, |_, e| {
        e.is_none_or(|e| e.fz_raw_n[0] <= 0.0 && e.fz_raw_n[2] <= 0.0)
    });
    // Some axle needs more side force than its two tyres' peaks at their loads. Past the
    // tip the loads are fully transferred: each outer tyre carries its whole axle.
    let friction = first_crossing_g(&m, SEARCH_LIMIT_G, |ay_g, e| {
        let loads = e.map_or([0.0, 2.0 * m.corners.fz0[1], 0.0, 2.0 * m.corners.fz0[3]], |e| e.fz_n);
        (0..2).any(|axle| {
            let peak: f64 = (0..2).map(|j| peak(axle, loads[2 * axle + j])).sum();
            m.mass * ay_g * m.g * m.share[axle] > peak
        })
    });
    StaticMeasures {
        h_cg_m: p.cg_height_m(),
        ssf: p.static_stability_factor(),
        static_rollover_threshold_g: threshold,
        friction_limit_g: friction,
        tips_before_sliding: threshold < friction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The paper's car with anti-roll bars, roll centres and a wheel-centre height: every
    /// load-transfer path in play.
    fn with_bars_and_roll_centres() -> VehicleParams {
        VehicleParams {
            roll_centre_front_m: 0.1,
            roll_centre_rear_m: 0.15,
            wheel_centre_height_m: 0.3,
            anti_roll_front_nm_per_rad: 20_000.0,
            anti_roll_rear_nm_per_rad: 10_000.0,
            ..Default::default()
        }
    }

    /// The exact Jacobian is the residual's derivative (central differences), with bars,
    /// roll centres and the wheel centre in play, and one wheel off the ground.
    #[test]
    fn the_jacobian_is_the_residuals_derivative() {
        let m = Model::new(&with_bars_and_roll_centres());
        let lifted = 1.5 * m.corners.fz0[0] / m.corners.kt;
        let x = Vec7::from_column_slice(&[-0.02, 0.08, -0.01, lifted, -0.004, 0.003, -0.002]);
        let ay = 6.0;
        let jac = m.jacobian(&x, ay);
        for j in 0..7 {
            let h = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let col = (m.residual(&xp, ay) - m.residual(&xm, ay)) / (2.0 * h);
            for i in 0..7 {
                let tol = 1e-6 * col[i].abs().max(1.0);
                assert!((jac[(i, j)] - col[i]).abs() < tol, "∂r{i}/∂x{j}: {} vs {}", jac[(i, j)], col[i]);
            }
        }
        assert_eq!(jac[(3, 3)], m.springs_jacobian[(3, 3)], "a lifted wheel has no tyre stiffness");
    }

    #[test]
    fn at_rest_the_equilibrium_is_the_static_one() {
        let e = equilibrium(&VehicleParams::default(), 0.0).unwrap();
        assert_eq!(e.roll_rad, 0.0);
        assert_eq!(e.ri, 0.0);
    }

    #[test]
    fn small_lateral_acceleration_matches_the_series_roll_stiffness() {
        let p = VehicleParams::default();
        let ay = 1.0;
        let e = equilibrium(&p, ay).unwrap();
        let series = |k: f64, t: f64| {
            let (ks, kt) = (2.0 * k * t * t, 2.0 * p.tyre_vertical_stiffness_n_per_m * t * t);
            ks * kt / (ks + kt)
        };
        let k_eff = series(p.spring_front_n_per_m, p.half_track_front_m)
            + series(p.spring_rear_n_per_m, p.half_track_rear_m);
        let ms_h = p.sprung_mass_kg * p.height_m;
        // Linear: K φ = m_s h (a_y + g φ); exact with sin/cos to second order.
        assert_relative_eq!(e.roll_rad, ms_h * ay / (k_eff - ms_h * 9.81), max_relative = 1e-3);
        let total: f64 = e.fz_n.iter().sum();
        assert_relative_eq!(total, p.total_mass_kg() * 9.81, max_relative = 1e-9);
    }

    #[test]
    fn a_tall_car_tips_before_it_slides() {
        let s = static_measures(&VehicleParams { height_m: 1.1, ..Default::default() });
        assert!(s.static_rollover_threshold_g < s.friction_limit_g, "{s:?}");
        assert!(s.tips_before_sliding);
    }

    #[test]
    fn the_rigid_limit_is_the_static_stability_factor() {
        let mut p = with_bars_and_roll_centres();
        for k in
            [&mut p.spring_front_n_per_m, &mut p.spring_rear_n_per_m, &mut p.tyre_vertical_stiffness_n_per_m]
        {
            *k *= 1000.0;
        }
        p.anti_roll_front_nm_per_rad *= 1000.0;
        p.anti_roll_rear_nm_per_rad *= 1000.0;
        let s = static_measures(&p);
        // 0.023 % here (the README: within 0.06 %).
        assert_relative_eq!(s.static_rollover_threshold_g, s.ssf, max_relative = 3e-4);
        // h_cg = (m_s (h + h_rc,cg) + 4 m_u r_w) / m with the roll axis at the CG.
        let h_rc = (1.36 * 0.1 + 1.19 * 0.15) / 2.55;
        assert_relative_eq!(s.h_cg_m, (1740.0 * (0.55 + h_rc) + 164.0 * 0.3) / 1904.0, max_relative = 1e-12);
    }

    #[test]
    fn the_paper_car_slides_long_before_it_could_tip() {
        let s = static_measures(&VehicleParams::default());
        assert_relative_eq!(s.ssf, 1.612, max_relative = 1e-3);
        // The README's 1.462 g and 0.863 g, to the digits it prints.
        assert!((s.static_rollover_threshold_g - 1.462).abs() < 5e-4, "{s:?}");
        assert!((s.friction_limit_g - 0.863).abs() < 5e-4, "{s:?}");
        assert!(!s.tips_before_sliding);
    }
}
