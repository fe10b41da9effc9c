"""Fleets: k robots sharing one workplace, measured against the targets of docs/fleets.md.

For the 20 x 20 rectangle (cell 0.5) and shipped maps (cell 0.5 m, robot radius 0.2 m), k = 2, 4
and 8, from spread starts and from one dock (robots parked 0.6 m apart): union coverage,
collisions with the map, closest approach of two robots at equal times / spacing, makespan /
(single robot's length / k), balance (longest / shortest robot time), both splits; baselines on
the same split (each robot sweeping its region, the unkeyed planner, the single robot's length /
k); fleet patrols' worst idleness in units of T / k (T = one sweep pass of the whole workplace by
one robot); the informed predictor per robot (horizon 20); the fleet's plan time for k = 8 on
office02 against the single robot's, with and without the re-balancing moves. The fleets plan
with their defaults (the area split evened, then 2 re-balancing moves per robot).

    python benches/bench_fleet.py            # the rectangle and office02
    python benches/bench_fleet.py --full     # every shipped map
    python benches/bench_fleet.py --quick    # the rectangle, k = 2 (CI)
    python benches/bench_fleet.py --no-table # patrols, predictor and plan time only
"""

from __future__ import annotations

import argparse
import glob
import os
import platform
import subprocess
import sys
import time
from typing import Any

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp.fleet import dock_row, measures
from arnold_ccpp.fleet.fleet import takes_region
from arnold_ccpp.fleet.sweep import RegionSweep

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
KEY = bytes(range(32))
TARGETS = {
    "coverage": 0.99,
    "approach": 1.0,
    "makespan": 1.05,
    "balance": 1.15,
    "idle_passes": 2.2,
    "idle_ages": 1.7,
    "predictor": 0.02,
    "plan_time": 2.0,
}


def machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip() + f", {os.cpu_count()} cores"
    except OSError:
        pass
    return platform.processor() or "unknown"


def workplaces(which: str) -> list[tuple[str, Any]]:
    out = [("rect20", ac.Workplace(20.0, 20.0, 0.5))]
    if which == "quick":
        return out
    names = None if which == "full" else {"office02"}
    for y in sorted(glob.glob(os.path.join(ROOT, "tests/data/maps/**/map.yaml"), recursive=True)):
        name = os.path.basename(os.path.dirname(y))
        if names is None or name in names:
            out.append((name, ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.2)))
    return out


