//! Guards rollover thresholds and calibration on the real model: bisection agrees with a
//! brute-force grid, a non-monotone response yields its first crossing, "not reached" is
//! a result, calibration hits its target, thresholds are identical at 1 and 2 threads,
//! and the static measures reach the SSF in the rigid limit.

use arrow_array::{Array, Float64Array, StringArray, UInt64Array};
use rollsweep::analysis::threshold::{search, Criterion, Search, Status};
use rollsweep::engine::{Options, Quiet};
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::scenario::CASE3_AMPLITUDE_DEG;
use rollsweep::sim::{simulate, RunInput, RunSummary, SimConfig};
use rollsweep::sweep::plan::DEFAULT_MAX_RUNS;
use std::path::Path;
use std::process::Command;

fn run(manoeuvre: &Manoeuvre, speed_kmh: f64, h: f64) -> RunSummary {
    let vehicle = VehicleParams { height_m: h, ..Default::default() };
    simulate(&RunInput { vehicle, manoeuvre: manoeuvre.clone(), speed_kmh, config: SimConfig::default() })
        .unwrap()
        .summary
}

/// The first value of a grid of step `step` over [lo, hi] that meets `c`.
fn brute_force(m: &Manoeuvre, h: f64, c: Criterion, lo: f64, hi: f64, step: f64) -> Option<f64> {
    let n = ((hi - lo) / step).round() as usize;
    (0..=n).map(|i| lo + i as f64 * step).find(|&v| c.met(&run(m, v, h)))
}

#[test]
fn bisection_agrees_with_a_fine_brute_force_grid() {
    let m = Manoeuvre::Case2 { amplitude_rad: 8f64.to_radians() };
    let s = Search { lo: 50.0, hi: 70.0, tolerance: 0.05, scan_points: 9, criterion: Criterion::Rollover };
    let o = search(&s, |v| Ok::<_, std::convert::Infallible>(run(&m, v, 0.9)));
    assert_eq!(o.status, Status::Found);
    let v = o.value.unwrap();
    let brute = brute_force(&m, 0.9, Criterion::Rollover, 50.0, 70.0, 0.05).unwrap();
    assert!((v - brute).abs() <= 0.05 + 1e-9, "bisected {v}, brute force {brute}");
    assert!(o.at_threshold.unwrap().rollover);
    assert!(o.simulations < 20, "{}", o.simulations);
}

#[test]
fn a_non_monotone_response_returns_its_first_crossing() {
    // Case 3's peak |RI| rises with speed to about 0.81 near 75 km/h and falls again
    // (0.71 at 85 km/h), so |RI| ≥ 0.79 holds on an interval in the middle of the range.
    let m = Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() };
    let c = Criterion::RiAtLeast(0.79);
    assert!(!c.met(&run(&m, 85.0, 0.55)), "the response falls again past the peak");
    let s = Search { lo: 60.0, hi: 100.0, tolerance: 0.01, scan_points: 17, criterion: c };
    let o = search(&s, |v| Ok::<_, std::convert::Infallible>(run(&m, v, 0.55)));
    let v = o.value.unwrap();
    let brute = brute_force(&m, 0.55, c, 60.0, 100.0, 0.01).unwrap();
    assert!((v - brute).abs() <= 0.01 + 1e-9, "bisected {v}, brute force {brute}");
    assert!((70.0..76.0).contains(&v), "{v}");
}

#[test]
fn the_paper_car_at_its_own_height_does_not_roll_over() {
    let m = Manoeuvre::Case1 { amplitude_rad: 5.05f64.to_radians() };
    let s = Search { lo: 40.0, hi: 200.0, tolerance: 0.1, scan_points: 17, criterion: Criterion::Rollover };
    let o = search(&s, |v| Ok::<_, std::convert::Infallible>(run(&m, v, 0.55)));
    assert_eq!(o.status, Status::NotReached);
    assert_eq!((o.value, o.simulations), (None, 17));
}

