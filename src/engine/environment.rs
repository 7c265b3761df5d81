//! The `ROLLSWEEP_*` environment variables, checked before any work starts: a variable
//! that silently does nothing is a trap, so an unknown name, or a value outside its
//! allowed set, is refused with the allowed names and values, every problem at once.
//!
//! - `ROLLSWEEP_SIMD`: the vector path of the kernel, `sse2` or (where the CPU has it)
//!   `avx2`; unset, the widest this CPU has ([`Path::chosen`]).
//! - `ROLLSWEEP_EXIT_AT_FILE_OP`, `ROLLSWEEP_PAUSE_AT_FILE_OP`,
//!   `ROLLSWEEP_PANIC_AT_FILE_OP`: the crash-safety test hooks of [`crate::output::fault`],
//!   a positive operation number (a comma-separated list of them for the pause).

use crate::model::lanes::Path;
use crate::output::fault;
use std::ffi::OsString;

/// The prefix of every variable rollsweep reads.
pub const PREFIX: &str = "ROLLSWEEP_";

/// The name of the variable that forces the kernel's vector path.
pub const SIMD: &str = "ROLLSWEEP_SIMD";

/// Every variable rollsweep reads, with the values it allows in words.
pub fn variables() -> [(&'static str, String); 4] {
    let paths: Vec<&str> = Path::all_supported().into_iter().map(Path::name).collect();
    let positive = "a positive integer (a file operation's number)".to_string();
    [
        (SIMD, format!("one of {} (the vector paths this CPU can run)", paths.join(", "))),
        (fault::EXIT_AT_FILE_OP, positive.clone()),
        (fault::PANIC_AT_FILE_OP, positive),
        (
            fault::PAUSE_AT_FILE_OP,
            "positive integers, comma separated (file operations' numbers)".to_string(),
        ),
    ]
}

/// Environment variables that cannot be honoured, one line each.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", .problems.join("\n"))]
pub struct Error {
    /// One message per variable, naming it, its value and what is allowed.
    pub problems: Vec<String>,
}

/// Checks the process's environment.
pub fn check() -> Result<(), Error> {
    check_vars(std::env::vars_os())
}

/// Checks `vars` (name, value) as [`check`] checks the process's environment.
pub fn check_vars(vars: impl IntoIterator<Item = (OsString, OsString)>) -> Result<(), Error> {
    let mut problems: Vec<String> = vars.into_iter().filter_map(|(n, v)| problem(&n, &v)).collect();
    problems.sort();
    match problems.is_empty() {
        true => Ok(()),
        false => Err(Error { problems }),
    }
}

fn problem(name: &OsString, value: &OsString) -> Option<String> {
    let name = name.to_str()?;
    if !name.starts_with(PREFIX) {
        return None;
    }
    let known = variables();
    let Some((_, allowed)) = known.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = known.iter().map(|(n, _)| *n).collect();
        return Some(format!(
            "environment variable {name} is not one rollsweep reads; it reads {}",
            names.join(", ")
        ));
    };
    let text = value.to_string_lossy();
    match allows(name, &text) {
        true => None,
        false => Some(format!("environment variable {name}={text:?} is not allowed: {allowed}")),
    }
}

fn allows(name: &str, value: &str) -> bool {
    match name {
        SIMD => Path::all_supported().iter().any(|p| p.name() == value),
        fault::PAUSE_AT_FILE_OP => fault::op_list(value).is_some(),
        _ => value.trim().parse::<u64>().is_ok_and(|n| n > 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vars(pairs: &[(&str, &str)]) -> Vec<(OsString, OsString)> {
        pairs.iter().map(|(n, v)| (OsString::from(n), OsString::from(v))).collect()
    }

    #[test]
    fn known_values_and_other_variables_pass() {
        let ok = vars(&[
            ("ROLLSWEEP_SIMD", "sse2"),
            ("ROLLSWEEP_EXIT_AT_FILE_OP", "3"),
            ("ROLLSWEEP_PAUSE_AT_FILE_OP", "12,13"),
            ("PATH", "/bin"),
        ]);
        assert_eq!(check_vars(ok), Ok(()));
    }

    #[test]
    fn every_bad_variable_is_named_with_what_is_allowed() {
        let bad = vars(&[
            ("ROLLSWEEP_SIMD", "bogus"),
            ("ROLLSWEEP_PAUSE_AT_FILE_OP", "0"),
            ("ROLLSWEEP_SMID", "sse2"),
        ]);
        let problems = check_vars(bad).unwrap_err().problems;
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(
            problems[0].contains("ROLLSWEEP_PAUSE_AT_FILE_OP=\"0\"")
                && problems[0].contains("positive integers")
        );
        assert!(problems[1].contains("ROLLSWEEP_SIMD=\"bogus\"") && problems[1].contains("sse2"));
        assert!(
            problems[2].contains("ROLLSWEEP_SMID is not one rollsweep reads")
                && problems[2].contains("ROLLSWEEP_SIMD")
        );
    }

    #[test]
    fn avx2_is_allowed_only_where_the_cpu_has_it() {
        let forced = check_vars(vars(&[("ROLLSWEEP_SIMD", "avx2")]));
        assert_eq!(forced.is_ok(), Path::Avx2.supported());
    }
}
