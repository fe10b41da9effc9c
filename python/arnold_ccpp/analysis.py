"""Analyses of the chaotic robot: Lyapunov exponents, sensitivity, coverage against iterations."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from . import _arnold
from . import _validate as v
from .candidates import ws_robot
from .flows import Arnold, Flow, _Flow
from .robot import DEFAULT_MAX_POINTS, ChaoticRobot
from .workplace import Workplace


def lyapunov_exponents(
    system: Flow | None = None,
    state: tuple[float, float, float] | None = None,
    *,
    step: float = 0.01,
    transient: float = 100.0,
    time: float = 2000.0,
    renormalize_every: int = 10,
) -> np.ndarray:
    """The three Lyapunov exponents of the flow (any of :mod:`arnold_ccpp.flows`, default the
    paper's ``Arnold()``), largest first, per unit of the flow's own time (a robot with time scale
    τ sees τ times these per unit of its time). ``state`` defaults to ``system.fixed_state``,
    (4, 3.5, 0) for the Arnold flow.

    Benettin's method: the flow and its tangent dynamics are integrated with RK4 (step ``step``),
    re-orthonormalised by QR every ``renormalize_every`` steps, and ``ln |R_ii|`` is averaged over
    ``time`` after a ``transient``. For the paper's Arnold flow from (4, 3.5, 0) the largest is
    +0.0955 with these defaults and +0.0689 over the paper's short window (``step=0.001,
    transient=0, time=10``); the three sum to about 0 (the flow preserves volume). The paper's
    3.8e-6 is not a per-unit-time figure (docs/conventions.md#model). Published spectra of the
    other flows and this estimator's agreement with them: docs/flows.md.

    The run is ``time / step`` steps, re-orthonormalised at least once (at its end if
    ``renormalize_every`` is longer); an interval so long that the tangent vectors overflow
    between two re-orthonormalisations raises ``ParameterError`` naming ``renormalize_every``.
    """
    system = Arnold() if system is None else system
    if not isinstance(system, _Flow):
        raise TypeError(f"system must be an arnold_ccpp flow, got {type(system).__name__}")
    if state is None:
        state = system.fixed_state
    if isinstance(state, str | bytes):
        raise TypeError("state must be a triple (x0, y0, z0) of numbers")
    items = tuple(state)
    if len(items) != 3:
        raise v.ParameterError(f"invalid state = {state!r}: expected a triple (x0, y0, z0)")
    x0, y0, z0 = (v.real(f"state[{i}]", x) for i, x in enumerate(items))
    u = (x0, y0, z0)
    out = _arnold.lyapunov_exponents(
        system._spec, u,
        v.real("step", step, positive=True), v.real("transient", transient, minimum=0.0),
        v.real("time", time, positive=True), v.integer("renormalize_every", renormalize_every, minimum=1, maximum=10**9),
    )  # fmt: skip
    return np.asarray(out, dtype=np.float64)


def sensitivity(
    robot: ChaoticRobot, start: tuple[float, float], delta: tuple[float, float], n: int
) -> np.ndarray:
    """Distance between the paths from ``start`` and ``start + delta`` after each iteration:
    float64 ``(n + 1,)`` (the paper's Fig. 3)."""
    if not isinstance(robot, ChaoticRobot):
        raise TypeError(f"robot must be an arnold_ccpp.ChaoticRobot, got {type(robot).__name__}")
    s = v.point("start", start)
    d = v.point("delta", delta)
    a = robot.trajectory(s, n)
    b = robot.trajectory((s[0] + d[0], s[1] + d[1]), n)
    return np.hypot(*(a - b).T)


@dataclass(frozen=True)
class CoverageCurve:
    """Coverage of one trajectory at several horizons: ``n`` int64 ``(m,)`` and ``coverage``
    float64 ``(m,)``, both read-only; ``compressed`` says whether each prefix was Mapped first.
    ``curve["n"]`` and ``curve["coverage"]`` still work (the former dict)."""

    n: np.ndarray
    coverage: np.ndarray
    start: tuple[float, float]
    compressed: bool

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in ("n", "coverage"):
            raise KeyError(key)
        return getattr(self, key)  # type: ignore[no-any-return]


def coverage_vs_iterations(
    ws: Workplace, robot: ChaoticRobot, start: tuple[float, float], ns: Iterable[int],
    *, compressed: bool = True,
) -> CoverageCurve:  # fmt: skip
    """Coverage of the trajectory from ``start`` at each horizon in ``ns`` (paper Table 3, Figs.
    6–7). With ``compressed=True`` each horizon's trajectory is Mapped into Ω first (its own
    min–max); otherwise the raw path is measured and points outside Ω are ignored (Fig. 4).
    The former argument order ``(robot, ws, ...)`` still works."""
    ws, robot = ws_robot(ws, robot)
    if isinstance(ns, str | bytes):
        raise TypeError("ns must be an iterable of integers")
    hs = [v.integer("ns[]", n, minimum=1, maximum=DEFAULT_MAX_POINTS - 1) for n in ns]
    if not hs:
        raise v.ParameterError("invalid ns = []: expected at least one horizon")
    s = v.point("start", start)
    full = robot.trajectory(s, max(hs))
    cov = [ws.coverage(ws.compress(full[: n + 1]) if compressed else full[: n + 1]) for n in hs]
    return CoverageCurve(
        n=v.frozen_array(np.asarray(hs, dtype=np.int64)),
        coverage=v.frozen_array(np.asarray(cov, dtype=np.float64)),
        start=s,
        compressed=v.boolean("compressed", compressed),
    )
