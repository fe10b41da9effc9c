"""Computations of the study that are not part of the package's method: the paper's Eq. 8 as
printed, and measures of a path's shape."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..planner import Plan
from ..workplace import Workplace


def eq8_literal_trajectory(
    state: tuple[float, float, float, float, float],
    n: int,
    *,
    h: float = 0.1,
    abc: tuple[float, float, float] = (1.0, 0.5, 0.5),
    v: float = 1.0,
) -> np.ndarray:
    """The paper's Eqs. 8–9 implemented *literally*, typos included (``K1^y``, ``K1^z`` use the
    wrong variables; every ``K2`` stage is offset by ``K1^z``). Not the model
    (docs/conventions.md#model): only for the reproduction study. ``state = (x, y, z, xr, yr)``;
    returns positions ``(n + 1, 2)``."""
    a, b, c = abc
    x, y, z, xr, yr = (float(s) for s in state)
    out = np.empty((n + 1, 2))
    out[0] = xr, yr
    for i in range(n):
        k1x = h * (a * math.sin(z) + c * math.cos(y))
        k1y = h * (b * math.sin(z) + a * math.cos(y))
        k1z = h * (c * math.sin(z) + b * math.cos(y))
        k1xr, k1yr = h * v * math.cos(z), h * v * math.sin(z)
        k2x = h * (a * math.sin(z + k1z) + c * math.cos(y + k1z))
        k2y = h * (b * math.sin(x + k1z) + a * math.cos(z + k1z))
        k2z = h * (c * math.sin(y + k1z) + b * math.cos(x + k1z))
        k2xr, k2yr = h * v * math.cos(z + k1z), h * v * math.sin(z + k1z)
        x, y, z = x + 0.5 * (k1x + k2x), y + 0.5 * (k1y + k2y), z + 0.5 * (k1z + k2z)
        xr, yr = xr + 0.5 * (k1xr + k2xr), yr + 0.5 * (k1yr + k2yr)
        out[i + 1] = xr, yr
    return out


def wall_fraction(ws: Workplace, path: np.ndarray, margin: float = 1.0) -> float:
    """Fraction of the points of ``path`` within ``margin`` of the boundary of Ω."""
    p = np.asarray(path)
    d = np.minimum.reduce([p[:, 0], ws.width - p[:, 0], p[:, 1], ws.height - p[:, 1]])
    return float(np.mean(d < margin))


def winding_turns(ws: Workplace, path: np.ndarray) -> float:
    """Turns ``path`` makes around the centre of Ω (positive: counter-clockwise)."""
    p = np.asarray(path)
    ang = np.unwrap(np.arctan2(p[:, 1] - ws.height / 2, p[:, 0] - ws.width / 2))
    return float((ang[-1] - ang[0]) / (2 * math.pi))


def on_boundary(ws: Workplace, pts: np.ndarray) -> np.ndarray:
    """Whether each point lies exactly on ∂Ω."""
    p = np.asarray(pts)
    return (p[:, 0] == 0) | (p[:, 0] == ws.width) | (p[:, 1] == 0) | (p[:, 1] == ws.height)


def sample_stats(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (n − 1)."""
    a = np.asarray(values, dtype=np.float64)
    return float(a.mean()), float(a.std(ddof=1))


def plan_summary(ws: Workplace, p: Plan) -> dict[str, Any]:
    """The numbers of a plan the study reports."""
    zero = [i for i, s in enumerate(p.sections) if min(s.factors) == 0.0]
    return {
        "status": p.status,
        "reason": p.reason,
        "sections": len(p.sections),
        "iterations": p.iterations,
        "reached_at": p.reached_at,
        "coverage": p.coverage,
        "path_length": p.path_length,
        "sections_with_zero_factor": len(zero),
        "first_zero_factor_section": zero[0] + 1 if zero else None,
        "end": [float(v) for v in p.path[-1]],
        "end_on_boundary": bool(on_boundary(ws, p.path[-1:])[0]),
    }
