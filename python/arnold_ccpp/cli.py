"""The command line: ``arnold-ccpp plan`` (the paper's mission by default), ``arnold-ccpp mirror``,
``arnold-ccpp reproduce`` (the paper's tables and figures beside ours) and ``arnold-ccpp compare``
(every planner under the same metrics).

Outputs are written atomically; bad arguments exit with status 2 and a one-line message, other
failures with status 1.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable, Sequence
from typing import Any

from ._version import __version__
from .errors import ArnoldError, ParameterError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _horizons(text: str) -> list[int]:
    """``800:1900:100`` (inclusive) or a comma list ``800,900``."""
    try:
        if ":" in text:
            lo, hi, step = (int(p) for p in text.split(":"))
            if step <= 0:
                raise ValueError
            return list(range(lo, hi + 1, step))
        return [int(p) for p in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid horizons {text!r}: expected LO:HI:STEP or a comma list of integers"
        ) from None


def _arnold_state(text: str) -> Any:
    if text in ("start", "fixed"):
        return text
    try:
        parts = tuple(float(p) for p in text.split(","))
    except ValueError:
        parts = ()
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(
            f"invalid arnold-state {text!r}: expected start, fixed or X0,Y0,Z0"
        )
    return parts


def _add_common(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("workplace")
    g.add_argument("--width", type=float, default=20.0, help="workplace width W (default 20)")
    g.add_argument("--height", type=float, default=20.0, help="workplace height H (default 20)")
    g.add_argument("--cell", type=float, default=1.0, help="grid cell side (default 1)")
    g.add_argument("--start", type=float, nargs=2, default=(10.0, 10.0), metavar=("X", "Y"),
                   help="robot start (default 10 10)")  # fmt: skip
    from ._cli_workplace import add_workplace_arguments

    add_workplace_arguments(p)
    r = p.add_argument_group("robot")
    r.add_argument("--a", type=float, default=1.0, help="Arnold A (default 1)")
    r.add_argument("--b", type=float, default=0.5, help="Arnold B (default 0.5)")
    r.add_argument("--c", type=float, default=0.5, help="Arnold C (default 0.5)")
    r.add_argument("--heading", default="z", help="heading variable: z, x or y (default z)")
    r.add_argument("--speed", type=float, default=1.0, help="speed v (default 1)")
    r.add_argument("--step", type=float, default=0.1, help="integration step h (default 0.1)")
    r.add_argument("--integrator", default="heun", help="heun, rk4 or euler (default heun)")
    r.add_argument("--arnold-state", type=_arnold_state, default="start",
                   help="start, fixed or X0,Y0,Z0 (default start)")  # fmt: skip
    r.add_argument("--mode", default="fast", help="sin/cos evaluation: fast (default) or exact")
    o = p.add_argument_group("output")
    o.add_argument("--out", help="folder to write path.csv, report.json and plan.png into")
    o.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog="arnold-ccpp",
        description="Chaotic complete-coverage path planning with the Arnold flow (Li et al. 2019).",
    )
    p.add_argument("--version", action="version", version=f"arnold-ccpp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    pl = sub.add_parser("plan", help="plan a complete-coverage path (default: the paper's mission)")
    _add_common(pl)
    c = pl.add_argument_group("candidates and planner")
    c.add_argument("--target", type=float, default=0.90, help="coverage to reach (default 0.90)")
    c.add_argument("--grid", type=float, nargs=3, default=(0.0, 10.0, 0.1),
                   metavar=("LO", "HI", "STEP"),
                   help="raw start grid on both axes (default 0 10 0.1: the paper's)")  # fmt: skip
    from .candidates import PAPER_HORIZONS, PAPER_THRESHOLD

    c.add_argument("--horizons", type=_horizons, default=list(PAPER_HORIZONS),
                   help="LO:HI:STEP or a list (default 800:1900:100)")  # fmt: skip
    c.add_argument("--threshold", type=float, default=PAPER_THRESHOLD,
                   help=f"default {PAPER_THRESHOLD:.2f}")  # fmt: skip
    c.add_argument("--threads", type=int, default=None, help="rayon threads (default: all)")
    c.add_argument("--max-sections", type=int, default=1000)
    c.add_argument("--max-iterations", type=int, default=1_000_000)
    c.add_argument("--allow-reuse", action="store_true", help="a candidate may be used again")
    m = sub.add_parser("mirror", help="the mirror-mapping baseline")
    _add_common(m)
    m.add_argument("--n", type=int, default=7121, help="iterations (default 7121)")
    m.add_argument("--mirror-mode", default="position", help="position or fold")
    m.add_argument("--until-reflections", type=int, default=None,
                   help="stop at this many reflections")  # fmt: skip
    rp = sub.add_parser("reproduce", help="the paper's tables and figures beside ours (REPORT.md)")
    rp.add_argument("--out", required=True, help="folder for the report, its JSON and figures/")
    rp.add_argument("--quick", action="store_true", help="reduced version (coarse grid, seconds)")
    rp.add_argument("--report", default="REPORT.md",
                    help="report file name in --out (default REPORT.md; the JSON takes its stem)")  # fmt: skip
    rp.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    rp.add_argument("--quiet", action="store_true", help="no progress on stderr")
    from .compare import add_parser as add_compare

    add_compare(sub, _add_common)
    from ._cli_drive import add_parser as add_drive

    add_drive(sub)
    return p


def _progress(label: str, quiet: bool) -> Callable[[int, int], None] | None:
    if quiet:
        return None
    tty = sys.stderr.isatty()
    last = [-1]

    def report(done: int, total: int) -> None:
        pct = int(100 * done / total) if total else 100
        if tty:
            sys.stderr.write(f"\r{label}: {done}/{total} ({pct}%)")
            if done >= total:
                sys.stderr.write("\n")
        elif pct // 25 != last[0] // 25 or done >= total > 0 and last[0] != 100:
            sys.stderr.write(f"{label}: {done}/{total} ({pct}%)\n")
        last[0] = pct
        sys.stderr.flush()

    return report


def _prepare_out(out: str | None, force: bool) -> str | None:
    if out is None:
        return None
    if os.path.exists(out):
        if not os.path.isdir(out):
            raise ParameterError(f"invalid --out = {out!r}: exists and is not a folder")
        if os.listdir(out) and not force:
            raise ParameterError(
                f"invalid --out = {out!r}: the folder is not empty (use --force to overwrite)"
            )
    else:
        os.makedirs(out)
    return out


def _robot_and_ws(args: argparse.Namespace) -> tuple[Any, Any]:
    from ._cli_workplace import workplace_from_args
    from .robot import Arnold, ChaoticRobot

    ws = workplace_from_args(args)
    robot = ChaoticRobot(
        system=Arnold(args.a, args.b, args.c), heading=args.heading, speed=args.speed,
        step=args.step, integrator=args.integrator, arnold_state=args.arnold_state,
        mode=args.mode,
    )  # fmt: skip
    ws.check_inside("--start", tuple(args.start))
    return robot, ws


def _finish(
    out: str | None,
    ws: Any,
    path: Any,
    report: dict[str, Any],
    title: str,
    lines: list[str],
    markers: Any = None,
) -> None:
    """Writes path.csv, report.json and plan.png (each atomically, in that order) and prints the
    summary."""
    from . import _io, plot
    from ._cli_workplace import map_report, write_map_outputs

    lines += map_report(ws, path, report)
    if out:
        _io.write_path_csv(os.path.join(out, "path.csv"), path)
        extra = write_map_outputs(out, ws, path, report)
        _io.write_json(os.path.join(out, "report.json"), report)
        ax = plot.plot_path(ws, path, title=title, markers=markers)
        plot.save_figure(ax, os.path.join(out, "plan.png"))
        lines.append(
            f"  wrote {out}/path.csv, report.json, plan.png" + "".join(f", {f}" for f in extra)
        )
    print("\n".join(lines))


def _cmd_plan(args: argparse.Namespace) -> int:
    from . import _validate as v
    from .candidates import build_candidates, start_grid
    from .planner import plan_coverage

    robot, ws = _robot_and_ws(args)
    # Every argument is checked before the search starts, so a typo costs no time: the horizons,
    # threshold and threads by build_candidates (the core's rules), the planner's here.
    v.fraction("--target", args.target)
    v.integer("--max-sections", args.max_sections, minimum=1)
    v.integer("--max-iterations", args.max_iterations, minimum=1)
    starts = start_grid(*args.grid)
    out = _prepare_out(args.out, args.force)
    t0 = time.perf_counter()
    cands = build_candidates(
        robot, ws, starts, args.horizons, args.threshold, threads=args.threads,
        progress=_progress("candidates (starts)", args.quiet),
    )  # fmt: skip
    t1 = time.perf_counter()
    p = plan_coverage(
        ws, robot, tuple(args.start), args.target, cands, max_sections=args.max_sections,
        max_iterations=args.max_iterations, allow_reuse=args.allow_reuse,
    )  # fmt: skip
    t2 = time.perf_counter()
    report = p.to_json_dict()
    report["parameters"]["start_grid"] = list(args.grid)
    report["timing_s"] = {"candidates": round(t1 - t0, 3), "plan": round(t2 - t1, 3)}
    lines = [
        f"arnold-ccpp {__version__} plan: {ws.width:g} x {ws.height:g} (cell {ws.cell:g}), "
        f"start ({args.start[0]:g}, {args.start[1]:g}), target {p.target:.0%}",
        f"  robot: heading {robot.heading}, v {robot.speed:g}, h {robot.step:g}, "
        f"{robot.integrator}, arnold_state {robot.arnold_state}, mode {robot.mode}",
        f"  candidates: {cands.n_selected} of {cands.n_starts} starts passed {cands.threshold:.0%}"
        f" -> {len(cands)} records ({t1 - t0:.2f} s)",
        f"  status: {p.status} ({p.reason})",
        f"  coverage: {p.coverage:.2%} after {len(p.sections)} sections, {p.iterations} "
        f"iterations (target first reached at {p.reached_at})",
        f"  path length: {p.length:.1f}",
    ]
    for i, s in enumerate(p.sections[:12]):
        lines.append(
            f"    #{i + 1:<3} raw start ({s.start[0]:.1f}, {s.start[1]:.1f}) n={s.n:<5} "
            f"factors ({s.factors[0]:.2f}, {s.factors[1]:.2f}) -> {s.coverage:.2%}"
        )
    if len(p.sections) > 12:
        lines.append(f"    ... {len(p.sections) - 12} more sections in report.json")
    title = f"{len(p.sections)} sections, n = {p.iterations}, coverage {p.coverage:.1%}"
    _finish(out, ws, p.path, report, title, lines)
    return 0


def _cmd_mirror(args: argparse.Namespace) -> int:
    from . import _validate as v
    from .mirror import mirror_mapping

    robot, ws = _robot_and_ws(args)
    v.integer("--n", args.n, minimum=1)
    v.choice("--mirror-mode", args.mirror_mode, ("position", "fold"))
    out = _prepare_out(args.out, args.force)
    run = mirror_mapping(
        ws, robot, tuple(args.start), args.n, args.mirror_mode,
        until_reflections=args.until_reflections,
    )  # fmt: skip
    lines = [
        f"arnold-ccpp {__version__} mirror ({run.mode}): {ws.width:g} x {ws.height:g}, start "
        f"({args.start[0]:g}, {args.start[1]:g})",
        f"  iterations {run.iterations}, reflections n_f = {run.reflections}, "
        f"coverage {run.coverage:.2%}, {run.reflections / run.iterations:.3f} reflections/step",
    ]
    title = (
        f"mirror ({run.mode}): n_f = {run.reflections}, n = {run.iterations}, "
        f"coverage {run.coverage:.2%}"
    )
    _finish(out, ws, run.path, run.to_json_dict(), title, lines, run.reflection_points)
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import shlex

    from . import reproduce

    name = reproduce.check_report_name("--report", args.report)
    out = _prepare_out(args.out, args.force)
    assert out is not None
    cmd = ["arnold-ccpp", "reproduce", "--out", out]
    cmd += ["--quick"] if args.quick else []
    cmd += ["--report", name] if name != "REPORT.md" else []
    command = shlex.join([*cmd, "--force"])

    def log(msg: str) -> None:
        if not args.quiet:
            print(msg, file=sys.stderr, flush=True)

    res = reproduce.run(
        out, quick=args.quick, report=name, command=command, log=log,
        progress=lambda label: _progress(f"  {label}", args.quiet),
    )  # fmt: skip
    stem = os.path.splitext(name)[0]
    print(
        f"arnold-ccpp {__version__} reproduce{' (quick)' if args.quick else ''}: wrote "
        f"{os.path.join(out, name)}, {stem}.json and {len(res['figures'])} figures in "
        f"{os.path.join(out, 'figures')} ({res['elapsed_s']:.1f} s)"
    )
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from ._cli_workplace import require_rectangle
    from .compare import run_cli

    robot, ws = _robot_and_ws(args)
    require_rectangle(ws, "compare")
    return run_cli(args, robot, ws, lambda: _prepare_out(args.out, args.force))


def _cmd_drive(args: argparse.Namespace) -> int:
    from ._cli_drive import run

    return run(args)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    commands = {
        "plan": _cmd_plan,
        "mirror": _cmd_mirror,
        "reproduce": _cmd_reproduce,
        "compare": _cmd_compare,
        "drive": _cmd_drive,
    }
    try:
        return commands[args.command](args)
    except (ParameterError, TypeError) as exc:
        print(f"arnold-ccpp: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("arnold-ccpp: interrupted", file=sys.stderr)
        return 130
    except (ArnoldError, OSError) as exc:
        print(f"arnold-ccpp: failed: {exc}", file=sys.stderr)
        return 1
