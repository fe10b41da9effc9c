"""The complete-coverage planner (paper §6): link contracted candidate trajectories into one path."""

from __future__ import annotations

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
)
from .defaults import auto_candidates, max_iterations_for, max_sections_for
from .errors import EmptyCandidatesError
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace

SelectionName = Literal["nearest", "greedy"]
ScoringName = Literal["length", "iterations", "mixed"]


@dataclass(frozen=True)
class Section:
    """One contracted trajectory of a plan."""

    candidate: int
    """Index of the candidate record used."""
    start: tuple[float, float]
    """The candidate's raw start."""
    n: int
    """Its iterations."""
    mapped_start: tuple[float, float]
    """Its start after the Map, before the contraction."""
    target: tuple[float, float]
    """The point it was contracted onto (the previous end)."""
    factors: tuple[float, float]
    """Contraction factors ``(kx, ky)`` in [0, 1]."""
    first_index: int
    """Row of ``Plan.path`` where the section starts (its join point)."""
    coverage: float
    """Coverage of the whole path after this section."""
    heading: str
    """The heading the candidate was scored and regenerated with."""
    used: int
    """Iterations appended: ``n``, or fewer when the greedy selection cut the section short."""


@dataclass(frozen=True)
class Plan:
    """A planned continuous path.

    ``path`` is float64 ``(iterations + 1, 2)``; ``status`` is ``"reached"`` or ``"not reached"``
    and ``reason`` says why it stopped; ``reached_at`` is the iteration at which the coverage first
    reached ``target`` (None if never); ``parameters`` echoes everything that made the plan.
    """

    path: np.ndarray
    sections: tuple[Section, ...]
    coverage: float
    iterations: int
    status: str
    reason: str
    reached_at: int | None
    length: float
    target: float
    parameters: dict[str, Any]

    def to_json_dict(self) -> dict[str, Any]:
        """The report: results, sections and every parameter, JSON-ready."""
        return {
            "package": "arnold-ccpp",
            "version": __version__,
            "status": self.status,
            "reason": self.reason,
            "coverage": self.coverage,
            "target": self.target,
            "iterations": self.iterations,
            "reached_at": self.reached_at,
            "path_length": self.length,
            "n_points": int(self.path.shape[0]),
            "n_sections": len(self.sections),
            "sections": [
                {
                    "candidate": s.candidate,
                    "raw_start": list(s.start),
                    "n": s.n,
                    "heading": s.heading,
                    "used": s.used,
                    "mapped_start": list(s.mapped_start),
                    "target": list(s.target),
                    "factors": list(s.factors),
                    "first_index": s.first_index,
                    "coverage_after": s.coverage,
                }
                for s in self.sections
            ],
            "parameters": self.parameters,
        }


_GREEDY_CHECKS: dict[str, Any] = {
    "k": lambda x: v.integer("k", x, minimum=1),
    "min_section": lambda x: v.integer("min_section", x, minimum=1),
    "scoring": lambda x: v.choice("scoring", x, ("length", "iterations", "mixed")),
    "iteration_cost": lambda x: v.real("iteration_cost", x, minimum=0.0),
    "cut": lambda x: v.boolean("cut", x),
    "margin": lambda x: v.real("margin", x, minimum=0.0),
}


def greedy_options(options: dict[str, Any]) -> dict[str, Any]:
    """Validates options of the greedy selection (any of the keyword arguments of
    :func:`plan_coverage` named ``k``, ``min_section``, ``scoring``, ``iteration_cost``, ``cut``,
    ``margin``); returns them normalised."""
    unknown = sorted(set(options) - _GREEDY_CHECKS.keys())
    if unknown:
        raise TypeError(f"unknown greedy options {unknown}: expected {sorted(_GREEDY_CHECKS)}")
    return {name: _GREEDY_CHECKS[name](x) for name, x in options.items()}


def _empty_set_message(c: CandidateSet) -> str:
    """Why a set is empty and only the remedies that would help."""
    hints = []
    if c.robot.arnold_state != "start":
        # A fixed flow state gives every start a translated copy of one path: after the Map,
        # every start covers the same cells, so no threshold separates them.
        hints.append(
            f"arnold_state={c.robot.arnold_state!r} gives every start the same coverage; "
            "use arnold_state='start'"
        )
    elif c.threshold > 0:
        hints.append(
            f"lower the threshold below {c.threshold:g}, or let auto_candidates(ws, robot) "
            "(CLI: --candidates auto) take it from the workplace"
        )
    else:
        hints.append("give more raw starts")
    return (
        f"invalid candidates: the set is empty (none of its {c.n_starts} starts reached the "
        f"threshold {c.threshold:g} on {c.workplace.n_cells} cells); " + "; ".join(hints)
    )


