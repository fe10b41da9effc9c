"""``arnold-ccpp study``: a study described in a TOML file (docs/studies.md), run on a process
pool, threads, a Dask cluster or Ray into a resumable Parquet dataset, and its medians printed."""

from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Any

from ._version import __version__
from .errors import ParameterError

EXECUTOR_HELP = (
    "processes (default: a process pool over the cores), threads, dask://HOST:PORT (a Dask "
    "scheduler; tcp://... too), ray (a local Ray) or ray://HOST:PORT"
)


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Adds the ``study`` verb to the CLI's subparsers."""
    from .cli import EXIT_STATUS_HELP

    p: argparse.ArgumentParser = subparsers.add_parser(
        "study",
        help="run a study (planners x workplaces x starts x keys x targets) from a TOML spec",
        description=(
            "Expands the study in the spec file (TOML: [study], [[workplaces]], [[planners]];\n"
            "see docs/studies.md and examples/study.toml) into tasks and runs those not yet\n"
            "stored in --out, writing each finished task as its own Parquet file\n"
            "(planner=.../workplace=.../<task id>.parquet). Rerun the same command to resume\n"
            "an interrupted study. Prints the medians per workplace and planner.\n"
            "Exit status 1 when some task raised (its error row is stored)."
        ),
        epilog=EXIT_STATUS_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("spec", metavar="spec.toml", help="the study's TOML file")
    p.add_argument("--out", required=True, help="folder of the results dataset")
    p.add_argument("--executor", default="processes", help=EXECUTOR_HELP)
    p.add_argument("--workers", type=int, default=None,
                   help="workers of the pool the study makes (default: the cores)")  # fmt: skip
    p.add_argument("--retry-failed", action="store_true", help="rerun the tasks stored as errors")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty folder that is not a study's")  # fmt: skip
    p.add_argument("--timeout", type=float, default=3600.0,
                   help="seconds a task may run before it becomes an error row (default 3600; "
                        "0: no limit)")  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def summary_table(summary: Any) -> list[str]:
    """The medians as ``compare`` prints them: per workplace, one Markdown table with a row per
    planner (its columns, and on a map its map columns), ``reached`` counting the runs that
    reached the target."""
    from .compare.report import COLUMNS, MAP_COLUMNS, _table

    lines: list[str] = []
    for wp, g in summary.groupby("workplace", sort=True):
        rows: list[dict[str, Any]] = [{k: (None if _missing(x) else x) for k, x in r.items()}
                                      for r in g.to_dict("records")]  # fmt: skip
        cols = tuple(c for c in COLUMNS if any(r.get(c[0]) is not None for r in rows))
        if any(r["collisions"] is not None for r in rows):  # a map
            cols += MAP_COLUMNS
        runs = sorted({int(r["runs"]) for r in rows})
        errors = sum(int(r["errors"]) for r in rows)
        lines += ["", f"{wp}: medians over {'/'.join(map(str, runs))} runs per planner"
                  + (f" ({errors} raised; not in the medians)" if errors else "")]  # fmt: skip
        lines += _table(rows, cols, ("reached", "reached"))
    return lines


def _missing(x: Any) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x))


def run(args: argparse.Namespace) -> int:
    """Runs ``arnold-ccpp study``; returns the exit status (errors propagate to the CLI)."""
    from .cli import EXIT_FAILURE, EXIT_OK
    from .study import load_spec

    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"invalid --workers = {args.workers}: expected an integer >= 1")
    executor = args.executor
    if executor not in ("processes", "threads", "ray") and not executor.startswith(
        ("dask://", "tcp://", "tls://", "ray://")
    ):
        raise ParameterError(f"invalid --executor = {executor!r}: expected {EXECUTOR_HELP}")
    if not math.isfinite(args.timeout) or args.timeout < 0:
        raise ParameterError(
            f"invalid --timeout = {args.timeout}: expected seconds >= 0 (0: no limit)"
        )
    study = load_spec(args.spec)
    n = len(study.tasks())
    print(
        f"arnold-ccpp {__version__} study: {len(study.workplaces)} workplaces x "
        f"{len(study.planners)} planners -> {n} tasks, into {args.out}",
        flush=True,
    )
    rep = study.run(args.out, executor=executor, progress=not args.quiet, workers=args.workers,
                    retry_failed=args.retry_failed, force=args.force,
                    timeout=args.timeout or None)  # fmt: skip
    summary = study.summary()
    lines = [
        f"  {rep.executor}: {rep.done} tasks run in {rep.seconds:.1f} s, {rep.skipped} already "
        f"stored, {rep.failed} raised",
        *("  " + ln if ln else "" for ln in summary_table(summary)),
        f"  rows: arnold_ccpp.read_results({args.out!r})",
    ]
    print("\n".join(lines))
    errors = int(summary["errors"].sum()) if len(summary) else 0
    status = EXIT_OK
    if errors:
        print(
            f"arnold-ccpp: {errors} of {n} tasks raised; their error rows (columns reason, "
            f"traceback) are in {args.out}; exit status {EXIT_FAILURE}",
            file=sys.stderr,
        )
        status = EXIT_FAILURE
    if rep.abandoned:
        # Threads that never returned would keep the interpreter from exiting: every row is
        # stored, so leave without waiting for them.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
    return status
