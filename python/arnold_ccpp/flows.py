"""The chaotic flows that can drive the robot's heading: the paper's Arnold flow and the systems a
decade of chaotic-coverage papers used in its place (Lorenz, Chen, Lü, Rössler, Chua, Sprott), each
with its standard chaotic parameters as defaults, plus a user's flow given as Python callables.

Every flow is a frozen dataclass; ``ChaoticRobot(flow=...)`` drives the robot with it. The core
holds the equations, their Jacobians, how a start seeds each flow and its default heading
variable and time scale (docs/flows.md); ``flow.rhs(u)`` and ``flow.jacobian(u)`` evaluate them.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from . import _arnold
from . import _validate as v


class _Flow:
    """What every flow shares: the native spec, evaluation, defaults, pickling."""

    _NAME: str = ""
    _FIELDS: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in self._FIELDS:
            object.__setattr__(self, name, v.real(name, getattr(self, name)))
        _ = self._spec

    def __getstate__(self) -> dict[str, Any]:
        return {k: x for k, x in self.__dict__.items() if k != "_spec"}

    def _native_params(self) -> list[float]:
        return [getattr(self, n) for n in self._FIELDS]

    @functools.cached_property
    def _spec(self) -> _arnold.FlowSpec:
        return _arnold.FlowSpec(self._NAME, self._native_params())

    @property
    def name(self) -> str:
        """The flow's short name (``"lorenz"``, ...), as reports print it."""
        return self._spec.name

    @property
    def default_heading(self) -> str:
        """The flow variable that drives the robot's heading unless the robot says otherwise."""
        return self._spec.default_heading

    @property
    def default_time_scale(self) -> float:
        """Flow-time units per robot-time unit unless the robot says otherwise."""
        return self._spec.default_time_scale

    @property
    def fixed_state(self) -> tuple[float, float, float]:
        """The initial state of ``arnold_state="fixed"``."""
        return self._spec.fixed_state

    def seed(self, start: tuple[float, float]) -> tuple[float, float, float]:
        """The initial state a robot starting at ``start`` gets with ``arnold_state="start"``."""
        return self._spec.seed(v.point("start", start))

    def rhs(self, u: Sequence[float]) -> np.ndarray:
        """The vector field at ``u = (x, y, z)``: float64 ``(3,)``."""
        return np.asarray(self._spec.rhs(_triple("u", u)), dtype=np.float64)

    def jacobian(self, u: Sequence[float]) -> np.ndarray:
        """The Jacobian ``∂f_i/∂u_k`` at ``u``: float64 ``(3, 3)``."""
        return np.asarray(self._spec.jacobian(_triple("u", u)), dtype=np.float64)

    def params(self) -> dict[str, Any]:
        """The parameters, for reports (JSON-ready)."""
        return {"system": self.name, **{n: getattr(self, n) for n in self._FIELDS}}


def _triple(name: str, u: Any) -> tuple[float, float, float]:
    if isinstance(u, str | bytes):
        raise TypeError(f"{name} must be a triple (x, y, z) of numbers")
    items = tuple(u)
    if len(items) != 3:
        raise v.ParameterError(f"invalid {name} = {u!r}: expected a triple (x, y, z)")
    a, b, c = (v.real(f"{name}[{i}]", x) for i, x in enumerate(items))
    return (a, b, c)


@dataclass(frozen=True)
class Arnold(_Flow):
    """The Arnold (ABC) flow ``x' = A sin z + C cos y``, ``y' = B sin x + A cos z``,
    ``z' = C sin y + B cos x`` (paper Eq. 1). The defaults are the paper's chaotic (1, 0.5, 0.5).
    Heading z, time scale 1, seeded by ``(xr0, yr0, 0)`` (the flow is 2π-periodic)."""

    a: float = 1.0
    b: float = 0.5
    c: float = 0.5

    _NAME = "arnold"
    _FIELDS = ("a", "b", "c")

    def params(self) -> dict[str, Any]:
        return {"system": "arnold", "a": self.a, "b": self.b, "c": self.c}


@dataclass(frozen=True)
class Lorenz(_Flow):
    """The Lorenz system ``x' = σ(y − x)``, ``y' = x(ρ − z) − y``, ``z' = xy − βz`` (Lorenz,
    J. Atmos. Sci. 20, 1963) at its classic chaotic (10, 28, 8/3): exponents (0.906, 0, −14.57)
    (Sprott, *Chaos and Time-Series Analysis*, 2003), summing exactly to −(σ + 1 + β). Li et al.
    (IJARS 13, 2016) drove a robot with it and bounded it by mirror mapping."""

    sigma: float = 10.0
    rho: float = 28.0
    beta: float = 8.0 / 3.0

    _NAME = "lorenz"
    _FIELDS = ("sigma", "rho", "beta")


@dataclass(frozen=True)
class Chen(_Flow):
    """The Chen system ``x' = a(y − x)``, ``y' = (c − a)x − xz + cy``, ``z' = xy − bz`` (Chen and
    Ueta, IJBC 9, 1999) at (35, 3, 28): λ₁ ≈ 2.03, exponents summing exactly to c − a − b. Curiac
    and Volosencu (Math. Probl. Eng. 2012) mixed Lorenz and Chen segments for patrols."""

    a: float = 35.0
    b: float = 3.0
    c: float = 28.0

    _NAME = "chen"
    _FIELDS = ("a", "b", "c")


