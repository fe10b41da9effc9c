"""Planners as objects: every planner holds its options, validated when it is built, and does its
work in one method, ``plan(ws, start=None, target=0.9, ...)``, which returns a :class:`Plan`.

- :class:`Greedy` — the package's planner: coverage-aware selection of contracted chaotic
  sections (the shortest paths);
- :class:`Nearest` — the paper's rule (§6): the candidate whose mapped start is nearest the end;
- :class:`Mirror` — the mirror-mapping baseline (paper Figs. 15–16);
- :class:`RandomWalk` — a correlated random walk at the robot's speed;
- :class:`Sweep` — the boustrophedon sweep (on a map, lanes through the free cells joined by
  shortest routes).

Code that *uses* planners (:func:`arnold_ccpp.compare_planners`, :func:`arnold_ccpp.measure`,
studies, patrols) takes any object with a ``name``, a ``params()`` method and this ``plan``
method (the :class:`Planner` protocol), so a planner of your own runs through them unchanged;
:meth:`Plan.from_path` builds its result from a path.

Every ``plan`` takes the same arguments: ``ws`` (a :class:`~arnold_ccpp.Workplace` or a map
workplace), ``start`` (``None``: :meth:`~arnold_ccpp.Workplace.default_start`, the centre of a
rectangle or a suggested clear start on a map), ``target`` coverage (default 0.90), and keywords
``key`` (a secret key, see :mod:`arnold_ccpp.keys`), ``progress`` (a callable ``progress(done,
total)``) and ``max_iterations`` (overrides the planner's own guard).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np

from . import _arnold, keys
from . import _validate as v
from .baselines import DEFAULT_MAX_ITERATIONS, _sweep, random_walk, until_target
from .candidates import CandidateSet, Progress
from .defaults import CANDIDATE_SET_NAMES, max_iterations_for, max_sections_for, named_candidates
from .errors import ParameterError
from .metrics import generator_lyapunov
from .mirror import mirror_mapping
from .planner import _GREEDY, _PLAN, Plan, _greedy_dict, _greedy_spec, run_sections
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace

#: The raw start grid ``(lo, hi, spacing)`` a keyed plan jitters: the paper's ``start_grid(0, 10,
#: 0.1)``.
KEYED_GRID = (0.0, 10.0, 0.1)
#: The default target coverage of every planner.
DEFAULT_TARGET: float = _PLAN.target

CandidatesArg = Literal["auto", "paper", "greedy"] | CandidateSet


@runtime_checkable
class Planner(Protocol):
    """What code that takes "a planner" needs: a ``name``, its options as ``params()`` (JSON-ready,
    with the name under ``"name"``) and ``plan``."""

    name: str

    def params(self) -> dict[str, Any]: ...

    def plan(
        self,
        ws: Workplace,
        start: tuple[float, float] | None = None,
        target: float = DEFAULT_TARGET,
        *,
        key: Any = None,
        progress: Progress | None = None,
        max_iterations: int | None = None,
    ) -> Plan: ...


@dataclass(frozen=True)
class Option:
    """A planner option as the command line offers it: the planner's field ``field``, its help
    text, and for a boolean option that is on by default the flag that turns it off. The default
    is the planner's own (so the command line never restates a default)."""

    field: str
    help: str
    off_flag: str | None = None

    def flag(self) -> str:
        return self.off_flag or "--" + self.field.replace("_", "-")


def add_arguments(group: Any, cls: type, prefix: str = "") -> None:
    """Adds ``cls.OPTIONS`` to an argparse group, each with the planner's default."""
    defaults = {f.name: f.default for f in dataclasses.fields(cls)}
    for o in cls.OPTIONS:  # type: ignore[attr-defined]
        d = defaults[o.field]
        if o.off_flag:
            group.add_argument(o.off_flag, dest=o.field, action="store_false",
                               help=f"{prefix}{o.help}")  # fmt: skip
        elif isinstance(d, bool):
            group.add_argument(o.flag(), dest=o.field, action="store_true",
                               help=f"{prefix}{o.help}")  # fmt: skip
        else:
            kind = {int: int, float: float, str: str}.get(type(d), float)
            shown = "none" if d is None else f"{d:g}" if isinstance(d, float) else str(d)
            group.add_argument(o.flag(), dest=o.field, type=kind, default=d,
                               help=f"{prefix}{o.help} (default {shown})")  # fmt: skip


