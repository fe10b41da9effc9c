"""An independent NumPy reference of the method, written from docs/conventions.md, not the Rust.

Operation orders follow docs/conventions.md#model literally (``k1 = h f(s)``, ``k2 = h f(s + k1)``,
``s + (k1 + k2) / 2``), so the exact mode of the package must agree bit for bit.
"""

from __future__ import annotations

import numpy as np

HEADING = {"x": 0, "y": 1, "z": 2}


def rhs(s: np.ndarray, a: float, b: float, c: float, v: float, heading: str) -> np.ndarray:
    """Eq. 6 for states ``s`` of shape (..., 5)."""
    x, y, z = s[..., 0], s[..., 1], s[..., 2]
    th = s[..., HEADING[heading]]
    return np.stack(
        [
            a * np.sin(z) + c * np.cos(y),
            b * np.sin(x) + a * np.cos(z),
            c * np.sin(y) + b * np.cos(x),
            v * np.cos(th),
            v * np.sin(th),
        ],
        axis=-1,
    )


def initial_states(starts: np.ndarray, arnold_state) -> np.ndarray:
    starts = np.atleast_2d(np.asarray(starts, dtype=np.float64))
    s = np.zeros((len(starts), 5))
    if arnold_state == "start":
        s[:, 0:2] = starts
    elif arnold_state == "fixed":
        s[:, 0:3] = (4.0, 3.5, 0.0)
    else:
        s[:, 0:3] = arnold_state
    s[:, 3:5] = starts
    return s


def states(
    starts,
    n: int,
    *,
    a=1.0,
    b=0.5,
    c=0.5,
    v=1.0,
    h=0.1,
    heading="z",
    integrator="heun",
    arnold_state="start",
) -> np.ndarray:
    """States of every start after each step: shape (n + 1, k, 5), vectorised over starts."""
    s = initial_states(starts, arnold_state)
    out = np.empty((n + 1, *s.shape))
    out[0] = s
    for i in range(1, n + 1):
        s = step(s, a=a, b=b, c=c, v=v, h=h, heading=heading, integrator=integrator)
        out[i] = s
    return out


def step(s, *, a=1.0, b=0.5, c=0.5, v=1.0, h=0.1, heading="z", integrator="heun") -> np.ndarray:
    """One integration step of states ``s`` (..., 5)."""

    def f(u):
        return rhs(u, a, b, c, v, heading)

    if integrator == "heun":
        k1 = h * f(s)
        k2 = h * f(s + k1)
        return s + (k1 + k2) / 2.0
    if integrator == "rk4":
        half = h / 2.0
        k1 = f(s)
        k2 = f(s + half * k1)
        k3 = f(s + half * k2)
        k4 = f(s + h * k3)
        return s + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return s + h * f(s)


def mirror_position(start, n: int, until_reflections=None, width=20.0, height=20.0, **kw):
    """Mirror mapping, position mode (docs/conventions.md#mirror-mapping), one step at a time.

    After each step a position outside ``[0, width] × [0, height]`` is reflected across the wall it crossed
    (repeatedly, for steps longer than Ω), one reflection per reflecting; the flow's state and
    the heading keep their values. Returns (path ``(iterations + 1, 2)``, reflection steps).
    """
    s = initial_states(np.asarray([start], dtype=np.float64), kw.pop("arnold_state", "start"))[0]
    path, steps = [s[3:5].copy()], []
    for i in range(1, n + 1):
        if until_reflections is not None and len(steps) >= until_reflections:
            break
        s = step(s, **kw)
        for k, length in ((3, width), (4, height)):
            while not 0.0 <= s[k] <= length:
                s[k] = -s[k] if s[k] < 0.0 else 2.0 * length - s[k]
                steps.append(i)
        path.append(s[3:5].copy())
    return np.array(path), steps


def trajectory(start, n: int, **kw) -> np.ndarray:
    return states(np.asarray([start]), n, **kw)[:, 0, 3:5]


def compress(path: np.ndarray, w: float, h: float) -> np.ndarray:
    out = np.empty_like(path, dtype=np.float64)
    for k, length in enumerate((w, h)):
        col = path[:, k]
        lo, hi = col.min(), col.max()
        out[:, k] = (col - lo) / (hi - lo) * length if hi > lo else length / 2.0
    return out