@dataclass(frozen=True)
class Lu(_Flow):
    """The Lü system ``x' = a(y − x)``, ``y' = −xz + cy``, ``z' = xy − bz`` (Lü and Chen, IJBC 12,
    2002), between Lorenz and Chen, at (36, 3, 20); the exponents sum exactly to c − a − b."""

    a: float = 36.0
    b: float = 3.0
    c: float = 20.0

    _NAME = "lu"
    _FIELDS = ("a", "b", "c")


@dataclass(frozen=True)
class Rossler(_Flow):
    """The Rössler system ``x' = −y − z``, ``y' = x + ay``, ``z' = b + z(x − c)`` (Rössler, Phys.
    Lett. A 57, 1976) at (0.2, 0.2, 5.7): exponents (0.0714, 0, −5.39) (Sprott 2003); their sum is
    the time average of the divergence a + x − c. CACOC (Rosalie et al. 2018) used its return map."""

    a: float = 0.2
    b: float = 0.2
    c: float = 5.7

    _NAME = "rossler"
    _FIELDS = ("a", "b", "c")


@dataclass(frozen=True)
class Chua(_Flow):
    """Chua's circuit ``x' = α(y − x − g(x))``, ``y' = x − y + z``, ``z' = −βy``.

    ``diode="piecewise-linear"`` (default): ``g(x) = m1 x + (m0 − m1)(|x + 1| − |x − 1|)/2``, the
    double scroll (Matsumoto, Chua and Komuro, IEEE Trans. CAS 32, 1985) at α = 15.6, β = 28,
    m0 = −8/7, m1 = −5/7. ``diode="cubic"``: the smooth ``g(x) = c3 x³ + c1 x`` (Huang, Pivka, Wu
    and Franz, IJBC 6, 1996: x³/16 − 7x/6, i.e. ``x' = α(y − x³/16 + x/6)``). Volos et al. drove
    robots with double-scroll circuits. The exponents sum to the time average of the divergence
    ``−α(1 + g'(x)) − 1``.
    """

    alpha: float = 15.6
    beta: float = 28.0
    diode: Literal["piecewise-linear", "cubic"] = "piecewise-linear"
    m0: float = -8.0 / 7.0
    m1: float = -5.0 / 7.0
    c3: float = 1.0 / 16.0
    c1: float = -7.0 / 6.0

    _FIELDS = ("alpha", "beta", "m0", "m1", "c3", "c1")

    def __post_init__(self) -> None:
        if self.diode not in ("piecewise-linear", "cubic"):
            raise v.ParameterError(
                f"invalid diode = {self.diode!r}: expected 'piecewise-linear' or 'cubic'"
            )
        super().__post_init__()

    def _native_params(self) -> list[float]:
        if self.diode == "cubic":
            return [self.alpha, self.beta, self.c3, self.c1]
        return [self.alpha, self.beta, self.m0, self.m1]

    @functools.cached_property
    def _spec(self) -> _arnold.FlowSpec:
        name = "chua-cubic" if self.diode == "cubic" else "chua"
        return _arnold.FlowSpec(name, self._native_params())

    def params(self) -> dict[str, Any]:
        keys = ("c3", "c1") if self.diode == "cubic" else ("m0", "m1")
        return {"system": self.name, "alpha": self.alpha, "beta": self.beta,
                "diode": self.diode, **{k: getattr(self, k) for k in keys}}  # fmt: skip


@dataclass(frozen=True)
class Sprott(_Flow):
    """One of Sprott's simplest dissipative chaotic flows (Sprott, Phys. Rev. E 50, R647, 1994):
    case ``"B"`` ``x' = yz``, ``y' = x − y``, ``z' = 1 − xy`` (λ₁ = 0.210) or ``"C"``
    ``x' = yz``, ``y' = x − y``, ``z' = 1 − x²`` (λ₁ = 0.163); both have divergence −1, so the
    exponents sum to −1 exactly."""

    case: Literal["B", "C"] = "B"

    def __post_init__(self) -> None:
        if not isinstance(self.case, str) or self.case.upper() not in ("B", "C"):
            raise v.ParameterError(f"invalid case = {self.case!r}: expected 'B' or 'C'")
        object.__setattr__(self, "case", self.case.upper())
        _ = self._spec

    @functools.cached_property
    def _spec(self) -> _arnold.FlowSpec:
        return _arnold.FlowSpec(f"sprott-{self.case.lower()}", [])

    def params(self) -> dict[str, Any]:
        return {"system": "sprott", "case": self.case}


