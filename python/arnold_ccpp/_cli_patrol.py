"""``arnold-ccpp patrol``: a keyed patrol of complete coverages, with its idleness and capture
measures; ``arnold-ccpp key new FILE``: a new secret key.

The key is read from ``--key-file`` or the environment variable ``ARNOLD_CCPP_KEY`` and never
printed or written: the outputs carry its fingerprint only.
"""

from __future__ import annotations

import argparse
import os
from typing import Any

import numpy as np

from ._version import __version__
from .errors import ParameterError

#: Planners the verb takes (names of :data:`arnold_ccpp.planners.PLANNERS`).
PATROL_PLANNERS = ("greedy", "nearest", "sweep", "random-walk", "mirror")
#: The patrol planners the chaotic robot (its flow) drives.
CHAOTIC_PLANNERS = ("greedy", "nearest", "mirror")


def add_parser(subparsers: Any) -> None:
    """Adds the ``patrol`` and ``key`` verbs to the CLI's subparsers."""
    from .cli import EXIT_STATUS_HELP, _add_common

    p = subparsers.add_parser(
        "patrol",
        help="patrol the workplace with keyed complete coverages; measure idleness and capture",
        description=(
            "Patrols the workplace for --passes complete coverages or for --duration (time = "
            "path length / speed), each pass planned with fresh randomness from the secret key "
            "(--key-file, else the environment variable ARNOLD_CCPP_KEY; --no-key for a "
            "deterministic patrol), and writes path.csv (with time and pass columns), "
            "report.json (the measures; the key's fingerprint, never the key) and idleness.png "
            "(the worst and the mean wait of every cell)."
        ),
        epilog=EXIT_STATUS_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    _add_common(p, "folder to write path.csv, report.json and idleness.png into "
                   "(default out/patrol)")  # fmt: skip
    p.set_defaults(out=os.path.join("out", "patrol"))
    g = p.add_argument_group("patrol")
    g.add_argument("--planner", choices=PATROL_PLANNERS, default="greedy",
                   help="planner of each pass (default greedy)")  # fmt: skip
    g.add_argument("--passes", type=int, default=None, help="complete coverages to patrol")
    g.add_argument("--duration", type=float, default=None,
                   help="time to patrol instead (path length / speed)")  # fmt: skip
    g.add_argument("--max-points", type=int, default=None,
                   help="most points of the patrol's path (default: the planner's, 50 M); a "
                        "patrol that would hold more is refused (exit 2)")  # fmt: skip
    g.add_argument("--target", type=float, default=1.0,
                   help="--strategy passes: coverage each pass plans to (default 1)")  # fmt: skip
    g.add_argument("--strategy", choices=("ages", "passes"), default="ages",
                   help="ages: the places that waited longest first, rolling (default; greedy "
                        "planner only); passes: complete coverages one after another")  # fmt: skip
    g.add_argument(
        "--surprise",
        type=float,
        default=0.0,
        help="--strategy ages: 0 (most tour-like) to 1 (most surprising) (default 0)",
    )
    g.add_argument("--priority", default=None, metavar="FILE",
                   help="--strategy ages: per-place priorities, a .npy float array (ny, nx) or "
                        'a JSON list of {"place": [x, y] or [[x, y], ...], "weight": w}')  # fmt: skip
    g.add_argument("--key-file", default=None, metavar="FILE",
                   help="the secret key (arnold-ccpp key new FILE writes one); default: the "
                        "environment variable ARNOLD_CCPP_KEY")  # fmt: skip
    g.add_argument(
        "--no-key",
        action="store_true",
        help="patrol without a key (deterministic: anyone with the code predicts it)",
    )
    k = subparsers.add_parser("key", help="make a secret key file (arnold-ccpp key new FILE)")
    k.add_argument("action", choices=("new",), help="new: write a new random key")
    k.add_argument("file", help="the key file to write (hex text, readable by its owner only)")
    k.add_argument("--force", action="store_true", help="replace an existing file")


def _key(args: argparse.Namespace) -> Any:
    from . import keys

    if args.no_key:
        if args.key_file is not None:
            raise ParameterError("invalid --no-key with --key-file: give one of them")
        return None
    k = keys.read_key(args.key_file)
    if k is None:
        raise ParameterError(
            f"invalid key: none given; give --key-file FILE (arnold-ccpp key new FILE writes "
            f"one), set {keys.KEY_ENV}, or patrol without a key with --no-key"
        )
    return k


def _planner(name: str, robot: Any) -> Any:
    from . import planners

    if name in CHAOTIC_PLANNERS:
        return planners.PLANNERS[name](robot)
    return planners.PLANNERS[name](speed=robot.speed, step=robot.step)


def _cmd_key(args: argparse.Namespace) -> int:
    from . import keys

    path = args.file
    if os.path.exists(path) and not args.force:
        raise ParameterError(f"invalid FILE = {path!r}: exists (use --force to replace it)")
    raw = keys.new_key()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w") as fh:
        fh.write(raw.hex() + "\n")
    os.chmod(path, 0o600)
    print(f"arnold-ccpp {__version__} key: wrote a new key, fingerprint {keys.fingerprint(raw)}")
    return 0


def run(args: argparse.Namespace) -> int:
    """Runs ``arnold-ccpp patrol`` or ``arnold-ccpp key``."""
    if args.command == "key":
        return _cmd_key(args)
    from . import _io, surveillance
    from ._cli_workplace import map_report
    from .cli import _prepare_out, _progress, _robot_and_ws, _start_text, robot_text
    from .patrol import patrol as run_patrol

    if args.passes is None and args.duration is None:
        args.passes = 3
    key = _key(args)
    priority = None if args.priority is None else read_priority(args.priority)
    robot, ws = _robot_and_ws(args)
    planner = _planner(args.planner, robot)
    out = _prepare_out(args)
    assert out is not None
    start = (float(args.start[0]), float(args.start[1]))
    strategy = args.strategy if args.planner == "greedy" else "passes"
    if strategy != args.strategy and (args.surprise or priority is not None):
        raise ParameterError(
            f"invalid --planner {args.planner} with --surprise/--priority: the ages strategy "
            "needs --planner greedy"
        )
    p = run_patrol(ws, planner, start, key=key, passes=args.passes, duration=args.duration,
                   strategy=strategy, surprise=args.surprise, priority=priority,
                   target=args.target, speed=robot.speed, max_points=args.max_points,
                   progress=_progress("patrol (passes)" if args.duration is None else
                                      "patrol (thousandths of the duration)",
                                      getattr(args, "quiet", False)))  # fmt: skip
    sweep = _planner("sweep", robot).plan(ws, start, 1.0)
    T = float(sweep.path_length) / robot.speed
    vs = p.visits(ws)
    m = surveillance.measure(ws, p.path, speed=p.speed, taus=(T / 2, T), vis=vs)
    pass_of = np.zeros(len(p.path), dtype=np.int64)
    for i, q in enumerate(p.passes):
        pass_of[q.first_index + (1 if i else 0) :] = i
    _io.write_path_csv(os.path.join(out, "path.csv"), p.path,
                       extra={"pass": pass_of, "time": np.asarray(p.time)})  # fmt: skip
    report: dict[str, Any] = {
        "package": "arnold-ccpp",
        "version": __version__,
        "patrol": p.to_json_dict(),
        "sweep_pass_time": T,
        "measures": {
            "places": m.places,
            "unvisited": m.unvisited,
            "worst_idleness": m.worst_idleness,
            "average_idleness": m.average_idleness,
            "mean_gap": m.mean_gap,
            "return_entropy_bits": m.return_entropy,
            "capture_local": {
                f"tau={tau:g}": {"worst": m.capture_worst(tau), "p10": m.capture_p10(tau)}
                for tau in (T / 2, T)
            },
        },
        "run": args._run_info,
    }
    lines = map_report(ws, p.path, report)
    _io.write_json(os.path.join(out, "report.json"), report)
    picture = _picture(ws, p, m, vs, os.path.join(out, "idleness.png"))
    key_text = "no key (deterministic)" if key is None else f"key {p.key_fingerprint}"
    print(
        "\n".join(
            [
                f"arnold-ccpp {__version__} patrol: planner {args.planner}, strategy "
                f"{strategy}"
                + (f", surprise {args.surprise:g}" if strategy == "ages" else "")
                + f", {key_text}, {_start_text(args)}",
                *([f"  robot: {robot_text(robot)}"] if args.planner in CHAOTIC_PLANNERS else []),
                f"  {len(p.passes)} passes, {p.duration:.1f} time units "
                f"({p.duration / T:.2f} T, T = one sweep pass = {T:.1f})",
                f"  worst idleness {m.worst_idleness / T:.2f} T, average "
                f"{m.average_idleness / T:.3f} T, {m.unvisited} of {m.places} places unvisited",
                f"  local intruder caught within T/2: worst place {m.capture_worst(T / 2):.2f}, "
                f"10th percentile {m.capture_p10(T / 2):.2f}; within T: worst "
                f"{m.capture_worst(T):.2f}",
                *lines,
                f"  wrote {out}/path.csv, report.json, {picture}",
            ]
        )
    )
    return 0


def read_priority(path: str) -> Any:
    """The priorities of ``--priority FILE``: a ``.npy`` array or a JSON list of places."""
    import json

    try:
        if path.endswith(".npy"):
            return np.load(path, allow_pickle=False)
        with open(path, encoding="utf-8") as fh:
            items = json.load(fh)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"invalid --priority {path!r}: {exc}") from None
    if not isinstance(items, list) or not all(
        isinstance(x, dict) and set(x) == {"place", "weight"} for x in items
    ):
        raise ParameterError(
            f"invalid --priority {path!r}: expected a JSON list of "
            '{"place": [x, y] or [[x, y], ...], "weight": w}'
        )
    return [(x["place"], x["weight"]) for x in items]


