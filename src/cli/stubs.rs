//! The Python module's keyword arguments and type stubs, generated from the clap
//! definitions and the parameter registry, so that `python/rollsweep/__init__.pyi` says what the
//! module accepts and cannot drift from it: every keyword of `sim`, `threshold`,
//! `calibrate` and `lane_change` with its Python type, default, unit and allowed range.
//! The binding checks keywords against the same list, naming the closest valid one.

use super::args::Cli;
use crate::scenario::registry;
use clap::{Arg, ArgAction, CommandFactory};
use std::any::TypeId;
use std::fmt::Write;

/// The Python functions whose keywords are a subcommand's flags: (function, subcommand).
pub const FLAG_FUNCTIONS: [(&str, &str); 5] = [
    ("sim", "sim"),
    ("threshold", "threshold"),
    ("calibrate", "calibrate"),
    ("lane_change", "lane-change"),
    ("tyre", "tyre"),
];

/// Flags that have no keyword: the CLI's output switches, and what the Python function
/// takes as its own parameter (`sim(trace=True)`, `lane_change(standard)`). A record is
/// rerun from Python by its keywords: `sim(**record["input"]["request"])`.
const NOT_KEYWORDS: [&str; 6] = ["help", "version", "json", "trace", "standard", "from_record"];

/// One keyword argument of a Python function.
#[derive(Debug, Clone, PartialEq)]
pub struct Keyword {
    /// The keyword (the flag's long name with underscores).
    pub name: String,
    /// Other names it is accepted under (the flag's aliases).
    pub aliases: Vec<String>,
    /// Its Python type in the stub.
    pub ty: String,
    /// Its default in the stub (`None`: the command's own default applies).
    pub default: &'static str,
    /// Unit, range, meaning and the command's default, in words.
    pub doc: String,
}

fn subcommand(name: &str) -> clap::Command {
    let cli = Cli::command();
    cli.find_subcommand(name).unwrap_or_else(|| panic!("no subcommand {name}")).clone()
}

/// The keywords of subcommand `command`, in the order of its `--help`.
pub fn keywords(command: &str) -> Vec<Keyword> {
    let cmd = subcommand(command);
    cmd.get_arguments()
        .filter(|a| a.get_long().is_some() && !NOT_KEYWORDS.contains(&a.get_id().as_str()))
        .map(keyword)
        .collect()
}

fn python_name(long: &str) -> String {
    long.replace('-', "_")
}

fn keyword(a: &Arg) -> Keyword {
    let name = python_name(a.get_long().expect("filtered on a long name"));
    let aliases = a.get_all_aliases().unwrap_or_default().into_iter().map(python_name).collect();
    let flag = matches!(a.get_action(), ArgAction::SetTrue);
    Keyword {
        ty: if flag { "bool".into() } else { format!("{} | None", python_type(a)) },
        default: if flag { "False" } else { "None" },
        doc: doc(&name, a),
        name,
        aliases,
    }
}

/// The Python type of a flag's value.
fn python_type(a: &Arg) -> String {
    let names: Vec<String> = a
        .get_possible_values()
        .iter()
        .filter(|v| !v.is_hide_set())
        .map(|v| format!("{:?}", v.get_name()))
        .collect();
    let id = a.get_value_parser().type_id();
    let one = if !names.is_empty() {
        format!("Literal[{}]", names.join(", "))
    } else if id == TypeId::of::<f64>() {
        "float".into()
    } else if [TypeId::of::<u8>(), TypeId::of::<u32>(), TypeId::of::<u64>(), TypeId::of::<usize>()]
        .iter()
        .any(|t| id == *t)
    {
        "int".into()
    } else if id == TypeId::of::<std::path::PathBuf>() {
        "str | PathLike[str]".into()
    } else {
        "str".into()
    };
    let many = a.get_num_args().is_some_and(|n| n.min_values() > 1);
    let list = matches!(a.get_action(), ArgAction::Append) && a.get_value_delimiter().is_some();
    match (a.get_id().as_str(), many, list) {
        ("set", _, _) => "Mapping[str, float | str]".into(),
        (_, true, _) => format!("Sequence[{one}]"),
        (_, _, true) => format!("{one} | Sequence[{one}]"),
        _ => one,
    }
}

