"""The fleet: k robots, one planner, one split of the work, one key.

:class:`Fleet` splits the reachable cells into one connected region per robot
(:mod:`~arnold_ccpp.fleet.split`), asks its planner for each robot's plan in its region (the
cells that count for it; it may cross the others' space) with the robot's own key
``keys.derive(key, "fleet/robot", i)``, plans the robots in parallel threads (the result does not
depend on how many), and keeps every pair of robots apart with the waits and detours of
:mod:`~arnold_ccpp.fleet.spacing`. :meth:`Fleet.plan` covers once, :meth:`Fleet.patrol` patrols
(:func:`arnold_ccpp.patrol` per robot, in its region).
"""

from __future__ import annotations

import dataclasses
import inspect
import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import KW_ONLY, dataclass, field
from typing import Any

import numpy as np

from .. import _validate as v
from .. import keys as _keys
from ..errors import LimitError, ParameterError
from ..maps import SAFETY_MARGIN, MapWorkplace
from ..metrics import bounds
from ..workplace import Workplace
from . import balance, grid, split
from . import spacing as _spacing

#: Most robots in a fleet.
MAX_ROBOTS = 64
#: Most path points the k paths of a fleet may hold together (16 bytes each: 1.6 GB).
MAX_FLEET_POINTS = 100_000_000
#: The robot's radius on a rectangle (a map workplace has its own).
RECTANGLE_RADIUS = 0.2
#: Distance between two robots parked side by side at a dock (m).
DOCK_GAP = 0.6
#: Most re-balancing moves of a fleet's plan, and the default per robot.
MAX_REBALANCE = 10_000
MOVES_PER_ROBOT = 2
#: Purpose label of the robots' keys.
ROBOT_PURPOSE = "fleet/robot"


def robot_key(key: Any, i: int) -> _keys.Key:
    """Robot ``i``'s key: ``keys.derive(key, "fleet/robot", i)``."""
    return _keys.derive(_keys.as_key(key), ROBOT_PURPOSE, i)


@dataclass(frozen=True)
class RegionPlanner:
    """A planner whose plans count only the cells of ``region`` (bool ``(ny, nx)``): its
    ``plan`` passes ``region=`` to the inner planner's (``region=None`` when the region is every
    reachable cell and the planner takes no region). What :func:`arnold_ccpp.patrol` and studies
    see of a fleet's robot."""

    inner: Any
    region: np.ndarray | None

    @property
    def name(self) -> str:
        return str(getattr(self.inner, "name", type(self.inner).__name__))

    @property
    def robot(self) -> Any:
        return getattr(self.inner, "robot", None)

    @property
    def speed(self) -> Any:
        return getattr(self.inner, "speed", None)

    def params(self) -> dict[str, Any]:
        p = self.inner.params() if callable(getattr(self.inner, "params", None)) else {}
        return dict(p)

    def plan(self, ws: Workplace, start: Any = None, target: float = 0.9, *, key: Any = None,
             **kw: Any) -> Any:  # fmt: skip
        if self.region is not None:
            kw["region"] = self.region
        return self.inner.plan(ws, start, target, key=key, **kw)


def takes_region(planner: Any) -> bool:
    """Whether ``planner.plan`` accepts ``region=``."""
    try:
        sig = inspect.signature(planner.plan)
    except (TypeError, ValueError):
        return False
    return "region" in sig.parameters or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values()
    )


def speed_of(planner: Any) -> float:
    """The speed a planner's robot drives at (its robot's, else its own, else 1)."""
    robot = getattr(planner, "robot", None)
    sp = getattr(robot, "speed", None) if robot is not None else getattr(planner, "speed", None)
    return 1.0 if sp is None else float(sp)


def default_spacing(ws: Workplace) -> float:
    """``2 · (radius + margin)``: a map's clearance radius twice; on a rectangle the robot of
    radius 0.2 with the maps' default margin."""
    if isinstance(ws, MapWorkplace):
        return 2.0 * ws.clearance_radius
    return 2.0 * RECTANGLE_RADIUS * (1.0 + SAFETY_MARGIN)


