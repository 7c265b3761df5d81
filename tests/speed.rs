//! Forward speed as a state, against closed forms: the coast-down with rolling resistance
//! and quadratic drag, straight braking below and above the friction limit with its load
//! transfer, the cornering drag of a steady turn, and the energy balance.

use rollsweep::integrate::Method;
use rollsweep::model::library;
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::speed::{SpeedMode, SpeedProgram};
use rollsweep::model::tir::TyreFile;
use rollsweep::model::turn::{steady_turn, Condition};
use rollsweep::model::vehicle::{ix, Drive, Kinematics, Vehicle, DEFAULT_AIR_DENSITY_KG_M3, N_STATES};
use rollsweep::sim::{simulate, RunInput, RunOutput, SimConfig};

const TIGHT: Method = Method::Dopri5 { rtol: 1e-10, h_max_s: 0.02 };

fn straight(vehicle: VehicleParams, speed_kmh: f64, program: SpeedProgram, t_end_s: f64) -> RunOutput {
    let config = SimConfig {
        t_end_s,
        method: TIGHT,
        speed: program,
        trace_rate_hz: Some(100.0),
        ..SimConfig::default()
    };
    let input = RunInput { vehicle, manoeuvre: Manoeuvre::Case1 { amplitude_rad: 0.0 }, speed_kmh, config };
    simulate(&input).unwrap()
}

fn program(mode: SpeedMode, start_s: f64) -> SpeedProgram {
    SpeedProgram { mode, start_s, ..SpeedProgram::CONSTANT }
}

fn speed_trace(out: &RunOutput) -> (Vec<f64>, Vec<f64>) {
    let trace = out.trace.as_ref().unwrap();
    let t = trace.column("t_s").unwrap().to_vec();
    let v = trace.column("speed_kmh").unwrap().iter().map(|v| v / 3.6).collect();
    (t, v)
}

/// u(t) = √(a/b)·tan(atan(u₀√(b/a)) − √(ab)·t) with a = f_r g, b = ρ C_d A / (2m).
#[test]
fn a_coast_down_follows_the_closed_form() {
    let p = VehicleParams { rolling_resistance: 0.015, drag_area_m2: 0.8, ..Default::default() };
    let (u0, start) = (100.0 / 3.6, 0.5);
    let out = straight(p.clone(), 100.0, program(SpeedMode::Coast, start), 20.0);
    let a = p.rolling_resistance * p.gravity_m_per_s2;
    let b = DEFAULT_AIR_DENSITY_KG_M3 * p.drag_area_m2 / (2.0 * p.total_mass_kg());
    let closed = |t: f64| match t <= start {
        true => u0,
        false => (a / b).sqrt() * ((u0 * (b / a).sqrt()).atan() - (a * b).sqrt() * (t - start)).tan(),
    };
    let (t, v) = speed_trace(&out);
    let worst = t.iter().zip(&v).map(|(t, v)| (v / closed(*t) - 1.0).abs()).fold(0.0, f64::max);
    // The rolling resistance acts on the tyre loads, which the pitch settling after the
    // release stirs by a few newtons: that, not the integrator, sets the agreement.
    assert!(worst < 2e-6, "coast-down off the closed form by {worst:e}");
    assert!(v.last().unwrap() < &(0.8 * u0), "it slowed: {}", v.last().unwrap());
    let s = out.summary.speed.unwrap();
    assert_eq!(s.final_kmh, *v.last().unwrap() * 3.6);
    assert!(s.stopped_time_s.is_none());
}

