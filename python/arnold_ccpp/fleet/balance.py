"""Balancing a fleet's robots by their measured times, not their areas.

A split gives the robots equal areas; a robot's time is its path's length, its transit from its
start plus the coverage of its region, which depends on the region's shape and on the planner's
luck. :func:`rebalance` takes the plans of a first split and moves cells between neighbouring
regions — from the longest robot to its quickest neighbour, and into the shortest robot from its
slowest neighbour, as many cells as the two robots' measured rates say would make their times
meet — replanning only the robots a move touches; a move is kept when it lowers the makespan
(the longest robot's time) and the spread of the times (:func:`score`), else undone and the next
neighbour (or a smaller move) tried. Every step is a pure function of the regions and the plans, so the result is
reproducible bit for bit from the key and does not depend on the number of threads.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import grid, split


def neighbours(regions: np.ndarray, r: int, bridges: np.ndarray | None = None) -> list[int]:
    """The regions next to region ``r`` (4-neighbour or ``bridges``), ascending."""
    mine = regions == r
    nb = np.zeros_like(mine)
    nb[1:, :] |= mine[:-1, :]
    nb[:-1, :] |= mine[1:, :]
    nb[:, 1:] |= mine[:, :-1]
    nb[:, :-1] |= mine[:, 1:]
    out = set(np.unique(regions[nb & ~mine]).tolist())
    if bridges is not None and len(bridges):
        flat = regions.ravel()
        for a, b in bridges:
            if flat[a] == r:
                out.add(int(flat[b]))
            if flat[b] == r:
                out.add(int(flat[a]))
    out.discard(r)
    out.discard(-1)
    return sorted(int(x) for x in out)


def transfer(regions: np.ndarray, places: np.ndarray, a: int, b: int, n: int,
             seeds: Sequence[tuple[int, int]], bridges: np.ndarray | None = None,
             ) -> np.ndarray | None:  # fmt: skip
    """``regions`` with up to ``n`` cells of region ``a`` handed to region ``b``: the cells of
    ``a`` whose geodesic steps to ``b`` (through ``a`` and ``b``) less their steps to ``a``'s
    seed (through ``a``) are least (ties: farther from the seed, then nearer ``b``, then
    row-major order). The part kept stays connected to the seed: along a shortest way from a
    kept cell to the seed the difference never shrinks (each distance changes by at most one a
    step), and where it stays equal the way nears the seed, whose nearer tied cells are kept
    first. Then every region is made connected again (:func:`~arnold_ccpp.fleet.split.repair`,
    each keeping the piece of its seed; it changes nothing when the cut was clean).

    Where the cut is not clean (seeds side by side, robots parked at a dock, tie every cell),
    the band of ``a`` nearest ``b`` is tried too, and both again with ``a``'s deepest cell (the
    farthest from its border) for its seed, which lets a region give up a start cell that sits
    in a corridor the other region must grow through; the result kept is the one whose cells
    land nearest those asked for (``b``'s shortfall plus the other regions' gains), the first
    of equals. None when no cell moves. ``seeds[r]`` must be a cell of region ``r``."""
    mine = regions == a
    take = min(n, int(mine.sum()) - 1)
    if take < 1:
        return None
    d_b = grid.geodesic((mine | (regions == b)) & places, regions == b, bridges)
    k = int(regions.max()) + 1
    before = np.bincount(regions[regions >= 0], minlength=k)
    best, miss = None, np.inf
    for seed_a in (tuple(seeds[a]), deepest(mine, bridges)):
        seed = np.zeros_like(mine)
        seed[seed_a] = True
        d_a = grid.geodesic(mine, seed, bridges)
        cand = np.flatnonzero((mine & np.isfinite(d_b) & ~seed).ravel())
        if len(cand) == 0:
            continue
        db = d_b.ravel()[cand]
        da = d_a.ravel()[cand]
        diff = np.where(np.isfinite(da), db - da, -np.inf)
        kept = list(seeds)
        kept[a] = (int(seed_a[0]), int(seed_a[1]))
        for order in (np.lexsort((cand, db, -da, diff)), np.lexsort((cand, -da, db))):
            out = regions.copy()
            out.ravel()[cand[order][:take]] = b
            out = split.repair(out, places, kept, bridges)
            if np.array_equal(out, regions):
                continue
            change = np.bincount(out[out >= 0], minlength=k) - before
            off = abs(int(change[b]) - take) + int(np.abs(np.delete(change, [a, b])).sum())
            if off < miss:
                best, miss = out, off
            if off == 0:
                return best
    return best


def deepest(mine: np.ndarray, bridges: np.ndarray | None = None) -> tuple[int, int]:
    """The cell of ``mine`` farthest (4-neighbour steps) from every cell outside it (ties: the
    first in row-major order)."""
    d = grid.geodesic(np.ones_like(mine), ~mine, bridges)
    d = np.where(mine, d, -1.0)
    return divmod(int(np.argmax(d)), mine.shape[1])


def seeds_of(regions: np.ndarray, start_cells: Sequence[tuple[int, int]],
             bridges: np.ndarray | None = None) -> list[tuple[int, int]]:  # fmt: skip
    """A cell of each region to keep it by: its robot's start cell when the region holds it,
    else the first cell (row-major) of the region's largest piece."""
    out = []
    for r, (iy, ix) in enumerate(start_cells):
        if regions[iy, ix] == r:
            out.append((iy, ix))
            continue
        big = grid.pieces(regions == r, bridges)[0]
        out.append(divmod(int(np.flatnonzero(big.ravel())[0]), regions.shape[1]))
    return out


