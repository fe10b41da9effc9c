//! The workplace (paper Eqs. 10–12, docs/conventions.md#coverage): cell indexing at the edges, the
//! Map, coverage, the coverage curve, visit counts and constructor errors.

use crate::common::paper_workplace;
use arnold_core::workplace::MAX_CELLS;
use arnold_core::{Error, Grid, Workplace};

fn below(x: f64) -> f64 {
    // The largest double below a positive x.
    f64::from_bits(x.to_bits() - 1)
}

#[test]
fn cell_index_interior_and_row_major() {
    let ws = Workplace::new(20.0, 10.0, 1.0).unwrap();
    assert_eq!((ws.nx(), ws.ny(), ws.n_cells()), (20, 10, 200));
    assert_eq!(ws.cell_index([0.0, 0.0]), Some(0));
    assert_eq!(ws.cell_index([3.5, 2.5]), Some(2 * 20 + 3));
    assert_eq!(ws.cell_index([19.5, 0.5]), Some(19));
    assert_eq!(ws.cell_index([0.5, 9.5]), Some(9 * 20));
    // A point on a cell boundary belongs to the cell above it; just below, to the cell below.
    assert_eq!(ws.cell_index([1.0, 0.0]), Some(1));
    assert_eq!(ws.cell_index([below(1.0), 0.0]), Some(0));
    assert_eq!(ws.cell_index([0.0, 1.0]), Some(20));
    assert_eq!(ws.cell_index([0.0, below(1.0)]), Some(0));
    assert_eq!(ws.cell_index([below(20.0), below(10.0)]), Some(199));
}

#[test]
fn cell_index_far_edges_belong_to_the_last_cell() {
    let ws = paper_workplace();
    assert_eq!(ws.cell_index([20.0, 20.0]), Some(399));
    assert_eq!(ws.cell_index([20.0, 0.0]), Some(19));
    assert_eq!(ws.cell_index([0.0, 20.0]), Some(380));
    assert_eq!(ws.cell_index([20.0, 7.5]), Some(7 * 20 + 19));
    assert_eq!(ws.cell_index([below(20.0), 20.0]), Some(399));
}

#[test]
fn cell_index_ignores_points_outside_and_nan() {
    let ws = paper_workplace();
    let tiny = f64::MIN_POSITIVE;
    for p in [
        [-tiny, 5.0],
        [5.0, -tiny],
        [-1.0, -1.0],
        [f64::from_bits(20.0f64.to_bits() + 1), 5.0],
        [5.0, 20.000001],
        [1e300, 5.0],
        [f64::NAN, 5.0],
        [5.0, f64::NAN],
        [f64::INFINITY, 5.0],
        [f64::NEG_INFINITY, 5.0],
    ] {
        assert_eq!(ws.cell_index(p), None, "{p:?}");
        assert!(!ws.contains(p), "{p:?}");
    }
    // -0.0 is on the edge, hence inside.
    assert_eq!(ws.cell_index([-0.0, -0.0]), Some(0));
}

#[test]
fn non_multiple_cell_size_gives_a_partial_last_cell() {
    let ws = Workplace::new(2.5, 1.2, 1.0).unwrap();
    assert_eq!((ws.nx(), ws.ny()), (3, 2));
    assert_eq!(ws.cell_index([2.2, 0.0]), Some(2));
    assert_eq!(ws.cell_index([2.5, 1.2]), Some(5));
    assert_eq!(ws.cell_index([1.999, 1.1]), Some(4));
    // A cell that divides the sides up to rounding does not create a sliver cell.
    let ws = Workplace::new(0.3, 0.7, 0.1).unwrap();
    assert_eq!((ws.nx(), ws.ny()), (3, 7));
    assert_eq!(ws.cell_index([0.3, 0.7]), Some(6 * 3 + 2));
    let ws = Workplace::new(0.1 * 3.0, 1.0, 0.1).unwrap();
    assert_eq!(ws.nx(), 3);
    assert_eq!(ws.cell_index([0.1 * 3.0, 0.0]), Some(2));
    // The coverage denominator counts the partial cells.
    let ws = Workplace::new(2.5, 1.0, 1.0).unwrap();
    assert_eq!(ws.coverage(&[[2.4, 0.5]]), 1.0 / 3.0);
}

