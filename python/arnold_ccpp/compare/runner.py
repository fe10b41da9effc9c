"""Runs every planner on the mission and from the random starts (the planners are listed in the
package's docstring), and checks the greedy planner's targets on the rows: the rectangle's
(docs/conventions.md#comparison) or, on a map workplace, the map's (docs/compare-on-maps.md)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from .. import _validate as v
from .._version import __version__
from ..baselines import (
    DEFAULT_MAX_ITERATIONS,
    boustrophedon_transit_length,
    random_walk,
    until_target,
)
from ..candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    build_candidates,
    start_grid,
)
from ..maps import MapWorkplace, default_start
from ..metrics import DEFAULT_HORIZON, DEFAULT_SPACING, Metrics, generator_lyapunov, measure
from ..mirror import mirror_mapping
from ..planner import greedy_options as check_greedy_options
from ..planner import plan_coverage
from ..robot import ChaoticRobot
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
            cols = {x: row(x)["collisions"] for x in PLANNERS}
            total = sum(cols.values())
            hit = [x for x in PLANNERS if cols[x]]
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


class _Made(NamedTuple):
    """One planner's run before it is measured."""

    path: np.ndarray
    lyapunov: float | None
    transit_length: float | None
    reason: str
    """A plan's reason; a baseline's reason if it does not reach the target."""
    status: str | None = None
    """A plan's status; None: from the coverage."""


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


def _le(value: float | None, limit: float) -> bool:
    return value is not None and value <= limit


def _ratio(a: float | None, b: float | None) -> float | None:
    """``a / b``, or None if either is missing or infinite (not reached)."""
    if a is None or b is None or math.isinf(a) or math.isinf(b) or b <= 0:
        return None
    return a / b


def _fmt_m(length: float | None) -> str:
    return "not reached" if length is None or math.isinf(length) else f"{length:.0f} m"


