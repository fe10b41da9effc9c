"""Metrics of a coverage path, the same for every planner: coverage against iterations and path
length, cost to the target, revisits, evenness and unpredictability.

Planners move with different step lengths (a greedy plan's mapped steps are about 0.4 long, the
raw robot's 0.1), so everything that counts visits or looks ahead is measured on the path
**resampled by arc length**: sample ``i`` is the point at path length ``i · spacing`` (linear
interpolation between the path's points), and the adversary's look-ahead ``horizon`` (Δ) is a path
length too, ``m = round(horizon / spacing)`` samples. Defaults: ``spacing = 0.25``, ``horizon =
2.0`` (a quarter of a cell and two cells of the paper's 1 × 1 grid).

Definitions (``path`` is cut at the point where the coverage first reaches the target, or taken
whole if it never does, so planners that overshoot are not charged for it):

- **coverage curve**: point coverage (docs/conventions.md#coverage) after each point; against
  iterations (point index) and against the path length up to that point.
- **iterations / length to target**: the first point index whose coverage reaches the target and
  the path length up to it (``None`` if never).
- **visits**: a visit to a cell is a maximal run of consecutive samples inside it.
  ``revisits`` = visits per visited cell (1 means every cell was entered once);
  ``evenness_cv`` = coefficient of variation (population standard deviation / mean) of the visit
  counts over *all* cells of the workplace (0 is perfectly even).
- **transition entropy**: the moves between consecutive visits, ``(Δix, Δiy)`` in cells, and the
  plug-in conditional entropy ``H(move_t | move_{t-1})`` in bits per move. Pooling moves over
  cells keeps the estimate meaningful on paths that enter each cell only once or twice
  (0: the next move is fixed by the last one, as along a straight sweep lane).
- **adversary hit rates**: at every sample ``t`` (with ``1 <= t`` and ``t + m`` on the path) an
  online adversary that has seen samples ``0..=t`` guesses the cell of sample ``t + m``:
  ``velocity``: constant-velocity extrapolation ``s_t + m (s_t − s_{t−1})`` (clamped to Ω);
  ``markov``: a first-order Markov model learnt online from the pairs ``(c_i, c_{i+m})`` with
  ``i + m <= t`` — it guesses the cell most often seen ``m`` samples after the current cell
  (ties: the latest seen), or the current cell if it has none. ``hit_rate`` is the better of the
  two (the adversary keeps its best model).
- **lyapunov**: the largest Lyapunov exponent of the path's generator, per unit time, as the
  caller supplies it: for a chaotic path, :func:`generator_lyapunov` of the flow states that
  generated it (a plan's sections weighted by their iterations; a mirror run's one state); 0 for a
  sweep; ``None`` for a random process. Starts in a regular island of the Arnold flow give about 0.
"""

from __future__ import annotations

from collections.abc import Iterable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate as v
from .analysis import lyapunov_exponents
from .robot import ChaoticRobot
from .workplace import Workplace

#: Arc length between two samples (path-length units).
DEFAULT_SPACING = 0.25
#: The adversary's look-ahead Δ (path-length units).
DEFAULT_HORIZON = 2.0


def cumulative_length(path: np.ndarray) -> np.ndarray:
    """Path length up to each point: float64 ``(N,)``, starting at 0."""
    seg = np.hypot(*np.diff(path, axis=0).T) if len(path) > 1 else np.zeros(0)
    return np.concatenate([[0.0], np.cumsum(seg)])


def resample(path: Any, spacing: float) -> np.ndarray:
    """The points at path length ``0, spacing, 2·spacing, …`` (up to the total length), by linear
    interpolation between the path's points: float64 ``(M, 2)``, row 0 the first point."""
    pts = v.points("path", path)
    d = v.real("spacing", spacing, positive=True)
    # Drop zero-length steps so the arc-length parameter is strictly increasing.
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    pts = pts[keep]
    s = cumulative_length(pts)
    if len(pts) == 1:
        return pts.copy()
    at = np.arange(int(np.floor(s[-1] / d + 1e-9)) + 1) * d
    return np.column_stack([np.interp(at, s, pts[:, 0]), np.interp(at, s, pts[:, 1])])


