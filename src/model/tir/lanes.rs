//! The MF 5.2 / 6.1 / 6.2 evaluation of [`super::lateral`] on four lanes at once: one lane per
//! wheel, each with its own coefficients (the front and rear axles may run different
//! files). Built from the IEEE-exact operations of [`crate::model::lanes`] (its `atan`,
//! `sin` and `cos` within 2 ulp of libm), so the bits are the same on every CPU and every
//! [`crate::model::lanes::Path`]; a single evaluation is lane 0 of the same code.
//!
//! The expressions are those of the module documentation of [`super::lateral`], in the
//! same order. One rewriting: MFeval's cos α' = V_cx/(V_cx·√(1 + tan²α) + ε) is taken as
//! V_cx/(V_cx/|cos α| + ε), the same number without a square root.

use crate::model::lanes::{self, Lanes};

/// MFeval's guard against a zero denominator (its `epsilon`).
const EPSILON: f64 = 1e-6;

/// The coefficients of four wheels, one lane each, in the order of
/// [`super::lateral::KEYS`], [`super::lateral::SCALING`], [`super::lateral::ALIGNING`] and
/// [`super::lateral::OVERTURNING`], and the file's constants and ranges (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct Coefs {
    pub(super) c: [[f64; 4]; 27],
    pub(super) s: [[f64; 4]; 13],
    pub(super) z: [[f64; 4]; 29],
    pub(super) x: [[f64; 4]; 15],
    /// [`super::lateral::LONGITUDINAL`], [`super::lateral::COMBINED`] and
    /// [`super::lateral::SCALING_X`]: 0 where a file lacks them (`combined` false).
    pub(super) lx: [[f64; 4]; 19],
    pub(super) cs: [[f64; 4]; 22],
    pub(super) sx: [[f64; 4]; 9],
    /// FNOMIN (N), NOMPRES (Pa), UNLOADED_RADIUS (m).
    pub(super) fnomin: [f64; 4],
    pub(super) nompres: [f64; 4],
    pub(super) r0: [f64; 4],
    /// The ranges, [min, max] each: F_z (N), α (rad), γ (rad), p (Pa).
    pub(super) fz: [[f64; 4]; 2],
    pub(super) alpha: [[f64; 4]; 2],
    pub(super) gamma: [[f64; 4]; 2],
    pub(super) p: [[f64; 4]; 2],
    /// The slip ratio's range, [min, max].
    pub(super) kappa: [[f64; 4]; 2],
    /// PHY3 (rad per rad), MF 5.2's camber shift of the slip angle (0 for MF 6).
    pub(super) phy3: [f64; 4],
    /// 1 in the lanes of an MF 5.2 file, 0 in those of MF 6.1 / 6.2.
    pub(super) mf52: [f64; 4],
    /// Whether every lane's sine arguments stay within ±3π/2 (|PKY4| ≤ 3 and
    /// |PCY1·LCY| ≤ 3), so the folded sine holds; and the cosines' within ±2π (|QCZ1| ≤ 4).
    pub(super) folded: bool,
    /// Whether every lane's slip range lies within ±2π (saturated slip angles then do).
    pub(super) alpha_bounded: bool,
    /// Whether the combined-slip sines and cosines keep within the folded forms' ranges
    /// (|PCX1·LCX| ≤ 3, |RVY5| ≤ 3, |RCX1|, |RCY1| ≤ 3).
    pub(super) folded_x: bool,
    /// Whether every lane has the coefficients of combined slip.
    pub(super) combined: bool,
}

impl Coefs {
    /// Lanes 0 and 1 from `front`, 2 and 3 from `rear`: a vehicle's four wheels.
    pub fn axles(front: &Coefs, rear: &Coefs) -> Coefs {
        fn mix<const N: usize>(f: &[[f64; 4]; N], r: &[[f64; 4]; N]) -> [[f64; 4]; N] {
            std::array::from_fn(|i| [f[i][0], f[i][1], r[i][2], r[i][3]])
        }
        let one = |f: &[f64; 4], r: &[f64; 4]| [f[0], f[1], r[2], r[3]];
        Coefs {
            c: mix(&front.c, &rear.c),
            s: mix(&front.s, &rear.s),
            z: mix(&front.z, &rear.z),
            x: mix(&front.x, &rear.x),
            lx: mix(&front.lx, &rear.lx),
            cs: mix(&front.cs, &rear.cs),
            sx: mix(&front.sx, &rear.sx),
            fnomin: one(&front.fnomin, &rear.fnomin),
            nompres: one(&front.nompres, &rear.nompres),
            r0: one(&front.r0, &rear.r0),
            fz: mix(&front.fz, &rear.fz),
            alpha: mix(&front.alpha, &rear.alpha),
            gamma: mix(&front.gamma, &rear.gamma),
            p: mix(&front.p, &rear.p),
            kappa: mix(&front.kappa, &rear.kappa),
            phy3: one(&front.phy3, &rear.phy3),
            mf52: one(&front.mf52, &rear.mf52),
            folded: false,
            alpha_bounded: false,
            folded_x: false,
            combined: front.combined && rear.combined,
        }
        .checked()
    }

