//! The paper's 10-DOF vehicle: state layout, per-run constants, the right-hand side, and
//! the rollover measures computed from a state.
//!
//! Axes are ISO 8855 (x forward, y left, z up); roll φ > 0 lifts the left side, pitch
//! θ > 0 lifts the nose, yaw and steering are positive to the left. Corners are indexed
//! FL, FR, RL, RR (axle i ∈ {front, rear}, side j ∈ {left, right}); x₁ = +a₁, x₂ = −a₂,
//! s_left = +1, s_right = −1. Vertical displacements are measured from static equilibrium.
//!
//! Equations (paper eqs. 1–20 as restated in docs/model.md, with the documented extensions):
//!
//! ```text
//! z_b,ij = z_s + s_j t_wi φ + x_i θ
//! F_s,ij = −K_ij (z_b,ij − z_u,ij) − C_ij (ż_b,ij − ż_u,ij)              (on the body, up)
//! F_arb,ij = −s_j K_arb,i (φ − φ_u,i)/(2 t_wi),  φ_u,i = (z_u,i1 − z_u,i2)/(2 t_wi)
//! F_z,ij = max(0, F_z0,ij − K_T z_u,ij)
//! m_s z̈_s = Σ F_b,ij                     (F_b = F_s + F_arb)
//! (J_φ + m_s h²) φ̈ = Σ s_j t_wi F_b,ij + m_s h (a_y cos φ + g sin φ)
//! (J_θ + m_s h_θ²) θ̈ = Σ x_i F_b,ij      (constant speed: a_x = 0)
//! m_u,i z̈_u,ij = (F_z,ij − F_z0,ij) − F_b,ij + Q_geo,ij + Q_u,ij
//! α_ij = δ_ij − atan2(v_y + x_i r, v_x − s_j t_wi r)
//! m (v̇_y + r v_x) = Σ F_Y,ij + F_w,    J_ψ ṙ = Σ (x_i F_Y,ij − s_j t_wi F_X,ij + M_z,ij) + c_w F_w
//! ```

use super::lanes::{self, Lanes, Path, F4};
use super::params::VehicleParams;
use super::tyre::MagicFormula;
use super::wheels::Tyres;
use serde::{Deserialize, Serialize};

/// Number of first-order states at constant speed.
pub const N_STATES: usize = 19;

/// The state vector: see [`ix`] for the layout.
pub type State = [f64; N_STATES];

/// Indices into [`State`].
pub mod ix {
    /// Sprung-mass heave z_s (m).
    pub const ZS: usize = 0;
    /// Roll angle φ (rad).
    pub const PHI: usize = 1;
    /// Pitch angle θ (rad).
    pub const THETA: usize = 2;
    /// Wheel vertical displacements z_u, FL FR RL RR (m).
    pub const ZU: [usize; 4] = [3, 4, 5, 6];
    /// Heave rate ż_s (m/s).
    pub const ZS_DOT: usize = 7;
    /// Roll rate φ̇ (rad/s).
    pub const PHI_DOT: usize = 8;
    /// Pitch rate θ̇ (rad/s).
    pub const THETA_DOT: usize = 9;
    /// Wheel vertical velocities ż_u, FL FR RL RR (m/s).
    pub const ZU_DOT: [usize; 4] = [10, 11, 12, 13];
    /// Lateral velocity v_y in body axes (m/s).
    pub const VY: usize = 14;
    /// Yaw rate r (rad/s).
    pub const R: usize = 15;
    /// Yaw angle ψ (rad).
    pub const PSI: usize = 16;
    /// Earth-frame position X (m).
    pub const X: usize = 17;
    /// Earth-frame position Y (m).
    pub const Y: usize = 18;
}

/// How the lateral inertia is written (docs/model.md, "Planar dynamics", paper-literal kinematics).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Kinematics {
    /// m (v̇_y + r v_x) = Σ F_Y: the rigid-body kinematics (default).
    #[default]
    Body,
    /// The paper's m v̇_y + m (β̇ + r) v_x = Σ F_Y, which counts the side-slip rate twice.
    Paper,
}

impl Kinematics {
    /// The name used in specs, flags and output columns.
    pub fn name(self) -> &'static str {
        match self {
            Kinematics::Body => "body",
            Kinematics::Paper => "paper",
        }
    }

    /// Parses `body` or `paper`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "body" => Some(Kinematics::Body),
            "paper" => Some(Kinematics::Paper),
            _ => None,
        }
    }
}

/// How the right-hand side evaluates the tyres.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// One wheel at a time with libm's `atan`, `sin`, `exp`: the reference.
    Scalar,
    /// The four wheels as four SIMD lanes with the polynomial functions of
    /// [`crate::model::lanes`] (within 2 ulp of libm): the default.
    #[default]
    Simd,
}

impl Kernel {
    /// The name in specs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Scalar => "scalar",
            Kernel::Simd => "simd",
        }
    }

    /// The instructions this kernel's evaluation runs on when the vector path is `path`:
    /// the scalar kernel, the reference build, stays on the baseline.
    pub fn runs_on(self, path: Path) -> Path {
        match self {
            Kernel::Scalar => Path::Sse2,
            Kernel::Simd => path,
        }
    }
}

impl crate::model::quantity::Choice for Kinematics {
    const ALL: &'static [Self] = &[Kinematics::Body, Kinematics::Paper];
    fn name(self) -> &'static str {
        Kinematics::name(self)
    }
    fn doc(self) -> &'static str {
        match self {
            Kinematics::Body => "m (v̇_y + r v_x) = ΣF_Y (default).",
            Kinematics::Paper => "The paper-literal form with the side-slip rate counted twice.",
        }
    }
}

impl crate::model::quantity::Choice for Kernel {
    const ALL: &'static [Self] = &[Kernel::Simd, Kernel::Scalar];
    fn name(self) -> &'static str {
        Kernel::name(self)
    }
    fn doc(self) -> &'static str {
        match self {
            Kernel::Simd => "The four wheels as SIMD lanes (default).",
            Kernel::Scalar => "One wheel at a time with libm: the reference.",
        }
    }
}

