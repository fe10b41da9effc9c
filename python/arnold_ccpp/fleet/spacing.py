"""Keeping a fleet's robots apart: timed paths, their closest approach, and the rule that makes
every pair keep ``spacing`` (``2 · (radius + margin)``) between their centres at equal times.

A timed path is a float64 ``(N, 2)`` array of points and the non-decreasing time of each point; a
robot waits where two consecutive points are equal. Before its first time a robot stands at its
first point, after its last time at its last point (parked).

The rule (:func:`separate`) is prioritised waiting with yielding: robots are taken one at a time,
the longest-running first (so the robot that sets the makespan is never delayed); each later
robot's path is checked densely against every earlier robot's, and at its first conflict it backs
off along its own path to a point some time before the conflict and either waits there or, if the
other robot comes through that point too, steps aside to a clear point nearby (a ring of points
around it, straight clear moves there and back), waits, and returns; the shortest such delay that
leaves it clear of every earlier robot for a while past the conflict is taken. This repeats until
the path has no conflict; it gives up (``SpacingError``) after :data:`MAX_ROUNDS` rounds. A robot
that has ended where an earlier robot passes later (no wait can help a parked robot) drives on
from its end to the nearest point of that ring from which it is clear for the rest of the
fleet's time, and parks there.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

#: Conflicts a robot's path may be cleared of before the rule gives up.
MAX_ROUNDS = 2_000
#: Samples per ``spacing`` of the fastest robot's travel when checking for conflicts.
SAMPLES_PER_SPACING = 8
#: Longest single wait, in units of ``spacing / speed``.
MAX_WAIT_STEPS = 400
#: Back-off points tried before a conflict (every ``spacing / speed`` back along the path).
BACKOFFS = 12
#: Radii (in ``spacing``) and directions of the points a robot may step aside to.
DODGE_RADII = (1.0, 1.5, 2.0, 3.0)
DODGE_ANGLES = 12


class SpacingError(ParameterError):
    """Raised when the rule cannot keep two robots apart (e.g. one parks in the only corridor the
    other must pass)."""


@dataclass(frozen=True)
class Timed:
    """A timed path: ``points`` float64 ``(N, 2)`` and ``times`` float64 ``(N,)``."""

    points: np.ndarray
    times: np.ndarray

    @property
    def end(self) -> float:
        return float(self.times[-1])


def timed(points: np.ndarray, speed: float, t0: float = 0.0) -> Timed:
    """A path driven at constant ``speed`` from time ``t0``."""
    p = np.asarray(points, dtype=np.float64)
    seg = np.hypot(*np.diff(p, axis=0).T) if len(p) > 1 else np.zeros(0)
    return Timed(p, t0 + np.concatenate([[0.0], np.cumsum(seg)]) / speed)


def at(path: Timed, t: np.ndarray) -> np.ndarray:
    """Positions of ``path`` at the times ``t`` (standing before its start and after its end):
    float64 ``(len(t), 2)``. Where a wait repeats a time, the later point is taken."""
    T = path.times
    j = np.searchsorted(T, t, side="right")
    j = np.clip(j, 1, len(T) - 1) if len(T) > 1 else np.zeros_like(j)
    if len(T) == 1:
        return np.repeat(path.points[:1], len(t), axis=0)
    a, b = T[j - 1], T[j]
    w = np.where(b > a, (t - a) / np.where(b > a, b - a, 1.0), 1.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    return path.points[j - 1] + w * (path.points[j] - path.points[j - 1])


def _grid(t0: float, t1: float, dt: float) -> np.ndarray:
    n = max(int(np.ceil((t1 - t0) / dt)), 1)
    return np.linspace(t0, t1, n + 1)


def first_conflict(
    path: Timed, others: Sequence[Timed], spacing: float, dt: float, t0: float, t1: float
) -> float | None:
    """The first time in ``[t0, t1]`` (sampled every ``dt`` at most) at which ``path`` comes
    closer than ``spacing`` to one of ``others``, or None."""
    if not others or t1 < t0:
        return None
    t = _grid(t0, t1, dt)
    me = at(path, t)
    lo, hi = me.min(axis=0), me.max(axis=0)
    bad = np.zeros(len(t), dtype=bool)
    for o in others:
        # An other whose every position in the window is at least spacing from the box of this
        # path's positions cannot conflict (the same answer, without sampling it).
        olo, ohi = _box(o, t0, t1)
        gap = np.maximum(np.maximum(olo - hi, lo - ohi), 0.0)
        if float(np.hypot(gap[0], gap[1])) >= spacing:
            continue
        d = np.hypot(*(at(o, t) - me).T)
        bad |= d < spacing
    if not bad.any():
        return None
    return float(t[int(np.argmax(bad))])


def _box(path: Timed, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
    """The corners of a box holding every position of ``path`` in ``[t0, t1]`` (the points of
    the segments that span the window, standing before and after included)."""
    T = path.times
    i = max(int(np.searchsorted(T, t0, side="right")) - 1, 0)
    j = min(int(np.searchsorted(T, t1, side="left")) + 1, len(T))
    pts = path.points[i:j] if j > i else path.points[-1:]
    return pts.min(axis=0), pts.max(axis=0)


def closest_approach(paths: Sequence[Timed], dt: float) -> float:
    """The least distance between two robots at equal times (sampled every ``dt``); inf for
    fewer than two robots."""
    if len(paths) < 2:
        return float("inf")
    t = _grid(0.0, max(p.end for p in paths), dt)
    pos = [at(p, t) for p in paths]
    best = np.inf
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            best = min(best, float(np.hypot(*(pos[i] - pos[j]).T).min()))
    return float(best)


def _insert(path: Timed, tb: float, p: np.ndarray, q: np.ndarray, wait: float,
            speed: float) -> Timed:  # fmt: skip
    """``path`` with a detour at time ``tb`` (where it is at ``p``): to ``q``, a wait there,
    back to ``p``; the rest of the path shifted by the detour's time."""
    T = path.times
    j = int(np.searchsorted(T, tb, side="right"))
    go = float(np.hypot(*(q - p))) / speed
    if go == 0.0:
        pts = [p, p]
        ts = [tb, tb + wait]
    else:
        pts = [p, q, q, p]
        ts = [tb, tb + go, tb + go + wait, tb + 2 * go + wait]
    shift = ts[-1] - tb
    points = np.vstack([path.points[:j], np.asarray(pts), path.points[j:]])
    times = np.concatenate([T[:j], np.asarray(ts), T[j:] + shift])
    return Timed(points, times)


