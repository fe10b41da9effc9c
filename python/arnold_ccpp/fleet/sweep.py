"""The boustrophedon of one region (a fleet baseline): a robot visits its region's cells in
serpentine order (rows from the bottom, alternately left to right and right to left), moving
between cell centres along shortest 4-neighbour routes through the reachable cells whose
straight moves are clear; it reaches its region from its start the same way."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from ..errors import ParameterError
from ..metrics import bounds, resample
from ..planner import Plan
from ..planners import Sweep
from . import grid


def _centre(ws: Any, c: tuple[int, int]) -> np.ndarray:
    lo, _ = bounds(ws)
    return np.array([lo[0] + (c[1] + 0.5) * ws.cell, lo[1] + (c[0] + 0.5) * ws.cell])


def _edges_clear(ws: Any, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether each straight move a[i] → b[i] between cell centres is clear (five samples)."""
    if not hasattr(ws, "is_clear"):
        return np.ones(len(a), dtype=bool)
    ok = np.ones(len(a), dtype=bool)
    for w in (0.25, 0.5, 0.75):
        ok &= np.asarray(ws.is_clear(a + w * (b - a)), dtype=bool)
    return ok


def moves(ws: Any, mask: np.ndarray) -> dict[tuple[int, int], list[tuple[int, int]]]:
    """The 4-neighbour moves between cells of ``mask`` whose straight move is clear."""
    ys, xs = np.nonzero(mask)
    nb: dict[tuple[int, int], list[tuple[int, int]]] = {
        (int(y), int(x)): [] for y, x in zip(ys, xs, strict=True)
    }
    lo, _ = bounds(ws)
    for dy, dx in ((0, 1), (1, 0)):
        ok = (ys + dy < mask.shape[0]) & (xs + dx < mask.shape[1])
        y0, x0 = ys[ok], xs[ok]
        y1, x1 = y0 + dy, x0 + dx
        both = mask[y1, x1]
        y0, x0, y1, x1 = y0[both], x0[both], y1[both], x1[both]
        a = np.column_stack([lo[0] + (x0 + 0.5) * ws.cell, lo[1] + (y0 + 0.5) * ws.cell])
        b = np.column_stack([lo[0] + (x1 + 0.5) * ws.cell, lo[1] + (y1 + 0.5) * ws.cell])
        clear = _edges_clear(ws, a, b)
        for i in np.flatnonzero(clear):
            p, q = (int(y0[i]), int(x0[i])), (int(y1[i]), int(x1[i]))
            nb[p].append(q)
            nb[q].append(p)
    return nb


def _route(nb: dict[tuple[int, int], list[tuple[int, int]]], a: tuple[int, int],
           b: tuple[int, int]) -> list[tuple[int, int]]:  # fmt: skip
    """Shortest move sequence from ``a`` to ``b`` (excluding ``a``); empty if none."""
    prev = {a: a}
    q = deque([a])
    while q:
        c = q.popleft()
        if c == b:
            break
        for n in nb[c]:
            if n not in prev:
                prev[n] = c
                q.append(n)
    if b not in prev:
        return []
    out = [b]
    while out[-1] != a:
        out.append(prev[out[-1]])
    return out[::-1][1:]


