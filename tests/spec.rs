//! Guards sweep specs: good specs expand as documented (snapshot), and every kind of bad
//! spec is refused with a message naming the file, the key, its line and column, and the
//! allowed range — all problems at once.

use rollsweep::sweep::grid::Value;
use rollsweep::sweep::plan::{Plan, DEFAULT_MAX_RUNS};
use std::path::PathBuf;

fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, text).unwrap();
    (dir, path)
}

fn load(text: &str) -> Result<Plan, String> {
    let (_dir, path) = write(text);
    rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS)
        .map_err(|e| e.to_string().replace(&path.display().to_string(), "spec.toml"))
}

fn error(text: &str) -> String {
    load(text).expect_err("spec must be refused")
}

const HEAD: &str = "name = \"t\"\n[manoeuvre]\nkind = \"case1\"\n";

#[test]
fn shipped_sweeps_are_valid() {
    for (file, runs) in [
        ("sweeps/paper_case1.toml", 12),
        ("sweeps/paper_case2.toml", 12),
        ("sweeps/paper_case3.toml", 12),
        ("sweeps/envelope_demo.toml", 10_800),
        ("sweeps/envelope_speed_height.toml", 102),
        ("sweeps/vehicles_envelope.toml", 36),
    ] {
        let plan = rollsweep::sweep::load(std::path::Path::new(file), DEFAULT_MAX_RUNS).unwrap();
        assert_eq!(plan.total, runs, "{file}");
    }
}

#[test]
fn plan_expansion_snapshot() {
    let plan = load(
        r#"
name = "snap"
speed_kmh = 70
[vehicle]
height_m = 0.6
[vehicle.tyre]
a3 = 1000
[manoeuvre]
kind = "ramp"
amplitude_deg = 3
duration_s = 0.5
[[grid]]
name = "a"
[[grid.axis]]
param = "speed_kmh"
values = [50, 80]
[[grid.axis]]
param = "manoeuvre"
values = ["case1", "ramp"]
zip = "m"
[[grid.axis]]
param = "amplitude_deg"
values = [4, 5]
zip = "m"
[[grid]]
name = "b"
[[grid.axis]]
param = "spring_front_n_per_m"
start = 40000
stop = 50000
count = 3
"#,
    )
    .unwrap();
    let mut out = rollsweep::sweep::describe(&plan);
    for i in 0..plan.total {
        let run = plan.run(i);
        let input = run.input.unwrap();
        let values: Vec<String> = run.values.iter().map(|(p, v)| format!("{p}={v}")).collect();
        out.push_str(&format!(
            "run {i}: grid {} [{}] -> {} A={:.3}deg v={} h={} K_f={} a3={} id={}\n",
            plan.grids[run.grid].name,
            values.join(", "),
            input.manoeuvre.kind(),
            input.manoeuvre.amplitude_rad().to_degrees(),
            input.speed_kmh,
            input.vehicle.height_m,
            input.vehicle.spring_front_n_per_m,
            input.vehicle.tyre.a[2],
            rollsweep::sweep::plan::run_hash(&input),
        ));
    }
    // The hashes in this snapshot identify datasets: a changed one means a results
    // directory written before is refused as another spec's. The test below says what each
    // hash is made of, so that a new snapshot is accepted only for a reason (and the
    // changelog says so).
    insta::assert_snapshot!(out);
}

