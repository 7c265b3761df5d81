//! The MF 5.2 / 6.1 / 6.2 steady-state pure-slip lateral force F_y0(α, F_z, γ, p), as MFeval's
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
//! with LMUY' = LMUY (MFeval's A_μ = 1, no slip-speed decay) and ε = 1e-6.
//!
//! MF 5.2 (FITTYP 6 or 21 as MFeval reads them, or 52; or a PAC2002 file without FITTYP)
//! is MFeval's FITTYP 6 branch: S_Hy = (PHY1 + PHY2·df_z)·LHY + PHY3·γ·LKYC, and the MF 6
//! terms a 5.2 file does not have are 0 (pressure, K_yγ0's PKY6/PKY7, PEY5, PKY5, QBZ10,
//! QDZ10/11, PPZ, QSX4–QSX14), with PKY4 = 2. The aligning and overturning moments are the
//! same equations (MFeval does not branch on the version there).
//!
//! Inputs outside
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

use super::lanes::{self, Coefs, Moments};
use super::read::{Problem, TirFile};
use super::{TirError, Version};
use crate::model::lanes::F4;

/// A range of the file, `[min, max]` (unbounded where the file gives no limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower limit.
    pub min: f64,
    /// Upper limit.
    pub max: f64,
}

impl Range {
    /// The range `[min, max]` of `file` (unbounded on a side it does not give); a problem
    /// where a limit is not a number or the two are the wrong way round.
    fn of(file: &TirFile, min: &str, max: &str, problems: &mut Vec<Problem>) -> Range {
        let mut limit = |key: &str, unbounded: f64| match file.entries.get(key) {
            None => unbounded,
            Some(e) => file.number(key).unwrap_or_else(|| {
                problems.push(Problem {
                    line: Some(e.line),
                    key: key.into(),
                    message: "must be a number".into(),
                });
                unbounded
            }),
        };
        let range = Range { min: limit(min, f64::NEG_INFINITY), max: limit(max, f64::INFINITY) };
        if range.min > range.max {
            problems.push(Problem {
                line: file.line(min),
                key: min.into(),
                message: format!(
                    "{} is above {max} = {} (SI units): the range is empty",
                    range.min, range.max
                ),
            });
        }
        range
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
    /// Longitudinal slip ratio (-): KPUMIN, KPUMAX.
    pub kappa: Range,
}

/// The lateral coefficients of one tyre (MF 5.2, 6.1, 6.2), ready to evaluate.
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
    /// The coefficients in every lane, ready for [`lanes::eval`].
    lanes: Coefs,
    /// The keys a combined-slip evaluation needs that the file lacks (none: it has them).
    pub combined_missing: Vec<String>,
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

/// The longitudinal coefficients of pure longitudinal slip, F_x0 (4.E9–4.E18).
pub const LONGITUDINAL: [&str; 19] = [
    "PCX1", "PDX1", "PDX2", "PDX3", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3", "PHX1", "PHX2",
    "PVX1", "PVX2", "PPX1", "PPX2", "PPX3", "PPX4",
];

/// The combined-slip coefficients: G_xα (4.E50–4.E57), G_yκ and S_Vyκ (4.E58–4.E67).
pub const COMBINED: [&str; 22] = [
    "RBX1", "RBX2", "RBX3", "RCX1", "REX1", "REX2", "RHX1", "RBY1", "RBY2", "RBY3", "RBY4", "RCY1", "REY1",
    "REY2", "RHY1", "RHY2", "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6",
];

/// The scaling coefficients of the longitudinal and combined forces: 1 where a file has none.
pub const SCALING_X: [&str; 9] = ["LCX", "LMUX", "LEX", "LKX", "LHX", "LVX", "LXAL", "LYKA", "LVYKA"];

/// The keys an MF 5.2 file may leave out, with the value MF 5.2 implies: the MF 6 terms
/// (pressure, the camber stiffness, PEY5, PKY5, the residual torque's camber squared, the
/// overturning moment beyond QSX1–QSX3) are 0, and PKY4 is the 2 of MF 5.2's
/// K_yα = PKY1·F_z0'·sin(2·atan(F_z/(PKY2·F_z0'))). NOMPRES only scales the pressure terms,
/// which are 0: 100 kPa where the file gives none.
fn mf52_default(key: &str) -> Option<f64> {
    match key {
        "PKY4" => Some(2.0),
        "NOMPRES" => Some(100_000.0),
        "PEY5" | "PKY5" | "PKY6" | "PKY7" | "PPY1" | "PPY2" | "PPY3" | "PPY4" | "PPY5" => Some(0.0),
        "QBZ10" | "QDZ10" | "QDZ11" | "PPZ1" | "PPZ2" | "PPMX1" => Some(0.0),
        "PPX1" | "PPX2" | "PPX3" | "PPX4" | "RBX3" | "RBY4" => Some(0.0),
        k if k.starts_with("QSX") => Some(0.0),
        _ => None,
    }
}

/// The Magic Formula version of `file`: its FITTYP, or MF 5.2 for a PAC2002 property file
/// that gives none; a problem where there is neither or FITTYP names another.
fn version_of(file: &TirFile, problems: &mut Vec<Problem>) -> Option<Version> {
    let problem = |message: String| Problem { line: file.line("FITTYP"), key: "FITTYP".into(), message };
    match (file.number("FITTYP"), file.entries.get("FITTYP")) {
        (Some(fittyp), _) => {
            let v = Version::of_fittyp(fittyp);
            if v.is_none() {
                problems.push(problem(format!(
                    "{fittyp}: this reader evaluates MF 5.2 (6, 21 or 52), MF 6.1 (61) and MF 6.2 (62)"
                )));
            }
            v
        }
        (None, Some(_)) => {
            problems.push(problem("must be a number".into()));
            None
        }
        (None, None)
            if file.text("PROPERTY_FILE_FORMAT").is_some_and(|f| f.eq_ignore_ascii_case("PAC2002")) =>
        {
            Some(Version::Mf52)
        }
        (None, None) => {
            problems.push(file.missing("FITTYP", "MODEL", "the lateral force"));
            None
        }
    }
}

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

impl Lateral {
    /// The lateral model of `file`: every missing or unusable key is reported together.
    pub fn of(file: &TirFile) -> Result<Lateral, TirError> {
        let mut problems = Vec::new();
        let version = version_of(file, &mut problems);
        let mf52 = version == Some(Version::Mf52);
        let mut need = |key: &str, section: &str| {
            if let (true, None, Some(default)) = (mf52, file.entries.get(key), mf52_default(key)) {
                return default;
            }
            file.number(key).unwrap_or_else(|| {
                problems.push(match file.entries.get(key) {
                    Some(e) => Problem {
                        line: Some(e.line),
                        key: key.to_string(),
                        message: "must be a number".into(),
                    },
                    None => file.missing(key, section, "the lateral force"),
                });
                f64::NAN
            })
        };
        let fnomin_n = need("FNOMIN", "VERTICAL");
        let nompres_pa = need("NOMPRES", "OPERATING_CONDITIONS");
        let c = KEYS.map(|k| need(k, "LATERAL_COEFFICIENTS"));
        let phy3 = if mf52 { need("PHY3", "LATERAL_COEFFICIENTS") } else { 0.0 };
        let z = ALIGNING.map(|k| need(k, "ALIGNING_COEFFICIENTS"));
        let x = OVERTURNING.map(|k| need(k, "OVERTURNING_COEFFICIENTS"));
        let r0_m = need("UNLOADED_RADIUS", "DIMENSION");
        for (key, positive) in [("FNOMIN", fnomin_n), ("NOMPRES", nompres_pa), ("UNLOADED_RADIUS", r0_m)] {
            if positive.is_finite() && positive <= 0.0 {
                problems.push(Problem {
                    line: file.line(key),
                    key: key.into(),
                    message: format!("{positive} must be above zero"),
                });
            }
        }
        let mut optional =
            |key: &str, absent: Option<f64>, missing: &mut Vec<String>| match file.entries.get(key) {
                // 0 keeps the lanes comparable; `combined_missing` says they are not usable.
                None => absent.unwrap_or_else(|| {
                    missing.push(key.to_string());
                    0.0
                }),
                Some(e) => file.number(key).unwrap_or_else(|| {
                    problems.push(Problem {
                        line: Some(e.line),
                        key: key.into(),
                        message: "must be a number".into(),
                    });
                    f64::NAN
                }),
            };
        let mut combined_missing = Vec::new();
        let scaling = SCALING.map(|k| optional(k, Some(1.0), &mut combined_missing));
        let scaling_x = SCALING_X.map(|k| optional(k, Some(1.0), &mut combined_missing));
        let default = |k: &str| if mf52 { mf52_default(k) } else { None };
        let lx = LONGITUDINAL.map(|k| optional(k, default(k), &mut combined_missing));
        let cs = COMBINED.map(|k| optional(k, default(k), &mut combined_missing));
        let limits = Limits {
            fz_n: Range::of(file, "FZMIN", "FZMAX", &mut problems),
            alpha_rad: Range::of(file, "ALPMIN", "ALPMAX", &mut problems),
            gamma_rad: Range::of(file, "CAMMIN", "CAMMAX", &mut problems),
            p_pa: Range::of(file, "PRESMIN", "PRESMAX", &mut problems),
            kappa: Range::of(file, "KPUMIN", "KPUMAX", &mut problems),
        };
        if !problems.is_empty() {
            return Err(TirError { problems });
        }
        let splat = |v: f64| [v; 4];
        let range = |r: Range| [splat(r.min), splat(r.max)];
        let lanes = Coefs {
            c: c.map(splat),
            s: scaling.map(splat),
            z: z.map(splat),
            x: x.map(splat),
            lx: lx.map(splat),
            cs: cs.map(splat),
            sx: scaling_x.map(splat),
            fnomin: splat(fnomin_n),
            nompres: splat(nompres_pa),
            r0: splat(r0_m),
            // Below zero is outside, and a load is never taken below it.
            fz: [splat(limits.fz_n.min), splat(limits.fz_n.max)],
            alpha: range(limits.alpha_rad),
            gamma: range(limits.gamma_rad),
            p: range(limits.p_pa),
            kappa: range(limits.kappa),
            phy3: splat(phy3),
            mf52: splat(if mf52 { 1.0 } else { 0.0 }),
            folded: false,
            alpha_bounded: false,
            folded_x: false,
            combined: combined_missing.is_empty(),
        }
        .checked();
        Ok(Lateral {
            version: version.expect("checked"),
            fnomin_n,
            nompres_pa,
            inflpres_pa: file.number("INFLPRES").unwrap_or(nompres_pa),
            limits,
            lanes,
            combined_missing,
            r0_m,
            longvl_m_s: file.number("LONGVL"),
        })
    }

