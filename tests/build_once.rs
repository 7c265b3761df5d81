//! Guards "build once": after `cargo build --release`, `cargo test --release` must compile
//! only the project's own targets and the crates that exist only for tests. That holds
//! when no test-only dependency turns on a feature of a crate the build shares with it
//! (Cargo's feature unification would otherwise build that crate, and everything above
//! it, a second time). The check compares the features Cargo resolves for every shared
//! crate with and without the dev-dependencies.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// (crate, version) → features, as `cargo tree` resolves them with `edges`.
fn features(edges: &str) -> BTreeMap<(String, String), BTreeSet<String>> {
    let out = Command::new(env!("CARGO"))
        .args(["tree", "--offline", "--prefix", "none", "--format", "{p} {f}", "--edges", edges])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo tree runs");
    assert!(out.status.success(), "cargo tree: {}", String::from_utf8_lossy(&out.stderr));
    let mut map: BTreeMap<(String, String), BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8_lossy(&out.stdout).lines() {
        let line = line.trim_end_matches(" (*)");
        let mut parts = line.split(' ');
        let (Some(name), Some(version)) = (parts.next(), parts.next()) else { continue };
        let rest: Vec<&str> = parts.collect();
        // `{p}` of the root crate adds its path in parentheses.
        let feats = rest.last().filter(|f| !f.starts_with('(')).copied().unwrap_or("");
        map.entry((name.to_string(), version.to_string()))
            .or_default()
            .extend(feats.split(',').filter(|f| !f.is_empty()).map(String::from));
    }
    map
}

#[test]
fn test_only_dependencies_change_no_feature_of_the_build() {
    let build = features("no-dev");
    let test = features("normal,build,dev");
    assert!(build.len() > 50, "cargo tree listed too little: {build:?}");
    let changed: Vec<String> = build
        .iter()
        .filter_map(|(k, f)| {
            let t = test.get(k)?;
            (t != f).then(|| format!("{} {}: + {:?}", k.0, k.1, t.difference(f).collect::<Vec<_>>()))
        })
        .collect();
    assert!(
        changed.is_empty(),
        "test-only dependencies turn on features the build lacks, so `cargo test` would rebuild \
         these crates and all above them; turn the features on in [dependencies]:\n  {}",
        changed.join("\n  ")
    );
}

/// The artifacts `cargo test --release --no-run` lists, each as (target name, fresh), with
/// `env` set (`None` removes the variable).
fn test_build(env: &[(&str, Option<String>)]) -> Vec<(String, bool)> {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.args(["test", "--release", "--no-run", "--offline", "--message-format=json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    for (k, v) in env {
        match v {
            Some(v) => cmd.env(k, v),
            None => cmd.env_remove(k),
        };
    }
    let out = cmd.output().expect("cargo test --no-run runs");
    assert!(out.status.success(), "cargo test --no-run: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact")
        .map(|m| (m["target"]["name"].as_str().unwrap_or("?").to_string(), m["fresh"] == true))
        .collect()
}

/// A second `cargo test --release` compiles nothing when only `CI` or `PATH` changed (an
/// activated virtual environment adds a `PATH` entry): build.rs reads neither, so it does
/// not rerun and mark the crate dirty.
#[test]
fn ci_or_one_more_path_entry_recompiles_nothing() {
    test_build(&[]); // whatever this test's own invocation left unbuilt
    let ci = match std::env::var("CI") {
        Ok(v) if v == "true" => None,
        _ => Some("true".to_string()),
    };
    let venv = std::env::temp_dir().join("rollsweep-build-once-venv/bin");
    let path = std::env::join_paths(
        std::iter::once(venv).chain(std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())),
    )
    .unwrap()
    .into_string()
    .unwrap();
    for (what, env) in [("CI changed", ("CI", ci)), ("one more PATH entry", ("PATH", Some(path)))] {
        let artifacts = test_build(&[env]);
        assert!(artifacts.len() > 50, "{what}: cargo listed too few artifacts: {artifacts:?}");
        let rebuilt: Vec<&str> =
            artifacts.iter().filter(|(_, fresh)| !fresh).map(|(n, _)| n.as_str()).collect();
        assert!(rebuilt.is_empty(), "{what}: `cargo test --release` compiled again: {rebuilt:?}");
    }
}
