"""Candidate sets (paper Algorithm 1): raw starts whose mapped trajectories cover well."""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from . import _arnold
from . import _validate as v
from .robot import ChaoticRobot, Heading
from .workplace import Workplace

#: The paper's horizons: 800 to 1900 step 100 (as the core defines them).
PAPER_HORIZONS: tuple[int, ...] = tuple(_arnold.CandidateSet.PAPER_HORIZONS)
#: The paper's threshold on the first horizon's coverage, 0.40 (as the core defines it).
PAPER_THRESHOLD: float = _arnold.CandidateSet.PAPER_THRESHOLD
#: Horizons of :func:`greedy_candidates`: 100 to 800 step 100. Short horizons are Mapped with a
#: larger stretch, so they cover more cells per iteration; the greedy planner cuts sections anyway.
GREEDY_HORIZONS = tuple(range(100, 900, 100))
#: Headings of :func:`greedy_candidates` (the paper's future work 3: z and x together).
GREEDY_HEADINGS = ("z", "x")
#: Most raw starts one search takes unless ``max_starts`` is raised.
DEFAULT_MAX_STARTS = 10_000_000
#: Most (start, horizon) records one search may return unless ``max_records`` is raised
#: (104 bytes each: 20 M records are 2.1 GB), as the core defines it; a hand-made set is held to it.
DEFAULT_MAX_RECORDS: int = _arnold.CandidateSet.DEFAULT_MAX_RECORDS
#: Default budget of a search's working memory in bytes (2 GiB; ``max_memory`` raises it): per
#: thread, the positions of one trajectory (16 bytes per step) or, in fast mode, of a block of
#: 16 (at most 64 MiB), and a coverage grid.
DEFAULT_MAX_MEMORY = 2 << 30

Progress = Callable[[int, int], object]


