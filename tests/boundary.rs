//! The multi-dimensional bisection refinement as a library function, over closed-form
//! margins: it finds every finest cell the dense grid finds and no other, with the
//! documented fraction of the dense grid's evaluations, in sorted batches that never
//! repeat a point, and its lattice points are the dense grid's bit for bit.

use rollsweep::analysis::boundary::{
    refine, straddles, Batch, Boundary, Index, Lattice, Neighbours, Options, RefineError, Stage, MAX_AXES,
};
use std::collections::BTreeSet;
use std::convert::Infallible;

/// A lattice over [−1, 1]^d.
fn unit_box(cells: &[u32], levels: u32) -> Lattice {
    let d = cells.len();
    Lattice { cells: cells.to_vec(), levels, lo: vec![-1.0; d], hi: vec![1.0; d] }
}

/// A metric that is at least 1 inside a ball of `radius` about `centre`, by its distance.
fn ball(centre: [f64; MAX_AXES], radius: f64) -> impl Fn(&[f64; MAX_AXES]) -> f64 + Copy {
    move |x| 1.0 + radius - x.iter().zip(&centre).map(|(a, c)| (a - c) * (a - c)).sum::<f64>().sqrt()
}

/// Two discs joined by a thin elliptical neck (half-width 0.02, a tenth of a coarse cell).
fn dumbbell(x: &[f64; MAX_AXES]) -> f64 {
    let left = ball([-0.5, 0.1, 0.0, 0.0], 0.3)(x);
    let right = ball([0.5, 0.1, 0.0, 0.0], 0.3)(x);
    let (a, b) = (0.6, 0.02);
    let neck = 1.0 + 0.5 * b * (1.0 - (x[0] / a).powi(2) - ((x[1] - 0.1) / b).powi(2));
    left.max(right).max(neck)
}

/// A band between two parallel lines, `y = 0.3 x ± 0.15`.
fn band(x: &[f64; MAX_AXES]) -> f64 {
    1.0 + 0.15 - (x[1] - 0.3 * x[0]).abs()
}

/// Runs the refinement with a plain evaluator, recording every batch.
fn run(lattice: &Lattice, options: &Options, f: impl Fn(&[f64; MAX_AXES]) -> f64) -> (Boundary, Vec<Batch>) {
    let mut batches = Vec::new();
    let boundary = refine(lattice, options, |b: &Batch| {
        batches.push(b.clone());
        Ok::<_, Infallible>(b.points.iter().map(|p| f(&p.values)).collect())
    })
    .unwrap();
    (boundary, batches)
}

/// The finest cells whose corners straddle `level` on the dense grid of `lattice`.
fn dense_cells(lattice: &Lattice, level: f64, f: impl Fn(&[f64; MAX_AXES]) -> f64) -> BTreeSet<Index> {
    let d = lattice.dims();
    let counts: Vec<u32> = (0..d).map(|k| lattice.finest_cells(k) + 1).collect();
    let at =
        |i: &Index| i.iter().take(d).zip(&counts).fold(0usize, |n, (&i, &c)| n * c as usize + i as usize);
    let all = indices(&counts);
    let values: Vec<f64> = all.iter().map(|i| f(&lattice.point(*i).values)).collect();
    let corners = indices(&vec![2; d]);
    let cells = indices(&counts.iter().map(|c| c - 1).collect::<Vec<_>>());
    cells
        .into_iter()
        .filter(|c| {
            straddles(corners.iter().map(|o| values[at(&std::array::from_fn(|k| c[k] + o[k]))]), level)
        })
        .collect()
}

/// Every index of a box with `counts` points per axis, axis 0 slowest.
fn indices(counts: &[u32]) -> Vec<Index> {
    let mut out = vec![[0; MAX_AXES]];
    for (k, &n) in counts.iter().enumerate() {
        out = out
            .iter()
            .flat_map(|i| {
                (0..n).map(move |t| {
                    let mut j = *i;
                    j[k] = t;
                    j
                })
            })
            .collect();
    }
    out
}

fn crossed(b: &Boundary) -> BTreeSet<Index> {
    b.cells.iter().filter(|c| c.crossed).map(|c| c.index).collect()
}

/// Recall and precision 1.0 against the dense grid; returns dense / evaluated points.
fn matches_dense(lattice: &Lattice, f: impl Fn(&[f64; MAX_AXES]) -> f64 + Copy) -> f64 {
    let (found, _) = run(lattice, &Options::default(), f);
    let dense = dense_cells(lattice, 1.0, f);
    assert!(!dense.is_empty());
    let reported = crossed(&found);
    let missed: Vec<_> = dense.difference(&reported).collect();
    assert!(
        missed.is_empty(),
        "missed {} of {} cells: {:?}",
        missed.len(),
        dense.len(),
        &missed[..missed.len().min(5)]
    );
    let extra: Vec<_> = reported.difference(&dense).copied().collect();
    assert!(extra.is_empty(), "reported cells that do not straddle: {extra:?}");
    assert!(found.cells.iter().all(|c| c.crossed), "a margin cell without a margin");
    assert_eq!(found.points, found.stages.iter().map(|s| s.points).sum::<u64>());
    found.dense_points as f64 / found.points as f64
}

