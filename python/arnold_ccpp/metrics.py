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
  counts over the cells coverage counts: *all* cells of a rectangle, the free cells reachable
  from the path's start on a map (0 is perfectly even).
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
- **turns**: the heading changes between consecutive segments of the path (zero-length segments
  skipped), each wrapped into [-π, π]: ``turns`` counts those larger than ``turn_threshold``
  (default 0.1 rad) in magnitude, ``turning`` is the sum of all their magnitudes (radians).
- **collisions** (map workplaces only, of the whole path): the segments that
  :meth:`~arnold_ccpp.maps.MapWorkplace.collisions` reports; ``None`` on a rectangle.
- **transit share**: the caller's transit length (the part of the path that is not the planner's
  own motion, e.g. a plan's shortest-route transits on a map) over the whole path's length;
  ``None`` when the caller does not know it.

On a map workplace the path is in the map frame and Ω is the map's rectangle from its origin;
path lengths and Δ are metres.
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
#: Heading change (radians) above which a change between two segments counts as a turn.
TURN_THRESHOLD = 0.1


def bounds(ws: Workplace) -> tuple[np.ndarray, np.ndarray]:
    """Ω's lower-left and upper-right corners in the workplace's frame (a map's rectangle starts
    at its origin): two float64 ``(2,)``."""
    lo = np.asarray(getattr(ws, "origin", (0.0, 0.0)), dtype=np.float64)
    return lo, lo + np.array([ws.width, ws.height])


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


def visit_stats(
    ws: Workplace, visits: np.ndarray, counted: np.ndarray | None = None
) -> tuple[float, float]:
    """``(revisits, evenness_cv)`` of a visit sequence: visits per visited cell, and the
    coefficient of variation of the visit counts over the cells ``counted`` (bool ``(ny, nx)``;
    default all cells)."""
    ny, nx = ws.shape
    counts = np.bincount(visits[:, 1] * nx + visits[:, 0], minlength=nx * ny).astype(np.float64)
    visited = int(np.count_nonzero(counts))
    revisits = float(counts.sum() / visited) if visited else 0.0
    if counted is not None:
        counts = counts[np.asarray(counted, dtype=bool).ravel()]
    mean = counts.mean() if len(counts) else 0.0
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
    lo, hi = bounds(ws)
    guess = np.clip(guess, lo, hi)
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


def turns(path: Any, threshold: float = TURN_THRESHOLD) -> tuple[int, float]:
    """``(turns, turning)`` of a path (see the module documentation): the heading changes larger
    than ``threshold`` radians, and the sum of every change's magnitude."""
    from .maps import headings

    th = v.real("turn_threshold", threshold, minimum=0.0)
    pts = v.points("path", path)
    keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
    yaw = headings(pts[keep])[:-1]  # one heading per segment
    dtheta = np.abs((np.diff(yaw) + np.pi) % (2 * np.pi) - np.pi)
    return int(np.count_nonzero(dtheta > th)), float(dtheta.sum())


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
    turns: int
    turning: float
    """Sum of the heading changes' magnitudes (radians)."""
    collisions: int | None
    """Colliding segments of the whole path on a map; None on a rectangle."""
    transit_share: float | None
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
            "turns": self.turns,
            "turning": self.turning,
            "collisions": self.collisions,
            "transit_share": self.transit_share,
        }


def measure(
    ws: Workplace,
    path: Any,
    *,
    planner: str = "path",
    target: float | None = None,
    lyapunov: float | None = None,
    spacing: float = DEFAULT_SPACING,
    horizon: float = DEFAULT_HORIZON,
    transit_length: float | None = None,
    turn_threshold: float = TURN_THRESHOLD,
) -> Metrics:
    """All metrics of ``path`` (float ``(N, 2)`` inside Ω, or a :class:`~arnold_ccpp.Plan`) on
    ``ws``; ``lyapunov`` is the largest Lyapunov exponent of the path's generator and
    ``transit_length`` the length of its transits, both passed through (see the module
    documentation). Given a plan (of any planner, one's own too), its path is measured and its
    planner's name, target and transit length are the defaults of ``planner``, ``target`` and
    ``transit_length``."""
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if hasattr(path, "path") and hasattr(path, "target"):  # a Plan
        plan = path
        path = plan.path
        if planner == "path":
            planner = str(dict(getattr(plan, "planner", {}) or {}).get("name", "path"))
        if target is None:
            target = plan.target
        if transit_length is None:
            transit_length = getattr(plan, "transit_length", None)
    if target is None:
        target = 0.90
    pts = v.points("path", path)
    lo, hi = bounds(ws)
    if not (np.all((pts >= lo) & (pts <= hi))):
        raise v.ParameterError("invalid path: every point must lie in the workplace")
    tgt = v.fraction("target", target)
    d = v.real("spacing", spacing, positive=True)
    hz = v.real("horizon", horizon, positive=True)
    lle = None if lyapunov is None else v.real("lyapunov", lyapunov)
    tl = None if transit_length is None else v.real("transit_length", transit_length, minimum=0.0)
    curve = ws.coverage_curve(pts)
    length = cumulative_length(pts)
    hit = np.flatnonzero(curve >= tgt)
    reach = int(hit[0]) if len(hit) else None
    head = pts if reach is None else pts[: reach + 1]
    samples = resample(head, d)
    visits = visit_sequence(ws, samples)
    from .maps import REACHABLE, MapWorkplace

    counted = None
    if isinstance(ws, MapWorkplace):  # evenness over the cells coverage counts
        counted = ws.reachability(tuple(pts[0])).status == REACHABLE
    revisits, cv = visit_stats(ws, visits, counted)
    vel, mark, _ = hit_rates(ws, samples, max(1, round(hz / d)))
    n_turns, turning = turns(head, turn_threshold)
    total = float(length[-1])
    if tl is not None and tl > total * (1 + 1e-9) + 1e-12:
        raise v.ParameterError(
            f"invalid transit_length = {tl}: expected at most the path's length {total}"
        )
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
        turns=n_turns,
        turning=turning,
        collisions=len(ws.collisions(pts)) if isinstance(ws, MapWorkplace) else None,
        transit_share=None if tl is None else (min(1.0, tl / total) if total > 0 else 0.0),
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
    """The weighted mean of the largest Lyapunov exponent (per unit of the robot's time, so the
    flow's own exponent times ``robot.time_scale``) of the flow from the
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
        # The robot runs the flow at time_scale of its own time: the exponent per robot time.
        lam = lyapunov_exponents(robot.system, u, time=time, transient=transient)[0]
        return float(lam) * robot.time_scale

    # The core releases the GIL, so threads run the estimates in parallel.
    with ThreadPoolExecutor(max_workers=2) as pool:
        memo.update(zip(todo, pool.map(one, todo), strict=True))
    return float(np.dot(w, [memo[u] for u in states]) / w.sum())
