//! Guards numbers as a person reads them on the terminal: a threshold with the digits
//! its bracket supports (while `--json` keeps every bit), a pass never shown as the limit,
//! plurals by count, and a negative distance outside a circle said as "inside".

use std::process::Command;

fn stdout(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().expect("binary runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8")
}

const BRAKING_THRESHOLD: [&str; 13] = [
    "threshold",
    "--manoeuvre",
    "braking_in_turn",
    "--speed-kmh",
    "80",
    "--height-m",
    "1.0",
    "--axis",
    "manoeuvre.brake_decel_g",
    "--range",
    "0",
    "1.5",
    "--tolerance",
];

#[test]
fn a_threshold_shows_the_digits_its_bracket_supports_and_json_keeps_every_bit() {
    let text = stdout(&[&BRAKING_THRESHOLD[..], &["0.01"]].concat());
    assert!(
        text.contains("manoeuvre.brake_decel_g: 0.902 g (bracket [0.896, 0.902], 15 simulations)"),
        "{text}"
    );
    let json = stdout(&[&BRAKING_THRESHOLD[..], &["0.01", "--json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    assert_eq!(v["value"], 0.90234375, "{json}");
    assert_eq!(v["bracket"][0], 0.896484375, "{json}");
}

#[test]
fn a_passing_lane_change_never_reads_as_the_rollover_limit() {
    let text = stdout(&["lane-change", "--standard", "iso3888_2", "--vehicle", "vw_vanagon"]);
    let passing = text.lines().find(|l| l.trim_start().starts_with("passing")).expect("a passing line");
    let ri = passing.rsplit("|RI| ").next().expect("|RI|");
    assert_ne!(ri.trim(), "1.000", "{text}");
    assert!(ri.starts_with("0.99"), "{text}");
}

#[test]
fn counts_take_the_plural_by_number() {
    let text = stdout(&["lane-change", "--standard", "iso3888_2"]);
    assert!(text.contains(": 0 cone strikes;"), "{text}");
    assert!(text.contains(": 1 cone strike,"), "{text}");
    assert!(!text.contains("strike(s)"), "{text}");
    let text = stdout(&[
        "threshold",
        "--case",
        "2",
        "--amplitude-deg",
        "8",
        "--height-m",
        "1.2",
        "--axis",
        "speed_kmh",
        "--range",
        "40",
        "200",
    ]);
    assert!(text.contains("1 simulation)"), "{text}");
    assert!(!text.contains("1 simulations"), "{text}");
}

#[test]
fn a_negative_distance_outside_the_circle_is_said_inside() {
    let text =
        stdout(&["sim", "--manoeuvre", "braking_in_turn", "--speed-kmh", "80", "--brake-decel-g", "0.5"]);
    assert!(text.contains("0.034 m inside the circle"), "{text}");
    assert!(!text.contains("-0.0"), "{text}");
}

#[test]
fn a_derived_end_time_and_a_calibration_are_rounded() {
    let text = stdout(&["sim", "--manoeuvre", "iso3888-2", "--speed-kmh", "55", "--direction", "right"]);
    assert!(text.lines().next().is_some_and(|l| l.ends_with("rtol = 1e-6, 5.129 s")), "{text}");
    let text = stdout(&[
        "calibrate",
        "--case",
        "1",
        "--parameter",
        "amplitude_deg",
        "--metric",
        "peak_roll_deg",
        "--target",
        "4.84",
        "--range",
        "1",
        "15",
    ]);
    assert!(
        text.starts_with("amplitude_deg = 5.04984 deg gives peak_roll_deg = 4.840 (target 4.84;"),
        "{text}"
    );
}
