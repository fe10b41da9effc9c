"""Runs every planner on the mission and from the random starts (the planners are listed in the
package's docstring), and checks the greedy planner's targets on the rows: the rectangle's
(docs/conventions.md#comparison) or, on a map workplace, the map's (docs/compare-on-maps.md)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from .._version import __version__
from ..baselines import (
    DEFAULT_MAX_ITERATIONS,
)
from ..candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    CandidateSet,
    build_candidates,
    start_grid,
)
from ..flows import Arnold
from ..maps import MapWorkplace
from ..metrics import DEFAULT_HORIZON, DEFAULT_SPACING, Metrics
from ..planner import greedy_options as check_greedy_options
from ..planners import Greedy, Mirror, Nearest, RandomWalk, Sweep
from ..robot import ChaoticRobot
from ..study.starts import map_starts as map_starts  # re-exported by compare
from ..study.starts import random_starts
from ..workplace import Workplace

GREEDY = "greedy"
NEAREST = "nearest"
MIRROR_POSITION = "mirror (position)"
MIRROR_FOLD = "mirror (fold)"
RANDOM_WALK = "random walk"
BOUSTROPHEDON = "boustrophedon"
PLANNERS = (GREEDY, NEAREST, MIRROR_POSITION, MIRROR_FOLD, RANDOM_WALK, BOUSTROPHEDON)

#: Targets the greedy planner is held to against the baselines.
MAX_LENGTH = 500.0
MAX_ITERATIONS = 1500
#: Greedy's hit rate may exceed the nearest planner's by at most this much.
HIT_RATE_SLACK = 0.05
#: "Far below the boustrophedon's": at least this much lower (percentage points / 100).
HIT_RATE_BELOW_SWEEP = 0.25

#: Defaults and targets on a map workplace: the target coverage (of the reachable free cells),
#: the greedy's length to it at most this many times the sweep's, and each of the adversary's
#: hit rates at most this fraction of the sweep's.
MAP_TARGET = 0.99
MAP_LENGTH_RATIO = 1.5
MAP_HIT_RATE_RATIO = 0.6


@dataclass(frozen=True)
class Run:
    """One planner's path from one start and its metrics."""

    planner: str
    start: tuple[float, float]
    path: np.ndarray
    metrics: Metrics
    seconds: float
    status: str = "reached"
    """``"reached"`` or ``"not reached"`` (the target coverage)."""
    reason: str = "target reached"
    """Why the run stopped (a plan's reason; a baseline's cap or end)."""

    def row(self) -> dict[str, Any]:
        """The metrics' row with the status and reason."""
        return {**self.metrics.row(), "status": self.status, "reason": self.reason}


