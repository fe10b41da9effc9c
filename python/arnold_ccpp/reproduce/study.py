"""Runs the study: every section's computation, then its writing, then the files."""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable
from typing import Any

from .. import _io
from .._version import __version__
from ..errors import ParameterError
from .report import Report, Study
from .sections import SECTIONS, closing
from .setting import FIGURE_PREFIX, config

Log = Callable[[str], None]
ProgressFactory = Callable[[str], Callable[[int, int], None] | None]


def check_report_name(label: str, name: str) -> str:
    """A plain file name ending in ``.md`` (the JSON beside it takes its stem)."""
    if os.path.basename(name) != name or not name.endswith(".md") or name == ".md":
        raise ParameterError(f"invalid {label} = {name!r}: expected a file name ending in .md")
    return name


def run(
    out: str,
    *,
    quick: bool = False,
    report: str = "REPORT.md",
    command: str | None = None,
    log: Log | None = None,
    progress: ProgressFactory | None = None,
) -> dict[str, Any]:
    """Runs the study and writes ``out/report`` (Markdown), ``out/<report stem>.json`` (every
    number) and ``out/figures/repro-*.png``; stale ``repro-*.png`` files of an earlier run are
    removed. Returns the results (the JSON). ``out`` must exist. ``log`` receives one line per
    step (default: stderr); ``progress(label)`` may return a ``(done, total)`` callback for the
    candidate searches. Needs matplotlib (``pip install 'arnold-ccpp[plot]'``) for the figures."""
    check_report_name("report", report)
    if log is None:

        def log(msg: str) -> None:
            print(msg, file=sys.stderr, flush=True)

    cfg = config(quick)
    st = Study(cfg, progress)
    doc = Report(out)
    t0 = time.perf_counter()
    for i, section in enumerate(SECTIONS, 1):
        log(f"[{i}/{len(SECTIONS)}] {section.LABEL} ({time.perf_counter() - t0:.1f} s)")
        numbers, arrays = section.compute(st)
        st.res[section.KEY] = numbers
        section.write(doc, st, arrays)
    elapsed = time.perf_counter() - t0
    cmd = command or f"arnold-ccpp reproduce --out {out}{' --quick' if quick else ''} --force"
    head = [
        "# Reproducing Li et al. (2019): the paper's numbers beside ours",
        "",
        f"Regenerate this file, `{os.path.splitext(report)[0]}.json` (every number, "
        f"machine-readable) and `figures/{FIGURE_PREFIX}*.png` with one command: `{cmd}`",
        "",
        f"Written by arnold-ccpp {__version__} "
        f"({'the QUICK version: reduced grid and samples' if quick else 'the full study'}) in "
        f"{elapsed:.0f} s. Paper: Li, Fang, Wang, Xia, Song, *Complete coverage path planning for an "
        "Arnold system based mobile robot to perform specific types of missions*, FITEE 2019. Every "
        "number of ours below is computed by this run through the public API (`arnold_ccpp."
        "reproduce`); the paper's numbers are quoted as printed. The model, and the decisions where "
        "the paper is open or wrong, are in [`conventions.md`](conventions.md).",
        "",
        "Setting unless stated: 20 × 20 workplace, cells of 1, point coverage of the Map (per-axis "
        "min–max) of the trajectory; robot: Arnold (1, 0.5, 0.5), heading z, v = 1, h = 0.1, Heun, "
        'exact sin/cos. Two seedings of the Arnold state: `"start"` (the package default: '
        '(xr0, yr0, 0)) and `"fixed"` (the paper\'s text: (4, 3.5, 0) for every start).',
        "",
        "## Summary",
        "",
        closing.summary(st),
    ]
    text = "\n".join(head) + "\n" + "\n".join(doc.md)
    results = {
        "package": "arnold-ccpp",
        "version": __version__,
        "quick": quick,
        "elapsed_s": round(elapsed, 1),
        "config": {k: list(v) if isinstance(v, tuple) else v for k, v in vars(cfg).items()},
        "figures": doc.figures,
        **st.res,
    }
    _io.write_json(os.path.join(out, os.path.splitext(report)[0] + ".json"), _io.plain(results))
    with _io.atomic_write(os.path.join(out, report)) as fh:
        fh.write(text)
    for name in os.listdir(doc.figdir):
        if name.startswith(FIGURE_PREFIX) and name.endswith(".png") and name not in doc.figures:
            os.unlink(os.path.join(doc.figdir, name))
    log(f"wrote {os.path.join(out, report)} and {len(doc.figures)} figures ({elapsed:.1f} s)")
    return results
