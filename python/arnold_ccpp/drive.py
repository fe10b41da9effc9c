"""Paths a real differential-drive robot can drive: the two-wheeled robot of the paper's Eqs. 4–5.

A plan is a polyline; a real base has a wheel base ``L``, wheel-speed and acceleration limits, and
a controller that follows a reference with some error. This module turns a plan into a timed
trajectory under those limits (:func:`trajectory`), simulates the robot of Eqs. 4–5
(``v = (v_r + v_l)/2``, ``ω = (v_r − v_l)/L``) tracking it with Kanayama's controller
(:func:`track`), measures what the driven path covers (:func:`drive` does all three), and offers the
6-D chaotic robot of Eq. 4 as a robot model of its own (:func:`chaotic_drive`).

Units are SI (m, s, rad) in the plan's frame: x right, y up, yaw counter-clockwise from +x. The
numerical work is in the Rust core (``arnold_core::drive``); ``docs/drive.md`` explains the method.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _arnold
from . import _validate as v
from ._version import __version__
from .robot import ChaoticRobot

#: Largest number of profile points or samples of a trajectory unless ``max_samples`` is raised.
DEFAULT_MAX_SAMPLES = 20_000_000
#: Kanayama gains ``(K_x [1/s], K_y [1/m²], K_θ [1/m])``: critically damped lateral error with a
#: distance constant of 0.2 m.
DEFAULT_GAINS = (2.0, 25.0, 10.0)

_COLUMNS = ("t", "x", "y", "yaw", "v", "w", "v_left", "v_right")

Progress = Callable[[int, int], object] | None
Collides = Callable[[np.ndarray], Any]


@dataclass(frozen=True)
class DiffDrive:
    """A differential-drive base (SI units).

    The defaults are a TurtleBot3 Burger: wheel base 0.160 m, wheel speed 0.22 m/s (its maximum
    translational speed) and footprint radius 0.105 m; the accelerations 0.5 m/s² and 2.0 rad/s²
    are gentle values of our choosing (the maker publishes none). ``min_turn_radius`` (m) bounds
    the radius of rounded corners; None means half the wheel base (the radius at which the inner
    wheel stops). ``radius`` is the footprint used for coverage and collisions.
    """

    wheel_base: float = 0.160
    max_wheel_speed: float = 0.22
    max_accel: float = 0.5
    max_angular_accel: float = 2.0
    min_turn_radius: float | None = None
    radius: float = 0.105

    def __post_init__(self) -> None:
        for name in ("wheel_base", "max_wheel_speed", "max_accel", "max_angular_accel", "radius"):
            object.__setattr__(self, name, v.real(name, getattr(self, name), positive=True))
        if self.min_turn_radius is not None:
            r = v.real("min_turn_radius", self.min_turn_radius, positive=True)
            object.__setattr__(self, "min_turn_radius", r)

    @classmethod
    def turtlebot3_burger(cls) -> DiffDrive:
        """TurtleBot3 Burger (the default)."""
        return cls()

    @classmethod
    def turtlebot3_waffle_pi(cls) -> DiffDrive:
        """TurtleBot3 Waffle Pi: wheel base 0.287 m, 0.26 m/s, footprint radius 0.22 m."""
        return cls(wheel_base=0.287, max_wheel_speed=0.26, radius=0.22)

    @property
    def max_speed(self) -> float:
        """Fastest straight-line speed (m/s): both wheels at the limit."""
        return self.max_wheel_speed

    @property
    def max_turn_rate(self) -> float:
        """Fastest turn in place (rad/s): ``2 max_wheel_speed / wheel_base``."""
        return 2.0 * self.max_wheel_speed / self.wheel_base

    def params(self) -> dict[str, Any]:
        """The parameters, for reports (JSON-ready)."""
        return dataclasses.asdict(self)

    def _limits(self) -> tuple[float, float, float, float]:
        return (self.wheel_base, self.max_wheel_speed, self.max_accel, self.max_angular_accel)


def _base(base: Any) -> DiffDrive:
    if base is None:
        return DiffDrive()
    if not isinstance(base, DiffDrive):
        raise TypeError(f"base must be an arnold_ccpp.drive.DiffDrive, got {type(base).__name__}")
    return base


@dataclass(frozen=True)
class Profile:
    """How a plan becomes a timed reference (:func:`trajectory`).

    The plan is simplified so no plan point is farther than ``tolerance`` (m) from the result;
    ``corners="round"`` rounds each corner with clothoids (a corner that does not fit is turned
    in place, or with ``turn_in_place=False`` raises), ``"turn"`` stops and turns at every corner.
    The speed profile is computed on a grid of ``ds`` (m) and sampled every ``dt`` (s).
    """

    corners: str = "round"
    tolerance: float = 0.05
    turn_in_place: bool = True
    ds: float = 0.01
    dt: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "corners", v.choice("corners", self.corners, ("round", "turn")))
        object.__setattr__(self, "tolerance", v.real("tolerance", self.tolerance, minimum=0.0))
        object.__setattr__(self, "turn_in_place", v.boolean("turn_in_place", self.turn_in_place))
        object.__setattr__(self, "ds", v.real("ds", self.ds, positive=True))
        object.__setattr__(self, "dt", v.real("dt", self.dt, positive=True))


@dataclass(frozen=True)
class Limits:
    """What share of the base's limits a reference may use, and how large it may grow.

    The reference meets the wheel-speed and acceleration limits of the base scaled by
    ``1 − headroom`` (in [0, 1); default 0.1), so the tracking controller keeps authority to
    correct errors; more than ``max_samples`` profile points or samples raise LimitError (checked
    before allocating).
    """

    headroom: float = 0.1
    max_samples: int = DEFAULT_MAX_SAMPLES

    def __post_init__(self) -> None:
        hr = v.real("headroom", self.headroom, minimum=0.0)
        if hr >= 1.0:
            raise v.ParameterError(f"invalid headroom = {hr}: expected a number in [0, 1)")
        object.__setattr__(self, "headroom", hr)
        object.__setattr__(self, "max_samples", v.integer("max_samples", self.max_samples,
                                                          minimum=2))  # fmt: skip


@dataclass(frozen=True)
class Controller:
    """Kanayama's tracking controller (:func:`track`): gains ``(K_x [1/s], K_y [1/m²],
    K_θ [1/m])``, each > 0, and Gaussian wheel-speed noise of standard deviation ``noise`` (m/s)
    seeded by ``seed``."""

    gains: tuple[float, float, float] = DEFAULT_GAINS
    noise: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        g = tuple(v.real(f"gains[{i}]", x, positive=True)
                  for i, x in enumerate(_triple("gains", self.gains)))  # fmt: skip
        object.__setattr__(self, "gains", g)
        object.__setattr__(self, "noise", v.real("noise", self.noise, minimum=0.0))
        object.__setattr__(self, "seed", v.integer("seed", self.seed, minimum=0,
                                                   maximum=2**64 - 1))  # fmt: skip


_OPTIONS: dict[str, type] = {"profile": Profile, "limits": Limits, "controller": Controller}


def _options(kind: str, given: Any, old: dict[str, Any], where: str) -> Any:
    """The ``kind`` options object: ``given`` (None: the defaults), with the deprecated keywords
    of ``old`` that belong to it (each warned about, naming the new spelling) applied."""
    cls = _OPTIONS[kind]
    if given is not None and not isinstance(given, cls):
        raise TypeError(f"{kind} must be an arnold_ccpp.drive.{cls.__name__}, "
                        f"got {type(given).__name__}")  # fmt: skip
    names = [f.name for f in dataclasses.fields(cls)]
    mine = {k: old.pop(k) for k in list(old) if k in names}
    if not mine:
        return cls() if given is None else given
    if given is not None:
        raise TypeError(f"give {kind}= or its deprecated keywords {sorted(mine)}, not both")
    given_as = ", ".join(f"{k}=..." for k in mine)
    v.deprecated(f"{where}({given_as})", f"{kind}={cls.__name__}({given_as})", stacklevel=4)
    return cls(**mine)


def _no_more(old: dict[str, Any], where: str) -> None:
    if old:
        raise TypeError(f"{where}() got unexpected keyword arguments {sorted(old)}")


def _yaw_quaternion(yaw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(z, w) of the quaternion of a rotation by ``yaw`` about +z."""
    return np.sin(0.5 * yaw), np.cos(0.5 * yaw)


