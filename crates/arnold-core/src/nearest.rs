//! Nearness, the one rule both selections share: a candidate is as near as the squared distance
//! from its mapped start to the current end, ties broken by higher coverage, then lower index.
//! The paper's selection takes the nearest (in tiers that keep the path off the walls); the
//! greedy selection looks at the `k` nearest.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use crate::candidates::Candidate;
use crate::contraction::axis_maps;
use crate::workplace::Workplace;

/// A candidate in the `k`-nearest heap: ordered by distance, then higher coverage, then index
/// (the planner's tie rule), so the heap's top is the worst kept.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Near {
    d: f64,
    coverage: f64,
    index: usize,
}

impl Ord for Near {
    fn cmp(&self, o: &Self) -> Ordering {
        self.d
            .total_cmp(&o.d)
            .then(o.coverage.total_cmp(&self.coverage))
            .then(self.index.cmp(&o.index))
    }
}
impl PartialOrd for Near {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl PartialEq for Near {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Near {}

/// Indices of the `k` unused candidates whose mapped start is nearest `e`, nearest first (ties:
/// higher coverage, then lower index), into `out`.
pub fn k_nearest(cands: &[Candidate], used: &[bool], e: [f64; 2], k: usize, out: &mut Vec<usize>) {
    // `k` is the caller's (validated >= 1, not bounded): never reserve more than there is.
    let mut heap: BinaryHeap<Near> = BinaryHeap::with_capacity(k.min(cands.len()) + 1);
    for (index, c) in cands.iter().enumerate() {
        if used[index] {
            continue;
        }
        let item = Near::of(c, e, index);
        if heap.len() < k {
            heap.push(item);
        } else if item < *heap.peek().expect("k >= 1") {
            heap.pop();
            heap.push(item);
        }
    }
    out.clear();
    out.extend(heap.into_sorted_vec().into_iter().map(|x| x.index));
}

impl Near {
    /// The nearness of record `index` (`c`) to the end `e`.
    #[inline]
    fn of(c: &Candidate, e: [f64; 2], index: usize) -> Near {
        let d = (c.mapped_start[0] - e[0]).powi(2) + (c.mapped_start[1] - e[1]).powi(2);
        Near {
            d,
            coverage: c.coverage,
            index,
        }
    }
}

/// Whether `p` lies on a wall of Ω.
fn on_wall(ws: &Workplace, p: [f64; 2]) -> bool {
    p[0] <= 0.0 || p[0] >= ws.width() || p[1] <= 0.0 || p[1] >= ws.height()
}

/// Index of the unused candidate whose mapped start is nearest `e` (ties: higher coverage, then
/// lower index), in the best tier that has one: tier 0, contraction factors both >= `min_factor`
/// and the contracted end off the walls; tier 1, the contracted end off the walls; tier 2, any.
///
/// Why the end must stay off the walls: most mapped trajectories end on a wall (the robot drifts,
/// so the end is an extreme of the min–max), and a path that ends on a wall can only be extended by
/// collapsing that axis onto the wall (factor 0, docs/conventions.md#contraction), so the literal
/// nearest rule stalls.
pub fn nearest(
    ws: &Workplace,
    cands: &[Candidate],
    used: &[bool],
    e: [f64; 2],
    min_factor: f64,
    avoid_walls: bool,
) -> Option<usize> {
    let (w, h) = (ws.width(), ws.height());
    let mut best: Option<(u8, Near)> = None;
    for (i, c) in cands.iter().enumerate() {
        if used[i] {
            continue;
        }
        let maps = axis_maps(ws, c.mapped_start, e);
        let end = [
            maps[0].apply(c.mapped_end[0], w),
            maps[1].apply(c.mapped_end[1], h),
        ];
        let tier = match (
            avoid_walls && on_wall(ws, end),
            maps[0].factor >= min_factor && maps[1].factor >= min_factor,
        ) {
            (false, true) => 0,
            (false, false) => 1,
            (true, _) => 2,
        };
        // Within a tier, the same order as `k_nearest` (the tier compares first).
        let key = (tier, Near::of(c, e, i));
        if best.is_none_or(|b| key < b) {
            best = Some(key);
        }
    }
    best.map(|(_, near)| near.index)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_nearest_orders_by_distance_then_coverage_then_index() {
        let c = |x: f64, coverage: f64| Candidate {
            start: [0.0, 0.0],
            n: 1,
            mapped_start: [x, 0.0],
            mapped_end: [0.0, 0.0],
            coverage,
            raw_bounds: None,
        };
        let cands = [
            c(3.0, 0.5),
            c(1.0, 0.4),
            c(1.0, 0.6),
            c(2.0, 0.5),
            c(1.0, 0.6),
        ];
        let mut out = Vec::new();
        k_nearest(&cands, &[false; 5], [0.0, 0.0], 4, &mut out);
        assert_eq!(out, vec![2, 4, 1, 3]);
        let used = [false, false, true, false, false];
        k_nearest(&cands, &used, [0.0, 0.0], 10, &mut out);
        assert_eq!(out, vec![4, 1, 3, 0]);
    }
}
