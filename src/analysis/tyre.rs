//! A tyre as engineers look at it: F_y, M_x and M_z over a product of loads, slip angles,
//! inclinations and pressures, and the key numbers at each load (cornering stiffness,
//! peak friction). Signs are the file's, ISO-W.

use crate::model::tir::Lateral;
use serde::Serialize;

/// What to evaluate: every combination of the four lists (SI except where named).
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Vertical loads (N).
    pub fz_n: Vec<f64>,
    /// Slip angles (deg).
    pub slip_deg: Vec<f64>,
    /// Inclination angles (deg).
    pub camber_deg: Vec<f64>,
    /// Inflation pressures (kPa).
    pub pressure_kpa: Vec<f64>,
}

/// One evaluated point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// Vertical load (N).
    pub fz_n: f64,
    /// Slip angle (deg).
    pub slip_deg: f64,
    /// Inclination angle (deg).
    pub camber_deg: f64,
    /// Inflation pressure (kPa).
    pub pressure_kpa: f64,
    /// Lateral force (N).
    pub fy_n: f64,
    /// Overturning moment (N·m).
    pub mx_nm: f64,
    /// Aligning moment (N·m).
    pub mz_nm: f64,
    /// True if an input was outside the file's ranges (and was saturated).
    pub outside_range: bool,
}

/// The key numbers of the tyre at one load, zero inclination and the first pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AtLoad {
    /// Vertical load (N).
    pub fz_n: f64,
    /// Cornering stiffness K_yα (N/deg), ISO-W sign.
    pub cornering_stiffness_n_per_deg: f64,
    /// The friction coefficient μ_y of the formula (D_y/F_z).
    pub mu_y: f64,
    /// The largest |F_y|/F_z over the slip angles asked for.
    pub peak_fy_over_fz: f64,
}

/// A tyre evaluated over a grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TyreView {
    /// The file, as given.
    pub file: String,
    /// Its Magic Formula version (52, 61 or 62).
    pub fittyp: u32,
    /// Nominal load FNOMIN (N).
    pub fnomin_n: f64,
    /// Nominal pressure NOMPRES (kPa).
    pub nompres_kpa: f64,
    /// The forward speed of the evaluation (m/s): the file's LONGVL.
    pub speed_m_s: f64,
    /// Every point, loads outermost, then slip, inclination and pressure.
    pub points: Vec<Point>,
    /// The key numbers at each load.
    pub loads: Vec<AtLoad>,
    /// How many points had an input outside the file's ranges.
    pub outside_range: usize,
    /// The file's slip-angle range [ALPMIN, ALPMAX] (deg), where it gives one.
    pub slip_range_deg: Option<[f64; 2]>,
}

/// Evaluates `tyre` (read from `file`) over `grid` at `speed_m_s`.
pub fn view(file: &str, tyre: &Lateral, grid: &Grid, speed_m_s: f64) -> TyreView {
    let mut points = Vec::new();
    for &fz_n in &grid.fz_n {
        for &slip_deg in &grid.slip_deg {
            for &camber_deg in &grid.camber_deg {
                for &pressure_kpa in &grid.pressure_kpa {
                    let o = tyre.eval_with_moments(
                        fz_n,
                        slip_deg.to_radians(),
                        camber_deg.to_radians(),
                        pressure_kpa * 1e3,
                        speed_m_s,
                    );
                    let (fy_n, outside_range) = (o.lateral.fy_n, o.lateral.outside);
                    points.push(Point {
                        fz_n,
                        slip_deg,
                        camber_deg,
                        pressure_kpa,
                        fy_n,
                        mx_nm: o.mx_nm,
                        mz_nm: o.mz_nm,
                        outside_range,
                    });
                }
            }
        }
    }
    let p_pa = grid.pressure_kpa.first().map_or(tyre.nompres_pa, |p| p * 1e3);
    let loads = grid
        .fz_n
        .iter()
        .map(|&fz_n| {
            let at_zero = tyre.eval(fz_n, 0.0, 0.0, p_pa);
            let peak = grid
                .slip_deg
                .iter()
                .map(|a| tyre.eval(fz_n, a.to_radians(), 0.0, p_pa).fy_n.abs() / fz_n)
                .fold(0.0, f64::max);
            AtLoad {
                fz_n,
                cornering_stiffness_n_per_deg: at_zero.kya_n_per_rad.to_radians(),
                mu_y: at_zero.mu_y,
                peak_fy_over_fz: if fz_n > 0.0 { peak } else { 0.0 },
            }
        })
        .collect();
    let outside_range = points.iter().filter(|p| p.outside_range).count();
    let fittyp = match tyre.version {
        crate::model::tir::Version::Mf52 => 52,
        crate::model::tir::Version::Mf61 => 61,
        crate::model::tir::Version::Mf62 => 62,
    };
    TyreView {
        file: file.to_string(),
        fittyp,
        fnomin_n: tyre.fnomin_n,
        nompres_kpa: tyre.nompres_pa * 1e-3,
        speed_m_s,
        points,
        loads,
        outside_range,
        slip_range_deg: {
            let r = tyre.limits.alpha_rad;
            (r.min.is_finite() && r.max.is_finite()).then(|| [r.min.to_degrees(), r.max.to_degrees()])
        },
    }
}

/// The key numbers as a table.
pub fn table(v: &TyreView) -> String {
    let pressure = match v.fittyp {
        52 => "no pressure terms".to_string(),
        _ => format!("NOMPRES {} kPa", v.nompres_kpa),
    };
    let mut s = format!(
        "tyre {}: MF {}.{}, FNOMIN {} N, {pressure} (ISO-W signs)\n",
        v.file,
        v.fittyp / 10,
        v.fittyp % 10,
        v.fnomin_n,
    );
    s.push_str("      Fz (N)   K_ya (N/deg)     mu_y   peak |Fy|/Fz\n");
    for l in &v.loads {
        s.push_str(&format!(
            "{:>12.0} {:>14.1} {:>8.3} {:>14.3}\n",
            l.fz_n, l.cornering_stiffness_n_per_deg, l.mu_y, l.peak_fy_over_fz
        ));
    }
    s.push_str(&format!("{} points evaluated", v.points.len()));
    if v.outside_range > 0 {
        s.push_str(&format!(", {} with an input outside the file's ranges (saturated)", v.outside_range));
    }
    s.push('\n');
    s
}