/// Side sign s_j per corner (FL, FR, RL, RR).
pub const SIDE: [f64; 4] = [1.0, -1.0, 1.0, -1.0];
/// Whether each corner is on the front axle.
pub const FRONT: [bool; 4] = [true, true, false, false];

/// Quantities besides the derivatives that one right-hand-side evaluation yields.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Aux {
    /// Road-wheel angle δ (rad).
    pub delta_rad: f64,
    /// Lateral acceleration of the body a_y = v̇_y + r v_x (m/s²).
    pub ay_m_per_s2: f64,
    /// Lateral tyre force of each axle in body axes, front and rear (N).
    pub fy_axle_n: [f64; 2],
    /// Longitudinal acceleration of the body a_x = v̇_x − r v_y (m/s²): 0 at constant
    /// speed and while a speed program holds the speed.
    pub ax_m_per_s2: f64,
}

/// Forward speed as a state: the speed and what the pedals ask of the tyres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Forward speed v_x (m/s).
    pub vx_m_per_s: f64,
    /// The longitudinal force asked of the tyres in total (N, positive forward), or `None`
    /// while the speed is held exactly (no longitudinal force or acceleration, as at
    /// constant speed).
    pub demand_n: Option<f64>,
}

/// The per-run constants of the longitudinal equation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Longitudinal {
    /// Rolling-resistance coefficient f_r (-).
    rolling_resistance: f64,
    /// ½ ρ C_d A (kg/m).
    half_rho_cda: f64,
    /// Each wheel's share of a braking and of a drive demand (-), FL FR RL RR.
    brake_share: [f64; 4],
    drive_share: [f64; 4],
    /// m_s h_θ (kg·m): the pitch moment per unit of a_x.
    ms_h_theta: f64,
}

/// Each wheel's lateral force (N, wheel axes) and aligning moment (N·m), FL FR RL RR.
type WheelForces = ([f64; 4], [f64; 4]);

/// The per-corner constants of a vehicle (FL, FR, RL, RR; per axle front, rear), shared
/// by the dynamic model and the steady-state solver so that both stand on the same loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corners {
    /// Spring rate per corner (N/m).
    pub k: [f64; 4],
    /// Tyre vertical stiffness (N/m).
    pub kt: f64,
    /// Half track per corner (m).
    pub tw: [f64; 4],
    /// Longitudinal position per corner, positive ahead of the CG (m).
    pub x: [f64; 4],
    /// Static tyre load per corner (N).
    pub fz0: [f64; 4],
    /// Unsprung mass per corner (kg).
    pub mu: [f64; 4],
    /// Anti-roll bar stiffness per axle (N m/rad).
    pub arb: [f64; 2],
    /// Roll-centre height per axle (m).
    pub rc: [f64; 2],
    /// Wheel-centre height (m).
    pub rw: f64,
}

impl Corners {
    /// The corners of `p`.
    pub fn of(p: &VehicleParams) -> Self {
        let l = p.wheelbase_m();
        let g = p.gravity_m_per_s2;
        let (mu_f, mu_r) = (p.unsprung_mass_front_kg, p.unsprung_mass_rear_kg);
        let fz0_f = g * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + mu_f);
        let fz0_r = g * (p.sprung_mass_kg * p.cg_to_front_axle_m / (2.0 * l) + mu_r);
        let (tf, tr) = (p.half_track_front_m, p.half_track_rear_m);
        let (kf, kr) = (p.spring_front_n_per_m, p.spring_rear_n_per_m);
        Self {
            k: [kf, kf, kr, kr],
            kt: p.tyre_vertical_stiffness_n_per_m,
            tw: [tf, tf, tr, tr],
            x: [p.cg_to_front_axle_m, p.cg_to_front_axle_m, -p.cg_to_rear_axle_m, -p.cg_to_rear_axle_m],
            fz0: [fz0_f, fz0_f, fz0_r, fz0_r],
            mu: [mu_f, mu_f, mu_r, mu_r],
            arb: [p.anti_roll_front_nm_per_rad, p.anti_roll_rear_nm_per_rad],
            rc: [p.roll_centre_front_m, p.roll_centre_rear_m],
            rw: p.wheel_centre_height_m,
        }
    }
}

/// Per-run constants: everything that does not change during a run, computed once.
#[derive(Debug, Clone)]
pub struct Vehicle {
    params: VehicleParams,
    kernel: Kernel,
    path: Path,
    tyre: MagicFormula,
    /// The tyres where a property file, camber or pressure is set; `None`: the 1987
    /// formula upright on every wheel, on the kernels below.
    tyres: Option<Tyres>,
    kinematics: Kinematics,
    vx: f64,
    mass: f64,
    inv_mass: f64,
    inv_ms: f64,
    inv_mu: [f64; 4],
    corners: Corners,
    /// s_j t_wi per corner (m): the lateral position of each wheel.
    side_tw: [f64; 4],
    /// Per-corner factors: −K (N/m) of the springs, 2 t_w (m) of the bars, and the wheel
    /// equations' force pairs per unit of their cause, Q_geo / F_Y,axle = s h_rc / (2 t_w) (-) and
    /// Q_u / a_y = s 2 m_u (h_w − h_rc) / (2 t_w) (kg), so that an evaluation multiplies
    /// once where it divided.
    neg_k: [f64; 4],
    two_tw: [f64; 4],
    q_geo_per_n: [f64; 4],
    q_u_per_m_s2: [f64; 4],
    c: [f64; 4],
    inv_roll_inertia: f64,
    inv_pitch_inertia: f64,
    inv_yaw_inertia: f64,
    ms_h: f64,
    g: f64,
    crosswind: f64,
    crosswind_arm: f64,
    long: Longitudinal,
}

