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
fn point_box(p: [f64; 2], b: [f64; 4]) -> f64 {
    let dx = (b[0] - p[0]).max(0.0).max(p[0] - b[1]);
    let dy = (b[2] - p[1]).max(0.0).max(p[1] - b[3]);
    dx.hypot(dy)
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

/// Whether the segment `a → b` meets the closed box (Liang–Barsky clipping).
fn segment_hits_box(a: [f64; 2], b: [f64; 2], bx: [f64; 4]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let d = [b[0] - a[0], b[1] - a[1]];
    for k in 0..2 {
        let (lo, hi) = (bx[2 * k], bx[2 * k + 1]);
        if d[k] == 0.0 {
            if a[k] < lo || a[k] > hi {
                return false;
            }
        } else {
            let (mut u, mut v) = ((lo - a[k]) / d[k], (hi - a[k]) / d[k]);
            if u > v {
                std::mem::swap(&mut u, &mut v);
            }
            t0 = t0.max(u);
            t1 = t1.min(v);
            if t0 > t1 {
                return false;
            }
        }
    }
    true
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
