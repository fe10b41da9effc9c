"""The flows compared on equal terms: the same robot (speed 1, step 0.1, Heun), workplaces,
planners and measures for every flow, each at its default heading and time scale.

Per flow and workplace (20 x 20 and 50 x 50 unit cells, and a shipped map with ``--map``):

- raw coverage after 1,000 / 10,000 iterations of the robot alone: bounded by mirror mapping
  (the literature's bounded robot) and by the Map (per-axis min-max), mean over starts;
- the greedy planner's iterations and path length to 90 % and 99 % (``max_iterations`` 10,000
  for the 99 % target on 50 x 50: the literature's budget);
- the candidate hit rate (share of records that reach the threshold of the paper's set);
- the largest Lyapunov exponent, per flow time and per robot iteration.

Run: ``python benches/bench_flows.py [--flows arnold,lorenz,...] [--quick] [--json out.json]
[--figure docs/flows/raw-coverage.png]``. It prints a Markdown table (docs/flows.md quotes it).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from typing import Any

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp.flows import FLOWS, flow_by_name
from arnold_ccpp.maps import default_start, from_ros_map

STARTS_20 = [(10.0, 10.0), (3.0, 7.0), (15.0, 4.0), (1.0, 1.0)]


def raw_coverage(ws: ac.Workplace, robot: ac.ChaoticRobot, starts: list, n: int) -> dict:
    mirror, mapped = [], []
    for s in starts:
        mirror.append(ac.mirror_mapping(ws, robot, start=s, n=n, mirror_mode="position").coverage)
        mapped.append(ws.coverage(ws.compress(robot.trajectory(s, n))))
    return {"mirror": float(np.mean(mirror)), "map": float(np.mean(mapped))}


def greedy(ws: Any, robot: ac.ChaoticRobot, start: tuple, target: float, budget: int) -> dict:
    t = time.perf_counter()
    p = ac.plan_coverage(ws, robot, start=start, target=target, selection="greedy",
                         max_iterations=budget)  # fmt: skip
    return {"status": p.status, "coverage": p.coverage, "iterations": p.iterations,
            "length": p.path_length, "seconds": time.perf_counter() - t}  # fmt: skip


def hit_rate(ws: ac.Workplace, robot: ac.ChaoticRobot) -> float:
    """Share of the paper's Algorithm 1 starts (a coarse 21 x 21 grid, n = 800) whose Mapped
    trajectory reaches the paper's 40 % on 20 x 20."""
    grid = ac.start_grid(0.0, 20.0, 1.0)
    cands = ac.build_candidates(ws, robot, starts=grid, horizons=[800], threshold=0.0)
    return float(np.mean(np.asarray(cands.coverage) >= ac.PAPER_THRESHOLD))


def run(names: list[str], quick: bool, map_path: str | None) -> list[dict]:
    rows = []
    ws20, ws50 = ac.Workplace(20.0, 20.0, 1.0), ac.Workplace(50.0, 50.0, 1.0)
    starts50 = [(x * 2.5, y * 2.5) for x, y in STARTS_20]
    for name in names:
        f = flow_by_name(name)
        robot = ac.ChaoticRobot(flow=f)
        lyap = ac.lyapunov_exponents(f, time=500.0 if quick else 2000.0)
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


def _g(d: dict | None) -> str:
    if d is None:
        return "–"
    mark = "" if d["status"] == "reached" else f" ({100 * d['coverage']:.1f} %, not reached)"
    return f"{d['iterations']:,} / {d['length']:,.0f}{mark}"


def table(rows: list[dict]) -> str:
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

    ws = ac.Workplace(50.0, 50.0, 1.0)
    cols = 3
    rows = -(-len(names) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows))
    for ax, name in zip(np.ravel(axes), names, strict=False):
        robot = ac.ChaoticRobot(flow=flow_by_name(name))
        run = ac.mirror_mapping(ws, robot, start=(25.0, 25.0), n=10000, mirror_mode="position")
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--flows", default=",".join(FLOWS))
    ap.add_argument("--quick", action="store_true", help="20 x 20 planning only, short Lyapunov")
    ap.add_argument("--map", default=None, help="a ROS map YAML to plan on too")
    ap.add_argument("--json", default=None)
    ap.add_argument("--figure", default=None)
    a = ap.parse_args()
    names = [n.strip() for n in a.flows.split(",") if n.strip()]
    t = time.perf_counter()
    rows = run(names, a.quick, a.map)
    print(f"\n{platform.processor() or platform.machine()}, {time.perf_counter() - t:.0f} s\n")
    print(table(rows))
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    if a.figure:
        figure(names, a.figure)


if __name__ == "__main__":
    main()