def move_size(ends: np.ndarray, cells: np.ndarray, transit: np.ndarray, a: int, b: int) -> int:
    """The cells to move from robot ``a`` to robot ``b`` so their times meet, at each robot's
    rate of coverage (time less transit, per cell): ``(t_a − t_b) / (rho_a + rho_b)``."""
    rho = np.maximum(ends - transit, 0.25 * ends) / np.maximum(cells, 1.0)
    return int(round(float(ends[a] - ends[b]) / float(rho[a] + rho[b])))


def rebalance(
    regions: np.ndarray,
    places: np.ndarray,
    start_cells: Sequence[tuple[int, int]],
    plans: Sequence[Any],
    times: Callable[[Sequence[Any]], np.ndarray],
    replan: Callable[[np.ndarray, Sequence[int]], list[Any]],
    moves: int,
    *,
    bridges: np.ndarray | None = None,
    step_time: float = 1.0,
) -> tuple[np.ndarray, list[Any], list[float]]:
    """Up to ``moves`` tried moves of cells (see the module documentation), alternately from
    the longest robot to its quickest quicker neighbour and into the shortest robot from its
    slowest slower neighbour; a move is kept when it lowers :func:`score` (the makespan, then
    the spread of the times). A move that failed is not tried again until one is kept; when no
    move is left the moves are halved, down to a tenth. ``times(plans)`` gives each robot's
    time; ``replan(regions, robots)`` the plans of ``robots`` in ``regions`` (in that order).
    Returns the regions, the plans and the makespan of the start and of each tried move."""
    k = len(start_cells)
    plans = list(plans)
    ends = np.asarray(times(plans), dtype=np.float64)
    history = [float(ends.max())]
    failed: set[tuple[int, int, int]] = set()
    scale = 1.0
    trials = 0
    while trials < moves:
        cells = np.bincount(regions[regions >= 0], minlength=k).astype(np.float64)
        transit = transits(regions, places, start_cells, bridges) * step_time
        pick = None
        # Even moves relieve the longest robot, odd moves feed the shortest (either kind when
        # the other has no move left).
        for kind in (trials % 2, 1 - trials % 2):
            if kind == 0:
                a = int(np.argmax(ends))
                pairs = [(a, b) for b in neighbours(regions, a, bridges) if ends[b] < ends[a]]
                pairs.sort(key=lambda ab: (ends[ab[1]], ab[1]))
            else:
                b = int(np.argmin(ends))
                pairs = [(a, b) for a in neighbours(regions, b, bridges) if ends[a] > ends[b]]
                pairs.sort(key=lambda ab: (-ends[ab[0]], ab[0]))
            for a, b in pairs:
                n = max(1, int(scale * move_size(ends, cells, transit, a, b)))
                if (a, b, n) not in failed:
                    pick = (a, b, n)
                    break
            if pick is not None:
                break
        if pick is None:
            if scale < 0.1:
                break
            scale *= 0.5
            continue
        a, b, n = pick
        new = transfer(regions, places, a, b, n, seeds_of(regions, start_cells, bridges), bridges)
        if new is None:
            failed.add(pick)
            continue
        trials += 1
        changed = [r for r in range(k) if not np.array_equal(new == r, regions == r)]
        got = replan(new, changed)
        trial = list(plans)
        for r, p in zip(changed, got, strict=True):
            trial[r] = p
        t_new = np.asarray(times(trial), dtype=np.float64)
        history.append(float(t_new.max()))
        if score(t_new) < score(ends):
            regions, plans, ends = new, trial, t_new
            failed.clear()
        else:
            failed.add(pick)
    return regions, plans, history


def score(times: np.ndarray) -> tuple[float, float]:
    """What :func:`rebalance` lowers, compared in order: ``2 · longest − shortest`` (the
    makespan, and the spread of the robots' times at half its weight), then the sum of the
    squared times (which tells moves apart when several robots tie for the longest or the
    shortest)."""
    t = np.asarray(times, dtype=np.float64)
    return (float(2.0 * t.max() - t.min()), float((t * t).sum()))


def transits(regions: np.ndarray, places: np.ndarray, start_cells: Sequence[tuple[int, int]],
             bridges: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """Each robot's geodesic steps from its start cell to the nearest cell of its region (0 when
    the region holds the start)."""
    out = np.zeros(len(start_cells))
    for r, (iy, ix) in enumerate(start_cells):
        if regions[iy, ix] != r:
            seed = np.zeros(places.shape, dtype=bool)
            seed[iy, ix] = True
            d = grid.geodesic(places, seed, bridges)[regions == r]
            out[r] = float(d.min()) if len(d) else 0.0
    return out


def even_areas(regions: np.ndarray, places: np.ndarray, start_cells: Sequence[tuple[int, int]],
               bridges: np.ndarray | None = None, moves: int | None = None) -> np.ndarray:  # fmt: skip
    """``regions`` with their areas evened by :func:`rebalance` on the cell counts (a robot's
    time taken as its region's cells; no planning): what a split that left its regions unequal
    (DARP grown from robots parked side by side) is corrected by. ``moves`` at most (None: four
    per robot)."""
    k = len(start_cells)

    def counts(plans: Sequence[Any]) -> np.ndarray:
        return np.asarray(plans, dtype=np.float64)

    def replan(regs: np.ndarray, robots: Sequence[int]) -> list[Any]:
        return [int((regs == r).sum()) for r in robots]

    first = replan(regions, range(k))
    n = 4 * k if moves is None else moves
    out, _, _ = rebalance(regions, places, start_cells, first, counts, replan, n, bridges=bridges)
    return out
