//! Independent references the physics, manoeuvre and handling tests compare the full model
//! with: the linear two-degree-of-freedom bicycle model, and the roll stiffness of springs
//! in series with tyres.
#![allow(dead_code)]

use rollsweep::model::params::VehicleParams;
use rollsweep::model::tyre::MagicFormula;

/// The bicycle model: the Magic Formula's cornering stiffness and pneumatic trail at the
/// static loads, slip angles at the axles, each axle's force acting its trail behind it.
#[derive(Debug, Clone, Copy)]
pub struct Bicycle {
    /// Cornering stiffness of the front and rear axle (N/rad).
    pub c_n_per_rad: [f64; 2],
    /// CG to front and rear axle (m).
    pub axle_m: [f64; 2],
    /// CG to where the front and rear axle forces act: the axles moved back by the trails (m).
    pub force_arm_m: [f64; 2],
    /// Total mass (kg).
    pub mass_kg: f64,
    /// Yaw inertia (kg m²).
    pub yaw_inertia_kg_m2: f64,
}

impl Bicycle {
    /// The bicycle model of `p`.
    pub fn of(p: &VehicleParams) -> Self {
        let tyre = MagicFormula::default();
        let l = p.wheelbase_m();
        let g = p.gravity_m_per_s2;
        let fz_f =
            g * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + p.unsprung_mass_front_kg) / 1000.0;
        let fz_r =
            g * (p.sprung_mass_kg * p.cg_to_front_axle_m / (2.0 * l) + p.unsprung_mass_rear_kg) / 1000.0;
        let per_rad = 180.0 / std::f64::consts::PI;
        let c = |fz: f64| 2.0 * tyre.cornering_stiffness_n_per_deg(fz) * per_rad;
        // Pneumatic trail: M_z = −t·F_y, so each axle's force acts t behind it.
        let trail =
            |fz: f64| -tyre.aligning_stiffness_nm_per_deg(fz) / tyre.cornering_stiffness_n_per_deg(fz);
        Self {
            c_n_per_rad: [c(fz_f), c(fz_r)],
            axle_m: [p.cg_to_front_axle_m, p.cg_to_rear_axle_m],
            force_arm_m: [p.cg_to_front_axle_m - trail(fz_f), p.cg_to_rear_axle_m + trail(fz_r)],
            mass_kg: p.total_mass_kg(),
            yaw_inertia_kg_m2: p.yaw_inertia_kg_m2,
        }
    }

    /// Wheelbase (m).
    pub fn wheelbase_m(&self) -> f64 {
        self.axle_m[0] + self.axle_m[1]
    }

    /// Understeer gradient K (rad per m/s²): δ = L a_y / v² + K a_y in a steady turn.
    pub fn understeer_rad_per_ms2(&self) -> f64 {
        let ([c_f, c_r], [a, b]) = (self.c_n_per_rad, self.force_arm_m);
        self.mass_kg * (b / c_f - a / c_r) / (a + b)
    }

    /// Road-wheel angle (rad) of a steady turn at `ay_m_per_s2` and `v_m_per_s`.
    pub fn steady_steer_rad(&self, ay_m_per_s2: f64, v_m_per_s: f64) -> f64 {
        (self.wheelbase_m() / (v_m_per_s * v_m_per_s) + self.understeer_rad_per_ms2()) * ay_m_per_s2
    }

    /// (v̇_y, ṙ) at state (v_y, r), road-wheel angle `delta_rad`, speed `v_m_per_s`.
    pub fn derivatives(&self, v_m_per_s: f64, delta_rad: f64, x: [f64; 2]) -> [f64; 2] {
        let ([c_f, c_r], [a, b], [a_f, b_r]) = (self.c_n_per_rad, self.axle_m, self.force_arm_m);
        let f_f = c_f * (delta_rad - (x[0] + a * x[1]) / v_m_per_s);
        let f_r = -c_r * (x[0] - b * x[1]) / v_m_per_s;
        [(f_f + f_r) / self.mass_kg - v_m_per_s * x[1], (a_f * f_f - b_r * f_r) / self.yaw_inertia_kg_m2]
    }
}

/// Roll stiffness of the suspension springs in series with the vertical tyre stiffness,
/// both axles (N m/rad): the steady roll of a car without bars or roll centres.
pub fn series_roll_stiffness_nm_per_rad(p: &VehicleParams) -> f64 {
    let series = |k_s: f64, k_t: f64| k_s * k_t / (k_s + k_t);
    let axle = |k: f64, t: f64| series(2.0 * k * t * t, 2.0 * p.tyre_vertical_stiffness_n_per_m * t * t);
    axle(p.spring_front_n_per_m, p.half_track_front_m) + axle(p.spring_rear_n_per_m, p.half_track_rear_m)
}