def _stamp(t: float) -> dict[str, int]:
    sec = math.floor(t)
    nanosec = min(round((t - sec) * 1e9), 999_999_999)
    return {"sec": int(sec), "nanosec": int(nanosec)}


def _column(i: int, doc: str) -> Any:
    """A read-only property: column ``i`` of ``samples``, float64 ``(K,)``."""
    return property(lambda self: self.samples[:, i], doc=f"float64 ``(K,)``: {doc}.")


class _Timed:
    """CSV and nav_msgs/Path outputs shared by trajectories and tracks (rows of ``_COLUMNS``)."""

    samples: np.ndarray

    t = _column(0, "time (s)")
    x = _column(1, "x (m)")
    y = _column(2, "y (m)")
    yaw = _column(3, "yaw (rad, in (−π, π])")
    v = _column(4, "linear speed (m/s), Eq. 5's (v_r + v_l)/2")
    w = _column(5, "angular speed (rad/s), Eq. 5's (v_r − v_l)/L")
    v_left = _column(6, "left wheel speed (m/s)")
    v_right = _column(7, "right wheel speed (m/s)")

    @property
    def poses(self) -> np.ndarray:
        """float64 ``(K, 3)``: x, y, yaw."""
        return self.samples[:, 1:4]

    @property
    def path(self) -> np.ndarray:
        """float64 ``(K, 2)``: x, y."""
        return self.samples[:, 1:3]

    def write_csv(self, path: str | os.PathLike[str]) -> None:
        """Writes ``t,x,y,yaw,v,w,v_left,v_right`` (SI units), one row per sample, atomically."""
        from ._io import atomic_write

        with atomic_write(path) as fh:
            fh.write(",".join(_COLUMNS) + "\n")
            for row in self.samples:
                fh.write(",".join(repr(float(x)) for x in row) + "\n")

    def to_nav_path(
        self, frame_id: str = "map", stamp: float = 0.0, stride: int = 1
    ) -> dict[str, Any]:
        """A ``nav_msgs/Path``-shaped dict: ``header`` and ``poses``, each a
        ``geometry_msgs/PoseStamped`` stamped ``stamp + t`` (seconds) with the yaw as a quaternion
        about +z. ``stride`` keeps every ``stride``-th sample (and always the last)."""
        if not isinstance(frame_id, str):
            raise TypeError(f"frame_id must be a string, got {type(frame_id).__name__}")
        stamp = v.real("stamp", stamp, minimum=0.0)
        k = v.integer("stride", stride, minimum=1)
        rows = np.unique(np.append(np.arange(0, len(self.samples), k), len(self.samples) - 1))
        sel = self.samples[rows]
        qz, qw = _yaw_quaternion(sel[:, 3])
        poses = [
            {
                "header": {"stamp": _stamp(stamp + float(r[0])), "frame_id": frame_id},
                "pose": {
                    "position": {"x": float(r[1]), "y": float(r[2]), "z": 0.0},
                    "orientation": {"x": 0.0, "y": 0.0, "z": float(z), "w": float(w)},
                },
            }
            for r, z, w in zip(sel, qz, qw, strict=True)
        ]
        return {"header": {"stamp": _stamp(stamp), "frame_id": frame_id}, "poses": poses}

    def write_nav_path(
        self,
        path: str | os.PathLike[str],
        *,
        format: str = "json",
        frame_id: str = "map",
        stamp: float = 0.0,
        stride: int = 1,
    ) -> None:
        """Writes :meth:`to_nav_path` as JSON or YAML (block style, loadable by any YAML parser),
        atomically."""
        from ._io import atomic_write

        fmt = v.choice("format", format, ("json", "yaml"))
        msg = self.to_nav_path(frame_id, stamp, stride)
        with atomic_write(path) as fh:
            if fmt == "json":
                json.dump(msg, fh)
                fh.write("\n")
                return
            fid = json.dumps(frame_id)
            h = msg["header"]["stamp"]
            fh.write(
                f"header:\n  stamp:\n    sec: {h['sec']}\n    nanosec: {h['nanosec']}\n"
                f"  frame_id: {fid}\npose" + ("s: []\n" if not msg["poses"] else "s:\n")
            )
            for p in msg["poses"]:
                s, pos, q = p["header"]["stamp"], p["pose"]["position"], p["pose"]["orientation"]
                fh.write(
                    f"  - header:\n      stamp:\n        sec: {s['sec']}\n"
                    f"        nanosec: {s['nanosec']}\n      frame_id: {fid}\n"
                    f"    pose:\n      position:\n        x: {pos['x']!r}\n"
                    f"        y: {pos['y']!r}\n        z: 0.0\n      orientation:\n"
                    f"        x: 0.0\n        y: 0.0\n        z: {q['z']!r}\n        w: {q['w']!r}\n"
                )


