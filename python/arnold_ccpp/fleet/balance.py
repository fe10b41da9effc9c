"""Balancing a fleet's robots by their measured times, not their areas.

A split gives the robots equal areas; a robot's time is its path's length, its transit from its
start plus the coverage of its region, which depends on the region's shape and on the planner's
luck. :func:`rebalance` takes the plans of a first split and moves cells from the longest robot
to its quickest neighbouring region, replanning only the two robots a move touches; a move is kept
when it shortens the makespan (the longest robot's time), else undone and the next neighbour (or a
smaller move) tried. Every step is a pure function of the regions and the plans, so the result is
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
    ``a`` nearest ``b`` (geodesic steps through ``a`` and ``b``, not through ``a``'s seed; ties
    in row-major order), so ``b`` grows by a connected band along its border; then every region
    is made connected again (:func:`~arnold_ccpp.fleet.split.repair`, each keeping the piece of
    its seed). None when no cell moves. ``seeds[r]`` must be a cell of region ``r``."""
    mine = regions == a
    through = (mine | (regions == b)) & places
    sy, sx = seeds[a]
    through[sy, sx] = False
    d = grid.geodesic(through, regions == b, bridges)
    cand = np.flatnonzero((mine & np.isfinite(d)).ravel())
    if n < 1 or len(cand) == 0:
        return None
    order = cand[np.argsort(d.ravel()[cand], kind="stable")][: min(n, int(mine.sum()) - 1)]
    if len(order) == 0:
        return None
    out = regions.copy()
    out.ravel()[order] = b
    out = split.repair(out, places, list(seeds), bridges)
    if np.array_equal(out, regions):
        return None
    return out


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
    """Up to ``moves`` moves of cells from the longest robot to a quicker neighbour (see the
    module documentation; a move that failed is not tried again until one is kept, and when
    every neighbour's failed the moves are halved, down to a tenth). ``times(plans)`` gives each robot's time; ``replan(regions, robots)``
    the plans of ``robots`` in ``regions`` (in that order). Returns the regions, the plans and
    the makespan after each kept or tried move (the first entry is the start's)."""
    k = len(start_cells)
    plans = list(plans)
    ends = np.asarray(times(plans), dtype=np.float64)
    history = [float(ends.max())]
    failed: set[tuple[int, int, int]] = set()
    scale = 1.0
    trials = 0
    while trials < moves:
        a = int(np.argmax(ends))
        cells = np.bincount(regions[regions >= 0], minlength=k).astype(np.float64)
        transit = transits(regions, places, start_cells, bridges) * step_time
        nbs = [b for b in neighbours(regions, a, bridges) if ends[b] < ends[a]]
        nbs.sort(key=lambda b: (ends[b], b))
        pick = None
        for b in nbs:
            n = max(1, int(scale * move_size(ends, cells, transit, a, b)))
            if (a, b, n) not in failed:
                pick = (b, n)
                break
        if pick is None:
            if scale < 0.1:
                break
            scale *= 0.5
            continue
        b, n = pick
        new = transfer(regions, places, a, b, n, seeds_of(regions, start_cells, bridges), bridges)
        if new is None:
            failed.add((a, b, n))
            continue
        trials += 1
        changed = [r for r in range(k) if not np.array_equal(new == r, regions == r)]
        got = replan(new, changed)
        trial = list(plans)
        for r, p in zip(changed, got, strict=True):
            trial[r] = p
        t_new = np.asarray(times(trial), dtype=np.float64)
        history.append(float(t_new.max()))
        if t_new.max() < ends.max():
            regions, plans, ends = new, trial, t_new
            failed.clear()
        else:
            failed.add((a, b, n))
    return regions, plans, history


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
