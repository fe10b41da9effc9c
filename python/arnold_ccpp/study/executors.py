"""Where a study's tasks run: any :class:`concurrent.futures.Executor`, a process pool over the
cores by default, a Dask cluster, or Ray through a small adapter.

The core parallelises with rayon, which starts one thread per core in every process. A pool of
``w`` worker processes on ``c`` cores therefore sets ``RAYON_NUM_THREADS = max(1, c // w)`` in
each worker (before the core's first call) so the machine is not oversubscribed; Dask workers get
the same through ``Client.run``. Dask and Ray are imported only when asked for.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import threading
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from ..errors import ParameterError

#: The names ``executor=`` accepts besides objects and addresses.
NAMES = ("processes", "threads", "ray")


def cpu_count() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def core_threads(workers: int, cores: int | None = None) -> int:
    """Core (rayon) threads per worker so that ``workers`` workers fill the cores, at least 1."""
    return max(1, (cpu_count() if cores is None else cores) // max(1, workers))


#: In a process pool's worker: where it announces the tasks it begins (see :func:`announce`).
_STARTS: Any = None


def init_worker(threads: int, starts: Any = None) -> None:
    """A pool worker's initializer: the core's thread count, Ctrl-C left to the parent (which
    cancels the queued tasks and stops the workers), and the queue ``starts`` the worker
    announces each task it begins on."""
    global _STARTS
    os.environ["RAYON_NUM_THREADS"] = str(threads)
    _STARTS = starts
    with contextlib.suppress(ValueError):
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def announce(task_id: str) -> None:
    """Tells the parent that this worker begins ``task_id`` (a process pool's worker only), so
    the study's timeout counts from then, not from when the pool queued the task."""
    if _STARTS is not None:
        with contextlib.suppress(Exception):
            _STARTS.put(task_id)


def _fit_threads(share: int) -> None:
    """On a Dask worker: core threads for one of ``share`` tasks running at once on its host
    (takes effect if the worker has not called the core yet)."""
    os.environ["RAYON_NUM_THREADS"] = str(core_threads(share))


@dataclass
class Engine:
    """An executor a study submits to, how many tasks run at once, and how to stop it."""

    executor: cf.Executor
    workers: int
    description: str
    close: Callable[[bool], None]
    """Called with ``interrupted``; stops what the study started (nothing for the user's own)."""
    restart: Callable[[], None] | None = None
    """Stops the workers at once and replaces ``executor`` with a fresh pool (a process pool
    whose worker is stuck); None where workers cannot be stopped."""
    started: Callable[[], list[str]] | None = None
    """The ids of the tasks the workers announced they began since the last call (a process
    pool's); None: the executor's futures say when they run."""


def require(module: str, extra: str) -> Any:
    """``module`` imported, or an ImportError naming the extra that installs it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(
            f"executor needs {module.split('.')[0]}, which is not installed: "
            f"pip install 'arnold-ccpp[{extra}]'"
        ) from None


def engine(executor: Any = None, workers: int | None = None) -> Engine:
    """The :class:`Engine` for a study's ``executor=`` (see :meth:`arnold_ccpp.Study.run`)."""
    from .._validate import integer

    if workers is not None:
        workers = integer("workers", workers, minimum=1)
    if executor is None or executor == "processes":
        return _processes(workers or cpu_count())
    if executor == "threads":
        n = workers or cpu_count()
        pool = cf.ThreadPoolExecutor(max_workers=n, thread_name_prefix="arnold-study")
        return Engine(pool, n, f"thread pool ({n} threads)", _shutdown(pool))
    if isinstance(executor, str):
        if executor.startswith(("dask://", "tcp://", "tls://")):
            return _dask_address(executor)
        if executor == "ray" or executor.startswith("ray://"):
            return _ray(executor, workers)
        raise ParameterError(
            f"invalid executor = {executor!r}: expected processes, threads, ray, ray://HOST:PORT, "
            "dask://HOST:PORT (or tcp://...), a concurrent.futures.Executor or a "
            "distributed.Client"
        )
    if _is_dask_client(executor):
        return _dask_client(executor, own=False)
    if isinstance(executor, cf.Executor):
        n = workers or getattr(executor, "_max_workers", None) or cpu_count()
        return Engine(executor, int(n), type(executor).__name__, lambda _i: None)
    raise ParameterError(
        f"invalid executor = {executor!r}: expected None, processes, threads, ray, an address, a "
        "concurrent.futures.Executor or a distributed.Client"
    )


def _shutdown(pool: cf.Executor) -> Callable[[bool], None]:
    def close(interrupted: bool) -> None:
        pool.shutdown(wait=not interrupted, cancel_futures=True)

    return close


def _processes(n: int) -> Engine:
    threads = core_threads(n)
    ctx = multiprocessing.get_context("spawn")
    starts: list[Any] = []

    def pool() -> cf.ProcessPoolExecutor:
        starts[:] = [ctx.SimpleQueue()]
        # spawn, not fork: the parent may already run rayon threads, which fork does not copy.
        return cf.ProcessPoolExecutor(max_workers=n, mp_context=ctx, initializer=init_worker,
                                      initargs=(threads, starts[0]))  # fmt: skip

    def close(interrupted: bool) -> None:
        ex = eng.executor
        if interrupted:
            _terminate(ex)
        else:
            ex.shutdown(wait=True)

    def restart() -> None:
        _terminate(eng.executor)
        eng.executor = pool()

    def started() -> list[str]:
        q, out = starts[0], []
        while not q.empty():
            out.append(q.get())
        return out

    eng = Engine(pool(), n, f"process pool ({n} workers x {threads} core threads)", close,
                 restart, started)  # fmt: skip
    return eng


def _terminate(pool: cf.Executor) -> None:
    """Stops a process pool's workers without waiting for their tasks (a running plan is not
    interruptible from outside; concurrent.futures has no public way to do this)."""
    procs = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        with contextlib.suppress(Exception):
            p.terminate()
    for p in procs:
        with contextlib.suppress(Exception):
            p.join(5)


# Dask ----------------------------------------------------------------------------------------------


def _is_dask_client(x: Any) -> bool:
    mod = type(x).__module__
    return mod.startswith("distributed") and type(x).__name__ == "Client"


def _dask_address(address: str) -> Engine:
    distributed = require("distributed", "dask")
    addr = "tcp://" + address[len("dask://") :] if address.startswith("dask://") else address
    client = distributed.Client(addr)
    return _dask_client(client, own=True)


def _dask_client(client: Any, *, own: bool) -> Engine:
    info = client.scheduler_info()
    workers = info.get("workers", {})
    slots = sum(int(w.get("nthreads", 1)) for w in workers.values()) or 1
    # Each worker fills its share of its machine's cores (workers on one host share them).
    hosts = Counter(str(w.get("host", addr)) for addr, w in workers.items())
    for addr, w in workers.items():
        share = hosts[str(w.get("host", addr))] * max(1, int(w.get("nthreads", 1)))
        with contextlib.suppress(Exception):
            client.run(_fit_threads, share, workers=[addr])
    ex = client.get_executor(pure=False)

    def close(interrupted: bool) -> None:
        if interrupted:
            ex.shutdown(wait=False)  # cancels this executor's queued and running tasks
        if own:
            client.close()

    dash = getattr(client, "dashboard_link", None)
    desc = f"Dask ({len(workers)} workers, {slots} threads" + (
        f"; dashboard {dash})" if dash else ")"
    )
    return Engine(ex, slots, desc, close)


# Ray -------------------------------------------------------------------------------------------


class RayExecutor(cf.Executor):
    """A :class:`concurrent.futures.Executor` on Ray: each ``submit`` is a ``ray.remote`` call,
    and one thread waits on the object references with ``ray.wait`` and completes the futures.

    Parameters
    ----------
    address : str, optional
        A Ray cluster (``"auto"``, ``"ray://HOST:PORT"``); None starts a local Ray.
    num_cpus : int, optional
        Cores of a local Ray (default: all).
    """

    def __init__(self, address: str | None = None, num_cpus: int | None = None) -> None:
        ray = require("ray", "ray")
        self._ray = ray
        self._own = not ray.is_initialized()
        if self._own:
            # Ray runs one task per CPU: one core thread each.
            kw: dict[str, Any] = {
                "address": address, "log_to_driver": False,
                "runtime_env": {"env_vars": {"RAYON_NUM_THREADS": "1"}},
            }  # fmt: skip
            if address is None:
                kw["include_dashboard"] = False
            if address is None and num_cpus is not None:
                kw["num_cpus"] = num_cpus
            ray.init(**kw)
        self._remote = ray.remote(_call)
        self._lock = threading.Lock()
        self._pending: dict[Any, cf.Future[Any]] = {}
        self._wake = threading.Event()
        self._stop = False
        self._thread = threading.Thread(target=self._wait_loop, name="ray-wait", daemon=True)
        self._thread.start()

    @property
    def slots(self) -> int:
        """Cores of the Ray cluster."""
        return max(1, int(self._ray.cluster_resources().get("CPU", 1)))

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        if self._stop:
            raise RuntimeError("cannot submit after shutdown")
        fut: cf.Future[Any] = cf.Future()
        ref = self._remote.remote(fn, args, kwargs)
        with self._lock:
            self._pending[ref] = fut
        self._wake.set()
        return fut

    def _wait_loop(self) -> None:
        ray = self._ray
        while not self._stop:
            with self._lock:
                refs = list(self._pending)
            if not refs:
                self._wake.wait(0.2)
                self._wake.clear()
                continue
            ready, _ = ray.wait(refs, num_returns=1, timeout=0.2)
            for ref in ready:
                with self._lock:
                    fut = self._pending.pop(ref)
                if not fut.set_running_or_notify_cancel():
                    continue
                try:
                    fut.set_result(ray.get(ref))
                except Exception as exc:
                    fut.set_exception(exc)
            # Futures cancelled by the caller: cancel their Ray tasks too.
            with self._lock:
                gone = [r for r, f in self._pending.items() if f.cancelled()]
                for r in gone:
                    del self._pending[r]
            for r in gone:
                with contextlib.suppress(Exception):
                    ray.cancel(r, force=True)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        if cancel_futures:
            with self._lock:
                items = list(self._pending.items())
                self._pending.clear()
            for ref, fut in items:
                fut.cancel()
                with contextlib.suppress(Exception):
                    self._ray.cancel(ref, force=True)
        while wait and not cancel_futures:
            with self._lock:
                if not self._pending:
                    break
            self._wake.wait(0.05)
        self._stop = True
        self._thread.join(5)
        if self._own:
            self._ray.shutdown()


def _call(fn: Callable[..., Any], args: tuple[Any, ...], kwargs: dict[str, Any]) -> Any:
    return fn(*args, **kwargs)


def _ray(executor: str, workers: int | None) -> Engine:
    ex = RayExecutor(None if executor == "ray" else executor, workers)
    n = workers or ex.slots

    def close(interrupted: bool) -> None:
        ex.shutdown(wait=not interrupted, cancel_futures=interrupted)

    return Engine(ex, n, f"Ray ({ex.slots} CPUs)", close)


@contextlib.contextmanager
def running(executor: Any = None, workers: int | None = None) -> Iterator[Engine]:
    """The :class:`Engine` for ``executor``, closed on exit (stopped at once on Ctrl-C)."""
    eng = engine(executor, workers)
    try:
        yield eng
    except BaseException:
        eng.close(True)
        raise
    eng.close(False)