def cell_centre(ws: Workplace, cell: tuple[int, int]) -> tuple[float, float]:
    lo, _ = bounds(ws)
    return (float(lo[0] + (cell[1] + 0.5) * ws.cell), float(lo[1] + (cell[0] + 0.5) * ws.cell))


def clear_move(ws: Workplace) -> Callable[[np.ndarray, np.ndarray], bool]:
    """``clear(p, q)``: whether the straight move from ``p`` to ``q`` stays in the free space."""
    if isinstance(ws, MapWorkplace):

        def clear(p: np.ndarray, q: np.ndarray) -> bool:
            if not ws.contains((float(q[0]), float(q[1]))) or not bool(ws.is_clear(q[None])[0]):
                return False
            return ws.is_collision_free(np.vstack([p, q]))

        return clear
    lo, hi = bounds(ws)

    def inside(p: np.ndarray, q: np.ndarray) -> bool:
        return bool((q >= lo).all() and (q <= hi).all())

    return inside


@dataclass(frozen=True)
class Layout:
    """A fleet's checked inputs: starts, the cells that count, each start's cell, the regions."""

    starts: tuple[tuple[float, float], ...]
    places: np.ndarray
    start_cells: tuple[tuple[int, int], ...]
    regions: np.ndarray
    spacing: float
    bridges: np.ndarray


@dataclass(frozen=True)
class FleetResult:
    """What a fleet's plan and patrol share: ``paths`` (one float64 ``(N_i, 2)`` per robot),
    ``times`` (the time of each point, waits included), ``regions`` (int ``(ny, nx)``: the robot
    responsible for each cell, -1 where none), ``makespan`` (the last robot's end), ``starts``,
    ``detours`` (the waits and steps aside each robot took to keep ``spacing``), the robots'
    ``speeds``, the fleet's ``planner``, ``split`` and the key's ``key_fingerprint`` (never the
    key)."""

    paths: tuple[np.ndarray, ...]
    times: tuple[np.ndarray, ...]
    regions: np.ndarray
    makespan: float
    starts: tuple[tuple[float, float], ...]
    detours: tuple[int, ...]
    speeds: tuple[float, ...]
    spacing: float
    planner: dict[str, Any]
    split: str
    key_fingerprint: str | None
    robot_fingerprints: tuple[str | None, ...]
    workplace: dict[str, Any] = field(default_factory=dict)

    @property
    def k(self) -> int:
        return len(self.paths)

    def timed(self) -> list[_spacing.Timed]:
        return [_spacing.Timed(p, t) for p, t in zip(self.paths, self.times, strict=True)]

    def lengths(self) -> np.ndarray:
        """Each robot's path length."""
        return np.array([float(np.hypot(*np.diff(p, axis=0).T).sum()) for p in self.paths])

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "k": self.k,
            "split": self.split,
            "planner": v.thaw(self.planner),
            "key_fingerprint": self.key_fingerprint,
            "robot_key_fingerprints": list(self.robot_fingerprints),
            "starts": [list(s) for s in self.starts],
            "spacing": self.spacing,
            "makespan": self.makespan,
            "robots": [
                {
                    "start": list(s),
                    "cells": int((self.regions == i).sum()),
                    "end_time": float(t[-1]),
                    "path_length": float(n),
                    "points": int(len(p)),
                    "detours": d,
                    "speed": sp,
                }
                for i, (s, t, n, p, d, sp) in enumerate(
                    zip(
                        self.starts,
                        self.times,
                        self.lengths(),
                        self.paths,
                        self.detours,
                        self.speeds,
                        strict=True,
                    )
                )
            ],  # fmt: skip
            "workplace": v.thaw(self.workplace),
        }