def _range_len(r: range) -> int:
    """``len(r)``, also beyond ``sys.maxsize`` (where ``len`` raises OverflowError)."""
    try:
        return len(r)
    except OverflowError:
        return max(0, (r.stop - r.start + r.step - (1 if r.step > 0 else -1)) // r.step)


def start_grid(
    lo: float = 0.0,
    hi: float = 10.0,
    spacing: float = 0.1,
    *,
    max_starts: int = DEFAULT_MAX_STARTS,
    step: float | None = None,
) -> np.ndarray:
    """A square grid of raw starts ``lo..hi`` (inclusive) on both axes, ``spacing`` apart, x outer,
    y inner: float64 ``(m * m, 2)``.

    The paper's grid is ``start_grid(0, 10, 0.1)``: 101 × 101 = 10,201 starts. The size is checked
    against ``max_starts`` before anything is allocated. ``step`` is a deprecated alias of
    ``spacing`` (``step`` elsewhere is the robot's integration step).
    """
    if step is not None:
        v.deprecated("start_grid(step=...)", "spacing=")
        spacing = step
    lo = v.real("lo", lo)
    hi = v.real("hi", hi)
    step = v.real("spacing", spacing, positive=True)
    if hi < lo:
        raise v.ParameterError(f"invalid hi = {hi}: expected hi >= lo = {lo}")
    limit = v.integer("max_starts", max_starts, minimum=1)
    # In floating point first: (hi - lo) / step may overflow to inf, where int() would raise.
    q = (hi - lo) / step
    per_axis_f = math.floor(q + 1e-9) + 1.0 if q < 1e300 else math.inf
    if not per_axis_f * per_axis_f <= limit:
        raise v.LimitError(
            f"start grid size = {per_axis_f * per_axis_f:.6g} (((hi - lo) / step + 1) squared, "
            f"hi = {hi}, lo = {lo}, step = {step}) exceeds the limit of {limit}; raise "
            "max_starts explicitly if intended"
        )
    per_axis = int(per_axis_f)
    axis = lo + step * np.arange(per_axis, dtype=np.float64)
    xs, ys = np.meshgrid(axis, axis, indexing="ij")
    return np.column_stack([xs.ravel(), ys.ravel()])


@dataclass(frozen=True)
class CandidateSet:
    """The records of Algorithm 1, one per (raw start, horizon), in start order then horizon order.

    The records are owned and validated by the core (``records``, what the planner reads); the
    array attributes are read-only copies of them, so editing a copy cannot change a plan. A set
    made by hand (``CandidateSet(starts=..., ...)`` or ``dataclasses.replace``) is validated the
    same way: raw starts finite, horizons ``1..=10**8``, mapped points in the workplace, coverage
    in [0, 1], one heading per record; a bad record raises ``ParameterError`` (``LimitError`` for
    a horizon over the limit) naming it.

    Attributes
    ----------
    starts : (k, 2) float64 — raw starts given to the robot.
    horizons : (k,) int64 — iterations of each record's trajectory.
    mapped_starts, mapped_ends : (k, 2) float64 — first and last point after the Map.
    coverage : (k,) float64 — coverage of the record's own mapped trajectory.
    robot, workplace : what the set was built with (the planner regenerates trajectories with them).
    threshold, search_horizons, n_starts : the search parameters.
    headings : (k,) str — the heading each record was scored with; the planner regenerates each
        record with ``robot`` but this heading, so one set may mix headings (see
        :func:`concat_candidates`). Defaults to ``robot.heading`` for every record.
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
    headings: np.ndarray | None = None
    records: _arnold.CandidateSet = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.robot, ChaoticRobot):
            raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {self.robot!r}")
        if not isinstance(self.workplace, Workplace):
            raise TypeError(f"workplace must be an arnold_ccpp.Workplace, got {self.workplace!r}")
        if self.headings is None:
            letters = self.robot.heading * int(np.shape(self.horizons)[0])
        else:
            heads = np.asarray(self.headings)
            if heads.dtype.kind != "U" or heads.ndim != 1:
                raise TypeError(
                    f"headings must be a 1-D array of 'x', 'y', 'z', got {heads.dtype} {heads.shape}"
                )
            letters = "".join(h if len(h) == 1 else "?" for h in heads.tolist())
        records = _arnold.CandidateSet(
            self.workplace._spec,
            v.float_array("starts", self.starts, "(k, 2)"),
            v.int_array("horizons", self.horizons, "(k,)"),
            v.float_array("mapped_starts", self.mapped_starts, "(k, 2)"),
            v.float_array("mapped_ends", self.mapped_ends, "(k, 2)"),
            v.float_array("coverage", self.coverage, "(k,)"),
            letters,
        )
        self._adopt(records)

    def __getstate__(self) -> dict[str, Any]:
        return {k: x for k, x in self.__dict__.items() if k != "records"}

    def __setstate__(self, state: dict[str, Any]) -> None:
        # Unpickled records are validated by the core again, like a hand-made set.
        self.__dict__.update(state)
        self.__post_init__()

    def _adopt(self, records: _arnold.CandidateSet) -> None:
        """Takes the core's records as the set's truth; the arrays become read-only copies."""
        object.__setattr__(self, "records", records)
        for name in ("starts", "horizons", "mapped_starts", "mapped_ends", "coverage"):
            object.__setattr__(self, name, getattr(records, name))
        heads = np.array(list(records.headings), dtype="<U1").reshape(len(records))
        object.__setattr__(self, "headings", v.frozen_array(heads))
        object.__setattr__(self, "search_horizons", tuple(int(h) for h in self.search_horizons))

    @classmethod
    def _of(
        cls,
        records: _arnold.CandidateSet,
        robot: ChaoticRobot,
        ws: Workplace,
        threshold: float,
        search_horizons: tuple[int, ...],
        n_starts: int,
    ) -> CandidateSet:
        """A set around records the core built (no second validation)."""
        self = object.__new__(cls)
        for name, x in (("robot", robot), ("workplace", ws), ("threshold", threshold),
                        ("search_horizons", search_horizons), ("n_starts", n_starts)):  # fmt: skip
            object.__setattr__(self, name, x)
        self._adopt(records)
        return self

    def __len__(self) -> int:
        return len(self.records)

    def __eq__(self, other: object) -> bool:
        # Records compare bit for bit (arrays by value), with what the set was built with.
        if type(other) is not type(self):
            return NotImplemented
        same = (self.robot, self.workplace, self.threshold, self.search_horizons, self.n_starts)
        if same != (other.robot, other.workplace, other.threshold, other.search_horizons,
                    other.n_starts):  # fmt: skip
            return False
        return all(
            np.array_equal(getattr(self, n), getattr(other, n))
            for n in ("starts", "horizons", "mapped_starts", "mapped_ends", "coverage", "headings")
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        # one line: the arrays are thousands of records
        hs = self.search_horizons
        span = f"{hs[0]}..{hs[-1]}" if hs else "none"
        return (
            f"CandidateSet({len(self)} records from {self.n_selected} of {self.n_starts} starts, "
            f"horizons {span}, threshold {self.threshold:g}, headings "
            f"{','.join(self.heading_set) or self.robot.heading}, workplace {self.workplace.width:g} x "
            f"{self.workplace.height:g} (cell {self.workplace.cell:g}))"
        )

    def _heads(self) -> np.ndarray:
        assert self.headings is not None  # filled in by __post_init__
        return self.headings

    @property
    def heading_set(self) -> tuple[str, ...]:
        """The distinct headings of the records, sorted."""
        return tuple(sorted(set(self.records.headings)))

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
            "headings": list(self.heading_set),
        }


def _same_but_heading(a: ChaoticRobot, b: ChaoticRobot) -> bool:
    return dataclasses.replace(a, heading=b.heading) == b


def concat_candidates(*sets: CandidateSet) -> CandidateSet:
    """One candidate set from several built on the same workplace with the same search parameters
    by robots that differ at most in their heading (the paper's future work 3: mixing headings x
    and z). Records keep their order and their heading; ``robot`` is the first set's, and the
    planner regenerates each record with its own heading. ``n_starts`` adds up.
    """
    if not sets:
        raise v.ParameterError("invalid sets: expected at least one CandidateSet")
    for c in sets:
        if not isinstance(c, CandidateSet):
            raise TypeError(f"sets must be arnold_ccpp.CandidateSet, got {type(c).__name__}")
    first = sets[0]
    for c in sets[1:]:
        if c.workplace != first.workplace:
            raise v.ParameterError("invalid sets: built on different workplaces")
        if not _same_but_heading(c.robot, first.robot):
            raise v.ParameterError(
                "invalid sets: built with robots that differ in more than the heading"
            )
        if c.search_horizons != first.search_horizons or c.threshold != first.threshold:
            raise v.ParameterError("invalid sets: built with different horizons or thresholds")

    # The core's records are joined as they are (validated already, and keeping the raw bounds
    # that let the greedy planner integrate only what it scores).
    records = _arnold.CandidateSet.concat([c.records for c in sets])
    return CandidateSet._of(
        records, first.robot, first.workplace, first.threshold, first.search_horizons,
        sum(c.n_starts for c in sets),
    )  # fmt: skip


def ws_robot(ws: Any, robot: Any) -> tuple[Workplace, ChaoticRobot]:
    """The ``(ws, robot)`` pair of a call, accepting the former order ``(robot, ws)`` too (the
    two types cannot be confused, so the swap is unambiguous); TypeError for anything else."""
    if isinstance(ws, ChaoticRobot) and isinstance(robot, Workplace):
        v.deprecated("the argument order (robot, ws)", "(ws, robot)", stacklevel=4)
        ws, robot = robot, ws
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    return ws, robot


def build_candidates(
    ws: Workplace,
    robot: ChaoticRobot,
    starts: Any = None,
    horizons: Iterable[int] = PAPER_HORIZONS,
    threshold: float = PAPER_THRESHOLD,
    *,
    threads: int | None = None,
    progress: Progress | None = None,
    headings: Iterable[str] | None = None,
    **limits: int,
) -> CandidateSet:
    """Algorithm 1: integrate each raw start once to the largest horizon, Map its first
    ``horizons[0] + 1`` points and, if their coverage reaches ``threshold``, record every horizon
    with its own Map and coverage.

    Parameters
    ----------
    ws, robot : the workplace and the robot (the former order ``(robot, ws)`` still works, with a
        DeprecationWarning).
    starts : (k, 2) array or None
        Raw starts; ``None`` is the paper's grid ``start_grid(0, 10, 0.1)``.
    horizons : strictly increasing integers in ``1..=10**8`` (default 800..1900 step 100).
    threshold : coverage in [0, 1] the first horizon must reach (default 0.40).
    threads : rayon threads (None: all cores). The output does not depend on it.
    progress : callable ``progress(done_starts, total_starts)``, called about every 0.1 s.
    limits : ``max_starts`` (default :data:`DEFAULT_MAX_STARTS`) and ``max_records`` (default
        :data:`DEFAULT_MAX_RECORDS`), checked
        before any work (raise them explicitly), and ``max_memory``, the budget of the working
        memory in bytes (default 2 GiB), checked before any work.
    headings : iterable of "x", "y", "z", or None
        Build one set per heading (``robot`` with that heading) and concatenate them
        (:func:`concat_candidates`); ``None`` is ``robot.heading`` alone.

    Raises
    ------
    ParameterError, LimitError, TypeError, KeyboardInterrupt (Ctrl-C stops the search).
    """
    ws, robot = ws_robot(ws, robot)
    unknown = sorted(set(limits) - {"max_starts", "max_records", "max_memory"})
    if unknown:
        raise TypeError(
            f"build_candidates() got unknown keywords {unknown}; the limits are max_starts, "
            "max_records and max_memory"
        )
    max_starts = limits.get("max_starts", DEFAULT_MAX_STARTS)
    max_records = limits.get("max_records", DEFAULT_MAX_RECORDS)
    max_memory = limits.get("max_memory", DEFAULT_MAX_MEMORY)
    if starts is None:
        pts = start_grid(max_starts=max_starts)
    else:
        pts = v.points("starts", starts)
    if isinstance(horizons, str | bytes):
        raise TypeError("horizons must be an iterable of integers")
    if not isinstance(horizons, Iterable):
        raise TypeError(f"horizons must be an iterable of integers, got {type(horizons).__name__}")
    rec_limit = v.integer("max_records", max_records, minimum=1)
    mem = v.integer("max_memory", max_memory, minimum=1)

    # The records limit bounds the horizons, so they are never materialised past it: a range is
    # counted arithmetically, any other iterable read at most one item past the bound.
    most = rec_limit // len(pts)
    count = _range_len(horizons) if isinstance(horizons, range) else None
    taken = [] if count is not None and count > most else list(itertools.islice(horizons, most + 1))
    if len(taken) > most or (count is not None and count > most):
        given = f"{count:,}" if count is not None else f"more than {most:,}"
        raise v.LimitError(
            f"records (starts x horizons) = {len(pts):,} x {given} exceeds the limit of "
            f"{rec_limit:,}; raise max_records explicitly if intended"
        )
    hs = tuple(v.index("horizons[]", h) for h in taken)
    thr = v.number("threshold", threshold)
    if threads is not None:
        threads = v.integer("threads", threads, minimum=1, maximum=1024)
    if headings is not None:
        if isinstance(headings, str | bytes):
            raise TypeError("headings must be an iterable of 'x', 'y', 'z', e.g. ('z', 'x')")
        heads = tuple(cast(Heading, v.choice("headings[]", h, ("x", "y", "z"))) for h in headings)
        if not heads:
            raise v.ParameterError("invalid headings = (): expected at least one heading")
        if len(set(heads)) != len(heads):
            raise v.ParameterError(f"invalid headings = {heads}: expected distinct headings")
        return concat_candidates(
            *(
                build_candidates(
                    ws,
                    dataclasses.replace(robot, heading=h),
                    pts,
                    hs,
                    thr,
                    threads=threads,
                    progress=progress,
                    max_starts=max_starts,
                    max_records=max_records,
                    max_memory=mem,
                )  # fmt: skip
                for h in heads
            )
        )
    records = _arnold.build_candidates(
        robot._spec, ws._spec, pts, list(hs), thr, threads, progress,
        v.index("max_starts", max_starts), v.index("max_records", max_records), mem,
    )  # fmt: skip
    return CandidateSet._of(records, robot, ws, thr, hs, len(pts))


def greedy_candidates(
    ws: Workplace,
    robot: ChaoticRobot,
    starts: Any = None,
    *,
    headings: Iterable[str] = GREEDY_HEADINGS,
    horizons: Iterable[int] = GREEDY_HORIZONS,
    threshold: float = 0.0,
    threads: int | None = None,
    progress: Progress | None = None,
    max_starts: int = DEFAULT_MAX_STARTS,
) -> CandidateSet:
    """The default candidate set of the greedy planner: the paper's start grid
    (``start_grid(0, 10, 0.1)``, or ``starts``) searched with headings z and x, horizons 100 to 800
    and no threshold (the greedy planner scores every record against the path so far). Denser
    grids, such as ``start_grid(0, 10, 0.0316)`` (100,489 starts), work the same way. Arguments
    as in :func:`build_candidates` (the former order ``(robot, ws)`` still works).
    """
    ws, robot = ws_robot(ws, robot)
    return build_candidates(
        ws, robot, starts, horizons, threshold, threads=threads, progress=progress,
        max_starts=max_starts, headings=headings,
    )  # fmt: skip
