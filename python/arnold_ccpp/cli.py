"""The command line: ``arnold-ccpp plan`` (the paper's mission by default, with the greedy
planner), ``arnold-ccpp mirror``, ``arnold-ccpp reproduce`` (the paper's tables and figures beside
ours) and ``arnold-ccpp compare`` (every planner under the same metrics).

Outputs are written atomically; every failure is one line on stderr and an exit status of
:data:`EXIT_STATUS_HELP`.

Extending it: a verb defined in a module of its own (``add_parser(subparsers)`` and
``run(args) -> int``) is one entry of :data:`VERB_MODULES`; a module that adds workplace arguments
(``add_workplace_arguments(parser)`` and ``workplace_from_args(args)``, returning a Workplace or
None to fall back to ``--width/--height/--cell``) is one entry of :data:`WORKPLACE_MODULES`.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import signal
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from types import ModuleType
from typing import Any

from ._outdir import _create_out, _discard_unwritten_out, _mark_out, _prepare_out
from ._version import __version__
from .errors import ArnoldError, LimitError, ParameterError
from .flows import FLOWS

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_USAGE = 2
EXIT_NOT_REACHED = 3
EXIT_INTERRUPTED = 128 + signal.SIGINT
EXIT_TERMINATED = 128 + signal.SIGTERM

EXIT_STATUS_HELP = f"""exit status:
  {EXIT_OK}    success (plan: the target coverage was reached)
  {EXIT_FAILURE}    the work failed (a file could not be written, out of memory, an internal error)
  {EXIT_USAGE}    bad arguments, or a request over a limit; nothing was computed
  {EXIT_NOT_REACHED}    plan: target coverage not reached (files written; report.json says why)
  {EXIT_INTERRUPTED}  interrupted (Ctrl-C); no partial file is left behind
  {EXIT_TERMINATED}  terminated (SIGTERM); no partial file is left behind
every failure prints one line on stderr (ARNOLD_CCPP_TRACEBACK=1 adds the traceback)."""

#: Modules (in this package) that each define one more verb: ``add_parser(subparsers)`` adds its
#: sub-parser and ``run(args) -> int`` runs it.
VERB_MODULES: tuple[str, ...] = (
    "_cli_drive",
    "_cli_study",
    "_cli_patrol",
    "_cli_flows",
    "_cli_fleet",
)
#: Modules (in this package) that add workplace arguments: ``add_workplace_arguments(parser)``
#: and ``workplace_from_args(args) -> Workplace | None``.
WORKPLACE_MODULES: tuple[str, ...] = ("_cli_workplace",)
#: Where ``plan`` and ``mirror`` write when ``--out`` is not given (relative to the current folder).
DEFAULT_OUT = {"plan": os.path.join("out", "plan"), "mirror": os.path.join("out", "mirror")}


#: How a map's default start is chosen, as the first line of a verb says it.
SUGGESTED_START = "inside the largest reachable region, with room around it"


class Terminated(BaseException):
    """SIGTERM, raised in the main thread the way Ctrl-C raises KeyboardInterrupt, so that files
    being written are removed and long calls stop."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _modules(names: Sequence[str]) -> list[ModuleType]:
    return [importlib.import_module(f".{n}", __package__) for n in names]


def _default(name: str) -> Any:
    """A default of the planners (so the CLI never restates a default)."""
    from .planners import DEFAULT_TARGET

    return {"target": DEFAULT_TARGET}[name]


