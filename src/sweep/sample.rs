//! `[sample]` and `[sensitivity]`, checked: a sampling design over numeric parameters
//! (each problem with its key), and the indices to compute when the sweep completes.

use super::grid::{Grid, Param, Sample, SampledParam};
use super::locate::KeyPath;
use super::problem::Problem;
use super::spec::{SampleParamSpec, SampleSection, SensitivitySection, SpecFile};
use crate::stats::design::{Design, Method};
use crate::stats::distribution::Distribution;
use serde::{Deserialize, Serialize};

/// Default bootstrap resamples of the confidence intervals.
pub const DEFAULT_RESAMPLES: usize = 1000;

/// Default confidence level.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;

/// The indices to compute of a sampled sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensitivity {
    /// Metrics, as columns of the dataset's table (`value`: a search's result).
    pub metrics: Vec<String>,
    /// Bootstrap resamples.
    pub resamples: usize,
    /// Confidence level of the intervals.
    pub confidence: f64,
}

impl Sensitivity {
    /// What is wrong with the bootstrap settings, each with its key: resamples 2 to
    /// 100 000, confidence in (0, 1).
    pub fn problems(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if !(2..=100_000).contains(&self.resamples) {
            out.push(("resamples", format!("{} is out of range: allowed is 2 to 100000", self.resamples)));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            out.push((
                "confidence",
                format!("{} is out of range: allowed is a number in (0, 1)", self.confidence),
            ));
        }
        out
    }
}

/// The grid of a `[sample]` table, or `None` (with the problems) if it cannot be built.
pub fn grid(s: &SampleSection, problems: &mut Vec<Problem>) -> Option<Grid> {
    let at = KeyPath::root().key("sample");
    let method = method(s, &at, problems)?;
    let params: Vec<SampledParam> = s
        .param
        .iter()
        .enumerate()
        .filter_map(|(i, p)| param(p, method, &at.key("param").index(i), problems))
        .collect();
    check_repeats(s, &at, problems);
    let design = Design { method, n: s.n, dims: s.param.len(), seed: s.seed.unwrap_or(0) };
    let design_problems = design.problems();
    let ok = params.len() == s.param.len() && design_problems.is_empty();
    for (key, message) in design_problems {
        problems.push(Problem::new(at.key(key), message));
    }
    ok.then(|| Grid { name: "sample".into(), dims: Vec::new(), sample: Some(Sample { design, params }) })
}

/// The design method, with only the options that apply to it.
fn method(s: &SampleSection, at: &KeyPath, problems: &mut Vec<Problem>) -> Option<Method> {
    let mut only = |key: &str, set: bool, method: &str| {
        if set {
            problems.push(Problem::new(at.key(key), format!("does not apply to method {method}")));
        }
    };
    let name = s.method.as_str();
    let m = match name {
        "saltelli" => Method::Saltelli { second_order: s.second_order.unwrap_or(false) },
        "morris" => Method::Morris { levels: s.levels.unwrap_or(4) },
        "sobol" => Method::Sobol,
        "lhs" => Method::Lhs,
        "random" => Method::Random,
        other => {
            problems.push(Problem::new(
                at.key("method"),
                format!("`{other}` is not one of: saltelli, sobol, lhs, random, morris"),
            ));
            return None;
        }
    };
    if name != "saltelli" {
        only("second_order", s.second_order.is_some(), name);
    }
    if name != "morris" {
        only("levels", s.levels.is_some(), name);
    }
    Some(m)
}

