"""The TOML file that describes a study for ``arnold-ccpp study`` (docs/studies.md#the-spec-file).

```toml
[study]                      # every key optional
starts = 4                   # a count of seeded random starts, or [[x, y], ...]
seed = 2019
keys = [1, 2]                # ints or strings (reproducible studies); key_files = ["k.bin"]
targets = [0.9]              # default: the workplace's (0.90 rectangle, 0.99 map)
cell = 0.5                   # for map files and polygons
robot_radius = 0.2
safety_margin = 0.04         # beyond the radius (default: the maps')
max_iterations = 20000
metrics = ["coverage", "length_to_target"]

[[workplaces]]
map = "maps/door/map.yaml"   # relative to this file; or polygon = "field.geojson",
label = "door"               # or wkt = "POLYGON ((...))", or rectangle = [20, 20, 1]
cell = 0.5                   # per workplace, optional (robot_radius, safety_margin too)

[[planners]]
type = "greedy"              # greedy, nearest, mirror, random_walk, sweep; or
# class = "my_package.module:MyPlanner"
# other keys are the planner's constructor arguments; robot = {speed = 1.0, a = 1.0, ...} or
# robot = {flow = "lorenz", flow_params = {rho = 30.0}, heading = "z", time_scale = 0.0125}
```
"""

from __future__ import annotations

import importlib
import os
import tomllib
from collections.abc import Mapping
from typing import Any

from ..errors import ParameterError

#: ``type`` in a ``[[planners]]`` table → the class in :mod:`arnold_ccpp`.
PLANNER_TYPES = {
    "greedy": "Greedy",
    "nearest": "Nearest",
    "mirror": "Mirror",
    "random_walk": "RandomWalk",
    "random walk": "RandomWalk",
    "sweep": "Sweep",
    "boustrophedon": "Sweep",
}
_OPTION_KEYS = ("max_iterations", "spacing", "horizon", "max_tasks", "max_memory")
_STUDY_KEYS = {"starts", "seed", "keys", "key_files", "targets", "cell", "robot_radius",
               "safety_margin", "metrics", *_OPTION_KEYS}  # fmt: skip
_ROBOT_SYSTEM = ("a", "b", "c")


def load_spec(path: str | os.PathLike[str]) -> Any:
    """The :class:`~arnold_ccpp.Study` a TOML spec file describes (see the module
    documentation). Raises ParameterError naming the file and the entry for a bad spec, OSError
    for a missing file."""
    from .study import Study

    where = os.fspath(path)
    with open(where, "rb") as fh:
        try:
            doc = tomllib.load(fh)
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"invalid spec {where!r}: not TOML ({exc})") from None
    base = os.path.dirname(os.path.abspath(where))
    unknown = set(doc) - {"study", "workplaces", "planners"}
    if unknown:
        raise ParameterError(
            f"invalid spec {where!r}: unknown table {sorted(unknown)[0]!r}; expected [study], "
            "[[workplaces]] and [[planners]]"
        )
    st = _table(doc.get("study", {}), f"{where}: [study]")
    bad = set(st) - _STUDY_KEYS
    if bad:
        raise ParameterError(
            f"invalid spec {where!r}: unknown [study] key {sorted(bad)[0]!r}; expected some of "
            f"{', '.join(sorted(_STUDY_KEYS))}"
        )
    cell, radius = st.get("cell", 0.5), st.get("robot_radius", 0.2)
    workplaces = _entries(doc, "workplaces", where)
    planners = _entries(doc, "planners", where)
    margin = st.get("safety_margin")
    ws = [_pair(*_workplace(w, base, f"{where}: workplaces[{i}]", cell, radius, margin))
          for i, w in enumerate(workplaces)]  # fmt: skip
    pl = [_pair(*_planner(p, f"{where}: planners[{i}]")) for i, p in enumerate(planners)]
    keys: list[Any] | None = list(st["keys"]) if "keys" in st else None
    if "key_files" in st:
        from ..keys import read_key

        keys = (keys or []) + [read_key(_rel(base, f)) for f in st["key_files"]]
    starts = st.get("starts", 4)
    if isinstance(starts, list):
        starts = [tuple(s) for s in starts]
    return Study(
        workplaces=ws, planners=pl, starts=starts, keys=keys, targets=st.get("targets"),
        metrics=st.get("metrics"), seed=st.get("seed", 2019),
        maps={"cell": cell, "robot_radius": radius, "safety_margin": st.get("safety_margin")},
        options={k: st.get(k) for k in _OPTION_KEYS},
    )  # fmt: skip


