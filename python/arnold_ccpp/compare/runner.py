"""Runs every planner on the mission and from the random starts (the planners are listed in the
package's docstring), and checks the greedy planner's targets on the rows."""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from .._version import __version__
from ..baselines import DEFAULT_MAX_ITERATIONS, boustrophedon, random_walk, until_target
from ..candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    build_candidates,
    start_grid,
)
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


@dataclass(frozen=True)
class Run:
    """One planner's path from one start and its metrics."""

    planner: str
    start: tuple[float, float]
    path: np.ndarray
    metrics: Metrics
    seconds: float


@dataclass(frozen=True)
class Comparison:
    """The runs on the mission and from the random starts, with every parameter."""

    mission: tuple[Run, ...]
    random_starts: np.ndarray
    random: tuple[Run, ...]
    parameters: dict[str, Any]

    def mission_row(self, planner: str) -> dict[str, Any]:
        return next(r.metrics.row() for r in self.mission if r.planner == planner)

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
        lles = [m.lyapunov for m in ms]
        row["lyapunov"] = None if None in lles or not lles else med(lles)
        return row

    def targets(self) -> list[dict[str, Any]]:
        """The greedy planner's targets (docs/conventions.md#comparison), mission and medians."""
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


def _le(value: float | None, limit: float) -> bool:
    return value is not None and value <= limit


def compare(
    ws: Workplace | None = None,
    robot: ChaoticRobot | None = None,
    start: tuple[float, float] = (10.0, 10.0),
    target: float = 0.90,
    *,
    n_random: int = 20,
    seed: int = 2019,
    spacing: float = DEFAULT_SPACING,
    horizon: float = DEFAULT_HORIZON,
    nearest_grid: tuple[float, float, float] = (0.0, 10.0, 0.1),
    greedy_grid: tuple[float, float, float] = (0.0, 10.0, 0.1),
    greedy_headings: tuple[str, ...] = GREEDY_HEADINGS,
    greedy_options: dict[str, Any] | None = None,
    max_iterations: int = 20_000,
    baseline_iterations: int = DEFAULT_MAX_ITERATIONS,
    turn: float = 1.0,
    threads: int | None = None,
    progress: Callable[[str], object] | None = None,
) -> Comparison:
    """Runs every planner on the mission and from ``n_random`` random starts (see the module
    documentation). The nearest planner uses the paper's candidate set (Algorithm 1 on
    ``nearest_grid``, horizons 800–1900, threshold 0.40, ``robot``'s heading); the greedy planner
    :func:`arnold_ccpp.greedy_candidates` on ``greedy_grid`` with ``greedy_headings``.
    ``max_iterations`` caps the two candidate planners, ``baseline_iterations`` the others.
    """
    ws = Workplace() if ws is None else ws
    robot = ChaoticRobot() if robot is None else robot
    mission_start = ws.check_inside("start", start)
    tgt = v.fraction("target", target)
    n_random = v.integer("n_random", n_random)
    seed = v.integer("seed", seed)
    opts = check_greedy_options(dict(greedy_options or {}))
    say = progress or (lambda _msg: None)
    t0 = time.perf_counter()
    say("candidates: the paper's set (nearest)")
    near_set = build_candidates(
        ws, robot, start_grid(*nearest_grid), PAPER_HORIZONS, PAPER_THRESHOLD, threads=threads
    )
    say(f"candidates: greedy (headings {', '.join(greedy_headings)})")
    greedy_set = build_candidates(
        ws, robot, start_grid(*greedy_grid), GREEDY_HORIZONS, 0.0, threads=threads,
        headings=greedy_headings,
    )  # fmt: skip
    t_cands = time.perf_counter() - t0
    lle_cache: dict[tuple[float, float, float], float] = {}

    def lle(starts: Any, weights: Any = None) -> float:
        return generator_lyapunov(robot, starts, weights, cache=lle_cache)

    def planned(s: tuple[float, float], cands: Any, **kw: Any) -> tuple[np.ndarray, float]:
        p = plan_coverage(ws, robot, s, tgt, cands, max_iterations=max_iterations, **kw)
        return p.path, lle([x.start for x in p.sections], [x.used for x in p.sections])

    def mirrored(s: tuple[float, float], mode: str) -> tuple[np.ndarray, float]:
        run = mirror_mapping(ws, robot, s, baseline_iterations, mode)  # type: ignore[arg-type]
        return until_target(ws, run.path, tgt), lle([s])

    def paths(s: tuple[float, float], i: int) -> dict[str, Callable[[], tuple[Any, Any]]]:
        """Each planner's path from ``s`` and the largest Lyapunov exponent of its generator."""
        return {
            GREEDY: lambda: planned(s, greedy_set, selection="greedy", **opts),
            NEAREST: lambda: planned(s, near_set),
            MIRROR_POSITION: lambda: mirrored(s, "position"),
            MIRROR_FOLD: lambda: mirrored(s, "fold"),
            RANDOM_WALK: lambda: (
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
            ),  # fmt: skip
            BOUSTROPHEDON: lambda: (
                boustrophedon(ws, s, speed=robot.speed, step=robot.step, target=tgt),
                0.0,
            ),
        }

    def run(s: tuple[float, float], i: int) -> list[Run]:
        out = []
        for name, make in paths(s, i).items():
            t = time.perf_counter()
            path, exponent = make()
            secs = time.perf_counter() - t
            m = measure(ws, path, planner=name, target=tgt, lyapunov=exponent,
                        spacing=spacing, horizon=horizon)  # fmt: skip
            out.append(Run(name, s, path, m, secs))
        return out

    say("mission")
    mission = run(mission_start, 0)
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
            "target": tgt,
            "n_random": n_random,
            "seed": seed,
            "spacing": spacing,
            "horizon": horizon,
            "nearest_candidates": {**near_set.params(), "grid": list(nearest_grid)},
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
