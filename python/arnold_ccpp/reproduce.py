"""The reproduction study: the paper's tables and figures beside ours, with every deviation explained.

``arnold-ccpp reproduce --out DIR`` runs :func:`run`: it computes every item of the paper (Li et al.
2019) that has a number or a figure, for ``arnold_state="start"`` and ``"fixed"``, and writes
``DIR/REPORT.md``, the same numbers machine-readable in ``DIR/REPORT.json`` and the figures as
``DIR/figures/repro-*.png``. Every number of ours is computed here with the public API; only the
paper's numbers are written in (``PAPER``). ``quick=True`` runs a reduced version (coarser start
grid, fewer horizons and samples) in a few seconds.
"""

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from . import _io, plot
from ._version import __version__
from .analysis import coverage_vs_iterations, lyapunov_exponents, sensitivity
from .candidates import PAPER_HORIZONS, PAPER_THRESHOLD, CandidateSet, build_candidates, start_grid
from .errors import EmptyCandidatesError, ParameterError
from .mirror import mirror_mapping
from .planner import Plan, plan_coverage
from .robot import ChaoticRobot, ModeName
from .workplace import Workplace

Log = Callable[[str], None]
ProgressFactory = Callable[[str], Callable[[int, int], None] | None]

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
    if quick:
        return Config(True, 1.0, (800, 1100, 1400, 1700), (), 1000, 1000, 300.0, 1_000_000, 200_000)
    return Config(False, 0.1, PAPER_HORIZONS, (0.5,), 100, 20_000, 2000.0, 2_000_000, 1_000_000)


def _pct(frac: float) -> str:
    return f"{100.0 * frac:.2f}"


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _pt(p: Sequence[float], digits: int = 2) -> str:
    return f"({p[0]:.{digits}f}, {p[1]:.{digits}f})"


def _sample_stats(values: Sequence[float]) -> tuple[float, float]:
    a = np.asarray(values, dtype=np.float64)
    return float(a.mean()), float(a.std(ddof=1))


def eq8_literal_trajectory(
    state: tuple[float, float, float, float, float],
    n: int,
    *,
    h: float = 0.1,
    abc: tuple[float, float, float] = (1.0, 0.5, 0.5),
    v: float = 1.0,
) -> np.ndarray:
    """The paper's Eqs. 8–9 implemented *literally*, typos included (``K1^y``, ``K1^z`` use the
    wrong variables; every ``K2`` stage is offset by ``K1^z``). Not the model
    (docs/conventions.md#model): only for the reproduction study. ``state = (x, y, z, xr, yr)``;
    returns positions ``(n + 1, 2)``."""
    a, b, c = abc
    x, y, z, xr, yr = (float(s) for s in state)
    out = np.empty((n + 1, 2))
    out[0] = xr, yr
    for i in range(n):
        k1x = h * (a * math.sin(z) + c * math.cos(y))
        k1y = h * (b * math.sin(z) + a * math.cos(y))
        k1z = h * (c * math.sin(z) + b * math.cos(y))
        k1xr, k1yr = h * v * math.cos(z), h * v * math.sin(z)
        k2x = h * (a * math.sin(z + k1z) + c * math.cos(y + k1z))
        k2y = h * (b * math.sin(x + k1z) + a * math.cos(z + k1z))
        k2z = h * (c * math.sin(y + k1z) + b * math.cos(x + k1z))
        k2xr, k2yr = h * v * math.cos(z + k1z), h * v * math.sin(z + k1z)
        x, y, z = x + 0.5 * (k1x + k2x), y + 0.5 * (k1y + k2y), z + 0.5 * (k1z + k2z)
        xr, yr = xr + 0.5 * (k1xr + k2xr), yr + 0.5 * (k1yr + k2yr)
        out[i + 1] = xr, yr
    return out


def wall_fraction(ws: Workplace, path: np.ndarray, margin: float = 1.0) -> float:
    """Fraction of the points of ``path`` within ``margin`` of the boundary of Ω."""
    p = np.asarray(path)
    d = np.minimum.reduce([p[:, 0], ws.width - p[:, 0], p[:, 1], ws.height - p[:, 1]])
    return float(np.mean(d < margin))


def winding_turns(ws: Workplace, path: np.ndarray) -> float:
    """Turns ``path`` makes around the centre of Ω (positive: counter-clockwise)."""
    p = np.asarray(path)
    ang = np.unwrap(np.arctan2(p[:, 1] - ws.height / 2, p[:, 0] - ws.width / 2))
    return float((ang[-1] - ang[0]) / (2 * math.pi))


def _on_boundary(ws: Workplace, pts: np.ndarray) -> np.ndarray:
    p = np.asarray(pts)
    return (p[:, 0] == 0) | (p[:, 0] == ws.width) | (p[:, 1] == 0) | (p[:, 1] == ws.height)


def _plan_summary(ws: Workplace, p: Plan) -> dict[str, Any]:
    zero = [i for i, s in enumerate(p.sections) if min(s.factors) == 0.0]
    return {
        "status": p.status,
        "reason": p.reason,
        "sections": len(p.sections),
        "iterations": p.iterations,
        "reached_at": p.reached_at,
        "coverage": p.coverage,
        "path_length": p.length,
        "sections_with_zero_factor": len(zero),
        "first_zero_factor_section": zero[0] + 1 if zero else None,
        "end": [float(v) for v in p.path[-1]],
        "end_on_boundary": bool(_on_boundary(ws, p.path[-1:])[0]),
    }


