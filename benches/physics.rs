//! Criterion benchmarks of the physics kernels: one tyre evaluation, one right-hand-side
//! evaluation, one 12 s run of each paper case at the default settings, and the steady
//! turns (one turn with its stability; a whole handling diagram) and the static measures.

use criterion::{criterion_group, criterion_main, Criterion};
use rollsweep::analysis::handling::handling;
use rollsweep::model::lanes::{Path, F4};
use rollsweep::model::manoeuvre::Manoeuvre;
use rollsweep::model::params::VehicleParams;
use rollsweep::model::steady::static_measures;
use rollsweep::model::turn::{steady_turn, Condition};
use rollsweep::model::tyre::MagicFormula;
use rollsweep::model::vehicle::{ix, Kernel, Kinematics, Vehicle, N_STATES};
use rollsweep::scenario::vehicles::NamedVehicle;
use rollsweep::scenario::{CASE1_AMPLITUDE_DEG, CASE2_AMPLITUDE_DEG, CASE3_AMPLITUDE_DEG};
use rollsweep::sim::{simulate, RunInput, SimConfig};
use std::hint::black_box;

fn tyre(c: &mut Criterion) {
    let mf = MagicFormula::default();
    c.bench_function("tyre: F_y and M_z at one load and slip", |b| {
        b.iter(|| mf.lateral_and_aligning(black_box(4.2), black_box(3.1), 0.0))
    });
    let (fz, alpha) = ([4.9, 2.1, 4.4, 1.6], [3.1, 2.7, 1.9, 1.5]);
    let mut group = c.benchmark_group("tyre: four wheels");
    group.bench_function("scalar (libm), one wheel at a time", |b| {
        b.iter(|| {
            let (fz, alpha) = (black_box(fz), black_box(alpha));
            [0, 1, 2, 3].map(|k| mf.lateral_and_aligning(fz[k], alpha[k], 0.0))
        })
    });
    group.bench_function("simd, four lanes", |b| {
        b.iter(|| mf.lateral_and_aligning4(F4::from_array(black_box(fz)), F4::from_array(black_box(alpha))))
    });
    group.finish();
}

fn rhs(c: &mut Criterion) {
    let vehicle = Vehicle::new(&VehicleParams::default(), 70.0 / 3.6, Kinematics::Body);
    let mut y = vehicle.initial_state();
    // A cornering state: roll, yaw rate, side slip and wheel deflections.
    y[ix::PHI] = 0.08;
    y[ix::R] = 0.3;
    y[ix::VY] = -0.6;
    for (k, i) in ix::ZU.iter().enumerate() {
        y[*i] = 0.004 * if k % 2 == 0 { 1.0 } else { -1.0 };
    }
    let mut dy = [0.0; N_STATES];
    c.bench_function("vehicle: one right-hand-side evaluation", |b| {
        b.iter(|| vehicle.derivatives(black_box(&y), black_box(0.09), &mut dy))
    });
    // The vector kernel on each instruction set this CPU has (the same bits on each).
    for path in Path::all_supported() {
        let on = vehicle.clone().with_path(path);
        c.bench_function(&format!("vehicle: one right-hand-side evaluation, simd on {}", path.name()), |b| {
            b.iter(|| on.derivatives(black_box(&y), black_box(0.09), &mut dy))
        });
    }
    let scalar = vehicle.clone().with_kernel(Kernel::Scalar);
    c.bench_function("vehicle: one right-hand-side evaluation, scalar kernel", |b| {
        b.iter(|| scalar.derivatives(black_box(&y), black_box(0.09), &mut dy))
    });
}

fn runs(c: &mut Criterion) {
    let cases = [
        ("case1", Manoeuvre::Case1 { amplitude_rad: CASE1_AMPLITUDE_DEG.to_radians() }),
        ("case2", Manoeuvre::Case2 { amplitude_rad: CASE2_AMPLITUDE_DEG.to_radians() }),
        ("case3", Manoeuvre::Case3 { amplitude_rad: CASE3_AMPLITUDE_DEG.to_radians() }),
    ];
    let mut group = c.benchmark_group("run: 12 s at 70 km/h, default settings");
    for (name, m) in cases {
        let input = RunInput {
            vehicle: VehicleParams::default(),
            manoeuvre: m,
            speed_kmh: 70.0,
            config: SimConfig::default(),
        };
        group.bench_function(name, |b| b.iter(|| simulate(black_box(&input)).unwrap()));
    }
    group.finish();
}

fn steady(c: &mut Criterion) {
    let p = VehicleParams::default();
    let ay = Condition::LateralAcceleration { ay_m_per_s2: 0.3 * 9.81 };
    c.bench_function("steady turn: 0.3 g at 80 km/h from straight running (20 Newton solves)", |b| {
        b.iter(|| steady_turn(black_box(&p), 80.0, ay).unwrap())
    });
    let sedan = NamedVehicle { name: "paper_sedan".into(), params: p.clone() };
    c.bench_function("handling: the paper sedan's diagram at 80 km/h", |b| {
        b.iter(|| handling(black_box(&sedan), 80.0).unwrap())
    });
    c.bench_function("static measures: SSF, static threshold and friction limit of one vehicle", |b| {
        b.iter(|| static_measures(black_box(&p)))
    });
}

criterion_group!(benches, tyre, rhs, runs, steady);
criterion_main!(benches);