def _picture(ws: Any, p: Any, m: Any, vs: Any, path: str) -> str:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return "(matplotlib not installed: no idleness.png; pip install matplotlib)"
    figure(ws, p, m, vs).savefig(path, dpi=90)
    return "idleness.png"


def figure(ws: Any, p: Any, m: Any, vs: Any) -> Any:
    """Two maps of the places: the worst wait and the mean wait of each, in units of the patrol's
    time, with the patrol path faint on top."""
    from matplotlib.figure import Figure

    from .metrics import bounds

    lo, hi = bounds(ws)
    fig = Figure(figsize=(11.0, 4.8))
    axes = fig.subplots(1, 2)
    for ax, values, title in ((axes[0], m.worst_gap, "worst wait (longest gap)"),
                              (axes[1], m.mean_wait, "mean wait (time-averaged idleness)")):  # fmt: skip
        grid = np.full(vs.graph.shape[0] * vs.graph.shape[1], np.nan)
        grid[vs.graph.cells] = values
        im = ax.imshow(grid.reshape(vs.graph.shape), origin="lower", cmap="magma_r",
                       extent=(lo[0], hi[0], lo[1], hi[1]))  # fmt: skip
        ax.plot(p.path[:, 0], p.path[:, 1], color="tab:cyan", lw=0.3, alpha=0.5, label="patrol")
        ax.set_title(title)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_aspect("equal")
        fig.colorbar(im, ax=ax, label="time")
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    return fig
