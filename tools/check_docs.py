"""Re-derives the numbers the README states and fails if the README says something else.

    python tools/check_docs.py            # every check (about a minute on 2 cores)
    python tools/check_docs.py --list     # what is checked

Each check runs the command or call the README names, formats the result the way the README
prints it and looks for that text in README.md. A change to the code that moves a number makes
this fail until the README is regenerated. Whitespace (line breaks) is not compared. Not checked here (too slow for CI, regenerate by
hand with the command the README gives): the comparison tables of ``arnold-ccpp compare`` (20
random starts; the rectangle's and the office01add map's, docs/compare-on-maps.md), docs/paper-reproduction.md (``arnold-ccpp reproduce``, about a minute and a
half) and every timing (machine-dependent).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import tempfile
from collections.abc import Callable

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp import cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "benches"))


def _pct(x: float) -> str:
    return f"{100 * x:.2f} %"


def mission_first_command() -> list[str]:
    """The README's first command: the paper's mission with the CLI's defaults (greedy)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "paper-mission")
        with contextlib.redirect_stdout(io.StringIO()):
            status = cli.main(["plan", "--out", out, "--quiet"])
        assert status == 0, f"arnold-ccpp plan exited {status}"
        with open(os.path.join(out, "report.json")) as fh:
            r = json.load(fh)
    return [
        f"{r['n_sections']} sections, {r['iterations']:,} iterations, {_pct(r['coverage'])}, "
        f"path length {r['path_length']:.1f}"
    ]


def mission_paper_planner() -> list[str]:
    """The paper's planner on the paper's set (both sin/cos modes give the same plan)."""
    out = []
    for mode in ("fast", "exact"):
        ws, robot = ac.Workplace(), ac.ChaoticRobot(mode=mode)
        p = ac.plan_coverage(
            ws, robot, (10.0, 10.0), 0.90, ac.build_candidates(ws, robot), selection="nearest"
        )
        out.append(f"{len(p.sections)} sections, n = {p.iterations:,}, {_pct(p.coverage)}")
    assert out[0] == out[1], f"fast and exact plans differ: {out}"
    return out[:1]


def fast_mode_candidates() -> list[str]:
    """How many of the paper's candidate coverages fast mode changes."""
    ws = ac.Workplace()
    sets = {
        m: ac.build_candidates(ws, ac.ChaoticRobot(mode=m), threshold=0.0)
        for m in ("fast", "exact")
    }
    f, e = sets["fast"], sets["exact"]
    assert len(f) == len(e)
    changed = int(np.count_nonzero(f.coverage != e.coverage))
    return [f"{changed} of {len(f):,} records at threshold 0"]


def modes_on_long_trajectories() -> list[str]:
    """Mirror mapping of the paper's mission in both sin/cos modes, and the greedy plan (same in
    both)."""
    ws = ac.Workplace()
    runs = {
        m: ac.mirror_mapping(ws, ac.ChaoticRobot(mode=m), (10.0, 10.0), 7121, "position")
        for m in ("fast", "exact")
    }
    f, e = runs["fast"], runs["exact"]
    plans = [
        ac.plan_coverage(ws, ac.ChaoticRobot(mode=m), (10.0, 10.0), 0.90, selection="greedy")
        for m in ("fast", "exact")
    ]
    g = [
        f"{len(p.sections)} sections, {p.iterations:,} iterations, {_pct(p.coverage)}"
        for p in plans
    ]
    assert g[0] == g[1], f"fast and exact greedy plans differ: {g}"
    return [
        f"{f.reflections:,} reflections and {_pct(f.coverage)} in fast mode, "
        f"{e.reflections:,} and {_pct(e.coverage)} in exact",
        f"the same {g[0]} for the greedy one in both modes",
    ]


def defaults_table() -> list[str]:
    """The rows of benches/bench_defaults.py without their timings."""
    from bench_defaults import CASES, run_case

    rows = []
    for w, h, c in CASES:
        r = run_case(w, h, c)
        rows.append(
            f"| {r['cells']} | {r['coverage']:.2%} ({r['status']}) | {r['sections']:,} | "
            f"{r['iterations']:,} |"
        )
    return rows


CHECKS: dict[str, Callable[[], list[str]]] = {
    "the first command's result": mission_first_command,
    "the paper's planner on the paper's mission": mission_paper_planner,
    "fast mode's changes to the paper's candidate set": fast_mode_candidates,
    "fast and exact mode on long trajectories": modes_on_long_trajectories,
    "the defaults table (benches/bench_defaults.py)": defaults_table,
}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--list", action="store_true")
    args = ap.parse_args()
    if args.list:
        print("\n".join(CHECKS))
        return 0
    with open(os.path.join(ROOT, "README.md")) as fh:
        readme = " ".join(fh.read().split())  # line breaks and indentation do not matter
    failed = 0
    for name, check in CHECKS.items():
        for text in check():
            if " ".join(text.split()) in readme:
                print(f"ok      {name}: {text}")
            else:
                failed += 1
                print(f"DIFFERS {name}: the code gives {text!r}, which README.md does not say")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
