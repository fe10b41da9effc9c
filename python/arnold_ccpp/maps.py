"""Real workplaces: occupancy-grid maps, polygons with holes and occupancy arrays, a robot radius,
coverage of the reachable free space, the collision checker, and map-aware outputs.

Make one with :meth:`Workplace.from_ros_map`, :meth:`Workplace.from_polygon` or
:meth:`Workplace.from_array` (the functions of this module of the same names). Coordinates are
metres in the map's own frame everywhere: starts in, paths out. ``docs/maps.md`` states every rule
(how a pixel becomes free, occupied or unknown; when a coverage cell counts; what the collision
checker tests).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _arnold, geo
from . import _validate as v
from ._version import __version__
from .errors import LimitError, ParameterError
from .workplace import _MAP_FACTORIES, Contraction, CoverageMethod, Workplace, _alias, _method

#: Default largest map, in pixels (4000 x 4000); raise it with ``max_pixels=``.
MAX_PIXELS = 16_000_000
#: Most polygon vertices accepted (all rings together).
MAX_VERTICES = 1_000_000
#: Largest GeoJSON or WKT text read (bytes), checked before parsing.
MAX_TEXT_BYTES = 64 * 1024 * 1024
#: Pixels a polygon is rasterised to at most when its resolution is chosen automatically.
AUTO_PIXELS = 4_000_000
#: The default safety margin, as a fraction of the robot radius: the plan keeps
#: ``robot_radius · (1 + SAFETY_MARGIN)`` from every obstacle, unknown pixel and the map's edge
#: (0.04 m for a 0.2 m robot), as Nav2 inflates its costmap beyond the robot's inscribed radius,
#: so a tracking error of a few millimetres does not touch a wall (docs/maps.md, "The safety
#: margin"). Less than a quarter, so that on cells of 2.5 radii (0.5 m for 0.2 m) a cell whose
#: centre is a half cell from a cell-aligned wall still counts.
SAFETY_MARGIN = 0.2

#: Codes of :meth:`MapWorkplace.cell_status`.
REACHABLE, NARROW, ENCLOSED, BLOCKED = 0, 1, 2, 3
CELL_STATUS = ("reachable", "narrow passage", "enclosed", "blocked")
#: Codes of :meth:`MapWorkplace.pixel_classes`.
FREE, OCCUPIED, UNKNOWN = 0, 1, 2
#: Codes of :attr:`Collisions.kind`.
COLLISION_KINDS = {1: "occupied", 2: "unknown", 3: "edge"}


@dataclass(frozen=True)
class Collisions:
    """Where a path leaves the free space of a map (see :meth:`MapWorkplace.collisions`).

    One row per segment that comes within the robot radius of an occupied or unknown pixel or of
    the map's edge: ``segment`` (int64 ``(k,)``; segment ``i`` joins path points ``i`` and
    ``i + 1``), ``t`` (float64 ``(k,)``, the fraction along the segment of its first unclear
    point), ``point`` (float64 ``(k, 2)``, that point, map frame, metres), ``kind`` (uint8
    ``(k,)``: 1 occupied, 2 unknown, 3 the map's edge), ``pixel`` (int64 ``(k, 2)``, the pixel
    ``(ix, iy)`` it comes too close to, row 0 at the bottom; ``-1`` for the edge).
    """

    segment: np.ndarray
    t: np.ndarray
    point: np.ndarray
    kind: np.ndarray
    pixel: np.ndarray
    robot_radius: float

    def __len__(self) -> int:
        return int(self.segment.shape[0])

    @property
    def kinds(self) -> tuple[str, ...]:
        """``kind`` as words: "occupied", "unknown" or "edge"."""
        return tuple(COLLISION_KINDS[int(k)] for k in self.kind)

    def to_json_dict(self, limit: int = 100) -> dict[str, Any]:
        """Count and the first ``limit`` collisions, JSON-ready."""
        n = min(len(self), limit)
        return {
            "count": len(self),
            "robot_radius": self.robot_radius,
            "first": [
                {
                    "segment": int(self.segment[i]),
                    "t": float(self.t[i]),
                    "point": [float(self.point[i, 0]), float(self.point[i, 1])],
                    "kind": COLLISION_KINDS[int(self.kind[i])],
                    "pixel": [int(self.pixel[i, 0]), int(self.pixel[i, 1])],
                }
                for i in range(n)
            ],
        }


@dataclass(frozen=True)
class Reachability:
    """The coverage cells of a map workplace for one start.

    ``status`` is uint8 ``(ny, nx)`` over the coverage grid (``status[iy, ix]``, row 0 at the
    bottom): 0 reachable (counted by coverage), 1 free but behind a passage narrower than the robot
    (``2 · robot_radius``), 2 free but walled off by obstacles or unknown space, 3 blocked (the
    cell's centre is within the robot radius of an obstacle, unknown space or the map's edge).
    """

    start: tuple[float, float]
    status: np.ndarray
    robot_radius: float

    def count(self, code: int) -> int:
        return int(np.count_nonzero(self.status == code))

    @property
    def n_reachable(self) -> int:
        """Reachable free cells: the denominator of coverage."""
        return self.count(REACHABLE)

    @property
    def n_unreachable(self) -> int:
        """Free cells the robot cannot reach from the start (narrow + enclosed)."""
        return self.count(NARROW) + self.count(ENCLOSED)

    def reasons(self) -> list[str]:
        """Sentences a user can read on what was left out and why."""
        out = []
        if self.count(NARROW):
            out.append(
                f"{self.count(NARROW)} free cells lie behind passages narrower than the robot "
                f"(2 x robot_radius = {2 * self.robot_radius:g} m)"
            )
        if self.count(ENCLOSED):
            out.append(
                f"{self.count(ENCLOSED)} free cells are walled off from the start by obstacles "
                "or unknown space"
            )
        return out

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "start": list(self.start),
            "reachable_cells": self.n_reachable,
            "unreachable_cells": {
                "narrow_passage": self.count(NARROW),
                "enclosed": self.count(ENCLOSED),
            },
            "blocked_cells": self.count(BLOCKED),
            "reasons": self.reasons(),
        }


def _shift(points: np.ndarray, by: tuple[float, float], sign: float) -> np.ndarray:
    out = np.array(points, dtype=np.float64, copy=True)
    out[:, 0] += sign * by[0]
    out[:, 1] += sign * by[1]
    return out


@dataclass(frozen=True, eq=False)
class MapWorkplace(Workplace):
    """A workplace with walls: the free space of a map for a robot of radius ``robot_radius``.

    ``width × height`` is the map's extent (``nx · resolution × ny · resolution``) from
    ``origin``, its lower-left corner in the map frame; ``cell`` is the coverage grid, anchored
    at ``origin``. Pixels are free, occupied or unknown; a position is *clear* when it is more
    than ``robot_radius + safety_margin`` (:attr:`clearance_radius`) from every occupied or
    unknown pixel and from the map's edge (the margin, :data:`SAFETY_MARGIN` of the radius by
    default, is room for tracking errors; a driven path is checked against :attr:`body`). A
    coverage cell counts as *free* when its centre is clear, and as *reachable* when that centre
    is joined to the start through clear space; coverage is the fraction of the reachable cells
    covered. Every method takes and returns map-frame metres. Build one with
    :meth:`Workplace.from_ros_map`, :meth:`Workplace.from_polygon` or
    :meth:`Workplace.from_array`.
    """

    origin: tuple[float, float] = (0.0, 0.0)
    resolution: float = 1.0
    robot_radius: float = 0.0
    safety_margin: float = 0.0
    """Extra distance (m) the plan keeps beyond ``robot_radius`` (see :data:`SAFETY_MARGIN`)."""
    source: Mapping[str, Any] = field(default_factory=dict)
    digest: str = ""
    _handle: Any = field(default=None, repr=False)
    _occupancy: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not isinstance(self._handle, _arnold.MapSpec):
            raise TypeError(
                "MapWorkplace is made by Workplace.from_ros_map, from_polygon or from_array"
            )
        _ = self._spec

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MapWorkplace) and self._key() == other._key()

    def __reduce__(self) -> tuple[Any, ...]:
        # The native map crosses a process boundary as its pixel classes; the receiver rebuilds
        # it (free space, erosion, reachability) with the same core, so it plans the same bits.
        ny, nx = self.pixel_shape
        return (
            _unpickle_map,
            (np.asarray(self.pixel_classes()).ravel().tobytes(), nx, ny, self.resolution,
             tuple(self.origin), self.robot_radius, self.safety_margin, self.cell,
             v.thaw(self.source), None if self._occupancy is None else np.asarray(self._occupancy)),
        )  # fmt: skip

    def __hash__(self) -> int:
        return hash(self._key())

    def _key(self) -> tuple[Any, ...]:
        return (self.width, self.height, self.cell, self.origin, self.resolution,
                self.robot_radius, self.safety_margin, self.digest)  # fmt: skip

    @property
    def clearance_radius(self) -> float:
        """The distance the plan keeps from obstacles, unknown space and the edge:
        ``robot_radius + safety_margin`` (the radius the free space is eroded by)."""
        return float(self._handle.robot_radius)

    @functools.cached_property
    def body(self) -> MapWorkplace:
        """The same map with no safety margin: the robot's body alone (what a driven path is
        checked against; :meth:`collisions` of this workplace checks the plan's clearance)."""
        if self.safety_margin == 0.0:
            return self
        ny, nx = self.pixel_shape
        return _unpickle_map(
            np.asarray(self.pixel_classes()).ravel().tobytes(), nx, ny, self.resolution,
            (self.origin[0], self.origin[1]), self.robot_radius, 0.0, self.cell,
            v.thaw(self.source),
            self._occupancy,
        )  # fmt: skip

    @property
    def pixel_shape(self) -> tuple[int, int]:
        """Map shape in pixels ``(ny, nx)``."""
        return (self._handle.ny, self._handle.nx)

    def params(self) -> dict[str, Any]:
        return {
            "kind": "map",
            "width": self.width,
            "height": self.height,
            "cell": self.cell,
            "origin": list(self.origin),
            "resolution": self.resolution,
            "robot_radius": self.robot_radius,
            "safety_margin": self.safety_margin,
            "pixels": list(self.pixel_shape),
            "source": dict(self.source),
            "digest": self.digest,
        }

    # Frames -------------------------------------------------------------------------------------

    def to_local(self, points: Any) -> np.ndarray:
        """Map frame → the local frame of the planning rectangle ``[0, width] × [0, height]``."""
        return _shift(v.points("points", points), self.origin, -1.0)

    def to_map(self, points: Any) -> np.ndarray:
        """Local frame → map frame (inverse of :meth:`to_local`)."""
        return _shift(v.points("points", points), self.origin, +1.0)

    # Geometry -----------------------------------------------------------------------------------

    def contains(self, p: tuple[float, float]) -> bool:
        x, y = v.point("p", p)
        ox, oy = self.origin
        return ox <= x <= ox + self.width and oy <= y <= oy + self.height

    def check_inside(self, name: str, p: Any) -> tuple[float, float]:
        """Validates a start: a point of the map's free space more than :attr:`clearance_radius`
        (``robot_radius + safety_margin``) from obstacles, unknown space and the edge. Raises ParameterError saying what it is too close
        to (and suggesting a clear point) otherwise."""
        x, y = v.point(name, p)
        try:
            self._handle.check_start((x, y), name)
        except ParameterError as exc:
            try:
                tip = f"; a clear start is {self.suggest_start()}"
            except ParameterError:
                tip = ""
            raise ParameterError(f"{exc}{tip}") from None
        return (x, y)

    def default_start(self) -> tuple[float, float]:
        """The start a planner uses when none is given: :meth:`suggest_start` (a
        ParameterError if no pixel is clear)."""
        return self.suggest_start()

    def suggest_start(self) -> tuple[float, float]:
        """A clear start from which coverage is possible (map frame); computed once per workplace
        (every planner's default start asks for it).

        Chosen in three steps: (1) the *largest reachable region*: the clear pixels split into
        the regions the robot can drive between, and the one whose start would count the most
        coverage cells wins (ties: the region found first, from the pixel with the most room);
        (2) *room around it*: the clear pixel centres of that region that lie in one of its
        coverage cells and whose clearance (distance to the nearest obstacle, unknown pixel or
        edge) is at least ``robot_radius + safety_margin + cell / 2``, or the region's largest clearance if no
        pixel has that much; (3) of those, the one nearest the centre of the map (ties: the
        lower row, then column). So a start never lands in a slot too narrow to hold a cell,
        nor in a small pocket beside a large free space. ParameterError if no pixel is clear.
        """
        return self._suggested_start

    @functools.cached_property
    def _suggested_start(self) -> tuple[float, float]:
        clear = np.asarray(self.clear_pixels())
        iy, ix = np.nonzero(clear)
        if not len(ix):
            raise ParameterError(
                "invalid workplace: the map has no clear point for the robot (every pixel is "
                f"within robot_radius + safety_margin = {self.clearance_radius:g} m of an "
                "obstacle, unknown space or the edge)"
            )
        res, (ox, oy) = self.resolution, self.origin
        pts = np.column_stack([ox + (ix + 0.5) * res, oy + (iy + 0.5) * res])
        room = np.asarray(self.clearance(pts))
        cells = np.asarray(self.cell_indices(pts))
        left = np.ones(len(pts), dtype=bool)
        best: tuple[int, np.ndarray, np.ndarray] | None = None
        order = np.lexsort((np.arange(len(pts)), -room))  # most room first
        for k in order:
            if not left[k]:
                continue
            if best is not None and len(np.unique(cells[left])) <= best[0]:
                break  # what is left cannot hold a larger region
            status = np.asarray(self.pixel_status(tuple(pts[k])))
            region = status[iy, ix] == REACHABLE
            region[k] = True
            left &= ~region
            reach = self.reachability(tuple(pts[k]))
            if best is None or reach.n_reachable > best[0]:
                best = (reach.n_reachable, region, reach.status)
        assert best is not None
        n_best, region, cell_status = best
        ok = region.copy()
        if n_best > 0:
            # only pixels in a cell the region's coverage counts
            ok &= cell_status.ravel()[cells] == REACHABLE
            if not ok.any():
                ok = region.copy()
        need = min(self.clearance_radius + self.cell / 2.0, float(room[ok].max()))
        ok &= room >= need
        d2 = (pts[:, 0] - (ox + self.width / 2)) ** 2 + (pts[:, 1] - (oy + self.height / 2)) ** 2
        cand = np.flatnonzero(ok)
        k = int(cand[np.lexsort((ix[cand], iy[cand], d2[cand]))[0]])
        return (float(pts[k, 0]), float(pts[k, 1]))

    def is_clear(self, points: Any) -> np.ndarray:
        """Whether each point (``(N, 2)``, map frame) is clear for the robot, bool ``(N,)``: more
        than :attr:`clearance_radius` (by 0.1 nm, so that exact tangencies are collisions) from every
        occupied or unknown pixel and the map's edge."""
        return v.frozen_array(self._handle.clear(v.points("points", points)))

    def clearance(self, points: Any) -> np.ndarray:
        """Exact distance (metres) from each point (``(N, 2)``, map frame) to the nearest
        occupied or unknown pixel (as a square) or the map's edge; 0 outside. float64 ``(N,)``."""
        return v.frozen_array(self._handle.clearance(v.points("points", points)))

    def collisions(self, path: Any, *, first: bool = False) -> Collisions:
        """The collision checker: every segment of ``path`` (float64 ``(N, 2)``, map frame) that
        comes within :attr:`clearance_radius` (``robot_radius + safety_margin``) of an occupied or
        unknown pixel or the map's edge (``ws.body.collisions`` checks the body alone).

        Exact per segment, not only at the points: the segment is tested against every obstacle
        pixel near it as a square, so a segment that jumps through a wall one pixel thick is
        caught. A distance of exactly the clearance radius counts as a collision. With ``first``,
        stops at the first colliding segment. A one-point path is checked as that point.
        """
        d = self._handle.collisions(v.points("path", path), v.boolean("first", first))
        return Collisions(
            segment=v.frozen_array(d["segment"]),
            t=v.frozen_array(d["t"]),
            point=v.frozen_array(d["point"]),
            kind=v.frozen_array(d["kind"]),
            pixel=v.frozen_array(d["pixel"]),
            robot_radius=self.clearance_radius,
        )

    def is_collision_free(self, path: Any) -> bool:
        """Whether no segment of ``path`` collides (:meth:`collisions` with ``first=True``)."""
        return len(self.collisions(path, first=True)) == 0

    def pixel_classes(self) -> np.ndarray:
        """uint8 ``(ny, nx)`` per pixel, row 0 at the bottom: 0 free, 1 occupied, 2 unknown."""
        return v.frozen_array(self._handle.classes())

    def clear_pixels(self) -> np.ndarray:
        """bool ``(ny, nx)``: pixels whose centre is clear (the free space eroded by the robot)."""
        return v.frozen_array(self._handle.clear_pixels())

    def occupancy(self) -> np.ndarray:
        """int8 ``(ny, nx)`` ``nav_msgs/OccupancyGrid`` values, row 0 at the bottom: the map's own
        values for a ROS map, else 0 free, 100 occupied, -1 unknown."""
        if self._occupancy is not None:
            return self._occupancy  # type: ignore[no-any-return]
        lut = np.array([0, 100, -1], dtype=np.int8)
        return v.frozen_array(lut[self.pixel_classes()])

    # Coverage -----------------------------------------------------------------------------------

    def reachability(self, start: Any) -> Reachability:
        """Classifies every coverage cell for a robot starting at ``start`` (map frame):
        reachable, free behind a narrow passage, free but enclosed, or blocked."""
        s = v.point("start", start)
        st = self._handle.cell_status(s, "start")
        return Reachability(start=s, status=v.frozen_array(st), robot_radius=self.clearance_radius)

    def cell_status(self, start: Any) -> np.ndarray:
        """``reachability(start).status``: uint8 ``(ny, nx)`` over the coverage grid."""
        return self.reachability(start).status

    def pixel_status(self, start: Any) -> np.ndarray:
        """Per pixel, by its centre, the codes of :attr:`Reachability.status`: uint8 ``(ny, nx)``
        (the eroded free space split into what the robot reaches from ``start`` and what not)."""
        s = v.point("start", start)
        return v.frozen_array(self._handle.pixel_status(s, "start"))

    def compress(self, path: Any) -> np.ndarray:
        """The Map onto the map's bounding rectangle (per-axis min–max), map frame ``(N, 2)``."""
        return self.to_map(_arnold.compress(self._spec, v.points("path", path)))

    def coverage(
        self, path: Any, method: CoverageMethod = "points", radius: float | None = None
    ) -> float:
        """Fraction of the coverage cells reachable from ``path[0]`` that ``path`` covers, in
        [0, 1]. ``method`` and ``radius`` as for a rectangle (``"footprint"`` counts every
        reachable cell within ``radius`` of the path). Raises ParameterError if ``path[0]`` is
        not a clear start."""
        return float(self.coverage_curve(path, method, radius)[-1])

    def coverage_curve(
        self, path: Any, method: CoverageMethod = "points", radius: float | None = None
    ) -> np.ndarray:
        """Coverage of the reachable cells after each point, float64 ``(N,)``, non-decreasing."""
        m, r = _method(method, radius)
        return v.frozen_array(self._handle.coverage_curve(v.points("path", path), m, r))

    def visit_counts(self, path: Any) -> np.ndarray:
        """Points per coverage cell, uint32 ``(ny, nx)`` (map-frame path)."""
        return _arnold.visit_counts(self._spec, self.to_local(path))

    def contraction(
        self, path: Any, onto: tuple[float, float] | None = None, *, target: Any = None
    ) -> Contraction:
        """The contraction (Eqs. 13–20) within the map's bounding rectangle, map frame
        (``target`` is a deprecated alias of ``onto``)."""
        t = v.point("onto", _alias("onto", onto, "target", target))
        if not self.contains(t):
            raise ParameterError(f"invalid onto = {t}: expected a point of the map's rectangle")
        out, factors = _arnold.contract(self._spec, self.to_local(path), self._local_point(t))
        return Contraction(path=v.frozen_array(self.to_map(out)), factors=factors, onto=t)

    def cell_indices(self, path: Any) -> np.ndarray:
        """The row-major coverage-cell index ``iy * nx + ix`` of each point (map frame), int64
        ``(N,)``; -1 outside the map."""
        return self._spec.cell_indices(self.to_local(path))

    def fold(self, path: Any) -> np.ndarray:
        """Every point folded into the map's rectangle as seen in mirrors at its edges (map
        frame, float64 ``(N, 2)``); walls inside the map are not mirrors."""
        return self.to_map(self._spec.fold(self.to_local(path)))

    # Planner hooks ------------------------------------------------------------------------------

    def _local_point(self, p: tuple[float, float]) -> tuple[float, float]:
        return (p[0] - self.origin[0], p[1] - self.origin[1])

    def _planning_point(self, p: tuple[float, float]) -> tuple[float, float]:
        """Validates a start (clear, joined to the free space) and moves it into the local
        frame the planner works in."""
        return self._local_point(self.check_inside("start", p))

    def _obstacle_map(self) -> Any:
        return self._handle

    def _from_planning(self, points: np.ndarray) -> np.ndarray:
        return self.to_map(points) if len(points) else np.zeros((0, 2))

    def _planned(self, plan: Any) -> Any:
        """Moves a plan made in the local frame (avoiding the obstacles, measured on the cells
        reachable from its start) into the map frame."""
        sections = tuple(
            dataclasses.replace(
                s,
                onto=tuple(self.to_map([s.onto])[0].tolist()),
                mapped_start=tuple(self.to_map([s.mapped_start])[0].tolist()),
            )
            for s in plan.sections
        )
        path = v.frozen_array(np.ascontiguousarray(self.to_map(plan.path)))
        return dataclasses.replace(plan, path=path, sections=sections)


