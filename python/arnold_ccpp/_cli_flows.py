"""``arnold-ccpp flows``: the shorthand of ``compare --flows`` with the default robot
(:mod:`arnold_ccpp.compare.flows`)."""

from __future__ import annotations

import argparse
from typing import Any

from .compare.flows import FILES, add_arguments, parse_names, run_comparison
from .compare.flows import __doc__ as _COMPARISON
from .flows import FLOWS
from .robot import ChaoticRobot


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``flows`` verb (the shorthand of ``compare --flows``) to the CLI's
    subparsers."""
    p = subparsers.add_parser(
        "flows",
        help="compare the chaotic flows (Arnold, Lorenz, Chen, ...) on equal terms "
        "(compare --flows with the default robot)",
        description=_COMPARISON.split("\n\n")[1].replace("\n", " ") if _COMPARISON else None,
    )
    add_arguments(p, default=",".join(FLOWS))
    p.add_argument("--map", default=None, help="a ROS map YAML to plan on too")
    p.add_argument("--out", default=None, help=f"folder for {', '.join(FILES)}")
    p.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    return p


def run(args: argparse.Namespace) -> int:
    """Runs ``arnold-ccpp flows``."""
    from .cli import _prepare_out
    from .maps import from_ros_map

    parse_names(args.flows)  # a bad name is refused before the map is read
    ws = from_ros_map(args.map) if args.map else None
    return run_comparison(args, ChaoticRobot(), ws, lambda: _prepare_out(args))
