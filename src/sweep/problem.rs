//! A problem found in a spec: where (its key path) and what is wrong. Every check of a
//! spec collects these, so all of them are reported at once.

use super::locate::KeyPath;

/// A problem found in a spec, at a key path.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Where.
    pub path: KeyPath,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl Problem {
    /// A problem at `path`.
    pub fn new(path: KeyPath, message: impl Into<String>) -> Self {
        Self { path, message: message.into() }
    }
}