@dataclass(frozen=True)
class Trajectory(_Timed):
    """A timed trajectory a differential-drive base can drive.

    ``samples`` is float64 ``(K, 8)``, rows ``(t, x, y, yaw, v, w, v_left, v_right)`` every ``dt``
    seconds from 0 to ``duration`` (the last row at ``duration`` exactly), in m, s, rad; yaw in
    (−π, π]. The robot starts and ends at rest. ``plan_index`` (int64 ``(K,)``) is, for each
    sample, the plan row of the last kept vertex at or before it; ``vertices`` the plan rows kept by
    the simplification. ``turns = rounded + spins`` corners, ``total_turn`` = Σ |Δθ| (rad),
    ``length`` the arc length (m). ``parameters`` echoes what made it.
    """

    samples: np.ndarray
    plan_index: np.ndarray
    vertices: np.ndarray
    duration: float
    length: float
    rounded: int
    spins: int
    total_turn: float
    collisions: int
    parameters: dict[str, Any] = field(repr=False)

    @property
    def turns(self) -> int:
        """Corners of the reference: rounded ones plus turns in place."""
        return self.rounded + self.spins

    def summary(self) -> dict[str, Any]:
        """Totals, JSON-ready."""
        return {
            "duration_s": self.duration,
            "length_m": self.length,
            "turns": self.turns,
            "rounded_corners": self.rounded,
            "turns_in_place": self.spins,
            "total_abs_dtheta_rad": self.total_turn,
            "samples": int(self.samples.shape[0]),
            "reference_collisions": self.collisions,
            "max_abs_v": float(np.abs(self.samples[:, 4]).max()),
            "max_abs_w": float(np.abs(self.samples[:, 5]).max()),
            "max_abs_wheel": float(np.abs(self.samples[:, 6:8]).max()),
        }