def cell_xy(ws: Workplace, pts: np.ndarray) -> np.ndarray:
    """Cell column and row ``(ix, iy)`` of each point (points must lie in Ω; the far edge belongs
    to the last cell, as in the core): int64 ``(M, 2)``."""
    nx = ws.shape[1]
    idx = ws.cell_indices(pts)
    return np.column_stack([idx % nx, idx // nx])


def visit_sequence(ws: Workplace, samples: np.ndarray) -> np.ndarray:
    """The cells ``(ix, iy)`` of the successive visits: consecutive samples in one cell are one
    visit. int64 ``(V, 2)``."""
    xy = cell_xy(ws, samples)
    if len(xy) == 0:
        return xy
    new = np.concatenate([[True], np.any(np.diff(xy, axis=0) != 0, axis=1)])
    return xy[new]


def visit_stats(ws: Workplace, visits: np.ndarray) -> tuple[float, float]:
    """``(revisits, evenness_cv)`` of a visit sequence: visits per visited cell, and the
    coefficient of variation of the visit counts over all cells."""
    ny, nx = ws.shape
    counts = np.bincount(visits[:, 1] * nx + visits[:, 0], minlength=nx * ny).astype(np.float64)
    visited = int(np.count_nonzero(counts))
    revisits = float(counts.sum() / visited) if visited else 0.0
    mean = counts.mean()
    return revisits, float(counts.std() / mean) if mean > 0 else 0.0


def _entropy(codes: np.ndarray) -> float:
    _, n = np.unique(codes, return_counts=True)
    p = n / n.sum()
    return float(-(p * np.log2(p)).sum())


def transition_entropy(visits: np.ndarray) -> float:
    """``H(move_t | move_{t-1})`` in bits, the moves being the cell steps between consecutive
    visits (plug-in estimate); 0 with fewer than two moves."""
    moves = np.diff(visits, axis=0)
    if len(moves) < 2:
        return 0.0
    # One integer per move, and per pair of consecutive moves.
    span = int(np.abs(moves).max()) * 2 + 1
    code = (moves[:, 0] + span // 2) * span + (moves[:, 1] + span // 2)
    pairs = code[:-1] * span * span + code[1:]
    return max(0.0, _entropy(pairs) - _entropy(code[:-1]))


def hit_rates(ws: Workplace, samples: np.ndarray, lookahead: int) -> tuple[float, float, int]:
    """``(velocity, markov, predictions)``: the hit rates of the two online adversaries guessing
    the cell ``lookahead`` samples ahead (see the module documentation)."""
    m = v.integer("lookahead", lookahead, minimum=1)
    n = len(samples)
    ts = np.arange(1, n - m)
    if len(ts) == 0:
        return 0.0, 0.0, 0
    ny, nx = ws.shape
    cells = cell_xy(ws, samples) @ np.array([1, nx])
    guess = samples[ts] + m * (samples[ts] - samples[ts - 1])
    guess[:, 0] = np.clip(guess[:, 0], 0.0, ws.width)
    guess[:, 1] = np.clip(guess[:, 1], 0.0, ws.height)
    velocity = float(np.mean(cell_xy(ws, guess) @ np.array([1, nx]) == cells[ts + m]))
    # Markov: table[a] = {b: (count, last time seen)}.
    table: dict[int, dict[int, tuple[int, int]]] = {}
    hits = 0
    cl = cells.tolist()
    for t in ts.tolist():
        if t >= m:
            a, b = cl[t - m], cl[t]
            learnt = table.setdefault(a, {})
            c, _ = learnt.get(b, (0, 0))
            learnt[b] = (c + 1, t)
        seen = table.get(cl[t])
        pred = max(seen.items(), key=lambda kv: kv[1])[0] if seen else cl[t]
        hits += pred == cl[t + m]
    return velocity, hits / len(ts), len(ts)


@dataclass(frozen=True)
class Metrics:
    """The metrics of one planner's path (see the module documentation for the definitions)."""

    planner: str
    target: float
    coverage: float
    """Coverage of the whole path."""
    iterations: int
    """Iterations of the whole path (points − 1)."""
    length: float
    """Length of the whole path."""
    iterations_to_target: int | None
    length_to_target: float | None
    revisits: float
    evenness_cv: float
    transition_entropy: float
    hit_rate_velocity: float
    hit_rate_markov: float
    lyapunov: float | None
    spacing: float
    horizon: float
    curve_coverage: np.ndarray
    """Coverage after each point of the whole path; the index is the iteration."""
    curve_length: np.ndarray
    """Path length up to each point."""

    @property
    def reached(self) -> bool:
        return self.iterations_to_target is not None

    @property
    def hit_rate(self) -> float:
        """The adversary's hit rate: the better of its two models."""
        return max(self.hit_rate_velocity, self.hit_rate_markov)

    def row(self) -> dict[str, Any]:
        """The scalar metrics, for tables and JSON."""
        return {
            "planner": self.planner,
            "target": self.target,
            "coverage": self.coverage,
            "reached": self.reached,
            "iterations": self.iterations,
            "length": self.length,
            "iterations_to_target": self.iterations_to_target,
            "length_to_target": self.length_to_target,
            "revisits": self.revisits,
            "evenness_cv": self.evenness_cv,
            "transition_entropy": self.transition_entropy,
            "hit_rate_velocity": self.hit_rate_velocity,
            "hit_rate_markov": self.hit_rate_markov,
            "hit_rate": self.hit_rate,
            "lyapunov": self.lyapunov,
            "spacing": self.spacing,
            "horizon": self.horizon,
        }


def measure(
    ws: Workplace,
    path: Any,
    *,
    planner: str = "path",
    target: float = 0.90,
    lyapunov: float | None = None,
    spacing: float = DEFAULT_SPACING,
    horizon: float = DEFAULT_HORIZON,
) -> Metrics:
    """All metrics of ``path`` (float ``(N, 2)`` inside Ω) on ``ws``; ``lyapunov`` is the largest
    Lyapunov exponent of the path's generator, passed through (see the module documentation)."""
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    pts = v.points("path", path)
    if not (np.all((pts >= 0) & (pts <= [ws.width, ws.height]))):
        raise v.ParameterError("invalid path: every point must lie in the workplace")
    tgt = v.fraction("target", target)
    d = v.real("spacing", spacing, positive=True)
    hz = v.real("horizon", horizon, positive=True)
    lle = None if lyapunov is None else v.real("lyapunov", lyapunov)
    curve = ws.coverage_curve(pts)
    length = cumulative_length(pts)
    hit = np.flatnonzero(curve >= tgt)
    reach = int(hit[0]) if len(hit) else None
    head = pts if reach is None else pts[: reach + 1]
    samples = resample(head, d)
    visits = visit_sequence(ws, samples)
    revisits, cv = visit_stats(ws, visits)
    vel, mark, _ = hit_rates(ws, samples, max(1, round(hz / d)))
    return Metrics(
        planner=planner,
        target=tgt,
        coverage=float(curve[-1]),
        iterations=len(pts) - 1,
        length=float(length[-1]),
        iterations_to_target=reach,
        length_to_target=None if reach is None else float(length[reach]),
        revisits=revisits,
        evenness_cv=cv,
        transition_entropy=transition_entropy(visits),
        hit_rate_velocity=vel,
        hit_rate_markov=mark,
        lyapunov=lle,
        spacing=d,
        horizon=hz,
        curve_coverage=v.frozen_array(curve),
        curve_length=v.frozen_array(length),
    )


def flow_state(robot: ChaoticRobot, start: tuple[float, float]) -> tuple[float, float, float]:
    """The flow's initial state for a robot starting at ``start`` (docs/conventions.md#seeding), as
    the core applies it."""
    return robot._spec.initial_state(v.point("start", start))


def generator_lyapunov(
    robot: ChaoticRobot,
    starts: Iterable[tuple[float, float]],
    weights: Iterable[float] | None = None,
    *,
    time: float = 300.0,
    transient: float = 30.0,
    cache: dict[tuple[float, float, float], float] | None = None,
) -> float:
    """The weighted mean of the largest Lyapunov exponent (per unit time) of the flow from the
    states that ``robot`` starts with at ``starts`` (e.g. a plan's sections, weighted by their
    iterations). ``time`` and ``transient`` are shorter than :func:`lyapunov_exponents`' defaults
    to keep many estimates cheap (about 0.01 of noise); ``cache`` reuses estimates across calls.
    """
    states = [flow_state(robot, s) for s in starts]
    if not states:
        raise v.ParameterError("invalid starts: expected at least one")
    w = np.ones(len(states)) if weights is None else np.asarray(list(weights), dtype=np.float64)
    if w.shape != (len(states),) or np.any(w < 0) or w.sum() <= 0:
        raise v.ParameterError("invalid weights: expected one non-negative weight per start")
    memo = {} if cache is None else cache
    todo = sorted(set(states) - memo.keys())

    def one(u: tuple[float, float, float]) -> float:
        return float(lyapunov_exponents(robot.system, u, time=time, transient=transient)[0])

    # The core releases the GIL, so threads run the estimates in parallel.
    with ThreadPoolExecutor(max_workers=2) as pool:
        memo.update(zip(todo, pool.map(one, todo), strict=True))
    return float(np.dot(w, [memo[u] for u in states]) / w.sum())
