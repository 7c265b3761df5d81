//! The `rollsweep` binary: parse arguments, call the library, report errors.
//!
//! Exit codes: 0 success; 1 error (bad input, I/O, a failed `sim`); 2 usage error (from
//! clap); 3 the work finished but its answer is a failure: some runs of a sweep or of
//! `rollover-test` failed, a `threshold` search failed, or `calibrate` found no value.
//! Output to a closed pipe (`rollsweep params | head -1`) ends quietly with status 0;
//! output that cannot be written otherwise (a full disk) is an error, status 1.

use anyhow::Result;
use rollsweep::cli::args::{
    BenchArgs, CalibrateArgs, Cli, Command, Delta03gArgs, FiguresArgs, HandlingArgs, MergeArgs, PlanArgs,
    PlotArgs, RolloverTestArgs, SensitivityArgs, SimArgs, SweepArgs, ThresholdArgs, TyreArgs,
};
use rollsweep::cli::report::summary_table;
use rollsweep::cli::session::{self, threads};
use rollsweep::output::{self, META_VERSION, VERSION};
use std::process::ExitCode;

/// Prints to stdout; a failed write returns from the function with a
/// [`StdoutError`](rollsweep::cli::terminal::StdoutError).
macro_rules! out {
    ($($t:tt)*) => { rollsweep::cli::terminal::out(format_args!($($t)*))? };
}
/// Prints a line to stdout, as `out!`.
macro_rules! outln {
    ($($t:tt)*) => { rollsweep::cli::terminal::outln(format_args!($($t)*))? };
}
/// Prints a line to stderr; a failed write is dropped.
macro_rules! errln {
    ($($t:tt)*) => { rollsweep::cli::terminal::errln(format_args!($($t)*)) };
}

fn main() -> ExitCode {
    let cli = Cli::parse_checked();
    if let Err(e) = rollsweep::engine::environment::check() {
        errln!("error: {e}");
        return ExitCode::from(1);
    }
    match run(cli) {
        Ok(code) => code,
        Err(e) => match e.downcast_ref::<rollsweep::cli::terminal::StdoutError>() {
            Some(w) if w.is_closed_pipe() => ExitCode::SUCCESS,
            _ => {
                errln!("error: {e:#}");
                ExitCode::from(1)
            }
        },
    }
}

fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Sim(args) => sim(*args),
        Command::Sweep(args) => sweep(args),
        Command::Plan(args) => plan(args),
        Command::Merge(args) => merge(args),
        Command::Sensitivity(args) => sensitivity(args),
        Command::Threshold(args) => threshold(*args),
        Command::Calibrate(args) => calibrate(*args),
        Command::Bench(args) => bench(args),
        Command::Vehicles { vehicle, json } => {
            let rows = rollsweep::scenario::vehicles::summaries(&vehicle, std::path::Path::new("."))?;
            if json {
                outln!("{}", serde_json::to_string_pretty(&rows)?);
            } else {
                out!("{}", rollsweep::scenario::vehicles::summary_table(&rows));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Delta03g(args) => delta03g(args),
        Command::Handling(args) => handling(args),
        Command::Tyre(args) => tyre(args),
        Command::RolloverTest(args) => rollover_test(args),
        Command::LaneChange(args) => lane_change(args),
        Command::Plot(args) => plot(args),
        Command::Report(args) => report(&args.dir, args.out.as_deref()),
        Command::Figures(args) => figures(args),
        Command::Reference { dir, check } => reference(&dir, check),
        Command::Stubs { file, check } => stubs(&file, check),
        Command::Params { json } => {
            if json {
                outln!("{}", serde_json::to_string_pretty(&rollsweep::cli::report::params_json())?);
            } else {
                out!("{}", rollsweep::cli::report::params_table());
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn sim(args: SimArgs) -> Result<ExitCode> {
    let request = match &args.from_record {
        Some(path) => rollsweep::request::SimRequest::from_record(path)?,
        None => args.request,
    };
    let (input, vehicle, out) = request.simulate(args.trace.is_some())?;
    let vehicle = vehicle.as_str();
    if let (Some(path), Some(trace)) = (&args.trace, &out.trace) {
        let description = serde_json::to_string(&request.record(&input, vehicle))?;
        let meta =
            [(META_VERSION.to_string(), VERSION.to_string()), ("rollsweep.run".to_string(), description)];
        output::trace::write_single(path, trace, &meta)?;
        if !args.output.json {
            errln!("trace: {} ({} samples)", path.display(), trace.len());
        }
    }
    if args.output.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&rollsweep::cli::sim_json(&request, &input, vehicle, &out))?
        );
    } else {
        out!("{}", summary_table(&input, vehicle, &out.summary));
    }
    Ok(ExitCode::SUCCESS)
}

fn sweep(args: SweepArgs) -> Result<ExitCode> {
    let request = &args.request;
    let shard = request.check(args.files.len(), |k| std::env::var(k).ok())?;
    let stop = session::install_interrupts(request.out.clone());
    let mut any_failed = false;
    for file in &args.files {
        let loaded = rollsweep::request::sweep::Loaded::read(file, request.max_runs)?;
        let threads = threads(request.threads.count);
        let opts =
            request.options(&loaded.plan, std::path::Path::new("results"), threads, shard, stop.clone());
        let unit = loaded.plan.study.item_unit();
        let report = loaded.run(&opts, &rollsweep::cli::progress::Bar::new(unit, args.quiet.progress()))?;
        let name = &loaded.plan.name;
        for note in &report.notes {
            errln!("note: {note}");
        }
        if report.interrupted {
            let resume = session::resume_command(request, file, &report);
            errln!("{}", rollsweep::cli::report::interrupted_line(name, unit, &report, &resume));
            return Ok(ExitCode::from(130));
        }
        let indices = configured_sensitivity(&report);
        if args.report && report.complete {
            let page = rollsweep::report::write(&report.out_dir, None)?;
            errln!("report: {}", page.path.display());
        }
        if args.output.json {
            let mut json = rollsweep::cli::report::sweep_json(name, unit, &report);
            if let Some(Ok(a)) = &indices {
                json["sensitivity"] = rollsweep::cli::sensitivity::json(a);
            }
            outln!("{}", serde_json::to_string(&json)?);
        } else {
            outln!("{}", rollsweep::cli::report::sweep_line(name, unit, &report));
            if let Some(Ok(a)) = &indices {
                out!("{}", rollsweep::cli::sensitivity::table(a));
            }
        }
        if let Some(Err(e)) = &indices {
            errln!("error: {e}");
        }
        any_failed |= report.failed > 0 || matches!(indices, Some(Err(_)));
    }
    Ok(if any_failed { ExitCode::from(3) } else { ExitCode::SUCCESS })
}

fn plan(args: PlanArgs) -> Result<ExitCode> {
    let plan = rollsweep::sweep::load(&args.file, args.max_runs)?;
    let threads = threads(args.threads.count);
    let est = rollsweep::sweep::estimate::estimate(
        &plan,
        threads,
        rollsweep::sweep::estimate::measure_ns_per_rhs(),
    );
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&rollsweep::cli::report::plan_json(&plan, &est, threads))?);
        return Ok(ExitCode::SUCCESS);
    }
    out!("{}", rollsweep::sweep::describe(&plan));
    outln!("{}", rollsweep::cli::report::estimate_line(&est, threads));
    Ok(ExitCode::SUCCESS)
}

fn threshold(args: ThresholdArgs) -> Result<ExitCode> {
    let (plan, row) = rollsweep::request::threshold(&args.request)?;
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&rollsweep::cli::report::threshold_json(&plan, &row))?);
    } else {
        out!("{}", rollsweep::cli::report::threshold_text(&plan, &row));
    }
    Ok(match row.outcome.status {
        rollsweep::analysis::threshold::Status::Failed => ExitCode::from(3),
        _ => ExitCode::SUCCESS,
    })
}

