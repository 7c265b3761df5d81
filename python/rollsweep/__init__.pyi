"""rollsweep: vehicle rollover maps from Python.

The engine itself (the 10-DOF vehicle with the 1987 Magic Formula tyre, parallel sweeps,
threshold searches, sampling designs and sensitivity indices), with the command line's
semantics: options are the CLI's flags with underscores, specs are the same TOML, errors
carry the same messages. Tables are pyarrow.Table objects handed over through the Arrow C
stream interface, without a copy: `.to_pandas()` and `polars.from_arrow(...)` take them as
they are. Simulations run with the GIL released, on every core.

This file is generated from the command line's definitions and the parameter registry
(`rollsweep stubs`); edit those, not this file.
"""

from os import PathLike
from typing import Any, Literal, Mapping, Sequence

import pyarrow

__version__: str

class SpecError(ValueError):
    """A sweep spec is invalid: every problem at once, each with its key, line and allowed range."""

class RollsweepError(RuntimeError):
    """The engine could not do what was asked (I/O, a locked or foreign results directory, ...)."""

def sim(
    *,
    trace: bool = False,
    case: int | None = None,
    manoeuvre: Literal["case1", "case2", "case3", "ramp", "sine", "table", "slowly_increasing_steer", "step_steer", "sine_with_dwell", "double_lane_change", "fishhook", "iso3888_1", "iso3888_2", "braking_in_turn"] | None = None,
    amplitude_deg: float | None = None,
    start_s: float | None = None,
    duration_s: float | None = None,
    frequency_hz: float | None = None,
    cycles: float | None = None,
    table: str | PathLike[str] | None = None,
    handwheel_amplitude_deg: float | None = None,
    amplitude_x_delta03g: float | None = None,
    handwheel_rate_deg_s: float | None = None,
    dwell_s: float | None = None,
    reversal: Literal["fixed", "roll_rate"] | None = None,
    roll_rate_trigger_deg_s: float | None = None,
    hold_s: float | None = None,
    pause_s: float | None = None,
    speed: Literal["constant", "coast", "brake", "hold"] | None = None,
    speed_start_s: float | None = None,
    brake_decel_g: float | None = None,
    brake_ramp_s: float | None = None,
    hold_gain_per_s: float | None = None,
    hold_integral_gain_per_s2: float | None = None,
    air_density_kg_m3: float | None = None,
    direction: Literal["left", "right"] | None = None,
    preview_time_s: float | None = None,
    driver_gain: float | None = None,
    lead_time_s: float | None = None,
    steer_lag_s: float | None = None,
    handwheel_rate_limit_deg_s: float | None = None,
    handwheel_limit_deg: float | None = None,
    reaction_delay_s: float | None = None,
    vehicle: str | None = None,
    speed_kmh: float | None = None,
    kinematics: Literal["body", "paper"] | None = None,
    kernel: Literal["simd", "scalar"] | None = None,
    height_m: float | None = None,
    friction_scale: float | None = None,
    set: Mapping[str, float | str] | None = None,
    integrator: Literal["rk4", "dopri5"] | None = None,
    dt_s: float | None = None,
    rtol: float | None = None,
    h_max_s: float | None = None,
    t_end_s: float | None = None,
    continue_after_rollover: bool = False,
    trace_rate_hz: float | None = None,
) -> dict[str, Any]:
    """One simulation; the same keys and values as `rollsweep sim --json`.

    `trace=True` adds the time history under "trace" as a pyarrow.Table, at
    `trace_rate_hz`. `set={"spring_front_n_per_m": 40000}` sets any vehicle, manoeuvre or
    driver parameter (`params()` lists them). `manoeuvre="iso3888-2"` is the closed-loop
    lane change, and the result then has "lane" (passed, cone_strikes, ...). A bad value
    raises ValueError naming it and its allowed range; an unknown keyword raises TypeError
    naming the closest valid one.

    Keyword arguments (`None`: the command's default):

    - `case`: The paper's steering case (1, 2: J-turns; 3: sine); default 1
    - `manoeuvre`: The steering input (case1, case2 and case3 are the same as --case 1, 2 and 3)
    - `amplitude_deg`: deg, a number in [-90, 90]: Peak road-wheel angle (deg, positive = left). Cases default to their calibrated values
    - `start_s`: s, a number in [0, 3600]: Start of the ramp or sine (s) [default 1]
    - `duration_s`: s, a number in [0, 3600]: Ramp duration (s) [default 1]
    - `frequency_hz`: Hz, a number in (0, 100]: Sine frequency (Hz) [default 0.5]
    - `cycles`: 1, a number in (0, 1000]: Number of sine periods [default 1]
    - `table`: CSV steering table for --manoeuvre table (columns t_s, delta_deg)
    - `handwheel_amplitude_deg`: deg, a number in [-1440, 1440]: The amplitude as a handwheel angle (deg), instead of --amplitude-deg
    - `amplitude_x_delta03g`: 1, a number in [-100, 100]: The amplitude as a multiple of the vehicle's δ_0.3g (e.g. 6.5, the NHTSA default)
    - `handwheel_rate_deg_s`: deg/s, a number in (0, 10000]: Handwheel rate of a ramp or steer (deg/s)
    - `dwell_s`: s, a number in [0, 60]: Dwell (s): of the sine with dwell, or of a fixed-dwell fishhook
    - `reversal`: How the fishhook reverses [default: roll-rate]
    - `roll_rate_trigger_deg_s`: deg/s, a number in [0, 100]: The fishhook's roll-rate trigger (deg/s) [default: 1.5]
    - `hold_s`: s, a number in [0, 3600]: The fishhook's hold at −A (s) [default: 3]
    - `pause_s`: s, a number in [0, 3600]: The double lane change's pause (s) [default: 1]
    - `speed`: How forward speed evolves [default: constant]
    - `speed_start_s`: s, a number in [0, 3600]: When a coast releases the throttle or a brake begins (s) [default: 1]
    - `brake_decel_g`: g, a number in [0, 3]: Braking demand, as a deceleration of the whole vehicle (g) [default: 0.5]
    - `brake_ramp_s`: s, a number in [0, 60]: Time for the braking demand to reach full (s) [default: 0.2]
    - `hold_gain_per_s`: 1/s, a number in [0, 100]: Speed controller's proportional gain (1/s) [default: 2]
    - `hold_integral_gain_per_s2`: 1/s^2, a number in [0, 100]: Speed controller's integral gain (1/s²) [default: 0.5]
    - `air_density_kg_m3`: kg/m^3, a number in (0, 10]: Air density for the aerodynamic drag, where speed is a state (kg/m³) [default: 1.225]
    - `direction`: ISO 3888: the first lane change's direction [default: left]
    - `preview_time_s`: s, a number in (0, 5]: ISO 3888 driver: preview time (s) [default: 0.45]
    - `driver_gain`: 1, a number in (0, 10]: ISO 3888 driver: gain on the steady-turn preview gain [default: 1]
    - `lead_time_s`: s, a number in [0, 2]: ISO 3888 driver: lead time on the preview error (s) [default: 0.2]
    - `steer_lag_s`: s, a number in (0, 1]: ISO 3888 driver: steering lag (s) [default: 0.05]
    - `handwheel_rate_limit_deg_s`: deg/s, a number in (0, 5000]: ISO 3888 driver: largest handwheel rate (deg/s) [default: 1000]
    - `handwheel_limit_deg`: deg, a number in (0, 1440]: ISO 3888 driver: largest handwheel angle (deg) [default: 540]
    - `reaction_delay_s`: s, a number in [0, 1]: ISO 3888 driver: reaction delay (s) [default: 0]
    - `vehicle`: The vehicle: paper_sedan (default), ford_escort, bmw_320i, vw_vanagon, paper_sedan_mf61, vw_vanagon_mf52, or a .toml file
    - `speed_kmh`: km/h, a number in (0, 500]: Forward speed (km/h) [default: 60]
    - `kinematics`: Lateral kinematics [default: body]
    - `kernel`: How the tyres are evaluated [default: simd]
    - `height_m`: m, a number in [0, 10]: Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan]
    - `friction_scale`: -, a number in (0, 10]: Peak-friction scale of the tyre (λμ) [default 1]
    - `set`: Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g. --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them)
    - `integrator`: Integration method [default: dopri5; rk4 if --dt-s is given]
    - `dt_s`: s, a number in (0, 0.1]: RK4 step (s) [default: 0.005]
    - `rtol`: 1, a number in [1e-14, 0.01]: Dormand–Prince relative tolerance [default: 0.000001]
    - `h_max_s`: s, a number in (0, 1]: Dormand–Prince largest step (s) [default: 0.1]
    - `t_end_s`: s, a number in (0, 3600]: Simulated duration (s) [default: 12]
    - `continue_after_rollover`: Keep integrating after rollover (the model is not valid past it)
    - `trace_rate_hz`: Hz, a number in (0, 100000]: Trace output rate (Hz) [default: 100]
    """