/// One `[[sample.param]]`: a numeric parameter and a distribution inside its allowed range.
fn param(
    p: &SampleParamSpec,
    method: Method,
    at: &KeyPath,
    problems: &mut Vec<Problem>,
) -> Option<SampledParam> {
    let Some(param) = Param::parse(&p.name) else {
        problems.push(Problem::new(at.key("name"), Param::unknown(&p.name, true)));
        return None;
    };
    let Some(allowed) = param.allowed() else {
        problems.push(Problem::new(
            at.key("name"),
            format!("`{param}` is categorical; a sample needs a numeric parameter"),
        ));
        return None;
    };
    let unit = param.unit();
    let with_unit = allowed.with_unit(unit);
    let mut fail = |key: &str, message: String| {
        problems.push(Problem::new(at.key(key), message));
        None
    };
    let distribution = match p.distribution.as_deref().unwrap_or("uniform") {
        "uniform" => {
            for (key, given) in [("mean", p.mean.is_some()), ("sd", p.sd.is_some())] {
                if given {
                    fail(key, "does not apply to a uniform distribution (give lo and hi)".into());
                }
            }
            let (Some(lo), Some(hi)) = (p.lo, p.hi) else {
                return fail(
                    if p.lo.is_none() { "lo" } else { "hi" },
                    "is required for a uniform distribution".into(),
                );
            };
            Distribution::Uniform { lo, hi }
        }
        "normal" => {
            let (Some(mean), Some(sd)) = (p.mean, p.sd) else {
                return fail(
                    if p.mean.is_none() { "mean" } else { "sd" },
                    "is required for a normal distribution".into(),
                );
            };
            if !sd.is_finite() || sd <= 0.0 || !mean.is_finite() {
                return fail("sd", format!("mean {mean} and sd {sd} must be finite, with sd > 0"));
            }
            if matches!(method, Method::Morris { .. }) && (p.lo.is_none() || p.hi.is_none()) {
                return fail("lo", "Morris levels span [lo, hi]: a normal needs both bounds".into());
            }
            Distribution::Normal { mean, sd, lo: p.lo, hi: p.hi }
        }
        other => return fail("distribution", format!("`{other}` is not one of: uniform, normal")),
    };
    let (lo, hi) = distribution.bounds();
    if lo.partial_cmp(&hi) != Some(std::cmp::Ordering::Less) {
        return fail("hi", format!("[{lo}, {hi}] must have lo < hi"));
    }
    for (key, x) in [("lo", lo), ("hi", hi)] {
        if !allowed.contains(x) {
            let said =
                if x.is_finite() { format!("{x} is out of range") } else { format!("an unbounded {key}") };
            return fail(
                key,
                format!("{said} for `{param}`: allowed is {with_unit} (truncate a normal with lo and hi)"),
            );
        }
    }
    Some(SampledParam { param, distribution })
}

/// A parameter sampled twice is a problem at its second appearance.
fn check_repeats(s: &SampleSection, at: &KeyPath, problems: &mut Vec<Problem>) {
    for (i, p) in s.param.iter().enumerate() {
        if let Some(j) = s.param[..i].iter().position(|q| q.name == p.name) {
            problems.push(Problem::new(
                at.key("param").index(i).key("name"),
                format!("`{}` is already sampled by param {j}", p.name),
            ));
        }
    }
}

/// `[sensitivity]`, checked against the design and the metrics the study has (`allowed`).
pub fn sensitivity(
    spec: &SpecFile,
    grids: &[Grid],
    allowed: &[&str],
    problems: &mut Vec<Problem>,
) -> Option<Sensitivity> {
    let s: &SensitivitySection = spec.sensitivity.as_ref()?;
    let at = KeyPath::root().key("sensitivity");
    let design = grids.iter().find_map(|g| g.sample.as_ref()).map(|s| s.design);
    match design.map(|d| d.method) {
        Some(Method::Saltelli { .. } | Method::Morris { .. }) => {}
        Some(m) => problems.push(Problem::new(
            at.clone(),
            format!("indices need a [sample] with method saltelli (Sobol') or morris, not {}", m.name()),
        )),
        None if spec.sample.is_none() => problems
            .push(Problem::new(at.clone(), "indices need a [sample] table (method saltelli or morris)")),
        None => {}
    }
    if s.metrics.is_empty() {
        problems.push(Problem::new(
            at.key("metrics"),
            format!("name at least one metric: {}", allowed.join(", ")),
        ));
    }
    for (i, m) in s.metrics.iter().enumerate() {
        if !allowed.contains(&m.as_str()) {
            problems.push(Problem::new(
                at.key("metrics").index(i),
                format!("`{m}` is not a metric of this sweep: use one of {}", allowed.join(", ")),
            ));
        }
    }
    let settings = Sensitivity {
        metrics: s.metrics.clone(),
        resamples: s.resamples.unwrap_or(DEFAULT_RESAMPLES),
        confidence: s.confidence.unwrap_or(DEFAULT_CONFIDENCE),
    };
    for (key, message) in settings.problems() {
        problems.push(Problem::new(at.key(key), message));
    }
    Some(settings)
}