@dataclass(frozen=True)
class Comparison:
    """The runs on the mission and from the random starts, with every parameter."""

    mission: tuple[Run, ...]
    random_starts: np.ndarray
    random: tuple[Run, ...]
    parameters: dict[str, Any]

    @property
    def on_map(self) -> bool:
        """Whether the workplace is a map (obstacles, coverage of the reachable free cells)."""
        return bool(self.parameters["workplace"].get("kind") == "map")

    @property
    def names(self) -> tuple[str, ...]:
        """The planners' names, in the order they ran."""
        return tuple(r.planner for r in self.mission)

    def mission_row(self, planner: str) -> dict[str, Any]:
        return next(r.row() for r in self.mission if r.planner == planner)

    def median_row(self, planner: str) -> dict[str, Any]:
        """Medians over the random starts; a start that never reaches the target counts as
        infinitely long (so the median is ``inf`` once half of them fail)."""
        ms = [r.metrics for r in self.random if r.planner == planner]

        def med(values: list[float | None]) -> float:
            return float(np.median([math.inf if x is None else x for x in values]))

        row: dict[str, Any] = {"planner": planner, "runs": len(ms)}
        row["reached"] = sum(m.reached for m in ms)
        for key in ("coverage", "iterations_to_target", "length_to_target", "revisits",
                    "evenness_cv", "transition_entropy", "hit_rate_velocity", "hit_rate_markov",
                    "hit_rate"):  # fmt: skip
            row[key] = med([m.row()[key] for m in ms])
        for key in ("lyapunov", "transit_share", "turns", "turning"):
            values = [m.row()[key] for m in ms]
            row[key] = None if None in values or not values else med(values)
        # Collisions are summed over the runs: every one of them must be 0.
        cols = [m.collisions for m in ms]
        row["collisions"] = None if None in cols else sum(cols)  # type: ignore[arg-type]
        return row

    def targets(self) -> list[dict[str, Any]]:
        """The greedy planner's targets, mission and medians: the rectangle's
        (docs/conventions.md#comparison) or, on a map, :meth:`map_targets`."""
        if self.on_map:
            return self.map_targets()
        if not {GREEDY, NEAREST, BOUSTROPHEDON} <= set(self.names):
            return []  # the targets compare the greedy with the nearest rule and the sweep
        out = []
        for scope, row in (("mission", self.mission_row), ("median", self.median_row)):
            g, n, b = row(GREEDY), row(NEAREST), row(BOUSTROPHEDON)
            checks = [
                (f"greedy length to target <= {MAX_LENGTH:g}", g["length_to_target"],
                 _le(g["length_to_target"], MAX_LENGTH)),
                (f"greedy iterations to target <= {MAX_ITERATIONS}", g["iterations_to_target"],
                 _le(g["iterations_to_target"], MAX_ITERATIONS)),
                (f"greedy hit rate <= nearest's + {HIT_RATE_SLACK:.0%} (nearest: "
                 f"{n['hit_rate']:.1%})", g["hit_rate"],
                 g["hit_rate"] <= n["hit_rate"] + HIT_RATE_SLACK),
                (f"greedy hit rate <= boustrophedon's - {HIT_RATE_BELOW_SWEEP:.0%} "
                 f"(boustrophedon: {b['hit_rate']:.1%})", g["hit_rate"],
                 g["hit_rate"] <= b["hit_rate"] - HIT_RATE_BELOW_SWEEP),
            ]  # fmt: skip
            out += [{"scope": scope, "target": t, "value": val, "met": bool(ok)}
                    for t, val, ok in checks]  # fmt: skip
        return out

    def map_targets(self) -> list[dict[str, Any]]:
        """On a map: the greedy reaches the target coverage (mission; every random start), no
        planner's path collides (mission; summed over the random starts), the greedy's length to
        the target is at most :data:`MAP_LENGTH_RATIO` × the sweep's and each of the adversary's
        hit rates at most :data:`MAP_HIT_RATE_RATIO` × the sweep's (mission; the medians). Each
        target's ``shown`` is its value as the report prints it."""
        tgt = self.parameters["target"]
        if not {GREEDY, BOUSTROPHEDON} <= set(self.names):
            return []  # the targets compare the greedy with the sweep
        out = []
        for scope, row in (("mission", self.mission_row), ("median", self.median_row)):
            g, b = row(GREEDY), row(BOUSTROPHEDON)
            if scope == "mission":
                reach = (f"greedy reaches {tgt:.0%}", g["coverage"], bool(g["reached"]),
                         f"{g['coverage']:.2%} ({g['status']}: {g['reason']})")  # fmt: skip
            else:
                n = self.parameters["n_random"]
                reach = (f"greedy reaches {tgt:.0%} from every random start", g["reached"],
                         g["reached"] == n, f"{g['reached']} of {n}")  # fmt: skip
            cols = {x: row(x)["collisions"] or 0 for x in self.names}
            total = sum(cols.values())
            hit = [x for x in self.names if cols[x]]
            ratio = _ratio(g["length_to_target"], b["length_to_target"])
            checks = [
                reach,
                ("0 collisions, every planner" + (" (all runs)" if scope == "median" else ""),
                 total, total == 0,
                 str(total) + (f" ({', '.join(f'{x}: {cols[x]}' for x in hit)})" if hit else "")),
                (f"greedy length to {tgt:.0%} <= {MAP_LENGTH_RATIO:g} × boustrophedon's "
                 f"(boustrophedon: {_fmt_m(b['length_to_target'])})", ratio,
                 _le(ratio, MAP_LENGTH_RATIO), "not reached" if ratio is None else f"{ratio:.2f} ×"),
            ]  # fmt: skip
            for key, name in (("hit_rate_velocity", "constant velocity"),
                              ("hit_rate_markov", "Markov")):  # fmt: skip
                checks.append(
                    (f"greedy hit rate ({name}) <= {MAP_HIT_RATE_RATIO:g} × boustrophedon's "
                     f"(boustrophedon: {b[key]:.1%})", g[key],
                     g[key] <= MAP_HIT_RATE_RATIO * b[key], f"{g[key]:.1%}")
                )  # fmt: skip
            out += [{"scope": scope, "target": t, "value": val, "met": bool(ok), "shown": shown}
                    for t, val, ok, shown in checks]  # fmt: skip
        return out


