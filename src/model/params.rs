//! Vehicle parameters: the paper's Table 1 as defaults, every field in SI with its unit in
//! the name, and one table of fields that drives validation, sweep paths and docs.

pub use super::quantity::Allowed;
use super::tir::{lateral::SCALING, TyreFile};
use super::tyre::MagicFormula;
use serde::Serialize;
use std::fmt;

/// Physical parameters of the 10-DOF vehicle. Defaults are the paper's Table 1 plus the
/// documented assumptions (h_θ = h, no anti-roll bars, roll axis on the ground).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VehicleParams {
    /// Suspension spring stiffness of each front corner, K₁₁ = K₁₂ (N/m).
    pub spring_front_n_per_m: f64,
    /// Suspension spring stiffness of each rear corner, K₂₁ = K₂₂ (N/m).
    pub spring_rear_n_per_m: f64,
    /// Vertical tyre stiffness K_T, all wheels (N/m).
    pub tyre_vertical_stiffness_n_per_m: f64,
    /// Damper coefficient of each front corner, C₁₁ = C₁₂ (N·s/m).
    pub damper_front_ns_per_m: f64,
    /// Damper coefficient of each rear corner, C₂₁ = C₂₂ (N·s/m).
    pub damper_rear_ns_per_m: f64,
    /// Sprung mass m_s (kg).
    pub sprung_mass_kg: f64,
    /// Unsprung mass of each front wheel m_u,1 (kg).
    pub unsprung_mass_front_kg: f64,
    /// Unsprung mass of each rear wheel m_u,2 (kg).
    pub unsprung_mass_rear_kg: f64,
    /// Half track of the front axle t_w1 (m).
    pub half_track_front_m: f64,
    /// Half track of the rear axle t_w2 (m).
    pub half_track_rear_m: f64,
    /// Distance from the CG forward to the front axle a₁ (m).
    pub cg_to_front_axle_m: f64,
    /// Distance from the CG back to the rear axle a₂ (m).
    pub cg_to_rear_axle_m: f64,
    /// Roll inertia of the sprung mass about its CG, J_φ (kg·m²).
    pub roll_inertia_kg_m2: f64,
    /// Pitch inertia of the sprung mass about its CG, J_θ (kg·m²).
    pub pitch_inertia_kg_m2: f64,
    /// Yaw inertia of the vehicle, J_ψ (kg·m²).
    pub yaw_inertia_kg_m2: f64,
    /// Distance from the sprung CG down to the roll axis, h = h_φ (m): the swept "height".
    pub height_m: f64,
    /// Distance from the sprung CG to the pitch axis, h_θ (m); `None` means equal to h.
    pub pitch_height_m: Option<f64>,
    /// Gravitational acceleration g (m/s²).
    pub gravity_m_per_s2: f64,
    /// Roll stiffness of the front anti-roll bar K_arb,1 (N·m/rad); 0 = no bar.
    pub anti_roll_front_nm_per_rad: f64,
    /// Roll stiffness of the rear anti-roll bar K_arb,2 (N·m/rad); 0 = no bar.
    pub anti_roll_rear_nm_per_rad: f64,
    /// Front roll-centre height above the ground h_rc,1 (m); 0 = the paper's model.
    pub roll_centre_front_m: f64,
    /// Rear roll-centre height above the ground h_rc,2 (m); 0 = the paper's model.
    pub roll_centre_rear_m: f64,
    /// Wheel-centre height above the ground r_w (m); 0 switches unsprung load transfer off.
    pub wheel_centre_height_m: f64,
    /// Steering ratio: handwheel angle per road-wheel angle (dimensionless).
    pub steering_ratio: f64,
    /// Steady crosswind force F_w, positive to the left (N).
    pub crosswind_n: f64,
    /// Distance of the crosswind's point of action ahead of the CG, c_w (m).
    pub crosswind_arm_m: f64,
    /// The Magic Formula tyre, identical on all four wheels.
    pub tyre: MagicFormula,
    /// Overall body width W (m), for cone strikes and the ISO 3888 gate widths; `None`
    /// means the wider track plus one tyre width ([`ASSUMED_TYRE_WIDTH_M`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// Overall body length (m), for cone strikes; `None` means the wheelbase plus
    /// [`ASSUMED_OVERHANGS_M`]. The body is centred on the wheelbase.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length_m: Option<f64>,
    /// The front wheels' tyre property file; `None`: the 1987 formula of `tyre`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tyre_front: Option<TyreFile>,
    /// The rear wheels' tyre property file; `None`: the 1987 formula of `tyre`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tyre_rear: Option<TyreFile>,
    /// Factors on a property file's scaling coefficients, in [`SCALING`] order (LFZO,
    /// LCY, …; dimensionless, 1 = the file as it is).
    #[serde(skip_serializing_if = "all_one")]
    pub tyre_scaling: [f64; SCALING.len()],
    /// Inflation pressure of the front tyres (kPa); 0 = the file's INFLPRES.
    #[serde(skip_serializing_if = "is_zero")]
    pub tyre_pressure_front_kpa: f64,
    /// Inflation pressure of the rear tyres (kPa); 0 = the file's INFLPRES.
    #[serde(skip_serializing_if = "is_zero")]
    pub tyre_pressure_rear_kpa: f64,
    /// Front wheels' inclination per body roll angle (deg/deg): 1 leans the wheel with the
    /// body as if fixed to it, 0 keeps it at its static camber.
    #[serde(skip_serializing_if = "is_zero")]
    pub camber_gain_front_deg_per_deg: f64,
    /// Rear wheels' inclination per body roll angle (deg/deg).
    #[serde(skip_serializing_if = "is_zero")]
    pub camber_gain_rear_deg_per_deg: f64,
    /// Static camber of the front wheels (deg), negative with the top of the wheel inward.
    #[serde(skip_serializing_if = "is_zero")]
    pub static_camber_front_deg: f64,
    /// Static camber of the rear wheels (deg), negative with the top of the wheel inward.
    #[serde(skip_serializing_if = "is_zero")]
    pub static_camber_rear_deg: f64,
    /// Rolling-resistance coefficient f_r: each wheel's rolling resistance per unit of its
    /// load (dimensionless). Acts only where forward speed is a state.
    #[serde(skip_serializing_if = "is_default_rolling_resistance")]
    pub rolling_resistance: f64,
    /// Aerodynamic drag area C_d·A (m²). Acts only where forward speed is a state.
    #[serde(skip_serializing_if = "is_default_drag_area")]
    pub drag_area_m2: f64,
    /// Front axle's share of the braking force (dimensionless, 0..1).
    #[serde(skip_serializing_if = "is_default_brake_share")]
    pub brake_front_share: f64,
    /// Front axle's share of the drive force (dimensionless: 1 front-wheel drive, 0 rear).
    #[serde(skip_serializing_if = "is_default_drive_share")]
    pub drive_front_share: f64,
}