class _Study:
    def __init__(self, out: str, cfg: Config, log: Log, progress: ProgressFactory | None) -> None:
        import matplotlib

        matplotlib.use("Agg", force=False)
        self.out = out
        self.figdir = os.path.join(out, "figures")
        os.makedirs(self.figdir, exist_ok=True)
        self.cfg = cfg
        self.log = log
        self.progress = progress or (lambda label: None)
        self.ws = Workplace(20.0, 20.0, 1.0)
        self.robots = {s: ChaoticRobot(arnold_state=s, mode=MODE) for s in SEEDINGS}
        self.res: dict[str, Any] = {}
        self.md: list[str] = []
        self.figures: list[str] = []
        self.cands: dict[str, CandidateSet] = {}

    # -- output helpers -------------------------------------------------------------------------
    def _subplots(self, nrows: int, ncols: int, size: float = 3.6, **kw: Any) -> tuple[Any, Any]:
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(
            nrows, ncols, figsize=(size * ncols, size * nrows), squeeze=False, **kw
        )
        return fig, axes

    def _save(self, fig: Any, name: str, caption: str) -> None:
        fname = f"{FIGURE_PREFIX}{name}.png"
        for ax in fig.axes:
            ax.title.set_fontsize(min(ax.title.get_fontsize(), 9))
        plot.save_figure(fig.axes[0], os.path.join(self.figdir, fname))
        self.figures.append(fname)
        self.md.append(f"\n![{caption}](figures/{fname})\n\n*{caption}*\n")

    def _raw(self, ax: Any, path: np.ndarray, title: str, color: str = "tab:blue") -> None:
        """A raw (unmapped) path, start circle, end diamond, equal axes."""
        ax.plot(path[:, 0], path[:, 1], color=color, lw=0.6)
        ax.plot(*path[0], "o", mfc="none", mec="red", ms=9, mew=1.5)
        ax.plot(*path[-1], "D", color="black", ms=6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(title, fontsize=9)

    def h(self, level: int, text: str) -> None:
        self.md.append(f"\n{'#' * level} {text}\n")

    def p(self, text: str) -> None:
        self.md.append(text.strip("\n") + "\n")

    # -- the items ------------------------------------------------------------------------------
    def phase_portrait(self) -> None:
        self.h(2, "Fig. 1 — phase portrait of the Arnold flow")
        robot = ChaoticRobot(arnold_state=(4.0, 3.5, 0.0), mode=MODE)
        s = robot.states((0.0, 0.0), 2000)[:, :3]
        lo, hi = s.min(axis=0), s.max(axis=0)
        self.res["fig1"] = {"min": lo.tolist(), "max": hi.tolist(), "n": 2000, "step": 0.1}
        self.p(
            "From (x0, y0, z0) = (4, 3.5, 0), h = 0.1, n = 2000, Heun (the paper's RK2). The "
            "portrait is the same for both seedings: it starts from (4, 3.5, 0) by definition. "
            "Ranges: "
            + ", ".join(f"{c} in [{a:.2f}, {b:.2f}]" for c, a, b in zip("xyz", lo, hi, strict=True))
            + ". The paper gives the figure only (no numbers)."
        )
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(9, 8))
        ax = fig.add_subplot(2, 2, 1, projection="3d")
        ax.plot(s[:, 0], s[:, 1], s[:, 2], lw=0.5)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.set_title("(a) x-y-z", fontsize=9)
        for k, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
            a2 = fig.add_subplot(2, 2, k + 2)
            a2.plot(s[:, i], s[:, j], lw=0.5)
            a2.set_xlabel("xyz"[i])
            a2.set_ylabel("xyz"[j])
            a2.set_title(f"({'bcd'[k]}) {'xyz'[i]}-{'xyz'[j]}", fontsize=9)
        self._save(fig, "fig01-phase-portrait", "Fig. 1: phase portrait from (4, 3.5, 0), n = 2000")

    def lyapunov(self) -> None:
        self.h(2, "Lyapunov exponents")
        t = self.cfg.lyapunov_time
        ours = lyapunov_exponents(state=(4.0, 3.5, 0.0), time=t)
        pl = PAPER["lyapunov"]
        window = lyapunov_exponents(
            state=(4.0, 3.5, 0.0),
            step=pl["step"],
            transient=0.0,
            time=pl["step"] * pl["iterations"],
        )
        per_iter = window * pl["step"]
        seeds = {
            f"({i}, {i}, 0)": float(lyapunov_exponents(state=(s[0], s[1], 0.0), time=t)[0])
            for i, s in enumerate(TABLE1_STARTS)
        }
        paper_sorted = sorted((pl["lambda1"], pl["lambda2"], pl["lambda3"]), reverse=True)
        regular = [k for k, v in seeds.items() if v < 0.02]
        self.res["lyapunov"] = {
            "state": [4.0, 3.5, 0.0],
            "time": t,
            "ours": ours.tolist(),
            "sum": float(ours.sum()),
            "paper_setup_window_per_time": window.tolist(),
            "paper_setup_window_per_iteration": per_iter.tolist(),
            "largest_by_seed": seeds,
            "regular_seeds": regular,
        }
        rows = [
            ["paper (h = 0.001, 10,000 iterations; its λ2, λ3, λ1, sorted)"]
            + [f"{v:.4e}" for v in paper_sorted]
            + [f"{sum(paper_sorted):.1e}"],
            [f"ours, per unit time (RK4 + QR, step 0.01, T = {t:g} after 100)"]
            + [f"{v:+.4f}" for v in ours]
            + [f"{ours.sum():+.1e}"],
            ["ours, the paper's window: T = 10 (10,000 steps of 0.001), per unit time"]
            + [f"{v:+.4f}" for v in window]
            + [f"{window.sum():+.1e}"],
            ["the same, per iteration (× 0.001)"]
            + [f"{v:+.2e}" for v in per_iter]
            + [f"{per_iter.sum():+.1e}"],
        ]
        self.p(_table(["largest first", "λ1", "λ2", "λ3", "sum"], rows))
        ratio = per_iter[0] / paper_sorted[0]
        self.p(
            f"\nOurs from (4, 3.5, 0): largest exponent **{ours[0]:+.4f} per unit time**, the three "
            f"sum to {ours.sum():+.1e} (the ABC flow preserves volume, so they must sum to 0; the "
            "paper's do too). The paper's largest, 3.8362e-6, is not a per-unit-time figure: even "
            f"read per iteration of h = 0.001 over its own 10-unit window ours is {per_iter[0]:.2e}, "
            f"{ratio:.0f}× the paper's. Whatever its normalisation, the sign is what the paper uses "
            "(λmax > 0: chaos), and that agrees.\n\n"
            'With `arnold_state="start"` each start seeds its own Arnold state (xr0, yr0, 0); the '
            "largest exponent from the Table 1 seeds:\n"
        )
        self.p(_table(["seed", "λ1 per unit time"], [[k, f"{v:+.4f}"] for k, v in seeds.items()]))
        self.p(
            f"\n{len(regular)} of the 10 seeds ({', '.join(regular) or 'none'}) have λ1 < 0.02, "
            "i.e. they lie on regular (KAM) orbits of the ABC flow, not in its chaotic sea: with "
            "this seeding not every start is chaotic. (Finite-time estimates on regular orbits "
            "decay like 1/T instead of being exactly 0.)"
        )

    def trajectories(self) -> None:
        self.h(2, "Fig. 2 — trajectories from (1, 1)")
        fig, axes = self._subplots(2, 2)
        out: dict[str, Any] = {}
        for r, seed in enumerate(SEEDINGS):
            path = self.robots[seed].trajectory((1.0, 1.0), 1500)
            out[seed] = {}
            for c, n in enumerate((800, 1500)):
                p = path[: n + 1]
                lo, hi = p.min(axis=0), p.max(axis=0)
                cov = self.ws.coverage(self.ws.compress(p))
                out[seed][str(n)] = {
                    "min": lo.tolist(),
                    "max": hi.tolist(),
                    "end": p[-1].tolist(),
                    "mapped_coverage": cov,
                }
                self._raw(axes[r, c], p, f"{seed}: n = {n}")
        self.res["fig2"] = out
        rows = [
            [seed, n, _pt(d["min"]), _pt(d["max"]), _pt(d["end"]), _pct(d["mapped_coverage"])]
            for seed, v in out.items()
            for n, d in v.items()
        ]
        self.p("Raw robot paths (not mapped), h = 0.1. The paper gives the figure only.\n")
        self.p(
            _table(
                ["arnold_state", "n", "min (x, y)", "max (x, y)", "end", "mapped coverage %"], rows
            )
        )
        self._save(fig, "fig02-trajectories", "Fig. 2: raw paths from (1, 1), n = 800 and 1500")

    def sensitivity(self) -> None:
        self.h(2, "Fig. 3 — sensitivity to the start")
        n = 1500
        cases: list[tuple[Seeding, tuple[float, float]]] = [
            ("start", (1.0, 1.0)),
            ("start", (4.0, 4.0)),
            ("fixed", (1.0, 1.0)),
        ]
        fig, axes = self._subplots(len(cases), 2)
        out: list[dict[str, Any]] = []
        for r, (seed, s0) in enumerate(cases):
            robot = self.robots[seed]
            s_off = (s0[0] + 0.01, s0[1] + 0.01)
            d = sensitivity(robot, s0, (0.01, 0.01), n)
            above = np.nonzero(d > 1.0)[0]
            out.append(
                {
                    "arnold_state": seed,
                    "start": list(s0),
                    "n": n,
                    "distance_min": float(d.min()),
                    "distance_max": float(d.max()),
                    "distance_end": float(d[-1]),
                    "first_n_above_1": int(above[0]) if above.size else None,
                }
            )
            a, b = robot.trajectory(s0, n), robot.trajectory(s_off, n)
            self._raw(axes[r, 0], a, f"{seed}: {_pt(s0, 0)} blue, {_pt(s_off)} purple dotted")
            axes[r, 0].plot(b[:, 0], b[:, 1], ":", color="purple", lw=0.8)
            axes[r, 0].plot(*b[-1], "D", color="black", ms=6)
            axes[r, 1].semilogy(d)
            axes[r, 1].set_ylim(1e-3, 1e2)
            axes[r, 1].set_xlabel("n")
            axes[r, 1].set_ylabel("distance")
            axes[r, 1].set_title(
                f"{seed}, from {_pt(s0, 0)}: distance between the paths", fontsize=9
            )
        self.res["fig3"] = out
        rows = [
            [
                v["arnold_state"],
                _pt(v["start"], 0),
                _fmt_n(v["first_n_above_1"]),
                f"{v['distance_min']:.5f}",
                f"{v['distance_max']:.3f}",
                f"{v['distance_end']:.3f}",
            ]
            for v in out
        ]
        self.p(
            f"Starts s and s + (0.01, 0.01), n = {n}; the distance between the two robot positions "
            "after each iteration (`ac.sensitivity`). The paper's pair is (1, 1) and (1.01, 1.01); "
            "it shows the figure only (the end points far apart).\n"
        )
        self.p(
            _table(
                ["arnold_state", "s", "first n with distance > 1", "min", "max", "at n = 1500"],
                rows,
            )
        )
        s1, s4, f = out
        lam = self.res["lyapunov"]["largest_by_seed"]
        self.p(
            f'\nWith `"fixed"` the distance stays between {f["distance_min"]:.5f} and '
            f"{f['distance_max']:.5f} (the start offset, 0.01·√2 = {0.01 * math.sqrt(2):.5f}): the "
            "Arnold state does not depend on the start, so the second path is the first one moved "
            'by (0.01, 0.01) and there is no sensitivity to the start at all. With `"start"` the '
            "offset also moves the Arnold state. From (1, 1) the distance grows to "
            f"{s1['distance_max']:.3f} by n = {n} (first above 1: {_fmt_n(s1['first_n_above_1'])}): "
            f"the seed (1, 1, 0) has λ1 = {lam['(1, 1, 0)']:+.4f}, "
            f"{'a regular orbit, so the separation grows slowly' if lam['(1, 1, 0)'] < 0.02 else 'chaotic'}. "
            f"From (4, 4) (λ1 = {lam['(4, 4, 0)']:+.4f}) it exceeds 1 at n = "
            f"{_fmt_n(s4['first_n_above_1'])} and reaches {s4['distance_max']:.1f}: the paper's "
            "Fig. 3 behaviour needs the start to seed the flow, and a chaotic seed."
        )
        self._save(fig, "fig03-sensitivity", "Fig. 3: sensitivity, s against s + (0.01, 0.01)")

    def tables_1_2(self) -> None:
        self.h(2, "Tables 1 and 2 — coverage by heading variable, n = 800")
        ws = self.ws
        out: dict[str, Any] = {"n": 800, "starts": [list(s) for s in TABLE1_STARTS]}
        for seed in SEEDINGS:
            out[seed] = {}
            for hd in HEADINGS:
                robot = ChaoticRobot(heading=hd, arnold_state=seed, mode=MODE)
                out[seed][hd] = [
                    ws.coverage(ws.compress(robot.trajectory(s, 800))) for s in TABLE1_STARTS
                ]
        lit = eq8_literal_trajectory((4.0, 3.5, 0.0, 1.0, 1.0), 800)
        step_dir = np.degrees(np.unwrap(np.arctan2(*np.diff(lit[400:], axis=0).T[::-1])))
        turn = float(np.ptp(step_dir))
        eq8 = {
            "fixed": [
                ws.coverage(ws.compress(eq8_literal_trajectory((4.0, 3.5, 0.0, *s), 800)))
                for s in TABLE1_STARTS
            ],
            "start": [
                ws.coverage(ws.compress(eq8_literal_trajectory((*s, 0.0, *s), 800)))
                for s in TABLE1_STARTS
            ],
        }
        out["eq8_literal_z"] = eq8
        out["eq8_literal_turn_deg_last_400"] = turn
        pt1 = PAPER["table1"]
        self.p(
            "Coverage (%) of the mapped trajectory (per-axis min–max Map, point coverage, 20 × 20 "
            "cells of 1) after 800 iterations, heading from x, y or z. The last column is the paper's Eq. 8 "
            "implemented literally (heading z), typos included — **not the model**, shown only to "
            "document the typos (see below)."
        )
        stats: dict[str, Any] = {}
        for seed in SEEDINGS:
            rows = []
            for i, s in enumerate(TABLE1_STARTS):
                row = [f"({int(s[0])}, {int(s[1])})"]
                for hd in HEADINGS:
                    row += [f"{pt1[hd][i]:.2f}", _pct(out[seed][hd][i])]
                rows.append(row + [_pct(eq8[seed][i])])
            st: dict[str, tuple[float, float]] = {
                hd: _sample_stats(out[seed][hd]) for hd in HEADINGS
            }
            st["eq8_literal_z"] = _sample_stats(eq8[seed])
            stats[seed] = {k: {"mean": m, "sd": sd} for k, (m, sd) in st.items()}
            for label, k in (("mean", 0), ("sample SD", 1)):
                row = [f"**{label}**"]
                for hd in HEADINGS:
                    row += [f"{PAPER['table2'][hd][k]:g}", _pct(st[hd][k])]
                rows.append(row + [_pct(st["eq8_literal_z"][k])])
            self.h(3, f'arnold_state = "{seed}"')
            self.p(
                _table(
                    [
                        "start",
                        "x paper",
                        "x ours",
                        "y paper",
                        "y ours",
                        "z paper",
                        "z ours",
                        "z, Eq. 8 literal",
                    ],
                    rows,
                )
            )
        out["stats"] = stats
        # Table 2 from the paper's own Table 1.
        derived = {hd: _sample_stats(pt1[hd]) for hd in HEADINGS}
        pop = {hd: float(np.std(pt1[hd])) for hd in HEADINGS}
        fixed_x = list(pt1["x"])
        fixed_x[0] = 56.75
        derived_fixed = _sample_stats(fixed_x)
        table2_ok = all(
            abs(derived[hd][0] - PAPER["table2"][hd][0]) < 5e-4
            and abs(derived[hd][1] - PAPER["table2"][hd][1]) < 5e-5
            for hd in HEADINGS
        )
        off_grid = [
            (hd, i, v)
            for hd in HEADINGS
            for i, v in enumerate(pt1[hd])
            if abs(v * 4 - round(v * 4)) > 1e-9
        ]
        out["paper_table2_from_table1"] = {
            hd: {"mean": derived[hd][0], "sample_sd": derived[hd][1], "population_sd": pop[hd]}
            for hd in HEADINGS
        }
        out["paper_table2_reproduced"] = table2_ok
        out["paper_off_grid_entries"] = [[hd, i, v] for hd, i, v in off_grid]
        self.h(3, "Table 2 from the paper's own Table 1")
        rows = [
            [
                hd,
                f"{PAPER['table2'][hd][0]:g}",
                f"{derived[hd][0]:.3f}",
                f"{PAPER['table2'][hd][1]:g}",
                f"{derived[hd][1]:.4f}",
                f"{pop[hd]:.4f}",
            ]
            for hd in HEADINGS
        ]
        self.p(
            _table(
                [
                    "heading",
                    "paper mean",
                    "mean of paper's Table 1",
                    "paper SD",
                    "sample SD (n − 1)",
                    "population SD (n)",
                ],
                rows,
            )
        )
        typo = ", ".join(f"{hd} at ({i}, {i}): {v}" for hd, i, v in off_grid) or "none"
        self.p(
            f"\nTable 2 {'follows exactly' if table2_ok else 'does **not** follow'} from Table 1 as "
            "printed, with the sample standard deviation. A coverage of 400 cells is a multiple of "
            f"0.25 %; entries of Table 1 that are not: {typo}. 56.76 is a typo for 56.75 (Table 2's "
            f"x mean 45.426 was computed with the typo; with 56.75 it would be {derived_fixed[0]:.3f})."
        )
        # Agreement.
        agree: dict[str, Any] = {}
        for seed in SEEDINGS:
            ours = np.array([out[seed][hd] for hd in HEADINGS]).ravel() * 100
            paper = np.array([pt1[hd] for hd in HEADINGS]).ravel()
            agree[seed] = {
                "exact_matches": int(np.sum(np.abs(ours - paper) < 0.125)),
                "mean_abs_diff": float(np.mean(np.abs(ours - paper))),
                "correlation": float(np.corrcoef(ours, paper)[0, 1]) if ours.std() > 0 else None,
                "all_starts_equal": {hd: bool(np.ptp(out[seed][hd]) == 0) for hd in HEADINGS},
            }
        out["agreement"] = agree
        self.res["table1"] = out
        rank = {
            seed: "".join(sorted(HEADINGS, key=lambda hd: -stats[seed][hd]["mean"]))
            for seed in SEEDINGS
        }
        self.res["table1"]["ranking"] = rank
        s, f = agree["start"], agree["fixed"]
        fx = {hd: _pct(out["fixed"][hd][0]) for hd in HEADINGS}
        self.p(
            "\n**Agreement.** Of the 30 entries, "
            f'"start" matches {s["exact_matches"]} to the printed 0.25 % (mean |difference| '
            f'{s["mean_abs_diff"]:.1f} points, correlation {_fmt_corr(s["correlation"])}); "fixed" matches '
            f'{f["exact_matches"]} (mean |difference| {f["mean_abs_diff"]:.1f}). With "fixed" '
            f"{'every start gives the same coverage' if all(f['all_starts_equal'].values()) else 'starts differ'}"
            f": z {fx['z']} %, x {fx['x']} %, y {fx['y']} % — the trajectories are translations of one "
            "path and the Map erases the translation; the paper's Table 1 cannot come from its own "
            "text's fixed (4, 3.5, 0). Ranking of the headings by mean coverage: paper zxy; ours "
            f'{rank["start"]} ("start"), {rank["fixed"]} ("fixed").\n\n'
            "**Eq. 8 as printed.** Its K1^y and K1^z use the wrong variables and every K2 stage is "
            "offset by K1^z. Implemented literally, the Arnold part settles and the heading freezes, "
            "so the path is (nearly) a straight line: from (4, 3.5, 0) the step direction turns by "
            f"{turn:.2f}° over the last 400 of 800 steps, and it covers {_span(eq8['fixed'])} % at "
            "every start (figure below). "
            "It is not the model; the package integrates Eq. 6 with Heun on the whole state."
        )
        fig, axes = self._subplots(1, 3)
        self._raw(axes[0, 0], lit, "Eq. 8 literal, (4, 3.5, 0), from (1, 1), n = 800", "tab:red")
        plot.plot_path(
            self.ws,
            self.ws.compress(lit),
            ax=axes[0, 1],
            title=f"Eq. 8 literal, mapped: {_pct(self.ws.coverage(self.ws.compress(lit)))} %",
        )
        model = self.robots["fixed"].trajectory((1.0, 1.0), 800)
        self._raw(axes[0, 2], model, "the model (Eq. 6, Heun), fixed, n = 800")
        self._save(
            fig, "eq8-literal", "Eq. 8 implemented literally (typos included) against the model"
        )

    def bounded(self) -> None:
        self.h(2, "Figs. 4–5 — the raw path in the workplace against the compressed path")
        ws = self.ws
        out = {}
        figs = {k: self._subplots(2, 4, 3.2) for k in ("raw", "mapped")}
        for r, seed in enumerate(SEEDINGS):
            robot = self.robots[seed]
            raw = coverage_vs_iterations(ws, robot, (10.0, 10.0), FIG4_N, compressed=False)
            mapped = coverage_vs_iterations(ws, robot, (10.0, 10.0), FIG4_N, compressed=True)
            full = robot.trajectory((10.0, 10.0), max(FIG4_N))
            inside = [
                float(np.mean((full[: n + 1] >= 0).all(1) & (full[: n + 1] <= 20).all(1)))
                for n in FIG4_N
            ]
            out[seed] = {
                "n": list(FIG4_N),
                "raw": raw["coverage"].tolist(),
                "mapped": mapped["coverage"].tolist(),
                "inside_fraction": inside,
            }
            for c, n in enumerate(FIG4_N):
                p = full[: n + 1]
                plot.plot_path(
                    ws,
                    p,
                    ax=figs["raw"][1][r, c],
                    title=f"{seed}: n = {n}, {_pct(raw['coverage'][c])} %",
                )
                plot.plot_path(
                    ws,
                    ws.compress(p),
                    ax=figs["mapped"][1][r, c],
                    title=f"{seed}: n = {n}, {_pct(mapped['coverage'][c])} %",
                )
        self.res["fig4_5"] = out
        rows = []
        for seed, d in out.items():
            for i, n in enumerate(FIG4_N):
                pap = PAPER["table3"].get(n)
                rows.append(
                    [
                        seed,
                        n,
                        _pct(d["raw"][i]),
                        _pct(d["inside_fraction"][i]),
                        _pct(d["mapped"][i]),
                        f"{pap:.2f}" if pap else "—",
                    ]
                )
        self.p(
            "From (10, 10). *Raw*: the unmapped path, points outside Ω ignored (Fig. 4). "
            "*Mapped*: the whole path compressed into Ω (Fig. 5). The paper gives numbers only "
            "through Table 3 (n = 3000).\n"
        )
        self.p(
            _table(
                [
                    "arnold_state",
                    "n",
                    "raw coverage %",
                    "points inside Ω %",
                    "mapped coverage %",
                    "paper (Table 3) %",
                ],
                rows,
            )
        )
        sat = {s: d["raw"][2] == d["raw"][3] for s, d in out.items()}
        self.res["fig4_5"]["raw_unchanged_4000_to_10000"] = sat
        self.p(
            "\nThe paper: for n > 4000 the raw covered area no longer grows (the path leaves Ω and "
            "never comes back). Ours from n = 4000 to 10000: "
            + "; ".join(
                f'"{s}" {"unchanged" if v else "still grows"} ({_pct(out[s]["raw"][2])} → '
                f"{_pct(out[s]['raw'][3])} %)"
                for s, v in sat.items()
            )
            + "."
        )
        self._save(figs["raw"][0], "fig04-raw-in-workplace", "Fig. 4: raw path in Ω from (10, 10)")
        self._save(figs["mapped"][0], "fig05-compressed", "Fig. 5: the compressed (mapped) path")

    def table_3(self) -> None:
        self.h(2, "Table 3 and Figs. 6–7 — coverage against n")
        ws = self.ws
        cfg = self.cfg
        ns = list(range(cfg.curve_step, 20000 + 1, cfg.curve_step))
        out: dict[str, Any] = {"table3_n": list(TABLE3_N), "curve_n": ns}
        fig, axes = self._subplots(1, 2, 4.6)
        for seed in SEEDINGS:
            robot = self.robots[seed]
            t3 = coverage_vs_iterations(ws, robot, (10.0, 10.0), TABLE3_N)["coverage"]
            curves = {}
            for k, start in enumerate(((10.0, 10.0), (3.0, 3.0))):
                cov = coverage_vs_iterations(ws, robot, start, ns)["coverage"]
                curves[f"({start[0]:g}, {start[1]:g})"] = cov.tolist()
                axes[0, k].plot(ns, cov * 100, lw=0.9, label=f"ours, {seed}")
            out[seed] = {
                "table3": t3.tolist(),
                "curves": curves,
                "exact_matches": int(
                    np.sum(np.abs(t3 * 100 - np.array(list(PAPER["table3"].values()))) < 0.125)
                ),
            }
        axes[0, 0].plot(
            TABLE3_N, list(PAPER["table3"].values()), "ks", ms=4, label="paper, Table 3"
        )
        for k, title in enumerate(("Fig. 6: from (10, 10)", "Fig. 7: from (3, 3)")):
            axes[0, k].set_xlabel("n")
            axes[0, k].set_ylabel("mapped coverage %")
            axes[0, k].set_title(title, fontsize=9)
            axes[0, k].legend(fontsize=7)
        rows = [
            [
                n,
                f"{PAPER['table3'][n]:.2f}",
                _pct(out["start"]["table3"][i]),
                _pct(out["fixed"]["table3"][i]),
            ]
            for i, n in enumerate(TABLE3_N)
        ]
        self.p("Mapped coverage (%) from (10, 10) at the paper's 20 horizons.\n")
        self.p(_table(["n", "paper", "ours, start", "ours, fixed"], rows))
        # Table 3's n = 200.
        expected = 1.0 - (1.0 - 1.0 / ws.n_cells) ** 201
        rng = np.random.default_rng(0)
        best = 0.0
        for _ in range(cfg.random_states):
            robot = ChaoticRobot(arnold_state=tuple(rng.uniform(0.0, 2 * math.pi, 3)), mode=MODE)
            best = max(best, ws.coverage(ws.compress(robot.trajectory((10.0, 10.0), 200))))
        out["n200"] = {
            "random_points_expected": expected,
            "random_states": cfg.random_states,
            "best_random_state": best,
        }
        peak = {}
        for seed in SEEDINGS:
            for start, cov in out[seed]["curves"].items():
                i = int(np.argmax(cov))
                peak[f"{seed} {start}"] = {"n": ns[i], "coverage": cov[i], "at_20000": cov[-1]}
        out["peaks"] = peak
        self.res["table3"] = out
        self.p(
            f'\nExact matches (to 0.25 %): "start" {out["start"]["exact_matches"]} of 20, "fixed" '
            f'{out["fixed"]["exact_matches"]} of 20. With "fixed" the curves from (10, 10) and (3, 3) '
            f"are {'identical' if out['fixed']['curves']['(10, 10)'] == out['fixed']['curves']['(3, 3)'] else 'different'}"
            " (translations again).\n\n"
            "**n = 200 is out of reach.** The paper's 46.25 % is 185 cells from 201 points. 201 "
            f"points dropped uniformly at random cover {_pct(expected)} % on average "
            f"(1 − (399/400)^201); over {cfg.random_states:,} random Arnold initial states "
            f"(uniform in [0, 2π)³, seed 0) the best mapped coverage at n = 200 was {_pct(best)} %. "
            "A 0.1-step path is correlated, so it covers fewer cells than random points.\n\n"
            "**Shape of the curves** (the paper: high at moderate n, falling at large n because the "
            "Map squeezes an ever longer excursion into Ω): peak and value at n = 20000:\n"
        )
        self.p(
            _table(
                ["curve", "peak n", "peak %", "at n = 20000 %"],
                [[k, v["n"], _pct(v["coverage"]), _pct(v["at_20000"])] for k, v in peak.items()],
            )
        )
        self.p(
            "\nThe paper's peak among its 20 samples: 66.00 % at n = 9300, 62.50 % at n = 1200; "
            "9.75 % at n = 17300 and 19200 — exactly what a straight line covers after the Map "
            f"(our literal Eq. 8 gives {_span(self.res['table1']['eq8_literal_z']['fixed'])} %), as "
            "if the paper's path ended up running straight."
        )
        self._save(fig, "fig06-07-coverage-vs-n", "Figs. 6–7: mapped coverage against n")

    def candidates(self) -> None:
        self.h(2, "Figs. 8–11 — building the candidate set (Algorithm 1)")
        ws, cfg = self.ws, self.cfg
        out: dict[str, Any] = {}
        fig8, ax8 = self._subplots(2, 2)
        fig9, ax9 = self._subplots(1, 2, 4.4)
        for r, seed in enumerate(SEEDINGS):
            robot = self.robots[seed]
            raw = robot.trajectory((0.0, 0.0), 800)
            m = ws.compress(raw)
            one = build_candidates(ws, robot, [[0.0, 0.0]], PAPER_HORIZONS, 0.0)
            out[seed] = {
                "fig8_coverage": ws.coverage(m),
                "horizons": one.horizons.tolist(),
                "coverage_12": one.coverage.tolist(),
                "mapped_starts_12": one.mapped_starts.tolist(),
            }
            self._raw(ax8[r, 0], raw, f"{seed}: (0, 0), n = 800, raw")
            plot.plot_path(
                ws,
                m,
                ax=ax8[r, 1],
                title=f"{seed}: mapped, {_pct(ws.coverage(m))} % "
                f"(paper {PAPER['fig8_coverage']:.2f} %)",
            )
            ax9[0, 0].plot(one.horizons, one.coverage * 100, "o-", label=seed)
            ms = one.mapped_starts
            ax9[0, 1].plot(
                ms[:, 0],
                ms[:, 1],
                "o-" if seed == "start" else "s--",
                mfc="none",
                label=seed,
                lw=0.6,
                clip_on=False,
            )
            ax9[0, 1].plot(*ms[0], "ko", ms=9, mfc="none", clip_on=False)
        ax9[0, 0].axhline(PAPER_THRESHOLD * 100, color="0.5", ls=":", label="threshold 40 %")
        ax9[0, 0].plot([800], [PAPER["fig8_coverage"]], "k*", ms=10, label="paper, n = 800")
        ax9[0, 0].set(
            xlabel="n",
            ylabel="mapped coverage %",
            title="Fig. 9: coverage of (0, 0), n = 800..1900",
        )
        ax9[0, 1].set(
            xlim=(0, 20),
            ylim=(0, 20),
            aspect="equal",
            title="Fig. 10: the 12 mapped starts (black O: n = 800)",
        )
        for a, loc in zip(ax9[0], ("lower right", "lower left"), strict=True):
            a.legend(fontsize=7, loc=loc)
            a.title.set_fontsize(9)
        self._save(
            fig8,
            "fig08-candidate-00",
            "Fig. 8: the trajectory of (0, 0) at n = 800, raw and mapped",
        )
        rows = [
            [
                seed,
                _pct(out[seed]["fig8_coverage"]),
                f"{PAPER['fig8_coverage']:.2f}",
                ", ".join(_pct(c) for c in out[seed]["coverage_12"]),
            ]
            for seed in SEEDINGS
        ]
        self.p(
            _table(
                [
                    "arnold_state",
                    "(0, 0), n = 800, mapped %",
                    "paper %",
                    "coverage % at n = 800, 900, …, 1900",
                ],
                rows,
            )
        )
        self._save(fig9, "fig09-10-horizons-00", "Figs. 9–10: the 12 horizons of (0, 0)")
        # Fig. 11: the set.
        starts = start_grid(0.0, 10.0, cfg.grid_step)
        fig11, ax11 = self._subplots(2, 3, 3.8)
        for r, seed in enumerate(SEEDINGS):
            robot = self.robots[seed]
            c = build_candidates(
                ws,
                robot,
                starts,
                cfg.horizons,
                PAPER_THRESHOLD,
                progress=self.progress(f"candidates, {seed}"),
            )
            self.cands[seed] = c
            shown, note = c, f"threshold {PAPER_THRESHOLD:.0%}"
            if len(c) == 0:
                shown = build_candidates(ws, robot, starts, cfg.horizons, 0.0)
                note = "threshold 0; at 40 %: none"
            sel = shown.starts[:: len(cfg.horizons)]
            first = shown.coverage[:: len(cfg.horizons)]
            distinct = int(np.unique(np.round(shown.mapped_starts, 9), axis=0).shape[0])
            out[seed]["set"] = {
                "grid_step": cfg.grid_step,
                "horizons": list(cfg.horizons),
                "n_starts": c.n_starts,
                "selected_starts": c.n_selected,
                "records": len(c),
                "cells_with_mapped_start": ws.coverage(c.mapped_starts) if len(c) else 0.0,
                "mapped_starts_on_boundary": float(np.mean(_on_boundary(ws, c.mapped_starts)))
                if len(c)
                else None,
                "mapped_ends_on_boundary": float(np.mean(_on_boundary(ws, c.mapped_ends)))
                if len(c)
                else None,
                "shown": note,
                "shown_records": len(shown),
                "shown_distinct_mapped_starts": distinct,
                "shown_cells_with_mapped_start": ws.coverage(shown.mapped_starts),
            }
            a = ax11[r]
            sc = a[0].scatter(sel[:, 0], sel[:, 1], c=first * 100, s=4, cmap="viridis")
            a[0].figure.colorbar(sc, ax=a[0], shrink=0.7, label="coverage % at first horizon")
            a[0].set(
                xlim=(-0.3, 10.3),
                ylim=(-0.3, 10.3),
                aspect="equal",
                title=f"{seed}: selected raw starts ({note})",
            )
            sc = a[1].scatter(
                shown.mapped_starts[:, 0],
                shown.mapped_starts[:, 1],
                c=shown.horizons,
                s=5,
                cmap="plasma",
                clip_on=False,
            )
            a[1].figure.colorbar(sc, ax=a[1], shrink=0.7, label="n")
            a[1].set(
                xlim=(0, 20),
                ylim=(0, 20),
                aspect="equal",
                title=f"{seed}: {distinct} distinct mapped starts",
            )
            counts = ws.visit_counts(shown.mapped_starts)
            im = a[2].imshow(
                np.log10(1 + counts), origin="lower", extent=(0, 20, 0, 20), cmap="magma"
            )
            a[2].figure.colorbar(im, ax=a[2], shrink=0.7, label="log10(1 + mapped starts in cell)")
            a[2].set_title(
                f"{seed}: cells with a mapped start {_pct(ws.coverage(shown.mapped_starts))} %"
            )
            for ax in a:
                ax.title.set_fontsize(8)
        self.res["candidates"] = out
        rows = []
        for seed in SEEDINGS:
            d = out[seed]["set"]
            rows.append(
                [
                    seed,
                    d["n_starts"],
                    d["selected_starts"],
                    d["records"],
                    _pct(d["cells_with_mapped_start"]),
                    *(
                        "—" if d[k] is None else _pct(d[k])
                        for k in ("mapped_starts_on_boundary", "mapped_ends_on_boundary")
                    ),
                ]
            )
        self.p(
            f"\nThe set: raw starts on [0, 10]² step {cfg.grid_step:g} "
            f"({'the paper' if cfg.grid_step == 0.1 else 'reduced; the paper: 0.1'}), horizons "
            f"{cfg.horizons[0]}..{cfg.horizons[-1]} ({len(cfg.horizons)}), threshold 40 %.\n"
        )
        self.p(
            _table(
                [
                    "arnold_state",
                    "raw starts",
                    "selected",
                    "records",
                    "cells holding a mapped start %",
                    "mapped starts on ∂Ω %",
                    "mapped ends on ∂Ω %",
                ],
                rows,
            )
        )
        ss = out["start"]["set"]
        if ss["records"]:
            self.p(
                f'\nWith "start", {_pct(ss["mapped_starts_on_boundary"])} % of the mapped starts '
                "lie on ∂Ω (a raw start is often the extreme of its own trajectory along x or y, "
                "which the Map sends to the edge) and they reach "
                f"{_pct(ss['cells_with_mapped_start'])} % of the cells: the set does not cover Ω "
                "evenly, which the paper itself lists as future work 1."
            )
        fs = out["fixed"]["set"]
        self.p(
            f'\nWith "fixed" no start reaches 40 % (each covers the same '
            f"{_pct(out['fixed']['coverage_12'][0])} % at n = 800), so the set is empty and the "
            f"planner cannot run. Even at threshold 0, its {fs['shown_records']:,} records have only "
            f"{fs['shown_distinct_mapped_starts']} distinct mapped starts: the Map erases the "
            "translation, so every raw start lands on the same points. The paper's Fig. 11 (mapped "
            "starts spread over Ω) needs the start to seed the flow. The paper gives no count for "
            "its set."
        )
        self._save(
            fig11,
            "fig11-candidate-set",
            "Fig. 11: the candidate set — raw starts, mapped starts, their density over Ω",
        )

    def contraction(self) -> None:
        self.h(2, "Fig. 13 — the contraction example")
        ws = self.ws
        pf = PAPER["fig13"]
        fig, axes = self._subplots(2, 4, 3.2)
        out = {}
        rows = []
        for r, seed in enumerate(SEEDINGS):
            raw = self.robots[seed].trajectory((8.0, 8.0), 800)
            m = ws.compress(raw)
            d: dict[str, Any] = {"mapped_start": m[0].tolist(), "mapped": ws.coverage(m)}
            rows.append([seed, "mapped", _pt(m[0], 1), "—", _pct(d["mapped"]), "49", "—"])
            self._raw(axes[r, 0], raw, f"{seed}: (8, 8), n = 800")
            title = f"mapped {_pct(d['mapped'])} %, start {_pt(m[0], 1)}"
            plot.plot_path(ws, m, ax=axes[r, 1], title=title)
            d["targets"] = []
            for c, (tgt, paper) in enumerate(pf["targets"].items()):
                k = ws.contraction(m, tgt)
                cov = ws.coverage(k.path)
                dist = math.dist(m[0], tgt)
                d["targets"].append(
                    {
                        "target": list(tgt),
                        "distance": dist,
                        "coverage": cov,
                        "factors": list(k.factors),
                    }
                )
                rows.append([seed, "contracted", _pt(tgt, 0), f"{dist:.2f}", _pct(cov),
                             f"{paper:.0f}", _pt(k.factors, 3)])  # fmt: skip
                title = f"to {_pt(tgt, 0)}: {_pct(cov)} %, k = {_pt(k.factors)}"
                plot.plot_path(ws, k.path, ax=axes[r, 2 + c], title=title)
            by_dist = sorted(d["targets"], key=lambda t: t["distance"])
            covs = [d["mapped"]] + [t["coverage"] for t in by_dist]
            d["farther_lower"] = all(a > b for a, b in zip(covs, covs[1:], strict=False))
            out[seed] = d
        for ax in axes.flat:
            ax.title.set_fontsize(8)
        self.res["fig13"] = out
        self.p(
            f"Start (8, 8), n = 800. The paper's mapped start is {_pt(pf['mapped_start'], 1)}. "
            "*Distance*: from the mapped start to the target.\n"
        )
        header = ["arnold_state", "trajectory", "start", "distance", "coverage %", "paper %",
                  "factors (kx, ky)"]  # fmt: skip
        self.p(_table(header, rows))
        holds = [s for s in SEEDINGS if out[s]["farther_lower"]]
        self.p(
            "\nThe paper's qualitative point — contraction costs coverage, the more the farther the "
            "target from the mapped start — "
            + (f"holds for ours with {' and '.join(f'`{s}`' for s in holds)}" if holds else "does not hold for ours")
            + (f" but not with {' and '.join(f'`{s}`' for s in SEEDINGS if s not in holds)}"
               if 0 < len(holds) < len(SEEDINGS) else "")
            + "."
        )  # fmt: skip
        self._save(
            fig,
            "fig13-contraction",
            "Fig. 13: (8, 8) at n = 800 — raw, mapped, contracted to (11, 11) and (15, 16)",
        )

    def planner(self) -> None:
        self.h(2, "Fig. 14 — the complete-coverage plan from (10, 10) to 90 %")
        ws, cfg = self.ws, self.cfg
        pp = PAPER["plan"]
        sets: list[tuple[str, CandidateSet]] = [(f"grid {cfg.grid_step:g}", self.cands["start"])]
        for step in cfg.extra_plan_grids:
            progress = self.progress(f"candidates, start, grid {step:g}")
            grid = start_grid(0.0, 10.0, step)
            c = build_candidates(ws, self.robots["start"], grid, cfg.horizons, progress=progress)
            sets.append((f"grid {step:g}", c))
        runs: list[tuple[Seeding, str, str, CandidateSet]] = [
            ("start", label, rule, c) for label, c in sets for rule in PLAN_RULES
        ]
        out: dict[str, Any] = {"runs": []}
        try:
            plan_coverage(ws, self.robots["fixed"], (10.0, 10.0), 0.90, self.cands["fixed"])
            out["fixed_40"] = "ran"
        except EmptyCandidatesError as exc:
            out["fixed_40"] = f"EmptyCandidatesError: {exc}"
        grid = start_grid(0.0, 10.0, cfg.grid_step)
        zero = build_candidates(ws, self.robots["fixed"], grid, cfg.horizons, 0.0)
        runs.append(("fixed", f"grid {cfg.grid_step:g}, threshold 0", "package", zero))
        fig, axes = self._subplots(2, len(runs), 3.8)
        for col, (seed, label, rule, cands) in enumerate(runs):
            p = plan_coverage(ws, self.robots[seed], (10.0, 10.0), 0.90, cands,
                              max_iterations=cfg.plan_max_iterations, **PLAN_RULES[rule])  # fmt: skip
            d = {"arnold_state": seed, "label": label, "rule": rule, "records": len(cands),
                 **_plan_summary(ws, p)}  # fmt: skip
            out["runs"].append(d)
            title = f"{seed}, {label}, {rule} rule:\n{len(p.sections)} sections, n = {p.iterations}, {_pct(p.coverage)} %"
            plot.plot_path(ws, p.path, ax=axes[0, col], title=title)
            curve = ws.coverage_curve(p.path)
            axes[1, col].plot(curve * 100, lw=0.8)
            axes[1, col].axhline(90, color="0.5", ls=":")
            if len(p.sections) <= 60:
                for sec in p.sections:
                    axes[1, col].axvline(sec.first_index, color="0.85", lw=0.5, zorder=0)
            scale = "log" if p.iterations > 50_000 else "linear"
            axes[1, col].set(xlabel="iteration", ylabel="coverage %", xscale=scale)
            axes[1, col].set_title(f"{p.status}: {p.reason}", fontsize=8)
            axes[0, col].title.set_fontsize(8)
        self.res["plan"] = out
        rows: list[list[Any]] = [["paper", "0.1", "paper", "—", pp["sections"], pp["iterations"],
                                  "—", f"{pp['coverage']:.2f}", "reached", "—"]]  # fmt: skip
        for d in out["runs"]:
            rows.append([d["arnold_state"], d["label"], d["rule"], d["records"], d["sections"],
                         d["iterations"], _fmt_n(d["reached_at"]), _pct(d["coverage"]),
                         f"{d['status']} ({d['reason']})", d["sections_with_zero_factor"]])  # fmt: skip
        self.p(
            "Each candidate used once, target 90 %, at most "
            f"{cfg.plan_max_iterations:,} iterations. Two selection rules: *literal*, the paper's — "
            "the candidate whose mapped start is nearest the current end "
            "(`avoid_walls=False, min_factor=0`); *package*, the default of `ac.plan_coverage` — the "
            "nearest candidate whose contracted end stays off the walls and whose factors are both "
            "≥ 0.5, falling back in tiers.\n"
        )
        header = ["arnold_state", "candidate set", "rule", "records", "sections", "iterations",
                  "90 % first reached at", "coverage %", "status", "sections with a zero factor"]  # fmt: skip
        self.p(_table(header, rows))
        text = (
            f'\nWith "fixed" and the paper\'s 40 % threshold the planner cannot run: '
            f"{out['fixed_40']}. Lowering the threshold to 0 lets it run, but the plan stalls at "
            f"{_pct(out['runs'][-1]['coverage'])} %: every raw start gives the same mapped "
            "trajectory at a given horizon, so the sections repeat a few shapes.\n"
        )
        trapped = [d for d in out["runs"] if d["rule"] == "literal" and d["status"] != "reached"
                   and d["end_on_boundary"]]  # fmt: skip
        if trapped:
            d = trapped[0]
            fix = next(
                x for x in out["runs"] if x["label"] == d["label"] and x["rule"] == "package"
            )
            ends = self.res["candidates"]["start"]["set"]["mapped_ends_on_boundary"] or 0.0
            text += (
                f"\n**The boundary trap.** With the literal rule on the {d['label']} set the plan "
                f"stops at {_pct(d['coverage'])} %. From section {d['first_zero_factor_section']} on, "
                "the current end lies on the boundary of Ω: a section ended at its own minimum or "
                f"maximum of x or y, which the Map puts on ∂Ω ({_pct(ends)} % of the records end "
                "there). Contracting any candidate whose mapped start is not on that same edge then "
                "has factor 0 on that axis (`ex == W` with `sx < W` collapses the axis onto W), so "
                "every later section is squeezed onto the edge and the end never leaves it: "
                f"{d['sections_with_zero_factor']} of {d['sections']} sections have a zero factor. "
                "The paper does not discuss the case. The package's rule avoids it: on the same set "
                f"it {'reaches' if fix['status'] == 'reached' else 'does not reach'} 90 % with "
                f"{fix['sections']} sections, n = {fix['iterations']}, {_pct(fix['coverage'])} %.\n"
            )
        self.p(text)
        self._save(
            fig,
            "fig14-plan",
            "Fig. 14: the plan from (10, 10) to 90 % and its coverage against iterations",
        )

    def mirror(self) -> None:
        self.h(2, "Figs. 15–16 — the mirror-mapping baseline")
        ws, cfg = self.ws, self.cfg
        out: dict[str, Any] = {}
        for mode in ("position", "fold"):
            fig, axes = self._subplots(2, len(MIRROR_NF), 3.4)
            for r, seed in enumerate(SEEDINGS):
                runs_nf = []
                for c, nf in enumerate(MIRROR_NF):
                    run = mirror_mapping(
                        ws,
                        self.robots[seed],
                        (10.0, 10.0),
                        cfg.mirror_max_n,
                        mode,
                        until_reflections=nf,
                    )
                    runs_nf.append(
                        {
                            "nf": nf,
                            "reflections": run.reflections,
                            "n": run.iterations,
                            "coverage": run.coverage,
                            "per_step": run.reflections / run.iterations,
                            "near_wall": wall_fraction(ws, run.path),
                            "turns": winding_turns(ws, run.path),
                        }
                    )
                    plot.plot_path(
                        ws,
                        run.path,
                        ax=axes[r, c],
                        markers=run.reflection_points,
                        title=f"{seed}: n_f = {run.reflections}, n = {run.iterations}, {_pct(run.coverage)} %",
                    )
                    axes[r, c].title.set_fontsize(8)
                out.setdefault(seed, {})[mode] = runs_nf
            self._save(
                fig,
                f"fig16-mirror-{mode}",
                f'Fig. 16, mode "{mode}": from (10, 10) until n_f = 20, 100, 500, 1500',
            )
        self.res["mirror"] = out
        uniform_wall = 1.0 - ((ws.width - 2) * (ws.height - 2)) / (ws.width * ws.height)
        rows = []
        for nf in MIRROR_NF:
            pn, pc = PAPER["mirror"][nf]
            rows.append(["paper", "(shown)", nf, pn, f"{pc:.2f}", "—", "—", "—"])
            for seed in SEEDINGS:
                for mode in ("position", "fold"):
                    d = next(x for x in out[seed][mode] if x["nf"] == nf)
                    rows.append(
                        [
                            seed,
                            mode,
                            d["reflections"],
                            d["n"],
                            _pct(d["coverage"]),
                            f"{d['per_step']:.3f}",
                            _pct(d["near_wall"]),
                            f"{d['turns']:+.1f}",
                        ]
                    )
        self.p(
            "Start (10, 10); the raw dynamics run inside Ω and each step that would leave it is "
            "mirrored (one reflection). `position`: only the position is mirrored, the heading keeps "
            "its value; `fold`: the direction of travel is mirrored too. *Near wall*: points within "
            f"1 of ∂Ω (uniform: {_pct(uniform_wall)} %). *Turns*: turns around the centre "
            f"(negative: clockwise). Runs stop at n_f reflections or {cfg.mirror_max_n:,} iterations.\n"
        )
        self.p(
            _table(
                [
                    "arnold_state",
                    "mode",
                    "n_f",
                    "n",
                    "coverage %",
                    "reflections/step",
                    "near wall %",
                    "turns",
                ],
                rows,
            )
        )
        d = out["fixed"]["position"][0]
        self.p(
            f"\nThe paper's first panel (n_f = 20 at n = 418, 12 %) is matched by `position` mode with "
            f'"fixed": n = {d["n"]}, {_pct(d["coverage"])} %. Position mode is what the paper shows — '
            "the robot hugs the wall (about "
            f"{out['fixed']['position'][-1]['per_step']:.2f} reflections per step, "
            f"{_pct(out['fixed']['position'][-1]['near_wall'])} % of points within 1 of the wall). "
            "Later panels are chaotic horizons of several thousand steps (two algebraically equal "
            "Heun codings diverge after about 3800 steps), so they cannot be matched across implementations."
        )

    # -- summary and closing ----------------------------------------------------------------------
    def summary(self) -> str:
        r = self.res
        t1, t3, c13 = r["table1"], r["table3"], r["fig13"]
        plan = r["plan"]["runs"]
        mir = r["mirror"]

        def mcell(seed: str, i: int) -> str:
            d = mir[seed]["position"][i]
            return f"n = {d['n']}, {_pct(d['coverage'])} %"

        def plan_cell(d: dict[str, Any]) -> str:
            return (
                f"{d['sections']} sections, n = {d['iterations']}, {_pct(d['coverage'])} % "
                f"({d['label']}, {d['rule']} rule, {d['status']})"
            )

        start_plans = "; ".join(plan_cell(d) for d in plan if d["arnold_state"] == "start")
        rows = [
            [
                "λmax (Lyapunov)",
                "3.8362e-6",
                f"{r['lyapunov']['ours'][0]:+.4f} per unit time, from (4, 3.5, 0) (both)",
                "same",
            ],
            [
                "Fig. 3: paths from s and s + (0.01, 0.01)",
                "end far apart",
                "; ".join(
                    f"from {_pt(v['start'], 0)}: max distance {v['distance_max']:.2f}"
                    for v in r["fig3"]
                    if v["arnold_state"] == "start"
                ),
                "distance constant "
                + " / ".join(
                    f"{v['distance_max']:.4f}" for v in r["fig3"] if v["arnold_state"] == "fixed"
                ),
            ],
            [
                "Table 1, mean coverage z / x / y %",
                "47.60 / 45.43 / 39.75",
                " / ".join(_pct(t1["stats"]["start"][hd]["mean"]) for hd in "zxy"),
                " / ".join(_pct(t1["stats"]["fixed"][hd]["mean"]) for hd in "zxy"),
            ],
            [
                "Table 1, entries matching (of 30)",
                "—",
                str(t1["agreement"]["start"]["exact_matches"]),
                str(t1["agreement"]["fixed"]["exact_matches"]),
            ],
            [
                "Table 2 (mean x / y / z %) from the paper's Table 1",
                "45.426 / 39.75 / 47.60",
                "reproduced with the sample SD"
                if t1["paper_table2_reproduced"]
                else "not reproduced",
                "(the paper's own numbers)",
            ],
            [
                "Table 3, n = 200 from (10, 10) %",
                "46.25",
                _pct(t3["start"]["table3"][0]),
                _pct(t3["fixed"]["table3"][0]),
            ],
            [
                "Table 3, entries matching (of 20)",
                "—",
                str(t3["start"]["exact_matches"]),
                str(t3["fixed"]["exact_matches"]),
            ],
            [
                "Fig. 8: (0, 0), n = 800, mapped %",
                "41.25",
                _pct(r["candidates"]["start"]["fig8_coverage"]),
                _pct(r["candidates"]["fixed"]["fig8_coverage"]),
            ],
            ["Fig. 13: (8, 8) mapped % / to (11, 11) / to (15, 16)", "49 / 41 / 25"]
            + [
                " / ".join(
                    [_pct(c13[s]["mapped"])] + [_pct(t["coverage"]) for t in c13[s]["targets"]]
                )
                for s in SEEDINGS
            ],
            [
                "Fig. 14: plan from (10, 10) to 90 %",
                "6 sections, n = 7100, 91 %",
                start_plans,
                "cannot run (empty set)" if r["plan"]["fixed_40"] != "ran" else "ran",
            ],
            ["Fig. 16a: mirror, n_f = 20", "n = 418, 12 %", mcell("start", 0), mcell("fixed", 0)],
            [
                "Fig. 16d: mirror, n_f = 1500",
                "n = 7121, 62.5 %",
                mcell("start", -1),
                mcell("fixed", -1),
            ],
        ]
        return _table(["item", "paper", 'ours, arnold_state = "start"', 'ours, "fixed"'], rows)

    def closing(self) -> None:
        """Every claim checked, sorted into matches and mismatches by the measured numbers."""
        r = self.res
        t1, t3, mir, c13, lyap = r["table1"], r["table3"], r["mirror"], r["fig13"], r["lyapunov"]
        a1, n200 = t1["agreement"], t3["n200"]
        items: list[tuple[bool, str]] = []

        def add(ok: bool, text: str) -> None:
            items.append((bool(ok), text))

        add(
            t1["paper_table2_reproduced"],
            "Table 2 follows from Table 1 as printed, with the sample standard deviation (n − 1). "
            "Table 1's 56.76 is a typo for 56.75 (a coverage of 400 cells is a multiple of 0.25 %); "
            "Table 2's x mean 45.426 was computed with the typo.",
        )
        add(
            min(a1[s]["exact_matches"] for s in SEEDINGS) >= 27,
            f'Table 1: {a1["start"]["exact_matches"]} of 30 entries match with `"start"`, '
            f'{a1["fixed"]["exact_matches"]} with `"fixed"` (mean |difference| '
            f"{a1['start']['mean_abs_diff']:.1f} and {a1['fixed']['mean_abs_diff']:.1f} points). "
            f"Ranking of the headings by mean: paper z, x, y; ours {', '.join(t1['ranking']['start'])}.",
        )
        f8 = [r["candidates"][s]["fig8_coverage"] for s in SEEDINGS]
        add(
            any(abs(100 * v - PAPER["fig8_coverage"]) < 0.125 for v in f8),
            f"Fig. 8: (0, 0) at n = 800 covers {_pct(f8[0])} % / {_pct(f8[1])} % (start / fixed); "
            "paper 41.25 % (its Table 1 z entry).",
        )
        add(
            min(t3[s]["exact_matches"] for s in SEEDINGS) >= 18,
            f"Table 3: {t3['start']['exact_matches']} and {t3['fixed']['exact_matches']} of 20 "
            "entries match. Its n = 200 value, 46.25 %, is out of reach of a path of 201 points of "
            f"step 0.1: uniformly random points cover {_pct(n200['random_points_expected'])} % on "
            f"average, and the best of {n200['random_states']:,} random Arnold states covered "
            f"{_pct(n200['best_random_state'])} %.",
        )
        add(
            lyap["ours"][0] > 0 and abs(lyap["sum"]) < 1e-3,
            f"Lyapunov, sign: the largest exponent is positive ({lyap['ours'][0]:+.4f} per unit "
            f"time) and the three sum to {lyap['sum']:+.0e} (volume-preserving flow), as the "
            "paper's do.",
        )
        per_iter = lyap["paper_setup_window_per_iteration"][0]
        add(
            0.5 < per_iter / PAPER["lyapunov"]["lambda2"] < 2,
            f"Lyapunov, magnitude: the paper's 3.8362e-6 is not per unit time (ours "
            f"{lyap['ours'][0]:+.4f}); even per iteration of h = 0.001 over the paper's 10-unit "
            f"window ours is {per_iter:.2e}.",
        )
        fixed_equal = all(a1["fixed"]["all_starts_equal"].values())
        add(
            not fixed_equal,
            'The paper\'s own seeding (`"fixed"`: (4, 3.5, 0) for every start) makes every start '
            "equivalent: "
            + (
                "the same coverage at every start (Table 1 becomes constant columns), "
                "no sensitivity to the start (Fig. 3: the distance stays 0.01·√2), a "
                "candidate set that is empty at 40 % and collapses onto a few mapped "
                "starts (Fig. 11), and a planner that cannot run (Fig. 14). The "
                "paper's results need the start to seed the flow; the paper does not "
                "say how it did."
                if fixed_equal
                else "not observed here."
            ),
        )
        s4 = next(v for v in r["fig3"] if v["arnold_state"] == "start" and v["start"] == [4.0, 4.0])
        add(
            s4["first_n_above_1"] is not None,
            'Fig. 3, sensitivity: with `"start"` from a chaotic seed, (4, 4), paths 0.01 apart '
            f"separate by more than 1 after {_fmt_n(s4['first_n_above_1'])} iterations. From the "
            'paper\'s (1, 1), a regular seed, they separate slowly; with `"fixed"` never.',
        )
        sat = r["fig4_5"]["raw_unchanged_4000_to_10000"]
        add(
            all(sat.values()),
            "Fig. 4: the raw path stops adding coverage after n = 4000 with "
            + ", ".join(f'`"{s}"` {"yes" if v else "no"}' for s, v in sat.items())
            + ".",
        )
        peaks = t3["peaks"]
        falls = {k: v["coverage"] - v["at_20000"] >= 0.10 for k, v in peaks.items()}
        add(
            all(falls.values()),
            "Figs. 5–7: the mapped coverage falls by 10 points or more from its peak by n = 20000 "
            "for "
            + ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in falls.items())
            + " (the paper: down to 9.75 %).",
        )
        add(
            any(abs(100 * c13[s]["mapped"] - 49) < 0.125 for s in SEEDINGS),
            "Fig. 13's numbers (49 %, mapped start (13.8, 11.6), 41 %, 25 %): ours "
            + "; ".join(
                f"{s}: {_pct(c13[s]['mapped'])} %, {_pt(c13[s]['mapped_start'], 1)}, "
                + ", ".join(f"{_pct(t['coverage'])} %" for t in c13[s]["targets"])
                for s in SEEDINGS
            )
            + ".",
        )
        add(
            all(c13[s]["farther_lower"] for s in SEEDINGS),
            "Fig. 13, qualitatively: contraction lowers the coverage, the more the farther the "
            "target — "
            + ", ".join(f"{s}: {'yes' if c13[s]['farther_lower'] else 'no'}" for s in SEEDINGS)
            + ".",
        )
        for d in r["plan"]["runs"]:
            if d["arnold_state"] != "start":
                continue
            if d["status"] == "reached":
                add(
                    True,
                    f'Fig. 14: with `"start"` ({d["label"]}, {d["rule"]} rule) the planner reaches 90 % from '
                    f"(10, 10): {d['sections']} sections, {d['iterations']} iterations, "
                    f"{_pct(d['coverage'])} % (paper: 6 sections, 7100, 91 %).",
                )
            else:
                add(
                    False,
                    f'Fig. 14: with `"start"` ({d["label"]}, {d["rule"]} rule) the plan stops at '
                    f"{_pct(d['coverage'])} % after {d['iterations']:,} iterations"
                    + (
                        ": its end is caught on the boundary of Ω, where the contraction "
                        "collapses every later section onto the edge (the boundary trap)."
                        if d["end_on_boundary"]
                        else "."
                    ),
                )
        add(
            r["plan"]["fixed_40"] == "ran",
            'Fig. 14 with `"fixed"`: '
            + (
                "the planner ran."
                if r["plan"]["fixed_40"] == "ran"
                else "the 40 % candidate set is empty, the planner cannot run."
            ),
        )
        fpos = mir["fixed"]["position"]
        close = []
        for d in fpos:
            pn, pc = PAPER["mirror"][d["nf"]]
            ok = abs(d["n"] - pn) <= 0.05 * pn and abs(100 * d["coverage"] - pc) <= 1.0
            close.append(ok)
            add(
                ok,
                f'Fig. 16, n_f = {d["nf"]} (position mode, `"fixed"`): n = {d["n"]}, '
                f"{_pct(d['coverage'])} % (paper: n = {pn}, {pc:.2f} %; match = within 5 % in n "
                "and 1 point).",
            )
        last = fpos[-1]
        uniform = 1.0 - (self.ws.width - 2) * (self.ws.height - 2) / (
            self.ws.width * self.ws.height
        )
        add(
            last["near_wall"] > 1.5 * uniform,
            f"Fig. 16, wall-hugging: in position mode {_pct(last['near_wall'])} % of the points lie "
            f"within 1 of the wall (uniform: {_pct(uniform)} %), {last['per_step']:.2f} reflections "
            "per step.",
        )
        add(
            last["turns"] < 0,
            f'Fig. 16, "clockwise along the boundary": by n_f = 1500 the position-mode path '
            f'turns {last["turns"]:+.1f} times around the centre with `"fixed"` (the setting '
            f"that matches n_f = 20), {mir['start']['position'][-1]['turns']:+.1f} with "
            '`"start"` (negative: clockwise).',
        )
        eq8 = t1["eq8_literal_z"]["fixed"]
        add(
            False,
            "Eq. 8 as printed is not a working scheme: implemented literally the heading freezes "
            f"and the path is a straight line ({_pct(min(eq8))} % at every start with (4, 3.5, 0)).",
        )
        self.res["closing"] = [{"ok": ok, "text": t} for ok, t in items]
        self.h(2, "What matches, what does not, and why")
        self.p("**Matches.**\n\n" + "\n".join(f"- {t}" for ok, t in items if ok))
        self.p("\n**Does not match.**\n\n" + "\n".join(f"- {t}" for ok, t in items if not ok))
        self.p(
            "\n**Why.** The paper's code is not published, and its printed scheme (Eq. 8) cannot be "
            "what produced its tables. The project's earlier search over dynamics, seeding, "
            "integrator, Map and coverage rule (recorded in its specification) found that no "
            "combination reproduces Table 1, Table 3 or the §5.2 example "
            "beyond chance. At n ≤ 800 two implementations of the same model still agree (they "
            "diverge after about 3800 steps), so the disagreement there is one of model or seeding, not of rounding. Beyond a "
            "few thousand steps nothing chaotic can be matched across implementations at all. What "
            "carries over "
            "are invariants, statistics and qualitative behaviour, listed above as they measure."
        )