def threshold(
    *,
    case: int | None = None,
    manoeuvre: Literal["case1", "case2", "case3", "ramp", "sine", "table", "slowly_increasing_steer", "step_steer", "sine_with_dwell", "double_lane_change", "fishhook", "iso3888_1", "iso3888_2", "braking_in_turn"] | None = None,
    amplitude_deg: float | None = None,
    start_s: float | None = None,
    duration_s: float | None = None,
    frequency_hz: float | None = None,
    cycles: float | None = None,
    table: str | PathLike[str] | None = None,
    handwheel_amplitude_deg: float | None = None,
    amplitude_x_delta03g: float | None = None,
    handwheel_rate_deg_s: float | None = None,
    dwell_s: float | None = None,
    reversal: Literal["fixed", "roll_rate"] | None = None,
    roll_rate_trigger_deg_s: float | None = None,
    hold_s: float | None = None,
    pause_s: float | None = None,
    speed: Literal["constant", "coast", "brake", "hold"] | None = None,
    speed_start_s: float | None = None,
    brake_decel_g: float | None = None,
    brake_ramp_s: float | None = None,
    hold_gain_per_s: float | None = None,
    hold_integral_gain_per_s2: float | None = None,
    air_density_kg_m3: float | None = None,
    direction: Literal["left", "right"] | None = None,
    preview_time_s: float | None = None,
    driver_gain: float | None = None,
    lead_time_s: float | None = None,
    steer_lag_s: float | None = None,
    handwheel_rate_limit_deg_s: float | None = None,
    handwheel_limit_deg: float | None = None,
    reaction_delay_s: float | None = None,
    vehicle: str | None = None,
    speed_kmh: float | None = None,
    kinematics: Literal["body", "paper"] | None = None,
    kernel: Literal["simd", "scalar"] | None = None,
    height_m: float | None = None,
    friction_scale: float | None = None,
    set: Mapping[str, float | str] | None = None,
    integrator: Literal["rk4", "dopri5"] | None = None,
    dt_s: float | None = None,
    rtol: float | None = None,
    h_max_s: float | None = None,
    t_end_s: float | None = None,
    continue_after_rollover: bool = False,
    axis: str | None = None,
    range: Sequence[float] | None = None,
    tolerance: float | None = None,
    criterion: Literal["rollover", "wheel_lift", "ri_at_least", "cone_strike"] | None = None,
    ri_at_least: float | None = None,
    scan_points: int | None = None,
) -> dict[str, Any]:
    """One threshold search; the same keys and values as `rollsweep threshold --json`.

    The `sim` keywords fix the other parameters. The result has `status` (found /
    below_range / not_reached / failed), `value`, `bracket`, `simulations`, the peaks at
    the threshold and the static measures. `below_range` means the criterion is met
    already at the range's start: `value` is None and `bracket` is [None, start], the
    bound the threshold is at or below.

    Keyword arguments (`None`: the command's default):

    - `case`: The paper's steering case (1, 2: J-turns; 3: sine); default 1
    - `manoeuvre`: The steering input (case1, case2 and case3 are the same as --case 1, 2 and 3)
    - `amplitude_deg`: deg, a number in [-90, 90]: Peak road-wheel angle (deg, positive = left). Cases default to their calibrated values
    - `start_s`: s, a number in [0, 3600]: Start of the ramp or sine (s) [default 1]
    - `duration_s`: s, a number in [0, 3600]: Ramp duration (s) [default 1]
    - `frequency_hz`: Hz, a number in (0, 100]: Sine frequency (Hz) [default 0.5]
    - `cycles`: 1, a number in (0, 1000]: Number of sine periods [default 1]
    - `table`: CSV steering table for --manoeuvre table (columns t_s, delta_deg)
    - `handwheel_amplitude_deg`: deg, a number in [-1440, 1440]: The amplitude as a handwheel angle (deg), instead of --amplitude-deg
    - `amplitude_x_delta03g`: 1, a number in [-100, 100]: The amplitude as a multiple of the vehicle's δ_0.3g (e.g. 6.5, the NHTSA default)
    - `handwheel_rate_deg_s`: deg/s, a number in (0, 10000]: Handwheel rate of a ramp or steer (deg/s)
    - `dwell_s`: s, a number in [0, 60]: Dwell (s): of the sine with dwell, or of a fixed-dwell fishhook
    - `reversal`: How the fishhook reverses [default: roll-rate]
    - `roll_rate_trigger_deg_s`: deg/s, a number in [0, 100]: The fishhook's roll-rate trigger (deg/s) [default: 1.5]
    - `hold_s`: s, a number in [0, 3600]: The fishhook's hold at −A (s) [default: 3]
    - `pause_s`: s, a number in [0, 3600]: The double lane change's pause (s) [default: 1]
    - `speed`: How forward speed evolves [default: constant]
    - `speed_start_s`: s, a number in [0, 3600]: When a coast releases the throttle or a brake begins (s) [default: 1]
    - `brake_decel_g`: g, a number in [0, 3]: Braking demand, as a deceleration of the whole vehicle (g) [default: 0.5]
    - `brake_ramp_s`: s, a number in [0, 60]: Time for the braking demand to reach full (s) [default: 0.2]
    - `hold_gain_per_s`: 1/s, a number in [0, 100]: Speed controller's proportional gain (1/s) [default: 2]
    - `hold_integral_gain_per_s2`: 1/s^2, a number in [0, 100]: Speed controller's integral gain (1/s²) [default: 0.5]
    - `air_density_kg_m3`: kg/m^3, a number in (0, 10]: Air density for the aerodynamic drag, where speed is a state (kg/m³) [default: 1.225]
    - `direction`: ISO 3888: the first lane change's direction [default: left]
    - `preview_time_s`: s, a number in (0, 5]: ISO 3888 driver: preview time (s) [default: 0.45]
    - `driver_gain`: 1, a number in (0, 10]: ISO 3888 driver: gain on the steady-turn preview gain [default: 1]
    - `lead_time_s`: s, a number in [0, 2]: ISO 3888 driver: lead time on the preview error (s) [default: 0.2]
    - `steer_lag_s`: s, a number in (0, 1]: ISO 3888 driver: steering lag (s) [default: 0.05]
    - `handwheel_rate_limit_deg_s`: deg/s, a number in (0, 5000]: ISO 3888 driver: largest handwheel rate (deg/s) [default: 1000]
    - `handwheel_limit_deg`: deg, a number in (0, 1440]: ISO 3888 driver: largest handwheel angle (deg) [default: 540]
    - `reaction_delay_s`: s, a number in [0, 1]: ISO 3888 driver: reaction delay (s) [default: 0]
    - `vehicle`: The vehicle: paper_sedan (default), ford_escort, bmw_320i, vw_vanagon, paper_sedan_mf61, vw_vanagon_mf52, or a .toml file
    - `speed_kmh`: km/h, a number in (0, 500]: Forward speed (km/h) [default: 60]
    - `kinematics`: Lateral kinematics [default: body]
    - `kernel`: How the tyres are evaluated [default: simd]
    - `height_m`: m, a number in [0, 10]: Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan]
    - `friction_scale`: -, a number in (0, 10]: Peak-friction scale of the tyre (λμ) [default 1]
    - `set`: Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g. --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them)
    - `integrator`: Integration method [default: dopri5; rk4 if --dt-s is given]
    - `dt_s`: s, a number in (0, 0.1]: RK4 step (s) [default: 0.005]
    - `rtol`: 1, a number in [1e-14, 0.01]: Dormand–Prince relative tolerance [default: 0.000001]
    - `h_max_s`: s, a number in (0, 1]: Dormand–Prince largest step (s) [default: 0.1]
    - `t_end_s`: s, a number in (0, 3600]: Simulated duration (s) [default: 12]
    - `continue_after_rollover`: Keep integrating after rollover (the model is not valid past it)
    - `axis`: The searched parameter: speed_kmh, amplitude_deg, height_m, or any numeric parameter [default: speed_kmh]
    - `range`: Search range
    - `tolerance`: Width of the final bracket, in the axis's unit [default: 1/1000 of the range]
    - `criterion`: What counts as reaching the threshold [default: rollover]
    - `ri_at_least`: The |RI| level for --criterion ri-at-least
    - `scan_points`: Points of the coarse scan that brackets the first crossing [default: 17]
    """

