"""The flows compared on equal terms (``arnold-ccpp compare --flows ...``, or its shorthand
``arnold-ccpp flows``, :mod:`arnold_ccpp._cli_flows`): the same robot (speed 1, step 0.1, Heun unless the robot options say
otherwise), workplaces, planners and measures for every flow, each at its default heading and
time scale (docs/flows.md).

Per flow: the largest Lyapunov exponent; the raw robot's coverage after 1,000 and 10,000
iterations on 20 x 20 and 50 x 50 unit cells, bounded by mirror mapping (the literature's bounded
robot) and by the Map (per-axis min-max), mean over four starts; the hit rate (share of a 21 x 21
grid of starts whose Mapped 800-iteration trajectory covers the paper's 40 % of 20 x 20); the
greedy planner's iterations and path length to 90 % and 99 % (99 % of 50 x 50 within the
literature's budget of 10,000 iterations); and the same on a map or another workplace if one is
given.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import analysis
from .._version import __version__
from ..candidates import PAPER_THRESHOLD, build_candidates, start_grid
from ..errors import ParameterError
from ..flows import FLOWS, flow_by_name
from ..mirror import mirror_mapping
from ..planners import Greedy
from ..robot import ChaoticRobot
from ..workplace import Workplace

#: The four starts of the raw-coverage means on 20 x 20 (scaled by 2.5 on 50 x 50).
STARTS_20 = [(10.0, 10.0), (3.0, 7.0), (15.0, 4.0), (1.0, 1.0)]
#: The literature's iteration budget for 50 x 50 unit cells.
BUDGET_50 = 10_000
#: The cap of every other greedy run (a flow that needs more is reported as not reached).
BUDGET = 100_000
#: The files ``--out`` receives.
FILES = ("flows.md", "flows.json", "raw-coverage.png")


def robot_for(base: ChaoticRobot, flow: Any) -> ChaoticRobot:
    """``base``'s speed, step, integrator, seeding and mode, driven by ``flow`` at its own default
    heading and time scale."""
    return ChaoticRobot(flow=flow, speed=base.speed, step=base.step, integrator=base.integrator,
                        arnold_state=base.arnold_state, mode=base.mode)  # fmt: skip


def raw_coverage(
    ws: Workplace, robot: ChaoticRobot, starts: list[tuple[float, float]], n: int
) -> dict[str, float]:
    """The raw robot's mean coverage of ``ws`` after ``n`` iterations from ``starts``, bounded by
    mirror mapping (position mode) and by the Map."""
    mirror, mapped = [], []
    for s in starts:
        mirror.append(mirror_mapping(ws, robot, start=s, n=n, mirror_mode="position").coverage)
        mapped.append(ws.coverage(ws.compress(robot.trajectory(s, n))))
    return {"mirror": float(np.mean(mirror)), "map": float(np.mean(mapped))}


def greedy(
    ws: Any, robot: ChaoticRobot, start: tuple[float, float], target: float, budget: int
) -> dict[str, Any]:
    """The default greedy planner's run to ``target`` within ``budget`` iterations."""
    t = time.perf_counter()
    p = Greedy(robot, max_iterations=budget).plan(ws, start, target)
    return {"status": p.status, "coverage": p.coverage, "iterations": p.iterations,
            "length": p.path_length, "seconds": time.perf_counter() - t}  # fmt: skip


def hit_rate(ws: Workplace, robot: ChaoticRobot) -> float:
    """Share of the paper's Algorithm 1 starts (a coarse 21 x 21 grid, n = 800) whose Mapped
    trajectory reaches the paper's 40 % on 20 x 20."""
    grid = start_grid(0.0, 20.0, 1.0)
    cands = build_candidates(ws, robot, starts=grid, horizons=[800], threshold=0.0)
    return float(np.mean(np.asarray(cands.coverage) >= PAPER_THRESHOLD))


