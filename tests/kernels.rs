//! Guards the vectorised right-hand side against the scalar reference: the two kernels
//! give the same peaks to 1e-9 relative on the paper's three cases and on every library
//! vehicle, and a sweep's rows with the vector kernel are the same at any thread count
//! (tests/sweep.rs, tests/shards.rs run it, the default).

use rollsweep::model::library;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::scenario::{CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG};
use rollsweep::sim::{simulate, Kernel, RunInput, SimConfig};

fn peaks(input: &RunInput, kernel: Kernel) -> (f64, f64, Option<f64>) {
    let config = SimConfig { kernel, ..input.config };
    let s = simulate(&RunInput { config, ..input.clone() }).unwrap().summary;
    (s.peak_roll_deg, s.peak_ri, s.rollover_time_s)
}

fn assert_kernels_agree(label: &str, input: &RunInput) {
    let (roll_s, ri_s, tip_s) = peaks(input, Kernel::Scalar);
    let (roll_v, ri_v, tip_v) = peaks(input, Kernel::Simd);
    let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(1e-12);
    assert!(rel(roll_s, roll_v) < 1e-9, "{label}: peak roll {roll_s} vs {roll_v}");
    assert!(rel(ri_s, ri_v) < 1e-9, "{label}: peak RI {ri_s} vs {ri_v}");
    match (tip_s, tip_v) {
        (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "{label}: rollover at {a} vs {b}"),
        (None, None) => {}
        other => panic!("{label}: rollover {other:?}"),
    }
}

#[test]
fn the_vector_kernel_gives_the_scalar_peaks_on_the_paper_cases() {
    let cases = [
        Manoeuvre::Case1 { amplitude_rad: CASE1_AMPLITUDE_DEG.to_radians() },
        Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() },
        Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() },
    ];
    for (i, manoeuvre) in cases.iter().enumerate() {
        for speed_kmh in [60.0, 85.0] {
            for height_m in [0.55, 0.9] {
                let vehicle = rollsweep::model::params::VehicleParams { height_m, ..Default::default() };
                let input = RunInput {
                    vehicle,
                    manoeuvre: manoeuvre.clone(),
                    speed_kmh,
                    config: SimConfig::default(),
                };
                assert_kernels_agree(&format!("case {} at {speed_kmh} km/h, h = {height_m}", i + 1), &input);
            }
        }
    }
}

#[test]
fn the_vector_kernel_gives_the_scalar_peaks_for_every_library_vehicle() {
    for name in library::NAMES {
        for amplitude_deg in [3.0, 6.0] {
            let input = RunInput {
                vehicle: library::named(name).unwrap(),
                manoeuvre: Manoeuvre::Case3 { amplitude_rad: f64::to_radians(amplitude_deg) },
                speed_kmh: 80.0,
                config: SimConfig::default(),
            };
            assert_kernels_agree(&format!("{name} at {amplitude_deg} deg"), &input);
        }
    }
}

/// Every output of a run, as bits: every number of the summary (peaks, their times, the
/// lift, rollover and reversal times, the counters, the lane change's results), the final
/// state and the trace. An absent time is `u64::MAX`, no float's bits.
fn bits(out: &rollsweep::RunOutput) -> Vec<u64> {
    let s = &out.summary;
    let time = |t: Option<f64>| t.map_or(u64::MAX, f64::to_bits);
    let mut v: Vec<u64> = [
        s.peak_roll_deg,
        s.peak_roll_time_s,
        s.peak_ri,
        s.peak_ri_time_s,
        s.peak_ltr_front,
        s.peak_ltr_rear,
        s.peak_ay_g,
        s.peak_yaw_rate_deg_s,
        s.peak_sideslip_deg,
        s.t_final_s,
    ]
    .iter()
    .chain(&s.min_fz_n)
    .map(|x| x.to_bits())
    .collect();
    v.extend([time(s.wheel_lift_time_s), time(s.rollover_time_s), time(s.reversal_time_s)]);
    v.extend([u64::from(s.rollover), s.rhs_evals, s.steps]);
    if let Some(l) = &s.lane {
        v.extend([u64::from(l.cone_strikes), l.first_strike_gate.map_or(u64::MAX, u64::from)]);
        v.extend([time(l.first_strike_time_s), u64::from(l.passed)]);
        v.extend([l.max_path_error_m, l.peak_handwheel_deg, l.peak_handwheel_rate_deg_s].map(f64::to_bits));
    }
    if let Some(sp) = &s.speed {
        v.extend([sp.final_kmh, sp.min_kmh, sp.at_peak_roll_kmh].map(f64::to_bits));
        v.push(time(sp.stopped_time_s));
    }
    v.extend(out.final_state.iter().map(|x| x.to_bits()));
    if let Some(t) = &out.trace {
        v.extend(t.columns.iter().flatten().map(|x| x.to_bits()));
    }
    v
}

