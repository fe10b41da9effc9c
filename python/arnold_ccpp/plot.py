"""Plotting helpers (matplotlib, the optional ``[plot]`` extra). Each takes an optional ``ax`` and
returns it. matplotlib is imported only when a function is called, and its backend is left alone
(the caller's, or matplotlib's default)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .workplace import Workplace

#: What to install when matplotlib is missing.
PLOT_EXTRA_HINT = "plotting needs matplotlib: pip install 'arnold-ccpp[plot]'"


def require_matplotlib() -> Any:
    """Imports and returns matplotlib, or raises ImportError naming the ``[plot]`` extra."""
    try:
        import matplotlib
    except ImportError as exc:  # pragma: no cover - exercised in a venv without matplotlib
        raise ImportError(PLOT_EXTRA_HINT) from exc
    return matplotlib


def new_axes(figsize: tuple[float, float] = (6.0, 6.0)) -> Any:
    """Axes on a new figure that belongs to no GUI backend (for writing files from scripts and
    servers without a display: no ``matplotlib.use`` needed)."""
    require_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=figsize).subplots()


def _axes(ax: Any) -> Any:
    if ax is None:
        require_matplotlib()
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
    sections: Sequence[int] | None = None,
) -> Any:
    """Draws the grid of ``ws``, the covered cells shaded, ``path`` (float (n, 2)), its start
    (circle) and end (diamond), each with a legend entry.

    ``sections``: the first row of each section (``[s.first_index for s in plan.sections]``); the
    path is then drawn one colour per section (up to 10 sections each with its own legend entry,
    more along a colour scale with a colour bar) and the joins are marked. ``markers`` (k, 2) are
    drawn as red stars (e.g. mirror reflections). Raises ImportError naming the ``[plot]`` extra
    when matplotlib is missing.
    """
    ax = _axes(ax)
    path = np.asarray(path, dtype=np.float64)
    shade_label = ""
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
        shade_label = f"covered cells ({np.count_nonzero(counts) / ws.n_cells:.1%})"
    for i, x in enumerate(np.arange(0, ws.width + 1e-9, ws.cell)):
        grid_label = f"cell grid (side {ws.cell:g})" if i == 0 else None
        ax.axvline(x, color="0.85", lw=0.4, zorder=0, label=grid_label)
    for y in np.arange(0, ws.height + 1e-9, ws.cell):
        ax.axhline(y, color="0.85", lw=0.4, zorder=0)
    if sections is not None and len(sections) > 0:
        _plot_sections(ax, path, list(sections))
    else:
        ax.plot(path[:, 0], path[:, 1], color=color, lw=0.6, label="path")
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
    handles, labels = ax.get_legend_handles_labels()
    if shade:
        from matplotlib.patches import Patch

        # a proxy for the shading: the colour imshow gives a covered cell (value 1 of 0..2.5)
        handles.insert(0, Patch(facecolor=ax.images[-1].cmap(1 / 2.5), edgecolor="0.6"))
        labels.insert(0, shade_label)
    ax.legend(handles, labels, loc="upper right", fontsize=7, framealpha=0.85)
    return ax


def _plot_sections(ax: Any, path: np.ndarray, first: list[int]) -> None:
    """The path one colour per section; joins as small black dots."""
    bounds = [*first, len(path) - 1]
    n = len(first)
    colors: list[Any]
    if n <= 10:
        colors = [f"C{i}" for i in range(n)]
    else:
        from matplotlib import colormaps
        from matplotlib.colors import Normalize

        cmap, norm = colormaps["viridis"], Normalize(1, n)
        colors = [cmap(norm(i + 1)) for i in range(n)]
    for i in range(n):
        a, b = bounds[i], bounds[i + 1]
        label = f"section {i + 1}" if n <= 10 else ("sections (colour bar)" if i == 0 else None)
        ax.plot(path[a : b + 1, 0], path[a : b + 1, 1], color=colors[i], lw=0.7, label=label)
    joins = np.asarray(first[1:], dtype=np.intp)
    if len(joins):
        ax.plot(path[joins, 0], path[joins, 1], ".", color="black", ms=3, label="section joins")
    if n > 10:
        from matplotlib.cm import ScalarMappable

        sm = ScalarMappable(norm=norm, cmap=cmap)
        ax.figure.colorbar(sm, ax=ax, fraction=0.046, pad=0.04, label="section")


def save_figure(ax: Any, path: str) -> None:
    """Saves the figure of ``ax`` to ``path`` atomically (temporary file, then rename) and closes
    it if pyplot manages it."""
    from ._io import atomic_write

    fig = ax.figure
    fig.tight_layout()
    with atomic_write(path, binary=True) as fh:
        fig.savefig(fh, format="png", dpi=130)
    import sys

    if "matplotlib.pyplot" in sys.modules:
        import matplotlib.pyplot as plt

        plt.close(fig)
