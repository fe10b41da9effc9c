"""Splitting a fleet's work: the reachable cells cut into k connected regions, one per robot.

Two splits, measured against each other in docs/fleets.md:

- :func:`darp` — DARP (Kapoutsis, Chatzichristofis & Kosmatopoulos, J. Intell. Robot. Syst.
  2017), written from the paper: every robot ``r`` has an evaluation matrix ``E_r``, at first
  its distance to every cell (here the geodesic distance through the reachable cells, so a wall
  between a cell and a robot counts); each cell goes to the robot whose ``E_r`` is smallest; then,
  until the regions are equal and connected, ``E_r`` is scaled by ``m_r = 1 + c (k_r - f) / f``
  (``k_r`` the robot's load, ``f`` the fair share: a robot with too much work bids less) and, for
  a region in pieces, by the paper's connectivity matrix ``C_r``, which favours the cells nearer
  the piece holding the robot than the others (min–max normalised into ``[1, 1 + cc]``). Travel
  from the start is corrected for by the geodesic evaluation, and a region always holds its
  robot's start cell. The paper's random perturbation is left out (the split is deterministic).
  The round kept is the one whose regions, made connected by :func:`repair`, are the most
  equal (connected rounds, and every tenth round in pieces, are scored).
- :func:`kmeans` — balanced geodesic k-means: k centres spread by farthest-point sampling, each
  cell to the centre with the smallest geodesic distance plus a per-centre offset that a few
  rounds tune until the regions have equal areas, centres moved to their regions' medoids; then
  the regions are matched to the robots so that the longest travel from a start to its region
  is smallest (a region need not hold its robot's start).

Both end with :func:`repair`, which keeps each region's piece that holds its seed and hands the
other cells to neighbouring regions, so every region is connected and the regions partition the
reachable cells.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..errors import ParameterError
from .grid import geodesic, pieces

#: Splits by name.
SPLITS = ("darp", "kmeans")
#: DARP's iterations at most.
DARP_ITERATIONS = 200
#: DARP's step ``c`` of the load correction and the spread ``cc`` of its connectivity matrix.
DARP_STEP = 0.02
DARP_CONNECTIVITY = 0.1


def _onehot(cells: list[tuple[int, int]], shape: tuple[int, int]) -> np.ndarray:
    out = np.zeros((len(cells), *shape), dtype=bool)
    for r, (iy, ix) in enumerate(cells):
        out[r, iy, ix] = True
    return out


def _labels(E: np.ndarray, mask: np.ndarray) -> np.ndarray:
    lab = np.argmin(E, axis=0).astype(np.int64)
    lab[~mask] = -1
    return lab


def repair(labels: np.ndarray, mask: np.ndarray, seeds: list[tuple[int, int]],
           bridges: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """Each region keeps the piece of its cells that holds its seed cell; every other cell of
    ``mask`` goes, a ring at a time, to the smallest neighbouring region (ties: lower index), so
    each region grows only by cells next to it and stays connected. int64 ``(ny, nx)``, -1
    outside ``mask``."""
    k = len(seeds)
    out = np.full(mask.shape, -1, dtype=np.int64)
    for r, (iy, ix) in enumerate(seeds):
        mine = (labels == r) & mask
        mine[iy, ix] = True
        seed = np.zeros_like(mask)
        seed[iy, ix] = True
        keep = np.isfinite(geodesic(mine & (out < 0) | seed, seed, bridges))
        out[keep] = r
    while True:
        free = mask & (out < 0)
        if not free.any():
            return out
        size = np.bincount(out[out >= 0], minlength=k)
        best = np.full(mask.shape, -1, dtype=np.int64)
        best_size = np.full(mask.shape, np.iinfo(np.int64).max)
        for r in np.argsort(size, kind="stable"):
            reg = out == r
            nb = np.zeros_like(reg)
            nb[1:, :] |= reg[:-1, :]
            nb[:-1, :] |= reg[1:, :]
            nb[:, 1:] |= reg[:, :-1]
            nb[:, :-1] |= reg[:, 1:]
            if bridges is not None and len(bridges):
                f, flat = reg.ravel(), nb.ravel()
                flat[bridges[f[bridges[:, 0]], 1]] = True
                flat[bridges[f[bridges[:, 1]], 0]] = True
            take = nb & free & (best < 0)
            best[take] = r
            best_size[take] = size[r]
        if not (best >= 0).any():
            # Cells joined to no region (cannot happen on one connected mask).
            raise ParameterError("invalid split: some reachable cells are joined to no region")
        out[best >= 0] = best[best >= 0]


def darp(
    mask: np.ndarray,
    start_cells: list[tuple[int, int]],
    *,
    iterations: int = DARP_ITERATIONS,
    step: float = DARP_STEP,
    connectivity: float = DARP_CONNECTIVITY,
    bridges: np.ndarray | None = None,
) -> np.ndarray:
    """DARP's regions (see the module documentation): int64 ``(ny, nx)``, the robot of each
    reachable cell, -1 elsewhere; robot ``r``'s region holds its start cell."""
    k = len(start_cells)
    starts = _onehot(start_cells, mask.shape)
    E0 = np.stack([geodesic(mask, starts[r], bridges) + 1.0 + _euclid(mask.shape, c, r)
                   for r, c in enumerate(start_cells)])  # fmt: skip
    E0[:, ~mask] = np.inf
    E = E0.copy()
    n = int(mask.sum())
    best, best_score = None, np.inf
    for it in range(iterations):
        lab = _labels(E, mask)
        for r, (iy, ix) in enumerate(start_cells):
            lab[iy, ix] = r
        counts = np.bincount(lab[lab >= 0], minlength=k).astype(np.float64)
        load = counts
        f = n / k
        split_pieces = 0
        C = np.ones_like(E)
        for r in range(k):
            ps = pieces(lab == r, bridges)
            if len(ps) > 1:
                split_pieces += len(ps) - 1
                own = next(p for p in ps if p[start_cells[r]])
                other = (lab == r) & ~own
                d_own, d_other = geodesic(mask, own, bridges), geodesic(mask, other, bridges)
                fin = np.isfinite(d_own) & np.isfinite(d_other) & mask
                d = np.where(fin, d_own - np.where(fin, d_other, 0.0), 0.0)
                lo, hi = d[fin].min(), d[fin].max()
                c = np.ones(mask.shape)
                c[fin] = 1.0 + connectivity * (d[fin] - lo) / (hi - lo if hi > lo else 1.0)
                C[r] = c
        imbalance = float(np.abs(load - f).max())
        # The rounds are scored by the balance of their repaired (connected) regions: every
        # connected round, and every tenth round in pieces.
        cand = None
        if split_pieces == 0:
            cand = lab
        elif it % 10 == 0:
            cand = repair(lab, mask, start_cells, bridges)
        if cand is not None:
            c_counts = np.bincount(cand[cand >= 0], minlength=k)
            score = float(np.abs(c_counts - f).max())
            if score < best_score:
                best, best_score = cand.copy(), score
        if split_pieces == 0 and imbalance <= max(1.0, 0.005 * f):
            break
        m = 1.0 + step * (load - f) / f
        E = E * m[:, None, None] * C
        E[:, ~mask] = np.inf
    assert best is not None
    return repair(best, mask, start_cells, bridges)


