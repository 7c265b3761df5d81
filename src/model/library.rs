//! Named vehicles: the paper's sedan (the default), the same sedan on a real tyre (MFeval's MF 6.1
//! example file), and the three parameter sets that the
//! CommonRoad vehicle models publish from US DOT vehicle-dynamics data (their
//! `parameters_vehicle1..3`: a Ford Escort, a BMW 320i and a VW Vanagon), converted from
//! US units here with exact factors.
//!
//! Mapping (CommonRoad → rollsweep): m_s → sprung mass; m_uf, m_ur (whole axle) → half each
//! per wheel; a, b → CG to axles; I_Φs, I_ys, I_z → roll, pitch, yaw inertia; K_sf, K_sr,
//! K_sdf, K_sdr (per corner in their multi-body model) → springs and dampers; T_f, T_r →
//! twice the half tracks; −K_tsf, −K_tsr (their restoring "auxiliary torsion roll
//! stiffness", negative by convention) → anti-roll bars; K_zt → tyre vertical stiffness;
//! h_s (sprung CG above ground, their roll axes being on the ground) → h; h_raf, h_rar
//! (zero in all three sets) → roll-centre heights; R_w → wheel-centre height.
//!
//! Not used: their tyre is the 2002 Magic Formula (Pacejka coefficients p_*, r_*), which
//! this model does not implement; the 1987 tyre is kept, with `friction_scale` set so
//! that its peak friction at the vehicle's static front load equals their μ_y = p_dy1 =
//! 1.0489. Their body length and width (l, w) are the outline for cone strikes. Unused:
//! steering and longitudinal limits, the compliant
//! pin joint (K_ras, K_rad), camber kinematics (D, E), unsprung roll inertias, I_xz,
//! lateral compliance K_lt, wheel inertia and torque split, and their total h_cg (ours is
//! derived from the masses and heights).

use super::params::VehicleParams;
use super::tir::TyreFile;
use super::tyre::MagicFormula;

/// A resolved vehicle and the name it goes by in outputs: a library name, or a vehicle
/// file's path as written.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NamedVehicle {
    /// Library name, or the file path as written.
    pub name: String,
    /// Its parameters.
    pub params: VehicleParams,
}

/// Exact unit factors: 1 lbf = 4.448 221 615 260 5 N, 1 ft = 0.3048 m. (CommonRoad's own
/// conversion of spring rates uses 0.453 592 37 kg × 9.81 per lbf, 0.034 % higher.)
pub mod us {
    /// Newtons per pound-force.
    pub const LBF_N: f64 = 4.448_221_615_260_5;
    /// Metres per foot.
    pub const FT_M: f64 = 0.3048;

    /// slug (lbf·s²/ft) → kg.
    pub fn slug_to_kg(x: f64) -> f64 {
        x * LBF_N / FT_M
    }
    /// ft → m.
    pub fn ft_to_m(x: f64) -> f64 {
        x * FT_M
    }
    /// lbf/ft → N/m.
    pub fn lbf_per_ft_to_n_per_m(x: f64) -> f64 {
        x * LBF_N / FT_M
    }
    /// lbf·s/ft → N·s/m.
    pub fn lbf_s_per_ft_to_ns_per_m(x: f64) -> f64 {
        x * LBF_N / FT_M
    }
    /// slug·ft² (lbf·ft·s²) → kg·m².
    pub fn slug_ft2_to_kg_m2(x: f64) -> f64 {
        x * LBF_N * FT_M
    }
    /// lbf·ft/rad → N·m/rad.
    pub fn lbf_ft_to_nm(x: f64) -> f64 {
        x * LBF_N * FT_M
    }
}

/// The peak lateral friction coefficient of the CommonRoad tyre (their p_dy1).
pub const COMMONROAD_MU_Y: f64 = 1.0489;

/// Vehicle names, the default first.
pub const NAMES: [&str; 6] =
    ["paper_sedan", "ford_escort", "bmw_320i", "vw_vanagon", "paper_sedan_mf61", "vw_vanagon_mf52"];

