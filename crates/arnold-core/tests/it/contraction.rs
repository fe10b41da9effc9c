//! The contraction transformation (paper Eqs. 13–20, docs/conventions.md#contraction).

use crate::common::{in_rect, paper_workplace, same_bits};
use arnold_core::contraction::{axis_maps, AxisMap};
use arnold_core::{contract, Error, Robot, Workplace};

/// A mapped chaotic trajectory: spans Ω exactly, starts somewhere inside.
fn mapped_path(ws: &Workplace, start: [f64; 2], n: usize) -> Vec<[f64; 2]> {
    ws.compress(&Robot::default().trajectory(start, n))
}

#[test]
fn start_lands_on_target_and_path_stays_inside() {
    let ws = Workplace::new(20.0, 15.0, 1.0).unwrap();
    let path = mapped_path(&ws, [3.7, 6.1], 900);
    let s = path[0];
    for target in [
        [0.1, 0.1],
        [19.9, 14.9],
        [s[0], s[1]],
        [s[0] + 1e-9, s[1] - 1e-9],
        [7.3, 11.0],
        [13.0, 2.0],
        [0.0, 7.5],
        [20.0, 15.0],
    ] {
        let c = contract(&ws, &path, target).unwrap();
        assert_eq!(c.path.len(), path.len());
        assert!(
            same_bits(c.path[0], target),
            "{:?} vs {target:?}",
            c.path[0]
        );
        for p in &c.path {
            assert!(
                in_rect(*p, 20.0, 15.0),
                "{p:?} outside for target {target:?}"
            );
        }
        for k in 0..2 {
            let f = c.factors[k];
            assert!((0.0..=1.0).contains(&f), "factor {f}");
        }
        // The map of each axis is the formula of docs/conventions.md#contraction.
        let (w, h) = (20.0, 15.0);
        for (p, q) in path.iter().zip(&c.path).skip(1) {
            for (k, len) in [(0, w), (1, h)] {
                let (sk, ek) = (s[k], target[k]);
                let want = if sk > ek {
                    ek / sk * p[k]
                } else if sk < ek {
                    len - (len - ek) / (len - sk) * (len - p[k])
                } else {
                    p[k]
                };
                assert!(
                    (q[k] - want).abs() <= 1e-12 * len,
                    "axis {k}: {} vs {want}",
                    q[k]
                );
            }
        }
        // The contraction preserves the order of the points along each axis.
        let mut idx: Vec<usize> = (0..path.len()).collect();
        idx.sort_by(|&a, &b| path[a][0].total_cmp(&path[b][0]));
        for w in idx.windows(2) {
            if w[0] != 0 && w[1] != 0 {
                assert!(c.path[w[0]][0] <= c.path[w[1]][0]);
            }
        }
    }
}

#[test]
fn factors_match_the_spec_formula() {
    let ws = paper_workplace();
    let path = vec![[8.0, 4.0], [0.0, 0.0], [20.0, 20.0], [10.0, 10.0]];
    // x: s = 8 > e = 2 -> k = 2/8, anchored at 0; y: s = 4 < e = 16 -> k = 4/16, anchored at 20.
    let c = contract(&ws, &path, [2.0, 16.0]).unwrap();
    assert_eq!(c.factors, [0.25, 0.25]);
    assert_eq!(
        c.path,
        vec![[2.0, 16.0], [0.0, 15.0], [5.0, 20.0], [2.5, 17.5]]
    );
    let maps = axis_maps(&ws, path[0], [2.0, 16.0]);
    assert_eq!(
        maps[0],
        AxisMap {
            factor: 0.25,
            anchor: 0.0
        }
    );
    assert_eq!(
        maps[1],
        AxisMap {
            factor: 0.25,
            anchor: 20.0
        }
    );
}

