//! The manoeuvre kinds by name, and the choices some of them take (the direction of an
//! ISO 3888 track, the fishhook's reversal).

use crate::model::course::Standard;
use crate::model::quantity::Choice;
use serde::{Deserialize, Serialize};
use std::fmt;
/// Road-wheel amplitude (deg) of the paper's case 1 that gives its 4.84° peak roll at
/// 60 km/h, h = 0.55 m, body kinematics (reproduce: docs/guide/thresholds.md, "The paper's cases").
pub const CASE1_AMPLITUDE_DEG: f64 = 5.049840;
/// Road-wheel amplitude (deg) of case 2 for its 5.47° peak roll at 60 km/h.
pub const CASE2_AMPLITUDE_DEG: f64 = 8.263358;
/// Road-wheel amplitude (deg) of case 3 for its 5.84° peak roll at 60 km/h.
pub const CASE3_AMPLITUDE_DEG: f64 = 6.662363;

/// Manoeuvre kinds by name (read with [`ManoeuvreKind::parse`]: a hyphen may stand for
/// an underscore).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum ManoeuvreKind {
    /// The paper's case 1 (J-turn, 1 s ramp).
    Case1,
    /// The paper's case 2 (J-turn, 0.5 s ramp).
    Case2,
    /// The paper's case 3 (one 0.5 Hz sine period).
    Case3,
    /// A ramp (J-turn) with its own start and duration.
    Ramp,
    /// A sine with its own frequency, start and number of cycles.
    Sine,
    /// A table of time/angle samples from a CSV file.
    Table,
    /// NHTSA slowly increasing steer: a 13.5°/s handwheel ramp (to 270°).
    SlowlyIncreasingSteer,
    /// ISO 7401 step steer: a fast ramp to the amplitude, held.
    StepSteer,
    /// FMVSS 126 sine with dwell: 0.7 Hz, 0.5 s dwell at the second peak.
    SineWithDwell,
    /// Open-loop double lane change: a sine period, a pause, the mirrored period.
    DoubleLaneChange,
    /// NHTSA fishhook: 720°/s to +A, a dwell or roll-rate reversal, to −A, held 3 s.
    Fishhook,
    /// ISO 3888-1 double lane change, closed loop: a driver steers through the cones.
    #[serde(rename = "iso3888_1")]
    Iso3888_1,
    /// ISO 3888-2 obstacle avoidance ("moose" test), closed loop.
    #[serde(rename = "iso3888_2")]
    Iso3888_2,
    /// ISO 7975 braking in a turn: the steer of a steady circle of `radius_m`, held, then
    /// a braking demand.
    BrakingInTurn,
}

impl ManoeuvreKind {
    /// Every kind, in a fixed order.
    pub const ALL: [ManoeuvreKind; 14] = [
        ManoeuvreKind::Case1,
        ManoeuvreKind::Case2,
        ManoeuvreKind::Case3,
        ManoeuvreKind::Ramp,
        ManoeuvreKind::Sine,
        ManoeuvreKind::Table,
        ManoeuvreKind::SlowlyIncreasingSteer,
        ManoeuvreKind::StepSteer,
        ManoeuvreKind::SineWithDwell,
        ManoeuvreKind::DoubleLaneChange,
        ManoeuvreKind::Fishhook,
        ManoeuvreKind::Iso3888_1,
        ManoeuvreKind::Iso3888_2,
        ManoeuvreKind::BrakingInTurn,
    ];

    /// The kind's name in specs, flags and columns.
    pub fn name(self) -> &'static str {
        match self {
            ManoeuvreKind::Case1 => "case1",
            ManoeuvreKind::Case2 => "case2",
            ManoeuvreKind::Case3 => "case3",
            ManoeuvreKind::Ramp => "ramp",
            ManoeuvreKind::Sine => "sine",
            ManoeuvreKind::Table => "table",
            ManoeuvreKind::SlowlyIncreasingSteer => "slowly_increasing_steer",
            ManoeuvreKind::StepSteer => "step_steer",
            ManoeuvreKind::SineWithDwell => "sine_with_dwell",
            ManoeuvreKind::DoubleLaneChange => "double_lane_change",
            ManoeuvreKind::Fishhook => "fishhook",
            ManoeuvreKind::Iso3888_1 => "iso3888_1",
            ManoeuvreKind::Iso3888_2 => "iso3888_2",
            ManoeuvreKind::BrakingInTurn => "braking_in_turn",
        }
    }

    /// The ISO 3888 track of a closed-loop kind.
    pub fn standard(self) -> Option<Standard> {
        match self {
            ManoeuvreKind::Iso3888_1 => Some(Standard::Iso3888_1),
            ManoeuvreKind::Iso3888_2 => Some(Standard::Iso3888_2),
            _ => None,
        }
    }

    /// Parses a kind name.
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.replace('-', "_");
        Self::ALL.into_iter().find(|k| k.name() == s)
    }

    /// The names of all kinds, for messages.
    pub fn names() -> String {
        Self::ALL.map(|k| k.name()).join(", ")
    }

    /// What to say of `s`, which names no kind: the nearest kind where one is close, and
    /// every kind once.
    pub fn unknown(s: &str) -> String {
        let names = Self::ALL.map(|k| k.name());
        match crate::scenario::input::locate::nearest(&[s, &s.replace('-', "_")], names) {
            Some(n) => format!("`{s}` is not a manoeuvre: did you mean `{n}`? (kinds: {})", Self::names()),
            None => format!("`{s}` is not a manoeuvre: use one of {}", Self::names()),
        }
    }

    /// The road-wheel amplitude used when none is given, if the kind has a fixed one.
    pub fn default_amplitude_deg(self) -> Option<f64> {
        match self {
            ManoeuvreKind::Case1 => Some(CASE1_AMPLITUDE_DEG),
            ManoeuvreKind::Case2 => Some(CASE2_AMPLITUDE_DEG),
            ManoeuvreKind::Case3 => Some(CASE3_AMPLITUDE_DEG),
            _ => None,
        }
    }
}

