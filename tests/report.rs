//! Guards `rollsweep report`: the page of a results directory holds the dataset's own
//! numbers, says what state the dataset is in, asks for nothing from the network, and
//! (where Chromium is installed, as CI installs it) renders every chart in a real browser.

use arrow_array::{Array, BooleanArray, Float64Array, StringArray};
use std::path::{Path, PathBuf};
use std::process::Command;

fn rollsweep(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rollsweep")).args(args).output().unwrap()
}

/// `spec` run into `dir/out` (its shard `shard`, if given); the results directory.
fn run(dir: &Path, spec: &str, shard: Option<&str>) -> PathBuf {
    let path = dir.join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let out = dir.join("out");
    let mut args = vec!["sweep", path.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"];
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    let o = rollsweep(&args);
    assert!(o.status.code().is_some_and(|c| c == 0 || c == 3), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The `data-value` of the summary row called `label`.
fn summary(page: &str, label: &str) -> String {
    let row = page.split("<tr>").find(|r| r.contains(&format!("<td>{label}</td>"))).unwrap();
    row.split("data-value=\"").nth(1).unwrap().split('"').next().unwrap().to_string()
}

fn table(dir: &Path, name: &str) -> arrow_array::RecordBatch {
    let (schema, batches, _) = rollsweep::output::parquet::read_file(&dir.join(name)).unwrap();
    arrow_select::concat::concat_batches(&schema, &batches).unwrap()
}

const TRACED: &str = "name = \"traced\"\ndescription = \"three speeds\"\nvehicle = \"vw_vanagon\"\n\
    [manoeuvre]\nkind = \"case3\"\namplitude_deg = 9\n[sim]\nt_end_s = 6\n[trace]\nenabled = true\nrate_hz = 50\n\
    [[axis]]\nparam = \"speed_kmh\"\nvalues = [40, 60, 80]\n";

#[test]
fn the_page_holds_the_datasets_numbers_its_charts_and_its_spec() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), TRACED, None);
    let page_path = rollsweep::report::write(&out, None).unwrap();
    assert_eq!(page_path.path, out.join("report.html"));
    assert_eq!(page_path.charts, 1, "the grid's time histories");
    let page = std::fs::read_to_string(&page_path.path).unwrap();
    let runs = table(&out, "runs.parquet");
    let rolled_over =
        runs.column_by_name("rollover").unwrap().as_any().downcast_ref::<BooleanArray>().unwrap();
    let rolled = (0..rolled_over.len()).filter(|&i| rolled_over.value(i)).count();
    assert_eq!(summary(&page, "items in the plan"), runs.num_rows().to_string());
    assert_eq!(summary(&page, "rolled over (runs)"), rolled.to_string());
    assert_eq!(summary(&page, "failed"), "0");
    assert!(rolled > 0 && rolled < 3, "the sweep has runs that roll over and one that does not");
    // The rows nearest to rollover: those that did not roll over, the largest peak |RI|
    // first, exactly the dataset's; the runs that rolled over are counted, not listed.
    let ri = runs.column_by_name("peak_ri").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    let kept = (0..ri.len()).filter(|&i| !rolled_over.value(i));
    let max = kept.map(|i| ri.value(i)).fold(f64::NEG_INFINITY, f64::max);
    let top = page.split("<table class=\"top\">").nth(1).unwrap().split("</table>").next().unwrap();
    assert!(top.contains(&format!("data-value=\"{max}\"")), "{max}");
    for i in (0..ri.len()).filter(|&i| rolled_over.value(i)) {
        assert!(!top.contains(&format!("data-value=\"{}\"", ri.value(i))), "run {i} rolled over: {top}");
    }
    let not_listed = if rolled == 1 {
        "1 run rolled over and is not listed"
    } else {
        "runs rolled over and are not listed"
    };
    assert!(page.contains(not_listed), "says why they are not listed");
    assert!(page.contains("three speeds") && page.contains("amplitude_deg = 9"), "description and spec");
    assert_eq!(page.matches("<figure class=\"chart\"").count(), 1);
    assert!(page.contains("<svg") && page.contains("class=\"read\""));
    assert_self_contained(&page);
}

/// No script, no request: the policy forbids both, and nothing asks.
fn assert_self_contained(page: &str) {
    assert!(page.contains("default-src 'none'"), "the content security policy");
    assert!(!page.contains("<script"), "no script");
    for attr in ["src=\"", "href=\"http", "url(", "@import"] {
        assert!(!page.contains(attr), "the page asks for a resource: {attr}");
    }
}

