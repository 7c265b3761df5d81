//! Steady-state handling at one speed (`rollsweep handling`): the handling diagram — the
//! road-wheel angle, roll and side slip of every steady turn from straight running up to
//! the highest steady lateral acceleration — and the linear-range gradients an engineer
//! quotes (understeer, roll, side slip; characteristic or critical speed). Every point is
//! a steady turn of the full dynamic model ([`crate::model::turn`]).

use super::Error;
use crate::model::params::VehicleParams;
use crate::model::turn::{Condition, Continuation, SteadyTurn};
use crate::scenario::vehicles::NamedVehicle;
use serde::Serialize;

/// Spacing of the diagram's points (g).
pub const STEP_G: f64 = 0.01;
/// Lateral acceleration at which the linear-range gradients are read (g): small enough for
/// the tyres and load transfer to be linear, large enough to be far above round-off.
pub const LINEAR_G: f64 = 0.01;
/// How closely the steady limit is located (g).
pub const LIMIT_TOLERANCE_G: f64 = 1e-4;
/// Lowest speed of the analysis (km/h).
pub const MIN_SPEED_KMH: f64 = 20.0;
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
    /// The largest real part of the eigenvalues of the motion about this turn (1/s):
    /// negative, since the diagram keeps to stable turns; its distance from zero is the
    /// stability margin.
    pub growth_rate_1_s: f64,
}

/// What ends the steady turns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Limit {
    /// The inner wheels lift (|RI| = 1): the car tips before its tyres saturate.
    Tips,
    /// The tyres saturate: no steady turn at a higher lateral acceleration; more steer
    /// gives less (the car plows, still stable).
    Slides,
    /// The steady turn turns unstable (an eigenvalue of the linearised motion crosses
    /// zero): the car spins out. Above an oversteering car's critical speed this is so at
    /// 0 g already, and the limit is 0.
    Spins,
}

impl Limit {
    /// The name in tables and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Limit::Tips => "tips",
            Limit::Slides => "slides",
            Limit::Spins => "spins",
        }
    }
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
    /// Whether a wheel is off the ground at the limit or just past it. With `spins`, the
    /// lift is what ended the stable turns: that axle's cornering stiffness drops.
    pub wheel_lift_at_limit: bool,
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
            growth_rate_1_s: t.growth_rate_1_s,
        }
    }
}

/// The turns a slowly increasing steer passes through: stable ones, each with more steer
/// than the last (a solution with less is on another branch).
struct Follow {
    turns: Continuation,
    /// The last turn's steer (rad).
    delta_rad: f64,
    /// The turn last refused (`None`: none, or no turn found): near the limit, whether it
    /// is unstable tells spinning from sliding.
    refused: Option<SteadyTurn>,
    g: f64,
}

impl Follow {
    fn step(&mut self, ay_g: f64) -> Option<SteadyTurn> {
        let last = self.delta_rad;
        let accept = |t: &SteadyTurn| t.growth_rate_1_s < 0.0 && t.delta_rad > last;
        match self.turns.solve_where(Condition::LateralAcceleration { ay_m_per_s2: ay_g * self.g }, accept) {
            Ok(t) => {
                self.delta_rad = t.delta_rad;
                Some(t)
            }
            Err(refused) => {
                self.refused = refused;
                None
            }
        }
    }

    fn unstable(&self) -> bool {
        self.refused.is_some_and(|t| t.growth_rate_1_s >= 0.0)
    }
}

