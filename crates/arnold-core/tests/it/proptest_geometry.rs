//! Properties of the Map, coverage and contraction over arbitrary finite inputs
//! (docs/conventions.md).

use crate::common::{in_rect, same_bits};
use arnold_core::contraction::{axis_maps, axis_maps_at_most, contract_into, AxisMap};
use arnold_core::{contract, Workplace};
use proptest::prelude::*;

/// Any finite double, weighted towards moderate values but reaching the extremes (overflowing
/// differences, subnormals, signed zeros).
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -30.0..30.0f64,
        2 => -1e6..1e6f64,
        1 => prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
        1 => prop_oneof![Just(f64::MAX), Just(-f64::MAX), 1e307..f64::MAX, -f64::MAX..-1e307],
        1 => Just(0.0),
    ]
}

fn point() -> impl Strategy<Value = [f64; 2]> {
    [finite(), finite()]
}

/// A workplace with at most 60 x 60 cells, sides not necessarily multiples of the cell.
fn workplace() -> impl Strategy<Value = Workplace> {
    (0.1..100.0f64, 0.1..100.0f64, 1.0..60.0f64)
        .prop_map(|(w, h, k)| Workplace::new(w, h, w.max(h) / k).expect("valid workplace"))
}

/// A coordinate in `[0, len]`, often exactly on a wall.
fn inside(len: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => (0.0..=1.0f64).prop_map(move |u| u * len),
        1 => Just(0.0),
        1 => Just(len),
    ]
}

/// A mapped path and a target inside its workplace.
fn mapped_and_target() -> impl Strategy<Value = (Workplace, Vec<[f64; 2]>, [f64; 2])> {
    (workplace(), prop::collection::vec(point(), 1..80)).prop_flat_map(|(ws, raw)| {
        let path = ws.compress(&raw);
        let target = [inside(ws.width()), inside(ws.height())];
        (Just(ws), Just(path), target)
    })
}

