//! The README and the guide show what some commands print, verbatim; these tests run the
//! commands and compare, so the documentation cannot drift from the program. They also
//! hold every link to a file and heading, every TOML, Python and shell block to what
//! rollsweep and Python accept, the README to its size, and the text to having no issue
//! numbers or dates.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The markdown files under `dir` (not recursive), sorted.
fn markdown_in(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    files
}

/// The user's documentation: the README, then the guide's chapters and the design notes.
fn user_docs() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md")];
    files.extend(markdown_in(&root().join("docs/guide")));
    files.extend(markdown_in(&root().join("docs/design")));
    files
}

/// Every markdown file a link can start from: the user's documentation, the changelog,
/// the reference, the model and the architecture.
fn all_docs() -> Vec<PathBuf> {
    let mut files = user_docs();
    files.push(root().join("CHANGELOG.md"));
    files.extend(markdown_in(&root().join("docs")));
    files.extend(markdown_in(&root().join("docs/reference")));
    files
}

/// The user's documentation, one text (files joined by blank lines).
fn readme_text() -> String {
    user_docs().iter().map(|p| std::fs::read_to_string(p).unwrap()).collect::<Vec<_>>().join("\n\n")
}

/// The README's fenced code blocks.
fn readme_blocks() -> Vec<Vec<String>> {
    fenced_blocks().into_iter().map(|(_, b)| b).collect()
}

/// The README's fenced code blocks with their language tags.
fn fenced_blocks() -> Vec<(String, Vec<String>)> {
    user_docs().iter().flat_map(|p| blocks_of(&std::fs::read_to_string(p).unwrap())).collect()
}

/// The fenced code blocks of one markdown text, with their language tags.
fn blocks_of(text: &str) -> Vec<(String, Vec<String>)> {
    let mut blocks = Vec::new();
    let mut current: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        if let Some(lang) = line.strip_prefix("```") {
            match current.take() {
                Some(block) => blocks.push(block),
                None => current = Some((lang.trim().to_string(), Vec::new())),
            }
        } else if let Some((_, block)) = current.as_mut() {
            block.push(line.to_string());
        }
    }
    blocks
}

/// Runs `rollsweep args` and checks the README block that starts like its output: every
/// line shown is printed, and, unless the block elides lines with `...`, every line
/// printed is shown.
fn shown_in_readme(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap();
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    compare_with_readme(args, &String::from_utf8(out.stdout).unwrap());
}

/// As [`shown_in_readme`], for a command that fails and says why on stderr.
fn error_shown_in_readme(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap();
    assert!(!out.status.success(), "{args:?} should fail");
    compare_with_readme(args, &String::from_utf8(out.stderr).unwrap());
}

fn compare_with_readme(args: &[&str], output: &str) {
    let printed: Vec<String> = output.lines().map(str::to_string).collect();
    let first = &printed[0];
    let blocks = readme_blocks();
    let block = blocks
        .iter()
        .find(|b| b.first() == Some(first))
        .unwrap_or_else(|| panic!("no README block starts with the output of {args:?}:\n{first}"));
    for line in block.iter().filter(|l| l.trim() != "...") {
        assert!(
            printed.contains(line),
            "README shows a line `rollsweep {}` does not print:\n{line}",
            args.join(" ")
        );
    }
    if !block.iter().any(|l| l.trim() == "...") {
        for line in &printed {
            assert!(
                block.contains(line),
                "`rollsweep {}` prints a line the README lacks:\n{line}",
                args.join(" ")
            );
        }
    }
}

#[test]
fn the_tyre_table_is_the_one_the_guide_shows() {
    shown_in_readme(&["tyre", "sweeps/tyres/MagicFormula61_Parameters.tir", "--fz-n", "2000,4000,6752,9000"]);
    shown_in_readme(&["tyre", "sweeps/tyres/mf_185_80R14.tir", "--fz-n", "1000,2000,3800,6000"]);
}