def calibrate(
    *,
    case: int | None = None,
    manoeuvre: Literal["case1", "case2", "case3", "ramp", "sine", "table", "slowly_increasing_steer", "step_steer", "sine_with_dwell", "double_lane_change", "fishhook", "iso3888_1", "iso3888_2", "braking_in_turn"] | None = None,
    amplitude_deg: float | None = None,
    start_s: float | None = None,
    duration_s: float | None = None,
    frequency_hz: float | None = None,
    cycles: float | None = None,
    table: str | PathLike[str] | None = None,
    handwheel_amplitude_deg: float | None = None,
    amplitude_x_delta03g: float | None = None,
    handwheel_rate_deg_s: float | None = None,
    dwell_s: float | None = None,
    reversal: Literal["fixed", "roll_rate"] | None = None,
    roll_rate_trigger_deg_s: float | None = None,
    hold_s: float | None = None,
    pause_s: float | None = None,
    speed: Literal["constant", "coast", "brake", "hold"] | None = None,
    speed_start_s: float | None = None,
    brake_decel_g: float | None = None,
    brake_ramp_s: float | None = None,
    hold_gain_per_s: float | None = None,
    hold_integral_gain_per_s2: float | None = None,
    air_density_kg_m3: float | None = None,
    direction: Literal["left", "right"] | None = None,
    preview_time_s: float | None = None,
    driver_gain: float | None = None,
    lead_time_s: float | None = None,
    steer_lag_s: float | None = None,
    handwheel_rate_limit_deg_s: float | None = None,
    handwheel_limit_deg: float | None = None,
    reaction_delay_s: float | None = None,
    vehicle: str | None = None,
    speed_kmh: float | None = None,
    kinematics: Literal["body", "paper"] | None = None,
    kernel: Literal["simd", "scalar"] | None = None,
    height_m: float | None = None,
    friction_scale: float | None = None,
    set: Mapping[str, float | str] | None = None,
    integrator: Literal["rk4", "dopri5"] | None = None,
    dt_s: float | None = None,
    rtol: float | None = None,
    h_max_s: float | None = None,
    t_end_s: float | None = None,
    continue_after_rollover: bool = False,
    parameter: str | None = None,
    metric: str | None = None,
    target: float | None = None,
    range: Sequence[float] | None = None,
    tolerance: float | None = None,
) -> dict[str, Any]:
    """The value of `parameter` in `range` that makes a run's `metric` equal `target`.

    The same keys and values as `rollsweep calibrate --json`, e.g.
    `calibrate(case=2, parameter="amplitude_deg", metric="peak_roll_deg", target=5.47,
    range=[1, 15])`; when no value is found, `status` and `message` say why.

    Keyword arguments (`None`: the command's default):

    - `case`: The paper's steering case (1, 2: J-turns; 3: sine); default 1
    - `manoeuvre`: The steering input (case1, case2 and case3 are the same as --case 1, 2 and 3)
    - `amplitude_deg`: deg, a number in [-90, 90]: Peak road-wheel angle (deg, positive = left). Cases default to their calibrated values
    - `start_s`: s, a number in [0, 3600]: Start of the ramp or sine (s) [default 1]
    - `duration_s`: s, a number in [0, 3600]: Ramp duration (s) [default 1]
    - `frequency_hz`: Hz, a number in (0, 100]: Sine frequency (Hz) [default 0.5]
    - `cycles`: 1, a number in (0, 1000]: Number of sine periods [default 1]
    - `table`: CSV steering table for --manoeuvre table (columns t_s, delta_deg)
    - `handwheel_amplitude_deg`: deg, a number in [-1440, 1440]: The amplitude as a handwheel angle (deg), instead of --amplitude-deg
    - `amplitude_x_delta03g`: 1, a number in [-100, 100]: The amplitude as a multiple of the vehicle's δ_0.3g (e.g. 6.5, the NHTSA default)
    - `handwheel_rate_deg_s`: deg/s, a number in (0, 10000]: Handwheel rate of a ramp or steer (deg/s)
    - `dwell_s`: s, a number in [0, 60]: Dwell (s): of the sine with dwell, or of a fixed-dwell fishhook
    - `reversal`: How the fishhook reverses [default: roll-rate]
    - `roll_rate_trigger_deg_s`: deg/s, a number in [0, 100]: The fishhook's roll-rate trigger (deg/s) [default: 1.5]
    - `hold_s`: s, a number in [0, 3600]: The fishhook's hold at −A (s) [default: 3]
    - `pause_s`: s, a number in [0, 3600]: The double lane change's pause (s) [default: 1]
    - `speed`: How forward speed evolves [default: constant]
    - `speed_start_s`: s, a number in [0, 3600]: When a coast releases the throttle or a brake begins (s) [default: 1]
    - `brake_decel_g`: g, a number in [0, 3]: Braking demand, as a deceleration of the whole vehicle (g) [default: 0.5]
    - `brake_ramp_s`: s, a number in [0, 60]: Time for the braking demand to reach full (s) [default: 0.2]
    - `hold_gain_per_s`: 1/s, a number in [0, 100]: Speed controller's proportional gain (1/s) [default: 2]
    - `hold_integral_gain_per_s2`: 1/s^2, a number in [0, 100]: Speed controller's integral gain (1/s²) [default: 0.5]
    - `air_density_kg_m3`: kg/m^3, a number in (0, 10]: Air density for the aerodynamic drag, where speed is a state (kg/m³) [default: 1.225]
    - `direction`: ISO 3888: the first lane change's direction [default: left]
    - `preview_time_s`: s, a number in (0, 5]: ISO 3888 driver: preview time (s) [default: 0.45]
    - `driver_gain`: 1, a number in (0, 10]: ISO 3888 driver: gain on the steady-turn preview gain [default: 1]
    - `lead_time_s`: s, a number in [0, 2]: ISO 3888 driver: lead time on the preview error (s) [default: 0.2]
    - `steer_lag_s`: s, a number in (0, 1]: ISO 3888 driver: steering lag (s) [default: 0.05]
    - `handwheel_rate_limit_deg_s`: deg/s, a number in (0, 5000]: ISO 3888 driver: largest handwheel rate (deg/s) [default: 1000]
    - `handwheel_limit_deg`: deg, a number in (0, 1440]: ISO 3888 driver: largest handwheel angle (deg) [default: 540]
    - `reaction_delay_s`: s, a number in [0, 1]: ISO 3888 driver: reaction delay (s) [default: 0]
    - `vehicle`: The vehicle: paper_sedan (default), ford_escort, bmw_320i, vw_vanagon, paper_sedan_mf61, vw_vanagon_mf52, or a .toml file
    - `speed_kmh`: km/h, a number in (0, 500]: Forward speed (km/h) [default: 60]
    - `kinematics`: Lateral kinematics [default: body]
    - `kernel`: How the tyres are evaluated [default: simd]
    - `height_m`: m, a number in [0, 10]: Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan]
    - `friction_scale`: -, a number in (0, 10]: Peak-friction scale of the tyre (λμ) [default 1]
    - `set`: Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g. --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them)
    - `integrator`: Integration method [default: dopri5; rk4 if --dt-s is given]
    - `dt_s`: s, a number in (0, 0.1]: RK4 step (s) [default: 0.005]
    - `rtol`: 1, a number in [1e-14, 0.01]: Dormand–Prince relative tolerance [default: 0.000001]
    - `h_max_s`: s, a number in (0, 1]: Dormand–Prince largest step (s) [default: 0.1]
    - `t_end_s`: s, a number in (0, 3600]: Simulated duration (s) [default: 12]
    - `continue_after_rollover`: Keep integrating after rollover (the model is not valid past it)
    - `parameter`: The calibrated parameter (any numeric parameter, e.g. amplitude_deg)
    - `metric`: The run metric to match (peak_roll_deg, peak_ri, peak_ay_g, ...)
    - `target`: Its target value
    - `range`: Search range of the parameter
    - `tolerance`: Bracket width to stop at [default: 1e-7 of the range]
    """

