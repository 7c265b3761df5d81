//! A tyre view request: a `.tir` file and the loads, slip angles, inclinations and
//! pressures to evaluate it at (`rollsweep tyre`, Python's `tyre()`).

use super::{Error, Result};
use crate::analysis::tyre::{view, Grid, TyreView};
use clap::Args;
use serde::Deserialize;
use std::path::PathBuf;

/// The most points one view evaluates.
pub const MAX_POINTS: usize = 1_000_000;

/// The speed of an evaluation when the file gives no LONGVL (m/s). The steady-state
/// forces depend on it only through MFeval's 1e-6 m/s guard in cos α'.
pub const DEFAULT_SPEED_M_S: f64 = 16.7;

/// `rollsweep tyre FILE`: which points of the tyre to evaluate.
#[derive(Debug, Clone, Default, PartialEq, Args, Deserialize)]
#[serde(default)]
pub struct TyreRequest {
    /// The tyre property file (.tir, MF 5.2, 6.1 or 6.2).
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Vertical loads (N), repeated or comma separated [default: the file's FNOMIN].
    #[arg(long, value_delimiter = ',', value_name = "F")]
    #[serde(deserialize_with = "one_or_many")]
    pub fz_n: Vec<f64>,
    /// Slip angles (deg), repeated or comma separated [default: -15 to 15 in steps of 1].
    #[arg(long, value_delimiter = ',', value_name = "A", allow_hyphen_values = true)]
    #[serde(deserialize_with = "one_or_many")]
    pub slip_deg: Vec<f64>,
    /// Inclination angles (deg), repeated or comma separated [default: 0].
    #[arg(long, value_delimiter = ',', value_name = "G", allow_hyphen_values = true)]
    #[serde(deserialize_with = "one_or_many")]
    pub camber_deg: Vec<f64>,
    /// Inflation pressures (kPa), repeated or comma separated [default: the file's NOMPRES].
    #[arg(long, value_delimiter = ',', value_name = "P")]
    #[serde(deserialize_with = "one_or_many")]
    pub pressure_kpa: Vec<f64>,
}

/// A keyword that takes one number or a list of them.
fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Vec<f64>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(f64),
        Many(Vec<f64>),
    }
    Ok(match OneOrMany::deserialize(d)? {
        OneOrMany::One(x) => vec![x],
        OneOrMany::Many(v) => v,
    })
}

impl TyreRequest {
    /// The grid with the defaults filled in from the file's nominal load and pressure.
    fn grid(&self, fnomin_n: f64, nompres_pa: f64) -> Grid {
        let or = |v: &Vec<f64>, d: Vec<f64>| if v.is_empty() { d } else { v.clone() };
        Grid {
            fz_n: or(&self.fz_n, vec![fnomin_n]),
            slip_deg: or(&self.slip_deg, (-15..=15).map(f64::from).collect()),
            camber_deg: or(&self.camber_deg, vec![0.0]),
            pressure_kpa: or(&self.pressure_kpa, vec![nompres_pa * 1e-3]),
        }
    }

    /// Every problem with the lists, together.
    fn problems(&self) -> Vec<String> {
        let mut problems = Vec::new();
        let mut check = |flag: &str, values: &[f64], ok: fn(f64) -> bool, allowed: &str| {
            if let Some(bad) = values.iter().find(|x| !ok(**x)) {
                problems.push(format!("{flag} {bad}: allowed is {allowed}"));
            }
        };
        check("--fz-n", &self.fz_n, |x| x.is_finite() && x >= 0.0, "a load in [0, inf) N");
        check("--slip-deg", &self.slip_deg, |x| x.abs() <= 90.0, "an angle in [-90, 90] deg");
        check("--camber-deg", &self.camber_deg, |x| x.abs() <= 45.0, "an angle in [-45, 45] deg");
        check(
            "--pressure-kpa",
            &self.pressure_kpa,
            |x| x.is_finite() && x > 0.0,
            "a pressure in (0, inf) kPa",
        );
        let n = [&self.fz_n, &self.slip_deg, &self.camber_deg, &self.pressure_kpa]
            .iter()
            .map(|v| v.len().max(1))
            .product::<usize>();
        if n > MAX_POINTS {
            problems.push(format!("{n} points: allowed is at most {MAX_POINTS} in one view"));
        }
        problems
    }
}

/// Reads the tyre and evaluates it over the grid `args` asks for; with `chart`, also the
/// curves a chart draws: F_y and M_z over the slip angles asked for, every 0.1 deg, at
/// each load asked for (or at 0.5, 1, 1.5 and 2 × FNOMIN up to FZMAX), at the first
/// inclination and pressure.
pub fn tyre(args: &TyreRequest, chart: bool) -> Result<(TyreView, Option<TyreView>)> {
    let problems = args.problems();
    if !problems.is_empty() {
        return Err(Error::Flags(problems));
    }
    let model = crate::scenario::input::read_tyre(&args.file)?;
    let grid = args.grid(model.fnomin_n, model.nompres_pa);
    let speed = model.longvl_m_s.unwrap_or(DEFAULT_SPEED_M_S);
    let file = args.file.display().to_string();
    let curves = chart.then(|| {
        let (lo, hi) =
            grid.slip_deg.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(*x), b.max(*x)));
        let steps = (((hi - lo) / 0.1).round() as usize).clamp(1, 3600);
        let loads = if args.fz_n.is_empty() {
            [0.5, 1.0, 1.5, 2.0]
                .iter()
                .map(|k| k * model.fnomin_n)
                .filter(|f| *f <= model.limits.fz_n.max)
                .collect()
        } else {
            grid.fz_n.clone()
        };
        let dense = Grid {
            fz_n: loads,
            slip_deg: (0..=steps).map(|i| lo + (hi - lo) * i as f64 / steps as f64).collect(),
            camber_deg: vec![grid.camber_deg[0]],
            pressure_kpa: vec![grid.pressure_kpa[0]],
        };
        view(&file, &model, &dense, speed)
    });
    Ok((view(&file, &model, &grid, speed), curves))
}