@dataclass(frozen=True)
class FleetPlan(FleetResult):
    """:meth:`Fleet.plan`'s result; ``plans`` are the robots' own plans (before waits)."""

    plans: tuple[Any, ...] = ()
    target: float = 0.99
    coverage: float = float("nan")
    """Union coverage of the places (every robot's path counts)."""
    round_makespans: tuple[float, ...] = ()
    """The longest robot time (before waits) of the area split's plans, then after each
    re-balancing move tried (:attr:`Fleet.rebalance`); the plan kept has the least."""

    @property
    def path(self) -> np.ndarray:
        """The robots' paths one after another (for code that takes one path, e.g. a study:
        its coverage is the fleet's union coverage; its length includes the jumps between
        robots)."""
        return np.vstack(self.paths)

    @property
    def status(self) -> str:
        return "reached" if self.coverage >= self.target else "not reached"

    @property
    def reason(self) -> str:
        return f"union coverage {self.coverage:.4f} of target {self.target}"

    @property
    def path_length(self) -> float:
        """The robots' path lengths together."""
        return float(self.lengths().sum())

    def to_json_dict(self) -> dict[str, Any]:
        out = super().to_json_dict()
        out["target"] = self.target
        out["coverage"] = self.coverage
        out["round_makespans"] = list(self.round_makespans)
        for r, p in zip(out["robots"], self.plans, strict=True):
            r["coverage_of_region"] = float(getattr(p, "coverage", np.nan))
            r["status"] = str(getattr(p, "status", ""))
        return out


@dataclass(frozen=True)
class FleetPatrol(FleetResult):
    """:meth:`Fleet.patrol`'s result; ``patrols`` are the robots' own patrols (before waits)."""

    patrols: tuple[Any, ...] = ()
    passes: int | None = None
    duration: float | None = None

    def to_json_dict(self) -> dict[str, Any]:
        out = super().to_json_dict()
        out["passes"] = self.passes
        out["duration"] = self.duration
        for r, p in zip(out["robots"], self.patrols, strict=True):
            r["passes"] = len(p.passes)
        return out


