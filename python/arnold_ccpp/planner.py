"""The complete-coverage planner (paper §6): link contracted candidate trajectories into one path."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import _arnold
from . import _validate as v
from ._version import __version__
from .candidates import (
    CandidateSet,
    Progress,
    _same_but_heading,
    greedy_candidates,
)
from .defaults import auto_candidates, max_iterations_for, max_sections_for
from .errors import EmptyCandidatesError
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace

SelectionName = Literal["nearest", "greedy"]
ScoringName = Literal["length", "iterations", "mixed"]


@dataclass(frozen=True)
class Section:
    """One contracted trajectory of a plan. Field names are the keys of its JSON report."""

    candidate: int
    """Index of the candidate record used."""
    raw_start: tuple[float, float]
    """The candidate's raw start."""
    n: int
    """Its iterations."""
    mapped_start: tuple[float, float]
    """Its start after the Map, before the contraction."""
    onto: tuple[float, float]
    """The point it was contracted onto (the previous end)."""
    factors: tuple[float, float]
    """Contraction factors ``(kx, ky)`` in [0, 1]."""
    first_index: int
    """Row of ``Plan.path`` where the section starts (its join point)."""
    coverage_after: float
    """Coverage of the whole path after this section."""
    heading: str
    """The heading the candidate was scored and regenerated with."""
    used: int
    """Iterations appended: ``n``, or fewer when the greedy selection cut the section short."""

    @property
    def start(self) -> tuple[float, float]:
        """Deprecated alias of :attr:`raw_start`."""
        return self.raw_start

    @property
    def target(self) -> tuple[float, float]:
        """Deprecated alias of :attr:`onto`."""
        return self.onto

    @property
    def coverage(self) -> float:
        """Deprecated alias of :attr:`coverage_after`."""
        return self.coverage_after

    def to_json_dict(self) -> dict[str, Any]:
        """The section's JSON report: ``{field: value}`` with pairs as lists."""
        return {
            f.name: list(x) if isinstance(x, tuple) else x
            for f in dataclasses.fields(self)
            for x in (getattr(self, f.name),)
        }

    @classmethod
    def _of(cls, s: _arnold.Section) -> Section:
        return cls(**{f.name: getattr(s, f.name) for f in dataclasses.fields(cls)})