#[test]
fn a_circle_is_found_whole_with_twenty_times_fewer_points_than_the_grid() {
    let ratio = matches_dense(&unit_box(&[8, 8], 5), ball([0.1, -0.05, 0.0, 0.0], 0.6));
    assert!(ratio >= 20.0, "{ratio:.1}× fewer than the 257² grid");
}

#[test]
fn a_sphere_is_found_whole_with_ten_times_fewer_points_than_the_grid() {
    let (lattice, sphere) = (unit_box(&[8, 8, 8], 3), ball([0.1, -0.05, 0.07, 0.0], 0.6));
    let ratio = matches_dense(&lattice, sphere);
    assert!(ratio >= 10.0, "{ratio:.1}× fewer than the 65³ grid");
    let off = Options { neighbours: Neighbours::Off, ..Options::default() };
    let halving_only = crossed(&run(&lattice, &off, sphere).0).len();
    assert!(halving_only < dense_cells(&lattice, 1.0, sphere).len(), "the halving alone should miss cells");
}

#[test]
fn a_four_dimensional_sphere_is_found_whole_with_six_times_fewer_points() {
    let ratio = matches_dense(&unit_box(&[8, 8, 8, 8], 2), ball([0.1, -0.05, 0.07, 0.02], 0.6));
    assert!(ratio >= 6.0, "{ratio:.1}× fewer than the 33⁴ grid");
}

#[test]
fn a_neck_thinner_than_a_coarse_cell_is_traced_by_the_neighbour_check() {
    let lattice = unit_box(&[8, 8], 4);
    matches_dense(&lattice, dumbbell);
    let off = Options { neighbours: Neighbours::Off, ..Options::default() };
    let (halving_only, _) = run(&lattice, &off, dumbbell);
    let dense = dense_cells(&lattice, 1.0, dumbbell);
    assert!(crossed(&halving_only).len() < dense.len(), "the halving alone should miss the neck");
}

#[test]
fn both_sides_of_a_band_are_found() {
    let lattice = unit_box(&[8, 8], 4);
    matches_dense(&lattice, band);
    let (found, _) = run(&lattice, &Options::default(), band);
    let above = found.cells.iter().filter(|c| c.crossing[1] > 0.3 * c.crossing[0]).count();
    assert!(
        above > 0 && above < found.cells.len(),
        "{above} of {} cells above the centre line",
        found.cells.len()
    );
}

#[test]
fn an_island_smaller_than_a_coarse_cell_is_missed_at_a_coarse_start_and_found_at_a_finer_one() {
    // Radius 0.08 in the middle of a coarse cell 0.25 wide: no coarse corner sees it.
    let island = ball([0.125, 0.375, 0.0, 0.0], 0.08);
    let coarse = unit_box(&[8, 8], 5);
    assert!(!dense_cells(&coarse, 1.0, island).is_empty());
    let (missed, _) = run(&coarse, &Options::default(), island);
    assert!(missed.cells.is_empty(), "{} cells found", missed.cells.len());
    matches_dense(&unit_box(&[32, 32], 3), island);
}

#[test]
fn the_crossing_point_lies_on_a_plane_boundary_and_the_gradient_is_its_slope() {
    // Speed 40–120 km/h × amplitude 2–10°, metric linear: 1 at 0.01·v + 0.05·a = 1.4.
    let lattice = Lattice { cells: vec![4, 4], levels: 3, lo: vec![40.0, 2.0], hi: vec![120.0, 10.0] };
    let (found, _) = run(&lattice, &Options::default(), |x| x[0] * 0.01 + x[1] * 0.05 - 0.4);
    assert!(!found.cells.is_empty());
    for c in &found.cells {
        let f = c.crossing[0] * 0.01 + c.crossing[1] * 0.05 - 0.4;
        assert!((f - 1.0).abs() < 1e-9, "{c:?}: metric {f} at the crossing point");
        assert!((c.gradient[0] - 0.01).abs() < 1e-9 && (c.gradient[1] - 0.05).abs() < 1e-9, "{c:?}");
    }
}

#[test]
fn batches_are_sorted_and_never_repeat_a_point() {
    let (_, batches) = run(&unit_box(&[8, 8, 8], 3), &Options::default(), ball([0.1, -0.05, 0.07, 0.0], 0.6));
    let mut seen = BTreeSet::new();
    for b in &batches {
        assert!(b.points.windows(2).all(|w| w[0].index < w[1].index), "{} is not sorted", b.stage);
        assert!(b.points.iter().all(|p| seen.insert(p.index)), "{} repeats a point", b.stage);
    }
    let stages: Vec<Stage> = batches.iter().map(|b| b.stage).collect();
    assert_eq!(&stages[..4], [Stage::Level(0), Stage::Level(1), Stage::Level(2), Stage::Level(3)]);
    assert!(stages[4..].iter().all(|s| matches!(s, Stage::Wave(_))));
}