#[test]
fn thresholds_show_their_table_envelope_and_vehicles() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"th\"\n[manoeuvre]\nkind = \"case3\"\n[threshold]\naxis = \"speed_kmh\"\nrange = [40, 200]\n\
         tolerance = 1\ncriterion = \"rollover\"\n[[axis]]\nparam = \"vehicle\"\nvalues = [\"bmw_320i\", \"vw_vanagon\"]\n\
         [[axis]]\nparam = \"amplitude_deg\"\nvalues = [6, 9]\n",
        None,
    );
    let page = std::fs::read_to_string(rollsweep::report::write(&out, None).unwrap().path).unwrap();
    let t = table(&out, "thresholds.parquet");
    let first =
        t.column_by_name("threshold_speed_kmh").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    let thresholds = page.split("<table class=\"thresholds\">").nth(1).unwrap();
    assert!(thresholds.contains(&format!("data-value=\"{}\"", first.value(0))), "the first threshold");
    assert!(page.contains("Each line is the lowest value"), "the envelope and how to read it");
    let vehicles = page.split("<table class=\"vehicles\">").nth(1).unwrap().split("</table>").next().unwrap();
    assert!(vehicles.contains("bmw_320i") && vehicles.contains("vw_vanagon"));
    let ssf = t.column_by_name("ssf").unwrap().as_any().downcast_ref::<Float64Array>().unwrap();
    assert!(vehicles.contains(&format!("data-value=\"{}\"", ssf.value(0))));
    assert_self_contained(&page);
}

#[test]
fn a_lane_change_search_shows_its_first_rows_path_through_the_cones() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"lc\"\n[manoeuvre]\nkind = \"iso3888_2\"\n[threshold]\naxis = \"speed_kmh\"\nrange = [30, 90]\n\
         tolerance = 0.5\ncriterion = \"cone_strike\"\n[[axis]]\nparam = \"friction_scale\"\nvalues = [0.7, 1.0]\n",
        None,
    );
    let page = rollsweep::report::write(&out, None).unwrap();
    assert_eq!(page.charts, 2, "the envelope and the path");
    let text = std::fs::read_to_string(&page.path).unwrap();
    let t = table(&out, "thresholds.parquet");
    let bracket =
        |c: &str| t.column_by_name(c).unwrap().as_any().downcast_ref::<Float64Array>().unwrap().value(0);
    let (lo, hi) = (bracket("bracket_lo_speed_kmh"), bracket("bracket_hi_speed_kmh"));
    // The path is the first row's, driven again at the speeds the row found.
    assert!(text.contains(&format!("passes up to {lo:.2} km/h, fails at {hi:.2} km/h")), "{lo} {hi}");
    assert!(text.contains("The track from above"));
}

#[test]
fn a_vehicles_delta_03g_is_shown_where_the_sweep_computed_it() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"d\"\n[manoeuvre]\nkind = \"fishhook\"\namplitude_x_delta03g = 6.5\n[sim]\nt_end_s = 3\n\
         [[axis]]\nparam = \"speed_kmh\"\nvalues = [50, 60]\n",
        None,
    );
    let text = std::fs::read_to_string(rollsweep::report::write(&out, None).unwrap().path).unwrap();
    let o = rollsweep(&["delta03g", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let expected = v[0]["delta_03g_deg"].as_f64().or_else(|| v["delta_03g_deg"].as_f64()).unwrap();
    let vehicles = text.split("<table class=\"vehicles\">").nth(1).unwrap().split("</table>").next().unwrap();
    assert!(vehicles.contains("delta_03g (handwheel deg)"), "{vehicles}");
    let shown: f64 =
        vehicles.rsplit("data-value=\"").next().unwrap().split('"').next().unwrap().parse().unwrap();
    assert!((shown - expected).abs() <= 1e-9 * expected, "{shown} vs rollsweep delta03g's {expected}");
}

#[test]
fn failed_rows_are_listed_and_linked_from_the_header() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"f\"\n[manoeuvre]\nkind = \"case3\"\namplitude_deg = 6\n[sim]\nt_end_s = 4\nintegrator = \"rk4\"\n\
         [[axis]]\nparam = \"dt_s\"\nvalues = [0.001, 0.05]\n",
        None,
    );
    let page = rollsweep::report::write(&out, None).unwrap();
    assert!(page.state.contains("1 of 2 runs failed"), "{}", page.state);
    let text = std::fs::read_to_string(&page.path).unwrap();
    assert!(text.contains("href=\"#failures\"") && text.contains("id=\"failures\""));
    let ids = table(&out, "runs.parquet");
    let status = ids.column_by_name("status").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    let run_id = ids.column_by_name("run_id").unwrap().as_any().downcast_ref::<StringArray>().unwrap();
    let failed = (0..status.len()).find(|&i| status.value(i) == "failed").unwrap();
    assert!(text.contains(&format!("id=\"row-{}\"", run_id.value(failed))));
    assert!(text.contains("above the RK4 stability limit"), "the row's message");
}