impl Vehicle {
    /// Builds the per-run constants for `params` at constant forward speed `vx_m_per_s`.
    pub fn new(params: &VehicleParams, vx_m_per_s: f64, kinematics: Kinematics) -> Self {
        let p = params;
        let g = p.gravity_m_per_s2;
        let h = p.height_m;
        let h_theta = p.pitch_height_m.unwrap_or(h);
        let corners = Corners::of(p);
        Self {
            params: p.clone(),
            kernel: Kernel::default(),
            path: Path::chosen(),
            tyre: p.tyre,
            tyres: Tyres::of(p),
            kinematics,
            vx: vx_m_per_s,
            mass: p.total_mass_kg(),
            inv_mass: 1.0 / p.total_mass_kg(),
            inv_ms: 1.0 / p.sprung_mass_kg,
            inv_mu: corners.mu.map(|m| 1.0 / m),
            side_tw: [0, 1, 2, 3].map(|i| SIDE[i] * corners.tw[i]),
            neg_k: corners.k.map(|k| -k),
            two_tw: corners.tw.map(|t| 2.0 * t),
            q_geo_per_n: [0, 1, 2, 3].map(|i| q_geo_per_n(&corners, i)),
            q_u_per_m_s2: [0, 1, 2, 3].map(|i| q_u_per_m_s2(&corners, i)),
            corners,
            c: [
                p.damper_front_ns_per_m,
                p.damper_front_ns_per_m,
                p.damper_rear_ns_per_m,
                p.damper_rear_ns_per_m,
            ],
            inv_roll_inertia: 1.0 / (p.roll_inertia_kg_m2 + p.sprung_mass_kg * h * h),
            inv_pitch_inertia: 1.0 / (p.pitch_inertia_kg_m2 + p.sprung_mass_kg * h_theta * h_theta),
            inv_yaw_inertia: 1.0 / p.yaw_inertia_kg_m2,
            ms_h: p.sprung_mass_kg * h,
            g,
            crosswind: p.crosswind_n,
            crosswind_arm: p.crosswind_arm_m,
            long: Longitudinal {
                rolling_resistance: p.rolling_resistance,
                half_rho_cda: 0.5 * DEFAULT_AIR_DENSITY_KG_M3 * p.drag_area_m2,
                brake_share: axle_shares(p.brake_front_share),
                drive_share: axle_shares(p.drive_front_share),
                ms_h_theta: p.sprung_mass_kg * h_theta,
            },
        }
    }

    /// The same vehicle in air of density `rho_kg_m3` (kg/m³; by default
    /// [`DEFAULT_AIR_DENSITY_KG_M3`]), which only runs whose speed is a state feel.
    pub fn with_air_density(mut self, rho_kg_m3: f64) -> Self {
        self.long.half_rho_cda = 0.5 * rho_kg_m3 * self.params.drag_area_m2;
        self
    }

    /// Total mass m (kg).
    pub fn mass_kg(&self) -> f64 {
        self.mass
    }

    /// The same vehicle evaluated with `kernel`.
    pub fn with_kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// The kernel its right-hand side runs on.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// The same vehicle with its vector kernel on `path` (by default [`Path::chosen`]).
    /// Every path gives the same bits; the tests run each one the CPU supports.
    ///
    /// # Panics
    /// If this CPU cannot run `path` ([`Path::supported`]).
    pub fn with_path(mut self, path: Path) -> Self {
        assert!(path.supported(), "this CPU cannot run the {} kernel", path.name());
        self.path = path;
        self
    }

    /// The instructions its vector kernel runs on.
    pub fn path(&self) -> Path {
        self.path
    }

    /// The parameters this vehicle was built from.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }

    /// The lateral kinematics it was built with.
    pub fn kinematics(&self) -> Kinematics {
        self.kinematics
    }

    /// Constant forward speed v_x (m/s).
    pub fn vx_m_per_s(&self) -> f64 {
        self.vx
    }

    /// Static tyre loads F_z0 per corner, FL FR RL RR (N).
    pub fn static_loads_n(&self) -> [f64; 4] {
        self.corners.fz0
    }

    /// Vertical tyre stiffness K_T (N/m).
    pub fn tyre_stiffness_n_per_m(&self) -> f64 {
        self.corners.kt
    }

    /// The wheel displacement z_u (m) at which corner `k`'s tyre load reaches zero.
    pub fn lift_displacement_m(&self, k: usize) -> f64 {
        self.corners.fz0[k] / self.corners.kt
    }

    /// The fastest rate of the linearised dynamics at rest (1/s) and which mode it is:
    /// the wheel hop of either axle (wheel mass on spring, tyre and bar) or, at low speed,
    /// the lateral and yaw responses of the tyres. Bounds the stable step of explicit methods.
    pub fn fastest_mode(&self) -> (f64, String) {
        let mut best = (0.0, String::new());
        for axle in 0..2 {
            let k = 2 * axle;
            let m = self.corners.mu[k];
            let stiffness = self.corners.k[k]
                + self.corners.kt
                + self.corners.arb[axle] / (2.0 * self.corners.tw[k] * self.corners.tw[k]);
            let omega = (stiffness / m).sqrt();
            let zeta = self.c[k] / (2.0 * (stiffness * m).sqrt());
            let rate = if zeta <= 1.0 { omega } else { omega * (zeta + (zeta * zeta - 1.0).sqrt()) };
            if rate > best.0 {
                let name = if axle == 0 { "front" } else { "rear" };
                best =
                    (rate, format!("{:.1} Hz {name} wheel-hop mode", omega / (2.0 * std::f64::consts::PI)));
            }
        }
        let [c_f, c_r] = self.axle_cornering_stiffness_n_per_rad();
        let lateral = (c_f + c_r) / (self.mass * self.vx);
        let yaw = (self.corners.x[0].powi(2) * c_f + self.corners.x[2].powi(2) * c_r) * self.inv_yaw_inertia
            / self.vx;
        if lateral.max(yaw) > best.0 {
            best = (lateral.max(yaw), format!("tyre lateral/yaw response at {:.1} km/h", self.vx * 3.6));
        }
        best
    }

    /// Cornering stiffness of each axle, front and rear (N/rad), at the static loads.
    pub fn axle_cornering_stiffness_n_per_rad(&self) -> [f64; 2] {
        if let Some(t) = &self.tyres {
            return [0, 1]
                .map(|axle| 2.0 * t.cornering_stiffness_n_per_rad(axle, self.corners.fz0[2 * axle]));
        }
        let per_rad = 180.0 / std::f64::consts::PI;
        [0, 2].map(|k| 2.0 * self.tyre.cornering_stiffness_n_per_deg(self.corners.fz0[k] * 1e-3) * per_rad)
    }

