"""Reading polygons with holes: WKT, GeoJSON (text, file or dict) and ``__geo_interface__``."""

from __future__ import annotations

import json
import os
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import LimitError, ParameterError
from .results import MAX_TEXT_BYTES, MAX_VERTICES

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
