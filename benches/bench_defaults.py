"""Does ``arnold-ccpp plan`` reach its target with the defaults on any rectangle? One plan per
workplace with nothing tuned (the CLI's defaults: greedy selection on the workplace-aware set,
target 90 %, start at the centre), the coverage reached and the time it took.

    python benches/bench_defaults.py                    # the README's table: 5x5, 50x50, 200x200
    python benches/bench_defaults.py --all              # also 7x13, 20x20 of cell 0.5, 80x30
    python benches/bench_defaults.py --selection nearest

Coverage, sections and iterations do not depend on the machine (every call is deterministic for
any thread count); the times do. Not a test: ``tools/check_docs.py`` compares the coverage
column with the README.
"""

from __future__ import annotations

import argparse
import time

import arnold_ccpp as ac

#: (width, height, cell): the README's rows, then the others.
CASES = [(5.0, 5.0, 1.0), (50.0, 50.0, 1.0), (200.0, 200.0, 1.0)]
MORE = [(7.0, 13.0, 1.0), (20.0, 20.0, 0.5), (80.0, 30.0, 1.0)]


def run_case(w: float, h: float, cell: float, selection: str = "greedy") -> dict[str, object]:
    """One default plan on a ``w x h`` workplace of ``cell`` cells, started at its centre."""
    ws, robot = ac.Workplace(w, h, cell), ac.ChaoticRobot()
    t0 = time.perf_counter()
    cands = ac.auto_candidates(ws, robot, selection)
    t1 = time.perf_counter()
    p = ac.plan_coverage(ws, robot, (w / 2, h / 2), 0.90, cands, selection=selection)
    t2 = time.perf_counter()
    ny, nx = ws.shape
    return {
        "cells": f"{nx} x {ny}",
        "status": p.status,
        "coverage": p.coverage,
        "sections": len(p.sections),
        "iterations": p.iterations,
        "candidates_s": t1 - t0,
        "plan_s": t2 - t1,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--all", action="store_true", help="also the other shapes")
    ap.add_argument("--selection", default="greedy", choices=("greedy", "nearest"))
    args = ap.parse_args()
    print(f"selection {args.selection}, target 90 %, start at the centre, defaults otherwise")
    print("| cells | coverage reached | sections | iterations | candidates (s) | plan (s) |")
    print("|---|---|---|---|---|---|")
    for w, h, c in CASES + (MORE if args.all else []):
        r = run_case(w, h, c, args.selection)
        print(f"| {r['cells']} | {r['coverage']:.2%} ({r['status']}) | {r['sections']:,} | "
              f"{r['iterations']:,} | {r['candidates_s']:.2f} | {r['plan_s']:.2f} |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
