//! Guards the model extensions (roll centres, unsprung-mass load transfer, anti-roll bars,
//! per-axle unsprung masses): at their defaults they leave the paper's model exactly as it
//! was; switched on, they obey the closed forms of docs/model.md, "Extensions beyond the
//! paper" (steady axle load transfer, the rigid limit), and keep the model mirror-symmetric.

mod common;

use approx::assert_relative_eq;
use proptest::prelude::*;
use rollsweep::integrate::{integrate, Method, Observer, OdeSystem, Step};
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::steady::static_measures;
use rollsweep::model::vehicle::{ix, Kernel, Kinematics, State, Vehicle, FRONT, N_STATES, SIDE};
use rollsweep::sim::{simulate, RunInput, SimConfig};

/// The paper's equations (docs/model.md, eqs. 1–20) with none of the extension terms,
/// written in the same order of operations as the library, and with the library's tyre,
/// so that results compare bit for bit. It guards that the extensions' terms vanish at
/// their defaults; it is not an independent oracle. The independent ones: the reference
/// values of an independent implementation (tests/physics.rs), and these equations with
/// the tyre written from docs/model.md's table alone (tests/common), which give the
/// library's derivatives to rounding (below).
fn paper_rhs(p: &VehicleParams, vx: f64, kin: Kinematics, y: &State, delta: f64) -> State {
    plain_rhs(p, vx, kin, y, delta, &|fz, alpha| p.tyre.lateral_and_aligning(fz, alpha, 0.0))
}

/// The tyre's (F_y, M_z) at a load (kN) and slip angle (deg).
type Tyre<'a> = dyn Fn(f64, f64) -> (f64, f64) + 'a;

