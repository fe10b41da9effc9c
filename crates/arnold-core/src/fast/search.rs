//! Algorithm 1 in fast mode. Per rayon task, one block of [`LANES`] starts is integrated at once
//! (structure of arrays across the lanes); the integrator transposes its output into one row of
//! positions per lane, so only the block's positions are kept (`LANES · (n_max + 1) · 2` f64 and
//! as many f32, about 730 KB per worker for the paper's search). Then each lane is scored: per horizon its prefix bounds, the Map
//! and the grid coverage, with SIMD along the trajectory (consecutive points in one vector).
//! A horizon whose prefix has the bounds of the previous one only bins its new points.
//!
//! # Exactness of the binning
//!
//! The cells are exactly those of [`Workplace::map_point`] + [`Workplace::cell_index`] (the Map
//! with its division), found without dividing. Per axis (`n` cells, length `len`, cell side
//! `cell`, prefix bounds `lo`, `hi`, `span = hi − lo`, `u = 2^−53`), the exact path computes
//! `m = fl(fl(fl(fl(x − lo) / span) · len) / cell)` (four roundings of `T = (x − lo) · R`,
//! `R = len / (span · cell)`), the fast one `m' = fma(x, r, −c)` with `r = fl(len / fl(span · cell))`
//! and `c = fl(lo · r)`, which is `T (1 + ε_r) − lo · r · δ` rounded once (`|ε_r| ≤ 2u`,
//! `|δ| ≤ u`). Since `T ≤ n (1 + 10^−9)`, `|m' − m| ≤ u (7.01 n + 1.01 |c|)`. Both are clamped to
//! `[0.5, n − 0.5]` (which does not change `min(floor(·), n − 1)`), and the flat index is taken as
//! `trunc(fma(floor(m'_y), nx, m'_x))`, whose one rounding (an ulp of `n_cells` at most) can only
//! matter within that distance of an integer. So the fast index is exact unless `m'_x` or `m'_y`
//! lies within `tol = (n_cells + |c_x| + |c_y| + 1) · 2^−46` of an integer; such points (rare: the
//! chance is about `2 · tol`) are flagged and recomputed with the exact formula.
//!
//! On AVX-512 the integrator also keeps f32 copies of the positions, and prefixes of at least 16
//! points are binned from them, 16 per vector, with the same scheme in f32 and a wider flagging
//! distance (see [`params32`]; for the paper's workplace about 1 to 2 % of the vectors hold a
//! flagged point, resolved exactly from the f64 positions). Where that distance would be too wide
//! (grids of more than about 2,000 cells) the f64 binning is used.
//!
//! Lanes that are not finite, whose bounds are degenerate (`span` not normal) or whose `tol`
//! exceeds [`MAX_TOL`], and grids over [`SMALL_GRID`] cells, are scored by the reference code of
//! [`crate::candidates`] on the fast trajectory.

use super::dispatch::{active_path, dispatch, Job, Path};
use super::kernel::{integrate_block, mono, Params};
use super::simd::{CellGrid, CellParams, CellParams32, Simd, GRID_BYTES};
use super::{Kernel, LANES};
use crate::control::Control;
use crate::error::{try_reserve, try_vec, Error, Result};
use crate::records::{for_blocks, score, Candidate, Search};
use crate::workplace::{Bounds, Grid, Workplace};

/// Largest grid (cells) binned by the fused SIMD code.
pub(crate) const SMALL_GRID: usize = GRID_BYTES - 1;

/// Per-worker buffers, reused from block to block.
pub(crate) struct Scratch {
    /// Lane-major positions: `[l · rows + i]`, `rows` = `n_max + 1` rounded up to 8.
    xt: Vec<f64>,
    yt: Vec<f64>,
    /// The same rounded to f32 (for the 16-wide binning of AVX-512).
    xt32: Vec<f32>,
    yt32: Vec<f32>,
    rows: usize,
    /// One byte per cell plus a trash cell (`None` for grids over [`SMALL_GRID`] cells).
    grid: Option<Box<CellGrid>>,
    traj: Vec<[f64; 2]>,
    reference: Option<Grid>,
}