def default_start(ws: Workplace) -> tuple[float, float]:
    """The start used when none is given: :meth:`Workplace.default_start` (the centre of a
    rectangle, the paper's (10, 10) on its 20 × 20; on a map :meth:`MapWorkplace.suggest_start`)."""
    return ws.default_start()


# Construction ------------------------------------------------------------------------------------


def _digest(classes: np.ndarray, extra: Any) -> str:
    h = hashlib.sha256(np.ascontiguousarray(classes).tobytes())
    h.update(repr(extra).encode())
    return h.hexdigest()[:16]


def _unpickle_map(
    classes: bytes,
    nx: int,
    ny: int,
    resolution: float,
    origin: tuple[float, float],
    robot_radius: float,
    safety_margin: float,
    cell: float,
    source: dict[str, Any],
    occupancy: Any,
) -> MapWorkplace:
    flat = np.frombuffer(classes, dtype=np.uint8).copy()
    handle = _arnold.map_from_classes(flat, nx, ny, resolution, origin,
                                      robot_radius + safety_margin, cell,
                                      max(MAX_PIXELS, nx * ny))  # fmt: skip
    return _make(handle, cell, source, (robot_radius, safety_margin), occupancy)


def _make(
    handle: Any,
    cell: float,
    source: dict[str, Any],
    radii: tuple[float, float],
    occupancy: Any = None,
) -> MapWorkplace:
    classes = handle.classes()
    return MapWorkplace(
        width=handle.width, height=handle.height, cell=cell, origin=handle.origin,
        resolution=handle.resolution, robot_radius=radii[0], safety_margin=radii[1],
        source=source,
        digest=_digest(classes, (handle.origin, handle.resolution)), _handle=handle,
        _occupancy=None if occupancy is None else v.frozen_array(occupancy),
    )  # fmt: skip


