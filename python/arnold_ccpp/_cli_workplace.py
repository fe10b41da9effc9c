"""Command-line options for the workplace (``--map``, ``--polygon``, ``--wkt``, ``--robot-radius``,
``--resolution``, ``--max-pixels``) and the map-aware parts of a verb's report and outputs.

``cli.py`` calls :func:`add_workplace_arguments` on every verb that takes a workplace,
:func:`workplace_from_args` to build it, and :func:`map_report` / :func:`write_map_outputs`
when it finishes.
"""

from __future__ import annotations

import argparse
from typing import Any

from .errors import ParameterError
from .workplace import Workplace


def add_workplace_arguments(parser: argparse.ArgumentParser | Any) -> None:
    """Adds the map-workplace options to ``parser`` (a parser or an argument group). Without
    ``--map``, ``--polygon`` or ``--wkt`` the workplace is the rectangle of ``--width`` and
    ``--height``; ``--cell`` is the coverage grid in both cases."""
    g = parser.add_argument_group("map workplace (instead of --width/--height)")
    g.add_argument("--map", metavar="MAP.yaml",
                   help="a ROS map_server map: its YAML (image, resolution, origin, ...)")  # fmt: skip
    g.add_argument("--polygon", metavar="FILE",
                   help="a polygon with holes: a GeoJSON (Polygon, MultiPolygon, Feature, "
                        "FeatureCollection) or WKT file, coordinates in metres")  # fmt: skip
    g.add_argument("--wkt", metavar="TEXT", help="a polygon with holes as WKT text")
    g.add_argument("--robot-radius", type=float, default=0.0, metavar="R",
                   help="robot radius in metres: the path keeps more than R from every "
                        "occupied or unknown pixel and the map's edge (default 0)")  # fmt: skip
    g.add_argument("--safety-margin", type=float, default=None, metavar="M",
                   help="extra distance in metres the plan keeps beyond the robot radius "
                        "(default: a quarter of --robot-radius)")  # fmt: skip
    g.add_argument("--resolution", type=float, default=None, metavar="M",
                   help="pixel side for --polygon/--wkt (default: cell/10, coarser for big "
                        "fields so that at most 4 M pixels are used)")  # fmt: skip
    g.add_argument("--max-pixels", type=int, default=16_000_000, metavar="N",
                   help="refuse maps of more pixels (default 16000000)")  # fmt: skip


def workplace_from_args(args: argparse.Namespace) -> Workplace:
    """The workplace the options describe: a map workplace for ``--map``, ``--polygon`` or
    ``--wkt`` (at most one), else the ``--width × --height`` rectangle."""
    from . import maps

    given = [(name, val) for name in ("map", "polygon", "wkt")
             if (val := getattr(args, name, None)) is not None]  # fmt: skip
    cell = args.cell
    radius = getattr(args, "robot_radius", 0.0)
    if len(given) > 1:
        names = " and ".join(f"--{n}" for n, _ in given)
        raise ParameterError(f"invalid {names}: give one workplace (--map, --polygon or --wkt)")
    if not given:
        if radius:
            raise ParameterError(
                f"invalid --robot-radius = {radius}: it applies to --map, --polygon or --wkt "
                "(the rectangle has no obstacles; use the footprint coverage method instead)"
            )
        if getattr(args, "safety_margin", None) is not None:
            raise ParameterError(
                f"invalid --safety-margin = {args.safety_margin}: it applies to --map, --polygon "
                "or --wkt (the rectangle has no obstacles)"
            )
        return Workplace(args.width, args.height, cell)
    mp = getattr(args, "max_pixels", maps.MAX_PIXELS)
    sm = getattr(args, "safety_margin", None)
    name, value = given[0]
    if name == "map":
        return maps.from_ros_map(value, cell, radius, safety_margin=sm, max_pixels=mp)
    if name == "polygon":
        import pathlib

        value = pathlib.Path(value)  # a file, never text
    return maps.from_polygon(value, cell, radius, resolution=args.resolution, safety_margin=sm,
                             max_pixels=mp)  # fmt: skip


def map_report(ws: Workplace, path: Any, report: dict[str, Any]) -> list[str]:
    """For a map workplace: adds ``report["map"]`` (the workplace, its reachable and unreachable
    cells with the reasons) and ``report["collisions"]`` (count and the first 100) and returns
    summary lines; for a rectangle, nothing."""
    from . import maps

    if not isinstance(ws, maps.MapWorkplace):
        return []
    start = (float(path[0][0]), float(path[0][1]))
    facts = maps.describe(ws, start)
    col = ws.collisions(path)
    report["map"] = facts
    report["collisions"] = col.to_json_dict()
    r = facts["reachability"]
    lines = [
        f"  map: {ws.pixel_shape[1]} x {ws.pixel_shape[0]} pixels of {ws.resolution:g} m, origin "
        f"({ws.origin[0]:g}, {ws.origin[1]:g}), robot radius {ws.robot_radius:g} m, safety "
        f"margin {ws.safety_margin:g} m",
        f"  reachable free cells: {r['reachable_cells']} (coverage is measured on these); "
        f"blocked {r['blocked_cells']}",
        *(f"  left out: {s}" for s in r["reasons"]),
        f"  collisions: {len(col)} segments come within the robot radius and safety margin of "
        "an obstacle, unknown space or the edge"
        + (" (this planner does not avoid obstacles)" if len(col) else ""),
    ]
    return lines


def write_map_outputs(out: str, ws: Workplace, path: Any, report: dict[str, Any]) -> list[str]:
    """For a map workplace: writes ``path.geojson`` (properties: the report's parameters,
    coverage and status) and ``nav_path.json`` into ``out``; returns the file names ([] for a
    rectangle)."""
    from . import maps

    if not isinstance(ws, maps.MapWorkplace):
        return []
    props: dict[str, Any] = {k: report[k] for k in ("status", "reason", "coverage", "target", "path_length")
             if k in report}  # fmt: skip
    props["parameters"] = report.get("parameters", {})
    props["collisions"] = report.get("collisions", {}).get("count")
    return maps.write_outputs(out, path, props, ws)
