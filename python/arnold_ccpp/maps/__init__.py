"""Real workplaces: occupancy-grid maps, polygons with holes and occupancy arrays, a robot radius,
coverage of the reachable free space, the collision checker, and map-aware outputs.

Make one with :meth:`Workplace.from_ros_map`, :meth:`Workplace.from_polygon` or
:meth:`Workplace.from_array` (the functions of this module of the same names). Coordinates are
metres in the map's own frame everywhere: starts in, paths out. ``docs/maps.md`` states every rule
(how a pixel becomes free, occupied or unknown; when a coverage cell counts; what the collision
checker tests).
"""

from __future__ import annotations

from ..workplace import _MAP_FACTORIES
from .build import from_array, from_polygon, from_ros_map
from .outputs import describe, headings, nav_path, path_feature, write_outputs
from .polygons import polygons_of
from .results import (
    AUTO_PIXELS,
    BLOCKED,
    CELL_STATUS,
    COLLISION_KINDS,
    ENCLOSED,
    FREE,
    MAX_PIXELS,
    MAX_TEXT_BYTES,
    MAX_VERTICES,
    NARROW,
    OCCUPIED,
    REACHABLE,
    SAFETY_MARGIN,
    UNKNOWN,
    Collisions,
    Reachability,
)
from .workplace import MapWorkplace, default_start

__all__ = [
    "AUTO_PIXELS", "BLOCKED", "CELL_STATUS", "COLLISION_KINDS", "ENCLOSED", "FREE", "MAX_PIXELS",
    "MAX_TEXT_BYTES", "MAX_VERTICES", "NARROW", "OCCUPIED", "REACHABLE", "SAFETY_MARGIN",
    "UNKNOWN", "Collisions", "MapWorkplace", "Reachability", "default_start", "describe",
    "from_array", "from_polygon", "from_ros_map", "headings", "nav_path", "path_feature",
    "polygons_of", "write_outputs",
]  # fmt: skip

_MAP_FACTORIES.update(ros_map=from_ros_map, polygon=from_polygon, array=from_array)