    /// The same with [`Coefs::folded`] decided from the coefficients.
    pub(super) fn checked(mut self) -> Coefs {
        let within =
            |row: &[f64; 4], f: &[f64; 4], bound: f64| row.iter().zip(f).all(|(c, s)| (c * s).abs() <= bound);
        let pky4 = &self.c[12];
        self.folded = within(pky4, &[1.0; 4], 3.0)
            && within(&self.c[0], &self.s[1], 3.0)
            && within(&self.z[7], &[1.0; 4], 4.0);
        let two_pi = 2.0 * std::f64::consts::PI;
        self.alpha_bounded = self.alpha.iter().flatten().all(|a| a.abs() < two_pi);
        self.folded_x = within(&self.lx[0], &self.sx[0], 3.0)
            && [15, 3, 11].iter().all(|&i| within(&self.cs[i], &[1.0; 4], 3.0));
        self
    }

    /// The scaling coefficients multiplied by `factors`.
    pub(super) fn scale(&mut self, factors: &[f64; 13]) {
        for (s, f) in self.s.iter_mut().zip(factors) {
            *s = s.map(|v| v * f);
        }
        *self = self.clone().checked();
    }
}

/// One evaluation on four lanes.
#[derive(Debug, Clone, Copy)]
pub struct Out<L> {
    /// F_y0 (N), ISO-W.
    pub fy_n: L,
    /// μ_y (0 where the load is 0).
    pub mu_y: L,
    /// K_yα (N/rad).
    pub kya_n_per_rad: L,
    /// M_z (N·m), pure side slip; 0 unless asked for.
    pub mz_nm: L,
    /// M_x (N·m); 0 unless asked for.
    pub mx_nm: L,
    /// All-ones where an input was outside the file's ranges.
    pub outside: L,
}

/// What to evaluate besides F_y0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Moments {
    /// The aligning moment M_z.
    pub mz: bool,
    /// The overturning moment M_x.
    pub mx: bool,
}

#[inline(always)]
fn k<L: Lanes>(a: [f64; 4]) -> L {
    L::from_array(a)
}

/// Every row of `a` as lanes. A loop rather than `array::map` and no closure, so that it
/// inlines into the AVX2 kernel (a call across its target-feature boundary costs each
/// vector operation a function call).
#[inline(always)]
fn ks<L: Lanes, const N: usize>(a: &[[f64; 4]; N]) -> [L; N] {
    let mut out = [L::splat(0.0); N];
    let mut i = 0;
    while i < N {
        out[i] = L::from_array(a[i]);
        i += 1;
    }
    out
}

/// `x` held to the range `r` = [min, max].
#[inline(always)]
fn clamp<L: Lanes>(x: L, r: &[[f64; 4]; 2]) -> L {
    x.max(k(r[0])).min(k(r[1]))
}

/// All-ones where `x` is outside the range `r`.
#[inline(always)]
fn out_of<L: Lanes>(x: L, r: &[[f64; 4]; 2]) -> L {
    or(x.simd_lt(k(r[0])), k::<L>(r[1]).simd_lt(x))
}

/// +1 where x ≥ 0 (or NaN), −1 where x < 0: MFeval's `sign` with 0 taken as positive.
#[inline(always)]
fn sign<L: Lanes>(x: L) -> L {
    x.simd_lt(L::splat(0.0)).select(L::splat(-1.0), L::splat(1.0))
}

/// The lanes where mask `a` or mask `b` is set.
#[inline(always)]
fn or<L: Lanes>(a: L, b: L) -> L {
    a.select(a, b)
}

/// cos x: [`cos`] where `bounded` (|x| < 2π known), else the general cosine.
#[inline(always)]
fn cos_bounded<L: Lanes>(x: L, bounded: bool) -> L {
    if bounded {
        cos(x)
    } else {
        lanes::sin_cos(x).1
    }
}

/// cos x, lane by lane, for |x| < 2π: sin(π/2 − |x|) on the folded sine (half the work of
/// [`lanes::sin_cos`]). Every cosine here has |x| ≤ max(|C_t|, 1)·π/2 or a slip angle.
#[inline(always)]
fn cos<L: Lanes>(x: L) -> L {
    lanes::sin_folded(L::splat(std::f64::consts::FRAC_PI_2) - x.abs())
}

/// cos(arctan x) = 1/√(1 + x²).
#[inline(always)]
fn cos_atan<L: Lanes>(x: L) -> L {
    L::splat(1.0) / (L::splat(1.0) + x * x).sqrt()
}

/// sin x for |x| ≤ 3π/2 on the folded sine, the general sine where `folded` is false.
#[inline(always)]
fn sin<L: Lanes>(x: L, folded: bool) -> L {
    if folded {
        lanes::sin_folded(x)
    } else {
        lanes::sin(x)
    }
}

/// The intermediate values of F_y0 the moments read.
struct Fy0<L> {
    fy: L,
    mu_y: L,
    kya: L,
    shy: L,
    svy: L,
    by: L,
    cy: L,
    dfz: L,
    dpi: L,
}