/// Below the friction limit the demand is met: u = u₀ − a (t − t₀), and in the steady
/// state the front axle gains m_s a h_θ / L of load.
fn assert_braking_below_the_limit_is_the_demand(p: VehicleParams) {
    let p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..p };
    let decel_g = 0.3;
    let prog = SpeedProgram { brake_ramp_s: 0.0, brake_decel_g: decel_g, ..program(SpeedMode::Brake, 1.0) };
    // The pitch and heave settle at about 3/s: by 8 s of braking they are within 1e-9.
    let out = straight(p.clone(), 108.0, prog, 9.0);
    let a = decel_g * p.gravity_m_per_s2;
    let (t, v) = speed_trace(&out);
    for (t, v) in t.iter().zip(&v) {
        let want = 30.0 - a * (t - 1.0).max(0.0);
        assert!((v - want).abs() < 1e-7 * 30.0, "t {t}: {v} vs {want}");
    }
    let vehicle = Vehicle::new(&p, 30.0, Kinematics::Body);
    let fz = vehicle.tyre_loads_n(&out.final_state);
    let fz0 = vehicle.static_loads_n();
    let front_gain = fz[0] + fz[1] - fz0[0] - fz0[1];
    let want = p.sprung_mass_kg * a * p.height_m / p.wheelbase_m();
    assert!((front_gain / want - 1.0).abs() < 1e-6, "front axle gains {front_gain} N, m a h / L = {want}");
    assert!(out.final_state[ix::THETA] < 0.0, "the nose dives");
}

#[test]
fn straight_braking_below_the_limit_is_the_demand_with_its_load_transfer() {
    assert_braking_below_the_limit_is_the_demand(VehicleParams::default());
}

/// The library vehicle `name` on its shipped property file with every term that gives
/// a side force or a yaw moment at zero slip angle zeroed (S_Hy, S_Vy, S_Vyκ, the
/// trail's S_Ht, the residual torque's offset): otherwise the tyre's conicity steers a
/// straight run, and v_x gains r·v_y and a cornering drag.
fn on_symmetric_file(name: &str, file: &str) -> VehicleParams {
    let zero = ["PHY1", "PHY2", "PVY1", "PVY2", "RVY1", "RVY2", "QHZ1", "QHZ2", "QDZ6", "QDZ7"];
    let path = format!("{}/sweeps/tyres/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).unwrap();
    let text = text
        .lines()
        .map(|l| match l.split('=').next().map(str::trim) {
            Some(k) if zero.contains(&k) => format!("{k} = 0"),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let tyre = TyreFile::of_text(file, &text).unwrap();
    let p = library::named(name).unwrap();
    VehicleParams { tyre_front: Some(tyre.clone()), tyre_rear: Some(tyre), ..p }
}

/// The same on property files: each wheel's slip ratio is solved for its share of the
/// demand, so the demand is met as exactly as on the 1987 tyre.
#[test]
fn straight_braking_on_tyre_files_below_their_limit_is_the_demand_with_its_load_transfer() {
    for (name, file) in [("paper_sedan_mf61", library::MF61_EXAMPLE), ("vw_vanagon_mf52", library::CHRONO_VW)]
    {
        assert_braking_below_the_limit_is_the_demand(on_symmetric_file(name, file));
    }
}

/// Above the front tyres' limit the front axle gives its peak force D_x at its load and
/// the rear its share of the demand: m a = 2 D_x(F_z0,f + m_s a h / (2L)) + 0.3 m g d.
#[test]
fn straight_braking_above_the_front_limit_decelerates_at_the_hand_computed_rate() {
    let mut p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..Default::default() };
    p.tyre.friction_scale = 0.5;
    let demand_g = 0.6;
    let prog = SpeedProgram { brake_ramp_s: 0.0, brake_decel_g: demand_g, ..program(SpeedMode::Brake, 0.2) };
    let out = straight(p.clone(), 126.0, prog, 6.5);
    let (m, g, l) = (p.total_mass_kg(), p.gravity_m_per_s2, p.wheelbase_m());
    let fz0_front = g * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + p.unsprung_mass_front_kg);
    let fz0_rear = g * (p.sprung_mass_kg * p.cg_to_front_axle_m / (2.0 * l) + p.unsprung_mass_rear_kg);
    let b = p.tyre.b;
    let d_x = |fz_n: f64| {
        let k = fz_n * 1e-3;
        (b[0] * k * k + b[1] * k) * 0.5
    };
    let rear = (1.0 - p.brake_front_share) * m * g * demand_g;
    let mut a = demand_g * g;
    for _ in 0..100 {
        let transfer = p.sprung_mass_kg * a * p.height_m / (2.0 * l);
        a = (2.0 * d_x(fz0_front + transfer) + rear) / m;
    }
    let transfer = p.sprung_mass_kg * a * p.height_m / (2.0 * l);
    assert!(0.5 * rear < d_x(fz0_rear - transfer), "the rear stays below its limit");
    assert!(a < 0.95 * demand_g * g, "the front is at its limit: {a} m/s²");
    let (t, v) = speed_trace(&out);
    let at = |s: f64| v[t.iter().position(|t| (*t - s).abs() < 1e-9).unwrap()];
    // Measured after the pitch has settled (it decays at about 3/s).
    let measured = (at(5.5) - at(6.5)) / 1.0;
    assert!((measured / a - 1.0).abs() < 1e-5, "decelerates at {measured} m/s², by hand {a}");
}

/// The largest braking force of `tyre` at load `fz_n`, straight and upright: a scan of
/// the slip ratio over [−1, 0] refined by golden sections, an answer that does not use
/// the solver's peak.
fn braking_peak_n(tyre: &rollsweep::model::tir::Lateral, fz_n: f64) -> f64 {
    let f = |kappa: f64| -tyre.eval_combined(fz_n, kappa, 0.0, 0.0, tyre.inflpres_pa).unwrap().fx_n;
    let best = (0..=1000).map(|i| -(i as f64) / 1000.0).max_by(|a, b| f(*a).total_cmp(&f(*b))).unwrap();
    let (mut a, mut b) = ((best - 1e-3).max(-1.0), (best + 1e-3).min(0.0));
    let r = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-12 {
        let (c, d) = (b - r * (b - a), a + r * (b - a));
        if f(c) >= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b))
}

