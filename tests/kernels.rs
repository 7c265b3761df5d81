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

/// Every input of a run's output, as bits: the summary's numbers, the final state and
/// the trace.
fn bits(out: &rollsweep::RunOutput) -> Vec<u64> {
    let s = &out.summary;
    let mut v: Vec<u64> = [s.peak_roll_deg, s.peak_ri, s.peak_ay_g, s.peak_roll_time_s, s.t_final_s]
        .iter()
        .chain(&s.min_fz_n)
        .map(|x| x.to_bits())
        .collect();
    v.push(s.rhs_evals);
    v.extend(out.final_state.iter().map(|x| x.to_bits()));
    if let Some(t) = &out.trace {
        v.extend(t.columns.iter().flatten().map(|x| x.to_bits()));
    }
    v
}

#[test]
fn every_simd_path_this_cpu_has_gives_the_same_bits() {
    use rollsweep::sim::{simulate_on, Path};
    let paths = Path::all_supported();
    eprintln!("SIMD paths on this CPU: {paths:?}");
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
                let config = SimConfig { trace_rate_hz: Some(100.0), ..SimConfig::default() };
                inputs.push(RunInput { vehicle, manoeuvre: manoeuvre.clone(), speed_kmh: 80.0, config });
            }
        }
    }
    for input in &inputs {
        let reference = bits(&simulate_on(input, Path::Sse2).unwrap());
        for &path in &paths[1..] {
            assert_eq!(
                bits(&simulate_on(input, path).unwrap()),
                reference,
                "{path:?} differs from sse2 on {input:?}"
            );
        }
    }
}

/// glibc picks its `sin`, `cos`, `pow`, `atan` for the CPU: an FMA variant where the CPU
/// has FMA, another where it has not, and their last bits differ. A sweep merged from
/// nodes of both kinds must still be one dataset, so nothing on the default kernel's path
/// may call them. `GLIBC_TUNABLES` makes glibc choose as on a CPU without FMA; the
/// scalar kernel (the libm reference) changes under it, which shows the switch worked,
/// and the default kernel's Parquet must not.
#[test]
fn the_default_kernel_gives_the_same_bytes_whichever_libm_glibc_picks() {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    if !cpuinfo.split_whitespace().any(|w| w == "fma") {
        eprintln!("this CPU has no FMA: glibc has only one variant here, nothing to compare");
        return;
    }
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

    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("spec.toml");
    std::fs::write(
        &spec,
        r#"
name = "libm"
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
"#,
    )
    .unwrap();
    let mut files = Vec::new();
    for (tag, no_fma) in [("fma", false), ("no_fma", true)] {
        let out = dir.path().join(tag);
        run(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"], no_fma);
        let mut traces: Vec<_> =
            std::fs::read_dir(out.join("traces")).unwrap().map(|e| e.unwrap().path()).collect();
        traces.sort();
        let traces: Vec<_> = traces.into_iter().map(|p| std::fs::read(p).unwrap()).collect();
        files.push((std::fs::read(out.join("runs.parquet")).unwrap(), traces));
    }
    assert!(files[0].0 == files[1].0, "runs.parquet differs with glibc's other libm");
    assert!(files[0].1 == files[1].1, "the traces differ with glibc's other libm");
    let json = ["lane-change", "--standard", "iso3888-1", "--vehicle", "vw_vanagon", "--json"];
    assert_eq!(run(&json, false), run(&json, true));
}