/// The handling diagram and gradients of `vehicle` at `speed_kmh`.
pub fn handling(vehicle: &NamedVehicle, speed_kmh: f64) -> Result<Handling, Error> {
    let p = &vehicle.params;
    check_inputs(p, speed_kmh)?;
    let g = p.gravity_m_per_s2;
    let no_turn = |ay_g: f64| Error::NoSteadyTurn { ay_g, speed_kmh };

    // Linear range: a_y → 0, where δ, φ and β grow in proportion to a_y, read from the
    // straight-running point (not zero where a tyre pulls at zero slip: a property file's
    // ply steer and conicity).
    let mut path = Follow { turns: Continuation::new(p, speed_kmh), delta_rad: 0.0, refused: None, g };
    let straight =
        path.turns.solve(Condition::LateralAcceleration { ay_m_per_s2: 0.0 }).ok_or_else(|| no_turn(0.0))?;
    let small = Continuation::new(p, speed_kmh)
        .solve(Condition::LateralAcceleration { ay_m_per_s2: LINEAR_G * g })
        .ok_or_else(|| no_turn(LINEAR_G))?;
    let (zero, linear) = (Point::of(&straight, p), Point::of(&small, p));
    let understeer = ((linear.road_wheel_deg - zero.road_wheel_deg) - linear.ackermann_deg) / LINEAR_G;
    let k_rad_per_ms2 = understeer.to_radians() / g;
    let speed = |l_over_k: f64| (l_over_k > 0.0).then(|| 3.6 * l_over_k.sqrt());
    let walk = walk_to_limit(&mut path, straight, p);
    let last = walk.points.last().expect("the straight-running point");
    Ok(Handling {
        vehicle: vehicle.name.clone(),
        speed_kmh,
        understeer_gradient_deg_per_g: understeer,
        roll_gradient_deg_per_g: (linear.roll_deg - zero.roll_deg) / LINEAR_G,
        sideslip_gradient_deg_per_g: (linear.sideslip_deg - zero.sideslip_deg) / LINEAR_G,
        characteristic_speed_kmh: speed(p.wheelbase_m() / k_rad_per_ms2),
        critical_speed_kmh: speed(-p.wheelbase_m() / k_rad_per_ms2),
        steady_limit_g: walk.limit_g,
        wheel_lift_at_limit: [Some(walk.last_turn), path.refused]
            .iter()
            .flatten()
            .any(|t| t.fz_n.iter().any(|&f| f <= 0.0)),
        limited_by: if last.ri.abs() > 0.999 {
            Limit::Tips
        } else if path.unstable() {
            Limit::Spins
        } else {
            Limit::Slides
        },
        points: walk.points,
    })
}

/// The vehicle is valid and the speed within the steady-state range.
fn check_inputs(p: &VehicleParams, speed_kmh: f64) -> Result<(), Error> {
    p.validate().map_err(Error::Vehicle)?;
    crate::sim::validate_speed(speed_kmh)?;
    if speed_kmh < MIN_SPEED_KMH {
        return Err(Error::TooSlowForHandling { speed_kmh, min_kmh: MIN_SPEED_KMH });
    }
    Ok(())
}

/// The diagram's points from straight running to the limit, the last turn found, and
/// the limit (g).
struct Walk {
    points: Vec<Point>,
    last_turn: SteadyTurn,
    limit_g: f64,
}

/// The diagram, continued from `straight` in steps of STEP_G; then the limit, bisected
/// from the last turn found (a step too far leaves the continuation where it was). It
/// keeps to the turns a slowly increasing steer passes through: stable ones, with more
/// steer than the last (a solution with less is on another branch). Whether the last
/// refusal near the limit was an unstable turn tells spinning from sliding.
fn walk_to_limit(path: &mut Follow, straight: SteadyTurn, p: &VehicleParams) -> Walk {
    let mut points = vec![Point::of(&straight, p)];
    let mut last_turn = straight;
    if straight.growth_rate_1_s >= 0.0 {
        path.refused = Some(straight);
    }
    let mut lo = 0.0;
    let mut hi = if path.unstable() { 0.0 } else { SEARCH_LIMIT_G };
    for i in 1.. {
        let ay_g = i as f64 * STEP_G;
        if ay_g > hi {
            break;
        }
        match path.step(ay_g) {
            Some(t) => {
                points.push(Point::of(&t, p));
                last_turn = t;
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
        match path.step(mid) {
            Some(t) => {
                lo = mid;
                at_limit = Some(t);
                last_turn = t;
            }
            None => hi = mid,
        }
    }
    if let Some(t) = at_limit {
        points.push(Point::of(&t, p));
    }
    Walk { points, last_turn, limit_g: lo }
}

/// The gradients and limits as a table, one line per vehicle.
pub fn table(rows: &[Handling]) -> String {
    let w = rows.iter().map(|h| h.vehicle.len()).chain([14]).max().unwrap_or(14);
    let mut out = format!(
        "{:<w$} {:>6} {:>18} {:>12} {:>16} {:>20} {:>16}  {}\n",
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
            "{:<w$} {:>6.1} {:>18.3} {:>12.3} {:>16.3} {:>20} {:>16.4}  {}\n",
            h.vehicle,
            h.speed_kmh,
            h.understeer_gradient_deg_per_g,
            h.roll_gradient_deg_per_g,
            h.sideslip_gradient_deg_per_g,
            speed,
            h.steady_limit_g,
            if h.wheel_lift_at_limit {
                format!("{}, wheel lift", h.limited_by.name())
            } else {
                h.limited_by.name().to_string()
            }
        ));
    }
    out
}