    /// The linear understeer gradient K_us = (m / L)(a₂ / C_f − a₁ / C_r) (rad per m/s²):
    /// the steer a steady turn needs beyond Ackermann's L / R, per unit of a_y.
    pub fn understeer_gradient_rad_per_m_s2(&self) -> f64 {
        let [c_f, c_r] = self.axle_cornering_stiffness_n_per_rad();
        let p = &self.params;
        p.total_mass_kg() / p.wheelbase_m() * (p.cg_to_rear_axle_m / c_f - p.cg_to_front_axle_m / c_r)
    }

    /// The state at rest: static equilibrium moving straight ahead.
    pub fn initial_state(&self) -> State {
        [0.0; N_STATES]
    }

    /// Tyre loads F_z per corner (N), clipped at zero: a wheel can lift, not pull.
    #[inline]
    pub fn tyre_loads_n(&self, y: &State) -> [f64; 4] {
        self.tyre_loads(F4::from_array(ix::ZU.map(|i| y[i]))).to_array()
    }

    /// F_z = max(F_z0 − k_t z_u, 0) (N) on the four corners' lanes of z_u (m).
    #[inline(always)]
    fn tyre_loads<L: Lanes>(&self, zu: L) -> L {
        (L::from_array(self.corners.fz0) - L::splat(self.corners.kt) * zu).max(L::splat(0.0))
    }

    /// Right-hand side ẏ = f(t, y) with steering input `delta_rad` (road-wheel angle).
    /// Pure and allocation-free: the suspension, the tyres, the lateral motion, then the
    /// body's and the wheels' accelerations.
    ///
    /// The vector kernel is compiled once per [`Path`], the whole evaluation with it (not
    /// just the tyres), so that on AVX2 the body angles' sine and cosine are one 256-bit
    /// vector too; the scalar kernel runs on the baseline.
    #[inline]
    pub fn derivatives(&self, y: &State, delta_rad: f64, dy: &mut State) -> Aux {
        self.derivatives_driven(y, delta_rad, None, dy)
    }

    /// [`Vehicle::derivatives`] with forward speed a state: `drive` gives v_x and the
    /// longitudinal force asked of the tyres (`None`: the constant speed of
    /// [`Vehicle::new`]). The caller integrates v̇_x = a_x + r v_y from [`Aux::ax_m_per_s2`].
    #[inline]
    pub fn derivatives_driven(&self, y: &State, delta_rad: f64, drive: Option<Drive>, dy: &mut State) -> Aux {
        match self.kernel.runs_on(self.path) {
            // SAFETY: `with_path` and `Path::chosen` only ever pick Avx2 on a CPU with AVX2.
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => unsafe { self.derivatives_avx2(y, delta_rad, drive, dy) },
            _ => self.derivatives_on::<F4>(y, delta_rad, drive, dy),
        }
    }