def cells(path: np.ndarray, w: float, h: float, cell: float) -> np.ndarray:
    """Row-major cell index per point, -1 outside Ω."""
    nx = max(1, int(np.ceil(w / cell - 1e-9)))
    ny = max(1, int(np.ceil(h / cell - 1e-9)))
    x, y = path[:, 0], path[:, 1]
    inside = (x >= 0) & (x <= w) & (y >= 0) & (y <= h)
    ix = np.minimum(np.floor(np.where(inside, x, 0) / cell).astype(np.int64), nx - 1)
    iy = np.minimum(np.floor(np.where(inside, y, 0) / cell).astype(np.int64), ny - 1)
    return np.where(inside, iy * nx + ix, -1), nx, ny


def coverage(path, w=20.0, h=20.0, cell=1.0) -> float:
    idx, nx, ny = cells(np.asarray(path, dtype=np.float64), w, h, cell)
    return len(np.unique(idx[idx >= 0])) / (nx * ny)


def coverage_curve(path, w=20.0, h=20.0, cell=1.0) -> np.ndarray:
    idx, nx, ny = cells(np.asarray(path, dtype=np.float64), w, h, cell)
    seen: set[int] = set()
    out = np.empty(len(idx))
    for i, c in enumerate(idx):
        if c >= 0:
            seen.add(int(c))
        out[i] = len(seen) / (nx * ny)
    return out


def visit_counts(path, w=20.0, h=20.0, cell=1.0) -> np.ndarray:
    idx, nx, ny = cells(np.asarray(path, dtype=np.float64), w, h, cell)
    return np.bincount(idx[idx >= 0], minlength=nx * ny).reshape(ny, nx)


def contract(path: np.ndarray, target, w=20.0, h=20.0):
    """Per axis, shrink towards 0 if the start is past the target, else towards the wall.

    docs/conventions.md#contraction.
    """
    out = np.empty_like(path, dtype=np.float64)
    factors = []
    for k, length in enumerate((w, h)):
        s, e, col = path[0, k], target[k], path[:, k]
        if s > e:
            f = e / s
            out[:, k] = f * col
        elif s < e:
            f = (length - e) / (length - s)
            out[:, k] = length - f * (length - col)
        else:
            f = 1.0
            out[:, k] = col
        factors.append(f)
    out[0] = target
    return np.clip(out, 0, [w, h]), tuple(factors)


def build_candidates(starts, horizons, threshold, w=20.0, h=20.0, cell=1.0, **kw):
    """Algorithm 1, vectorised integration, plain loops for the records."""
    starts = np.asarray(starts, dtype=np.float64)
    traj = states(starts, max(horizons), **kw)[:, :, 3:5]
    records = []
    for j in range(len(starts)):
        first = True
        for n in horizons:
            mapped = compress(traj[: n + 1, j], w, h)
            cov = coverage(mapped, w, h, cell)
            if first and cov < threshold:
                break
            first = False
            records.append((tuple(starts[j]), n, tuple(mapped[0]), tuple(mapped[-1]), cov))
    return records


def footprint_cells(path, r, w=20.0, h=20.0, cell=1.0, samples=400):
    """Cells whose closed box lies within ``r`` of the polyline, by dense sampling of each segment.

    Returns (covered, ambiguous): boolean (ny, nx) arrays; ``ambiguous`` marks cells whose sampled
    distance is within the sampling error of ``r`` (the caller skips them).
    """
    nx = max(1, int(np.ceil(w / cell - 1e-9)))
    ny = max(1, int(np.ceil(h / cell - 1e-9)))
    path = np.asarray(path, dtype=np.float64)
    if len(path) == 1:
        pts, err = path, 0.0
    else:
        t = np.linspace(0.0, 1.0, samples)[:, None, None]
        pts = (path[:-1] + t * (path[1:] - path[:-1])).reshape(-1, 2)
        err = np.hypot(*np.diff(path, axis=0).T).max() / (samples - 1) / 2
    x0 = np.arange(nx) * cell
    y0 = np.arange(ny) * cell
    x1 = np.minimum(x0 + cell, w)
    y1 = np.minimum(y0 + cell, h)
    best = np.full((ny, nx), np.inf)
    for p in pts:
        dx = np.maximum(np.maximum(x0 - p[0], 0.0), p[0] - x1)
        dy = np.maximum(np.maximum(y0 - p[1], 0.0), p[1] - y1)
        best = np.minimum(best, np.hypot(dx[None, :], dy[:, None]))
    return best <= r, np.abs(best - r) <= err + 1e-12
