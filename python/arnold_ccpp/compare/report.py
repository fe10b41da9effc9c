"""The comparison's writing: the Markdown report, the CSV, the JSON and the figures' files."""

from __future__ import annotations

import csv
import io
import math
import os
import sys
from typing import Any

from .. import _io, plot
from ..metrics import TURN_THRESHOLD
from ..workplace import Workplace
from .figures import plot_curves, plot_map_comparison, plot_paths
from .runner import Comparison

COLUMNS = (
    ("coverage", "coverage", "{:.1%}"),
    ("iterations_to_target", "iterations to target", "{:.0f}"),
    ("length_to_target", "length to target", "{:.0f}"),
    ("revisits", "revisits", "{:.2f}"),
    ("evenness_cv", "evenness CV", "{:.2f}"),
    ("transition_entropy", "transition entropy (bit)", "{:.2f}"),
    ("hit_rate_velocity", "hit rate velocity", "{:.1%}"),
    ("hit_rate_markov", "hit rate Markov", "{:.1%}"),
    ("lyapunov", "largest Lyapunov exp.", "{:.3f}"),
)
#: The further columns on a map workplace.
MAP_COLUMNS = (
    ("collisions", "collisions", "{:.0f}"),
    ("transit_share", "transit share", "{:.2f}"),
    ("turns", "turns", "{:.0f}"),
    ("turning", "total turning (rad)", "{:.0f}"),
)


def _fmt(value: Any, pattern: str, missing: str = "—") -> str:
    if value is None:
        return missing
    if isinstance(value, float) and math.isinf(value):
        return "not reached"
    return pattern.format(value)


def _columns(c: Comparison) -> tuple[tuple[str, str, str], ...]:
    return (*COLUMNS, *MAP_COLUMNS) if c.on_map else COLUMNS


def _table(
    rows: list[dict[str, Any]],
    columns: tuple[tuple[str, str, str], ...] = COLUMNS,
    extra: tuple[str, str] | None = None,
) -> list[str]:
    head = ["planner", *(c[1] for c in columns)] + ([extra[1]] if extra else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["planner"]]
        for k, _, pattern in columns:
            cells.append(_fmt(r[k], pattern, "not reached" if k.endswith("_target") else "—"))
        if extra:
            cells.append(str(r[extra[0]]))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _outcome(row: dict[str, Any]) -> dict[str, Any]:
    """The row with ``outcome``: "reached", or "not reached: " and the reason."""
    ok = row["status"] == "reached"
    return {**row, "outcome": "reached" if ok else f"not reached: {row['reason']}"}


def _mission_line(c: Comparison) -> str:
    p = c.parameters
    w = p["workplace"]
    look = (f"Adversary look-ahead Δ = {p['horizon']:g} and samples every {p['spacing']:g}, both "
            "in path length.")  # fmt: skip
    if not c.on_map:
        return (
            f"Mission: {w['width']:g} × {w['height']:g} (cell {w['cell']:g}), start "
            f"({p['start'][0]:g}, {p['start'][1]:g}), target {p['target']:.0%}. {look}"
        )
    src = w["source"]
    name = os.path.relpath(src["yaml"]) if src.get("type") == "ros_map" else src.get("type")
    return (
        f"Mission: map {name} ({w['pixels'][1]} × {w['pixels'][0]} pixels of "
        f"{w['resolution']:g} m, {w['width']:g} × {w['height']:g} m from ({w['origin'][0]:g}, "
        f"{w['origin'][1]:g})), cell {w['cell']:g} m, robot radius {w['robot_radius']:g} m, start "
        f"({p['start'][0]:.2f}, {p['start'][1]:.2f}), target {p['target']:.0%} of the free cells "
        f"reachable from the start ({p['reachable_cells']} cells). Adversary look-ahead Δ = "
        f"{p['horizon']:g} m and samples every {p['spacing']:g} m of path length."
    )


