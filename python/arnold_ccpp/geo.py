"""Geographic coordinates: field boundaries as GIS tools write them.

GeoJSON's coordinates are WGS 84 longitude and latitude in degrees (RFC 7946, §4), which is what
a field exported from QGIS or a GNSS survey holds. The planner works in metres, so such a
boundary is projected to the Universal Transverse Mercator zone of its centroid (EPSG 326zz
north of the equator, 327zz south), planned there, and the path is written back in WGS 84
(``path.geojson``); the projection is recorded in the workplace's ``source["crs"]`` and so in
every report. Projecting needs ``pyproj`` (the ``[geo]`` extra).

A GeoJSON geometry is taken as geographic when it carries no ``crs`` member naming another
reference system (the pre-2016 GeoJSON convention; ``urn:ogc:def:crs:OGC:1.3:CRS84`` and EPSG
4326 count as WGS 84), every position lies within ±180° longitude and ±90° latitude, and the
whole boundary spans less than :data:`MAX_SPAN_DEGREES` in each axis. Projected input (UTM and
other metric frames, whose coordinates are metres) keeps being read as metres: a workplace of
metres that fits within one unit in each axis is not a field a robot patrols.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .errors import ArnoldError

#: Largest extent (degrees of longitude or latitude) a geographic boundary may span: about
#: 111 km of latitude, far beyond any field a robot covers; larger extents are read as metres.
MAX_SPAN_DEGREES = 1.0
_WGS84_NAMES = ("urn:ogc:def:crs:OGC:1.3:CRS84", "urn:ogc:def:crs:EPSG::4326", "EPSG:4326",
                "CRS84", "OGC:CRS84")  # fmt: skip


class MissingExtraError(ArnoldError, ImportError):
    """An optional dependency is needed for what was asked (the message names the extra)."""


def _crs_name(obj: Mapping[str, Any]) -> str | None:
    crs = obj.get("crs")
    if not isinstance(crs, Mapping):
        return None
    props = crs.get("properties")
    name = props.get("name") if isinstance(props, Mapping) else None
    return str(name) if name is not None else str(crs.get("type", ""))


def is_geographic(obj: Mapping[str, Any], polygons: list[list[np.ndarray]]) -> bool:
    """Whether a GeoJSON object's ``polygons`` are WGS 84 longitude/latitude (see the module
    documentation for the rule)."""
    name = _crs_name(obj)
    if name is not None and name.upper() not in (n.upper() for n in _WGS84_NAMES):
        return False
    pts = np.concatenate([ring for poly in polygons for ring in poly])
    if not np.isfinite(pts).all():
        return False  # the core names the bad vertex
    lon, lat = pts[:, 0], pts[:, 1]
    in_range = bool(np.all(np.abs(lon) <= 180.0) and np.all(np.abs(lat) <= 90.0))
    span = max(float(np.ptp(lon)), float(np.ptp(lat)))
    return in_range and span < MAX_SPAN_DEGREES


def utm_epsg(lon: float, lat: float) -> int:
    """The EPSG code of the UTM zone holding ``(lon, lat)`` (degrees): 32601–32660 north of the
    equator, 32701–32760 south."""
    zone = min(int(math.floor((lon + 180.0) / 6.0)) + 1, 60)
    return (32600 if lat >= 0 else 32700) + zone


def _pyproj() -> Any:
    try:
        import pyproj
    except ImportError:
        raise MissingExtraError(
            "GeoJSON coordinates are WGS 84 longitude/latitude; projecting them to metres needs "
            "pyproj: pip install 'arnold-ccpp[geo]'"
        ) from None
    return pyproj


def project(polygons: list[list[np.ndarray]]) -> tuple[list[list[np.ndarray]], dict[str, Any]]:
    """The polygons (lon/lat degrees) in metres of the UTM zone of their centroid, and the
    record of the projection (``input``, ``projected``, ``utm_zone``, ``hemisphere``)."""
    pyproj = _pyproj()
    pts = np.concatenate([ring for poly in polygons for ring in poly])
    lon0, lat0 = float(np.mean(pts[:, 0])), float(np.mean(pts[:, 1]))
    epsg = utm_epsg(lon0, lat0)
    tr = pyproj.Transformer.from_crs("EPSG:4326", f"EPSG:{epsg}", always_xy=True)
    out = []
    for poly in polygons:
        rings = []
        for ring in poly:
            x, y = tr.transform(ring[:, 0], ring[:, 1])
            rings.append(np.column_stack([np.asarray(x, float), np.asarray(y, float)]))
        out.append(rings)
    crs = {
        "input": "EPSG:4326",
        "projected": f"EPSG:{epsg}",
        "utm_zone": epsg % 100,
        "hemisphere": "north" if epsg < 32700 else "south",
        "note": "GeoJSON WGS 84 lon/lat projected to UTM metres; path.geojson is WGS 84",
    }
    return out, crs


def to_lonlat(points: np.ndarray, crs: Mapping[str, Any]) -> np.ndarray:
    """Points of a projected workplace (``crs["projected"]`` metres, ``(N, 2)``) as WGS 84
    longitude/latitude degrees, float64 ``(N, 2)``."""
    pyproj = _pyproj()
    tr = pyproj.Transformer.from_crs(str(crs["projected"]), "EPSG:4326", always_xy=True)
    x, y = tr.transform(points[:, 0], points[:, 1])
    return np.column_stack([np.asarray(x, float), np.asarray(y, float)])