/// Above every wheel's limit on a property file each wheel gives the peak of its F_x at
/// its load: m a = 2 F_x,peak(F_z0,f + m_s a h / (2L)) + 2 F_x,peak(F_z0,r − m_s a h / (2L)),
/// the peaks scanned from the file's formula by hand.
#[test]
fn straight_braking_on_a_tyre_file_above_its_limit_decelerates_at_its_peak_forces() {
    let p = on_symmetric_file("paper_sedan_mf61", library::MF61_EXAMPLE);
    let p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..p };
    let tyre = p.tyre_front.as_ref().unwrap().model.clone();
    let demand_g = 2.0;
    let prog = SpeedProgram { brake_ramp_s: 0.0, brake_decel_g: demand_g, ..program(SpeedMode::Brake, 0.2) };
    // 300 km/h only so that the car still moves after 5 s at about 1.1 g, when its
    // pitch has settled.
    let out = straight(p.clone(), 300.0, prog, 6.5);
    let (m, g, l) = (p.total_mass_kg(), p.gravity_m_per_s2, p.wheelbase_m());
    let fz0_front = g * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + p.unsprung_mass_front_kg);
    let fz0_rear = g * (p.sprung_mass_kg * p.cg_to_front_axle_m / (2.0 * l) + p.unsprung_mass_rear_kg);
    let mut a = g;
    for _ in 0..100 {
        let transfer = p.sprung_mass_kg * a * p.height_m / (2.0 * l);
        a = 2.0 * (braking_peak_n(&tyre, fz0_front + transfer) + braking_peak_n(&tyre, fz0_rear - transfer))
            / m;
    }
    let transfer = p.sprung_mass_kg * a * p.height_m / (2.0 * l);
    let rear_demand = (1.0 - p.brake_front_share) * m * g * demand_g / 2.0;
    assert!(rear_demand > braking_peak_n(&tyre, fz0_rear - transfer), "the rear is at its limit too");
    let (t, v) = speed_trace(&out);
    let at = |s: f64| v[t.iter().position(|t| (*t - s).abs() < 1e-9).unwrap()];
    // Measured after the pitch has settled (it decays at about 3/s).
    let measured = (at(5.5) - at(6.5)) / 1.0;
    assert!((measured / a - 1.0).abs() < 1e-5, "decelerates at {measured} m/s², by hand {a}");
}