def _le(value: float | None, limit: float) -> bool:
    return value is not None and value <= limit


def _ratio(a: float | None, b: float | None) -> float | None:
    """``a / b``, or None if either is missing or infinite (not reached)."""
    if a is None or b is None or math.isinf(a) or math.isinf(b) or b <= 0:
        return None
    return a / b


def _fmt_m(length: float | None) -> str:
    return "not reached" if length is None or math.isinf(length) else f"{length:.0f} m"


def paper_set(
    ws: Workplace,
    robot: ChaoticRobot,
    grid: tuple[float, float, float] = (0.0, 10.0, 0.1),
    threads: int | None = None,
    progress: Callable[[str], object] | None = None,
) -> CandidateSet:
    """The paper's candidate set for the nearest planner: its horizons and 40 % threshold over
    the raw start ``grid``. A robot over another flow may reach 40 % from no start of the grid;
    the set is then searched on the same starts and horizons at threshold 0 (the plan's planner
    parameters show the set's threshold) and ``progress`` is told so."""
    c = build_candidates(ws, robot, start_grid(*grid), PAPER_HORIZONS, PAPER_THRESHOLD,
                         threads=threads)  # fmt: skip
    if len(c):
        return c
    if progress is not None:
        progress(f"no start of the paper's grid reaches its threshold {PAPER_THRESHOLD:.0%} "
                 "with this robot: the nearest planner's set is searched at threshold 0")  # fmt: skip
    return build_candidates(ws, robot, start_grid(*grid), PAPER_HORIZONS, 0.0, threads=threads)


def default_planners(
    ws: Workplace,
    robot: ChaoticRobot | None = None,
    *,
    greedy_options: dict[str, Any] | None = None,
    candidates: dict[str, CandidateSet] | None = None,
    max_iterations: int | None = None,
    baseline_iterations: int = DEFAULT_MAX_ITERATIONS,
    turn: float = 1.0,
    seed: int = 2019,
    threads: int | None = None,
) -> list[Any]:
    """The six planners of the comparison, in :data:`PLANNERS` order: :class:`~arnold_ccpp.Greedy`
    (with ``greedy_options``), :class:`~arnold_ccpp.Nearest` on the paper's candidate set (on a
    map the greedy's set: the paper's long horizons do not fit between obstacles), mirror mapping
    in both modes, a random walk at the robot's speed (``turn``; seed ``seed``, plus the run's
    index) and the sweep. ``candidates`` may give the ``"greedy"`` and ``"nearest"`` sets.
    ``max_iterations`` caps the two candidate planners (default 20,000 on a rectangle, the
    planner's default on a map), ``baseline_iterations`` the others."""
    robot = ChaoticRobot() if robot is None else robot
    on_map = isinstance(ws, MapWorkplace)
    if max_iterations is None and not on_map:
        max_iterations = 20_000
    opts = check_greedy_options(dict(greedy_options or {}))
    sets = dict(candidates or {})
    near: Any = sets.get("nearest", "auto" if on_map else "paper")
    if near == "paper" and not isinstance(robot.flow, Arnold):
        near = paper_set(ws, robot, threads=threads)  # another flow may need threshold 0
    return [
        Greedy(robot, candidates=sets.get("greedy", "auto"), max_iterations=max_iterations,
               threads=threads, **opts),
        Nearest(robot, candidates=near, max_iterations=max_iterations, threads=threads),
        Mirror(robot, mode="position", max_iterations=baseline_iterations),
        Mirror(robot, mode="fold", max_iterations=baseline_iterations),
        RandomWalk(speed=robot.speed, step=robot.step, turn=turn, seed=seed,
                   max_iterations=baseline_iterations),
        Sweep(speed=robot.speed, step=robot.step),
    ]  # fmt: skip


class _Described:
    """A planner without ``params()`` (or ``name``), as a study takes it: named, with its name
    as its parameters."""

    def __init__(self, planner: Any, name: str) -> None:
        self.planner, self.name = planner, name

    def params(self) -> dict[str, Any]:
        return {"name": self.name}

    def plan(self, ws: Workplace, **kw: Any) -> Any:
        return self.planner.plan(ws, **kw)

    def __getattr__(self, attr: str) -> Any:  # for_run, generator_lyapunov, uses_key, ...
        if attr == "planner":
            raise AttributeError(attr)
        return getattr(self.planner, attr)