impl Scratch {
    /// The buffers of a search whose largest horizon passed [`super::block_fits`].
    pub(crate) fn new(ws: &Workplace, search: &Search) -> Result<Self> {
        let rows = super::stride_for(search.n_max()).expect("validated search size");
        let grid = (ws.n_cells() <= SMALL_GRID).then(CellGrid::new);
        let what = "the block buffers of the search";
        Ok(Scratch {
            xt: try_vec(rows * LANES, 0.0, what)?,
            yt: try_vec(rows * LANES, 0.0, what)?,
            xt32: try_vec(rows * LANES, 0.0, what)?,
            yt32: try_vec(rows * LANES, 0.0, what)?,
            rows,
            grid,
            traj: Vec::new(),
            reference: None,
        })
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
    for_blocks(
        starts,
        threads,
        control,
        || Scratch::new(ws, search),
        |sc, block, out| score_block(path, kernel, ws, search, block, sc, out, control),
    )
}

/// Integrates and scores up to [`LANES`] starts, appending their records in start order.
#[allow(clippy::too_many_arguments)]
pub(crate) fn score_block(
    path: Path,
    kernel: &Kernel,
    ws: &Workplace,
    search: &Search,
    block: &[[f64; 2]],
    sc: &mut Scratch,
    out: &mut Vec<Candidate>,
    control: &Control,
) -> Result<()> {
    assert!(!block.is_empty() && block.len() <= LANES);
    control.check()?;
    let (params, init) = (kernel.params(), kernel.block_init(block));
    mono!(kernel.integrator, kernel.heading, |I, H| dispatch(
        path,
        ScoreJob::<I, H> {
            params,
            init,
            ws,
            search,
            nb: block.len(),
            sc,
            out,
            control,
        },
    ))
}

/// Integration (integrator `I`, heading `H`) and scoring of one block.
struct ScoreJob<'a, const I: u8, const H: usize> {
    params: Params,
    init: [[f64; 5]; LANES],
    ws: &'a Workplace,
    search: &'a Search,
    nb: usize,
    sc: &'a mut Scratch,
    out: &'a mut Vec<Candidate>,
    control: &'a Control,
}

impl<const I: u8, const H: usize> Job for ScoreJob<'_, I, H> {
    type Out = Result<()>;
    #[inline(always)]
    fn run<S: Simd>(self, s: S) -> Result<()> {
        let ScoreJob {
            params,
            init,
            ws,
            search,
            nb,
            sc,
            out,
            control,
        } = self;
        let last = search.n_max();
        let rows = sc.rows;
        // f32 copies of the positions only where the path bins from them.
        let (xt32, yt32): (&mut [f32], &mut [f32]) = if S::BIN32 {
            (&mut sc.xt32, &mut sc.yt32)
        } else {
            (&mut [], &mut [])
        };
        let (xt, yt) = (&mut sc.xt[..], &mut sc.yt[..]);
        integrate_block::<S, I, H>(s, &params, &init, last, xt, yt, xt32, yt32, rows);
        for l in 0..nb {
            let r = l * rows..(l + 1) * rows;
            let (x, y) = (&sc.xt[r.clone()], &sc.yt[r.clone()]);
            let (x32, y32) = if S::BIN32 {
                (&sc.xt32[r.clone()], &sc.yt32[r])
            } else {
                (&[][..], &[][..])
            };
            let mark = out.len();
            // A position that stops being finite stays so (inf and NaN propagate through every
            // step), so the last row tells.
            if !(x[last].is_finite() && y[last].is_finite()) {
                let step = (0..=last)
                    .position(|i| !(x[i].is_finite() && y[i].is_finite()))
                    .unwrap_or(last);
                return Err(Error::NonFinite { step });
            }
            let fast = match sc.grid.as_deref_mut() {
                Some(grid) => {
                    score_lane(s, ws, search, Lane { x, y, x32, y32 }, grid, out, control)
                }
                None => false,
            };
            if !fast {
                out.truncate(mark);
                sc.traj.clear();
                try_reserve(&mut sc.traj, last + 1, "a trajectory")?;
                sc.traj.extend((0..=last).map(|i| [x[i], y[i]]));
                let grid = match &mut sc.reference {
                    Some(g) => g,
                    None => sc.reference.insert(Grid::try_new(ws)?),
                };
                score(ws, search, &sc.traj, grid, out, control)?;
            }
        }
        Ok(())
    }
}