#[test]
fn the_handling_table_is_the_one_the_readme_shows() {
    shown_in_readme(&["handling", "--vehicle", "all"]);
}

#[test]
fn the_delta03g_table_is_the_one_the_readme_shows() {
    shown_in_readme(&["delta03g", "--vehicle", "all"]);
}

#[test]
fn the_rollover_report_is_the_one_the_readme_shows() {
    shown_in_readme(&["rollover-test", "--vehicle", "paper_sedan"]);
}

#[test]
fn the_braking_in_a_turn_threshold_is_the_one_the_guide_shows() {
    shown_in_readme(&[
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
        "0.01",
    ]);
}

#[test]
fn the_validation_example_is_what_plan_prints() {
    error_shown_in_readme(&["plan", "tests/fixtures/typos.toml"]);
}

/// Every TOML snippet of the README is a complete, valid sweep spec (or vehicle file):
/// a user can paste it into a file and run it.
#[test]
fn every_toml_snippet_in_the_readme_is_valid() {
    let tmp = tempfile::tempdir().unwrap();
    let toml_blocks: Vec<Vec<String>> =
        fenced_blocks().into_iter().filter(|(lang, _)| lang == "toml").map(|(_, b)| b).collect();
    assert!(toml_blocks.len() >= 4, "the README's TOML snippets were not found");
    // The snippets name the shipped tyre files as a file in `sweeps/` would.
    std::fs::create_dir(tmp.path().join("tyres")).unwrap();
    for e in std::fs::read_dir("sweeps/tyres").unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, tmp.path().join("tyres").join(p.file_name().unwrap())).unwrap();
    }
    for (i, block) in toml_blocks.iter().enumerate() {
        let text = block.join("\n") + "\n";
        let path = tmp.path().join(format!("snippet{i}.toml"));
        std::fs::write(&path, &text).unwrap();
        let is_spec = block.iter().any(|l| l.starts_with("name ="));
        if is_spec {
            if let Err(e) = rollsweep::sweep::load(&path, rollsweep::sweep::plan::DEFAULT_MAX_RUNS) {
                panic!("README TOML snippet {i} is not a valid spec:\n{text}\n{e}");
            }
        } else {
            assert!(
                block.iter().any(|l| l.starts_with("base =")),
                "snippet {i} is neither a spec nor a vehicle file:\n{text}"
            );
            if let Err(e) = rollsweep::scenario::vehicles::read_file(&path) {
                panic!("README TOML snippet {i} is not a valid vehicle file:\n{text}\n{e}");
            }
        }
    }
}

/// The README's markdown table whose header row starts with `header`: the header's
/// cells, then each row's cells (trimmed), without the separator row.
fn markdown_table(header: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = readme_text();
    let cells = |l: &str| -> Vec<String> {
        l.trim().trim_matches('|').split('|').map(|c| c.trim().to_string()).collect()
    };
    let mut lines = text.lines().skip_while(|l| !l.starts_with(header));
    let head = cells(lines.next().unwrap_or_else(|| panic!("no README table starts with {header}")));
    let rows = lines.skip(1).take_while(|l| l.starts_with('|')).map(cells).collect();
    (head, rows)
}

/// Runs a shipped sweep into a fresh directory and returns its `table` (`runs`, `thresholds`).
fn shipped_sweep(name: &str, table: &str) -> (tempfile::TempDir, arrow_array::RecordBatch) {
    let dir = tempfile::tempdir().unwrap();
    let spec = format!("{}/sweeps/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["sweep", &spec, "--out", dir.path().to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let (schema, batches, _) =
        rollsweep::output::parquet::read_file(&dir.path().join(format!("{table}.parquet"))).unwrap();
    let batch = arrow_select::concat::concat_batches(&schema, &batches).unwrap();
    (dir, batch)
}

fn text_col<'a>(b: &'a arrow_array::RecordBatch, name: &str) -> &'a arrow_array::StringArray {
    b.column_by_name(name).unwrap_or_else(|| panic!("no column {name}")).as_any().downcast_ref().unwrap()
}