#[test]
fn one_cell_workplace() {
    let ws = Workplace::new(1.0, 1.0, 1.0).unwrap();
    assert_eq!(ws.n_cells(), 1);
    for p in [[0.0, 0.0], [1.0, 1.0], [0.5, 0.25], [1.0, 0.0]] {
        assert_eq!(ws.cell_index(p), Some(0));
    }
    assert_eq!(ws.coverage(&[[0.5, 0.5]]), 1.0);
    assert_eq!(ws.coverage(&[[1.5, 0.5]]), 0.0);
    // A cell larger than the workplace is one cell too.
    let ws = Workplace::new(2.0, 3.0, 10.0).unwrap();
    assert_eq!(ws.n_cells(), 1);
    assert_eq!(ws.cell_index([2.0, 3.0]), Some(0));
}

#[test]
fn compress_spans_the_workplace_exactly() {
    let ws = Workplace::new(20.0, 12.0, 1.0).unwrap();
    let path = [[-3.0, 100.0], [7.0, -50.0], [2.5, 0.1], [1.0 / 3.0, 37.0]];
    let m = ws.compress(&path);
    assert_eq!(m.len(), path.len());
    let xs: Vec<f64> = m.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = m.iter().map(|p| p[1]).collect();
    assert_eq!(xs.iter().cloned().fold(f64::INFINITY, f64::min), 0.0);
    assert_eq!(xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max), 20.0);
    assert_eq!(ys.iter().cloned().fold(f64::INFINITY, f64::min), 0.0);
    assert_eq!(ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max), 12.0);
    // The min and max points land exactly on the walls; the others by the affine formula.
    assert_eq!(m[0][0], 0.0);
    assert_eq!(m[1][0], 20.0);
    assert_eq!(m[0][1], 12.0);
    assert_eq!(m[1][1], 0.0);
    assert!((m[2][0] - 5.5 / 10.0 * 20.0).abs() < 1e-12);
    assert!((m[2][1] - 50.1 / 150.0 * 12.0).abs() < 1e-12);
    // The Map is invariant under translation and positive scaling of the input (up to rounding).
    let moved: Vec<[f64; 2]> = path
        .iter()
        .map(|p| [2.0 * p[0] + 5.0, 0.5 * p[1] - 1.0])
        .collect();
    for (a, b) in ws.compress(&moved).iter().zip(&m) {
        assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
    }
    // An already-spanning path is a fixed point.
    assert_eq!(ws.compress(&m), m);
}

#[test]
fn compress_degenerate_axes_and_single_points() {
    let ws = Workplace::new(20.0, 10.0, 1.0).unwrap();
    assert_eq!(ws.compress(&[[3.0, -7.0]]), vec![[10.0, 5.0]]);
    let m = ws.compress(&[[3.0, 1.0], [3.0, 2.0], [3.0, 5.0]]);
    assert_eq!(m, vec![[10.0, 0.0], [10.0, 2.5], [10.0, 10.0]]);
    let m = ws.compress(&[[1.0, 8.0], [2.0, 8.0]]);
    assert_eq!(m, vec![[0.0, 5.0], [20.0, 5.0]]);
    assert_eq!(ws.compress(&[]), Vec::<[f64; 2]>::new());
}

#[test]
fn coverage_counts_cells_with_a_point() {
    let ws = paper_workplace();
    assert_eq!(ws.coverage(&[]), 0.0);
    // Two points in one cell, one on the far corner, two outside.
    let path = [
        [0.5, 0.5],
        [0.9, 0.1],
        [20.0, 20.0],
        [-0.5, 3.0],
        [25.0, 3.0],
        [1.0, 0.0],
    ];
    assert_eq!(ws.coverage(&path), 3.0 / 400.0);
    // Every cell centre: full coverage.
    let all: Vec<[f64; 2]> = (0..400)
        .map(|i| [(i % 20) as f64 + 0.5, (i / 20) as f64 + 0.5])
        .collect();
    assert_eq!(ws.coverage(&all), 1.0);
}

#[test]
fn coverage_curve_is_monotone_and_matches_prefixes() {
    let ws = paper_workplace();
    let robot = arnold_core::Robot::default();
    let raw = robot.trajectory([10.0, 10.0], 600);
    for path in [raw.clone(), ws.compress(&raw)] {
        let curve = ws.coverage_curve(&path);
        assert_eq!(curve.len(), path.len());
        for w in curve.windows(2) {
            assert!(w[1] >= w[0]);
            // One point adds at most one cell.
            assert!(w[1] - w[0] <= 1.0 / 400.0 + 1e-15);
        }
        for i in (0..path.len()).step_by(37).chain([path.len() - 1]) {
            assert_eq!(curve[i], ws.coverage(&path[..=i]), "prefix {i}");
        }
        assert_eq!(*curve.last().unwrap(), ws.coverage(&path));
    }
    assert!(ws.coverage_curve(&[]).is_empty());
}