/// What the hashes are, recomputed here from their definitions: the spec hash is SHA-256
/// of the resolved spec's JSON, a row's `run_id` the first 8 bytes of SHA-256 over the spec
/// hash and the index, and `run_hash` changes with every input of the physics but not
/// with the trace rate.
#[test]
fn the_hashes_are_what_their_definitions_say() {
    use sha2::{Digest, Sha256};
    let hex = |b: &[u8]| b.iter().map(|x| format!("{x:02x}")).collect::<String>();
    let plan = load(
        "name = \"h\"\n[manoeuvre]\nkind = \"case1\"\n[[axis]]\nparam = \"speed_kmh\"\nvalues = [50, 60]\n",
    )
    .unwrap();
    assert_eq!(plan.spec_hash, hex(&Sha256::digest(serde_json::to_vec(&plan.resolved).unwrap())));
    for index in [0u64, 1, 12_345] {
        let mut h = Sha256::new();
        h.update(plan.spec_hash.as_bytes());
        h.update(index.to_le_bytes());
        assert_eq!(rollsweep::sweep::plan::run_id(&plan.spec_hash, index), hex(&h.finalize()[..8]));
    }
    let input = plan.run(0).input.unwrap();
    let hash = rollsweep::sweep::plan::run_hash;
    let base = hash(&input);
    assert_eq!(base.len(), 16);
    let traced = rollsweep::sim::RunInput {
        config: rollsweep::sim::SimConfig { trace_rate_hz: Some(50.0), ..input.config },
        ..input.clone()
    };
    assert_eq!(hash(&traced), base, "the trace rate is not an input of the physics");
    let mut changed = Vec::new();
    changed.push(rollsweep::sim::RunInput { speed_kmh: input.speed_kmh + 1e-9, ..input.clone() });
    let mut v = input.clone();
    v.vehicle.tyre.a[2] += 1.0;
    changed.push(v);
    let mut v = input.clone();
    v.config.t_end_s += 1.0;
    changed.push(v);
    let mut v = input.clone();
    v.config.stop_at_rollover = !v.config.stop_at_rollover;
    changed.push(v);
    for (k, c) in changed.iter().enumerate() {
        assert_ne!(hash(c), base, "change {k} must change the run's hash");
    }
}

/// The spec hashes of the shipped sweeps. Each names its datasets: a change here means
/// that results directories of the shipped sweeps written by an earlier version are
/// refused as another spec's, so it must be deliberate and said in CHANGELOG.md.
#[test]
fn the_shipped_sweeps_keep_their_spec_hashes() {
    let pinned = [
        ("envelope_demo", "d9befa0fc09eb572c7cdec4b65f52ea25e8aacbebd86f1e22acc3afc745a9b81"),
        ("envelope_speed_height", "dd74f7bc7140c4735bc99b2678a205a75ab7a7f872d2846161df5be8033d35ba"),
        ("lane_change_friction", "e530e820eee0431cb6191644ccf1d03d4a1f55be604418ddbdba63b5802f41d5"),
        ("paper_case1", "b7f4236fedd9e359c6089e983a6a3e2c0df9b6b2700e489e3ca9ca1b8127b3b1"),
        ("paper_case2", "f254d1ca06456bb8837e6590e809697d8579136b99c778a15e4fe1e70a27dbc8"),
        ("paper_case3", "0eeeed7fd73778f3d3916eb07807a822c19c5b49e0aa9ff5cdbca65c40593b76"),
        ("sensitivity_case3", "03879dea4d7f6150c3f918253591f4520e18dd84ac15a827f3555bceed7a8637"),
        ("sensitivity_critical_speed", "20db6a85d23c366402d14011bdb4d98e0ed0591a515421b6e8c0359badb21727"),
        ("vehicles_envelope", "b5ae83f36929d80293489b2a9f94087c25c03db8576adcb60e159771b6aa0d36"),
    ];
    for (name, hash) in pinned {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sweeps/{name}.toml"));
        let plan = rollsweep::sweep::load(&path, rollsweep::sweep::plan::DEFAULT_MAX_RUNS).unwrap();
        assert_eq!(plan.spec_hash, hash, "{name}: its spec hash changed");
    }
}

#[test]
fn run_ids_are_stable_and_distinct() {
    let plan = load(&format!("{HEAD}[[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 61, 60]\n")).unwrap();
    let id = |i| rollsweep::sweep::plan::run_hash(&plan.run(i).input.unwrap());
    assert_eq!(id(0), id(2));
    assert_ne!(id(0), id(1));
    assert_eq!(id(0).len(), 16);
}

