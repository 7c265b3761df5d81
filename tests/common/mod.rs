//! Independent references the physics, manoeuvre, handling and extension tests compare
//! the full model with: the 1987 Magic Formula written from docs/model.md alone, the
//! linear two-degree-of-freedom bicycle model, and the roll stiffness of springs in series
//! with tyres.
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
        if let Some(t) = rollsweep::model::wheels::Tyres::of(p) {
            return Self::of_tyres(p, &t);
        }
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

    /// The bicycle of a vehicle on property-file tyres: each axle's cornering stiffness and
    /// pneumatic trail from central differences of its wheels' F_y and M_z, taken where the
    /// wheel gives no side force (a real tyre pulls at zero slip, so it runs straight at a
    /// small slip angle, and its aligning stiffness changes by percents within a few
    /// milliradians of it).
    fn of_tyres(p: &VehicleParams, t: &rollsweep::model::wheels::Tyres) -> Self {
        let vx = 80.0 / 3.6;
        let v = rollsweep::model::vehicle::Vehicle::new(p, vx, Default::default());
        let fz = v.static_loads_n();
        let h = 1e-5;
        let slope = |k: usize, a: f64| {
            let (fp, mp) = t.forces(k, fz[k], a + h, 0.0, vx);
            let (fm, mm) = t.forces(k, fz[k], a - h, 0.0, vx);
            ((fp - fm) / (2.0 * h), (mp - mm) / (2.0 * h))
        };
        let at_zero_force = |k: usize| {
            let mut a = 0.0;
            for _ in 0..20 {
                a -= t.forces(k, fz[k], a, 0.0, vx).0 / slope(k, a).0;
            }
            slope(k, a)
        };
        let (front, rear) = (at_zero_force(0), at_zero_force(2));
        let trail = |(c, m): (f64, f64)| -m / c;
        Self {
            c_n_per_rad: [2.0 * front.0, 2.0 * rear.0],
            axle_m: [p.cg_to_front_axle_m, p.cg_to_rear_axle_m],
            force_arm_m: [p.cg_to_front_axle_m - trail(front), p.cg_to_rear_axle_m + trail(rear)],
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

/// The 1987 Magic Formula written from docs/model.md's table alone ("Tyre: Magic
/// Formula"), with none of the library's code: its own guard, its own order of
/// operations, camber's shifts included. Returns (F_y, M_z) in N and N·m for F_z in kN,
/// α and γ in degrees.
pub fn magic_formula_from_the_docs(
    a: &[f64; 11],
    c: &[f64; 11],
    scale: f64,
    fz: f64,
    alpha: f64,
    gamma: f64,
) -> (f64, f64) {
    if fz <= 0.0 {
        return (0.0, 0.0);
    }
    let curve = |cc: f64, d: f64, bcd: f64, e: f64, sh: f64, sv: f64| {
        if d == 0.0 || bcd == 0.0 || !d.is_finite() || !bcd.is_finite() {
            return sv;
        }
        let b = bcd / (cc * d);
        let x = alpha + sh;
        let kappa = (1.0 - e) * x + (e / b) * (b * x).atan();
        d * (cc * (b * kappa).atan()).sin() + sv
    };
    let fy = curve(
        1.30,
        scale * (a[0] * fz.powi(2) + a[1] * fz),
        a[2] * (a[3] * (a[4] * fz).atan()).sin(),
        a[5] * fz.powi(2) + a[6] * fz + a[7],
        a[8] * gamma,
        (a[9] * fz.powi(2) + a[10] * fz) * gamma,
    );
    let mz = curve(
        2.40,
        c[0] * fz.powi(2) + c[1] * fz,
        (c[2] * fz.powi(2) + c[3] * fz) * (-c[4] * fz).exp(),
        c[5] * fz.powi(2) + c[6] * fz + c[7],
        c[8] * gamma,
        (c[9] * fz.powi(2) + c[10] * fz) * gamma,
    );
    (fy, mz)
}

/// The coefficient set docs/model.md lists (Bakker, Nyborg & Pacejka 1987), typed from
/// the page, not read from the library.
pub const DOC_A: [f64; 11] = [-22.1, 1011.0, 1078.0, 1.82, 0.208, 0.0, -0.354, 0.707, 0.028, 0.0, 14.8];
pub const DOC_C: [f64; 11] = [-2.72, -2.28, -1.86, -2.73, 0.110, -0.070, 0.643, -4.04, 0.015, -0.066, 0.945];