def plan_coverage(
    ws: Workplace,
    robot: ChaoticRobot,
    start: tuple[float, float] = (10.0, 10.0),
    target: float = 0.90,
    candidates: CandidateSet | None = None,
    *,
    max_sections: int | None = None,
    max_iterations: int | None = None,
    allow_reuse: bool = False,
    min_factor: float = 0.5,
    avoid_walls: bool = True,
    max_points: int = DEFAULT_MAX_POINTS,
    progress: Progress | None = None,
    selection: SelectionName = "nearest",
    k: int = 400,
    min_section: int = 10,
    scoring: ScoringName = "mixed",
    iteration_cost: float = 0.05,
    cut: bool = True,
    margin: float = 0.5,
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
    ``min_section`` iterations long and ending at least ``margin`` from every wall; its last point
    is the next end, so the path stays continuous. If none of the ``k`` adds a cell, the section
    is a transit towards the nearest uncovered cell (``k`` doubling until one helps).

    ``candidates`` defaults to :func:`~arnold_ccpp.defaults.auto_candidates` for the selection:
    for ``"greedy"`` the set of :func:`greedy_candidates` (headings z and x, short horizons), for
    ``"nearest"`` the paper's horizons with a threshold taken from the workplace (the paper's own
    set is ``build_candidates(robot, ws)``). ``max_sections`` and ``max_iterations`` default to
    :func:`~arnold_ccpp.defaults.max_sections_for` and ``max_iterations_for`` (1,000 and
    1,000,000 up to 4,000 and 10,000 cells, more on larger workplaces). A given set must have
    been built on ``ws`` with ``robot`` (up to the heading, for a set that mixes headings).
    """
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    s = ws.check_inside("start", start)
    tgt = v.fraction("target", target)
    ms = v.integer(
        "max_sections", max_sections_for(ws) if max_sections is None else max_sections, minimum=1
    )
    # A plan overshoots max_iterations by at most one section, so this bounds the path's memory.
    mp = v.integer("max_points", max_points, minimum=2)
    if max_iterations is None:
        max_iterations = min(max_iterations_for(ws), mp - 1)
    mi = v.integer(
        "max_iterations", max_iterations, minimum=1, maximum=mp - 1, raise_with="max_points"
    )
    mf = v.fraction("min_factor", min_factor)
    if not isinstance(avoid_walls, bool):
        raise TypeError(f"avoid_walls must be a bool, got {type(avoid_walls).__name__}")
    if not isinstance(allow_reuse, bool):
        raise TypeError(f"allow_reuse must be a bool, got {type(allow_reuse).__name__}")
    sel = v.choice("selection", selection, ("nearest", "greedy"))
    greedy = greedy_options(
        {"k": k, "min_section": min_section, "scoring": scoring, "iteration_cost": iteration_cost,
         "cut": cut, "margin": margin}
    )  # fmt: skip
    if candidates is None:
        candidates = auto_candidates(ws, robot, sel)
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
    if len(candidates) == 0:
        raise EmptyCandidatesError(_empty_set_message(candidates))
    c = candidates
    d = _arnold.plan(
        ws._spec, robot._spec, s, c.starts, c.horizons.tolist(), c.mapped_starts, c.mapped_ends,
        c.coverage.tolist(), tgt, ms, mi, allow_reuse, mf, avoid_walls, progress,
        c.heading_codes(), sel, greedy["k"], greedy["min_section"], greedy["scoring"],
        greedy["iteration_cost"], greedy["cut"], greedy["margin"],
    )  # fmt: skip
    sections = tuple(
        Section(
            candidate=int(d["section_candidate"][i]),
            start=tuple(map(float, d["section_start"][i])),  # type: ignore[arg-type]
            n=int(d["section_n"][i]),
            mapped_start=tuple(map(float, d["section_mapped_start"][i])),  # type: ignore[arg-type]
            target=tuple(map(float, d["section_target"][i])),  # type: ignore[arg-type]
            factors=tuple(map(float, d["section_factors"][i])),  # type: ignore[arg-type]
            first_index=int(d["section_first_index"][i]),
            coverage=float(d["section_coverage"][i]),
            heading=str(d["section_heading"][i]),
            used=int(d["section_used"][i]),
        )
        for i in range(len(d["section_n"]))
    )
    reached = d["reason"] == "target reached"
    return Plan(
        path=v.frozen_array(d["path"]),
        sections=sections,
        coverage=float(d["coverage"]),
        iterations=int(d["iterations"]),
        status="reached" if reached else "not reached",
        reason=d["reason"],
        reached_at=d["reached_at"],
        length=float(d["length"]),
        target=tgt,
        parameters={
            "workplace": ws.params(),
            "robot": robot.params(),
            "start": list(s),
            "target": tgt,
            "selection": sel,
            **({"greedy": greedy} if sel == "greedy" else {}),
            "max_sections": ms,
            "max_iterations": mi,
            "allow_reuse": allow_reuse,
            "min_factor": mf,
            "avoid_walls": avoid_walls,
            "candidates": c.params(),
        },
    )