/// [`paper_rhs`] with the tyre given.
fn plain_rhs(p: &VehicleParams, vx: f64, kin: Kinematics, y: &State, delta: f64, tyre: &Tyre<'_>) -> State {
    let l = p.cg_to_front_axle_m + p.cg_to_rear_axle_m;
    let g = p.gravity_m_per_s2;
    let h = p.height_m;
    let (mf, mr) = (p.unsprung_mass_front_kg, p.unsprung_mass_rear_kg);
    let fz0_f = g * (p.sprung_mass_kg * p.cg_to_rear_axle_m / (2.0 * l) + mf);
    let fz0_r = g * (p.sprung_mass_kg * p.cg_to_front_axle_m / (2.0 * l) + mr);
    let fz0 = [fz0_f, fz0_f, fz0_r, fz0_r];
    let kk = [p.spring_front_n_per_m, p.spring_front_n_per_m, p.spring_rear_n_per_m, p.spring_rear_n_per_m];
    let cc =
        [p.damper_front_ns_per_m, p.damper_front_ns_per_m, p.damper_rear_ns_per_m, p.damper_rear_ns_per_m];
    let tw = [p.half_track_front_m, p.half_track_front_m, p.half_track_rear_m, p.half_track_rear_m];
    let x = [p.cg_to_front_axle_m, p.cg_to_front_axle_m, -p.cg_to_rear_axle_m, -p.cg_to_rear_axle_m];
    let inv_mu = [1.0 / mf, 1.0 / mf, 1.0 / mr, 1.0 / mr];
    let mass = p.sprung_mass_kg + 2.0 * (mf + mr);
    let kt = p.tyre_vertical_stiffness_n_per_m;
    let (phi, theta, phi_d, theta_d) = (y[ix::PHI], y[ix::THETA], y[ix::PHI_DOT], y[ix::THETA_DOT]);
    let (vy, r) = (y[ix::VY], y[ix::R]);

    // Eqs. 1–11: suspension forces and tyre loads.
    let mut fs = [0.0; 4];
    let mut fz = [0.0; 4];
    for k in 0..4 {
        let zb = y[ix::ZS] + SIDE[k] * tw[k] * phi + x[k] * theta;
        let zb_d = y[ix::ZS_DOT] + SIDE[k] * tw[k] * phi_d + x[k] * theta_d;
        fs[k] = -kk[k] * (zb - y[ix::ZU[k]]) - cc[k] * (zb_d - y[ix::ZU_DOT[k]]);
        fz[k] = (fz0[k] - kt * y[ix::ZU[k]]).max(0.0);
    }
    // Eqs. 12–20: slip angles, Magic Formula, lateral and yaw motion.
    let (sin_d, cos_d) = delta.sin_cos();
    let (mut fy_f, mut fy_r, mut yaw) = (0.0, 0.0, 0.0);
    for k in 0..4 {
        let u = vx - SIDE[k] * tw[k] * r;
        let w = vy + x[k] * r;
        let steer = if FRONT[k] { delta } else { 0.0 };
        let slip = if u > 0.0 { (w / u).atan() } else { w.atan2(u) };
        let (fy, mz) = tyre(fz[k] * 1e-3, (steer - slip).to_degrees());
        let (f_yb, f_xb) = if FRONT[k] { (fy * cos_d, -fy * sin_d) } else { (fy, 0.0) };
        if FRONT[k] {
            fy_f += f_yb;
        } else {
            fy_r += f_yb;
        }
        yaw += x[k] * f_yb - SIDE[k] * tw[k] * f_xb + mz;
    }
    let ay = (fy_f + fy_r) * (1.0 / mass);
    let vy_dot = match kin {
        Kinematics::Body => ay - r * vx,
        Kinematics::Paper => (ay - r * vx) / (1.0 + vx * vx / (vx * vx + vy * vy)),
    };
    let (sin_phi, cos_phi) = phi.sin_cos();
    let (mut roll, mut pitch) = (0.0, 0.0);
    for k in 0..4 {
        roll += SIDE[k] * tw[k] * fs[k];
        pitch += x[k] * fs[k];
    }
    let roll = roll + p.sprung_mass_kg * h * (ay * cos_phi + g * sin_phi);
    let mut dy = [0.0; N_STATES];
    for k in 0..4 {
        dy[ix::ZU[k]] = y[ix::ZU_DOT[k]];
        dy[ix::ZU_DOT[k]] = ((fz[k] - fz0[k]) - fs[k]) * inv_mu[k];
    }
    let h_theta = p.pitch_height_m.unwrap_or(h);
    dy[ix::ZS] = y[ix::ZS_DOT];
    dy[ix::PHI] = phi_d;
    dy[ix::THETA] = theta_d;
    dy[ix::ZS_DOT] = fs.iter().sum::<f64>() * (1.0 / p.sprung_mass_kg);
    dy[ix::PHI_DOT] = roll * (1.0 / (p.roll_inertia_kg_m2 + p.sprung_mass_kg * h * h));
    dy[ix::THETA_DOT] = pitch * (1.0 / (p.pitch_inertia_kg_m2 + p.sprung_mass_kg * h_theta * h_theta));
    dy[ix::VY] = vy_dot;
    dy[ix::R] = yaw * (1.0 / p.yaw_inertia_kg_m2);
    let (sin_psi, cos_psi) = y[ix::PSI].sin_cos();
    dy[ix::PSI] = r;
    dy[ix::X] = vx * cos_psi - vy * sin_psi;
    dy[ix::Y] = vx * sin_psi + vy * cos_psi;
    dy
}