def compare(
    ws: Workplace | None = None,
    robot: ChaoticRobot | None = None,
    start: tuple[float, float] | None = None,
    target: float | None = None,
    *,
    n_random: int = 20,
    seed: int = 2019,
    spacing: float | None = None,
    horizon: float = DEFAULT_HORIZON,
    nearest_grid: tuple[float, float, float] = (0.0, 10.0, 0.1),
    greedy_grid: tuple[float, float, float] = (0.0, 10.0, 0.1),
    greedy_headings: tuple[str, ...] = GREEDY_HEADINGS,
    greedy_options: dict[str, Any] | None = None,
    max_iterations: int | None = None,
    baseline_iterations: int = DEFAULT_MAX_ITERATIONS,
    turn: float = 1.0,
    threads: int | None = None,
    progress: Callable[[str], object] | None = None,
) -> Comparison:
    """Runs every planner on the mission and from ``n_random`` random starts (see the module
    documentation). The nearest planner uses the paper's candidate set (Algorithm 1 on
    ``nearest_grid``, horizons 800–1900, threshold 0.40, ``robot``'s heading); the greedy planner
    :func:`arnold_ccpp.greedy_candidates` on ``greedy_grid`` with ``greedy_headings``.
    ``max_iterations`` caps the two candidate planners (default 20,000), ``baseline_iterations``
    the others. Defaults: ``start`` (10, 10), ``target`` 0.90, ``spacing`` 0.25.

    On a map workplace: ``start`` defaults to :meth:`~arnold_ccpp.maps.MapWorkplace.suggest_start`,
    ``target`` to :data:`MAP_TARGET` of the reachable free cells, ``spacing`` to a quarter of a
    cell; the random starts are clear pixel centres (each with reachable cells; coverage counts
    those reachable from it); the nearest planner takes the greedy's set (as
    :func:`~arnold_ccpp.plan_coverage` does on a map: the paper's long horizons do not fit between
    obstacles) and ``max_iterations`` defaults to the planner's for the workplace.
    """
    ws = Workplace() if ws is None else ws
    robot = ChaoticRobot() if robot is None else robot
    on_map = isinstance(ws, MapWorkplace)
    mission_start = ws.check_inside("start", default_start(ws) if start is None else start)
    tgt = v.fraction("target", (MAP_TARGET if on_map else 0.90) if target is None else target)
    n_random = v.integer("n_random", n_random, minimum=1)
    seed = v.integer("seed", seed)
    d = (DEFAULT_SPACING * ws.cell if on_map else DEFAULT_SPACING) if spacing is None else spacing
    spacing = v.real("spacing", d, positive=True)
    horizon = v.real("horizon", horizon, positive=True)
    if max_iterations is None and not on_map:
        max_iterations = 20_000
    opts = check_greedy_options(dict(greedy_options or {}))
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    say(f"candidates: greedy (headings {', '.join(greedy_headings)})")
    greedy_set = build_candidates(
        ws, robot, start_grid(*greedy_grid), GREEDY_HORIZONS, 0.0, threads=threads,
        headings=greedy_headings,
    )  # fmt: skip
    if on_map:
        near_set = greedy_set
    else:
        say("candidates: the paper's set (nearest)")
        near_set = build_candidates(
            ws, robot, start_grid(*nearest_grid), PAPER_HORIZONS, PAPER_THRESHOLD,
            threads=threads,
        )  # fmt: skip
    t_cands = time.perf_counter() - t0
    lle_cache: dict[tuple[float, float, float], float] = {}

    def lle(starts: Any, weights: Any = None) -> float:
        return generator_lyapunov(robot, starts, weights, cache=lle_cache)

    capped = f"max_iterations exhausted ({baseline_iterations})"

    def planned(s: tuple[float, float], cands: Any, **kw: Any) -> _Made:
        p = plan_coverage(ws, robot, s, tgt, cands, max_iterations=max_iterations, **kw)
        exponent = lle([x.start for x in p.sections], [x.used for x in p.sections])
        return _Made(p.path, exponent, p.transit_length, p.reason, p.status)

    def mirrored(s: tuple[float, float], mode: str) -> _Made:
        run = mirror_mapping(ws, robot, s, baseline_iterations, mode)  # type: ignore[arg-type]
        return _Made(until_target(ws, run.path, tgt), lle([s]), 0.0, capped)

    def swept(s: tuple[float, float]) -> _Made:
        path, transit = boustrophedon_transit_length(
            ws, s, speed=robot.speed, step=robot.step, target=tgt
        )
        return _Made(path, 0.0, transit, "the sweep ended")

    def paths(s: tuple[float, float], i: int) -> dict[str, Callable[[], _Made]]:
        """Each planner's run from ``s``: its path, the largest Lyapunov exponent of its
        generator, its transit length and why it stopped."""
        return {
            GREEDY: lambda: planned(s, greedy_set, selection="greedy", **opts),
            NEAREST: lambda: planned(s, near_set),
            MIRROR_POSITION: lambda: mirrored(s, "position"),
            MIRROR_FOLD: lambda: mirrored(s, "fold"),
            RANDOM_WALK: lambda: _Made(
                random_walk(
                    ws,
                    s,
                    speed=robot.speed,
                    step=robot.step,
                    turn=turn,
                    seed=seed + i,
                    target=tgt,
                    max_iterations=baseline_iterations,
                ),
                None,
                0.0,
                capped,
            ),  # fmt: skip
            BOUSTROPHEDON: lambda: swept(s),
        }

    def run(s: tuple[float, float], i: int) -> list[Run]:
        out = []
        for name, make in paths(s, i).items():
            t = time.perf_counter()
            made = make()
            secs = time.perf_counter() - t
            m = measure(ws, made.path, planner=name, target=tgt, lyapunov=made.lyapunov,
                        spacing=spacing, horizon=horizon,
                        transit_length=made.transit_length)  # fmt: skip
            status = made.status or ("reached" if m.reached else "not reached")
            reason = "target reached" if status == "reached" and not made.status else made.reason
            out.append(Run(name, s, made.path, m, secs, status, reason))
        return out

    say("mission")
    mission = run(mission_start, 0)
    if isinstance(ws, MapWorkplace):
        starts = map_starts(ws, n_random, seed)
        n_random = len(starts)
    else:
        rng = np.random.default_rng(seed)
        starts = rng.uniform([0.0, 0.0], [ws.width, ws.height], size=(n_random, 2))
    random_runs: list[Run] = []
    for i, s in enumerate(starts):
        say(f"random start {i + 1}/{n_random}")
        random_runs += run((float(s[0]), float(s[1])), i + 1)
    return Comparison(
        mission=tuple(mission),
        random_starts=v.frozen_array(starts),
        random=tuple(random_runs),
        parameters={
            "package": "arnold-ccpp",
            "version": __version__,
            "workplace": ws.params(),
            "robot": robot.params(),
            "start": list(mission_start),
            **(
                {"reachable_cells": ws.reachability(mission_start).n_reachable}
                if isinstance(ws, MapWorkplace)
                else {}
            ),
            "target": tgt,
            "n_random": n_random,
            "seed": seed,
            "spacing": spacing,
            "horizon": horizon,
            "nearest_candidates": (
                {**near_set.params(), "grid": list(greedy_grid), "note": "the greedy's set (map)"}
                if on_map
                else {**near_set.params(), "grid": list(nearest_grid)}
            ),
            "greedy_candidates": {**greedy_set.params(), "grid": list(greedy_grid)},
            "greedy_options": opts,
            "max_iterations": max_iterations,
            "baseline_iterations": baseline_iterations,
            "random_walk_turn": turn,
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
                    for p in PLANNERS
                },
            },  # fmt: skip
        },
    )
