"""Patrols: a planner's complete coverages driven one after another, each with fresh keyed
randomness, for a number of passes or for a duration.

A patrol robot does not cover once and stop. :func:`patrol` asks a planner for pass after pass,
each starting where the last one ended (so the path is continuous) and each with its own key,
``keys.derive(key, "patrol/pass", i)``: an adversary who saw the earlier passes learns nothing
about the next one's randomness. Every pass counts its coverage afresh, so the cells a pass covers
last are the ones the next pass has the most time to revisit, which bounds idleness: no reachable
cell waits much longer than two passes (measured in docs/patrol.md). Time is path length / speed.

The measures of a patrol (idleness, return times, capture probabilities, the informed predictor)
are in :mod:`arnold_ccpp.surveillance`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _validate as v
from . import keys as _keys
from . import surveillance
from .metrics import cumulative_length
from .workplace import Workplace

#: Target coverage of every pass.
DEFAULT_PASS_TARGET = 1.0
#: Most passes a patrol plans (a duration needing more is refused before any work).
MAX_PASSES = 10_000


@dataclass(frozen=True)
class PassInfo:
    """One pass of a patrol: where it starts in the patrol's path, its plan's results."""

    first_index: int
    """Row of ``Patrol.path`` where the pass starts (the previous pass's end)."""
    steps: int
    """Rows it appends."""
    coverage: float
    """Coverage of the pass on its own."""
    status: str
    reason: str
    path_length: float
    transit_length: float

    def to_json_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


@dataclass(frozen=True)
class Patrol:
    """A continuous patrol path: ``path`` float64 ``(N, 2)`` (read-only), ``time`` the time of
    every point at ``speed`` (``(N,)``, from 0), ``passes`` where each pass starts and what it
    reached, ``planner`` the planner's name and options, ``key_fingerprint`` the key's public
    fingerprint (None without a key); the key itself is not kept."""

    path: np.ndarray
    time: np.ndarray
    speed: float
    passes: tuple[PassInfo, ...]
    planner: Mapping[str, Any]
    key_fingerprint: str | None
    start: tuple[float, float]
    target: float
    duration: float
    workplace: Mapping[str, Any] = field(default_factory=dict)

    @property
    def pass_starts(self) -> np.ndarray:
        """First row of each pass: int64 ``(passes,)``."""
        return np.array([p.first_index for p in self.passes], dtype=np.int64)

    @property
    def path_length(self) -> float:
        return float(self.time[-1] * self.speed)

    def visits(self, ws: Workplace, **kw: Any) -> surveillance.Visits:
        """The visits of the patrol to the places of ``ws`` (:func:`surveillance.visits`)."""
        g = kw.pop("graph", None) or surveillance.cell_graph(ws, self.start)
        return surveillance.visits(ws, self.path, speed=self.speed, graph=g, **kw)

    def measures(self, ws: Workplace, taus: tuple[float, ...] = ()) -> surveillance.PatrolMeasures:
        """Idleness, return times and capture probabilities (:func:`surveillance.measure`)."""
        vs = self.visits(ws)
        return surveillance.measure(ws, self.path, speed=self.speed, taus=taus, vis=vs)

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "planner": v.thaw(self.planner),
            "key_fingerprint": self.key_fingerprint,
            "start": list(self.start),
            "target": self.target,
            "speed": self.speed,
            "duration": self.duration,
            "path_length": self.path_length,
            "n_points": int(self.path.shape[0]),
            "passes": [p.to_json_dict() for p in self.passes],
            "workplace": v.thaw(self.workplace),
        }


def _speed(planner: Any) -> float:
    robot = getattr(planner, "robot", None)
    sp = getattr(robot, "speed", None) if robot is not None else getattr(planner, "speed", None)
    return 1.0 if sp is None else float(sp)


