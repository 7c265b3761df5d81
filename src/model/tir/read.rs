//! Reading the text of an MF-Tyre / ADAMS tyre property file (`.tir`) into SI values.
//!
//! The format, as MFeval's `readTIR` and the MF-Tyre user manual read it:
//! - `[SECTION]` lines open a section; `KEY = VALUE` lines inside it set a value, which is
//!   a number or a quoted string (`'meter'`, `"LEFT"`);
//! - `$` starts a comment anywhere outside quotes, and a line whose first character is `!`
//!   is a comment;
//! - lines of tables (`[SHAPE]`, `[DEFLECTION_LOAD_CURVE]`: numbers without `=`, and
//!   their `{…}` headers) are not key-value lines and are skipped;
//! - keys are case-insensitive; both LF and CRLF line ends are read.
//!
//! Numbers are converted to SI with the file's `[UNITS]` section (a file in mm, kN and
//! degrees reads the same as one in metres, newtons and radians). Only dimensional keys are
//! converted; the Magic Formula coefficients are dimensionless.

use super::{ReadError, TirError};
use std::collections::BTreeMap;

/// One value of a `.tir` file, converted to SI, with the line it was on.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The section it is in (upper case, without brackets).
    pub section: String,
    /// The value: a number (SI) or a string.
    pub value: Value,
    /// 1-based line.
    pub line: usize,
}

/// A value as written: a number or a quoted string.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number (converted to SI where the key has a dimension).
    Number(f64),
    /// A quoted (or bare, non-numeric) string.
    Text(String),
}

/// Every key of a `.tir` file (upper case), converted to SI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TirFile {
    /// The entries by key.
    pub entries: BTreeMap<String, Entry>,
    /// The line of each section's first `[SECTION]` header, by name (upper case).
    pub sections: BTreeMap<String, usize>,
}

/// A problem at one line of a `.tir` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Problem {
    /// 1-based line, where the problem has one.
    pub line: Option<usize>,
    /// The key concerned (empty if none).
    pub key: String,
    /// What is wrong.
    pub message: String,
}

/// What a dimensional key measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dimension {
    Length,
    Force,
    Angle,
    Mass,
    Pressure,
    Speed,
    Stiffness,
    Damping,
    Inertia,
}

/// The dimension of `key`, if it has one. Coefficients (PCY1, QSX3, LMUY, …) have none.
fn dimension(key: &str) -> Option<Dimension> {
    use Dimension::*;
    Some(match key {
        "UNLOADED_RADIUS" | "WIDTH" | "RIM_RADIUS" | "RIM_WIDTH" | "BOTTOM_OFFST" => Length,
        "FNOMIN" | "FZMIN" | "FZMAX" => Force,
        "ALPMIN" | "ALPMAX" | "CAMMIN" | "CAMMAX" => Angle,
        "MASS" | "BELT_MASS" | "MBELT" => Mass,
        "NOMPRES" | "INFLPRES" | "PRESMIN" | "PRESMAX" => Pressure,
        "LONGVL" | "VXLOW" => Speed,
        "VERTICAL_STIFFNESS" | "BOTTOM_STIFF" | "LONGITUDINAL_STIFFNESS" | "LATERAL_STIFFNESS" => Stiffness,
        "VERTICAL_DAMPING" => Damping,
        "IXX" | "IYY" | "BELT_IXX" | "BELT_IYY" => Inertia,
        _ => return None,
    })
}

/// The SI factor of each unit the `[UNITS]` section names.
#[derive(Debug, Clone, Copy)]
struct Units {
    length_m: f64,
    force_n: f64,
    angle_rad: f64,
    mass_kg: f64,
    time_s: f64,
    pressure_pa: f64,
}

impl Default for Units {
    fn default() -> Self {
        Self { length_m: 1.0, force_n: 1.0, angle_rad: 1.0, mass_kg: 1.0, time_s: 1.0, pressure_pa: 1.0 }
    }
}

