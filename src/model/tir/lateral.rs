//! The MF 6.1 / 6.2 steady-state pure-slip lateral force F_y0(α, F_z, γ, p), as MFeval's
//! `Solver.calculateFy0` evaluates it in `useMode` 111 (Pacejka 2012, eqs. 4.E19–4.E30):
//!
//! - F_z0' = LFZO·FNOMIN, df_z = (F_z − F_z0')/F_z0', dp_i = (p − NOMPRES)/NOMPRES;
//! - K_yα = PKY1·F_z0'·(1 + PPY1·dp_i)·(1 − PKY3·|γ|)·
//!   sin(PKY4·atan((F_z/F_z0') / ((PKY2 + PKY5·γ²)(1 + PPY2·dp_i))))·LKY        (4.E25)
//! - K_yγ0 = F_z·(PKY6 + PKY7·df_z)(1 + PPY5·dp_i)·LKYC                       (4.E30)
//! - S_Vyγ = F_z·(PVY3 + PVY4·df_z)·γ·LKYC·LMUY',  S_Vy = F_z·(PVY1 + PVY2·df_z)·LVY·LMUY' + S_Vyγ
//! - S_Hy = (PHY1 + PHY2·df_z)·LHY + (K_yγ0·γ − S_Vyγ)/(K_yα + ε·sgn K_yα)     (4.E27)
//! - α_y = α + S_Hy, C_y = PCY1·LCY,
//!   μ_y = (PDY1 + PDY2·df_z)(1 + PPY3·dp_i + PPY4·dp_i²)(1 − PDY3·γ²)·LMUY   (4.E23)
//! - D_y = μ_y·F_z, E_y = (PEY1 + PEY2·df_z)(1 + PEY5·γ² − (PEY3 + PEY4·γ)·sgn α_y)·LEY ≤ 1
//! - B_y = K_yα/(C_y·D_y + ε·sgn D_y)
//! - F_y0 = D_y·sin(C_y·atan(B_y·α_y − E_y·(B_y·α_y − atan(B_y·α_y)))) + S_Vy   (4.E19)
//!
//! with LMUY' = LMUY (MFeval's A_μ = 1, no slip-speed decay) and ε = 1e-6. Inputs outside
//! the file's ranges are saturated as MFeval's limit check does: α to [ALPMIN, ALPMAX],
//! γ to [CAMMIN, CAMMAX], p to [PRESMIN, PRESMAX], F_z to at most FZMAX (and at least 0).
//! A load below FZMIN is evaluated as it is. Every evaluation says whether an input was
//! outside a range.
//!
//! The moments, from the same solver:
//! - the aligning moment of pure side slip M_z0 = −t₀·F_y0(γ = 0) + M_zr0 (4.E31), the
//!   pneumatic trail t₀ (4.E33) with MFeval's D_t (paper A60) and B_t (paper A58), the
//!   residual torque M_zr0 (4.E36, 4.E45, 4.E47); with free rolling (κ = 0, F_x = 0) it is
//!   the whole aligning moment;
//! - the overturning moment M_x of Besselink's draft eq. (49), as MFeval evaluates it (a
//!   load below FZMIN is reduced by (F_z/FZMIN)²).

use super::read::{Problem, TirFile};
use super::{TirError, Version};

/// MFeval's guard against a zero denominator (its `epsilon`).
const EPSILON: f64 = 1e-6;

/// A range of the file, `[min, max]` (unbounded where the file gives no limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower limit.
    pub min: f64,
    /// Upper limit.
    pub max: f64,
}

impl Range {
    fn of(file: &TirFile, min: &str, max: &str) -> Range {
        Range {
            min: file.number(min).unwrap_or(f64::NEG_INFINITY),
            max: file.number(max).unwrap_or(f64::INFINITY),
        }
    }

    /// `x` saturated to the range, and whether it was outside.
    fn clamp(self, x: f64) -> (f64, bool) {
        let c = x.clamp(self.min, self.max);
        (c, c != x)
    }
}

