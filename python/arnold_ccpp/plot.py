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
    (diamond); ``markers`` (k, 2) are drawn as red stars (e.g. mirror reflections). On a map
    workplace, draws :func:`plot_map` instead."""
    from .maps import MapWorkplace

    if isinstance(ws, MapWorkplace):
        return plot_map(ws, path, ax=ax, title=title, shade=shade, color=color, markers=markers)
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
        import matplotlib

        matplotlib.use("Agg", force=False)
        import matplotlib.pyplot as plt

        # The map's aspect, plus room on the right for the legend.
        aspect = ws.width / ws.height
        _, ax = plt.subplots(figsize=(min(14.0, 3.2 + 5.0 * aspect), 5.0))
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
    """Saves the figure of ``ax`` to ``path`` atomically (temporary file, then rename)."""
    from ._io import atomic_write

    fig = ax.figure
    fig.tight_layout()
    with atomic_write(path, binary=True) as fh:
        fig.savefig(fh, format="png", dpi=130)
    import matplotlib.pyplot as plt

    plt.close(fig)
