//! The 1987 Magic Formula tyre (Bakker, Nyborg & Pacejka, SAE 870421), as used by the
//! paper (its eqs. 21–45) and restated in docs/model.md.
//!
//! Inputs follow the formula's own units: vertical load in **kN**, slip angle in
//! **degrees**, longitudinal slip in **percent**, camber in degrees. Outputs are in N and
//! N·m. Every function returns 0 (or the vertical shift S_v) where the load is not
//! positive, so a lifted wheel carries no force.

use crate::model::lanes::{self, Lanes};
use serde::{Deserialize, Serialize};

/// Shape factor C of the lateral force F_y (dimensionless).
pub const C_LATERAL: f64 = 1.30;
/// Shape factor C of the longitudinal force F_x (dimensionless).
pub const C_LONGITUDINAL: f64 = 1.65;
/// Shape factor C of the aligning moment M_z (dimensionless).
pub const C_ALIGNING: f64 = 2.40;

/// Coefficients of the 1987 Magic Formula and the peak-friction scale.
///
/// `a` shapes F_y(α), `b` shapes F_x(λ), `c` shapes M_z(α); index 0 is the paper's a1.
/// The default set is the passenger-car tyre of Bakker, Nyborg & Pacejka (1987), whose
/// shape factors (1.30, 1.65, 2.40) are the ones the paper quotes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MagicFormula {
    /// Lateral-force coefficients a1…a11 (F_z in kN, α in deg, γ in deg → N).
    pub a: [f64; 11],
    /// Longitudinal-force coefficients b1…b8 (F_z in kN, λ in % → N).
    pub b: [f64; 8],
    /// Aligning-moment coefficients c1…c11 (F_z in kN, α in deg, γ in deg → N·m).
    pub c: [f64; 11],
    /// Peak-friction scale λ_μ (dimensionless, default 1): multiplies D of F_y and F_x
    /// while BCD is kept, so the peak force changes and the cornering stiffness does not.
    pub friction_scale: f64,
}

impl Default for MagicFormula {
    fn default() -> Self {
        Self {
            a: [-22.1, 1011.0, 1078.0, 1.82, 0.208, 0.0, -0.354, 0.707, 0.028, 0.0, 14.8],
            b: [-21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486],
            c: [-2.72, -2.28, -1.86, -2.73, 0.110, -0.070, 0.643, -4.04, 0.015, -0.066, 0.945],
            friction_scale: 1.0,
        }
    }
}

/// The four coefficients of one Magic Formula curve at a given load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Curve {
    /// Stiffness factor B (1/input unit).
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak factor D (N or N·m).
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
    /// Horizontal shift S_h (input unit).
    pub sh: f64,
    /// Vertical shift S_v (N or N·m).
    pub sv: f64,
}

impl Curve {
    /// Builds a curve from C, D, BCD and E; B = BCD/(C·D) where that is defined.
    ///
    /// Where D or BCD is zero or not finite (F_z → 0⁺, or an exponential underflowing at
    /// an absurd trial load), B has no value: the curve is then the B → 0 limit, y = S_v.
    #[inline]
    fn new(c: f64, d: f64, bcd: f64, e: f64, sh: f64, sv: f64) -> Self {
        let b = if d != 0.0 && bcd != 0.0 && d.is_finite() && bcd.is_finite() { bcd / (c * d) } else { 0.0 };
        Self { b, c, d, e, sh, sv }
    }

    /// y(x) = D sin(C arctan(B κ)) + S_v, κ = (1 − E)(x + S_h) + (E/B) arctan(B (x + S_h)).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        if self.b == 0.0 || !self.b.is_finite() {
            return self.sv;
        }
        let xs = x + self.sh;
        let bx = self.b * xs;
        // B·κ = (1 − E)·B·x + E·arctan(B·x): written this way, E/B never divides.
        let b_kappa = (1.0 - self.e) * bx + self.e * bx.atan();
        self.d * (self.c * b_kappa.atan()).sin() + self.sv
    }

    /// The slope dy/dx at x = −S_h, i.e. B·C·D (the cornering or slip stiffness).
    #[inline]
    pub fn stiffness(&self) -> f64 {
        self.b * self.c * self.d
    }
}

