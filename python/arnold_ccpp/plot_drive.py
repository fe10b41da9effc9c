"""Plots of drivable trajectories (matplotlib, imported lazily): the planned and driven paths
overlaid, and v and ω against time. Each function takes an optional ``ax`` and returns it."""

from __future__ import annotations

from typing import Any

import numpy as np


def _figure(nrows: int, figsize: tuple[float, float]) -> Any:
    """A figure without pyplot, so no backend is chosen for the caller."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig.subplots(nrows, 1, sharex=nrows > 1)


def plot_drive(
    ws: Any,
    plan: Any,
    driven: Any,
    *,
    reference: Any = None,
    ax: Any = None,
    title: str | None = None,
    window: tuple[float, float, float, float] | None = None,
) -> Any:
    """Draws the planned path (grey), the timed reference (dashed, optional) and the driven path
    (red) over the workplace (a map workplace with its free, occupied and unknown space), with the
    start (circle) and end (diamond) of the drive.

    ``plan``, ``reference`` and ``driven`` are ``(N, 2)`` arrays or objects with a ``path``
    (a :class:`~arnold_ccpp.Plan`, :class:`~arnold_ccpp.drive.Trajectory` or
    :class:`~arnold_ccpp.drive.Track`). ``window = (x0, x1, y0, y1)`` zooms in (default: the
    whole workplace).
    """
    if ax is None:
        ax = _figure(1, (6.5, 6.5))
    p = np.asarray(getattr(plan, "path", plan), dtype=np.float64)
    d = np.asarray(getattr(driven, "path", driven), dtype=np.float64)
    if hasattr(ws, "pixel_classes"):  # a map workplace: its free, occupied and unknown space
        from .plot import plot_map

        plot_map(ws, None, start=(float(p[0, 0]), float(p[0, 1])), ax=ax, shade=False,
                 collisions=False)  # fmt: skip
    ax.plot(p[:, 0], p[:, 1], color="0.55", lw=1.2, label="planned")
    if reference is not None:
        r = np.asarray(getattr(reference, "path", reference), dtype=np.float64)
        ax.plot(r[:, 0], r[:, 1], "--", color="tab:blue", lw=0.9, label="reference (timed)")
    ax.plot(d[:, 0], d[:, 1], color="tab:red", lw=0.8, label="driven")
    ax.plot(*d[0], "o", mfc="none", mec="purple", ms=9, mew=2, label="start")
    ax.plot(*d[-1], "D", color="black", ms=6, label="end")
    if window is None:
        ox, oy = getattr(ws, "origin", (0.0, 0.0))
        ax.set_xlim(ox, ox + ws.width)
        ax.set_ylim(oy, oy + ws.height)
    else:
        ax.set_xlim(window[0], window[1])
        ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    if title:
        ax.set_title(title)
    # One entry per label, keeping the map's layers (patches) that plot_map put in its legend.
    prev = ax.get_legend()
    handles: dict[str, Any] = {}
    if prev is not None:
        olds = getattr(prev, "legend_handles", None) or getattr(prev, "legendHandles", [])
        for h, t in zip(olds, prev.get_texts(), strict=False):
            handles.setdefault(t.get_text(), h)
    for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
        handles.setdefault(label, h)
    # A map's many layers go below the axes, in columns.
    where: dict[str, Any] = (
        {"loc": "upper right", "fontsize": 7}
        if len(handles) <= 6
        else {"loc": "upper center", "bbox_to_anchor": (0.5, -0.16), "ncol": 3, "fontsize": 6}
    )
    ax.legend(list(handles.values()), list(handles), **where)
    return ax


def plot_speeds(trajectory: Any, track: Any = None, *, ax: Any = None) -> Any:
    """Plots v (m/s) and ω (rad/s) against time of a trajectory (and of a track, thinner): on
    a pair of axes ``ax = (ax_v, ax_w)``, made if None. Returns the pair."""
    if ax is None:
        ax = _figure(2, (8.0, 4.5))
    av, aw = ax
    av.plot(trajectory.t, trajectory.v, color="tab:blue", lw=0.9, label="reference")
    aw.plot(trajectory.t, trajectory.w, color="tab:blue", lw=0.9, label="reference")
    if track is not None:
        av.plot(track.t, track.v, color="tab:red", lw=0.5, label="driven")
        aw.plot(track.t, track.w, color="tab:red", lw=0.5, label="driven")
    av.set_ylabel("v (m/s)")
    aw.set_ylabel("ω (rad/s)")
    aw.set_xlabel("t (s)")
    av.legend(loc="upper right", fontsize=7)
    return ax


def save(ax: Any, path: str, dpi: int = 130) -> None:
    """Saves the figure of ``ax`` (an axes or a sequence of them) to ``path`` as PNG, atomically."""
    from ._io import atomic_write

    first = ax[0] if isinstance(ax, list | tuple | np.ndarray) else ax
    fig = first.figure
    fig.tight_layout()
    with atomic_write(path, binary=True) as fh:
        fig.savefig(fh, format="png", dpi=dpi, bbox_inches="tight")