/// The ranges a file's fit is valid in (SI: N, rad, Pa).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Vertical load (N): FZMIN, FZMAX.
    pub fz_n: Range,
    /// Slip angle (rad): ALPMIN, ALPMAX.
    pub alpha_rad: Range,
    /// Inclination angle (rad): CAMMIN, CAMMAX.
    pub gamma_rad: Range,
    /// Inflation pressure (Pa): PRESMIN, PRESMAX.
    pub p_pa: Range,
}

/// The lateral coefficients of one tyre (MF 6.1 / 6.2), ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct Lateral {
    /// The file's Magic Formula version.
    pub version: Version,
    /// Nominal load F_z0 (N): FNOMIN.
    pub fnomin_n: f64,
    /// Nominal pressure (Pa): NOMPRES.
    pub nompres_pa: f64,
    /// Inflation pressure of the file (Pa): INFLPRES, or NOMPRES if it has none.
    pub inflpres_pa: f64,
    /// The fit's ranges.
    pub limits: Limits,
    /// The coefficients, by [`KEYS`] order.
    c: [f64; KEYS.len()],
    /// The scaling coefficients, by [`SCALING`] order.
    s: [f64; SCALING.len()],
    /// The aligning coefficients, by [`ALIGNING`] order.
    z: [f64; ALIGNING.len()],
    /// The overturning coefficients, by [`OVERTURNING`] order.
    x: [f64; OVERTURNING.len()],
    /// Free tyre radius R₀ (m): UNLOADED_RADIUS.
    pub r0_m: f64,
    /// The speed the file was measured at (m/s): LONGVL, if the file gives it.
    pub longvl_m_s: Option<f64>,
}

/// The lateral coefficients the formula needs: a file without one is refused.
pub const KEYS: [&str; 27] = [
    "PCY1", "PDY1", "PDY2", "PDY3", "PEY1", "PEY2", "PEY3", "PEY4", "PEY5", "PKY1", "PKY2", "PKY3", "PKY4",
    "PKY5", "PKY6", "PKY7", "PHY1", "PHY2", "PVY1", "PVY2", "PVY3", "PVY4", "PPY1", "PPY2", "PPY3", "PPY4",
    "PPY5",
];

/// The scaling coefficients it reads: 1 where a file has none (MF-Tyre's default).
pub const SCALING: [&str; 13] =
    ["LFZO", "LCY", "LEY", "LKY", "LHY", "LVY", "LKYC", "LMUY", "LTR", "LRES", "LKZC", "LVMX", "LMX"];

/// The aligning coefficients the aligning moment needs.
pub const ALIGNING: [&str; 29] = [
    "QBZ1", "QBZ2", "QBZ3", "QBZ4", "QBZ5", "QBZ9", "QBZ10", "QCZ1", "QDZ1", "QDZ2", "QDZ3", "QDZ4", "QDZ6",
    "QDZ7", "QDZ8", "QDZ9", "QDZ10", "QDZ11", "QEZ1", "QEZ2", "QEZ3", "QEZ4", "QEZ5", "QHZ1", "QHZ2", "QHZ3",
    "QHZ4", "PPZ1", "PPZ2",
];

/// The overturning coefficients the overturning moment needs.
pub const OVERTURNING: [&str; 15] = [
    "QSX1", "QSX2", "QSX3", "QSX4", "QSX5", "QSX6", "QSX7", "QSX8", "QSX9", "QSX10", "QSX11", "QSX12",
    "QSX13", "QSX14", "PPMX1",
];

/// One evaluation of the lateral force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralForce {
    /// F_y0 (N), ISO-W.
    pub fy_n: f64,
    /// The friction coefficient μ_y (D_y/F_z).
    pub mu_y: f64,
    /// The cornering stiffness K_yα (N/rad) at this load, camber and pressure.
    pub kya_n_per_rad: f64,
    /// True if an input was outside the file's ranges (and was saturated, where MFeval
    /// saturates it).
    pub outside: bool,
}

fn sign(x: f64) -> f64 {
    if x < 0.0 {
        -1.0
    } else {
        1.0
    }
}

