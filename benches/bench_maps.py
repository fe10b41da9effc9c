"""Map workplaces against NumPy references in one run, on the largest shipped maps (600 x 600
pixels at 0.05 m, robot radius 0.2 m, cell 0.5 m) and the shipped field polygon:

- rasterisation: ``Workplace.from_polygon`` at 0.02 m (2.5 M pixels) against an even-odd test of
  every pixel centre, vectorised over pixels, one edge at a time;
- erosion + reachability: building the map workplace (distance transform, clear pixel centres,
  connected components, cell classes) against a NumPy erosion (the obstacle mask grown by every
  pixel offset whose square is within the radius of a centre) plus a breadth-first search in
  Python; the two erosions are checked equal;
- collisions: ``ws.collisions`` of a 20,000-step random walk against dense sampling (every
  segment at 1/10 pixel, each sample against the obstacle squares of its neighbourhood).

Run: ``python benches/bench_maps.py`` (prints times and ratios; nothing is asserted on time).
"""

from __future__ import annotations

import collections
import math
import os
import platform
import time
from pathlib import Path

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp import maps

DATA = Path(__file__).resolve().parent.parent / "tests" / "data" / "maps"


def best(f, repeat: int = 3) -> tuple[float, object]:
    out, t = None, math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        t = min(t, time.perf_counter() - t0)
    return t, out


def numpy_fill(
    rings: list[np.ndarray], origin: tuple[float, float], res: float, nx: int, ny: int
) -> np.ndarray:
    cx = origin[0] + (np.arange(nx) + 0.5) * res
    cy = origin[1] + (np.arange(ny) + 0.5) * res
    x, y = np.meshgrid(cx, cy)
    inside = np.zeros((ny, nx), dtype=bool)
    for ring in rings:
        a, b = ring[:-1], ring[1:]
        for (ax_, ay), (bx, by) in zip(a, b, strict=True):
            if ay == by:
                continue
            lo, hi = ((ax_, ay), (bx, by)) if ay < by else ((bx, by), (ax_, ay))
            m = (y >= lo[1]) & (y < hi[1])
            xc = lo[0] + (y - lo[1]) * (hi[0] - lo[0]) / (hi[1] - lo[1])
            inside ^= m & (xc > x)
    return inside


def numpy_erosion(cls: np.ndarray, res: float, r: float) -> np.ndarray:
    """Pixels whose centre is more than r from every non-free pixel square and the map's edge."""
    obst = cls != maps.FREE
    ny, nx = obst.shape
    k = int(math.ceil(r / res)) + 1
    pad = np.pad(obst, k, constant_values=True)  # outside the map is an obstacle
    near = np.zeros_like(obst)
    for dy in range(-k, k + 1):
        for dx in range(-k, k + 1):
            d = res * math.hypot(max(abs(dx) - 0.5, 0.0), max(abs(dy) - 0.5, 0.0))
            if d <= r:
                near |= pad[k + dy : k + dy + ny, k + dx : k + dx + nx]
    return ~near


def python_bfs(clear: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    ny, nx = clear.shape
    seen = np.zeros_like(clear)
    q = collections.deque([start])
    seen[start[1], start[0]] = True
    flat = clear.tolist()
    s = seen.tolist()
    while q:
        x, y = q.popleft()
        for u, w in ((x - 1, y), (x + 1, y), (x, y - 1), (x, y + 1)):
            if 0 <= u < nx and 0 <= w < ny and flat[w][u] and not s[w][u]:
                s[w][u] = True
                q.append((u, w))
    return np.array(s)


def numpy_collisions(ws: maps.MapWorkplace, path: np.ndarray) -> np.ndarray:
    """Segments with a sample within the radius of an obstacle square or the edge."""
    res, r, (ox, oy) = ws.resolution, ws.robot_radius, ws.origin
    cls = ws.pixel_classes() != maps.FREE
    ny, nx = cls.shape
    k = int(math.ceil(r / res)) + 1
    pad = np.pad(cls, k, constant_values=True)
    seg = np.diff(path, axis=0)
    m = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / (res / 10)).astype(int))
    idx = np.repeat(np.arange(len(seg)), m + 1)
    t = np.concatenate([np.linspace(0, 1, j + 1) for j in m])
    pts = path[idx] + t[:, None] * seg[idx]
    lx, ly = pts[:, 0] - ox, pts[:, 1] - oy
    ix, iy = np.floor(lx / res).astype(int), np.floor(ly / res).astype(int)
    bad = np.minimum.reduce([lx, nx * res - lx, ly, ny * res - ly]) <= r
    for dy in range(-k, k + 1):
        for dx in range(-k, k + 1):
            jx, jy = np.clip(ix + dx, -k, nx + k - 1), np.clip(iy + dy, -k, ny + k - 1)
            occ = pad[jy + k, jx + k]
            bx0, by0 = jx * res, jy * res
            ddx = np.maximum(np.maximum(bx0 - lx, 0), lx - (bx0 + res))
            ddy = np.maximum(np.maximum(by0 - ly, 0), ly - (by0 + res))
            bad |= occ & (np.hypot(ddx, ddy) <= r)
    hit = np.zeros(len(seg), dtype=bool)
    np.logical_or.at(hit, idx, bad)
    return np.flatnonzero(hit)