/// Rolling-resistance coefficient of a passenger-car radial tyre on a hard road at
/// moderate speed (Gillespie, *Fundamentals of Vehicle Dynamics*, 1992, ch. 4: about
/// 0.013).
pub const DEFAULT_ROLLING_RESISTANCE: f64 = 0.013;
/// Drag area of a mid-size saloon, C_d = 0.30 on A = 2.2 m² (m²).
pub const DEFAULT_DRAG_AREA_M2: f64 = 0.66;
/// Front share of a passenger car's braking force, 70 %.
pub const DEFAULT_BRAKE_FRONT_SHARE: f64 = 0.7;
/// Front share of the drive force: front-wheel drive.
pub const DEFAULT_DRIVE_FRONT_SHARE: f64 = 1.0;

/// The longitudinal parameters: they change only runs whose forward speed is a state, so
/// only those hash them.
pub const LONGITUDINAL_FIELDS: [&str; 4] =
    ["rolling_resistance", "drag_area_m2", "brake_front_share", "drive_front_share"];

fn is_default_rolling_resistance(x: &f64) -> bool {
    *x == DEFAULT_ROLLING_RESISTANCE
}

fn is_default_drag_area(x: &f64) -> bool {
    *x == DEFAULT_DRAG_AREA_M2
}