@dataclass(frozen=True)
class Track(_Timed):
    """A simulated drive of the robot of Eqs. 4–5 along a reference.

    ``samples`` float64 ``(K, 8)`` like :class:`Trajectory`, with the wheel speeds actually turned
    (noise included) over the step that follows each row; ``error`` float64 ``(K,)`` the distance
    (m) to the reference at the same time; ``max_error`` and ``rms_error`` summarise it.
    """

    samples: np.ndarray
    error: np.ndarray
    max_error: float
    rms_error: float
    parameters: dict[str, Any] = field(repr=False)

    def max_error_after(self, seconds: float) -> float:
        """Largest position error (m) from ``seconds`` after the start on (0 if none): the error
        once an initial offset has been corrected."""
        t = v.real("seconds", seconds, minimum=0.0)
        late = self.error[self.samples[:, 0] >= t]
        return float(late.max()) if len(late) else 0.0


def _collision_rows(collides: Collides, path: np.ndarray) -> np.ndarray:
    """Rows of ``path`` flagged by a collision check. ``collides(path)`` returns a bool mask per
    point (length K) or per segment (length K − 1; segment i joins rows i and i + 1, and flags
    both), or the indices of flagged segments."""
    out = np.asarray(collides(path))
    k = len(path)
    if out.dtype == bool:
        if out.shape == (k,):
            return np.flatnonzero(out)
        if out.shape != (k - 1,):
            raise v.ParameterError(
                f"invalid collision check result with shape {out.shape}: expected a mask of "
                f"shape ({k},) or ({k - 1},), or segment indices"
            )
        seg = np.flatnonzero(out)
    else:
        seg = out.astype(np.int64).ravel()
        seg = seg[(seg >= 0) & (seg < max(k - 1, 1))]
    return np.unique(np.concatenate([seg, np.minimum(seg + 1, k - 1)]))