/// Evaluates four wheels at loads `fz_n` (N), slip angles `alpha_rad`, inclinations
/// `gamma_rad` (ISO-W), pressures `p_pa` (Pa) and speed `vx_m_s` (m/s), after
/// saturating the inputs to each lane's ranges.
#[inline(always)]
pub fn eval<L: Lanes>(
    co: &Coefs,
    fz_n: L,
    alpha_rad: L,
    gamma_rad: L,
    p_pa: L,
    vx_m_s: L,
    m: Moments,
) -> Out<L> {
    let (alpha, gamma, p) = (clamp(alpha_rad, &co.alpha), clamp(gamma_rad, &co.gamma), clamp(p_pa, &co.p));
    let fz = fz_n.max(L::splat(0.0)).min(k(co.fz[1]));
    let outside = or(
        or(out_of(alpha_rad, &co.alpha), out_of(gamma_rad, &co.gamma)),
        or(out_of(p_pa, &co.p), out_of(fz_n, &co.fz)),
    );
    let f = fy0(co, fz, alpha, gamma, p);
    let zero = L::splat(0.0);
    let loaded = fz.simd_gt(zero);
    let g = gamma.to_array();
    let flat_needed = m.mz && (g[0] != 0.0 || g[1] != 0.0 || g[2] != 0.0 || g[3] != 0.0);
    let mz = if !m.mz {
        zero
    } else {
        let flat = if flat_needed { fy0(co, fz, alpha, zero, p).fy } else { f.fy };
        mz0(co, fz, alpha, gamma, vx_m_s, &f, flat)
    };
    let mx = if m.mx { mx(co, fz, gamma, &f) } else { zero };
    Out { fy_n: f.fy, mu_y: loaded.select(f.mu_y, zero), kya_n_per_rad: f.kya, mz_nm: mz, mx_nm: mx, outside }
}

/// The forces of combined slip on four lanes.
#[derive(Debug, Clone, Copy)]
pub struct Combined<L> {
    /// F_x = G_xα·F_x0 (N), ISO-W: positive driving.
    pub fx_n: L,
    /// F_y = G_yκ·F_y0 + S_Vyκ (N), ISO-W.
    pub fy_n: L,
    /// The weight G_xα on F_x0 (1 in pure slip).
    pub gxa: L,
    /// The weight G_yκ on F_y0 (1 in pure slip).
    pub gyk: L,
    /// All-ones where an input was outside the file's ranges.
    pub outside: L,
}

/// The forces of four wheels in combined slip, MFeval's `calculateFx0`, `calculateFx` and
/// `calculateFy`: at loads `fz_n` (N), slip ratios `kappa`, slip angles `alpha_rad`,
/// inclinations `gamma_rad` (ISO-W) and pressures `p_pa` (Pa), the inputs saturated to
/// each lane's ranges. Only for the coefficients of a file with them
/// ([`super::Lateral::combined_missing`] empty): elsewhere they are 0.
#[inline(always)]
pub fn combined<L: Lanes>(co: &Coefs, fz_n: L, kappa: L, alpha_rad: L, gamma_rad: L, p_pa: L) -> Combined<L> {
    let (alpha, gamma, p) = (clamp(alpha_rad, &co.alpha), clamp(gamma_rad, &co.gamma), clamp(p_pa, &co.p));
    let kappa_in = kappa;
    let kappa = clamp(kappa, &co.kappa);
    let fz = fz_n.max(L::splat(0.0)).min(k(co.fz[1]));
    let outside = or(
        or(or(out_of(alpha_rad, &co.alpha), out_of(gamma_rad, &co.gamma)), out_of(kappa_in, &co.kappa)),
        or(out_of(p_pa, &co.p), out_of(fz_n, &co.fz)),
    );
    let f = fy0(co, fz, alpha, gamma, p);
    let fx0 = fx0(co, fz, kappa, gamma, f.dfz, f.dpi);
    let (gxa, gyk, svyk) = weights(co, fz, kappa, alpha, gamma, f.dfz, f.mu_y);
    Combined { fx_n: gxa * fx0, fy_n: gyk * f.fy + svyk, gxa, gyk, outside }
}

/// The factors of pure longitudinal slip at one load, inclination and pressure
/// (4.E11–4.E18), with MFeval's E_x ≤ 1 on each side and LMUX' = LMUX (A_μ = 1, as for
/// the lateral force).
struct Long<L> {
    cx: L,
    dx: L,
    bx: L,
    kxk: L,
    shx: L,
    svx: L,
    /// E_x where κ_x ≥ 0 and where κ_x < 0 (PEX4 makes them differ).
    ex_drive: L,
    ex_brake: L,
}

impl<L: Lanes> Long<L> {
    #[inline(always)]
    fn of(co: &Coefs, fz: L, gamma: L, dfz: L, dpi: L) -> Long<L> {
        let [pcx1, pdx1, pdx2, pdx3, pex1, pex2, pex3, pex4, pkx1, pkx2, pkx3, phx1, phx2, pvx1, pvx2, ppx1, ppx2, ppx3, ppx4] =
            ks::<L, 19>(&co.lx);
        let [lcx, lmux, lex, lkx, lhx, lvx, ..] = ks::<L, 9>(&co.sx);
        let (one, eps) = (L::splat(1.0), L::splat(EPSILON));
        let cx = pcx1 * lcx;
        let mux =
            (pdx1 + pdx2 * dfz) * (one + ppx3 * dpi + ppx4 * dpi * dpi) * (one - pdx3 * gamma * gamma) * lmux;
        let dx = mux * fz;
        let kxk =
            fz * (pkx1 + pkx2 * dfz) * lanes::exp(pkx3 * dfz) * (one + ppx1 * dpi + ppx2 * dpi * dpi) * lkx;
        let bx = kxk / (cx * dx + eps * sign(dx));
        let e = (pex1 + pex2 * dfz + pex3 * dfz * dfz) * lex;
        Long {
            cx,
            dx,
            bx,
            kxk,
            shx: (phx1 + phx2 * dfz) * lhx,
            svx: fz * (pvx1 + pvx2 * dfz) * lvx * lmux,
            ex_drive: (e * (one - pex4)).min(one),
            ex_brake: (e * (one + pex4)).min(one),
        }
    }

    /// E_x at κ_x (4.E14).
    #[inline(always)]
    fn ex(&self, kappa_x: L) -> L {
        kappa_x.simd_lt(L::splat(0.0)).select(self.ex_brake, self.ex_drive)
    }

