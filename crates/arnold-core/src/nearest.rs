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
        push(&mut heap, k, Near::of(c, e, index));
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

/// A bucket grid over the candidates' mapped starts that answers [`k_nearest`] without looking
/// at every record: the buckets are visited ring by ring outwards from the end, and the search
/// stops once no bucket left can hold a record nearer than the `k`-th kept. The kept set and its
/// order are [`k_nearest`]'s (the same heap under the same total order), tested against it.
#[derive(Debug, Clone)]
pub struct NearIndex {
    lo: [f64; 2],
    size: f64,
    nx: usize,
    ny: usize,
    /// Margin subtracted from a ring's distance bound, covering the rounding of the bucket
    /// assignment and of the squared distances.
    slack: f64,
    /// `items[offsets[b]..offsets[b + 1]]`: the records of bucket `b` (row-major).
    offsets: Vec<usize>,
    items: Vec<usize>,
}

/// About this many records per bucket.
const PER_BUCKET: f64 = 16.0;
/// At most this many buckets per axis.
const MAX_BUCKETS: usize = 2048;

impl NearIndex {
    pub fn new(cands: &[Candidate]) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for c in cands {
            for a in 0..2 {
                lo[a] = lo[a].min(c.mapped_start[a]);
                hi[a] = hi[a].max(c.mapped_start[a]);
            }
        }
        if cands.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let span = [hi[0] - lo[0], hi[1] - lo[1]];
        let wanted = (cands.len() as f64 / PER_BUCKET).max(1.0);
        let longest = span[0].max(span[1]);
        // Square buckets of about PER_BUCKET records each (as square roots, so that huge spans
        // do not overflow), at most MAX_BUCKETS per axis.
        let side = |s: f64| s.max(longest * 1e-3).sqrt();
        let mut size = side(span[0]) * side(span[1]) / wanted.sqrt();
        size = size.max(longest / (MAX_BUCKETS - 1) as f64);
        if !(size.is_finite() && size > 0.0) {
            // All starts on one point (or none), or spans beyond f64: one bucket per axis
            // length that is finite, else a single bucket.
            size = if longest.is_finite() && longest > 0.0 {
                longest
            } else {
                1.0
            };
        }
        let count = |s: f64| {
            let c = (s / size).floor();
            if c.is_finite() && c >= 0.0 {
                (c.min((MAX_BUCKETS - 1) as f64) as usize) + 1
            } else {
                1
            }
        };
        let (nx, ny) = (count(span[0]), count(span[1]));
        let scale = lo[0]
            .abs()
            .max(lo[1].abs())
            .max(hi[0].abs())
            .max(hi[1].abs());
        let mut index = NearIndex {
            lo,
            size,
            nx,
            ny,
            slack: 1e-9 * (scale + size),
            offsets: vec![0; nx * ny + 1],
            items: vec![0; cands.len()],
        };
        let bucket_of: Vec<usize> = cands.iter().map(|c| index.bucket(c.mapped_start)).collect();
        for &b in &bucket_of {
            index.offsets[b + 1] += 1;
        }
        for b in 0..nx * ny {
            index.offsets[b + 1] += index.offsets[b];
        }
        let mut fill = index.offsets.clone();
        for (i, &b) in bucket_of.iter().enumerate() {
            index.items[fill[b]] = i;
            fill[b] += 1;
        }
        index
    }

    fn cell(&self, v: f64, axis: usize, n: usize) -> usize {
        let t = ((v - self.lo[axis]) / self.size).floor();
        if t >= 0.0 {
            (t as usize).min(n - 1)
        } else {
            0
        }
    }

    fn bucket(&self, p: [f64; 2]) -> usize {
        self.cell(p[1], 1, self.ny) * self.nx + self.cell(p[0], 0, self.nx)
    }

    /// [`k_nearest`] of `cands` (the records this index was built on).
    pub fn k_nearest(
        &self,
        cands: &[Candidate],
        used: &[bool],
        e: [f64; 2],
        k: usize,
        out: &mut Vec<usize>,
    ) {
        let mut heap: BinaryHeap<Near> = BinaryHeap::with_capacity(k.min(cands.len()) + 1);
        let (bx, by) = (
            self.cell(e[0], 0, self.nx) as isize,
            self.cell(e[1], 1, self.ny) as isize,
        );
        let rings = self.nx.max(self.ny) as isize;
        for r in 0..=rings {
            // Ring r: the buckets at Chebyshev distance r from e's bucket.
            for jy in (by - r).max(0)..=(by + r).min(self.ny as isize - 1) {
                let edge = jy == by - r || jy == by + r;
                let step = if edge { 1 } else { 2 * r.max(1) };
                let mut jx = bx - r;
                while jx <= bx + r {
                    if jx >= 0 && jx < self.nx as isize {
                        let b = jy as usize * self.nx + jx as usize;
                        for &index in &self.items[self.offsets[b]..self.offsets[b + 1]] {
                            if !used[index] {
                                push(&mut heap, k, Near::of(&cands[index], e, index));
                            }
                        }
                    }
                    jx += step;
                }
            }
            // Every record of ring r + 1 and beyond is at least r bucket sides from e.
            let bound = (r as f64 * self.size - self.slack).max(0.0);
            if heap.len() == k && heap.peek().is_some_and(|w| bound * bound > w.d) {
                break;
            }
        }
        out.clear();
        out.extend(heap.into_sorted_vec().into_iter().map(|x| x.index));
    }
}

