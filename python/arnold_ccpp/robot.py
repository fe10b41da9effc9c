"""The chaotic robot (paper Eqs. 1–6): a chaotic flow (the paper's Arnold flow, or any of
:mod:`arnold_ccpp.flows`) drives the heading of a constant-speed robot."""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import _arnold
from . import _validate as v
from .flows import Arnold, Flow, _Flow

__all__ = ["DEFAULT_MAX_POINTS", "Arnold", "ChaoticRobot"]

Heading = Literal["x", "y", "z"]
IntegratorName = Literal["heun", "rk4", "euler"]
ModeName = Literal["exact", "fast"]
ArnoldStateSpec = Literal["start", "fixed"] | tuple[float, float, float]

#: Most points a trajectory call, mirror run or plan returns unless ``max_points`` is raised
#: (50 M points = 800 MB), as the core defines it.
DEFAULT_MAX_POINTS: int = _arnold.PlanOptions().max_points


@dataclass(frozen=True, init=False)
class ChaoticRobot:
    """The chaotic mobile robot of Eq. 6, over any flow.

    Parameters
    ----------
    flow : Arnold, Lorenz, Chen, Lu, Rossler, Chua, Sprott or UserFlow
        The flow whose variable drives the heading (default: the paper's ``Arnold()``). ``system``
        is its former name and still works, as keyword and attribute.
    heading : {"z", "x", "y"} or None
        Which flow variable is the heading θ; ``None`` (default) takes the flow's
        (``flow.default_heading``: z for the Arnold flow as in the paper; docs/flows.md).
    speed : float
        Linear speed v > 0 (units per unit time).
    step : float
        Integration step h > 0 (robot-time units); one iteration advances the robot's time by h,
        moving it v·h, and the flow's time by ``time_scale``·h.
    integrator : {"heun", "rk4", "euler"}
        ``"heun"`` is the paper's second-order Runge–Kutta (Eq. 7) on the whole 5-D state.
    arnold_state : "start", "fixed" or (x0, y0, z0)
        How the start point seeds the flow: ``"start"`` uses ``(xr0, yr0, 0)`` (the default, in
        which the paper's method works), ``"fixed"`` uses the paper's ``(4, 3.5, 0)`` for every
        start (then every start gives a translated copy of one path), or an explicit triple.
    mode : {"fast", "exact"}
        ``"fast"`` (default): the package's own vectorised sincos (max error 1.1e-16) on
        structure-of-arrays blocks with runtime AVX-512 / AVX2 / portable dispatch; about 18x
        faster for Algorithm 1, and bit-identical on every dispatch path, thread count and machine
        (it does not depend on the platform's libm). ``"exact"``: std sin/cos in the operation
        order of a plain NumPy implementation, bit-identical to NumPy on the same platform. The
        two agree to ~1e-14 over 100 steps; chaos amplifies the last-bit differences later
        (0.1 % of the paper's candidate coverages differ). A candidate set remembers its robot, so
        a plan always regenerates candidates in the mode that scored them. The fast path is the
        Arnold flow's (at time scale 1); every other flow runs the exact path in either mode.
    time_scale : float or None
        Flow-time units per robot-time unit, τ > 0: the flow runs ``u' = τ f(u)`` while the robot
        moves at v, so every flow shares the robot's step and speed (docs/flows.md). ``None``
        (default) takes ``flow.default_time_scale`` (1 for the Arnold flow).

    With ``arnold_state="start"`` a flow other than the Arnold flow is seeded by ``flow.seed(start)``
    (the start read as two angles around a point of the attractor's basin), with ``"fixed"`` by
    ``flow.fixed_state``. ``dataclasses.replace(robot, flow=...)`` keeps the robot's resolved
    heading and time scale; pass ``heading=None, time_scale=None`` to take the new flow's.
    """

    flow: Flow
    heading: Heading
    speed: float
    step: float
    integrator: IntegratorName
    arnold_state: ArnoldStateSpec
    mode: ModeName
    time_scale: float

    def __init__(
        self,
        flow: Flow | None = None,
        heading: Heading | None = None,
        speed: float = 1.0,
        step: float = 0.1,
        integrator: IntegratorName = "heun",
        arnold_state: ArnoldStateSpec = "start",
        mode: ModeName = "fast",
        time_scale: float | None = None,
        *,
        system: Flow | None = None,
    ) -> None:
        if system is not None:
            if flow is not None and flow != system:
                raise TypeError("give flow or its former name system, not both")
            flow = system
        flow = Arnold() if flow is None else flow
        if not isinstance(flow, _Flow):
            raise TypeError(
                "flow must be an arnold_ccpp flow (Arnold, Lorenz, Chen, Lu, Rossler, Chua, "
                f"Sprott, UserFlow), got {type(flow).__name__}"
            )
        for name, value in (
            ("flow", flow),
            ("heading", flow.default_heading if heading is None else heading),
            ("speed", speed),
            ("step", step),
            ("integrator", integrator),
            ("arnold_state", arnold_state),
            ("mode", mode),
            ("time_scale", flow.default_time_scale if time_scale is None else time_scale),
        ):
            object.__setattr__(self, name, value)
        self.__post_init__()

    @property
    def system(self) -> Flow:
        """The flow (the former name of :attr:`flow`)."""
        return self.flow

    def __post_init__(self) -> None:
        # Types are coerced here; the values are the core's to check (RobotSpec), so every rule
        # has one message.
        for name in ("heading", "integrator", "mode"):
            if not isinstance(getattr(self, name), str):
                raise TypeError(
                    f"{name} must be a string, got {type(getattr(self, name)).__name__}"
                )
        object.__setattr__(self, "speed", v.number("speed", self.speed))
        object.__setattr__(self, "step", v.number("step", self.step))
        object.__setattr__(self, "time_scale", v.number("time_scale", self.time_scale))
        state = self.arnold_state
        if not isinstance(state, str):
            try:
                items = tuple(state)
            except TypeError:
                raise TypeError(
                    "arnold_state must be 'start', 'fixed' or a triple (x0, y0, z0), got "
                    f"{type(state).__name__}"
                ) from None
            if len(items) != 3:
                raise v.ParameterError(
                    f"invalid arnold_state = {state!r}: expected 'start', 'fixed' or (x0, y0, z0)"
                )
            x0, y0, z0 = (v.number(f"arnold_state[{i}]", x) for i, x in enumerate(items))
            object.__setattr__(self, "arnold_state", (x0, y0, z0))
        _ = self._spec

    def __getstate__(self) -> dict[str, Any]:
        # The native spec is rebuilt (and revalidated) on first use after unpickling.
        return {k: x for k, x in self.__dict__.items() if k != "_spec"}

    @functools.cached_property
    def _spec(self) -> _arnold.RobotSpec:
        return _arnold.RobotSpec(
            self.flow._spec, self.time_scale, self.heading, self.speed, self.step,
            self.integrator, self.arnold_state, self.mode,
        )  # fmt: skip

    def params(self) -> dict[str, Any]:
        """The parameters, for reports (JSON-ready)."""
        state = self.arnold_state
        out = {
            **self.flow.params(),
            "heading": self.heading,
            "speed": self.speed,
            "step": self.step,
            "integrator": self.integrator,
            "arnold_state": state if isinstance(state, str) else list(state),
            "mode": self.mode,
        }
        if not (isinstance(self.flow, Arnold) and self.time_scale == 1.0):
            out["time_scale"] = self.time_scale
        return out

    def trajectory(
        self, start: tuple[float, float], n: int, *, max_points: int = DEFAULT_MAX_POINTS
    ) -> np.ndarray:
        """Robot positions after each of ``n`` iterations.

        Returns
        -------
        numpy.ndarray
            float64, shape ``(n + 1, 2)``; row 0 is ``start``.

        Raises
        ------
        ParameterError
            non-finite start, ``n < 1``.
        LimitError
            ``n + 1 > max_points``.
        """
        s = v.point("start", start)
        mp = v.integer("max_points", max_points, minimum=2, maximum=v.MAX_INT)
        n = v.integer("n", n, minimum=1, maximum=mp - 1, raise_with="max_points")
        return _arnold.trajectory(self._spec, s, n, mp)

    def states(
        self, start: tuple[float, float], n: int, *, max_points: int = DEFAULT_MAX_POINTS
    ) -> np.ndarray:
        """Full states ``(x, y, z, xr, yr)`` after each of ``n`` iterations: float64 ``(n + 1, 5)``."""
        s = v.point("start", start)
        mp = v.integer("max_points", max_points, minimum=2, maximum=v.MAX_INT)
        n = v.integer("n", n, minimum=1, maximum=mp - 1, raise_with="max_points")
        return _arnold.states(self._spec, s, n, mp)