/// The file name `paper_sedan_mf61`'s tyres go by: MFeval's MF 6.1 example, shipped as
/// `sweeps/tyres/MagicFormula61_Parameters.tir` and built into the library byte for byte.
pub const MF61_EXAMPLE: &str = "MagicFormula61_Parameters.tir";

/// The file name `vw_vanagon_mf52`'s tyres go by: Project Chrono's VW microbus tyre
/// (185/80 R14, MF 5.2), shipped as `sweeps/tyres/mf_185_80R14.tir` and built in byte for
/// byte.
pub const CHRONO_VW: &str = "mf_185_80R14.tir";

/// A shipped tyre file, evaluated once.
fn shipped(cell: &'static std::sync::OnceLock<TyreFile>, name: &str, text: &str) -> TyreFile {
    cell.get_or_init(|| TyreFile::of_text(name, text).expect("the shipped file evaluates")).clone()
}

/// `p` on `tyre` at both axles, upright, with the 1987 tyre's own settings at their defaults.
fn on(p: VehicleParams, tyre: TyreFile) -> VehicleParams {
    VehicleParams {
        tyre_front: Some(tyre.clone()),
        tyre_rear: Some(tyre),
        tyre: MagicFormula::default(),
        ..p
    }
}

/// The paper's sedan on MFeval's MF 6.1 example tyre (a 255/55 R20 size) at its inflation
/// pressure, upright: everything else as `paper_sedan`.
fn paper_sedan_mf61() -> VehicleParams {
    static TYRE: std::sync::OnceLock<TyreFile> = std::sync::OnceLock::new();
    let text = include_str!("../../sweeps/tyres/MagicFormula61_Parameters.tir");
    on(VehicleParams::default(), shipped(&TYRE, MF61_EXAMPLE, text))
}

/// The VW Vanagon of the DOT data on Chrono's VW microbus tyre (185/80 R14, the size of
/// the van's own), upright: everything else as `vw_vanagon`, whose 1987 tyre is scaled to
/// CommonRoad's friction; the file's friction is its own.
fn vw_vanagon_mf52() -> VehicleParams {
    static TYRE: std::sync::OnceLock<TyreFile> = std::sync::OnceLock::new();
    let text = include_str!("../../sweeps/tyres/mf_185_80R14.tir");
    on(from_dot(&VW_VANAGON), shipped(&TYRE, CHRONO_VW, text))
}

/// A DOT data set in its own (US) units, as CommonRoad lists it.
struct DotSet {
    m_s: f64,
    m_uf: f64,
    m_ur: f64,
    a: f64,
    b: f64,
    i_phi: f64,
    i_y: f64,
    i_z: f64,
    k_sf: f64,
    k_sdf: f64,
    k_sr: f64,
    k_sdr: f64,
    t_f: f64,
    t_r: f64,
    k_tsf: f64,
    k_tsr: f64,
    k_zt: f64,
    h_s: f64,
    h_raf: f64,
    h_rar: f64,
    r_w_m: f64,
    /// Their body length l and width w (m).
    body_m: (f64, f64),
}

const FORD_ESCORT: DotSet = DotSet {
    m_s: 75.0,
    m_uf: 4.5,
    m_ur: 4.5,
    a: 2.9,
    b: 4.95,
    i_phi: 180.0,
    i_y: 990.0,
    i_z: 1135.0,
    k_sf: 1500.0,
    k_sdf: 100.0,
    k_sr: 1500.0,
    k_sdr: 100.0,
    t_f: 4.56,
    t_r: 4.67,
    k_tsf: -9500.0,
    k_tsr: 0.0,
    k_zt: 13000.0,
    h_s: 1.95,
    h_raf: 0.0,
    h_rar: 0.0,
    r_w_m: 0.344,
    body_m: (4.298, 1.674),
};