def _run_study(
    ws: Workplace,
    planners: Sequence[Any],
    names: Sequence[str],
    mission_start: tuple[float, float],
    pts: np.ndarray,
    target: float,
    spacing: float,
    horizon: float,
    say: Callable[[str], object],
) -> tuple[list[Run], list[Run]]:
    """The runs of every planner on the mission (start 0) and from each random start, as a
    small study run in this process (its tasks, rows and metrics; a planner's exception
    propagates)."""
    from ..study import METRICS, Study
    from ..study.study import measured

    study = Study(
        {"workplace": ws},
        {n: p if hasattr(p, "params") and hasattr(p, "name") else _Described(p, n)
         for p, n in zip(planners, names, strict=True)},
        starts=[mission_start, *(tuple(map(float, s)) for s in pts)],
        targets=[target], metrics=(*METRICS, "lyapunov"),
        # compare takes no limits of a study: its runs are what it was asked for, as before
        options={"spacing": spacing, "horizon": horizon,
                 "max_tasks": max(1, (len(pts) + 1) * len(planners))},
    )  # fmt: skip
    mission: list[Run] = []
    random_runs: list[Run] = []
    tasks = study.tasks(unique=False)
    at = -1
    for task, row, plan, m in measured(tasks, errors="raise"):
        i = task.start_index
        if i != at:
            at = i
            say("mission" if i == 0 else f"random start {i}/{len(pts)}")
        run = Run(task.planner_name, task.start, plan.path, m, row["seconds"], plan.status,
                  plan.reason)  # fmt: skip
        (mission if i == 0 else random_runs).append(run)
    return mission, random_runs


def compare_planners(
    ws: Workplace | None = None,
    planners: Sequence[Any] | None = None,
    *,
    start: tuple[float, float] | None = None,
    target: float | None = None,
    starts: int | Any = 20,
    seed: int = 2019,
    spacing: float | None = None,
    horizon: float = DEFAULT_HORIZON,
    progress: Callable[[str], object] | None = None,
) -> Comparison:
    """Runs every planner on the mission and from the random starts, and measures each path the
    same way (:func:`~arnold_ccpp.measure`; see the package's documentation).

    ``planners``: any objects with ``name``, ``params()`` and ``plan(ws, start, target)`` returning
    a :class:`~arnold_ccpp.Plan` (default :func:`default_planners` of ``ws``). ``starts``: a
    count of random starts (uniform in a rectangle, clear pixel centres with reachable cells on a
    map, from ``seed``) or explicit points ``(n, 2)``. Defaults: ``start`` the workplace's
    default start, ``target`` 0.90 (0.99 of the reachable free cells on a map), ``spacing`` 0.25
    (a quarter of a cell on a map).
    """
    ws = Workplace() if ws is None else ws
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    on_map = isinstance(ws, MapWorkplace)
    planners = default_planners(ws) if planners is None else list(planners)
    if not planners:
        raise v.ParameterError("invalid planners = []: expected at least one planner")
    for p in planners:
        if not callable(getattr(p, "plan", None)):
            raise TypeError(f"planners[] must have a plan(ws, start, target) method, got {p!r}")
    names = [str(getattr(p, "name", type(p).__name__)) for p in planners]
    if len(set(names)) != len(names):
        raise v.ParameterError(f"invalid planners: names {names} repeat; expected distinct names")
    mission_start = ws.check_inside("start", ws.default_start() if start is None else start)
    tgt = v.fraction("target", (MAP_TARGET if on_map else 0.90) if target is None else target)
    seed = v.integer("seed", seed)
    d = (DEFAULT_SPACING * ws.cell if on_map else DEFAULT_SPACING) if spacing is None else spacing
    spacing = v.real("spacing", d, positive=True)
    horizon = v.real("horizon", horizon, positive=True)
    if isinstance(starts, int | np.integer) and not isinstance(starts, bool):
        pts = random_starts(ws, v.integer("starts", starts, minimum=1), seed)
    else:
        pts = v.points("starts", starts)
        for i, s in enumerate(pts):
            ws.check_inside(f"starts[{i}]", tuple(s))
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    for p, name in zip(planners, names, strict=True):  # candidate sets first, timed apart
        if hasattr(p, "candidate_set"):
            say(f"candidates: {name}")
            p.candidate_set(ws)
    t_cands = time.perf_counter() - t0
    mission, random_runs = _run_study(ws, planners, names, mission_start, pts, tgt,
                                      spacing, horizon, say)  # fmt: skip
    return Comparison(
        mission=tuple(mission),
        random_starts=v.frozen_array(np.array(pts, dtype=np.float64).reshape(-1, 2)),
        random=tuple(random_runs),
        parameters={
            "package": "arnold-ccpp",
            "version": __version__,
            "workplace": ws.params(),
            "start": list(mission_start),
            **(
                {"reachable_cells": ws.reachability(mission_start).n_reachable}
                if isinstance(ws, MapWorkplace)
                else {}
            ),
            "target": tgt,
            "n_random": len(pts),
            "seed": seed,
            "spacing": spacing,
            "horizon": horizon,
            "planners": [
                p.params() if hasattr(p, "params") else {"name": n}
                for p, n in zip(planners, names, strict=True)
            ],  # fmt: skip
            "lyapunov": {
                "time": 300.0,
                "transient": 30.0,
                "note": "largest exponent per unit "
                "time, mean over the flow states that generated the path",
            },
            "timing_s": {
                "candidates": round(t_cands, 3),
                "total": round(time.perf_counter() - t0, 3),
                **{
                    p: round(sum(r.seconds for r in (*mission, *random_runs) if r.planner == p), 3)
                    for p in names
                },
            },  # fmt: skip
        },
    )