def lane_change(
    standard: Literal["iso3888-1", "iso3888-2"],
    *,
    vehicle: str | None = None,
    direction: Literal["left", "right"] | None = None,
    preview_time_s: float | None = None,
    driver_gain: float | None = None,
    lead_time_s: float | None = None,
    steer_lag_s: float | None = None,
    handwheel_rate_limit_deg_s: float | None = None,
    handwheel_limit_deg: float | None = None,
    reaction_delay_s: float | None = None,
    range_kmh: Sequence[float] | None = None,
    tolerance_kmh: float | None = None,
    speed: Literal["constant", "coast"] | None = None,
    height_m: float | None = None,
    friction_scale: float | None = None,
    set: Mapping[str, float | str] | None = None,
    out: str | PathLike[str] | None = None,
) -> dict[str, Any]:
    """The highest entry speed that passes an ISO 3888 track; as `rollsweep lane-change --json`.

    The result has `highest_passing_kmh`, `first_failing_kmh`, the gates under `course`,
    and the runs either side under `passing` and `failing`, each with its path as a
    pyarrow.Table under "trace". `out="path.png"` also draws the path through the cones.

    Keyword arguments (`None`: the command's default):

    - `vehicle`: The vehicle: a library name or a vehicle file [default: paper_sedan]
    - `direction`: ISO 3888: the first lane change's direction [default: left]
    - `preview_time_s`: s, a number in (0, 5]: ISO 3888 driver: preview time (s) [default: 0.45]
    - `driver_gain`: 1, a number in (0, 10]: ISO 3888 driver: gain on the steady-turn preview gain [default: 1]
    - `lead_time_s`: s, a number in [0, 2]: ISO 3888 driver: lead time on the preview error (s) [default: 0.2]
    - `steer_lag_s`: s, a number in (0, 1]: ISO 3888 driver: steering lag (s) [default: 0.05]
    - `handwheel_rate_limit_deg_s`: deg/s, a number in (0, 5000]: ISO 3888 driver: largest handwheel rate (deg/s) [default: 1000]
    - `handwheel_limit_deg`: deg, a number in (0, 1440]: ISO 3888 driver: largest handwheel angle (deg) [default: 540]
    - `reaction_delay_s`: s, a number in [0, 1]: ISO 3888 driver: reaction delay (s) [default: 0]
    - `range_kmh`: Entry speeds searched (km/h) [default: 20 160]
    - `tolerance_kmh`: Bracket width to stop at (km/h) [default: 0.1]
    - `speed`: The speed: constant, or a coast from gate 1, as the standards' throttle release [default: constant]
    - `height_m`: m, a number in [0, 10]: Sprung CG to roll axis, h (m) [default: the vehicle's; 0.55 for paper_sedan]
    - `friction_scale`: -, a number in (0, 10]: Peak-friction scale of the tyre (λμ) [default 1]
    - `set`: Set any vehicle, manoeuvre or driver parameter by name (repeatable), e.g. --set spring_front_n_per_m=60000 or --set dwell_s=0.3 (`rollsweep params` lists them)
    - `out` (also `chart`): Also draw the path through the cones (.png or .svg)
    """

