"""The mirror-mapping baseline (paper Figs. 15–16)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import _arnold
from . import _validate as v
from ._version import __version__
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace

MirrorModeName = Literal["position", "fold"]


@dataclass(frozen=True)
class MirrorRun:
    """A mirror-mapped run: ``path`` float64 ``(iterations + 1, 2)`` inside Ω; ``reflections`` the
    number of mirrorings n_f; ``reflection_steps`` the iteration of each; ``reflection_points``
    where each met the boundary; ``coverage`` of the whole path."""

    path: np.ndarray
    reflections: int
    reflection_steps: np.ndarray
    reflection_points: np.ndarray
    coverage: float
    iterations: int
    mirror_mode: str
    parameters: Mapping[str, Any]

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", v.deep_freeze(dict(self.parameters)))

    @property
    def mode(self) -> str:
        """Deprecated alias of :attr:`mirror_mode`."""
        v.deprecated("MirrorRun.mode", "MirrorRun.mirror_mode")
        return self.mirror_mode

    def to_json_dict(self) -> dict[str, Any]:
        """The report, JSON-ready (a new dict: editing it leaves the run as it was)."""
        return {
            "package": "arnold-ccpp",
            "version": __version__,
            "mirror_mode": self.mirror_mode,
            "iterations": self.iterations,
            "reflections": self.reflections,
            "coverage": self.coverage,
            "n_points": int(self.path.shape[0]),
            "parameters": v.thaw(self.parameters),
        }


def _reflected(
    handle: Any,
    robot: ChaoticRobot,
    start: tuple[float, float],
    n: int,
    mode: str,
    until: int | None,
    max_points: int,
) -> dict[str, np.ndarray]:
    """Mirror mapping on a map (local frame): the raw steps, reflected at every obstacle edge
    and at the boundary; ``"fold"`` mirrors the later steps too, ``"position"`` only the rest of
    the step that met the obstacle. The bounce points are rows of the path."""
    raw = _arnold.trajectory(robot._spec, start, n, max_points)
    path, bounces = _arnold.map_reflect(handle, start, np.ascontiguousarray(np.diff(raw, axis=0)),
                                        mode == "fold")  # fmt: skip
    rows = np.array([b[0] for b in bounces], dtype=np.int64)
    steps = np.array([b[1] + 1 for b in bounces], dtype=np.int64)
    if until is not None and len(rows) >= until:
        rows, steps = rows[:until], steps[:until]
        path = path[: (rows[-1] if until else 0) + 1]
    return {"path": path, "reflection_steps": steps, "reflection_points": path[rows]}


def mirror_mapping(
    ws: Workplace,
    robot: ChaoticRobot,
    start: tuple[float, float] = (10.0, 10.0),
    n: int = 7121,
    mirror_mode: MirrorModeName | None = None,
    *,
    until_reflections: int | None = None,
    max_points: int = DEFAULT_MAX_POINTS,
    mode: MirrorModeName | None = None,
) -> MirrorRun:
    """Runs the robot's raw dynamics inside Ω, mirroring every step that would leave it.

    ``mirror_mode="position"`` (default) mirrors only the position (the heading keeps its value,
    so the robot hugs the wall, as in the paper's Fig. 16); ``"fold"`` mirrors the direction of
    travel too (the path is the raw path seen in the mirrors). Runs ``n`` iterations, or stops
    once ``until_reflections`` mirrorings have happened.

    On a map workplace the walls, furniture and unknown space are mirrors too: a step that would
    come within ``robot_radius`` of them stops just short and its rest is mirrored in the
    obstacle's normal there (``"fold"`` mirrors every later step as well), so the path never
    collides; the bounce points are rows of ``path`` (so it has more than ``n + 1`` rows when it
    bounced) and ``reflection_steps`` gives the iteration of each. ``mode`` is a deprecated alias of
    ``mirror_mode`` (``mode`` on the robot is the sin/cos evaluation).
    """
    if mode is not None:
        if mirror_mode is not None:
            raise TypeError("give mirror_mode or its deprecated alias mode, not both")
        v.deprecated("mirror_mapping(mode=...)", "mirror_mode=")
        mirror_mode = mode
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    s = ws.check_inside("start", start)
    mp = v.integer("max_points", max_points, minimum=2)
    n = v.integer("n", n, minimum=1, maximum=mp - 1, raise_with="max_points")
    m = v.choice("mirror_mode", "position" if mirror_mode is None else mirror_mode,
                 ("position", "fold"))  # fmt: skip
    ur = None if until_reflections is None else v.integer("until_reflections", until_reflections)
    handle = ws._obstacle_map()
    if handle is None:
        d = _arnold.mirror_mapping(ws._spec, robot._spec, ws._planning_point(s), n, m, ur, mp)
    else:
        d = _reflected(handle, robot, ws._planning_point(s), n, m, ur, mp)
    # A map workplace: back to the map frame, after the move out of the safety margin (if any).
    head = ws._departure(s)
    path = v.frozen_array(np.vstack([head, ws._from_planning(d["path"])]))
    return MirrorRun(
        path=path,
        reflections=int(d["reflection_steps"].shape[0]),
        reflection_steps=v.frozen_array(d["reflection_steps"]),
        reflection_points=v.frozen_array(ws._from_planning(d["reflection_points"])),
        coverage=ws.coverage(path),
        iterations=int(path.shape[0]) - 1,
        mirror_mode=m,
        parameters={
            "workplace": ws.params(),
            "robot": robot.params(),
            "start": list(s),
            "n": n,
            "mirror_mode": m,
            "until_reflections": ur,
        },
    )