#[test]
fn a_shards_part_and_the_merged_dataset_say_what_they_are() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), TRACED, Some("0/2"));
    let part = rollsweep::report::write(&out, None).unwrap();
    assert!(part.state.contains("a shard's part of a sweep split 2 ways (1 of 2 done)"), "{}", part.state);
    run(tmp.path(), TRACED, Some("1/2"));
    let o = rollsweep(&["merge", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let merged = rollsweep::report::write(&out, None).unwrap();
    assert!(merged.state.starts_with("complete, merged from 2 shard sessions"), "{}", merged.state);
}

#[test]
fn an_interrupted_dataset_says_how_far_it_got() {
    let tmp = tempfile::tempdir().unwrap();
    let out = run(tmp.path(), TRACED, None);
    // What an interrupt leaves: the manifest still running, the final table not written.
    let manifest = out.join("manifest.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&text).unwrap();
    m["status"] = "running".into();
    m["completed"] = 1.into();
    std::fs::write(&manifest, m.to_string()).unwrap();
    std::fs::remove_file(out.join("runs.parquet")).unwrap();
    let page = rollsweep::report::write(&out, None).unwrap();
    assert!(page.state.starts_with("interrupted: 1 of 3 runs done"), "{}", page.state);
}

#[test]
fn a_directory_that_is_not_a_dataset_gets_one_sentence() {
    let tmp = tempfile::tempdir().unwrap();
    let o = rollsweep(&["report", tmp.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("is not a rollsweep results directory: it has no manifest.json"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn sweep_report_writes_the_page_when_the_sweep_completes() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, TRACED).unwrap();
    let out = tmp.path().join("out");
    let o =
        rollsweep(&["sweep", spec.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--report"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("report.html").is_file());
}

/// The page of every shipped sweep in a real browser (Chromium, headless): no console
/// message (a blocked request or a script error would be one), and every chart rendered
/// with a size and more than one colour in its box of a screenshot.
#[test]
#[cfg_attr(
    not(browser_test),
    ignore = "SKIPPED: needs Chromium (Debian's chromium); .ci/run installs it and runs it"
)]
fn every_shipped_sweeps_page_renders_in_a_browser_without_a_request_or_a_message() {
    assert!(
        on_path("chromium"),
        "the browser test cannot run: no chromium on PATH (CI must install Debian's chromium)"
    );
    let tmp = tempfile::tempdir().unwrap();
    let mut specs: Vec<PathBuf> = std::fs::read_dir(repo("sweeps"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 10, "{specs:?}");
    for spec in specs {
        let out = tmp.path().join(spec.file_stem().unwrap());
        let o = rollsweep(&[
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--report",
        ]);
        assert!(o.status.code().is_some_and(|c| c == 0 || c == 3), "{}", String::from_utf8_lossy(&o.stderr));
        check_in_browser(&out.join("report.html"), tmp.path());
    }
}

/// Under CI the browser test must run, not be reported ignored: the build found Chromium,
/// or this fails.
#[test]
fn under_ci_the_browser_test_is_built_to_run() {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        let built_to_run = cfg!(browser_test);
        assert!(
            built_to_run,
            "CI=true but the browser test was built ignored: {} (CI must install Debian's chromium \
             before the build)",
            if on_path("chromium") {
                "chromium was installed after the build"
            } else {
                "no chromium on PATH"
            }
        );
    }
}

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn on_path(name: &str) -> bool {
    std::env::var_os("PATH").is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(name).is_file()))
}

/// Chromium headless on `url` with `args`: its stdout and stderr.
fn chromium(args: &[&str], url: &str) -> (String, String) {
    let o = Command::new("chromium")
        .args(["--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--no-first-run"])
        .args(["--enable-logging=stderr", "--v=0", "--host-resolver-rules=MAP * ~NOTFOUND"])
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs");
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The boxes (x, y, w, h in CSS pixels) of the page's charts and the page's height, as a
/// copy of the page with a measuring script (and no policy to stop it) reports them.
fn layout(page: &Path, scratch: &Path) -> (Vec<[f64; 4]>, f64) {
    let text = std::fs::read_to_string(page).unwrap();
    let start = text.find("<meta http-equiv=\"Content-Security-Policy\"").unwrap();
    let end = start + text[start..].find('>').unwrap() + 1;
    let script = "<script>for(const s of document.querySelectorAll('figure.chart svg')){const r=s.getBoundingClientRect();\
        s.setAttribute('data-box',[r.x+scrollX,r.y+scrollY,r.width,r.height].join(','));}\
        document.body.setAttribute('data-height',document.documentElement.scrollHeight);</script>";
    let measured =
        format!("{}{}", &text[..start], &text[end..]).replace("</body>", &format!("{script}</body>"));
    let copy = scratch.join("measure.html");
    std::fs::write(&copy, measured).unwrap();
    let (dom, _) =
        chromium(&["--window-size=1280,1000", "--dump-dom"], &format!("file://{}", copy.display()));
    let attr = |s: &str, name: &str| {
        s.split(&format!("{name}=\"")).nth(1).map(|r| r.split('"').next().unwrap().to_string())
    };
    let boxes = dom
        .split("data-box=\"")
        .skip(1)
        .map(|r| {
            let v: Vec<f64> = r.split('"').next().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    (boxes, attr(&dom, "data-height").expect("the page's height").parse().unwrap())
}

fn check_in_browser(page: &Path, scratch: &Path) {
    let text = std::fs::read_to_string(page).unwrap();
    assert_self_contained(&text);
    assert!(text.len() < 2_000_000, "{}: {} bytes", page.display(), text.len());
    let charts = text.matches("<figure class=\"chart\"").count();
    let (boxes, height) = layout(page, scratch);
    assert_eq!(boxes.len(), charts, "{}: every chart is laid out", page.display());
    let shot = scratch.join("shot.png");
    let size = format!("--window-size=1280,{}", height.ceil() as u32);
    let (_, log) = chromium(
        &[&size, &format!("--screenshot={}", shot.display())],
        &format!("file://{}", page.display()),
    );
    let messages: Vec<&str> = log.lines().filter(|l| l.contains("CONSOLE")).collect();
    assert!(messages.is_empty(), "{}: the page logged {messages:?}", page.display());
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    let channels = info.color_type.samples();
    for [x, y, w, h] in boxes {
        assert!(w > 100.0 && h > 100.0, "{}: a chart of {w} x {h} px", page.display());
        let mut colours = std::collections::HashSet::new();
        for py in (y as usize..(y + h) as usize).step_by(4).take_while(|&py| py < info.height as usize) {
            for px in (x as usize..(x + w) as usize).step_by(4).take_while(|&px| px < info.width as usize) {
                let i = (py * info.width as usize + px) * channels;
                colours.insert(pixels[i..i + 3].to_vec());
            }
        }
        assert!(colours.len() > 1, "{}: a blank chart at ({x}, {y})", page.display());
    }
}

#[test]
fn a_threshold_sweeps_header_counts_its_searches_and_below_range_apart() {
    // Case 2 rolls over within [40, 200] km/h at h = 0.9 m, already at 40 km/h at 1.2 m
    // and 1.3 m: every search ends in a rollover, one found and two below the range.
    let tmp = tempfile::tempdir().unwrap();
    let out = run(
        tmp.path(),
        "name = \"below\"\n[manoeuvre]\nkind = \"case2\"\namplitude_deg = 8\n[threshold]\naxis = \"speed_kmh\"\n\
         range = [40, 200]\ntolerance = 0.5\ncriterion = \"rollover\"\n[[axis]]\nparam = \"height_m\"\n\
         values = [0.9, 1.2, 1.3]\n",
        None,
    );
    let page = std::fs::read_to_string(rollsweep::report::write(&out, None).unwrap().path).unwrap();
    assert_eq!(summary(&page, "found (searches)"), "1");
    assert_eq!(summary(&page, "below the range (searches)"), "2");
    assert_eq!(summary(&page, "rolled over at the threshold or bound (searches)"), "3", "not 0");
    assert!(!page.contains("<td>rolled over</td>"), "no count that does not say what it counts");
    let thresholds =
        page.split("<table class=\"thresholds\">").nth(1).unwrap().split("</table>").next().unwrap();
    let rows: Vec<&str> = thresholds.split("<tr>").skip(2).collect();
    assert_eq!(rows.len(), 3, "{thresholds}");
    assert!(rows[0].contains(">found<"), "{}", rows[0]);
    for row in &rows[1..] {
        assert!(row.contains(">below_range<") && row.contains(">—<"), "no threshold shown: {row}");
        assert!(!row.contains(">found<") && !row.contains("data-value=\"40\""), "{row}");
    }
    assert!(page.contains("below the range: ≤ 40 km/h"), "the envelope draws the bound");
}