def tyre(
    file: str | PathLike[str],
    *,
    fz_n: float | Sequence[float] | None = None,
    slip_deg: float | Sequence[float] | None = None,
    camber_deg: float | Sequence[float] | None = None,
    pressure_kpa: float | Sequence[float] | None = None,
    chart: str | PathLike[str] | None = None,
) -> dict[str, Any]:
    """A tyre property file (.tir, MF 5.2/6.1/6.2) evaluated; as `rollsweep tyre --json`.

    Every combination of the lists `fz_n`, `slip_deg`, `camber_deg` and `pressure_kpa` is a
    point under "points" (fy_n, mx_nm, mz_nm, ISO-W signs); "loads" has the cornering
    stiffness and friction at each load. `chart="x.png"` also draws F_y and M_z against
    slip angle, one line per load.

    Keyword arguments (`None`: the command's default):

    - `fz_n`: Vertical loads (N), repeated or comma separated [default: the file's FNOMIN]
    - `slip_deg`: Slip angles (deg), repeated or comma separated [default: -15 to 15 in steps of 1]
    - `camber_deg`: Inclination angles (deg), repeated or comma separated [default: 0]
    - `pressure_kpa`: Inflation pressures (kPa), repeated or comma separated [default: the file's NOMPRES]
    - `chart`: Also draw F_y and M_z against slip angle, one line per load (.png or .svg; without --fz-n, at 0.5, 1, 1.5 and 2 × FNOMIN)
    """