fn is_default_brake_share(x: &f64) -> bool {
    *x == DEFAULT_BRAKE_FRONT_SHARE
}

fn is_default_drive_share(x: &f64) -> bool {
    *x == DEFAULT_DRIVE_FRONT_SHARE
}

fn all_one(v: &[f64; SCALING.len()]) -> bool {
    v.iter().all(|x| *x == 1.0)
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// The parameters of tyre property files, camber and pressure: they are left out of the
/// run hash where they hold their defaults, so that every run without them keeps the hash
/// it had before they existed.
pub fn is_tyre_extension(name: &str) -> bool {
    name.starts_with("tyre_l")
        || name.starts_with("tyre_pressure_")
        || name.starts_with("camber_gain_")
        || name.starts_with("static_camber_")
}

/// The tyre section width assumed where a vehicle gives no body width (m): a 205 tyre.
pub const ASSUMED_TYRE_WIDTH_M: f64 = 0.205;

/// Front plus rear overhang assumed where a vehicle gives no body length (m): a
/// mid-size saloon's (4.55 m long on the paper sedan's 2.55 m wheelbase).
pub const ASSUMED_OVERHANGS_M: f64 = 2.0;

/// The parameters that only shape the body outline (cone strikes, gate widths): they
/// change no open-loop run, so only closed-loop runs hash them.
pub const OUTLINE_FIELDS: [&str; 2] = ["width_m", "length_m"];

impl Default for VehicleParams {
    fn default() -> Self {
        Self {
            spring_front_n_per_m: 45_200.0,
            spring_rear_n_per_m: 44_600.0,
            tyre_vertical_stiffness_n_per_m: 178_000.0,
            damper_front_ns_per_m: 3_300.0,
            damper_rear_ns_per_m: 3_220.0,
            sprung_mass_kg: 1_740.0,
            unsprung_mass_front_kg: 41.0,
            unsprung_mass_rear_kg: 41.0,
            half_track_front_m: 0.805,
            half_track_rear_m: 0.815,
            cg_to_front_axle_m: 1.190,
            cg_to_rear_axle_m: 1.360,
            roll_inertia_kg_m2: 720.0,
            pitch_inertia_kg_m2: 2_700.0,
            yaw_inertia_kg_m2: 2_680.0,
            height_m: 0.550,
            pitch_height_m: None,
            gravity_m_per_s2: 9.81,
            anti_roll_front_nm_per_rad: 0.0,
            anti_roll_rear_nm_per_rad: 0.0,
            roll_centre_front_m: 0.0,
            roll_centre_rear_m: 0.0,
            wheel_centre_height_m: 0.0,
            steering_ratio: 16.0,
            crosswind_n: 0.0,
            crosswind_arm_m: 0.0,
            tyre: MagicFormula::default(),
            width_m: None,
            length_m: None,
            tyre_front: None,
            tyre_rear: None,
            tyre_scaling: [1.0; SCALING.len()],
            tyre_pressure_front_kpa: 0.0,
            tyre_pressure_rear_kpa: 0.0,
            camber_gain_front_deg_per_deg: 0.0,
            camber_gain_rear_deg_per_deg: 0.0,
            static_camber_front_deg: 0.0,
            static_camber_rear_deg: 0.0,
            rolling_resistance: DEFAULT_ROLLING_RESISTANCE,
            drag_area_m2: DEFAULT_DRAG_AREA_M2,
            brake_front_share: DEFAULT_BRAKE_FRONT_SHARE,
            drive_front_share: DEFAULT_DRIVE_FRONT_SHARE,
        }
    }
}

/// The unit of parameter `name` ("" if it is not one).
pub fn unit_of(name: &str) -> &'static str {
    field(name).map_or("", |f| f.unit)
}

