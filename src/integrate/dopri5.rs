//! Adaptive Dormand–Prince 5(4) (Hairer, Nørsett & Wanner's DOPRI5): FSAL, PI step-size
//! control, and the fourth-order continuous extension as dense output.

use super::{CacheAligned, OdeSystem, Stepper, Trial};
use crate::model::lanes::{exp1, ln, pow, Path};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// PI controller constants (Hairer's defaults with β = 0.04).
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
const SAFE: f64 = 0.9;
const FAC_MAX_SHRINK: f64 = 5.0; // 1/fac1, fac1 = 0.2
/// ln SAFE, ln(1/fac2) (fac2 = 10) and ln FAC_MAX_SHRINK, for the accepted step's
/// controller, taken in logarithms.
const LN_SAFE: f64 = -0.105_360_515_657_826_28;
const LN_FAC_MAX_GROW: f64 = -2.302_585_092_994_045_5;
const LN_FAC_MAX_SHRINK: f64 = 1.609_437_912_434_100_3;

/// Dormand–Prince 5(4) with error weights `rtol·(scale_i + |y_i|)`.
pub(crate) struct Dopri5<const N: usize> {
    rtol: f64,
    h_max: f64,
    scale: [f64; N],
    active: f64,
    /// β·ln(facold) of Hairer's PI controller (facold: the last accepted error, at least
    /// 1e-4).
    beta_ln_facold: f64,
    /// β·ln(1e-4), where it starts.
    beta_ln_floor: f64,
    last_rejected: bool,
    /// The instructions of the trial steps' arithmetic.
    path: Path,
}

impl<const N: usize> Dopri5<N> {
    /// # Panics
    /// If this CPU cannot run `path`.
    pub fn new(rtol: f64, h_max: f64, scale: [f64; N], path: Path) -> Self {
        assert!(path.supported(), "this CPU cannot run the {} path", path.name());
        let active = scale.iter().filter(|s| **s > 0.0).count().max(1) as f64;
        let beta_ln_floor = BETA * ln(1e-4);
        Self {
            rtol,
            h_max,
            scale,
            active,
            beta_ln_facold: beta_ln_floor,
            beta_ln_floor,
            last_rejected: false,
            path,
        }
    }

    /// Weighted RMS of `v` against `y` (components with scale 0 left out).
    #[inline(always)]
    fn norm(&self, v: &[f64; N], y0: &[f64; N], y1: &[f64; N]) -> f64 {
        let mut sum = 0.0;
        for i in 0..N {
            if self.scale[i] > 0.0 {
                let sk = self.rtol * (self.scale[i] + y0[i].abs().max(y1[i].abs()));
                let q = v[i] / sk;
                sum += q * q;
            }
        }
        (sum / self.active).sqrt()
    }
}