#[test]
fn spec_hash_ignores_comments_and_layout() {
    let a = load(&format!("{HEAD}[[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 70]\n")).unwrap();
    let b = load(&format!(
        "# a comment\n{HEAD}\n\n[[axis]]\nparam = \"speed_kmh\"   # speeds\nvalues = [60.0, 70.0]\n"
    ))
    .unwrap();
    let c = load(&format!("{HEAD}[[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 71]\n")).unwrap();
    assert_eq!(a.spec_hash, b.spec_hash);
    assert_ne!(a.spec_hash, c.spec_hash);
}

#[test]
fn a_spec_without_axes_is_one_run() {
    let plan = load(HEAD).unwrap();
    assert_eq!(plan.total, 1);
    assert!(matches!(plan.run(0).values.as_slice(), []));
}

#[test]
fn categorical_axes_take_names() {
    let plan =
        load(&format!("{HEAD}[[axis]]\nparam = \"kinematics\"\nvalues = [\"body\", \"paper\"]\n")).unwrap();
    assert_eq!(plan.run(1).values[0].1, Value::Kin(rollsweep::model::vehicle::Kinematics::Paper));
}

#[test]
fn toml_syntax_and_unknown_keys_are_located() {
    assert_eq!(
        error("name = \"t\"\nspeeed_kmh = 3\n[manoeuvre]\nkind = \"case1\"\n"),
        "spec.toml: 1 problem\n  spec.toml:2:14: `speeed_kmh`: is not a key here: did you mean `speed_kmh`? (allowed: \
         name, description, speed_kmh, vehicle, manoeuvre, sim, trace, axis, grid, threshold, calibrate, sample, sensitivity)"
    );
    let e = error("name = \"t\"\n[manoeuvre]\nkind = \"case4\"\n");
    assert!(e.starts_with("spec.toml: 1 problem\n  spec.toml:3:8: `case4` is not a manoeuvre"), "{e}");
    let e = error("name = \"t\"\n[manoeuvre\n");
    assert!(e.contains("spec.toml:2:"), "{e}");
    let e = error("name = \"t\"\n");
    assert!(e.contains("missing field `manoeuvre`"), "{e}");
}

#[test]
fn an_unknown_manoeuvre_lists_each_kind_once_and_suggests_the_nearest() {
    let kinds = rollsweep::scenario::ManoeuvreKind::ALL;
    let spec = error("name = \"t\"\n[manoeuvre]\nkind = \"fishook\"\n");
    let axis =
        error(&format!("{HEAD}[[axis]]\nparam = \"manoeuvre\"\nvalues = [\"case1\", \"sine-with-dwel\"]\n"));
    for (e, nearest) in [(&spec, "fishhook"), (&axis, "sine_with_dwell")] {
        assert!(e.contains(&format!("is not a manoeuvre: did you mean `{nearest}`?")), "{e}");
        for k in kinds {
            let listed =
                e.matches(&format!(" {},", k.name())).count() + e.matches(&format!(" {})", k.name())).count();
            assert_eq!(listed, 1, "`{}` listed {listed} times in {e}", k.name());
        }
        assert!(!e.contains("slowly-increasing-steer"), "hyphenated spellings are not listed: {e}");
    }
}

#[test]
fn a_missing_manoeuvre_does_not_hide_the_other_tables_keys() {
    let e = error("name = \"t\"\nspeeed_kmh = 60\n[vehicle]\nheigth_m = 0.6\n[sim]\nt_ned_s = 3\n");
    for said in ["`speeed_kmh`", "`vehicle.heigth_m`", "`sim.t_ned_s`", "missing field `manoeuvre`"] {
        assert!(e.contains(said), "{said} in {e}");
    }
    assert!(e.starts_with("spec.toml: 4 problems"), "{e}");
}

