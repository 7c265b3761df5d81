//! Guards the vehicle library and vehicle selection: named vehicles and vehicle files in
//! specs, as an axis and from the command line, their errors (file, line, column, key),
//! the `vehicle` column, and `rollsweep vehicles`.

use arrow_array::{Array, Float64Array, StringArray};
use rollsweep::engine::{Options, Quiet};
use rollsweep::model::library;
use rollsweep::sweep::plan::DEFAULT_MAX_RUNS;
use std::path::Path;
use std::process::Command;

fn rollsweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap()
}

fn sweep(dir: &Path, spec: &str) -> arrow_array::RecordBatch {
    let path = dir.join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let plan = rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS).unwrap();
    let out = dir.join("out");
    let opts = Options { overwrite: true, ..Options::new(out.clone(), 2) };
    rollsweep::jobs::run_plan(&plan, "spec.toml", spec, &opts, &Quiet).unwrap();
    let (schema, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    arrow_select::concat::concat_batches(&schema, &batches).unwrap()
}

fn strings(b: &arrow_array::RecordBatch, name: &str) -> Vec<String> {
    let c = b.column_by_name(name).unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    c.iter().map(|s| s.unwrap().to_string()).collect()
}

fn floats(b: &arrow_array::RecordBatch, name: &str) -> Vec<f64> {
    b.column_by_name(name).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().values().to_vec()
}

#[test]
fn a_vehicle_axis_runs_library_vehicles_and_files_with_overrides() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::create_dir(tmp.path().join("cars")).unwrap();
    std::fs::write(tmp.path().join("cars/tall.toml"), "base = \"bmw_320i\"\nheight_m = 0.9\n").unwrap();
    let b = sweep(
        tmp.path(),
        "name = \"v\"\n[vehicle]\nfriction_scale = 0.9\n[manoeuvre]\nkind = \"case3\"\n\
         [[axis]]\nparam = \"vehicle\"\nvalues = [\"paper_sedan\", \"vw_vanagon\", \"cars/tall.toml\"]\n",
    );
    assert_eq!(strings(&b, "vehicle"), ["paper_sedan", "vw_vanagon", "cars/tall.toml"]);
    let h = floats(&b, "height_m");
    assert_eq!(h[0], 0.55);
    assert_eq!(h[1], library::named("vw_vanagon").unwrap().height_m);
    assert_eq!(h[2], 0.9);
    // The spec's override applies on top of every vehicle: the SSF differs, the friction is 0.9·μ.
    let ssf = floats(&b, "ssf");
    assert!(ssf[0] > ssf[1] && ssf[1] > ssf[2], "{ssf:?}");
    let mut sedan = library::named("paper_sedan").unwrap();
    sedan.tyre.friction_scale = 0.9;
    let s = rollsweep::model::steady::static_measures(&sedan);
    assert_eq!(floats(&b, "friction_limit_g")[0], s.friction_limit_g);
}

#[test]
fn a_spec_can_name_its_vehicle() {
    let tmp = tempfile::tempdir().unwrap();
    let b = sweep(tmp.path(), "name = \"v\"\nvehicle = \"ford_escort\"\n[manoeuvre]\nkind = \"case1\"\n");
    assert_eq!(strings(&b, "vehicle"), ["ford_escort"]);
    let escort = library::named("ford_escort").unwrap();
    assert_eq!(floats(&b, "height_m")[0], escort.height_m);
    assert_eq!(floats(&b, "h_cg_m")[0], escort.cg_height_m());
}

#[test]
fn unknown_vehicles_and_bad_vehicle_files_are_located() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("spec.toml");
    std::fs::write(
        &path,
        "name = \"v\"\n[vehicle]\nbase = \"trabant\"\n[manoeuvre]\nkind = \"case1\"\n[[axis]]\nparam = \"vehicle\"\nvalues = [\"bmw_320i\", \"zeppelin\"]\n",
    )
    .unwrap();
    let e = rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS).unwrap_err().to_string();
    let names = library::NAMES.join(", ");
    assert!(
        e.contains(&format!(":3:8: `vehicle.base`: `trabant` is not a library vehicle ({names})")),
        "{e}"
    );
    assert!(e.contains(":8:23: `axis[0].values[1]`: `\"zeppelin\"` is not a library vehicle"), "{e}");

    std::fs::write(tmp.path().join("bad.toml"), "base = \"bmw_320i\"\nsprung_mass_kg = 0\n").unwrap();
    std::fs::write(&path, "name = \"v\"\nvehicle = \"bad.toml\"\n[manoeuvre]\nkind = \"case1\"\n").unwrap();
    let e = rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS).unwrap_err().to_string();
    assert!(
        e.contains("bad.toml:2:18: `sprung_mass_kg`: 0 is out of range: allowed is a finite number > 0"),
        "{e}"
    );
}

