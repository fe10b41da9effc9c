"""Non-chaotic baselines on the same workplace: a random walk at the robot's speed and a
boustrophedon sweep (the predictable optimum). Each returns a path (float64 ``(N, 2)`` inside Ω)
with one point per iteration, so :func:`arnold_ccpp.metrics.measure` treats them like any planner.
"""

from __future__ import annotations

import numpy as np

from . import _arnold
from . import _validate as v
from .metrics import resample
from .workplace import Workplace

#: Most iterations a baseline runs unless ``max_iterations`` is raised.
DEFAULT_MAX_ITERATIONS = 200_000


def until_target(ws: Workplace, path: np.ndarray, target: float) -> np.ndarray:
    """``path`` up to (and including) the point where its coverage first reaches ``target``;
    the whole path if it never does."""
    curve = ws.coverage_curve(path)
    hit = np.flatnonzero(curve >= v.fraction("target", target))
    return path if len(hit) == 0 else path[: int(hit[0]) + 1]


def random_walk(
    ws: Workplace,
    start: tuple[float, float] = (10.0, 10.0),
    *,
    speed: float = 1.0,
    step: float = 0.1,
    turn: float = 1.0,
    seed: int = 0,
    target: float | None = 0.90,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
) -> np.ndarray:
    """A correlated random walk at constant speed: every iteration moves ``speed · step`` along
    the heading, and the heading diffuses, ``θ ← θ + turn · √step · N(0, 1)`` (``turn`` in rad per
    √time; the initial heading is uniform). The walls reflect specularly (on a map workplace
    every obstacle edge too, within ``robot_radius``; the bounce points are extra rows, so the
    path is collision-free). It stops once the
    coverage reaches ``target`` (``None``: runs ``max_iterations``), or after ``max_iterations``.
    Deterministic for a given ``seed``.
    """
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    x0, y0 = ws.check_inside("start", start)
    ds = v.real("speed", speed, positive=True) * v.real("step", step, positive=True)
    sigma = v.real("turn", turn, minimum=0.0) * np.sqrt(step)
    n = v.integer("max_iterations", max_iterations, minimum=1)
    rng = np.random.default_rng(v.integer("seed", seed))
    theta = rng.uniform(0.0, 2.0 * np.pi) + np.concatenate(
        [[0.0], np.cumsum(sigma * rng.standard_normal(n - 1))]
    )
    handle = ws._obstacle_map()
    if handle is None:
        # The unfolded walk, then mirrored into Ω: the same law as reflecting at every wall.
        x = np.concatenate([[x0], x0 + np.cumsum(ds * np.cos(theta))])
        y = np.concatenate([[y0], y0 + np.cumsum(ds * np.sin(theta))])
        path = ws.fold(np.column_stack([x, y]))
    else:
        # On a map every obstacle edge reflects too (and turns the later steps with it).
        steps = np.ascontiguousarray(np.column_stack([ds * np.cos(theta), ds * np.sin(theta)]))
        local, _ = _arnold.map_reflect(handle, ws._planning_point((x0, y0)), steps, True)
        # After the move out of the safety margin, for a start inside it.
        path = np.vstack([ws._departure((x0, y0)), ws._from_planning(local)])
    return path if target is None else until_target(ws, path, target)


def sweep_lanes(ws: Workplace, start: tuple[float, float]) -> np.ndarray:
    """The vertices of a boustrophedon from ``start``: straight to the lane start in the corner
    nearest ``start``, then lanes along x through the centres of the rows of cells, joined at the
    ends by one-cell steps. float64 ``(V, 2)``."""
    sx, sy = ws.check_inside("start", start)
    ny, _ = ws.shape
    half = ws.cell / 2.0
    lo_x, hi_x = min(half, ws.width / 2), max(ws.width - half, ws.width / 2)
    rows = np.minimum((np.arange(ny) + 0.5) * ws.cell, ws.height - min(half, ws.height / 2))
    verts = [(sx, sy)]
    for j, y in enumerate(rows):
        a, b = (lo_x, hi_x) if j % 2 == 0 else (hi_x, lo_x)
        verts += [(a, y), (b, y)]
    lanes = np.asarray(verts[1:], dtype=np.float64)
    # Start from the corner nearest the start: mirror the sweep.
    if sx > ws.width / 2:
        lanes[:, 0] = ws.width - lanes[:, 0]
    if sy > ws.height / 2:
        lanes[:, 1] = ws.height - lanes[:, 1]
    return np.vstack([[sx, sy], lanes])


def map_sweep(ws: Workplace, start: tuple[float, float], step: float) -> np.ndarray:
    """The sweep on a map workplace: a grid serpentine over the cells reachable from ``start``
    (lanes along x through the cell centres, turning up or down when the lane's next cell is
    covered, blocked or out of straight clear sight), joined by the planner's transits (shortest
    collision-free routes to the nearest uncovered reachable cell) where no neighbour is left,
    until every reachable cell is covered. Points at most ``step`` apart, map frame."""
    return _map_sweep(ws, start, step)[0]


def _map_sweep(
    ws: Workplace, start: tuple[float, float], step: float
) -> tuple[np.ndarray, tuple[tuple[int, int], ...]]:
    """:func:`map_sweep` and its transits, each ``(first_index, steps)`` as a plan's."""
    local, transits = _arnold.map_sweep(ws._obstacle_map(), ws._planning_point(start), step)
    # A start inside the safety margin: the move out of it comes first, as a transit.
    head = ws._departure(start)
    k = len(head)
    moves = ((0, k),) if k else ()
    return (np.vstack([head, ws._from_planning(local)]),
            moves + tuple((int(a) + k, int(b)) for a, b in transits))  # fmt: skip


def _sweep(
    ws: Workplace,
    start: tuple[float, float],
    speed: float,
    step: float,
    target: float | None,
) -> tuple[np.ndarray, tuple[tuple[int, int], ...]]:
    """The boustrophedon's path (see :func:`boustrophedon`) and its transits
    ``(first_index, steps)``, none on a rectangle."""
    ds = v.real("speed", speed, positive=True) * v.real("step", step, positive=True)
    if ws._obstacle_map() is not None:
        path, transits = _map_sweep(ws, ws.check_inside("start", start), ds)
    else:
        path, transits = resample(sweep_lanes(ws, start), ds), ()
    return (path if target is None else until_target(ws, path, target)), transits


def boustrophedon_transit_length(
    ws: Workplace,
    start: tuple[float, float] = (10.0, 10.0),
    *,
    speed: float = 1.0,
    step: float = 0.1,
    target: float | None = 0.90,
) -> tuple[np.ndarray, float]:
    """:func:`boustrophedon` (same arguments) and the length of its path that its transits
    drive: on a map, the shortest-route transits of :func:`map_sweep` up to where the path
    stops; 0 on a rectangle, whose sweep has none."""
    path, transits = _sweep(ws, start, speed, step, target)
    seg = np.hypot(*np.diff(path, axis=0).T)
    return path, float(sum(seg[a : a + n].sum() for a, n in transits))


def boustrophedon(
    ws: Workplace,
    start: tuple[float, float] = (10.0, 10.0),
    *,
    speed: float = 1.0,
    step: float = 0.1,
    target: float | None = 0.90,
) -> np.ndarray:
    """The boustrophedon sweep of :func:`sweep_lanes` walked at ``speed · step`` per iteration
    (the last point is the last sample before the sweep's end). Stops once the coverage reaches
    ``target`` (``None``: the whole sweep). On a map workplace it is :func:`map_sweep`."""
    return _sweep(ws, start, speed, step, target)[0]