@dataclass(frozen=True)
class Plan:
    """A planned continuous path.

    ``path`` is float64 ``(iterations + 1, 2)``, read-only; ``status`` is ``"reached"`` or
    ``"not reached"`` and ``reason`` says why it stopped; ``reached_at`` is the iteration at which
    the coverage first reached ``target`` (None if never); ``parameters`` echoes everything that
    made the plan (read-only at every depth; :meth:`to_json_dict` returns a fresh copy).
    """

    path: np.ndarray
    sections: tuple[Section, ...]
    coverage: float
    iterations: int
    status: str
    reason: str
    reached_at: int | None
    path_length: float
    target: float
    parameters: Mapping[str, Any]
    transits: tuple[tuple[int, int], ...] = ()
    """On a map workplace, each transit (a shortest collision-free route to uncovered space,
    driven when no chaotic section adds a cell) as ``(first_index, steps)``: it leaves from row
    ``first_index`` of ``path`` and appends ``steps`` rows. Empty on a rectangle."""
    transit_length: float = 0.0
    """Total length of the transits (``transit_length / path_length`` is the transit share)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", v.deep_freeze(dict(self.parameters)))

    @property
    def length(self) -> float:
        """Deprecated alias of :attr:`path_length`."""
        return self.path_length

    def to_json_dict(self) -> dict[str, Any]:
        """The report: results, sections and every parameter, JSON-ready (a new dict: editing it
        leaves the plan as it was)."""
        return {
            "package": "arnold-ccpp",
            "version": __version__,
            "status": self.status,
            "reason": self.reason,
            "coverage": self.coverage,
            "target": self.target,
            "iterations": self.iterations,
            "reached_at": self.reached_at,
            "path_length": self.path_length,
            "n_points": int(self.path.shape[0]),
            "n_sections": len(self.sections),
            "sections": [s.to_json_dict() for s in self.sections],
            "transits": [list(t) for t in self.transits],
            "transit_length": self.transit_length,
            "parameters": v.thaw(self.parameters),
        }


#: The planner's defaults, as the core defines them.
_PLAN = _arnold.PlanOptions()
#: The greedy selection's defaults, as the core defines them.
_GREEDY = _arnold.GreedyOptions()
_GREEDY_NAMES = (
    "k", "min_section", "scoring", "iteration_cost", "cut", "margin", "max_section", "max_scale",
)  # fmt: skip


def greedy_options(options: Mapping[str, Any]) -> dict[str, Any]:
    """Options of the greedy selection (any of the keyword arguments of :func:`plan_coverage`
    named ``k``, ``min_section``, ``scoring``, ``iteration_cost``, ``cut``, ``margin``,
    ``max_section``, ``max_scale``),
    validated by the core with the defaults filled in; returns them normalised."""
    unknown = sorted(set(options) - set(_GREEDY_NAMES))
    if unknown:
        raise TypeError(f"unknown greedy options {unknown}: expected {sorted(_GREEDY_NAMES)}")
    return _greedy_dict(_greedy_spec(**options))


def _greedy_spec(
    k: Any = _GREEDY.k,
    min_section: Any = _GREEDY.min_section,
    scoring: Any = _GREEDY.scoring,
    iteration_cost: Any = _GREEDY.iteration_cost,
    cut: Any = _GREEDY.cut,
    margin: Any = _GREEDY.margin,
    max_section: Any = _GREEDY.max_section,
    max_scale: Any = _GREEDY.max_scale,
) -> _arnold.GreedyOptions:
    if not isinstance(scoring, str):
        raise TypeError(f"scoring must be a string, got {type(scoring).__name__}")
    return _arnold.GreedyOptions(
        v.index("k", k), v.index("min_section", min_section), scoring,
        v.number("iteration_cost", iteration_cost), v.boolean("cut", cut),
        v.number("margin", margin), v.index("max_section", max_section),
        None if max_scale is None else v.number("max_scale", max_scale),
    )  # fmt: skip


def _greedy_dict(g: _arnold.GreedyOptions) -> dict[str, Any]:
    return {name: getattr(g, name) for name in _GREEDY_NAMES}


#: The greedy selection's defaults (``k``, ``min_section``, ``scoring``, ``iteration_cost``,
#: ``cut``, ``margin``, ``max_section``, ``max_scale``), as the core defines them.
GREEDY_DEFAULTS: Mapping[str, Any] = v.deep_freeze(_greedy_dict(_GREEDY))


def _empty_set_message(c: CandidateSet) -> str:
    """Why a set is empty and only the remedy that would help."""
    if c.robot.arnold_state != "start":
        # A fixed flow state gives every start a translated copy of one path: after the Map,
        # every start covers the same cells, so no threshold separates them.
        hint = (
            f"arnold_state={c.robot.arnold_state!r} gives every start the same coverage; "
            "use arnold_state='start'"
        )
    elif c.threshold > 0:
        hint = (
            f"lower the threshold below {c.threshold:g}, or let auto_candidates(ws, robot) "
            "(CLI: --candidates auto) take it from the workplace"
        )
    else:
        hint = "give more raw starts"
    return (
        f"invalid candidates: the set is empty (none of its {c.n_starts} starts reached the "
        f"threshold {c.threshold:g} on {c.workplace.n_cells} cells); {hint}"
    )


def plan_coverage(
    ws: Workplace,
    robot: ChaoticRobot,
    start: tuple[float, float] = (10.0, 10.0),
    target: float = _PLAN.target,
    candidates: CandidateSet | None = None,
    *,
    max_sections: int | None = None,
    max_iterations: int | None = None,
    allow_reuse: bool = _PLAN.allow_reuse,
    min_factor: float = _PLAN.min_factor,
    avoid_walls: bool = _PLAN.avoid_walls,
    max_points: int = DEFAULT_MAX_POINTS,
    progress: Progress | None = None,
    selection: SelectionName = "nearest",
    k: int = _GREEDY.k,
    min_section: int = _GREEDY.min_section,
    scoring: ScoringName = _GREEDY.scoring,  # type: ignore[assignment]
    iteration_cost: float = _GREEDY.iteration_cost,
    cut: bool = _GREEDY.cut,
    margin: float = _GREEDY.margin,
    max_section: int = _GREEDY.max_section,
    max_scale: float | None = _GREEDY.max_scale,
) -> Plan:
    """Plans a continuous path from ``start`` until ``target`` coverage (paper §6).

    Each round picks an unused candidate, regenerates its trajectory with ``robot`` (and the
    record's own heading), contracts it onto the current end and appends it. Stops at the target,
    or with status ``"not reached"`` when ``max_sections`` or ``max_iterations`` are used up or no
    candidate is left.

    ``selection="nearest"`` (the paper's): the candidate whose mapped start is nearest the end
    (ties: higher coverage, then lower index), appended whole. Where the paper is silent, the
    nearest candidate is sought in tiers: first among candidates whose contracted end stays off the
    walls and whose contraction factors are both >= ``min_factor`` (default 0.5), then among those
    ending off the walls, then among all. Most mapped trajectories end on a wall (the robot drifts,
    so its end is an extreme of the Map), and a path ending on a wall can only be extended by
    collapsing that axis onto it (factor 0), so the paper's literal rule (``avoid_walls=False,
    min_factor=0``) stalls on the paper's candidate set (measured: 83.5 % after 300 sections from
    (10, 10)).

    ``selection="greedy"`` (coverage-aware): the ``k`` unused candidates nearest the end are each
    contracted onto it and scored by the new cells they cover per unit of cost; ``scoring`` is
    ``"length"`` (path length), ``"iterations"`` or ``"mixed"`` (``length + iteration_cost ·
    iterations``). With ``cut`` a section keeps only the prefix with the best score, at least
    ``min_section`` and at most ``max_section`` iterations long (a candidate is integrated and
    scored over its first ``max_section`` iterations only) and ending at least ``margin`` from
    every wall; its last point is the next end, so the path stays continuous. If none of the
    ``k`` adds a cell, the section is a transit towards the nearest uncovered cell (``k``
    doubling until one helps). A ``k`` larger than the set evaluates every unused candidate.
    ``max_scale`` bounds how much a section may stretch its raw trajectory: each axis's
    contraction factor is lowered until a unit of raw path becomes at most ``max_scale`` (still
    sending the start onto the end), so at 1 a section is the robot's own trajectory, never
    stretched by the Map. ``None`` (default): 1 on a map workplace, no limit on a rectangle (the
    paper's method); docs/planning-on-maps.md#scale has the measurements.

    On a map workplace (:mod:`arnold_ccpp.maps`) the plan avoids obstacles: every section ends
    before its first segment that comes within ``robot_radius`` of an occupied or unknown pixel or
    the map's edge (the greedy scores each candidate only up to there), coverage counts the free
    cells reachable from ``start``, and when a section adds no cell (the greedy: none of the ``k``
    adds one) the greedy first tries an *approach*: the one of the same ``k`` whose allowed cut
    comes nearest (in cell steps through the reachable cells) to an uncovered cell, appended as
    a section if it ends nearer than the current end (``k`` is not doubled on a map). Failing
    that (and after the nearest rule's section that adds no cell) a *transit* follows: the
    shortest route through the clear pixels to the nearest uncovered reachable cell,
    straightened wherever a straight segment is clear (``Plan.transits``,
    ``Plan.transit_length``). Each approach ends strictly nearer to uncovered space and every
    transit covers a new cell, so a plan always ends. ``max_scale`` must let a section of
    ``max_section`` iterations span a cell (``max_scale · speed · step · max_section >= cell``),
    else ``ParameterError``.

    ``candidates`` defaults to :func:`~arnold_ccpp.defaults.auto_candidates` for the selection
    (on a map workplace, :func:`greedy_candidates` for both selections):
    for ``"greedy"`` the set of :func:`greedy_candidates` (headings z and x, short horizons), for
    ``"nearest"`` the paper's horizons with a threshold taken from the workplace (the paper's own
    set is ``build_candidates(ws, robot)``). ``max_sections`` and ``max_iterations`` default to
    :func:`~arnold_ccpp.defaults.max_sections_for` and ``max_iterations_for`` (1,000 and
    1,000,000 up to 4,000 and 10,000 cells, more on larger workplaces). A given set must have
    been built on ``ws`` with ``robot`` (up to the heading, for a set that mixes headings). The plan is refused (``LimitError``) if ``max_iterations`` plus the longest
    candidate exceeds ``max_points``.

    Values are checked by the core before any work (``ParameterError`` naming the parameter);
    wrong types raise ``TypeError``.
    """
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    s = v.point("start", start)
    if max_sections is None:
        max_sections = max_sections_for(ws)
    if max_iterations is None:
        max_iterations = max_iterations_for(ws)
        if isinstance(max_points, int) and not isinstance(max_points, bool) and max_points > 1:
            max_iterations = min(max_iterations, max_points // 2)
    options = _arnold.PlanOptions(
        v.number("target", target), v.index("max_sections", max_sections),
        v.index("max_iterations", max_iterations), v.boolean("allow_reuse", allow_reuse),
        v.number("min_factor", min_factor), v.boolean("avoid_walls", avoid_walls),
        v.index("max_points", max_points),
    )  # fmt: skip
    sel = v.choice("selection", selection, ("nearest", "greedy"))
    greedy = _greedy_spec(
        k, min_section, scoring, iteration_cost, cut, margin, max_section, max_scale
    )
    if candidates is None:
        # On a map the nearest rule takes the greedy's set (short horizons, two headings), whose
        # records fit between obstacles (tested on every test map).
        on_map = sel == "nearest" and ws._obstacle_map() is not None
        candidates = greedy_candidates(ws, robot) if on_map else auto_candidates(ws, robot, sel)
    elif not isinstance(candidates, CandidateSet):
        raise TypeError(
            f"candidates must be an arnold_ccpp.CandidateSet, got {type(candidates).__name__}"
        )
    mixed = len(candidates.heading_set) > 1
    same_robot = _same_but_heading(candidates.robot, robot) if mixed else candidates.robot == robot
    if not same_robot or candidates.workplace != ws:
        raise v.ParameterError(
            "invalid candidates: built with a different robot or workplace; the planner "
            "regenerates each trajectory with the robot given, so they must match"
        )
    c = candidates
    if len(c) == 0:
        raise EmptyCandidatesError(_empty_set_message(c))
    p = _arnold.plan(
        ws._spec, robot._spec, ws._planning_point(s), c.records, options,
        greedy if sel == "greedy" else None, progress, ws._obstacle_map(),
    )  # fmt: skip
    plan = Plan(
        path=p.path,
        sections=tuple(Section._of(x) for x in p.sections),
        coverage=p.coverage,
        iterations=p.iterations,
        status="reached" if p.reason == "target reached" else "not reached",
        reason=p.reason,
        reached_at=p.reached_at,
        path_length=p.path_length,
        transits=tuple((int(a), int(b)) for a, b in p.transits),
        transit_length=p.transit_length,
        target=options.target,
        parameters={
            "workplace": ws.params(),
            "robot": robot.params(),
            "start": list(s),
            "target": options.target,
            "selection": sel,
            **({"greedy": _greedy_dict(greedy)} if sel == "greedy" else {}),
            "max_sections": options.max_sections,
            "max_iterations": options.max_iterations,
            "allow_reuse": options.allow_reuse,
            "min_factor": options.min_factor,
            "avoid_walls": options.avoid_walls,
            "candidates": c.params(),
        },
    )
    return ws._planned(plan)  # a map workplace: map frame, coverage of the reachable free cells