#[test]
fn every_problem_is_reported_at_once() {
    let e = error(
        r#"name = "bad name!"
speed_kmh = 900
[vehicle]
sprung_mass_kg = -5
wheel_mass = 3
height_m = "tall"
[manoeuvre]
kind = "case1"
duration_s = 2
[sim]
integrator = "euler"
kinematics = "rigid"
[trace]
enabled = true
rate_hz = 0
[[axis]]
param = "speed_kmh"
start = 60
stop = 80
step = 0
[[axis]]
param = "warp_factor"
values = [1]
[[axis]]
param = "height_m"
values = [0.5, 12]
[[axis]]
param = "amplitude_deg"
values = [1, 2, 3]
zip = "z"
[[axis]]
param = "friction_scale"
values = [0.5, 1.0]
zip = "z"
[[axis]]
param = "damper_front_ns_per_m"
values = [1000]
step = 100
[[axis]]
param = "manoeuvre"
values = ["case1", "zigzag"]
"#,
    );
    let expected = [
        "spec.toml: 15 problems",
        "spec.toml:1:8: `name`: \"bad name!\" must be a non-empty directory name of letters, digits, `_`, `-` and `.`",
        "spec.toml:2:13: `speed_kmh`: 900 is out of range: allowed is a number in (0, 500] km/h",
        "spec.toml:6:12: `vehicle.height_m`: must be a number (m), not string",
        "spec.toml:4:18: `vehicle.sprung_mass_kg`: -5 is out of range: allowed is a finite number > 0",
        "spec.toml:5:14: `vehicle.wheel_mass`: is not a vehicle parameter",
        "spec.toml:15:11: `trace.rate_hz`: 0 is out of range: allowed is a number in (0, 100000] Hz",
        "spec.toml:11:14: `sim.integrator`: `euler` is not one of: rk4, dopri5",
        "spec.toml:12:14: `sim.kinematics`: `rigid` is not one of: body, paper",
        "spec.toml:20:8: `axis[0].step`: 0 is out of range: allowed is a finite number > 0",
        "spec.toml:22:9: `axis[1].param`: `warp_factor` is not a parameter (allowed: speed_kmh,",
        "spec.toml:26:16: `axis[2].values[1]`: `height_m` = 12 is out of range: allowed is a number in [0, 10]",
        "spec.toml:34:7: `axis[4].zip`: zip group `z`: this axis has 2 values but axis 3 has 3; zipped axes need equal lengths",
        "spec.toml:35:1: `axis[5]`: give exactly one of `values = [...]`, `start`/`stop`/`step`, or `start`/`stop`/`count`",
        "spec.toml:41:20: `axis[6].values[1]`: `zigzag` is not a manoeuvre: use one of case1, case2, case3, ramp, sine, table",
        "spec.toml:9:14: `manoeuvre.duration_s`: does not apply to manoeuvre case1",
    ];
    for line in expected {
        assert!(e.contains(line), "missing\n  {line}\nin\n{e}");
    }
}

#[test]
fn oversized_grids_are_refused_with_their_count() {
    let text = format!(
        "{HEAD}[[axis]]\nparam = \"speed_kmh\"\nstart = 1\nstop = 400\nstep = 0.001\n[[axis]]\nparam = \"height_m\"\nstart = 0\nstop = 9\nstep = 0.001\n"
    );
    let e = error(&text);
    assert!(
        e.contains(
            "the sweep has 3591408001 runs, more than the cap of 10000000 (use --max-runs to lift it)"
        ),
        "{e}"
    );
    let (_dir, path) = write(&text);
    assert!(rollsweep::sweep::load(&path, 4_000_000_000).is_ok());
}

#[test]
fn integrator_settings_must_fit_the_integrator() {
    let e = error(&format!("{HEAD}[sim]\nintegrator = \"dopri5\"\ndt_s = 0.01\n"));
    assert!(e.contains("`sim.dt_s`: does not apply to integrator dopri5 (use rtol)"), "{e}");
    let e = error(&format!("{HEAD}[[axis]]\nparam = \"dt_s\"\nvalues = [0.01]\n"));
    assert!(e.contains("a `dt_s` axis needs sim.integrator = \"rk4\""), "{e}");
    let e = error(&format!("{HEAD}[sim]\ndt_s = 0.005\n[[axis]]\nparam = \"rtol\"\nvalues = [1e-6]\n"));
    assert!(e.contains("an `rtol` axis needs sim.integrator = \"dopri5\""), "{e}");
    // `dt_s` alone selects RK4; nothing alone selects Dormand–Prince.
    assert!(matches!(
        load(&format!("{HEAD}[sim]\ndt_s = 0.005\n")).unwrap().base.config.method,
        rollsweep::integrate::Method::Rk4 { .. }
    ));
    assert!(matches!(load(HEAD).unwrap().base.config.method, rollsweep::integrate::Method::Dopri5 { .. }));
    let e = error("name = \"t\"\n[manoeuvre]\nkind = \"sine\"\n");
    assert!(e.contains("`manoeuvre.amplitude_deg`: is required for manoeuvre sine"), "{e}");
}

