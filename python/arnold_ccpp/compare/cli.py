"""The ``arnold-ccpp compare`` subcommand: its arguments and its run."""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable
from typing import Any

from .. import _validate as v
from ..baselines import DEFAULT_MAX_ITERATIONS
from ..candidates import GREEDY_HEADINGS
from ..maps import MapWorkplace
from ..metrics import DEFAULT_HORIZON, DEFAULT_SPACING
from ..robot import ChaoticRobot
from ..workplace import Workplace
from . import flows
from .report import to_markdown, write
from .runner import compare


def add_parser(sub: Any, add_common: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``compare`` subcommand's arguments."""
    from ..planners import Greedy, add_arguments

    p = sub.add_parser("compare", help="every planner on one mission, under the same metrics")
    add_common(p)
    for action in p._actions:  # the shared --out help names the plan command's files
        if action.dest == "out":
            action.help = (
                "folder for compare.md, compare.csv, report.json, coverage.png, "
                "paths.png (and map.png on a map)"
            )
    g = p.add_argument_group("comparison")
    g.add_argument("--target", type=float, default=None,
                   help="coverage to reach (default 0.90; on a map 0.99 of the reachable free "
                        "cells)")  # fmt: skip
    g.add_argument("--random-starts", type=int, default=20,
                   help="random starts for the medians (default 20)")  # fmt: skip
    g.add_argument("--seed", type=int, default=2019, help="seed of the random starts and walk")
    g.add_argument("--spacing", type=float, default=None,
                   help=f"path length between samples (default {DEFAULT_SPACING:g}; on a map a "
                        "quarter of a cell)")  # fmt: skip
    g.add_argument("--horizon", type=float, default=DEFAULT_HORIZON,
                   help=f"adversary look-ahead Δ in path length (default {DEFAULT_HORIZON:g}; "
                        "metres on a map)")  # fmt: skip
    g.add_argument("--nearest-grid", type=float, nargs=3, default=(0.0, 10.0, 0.1),
                   metavar=("LO", "HI", "STEP"), help="raw starts of the paper's set (default 0 10 0.1)")  # fmt: skip
    g.add_argument("--greedy-grid", type=float, nargs=3, default=(0.0, 10.0, 0.1),
                   metavar=("LO", "HI", "STEP"), help="raw starts of the greedy set (default 0 10 0.1)")  # fmt: skip
    g.add_argument("--greedy-headings", default=",".join(GREEDY_HEADINGS),
                   help="headings of the greedy set (default z,x)")  # fmt: skip
    add_arguments(g, Greedy, "greedy: ")
    g.add_argument("--max-iterations", type=int, default=None,
                   help="cap of the candidate planners (default 20000; on a map the planner's "
                        "default for the workplace)")  # fmt: skip
    g.add_argument("--baseline-iterations", type=int, default=DEFAULT_MAX_ITERATIONS,
                   help=f"cap of the baselines (default {DEFAULT_MAX_ITERATIONS})")  # fmt: skip
    g.add_argument("--threads", type=int, default=None, help="rayon threads (default: all)")
    flows.add_arguments(p.add_argument_group("flows (instead of the planners)"))


def check_flow_options(args: argparse.Namespace) -> None:
    """Refuses what ``--flows`` and ``--quick`` cannot be given with, before any work."""
    if args.flows is not None:
        flows.parse_names(args.flows)
        flows.check_options(args)
    elif args.quick:
        raise v.ParameterError("invalid --quick without --flows: it shortens the flows comparison")


def run_cli(
    args: argparse.Namespace,
    robot: ChaoticRobot,
    ws: Workplace,
    prepare_out: Callable[[], str | None],
) -> int:
    """Runs ``compare`` for the CLI (``prepare_out`` makes the output folder once the arguments
    are checked); prints the Markdown report. With ``--flows``, the flows comparison
    (:mod:`.flows`): every flow gets ``robot``'s speed, step, integrator, seeding and mode and
    its own heading and time scale; a map or a rectangle other than the paper's 20 x 20 is
    planned on besides the literature's 20 x 20 and 50 x 50."""
    from ..planners import Greedy, from_arguments

    if args.flows is not None:
        paper = not isinstance(ws, MapWorkplace) and (ws.width, ws.height, ws.cell) == (20, 20, 1)
        return flows.run_comparison(args, robot, None if paper else ws, prepare_out)

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"compare: {msg}", file=sys.stderr, flush=True)

    greedy = from_arguments(Greedy, args).greedy_options()
    if args.target is not None:
        v.fraction("--target", args.target)
    v.integer("--random-starts", args.random_starts, minimum=1)
    out = prepare_out()
    c = compare(
        ws, robot, tuple(args.start), args.target, n_random=args.random_starts, seed=args.seed,
        spacing=args.spacing, horizon=args.horizon, nearest_grid=tuple(args.nearest_grid),
        greedy_grid=tuple(args.greedy_grid),
        greedy_headings=tuple(h.strip() for h in args.greedy_headings.split(",")),
        greedy_options=greedy,
        max_iterations=args.max_iterations, baseline_iterations=args.baseline_iterations,
        threads=args.threads, progress=say,
    )  # fmt: skip
    text = to_markdown(c)
    if out:
        files = write(c, ws, out, args._run_info)
        text += f"\nwrote {', '.join(os.path.join(out, f) for f in files)}\n"
    print(text)
    collided = [r for r in (*c.mission, *c.random) if r.metrics.collisions]
    if collided:
        runs = ", ".join(f"{r.planner} from ({r.start[0]:.2f}, {r.start[1]:.2f}): "
                         f"{r.metrics.collisions}" for r in collided[:5])  # fmt: skip
        print(f"compare: warning: {len(collided)} runs collide ({runs}); see the targets",
              file=sys.stderr)  # fmt: skip
    return 0
