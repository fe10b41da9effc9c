"""Running tasks in this process, in order: one code path for a study's ``run_inline`` and
``compare``."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from .tasks import Task, error_row, measure_task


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