fn state(v: &[f64]) -> State {
    let mut y = [0.0; N_STATES];
    y.copy_from_slice(v);
    y
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn extensions_at_defaults_leave_the_paper_rhs_exactly_unchanged(
        v in proptest::collection::vec(-0.05f64..0.05, N_STATES),
        delta in -0.2f64..0.2,
        speed in 5.0f64..60.0,
        paper in any::<bool>(),
        h in 0.3f64..1.2,
    ) {
        let kin = if paper { Kinematics::Paper } else { Kinematics::Body };
        let p = VehicleParams { height_m: h, ..Default::default() };
        let y = state(&v);
        let mut dy = [0.0; N_STATES];
        Vehicle::new(&p, speed, kin).with_kernel(Kernel::Scalar).derivatives(&y, delta, &mut dy);
        let oracle = paper_rhs(&p, speed, kin, &y, delta);
        for i in 0..N_STATES {
            prop_assert!(dy[i] == oracle[i], "component {}: {} vs {}", i, dy[i], oracle[i]);
        }
        // The vectorised kernel differs only by its polynomial atan, sin and exp (2 ulp).
        let mut simd = [0.0; N_STATES];
        Vehicle::new(&p, speed, kin).with_kernel(Kernel::Simd).derivatives(&y, delta, &mut simd);
        for i in 0..N_STATES {
            let tol = 1e-12 * oracle[i].abs().max(1.0);
            prop_assert!((simd[i] - oracle[i]).abs() <= tol, "component {}: {} vs {}", i, simd[i], oracle[i]);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// With the tyre of docs/model.md written independently (tests/common), the plain
    /// equations give the library's derivatives to rounding.
    #[test]
    fn the_plain_equations_with_the_documented_tyre_give_the_librarys_derivatives(
        v in proptest::collection::vec(-0.05f64..0.05, N_STATES),
        delta in -0.2f64..0.2,
        speed in 5.0f64..60.0,
        h in 0.3f64..1.2,
    ) {
        let p = VehicleParams { height_m: h, ..Default::default() };
        let y = state(&v);
        let mut dy = [0.0; N_STATES];
        Vehicle::new(&p, speed, Kinematics::Body).with_kernel(Kernel::Scalar).derivatives(&y, delta, &mut dy);
        let tyre = |fz, alpha| common::magic_formula_from_the_docs(&p.tyre.a, &p.tyre.c, p.tyre.friction_scale, fz, alpha, 0.0);
        let oracle = plain_rhs(&p, speed, Kinematics::Body, &y, delta, &tyre);
        for i in 0..N_STATES {
            let tol = 1e-10 * oracle[i].abs().max(1.0);
            prop_assert!((dy[i] - oracle[i]).abs() <= tol, "component {}: {} vs {}", i, dy[i], oracle[i]);
        }
    }
}

struct Closure<F: Fn(f64, &State) -> State>(F);
impl<F: Fn(f64, &State) -> State> OdeSystem<N_STATES> for Closure<F> {
    type Aux = ();
    fn rhs(&self, t: f64, y: &State, dy: &mut State) {
        *dy = (self.0)(t, y);
    }
}
struct Last;
impl<S: OdeSystem<N_STATES>> Observer<N_STATES, S> for Last {
    fn start(&mut self, _: &S, _: f64, _: &State, _: &State, _: &S::Aux) {}
    fn step(&mut self, _: &S, _: &Step<'_, N_STATES, S::Aux>) {}
}

#[test]
fn a_whole_run_with_extensions_at_defaults_equals_the_plain_model_bit_for_bit() {
    let p = VehicleParams::default();
    let v = Vehicle::new(&p, 75.0 / 3.6, Kinematics::Body).with_kernel(Kernel::Scalar);
    let m = Manoeuvre::Case3 { amplitude_rad: 6.0f64.to_radians() };
    let method = Method::Dopri5 { rtol: 1e-6, h_max_s: 0.1 };
    let library = integrate(
        &mut Closure(|t, y: &State| {
            let mut dy = [0.0; N_STATES];
            v.derivatives(y, m.road_wheel_angle_rad(t), &mut dy);
            dy
        }),
        method,
        0.0,
        v.initial_state(),
        12.0,
        &mut Last,
    )
    .unwrap();
    let plain = integrate(
        &mut Closure(|t, y: &State| {
            paper_rhs(&p, 75.0 / 3.6, Kinematics::Body, y, m.road_wheel_angle_rad(t))
        }),
        method,
        0.0,
        v.initial_state(),
        12.0,
        &mut Last,
    )
    .unwrap();
    assert_eq!(library.stats, plain.stats);
    for i in 0..N_STATES {
        assert_eq!(library.y[i].to_bits(), plain.y[i].to_bits(), "state {i}");
    }
}

/// Every extension on, at plausible values.
fn extended() -> VehicleParams {
    VehicleParams {
        roll_centre_front_m: 0.08,
        roll_centre_rear_m: 0.14,
        wheel_centre_height_m: 0.31,
        anti_roll_front_nm_per_rad: 25_000.0,
        anti_roll_rear_nm_per_rad: 9_000.0,
        unsprung_mass_front_kg: 45.0,
        unsprung_mass_rear_kg: 38.0,
        ..Default::default()
    }
}

#[test]
fn steady_axle_load_transfer_matches_the_exact_expression() {
    // docs/model.md, "Extensions beyond the paper": 2 t_w ΔF_z,i = K_eff,i φ + K_t,i/(K_s,i + K_t,i) M_Q,i per axle, with
    // M_Q,i = F_Y,i h_rc,i + 2 m_u,i a_y (r_w − h_rc,i).
    let p = extended();
    let cfg = SimConfig {
        t_end_s: 25.0,
        method: Method::Dopri5 { rtol: 1e-10, h_max_s: 0.05 },
        ..Default::default()
    };
    let m = Manoeuvre::Ramp { start_s: 1.0, duration_s: 5.0, amplitude_rad: 2.0f64.to_radians() };
    let out = simulate(&RunInput { vehicle: p.clone(), manoeuvre: m.clone(), speed_kmh: 70.0, config: cfg })
        .unwrap();
    let y = out.final_state;
    let v = Vehicle::new(&p, 70.0 / 3.6, Kinematics::Body);
    let mut dy = [0.0; N_STATES];
    let aux = v.derivatives(&y, m.road_wheel_angle_rad(25.0), &mut dy);
    assert!(dy[ix::PHI_DOT].abs() < 1e-6 && dy[ix::R].abs() < 1e-6, "settled");
    let fz = v.tyre_loads_n(&y);
    let phi = y[ix::PHI];
    let ay = aux.ay_m_per_s2;
    for axle in 0..2 {
        let (t, k, arb, rc, mu) = if axle == 0 {
            (
                p.half_track_front_m,
                p.spring_front_n_per_m,
                p.anti_roll_front_nm_per_rad,
                p.roll_centre_front_m,
                p.unsprung_mass_front_kg,
            )
        } else {
            (
                p.half_track_rear_m,
                p.spring_rear_n_per_m,
                p.anti_roll_rear_nm_per_rad,
                p.roll_centre_rear_m,
                p.unsprung_mass_rear_kg,
            )
        };
        let k_s = 2.0 * k * t * t + arb;
        let k_t = 2.0 * p.tyre_vertical_stiffness_n_per_m * t * t;
        let k_eff = k_s * k_t / (k_s + k_t);
        let m_q = aux.fy_axle_n[axle] * rc + 2.0 * mu * ay * (p.wheel_centre_height_m - rc);
        let delta_fz = (fz[2 * axle + 1] - fz[2 * axle]) / 2.0;
        let expected = k_eff * phi + k_t / (k_s + k_t) * m_q;
        // Settled at rtol 1e-10 the two agree to 1e-10 (measured 0.8–1.1e-10).
        assert_relative_eq!(2.0 * t * delta_fz, expected, max_relative = 1e-8);
        // The naive sum K_eff φ + M_Q overshoots: the pairs act through compliant tyres.
        let naive = k_eff * phi + m_q;
        assert!((naive - 2.0 * t * delta_fz).abs() > (expected - 2.0 * t * delta_fz).abs());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]
    #[test]
    fn mirror_symmetry_with_every_extension_on(amp in 1.0f64..8.0, speed in 40.0f64..110.0) {
        let cfg = SimConfig { method: Method::Rk4 { dt_s: 0.005 }, trace_rate_hz: Some(20.0), ..Default::default() };
        let run = |a: f64| simulate(&RunInput {
            vehicle: extended(),
            manoeuvre: Manoeuvre::Case3 { amplitude_rad: a.to_radians() },
            speed_kmh: speed,
            config: cfg,
        }).unwrap().trace.unwrap();
        let (l, r) = (run(amp), run(-amp));
        for name in ["roll_deg", "ri", "ltr_rear", "yaw_rate_deg_s", "fz_fl_n"] {
            let (a, b) = (l.column(name).unwrap(), r.column(name).unwrap());
            let mirror = if name == "fz_fl_n" { r.column("fz_fr_n").unwrap() } else { b };
            for (x, y) in a.iter().zip(mirror) {
                let expect = if name == "fz_fl_n" { *y } else { -*y };
                prop_assert!((x - expect).abs() <= 1e-9 * x.abs().max(1e-3), "{} {} {}", name, x, y);
            }
        }
    }
}

#[test]
fn the_rigid_limit_reaches_the_ssf_with_the_whole_vehicle_cg() {
    // A rigid car tips when its outer wheels carry everything: at a_y/g = t_eff / h_cg,
    // with t_eff the half tracks weighted by the axle loads. The SSF uses the mean track,
    // which differs from t_eff by 0.04 % for this car's 1.61/1.63 m tracks. The
    // compliance's share falls with the stiffness, to the solver's resolution
    // (measured: 1.45e-4 at 1000×, 8.1e-5 at 10 000×).
    let stiffer = |factor: f64| {
        let mut p = extended();
        for k in [
            &mut p.spring_front_n_per_m,
            &mut p.spring_rear_n_per_m,
            &mut p.tyre_vertical_stiffness_n_per_m,
            &mut p.anti_roll_front_nm_per_rad,
            &mut p.anti_roll_rear_nm_per_rad,
        ] {
            *k *= factor;
        }
        p
    };
    // (1 − threshold / SSF, 1 − threshold / rigid limit)
    let off = |factor: f64| {
        let p = stiffer(factor);
        let s = static_measures(&p);
        let h_rc = (p.cg_to_rear_axle_m * 0.08 + p.cg_to_front_axle_m * 0.14) / p.wheelbase_m();
        let h_cg = (p.sprung_mass_kg * (p.height_m + h_rc) + 2.0 * (45.0 + 38.0) * 0.31) / p.total_mass_kg();
        assert_relative_eq!(s.h_cg_m, h_cg, max_relative = 1e-12);
        let ssf = (p.half_track_front_m + p.half_track_rear_m) / (2.0 * h_cg);
        assert_relative_eq!(s.ssf, ssf, max_relative = 1e-12);
        let l = p.wheelbase_m();
        let front = p.sprung_mass_kg * p.cg_to_rear_axle_m / l + 2.0 * 45.0;
        let rear = p.sprung_mass_kg * p.cg_to_front_axle_m / l + 2.0 * 38.0;
        let t_eff = (front * p.half_track_front_m + rear * p.half_track_rear_m) / (front + rear);
        let x = s.static_rollover_threshold_g;
        (1.0 - x / ssf, 1.0 - x / (t_eff / h_cg))
    };
    let ((ssf_1e3, rigid_1e3), (_, rigid_1e4)) = (off(1e3), off(1e4));
    assert!(ssf_1e3 > 0.0 && ssf_1e3 < 6e-4, "{ssf_1e3:e}");
    // The guide: "reaches that to within 0.015 % at 1000×".
    assert!(rigid_1e3 > 0.0 && rigid_1e3 < 1.5e-4, "{rigid_1e3:e}");
    assert!(rigid_1e4 > 0.0 && rigid_1e4 < 0.6 * rigid_1e3, "{rigid_1e4:e} vs {rigid_1e3:e}");
    // The compliant car tips lower than its SSF.
    let s = static_measures(&extended());
    assert!(s.static_rollover_threshold_g < 0.97 * s.ssf);
}
