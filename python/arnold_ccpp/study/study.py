"""A study: planners × workplaces × starts × keys × targets, expanded into tasks, run on any
executor into a resumable Parquet dataset, and summarised as ``compare`` summarises."""

from __future__ import annotations

import concurrent.futures as cf
import inspect
import json
import math
import os
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v
from .._version import __version__
from ..errors import ArnoldError, LimitError, ParameterError
from ..keys import Key, as_key
from ..workplace import Workplace
from . import storage
from .executors import running
from .tasks import (
    ERROR,
    METRICS,
    OPTIONAL_METRICS,
    Task,
    TaskTimeout,
    check_names,
    error_row,
    make_task,
    measure_task,
    run_task,
)

#: Seed of the random starts unless ``seed=`` is given (the seed ``compare`` uses).
DEFAULT_SEED = 2019
#: Most tasks one study may have unless ``options={"max_tasks": ...}`` raises it: each is a file
#: in the results folder, so a larger study is better split into several studies and folders.
MAX_TASKS = 1_000_000
#: Most memory (bytes) the paths of the tasks running at once may take unless
#: ``options={"max_memory": ...}`` raises it (see :meth:`Study.memory`).
MAX_MEMORY = 2 << 30
#: Bytes per path point a running task holds: its positions (16) and the metrics' coverage and
#: length curves (16).
BYTES_PER_POINT = 32
#: Seconds a task may run before it becomes an error row, unless ``timeout=`` is given.
DEFAULT_TIMEOUT = 3600.0
#: A task no timer could stop is given up on ``timeout + TIMEOUT_GRACE`` seconds after it began
#: (as a process pool's worker announces it, or a thread pool's future reports it).
TIMEOUT_GRACE = 5.0


class StudyError(ArnoldError):
    """Some tasks of a study did not run (the executor failed them, not the planner); a rerun
    retries them."""


@dataclass(frozen=True)
class RunReport:
    """What one :meth:`Study.run` did."""

    out: str
    tasks: int
    """Tasks of the study."""
    skipped: int
    """Already stored when the run began."""
    done: int
    """Run and stored by this run (error rows included)."""
    failed: int
    """Of ``done``, the tasks whose planner raised (stored as error rows)."""
    seconds: float
    executor: str
    abandoned: int = 0
    """Of ``failed``, the timed-out tasks left running on threads (no timer could stop them, and
    a thread cannot be stopped from outside)."""


def default_target(ws: Workplace) -> float:
    """The target a planner aims at when none is given: 0.99 of the reachable free cells on a
    map, 0.90 on a rectangle."""
    from ..maps import MapWorkplace

    return 0.99 if isinstance(ws, MapWorkplace) else 0.90


def _labelled(name: str, value: Any) -> list[tuple[str | None, Any]]:
    if isinstance(value, Mapping):
        out: list[tuple[str | None, Any]] = []
        for k, x in value.items():
            if not isinstance(k, str) or not k:
                raise ParameterError(f"invalid {name} label {k!r}: expected a non-empty str")
            out.append((k, x))
        return out
    if isinstance(value, str | bytes | os.PathLike) or not isinstance(value, Iterable):
        value = [value]
    items: list[tuple[str | None, Any]] = [
        (x[0], x[1]) if isinstance(x, tuple) and len(x) == 2 and isinstance(x[0], str)
        and not isinstance(x[1], str | int | float) else (None, x)
        for x in value
    ]  # fmt: skip
    if not items:
        raise ParameterError(f"invalid {name} = {value!r}: expected at least one")
    return items


def _check_planner(p: Any) -> Any:
    if not (hasattr(p, "name") and callable(getattr(p, "params", None))
            and callable(getattr(p, "plan", None))):  # fmt: skip
        raise ParameterError(
            f"invalid planners entry {p!r}: expected a planner object (name, params(), "
            "plan(ws, start=, target=, ...)), e.g. arnold_ccpp.Greedy()"
        )
    return p


def random_starts(ws: Workplace, n: int, seed: int = DEFAULT_SEED) -> np.ndarray:
    """``n`` seeded random starts on ``ws``, as ``compare`` draws them: uniform on a rectangle;
    on a map, clear pixel centres (without replacement) from which some coverage cell is
    reachable (fewer if the map has fewer). float64 ``(n, 2)``.

    ``Study(starts=lambda ws: np.vstack([ws.default_start(), random_starts(ws, 20)]))`` is
    ``compare``'s mission and its 20 random starts."""
    from .starts import random_starts as compare_starts

    n = v.integer("n", n, minimum=1)
    seed = v.integer("seed", seed, minimum=0)
    return compare_starts(ws, n, seed)