def mark(ok: bool) -> str:
    return "met" if ok else "MISSED"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true")
    g.add_argument("--full", action="store_true")
    ap.add_argument("--planner", choices=("greedy", "sweep"), default="greedy")
    ap.add_argument("--no-table", action="store_true",
                    help="skip the table of plans (patrols, predictor and plan time only)")  # fmt: skip
    args = ap.parse_args()
    which = "quick" if args.quick else "full" if args.full else "default"
    ks = (2,) if args.quick else (2, 4, 8)
    planner: Any = ac.Greedy()
    keyed = True
    if args.planner == "sweep" or not takes_region(planner):
        if args.planner == "greedy":
            print("note: this build's Greedy.plan takes no region=; measuring the region sweep")
        planner, keyed = RegionSweep(), False
    key = KEY if keyed else None
    print(f"bench_fleet ({which}), arnold-ccpp {ac.__version__}, machine: {machine()}")
    print(f"planner: {planner.name}; command: python benches/bench_fleet.py"
          + {"quick": " --quick", "full": " --full", "default": ""}[which])  # fmt: skip
    print()
    hdr = (f"{'map':<12} {'k':>2} {'starts':<6} {'split':<6} {'cover':>6} {'coll':>4} "
           f"{'appr/sp':>7} {'mk/(L/k)':>8} {'balance':>7} {'detours':>7} {'sweep mk/(L/k)':>14} "
           f"{'unkeyed mk/(L/k)':>16} {'s':>5}")  # fmt: skip
    print(hdr)
    worst = {"coverage": 1.0, "approach": np.inf, "makespan": 0.0, "balance": 0.0, "collisions": 0}
    rows = []
    for name, ws in [] if args.no_table else workplaces(which):
        start = ws.default_start()
        single = planner.plan(ws, start, 0.99, key=key)
        L = float(single.path_length) / ac.fleet.fleet.speed_of(planner)
        splits = (
            ("darp", "kmeans") if name in ("rect20", "office02") or which == "full" else ("darp",)
        )
        for k in ks:
            for kind in ("spread", "dock"):
                starts = None if kind == "spread" else dock_row(ws, start, k)
                for sp in splits:
                    t0 = time.perf_counter()
                    fleet = ac.Fleet(k, planner, split=sp)
                    try:
                        res = fleet.plan(ws, starts, 0.99, key=key)
                    except ac.errors.ParameterError as exc:
                        print(f"{name:<12} {k:>2} {kind:<6} {sp:<6} refused: {exc}")
                        continue
                    secs = time.perf_counter() - t0
                    m = measures.measure(ws, res)
                    # Baselines on the same split (k = 4 only unless --full: they take long).
                    sweep_ratio, unk_ratio = f"{'-':>14}", f"{'-':>16}"
                    if which == "full" or k == 4 or which == "quick":
                        base = ac.Fleet(k, RegionSweep(), split=sp).plan(ws, res.starts)
                        sweep_ratio = f"{base.makespan / (L / k):14.3f}"
                        if keyed:
                            unk = ac.Fleet(k, planner, split=sp).plan(ws, res.starts, 0.99)
                            unk_ratio = f"{unk.makespan / (L / k):16.3f}"
                    ratio = m.makespan / (L / k)
                    print(f"{name:<12} {k:>2} {kind:<6} {sp:<6} {100 * m.union_coverage:6.2f} "
                          f"{m.collisions:>4} {m.closest_approach / res.spacing:7.3f} {ratio:8.3f} "
                          f"{m.balance:7.3f} {sum(res.detours):>7} {sweep_ratio} "
                          f"{unk_ratio} {secs:5.1f}", flush=True)  # fmt: skip
                    rows.append((name, k, kind, sp, m))
                    worst["coverage"] = min(worst["coverage"], m.union_coverage)
                    worst["approach"] = min(worst["approach"], m.closest_approach / res.spacing)
                    worst["makespan"] = max(worst["makespan"], ratio)
                    worst["balance"] = max(worst["balance"], m.balance)
                    worst["collisions"] += m.collisions
    print()
    print(
        "L = the single robot's path length with the same planner from the map's default "
        "start (time at speed 1); sweep = each robot sweeping its region on the same split"
    )
    # Patrols.
    ws = ac.Workplace(20.0, 20.0, 0.5)
    T = float(ac.Sweep().plan(ws, ws.default_start(), 1.0).path_length)
    print()
    print(f"fleet patrol on rect20, 2 passes (rounds) per robot, T = one sweep pass = {T:.1f}")
    idle_by: dict[str, float] = {}
    refused: list[str] = []
    strategies = ("ages", "passes") if isinstance(planner, ac.Greedy) else ("passes",)
    for strategy in strategies:
        for k in ks[:2]:
            try:
                res = ac.Fleet(k, planner).patrol(ws, key=key if keyed else None, passes=2,
                                                  strategy=strategy)  # fmt: skip
            except ac.errors.ParameterError as exc:
                print(f"  {strategy}, k = {k}: refused: {exc}")
                refused.append(f"{strategy}, k = {k}")
                continue
            pm = measures.patrol_measures(ws, res)
            ratio = pm.worst_idleness / (T / k)
            idle_by[strategy] = max(idle_by.get(strategy, 0.0), ratio)
            print(f"  {strategy}, k = {k}: worst idleness {ratio:.2f} T/k, average "
                  f"{pm.average_idleness / (T / k):.3f} T/k, {pm.unvisited} of {pm.places} "
                  "places unvisited")  # fmt: skip
    # Predictor.
    pred = None
    if keyed:
        fleet = ac.Fleet(2, planner)
        res = fleet.plan(ws, key=KEY)
        rates = measures.predictor(ws, fleet, res, KEY, references=3, horizon=20.0)
        pred = max(r.best for r in rates)
        print(f"informed predictor, rect20, k = 2, horizon 20, 3 references per robot: "
              f"{', '.join(f'{100 * r.best:.2f} %' for r in rates)}")  # fmt: skip
    # Plan time.
    ptime = None
    if which != "quick":
        wm = dict(workplaces("default"))["office02"]
        t0 = time.perf_counter()
        planner.plan(wm, wm.default_start(), 0.99, key=key)
        t_single = time.perf_counter() - t0
        t0 = time.perf_counter()
        ac.Fleet(8, planner).plan(wm, key=key)
        t_fleet = time.perf_counter() - t0
        ptime = t_fleet / t_single
        t0 = time.perf_counter()
        ac.Fleet(8, planner, rebalance=0).plan(wm, key=key)
        t_area = time.perf_counter() - t0
        print(f"plan time office02: single robot {t_single:.1f} s, fleet k = 8 {t_fleet:.1f} s "
              f"({ptime:.2f} x; {os.cpu_count()} cores); without the re-balancing moves "
              f"(rebalance=0) {t_area:.1f} s ({t_area / t_single:.2f} x)")  # fmt: skip
    print()
    print("targets:")
    if rows:  # the table's targets (not with --no-table)
        print(f"  union coverage >= 99 %: worst {100 * worst['coverage']:.2f} % "
              f"({mark(worst['coverage'] >= 0.99)}); collisions with the map: {worst['collisions']} "
              f"({mark(worst['collisions'] == 0)})")  # fmt: skip
        print(f"  closest approach >= spacing: worst {worst['approach']:.3f} spacing "
              f"({mark(worst['approach'] >= 1.0)})")  # fmt: skip
        print(f"  makespan / (L / k) <= 1.05: worst {worst['makespan']:.3f} "
              f"({mark(worst['makespan'] <= 1.05)})")  # fmt: skip
        print(f"  balance <= 1.15: worst {worst['balance']:.3f} ({mark(worst['balance'] <= 1.15)})")
    for strategy, bound in (("passes", 2.2), ("ages", 1.7)):
        if strategy in idle_by:
            w = idle_by[strategy]
            print(f"  patrol worst idleness <= {bound} T/k with {strategy}: {w:.2f} "
                  f"({mark(w <= bound)})")  # fmt: skip
    if refused:
        print(f"  patrols refused by the spacing rule: {'; '.join(refused)} (MISSED)")
    if pred is not None:
        print(f"  informed predictor <= 2 %: worst robot {100 * pred:.2f} % ({mark(pred <= 0.02)})")
    if ptime is not None:
        print(f"  plan time k = 8 on office02 <= 2 x single: {ptime:.2f} x ({mark(ptime <= 2.0)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