def pixel_route(ws: Any, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A clear route from ``a`` to ``b`` through the reachable pixels of a map (8-neighbour
    steps down the 4-neighbour pixel distance to ``b``), where the cells' grid has no route:
    float64 ``(V, 2)`` from ``a`` to ``b``; the straight move when there is no map."""
    from ..maps import REACHABLE

    if not hasattr(ws, "pixel_status"):
        return np.vstack([a, b])
    ok = np.asarray(ws.pixel_status((float(a[0]), float(a[1])))) == REACHABLE
    res, org = ws.resolution, np.asarray(ws.origin, dtype=np.float64)

    def pix(p: np.ndarray) -> tuple[int, int]:
        ix, iy = np.floor((p - org) / res).astype(int)
        return int(np.clip(iy, 0, ok.shape[0] - 1)), int(np.clip(ix, 0, ok.shape[1] - 1))

    tb = np.zeros_like(ok)
    tb[pix(b)] = True
    dist = grid.geodesic(ok | tb, tb)
    cur = pix(a)
    if not np.isfinite(dist[cur]):
        return np.vstack([a, b])
    out = [a]
    while dist[cur] > 0:
        y, x = cur
        best = cur
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                n = (y + dy, x + dx)
                if 0 <= n[0] < ok.shape[0] and 0 <= n[1] < ok.shape[1] and dist[n] < dist[best]:
                    best = n
        cur = best
        out.append(org + (np.array([cur[1], cur[0]]) + 0.5) * res)
    out.append(b)
    return np.asarray(out)


def region_sweep(ws: Any, start: tuple[float, float], region: np.ndarray,
                 places: np.ndarray) -> np.ndarray:  # fmt: skip
    """The vertices of the sweep of ``region`` (bool ``(ny, nx)``) from ``start`` through
    ``places``: float64 ``(V, 2)``."""
    nb = moves(ws, places)
    cur = grid.cell_of(ws, start)
    if cur not in nb:
        # The start's own cell is not a place: begin at the nearest place's centre.
        ys, xs = np.nonzero(places)
        j = int(np.argmin((ys - cur[0]) ** 2 + (xs - cur[1]) ** 2))
        cur = (int(ys[j]), int(xs[j]))
    cells = [cur]
    seen = {cur}
    # The grid's pieces (cells joined by clear moves), the start's first, then by distance; the
    # sweep finishes a piece before it routes through the map's pixels to the next.
    piece: dict[tuple[int, int], int] = {}
    for c0 in [cur, *sorted(nb)]:
        if c0 in piece:
            continue
        piece[c0] = len(set(piece.values()))
        todo = deque([c0])
        while todo:
            c = todo.popleft()
            for n in nb[c]:
                if n not in piece:
                    piece[n] = piece[c0]
                    todo.append(n)
    order = []
    for iy in range(region.shape[0]):
        row = np.flatnonzero(region[iy])
        order += [(iy, int(x)) for x in (row if iy % 2 == 0 else row[::-1])]
    order.sort(key=lambda c: piece[c])  # stable: serpentine within a piece
    pts = [np.asarray(start, dtype=np.float64), _centre(ws, cur)]
    for c in order:
        if c in seen:
            continue
        step = [c] if c in nb[cells[-1]] else _route(nb, cells[-1], c)
        if not step:
            # No grid route (a piece joined to the rest only between cell centres): through the
            # map's reachable pixels.
            pts += list(pixel_route(ws, _centre(ws, cells[-1]), _centre(ws, c))[1:])
            step = [c]
        else:
            pts += [_centre(ws, x) for x in step]
        seen.update(step)
        cells += step
    return np.asarray(pts)


@dataclass(frozen=True)
class RegionSweep(Sweep):
    """The boustrophedon of a region as a planner (``plan(ws, start, target, *, region=...)``,
    points ``speed · step`` apart), the fleet's sweep baseline. Unkeyed."""

    name = "region sweep"

    def plan(  # type: ignore[override]
        self,
        ws: Any,
        start: Any = None,
        target: float = 1.0,
        *,
        key: Any = None,
        region: np.ndarray | None = None,
        **_: Any,
    ) -> Plan:
        if key is not None:
            raise ParameterError("invalid key for the region sweep: it has no random choice")
        s = ws.default_start() if start is None else ws.check_inside("start", start)
        places = grid.places(ws, s)
        reg = places if region is None else (np.asarray(region, dtype=bool) & places)
        path = resample(region_sweep(ws, s, reg, places), self.speed * self.step)
        return Plan.from_path(ws, path, v.fraction("target", target), planner=self.params(),
                              start=s, unreached="the sweep ended")  # fmt: skip
