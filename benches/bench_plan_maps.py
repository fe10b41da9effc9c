"""Planning on the shipped maps: time, collisions, transit share and length against the sweep.

    python benches/bench_plan_maps.py [--maps maze,room02] [--target 0.99] [--starts 1]
        [--selections greedy,nearest] [--max-section N] [--no-empty]

For each map (cell 0.5 m, robot radius 0.2 m) and each start (the first is the clear pixel
centre nearest the map's centre; further ones are random clear pixel centres from seed 0),
plans with the greedy (default) and the nearest planner to ``target`` and runs the sweep
baseline to the same coverage; prints one line per run, and with ``--starts`` > 1 the medians
over the starts per map and planner. Also times 99 % of an empty 80 x 80
workplace (cell 1) with the greedy. Timings are wall-clock on whatever machine runs it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import arnold_ccpp as ac

MAPS = Path(__file__).resolve().parents[1] / "tests" / "data" / "maps" / "mrpb"


def starts(ws: ac.Workplace, k: int) -> list[tuple[float, float]]:
    iy, ix = np.nonzero(ws.clear_pixels())
    local = np.column_stack([(ix + 0.5) * ws.resolution, (iy + 0.5) * ws.resolution])
    centre = np.array([ws.width / 2, ws.height / 2])
    first = local[np.argmin(np.hypot(*(local - centre).T))]
    rng = np.random.default_rng(0)
    pts = [first] + [local[i] for i in rng.choice(len(local), size=k - 1, replace=False)]
    return [tuple(map(float, p)) for p in ws.to_map(np.array(pts))]


def length(path: np.ndarray) -> float:
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--maps", default="maze,narrow_graph,office01add,office02,room02")
    ap.add_argument("--target", type=float, default=0.99)
    ap.add_argument("--starts", type=int, default=1)
    ap.add_argument("--selections", default="greedy,nearest")
    ap.add_argument("--max-section", type=int, default=None,
                    help="the greedy's max_section (default: the planner's)")  # fmt: skip
    ap.add_argument("--no-empty", action="store_true")
    a = ap.parse_args()
    robot = ac.ChaoticRobot()
    greedy = {} if a.max_section is None else {"max_section": a.max_section}
    for name in a.maps.split(","):
        ws = ac.Workplace.from_ros_map(MAPS / name / "map.yaml", cell=0.5, robot_radius=0.2)
        rows: dict[str, list[tuple[float, float, float, bool, int]]] = {}
        for s in starts(ws, a.starts):
            sweep = ac.boustrophedon(ws, s, target=a.target)
            ls = length(sweep)
            for sel in a.selections.split(","):
                kw = greedy if sel == "greedy" else {}
                t = time.perf_counter()
                p = ac.plan_coverage(ws=ws, robot=robot, start=s, target=a.target, selection=sel,
                                     **kw)  # fmt: skip
                dt = time.perf_counter() - t
                n_hit = len(ws.collisions(p.path).segment)
                share = p.transit_length / p.path_length
                rows.setdefault(sel, []).append(
                    (dt, p.path_length / ls, share, p.status == "reached", n_hit)
                )
                print(
                    f"{name:12s} start=({s[0]:.2f},{s[1]:.2f}) {sel:8s} {p.status:11s} "
                    f"coverage={p.coverage:.4f} collisions={n_hit} time={dt:.2f}s "
                    f"length={p.path_length:.0f}m transit={share:.2f} "
                    f"sweep={ls:.0f}m ratio={p.path_length / ls:.2f} sections={len(p.sections)} "
                    f"transits={len(p.transits)}",
                    flush=True,
                )
        if a.starts > 1:
            for sel, r in rows.items():
                t, ratio, share, ok, hits = (np.array(c) for c in zip(*r, strict=True))
                print(
                    f"{name:12s} {sel:8s} over {len(r)} starts: reached {int(ok.sum())}, "
                    f"collisions {int(hits.sum())}, median time {np.median(t):.2f}s "
                    f"(max {t.max():.2f}s), median length/sweep {np.median(ratio):.2f} "
                    f"(max {ratio.max():.2f}), median transit share {np.median(share):.2f}",
                    flush=True,
                )
    if not a.no_empty:
        ws = ac.Workplace(80.0, 80.0, 1.0)
        t = time.perf_counter()
        p = ac.plan_coverage(ws=ws, robot=robot, start=(40.0, 40.0), target=0.99,
                             selection="greedy", **greedy)  # fmt: skip
        print(
            f"empty 80x80 greedy to 0.99 (candidates and plan): {p.status} "
            f"time={time.perf_counter() - t:.2f}s length={p.path_length:.0f} "
            f"sections={len(p.sections)}"
        )


if __name__ == "__main__":
    main()
