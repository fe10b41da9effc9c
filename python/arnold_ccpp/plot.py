"""Plotting helpers (matplotlib). Each takes an optional ``ax`` and returns it."""

from __future__ import annotations

from typing import Any

import numpy as np

from .workplace import Workplace


def _axes(ax: Any) -> Any:
    if ax is None:
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6, 6))
    return ax


def plot_path(
    ws: Workplace,
    path: np.ndarray,
    *,
    ax: Any = None,
    title: str | None = None,
    shade: bool = True,
    color: str = "tab:blue",
    markers: np.ndarray | None = None,
) -> Any:
    """Draws the grid of ``ws``, the covered cells shaded, ``path``, its start (circle) and end
    (diamond); ``markers`` (k, 2) are drawn as red stars (e.g. mirror reflections)."""
    ax = _axes(ax)
    path = np.asarray(path, dtype=np.float64)
    if shade:
        counts = ws.visit_counts(path)
        ax.imshow(
            counts > 0,
            origin="lower",
            extent=(0, ws._spec.nx * ws.cell, 0, ws._spec.ny * ws.cell),
            cmap="Greens",
            vmin=0,
            vmax=2.5,
            interpolation="nearest",
        )
    for x in np.arange(0, ws.width + 1e-9, ws.cell):
        ax.axvline(x, color="0.85", lw=0.4, zorder=0)
    for y in np.arange(0, ws.height + 1e-9, ws.cell):
        ax.axhline(y, color="0.85", lw=0.4, zorder=0)
    ax.plot(path[:, 0], path[:, 1], color=color, lw=0.6)
    ax.plot(*path[0], "o", mfc="none", mec="purple", ms=10, mew=2, label="start")
    ax.plot(*path[-1], "D", color="black", ms=7, label="end")
    if markers is not None and len(markers):
        ax.plot(markers[:, 0], markers[:, 1], "*", color="red", ms=5, label="reflections")
    ax.set_xlim(0, ws.width)
    ax.set_ylim(0, ws.height)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title:
        ax.set_title(title)
    ax.legend(loc="upper right", fontsize=7)
    return ax


def save_figure(ax: Any, path: str) -> None:
    """Saves the figure of ``ax`` to ``path`` atomically (temporary file, then rename)."""
    from ._io import atomic_write

    fig = ax.figure
    fig.tight_layout()
    with atomic_write(path, binary=True) as fh:
        fig.savefig(fh, format="png", dpi=130)
    import matplotlib.pyplot as plt

    plt.close(fig)