/// A parameter value outside its allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` = {value} is out of range: allowed is {}", .allowed.with_unit(unit_of(.field)))]
pub struct ParamError {
    /// The parameter's path, as used in sweep specs (e.g. `spring_front_n_per_m`).
    pub field: String,
    /// The offending value.
    pub value: f64,
    /// The allowed range, in words.
    pub allowed: Allowed,
}

/// One settable parameter: its path, unit, meaning and range, with accessors.
pub struct Field {
    /// Path used in sweep specs, CLI flags and Parquet columns.
    pub name: &'static str,
    /// Unit in words (`N/m`, `-` for dimensionless).
    pub unit: &'static str,
    /// One-line meaning.
    pub doc: &'static str,
    /// Allowed values.
    pub allowed: Allowed,
    get: fn(&VehicleParams) -> f64,
    set: fn(&mut VehicleParams, f64),
}

impl fmt::Debug for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name)
    }
}

impl PartialEq for Field {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name
    }
}

impl Field {
    /// The registry's description of this field.
    pub fn quantity(&self) -> super::quantity::Quantity {
        super::quantity::Quantity { key: self.name, unit: self.unit, doc: self.doc, allowed: self.allowed }
    }

    /// Reads this field from `p`.
    pub fn get(&self, p: &VehicleParams) -> f64 {
        (self.get)(p)
    }
    /// Writes `v` into this field of `p` (unchecked; call [`VehicleParams::validate`]).
    pub fn set(&self, p: &mut VehicleParams, v: f64) {
        (self.set)(p, v)
    }
}

macro_rules! field {
    ($name:ident, $unit:expr, $doc:expr, $allowed:expr) => {
        Field {
            name: stringify!($name),
            unit: $unit,
            doc: $doc,
            allowed: $allowed,
            get: |p| p.$name,
            set: |p, v| p.$name = v,
        }
    };
}

macro_rules! tyre_coef {
    ($name:expr, $arr:ident, $i:expr) => {
        Field {
            name: $name,
            unit: "-",
            doc: "Magic Formula coefficient (see the tyre module)",
            allowed: Allowed::Finite,
            get: |p| p.tyre.$arr[$i],
            set: |p, v| p.tyre.$arr[$i] = v,
        }
    };
}

macro_rules! tyre_scale {
    ($name:expr, $i:expr) => {
        Field {
            name: $name,
            unit: "-",
            doc: "factor on the tyre property file's scaling coefficient of that name",
            allowed: Allowed::AboveUpTo(0.0, 100.0),
            get: |p| p.tyre_scaling[$i],
            set: |p, v| p.tyre_scaling[$i] = v,
        }
    };
}