def from_arguments(cls: type, args: Any, **fixed: Any) -> Any:
    """The planner ``cls`` with the options of :func:`add_arguments` read from ``args`` (and
    ``fixed`` ones), validated when it is built: bad values raise ``ParameterError`` naming the
    command line's flag."""
    options = {o.field: o for o in cls.OPTIONS}  # type: ignore[attr-defined]
    values = {name: getattr(args, name) for name in options}
    try:
        return cls(**values, **fixed)
    except ParameterError as exc:
        text = str(exc)
        for f in dataclasses.fields(cls):
            flag = options[f.name].flag() if f.name in options else "--" + f.name.replace("_", "-")
            text = text.replace(f"invalid {f.name} ", f"invalid {flag} ", 1)
        raise type(exc)(text) from None


def _workplace(ws: Any) -> Workplace:
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    return ws


def _inputs(ws: Any, start: Any, target: Any) -> tuple[Workplace, tuple[float, float], float]:
    """A baseline's checked workplace, start (None: the workplace's default) and target."""
    ws = _workplace(ws)
    return ws, _start(ws, start), v.fraction("target", target)


def _iterations(own: int, given: int | None) -> int:
    """The iterations of a run: ``max_iterations`` of ``plan`` if given, else the planner's."""
    return v.integer("max_iterations", own if given is None else given, minimum=1)


def _start(ws: Workplace, start: Any) -> tuple[float, float]:
    return ws.default_start() if start is None else ws.check_inside("start", start)


def _robot(robot: Any) -> ChaoticRobot:
    if robot is None:
        return ChaoticRobot()
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    return robot


def _keyed(planner: Any, plan: Plan, key: Any) -> Plan:
    """``plan`` echoing ``planner`` and, for a keyed plan, the key's fingerprint (never the key)."""
    echo = planner.params()
    if key is None:
        return dataclasses.replace(plan, planner=echo)
    fp = keys.fingerprint(key)
    echo["key_fingerprint"] = fp
    return dataclasses.replace(plan, planner=echo, key_fingerprint=fp)


def region_weights(ws: Workplace, region: Any) -> np.ndarray:
    """The core's per-cell weights of a ``region`` mask (1 in the region, 0 outside), checked:
    a bool array of shape ``ws.shape``."""
    a = np.asarray(region)
    if a.dtype != np.bool_:
        raise ParameterError(
            f"invalid region: dtype {a.dtype}; expected a bool array of shape {ws.shape} (ny, nx)"
        )
    if a.shape != ws.shape:
        raise ParameterError(
            f"invalid region: shape {a.shape}; expected a bool array of shape {ws.shape} (ny, nx)"
        )
    return np.ascontiguousarray(a, dtype=np.float64).reshape(-1)


def _guard(name: str, value: Any, minimum: int = 1) -> int | None:
    return None if value is None else v.integer(name, value, minimum=minimum)


@functools.lru_cache(maxsize=16)
def _cached_candidates(
    name: str, ws: Workplace, robot: ChaoticRobot, selection: str, threads: int | None
) -> CandidateSet:
    """A named candidate set, built once per workplace, robot and selection (the result does not
    depend on ``threads``; it is part of the key only so a call with other threads is honoured)."""
    return named_candidates(name, ws, robot, selection, threads=threads)