#: The options of :func:`compare`, beyond those of :func:`compare_planners`.
_COMPARE_OPTIONS = ("n_random", "nearest_grid", "greedy_grid", "greedy_headings",
                    "greedy_options", "max_iterations", "baseline_iterations", "turn", "threads")  # fmt: skip


def compare(
    ws: Workplace | None = None,
    robot: ChaoticRobot | None = None,
    start: tuple[float, float] | None = None,
    target: float | None = None,
    **options: Any,
) -> Comparison:
    """:func:`compare_planners` with :func:`default_planners` built from options, as the command
    line's ``compare`` runs it: ``n_random`` random starts (default 20), ``seed`` (2019),
    ``spacing``, ``horizon``, ``progress`` as there; ``nearest_grid`` and ``greedy_grid`` the
    raw start grids of the paper's set and the greedy's (default ``(0, 10, 0.1)``, the paper's),
    ``greedy_headings`` (default z, x), ``greedy_options``, ``max_iterations``,
    ``baseline_iterations``, ``turn`` and ``threads`` as in :func:`default_planners`."""
    passed = ("seed", "spacing", "horizon", "progress")
    unknown = sorted(set(options) - set(_COMPARE_OPTIONS) - set(passed))
    if unknown:
        raise TypeError(
            f"compare() got unknown options {unknown}; expected any of "
            f"{sorted((*_COMPARE_OPTIONS, *passed))}"
        )
    ws = Workplace() if ws is None else ws
    robot = ChaoticRobot() if robot is None else robot
    o = dict(options)
    n_random = v.integer("n_random", o.pop("n_random", 20), minimum=1)
    if target is not None:
        v.fraction("target", target)
    opts = check_greedy_options(dict(o.pop("greedy_options", None) or {}))
    threads = o.pop("threads", None)
    greedy_set = build_candidates(
        ws, robot, start_grid(*o.pop("greedy_grid", (0.0, 10.0, 0.1))), GREEDY_HORIZONS, 0.0,
        threads=threads, headings=o.pop("greedy_headings", GREEDY_HEADINGS),
    )  # fmt: skip
    near_grid = o.pop("nearest_grid", (0.0, 10.0, 0.1))
    if isinstance(ws, MapWorkplace):
        near_set = greedy_set
    else:
        near_set = paper_set(ws, robot, near_grid, threads, o.get("progress"))
    planners = default_planners(
        ws, robot, greedy_options=opts, candidates={"greedy": greedy_set, "nearest": near_set},
        max_iterations=o.pop("max_iterations", None),
        baseline_iterations=o.pop("baseline_iterations", DEFAULT_MAX_ITERATIONS),
        turn=o.pop("turn", 1.0), seed=o.get("seed", 2019), threads=threads,
    )  # fmt: skip
    return compare_planners(ws, planners, start=start, target=target, starts=n_random, **o)
