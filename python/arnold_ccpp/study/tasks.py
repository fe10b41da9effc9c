"""A study's tasks: one plan of one planner on one workplace from one start, with one key and one
target, and the function a worker runs on it.

A task is plain data: the workplace travels as what makes it (a rectangle's sides; a map's file
contents; a polygon's geometry), the planner as its picklable object, the key as its bytes. Its id
is a hash of the workplace digest, the planner's name and parameters, the start, the key's
fingerprint, the target, the plan options, the metrics chosen and the package version, so the same task has the same
id on every machine and every run.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
import json
import math
import os
import pickle
import signal
import tempfile
import threading
import time
import traceback
import zlib
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import _io
from .._version import __version__
from ..errors import ParameterError
from ..keys import Key, fingerprint
from ..workplace import Workplace

#: The metrics of :func:`arnold_ccpp.measure` a row can hold (its scalar row, without the
#: planner's name, the target and the generator's Lyapunov exponent, which a study does not
#: estimate).
METRICS: tuple[str, ...] = (
    "coverage",
    "reached",
    "iterations",
    "length",
    "iterations_to_target",
    "length_to_target",
    "revisits",
    "evenness_cv",
    "transition_entropy",
    "hit_rate_velocity",
    "hit_rate_markov",
    "hit_rate",
    "spacing",
    "horizon",
    "turns",
    "turning",
    "collisions",
    "transit_share",
)
#: Metrics computed only when asked for in ``metrics=``: ``lyapunov``, the largest Lyapunov
#: exponent of the path's generator, from the planner's ``generator_lyapunov(plan)`` (None for a
#: planner without one); it integrates the flow from every section's start, so it is slow.
OPTIONAL_METRICS: tuple[str, ...] = ("lyapunov",)
#: Columns that differ from run to run (wall times, where it ran); row equality excludes them.
WALL_COLUMNS: tuple[str, ...] = ("seconds", "measure_seconds", "worker", "traceback")
#: The row's status when the task raised.
ERROR = "error"


def canonical(value: Any) -> str:
    """``value`` as canonical JSON (sorted keys, no spaces; floats by ``repr``, NumPy scalars and
    arrays as lists), the text the ids hash."""
    return json.dumps(
        _io.plain(value, _refuse_keys), sort_keys=True, separators=(",", ":"), allow_nan=True
    )


def _refuse_keys(value: Any) -> None:
    if isinstance(value, Key):
        raise TypeError("a key must never be part of an id or a row; use its fingerprint")


def _hash(text: str, size: int = 10) -> str:
    return hashlib.blake2b(
        text.encode("utf-8"), digest_size=size, person=b"arnold-study"
    ).hexdigest()


# Workplaces as plain data -----------------------------------------------------------------------


@dataclass(frozen=True)
class WorkplaceSource:
    """What makes a workplace, as plain data a worker rebuilds it from.

    ``kind`` is ``"rectangle"`` (``data``: width, height, cell), ``"ros_map"`` (``data``: the
    YAML's and the image's file names and zlib-compressed bytes), ``"polygon"`` (``data``: the geometry as WKT or
    GeoJSON text or a GeoJSON dict), ``"pickle"`` (a pickled workplace, for those made another
    way) or ``"array"`` (a map workplace that does not pickle, as its pixels). ``digest`` is :func:`workplace_digest` of the workplace the parent built, which the
    worker checks its rebuilt one against.
    """

    kind: str
    data: Any
    digest: str
    cell: float = 0.5
    robot_radius: float = 0.0
    options: Mapping[str, Any] = field(default_factory=dict)

    def build(self) -> Workplace:
        """The workplace (rebuilt once per process and cached by digest)."""
        ws = _BUILT.get(self.digest)
        if ws is None:
            ws = self._build()
            got = workplace_digest(ws)
            if got != self.digest:
                raise RuntimeError(
                    f"the workplace rebuilt in the worker differs from the study's (digest {got} "
                    f"!= {self.digest}): a different arnold-ccpp version on the worker?"
                )
            if len(_BUILT) >= _MAX_BUILT:
                _BUILT.pop(next(iter(_BUILT)))
            _BUILT[self.digest] = ws
        return ws

    def _build(self) -> Workplace:
        if self.kind == "rectangle":
            return Workplace(**self.data)
        if self.kind == "ros_map":
            with tempfile.TemporaryDirectory(prefix="arnold-study-") as tmp:
                for name, content in self.data["files"].items():
                    Path(tmp, name).write_bytes(zlib.decompress(content))
                return Workplace.from_ros_map(
                    os.path.join(tmp, self.data["yaml"]), self.cell, self.robot_radius,
                    **self.options,
                )  # fmt: skip
        if self.kind == "polygon":
            return Workplace.from_polygon(self.data, self.cell, self.robot_radius, **self.options)
        if self.kind == "array":
            d = self.data
            occ = np.frombuffer(zlib.decompress(d["occupancy"]), dtype=np.int8)
            return Workplace.from_array(occ.reshape(d["shape"]), d["resolution"],
                                        tuple(d["origin"]), self.cell, self.robot_radius,
                                        **self.options)  # fmt: skip
        if self.kind == "pickle":
            ws = pickle.loads(self.data)
            if not isinstance(ws, Workplace):
                raise TypeError(f"a pickled workplace unpickled to {type(ws).__name__}")
            return ws
        raise ValueError(f"unknown workplace kind {self.kind!r}")


_BUILT: dict[str, Workplace] = {}
_MAX_BUILT = 16


def remember(source: WorkplaceSource, ws: Workplace) -> None:
    """Makes ``source.build()`` in this process return ``ws`` itself (the workplace the study was
    given, whose candidate sets may already be built) instead of rebuilding it."""
    if len(_BUILT) >= _MAX_BUILT and source.digest not in _BUILT:
        _BUILT.pop(next(iter(_BUILT)))
    _BUILT[source.digest] = ws


def workplace_digest(ws: Workplace) -> str:
    """A digest of everything that makes ``ws`` plan as it does: its parameters without where it
    was read from (a map's pixels enter through its own digest)."""
    params = {k: x for k, x in ws.params().items() if k != "source"}
    return _hash(canonical(params), 8)


def _ros_files(yaml_path: str, image: str | None = None) -> dict[str, Any]:
    """A ROS map's YAML and image as zlib-compressed bytes, the YAML rewritten to name the image
    beside it."""
    y = Path(yaml_path)
    text = y.read_text(encoding="utf-8")
    if image is None:
        image = _yaml_image(text, yaml_path)
    img = Path(image)
    if not img.is_absolute() and not img.exists():
        img = y.parent / img
    if not img.is_file():
        raise ParameterError(
            f"invalid workplaces entry {yaml_path!r}: its image {image!r} is not a file (looked "
            f"for {os.path.abspath(img)!r}); fix the YAML's image field or put the image beside it"
        )
    lines = [
        f"image: {img.name}" if ln.lstrip().startswith("image:") else ln for ln in text.splitlines()
    ]
    name = y.name if y.name != img.name else "map.yaml"
    # Compressed: every task carries them, and map images are mostly runs of one value.
    return {
        "yaml": name,
        "files": {
            name: zlib.compress(("\n".join(lines) + "\n").encode()),
            img.name: zlib.compress(img.read_bytes()),
        },
    }


def _yaml_image(text: str, where: str) -> str:
    for ln in text.splitlines():
        s = ln.strip()
        if s.startswith("image:"):
            return s.split(":", 1)[1].strip().strip("'\"")
    raise ParameterError(f"invalid workplace {where!r}: the map YAML has no image field")


def workplace_source(
    ws: Any, *, cell: float, robot_radius: float, safety_margin: float | None = None
) -> tuple[Workplace, WorkplaceSource, str]:
    """``(workplace, source, label)`` for one entry of a study's ``workplaces``: a
    :class:`~arnold_ccpp.Workplace`, a map file (``.yaml``: a ROS map; ``.geojson``, ``.json``,
    ``.wkt``: a polygon) or a polygon (WKT or GeoJSON text, a GeoJSON dict, an object with
    ``__geo_interface__``). Files and polygons take ``cell``, ``robot_radius`` and
    ``safety_margin`` (None: the maps' default)."""
    from ..maps import MapWorkplace

    data: Any
    built: Workplace
    # The map options beyond cell and radius (a map workplace's own, else the study's).
    opts: dict[str, Any] = {} if safety_margin is None else {"safety_margin": safety_margin}
    if isinstance(ws, MapWorkplace):
        if hasattr(ws, "safety_margin"):
            opts = {"safety_margin": ws.safety_margin}
        src = dict(ws.source)
        if src.get("type") == "ros_map" and os.path.exists(str(src.get("yaml", ""))):
            built = ws
            data = _ros_files(str(src["yaml"]), src.get("image"))
            kind, cell, radius = "ros_map", ws.cell, ws.robot_radius
            label = _file_label(str(src["yaml"]))
        else:
            built, cell, radius, label = ws, ws.cell, ws.robot_radius, f"map-{ws.digest[:8]}"
            try:
                kind, data = "pickle", pickle.dumps(ws)
            except (TypeError, pickle.PicklingError):
                # Its pixels, as an occupancy array (the classes exactly: 0, 100, -1).
                lut = np.array([0, 100, -1], dtype=np.int8)
                occ = np.ascontiguousarray(lut[ws.pixel_classes()])
                kind = "array"
                data = {"occupancy": zlib.compress(occ.tobytes()), "shape": list(occ.shape),
                        "resolution": ws.resolution, "origin": list(ws.origin)}  # fmt: skip
    elif isinstance(ws, Workplace):
        built, kind, data = ws, "rectangle", dict(ws.params())
        cell, radius = ws.cell, 0.0
        label = f"{ws.width:g}x{ws.height:g}-cell{ws.cell:g}"
    elif _looks_like_file(ws) and not _is_file(ws):
        path = os.fspath(ws)
        raise ParameterError(
            f"invalid workplaces entry {path!r}: no such file (looked for "
            f"{os.path.abspath(path)!r}); expected an existing map file (.yaml ROS map; .geojson, "
            ".json or .wkt polygon)"
        )
    elif isinstance(ws, str | os.PathLike) and _is_file(ws):
        path = os.fspath(ws)
        label = _file_label(path)
        cell, radius = cell, robot_radius
        if path.lower().endswith((".yaml", ".yml")):
            kind, data = "ros_map", _ros_files(path)
            built = Workplace.from_ros_map(path, cell, robot_radius, **opts)
        else:
            kind, data = "polygon", Path(path).read_text(encoding="utf-8")
            built = Workplace.from_polygon(data, cell, robot_radius, **opts)
    elif isinstance(ws, str | Mapping) or hasattr(ws, "__geo_interface__"):
        geometry = ws if isinstance(ws, str | Mapping) else dict(ws.__geo_interface__)
        if isinstance(geometry, Mapping):
            geometry = json.loads(json.dumps(geometry))  # plain dicts and lists
        try:
            built = Workplace.from_polygon(geometry, cell, robot_radius, **opts)
        except (ParameterError, TypeError) as exc:
            raise ParameterError(
                f"invalid workplaces entry {_short(ws)}: not a Workplace, an existing map file or "
                f"a polygon ({exc})"
            ) from None
        kind, data, cell, radius = "polygon", geometry, cell, robot_radius
        label = f"polygon-{workplace_digest(built)[:8]}"
    else:
        raise ParameterError(
            f"invalid workplaces entry {_short(ws)}: expected an arnold_ccpp.Workplace, a map "
            "file (.yaml ROS map; .geojson, .json or .wkt polygon) or a polygon (WKT, GeoJSON, "
            "__geo_interface__)"
        )
    if kind in ("rectangle", "pickle"):
        opts = {}
    source = WorkplaceSource(kind, data, workplace_digest(built), cell, radius, opts)
    return built, source, label


#: The file names a study reads as maps or polygons.
MAP_SUFFIXES = (".yaml", ".yml", ".geojson", ".json", ".wkt")


def _looks_like_file(p: Any) -> bool:
    """A path object, or a string naming a map file (by its suffix) rather than holding a
    polygon."""
    if isinstance(p, os.PathLike):
        return True
    return isinstance(p, str) and "\n" not in p and p.strip().lower().endswith(MAP_SUFFIXES)


def _is_file(p: Any) -> bool:
    try:
        return os.path.isfile(os.fspath(p))
    except (TypeError, ValueError):
        return False


def _file_label(path: str) -> str:
    """``door`` for ``.../door/map.yaml``, ``field`` for ``field.geojson``."""
    p = Path(path)
    return p.parent.name if p.stem == "map" and p.parent.name else p.stem


def _short(x: Any) -> str:
    r = repr(x)
    return r if len(r) <= 80 else r[:77] + "..."


# Tasks ------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Task:
    """One plan of a study, as plain data (see the module documentation)."""

    id: str
    workplace: WorkplaceSource
    workplace_label: str
    planner: Any
    planner_name: str
    planner_params: str
    """The planner's parameters, canonical JSON."""
    start: tuple[float, float]
    start_index: int
    key: Key | None
    key_fingerprint: str | None
    target: float
    options: Mapping[str, Any]
    """Plan and metric options shared by the study's tasks: ``max_iterations``, ``metrics``,
    ``spacing``, ``horizon``."""

    def __repr__(self) -> str:
        return (
            f"Task(id={self.id!r}, workplace={self.workplace_label!r}, planner="
            f"{self.planner_name!r}, start={self.start}, key_fingerprint="
            f"{self.key_fingerprint!r}, target={self.target})"
        )


def task_id(
    workplace_digest: str,
    planner_name: str,
    planner_params: str,
    start: tuple[float, float],
    key_fingerprint: str | None,
    target: float,
    options: Mapping[str, Any],
) -> str:
    """The stable id of a task: a 20-hex-digit hash of what determines its plan and row."""
    plan_opts: dict[str, Any] = {k: options.get(k) for k in ("max_iterations", "spacing",
                                                             "horizon")}  # fmt: skip
    # The metrics a row holds (their order does not change the row).
    plan_opts["metrics"] = sorted(options.get("metrics", METRICS))
    return _hash(
        canonical(
            {
                "workplace": workplace_digest,
                "planner": {"name": planner_name, "params": json.loads(planner_params)},
                "start": [float(start[0]), float(start[1])],
                "key": key_fingerprint,
                "target": float(target),
                "options": plan_opts,
                "version": __version__,
            }
        )
    )


def make_task(
    source: WorkplaceSource,
    label: str,
    planner: Any,
    start: tuple[float, float],
    start_index: int,
    key: Key | None,
    target: float,
    options: Mapping[str, Any],
) -> Task:
    """A :class:`Task` with its id."""
    name = str(planner.name)
    params = canonical(planner.params())
    fp = None if key is None else fingerprint(key)
    tid = task_id(source.digest, name, params, start, fp, target, options)
    return Task(tid, source, label, planner, name, params, start, start_index, key, fp, target,
                dict(options))  # fmt: skip


# Running one task ----------------------------------------------------------------------------------


def _num(x: Any) -> float | None:
    return None if x is None else float(x)


def _int(x: Any) -> int | None:
    return None if x is None else int(x)


def base_row(task: Task) -> dict[str, Any]:
    """The columns a row has whatever happened: who, where, from where, with what."""
    return {
        "task_id": task.id,
        "planner": task.planner_name,
        "workplace": task.workplace_label,
        "workplace_digest": task.workplace.digest,
        "planner_params": task.planner_params,
        "start_index": task.start_index,
        "start_x": float(task.start[0]),
        "start_y": float(task.start[1]),
        "key_fingerprint": task.key_fingerprint,
        "target": float(task.target),
        "version": __version__,
    }


def plan_task(task: Task) -> tuple[Any, dict[str, Any]]:
    """Plans ``task`` in this process: ``(plan, row)``; raises what the planner raises."""
    plan, _metrics, row = measure_task(task)
    return plan, row


#: Lyapunov estimates of flow states, shared by the tasks one process runs (an estimate depends
#: only on the robot and the state, so reusing it changes no row); cleared when it grows large.
_LYAPUNOV_CACHE: dict[Any, float] = {}
_MAX_LYAPUNOV_CACHE = 100_000


def _lyapunov(planner: Any, plan: Any) -> float | None:
    f = getattr(planner, "generator_lyapunov", None)
    if not callable(f):
        return None
    if len(_LYAPUNOV_CACHE) > _MAX_LYAPUNOV_CACHE:
        _LYAPUNOV_CACHE.clear()
    try:
        takes_cache = "cache" in inspect.signature(f).parameters
    except (TypeError, ValueError):
        takes_cache = False
    return _num(f(plan, cache=_LYAPUNOV_CACHE) if takes_cache else f(plan))


def measure_task(task: Task) -> tuple[Any, Any, dict[str, Any]]:
    """Plans and measures ``task`` in this process: ``(plan, metrics, row)``, ``metrics`` the
    :class:`~arnold_ccpp.metrics.Metrics` (None when no metric is chosen); raises what the
    planner raises."""
    from ..maps import MapWorkplace
    from ..metrics import DEFAULT_HORIZON, DEFAULT_SPACING, measure

    ws = task.workplace.build()
    kw: dict[str, Any] = {"start": task.start, "target": task.target}
    if task.key is not None:
        kw["key"] = task.key
    if task.options.get("max_iterations") is not None:
        kw["max_iterations"] = task.options["max_iterations"]
    t0 = time.perf_counter()
    plan = task.planner.plan(ws, **kw)
    t1 = time.perf_counter()
    path = np.asarray(plan.path, dtype=np.float64)
    row = base_row(task)
    transit_length = _num(getattr(plan, "transit_length", None))
    row.update(
        status=str(getattr(plan, "status", "")),
        reason=str(getattr(plan, "reason", "")),
        error=None,
        plan_coverage=_num(getattr(plan, "coverage", None)),
        plan_iterations=_int(getattr(plan, "iterations", None)),
        path_length=_num(getattr(plan, "path_length", None)),
        n_points=int(path.shape[0]),
        sections=_int(_count(getattr(plan, "sections", None))),
        transits=_int(_count(getattr(plan, "transits", None))),
        transit_length=transit_length,
    )
    wanted = task.options.get("metrics", METRICS)
    for name in (*METRICS, *OPTIONAL_METRICS):
        row[name] = None
    metrics = None
    if wanted:
        lle = _lyapunov(task.planner, plan) if "lyapunov" in wanted else None
        spacing = task.options.get("spacing")
        if spacing is None:
            spacing = DEFAULT_SPACING * ws.cell if isinstance(ws, MapWorkplace) else DEFAULT_SPACING
        horizon = task.options.get("horizon") or DEFAULT_HORIZON
        metrics = measure(ws, path, planner=task.planner_name, target=task.target,
                          spacing=spacing, horizon=horizon, transit_length=transit_length,
                          lyapunov=lle)  # fmt: skip
        m = metrics.row()
        for name in wanted:
            row[name] = m[name]
    if not row["status"]:  # a planner of one's own that does not say
        reached = row["reached"]
        if reached is None:
            reached = float(ws.coverage(path)) >= task.target
        row["status"] = "reached" if reached else "not reached"
    row.update(seconds=t1 - t0, measure_seconds=time.perf_counter() - t1, worker=_worker(),
               traceback=None)  # fmt: skip
    return plan, metrics, row


def _count(x: Any) -> int | None:
    if x is None:
        return None
    return int(x) if isinstance(x, int | np.integer) else len(x)


def _worker() -> str:
    import socket

    return f"{socket.gethostname()}:{os.getpid()}"


class TaskTimeout(Exception):  # noqa: N818 (the error row's name reads as what happened)
    """A task ran longer than the study's ``timeout`` (its row is an error row)."""


def run_task(task: Task, timeout: float | None = None) -> dict[str, Any]:
    """The function a worker runs: ``task``'s row. A task that raises an ``Exception`` gives an
    error row (status ``"error"``, ``error`` = the exception's type and message, ``traceback``)
    instead of failing the study; Ctrl-C and exits propagate.

    ``timeout`` (seconds): on a process's main thread (a process pool's or Ray's worker, or
    inline), a ``SIGALRM`` timer stops a task that runs longer, in Python code or in the core
    (which checks for signals as it checks for Ctrl-C), and the row is a ``TaskTimeout`` error
    row. On other threads no timer can stop the task; the study gives up waiting instead
    (:meth:`arnold_ccpp.Study.run`)."""
    from .executors import announce

    if timeout is not None:
        announce(task.id)
    t0 = time.perf_counter()
    try:
        with _alarm(timeout):
            return plan_task(task)[1]
    except Exception as exc:
        return error_row(task, exc, time.perf_counter() - t0)


@contextlib.contextmanager
def _alarm(timeout: float | None) -> Iterator[None]:
    """Raises :class:`TaskTimeout` in this block after ``timeout`` seconds, where a timer can
    (the main thread of a process with ``SIGALRM``); elsewhere, or with None, does nothing."""
    if (timeout is None or not hasattr(signal, "setitimer")
            or threading.current_thread() is not threading.main_thread()):  # fmt: skip
        yield
        return

    def expired(_signum: int, _frame: Any) -> None:
        raise TaskTimeout(
            f"the task ran longer than timeout = {timeout:g} s and was stopped; raise the "
            "study's timeout= (or None) if the planner needs longer"
        )

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, timeout)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def error_row(task: Task, exc: BaseException, seconds: float) -> dict[str, Any]:
    """The row of a task that raised ``exc`` after ``seconds``: status ``"error"``, the exception's
    type and message, its traceback, no metrics."""
    row = base_row(task)
    row.update({name: None for name in (*METRICS, *OPTIONAL_METRICS)})
    row.update(
        status=ERROR,
        reason=f"{type(exc).__name__}: {' '.join(str(exc).split())}",
        error=type(exc).__name__,
        seconds=seconds,
        measure_seconds=0.0,
        worker=_worker(),
        traceback="".join(traceback.format_exception(exc))[-4000:],
    )
    return row


def finite_or_none(x: Any) -> Any:
    """NaN and infinities as None (Parquet and JSON keep None)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def check_names(name: str, given: Sequence[str], allowed: Sequence[str]) -> tuple[str, ...]:
    """``given`` checked against ``allowed`` (a ParameterError naming the first unknown one)."""
    out = []
    for g in given:
        if g not in allowed:
            raise ParameterError(
                f"invalid {name} entry {g!r}: expected some of {', '.join(allowed)}"
            )
        out.append(g)
    return tuple(out)
