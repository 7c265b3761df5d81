//! The tyres as the vehicle wears them: which model each axle runs (the 1987 Magic
//! Formula, or a property file's MF 5.2, 6.1 or 6.2), at which inflation pressure, and each
//! wheel's inclination angle from body roll and static camber.
//!
//! Conventions. The vehicle's axes are ISO 8855 (x forward, y left, z up), and so are a
//! property file's (ISO-W), except for the slip angle: the vehicle's α is the steer
//! minus the direction of travel, positive where the force it causes points left, while
//! ISO-W's is the direction of travel relative to the wheel, so α_ISO = −α. The force and
//! the aligning moment are then taken as the file gives them.
//!
//! The inclination angle γ (ISO-W, positive with the top of the wheel leaning to the
//! right, −y) of wheel j on axle i is
//!
//! γ_j = g_i·φ − s_j·c_i,
//!
//! with φ the body roll (positive raising the left side, so the body's top leans right),
//! g_i the axle's camber gain (deg/deg: 1 leans the wheel with the body, 0 keeps it
//! upright), c_i its static camber (negative with the top of the wheel inward) and s_j
//! the side (+1 left, −1 right). The 1987 formula takes its camber with the opposite
//! sign (it is written for the vehicle's α, and its camber thrust a11·F_z·γ points to
//! +y for positive γ, so positive means leaning left): γ_1987 = −γ.

use super::lanes::{Lanes, F4};
use super::params::VehicleParams;
use super::tir::{self, lanes::Coefs, lanes::Moments, Lateral};
use super::tyre::MagicFormula;

/// The tyres of a vehicle that uses a property file, camber or an inflation pressure.
#[derive(Debug, Clone, PartialEq)]
pub struct Tyres {
    /// The 1987 formula, for the axles without a property file.
    paper: MagicFormula,
    /// Per axle (front, rear): the file's model with the vehicle's scaling, if any.
    files: [Option<Lateral>; 2],
    /// Per axle: inflation pressure (Pa).
    p_pa: [f64; 2],
    /// Per axle: camber gain (rad of inclination per rad of roll).
    gain: [f64; 2],
    /// Per wheel FL FR RL RR: static inclination −s_j·c_i (rad, ISO-W).
    gamma0_rad: [f64; 4],
    /// The four wheels' file coefficients, one lane each (an axle without a file holds
    /// the other's, unused), if some axle has a file.
    lanes: Option<Coefs>,
}

/// The side s_j of wheel `k` (FL FR RL RR): +1 left, −1 right.
#[inline]
fn side(k: usize) -> f64 {
    if k.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    }
}

/// A per-axle pair as the four wheels' lanes.
#[inline(always)]
fn per_wheel<L: Lanes>(v: [f64; 2]) -> L {
    L::from_array([v[0], v[0], v[1], v[1]])
}

/// The axle of wheel `k` (FL FR RL RR): 0 front, 1 rear.
#[inline]
fn axle(k: usize) -> usize {
    k / 2
}

impl Tyres {
    /// The tyres of `p`; `None` where every wheel runs the 1987 formula upright (the
    /// paper's model, whose kernels then run unchanged).
    pub fn of(p: &VehicleParams) -> Option<Tyres> {
        let gain = [p.camber_gain_front_deg_per_deg, p.camber_gain_rear_deg_per_deg];
        let camber = [p.static_camber_front_deg, p.static_camber_rear_deg];
        let files =
            [&p.tyre_front, &p.tyre_rear].map(|f| f.as_ref().map(|f| f.model.scaled(&p.tyre_scaling)));
        if files.iter().all(Option::is_none) && gain == [0.0; 2] && camber == [0.0; 2] {
            return None;
        }
        let kpa = [p.tyre_pressure_front_kpa, p.tyre_pressure_rear_kpa];
        let p_pa = [0, 1].map(|i| match (&files[i], kpa[i]) {
            (Some(t), 0.0) => t.inflpres_pa,
            (_, k) => k * 1e3,
        });
        let lanes = match &files {
            [Some(f), Some(r)] => Some(Coefs::axles(f.lanes(), r.lanes())),
            [Some(t), None] | [None, Some(t)] => Some(t.lanes().clone()),
            [None, None] => None,
        };
        Some(Tyres {
            paper: p.tyre,
            files,
            p_pa,
            gain,
            gamma0_rad: [0, 1, 2, 3].map(|k| -side(k) * camber[axle(k)].to_radians()),
            lanes,
        })
    }