fn num_col<'a>(b: &'a arrow_array::RecordBatch, name: &str) -> &'a arrow_array::Float64Array {
    b.column_by_name(name).unwrap_or_else(|| panic!("no column {name}")).as_any().downcast_ref().unwrap()
}

/// A threshold as the README's envelope tables print it: the critical speed to 0.1 km/h,
/// `—` where not reached, `≤ LO` where met already at the range's start (`below_range`,
/// the bound in the bracket's upper end).
fn critical_cell(b: &arrow_array::RecordBatch, row: usize) -> String {
    match text_col(b, "status").value(row) {
        "not_reached" => "—".into(),
        "below_range" => format!("≤ {}", num_col(b, "bracket_hi_speed_kmh").value(row)),
        "found" => format!("{:.1}", num_col(b, "threshold_speed_kmh").value(row)),
        other => panic!("row {row}: status {other}"),
    }
}

/// The row of `b` whose `key` columns hold these texts and whose numeric column `x` is `value`.
fn find_row(b: &arrow_array::RecordBatch, key: &[(&str, &str)], x: &str, value: f64) -> usize {
    (0..b.num_rows())
        .find(|&i| {
            key.iter().all(|(c, v)| text_col(b, c).value(i) == *v)
                && (num_col(b, x).value(i) - value).abs() < 1e-9
        })
        .unwrap_or_else(|| panic!("no row with {key:?} and {x} = {value}"))
}

/// A header cell's number: `h = 0.70` → 0.70, `3°` → 3, `1.10 m` → 1.10.
fn header_number(cell: &str) -> f64 {
    let digits: String = cell.chars().filter(|c| c.is_ascii_digit() || *c == '.').collect();
    digits.parse().unwrap_or_else(|_| panic!("header cell {cell}"))
}

#[test]
fn the_envelope_table_is_what_the_shipped_sweep_finds() {
    let (_dir, b) = shipped_sweep("envelope_speed_height", "thresholds");
    let (head, rows) = markdown_table("| case | kinematics | h = ");
    assert_eq!(rows.len(), 6);
    for row in rows {
        let case = format!("case{}", row[0]);
        for (cell, h) in row[2..].iter().zip(&head[2..]) {
            let i =
                find_row(&b, &[("manoeuvre", &case), ("kinematics", &row[1])], "height_m", header_number(h));
            assert_eq!(*cell, critical_cell(&b, i), "{case}, {} kinematics, h = {h}", row[1]);
        }
    }
}

#[test]
fn the_vehicle_envelope_table_is_what_the_shipped_sweep_finds() {
    let (_dir, b) = shipped_sweep("vehicles_envelope", "thresholds");
    let (head, rows) = markdown_table("| vehicle | 2° |");
    assert_eq!(rows.len(), 4);
    for row in rows {
        for (cell, a) in row[1..].iter().zip(&head[1..]) {
            let i = find_row(&b, &[("vehicle", &row[0])], "amplitude_deg", header_number(a));
            assert_eq!(*cell, critical_cell(&b, i), "{} at {a}", row[0]);
        }
    }
}

#[test]
fn the_results_against_the_paper_are_what_the_shipped_sweeps_give() {
    let (head, rows) = markdown_table("| case | quantity | 60 |");
    let ours: Vec<&Vec<String>> = rows.iter().filter(|r| r[1].ends_with(", rollsweep")).collect();
    assert_eq!(ours.len(), 6, "{rows:?}");
    for case in ["1", "2", "3"] {
        let (_dir, b) = shipped_sweep(&format!("paper_case{case}"), "runs");
        for row in ours.iter().filter(|r| r[0] == case) {
            let (column, decimals) = match row[1].trim_end_matches(", rollsweep") {
                "peak roll (deg)" => ("peak_roll_deg", 2),
                "peak RI" => ("peak_ri", 3),
                "peak a_y (g)" => ("peak_ay_g", 3),
                other => panic!("quantity {other}"),
            };
            for (cell, v) in row[2..].iter().zip(&head[2..]) {
                let i = find_row(&b, &[("grid", "speed")], "speed_kmh", header_number(v));
                let value = num_col(&b, column).value(i);
                assert_eq!(*cell, format!("{value:.decimals$}"), "case {case}, {column} at {v} km/h");
            }
        }
    }
}