#[test]
fn the_result_does_not_depend_on_the_order_the_evaluator_works_in() {
    let lattice = unit_box(&[8, 8], 4);
    let f = |x: &[f64; MAX_AXES]| dumbbell(x);
    let (forward, _) = run(&lattice, &Options::default(), f);
    let backward = refine(&lattice, &Options::default(), |b: &Batch| {
        let mut out = vec![0.0; b.points.len()];
        for i in (0..b.points.len()).rev() {
            out[i] = f(&b.points[i].values);
        }
        Ok::<_, Infallible>(out)
    })
    .unwrap();
    assert_eq!(format!("{forward:?}"), format!("{backward:?}"));
}

#[test]
fn lattice_points_have_the_bits_of_the_dense_grid_a_spec_describes() {
    let spec = "name = \"bits\"\n[manoeuvre]\nkind = \"case2\"\n\
        [[axis]]\nparam = \"speed_kmh\"\nstart = 40.3\nstop = 131.7\ncount = 257\n\
        [[axis]]\nparam = \"amplitude_deg\"\nstart = 0.1\nstop = 0.7\ncount = 65\n";
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/bits.toml");
    let plan = rollsweep::sweep::load_text(&path, spec, 1_000_000).unwrap();
    let lattice = Lattice { cells: vec![8, 2], levels: 5, lo: vec![40.3, 0.1], hi: vec![131.7, 0.7] };
    for (k, axis) in plan.grids[0].axes().enumerate() {
        let rollsweep::sweep::grid::Values::Num(values) = &axis.values else { panic!("{axis:?}") };
        assert_eq!(values.len(), lattice.count(k));
        for (i, v) in values.iter().enumerate() {
            assert_eq!(lattice.value(k, i as u32).to_bits(), v.to_bits(), "axis {k}, index {i}");
        }
    }
}

#[test]
fn a_margin_keeps_near_misses_marked_as_such() {
    // A disc whose top reaches 0.99 nowhere crosses 1 but comes within 0.05 of it.
    let near = |x: &[f64; MAX_AXES]| 0.99 - (x[0] * x[0] + x[1] * x[1]);
    let lattice = unit_box(&[8, 8], 3);
    let (plain, _) = run(&lattice, &Options::default(), near);
    assert!(plain.cells.is_empty());
    let (margin, _) = run(&lattice, &Options { margin: Some(0.05), ..Options::default() }, near);
    assert!(!margin.cells.is_empty() && margin.cells.iter().all(|c| !c.crossed));
}

#[test]
fn failed_points_count_on_neither_side() {
    let lattice = unit_box(&[8, 8], 3);
    let f = ball([0.0, 0.0, 0.0, 0.0], 0.5);
    let (found, _) = run(&lattice, &Options::default(), |x| if x[0] > 0.0 { f64::NAN } else { f(x) });
    assert!(!found.cells.is_empty());
    // A cell is kept only by its known corners: those with a lower corner at x = 0 have
    // a known edge there, and their crossing point is unknown.
    for c in &found.cells {
        let x = lattice.value(0, c.index[0]);
        assert!(x <= 0.0, "{c:?} kept on failed points");
        assert_eq!(x == 0.0, c.crossing[0].is_nan(), "{c:?}");
    }
}

#[test]
fn a_cap_refuses_the_batch_that_would_exceed_it_and_bad_lattices_say_every_problem() {
    let lattice = unit_box(&[8, 8], 5);
    let options = Options { max_points: Some(200), ..Options::default() };
    let e = refine(&lattice, &options, |b: &Batch| Ok::<_, Infallible>(vec![0.0; b.points.len()]));
    assert!(e.is_ok(), "a flat metric keeps nothing after the 81 coarse points");
    let e = refine(&lattice, &options, |b: &Batch| {
        Ok::<_, Infallible>(b.points.iter().map(|p| ball([0.0; 4], 0.5)(&p.values)).collect())
    })
    .unwrap_err();
    assert!(matches!(e, RefineError::Cap { stage: Stage::Level(_), cap: 200, .. }), "{e}");
    let bad = Lattice { cells: vec![0, 1000, 8, 8, 8], levels: 13, lo: vec![0.0; 5], hi: vec![1.0; 5] };
    let message =
        refine(&bad, &Options::default(), |_: &Batch| Ok::<_, Infallible>(vec![])).unwrap_err().to_string();
    for part in ["5 numeric axes", "levels = 13", "axis 0: cells = 0", "axis 1: cells·2^levels"] {
        assert!(message.contains(part), "{part} not in: {message}");
    }
}