@dataclass(frozen=True)
class Fleet:
    """``k`` robots with one planner sharing a workplace (see the module documentation).

    Parameters
    ----------
    k : robots (1 to :data:`MAX_ROBOTS`); None: as many as ``starts`` gives.
    planner : the planner of every robot; it must take ``region=`` in ``plan`` when ``k > 1``
        (:class:`arnold_ccpp.Greedy` does).
    split : ``"darp"`` (equal connected regions grown from the starts) or ``"kmeans"``
        (balanced geodesic k-means matched to the robots); :mod:`arnold_ccpp.fleet.split`.
    spacing : least distance between two robots' centres at equal times (None: ``2 · (radius +
        margin)``, :func:`default_spacing`).
    workers : threads planning the robots (None: ``min(k, cores)``); the result does not depend
        on it.
    rebalance : moves of cells between regions that :meth:`plan` tries after the first plan,
        each replanning the two robots it touches and kept when it shortens the makespan
        (:func:`arnold_ccpp.fleet.balance.rebalance`); 0: the split balances areas only; None:
        :data:`MOVES_PER_ROBOT` per robot.
    """

    k: int | None = None
    planner: Any = None
    split: str = "darp"
    _: KW_ONLY
    spacing: float | None = None
    workers: int | None = None
    rebalance: int | None = None

    name = "fleet"
    uses_key = True

    def __post_init__(self) -> None:
        if self.k is not None:
            v.integer("k", self.k, minimum=1, maximum=MAX_ROBOTS)
        if self.planner is None:
            from ..planners import Greedy

            object.__setattr__(self, "planner", Greedy())
        if not callable(getattr(self.planner, "plan", None)):
            raise TypeError(f"planner must have a plan() method, got {type(self.planner).__name__}")
        v.choice("split", self.split, split.SPLITS)
        if self.spacing is not None:
            v.real("spacing", self.spacing, positive=True)
        if self.workers is not None:
            v.integer("workers", self.workers, minimum=1, maximum=1024)
        if self.rebalance is not None:
            v.integer("rebalance", self.rebalance, minimum=0, maximum=MAX_REBALANCE)

    def params(self) -> dict[str, Any]:
        inner = self.planner.params() if callable(getattr(self.planner, "params", None)) else {}
        return {"name": self.name, "k": self.k, "split": self.split, "spacing": self.spacing,
                "rebalance": self.rebalance, "planner": dict(inner)}  # fmt: skip

    # Inputs --------------------------------------------------------------------------------------

    def layout(self, ws: Workplace, starts: Any = None) -> Layout:
        """The checked starts, the cells that count and the regions (raises ``ParameterError``
        naming the parameter before any planning)."""
        if not isinstance(ws, Workplace):
            raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
        gap = default_spacing(ws) if self.spacing is None else float(self.spacing)
        if starts is None:
            if self.k is None:
                raise ParameterError("invalid k = None with starts = None: give k or the starts")
            k = self.k
            first = ws.default_start()
            mask = grid.places(ws, first)
            n = int(mask.sum())
            if k > n:
                raise ParameterError(
                    f"invalid k = {k}: more robots than the {n} reachable cells; give k <= {n}"
                )
            cells = split.spread(mask, k, grid.bridges(mask))
            pts = tuple(cell_centre(ws, c) for c in cells)
        else:
            rows = (
                np.asarray(starts, dtype=np.float64)
                if not isinstance(starts, np.ndarray)
                else starts
            )
            if rows.ndim != 2 or rows.shape[1] != 2:
                raise ParameterError(
                    f"invalid starts of shape {rows.shape}: expected k points (k, 2)"
                )
            k = v.integer("k", len(rows), minimum=1, maximum=MAX_ROBOTS)
            if self.k is not None and self.k != k:
                raise ParameterError(
                    f"invalid starts: {k} points for k = {self.k} robots; give {self.k} starts"
                )
            pts = tuple(_check_start(ws, i, r) for i, r in enumerate(rows))
            mask = grid.places(ws, pts[0])
            n = int(mask.sum())
            if k > n:
                raise ParameterError(
                    f"invalid k = {k}: more robots than the {n} reachable cells; give k <= {n}"
                )
        for i in range(k):
            for j in range(i):
                d = float(np.hypot(pts[i][0] - pts[j][0], pts[i][1] - pts[j][1]))
                if d < gap:
                    raise ParameterError(
                        f"invalid starts[{i}] = {pts[i]}: {d:.3g} from starts[{j}] = {pts[j]}, "
                        f"closer than the spacing {gap:g} (2 · (radius + margin)); park the "
                        "robots at least that far apart"
                    )
        start_cells = []
        for i, p in enumerate(pts):
            if i and isinstance(ws, MapWorkplace) and not np.array_equal(grid.places(ws, p), mask):
                raise ParameterError(
                    f"invalid starts[{i}] = {p}: it is in another walled-off part of the map "
                    f"than starts[0] = {pts[0]}; a fleet shares one connected free space"
                )
            start_cells.append(_nearest_cell(ws, mask, p))
        if len(set(start_cells)) < k:
            raise ParameterError(
                "invalid starts: two robots start in one coverage cell; give starts in different "
                f"cells (cell {ws.cell:g})"
            )
        br = grid.bridges(mask)
        if k == 1:
            regions = np.where(mask, 0, -1).astype(np.int64)
        elif self.split == "darp":
            regions = split.darp(mask, start_cells, bridges=br)
        else:
            regions, _ = split.kmeans(mask, start_cells, bridges=br)
        if k > 1:
            regions = balance.even_areas(regions, mask, start_cells, br)
        return Layout(pts, mask, tuple(start_cells), regions, gap, br)

    def _region_planners(self, lay: Layout) -> list[RegionPlanner]:
        return self._region_planners_for(lay.regions, len(lay.starts))

    def _region_planners_for(self, regions: np.ndarray, k: int,
                             inner: Any = None) -> list[RegionPlanner]:  # fmt: skip
        """Each robot's planner: the fleet's (or ``inner``), counting only the robot's region."""
        planner = self.planner if inner is None else inner
        if k == 1:
            return [RegionPlanner(planner, None)]
        if not takes_region(self.planner):
            raise TypeError(
                f"planner {getattr(self.planner, 'name', type(self.planner).__name__)!r} does not "
                "take region= in plan(); a fleet of more than one robot needs a planner that "
                "counts only its region's cells (arnold_ccpp.Greedy does)"
            )
        return [RegionPlanner(planner, regions == i) for i in range(k)]

    def moves(self, k: int) -> int:
        """The re-balancing moves of a plan of ``k`` robots (:attr:`rebalance`)."""
        if k < 2:
            return 0
        return MOVES_PER_ROBOT * k if self.rebalance is None else int(self.rebalance)

    def _workers(self, k: int) -> int:
        return self.workers or max(1, min(k, os.cpu_count() or 1))

    def _finish(self, ws: Workplace, lay: Layout, paths: Sequence[np.ndarray], speeds: list[float],
                key: Any, **extra: Any) -> dict[str, Any]:  # fmt: skip
        tp = [_spacing.timed(p, s) for p, s in zip(paths, speeds, strict=True)]
        sep, detours = _spacing.separate(tp, lay.spacing, speeds, clear_move(ws))
        k = None if key is None else _keys.as_key(key)
        return dict(
            paths=tuple(v.frozen_array(np.ascontiguousarray(t.points)) for t in sep),
            times=tuple(v.frozen_array(np.ascontiguousarray(t.times)) for t in sep),
            regions=v.frozen_array(lay.regions),
            makespan=float(max(t.end for t in sep)),
            starts=lay.starts,
            detours=tuple(detours),
            speeds=tuple(speeds),
            spacing=lay.spacing,
            planner=dict(self.params()),
            split=self.split if len(lay.starts) > 1 else "none",
            key_fingerprint=None if k is None else _keys.fingerprint(k),
            robot_fingerprints=tuple(
                None if k is None else _keys.fingerprint(robot_key(k, i))
                for i in range(len(lay.starts))
            ),
            workplace=dict(ws.params()),
            **extra,
        )

    # Work ----------------------------------------------------------------------------------------

    def plan(self, ws: Workplace, starts: Any = None, target: float = 0.99, *,
             key: Any = None, start: Any = None, **_: Any) -> FleetPlan:  # fmt: skip
        """Covers ``ws`` with the fleet: each robot plans to ``target`` coverage of its region
        from its start with its own key (None: every robot unkeyed). ``start`` (one point, as
        code that takes any planner passes it, e.g. a study) is a dock: the robots parked side by
        side :data:`DOCK_GAP` apart from it (:func:`dock`)."""
        tgt = v.fraction("target", target)
        k = None if key is None else _keys.as_key(key)
        if start is not None:
            if starts is not None:
                raise ParameterError("invalid start with starts: give one of them")
            starts = dock(ws, start, self.k or 1)
        lay = self.layout(ws, starts)
        n_robots = len(lay.starts)
        inner = sharing_candidates(self.planner)
        speed = speed_of(self.planner)

        # The area split, then moves of cells from the longest robot to a quicker neighbour,
        # each kept when it shortens the makespan (balance.rebalance).
        def replan(regions: np.ndarray, robots: Sequence[int]) -> list[Any]:
            planners = self._region_planners_for(regions, n_robots, inner)

            def one(i: int) -> Any:
                rk = None if k is None else robot_key(k, i)
                return planners[i].plan(ws, lay.starts[i], tgt, key=rk)

            with ThreadPoolExecutor(self._workers(len(robots))) as pool:
                return list(pool.map(one, robots))

        plans = replan(lay.regions, range(n_robots))
        moves = self.moves(n_robots)
        regions, plans, made = balance.rebalance(
            lay.regions, lay.places, lay.start_cells, plans, lambda ps: robot_times(ps, speed),
            replan, moves, bridges=lay.bridges, step_time=ws.cell / speed,
        )  # fmt: skip
        lay = dataclasses.replace(lay, regions=regions)
        speeds = [speed] * len(plans)
        paths = [np.asarray(p.path, dtype=np.float64) for p in plans]
        hit = np.zeros(lay.places.shape, dtype=bool)
        for p in paths:
            hit |= np.asarray(ws.visit_counts(p)) > 0
        cov = float((hit & lay.places).sum() / max(int(lay.places.sum()), 1))
        return FleetPlan(**self._finish(ws, lay, paths, speeds, k), plans=tuple(plans),
                         target=tgt, coverage=cov, round_makespans=tuple(made))  # fmt: skip

    def patrol(self, ws: Workplace, starts: Any = None, *, key: Any, passes: int | None = None,
               duration: float | None = None, strategy: str | None = None) -> FleetPatrol:  # fmt: skip
        """Patrols ``ws`` with the fleet: each robot patrols its region
        (:func:`arnold_ccpp.patrol`) for ``passes`` or ``duration`` with its own key.
        ``strategy``: ``"ages"`` (the default with a :class:`~arnold_ccpp.Greedy`: the age-aware
        patrol over the places of the robot's region, ``region=``) or ``"passes"`` (the default
        with any other planner: complete coverages of the region one after another)."""
        from ..patrol import MAX_PASSES, STRATEGIES, patrol
        from ..planners import Greedy

        greedy = isinstance(self.planner, Greedy)
        strat = v.choice("strategy", "ages" if greedy else "passes", STRATEGIES) if strategy is None \
            else v.choice("strategy", strategy, STRATEGIES)  # fmt: skip
        if strat == "ages" and not greedy:
            raise ParameterError(
                f"invalid strategy = 'ages' with planner "
                f"{getattr(self.planner, 'name', type(self.planner).__name__)!r}: the age-aware "
                "patrol needs an arnold_ccpp.Greedy; use strategy='passes'"
            )

        if (passes is None) == (duration is None):
            raise ParameterError(
                f"invalid passes = {passes!r}, duration = {duration!r}: expected exactly one"
            )
        n_pass = None if passes is None else v.integer("passes", passes, minimum=1,
                                                         maximum=MAX_PASSES)  # fmt: skip
        dur = None if duration is None else v.real("duration", duration, positive=True)
        k = None if key is None else _keys.as_key(key)
        self._check_memory(ws, n_pass, dur, starts)
        lay = self.layout(ws, starts)
        planners = self._region_planners(lay)

        def one(i: int) -> Any:
            rk = None if k is None else robot_key(k, i)
            if strat == "ages":
                # The age-aware patrol over the robot's own region (its cells are the places).
                return patrol(ws, self.planner, lay.starts[i], key=rk, passes=n_pass,
                              duration=dur, strategy="ages", region=planners[i].region)  # fmt: skip
            return patrol(ws, planners[i], lay.starts[i], key=rk, passes=n_pass, duration=dur,
                          strategy="passes")  # fmt: skip

        with ThreadPoolExecutor(self._workers(len(planners))) as pool:
            runs = list(pool.map(one, range(len(planners))))
        speeds = [float(r.speed) for r in runs]
        paths = [np.asarray(r.path) for r in runs]
        return FleetPatrol(**self._finish(ws, lay, paths, speeds, k), patrols=tuple(runs),
                           passes=n_pass, duration=dur)  # fmt: skip

    def _check_memory(self, ws: Workplace, passes: int | None, duration: float | None,
                      starts: Any) -> None:  # fmt: skip
        """The k paths' points bounded before any work (:data:`MAX_FLEET_POINTS`)."""
        k = self.k if starts is None else len(starts)
        if not k:
            return
        robot = getattr(self.planner, "robot", None)
        raw = getattr(robot, "step", None) if robot is not None else None
        step = float(raw if raw is not None else getattr(self.planner, "step", 0.1))
        if duration is not None:
            # Points lie speed · step apart along duration · speed of path.
            per = duration / step
            what, value = "duration", duration
        else:
            assert passes is not None
            # About four cells' width of path per cell of a region (a generous bound).
            per = passes * 4.0 * ws.n_cells * ws.cell / (int(k) * step)
            what, value = "passes", passes
        total = int(k) * per
        if total > MAX_FLEET_POINTS:
            raise LimitError(
                f"invalid {what} = {value:g}: the fleet's {k} paths would hold up to "
                f"{total:.3g} points, over the limit of {MAX_FLEET_POINTS:g}; patrol in pieces "
                f"(a shorter {what}, several runs each from the last run's ends) or with fewer robots"
            )