def sweep(
    spec: str | PathLike[str] | Mapping[str, Any],
    out: str | PathLike[str] | None = None,
    threads: int | None = None,
    progress: bool = True,
    max_runs: int = 10_000_000,
    shard: tuple[int, int] | None = None,
) -> pyarrow.Table | None:
    """Runs a sweep spec: a path to a TOML file, TOML text, or a dict with the TOML's structure.

    With `out`, the dataset is written exactly as `rollsweep sweep --out` writes it
    (resumable: calling again continues) and its main table (runs, thresholds or
    calibrations) is returned. Without it everything stays in memory (traces are not
    kept). `threads` defaults to every core; `progress` shows the bar on a terminal.
    `shard=(i, n)` (with `out`) computes shard i of n exactly as `rollsweep sweep --shard
    i/n` does and returns None; `merge(out)` then makes the table. Ctrl-C stops after the
    chunks under way and raises KeyboardInterrupt; with `out`, what was written stays on
    disk. A bad spec raises SpecError with every problem.
    """

class Plan:
    """A validated sweep spec, not run: what `rollsweep plan` reports."""

    name: str
    """The sweep's name."""
    runs: int
    """Items in the plan (runs, threshold searches or calibrations)."""
    items: str
    """What one item is: `runs`, `searches` or `calibrations`."""
    spec_hash: str
    """SHA-256 of the resolved spec, which names its datasets."""
    estimate: dict[str, Any]
    """The estimate of `rollsweep plan --json`: `wall_s`, `rhs_per_run`, `runs_bytes`, ..."""

    def shards(self, n: int) -> list[tuple[int, int]]:
        """The n shards as `(i, n)` pairs, each what `sweep(spec, out, shard=(i, n))` takes."""

