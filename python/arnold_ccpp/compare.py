"""``arnold-ccpp compare``: every planner on one mission, under the same metrics.

Planners: the greedy (coverage-aware) planner; the nearest-candidate planner on the paper's
candidate set (``plan_coverage``'s defaults: the paper's rule, sought in tiers that keep the end
off the walls, since the literal rule stalls there); mirror mapping in both modes; a random walk
at the robot's speed; a boustrophedon sweep. Each runs on
the mission (default: the paper's, 20 × 20, start (10, 10), target 90 %) and from ``n_random``
starts drawn uniformly in the workplace from a fixed seed; the table gives the mission's values
and the medians over the random starts, and checks the greedy planner's targets
(docs/conventions.md#comparison).
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate as v
from ._version import __version__
from .baselines import DEFAULT_MAX_ITERATIONS, boustrophedon, random_walk, until_target
from .candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    build_candidates,
    start_grid,
)
from .metrics import DEFAULT_HORIZON, DEFAULT_SPACING, Metrics, generator_lyapunov, measure
from .mirror import mirror_mapping
from .planner import greedy_options as check_greedy_options
from .planner import plan_coverage
from .robot import ChaoticRobot
from .workplace import Workplace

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


COLUMNS = (
    ("coverage", "coverage", "{:.1%}"),
    ("iterations_to_target", "iterations to target", "{:.0f}"),
    ("length_to_target", "length to target", "{:.0f}"),
    ("revisits", "revisits", "{:.2f}"),
    ("evenness_cv", "evenness CV", "{:.2f}"),
    ("transition_entropy", "transition entropy (bit)", "{:.2f}"),
    ("hit_rate_velocity", "hit rate velocity", "{:.1%}"),
    ("hit_rate_markov", "hit rate Markov", "{:.1%}"),
    ("lyapunov", "largest Lyapunov exp.", "{:.3f}"),
)


def _fmt(value: Any, spec: str, missing: str = "—") -> str:
    if value is None:
        return missing
    if isinstance(value, float) and math.isinf(value):
        return "not reached"
    return spec.format(value)


def _table(rows: list[dict[str, Any]], extra: tuple[str, str] | None = None) -> list[str]:
    head = ["planner", *(c[1] for c in COLUMNS)] + ([extra[1]] if extra else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["planner"]]
        for k, _, spec in COLUMNS:
            cells.append(_fmt(r[k], spec, "not reached" if k.endswith("_target") else "—"))
        if extra:
            cells.append(str(r[extra[0]]))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def to_markdown(c: Comparison) -> str:
    """The report: both tables, the targets and how the metrics are defined."""
    p = c.parameters
    w = p["workplace"]
    lines = [
        f"# arnold-ccpp {p['version']} compare",
        "",
        f"Mission: {w['width']:g} × {w['height']:g} (cell {w['cell']:g}), start "
        f"({p['start'][0]:g}, {p['start'][1]:g}), target {p['target']:.0%}. Adversary look-ahead "
        f"Δ = {p['horizon']:g} and samples every {p['spacing']:g}, both in path length.",
        "",
        "## Mission",
        "",
        *_table([c.mission_row(x) for x in PLANNERS]),
        "",
        f"## Median over {p['n_random']} random starts (seed {p['seed']})",
        "",
        *_table([c.median_row(x) for x in PLANNERS], ("reached", "reached")),
        "",
        "## Targets",
        "",
        "| scope | target | value | met |",
        "|---|---|---|---|",
    ]
    for t in c.targets():
        val = t["value"]
        shown = _fmt(val, "{:.1%}" if "hit rate" in t["target"] else "{:.0f}")
        lines.append(f"| {t['scope']} | {t['target']} | {shown} | {'yes' if t['met'] else 'NO'} |")
    lines += [
        "",
        "Iterations and lengths are counted up to the point where the coverage first reaches the "
        "target; revisits, evenness, entropy and hit rates are measured on that part of the path "
        "(the whole path if the target is never reached). The hit rates are those of an online "
        "adversary guessing the robot's cell Δ ahead by constant-velocity extrapolation or by a "
        "first-order Markov model of the transitions seen so far; a target uses the better of "
        "the two. See `arnold_ccpp.metrics` for the definitions.",
        "",
    ]
    return "\n".join(lines)


def to_csv(c: Comparison) -> str:
    """One row per planner and scope (``mission``, ``median``), and one per random-start run."""
    keys = ["scope", "planner", "start_x", "start_y", "runs", "reached"] + [
        k for k, _, _ in COLUMNS
    ]
    keys += ["hit_rate", "iterations", "length"]
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
    wr.writeheader()
    for r in c.mission:
        wr.writerow({"scope": "mission", "start_x": r.start[0], "start_y": r.start[1], "runs": 1,
                     **r.metrics.row()})  # fmt: skip
    for x in PLANNERS:
        wr.writerow({"scope": "median", **c.median_row(x)})
    for r in c.random:
        wr.writerow({"scope": "random start", "start_x": r.start[0], "start_y": r.start[1],
                     "runs": 1, **r.metrics.row()})  # fmt: skip
    return buf.getvalue()


def _figure(nrows: int, ncols: int, size: tuple[float, float]) -> tuple[Any, Any]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt.subplots(nrows, ncols, figsize=size, squeeze=False)


def plot_curves(c: Comparison) -> Any:
    """Coverage against path length (all planners on one axis) and against iterations."""
    _, axes = _figure(1, 2, (12, 5))
    left, right = axes[0]
    tgt = c.parameters["target"]
    reached = [x for r in c.mission if (x := r.metrics.length_to_target) is not None]
    xmax = 1.15 * max(reached) if reached else max(r.metrics.length for r in c.mission)
    for r in c.mission:
        m = r.metrics
        left.plot(m.curve_length, m.curve_coverage, lw=1.2, label=r.planner)
        right.plot(np.arange(len(m.curve_coverage)), m.curve_coverage, lw=1.2, label=r.planner)
    for ax in (left, right):
        ax.axhline(tgt, color="0.5", ls="--", lw=0.8)
        ax.set_ylabel("coverage")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    left.set_xlim(0, xmax)
    left.set_xlabel("path length")
    left.set_title("coverage against path length")
    left.axvline(MAX_LENGTH, color="red", ls=":", lw=0.8)
    right.set_xscale("log")
    right.set_xlabel("iterations")
    right.set_title("coverage against iterations")
    right.axvline(MAX_ITERATIONS, color="red", ls=":", lw=0.8)
    left.legend(fontsize=8, loc="lower right")
    return left


def plot_paths(c: Comparison, ws: Workplace) -> Any:
    """Each planner's mission path, one panel each."""
    from .plot import plot_path

    _, axes = _figure(2, 3, (15, 10))
    for ax, r in zip(axes.ravel(), c.mission, strict=False):
        m = r.metrics
        to = (
            "not reached"
            if not m.reached
            else f"{m.iterations_to_target} it., L {m.length_to_target:.0f}"
        )
        plot_path(ws, r.path, ax=ax, title=f"{r.planner}: {m.coverage:.1%}, {to}")
    return axes[0, 0]