/// The cornering drag of a steady turn: with no rolling resistance and no air, the only
/// longitudinal force is the steered wheels' lateral force projected backwards,
/// m a_x = −Σ_front F_y sin δ, each F_y from the 1987 formula at the solver's loads and
/// slip angles.
#[test]
fn the_cornering_drag_of_a_steady_turn_is_the_front_lateral_force_times_sin_delta() {
    let p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..Default::default() };
    let speed_kmh = 70.0;
    let turn = steady_turn(&p, speed_kmh, Condition::LateralAcceleration { ay_m_per_s2: 5.0 }).unwrap();
    let vehicle = Vehicle::new(&p, turn.vx_m_per_s, Kinematics::Body);
    let mut y = [0.0; N_STATES];
    let fz0 = vehicle.static_loads_n();
    for k in 0..4 {
        y[ix::ZU[k]] = (fz0[k] - turn.fz_n[k]) / p.tyre_vertical_stiffness_n_per_m;
    }
    (y[ix::PHI], y[ix::VY], y[ix::R]) = (turn.roll_rad, turn.vy_m_per_s, turn.yaw_rate_rad_s);
    let drive = Drive { vx_m_per_s: turn.vx_m_per_s, demand_n: Some(0.0) };
    let mut dy = [0.0; N_STATES];
    let aux = vehicle.derivatives_driven(&y, turn.delta_rad, Some(drive), &mut dy);
    let (x, t) = ([p.cg_to_front_axle_m, -p.cg_to_rear_axle_m], [p.half_track_front_m, p.half_track_rear_m]);
    let mut drag = 0.0;
    for (k, side) in [(0, 1.0), (1, -1.0)] {
        let u = turn.vx_m_per_s - side * t[0] * turn.yaw_rate_rad_s;
        let w = turn.vy_m_per_s + x[0] * turn.yaw_rate_rad_s;
        let alpha_deg = (turn.delta_rad - (w / u).atan()).to_degrees();
        let fy = p.tyre.lateral_force_n(turn.fz_n[k] * 1e-3, alpha_deg, 0.0);
        drag += fy * turn.delta_rad.sin();
    }
    let ax = aux.ax_m_per_s2 * p.total_mass_kg();
    assert!(drag > 50.0, "a real drag: {drag} N");
    assert!((ax / -drag - 1.0).abs() < 1e-9, "m a_x = {ax} N, -Σ F_y sin δ = {}", -drag);
}

/// Kinetic energy: ½ m (u₁² − u₀²) equals the work of the braking demand along the path,
/// ∫ F u dt (Simpson's rule on the 1 kHz trace), straight below the limit.
#[test]
fn the_kinetic_energy_lost_is_the_work_of_the_brakes() {
    let p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..Default::default() };
    let prog = SpeedProgram { brake_ramp_s: 0.5, brake_decel_g: 0.4, ..program(SpeedMode::Brake, 1.0) };
    let config = SimConfig {
        t_end_s: 4.0,
        method: TIGHT,
        speed: prog,
        trace_rate_hz: Some(1000.0),
        ..Default::default()
    };
    let input = RunInput {
        vehicle: p.clone(),
        manoeuvre: Manoeuvre::Case1 { amplitude_rad: 0.0 },
        speed_kmh: 100.0,
        config,
    };
    let out = simulate(&input).unwrap();
    let (t, v) = speed_trace(&out);
    let m = p.total_mass_kg();
    let force = |t: f64| -m * p.gravity_m_per_s2 * 0.4 * ((t - 1.0) / 0.5).clamp(0.0, 1.0);
    let n = t.len() - 1;
    assert_eq!(n % 2, 0);
    let h = t[1] - t[0];
    let work: f64 = (0..=n)
        .map(|i| {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * force(t[i]) * v[i]
        })
        .sum::<f64>()
        * h
        / 3.0;
    let kinetic = 0.5 * m * (v[n] * v[n] - v[0] * v[0]);
    assert!((kinetic / work - 1.0).abs() < 1e-7, "ΔKE {kinetic} J, work {work} J");
}

/// Coasting through a turn loses speed to the tyres' drag, and the coast costs about the
/// evaluations of the constant-speed run.
#[test]
fn a_coast_through_case_3_slows_and_costs_what_constant_speed_does() {
    let input = |speed| RunInput {
        vehicle: Default::default(),
        manoeuvre: Manoeuvre::Case3 { amplitude_rad: 6.662363f64.to_radians() },
        speed_kmh: 80.0,
        config: SimConfig { speed, ..Default::default() },
    };
    let constant = simulate(&input(SpeedProgram::CONSTANT)).unwrap().summary;
    let coast = simulate(&input(program(SpeedMode::Coast, 1.0))).unwrap().summary;
    let s = coast.speed.unwrap();
    assert!(constant.speed.is_none());
    assert!(s.final_kmh < 75.0 && s.min_kmh == s.final_kmh, "{s:?}");
    assert!(s.at_peak_roll_kmh < 80.0 && s.at_peak_roll_kmh > s.final_kmh);
    assert!(coast.peak_roll_deg < constant.peak_roll_deg);
    let ratio = coast.rhs_evals as f64 / constant.rhs_evals as f64;
    assert!(ratio <= 1.2, "a coast takes {ratio}x the evaluations of constant speed");
}

