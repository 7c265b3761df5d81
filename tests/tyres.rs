//! `.tir` tyres: the reader on a real file, and the MF 6.1 force and moments against an
//! independent implementation (TyreDyn, the values in `tests/fixtures/mf61_tyredyn.csv`
//! with their provenance in its header).

use rollsweep::model::tir::{parse, Lateral, Version};

const MF61: &str = include_str!("../sweeps/tyres/MagicFormula61_Parameters.tir");

fn mf61() -> Lateral {
    Lateral::of(&parse(MF61).expect("MFeval's example file reads")).expect("it has every lateral coefficient")
}

#[test]
fn mfevals_example_file_reads_into_si() {
    let t = mf61();
    assert_eq!(t.version, Version::Mf61);
    assert_eq!((t.fnomin_n, t.nompres_pa, t.inflpres_pa), (6752.0, 260_000.0, 260_000.0));
    assert_eq!((t.limits.fz_n.min, t.limits.fz_n.max), (0.0, 18_000.0));
    assert_eq!((t.limits.alpha_rad.min, t.limits.gamma_rad.max), (-0.96, 0.105));
}

#[test]
fn force_and_moments_match_tyredyn_to_the_size_of_honest_disagreement() {
    let t = mf61();
    let text = include_str!("fixtures/mf61_tyredyn.csv");
    let close =
        |got: f64, expected: f64, floor: f64| (got - expected).abs() <= 1e-9 * expected.abs().max(floor);
    let mut n = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let [fz, alpha, gamma, p, fy, mx, mz] = v[..] else { panic!("seven columns: {line}") };
        let got = t.eval_with_moments(fz, alpha, gamma, p, 16.6);
        let at = format!("Fz {fz} N, alpha {alpha} rad, gamma {gamma} rad, p {p} Pa");
        assert!(close(got.lateral.fy_n, fy, 1e-3 * fz), "{at}: Fy {} N, TyreDyn {fy} N", got.lateral.fy_n);
        assert!(close(got.mx_nm, mx, 1e-3), "{at}: Mx {} N m, TyreDyn {mx} N m", got.mx_nm);
        assert!(close(got.mz_nm, mz, 1e-3), "{at}: Mz {} N m, TyreDyn {mz} N m", got.mz_nm);
        assert_eq!(got.lateral, t.eval(fz, alpha, gamma, p), "the force alone is the same force");
        assert!(!got.lateral.outside, "every reference point is inside the file's ranges");
        n += 1;
    }
    assert_eq!(n, 384);
}

#[test]
fn the_slope_at_zero_slip_is_the_cornering_stiffness_and_slip_saturates_beyond_its_range() {
    let t = mf61();
    // Cornering stiffness: the slope at the origin once the shifts are accounted for.
    let f = |a: f64| t.eval(6752.0, a, 0.0, 260_000.0);
    let h = 1e-7;
    let slope = (f(h).fy_n - f(-h).fy_n) / (2.0 * h);
    let k = f(0.0).kya_n_per_rad;
    assert!((slope - k).abs() < 0.02 * k.abs(), "dFy/dalpha {slope} against K_ya {k}");
    assert!(k < 0.0, "ISO-W: PKY1 < 0 gives a negative cornering stiffness");
    // Beyond ALPMAX the slip angle is saturated (MFeval's limit check) and counted.
    let at_limit = f(0.96);
    let beyond = f(1.2);
    assert_eq!(beyond.fy_n, at_limit.fy_n);
    assert!(beyond.outside && !at_limit.outside);
    assert!(t.eval(20_000.0, 0.1, 0.0, 260_000.0).outside, "a load above FZMAX");
}

#[test]
fn a_file_without_what_the_formula_needs_says_every_missing_key() {
    let text = MF61.replace("PKY4 ", "XKY4 ").replace("FNOMIN ", "XNOMIN ").replace("PDY3 ", "XDY3 ");
    let e = Lateral::of(&parse(&text).unwrap()).unwrap_err().to_string();
    assert!(e.starts_with("3 problems"), "{e}");
    for key in ["FNOMIN", "PDY3", "PKY4"] {
        assert!(e.contains(&format!("`{key}`: is missing")), "{e}");
    }
    let bad = MF61.replace("FITTYP                   =    61", "FITTYP                   =    7");
    let e = Lateral::of(&parse(&bad).unwrap()).unwrap_err().to_string();
    assert!(
        e.contains(
            "line 14: `FITTYP`: 7: this reader evaluates MF 5.2 (6, 21 or 52), MF 6.1 (61) and MF 6.2 (62)"
        ),
        "{e}"
    );
}

fn rollsweep(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().expect("binary runs")
}

const FILE: &str = "sweeps/tyres/MagicFormula61_Parameters.tir";