def robot_times(plans: Sequence[Any], speed: float) -> np.ndarray:
    """Each robot's time (its plan's path length / ``speed``, before waits)."""
    return np.array([float(np.hypot(*np.diff(np.asarray(p.path), axis=0).T).sum()) / speed
                     for p in plans])  # fmt: skip


class _SharedKeyedSets:
    """Marks planners whose keyed candidate sets a fleet's rounds share."""


def sharing_candidates(planner: Any) -> Any:
    """For a planner that builds a keyed candidate set per plan (``keyed_candidate_set``, as
    :class:`arnold_ccpp.Greedy`): an equal planner (same options, same plans bit for bit, same
    ``params``) that builds each key's set once and reuses it, so the rounds of one
    :meth:`Fleet.plan` do not rebuild the robots' sets. Any other planner is returned as is."""
    cls = type(planner)
    build = getattr(cls, "keyed_candidate_set", None)
    if not callable(build) or not dataclasses.is_dataclass(planner) or \
            isinstance(planner, _SharedKeyedSets):  # fmt: skip
        return planner
    cache: dict[tuple[int, bytes], Any] = {}
    lock = threading.Lock()

    def keyed_candidate_set(self: Any, ws: Any, key: Any) -> Any:
        tag = (id(ws), bytes(_keys.as_key(key)))
        with lock:
            if tag in cache:
                return cache[tag][1]
        got = build(self, ws, key)
        with lock:
            cache[tag] = (ws, got)  # ws kept alive so its id is not reused
        return got

    shared = type(cls.__name__, (cls, _SharedKeyedSets),
                  {"keyed_candidate_set": keyed_candidate_set, "__module__": cls.__module__,
                   "__qualname__": cls.__qualname__})  # fmt: skip
    init = {f.name: getattr(planner, f.name) for f in dataclasses.fields(planner) if f.init}
    return shared(**init)