def to_markdown(c: Comparison) -> str:
    """The report: both tables, the targets and how the metrics are defined."""
    p = c.parameters
    cols = _columns(c)
    lines = [
        f"# arnold-ccpp {p['version']} compare",
        "",
        _mission_line(c),
        "",
        "## Mission",
        "",
        *_table(
            [_outcome(c.mission_row(x)) for x in c.names],
            cols,
            ("outcome", "status") if c.on_map else None,
        ),  # fmt: skip
        "",
        f"## Median over {p['n_random']} random starts (seed {p['seed']})",
        "",
        *_table([c.median_row(x) for x in c.names], cols, ("reached", "reached")),
        "",
        "## Targets",
        "",
        "| scope | target | value | met |",
        "|---|---|---|---|",
    ]
    for t in c.targets():
        val = t["value"]
        shown = t.get("shown") or _fmt(val, "{:.1%}" if "hit rate" in t["target"] else "{:.0f}")
        lines.append(f"| {t['scope']} | {t['target']} | {shown} | {'yes' if t['met'] else 'NO'} |")
    which = (
        "the map's targets hold each model to its own limit"
        if c.on_map
        else "a target uses the better of the two"
    )
    lines += [
        "",
        "Iterations and lengths are counted up to the point where the coverage first reaches the "
        "target; revisits, evenness, entropy and hit rates are measured on that part of the path "
        "(the whole path if the target is never reached). The hit rates are those of an online "
        "adversary guessing the robot's cell Δ ahead by constant-velocity extrapolation or by a "
        f"first-order Markov model of the transitions seen so far; {which}. See "
        "`arnold_ccpp.metrics` for the definitions.",
        "",
    ]
    if c.on_map:
        lines += [
            "On the map: coverage counts the free cells reachable from each run's start; "
            "collisions are the path's segments that come within the robot radius of an "
            "occupied or unknown pixel or the map's edge (whole path; the median table sums "
            "them over the random starts); transit share is the length of the shortest-route "
            "transits (the plans' and the sweep's) over the path length (0 for the reflecting "
            "baselines); turns count the heading changes above "
            f"{TURN_THRESHOLD:g} rad between consecutive segments and total turning sums the "
            "magnitudes of all of them, up to the target. A run that does not reach the target "
            "says why in the status column of the mission table and in compare.csv.",
            "",
        ]
    return "\n".join(lines)


def to_csv(c: Comparison) -> str:
    """One row per planner and scope (``mission``, ``median``), and one per random-start run."""
    keys = ["scope", "planner", "start_x", "start_y", "runs", "reached"] + [
        k for k, _, _ in _columns(c)
    ]
    keys += ["hit_rate", "iterations", "length"] + (["status", "reason"] if c.on_map else [])
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
    wr.writeheader()
    for r in c.mission:
        wr.writerow({"scope": "mission", "start_x": r.start[0], "start_y": r.start[1], "runs": 1,
                     **r.row()})  # fmt: skip
    for x in c.names:
        wr.writerow({"scope": "median", **c.median_row(x)})
    for r in c.random:
        wr.writerow({"scope": "random start", "start_x": r.start[0], "start_y": r.start[1],
                     "runs": 1, **r.row()})  # fmt: skip
    return buf.getvalue()


def write(c: Comparison, ws: Workplace, out: str, run: dict[str, Any] | None = None) -> list[str]:
    """Writes compare.md, compare.csv, report.json (with ``run``, the command line and machine of
    :func:`arnold_ccpp._io.run_info`, if given), coverage.png and paths.png into ``out``, and on a
    map workplace map.png (the greedy's and the sweep's paths on the map and every planner's
    coverage against length)."""
    files = {"compare.md": to_markdown(c), "compare.csv": to_csv(c)}
    for name, text in files.items():
        with _io.atomic_write(os.path.join(out, name)) as fh:
            fh.write(text)
    _io.write_json(
        os.path.join(out, "report.json"),
        {
            "parameters": c.parameters,
            "mission": [c.mission_row(x) for x in c.names],
            "median": [c.median_row(x) for x in c.names],
            "random_starts": c.random_starts.tolist(),
            "targets": c.targets(),
            **({"run": run} if run is not None else {}),
        },
    )
    try:
        plot.require_matplotlib()
    except ImportError as exc:
        print(f"arnold-ccpp: note: coverage.png, paths.png not written: {exc}", file=sys.stderr)
        return [*files, "report.json"]
    plot.save_figure(plot_curves(c), os.path.join(out, "coverage.png"))
    plot.save_figure(plot_paths(c, ws), os.path.join(out, "paths.png"))
    figures = ["coverage.png", "paths.png"]
    if c.on_map:
        plot.save_figure(plot_map_comparison(c, ws), os.path.join(out, "map.png"))
        figures.append("map.png")
    return [*files, "report.json", *figures]