    /// The same tyre with its scaling coefficients multiplied by `factors` (in [`SCALING`]
    /// order): MF-Tyre's user scaling on top of the file's own (all 1: the file as it is).
    pub fn scaled(&self, factors: &[f64; SCALING.len()]) -> Lateral {
        let mut t = self.clone();
        t.lanes.scale(factors);
        t
    }

    /// The coefficients in every lane, for a vehicle's four wheels ([`Coefs::axles`]).
    pub fn lanes(&self) -> &Coefs {
        &self.lanes
    }

    /// Whether an evaluation at these inputs is outside the file's ranges (F_z in N, α
    /// and γ in rad, p in Pa).
    pub fn outside(&self, fz_n: f64, alpha_rad: f64, gamma_rad: f64, p_pa: f64) -> bool {
        let l = &self.limits;
        let out = |x: f64, r: Range| x < r.min || x > r.max;
        out(alpha_rad, l.alpha_rad) || out(gamma_rad, l.gamma_rad) || out(p_pa, l.p_pa) || out(fz_n, l.fz_n)
    }

    /// One evaluation: lane 0 of [`lanes::eval`].
    fn one(&self, inputs: [f64; 5], moments: Moments) -> lanes::Out<F4> {
        let [fz, alpha, gamma, p, vx] = inputs.map(F4::splat);
        lanes::eval(&self.lanes, fz, alpha, gamma, p, vx, moments)
    }

