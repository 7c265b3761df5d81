"""rollsweep: vehicle rollover maps from Python.

The engine itself (the 10-DOF vehicle with the 1987 Magic Formula tyre, parallel sweeps,
threshold searches, sampling designs and sensitivity indices), with the command line's
semantics: options are the CLI's flags with underscores, specs are the same TOML, errors
carry the same messages. Tables are pyarrow.Table objects handed over through the Arrow C
stream interface, without a copy: `.to_pandas()` and `polars.from_arrow(...)` take them as
they are. Simulations run with the GIL released, on every core.
"""

from os import PathLike
from typing import Any, Mapping

import pyarrow

__version__: str

class SpecError(ValueError):
    """A sweep spec is invalid: every problem at once, each with its key, line and allowed range."""

class RollsweepError(RuntimeError):
    """The engine could not do what was asked (I/O, a locked or foreign results directory, ...)."""

def sim(*, trace: bool = False, **options: Any) -> dict[str, Any]:
    """One simulation; the same keys and values as `rollsweep sim --json`.

    Options are the `sim` flags with underscores: `case=2`, `manoeuvre="fishhook"`,
    `speed_kmh=70`, `height_m=0.6`, `vehicle="bmw_320i"` (or a vehicle file),
    `set={"spring_front_n_per_m": 40000}` (any vehicle, manoeuvre or driver parameter:
    `set={"dwell_s": 0.3}`; `params()` lists them), `integrator="rk4"`, `dt_s=0.002`,
    `kinematics="paper"`, `t_end_s=8`, `continue_after_rollover=True`, ...
    `manoeuvre="iso3888-2"` is the closed-loop lane change: a driver steers
    (`preview_time_s`, `lead_time_s`, `driver_gain`, `steer_lag_s`,
    `handwheel_rate_limit_deg_s`, `handwheel_limit_deg`, `reaction_delay_s`,
    `direction="right"`), and the result has "lane" (passed, cone_strikes, ...).
    `trace=True` adds the time history under "trace" as a pyarrow.Table, at
    `trace_rate_hz` (default 100). A bad option raises ValueError naming it and its
    allowed range.
    """

def threshold(**options: Any) -> dict[str, Any]:
    """One threshold search; the same keys and values as `rollsweep threshold --json`.

    Options are the `threshold` flags with underscores: the `sim` options for the fixed
    parameters, and `axis="speed_kmh"`, `range=[40, 200]`, `tolerance=0.05`,
    `criterion="rollover" | "wheel_lift" | "ri_at_least" | "cone_strike"`, `ri_at_least=0.9`,
    `scan_points=17`. The result has `status` (found / not_reached / failed), `value`,
    `bracket`, `simulations`, the peaks at the threshold and the static measures.
    """

def lane_change(standard: str, **options: Any) -> dict[str, Any]:
    """The highest entry speed that passes an ISO 3888 track; as `rollsweep lane-change --json`.

    `standard` is "iso3888-1" or "iso3888-2". Options are the `lane-change` flags with
    underscores: `vehicle="vw_vanagon"`, `set={"friction_scale": 0.8}`, the driver's
    (`preview_time_s=0.45`, `lead_time_s=0.2`, ...), `direction="right"`,
    `range_kmh=[20, 160]`, `tolerance_kmh=0.1`, and `chart="path.png"` to draw the path
    through the cones. The result has `highest_passing_kmh`, `first_failing_kmh`, the
    gates under `course`, and the runs either side under `passing` and `failing`, each
    with its path as a pyarrow.Table under "trace".
    """

def calibrate(**options: Any) -> dict[str, Any]:
    """The value of `parameter` in `range` that makes a run's `metric` equal `target`.

    The same keys and values as `rollsweep calibrate --json`, e.g.
    `calibrate(case=2, parameter="amplitude_deg", metric="peak_roll_deg", target=5.47,
    range=[1, 15])`; when no value is found, `status` and `message` say why.
    """

def sweep(
    spec: str | PathLike[str] | Mapping[str, Any],
    out: str | PathLike[str] | None = None,
    threads: int | None = None,
    progress: bool = True,
    max_runs: int = 10_000_000,
) -> pyarrow.Table:
    """Runs a sweep spec: a path to a TOML file, TOML text, or a dict with the TOML's structure.

    With `out`, the dataset is written exactly as `rollsweep sweep --out` writes it
    (resumable: calling again continues) and its main table (runs, thresholds or
    calibrations) is returned. Without it everything stays in memory (traces are not
    kept). `threads` defaults to every core; `progress` shows the bar on a terminal.
    Ctrl-C stops after the chunks under way and raises KeyboardInterrupt; with `out`, what
    was written stays on disk. A bad spec raises SpecError with every problem.
    """

def sensitivity(
    dir: str | PathLike[str],
    metrics: list[str] | None = None,
    resamples: int | None = None,
    confidence: float | None = None,
) -> pyarrow.Table:
    """Sobol' indices (saltelli) or Morris statistics (morris) of a finished sampled dataset.

    As `rollsweep sensitivity DIR`: writes DIR/sensitivity.parquet and returns its rows
    (metric, parameter, s1, s1_conf, st, st_conf, s2, ..., mu_star, sigma, runs,
    censored). Defaults come from the spec's [sensitivity] table.
    """

def vehicles() -> pyarrow.Table:
    """The vehicle library: mass, track, h_cg, SSF, steady-state limits, δ_0.3g and source."""

def params() -> pyarrow.Table:
    """Every vehicle parameter with its unit, default, allowed range and meaning."""