/// What a keyword is: the registry's unit and range where it is a parameter, the flag's
/// help, and clap's default.
fn doc(name: &str, a: &Arg) -> String {
    let help = a.get_help().map(|h| h.to_string()).unwrap_or_default();
    let mut doc = match registry::find(name) {
        Some(e) if !e.quantity.unit.is_empty() => {
            format!("{}, {}: {help}", e.quantity.unit, e.quantity.allowed)
        }
        Some(e) => format!("{}: {help}", e.quantity.allowed),
        None => help,
    };
    let defaults: Vec<String> =
        a.get_default_values().iter().map(|d| d.to_string_lossy().into_owned()).collect();
    if !defaults.is_empty() && !doc.contains("[default") {
        let _ = write!(doc, " [default: {}]", defaults.join(" "));
    }
    doc
}

/// Every name a keyword of subcommand `command` (one of [`FLAG_FUNCTIONS`]) is accepted
/// under, aliases included, each with the keyword's own name; worked out once per
/// process, as the binding asks for each keyword of every call.
fn accepted_names(command: &str) -> &'static [(String, String)] {
    type Names = Vec<(&'static str, Vec<(String, String)>)>;
    static NAMES: std::sync::OnceLock<Names> = std::sync::OnceLock::new();
    let all = NAMES.get_or_init(|| {
        let names = |c| {
            keywords(c)
                .into_iter()
                .flat_map(|k| {
                    let name = k.name.clone();
                    std::iter::once(k.name).chain(k.aliases).map(move |n| (n, name.clone()))
                })
                .collect()
        };
        FLAG_FUNCTIONS.iter().map(|&(_, c)| (c, names(c))).collect()
    });
    let found = all.iter().find(|(c, _)| *c == command);
    &found.unwrap_or_else(|| panic!("`{command}` is not a subcommand with Python keywords")).1
}

/// Why `name` is not a keyword of `function`'s subcommand `command`, naming the closest
/// valid one; `None` if it is one.
pub fn unknown_keyword(function: &str, command: &str, name: &str) -> Option<String> {
    let names = accepted_names(command);
    if names.iter().any(|(n, _)| n == name) {
        return None;
    }
    let near = crate::scenario::input::locate::nearest(&[name], names.iter().map(|(n, _)| n.as_str()));
    Some(match near {
        Some(n) => format!("{function}() got an unexpected keyword argument '{name}': did you mean '{n}'?"),
        None => format!("{function}() got an unexpected keyword argument '{name}'"),
    })
}

/// The keyword's own name for `name`, one of its names or aliases on subcommand `command`
/// (`chart` → `out`); `name` itself if it is none.
pub fn canonical_keyword<'a>(command: &str, name: &'a str) -> std::borrow::Cow<'a, str> {
    match accepted_names(command).iter().find(|(n, _)| n == name) {
        Some((_, own)) => std::borrow::Cow::Owned(own.clone()),
        None => std::borrow::Cow::Borrowed(name),
    }
}

/// `python/rollsweep/__init__.pyi`, as generated.
pub fn pyi() -> String {
    let mut out = String::from(HEADER);
    for (function, command) in FLAG_FUNCTIONS {
        out.push_str(&flag_function(function, command));
    }
    out.push_str(FOOTER);
    out
}

fn flag_function(function: &str, command: &str) -> String {
    // The function's own parameters, before and after the `*`.
    let (positional, keyword_only, summary) = match function {
        "sim" => ("", "    trace: bool = False,\n", SIM),
        "threshold" => ("", "", THRESHOLD),
        "calibrate" => ("", "", CALIBRATE),
        "tyre" => ("    file: str | PathLike[str],\n", "", TYRE),
        _ => ("    standard: Literal[\"iso3888-1\", \"iso3888-2\"],\n", "", LANE_CHANGE),
    };
    let keys = keywords(command);
    let mut out = format!("\ndef {function}(\n{positional}    *,\n{keyword_only}");
    for k in &keys {
        let _ = writeln!(out, "    {}: {} = {},", k.name, k.ty, k.default);
    }
    let _ = write!(out, ") -> dict[str, Any]:\n    \"\"\"{summary}\n\n    Keyword arguments (`None`: the command's default):\n\n");
    for k in &keys {
        let aliases = match k.aliases.is_empty() {
            true => String::new(),
            false => format!(" (also `{}`)", k.aliases.join("`, `")),
        };
        let _ = writeln!(out, "    - `{}`{aliases}: {}", k.name, k.doc.replace('\\', "\\\\"));
    }
    out.push_str("    \"\"\"\n");
    out
}

