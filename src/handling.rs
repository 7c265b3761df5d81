//! Steady-state handling at one speed (`rollsweep handling`): the handling diagram — the
//! road-wheel angle, roll and side slip of every steady turn from straight running up to
//! the highest steady lateral acceleration — and the linear-range gradients an engineer
//! quotes (understeer, roll, side slip; characteristic or critical speed). Every point is
//! a steady turn of the full dynamic model ([`crate::model::turn`]).

use crate::model::params::VehicleParams;
use crate::model::turn::{Condition, Continuation, SteadyTurn};
use crate::vehicles::NamedVehicle;
use serde::Serialize;

/// Spacing of the diagram's points (g).
pub const STEP_G: f64 = 0.01;
/// Lateral acceleration at which the linear-range gradients are read (g): small enough for
/// the tyres and load transfer to be linear, large enough to be far above round-off.
pub const LINEAR_G: f64 = 0.01;
/// How closely the steady limit is located (g).
pub const LIMIT_TOLERANCE_G: f64 = 1e-4;
/// Highest lateral acceleration searched (g).
const SEARCH_LIMIT_G: f64 = 3.0;

/// One steady turn of the diagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Point {
    /// Lateral acceleration r·v_x (g).
    pub ay_g: f64,
    /// Road-wheel angle δ (deg).
    pub road_wheel_deg: f64,
    /// Handwheel angle (deg).
    pub handwheel_deg: f64,
    /// The neutral-steer (Ackermann) angle L/R = L·a_y/v_x² at this a_y (deg).
    pub ackermann_deg: f64,
    /// Roll angle φ (deg).
    pub roll_deg: f64,
    /// Side slip β at the sprung-mass CG (deg).
    pub sideslip_deg: f64,
    /// Roll index.
    pub ri: f64,
}

/// What ends the steady turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Limit {
    /// The inner wheels lift (|RI| = 1): the car tips before its tyres saturate.
    Tips,
    /// The tyres saturate: no steady turn at a higher lateral acceleration.
    Slides,
}

/// The steady-state handling of one vehicle at one speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Handling {
    /// The vehicle as referenced.
    pub vehicle: String,
    /// Forward speed (km/h).
    pub speed_kmh: f64,
    /// Understeer gradient K = dδ/da_y − L/v_x² in the linear range (deg/g road wheel;
    /// > 0 understeer).
    pub understeer_gradient_deg_per_g: f64,
    /// Roll gradient dφ/da_y in the linear range (deg/g).
    pub roll_gradient_deg_per_g: f64,
    /// Side-slip gradient dβ/da_y in the linear range (deg/g).
    pub sideslip_gradient_deg_per_g: f64,
    /// Characteristic speed √(L/K) of an understeering car, where it needs twice the
    /// neutral-steer angle (km/h).
    pub characteristic_speed_kmh: Option<f64>,
    /// Critical speed √(−L/K) of an oversteering car, where it turns unstable (km/h).
    pub critical_speed_kmh: Option<f64>,
    /// The highest steady lateral acceleration at this speed (g).
    pub steady_limit_g: f64,
    /// What sets it.
    pub limited_by: Limit,
    /// The diagram, every [`STEP_G`] from 0 and at the limit.
    pub points: Vec<Point>,
}

impl Point {
    fn of(t: &SteadyTurn, p: &VehicleParams) -> Self {
        let g = p.gravity_m_per_s2;
        let delta_deg = t.delta_rad.to_degrees();
        Self {
            ay_g: t.ay_m_per_s2 / g,
            road_wheel_deg: delta_deg,
            handwheel_deg: delta_deg * p.steering_ratio,
            ackermann_deg: (p.wheelbase_m() * t.ay_m_per_s2 / (t.vx_m_per_s * t.vx_m_per_s)).to_degrees(),
            roll_deg: t.roll_rad.to_degrees(),
            sideslip_deg: t.sideslip_rad().to_degrees(),
            ri: t.ri,
        }
    }
}

