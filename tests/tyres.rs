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
fn the_force_is_odd_in_slip_without_shifts_and_saturates_outside_the_range() {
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
    assert!(e.contains("line 14: `FITTYP`: 7: this reader evaluates MF 6.1 (61) and MF 6.2 (62)"), "{e}");
}