def dock(ws: Workplace, start: Any, k: int, gap: float = DOCK_GAP) -> list[tuple[float, float]]:
    """``k`` starts parked ``gap`` apart at a dock at ``start``: the clear points of a square grid
    of spacing ``gap`` through ``start`` nearest it (ties: by angle), each in the same connected
    free space as ``start`` (``start`` itself first), so a dock in a corner or a corridor still
    parks k robots side by side."""
    s = ws.check_inside("start", start)
    places = grid.places(ws, s)
    n = int(np.ceil(np.sqrt(k))) + 3
    ij = np.array([(i, j) for i in range(-n, n + 1) for j in range(-n, n + 1)], dtype=np.float64)
    angle = np.mod(np.arctan2(ij[:, 1], ij[:, 0]), 2 * np.pi)  # +x first, counter-clockwise
    order = np.lexsort((angle, np.hypot(ij[:, 0], ij[:, 1])))
    out: list[tuple[float, float]] = []
    for p in np.asarray(s) + gap * ij[order]:
        q = (float(p[0]), float(p[1]))
        try:
            ws.check_inside("start", q)
        except ParameterError:
            continue
        if isinstance(ws, MapWorkplace) and not np.array_equal(grid.places(ws, q), places):
            continue
        out.append(q)
        if len(out) == k:
            return out
    raise ParameterError(
        f"invalid start = {s}: fewer than {k} clear parking spots {gap:g} apart near it; give "
        "the starts or another start"
    )


