"""Defaults chosen from the workplace: candidate sets and planner guards that reach the target on
any rectangle, not only on the paper's 20 × 20 workplace of unit cells.

The paper's threshold (40 % coverage after 800 iterations) only makes sense on its workplace: a
trajectory of 801 points covers at most 801 cells, so on 50 × 50 cells no start reaches 40 % and
the set is empty, while on 5 × 5 cells almost every start passes. What the threshold does on the
paper's workplace is keep the 70 % of starts that cover best (7,134 of 10,201): the regular (KAM)
starts, which cover poorly, fall below it. :func:`auto_candidates` keeps that share on any
workplace by taking the threshold from the distribution of first-horizon coverages of the
workplace at hand. ``benches/bench_defaults.py`` measures the result on rectangles from 5 × 5 to
200 × 200 cells.
"""

from collections.abc import Iterable
from typing import Literal

import numpy as np

from . import _arnold
from . import _validate as v
from .candidates import (
    GREEDY_HEADINGS,
    GREEDY_HORIZONS,
    PAPER_HORIZONS,
    PAPER_THRESHOLD,
    CandidateSet,
    Progress,
    build_candidates,
)
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace

#: Names accepted by :func:`named_candidates` (and the CLI's ``--candidates``).
CandidateSetName = Literal["auto", "paper", "greedy"]
CANDIDATE_SET_NAMES: tuple[str, ...] = ("auto", "paper", "greedy")
#: Share of raw starts the workplace-aware threshold keeps: the share the paper's 40 % keeps on
#: the paper's workplace (7,134 of 10,201 starts, 69.9 %).
KEEP_FRACTION = 0.70
#: The guards of the paper's workplace (the core's defaults); larger workplaces get more.
BASE_MAX_SECTIONS: int = _arnold.PlanOptions().max_sections
BASE_MAX_ITERATIONS: int = _arnold.PlanOptions().max_iterations


def max_sections_for(ws: Workplace) -> int:
    """Default ``max_sections`` of a plan on ``ws``: 1,000, or one per 4 cells on workplaces of
    more than 4,000 cells (the greedy planner adds a few dozen cells per section: 1,870 sections
    on 200 × 200 cells)."""
    _check_ws(ws)
    return max(BASE_MAX_SECTIONS, ws.n_cells // 4)


def max_iterations_for(ws: Workplace) -> int:
    """Default ``max_iterations`` of a plan on ``ws``: 1,000,000, or 100 per cell on workplaces
    of more than 10,000 cells, at most half of ``DEFAULT_MAX_POINTS`` (the path's memory limit,
    which must also hold the last section)."""
    _check_ws(ws)
    return min(max(BASE_MAX_ITERATIONS, 100 * ws.n_cells), DEFAULT_MAX_POINTS // 2)


def auto_threshold(
    ws: Workplace,
    robot: ChaoticRobot,
    starts: np.ndarray | None = None,
    horizon: int = PAPER_HORIZONS[0],
    keep: float = KEEP_FRACTION,
    *,
    threads: int | None = None,
    progress: Progress | None = None,
) -> float:
    """The coverage threshold that keeps the share ``keep`` of ``starts`` (default: the paper's
    grid) on ``ws``: the ``1 - keep`` quantile (rounded down to a value one start reaches) of the
    coverages of their mapped trajectories at ``horizon`` iterations. One candidate search with a
    single horizon; the result does not depend on ``threads``."""
    k = v.fraction("keep", keep)
    first = build_candidates(ws, robot, starts, (horizon,), 0.0, threads=threads, progress=progress)
    if len(first) == 0:
        return 0.0
    return float(np.quantile(first.coverage, 1.0 - k, method="lower"))


def auto_candidates(
    ws: Workplace,
    robot: ChaoticRobot,
    selection: str = "greedy",
    *,
    starts: np.ndarray | None = None,
    threads: int | None = None,
    progress: Progress | None = None,
) -> CandidateSet:
    """The default candidate set of ``selection`` on ``ws``.

    ``"greedy"``: :func:`greedy_candidates` (headings z and x, horizons 100 to 800, no threshold:
    the greedy planner scores every record against the path so far, so nothing depends on the
    workplace's size). ``"nearest"``: the paper's horizons (800 to 1900) with the threshold of
    :func:`auto_threshold`, which keeps the 70 % best-covering starts on any workplace (0.3975 on
    the paper's 20 × 20, 0.17 on 50 × 50, 0.019 on 200 × 200 cells). ``starts`` defaults to the
    paper's grid ``start_grid(0, 10, 0.1)``; the Map erases where a trajectory lies, so the raw
    grid does not depend on the workplace.
    """
    return named_candidates(
        "auto", ws, robot, selection, starts=starts, threads=threads, progress=progress
    )


def named_candidates(
    name: str,
    ws: Workplace,
    robot: ChaoticRobot,
    selection: str = "greedy",
    *,
    starts: np.ndarray | None = None,
    horizons: Iterable[int] | None = None,
    threshold: float | None = None,
    headings: Iterable[str] | None = None,
    threads: int | None = None,
    progress: Progress | None = None,
) -> CandidateSet:
    """A candidate set by name, with any of its search parameters replaced.

    ``"auto"``: :func:`auto_candidates` for ``selection``; ``"paper"``: Algorithm 1 as published
    (horizons 800 to 1900, threshold 0.40, the robot's heading); ``"greedy"``: the set of
    :func:`greedy_candidates` (headings z and x, horizons 100 to 800, threshold 0). ``starts``
    defaults to the paper's grid; ``horizons``, ``threshold`` and ``headings`` replace the named
    set's (for ``"auto"`` with ``"nearest"``, the threshold stays the workplace's unless given,
    taken at the first of the horizons).
    """
    n = v.choice("candidates", name, CANDIDATE_SET_NAMES)
    sel = v.choice("selection", selection, ("nearest", "greedy"))
    if n == "auto":
        n = "greedy" if sel == "greedy" else "auto-nearest"
    if n == "greedy":
        hs: tuple[int, ...] = GREEDY_HORIZONS
        thr: float | None = 0.0
        heads: Iterable[str] | None = GREEDY_HEADINGS
    else:
        hs, thr, heads = PAPER_HORIZONS, PAPER_THRESHOLD if n == "paper" else None, None
    hs = hs if horizons is None else tuple(horizons)
    heads = heads if headings is None else tuple(headings)
    if threshold is not None:
        thr = threshold
    if thr is None:
        if not hs:
            raise v.ParameterError("invalid horizons = (): expected at least one horizon")
        thr = auto_threshold(ws, robot, starts, hs[0], threads=threads, progress=progress)
    return build_candidates(
        ws, robot, starts, hs, thr, threads=threads, progress=progress, headings=heads
    )


def _check_ws(ws: Workplace) -> None:
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