def _collision_check(ws: Any, collides: Collides | None) -> Collides | None:
    """The check to keep the reference collision-free: ``collides`` if given, else the
    workplace's own ``collisions(path)`` when it has one (map workplaces do, with their own robot
    radius; rectangles have no obstacles)."""
    if collides is not None:
        if not callable(collides):
            raise TypeError(f"collides must be callable, got {type(collides).__name__}")
        return collides
    check = getattr(ws, "collisions", None)
    if check is None:
        return None

    def segments(res: Any) -> Any:
        # A map's Collisions lists the colliding segments in ``segment``.
        for name in ("segment", "segments"):
            if hasattr(res, name):
                return getattr(res, name)
        return res

    body = getattr(ws, "body", None)

    def via_ws(path: np.ndarray) -> Any:
        if body is None or not len(path) or ws.is_clear(path[:1])[0]:
            return segments(check(path))
        # A path from a start inside the safety margin (a map robot parked near a wall): until
        # it first reaches clear space it is checked against the robot's body, then as usual.
        ok = np.flatnonzero(ws.is_clear(path))
        k = int(ok[0]) if len(ok) else len(path) - 1
        head = np.asarray(segments(body.collisions(path[: k + 1])), dtype=np.int64)
        rest = np.asarray(segments(check(path[k:])), dtype=np.int64) + k
        return np.concatenate([head, rest]) if k < len(path) - 1 else head

    return via_ws


def trajectory(
    plan: Any,
    base: DiffDrive | None = None,
    *,
    ws: Any = None,
    profile: Profile | None = None,
    limits: Limits | None = None,
    collides: Collides | None = None,
    progress: Progress = None,
    **deprecated: Any,
) -> Trajectory:
    """A timed trajectory of ``plan`` that ``base`` can drive.

    ``profile`` (:class:`Profile`) says how corners and the speed profile are made, ``limits``
    (:class:`Limits`) what share of the base's limits the reference uses; the keywords
    ``corners``, ``tolerance``, ``turn_in_place``, ``ds``, ``dt``, ``headroom`` and
    ``max_samples`` of earlier versions still work (a DeprecationWarning names the new spelling).

    The plan is simplified so no plan point is farther than ``tolerance`` (m) from the result.
    With ``corners="round"`` each corner becomes a curvature-continuous pair of clothoids (radius
    at least ``base.min_turn_radius``, within half the tolerance and half of each adjacent leg);
    a corner that does not fit is turned in place (or, with ``turn_in_place=False``, raises). With
    ``corners="turn"`` the robot stops and turns in place at every corner. The speed profile is
    time-optimal on a grid of ``ds`` (m) under the wheel-speed, acceleration and angular
    acceleration limits, which the samples (every ``dt`` s) meet exactly: ``|v_l|, |v_r| ≤
    max_wheel_speed``, ``|Δv/Δt| ≤ max_accel``, ``|Δω/Δt| ≤ max_angular_accel``, each scaled by
    ``1 − headroom`` (default 0.1) so a tracking controller keeps some authority to correct errors
    (a reference at the wheel limit cannot be caught up with).

    If a collision check is available — ``collides(path)`` (a bool mask per point or segment, or
    their indices) or else ``ws.collisions(path)`` — the sampled reference is checked and every
    corner near a collision is rebuilt as the plan's own polyline with turns in place (up to five
    rounds); ``collisions`` counts the samples still flagged (0 if the plan itself is free). A
    workplace's check is expected to account for the robot's radius itself.

    Parameters
    ----------
    plan
        float64-convertible ``(N, 2)`` (m), at least two distinct points; a :class:`Plan` is
        accepted (its ``path``).

    Raises
    ------
    ParameterError
        bad limits, tolerance, ``ds``, ``dt``, corners, fewer than two distinct plan points, or a
        corner that cannot be rounded with ``turn_in_place=False``.
    LimitError
        more than ``max_samples`` profile points or samples (checked before allocating).
    """
    b = _base(base)
    pf = _options("profile", profile, deprecated, "trajectory")
    lm = _options("limits", limits, deprecated, "trajectory")
    _no_more(deprecated, "trajectory")
    pts = v.points("plan", getattr(plan, "path", plan), min_rows=2)
    mode, tol, tip, ds_, dt_ = pf.corners, pf.tolerance, pf.turn_in_place, pf.ds, pf.dt
    hr, ms = lm.headroom, lm.max_samples
    k = 1.0 - hr
    lim = (b.wheel_base, k * b.max_wheel_speed, k * b.max_accel, k * b.max_angular_accel)
    check = _collision_check(ws, collides)
    pinned: set[int] = set()
    d: dict[str, Any] = {}
    flagged = np.zeros(0, dtype=np.int64)
    for _ in range(6):
        d = _arnold.drive_trajectory(
            pts, lim, b.min_turn_radius, mode, tol, tip, sorted(pinned), (ds_, dt_, ms),
            progress,
        )  # fmt: skip
        if check is None:
            break
        flagged = _collision_rows(check, d["samples"][:, 1:3])
        if len(flagged) == 0:
            break
        verts = d["vertices"]
        before = len(pinned)
        for p in np.unique(d["plan_index"][flagged]):
            j = int(np.searchsorted(verts, p, side="right")) - 1
            lo, hi = int(verts[max(j - 1, 0)]), int(verts[min(j + 2, len(verts) - 1)])
            pinned.update(range(lo, hi + 1))
        if len(pinned) == before:
            break
    samples = v.frozen_array(d["samples"])
    return Trajectory(
        samples=samples,
        plan_index=v.frozen_array(d["plan_index"]),
        vertices=v.frozen_array(d["vertices"]),
        duration=float(d["duration"]),
        length=float(d["length"]),
        rounded=int(d["rounded"]),
        spins=int(d["spins"]),
        total_turn=float(d["total_turn"]),
        collisions=int(len(flagged)) if check is not None else 0,
        parameters={
            "package": "arnold-ccpp",
            "version": __version__,
            "base": b.params(),
            "corners": mode,
            "tolerance": tol,
            "turn_in_place": tip,
            "headroom": hr,
            "ds": ds_,
            "dt": dt_,
            "collision_check": check is not None,
            "pinned_plan_rows": len(pinned),
            "plan_points": int(pts.shape[0]),
            "frame": "plan frame: x right, y up, yaw counter-clockwise from +x; m, s, rad",
        },
    )