def _common(
    cell: Any, robot_radius: Any, safety_margin: Any, max_pixels: Any
) -> tuple[float, tuple[float, float], int]:
    """The checked cell, ``(robot_radius, safety_margin)`` (the margin's default filled in) and
    pixel limit of a map workplace."""
    r = v.real("robot_radius", robot_radius, minimum=0.0)
    if safety_margin is None:
        m = SAFETY_MARGIN * r
    else:
        m = v.real("safety_margin", safety_margin, minimum=0.0)
    return (
        v.real("cell", cell, positive=True),
        (r, m),
        v.integer("max_pixels", max_pixels, minimum=1),
    )


def from_ros_map(
    yaml: str | os.PathLike[str],
    cell: float = 0.5,
    robot_radius: float = 0.0,
    *,
    safety_margin: float | None = None,
    max_pixels: int = MAX_PIXELS,
) -> MapWorkplace:
    """A workplace from a ROS ``map_server`` map: its YAML file (``image`` relative to it,
    ``resolution``, ``origin: [x, y, yaw]``, ``negate``, ``occupied_thresh``, ``free_thresh``,
    optional ``mode``: trinary, scale or raw) and its PGM (P2/P5, or PPM P3/P6) or PNG image.

    Pixels follow nav2_map_server's rules (``docs/maps.md``): occupancy 0 is free, 100 occupied,
    anything else (-1, and the 1–99 of scale and raw modes) unknown; unknown space is not free.
    A non-zero yaw is refused. Raises OSError (FileNotFoundError) for a missing file,
    ParameterError naming the file and field for a malformed one, LimitError for an image of more
    than ``max_pixels`` pixels (read from its header, before decoding).
    """
    c, radii, mp = _common(cell, robot_radius, safety_margin, max_pixels)
    path = os.fspath(yaml)
    if not isinstance(path, str):
        raise TypeError(f"yaml must be a path, got {type(yaml).__name__}")
    handle, meta, occ = _arnold.map_from_ros(path, sum(radii), c, mp)
    source = {"type": "ros_map", "yaml": path, **meta}
    return _make(handle, c, source, radii, occ)


