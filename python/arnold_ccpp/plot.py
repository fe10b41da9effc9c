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


def figure_size(ws: Any) -> tuple[float, float]:
    """Figure size (inches) for a plot of ``ws``: square for a rectangle workplace; for a map, its
    aspect plus room on the right for the layer legend."""
    from .maps import MapWorkplace

    if isinstance(ws, MapWorkplace):
        aspect = ws.width / ws.height
        return (min(14.0, 3.2 + 5.0 * aspect), 5.0)
    return (6.0, 6.0)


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
    when matplotlib is missing. On a map workplace, draws :func:`plot_map` instead (without
    section colours).
    """
    from .maps import MapWorkplace

    if isinstance(ws, MapWorkplace):
        return plot_map(ws, path, ax=ax, title=title, shade=shade, color=color, markers=markers)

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


#: Colours of the map layers of :func:`plot_map` (RGB in [0, 1]) and their legend labels.
MAP_LAYERS = (
    ("free", (1.0, 1.0, 1.0)),
    ("occupied", (0.0, 0.0, 0.0)),
    ("unknown", (0.55, 0.55, 0.55)),
    ("within robot radius", (0.86, 0.86, 0.86)),
    ("free, unreachable: passage narrower than the robot", (0.98, 0.65, 0.25)),
    ("free, unreachable: walled off", (0.72, 0.55, 0.85)),
)
COVERED = ((0.2, 0.65, 0.3), 0.45)


def plot_map(
    ws: Any,
    path: np.ndarray | None = None,
    *,
    start: tuple[float, float] | None = None,
    ax: Any = None,
    title: str | None = None,
    shade: bool = True,
    color: str = "tab:blue",
    markers: np.ndarray | None = None,
    collisions: bool = True,
) -> Any:
    """Draws a map workplace: free, occupied and unknown pixels, the band within the robot
    radius of them, and (for ``start``, default ``path[0]``) the free cells the robot cannot
    reach, by reason; then the covered reachable cells shaded (``shade``), ``path`` with its start
    and end, ``markers`` as red stars, and the points where the path collides (red crosses, if
    ``collisions``). Map-frame metres on both axes; a legend names every layer. Returns ``ax``."""
    from matplotlib.patches import Patch

    from . import maps

    if ax is None:
        require_matplotlib()
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=figure_size(ws))
    cls = ws.pixel_classes()
    rgb = np.zeros((*cls.shape, 3))
    colours = dict(MAP_LAYERS)
    for code, name in ((maps.FREE, "free"), (maps.OCCUPIED, "occupied"),
                       (maps.UNKNOWN, "unknown")):  # fmt: skip
        rgb[cls == code] = colours[name]
    rgb[(cls == maps.FREE) & ~ws.clear_pixels()] = colours["within robot radius"]
    ox, oy = ws.origin
    extent = (ox, ox + ws.width, oy, oy + ws.height)
    if path is not None:
        path = np.asarray(path, dtype=np.float64)
        if start is None and len(path):
            start = (float(path[0, 0]), float(path[0, 1]))
    shown = {"free", "occupied", "unknown", "within robot radius"}
    covered = None
    if start is not None:
        status = ws.cell_status(start)
        per_pixel = ws.pixel_status(start)
        for code, name in ((maps.NARROW, MAP_LAYERS[4][0]), (maps.ENCLOSED, MAP_LAYERS[5][0])):
            mask = per_pixel == code
            if mask.any():
                rgb[mask] = colours[name]
                shown.add(name)
        if shade and path is not None and len(path):
            idx = ws.cell_indices(path)
            hit = np.zeros(status.size, dtype=bool)
            hit[idx[idx >= 0]] = True
            covered = hit.reshape(status.shape) & (status == maps.REACHABLE)
    ax.imshow(rgb, origin="lower", extent=extent, interpolation="nearest", zorder=0)
    handles = [Patch(facecolor=c, edgecolor="0.3", label=n) for n, c in MAP_LAYERS if n in shown]
    if covered is not None:
        over = np.zeros((*covered.shape, 4))
        over[covered] = (*COVERED[0], COVERED[1])
        gx, gy = covered.shape[1] * ws.cell, covered.shape[0] * ws.cell
        ax.imshow(over, origin="lower", extent=(ox, ox + gx, oy, oy + gy),
                  interpolation="nearest", zorder=1)  # fmt: skip
        handles.append(Patch(facecolor=(*COVERED[0], COVERED[1]), edgecolor="0.3",
                             label=f"covered cells ({ws.coverage(path):.1%} of reachable)"))  # fmt: skip
    if path is not None and len(path):
        (line,) = ax.plot(path[:, 0], path[:, 1], color=color, lw=0.6, zorder=2, label="path")
        (s,) = ax.plot(*path[0], "o", mfc="none", mec="purple", ms=10, mew=2, zorder=3,
                       label="start")  # fmt: skip
        (e,) = ax.plot(*path[-1], "D", color="black", ms=7, zorder=3, label="end")
        handles += [line, s, e]
        if collisions:
            col = ws.collisions(path)
            if len(col):
                (x,) = ax.plot(col.point[:, 0], col.point[:, 1], "x", color="red", ms=4,
                               zorder=4, label=f"collisions ({len(col)} segments)")  # fmt: skip
                handles.append(x)
    elif start is not None:
        (s,) = ax.plot(*start, "o", mfc="none", mec="purple", ms=10, mew=2, label="start")
        handles.append(s)
    if markers is not None and len(markers):
        (m,) = ax.plot(markers[:, 0], markers[:, 1], "*", color="red", ms=5, zorder=4,
                       label="reflections")  # fmt: skip
        handles.append(m)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, map frame)")
    ax.set_ylabel("y (m, map frame)")
    if title:
        ax.set_title(title)
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7,
              frameon=False)  # fmt: skip
    return ax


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