    /// F_y0 at load `fz_n` (N), slip angle `alpha_rad`, inclination `gamma_rad` and
    /// pressure `p_pa` (Pa).
    pub fn eval(&self, fz_n: f64, alpha_rad: f64, gamma_rad: f64, p_pa: f64) -> LateralForce {
        let o = self.one([fz_n, alpha_rad, gamma_rad, p_pa, 1.0], Moments { mz: false, mx: false });
        force(&o)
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
        let o = self.one([fz_n, alpha_rad, gamma_rad, p_pa, vx_m_s], Moments { mz: true, mx: true });
        TyreOutput { lateral: force(&o), mx_nm: o.mx_nm.to_array()[0], mz_nm: o.mz_nm.to_array()[0] }
    }
}

/// The forces of one evaluation in combined slip (ISO-W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CombinedForce {
    /// The longitudinal force F_x (N), positive driving.
    pub fx_n: f64,
    /// The lateral force F_y (N).
    pub fy_n: f64,
    /// True if an input was outside the file's ranges (and was saturated).
    pub outside: bool,
}

impl Lateral {
    /// F_x and F_y in combined slip at load `fz_n` (N), slip ratio `kappa`, slip angle
    /// `alpha_rad`, inclination `gamma_rad` and pressure `p_pa` (Pa): lane 0 of
    /// [`lanes::combined`]. `None` where the file lacks coefficients it needs
    /// ([`Lateral::combined_missing`]).
    pub fn eval_combined(
        &self,
        fz_n: f64,
        kappa: f64,
        alpha_rad: f64,
        gamma_rad: f64,
        p_pa: f64,
    ) -> Option<CombinedForce> {
        if !self.combined_missing.is_empty() {
            return None;
        }
        let [fz, kappa, alpha, gamma, p] = [fz_n, kappa, alpha_rad, gamma_rad, p_pa].map(F4::splat);
        let o = lanes::combined(&self.lanes, fz, kappa, alpha, gamma, p);
        let lane0 = |x: F4| x.to_array()[0];
        Some(CombinedForce { fx_n: lane0(o.fx_n), fy_n: lane0(o.fy_n), outside: lane0(o.outside) != 0.0 })
    }
}

