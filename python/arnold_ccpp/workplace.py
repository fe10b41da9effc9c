"""The workplace Ω = [0, W] × [0, H] on a grid (paper Eqs. 10–12), the Map and the contraction."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from . import _arnold
from . import _validate as v

if TYPE_CHECKING:
    from .maps import MapWorkplace
    from .planner import Plan

CoverageMethod = Literal["points", "segments", "footprint"]


def _method(method: Any, radius: Any) -> tuple[str, float | None]:
    """Coerces the types of a coverage method; the core checks the values (one message each)."""
    if not isinstance(method, str):
        raise TypeError(f"method must be a string, got {type(method).__name__}")
    return method, None if radius is None else v.number("radius", radius)


@dataclass(frozen=True)
class Contraction:
    """A contracted path (Eqs. 13–20): ``path`` float64 ``(N, 2)``, read-only, row 0 == ``onto``;
    ``factors`` the axis factors ``(kx, ky)`` in [0, 1]; ``onto`` the point it was contracted
    onto."""

    path: np.ndarray
    factors: tuple[float, float]
    onto: tuple[float, float]

    @property
    def target(self) -> tuple[float, float]:
        """Deprecated alias of :attr:`onto`."""
        v.deprecated("Contraction.target", "Contraction.onto")
        return self.onto


@dataclass(frozen=True)
class Workplace:
    """A ``width × height`` workplace on square cells of side ``cell``.

    Cell ``(ix, iy)`` covers ``[ix·cell, (ix+1)·cell) × [iy·cell, (iy+1)·cell)``; a point on the
    far edge (``x == width``) belongs to the last cell; points outside Ω are ignored by coverage.
    If ``width`` is not a multiple of ``cell``, the last column is a partial cell.
    """

    width: float = 20.0
    height: float = 20.0
    cell: float = 1.0

    def __post_init__(self) -> None:
        for name in ("width", "height", "cell"):
            object.__setattr__(self, name, v.real(name, getattr(self, name), positive=True))
        _ = self._spec

    def __getstate__(self) -> dict[str, Any]:
        # The native spec is rebuilt (and revalidated) on first use after unpickling.
        return {k: x for k, x in self.__dict__.items() if k != "_spec"}

    @functools.cached_property
    def _spec(self) -> _arnold.WorkplaceSpec:
        return _arnold.WorkplaceSpec(self.width, self.height, self.cell)

    @property
    def shape(self) -> tuple[int, int]:
        """Grid shape ``(ny, nx)`` (rows, columns), as returned by :meth:`visit_counts`."""
        return (self._spec.ny, self._spec.nx)

    @property
    def n_cells(self) -> int:
        ny, nx = self.shape
        return ny * nx

    def params(self) -> dict[str, Any]:
        return {"width": self.width, "height": self.height, "cell": self.cell}

    def default_start(self) -> tuple[float, float]:
        """The start a planner uses when none is given: the workplace's centre (the paper's
        (10, 10) on its 20 × 20 workplace)."""
        return (self.width / 2.0, self.height / 2.0)

    def contains(self, p: tuple[float, float]) -> bool:
        x, y = v.point("p", p)
        return 0.0 <= x <= self.width and 0.0 <= y <= self.height

    def check_inside(self, name: str, p: Any) -> tuple[float, float]:
        """Validates a point that must lie in Ω (a start or a target)."""
        x, y = v.point(name, p)
        if not (0.0 <= x <= self.width and 0.0 <= y <= self.height):
            raise v.ParameterError(
                f"invalid {name} = ({x}, {y}): expected a point in "
                f"[0, {self.width}] x [0, {self.height}]"
            )
        return (x, y)

    def compress(self, path: Any) -> np.ndarray:
        """The Map (docs/conventions.md#map): per-axis min–max of the whole path onto Ω.

        ``x' = (x − min x) / (max x − min x) · W`` (likewise y with H); a degenerate axis
        (max == min) maps to the middle. Returns float64 ``(N, 2)``.
        """
        return _arnold.compress(self._spec, v.points("path", path))

    def coverage(
        self, path: Any, method: CoverageMethod = "points", radius: float | None = None
    ) -> float:
        """Coverage rate of ``path`` in [0, 1].

        ``method="points"`` (default, Eq. 11, the paper's numbers): a cell counts once it holds a
        point; points outside Ω are ignored. ``"segments"``: every (closed) cell that the straight
        segment between consecutive points passes through. ``"footprint"``: every cell within
        ``radius`` of the path (a robot or sensor footprint; ``radius`` > 0 required).
        """
        m, r = _method(method, radius)
        return _arnold.coverage(self._spec, v.points("path", path), m, r)

    def coverage_curve(
        self, path: Any, method: CoverageMethod = "points", radius: float | None = None
    ) -> np.ndarray:
        """Coverage after each point, float64 ``(N,)``, computed incrementally (non-decreasing);
        ``method`` and ``radius`` as in :meth:`coverage`."""
        m, r = _method(method, radius)
        return _arnold.coverage_curve(self._spec, v.points("path", path), m, r)

    def visit_counts(self, path: Any) -> np.ndarray:
        """Points per cell, uint32 ``(ny, nx)``; ``counts[iy, ix]``."""
        return _arnold.visit_counts(self._spec, v.points("path", path))

    def contraction(
        self, path: Any, onto: tuple[float, float] | None = None, *, target: Any = None
    ) -> Contraction:
        """Contracts a path lying in Ω so its first point lands on ``onto`` (Eqs. 13–20).

        Per axis, with start ``s`` and end point ``e``: if ``s > e`` the axis is scaled by
        ``k = e / s`` towards 0, else by ``k = (W − e) / (W − s)`` towards W; ``s == e`` is the
        identity. The result stays in Ω and row 0 equals ``onto`` exactly. ``target`` is a
        deprecated alias of ``onto`` (``target`` elsewhere is a coverage fraction).
        """
        point = _alias("onto", onto, "target", target)
        t = self.check_inside("onto", point)
        out, factors = _arnold.contract(self._spec, v.points("path", path), t)
        return Contraction(path=v.frozen_array(out), factors=factors, onto=t)

    def contract(
        self, path: Any, onto: tuple[float, float] | None = None, *, target: Any = None
    ) -> np.ndarray:
        """The contracted path of :meth:`contraction`: float64 ``(N, 2)``, read-only, row 0 ==
        ``onto``."""
        return self.contraction(path, _alias("onto", onto, "target", target)).path

    def cell_indices(self, path: Any) -> np.ndarray:
        """The row-major cell index ``iy * nx + ix`` of each point (the cell that coverage counts
        it in: the far edge belongs to the last cell), int64 ``(N,)``; -1 outside Ω."""
        return self._spec.cell_indices(v.points("path", path))

    def fold(self, path: Any) -> np.ndarray:
        """Every point folded into Ω as seen in mirrors at the walls (specular reflection on each
        axis, the unfolded picture of a path that bounces off the walls): float64 ``(N, 2)``."""
        return self._spec.fold(v.points("path", path))

    # Workplaces with walls (arnold_ccpp.maps) ----------------------------------------------------

    @staticmethod
    def from_ros_map(
        yaml: Any,
        cell: float = 0.5,
        robot_radius: float = 0.0,
        *,
        safety_margin: float | None = None,
        max_pixels: int = 16_000_000,
    ) -> MapWorkplace:
        """A workplace from a ROS ``map_server`` YAML and its image: see
        :func:`arnold_ccpp.maps.from_ros_map`."""
        return _MAP_FACTORIES["ros_map"](yaml, cell, robot_radius, safety_margin=safety_margin,
                            max_pixels=max_pixels)  # fmt: skip

    @staticmethod
    def from_polygon(
        geometry: Any,
        cell: float = 0.5,
        robot_radius: float = 0.0,
        *,
        resolution: float | None = None,
        margin: float = 0.0,
        safety_margin: float | None = None,
        crs: str = "auto",
        max_pixels: int = 16_000_000,
    ) -> MapWorkplace:
        """A workplace from a polygon with holes (WKT, GeoJSON, ``__geo_interface__``): see
        :func:`arnold_ccpp.maps.from_polygon`."""
        return _MAP_FACTORIES["polygon"](geometry, cell, robot_radius, resolution=resolution, margin=margin,
                            safety_margin=safety_margin, crs=crs,
                            max_pixels=max_pixels)  # fmt: skip

    @staticmethod
    def from_array(
        occupancy: Any,
        resolution: float,
        origin: tuple[float, float] = (0.0, 0.0),
        cell: float = 0.5,
        robot_radius: float = 0.0,
        *,
        safety_margin: float | None = None,
        max_pixels: int = 16_000_000,
    ) -> MapWorkplace:
        """A workplace from an occupancy array (bool, or ROS values 0/100/-1): see
        :func:`arnold_ccpp.maps.from_array`."""
        return _MAP_FACTORIES["array"](occupancy, resolution, origin, cell, robot_radius,
                          safety_margin=safety_margin, max_pixels=max_pixels)  # fmt: skip

    # Planner hooks: a rectangle plans in its own frame; a map workplace overrides them.

    def _planning_point(self, p: tuple[float, float]) -> tuple[float, float]:
        return p

    def _planned(self, plan: Plan) -> Plan:
        return plan

    def _departure(self, start: tuple[float, float]) -> np.ndarray:
        """Rows a path from ``start`` begins with before the planner's first point (a map
        workplace: the move out of its safety margin); none on a rectangle."""
        return np.zeros((0, 2))

    def _obstacle_map(self) -> Any:
        """The map the planner must avoid obstacles on (None: a plain rectangle)."""
        return None

    def _from_planning(self, points: np.ndarray) -> np.ndarray:
        return points


#: The map workplaces' constructors, registered by :mod:`arnold_ccpp.maps` (which the package
#: imports), so this module need not import the module that builds on it.
_MAP_FACTORIES: dict[str, Callable[..., MapWorkplace]] = {}


def _alias(name: str, value: Any, old: str, old_value: Any) -> Any:
    """The value of a renamed parameter given by its new or (deprecated) old keyword."""
    if old_value is not None:
        if value is not None:
            raise TypeError(f"give {name} or its deprecated alias {old}, not both")
        v.deprecated(f"the keyword {old}=", f"{name}=", stacklevel=4)
        return old_value
    if value is None:
        raise TypeError(f"missing required argument {name!r}")
    return value
