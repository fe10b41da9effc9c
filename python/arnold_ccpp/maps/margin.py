"""A robot where it really is: a start that is clear for the robot's body but inside the safety
margin (a robot parked at its dock near a wall) leaves the margin by the shortest body-clear
straight move, and plans from there.

:func:`leave_margin` finds that move; the planners, ``mirror_mapping``, ``patrol``, ``drive`` and
studies call it through :meth:`MapWorkplace.leave_margin`, and any other code that plans from a
user's start (a fleet's robots) can call it the same way. Only a start that is not clear for the
body (within ``robot_radius`` of an obstacle, unknown space or the edge) is refused.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import _validate as v
from ..errors import ParameterError

if TYPE_CHECKING:
    from .workplace import MapWorkplace

#: Directions tried for the move, evenly spaced (0.5°), besides the direction straight away from
#: the nearest obstacle.
DIRECTIONS = 720
#: Steps per pixel side along each direction before the exact bisection.
STEPS_PER_PIXEL = 16


@dataclass(frozen=True)
class MarginExit:
    """Where a robot starting at ``start`` begins to plan: ``point``, the end of the shortest
    body-clear straight move out of the safety margin (``start`` itself when it is clear)."""

    start: tuple[float, float]
    point: tuple[float, float]

    @property
    def moved(self) -> bool:
        """Whether the start lay inside the safety margin (the plan begins with the move)."""
        return self.point != self.start

    @property
    def length(self) -> float:
        """Length of the move (m; 0 for a clear start)."""
        return math.hypot(self.point[0] - self.start[0], self.point[1] - self.start[1])


def _body_error(ws: MapWorkplace, exc: ParameterError) -> ParameterError:
    """The body check's error, naming the quantity it checks (the body alone: ``robot_radius``)."""
    text = re.sub(
        r"robot_radius \+ safety_margin = \S+",
        f"robot_radius = {ws.robot_radius:g} (the robot's body; a start within the safety margin "
        "of a further "
        f"{ws.safety_margin:g} m is moved out of it)",
        str(exc),
    )
    return ParameterError(text)


def _starts_here(ws: MapWorkplace, p: tuple[float, float]) -> bool:
    """Whether ``p`` is a start the planners take as it is (clear, joined to the free space)."""
    try:
        ws._handle.check_start(p, "start")
    except ParameterError:
        return False
    return True


