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

/// Pure longitudinal slip, F_x0 (4.E9–4.E18), with MFeval's E_x ≤ 1 and LMUX' = LMUX
/// (A_μ = 1, as for the lateral force).
#[inline(always)]
fn fx0<L: Lanes>(co: &Coefs, fz: L, kappa: L, gamma: L, dfz: L, dpi: L) -> L {
    let [pcx1, pdx1, pdx2, pdx3, pex1, pex2, pex3, pex4, pkx1, pkx2, pkx3, phx1, phx2, pvx1, pvx2, ppx1, ppx2, ppx3, ppx4] =
        ks::<L, 19>(&co.lx);
    let [lcx, lmux, lex, lkx, lhx, lvx, ..] = ks::<L, 9>(&co.sx);
    let (one, eps) = (L::splat(1.0), L::splat(EPSILON));
    let cx = pcx1 * lcx;
    let mux =
        (pdx1 + pdx2 * dfz) * (one + ppx3 * dpi + ppx4 * dpi * dpi) * (one - pdx3 * gamma * gamma) * lmux;
    let dx = mux * fz;
    let kxk = fz * (pkx1 + pkx2 * dfz) * lanes::exp(pkx3 * dfz) * (one + ppx1 * dpi + ppx2 * dpi * dpi) * lkx;
    let bx = kxk / (cx * dx + eps * sign(dx));
    let shx = (phx1 + phx2 * dfz) * lhx;
    let svx = fz * (pvx1 + pvx2 * dfz) * lvx * lmux;
    let kappa_x = kappa + shx;
    let ex = ((pex1 + pex2 * dfz + pex3 * dfz * dfz) * (one - pex4 * sign(kappa_x)) * lex).min(one);
    let b = bx * kappa_x;
    dx * sin(cx * lanes::atan(b - ex * (b - lanes::atan(b))), co.folded_x) + svx
}

/// cos(C·atan(B·x − E·(B·x − atan(B·x)))): the form of every combined-slip weight.
#[inline(always)]
fn weight<L: Lanes>(c: L, b: L, e: L, x: L, folded: bool) -> L {
    let bx = b * x;
    cos_bounded(c * lanes::atan(bx - e * (bx - lanes::atan(bx))), folded)
}

/// G_xα (4.E51–4.E57), G_yκ (4.E59–4.E65) and S_Vyκ (4.E66–4.E67), each E ≤ 1.
#[inline(always)]
fn weights<L: Lanes>(co: &Coefs, fz: L, kappa: L, alpha: L, gamma: L, dfz: L, mu_y: L) -> (L, L, L) {
    let [rbx1, rbx2, rbx3, rcx1, rex1, rex2, rhx1, rby1, rby2, rby3, rby4, rcy1, rey1, rey2, rhy1, rhy2, rvy1, rvy2, rvy3, rvy4, rvy5, rvy6] =
        ks::<L, 22>(&co.cs);
    let [.., lxal, lyka, lvyka] = ks::<L, 9>(&co.sx);
    let (one, g2, folded) = (L::splat(1.0), gamma * gamma, co.folded_x);
    let exa = (rex1 + rex2 * dfz).min(one);
    let bxa = (rbx1 + rbx3 * g2) * cos_atan(rbx2 * kappa) * lxal;
    let gxa = weight(rcx1, bxa, exa, alpha + rhx1, folded) / weight(rcx1, bxa, exa, rhx1, folded);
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
