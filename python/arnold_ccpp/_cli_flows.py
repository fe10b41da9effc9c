"""``arnold-ccpp flows``: the shipped flows compared on equal terms — the same robot (speed 1,
step 0.1, Heun), workplaces, planners and measures for every flow, each at its default heading
and time scale (docs/flows.md).

Per flow: the largest Lyapunov exponent; the raw robot's coverage after 1,000 and 10,000
iterations on 20 x 20 and 50 x 50 unit cells, bounded by mirror mapping (the literature's bounded
robot) and by the Map (per-axis min-max), mean over four starts; the hit rate (share of a 21 x 21
grid of starts whose Mapped 800-iteration trajectory covers the paper's 40 % of 20 x 20); the
greedy planner's iterations and path length to 90 % and 99 % (99 % of 50 x 50 within the
literature's budget of 10,000 iterations); optionally the same on a map.
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

from . import analysis
from .candidates import PAPER_THRESHOLD, build_candidates, start_grid
from .flows import FLOWS, flow_by_name
from .maps import default_start, from_ros_map
from .mirror import mirror_mapping
from .planners import plan_coverage
from .robot import ChaoticRobot
from .workplace import Workplace

STARTS_20 = [(10.0, 10.0), (3.0, 7.0), (15.0, 4.0), (1.0, 1.0)]


def raw_coverage(
    ws: Workplace, robot: ChaoticRobot, starts: list[tuple[float, float]], n: int
) -> dict[str, float]:
    mirror, mapped = [], []
    for s in starts:
        mirror.append(mirror_mapping(ws, robot, start=s, n=n, mirror_mode="position").coverage)
        mapped.append(ws.coverage(ws.compress(robot.trajectory(s, n))))
    return {"mirror": float(np.mean(mirror)), "map": float(np.mean(mapped))}


def greedy(
    ws: Any, robot: ChaoticRobot, start: tuple[float, float], target: float, budget: int
) -> dict[str, Any]:
    t = time.perf_counter()
    p = plan_coverage(ws, robot, start=start, target=target, selection="greedy",
                         max_iterations=budget)  # fmt: skip
    return {"status": p.status, "coverage": p.coverage, "iterations": p.iterations,
            "length": p.path_length, "seconds": time.perf_counter() - t}  # fmt: skip


def hit_rate(ws: Workplace, robot: ChaoticRobot) -> float:
    """Share of the paper's Algorithm 1 starts (a coarse 21 x 21 grid, n = 800) whose Mapped
    trajectory reaches the paper's 40 % on 20 x 20."""
    grid = start_grid(0.0, 20.0, 1.0)
    cands = build_candidates(ws, robot, starts=grid, horizons=[800], threshold=0.0)
    return float(np.mean(np.asarray(cands.coverage) >= PAPER_THRESHOLD))


def compare_flows(names: list[str], quick: bool, map_path: str | None) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    ws20, ws50 = Workplace(20.0, 20.0, 1.0), Workplace(50.0, 50.0, 1.0)
    starts50 = [(x * 2.5, y * 2.5) for x, y in STARTS_20]
    for name in names:
        f = flow_by_name(name)
        robot = ChaoticRobot(flow=f)
        lyap = analysis.lyapunov_exponents(f, time=500.0 if quick else 2000.0)
        row: dict[str, Any] = {
            "flow": name, "heading": robot.heading, "time_scale": robot.time_scale,
            "lambda1": float(lyap[0]),
            "lambda1_per_iteration": float(lyap[0]) * robot.time_scale * robot.step,
        }  # fmt: skip
        for label, ws, starts in (("20", ws20, STARTS_20), ("50", ws50, starts50)):
            for n in (1000, 10000):
                row[f"raw{label}_{n}"] = raw_coverage(ws, robot, starts, n)
        row["hit_rate"] = hit_rate(ws20, robot)
        row["g20_90"] = greedy(ws20, robot, (10.0, 10.0), 0.90, 100_000)
        row["g20_99"] = greedy(ws20, robot, (10.0, 10.0), 0.99, 100_000)
        if not quick:
            row["g50_90"] = greedy(ws50, robot, (25.0, 25.0), 0.90, 100_000)
            row["g50_99"] = greedy(ws50, robot, (25.0, 25.0), 0.99, 10_000)
            row["g50_99_free"] = greedy(ws50, robot, (25.0, 25.0), 0.99, 100_000)
        if map_path:
            m = from_ros_map(map_path)
            row["map_90"] = greedy(m, robot, default_start(m), 0.90, 100_000)
            row["map_99"] = greedy(m, robot, default_start(m), 0.99, 100_000)
        rows.append(row)
        print(f"{name}: done", flush=True)
    return rows