const HEADER: &str = r#""""rollsweep: vehicle rollover maps from Python.

The engine itself (the 10-DOF vehicle with the 1987 Magic Formula tyre, parallel sweeps,
threshold searches, sampling designs and sensitivity indices), with the command line's
semantics: options are the CLI's flags with underscores, specs are the same TOML, errors
carry the same messages. Tables are pyarrow.Table objects handed over through the Arrow C
stream interface, without a copy: `.to_pandas()` and `polars.from_arrow(...)` take them as
they are. Simulations run with the GIL released, on every core.

This file is generated from the command line's definitions and the parameter registry
(`rollsweep stubs`); edit those, not this file.
"""

from os import PathLike
from typing import Any, Literal, Mapping, Sequence

import pyarrow

__version__: str

class SpecError(ValueError):
    """A sweep spec is invalid: every problem at once, each with its key, line and allowed range."""

class RollsweepError(RuntimeError):
    """The engine could not do what was asked (I/O, a locked or foreign results directory, ...)."""
"#;

const SIM: &str = "One simulation; the same keys and values as `rollsweep sim --json`.

    `trace=True` adds the time history under \"trace\" as a pyarrow.Table, at
    `trace_rate_hz`. `set={\"spring_front_n_per_m\": 40000}` sets any vehicle, manoeuvre or
    driver parameter (`params()` lists them). `manoeuvre=\"iso3888-2\"` is the closed-loop
    lane change, and the result then has \"lane\" (passed, cone_strikes, ...). A bad value
    raises ValueError naming it and its allowed range; an unknown keyword raises TypeError
    naming the closest valid one.";

const THRESHOLD: &str = "One threshold search; the same keys and values as `rollsweep threshold --json`.

    The `sim` keywords fix the other parameters. The result has `status` (found /
    below_range / not_reached / failed), `value`, `bracket`, `simulations`, the peaks at
    the threshold and the static measures. `below_range` means the criterion is met
    already at the range's start: `value` is None and `bracket` is [None, start], the
    bound the threshold is at or below.";

const CALIBRATE: &str = "The value of `parameter` in `range` that makes a run's `metric` equal `target`.

    The same keys and values as `rollsweep calibrate --json`, e.g.
    `calibrate(case=2, parameter=\"amplitude_deg\", metric=\"peak_roll_deg\", target=5.47,
    range=[1, 15])`; when no value is found, `status` and `message` say why.";

const LANE_CHANGE: &str =
    "The highest entry speed that passes an ISO 3888 track; as `rollsweep lane-change --json`.

    The result has `highest_passing_kmh`, `first_failing_kmh`, the gates under `course`,
    and the runs either side under `passing` and `failing`, each with its path as a
    pyarrow.Table under \"trace\". `out=\"path.png\"` also draws the path through the cones.";

const TYRE: &str = "A tyre property file (.tir, MF 5.2/6.1/6.2) evaluated; as `rollsweep tyre --json`.

    Every combination of the lists `fz_n`, `slip_deg`, `camber_deg` and `pressure_kpa` is a
    point under \"points\" (fy_n, mx_nm, mz_nm, ISO-W signs); \"loads\" has the cornering
    stiffness and friction at each load. `chart=\"x.png\"` also draws F_y and M_z against
    slip angle, one line per load.";

const FOOTER: &str = r#"
def sweep(
    spec: str | PathLike[str] | Mapping[str, Any],
    out: str | PathLike[str] | None = None,
    threads: int | None = None,
    progress: bool = True,
    max_runs: int = 10_000_000,
    shard: tuple[int, int] | None = None,
) -> pyarrow.Table | None:
    """Runs a sweep spec: a path to a TOML file, TOML text, or a dict with the TOML's structure.

    With `out`, the dataset is written exactly as `rollsweep sweep --out` writes it
    (resumable: calling again continues) and its main table (runs, thresholds or
    calibrations) is returned. Without it everything stays in memory (traces are not
    kept). `threads` defaults to every core; `progress` shows the bar on a terminal.
    `shard=(i, n)` (with `out`) computes shard i of n exactly as `rollsweep sweep --shard
    i/n` does and returns None; `merge(out)` then makes the table. Ctrl-C stops after the
    chunks under way and raises KeyboardInterrupt; with `out`, what was written stays on
    disk. A bad spec raises SpecError with every problem.
    """

class Plan:
    """A validated sweep spec, not run: what `rollsweep plan` reports."""

    name: str
    """The sweep's name."""
    runs: int
    """Items in the plan (runs, threshold searches or calibrations)."""
    items: str
    """What one item is: `runs`, `searches` or `calibrations`."""
    spec_hash: str
    """SHA-256 of the resolved spec, which names its datasets."""
    estimate: dict[str, Any]
    """The estimate of `rollsweep plan --json`: `wall_s`, `rhs_per_run`, `runs_bytes`, ..."""

    def shards(self, n: int) -> list[tuple[int, int]]:
        """The n shards as `(i, n)` pairs, each what `sweep(spec, out, shard=(i, n))` takes."""