def _euclid(shape: tuple[int, int], c: tuple[int, int], r: int) -> np.ndarray:
    """A thousandth of the straight distance to ``c`` and a ten-thousandth of the cell's column times
    ``r``: breaks the ties of 4-neighbour steps (and of two centres' symmetric diagonals) so that
    an offset moves a region's border a cell at a time, not a diagonal at once."""
    yy, xx = np.indices(shape)
    return 1e-3 * np.hypot(yy - c[0], xx - c[1]) + 1e-4 * r * (xx + yy / shape[0])


def spread(mask: np.ndarray, k: int, bridges: np.ndarray | None = None) -> list[tuple[int, int]]:
    """k cells of ``mask`` spread by farthest-point sampling on geodesic distances, from the
    cell farthest from the first cell in row-major order."""
    first = np.zeros_like(mask)
    first.flat[int(np.flatnonzero(mask)[0])] = True
    d = geodesic(mask, first, bridges)
    d[~mask] = -1
    out: list[tuple[int, int]] = []
    near = np.full(mask.shape, np.inf)
    g = int(np.argmax(d))
    for _ in range(k):
        iy, ix = divmod(g, mask.shape[1])
        out.append((iy, ix))
        one = np.zeros_like(mask)
        one[iy, ix] = True
        near = np.minimum(near, geodesic(mask, one, bridges))
        score = np.where(mask, near, -1.0)
        g = int(np.argmax(score))
    return out