def from_array(
    occupancy: Any,
    resolution: float,
    origin: tuple[float, float] = (0.0, 0.0),
    cell: float = 0.5,
    robot_radius: float = 0.0,
    *,
    safety_margin: float | None = None,
    max_pixels: int = MAX_PIXELS,
) -> MapWorkplace:
    """A workplace from a 2-D occupancy array ``(ny, nx)``, row 0 at ``origin`` (the bottom, as
    in ``nav_msgs/OccupancyGrid``), pixels of side ``resolution`` metres.

    ``bool``: True is occupied. Integers: ROS values, 0 free, 100 occupied, -1 unknown; 1–99 are
    treated as unknown (neither free nor occupied). Other values raise ParameterError.
    """
    arr = np.asarray(occupancy)
    if arr.dtype.kind not in "biu":
        raise TypeError(
            f"occupancy must be a bool or integer array (ROS values 0/100/-1), got dtype {arr.dtype}"
        )
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] < 1:
        raise ParameterError(f"invalid occupancy with shape {arr.shape}: expected (ny, nx)")
    c, radii, mp = _common(cell, robot_radius, safety_margin, max_pixels)
    res = v.real("resolution", resolution, positive=True)
    o = v.point("origin", origin)
    if arr.size > mp:
        raise LimitError(f"map pixels = {arr.size} exceeds the limit of {mp}; raise max_pixels")
    if arr.dtype.kind == "b":
        classes = arr.astype(np.uint8)
    else:
        a = arr.astype(np.int64)
        bad = (a < -1) | (a > 100)
        if bad.any():
            iy, ix = np.argwhere(bad)[0]
            raise ParameterError(
                f"invalid occupancy[{iy}, {ix}] = {a[iy, ix]}: expected -1 (unknown), 0 (free) "
                "..100 (occupied)"
            )
        classes = np.full(a.shape, UNKNOWN, dtype=np.uint8)
        classes[a == 0] = FREE
        classes[a == 100] = OCCUPIED
    ny, nx = classes.shape
    flat = np.ascontiguousarray(classes.ravel())
    handle = _arnold.map_from_classes(flat, nx, ny, res, o, sum(radii), c, mp)
    return _make(handle, c, {"type": "array", "shape": [ny, nx]}, radii)