def plan(
    spec: str | PathLike[str] | Mapping[str, Any],
    threads: int | None = None,
    max_runs: int = 10_000_000,
) -> Plan:
    """The spec checked and planned as `rollsweep plan` does, without running anything."""

def merge(out: str | PathLike[str]) -> pyarrow.Table:
    """The shards of a sweep in `out` merged into its final table, as `rollsweep merge` does."""

def report(dir: str | PathLike[str], out: str | PathLike[str] | None = None) -> str:
    """The results directory's self-contained HTML page, as `rollsweep report` writes it; its path."""

def runs(
    spec: str | PathLike[str] | Mapping[str, Any],
    indices: Sequence[int],
    threads: int | None = None,
    max_runs: int = 10_000_000,
) -> pyarrow.Table:
    """The items `indices` of the spec's plan computed in memory, without a directory.

    The rows its table would hold at those indices, in the order given: what a
    `dask.dataframe` or a Ray Data pipeline maps over.
    """

def sensitivity(
    dir: str | PathLike[str],
    metrics: list[str] | None = None,
    resamples: int | None = None,
    confidence: float | None = None,
) -> pyarrow.Table:
    """Sobol' indices (saltelli) or Morris statistics (morris) of a finished sampled dataset.

    As `rollsweep sensitivity DIR`: writes DIR/sensitivity.parquet and returns its rows
    (metric, parameter, s1, s1_conf, st, st_conf, s2, ..., mu_star, sigma, runs,
    censored). Defaults come from the spec's [sensitivity] table.
    """

def vehicles(vehicle: str | PathLike[str] | list[str | PathLike[str]] | None = None) -> pyarrow.Table:
    """The vehicle library, or the vehicles `vehicle` names (vehicle files or library names).

    As `rollsweep vehicles [--vehicle FILE ...] --json`: mass, track, height_m (sprung CG
    above the roll axis), h_cg (whole vehicle's CG above the ground), SSF, the tilt-table
    threshold, the friction limit, δ_0.3g and source, one row per vehicle.
    """

def params() -> pyarrow.Table:
    """Every parameter with its unit, default, allowed range and meaning."""
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_have_python_types_and_the_registrys_units() {
        let sim = keywords("sim");
        let speed = sim.iter().find(|k| k.name == "speed_kmh").unwrap();
        assert_eq!(speed.ty, "float | None");
        assert!(speed.doc.starts_with("km/h, a number in (0, 500]"), "{}", speed.doc);
        let flag = sim.iter().find(|k| k.name == "continue_after_rollover").unwrap();
        assert_eq!((flag.ty.as_str(), flag.default), ("bool", "False"));
        assert!(sim.iter().any(|k| k.name == "manoeuvre" && k.ty.starts_with("Literal[")));
        assert!(!sim.iter().any(|k| k.name == "trace" || k.name == "json"));
        let lane = keywords("lane-change");
        assert!(lane.iter().any(|k| k.name == "range_kmh" && k.ty == "Sequence[float] | None"));
    }

    #[test]
    fn a_misspelled_keyword_is_answered_with_the_closest() {
        let msg = unknown_keyword("sim", "sim", "sped_kmh").unwrap();
        assert!(msg.contains("'sped_kmh'") && msg.contains("did you mean 'speed_kmh'?"), "{msg}");
        assert_eq!(unknown_keyword("sim", "sim", "speed_kmh"), None);
    }
}
