"""Tables 1 and 2: coverage by heading variable at n = 800, and the paper's Eq. 8 as printed."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plot
from ...robot import ChaoticRobot
from .._text import fmt_corr, pct, span, table
from ..models import eq8_literal_trajectory, sample_stats
from ..report import Report, Study, raw_path, subplots
from ..setting import HEADINGS, MODE, PAPER, SEEDINGS, TABLE1_STARTS

KEY = "table1"
LABEL = "Tables 1-2 and Eq. 8"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Tables 1 and 2: the numbers (for the JSON) and the arrays its figures need."""
    ws = st.ws
    pt1 = PAPER["table1"]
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
    out["eq8_literal_turn_deg_last_400"] = float(np.ptp(step_dir))
    stats: dict[str, Any] = {}
    for seed in SEEDINGS:
        s: dict[str, tuple[float, float]] = {hd: sample_stats(out[seed][hd]) for hd in HEADINGS}
        s["eq8_literal_z"] = sample_stats(eq8[seed])
        stats[seed] = {k: {"mean": m, "sd": sd} for k, (m, sd) in s.items()}
    out["stats"] = stats
    # Table 2 from the paper's own Table 1.
    derived = {hd: sample_stats(pt1[hd]) for hd in HEADINGS}
    pop = {hd: float(np.std(pt1[hd])) for hd in HEADINGS}
    fixed_x = list(pt1["x"])
    fixed_x[0] = 56.75
    out["paper_table2_from_table1"] = {
        hd: {"mean": derived[hd][0], "sample_sd": derived[hd][1], "population_sd": pop[hd]}
        for hd in HEADINGS
    }
    out["paper_table2_reproduced"] = all(
        abs(derived[hd][0] - PAPER["table2"][hd][0]) < 5e-4
        and abs(derived[hd][1] - PAPER["table2"][hd][1]) < 5e-5
        for hd in HEADINGS
    )
    out["paper_off_grid_entries"] = [
        [hd, i, v]
        for hd in HEADINGS
        for i, v in enumerate(pt1[hd])
        if abs(v * 4 - round(v * 4)) > 1e-9
    ]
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
    out["ranking"] = {
        seed: "".join(sorted(HEADINGS, key=lambda hd: -stats[seed][hd]["mean"]))
        for seed in SEEDINGS
    }
    data = {
        "eq8_path": lit,
        "model_path": st.robots["fixed"].trajectory((1.0, 1.0), 800),
        "x_mean_without_typo": sample_stats(fixed_x)[0],
    }
    return out, data


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Tables 1 and 2: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    out = st.res[KEY]
    pt1, eq8, stats = PAPER["table1"], out["eq8_literal_z"], out["stats"]
    doc.h(2, "Tables 1 and 2 — coverage by heading variable, n = 800")
    doc.p(
        "Coverage (%) of the mapped trajectory (per-axis min–max Map, point coverage, 20 × 20 "
        "cells of 1) after 800 iterations, heading from x, y or z. The last column is the paper's Eq. 8 "
        "implemented literally (heading z), typos included — **not the model**, shown only to "
        "document the typos (see below)."
    )
    for seed in SEEDINGS:
        rows = []
        for i, s in enumerate(TABLE1_STARTS):
            row = [f"({int(s[0])}, {int(s[1])})"]
            for hd in HEADINGS:
                row += [f"{pt1[hd][i]:.2f}", pct(out[seed][hd][i])]
            rows.append(row + [pct(eq8[seed][i])])
        for label, k in (("mean", "mean"), ("sample SD", "sd")):
            row = [f"**{label}**"]
            for hd in HEADINGS:
                row += [
                    f"{PAPER['table2'][hd][0 if k == 'mean' else 1]:g}",
                    pct(stats[seed][hd][k]),
                ]
            rows.append(row + [pct(stats[seed]["eq8_literal_z"][k])])
        doc.h(3, f'arnold_state = "{seed}"')
        doc.p(
            table(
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
            )  # fmt: skip
        )
    derived = out["paper_table2_from_table1"]
    doc.h(3, "Table 2 from the paper's own Table 1")
    rows = [
        [
            hd,
            f"{PAPER['table2'][hd][0]:g}",
            f"{derived[hd]['mean']:.3f}",
            f"{PAPER['table2'][hd][1]:g}",
            f"{derived[hd]['sample_sd']:.4f}",
            f"{derived[hd]['population_sd']:.4f}",
        ]
        for hd in HEADINGS
    ]
    doc.p(
        table(
            [
                "heading",
                "paper mean",
                "mean of paper's Table 1",
                "paper SD",
                "sample SD (n − 1)",
                "population SD (n)",
            ],
            rows,
        )  # fmt: skip
    )
    off_grid = out["paper_off_grid_entries"]
    typo = ", ".join(f"{hd} at ({i}, {i}): {v}" for hd, i, v in off_grid) or "none"
    ok = out["paper_table2_reproduced"]
    doc.p(
        f"\nTable 2 {'follows exactly' if ok else 'does **not** follow'} from Table 1 as "
        "printed, with the sample standard deviation. A coverage of 400 cells is a multiple of "
        f"0.25 %; entries of Table 1 that are not: {typo}. 56.76 is a typo for 56.75 (Table 2's "
        f"x mean 45.426 was computed with the typo; with 56.75 it would be "
        f"{data['x_mean_without_typo']:.3f})."
    )
    s, f = out["agreement"]["start"], out["agreement"]["fixed"]
    rank = out["ranking"]
    fx = {hd: pct(out["fixed"][hd][0]) for hd in HEADINGS}
    doc.p(
        "\n**Agreement.** Of the 30 entries, "
        f'"start" matches {s["exact_matches"]} to the printed 0.25 % (mean |difference| '
        f'{s["mean_abs_diff"]:.1f} points, correlation {fmt_corr(s["correlation"])}); "fixed" matches '
        f'{f["exact_matches"]} (mean |difference| {f["mean_abs_diff"]:.1f}). With "fixed" '
        f"{'every start gives the same coverage' if all(f['all_starts_equal'].values()) else 'starts differ'}"
        f": z {fx['z']} %, x {fx['x']} %, y {fx['y']} % — the trajectories are translations of one "
        "path and the Map erases the translation; the paper's Table 1 cannot come from its own "
        "text's fixed (4, 3.5, 0). Ranking of the headings by mean coverage: paper zxy; ours "
        f'{rank["start"]} ("start"), {rank["fixed"]} ("fixed").\n\n'
        "**Eq. 8 as printed.** Its K1^y and K1^z use the wrong variables and every K2 stage is "
        "offset by K1^z. Implemented literally, the Arnold part settles and the heading freezes, "
        "so the path is (nearly) a straight line: from (4, 3.5, 0) the step direction turns by "
        f"{out['eq8_literal_turn_deg_last_400']:.2f}° over the last 400 of 800 steps, and it covers "
        f"{span(eq8['fixed'])} % at every start (figure below). "
        "It is not the model; the package integrates Eq. 6 with Heun on the whole state."
    )
    ws, lit = st.ws, data["eq8_path"]
    fig, axes = subplots(1, 3)
    raw_path(axes[0, 0], lit, "Eq. 8 literal, (4, 3.5, 0), from (1, 1), n = 800", "tab:red")
    plot.plot_path(
        ws,
        ws.compress(lit),
        ax=axes[0, 1],
        title=f"Eq. 8 literal, mapped: {pct(ws.coverage(ws.compress(lit)))} %",
    )
    raw_path(axes[0, 2], data["model_path"], "the model (Eq. 6, Heun), fixed, n = 800")
    doc.save(fig, "eq8-literal", "Eq. 8 implemented literally (typos included) against the model")
