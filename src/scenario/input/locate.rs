//! Finding where a key sits in a TOML file, so that validation errors found after parsing
//! can still say `file:line:column`, and which known key a mistyped one most likely meant.

use std::fmt;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Seg {
    /// A table key.
    Key(String),
    /// An array index (0-based).
    Index(usize),
}

/// A path to a value in a TOML document, e.g. `grid[1].axis[0].step`.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct KeyPath(pub Vec<Seg>);

impl KeyPath {
    /// The root.
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path extended by a key.
    pub fn key(&self, k: &str) -> Self {
        let mut v = self.0.clone();
        v.push(Seg::Key(k.to_string()));
        Self(v)
    }

    /// This path extended by an index.
    pub fn index(&self, i: usize) -> Self {
        let mut v = self.0.clone();
        v.push(Seg::Index(i));
        Self(v)
    }

    /// Parses `a.b[2].c` (keys may not contain dots or brackets).
    pub fn parse(s: &str) -> Self {
        let mut segs = Vec::new();
        for part in s.split('.') {
            let (name, rest) = part.split_once('[').unwrap_or((part, ""));
            if !name.is_empty() {
                segs.push(Seg::Key(name.to_string()));
            }
            for idx in rest.split('[') {
                if let Some(n) = idx.trim_end_matches(']').parse().ok().filter(|_| !idx.is_empty()) {
                    segs.push(Seg::Index(n));
                }
            }
        }
        Self(segs)
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if i == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// A 1-based line and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineCol {
    /// Line (1-based).
    pub line: usize,
    /// Column in characters (1-based).
    pub col: usize,
}

/// Line and column of byte offset `pos` in `text`.
pub fn line_col(text: &str, pos: usize) -> LineCol {
    let mut pos = pos.min(text.len());
    while !text.is_char_boundary(pos) {
        pos -= 1;
    }
    let before = &text[..pos];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    LineCol { line, col }
}

/// Locates key paths in one document.
pub struct Locator<'a> {
    text: &'a str,
    root: Option<Spanned<DeTable<'a>>>,
}

impl<'a> Locator<'a> {
    /// Parses `text` for locating (a document that does not parse locates nothing).
    pub fn new(text: &'a str) -> Self {
        Self { text, root: DeTable::parse(text).ok() }
    }

    /// Where the value at `path` starts; for a missing key, the nearest existing parent.
    pub fn find(&self, path: &KeyPath) -> Option<LineCol> {
        let root = self.root.as_ref()?;
        let mut best = None;
        let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
        let mut array: Option<&[Spanned<DeValue<'_>>]> = None;
        for seg in &path.0 {
            let next: Option<&Spanned<DeValue<'_>>> = match (seg, table, array) {
                (Seg::Key(k), Some(t), _) => {
                    t.iter().find(|(key, _)| key.get_ref().as_ref() == k).map(|(_, v)| v)
                }
                (Seg::Index(i), _, Some(a)) => a.get(*i),
                _ => None,
            };
            let Some(v) = next else { break };
            best = Some(v.span().start);
            table = None;
            array = None;
            match v.get_ref() {
                DeValue::Table(t) => table = Some(t),
                DeValue::Array(a) => array = Some(a),
                _ => {}
            }
        }
        best.map(|p| line_col(self.text, p))
    }
}

/// The candidate closest to `word` (a key or name as written; any of its `spellings`,
/// such as the whole dotted path and its last part, may match), if one is close enough
/// to be a likely typo: Jaro–Winkler similarity above 0.8.
pub fn nearest<'a>(spellings: &[&str], candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (spellings.iter().map(|w| strsim::jaro_winkler(w, c)).fold(0.0, f64::max), c))
        .filter(|(score, _)| *score > 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str =
        "name = \"x\"\n[[grid]]\nname = \"a\"\n[[grid.axis]]\nparam = \"speed_kmh\"\nstep = 0\n";

    #[test]
    fn finds_nested_array_tables() {
        let loc = Locator::new(DOC);
        assert_eq!(loc.find(&KeyPath::parse("grid[0].axis[0].step")), Some(LineCol { line: 6, col: 8 }));
        assert_eq!(loc.find(&KeyPath::parse("name")), Some(LineCol { line: 1, col: 8 }));
    }

    #[test]
    fn missing_keys_fall_back_to_the_parent() {
        let loc = Locator::new(DOC);
        let at = loc.find(&KeyPath::parse("grid[0].axis[0].values")).unwrap();
        assert_eq!(at.line, 4, "the `[[grid.axis]]` header: {at:?}");
    }

    #[test]
    fn paths_print_and_parse() {
        let p = KeyPath::root().key("grid").index(1).key("axis").index(0).key("step");
        assert_eq!(p.to_string(), "grid[1].axis[0].step");
        assert_eq!(KeyPath::parse("grid[1].axis[0].step"), p);
    }
}