/// One trajectory's positions (`n_max + 1` rows and padding), and their f32 copies (empty on
/// paths without f32 binning).
#[derive(Clone, Copy)]
struct Lane<'a> {
    x: &'a [f64],
    y: &'a [f64],
    x32: &'a [f32],
    y32: &'a [f32],
}

/// Per-axis min and max of `x[a..=b]`, `y[a..=b]` folded into `bd` (SIMD; the values equal those of
/// [`Bounds::include`], up to the sign of a zero).
#[inline(always)]
fn fold_bounds<S: Simd>(s: S, x: &[f64], y: &[f64], a: usize, b: usize, bd: &mut Bounds) {
    let l = S::LANES;
    let mut i = a;
    if b + 1 - a >= l {
        let (mut lx, mut hx) = (s.splat(bd.min[0]), s.splat(bd.max[0]));
        let (mut ly, mut hy) = (s.splat(bd.min[1]), s.splat(bd.max[1]));
        while i + l <= b + 1 {
            let (xv, yv) = (s.load(&x[i..]), s.load(&y[i..]));
            lx = s.min(lx, xv);
            hx = s.max(hx, xv);
            ly = s.min(ly, yv);
            hy = s.max(hy, yv);
            i += l;
        }
        let mut buf = [[0.0; 8]; 4];
        for (v, out) in [lx, hx, ly, hy].into_iter().zip(buf.iter_mut()) {
            s.store(v, out);
        }
        let [lox, hix, loy, hiy] = buf;
        for j in 0..l {
            bd.include([lox[j], loy[j]]);
            bd.include([hix[j], hiy[j]]);
        }
    }
    for (&xk, &yk) in x[i..=b].iter().zip(&y[i..=b]) {
        bd.include([xk, yk]);
    }
}

/// Scores one trajectory (`x`, `y`: `n_max + 1` finite positions, and padding) like
/// [`crate::candidates`]'s reference code; returns `false`, maybe after appending some records,
/// if a lane needs the reference code (degenerate or huge bounds). Stops early (returning `true`)
/// once `control` is cancelled, checked per horizon (the caller then reports the cancel).
#[inline(always)]
fn score_lane<S: Simd>(
    s: S,
    ws: &Workplace,
    search: &Search,
    lane: Lane<'_>,
    grid: &mut CellGrid,
    out: &mut Vec<Candidate>,
    control: &Control,
) -> bool {
    let Lane { x, y, x32, .. } = lane;
    let g = ws.n_cells();
    let (nx, ny) = (ws.nx() as f64, ws.ny() as f64);
    let start = [x[0], y[0]];
    let mut bounds = Bounds::EMPTY;
    let mut binned: Option<(Bounds, usize)> = None;
    let mut negative_zero: Option<bool> = None;
    let mut upto = 0;
    for (k, &n) in search.horizons.iter().enumerate() {
        if control.is_cancelled() {
            return true;
        }
        fold_bounds(s, x, y, upto, n, &mut bounds);
        upto = n + 1;
        let mut b = bounds;
        // The SIMD min/max equal `f64::min`/`max` except perhaps for the sign of a zero result,
        // which can only differ if a coordinate is −0: then refold as the reference does.
        if (b.min.contains(&0.0) || b.max.contains(&0.0))
            && *negative_zero.get_or_insert_with(|| {
                let last = search.n_max();
                x[..=last]
                    .iter()
                    .chain(&y[..=last])
                    .any(|v| v.to_bits() == NEG_ZERO)
            })
        {
            b = Bounds::EMPTY;
            for i in 0..=n {
                b.include([x[i], y[i]]);
            }
        }
        let (Some(rx), Some(ry)) = (
            axis_rate(b.min[0], b.max[0], ws.width(), ws.cell()),
            axis_rate(b.min[1], b.max[1], ws.height(), ws.cell()),
        ) else {
            return false;
        };
        // Same bounds as the binned prefix: only the new points need binning.
        let from = match binned {
            Some((pb, m)) if pb == b => m + 1,
            _ => {
                grid.cells[..=g].fill(0);
                0
            }
        };
        let (cx, cy) = (b.min[0] * rx, b.min[1] * ry);
        let tol = tolerance(g, cx, cy);
        if tol.is_nan() || tol >= MAX_TOL {
            return false;
        }
        let p = CellParams {
            r_x: s.splat(rx),
            c_x: s.splat(cx),
            top_x: s.splat(nx - 0.5),
            r_y: s.splat(ry),
            c_y: s.splat(cy),
            top_y: s.splat(ny - 0.5),
            nx: s.splat(nx),
            tol: s.splat(tol),
            half: s.splat(0.5),
        };
        match params32(&b, [rx, ry], [cx, cy], ws) {
            Some(p32) if !x32.is_empty() && n + 1 >= 16 => {
                bin_range32(s, ws, &b, lane, from, n, &p32, grid)
            }
            _ => bin_range(s, ws, &b, x, y, from, n, &p, grid),
        }
        binned = Some((b, n));
        let covered = grid.cells[..g].iter().map(|&c| c as usize).sum::<usize>();
        let coverage = covered as f64 / g as f64;
        if k == 0 && coverage < search.threshold {
            return true;
        }
        out.push(Candidate {
            start,
            n,
            mapped_start: ws.map_point(&b, start),
            mapped_end: ws.map_point(&b, [x[n], y[n]]),
            coverage,
            raw_bounds: Some(b),
        });
    }
    true
}

