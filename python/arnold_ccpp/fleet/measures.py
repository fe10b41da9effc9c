"""A fleet's measures: makespan, balance, union coverage, overlap, closest approach, collisions
with the map, and fleet-wide idleness (a place is visited when any robot is in it) with every
measure of :mod:`arnold_ccpp.surveillance`; the informed predictor per robot."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import keys as _keys
from .. import surveillance
from ..maps import MapWorkplace
from . import spacing
from .fleet import FleetResult, robot_key


@dataclass(frozen=True)
class FleetMeasures:
    """``makespan`` (the last robot's end time), ``balance`` (longest / shortest robot time),
    ``union_coverage`` (fraction of the places any robot's path holds a point in), ``overlap``
    (fraction of the places two or more robots' paths hold points in), ``closest_approach`` (the
    least distance between two robots at equal times), ``collisions`` (path segments through the
    map's obstacles, all robots), per robot ``ends`` and ``lengths``."""

    makespan: float
    balance: float
    union_coverage: float
    overlap: float
    closest_approach: float
    collisions: int
    ends: tuple[float, ...]
    lengths: tuple[float, ...]

    def to_json_dict(self) -> dict[str, Any]:
        d = dict(self.__dict__)
        d["ends"], d["lengths"] = list(self.ends), list(self.lengths)
        return d


def check_step(result: FleetResult) -> float:
    """The time step of the dense spacing check: a twentieth of the spacing at the top speed."""
    return result.spacing / (20.0 * max(result.speeds))


def measure(ws: Any, result: FleetResult) -> FleetMeasures:
    """The measures of a fleet's plan or patrol on ``ws``."""
    places = np.asarray(surveillance.places_mask(ws, result.starts[0]), dtype=bool)
    hit = np.stack([np.asarray(ws.visit_counts(p)) > 0 for p in result.paths]) & places
    robots = hit.sum(axis=0)
    n = max(int(places.sum()), 1)
    ends = tuple(float(t[-1]) for t in result.times)
    collisions = 0
    if isinstance(ws, MapWorkplace):
        collisions = sum(len(ws.collisions(p)) for p in result.paths)
    return FleetMeasures(
        makespan=result.makespan,
        balance=float(max(ends) / min(ends)) if min(ends) > 0 else float("inf"),
        union_coverage=float(np.count_nonzero(robots) / n),
        overlap=float(np.count_nonzero(robots >= 2) / n),
        closest_approach=spacing.closest_approach(result.timed(), check_step(result)),
        collisions=int(collisions),
        ends=ends,
        lengths=tuple(float(x) for x in result.lengths()),
    )


def _robot_visits(ws: Any, path: spacing.Timed, speed: float,
                  graph: surveillance.CellGraph) -> tuple[np.ndarray, ...]:  # fmt: skip
    """One robot's visits ``(node, enter, leave)`` sampled in time (waits included)."""
    dt = surveillance.VISIT_SPACING / speed
    t = np.linspace(0.0, path.end, max(int(np.ceil(path.end / dt)), 1) + 1)
    node = graph.node_of(ws.cell_indices(spacing.at(path, t)))
    change = np.concatenate([[True], node[1:] != node[:-1]])
    first = np.flatnonzero(change)
    last = np.concatenate([first[1:] - 1, [len(node) - 1]])
    keep = node[first] >= 0
    return node[first][keep], t[first][keep], t[last][keep]


def visits(ws: Any, result: FleetResult,
           graph: surveillance.CellGraph | None = None) -> surveillance.Visits:  # fmt: skip
    """The fleet's visits to the places: a place is visited while any robot is in it (the
    robots' visits to one place merged where they overlap), in time order."""
    g = surveillance.cell_graph(ws, result.starts[0]) if graph is None else graph
    parts = [
        _robot_visits(ws, tp, sp, g) for tp, sp in zip(result.timed(), result.speeds, strict=True)
    ]
    node = np.concatenate([p[0] for p in parts])
    enter = np.concatenate([p[1] for p in parts])
    leave = np.concatenate([p[2] for p in parts])
    order = np.lexsort((enter, node))
    node, enter, leave = node[order], enter[order], leave[order]
    big = float(result.makespan) + 1.0
    # Per place, a visit starts a new merged visit where it begins after every earlier one ended.
    lv = np.maximum.accumulate(leave + node * big) - node * big
    new = np.concatenate([[True], (node[1:] != node[:-1]) | (enter[1:] > lv[:-1])])
    starts = np.flatnonzero(new)
    ends = np.concatenate([starts[1:] - 1, [len(node) - 1]])
    m_node, m_enter, m_leave = node[starts], enter[starts], lv[ends]
    by_time = np.argsort(m_enter, kind="stable")
    return surveillance.Visits(graph=g, node=m_node[by_time], enter=m_enter[by_time],
                               leave=m_leave[by_time], duration=float(result.makespan))  # fmt: skip


def patrol_measures(ws: Any, result: FleetResult,
                    taus: tuple[float, ...] = ()) -> surveillance.PatrolMeasures:  # fmt: skip
    """Fleet-wide idleness, return times and capture probabilities
    (:func:`arnold_ccpp.surveillance.measure` on the fleet's merged :func:`visits`)."""
    vs = visits(ws, result)
    return surveillance.measure(ws, result.paths[0], speed=result.speeds[0], taus=taus, vis=vs)


def predictor(ws: Any, fleet: Any, result: FleetResult, key: Any, *, references: int = 3,
              horizon: float = 20.0) -> list[surveillance.PredictorRates]:  # fmt: skip
    """The informed predictor per robot: robot ``i``'s path guessed ``horizon`` of path length
    ahead from ``references`` plans of the same robot (same start, same region) with other keys
    (``keys.derive(robot's key, "fleet/reference", j)``)."""
    lay_regions = result.regions
    out = []
    for i, s in enumerate(result.starts):
        rp = fleet._region_planners_for(lay_regions, len(result.starts))[i]
        rk = robot_key(key, i)
        refs = [np.asarray(rp.plan(ws, s, getattr(result, "target", 0.99),
                                   key=_keys.derive(rk, "fleet/reference", j)).path)
                for j in range(references)]  # fmt: skip
        runs: tuple[Any, ...] = tuple(
            getattr(result, "plans", ()) or getattr(result, "patrols", ())
        )
        own = runs[i].path
        out.append(surveillance.informed_predictor(ws, own, refs, horizon))
    return out
