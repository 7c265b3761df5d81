//! Rollover thresholds: the lowest value of one parameter at which a run meets a
//! criterion (rollover, wheel lift, or |RI| ≥ x), found by a coarse scan that brackets the
//! first crossing — the peak |RI| of a manoeuvre need not grow monotonically with speed —
//! and bisection of that bracket to a tolerance. Pure and sequential: the same inputs
//! give the same sequence of simulations.

use crate::sim::RunSummary;
use serde::{Deserialize, Serialize};
use std::fmt;

/// What counts as reaching the threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Criterion {
    /// Both wheels of one side unloaded (|RI| = 1).
    Rollover,
    /// Some wheel unloaded.
    WheelLift,
    /// Peak |RI| at least this value.
    RiAtLeast(f64),
    /// A closed-loop lane change that fails: a cone struck, or a rollover. The search
    /// then finds the lowest speed that fails; the bracket's lower end is the highest
    /// speed seen to pass.
    ConeStrike,
}

impl Criterion {
    /// Whether a run's summary meets the criterion.
    pub fn met(&self, s: &RunSummary) -> bool {
        match self {
            Criterion::Rollover => s.rollover,
            Criterion::WheelLift => s.wheel_lift_time_s.is_some(),
            Criterion::RiAtLeast(x) => s.peak_ri >= *x,
            Criterion::ConeStrike => s.lane.is_none_or(|l| !l.passed),
        }
    }

    /// Builds a criterion from its name (and the RI level for `ri_at_least`).
    pub fn parse(name: &str, ri: Option<f64>) -> Result<Self, CriterionError> {
        use crate::model::quantity::Choice;
        match CriterionKind::from_name(name) {
            Some(kind) => Self::new(kind, ri),
            None => Err(CriterionError::Unknown(name.to_string())),
        }
    }

    /// The criterion `kind`, with the RI level `ri` that `ri_at_least` needs and no other
    /// takes.
    pub fn new(kind: CriterionKind, ri: Option<f64>) -> Result<Self, CriterionError> {
        match (kind, ri) {
            (CriterionKind::Rollover, None) => Ok(Criterion::Rollover),
            (CriterionKind::WheelLift, None) => Ok(Criterion::WheelLift),
            (CriterionKind::ConeStrike, None) => Ok(Criterion::ConeStrike),
            (CriterionKind::RiAtLeast, Some(x)) if x > 0.0 && x <= 1.0 => Ok(Criterion::RiAtLeast(x)),
            (CriterionKind::RiAtLeast, Some(x)) => Err(CriterionError::LevelOutOfRange(x)),
            (CriterionKind::RiAtLeast, None) => Err(CriterionError::NoLevel),
            (other, Some(_)) => Err(CriterionError::LevelNotTaken(other)),
        }
    }
}

/// Why a criterion cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CriterionError {
    /// A name that is not a criterion.
    #[error("`{0}` is not a criterion: use rollover, wheel_lift, ri_at_least or cone_strike")]
    Unknown(String),
    /// An RI level outside (0, 1].
    #[error("ri_at_least = {0} is out of range: allowed is a number in (0, 1]")]
    LevelOutOfRange(f64),
    /// `ri_at_least` without its level.
    #[error("criterion ri_at_least needs the level: ri_at_least = x")]
    NoLevel,
    /// A level given to a criterion that takes none.
    #[error("ri_at_least does not go with criterion {}", crate::model::quantity::Choice::name(*.0))]
    LevelNotTaken(CriterionKind),
}

impl fmt::Display for Criterion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Criterion::Rollover => f.write_str("rollover"),
            Criterion::WheelLift => f.write_str("wheel_lift"),
            Criterion::RiAtLeast(x) => write!(f, "ri_at_least {x}"),
            Criterion::ConeStrike => f.write_str("cone_strike"),
        }
    }
}

/// The criteria by name (the RI level of `ri_at_least` given apart).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CriterionKind {
    /// Both wheels of one side unloaded (|RI| = 1).
    Rollover,
    /// Some wheel unloaded.
    WheelLift,
    /// Peak |RI| at least a level.
    RiAtLeast,
    /// An ISO 3888 run that strikes a cone or rolls over.
    ConeStrike,
}

impl crate::model::quantity::Choice for CriterionKind {
    const ALL: &'static [Self] = &[
        CriterionKind::Rollover,
        CriterionKind::WheelLift,
        CriterionKind::RiAtLeast,
        CriterionKind::ConeStrike,
    ];
    fn name(self) -> &'static str {
        match self {
            CriterionKind::Rollover => "rollover",
            CriterionKind::WheelLift => "wheel_lift",
            CriterionKind::RiAtLeast => "ri_at_least",
            CriterionKind::ConeStrike => "cone_strike",
        }
    }
    fn doc(self) -> &'static str {
        match self {
            CriterionKind::Rollover => "Both wheels of one side unloaded (|RI| = 1).",
            CriterionKind::WheelLift => "Some wheel unloaded.",
            CriterionKind::RiAtLeast => "Peak |RI| at least ri_at_least.",
            CriterionKind::ConeStrike => {
                "An ISO 3888 run that strikes a cone or rolls over: the search gives the highest \
                 entry speed that passes (the bracket's lower end)."
            }
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            CriterionKind::WheelLift => &["wheel-lift"],
            CriterionKind::RiAtLeast => &["ri-at-least"],
            CriterionKind::ConeStrike => &["cone-strike"],
            CriterionKind::Rollover => &[],
        }
    }
}