def _dodges(p: np.ndarray, spacing: float) -> np.ndarray:
    out = [p]
    for r in DODGE_RADII:
        a = 2 * np.pi * np.arange(DODGE_ANGLES) / DODGE_ANGLES
        out.extend(p + r * spacing * np.column_stack([np.cos(a), np.sin(a)]))
    return np.asarray(out)


def _resolve(
    path: Timed,
    tc: float,
    others: Sequence[Timed],
    spacing: float,
    speed: float,
    dt: float,
    clear: Callable[[np.ndarray, np.ndarray], bool],
) -> Timed | None:
    """One conflict at ``tc`` cleared by the shortest detour (see the module documentation)."""
    step = spacing / speed
    horizon = 4 * step
    best: tuple[float, Timed] | None = None
    for b in range(1, BACKOFFS + 1):
        tb = max(tc - b * step, float(path.times[0]))
        p = at(path, np.array([tb]))[0]
        for q in _dodges(p, spacing):
            if (q != p).any() and not clear(p, q):
                continue
            for w in range(MAX_WAIT_STEPS):
                wait = 0.5 * w * step
                new = _insert(path, tb, p, q, wait, speed)
                shift = float(new.end - path.end)
                if best is not None and shift >= best[0]:
                    break
                hit = first_conflict(new, others, spacing, dt, tb, tc + shift + horizon)
                if hit is None:
                    best = (shift, new)
                    break
        if best is not None:
            return best[1]
        if tb <= float(path.times[0]):
            break
    return None