#[test]
fn the_lane_change_report_is_the_one_the_readme_shows() {
    shown_in_readme(&["lane-change", "--standard", "iso3888-2"]);
}

/// The README's table of highest passing ISO 3888 speeds, row by row, with what failed.
#[test]
fn the_lane_change_table_is_what_lane_change_finds() {
    let text = readme_text();
    let header = "| vehicle | ISO 3888-1 | fails by | ISO 3888-2 | fails by |";
    let rows: Vec<&str> =
        text.lines().skip_while(|l| *l != header).skip(2).take_while(|l| l.starts_with('|')).collect();
    assert_eq!(rows.len(), 4, "the README's lane-change table was not found");
    for row in rows {
        let cells: Vec<&str> = row.trim_matches('|').split('|').map(str::trim).collect();
        for (k, standard) in ["iso3888-1", "iso3888-2"].iter().enumerate() {
            let out = Command::new(env!("CARGO_BIN_EXE_rollsweep"))
                .args(["lane-change", "--standard", standard, "--vehicle", cells[0], "--json"])
                .output()
                .unwrap();
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let speed = format!("{:.1} km/h", v["highest_passing_kmh"].as_f64().unwrap());
            let failing = &v["failing"];
            let why = if failing["rollover"] == true {
                "rollover".to_string()
            } else {
                let s = &failing["strikes"][0];
                format!("gate {} {}", s["gate"], if s["left"] == true { "left" } else { "right" })
            };
            assert_eq!(
                (cells[1 + 2 * k], cells[2 + 2 * k]),
                (speed.as_str(), why.as_str()),
                "{} on {standard}",
                cells[0]
            );
        }
    }
}

/// The Performance section's count of one run's steps and evaluations, and the share of
/// evaluations in trial steps not kept that it states, are the simulator's.
#[test]
fn the_step_counts_in_the_performance_section_are_the_simulators() {
    let readme = readme_text();
    let claim =
        "`rollsweep sim --case 2\n--amplitude-deg 5` at 60 km/h: 269 steps, 1 742 evaluations, 7.2 %)";
    assert!(readme.contains(claim), "the README's claim moved");
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["sim", "--case", "2", "--amplitude-deg", "5", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (steps, evals) = (v["steps"].as_u64().unwrap(), v["rhs_evals"].as_u64().unwrap());
    assert_eq!((steps, evals), (269, 1742));
    // Six evaluations per accepted step, two at the start; the rest are trials not kept.
    let rejected_share = (evals - 6 * steps - 2) as f64 / evals as f64;
    assert!((0.0715..0.0725).contains(&rejected_share), "{rejected_share}");
}

/// docs/reference/ is generated from the code (`rollsweep reference`); a page that differs
/// from what the code now generates has drifted.
#[test]
fn the_reference_pages_are_what_the_code_generates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference");
    let stale = rollsweep::cli::reference::stale(&dir);
    assert!(
        stale.is_empty(),
        "docs/reference/ pages {stale:?} differ from the code: regenerate with `cargo run --release -- reference`"
    );
}

/// A heading's anchor as GitHub makes it: lower case, punctuation dropped, spaces as `-`.
fn anchor_of(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a markdown text's headings (outside code blocks), duplicates numbered.
fn anchors(text: &str) -> Vec<String> {
    let (mut out, mut seen, mut fenced) = (Vec::<String>::new(), Vec::<String>::new(), false);
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        } else if !fenced && line.starts_with('#') {
            let base = anchor_of(line.trim_start_matches('#'));
            let n = seen.iter().filter(|a| **a == base).count();
            out.push(if n == 0 { base.clone() } else { format!("{base}-{n}") });
            seen.push(base);
        }
    }
    out
}