// curve4's outer sine is `sin_folded`, good for |x| ≤ 3π/2: |C arctan| < C π/2 needs C ≤ 3.
const _: () = assert!(C_LATERAL <= 3.0 && C_ALIGNING <= 3.0);

/// [`Curve::new`] then [`Curve::eval`] on four lanes: y = D sin(C arctan(B κ)) + S_v
/// with κ taken at x + S_h, or S_v where B has no value. `c` is C_LATERAL or C_ALIGNING;
/// at zero camber S_h = S_v = +0.
#[inline(always)]
fn curve4<L: Lanes>(c: L, d: L, (bcd, bcd_den): (L, L), e: L, x: L, (sh, sv): (L, L)) -> L {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let cd = (c * d) * bcd_den;
    let defined = d.simd_ne(zero) & bcd.simd_ne(zero) & d.is_finite() & bcd.is_finite() & cd.simd_ne(zero);
    // B·x = BCD·x / (C·D) and B·κ = ((1 − E)·BCD·x + E·arctan(B·x)·C·D) / (C·D), kept as
    // quotients for atan_ratio. Curve::eval adds S_h first: at zero camber x + 0 turns −0
    // into +0, as here.
    let bx_num = defined.select(bcd * (x + sh), zero);
    let den = defined.select(cd, one);
    let b_kappa_num = (one - e) * bx_num + (e * lanes::atan_ratio(bx_num, den)) * den;
    let y = d * lanes::sin_folded(c * lanes::atan_ratio(b_kappa_num, den)) + sv;
    defined.select(y, sv)
}

/// S_v = k(F_z)·γ, exactly 0 at zero camber even where k overflows at absurd loads.
#[inline]
fn camber_shift(k: f64, camber_deg: f64) -> f64 {
    if camber_deg == 0.0 {
        0.0
    } else {
        k * camber_deg
    }
}

impl MagicFormula {
    /// The F_y(α) curve at load `fz_kn` (kN) and camber `camber_deg` (deg).
    #[inline]
    pub fn lateral_curve(&self, fz_kn: f64, camber_deg: f64) -> Curve {
        let a = &self.a;
        let fz2 = fz_kn * fz_kn;
        let d = (a[0] * fz2 + a[1] * fz_kn) * self.friction_scale;
        let bcd = a[2] * (a[3] * (a[4] * fz_kn).atan()).sin();
        let e = a[5] * fz2 + a[6] * fz_kn + a[7];
        let sh = a[8] * camber_deg;
        let sv = camber_shift(a[9] * fz2 + a[10] * fz_kn, camber_deg);
        Curve::new(C_LATERAL, d, bcd, e, sh, sv)
    }

    /// The F_x(λ) curve at load `fz_kn` (kN).
    #[inline]
    pub fn longitudinal_curve(&self, fz_kn: f64) -> Curve {
        let b = &self.b;
        let fz2 = fz_kn * fz_kn;
        let d = (b[0] * fz2 + b[1] * fz_kn) * self.friction_scale;
        let bcd = (b[2] * fz2 + b[3] * fz_kn) * (-b[4] * fz_kn).exp();
        let e = b[5] * fz2 + b[6] * fz_kn + b[7];
        Curve::new(C_LONGITUDINAL, d, bcd, e, 0.0, 0.0)
    }

    /// The M_z(α) curve at load `fz_kn` (kN) and camber `camber_deg` (deg). Not scaled by
    /// `friction_scale`.
    #[inline]
    pub fn aligning_curve(&self, fz_kn: f64, camber_deg: f64) -> Curve {
        let c = &self.c;
        let fz2 = fz_kn * fz_kn;
        let d = c[0] * fz2 + c[1] * fz_kn;
        let bcd = (c[2] * fz2 + c[3] * fz_kn) * (-c[4] * fz_kn).exp();
        let e = c[5] * fz2 + c[6] * fz_kn + c[7];
        let sh = c[8] * camber_deg;
        let sv = camber_shift(c[9] * fz2 + c[10] * fz_kn, camber_deg);
        Curve::new(C_ALIGNING, d, bcd, e, sh, sv)
    }

