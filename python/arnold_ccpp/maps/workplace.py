"""The map workplace: :class:`MapWorkplace` (frames, geometry, the collision checker, coverage of
the reachable free space, the planner hooks) and how it crosses a process boundary (pickling)."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _arnold
from .. import _validate as v
from ..errors import ParameterError
from ..workplace import Contraction, CoverageMethod, Workplace, _alias, _method
from .margin import MarginExit, leave_margin
from .results import MAX_PIXELS, REACHABLE, Collisions, Reachability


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
        """Validates a start: a point of the map's free space clear for the robot's body (more
        than ``robot_radius`` from obstacles, unknown space and the edge) and joined to the free
        space; one inside the safety margin is a start too (a plan from it begins with
        :meth:`leave_margin`'s move). Raises ParameterError saying what it is too close to (and
        suggesting a clear point) otherwise."""
        x, y = v.point(name, p)
        try:
            self.leave_margin((x, y), name)
        except ParameterError as exc:
            try:
                tip = f"; a clear start is {self.suggest_start()}"
            except ParameterError:
                tip = ""
            raise ParameterError(f"{exc}{tip}") from None
        return (x, y)

    def leave_margin(self, start: Any, name: str = "start") -> MarginExit:
        """Where a robot at ``start`` (map frame) begins to plan: ``start`` if it is clear, else
        the end of the shortest body-clear straight move out of the safety margin
        (:func:`arnold_ccpp.maps.margin.leave_margin`); ParameterError for a start not clear for
        the body. Every planner, ``mirror_mapping``, ``patrol``, ``drive`` and studies plan from
        its ``point`` and begin their path with the move (a transit). Computed once per start."""
        s = v.point(name, start)
        got = self._exits.get(s)
        if got is None:
            got = self._exits[s] = leave_margin(self, s, name)
        return got

    @functools.cached_property
    def _exits(self) -> dict[tuple[float, float], MarginExit]:
        return {}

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
        st = self._handle.cell_status(self.leave_margin(s).point, "start")
        return Reachability(start=s, status=v.frozen_array(st), robot_radius=self.clearance_radius)

    def cell_status(self, start: Any) -> np.ndarray:
        """``reachability(start).status``: uint8 ``(ny, nx)`` over the coverage grid."""
        return self.reachability(start).status

    def pixel_status(self, start: Any) -> np.ndarray:
        """Per pixel, by its centre, the codes of :attr:`Reachability.status`: uint8 ``(ny, nx)``
        (the eroded free space split into what the robot reaches from ``start`` and what not)."""
        s = v.point("start", start)
        return v.frozen_array(self._handle.pixel_status(self.leave_margin(s).point, "start"))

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
        pts = v.points("path", path)
        start = None
        if len(pts):
            p0 = (float(pts[0, 0]), float(pts[0, 1]))
            start = self.leave_margin(p0, "path[0]").point
        return v.frozen_array(self._handle.coverage_curve(pts, m, r, start))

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
        """Validates a start and moves the point a plan from it begins at (out of the safety
        margin, :meth:`leave_margin`) into the local frame the planner works in."""
        self.check_inside("start", p)
        return self._local_point(self.leave_margin(p).point)

    def _departure(self, start: tuple[float, float]) -> np.ndarray:
        """The rows a path from ``start`` begins with before the planner's first point: the
        start itself when it lay inside the safety margin (the move out of it is the segment to
        the planner's first row), none otherwise. Map frame, float64 ``(k, 2)``."""
        e = self.leave_margin(start)
        return np.array([e.start], dtype=np.float64) if e.moved else np.zeros((0, 2))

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
        plan = dataclasses.replace(plan, path=path, sections=sections)
        head = self._departure(tuple(plan.parameters["start"]))
        return _with_departure(self, plan, head) if len(head) else plan


def _with_departure(ws: MapWorkplace, plan: Any, head: np.ndarray) -> Any:
    """``plan`` (map frame) beginning with the move out of the safety margin: ``head`` (the
    start) prepended, the move reported as the first transit, every row index shifted, and the
    coverage measured on the whole path (from the cells reachable from the move's end)."""
    k = len(head)
    path = v.frozen_array(np.ascontiguousarray(np.vstack([head, plan.path])))
    move = float(np.hypot(*(path[k] - path[0])))
    curve = np.asarray(ws.coverage_curve(path))
    hit = np.flatnonzero(curve >= plan.target)
    reached_at = plan.reached_at
    if reached_at is not None:
        reached_at = int(hit[0]) if len(hit) else reached_at + k
    sections = tuple(dataclasses.replace(s, first_index=s.first_index + k) for s in plan.sections)
    transits = ((0, k),) + tuple((a + k, b) for a, b in plan.transits)
    return dataclasses.replace(
        plan, path=path, sections=sections, iterations=plan.iterations + k,
        coverage=float(curve[-1]), reached_at=reached_at, path_length=plan.path_length + move,
        transits=transits, transit_length=plan.transit_length + move,
    )  # fmt: skip


def default_start(ws: Workplace) -> tuple[float, float]:
    """The start used when none is given: :meth:`Workplace.default_start` (the centre of a
    rectangle, the paper's (10, 10) on its 20 × 20; on a map :meth:`MapWorkplace.suggest_start`)."""
    return ws.default_start()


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