#[test]
fn visit_counts_sum_to_points_inside() {
    let ws = paper_workplace();
    let robot = arnold_core::Robot::default();
    // The raw trajectory leaves Ω: the counts only see the points inside.
    let raw = robot.trajectory([18.0, 18.0], 800);
    let inside = raw.iter().filter(|p| ws.contains(**p)).count();
    assert!(
        inside > 0 && inside < raw.len(),
        "test needs a path that leaves Ω"
    );
    let counts = ws.visit_counts(&raw);
    assert_eq!(counts.len(), 400);
    assert_eq!(counts.iter().map(|&c| c as usize).sum::<usize>(), inside);
    let nonzero = counts.iter().filter(|&&c| c > 0).count();
    assert_eq!(nonzero as f64 / 400.0, ws.coverage(&raw));
    let counts = ws.visit_counts(&[[0.5, 0.5], [0.5, 0.6], [20.0, 20.0], [21.0, 0.0]]);
    assert_eq!((counts[0], counts[399]), (2, 1));
    assert_eq!(counts.iter().sum::<u32>(), 3);
}

#[test]
fn grid_clear_forgets_cells() {
    let ws = paper_workplace();
    let mut g = Grid::new(&ws);
    assert!(g.visit(&ws, [1.5, 1.5]));
    assert!(!g.visit(&ws, [1.2, 1.7]));
    assert!(!g.visit(&ws, [-1.0, 1.7]));
    assert_eq!(g.covered(), 1);
    assert!(g.is_covered(21));
    g.clear();
    assert_eq!(g.covered(), 0);
    assert!(!g.is_covered(21));
    assert!(g.visit(&ws, [1.5, 1.5]));
    assert_eq!(g.rate(), 1.0 / 400.0);
}

#[test]
fn constructor_errors_name_the_parameter() {
    for bad in [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (name, args) in [
            ("width", (bad, 20.0, 1.0)),
            ("height", (20.0, bad, 1.0)),
            ("cell", (20.0, 20.0, bad)),
        ] {
            let e = Workplace::new(args.0, args.1, args.2).unwrap_err();
            match &e {
                Error::InvalidParameter { name: n, .. } => assert_eq!(*n, name),
                other => panic!("{name} = {bad}: {other:?}"),
            }
            let msg = e.to_string();
            assert!(msg.contains(name), "{msg}");
            assert!(msg.contains(&bad.to_string()), "{msg}");
            assert!(msg.contains("> 0"), "{msg}");
        }
    }
    let e = Workplace::new(20.0, 20.0, -1.0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid cell = -1: expected a finite number > 0"
    );
}

#[test]
fn too_many_cells_is_too_large() {
    for (w, h, c) in [(1e5, 1e5, 1.0), (1.0, 1.0, 1e-300), (1e308, 1e308, 1e-308)] {
        match Workplace::new(w, h, c) {
            Err(Error::TooLarge {
                requested, limit, ..
            }) => {
                assert_eq!(limit, MAX_CELLS);
                assert!(requested > limit);
            }
            other => panic!("({w}, {h}, {c}): {other:?}"),
        }
    }
    let e = Workplace::new(1e5, 1e5, 1.0).unwrap_err();
    assert!(e.to_string().contains("cells"), "{e}");
    // Exactly at the limit is accepted.
    let ws = Workplace::new(4e3, 4e3, 1.0).unwrap();
    assert_eq!(ws.n_cells() as u128, MAX_CELLS);
}

/// Coordinates so far apart that `max - min` overflows must still map into Ω (no NaN, no inf).
#[test]
fn compress_survives_an_overflowing_span() {
    let ws = paper_workplace();
    let path = [
        [-f64::MAX, 0.0],
        [f64::MAX, 1.0],
        [0.0, 0.5],
        [1e308, -1e308],
        [-1e300, 1e308],
    ];
    let m = ws.compress(&path);
    for p in &m {
        assert!(ws.contains(*p), "{p:?}");
    }
    assert_eq!(m[0][0], 0.0);
    assert_eq!(m[1][0], 20.0);
    assert!((m[2][0] - 10.0).abs() < 1e-12, "{:?}", m[2]);
    assert_eq!(m[3][1], 0.0);
    assert_eq!(m[4][1], 20.0);
    assert_eq!(ws.coverage(&m), ws.coverage(&ws.compress(&m)));
}