    /// F_x0 at slip ratio `kappa` (4.E9), and its slope dF_x0/dκ.
    #[inline(always)]
    fn at(&self, kappa: L, folded: bool) -> (L, L) {
        let one = L::splat(1.0);
        let kappa_x = kappa + self.shx;
        let ex = self.ex(kappa_x);
        let b = self.bx * kappa_x;
        let atan_b = lanes::atan(b);
        let u = b - ex * (b - atan_b);
        let phase = self.cx * lanes::atan(u);
        let fx0 = self.dx * sin(phase, folded) + self.svx;
        let du = self.bx * (one - ex + ex / (one + b * b));
        let slope = self.dx * cos_bounded(phase, folded) * self.cx / (one + u * u) * du;
        (fx0, slope)
    }
}

/// Pure longitudinal slip, F_x0 (4.E9–4.E18).
#[inline(always)]
fn fx0<L: Lanes>(co: &Coefs, fz: L, kappa: L, gamma: L, dfz: L, dpi: L) -> L {
    Long::of(co, fz, gamma, dfz, dpi).at(kappa, co.folded_x).0
}

/// A wheel's forces for a demanded longitudinal force, on four lanes.
#[derive(Debug, Clone, Copy)]
pub struct Demanded<L> {
    /// The slip ratio found.
    pub kappa: L,
    /// F_x (N) at that slip ratio: the demand, or the tyre's limit where the demand is beyond it.
    pub fx_n: L,
    /// F_y (N) in combined slip at that slip ratio.
    pub fy_n: L,
    /// G_yκ at that slip ratio: F_y's reduction from pure side slip.
    pub gyk: L,
}

/// At most so many Newton steps for the peaks of F_x0 and F_x and for the demanded force. They end early only when all four lanes have converged, a
/// test on their own bits, so every path takes the same steps.
const PEAK_STEPS: usize = 12;
const PEAK_NEWTON_STEPS: usize = 16;
const SOLVE_STEPS: usize = 12;

/// The peak of F_x is found when a step moves every lane by less than this in κ; the
/// forward difference of F_x's slope steps this fraction of the bracket.
const PEAK_TOLERANCE: f64 = 1e-8;
const PEAK_STEP: f64 = 1e-6;

/// A demand is met when |F_x − demand| ≤ SOLVED·(|demand| + 1 N).
const SOLVED: f64 = 1e-13;

/// The step of the forward difference of G_xα in the slip ratio.
const KAPPA_STEP: f64 = 1e-7;

/// One wheel state's longitudinal force as a function of the slip ratio alone.
struct Slip<'a, L> {
    co: &'a Coefs,
    long: Long<L>,
    gxa: Gxa<L>,
}

impl<L: Lanes> Slip<'_, L> {
    /// F_x = G_xα·F_x0 at `kappa`.
    #[inline(always)]
    fn fx(&self, kappa: L) -> L {
        self.gxa(kappa) * self.long.at(kappa, self.co.folded_x).0
    }

    #[inline(always)]
    fn gxa(&self, kappa: L) -> L {
        self.gxa.at(kappa)
    }

    /// F_x at `kappa` and its slope in κ: F_x0's analytic, G_xα's by a forward difference
    /// (it varies slowly, through cos(atan(RBX2·κ)) only).
    #[inline(always)]
    fn fx_and_slope(&self, kappa: L) -> (L, L) {
        let (fx0, slope) = self.long.at(kappa, self.co.folded_x);
        let gxa = self.gxa(kappa);
        let h = L::splat(KAPPA_STEP);
        let gxa_slope = (self.gxa(kappa + h) - gxa) / h;
        (gxa * fx0, gxa * slope + gxa_slope * fx0)
    }

    /// The slip ratio of F_x's peak on the side whose F_x0 peaks at `inner`, at most
    /// `outer` (the slip range's end on that side). With side slip G_xα grows with |κ|, so
    /// F_x peaks beyond F_x0, where F_x's slope g has its root: safeguarded Newton steps on
    /// g from `inner`, g' by a forward difference, a step that leaves the bracket (updated
    /// from g's sign) bisecting it. Where g does not rise at `inner` (no side slip:
    /// G_xα = 1) the peak is `inner`; where it still rises at `outer`, `outer`.
    #[inline(always)]
    fn peak(&self, inner: L, outer: L) -> L {
        let zero = L::splat(0.0);
        let h = (outer - inner) * L::splat(PEAK_STEP);
        let at_inner = self.fx_and_slope(inner).1.simd_gt(zero).select(zero, zero.simd_lt(L::splat(1.0)));
        let at_outer = self.fx_and_slope(outer).1.simd_gt(zero);
        let settled = or(at_inner, at_outer);
        let (mut a, mut b, mut kappa) = (inner, outer, inner);
        for _ in 0..PEAK_NEWTON_STEPS {
            let g = self.fx_and_slope(kappa).1;
            let dg = (self.fx_and_slope(kappa + h).1 - g) / h;
            // Short of the peak F_x still increases with κ: the bracket's inner end moves.
            let short = g.simd_gt(zero);
            a = short.select(kappa, a);
            b = short.select(b, kappa);
            let step = kappa - g / dg;
            let (lo, hi) = (a.min(b), a.max(b));
            let outside = or(or(step.simd_lt(lo), hi.simd_lt(step)), step.simd_ne(step));
            let next = outside.select(L::splat(0.5) * (a + b), step);
            let moved = (next - kappa).abs();
            kappa = next;
            if !any(settled.select(zero, moved.simd_gt(L::splat(PEAK_TOLERANCE)))) {
                break;
            }
        }
        at_inner.select(inner, at_outer.select(outer, kappa))
    }
}