fn rollsweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap()
}

#[test]
fn threshold_command_prints_the_documented_json() {
    let out = rollsweep(&[
        "threshold",
        "--case",
        "2",
        "--amplitude-deg",
        "8",
        "--height-m",
        "0.9",
        "--kinematics",
        "paper",
        "--axis",
        "speed_kmh",
        "--range",
        "40",
        "200",
        "--tolerance",
        "0.05",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "found");
    let value = v["value"].as_f64().unwrap();
    let [lo, hi] = [v["bracket"][0].as_f64().unwrap(), v["bracket"][1].as_f64().unwrap()];
    assert!(hi - lo <= 0.05 && hi == value, "{v}");
    assert!(v["simulations"].as_u64().unwrap() > 5);
    assert_eq!(v["peak_ri"], 1.0);
    assert!((70.0..100.0).contains(&value), "{value}");
    assert_eq!(v["static"]["steady_state_limit"], "slides");

    let none = rollsweep(&["threshold", "--case", "1", "--range", "40", "200", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&none.stdout).unwrap();
    assert_eq!((v["status"].as_str(), v["value"].is_null()), (Some("not_reached"), true));
    assert_eq!(none.status.code(), Some(0), "not reached is an answer");
    // A search whose run fails (past rollover the body rolls over 90°) is exit 3.
    let failed = rollsweep(&[
        "threshold",
        "--case",
        "2",
        "--amplitude-deg",
        "8",
        "--height-m",
        "0.9",
        "--continue-after-rollover",
        "--range",
        "84",
        "86",
    ]);
    assert_eq!(failed.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&failed.stdout).contains("search failed: at 84"));

    let bad = rollsweep(&["threshold", "--case", "1", "--axis", "colour", "--range", "200", "40"]);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8(bad.stderr).unwrap();
    assert!(err.contains("`--axis`: `colour` is not a parameter"), "{err}");
    assert!(err.contains("`--range`: [200, 40] must have lo < hi"), "{err}");
}

#[test]
fn calibration_hits_its_target() {
    let out = rollsweep(&[
        "calibrate",
        "--case",
        "3",
        "--speed-kmh",
        "60",
        "--parameter",
        "amplitude_deg",
        "--metric",
        "peak_roll_deg",
        "--target",
        "5.84",
        "--range",
        "1",
        "15",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!((v["metric_value"].as_f64().unwrap() - 5.84).abs() < 1e-6, "{v}");
    assert!((v["value"].as_f64().unwrap() - CASE3_AMPLITUDE_DEG).abs() < 1e-5, "the shipped preset: {v}");
    let unreachable = rollsweep(&[
        "calibrate",
        "--case",
        "1",
        "--parameter",
        "amplitude_deg",
        "--metric",
        "peak_roll_deg",
        "--target",
        "30",
        "--range",
        "1",
        "15",
    ]);
    assert_eq!(unreachable.status.code(), Some(3), "finished, with no value");
    assert!(String::from_utf8_lossy(&unreachable.stderr).contains("target 30 is not reached in [1, 15]"));
    // A failed run is exit 3 too; with --json the status and reason are on stdout.
    let failed = rollsweep(&[
        "calibrate",
        "--case",
        "2",
        "--amplitude-deg",
        "8",
        "--speed-kmh",
        "85",
        "--continue-after-rollover",
        "--parameter",
        "height_m",
        "--metric",
        "peak_roll_deg",
        "--target",
        "20",
        "--range",
        "0.85",
        "0.95",
        "--json",
    ]);
    assert_eq!(failed.status.code(), Some(3));
    let v: serde_json::Value = serde_json::from_slice(&failed.stdout).unwrap();
    assert_eq!(v["status"], "failed");
    assert!(v["message"].as_str().unwrap().contains("rolled past 90 deg"), "{v}");
}

const ENVELOPE: &str = r#"
name = "env"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[threshold]
axis = "speed_kmh"
range = [40, 160]
tolerance = 0.2
criterion = "rollover"
[[axis]]
param = "height_m"
values = [0.7, 0.85, 0.9, 1.0]
[[axis]]
param = "kinematics"
values = ["body", "paper"]
"#;

fn sweep(spec: &Path, out: &Path, threads: usize) {
    let plan = rollsweep::sweep::load(spec, DEFAULT_MAX_RUNS).unwrap();
    let opts = Options { chunk_size: Some(1), ..Options::new(out, threads) };
    rollsweep::jobs::run_plan(&plan, "env.toml", "", &opts, &Quiet).unwrap();
}

#[test]
fn threshold_sweeps_are_identical_at_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("env.toml");
    std::fs::write(&spec, ENVELOPE).unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    sweep(&spec, &a, 1);
    sweep(&spec, &b, 2);
    let bytes = |d: &Path| std::fs::read(d.join("thresholds.parquet")).unwrap();
    assert_eq!(bytes(&a), bytes(&b));

    let (_, batches, meta) = rollsweep::output::parquet::read_file(&a.join("thresholds.parquet")).unwrap();
    let t = &batches[0];
    assert_eq!(t.num_rows(), 8);
    assert!(
        t.column_by_name("speed_kmh").is_none(),
        "the searched axis is the result, not a fixed parameter"
    );
    let get = |n: &str| t.column_by_name(n).unwrap_or_else(|| panic!("no {n}"));
    let status = get("status").as_any().downcast_ref::<StringArray>().unwrap();
    let value = get("threshold_speed_kmh").as_any().downcast_ref::<Float64Array>().unwrap();
    let lo = get("bracket_lo_speed_kmh").as_any().downcast_ref::<Float64Array>().unwrap();
    let sims = get("simulations").as_any().downcast_ref::<UInt64Array>().unwrap();
    // h = 0.7 m never rolls over; the taller car does, and lower with body kinematics.
    assert_eq!((status.value(0), value.is_null(0)), ("not_reached", true));
    for i in 2..8 {
        assert_eq!(status.value(i), "found", "row {i}");
        assert!(value.value(i) - lo.value(i) <= 0.2 + 1e-9);
        assert!(sims.value(i) > 0);
    }
    assert!(value.value(6) < value.value(7), "body {} vs paper {}", value.value(6), value.value(7));
    assert_eq!(get("threshold_axis").as_any().downcast_ref::<StringArray>().unwrap().value(0), "speed_kmh");
    assert_eq!(get("criterion").as_any().downcast_ref::<StringArray>().unwrap().value(0), "rollover");
    let ssf = get("ssf").as_any().downcast_ref::<Float64Array>().unwrap();
    assert!((ssf.value(0) - 0.81 / (1740.0 * 0.7 / 1904.0)).abs() < 1e-9, "SSF of the h = 0.7 m car");
    assert_eq!(meta["rollsweep.table"], "thresholds");
    let manifest = std::fs::read_to_string(a.join("manifest.json")).unwrap();
    assert!(manifest.contains("\"table\": \"thresholds\""));
}

#[test]
fn calibration_sweeps_write_one_row_per_combination() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("cal.toml");
    std::fs::write(
        &spec,
        "name = \"cal\"\n[manoeuvre]\nkind = \"case1\"\n[calibrate]\nparameter = \"amplitude_deg\"\nmetric = \"peak_roll_deg\"\n\
         target = 4.84\nrange = [1, 15]\ntolerance = 1e-6\n[[axis]]\nparam = \"height_m\"\nvalues = [0.55, 0.65]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let plan = rollsweep::sweep::load(&spec, DEFAULT_MAX_RUNS).unwrap();
    let opts = Options::new(out.clone(), 2);
    let report = rollsweep::jobs::run_plan(&plan, "cal.toml", "", &opts, &Quiet).unwrap();
    assert_eq!(report.found, 2);
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("calibrations.parquet")).unwrap();
    let b = &batches[0];
    let cal = b
        .column_by_name("calibrated_amplitude_deg")
        .unwrap()
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap();
    let metric = b.column_by_name("metric_value").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    assert!((cal.value(0) - rollsweep::scenario::CASE1_AMPLITUDE_DEG).abs() < 1e-5);
    assert!(cal.value(1) < cal.value(0), "a taller car needs less steer for the same roll");
    assert!((metric.value(1) - 4.84).abs() < 1e-6);
}

#[test]
fn threshold_specs_are_checked() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("bad.toml");
    std::fs::write(
        &spec,
        "name = \"b\"\n[manoeuvre]\nkind = \"case1\"\n[trace]\nenabled = true\n[threshold]\naxis = \"speed_kmh\"\nrange = [40, 900]\n\
         tolerance = 0\ncriterion = \"tipping\"\n[[axis]]\nparam = \"speed_kmh\"\nvalues = [1]\n",
    )
    .unwrap();
    let e = rollsweep::sweep::load(&spec, DEFAULT_MAX_RUNS).unwrap_err().to_string();
    for needle in [
        "`threshold.axis`: `speed_kmh` is also an axis; the search varies it itself",
        "`threshold.range`: [40, 900] is out of range for `speed_kmh`: allowed is a number in (0, 500]",
        "`threshold.criterion`: `tipping` is not a criterion",
        "`threshold.tolerance`: 0 is out of range",
        "`trace.enabled`: traces are for runs; a search keeps none",
    ] {
        assert!(e.contains(needle), "missing {needle:?} in\n{e}");
    }
}