# Polygons ------------------------------------------------------------------------------------------

_WKT_TOKEN = re.compile(r"\(|\)|,|[^\s(),]+")
#: Text that is WKT (of any geometry type), not a file name.
_WKT_HEAD = re.compile(r"\s*[A-Za-z]+\s*(?:ZM|Z|M)?\s*(?:\(|EMPTY\b)", re.IGNORECASE)


def _count_vertices(obj: Any, depth: int) -> int:
    """Positions in a nested coordinate list of the given depth (2: ring, 3: polygon, 4: multi),
    counted without converting them."""
    if depth == 1:
        return 1
    if not isinstance(obj, list | tuple):
        raise ParameterError(f"invalid polygon coordinates: expected nested lists, got {obj!r:.60}")
    if depth == 2:
        return len(obj)
    return sum(_count_vertices(o, depth - 1) for o in obj)


def _ring(coords: Any, where: str) -> np.ndarray:
    try:
        arr = np.asarray(coords, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError(f"invalid polygon {where}: expected [[x, y], ...] numbers") from None
    if arr.ndim != 2 or arr.shape[1] < 2:
        raise ParameterError(f"invalid polygon {where} with shape {arr.shape}: expected (N, 2)")
    return np.ascontiguousarray(arr[:, :2])


def _geojson_polygons(obj: Any) -> list[list[np.ndarray]]:
    if not isinstance(obj, Mapping):
        raise ParameterError(f"invalid GeoJSON: expected an object, got {type(obj).__name__}")
    kind = obj.get("type")
    if kind == "Feature":
        geom = obj.get("geometry")
        if not isinstance(geom, Mapping):
            raise ParameterError("invalid GeoJSON Feature: it has no geometry")
        return _geojson_polygons(geom)
    if kind == "FeatureCollection":
        feats = obj.get("features")
        if not isinstance(feats, list) or not feats:
            raise ParameterError("invalid GeoJSON FeatureCollection: no features")
        return [p for f in feats for p in _geojson_polygons(f)]
    if kind == "GeometryCollection":
        return [p for g in obj.get("geometries", []) for p in _geojson_polygons(g)]
    coords: Any = obj.get("coordinates")
    polys: list[Any]
    if kind == "Polygon":
        n = _count_vertices(coords, 3)
        polys = [coords]
    elif kind == "MultiPolygon":
        n = _count_vertices(coords, 4)
        polys = coords
    else:
        raise ParameterError(
            f"invalid GeoJSON geometry type {kind!r}: expected Polygon or MultiPolygon (or a "
            "Feature / FeatureCollection of them)"
        )
    if n > MAX_VERTICES:
        raise LimitError(f"polygon vertices = {n} exceeds the limit of {MAX_VERTICES}")
    return [
        [_ring(r, f"{kind} polygon {i} ring {j}") for j, r in enumerate(p)]
        for i, p in enumerate(polys)
    ]


def _wkt_polygons(text: str) -> list[list[np.ndarray]]:
    if text.count(",") + 1 > MAX_VERTICES:
        raise LimitError(f"polygon vertices > {MAX_VERTICES} (the limit) in the WKT text")
    tokens = _WKT_TOKEN.findall(text)
    pos = 0

    def peek() -> str:
        return tokens[pos] if pos < len(tokens) else ""

    def take(expected: str | None = None) -> str:
        nonlocal pos
        tok = peek()
        if expected is not None and tok.upper() != expected:
            raise ParameterError(f"invalid WKT: expected {expected!r} at token {pos}, got {tok!r}")
        pos += 1
        return tok

    def ring() -> list[list[float]]:
        take("(")
        pts = []
        while True:
            xy = []
            while peek() not in (",", ")", ""):
                try:
                    xy.append(float(take()))
                except ValueError:
                    raise ParameterError(f"invalid WKT: bad number {tokens[pos - 1]!r}") from None
            if len(xy) < 2:
                raise ParameterError("invalid WKT: a position needs x and y")
            pts.append(xy[:2])
            if take() == ")":
                return pts

    def polygon() -> list[list[list[float]]]:
        take("(")
        rings = [ring()]
        while peek() == ",":
            take(",")
            rings.append(ring())
        take(")")
        return rings

    head = take().upper()
    if peek().upper() in ("Z", "M", "ZM"):
        take()
    if peek().upper() == "EMPTY":
        raise ParameterError(f"invalid WKT: {head} EMPTY has no area")
    if head == "POLYGON":
        polys = [polygon()]
    elif head == "MULTIPOLYGON":
        take("(")
        polys = [polygon()]
        while peek() == ",":
            take(",")
            polys.append(polygon())
        take(")")
    else:
        raise ParameterError(f"invalid WKT geometry {head!r}: expected POLYGON or MULTIPOLYGON")
    if pos != len(tokens):
        raise ParameterError(f"invalid WKT: unexpected text after the geometry ({peek()!r})")
    return [[_ring(r, f"WKT polygon {i} ring {j}") for j, r in enumerate(p)]
            for i, p in enumerate(polys)]  # fmt: skip


def _text_polygons(
    text: str, where: str
) -> tuple[list[list[np.ndarray]], Mapping[str, Any] | None]:
    s = text.lstrip()
    if s.startswith("{"):
        try:
            obj = json.loads(s)
        except json.JSONDecodeError as exc:
            raise ParameterError(f"invalid GeoJSON in {where}: {exc}") from None
        if not isinstance(obj, dict):
            raise ParameterError(f"invalid GeoJSON in {where}: expected an object")
        return _geojson_polygons(obj), obj
    if _WKT_HEAD.match(s):
        return _wkt_polygons(s), None
    raise ParameterError(
        f"invalid polygon {where}: expected GeoJSON (an object) or WKT (POLYGON / MULTIPOLYGON)"
    )


def polygons_of(geometry: Any) -> list[list[np.ndarray]]:
    """Polygons (each a list of rings, the outer one first, each float64 ``(N, 2)``) of a WKT or
    GeoJSON string, a GeoJSON or WKT file path, a GeoJSON dict, or any object with
    ``__geo_interface__`` (shapely, geopandas). Coordinates as given (no projection)."""
    return _read_polygons(geometry)[0]


def _read_polygons(geometry: Any) -> tuple[list[list[np.ndarray]], Mapping[str, Any] | None]:
    """:func:`polygons_of` and the GeoJSON object they came from (None for WKT and
    ``__geo_interface__``, which carry no reference system)."""
    if hasattr(geometry, "__geo_interface__"):
        return _geojson_polygons(geometry.__geo_interface__), None
    if isinstance(geometry, Mapping):
        return _geojson_polygons(geometry), geometry
    if isinstance(geometry, os.PathLike) or (
        isinstance(geometry, str)
        and not geometry.lstrip().startswith("{")
        and not _WKT_HEAD.match(geometry)
    ):
        path = os.fspath(geometry)
        size = os.stat(path).st_size  # OSError (FileNotFoundError) if missing
        if size > MAX_TEXT_BYTES:
            raise LimitError(f"polygon file {path} has {size} bytes; the limit is {MAX_TEXT_BYTES}")
        with open(path, encoding="utf-8") as fh:
            try:
                text = fh.read()
            except UnicodeDecodeError:
                raise ParameterError(f"invalid polygon file {path}: not UTF-8 text") from None
        return _text_polygons(text, f"file {path}")
    if isinstance(geometry, str):
        if len(geometry) > MAX_TEXT_BYTES:
            raise LimitError(f"polygon text of {len(geometry)} characters exceeds the limit")
        return _text_polygons(geometry, "text")
    raise TypeError(
        "geometry must be WKT or GeoJSON text, a file path, a GeoJSON dict or an object with "
        f"__geo_interface__, got {type(geometry).__name__}"
    )


def from_polygon(
    geometry: Any,
    cell: float = 0.5,
    robot_radius: float = 0.0,
    *,
    resolution: float | None = None,
    margin: float = 0.0,
    safety_margin: float | None = None,
    crs: str = "auto",
    max_pixels: int = MAX_PIXELS,
) -> MapWorkplace:
    """A workplace from a polygon with holes (a field boundary and its trees): WKT, GeoJSON
    ``Polygon`` / ``MultiPolygon`` / ``Feature`` / ``FeatureCollection`` (text, file or dict),
    or an object with ``__geo_interface__``.

    Coordinates are metres, except GeoJSON in WGS 84 longitude/latitude (RFC 7946; ``crs="auto"``
    detects it as :mod:`arnold_ccpp.geo` describes, ``"wgs84"`` forces it, ``"metres"`` turns it
    off), which is projected to the UTM zone of its centroid (needs ``pyproj``, the ``[geo]``
    extra): the workplace is then in UTM metres, ``source["crs"]`` records the projection and
    the command line writes ``path.geojson`` back in WGS 84.

    The polygon is rasterised at ``resolution`` (default: ``cell / 10``, coarsened if needed so
    the map has at most 4 M pixels): a pixel is free when its centre is inside (even-odd rule
    over the rings). The map spans the bounding box grown by ``margin``. Raises ParameterError
    for a geometry that is not a polygon, NaN coordinates, rings with no area or that intersect
    themselves; LimitError over 10^6 vertices or ``max_pixels`` pixels.
    """
    c, radii, mp = _common(cell, robot_radius, safety_margin, max_pixels)
    m = v.real("margin", margin, minimum=0.0)
    crs_choice = v.choice("crs", crs, ("auto", "wgs84", "metres"))
    polys, gj = _read_polygons(geometry)
    crs_record: dict[str, Any] | None = None
    if crs_choice == "wgs84" or (crs_choice == "auto" and gj is not None
                                 and geo.is_geographic(gj, polys)):  # fmt: skip
        polys, crs_record = geo.project(polys)
    if resolution is None:
        allx = np.concatenate([p[0][:, 0] for p in polys])
        ally = np.concatenate([p[0][:, 1] for p in polys])
        if not (np.isfinite(allx).all() and np.isfinite(ally).all()):
            res = c / 10.0  # the core names the bad vertex
        else:
            area = (np.ptp(allx) + 2 * m) * (np.ptp(ally) + 2 * m)
            res = max(c / 10.0, math.sqrt(area / AUTO_PIXELS))
    else:
        res = v.real("resolution", resolution, positive=True)
    handle = _arnold.map_from_polygons(polys, res, sum(radii), c, mp, m)
    n = sum(len(ring) for p in polys for ring in p)
    source: dict[str, Any] = {"type": "polygon", "polygons": len(polys), "vertices": n}
    if crs_record is not None:
        source["crs"] = crs_record
    return _make(handle, c, source, radii)


# Outputs -------------------------------------------------------------------------------------------


def headings(path: Any) -> np.ndarray:
    """Yaw (radians) along a path, float64 ``(N,)``: the direction of the segment leaving each
    point (the last point keeps the previous one; a repeated point keeps the previous yaw)."""
    p = v.points("path", path)
    n = p.shape[0]
    yaw = np.zeros(n)
    if n < 2:
        return yaw
    d = np.diff(p, axis=0)
    seg = np.arctan2(d[:, 1], d[:, 0])
    moving = np.hypot(d[:, 0], d[:, 1]) > 0
    last = 0.0
    first = np.flatnonzero(moving)
    if first.size:
        last = float(seg[first[0]])
    for i in range(n - 1):
        if moving[i]:
            last = float(seg[i])
        yaw[i] = last
    yaw[-1] = last
    return yaw


def path_feature(path: Any, properties: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A GeoJSON ``Feature`` with the path as a ``LineString`` (map-frame metres, the input's
    coordinates) and ``properties`` (with the package name and version added)."""
    p = v.points("path", path)
    props = {"package": "arnold-ccpp", "version": __version__, **dict(properties or {})}
    return {
        "type": "Feature",
        "geometry": {"type": "LineString", "coordinates": p.tolist()},
        "properties": props,
    }


def _untimed(path: Any) -> Any:
    """The path as the samples of a timed trajectory (all at t = 0, at rest), so the
    ``nav_msgs/Path`` writers of :mod:`arnold_ccpp.drive` serve plans as well."""
    from . import drive

    p = v.points("path", path)
    samples = np.zeros((p.shape[0], 8))
    samples[:, 1:3] = p
    samples[:, 3] = headings(p)

    class Untimed(drive._Timed):
        pass

    u = Untimed()
    u.samples = samples
    return u


def nav_path(path: Any, frame_id: str = "map") -> dict[str, Any]:
    """A ``nav_msgs/Path``-shaped dict: ``header.frame_id``, and one ``geometry_msgs/
    PoseStamped`` per point with position (x, y, 0) and the orientation quaternion of the yaw
    along the path (:func:`headings`). Stamps are zero (a plan has no timing; ``arnold-ccpp
    drive`` makes a timed one)."""
    return _untimed(path).to_nav_path(frame_id)  # type: ignore[no-any-return]


def write_outputs(
    out: str | os.PathLike[str],
    path: Any,
    properties: Mapping[str, Any],
    ws: MapWorkplace | None = None,
) -> list[str]:
    """Writes ``path.geojson`` (a LineString feature echoing ``properties``) and the
    ``nav_msgs/Path``-shaped ``nav_path.json`` and ``nav_path.yaml`` (what a ROS 2 node loads
    without this package) into the folder ``out``, each atomically. Returns the file names.
    On a workplace projected from WGS 84 (``ws.source["crs"]``) ``path.geojson`` is written back
    in longitude/latitude (RFC 7946); the nav paths stay in the map frame (UTM metres)."""
    from ._io import write_json

    crs = None if ws is None else ws.source.get("crs")
    pts = v.points("path", path)
    geo_pts = pts if crs is None else geo.to_lonlat(pts, crs)
    props = dict(properties) if crs is None else {**properties, "crs": v.thaw(crs)}
    write_json(os.path.join(out, "path.geojson"), path_feature(geo_pts, props))
    u = _untimed(path)
    u.write_nav_path(os.path.join(out, "nav_path.json"), format="json")
    u.write_nav_path(os.path.join(out, "nav_path.yaml"), format="yaml")
    return ["path.geojson", "nav_path.json", "nav_path.yaml"]


def describe(ws: MapWorkplace, start: Sequence[float]) -> dict[str, Any]:
    """Map facts for a report: the workplace, and the reachable and unreachable cells."""
    return {"workplace": ws.params(), "reachability": ws.reachability(start).to_json_dict()}


_MAP_FACTORIES.update(ros_map=from_ros_map, polygon=from_polygon, array=from_array)