/// A wheel's forces for a demanded longitudinal force (ISO-W).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DemandedForce {
    /// The slip ratio found.
    pub kappa: f64,
    /// F_x (N): the demand, or the limit on the demand's side where it is beyond.
    pub fx_n: f64,
    /// F_y (N) in combined slip.
    pub fy_n: f64,
}

impl Lateral {
    /// The slip ratio at which the tyre gives `demand_n` (N, negative braking) at load
    /// `fz_n`, slip angle `alpha_rad`, inclination `gamma_rad` and pressure `p_pa`, and
    /// its forces there: lane 0 of [`lanes::demanded`]. `None` without combined slip.
    pub fn demanded(
        &self,
        fz_n: f64,
        demand_n: f64,
        alpha_rad: f64,
        gamma_rad: f64,
        p_pa: f64,
    ) -> Option<DemandedForce> {
        if !self.combined_missing.is_empty() {
            return None;
        }
        let [fz, demand, alpha, gamma, p] = [fz_n, demand_n, alpha_rad, gamma_rad, p_pa].map(F4::splat);
        let o = lanes::demanded(&self.lanes, fz, demand, alpha, gamma, p);
        let lane0 = |x: F4| x.to_array()[0];
        Some(DemandedForce { kappa: lane0(o.kappa), fx_n: lane0(o.fx_n), fy_n: lane0(o.fy_n) })
    }
}

/// Lane 0 of `o` as a [`LateralForce`].
fn force(o: &lanes::Out<F4>) -> LateralForce {
    LateralForce {
        fy_n: o.fy_n.to_array()[0],
        mu_y: o.mu_y.to_array()[0],
        kya_n_per_rad: o.kya_n_per_rad.to_array()[0],
        outside: o.outside.to_array()[0] != 0.0,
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