    /// [`Vehicle::derivatives_on`] on 256-bit AVX registers, compiled with AVX2 enabled.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn derivatives_avx2(
        &self,
        y: &State,
        delta_rad: f64,
        drive: Option<Drive>,
        dy: &mut State,
    ) -> Aux {
        self.derivatives_on::<lanes::avx2::Avx4>(y, delta_rad, drive, dy)
    }

    /// The right-hand side with the vector kernel's lanes `L`.
    #[inline(always)]
    fn derivatives_on<L: Lanes>(
        &self,
        y: &State,
        delta_rad: f64,
        drive: Option<Drive>,
        dy: &mut State,
    ) -> Aux {
        let vx = drive.map_or(self.vx, |d| d.vx_m_per_s);
        let [phi_sc, delta_sc, (sin_psi, cos_psi)] =
            self.angles_sin_cos::<L>(y[ix::PHI], delta_rad, y[ix::PSI]);
        let (fb, fz) = self.suspension_forces::<L>(y);
        let wheels = match (&self.tyres, self.kernel) {
            (Some(tyres), Kernel::Scalar) => self.fitted_tyre_forces(tyres, y, vx, delta_rad, &fz.to_array()),
            (None, Kernel::Scalar) => self.tyre_forces(y, vx, delta_rad, &fz.to_array()),
            (_, Kernel::Simd) => self.tyre_forces4::<L>(y, vx, delta_rad, fz),
        };
        let (fy_axle, yaw_moment, ax) = match drive.and_then(|d| d.demand_n) {
            None => {
                let (fy_axle, yaw_moment) = self.in_body_axes(wheels, delta_sc);
                (fy_axle, yaw_moment, None)
            }
            Some(demand_n) => {
                let (wheels, fx) = match &self.tyres {
                    Some(tyres) if self.params.has_tyre_files() => {
                        self.combined_slip(tyres, y, vx, delta_rad, wheels, demand_n, fz.to_array())
                    }
                    _ => self.friction_ellipse(wheels, demand_n, &fz.to_array()),
                };
                let (fy_axle, yaw_moment, fx_body) = self.in_body_axes_driven(wheels, &fx, delta_sc);
                let drag = self.long.half_rho_cda * vx * vx.abs();
                (fy_axle, yaw_moment, Some((fx_body - drag) * self.inv_mass))
            }
        };
        let lateral_force = fy_axle[0] + fy_axle[1] + self.crosswind;
        let ay = lateral_force * self.inv_mass;
        self.body_accelerations(y, phi_sc, ay, ax, &fb.to_array(), dy);
        self.wheel_accelerations::<L>(y, ay, fb, fz, &fy_axle, dy);
        let (vy, r) = (y[ix::VY], y[ix::R]);
        dy[ix::VY] = self.vy_dot(vy, r, vx, ay);
        dy[ix::R] = yaw_moment * self.inv_yaw_inertia;
        dy[ix::PSI] = r;
        dy[ix::X] = vx * cos_psi - vy * sin_psi;
        dy[ix::Y] = vx * sin_psi + vy * cos_psi;
        Aux { delta_rad, ay_m_per_s2: ay, fy_axle_n: fy_axle, ax_m_per_s2: ax.unwrap_or(0.0) }
    }

    /// Each wheel's longitudinal force (N, wheel axes) for a total demand `demand_n`
    /// (N), its lateral force and aligning moment reduced by the friction ellipse, and
    /// rolling resistance added: F_x = clamp(share·demand, ±D_x) − f_r F_z, with
    /// F_y and M_z multiplied by √(1 − (F_x / D_x)²), D_x the 1987 formula's peak
    /// longitudinal force at the wheel's load (Pacejka, *Tyre and Vehicle Dynamics*,
    /// 3rd ed. 2012, §4.3: the friction ellipse). A lifted wheel gives nothing.
    #[inline(always)]
    fn friction_ellipse(
        &self,
        (mut fy, mut mz): WheelForces,
        demand_n: f64,
        fz: &[f64; 4],
    ) -> (WheelForces, [f64; 4]) {
        let share = if demand_n < 0.0 { &self.long.brake_share } else { &self.long.drive_share };
        let mut fx = [0.0; 4];
        for k in 0..4 {
            if fz[k] <= 0.0 {
                continue;
            }
            let d_x = self.tyre.longitudinal_curve(fz[k] * 1e-3).d;
            let f = (share[k] * demand_n).clamp(-d_x, d_x);
            let used = f / d_x;
            let keep = (1.0 - used * used).max(0.0).sqrt();
            fy[k] *= keep;
            mz[k] *= keep;
            fx[k] = f - self.long.rolling_resistance * fz[k];
        }
        ((fy, mz), fx)
    }

    /// [`Vehicle::friction_ellipse`] for the wheels on property files replaced by the
    /// file's combined slip: each such wheel's share of the demand is met at the slip
    /// ratio that gives it, or held at the peak of F_x on its side
    /// ([`super::tir::lanes::demanded`]); its F_y is the combined-slip force there and its
    /// M_z the pure-slip moment times the same G_yκ. Rolling resistance is added as on the
    /// 1987 wheels, and a lifted wheel gives nothing. On the portable lanes on every path
    /// (the same bits), and not inlined: the solve is large, and compiled once.
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    fn combined_slip(
        &self,
        tyres: &Tyres,
        y: &State,
        vx: f64,
        delta_rad: f64,
        pure: WheelForces,
        demand_n: f64,
        fz: [f64; 4],
    ) -> (WheelForces, [f64; 4]) {
        let ((fy_e, mz_e), fx_e) = self.friction_ellipse(pure, demand_n, &fz);
        let share = if demand_n < 0.0 { self.long.brake_share } else { self.long.drive_share };
        let alpha = match self.kernel {
            Kernel::Scalar => F4::from_array([0, 1, 2, 3].map(|k| self.slip_angle_rad(y, vx, delta_rad, k))),
            Kernel::Simd => self.slip_angles4::<F4>(y, vx, delta_rad),
        };
        let (fz, demand) = (F4::from_array(fz), F4::from_array(share) * F4::splat(demand_n));
        let Some((on_file, d)) = tyres.demanded4(fz, alpha, y[ix::PHI], demand) else {
            return ((fy_e, mz_e), fx_e);
        };
        let zero = F4::splat(0.0);
        let loaded = fz.simd_gt(zero);
        let fx_file = d.fx_n - F4::splat(self.long.rolling_resistance) * fz;
        let pick =
            |file: F4, other: [f64; 4]| on_file.select(loaded.select(file, zero), F4::from_array(other));
        let fy = pick(d.fy_n, fy_e).to_array();
        let mz = pick(F4::from_array(pure.1) * d.gyk, mz_e).to_array();
        let fx = pick(fx_file, fx_e).to_array();
        ((fy, mz), fx)
    }

    /// [`Vehicle::in_body_axes`] with longitudinal wheel forces `fx` (N, wheel axes):
    /// F_X = F_x cos δ − F_y sin δ and F_Y = F_x sin δ + F_y cos δ on the steered wheels.
    /// Returns the lateral force per axle (N), the yaw moment (N·m) and Σ F_X (N).
    #[inline(always)]
    fn in_body_axes_driven(
        &self,
        (fy, mz): WheelForces,
        fx: &[f64; 4],
        (sin_d, cos_d): (f64, f64),
    ) -> ([f64; 2], f64, f64) {
        let mut fy_axle = [0.0; 2];
        let mut yaw_moment = self.crosswind_arm * self.crosswind;
        let mut fx_body = 0.0;
        for k in 0..4 {
            let (f_yb, f_xb) = match FRONT[k] {
                true => (fx[k] * sin_d + fy[k] * cos_d, fx[k] * cos_d - fy[k] * sin_d),
                false => (fy[k], fx[k]),
            };
            fy_axle[k / 2] += f_yb;
            fx_body += f_xb;
            yaw_moment += self.corners.x[k] * f_yb - SIDE[k] * self.corners.tw[k] * f_xb + mz[k];
        }
        (fy_axle, yaw_moment, fx_body)
    }

    /// Suspension and anti-roll-bar forces on the body at each corner, F_b (N, up on the
    /// body), and the tyre loads F_z (N, ≥ 0). The four corners are four lanes `L`: each
    /// lane takes the scalar form's operations in its order, so the bits are the same.
    /// Both stay in lanes for the tyres and the wheels, with no round trip through an
    /// array; the bars' pairs are subtracted as one vector.
    #[inline(always)]
    fn suspension_forces<L: Lanes>(&self, y: &State) -> (L, L) {
        let k = L::splat;
        let corners = |i: [usize; 4]| L::from_array(i.map(|i| y[i]));
        let (zu, zu_d) = (corners(ix::ZU), corners(ix::ZU_DOT));
        let (side_t, x) = (L::from_array(self.side_tw), L::from_array(self.corners.x));
        // z_b = z_s + s t φ + x θ, and its rate.
        let zb = (k(y[ix::ZS]) + side_t * k(y[ix::PHI])) + x * k(y[ix::THETA]);
        let zb_d = (k(y[ix::ZS_DOT]) + side_t * k(y[ix::PHI_DOT])) + x * k(y[ix::THETA_DOT]);
        let spring = L::from_array(self.neg_k) * (zb - zu);
        let fb = spring - L::from_array(self.c) * (zb_d - zu_d);
        let fz = self.tyre_loads(zu);
        // The bar's pair, −p on the left and +p on the right: f − (−p) is f + p, bit for
        // bit; where there is no bar, f − 0 leaves every f as it is (−0 included).
        let mut bar = [0.0; 4];
        for axle in 0..2 {
            if self.corners.arb[axle] != 0.0 {
                let (l, rr) = (2 * axle, 2 * axle + 1);
                let two_t = self.two_tw[l];
                let phi_u = (y[ix::ZU[l]] - y[ix::ZU[rr]]) / two_t;
                let pair = self.corners.arb[axle] * (y[ix::PHI] - phi_u) / two_t;
                (bar[l], bar[rr]) = (pair, -pair);
            }
        }
        (fb - L::from_array(bar), fz)
    }

    /// Tyre forces: the slip angle per wheel, then the Magic Formula. Returns each
    /// wheel's lateral force (N, wheel axes) and aligning moment (N·m).
    #[inline(always)]
    fn tyre_forces(&self, y: &State, vx: f64, delta_rad: f64, fz: &[f64; 4]) -> WheelForces {
        let wheel = |k: usize| {
            let alpha_deg = self.slip_angle_rad(y, vx, delta_rad, k).to_degrees();
            self.tyre.lateral_and_aligning(fz[k] * 1e-3, alpha_deg, 0.0)
        };
        let forces = [0, 1, 2, 3].map(wheel);
        (forces.map(|f| f.0), forces.map(|f| f.1))
    }

    /// The slip angle α (rad, the vehicle's sign: steer minus direction of travel) of
    /// wheel `k` at forward speed `vx` (m/s) and road-wheel angle `delta_rad`.
    #[inline(always)]
    fn slip_angle_rad(&self, y: &State, vx: f64, delta_rad: f64, k: usize) -> f64 {
        let (vy, r) = (y[ix::VY], y[ix::R]);
        let u = vx - SIDE[k] * self.corners.tw[k] * r;
        let w = vy + self.corners.x[k] * r;
        let steer = if FRONT[k] { delta_rad } else { 0.0 };
        // u = v_x − s t r > 0 at any speed the model runs at; atan2 only as a guard.
        let slip = if u > 0.0 { (w / u).atan() } else { w.atan2(u) };
        steer - slip
    }

    /// [`Vehicle::tyre_forces`] with the wheels' own tyres, camber and pressure.
    #[inline(always)]
    fn fitted_tyre_forces(
        &self,
        tyres: &Tyres,
        y: &State,
        vx: f64,
        delta_rad: f64,
        fz: &[f64; 4],
    ) -> WheelForces {
        let forces = [0, 1, 2, 3]
            .map(|k| tyres.forces(k, fz[k], self.slip_angle_rad(y, vx, delta_rad, k), y[ix::PHI], vx));
        (forces.map(|f| f.0), forces.map(|f| f.1))
    }

    /// How many wheels, loaded, are outside their property file's ranges in state `y` at
    /// road-wheel angle `delta_rad` (0 without property files).
    pub fn tyres_outside(&self, y: &State, delta_rad: f64) -> usize {
        let Some(tyres) = &self.tyres else { return 0 };
        let fz = self.tyre_loads_n(y);
        (0..4)
            .filter(|&k| tyres.outside(k, fz[k], self.slip_angle_rad(y, self.vx, delta_rad, k), y[ix::PHI]))
            .count()
    }

    /// Whether some axle runs a tyre property file.
    pub fn has_tyre_files(&self) -> bool {
        self.params.has_tyre_files()
    }

    /// The wheels' lateral forces `fy` (N, wheel axes) and aligning moments `mz` (N·m) as
    /// the lateral force per axle (N, body y) and the yaw moment (N·m) of the tyres and
    /// the crosswind, summed wheel by wheel.
    #[inline(always)]
    fn in_body_axes(&self, (fy, mz): WheelForces, (sin_d, cos_d): (f64, f64)) -> ([f64; 2], f64) {
        let mut fy_axle = [0.0; 2];
        let mut yaw_moment = self.crosswind_arm * self.crosswind;
        for k in 0..4 {
            let (f_yb, f_xb) = if FRONT[k] { (fy[k] * cos_d, -fy[k] * sin_d) } else { (fy[k], 0.0) };
            fy_axle[k / 2] += f_yb;
            yaw_moment += self.corners.x[k] * f_yb - SIDE[k] * self.corners.tw[k] * f_xb + mz[k];
        }
        (fy_axle, yaw_moment)
    }

    /// [`Vehicle::tyre_forces`] with the four wheels as four lanes: slip angles and the
    /// Magic Formula vectorised, the sums over wheels in the scalar kernel's order.
    #[inline(always)]
    fn tyre_forces4<L: Lanes>(&self, y: &State, vx: f64, delta_rad: f64, fz: L) -> WheelForces {
        let alpha = self.slip_angles4::<L>(y, vx, delta_rad);
        let (fy, mz) = match &self.tyres {
            None => self.tyre.lateral_and_aligning4(fz * L::splat(1e-3), alpha * L::splat(1f64.to_degrees())),
            Some(tyres) => tyres.forces4(fz, alpha, y[ix::PHI], vx),
        };
        (fy.to_array(), mz.to_array())
    }

    /// [`Vehicle::slip_angle_rad`] of the four wheels as four lanes, with the vector
    /// kernel's atan (the same bits on every path).
    #[inline(always)]
    fn slip_angles4<L: Lanes>(&self, y: &State, vx: f64, delta_rad: f64) -> L {
        let (vy, r) = (y[ix::VY], y[ix::R]);
        let k = L::splat;
        let side_t = L::from_array(self.side_tw);
        let u = k(vx) - side_t * k(r);
        let w = k(vy) + L::from_array(self.corners.x) * k(r);
        let steer = L::from_array([delta_rad, delta_rad, 0.0, 0.0]);
        // u = v_x − s t r > 0 at any speed the model runs at; otherwise atan2's quadrant.
        let towards = lanes::atan_ratio(w, u);
        let behind = towards + lanes::with_sign_of(k(std::f64::consts::PI), w);
        let slip = u.simd_lt(k(0.0)).select(behind, towards);
        steer - slip
    }

    /// (sin, cos) of the roll angle, the road-wheel angle and the yaw angle. The vector
    /// kernel takes all three from one four-lane [`lanes::sin_cos`], built from IEEE-exact
    /// operations: libm's `sincos` is picked by glibc for the CPU (an FMA variant where
    /// there is FMA) and its last bits differ between CPUs. The scalar kernel, the libm
    /// reference, keeps libm.
    #[inline(always)]
    fn angles_sin_cos<L: Lanes>(&self, phi: f64, delta: f64, psi: f64) -> [(f64, f64); 3] {
        match self.kernel {
            Kernel::Scalar => [phi.sin_cos(), delta.sin_cos(), psi.sin_cos()],
            Kernel::Simd => {
                let (s, c) = lanes::sin_cos(L::from_array([phi, delta, psi, 0.0]));
                let (s, c) = (s.to_array(), c.to_array());
                [(s[0], c[0]), (s[1], c[1]), (s[2], c[2])]
            }
        }
    }

    /// v̇_y (m/s²) from the lateral acceleration `ay`, by the kinematics chosen.
    #[inline(always)]
    fn vy_dot(&self, vy: f64, r: f64, vx: f64, ay: f64) -> f64 {
        match self.kinematics {
            Kinematics::Body => ay - r * vx,
            Kinematics::Paper => {
                // m v̇_y + m (β̇ + r) v_x = ΣF_Y with β̇ = v̇_y v_x / (v_x² + v_y²).
                let v2 = vx * vx;
                (ay - r * vx) / (1.0 + v2 / (v2 + vy * vy))
            }
        }
    }

    /// The sprung mass: heave, roll and pitch rates and accelerations; `ax` (m/s²) is
    /// the longitudinal acceleration where speed is a state and changing, whose pitch
    /// moment m_s h_θ a_x is then added.
    #[inline(always)]
    fn body_accelerations(
        &self,
        y: &State,
        (sin_phi, cos_phi): (f64, f64),
        ay: f64,
        ax: Option<f64>,
        fb: &[f64; 4],
        dy: &mut State,
    ) {
        let heave: f64 = fb.iter().sum();
        // The suspension's roll moment first: it is known before the tyres are, so the
        // inertial term, which waits on them, comes last and only once.
        let (mut suspension_roll, mut pitch) = (0.0, 0.0);
        for k in 0..4 {
            suspension_roll += SIDE[k] * self.corners.tw[k] * fb[k];
            pitch += self.corners.x[k] * fb[k];
        }
        let roll = suspension_roll + self.ms_h * (ay * cos_phi + self.g * sin_phi);
        if let Some(ax) = ax {
            pitch += self.long.ms_h_theta * ax;
        }
        dy[ix::ZS] = y[ix::ZS_DOT];
        dy[ix::PHI] = y[ix::PHI_DOT];
        dy[ix::THETA] = y[ix::THETA_DOT];
        dy[ix::ZS_DOT] = heave * self.inv_ms;
        dy[ix::PHI_DOT] = roll * self.inv_roll_inertia;
        dy[ix::THETA_DOT] = pitch * self.inv_pitch_inertia;
    }

    /// The wheels' vertical rates and accelerations, with the roll-centre and
    /// unsprung-mass force pairs: Q_geo = s F_Y,axle h_rc / (2 t_w) and
    /// Q_u = s 2 m_u a_y (h_w − h_rc) / (2 t_w), each its cause times the per-run factor,
    /// the four wheels as four lanes `L` in the scalar form's order of operations.
    #[inline(always)]
    fn wheel_accelerations<L: Lanes>(
        &self,
        y: &State,
        ay: f64,
        fb: L,
        fz: L,
        fy_axle: &[f64; 2],
        dy: &mut State,
    ) {
        let axle_force = L::from_array([fy_axle[0], fy_axle[0], fy_axle[1], fy_axle[1]]);
        let q_geo = axle_force * L::from_array(self.q_geo_per_n);
        let q_u = L::splat(ay) * L::from_array(self.q_u_per_m_s2);
        let net = (fz - L::from_array(self.corners.fz0)) - fb;
        let acc = ((net + q_geo) + q_u) * L::from_array(self.inv_mu);
        let acc = acc.to_array();
        for k in 0..4 {
            dy[ix::ZU[k]] = y[ix::ZU_DOT[k]];
            dy[ix::ZU_DOT[k]] = acc[k];
        }
    }
}