/// Whether any lane of the mask `m` is set.
#[inline(always)]
fn any<L: Lanes>(m: L) -> bool {
    m.to_array().iter().any(|x| x.to_bits() != 0)
}

/// The slip ratio that gives each wheel its demanded longitudinal force `demand_n` (N,
/// ISO-W: negative braking) at load `fz_n`, slip angle `alpha_rad`, inclination
/// `gamma_rad` and pressure `p_pa`, and the forces there. κ stays within the peaks of
/// F_x = G_xα·F_x0 on either side (and within the file's KPUMIN…KPUMAX and ±1): a demand
/// beyond the peak on its side gets the force at the peak. Within, F_x is increasing in κ.
/// Plain Newton steps find the demand when all four wheels' demands are met where F_x
/// rises; otherwise the peaks are found and safeguarded Newton steps (a step that leaves
/// the bracket bisects it) solve inside them. Only for coefficients with combined slip.
/// Not inlined: it is large, and its callers use it on one kind of lanes.
#[inline(never)]
pub fn demanded<L: Lanes>(
    co: &Coefs,
    fz_n: L,
    demand_n: L,
    alpha_rad: L,
    gamma_rad: L,
    p_pa: L,
) -> Demanded<L> {
    let (alpha, gamma, p) = (clamp(alpha_rad, &co.alpha), clamp(gamma_rad, &co.gamma), clamp(p_pa, &co.p));
    let fz = fz_n.max(L::splat(0.0)).min(k(co.fz[1]));
    let f = fy0(co, fz, alpha, gamma, p);
    let slip =
        Slip { co, long: Long::of(co, fz, gamma, f.dfz, f.dpi), gxa: Gxa::of(co, alpha, gamma, f.dfz) };
    let tolerance = L::splat(SOLVED) * demand_n.abs() + L::splat(SOLVED);
    let kappa = match slip.within(fz, demand_n, tolerance) {
        Some(kappa) => kappa,
        None => slip.bracketed(demand_n, tolerance),
    };
    let (gxa, gyk, svyk) = weights(co, fz, kappa, alpha, gamma, f.dfz, f.mu_y);
    let fx = gxa * slip.long.at(kappa, co.folded_x).0;
    Demanded { kappa, fx_n: fx, fy_n: gyk * f.fy + svyk, gyk }
}

impl<L: Lanes> Slip<'_, L> {
    /// The usual case, cheaply: Newton steps from κ = demand / K_xκ − S_Hx, accepted when
    /// every loaded lane meets its demand where F_x rises (between the peaks, since F_x
    /// rises only there); `None` otherwise (a demand beyond a peak has no such root).
    #[inline(always)]
    fn within(&self, fz: L, demand_n: L, tolerance: L) -> Option<L> {
        let zero = L::splat(0.0);
        let (lo, hi) =
            (k::<L>(self.co.kappa[0]).max(L::splat(-1.0)), k::<L>(self.co.kappa[1]).min(L::splat(1.0)));
        let lifted = fz.simd_gt(zero).select(zero, zero.simd_lt(L::splat(1.0)));
        let mut kappa = (demand_n / self.long.kxk - self.long.shx).max(lo).min(hi);
        let yes = zero.simd_lt(L::splat(1.0));
        for _ in 0..SOLVE_STEPS {
            let (fx, slope) = self.fx_and_slope(kappa);
            let r = fx - demand_n;
            let rising = or(slope.simd_gt(zero), lifted);
            let met = or(r.abs().simd_gt(tolerance).select(zero, rising), lifted);
            // Tests on all four lanes' own bits, the same on every path.
            if !any(met.select(zero, yes)) {
                return Some(kappa);
            }
            let step = kappa - r / slope;
            // Past a peak, or on the way out of the slip range: no cheap answer.
            let out = or(step.simd_lt(lo), hi.simd_lt(step));
            if any(or(rising.select(zero, yes), lifted.select(zero, out))) {
                return None;
            }
            kappa = step;
        }
        None
    }

    /// The general case: κ held between the peaks of F_x on either side (a demand beyond
    /// the peak on its side gets the peak), safeguarded Newton steps inside.
    #[inline(always)]
    fn bracketed(&self, demand_n: L, tolerance: L) -> L {
        let co = self.co;
        let (lo, hi) =
            (peak_kappa(co, &self.long, L::splat(-1.0)), peak_kappa(co, &self.long, L::splat(1.0)));
        let (mut lo, mut hi, mut f_lo, mut f_hi) = (lo, hi, self.fx(lo), self.fx(hi));
        // A demand beyond F_x0's peak may still be within F_x's: find F_x's peaks.
        let bounds = [0, 1].map(|i| k::<L>(co.kappa[i]).max(L::splat(-1.0)).min(L::splat(1.0)));
        if any(demand_n.simd_lt(f_lo)) {
            lo = self.peak(lo, bounds[0]);
            f_lo = self.fx(lo);
        }
        if any(f_hi.simd_lt(demand_n)) {
            hi = self.peak(hi, bounds[1]);
            f_hi = self.fx(hi);
        }
        let below = demand_n.simd_lt(f_lo);
        let above = f_hi.simd_lt(demand_n);
        let (mut a, mut b) = (lo, hi);
        let mut kappa = (demand_n / self.long.kxk - self.long.shx).max(lo).min(hi);
        let zero = L::splat(0.0);
        // A loop with no closure in it: closures do not inline into the AVX2 kernel.
        for _ in 0..SOLVE_STEPS {
            let (fx, slope) = self.fx_and_slope(kappa);
            let r = fx - demand_n;
            // Done when every wheel held at a peak is and every other one meets its demand.
            let pending = below.select(zero, above.select(zero, r.abs().simd_gt(tolerance)));
            if !any(pending) {
                break;
            }
            let short = r.simd_lt(zero);
            a = short.select(kappa, a);
            b = short.select(b, kappa);
            let step = kappa - r / slope;
            // Outside [a, b] (or not a number: no slope): bisect instead. A step onto the
            // root itself, where r = 0 made it an end of the bracket, is kept.
            let outside = or(or(step.simd_lt(a), b.simd_lt(step)), step.simd_ne(step));
            kappa = outside.select(L::splat(0.5) * (a + b), step);
        }
        below.select(lo, above.select(hi, kappa))
    }
}