def _check_start(ws: Workplace, i: int, row: np.ndarray) -> tuple[float, float]:
    """``starts[i]`` checked by the workplace (a clear point inside it); the error names
    ``starts[i]`` whatever name the workplace's check gives it."""
    try:
        return ws.check_inside(f"starts[{i}]", (float(row[0]), float(row[1])))
    except ParameterError as exc:
        text = str(exc)
        if f"starts[{i}]" in text:
            raise
        raise ParameterError(f"invalid starts[{i}] = {tuple(map(float, row))}: {text}") from None


def _nearest_cell(ws: Workplace, mask: np.ndarray, p: tuple[float, float]) -> tuple[int, int]:
    """The cell of ``mask`` holding ``p``, else the mask cell whose centre is nearest ``p``."""
    iy, ix = grid.cell_of(ws, p)
    if 0 <= iy < mask.shape[0] and 0 <= ix < mask.shape[1] and mask[iy, ix]:
        return (iy, ix)
    ys, xs = np.nonzero(mask)
    lo, _ = bounds(ws)
    cx = lo[0] + (xs + 0.5) * ws.cell
    cy = lo[1] + (ys + 0.5) * ws.cell
    j = int(np.argmin(np.hypot(cx - p[0], cy - p[1])))
    return (int(ys[j]), int(xs[j]))