impl Units {
    /// The SI factor of a value of dimension `d`.
    fn factor(&self, d: Dimension) -> f64 {
        use Dimension::*;
        match d {
            Length => self.length_m,
            Force => self.force_n,
            Angle => self.angle_rad,
            Mass => self.mass_kg,
            Pressure => self.pressure_pa,
            Speed => self.length_m / self.time_s,
            Stiffness => self.force_n / self.length_m,
            Damping => self.force_n * self.time_s / self.length_m,
            Inertia => self.mass_kg * self.length_m * self.length_m,
        }
    }

    /// Sets the unit of `quantity` (a `[UNITS]` key) to `name`; `Err` names what is allowed.
    fn set(&mut self, quantity: &str, name: &str) -> Result<(), String> {
        let n = name.to_ascii_lowercase().replace([' ', '-'], "_");
        let factor = |table: &[(&[&str], f64)]| {
            table.iter().find(|(names, _)| names.contains(&n.as_str())).map(|t| t.1)
        };
        let (slot, table): (&mut f64, &[(&[&str], f64)]) = match quantity {
            "LENGTH" => (&mut self.length_m, LENGTHS),
            "FORCE" => (&mut self.force_n, FORCES),
            "ANGLE" => (&mut self.angle_rad, ANGLES),
            "MASS" => (&mut self.mass_kg, MASSES),
            "TIME" => (&mut self.time_s, TIMES),
            "PRESSURE" => (&mut self.pressure_pa, PRESSURES),
            _ => return Ok(()), // other quantities (TEMPERATURE, …) are not used
        };
        match factor(table) {
            Some(f) => {
                *slot = f;
                Ok(())
            }
            None => {
                let names: Vec<&str> = table.iter().map(|(names, _)| names[0]).collect();
                Err(format!("unit '{name}' is not known: use one of {}", names.join(", ")))
            }
        }
    }
}

const LENGTHS: &[(&[&str], f64)] = &[
    (&["meter", "metre", "m"], 1.0),
    (&["millimeter", "millimetre", "mm"], 1e-3),
    (&["centimeter", "centimetre", "cm"], 1e-2),
    (&["kilometer", "kilometre", "km"], 1e3),
    (&["inch", "in"], 0.0254),
    (&["foot", "ft"], 0.3048),
];
const FORCES: &[(&[&str], f64)] = &[
    (&["newton", "n"], 1.0),
    (&["kilonewton", "kn", "kilo_newton"], 1e3),
    (&["pound_force", "lbf"], 4.448_221_615_260_5),
];
const ANGLES: &[(&[&str], f64)] =
    &[(&["radians", "radian", "rad"], 1.0), (&["degrees", "degree", "deg"], std::f64::consts::PI / 180.0)];
const MASSES: &[(&[&str], f64)] = &[
    (&["kg", "kilogram"], 1.0),
    (&["gram", "g"], 1e-3),
    (&["pound_mass", "lbm"], 0.453_592_37),
    (&["tonne", "t"], 1e3),
];
const TIMES: &[(&[&str], f64)] = &[
    (&["second", "sec", "s"], 1.0),
    (&["millisecond", "milli_second", "ms"], 1e-3),
    (&["minute", "min"], 60.0),
];
const PRESSURES: &[(&[&str], f64)] = &[
    (&["pascal", "pa"], 1.0),
    (&["kpa", "kilopascal"], 1e3),
    (&["bar"], 1e5),
    (&["psi"], 6_894.757_293_168_4),
];

/// One line, without its comment: `None` for a blank or comment line.
fn content(line: &str) -> Option<&str> {
    let line = line.trim_end_matches('\r');
    if line.trim_start().starts_with('!') {
        return None;
    }
    let mut quote = None;
    let mut end = line.len();
    for (i, c) in line.char_indices() {
        match (quote, c) {
            (None, '\'' | '"') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '$') => {
                end = i;
                break;
            }
            _ => {}
        }
    }
    let s = line[..end].trim();
    (!s.is_empty()).then_some(s)
}