def _horizons(text: str) -> Sequence[int]:
    """``800:1900:100`` (inclusive; kept as a range, so its size is checked before it exists) or
    a comma list ``800,900``."""
    try:
        if ":" in text:
            lo, hi, step = (int(p) for p in text.split(":"))
            if step <= 0:
                raise ValueError
            return range(lo, hi + 1, step)
        return [int(p) for p in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"invalid horizons {text!r}: expected LO:HI:STEP (STEP > 0) or a comma list of integers"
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


def _flow_params(text: str) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in (t.strip() for t in text.split(",")):
        name, eq, value = item.partition("=")
        try:
            out[name.strip()] = float(value)
        except ValueError:
            eq = ""
        if not eq or not name.strip():
            raise argparse.ArgumentTypeError(
                f"invalid flow-params {text!r}: expected NAME=VALUE pairs separated by commas, "
                "e.g. rho=28,beta=2.6667"
            ) from None
    return out


def _integrator(text: str) -> str:
    """``rk2`` is Heun's method (the paper's RK2)."""
    names = {"heun": "heun", "rk2": "heun", "rk4": "rk4", "euler": "euler"}
    if text not in names:
        raise argparse.ArgumentTypeError(
            f"invalid integrator {text!r}: expected heun (alias rk2), rk4 or euler"
        )
    return names[text]


def add_workplace_arguments(p: argparse.ArgumentParser) -> None:
    """The workplace and the robot's start; the hook of :data:`WORKPLACE_MODULES`."""
    g = p.add_argument_group("workplace")
    g.add_argument("--width", type=float, default=20.0, help="workplace width W (default 20)")
    g.add_argument("--height", type=float, default=20.0, help="workplace height H (default 20)")
    g.add_argument("--cell", type=float, default=1.0, help="grid cell side (default 1)")
    g.add_argument("--start", type=float, nargs=2, default=None, metavar=("X", "Y"),
                   help="robot start (default: the workplace's centre, 10 10 on the paper's 20 x 20; "
                        "on a map a clear start inside its largest reachable region)")  # fmt: skip
    for m in _modules(WORKPLACE_MODULES):
        m.add_workplace_arguments(p)


def workplace_from_args(args: argparse.Namespace) -> Any:
    """The Workplace the arguments describe (a :data:`WORKPLACE_MODULES` module's, if it returns
    one)."""
    from .workplace import Workplace

    for m in _modules(WORKPLACE_MODULES):
        ws = m.workplace_from_args(args)
        if ws is not None:
            return ws
    return Workplace(args.width, args.height, args.cell)


def _add_common(p: argparse.ArgumentParser, out_help: str | None = None) -> None:
    """Workplace, robot and output arguments shared by the verbs."""
    add_workplace_arguments(p)
    r = p.add_argument_group("robot")
    r.add_argument("--flow", choices=tuple(FLOWS), default=None, metavar="NAME",
                   help=f"the chaotic flow that drives the heading: {', '.join(FLOWS)} "
                        "(default arnold, the paper's; docs/flows.md)")  # fmt: skip
    r.add_argument("--flow-params", type=_flow_params, default=None, metavar="NAME=VALUE,...",
                   help="the flow's parameters, e.g. rho=28,beta=2.6667 for lorenz (default: "
                        "the flow's standard chaotic ones)")  # fmt: skip
    r.add_argument("--a", type=float, default=None, help="Arnold A (default 1)")
    r.add_argument("--b", type=float, default=None, help="Arnold B (default 0.5)")
    r.add_argument("--c", type=float, default=None, help="Arnold C (default 0.5)")
    r.add_argument("--heading", default=None,
                   help="heading variable: z, x or y (default: the flow's, z for arnold)")  # fmt: skip
    r.add_argument("--time-scale", type=float, default=None,
                   help="flow-time units per robot-time unit (default: the flow's, 1 for arnold)")  # fmt: skip
    r.add_argument("--speed", type=float, default=1.0, help="speed v (default 1)")
    r.add_argument("--step", type=float, default=0.1, help="integration step h (default 0.1)")
    r.add_argument("--integrator", type=_integrator, default="heun",
                   help="heun (alias rk2, the paper's), rk4 or euler (default heun)")  # fmt: skip
    r.add_argument("--arnold-state", type=_arnold_state, default="start",
                   help="start, fixed or X0,Y0,Z0 (default start)")  # fmt: skip
    r.add_argument("--mode", default="fast", help="sin/cos evaluation: fast (default) or exact")
    o = p.add_argument_group("output")
    o.add_argument(
        "--out",
        help=out_help or "folder to write path.csv, report.json and plan.png into",
    )
    o.add_argument(
        "--force",
        action="store_true",
        help="write into a non-empty --out folder (a folder that only holds files arnold-ccpp "
        "wrote there is refreshed without it)",
    )
    o.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _verb(sub: Any, name: str, **kw: Any) -> argparse.ArgumentParser:
    """A verb's sub-parser, its help ending with the exit statuses."""
    p: argparse.ArgumentParser = sub.add_parser(
        name, epilog=EXIT_STATUS_HELP, formatter_class=argparse.RawDescriptionHelpFormatter, **kw
    )
    return p


def _add_plan(sub: Any) -> None:
    from .candidates import PAPER_HORIZONS, PAPER_THRESHOLD
    from .defaults import CANDIDATE_SET_NAMES

    pl = _verb(
        sub,
        "plan",
        help="plan a complete-coverage path (default: the paper's mission, greedy planner)",
        description="Plan a continuous path that covers the workplace. Defaults: the paper's "
        "mission (20 x 20, start (10, 10), target 90 %%) with the greedy planner and the "
        "candidate set chosen from the workplace; --selection nearest --candidates paper is the "
        "paper's own planner and set.",
    )
    _add_common(pl, f"folder to write path.csv, report.json and plan.png into (default "
                    f"{DEFAULT_OUT['plan']})")  # fmt: skip
    pl.set_defaults(out=DEFAULT_OUT["plan"])
    c = pl.add_argument_group("candidate set")
    c.add_argument("--candidates", choices=CANDIDATE_SET_NAMES, default="auto",
                   help="auto (default): chosen from the workplace for the selection (greedy: "
                        "headings z,x, horizons 100..800, no threshold; nearest: the paper's "
                        "horizons, threshold keeping the 70%% best starts); paper: Algorithm 1 as "
                        f"published (horizons 800..1900, threshold {PAPER_THRESHOLD:g}); greedy: "
                        "the greedy planner's set")  # fmt: skip
    c.add_argument("--grid", type=float, nargs=3, default=None, metavar=("LO", "HI", "STEP"),
                   help="raw start grid on both axes (default 0 10 0.1: the paper's)")  # fmt: skip
    c.add_argument("--horizons", type=_horizons, default=None,
                   help="LO:HI:STEP or a list; overrides the set's (paper: "
                        f"{PAPER_HORIZONS[0]}:{PAPER_HORIZONS[-1]}:100)")  # fmt: skip
    c.add_argument("--threshold", type=float, default=None,
                   help="coverage the first horizon must reach; overrides the set's")  # fmt: skip
    c.add_argument("--headings", default=None,
                   help="comma list of headings to search (e.g. z,x); overrides the set's")  # fmt: skip
    c.add_argument("--threads", type=int, default=None, help="rayon threads (default: all)")
    g = pl.add_argument_group("planner")
    g.add_argument("--selection", choices=("greedy", "nearest"), default="greedy",
                   help="greedy (default; coverage-aware, the shortest paths) or nearest (the "
                        "paper's rule)")  # fmt: skip
    g.add_argument("--target", type=float, default=_default("target"),
                   help=f"coverage to reach (default {_default('target'):g})")  # fmt: skip
    g.add_argument("--max-sections", type=int, default=None,
                   help="most sections (default: 1000, more on workplaces over 4000 cells)")  # fmt: skip
    g.add_argument("--max-iterations", type=int, default=None,
                   help="most iterations (default: 1000000, more over 10000 cells)")  # fmt: skip
    g.add_argument("--allow-reuse", action="store_true", help="a candidate may be used again")
    from .planners import Nearest, add_arguments

    add_arguments(g, Nearest, "nearest: ")
    add_greedy_arguments(g)


def greedy_from_args(args: argparse.Namespace) -> dict[str, Any]:
    """The greedy options of :func:`add_greedy_arguments`, validated by the core."""
    from .planners import Greedy, from_arguments

    return from_arguments(Greedy, args).greedy_options()  # type: ignore[no-any-return]


def add_greedy_arguments(g: Any) -> None:
    """The greedy planner's options (:data:`arnold_ccpp.Greedy.OPTIONS`, with its defaults)."""
    from .planners import Greedy, add_arguments

    add_arguments(g, Greedy, "greedy: ")


def _add_mirror(sub: Any) -> None:
    m = _verb(sub, "mirror", help="the mirror-mapping baseline")
    _add_common(m, f"folder to write path.csv, report.json and plan.png into (default "
                   f"{DEFAULT_OUT['mirror']})")  # fmt: skip
    m.set_defaults(out=DEFAULT_OUT["mirror"])
    m.add_argument("--n", type=int, default=7121, help="iterations (default 7121)")
    m.add_argument("--mirror-mode", default="position", help="position or fold")
    m.add_argument("--until-reflections", type=int, default=None,
                   help="stop at this many reflections")  # fmt: skip


def _add_reproduce(sub: Any) -> None:
    rp = _verb(sub, "reproduce", help="the paper's tables and figures beside ours (REPORT.md)")
    rp.add_argument("--out", required=True, help="folder for the report, its JSON and figures/")
    rp.add_argument("--quick", action="store_true", help="reduced version (coarse grid, seconds)")
    rp.add_argument("--report", default="REPORT.md",
                    help="report file name in --out (default REPORT.md; the JSON takes its stem)")  # fmt: skip
    rp.add_argument("--force", action="store_true", help="write into a non-empty --out folder")
    rp.add_argument("--quiet", action="store_true", help="no progress on stderr")


def _parser() -> tuple[argparse.ArgumentParser, dict[str, Callable[[argparse.Namespace], int]]]:
    """The parser and the function that runs each verb."""
    p = _Parser(
        prog="arnold-ccpp",
        description="Chaotic complete-coverage path planning with the Arnold flow (Li et al. 2019).",
        epilog=EXIT_STATUS_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"arnold-ccpp {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    _add_plan(sub)
    _add_mirror(sub)
    _add_reproduce(sub)
    from .compare import add_parser as add_compare

    add_compare(sub, _add_common)
    runners: dict[str, Callable[[argparse.Namespace], int]] = {
        "plan": _cmd_plan,
        "mirror": _cmd_mirror,
        "reproduce": _cmd_reproduce,
        "compare": _cmd_compare,
    }
    for mod in _modules(VERB_MODULES):
        before = set(sub.choices)
        mod.add_parser(sub)
        for name in set(sub.choices) - before:
            runners[name] = mod.run
    return p, runners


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


def _robot_and_ws(args: argparse.Namespace) -> tuple[Any, Any]:
    from .maps import MapWorkplace, default_start
    from .robot import ChaoticRobot

    ws = workplace_from_args(args)
    # Not given: the workplace's centre on a rectangle (the paper's (10, 10) on its 20 x 20), a
    # suggested clear start on a map; the output says which.
    args.start_suggested = args.start is None
    args.start_on_map = isinstance(ws, MapWorkplace)
    if args.start is None:
        args.start = default_start(ws)
    robot = ChaoticRobot(
        flow=_flow_from_args(args), heading=args.heading, speed=args.speed, step=args.step,
        integrator=args.integrator, arnold_state=args.arnold_state, mode=args.mode,
        time_scale=args.time_scale,
    )  # fmt: skip
    ws.check_inside("--start", tuple(args.start))
    return robot, ws


def _flow_from_args(args: argparse.Namespace) -> Any:
    """The flow of ``--flow``, ``--flow-params`` and the Arnold flow's ``--a --b --c``."""
    from .flows import make_flow

    return make_flow(
        args.flow, args.flow_params, {k: getattr(args, k) for k in "abc"},
        spell=lambda k: f"--{k}", params_name="--flow-params NAME=VALUE,...",
    )  # fmt: skip


def robot_text(robot: Any) -> str:
    """The robot in one line: its flow (with any parameter that is not the flow's default), its
    heading, time scale, speed, step, integrator, seeding and mode."""
    from .flows import flow_by_name

    flow = robot.flow
    name = flow.name
    text = name
    if name in FLOWS:
        base = flow_by_name(name).params()
        changed = [f"{k} {x:g}" for k, x in flow.params().items() if base.get(k) != x]
        text += f" ({', '.join(changed)})" if changed else ""
    return (
        f"{text}, heading {robot.heading}, time scale {robot.time_scale:g}, v {robot.speed:g}, "
        f"h {robot.step:g}, {robot.integrator}, arnold_state {robot.arnold_state}, "
        f"mode {robot.mode}"
    )


def _start_text(args: argparse.Namespace) -> str:
    """``start (x, y)`` for a verb's first line; a start that was not given is rounded to 2
    decimals and said where it comes from."""
    x, y = (float(c) for c in args.start)
    if not args.start_suggested:
        return f"start ({x:g}, {y:g})"
    if not getattr(args, "start_on_map", False):
        return f"start ({x:g}, {y:g}) (not given: the workplace's centre)"
    x, y = (round(c, 2) + 0.0 for c in (x, y))  # + 0.0: -0.0 prints as 0
    return f"start ({x:.2f}, {y:.2f}) (not given: the suggested start, {SUGGESTED_START})"


def _write_outputs(
    args: argparse.Namespace,
    out: str,
    ws: Any,
    path: Any,
    report: dict[str, Any],
    title: str,
    *,
    extra: dict[str, Any],
    markers: Any = None,
    sections: Sequence[int] | None = None,
) -> list[str]:
    """Writes path.csv, report.json and plan.png (each atomically, in that order); returns the
    lines to print. Without matplotlib the figure is skipped with a note naming the extra."""
    from . import _io, plot
    from ._cli_workplace import map_report, write_map_outputs

    lines = map_report(ws, path, report)
    _create_out(args)
    _io.write_path_csv(os.path.join(out, "path.csv"), path, extra=extra)
    written = ["path.csv", *write_map_outputs(out, ws, path, report)]
    _io.write_json(os.path.join(out, "report.json"), report)
    written.append("report.json")
    try:
        plot.require_matplotlib()
    except ImportError as exc:
        print(f"arnold-ccpp: note: plan.png not written: {exc}", file=sys.stderr)
    else:
        ax = plot.plot_path(
            ws,
            path,
            ax=plot.new_axes(plot.figure_size(ws)),
            title=title,
            markers=markers,
            sections=sections,
        )
        plot.save_figure(ax, os.path.join(out, "plan.png"))
        written.append("plan.png")
    return [*lines, f"  wrote {', '.join(os.path.join(out, f) for f in written)}"]


def _candidate_overrides(args: argparse.Namespace, n_starts: int) -> dict[str, Any]:
    """``--horizons``, ``--threshold``, ``--headings`` given on the command line; the horizons'
    count is checked against the records limit before the list exists."""
    from .candidates import DEFAULT_MAX_RECORDS

    over: dict[str, Any] = {}
    hs = args.horizons
    if hs is not None:
        if len(hs) == 0:
            raise ParameterError(f"invalid --horizons = {hs}: expected at least one horizon")
        if len(hs) * n_starts > DEFAULT_MAX_RECORDS:
            raise LimitError(
                f"--horizons gives {len(hs):,} horizons for {n_starts:,} starts: "
                f"{len(hs) * n_starts:,} records, over the limit of {DEFAULT_MAX_RECORDS:,} "
                "(give fewer horizons or a coarser --grid)"
            )
        over["horizons"] = list(hs)
    if args.threshold is not None:
        over["threshold"] = args.threshold
    if args.headings is not None:
        over["headings"] = tuple(h.strip() for h in args.headings.split(","))
    return over


def _cmd_plan(args: argparse.Namespace) -> int:
    import dataclasses

    from . import _validate as v
    from .candidates import start_grid
    from .defaults import named_candidates
    from .planners import Greedy, Nearest, from_arguments

    robot, ws = _robot_and_ws(args)
    # Every argument is checked before the search starts, so a typo costs no time: the planner's
    # options when it is built, the horizons, threshold and threads by build_candidates (the
    # core's rules) once the grid is known.
    v.fraction("--target", args.target)
    planner = from_arguments(
        Greedy if args.selection == "greedy" else Nearest, args, robot=robot,
        allow_reuse=args.allow_reuse, max_sections=args.max_sections,
        max_iterations=args.max_iterations, threads=args.threads,
    )  # fmt: skip
    grid = tuple(args.grid) if args.grid is not None else (0.0, 10.0, 0.1)
    starts = start_grid(*grid)
    overrides = _candidate_overrides(args, len(starts))
    out = _prepare_out(args, create=False)
    t0 = time.perf_counter()
    cands = named_candidates(
        args.candidates, ws, robot, args.selection, starts=starts, threads=args.threads,
        progress=_progress("candidates (starts)", args.quiet), **overrides,
    )  # fmt: skip
    t1 = time.perf_counter()
    p = dataclasses.replace(planner, candidates=cands).plan(
        ws, tuple(args.start), args.target,
        progress=_progress("plan (sections, of at most)", args.quiet),
    )  # fmt: skip
    t2 = time.perf_counter()
    report = p.to_json_dict()
    report["parameters"]["candidates"]["name"] = args.candidates
    report["parameters"]["start_grid"] = list(grid)
    report["timing_s"] = {"candidates": round(t1 - t0, 3), "plan": round(t2 - t1, 3)}
    report["run"] = args._run_info
    reached = p.status == "reached"
    at = f"first reached at iteration {p.reached_at}" if p.reached_at is not None else "not reached"
    lines = [
        f"arnold-ccpp {__version__} plan: {ws.width:g} x {ws.height:g} (cell {ws.cell:g}, "
        f"{ws.n_cells} cells), {_start_text(args)}, target {p.target:.0%}",
        f"  planner: {args.selection}"
        + (
            " (the recommended; --selection nearest is the paper's rule)"
            if args.selection == "greedy"
            else " (the paper's rule)"
        ),  # fmt: skip
        f"  robot: {robot_text(robot)}",
        f"  candidates ({args.candidates}): {cands.n_selected} of {cands.n_starts} starts passed "
        f"{cands.threshold:.4g}, headings {','.join(cands.heading_set)}, horizons "
        f"{cands.search_horizons[0]}..{cands.search_horizons[-1]} -> {len(cands)} records "
        f"({t1 - t0:.2f} s)",
        f"  status: {p.status} ({p.reason})",
        f"  coverage: {p.coverage:.2%} after {len(p.sections)} sections, {p.iterations} "
        f"iterations ({at}; {t2 - t1:.2f} s)",
        f"  path length: {p.path_length + 0.0:.1f}",  # + 0.0: an empty path prints 0.0, not -0.0
    ]
    for i, s in enumerate(p.sections[:12]):
        lines.append(
            f"    #{i + 1:<3} raw start ({s.raw_start[0]:.1f}, {s.raw_start[1]:.1f}) {s.heading} "
            f"n={s.n:<5} used {s.used:<5} factors ({s.factors[0]:.2f}, {s.factors[1]:.2f}) "
            f"-> {s.coverage_after:.2%}"
        )
    if len(p.sections) > 12:
        lines.append(f"    ... {len(p.sections) - 12} more sections in report.json")
    if out:
        import numpy as np

        first = [s.first_index for s in p.sections]
        section = np.maximum(np.searchsorted(first, np.arange(len(p.path)), "right") - 1, 0)
        title = (
            f"{args.selection}: {len(p.sections)} sections, n = {p.iterations}, coverage "
            f"{p.coverage:.1%}"
        )
        lines += _write_outputs(
            args, out, ws, p.path, report, title, extra={"section": section}, sections=first
        )
    print("\n".join(lines))
    if not reached:
        print(
            f"arnold-ccpp: target {p.target:.0%} not reached ({p.reason}); exit status "
            f"{EXIT_NOT_REACHED}",
            file=sys.stderr,
        )
    return EXIT_OK if reached else EXIT_NOT_REACHED


def _cmd_mirror(args: argparse.Namespace) -> int:
    import numpy as np

    from . import _validate as v
    from .mirror import mirror_mapping

    robot, ws = _robot_and_ws(args)
    v.integer("--n", args.n, minimum=1)
    v.choice("--mirror-mode", args.mirror_mode, ("position", "fold"))
    if args.until_reflections is not None:
        v.integer("--until-reflections", args.until_reflections, minimum=0)
    out = _prepare_out(args, create=False)
    run = mirror_mapping(
        ws, robot, tuple(args.start), args.n, args.mirror_mode,
        until_reflections=args.until_reflections,
    )  # fmt: skip
    rate = run.reflections / run.iterations if run.iterations else 0.0
    lines = [
        f"arnold-ccpp {__version__} mirror ({args.mirror_mode}): {ws.width:g} x {ws.height:g}, "
        f"{_start_text(args)}",
        f"  robot: {robot_text(robot)}",
        f"  iterations {run.iterations}, reflections n_f = {run.reflections}, "
        f"coverage {run.coverage:.2%}, {rate:.3f} reflections/step",
    ]
    if out:
        report = run.to_json_dict()
        report["run"] = args._run_info
        title = (
            f"mirror ({args.mirror_mode}): n_f = {run.reflections}, n = {run.iterations}, "
            f"coverage {run.coverage:.2%}"
        )
        before = np.searchsorted(run.reflection_steps, np.arange(len(run.path)), "right")
        lines += _write_outputs(
            args, out, ws, run.path, report, title, extra={"reflections": before},
            markers=run.reflection_points,
        )  # fmt: skip
    print("\n".join(lines))
    return EXIT_OK


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import shlex

    from . import plot, reproduce

    name = reproduce.check_report_name("--report", args.report)
    try:
        plot.require_matplotlib()  # the report is its figures: refuse before any work
    except ImportError as exc:
        raise ParameterError(f"reproduce draws the paper's figures: {exc}") from None
    out = _prepare_out(args)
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
    return EXIT_OK


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import check_flow_options, run_cli

    check_flow_options(args)
    robot, ws = _robot_and_ws(args)
    return run_cli(args, robot, ws, lambda: _prepare_out(args))


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While running, SIGTERM raises :class:`Terminated` in the main thread (as Ctrl-C raises
    KeyboardInterrupt): open atomic writes remove their temporary files and long calls stop."""

    def handler(signum: int, frame: Any) -> None:
        raise Terminated

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (see :data:`EXIT_STATUS_HELP`)."""
    from . import _io

    argv = list(sys.argv[1:] if argv is None else argv)
    args: argparse.Namespace | None = None
    with _sigterm_raises():
        try:
            parser, runners = _parser()
            args = parser.parse_args(argv)
            args._run_info = _io.run_info(argv)
            try:
                status = runners[args.command](args)
            except BaseException:
                _discard_unwritten_out(args)
                raise
            if status in (EXIT_OK, EXIT_NOT_REACHED):
                _mark_out(args, complete=True)
            else:
                _discard_unwritten_out(args)
            return status
        except (ParameterError, TypeError) as exc:
            _traceback()
            print(f"arnold-ccpp: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_USAGE
        except BrokenPipeError:
            # the reader of stdout went away (e.g. `| head`): nothing more can be said there
            with contextlib.suppress(OSError):
                os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return EXIT_FAILURE
        except KeyboardInterrupt:
            print("arnold-ccpp: interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        except Terminated:
            print("arnold-ccpp: terminated", file=sys.stderr)
            return EXIT_TERMINATED
        except MemoryError:
            _traceback()
            print("arnold-ccpp: failed: out of memory", file=sys.stderr)
            return EXIT_FAILURE
        except (ArnoldError, OSError) as exc:
            _traceback()
            print(f"arnold-ccpp: failed: {_one_line(exc)}", file=sys.stderr)
            return EXIT_FAILURE
        except Exception as exc:
            _traceback()
            print(
                f"arnold-ccpp: internal error: {type(exc).__name__}: {_one_line(exc)} (please "
                "report it; ARNOLD_CCPP_TRACEBACK=1 shows where)",
                file=sys.stderr,
            )
            return EXIT_FAILURE


def _traceback() -> None:
    if os.environ.get("ARNOLD_CCPP_TRACEBACK"):
        import traceback

        traceback.print_exc()