/// A search along one axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Search {
    /// Start of the range.
    pub lo: f64,
    /// End of the range.
    pub hi: f64,
    /// Width of the final bracket.
    pub tolerance: f64,
    /// Points of the coarse scan, both ends included (≥ 2).
    pub scan_points: usize,
    /// The criterion.
    pub criterion: Criterion,
}

/// Default number of coarse-scan points.
pub const DEFAULT_SCAN_POINTS: usize = 17;

/// How a search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The criterion is met inside the range.
    Found,
    /// Met already at the range's start: the threshold is at or below it, and no value
    /// was seen not to meet it. The bound is the bracket's upper end.
    BelowRange,
    /// Not met anywhere the scan looked.
    NotReached,
    /// A simulation failed.
    Failed,
}

impl Status {
    /// The name written to outputs.
    pub fn name(self) -> &'static str {
        match self {
            Status::Found => "found",
            Status::BelowRange => "below_range",
            Status::NotReached => "not_reached",
            Status::Failed => "failed",
        }
    }
}

/// The result of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// How it ended.
    pub status: Status,
    /// The lowest value found to meet the criterion (the bracket's upper end); `None`
    /// unless [`Status::Found`].
    pub value: Option<f64>,
    /// The final bracket [not met, met] (the whole range if not reached; [−∞, lo] below
    /// the range, where nothing was seen not to meet the criterion).
    pub bracket: [f64; 2],
    /// Simulations spent.
    pub simulations: u32,
    /// The run at the lowest value seen to meet the criterion (`value`, or the range's
    /// start below the range).
    pub at_threshold: Option<RunSummary>,
    /// Why it failed.
    pub message: Option<String>,
}

/// Searches `[lo, hi]` for the lowest value where `run(x)` meets the criterion.
pub fn search<E: std::fmt::Display>(
    s: &Search,
    mut run: impl FnMut(f64) -> Result<RunSummary, E>,
) -> Outcome {
    let mut sims = 0u32;
    let mut eval = |x: f64| {
        sims += 1;
        run(x).map_err(|e| format!("at {x}: {e}"))
    };
    let failed = |sims, message: String, bracket| Outcome {
        status: Status::Failed,
        value: None,
        bracket,
        simulations: sims,
        at_threshold: None,
        message: Some(message),
    };
    let n = s.scan_points.max(2);
    let mut prev = s.lo;
    let mut bracket = None;
    for k in 0..n {
        let x = if k == n - 1 {
            s.hi
        } else {
            crate::model::units::tidy(s.lo + (s.hi - s.lo) * k as f64 / (n - 1) as f64)
        };
        match eval(x) {
            Err(e) => return failed(sims, e, [s.lo, s.hi]),
            Ok(r) if s.criterion.met(&r) => {
                bracket = Some((prev, x, r, k == 0));
                break;
            }
            Ok(_) => prev = x,
        }
    }
    let Some((mut a, mut b, mut at, at_start)) = bracket else {
        return not_reached(s, sims);
    };
    if at_start {
        return below_range(s, sims, at);
    }
    while b - a > s.tolerance {
        let m = 0.5 * (a + b);
        match eval(m) {
            Err(e) => return failed(sims, e, [a, b]),
            Ok(r) if s.criterion.met(&r) => {
                b = m;
                at = r;
            }
            Ok(_) => a = m,
        }
    }
    Outcome {
        status: Status::Found,
        value: Some(b),
        bracket: [a, b],
        simulations: sims,
        at_threshold: Some(at),
        message: None,
    }
}

impl Outcome {
    /// The lowest value seen to meet the criterion: the threshold where found, the
    /// range's start (an upper bound of the threshold) below the range.
    pub fn lowest_met(&self) -> Option<f64> {
        match self.status {
            Status::Found => self.value,
            Status::BelowRange => Some(self.bracket[1]),
            Status::NotReached | Status::Failed => None,
        }
    }
}

/// The outcome of a scan that never met the criterion.
fn not_reached(s: &Search, sims: u32) -> Outcome {
    Outcome {
        status: Status::NotReached,
        value: None,
        bracket: [s.lo, s.hi],
        simulations: sims,
        at_threshold: None,
        message: None,
    }
}