/// The slip ratio of F_x0's peak on the side `side` (±1): where C_x·atan(u) = π/2, i.e.
/// u(x) = x − E_x(x − atan x) = tan(π/(2 C_x)) at x = B_x κ_x (u increases with x for
/// E_x < 1; Newton from x = tan(π/(2 C_x)), exact for E_x = 0). Held to the file's slip
/// range and to ±1 (a locked or a spinning wheel); there too where C_x ≤ 1, which has no
/// peak.
#[inline(always)]
fn peak_kappa<L: Lanes>(co: &Coefs, long: &Long<L>, side: L) -> L {
    let one = L::splat(1.0);
    let half_pi = L::splat(std::f64::consts::FRAC_PI_2);
    let ex = side.simd_lt(L::splat(0.0)).select(long.ex_brake, long.ex_drive);
    let (s, c) = lanes::sin_cos(half_pi / long.cx);
    let target = s / c;
    let mut x = target;
    for _ in 0..PEAK_STEPS {
        let u = x - ex * (x - lanes::atan(x));
        let du = one - ex + ex / (one + x * x);
        let step = (u - target) / du;
        x = x - step;
        if !any(step.abs().simd_gt(L::splat(1e-15) * x.abs())) {
            break;
        }
    }
    let kappa = long.cx.simd_gt(one).select(side * x / long.bx - long.shx, side);
    kappa.max(k::<L>(co.kappa[0]).max(L::splat(-1.0))).min(k::<L>(co.kappa[1]).min(one))
}

/// cos(C·atan(B·x − E·(B·x − atan(B·x)))): the form of every combined-slip weight.
#[inline(always)]
fn weight<L: Lanes>(c: L, b: L, e: L, x: L, folded: bool) -> L {
    let bx = b * x;
    cos_bounded(c * lanes::atan(bx - e * (bx - lanes::atan(bx))), folded)
}

/// G_xα (4.E51–4.E57) at one slip angle, inclination and load, as a function of κ: what
/// does not depend on κ worked out once.
struct Gxa<L> {
    /// RBX1 + RBX3·γ².
    head: L,
    rbx2: L,
    lxal: L,
    rcx1: L,
    /// E_xα ≤ 1.
    exa: L,
    /// α + S_Hxα and S_Hxα.
    x: L,
    shift: L,
    folded: bool,
}

impl<L: Lanes> Gxa<L> {
    #[inline(always)]
    fn of(co: &Coefs, alpha: L, gamma: L, dfz: L) -> Gxa<L> {
        let [rbx1, rbx2, rbx3, rcx1, rex1, rex2, rhx1, ..] = ks::<L, 22>(&co.cs);
        let [.., lxal, _, _] = ks::<L, 9>(&co.sx);
        let exa = (rex1 + rex2 * dfz).min(L::splat(1.0));
        let head = rbx1 + rbx3 * (gamma * gamma);
        Gxa { head, rbx2, lxal, rcx1, exa, x: alpha + rhx1, shift: rhx1, folded: co.folded_x }
    }

    #[inline(always)]
    fn at(&self, kappa: L) -> L {
        let bxa = self.head * cos_atan(self.rbx2 * kappa) * self.lxal;
        weight(self.rcx1, bxa, self.exa, self.x, self.folded)
            / weight(self.rcx1, bxa, self.exa, self.shift, self.folded)
    }
}

/// G_xα (4.E51–4.E57), with E_xα ≤ 1.
#[inline(always)]
fn gxa<L: Lanes>(co: &Coefs, kappa: L, alpha: L, gamma: L, dfz: L) -> L {
    Gxa::of(co, alpha, gamma, dfz).at(kappa)
}

/// G_xα (4.E51–4.E57), G_yκ (4.E59–4.E65) and S_Vyκ (4.E66–4.E67), each E ≤ 1.
#[inline(always)]
fn weights<L: Lanes>(co: &Coefs, fz: L, kappa: L, alpha: L, gamma: L, dfz: L, mu_y: L) -> (L, L, L) {
    let [_, _, _, _, _, _, _, rby1, rby2, rby3, rby4, rcy1, rey1, rey2, rhy1, rhy2, rvy1, rvy2, rvy3, rvy4, rvy5, rvy6] =
        ks::<L, 22>(&co.cs);
    let [.., lyka, lvyka] = ks::<L, 9>(&co.sx);
    let (one, g2, folded) = (L::splat(1.0), gamma * gamma, co.folded_x);
    let gxa = gxa(co, kappa, alpha, gamma, dfz);
    let shyk = rhy1 + rhy2 * dfz;
    let eyk = (rey1 + rey2 * dfz).min(one);
    let byk = (rby1 + rby4 * g2) * cos_atan(rby2 * (alpha - rby3)) * lyka;
    let gyk = weight(rcy1, byk, eyk, kappa + shyk, folded) / weight(rcy1, byk, eyk, shyk, folded);
    let dvyk = mu_y * fz * (rvy1 + rvy2 * dfz + rvy3 * gamma) * cos_atan(rvy4 * alpha);
    let svyk = dvyk * sin(rvy5 * lanes::atan(rvy6 * kappa), folded) * lvyka;
    (gxa, gyk, svyk)
}