impl Lateral {
    /// The lateral model of `file`: every missing or unusable key is reported together.
    pub fn of(file: &TirFile) -> Result<Lateral, TirError> {
        let mut problems = Vec::new();
        let mut need = |key: &str, section: &str| {
            file.number(key).unwrap_or_else(|| {
                let message = match file.entries.get(key) {
                    Some(_) => "must be a number".to_string(),
                    None => format!("is missing: the lateral force needs it (in [{section}])"),
                };
                problems.push(Problem { line: file.line(key), key: key.to_string(), message });
                f64::NAN
            })
        };
        let fittyp = need("FITTYP", "MODEL");
        let fnomin_n = need("FNOMIN", "VERTICAL");
        let nompres_pa = need("NOMPRES", "OPERATING_CONDITIONS");
        let c = KEYS.map(|k| need(k, "LATERAL_COEFFICIENTS"));
        let z = ALIGNING.map(|k| need(k, "ALIGNING_COEFFICIENTS"));
        let x = OVERTURNING.map(|k| need(k, "OVERTURNING_COEFFICIENTS"));
        let r0_m = need("UNLOADED_RADIUS", "DIMENSION");
        let version = Version::of_fittyp(fittyp);
        if version.is_none() && fittyp.is_finite() {
            problems.push(Problem {
                line: file.line("FITTYP"),
                key: "FITTYP".into(),
                message: format!("{fittyp}: this reader evaluates MF 6.1 (61) and MF 6.2 (62)"),
            });
        }
        for (key, positive) in [("FNOMIN", fnomin_n), ("NOMPRES", nompres_pa), ("UNLOADED_RADIUS", r0_m)] {
            if positive.is_finite() && positive <= 0.0 {
                problems.push(Problem {
                    line: file.line(key),
                    key: key.into(),
                    message: format!("{positive} must be above zero"),
                });
            }
        }
        if !problems.is_empty() {
            return Err(TirError { problems });
        }
        Ok(Lateral {
            version: version.expect("checked"),
            fnomin_n,
            nompres_pa,
            inflpres_pa: file.number("INFLPRES").unwrap_or(nompres_pa),
            limits: Limits {
                fz_n: Range::of(file, "FZMIN", "FZMAX"),
                alpha_rad: Range::of(file, "ALPMIN", "ALPMAX"),
                gamma_rad: Range::of(file, "CAMMIN", "CAMMAX"),
                p_pa: Range::of(file, "PRESMIN", "PRESMAX"),
            },
            c,
            s: SCALING.map(|k| file.number(k).unwrap_or(1.0)),
            z,
            x,
            r0_m,
            longvl_m_s: file.number("LONGVL"),
        })
    }

    /// The inputs saturated to the file's ranges, and whether any was outside:
    /// (F_z, α, γ, p).
    fn limited(&self, fz_n: f64, alpha_rad: f64, gamma_rad: f64, p_pa: f64) -> ([f64; 4], bool) {
        let l = &self.limits;
        let (alpha, a_out) = l.alpha_rad.clamp(alpha_rad);
        let (gamma, g_out) = l.gamma_rad.clamp(gamma_rad);
        let (p, p_out) = l.p_pa.clamp(p_pa);
        let fz = fz_n.max(0.0).min(l.fz_n.max);
        let outside = a_out || g_out || p_out || fz_n > l.fz_n.max || fz_n < l.fz_n.min;
        ([fz, alpha, gamma, p], outside)
    }

    /// F_y0 at load `fz_n` (N), slip angle `alpha_rad`, inclination `gamma_rad` and
    /// pressure `p_pa` (Pa).
    pub fn eval(&self, fz_n: f64, alpha_rad: f64, gamma_rad: f64, p_pa: f64) -> LateralForce {
        let ([fz, alpha, gamma, p], outside) = self.limited(fz_n, alpha_rad, gamma_rad, p_pa);
        self.fy0(fz, alpha, gamma, p).force(fz, outside)
    }

    /// F_y0 and the moments at load `fz_n` (N), slip angle `alpha_rad`, inclination
    /// `gamma_rad`, pressure `p_pa` (Pa) and forward speed `vx_m_s` (m/s, > 0).
    pub fn eval_with_moments(
        &self,
        fz_n: f64,
        alpha_rad: f64,
        gamma_rad: f64,
        p_pa: f64,
        vx_m_s: f64,
    ) -> TyreOutput {
        let ([fz, alpha, gamma, p], outside) = self.limited(fz_n, alpha_rad, gamma_rad, p_pa);
        let f = self.fy0(fz, alpha, gamma, p);
        TyreOutput {
            lateral: f.force(fz, outside),
            mx_nm: self.mx(fz, gamma, &f),
            mz_nm: self.mz0(fz, alpha, gamma, p, vx_m_s, &f),
        }
    }