fn calibrate(args: CalibrateArgs) -> Result<ExitCode> {
    let (plan, row) = rollsweep::request::calibrate(&args.request)?;
    if args.output.json {
        let json = rollsweep::cli::report::calibration_result_json(&args.request, &plan, &row);
        outln!("{}", serde_json::to_string_pretty(&json)?);
    }
    match &row.result {
        Ok(c) if !args.output.json => outln!("{}", rollsweep::cli::report::calibration_text(&plan, c)),
        Ok(_) => {}
        Err(u) => {
            errln!("calibration {}: {}", u.status.name().replace('_', " "), u.message);
            return Ok(ExitCode::from(3));
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn report(dir: &std::path::Path, out: Option<&std::path::Path>) -> Result<ExitCode> {
    let page = rollsweep::report::write(dir, out)?;
    outln!(
        "{}: {}, {} kB ({})",
        page.path.display(),
        rollsweep::model::shown::count(page.charts as u64, "chart"),
        page.bytes.div_ceil(1024),
        page.state
    );
    Ok(ExitCode::SUCCESS)
}

fn bench(args: BenchArgs) -> Result<ExitCode> {
    let mut report =
        rollsweep::cli::bench::run(threads(args.threads.count), args.traces, args.repeat, args.kernel)?;
    if let Some(file) = &args.tyre {
        report.tyre = Some(rollsweep::cli::bench::tyre_cost(file, args.kernel)?);
    }
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", rollsweep::cli::bench::table(&report));
    }
    Ok(ExitCode::SUCCESS)
}

/// The vehicles of `--vehicle` (the one rule: none → paper_sedan, `all` → the library)
/// with `--height-m`, `--friction-scale` and `--set` applied.
fn vehicles(
    references: &[String],
    tweaks: &rollsweep::request::VehicleTweaks,
) -> Result<Vec<rollsweep::scenario::vehicles::NamedVehicle>> {
    Ok(tweaks.vehicles(references)?)
}

fn delta03g(args: Delta03gArgs) -> Result<ExitCode> {
    let mut rows = Vec::new();
    for v in vehicles(&args.vehicle, &args.tweaks)? {
        let d = rollsweep::scenario::nhtsa::delta_03g_at(&v.params, args.speed_kmh, args.rate_deg_s)
            .map_err(|e| anyhow::anyhow!("δ_0.3g of {}: {e}", v.name))?;
        let steady = rollsweep::scenario::nhtsa::steady_delta_03g_deg(&v.params, args.speed_kmh);
        rows.push(rollsweep::scenario::nhtsa::Reading::new(&v, args.speed_kmh, args.rate_deg_s, d, steady));
    }
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        out!("{}", rollsweep::scenario::nhtsa::table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}

fn handling(args: HandlingArgs) -> Result<ExitCode> {
    let mut rows = Vec::new();
    for v in vehicles(&args.vehicle, &args.tweaks)? {
        for &speed_kmh in &args.speed_kmh {
            rows.push(
                rollsweep::analysis::handling::handling(&v, speed_kmh)
                    .map_err(|e| anyhow::anyhow!("handling of {}: {e}", v.name))?,
            );
        }
    }
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        out!("{}", rollsweep::analysis::handling::table(&rows));
    }
    if let Some(path) = &args.out {
        rollsweep::plot::render::render(&rollsweep::plot::handling::Diagram(rows), path, (1200, 1000))?;
        errln!("chart: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn tyre(args: TyreArgs) -> Result<ExitCode> {
    let (view, curves) = rollsweep::request::tyre(&args.request, args.chart.is_some())?;
    if args.output.json {
        outln!("{}", serde_json::to_string(&view)?);
    } else {
        out!("{}", rollsweep::analysis::tyre::table(&view));
    }
    if let (Some(path), Some(curves)) = (&args.chart, curves) {
        rollsweep::plot::render::render(&rollsweep::plot::tyre::Curves(curves), path, (1200, 1000))?;
        errln!("chart: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn rollover_test(args: RolloverTestArgs) -> Result<ExitCode> {
    let v = vehicles(args.vehicle.as_slice(), &args.tweaks)?.remove(0);
    let opts = rollsweep::analysis::rollover_test::Options {
        amplitude_x_delta03g: args.amplitude_x_delta03g,
        t_end_s: args.t_end_s,
    };
    let report = rollsweep::analysis::rollover_test::run(&v, opts)?;
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", rollsweep::analysis::rollover_test::table(&report));
    }
    if let Some(path) = &args.out {
        rollsweep::plot::render::render(&report, path, (1200, 800))?;
        errln!("chart: {}", path.display());
    }
    Ok(if report.runs.iter().any(|r| r.error.is_some()) { ExitCode::from(3) } else { ExitCode::SUCCESS })
}

fn lane_change(args: rollsweep::cli::args::LaneChangeArgs) -> Result<ExitCode> {
    let report = rollsweep::request::lane_change(&args.request)?;
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        out!("{}", report.table());
    }
    if let Some(path) = &args.out {
        rollsweep::plot::render::render(&report, path, (1400, 900))?;
        errln!("chart: {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn plot(args: PlotArgs) -> Result<ExitCode> {
    use rollsweep::plot::Kind;
    let size = match (args.width, args.height) {
        (None, None) => None,
        (w, h) => Some((w.unwrap_or(1200), h.unwrap_or(900))),
    };
    let request = rollsweep::plot::Request {
        dirs: args.dirs,
        out: args.out,
        kind: args.kind,
        x: args.x,
        y: args.y,
        colour_by: args.colour_by,
        metric: match (args.metric, args.kind) {
            (None, Some(Kind::Sensitivity)) => None,
            (m, _) => Some(m.unwrap_or_else(|| "peak_ri".into())),
        },
        filters: args.filters,
        grid: args.grid,
        size,
        run_ids: Vec::new(),
    };
    let written = rollsweep::plot::plot(&request)?;
    outln!(
        "{}: {} chart, {} — {}",
        written.path.display(),
        written.kind.name(),
        written.items,
        written.title
    );
    Ok(ExitCode::SUCCESS)
}

fn figures(args: FiguresArgs) -> Result<ExitCode> {
    let opts = rollsweep::cli::figures::Options {
        sweeps_dir: args.sweeps,
        results_dir: args.results,
        out_dir: args.out,
        threads: threads(args.threads.count),
        show_progress: args.quiet.progress(),
    };
    for line in rollsweep::cli::figures::regenerate(&opts)? {
        outln!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}

/// The indices a finished (unsharded or merged) sampled sweep's spec asks for in its
/// `[sensitivity]` table, computed into its directory; `None` if it asks for none.
fn configured_sensitivity(
    report: &rollsweep::engine::Report,
) -> Option<Result<rollsweep::sensitivity::Analysis, rollsweep::sensitivity::Error>> {
    if !report.complete || report.shard.is_some() {
        return None;
    }
    match rollsweep::sensitivity::configured(&report.out_dir) {
        Ok(Some(s)) => Some(rollsweep::sensitivity::run(&report.out_dir, Some(s))),
        Ok(None) => None,
        Err(e) => Some(Err(e)),
    }
}

fn sensitivity(args: SensitivityArgs) -> Result<ExitCode> {
    let configured = rollsweep::sensitivity::configured(&args.dir)?;
    let metrics = match (&configured, args.metrics.is_empty()) {
        (Some(c), true) => c.metrics.clone(),
        _ => args.metrics,
    };
    let request = rollsweep::sensitivity::request(
        metrics,
        args.resamples.or(configured.as_ref().map(|c| c.resamples)),
        args.confidence.or(configured.as_ref().map(|c| c.confidence)),
    );
    let a = rollsweep::sensitivity::run(&args.dir, Some(request))?;
    if args.output.json {
        outln!("{}", serde_json::to_string_pretty(&rollsweep::cli::sensitivity::json(&a))?);
    } else {
        out!("{}", rollsweep::cli::sensitivity::table(&a));
        errln!("indices: {}", args.dir.join(rollsweep::sensitivity::SENSITIVITY).display());
    }
    Ok(ExitCode::SUCCESS)
}

fn merge(args: MergeArgs) -> Result<ExitCode> {
    let r = rollsweep::engine::merge(&args.dir)?;
    if args.output.json {
        outln!("{}", serde_json::to_string(&rollsweep::cli::report::merge_json(&r))?);
    } else if r.already_merged {
        outln!("{}: merged already ({} items in {}.parquet)", r.dir.display(), r.total, r.table);
    } else {
        // A search's runs are not stored: its table counts how searches ended instead.
        let ended = match r.table.as_str() {
            "runs" => format!("{} rollovers", r.rollovers),
            "thresholds" => format!("{} found, {} below the range", r.found, r.below_range),
            _ => format!("{} found", r.found),
        };
        outln!(
            "{}: merged {} shards, {} items into {}.parquet ({} failed, {ended})",
            r.dir.display(),
            r.shards,
            r.total,
            r.table,
            r.failed,
        );
    }
    Ok(if r.failed > 0 { ExitCode::from(3) } else { ExitCode::SUCCESS })
}

fn reference(dir: &std::path::Path, check: bool) -> Result<ExitCode> {
    use rollsweep::cli::reference;
    if !check {
        reference::write(dir).map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        return Ok(ExitCode::SUCCESS);
    }
    let stale = reference::stale(dir);
    for name in &stale {
        errln!("{}: differs from what the code generates", dir.join(name).display());
    }
    if !stale.is_empty() {
        errln!("regenerate with: rollsweep reference {}", dir.display());
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn stubs(file: &std::path::Path, check: bool) -> Result<ExitCode> {
    let text = rollsweep::cli::stubs::pyi();
    if !check {
        std::fs::write(file, text).map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?;
        return Ok(ExitCode::SUCCESS);
    }
    if std::fs::read_to_string(file).ok().as_deref() != Some(text.as_str()) {
        errln!(
            "{}: differs from what the code generates; regenerate with: rollsweep stubs {}",
            file.display(),
            file.display()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}