const BMW_320I: DotSet = DotSet {
    m_s: 66.17221,
    m_uf: 4.371153,
    m_ur: 4.371153,
    a: 3.793293,
    b: 4.667707,
    i_phi: 152.871,
    i_y: 1154.888,
    i_z: 1321.416,
    k_sf: 1675.0,
    k_sdf: 122.3966,
    k_sr: 1345.0,
    k_sdr: 112.9981,
    t_f: 4.55,
    t_r: 4.475,
    k_tsf: -5100.155,
    k_tsr: -1949.82,
    k_zt: 10842.89,
    h_s: 2.01355,
    h_raf: 0.0,
    h_rar: 0.0,
    r_w_m: 0.344,
    body_m: (4.508, 1.610),
};

const VW_VANAGON: DotSet = DotSet {
    m_s: 90.21635,
    m_uf: 5.56015,
    m_ur: 5.56015,
    a: 3.775563,
    b: 4.334437,
    i_phi: 353.9445,
    i_y: 1625.825,
    i_z: 1824.078,
    k_sf: 2300.0,
    k_sdf: 164.8335,
    k_sr: 2680.0,
    k_sdr: 189.7866,
    t_f: 5.165,
    t_r: 5.065,
    k_tsf: -25038.92,
    k_tsr: -5702.369,
    k_zt: 14565.6,
    h_s: 2.639405,
    h_raf: 0.0,
    h_rar: 0.0,
    r_w_m: 0.344,
    body_m: (4.569, 1.844),
};

fn from_dot(d: &DotSet) -> VehicleParams {
    use us::*;
    let mut p = VehicleParams {
        spring_front_n_per_m: lbf_per_ft_to_n_per_m(d.k_sf),
        spring_rear_n_per_m: lbf_per_ft_to_n_per_m(d.k_sr),
        tyre_vertical_stiffness_n_per_m: lbf_per_ft_to_n_per_m(d.k_zt),
        damper_front_ns_per_m: lbf_s_per_ft_to_ns_per_m(d.k_sdf),
        damper_rear_ns_per_m: lbf_s_per_ft_to_ns_per_m(d.k_sdr),
        sprung_mass_kg: slug_to_kg(d.m_s),
        unsprung_mass_front_kg: slug_to_kg(d.m_uf) / 2.0,
        unsprung_mass_rear_kg: slug_to_kg(d.m_ur) / 2.0,
        half_track_front_m: ft_to_m(d.t_f) / 2.0,
        half_track_rear_m: ft_to_m(d.t_r) / 2.0,
        cg_to_front_axle_m: ft_to_m(d.a),
        cg_to_rear_axle_m: ft_to_m(d.b),
        roll_inertia_kg_m2: slug_ft2_to_kg_m2(d.i_phi),
        pitch_inertia_kg_m2: slug_ft2_to_kg_m2(d.i_y),
        yaw_inertia_kg_m2: slug_ft2_to_kg_m2(d.i_z),
        // h is measured from the roll axis at the CG: h_s − (b h_raf + a h_rar)/(a + b).
        height_m: ft_to_m(d.h_s - (d.b * d.h_raf + d.a * d.h_rar) / (d.a + d.b)),
        anti_roll_front_nm_per_rad: -lbf_ft_to_nm(d.k_tsf),
        anti_roll_rear_nm_per_rad: -lbf_ft_to_nm(d.k_tsr),
        roll_centre_front_m: ft_to_m(d.h_raf),
        roll_centre_rear_m: ft_to_m(d.h_rar),
        wheel_centre_height_m: d.r_w_m,
        length_m: Some(d.body_m.0),
        width_m: Some(d.body_m.1),
        ..VehicleParams::default()
    };
    p.tyre = MagicFormula { friction_scale: matched_friction_scale(&p), ..MagicFormula::default() };
    p
}

/// The friction scale that gives the 1987 tyre a peak friction coefficient D_y/F_z of
/// [`COMMONROAD_MU_Y`] at the vehicle's static front wheel load.
fn matched_friction_scale(p: &VehicleParams) -> f64 {
    let l = p.wheelbase_m();
    let fz_n =
        p.gravity_m_per_s2 * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + p.unsprung_mass_front_kg);
    let mu_1987 = MagicFormula::default().peak_lateral_force_n(fz_n * 1e-3) / fz_n;
    COMMONROAD_MU_Y / mu_1987
}

