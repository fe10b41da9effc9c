//! The coverage grid over a free space: which coverage cells are free and reachable from a start
//! ([`MapWorkplace::reach`]), why the others are not, and coverage of the reachable cells.

use super::{FreeSpace, BORDER, OCCUPIED};
use crate::error::{Error, Result};
use crate::footprint::Method;
use crate::workplace::{Grid, Workplace};

/// What a coverage cell is, for a given start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum CellStatus {
    /// Its centre is clear and joined to the start within the free space: counted by coverage.
    Reachable = 0,
    /// Its centre is clear, and a point robot could get there, but the passage is narrower than
    /// the robot (`2 · radius`).
    Narrow = 1,
    /// Its centre is clear but walled off from the start (by obstacles or unknown space).
    Enclosed = 2,
    /// Its centre is not clear (in or near an obstacle, unknown space or the edge).
    Blocked = 3,
}

/// A map workplace: the coverage grid (`cell`, local frame, covering the whole map) over the free
/// space of a map. A coverage cell is *free* when its centre is clear — the robot can stand at
/// the centre — and *reachable* when that centre is joined to the start within the clear space.
#[derive(Debug, Clone)]
pub struct MapWorkplace {
    grid: Workplace,
    free: FreeSpace,
    /// Per cell: the safe component its centre joins (0: centre not clear, u32::MAX: clear but
    /// joined to none).
    cell_label: Vec<u32>,
    /// Per cell: the free component (radius ignored) of its centre's pixel (0 if not free).
    cell_free_label: Vec<u32>,
}

/// The cells reachable from one start.
#[derive(Debug, Clone)]
pub struct Reach {
    /// Local start.
    pub start: [f64; 2],
    /// Per cell, row-major `(ny, nx)` of the coverage grid.
    pub status: Vec<CellStatus>,
    /// Number of reachable cells (the denominator of coverage).
    pub n_reachable: usize,
}

impl Reach {
    /// Whether each cell counts (is reachable).
    pub fn counted(&self) -> Vec<bool> {
        self.status
            .iter()
            .map(|&s| s == CellStatus::Reachable)
            .collect()
    }
}

impl MapWorkplace {
    /// The coverage grid of side `cell` over `free`.
    pub fn new(free: FreeSpace, cell: f64) -> Result<Self> {
        let grid = Workplace::new(free.width(), free.height(), cell)?;
        let (nx, ny) = (grid.nx(), grid.ny());
        let mut cell_label = vec![0u32; nx * ny];
        let mut cell_free_label = vec![0u32; nx * ny];
        for iy in 0..ny {
            for ix in 0..nx {
                let q = cell_centre(&grid, ix, iy);
                let i = iy * nx + ix;
                if free.point_clear(q) {
                    cell_label[i] = free.attach(q).unwrap_or(u32::MAX);
                    let (px, py) = free.pixel_of(q);
                    cell_free_label[i] = free.free_label[py * free.nx + px];
                }
            }
        }
        Ok(MapWorkplace {
            grid,
            free,
            cell_label,
            cell_free_label,
        })
    }

    /// The coverage grid (local frame).
    pub fn grid(&self) -> &Workplace {
        &self.grid
    }
    /// The free space.
    pub fn free(&self) -> &FreeSpace {
        &self.free
    }

    /// Classifies every coverage cell for a robot starting at local point `start`; an error if
    /// the start is not clear (named `name`).
    pub fn reach(&self, name: &'static str, start: [f64; 2]) -> Result<Reach> {
        let classify = self.classifier(name, start)?;
        let status: Vec<CellStatus> = self
            .cell_label
            .iter()
            .zip(&self.cell_free_label)
            .map(|(&l, &fl)| classify(l, fl))
            .collect();
        let n_reachable = status
            .iter()
            .filter(|&&s| s == CellStatus::Reachable)
            .count();
        Ok(Reach {
            start,
            status,
            n_reachable,
        })
    }