def uses_key(planner: Any) -> bool:
    """Whether ``planner`` draws from a key: its ``uses_key`` (or ``keyed``) attribute if it has
    one, else whether its ``plan`` takes ``key``."""
    for attr in ("uses_key", "keyed"):
        flag = getattr(planner, attr, None)
        if isinstance(flag, bool):
            return flag
    try:
        return "key" in inspect.signature(planner.plan).parameters
    except (TypeError, ValueError):
        return False


class Study:
    """Every combination of planners, workplaces, starts, keys and targets, as tasks that run on
    any executor into a resumable dataset.

    Parameters
    ----------
    workplaces : Workplace, path, polygon, or a sequence or dict (label → entry) of them
        :class:`~arnold_ccpp.Workplace` objects, map files (``.yaml`` ROS maps; ``.geojson``,
        ``.json``, ``.wkt`` polygons) or polygons (WKT, GeoJSON, ``__geo_interface__``). Files
        and polygons are read with ``cell`` and ``robot_radius``. A sequence may hold
        ``(label, entry)`` pairs; unlabelled entries are named after their file (``door`` for
        ``door/map.yaml``) or their size.
    planners : planner object, or a sequence or dict (label → planner) of them
        Objects with ``name``, ``params()`` and ``plan(ws, start=, target=, key=,
        max_iterations=)``, such as :class:`arnold_ccpp.Greedy` or one of your own.
    starts : int, sequence of points, or callable, default 4
        A count of seeded random starts per workplace (uniform on a rectangle; clear pixel
        centres with reachable cells on a map, as ``compare`` draws them), explicit ``(x, y)``
        points (None: the workplace's default start), or ``f(ws) -> (N, 2)`` points.
    keys : key or sequence of keys, optional
        Secret keys (bytes, int or str; see :mod:`arnold_ccpp.keys`). Each keyed planner runs once
        per key; planners that take no key run once. Rows carry the key's fingerprint only.
    targets : float or sequence of floats, optional
        Coverage targets in (0, 1]; None (default): the workplace's (0.90 on a rectangle, 0.99
        on a map).
    metrics : sequence of str, optional
        Which of :data:`~arnold_ccpp.study.tasks.METRICS` (those of :func:`arnold_ccpp.measure`)
        to compute; default all; ``()`` skips measuring (the plan's own columns remain).
        ``"lyapunov"`` (:data:`~arnold_ccpp.study.tasks.OPTIONAL_METRICS`, not in the default)
        adds the generator's largest Lyapunov exponent from the planner's
        ``generator_lyapunov(plan)``, as ``compare`` reports it (slow: one flow integration per
        section start).
    seed : int, default 2019
        Seed of the random starts.
    maps : mapping, optional
        How map files and polygons are read: ``cell`` (default 0.5), ``robot_radius`` (0.2) and
        ``safety_margin`` (None: the map's default).
    options : mapping, optional
        ``max_iterations`` of every plan, the metrics' ``spacing`` and ``horizon``, and the
        study's limits ``max_tasks`` (default :data:`MAX_TASKS`) and ``max_memory`` (bytes,
        default :data:`MAX_MEMORY`; see :meth:`memory`), checked before any work.
    cell, robot_radius : float, default 0.5 and 0.2 (keys of ``maps``)
        Coverage cell and robot radius (metres) of the workplaces read from files or polygons.
    safety_margin : float, optional
        Their clearance beyond the robot radius (metres; None: the maps' default).
    max_iterations : int, optional
        Passed to every planner's ``plan``.
    spacing, horizon : float, optional
        :func:`arnold_ccpp.measure`'s resampling and look-ahead (default: as ``compare``: a
        quarter of a cell on a map, 0.25 on a rectangle; Δ = 2).
    """

    def __init__(
        self,
        workplaces: Any,
        planners: Any,
        starts: int | Sequence[Any] | Callable[[Workplace], Any] = 4,
        keys: Any = None,
        targets: float | Sequence[float] | None = None,
        metrics: Sequence[str] | None = None,
        *,
        seed: int = DEFAULT_SEED,
        maps: Mapping[str, Any] | None = None,
        options: Mapping[str, Any] | None = None,
    ) -> None:
        from .tasks import remember, workplace_source

        m = _options("maps", maps, ("cell", "robot_radius", "safety_margin"))
        o = _options("options", options, ("max_iterations", "spacing", "horizon", "max_tasks",
                                            "max_memory"))  # fmt: skip
        cell, robot_radius = m.get("cell", 0.5), m.get("robot_radius", 0.2)
        safety_margin = m.get("safety_margin")
        max_iterations, spacing, horizon = (o.get(k) for k in ("max_iterations", "spacing",
                                                                 "horizon"))  # fmt: skip
        self.seed = v.integer("seed", seed, minimum=0)
        self.limits = {
            "max_tasks": v.integer("max_tasks", _given(o, "max_tasks", MAX_TASKS), minimum=1),
            "max_memory": v.integer("max_memory", _given(o, "max_memory", MAX_MEMORY),
                                    minimum=1),
        }  # fmt: skip
        cell = v.real("cell", cell, positive=True)
        robot_radius = v.real("robot_radius", robot_radius, minimum=0.0)
        if safety_margin is not None:
            safety_margin = v.real("safety_margin", safety_margin, minimum=0.0)
        self.workplaces: list[tuple[str, Workplace, Any]] = []
        labels: dict[str, str] = {}
        for label, entry in _labelled("workplaces", workplaces):
            ws, src, auto = workplace_source(
                entry, cell=cell, robot_radius=robot_radius, safety_margin=safety_margin
            )
            name = label or auto
            if name in labels and labels[name] != src.digest:
                name = f"{name}-{src.digest[:8]}"
            if name in labels:
                continue  # the same workplace twice
            labels[name] = src.digest
            self.workplaces.append((name, ws, src))
            remember(src, ws)  # tasks run in this process plan on this very object
        self.planners: list[tuple[str, Any]] = []
        seen: dict[str, str] = {}
        for label, p in _labelled("planners", planners):
            _check_planner(p)
            params = json.dumps(p.params(), sort_keys=True, default=repr)
            name = label or str(p.name)
            if name in seen and seen[name] != params:
                name = f"{name} #{len(self.planners) + 1}"
            seen[name] = params
            self.planners.append((name, p))
        if isinstance(starts, bool):
            raise ParameterError(
                f"invalid starts = {starts!r}: expected a count, points or a callable"
            )
        if isinstance(starts, int | np.integer):
            starts = v.integer("starts", starts, minimum=1)
        elif not callable(starts):
            starts = list(starts)
            if not starts:
                raise ParameterError("invalid starts = []: expected a count, points or a callable")
        self.starts = starts
        if keys is None:
            self.keys: list[Key | None] = [None]
        else:
            if isinstance(keys, bytes | bytearray | str | int | Key):
                keys = [keys]
            self.keys = [as_key(k, f"keys[{i}]") for i, k in enumerate(keys)]
            if not self.keys:
                raise ParameterError("invalid keys = []: expected at least one key, or None")
        if targets is None or isinstance(targets, int | float):
            tg = [targets]
        else:
            tg = list(targets)
        self.targets = [None if t is None else v.fraction("targets", t) for t in tg]
        self.metrics = (
            METRICS
            if metrics is None
            else check_names("metrics", metrics, (*METRICS, *OPTIONAL_METRICS))
        )
        self.options: dict[str, Any] = {
            "max_iterations": None if max_iterations is None
            else v.integer("max_iterations", max_iterations, minimum=1),
            "metrics": self.metrics,
            "spacing": None if spacing is None else v.real("spacing", spacing, positive=True),
            "horizon": None if horizon is None else v.real("horizon", horizon, positive=True),
        }  # fmt: skip
        self._tasks: list[Task] | None = None
        self.out: str | None = None

    # Expansion -----------------------------------------------------------------------------------

    def starts_of(self, ws: Workplace) -> np.ndarray:
        """The starts on ``ws``: float64 ``(N, 2)``."""
        from ..maps import default_start

        s = self.starts
        if isinstance(s, int):
            pts = random_starts(ws, s, self.seed)
        elif callable(s):
            pts = v.points("starts", s(ws))
        else:
            pts = np.array([default_start(ws) if p is None else v.point(f"starts[{i}]", p)
                            for i, p in enumerate(s)], dtype=np.float64)  # fmt: skip
        for i, p in enumerate(pts):
            ws.check_inside(f"starts[{i}]", (float(p[0]), float(p[1])))
        return pts

    def tasks(self, *, unique: bool = True) -> list[Task]:
        """The study's tasks in the order they are submitted (workplaces, targets, starts, keys,
        planners; a duplicate, such as a planner given twice, only once, unless ``unique`` is
        False: then one task per combination, as ``compare`` runs them)."""
        if unique and self._tasks is not None:
            return self._tasks
        self._check_count()
        out: dict[str, Task] = {}
        every: list[Task] = []
        for label, ws, src in self.workplaces:
            starts = self.starts_of(ws)
            for t in self.targets:
                target = default_target(ws) if t is None else t
                for i, s in enumerate(starts):
                    start = (float(s[0]), float(s[1]))
                    for key in self.keys:
                        for name, planner in self.planners:
                            k = key if uses_key(planner) else None
                            if key is not self.keys[0] and k is None:
                                continue  # a planner without a key runs once
                            # A planner with independent runs (a seeded random walk) takes the
                            # start's index, as compare does.
                            p = planner.for_run(i) if hasattr(planner, "for_run") else planner
                            task = make_task(src, label, p, start, i, k, target, self.options)
                            if name != task.planner_name:
                                task = _renamed(task, name)
                            out.setdefault(task.id, task)
                            every.append(task)
        if not unique:
            return every
        self._tasks = list(out.values())
        return self._tasks

    def __len__(self) -> int:
        return len(self.tasks())

    # Limits ----------------------------------------------------------------------------------

    def count(self) -> int:
        """The tasks the study expands into, counted without expanding them (an upper bound: a
        duplicate counts twice; a map may have fewer random starts than asked for)."""
        keyed = sum(uses_key(p) for _name, p in self.planners)
        per_start = keyed * len(self.keys) + (len(self.planners) - keyed)
        total = 0
        for _label, ws, _src in self.workplaces:
            s = self.starts
            n = s if isinstance(s, int) else len(self.starts_of(ws)) if callable(s) else len(s)
            total += n * len(self.targets) * per_start
        return total

    def _check_count(self) -> None:
        n, limit = self.count(), self.limits["max_tasks"]
        if n > limit:
            raise LimitError(
                f"the study has {n:,} tasks ({len(self.workplaces)} workplaces x starts x "
                f"{len(self.targets)} targets x {len(self.planners)} planners x {len(self.keys)} "
                f"keys), over the limit max_tasks = {limit:,} (each task is a file in the results "
                "folder): split it into several studies, each in its own folder (one per "
                "workplace or planner), or raise the limit with options={'max_tasks': N}"
            )

    def points_per_task(self) -> dict[str, int | None]:
        """The most path points a task of each planner (by label) is estimated to hold: its
        iteration guard + 1 (the study's ``max_iterations``, else the planner's, else the
        workplace's default guard for the candidate planners), capped by its ``max_points``;
        None for a planner with neither (not counted)."""
        from ..defaults import max_iterations_for

        out: dict[str, int | None] = {}
        for label, p in self.planners:
            cap = _int_attr(p, "max_points")
            guard = self.options["max_iterations"] or _int_attr(p, "max_iterations")
            worst: int | None = None
            for _lb, ws, _src in self.workplaces:
                g = guard
                if g is None and hasattr(p, "candidate_set") and hasattr(p, "max_points"):
                    g = min(max_iterations_for(ws), max(int(p.max_points) // 2, 1))
                n = None if g is None else g + 1
                if cap is not None:
                    n = cap if n is None else min(n, cap)
                if n is not None:
                    worst = n if worst is None else max(worst, n)
            out[label] = worst
        return out

    def memory(self, workers: int = 1) -> int:
        """Bytes the paths of ``workers`` tasks running at once are estimated to take: ``workers``
        × the largest :meth:`points_per_task` × :data:`BYTES_PER_POINT` (a row keeps no path, so
        finished tasks hold none)."""
        known = [n for n in self.points_per_task().values() if n is not None]
        return workers * max(known, default=0) * BYTES_PER_POINT

    def check_limits(self, workers: int = 1) -> None:
        """Refuses (:class:`LimitError`) a study over its limits, before any work: more tasks
        than ``max_tasks``, or :meth:`memory` of ``workers`` running tasks over ``max_memory``."""
        self._check_count()
        need, limit = self.memory(workers), self.limits["max_memory"]
        if need > limit:
            per = self.points_per_task()
            label = max((lb for lb in per if per[lb] is not None), key=lambda lb: per[lb] or 0)
            raise LimitError(
                f"the study's running tasks may take {need / 2**20:,.0f} MiB ({workers} at once x "
                f"{per[label]:,} path points of planner {label!r} x {BYTES_PER_POINT} bytes), over "
                f"the limit max_memory = {limit / 2**20:,.0f} MiB: run fewer at once (workers=), "
                "lower the plans' max_iterations (options={'max_iterations': N}) or raise the "
                "limit with options={'max_memory': BYTES}"
            )

    def __repr__(self) -> str:
        return (
            f"Study({len(self.workplaces)} workplaces x {len(self.planners)} planners, "
            f"{len(self)} tasks)"
        )

    # Running -------------------------------------------------------------------------------------

    def run(
        self,
        out: str | os.PathLike[str] = "results",
        executor: Any = None,
        progress: bool = True,
        *,
        workers: int | None = None,
        max_pending: int | None = None,
        retry_failed: bool = False,
        force: bool = False,
        timeout: float | None = DEFAULT_TIMEOUT,
    ) -> RunReport:
        """Runs the tasks not yet stored in ``out`` and stores each row as it finishes.

        Parameters
        ----------
        out : path, default "results"
            The dataset folder (``planner=…/workplace=…/<task id>.parquet``). A rerun skips the
            stored tasks, so an interrupted or killed study resumes where it stopped.
        executor : optional
            None or ``"processes"`` (a process pool over the cores, each worker's core threads
            set so the machine is not oversubscribed), ``"threads"``, any
            :class:`concurrent.futures.Executor`, a ``distributed.Client`` or its address
            (``"dask://HOST:PORT"``, ``"tcp://…"``), or ``"ray"`` / ``"ray://HOST:PORT"``.
        progress : bool, default True
            A ``tqdm`` bar on stderr: tasks done, failed, time left.
        workers : int, optional
            Size of the pool the study makes (default: the cores; Ray: its CPUs).
        max_pending : int, optional
            Most tasks submitted and not yet finished (default: twice the workers), so Ctrl-C
            cancels little and a huge study does not queue every task at once.
        retry_failed : bool, default False
            Rerun the tasks stored as error rows.
        force : bool, default False
            Write into a non-empty folder that is not a study's.
        timeout : float or None, default 3600
            Seconds a task may run; a longer one becomes an error row (``error`` =
            ``"TaskTimeout"``) and the study goes on. A timer (``SIGALRM``) stops it where the task
            runs on a process's main thread: a process pool's workers (Ray's and Dask's only if
            they run it there). A task no timer stopped (on threads, or a planner that swallows
            the exception) is given up on ``timeout +`` :data:`TIMEOUT_GRACE` s after it began: a
            process pool is then terminated and replaced, and its other running tasks start
            again; a thread cannot be stopped, so it runs on, and the study leaves its pool
            without waiting for it. None: no limit.

        Returns
        -------
        RunReport
            Counts of the tasks, skipped, done and failed.

        Raises
        ------
        LimitError
            The study is over its limits (:meth:`check_limits`); nothing has run.
        ParameterError
            A planner that a process pool, Dask or Ray cannot send to its workers (it does not
            pickle, or its class is defined interactively); nothing has run.
        StudyError
            Some tasks did not run because the executor failed (not the planner: a planner's
            exception is an error row); the others are stored, a rerun retries these.
        KeyboardInterrupt
            Ctrl-C: queued tasks are cancelled, the pool stopped; every stored row is whole.
        """
        root = os.fspath(out)
        if max_pending is not None:
            max_pending = v.integer("max_pending", max_pending, minimum=1)
        if timeout is not None:
            timeout = v.real("timeout", timeout, positive=True)
        if workers is not None:
            workers = v.integer("workers", workers, minimum=1)
        if executor is None or executor == "processes":
            self._check_importable()
        if not _in_process(executor):
            self._check_picklable()
        self.check_limits(_workers_of(executor, workers))
        self._prepare(root, force)
        self.out = root
        tasks = self.tasks()
        stored = storage.finished(root)
        if retry_failed and stored:
            errs = storage.read_results(root, as_="arrow", task_ids=[t.id for t in tasks])
            failed_ids = {
                tid for tid, st in zip(errs["task_id"].to_pylist(), errs["status"].to_pylist(),
                                       strict=True) if st == ERROR
            }  # fmt: skip
            stored = {k: p for k, p in stored.items() if k not in failed_ids}
        todo = [t for t in tasks if t.id not in stored]
        t0 = time.perf_counter()
        bar = _bar(len(tasks), len(tasks) - len(todo), progress)
        done = failed = 0
        lost: list[tuple[Task, BaseException]] = []
        try:
            with running(executor, workers) as eng:
                if bar is not None:
                    bar.set_description(eng.description.split(" (")[0])
                window = max_pending or 2 * eng.workers
                queue = iter(todo)
                pending: dict[cf.Future[Any], Task] = {}
                # Watched where a task's start is known: the study's process pool (its workers
                # announce it) and thread pools (their futures report it). Elsewhere only the
                # timer in the worker applies.
                known = eng.started is not None or isinstance(eng.executor, cf.ThreadPoolExecutor)
                watch = _Watch(timeout if known else None)

                def submit(task: Task) -> None:
                    fut = eng.executor.submit(run_task, task, timeout)
                    pending[fut] = task

                def fill() -> None:
                    while len(pending) < window:
                        task = next(queue, None)
                        if task is None:
                            return
                        submit(task)

                def store(task: Task, row: dict[str, Any]) -> None:
                    nonlocal done, failed
                    row["planner"], row["workplace"] = task.planner_name, task.workplace_label
                    storage.write_row(root, row)
                    done += 1
                    failed += row["status"] == ERROR
                    if bar is not None:
                        bar.update(1)
                        bar.set_postfix(failed=failed, lost=len(lost), refresh=False)

                try:
                    fill()
                    while pending:
                        ready, _ = cf.wait(list(pending), timeout=watch.poll,
                                           return_when=cf.FIRST_COMPLETED)  # fmt: skip
                        for fut in ready:
                            task = pending.pop(fut)
                            watch.forget(fut)
                            try:
                                row = fut.result()
                            except Exception as exc:  # the executor's failure, not the task's
                                lost.append((task, exc))
                                if bar is not None:
                                    bar.update(1)
                            else:
                                store(task, row)
                        for fut in watch.overdue(pending, eng.started):
                            task = pending.pop(fut)
                            watch.forget(fut)
                            fut.cancel()
                            store(task, error_row(task, TaskTimeout(watch.message()),
                                                  watch.limit))  # fmt: skip
                            if eng.restart is None:
                                watch.abandoned += 1  # a thread: it runs on
                                continue
                            # A stuck worker process: replace the pool, resubmit the others
                            # (their clocks start again).
                            others = list(pending.values())
                            for f in pending:
                                watch.forget(f)
                            pending.clear()
                            eng.restart()
                            for t in others:
                                submit(t)
                            break
                        fill()
                except BaseException:
                    for fut in pending:
                        fut.cancel()
                    raise
                desc = eng.description
                if watch.abandoned:
                    eng.close(True)  # do not wait for the threads that never returned
                    eng.close = lambda _interrupted: None
        finally:
            if bar is not None:
                bar.close()
        if lost:
            first, err = lost[0]
            raise StudyError(
                f"{len(lost)} of {len(todo)} tasks did not run (the executor failed; first: "
                f"{first!r}: {type(err).__name__}: {err}); the other rows are stored in {root!r}, "
                "rerun the study to retry"
            )
        return RunReport(root, len(tasks), len(tasks) - len(todo), done, failed,
                         time.perf_counter() - t0, desc, watch.abandoned)  # fmt: skip

    def _check_importable(self) -> None:
        """Spawned workers import each planner's class: one defined interactively cannot be."""
        import sys

        main = sys.modules.get("__main__")
        if getattr(main, "__file__", None):
            return
        for label, p in self.planners:
            if type(p).__module__ == "__main__":
                raise ParameterError(
                    f"invalid planners entry {label!r}: its class {type(p).__name__} is defined "
                    "interactively (in __main__), so the process pool's spawned workers cannot "
                    "import it; define it in a module, or pass executor='threads' or a Dask Client"
                )

    def _check_picklable(self) -> None:
        """Workers in other processes get each planner pickled: one that does not pickle (a
        lambda or an open file among its attributes, say) is refused before any work."""
        import pickle

        for label, p in self.planners:
            try:
                pickle.dumps(p)
            except Exception as exc:
                raise ParameterError(
                    f"invalid planners entry {label!r}: the planner {p!r} does not pickle "
                    f"({type(exc).__name__}: {exc}), so a process pool, Dask or Ray cannot send it "
                    "to its workers; make its attributes picklable (no lambdas, open files or "
                    "locks), or pass executor='threads'"
                ) from None

    def _prepare(self, root: str, force: bool) -> None:
        from .._io import write_json

        manifest = os.path.join(root, storage.MANIFEST)
        if os.path.exists(root):
            if not os.path.isdir(root):
                raise ParameterError(f"invalid out = {root!r}: exists and is not a folder")
            if os.listdir(root) and not os.path.exists(manifest) and not force:
                raise ParameterError(
                    f"invalid out = {root!r}: the folder is not empty and is not a study's "
                    f"(it has no {storage.MANIFEST}); give an empty or new folder, or force=True"
                )
        storage.require_pyarrow()
        os.makedirs(root, exist_ok=True)
        write_json(manifest, self.describe())

    def describe(self) -> dict[str, Any]:
        """The study as JSON-ready data (what ``_study.json`` holds): no key, fingerprints only."""
        from ..keys import fingerprint

        return {
            "package": "arnold-ccpp",
            "version": __version__,
            "tasks": len(self),
            "workplaces": [
                {
                    "label": lb,
                    "digest": src.digest,
                    "kind": src.kind,
                    "params": {k: x for k, x in ws.params().items() if k != "source"},
                }
                for lb, ws, src in self.workplaces
            ],  # fmt: skip
            "planners": [
                {"label": lb, "name": str(p.name), "params": p.params()} for lb, p in self.planners
            ],  # fmt: skip
            "starts": self.starts if isinstance(self.starts, int) else "explicit",
            "seed": self.seed,
            "keys": [None if k is None else fingerprint(k) for k in self.keys],
            "targets": self.targets,
            "options": {
                k: (list(x) if isinstance(x, tuple) else x) for k, x in self.options.items()
            },  # fmt: skip
        }

    def run_inline(
        self, *, plans: bool = False, progress: Callable[[int, int], object] | None = None
    ) -> list[Any]:
        """Runs every task in this process, in order, without storing anything: the rows
        (``plans=True``: ``(row, plan)`` pairs, the plan None for an error row), for callers that
        want the plans too, as ``compare`` does for its figures. Its limits are checked first
        (:meth:`check_limits` with one task at a time; the plans kept are the caller's)."""
        self.check_limits(1)
        return run_tasks(self.tasks(), plans=plans, progress=progress)

    # Results -------------------------------------------------------------------------------------

    def results(self, out: str | os.PathLike[str] | None = None, *, as_: str = "pandas") -> Any:
        """This study's stored rows (see :func:`read_results`) in ``out`` (default: the folder of
        the last :meth:`run`)."""
        return storage.read_results(self._out(out), as_=as_, task_ids=[t.id for t in self.tasks()])

    def summary(self, out: str | os.PathLike[str] | None = None) -> Any:
        """Medians per workplace and planner over the stored rows (see :func:`summarize`)."""
        return summarize(self.results(out))

    def _out(self, out: str | os.PathLike[str] | None) -> str:
        if out is not None:
            return os.fspath(out)
        if self.out is None:
            raise ParameterError("invalid out = None: the study has not run; give its folder")
        return self.out


def _in_process(executor: Any) -> bool:
    """Whether ``executor`` runs tasks in this process (no pickling): threads."""
    return executor == "threads" or isinstance(executor, cf.ThreadPoolExecutor)


def _workers_of(executor: Any, workers: int | None) -> int:
    """The tasks ``executor`` runs at once, as far as is known before it starts (Dask and Ray:
    ``workers`` or 1; their own count is checked by their clusters)."""
    from .executors import cpu_count

    if workers is not None:
        return workers
    if executor is None or executor in ("processes", "threads"):
        return cpu_count()
    n = getattr(executor, "_max_workers", None)
    return int(n) if isinstance(n, int) else 1


class _Watch:
    """When the study gives up on a task that no timer stopped: ``timeout`` plus a grace after it
    began (a process pool's workers announce it; a thread pool's futures report it running; other
    executors, whose futures do not say when a task begins, are not watched)."""

    def __init__(self, timeout: float | None) -> None:
        self.timeout = timeout
        self.limit = math.inf if timeout is None else timeout + TIMEOUT_GRACE
        self.poll = None if timeout is None else min(1.0, self.limit / 4)
        self._began: dict[cf.Future[Any], float] = {}
        self.abandoned = 0

    def forget(self, fut: cf.Future[Any]) -> None:
        self._began.pop(fut, None)

    def overdue(
        self, pending: Mapping[cf.Future[Any], Task], started: Callable[[], list[str]] | None
    ) -> list[cf.Future[Any]]:
        """The pending futures past the limit; ``started`` (a process pool's) gives the ids of
        the tasks its workers began, else the futures' ``running()`` says."""
        began = set(started()) if started is not None else set()  # drained in any case
        if self.timeout is None:
            return []
        now = time.monotonic()
        out = []
        for fut, task in pending.items():
            if fut not in self._began and (task.id in began if started else fut.running()):
                self._began[fut] = now
            since = self._began.get(fut)
            if since is not None and now - since > self.limit and not fut.done():
                out.append(fut)
        return out

    def message(self) -> str:
        return (
            f"the task did not finish within timeout = {self.timeout:g} s (given up after "
            f"{self.limit:g} s: nothing stopped it in its worker); raise the study's timeout= "
            "(or None) if the planner needs longer"
        )


def _renamed(task: Task, name: str) -> Task:
    from dataclasses import replace

    return replace(task, planner_name=name)


def run_tasks(
    tasks: Sequence[Task],
    *,
    plans: bool = False,
    progress: Callable[[int, int], object] | None = None,
) -> list[Any]:
    """Runs ``tasks`` in this process, in order: their rows, or with ``plans`` ``(row, plan)``
    pairs (plan None for an error row)."""
    out: list[Any] = []
    for i, (_task, row, plan, _metrics) in enumerate(measured(tasks)):
        out.append((row, plan) if plans else row)
        if progress is not None:
            progress(i + 1, len(tasks))
    return out


def measured(tasks: Iterable[Task], *, errors: str = "row") -> Iterator[tuple[Task, Any, Any, Any]]:
    """Runs ``tasks`` in this process, in order, yielding ``(task, row, plan, metrics)``: a task
    that raises gives its error row with plan and metrics None (``errors="raise"``: the exception
    propagates). One code path for :func:`run_tasks` and ``compare``."""
    for task in tasks:
        t0 = time.perf_counter()
        try:
            plan, metrics, row = measure_task(task)
        except Exception as exc:
            if errors == "raise":
                raise
            plan, metrics, row = None, None, error_row(task, exc, time.perf_counter() - t0)
        yield task, row, plan, metrics


def _bar(total: int, initial: int, progress: bool) -> Any:
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm  # type: ignore[import-untyped,unused-ignore]
    except ImportError:
        raise ImportError(
            "the progress bar needs tqdm, which is not installed: pip install "
            "'arnold-ccpp[study]' (or pass progress=False)"
        ) from None
    return tqdm(total=total, initial=initial, unit="task", dynamic_ncols=True, smoothing=0.05)


#: The columns :func:`summarize` gives medians of; ``*_to_target`` count a start that does not
#: reach the target as infinitely long, as ``compare`` does.
SUMMARY_MEDIANS = (
    "coverage", "iterations_to_target", "length_to_target", "revisits", "evenness_cv",
    "transition_entropy", "hit_rate_velocity", "hit_rate_markov", "hit_rate", "transit_share",
    "turns", "turning", "lyapunov", "seconds",
)  # fmt: skip


def summarize(results: Any) -> Any:
    """Medians per workplace and planner of a results DataFrame (:func:`read_results`), as
    ``compare`` takes them: one row per pair with ``runs``, ``reached``, ``errors``, the medians
    of :data:`SUMMARY_MEDIANS` over the rows that are not errors (``iterations_to_target`` and
    ``length_to_target`` are ``inf`` once half of them miss the target) and ``collisions``
    summed (None on rectangles)."""
    import pandas as pd  # type: ignore[import-untyped,unused-ignore]

    rows = []
    for (wp, pl), g in results.groupby(["workplace", "planner"], sort=True):
        ok = g[g["status"] != ERROR]
        r: dict[str, Any] = {"workplace": wp, "planner": pl, "runs": len(g),
                             "reached": int(ok["reached"].fillna(False).astype(bool).sum()),
                             "errors": len(g) - len(ok)}  # fmt: skip
        for col in SUMMARY_MEDIANS:
            x = ok[col].astype("float64")
            if col.endswith("_to_target"):
                x = x.fillna(math.inf)
            else:
                x = x.dropna()
            r[col] = float(np.median(x)) if len(x) else None
        cols = ok["collisions"].dropna()
        r["collisions"] = int(cols.sum()) if len(cols) else None
        rows.append(r)
    return pd.DataFrame(rows, columns=["workplace", "planner", "runs", "reached", "errors",
                                       *SUMMARY_MEDIANS, "collisions"])  # fmt: skip


def _given(options: Mapping[str, Any], name: str, default: Any) -> Any:
    """``options[name]``, or ``default`` when it is missing or None."""
    x = options.get(name)
    return default if x is None else x


def _int_attr(obj: Any, name: str) -> int | None:
    """``obj.name`` if it is an integer (not a bool), else None."""
    x = getattr(obj, name, None)
    return int(x) if isinstance(x, int | np.integer) and not isinstance(x, bool) else None


def _options(
    name: str, given: Mapping[str, Any] | None, allowed: tuple[str, ...]
) -> dict[str, Any]:
    """A mapping of keyword options, its keys checked against ``allowed``."""
    if given is None:
        return {}
    if not isinstance(given, Mapping):
        raise TypeError(
            f"{name} must be a mapping of {', '.join(allowed)}, got {type(given).__name__}"
        )
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise ParameterError(f"invalid {name} keys {unknown}: expected any of {list(allowed)}")
    return dict(given)
