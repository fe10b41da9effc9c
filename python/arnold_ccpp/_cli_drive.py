"""``arnold-ccpp drive``: a plan (``report.json`` and its ``path.csv``) turned into a timed
trajectory for a differential-drive base, tracked in simulation, with files a robot stack takes."""

from __future__ import annotations

import argparse
import json
import math
import os
from typing import Any

import numpy as np

from ._version import __version__
from .errors import ParameterError

_BURGER = (0.160, 0.22, 0.5, 2.0, 0.105)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``drive`` verb to the CLI's subparsers."""
    p = subparsers.add_parser(
        "drive",
        help="turn a plan into a timed trajectory for a two-wheeled robot and simulate tracking it",
        description=(
            "Reads a plan (report.json written by 'arnold-ccpp plan' and the path.csv beside "
            "it), builds a trajectory a differential-drive base can drive under its limits, "
            "simulates Kanayama's controller tracking it, and writes trajectory.csv, driven.csv, "
            "nav_path.json, nav_path.yaml, drive.json, drive.png and speeds.png into --out. "
            "Units: m, s, rad. Defaults: a TurtleBot3 Burger."
        ),
    )
    p.add_argument("--plan", required=True, help="report.json of a plan (path.csv beside it)")
    p.add_argument("--path", help="plan polyline CSV with x,y columns (default: beside --plan)")
    b = p.add_argument_group("base (SI units; default TurtleBot3 Burger)")
    b.add_argument("--wheel-base", type=float, default=_BURGER[0], help="L in m (default 0.160)")
    b.add_argument("--max-wheel-speed", type=float, default=_BURGER[1],
                   help="m/s (default 0.22)")  # fmt: skip
    b.add_argument("--max-accel", type=float, default=_BURGER[2], help="m/s^2 (default 0.5)")
    b.add_argument("--max-angular-accel", type=float, default=_BURGER[3],
                   help="rad/s^2 (default 2.0)")  # fmt: skip
    b.add_argument("--min-turn-radius", type=float, default=None,
                   help="m (default: half the wheel base)")  # fmt: skip
    b.add_argument("--footprint-radius", type=float, default=_BURGER[4],
                   help="footprint radius for the footprint coverage, m (default 0.105)")  # fmt: skip
    t = p.add_argument_group("trajectory")
    t.add_argument("--corners", default="round", help="round (default) or turn (in place)")
    t.add_argument("--tolerance", type=float, default=0.05,
                   help="largest distance of a plan point from the trajectory, m (default 0.05)")  # fmt: skip
    t.add_argument("--no-turn-in-place", action="store_true",
                   help="fail on a corner that cannot be rounded instead of turning in place")  # fmt: skip
    t.add_argument("--headroom", type=float, default=0.1,
                   help="fraction of each limit kept for the controller (default 0.1)")  # fmt: skip
    t.add_argument("--ds", type=float, default=0.01, help="speed-profile grid, m (default 0.01)")
    t.add_argument("--dt", type=float, default=0.05, help="sampling period, s (default 0.05)")
    k = p.add_argument_group("tracking")
    k.add_argument("--offset", type=float, nargs=3, default=(0.0, 0.0, 0.0),
                   metavar=("DX", "DY", "DYAW"), help="initial pose error (default 0 0 0)")  # fmt: skip
    k.add_argument("--gains", type=float, nargs=3, default=(2.0, 25.0, 10.0),
                   metavar=("KX", "KY", "KTHETA"), help="Kanayama gains (default 2 25 10)")  # fmt: skip
    k.add_argument("--noise", type=float, default=0.0, help="wheel-speed noise std, m/s")
    k.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    from ._cli_workplace import add_workplace_arguments

    # The plan's map, when it was made on one (its robot radius is the map's collision radius).
    add_workplace_arguments(p)
    o = p.add_argument_group("output")
    o.add_argument("--out", required=True, help="folder for the outputs")
    o.add_argument("--zoom", type=float, default=2.0,
                   help="side of drive.png's close-up at the start, m (default 2)")  # fmt: skip
    o.add_argument("--nav-stride", type=int, default=1,
                   help="keep every N-th sample in nav_path.* (default 1: all)")  # fmt: skip
    o.add_argument("--frame-id", default="map", help="frame_id of the nav_msgs/Path (default map)")
    o.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def _read_plan(report_path: str, path_csv: str | None) -> tuple[dict[str, Any], np.ndarray]:
    with open(report_path, encoding="utf-8") as fh:
        try:
            report = json.load(fh)
        except json.JSONDecodeError as exc:
            raise ParameterError(f"invalid --plan = {report_path!r}: not JSON ({exc})") from None
    if not isinstance(report, dict):
        raise ParameterError(f"invalid --plan = {report_path!r}: expected a JSON object")
    csv_path = path_csv or os.path.join(os.path.dirname(report_path), "path.csv")
    from ._io import read_path_csv

    try:
        return report, read_path_csv(csv_path)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None


def _workplace(report: dict[str, Any], args: argparse.Namespace) -> Any:
    """The plan's workplace: its rectangle from ``parameters.workplace``, or the map given with
    ``--map``/``--polygon``/``--wkt`` (which must be the plan's, checked by its digest)."""
    from ._cli_workplace import workplace_from_args
    from .workplace import Workplace

    wp = (report.get("parameters") or {}).get("workplace")
    if not isinstance(wp, dict) or not {"width", "height", "cell"} <= set(wp):
        raise ParameterError(
            f"invalid --plan = {args.plan!r}: parameters.workplace must give width, height, cell"
        )
    given = any(getattr(args, n, None) is not None for n in ("map", "polygon", "wkt"))
    if not given:
        if wp.get("kind") == "map":
            raise ParameterError(
                f"invalid --plan = {args.plan!r}: the plan was made on a map; give the same "
                "--map, --polygon or --wkt (and --robot-radius)"
            )
        return Workplace(wp["width"], wp["height"], wp["cell"])
    args.cell, args.width, args.height = wp["cell"], wp["width"], wp["height"]
    ws = workplace_from_args(args)
    if "digest" in wp and getattr(ws, "digest", None) != wp["digest"]:
        raise ParameterError(
            f"invalid --map/--polygon/--wkt: not the map of --plan = {args.plan!r} "
            f"(digest {getattr(ws, 'digest', None)} != {wp['digest']})"
        )
    return ws