def _repark(
    path: Timed,
    others: Sequence[Timed],
    spacing: float,
    speed: float,
    dt: float,
    clear: Callable[[np.ndarray, np.ndarray], bool],
) -> Timed | None:
    """A robot that has ended where another robot passes later: ``path`` driven on, straight
    after its end, to the nearest spot of the step-aside ring (:data:`DODGE_RADII`) from which it
    meets no other robot for the rest of the fleet's time, and parked there; None if none."""
    p = path.points[-1]
    t_end = max([path.end, *[o.end for o in others]])
    ring = _dodges(p, spacing)[1:]
    for q in ring[np.argsort(np.hypot(*(ring - p).T), kind="stable")]:
        if not clear(p, q):
            continue
        go = float(np.hypot(*(q - p))) / speed
        new = Timed(np.vstack([path.points, q]), np.append(path.times, path.end + go))
        if first_conflict(new, others, spacing, dt, path.end, max(t_end, new.end)) is None:
            return new
    return None


def separate(
    paths: Sequence[Timed],
    spacing: float,
    speeds: Sequence[float],
    clear: Callable[[np.ndarray, np.ndarray], bool],
) -> tuple[list[Timed], list[int]]:
    """The paths with waits and detours that keep every pair ``spacing`` apart at equal times
    (see the module documentation), and the number of detours each robot took. ``clear(p, q)``
    says whether the straight move from ``p`` to ``q`` is free of the map's obstacles."""
    k = len(paths)
    order = sorted(range(k), key=lambda i: (-paths[i].end, i))
    vmax = max(speeds)
    dt = spacing / (SAMPLES_PER_SPACING * vmax)
    done: dict[int, Timed] = {}
    detours = [0] * k
    for i in order:
        path = paths[i]
        others = list(done.values())
        t_from = float(path.times[0])
        for _ in range(MAX_ROUNDS):
            t_end = max([path.end, *[o.end for o in others]])
            tc = first_conflict(path, others, spacing, dt, t_from, t_end)
            if tc is None:
                break
            if (
                tc <= float(path.times[0])
                and detours[i] == 0
                and _standing_clash(path, others, spacing)
            ):
                raise SpacingError(
                    f"invalid starts: robot {i} starts within spacing = {spacing:g} of another "
                    "robot's start; give starts at least that far apart"
                )
            parked = tc >= path.end
            # Parked within spacing of where another robot parks: the clash lasts for ever (a
            # detour returns to the same spot), so only another spot can clear it.
            forever = parked and any(
                float(np.hypot(*(o.points[-1] - path.points[-1]))) < spacing for o in others
            )
            new = None if forever else _resolve(path, tc, others, spacing, speeds[i], dt, clear)
            if new is None and parked:
                # Parked in another robot's way: no wait helps, a move to another spot may.
                new = _repark(path, others, spacing, speeds[i], dt, clear)
            if new is None:
                raise SpacingError(
                    f"robot {i} cannot keep spacing = {spacing:g} from the other robots near "
                    f"time {tc:.1f}: no wait or step aside clears the conflict (another robot "
                    "stands in its way); try other starts, another split or a smaller fleet"
                )
            path = new
            detours[i] += 1
            t_from = max(float(path.times[0]), tc - BACKOFFS * spacing / speeds[i])
        else:
            raise SpacingError(
                f"robot {i} still meets another robot after {MAX_ROUNDS} waits; try other "
                "starts, another split or a smaller fleet"
            )
        done[i] = path
    return [done[i] for i in range(k)], detours


def _standing_clash(path: Timed, others: Sequence[Timed], spacing: float) -> bool:
    p = path.points[0]
    return any(float(np.hypot(*(o.points[0] - p))) < spacing for o in others)