@dataclass(frozen=True)
class _Sections:
    """What the two candidate planners share: the robot, the candidate set and the guards."""

    robot: ChaoticRobot | None = None
    _: KW_ONLY
    candidates: CandidatesArg = "auto"
    """``"auto"`` (chosen from the workplace for the planner), ``"paper"`` (Algorithm 1 as
    published), ``"greedy"`` (the greedy planner's set), or a :class:`CandidateSet` built on the
    workplace with the robot. Named sets are built once per workplace and robot and reused."""
    allow_reuse: bool = _PLAN.allow_reuse
    max_sections: int | None = None
    """Most sections (None: :func:`~arnold_ccpp.defaults.max_sections_for` the workplace)."""
    max_iterations: int | None = None
    """Most iterations (None: :func:`~arnold_ccpp.defaults.max_iterations_for` the workplace)."""
    max_points: int = DEFAULT_MAX_POINTS
    threads: int | None = None
    """Rayon threads of the candidate search (None: all cores); the plan does not depend on it."""

    selection = "nearest"

    def __post_init__(self) -> None:
        object.__setattr__(self, "robot", _robot(self.robot))
        c = self.candidates
        if isinstance(c, str):
            v.choice("candidates", c, CANDIDATE_SET_NAMES)
        elif not isinstance(c, CandidateSet):
            raise TypeError(
                "candidates must be 'auto', 'paper', 'greedy' or an arnold_ccpp.CandidateSet, "
                f"got {type(c).__name__}"
            )
        v.boolean("allow_reuse", self.allow_reuse)
        _guard("max_sections", self.max_sections)
        _guard("max_iterations", self.max_iterations)
        v.integer("max_points", self.max_points, minimum=2)
        if self.threads is not None:
            v.integer("threads", self.threads, minimum=1, maximum=1024)
        self._options(DEFAULT_TARGET, 1, 1)  # the core checks the rest now, not at plan time

    @property
    def _robot(self) -> ChaoticRobot:
        assert isinstance(self.robot, ChaoticRobot)  # set by __post_init__
        return self.robot

    def _options(self, target: Any, max_sections: int, max_iterations: int) -> Any:
        return _arnold.PlanOptions(
            v.number("target", target), v.index("max_sections", max_sections),
            v.index("max_iterations", max_iterations), self.allow_reuse,
            v.number("min_factor", getattr(self, "min_factor", _PLAN.min_factor)),
            v.boolean("avoid_walls", getattr(self, "avoid_walls", _PLAN.avoid_walls)),
            v.index("max_points", self.max_points),
        )  # fmt: skip

    def _greedy(self) -> _arnold.GreedyOptions | None:
        return None

    def candidate_set(self, ws: Workplace) -> CandidateSet:
        """The candidate set this planner plans ``ws`` with (built once, then reused)."""
        ws = _workplace(ws)
        c = self.candidates
        if isinstance(c, CandidateSet):
            return c
        # On a map the nearest rule takes the greedy's set too (short horizons, two headings),
        # whose records fit between obstacles.
        sel = "greedy" if ws._obstacle_map() is not None and c == "auto" else self.selection
        return _cached_candidates(c, ws, self._robot, sel, self.threads)

    def params(self) -> dict[str, Any]:
        """The planner's name and every option, JSON-ready."""
        out: dict[str, Any] = {"name": self.name}  # type: ignore[attr-defined]
        for f in dataclasses.fields(self):
            x = getattr(self, f.name)
            if f.name == "robot":
                out["robot"] = self._robot.params()
            elif isinstance(x, CandidateSet):
                out[f.name] = {"name": "given", **x.params()}
            else:
                out[f.name] = x
        return out

    def plan(
        self,
        ws: Workplace,
        start: tuple[float, float] | None = None,
        target: float = DEFAULT_TARGET,
        *,
        key: Any = None,
        region: Any = None,
        progress: Progress | None = None,
        max_iterations: int | None = None,
    ) -> Plan:
        """Plans a continuous path on ``ws`` from ``start`` until ``target`` coverage (see the
        class documentation); returns a :class:`Plan` whose ``sections`` are the contracted
        trajectories.

        ``region``: a bool array of shape ``ws.shape`` (``(ny, nx)``, row 0 at the bottom, as
        :meth:`~arnold_ccpp.Workplace.visit_counts`) marking the cells that count: the coverage,
        the target and the stop are measured over the marked cells (that are reachable, on a
        map); the others weigh 0 in the score, but the robot may cross them. ``None``: every
        cell counts (the plain plan, bit for bit)."""
        ws = _workplace(ws)
        s = _start(ws, start)
        weights = None if region is None else region_weights(ws, region)
        k = None if key is None else keys.as_key(key)
        mi = _guard("max_iterations", max_iterations)
        if mi is None:
            mi = self.max_iterations
        if mi is None:
            mi = min(max_iterations_for(ws), max(self.max_points // 2, 1))
        ms = self.max_sections if self.max_sections is not None else max_sections_for(ws)
        options = self._options(target, ms, mi)
        cands = self.candidate_set(ws) if k is None else self.keyed_candidate_set(ws, k)
        plan = run_sections(ws, self._robot, s, cands, options, self._greedy(), progress, weights)
        if weights is not None:
            plan = dataclasses.replace(
                plan, parameters={**plan.parameters, "region_cells": int(np.count_nonzero(weights))}
            )
        return _keyed(self, plan, k)

    def keyed_candidate_set(self, ws: Workplace, key: Any) -> CandidateSet:
        """The candidate set of a keyed plan: the named set searched from the keyed start grid,
        every raw start of the paper's grid moved by a keyed offset within its own grid cell
        (:func:`~arnold_ccpp.keys.jittered_grid`, purpose ``"candidates/starts"``), so every
        candidate trajectory, and with them the plan, depends on the key (docs/patrol.md)."""
        ws = _workplace(ws)
        c = self.candidates
        if isinstance(c, CandidateSet):
            raise ParameterError(
                "invalid key with candidates = a given CandidateSet: a keyed plan searches its own "
                "candidates from a keyed start grid; give candidates='auto', 'paper' or 'greedy'"
            )
        sel = "greedy" if ws._obstacle_map() is not None and c == "auto" else self.selection
        starts = keys.jittered_grid(key, "candidates/starts", *KEYED_GRID)
        return named_candidates(c, ws, self._robot, sel, starts=starts, threads=self.threads)

    def generator_lyapunov(self, plan: Plan, cache: dict[Any, float] | None = None) -> float:
        """The largest Lyapunov exponent of the flow states that generated ``plan``'s sections,
        weighted by the iterations each contributed (see :func:`~arnold_ccpp.metrics.generator_lyapunov`)."""
        return generator_lyapunov(self._robot, [s.raw_start for s in plan.sections],
                                  [s.used for s in plan.sections], cache=cache)  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class Greedy(_Sections):
    """The greedy planner (the package's default): the ``k`` unused candidates nearest the end are
    each contracted onto it and scored by the new cells they cover per unit of cost.

    ``scoring`` is ``"length"`` (path length), ``"iterations"`` or ``"mixed"`` (``length +
    iteration_cost · iterations``). With ``cut`` a section keeps only the prefix with the best
    score, at least ``min_section`` and at most ``max_section`` iterations long and ending at
    least ``margin`` from every wall. ``max_scale`` bounds how much a section may stretch its raw
    trajectory (``None``: 1 on a map workplace, no limit on a rectangle). On a map, when no
    candidate adds a cell, an *approach* section or a shortest-route *transit* follows
    (docs/planning-on-maps.md). Options are checked by the core when the planner is built.
    """

    k: int = _GREEDY.k
    min_section: int = _GREEDY.min_section
    max_section: int = _GREEDY.max_section
    scoring: Literal["length", "iterations", "mixed"] = _GREEDY.scoring  # type: ignore[assignment]
    iteration_cost: float = _GREEDY.iteration_cost
    cut: bool = _GREEDY.cut
    margin: float = _GREEDY.margin
    max_scale: float | None = _GREEDY.max_scale

    name = "greedy"
    selection = "greedy"
    #: Whether ``plan`` draws from its ``key`` (a study runs a planner that does not once per
    #: start, whatever its keys).
    uses_key = True
    OPTIONS = (
        Option("k", "candidates evaluated per section"),
        Option("min_section", "shortest cut section in iterations"),
        Option("max_section", "longest cut section in iterations; candidates are scored over "
               "this many"),
        Option("scoring", "length, iterations or mixed"),
        Option("iteration_cost", "mixed scoring: length charged per iteration"),
        Option("cut", "append whole candidates", off_flag="--no-cut"),
        Option("margin", "least distance of a cut point from the walls"),
        Option("max_scale", "largest length a unit of raw path becomes in a section (none: 1 "
               "on a map, no limit on a rectangle)"),
    )  # fmt: skip

    def __post_init__(self) -> None:
        super().__post_init__()
        self._greedy()

    def _greedy(self) -> _arnold.GreedyOptions:
        return _greedy_spec(
            self.k, self.min_section, self.scoring, self.iteration_cost, self.cut, self.margin,
            self.max_section, self.max_scale,
        )  # fmt: skip

    def greedy_options(self) -> dict[str, Any]:
        """The greedy selection's options, normalised by the core."""
        return _greedy_dict(self._greedy())


@dataclass(frozen=True, kw_only=True)
class Nearest(_Sections):
    """The paper's rule (§6): the unused candidate whose mapped start is nearest the end (ties:
    higher coverage, then lower index), appended whole.

    Where the paper is silent, the nearest candidate is sought in tiers: first among candidates
    whose contracted end stays off the walls and whose contraction factors are both
    ``>= min_factor``, then among those ending off the walls, then among all
    (``avoid_walls=False, min_factor=0`` is the paper's literal rule, which stalls at 83.5 % on
    the paper's set: docs/conventions.md). ``candidates="auto"`` is the paper's horizons with a
    threshold taken from the workplace; ``"paper"`` the published set.
    """

    min_factor: float = _PLAN.min_factor
    avoid_walls: bool = _PLAN.avoid_walls

    name = "nearest"
    uses_key = True
    selection = "nearest"
    OPTIONS = (
        Option("min_factor", "least contraction factor of the first tier"),
        Option("avoid_walls", "the paper's literal rule (with --min-factor 0)",
               off_flag="--no-avoid-walls"),
    )  # fmt: skip


@dataclass(frozen=True)
class Mirror:
    """The mirror-mapping baseline (paper Figs. 15–16): the robot's raw dynamics inside Ω, every
    step that would leave it mirrored. ``mode="position"`` mirrors only the position (the robot
    hugs the wall, as in Fig. 16); ``"fold"`` the direction of travel too. On a map every obstacle
    edge mirrors too. Runs until the target coverage or ``max_iterations`` iterations; the plan's
    ``reflections``, ``reflection_steps`` and ``reflection_points`` record the mirrorings."""

    robot: ChaoticRobot | None = None
    _: KW_ONLY
    mode: Literal["position", "fold"] = "position"
    max_iterations: int = DEFAULT_MAX_ITERATIONS
    max_points: int = DEFAULT_MAX_POINTS

    uses_key = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "robot", _robot(self.robot))
        v.choice("mode", self.mode, ("position", "fold"))
        v.integer("max_iterations", self.max_iterations, minimum=1)
        v.integer("max_points", self.max_points, minimum=2)

    @property
    def name(self) -> str:  # type: ignore[override]
        return f"mirror ({self.mode})"

    def params(self) -> dict[str, Any]:
        assert isinstance(self.robot, ChaoticRobot)
        return {"name": self.name, "robot": self.robot.params(), "mode": self.mode,
                "max_iterations": self.max_iterations, "max_points": self.max_points}  # fmt: skip

    def generator_lyapunov(self, plan: Plan, cache: dict[Any, float] | None = None) -> float:
        """The largest Lyapunov exponent of the flow from the state the run started with."""
        assert isinstance(self.robot, ChaoticRobot)
        x, y = plan.parameters["start"]
        return generator_lyapunov(self.robot, [(float(x), float(y))], cache=cache)

    def plan(
        self,
        ws: Workplace,
        start: tuple[float, float] | None = None,
        target: float = DEFAULT_TARGET,
        *,
        key: Any = None,
        progress: Progress | None = None,
        max_iterations: int | None = None,
    ) -> Plan:
        """Runs mirror mapping from ``start`` for ``max_iterations`` iterations and keeps the path
        up to where its coverage first reaches ``target``."""
        ws, s, tgt = _inputs(ws, start, target)
        n = _iterations(self.max_iterations, max_iterations)
        assert isinstance(self.robot, ChaoticRobot)
        robot = self.robot
        if key is not None:
            # A keyed run starts the flow with a keyed phase z0 in [0, 2 pi) (the rest of the
            # state as the robot's seeding gives it).
            x0, y0, _ = robot._spec.initial_state(s)
            z0 = 2.0 * np.pi * float(keys.uniform(key, "mirror/phase", 1)[0])
            robot = dataclasses.replace(robot, arnold_state=(x0, y0, z0))
        run = mirror_mapping(ws, robot, s, n, self.mode, max_points=self.max_points)
        path = until_target(ws, run.path, tgt)
        keep = run.reflection_steps <= path.shape[0] - 1
        plan = Plan.from_path(
            ws, path, tgt, planner=self.params(), start=s,
            unreached=f"max_iterations exhausted ({n})",
            reflections=int(np.count_nonzero(keep)),
            reflection_steps=v.frozen_array(run.reflection_steps[keep].copy()),
            reflection_points=v.frozen_array(run.reflection_points[keep].copy()),
            parameters={"robot": self.robot.params(), "mirror_mode": self.mode, "n": n},
        )  # fmt: skip
        return _keyed(self, plan, key)


@dataclass(frozen=True)
class RandomWalk:
    """A correlated random walk at constant speed (see :func:`arnold_ccpp.baselines.random_walk`):
    each iteration moves ``speed · step`` along the heading, which diffuses by ``turn`` rad per
    √time; walls (and on a map every obstacle edge) reflect. Deterministic for a given ``seed``."""

    _: KW_ONLY
    speed: float = 1.0
    step: float = 0.1
    turn: float = 1.0
    seed: int = 0
    max_iterations: int = DEFAULT_MAX_ITERATIONS

    name = "random walk"
    uses_key = True

    def __post_init__(self) -> None:
        v.real("speed", self.speed, positive=True)
        v.real("step", self.step, positive=True)
        v.real("turn", self.turn, minimum=0.0)
        v.integer("seed", self.seed)
        v.integer("max_iterations", self.max_iterations, minimum=1)

    def params(self) -> dict[str, Any]:
        return {"name": self.name, **{f.name: getattr(self, f.name)
                                      for f in dataclasses.fields(self)}}  # fmt: skip

    def for_run(self, i: int) -> RandomWalk:
        """The walk of the ``i``-th run of a comparison or study: seed ``seed + i``, so the runs
        are independent walks."""
        return dataclasses.replace(self, seed=self.seed + v.integer("i", i))

    def plan(
        self,
        ws: Workplace,
        start: tuple[float, float] | None = None,
        target: float = DEFAULT_TARGET,
        *,
        key: Any = None,
        progress: Progress | None = None,
        max_iterations: int | None = None,
    ) -> Plan:
        """Walks from ``start`` until ``target`` coverage or ``max_iterations`` iterations."""
        ws, s, tgt = _inputs(ws, start, target)
        n = _iterations(self.max_iterations, max_iterations)
        # A keyed walk takes its seed from the key (62 bits of the keyed stream, the most a seed
        # may have) instead of ``seed``; the walk's own generator is NumPy's (a baseline whose
        # law is no secret).
        seed = self.seed if key is None else int.from_bytes(
            keys.stream(key, "random-walk/seed", 0, 8), "big") >> 2  # fmt: skip
        path = random_walk(ws, s, speed=self.speed, step=self.step, turn=self.turn,
                           seed=seed, target=tgt, max_iterations=n)  # fmt: skip
        plan = Plan.from_path(ws, path, tgt, planner=self.params(), start=s,
                              unreached=f"max_iterations exhausted ({n})")  # fmt: skip
        return _keyed(self, plan, key)


@dataclass(frozen=True)
class Sweep:
    """The boustrophedon sweep (the predictable optimum) walked at ``speed · step`` per iteration:
    on a rectangle, lanes along x through the centres of the rows of cells, joined by one-cell
    steps; on a map, lanes through the free cells joined by shortest collision-free routes (the
    plan's ``transits``)."""

    _: KW_ONLY
    speed: float = 1.0
    step: float = 0.1

    name = "boustrophedon"
    uses_key = False

    def __post_init__(self) -> None:
        v.real("speed", self.speed, positive=True)
        v.real("step", self.step, positive=True)

    def params(self) -> dict[str, Any]:
        return {"name": self.name, "speed": self.speed, "step": self.step}

    def generator_lyapunov(self, plan: Plan, cache: dict[Any, float] | None = None) -> float:
        """0: the sweep is not chaotic."""
        return 0.0

    def plan(
        self,
        ws: Workplace,
        start: tuple[float, float] | None = None,
        target: float = DEFAULT_TARGET,
        *,
        key: Any = None,
        progress: Progress | None = None,
        max_iterations: int | None = None,
    ) -> Plan:
        """Sweeps from ``start`` until ``target`` coverage (or the sweep's end)."""
        ws, s, tgt = _inputs(ws, start, target)
        if key is not None:
            raise ParameterError(
                "invalid key for the sweep: it has no random choice for a key to make (give "
                "key=None; a keyed planner is Greedy, Nearest, Mirror or RandomWalk)"
            )
        path, transits = _sweep(ws, s, self.speed, self.step, tgt)
        if max_iterations is not None:
            n = v.integer("max_iterations", max_iterations, minimum=1)
            path = path[: n + 1]
        end = len(path) - 1
        kept = tuple((a, min(b, end - a)) for a, b in transits if a < end)
        return Plan.from_path(ws, path, tgt, planner=self.params(), start=s,
                              unreached="the sweep ended", transits=kept)  # fmt: skip


def _planner_for(selection: str) -> type[_Sections]:
    return {"greedy": Greedy, "nearest": Nearest}[
        v.choice("selection", selection, ("greedy", "nearest"))
    ]


def plan_coverage(
    ws: Workplace,
    robot: ChaoticRobot | None = None,
    start: tuple[float, float] | None = None,
    target: float = DEFAULT_TARGET,
    candidates: CandidateSet | None = None,
    *,
    selection: Literal["greedy", "nearest"] | None = None,
    progress: Progress | None = None,
    **options: Any,
) -> Plan:
    """Plans a continuous path from ``start`` until ``target`` coverage: the shortcut of
    ``Greedy(robot, candidates=..., **options).plan(ws, start, target)`` (``selection="nearest"``:
    :class:`Nearest`, the paper's rule).

    ``robot`` defaults to ``ChaoticRobot()``, ``start`` to the workplace's default start (the
    centre of a rectangle: (10, 10) on the paper's 20 × 20; a suggested clear start on a map),
    ``candidates`` to the planner's ``"auto"`` set. ``options`` are the planner's keyword
    options (:class:`Greedy`: ``k``, ``min_section``, ``max_section``, ``scoring``,
    ``iteration_cost``, ``cut``, ``margin``, ``max_scale``; :class:`Nearest`: ``min_factor``,
    ``avoid_walls``; both: ``allow_reuse``, ``max_sections``, ``max_iterations``,
    ``max_points``, ``threads``). ``selection`` defaults to ``"greedy"``; an option of the other
    planner is checked and does not apply, except that the nearest rule's options without a
    ``selection`` are a TypeError (they would silently not apply to the default greedy).
    Values are checked by the core before any work (``ParameterError`` naming the parameter).
    """
    if selection is None:
        nearest_only = sorted(set(options) & {o.field for o in Nearest.OPTIONS})
        if nearest_only:
            # The default planner is the greedy: options of the paper's rule alone name it.
            raise TypeError(
                f"plan_coverage(): {', '.join(nearest_only)} apply to the nearest rule, and the "
                "default planner is the greedy; pass selection='nearest' (or use ac.Nearest)"
            )
        selection = "greedy"
    cls = _planner_for(selection)
    other = _planner_for("nearest" if cls is Greedy else "greedy")
    own = {f.name for f in dataclasses.fields(cls)} - {"robot", "candidates"}
    theirs = {f.name for f in dataclasses.fields(other)} - own - {"robot", "candidates"}
    unknown = sorted(set(options) - own - theirs)
    if unknown:
        raise TypeError(
            f"plan_coverage() got unknown options {unknown}; expected any of {sorted(own | theirs)}"
        )
    # The other planner's options are checked (as they always were) and do not apply.
    other(robot, **{k: x for k, x in options.items() if k in theirs})
    options = {k: x for k, x in options.items() if k in own}
    planner = cls(robot, candidates="auto" if candidates is None else candidates, **options)
    return planner.plan(ws, start, target, progress=progress)


#: Factories of the planners by name, the names :func:`planner_named` and the command line take.
PLANNERS: dict[str, Callable[..., Any]] = {
    "greedy": Greedy,
    "nearest": Nearest,
    "mirror": Mirror,
    "random-walk": RandomWalk,
    "sweep": Sweep,
}
