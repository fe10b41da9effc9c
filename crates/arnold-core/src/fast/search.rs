//! Algorithm 1 in fast mode: per rayon task, one block of [`LANES`] starts is integrated at once
//! (structure of arrays, positions kept for the block only: `(n_max + 1) · LANES · 2` f64), then
//! every horizon is mapped and binned with SIMD across the lanes.
//!
//! The binning gives exactly the cells of [`Workplace::map_point`] + [`Workplace::cell_index`]
//! (the Map with its division), without dividing: per axis, `m = (x − lo) · r` with
//! `r = len / (span · cell)` differs from the exact `((x − lo) / span · len) / cell` by at most six
//! roundings, below `(n + 1) · 2^−50` (`n` cells on the axis, `m ≤ n`). Clamped to
//! `[0.5, n − 0.5]`, `floor(m)` is the exact index unless `m` lies within `tol = (n + 1) · 2^−48`
//! of an integer; such (rare) points are flagged and recomputed with the exact formula. Lanes whose
//! bounds are degenerate or not finite, and grids over [`SMALL_GRID`] cells, are scored by the
//! reference code of [`crate::candidates`] on the fast trajectory. Covered cells are marked in one
//! byte grid per lane and counted per horizon.

use rayon::prelude::*;

use super::dispatch::{active_path, dispatch, Job, Path};
use super::simd::{CellParams, Simd};
use super::{Kernel, LANES};
use crate::candidates::{score, with_threads, Candidate, Search, BLOCK};
use crate::control::Control;
use crate::error::{Error, Result};
use crate::workplace::{Bounds, Grid, Workplace};

/// Largest grid (cells) binned by the fused SIMD code.
pub(crate) const SMALL_GRID: usize = 1 << 14;

/// Per-worker buffers, reused from block to block.
pub(crate) struct Scratch {
    xs: Vec<f64>,
    ys: Vec<f64>,
    /// `LANES` regions of `n_cells + 1` bytes; the last byte of a region is a trash cell.
    grid: Vec<u8>,
    /// Horizon-major: `[k · LANES + l]`.
    bounds: Vec<Bounds>,
    cover: Vec<f64>,
    traj: Vec<[f64; 2]>,
    reference: Option<Grid>,
}

impl Scratch {
    pub(crate) fn new(ws: &Workplace, search: &Search) -> Self {
        let rows = search.n_max() + 1;
        let h = search.horizons.len();
        let grid = if ws.n_cells() <= SMALL_GRID {
            vec![0; LANES * (ws.n_cells() + 1)]
        } else {
            Vec::new()
        };
        Scratch {
            xs: vec![0.0; rows * LANES],
            ys: vec![0.0; rows * LANES],
            grid,
            bounds: vec![Bounds::EMPTY; h * LANES],
            cover: vec![0.0; h * LANES],
            traj: Vec::new(),
            reference: None,
        }
    }
}

/// Algorithm 1 (see [`crate::candidates::build_candidates`], which validates the inputs and
/// calls this in fast mode).
pub(crate) fn search(
    kernel: &Kernel,
    ws: &Workplace,
    starts: &[[f64; 2]],
    search: &Search,
    threads: Option<usize>,
    control: &Control,
) -> Result<Vec<Candidate>> {
    let path = active_path();
    let blocks: Vec<Vec<Candidate>> = with_threads(threads, || {
        starts
            .par_chunks(BLOCK)
            .map_init(
                || Scratch::new(ws, search),
                |sc, block| {
                    let mut out = Vec::new();
                    if control.is_cancelled() {
                        return out;
                    }
                    score_block(path, kernel, ws, search, block, sc, &mut out);
                    control.advance(block.len() as u64);
                    out
                },
            )
            .collect()
    })?;
    if control.is_cancelled() {
        return Err(Error::Cancelled);
    }
    Ok(blocks.into_iter().flatten().collect())
}

