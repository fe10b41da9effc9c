//! The workplace Ω = [0, W] × [0, H] on a grid of square cells (paper Eqs. 10–12), the Map that
//! compresses a trajectory into Ω (docs/conventions.md#map), and grid coverage.

use crate::error::{positive, within_limit, Error, Result};

/// The largest grid accepted (cells: 4000 x 4000; 64 MB per coverage grid); larger grids are a
/// [`Error::TooLarge`].
pub const MAX_CELLS: u128 = 16_000_000;

/// A rectangular workplace divided into square cells of side `cell`.
///
/// Cell `(ix, iy)` covers `[ix·cell, (ix+1)·cell) × [iy·cell, (iy+1)·cell)`; points on the far edges
/// (`x == W` or `y == H`) belong to the last column or row. If `W` is not a multiple of `cell`, the
/// last column is a partial cell (likewise rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Workplace {
    width: f64,
    height: f64,
    cell: f64,
    nx: usize,
    ny: usize,
}

/// Number of cells of side `cell` needed to tile `[0, len]`, tolerant of rounding in `len / cell`.
fn cells_along(len: f64, cell: f64) -> usize {
    let q = len / cell;
    let r = q.round();
    let n = if (q - r).abs() <= 1e-9 * r.max(1.0) {
        r
    } else {
        q.ceil()
    };
    (n as usize).max(1)
}

impl Workplace {
    /// Validated constructor: sizes and cell must be finite and > 0, the grid at most
    /// [`MAX_CELLS`] cells.
    pub fn new(width: f64, height: f64, cell: f64) -> Result<Self> {
        positive("width", width)?;
        positive("height", height)?;
        positive("cell", cell)?;
        let qx = width / cell;
        let qy = height / cell;
        // Checked in floating point first so a tiny cell cannot overflow the usize conversion.
        within_limit(
            "cells (a fixed limit: use a larger cell)",
            (qx.ceil() * qy.ceil()).min(1e30) as u128,
            MAX_CELLS,
        )?;
        let nx = cells_along(width, cell);
        let ny = cells_along(height, cell);
        Ok(Workplace {
            width,
            height,
            cell,
            nx,
            ny,
        })
    }

    pub fn width(&self) -> f64 {
        self.width
    }
    pub fn height(&self) -> f64 {
        self.height
    }
    pub fn cell(&self) -> f64 {
        self.cell
    }
    /// Number of columns.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of rows.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Number of cells, the denominator of the coverage rate.
    pub fn n_cells(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether `p` lies in the closed rectangle Ω.
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (0.0..=self.width).contains(&p[0]) && (0.0..=self.height).contains(&p[1])
    }

    /// The row-major index `iy · nx + ix` of the cell holding `p`, or `None` outside Ω (NaN too).
    #[inline(always)]
    pub fn cell_index(&self, p: [f64; 2]) -> Option<usize> {
        if !self.contains(p) {
            return None;
        }
        // `as usize` saturates, and the far edge belongs to the last cell.
        let ix = ((p[0] / self.cell) as usize).min(self.nx - 1);
        let iy = ((p[1] / self.cell) as usize).min(self.ny - 1);
        Some(iy * self.nx + ix)
    }

    /// Validates that `p` lies in Ω (for starts and targets).
    pub fn check_inside(&self, name: &'static str, p: [f64; 2]) -> Result<()> {
        if p[0].is_finite() && p[1].is_finite() && self.contains(p) {
            Ok(())
        } else {
            Err(Error::invalid(
                name,
                format!("({}, {})", p[0], p[1]),
                format!("a point in [0, {}] x [0, {}]", self.width, self.height),
            ))
        }
    }

    /// Coverage rate by points (Eq. 11): the fraction of cells holding at least one point.
    /// Points outside Ω are ignored. Other methods: `Workplace::coverage_by` (`crate::footprint`).
    pub fn coverage(&self, path: &[[f64; 2]]) -> f64 {
        let mut grid = Grid::new(self);
        for &p in path {
            grid.visit(self, p);
        }
        grid.rate()
    }

    /// Coverage after each point, computed incrementally: `curve[i]` is the coverage of `path[..=i]`.
    /// (Coverage by segments or a footprint builds on this module: see `crate::footprint`.)
    pub fn coverage_curve(&self, path: &[[f64; 2]]) -> Vec<f64> {
        let mut grid = Grid::new(self);
        path.iter()
            .map(|&p| {
                grid.visit(self, p);
                grid.rate()
            })
            .collect()
    }