#[test]
fn a_missing_steering_table_is_named() {
    let e = error("name = \"t\"\n[manoeuvre]\nkind = \"table\"\ntable = \"nowhere.csv\"\n");
    assert!(e.contains("nowhere.csv"), "{e}");
}

#[test]
fn steering_tables_are_read_relative_to_the_spec() {
    let (dir, path) = write("name = \"t\"\n[manoeuvre]\nkind = \"table\"\ntable = \"steer.csv\"\n");
    std::fs::write(dir.path().join("steer.csv"), "t_s,delta_deg\n0,0\n1,2\n").unwrap();
    let plan = rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS).unwrap();
    assert_eq!(plan.run(0).input.unwrap().manoeuvre.kind(), "table");
}

/// A spec with `entry` set to `value` where a spec writes it, on a kind that reads it.
fn spec_setting(entry: &rollsweep::scenario::registry::Entry, value: f64) -> String {
    let kind = registry_kind(entry);
    let (table, key) = match entry.toml.split_once("] ") {
        Some((table, key)) => (Some(table.trim_start_matches('[')), key),
        None => (None, entry.toml.as_str()),
    };
    let line = format!("{key} = {value:?}\n");
    let mut text = format!("name = \"walk\"\n{}", if table.is_none() { line.as_str() } else { "" });
    text +=
        &format!("[manoeuvre]\nkind = \"{kind}\"\n{}", if table == Some("manoeuvre") { &line } else { "" });
    if ["ramp", "sine", "step_steer", "double_lane_change"].contains(&kind.as_str())
        && !key.contains("amplitude")
    {
        text += "amplitude_deg = 4.0\n";
    }
    if let Some(mode) = speed_mode(entry) {
        text += &format!("speed = \"{mode}\"\n");
    }
    match table {
        Some("manoeuvre") | None => {}
        Some("trace") => text += &format!("[trace]\nenabled = true\n{line}"),
        Some(t) => text += &format!("[{t}]\n{line}"),
    }
    text
}

/// The speed mode a speed program's parameter belongs to (its start: the coast's).
fn speed_mode(entry: &rollsweep::scenario::registry::Entry) -> Option<&'static str> {
    let key = entry.key();
    (entry.group == rollsweep::scenario::registry::Group::Speed)
        .then(|| ["brake", "hold"].into_iter().find(|m| key.starts_with(m)).unwrap_or("coast"))
}

/// The kind a registry walk sets `entry` on: the first that reads it (not a table kind,
/// which needs a file).
fn registry_kind(entry: &rollsweep::scenario::registry::Entry) -> String {
    use rollsweep::scenario::ManoeuvreKind;
    match entry.key() {
        "amplitude_x_delta03g" => "fishhook".into(),
        _ => entry
            .kinds
            .iter()
            .find(|k| **k != ManoeuvreKind::Table)
            .map_or("case1".to_string(), |k| k.name().to_string()),
    }
}

/// A value the entry refuses, if it refuses any finite number.
fn out_of_range(entry: &rollsweep::scenario::registry::Entry) -> Option<f64> {
    [-1e30, 1e30].into_iter().find(|x| !entry.quantity.allowed.contains(*x))
}

/// A value the entry takes: its default, or (for the amplitudes, whose default is the
/// kind's) a small one.
fn in_range(entry: &rollsweep::scenario::registry::Entry) -> f64 {
    entry.default_value.unwrap_or(match entry.key() {
        "amplitude_x_delta03g" => 1.5,
        "handwheel_amplitude_deg" => 90.0,
        _ => 4.0,
    })
}

