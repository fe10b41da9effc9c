"""The comparison's figures: coverage curves of every planner, and each planner's path.

Figures are :class:`matplotlib.figure.Figure` objects (no pyplot, the caller's backend is left
alone); matplotlib is imported only when a figure is made.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..workplace import Workplace
from .runner import MAX_ITERATIONS, MAX_LENGTH, Comparison


def _figure(nrows: int, ncols: int, size: tuple[float, float]) -> tuple[Any, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def plot_curves(c: Comparison) -> Any:
    """Coverage against path length (all planners on one axis) and against iterations."""
    _, axes = _figure(1, 2, (12, 5))
    left, right = axes[0]
    tgt = c.parameters["target"]
    reached = [x for r in c.mission if (x := r.metrics.length_to_target) is not None]
    xmax = 1.15 * max(reached) if reached else max(r.metrics.length for r in c.mission)
    for r in c.mission:
        m = r.metrics
        left.plot(m.curve_length, m.curve_coverage, lw=1.2, label=r.planner)
        right.plot(np.arange(len(m.curve_coverage)), m.curve_coverage, lw=1.2, label=r.planner)
    for ax in (left, right):
        ax.axhline(tgt, color="0.5", ls="--", lw=0.8, label=f"target coverage {tgt:.0%}")
        ax.set_ylabel("coverage")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    left.set_xlim(0, xmax)
    left.set_xlabel("path length")
    left.set_title("coverage against path length")
    left.axvline(MAX_LENGTH, color="red", ls=":", lw=0.8,
                 label=f"greedy's length target ({MAX_LENGTH:g})")  # fmt: skip
    right.set_xscale("log")
    right.set_xlabel("iterations")
    right.set_title("coverage against iterations")
    right.axvline(MAX_ITERATIONS, color="red", ls=":", lw=0.8,
                  label=f"greedy's iteration target ({MAX_ITERATIONS:,})")  # fmt: skip
    left.legend(fontsize=8, loc="lower right")
    # The planners are named on the left; the right names only its own lines.
    handles, labels = right.get_legend_handles_labels()
    keep = [(h, lab) for h, lab in zip(handles, labels, strict=True) if "target" in lab]
    right.legend(*zip(*keep, strict=True), fontsize=8, loc="upper left")
    return left


def plot_paths(c: Comparison, ws: Workplace) -> Any:
    """Each planner's mission path, one panel each."""
    from ..plot import plot_path

    _, axes = _figure(2, 3, (15, 10))
    for ax, r in zip(axes.ravel(), c.mission, strict=False):
        m = r.metrics
        to = (
            "not reached"
            if not m.reached
            else f"{m.iterations_to_target} it., L {m.length_to_target:.0f}"
        )
        plot_path(ws, r.path, ax=ax, title=f"{r.planner}: {m.coverage:.1%}, {to}")
    return axes[0, 0]