/// The runs the SIMD paths are compared on: the paper's three cases on every library
/// vehicle at its own and at a tall height (open loop), and both ISO 3888 lane changes on
/// every library vehicle (closed loop, the driver's steer computed from the state), all
/// with 100 Hz traces.
fn compared_runs() -> Vec<RunInput> {
    use rollsweep::model::course::{Standard, Target};
    use rollsweep::model::driver::DriverParams;
    let config = SimConfig { trace_rate_hz: Some(100.0), ..SimConfig::default() };
    let mut inputs = Vec::new();
    for (i, amplitude_deg) in
        [CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG].into_iter().enumerate()
    {
        let a = amplitude_deg.to_radians();
        let manoeuvre = [
            Manoeuvre::Case1 { amplitude_rad: a },
            Manoeuvre::Case2 { amplitude_rad: a },
            Manoeuvre::Case3 { amplitude_rad: a },
        ][i]
            .clone();
        for name in library::NAMES {
            for height_m in [None, Some(0.95)] {
                let mut vehicle = library::named(name).unwrap();
                if let Some(h) = height_m {
                    vehicle.height_m = h;
                }
                inputs.push(RunInput { vehicle, manoeuvre: manoeuvre.clone(), speed_kmh: 80.0, config });
            }
        }
    }
    for standard in [Standard::Iso3888_1, Standard::Iso3888_2] {
        for name in library::NAMES {
            let target = Target::Track { standard, left_first: true };
            let manoeuvre = Manoeuvre::ClosedLoop { target, driver: DriverParams::default() };
            let vehicle = library::named(name).unwrap();
            inputs.push(RunInput { vehicle, manoeuvre, speed_kmh: 62.0, config });
        }
    }
    inputs
}

#[test]
fn the_comparison_covers_open_and_closed_loop_runs_with_every_event() {
    let outs: Vec<_> = compared_runs().iter().map(|i| simulate(i).unwrap()).collect();
    assert_eq!(outs.len(), 8 * library::NAMES.len());
    let s = |f: fn(&rollsweep::sim::RunSummary) -> bool| outs.iter().filter(|o| f(&o.summary)).count();
    assert!(s(|s| s.rollover) > 0 && s(|s| !s.rollover) > 0, "rollovers and runs that stay up");
    assert!(s(|s| s.wheel_lift_time_s.is_some()) > 0);
    assert!(s(|s| s.lane.is_some_and(|l| l.cone_strikes > 0)) > 0, "a lane change that strikes a cone");
    assert!(s(|s| s.lane.is_some_and(|l| l.passed)) > 0, "a lane change that passes");
}

#[test]
#[cfg_attr(not(cpu_avx2), ignore = "SKIPPED: this CPU has no AVX2 path to compare with SSE2")]
fn the_avx2_path_gives_the_sse2_bits_on_every_output() {
    use rollsweep::sim::{simulate_on, Path};
    assert!(Path::Avx2.supported(), "built for a CPU with AVX2, run on one without");
    for input in &compared_runs() {
        let reference = bits(&simulate_on(input, Path::Sse2).unwrap());
        assert_eq!(
            bits(&simulate_on(input, Path::Avx2).unwrap()),
            reference,
            "avx2 differs from sse2 on {input:?}"
        );
    }
}

/// Runs whose forward speed is a state: a coast, a brake and a hold through case 3 on
/// every library vehicle (those on property files in their combined slip), and a coast
/// through ISO 3888-2.
fn speed_runs() -> Vec<RunInput> {
    use rollsweep::model::course::{Standard, Target};
    use rollsweep::model::driver::DriverParams;
    use rollsweep::model::speed::{SpeedMode, SpeedProgram};
    let mut inputs = Vec::new();
    for mode in [SpeedMode::Coast, SpeedMode::Brake, SpeedMode::Hold] {
        let speed = SpeedProgram { mode, brake_decel_g: 0.3, ..SpeedProgram::CONSTANT };
        let config = SimConfig { trace_rate_hz: Some(100.0), speed, ..SimConfig::default() };
        for name in library::NAMES {
            let vehicle = library::named(name).unwrap();
            let manoeuvre = Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() };
            inputs.push(RunInput { vehicle, manoeuvre, speed_kmh: 80.0, config });
        }
        let target = Target::Track { standard: Standard::Iso3888_2, left_first: true };
        let manoeuvre = Manoeuvre::ClosedLoop { target, driver: DriverParams::default() };
        inputs.push(RunInput {
            vehicle: library::named("paper_sedan").unwrap(),
            manoeuvre,
            speed_kmh: 62.0,
            config,
        });
    }
    inputs
}

