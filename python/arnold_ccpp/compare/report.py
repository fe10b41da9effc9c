"""The comparison's writing: the Markdown report, the CSV, the JSON and the figures' files."""

from __future__ import annotations

import csv
import io
import math
import os
from typing import Any

from .. import _io, plot
from ..workplace import Workplace
from .figures import plot_curves, plot_paths
from .runner import PLANNERS, Comparison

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


def _fmt(value: Any, pattern: str, missing: str = "—") -> str:
    if value is None:
        return missing
    if isinstance(value, float) and math.isinf(value):
        return "not reached"
    return pattern.format(value)


def _table(rows: list[dict[str, Any]], extra: tuple[str, str] | None = None) -> list[str]:
    head = ["planner", *(c[1] for c in COLUMNS)] + ([extra[1]] if extra else [])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [r["planner"]]
        for k, _, pattern in COLUMNS:
            cells.append(_fmt(r[k], pattern, "not reached" if k.endswith("_target") else "—"))
        if extra:
            cells.append(str(r[extra[0]]))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def to_markdown(c: Comparison) -> str:
    """The report: both tables, the targets and how the metrics are defined."""
    p = c.parameters
    w = p["workplace"]
    lines = [
        f"# arnold-ccpp {p['version']} compare",
        "",
        f"Mission: {w['width']:g} × {w['height']:g} (cell {w['cell']:g}), start "
        f"({p['start'][0]:g}, {p['start'][1]:g}), target {p['target']:.0%}. Adversary look-ahead "
        f"Δ = {p['horizon']:g} and samples every {p['spacing']:g}, both in path length.",
        "",
        "## Mission",
        "",
        *_table([c.mission_row(x) for x in PLANNERS]),
        "",
        f"## Median over {p['n_random']} random starts (seed {p['seed']})",
        "",
        *_table([c.median_row(x) for x in PLANNERS], ("reached", "reached")),
        "",
        "## Targets",
        "",
        "| scope | target | value | met |",
        "|---|---|---|---|",
    ]
    for t in c.targets():
        val = t["value"]
        shown = _fmt(val, "{:.1%}" if "hit rate" in t["target"] else "{:.0f}")
        lines.append(f"| {t['scope']} | {t['target']} | {shown} | {'yes' if t['met'] else 'NO'} |")
    lines += [
        "",
        "Iterations and lengths are counted up to the point where the coverage first reaches the "
        "target; revisits, evenness, entropy and hit rates are measured on that part of the path "
        "(the whole path if the target is never reached). The hit rates are those of an online "
        "adversary guessing the robot's cell Δ ahead by constant-velocity extrapolation or by a "
        "first-order Markov model of the transitions seen so far; a target uses the better of "
        "the two. See `arnold_ccpp.metrics` for the definitions.",
        "",
    ]
    return "\n".join(lines)


def to_csv(c: Comparison) -> str:
    """One row per planner and scope (``mission``, ``median``), and one per random-start run."""
    keys = ["scope", "planner", "start_x", "start_y", "runs", "reached"] + [
        k for k, _, _ in COLUMNS
    ]
    keys += ["hit_rate", "iterations", "length"]
    buf = io.StringIO()
    wr = csv.DictWriter(buf, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
    wr.writeheader()
    for r in c.mission:
        wr.writerow({"scope": "mission", "start_x": r.start[0], "start_y": r.start[1], "runs": 1,
                     **r.metrics.row()})  # fmt: skip
    for x in PLANNERS:
        wr.writerow({"scope": "median", **c.median_row(x)})
    for r in c.random:
        wr.writerow({"scope": "random start", "start_x": r.start[0], "start_y": r.start[1],
                     "runs": 1, **r.metrics.row()})  # fmt: skip
    return buf.getvalue()


def write(c: Comparison, ws: Workplace, out: str) -> list[str]:
    """Writes compare.md, compare.csv, report.json, coverage.png and paths.png into ``out``."""
    files = {"compare.md": to_markdown(c), "compare.csv": to_csv(c)}
    for name, text in files.items():
        with _io.atomic_write(os.path.join(out, name)) as fh:
            fh.write(text)
    _io.write_json(
        os.path.join(out, "report.json"),
        {
            "parameters": c.parameters,
            "mission": [c.mission_row(x) for x in PLANNERS],
            "median": [c.median_row(x) for x in PLANNERS],
            "random_starts": c.random_starts.tolist(),
            "targets": c.targets(),
        },
    )
    plot.save_figure(plot_curves(c), os.path.join(out, "coverage.png"))
    plot.save_figure(plot_paths(c, ws), os.path.join(out, "paths.png"))
    return [*files, "report.json", "coverage.png", "paths.png"]
