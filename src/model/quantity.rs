//! What the parameter registry knows of one settable quantity: its key, unit, allowed
//! range, default and one-line doc, with how to read and write it in the struct that
//! holds it. Every layer that owns settable values (the vehicle, the driver, the
//! manoeuvre, the run) declares a table of [`Setting`]s over its own struct;
//! `scenario::registry` gathers the tables into the one list that the spec reader, the
//! command line, Python, `rollsweep params`, the Parquet metadata and the messages read.

use std::fmt;

/// The interval a parameter may take. Values must also be finite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Allowed {
    /// Strictly greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
    /// Any finite value.
    Finite,
    /// Inside `[lo, hi]`.
    Between(f64, f64),
    /// Inside `(lo, hi]`.
    AboveUpTo(f64, f64),
}

impl Allowed {
    /// Whether `v` lies in the interval (and is finite).
    pub fn contains(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Allowed::Positive => v > 0.0,
                Allowed::NonNegative => v >= 0.0,
                Allowed::Finite => true,
                Allowed::Between(lo, hi) => (lo..=hi).contains(&v),
                Allowed::AboveUpTo(lo, hi) => v > lo && v <= hi,
            }
    }

    /// The range in words with its unit: "a number in [0, 10] m" ("", "1" and "-", the
    /// marks of a ratio, add none).
    pub fn with_unit(&self, unit: &str) -> String {
        match unit {
            "" | "1" | "-" => self.to_string(),
            u => format!("{self} {u}"),
        }
    }
}

impl fmt::Display for Allowed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Allowed::Positive => write!(f, "a finite number > 0"),
            Allowed::NonNegative => write!(f, "a finite number >= 0"),
            Allowed::Finite => write!(f, "a finite number"),
            Allowed::Between(lo, hi) => write!(f, "a number in [{}, {}]", short(*lo), short(*hi)),
            Allowed::AboveUpTo(lo, hi) => write!(f, "a number in ({}, {}]", short(*lo), short(*hi)),
        }
    }
}

/// A bound as a person writes it: `1e-14` rather than fourteen zeros.
fn short(v: f64) -> String {
    match v != 0.0 && v.abs() < 1e-4 {
        true => format!("{v:e}"),
        false => v.to_string(),
    }
}

/// The description of a quantity, apart from where it is stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantity {
    /// The key in specs, `--set`, flags (with dashes), Python keywords and columns.
    pub key: &'static str,
    /// The unit in words (`N/m`, `deg/s`; `-` or `1` for a ratio).
    pub unit: &'static str,
    /// One line: what it is.
    pub doc: &'static str,
    /// The values it may take.
    pub allowed: Allowed,
}

impl Quantity {
    /// The allowed range in words, with the unit.
    pub fn allowed_text(&self) -> String {
        self.allowed.with_unit(self.unit)
    }
}

/// One settable number inside a struct `T`: its description, its default, and how to
/// read and write it. Optional fields read as `None` when unset.
pub struct Setting<T> {
    /// Key, unit, range and doc.
    pub quantity: Quantity,
    /// The value used when none is given.
    pub default: f64,
    /// Reads the value (`None`: not set, the default applies).
    pub get: fn(&T) -> Option<f64>,
    /// Writes the value (unchecked).
    pub set: fn(&mut T, f64),
}

impl<T> Setting<T> {
    /// The key.
    pub fn key(&self) -> &'static str {
        self.quantity.key
    }

    /// The value in `t`, or the default where it is unset.
    pub fn value(&self, t: &T) -> f64 {
        (self.get)(t).unwrap_or(self.default)
    }
}

impl<T> Clone for Setting<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Setting<T> {}

impl<T> fmt::Debug for Setting<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.quantity.key)
    }
}

/// A value picked by name from a fixed list (a kinematics, a kernel, a manoeuvre kind): the
/// names specs, flags and Python keywords write, each with the line listings show. The
/// command line reads every such flag through one adapter over this trait, so a choice is
/// declared once, with the type that holds it.
pub trait Choice: Copy + PartialEq + Send + Sync + 'static {
    /// Every choice, in the order listings show them.
    const ALL: &'static [Self];

    /// The name specs and flags write.
    fn name(self) -> &'static str;

    /// One line on what it is.
    fn doc(self) -> &'static str;

    /// Other spellings accepted for it (kebab-case forms of snake_case names).
    fn aliases(self) -> &'static [&'static str] {
        &[]
    }

    /// The choice written `s`: its name or one of its aliases.
    fn from_name(s: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|c| c.name() == s || c.aliases().contains(&s))
    }

    /// Every name, comma separated (for messages).
    fn names() -> String {
        Self::ALL.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
    }
}

/// A [`Choice`] as a user wrote it in a file: the text exactly as written (it is what a
/// spec stores and hashes) and the choice it names, if it names one. Reading a file never
/// fails on it, so a misspelt name is reported beside every other problem of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Named<T> {
    /// The text as written.
    pub text: String,
    /// The choice it names (`None` for a name that is not one).
    pub value: Option<T>,
}

impl<T: Choice> Named<T> {
    /// The choice `value`, spelt by its name.
    pub fn of(value: T) -> Self {
        Self { text: value.name().to_string(), value: Some(value) }
    }

    /// The choice written `text`, if it is one.
    pub fn parse(text: &str) -> Self {
        Self { text: text.to_string(), value: T::from_name(text) }
    }
}

impl<T> fmt::Display for Named<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl<T> serde::Serialize for Named<T> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl<'de, T: Choice> serde::Deserialize<'de> for Named<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        Ok(Self::parse(&text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_read_with_their_unit() {
        assert_eq!(Allowed::Between(0.0, 10.0).with_unit("m"), "a number in [0, 10] m");
        assert_eq!(Allowed::AboveUpTo(0.0, 10.0).with_unit("1"), "a number in (0, 10]");
        assert_eq!(Allowed::Between(1e-14, 1e-2).to_string(), "a number in [1e-14, 0.01]");
        assert!(!Allowed::Finite.contains(f64::NAN));
        assert!(!Allowed::AboveUpTo(0.0, 1.0).contains(0.0));
    }

    #[test]
    fn a_named_choice_keeps_its_spelling_and_its_meaning() {
        use crate::model::vehicle::Kernel;
        let written: Named<Kernel> = serde_json::from_str("\"scalar\"").unwrap();
        assert_eq!(written.value, Kernel::from_name("scalar"));
        assert_eq!(serde_json::to_string(&written).unwrap(), "\"scalar\"");
        let misspelt: Named<Kernel> = serde_json::from_str("\"scalr\"").unwrap();
        assert_eq!((misspelt.text.as_str(), misspelt.value), ("scalr", None));
        assert_eq!(Named::of(Kernel::ALL[0]).text, Kernel::ALL[0].name());
    }
}