def check_report_name(label: str, name: str) -> str:
    """A plain file name ending in ``.md`` (the JSON beside it takes its stem)."""
    if os.path.basename(name) != name or not name.endswith(".md") or name == ".md":
        raise ParameterError(f"invalid {label} = {name!r}: expected a file name ending in .md")
    return name


def run(
    out: str,
    *,
    quick: bool = False,
    report: str = "REPORT.md",
    command: str | None = None,
    log: Log | None = None,
    progress: ProgressFactory | None = None,
) -> dict[str, Any]:
    """Runs the study and writes ``out/report`` (Markdown), ``out/<report stem>.json`` (every
    number) and ``out/figures/repro-*.png``; stale ``repro-*.png`` files of an earlier run are
    removed. Returns the results (the JSON). ``out`` must exist. ``log`` receives one line per
    step (default: stderr); ``progress(label)`` may return a ``(done, total)`` callback for the
    candidate searches."""
    check_report_name("report", report)
    if log is None:

        def log(msg: str) -> None:
            print(msg, file=sys.stderr, flush=True)

    cfg = config(quick)
    st = _Study(out, cfg, log, progress)
    steps = [
        ("Fig. 1: phase portrait", st.phase_portrait),
        ("Lyapunov exponents", st.lyapunov),
        ("Fig. 2: trajectories", st.trajectories),
        ("Fig. 3: sensitivity", st.sensitivity),
        ("Tables 1-2 and Eq. 8", st.tables_1_2),
        ("Figs. 4-5: raw and compressed", st.bounded),
        ("Table 3, Figs. 6-7: coverage against n", st.table_3),
        ("Figs. 8-11: candidate set", st.candidates),
        ("Fig. 13: contraction", st.contraction),
        ("Fig. 14: the plan", st.planner),
        ("Fig. 16: mirror mapping", st.mirror),
        ("closing section", st.closing),
    ]
    t0 = time.perf_counter()
    for i, (label, fn) in enumerate(steps, 1):
        log(f"[{i}/{len(steps)}] {label} ({time.perf_counter() - t0:.1f} s)")
        fn()
    elapsed = time.perf_counter() - t0
    cmd = command or f"arnold-ccpp reproduce --out {out}{' --quick' if quick else ''} --force"
    head = [
        "# Reproducing Li et al. (2019): the paper's numbers beside ours",
        "",
        f"Regenerate this file, `{os.path.splitext(report)[0]}.json` (every number, "
        f"machine-readable) and `figures/{FIGURE_PREFIX}*.png` with one command: `{cmd}`",
        "",
        f"Written by arnold-ccpp {__version__} "
        f"({'the QUICK version: reduced grid and samples' if quick else 'the full study'}) in "
        f"{elapsed:.0f} s. Paper: Li, Fang, Wang, Xia, Song, *Complete coverage path planning for an "
        "Arnold system based mobile robot to perform specific types of missions*, FITEE 2019. Every "
        "number of ours below is computed by this run through the public API (`arnold_ccpp."
        "reproduce`); the paper's numbers are quoted as printed. The model, and the decisions where "
        "the paper is open or wrong, are in [`conventions.md`](conventions.md).",
        "",
        "Setting unless stated: 20 × 20 workplace, cells of 1, point coverage of the Map (per-axis "
        "min–max) of the trajectory; robot: Arnold (1, 0.5, 0.5), heading z, v = 1, h = 0.1, Heun, "
        'exact sin/cos. Two seedings of the Arnold state: `"start"` (the package default: '
        '(xr0, yr0, 0)) and `"fixed"` (the paper\'s text: (4, 3.5, 0) for every start).',
        "",
        "## Summary",
        "",
        st.summary(),
    ]
    text = "\n".join(head) + "\n" + "\n".join(st.md)
    results = {
        "package": "arnold-ccpp",
        "version": __version__,
        "quick": quick,
        "elapsed_s": round(elapsed, 1),
        "config": {k: list(v) if isinstance(v, tuple) else v for k, v in vars(cfg).items()},
        "figures": st.figures,
        **st.res,
    }
    _io.write_json(os.path.join(out, os.path.splitext(report)[0] + ".json"), _jsonable(results))
    with _io.atomic_write(os.path.join(out, report)) as fh:
        fh.write(text)
    for name in os.listdir(st.figdir):
        if name.startswith(FIGURE_PREFIX) and name.endswith(".png") and name not in st.figures:
            os.unlink(os.path.join(st.figdir, name))
    log(f"wrote {os.path.join(out, report)} and {len(st.figures)} figures ({elapsed:.1f} s)")
    return results


def _jsonable(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return x


def _span(values: Sequence[float]) -> str:
    lo, hi = _pct(min(values)), _pct(max(values))
    return lo if lo == hi else f"{lo}–{hi}"


def _fmt_n(n: int | None) -> str:
    return "—" if n is None else str(n)


def _fmt_corr(c: float | None) -> str:
    return "—" if c is None else f"{c:+.2f}"