/// Sea-level air density of the ISO standard atmosphere (kg/m³).
pub const DEFAULT_AIR_DENSITY_KG_M3: f64 = 1.225;

/// Each wheel's share (FL FR RL RR) of a force of which the front axle takes `front`.
fn axle_shares(front: f64) -> [f64; 4] {
    let rear = 1.0 - front;
    [0.5 * front, 0.5 * front, 0.5 * rear, 0.5 * rear]
}

/// Q_geo / F_Y,axle = s h_rc / (2 t_w) at corner `i` (-).
fn q_geo_per_n(c: &Corners, i: usize) -> f64 {
    SIDE[i] * c.rc[i / 2] / (2.0 * c.tw[i])
}

/// Q_u / a_y = s 2 m_u (h_w − h_rc) / (2 t_w) at corner `i` (kg); 0 with h_w = 0, where
/// the pair is off whatever the roll centres.
fn q_u_per_m_s2(c: &Corners, i: usize) -> f64 {
    if c.rw == 0.0 {
        0.0
    } else {
        SIDE[i] * 2.0 * c.mu[i] * (c.rw - c.rc[i / 2]) / (2.0 * c.tw[i])
    }
}

/// Roll index RI = (ΣF_z,right − ΣF_z,left) / ΣF_z: positive when load moves right.
#[inline]
pub fn roll_index(fz: &[f64; 4]) -> f64 {
    let right = fz[1] + fz[3];
    let left = fz[0] + fz[2];
    let total = left + right;
    if total > 0.0 {
        (right - left) / total
    } else {
        0.0
    }
}