def run(args: argparse.Namespace) -> int:
    """Runs ``arnold-ccpp drive``; returns the exit status (errors propagate to the CLI)."""
    from . import drive as dr
    from . import plot_drive
    from ._io import write_json
    from .cli import _prepare_out, _progress

    report, plan = _read_plan(args.plan, args.path)
    ws = _workplace(report, args)
    base = dr.DiffDrive(
        wheel_base=args.wheel_base, max_wheel_speed=args.max_wheel_speed,
        max_accel=args.max_accel, max_angular_accel=args.max_angular_accel,
        min_turn_radius=args.min_turn_radius, radius=args.footprint_radius,
    )  # fmt: skip
    if args.nav_stride < 1:
        raise ParameterError(f"invalid --nav-stride = {args.nav_stride}: expected an integer >= 1")
    if not (math.isfinite(args.zoom) and args.zoom > 0):
        raise ParameterError(f"invalid --zoom = {args.zoom}: expected a number > 0")
    # Checked now, made once the drive has worked: a refused drive leaves no folder behind.
    out = _prepare_out(args.out, args.force, create=False)
    assert out is not None
    res = dr.drive(
        plan, ws, base,
        profile=dr.Profile(corners=args.corners, tolerance=args.tolerance,
                           turn_in_place=not args.no_turn_in_place, ds=args.ds, dt=args.dt),
        limits=dr.Limits(headroom=args.headroom),
        controller=dr.Controller(gains=tuple(args.gains), noise=args.noise, seed=args.seed),
        offset=tuple(args.offset), progress=_progress("trajectory (moves)", args.quiet),
    )  # fmt: skip
    tr, tk = res.trajectory, res.track
    os.makedirs(out, exist_ok=True)
    tr.write_csv(os.path.join(out, "trajectory.csv"))
    tk.write_csv(os.path.join(out, "driven.csv"))
    nav = {"frame_id": args.frame_id, "stride": args.nav_stride}
    tr.write_nav_path(os.path.join(out, "nav_path.json"), **nav)
    tr.write_nav_path(os.path.join(out, "nav_path.yaml"), format="yaml", **nav)
    doc = res.to_json_dict()
    doc["parameters"]["plan"] = args.plan
    write_json(os.path.join(out, "drive.json"), doc)
    s = tr.summary()
    title = (
        f"planned vs driven: {s['duration_s']:.0f} s, {s['turns']} turns, "
        f"max error {tk.max_error * 100:.1f} cm"
    )
    try:
        from matplotlib.figure import Figure
    except ImportError:
        pictures = "(matplotlib not installed: no drive.png, speeds.png; pip install matplotlib)"
    else:
        fig = Figure(figsize=(12.0, 6.2))
        left, right = fig.subplots(1, 2)
        plot_drive.plot_drive(ws, plan, tk, reference=tr, ax=left, title=title)
        x0, y0 = float(tk.samples[0, 1]), float(tk.samples[0, 2])
        h = 0.5 * args.zoom
        plot_drive.plot_drive(ws, plan, tk, reference=tr, ax=right,
                              window=(x0 - h, x0 + h, y0 - h, y0 + h),
                              title=f"close-up: {args.zoom:g} m around the start")  # fmt: skip
        plot_drive.save(left, os.path.join(out, "drive.png"))
        plot_drive.save(plot_drive.plot_speeds(tr, tk), os.path.join(out, "speeds.png"))
        pictures = "drive.png, speeds.png"
    c = res.coverage
    print(
        "\n".join(
            [
                f"arnold-ccpp {__version__} drive: {len(plan)} plan points -> {len(tr.samples)} "
                f"samples every {tr.parameters['dt']:g} s",
                f"  base: L {base.wheel_base:g} m, wheels <= {base.max_wheel_speed:g} m/s, "
                f"a <= {base.max_accel:g} m/s^2, alpha <= {base.max_angular_accel:g} rad/s^2",
                f"  trajectory: {s['duration_s']:.1f} s, {s['length_m']:.1f} m, {s['turns']} turns "
                f"({s['rounded_corners']} rounded, {s['turns_in_place']} in place), "
                f"sum |dtheta| {s['total_abs_dtheta_rad']:.1f} rad",
                f"  tracking: max error {tk.max_error:.4f} m ({tk.max_error_after(10.0):.4f} m after "
                f"10 s), RMS {tk.rms_error:.4f} m",
                f"  coverage planned / driven: points {c['planned']['points']:.2%} / "
                f"{c['driven']['points']:.2%}, footprint {c['planned']['footprint']:.2%} / "
                f"{c['driven']['footprint']:.2%}",
                *(
                    []
                    if res.collisions is None
                    else [
                        f"  collisions (samples too close to obstacles): reference "
                        f"{tr.collisions}, driven {res.collisions}"
                        + (" (the plan itself collides)" if tr.collisions else "")
                    ]
                ),
                f"  wrote {out}/trajectory.csv, driven.csv, nav_path.json, nav_path.yaml, "
                f"drive.json, {pictures}",
            ]
        )
    )
    return 0
