//! Unknown keys in a spec, every one at once: the spec is read with `serde_ignored`,
//! which reports each key no field takes instead of stopping at the first, and each is
//! answered with the keys allowed where it stands and the nearest one as a suggestion.

use super::locate::{nearest, KeyPath, Seg};
use super::spec::{
    AxisSpec, CalibrateSection, GridSpec, SampleParamSpec, SampleSection, SensitivitySection, SimSection,
    SpecFile, ThresholdSection, TraceSection,
};
use crate::scenario::ManoeuvreSpec;
use serde::de::{self, Deserialize, Visitor};
use std::fmt;

/// Parses `text` into a spec, collecting every unknown key (outside `[vehicle]`, whose
/// keys are vehicle parameters, checked with the plan).
pub fn parse_collecting(text: &str) -> (Result<SpecFile, toml::de::Error>, Vec<KeyPath>) {
    let mut unknown = Vec::new();
    let spec = toml::Deserializer::parse(text)
        .and_then(|de| serde_ignored::deserialize(de, |p| unknown.push(key_path(&p))));
    (spec, unknown)
}

/// What to say of unknown key `path`: the keys allowed there, with the nearest first.
pub fn unknown_message(path: &KeyPath) -> String {
    let known = known_at(path);
    let Some(Seg::Key(word)) = path.0.last() else {
        return "is not a key of the spec".into();
    };
    let allowed = known.join(", ");
    match nearest(&[word.as_str()], known.iter().copied()) {
        Some(s) => format!("is not a key here: did you mean `{s}`? (allowed: {allowed})"),
        None if known.is_empty() => "is not a key of the spec".into(),
        None => format!("is not a key here (allowed: {allowed})"),
    }
}

fn key_path(p: &serde_ignored::Path<'_>) -> KeyPath {
    fn walk(p: &serde_ignored::Path<'_>, out: &mut Vec<Seg>) {
        use serde_ignored::Path;
        match p {
            Path::Root => {}
            Path::Seq { parent, index } => {
                walk(parent, out);
                out.push(Seg::Index(*index));
            }
            Path::Map { parent, key } => {
                walk(parent, out);
                out.push(Seg::Key(key.clone()));
            }
            Path::Some { parent } | Path::NewtypeStruct { parent } | Path::NewtypeVariant { parent } => {
                walk(parent, out)
            }
        }
    }
    let mut segs = Vec::new();
    walk(p, &mut segs);
    KeyPath(segs)
}

/// The keys the table holding `path`'s last key takes.
fn known_at(path: &KeyPath) -> &'static [&'static str] {
    let parent: Vec<&Seg> = path.0.iter().take(path.0.len().saturating_sub(1)).collect();
    let key = |s: &Seg, k: &str| matches!(s, Seg::Key(x) if x == k);
    let index = |s: &Seg| matches!(s, Seg::Index(_));
    match parent.as_slice() {
        [] => fields_of::<SpecFile>(),
        [s] if key(s, "sim") => fields_of::<SimSection>(),
        [s] if key(s, "trace") => fields_of::<TraceSection>(),
        [s] if key(s, "threshold") => fields_of::<ThresholdSection>(),
        [s] if key(s, "calibrate") => fields_of::<CalibrateSection>(),
        [s] if key(s, "manoeuvre") => fields_of::<ManoeuvreSpec>(),
        [s] if key(s, "sample") => fields_of::<SampleSection>(),
        [s] if key(s, "sensitivity") => fields_of::<SensitivitySection>(),
        [s, p, i] if key(s, "sample") && key(p, "param") && index(i) => fields_of::<SampleParamSpec>(),
        [a, i] if key(a, "axis") && index(i) => fields_of::<AxisSpec>(),
        [g, i] if key(g, "grid") && index(i) => fields_of::<GridSpec>(),
        [g, i, a, j] if key(g, "grid") && index(i) && key(a, "axis") && index(j) => fields_of::<AxisSpec>(),
        _ => &[],
    }
}

/// The field names serde's derive gives a struct: asked of it through a deserializer
/// that answers only `deserialize_struct`.
fn fields_of<T: Deserialize<'static>>() -> &'static [&'static str] {
    match T::deserialize(Probe) {
        Err(Fields(f)) => f,
        Ok(_) => &[],
    }
}

#[derive(Debug)]
struct Fields(&'static [&'static str]);

impl fmt::Display for Fields {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "fields {:?}", self.0)
    }
}

impl std::error::Error for Fields {}

impl de::Error for Fields {
    fn custom<T: fmt::Display>(_: T) -> Self {
        Fields(&[])
    }
}

struct Probe;

impl<'de> de::Deserializer<'de> for Probe {
    type Error = Fields;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Fields> {
        Err(Fields(&[]))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Fields> {
        Err(Fields(fields))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_unknown_key_is_found_at_once() {
        let text = "name = \"x\"\nnmae = 1\n[manoeuvre]\nkind = \"case2\"\namplitud_deg = 3\n\
                    [sim]\nt_ends = 3\n[[axis]]\nparam = \"speed_kmh\"\nvalues = [1]\nstepp = 2\n\
                    [[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nvaluse = [1]\n";
        let (spec, unknown) = parse_collecting(text);
        let mut paths: Vec<String> = unknown.iter().map(|p| p.to_string()).collect();
        paths.sort();
        assert_eq!(
            paths,
            ["axis[0].stepp", "grid[0].axis[0].valuse", "manoeuvre.amplitud_deg", "nmae", "sim.t_ends"]
        );
        let unknown: Vec<KeyPath> = paths.iter().map(|p| KeyPath::parse(p)).collect();
        assert!(spec.is_ok(), "unknown keys are not parse errors");
        let said: Vec<String> = unknown.iter().map(unknown_message).collect();
        for (said, want) in said.iter().zip(["step", "values", "amplitude_deg", "name", "t_end_s"]) {
            assert!(said.contains(&format!("did you mean `{want}`?")), "{said}");
        }
    }

    #[test]
    fn far_off_words_get_the_list_only() {
        let p = KeyPath::parse("sim.colour");
        let m = unknown_message(&p);
        assert!(!m.contains("did you mean") && m.contains("t_end_s"), "{m}");
    }
}
