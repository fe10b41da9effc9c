//! Planning on map workplaces: what the planner needs of the free space, and *transits*.
//!
//! On a map the chaotic sections are cut at their first collision (see [`crate::greedy`] and
//! [`crate::planner`]), and coverage counts only the reachable free cells. When no chaotic section
//! adds a cell, the planner drives a transit: the shortest route, through the centres of the clear
//! pixels (4-connected, the same graph that defines reachability), from the current end to the
//! nearest uncovered reachable cell, smoothed by string pulling wherever the straight segment is
//! clear, and sampled every half cell so that the cells it crosses count as covered.
//!
//! Why a route through adjacent clear pixel centres is collision-free: the obstacles are pixel
//! squares on the same lattice as the centres, so along a segment between two adjacent centres the
//! distance to any obstacle square (and to the map's edge) is smallest at one of the two ends,
//! and both ends are clear.

use std::collections::VecDeque;

use crate::freespace::{cell_centre, FreeSpace, MapWorkplace, Reach};
use crate::workplace::{path_length, Grid, Workplace};

const NONE: u32 = u32::MAX;

/// The free space of a map as the planner sees it, for one start.
#[derive(Debug)]
pub struct Obstacles<'a> {
    pub free: &'a FreeSpace,
    /// Per coverage cell: whether it counts (is reachable from the start).
    pub counted: Vec<bool>,
    /// Number of counted cells.
    pub n_counted: usize,
    /// Per pixel: the first counted cell whose centre attaches through it (`NONE` if none);
    /// `next_cell[c]` chains the others.
    pixel_cell: Vec<u32>,
    next_cell: Vec<u32>,
}

/// Buffers of the transit search, reused between transits.
#[derive(Debug, Default)]
pub struct TransitScratch {
    stamp: Vec<u32>,
    parent: Vec<u32>,
    generation: u32,
    queue: VecDeque<u32>,
}

impl<'a> Obstacles<'a> {
    /// The planner's view of `map` for the cells of `reach`.
    pub fn new(map: &'a MapWorkplace, reach: &Reach) -> Self {
        let free = map.free();
        let ws = map.grid();
        let counted = reach.counted();
        let n_counted = reach.n_reachable;
        let mut pixel_cell = vec![NONE; free.nx() * free.ny()];
        let mut next_cell = vec![NONE; counted.len()];
        for (c, _) in counted.iter().enumerate().filter(|(_, &k)| k).rev() {
            let q = cell_centre(ws, c % ws.nx(), c / ws.nx());
            if let Some((px, py)) = free.attach_pixel(q) {
                let p = py * free.nx() + px;
                next_cell[c] = pixel_cell[p];
                pixel_cell[p] = c as u32;
            }
        }
        Obstacles {
            free,
            counted,
            n_counted,
            pixel_cell,
            next_cell,
        }
    }

    /// Marks every cell that does not count as covered in `grid` (so that the greedy selection
    /// never seeks it); returns how many were marked.
    pub fn seed(&self, grid: &mut Grid) -> usize {
        for (i, &c) in self.counted.iter().enumerate() {
            if !c {
                grid.visit_index(i);
            }
        }
        grid.covered()
    }

    /// Covered counted cells over counted cells, for a grid [`Obstacles::seed`]ed with `offset`
    /// cells (1 when nothing counts).
    pub fn rate(&self, grid: &Grid, offset: usize) -> f64 {
        if self.n_counted == 0 {
            1.0
        } else {
            (grid.covered() - offset) as f64 / self.n_counted as f64
        }
    }

    /// The uncovered counted cell of pixel `p`, if any.
    fn target_at(&self, grid: &Grid, p: usize) -> Option<usize> {
        let mut c = self.pixel_cell[p];
        while c != NONE {
            if !grid.is_covered(c as usize) {
                return Some(c as usize);
            }
            c = self.next_cell[c as usize];
        }
        None
    }