def write(c: Comparison, ws: Workplace, out: str) -> list[str]:
    """Writes compare.md, compare.csv, report.json, coverage.png and paths.png into ``out``."""
    from . import _io, plot

    files = {"compare.md": to_markdown(c), "compare.csv": to_csv(c)}
    for name, text in files.items():
        with _io.atomic_write(os.path.join(out, name)) as fh:
            fh.write(text)
    _io.write_json(
        os.path.join(out, "report.json"),
        {
            "parameters": c.parameters,
            "mission": [c.mission_row(x) for x in PLANNERS],
            "median": [c.median_row(x) for x in PLANNERS],
            "random_starts": c.random_starts.tolist(),
            "targets": c.targets(),
        },
    )
    plot.save_figure(plot_curves(c), os.path.join(out, "coverage.png"))
    plot.save_figure(plot_paths(c, ws), os.path.join(out, "paths.png"))
    return [*files, "report.json", "coverage.png", "paths.png"]


def add_parser(sub: Any, add_common: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``compare`` subcommand's arguments."""
    p = sub.add_parser("compare", help="every planner on one mission, under the same metrics")
    add_common(p)
    for action in p._actions:  # the shared --out help names the plan command's files
        if action.dest == "out":
            action.help = "folder for compare.md, compare.csv, report.json, coverage.png, paths.png"
    g = p.add_argument_group("comparison")
    g.add_argument("--target", type=float, default=0.90, help="coverage to reach (default 0.90)")
    g.add_argument("--random-starts", type=int, default=20,
                   help="random starts for the medians (default 20)")  # fmt: skip
    g.add_argument("--seed", type=int, default=2019, help="seed of the random starts and walk")
    g.add_argument("--spacing", type=float, default=DEFAULT_SPACING,
                   help=f"path length between samples (default {DEFAULT_SPACING:g})")  # fmt: skip
    g.add_argument("--horizon", type=float, default=DEFAULT_HORIZON,
                   help=f"adversary look-ahead Δ in path length (default {DEFAULT_HORIZON:g})")  # fmt: skip
    g.add_argument("--nearest-grid", type=float, nargs=3, default=(0.0, 10.0, 0.1),
                   metavar=("LO", "HI", "STEP"), help="raw starts of the paper's set (default 0 10 0.1)")  # fmt: skip
    g.add_argument("--greedy-grid", type=float, nargs=3, default=(0.0, 10.0, 0.1),
                   metavar=("LO", "HI", "STEP"), help="raw starts of the greedy set (default 0 10 0.1)")  # fmt: skip
    g.add_argument("--greedy-headings", default=",".join(GREEDY_HEADINGS),
                   help="headings of the greedy set (default z,x)")  # fmt: skip
    g.add_argument("--k", type=int, default=400, help="greedy: candidates evaluated (default 400)")
    g.add_argument("--min-section", type=int, default=10,
                   help="greedy: shortest cut section in iterations (default 10)")  # fmt: skip
    g.add_argument("--scoring", default="mixed", help="greedy: length, iterations or mixed")
    g.add_argument("--iteration-cost", type=float, default=0.05,
                   help="greedy, mixed scoring: length charged per iteration (default 0.05)")  # fmt: skip
    g.add_argument("--no-cut", action="store_true", help="greedy: append whole candidates")
    g.add_argument("--margin", type=float, default=0.5,
                   help="greedy: least distance of a cut point from the walls (default 0.5)")  # fmt: skip
    g.add_argument("--max-iterations", type=int, default=20_000,
                   help="cap of the candidate planners (default 20000)")  # fmt: skip
    g.add_argument("--baseline-iterations", type=int, default=DEFAULT_MAX_ITERATIONS,
                   help=f"cap of the baselines (default {DEFAULT_MAX_ITERATIONS})")  # fmt: skip
    g.add_argument("--threads", type=int, default=None, help="rayon threads (default: all)")


def run_cli(
    args: argparse.Namespace,
    robot: ChaoticRobot,
    ws: Workplace,
    prepare_out: Callable[[], str | None],
) -> int:
    """Runs ``compare`` for the CLI (``prepare_out`` makes the output folder once the arguments
    are checked); prints the Markdown report."""

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"compare: {msg}", file=sys.stderr, flush=True)

    greedy = check_greedy_options(
        {"k": args.k, "min_section": args.min_section, "scoring": args.scoring,
         "iteration_cost": args.iteration_cost, "cut": not args.no_cut, "margin": args.margin}
    )  # fmt: skip
    out = prepare_out()
    c = compare(
        ws, robot, tuple(args.start), args.target, n_random=args.random_starts, seed=args.seed,
        spacing=args.spacing, horizon=args.horizon, nearest_grid=tuple(args.nearest_grid),
        greedy_grid=tuple(args.greedy_grid),
        greedy_headings=tuple(h.strip() for h in args.greedy_headings.split(",")),
        greedy_options=greedy,
        max_iterations=args.max_iterations, baseline_iterations=args.baseline_iterations,
        threads=args.threads, progress=say,
    )  # fmt: skip
    text = to_markdown(c)
    if out:
        files = write(c, ws, out)
        text += f"\nwrote {', '.join(os.path.join(out, f) for f in files)}\n"
    print(text)
    return 0


__all__ = [
    "PLANNERS",
    "Comparison",
    "Run",
    "compare",
    "to_csv",
    "to_markdown",
    "write",
]