#[test]
fn equal_coordinate_is_the_identity() {
    let ws = paper_workplace();
    let path = mapped_path(&ws, [5.0, 5.0], 500);
    let c = contract(&ws, &path, path[0]).unwrap();
    assert_eq!(c.factors, [1.0, 1.0]);
    assert_eq!(c.path, path);
    // Only x equal: x untouched bit for bit, y moved.
    let target = [path[0][0], (path[0][1] + 20.0) / 2.0];
    let c = contract(&ws, &path, target).unwrap();
    assert_eq!(c.factors[0], 1.0);
    assert!(c.factors[1] < 1.0);
    for (p, q) in path.iter().zip(&c.path) {
        assert_eq!(p[0].to_bits(), q[0].to_bits());
    }
    assert_eq!(AxisMap::new(0.0, 0.0, 20.0).factor, 1.0);
    assert_eq!(AxisMap::new(20.0, 20.0, 20.0).factor, 1.0);
}

#[test]
fn target_on_a_wall_collapses_the_axis() {
    let ws = Workplace::new(20.0, 10.0, 1.0).unwrap();
    let path = mapped_path(&ws, [4.0, 6.0], 400);
    assert!(path[0][0] > 0.0 && path[0][0] < 20.0 && path[0][1] > 0.0 && path[0][1] < 10.0);
    // e_x == 0 < s_x: x collapses to 0; e_y == H > s_y: y collapses to H.
    let c = contract(&ws, &path, [0.0, 10.0]).unwrap();
    assert_eq!(c.factors, [0.0, 0.0]);
    for p in &c.path {
        assert_eq!(*p, [0.0, 10.0]);
    }
    // e_x == W > s_x: x collapses to W; e_y == 0 < s_y: y collapses to 0.
    let c = contract(&ws, &path, [20.0, 0.0]).unwrap();
    assert_eq!(c.factors, [0.0, 0.0]);
    for p in &c.path {
        assert_eq!(*p, [20.0, 0.0]);
    }
    // Corners on both diagonals, and the start itself on a wall.
    for corner in [[0.0, 0.0], [20.0, 10.0]] {
        let c = contract(&ws, &path, corner).unwrap();
        assert!(c.path.iter().all(|p| *p == corner));
        assert!(c.factors.iter().all(|f| f.is_finite()));
    }
    let on_wall = vec![[0.0, 10.0], [5.0, 5.0], [20.0, 0.0]];
    let c = contract(&ws, &on_wall, [3.0, 4.0]).unwrap();
    assert_eq!(c.factors, [17.0 / 20.0, 0.4]);
    assert_eq!(c.path[0], [3.0, 4.0]);
    assert!(c.path.iter().all(|p| in_rect(*p, 20.0, 10.0)));
    // An already collapsed axis map never produces NaN.
    let m = AxisMap::new(5.0, 0.0, 20.0);
    assert_eq!((m.factor, m.apply(20.0, 20.0)), (0.0, 0.0));
    let m = AxisMap::new(5.0, 20.0, 20.0);
    assert_eq!((m.factor, m.apply(0.0, 20.0)), (0.0, 20.0));
}

#[test]
fn single_point_path() {
    let ws = paper_workplace();
    let c = contract(&ws, &[[4.0, 4.0]], [1.0, 19.0]).unwrap();
    assert_eq!(c.path, vec![[1.0, 19.0]]);
}

#[test]
fn errors() {
    let ws = paper_workplace();
    let e = contract(&ws, &[], [1.0, 1.0]).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "path", .. }),
        "{e:?}"
    );
    let e = contract(&ws, &[[1.0, 1.0], [2.0, 20.5], [3.0, 3.0]], [1.0, 1.0]).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "path", .. }),
        "{e:?}"
    );
    // The message names the first offending point.
    assert!(e.to_string().contains("point 1"), "{e}");
    let e = contract(&ws, &[[f64::NAN, 1.0]], [1.0, 1.0]).unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { name: "path", .. }),
        "{e:?}"
    );
    for target in [
        [-0.1, 1.0],
        [1.0, 20.1],
        [f64::NAN, 1.0],
        [1.0, f64::INFINITY],
    ] {
        let e = contract(&ws, &[[1.0, 1.0]], target).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { name: "target", .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("target"), "{e}");
    }
}
