"""Fig. 13: the contraction example, (8, 8) at n = 800 onto (11, 11) and (15, 16)."""

from __future__ import annotations

import math
from typing import Any

from ... import plot
from .._text import pct, pt, table
from ..report import Report, Study, raw_path, subplots
from ..setting import PAPER, SEEDINGS

KEY = "fig13"
LABEL = "Fig. 13: contraction"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Fig. 13: the numbers (for the JSON) and the arrays its figures need."""
    ws = st.ws
    out: dict[str, Any] = {}
    data: dict[str, Any] = {}
    for seed in SEEDINGS:
        raw = st.robots[seed].trajectory((8.0, 8.0), 800)
        m = ws.compress(raw)
        d: dict[str, Any] = {"mapped_start": m[0].tolist(), "mapped": ws.coverage(m)}
        d["targets"] = []
        contracted = []
        for tgt in PAPER["fig13"]["targets"]:
            k = ws.contraction(m, tgt)
            contracted.append(k.path)
            d["targets"].append(
                {
                    "target": list(tgt),
                    "distance": math.dist(m[0], tgt),
                    "coverage": ws.coverage(k.path),
                    "factors": list(k.factors),
                }
            )
        by_dist = sorted(d["targets"], key=lambda t: t["distance"])
        covs = [d["mapped"]] + [t["coverage"] for t in by_dist]
        d["farther_lower"] = all(a > b for a, b in zip(covs, covs[1:], strict=False))
        out[seed] = d
        data[seed] = {"raw": raw, "mapped": m, "contracted": contracted}
    return out, data


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Fig. 13: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    ws, out, pf = st.ws, st.res[KEY], PAPER["fig13"]
    doc.h(2, "Fig. 13 — the contraction example")
    fig, axes = subplots(2, 4, 3.2)
    rows = []
    for r, seed in enumerate(SEEDINGS):
        d, arrays = out[seed], data[seed]
        m = arrays["mapped"]
        rows.append([seed, "mapped", pt(m[0], 1), "—", pct(d["mapped"]), "49", "—"])
        raw_path(axes[r, 0], arrays["raw"], f"{seed}: (8, 8), n = 800")
        title = f"mapped {pct(d['mapped'])} %, start {pt(m[0], 1)}"
        plot.plot_path(ws, m, ax=axes[r, 1], title=title)
        for c, (t, paper, path) in enumerate(
            zip(d["targets"], pf["targets"].values(), arrays["contracted"], strict=True)
        ):
            tgt, cov, fac = t["target"], t["coverage"], t["factors"]
            rows.append([seed, "contracted", pt(tgt, 0), f"{t['distance']:.2f}", pct(cov),
                         f"{paper:.0f}", pt(fac, 3)])  # fmt: skip
            title = f"to {pt(tgt, 0)}: {pct(cov)} %, k = {pt(fac)}"
            plot.plot_path(ws, path, ax=axes[r, 2 + c], title=title)
    for ax in axes.flat:
        ax.title.set_fontsize(8)
    doc.p(
        f"Start (8, 8), n = 800. The paper's mapped start is {pt(pf['mapped_start'], 1)}. "
        "*Distance*: from the mapped start to the target.\n"
    )
    header = ["arnold_state", "trajectory", "start", "distance", "coverage %", "paper %",
              "factors (kx, ky)"]  # fmt: skip
    doc.p(table(header, rows))
    holds = [s for s in SEEDINGS if out[s]["farther_lower"]]
    doc.p(
        "\nThe paper's qualitative point — contraction costs coverage, the more the farther the "
        "target from the mapped start — "
        + (f"holds for ours with {' and '.join(f'`{s}`' for s in holds)}" if holds else "does not hold for ours")
        + (f" but not with {' and '.join(f'`{s}`' for s in SEEDINGS if s not in holds)}"
           if 0 < len(holds) < len(SEEDINGS) else "")
        + "."
    )  # fmt: skip
    doc.save(
        fig,
        "fig13-contraction",
        "Fig. 13: (8, 8) at n = 800 — raw, mapped, contracted to (11, 11) and (15, 16)",
    )
