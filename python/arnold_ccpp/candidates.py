"""Candidate sets (paper Algorithm 1): raw starts whose mapped trajectories cover well."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _arnold
from . import _validate as v
from .robot import ChaoticRobot
from .workplace import Workplace

#: The paper's horizons: 800 to 1900 step 100.
PAPER_HORIZONS = tuple(range(800, 2000, 100))
#: The paper's threshold on the first horizon's coverage.
PAPER_THRESHOLD = 0.40
#: Most raw starts one search takes unless ``max_starts`` is raised.
DEFAULT_MAX_STARTS = 10_000_000
#: Most (start, horizon) records one search may return unless ``max_records`` is raised
#: (56 bytes each: 20 M records are 1.1 GB).
DEFAULT_MAX_RECORDS = 20_000_000
#: Longest horizon accepted.
MAX_HORIZON = 100_000_000

Progress = Callable[[int, int], object]


def start_grid(
    lo: float = 0.0, hi: float = 10.0, step: float = 0.1, *, max_starts: int = DEFAULT_MAX_STARTS
) -> np.ndarray:
    """A square grid of raw starts ``lo..hi`` (inclusive) on both axes, x outer, y inner.

    The paper's grid is ``start_grid(0, 10, 0.1)``: 101 × 101 = 10,201 starts. The size is checked
    against ``max_starts`` before anything is allocated.
    """
    lo = v.real("lo", lo)
    hi = v.real("hi", hi)
    step = v.real("step", step, positive=True)
    if hi < lo:
        raise v.ParameterError(f"invalid hi = {hi}: expected hi >= lo = {lo}")
    per_axis = int(np.floor((hi - lo) / step + 1e-9)) + 1
    v.integer("start grid size", per_axis * per_axis, minimum=1, maximum=max_starts)
    axis = lo + step * np.arange(per_axis, dtype=np.float64)
    xs, ys = np.meshgrid(axis, axis, indexing="ij")
    return np.column_stack([xs.ravel(), ys.ravel()])


@dataclass(frozen=True)
class CandidateSet:
    """The records of Algorithm 1, one per (raw start, horizon), in start order then horizon order.

    Attributes
    ----------
    starts : (k, 2) float64 — raw starts given to the robot.
    horizons : (k,) int64 — iterations of each record's trajectory.
    mapped_starts, mapped_ends : (k, 2) float64 — first and last point after the Map.
    coverage : (k,) float64 — coverage of the record's own mapped trajectory.
    robot, workplace : what the set was built with (the planner regenerates trajectories with them).
    threshold, search_horizons, n_starts : the search parameters.
    """

    starts: np.ndarray
    horizons: np.ndarray
    mapped_starts: np.ndarray
    mapped_ends: np.ndarray
    coverage: np.ndarray
    robot: ChaoticRobot
    workplace: Workplace
    threshold: float
    search_horizons: tuple[int, ...]
    n_starts: int

    def __len__(self) -> int:
        return int(self.horizons.shape[0])

    @property
    def n_selected(self) -> int:
        """Raw starts that passed the threshold."""
        return len(self) // len(self.search_horizons)

    def params(self) -> dict[str, Any]:
        return {
            "n_starts": self.n_starts,
            "horizons": list(self.search_horizons),
            "threshold": self.threshold,
            "records": len(self),
            "selected_starts": self.n_selected,
        }


def build_candidates(
    robot: ChaoticRobot,
    ws: Workplace,
    starts: Any = None,
    horizons: Iterable[int] = PAPER_HORIZONS,
    threshold: float = PAPER_THRESHOLD,
    *,
    threads: int | None = None,
    progress: Progress | None = None,
    max_starts: int = DEFAULT_MAX_STARTS,
    max_records: int = DEFAULT_MAX_RECORDS,
) -> CandidateSet:
    """Algorithm 1: integrate each raw start once to the largest horizon, Map its first
    ``horizons[0] + 1`` points and, if their coverage reaches ``threshold``, record every horizon
    with its own Map and coverage.

    Parameters
    ----------
    robot, ws : the robot and the workplace.
    starts : (k, 2) array or None
        Raw starts; ``None`` is the paper's grid ``start_grid(0, 10, 0.1)``.
    horizons : strictly increasing integers >= 1 (default 800..1900 step 100).
    threshold : coverage in [0, 1] the first horizon must reach (default 0.40).
    threads : rayon threads (None: all cores). The output does not depend on it.
    progress : callable ``progress(done_starts, total_starts)``, called about every 0.1 s.
    max_starts, max_records : limits checked before any work (raise them explicitly).

    Raises
    ------
    ParameterError, LimitError, TypeError, KeyboardInterrupt (Ctrl-C stops the search).
    """
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if starts is None:
        pts = start_grid(max_starts=max_starts)
    else:
        pts = v.points("starts", starts)
        v.integer("len(starts)", len(pts), maximum=v.integer("max_starts", max_starts, minimum=1))
    if isinstance(horizons, str | bytes):
        raise TypeError("horizons must be an iterable of integers")
    hs = tuple(v.integer("horizons[]", h, minimum=1, maximum=MAX_HORIZON) for h in horizons)
    thr = v.fraction("threshold", threshold)
    v.integer(
        "records (starts x horizons)",
        len(pts) * len(hs),
        maximum=v.integer("max_records", max_records, minimum=1),
    )
    if threads is not None:
        threads = v.integer("threads", threads, minimum=1, maximum=1024)
    d = _arnold.build_candidates(robot._spec, ws._spec, pts, list(hs), thr, threads, progress)
    return CandidateSet(
        starts=v.frozen_array(d["starts"]),
        horizons=v.frozen_array(d["horizons"]),
        mapped_starts=v.frozen_array(d["mapped_starts"]),
        mapped_ends=v.frozen_array(d["mapped_ends"]),
        coverage=v.frozen_array(d["coverage"]),
        robot=robot,
        workplace=ws,
        threshold=thr,
        search_horizons=hs,
        n_starts=len(pts),
    )