    /// The inclination angle γ (rad, ISO-W) of wheel `k` at body roll `phi_rad`.
    #[inline]
    pub fn inclination_rad(&self, k: usize, phi_rad: f64) -> f64 {
        self.gain[axle(k)] * phi_rad + self.gamma0_rad[k]
    }

    /// Lateral force F_y (N, wheel axes, positive left) and aligning moment M_z (N·m) of
    /// wheel `k` at load `fz_n` (N), slip angle `alpha_rad` (the vehicle's sign), body roll
    /// `phi_rad` and forward speed `vx_m_s`. A lifted wheel carries nothing.
    #[inline]
    pub fn forces(&self, k: usize, fz_n: f64, alpha_rad: f64, phi_rad: f64, vx_m_s: f64) -> (f64, f64) {
        if fz_n.is_nan() || fz_n <= 0.0 {
            return (0.0, 0.0);
        }
        let gamma = self.inclination_rad(k, phi_rad);
        match &self.files[axle(k)] {
            Some(t) => {
                let o = t.eval_with_moments(fz_n, -alpha_rad, gamma, self.p_pa[axle(k)], vx_m_s);
                (o.lateral.fy_n, o.mz_nm)
            }
            None => self.paper.lateral_and_aligning(fz_n * 1e-3, alpha_rad.to_degrees(), -gamma.to_degrees()),
        }
    }

    /// [`Tyres::forces`] of the four wheels as four lanes: the files' formula on the
    /// vector lanes of [`crate::model::tir::lanes`], the 1987 formula's on
    /// [`MagicFormula::lateral_and_aligning4_cambered`], each wheel taking its axle's.
    #[inline(always)]
    pub fn forces4<L: Lanes>(&self, fz_n: L, alpha_rad: L, phi_rad: f64, vx_m_s: f64) -> (L, L) {
        // No closures here: they would not inline into the AVX2 kernel.
        let gamma = per_wheel::<L>(self.gain) * L::splat(phi_rad) + L::from_array(self.gamma0_rad);
        let zero = L::splat(0.0);
        let file = match &self.lanes {
            Some(co) => {
                let moments = Moments { mz: true, mx: false };
                let p = per_wheel::<L>(self.p_pa);
                let o = tir::lanes::eval(co, fz_n, -alpha_rad, gamma, p, L::splat(vx_m_s), moments);
                let loaded = fz_n.simd_gt(zero);
                Some((loaded.select(o.fy_n, zero), loaded.select(o.mz_nm, zero)))
            }
            None => None,
        };
        let (front, rear) = (self.files[0].is_some(), self.files[1].is_some());
        if front && rear {
            return file.expect("both axles have files");
        }
        let deg = L::splat(1f64.to_degrees());
        let paper =
            self.paper.lateral_and_aligning4_cambered(fz_n * L::splat(1e-3), alpha_rad * deg, -(gamma * deg));
        match file {
            None => paper,
            Some(f) => {
                let on_file = per_wheel::<L>([front as u8 as f64, rear as u8 as f64]).simd_ne(zero);
                (on_file.select(f.0, paper.0), on_file.select(f.1, paper.1))
            }
        }
    }

