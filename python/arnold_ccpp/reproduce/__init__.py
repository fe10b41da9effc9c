"""The reproduction study: the paper's tables and figures beside ours, with every deviation explained.

``arnold-ccpp reproduce --out DIR`` runs :func:`run`: it computes every item of the paper (Li et al.
2019) that has a number or a figure, for ``arnold_state="start"`` and ``"fixed"``, and writes
``DIR/REPORT.md``, the same numbers machine-readable in ``DIR/REPORT.json`` and the figures as
``DIR/figures/repro-*.png``. Every number of ours is computed with the public API; only the
paper's numbers are written in (:data:`PAPER`). ``quick=True`` runs a reduced version (coarser start
grid, fewer horizons and samples) in a few seconds.

Layout: :mod:`.setting` (the paper's numbers and the configurations), :mod:`.models` (the paper's
Eq. 8 as printed and path measures), :mod:`.sections` (one module per item of the paper, each a
``compute`` apart from its ``write``), :mod:`.report` (Markdown and figures) and :mod:`.study`
(:func:`run`).
"""

from .models import eq8_literal_trajectory, wall_fraction, winding_turns
from .setting import (
    FIGURE_PREFIX,
    HEADINGS,
    MIRROR_NF,
    MODE,
    PAPER,
    PLAN_RULES,
    SEEDINGS,
    TABLE1_STARTS,
    TABLE3_N,
    Config,
    config,
)
from .study import check_report_name, run

__all__ = [
    "FIGURE_PREFIX",
    "HEADINGS",
    "MIRROR_NF",
    "MODE",
    "PAPER",
    "PLAN_RULES",
    "SEEDINGS",
    "TABLE1_STARTS",
    "TABLE3_N",
    "Config",
    "check_report_name",
    "config",
    "eq8_literal_trajectory",
    "run",
    "wall_fraction",
    "winding_turns",
]