/// The value written `text`: a quoted string, a number, or bare text.
fn parse_value(text: &str) -> Value {
    let t = text.trim();
    let unquoted = t
        .strip_prefix('\'')
        .and_then(|s| s.strip_suffix('\''))
        .or_else(|| t.strip_prefix('"').and_then(|s| s.strip_suffix('"')));
    match unquoted {
        Some(s) => Value::Text(s.trim().to_string()),
        None => match t.parse::<f64>() {
            Ok(x) => Value::Number(x),
            Err(_) => Value::Text(t.to_string()),
        },
    }
}

/// The text of a file's bytes, and whether they were UTF-8: UTF-8 where they are valid
/// UTF-8, else each byte as Windows-1252 (Latin-1, with CP1252's printable characters at
/// 0x80–0x9F), as suppliers' files often are. Such a byte matters only in a comment,
/// where it is shown; anywhere else [`read_bytes`] refuses it, naming its line.
pub fn decode(bytes: &[u8]) -> (String, bool) {
    match std::str::from_utf8(bytes) {
        Ok(text) => (text.to_string(), true),
        Err(_) => (encoding_rs::WINDOWS_1252.decode_without_bom_handling(bytes).0.into_owned(), false),
    }
}

/// The Windows-1252 byte that decoded to `c` (one that is not ASCII).
fn cp1252_byte(c: char) -> u8 {
    let mut utf8 = [0; 4];
    let (bytes, _, _) = encoding_rs::WINDOWS_1252.encode(c.encode_utf8(&mut utf8));
    bytes.first().copied().unwrap_or(b'?')
}

/// Reads the bytes of a whole `.tir` file: decoded ([`decode`]), recognised as a tyre
/// property file ([`not_a_tyre_file`]), then parsed ([`parse`]). In a file that is not
/// UTF-8 a byte that is not ASCII is refused outside a comment (its encoding is not
/// known, so its value would not be either), each with its line, beside every other
/// problem of the file.
pub fn read_bytes(bytes: &[u8]) -> Result<TirFile, ReadError> {
    let (text, utf8) = decode(bytes);
    if let Some(why) = not_a_tyre_file(&text) {
        return Err(ReadError::NotATyreFile(why));
    }
    let mut problems = if utf8 { Vec::new() } else { non_ascii(&text) };
    match parse(&text) {
        Ok(file) if problems.is_empty() => Ok(file),
        Ok(_) => Err(TirError { problems }.into()),
        Err(e) => {
            problems.extend(e.problems);
            problems.sort_by_key(|p| p.line);
            Err(TirError { problems }.into())
        }
    }
}

/// A problem for each line with a character that is not ASCII outside its comment.
fn non_ascii(text: &str) -> Vec<Problem> {
    let lines = text.split('\n').enumerate();
    lines
        .filter_map(|(i, line)| {
            let c = content(line)?.chars().find(|c| !c.is_ascii())?;
            Some(Problem {
                line: Some(i + 1),
                key: String::new(),
                message: format!(
                    "byte 0x{:02X} ('{c}') is not ASCII: keys and values must be ASCII in a file \
                     that is not UTF-8 (text after `$`, or on a line starting with `!`, may hold any byte)",
                    cp1252_byte(c)
                ),
            })
        })
        .collect()
}

