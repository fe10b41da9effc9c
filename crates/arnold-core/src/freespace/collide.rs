//! Exact geometry of the collision checker: where a segment first comes within `r` of a closed
//! axis-aligned box (the box grown by a disc of radius `r`), and of the open rectangle that keeps
//! a disc of radius `r` inside the map.

use crate::footprint::{box_entry, point_box};

/// The first `s ∈ [0, 1]` at which `a + s d` is within `r` of `c`, or `None`.
fn disc_entry(a: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let w = [a[0] - c[0], a[1] - c[1]];
    let cc = w[0] * w[0] + w[1] * w[1] - r * r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    let aa = d[0] * d[0] + d[1] * d[1];
    if aa == 0.0 {
        return None;
    }
    let bb = 2.0 * (d[0] * w[0] + d[1] * w[1]);
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return None;
    }
    let s = (-bb - disc.sqrt()) / (2.0 * aa);
    (0.0..=1.0).contains(&s).then_some(s)
}

/// The first `s ∈ [0, 1]` at which the segment `a → b` comes within `r` of the closed box `bx`
/// (`[x0, x1, y0, y1]`): the box grown by `r` is two crossed rectangles and four corner discs.
/// Call it when the segment is known to come that close; rounding at a tangency is resolved by
/// the point of closest approach.
pub fn rounded_box_entry(a: [f64; 2], b: [f64; 2], bx: [f64; 4], r: f64) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let mut best: Option<f64> = None;
    let mut take = |s: Option<f64>| {
        if let Some(s) = s {
            best = Some(best.map_or(s, |t: f64| t.min(s)));
        }
    };
    take(box_entry(a, d, [bx[0] - r, bx[1] + r, bx[2], bx[3]]));
    take(box_entry(a, d, [bx[0], bx[1], bx[2] - r, bx[3] + r]));
    for c in [
        [bx[0], bx[2]],
        [bx[1], bx[2]],
        [bx[0], bx[3]],
        [bx[1], bx[3]],
    ] {
        take(disc_entry(a, d, c, r));
    }
    best.unwrap_or_else(|| closest_approach(a, d, bx))
}

/// The parameter of the point of `a + s d` (s in [0, 1]) nearest the box, among the endpoints
/// and the projections of the corners.
fn closest_approach(a: [f64; 2], d: [f64; 2], bx: [f64; 4]) -> f64 {
    let len2 = d[0] * d[0] + d[1] * d[1];
    let mut cands = vec![0.0, 1.0];
    if len2 > 0.0 {
        for c in [
            [bx[0], bx[2]],
            [bx[1], bx[2]],
            [bx[0], bx[3]],
            [bx[1], bx[3]],
        ] {
            let s = ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1]) / len2;
            cands.push(s.clamp(0.0, 1.0));
        }
    }
    let dist = |s: f64| point_box([a[0] + s * d[0], a[1] + s * d[1]], bx);
    cands
        .into_iter()
        .fold((f64::INFINITY, 0.0), |(bd, bs), s| {
            let e = dist(s);
            if e < bd {
                (e, s)
            } else {
                (bd, bs)
            }
        })
        .1
}

/// The first `s ∈ [0, 1]` at which `a + s (b − a)` leaves the open rectangle
/// `(lo_x, hi_x) × (lo_y, hi_y)` (0 if `a` is not inside), or `None` if the segment stays in it.
pub fn open_rect_exit(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> Option<f64> {
    if !(0..2).all(|k| a[k] > lo[k] && a[k] < hi[k]) {
        return Some(0.0);
    }
    let mut exit: Option<f64> = None;
    for k in 0..2 {
        let d = b[k] - a[k];
        let s = if d > 0.0 {
            (hi[k] - a[k]) / d
        } else if d < 0.0 {
            (lo[k] - a[k]) / d
        } else {
            continue;
        };
        if s <= 1.0 {
            exit = Some(exit.map_or(s, |e: f64| e.min(s)));
        }
    }
    // Rounding can put the exit parameter of a segment ending on the edge at 1 + ulp.
    if exit.is_none() && !(0..2).all(|k| b[k] > lo[k] && b[k] < hi[k]) {
        exit = Some(1.0);
    }
    exit
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entry_into_a_rounded_box() {
        let bx = [2.0, 3.0, 0.0, 1.0];
        // Along y = 0.5 from x = 0 to 4: enters the grown box (r = 0.5) at x = 1.5.
        let s = rounded_box_entry([0.0, 0.5], [4.0, 0.5], bx, 0.5);
        assert!((s - 1.5 / 4.0).abs() < 1e-15);
        // Along y = 1.3 past the top-left corner (2, 1): the disc of radius 0.5 meets
        // y = 1.3 at x = 2 - 0.4.
        let s = rounded_box_entry([0.0, 1.3], [4.0, 1.3], bx, 0.5);
        assert!((s - 1.6 / 4.0).abs() < 1e-12);
        // Starting inside: 0.
        assert_eq!(rounded_box_entry([2.5, 0.5], [9.0, 9.0], bx, 0.1), 0.0);
    }

    #[test]
    fn exit_from_an_open_rectangle() {
        let (lo, hi) = ([0.5, 0.5], [9.5, 9.5]);
        assert_eq!(open_rect_exit([1.0, 1.0], [2.0, 2.0], lo, hi), None);
        assert_eq!(open_rect_exit([0.5, 1.0], [2.0, 2.0], lo, hi), Some(0.0));
        let s = open_rect_exit([5.0, 5.0], [15.0, 5.0], lo, hi).unwrap();
        assert!((s - 0.45).abs() < 1e-15);
    }
}