    /// A transit from the end of `path` (local frame, collision-free) to the centre of the
    /// nearest (along the clear pixels) uncovered counted cell of `grid`: the points to append
    /// after the end, the last being that centre. `None` when no uncovered counted cell can be
    /// reached. `step` is the largest spacing of the returned points.
    pub fn transit(
        &self,
        ws: &Workplace,
        grid: &Grid,
        path: &[[f64; 2]],
        step: f64,
        scratch: &mut TransitScratch,
    ) -> Option<Vec<[f64; 2]>> {
        let f = self.free;
        let nx = f.nx();
        // The end joins the clear pixels, or the path is walked back to a point that does.
        let mut route: Vec<[f64; 2]> = Vec::new();
        let mut from = None;
        for &q in path.iter().rev() {
            route.push(q);
            if let Some(px) = f.attach_pixel(q) {
                from = Some(px.1 * nx + px.0);
                break;
            }
        }
        let from = from?;
        let n = nx * f.ny();
        if scratch.stamp.len() != n {
            scratch.stamp = vec![0; n];
            scratch.parent = vec![NONE; n];
            scratch.generation = 0;
        }
        scratch.generation = scratch.generation.wrapping_add(1);
        if scratch.generation == 0 {
            scratch.stamp.fill(0);
            scratch.generation = 1;
        }
        let g = scratch.generation;
        let safe = f.safe_labels();
        scratch.queue.clear();
        scratch.queue.push_back(from as u32);
        scratch.stamp[from] = g;
        scratch.parent[from] = NONE;
        let mut found = None;
        while let Some(p) = scratch.queue.pop_front() {
            let p = p as usize;
            if let Some(c) = self.target_at(grid, p) {
                found = Some((p, c));
                break;
            }
            let (ix, iy) = (p % nx, p / nx);
            let mut push = |j: usize| {
                if safe[j] != 0 && scratch.stamp[j] != g {
                    scratch.stamp[j] = g;
                    scratch.parent[j] = p as u32;
                    scratch.queue.push_back(j as u32);
                }
            };
            if ix > 0 {
                push(p - 1);
            }
            if ix + 1 < nx {
                push(p + 1);
            }
            if iy > 0 {
                push(p - nx);
            }
            if iy + 1 < f.ny() {
                push(p + nx);
            }
        }
        let (mut p, c) = found?;
        let mut pixels = vec![p];
        while scratch.parent[p] != NONE {
            p = scratch.parent[p] as usize;
            pixels.push(p);
        }
        route.extend(pixels.iter().rev().map(|&p| f.pixel_centre(p % nx, p / nx)));
        route.push(cell_centre(ws, c % ws.nx(), c / ws.nx()));
        route.dedup();
        let smooth = pull_string(f, &route, step);
        Some(densify(&smooth, step)[1..].to_vec())
    }
    /// The sweep baseline on a map: a grid serpentine over the counted cells from `start`
    /// (local frame). From the current cell it steps to the next cell of its lane (along x) if
    /// that cell is uncovered, counted and in clear straight sight, else to the cell above or
    /// below (turning the lane, boustrophedon), else it drives a [`Obstacles::transit`] to the
    /// nearest uncovered counted cell; it ends when every counted cell is covered. Points are at
    /// most `step` apart; every segment is clear.
    pub fn sweep(&self, ws: &Workplace, start: [f64; 2], step: f64) -> Sweep {
        let mut grid = Grid::new(ws);
        let offset = self.seed(&mut grid);
        let mut scratch = TransitScratch::default();
        let mut path = vec![start];
        let mut transits = Vec::new();
        grid.visit(ws, start);
        let (nx, ny) = (ws.nx() as i64, ws.ny() as i64);
        let (mut dir, mut vdir) = (1i64, 1i64);
        while self.rate(&grid, offset) < 1.0 {
            let e = *path.last().expect("non-empty");
            let Some(i) = ws.cell_index(e) else { break };
            let (ix, iy) = ((i % ws.nx()) as i64, (i / ws.nx()) as i64);
            let mut next = None;
            for (k, (dx, dy)) in [(dir, 0), (0, vdir), (0, -vdir)].into_iter().enumerate() {
                let (jx, jy) = (ix + dx, iy + dy);
                if jx < 0 || jy < 0 || jx >= nx || jy >= ny {
                    continue;
                }
                let c = (jy * nx + jx) as usize;
                let q = cell_centre(ws, jx as usize, jy as usize);
                if self.counted[c] && !grid.is_covered(c) && pieces_clear(self.free, e, q, step) {
                    if k > 0 {
                        dir = -dir;
                    }
                    if k == 2 {
                        vdir = -vdir;
                    }
                    next = Some(densify(&[e, q], step)[1..].to_vec());
                    break;
                }
            }
            let route = match next {
                Some(r) => r,
                None => {
                    let Some(r) = self.transit(ws, &grid, &path, step, &mut scratch) else {
                        break;
                    };
                    transits.push((path.len() - 1, r.len()));
                    r
                }
            };
            for &q in &route {
                grid.visit(ws, q);
            }
            path.extend(route);
        }
        Sweep { path, transits }
    }
}

/// The sweep baseline's path and its transits.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub path: Vec<[f64; 2]>,
    /// Each transit as `(first_index, steps)`: it leaves from point `first_index` of `path` and
    /// appends `steps` points (as a plan's transits).
    pub transits: Vec<(usize, usize)>,
}

/// Whether the pieces [`densify`] splits segment `a`–`b` into (at most `step` long) are all
/// clear: exactly the segments a densified path will hold (a segment that grazes a pixel corner
/// can be clear while a piece of it, its ends rounded, is not).
pub fn pieces_clear(f: &FreeSpace, a: [f64; 2], b: [f64; 2], step: f64) -> bool {
    densify(&[a, b], step)
        .windows(2)
        .all(|w| f.segment_clear(w[0], w[1]))
}

