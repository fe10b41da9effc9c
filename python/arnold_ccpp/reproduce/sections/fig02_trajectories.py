"""Fig. 2: raw trajectories from (1, 1) for both seedings."""

from __future__ import annotations

from typing import Any

from .._text import pct, pt, table
from ..report import Report, Study, raw_path, subplots
from ..setting import SEEDINGS

KEY = "fig2"
LABEL = "Fig. 2: trajectories"
HORIZONS = (800, 1500)


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Fig. 2: the numbers (for the JSON) and the arrays its figures need."""
    out: dict[str, Any] = {}
    paths = {}
    for seed in SEEDINGS:
        path = st.robots[seed].trajectory((1.0, 1.0), max(HORIZONS))
        paths[seed] = path
        out[seed] = {}
        for n in HORIZONS:
            p = path[: n + 1]
            lo, hi = p.min(axis=0), p.max(axis=0)
            out[seed][str(n)] = {
                "min": lo.tolist(),
                "max": hi.tolist(),
                "end": p[-1].tolist(),
                "mapped_coverage": st.ws.coverage(st.ws.compress(p)),
            }
    return out, {"paths": paths}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Fig. 2: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    out = st.res[KEY]
    doc.h(2, "Fig. 2 — trajectories from (1, 1)")
    fig, axes = subplots(2, 2)
    for r, seed in enumerate(SEEDINGS):
        for c, n in enumerate(HORIZONS):
            raw_path(axes[r, c], data["paths"][seed][: n + 1], f"{seed}: n = {n}")
    rows = [
        [seed, n, pt(d["min"]), pt(d["max"]), pt(d["end"]), pct(d["mapped_coverage"])]
        for seed, v in out.items()
        for n, d in v.items()
    ]
    doc.p("Raw robot paths (not mapped), h = 0.1. The paper gives the figure only.\n")
    doc.p(
        table(["arnold_state", "n", "min (x, y)", "max (x, y)", "end", "mapped coverage %"], rows)
    )
    doc.save(fig, "fig02-trajectories", "Fig. 2: raw paths from (1, 1), n = 800 and 1500")