def free_walk(ws: maps.MapWorkplace, start: tuple[float, float], n: int) -> np.ndarray:
    """A random walk of 0.1 m steps that redraws its heading until a step is collision-free
    (the kind of path a planner hands the checker)."""
    rng = np.random.default_rng(0)
    pts = [np.array(start)]
    heading = 0.0
    while len(pts) <= n:
        heading += rng.normal(0, 0.3)
        q = pts[-1] + 0.1 * np.array([math.cos(heading), math.sin(heading)])
        if ws.is_collision_free(np.array([pts[-1], q])):
            pts.append(q)
        else:
            heading += rng.uniform(0, 2 * math.pi)
    return np.array(pts)


def main() -> None:
    print(f"arnold-ccpp {ac.__version__}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, numpy {np.__version__}")  # fmt: skip
    # Rasterisation.
    res = 0.02
    t_rust, ws = best(lambda: ac.Workplace.from_polygon(DATA / "field.geojson", cell=0.5,
                                                         resolution=res))  # fmt: skip
    rings = maps.polygons_of(DATA / "field.geojson")[0]
    ny, nx = ws.pixel_shape
    t_np, ref = best(lambda: numpy_fill(rings, ws.origin, res, nx, ny), repeat=1)
    same = np.array_equal(ref, ws.pixel_classes() == maps.FREE)
    print(f"rasterise field at {res} m ({nx * ny / 1e6:.1f} M pixels; includes the map build): "
          f"arnold-ccpp {t_rust * 1e3:.1f} ms, NumPy {t_np * 1e3:.0f} ms, "
          f"{t_np / t_rust:.0f}x; identical: {same}")  # fmt: skip
    for name in ("maze", "office02"):
        yaml = DATA / "mrpb" / name / "map.yaml"
        t_build, ws = best(lambda yaml=yaml: ac.Workplace.from_ros_map(yaml, cell=0.5,
                                                                         robot_radius=0.2))  # fmt: skip
        cls = ws.pixel_classes()
        t_ero, ero = best(lambda cls=cls: numpy_erosion(cls, 0.05, 0.2))
        same = np.array_equal(ero, ws.clear_pixels())
        iy, ix = np.argwhere(ero)[0]
        t_bfs, _ = best(lambda ero=ero, ix=ix, iy=iy: python_bfs(ero, (int(ix), int(iy))), 1)
        start = (ws.origin[0] + (ix + 0.5) * 0.05, ws.origin[1] + (iy + 0.5) * 0.05)
        t_reach, _ = best(lambda ws=ws, start=start: ws.reachability(start))
        print(f"{name} ({cls.shape[1]} x {cls.shape[0]}): load + erosion + components + cells "
              f"{t_build * 1e3:.0f} ms (then reachability from a start {t_reach * 1e3:.2f} ms); "
              f"NumPy erosion {t_ero * 1e3:.0f} ms + Python BFS {t_bfs * 1e3:.0f} ms = "
              f"{(t_ero + t_bfs) / (t_build + t_reach):.1f}x; erosions identical: {same}")  # fmt: skip
        path = free_walk(ws, start, 20_000)
        t_col, col = best(lambda ws=ws, path=path: ws.collisions(path))
        t_ref, ref = best(lambda ws=ws, path=path: numpy_collisions(ws, path), 1)
        agree = set(ref.tolist()) <= set(col.segment.tolist())
        print(f"  collisions of a 20,000-step random walk in the free space (0.1 m steps): arnold-ccpp "
              f"{t_col * 1e3:.1f} ms ({len(path) / t_col / 1e6:.2f} M segments/s), NumPy dense "
              f"sampling {t_ref * 1e3:.0f} ms, {t_ref / t_col:.0f}x; {len(col)} colliding "
              f"segments, every sampled one among them: {agree}")  # fmt: skip


if __name__ == "__main__":
    main()
