//! Distances through the counted cells to the nearest uncovered one (8-neighbour steps): what an
//! approach section must shorten.

use crate::workplace::{Grid, Workplace};

/// Per cell, the distance (in cells, 8-neighbour steps, i.e. Chebyshev) to the nearest uncovered
/// cell of `grid`; `u32::MAX` everywhere if every cell is covered.
pub fn distance_to_free(ws: &Workplace, grid: &Grid) -> Vec<u32> {
    distance_through(ws, grid, None)
}

/// [`distance_to_free`] through the cells of `through` only (all cells without it): on a map,
/// the counted cells, so that the distance follows the free space instead of crossing walls.
pub fn distance_through(ws: &Workplace, grid: &Grid, through: Option<&[bool]>) -> Vec<u32> {
    let (nx, ny) = (ws.nx(), ws.ny());
    let mut dist = vec![u32::MAX; nx * ny];
    let mut queue = std::collections::VecDeque::new();
    for (i, d) in dist.iter_mut().enumerate() {
        if !grid.is_covered(i) {
            *d = 0;
            queue.push_back(i);
        }
    }
    while let Some(i) = queue.pop_front() {
        let (ix, iy) = (i % nx, i / nx);
        for jy in iy.saturating_sub(1)..=(iy + 1).min(ny - 1) {
            for jx in ix.saturating_sub(1)..=(ix + 1).min(nx - 1) {
                let j = jy * nx + jx;
                if dist[j] == u32::MAX && through.is_none_or(|t| t[j]) {
                    dist[j] = dist[i] + 1;
                    queue.push_back(j);
                }
            }
        }
    }
    dist
}
