//! Sampled sweeps and their sensitivity indices, end to end through the binary: SALib
//! itself (in the test venv) computes the same Sobol' and Morris indices from the same
//! rows; rows do not depend on threads or shards; failed runs refuse the indices with
//! their count; censored searches are counted; bad `[sample]` tables list every problem.

use arrow_array::Array;
use std::path::{Path, PathBuf};
use std::process::Command;

mod venv;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rollsweep"))
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Runs `cmd`, returning (exit code, stdout, stderr).
fn run(cmd: &mut Command) -> (i32, String, String) {
    let o = cmd.output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

fn sweep(spec: &Path, out: &Path, extra: &[&str]) -> (i32, String, String) {
    run(bin().arg("sweep").arg(spec).arg("--out").arg(out).arg("--quiet").args(extra))
}

/// SALib's indices and ours for the dataset in `dir`.
fn salib(dir: &Path) -> serde_json::Value {
    let o = Command::new(venv::python()).arg(repo("tests/readback/salib.py")).arg(dir).output().unwrap();
    assert!(o.status.success(), "salib.py failed:\n{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn close(a: &serde_json::Value, b: &serde_json::Value, what: &str) {
    let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9, "{what}: SALib {x}, rollsweep {y}");
    }
}

/// Bootstrap half-widths from different seeded draws agree in size, not digit for digit:
/// each of ours within 15 % of SALib's (1 000 resamples on both sides).
fn same_size(a: &serde_json::Value, b: &serde_json::Value, what: &str) {
    let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!(x > 0.0 && (0.85..1.15).contains(&(y / x)), "{what}: SALib {x}, rollsweep {y}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn salib_gives_the_shipped_case3_samples_the_same_sobol_indices() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("c3");
    let (code, stdout, stderr) = sweep(&repo("sweeps/sensitivity_case3.toml"), &out, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("peak_roll_deg (deg): Sobol' indices from 10240 samples"), "{stdout}");
    let both = salib(&out);
    for metric in ["peak_roll_deg", "peak_ri"] {
        for k in ["S1", "ST"] {
            close(&both[metric]["salib"][k], &both[metric]["ours"][k], &format!("{metric} {k}"));
            let conf = format!("{k}_conf");
            same_size(
                &both[metric]["salib"][&conf],
                &both[metric]["ours"][&conf],
                &format!("{metric} {conf}"),
            );
        }
    }
}

const SECOND_ORDER: &str =
    "name = \"s2\"\nspeed_kmh = 70\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6.662363\n\
    [sim]\nt_end_s = 6\n[sample]\nmethod = \"saltelli\"\nn = 64\nseed = 5\nsecond_order = true\n\
    [[sample.param]]\nname = \"height_m\"\nlo = 0.45\nhi = 0.85\n\
    [[sample.param]]\nname = \"sprung_mass_kg\"\nlo = 1392\nhi = 2088\n\
    [[sample.param]]\nname = \"anti_roll_front_nm_per_rad\"\nlo = 0\nhi = 30000\n\
    [sensitivity]\nmetrics = [\"peak_roll_deg\"]\nresamples = 200\n";

#[test]
fn second_order_indices_and_the_block_column_follow_salib() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(tmp.path(), "s2.toml", SECOND_ORDER);
    let out = tmp.path().join("s2");
    let (code, stdout, stderr) = sweep(&spec, &out, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("height_m × sprung_mass_kg"), "{stdout}");
    let both = salib(&out);
    let m = &both["peak_roll_deg"];
    close(&m["salib"]["S1"], &m["ours"]["S1"], "S1");
    close(&m["salib"]["ST"], &m["ours"]["ST"], "ST");
    // Every pair once: D(D-1)/2 = 3 for D = 3, and each of SALib's upper-triangle cells.
    let pairs = m["ours"]["S2"].as_array().unwrap();
    assert_eq!(pairs.len(), 3, "{pairs:?}");
    let mut seen: Vec<(u64, u64)> =
        pairs.iter().map(|p| (p[0].as_u64().unwrap(), p[1].as_u64().unwrap())).collect();
    seen.sort();
    assert_eq!(seen, [(0, 1), (0, 2), (1, 2)]);
    for pair in pairs {
        let (j, k) = (pair[0].as_u64().unwrap() as usize, pair[1].as_u64().unwrap() as usize);
        let theirs = m["salib"]["S2"][j][k].as_f64().unwrap();
        assert!((theirs - pair[2].as_f64().unwrap()).abs() <= 1e-9, "S2[{j}][{k}]: {theirs} vs {pair}");
    }
    // The blocks, in SALib's order, per base point: A, AB_1..3, BA_1..3, B.
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    let blocks: Vec<String> = batches
        .iter()
        .flat_map(|b| {
            let a = b.column_by_name("sample_block").unwrap();
            let s = a.as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
            (0..s.len()).map(|i| s.value(i).to_string()).collect::<Vec<_>>()
        })
        .collect();
    assert_eq!(blocks.len(), 64 * 8);
    assert_eq!(&blocks[..8], ["A", "AB_1", "AB_2", "AB_3", "BA_1", "BA_2", "BA_3", "B"]);
}