/// Keeps the `k` least items of `heap` (its top the worst kept).
fn push(heap: &mut BinaryHeap<Near>, k: usize, item: Near) {
    if heap.len() < k {
        heap.push(item);
    } else if item < *heap.peek().expect("k >= 1") {
        heap.pop();
        heap.push(item);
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

    /// A small deterministic generator (xorshift) for the index test.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn the_index_answers_as_the_scan_does() {
        // Spread, clustered, duplicated and degenerate (one point, one line) sets of mapped
        // starts; ends inside and far outside their extent; some records used; k from 1 to more
        // than the set.
        let mut st = 0x9e3779b97f4a7c15u64;
        for case in 0..60 {
            let n = [1, 2, 7, 50, 300, 2000][case % 6];
            let kind = case % 5;
            let cands: Vec<Candidate> = (0..n)
                .map(|i| {
                    let (u, v) = (uniform(&mut st), uniform(&mut st));
                    let p = match kind {
                        0 if case % 2 == 0 => [u * 20.0, v * 20.0],
                        0 => [u * 1e300 - 5e299, v * 1e160],
                        1 => [3.0 + 0.01 * u, 5.0 + 0.01 * v],
                        2 => [(u * 4.0).floor(), (v * 4.0).floor()],
                        3 => [7.0, 7.0],
                        _ => [u * 80.0, 2.0],
                    };
                    Candidate {
                        start: [0.0, 0.0],
                        n: 1,
                        mapped_start: p,
                        mapped_end: p,
                        coverage: (i % 3) as f64 / 4.0,
                        raw_bounds: None,
                    }
                })
                .collect();
            let index = NearIndex::new(&cands);
            let used: Vec<bool> = (0..n).map(|_| uniform(&mut st) < 0.3).collect();
            for q in 0..20 {
                let e = if q % 4 == 3 {
                    [
                        uniform(&mut st) * 400.0 - 200.0,
                        uniform(&mut st) * 400.0 - 200.0,
                    ]
                } else {
                    cands[q % n].mapped_start
                };
                for k in [1, 3, 16, 400, n + 5] {
                    let (mut want, mut got) = (Vec::new(), Vec::new());
                    k_nearest(&cands, &used, e, k, &mut want);
                    index.k_nearest(&cands, &used, e, k, &mut got);
                    assert_eq!(got, want, "case {case}, e {e:?}, k {k}");
                }
            }
        }
    }
}
