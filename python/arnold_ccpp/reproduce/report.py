"""The study's writing side: Markdown, figures, and the context every section reads.

Figures are built as :class:`matplotlib.figure.Figure` objects, so the study needs no pyplot
backend and never switches the caller's (matplotlib is imported only when a figure is made).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import plot
from ..candidates import CandidateSet
from ..robot import ChaoticRobot
from ..workplace import Workplace
from .setting import FIGURE_PREFIX, MODE, SEEDINGS, Config, Seeding


@dataclass
class Study:
    """What the sections share: the setting, the results so far (the JSON) and the candidate sets
    (built by the Figs. 8–11 section, planned with by the Fig. 14 one)."""

    cfg: Config
    progress: Any = None
    ws: Workplace = field(default_factory=lambda: Workplace(20.0, 20.0, 1.0))
    robots: dict[Seeding, ChaoticRobot] = field(
        default_factory=lambda: {s: ChaoticRobot(arnold_state=s, mode=MODE) for s in SEEDINGS}
    )
    res: dict[str, Any] = field(default_factory=dict)
    cands: dict[str, CandidateSet] = field(default_factory=dict)

    def progress_for(self, label: str) -> Any:
        """The ``(done, total)`` callback for a candidate search, if the caller asked for one."""
        return self.progress(label) if self.progress else None


class Report:
    """The Markdown of the report, and its figures saved under ``out/figures``."""

    def __init__(self, out: str) -> None:
        self.figdir = os.path.join(out, "figures")
        os.makedirs(self.figdir, exist_ok=True)
        self.md: list[str] = []
        self.figures: list[str] = []

    def h(self, level: int, text: str) -> None:
        """A heading of ``level``."""
        self.md.append(f"\n{'#' * level} {text}\n")

    def p(self, text: str) -> None:
        """A paragraph (or a table)."""
        self.md.append(text.strip("\n") + "\n")

    def save(self, fig: Any, name: str, caption: str) -> None:
        """Writes ``fig`` as ``figures/repro-<name>.png`` and shows it with ``caption``."""
        fname = f"{FIGURE_PREFIX}{name}.png"
        for ax in fig.axes:
            ax.title.set_fontsize(min(ax.title.get_fontsize(), 9))
        plot.save_figure(fig.axes[0], os.path.join(self.figdir, fname))
        self.figures.append(fname)
        self.md.append(f"\n![{caption}](figures/{fname})\n\n*{caption}*\n")


def figure(**kw: Any) -> Any:
    """A new figure, without pyplot."""
    from matplotlib.figure import Figure

    return Figure(**kw)


def subplots(nrows: int, ncols: int, size: float = 3.6, **kw: Any) -> tuple[Any, Any]:
    """A figure and its ``(nrows, ncols)`` array of axes, ``size`` inches per panel."""
    fig = figure(figsize=(size * ncols, size * nrows))
    return fig, fig.subplots(nrows, ncols, squeeze=False, **kw)


def raw_path(
    ax: Any, path: np.ndarray, title: str, color: str = "tab:blue", label: str | None = None
) -> None:
    """A raw (unmapped) path, start circle, end diamond, equal axes; with ``label``, the path and
    its markers get legend entries (the caller draws the legend)."""
    ax.plot(path[:, 0], path[:, 1], color=color, lw=0.6, label=label)
    ax.plot(*path[0], "o", mfc="none", mec="red", ms=9, mew=1.5, label="start" if label else None)
    ax.plot(*path[-1], "D", color="black", ms=6, label="end" if label else None)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(title, fontsize=9)