@dataclass(frozen=True)
class UserFlow(_Flow):
    """A flow of your own: ``rhs(x, y, z) -> (fx, fy, fz)`` and optionally
    ``jacobian(x, y, z) -> 3 × 3`` (else central differences of ``rhs``), plain Python callables.

    Every capability works with it, about 50-100x slower than a shipped flow: the core calls back
    into Python (holding the GIL, so serially) once per right-hand-side evaluation. A start seeds
    ``reference + radius ⊙ (sin xr0, sin yr0, 0)``; ``arnold_state="fixed"`` is ``reference``. An
    exception in a callable, a result that is not three numbers, or a flow that diverges ends the
    integration with ``NonFiniteError`` at the step where it happened; for a callable's failure
    the message names the callable, the state and the exception (also the error's
    ``__cause__``). Ctrl-C inside a callable stays ``KeyboardInterrupt``.
    """

    rhs_fn: Callable[[float, float, float], Sequence[float]] = field(compare=True)
    jacobian_fn: Callable[[float, float, float], Sequence[Sequence[float]]] | None = None
    reference: tuple[float, float, float] = (0.1, 0.1, 0.1)
    radius: tuple[float, float] = (1.0, 1.0)
    heading: Literal["x", "y", "z"] = "z"
    time_scale: float = 1.0
    label: str = "user"

    def __post_init__(self) -> None:
        if not callable(self.rhs_fn):
            raise TypeError(f"rhs_fn must be callable, got {type(self.rhs_fn).__name__}")
        if self.jacobian_fn is not None and not callable(self.jacobian_fn):
            raise TypeError(
                f"jacobian_fn must be callable or None, got {type(self.jacobian_fn).__name__}"
            )
        object.__setattr__(self, "reference", _triple("reference", self.reference))
        r = v.point("radius", self.radius)
        object.__setattr__(self, "radius", r)
        if self.heading not in ("x", "y", "z"):
            raise v.ParameterError(f"invalid heading = {self.heading!r}: expected 'x', 'y' or 'z'")
        object.__setattr__(self, "time_scale", v.real("time_scale", self.time_scale, positive=True))
        out = self.rhs_fn(*self.reference)
        try:
            ok = len(out) == 3 and all(math.isfinite(float(x)) for x in out)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise v.ParameterError(
                f"invalid rhs_fn: at the reference state it returned {out!r}; expected three "
                "finite numbers (fx, fy, fz)"
            )
        _ = self._spec

    @functools.cached_property
    def _spec(self) -> _arnold.FlowSpec:
        return _arnold.FlowSpec(
            "user", [*self.reference, *self.radius], self.rhs_fn, self.jacobian_fn
        )

    @property
    def default_heading(self) -> str:
        return self.heading

    @property
    def default_time_scale(self) -> float:
        return self.time_scale

    def params(self) -> dict[str, Any]:
        return {"system": "user", "label": self.label, "reference": list(self.reference),
                "radius": list(self.radius)}  # fmt: skip


#: The flow classes by the names the command line and reports use.
FLOWS: dict[str, Callable[[], Flow]] = {
    "arnold": Arnold,
    "lorenz": Lorenz,
    "chen": Chen,
    "lu": Lu,
    "rossler": Rossler,
    "chua": Chua,
    "chua-cubic": functools.partial(Chua, diode="cubic"),
    "sprott-b": functools.partial(Sprott, "B"),
    "sprott-c": functools.partial(Sprott, "C"),
}

#: Every flow class, for isinstance checks.
Flow = Arnold | Lorenz | Chen | Lu | Rossler | Chua | Sprott | UserFlow


def flow_by_name(name: str, **params: float) -> Flow:
    """The shipped flow called ``name`` (a key of :data:`FLOWS`), at its standard chaotic
    parameters unless ``params`` sets some: ``flow_by_name("lorenz", rho=28.0)``."""
    if name not in FLOWS:
        raise v.ParameterError(f"invalid flow = {name!r}: expected one of {', '.join(FLOWS)}")
    make = FLOWS[name]
    accepted = [k for k in make().params() if k not in ("system", "diode", "case")]
    unknown = [k for k in params if k not in accepted]
    if unknown:
        raise v.ParameterError(
            f"invalid parameter {unknown[0]!r} of flow {name!r}: "
            + (f"expected {', '.join(accepted)}" if accepted else "it has no parameters")
        )
    return make(**params)


def make_flow(
    name: str | None = None,
    params: Mapping[str, float] | None = None,
    arnold: Mapping[str, float] | None = None,
    *,
    spell: Callable[[str], str] = str,
    params_name: str = "flow_params",
) -> Flow:
    """The flow a command line or a spec file describes: ``name`` (default ``"arnold"``) with
    ``params``, and the Arnold flow's ``a``, ``b``, ``c`` given on their own in ``arnold``
    (refused with another flow). ``spell`` and ``params_name`` name the options in errors."""
    name = "arnold" if name is None else name
    merged = dict(params or {})
    given = {k: x for k, x in (arnold or {}).items() if x is not None}
    if given and name != "arnold":
        raise v.ParameterError(
            f"invalid {' '.join(spell(k) for k in given)} with flow {name!r}: "
            f"{', '.join(spell(k) for k in 'abc')} are the Arnold flow's; give {name}'s "
            f"parameters as {params_name}"
        )
    merged.update(given)
    return flow_by_name(name, **merged)