def _pair(label: str | None, entry: Any) -> Any:
    """A Study entry: ``(label, entry)`` when labelled, else the entry (named by the Study)."""
    return entry if label is None else (str(label), entry)


def _table(x: Any, where: str) -> dict[str, Any]:
    if not isinstance(x, Mapping):
        raise ParameterError(f"invalid spec {where}: expected a table")
    return dict(x)


def _entries(doc: Mapping[str, Any], name: str, where: str) -> list[dict[str, Any]]:
    items = doc.get(name)
    if not isinstance(items, list) or not items:
        raise ParameterError(f"invalid spec {where!r}: expected at least one [[{name}]] table")
    return [_table(x, f"{where!r}: {name}") for x in items]


def _rel(base: str, p: str) -> str:
    return p if os.path.isabs(p) else os.path.join(base, p)


def _workplace(
    w: dict[str, Any], base: str, where: str, cell: float, radius: float, margin: float | None
) -> tuple[str | None, Any]:
    from ..workplace import Workplace

    label = w.pop("label", None)
    kinds = [k for k in ("map", "polygon", "wkt", "rectangle") if k in w]
    if len(kinds) != 1:
        raise ParameterError(
            f"invalid spec {where}: expected exactly one of map, polygon, wkt, rectangle"
        )
    kind = kinds[0]
    value = w.pop(kind)
    c, r = w.pop("cell", cell), w.pop("robot_radius", radius)
    m = w.pop("safety_margin", margin)
    opts = {} if m is None else {"safety_margin": m}
    if w:
        raise ParameterError(f"invalid spec {where}: unknown key {sorted(w)[0]!r}")
    if kind == "rectangle":
        if not (isinstance(value, list) and len(value) in (2, 3)):
            raise ParameterError(
                f"invalid spec {where}: rectangle = {value!r}; expected [width, height, cell]"
            )
        sides = [*value, c][:3]
        return label, Workplace(float(sides[0]), float(sides[1]), float(sides[2]))
    if kind == "wkt":
        return label, Workplace.from_polygon(value, c, r, **opts)
    p = _rel(base, str(value))
    if not os.path.isfile(p):
        raise ParameterError(f"invalid spec {where}: {kind} = {value!r}: no such file ({p})")
    if kind == "map":
        return label, Workplace.from_ros_map(p, c, r, **opts)
    return label, Workplace.from_polygon(p, c, r, **opts)


def _planner(p: dict[str, Any], where: str) -> tuple[str | None, Any]:
    import arnold_ccpp

    label = p.pop("label", None)
    if ("type" in p) == ("class" in p):
        raise ParameterError(
            f"invalid spec {where}: expected type = one of {', '.join(sorted(PLANNER_TYPES))}, "
            "or class = 'module:Class'"
        )
    if "type" in p:
        t = p.pop("type")
        if t not in PLANNER_TYPES:
            raise ParameterError(
                f"invalid spec {where}: type = {t!r}; expected one of "
                f"{', '.join(sorted(PLANNER_TYPES))}"
            )
        cls = getattr(arnold_ccpp, PLANNER_TYPES[t], None)
        if cls is None:
            raise ParameterError(
                f"invalid spec {where}: type = {t!r}: this arnold-ccpp has no "
                f"{PLANNER_TYPES[t]} planner"
            )
    else:
        ref = str(p.pop("class"))
        mod, _, name = ref.partition(":")
        try:
            cls = getattr(importlib.import_module(mod), name)
        except (ImportError, AttributeError, ValueError) as exc:
            raise ParameterError(
                f"invalid spec {where}: class = {ref!r}: cannot import it ({exc}); expected "
                "'package.module:Class'"
            ) from None
    if isinstance(p.get("robot"), Mapping):
        p["robot"] = _robot(dict(p["robot"]), where)
    try:
        return label, cls(**p)
    except TypeError as exc:
        raise ParameterError(f"invalid spec {where}: {exc}") from None


def _robot(r: dict[str, Any], where: str) -> Any:
    from ..flows import make_flow
    from ..robot import ChaoticRobot

    arnold = {k: r.pop(k) for k in _ROBOT_SYSTEM if k in r}
    try:
        params = r.pop("flow_params", None)
        if params is not None and not isinstance(params, Mapping):
            raise ParameterError(f"invalid flow_params = {params!r}: expected a table")
        flow = make_flow(r.pop("flow", None), params, arnold)
        return ChaoticRobot(flow=flow, **r)
    except (TypeError, ParameterError) as exc:
        raise ParameterError(f"invalid spec {where}: robot: {exc}") from None