    /// Visits per cell, row-major `(ny, nx)`.
    pub fn visit_counts(&self, path: &[[f64; 2]]) -> Vec<u32> {
        let mut counts = vec![0u32; self.n_cells()];
        for &p in path {
            if let Some(i) = self.cell_index(p) {
                counts[i] = counts[i].saturating_add(1);
            }
        }
        counts
    }

    /// The Map (docs/conventions.md#map): per-axis min–max of the whole path onto Ω,
    /// `x' = (x − min x) / (max x − min x) · W`; a degenerate axis maps to the middle of Ω.
    pub fn compress(&self, path: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let b = Bounds::of(path);
        path.iter().map(|&p| self.map_point(&b, p)).collect()
    }

    /// Maps one point with the bounds of its trajectory.
    #[inline(always)]
    pub fn map_point(&self, b: &Bounds, p: [f64; 2]) -> [f64; 2] {
        [
            map_axis(p[0], b.min[0], b.max[0], self.width),
            map_axis(p[1], b.min[1], b.max[1], self.height),
        ]
    }
}

#[inline(always)]
fn map_axis(v: f64, lo: f64, hi: f64, len: f64) -> f64 {
    let span = hi - lo;
    if span > 0.0 && span <= f64::MAX {
        (v - lo) / span * len
    } else if span > 0.0 {
        // `hi - lo` overflowed (finite inputs more than f64::MAX apart): on halves `v - lo` and
        // the span stay finite, where `inf / inf` would give NaN and a point outside Ω.
        (v / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0) * len
    } else {
        len / 2.0
    }
}

/// Per-axis minimum and maximum of a trajectory (or of a prefix of it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Bounds {
    /// Empty bounds: the identity of [`Bounds::include`].
    pub const EMPTY: Bounds = Bounds {
        min: [f64::INFINITY; 2],
        max: [f64::NEG_INFINITY; 2],
    };

    #[inline(always)]
    pub fn include(&mut self, p: [f64; 2]) {
        for ((lo, hi), v) in self.min.iter_mut().zip(self.max.iter_mut()).zip(p) {
            *lo = lo.min(v);
            *hi = hi.max(v);
        }
    }

    pub fn of(path: &[[f64; 2]]) -> Bounds {
        let mut b = Bounds::EMPTY;
        for &p in path {
            b.include(p);
        }
        b
    }
}

/// A reusable set of covered cells: clearing is O(1) by generation stamps, so the candidate search
/// can score thousands of trajectories without re-zeroing the grid.
#[derive(Debug, Clone)]
pub struct Grid {
    stamp: Vec<u32>,
    generation: u32,
    covered: usize,
    n_cells: usize,
}

impl Grid {
    pub fn new(ws: &Workplace) -> Self {
        Grid {
            stamp: vec![0; ws.n_cells()],
            generation: 1,
            covered: 0,
            n_cells: ws.n_cells(),
        }
    }

    /// [`Grid::new`], or [`crate::Error::OutOfMemory`] rather than an abort.
    pub fn try_new(ws: &Workplace) -> Result<Self> {
        Ok(Grid {
            stamp: crate::error::try_vec(ws.n_cells(), 0, "a coverage grid")?,
            generation: 1,
            covered: 0,
            n_cells: ws.n_cells(),
        })
    }

    /// The number of cells the grid holds (the workplace's).
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }

    /// Forgets every covered cell.
    pub fn clear(&mut self) {
        self.covered = 0;
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.fill(0);
            self.generation = 1;
        }
    }

    /// Marks the cell of `p` (ignored outside Ω); returns whether the cell is newly covered.
    #[inline(always)]
    pub fn visit(&mut self, ws: &Workplace, p: [f64; 2]) -> bool {
        match ws.cell_index(p) {
            Some(i) => self.visit_index(i),
            None => false,
        }
    }

    /// Marks cell `i`; returns whether it is newly covered.
    #[inline(always)]
    pub fn visit_index(&mut self, i: usize) -> bool {
        let s = &mut self.stamp[i];
        if *s != self.generation {
            *s = self.generation;
            self.covered += 1;
            true
        } else {
            false
        }
    }

    /// Whether cell `i` is covered.
    pub fn is_covered(&self, i: usize) -> bool {
        self.stamp[i] == self.generation
    }

    /// Number of covered cells.
    pub fn covered(&self) -> usize {
        self.covered
    }

    /// Covered fraction of the grid.
    pub fn rate(&self) -> f64 {
        self.covered as f64 / self.n_cells as f64
    }
}

/// Euclidean length of a polyline.
pub fn path_length(path: &[[f64; 2]]) -> f64 {
    // `+ 0.0`: an empty f64 sum is -0.0; a path of one point has length +0.
    path.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum::<f64>()
        + 0.0
}