/// Eqs. 4.E19–4.E30 at saturated inputs.
#[inline(always)]
fn fy0<L: Lanes>(co: &Coefs, fz: L, alpha: L, gamma: L, p: L) -> Fy0<L> {
    let [pcy1, pdy1, pdy2, pdy3, pey1, pey2, pey3, pey4, pey5, pky1, pky2, pky3, pky4, pky5, pky6, pky7, phy1, phy2, pvy1, pvy2, pvy3, pvy4, ppy1, ppy2, ppy3, ppy4, ppy5] =
        ks::<L, 27>(&co.c);
    let [lfzo, lcy, ley, lky, lhy, lvy, lkyc, lmuy, ..] = ks::<L, 13>(&co.s);
    let (one, eps) = (L::splat(1.0), L::splat(EPSILON));
    let fz0 = lfzo * k(co.fnomin);
    let dfz = (fz - fz0) / fz0;
    let nompres = k(co.nompres);
    let dpi = (p - nompres) / nompres;
    let g2 = gamma * gamma;
    let kya = pky1
        * fz0
        * (one + ppy1 * dpi)
        * (one - pky3 * gamma.abs())
        * sin(pky4 * lanes::atan_ratio(fz / fz0, (pky2 + pky5 * g2) * (one + ppy2 * dpi)), co.folded)
        * lky;
    let svyg = fz * (pvy3 + pvy4 * dfz) * gamma * lkyc * lmuy;
    let kyg0 = fz * (pky6 + pky7 * dfz) * (one + ppy5 * dpi) * lkyc;
    let shy = match co.mf52 {
        [0.0, 0.0, 0.0, 0.0] => (phy1 + phy2 * dfz) * lhy + (kyg0 * gamma - svyg) / (kya + eps * sign(kya)),
        // MF 5.2 (MFeval's FITTYP 6 branch, from the MF-Tyre equation manual): the camber
        // shifts the slip angle by PHY3·γ.
        [1.0, 1.0, 1.0, 1.0] => (phy1 + phy2 * dfz) * lhy + k::<L>(co.phy3) * gamma * lkyc,
        _ => {
            let mf6 = (phy1 + phy2 * dfz) * lhy + (kyg0 * gamma - svyg) / (kya + eps * sign(kya));
            let mf52 = (phy1 + phy2 * dfz) * lhy + k::<L>(co.phy3) * gamma * lkyc;
            k::<L>(co.mf52).simd_ne(L::splat(0.0)).select(mf52, mf6)
        }
    };
    let svy = fz * (pvy1 + pvy2 * dfz) * lvy * lmuy + svyg;
    let alpha_y = alpha + shy;
    let cy = pcy1 * lcy;
    let mu_y = (pdy1 + pdy2 * dfz) * (one + ppy3 * dpi + ppy4 * dpi * dpi) * (one - pdy3 * g2) * lmuy;
    let dy = mu_y * fz;
    let ey = ((pey1 + pey2 * dfz) * (one + pey5 * g2 - (pey3 + pey4 * gamma) * sign(alpha_y)) * ley).min(one);
    let by = kya / (cy * dy + eps * sign(dy));
    let bx = by * alpha_y;
    let fy = dy * sin(cy * lanes::atan(bx - ey * (bx - lanes::atan(bx))), co.folded) + svy;
    Fy0 { fy, mu_y, kya, shy, svy, by, cy, dfz, dpi }
}