    /// The rule that classifies a cell or pixel for `start` from its clear-component label `l`
    /// and its free-component label `fl`: 0 is not clear (blocked); the start's clear component
    /// is reachable; the start's free component otherwise is behind a narrow passage; the rest
    /// is walled off.
    fn classifier(
        &self,
        name: &'static str,
        start: [f64; 2],
    ) -> Result<impl Fn(u32, u32) -> CellStatus> {
        let label = self.start_label(name, start)?;
        let (px, py) = self.free.pixel_of(start);
        let start_free = self.free.free_label[py * self.free.nx + px];
        Ok(move |l: u32, fl: u32| {
            if l == 0 {
                CellStatus::Blocked
            } else if l == label {
                CellStatus::Reachable
            } else if fl == start_free {
                CellStatus::Narrow
            } else {
                CellStatus::Enclosed
            }
        })
    }

    /// Classifies every *pixel* for a start, as [`MapWorkplace::reach`] classifies cells: by
    /// its centre (clear and in the start's component, clear elsewhere behind a narrow passage
    /// or walled off, or not clear). Row-major `(ny, nx)` of the pixel grid.
    pub fn pixel_status(&self, name: &'static str, start: [f64; 2]) -> Result<Vec<CellStatus>> {
        let classify = self.classifier(name, start)?;
        let f = &self.free;
        Ok(f.safe_label
            .iter()
            .zip(&f.free_label)
            .map(|(&l, &fl)| classify(l, fl))
            .collect())
    }

    /// The safe component of the start, or an error that says why there is none.
    pub fn start_label(&self, name: &'static str, start: [f64; 2]) -> Result<u32> {
        let f = &self.free;
        let shown = f.to_map(start);
        let at = format!("({}, {})", shown[0], shown[1]);
        if !start.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid(name, at, "a point of finite numbers"));
        }
        if let Some(h) = f.first_hit(start, start) {
            let what = match h.kind {
                BORDER => "the map's edge".to_string(),
                k => {
                    let (ix, iy) = h.pixel.unwrap_or((0, 0));
                    let c = f.to_map(f.pixel_centre(ix, iy));
                    format!(
                        "{} pixel at ({:.3}, {:.3})",
                        if k == OCCUPIED {
                            "an occupied"
                        } else {
                            "an unknown"
                        },
                        c[0],
                        c[1]
                    )
                }
            };
            return Err(Error::invalid(
                name,
                at,
                format!(
                    "a point in the free space more than robot_radius + safety_margin = {} from \
                     obstacles, unknown space and the map's edge (it is {:.3} m from {what})",
                    f.radius,
                    f.clearance(start).max(0.0)
                ),
            ));
        }
        f.attach(start).ok_or_else(|| {
            Error::invalid(
                name,
                at,
                "a point joined to the free pixel grid (this one is clear but boxed in by \
                 obstacles within a pixel)",
            )
        })
    }

    /// Coverage after each point of `path` (local frame) under `method`, as the fraction of the
    /// cells of `reach` that are reachable.
    pub fn coverage_curve(&self, reach: &Reach, path: &[[f64; 2]], method: Method) -> Vec<f64> {
        coverage_curve_counted(&self.grid, &reach.counted(), path, method)
    }
}

/// Centre of coverage cell `(ix, iy)` (of its part inside the map, for a partial last cell).
pub fn cell_centre(ws: &Workplace, ix: usize, iy: usize) -> [f64; 2] {
    let c = ws.cell();
    let x1 = ((ix + 1) as f64 * c).min(ws.width());
    let y1 = ((iy + 1) as f64 * c).min(ws.height());
    [(ix as f64 * c + x1) / 2.0, (iy as f64 * c + y1) / 2.0]
}

/// Coverage after each point of `path` under `method`, counting only the cells with
/// `counted[i]`: covered counted cells / counted cells (1 if none is counted).
pub fn coverage_curve_counted(
    ws: &Workplace,
    counted: &[bool],
    path: &[[f64; 2]],
    method: Method,
) -> Vec<f64> {
    let total = counted.iter().filter(|&&c| c).count();
    let mut grid = Grid::new(ws);
    // Cells that do not count are marked covered up front and subtracted.
    for (i, &c) in counted.iter().enumerate() {
        if !c {
            grid.visit_index(i);
        }
    }
    let offset = grid.covered();
    (0..path.len())
        .map(|i| {
            ws.mark(path, i, method, &mut grid);
            if total == 0 {
                1.0
            } else {
                (grid.covered() - offset) as f64 / total as f64
            }
        })
        .collect()
}
