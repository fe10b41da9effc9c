"""``arnold-ccpp fleet``: k robots cover (or patrol) one workplace, each with its own keyed plan
in its own region, keeping apart; writes one timed path per robot, the report, a picture, an
animation and a ROS 2 bag.

The key is read from ``--key-file`` or the environment variable ``ARNOLD_CCPP_KEY`` and never
printed or written: the outputs carry its fingerprint only.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from ._version import __version__
from .errors import ParameterError

#: Planners the verb takes: the greedy (keyed, in each robot's region) or the region sweep.
FLEET_PLANNERS = ("greedy", "sweep")


def add_parser(subparsers: Any) -> None:
    """Adds the ``fleet`` verb to the CLI's subparsers."""
    from .cli import EXIT_STATUS_HELP, _add_common
    from .fleet.split import SPLITS

    p = subparsers.add_parser(
        "fleet",
        help="k robots share the workplace: split it, plan or patrol each region keyed, keep apart",
        description=(
            "Splits the reachable cells into one connected region per robot (--split), plans "
            "each robot's keyed path in its region (the key from --key-file, else the "
            "environment variable ARNOLD_CCPP_KEY; each robot's derived from it) to --target "
            "coverage, or patrols for --passes or --duration, keeps the robots 2 (radius + "
            "margin) apart at equal times (waits and steps aside), and writes path_<i>.csv (with "
            "time), report.json (the measures; the key's fingerprint, never the key), fleet.png, "
            "fleet.gif (matplotlib) and bag/ (a ROS 2 bag, MCAP; rosbags)."
        ),
        epilog=EXIT_STATUS_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_common(p, "folder to write the fleet's files into (default out/fleet)")
    p.set_defaults(out=os.path.join("out", "fleet"))
    g = p.add_argument_group("fleet")
    g.add_argument("--k", type=int, default=None,
                   help="robots (default: as many as --starts gives, else 4)")  # fmt: skip
    g.add_argument("--starts", type=float, nargs="+", default=None, metavar="X Y",
                   help="the robots' starts, x y for each (default: spread over the map)")  # fmt: skip
    g.add_argument("--split", choices=SPLITS, default="darp", help="how to split (default darp)")
    g.add_argument("--planner", choices=FLEET_PLANNERS, default="greedy",
                   help="each robot's planner (default greedy)")  # fmt: skip
    g.add_argument("--target", type=float, default=0.99,
                   help="coverage of its region each robot plans to (default 0.99)")  # fmt: skip
    g.add_argument("--rebalance", type=int, default=None, metavar="N",
                   help="re-balancing moves after the first plan, each replanning two robots "
                        "(default: 2 per robot; 0: areas only)")  # fmt: skip
    g.add_argument("--passes", type=int, default=None, help="patrol: passes of each robot")
    g.add_argument("--duration", type=float, default=None, help="patrol: time instead")
    g.add_argument("--key-file", default=None, metavar="FILE",
                   help="the secret key (arnold-ccpp key new FILE writes one); default: the "
                        "environment variable ARNOLD_CCPP_KEY")  # fmt: skip
    g.add_argument("--no-key", action="store_true",
                   help="plan without a key (deterministic: anyone with the code predicts it)")  # fmt: skip
    g.add_argument("--no-animation", action="store_true", help="do not write fleet.gif")
    g.add_argument("--no-bag", action="store_true", help="do not write the ROS 2 bag")


def _starts(args: argparse.Namespace) -> list[tuple[float, float]] | None:
    s = args.starts
    if s is None:
        return None
    if len(s) % 2:
        raise ParameterError(f"invalid --starts: {len(s)} numbers; give x y for each robot")
    return [(s[i], s[i + 1]) for i in range(0, len(s), 2)]


def run(args: argparse.Namespace) -> int:
    """Runs ``arnold-ccpp fleet``."""
    from . import _io
    from ._cli_patrol import _key
    from .cli import _prepare_out, _robot_and_ws
    from .fleet import Fleet, measures, outputs
    from .fleet.sweep import RegionSweep
    from .planners import Greedy, Sweep

    if args.passes is not None and args.duration is not None:
        raise ParameterError("invalid --passes with --duration: give one of them")
    starts = _starts(args)
    k = args.k if args.k is not None else (len(starts) if starts else 4)
    key = _key(args)
    robot, ws = _robot_and_ws(args)
    if args.planner == "greedy":
        planner: Any = Greedy(robot)
    else:
        if key is not None:
            raise ParameterError("invalid --planner sweep with a key: the sweep is unkeyed; "
                                 "give --no-key")  # fmt: skip
        planner = RegionSweep(speed=robot.speed, step=robot.step)
    fleet = Fleet(k, planner, split=args.split, rebalance=args.rebalance)
    patrol = args.passes is not None or args.duration is not None
    if patrol:
        # Limits before any work (the fleet checks them again).
        fleet._check_memory(ws, args.passes, args.duration, starts)
    out = _prepare_out(args)
    assert out is not None
    if not os.access(out, os.W_OK | os.X_OK):
        raise ParameterError(f"invalid --out = {out!r}: the folder cannot be written")
    if patrol:
        res: Any = fleet.patrol(ws, starts, key=key, passes=args.passes, duration=args.duration)
    else:
        res = fleet.plan(ws, starts, args.target, key=key)
    m = measures.measure(ws, res)
    single = Sweep(speed=robot.speed, step=robot.step).plan(ws, res.starts[0], 1.0)
    T = float(single.path_length) / robot.speed
    report: dict[str, Any] = {
        "package": "arnold-ccpp",
        "version": __version__,
        "parameters": {
            "k": k,
            "split": args.split,
            "rebalance": args.rebalance,
            "planner": args.planner,
            "starts": None if starts is None else [list(s) for s in starts],
            "target": args.target,
            "passes": args.passes,
            "duration": args.duration,
        },  # fmt: skip
        "fleet": res.to_json_dict(),
        "measures": m.to_json_dict(),
        "sweep_pass_time": T,
        "run": args._run_info,
    }
    if patrol:
        pm = measures.patrol_measures(ws, res)
        report["idleness"] = {"worst": pm.worst_idleness, "average": pm.average_idleness,
                              "worst_in_T_over_k": pm.worst_idleness / (T / k),
                              "unvisited": pm.unvisited, "places": pm.places}  # fmt: skip
    written = outputs.write_paths(out, res)
    _io.write_json(os.path.join(out, "report.json"), report)
    written.append("report.json")
    notes = []
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        notes.append("fleet.png and fleet.gif not written: pip install 'arnold-ccpp[plot]'")
    else:
        outputs.write_picture(os.path.join(out, "fleet.png"), ws, res)
        written.append("fleet.png")
        if not args.no_animation:
            outputs.write_animation(os.path.join(out, "fleet.gif"), ws, res)
            written.append("fleet.gif")
    if not args.no_bag:
        try:
            import rosbags  # noqa: F401
        except ImportError:
            notes.append("bag/ not written: pip install 'arnold-ccpp[ros]'")
        else:
            outputs.write_bag(os.path.join(out, "bag"), res)
            written.append("bag/")
    for n in notes:
        print(f"arnold-ccpp: note: {n}", file=sys.stderr)
    key_text = "no key (deterministic)" if key is None else f"key {res.key_fingerprint}"
    lines = [
        f"arnold-ccpp {__version__} fleet: {k} robots, split {args.split}, planner "
        f"{args.planner}, {key_text}",
        f"  makespan {m.makespan:.1f}, balance {m.balance:.3f}, union coverage "
        f"{100 * m.union_coverage:.1f} %, overlap {100 * m.overlap:.1f} %, closest approach "
        f"{m.closest_approach:.3f} (spacing {res.spacing:g}), detours {sum(res.detours)}, "
        f"collisions {m.collisions}",
    ]
    if patrol:
        lines.append(f"  worst idleness {report['idleness']['worst_in_T_over_k']:.2f} T/k "
                     f"(T = one sweep pass = {T:.1f})")  # fmt: skip
    lines.append(f"  wrote {out}/{', '.join(written)}")
    print("\n".join(lines))
    return 0