    /// Eqs. 4.E19–4.E30 at saturated inputs.
    fn fy0(&self, fz: f64, alpha: f64, gamma: f64, p: f64) -> Fy0 {
        let [pcy1, pdy1, pdy2, pdy3, pey1, pey2, pey3, pey4, pey5, pky1, pky2, pky3, pky4, pky5, pky6, pky7, phy1, phy2, pvy1, pvy2, pvy3, pvy4, ppy1, ppy2, ppy3, ppy4, ppy5] =
            self.c;
        let [lfzo, lcy, ley, lky, lhy, lvy, lkyc, lmuy, ..] = self.s;
        let fz0 = lfzo * self.fnomin_n;
        let dfz = (fz - fz0) / fz0;
        let dpi = (p - self.nompres_pa) / self.nompres_pa;
        let kya = pky1
            * fz0
            * (1.0 + ppy1 * dpi)
            * (1.0 - pky3 * gamma.abs())
            * (pky4 * ((fz / fz0) / ((pky2 + pky5 * gamma * gamma) * (1.0 + ppy2 * dpi))).atan()).sin()
            * lky;
        let svyg = fz * (pvy3 + pvy4 * dfz) * gamma * lkyc * lmuy;
        let kyg0 = fz * (pky6 + pky7 * dfz) * (1.0 + ppy5 * dpi) * lkyc;
        let shy = (phy1 + phy2 * dfz) * lhy + (kyg0 * gamma - svyg) / (kya + EPSILON * sign(kya));
        let svy = fz * (pvy1 + pvy2 * dfz) * lvy * lmuy + svyg;
        let alpha_y = alpha + shy;
        let cy = pcy1 * lcy;
        let mu_y =
            (pdy1 + pdy2 * dfz) * (1.0 + ppy3 * dpi + ppy4 * dpi * dpi) * (1.0 - pdy3 * gamma * gamma) * lmuy;
        let dy = mu_y * fz;
        let ey = ((pey1 + pey2 * dfz)
            * (1.0 + pey5 * gamma * gamma - (pey3 + pey4 * gamma) * sign(alpha_y))
            * ley)
            .min(1.0);
        let by = kya / (cy * dy + EPSILON * sign(dy));
        let bx = by * alpha_y;
        let fy_n = dy * (cy * (bx - ey * (bx - bx.atan())).atan()).sin() + svy;
        Fy0 { fy_n, mu_y, kya, shy, svy, by, cy, dfz, dpi }
    }