/// Why `text` is not a tyre property file at all, if it is not: a binary file (a NUL
/// byte), a TOML file (an array of tables `[[…]]`), or text with neither a `[MODEL]` (or
/// `[MDI_HEADER]`) section nor a `FITTYP` key, which every property file has. `None` for
/// text that looks like one (whose problems, if any, [`parse`] and the model report).
pub fn not_a_tyre_file(text: &str) -> Option<String> {
    let mut header = false;
    let (mut sections, mut hash_comment, mut array_table) = (0, None, None);
    for (i, line) in text.split('\n').enumerate() {
        let t = line.trim();
        if line.contains('\0') {
            return Some(format!("it is binary (line {} holds a NUL byte)", i + 1));
        }
        if t.starts_with("[[") {
            array_table.get_or_insert((i + 1, t.to_string()));
        } else if let Some(name) = t.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            sections += 1;
            header |= ["MODEL", "MDI_HEADER"].contains(&name.trim().to_ascii_uppercase().as_str());
        } else if t.starts_with('#') {
            hash_comment.get_or_insert(i + 1);
        }
        let key = content(line).and_then(|s| s.split_once('=')).map(|(k, _)| k.trim().to_ascii_uppercase());
        header |= key.as_deref() == Some("FITTYP");
    }
    if let Some((line, table)) = array_table {
        return Some(format!(
            "line {line} opens `{table}`, a TOML array of tables, which a tyre property file never has"
        ));
    }
    if header {
        return None;
    }
    let mut why = match sections {
        0 => "it has no `[SECTION]` headers, no [MODEL] section and no FITTYP key".to_string(),
        _ => "it has no [MODEL] or [MDI_HEADER] section and no FITTYP key".to_string(),
    };
    why.push_str(" (a tyre property file names its Magic Formula version there)");
    if let Some(line) = hash_comment {
        why.push_str(&format!(
            "; its comments start with `#` (line {line}), a tyre property file's with `$` or `!`"
        ));
    }
    Some(why)
}

/// Reads `text` (a whole `.tir` file). Every problem is reported together.
pub fn parse(text: &str) -> Result<TirFile, TirError> {
    let mut raw: Vec<(String, String, Value, usize)> = Vec::new();
    let mut problems = Vec::new();
    let mut file = TirFile::default();
    let mut section = String::new();
    for (i, line) in text.split('\n').enumerate() {
        let Some(s) = content(line) else { continue };
        if let Some(name) = s.strip_prefix('[').and_then(|s| s.strip_suffix(']')) {
            section = name.trim().to_ascii_uppercase();
            file.sections.entry(section.clone()).or_insert(i + 1);
            continue;
        }
        let Some((key, value)) = s.split_once('=') else { continue }; // a table row or header
        let key = key.trim().to_ascii_uppercase();
        if key.is_empty() {
            problems.push(Problem { line: Some(i + 1), key, message: "a value without a key".into() });
            continue;
        }
        raw.push((section.clone(), key, parse_value(value), i + 1));
    }
    let mut units = Units::default();
    for (_, key, value, line) in raw.iter().filter(|r| r.0 == "UNITS") {
        if let Value::Text(name) = value {
            if let Err(message) = units.set(key, name) {
                problems.push(Problem { line: Some(*line), key: key.clone(), message });
            }
        }
    }
    let mut first: BTreeMap<(String, String), (Value, usize)> = BTreeMap::new();
    for (section, key, value, line) in raw {
        let value = match (value, dimension(&key)) {
            (Value::Number(x), _) if !x.is_finite() => {
                problems.push(Problem {
                    line: Some(line),
                    key,
                    message: format!("{x} is not a finite number"),
                });
                continue;
            }
            (Value::Number(x), Some(d)) if section != "UNITS" => Value::Number(x * units.factor(d)),
            (v, _) => v,
        };
        if let Some(problem) = given_twice(&mut first, &section, &key, &value, line) {
            problems.push(problem);
            continue;
        }
        file.entries.insert(key, Entry { section, value, line });
    }
    if problems.is_empty() {
        Ok(file)
    } else {
        Err(TirError { problems })
    }
}

/// A problem if `key` was given before in `section` with another value (the same value
/// twice is allowed: a repeated section is harmless where it agrees with itself).
fn given_twice(
    first: &mut BTreeMap<(String, String), (Value, usize)>,
    section: &str,
    key: &str,
    value: &Value,
    line: usize,
) -> Option<Problem> {
    match first.get(&(section.to_string(), key.to_string())) {
        Some((earlier, _)) if earlier == value => None,
        Some((earlier, at)) => Some(Problem {
            line: Some(line),
            key: key.to_string(),
            message: format!(
                "given twice in [{section}], {} here and {} at line {at}: keep one",
                shown(value),
                shown(earlier)
            ),
        }),
        None => {
            first.insert((section.to_string(), key.to_string()), (value.clone(), line));
            None
        }
    }
}

