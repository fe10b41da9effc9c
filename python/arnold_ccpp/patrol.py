"""Patrols: a planner driven for a number of passes or for a duration, with keyed randomness.

Two strategies. ``"ages"`` (the default) keeps, for every place, the time since its last visit
(its *age*) and plans short stretches of the greedy planner one after another, each scoring the
cells by age and priority (the core's per-cell weights): a place is *due* again a set time after its
visit, the cells due weigh their age and the others nothing, and when nothing near is due the
planner's approach heads for the oldest places (only the oldest count then). Rolling, not passes:
the order of one round carries into the next. ``surprise`` in [0, 1] trades waits for
unpredictability: at 0 each stretch takes the best-scoring section, above 0 a keyed draw among the
best few sections with a temperature (and the due time falls, so more places compete). A "pass"
of this strategy is a round: the time until every place has been visited again.

``"passes"`` is the earlier design: :func:`patrol` asks a planner for pass after pass,
each starting where the last one ended (so the path is continuous) and each with its own key,
``keys.derive(key, "patrol/pass", i)``: an adversary who saw the earlier passes learns nothing
about the next one's randomness. Every pass counts its coverage afresh, so the cells a pass covers
last are the ones the next pass has the most time to revisit, which bounds idleness: no reachable
cell waits much longer than two passes (measured in docs/patrol.md). Time is path length / speed.

The measures of a patrol (idleness, return times, capture probabilities, the informed predictor)
are in :mod:`arnold_ccpp.surveillance`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _validate as v
from . import keys as _keys
from . import surveillance
from .metrics import cumulative_length
from .robot import DEFAULT_MAX_POINTS
from .workplace import Workplace

#: Target coverage of every pass.
DEFAULT_PASS_TARGET = 1.0
#: Most passes a patrol plans (a duration needing more is refused before any work).
MAX_PASSES = 10_000
#: The patrol strategies.
STRATEGIES = ("ages", "passes")
#: The ages strategy: a place is due again this many T after its visit at surprise 0 (T: the
#: time of one pass over the places at one cell per cell size, ``places · cell / speed``) ...
DUE_AT_0 = 0.6
#: ... and this many T at surprise 1.
DUE_AT_1 = 0.1
#: The ages strategy: only the places within this many T of the oldest count (at surprise 0 and
#: at 1), weighted by (age / T) ** POWER.
BAND_AT_0 = 0.3
BAND_AT_1 = 1.0
POWER = 2.0
#: The ages strategy: when fewer places than this share of them are due, the oldest this share
#: count instead (the pull towards the longest-waiting places).
OLDEST_SHARE = 0.05
#: The ages strategy, priorities: a place of priority w counts its age w ** PRIORITY_DUE times
#: (so it is due after due / w ** PRIORITY_DUE, and it leads the band of the oldest sooner; the
#: robot's way to it adds to its wait, so its due time falls faster than 1 / w) ...
PRIORITY_DUE = 2.0
#: ... and weighs w ** PRIORITY_POWER times a place of priority 1 of the same counted age, so a
#: due high-priority place outweighs a cluster of near-due places. Priority 1 is the plain
#: patrol, bit for bit.
PRIORITY_POWER = 2.0
#: The ages strategy: iterations of one stretch (the weights are refreshed between stretches).
STRETCH = 300
#: The ages strategy at surprise s > 0: a keyed draw among the ``1 + round(s · TOP)`` best
#: sections at temperature ``s · TEMPERATURE``.
TOP = 24
TEMPERATURE = 1.0


@dataclass(frozen=True)
class PassInfo:
    """One pass of a patrol: where it starts in the patrol's path, its plan's results."""

    first_index: int
    """Row of ``Patrol.path`` where the pass starts (the previous pass's end; 0 for the first)."""
    steps: int
    """Rows it appends after its start row (the same count for every pass: the pass holds rows
    ``first_index`` to ``first_index + steps``)."""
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


@dataclass(frozen=True)
class PatrolOptions:
    """The settings of :func:`patrol` beyond its strategy (each also a keyword of ``patrol``)."""

    target: float = DEFAULT_PASS_TARGET
    """``strategy="passes"``: the coverage each pass plans to (default 1.0, a complete coverage)."""
    speed: float | None = None
    """The robot's speed (None: the planner's robot's, else 1)."""
    choices: int = 1
    """``strategy="passes"``: keyed plans drawn for each pass (>= 1); the patrol keeps the one whose
    worst gap (for every place, the time since its last visit plus the time the pass takes to
    reach it) is smallest (ties: the first drawn)."""
    progress: Callable[[int, int], object] | None = None
    """``progress(done, total)``: after each pass; for a duration, in thousandths of it."""
    first_pass: int = 0
    """``strategy="passes"``: the number of the first pass (its key is ``keys.derive(key,
    "patrol/pass", first_pass)``): a long patrol in pieces, each piece of ``passes=n`` starting at
    the last one's end with ``first_pass`` the passes before it, is the same patrol as one run."""
    region: Any = None
    """``strategy="ages"``: None (every place), or a bool array of shape ``ws.shape`` (row 0 at
    the bottom) of the cells that count: the places are the reachable cells in it, the others are
    never due (a fleet's robot patrols its own region this way) and may be crossed."""
    max_points: int | None = None
    """Most points the patrol's path may hold (None: the planner's ``max_points``, else
    :data:`~arnold_ccpp.robot.DEFAULT_MAX_POINTS`); a patrol that would hold more is refused with
    a :class:`~arnold_ccpp.LimitError` (before any work where a bound shows it, else while
    planning: nothing is returned)."""


#: The keywords of :class:`PatrolOptions` that :func:`patrol` takes directly.
_OPTION_KEYWORDS = frozenset(f for f in PatrolOptions.__dataclass_fields__)


def patrol(
    ws: Workplace,
    planner: Any,
    start: tuple[float, float] | None = None,
    *,
    key: Any,
    passes: int | None = None,
    duration: float | None = None,
    strategy: str = "ages",
    surprise: float = 0.0,
    priority: Any = None,
    options: PatrolOptions | None = None,
    **more: Any,
) -> Patrol:
    """Patrols ``ws`` with ``planner`` from ``start`` for ``passes`` or for ``duration`` (time =
    path length / speed; exactly one of the two).

    Parameters
    ----------
    ws : the workplace (a rectangle or a map workplace).
    planner : ``strategy="ages"``: an :class:`arnold_ccpp.Greedy`; ``"passes"``: any object with
        ``plan(ws, start, target, *, key=...)`` returning a plan with a ``path`` (the
        :class:`~arnold_ccpp.planners.Planner` protocol) and ``params()``.
    start : the patrol's start (None: ``ws.default_start()``).
    key : the secret key (bytes, int or str; see :mod:`arnold_ccpp.keys`), or None for a
        deterministic patrol. Required as a keyword so a forgotten key is a visible choice.
    passes : number of passes, >= 1 (``"ages"``: rounds, each lasting until every place has been
        visited again).
    duration : time to patrol, > 0; the patrol is cut where the time is reached.
    strategy : ``"ages"`` (places that waited longest first, see the module documentation) or
        ``"passes"`` (complete coverages one after another, each with its own key).
    surprise : ``"ages"`` only: in [0, 1], 0 the most tour-like, 1 the most surprising.
    priority : ``"ages"`` only: None (every place 1), a float array of shape ``ws.shape`` (row 0
        at the bottom, as ``ws.visit_counts``), or a sequence of ``(place, weight)`` pairs where a
        place is a point ``(x, y)`` (its cell) or a polygon ``[(x, y), ...]`` of >= 3 vertices (the
        cells whose centre it holds), the others 1. Weights finite, >= 0; a place of priority w
        counts its age w ** 2 times (:data:`PRIORITY_DUE`: it is due again after 1 / w ** 2 of the
        due time) and weighs w ** 2 more (:data:`PRIORITY_POWER`), so it waits about 1/w as long
        (measured in docs/patrol.md); priority 0: never due.
    options : :class:`PatrolOptions` (``target``, ``speed``, ``choices``, ``progress``), whose
        fields may also be given as keywords.

    Returns
    -------
    Patrol
    """
    opts = _patrol_options(options, more)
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
    strat = v.choice("strategy", strategy, STRATEGIES)
    sur = v.fraction("surprise", surprise)
    tgt = v.fraction("target", opts.target)
    if tgt <= 0:
        raise v.ParameterError(f"invalid target = {tgt}: expected a coverage in (0, 1]")
    sp = _speed(planner) if opts.speed is None else v.real("speed", opts.speed, positive=True)
    m = v.integer("choices", opts.choices, minimum=1, maximum=64)
    first = v.integer("first_pass", opts.first_pass, minimum=0, maximum=2**62)
    k = None if key is None else _keys.as_key(key)
    if start is None:
        start = ws.default_start() if hasattr(ws, "default_start") else _default_start(ws)
    s = ws.check_inside("start", start)
    if dur is not None:
        _check_duration(ws, s, dur, sp)
    budget = _PointBudget(max_points_of(planner, opts.max_points), n_pass, dur)
    if strat == "passes":
        if sur != 0.0 or priority is not None or opts.region is not None:
            raise v.ParameterError(
                f"invalid surprise = {sur} / priority / region with strategy = 'passes': the pass "
                "patrol has none of them (a planner of its own may count a region); use "
                "strategy='ages'"
            )
        pieces, infos = _passes_patrol(ws, planner, s, k, (n_pass, dur, first), tgt, sp, m,
                                       opts.progress, budget)  # fmt: skip
    else:
        from .planners import Greedy

        if not isinstance(planner, Greedy):
            raise v.ParameterError(
                f"invalid planner = {type(planner).__name__} with strategy = 'ages': it needs an "
                "arnold_ccpp.Greedy (the core's per-cell weights); other planners patrol with "
                "strategy='passes'"
            )
        from .planners import region_weights

        prio = priority_grid(ws, priority)
        if opts.region is not None:
            prio = prio * region_weights(ws, opts.region).reshape(prio.shape)
            if not np.any(prio.reshape(-1) * surveillance.places_mask(ws, s).reshape(-1) > 0):
                raise v.ParameterError(
                    "invalid region: it holds no place reachable from the start with a priority "
                    "above 0; expected at least one"
                )
        pieces, infos = _ages_patrol(ws, planner, s, k, (n_pass, dur), sur, prio, sp,
                                     opts.progress, budget)  # fmt: skip
    path = np.ascontiguousarray(np.vstack(pieces))
    t = cumulative_length(path) / sp
    params = planner.params() if callable(getattr(planner, "params", None)) else {}
    params = {**params, "patrol": {"strategy": strat, "surprise": sur,
                                   "priority": priority is not None}}  # fmt: skip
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


def least_pass_time(ws: Workplace, start: tuple[float, float], speed: float) -> float:
    """A lower bound on the time of one pass (or round) over the places: a stretch of path no
    longer than a cell meets at most 4 cells (a 2 × 2 block), so visiting ``N`` places takes at
    least ``cell · (N / 4 − 1)`` of path length."""
    n = int(np.count_nonzero(surveillance.places_mask(ws, start)))
    return max(ws.cell * (n / 4 - 1), ws.cell) / speed


def _check_duration(ws: Workplace, start: tuple[float, float], dur: float, speed: float) -> None:
    """Refuses, before any work, a duration that could need more than :data:`MAX_PASSES` passes."""
    t = least_pass_time(ws, start, speed)
    if dur / t > MAX_PASSES:
        raise v.LimitError(
            f"invalid duration = {dur:g}: the patrol could need up to {dur / t:.3g} passes (a pass "
            f"over the places takes at least {t:.4g} time units), more than the limit "
            f"{MAX_PASSES}; patrol in pieces of at most duration = {MAX_PASSES * t:.4g}, each from "
            "the last one's end (start=previous.path[-1]; with strategy='passes', passes=n and "
            "first_pass= the passes before continue one patrol with the same key)"
        )


def max_points_of(planner: Any, given: Any = None) -> int:
    """The most points a patrol's path may hold: ``given`` (the patrol's ``max_points``), else the
    planner's ``max_points`` (the limit of each of its plans), else
    :data:`~arnold_ccpp.robot.DEFAULT_MAX_POINTS`."""
    mp = getattr(planner, "max_points", None) if given is None else given
    return DEFAULT_MAX_POINTS if mp is None else v.integer("max_points", mp, minimum=2)


#: A patrol whose passes to come, at the fewest points per pass (per time, for a duration) of the
#: passes so far, would hold more than this many times ``max_points`` is refused at once (an
#: estimate: one closer to the limit runs until a pass or stretch would take it over).
PROJECTED_MARGIN = 2.0


class _PointBudget:
    """The patrol's path against ``max_points``: refused before any work where a lower bound
    says it cannot fit (every pass or round adds at least one point); while planning, before a
    pass or stretch joins the path that would take it over the limit, and after each pass (round)
    when the passes to come, at the fewest points per pass (or per time) so far, would hold more
    than :data:`PROJECTED_MARGIN` times the limit. Nothing is returned then."""

    def __init__(self, limit: int, n_pass: int | None, dur: float | None) -> None:
        self.limit = limit
        self.n_pass, self.dur = n_pass, dur
        self.fewest = np.inf  # fewest points a completed pass (round) added
        self.rate = np.inf  # fewest points per time of a completed pass (round)
        if n_pass is not None and n_pass + 1 > self.limit:
            self._refuse(f"at least passes + 1 = {n_pass + 1} points", 0, 0.0, self.limit - 1)

    def _what(self) -> str:
        if self.n_pass is not None:
            return f"passes = {self.n_pass}"
        return f"duration = {self.dur:g}"

    def _refuse(self, need: str, done: int, now: float, fits: float) -> None:
        unit = "passes" if self.n_pass is not None else "duration"
        size = f"passes = {max(int(fits), 1)}" if unit == "passes" else f"duration = {fits:.4g}"
        raise v.LimitError(
            f"invalid {self._what()}: the patrol's path would hold {need}, over the limit "
            f"max_points = {self.limit} (refused after {done} pass(es), "
            f"{now:.4g} time units, nothing returned); patrol in pieces of at most {size}, each "
            "from the last one's end (start=previous.path[-1]; with strategy='passes', passes=n "
            "and first_pass= the passes before continue one patrol with the same key), or raise "
            "max_points= (a keyword of patrol; default the planner's)"
        )

    def append(self, rows: int, adding: int, done: int, now: float) -> None:
        """Before ``adding`` rows join the ``rows`` held, ``done`` passes and ``now`` time in."""
        if rows + adding > self.limit:
            fits = done if self.n_pass is not None else now
            self._refuse(f"more than {self.limit} points", done, now, fits)

    def passed(self, rows: int, added: int, took: float, done: int, now: float) -> None:
        """After a pass (round) that added ``added`` rows in ``took`` time: the passes to come."""
        self.fewest = min(self.fewest, added)
        if took > 0:
            self.rate = min(self.rate, added / took)
        if self.n_pass is not None:
            need = rows + (self.n_pass - done) * self.fewest
            fits = done + (self.limit - rows) / self.fewest
        else:
            assert self.dur is not None
            need = rows + (self.dur - now) * self.rate
            fits = now + (self.limit - rows) / self.rate
        if need > PROJECTED_MARGIN * self.limit:
            per = "pass" if self.n_pass is not None else "time unit"
            self._refuse(f"about {need:.4g} points at the fewest points per {per} so far", done,
                         now, fits)  # fmt: skip


def _patrol_options(options: Any, more: dict[str, Any]) -> PatrolOptions:
    unknown = sorted(set(more) - _OPTION_KEYWORDS)
    if unknown:
        raise TypeError(f"patrol() got unexpected keyword arguments {unknown}")
    if options is None:
        options = PatrolOptions()
    if not isinstance(options, PatrolOptions):
        raise TypeError(f"options must be a PatrolOptions, got {type(options).__name__}")
    return dataclasses.replace(options, **more) if more else options


def _passes_patrol(
    ws: Workplace,
    planner: Any,
    s: tuple[float, float],
    k: _keys.Key | None,
    span: tuple[int | None, float | None, int],
    tgt: float,
    sp: float,
    m: int,
    progress: Callable[[int, int], object] | None,
    budget: _PointBudget,
) -> tuple[list[np.ndarray], list[PassInfo]]:
    """The pass patrol (``strategy="passes"``): complete coverages one after another, ``span``
    ``(passes, duration, first pass)``."""
    n_pass, dur, first = span
    pieces: list[np.ndarray] = []
    infos: list[PassInfo] = []
    rows = 0
    length = 0.0
    cur = s
    i = 0
    if k is None:
        m = 1  # without a key every draw is the same plan
    graph = surveillance.cell_graph(ws, s)
    last_leave = np.zeros(graph.n)  # idleness starts at 0 (Machado)
    while True:
        pk = None if k is None else _keys.derive(k, "patrol/pass", first + i)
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
        budget.append(rows, len(piece), i, length / sp)
        infos.append(
            PassInfo(
                first_index=max(rows - 1, 0),
                steps=len(p) - 1,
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
        if not stop:
            budget.passed(rows, len(piece), infos[-1].path_length / sp, i, length / sp)
        if progress is not None:
            if dur is None:
                progress(i, n_pass or 0)
            else:
                progress(min(int(1000 * length / sp / dur), 1000), 1000)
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
    return pieces, infos


def priority_grid(ws: Workplace, priority: Any) -> np.ndarray:
    """The per-cell priority of ``priority`` (see :func:`patrol`), float64 ``ws.shape``."""
    shape = ws.shape
    if priority is None:
        return np.ones(shape)
    if isinstance(priority, np.ndarray):
        a = priority
        if a.shape != shape or not np.issubdtype(a.dtype, np.number) or a.dtype == np.bool_:
            raise v.ParameterError(
                f"invalid priority: an array of shape {a.shape} and dtype {a.dtype}; expected a "
                f"float array of shape {shape} (ny, nx), or (place, weight) pairs"
            )
        out = np.array(a, dtype=np.float64)
        bad = ~(np.isfinite(out) & (out >= 0))
        if bad.any():
            iy, ix = np.argwhere(bad)[0]
            raise v.ParameterError(
                f"invalid priority[{iy}, {ix}] = {out[iy, ix]}: expected finite weights >= 0"
            )
        return out
    try:
        items = list(priority)
    except TypeError:
        raise v.ParameterError(
            f"invalid priority of type {type(priority).__name__}: expected None, a float array of "
            f"shape {shape} or (place, weight) pairs"
        ) from None
    out = np.ones(shape)
    ny, nx = shape
    ys, xs = np.mgrid[0:ny, 0:nx]
    centres = np.column_stack([(xs.ravel() + 0.5) * ws.cell, (ys.ravel() + 0.5) * ws.cell])
    centres = ws._from_planning(centres) if len(centres) else centres
    for j, item in enumerate(items):
        if not (isinstance(item, tuple | list) and len(item) == 2):
            raise v.ParameterError(
                f"invalid priority[{j}] = {item!r}: expected a (place, weight) pair"
            )
        place, weight = item
        w = v.real(f"priority[{j}] weight", weight, minimum=0.0)
        pts = np.asarray(place, dtype=np.float64)
        if pts.shape == (2,):
            cells = ws.cell_indices(pts[None, :])
            if cells[0] < 0:
                raise v.ParameterError(
                    f"invalid priority[{j}] place = {tuple(pts)}: not in the workplace"
                )
        elif pts.ndim == 2 and pts.shape[1] == 2 and len(pts) >= 3 and np.isfinite(pts).all():
            cells = np.flatnonzero(_inside(centres, pts))
        else:
            raise v.ParameterError(
                f"invalid priority[{j}] place of shape {pts.shape}: expected a point (x, y) or a "
                "polygon of >= 3 finite vertices"
            )
        out.reshape(-1)[cells] = w
    return out


def _inside(q: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Whether each point of ``q`` lies inside the polygon ``poly`` (even-odd rule)."""
    x, y = q[:, 0][:, None], q[:, 1][:, None]
    a, b = poly, np.roll(poly, -1, axis=0)
    crosses = (a[:, 1] > y) != (b[:, 1] > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return np.asarray((crosses & (x < xc)).sum(axis=1) % 2 == 1)


def pass_time(ws: Workplace, start: tuple[float, float], speed: float) -> float:
    """The ages strategy's time unit T: one cell size per place at ``speed`` (about a sweep's
    pass; the due times are multiples of it)."""
    return float(np.count_nonzero(surveillance.places_mask(ws, start))) * ws.cell / speed


def _ages_patrol(
    ws: Workplace,
    planner: Any,
    s: tuple[float, float],
    k: _keys.Key | None,
    span: tuple[int | None, float | None],
    surprise: float,
    prio: np.ndarray,
    sp: float,
    progress: Callable[[int, int], object] | None,
    budget: _PointBudget,
) -> tuple[list[np.ndarray], list[PassInfo]]:
    """The ages patrol (see the module documentation): stretches of the greedy planner scored by
    age × priority, until ``span`` = ``(rounds, duration)`` (one of them None)."""
    from .planner import run_sections

    n_pass, dur = span

    # Places of priority 0 (outside a region) are never due: they are not places of this patrol.
    places = surveillance.places_mask(ws, s).reshape(-1) & (prio.reshape(-1) > 0)
    n_places = int(np.count_nonzero(places))
    T = n_places * ws.cell / sp  # pass_time over this patrol's places
    due = (DUE_AT_0 + (DUE_AT_1 - DUE_AT_0) * surprise) * T
    band = (BAND_AT_0 + (BAND_AT_1 - BAND_AT_0) * surprise) * T
    prio = prio.reshape(-1) * places
    # Priorities: a counted age and a weight (1 ** x is 1: priority 1 is the plain patrol).
    urge = prio**PRIORITY_DUE
    lift = prio**PRIORITY_POWER
    cands = planner.candidate_set(ws) if k is None else planner.keyed_candidate_set(
        ws, _keys.derive(k, "patrol/candidates"))  # fmt: skip
    greedy = planner._greedy()
    options = planner._options(1.0, 64, STRETCH)
    top = 1 + round(surprise * TOP)
    # Every place starts due (as if visited one due time before the start); the measures count
    # idleness from 0 (Machado).
    last = np.full(ws.n_cells, -due)
    seen = np.zeros(ws.n_cells, dtype=bool)
    pieces: list[np.ndarray] = [np.array([s], dtype=np.float64)]
    infos: list[PassInfo] = []
    rows, round_start, round_len, round_transit = 1, 0, 0.0, 0.0
    now, cur, j = 0.0, s, 0
    first = ws.cell_indices(np.array([s]))[0]
    last[first], seen[first] = 0.0, True
    while True:
        age = (now - last) * urge
        # Only the oldest band counts: the places due whose age is within BAND of the oldest.
        floor = max(due, float(age[places].max()) - band)
        w = np.where(places & (age >= floor), lift * (age / T) ** POWER, 0.0)
        if np.count_nonzero(w) < OLDEST_SHARE * n_places:
            # Nothing (or little) is due: only the oldest count, so the approach heads for them.
            cut = np.quantile(age[places], 1 - OLDEST_SHARE)
            w = np.where(places & (age >= cut) & (age > 0), lift * age / T, 0.0)
        choice = None
        if k is not None and surprise > 0:
            seed = int.from_bytes(_keys.stream(k, "patrol/stretch", j, 8), "little")
            choice = (seed, top, surprise * TEMPERATURE)
        plan = run_sections(ws, planner._robot, cur, cands, options, greedy, None,
                            np.ascontiguousarray(w), choice)  # fmt: skip
        if len(plan.path) < 2:
            # The counted places were all under the robot: every place counts by its age.
            w = np.where(places & (age > 0), age / T + 1e-12, 0.0)
            plan = run_sections(ws, planner._robot, cur, cands, options, greedy, None, w, choice)
        p = np.asarray(plan.path, dtype=np.float64)
        j += 1
        if len(p) < 2:
            raise v.ParameterError(
                f"invalid planner: stretch {j - 1} of the patrol has no motion from {cur}"
            )
        cl = cumulative_length(p)
        stop = dur is not None and now + cl[-1] / sp >= dur
        if stop:
            want = (dur - now) * sp  # type: ignore[operator]
            i = max(int(np.searchsorted(cl, want, side="left")), 1)
            a, b = cl[i - 1], cl[i]
            f = 0.0 if b == a else (want - a) / (b - a)
            p = np.vstack([p[:i], p[i - 1] + f * (p[i] - p[i - 1])])
            cl = cumulative_length(p)
        budget.append(rows, len(p) - 1, len(infos), now)
        times = now + cl / sp
        cells = ws.cell_indices(p)
        ok = cells >= 0
        last[cells[ok]] = times[ok]  # in time order: the latest visit wins
        seen[cells[ok]] = True
        pieces.append(p[1:])
        rows += len(p) - 1
        round_len += float(cl[-1])
        round_transit += float(getattr(plan, "transit_length", 0.0))
        now = float(times[-1])
        cur = (float(p[-1, 0]), float(p[-1, 1]))
        done_round = bool(seen[places].all())
        if done_round or stop:
            infos.append(PassInfo(
                first_index=round_start, steps=rows - 1 - round_start,
                coverage=float(np.count_nonzero(seen & places)) / n_places,
                status="reached" if done_round else "not reached",
                reason="every place visited" if done_round else "duration reached",
                path_length=round_len, transit_length=round_transit,
            ))  # fmt: skip
            if not stop:
                budget.passed(rows, rows - 1 - round_start, round_len / sp, len(infos), now)
            round_start, round_len, round_transit = rows - 1, 0.0, 0.0
            seen[:] = False
            if progress is not None and dur is None:
                progress(len(infos), n_pass or 0)
        if progress is not None and dur is not None:
            progress(min(int(1000 * now / dur), 1000), 1000)
        if stop or (n_pass is not None and len(infos) >= n_pass):
            break
        if len(infos) >= MAX_PASSES:
            raise v.LimitError(
                f"duration = {dur} needs more than {MAX_PASSES} rounds; patrol in pieces"
            )
    return pieces, infos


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
