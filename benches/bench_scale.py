"""Planning on large maps: time and peak memory per reachable cell.

    python benches/bench_scale.py [--quick] [--tiles 1,2,4] [--warehouse 100x200]
        [--target 0.9] [--key-passes 0]

Cases (each planned by ``ac.Greedy().plan(ws, target=...)`` from the map's default start, in a
child process of its own so that its peak RSS is its own):

- ``office02 NxN``: the shipped office02 map (0.05 m pixels, cell 0.5 m, robot radius 0.2 m)
  tiled N x N, each pair of neighbouring tiles joined by a 1.2 m wide opening carved between a
  reachable cell of one tile and a reachable cell of the other on the same row (column), so that
  every tile's largest region is reachable from every other.
- ``warehouse WxH``: a generated W x H m warehouse at 0.1 m pixels and 0.5 m cells: racks of
  shelves 1.2 m deep in pairs, 3 m aisles between the pairs, a 4 m cross aisle every 20 m and a
  4 m lane along every wall.

Per case it prints the reachable cells, the time of the plan (candidates included: the
planner's first plan builds them), the time per reachable cell, the child's peak RSS (its
``ru_maxrss``, whole process: Python and NumPy included) and that per reachable cell. With
``--key-passes K`` it also times K keyed plans of the same workplace after the first (a keyed
plan runs its own candidate search). ``--quick``: office02 1 x 1 and a 20 x 20 m warehouse only
(a smoke test). Timings are wall-clock on whatever machine runs it; the machine is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import arnold_ccpp as ac

MAP = Path(__file__).resolve().parents[1] / "tests" / "data" / "maps" / "mrpb" / "office02"
CELL, RADIUS = 0.5, 0.2


def read_pgm(path: Path) -> np.ndarray:
    """A binary (P5) PGM as uint8 rows, top row first (as stored)."""
    data = path.read_bytes()
    fields: list[bytes] = []
    pos = 0
    while len(fields) < 4:
        while data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end : end + 1].isspace():
            end += 1
        fields.append(data[pos:end])
        pos = end
    assert fields[0] == b"P5" and int(fields[3]) < 256, "an 8-bit binary PGM"
    w, h = int(fields[1]), int(fields[2])
    return np.frombuffer(data, np.uint8, w * h, pos + 1).reshape(h, w)


def office_tile() -> tuple[np.ndarray, float]:
    """office02 as ROS occupancy values (row 0 at the bottom) and its resolution."""
    meta = dict(
        line.split(":", 1) for line in (MAP / "map.yaml").read_text().splitlines() if ":" in line
    )
    res = float(meta["resolution"])
    occ_t, free_t = float(meta["occupied_thresh"]), float(meta["free_thresh"])
    img = read_pgm(MAP / meta["image"].strip())[::-1]
    p = (255.0 - img) / 255.0  # negate: 0
    out = np.full(img.shape, -1, dtype=np.int8)
    out[p > occ_t] = 100
    out[p < free_t] = 0
    return out, res


def tiled_office(n: int) -> tuple[np.ndarray, float]:
    """office02 tiled n x n with an opening between every pair of neighbouring tiles."""
    tile, res = office_tile()
    ty, tx = tile.shape
    ws = ac.Workplace.from_array(tile, res, cell=CELL, robot_radius=RADIUS)
    reach = ws.reachability(ws.default_start()).status == 0  # (cy, cx) over the tile's cells
    per = round(CELL / res)  # pixels per cell
    half = round(0.6 / res)  # the opening: 1.2 m wide
    big = np.tile(tile, (n, n))
    rows = [r for r in range(reach.shape[0]) if reach[r].any()]
    cols = [c for c in range(reach.shape[1]) if reach[:, c].any()]
    # The row (column) whose reachable cells come nearest the tile's two sides.
    r = min(rows, key=lambda r: (np.flatnonzero(reach[r])[0] + reach.shape[1] - 1
                                 - np.flatnonzero(reach[r])[-1], r))  # fmt: skip
    c = min(cols, key=lambda c: (np.flatnonzero(reach[:, c])[0] + reach.shape[0] - 1
                                 - np.flatnonzero(reach[:, c])[-1], c))  # fmt: skip
    lo_x, hi_x = np.flatnonzero(reach[r])[[0, -1]]
    lo_y, hi_y = np.flatnonzero(reach[:, c])[[0, -1]]
    cy, cx = r * per + per // 2, c * per + per // 2  # pixel row / column of those cell centres
    for i in range(n):
        for j in range(n):
            oy, ox = i * ty, j * tx
            if j + 1 < n:  # east: from this tile's last reachable cell to the next one's first
                x0, x1 = ox + hi_x * per + per // 2, ox + tx + lo_x * per + per // 2
                big[oy + cy - half : oy + cy + half, x0 : x1 + 1] = 0
            if i + 1 < n:  # north
                y0, y1 = oy + hi_y * per + per // 2, oy + ty + lo_y * per + per // 2
                big[y0 : y1 + 1, ox + cx - half : ox + cx + half] = 0
    return big, res


def warehouse(width: float, height: float, res: float = 0.1) -> np.ndarray:
    """A W x H m warehouse (bool, True occupied, row 0 at the bottom): outer wall, racks of
    back-to-back shelves (2 x 1.2 m deep) along y with 3 m aisles, a 4 m cross aisle every
    20 m and a 4 m lane along each wall."""
    nx, ny = round(width / res), round(height / res)
    occ = np.zeros((ny, nx), dtype=bool)
    wall = round(0.2 / res)
    occ[:wall], occ[-wall:], occ[:, :wall], occ[:, -wall:] = True, True, True, True
    lane, depth, aisle, cross, bay = 4.0, 2.4, 3.0, 4.0, 20.0
    x = lane
    while x + depth <= width - lane:
        y = lane
        while y < height - lane:
            y1 = min(y + bay - cross, height - lane)
            occ[round(y / res) : round(y1 / res), round(x / res) : round((x + depth) / res)] = True
            y += bay
        x += depth + aisle
    return occ


def run_case(case: dict) -> dict:
    """One case, in this (child) process."""
    t0 = time.perf_counter()
    if case["kind"] == "office":
        occ, res = tiled_office(case["n"])
        ws = ac.Workplace.from_array(occ, res, cell=CELL, robot_radius=RADIUS,
                                     max_pixels=max(16_000_000, occ.size))  # fmt: skip
    else:
        occ = warehouse(case["w"], case["h"])
        ws = ac.Workplace.from_array(occ, 0.1, cell=CELL, robot_radius=RADIUS)
    start = ws.default_start()
    cells = ws.reachability(start).n_reachable
    t_map = time.perf_counter() - t0
    greedy = ac.Greedy()
    t = time.perf_counter()
    plan = greedy.plan(ws, target=case["target"])
    dt = time.perf_counter() - t
    keyed = []
    for i in range(case["key_passes"]):
        key = ac.keys.derive(ac.keys.Key(bytes(range(32))), "bench/scale", i)
        t = time.perf_counter()
        greedy.plan(ws, target=case["target"], key=key)
        keyed.append(time.perf_counter() - t)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return {"cells": cells, "map_s": t_map, "plan_s": dt, "coverage": plan.coverage,
            "status": plan.status, "sections": len(plan.sections), "rss": rss,
            "keyed_s": keyed, "pixels": int(occ.size)}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="two small cases (a smoke test)")
    ap.add_argument("--tiles", default="1,2,4", help="office02 tilings N (N x N), comma-separated")
    ap.add_argument("--warehouse", default="100x200", help="W x H in metres ('' for none)")
    ap.add_argument("--target", type=float, default=0.9)
    ap.add_argument("--key-passes", type=int, default=0)
    ap.add_argument("--case", help=argparse.SUPPRESS)  # internal: run one case (JSON) and exit
    a = ap.parse_args()
    if a.case:
        print(json.dumps(run_case(json.loads(a.case))))
        return
    cpu = next((ln.split(":", 1)[1].strip() for ln in Path("/proc/cpuinfo").read_text()
                .splitlines() if ln.startswith("model name")), platform.processor())  # fmt: skip
    print(f"arnold-ccpp {ac.__version__}, {cpu}, {os.cpu_count()} CPUs, "
          f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}, "
          f"ARNOLD_SIMD={os.environ.get('ARNOLD_SIMD', 'unset')}; target={a.target} "
          f"key_passes={a.key_passes} quick={a.quick}")  # fmt: skip
    tiles = [1] if a.quick else [int(n) for n in a.tiles.split(",") if n]
    whs = ["20x20"] if a.quick else [w for w in a.warehouse.split(",") if w]
    cases = [{"kind": "office", "n": n, "name": f"office02 {n}x{n}"} for n in tiles]
    for w in whs:
        wd, ht = (float(v) for v in w.split("x"))
        cases.append({"kind": "warehouse", "w": wd, "h": ht, "name": f"warehouse {w} m"})
    print(f"{'case':22s} {'cells':>7s} {'plan s':>8s} {'ms/cell':>8s} {'peak MB':>8s} "
          f"{'KB/cell':>8s} {'coverage':>8s} {'sections':>8s}  keyed s")  # fmt: skip
    for case in cases:
        case |= {"target": a.target, "key_passes": a.key_passes}
        out = subprocess.run([sys.executable, __file__, "--case", json.dumps(case)],
                             check=True, capture_output=True, text=True)  # fmt: skip
        r = json.loads(out.stdout.strip().splitlines()[-1])
        keyed = " ".join(f"{s:.2f}" for s in r["keyed_s"])
        print(f"{case['name']:22s} {r['cells']:7d} {r['plan_s']:8.2f} "
              f"{1e3 * r['plan_s'] / r['cells']:8.3f} {r['rss'] / 1e6:8.0f} "
              f"{r['rss'] / 1e3 / r['cells']:8.1f} {r['coverage']:8.4f} {r['sections']:8d}  "
              f"{keyed}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