    /// Lateral force F_y (N) at load `fz_kn` (kN), slip angle `alpha_deg` (deg), camber
    /// `camber_deg` (deg). Positive slip gives positive (leftward) force; 0 when F_z ≤ 0.
    #[inline]
    pub fn lateral_force_n(&self, fz_kn: f64, alpha_deg: f64, camber_deg: f64) -> f64 {
        if fz_kn.is_nan() || fz_kn <= 0.0 {
            return 0.0;
        }
        self.lateral_curve(fz_kn, camber_deg).eval(alpha_deg)
    }

    /// Longitudinal force F_x (N) at load `fz_kn` (kN) and slip `slip_pct` (%); 0 when F_z ≤ 0.
    #[inline]
    pub fn longitudinal_force_n(&self, fz_kn: f64, slip_pct: f64) -> f64 {
        if fz_kn.is_nan() || fz_kn <= 0.0 {
            return 0.0;
        }
        self.longitudinal_curve(fz_kn).eval(slip_pct)
    }

    /// Aligning moment M_z (N·m) at load `fz_kn` (kN), slip angle `alpha_deg` (deg) and
    /// camber `camber_deg` (deg). Negative for positive slip (it opposes the slip); 0 when
    /// F_z ≤ 0.
    #[inline]
    pub fn aligning_moment_nm(&self, fz_kn: f64, alpha_deg: f64, camber_deg: f64) -> f64 {
        if fz_kn.is_nan() || fz_kn <= 0.0 {
            return 0.0;
        }
        self.aligning_curve(fz_kn, camber_deg).eval(alpha_deg)
    }

    /// Lateral force and aligning moment together (N, N·m), as the vehicle needs them.
    #[inline]
    pub fn lateral_and_aligning(&self, fz_kn: f64, alpha_deg: f64, camber_deg: f64) -> (f64, f64) {
        if fz_kn.is_nan() || fz_kn <= 0.0 {
            return (0.0, 0.0);
        }
        (
            self.lateral_curve(fz_kn, camber_deg).eval(alpha_deg),
            self.aligning_curve(fz_kn, camber_deg).eval(alpha_deg),
        )
    }

    /// [`MagicFormula::lateral_and_aligning`] for four wheels at once, at zero camber: the
    /// same expressions in the same order, lane by lane, with the vector `atan`, `sin`
    /// and `exp` of [`crate::model::lanes`] (within 2 ulp of libm). Lanes whose load is
    /// not positive (or NaN) carry no force.
    #[inline(always)]
    pub fn lateral_and_aligning4<L: Lanes>(&self, fz_kn: L, alpha_deg: L) -> (L, L) {
        self.forces4(fz_kn, alpha_deg, None)
    }

    /// [`MagicFormula::lateral_and_aligning4`] with each lane's camber `camber_deg` (deg):
    /// the shifts S_h and S_v of [`MagicFormula::lateral_curve`] and
    /// [`MagicFormula::aligning_curve`].
    #[inline(always)]
    pub fn lateral_and_aligning4_cambered<L: Lanes>(&self, fz_kn: L, alpha_deg: L, camber_deg: L) -> (L, L) {
        self.forces4(fz_kn, alpha_deg, Some(camber_deg))
    }

    #[inline(always)]
    fn forces4<L: Lanes>(&self, fz_kn: L, alpha_deg: L, camber_deg: Option<L>) -> (L, L) {
        let loaded = fz_kn.simd_gt(L::splat(0.0));
        let fz = loaded.select(fz_kn, L::splat(1.0)); // keeps unloaded lanes finite
        let fz2 = fz * fz;
        let k = |c: f64| L::splat(c);
        let shifts = |h: f64, v2: f64, v1: f64| match camber_deg {
            None => (k(0.0), k(0.0)),
            Some(g) => (k(h) * g, (k(v2) * fz2 + k(v1) * fz) * g),
        };
        let a = &self.a;
        let d = (k(a[0]) * fz2 + k(a[1]) * fz) * k(self.friction_scale);
        let angle = k(a[3]) * lanes::atan(k(a[4]) * fz);
        // |a4 · arctan| < |a4| π/2: within sin_folded's ±3π/2 where |a4| ≤ 3 (1.82 in the
        // paper's tyre); the general sine otherwise.
        let bcd = k(a[2]) * if a[3].abs() <= 3.0 { lanes::sin_folded(angle) } else { lanes::sin(angle) };
        let e = k(a[5]) * fz2 + k(a[6]) * fz + k(a[7]);
        let fy = curve4(k(C_LATERAL), d, (bcd, k(1.0)), e, alpha_deg, shifts(a[8], a[9], a[10]));
        let c = &self.c;
        let d = k(c[0]) * fz2 + k(c[1]) * fz;
        let (decay, decay_den) = lanes::exp_ratio(-k(c[4]) * fz);
        let bcd = ((k(c[2]) * fz2 + k(c[3]) * fz) * decay, decay_den);
        let e = k(c[5]) * fz2 + k(c[6]) * fz + k(c[7]);
        let mz = curve4(k(C_ALIGNING), d, bcd, e, alpha_deg, shifts(c[8], c[9], c[10]));
        (loaded.select(fy, L::splat(0.0)), loaded.select(mz, L::splat(0.0)))
    }