def track(
    reference: Trajectory | Any,
    base: DiffDrive | None = None,
    *,
    start: Any = None,
    offset: Any = (0.0, 0.0, 0.0),
    controller: Controller | None = None,
    progress: Progress = None,
    **deprecated: Any,
) -> Track:
    """Simulates ``base`` (the robot of Eqs. 4–5) following ``reference`` with Kanayama's
    controller (:class:`Controller`: its gains, noise and seed; the keywords ``gains``,
    ``noise`` and ``seed`` of earlier versions still work, with a DeprecationWarning).

    At each reference row the error in the robot's frame ``(e_x, e_y, e_θ)`` gives
    ``v = v_ref cos e_θ + K_x e_x`` and ``ω = ω_ref + v_ref (K_y e_y + K_θ sin e_θ)``; the command
    is scaled onto the wheel-speed limit (keeping its curvature), moved from the previous one by at
    most the acceleration limits, and the wheels turn at it plus Gaussian noise of standard
    deviation ``noise`` (m/s, seeded by ``seed``) until the next row, integrated exactly. The
    robot starts at rest at ``start`` (x, y, yaw), by default the reference's first pose plus
    ``offset`` (dx, dy, dyaw).

    Parameters
    ----------
    reference
        a :class:`Trajectory`, or float64-convertible ``(K, 6)`` rows ``(t, x, y, yaw, v, w)``
        with strictly increasing ``t``.

    Returns
    -------
    Track
        ``samples`` (K, 8), ``error`` (K,) in m, ``max_error``, ``rms_error``.

    Raises
    ------
    ParameterError
        bad limits, gains (must be > 0), noise < 0, a non-finite or non-increasing reference.
    """
    b = _base(base)
    ctl = _options("controller", controller, deprecated, "track")
    _no_more(deprecated, "track")
    if isinstance(reference, Trajectory):
        ref = np.ascontiguousarray(reference.samples[:, :6])
    else:
        if isinstance(reference, str | bytes):
            raise TypeError("reference must be a Trajectory or an array of shape (K, 6)")
        ref = np.ascontiguousarray(np.asarray(reference, dtype=np.float64))
        if ref.ndim != 2 or ref.shape[1] != 6 or ref.shape[0] < 1:
            raise v.ParameterError(
                f"invalid reference with shape {ref.shape}: expected (K, 6) rows "
                "(t, x, y, yaw, v, w), K >= 1"
            )
    g = ctl.gains
    r0 = [float(ref[0, 1]), float(ref[0, 2]), float(ref[0, 3])]
    if start is None:
        off = [v.real(f"offset[{i}]", x) for i, x in enumerate(_triple("offset", offset))]
        s0 = [r0[i] + off[i] for i in range(3)]
    else:
        s0 = [v.real(f"start[{i}]", x) for i, x in enumerate(_triple("start", start))]
        off = [s0[i] - r0[i] for i in range(3)]
    nz, sd = ctl.noise, ctl.seed
    d = _arnold.drive_track(
        ref, b._limits(), (g[0], g[1], g[2]), (s0[0], s0[1], s0[2]), nz, sd, progress
    )
    return Track(
        samples=v.frozen_array(d["samples"]),
        error=v.frozen_array(d["error"]),
        max_error=float(d["max_error"]),
        rms_error=float(d["rms_error"]),
        parameters={
            "package": "arnold-ccpp",
            "version": __version__,
            "base": b.params(),
            "controller": "kanayama",
            "gains": {"kx": g[0], "ky": g[1], "ktheta": g[2]},
            "start": [float(x) for x in s0],
            "offset": [float(x) for x in off],
            "noise": nz,
            "seed": sd,
        },
    )


