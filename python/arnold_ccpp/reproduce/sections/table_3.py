"""Table 3 and Figs. 6–7: mapped coverage against the horizon n."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...analysis import coverage_vs_iterations
from ...robot import ChaoticRobot
from .._text import pct, span, table
from ..report import Report, Study, subplots
from ..setting import MODE, PAPER, SEEDINGS, TABLE3_N

KEY = "table3"
LABEL = "Table 3, Figs. 6-7: coverage against n"
CURVE_STARTS = ((10.0, 10.0), (3.0, 3.0))


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Table 3 and Figs. 6–7: the numbers (for the JSON) and the arrays its figures need."""
    ws, cfg = st.ws, st.cfg
    ns = list(range(cfg.curve_step, 20000 + 1, cfg.curve_step))
    out: dict[str, Any] = {"table3_n": list(TABLE3_N), "curve_n": ns}
    for seed in SEEDINGS:
        robot = st.robots[seed]
        t3 = coverage_vs_iterations(ws, robot, (10.0, 10.0), TABLE3_N)["coverage"]
        curves = {}
        for start in CURVE_STARTS:
            cov = coverage_vs_iterations(ws, robot, start, ns)["coverage"]
            curves[f"({start[0]:g}, {start[1]:g})"] = cov.tolist()
        out[seed] = {
            "table3": t3.tolist(),
            "curves": curves,
            "exact_matches": int(
                np.sum(np.abs(t3 * 100 - np.array(list(PAPER["table3"].values()))) < 0.125)
            ),
        }
    # Table 3's n = 200: random points, and the best of many random Arnold states.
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
    return out, {}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Table 3 and Figs. 6–7: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    out, cfg = st.res[KEY], st.cfg
    ns = out["curve_n"]
    doc.h(2, "Table 3 and Figs. 6–7 — coverage against n")
    fig, axes = subplots(1, 2, 4.6)
    for seed in SEEDINGS:
        for k, curve in enumerate(out[seed]["curves"].values()):
            axes[0, k].plot(ns, np.asarray(curve) * 100, lw=0.9, label=f"ours, {seed}")
    axes[0, 0].plot(TABLE3_N, list(PAPER["table3"].values()), "ks", ms=4, label="paper, Table 3")
    for k, title in enumerate(("Fig. 6: from (10, 10)", "Fig. 7: from (3, 3)")):
        axes[0, k].set_xlabel("n")
        axes[0, k].set_ylabel("mapped coverage %")
        axes[0, k].set_title(title, fontsize=9)
        axes[0, k].legend(fontsize=7)
    rows = [
        [
            n,
            f"{PAPER['table3'][n]:.2f}",
            pct(out["start"]["table3"][i]),
            pct(out["fixed"]["table3"][i]),
        ]
        for i, n in enumerate(TABLE3_N)
    ]
    doc.p("Mapped coverage (%) from (10, 10) at the paper's 20 horizons.\n")
    doc.p(table(["n", "paper", "ours, start", "ours, fixed"], rows))
    expected, best = out["n200"]["random_points_expected"], out["n200"]["best_random_state"]
    peak = out["peaks"]
    same = out["fixed"]["curves"]["(10, 10)"] == out["fixed"]["curves"]["(3, 3)"]
    doc.p(
        f'\nExact matches (to 0.25 %): "start" {out["start"]["exact_matches"]} of 20, "fixed" '
        f'{out["fixed"]["exact_matches"]} of 20. With "fixed" the curves from (10, 10) and (3, 3) '
        f"are {'identical' if same else 'different'}"
        " (translations again).\n\n"
        "**n = 200 is out of reach.** The paper's 46.25 % is 185 cells from 201 points. 201 "
        f"points dropped uniformly at random cover {pct(expected)} % on average "
        f"(1 − (399/400)^201); over {cfg.random_states:,} random Arnold initial states "
        f"(uniform in [0, 2π)³, seed 0) the best mapped coverage at n = 200 was {pct(best)} %. "
        "A 0.1-step path is correlated, so it covers fewer cells than random points.\n\n"
        "**Shape of the curves** (the paper: high at moderate n, falling at large n because the "
        "Map squeezes an ever longer excursion into Ω): peak and value at n = 20000:\n"
    )
    doc.p(
        table(
            ["curve", "peak n", "peak %", "at n = 20000 %"],
            [[k, v["n"], pct(v["coverage"]), pct(v["at_20000"])] for k, v in peak.items()],
        )
    )
    doc.p(
        "\nThe paper's peak among its 20 samples: 66.00 % at n = 9300, 62.50 % at n = 1200; "
        "9.75 % at n = 17300 and 19200 — exactly what a straight line covers after the Map "
        f"(our literal Eq. 8 gives {span(st.res['table1']['eq8_literal_z']['fixed'])} %), as "
        "if the paper's path ended up running straight."
    )
    doc.save(fig, "fig06-07-coverage-vs-n", "Figs. 6–7: mapped coverage against n")
