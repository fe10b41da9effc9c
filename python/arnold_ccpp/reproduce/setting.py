"""What the study computes: the paper's published numbers, the settings it reads them in, and the
full and quick configurations."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

from ..candidates import PAPER_HORIZONS
from ..robot import ModeName

Seeding = Literal["start", "fixed"]
SEEDINGS: tuple[Seeding, ...] = ("start", "fixed")
#: The study uses exact sin/cos, so its numbers are those of a plain NumPy implementation.
MODE: ModeName = "exact"
HEADINGS: tuple[Literal["x", "y", "z"], ...] = ("x", "y", "z")
FIGURE_PREFIX = "repro-"
#: The paper's start points of Tables 1–2: (0, 0) to (9, 9).
TABLE1_STARTS = tuple((float(i), float(i)) for i in range(10))
# fmt: off
#: The paper's Table 3 horizons from (10, 10).
TABLE3_N = (200, 300, 500, 800, 1200, 1700, 2300, 3000, 3800, 4700,
            5700, 6800, 8000, 9300, 10700, 12200, 13800, 15500, 17300, 19200)
FIG4_N = (100, 3000, 4000, 10000)
#: Planner selection rules: the paper's literal nearest rule and the package's default.
PLAN_RULES: dict[str, dict[str, Any]] = {"literal": {"avoid_walls": False, "min_factor": 0.0},
                                         "package": {}}
MIRROR_NF = (20, 100, 500, 1500)

#: The paper's published numbers (percentages as printed), for comparison only.
PAPER: dict[str, Any] = {
    "lyapunov": {"lambda1": -2.0229e-6, "lambda2": 3.8362e-6, "lambda3": -1.8132e-6,
                 "step": 0.001, "iterations": 10000},
    "table1": {
        "x": [56.76, 66.25, 27.75, 38.25, 34.75, 39.25, 33.25, 43.25, 54.75, 60.00],
        "y": [44.25, 35.75, 38.75, 42.25, 53.25, 46.00, 40.00, 46.50, 22.00, 28.75],
        "z": [41.25, 58.50, 40.75, 35.25, 56.00, 47.50, 40.50, 57.00, 49.00, 50.25],
    },
    "table2": {"x": (45.426, 13.0405), "y": (39.75, 9.1074), "z": (47.60, 8.0062)},
    "table3": dict(zip(TABLE3_N, (46.25, 55.75, 52.50, 54.50, 62.50, 59.75, 54.75, 49.75, 54.00,
                                  55.50, 56.50, 58.50, 61.50, 66.00, 39.75, 16.25, 10.00, 10.00,
                                  9.75, 9.75), strict=True)),
    "fig8_coverage": 41.25,
    "fig13": {"mapped": 49.0, "mapped_start": (13.8, 11.6),
              "targets": {(11.0, 11.0): 41.0, (15.0, 16.0): 25.0}},
    "plan": {"sections": 6, "iterations": 7100, "coverage": 91.0},
    "mirror": {20: (418, 12.0), 100: (779, 16.75), 500: (3401, 55.75), 1500: (7121, 62.50)},
}
# fmt: on


@dataclass(frozen=True)
class Config:
    """What the study computes; :func:`config` gives the full and the quick version."""

    quick: bool
    grid_step: float
    """Raw start grid step on [0, 10]² for the candidate set (the paper: 0.1)."""
    horizons: tuple[int, ...]
    """Candidate horizons (the paper: 800..1900 step 100)."""
    extra_plan_grids: tuple[float, ...]
    """Further grid steps to plan with, beside ``grid_step``."""
    curve_step: int
    """Horizon step of the coverage-against-n curves (Figs. 6–7), up to 20,000."""
    random_states: int
    """Random Arnold initial states tried for Table 3's n = 200."""
    lyapunov_time: float
    mirror_max_n: int
    plan_max_iterations: int


def config(quick: bool) -> Config:
    """The full study (the paper's grid and horizons) or, with ``quick``, a reduced one."""
    if quick:
        return Config(True, 1.0, (800, 1100, 1400, 1700), (), 1000, 1000, 300.0, 1_000_000, 200_000)
    return Config(False, 0.1, PAPER_HORIZONS, (0.5,), 100, 20_000, 2000.0, 2_000_000, 1_000_000)