    /// Cornering stiffness dF_y/dα at α = 0, zero camber (N/deg) at load `fz_kn` (kN).
    pub fn cornering_stiffness_n_per_deg(&self, fz_kn: f64) -> f64 {
        if fz_kn <= 0.0 {
            return 0.0;
        }
        self.lateral_curve(fz_kn, 0.0).stiffness()
    }

    /// Aligning stiffness dM_z/dα at α = 0, zero camber (N·m/deg, negative) at `fz_kn` (kN).
    pub fn aligning_stiffness_nm_per_deg(&self, fz_kn: f64) -> f64 {
        if fz_kn <= 0.0 {
            return 0.0;
        }
        self.aligning_curve(fz_kn, 0.0).stiffness()
    }

    /// Peak lateral force D_y (N) at load `fz_kn` (kN): the friction limit of one tyre.
    pub fn peak_lateral_force_n(&self, fz_kn: f64) -> f64 {
        if fz_kn <= 0.0 {
            return 0.0;
        }
        self.lateral_curve(fz_kn, 0.0).d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn check_values_at_4_kn() {
        let mf = MagicFormula::default();
        let curve = mf.lateral_curve(4.0, 0.0);
        assert_relative_eq!(curve.d, 3690.4, max_relative = 1e-12);
        let bcd = 1078.0 * (1.82 * (0.208_f64 * 4.0).atan()).sin();
        assert_relative_eq!(curve.stiffness(), bcd, max_relative = 1e-12);
        assert_relative_eq!(curve.stiffness(), 1027.33, max_relative = 1e-5);
    }

    #[test]
    fn cornering_stiffness_matches_finite_difference() {
        let mf = MagicFormula::default();
        for fz in [1.0, 3.0, 4.95, 8.0] {
            let h = 1e-6;
            let slope = (mf.lateral_force_n(fz, h, 0.0) - mf.lateral_force_n(fz, -h, 0.0)) / (2.0 * h);
            assert_relative_eq!(slope, mf.cornering_stiffness_n_per_deg(fz), max_relative = 1e-7);
            let mz_slope =
                (mf.aligning_moment_nm(fz, h, 0.0) - mf.aligning_moment_nm(fz, -h, 0.0)) / (2.0 * h);
            assert_relative_eq!(mz_slope, mf.aligning_stiffness_nm_per_deg(fz), max_relative = 1e-6);
        }
    }

    #[test]
    fn aligning_moment_opposes_slip() {
        let mf = MagicFormula::default();
        assert!(mf.aligning_moment_nm(4.0, 2.0, 0.0) < 0.0);
        assert!(mf.lateral_force_n(4.0, 2.0, 0.0) > 0.0);
    }

    #[test]
    fn zero_load_gives_zero_force() {
        let mf = MagicFormula::default();
        for fz in [0.0, -1.0, -1e9, f64::NAN] {
            assert_eq!(mf.lateral_force_n(fz, 5.0, 1.0), 0.0);
            assert_eq!(mf.longitudinal_force_n(fz, 5.0), 0.0);
            assert_eq!(mf.aligning_moment_nm(fz, 5.0, 1.0), 0.0);
        }
    }

    /// The four-lane tyre (quotients, folded sine) gives the one-wheel libm forms to
    /// 1e-12, carries nothing on an unloaded lane, and stays finite at absurd loads.
    #[test]
    fn four_lanes_give_the_one_wheel_forces_and_stay_finite() {
        use crate::model::lanes::F4;
        let mf = MagicFormula::default();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        for fz in [0.05, 0.5, 2.0, 4.0, 7.5, 12.0, 30.0] {
            for i in -80..=80 {
                let alpha = 0.37 * i as f64;
                let (loads, slips) = ([fz, 0.5 * fz, 1.5 * fz, 0.0], [alpha, -alpha, 0.3 * alpha, alpha]);
                let (fy, mz) = mf.lateral_and_aligning4(F4::from_array(loads), F4::from_array(slips));
                let (fy, mz) = (fy.to_array(), mz.to_array());
                for k in 0..3 {
                    let one_wheel = mf.lateral_and_aligning(loads[k], slips[k], 0.0);
                    let lanes = (fy[k], mz[k]);
                    let agree = close(lanes.0, one_wheel.0) && close(lanes.1, one_wheel.1);
                    assert!(agree, "at {} kN, {} deg: {lanes:?} vs {one_wheel:?}", loads[k], slips[k]);
                }
                assert_eq!((fy[3], mz[3]), (0.0, 0.0));
            }
        }
        for fz in [1e-303, 1e-320, 1e6, 1e300] {
            let (fy, mz) = mf.lateral_and_aligning4(F4::splat(fz), F4::from_array([-10.0, 0.0, 0.5, 10.0]));
            assert!(fy.to_array().iter().chain(&mz.to_array()).all(|v| v.is_finite()), "at {fz} kN");
        }
    }

    #[test]
    fn guard_keeps_outputs_finite_at_extreme_loads() {
        let mf = MagicFormula::default();
        // 1e-300 N = 1e-303 kN: D and BCD underflow towards 0.
        let tiny_kn = 1e-300 / 1000.0;
        // 1e6 kN: e^(−b5·F_z) underflows to exactly 0, so BCD = 0 and B is undefined.
        for fz in [tiny_kn, 1e-320, 1e6, 1e300] {
            for alpha in [-10.0, 0.0, 0.5, 10.0] {
                assert!(mf.lateral_force_n(fz, alpha, 0.0).is_finite(), "Fy at {fz}");
                assert!(mf.longitudinal_force_n(fz, alpha).is_finite(), "Fx at {fz}");
                assert!(mf.aligning_moment_nm(fz, alpha, 0.0).is_finite(), "Mz at {fz}");
            }
        }
        assert_eq!(mf.longitudinal_force_n(1e6, 5.0), 0.0);
    }

    #[test]
    fn friction_scale_changes_peak_not_stiffness() {
        let base = MagicFormula::default();
        let low = MagicFormula { friction_scale: 0.5, ..base };
        assert_relative_eq!(
            low.cornering_stiffness_n_per_deg(4.0),
            base.cornering_stiffness_n_per_deg(4.0),
            max_relative = 1e-12
        );
        assert_relative_eq!(low.peak_lateral_force_n(4.0), 0.5 * base.peak_lateral_force_n(4.0));
        assert_eq!(low.aligning_moment_nm(4.0, 3.0, 0.0), base.aligning_moment_nm(4.0, 3.0, 0.0));
    }

    proptest! {
        #[test]
        fn lateral_force_and_moment_are_odd_in_slip(fz in 0.1f64..10.0, alpha in -30.0f64..30.0) {
            let mf = MagicFormula::default();
            let (fy, mz) = mf.lateral_and_aligning(fz, alpha, 0.0);
            let (fy_m, mz_m) = mf.lateral_and_aligning(fz, -alpha, 0.0);
            prop_assert!((fy + fy_m).abs() <= 1e-9 * fy.abs().max(1.0));
            prop_assert!((mz + mz_m).abs() <= 1e-9 * mz.abs().max(1.0));
        }

        #[test]
        fn lateral_force_never_exceeds_peak(fz in 0.1f64..10.0, alpha in -90.0f64..90.0) {
            let mf = MagicFormula::default();
            let peak = mf.peak_lateral_force_n(fz);
            prop_assert!(mf.lateral_force_n(fz, alpha, 0.0).abs() <= peak * (1.0 + 1e-12));
        }
    }
}
