//! The manoeuvre kinds by name, and the choices some of them take (the direction of an
//! ISO 3888 track, the fishhook's reversal).

use crate::model::course::Standard;
use crate::model::quantity::Choice;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The fishhook's default roll-rate trigger of the reversal (deg/s), written once as a
/// literal so that fixed texts (choice docs, help) can `concat!` it; the registry's entry
/// and every number read [`ROLL_RATE_TRIGGER_DEFAULT_DEG_S`].
macro_rules! roll_rate_trigger_default_deg_s {
    () => {
        1.5
    };
}
pub(crate) use roll_rate_trigger_default_deg_s;

/// The fishhook's default roll-rate trigger of the reversal (deg/s).
pub const ROLL_RATE_TRIGGER_DEFAULT_DEG_S: f64 = roll_rate_trigger_default_deg_s!();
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
    #[doc = concat!(
        "When the roll rate falls to `roll_rate_trigger_deg_s` (default ",
        roll_rate_trigger_default_deg_s!(),
        "°/s)."
    )]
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
            ReversalKind::RollRate => concat!(
                "When the roll rate falls to roll_rate_trigger_deg_s (default ",
                roll_rate_trigger_default_deg_s!(),
                "°/s)."
            ),
        }
    }
    fn aliases(self) -> &'static [&'static str] {
        match self {
            ReversalKind::RollRate => &["roll-rate"],
            ReversalKind::Fixed => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether `line` holds `number` as a whole number (not a part of `11.5` or `1.55`).
    fn states(line: &str, number: &str) -> bool {
        line.match_indices(number).any(|(at, _)| {
            let before = line[..at].chars().next_back();
            let after = line[at + number.len()..].chars().next();
            let digit_or_dot = |c: Option<char>| c.is_some_and(|c| c.is_ascii_digit() || c == '.');
            !digit_or_dot(before) && !digit_or_dot(after)
        })
    }

    /// The places in the crate's sources that write the fishhook's default trigger (file,
    /// line, text): a line with the default's digits that names the trigger or follows
    /// within four lines one that does.
    fn places_of_the_trigger_default() -> Vec<String> {
        let digits = ROLL_RATE_TRIGGER_DEFAULT_DEG_S.to_string();
        let names = ["roll_rate_trigger", "roll-rate trigger", "roll rate falls to"];
        let mut places = Vec::new();
        let mut dirs = vec![std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src")];
        while let Some(dir) = dirs.pop() {
            for path in std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()) {
                if path.is_dir() {
                    dirs.push(path);
                    continue;
                }
                let text = std::fs::read_to_string(&path).unwrap();
                let lines: Vec<&str> = text.lines().collect();
                for (i, line) in lines.iter().enumerate() {
                    if !names.iter().any(|n| line.to_lowercase().contains(n)) {
                        continue;
                    }
                    for (j, l) in
                        lines.iter().enumerate().take(i + 5).skip(i).filter(|(_, l)| states(l, &digits))
                    {
                        places.push(format!("{}:{}: {}", path.display(), j + 1, l.trim()));
                    }
                }
            }
        }
        places.sort();
        places.dedup();
        places
    }

    #[test]
    fn the_fishhook_trigger_default_is_written_once() {
        let places = places_of_the_trigger_default();
        assert_eq!(places.len(), 1, "the default is written in more than one place: {places:#?}");
        // The one place is the literal of `roll_rate_trigger_default_deg_s!`, alone on its line.
        let literal = format!(": {ROLL_RATE_TRIGGER_DEFAULT_DEG_S}");
        assert!(places[0].contains("scenario/kind.rs:") && places[0].ends_with(&literal), "{places:?}");
        let entry = super::super::manoeuvre::ROLL_RATE_TRIGGER_DEG_S;
        assert_eq!(entry.setting.default, ROLL_RATE_TRIGGER_DEFAULT_DEG_S);
        let doc = ReversalKind::RollRate.doc();
        assert!(doc.contains(&format!("(default {ROLL_RATE_TRIGGER_DEFAULT_DEG_S}°/s)")), "{doc}");
    }
}
