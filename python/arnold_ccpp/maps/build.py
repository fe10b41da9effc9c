"""Making map workplaces: from a ROS map, from an occupancy array, from polygons with holes."""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from .. import _arnold, geo
from .. import _validate as v
from ..errors import LimitError, ParameterError
from .polygons import _read_polygons
from .results import AUTO_PIXELS, FREE, MAX_PIXELS, OCCUPIED, SAFETY_MARGIN, UNKNOWN
from .workplace import MapWorkplace, _make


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