def _triple(name: str, value: Any) -> tuple[Any, Any, Any]:
    if isinstance(value, str | bytes) or not hasattr(value, "__len__"):
        raise TypeError(f"{name} must be a triple of numbers, got {type(value).__name__}")
    items = list(value)
    if len(items) != 3:
        raise v.ParameterError(f"invalid {name} = {value!r}: expected three numbers")
    return items[0], items[1], items[2]


@dataclass(frozen=True)
class DriveReport:
    """Plan, timed reference and simulated drive side by side.

    ``coverage`` maps ``"planned"`` and ``"driven"`` to ``{"points": …, "footprint": …}``: the
    fraction of cells holding a point, and of cells within ``base.radius`` of the path.
    ``collisions`` counts driven samples flagged by the collision check (None without one).
    """

    trajectory: Trajectory
    track: Track
    coverage: dict[str, dict[str, float]]
    collisions: int | None
    parameters: dict[str, Any] = field(repr=False)

    def to_json_dict(self) -> dict[str, Any]:
        """The report: totals, errors, coverage and every parameter, JSON-ready."""
        return {
            "package": "arnold-ccpp",
            "version": __version__,
            "trajectory": self.trajectory.summary(),
            "tracking": {
                "max_error_m": self.track.max_error,
                "rms_error_m": self.track.rms_error,
                "max_error_after_10s_m": self.track.max_error_after(10.0),
                "final_error_m": float(self.track.error[-1]),
            },
            "coverage": self.coverage,
            "driven_collisions": self.collisions,
            "parameters": {
                **self.parameters,
                "trajectory": self.trajectory.parameters,
                "track": self.track.parameters,
            },
        }


def drive(
    plan: Any,
    ws: Any,
    base: DiffDrive | None = None,
    *,
    profile: Profile | None = None,
    limits: Limits | None = None,
    controller: Controller | None = None,
    offset: Any = (0.0, 0.0, 0.0),
    collides: Collides | None = None,
    progress: Progress = None,
    **deprecated: Any,
) -> DriveReport:
    """:func:`trajectory` (``profile``, ``limits``), then :func:`track` (``controller``) from its
    first pose plus ``offset``, then the coverage of the planned and driven paths on ``ws``
    (points, and footprint of ``base.radius``). Parameters and exceptions as there (the keywords
    of earlier versions still work, with a DeprecationWarning naming the new spelling)."""
    b = _base(base)
    pf = _options("profile", profile, deprecated, "drive")
    lm = _options("limits", limits, deprecated, "drive")
    ctl = _options("controller", controller, deprecated, "drive")
    _no_more(deprecated, "drive")
    tr = trajectory(plan, b, ws=ws, profile=pf, limits=lm, collides=collides, progress=progress)
    tk = track(tr, b, offset=offset, controller=ctl)
    planned = v.points("plan", getattr(plan, "path", plan), min_rows=2)

    def cov(p: np.ndarray) -> dict[str, float]:
        return {
            "points": float(ws.coverage(p)),
            "footprint": float(ws.coverage(p, method="footprint", radius=b.radius)),
        }

    # The driven path is checked against the robot's body: a map's safety margin is the room
    # the plan leaves for tracking errors, not an obstacle.
    check = _collision_check(getattr(ws, "body", ws), collides)
    hits = None if check is None else int(len(_collision_rows(check, np.array(tk.path))))
    return DriveReport(
        trajectory=tr,
        track=tk,
        coverage={"planned": cov(planned), "driven": cov(np.array(tk.path))},
        collisions=hits,
        parameters={"workplace": ws.params() if hasattr(ws, "params") else None},
    )