#[test]
fn the_registry_walk_every_entry_is_settable_listed_checked_and_carries_its_unit() {
    let listed = rollsweep::cli::report::params_json();
    let listed = listed.as_array().unwrap();
    let entries = rollsweep::scenario::registry::entries();
    assert!(entries.len() > 60, "run, manoeuvre, driver and vehicle: {}", entries.len());
    for e in &entries {
        let key = e.key();
        let row = listed.iter().find(|r| r["parameter"] == key).unwrap_or_else(|| panic!("{key} is listed"));
        assert_eq!(row["unit"], e.quantity.unit, "{key}");
        assert_eq!(row["allowed"], e.quantity.allowed.to_string(), "{key}");
        assert!(!e.quantity.doc.is_empty(), "{key} has a doc");

        let text = spec_setting(e, in_range(e));
        load(&text).unwrap_or_else(|err| panic!("{key} settable from TOML:\n{text}\n{err}"));

        if let Some(bad) = out_of_range(e) {
            let err = error(&spec_setting(e, bad));
            let written = e.toml.rsplit(' ').next().unwrap();
            assert!(err.contains(written), "{key} named as written, {written}: {err}");
            assert!(err.contains(&e.quantity.allowed_text()), "{key}: range and unit in {err}");
        }

        if let Some(axis) = &e.axis {
            let text = format!(
                "{}[[axis]]\nparam = \"{axis}\"\nvalues = [{:?}]\n",
                spec_setting(e, in_range(e)),
                in_range(e)
            );
            let plan = load(&text).unwrap_or_else(|err| panic!("{axis} sweepable:\n{text}\n{err}"));
            let schema = rollsweep::output::runs::table(&plan).schema();
            let column = axis.replace('.', "_");
            let field =
                schema.field_with_name(&column).unwrap_or_else(|_| panic!("{column} in runs.parquet"));
            let unit = field.metadata().get("unit").map(String::as_str).unwrap_or("");
            assert_eq!(unit, e.quantity.unit, "{column}'s unit");
        }
    }
}