proptest! {
    #[test]
    fn map_spans_the_workplace(ws in workplace(), raw in prop::collection::vec(point(), 0..120)) {
        let m = ws.compress(&raw);
        prop_assert_eq!(m.len(), raw.len());
        let lens = [ws.width(), ws.height()];
        for p in &m {
            prop_assert!(in_rect(*p, lens[0], lens[1]), "{:?} outside", p);
        }
        for k in 0..2 {
            if raw.is_empty() {
                break;
            }
            let lo = raw.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = raw.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            let mlo = m.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let mhi = m.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            if hi > lo {
                prop_assert_eq!(mlo, 0.0);
                prop_assert_eq!(mhi, lens[k]);
            } else {
                prop_assert!(m.iter().all(|p| p[k] == lens[k] / 2.0));
            }
            // Order along each axis is preserved (the Map is monotone).
            for (a, b) in raw.iter().zip(&m) {
                for (c, d) in raw.iter().zip(&m) {
                    if a[k] < c[k] {
                        prop_assert!(b[k] <= d[k]);
                    }
                }
            }
        }
    }

    #[test]
    fn coverage_invariants(ws in workplace(), raw in prop::collection::vec(point(), 0..120), map in any::<bool>()) {
        let path = if map { ws.compress(&raw) } else { raw };
        let cov = ws.coverage(&path);
        prop_assert!((0.0..=1.0).contains(&cov));
        let curve = ws.coverage_curve(&path);
        prop_assert_eq!(curve.len(), path.len());
        for w in curve.windows(2) {
            prop_assert!(w[1] >= w[0]);
        }
        for (i, c) in curve.iter().enumerate() {
            prop_assert_eq!(*c, ws.coverage(&path[..=i]));
        }
        let counts = ws.visit_counts(&path);
        prop_assert_eq!(counts.len(), ws.n_cells());
        let inside = path.iter().filter(|p| ws.contains(**p)).count();
        prop_assert_eq!(counts.iter().map(|&c| c as usize).sum::<usize>(), inside);
        let nonzero = counts.iter().filter(|&&c| c > 0).count();
        prop_assert_eq!(nonzero as f64 / ws.n_cells() as f64, cov);
        if map && !path.is_empty() {
            // Every mapped point is counted.
            prop_assert_eq!(inside, path.len());
        }
        // The cell of each point holds it (the last column and row absorb the far edge).
        let cell = ws.cell();
        for p in &path {
            match ws.cell_index(*p) {
                None => prop_assert!(!in_rect(*p, ws.width(), ws.height())),
                Some(i) => {
                    let (ix, iy) = (i % ws.nx(), i / ws.nx());
                    prop_assert!(iy < ws.ny());
                    for (v, j, n) in [(p[0], ix, ws.nx()), (p[1], iy, ws.ny())] {
                        let tol = 1e-9 * cell;
                        prop_assert!(v >= j as f64 * cell - tol, "{} in cell {}", v, j);
                        prop_assert!(j == n - 1 || v < (j + 1) as f64 * cell + tol, "{} in cell {}", v, j);
                    }
                }
            }
        }
    }

    #[test]
    fn contraction_lands_on_the_target_and_stays_inside((ws, path, target) in mapped_and_target()) {
        let c = contract(&ws, &path, target).unwrap();
        let lens = [ws.width(), ws.height()];
        prop_assert_eq!(c.path.len(), path.len());
        prop_assert!(same_bits(c.path[0], target));
        for p in &c.path {
            prop_assert!(in_rect(*p, lens[0], lens[1]), "{:?} outside", p);
        }
        for k in 0..2 {
            let f = c.factors[k];
            prop_assert!((0.0..=1.0).contains(&f), "factor {}", f);
            let m = AxisMap::new(path[0][k], target[k], lens[k]);
            prop_assert_eq!(m.factor, f);
            // Monotone along each axis, and a shrink: distances do not grow.
            for i in 1..path.len() {
                for j in 1..path.len() {
                    if path[i][k] < path[j][k] {
                        prop_assert!(c.path[i][k] <= c.path[j][k]);
                    }
                    let before = (path[i][k] - path[j][k]).abs();
                    let after = (c.path[i][k] - c.path[j][k]).abs();
                    prop_assert!(after <= before * (1.0 + 1e-12) + 1e-12 * lens[k]);
                }
                // The formula of docs/conventions.md#contraction, up to rounding.
                let want = m.anchor + f * (path[i][k] - m.anchor);
                prop_assert!((c.path[i][k] - want).abs() <= 1e-12 * lens[k]);
            }
        }
    }

    #[test]
    fn a_capped_contraction_still_lands_on_the_target_inside_and_shrinks_more(
        (ws, path, target) in mapped_and_target(),
        caps in (0.0..=1.2f64, 0.0..=1.2f64),
    ) {
        let lens = [ws.width(), ws.height()];
        let caps = [caps.0, caps.1];
        let wall = axis_maps(&ws, path[0], target);
        let capped = axis_maps_at_most(&ws, path[0], target, caps);
        let mut out = Vec::new();
        contract_into(&ws, &path, target, &capped, &mut out);
        prop_assert!(same_bits(out[0], target));
        for k in 0..2 {
            let m = capped[k];
            prop_assert_eq!(m.factor, wall[k].factor.min(caps[k]));
            if wall[k].factor <= caps[k] {
                prop_assert_eq!(m, wall[k]);
            }
            // The start's image is the target, up to rounding.
            let s = m.apply(path[0][k], lens[k]);
            prop_assert!((s - target[k]).abs() <= 1e-9 * lens[k], "{} vs {}", s, target[k]);
            for i in 0..path.len() {
                let v = path[i][k];
                let q = m.apply(v, lens[k]);
                prop_assert!((0.0..=lens[k]).contains(&q));
                // e + f (v − s): the similarity about the target, up to rounding.
                let want = target[k] + m.factor * (v - path[0][k]);
                prop_assert!((q - want).abs() <= 1e-9 * lens[k], "{} vs {}", q, want);
                // Between the target and the uncapped image.
                let w = wall[k].apply(v, lens[k]);
                let (lo, hi) = (w.min(target[k]), w.max(target[k]));
                prop_assert!(q >= lo - 1e-9 * lens[k] && q <= hi + 1e-9 * lens[k]);
            }
        }
    }

    #[test]
    fn the_wall_form_keeps_the_bits_of_its_formula(
        len in 1e-3..1e6f64, f in 0.0..=1.0f64, t in 0.0..=1.0f64,
    ) {
        let v = t * len;
        let at_wall = AxisMap { factor: f, anchor: len }.apply(v, len);
        prop_assert_eq!(at_wall.to_bits(), (len - f * (len - v)).clamp(0.0, len).to_bits());
        let at_zero = AxisMap { factor: f, anchor: 0.0 }.apply(v, len);
        prop_assert_eq!(at_zero.to_bits(), (f * v).clamp(0.0, len).to_bits());
    }

    #[test]
    fn contraction_rejects_exactly_the_paths_outside(ws in workplace(), raw in prop::collection::vec(point(), 1..40), t in (0.0..=1.0f64, 0.0..=1.0f64)) {
        let target = [t.0 * ws.width(), t.1 * ws.height()];
        let outside = raw.iter().any(|p| !in_rect(*p, ws.width(), ws.height()));
        prop_assert_eq!(contract(&ws, &raw, target).is_err(), outside);
    }
}