/// The vehicle called `name`.
pub fn named(name: &str) -> Option<VehicleParams> {
    match name {
        "paper_sedan" => Some(VehicleParams::default()),
        "paper_sedan_mf61" => Some(paper_sedan_mf61()),
        "ford_escort" => Some(from_dot(&FORD_ESCORT)),
        "bmw_320i" => Some(from_dot(&BMW_320I)),
        "vw_vanagon" => Some(from_dot(&VW_VANAGON)),
        "vw_vanagon_mf52" => Some(vw_vanagon_mf52()),
        _ => None,
    }
}

/// One line on where a library vehicle comes from.
pub fn source(name: &str) -> &'static str {
    match name {
        "paper_sedan" => "Nguyen & Nguyen (2023), Table 1",
        "ford_escort" => "CommonRoad parameters_vehicle1 (US DOT data)",
        "bmw_320i" => "CommonRoad parameters_vehicle2 (US DOT data)",
        "vw_vanagon" => "CommonRoad parameters_vehicle3 (US DOT data)",
        "paper_sedan_mf61" => "Table 1 on MFeval's MF 6.1 example tyre",
        "vw_vanagon_mf52" => "vw_vanagon on Project Chrono's VW microbus tyre (MF 5.2)",
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn unit_conversions_are_exact() {
        // 1 slug = 14.593 902 937 kg; 1 slug·ft² = 1.355 817 948 kg·m².
        assert_relative_eq!(us::slug_to_kg(1.0), 14.593_902_937_206_4, max_relative = 1e-12);
        assert_relative_eq!(us::slug_ft2_to_kg_m2(1.0), 1.355_817_948_331_4, max_relative = 1e-12);
        assert_relative_eq!(us::ft_to_m(1.95), 0.594_36, max_relative = 1e-12);
        assert_relative_eq!(us::lbf_per_ft_to_n_per_m(1500.0), 21_890.854_4, max_relative = 1e-8);
        assert_relative_eq!(us::lbf_ft_to_nm(-9500.0), -12_880.270_5, max_relative = 1e-8);
    }

    #[test]
    fn library_vehicles_are_valid_and_converted() {
        for name in NAMES {
            let p = named(name).unwrap();
            p.validate().unwrap_or_else(|e| panic!("{name}: {e:?}"));
        }
        let escort = named("ford_escort").unwrap();
        assert_relative_eq!(escort.sprung_mass_kg, 75.0 * 14.593_902_937_206_4, max_relative = 1e-12);
        assert_relative_eq!(escort.unsprung_mass_front_kg, 2.25 * 14.593_902_937_206_4, max_relative = 1e-12);
        assert_relative_eq!(escort.half_track_front_m, 4.56 * 0.3048 / 2.0, max_relative = 1e-12);
        assert_relative_eq!(escort.anti_roll_front_nm_per_rad, 12_880.270_5, max_relative = 1e-8);
        assert_eq!(escort.anti_roll_rear_nm_per_rad, 0.0);
        assert_eq!((escort.roll_centre_front_m, escort.roll_centre_rear_m), (0.0, 0.0));
        assert_relative_eq!(escort.height_m, 0.594_36, max_relative = 1e-12);
        assert!(named("trabant").is_none());
    }

    #[test]
    fn friction_is_matched_to_the_commonroad_tyre() {
        for name in &NAMES[1..4] {
            let p = named(name).unwrap();
            let l = p.wheelbase_m();
            let fz = 9.81 * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + p.unsprung_mass_front_kg);
            let mu = p.tyre.peak_lateral_force_n(fz * 1e-3) / fz;
            assert_relative_eq!(mu, COMMONROAD_MU_Y, max_relative = 1e-12);
        }
        assert_eq!(named("paper_sedan").unwrap().tyre.friction_scale, 1.0);
    }
}