/// One mutation of a spec's text: what a hostile or careless user does to a file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Delete line `n`.
    Delete(usize),
    /// Replace the value on line `n` (after `=`) with `value`.
    Value(usize, &'static str),
    /// Write line `n` twice (a duplicated key or table).
    Duplicate(usize),
    /// Insert a section header before line `n`.
    Section(usize, &'static str),
}

const EXTREMES: [&str; 14] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "\"\"",
    "\"x\"",
    "[]",
    "[1e9, -1e9]",
    "true",
    "9223372036854775807",
];
const SECTIONS: [&str; 6] = ["[sim]", "[vehicle]", "[[axis]]", "[[grid]]", "[sample]", "[threshold]"];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0..80usize).prop_map(Mutation::Delete),
        (0..80usize, proptest::sample::select(&EXTREMES[..])).prop_map(|(n, v)| Mutation::Value(n, v)),
        (0..80usize).prop_map(Mutation::Duplicate),
        (0..80usize, proptest::sample::select(&SECTIONS[..])).prop_map(|(n, s)| Mutation::Section(n, s)),
    ]
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for m in mutations {
        if lines.is_empty() {
            break;
        }
        let at = |n: usize| n % lines.len();
        match m {
            Mutation::Delete(n) => {
                lines.remove(at(*n));
            }
            Mutation::Value(n, v) => {
                let i = at(*n);
                if let Some((key, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{key}= {v}");
                }
            }
            Mutation::Duplicate(n) => {
                let i = at(*n);
                lines.insert(i, lines[i].clone());
            }
            Mutation::Section(n, s) => lines.insert(at(*n), s.to_string()),
        }
    }
    lines.join("\n") + "\n"
}

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]
    /// A shipped spec, mutated: never a panic; a refused spec names the line of every
    /// problem it can place and says something for each; an accepted one resolves its first
    /// and last runs and simulates its first.
    #[test]
    fn a_mutated_spec_is_refused_with_its_lines_or_runs(
        spec in proptest::sample::select(&[
            "paper_case1", "paper_case3", "envelope_demo", "envelope_speed_height", "lane_change_friction",
            "sensitivity_case3", "sensitivity_critical_speed", "vehicles_envelope",
        ][..]),
        mutations in proptest::collection::vec(mutation(), 1..4),
    ) {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
        let path = dir.join(format!("{spec}.toml"));
        let text = mutate(&std::fs::read_to_string(&path).unwrap(), &mutations);
        let loaded = std::panic::catch_unwind(|| rollsweep::sweep::load_text(&path, &text, DEFAULT_MAX_RUNS));
        prop_assert!(loaded.is_ok(), "planning panicked on:\n{text}");
        match loaded.unwrap() {
            Err(rollsweep::sweep::Error::Spec { problems, .. }) => {
                prop_assert!(!problems.is_empty());
                for p in &problems {
                    prop_assert!(!p.message.is_empty(), "{p:?}");
                    prop_assert!(
                        p.line_col.is_some() || p.key.is_empty() || !text.contains(p.key.split(['.', '[']).next().unwrap()),
                        "a problem of a key that is in the file names no line: {p:?}\n{text}"
                    );
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(plan) => {
                prop_assert!(plan.total > 0);
                let first = plan.run(0);
                let last = std::panic::catch_unwind(|| plan.run(plan.total - 1));
                prop_assert!(last.is_ok(), "resolving the last run panicked on:\n{text}");
                if let Ok(mut input) = first.input {
                    input.config.t_end_s = input.config.t_end_s.min(3.0);
                    let out = std::panic::catch_unwind(|| rollsweep::sim::simulate(&input));
                    prop_assert!(out.is_ok(), "the first run panicked on:\n{text}");
                }
            }
        }
    }
}

/// Each run's first appearance by comparing every run's content hash: the definition
/// that the plan's structure must reproduce.
fn firsts_by_hash(plan: &Plan) -> Vec<u64> {
    let mut first = std::collections::HashMap::new();
    (0..plan.total)
        .map(|i| match plan.run(i).input {
            Ok(input) => *first.entry(rollsweep::sweep::plan::run_hash(&input)).or_insert(i),
            Err(_) => i,
        })
        .collect()
}

#[test]
fn the_shipped_sweeps_repeat_where_their_contents_do() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut repeated = 0;
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        if entry.path().extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let plan = rollsweep::sweep::load(&entry.path(), DEFAULT_MAX_RUNS).unwrap();
        let repeats = plan.repeats();
        for (i, first) in firsts_by_hash(&plan).into_iter().enumerate() {
            let seen = repeats.occurrence(&plan, &plan.run(i as u64));
            assert_eq!(seen.first, first, "{}: run {i}", entry.path().display());
            repeated += (first != i as u64) as usize;
        }
    }
    assert!(repeated > 0, "the paper sweeps share runs between their grids");
}

/// Above the 2 000 000 runs up to which every run used to be hashed, repeats are found
/// the same way: a later grid's runs name the first grid's, a duplicate value its first.
#[test]
fn repeats_are_found_in_a_plan_of_more_than_two_million_runs() {
    let text = format!(
        "{HEAD}[sim]\nt_end_s = 0.2\n\
         [[grid]]\n[[grid.axis]]\nparam = \"speed_kmh\"\nstart = 40\nstop = 239.9\nstep = 0.1\n\
         [[grid.axis]]\nparam = \"height_m\"\nstart = 0.4\nstop = 0.5099\nstep = 0.0001\n\
         [[grid]]\n[[grid.axis]]\nparam = \"height_m\"\nvalues = [0.45, 0.45, 0.6]\n\
         [[grid.axis]]\nparam = \"speed_kmh\"\nvalues = [60, 61.5]\n"
    );
    let plan = load(&text).unwrap();
    let big = 2000 * 1100;
    assert_eq!(plan.total, big + 6);
    // 60 and 61.5 km/h at h = 0.45 m are runs 200·1100 + 500 and 215·1100 + 500.
    let firsts = [220_500, 237_000];
    let indices: Vec<u64> = firsts.iter().copied().chain(big..big + 6).collect();
    let batch = rollsweep::jobs::collect_items(&plan, "big.toml", &text, &indices, 2).unwrap();
    let column = |name: &str| {
        let c = batch.column_by_name(name).unwrap();
        use arrow_array::Array;
        let c = c.as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
        (0..c.len()).map(|i| c.is_valid(i).then(|| c.value(i).to_string())).collect::<Vec<_>>()
    };
    let id = |i: u64| Some(rollsweep::sweep::plan::run_id(&plan.spec_hash, i));
    let expected = [None, None, id(firsts[0]), id(firsts[1]), id(firsts[0]), id(firsts[1]), None, None];
    assert_eq!(column("same_as"), expected);
    let hashes = column("run_hash");
    assert_eq!((&hashes[2], &hashes[3]), (&hashes[0], &hashes[1]), "a repeat has its first's content");
    assert_eq!((&hashes[4], &hashes[5]), (&hashes[0], &hashes[1]));
}