/// The handling diagram and gradients of `vehicle` at `speed_kmh`.
pub fn handling(vehicle: &NamedVehicle, speed_kmh: f64) -> Result<Handling, String> {
    let p = &vehicle.params;
    p.validate().map_err(|e| e.iter().map(|e| e.to_string()).collect::<Vec<_>>().join("; "))?;
    crate::sim::validate_speed(speed_kmh).map_err(|e| e.to_string())?;
    let g = p.gravity_m_per_s2;
    let at = |ay_g: f64| Condition::LateralAcceleration { ay_m_per_s2: ay_g * g };
    let no_turn = |ay_g: f64| format!("no steady turn at {ay_g} g and {speed_kmh} km/h");

    // Linear range: a_y → 0, where δ, φ and β are proportional to a_y.
    let small = Continuation::new(p, speed_kmh).solve(at(LINEAR_G)).ok_or_else(|| no_turn(LINEAR_G))?;
    let linear = Point::of(&small, p);
    let understeer = (linear.road_wheel_deg - linear.ackermann_deg) / LINEAR_G;
    let k_rad_per_ms2 = understeer.to_radians() / g;
    let speed = |l_over_k: f64| (l_over_k > 0.0).then(|| 3.6 * l_over_k.sqrt());

    // The diagram, continued in steps of STEP_G; then the limit, bisected from the last
    // turn found (a step too far leaves the continuation where it was). The branch a
    // slowly increasing steer follows is the one on which δ rises with a_y (dδ/da_y > 0 is
    // the steady state's stability condition in the linear model): a solution with less
    // steer than the last is on another branch — the unstable one, dδ/da_y < 0 — and refused.
    let mut path = Continuation::new(p, speed_kmh);
    let mut points = vec![Point::of(&path.solve(at(0.0)).ok_or_else(|| no_turn(0.0))?, p)];
    let mut delta_rad = 0.0;
    let step = |path: &mut Continuation, ay_g: f64, delta_rad: &mut f64| {
        let t = path.solve_where(at(ay_g), |t| t.delta_rad > *delta_rad)?;
        *delta_rad = t.delta_rad;
        Some(t)
    };
    let mut lo = 0.0;
    let mut hi = SEARCH_LIMIT_G;
    for i in 1.. {
        let ay_g = i as f64 * STEP_G;
        if ay_g > SEARCH_LIMIT_G {
            break;
        }
        match step(&mut path, ay_g, &mut delta_rad) {
            Some(t) => {
                points.push(Point::of(&t, p));
                lo = ay_g;
            }
            None => {
                hi = ay_g;
                break;
            }
        }
    }
    let mut at_limit = None;
    while hi - lo > LIMIT_TOLERANCE_G {
        let mid = 0.5 * (lo + hi);
        match step(&mut path, mid, &mut delta_rad) {
            Some(t) => {
                lo = mid;
                at_limit = Some(t);
            }
            None => hi = mid,
        }
    }
    if let Some(t) = at_limit {
        points.push(Point::of(&t, p));
    }
    let last = points.last().expect("the straight-running point");
    Ok(Handling {
        vehicle: vehicle.name.clone(),
        speed_kmh,
        understeer_gradient_deg_per_g: understeer,
        roll_gradient_deg_per_g: linear.roll_deg / LINEAR_G,
        sideslip_gradient_deg_per_g: linear.sideslip_deg / LINEAR_G,
        characteristic_speed_kmh: speed(p.wheelbase_m() / k_rad_per_ms2),
        critical_speed_kmh: speed(-p.wheelbase_m() / k_rad_per_ms2),
        steady_limit_g: lo,
        limited_by: if last.ri.abs() > 0.999 { Limit::Tips } else { Limit::Slides },
        points,
    })
}

/// The gradients and limits as a table, one line per vehicle.
pub fn table(rows: &[Handling]) -> String {
    let mut out = format!(
        "{:<14} {:>6} {:>18} {:>12} {:>16} {:>20} {:>16}  {}\n",
        "vehicle",
        "km/h",
        "understeer deg/g",
        "roll deg/g",
        "side slip deg/g",
        "char./crit. km/h",
        "steady limit g",
        "limit"
    );
    for h in rows {
        let speed = match (h.characteristic_speed_kmh, h.critical_speed_kmh) {
            (Some(v), _) => format!("{v:.1} (char.)"),
            (_, Some(v)) => format!("{v:.1} (crit.)"),
            _ => "neutral".to_string(),
        };
        out.push_str(&format!(
            "{:<14} {:>6.1} {:>18.3} {:>12.3} {:>16.3} {:>20} {:>16.4}  {}\n",
            h.vehicle,
            h.speed_kmh,
            h.understeer_gradient_deg_per_g,
            h.roll_gradient_deg_per_g,
            h.sideslip_gradient_deg_per_g,
            speed,
            h.steady_limit_g,
            match h.limited_by {
                Limit::Tips => "tips",
                Limit::Slides => "slides",
            }
        ));
    }
    out
}
