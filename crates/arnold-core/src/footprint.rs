//! Coverage by segments and by a robot or sensor footprint (docs/conventions.md#coverage, the
//! methods beyond points): a cell counts when the path's straight segments pass within a radius `r`
//! of it (`r = 0`: the cells the segments pass through).

use crate::error::{Error, Result};
use crate::workplace::{Grid, Workplace};

/// How a path covers cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// A cell counts once it holds a path point (Eq. 11; the paper's numbers).
    Points,
    /// Every cell the straight segment between consecutive points passes through (closed cells).
    Segments,
    /// Every cell within the footprint radius of the path (its segments), radius > 0.
    Footprint(f64),
}

impl Method {
    /// Parses `"points"`, `"segments"` or `"footprint"` (which needs `radius > 0`).
    pub fn parse(name: &str, radius: Option<f64>) -> Result<Self> {
        match (name, radius) {
            ("points", None) => Ok(Method::Points),
            ("segments", None) => Ok(Method::Segments),
            ("footprint", Some(r)) if r.is_finite() && r > 0.0 => Ok(Method::Footprint(r)),
            ("footprint", Some(r)) => Err(Error::invalid("radius", r, "a finite number > 0")),
            ("footprint", None) => Err(Error::invalid(
                "radius",
                "None",
                "a finite number > 0 for method \"footprint\"",
            )),
            ("points" | "segments", Some(r)) => Err(Error::invalid(
                "radius",
                r,
                "None unless method is \"footprint\"",
            )),
            _ => Err(Error::invalid(
                "method",
                format!("{name:?}"),
                "one of \"points\", \"segments\", \"footprint\"",
            )),
        }
    }

    fn radius(self) -> f64 {
        match self {
            Method::Footprint(r) => r,
            _ => 0.0,
        }
    }
}

/// Distance from `p` to the closed box `[x0, x1] × [y0, y1]`.
#[inline]
pub(crate) fn point_box(p: [f64; 2], b: [f64; 4]) -> f64 {
    let dx = (b[0] - p[0]).max(0.0).max(p[0] - b[1]);
    let dy = (b[2] - p[1]).max(0.0).max(p[1] - b[3]);
    dx.hypot(dy)
}

/// The squared distance from `p` to the closed box: a cheap first test against a squared
/// distance (no root), to within a few ulps of [`point_box`]².
#[inline]
pub(crate) fn point_box_squared(p: [f64; 2], b: [f64; 4]) -> f64 {
    let dx = (b[0] - p[0]).max(0.0).max(p[0] - b[1]);
    let dy = (b[2] - p[1]).max(0.0).max(p[1] - b[3]);
    dx * dx + dy * dy
}

/// A lower bound of [`segment_box`], squared: the gap between the box and the segment's
/// bounding box (a cheap first test: a box this far from the segment's bounding box is at least
/// this far from the segment).
#[inline]
pub(crate) fn segment_box_gap_squared(a: [f64; 2], b: [f64; 2], bx: [f64; 4]) -> f64 {
    let (lo, hi) = (
        [a[0].min(b[0]), a[1].min(b[1])],
        [a[0].max(b[0]), a[1].max(b[1])],
    );
    let dx = (bx[0] - hi[0]).max(0.0).max(lo[0] - bx[1]);
    let dy = (bx[2] - hi[1]).max(0.0).max(lo[1] - bx[3]);
    dx * dx + dy * dy
}

/// Distance from `p` to the segment `a → b`.
#[inline]
pub(crate) fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - (a[0] + t * dx)).hypot(p[1] - (a[1] + t * dy))
}

/// The first parameter `s ∈ [0, 1]` at which `a + s (b − a)` lies in the closed box
/// `[x0, x1] × [y0, y1]`, or `None` (Liang–Barsky).
pub(crate) fn box_entry(a: [f64; 2], d: [f64; 2], bx: [f64; 4]) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..2 {
        let (lo, hi) = (bx[2 * k], bx[2 * k + 1]);
        if d[k] == 0.0 {
            if a[k] < lo || a[k] > hi {
                return None;
            }
        } else {
            let (mut u, mut v) = ((lo - a[k]) / d[k], (hi - a[k]) / d[k]);
            if u > v {
                std::mem::swap(&mut u, &mut v);
            }
            t0 = t0.max(u);
            t1 = t1.min(v);
            if t0 > t1 {
                return None;
            }
        }
    }
    Some(t0)
}

/// Whether the segment `a → b` meets the closed box (Liang–Barsky clipping).
fn segment_hits_box(a: [f64; 2], b: [f64; 2], bx: [f64; 4]) -> bool {
    box_entry(a, [b[0] - a[0], b[1] - a[1]], bx).is_some()
}