/// Every scalar parameter of [`VehicleParams`], in declaration order.
pub static FIELDS: &[Field] = &[
    field!(spring_front_n_per_m, "N/m", "front corner spring stiffness K1j", Allowed::Positive),
    field!(spring_rear_n_per_m, "N/m", "rear corner spring stiffness K2j", Allowed::Positive),
    field!(tyre_vertical_stiffness_n_per_m, "N/m", "vertical tyre stiffness K_T", Allowed::Positive),
    field!(damper_front_ns_per_m, "N*s/m", "front corner damper coefficient C1j", Allowed::NonNegative),
    field!(damper_rear_ns_per_m, "N*s/m", "rear corner damper coefficient C2j", Allowed::NonNegative),
    field!(sprung_mass_kg, "kg", "sprung mass m_s", Allowed::Positive),
    field!(unsprung_mass_front_kg, "kg", "unsprung mass of each front wheel", Allowed::Positive),
    field!(unsprung_mass_rear_kg, "kg", "unsprung mass of each rear wheel", Allowed::Positive),
    field!(half_track_front_m, "m", "half track of the front axle t_w1", Allowed::Positive),
    field!(half_track_rear_m, "m", "half track of the rear axle t_w2", Allowed::Positive),
    field!(cg_to_front_axle_m, "m", "CG to front axle a1", Allowed::Positive),
    field!(cg_to_rear_axle_m, "m", "CG to rear axle a2", Allowed::Positive),
    field!(roll_inertia_kg_m2, "kg*m^2", "sprung-mass roll inertia J_phi", Allowed::Positive),
    field!(pitch_inertia_kg_m2, "kg*m^2", "sprung-mass pitch inertia J_theta", Allowed::Positive),
    field!(yaw_inertia_kg_m2, "kg*m^2", "yaw inertia J_psi", Allowed::Positive),
    field!(height_m, "m", "sprung CG to roll axis h", Allowed::Between(0.0, 10.0)),
    Field {
        name: "pitch_height_m",
        unit: "m",
        doc: "sprung CG to pitch axis h_theta (default: equal to height_m)",
        allowed: Allowed::Between(0.0, 10.0),
        get: |p| p.pitch_height_m.unwrap_or(p.height_m),
        set: |p, v| p.pitch_height_m = Some(v),
    },
    field!(gravity_m_per_s2, "m/s^2", "gravitational acceleration g", Allowed::Positive),
    field!(anti_roll_front_nm_per_rad, "N*m/rad", "front anti-roll bar roll stiffness", Allowed::NonNegative),
    field!(anti_roll_rear_nm_per_rad, "N*m/rad", "rear anti-roll bar roll stiffness", Allowed::NonNegative),
    field!(roll_centre_front_m, "m", "front roll-centre height above ground", Allowed::Between(-2.0, 5.0)),
    field!(roll_centre_rear_m, "m", "rear roll-centre height above ground", Allowed::Between(-2.0, 5.0)),
    field!(
        wheel_centre_height_m,
        "m",
        "wheel-centre height above ground (0 = off)",
        Allowed::Between(0.0, 2.0)
    ),
    field!(steering_ratio, "-", "handwheel angle per road-wheel angle", Allowed::AboveUpTo(0.0, 100.0)),
    field!(crosswind_n, "N", "crosswind force, positive to the left", Allowed::Finite),
    field!(crosswind_arm_m, "m", "crosswind point of action ahead of the CG", Allowed::Finite),
    Field {
        name: "width_m",
        unit: "m",
        doc: "overall body width (default: wider track + 0.205 m tyre)",
        allowed: Allowed::AboveUpTo(0.0, 5.0),
        get: |p| p.body_width_m(),
        set: |p, v| p.width_m = Some(v),
    },
    Field {
        name: "length_m",
        unit: "m",
        doc: "overall body length, centred on the wheelbase (default: wheelbase + 2 m)",
        allowed: Allowed::AboveUpTo(0.0, 30.0),
        get: |p| p.body_length_m(),
        set: |p, v| p.length_m = Some(v),
    },
    Field {
        name: "friction_scale",
        unit: "-",
        doc: "peak-friction scale lambda_mu on D of F_y and F_x",
        allowed: Allowed::AboveUpTo(0.0, 10.0),
        get: |p| p.tyre.friction_scale,
        set: |p, v| p.tyre.friction_scale = v,
    },
    tyre_coef!("tyre.a1", a, 0),
    tyre_coef!("tyre.a2", a, 1),
    tyre_coef!("tyre.a3", a, 2),
    tyre_coef!("tyre.a4", a, 3),
    tyre_coef!("tyre.a5", a, 4),
    tyre_coef!("tyre.a6", a, 5),
    tyre_coef!("tyre.a7", a, 6),
    tyre_coef!("tyre.a8", a, 7),
    tyre_coef!("tyre.a9", a, 8),
    tyre_coef!("tyre.a10", a, 9),
    tyre_coef!("tyre.a11", a, 10),
    tyre_coef!("tyre.b1", b, 0),
    tyre_coef!("tyre.b2", b, 1),
    tyre_coef!("tyre.b3", b, 2),
    tyre_coef!("tyre.b4", b, 3),
    tyre_coef!("tyre.b5", b, 4),
    tyre_coef!("tyre.b6", b, 5),
    tyre_coef!("tyre.b7", b, 6),
    tyre_coef!("tyre.b8", b, 7),
    tyre_coef!("tyre.c1", c, 0),
    tyre_coef!("tyre.c2", c, 1),
    tyre_coef!("tyre.c3", c, 2),
    tyre_coef!("tyre.c4", c, 3),
    tyre_coef!("tyre.c5", c, 4),
    tyre_coef!("tyre.c6", c, 5),
    tyre_coef!("tyre.c7", c, 6),
    tyre_coef!("tyre.c8", c, 7),
    tyre_coef!("tyre.c9", c, 8),
    tyre_coef!("tyre.c10", c, 9),
    tyre_coef!("tyre.c11", c, 10),
    field!(
        tyre_pressure_front_kpa,
        "kPa",
        "front tyre inflation pressure, property-file tyres (0 = the file's INFLPRES)",
        Allowed::Between(0.0, 1000.0)
    ),
    field!(
        tyre_pressure_rear_kpa,
        "kPa",
        "rear tyre inflation pressure, property-file tyres (0 = the file's INFLPRES)",
        Allowed::Between(0.0, 1000.0)
    ),
    field!(
        camber_gain_front_deg_per_deg,
        "deg/deg",
        "front wheel inclination per body roll (1 = leans with the body)",
        Allowed::Between(-2.0, 2.0)
    ),
    field!(
        camber_gain_rear_deg_per_deg,
        "deg/deg",
        "rear wheel inclination per body roll (1 = leans with the body)",
        Allowed::Between(-2.0, 2.0)
    ),
    field!(
        static_camber_front_deg,
        "deg",
        "front static camber, negative with the wheel's top inward",
        Allowed::Between(-15.0, 15.0)
    ),
    field!(
        static_camber_rear_deg,
        "deg",
        "rear static camber, negative with the wheel's top inward",
        Allowed::Between(-15.0, 15.0)
    ),
    field!(
        rolling_resistance,
        "-",
        "rolling-resistance coefficient f_r (where speed is a state)",
        Allowed::Between(0.0, 0.5)
    ),
    field!(
        drag_area_m2,
        "m^2",
        "aerodynamic drag area C_d*A (where speed is a state)",
        Allowed::Between(0.0, 50.0)
    ),
    field!(brake_front_share, "-", "front axle's share of the braking force", Allowed::Between(0.0, 1.0)),
    field!(drive_front_share, "-", "front axle's share of the drive force", Allowed::Between(0.0, 1.0)),
    tyre_scale!("tyre_lfzo", 0),
    tyre_scale!("tyre_lcy", 1),
    tyre_scale!("tyre_ley", 2),
    tyre_scale!("tyre_lky", 3),
    tyre_scale!("tyre_lhy", 4),
    tyre_scale!("tyre_lvy", 5),
    tyre_scale!("tyre_lkyc", 6),
    tyre_scale!("tyre_lmuy", 7),
    tyre_scale!("tyre_ltr", 8),
    tyre_scale!("tyre_lres", 9),
    tyre_scale!("tyre_lkzc", 10),
    tyre_scale!("tyre_lvmx", 11),
    tyre_scale!("tyre_lmx", 12),
];