    /// The forces of the wheels on property files under demanded longitudinal forces
    /// `demand_n` (N, one per wheel, positive forward), in combined slip
    /// ([`tir::lanes::demanded`]) at load `fz_n`, slip angle `alpha_rad` (the vehicle's
    /// sign) and body roll `phi_rad`, with a mask of the wheels on a file (all ones where
    /// both axles have one). `None` where no axle has a file. A lifted wheel's lanes are
    /// the formula's at zero load: the caller gives those wheels nothing. On the portable
    /// lanes whatever the kernel's path: the lanes give the same bits on every path, and
    /// the solve, compiled once, keeps the kernel's code small.
    pub fn demanded4(
        &self,
        fz_n: F4,
        alpha_rad: F4,
        phi_rad: f64,
        demand_n: F4,
    ) -> Option<(F4, tir::lanes::Demanded<F4>)> {
        let co = self.lanes.as_ref()?;
        let gamma = per_wheel::<F4>(self.gain) * F4::splat(phi_rad) + F4::from_array(self.gamma0_rad);
        let p = per_wheel::<F4>(self.p_pa);
        let d = tir::lanes::demanded(co, fz_n, demand_n, -alpha_rad, gamma, p);
        let on = [self.files[0].is_some(), self.files[1].is_some()].map(|f| f as u8 as f64);
        Some((per_wheel::<F4>(on).simd_ne(F4::splat(0.0)), d))
    }

    /// (it varies slowly, through cos(atan(RBX2·κ)) only).
    /// Whether wheel `k`, loaded with `fz_n` > 0, is outside its property file's ranges
    /// (false for the 1987 formula, which has none, and for a lifted wheel).
    pub fn outside(&self, k: usize, fz_n: f64, alpha_rad: f64, phi_rad: f64) -> bool {
        match &self.files[axle(k)] {
            Some(t) if fz_n > 0.0 => {
                t.outside(fz_n, -alpha_rad, self.inclination_rad(k, phi_rad), self.p_pa[axle(k)])
            }
            _ => false,
        }
    }

    /// Cornering stiffness |∂F_y/∂α| at α = 0 (N/rad) of a wheel on `axle` at load `fz_n`
    /// (N), upright.
    pub fn cornering_stiffness_n_per_rad(&self, axle: usize, fz_n: f64) -> f64 {
        if fz_n <= 0.0 {
            return 0.0;
        }
        match &self.files[axle] {
            Some(t) => t.eval(fz_n, 0.0, 0.0, self.p_pa[axle]).kya_n_per_rad.abs(),
            None => self.paper.cornering_stiffness_n_per_deg(fz_n * 1e-3).to_degrees(),
        }
    }

    /// The largest |F_y| (N) a wheel on `axle` gives at load `fz_n` (N), upright: the
    /// peak of the 1987 curve, or the largest of a property file's over its slip range
    /// (scanned in steps of 0.1°, then refined by golden sections).
    pub fn peak_lateral_force_n(&self, axle: usize, fz_n: f64) -> f64 {
        if fz_n <= 0.0 {
            return 0.0;
        }
        match &self.files[axle] {
            Some(t) => {
                let f = |a: f64| t.eval(fz_n, a, 0.0, self.p_pa[axle]).fy_n.abs();
                peak_of(f, t.limits.alpha_rad.min.max(-0.6), t.limits.alpha_rad.max.min(0.6))
            }
            None => self.paper.peak_lateral_force_n(fz_n * 1e-3),
        }
    }
}

/// The largest value of `f` on [lo, hi]: the best of a scan in 0.1° steps, refined by
/// golden sections on the neighbouring steps to 1e-10 rad.
fn peak_of(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let step = 0.1f64.to_radians();
    let n = ((hi - lo) / step).ceil().max(1.0) as usize;
    let at = |i: usize| (lo + i as f64 * step).min(hi);
    let best = (0..=n).max_by(|&i, &j| f(at(i)).total_cmp(&f(at(j)))).unwrap_or(0);
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(n)));
    let r = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-10 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) >= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b)).max(f(at(best)))
}
