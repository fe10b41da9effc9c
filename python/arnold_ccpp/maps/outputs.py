"""Map-aware outputs of a plan: headings, a GeoJSON feature, ``nav_msgs/Path`` dicts and files."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .. import _validate as v
from .. import geo
from .._version import __version__
from .workplace import MapWorkplace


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
    from .. import drive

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
    from .._io import write_json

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