def leave_margin(ws: MapWorkplace, start: object, name: str = "start") -> MarginExit:
    """The shortest body-clear straight move from ``start`` (map frame) out of the safety margin.

    A start clear for the plan (more than ``robot_radius + safety_margin`` from obstacles, unknown
    space and the edge, and joined to the free space) is returned as it is. A start within the
    margin but clear for the body (more than ``robot_radius``) moves along the straight segment
    that is shortest among those whose every point is clear for the body and whose end is a clear
    start: no move shorter than ``robot_radius + safety_margin − clearance(start)`` exists, and the
    direction straight away from the nearest obstacle reaches that bound beside a single wall or
    a convex corner; elsewhere (a room's corner) the best of 720 directions is refined by a
    golden-section search over the angle, each length found by bisection to 1e-12 m. Raises ParameterError (naming ``name``) for a start not clear for the body, or one
    no straight move within ``2 · (robot_radius + safety_margin)`` frees.
    """
    s = v.point(name, start)
    sv = np.array(s)
    if _starts_here(ws, s):
        return MarginExit(s, s)
    try:
        ws.body._handle.check_start(s, name)
    except ParameterError as exc:
        raise _body_error(ws, exc) from None
    big_r = ws.clearance_radius
    d = float(ws.clearance([s])[0])
    lo = max(big_r - d, 0.0)
    res = ws.resolution
    # Straight away from the nearest obstacle: the gradient of the clearance.
    h = max(1e-9, 1e-6 * res)
    probe = np.array([[s[0] + h, s[1]], [s[0] - h, s[1]], [s[0], s[1] + h], [s[0], s[1] - h]])
    c = np.asarray(ws.clearance(probe))
    grad = np.array([c[0] - c[1], c[2] - c[3]])
    ang = np.arange(DIRECTIONS) * (2 * math.pi / DIRECTIONS)
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    if np.hypot(*grad) > 0:
        dirs = np.vstack([grad / np.hypot(*grad), dirs])
    step = res / STEPS_PER_PIXEL
    lengths = lo + step * np.arange(int(math.ceil(2 * big_r / step)) + 2)

    def first_clear(u: np.ndarray) -> float | None:
        """The shortest clear length along ``u`` (to 1e-12 m), from the grid of ``lengths``."""
        ok = np.asarray(ws.is_clear(sv + u * lengths[:, None]))
        if not ok.any():
            return None
        j = int(ok.argmax())
        a, b = (float(lengths[j - 1]) if j > 0 else max(lo * (1 - 1e-12), 0.0)), float(lengths[j])
        while b - a > 1e-12:  # bisection; b stays clear
            mid = 0.5 * (a + b)
            if mid in (a, b):
                break
            if ws.is_clear([sv + mid * u])[0]:
                b = mid
            else:
                a = mid
        return b

    def unit(t: float) -> np.ndarray:
        return np.array([math.cos(t), math.sin(t)])

    def sharpen(t: float) -> tuple[float, np.ndarray] | None:
        """The shortest clear length near direction ``t`` (golden-section search over the
        angle within two grid steps), where it is unimodal, as the corner of a room is."""
        lo_t, hi_t = t - 2 * 2 * math.pi / DIRECTIONS, t + 2 * 2 * math.pi / DIRECTIONS
        g = (math.sqrt(5) - 1) / 2
        inf = math.inf
        c, d_ = hi_t - g * (hi_t - lo_t), lo_t + g * (hi_t - lo_t)
        fc, fd = first_clear(unit(c)) or inf, first_clear(unit(d_)) or inf
        for _ in range(40):
            if fc <= fd:
                hi_t, d_, fd = d_, c, fc
                c = hi_t - g * (hi_t - lo_t)
                fc = first_clear(unit(c)) or inf
            else:
                lo_t, c, fc = c, d_, fd
                d_ = lo_t + g * (hi_t - lo_t)
                fd = first_clear(unit(d_)) or inf
        best = c if fc <= fd else d_
        length = min(fc, fd)
        return None if length == inf else (length, unit(best))

    def valid(length: float, u: np.ndarray) -> tuple[float, float] | None:
        p = (float(sv[0] + length * u[0]), float(sv[1] + length * u[1]))
        return p if _starts_here(ws, p) and ws.body.is_collision_free([s, p]) else None

    pts = sv + dirs[:, None, :] * lengths[None, :, None]
    clear = np.asarray(ws.is_clear(pts.reshape(-1, 2))).reshape(pts.shape[:2])
    some = clear.any(axis=1)
    dirs, clear = dirs[some], clear[some]
    first = clear.argmax(axis=1)
    # Every direction's shortest clear length at once, by bisection (b stays clear).
    a = np.where(first > 0, lengths[np.maximum(first - 1, 0)], max(lo * (1 - 1e-12), 0.0))
    b = lengths[first].astype(np.float64)
    for _ in range(48):
        mid = 0.5 * (a + b)
        ok = np.asarray(ws.is_clear(sv + dirs * mid[:, None]))
        b, a = np.where(ok, mid, b), np.where(ok, a, mid)
    for k in np.argsort(b, kind="stable"):
        length, u = float(b[k]), dirs[k]
        if length > lo + 1e-9:  # not the lower bound: search the angle around this direction
            better = sharpen(math.atan2(u[1], u[0]))
            if better is not None and better[0] < length and valid(*better) is not None:
                length, u = better
        p = valid(length, u)
        if p is not None:
            return MarginExit(s, p)
    raise ParameterError(
        f"invalid {name} = {s}: it is clear for the robot's body but no straight body-clear move "
        f"of up to {2 * big_r:g} m leaves the safety margin (robot_radius + safety_margin = "
        f"{big_r:g}); expected a start in room wider than the margin"
    )