const NEG_ZERO: u64 = 1 << 63;

/// Flagging distance of the fast binning (see the module documentation).
fn tolerance(n_cells: usize, cx: f64, cy: f64) -> f64 {
    (n_cells as f64 + cx.abs() + cy.abs() + 1.0) * (2.0f64).powi(-46)
}

/// Above this flagging distance a lane is left to the reference code (its coordinates are huge
/// compared with its extent).
const MAX_TOL: f64 = 1e-6;

/// The parameters of the f32 binning, if its flagging distance is small enough.
///
/// Error bound (`v = 2^−24`, `u = 2^−53`): the f32 copy of a coordinate is `x (1 + α)`, and
/// `r`, `c` are rounded to f32 (`β`, `γ ≤ v`), so `fma32(x32, r32, −c32)` is
/// `T (1 + ε_r) + x·r·(α + β) − c·γ` rounded once more (`T` as in the module documentation).
/// With `|x·r| ≤ |c| + T` and `T ≤ n`, it is within `2^−21.9 (n + |c|)` of `T`, hence within
/// `2^−21.8 (n + |c|)` of the exact `m`; the flat index's f32 fma adds at most an ulp of
/// `n_cells`, `n_cells · 2^−23`. `tol = (n + |c_x| + |c_y| + n_cells + 1) · 2^−21` covers both.
fn params32(b: &Bounds, r: [f64; 2], c: [f64; 2], ws: &Workplace) -> Option<CellParams32> {
    let n = ws.nx().max(ws.ny()) as f64;
    let tol = (n + c[0].abs() + c[1].abs() + ws.n_cells() as f64 + 1.0) * (2.0f64).powi(-21);
    let small = |v: f64| v.abs() <= 1e30;
    let r32 = [r[0] as f32, r[1] as f32];
    let c32 = [c[0] as f32, c[1] as f32];
    let ok = b.min.iter().chain(&b.max).all(|&v| small(v))
        // (Magnitudes below 1e30 keep the absolute error of subnormal f32 values negligible.)
        && r32.iter().all(|v| v.is_normal() && *v < 1e30)
        && c32.iter().all(|v| v.abs() < 1e30)
        && tol < MAX_TOL32;
    ok.then(|| CellParams32 {
        r_x: r32[0],
        c_x: c32[0],
        top_x: (ws.nx() as f64 - 0.5) as f32,
        r_y: r32[1],
        c_y: c32[1],
        top_y: (ws.ny() as f64 - 0.5) as f32,
        nx: ws.nx() as f32,
        tol: tol as f32,
    })
}

/// Above this flagging distance the f32 binning would flag too many points.
const MAX_TOL32: f64 = 1e-3;