/// Looks a parameter up by its path (`spring_front_n_per_m`, `friction_scale`, `tyre.a3`).
pub fn field(name: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.name == name)
}

impl VehicleParams {
    /// Checks every field against its allowed range and returns all violations at once.
    pub fn validate(&self) -> Result<(), Vec<ParamError>> {
        let errors: Vec<ParamError> = FIELDS
            .iter()
            // An unset h_θ follows h, whose own check covers it.
            .filter(|f| f.name != "pitch_height_m" || self.pitch_height_m.is_some())
            .filter_map(|f| {
                let value = f.get(self);
                (!f.allowed.contains(value)).then(|| ParamError {
                    field: f.name.to_string(),
                    value,
                    allowed: f.allowed,
                })
            })
            .collect();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(errors)
        }
    }

    /// Sets the parameter at `path` to `value`, checking its range.
    pub fn set(&mut self, path: &str, value: f64) -> Result<(), SetError> {
        let f = field(path).ok_or_else(|| SetError::Unknown(path.to_string()))?;
        if !f.allowed.contains(value) {
            return Err(SetError::Range(ParamError { field: path.to_string(), value, allowed: f.allowed }));
        }
        f.set(self, value);
        Ok(())
    }

    /// Reads the parameter at `path`.
    pub fn get(&self, path: &str) -> Option<f64> {
        field(path).map(|f| f.get(self))
    }

    /// Whether some axle runs a tyre property file.
    pub fn has_tyre_files(&self) -> bool {
        self.tyre_front.is_some() || self.tyre_rear.is_some()
    }

    /// The tyre property files that lack keys of combined slip, which a speed program
    /// needs: each file's reference as written and the keys it lacks.
    pub fn tyre_files_without_combined_slip(&self) -> Vec<(&str, &[String])> {
        [&self.tyre_front, &self.tyre_rear]
            .into_iter()
            .flatten()
            .filter(|f| !f.model.combined_missing.is_empty())
            .map(|f| (f.reference.as_str(), &f.model.combined_missing[..]))
            .collect()
    }

    /// The SHA-256 of the front and rear tyre property files (`None`: the 1987 formula):
    /// with the scalar fields, what tells two vehicles apart.
    pub fn tyre_digests(&self) -> [Option<&str>; 2] {
        [&self.tyre_front, &self.tyre_rear].map(|f| f.as_ref().map(|f| f.sha256.as_str()))
    }

    /// Overall body width W (m): as given, else the wider track plus one tyre width.
    pub fn body_width_m(&self) -> f64 {
        self.width_m.unwrap_or_else(|| {
            2.0 * self.half_track_front_m.max(self.half_track_rear_m) + ASSUMED_TYRE_WIDTH_M
        })
    }

    /// Overall body length (m): as given, else the wheelbase plus the assumed overhangs.
    pub fn body_length_m(&self) -> f64 {
        self.length_m.unwrap_or_else(|| self.wheelbase_m() + ASSUMED_OVERHANGS_M)
    }

    /// Wheelbase L = a₁ + a₂ (m).
    pub fn wheelbase_m(&self) -> f64 {
        self.cg_to_front_axle_m + self.cg_to_rear_axle_m
    }

    /// Total mass m = m_s + 2 m_u,1 + 2 m_u,2 (kg).
    pub fn total_mass_kg(&self) -> f64 {
        self.sprung_mass_kg + 2.0 * (self.unsprung_mass_front_kg + self.unsprung_mass_rear_kg)
    }

    /// Roll-axis height at the CG, h_rc,cg = (a₂ h_rc,1 + a₁ h_rc,2)/L (m).
    pub fn roll_axis_height_at_cg_m(&self) -> f64 {
        (self.cg_to_rear_axle_m * self.roll_centre_front_m
            + self.cg_to_front_axle_m * self.roll_centre_rear_m)
            / self.wheelbase_m()
    }

    /// Height of the whole vehicle's CG above the ground,
    /// h_cg = (m_s (h + h_rc,cg) + 2 (m_u,1 + m_u,2) r_w) / m (m).
    pub fn cg_height_m(&self) -> f64 {
        let unsprung = 2.0 * (self.unsprung_mass_front_kg + self.unsprung_mass_rear_kg);
        (self.sprung_mass_kg * (self.height_m + self.roll_axis_height_at_cg_m())
            + unsprung * self.wheel_centre_height_m)
            / self.total_mass_kg()
    }

    /// The sprung CG's height above the roll axis h that puts the whole vehicle's CG at
    /// `cg_height_m` above the ground, the other parameters as they are: [`cg_height_m`]
    /// solved for h, h = (m h_cg − 2 (m_u,1 + m_u,2) r_w) / m_s − h_rc,cg (m).
    ///
    /// [`cg_height_m`]: VehicleParams::cg_height_m
    pub fn height_for_cg_height_m(&self, cg_height_m: f64) -> f64 {
        let unsprung = 2.0 * (self.unsprung_mass_front_kg + self.unsprung_mass_rear_kg);
        (self.total_mass_kg() * cg_height_m - unsprung * self.wheel_centre_height_m) / self.sprung_mass_kg
            - self.roll_axis_height_at_cg_m()
    }

    /// Static stability factor SSF = (t_w1 + t_w2) / (2 h_cg) with the whole vehicle's CG.
    pub fn static_stability_factor(&self) -> f64 {
        (self.half_track_front_m + self.half_track_rear_m) / (2.0 * self.cg_height_m())
    }
}

