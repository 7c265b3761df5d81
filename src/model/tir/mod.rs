//! Tyres from MF-Tyre / ADAMS property files (`.tir`): the reader ([`read`]) and the
//! Magic Formula 5.2 / 6.1 / 6.2 steady-state pure-slip lateral force, aligning and
//! overturning moments ([`lateral`]), evaluated on vector lanes ([`lanes`]).
//!
//! The equations are those of MFeval (M. Furlan Tassara, BSD-3), the de-facto open
//! reference validated against TNO's MF-Tyre, in its default mode (`useMode` 111: limit
//! checks on, α* and γ* revoked, no turn slip): Pacejka, *Tire and Vehicle Dynamics*, 3rd
//! ed. (2012), eqs. 4.E1–4.E30, with MFeval's choices where the book leaves one (A_μ = 1,
//! the ε = 1e-6 guards). The sign convention is ISO-W (TYDEX W): a positive slip angle of
//! a tyre with PKY1 < 0 gives a negative lateral force.

pub mod lanes;
pub mod lateral;
pub mod read;

pub use lateral::{Lateral, LateralForce, TyreOutput};
pub use read::{parse, read_bytes, TirFile};

use std::fmt;
use std::sync::Arc;

/// Every problem of one `.tir` file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct TirError {
    /// The problems, in the order of the file.
    pub problems: Vec<read::Problem>,
}

impl fmt::Display for TirError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        write!(f, "{n} problem{}", if n == 1 { "" } else { "s" })?;
        for p in &self.problems {
            f.write_str("\n  ")?;
            if let Some(line) = p.line {
                write!(f, "line {line}: ")?;
            }
            if !p.key.is_empty() {
                write!(f, "`{}`: ", p.key)?;
            }
            f.write_str(&p.message)?;
        }
        Ok(())
    }
}

/// Why the bytes of a file given as a tyre property file could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ReadError {
    /// The file is not a tyre property file at all (a TOML file, a CSV, a binary): why.
    #[error("is not a tyre property file: {0}")]
    NotATyreFile(String),
    /// It is one, with these problems.
    #[error(transparent)]
    Problems(#[from] TirError),
}

/// The Magic Formula version a file is fitted for (`[MODEL] FITTYP`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// MF 5.2 (`FITTYP` 6 or 21, MFeval's, or 52; or a PAC2002 file without one).
    Mf52,
    /// MF 6.1 (`FITTYP = 61`).
    Mf61,
    /// MF 6.2 (`FITTYP = 62`).
    Mf62,
}

impl Version {
    /// The version a `FITTYP` value names, if it is one this reader evaluates.
    pub fn of_fittyp(fittyp: f64) -> Option<Version> {
        if fittyp.fract() != 0.0 {
            return None;
        }
        match fittyp as i64 {
            6 | 21 | 52 => Some(Version::Mf52),
            61 => Some(Version::Mf61),
            62 => Some(Version::Mf62),
            _ => None,
        }
    }
}

/// A tyre property file as a vehicle carries it: the reference as written, the SHA-256 of
/// the file's bytes (which the spec hash and each run's hash cover, so an edited file is a
/// different sweep), and its lateral model.
#[derive(Debug, Clone)]
pub struct TyreFile {
    /// The path as written in the spec or vehicle file.
    pub reference: String,
    /// Lower-case hex SHA-256 of the file's bytes.
    pub sha256: String,
    /// The file's lateral model, shared by every run that uses it.
    pub model: Arc<Lateral>,
}

impl TyreFile {
    /// The file whose text is `text`, named `reference`: parsed, evaluated and hashed;
    /// every problem of the file together.
    pub fn of_text(reference: &str, text: &str) -> Result<TyreFile, TirError> {
        use sha2::{Digest, Sha256};
        let model = Arc::new(Lateral::of(&parse(text)?)?);
        let sha256 = Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect();
        Ok(TyreFile { reference: reference.to_string(), sha256, model })
    }
}

impl TyreFile {
    /// The file whose bytes are `bytes`, named `reference`: read ([`read_bytes`]: UTF-8,
    /// or Latin-1 / CP1252 in its comments), evaluated, and hashed over the bytes as they
    /// are.
    pub fn of_bytes(reference: &str, bytes: &[u8]) -> Result<TyreFile, ReadError> {
        use sha2::{Digest, Sha256};
        let model = Arc::new(Lateral::of(&read_bytes(bytes)?)?);
        let sha256 = Sha256::digest(bytes).iter().map(|b| format!("{b:02x}")).collect();
        Ok(TyreFile { reference: reference.to_string(), sha256, model })
    }
}

impl PartialEq for TyreFile {
    fn eq(&self, other: &Self) -> bool {
        self.sha256 == other.sha256 && self.reference == other.reference
    }
}

impl serde::Serialize for TyreFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("TyreFile", 2)?;
        st.serialize_field("file", &self.reference)?;
        st.serialize_field("sha256", &self.sha256)?;
        st.end()
    }
}