def patrol(
    ws: Workplace,
    planner: Any,
    start: tuple[float, float] | None = None,
    *,
    key: Any,
    passes: int | None = None,
    duration: float | None = None,
    target: float = DEFAULT_PASS_TARGET,
    speed: float | None = None,
    choices: int = 1,
    progress: Callable[[int, int], object] | None = None,
) -> Patrol:
    """Patrols ``ws`` with ``planner`` from ``start`` for ``passes`` complete coverages or for
    ``duration`` (time = path length / speed; exactly one of the two).

    Parameters
    ----------
    ws : the workplace (a rectangle or a map workplace).
    planner : any object with ``plan(ws, start, target, *, key=...)`` returning a plan with a
        ``path`` (the :class:`~arnold_ccpp.planners.Planner` protocol) and ``params()``.
    start : the first pass's start (None: ``ws.default_start()`` when the workplace has one).
    key : the secret key (bytes, int or str; see :mod:`arnold_ccpp.keys`), or None for a
        deterministic patrol (every pass planned without a key). Required as a keyword so a
        forgotten key is a visible choice.
    passes : number of passes, >= 1.
    duration : time to patrol, > 0; the last pass is cut where the time is reached.
    target : coverage each pass plans to (default 1.0, a complete coverage).
    speed : the robot's speed (None: the planner's robot's, else 1).
    choices : keyed plans drawn for each pass (>= 1); the patrol keeps the one whose worst gap
        (for every place, the time since its last visit plus the time the pass takes to reach
        it) is smallest (ties: the first drawn). Each draw has its own derived key, so the choice
        is as secret as the key; 1 (default) keeps the first.
    progress : ``progress(done_passes, total_passes)`` after each pass (total 0 for a duration).

    Returns
    -------
    Patrol
    """
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if not callable(getattr(planner, "plan", None)):
        raise TypeError(f"planner must have a plan() method, got {type(planner).__name__}")
    if (passes is None) == (duration is None):
        raise v.ParameterError(
            f"invalid passes = {passes!r}, duration = {duration!r}: expected exactly one of them"
        )
    n_pass = None if passes is None else v.integer("passes", passes, minimum=1, maximum=MAX_PASSES)
    dur = None if duration is None else v.real("duration", duration, positive=True)
    tgt = v.fraction("target", target)
    if tgt <= 0:
        raise v.ParameterError(f"invalid target = {tgt}: expected a coverage in (0, 1]")
    sp = _speed(planner) if speed is None else v.real("speed", speed, positive=True)
    k = None if key is None else _keys.as_key(key)
    if start is None:
        start = ws.default_start() if hasattr(ws, "default_start") else _default_start(ws)
    s = ws.check_inside("start", start)
    pieces: list[np.ndarray] = []
    infos: list[PassInfo] = []
    rows = 0
    length = 0.0
    cur = s
    i = 0
    m = v.integer("choices", choices, minimum=1, maximum=64)
    if k is None:
        m = 1  # without a key every draw is the same plan
    graph = surveillance.cell_graph(ws, s)
    last_leave = np.zeros(graph.n)  # idleness starts at 0 (Machado)
    while True:
        pk = None if k is None else _keys.derive(k, "patrol/pass", i)
        plan = _best_pass(ws, planner, cur, tgt, pk, m, graph, last_leave, length / sp, sp)
        p = np.asarray(plan.path, dtype=np.float64)
        piece = p if i == 0 else p[1:]
        seg = cumulative_length(p)
        stop = False
        if dur is not None and length + seg[-1] >= dur * sp:
            # Cut the pass where the duration is reached (interpolating the last point).
            want = dur * sp - length
            j = int(np.searchsorted(seg, want, side="left"))
            j = max(j, 1)
            a, b = seg[j - 1], seg[j]
            w = 0.0 if b == a else (want - a) / (b - a)
            last = p[j - 1] + w * (p[j] - p[j - 1])
            p = np.vstack([p[:j], last])
            piece = p if i == 0 else p[1:]
            stop = True
        infos.append(
            PassInfo(
                first_index=max(rows - 1, 0),
                steps=len(piece),
                coverage=float(getattr(plan, "coverage", np.nan)),
                status=str(getattr(plan, "status", "")),
                reason=str(getattr(plan, "reason", "")),
                path_length=float(cumulative_length(p)[-1]),
                transit_length=float(getattr(plan, "transit_length", 0.0)),
            )
        )
        pieces.append(piece)
        rows += len(piece)
        length += float(cumulative_length(p)[-1])
        cur = (float(p[-1, 0]), float(p[-1, 1]))
        vs = surveillance.visits(ws, p, speed=sp, graph=graph)
        np.maximum.at(last_leave, vs.node, vs.leave + (length / sp - vs.duration))
        i += 1
        if progress is not None:
            progress(i, n_pass or 0)
        if stop or (n_pass is not None and i >= n_pass):
            break
        if dur is not None and i >= MAX_PASSES:
            raise v.LimitError(
                f"duration = {dur} needs more than {MAX_PASSES} passes; patrol in pieces"
            )
        if len(p) < 2:
            raise v.ParameterError(
                f"invalid planner: pass {i - 1} has no motion (its path is one point)"
            )
    path = np.ascontiguousarray(np.vstack(pieces))
    t = cumulative_length(path) / sp
    params = planner.params() if callable(getattr(planner, "params", None)) else {}
    return Patrol(
        path=v.frozen_array(path),
        time=v.frozen_array(t),
        speed=sp,
        passes=tuple(infos),
        planner=v.deep_freeze(dict(params)),
        key_fingerprint=None if k is None else _keys.fingerprint(k),
        start=s,
        target=tgt,
        duration=float(t[-1]),
        workplace=v.deep_freeze(dict(ws.params())),
    )


def _default_start(ws: Workplace) -> tuple[float, float]:
    from .maps import default_start

    return default_start(ws)


def _best_pass(
    ws: Workplace,
    planner: Any,
    start: tuple[float, float],
    target: float,
    key: _keys.Key | None,
    choices: int,
    graph: surveillance.CellGraph,
    last_leave: np.ndarray,
    now: float,
    speed: float,
) -> Any:
    """The pass among ``choices`` keyed draws whose worst gap is smallest (see :func:`patrol`)."""
    if key is None or choices == 1:
        return planner.plan(ws, start, target, key=key)
    best, best_gap = None, np.inf
    for j in range(choices):
        plan = planner.plan(ws, start, target, key=_keys.derive(key, "patrol/choice", j))
        vs = surveillance.visits(ws, plan.path, speed=speed, graph=graph)
        first = np.full(graph.n, vs.duration)
        np.minimum.at(first, vs.node, vs.enter)
        gap = float(np.max(first + now - last_leave))
        if gap < best_gap:
            best, best_gap = plan, gap
    return best
