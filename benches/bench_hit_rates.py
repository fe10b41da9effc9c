"""How predictable the greedy planner is on the shipped maps, against the sweep baseline.

    python benches/bench_hit_rates.py [--maps maze,room02] [--starts 21] [--greedy '{"k": 100}']
        [--extra tests/data/maps/l_room/map.yaml ...]

For each MRPB map (cell 0.5 m, robot radius 0.2 m) and each start (``ws.suggest_start()`` and
``compare.map_starts(ws, starts - 1, 2019)``, the random starts of ``arnold-ccpp compare --map``),
plans with the greedy planner to 99 % of the reachable free cells, runs the boustrophedon sweep
to the same coverage, and measures both as ``compare`` does (``metrics.measure``: samples every
0.125 m, the adversary's look-ahead Δ = 2 m). Prints per map the medians over the starts of the
greedy's hit rates over the sweep's (constant velocity and Markov), of its length to 99 % over
the sweep's, and of both paths' hit rate against the adversary that keeps its better model
(``Metrics.hit_rate``), with the largest plan time and the greedy's collisions summed over the
starts. ``--greedy`` passes greedy options (JSON) to ``plan_coverage``; ``--extra`` adds other
maps (ROS map YAML, or GeoJSON polygons), planned the same way.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp import metrics
from arnold_ccpp.compare import map_starts

MAPS = Path(__file__).resolve().parents[1] / "tests" / "data" / "maps" / "mrpb"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--maps", default="maze,narrow_graph,office01add,office02,room02")
    ap.add_argument("--starts", type=int, default=21)
    ap.add_argument("--greedy", default="{}", help="greedy options as JSON (default: none)")
    ap.add_argument("--extra", nargs="*", default=[], help="more map files (.yaml or .geojson)")
    a = ap.parse_args()
    greedy = json.loads(a.greedy)
    robot = ac.ChaoticRobot()
    every = []
    files = [MAPS / name / "map.yaml" for name in a.maps.split(",") if name]
    for f in files + [Path(x) for x in a.extra]:
        name = f.parent.name if f.suffix == ".yaml" else f.stem
        load = ac.Workplace.from_polygon if f.suffix == ".geojson" else ac.Workplace.from_ros_map
        ws = load(f, cell=0.5, robot_radius=0.2)
        starts = [ws.suggest_start()] + [tuple(p) for p in map_starts(ws, a.starts - 1, 2019)]
        rows = []
        for s in starts:
            sweep = ac.boustrophedon(ws, s, target=0.99)
            ms = metrics.measure(ws, sweep, target=0.99, spacing=0.125, horizon=2.0)
            t = time.perf_counter()
            p = ac.plan_coverage(ws=ws, robot=robot, start=s, target=0.99, selection="greedy",
                                 **greedy)  # fmt: skip
            secs = time.perf_counter() - t
            mg = metrics.measure(ws, p.path, target=0.99, spacing=0.125, horizon=2.0)
            length = mg.length_to_target if mg.length_to_target is not None else np.inf
            rows.append((
                mg.hit_rate_velocity / ms.hit_rate_velocity,
                mg.hit_rate_markov, ms.hit_rate_markov,
                length / ms.length_to_target,
                mg.hit_rate, ms.hit_rate,
                secs, mg.collisions, p.status == "reached",
            ))  # fmt: skip
        every += rows
        hv, gm, sm, ln, gb, sb, tm, col, ok = (np.array(c) for c in zip(*rows, strict=True))
        print(
            f"{name:12s} over {len(rows)} starts: hit rate (constant velocity) / sweep's: median "
            f"{np.median(hv):.2f} (max {hv.max():.2f}); Markov hit rate: greedy {np.median(gm):.1%}, "
            f"sweep {np.median(sm):.1%}; length to 99 % / sweep's: median {np.median(ln):.2f} "
            f"(max {ln.max():.2f}); better model: greedy {np.median(gb):.1%}, sweep "
            f"{np.median(sb):.1%}; reached {ok.sum()}, collisions {col.sum()}, plan time max "
            f"{tm.max():.2f} s",
            flush=True,
        )
    hv = np.array([r[0] for r in every])
    print(f"all maps: hit rate (constant velocity) / sweep's median {np.median(hv):.2f}")


if __name__ == "__main__":
    main()