@dataclass(frozen=True)
class ChaoticDrive:
    """A run of the 6-D chaotic robot of Eq. 4.

    ``states`` float64 ``(n + 1, 6)``: ``(x, y, z, x_r, y_r, θ)`` — the Arnold flow, the position
    and the heading of a two-wheeled robot whose wheels steer θ onto the flow's heading variable;
    ``wheels`` float64 ``(n + 1, 2)``: ``(v_l, v_r)`` at each state. Units are the robot's.
    """

    states: np.ndarray
    wheels: np.ndarray
    parameters: dict[str, Any] = field(repr=False)

    @property
    def path(self) -> np.ndarray:
        """float64 ``(n + 1, 2)``: ``(x_r, y_r)``."""
        return self.states[:, 3:5]

    @property
    def heading_lag(self) -> np.ndarray:
        """float64 ``(n + 1,)``: θ minus the flow's heading variable (0 while the wheels keep up)."""
        h = "xyz".index(self.parameters["robot"]["heading"])
        return self.states[:, 5] - self.states[:, h]


def chaotic_drive(
    robot: ChaoticRobot | None = None,
    start: Any = (1.0, 1.0),
    n: int = 800,
    *,
    wheel_base: float = 0.5,
    max_wheel_speed: float = math.inf,
    gain: float = 10.0,
    max_points: int = 50_000_000,
) -> ChaoticDrive:
    """The 6-D chaotic robot of Eq. 4 next to the paper's 5-D Eq. 6.

    Eq. 4 adds the heading θ and the wheels of Eq. 5 to the robot. Here the wheels are commanded
    with ``v`` (the robot's speed) and ``ω = ż + gain · wrap(z − θ)`` (z the heading variable),
    scaled together onto ``max_wheel_speed`` when either exceeds it; the position moves along θ.
    Without a binding limit θ equals z to the last bit and the path is Eq. 6's (``robot.states``
    in exact mode); with one, θ lags and the path departs. Integrated with the robot's integrator
    and step, with std sin/cos whatever ``robot.mode``.

    Raises
    ------
    ParameterError
        ``wheel_base``, ``max_wheel_speed`` or ``gain`` not > 0, ``n < 1``.
    LimitError
        ``n + 1 > max_points``.
    """
    r = ChaoticRobot() if robot is None else robot
    if not isinstance(r, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(r).__name__}")
    s = v.point("start", start)
    mp = v.integer("max_points", max_points, minimum=2)
    nn = v.integer("n", n, minimum=1, maximum=mp - 1)
    wb = v.real("wheel_base", wheel_base, positive=True)
    if isinstance(max_wheel_speed, bool) or not isinstance(max_wheel_speed, int | float):
        raise TypeError(f"max_wheel_speed must be a real number, got {max_wheel_speed!r}")
    mw = float(max_wheel_speed)
    if not mw > 0:
        raise v.ParameterError(f"invalid max_wheel_speed = {mw}: expected a number > 0 or inf")
    gn = v.real("gain", gain, positive=True)
    states, wheels = _arnold.chaotic_drive_states(
        r._spec, s, nn, wb, mw if math.isfinite(mw) else 1e300, gn, mp
    )
    return ChaoticDrive(
        states=v.frozen_array(states),
        wheels=v.frozen_array(wheels),
        parameters={
            "package": "arnold-ccpp",
            "version": __version__,
            "robot": r.params(),
            "start": list(s),
            "n": nn,
            "wheel_base": wb,
            "max_wheel_speed": mw,
            "gain": gn,
        },
    )