def _g(d: dict[str, Any] | None) -> str:
    if d is None:
        return "–"
    mark = "" if d["status"] == "reached" else f" ({100 * d['coverage']:.1f} %, not reached)"
    return f"{d['iterations']:,} / {d['length']:,.0f}{mark}"


def table(rows: list[dict[str, Any]]) -> str:
    head = ("| flow | heading, τ | λ₁ (flow time) | raw 20×20 @10k mirror / Map | raw 50×50 @10k "
            "mirror / Map | hit rate | greedy 20×20 90 % | greedy 20×20 99 % | greedy 50×50 "
            "90 % | greedy 50×50 99 % (≤ 10k) |")  # fmt: skip
    out = [head, "|" + "---|" * 10]
    for r in rows:
        out.append(
            f"| {r['flow']} | {r['heading']}, {r['time_scale']:g} | {r['lambda1']:.3f} | "
            f"{100 * r['raw20_10000']['mirror']:.1f} / {100 * r['raw20_10000']['map']:.1f} % | "
            f"{100 * r['raw50_10000']['mirror']:.1f} / {100 * r['raw50_10000']['map']:.1f} % | "
            f"{100 * r['hit_rate']:.0f} % | {_g(r['g20_90'])} | {_g(r['g20_99'])} | "
            f"{_g(r.get('g50_90'))} | {_g(r.get('g50_99'))} |"
        )
    return "\n".join(out)


def figure(names: list[str], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ws = Workplace(50.0, 50.0, 1.0)
    cols = 3
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows))
    for ax, name in zip(np.ravel(axes), names, strict=False):
        robot = ChaoticRobot(flow=flow_by_name(name))
        run = mirror_mapping(ws, robot, start=(25.0, 25.0), n=10000, mirror_mode="position")
        ax.plot(*run.path.T, lw=0.3)
        ax.set_title(f"{name}: {100 * run.coverage:.1f} %", fontsize=9)
        ax.set_xlim(0, 50)
        ax.set_ylim(0, 50)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
    for ax in np.ravel(axes)[len(names) :]:
        ax.axis("off")
    fig.suptitle("Raw robot, 10,000 iterations, mirror-mapped into 50 × 50", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``flows`` verb to the CLI's subparsers."""
    p = subparsers.add_parser(
        "flows",
        help="compare the chaotic flows (Arnold, Lorenz, Chen, ...) on equal terms",
        description=__doc__.split("\n\n")[1].replace("\n", " ") if __doc__ else None,
    )
    p.add_argument("--flows", default=",".join(FLOWS),
                   help=f"comma-separated flows (default all: {','.join(FLOWS)})")  # fmt: skip
    p.add_argument("--quick", action="store_true", help="20 x 20 planning only, short Lyapunov")
    p.add_argument("--map", default=None, help="a ROS map YAML to plan on too")
    p.add_argument("--json", default=None, help="write the measurements to this JSON file")
    p.add_argument("--figure", default=None, help="write each flow's raw coverage to this PNG")
    return p


def run(args: argparse.Namespace) -> int:
    names = [n.strip() for n in args.flows.split(",") if n.strip()]
    for n in names:
        flow_by_name(n)  # a ParameterError naming the flow before any work
    t = time.perf_counter()
    rows = compare_flows(names, args.quick, args.map)
    print(f"\n{time.perf_counter() - t:.0f} s\n")
    print(table(rows))
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    if args.figure:
        figure(names, args.figure)
    return 0
