"""The cells a fleet shares: the reachable cells of a workplace as a 4-neighbour grid, geodesic
(shortest 4-neighbour step) distances over it, and connected pieces of a set of cells.

Every array here is over the workplace's coverage grid, shape ``(ny, nx)``, row 0 at the bottom
(as ``ws.visit_counts``)."""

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


def geodesic(mask: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Steps from the nearest ``sources`` cell to every cell of ``mask`` through ``mask``
    (4-neighbour); ``inf`` where not joined. float64 ``(ny, nx)``."""
    dist = np.full(mask.shape, np.inf)
    front = sources & mask
    seen = front.copy()
    d = 0
    while front.any():
        dist[front] = d
        front = _neighbours(front) & mask & ~seen
        seen |= front
        d += 1
    return dist


def component(mask: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """The cells of ``mask`` joined to ``seed`` (bool arrays of one shape)."""
    return np.isfinite(geodesic(mask, seed))


def pieces(mask: np.ndarray) -> list[np.ndarray]:
    """The connected pieces of ``mask``, largest first (ties: the first cell in row-major
    order)."""
    left = mask.copy()
    out = []
    while left.any():
        seed = np.zeros_like(left)
        seed.flat[int(np.flatnonzero(left)[0])] = True
        c = component(left, seed)
        out.append(c)
        left &= ~c
    out.sort(key=lambda c: -int(c.sum()))
    return out


def is_connected(mask: np.ndarray) -> bool:
    """Whether the cells of ``mask`` form one 4-connected piece (an empty mask is not)."""
    if not mask.any():
        return False
    seed = np.zeros_like(mask)
    seed.flat[int(np.flatnonzero(mask)[0])] = True
    return bool(component(mask, seed).sum() == mask.sum())