def compare_flows(
    names: list[str],
    quick: bool = False,
    workplace: Any = None,
    *,
    robot: ChaoticRobot | None = None,
    start: tuple[float, float] | None = None,
    progress: Callable[[str], None] | None = None,
) -> list[dict[str, Any]]:
    """The comparison's rows, one per flow name (a key of :data:`arnold_ccpp.flows.FLOWS`).

    ``robot`` is the template every flow's robot copies its speed, step, integrator, seeding and
    mode from (default ``ChaoticRobot()``); each flow keeps its own heading and time scale.
    ``workplace`` (a map or any workplace) is planned on too, from ``start`` (default its
    :meth:`default_start`). ``quick``: 20 x 20 planning only and a 500-unit Lyapunov run."""
    base = ChaoticRobot() if robot is None else robot
    rows: list[dict[str, Any]] = []
    ws20, ws50 = Workplace(20.0, 20.0, 1.0), Workplace(50.0, 50.0, 1.0)
    starts50 = [(x * 2.5, y * 2.5) for x, y in STARTS_20]
    for i, name in enumerate(names):
        t = time.perf_counter()
        f = flow_by_name(name)
        r = robot_for(base, f)
        lyap = analysis.lyapunov_exponents(f, time=500.0 if quick else 2000.0)
        row: dict[str, Any] = {
            "flow": name, "params": f.params(), "heading": r.heading, "time_scale": r.time_scale,
            "lambda1": float(lyap[0]), "lambda1_per_iteration": float(lyap[0]) * r.time_scale * r.step,
        }  # fmt: skip
        for label, ws, starts in (("20", ws20, STARTS_20), ("50", ws50, starts50)):
            for n in (1000, 10000):
                row[f"raw{label}_{n}"] = raw_coverage(ws, r, starts, n)
        row["hit_rate"] = hit_rate(ws20, r)
        row["g20_90"] = greedy(ws20, r, (10.0, 10.0), 0.90, BUDGET)
        row["g20_99"] = greedy(ws20, r, (10.0, 10.0), 0.99, BUDGET)
        if not quick:
            row["g50_90"] = greedy(ws50, r, (25.0, 25.0), 0.90, BUDGET)
            row["g50_99"] = greedy(ws50, r, (25.0, 25.0), 0.99, BUDGET_50)
            if row["g50_99"]["status"] != "reached":
                row["g50_99_free"] = greedy(ws50, r, (25.0, 25.0), 0.99, BUDGET)
        if workplace is not None:
            s = workplace.default_start() if start is None else start
            row["ws_90"] = greedy(workplace, r, s, 0.90, BUDGET)
            row["ws_99"] = greedy(workplace, r, s, 0.99, BUDGET)
        rows.append(row)
        if progress is not None:
            progress(f"{name} done ({i + 1}/{len(names)}, {time.perf_counter() - t:.1f} s)")
    return rows


def _g(d: dict[str, Any] | None) -> str:
    if d is None:
        return "–"
    mark = "" if d["status"] == "reached" else f" ({100 * d['coverage']:.1f} %, not reached)"
    return f"{d['iterations']:,} / {d['length']:,.0f}{mark}"


def table(rows: list[dict[str, Any]], workplace: str | None = None) -> str:
    """The rows as the Markdown table docs/flows.md quotes (greedy cells: iterations / path
    length); ``workplace`` names the extra workplace's columns."""
    head = ("| flow | heading, τ | λ₁ (flow time) | raw 20×20 @10k mirror / Map | raw 50×50 @10k "
            "mirror / Map | hit rate | greedy 20×20 90 % | greedy 20×20 99 % | greedy 50×50 "
            "90 % | greedy 50×50 99 % (≤ 10k) |")  # fmt: skip
    n = 10
    if workplace:
        head += f" greedy {workplace} 90 % | greedy {workplace} 99 % |"
        n += 2
    out = [head, "|" + "---|" * n]
    for r in rows:
        line = (
            f"| {r['flow']} | {r['heading']}, {r['time_scale']:g} | {r['lambda1']:.3f} | "
            f"{100 * r['raw20_10000']['mirror']:.1f} / {100 * r['raw20_10000']['map']:.1f} % | "
            f"{100 * r['raw50_10000']['mirror']:.1f} / {100 * r['raw50_10000']['map']:.1f} % | "
            f"{100 * r['hit_rate']:.0f} % | {_g(r['g20_90'])} | {_g(r['g20_99'])} | "
            f"{_g(r.get('g50_90'))} | {_g(r.get('g50_99'))} |"
        )
        if workplace:
            line += f" {_g(r.get('ws_90'))} | {_g(r.get('ws_99'))} |"
        out.append(line)
    return "\n".join(out)


def figure(names: list[str], robot: ChaoticRobot | None = None) -> Any:
    """Each flow's raw robot, 10,000 iterations mirror-mapped into 50 x 50, one panel per flow;
    returns the figure's first axes (for :func:`arnold_ccpp.plot.save_figure`)."""
    from .. import plot

    plot.require_matplotlib()
    import matplotlib.pyplot as plt

    base = ChaoticRobot() if robot is None else robot
    ws = Workplace(50.0, 50.0, 1.0)
    cols = min(3, len(names))
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    for ax, name in zip(axes.ravel(), names, strict=False):
        r = robot_for(base, flow_by_name(name))
        run = mirror_mapping(ws, r, start=(25.0, 25.0), n=10000, mirror_mode="position")
        ax.plot(*run.path.T, lw=0.3)
        ax.set_title(f"{name}: {100 * run.coverage:.1f} %", fontsize=9)
        ax.set_xlim(0, 50)
        ax.set_ylim(0, 50)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in axes.ravel()[len(names) :]:
        ax.axis("off")
    fig.suptitle("Raw robot, 10,000 iterations, mirror-mapped into 50 × 50", fontsize=10)
    return axes.ravel()[0]