#[test]
fn morris_screening_matches_salib_and_charts() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = write(
        tmp.path(),
        "m.toml",
        &SECOND_ORDER.replace("name = \"s2\"", "name = \"m\"").replace(
            "method = \"saltelli\"\nn = 64\nseed = 5\nsecond_order = true",
            "method = \"morris\"\nn = 20\nseed = 5\nlevels = 6",
        ),
    );
    let out = tmp.path().join("m");
    let (code, stdout, stderr) = sweep(&spec, &out, &[]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("Morris screening from 80 samples"), "{stdout}");
    let both = salib(&out);
    for k in ["mu_star", "sigma", "mu"] {
        close(&both["peak_roll_deg"]["salib"][k], &both["peak_roll_deg"]["ours"][k], k);
    }
    same_size(
        &both["peak_roll_deg"]["salib"]["mu_star_conf"],
        &both["peak_roll_deg"]["ours"]["mu_star_conf"],
        "mu_star_conf",
    );
    let png = tmp.path().join("m.png");
    let (code, _, stderr) = run(bin().args(["plot", "--kind", "sensitivity", "-o"]).arg(&png).arg(&out));
    assert_eq!(code, 0, "{stderr}");
    assert!(png.is_file());
}

#[test]
fn sampled_rows_are_the_same_at_any_thread_count_and_on_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"lhs\"\n[manoeuvre]\nkind = \"case2\"\n[sim]\nt_end_s = 3\n[sample]\nmethod = \"lhs\"\nn = 40\nseed = 9\n\
        [[sample.param]]\nname = \"speed_kmh\"\nlo = 40\nhi = 100\n\
        [[sample.param]]\nname = \"height_m\"\ndistribution = \"normal\"\nmean = 0.6\nsd = 0.1\nlo = 0.3\nhi = 0.9\n";
    let spec = write(tmp.path(), "lhs.toml", text);
    let one = tmp.path().join("one");
    assert_eq!(sweep(&spec, &one, &["--threads", "1", "--chunk-size", "7"]).0, 0);
    let two = tmp.path().join("two");
    assert_eq!(sweep(&spec, &two, &["--threads", "2", "--chunk-size", "7"]).0, 0);
    let sharded = tmp.path().join("sharded");
    for s in ["1/2", "0/2"] {
        assert_eq!(sweep(&spec, &sharded, &["--shard", s, "--chunk-size", "7"]).0, 0);
    }
    assert_eq!(run(bin().arg("merge").arg(&sharded)).0, 0);
    let bytes = |d: &Path| std::fs::read(d.join("runs.parquet")).unwrap();
    assert_eq!(bytes(&one), bytes(&two), "1 and 2 threads differ");
    assert_eq!(bytes(&one), bytes(&sharded), "shards merged differ from one process");
    // Stratified: each of the 40 speed strata holds one row.
    let (_, batches, _) = rollsweep::output::parquet::read_file(&one.join("runs.parquet")).unwrap();
    let speeds: Vec<f64> = batches
        .iter()
        .flat_map(|b| {
            let a = b.column_by_name("speed_kmh").unwrap();
            a.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().values().to_vec()
        })
        .collect();
    let mut strata: Vec<usize> = speeds.iter().map(|v| ((v - 40.0) / 60.0 * 40.0) as usize).collect();
    strata.sort();
    assert_eq!(strata, (0..40).collect::<Vec<_>>());
}

#[test]
fn failed_runs_refuse_the_indices_and_say_how_many() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"fail\"\n[manoeuvre]\nkind = \"case2\"\n[sim]\nintegrator = \"rk4\"\nt_end_s = 4\n\
        [sample]\nmethod = \"saltelli\"\nn = 4\n[[sample.param]]\nname = \"dt_s\"\nlo = 0.001\nhi = 0.09\n\
        [[sample.param]]\nname = \"height_m\"\nlo = 0.5\nhi = 0.6\n[sensitivity]\nmetrics = [\"peak_roll_deg\"]\n";
    let spec = write(tmp.path(), "fail.toml", text);
    let out = tmp.path().join("fail");
    let (code, _, stderr) = sweep(&spec, &out, &[]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("10 of 16 rows have no `peak_roll_deg`"), "{stderr}");
    assert!(stderr.contains("indices are not computed on a shortened sample"), "{stderr}");
    assert!(!out.join("sensitivity.parquet").exists());
    assert!(out.join("runs.parquet").exists(), "the runs computed are kept");
    // A failed row keeps the value it was to run with.
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    for column in ["dt_s", "height_m"] {
        let c = batches[0].column_by_name(column).unwrap();
        let c = c.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
        assert!((0..c.len()).all(|i| c.value(i) > 0.0), "{column}: {c:?}");
    }
}

