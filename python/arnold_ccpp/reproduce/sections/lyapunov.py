"""The Lyapunov exponents of the flow, against the paper's (its Section 2 table)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...analysis import lyapunov_exponents
from .._text import table
from ..report import Report, Study
from ..setting import PAPER, TABLE1_STARTS

KEY = "lyapunov"
LABEL = "Lyapunov exponents"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """The Lyapunov exponents: the numbers (for the JSON); no figure."""
    t = st.cfg.lyapunov_time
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
    regular = [k for k, v in seeds.items() if v < 0.02]
    numbers = {
        "state": [4.0, 3.5, 0.0],
        "time": t,
        "ours": ours.tolist(),
        "sum": float(ours.sum()),
        "paper_setup_window_per_time": window.tolist(),
        "paper_setup_window_per_iteration": per_iter.tolist(),
        "largest_by_seed": seeds,
        "regular_seeds": regular,
    }
    return numbers, {}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """The Lyapunov exponents: their tables and text, from ``st.res[KEY]``."""
    r = st.res[KEY]
    t, ours, seeds, regular = r["time"], r["ours"], r["largest_by_seed"], r["regular_seeds"]
    window, per_iter = r["paper_setup_window_per_time"], r["paper_setup_window_per_iteration"]
    pl = PAPER["lyapunov"]
    paper_sorted = sorted((pl["lambda1"], pl["lambda2"], pl["lambda3"]), reverse=True)
    doc.h(2, "Lyapunov exponents")
    rows = [
        ["paper (h = 0.001, 10,000 iterations; its λ2, λ3, λ1, sorted)"]
        + [f"{v:.4e}" for v in paper_sorted]
        + [f"{sum(paper_sorted):.1e}"],
        [f"ours, per unit time (RK4 + QR, step 0.01, T = {t:g} after 100)"]
        + [f"{v:+.4f}" for v in ours]
        + [f"{r['sum']:+.1e}"],
        ["ours, the paper's window: T = 10 (10,000 steps of 0.001), per unit time"]
        + [f"{v:+.4f}" for v in window]
        + [f"{_sum(window):+.1e}"],
        ["the same, per iteration (× 0.001)"]
        + [f"{v:+.2e}" for v in per_iter]
        + [f"{_sum(per_iter):+.1e}"],
    ]
    doc.p(table(["largest first", "λ1", "λ2", "λ3", "sum"], rows))
    ratio = per_iter[0] / paper_sorted[0]
    doc.p(
        f"\nOurs from (4, 3.5, 0): largest exponent **{ours[0]:+.4f} per unit time**, the three "
        f"sum to {r['sum']:+.1e} (the ABC flow preserves volume, so they must sum to 0; the "
        "paper's do too). The paper's largest, 3.8362e-6, is not a per-unit-time figure: even "
        f"read per iteration of h = 0.001 over its own 10-unit window ours is {per_iter[0]:.2e}, "
        f"{ratio:.0f}× the paper's. Whatever its normalisation, the sign is what the paper uses "
        "(λmax > 0: chaos), and that agrees.\n\n"
        'With `arnold_state="start"` each start seeds its own Arnold state (xr0, yr0, 0); the '
        "largest exponent from the Table 1 seeds:\n"
    )
    doc.p(table(["seed", "λ1 per unit time"], [[k, f"{v:+.4f}"] for k, v in seeds.items()]))
    doc.p(
        f"\n{len(regular)} of the 10 seeds ({', '.join(regular) or 'none'}) have λ1 < 0.02, "
        "i.e. they lie on regular (KAM) orbits of the ABC flow, not in its chaotic sea: with "
        "this seeding not every start is chaotic. (Finite-time estimates on regular orbits "
        "decay like 1/T instead of being exactly 0.)"
    )


def _sum(values: list[float]) -> float:
    return float(np.sum(values))