impl<const N: usize> Dopri5<N> {
    /// [`Dopri5::attempt_on`] compiled with AVX2 enabled: the stage sums and the dense
    /// output on 256-bit vectors (the same operations in the same order, no FMA).
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn attempt_avx2<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Trial<N, S::Aux>,
    ) -> u64 {
        self.attempt_on(sys, t, y, k1, h, out)
    }

    /// A trial step (see [`Stepper::attempt`]), inlined into each path's function.
    #[inline(always)]
    fn attempt_on<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Trial<N, S::Aux>,
    ) -> u64 {
        let mut stage = CacheAligned([0.0; N]);
        let tmp = &mut stage.0;
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut k5 = [0.0; N];
        let mut k6 = [0.0; N];
        for i in 0..N {
            tmp[i] = y[i] + h * A21 * k1[i];
        }
        sys.rhs(t + C2 * h, tmp, &mut k2);
        for i in 0..N {
            tmp[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        sys.rhs(t + C3 * h, tmp, &mut k3);
        for i in 0..N {
            tmp[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        sys.rhs(t + C4 * h, tmp, &mut k4);
        for i in 0..N {
            tmp[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        sys.rhs(t + C5 * h, tmp, &mut k5);
        for i in 0..N {
            tmp[i] = y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        sys.rhs(t + h, tmp, &mut k6);
        for i in 0..N {
            out.y1[i] = y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        out.aux1 = sys.rhs(t + h, &out.y1, &mut out.f1);
        let k7 = &out.f1;
        let mut err = [0.0; N];
        for i in 0..N {
            err[i] = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        }
        out.err = self.norm(&err, y, &out.y1) / sys.tolerance_factor();
        if !out.err.is_finite() {
            out.err = f64::INFINITY;
        }
        let d = &mut out.dense;
        d.t0 = t;
        d.h = h;
        for i in 0..N {
            let dy = out.y1[i] - y[i];
            let bspl = h * k1[i] - dy;
            d.r[0][i] = y[i];
            d.r[1][i] = dy;
            d.r[2][i] = bspl;
            d.r[3][i] = dy - h * k7[i] - bspl;
            d.r[4][i] = h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
        6
    }
}

impl<const N: usize> Stepper<N> for Dopri5<N> {
    /// Hairer's initial step estimate (one extra evaluation).
    fn first_step<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, y0: &[f64; N], f0: &[f64; N]) -> (f64, u64) {
        let dnf = self.norm(f0, y0, y0);
        let dny = self.norm(y0, y0, y0);
        let mut h = if dnf <= 1e-5 || dny <= 1e-5 { 1e-6 } else { 0.01 * dny / dnf };
        h = h.min(self.h_max);
        let mut y1 = [0.0; N];
        for i in 0..N {
            y1[i] = y0[i] + h * f0[i];
        }
        let mut f1 = [0.0; N];
        sys.rhs(t0 + h, &y1, &mut f1);
        let mut diff = [0.0; N];
        for i in 0..N {
            diff[i] = f1[i] - f0[i];
        }
        let der2 = self.norm(&diff, y0, y0) / h;
        let der12 = der2.max(dnf);
        let h1 = if der12 <= 1e-15 { (h * 1e-3).max(1e-6) } else { pow(0.01 / der12, 0.2) };
        ((100.0 * h).min(h1).min(self.h_max), 1)
    }

    fn attempt<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &[f64; N],
        k1: &[f64; N],
        h: f64,
        out: &mut Trial<N, S::Aux>,
    ) -> u64 {
        match self.path {
            // SAFETY: `new` refuses a path this CPU cannot run.
            #[cfg(target_arch = "x86_64")]
            Path::Avx2 => unsafe { self.attempt_avx2(sys, t, y, k1, h, out) },
            _ => self.attempt_on(sys, t, y, k1, h, out),
        }
    }

    fn control(&mut self, h: f64, err: f64) -> (f64, bool) {
        if err <= 1.0 {
            // Hairer's h / clamp(err^EXPO1 / facold^β / SAFE, 1/10, 5), taken in logarithms:
            // one ln and one exp (the deterministic ones of `lanes`) and no division, since
            // the next step cannot start before this value. err = 0 gives ln = −∞, clamped
            // to the largest growth, as Hairer's fac11 = 0 is.
            let ln_err = ln(err);
            let ln_fac =
                ((EXPO1 * ln_err - self.beta_ln_facold) - LN_SAFE).clamp(LN_FAC_MAX_GROW, LN_FAC_MAX_SHRINK);
            let mut h_new = h * exp1(-ln_fac);
            if self.last_rejected {
                h_new = h_new.min(h);
            }
            self.beta_ln_facold = if err >= 1e-4 { BETA * ln_err } else { self.beta_ln_floor };
            self.last_rejected = false;
            (h_new.min(self.h_max), true)
        } else {
            let fac11 = if err.is_finite() { pow(err, EXPO1) } else { f64::INFINITY };
            self.last_rejected = true;
            (h / FAC_MAX_SHRINK.min(fac11 / SAFE), false)
        }
    }

    fn restart(&mut self) {
        self.beta_ln_facold = self.beta_ln_floor;
        self.last_rejected = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_constants_are_the_logs_of_hairers_factors() {
        assert_eq!(LN_SAFE, SAFE.ln());
        assert_eq!(LN_FAC_MAX_SHRINK, FAC_MAX_SHRINK.ln());
        assert_eq!(LN_FAC_MAX_GROW, 0.1f64.ln());
    }

    /// The controller in logarithms gives Hairer's step, h / clamp(err^EXPO1 / facold^β /
    /// SAFE, 1/10, 5), to rounding, with facold carried from one accepted step to the next.
    #[test]
    fn the_accepted_step_is_hairers_pi_step() {
        let mut c = Dopri5::<1>::new(1e-6, 10.0, [1.0], Path::Sse2);
        let mut facold: f64 = 1e-4;
        for (h, err) in [(0.01f64, 0.3f64), (0.02, 0.9), (0.015, 1e-6), (0.05, 0.0), (0.04, 0.5), (0.03, 1.0)]
        {
            let hairer = h / (err.powf(EXPO1) / facold.powf(BETA) / SAFE).clamp(0.1, FAC_MAX_SHRINK);
            let (h_new, accepted) = c.control(h, err);
            assert!(accepted);
            assert!((h_new / hairer - 1.0).abs() < 1e-14, "err {err}: {h_new} vs {hairer}");
            facold = err.max(1e-4);
        }
        // A rejected step shrinks, and the next accepted one may not grow beyond it.
        let (h_rej, accepted) = c.control(0.02, 4.0);
        assert!(!accepted && h_rej < 0.02);
        let (h_next, _) = c.control(h_rej, 1e-3);
        assert_eq!(h_next, h_rej);
    }
}
