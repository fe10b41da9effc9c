"""The seeded random starts of a study and of ``compare``: uniform on a rectangle; on a map, clear
pixel centres from which some coverage cell is reachable."""

from __future__ import annotations

import numpy as np

from ..maps import MapWorkplace
from ..workplace import Workplace


def map_starts(ws: MapWorkplace, n: int, seed: int) -> np.ndarray:
    """``n`` random starts on a map: clear pixel centres drawn without replacement from
    ``seed`` (a permutation of the clear pixels, keeping, in its order, those from which some
    coverage cell is reachable). float64 ``(n, 2)``, map frame; fewer rows if the map has fewer
    such pixels."""
    iy, ix = np.nonzero(ws.clear_pixels())
    res, (ox, oy) = ws.resolution, ws.origin
    pts = np.column_stack([ox + (ix + 0.5) * res, oy + (iy + 0.5) * res])
    out: list[np.ndarray] = []
    for k in np.random.default_rng(seed).permutation(len(pts)):
        if len(out) == n:
            break
        if ws.reachability(tuple(pts[k])).n_reachable > 0:
            out.append(pts[k])
    return np.array(out, dtype=np.float64).reshape(-1, 2)


def random_starts(ws: Workplace, n: int, seed: int) -> np.ndarray:
    """``n`` seeded random starts on ``ws``: uniform on a rectangle; on a map
    :func:`map_starts`. float64 ``(n, 2)`` (fewer rows on a map with fewer such pixels)."""
    if isinstance(ws, MapWorkplace):
        return map_starts(ws, n, seed)
    rng = np.random.default_rng(seed)
    return rng.uniform([0.0, 0.0], [ws.width, ws.height], size=(n, 2))