/// A value of the entry inside its range and other than its default.
fn other_value(entry: &rollsweep::scenario::registry::Entry) -> f64 {
    let base = in_range(entry);
    [base * 0.9, base * 1.1, base + 0.1, base - 0.1, 0.5, 1.0]
        .into_iter()
        .find(|v| *v != base && entry.quantity.allowed.contains(*v))
        .expect("a second value in range")
}

/// The registry walk's other half: every entry is settable from the command line and
/// from Python's keywords, both landing in the same request, which then resolves. Run
/// settings have their own flag (`--t-end-s`, `t_end_s=`); the others go through
/// `--set KEY=VALUE` and `set={KEY: VALUE}`.
#[test]
fn every_registry_entry_is_settable_by_flag_and_by_python_keyword() {
    use clap::Parser;
    use rollsweep::model::quantity::Choice;
    use rollsweep::request::SimRequest;
    use rollsweep::scenario::registry::Group;
    #[derive(Parser)]
    struct One {
        #[command(flatten)]
        request: SimRequest,
    }
    let parse =
        |args: &[String]| One::try_parse_from(std::iter::once("t".to_string()).chain(args.iter().cloned()));
    for e in rollsweep::scenario::registry::entries() {
        let (key, value) = (e.key(), other_value(&e));
        let kind = rollsweep::scenario::ManoeuvreKind::from_name(&registry_kind(&e)).unwrap();
        let mut flags = vec!["--manoeuvre".to_string(), kind.name().to_string()];
        let mut keywords = serde_json::json!({ "manoeuvre": kind.name() });
        if ["ramp", "sine", "step_steer", "double_lane_change"].contains(&kind.name())
            && !key.contains("amplitude")
        {
            flags.extend(["--amplitude-deg".into(), "4".into()]);
            keywords["amplitude_deg"] = serde_json::json!(4.0);
        }
        if let Some(mode) = speed_mode(&e) {
            flags.extend(["--speed".into(), mode.into()]);
            keywords["speed"] = serde_json::json!(mode);
        }
        match e.group {
            Group::Run => {
                flags.extend([format!("--{}", key.replace('_', "-")), value.to_string()]);
                keywords[key] = serde_json::json!(value);
            }
            _ => {
                flags.extend(["--set".into(), format!("{key}={value}")]);
                keywords["set"] = serde_json::json!({ key: value });
            }
        }
        let by_flag = parse(&flags).unwrap_or_else(|err| panic!("{key} by flag: {err}")).request;
        let by_keyword: SimRequest =
            serde_json::from_value(keywords.clone()).unwrap_or_else(|err| panic!("{key} by keyword: {err}"));
        assert_eq!(by_flag, by_keyword, "{key}: flag and keyword give one request");
        let resolved = |r: &SimRequest| {
            let run = r.run.request(Some(r.trace_rate_hz)).unwrap_or_else(|err| panic!("{key}: {err}"));
            format!("{:?}", run.resolve("walk").unwrap_or_else(|err| panic!("{key} resolves: {err}")))
        };
        let without = parse(&flags[..flags.len() - 2]).unwrap().request;
        assert_ne!(resolved(&by_flag), resolved(&without), "{key} = {value} changes the run");
    }
}