/// A value as a message shows it.
fn shown(value: &Value) -> String {
    match value {
        Value::Number(x) => x.to_string(),
        Value::Text(s) => format!("'{s}'"),
    }
}

impl TirFile {
    /// The number at `key`, if the file has one.
    pub fn number(&self, key: &str) -> Option<f64> {
        match self.entries.get(key).map(|e| &e.value) {
            Some(Value::Number(x)) => Some(*x),
            _ => None,
        }
    }

    /// The text at `key`, if the file has one.
    pub fn text(&self, key: &str) -> Option<&str> {
        match self.entries.get(key).map(|e| &e.value) {
            Some(Value::Text(s)) => Some(s),
            _ => None,
        }
    }

    /// The line of `key`, if the file has it.
    pub fn line(&self, key: &str) -> Option<usize> {
        self.entries.get(key).map(|e| e.line)
    }

    /// The problem of a key the file lacks that it needs `for_what`, in `section`: at
    /// the section's header where the file has the section.
    pub fn missing(&self, key: &str, section: &str, for_what: &str) -> Problem {
        let (line, message) = match self.sections.get(section) {
            Some(&line) => {
                (Some(line), format!("is missing from [{section}], which starts here: {for_what} needs it"))
            }
            None => {
                (None, format!("is missing, and the file has no [{section}] section: {for_what} needs it"))
            }
        };
        Problem { line, key: key.to_string(), message }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_quotes_and_both_line_ends_are_read() {
        let text = "[MDI_HEADER]\r\nFILE_TYPE ='tir' $ the type\r\n! a comment line\r\n[model]\r\n\
                    tyreside = 'LEFT'\r\nFITTYP = 61 $ MF 6.1\r\n[SHAPE]\r\n{radial width}\r\n 1.0 0.0\r\n";
        let f = parse(text).unwrap();
        assert_eq!(f.text("FILE_TYPE"), Some("tir"));
        assert_eq!(f.text("TYRESIDE"), Some("LEFT"));
        assert_eq!(f.number("FITTYP"), Some(61.0));
        assert_eq!(f.line("FITTYP"), Some(6));
        assert_eq!(f.entries["FITTYP"].section, "MODEL");
    }

    #[test]
    fn dimensional_keys_are_converted_with_the_files_units() {
        let text = "[UNITS]\nLENGTH = 'mm'\nFORCE = 'kN'\nANGLE = 'deg'\nPRESSURE = 'kPa'\n\
                    [DIMENSION]\nUNLOADED_RADIUS = 300\n[VERTICAL]\nFNOMIN = 4\nVERTICAL_STIFFNESS = 200\n\
                    [SLIP_ANGLE_RANGE]\nALPMAX = 15\n[OPERATING_CONDITIONS]\nNOMPRES = 220\n\
                    [LATERAL_COEFFICIENTS]\nPCY1 = 1.3\n";
        let f = parse(text).unwrap();
        assert!((f.number("UNLOADED_RADIUS").unwrap() - 0.3).abs() < 1e-15);
        assert_eq!(f.number("FNOMIN"), Some(4000.0));
        assert!((f.number("VERTICAL_STIFFNESS").unwrap() - 2e8).abs() < 1e-3, "kN/mm is 1e6 N/m");
        assert!((f.number("ALPMAX").unwrap() - 15f64.to_radians()).abs() < 1e-15);
        assert_eq!(f.number("NOMPRES"), Some(220_000.0));
        assert_eq!(f.number("PCY1"), Some(1.3), "coefficients are dimensionless");
    }

    #[test]
    fn every_problem_is_reported_with_its_line() {
        let text = "[UNITS]\nLENGTH = 'furlong'\n[VERTICAL]\nFNOMIN = inf\n= 3\n";
        let e = parse(text).unwrap_err();
        let lines: Vec<Option<usize>> = e.problems.iter().map(|p| p.line).collect();
        assert_eq!(lines, vec![Some(5), Some(2), Some(4)], "{e}");
        assert!(e.to_string().contains("unit 'furlong' is not known"), "{e}");
    }
}