/// The outcome of a scan that met the criterion at its first point, the range's start:
/// no threshold, only the bound `lo` it is at or below.
fn below_range(s: &Search, sims: u32, at: RunSummary) -> Outcome {
    Outcome {
        status: Status::BelowRange,
        value: None,
        bracket: [f64::NEG_INFINITY, s.lo],
        simulations: sims,
        at_threshold: Some(at),
        message: Some(format!(
            "met already at the start of the range ({}): the threshold is at or below it",
            s.lo
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn summary(ri: f64) -> RunSummary {
        RunSummary {
            peak_roll_deg: 0.0,
            peak_roll_time_s: 0.0,
            peak_ri: ri,
            peak_ri_time_s: 0.0,
            peak_ltr_front: 0.0,
            peak_ltr_rear: 0.0,
            min_fz_n: [0.0; 4],
            wheel_lift_time_s: None,
            rollover: ri >= 1.0,
            rollover_time_s: None,
            reversal_time_s: None,
            peak_ay_g: 0.0,
            peak_yaw_rate_deg_s: 0.0,
            peak_sideslip_deg: 0.0,
            t_final_s: 0.0,
            rhs_evals: 0,
            steps: 0,
            lane: None,
            tyre_outside_steps: None,
            speed: None,
            braking: None,
        }
    }

    fn search_ri(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> Outcome {
        let s = Search {
            lo,
            hi,
            tolerance: 1e-6,
            scan_points: DEFAULT_SCAN_POINTS,
            criterion: Criterion::Rollover,
        };
        search(&s, |x| Ok::<_, std::convert::Infallible>(summary(f(x))))
    }

    #[test]
    fn finds_a_monotone_threshold() {
        let o = search_ri(|x| x / 73.3, 0.0, 200.0);
        assert_eq!(o.status, Status::Found);
        assert!((o.value.unwrap() - 73.3).abs() <= 1e-6);
        assert!(o.bracket[1] - o.bracket[0] <= 1e-6);
        assert!(o.simulations < 40, "{}", o.simulations);
    }

    #[test]
    fn returns_the_first_of_two_crossings() {
        // Met on [30, 40] and again on [70, 200]; the answer is 30, not 70.
        let o = search_ri(|x| if (30.0..=40.0).contains(&x) || x >= 70.0 { 1.0 } else { 0.5 }, 0.0, 200.0);
        assert!((o.value.unwrap() - 30.0).abs() <= 1e-6, "{o:?}");
    }

    #[test]
    fn reports_not_reached() {
        let o = search_ri(|_| 0.9, 0.0, 10.0);
        assert_eq!(o.status, Status::NotReached);
        assert_eq!(o.value, None);
        assert_eq!(o.bracket, [0.0, 10.0]);
        assert_eq!(o.simulations, DEFAULT_SCAN_POINTS as u32);
    }

    #[test]
    fn met_at_the_start_is_below_the_range_not_found() {
        let o = search_ri(|_| 1.0, 5.0, 10.0);
        assert_eq!((o.status, o.value, o.simulations), (Status::BelowRange, None, 1));
        assert_eq!(o.bracket, [f64::NEG_INFINITY, 5.0]);
        assert_eq!((o.lowest_met(), o.status.name()), (Some(5.0), "below_range"));
        assert!(o.at_threshold.is_some(), "the run at the bound is kept");
        assert!(o.message.unwrap().contains("at or below"));
    }

    #[test]
    fn failures_are_reported_with_the_value() {
        let s = Search { lo: 0.0, hi: 1.0, tolerance: 1e-3, scan_points: 3, criterion: Criterion::WheelLift };
        let o = search(&s, |x| if x > 0.4 { Err("blew up") } else { Ok(summary(0.0)) });
        assert_eq!(o.status, Status::Failed);
        assert_eq!(o.message.as_deref(), Some("at 0.5: blew up"));
    }

    #[test]
    fn criteria_parse_with_clear_errors() {
        assert_eq!(Criterion::parse("rollover", None), Ok(Criterion::Rollover));
        assert_eq!(Criterion::parse("ri_at_least", Some(0.8)), Ok(Criterion::RiAtLeast(0.8)));
        assert!(Criterion::parse("ri_at_least", Some(1.5)).unwrap_err().to_string().contains("(0, 1]"));
        assert!(Criterion::parse("tipping", None)
            .unwrap_err()
            .to_string()
            .contains("use rollover, wheel_lift, ri_at_least or cone_strike"));
        let wrong = Criterion::new(CriterionKind::WheelLift, Some(0.5)).unwrap_err();
        assert_eq!(wrong.to_string(), "ri_at_least does not go with criterion wheel_lift");
        assert!(Criterion::RiAtLeast(0.9).met(&summary(0.95)));
        assert_eq!(Criterion::parse("cone-strike", None), Ok(Criterion::ConeStrike));
        assert!(Criterion::ConeStrike.met(&summary(0.5)), "an open-loop run has no lane to pass");
    }
}