/// Until the throttle is released a coast is the constant-speed run, bit for bit.
#[test]
fn before_the_release_a_coast_is_the_constant_speed_run() {
    let input = |speed| RunInput {
        vehicle: Default::default(),
        manoeuvre: Manoeuvre::Case3 { amplitude_rad: 6.662363f64.to_radians() },
        speed_kmh: 70.0,
        config: SimConfig { speed, trace_rate_hz: Some(100.0), t_end_s: 3.0, ..Default::default() },
    };
    let constant = simulate(&input(SpeedProgram::CONSTANT)).unwrap();
    let late = simulate(&input(program(SpeedMode::Coast, 5.0))).unwrap();
    let (a, b) = (constant.trace.unwrap(), late.trace.unwrap());
    let roll = |t: &rollsweep::sim::Trace| t.column("roll_deg").unwrap().to_vec();
    let close = roll(&a).iter().zip(roll(&b)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    // The error norm counts one more state, so the steps differ; the solutions do not.
    assert!(close < 1e-5, "{close}");
    assert!(b.column("speed_kmh").unwrap().iter().all(|v| *v == 70.0));
}

/// A hold keeps the entry speed against the cornering drag, to within a few km/h.
#[test]
fn a_hold_keeps_the_speed_where_a_coast_loses_it() {
    let input = |speed| RunInput {
        vehicle: Default::default(),
        manoeuvre: Manoeuvre::Case1 { amplitude_rad: 5.04984f64.to_radians() },
        speed_kmh: 60.0,
        config: SimConfig { speed, ..Default::default() },
    };
    let hold = simulate(&input(program(SpeedMode::Hold, 0.0))).unwrap().summary.speed.unwrap();
    let coast = simulate(&input(program(SpeedMode::Coast, 0.0))).unwrap().summary.speed.unwrap();
    assert!((hold.final_kmh - 60.0).abs() < 0.5, "{hold:?}");
    assert!(hold.min_kmh > 57.0, "{hold:?}");
    assert!(coast.final_kmh < 55.0, "{coast:?}");
}

/// On an ISO 3888 track a coast releases the throttle when the car reaches gate 1 (10 m
/// from its start): until then the speed is the entry speed exactly, after it falls; the
/// run ends where the car has cleared the course, however much it slowed.
#[test]
fn an_iso_3888_coast_releases_at_gate_1_and_runs_to_the_end_of_the_course() {
    use rollsweep::scenario::{ManoeuvreKind, ManoeuvreSpec, RunRequest};
    let spec =
        ManoeuvreSpec { speed: Some(SpeedMode::Coast), ..ManoeuvreSpec::of_kind(ManoeuvreKind::Iso3888_2) };
    let request = RunRequest {
        vehicle: None,
        manoeuvre: spec,
        speed_kmh: 54.0,
        overrides: Vec::new(),
        config: SimConfig { trace_rate_hz: Some(100.0), ..Default::default() },
    };
    let input = request.resolve("test").unwrap();
    assert_eq!(input.config.speed.start_s, 10.0 / 15.0);
    let out = simulate(&input).unwrap();
    let (t, v) = speed_trace(&out);
    for (t, v) in t.iter().zip(&v) {
        match *t <= 10.0 / 15.0 {
            true => assert_eq!(*v, 15.0, "held before gate 1, t = {t}"),
            false => assert!(*v < 15.0, "coasting after gate 1, t = {t}: {v}"),
        }
    }
    let x = out.trace.as_ref().unwrap().column("x_m").unwrap();
    let course = 10.0 + 61.0;
    assert!(*x.last().unwrap() > course, "ran past the course: {}", x.last().unwrap());
    assert!(out.summary.lane.is_some() && out.summary.speed.unwrap().final_kmh < 54.0);
}

/// Braking in a turn (ISO 7975): the run settles on the steady circle of the radius asked
/// (yaw rate v/R, lateral acceleration v²/R at the onset of braking), then brakes; the
/// harder it brakes, the slower it is 1 s later; and the braking demand is a threshold
/// axis (the lowest demand that rolls a tall car over).
#[test]
fn braking_in_a_turn_starts_on_its_circle_and_is_a_threshold_axis() {
    use rollsweep::analysis::threshold::{search, Criterion, Search};
    use rollsweep::scenario::{ManoeuvreKind, ManoeuvreSpec, RunRequest};
    let request = |decel: f64, height_m: f64| {
        let spec = ManoeuvreSpec {
            brake_decel_g: Some(decel),
            ..ManoeuvreSpec::of_kind(ManoeuvreKind::BrakingInTurn)
        };
        let overrides = vec![("height_m".to_string(), height_m)];
        RunRequest {
            vehicle: None,
            manoeuvre: spec,
            speed_kmh: 72.0,
            overrides,
            config: SimConfig::default(),
        }
    };
    let (v, radius) = (20.0, 100.0);
    let mut slower = f64::INFINITY;
    for decel in [0.1, 0.3, 0.5] {
        let input = request(decel, 0.55).resolve("test").unwrap();
        assert_eq!(input.config.speed.mode, SpeedMode::Brake);
        assert_eq!(input.config.speed.start_s, 5.0);
        let b = simulate(&input).unwrap().summary.braking.unwrap();
        assert!((b.yaw_rate_initial_deg_s.to_radians() / (v / radius) - 1.0).abs() < 1e-5, "{b:?}");
        assert!((b.ay_initial_g * 9.81 / (v * v / radius) - 1.0).abs() < 1e-5, "{b:?}");
        let at_1s = b.speed_1s_kmh.unwrap();
        assert!(at_1s < slower && at_1s < 72.0, "{b:?}");
        slower = at_1s;
    }
    let s = Search { lo: 0.0, hi: 1.5, tolerance: 0.01, scan_points: 7, criterion: Criterion::Rollover };
    let found =
        search(&s, |decel| simulate(&request(decel, 1.0).resolve("test").unwrap()).map(|o| o.summary));
    let at = found.value.expect("a braking demand that rolls the tall car over");
    assert!(at > 0.3 && at < 1.5, "{at}");
}

/// A speed program on a vehicle whose tyre property file lacks keys of combined slip is
/// refused, before any run in a sweep and with the reason in a single run, naming the
/// file and the keys.
#[test]
fn a_speed_program_on_a_tyre_file_without_combined_slip_is_refused_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("rollsweep-speed-tir-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/tyres/MagicFormula61_Parameters.tir");
    let text = std::fs::read_to_string(shipped).unwrap();
    let keep = |l: &&str| !matches!(l.split('=').next().map(str::trim), Some("PKX1" | "RBX1"));
    let text = text.lines().filter(keep).collect::<Vec<_>>().join("\n");
    std::fs::write(dir.join("lateral_only.tir"), &text).unwrap();
    let spec = "name = \"t\"\n[vehicle]\ntyre_front = \"lateral_only.tir\"\n[manoeuvre]\nkind = \"case3\"\nspeed = \"coast\"\n";
    let path = dir.join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let out =
        std::process::Command::new(env!("CARGO_BIN_EXE_rollsweep")).arg("plan").arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let why = "`manoeuvre.speed`: a speed program needs the tyre's combined slip, and the property file lateral_only.tir lacks PKX1, RBX1";
    assert!(err.contains(&format!("spec.toml:6:9: {why}")), "{err}");
    let tyre_rear = Some(TyreFile::of_text("lateral_only.tir", &text).unwrap());
    let vehicle = VehicleParams { tyre_rear, ..Default::default() };
    let config = SimConfig { speed: program(SpeedMode::Coast, 1.0), ..Default::default() };
    let input =
        RunInput { vehicle, manoeuvre: Manoeuvre::Case1 { amplitude_rad: 0.05 }, speed_kmh: 60.0, config };
    let e = simulate(&input).unwrap_err().to_string();
    let why = "speed = coast needs the tyre's combined slip, and the property file lateral_only.tir lacks PKX1, RBX1";
    assert_eq!(e, why);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Braking in a turn on property files: the run starts on its circle, meets a demand
/// below the tyres' limit (the speed 1 s in is the entry speed less the demand over its
/// 0.2 s ramp, and less at most 2 km/h of rolling resistance, air and cornering drag) and
/// is held at the limit beyond it.
#[test]
fn braking_in_a_turn_on_tyre_files_meets_the_demand_below_the_limit_and_not_beyond() {
    use rollsweep::scenario::{ManoeuvreKind, ManoeuvreSpec, RunRequest};
    for name in ["paper_sedan_mf61", "vw_vanagon_mf52"] {
        let braking = |decel: f64| {
            let spec = ManoeuvreSpec {
                brake_decel_g: Some(decel),
                ..ManoeuvreSpec::of_kind(ManoeuvreKind::BrakingInTurn)
            };
            let request = RunRequest {
                vehicle: Some(name.to_string()),
                manoeuvre: spec,
                speed_kmh: 72.0,
                overrides: Vec::new(),
                config: SimConfig::default(),
            };
            simulate(&request.resolve("test").unwrap()).unwrap().summary.braking.unwrap()
        };
        let below = braking(0.3);
        assert!((below.yaw_rate_initial_deg_s.to_radians() / (20.0 / 100.0) - 1.0).abs() < 1e-5, "{below:?}");
        let demanded_kmh = 72.0 - 0.3 * 9.81 * (1.0 - 0.1) * 3.6;
        let at_1s = below.speed_1s_kmh.unwrap();
        assert!(at_1s < demanded_kmh && at_1s > demanded_kmh - 2.0, "{name}: {below:?}");
        let beyond = braking(1.5).speed_1s_kmh.unwrap();
        assert!(beyond > 72.0 - 1.2 * 9.81 * 3.6, "{name}: at most about 1.1 g: {beyond} km/h at 1 s");
    }
}

/// Straight braking below the limit, without rolling resistance or drag, is the demand:
/// a_x = −a once the ramp is over, so the peak |a_x| and the mean fully developed
/// deceleration (v_b² − v_e²) / (2 (s_e − s_b)) between 0.8 and 0.1 of the entry speed
/// are both a, though the mean over the whole stop, with the ramp in it, is less.
#[test]
fn the_mean_fully_developed_deceleration_of_straight_braking_is_the_demand() {
    let p = VehicleParams { rolling_resistance: 0.0, drag_area_m2: 0.0, ..Default::default() };
    let decel_g = 0.3;
    let prog = SpeedProgram { brake_decel_g: decel_g, brake_ramp_s: 0.5, ..program(SpeedMode::Brake, 1.0) };
    let out = straight(p.clone(), 108.0, prog, 12.0);
    let a = decel_g * p.gravity_m_per_s2;
    let s = out.summary.speed.unwrap();
    assert!((s.peak_ax_g / decel_g - 1.0).abs() < 1e-7, "peak a_x {} g", s.peak_ax_g);
    let mfdd = s.mfdd_m_s2.expect("the speed fell to 0.1 of the entry speed");
    assert!((mfdd / a - 1.0).abs() < 1e-7, "MFDD {mfdd} m/s², demand {a} m/s²");
    // The same from the trace: the speeds at 0.8 and 0.1 of 30 m/s and the distance
    // between them read off x_m, interpolated linearly between samples 10 ms apart.
    let trace = out.trace.as_ref().unwrap();
    let (t, v) = speed_trace(&out);
    let x = trace.column("x_m").unwrap();
    let at = |level: f64| {
        let k = v.iter().position(|v| *v <= level).unwrap();
        let f = (v[k - 1] - level) / (v[k - 1] - v[k]);
        x[k - 1] + f * (x[k] - x[k - 1])
    };
    let (vb, ve) = (0.8 * 30.0, 0.1 * 30.0);
    let from_trace = (vb * vb - ve * ve) / (2.0 * (at(ve) - at(vb)));
    assert!((from_trace / mfdd - 1.0).abs() < 1e-5, "from the trace {from_trace}, summary {mfdd}");
    let stop = x.last().unwrap() - x[0];
    assert!(30.0 * 30.0 / (2.0 * stop) < a, "over the whole stop it is less");
    // a_x is the rate of v_x on a straight run (r = 0), 0 before braking.
    let ax = trace.column("ax_g").unwrap();
    assert!(t.iter().zip(ax).filter(|(t, _)| **t < 1.0).all(|(_, a)| *a == 0.0));
    for k in (1..t.len() - 1).filter(|k| t[*k] > 1.6 && v[k + 1] > 1.5) {
        let rate = (v[k + 1] - v[k - 1]) / (t[k + 1] - t[k - 1]) / p.gravity_m_per_s2;
        assert!((ax[k] - rate).abs() < 1e-6, "t {}: a_x {} g, v̇_x {rate} g", t[k], ax[k]);
    }
}

/// With rolling resistance and drag the car decelerates more than the brakes ask; a
/// coast has a peak a_x but no mean fully developed deceleration; at constant speed
/// neither is computed, and the trace has no a_x.
#[test]
fn a_x_is_measured_where_speed_is_a_state_and_mfdd_only_where_it_brakes() {
    let p = VehicleParams::default();
    let prog = SpeedProgram { brake_decel_g: 0.5, ..program(SpeedMode::Brake, 1.0) };
    let s = straight(p.clone(), 100.0, prog, 12.0).summary.speed.unwrap();
    let mfdd_g = s.mfdd_m_s2.unwrap() / p.gravity_m_per_s2;
    assert!(0.5 < mfdd_g && mfdd_g < s.peak_ax_g, "MFDD {mfdd_g} g, peak a_x {} g", s.peak_ax_g);
    let coast = straight(p.clone(), 100.0, program(SpeedMode::Coast, 1.0), 12.0).summary.speed.unwrap();
    assert!(coast.peak_ax_g > 0.0 && coast.mfdd_m_s2.is_none(), "{coast:?}");
    // A brake from 30 km/h stops (at 3.6 km/h) before it falls to 0.1 of its speed.
    let slow = straight(p.clone(), 30.0, prog, 12.0).summary.speed.unwrap();
    assert!(slow.stopped_time_s.is_some() && slow.mfdd_m_s2.is_none(), "{slow:?}");
    let constant = straight(p, 100.0, SpeedProgram::CONSTANT, 2.0);
    assert!(constant.summary.speed.is_none());
    assert!(constant.trace.unwrap().column("ax_g").is_none());
}

/// The runs table gains `peak_ax_g` and `mfdd_m_s2`, with their units, where some run's
/// speed is a state (null at constant speed), and the trace `ax_g`.
#[test]
fn runs_and_traces_store_a_x_with_its_unit() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("brake.toml");
    std::fs::write(
        &spec,
        "name = \"brake\"\n[manoeuvre]\nkind = \"case3\"\nbrake_decel_g = 0.4\n[trace]\nenabled = true\nrate_hz = 20\n\
         [[axis]]\nparam = \"manoeuvre.speed\"\nvalues = [\"constant\", \"brake\"]\n",
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_rollsweep"))
        .args(["sweep", spec.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (schema, batches, _) = rollsweep::output::parquet::read_file(&out_dir.join("runs.parquet")).unwrap();
    use arrow_array::Array;
    let column = |name: &str| {
        let i = schema.index_of(name).unwrap();
        let c = batches[0].column(i).as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().clone();
        (schema.field(i).metadata()["unit"].clone(), c)
    };
    let (unit, ax) = column("peak_ax_g");
    assert_eq!(unit, "g");
    assert!(ax.is_null(0) && ax.value(1) > 0.4, "{ax:?}");
    let (unit, mfdd) = column("mfdd_m_s2");
    assert_eq!(unit, "m/s^2");
    assert!(mfdd.is_null(0) && mfdd.value(1) > 0.4 * 9.81, "{mfdd:?}");
    let traces = std::fs::read_dir(out_dir.join("traces")).unwrap().next().unwrap().unwrap().path();
    let (schema, ..) = rollsweep::output::parquet::read_file(&traces).unwrap();
    assert_eq!(schema.field_with_name("ax_g").unwrap().metadata()["unit"], "g");
}