def report(
    rows: list[dict[str, Any]], names: list[str], quick: bool, robot: ChaoticRobot,
    workplace: dict[str, Any] | None, run: dict[str, Any] | None,
) -> dict[str, Any]:  # fmt: skip
    """flows.json: the parameters that made the comparison, the version and the rows."""
    common = {k: x for k, x in robot.params().items() if k in
              ("speed", "step", "integrator", "arnold_state", "mode")}  # fmt: skip
    return {
        "arnold_ccpp": __version__,
        "parameters": {
            "flows": names,
            "quick": quick,
            "robot": common,
            "starts_20": STARTS_20,
            "budget_50x50_99": BUDGET_50,
            "budget": BUDGET,
            "workplace": workplace,
        },  # fmt: skip
        "rows": rows,
        **({"run": run} if run is not None else {}),
    }


def write(
    out: str, text: str, data: dict[str, Any], names: list[str], robot: ChaoticRobot
) -> list[str]:
    """Writes flows.md, flows.json and (with matplotlib) raw-coverage.png into ``out``; returns
    the files written."""
    from .. import _io, plot

    with _io.atomic_write(os.path.join(out, "flows.md")) as fh:
        fh.write(text + "\n")
    _io.write_json(os.path.join(out, "flows.json"), data)
    try:
        ax = figure(names, robot)
    except ImportError as exc:
        print(f"arnold-ccpp: note: raw-coverage.png not written: {exc}", file=sys.stderr)
        return list(FILES[:2])
    plot.save_figure(ax, os.path.join(out, "raw-coverage.png"))
    return list(FILES)


def parse_names(text: str) -> list[str]:
    """``--flows``: comma-separated names of :data:`arnold_ccpp.flows.FLOWS`, checked before any
    work (a ParameterError names the first unknown one)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ParameterError(f"invalid --flows = {text!r}: expected names from {', '.join(FLOWS)}")
    for n in names:
        flow_by_name(n)
    return names


def run_comparison(
    args: argparse.Namespace,
    robot: ChaoticRobot,
    workplace: Any,
    prepare_out: Callable[[], str | None],
) -> int:
    """Runs the comparison for the CLI (``compare --flows`` and ``flows``): progress on stderr,
    the table on stdout, the files in ``--out``."""
    names = parse_names(args.flows)
    out = prepare_out()

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"flows: {msg}", file=sys.stderr, flush=True)

    start = None if getattr(args, "start_suggested", True) else tuple(args.start)
    t = time.perf_counter()
    rows = compare_flows(names, args.quick, workplace, robot=robot, start=start, progress=say)
    label, described = None, None
    if workplace is not None:
        source = getattr(workplace, "source", None)
        label = "map" if source is not None else "workplace"
        described = {"width": workplace.width, "height": workplace.height,
                     "cell": workplace.cell, "n_cells": workplace.n_cells,
                     "start": list(start or workplace.default_start()),
                     **{k: getattr(workplace, k) for k in ("robot_radius", "clearance_radius")
                        if hasattr(workplace, k)},
                     **({"source": source} if source is not None else {})}  # fmt: skip
    text = (
        f"arnold-ccpp {__version__} flows: {', '.join(names)}{' (quick)' if args.quick else ''}"
        f" ({time.perf_counter() - t:.0f} s)\n\n{table(rows, label)}"
    )
    if out:
        data = report(rows, names, args.quick, robot, described, getattr(args, "_run_info", None))
        files = write(out, text, data, names, robot)
        text += f"\n\nwrote {', '.join(os.path.join(out, f) for f in files)}"
    print(text)
    return 0


def add_arguments(p: Any, default: str | None = None) -> None:
    """``--flows`` and ``--quick``, shared by ``flows`` and ``compare``."""
    p.add_argument(
        "--flows", default=default,
        help=f"comma-separated flows to compare: {','.join(FLOWS)}"
        + (" (default all)" if default else " (instead of the planners)"),
    )  # fmt: skip
    p.add_argument("--quick", action="store_true",
                   help="with --flows: plan on 20 x 20 only, a short Lyapunov run")  # fmt: skip


def check_options(args: argparse.Namespace) -> None:
    """``compare --flows`` refuses the options that choose one flow's robot: each flow of the
    comparison takes its own parameters, heading and time scale."""
    flags = ("--flow", "--flow-params", "--heading", "--time-scale", "--a", "--b", "--c")
    given = [f for f in flags if getattr(args, f[2:].replace("-", "_"), None) is not None]
    if given:
        raise ParameterError(
            f"invalid {given[0]} with --flows: each flow of the comparison takes its own "
            "parameters, heading and time scale (compare one flow's robot without --flows)"
        )