def kmeans(
    mask: np.ndarray,
    start_cells: list[tuple[int, int]],
    *,
    rounds: int = 12,
    bridges: np.ndarray | None = None,
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Balanced geodesic k-means regions matched to the robots (see the module documentation):
    the labels (int64 ``(ny, nx)``, -1 off ``mask``) and each region's centre cell."""
    k = len(start_cells)
    centres = spread(mask, k, bridges)
    n = int(mask.sum())
    f = n / k
    ys, xs = np.nonzero(mask)
    lab = np.full(mask.shape, -1, dtype=np.int64)
    for _ in range(rounds):
        D = np.stack([geodesic(mask, _onehot([c], mask.shape)[0], bridges) + _euclid(mask.shape, c, r)
                      for r, c in enumerate(centres)])  # fmt: skip
        D[:, ~mask] = np.inf
        scale = float(np.mean(D[:, mask][np.isfinite(D[:, mask])])) or 1.0
        bias = np.zeros(k)
        gain = 0.1 * scale
        for _ in range(200):
            lab = _labels(D + bias[:, None, None], mask)
            counts = np.bincount(lab[mask], minlength=k)
            if np.abs(counts - f).max() <= max(1.0, 0.005 * f):
                break
            bias += gain * (counts - f) / n
            gain *= 0.98
        lab = repair(lab, mask, centres, bridges)
        new = []
        for r in range(k):
            sel = lab[ys, xs] == r
            my, mx = ys[sel].mean(), xs[sel].mean()
            j = int(np.argmin((ys[sel] - my) ** 2 + (xs[sel] - mx) ** 2))
            new.append((int(ys[sel][j]), int(xs[sel][j])))
        if new == centres:
            break
        centres = new
    # Match regions to robots: the assignment whose longest travel is smallest (ties: total).
    starts = _onehot(start_cells, mask.shape)
    travel = np.array([[geodesic(mask, starts[i], bridges)[lab == r].min() for r in range(k)]
                       for i in range(k)])  # fmt: skip
    if k <= 7:
        perms = itertools.permutations(range(k))
        best = min(perms, key=lambda p: (max(travel[i, p[i]] for i in range(k)),
                                         sum(travel[i, p[i]] for i in range(k))))  # fmt: skip
    else:
        best = _greedy_match(travel)
    out = np.full(mask.shape, -1, dtype=np.int64)
    for i in range(k):
        out[lab == best[i]] = i
    return out, [centres[best[i]] for i in range(k)]


def _greedy_match(cost: np.ndarray) -> tuple[int, ...]:
    """Robots matched to regions one pair at a time, the cheapest remaining pair first."""
    k = cost.shape[0]
    match = [-1] * k
    used: set[int] = set()
    for flat in np.argsort(cost, axis=None, kind="stable"):
        i, r = divmod(int(flat), k)
        if match[i] < 0 and r not in used:
            match[i] = r
            used.add(r)
    return tuple(match)
