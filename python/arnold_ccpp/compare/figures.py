"""The comparison's figures: coverage curves of every planner, and each planner's path.

Figures are :class:`matplotlib.figure.Figure` objects (no pyplot, the caller's backend is left
alone); matplotlib is imported only when a figure is made.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from ..metrics import Metrics
from ..workplace import Workplace
from .runner import (
    BOUSTROPHEDON,
    GREEDY,
    MAP_LENGTH_RATIO,
    MAX_ITERATIONS,
    MAX_LENGTH,
    Comparison,
)


def _figure(nrows: int, ncols: int, size: tuple[float, float]) -> tuple[Any, Any]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    return fig, fig.subplots(nrows, ncols, squeeze=False)


def _coverage_curves(ax: Any, c: Comparison, x_of: Callable[[Metrics], Any]) -> None:
    """Every planner's mission coverage against ``x_of(metrics)``, and the target coverage."""
    tgt = c.parameters["target"]
    for r in c.mission:
        ax.plot(x_of(r.metrics), r.metrics.curve_coverage, lw=1.2, label=r.planner)
    ax.axhline(tgt, color="0.5", ls="--", lw=0.8, label=f"target coverage {tgt:.0%}")
    ax.set_ylabel("coverage")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)


def _length_curves(ax: Any, c: Comparison) -> None:
    """Coverage against path length of every planner's mission run, and the target coverage. On
    a map the length axis is logarithmic (the baselines run orders of magnitude longer) and the
    greedy's length target (:data:`MAP_LENGTH_RATIO` × the sweep's) is marked."""
    _coverage_curves(ax, c, lambda m: m.curve_length)
    ax.set_xlabel("path length")
    ax.set_title("coverage against path length")
    if not c.on_map:
        reached = [x for r in c.mission if (x := r.metrics.length_to_target) is not None]
        xmax = 1.15 * max(reached) if reached else max(r.metrics.length for r in c.mission)
        ax.set_xlim(0, xmax)
        ax.axvline(MAX_LENGTH, color="red", ls=":", lw=0.8,
                   label=f"greedy's length target ({MAX_LENGTH:g})")  # fmt: skip
        return
    ax.set_xscale("log")
    ax.set_xlim(1.0, 1.5 * max(r.metrics.length for r in c.mission))
    ax.set_xlabel("path length (m, log scale)")
    ax.set_title("coverage of the reachable free cells against path length (mission)")
    sweep = c.mission_row(BOUSTROPHEDON)["length_to_target"]
    if sweep is not None:
        ax.axvline(MAP_LENGTH_RATIO * sweep, color="red", ls=":", lw=0.8,
                   label=f"greedy's length target ({MAP_LENGTH_RATIO:g} × sweep's, "
                         f"{MAP_LENGTH_RATIO * sweep:.0f} m)")  # fmt: skip


def plot_curves(c: Comparison) -> Any:
    """Coverage against path length (all planners on one axis) and against iterations."""
    _, axes = _figure(1, 2, (12, 5))
    left, right = axes[0]
    _length_curves(left, c)
    _coverage_curves(right, c, lambda m: np.arange(len(m.curve_coverage)))
    right.set_xscale("log")
    right.set_xlabel("iterations")
    right.set_title("coverage against iterations")
    if not c.on_map:
        right.axvline(MAX_ITERATIONS, color="red", ls=":", lw=0.8,
                      label=f"greedy's iteration target ({MAX_ITERATIONS:,})")  # fmt: skip
    left.legend(fontsize=8, loc="lower right")
    # The planners are named on the left; the right names only its own lines.
    handles, labels = right.get_legend_handles_labels()
    keep = [(h, lab) for h, lab in zip(handles, labels, strict=True) if "target" in lab]
    right.legend(*zip(*keep, strict=True), fontsize=8, loc="upper left")
    return left


def plot_map_comparison(c: Comparison, ws: Workplace) -> Any:
    """On a map: the greedy's and the sweep's mission paths on the map, and every planner's
    coverage against path length."""
    from matplotlib.figure import Figure

    from ..plot import plot_path

    fig = Figure(figsize=(16, 12))
    grid = fig.add_gridspec(2, 2, height_ratios=(1.2, 1.0))
    for col, name in enumerate((GREEDY, BOUSTROPHEDON)):
        r = next(x for x in c.mission if x.planner == name)
        m = r.metrics
        to = "not reached" if not m.reached else f"{m.length_to_target:.0f} m to target"
        ax = plot_path(ws, r.path, ax=fig.add_subplot(grid[0, col]),
                       title=f"{name}: {m.coverage:.1%}, {to}, {m.collisions} collisions")  # fmt: skip
        if col == 1:  # the same layers as on the left, whose legend has room
            ax.get_legend().remove()
    ax = fig.add_subplot(grid[1, :])
    _length_curves(ax, c)
    ax.legend(fontsize=8, loc="upper left")
    return ax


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
