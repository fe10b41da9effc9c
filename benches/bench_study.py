"""Studies: tasks per second on a process pool and a Dask LocalCluster (1 and 2 workers) beside
the plain loop, and what the study adds per task.

    python benches/bench_study.py [--starts 8] [--keys 2] [--target 0.5] [--cell 0.5]
        [--maps door,l_room] [--no-dask] [--ray]

The study: the shipped test maps (``tests/data/maps``; robot radius 0.2 m) x the planners
(the package's random walk, sweep and greedy planners when it has planner objects; otherwise
the random walk and the sweep baselines wrapped as planners) x ``--starts`` seeded random clear
starts x ``--keys`` keys for the keyed planners, every metric measured. Each row of the output
runs the whole study once into a fresh folder:

- ``plain loop``: ``run_task`` on each task in this process, nothing stored (the work itself);
- ``study, 1 thread``: ``Study.run`` on a one-thread pool (the work, plus Parquet and the loop);
- process pool / Dask with 1 and 2 workers (the pool's start-up counted; the cluster's not, it is
  printed apart, as a user starts it once).

``overhead per task`` is ``(wall x workers - plain loop) / tasks``: the time each task costs a
worker beyond its plan and metrics (start-up, pickling, transfer, writing its file). On 2 cores
the 2-worker rows can reach at most 2x the loop. Timings are wall-clock on whatever machine runs
it; run it on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
import types
import warnings
from pathlib import Path
from typing import Any

import arnold_ccpp as ac
from arnold_ccpp.baselines import boustrophedon, random_walk
from arnold_ccpp.keys import seed_words
from arnold_ccpp.study import Study, run_task

MAPS = Path(__file__).resolve().parents[1] / "tests" / "data" / "maps"


class BenchWalk:
    """The random-walk baseline as a keyed planner (when the package has no planner objects)."""

    name = "random walk"

    def params(self) -> dict[str, Any]:
        return {}

    def plan(self, ws: Any, start: Any = None, target: Any = None, *, key: Any = None,
             progress: Any = None, max_iterations: Any = None) -> Any:  # fmt: skip
        seed = 0 if key is None else seed_words(key, "bench walk", n=1)[0]
        return types.SimpleNamespace(path=random_walk(ws, start, seed=seed, target=target))


class BenchSweep:
    """The sweep baseline as a planner."""

    name = "boustrophedon"

    def params(self) -> dict[str, Any]:
        return {}

    def plan(self, ws: Any, start: Any = None, target: Any = None, *, progress: Any = None,
             max_iterations: Any = None) -> Any:  # fmt: skip
        return types.SimpleNamespace(path=boustrophedon(ws, start, target=target))


def planners() -> list[Any]:
    if all(hasattr(ac, n) for n in ("Greedy", "RandomWalk", "Sweep")):
        return [ac.Greedy(), ac.RandomWalk(), ac.Sweep()]  # type: ignore[attr-defined]
    return [BenchWalk(), BenchSweep()]


def timed(study: Study, executor: Any, workers: int | None) -> float:
    out = tempfile.mkdtemp(prefix="bench-study-")
    try:
        t = time.perf_counter()
        rep = study.run(out, executor=executor, workers=workers, progress=False)
        wall = time.perf_counter() - t
        assert rep.done == len(study.tasks()), rep
        return wall
    finally:
        shutil.rmtree(out, ignore_errors=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--maps", default="door,l_room")
    ap.add_argument("--starts", type=int, default=8)
    ap.add_argument("--keys", type=int, default=2)
    ap.add_argument("--target", type=float, default=0.5)
    ap.add_argument("--cell", type=float, default=0.5)
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask rows")
    ap.add_argument("--ray", action="store_true", help="add a local Ray with 2 workers")
    a = ap.parse_args()
    # Workers started by the pools import this file's planners.
    here = str(Path(__file__).resolve().parent)
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (here, os.environ.get("PYTHONPATH", "")) if p
    )
    maps = [str(MAPS / m / "map.yaml") for m in a.maps.split(",")]
    study = Study(workplaces=maps, planners=planners(), starts=a.starts,
                  keys=list(range(1, a.keys + 1)) or None, targets=[a.target],
                  maps={"cell": a.cell, "robot_radius": 0.2})  # fmt: skip
    tasks = study.tasks()
    n = len(tasks)
    names = ", ".join(lb for lb, _ in study.planners)
    from arnold_ccpp.study.study import uses_key

    keyed = sum(uses_key(p) for _, p in study.planners)
    print(f"study: {len(maps)} maps x {len(study.planners)} planners ({names}) x {a.starts} starts "
          f"x {a.keys} keys for the {keyed} keyed planners = {n} tasks, target {a.target:g}, "
          f"cell {a.cell:g} m; {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}")  # fmt: skip
    run_task(tasks[0])  # warm: the workplaces are built once per process
    t = time.perf_counter()
    for task in tasks:
        run_task(task)
    loop = time.perf_counter() - t
    results: list[tuple[str, int, float]] = [("plain loop", 1, loop)]
    results.append(("study, 1 thread", 1, timed(study, "threads", 1)))
    for w in (1, 2):
        results.append((f"process pool, {w} worker{'s' if w > 1 else ''}", w,
                        timed(study, "processes", w)))  # fmt: skip
    if not a.no_dask:
        import distributed

        for w in (1, 2):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                t = time.perf_counter()
                with (
                    distributed.LocalCluster(
                        n_workers=w, threads_per_worker=1, processes=True, dashboard_address=None
                    ) as cluster,  # fmt: skip
                    distributed.Client(cluster) as client,
                ):
                    start = time.perf_counter() - t
                    wall = timed(study, client, None)
            results.append((f"Dask LocalCluster, {w} worker{'s' if w > 1 else ''} "
                            f"(+{start:.1f} s start)", w, wall))  # fmt: skip
    if a.ray:
        results.append(("Ray (local), 2 workers", 2, timed(study, "ray", 2)))
    print()
    print("| executor | wall (s) | tasks/s | x plain loop | overhead per task (ms) |")
    print("|---|---|---|---|---|")
    for name, w, wall in results:
        over = (wall * w - loop) / n * 1e3
        print(f"| {name} | {wall:.2f} | {n / wall:.1f} | {loop / wall:.2f} | "
              f"{'—' if name == 'plain loop' else f'{over:.1f}'} |")  # fmt: skip
    print(f"\nplain loop: {loop / n * 1e3:.1f} ms per task (plan and metrics); load average "
          f"{os.getloadavg()[0]:.1f} at the end")  # fmt: skip


if __name__ == "__main__":
    main()