def plan(
    spec: str | PathLike[str] | Mapping[str, Any],
    threads: int | None = None,
    max_runs: int = 10_000_000,
) -> Plan:
    """The spec checked and planned as `rollsweep plan` does, without running anything."""

def merge(out: str | PathLike[str]) -> pyarrow.Table:
    """The shards of a sweep in `out` merged into its final table, as `rollsweep merge` does."""

def report(dir: str | PathLike[str], out: str | PathLike[str] | None = None) -> str:
    """The results directory's self-contained HTML page, as `rollsweep report` writes it; its path."""

def runs(
    spec: str | PathLike[str] | Mapping[str, Any],
    indices: Sequence[int],
    threads: int | None = None,
    max_runs: int = 10_000_000,
) -> pyarrow.Table:
    """The items `indices` of the spec's plan computed in memory, without a directory.

    The rows its table would hold at those indices, in the order given: what a
    `dask.dataframe` or a Ray Data pipeline maps over.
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

def vehicles(vehicle: str | PathLike[str] | list[str | PathLike[str]] | None = None) -> pyarrow.Table:
    """The vehicle library, or the vehicles `vehicle` names (vehicle files or library names).

    As `rollsweep vehicles [--vehicle FILE ...] --json`: mass, track, height_m (sprung CG
    above the roll axis), h_cg (whole vehicle's CG above the ground), SSF, the tilt-table
    threshold, the friction limit, δ_0.3g and source, one row per vehicle.
    """

def params() -> pyarrow.Table:
    """Every parameter with its unit, default, allowed range and meaning."""