/// Integrates and scores up to [`LANES`] starts, appending their records in start order.
pub(crate) fn score_block(
    path: Path,
    kernel: &Kernel,
    ws: &Workplace,
    search: &Search,
    block: &[[f64; 2]],
    sc: &mut Scratch,
    out: &mut Vec<Candidate>,
) {
    assert!(!block.is_empty() && block.len() <= LANES);
    let n_max = search.n_max();
    let init = kernel.block_init(block);
    kernel.integrate(path, &init, n_max, &mut sc.xs, &mut sc.ys);
    dispatch(
        path,
        ScoreJob {
            ws,
            search,
            nb: block.len(),
            sc,
            out,
        },
    );
}

struct ScoreJob<'a> {
    ws: &'a Workplace,
    search: &'a Search,
    nb: usize,
    sc: &'a mut Scratch,
    out: &'a mut Vec<Candidate>,
}

impl Job for ScoreJob<'_> {
    type Out = ();
    #[inline(always)]
    fn run<S: Simd>(self, s: S) {
        let ScoreJob {
            ws,
            search,
            nb,
            sc,
            out,
        } = self;
        prefix_bounds(s, search, sc);
        let slow = classify(ws, search, nb, sc);
        bin(s, ws, search, nb, &slow, sc);
        emit(ws, search, nb, &slow, sc, out);
    }
}

/// The per-lane bounds of every horizon's prefix, by SIMD min/max across the lanes.
#[inline(always)]
fn prefix_bounds<S: Simd>(s: S, search: &Search, sc: &mut Scratch) {
    let l = S::LANES;
    for v in 0..LANES / l {
        let mut lx = s.splat(f64::INFINITY);
        let mut hx = s.splat(f64::NEG_INFINITY);
        let mut ly = lx;
        let mut hy = hx;
        let mut upto = 0;
        for (k, &n) in search.horizons.iter().enumerate() {
            for row in upto..=n {
                let i = row * LANES + v * l;
                let x = s.load(&sc.xs[i..]);
                let y = s.load(&sc.ys[i..]);
                lx = s.min(lx, x);
                hx = s.max(hx, x);
                ly = s.min(ly, y);
                hy = s.max(hy, y);
            }
            upto = n + 1;
            let mut buf = [[0.0; 8]; 4];
            s.store(lx, &mut buf[0]);
            s.store(hx, &mut buf[1]);
            s.store(ly, &mut buf[2]);
            s.store(hy, &mut buf[3]);
            #[allow(clippy::needless_range_loop)]
            for j in 0..l {
                sc.bounds[k * LANES + v * l + j] = Bounds {
                    min: [buf[0][j], buf[2][j]],
                    max: [buf[1][j], buf[3][j]],
                };
            }
        }
    }
}

/// `len / (span · cell)` if the fast binning is exact for this axis, else `None`.
fn axis_rate(lo: f64, hi: f64, len: f64, cell: f64) -> Option<f64> {
    let span = hi - lo;
    let sc = span * cell;
    let r = len / sc;
    (lo.is_finite() && hi.is_finite() && span.is_normal() && sc.is_normal() && r.is_normal())
        .then_some(r)
}

/// Marks the lanes that the reference code must score, and makes the bounds bit-identical to
/// [`Bounds::of`] (the SIMD min/max may differ from `f64::min` in the sign of a zero only).
fn classify(ws: &Workplace, search: &Search, nb: usize, sc: &mut Scratch) -> [bool; LANES] {
    let mut slow = [true; LANES];
    let small = !sc.grid.is_empty();
    let last = search.n_max() * LANES;
    for (l, sl) in slow.iter_mut().enumerate().take(nb) {
        let finite = sc.xs[last + l].is_finite() && sc.ys[last + l].is_finite();
        *sl = !(small && finite);
        if *sl {
            continue;
        }
        for (k, &n) in search.horizons.iter().enumerate() {
            let b = &mut sc.bounds[k * LANES + l];
            if b.min.contains(&0.0) || b.max.contains(&0.0) {
                let mut exact = Bounds::EMPTY;
                for row in 0..=n {
                    exact.include([sc.xs[row * LANES + l], sc.ys[row * LANES + l]]);
                }
                *b = exact;
            }
            let ok = axis_rate(b.min[0], b.max[0], ws.width(), ws.cell()).is_some()
                && axis_rate(b.min[1], b.max[1], ws.height(), ws.cell()).is_some();
            if !ok {
                *sl = true;
                break;
            }
        }
    }
    slow
}