impl Choice for ManoeuvreKind {
    const ALL: &'static [Self] = &ManoeuvreKind::ALL;
    fn name(self) -> &'static str {
        ManoeuvreKind::name(self)
    }
    fn doc(self) -> &'static str {
        use ManoeuvreKind as K;
        match self {
            K::Case1 => "The paper's case 1: a J-turn, 1 s ramp (its amplitude 5.05° unless given).",
            K::Case2 => "The paper's case 2: a J-turn, 0.5 s ramp (8.26°).",
            K::Case3 => "The paper's case 3: one 0.5 Hz sine period (6.66°).",
            K::Ramp => "Ramp (J-turn): start_s, duration_s, amplitude_deg.",
            K::Sine => "Sine: frequency_hz, start_s, cycles, amplitude_deg.",
            K::Table => "Time/angle samples from a CSV file (table), columns t_s, delta_deg.",
            K::SlowlyIncreasingSteer => {
                "NHTSA slowly increasing steer: handwheel_rate_deg_s (13.5) to a cap (270° handwheel)."
            }
            K::StepSteer => "ISO 7401 step steer: handwheel_rate_deg_s (500) to the amplitude, held.",
            K::SineWithDwell => {
                "FMVSS 126 sine with dwell: frequency_hz (0.7), dwell_s (0.5); A = 6.5 δ_0.3g (≤ 270°)."
            }
            K::DoubleLaneChange => "Open-loop double lane change: frequency_hz (0.5), pause_s (1).",
            K::Fishhook => {
                "NHTSA fishhook: 720°/s, reversal roll_rate|fixed, dwell_s, hold_s; A = 6.5 δ_0.3g."
            }
            K::Iso3888_1 => {
                "ISO 3888-1 double lane change, closed loop: a driver steers (preview_time_s, ...)."
            }
            K::Iso3888_2 => "ISO 3888-2 obstacle avoidance (\"moose\"), closed loop: a driver steers.",
            K::BrakingInTurn => {
                "ISO 7975 braking in a turn: the steady steer of radius_m (100), then brake_decel_g from speed_start_s (5)."
            }
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        use ManoeuvreKind as K;
        match self {
            K::SlowlyIncreasingSteer => &["slowly-increasing-steer"],
            K::StepSteer => &["step-steer"],
            K::SineWithDwell => &["sine-with-dwell"],
            K::DoubleLaneChange => &["double-lane-change"],
            K::Iso3888_1 => &["iso3888-1"],
            K::Iso3888_2 => &["iso3888-2"],
            K::BrakingInTurn => &["braking-in-turn"],
            _ => &[],
        }
    }
}

impl<'de> Deserialize<'de> for ManoeuvreKind {
    /// A kind's name (or its hyphenated spelling); any other text is refused with
    /// [`ManoeuvreKind::unknown`], which lists each kind once.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        Self::parse(&s).ok_or_else(|| serde::de::Error::custom(Self::unknown(&s)))
    }
}

impl fmt::Display for ManoeuvreKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which way an ISO 3888 track turns first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// First lane change to the left (the standard's layout).
    Left,
    /// The mirror image.
    Right,
}

impl Choice for Direction {
    const ALL: &'static [Self] = &[Direction::Left, Direction::Right];
    fn name(self) -> &'static str {
        match self {
            Direction::Left => "left",
            Direction::Right => "right",
        }
    }
    fn doc(self) -> &'static str {
        match self {
            Direction::Left => "The standard's layout.",
            Direction::Right => "Its mirror image.",
        }
    }
}

/// NHTSA's default amplitude of the fishhook and the sine with dwell: 6.5 × δ_0.3g.
pub const NHTSA_AMPLITUDE_X_DELTA03G: f64 = 6.5;

/// The most handwheel amplitude FMVSS 126 uses for the sine with dwell (deg).
pub const SINE_WITH_DWELL_MAX_HANDWHEEL_DEG: f64 = 270.0;

/// How a fishhook reverses, as written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReversalKind {
    /// After a fixed dwell (`dwell_s`, default 0.25 s).
    Fixed,
    /// When the roll rate falls to `roll_rate_trigger_deg_s` (default 1.5°/s).
    #[serde(alias = "roll-rate")]
    RollRate,
}

impl Choice for ReversalKind {
    const ALL: &'static [Self] = &[ReversalKind::Fixed, ReversalKind::RollRate];
    fn name(self) -> &'static str {
        match self {
            ReversalKind::Fixed => "fixed",
            ReversalKind::RollRate => "roll_rate",
        }
    }
    fn doc(self) -> &'static str {
        match self {
            ReversalKind::Fixed => "After a fixed dwell (dwell_s, default 0.25 s).",
            ReversalKind::RollRate => "When the roll rate falls to roll_rate_trigger_deg_s (default 1.5°/s).",
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            ReversalKind::RollRate => &["roll-rate"],
            ReversalKind::Fixed => &[],
        }
    }
}