#[test]
fn censored_searches_count_at_the_bound_and_are_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"cens\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6\n[sim]\nt_end_s = 6\n\
        [threshold]\naxis = \"speed_kmh\"\nrange = [40, 90]\ntolerance = 1\ncriterion = \"rollover\"\nscan_points = 6\n\
        [sample]\nmethod = \"saltelli\"\nn = 8\nseed = 1\n[[sample.param]]\nname = \"height_m\"\nlo = 0.3\nhi = 1.0\n";
    let spec = write(tmp.path(), "cens.toml", text);
    let out = tmp.path().join("cens");
    assert_eq!(sweep(&spec, &out, &[]).0, 0);
    let (code, stdout, stderr) =
        run(bin().arg("sensitivity").arg(&out).args(["--metric", "value", "--json"]));
    assert_eq!(code, 0, "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let censored = j["rows"][0]["censored"].as_u64().unwrap();
    assert!(censored > 0 && censored < 24, "{stdout}");
    let (_, table, _) = run(bin().arg("sensitivity").arg(&out).args(["--metric", "value"]));
    assert!(table.contains(&format!("censored: {censored} of 24 searches")), "{table}");
    let both = salib(&out);
    close(&both["value"]["salib"]["S1"], &both["value"]["ours"]["S1"], "S1 of the censored threshold");
    close(&both["value"]["salib"]["ST"], &both["value"]["ours"]["ST"], "ST of the censored threshold");
}

#[test]
fn a_bad_sample_lists_every_problem_with_its_key() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"bad\"\n[manoeuvre]\nkind = \"case1\"\n[sample]\nmethod = \"saltelli\"\nn = 1000\nlevels = 4\n\
        [[sample.param]]\nname = \"height_m\"\nlo = 0.5\nhi = 20\n\
        [[sample.param]]\nname = \"sprung_mass_kg\"\ndistribution = \"normal\"\nmean = 1700\nsd = 100\n\
        [[sample.param]]\nname = \"vehicle\"\nlo = 0\nhi = 1\n\
        [[sample.param]]\nname = \"height_m\"\nlo = 0.5\nhi = 0.6\n\
        [sensitivity]\nmetrics = [\"peak_roll\"]\nconfidence = 1.5\n";
    let spec = write(tmp.path(), "bad.toml", text);
    // A good one first: plan --json states the design.
    let good = write(tmp.path(), "good.toml", SECOND_ORDER);
    let (code, stdout, _) = run(bin().args(["plan", "--json"]).arg(&good));
    assert_eq!(code, 0);
    let plan: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(plan["total"], 64 * 8);
    assert_eq!(plan["grids"][0]["sample"]["design"]["method"], "saltelli");
    assert_eq!(plan["grids"][0]["sample"]["params"][2]["param"], "anti_roll_front_nm_per_rad");
    let (code, _, stderr) = run(bin().arg("plan").arg(&spec));
    assert_eq!(code, 1);
    for want in [
        "`sample.n`: 1000 is not allowed for method saltelli: allowed is a power of 2",
        "`sample.levels`: does not apply to method saltelli",
        "`sample.param[0].hi`: 20 is out of range for `height_m`",
        "`sample.param[1].lo`: an unbounded lo for `sprung_mass_kg`",
        "`sample.param[2].name`: `vehicle` is categorical",
        "`sample.param[3].name`: `height_m` is already sampled by param 0",
        "`sensitivity.metrics[0]`: `peak_roll` is not a metric of this sweep",
        "`sensitivity.confidence`: 1.5 is out of range",
    ] {
        assert!(stderr.contains(want), "missing {want:?} in:\n{stderr}");
    }
}

#[test]
fn a_row_that_cannot_resolve_keeps_its_sampled_inputs() {
    // With 0.1–0.2 of the tyres' grip the car never reaches 0.3 g, so the fishhook's
    // 6.5 δ_0.3g cannot be resolved: every row fails, each with the h it was given.
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"grip\"\n[manoeuvre]\nkind = \"fishhook\"\n[sample]\nmethod = \"random\"\nn = 3\n\
        [[sample.param]]\nname = \"friction_scale\"\nlo = 0.1\nhi = 0.2\n\
        [[sample.param]]\nname = \"height_m\"\nlo = 0.5\nhi = 0.6\n";
    let spec = write(tmp.path(), "grip.toml", text);
    let out = tmp.path().join("grip");
    assert_eq!(sweep(&spec, &out, &[]).0, 3);
    let (_, batches, _) = rollsweep::output::parquet::read_file(&out.join("runs.parquet")).unwrap();
    let b = &batches[0];
    let status = b.column_by_name("status").unwrap();
    let status = status.as_any().downcast_ref::<arrow_array::StringArray>().unwrap();
    let h = b.column_by_name("height_m").unwrap();
    let h = h.as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
    for i in 0..3 {
        assert_eq!(status.value(i), "failed");
        assert!((0.5..=0.6).contains(&h.value(i)), "row {i}: h = {}", h.value(i));
    }
}