/// Distance between the segment `a → b` and the closed box (0 if they meet). For two disjoint
/// convex sets in the plane the minimum is attained at a vertex of one of them.
pub(crate) fn segment_box(a: [f64; 2], b: [f64; 2], bx: [f64; 4]) -> f64 {
    if segment_hits_box(a, b, bx) {
        return 0.0;
    }
    let corners = [
        [bx[0], bx[2]],
        [bx[1], bx[2]],
        [bx[0], bx[3]],
        [bx[1], bx[3]],
    ];
    corners
        .iter()
        .map(|&c| point_segment(c, a, b))
        .fold(point_box(a, bx).min(point_box(b, bx)), f64::min)
}

/// `a + b` as an unevaluated pair `(s, e)` with `s + e = a + b` exactly (Knuth's TwoSum).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// The coordinate `1 - axis` of the point of the line through `a` and `b` whose coordinate `axis`
/// is `at`, in double-double arithmetic (error about 2^-100 of the largest magnitude involved), so
/// that a segment with endpoints at 1e16 and beyond is placed to a fraction of an ulp of the
/// workplace's coordinates. Coordinates are halved first, so differences cannot overflow.
fn line_at(a: [f64; 2], b: [f64; 2], axis: usize, at: f64) -> f64 {
    let o = 1 - axis;
    let (d, dl) = two_sum(b[axis] / 2.0, -a[axis] / 2.0);
    let (e, el) = two_sum(b[o] / 2.0, -a[o] / 2.0);
    let (t, tl) = two_sum(at / 2.0, -a[axis] / 2.0);
    // q = e / d in double-double.
    let qh = e / d;
    let ql = ((-qh).mul_add(d, e) + el - qh * dl) / d;
    // p = t · q.
    let ph = t * qh;
    let pl = t.mul_add(qh, -ph) + t * ql + tl * qh;
    let (sh, sl) = two_sum(a[o] / 2.0, ph);
    (sh + (sl + pl)) * 2.0
}

/// Clips the segment `a → b` to the box `[-m, w + m] × [-m, h + m]` around the workplace (Liang–
/// Barsky for which edges, [`line_at`] for where): `None` if it misses the box. Endpoints inside
/// are kept as they are. The clipped points are exact to double-double precision, so the part of
/// the segment near the workplace keeps the precision of the workplace's coordinates whatever the
/// endpoints' magnitude; repeated while an endpoint is far out (each pass shrinks the segment to
/// about the box's size times 1e-15 of its error).
fn clip(a: [f64; 2], b: [f64; 2], size: [f64; 2], margin: f64) -> Option<([f64; 2], [f64; 2])> {
    let (mut a, mut b) = (a, b);
    for _ in 0..32 {
        let len = (b[0] - a[0]).abs().max((b[1] - a[1]).abs()).min(f64::MAX);
        // The edges chosen may be off by the rounding of t (about len · 2^-52): a wider box keeps
        // every relevant point.
        let m = margin + 16.0 * f64::EPSILON * len;
        let inside = |p: [f64; 2]| (0..2).all(|k| p[k] >= -m && p[k] <= size[k] + m);
        if inside(a) && inside(b) {
            return Some((a, b));
        }
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let (mut e0, mut e1) = (None, None);
        for k in 0..2 {
            let (lo, hi) = (-m, size[k] + m);
            let d = b[k] / 2.0 - a[k] / 2.0;
            if d == 0.0 {
                if a[k] < lo || a[k] > hi {
                    return None;
                }
                continue;
            }
            let (mut u, mut v) = ((lo / 2.0 - a[k] / 2.0) / d, (hi / 2.0 - a[k] / 2.0) / d);
            let (mut eu, mut ev) = ((k, lo), (k, hi));
            if u > v {
                std::mem::swap(&mut u, &mut v);
                std::mem::swap(&mut eu, &mut ev);
            }
            if u > t0 {
                (t0, e0) = (u, Some(eu));
            }
            if v < t1 {
                (t1, e1) = (v, Some(ev));
            }
        }
        if t0 > t1 {
            return None;
        }
        let at = |e: Option<(usize, f64)>, p: [f64; 2]| match e {
            None => p,
            Some((k, w)) => {
                let mut q = [0.0; 2];
                q[k] = w;
                q[1 - k] = line_at(a, b, k, w);
                q
            }
        };
        (a, b) = (at(e0, a), at(e1, b));
    }
    Some((a, b))
}

impl Workplace {
    /// The closed box of cell `(ix, iy)` (the last row and column end at the workplace edge).
    fn cell_box(&self, ix: usize, iy: usize) -> [f64; 4] {
        let c = self.cell();
        [
            ix as f64 * c,
            ((ix + 1) as f64 * c).min(self.width()),
            iy as f64 * c,
            ((iy + 1) as f64 * c).min(self.height()),
        ]
    }