/// The targets of a markdown text's inline links and images, outside code blocks.
fn link_targets(text: &str) -> Vec<String> {
    let mut fenced = false;
    let mut targets = Vec::new();
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || line.starts_with("    ") {
            continue;
        }
        for part in line.split("](").skip(1) {
            if let Some(end) = part.find(')') {
                targets.push(part[..end].to_string());
            }
        }
    }
    targets
}

#[test]
fn every_relative_link_resolves_to_a_file_and_every_anchor_to_a_heading() {
    let mut broken = Vec::new();
    for file in all_docs() {
        let text = std::fs::read_to_string(&file).unwrap();
        for target in link_targets(&text) {
            if target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            let (path, anchor) = target.split_once('#').unwrap_or((&target, ""));
            let resolved = if path.is_empty() { file.clone() } else { file.parent().unwrap().join(path) };
            if !resolved.exists() {
                broken.push(format!("{}: {target}: no such file", file.display()));
            } else if !anchor.is_empty() {
                let heads = anchors(&std::fs::read_to_string(&resolved).unwrap());
                if !heads.iter().any(|h| h == anchor) {
                    broken.push(format!("{}: {target}: no such heading", file.display()));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_anchor_rule_is_githubs() {
    assert_eq!(anchor_of(" `rollsweep sim`: one run"), "rollsweep-sim-one-run");
    assert_eq!(anchor_of("Lane changes (ISO 3888)"), "lane-changes-iso-3888");
    assert_eq!(anchors("# A\n```\n# not a heading\n```\n## A\n"), ["a", "a-1"]);
}

#[test]
fn the_readme_is_short() {
    let bytes = std::fs::metadata(root().join("README.md")).unwrap().len();
    assert!(bytes <= 15_000, "README.md is {bytes} bytes: move detail into docs/guide/");
}

/// Where `text` names an issue number (`issue 15`, `#15`) or a date (`2026-12-16`).
fn history_in(text: &str) -> Vec<String> {
    let words: Vec<&str> = text.split(|c: char| c.is_whitespace() || c == '(' || c == ',').collect();
    let number = |w: &str| {
        !w.is_empty() && w.trim_end_matches([')', '.', ':', ';']).chars().all(|c| c.is_ascii_digit())
    };
    let mut found = Vec::new();
    for (i, w) in words.iter().enumerate() {
        let w_lower = w.to_lowercase();
        let issue =
            (w_lower == "issue" || w_lower == "issues") && words.get(i + 1).is_some_and(|n| number(n));
        let hash = w.strip_prefix('#').is_some_and(|n| number(n) && !n.is_empty());
        let date = w.len() >= 10 && {
            let b = w.as_bytes();
            b[..4].iter().all(u8::is_ascii_digit)
                && b[4] == b'-'
                && b[7] == b'-'
                && b[5..7].iter().all(u8::is_ascii_digit)
        };
        if issue || hash || date {
            found.push(words[i.saturating_sub(3)..(i + 2).min(words.len())].join(" "));
        }
    }
    found
}

#[test]
fn no_user_document_names_an_issue_number_or_a_date() {
    assert_eq!(history_in("see issue 15, #3 and 2026-12-16").len(), 3);
    assert!(history_in("ISO 3888-2:2011, 12 Hz, 4 kN, issues of the day, #define").is_empty());
    for file in user_docs() {
        let found = history_in(&std::fs::read_to_string(&file).unwrap());
        assert!(found.is_empty(), "{}: {found:?}", file.display());
    }
}

/// The shell lines of the documentation's `sh` blocks that call rollsweep, as argv
/// (continuations joined, comments dropped, placeholders filled).
fn documented_commands() -> Vec<Vec<String>> {
    let placeholders = [("SPEC", "sweeps/paper_case1.toml"), ("DIR", "results/x"), ("K/N", "0/2")];
    let mut commands = Vec::new();
    for (lang, block) in fenced_blocks() {
        if lang != "sh" {
            continue;
        }
        for line in block.join("\n").replace("\\\n", " ").lines() {
            // A comment, and a redirection of the output to a file, are the shell's.
            let line = line.split(" #").next().unwrap().split(" > ").next().unwrap().trim();
            let args = match (line.strip_prefix("rollsweep "), line.split_once("cargo run --release -- ")) {
                (Some(rest), _) => rest,
                (None, Some((_, rest))) => rest,
                _ => continue,
            };
            let argv = args
                .split_whitespace()
                .map(|w| placeholders.iter().find(|(p, _)| *p == w).map_or(w, |(_, v)| *v).to_string())
                .collect();
            commands.push(argv);
        }
    }
    commands
}

#[test]
fn every_documented_command_is_one_rollsweep_accepts() {
    use clap::Parser;
    let commands = documented_commands();
    assert!(commands.len() >= 20, "only {} documented commands were found", commands.len());
    for argv in commands {
        let parsed = rollsweep::cli::args::Cli::try_parse_from(
            std::iter::once("rollsweep".to_string()).chain(argv.clone()),
        );
        if let Err(e) = parsed {
            panic!("documented command `rollsweep {}` does not parse:\n{e}", argv.join(" "));
        }
    }
}

#[test]
fn every_python_block_is_valid_python() {
    let blocks: Vec<String> =
        fenced_blocks().into_iter().filter(|(lang, _)| lang == "python").map(|(_, b)| b.join("\n")).collect();
    assert!(blocks.len() >= 3, "only {} Python blocks were found", blocks.len());
    for block in blocks {
        let out = Command::new("python3")
            .args(["-c", "import ast, sys; ast.parse(sys.stdin.read())"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .and_then(|mut child| {
                use std::io::Write;
                child.stdin.take().unwrap().write_all(block.as_bytes())?;
                child.wait_with_output()
            })
            .expect("python3 runs");
        assert!(out.status.success(), "not valid Python:\n{block}\n{}", String::from_utf8_lossy(&out.stderr));
    }
}

/// The user's documentation with every run of whitespace made one space, so that a claim
/// can be found whatever the line breaks.
fn flat_text() -> String {
    readme_text().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The indices `rollsweep sensitivity` writes for a shipped sampled sweep, as
/// (metric, parameter) → (s1, s1_conf, st, censored, censored below the range).
fn shipped_indices(name: &str, table: &str) -> std::collections::HashMap<(String, String), [f64; 5]> {
    let (dir, _) = shipped_sweep(name, table);
    let out =
        Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(["sensitivity"]).arg(dir.path()).output().unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let (schema, batches, _) =
        rollsweep::output::parquet::read_file(&dir.path().join("sensitivity.parquet")).unwrap();
    let b = arrow_select::concat::concat_batches(&schema, &batches).unwrap();
    let count = |c: &str| -> arrow_array::UInt64Array {
        b.column_by_name(c).unwrap().as_any().downcast_ref::<arrow_array::UInt64Array>().unwrap().clone()
    };
    let (censored, below) = (count("censored"), count("censored_below_range"));
    let second: &arrow_array::StringArray =
        b.column_by_name("parameter_2").unwrap().as_any().downcast_ref().unwrap();
    use arrow_array::Array;
    (0..b.num_rows())
        .filter(|&i| second.is_null(i))
        .map(|i| {
            let key =
                (text_col(&b, "metric").value(i).to_string(), text_col(&b, "parameter").value(i).to_string());
            let v = [num_col(&b, "s1").value(i), num_col(&b, "s1_conf").value(i), num_col(&b, "st").value(i)];
            (key, [v[0], v[1], v[2], censored.value(i) as f64, below.value(i) as f64])
        })
        .collect()
}

/// The guide's findings of the two shipped sensitivity studies, each as the text prints
/// it, from the indices the shipped sweeps give.
#[test]
fn the_sensitivity_findings_the_guide_states_are_the_shipped_sweeps() {
    let text = flat_text();
    let roll = shipped_indices("sensitivity_case3", "runs");
    let speed = shipped_indices("sensitivity_critical_speed", "thresholds");
    let at = |m: &std::collections::HashMap<(String, String), [f64; 5]>, metric: &str, p: &str| {
        m[&(metric.to_string(), p.to_string())]
    };
    let h_roll = at(&roll, "peak_roll_deg", "height_m");
    let h_ri = at(&roll, "peak_ri", "height_m");
    let h_speed = at(&speed, "value", "height_m");
    let claims = [
        format!("(S1 {:.2} ± {:.2})", h_roll[0], h_roll[1]),
        format!("(S1 {:.2})", h_ri[0]),
        format!("(S1 {:.2} ± {:.2}; ST {:.2})", h_speed[0], h_speed[1], h_speed[2]),
        format!("friction scale (ST {:.2})", at(&speed, "value", "friction_scale")[2]),
        format!("the front bar (ST {:.2})", at(&speed, "value", "anti_roll_front_nm_per_rad")[2]),
        format!("It explains {:.2} of peak roll", at(&roll, "peak_roll_deg", "sprung_mass_kg")[0]),
        format!("{} of the 5 120 searches are censored", h_speed[3]),
        format!("{} Vanagon samples do not tip below 130 km/h", h_speed[3] - h_speed[4]),
        format!("and {} tip already at 30 km/h", h_speed[4]),
    ];
    for claim in &claims {
        assert!(
            text.contains(claim.as_str()),
            "the guide does not say what the shipped sweeps give: {claim}"
        );
    }
    // Under 0.01 of peak RI for the mass; 0.06–0.09 of peak roll and about 0.01 of peak RI
    // for the springs and the bar; about 0.01 of the critical speed for the springs; the
    // dampers below 0.01 everywhere.
    assert!(at(&roll, "peak_ri", "sprung_mass_kg")[2] < 0.01);
    for p in ["spring_front_n_per_m", "spring_rear_n_per_m", "anti_roll_front_nm_per_rad"] {
        let st = at(&roll, "peak_roll_deg", p)[2];
        assert!((0.055..0.095).contains(&st), "{p}: ST of peak roll {st}");
        assert!(format!("{:.2}", at(&roll, "peak_ri", p)[2]) == "0.01", "{p}: ST of peak RI");
    }
    for p in ["spring_front_n_per_m", "spring_rear_n_per_m"] {
        assert_eq!(format!("{:.2}", at(&speed, "value", p)[2]), "0.01", "{p}: ST of the critical speed");
    }
    for m in [&roll, &speed] {
        for ((metric, p), v) in m.iter().filter(|((_, p), _)| p.starts_with("damper")) {
            assert!(v[2] < 0.01, "{p} on {metric}: ST {}", v[2]);
        }
    }
}

/// The guide's friction findings for ISO 3888-2: the friction from which each tall
/// vehicle rolls over before it strikes a cone, and the Vanagon's fall in passing speed.
#[test]
fn the_friction_findings_the_guide_states_are_the_shipped_sweep() {
    use arrow_array::Array;
    let (_dir, b) = shipped_sweep("lane_change_friction", "thresholds");
    let rolled = b.column_by_name("rollover_time_s_at_threshold").unwrap();
    let row = |vehicle: &str, friction: f64| {
        (0..b.num_rows())
            .find(|&i| {
                text_col(&b, "vehicle").value(i) == vehicle
                    && (num_col(&b, "friction_scale").value(i) - friction).abs() < 1e-9
            })
            .unwrap_or_else(|| panic!("no row for {vehicle} at {friction}"))
    };
    let onset = |vehicle: &str| {
        let frictions = [0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5];
        let first = frictions.iter().position(|f| !rolled.is_null(row(vehicle, *f)));
        // From the onset on, every friction rolls over; below it none does.
        if let Some(k) = first {
            assert!(frictions[k..].iter().all(|f| !rolled.is_null(row(vehicle, *f))), "{vehicle}");
        }
        first.map(|k| frictions[k])
    };
    assert_eq!(onset("paper_sedan"), None);
    let text = flat_text();
    let claim = format!(
        "from friction {:.1} the VW Vanagon, from {:.1} the BMW 320i and at {:.1} the Ford Escort roll over before any cone is struck",
        onset("vw_vanagon").unwrap(),
        onset("bmw_320i").unwrap(),
        onset("ford_escort").unwrap()
    );
    assert!(text.contains(&claim), "the guide does not say: {claim}");
    let passing = |f| num_col(&b, "bracket_lo_speed_kmh").value(row("vw_vanagon", f));
    let claim = format!("(Vanagon {:.1} km/h at 1.1, {:.1} km/h at 1.5", passing(1.1), passing(1.5));
    assert!(text.contains(&claim), "the guide does not say: {claim}");
}

/// The guide's table of the paper car's static measures against h, to its printed digits.
#[test]
fn the_static_measures_table_is_what_the_model_gives() {
    let (head, rows) = markdown_table("| h (m) | h_cg (m) | SSF |");
    assert_eq!(head.len(), 6);
    assert_eq!(rows.len(), 4, "the guide's static-measures table was not found");
    for row in rows {
        let h: f64 = row[0].parse().unwrap();
        let p = rollsweep::model::params::VehicleParams { height_m: h, ..Default::default() };
        let s = rollsweep::model::steady::static_measures(&p);
        let printed = [
            format!("{h:.2}"),
            format!("{:.3}", s.h_cg_m),
            format!("{:.3}", s.ssf),
            format!("{:.3}", s.static_rollover_threshold_g),
            format!("{:.3}", s.friction_limit_g),
            (if s.tips_before_sliding { "tips" } else { "slides" }).to_string(),
        ];
        assert_eq!(row, printed, "h = {h} m");
    }
}

/// The guide's table of the vehicle library is what `rollsweep vehicles --json` gives, to
/// its printed digits.
#[test]
fn the_vehicle_table_is_what_rollsweep_vehicles_gives() {
    let out = Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(["vehicles", "--json"]).output().unwrap();
    let library: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let (_, rows) = markdown_table("| vehicle | mass (kg) | track f/r (m) |");
    assert_eq!(rows.len(), library.len(), "one row per library vehicle");
    for (row, v) in rows.iter().zip(&library) {
        let f = |key: &str| v[key].as_f64().unwrap();
        let name = v["name"].as_str().unwrap();
        assert!(row[0].starts_with(&format!("`{name}`")), "{} against {name}", row[0]);
        let printed = [
            format!("{:.0}", f("mass_kg")),
            format!("{:.3} / {:.3}", f("track_front_m"), f("track_rear_m")),
            format!("{:.3}", f("h_cg_m")),
            format!("{:.3}", f("ssf")),
            format!("{:.3}", f("static_rollover_threshold_g")),
            format!("{:.3}", f("friction_limit_g")),
            (if v["tips_before_sliding"] == true { "tips" } else { "slides" }).to_string(),
            format!("{:.2}", f("delta_03g_deg")),
        ];
        assert_eq!(row[1..9], printed, "{name}");
    }
}

/// python/rollsweep/__init__.pyi is generated from the CLI's definitions and the registry
/// (`rollsweep stubs`); a stub that differs has drifted. It is also valid Python.
#[test]
fn the_python_stubs_are_what_the_code_generates() {
    let path = root().join("python/rollsweep/__init__.pyi");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text == rollsweep::cli::stubs::pyi(),
        "python/rollsweep/__init__.pyi differs from the code: regenerate with `cargo run --release -- stubs`"
    );
    let out = Command::new("python3")
        .args(["-c", "import ast, sys; ast.parse(open(sys.argv[1]).read())"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}
