"""Figs. 4–5: the raw path in the workplace against the compressed (mapped) path."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plot
from ...analysis import coverage_vs_iterations
from .._text import pct, table
from ..report import Report, Study, subplots
from ..setting import FIG4_N, PAPER, SEEDINGS

KEY = "fig4_5"
LABEL = "Figs. 4-5: raw and compressed"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Figs. 4–5: the numbers (for the JSON) and the arrays its figures need."""
    ws = st.ws
    out: dict[str, Any] = {}
    paths = {}
    for seed in SEEDINGS:
        robot = st.robots[seed]
        raw = coverage_vs_iterations(ws, robot, (10.0, 10.0), FIG4_N, compressed=False)
        mapped = coverage_vs_iterations(ws, robot, (10.0, 10.0), FIG4_N, compressed=True)
        full = robot.trajectory((10.0, 10.0), max(FIG4_N))
        paths[seed] = full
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
    out["raw_unchanged_4000_to_10000"] = {s: out[s]["raw"][2] == out[s]["raw"][3] for s in SEEDINGS}
    return out, {"paths": paths}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Figs. 4–5: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    ws, out = st.ws, st.res[KEY]
    doc.h(2, "Figs. 4–5 — the raw path in the workplace against the compressed path")
    figs = {k: subplots(2, 4, 3.2) for k in ("raw", "mapped")}
    for r, seed in enumerate(SEEDINGS):
        d = out[seed]
        for c, n in enumerate(FIG4_N):
            p = data["paths"][seed][: n + 1]
            plot.plot_path(
                ws, p, ax=figs["raw"][1][r, c], title=f"{seed}: n = {n}, {pct(d['raw'][c])} %"
            )
            plot.plot_path(
                ws,
                ws.compress(p),
                ax=figs["mapped"][1][r, c],
                title=f"{seed}: n = {n}, {pct(d['mapped'][c])} %",
            )
    rows = []
    for seed in SEEDINGS:
        d = out[seed]
        for i, n in enumerate(FIG4_N):
            pap = PAPER["table3"].get(n)
            rows.append(
                [
                    seed,
                    n,
                    pct(d["raw"][i]),
                    pct(d["inside_fraction"][i]),
                    pct(d["mapped"][i]),
                    f"{pap:.2f}" if pap else "—",
                ]
            )
    doc.p(
        "From (10, 10). *Raw*: the unmapped path, points outside Ω ignored (Fig. 4). "
        "*Mapped*: the whole path compressed into Ω (Fig. 5). The paper gives numbers only "
        "through Table 3 (n = 3000).\n"
    )
    doc.p(
        table(
            [
                "arnold_state",
                "n",
                "raw coverage %",
                "points inside Ω %",
                "mapped coverage %",
                "paper (Table 3) %",
            ],
            rows,
        )  # fmt: skip
    )
    sat = out["raw_unchanged_4000_to_10000"]
    doc.p(
        "\nThe paper: for n > 4000 the raw covered area no longer grows (the path leaves Ω and "
        "never comes back). Ours from n = 4000 to 10000: "
        + "; ".join(
            f'"{s}" {"unchanged" if v else "still grows"} ({pct(out[s]["raw"][2])} → '
            f"{pct(out[s]['raw'][3])} %)"
            for s, v in sat.items()
        )
        + "."
    )
    doc.save(figs["raw"][0], "fig04-raw-in-workplace", "Fig. 4: raw path in Ω from (10, 10)")
    doc.save(figs["mapped"][0], "fig05-compressed", "Fig. 5: the compressed (mapped) path")
