//! Guards the `rollsweep sim` command line: the JSON keys scripts rely on, the readable
//! table, the trace file, and clear errors for bad input.

use std::process::Command;

fn rollsweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().expect("binary runs")
}

#[test]
fn sim_json_has_the_documented_keys() {
    let out = rollsweep(&[
        "sim",
        "--case",
        "1",
        "--amplitude-deg",
        "5",
        "--speed-kmh",
        "60",
        "--height-m",
        "0.55",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "peak_roll_deg",
        "peak_roll_time_s",
        "peak_ri",
        "peak_ri_time_s",
        "rollover",
        "rollover_time_s",
        "wheel_lift_time_s",
        "min_fz_n",
        "peak_ay_g",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["min_fz_n"].as_array().unwrap().len(), 4);
    assert_eq!(v["rollover"], false);
    assert!(v["rollover_time_s"].is_null());
    let roll = v["peak_roll_deg"].as_f64().unwrap();
    assert!((4.7..4.9).contains(&roll), "{roll}");
    assert_eq!(v["input"]["manoeuvre"], "case1");
}

#[test]
fn sim_prints_a_readable_table() {
    let out = rollsweep(&[
        "sim",
        "--case",
        "2",
        "--amplitude-deg",
        "8",
        "--height-m",
        "0.9",
        "--speed-kmh",
        "85",
        "--kinematics",
        "paper",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("peak roll"), "{text}");
    assert!(text.contains("rollover               YES"), "{text}");
}

#[test]
fn sim_writes_a_trace_with_units_in_its_columns() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trace.parquet");
    let out = rollsweep(&[
        "sim",
        "--case",
        "3",
        "--speed-kmh",
        "70",
        "--trace",
        path.to_str().unwrap(),
        "--trace-rate-hz",
        "50",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (schema, batches, meta) = rollsweep::output::parquet::read_file(&path).unwrap();
    let names: Vec<_> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    for c in ["t_s", "roll_deg", "ri", "fz_fl_n", "fz_rr_n", "ay_g", "delta_deg", "x_m"] {
        assert!(names.contains(&c), "missing {c} in {names:?}");
    }
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 12 * 50 + 1);
    assert_eq!(schema.field_with_name("fz_fl_n").unwrap().metadata()["unit"], "N");
    assert_eq!(meta["rollsweep.version"], env!("CARGO_PKG_VERSION"));
    assert!(meta["rollsweep.run"].contains("case3"));
}

#[test]
fn bad_input_names_every_field_and_range() {
    let out = rollsweep(&[
        "sim",
        "--manoeuvre",
        "sine",
        "--frequency-hz",
        "-2",
        "--speed-kmh",
        "900",
        "--set",
        "height_m=-1",
        "--set",
        "wheel_mass=3",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    for needle in [
        "command line: 5 invalid values",
        "`frequency_hz`: -2 is out of range: allowed is a number in (0, 100] Hz",
        "`speed_kmh`: 900 is out of range: allowed is a number in (0, 500] km/h",
        "`height_m`: -1 is out of range: allowed is a number in [0, 10]",
        "`wheel_mass`: is not a vehicle parameter",
        "`amplitude_deg`: is required for manoeuvre sine",
    ] {
        assert!(err.contains(needle), "missing {needle:?} in:\n{err}");
    }
}

#[test]
fn a_bad_steering_table_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("steer.csv");
    std::fs::write(&path, "t_s,delta_deg\n0,0\n2,1\n1,3\n").unwrap();
    let out = rollsweep(&["sim", "--manoeuvre", "table", "--table", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("steer.csv") && err.contains("not greater than the previous time"), "{err}");
}

#[test]
fn a_steering_table_drives_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("steer.csv");
    // The same shape as case 1 with A = 5°.
    std::fs::write(&path, "t_s,delta_deg\n0,0\n1,0\n2,5\n12,5\n").unwrap();
    let table = rollsweep(&["sim", "--manoeuvre", "table", "--table", path.to_str().unwrap(), "--json"]);
    let preset = rollsweep(&["sim", "--case", "1", "--amplitude-deg", "5", "--json"]);
    let a: serde_json::Value = serde_json::from_slice(&table.stdout).unwrap();
    let b: serde_json::Value = serde_json::from_slice(&preset.stdout).unwrap();
    assert_eq!(a["peak_roll_deg"], b["peak_roll_deg"]);
}

#[test]
fn bench_reports_the_documented_figures() {
    let out = rollsweep(&["bench", "--json", "--repeat", "1", "--threads", "2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "runs_per_s",
        "rtf_per_core",
        "rhs_per_run",
        "ns_per_rhs",
        "parallel_efficiency",
        "write_share",
        "peak_rss_mb",
        "threads",
        "speedup_vs_scalar",
        "kernel_speedup_vs_scalar",
        "ns_per_rhs_kernel_scalar",
        "host_parallel_efficiency",
        "parallel_efficiency_vs_host",
    ] {
        assert!(v[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {}", v[key]);
    }
    // The integrator's own cost is a difference of two timings (a run's, less its bare
    // evaluations'), floored at 0: on a loaded machine the floor is a real outcome, so
    // only its presence is asserted, not its size.
    assert!(v["ns_per_rhs_integrator"].as_f64().is_some_and(|x| x >= 0.0), "{}", v["ns_per_rhs_integrator"]);
    assert_eq!(v["threads"], 2);
    // One round behind every median, each with all its passes' times.
    let rounds = v["rounds"].as_array().unwrap();
    assert_eq!(rounds.len(), 1);
    for key in ["one_thread_s", "scalar_s", "threads_s", "host_one_thread_s", "host_threads_s"] {
        assert!(rounds[0][key].as_f64().is_some_and(|x| x > 0.0), "{key}: {}", rounds[0][key]);
    }
    let (one, many) = (rounds[0]["one_thread_s"].as_f64().unwrap(), rounds[0]["threads_s"].as_f64().unwrap());
    let efficiency = v["parallel_efficiency"].as_f64().unwrap();
    assert!((efficiency - one / many / 2.0).abs() < 1e-12, "the median of one round is that round");
    assert_eq!(v["workload"]["runs"], 1380);
    assert!(v["workload"]["description"].as_str().unwrap().contains("paper cases 1-3"));
    // Not a speed assertion: the figures must merely be consistent with each other.
    let rhs = v["rhs_per_run"].as_f64().unwrap();
    assert!((500.0..10_000.0).contains(&rhs), "{rhs}");
    assert!(v["write_share"].as_f64().unwrap() < 1.0);
    // The integrator's share is part of an evaluation's cost in a run, not more than it.
    assert!(v["ns_per_rhs_integrator"].as_f64().unwrap() < v["ns_per_rhs"].as_f64().unwrap());
    assert_eq!(v["kernel"], "simd");
    let path = v["simd_path"].as_str().unwrap();
    assert!(["sse2", "avx2"].contains(&path), "{path}");
    // The scalar kernel alone has nothing to compare with.
    let out = rollsweep(&["bench", "--json", "--repeat", "1", "--threads", "1", "--kernel", "scalar"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!((v["kernel"].as_str(), v["speedup_vs_scalar"].is_null()), (Some("scalar"), true));
    assert!(v["rounds"][0]["scalar_s"].is_null());
}

/// A spec in a temporary folder.
fn spec_file(dir: &std::path::Path, text: &str) -> std::path::PathBuf {
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn every_unknown_key_is_reported_in_one_run_with_a_suggestion() {
    let tmp = tempfile::tempdir().unwrap();
    let p = spec_file(
        tmp.path(),
        "name = \"t\"\n[vehicle]\nhieght_m = 0.6\n[manoeuvre]\nkind = \"case2\"\namplitud_deg = 3\n\
         [sim]\nt_ends = 3\n[[axis]]\nparam = \"speed_kmh\"\nstart = 40\nstopp = 50\nstep = 10\n",
    );
    let out = rollsweep(&["plan", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    for want in ["`height_m`?", "`amplitude_deg`?", "`t_end_s`?", "`stop`?"] {
        assert!(err.contains(&format!("did you mean {want}")), "missing {want}: {err}");
    }
    // Top to bottom, each with its line.
    let lines: Vec<usize> = err
        .lines()
        .filter_map(|l| l.trim().strip_prefix(&format!("{}:", p.display())))
        .filter_map(|r| r.split(':').next()?.parse().ok())
        .collect();
    assert!(lines.windows(2).all(|w| w[0] <= w[1]) && lines.len() >= 4, "{err}");
}

#[test]
fn both_spellings_of_a_multi_word_value_work_everywhere() {
    let tmp = tempfile::tempdir().unwrap();
    for kind in ["step_steer", "step-steer"] {
        let out = rollsweep(&["sim", "--manoeuvre", kind, "--amplitude-deg", "3", "--json"]);
        assert!(out.status.success(), "{kind}: {}", String::from_utf8_lossy(&out.stderr));
        let p = spec_file(
            tmp.path(),
            &format!("name = \"t\"\n[manoeuvre]\nkind = \"{kind}\"\namplitude_deg = 3\n"),
        );
        let out = rollsweep(&["plan", p.to_str().unwrap()]);
        assert!(out.status.success(), "{kind}: {}", String::from_utf8_lossy(&out.stderr));
    }
    let out = rollsweep(&["sim", "--manoeuvre", "stepsteer"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("step_steer") && err.contains("sine_with_dwell"), "names the allowed values: {err}");
}

#[test]
fn threads_zero_is_refused_and_errors_are_said_once() {
    let out = rollsweep(&["sweep", "sweeps/paper_case1.toml", "--threads", "0"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("0 threads cannot run anything"));
    let out = rollsweep(&["sweep", "sweeps"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim(),
        "error: sweeps: is a directory: give a sweep spec file (.toml), such as sweeps/paper_case1.toml"
    );
    let out = rollsweep(&["sweep", "sweeps/paper_case1.toml", "--out", "Cargo.toml"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        err.trim(),
        "error: Cargo.toml: is a file, not a directory: --out names the results directory"
    );
    let out = rollsweep(&["plan", "no/such.toml"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn sim_echoes_the_amplitude_as_written() {
    let out = rollsweep(&["sim", "--case", "2", "--amplitude-deg", "3", "--t-end-s", "1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("\"amplitude_deg\": 3.0"), "{text}");
}

#[test]
fn the_shipped_steering_table_runs_as_the_readme_says() {
    let out = rollsweep(&["sim", "--manoeuvre", "table", "--table", "sweeps/steer.csv", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["peak_roll_deg"].as_f64().unwrap() > 1.0, "{v}");
    assert_eq!(v["input"]["amplitude_deg"], 4.0, "the table's peak |δ|");
}

#[test]
fn a_usage_error_exits_2_on_every_subcommand() {
    use clap::CommandFactory;
    let cli = rollsweep::cli::args::Cli::command();
    let subs: Vec<&str> = cli.get_subcommands().map(|c| c.get_name()).collect();
    assert!(subs.contains(&"lane-change") && subs.contains(&"sensitivity"), "{subs:?}");
    for sub in subs {
        let out = rollsweep(&[sub, "--no-such-flag"]);
        assert_eq!(out.status.code(), Some(2), "{sub}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(String::from_utf8_lossy(&out.stderr).contains("--no-such-flag"), "{sub} names the flag");
    }
    assert_eq!(rollsweep(&["no-such-command"]).status.code(), Some(2));
}

/// Commands that print to stdout, each quick: the subcommands' usual reports, text and
/// JSON.
fn printing_commands(dir: &std::path::Path) -> Vec<Vec<String>> {
    let spec = spec_file(
        dir,
        "name = \"pipe\"\nspeed_kmh = 60\n[manoeuvre]\nkind = \"case1\"\n[sim]\nt_end_s = 0.5\n[[axis]]\nparam = \"height_m\"\nvalues = [0.5, 0.6]\n",
    );
    let spec = spec.to_str().unwrap().to_string();
    let out = dir.join("out").to_str().unwrap().to_string();
    let sim = "sim --case 1 --amplitude-deg 5 --speed-kmh 60 --t-end-s 0.5";
    let lines = [
        "params",
        "params --json",
        "vehicles",
        "vehicles --json",
        sim,
        &format!("{sim} --json"),
        "delta03g --vehicle paper_sedan",
        "delta03g --vehicle paper_sedan --json",
        "threshold --case 2 --amplitude-deg 8 --height-m 0.9 --t-end-s 2 --axis speed_kmh --range 40 200 --tolerance 20",
        "calibrate --case 1 --speed-kmh 60 --t-end-s 2 --parameter amplitude_deg --metric peak_roll_deg --target 4 --range 1 15",
        &format!("plan {spec}"),
        &format!("plan {spec} --json"),
        &format!("sweep {spec} --out {out} --quiet"),
    ];
    lines.iter().map(|l| l.split_whitespace().map(str::to_string).collect()).collect()
}

fn run_with_stdout(args: &[String], stdout: std::process::Stdio) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_rollsweep"));
    c.args(args).stdout(stdout).stderr(std::process::Stdio::piped());
    c.spawn().expect("binary runs").wait_with_output().unwrap()
}

#[test]
fn a_closed_pipe_ends_every_command_quietly_with_status_0() {
    let dir = tempfile::tempdir().unwrap();
    for args in printing_commands(dir.path()) {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = run_with_stdout(&args, writer.into());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("Broken pipe"), "{args:?} is quiet: {err}");
    }
}

#[test]
fn a_full_disk_on_stdout_is_one_error_line_and_status_1() {
    if !std::path::Path::new("/dev/full").exists() {
        eprintln!("no /dev/full on this system: skipped");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    for args in printing_commands(dir.path()) {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let out = run_with_stdout(&args, full.into());
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(lines[0].starts_with("error:") && lines[0].contains("No space left"), "{args:?}: {err}");
    }
}

#[test]
fn a_full_disk_on_stderr_does_not_panic() {
    if !std::path::Path::new("/dev/full").exists() {
        return;
    }
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["sim", "--case", "1", "--speed-kmh", "-5"])
        .stderr(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "the error is an error even when it cannot be said");
}

#[test]
fn an_unknown_rollsweep_variable_or_value_is_refused_with_the_allowed_names() {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["params"])
        .env("ROLLSWEEP_SIMD", "bogus")
        .env("ROLLSWEEP_EXIT_AT_FILE_OP", "soon")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(out.stdout.is_empty(), "nothing runs");
    assert!(err.contains("ROLLSWEEP_SIMD=\"bogus\"") && err.contains("sse2"), "{err}");
    assert!(err.contains("ROLLSWEEP_EXIT_AT_FILE_OP=\"soon\"") && err.contains("positive integer"), "{err}");
    let typo =
        Command::new(env!("CARGO_BIN_EXE_rollsweep")).arg("params").env("ROLLSWEEP_SMID", "sse2").output();
    let err = String::from_utf8_lossy(&typo.as_ref().unwrap().stderr).to_string();
    assert!(
        err.contains("ROLLSWEEP_SMID is not one rollsweep reads") && err.contains("ROLLSWEEP_SIMD"),
        "{err}"
    );
    let ok =
        Command::new(env!("CARGO_BIN_EXE_rollsweep")).arg("params").env("ROLLSWEEP_SIMD", "sse2").output();
    assert!(ok.unwrap().status.success());
}

/// The kinds that have no default amplitude.
const NO_DEFAULT_AMPLITUDE: [&str; 4] = ["ramp", "sine", "step_steer", "double_lane_change"];

/// The command-line arguments that pick `kind` (a registry kind name).
fn kind_args(kind: &str) -> Vec<String> {
    match kind.strip_prefix("case") {
        Some(n) => vec!["--case".into(), n.into()],
        None => vec!["--manoeuvre".into(), kind.into()],
    }
}

#[test]
fn the_registry_walk_every_listed_entry_is_settable_and_checked_on_the_command_line() {
    let listing = rollsweep(&["params", "--json"]);
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&listing.stdout).unwrap();
    let table = String::from_utf8(rollsweep(&["params"]).stdout).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("t.parquet").to_str().unwrap().to_string();
    for row in &rows {
        let key = row["parameter"].as_str().unwrap();
        let unit = row["unit"].as_str().unwrap();
        assert!(table.lines().any(|l| l.starts_with(key) && l.contains(unit)), "{key} [{unit}] in `params`");
        let applies = row["applies_to"].as_str().unwrap();
        let kind = match key {
            "amplitude_x_delta03g" => "fishhook",
            _ => applies.split(", ").find(|k| *k != "all" && *k != "table").unwrap_or("case1"),
        };
        let flagged = row["group"] == "run" || key.contains("amplitude");
        let setting = |v: f64| -> Vec<String> {
            let mut a = match flagged {
                true => vec![format!("--{}", key.replace('_', "-")), format!("{v:?}")],
                false => vec!["--set".into(), format!("{key}={v:?}")],
            };
            if key == "trace_rate_hz" {
                a.extend(["--trace".to_string(), trace.clone()]);
            }
            a
        };
        let good = row["default"].as_f64().unwrap_or(match key {
            "amplitude_x_delta03g" => 1.5,
            "handwheel_amplitude_deg" => 90.0,
            _ => 4.0,
        });
        let mut args: Vec<String> = vec!["sim".into()];
        if key != "t_end_s" {
            args.extend(["--t-end-s".to_string(), "0.3".to_string()]);
        }
        args.extend(kind_args(kind));
        if row["group"] == "speed" {
            // Each speed parameter belongs to a mode: the brake's, the hold's, or the start of both.
            let mode = ["brake", "hold"].into_iter().find(|m| key.starts_with(m)).unwrap_or("coast");
            args.extend(["--speed".to_string(), mode.to_string()]);
        }
        if NO_DEFAULT_AMPLITUDE.contains(&kind) && !key.contains("amplitude") {
            args.extend(["--amplitude-deg".to_string(), "4".to_string()]);
        }
        let run = |extra: Vec<String>| {
            let mut a = args.clone();
            a.extend(extra);
            Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(&a).output().unwrap()
        };
        let ok = run(setting(good));
        assert!(ok.status.success(), "{key}={good}: {}", String::from_utf8_lossy(&ok.stderr));
        let allowed = row["allowed"].as_str().unwrap();
        if allowed != "a finite number" {
            let bad = -1e30;
            let refused = run(setting(bad));
            let err = String::from_utf8_lossy(&refused.stderr);
            assert_eq!(refused.status.code(), Some(1), "{key}={bad}: {err}");
            assert!(err.contains(key) && err.contains(allowed), "{key}: {allowed} in {err}");
            if !matches!(unit, "" | "1" | "-") {
                assert!(err.contains(&format!("{allowed} {unit}")), "{key}: the unit {unit} in {err}");
            }
        }
    }
}

/// A rollover test whose vehicle defeats the step control stops at its δ_0.3g ramp, with
/// the reason and status 1 (the guide: no vehicle is known that fails only the fishhooks).
#[test]
fn a_rollover_test_whose_ramp_fails_says_why_with_status_1() {
    let out = rollsweep(&["rollover-test", "--set", "unsprung_mass_front_kg=1e-30"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("δ_0.3g of paper_sedan") && err.contains("step size underflow"), "{err}");
}

/// Every keyword the Python stubs document for `sim`, `threshold`, `calibrate`,
/// `lane_change` and `tyre` (each a flag of the subcommand) fills its request: given alone, with a
/// value of its documented type, it changes the request from its defaults.
#[test]
fn every_documented_keyword_lands_in_its_request() {
    use rollsweep::cli::stubs::{keywords, FLAG_FUNCTIONS};
    use rollsweep::request::{
        CalibrateRequest, LaneChangeRequest, SimRequest, ThresholdRequest, TyreRequest,
    };
    fn lands<T: serde::de::DeserializeOwned + Default + PartialEq>(v: serde_json::Value) -> bool {
        serde_json::from_value::<T>(v).is_ok_and(|r| r != T::default())
    }
    let mut checked = 0;
    for (function, command) in FLAG_FUNCTIONS {
        for k in keywords(command) {
            let literals: Vec<&str> = k.ty.split('"').skip(1).step_by(2).collect();
            let value = match k.ty.as_str() {
                "bool" => serde_json::json!(true),
                t if t.starts_with("Literal") => serde_json::json!(literals.last().unwrap()),
                t if t.starts_with("Sequence[float]") => serde_json::json!([1.5, 2.5]),
                t if t.starts_with("Mapping") => serde_json::json!({"height_m": 0.61}),
                t if t.starts_with("int") => serde_json::json!(2),
                t if t.starts_with("float") => serde_json::json!(0.123),
                _ => serde_json::json!("x"),
            };
            let one = serde_json::json!({ k.name.clone(): value });
            let ok = match command {
                "sim" => lands::<SimRequest>(one),
                "threshold" => lands::<ThresholdRequest>(one),
                "calibrate" => lands::<CalibrateRequest>(one),
                "lane-change" => k.name == "out" || lands::<LaneChangeRequest>(one),
                "tyre" => k.name == "chart" || lands::<TyreRequest>(one),
                other => panic!("{other}"),
            };
            assert!(ok, "{function}({}=...) does not reach its request ({})", k.name, k.ty);
            checked += 1;
        }
    }
    assert!(checked > 130, "{checked} keywords");
}

/// A run with every kind of input changed from its default: the speed program and its
/// braking, a `--set` override, the friction scale, the height, the integrator, the
/// kinematics, the duration and the trace rate.
const MANY_INPUTS: [&str; 31] = [
    "--case",
    "3",
    "--speed",
    "brake",
    "--brake-decel-g",
    "0.3",
    "--brake-ramp-s",
    "0.3",
    "--speed-start-s",
    "1.5",
    "--set",
    "spring_front_n_per_m=60000",
    "--friction-scale",
    "0.8",
    "--height-m",
    "0.6",
    "--speed-kmh",
    "75",
    "--integrator",
    "rk4",
    "--dt-s",
    "0.004",
    "--kinematics",
    "paper",
    "--t-end-s",
    "8",
    "--air-density-kg-m3",
    "1.1",
    "--trace-rate-hz",
    "50",
    "--continue-after-rollover",
];

#[test]
fn a_run_record_holds_every_input_and_reruns_to_the_same_bits() {
    let dir = tempfile::tempdir().unwrap();
    let trace = dir.path().join("trace.parquet");
    let mut args = vec!["sim", "--json", "--trace", trace.to_str().unwrap()];
    args.extend(MANY_INPUTS);
    let out = rollsweep(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let record: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let request = &record["input"]["request"];
    for (key, value) in [
        ("speed", serde_json::json!("brake")),
        ("brake_decel_g", serde_json::json!(0.3)),
        ("brake_ramp_s", serde_json::json!(0.3)),
        ("speed_start_s", serde_json::json!(1.5)),
        ("set", serde_json::json!({"spring_front_n_per_m": 60000.0})),
        ("friction_scale", serde_json::json!(0.8)),
        ("integrator", serde_json::json!("rk4")),
        ("air_density_kg_m3", serde_json::json!(1.1)),
        ("trace_rate_hz", serde_json::json!(50.0)),
        ("continue_after_rollover", serde_json::json!(true)),
    ] {
        assert_eq!(request[key], value, "{key} in {request}");
    }
    let json = dir.path().join("record.json");
    std::fs::write(&json, &out.stdout).unwrap();
    let (_, batches, meta) = rollsweep::output::parquet::read_file(&trace).unwrap();
    let stored: serde_json::Value = serde_json::from_str(&meta["rollsweep.run"]).unwrap();
    assert_eq!(stored, record["input"], "the trace holds the record --json prints");
    for from in [&json, &trace] {
        let again = dir.path().join("again.parquet");
        let rerun = rollsweep(&[
            "sim",
            "--from-record",
            from.to_str().unwrap(),
            "--json",
            "--trace",
            again.to_str().unwrap(),
        ]);
        assert!(rerun.status.success(), "{}", String::from_utf8_lossy(&rerun.stderr));
        assert_eq!(rerun.stdout, out.stdout, "rerun from {}", from.display());
        let (_, rerun_batches, _) = rollsweep::output::parquet::read_file(&again).unwrap();
        assert_eq!(rerun_batches, batches, "the trace of the rerun from {}", from.display());
    }
}

#[test]
fn a_record_is_rerun_alone_and_a_key_it_does_not_know_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("record.json");
    std::fs::write(&record, r#"{"input": {"request": {"case": 2, "wingspan_m": 3}}}"#).unwrap();
    let out = rollsweep(&["sim", "--from-record", record.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("record.json") && err.contains("`wingspan_m`"), "{err}");
    let out = rollsweep(&["sim", "--from-record", record.to_str().unwrap(), "--case", "3"]);
    assert_eq!(out.status.code(), Some(2), "a record takes no other flag of the run");
}

/// The first key of each group of the parameters reference, with the commands its
/// sentence says `--set` takes it on.
fn set_commands_by_group() -> Vec<(String, Vec<String>)> {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference/parameters.md"))
        .unwrap();
    let ticked = |l: &str| -> Vec<String> { l.split('`').skip(1).step_by(2).map(String::from).collect() };
    page.split("\n## ")
        .skip(1)
        .map(|section| {
            let lines: Vec<&str> = section.lines().filter(|l| !l.is_empty()).collect();
            let key = lines.iter().find_map(|l| l.strip_prefix("| `")).unwrap();
            let key = key.split('`').next().unwrap().to_string();
            let commands = ticked(lines[1]).into_iter().filter(|c| !c.starts_with("--")).collect();
            (key, commands)
        })
        .collect()
}

#[test]
fn set_takes_the_keys_the_parameters_reference_says_and_refuses_the_rest() {
    let groups = set_commands_by_group();
    assert_eq!(groups.len(), 5, "{groups:?}");
    let commands: [(&str, &[&str]); 7] = [
        ("sim", &[]),
        ("threshold", &["--range", "40", "200"]),
        (
            "calibrate",
            &[
                "--parameter",
                "amplitude_deg",
                "--metric",
                "peak_roll_deg",
                "--target",
                "3",
                "--range",
                "1",
                "10",
            ],
        ),
        ("delta03g", &[]),
        ("handling", &[]),
        ("rollover-test", &[]),
        ("lane-change", &["--standard", "iso3888-1"]),
    ];
    for (key, said) in &groups {
        for (command, required) in commands {
            let mut args = vec![command.to_string()];
            args.extend(required.iter().map(|a| a.to_string()));
            // The driver's keys apply to the closed-loop kinds only.
            if key == "preview_time_s" && ["sim", "threshold", "calibrate"].contains(&command) {
                args.extend(["--manoeuvre".to_string(), "iso3888-1".to_string()]);
            }
            args.extend(["--set".to_string(), format!("{key}=NaN")]);
            let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(&args).output().unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            // A key `--set` takes has its value checked; NaN is out of every range.
            let taken = err.contains("NaN is out of range");
            assert_eq!(taken, said.iter().any(|c| c == command), "{args:?}: {err}");
        }
    }
}