/// Coverage of every horizon of the fast lanes that are still alive.
#[inline(always)]
fn bin<S: Simd>(
    s: S,
    ws: &Workplace,
    search: &Search,
    nb: usize,
    slow: &[bool; LANES],
    sc: &mut Scratch,
) {
    let l = S::LANES;
    let g = ws.n_cells();
    let region = g + 1;
    let (nx, ny) = (ws.nx() as f64, ws.ny() as f64);
    let tol = (nx.max(ny) + 1.0) * (2.0f64).powi(-48);
    let mut alive: [bool; LANES] = std::array::from_fn(|i| i < nb && !slow[i]);
    for (k, &n) in search.horizons.iter().enumerate() {
        if k == 1 {
            for (i, a) in alive.iter_mut().enumerate() {
                *a = *a && sc.cover[i] >= search.threshold;
            }
        }
        if !alive.iter().any(|&a| a) {
            break;
        }
        let bounds = &sc.bounds[k * LANES..(k + 1) * LANES];
        for v in 0..LANES / l {
            let lanes = v * l..(v + 1) * l;
            if !alive[lanes.clone()].iter().any(|&a| a) {
                continue;
            }
            let mut par = [[0.0; 8]; 5];
            for (j, lane) in lanes.clone().enumerate() {
                par[4][j] = (lane * region) as f64;
                if alive[lane] {
                    let b = &bounds[lane];
                    par[0][j] = b.min[0];
                    par[1][j] =
                        axis_rate(b.min[0], b.max[0], ws.width(), ws.cell()).expect("classified");
                    par[2][j] = b.min[1];
                    par[3][j] =
                        axis_rate(b.min[1], b.max[1], ws.height(), ws.cell()).expect("classified");
                }
            }
            let p = CellParams {
                lo_x: s.load(&par[0]),
                r_x: s.load(&par[1]),
                top_x: s.splat(nx - 0.5),
                lo_y: s.load(&par[2]),
                r_y: s.load(&par[3]),
                top_y: s.splat(ny - 0.5),
                nx: s.splat(nx),
                off: s.load(&par[4]),
                tol: s.splat(tol),
                half: s.splat(0.5),
            };
            let first = v * l;
            let (xs, ys) = (&sc.xs[..], &sc.ys[..]);
            let mut exact = |i: usize, j: usize| {
                let lane = first + j;
                let cell = ws
                    .cell_index(ws.map_point(&bounds[lane], [xs[i], ys[i]]))
                    .unwrap_or(g);
                (lane * region + cell) as i32
            };
            s.bin_rows(xs, ys, LANES, first, 0..n + 1, &p, &mut sc.grid, &mut exact);
        }
        for (lane, &a) in alive.iter().enumerate() {
            if a {
                let r = &sc.grid[lane * region..lane * region + g];
                let covered = r.iter().map(|&b| b as usize).sum::<usize>();
                sc.cover[k * LANES + lane] = covered as f64 / g as f64;
            }
        }
        sc.grid.fill(0);
    }
}

/// Appends the records of the block in start order.
fn emit(
    ws: &Workplace,
    search: &Search,
    nb: usize,
    slow: &[bool; LANES],
    sc: &mut Scratch,
    out: &mut Vec<Candidate>,
) {
    for (l, &is_slow) in slow.iter().enumerate().take(nb) {
        let start = [sc.xs[l], sc.ys[l]];
        if is_slow {
            sc.traj.clear();
            for row in 0..=search.n_max() {
                sc.traj
                    .push([sc.xs[row * LANES + l], sc.ys[row * LANES + l]]);
            }
            let grid = sc.reference.get_or_insert_with(|| Grid::new(ws));
            score(ws, search, &sc.traj, grid, out);
            continue;
        }
        if sc.cover[l] < search.threshold {
            continue;
        }
        for (k, &n) in search.horizons.iter().enumerate() {
            let b = &sc.bounds[k * LANES + l];
            let end = [sc.xs[n * LANES + l], sc.ys[n * LANES + l]];
            out.push(Candidate {
                start,
                n,
                mapped_start: ws.map_point(b, start),
                mapped_end: ws.map_point(b, end),
                coverage: sc.cover[k * LANES + l],
            });
        }
    }
}
