"""The cells a fleet shares: the reachable cells of a workplace as a 4-neighbour grid, geodesic
(shortest 4-neighbour step) distances over it, and connected pieces of a set of cells.

Every array here is over the workplace's coverage grid, shape ``(ny, nx)``, row 0 at the bottom
(as ``ws.visit_counts``).

On a map the reachable cells are joined through the clear space, which may pass between cell
centres (a door narrower than a cell, off the grid's lines), so their 4-neighbour grid can fall
into pieces. :func:`bridges` joins such pieces, each to the nearest other at its closest pair of
cells, and every function here takes the ``bridges`` (int64 ``(B, 2)`` pairs of row-major cell
indices) as one step more."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import surveillance


def places(ws: Any, start: tuple[float, float]) -> np.ndarray:
    """Bool ``(ny, nx)``: the cells that count for a fleet leaving from ``start`` (every cell of a
    rectangle; the free cells reachable from ``start`` on a map)."""
    return np.asarray(surveillance.places_mask(ws, start), dtype=bool)


def cell_of(ws: Any, p: tuple[float, float]) -> tuple[int, int]:
    """``(iy, ix)`` of the cell holding ``p``."""
    nx = ws.shape[1]
    g = int(ws.cell_indices(np.array([p], dtype=np.float64))[0])
    return divmod(g, nx)


def _neighbours(front: np.ndarray) -> np.ndarray:
    out = np.zeros_like(front)
    out[1:, :] |= front[:-1, :]
    out[:-1, :] |= front[1:, :]
    out[:, 1:] |= front[:, :-1]
    out[:, :-1] |= front[:, 1:]
    return out


def geodesic(
    mask: np.ndarray, sources: np.ndarray, bridges: np.ndarray | None = None
) -> np.ndarray:
    """Steps from the nearest ``sources`` cell to every cell of ``mask`` through ``mask``
    (4-neighbour and ``bridges``); ``inf`` where not joined. float64 ``(ny, nx)``."""
    dist = np.full(mask.shape, np.inf)
    front = sources & mask
    seen = front.copy()
    d = 0
    have = bridges is not None and len(bridges) > 0
    while front.any():
        dist[front] = d
        nxt = _neighbours(front)
        if have:
            assert bridges is not None
            f = front.ravel()
            flat = nxt.ravel()
            flat[bridges[f[bridges[:, 0]], 1]] = True
            flat[bridges[f[bridges[:, 1]], 0]] = True
        front = nxt & mask & ~seen
        seen |= front
        d += 1
    return dist


def component(mask: np.ndarray, seed: np.ndarray, bridges: np.ndarray | None = None) -> np.ndarray:
    """The cells of ``mask`` joined to ``seed`` (bool arrays of one shape)."""
    return np.isfinite(geodesic(mask, seed, bridges))


def pieces(mask: np.ndarray, bridges: np.ndarray | None = None) -> list[np.ndarray]:
    """The connected pieces of ``mask``, largest first (ties: the first cell in row-major
    order)."""
    left = mask.copy()
    out = []
    while left.any():
        seed = np.zeros_like(left)
        seed.flat[int(np.flatnonzero(left)[0])] = True
        c = component(left, seed, bridges)
        out.append(c)
        left &= ~c
    out.sort(key=lambda c: -int(c.sum()))
    return out


def is_connected(mask: np.ndarray, bridges: np.ndarray | None = None) -> bool:
    """Whether the cells of ``mask`` form one connected piece (an empty mask is not)."""
    if not mask.any():
        return False
    seed = np.zeros_like(mask)
    seed.flat[int(np.flatnonzero(mask)[0])] = True
    return bool(component(mask, seed, bridges).sum() == mask.sum())


def bridges(mask: np.ndarray) -> np.ndarray:
    """Pairs of cells that join the 4-neighbour pieces of ``mask`` into one: the largest piece
    takes in the nearest other piece (straight distance between cell centres) at its closest
    pair of cells, until one piece is left. int64 ``(B, 2)`` row-major indices."""
    ps = pieces(mask)
    if len(ps) <= 1:
        return np.zeros((0, 2), dtype=np.int64)
    nx = mask.shape[1]
    main = ps[0].copy()
    rest = ps[1:]
    out = []
    while rest:
        a = np.flatnonzero(main.ravel())
        ay, ax = np.divmod(a, nx)
        best = None
        for j, p in enumerate(rest):
            b = np.flatnonzero(p.ravel())
            by, bx = np.divmod(b, nx)
            d = (ay[:, None] - by[None]) ** 2 + (ax[:, None] - bx[None]) ** 2
            i = int(np.argmin(d))
            ia, ib = divmod(i, len(b))
            if best is None or d.flat[i] < best[0]:
                best = (int(d.flat[i]), j, int(a[ia]), int(b[ib]))
        assert best is not None
        _, j, ca, cb = best
        out.append((ca, cb))
        main |= rest.pop(j)
    return np.asarray(out, dtype=np.int64)