/// Why a parameter could not be set by path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetError {
    /// No parameter has that path.
    #[error("unknown vehicle parameter `{0}`")]
    Unknown(String),
    /// The value is outside the allowed range.
    #[error(transparent)]
    Range(ParamError),
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn defaults_are_valid_and_match_table_1() {
        let p = VehicleParams::default();
        p.validate().unwrap();
        assert_eq!(p.total_mass_kg(), 1740.0 + 4.0 * 41.0);
        assert_relative_eq!(p.wheelbase_m(), 2.55);
    }

    #[test]
    fn ssf_of_the_paper_car_uses_whole_vehicle_cg() {
        let p = VehicleParams::default();
        assert_relative_eq!(p.cg_height_m(), 1740.0 * 0.55 / 1904.0, max_relative = 1e-12);
        assert_relative_eq!(p.cg_height_m(), 0.5026, max_relative = 1e-4);
        assert_relative_eq!(p.static_stability_factor(), 1.612, max_relative = 1e-3);
    }

    #[test]
    fn validate_names_every_bad_field() {
        let p = VehicleParams {
            sprung_mass_kg: 0.0,
            height_m: -0.1,
            spring_front_n_per_m: f64::NAN,
            ..Default::default()
        };
        let errs = p.validate().unwrap_err();
        let names: Vec<_> = errs.iter().map(|e| e.field.as_str()).collect();
        assert_eq!(names, ["spring_front_n_per_m", "sprung_mass_kg", "height_m"]);
        assert_eq!(
            errs[1].to_string(),
            "`sprung_mass_kg` = 0 is out of range: allowed is a finite number > 0 kg"
        );
        assert!(errs[2].to_string().contains("allowed is a number in [0, 10] m"), "the unit is stated");
    }

    #[test]
    fn set_by_path_checks_range_and_name() {
        let mut p = VehicleParams::default();
        p.set("friction_scale", 0.8).unwrap();
        assert_eq!(p.tyre.friction_scale, 0.8);
        p.set("tyre.a3", 1000.0).unwrap();
        assert_eq!(p.tyre.a[2], 1000.0);
        assert!(matches!(p.set("wheel_mass", 1.0), Err(SetError::Unknown(_))));
        assert!(matches!(p.set("damper_rear_ns_per_m", -1.0), Err(SetError::Range(_))));
        assert_eq!(p.get("pitch_height_m"), Some(0.55));
        p.set("pitch_height_m", 0.3).unwrap();
        assert_eq!(p.get("pitch_height_m"), Some(0.3));
    }

    #[test]
    fn field_names_are_unique() {
        let mut names: Vec<_> = FIELDS.iter().map(|f| f.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), FIELDS.len());
    }
}