/// String pulling: from each kept point, jump to the farthest following point of `route` reached
/// by a straight segment whose pieces (see [`pieces_clear`]) are clear, scanning forward until
/// the first that is not. Consecutive points of `route` must be joined that way (a route through
/// adjacent clear pixel centres is); so is every segment of the result.
pub fn pull_string(f: &FreeSpace, route: &[[f64; 2]], step: f64) -> Vec<[f64; 2]> {
    let Some(&first) = route.first() else {
        return Vec::new();
    };
    let mut out = vec![first];
    let mut a = 0;
    while a + 1 < route.len() {
        let mut j = a + 1;
        while j + 1 < route.len() && pieces_clear(f, route[a], route[j + 1], step) {
            j += 1;
        }
        out.push(route[j]);
        a = j;
    }
    out
}

/// `poly` with each segment split into equal pieces no longer than `step`; its vertices kept.
pub fn densify(poly: &[[f64; 2]], step: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = poly.first().copied().into_iter().collect();
    for w in poly.windows(2) {
        let (a, b) = (w[0], w[1]);
        let pieces = (path_length(w) / step).ceil().max(1.0) as usize;
        for i in 1..pieces {
            let t = i as f64 / pieces as f64;
            out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
        }
        out.push(b);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::freespace::{FREE, OCCUPIED};

    /// A 10 x 6 pixel map (1 m pixels) with a wall at column 4 from row 0 to row 4: the way from
    /// the left to the right goes over its top.
    fn walled() -> MapWorkplace {
        let (nx, ny) = (10, 6);
        let mut class = vec![FREE; nx * ny];
        for iy in 0..5 {
            class[iy * nx + 4] = OCCUPIED;
        }
        MapWorkplace::new(
            FreeSpace::new(nx, ny, 1.0, [0.0, 0.0], 0.2, class).unwrap(),
            1.0,
        )
        .unwrap()
    }

    #[test]
    fn a_transit_goes_round_the_wall_without_a_collision() {
        let map = walled();
        let reach = map.reach("start", [1.5, 1.5]).unwrap();
        let ob = Obstacles::new(&map, &reach);
        let ws = map.grid();
        let mut grid = Grid::new(ws);
        let offset = ob.seed(&mut grid);
        // Every cell left of the wall covered: the nearest uncovered ones are over the wall.
        for iy in 0..6 {
            for ix in 0..4 {
                grid.visit_index(iy * 10 + ix);
            }
        }
        grid.visit_index(5 * 10 + 4);
        let before = ob.rate(&grid, offset);
        let route = ob
            .transit(
                ws,
                &grid,
                &[[1.5, 1.5]],
                0.5,
                &mut TransitScratch::default(),
            )
            .unwrap();
        let mut full = vec![[1.5, 1.5]];
        full.extend(&route);
        assert!(map.free().first_collision(&full).is_none());
        assert!(full.windows(2).all(|w| path_length(w) <= 0.5 + 1e-12));
        // It ends on the centre of an uncovered counted cell right of the wall, via the gap.
        let end = *full.last().unwrap();
        let c = ws.cell_index(end).unwrap();
        assert!(ob.counted[c] && !grid.is_covered(c) && end[0] > 5.0);
        assert_eq!(end, cell_centre(ws, c % 10, c / 10));
        assert!(full.iter().any(|q| q[1] > 5.0 - 1e-9));
        for &q in &route {
            grid.visit(ws, q);
        }
        assert!(ob.rate(&grid, offset) > before);
        // Nothing left to reach: no transit.
        for i in 0..60 {
            grid.visit_index(i);
        }
        assert!(ob
            .transit(ws, &grid, &full, 0.5, &mut TransitScratch::default())
            .is_none());
    }

    #[test]
    fn densify_keeps_vertices_and_bounds_steps() {
        let d = densify(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.25]], 0.3);
        assert_eq!(d.first(), Some(&[0.0, 0.0]));
        assert_eq!(d.last(), Some(&[1.0, 0.25]));
        assert!(d.contains(&[1.0, 0.0]));
        assert_eq!(d.len(), 1 + 4 + 1);
        assert!(d.windows(2).all(|w| path_length(w) <= 0.3));
    }

    #[test]
    fn pull_string_keeps_only_needed_corners() {
        let map = walled();
        let f = map.free();
        // Up the left side, over the wall, down the right side: only the corners remain.
        let route: Vec<[f64; 2]> = (1..=5)
            .map(|y| [3.5, y as f64 + 0.5])
            .chain((4..=5).map(|x| [x as f64 + 0.5, 5.5]))
            .chain((1..=5).rev().map(|y| [5.5, y as f64 + 0.5]))
            .collect();
        let s = pull_string(f, &route, 0.25);
        assert!(s.len() < route.len());
        assert!(f.first_collision(&densify(&s, 0.25)).is_none());
        assert_eq!(
            (s[0], *s.last().unwrap()),
            (route[0], *route.last().unwrap())
        );
    }
}