    /// Calls `visit(cell index)` for every cell within `r` of the segment `a → b`.
    pub fn cells_near_segment(
        &self,
        a: [f64; 2],
        b: [f64; 2],
        r: f64,
        mut visit: impl FnMut(usize),
    ) {
        let c = self.cell();
        // Far endpoints: work on the part of the segment near the workplace.
        let Some((a, b)) = clip(a, b, [self.width(), self.height()], r + 2.0 * c) else {
            return;
        };
        let span = |lo: f64, hi: f64, n: usize| -> Option<(usize, usize)> {
            let (lo, hi) = (lo - r, hi + r);
            let top = (n as f64) * c;
            if hi < 0.0 || lo > top.max(0.0) {
                return None;
            }
            let first = ((lo / c).floor().max(0.0) as usize).min(n - 1);
            let last = ((hi / c).floor().max(0.0) as usize).min(n - 1);
            Some((first, last))
        };
        let (Some((x0, x1)), Some((y0, y1))) = (
            span(a[0].min(b[0]), a[0].max(b[0]), self.nx()),
            span(a[1].min(b[1]), a[1].max(b[1]), self.ny()),
        ) else {
            return;
        };
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                if segment_box(a, b, self.cell_box(ix, iy)) <= r {
                    visit(iy * self.nx() + ix);
                }
            }
        }
    }

    /// Marks the cells that point `i` of `path` adds under `method` (the segment from point
    /// `i − 1`, or the point itself for `i = 0`).
    pub(crate) fn mark(&self, path: &[[f64; 2]], i: usize, method: Method, grid: &mut Grid) {
        match method {
            Method::Points => {
                grid.visit(self, path[i]);
            }
            _ => {
                let a = path[i.saturating_sub(1)];
                self.cells_near_segment(a, path[i], method.radius(), |k| {
                    grid.visit_index(k);
                });
            }
        }
    }

    /// Coverage rate of `path` under `method`, in [0, 1].
    pub fn coverage_by(&self, path: &[[f64; 2]], method: Method) -> f64 {
        let mut grid = Grid::new(self);
        for i in 0..path.len() {
            self.mark(path, i, method, &mut grid);
        }
        grid.rate()
    }

    /// Coverage after each point under `method`, computed incrementally.
    pub fn coverage_curve_by(&self, path: &[[f64; 2]], method: Method) -> Vec<f64> {
        let mut grid = Grid::new(self);
        (0..path.len())
            .map(|i| {
                self.mark(path, i, method, &mut grid);
                grid.rate()
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_horizontal_segment_covers_its_row_and_the_footprint_the_next() {
        let ws = Workplace::new(10.0, 10.0, 1.0).unwrap();
        let path = [[0.5, 0.5], [3.5, 0.5]];
        assert_eq!(ws.coverage_by(&path, Method::Points), 0.02);
        assert_eq!(ws.coverage_by(&path, Method::Segments), 0.04);
        // r = 0.6: cell (4, 0) is 0.5 beyond the end and row 1 is 0.5 above, so cells 0..=4 of
        // row 0 and 0..=3 of row 1; the corner cell (4, 1) is 0.707 away.
        assert_eq!(ws.coverage_by(&path, Method::Footprint(0.6)), 0.09);
        assert_eq!(ws.coverage_by(&path, Method::Footprint(0.75)), 0.10);
    }

    #[test]
    fn a_diagonal_segment_touches_the_cells_it_crosses() {
        let ws = Workplace::new(4.0, 4.0, 1.0).unwrap();
        let path = [[0.2, 0.1], [2.9, 1.3]];
        let mut cells = vec![];
        ws.cells_near_segment(path[0], path[1], 0.0, |k| cells.push(k));
        // y = 0.1 + (x - 0.2) * 1.2 / 2.7 reaches 1 at x = 2.225: cells (0,0), (1,0), (2,0), (2,1).
        assert_eq!(cells, vec![0, 1, 2, 6]);
    }

    /// The root-free first tests never exceed what they stand in for: the square of the
    /// point–box distance to a few ulps, and a gap no larger than the segment–box distance
    /// (else the collision checker and the clearance would skip an obstacle that counts).
    #[test]
    fn the_squared_first_tests_bound_the_exact_distances() {
        let mut seed = 7u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0
        };
        let mut touching = 0;
        for _ in 0..20_000 {
            let (a, b) = ([next(), next()], [next() * 0.1, next() * 0.1]);
            let (x, y) = (next(), next());
            let bx = [x, x + 0.3, y, y + 0.3];
            let d = point_box(a, bx);
            assert!((point_box_squared(a, bx) - d * d).abs() <= 1e-14 * (1.0 + d * d));
            let (gap, exact) = (
                segment_box_gap_squared(a, b, bx).sqrt(),
                segment_box(a, b, bx),
            );
            assert!(gap <= exact * (1.0 + 1e-12) + 1e-15, "{a:?} {b:?} {bx:?}");
            touching += (exact == 0.0) as usize;
        }
        assert!(touching > 20, "only {touching} segments met their box");
    }

    #[test]
    fn parse_rejects_bad_combinations() {
        assert!(Method::parse("footprint", None).is_err());
        assert!(Method::parse("footprint", Some(0.0)).is_err());
        assert!(Method::parse("points", Some(1.0)).is_err());
        assert!(Method::parse("area", None).is_err());
        assert_eq!(
            Method::parse("footprint", Some(0.5)),
            Ok(Method::Footprint(0.5))
        );
    }
}
