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
)
from .errors import EmptyCandidatesError
from .robot import ChaoticRobot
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
        v.deprecated("Section.start", "Section.raw_start")
        return self.raw_start

    @property
    def target(self) -> tuple[float, float]:
        """Deprecated alias of :attr:`onto`."""
        v.deprecated("Section.target", "Section.onto")
        return self.onto

    @property
    def coverage(self) -> float:
        """Deprecated alias of :attr:`coverage_after`."""
        v.deprecated("Section.coverage", "Section.coverage_after")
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


#: The reflections of a plan that has none (read-only, shared).
_EMPTY_STEPS: np.ndarray = v.frozen_array(np.zeros(0, dtype=np.int64))
_EMPTY_POINTS: np.ndarray = v.frozen_array(np.zeros((0, 2), dtype=np.float64))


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
    planner: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    """The planner that made the plan: its ``name`` and every option (``Planner.params()``)."""
    reflections: int = 0
    """Mirror mapping: the number of mirrorings n_f (0 for the other planners)."""
    reflection_steps: np.ndarray = dataclasses.field(default_factory=lambda: _EMPTY_STEPS)
    """Mirror mapping: the iteration of each mirroring, int64 ``(reflections,)``."""
    reflection_points: np.ndarray = dataclasses.field(default_factory=lambda: _EMPTY_POINTS)
    """Mirror mapping: where each mirroring met the boundary, float64 ``(reflections, 2)``."""
    key_fingerprint: str | None = None
    """The fingerprint of the secret key the plan was made with (None: no key). Never the key."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "parameters", v.deep_freeze(dict(self.parameters)))
        object.__setattr__(self, "planner", v.deep_freeze(dict(self.planner)))

    def __eq__(self, other: object) -> bool:
        # Arrays compare by value (bit for bit, NaN never appears in a path).
        if type(other) is not type(self):
            return NotImplemented
        for f in dataclasses.fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)):
                    return False
                if a.shape != b.shape or a.dtype != b.dtype or a.tobytes() != b.tobytes():
                    return False
            elif v.thaw(a) != v.thaw(b):
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        # Read-only arrays and frozen mappings pickle as plain values and are frozen again.
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        values["parameters"] = v.thaw(self.parameters)
        values["planner"] = v.thaw(self.planner)
        return (_unpickle_plan, (type(self), values))

    @classmethod
    def from_path(
        cls,
        ws: Workplace,
        path: Any,
        target: float,
        *,
        planner: Mapping[str, Any],
        start: tuple[float, float] | None = None,
        unreached: str = "the path ended",
        transits: tuple[tuple[int, int], ...] = (),
        **fields: Any,
    ) -> Plan:
        """A plan of a planner that has no sections (a baseline, or a planner of your own): the
        coverage, status (``"reached"`` once the coverage reaches ``target``), ``reached_at``,
        iterations and length are computed from ``path`` on ``ws``; ``unreached`` is the reason
        when it does not reach the target; ``transits`` are ``(first_index, steps)`` spans whose
        length is the transit length. Further fields (``reflections`` ...) pass through."""
        pts = v.frozen_array(np.ascontiguousarray(v.points("path", path), dtype=np.float64))
        tgt = v.fraction("target", target)
        curve = ws.coverage_curve(pts)
        hit = np.flatnonzero(curve >= tgt)
        seg = np.hypot(*np.diff(pts, axis=0).T)
        reached = len(hit) > 0
        return cls(
            path=pts,
            sections=(),
            coverage=float(curve[-1]) if len(curve) else 0.0,
            iterations=int(pts.shape[0]) - 1,
            status="reached" if reached else "not reached",
            reason="target reached" if reached else unreached,
            reached_at=int(hit[0]) if reached else None,
            path_length=float(seg.sum()),
            target=tgt,
            parameters={
                "workplace": ws.params(),
                "start": [float(c) for c in (pts[0] if start is None else start)],
                "target": tgt,
                **fields.pop("parameters", {}),
            },
            transits=tuple((int(a), int(b)) for a, b in transits),
            transit_length=float(sum(seg[a : a + n].sum() for a, n in transits)),
            planner=planner,
            **fields,
        )

    @property
    def length(self) -> float:
        """Deprecated alias of :attr:`path_length`."""
        v.deprecated("Plan.length", "Plan.path_length")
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
            "reflections": self.reflections,
            "key_fingerprint": self.key_fingerprint,
            "planner": v.thaw(self.planner),
            "parameters": v.thaw(self.parameters),
        }


def _unpickle_plan(cls: type[Plan], values: dict[str, Any]) -> Plan:
    for name in ("path", "reflection_steps", "reflection_points"):
        values[name] = v.frozen_array(np.array(values[name]))
    return cls(**values)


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


def run_sections(
    ws: Workplace,
    robot: ChaoticRobot,
    start: tuple[float, float],
    candidates: CandidateSet,
    options: _arnold.PlanOptions,
    greedy: _arnold.GreedyOptions | None,
    progress: Progress | None,
    weights: np.ndarray | None = None,
    choice: tuple[int, int, float] | None = None,
) -> Plan:
    """The section loop of paper §6 on ``candidates`` from ``start`` (checked), with the nearest
    rule (``greedy`` None) or the greedy selection: what :class:`arnold_ccpp.Greedy` and
    :class:`arnold_ccpp.Nearest` run. The set must have been built on ``ws`` with ``robot`` (up to
    the heading, for a set that mixes headings). ``weights`` (float64 ``(n_cells,)``, row-major
    from the bottom row, finite and >= 0) are what each cell is worth to the greedy's score;
    cells of weight 0 do not count towards the coverage (None: every cell counts, weight 1).
    ``choice`` ``(seed, top, temperature)`` draws each greedy section among the ``top`` best."""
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
        ws._spec, robot._spec, ws._planning_point(start), c.records, options, greedy, progress,
        ws._obstacle_map(), weights, choice,
    )  # fmt: skip
    plan = Plan(
        path=p.path,
        sections=tuple(Section._of(x) for x in p.sections),
        coverage=p.coverage,
        iterations=p.iterations,
        status="reached" if p.reason.split(";")[0] == "target reached" else "not reached",
        reason=p.reason,
        reached_at=p.reached_at,
        path_length=p.path_length,
        transits=tuple((int(a), int(b)) for a, b in p.transits),
        transit_length=p.transit_length,
        target=options.target,
        parameters={
            "workplace": ws.params(),
            "robot": robot.params(),
            "start": list(start),
            "target": options.target,
            "selection": "nearest" if greedy is None else "greedy",
            **({} if greedy is None else {"greedy": _greedy_dict(greedy)}),
            "max_sections": options.max_sections,
            "max_iterations": options.max_iterations,
            "allow_reuse": options.allow_reuse,
            "min_factor": options.min_factor,
            "avoid_walls": options.avoid_walls,
            "candidates": c.params(),
        },
    )
    return ws._planned(plan)  # a map workplace: map frame, coverage of the reachable free cells