#[test]
fn runs_carry_the_static_measures_of_their_vehicle() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("s.toml");
    std::fs::write(
        &spec,
        "name = \"s\"\n[manoeuvre]\nkind = \"case1\"\n[[axis]]\nparam = \"height_m\"\nvalues = [0.55, 1.1]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let plan = rollsweep::sweep::load(&spec, DEFAULT_MAX_RUNS).unwrap();
    let opts = Options::new(out.clone(), 1);
    rollsweep::jobs::run_plan(&plan, "s.toml", "", &opts, &Quiet).unwrap();
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    let b = &batches[0];
    let f = |n: &str| b.column_by_name(n).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().clone();
    assert!((f("h_cg_m").value(0) - 0.5026).abs() < 1e-4);
    assert!((f("ssf").value(0) - 1.612).abs() < 1e-3);
    assert!((f("static_rollover_threshold_g").value(0) - 1.46).abs() < 0.01);
    assert!((f("friction_limit_g").value(0) - 0.86).abs() < 0.01);
    let limit =
        b.column_by_name("steady_state_limit").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    assert_eq!((limit.value(0), limit.value(1)), ("slides", "tips"));
}

/// The README's "The paper's cases": each calibration command re-derives the shipped
/// amplitude to its six decimals; the value it found, simulated again, gives the peak it
/// reported bit for bit; and the shipped amplitude gives the target peak to 1e-6°.
#[test]
fn the_shipped_case_amplitudes_are_re_derived_and_re_simulated() {
    use rollsweep::scenario::{CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG};
    let json = |args: &[&str]| -> serde_json::Value {
        let out = rollsweep(args);
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let peak = |case: &str, amplitude: f64| -> f64 {
        let a = format!("{amplitude}");
        json(&["sim", "--case", case, "--amplitude-deg", &a, "--json"])["peak_roll_deg"].as_f64().unwrap()
    };
    for (case, target, shipped) in [
        ("1", "4.84", CASE1_AMPLITUDE_DEG),
        ("2", "5.47", CASE2_AMPLITUDE_DEG),
        ("3", "5.84", CASE3_AMPLITUDE_DEG),
    ] {
        let v = json(&[
            "calibrate",
            "--case",
            case,
            "--parameter",
            "amplitude_deg",
            "--metric",
            "peak_roll_deg",
            "--target",
            target,
            "--range",
            "1",
            "15",
            "--json",
        ]);
        let (value, metric) = (v["value"].as_f64().unwrap(), v["metric_value"].as_f64().unwrap());
        assert_eq!(format!("{value:.6}"), format!("{shipped:.6}"), "case {case}: {v}");
        assert_eq!(peak(case, value).to_bits(), metric.to_bits(), "case {case}: re-simulated");
        let target: f64 = target.parse().unwrap();
        let at_shipped = peak(case, shipped);
        assert!((at_shipped - target).abs() < 1e-6, "case {case}: {at_shipped} at {shipped}");
        assert!((metric - target).abs() < 1e-9, "case {case}: {metric}");
    }
}

/// A threshold sweep over height: at 0.9 m case 2 rolls over inside [40, 200] km/h, at
/// 1.2 m already at 40 km/h, the range's start.
const BELOW: &str = r#"
name = "below"
[manoeuvre]
kind = "case2"
amplitude_deg = 8
[threshold]
axis = "speed_kmh"
range = [40, 200]
tolerance = 0.5
criterion = "rollover"
[[axis]]
param = "height_m"
values = [0.9, 1.2]
"#;

#[test]
fn a_threshold_met_at_the_range_start_is_below_range_not_found() {
    let args =
        ["threshold", "--case", "2", "--amplitude-deg", "8", "--height-m", "1.2", "--axis", "speed_kmh"];
    let out = rollsweep(&[&args[..], &["--range", "40", "200", "--json"]].concat());
    assert_eq!(out.status.code(), Some(0), "a bound is an answer");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "below_range", "{v}");
    assert!(v["value"].is_null(), "no threshold: {v}");
    assert_eq!(v["bracket"], serde_json::json!([null, 40.0]), "the bound kept, no lower end");
    assert!(v["rollover_time_s"].is_number(), "the run at the bound: {v}");
    let text = rollsweep(&[&args[..], &["--range", "40", "200"]].concat());
    let text = String::from_utf8(text.stdout).unwrap();
    assert!(text.contains("below the range of speed_kmh") && text.contains("at or below 40 km/h"), "{text}");
    assert!(!text.contains("threshold of speed_kmh: 40"), "not stated as found: {text}");

    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("below.toml");
    std::fs::write(&spec, BELOW).unwrap();
    let dir = tmp.path().join("out");
    let o = rollsweep(&["sweep", spec.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    let summary = String::from_utf8(o.stdout).unwrap();
    assert!(summary.contains("1 found, 1 below the range, 0 failed"), "{summary}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!((m["found"].as_u64(), m["below_range"].as_u64()), (Some(1), Some(1)), "{m}");

    let (_, batches, _) = rollsweep::output::parquet::read_file(&dir.join("thresholds.parquet")).unwrap();
    let t = &batches[0];
    let get = |n: &str| t.column_by_name(n).unwrap_or_else(|| panic!("no {n}")).clone();
    let status = get("status");
    let status = status.as_any().downcast_ref::<StringArray>().unwrap();
    let f64s = |n: &str| get(n).as_any().downcast_ref::<Float64Array>().unwrap().clone();
    let (value, lo, hi) =
        (f64s("threshold_speed_kmh"), f64s("bracket_lo_speed_kmh"), f64s("bracket_hi_speed_kmh"));
    assert_eq!((status.value(0), value.is_null(0), lo.is_null(0)), ("found", false, false));
    assert_eq!((status.value(1), value.is_null(1), lo.is_null(1)), ("below_range", true, true));
    assert_eq!(hi.value(1), 40.0, "the bound the threshold is at or below");
    assert!(!f64s("rollover_time_s_at_threshold").is_null(1), "the run at the bound is kept");
}