/// The aligning moment of pure side slip, MFeval's `calculateMz0` (4.E31–4.E47), with
/// `fy_flat` the force at zero inclination.
#[inline(always)]
fn mz0<L: Lanes>(co: &Coefs, fz: L, alpha: L, gamma: L, vx: L, f: &Fy0<L>, fy_flat: L) -> L {
    let [qbz1, qbz2, qbz3, qbz4, qbz5, qbz9, qbz10, qcz1, qdz1, qdz2, qdz3, qdz4, qdz6, qdz7, qdz8, qdz9, qdz10, qdz11, qez1, qez2, qez3, qez4, qez5, qhz1, qhz2, qhz3, qhz4, ppz1, ppz2] =
        ks::<L, 29>(&co.z);
    let [lfzo, _, _, lky, _, _, _, lmuy, ltr, lres, lkzc, ..] = ks::<L, 13>(&co.s);
    let (one, zero, eps) = (L::splat(1.0), L::splat(0.0), L::splat(EPSILON));
    let (dfz, dpi, r0) = (f.dfz, f.dpi, k::<L>(co.r0));
    let fz0 = lfzo * k(co.fnomin);
    // MFeval evaluates the moment at a load of at least FZMIN (its `Fz_lowLimit`).
    let fz_m = fz.simd_gt(zero).select(fz.max(k(co.fz[0])), zero);
    let cos_a = cos_bounded(alpha, co.alpha_bounded);
    let cos_alpha_prime = vx / (vx / cos_a.abs() + eps);
    let sht = qhz1 + qhz2 * dfz + (qhz3 + qhz4 * dfz) * gamma;
    let kya_prime = f.kya + eps * sign(f.kya);
    let alpha_r = alpha + f.shy + f.svy / kya_prime;
    let alpha_t = alpha + sht;
    let dt = (qdz1 + qdz2 * dfz)
        * (one - ppz1 * dpi)
        * (one + qdz3 * gamma + qdz4 * gamma * gamma)
        * fz_m
        * (r0 / fz0)
        * ltr;
    let bt = (qbz1 + qbz2 * dfz + qbz3 * dfz * dfz) * (one + qbz4 * gamma + qbz5 * gamma.abs()) * lky / lmuy;
    let ct = qcz1;
    let two_over_pi = L::splat(std::f64::consts::FRAC_2_PI);
    let et = ((qez1 + qez2 * dfz + qez3 * dfz * dfz)
        * (one + (qez4 + qez5 * gamma) * two_over_pi * lanes::atan(bt * ct * alpha_t)))
    .min(one);
    let bta = bt * alpha_t;
    let t0 =
        dt * cos_bounded(ct * lanes::atan(bta - et * (bta - lanes::atan(bta))), co.folded) * cos_alpha_prime;
    let mz0_prime = -t0 * fy_flat;
    let dr = fz_m
        * r0
        * ((qdz6 + qdz7 * dfz) * lres
            + ((qdz8 + qdz9 * dfz) * (one + ppz2 * dpi) + (qdz10 + qdz11 * dfz) * gamma.abs())
                * gamma
                * lkzc)
        * lmuy
        * cos_a;
    let br = qbz9 * lky / lmuy + qbz10 * f.by * f.cy;
    let mzr0 = dr * cos_atan(br * alpha_r) * cos_alpha_prime;
    mz0_prime + mzr0
}

/// The overturning moment, MFeval's `calculateMx` (Besselink's draft eq. 49).
#[inline(always)]
fn mx<L: Lanes>(co: &Coefs, fz: L, gamma: L, f: &Fy0<L>) -> L {
    let [qsx1, qsx2, qsx3, qsx4, qsx5, qsx6, qsx7, qsx8, qsx9, qsx10, qsx11, qsx12, qsx13, qsx14, ppmx1] =
        ks::<L, 15>(&co.x);
    let [.., lvmx, lmx] = ks::<L, 13>(&co.s);
    let one = L::splat(1.0);
    let fz_min = k::<L>(co.fz[0]);
    let below = fz / fz_min;
    let fz = fz.simd_lt(fz_min).select(fz * (below * below), fz);
    let (fz0, r0, dpi, fy) = (k::<L>(co.fnomin), k::<L>(co.r0), f.dpi, f.fy);
    let q6 = qsx6 * fz / fz0;
    r0 * fz
        * lmx
        * (qsx1 * lvmx - qsx2 * gamma * (one + ppmx1 * dpi) - qsx12 * gamma * gamma.abs()
            + qsx3 * fy / fz0
            + qsx4
                * lanes::sin_cos(qsx5 * lanes::atan(q6 * q6)).1
                * lanes::sin(qsx7 * gamma + qsx8 * lanes::atan(qsx9 * fy / fz0))
            + qsx10 * lanes::atan(qsx11 * fz / fz0) * gamma)
        + r0 * fy * lmx * (qsx13 + qsx14 * gamma.abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::lanes::F4;

    #[test]
    fn the_folded_cosine_and_cos_atan_are_within_a_few_ulp_of_libm() {
        for i in -600..=600 {
            let x = i as f64 * 0.01;
            let c: f64 = cos(F4::splat(x)).to_array()[0];
            assert!((c - x.cos()).abs() <= 4.0 * f64::EPSILON, "cos {x}: {c} vs {}", x.cos());
            let ca: f64 = cos_atan(F4::splat(x)).to_array()[0];
            assert!((ca - x.atan().cos()).abs() <= 4.0 * f64::EPSILON * ca, "cos atan {x}");
        }
    }

    #[test]
    fn each_lane_takes_its_own_axles_coefficients() {
        let text = include_str!("../../../sweeps/tyres/MagicFormula61_Parameters.tir");
        let front = super::super::Lateral::of(&super::super::parse(text).unwrap()).unwrap();
        let rear = front.scaled(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.8, 1.0, 1.0, 1.0, 1.0, 1.0]);
        let both = Coefs::axles(front.lanes(), rear.lanes());
        let fz = F4::from_array([3000.0, 5000.0, 4000.0, 6000.0]);
        let alpha = F4::from_array([0.05, -0.1, 0.02, 0.2]);
        let gamma = F4::from_array([0.01, -0.02, 0.0, 0.03]);
        let p = F4::splat(240_000.0);
        let m = Moments { mz: true, mx: false };
        let o = eval(&both, fz, alpha, gamma, p, F4::splat(20.0), m);
        let (fz, alpha, gamma) = (fz.to_array(), alpha.to_array(), gamma.to_array());
        for lane in 0..4 {
            let t = if lane < 2 { &front } else { &rear };
            let one = t.eval_with_moments(fz[lane], alpha[lane], gamma[lane], 240_000.0, 20.0);
            let (fy, mz) = (one.lateral.fy_n, one.mz_nm);
            assert_eq!(o.fy_n.to_array()[lane], fy, "lane {lane}");
            assert_eq!(o.mz_nm.to_array()[lane], mz, "lane {lane}");
        }
    }
}