/// Load transfer ratio of the front and rear axles, (F_z,i2 − F_z,i1)/(F_z,i1 + F_z,i2).
#[inline]
pub fn load_transfer_ratios(fz: &[f64; 4]) -> [f64; 2] {
    let ltr = |l: f64, r: f64| if l + r > 0.0 { (r - l) / (l + r) } else { 0.0 };
    [ltr(fz[0], fz[1]), ltr(fz[2], fz[3])]
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn car() -> Vehicle {
        Vehicle::new(&VehicleParams::default(), 60.0 / 3.6, Kinematics::Body)
    }

    #[test]
    fn static_loads_sum_to_weight() {
        let v = car();
        let p = VehicleParams::default();
        let total: f64 = v.static_loads_n().iter().sum();
        assert_relative_eq!(total, p.total_mass_kg() * 9.81, max_relative = 1e-12);
    }

    #[test]
    fn rest_is_an_equilibrium() {
        let v = car();
        let mut dy = [1.0; N_STATES];
        let aux = v.derivatives(&v.initial_state(), 0.0, &mut dy);
        for (i, d) in dy.iter().enumerate() {
            if i == ix::X {
                assert_relative_eq!(*d, 60.0 / 3.6);
            } else {
                assert_eq!(*d, 0.0, "state {i}");
            }
        }
        assert_eq!(aux.ay_m_per_s2, 0.0);
    }

    #[test]
    fn left_steer_pushes_left_and_yaws_left() {
        let v = car();
        let mut dy = [0.0; N_STATES];
        let aux = v.derivatives(&v.initial_state(), 0.01, &mut dy);
        assert!(aux.ay_m_per_s2 > 0.0);
        assert!(dy[ix::R] > 0.0);
        // The body is pushed towards the outside of the turn: roll acceleration > 0.
        assert!(dy[ix::PHI_DOT] > 0.0);
    }

    #[test]
    fn roll_index_is_signed_towards_the_right() {
        assert_eq!(roll_index(&[1.0, 3.0, 1.0, 3.0]), 0.5);
        assert_eq!(roll_index(&[0.0, 3.0, 0.0, 3.0]), 1.0);
        assert_eq!(load_transfer_ratios(&[2.0, 2.0, 0.0, 4.0]), [0.0, 1.0]);
    }

    #[test]
    fn fastest_mode_is_the_wheel_hop() {
        let (rate, mode) = car().fastest_mode();
        // sqrt((45 200 + 178 000) / 41) = 73.8 rad/s, 11.7 Hz.
        assert!((rate - (223_200.0_f64 / 41.0).sqrt()).abs() < 1e-9, "{rate}");
        assert!(mode.contains("11.7 Hz front wheel-hop"), "{mode}");
        let slow = Vehicle::new(&VehicleParams::default(), 0.3, Kinematics::Body);
        assert!(slow.fastest_mode().1.contains("tyre lateral/yaw"));
    }

    #[test]
    fn lifted_wheel_carries_no_load() {
        let v = car();
        let mut y = v.initial_state();
        y[ix::ZU[0]] = v.lift_displacement_m(0) + 0.01;
        let fz = v.tyre_loads_n(&y);
        assert_eq!(fz[0], 0.0);
        assert!(fz[1] > 0.0);
    }

    /// The scalar forms the corner lanes must reproduce bit for bit (F_b before the bars,
    /// and the wheels' accelerations).
    fn scalar_corners(v: &Vehicle, y: &State, ay: f64, fy_axle: [f64; 2]) -> ([f64; 4], [f64; 4]) {
        let (c, (phi, theta)) = (&v.corners, (y[ix::PHI], y[ix::THETA]));
        let mut fb = [0.0; 4];
        let mut acc = [0.0; 4];
        let fz = v.tyre_loads_n(y);
        for k in 0..4 {
            let zb = y[ix::ZS] + SIDE[k] * c.tw[k] * phi + c.x[k] * theta;
            let zb_d = y[ix::ZS_DOT] + SIDE[k] * c.tw[k] * y[ix::PHI_DOT] + c.x[k] * y[ix::THETA_DOT];
            fb[k] = -c.k[k] * (zb - y[ix::ZU[k]]) - v.c[k] * (zb_d - y[ix::ZU_DOT[k]]);
        }
        for k in 0..4 {
            let axle = k / 2;
            let q_geo = fy_axle[axle] * (SIDE[k] * c.rc[axle] / (2.0 * c.tw[k]));
            let q_u = if c.rw == 0.0 {
                0.0
            } else {
                ay * (SIDE[k] * 2.0 * c.mu[k] * (c.rw - c.rc[axle]) / (2.0 * c.tw[k]))
            };
            acc[k] = ((fz[k] - c.fz0[k]) - fb[k] + q_geo + q_u) * v.inv_mu[k];
        }
        (fb, acc)
    }

    proptest::proptest! {
        #[test]
        fn the_corner_lanes_give_the_scalar_forms_bits(
            states in proptest::collection::vec(-0.3f64..0.3, N_STATES),
            ay in -15.0f64..15.0,
            fy in (-9e3f64..9e3, -9e3f64..9e3),
        ) {
            let mut params = VehicleParams { anti_roll_front_nm_per_rad: 0.0, ..Default::default() };
            params.anti_roll_rear_nm_per_rad = 0.0; // the bars stay scalar: not compared here
            params.wheel_centre_height_m = 0.3;
            (params.roll_centre_front_m, params.roll_centre_rear_m) = (0.08, 0.12);
            let v = Vehicle::new(&params, 20.0, Kinematics::Body);
            let y: State = states.try_into().unwrap();
            let (fb_want, acc_want) = scalar_corners(&v, &y, ay, [fy.0, fy.1]);
            let (fb, fz) = v.suspension_forces::<F4>(&y);
            let mut dy = [0.0; N_STATES];
            v.wheel_accelerations::<F4>(&y, ay, fb, fz, &[fy.0, fy.1], &mut dy);
            let bits = |a: [f64; 4]| a.map(f64::to_bits);
            proptest::prop_assert_eq!(bits(fz.to_array()), bits(v.tyre_loads_n(&y)));
            proptest::prop_assert_eq!(bits(fb.to_array()), bits(fb_want));
            proptest::prop_assert_eq!(bits(ix::ZU_DOT.map(|i| dy[i])), bits(acc_want));
        }
    }
}