    /// The aligning moment of pure side slip, MFeval's `calculateMz0` (4.E31–4.E47).
    fn mz0(&self, fz: f64, alpha: f64, gamma: f64, p: f64, vx_m_s: f64, f: &Fy0) -> f64 {
        let [qbz1, qbz2, qbz3, qbz4, qbz5, qbz9, qbz10, qcz1, qdz1, qdz2, qdz3, qdz4, qdz6, qdz7, qdz8, qdz9, qdz10, qdz11, qez1, qez2, qez3, qez4, qez5, qhz1, qhz2, qhz3, qhz4, ppz1, ppz2] =
            self.z;
        let [lfzo, _, _, lky, _, _, _, lmuy, ltr, lres, lkzc, ..] = self.s;
        let (dfz, dpi, r0) = (f.dfz, f.dpi, self.r0_m);
        let fz0 = lfzo * self.fnomin_n;
        // MFeval evaluates the moment at a load of at least FZMIN (its `Fz_lowLimit`).
        let fz_m = if fz > 0.0 { fz.max(self.limits.fz_n.min) } else { 0.0 };
        // cos α' = V_cx / V_c' with V_sy = tan α · V_cx and MFeval's ε_v = 1e-6 (4.E6).
        let vc = vx_m_s * (1.0 + alpha.tan().powi(2)).sqrt();
        let cos_alpha_prime = vx_m_s / (vc + EPSILON);
        let sht = qhz1 + qhz2 * dfz + (qhz3 + qhz4 * dfz) * gamma;
        let kya_prime = f.kya + EPSILON * sign(f.kya);
        let alpha_r = alpha + f.shy + f.svy / kya_prime;
        let alpha_t = alpha + sht;
        let dt = (qdz1 + qdz2 * dfz)
            * (1.0 - ppz1 * dpi)
            * (1.0 + qdz3 * gamma + qdz4 * gamma * gamma)
            * fz_m
            * (r0 / fz0)
            * ltr;
        let bt =
            (qbz1 + qbz2 * dfz + qbz3 * dfz * dfz) * (1.0 + qbz4 * gamma + qbz5 * gamma.abs()) * lky / lmuy;
        let ct = qcz1;
        let et = ((qez1 + qez2 * dfz + qez3 * dfz * dfz)
            * (1.0 + (qez4 + qez5 * gamma) * std::f64::consts::FRAC_2_PI * (bt * ct * alpha_t).atan()))
        .min(1.0);
        let bta = bt * alpha_t;
        let t0 = dt * (ct * (bta - et * (bta - bta.atan())).atan()).cos() * cos_alpha_prime;
        let fy0_flat = self.fy0(fz, alpha, 0.0, p).fy_n;
        let mz0_prime = -t0 * fy0_flat;
        let dr = fz_m
            * r0
            * ((qdz6 + qdz7 * dfz) * lres
                + ((qdz8 + qdz9 * dfz) * (1.0 + ppz2 * dpi) + (qdz10 + qdz11 * dfz) * gamma.abs())
                    * gamma
                    * lkzc)
            * lmuy
            * alpha.cos();
        let br = qbz9 * lky / lmuy + qbz10 * f.by * f.cy;
        let mzr0 = dr * (br * alpha_r).atan().cos() * cos_alpha_prime;
        mz0_prime + mzr0
    }

    /// The overturning moment, MFeval's `calculateMx` (Besselink's draft eq. 49).
    fn mx(&self, fz: f64, gamma: f64, f: &Fy0) -> f64 {
        let [qsx1, qsx2, qsx3, qsx4, qsx5, qsx6, qsx7, qsx8, qsx9, qsx10, qsx11, qsx12, qsx13, qsx14, ppmx1] =
            self.x;
        let [.., lvmx, lmx] = self.s;
        let fz_min = self.limits.fz_n.min;
        let fz = if fz < fz_min { fz * (fz / fz_min).powi(2) } else { fz };
        let (fz0, r0, dpi, fy) = (self.fnomin_n, self.r0_m, f.dpi, f.fy_n);
        r0 * fz
            * lmx
            * (qsx1 * lvmx - qsx2 * gamma * (1.0 + ppmx1 * dpi) - qsx12 * gamma * gamma.abs()
                + qsx3 * fy / fz0
                + qsx4
                    * (qsx5 * (qsx6 * fz / fz0).powi(2).atan()).cos()
                    * (qsx7 * gamma + qsx8 * (qsx9 * fy / fz0).atan()).sin()
                + qsx10 * (qsx11 * fz / fz0).atan() * gamma)
            + r0 * fy * lmx * (qsx13 + qsx14 * gamma.abs())
    }
}

/// The intermediate values of one F_y0 evaluation that the moments read.
struct Fy0 {
    fy_n: f64,
    mu_y: f64,
    kya: f64,
    shy: f64,
    svy: f64,
    by: f64,
    cy: f64,
    dfz: f64,
    dpi: f64,
}

impl Fy0 {
    /// The force as reported at (saturated) load `fz`: no friction coefficient without load.
    fn force(&self, fz: f64, outside: bool) -> LateralForce {
        LateralForce {
            fy_n: self.fy_n,
            mu_y: if fz == 0.0 { 0.0 } else { self.mu_y },
            kya_n_per_rad: self.kya,
            outside,
        }
    }
}

/// The lateral force and the moments of one evaluation (ISO-W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreOutput {
    /// The lateral force and its friction coefficient and cornering stiffness.
    pub lateral: LateralForce,
    /// The overturning moment M_x (N·m).
    pub mx_nm: f64,
    /// The aligning moment M_z (N·m), pure side slip.
    pub mz_nm: f64,
}