#[test]
fn the_command_line_takes_a_vehicle() {
    let out = rollsweep(&["sim", "--vehicle", "vw_vanagon", "--case", "3", "--speed-kmh", "80", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["input"]["vehicle"], "vw_vanagon");
    assert_eq!(v["rollover"], true, "the van rolls over where the sedan does not");
    let sedan = rollsweep(&["sim", "--case", "3", "--speed-kmh", "80", "--json"]);
    let s: serde_json::Value = serde_json::from_slice(&sedan.stdout).unwrap();
    assert_eq!(s["rollover"], false);
    let bad = rollsweep(&["sim", "--vehicle", "zeppelin"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`zeppelin` is neither a library vehicle"));
}

#[test]
fn vehicles_lists_the_library_with_its_limits() {
    let out = rollsweep(&["vehicles", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    let names: Vec<_> = rows.iter().map(|r| r["name"].as_str().unwrap()).collect();
    assert_eq!(names, library::NAMES);
    for r in rows {
        for key in
            ["mass_kg", "track_front_m", "h_cg_m", "ssf", "static_rollover_threshold_g", "friction_limit_g"]
        {
            assert!(r[key].as_f64().is_some_and(|x| x > 0.0), "{key}");
        }
    }
    // The paper's sedan slides long before it could tip; the van tips first.
    assert_eq!(rows[0]["tips_before_sliding"], false);
    assert_eq!(rows[3]["tips_before_sliding"], true);
    // On a real tyre of its size the same van slides first: the tyre decides.
    let (van, real) = (&rows[3], &rows[5]);
    assert_eq!(real["name"], "vw_vanagon_mf52");
    assert_eq!(real["static_rollover_threshold_g"], van["static_rollover_threshold_g"]);
    assert_eq!(real["tips_before_sliding"], false);
    assert!(real["friction_limit_g"].as_f64() < van["friction_limit_g"].as_f64());
    let text = String::from_utf8(rollsweep(&["vehicles"]).stdout).unwrap();
    assert!(text.contains("vw_vanagon") && text.contains("tips"), "{text}");
}

const MF61: &str = "sweeps/tyres/MagicFormula61_Parameters.tir";

/// A folder with the shipped MF 6.1 file at `tyres/mf61.tir` and a vehicle file
/// `cars/real.toml` that fits it to both axles, by paths relative to itself.
fn tyre_folder() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    for d in ["tyres", "cars"] {
        std::fs::create_dir(tmp.path().join(d)).unwrap();
    }
    std::fs::copy(MF61, tmp.path().join("tyres/mf61.tir")).unwrap();
    std::fs::write(
        tmp.path().join("cars/real.toml"),
        "tyre_front = \"../tyres/mf61.tir\"\ntyre_rear = \"../tyres/mf61.tir\"\n",
    )
    .unwrap();
    tmp
}

#[test]
fn a_tyre_axis_and_a_vehicle_file_run_the_same_property_file() {
    let tmp = tyre_folder();
    let axis = sweep(
        tmp.path(),
        "name = \"t\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6\n\
         [[axis]]\nparam = \"tyres\"\nvalues = [\"paper\", \"tyres/mf61.tir\"]\n\
         [[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 90]\n",
    );
    assert_eq!(strings(&axis, "tyres"), ["paper", "paper", "tyres/mf61.tir", "tyres/mf61.tir"]);
    let roll = floats(&axis, "peak_roll_deg");
    assert!(roll[2] != roll[0] && roll[3] != roll[1], "the file's tyre is another tyre: {roll:?}");
    let outside = axis.column_by_name("tyre_outside_steps").expect("a column where files are used");
    assert_eq!(outside.null_count(), 2, "null for the paper's tyre, counted for the file's");
    let by_file = sweep(
        tmp.path(),
        "name = \"v\"\nvehicle = \"cars/real.toml\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6\n\
         [[axis]]\nparam = \"speed_kmh\"\nvalues = [60, 90]\n",
    );
    assert_eq!(floats(&by_file, "peak_roll_deg"), roll[2..]);
    assert_eq!(strings(&by_file, "run_hash"), strings(&axis, "run_hash")[2..], "the same simulation");
    // Without a file the dataset has no such column, as before tyre files existed.
    let paper = sweep(tmp.path(), "name = \"p\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6\n");
    assert!(paper.column_by_name("tyre_outside_steps").is_none());
}

#[test]
fn the_spec_hash_covers_the_tyre_files_bytes() {
    let tmp = tyre_folder();
    let spec = "name = \"t\"\n[vehicle]\ntyre_front = \"tyres/mf61.tir\"\n[manoeuvre]\nkind = \"case3\"\n";
    let path = tmp.path().join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let hash = || rollsweep::sweep::load(&path, DEFAULT_MAX_RUNS).unwrap().spec_hash;
    let before = hash();
    let tir = tmp.path().join("tyres/mf61.tir");
    let text = std::fs::read_to_string(&tir).unwrap();
    std::fs::write(&tir, format!("$ edited\r\n{text}")).unwrap();
    assert_ne!(hash(), before, "an edited file is another sweep");
}

#[test]
fn a_threshold_search_runs_on_a_property_file() {
    let tmp = tyre_folder();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(
        &spec,
        "name = \"th\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 8\n\
         [threshold]\naxis = \"speed_kmh\"\nrange = [40, 200]\ntolerance = 0.5\ncriterion = \"rollover\"\n\
         [[axis]]\nparam = \"tyres\"\nvalues = [\"paper\", \"tyres/mf61.tir\"]\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = rollsweep(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (schema, batches, _) =
        rollsweep::output::parquet::read_file(&out.join("thresholds.parquet")).unwrap();
    let b = arrow_select::concat::concat_batches(&schema, &batches).unwrap();
    assert_eq!(strings(&b, "tyres"), ["paper", "tyres/mf61.tir"]);
    // The paper's tyre lets go at 0.86 g, before the sedan can tip; the real tyre grips
    // to about 1.02 g, and the sine's reversal rolls the car over.
    assert_eq!(strings(&b, "status"), ["not_reached", "found"]);
    let v = floats(&b, "threshold_speed_kmh")[1];
    assert!((60.0..80.0).contains(&v), "{v} km/h");
}

#[test]
fn a_missing_or_broken_tyre_file_is_named() {
    let tmp = tyre_folder();
    std::fs::write(tmp.path().join("tyres/bad.tir"), "[MODEL]\nFITTYP = 61\n").unwrap();
    for (value, says) in [("nope.tir", "nope.tir"), ("tyres/bad.tir", "bad.tir")] {
        let spec = tmp.path().join("spec.toml");
        std::fs::write(
            &spec,
            format!("name = \"t\"\n[manoeuvre]\nkind = \"case3\"\n[[axis]]\nparam = \"tyres\"\nvalues = [\"{value}\"]\n"),
        )
        .unwrap();
        let o = rollsweep(&["plan", spec.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{err}");
    }
}

#[test]
fn a_vehicle_file_reports_all_its_problems_in_line_order() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("car.toml");
    std::fs::write(&file, "sprung_mass_kg = -1\ntyre_front = \"missing.tir\"\nbase = \"trabant\"\n").unwrap();
    let e = rollsweep::scenario::vehicles::read_file(&file).unwrap_err().to_string();
    let lines: Vec<&str> = e.lines().collect();
    assert!(lines[0].ends_with("car.toml: 3 problems"), "{e}");
    let said = [
        "1:18: `sprung_mass_kg`: -1 is out of range",
        "2:14: `tyre_front`: the tyre property file could not be read",
        "3:8: `base`: `trabant` is not a library vehicle",
    ];
    for (line, says) in lines[1..].iter().zip(said) {
        assert!(line.contains(&format!("car.toml:{says}")), "{says} in {e}");
    }
    assert!(e.contains("missing.tir"), "{e}");
}

/// A vehicle with its own masses, roll centres and wheel-centre height, given by its
/// whole CG height above the ground.
const SUV: &str = "cg_height_m = 0.6\nsprung_mass_kg = 1500\nunsprung_mass_front_kg = 40\n\
    unsprung_mass_rear_kg = 35\nwheel_centre_height_m = 0.3\nroll_centre_front_m = 0.1\nroll_centre_rear_m = 0.2\n";

#[test]
fn cg_height_m_sets_height_m_by_the_closed_form() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("suv.toml"), SUV).unwrap();
    let p = rollsweep::resolve_vehicle("suv.toml", tmp.path()).unwrap().params;
    // m = 1500 + 2 (40 + 35) = 1650 kg; h_rc,cg = (a₂ 0.1 + a₁ 0.2)/L with the paper's
    // a₁ = 1.19, a₂ = 1.36: h = (1650 · 0.6 − 150 · 0.3)/1500 − 0.374/2.55.
    approx::assert_relative_eq!(p.height_m, 0.63 - 0.374 / 2.55, max_relative = 1e-12);
    approx::assert_relative_eq!(p.cg_height_m(), 0.6, max_relative = 1e-12);

    std::fs::write(tmp.path().join("both.toml"), "height_m = 0.5\ncg_height_m = 0.6\n").unwrap();
    let e = rollsweep::resolve_vehicle("both.toml", tmp.path()).unwrap_err().to_string();
    assert!(e.contains("both.toml:2:15: `cg_height_m`: give `height_m`") && e.contains("not both"), "{e}");
    std::fs::write(tmp.path().join("low.toml"), "cg_height_m = 0.01\nwheel_centre_height_m = 0.3\n").unwrap();
    let e = rollsweep::resolve_vehicle("low.toml", tmp.path()).unwrap_err().to_string();
    assert!(e.contains("`cg_height_m`: 0.01 m puts the sprung CG") && e.contains("out of its range"), "{e}");

    // In a spec's [vehicle] table, on the library car it names.
    let b = sweep(
        tmp.path(),
        "name = \"v\"\n[vehicle]\nbase = \"bmw_320i\"\ncg_height_m = 0.75\n[manoeuvre]\nkind = \"case1\"\n[sim]\nt_end_s = 1\n",
    );
    approx::assert_relative_eq!(floats(&b, "h_cg_m")[0], 0.75, max_relative = 1e-12);
}

#[test]
fn vehicles_gives_the_static_measures_of_a_users_vehicle_file() {
    let tmp = tempfile::tempdir().unwrap();
    let suv = tmp.path().join("suv.toml");
    std::fs::write(&suv, format!("base = \"vw_vanagon\"\n{SUV}")).unwrap();
    let out = rollsweep(&["vehicles", "--vehicle", suv.to_str().unwrap(), "bmw_320i", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let (mine, bmw) = (&rows[0], &rows[1]);
    assert_eq!(mine["name"], suv.to_str().unwrap());
    assert_eq!(mine["source"], "vehicle file");
    assert_eq!(bmw["name"], "bmw_320i");
    let f = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    assert_eq!(f(mine, "mass_kg"), 1650.0);
    approx::assert_relative_eq!(f(mine, "h_cg_m"), 0.6, max_relative = 1e-12);
    let van = library::named("vw_vanagon").unwrap();
    let (a1, a2) = (van.cg_to_front_axle_m, van.cg_to_rear_axle_m);
    let h = 0.63 - (a2 * 0.1 + a1 * 0.2) / (a1 + a2);
    approx::assert_relative_eq!(f(mine, "height_m"), h, max_relative = 1e-12);
    let ssf = (van.half_track_front_m + van.half_track_rear_m) / (2.0 * 0.6);
    approx::assert_relative_eq!(f(mine, "ssf"), ssf, max_relative = 1e-12);
    for k in ["static_rollover_threshold_g", "friction_limit_g", "delta_03g_deg"] {
        assert!(f(mine, k) > 0.0, "{k}");
    }
    let text =
        String::from_utf8(rollsweep(&["vehicles", "--vehicle", suv.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("suv.toml") && text.contains(&format!("{ssf:.3}")), "{text}");
    let bad = rollsweep(&["vehicles", "--vehicle", "nope.toml"]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("nope.toml"));
}