#[test]
fn the_tyre_command_prints_every_point_of_the_product_as_json() {
    let out = rollsweep(&["tyre", FILE, "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 31, "defaults: FNOMIN, -15..15 deg in steps of 1, 0 deg, NOMPRES");
    assert_eq!(points[0]["slip_deg"], -15.0);
    assert_eq!((points[0]["fz_n"].as_f64(), points[0]["pressure_kpa"].as_f64()), (Some(6752.0), Some(260.0)));
    let t = mf61();
    let at = t.eval_with_moments(6752.0, 0.0, 0.0, 260_000.0, 16.6);
    assert_eq!(points[15]["fy_n"].as_f64(), Some(at.lateral.fy_n), "the library's number, unrounded");
    assert_eq!(points[15]["mz_nm"].as_f64(), Some(at.mz_nm));

    let out = rollsweep(&[
        "tyre",
        FILE,
        "--json",
        "--fz-n",
        "3000,6000",
        "--slip-deg",
        "-2,2",
        "--camber-deg",
        "-1,0,1",
        "--pressure-kpa",
        "240",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), 12);
    assert_eq!(v["loads"].as_array().unwrap().len(), 2);
}

#[test]
fn the_tyre_command_shows_key_numbers_and_draws_its_curves() {
    let dir = tempfile::tempdir().unwrap();
    let chart = dir.path().join("tyre.svg");
    let out = rollsweep(&["tyre", FILE, "--fz-n", "2000,6752", "--chart", chart.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("MF 6.1, FNOMIN 6752 N, NOMPRES 260 kPa"), "{text}");
    assert!(text.contains("-2398.7"), "the cornering stiffness at FNOMIN: {text}");
    let svg = std::fs::read_to_string(&chart).unwrap();
    assert!(svg.contains("Fz = 2000 N") && svg.contains("Fz = 6752 N"), "one line per load");
}

#[test]
fn a_bad_tyre_file_or_bad_flags_are_refused_with_every_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.tir");
    std::fs::write(&bad, MF61.replace("PKY4 ", "XKY4 ").replace("1.0085 ", "x1.0085 ")).unwrap();
    let out = rollsweep(&["tyre", bad.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("2 problems"), "{err}");
    assert!(err.contains("`PDY1`: must be a number") && err.contains("`PKY4`: is missing"), "{err}");
    assert!(err.contains(":198:1: `PDY1`"), "the line of the bad value: {err}");
    let out = rollsweep(&["tyre", FILE, "--slip-deg", "95", "--pressure-kpa", "0"]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("--slip-deg 95") && err.contains("--pressure-kpa 0"), "{err}");
}

/// The shipped MF 5.2 file as a supplier's Latin-1 file: an `é` (byte 0xE9, not UTF-8)
/// in a `$` comment and on a `!` line.
fn latin1(text: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    for line in text.split_inclusive('\n') {
        bytes.extend_from_slice(line.as_bytes());
        if line.starts_with("FILE_VERSION") {
            bytes.extend_from_slice(b"! Pneu d'\xE9t\xE9\n");
        }
    }
    let at = text.find("$").expect("a `$` comment");
    bytes.splice(at + 1..at + 1, b" r\xE9f\xE9rence".iter().copied());
    bytes
}

#[test]
fn a_latin1_tyre_file_reads_as_its_utf8_original() {
    let dir = tempfile::tempdir().unwrap();
    let (utf8, cp1252) = (dir.path().join("utf8.tir"), dir.path().join("latin1.tir"));
    let bytes = latin1(CHRONO_MF52);
    assert!(std::str::from_utf8(&bytes).is_err(), "the test file is not UTF-8");
    std::fs::write(&utf8, CHRONO_MF52).unwrap();
    std::fs::write(&cp1252, &bytes).unwrap();
    let read = |p: &std::path::Path| rollsweep(&["tyre", p.to_str().unwrap(), "--json"]);
    let points = |o: std::process::Output| {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["points"].clone()
    };
    assert_eq!(points(read(&utf8)), points(read(&cp1252)), "the same curves from the Latin-1 file");
    // A byte that is not ASCII outside a comment is refused, with its line.
    let mut bad = bytes.clone();
    let at = bytes.windows(7).position(|w| w == b"\nFNOMIN").unwrap() + 1;
    bad.splice(at..at + 1, *b"\xC9");
    std::fs::write(&cp1252, &bad).unwrap();
    let err = String::from_utf8(read(&cp1252).stderr).unwrap();
    assert!(err.contains("byte 0xC9 ('É') is not ASCII"), "{err}");
}

#[test]
fn a_toml_file_given_as_a_tyre_file_is_refused_as_not_one() {
    let dir = tempfile::tempdir().unwrap();
    let toml = dir.path().join("car.tir");
    std::fs::write(&toml, "# my car\nbase = \"bmw_320i\"\n[tyre]\na3 = 1100\n").unwrap();
    let spec = dir.path().join("spec.tir");
    std::fs::write(&spec, "name = \"t\"\n[[grid]]\nname = \"a\"\n[[grid]]\nname = \"b\"\n").unwrap();
    for (file, why) in [(&toml, "no [MODEL] or [MDI_HEADER] section"), (&spec, "line 2 opens `[[grid]]`")] {
        let out = rollsweep(&["tyre", file.to_str().unwrap()]);
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains("is not a tyre property file") && err.contains(why), "{err}");
        assert!(!err.contains("missing") && !err.contains("given twice"), "{err}");
    }
}

/// The same file written another way: each key line with its key in random case, tabs or
/// spaces around `=`, a trailing `$` comment or none, and LF or CRLF line ends.
fn rewritten(seed: &[u8]) -> String {
    let mut bits = seed.iter().copied().cycle();
    let mut next = move || bits.next().unwrap_or(0);
    let end = if next() % 2 == 0 { "\n" } else { "\r\n" };
    let mut out = String::new();
    for line in MF61.lines() {
        let line = line.trim_end_matches('\r');
        let rewritten = match line.split_once('=') {
            Some((key, rest)) if !line.starts_with('$') && !line.starts_with('!') => {
                let value = rest.split('$').next().unwrap_or("").trim();
                let key: String = key
                    .trim()
                    .chars()
                    .map(|c| if next() % 2 == 0 { c.to_ascii_lowercase() } else { c })
                    .collect();
                let pad = [" ", "\t", "   ", " \t "][(next() % 4) as usize];
                let comment = if next() % 3 == 0 { " $ a comment, with = and 'quotes'" } else { "" };
                format!("{key}{pad}={pad}{value}{comment}")
            }
            _ => line.to_string(),
        };
        out.push_str(&rewritten);
        out.push_str(end);
    }
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    #[test]
    fn the_same_tyre_written_another_way_reads_the_same(seed in proptest::collection::vec(proptest::prelude::any::<u8>(), 1..64)) {
        let t = Lateral::of(&parse(&rewritten(&seed)).unwrap()).unwrap();
        proptest::prop_assert_eq!(t, mf61());
    }
}

/// The paper's 1987 lateral force written as an MF 6.1 file, with no aligning or
/// overturning moment.
fn papers_tyre_as_mf61() -> String {
    use rollsweep::model::tir::lateral::{ALIGNING, OVERTURNING};
    use rollsweep::model::tyre::MagicFormula;
    let a = MagicFormula::default().a;
    assert_eq!(a[5], 0.0, "E is linear in load in the paper's set");
    let (fz0_kn, fz0_n) = (4.0, 4000.0);
    let deg_per_rad = 180.0 / std::f64::consts::PI;
    let pdy2 = a[0] * 1e-6 * fz0_n;
    let lateral = [
        ("PCY1", rollsweep::model::tyre::C_LATERAL),
        ("PDY1", a[1] * 1e-3 + pdy2),
        ("PDY2", pdy2),
        ("PEY1", a[6] * fz0_kn + a[7]),
        ("PEY2", a[6] * fz0_kn),
        ("PKY1", -a[2] * deg_per_rad / fz0_n),
        ("PKY2", 1.0 / (a[4] * fz0_kn)),
        ("PKY4", a[3]),
    ];
    let mut text = format!(
        "[MODEL]\nFITTYP = 61\n[DIMENSION]\nUNLOADED_RADIUS = 0.3\n[OPERATING_CONDITIONS]\nNOMPRES = 220000\n\
         [VERTICAL]\nFNOMIN = {fz0_n}\n[LATERAL_COEFFICIENTS]\n"
    );
    for key in rollsweep::model::tir::lateral::KEYS {
        let value = lateral.iter().find(|(k, _)| *k == key).map_or(0.0, |(_, v)| *v);
        text.push_str(&format!("{key} = {value:e}\n"));
    }
    for key in ALIGNING.iter().chain(OVERTURNING.iter()) {
        text.push_str(&format!("{key} = 0\n"));
    }
    text
}

/// The paper's 1987 lateral force is an MF 6.1 lateral force with PKY4 = a4, E linear in
/// load (a6 = 0 in the paper's set) and no shifts at zero camber. Written as a .tir file
/// (F_z0 = 4 kN), it gives the same F_y once the conventions are mapped: this model's
/// slip angle α is the ISO-W one with its sign turned (α_ISO = −α), the force is the
/// same (both leftward positive), and the 1987 units are kN and degrees.
#[test]
fn the_papers_tyre_written_as_mf61_gives_the_same_lateral_force() {
    use rollsweep::model::tyre::MagicFormula;
    let text = papers_tyre_as_mf61();
    let tir = Lateral::of(&parse(&text).unwrap()).unwrap();
    let paper = MagicFormula::default();
    for fz_n in [500.0, 2000.0, 4000.0, 6500.0] {
        for alpha_deg in [-12.0, -4.0, -0.5, 0.3, 2.0, 7.5, 15.0] {
            let ours = paper.lateral_force_n(fz_n * 1e-3, alpha_deg, 0.0);
            let iso = tir.eval(fz_n, -f64::to_radians(alpha_deg), 0.0, 220_000.0).fy_n;
            // MFeval's B_y = K_ya / (C_y D_y + 1e-6) differs from the 1987 B = BCD / (C D) by
            // 1e-6 / (C D) relative, and F_y by at most as much.
            let curve = paper.lateral_curve(fz_n * 1e-3, 0.0);
            let guard = 1e-6 / (curve.c * curve.d);
            assert!(
                (iso - ours).abs() <= (guard + 1e-13) * ours.abs(),
                "Fz {fz_n} N, alpha {alpha_deg} deg: MF 6.1 {iso} N, 1987 {ours} N"
            );
        }
    }
}

use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::tir::TyreFile;
use rollsweep::model::wheels::Tyres;
use rollsweep::sim::{simulate, RunInput, RunSummary, SimConfig};

/// `text` written to `dir` as `name` and read as a vehicle's tyre file.
fn tyre_file(dir: &std::path::Path, name: &str, text: &str) -> TyreFile {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    rollsweep::scenario::input::read_tyre_file(&path, name).unwrap()
}

/// The paper's case 3 at `speed_kmh` with road-wheel amplitude `amplitude_deg`.
fn case3(vehicle: VehicleParams, speed_kmh: f64, amplitude_deg: f64) -> RunSummary {
    let manoeuvre = Manoeuvre::Sine {
        start_s: 1.0,
        frequency_hz: 0.5,
        cycles: 1.0,
        amplitude_rad: amplitude_deg.to_radians(),
    };
    let config = SimConfig { t_end_s: 8.0, ..Default::default() };
    simulate(&RunInput { vehicle, manoeuvre, speed_kmh, config }).unwrap().summary
}

/// The whole vehicle on the paper's tyre written as MF 6.1 runs as the paper car: the
/// convention mapping (α_ISO = −α, F_y as it is) holds inside the dynamics, through
/// every wheel and both axles. Both tyres are without aligning moment here, as the file
/// has none.
#[test]
fn a_vehicle_on_the_papers_tyre_written_as_mf61_runs_as_the_paper_car() {
    let dir = tempfile::tempdir().unwrap();
    let file = tyre_file(dir.path(), "paper.tir", &papers_tyre_as_mf61());
    let mut paper = VehicleParams::default();
    paper.tyre.c[0] = 0.0;
    paper.tyre.c[1] = 0.0;
    let tir = VehicleParams { tyre_front: Some(file.clone()), tyre_rear: Some(file), ..paper.clone() };
    for (speed_kmh, amplitude_deg) in [(60.0, 4.0), (80.0, 6.0), (100.0, 8.0)] {
        let (a, b) =
            (case3(paper.clone(), speed_kmh, amplitude_deg), case3(tir.clone(), speed_kmh, amplitude_deg));
        assert_eq!(a.rollover, b.rollover);
        for (name, x, y) in [
            ("peak roll", a.peak_roll_deg, b.peak_roll_deg),
            ("peak RI", a.peak_ri, b.peak_ri),
            ("peak a_y", a.peak_ay_g, b.peak_ay_g),
            ("peak yaw rate", a.peak_yaw_rate_deg_s, b.peak_yaw_rate_deg_s),
        ] {
            assert!(
                (x - y).abs() <= 1e-6 * x.abs(),
                "{speed_kmh} km/h, {amplitude_deg} deg: {name} {x} vs {y}"
            );
        }
        assert_eq!(b.tyre_outside_steps, Some(0), "the file has no ranges");
        assert_eq!(a.tyre_outside_steps, None);
    }
}

/// Camber thrust points the way the wheel leans, for both tyre models: static camber
/// with the tops inward pushes each wheel inward, the two sides equal and opposite;
/// body roll with a camber gain of 1 leans every wheel with the body.
#[test]
fn camber_pushes_each_wheel_the_way_it_leans() {
    let file = rollsweep::model::library::named("paper_sedan_mf61").unwrap().tyre_front;
    for tyre_front in [None, file] {
        let paper = tyre_front.is_none();
        let p = VehicleParams {
            tyre_front,
            static_camber_front_deg: -3.0,
            camber_gain_rear_deg_per_deg: 1.0,
            ..Default::default()
        };
        let t = Tyres::of(&p).unwrap();
        let fz = 4000.0;
        let upright = Tyres::of(&VehicleParams { static_camber_front_deg: 0.0, ..p.clone() }).unwrap();
        // At zero slip, the left front wheel leaning right (top inward) pushes right and
        // the right one pushes left, against the same wheels upright (a real tyre pushes
        // a little at zero slip and camber: its conicity and ply steer).
        let thrust = |k: usize| t.forces(k, fz, 0.0, 0.0, 20.0).0 - upright.forces(k, fz, 0.0, 0.0, 20.0).0;
        let (left, right) = (thrust(0), thrust(1));
        assert!(left < -50.0 && right > 50.0, "inward on both sides: {left} N, {right} N");
        // The 1987 camber terms are odd in γ; a real tyre's are not quite (PDY3, PEY5).
        let tolerance = if paper { 1e-9 } else { 0.05 };
        assert!((left + right).abs() <= tolerance * left.abs(), "equal and opposite: {left} vs {right}");
        assert!((t.inclination_rad(0, 0.0) - 3f64.to_radians()).abs() < 1e-15);
        // Rolled 2° (left side up, the top of the body to the right): the rear wheels lean
        // right with it and push right.
        let phi = 2f64.to_radians();
        assert_eq!(t.inclination_rad(2, phi), phi);
        assert_eq!(t.inclination_rad(3, phi), phi);
        let (rl, _) = t.forces(2, fz, 0.0, phi, 20.0);
        let (upright, _) = t.forces(2, fz, 0.0, 0.0, 20.0);
        assert!(rl < upright, "leaning right pushes right: {rl} N vs {upright} N upright");
    }
}

/// The paper's car with every new tyre parameter at its default is the paper's car: no
/// `Tyres` at all, so its kernels run as before.
#[test]
fn the_tyre_parameters_default_to_the_papers_car() {
    assert!(Tyres::of(&VehicleParams::default()).is_none());
    let p = VehicleParams { tyre_pressure_front_kpa: 250.0, tyre_scaling: [0.9; 13], ..Default::default() };
    assert!(Tyres::of(&p).is_none(), "pressure and scaling only act through a property file");
    for name in rollsweep::model::tir::lateral::SCALING {
        let key = format!("tyre_{}", name.to_lowercase());
        assert_eq!(VehicleParams::default().get(&key), Some(1.0), "{key} is registered");
    }
}

/// A pressure below the file's PRESMIN, or more slip than ALPMAX, is counted; the MF 6.1
/// car's ordinary manoeuvre is not.
#[test]
fn evaluations_outside_the_files_ranges_are_counted() {
    let sedan = rollsweep::model::library::named("paper_sedan_mf61").unwrap();
    let ordinary = case3(sedan.clone(), 60.0, 3.0);
    assert_eq!(ordinary.tyre_outside_steps, Some(0));
    let soft = VehicleParams { tyre_pressure_front_kpa: 150.0, ..sedan };
    let s = case3(soft, 60.0, 3.0);
    assert_eq!(s.tyre_outside_steps, Some(s.steps), "150 kPa is below PRESMIN = 200 kPa at every step");
}

/// Camber and mixed axles run on the vector kernel too: its peaks are the scalar
/// kernel's to 1e-9, and (where the CPU has AVX2) the AVX2 path gives the SSE2 bits.
#[test]
fn camber_and_mixed_axles_give_the_scalar_peaks_and_the_same_bits_on_every_path() {
    use rollsweep::sim::{simulate_on, Kernel, Path};
    let file = rollsweep::model::library::named("paper_sedan_mf61").unwrap().tyre_front;
    let cambered = VehicleParams {
        camber_gain_front_deg_per_deg: 0.7,
        camber_gain_rear_deg_per_deg: 0.3,
        static_camber_front_deg: -1.5,
        ..Default::default()
    };
    let front_file =
        VehicleParams { tyre_front: file.clone(), tyre_pressure_front_kpa: 230.0, ..cambered.clone() };
    let mut rear_file = VehicleParams { tyre_rear: file.clone(), ..cambered.clone() };
    rear_file.set("tyre_lmuy", 0.9).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mf52 = Some(tyre_file(dir.path(), "mf52.tir", MF52));
    let two_versions = VehicleParams { tyre_front: mf52, tyre_rear: file, ..cambered.clone() };
    for vehicle in [cambered, front_file, rear_file, two_versions] {
        let manoeuvre = Manoeuvre::Case3 { amplitude_rad: 8f64.to_radians() };
        let input = |kernel| RunInput {
            vehicle: vehicle.clone(),
            manoeuvre: manoeuvre.clone(),
            speed_kmh: 90.0,
            config: SimConfig { kernel, ..Default::default() },
        };
        let (s, v) = (simulate(&input(Kernel::Scalar)).unwrap(), simulate(&input(Kernel::Simd)).unwrap());
        let rel = |a: f64, b: f64| (a - b).abs() / a.abs();
        assert!(rel(s.summary.peak_roll_deg, v.summary.peak_roll_deg) < 1e-9, "{vehicle:?}");
        assert!(rel(s.summary.peak_ri, v.summary.peak_ri) < 1e-9, "{vehicle:?}");
        if Path::Avx2.supported() {
            let sse2 = simulate_on(&input(Kernel::Simd), Path::Sse2).unwrap();
            let avx2 = simulate_on(&input(Kernel::Simd), Path::Avx2).unwrap();
            assert_eq!(sse2.final_state.map(f64::to_bits), avx2.final_state.map(f64::to_bits));
            assert_eq!(sse2.summary, avx2.summary);
        }
    }
}

const MF52: &str = include_str!("fixtures/mf52_from_mf61.tir");

/// `text` with the value of `key` replaced by `value`.
fn with_value(text: &str, key: &str, value: &str) -> String {
    text.lines()
        .map(|l| {
            if l.split('=').next().is_some_and(|k| k.trim() == key) {
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn an_mf52_file_at_zero_inclination_matches_an_independent_evaluation() {
    let tyre = Lateral::of(&parse(MF52).unwrap()).unwrap();
    assert_eq!(tyre.version, Version::Mf52);
    let rows = include_str!("fixtures/mf52_tyredyn.csv").lines().filter(|l| !l.starts_with('#'));
    let mut n = 0;
    for row in rows {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let o = tyre.eval_with_moments(v[0], v[1], v[2], v[3], 16.6);
        for (name, ours, theirs) in
            [("Fy", o.lateral.fy_n, v[4]), ("Mx", o.mx_nm, v[5]), ("Mz", o.mz_nm, v[6])]
        {
            let tolerance = (1e-9 * theirs.abs()).max(1e-6);
            assert!((ours - theirs).abs() <= tolerance, "{name} at {row}: {ours} vs {theirs}");
        }
        n += 1;
    }
    assert_eq!(n, 64);
}

/// MF 5.2's camber acts on F_y as a shift of the slip angle by PHY3·γ (MFeval's FITTYP 6
/// branch) where it has no other camber terms.
#[test]
fn mf52_camber_shifts_the_slip_angle_by_phy3() {
    let mut text = MF52.to_string();
    for key in ["PDY3", "PEY3", "PEY4", "PKY3", "PVY3", "PVY4"] {
        text = with_value(&text, key, "0");
    }
    let mf52 = Lateral::of(&parse(&text).unwrap()).unwrap();
    let phy3 = 0.031415;
    for gamma in [-0.08, 0.05] {
        for alpha in [-0.2, -0.01, 0.03, 0.25] {
            let shifted = mf52.eval(4000.0, alpha, gamma, 260_000.0).fy_n;
            let flat = mf52.eval(4000.0, alpha + phy3 * gamma, 0.0, 260_000.0).fy_n;
            assert!((shifted - flat).abs() <= 1e-9 * flat.abs(), "{alpha} {gamma}: {shifted} vs {flat}");
        }
    }
}

#[test]
fn mf52_is_fittyp_6_21_52_or_a_pac2002_file_and_needs_phy3_not_the_mf6_terms() {
    for fittyp in ["6", "21", "52"] {
        let t = Lateral::of(&parse(&with_value(MF52, "FITTYP", fittyp)).unwrap()).unwrap();
        assert_eq!(t.version, Version::Mf52, "FITTYP {fittyp}");
    }
    let pac2002 = with_value(&with_value(MF52, "PROPERTY_FILE_FORMAT", "'PAC2002'"), "FITTYP", "x")
        .replace("FITTYP = x", "");
    assert_eq!(Lateral::of(&parse(&pac2002).unwrap()).unwrap().version, Version::Mf52);
    let without = with_value(MF52, "PHY3", "0").replace("PHY3 = 0", "");
    let e = Lateral::of(&parse(&without).unwrap()).unwrap_err().to_string();
    assert!(e.starts_with("1 problem") && e.contains("`PHY3`: is missing"), "{e}");
    // The same file as MF 6.1 needs what MF 6.1 has and MF 5.2 does not.
    let e = Lateral::of(&parse(&with_value(MF52, "FITTYP", "61")).unwrap()).unwrap_err().to_string();
    for key in ["PKY4", "PEY5", "PPY1", "QDZ10"] {
        assert!(e.contains(&format!("`{key}`: is missing")), "{e}");
    }
}

/// Every point of a reference table (`tests/fixtures/*_tyredyn.csv`, its provenance in its
/// header) matches `tyre` to 1e-9 relative, 1e-6 N (N m) near zero; the number of points.
fn matches_reference(tyre: &Lateral, table: &str) -> usize {
    let close = |ours: f64, theirs: f64| (ours - theirs).abs() <= (1e-9 * theirs.abs()).max(1e-6);
    let mut n = 0;
    for row in table.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let [fz, alpha, gamma, p, fy, mx, mz] = v[..] else { panic!("seven columns: {row}") };
        let o = tyre.eval_with_moments(fz, alpha, gamma, p, 16.6);
        for (name, ours, theirs) in [("Fy", o.lateral.fy_n, fy), ("Mx", o.mx_nm, mx), ("Mz", o.mz_nm, mz)] {
            assert!(close(ours, theirs), "{name} at {row}: ours {ours}, TyreDyn {theirs}");
        }
        assert!(!o.lateral.outside, "every reference point is inside the file's ranges: {row}");
        n += 1;
    }
    n
}

/// The grid of the tests (slip −15…15°, loads 0.2…2 × FNOMIN, camber −8…8° within the
/// file's range, pressure ±20 %) on MFeval's example read as MF 6.1 and as MF 6.2.
#[test]
fn mf61_and_mf62_match_tyredyn_on_the_whole_grid() {
    let table = include_str!("fixtures/grid_mf6x_tyredyn.csv");
    assert_eq!(matches_reference(&mf61(), table), 1260);
    let as_62 = MF61.replace("FITTYP                   =    61", "FITTYP                   =    62");
    let mf62 = Lateral::of(&parse(&as_62).unwrap()).unwrap();
    assert_eq!(mf62.version, Version::Mf62);
    assert_eq!(matches_reference(&mf62, table), 1260);
}

const CHRONO_MF52: &str = include_str!("../sweeps/tyres/mf_185_80R14.tir");

/// Project Chrono's PAC2002 file (MF 5.2, no FITTYP) on the same grid, camber −8…8°.
#[test]
fn chronos_mf52_file_matches_an_independent_evaluation_with_camber() {
    let tyre =
        Lateral::of(&parse(CHRONO_MF52).expect("Chrono's file reads")).expect("it has what MF 5.2 needs");
    assert_eq!(tyre.version, Version::Mf52);
    assert_eq!((tyre.fnomin_n, tyre.r0_m), (3800.0, 0.376));
    assert_eq!(matches_reference(&tyre, include_str!("fixtures/grid_mf52_tyredyn.csv")), 1260);
}

/// One change to a shipped file: what a careless edit or a broken export does to it.
#[derive(Debug, Clone)]
enum Mutation {
    /// The line at this index is dropped.
    Drop(proptest::sample::Index),
    /// The value of the line at this index (the whole line, if it has no `=`) is garbage.
    Garble(proptest::sample::Index, proptest::sample::Index),
    /// A `[UNITS]` line names another unit, known or not.
    Unit(proptest::sample::Index, proptest::sample::Index),
    /// The section holding this line is written again at the end, its first number changed
    /// or not.
    Repeat(proptest::sample::Index, bool),
}

const GARBAGE: [&str; 10] = ["", "1.2.3", "nan", "inf", "-1e999", "abc", "'", "= 4", "--5", "1e308"];
const UNITS: [&str; 8] = ["'mm'", "'kN'", "'deg'", "'furlong'", "'psi'", "'kilo_newton'", "12", "''"];

fn mutation() -> impl proptest::strategy::Strategy<Value = Mutation> {
    use proptest::prelude::*;
    prop_oneof![
        any::<proptest::sample::Index>().prop_map(Mutation::Drop),
        (any::<proptest::sample::Index>(), any::<proptest::sample::Index>())
            .prop_map(|(l, g)| Mutation::Garble(l, g)),
        (any::<proptest::sample::Index>(), any::<proptest::sample::Index>())
            .prop_map(|(l, u)| Mutation::Unit(l, u)),
        (any::<proptest::sample::Index>(), any::<bool>()).prop_map(|(l, c)| Mutation::Repeat(l, c)),
    ]
}

/// The lines of the section holding line `at`: from its header to the next one.
fn section_of(lines: &[String], at: usize) -> std::ops::Range<usize> {
    let header = |l: &String| l.trim_start().starts_with('[');
    let start = (0..=at).rev().find(|&i| header(&lines[i])).unwrap_or(0);
    let end = (start + 1..lines.len()).find(|&i| header(&lines[i])).unwrap_or(lines.len());
    start..end
}

fn mutate(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
    for m in mutations {
        match m {
            Mutation::Drop(i) => {
                lines.remove(i.index(lines.len()));
            }
            Mutation::Garble(i, g) => {
                let at = i.index(lines.len());
                let garbage = GARBAGE[g.index(GARBAGE.len())];
                lines[at] = match lines[at].split_once('=') {
                    Some((key, _)) => format!("{key}= {garbage}"),
                    None => garbage.to_string(),
                };
            }
            Mutation::Unit(i, u) => {
                let Some(units) = lines.iter().position(|l| l.trim().eq_ignore_ascii_case("[UNITS]")) else {
                    continue;
                };
                let body: Vec<usize> =
                    section_of(&lines, units).skip(1).filter(|&l| lines[l].contains('=')).collect();
                if let Some(&at) = body.get(i.index(body.len().max(1))) {
                    let key = lines[at].split('=').next().unwrap().to_string();
                    lines[at] = format!("{key}= {}", UNITS[u.index(UNITS.len())]);
                }
            }
            Mutation::Repeat(i, change) => {
                let mut copy: Vec<String> = lines[section_of(&lines, i.index(lines.len()))].to_vec();
                if *change {
                    if let Some(l) = copy
                        .iter_mut()
                        .find(|l| l.split('=').nth(1).is_some_and(|v| v.trim().parse::<f64>().is_ok()))
                    {
                        let key = l.split('=').next().unwrap().to_string();
                        *l = format!("{key}= 12345.5");
                    }
                }
                lines.extend(copy);
            }
        }
    }
    lines.join("\n")
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]
    /// Both shipped files, mutated: never a panic; each is either read (and then evaluates
    /// without one) or refused with every problem naming its line (a missing key names its
    /// section's header, or says the section is missing too).
    #[test]
    fn a_mutated_shipped_file_is_read_or_refused_with_its_lines(
        chrono in proptest::prelude::any::<bool>(),
        mutations in proptest::collection::vec(mutation(), 1..5),
    ) {
        let text = mutate(if chrono { CHRONO_MF52 } else { MF61 }, &mutations);
        match parse(&text).and_then(|file| Lateral::of(&file)) {
            Ok(tyre) => {
                for (fz, alpha, gamma) in [(0.0, 0.0, 0.0), (4000.0, 0.1, 0.02), (9000.0, -0.3, -0.05)] {
                    let _ = tyre.eval_with_moments(fz, alpha, gamma, 250_000.0, 16.6);
                }
            }
            Err(e) => {
                proptest::prop_assert!(!e.problems.is_empty());
                for p in &e.problems {
                    proptest::prop_assert!(
                        p.line.is_some() || p.message.contains("the file has no ["),
                        "a problem without a line: {p:?}\n{e}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_key_given_twice_with_two_values_is_refused_and_a_range_the_wrong_way_round_too() {
    let twice = format!("{MF61}\n[LATERAL_COEFFICIENTS]\nPCY1 = 1.5\nPDY1 = 0.9\n");
    let e = parse(&twice).unwrap_err().to_string();
    assert!(e.starts_with("2 problems"), "{e}");
    assert!(e.contains("`PCY1`: given twice in [LATERAL_COEFFICIENTS], 1.5 here and"), "{e}");
    let again = format!(
        "{MF61}\n[LATERAL_COEFFICIENTS]\n{}\n",
        MF61.lines().find(|l| l.starts_with("PCY1")).unwrap()
    );
    assert_eq!(Lateral::of(&parse(&again).unwrap()).unwrap(), mf61(), "the same value twice is harmless");
    let swapped = with_value(&with_value(MF61, "FZMIN", "20000"), "PRESMAX", "1e5");
    let e = Lateral::of(&parse(&swapped).unwrap()).unwrap_err().to_string();
    assert!(e.starts_with("2 problems"), "{e}");
    assert!(e.contains("`FZMIN`: 20000 is above FZMAX = 18000 (SI units): the range is empty"), "{e}");
    assert!(e.contains("`PRESMIN`: 200000 is above PRESMAX = 100000"), "{e}");
    let no_pky4 = MF61.replace("PKY4 ", "XKY4 ");
    let e = Lateral::of(&parse(&no_pky4).unwrap()).unwrap_err().to_string();
    assert!(e.contains("line 196: `PKY4`: is missing from [LATERAL_COEFFICIENTS], which starts here"), "{e}");
}

/// Both shipped files, each read.
fn shipped() -> [(&'static str, Lateral); 2] {
    let read = |text: &str| Lateral::of(&parse(text).unwrap()).unwrap();
    [("MFeval's MF 6.1", read(MF61)), ("Chrono's MF 5.2", read(CHRONO_MF52))]
}

#[test]
fn at_zero_load_there_is_no_force_and_no_moment() {
    for (name, tyre) in shipped() {
        for alpha in [-0.2, -0.01, 0.0, 0.05, 0.3] {
            for gamma in [-0.08, 0.0, 0.05] {
                let o = tyre.eval_with_moments(0.0, alpha, gamma, 240_000.0, 16.6);
                assert_eq!(
                    (o.lateral.fy_n, o.mx_nm, o.mz_nm),
                    (0.0, 0.0, 0.0),
                    "{name} at {alpha} rad, {gamma} rad"
                );
            }
        }
    }
}

/// With a file's shifts zeroed (S_Hy, S_Vy, the trail's S_Ht, the residual torque's
/// offset QDZ6/7 and M_x's QSX1) and its curvatures' sign terms (PEY3, QEZ4), upright, the
/// force and both moments are odd in the slip angle.
#[test]
fn with_the_files_shifts_zero_the_tyre_is_symmetric() {
    let zero = ["PHY1", "PHY2", "PVY1", "PVY2", "PEY3", "QHZ1", "QHZ2", "QEZ4", "QDZ6", "QDZ7", "QSX1"];
    for (name, text) in [("MFeval's MF 6.1", MF61), ("Chrono's MF 5.2", CHRONO_MF52)] {
        let text = zero.iter().fold(text.to_string(), |t, key| with_value(&t, key, "0"));
        let tyre = Lateral::of(&parse(&text).unwrap()).unwrap();
        for fz in [800.0, 3800.0, 7000.0] {
            for alpha in [0.002, 0.03, 0.1, 0.25] {
                let (l, r) = (
                    tyre.eval_with_moments(fz, alpha, 0.0, 240_000.0, 16.6),
                    tyre.eval_with_moments(fz, -alpha, 0.0, 240_000.0, 16.6),
                );
                let at = format!("{name} at {fz} N, {alpha} rad");
                assert!(
                    (l.lateral.fy_n + r.lateral.fy_n).abs() <= 1e-12 * l.lateral.fy_n.abs(),
                    "{at}: Fy {} {}",
                    l.lateral.fy_n,
                    r.lateral.fy_n
                );
                assert!(
                    (l.mz_nm + r.mz_nm).abs() <= 1e-12 * l.mz_nm.abs().max(1.0),
                    "{at}: Mz {} {}",
                    l.mz_nm,
                    r.mz_nm
                );
                assert!(
                    (l.mx_nm + r.mx_nm).abs() <= 1e-12 * l.mx_nm.abs().max(1.0),
                    "{at}: Mx {} {}",
                    l.mx_nm,
                    r.mx_nm
                );
                assert!(l.lateral.fy_n != 0.0 && l.mz_nm != 0.0, "{at}: a test of something");
            }
        }
    }
}

/// F_x and F_y in combined slip against TyreDyn (`tests/fixtures/combined_*_tyredyn.csv`,
/// provenance in their headers) to 1e-9 relative, 1e-6 N near zero.
fn matches_combined(tyre: &Lateral, table: &str) -> usize {
    let close = |ours: f64, theirs: f64| (ours - theirs).abs() <= (1e-9 * theirs.abs()).max(1e-6);
    let mut n = 0;
    for row in table.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        let [fz, kappa, alpha, gamma, p, fx, fy] = v[..] else { panic!("seven columns: {row}") };
        let o = tyre.eval_combined(fz, kappa, alpha, gamma, p).expect("the file has combined slip");
        assert!(close(o.fx_n, fx), "Fx at {row}: ours {}, TyreDyn {fx}", o.fx_n);
        assert!(close(o.fy_n, fy), "Fy at {row}: ours {}, TyreDyn {fy}", o.fy_n);
        assert!(!o.outside, "{row}");
        n += 1;
    }
    n
}

#[test]
fn combined_slip_matches_tyredyn_on_both_shipped_files() {
    let [(_, mf61), (_, chrono)] = shipped();
    assert_eq!(matches_combined(&mf61, include_str!("fixtures/combined_mf61_tyredyn.csv")), 1080);
    assert_eq!(matches_combined(&chrono, include_str!("fixtures/combined_mf52_tyredyn.csv")), 1080);
}

#[test]
fn pure_slip_is_combined_slip_at_zero_slip_ratio_and_a_file_without_its_keys_has_none() {
    for (name, tyre) in shipped() {
        for (fz, alpha, gamma) in [(2000.0, 0.05, 0.0), (5000.0, -0.2, 0.03)] {
            let pure = tyre.eval(fz, alpha, gamma, 240_000.0).fy_n;
            let combined = tyre.eval_combined(fz, 0.0, alpha, gamma, 240_000.0).unwrap().fy_n;
            // G_yk(0) = 1; S_Vyk(0) = 0.
            assert!((pure - combined).abs() <= 1e-12 * pure.abs(), "{name}: {pure} vs {combined}");
        }
    }
    let without = MF61.replace("RBX1 ", "XBX1 ").replace("PKX1 ", "XKX1 ");
    let tyre = Lateral::of(&parse(&without).unwrap()).expect("pure side slip needs neither");
    assert_eq!(tyre.combined_missing, ["PKX1", "RBX1"]);
    assert!(tyre.eval_combined(4000.0, -0.1, 0.05, 0.0, 240_000.0).is_none());
}

/// The largest |F_x| on the side of `sign` at these inputs, by a fine scan of the slip
/// ratio over [−1, 1]: an answer that does not use the solver's peak.
fn scanned_limit(tyre: &Lateral, fz: f64, alpha: f64, sign: f64) -> f64 {
    (0..=20_000)
        .map(|i| sign * i as f64 / 20_000.0)
        .map(|kappa| sign * tyre.eval_combined(fz, kappa, alpha, 0.0, 240_000.0).unwrap().fx_n)
        .fold(f64::MIN, f64::max)
}

#[test]
fn a_demanded_force_is_met_below_the_limit_and_held_at_it_beyond() {
    for (name, tyre) in shipped() {
        for fz in [1500.0, 4000.0, 7000.0] {
            for alpha in [0.0, 0.03, -0.12] {
                for sign in [-1.0, 1.0] {
                    let limit = scanned_limit(&tyre, fz, alpha, sign);
                    for share in [0.0, 0.05, 0.4, 0.9, 0.99] {
                        let demand = sign * share * limit;
                        let d = tyre.demanded(fz, demand, alpha, 0.0, 240_000.0).unwrap();
                        let at = format!("{name}: {fz} N, alpha {alpha}, demand {demand} N");
                        assert!(
                            (d.fx_n - demand).abs() <= 1e-9 * limit,
                            "{at}: F_x {} at kappa {}",
                            d.fx_n,
                            d.kappa
                        );
                        let c = tyre.eval_combined(fz, d.kappa, alpha, 0.0, 240_000.0).unwrap();
                        assert_eq!(
                            (c.fx_n, c.fy_n),
                            (d.fx_n, d.fy_n),
                            "{at}: the forces at the slip ratio found"
                        );
                    }
                    // Beyond the limit the force is the limit, the peak of F_x = G_xa F_x0,
                    // which with side slip lies beyond F_x0's (G_xa grows with |kappa|).
                    let d = tyre.demanded(fz, sign * 2.0 * limit, alpha, 0.0, 240_000.0).unwrap();
                    let at = format!("{name}: {fz} N, alpha {alpha}, side {sign}");
                    assert!(
                        (sign * d.fx_n - limit).abs() <= 1e-6 * limit,
                        "{at}: F_x {} against {limit}",
                        d.fx_n
                    );
                    // (The scan's step of 5e-5 in the slip ratio finds the peak to about 1e-7.)
                    assert!(sign * d.fx_n <= limit * (1.0 + 1e-6), "{at}: never beyond the scanned limit");
                }
            }
        }
    }
}