#[test]
#[cfg_attr(not(cpu_avx2), ignore = "SKIPPED: this CPU has no AVX2 path to compare with SSE2")]
fn the_avx2_path_gives_the_sse2_bits_with_speed_as_a_state() {
    use rollsweep::sim::{simulate_on, Path};
    for input in &speed_runs() {
        let reference = simulate_on(input, Path::Sse2).unwrap();
        assert!(reference.summary.speed.is_some());
        assert_eq!(bits(&simulate_on(input, Path::Avx2).unwrap()), bits(&reference), "{input:?}");
    }
}

/// A sweep with traces, open- and closed-loop manoeuvres, on the paper's tyre and on a
/// property file with camber.
fn simd_spec() -> String {
    let tir = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/tyres/MagicFormula61_Parameters.tir");
    format!(
        r#"
name = "simd"
[vehicle]
camber_gain_front_deg_per_deg = 0.5
static_camber_rear_deg = -1
[manoeuvre]
kind = "case3"
[trace]
enabled = true
rate_hz = 50
[[axis]]
param = "manoeuvre"
values = ["case3", "fishhook", "sine_with_dwell", "iso3888_2"]
[[axis]]
param = "speed_kmh"
values = [60, 95]
[[axis]]
param = "tyre_front"
values = ["paper", "{tir}"]
"#
    )
}

/// The files of a sweep of [`simd_spec`] run with `env`, by name.
fn sweep_files(env: &[(&str, &str)]) -> std::collections::BTreeMap<String, Vec<u8>> {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(&spec, simd_spec()).unwrap();
    let out = dir.path().join("out");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"])
        .envs(env.iter().copied())
        .output()
        .unwrap();
    assert!(status.status.success(), "{env:?}: {}", String::from_utf8_lossy(&status.stderr));
    let mut files = std::collections::BTreeMap::new();
    for sub in ["", "traces"] {
        for e in std::fs::read_dir(out.join(sub)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "parquet") {
                files.insert(p.strip_prefix(&out).unwrap().display().to_string(), std::fs::read(&p).unwrap());
            }
        }
    }
    files
}

#[test]
#[cfg_attr(not(cpu_avx2), ignore = "SKIPPED: this CPU has no AVX2 path to compare with SSE2")]
fn a_sweeps_parquet_is_the_same_bytes_on_either_forced_simd_path() {
    let sse2 = sweep_files(&[("ROLLSWEEP_SIMD", "sse2")]);
    assert!(sse2.contains_key("runs.parquet") && sse2.len() > 1, "{:?}", sse2.keys());
    assert!(sweep_files(&[("ROLLSWEEP_SIMD", "avx2")]) == sse2, "ROLLSWEEP_SIMD=avx2 gives other bytes");
    assert!(sweep_files(&[]) == sse2, "the default path gives other bytes");
}

/// glibc picks its `sin`, `cos`, `pow`, `atan` for the CPU: an FMA variant where the CPU
/// has FMA, another where it has not, and their last bits differ. A sweep merged from
/// nodes of both kinds must still be one dataset, so nothing on the default kernel's path
/// may call them. `GLIBC_TUNABLES` makes glibc choose as on a CPU without FMA; the
/// scalar kernel (the libm reference) changes under it, which shows the switch worked,
/// and the default kernel's Parquet must not.
#[test]
#[cfg_attr(
    not(cpu_fma),
    ignore = "SKIPPED: this CPU has no FMA, so glibc has one variant here and nothing to compare"
)]
fn the_default_kernel_gives_the_same_bytes_whichever_libm_glibc_picks() {
    const NO_FMA: &str = "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX2_Usable,-FMA_Usable";
    let bin = env!("CARGO_BIN_EXE_rollsweep");
    let run = |args: &[&str], no_fma: bool| {
        let mut c = std::process::Command::new(bin);
        c.args(args);
        if no_fma {
            c.env("GLIBC_TUNABLES", NO_FMA);
        }
        let out = c.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        out.stdout
    };
    let scalar = ["sim", "--case", "3", "--speed-kmh", "90", "--kernel", "scalar", "--json"];
    assert_ne!(run(&scalar, false), run(&scalar, true), "the tunable did not change glibc's choice");

    let with_fma = sweep_files(&[]);
    assert!(
        sweep_files(&[("GLIBC_TUNABLES", NO_FMA)]) == with_fma,
        "the sweep's Parquet differs with glibc's other libm"
    );
    let json = ["lane-change", "--standard", "iso3888-1", "--vehicle", "vw_vanagon", "--json"];
    assert_eq!(run(&json, false), run(&json, true));
}