/// [`bin_range`] from the f32 copies, 16 points per vector (`b + 1 ≥ 16`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn bin_range32<S: Simd>(
    s: S,
    ws: &Workplace,
    bd: &Bounds,
    lane: Lane<'_>,
    a: usize,
    b: usize,
    p: &CellParams32,
    grid: &mut CellGrid,
) {
    let Lane { x, y, x32, y32 } = lane;
    let trash = ws.n_cells();
    let exact_at = |i: usize| {
        ws.cell_index(ws.map_point(bd, [x[i], y[i]]))
            .unwrap_or(trash) as i32
    };
    let full = (b + 1 - a) / 16 * 16;
    let mut exact = |i: usize| exact_at(a + i);
    s.bin_run32(&x32[a..a + full], &y32[a..a + full], p, grid, &mut exact);
    if a + full <= b {
        let t = b + 1 - 16;
        let mut exact = |i: usize| exact_at(t + i);
        s.bin_run32(&x32[t..=b], &y32[t..=b], p, grid, &mut exact);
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

/// Marks the cells of points `a..=b`: whole vectors, the last one overlapping (repeating points
/// of the prefix changes nothing); prefixes shorter than a vector are padded with their last point.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn bin_range<S: Simd>(
    s: S,
    ws: &Workplace,
    bd: &Bounds,
    x: &[f64],
    y: &[f64],
    a: usize,
    b: usize,
    p: &CellParams<S::V>,
    grid: &mut CellGrid,
) {
    let l = S::LANES;
    let trash = ws.n_cells();
    let exact_at = |i: usize| {
        ws.cell_index(ws.map_point(bd, [x[i], y[i]]))
            .unwrap_or(trash) as i32
    };
    if b + 1 < l {
        // Points before `a` are in the prefix too: binning them again changes nothing.
        let (mut xb, mut yb) = ([x[b]; 8], [y[b]; 8]);
        xb[..=b].copy_from_slice(&x[..=b]);
        yb[..=b].copy_from_slice(&y[..=b]);
        let mut exact = |i: usize| exact_at(i.min(b));
        s.bin_run(&xb[..l], &yb[..l], p, grid, &mut exact);
        return;
    }
    let full = (b + 1 - a) / l * l;
    let mut exact = |i: usize| exact_at(a + i);
    s.bin_run(&x[a..a + full], &y[a..a + full], p, grid, &mut exact);
    if a + full <= b {
        let t = b + 1 - l;
        let mut exact = |i: usize| exact_at(t + i);
        s.bin_run(&x[t..=b], &y[t..=b], p, grid, &mut exact);
    }
}

/// [`score_lane`] of one trajectory (`n_max + 1` finite points) on `path`, for the unit tests:
/// `None` if the fast code defers to the reference.
#[cfg(test)]
pub(crate) fn score_lane_for_tests(
    path: Path,
    ws: &Workplace,
    search: &Search,
    traj: &[[f64; 2]],
) -> Option<Vec<Candidate>> {
    struct J<'a>(&'a Workplace, &'a Search, &'a [f64], &'a [f64]);
    impl Job for J<'_> {
        type Out = Option<Vec<Candidate>>;
        #[inline(always)]
        fn run<S: Simd>(self, s: S) -> Self::Out {
            let J(ws, search, x, y) = self;
            let mut grid = CellGrid::new();
            let mut out = Vec::new();
            let (x32, y32): (Vec<f32>, Vec<f32>) = if S::BIN32 {
                (
                    x.iter().map(|&v| v as f32).collect(),
                    y.iter().map(|&v| v as f32).collect(),
                )
            } else {
                (Vec::new(), Vec::new())
            };
            let lane = Lane {
                x,
                y,
                x32: &x32,
                y32: &y32,
            };
            score_lane(
                s,
                ws,
                search,
                lane,
                &mut grid,
                &mut out,
                crate::control::never(),
            )
            .then_some(out)
        }
    }
    let rows = super::stride_for(search.n_max()).unwrap();
    assert_eq!(traj.len(), search.n_max() + 1);
    let mut x = vec![0.0; rows];
    let mut y = vec![0.0; rows];
    for (i, p) in traj.iter().enumerate() {
        x[i] = p[0];
        y[i] = p[1];
    }
    dispatch(path, J(ws, search, &x, &y))
}
