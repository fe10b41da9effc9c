"""Fig. 3: sensitivity to the start, s against s + (0.01, 0.01)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ...analysis import sensitivity
from .._text import fmt_n, pt, table
from ..report import Report, Study, raw_path, subplots
from ..setting import Seeding

KEY = "fig3"
LABEL = "Fig. 3: sensitivity"
N = 1500
OFFSET = (0.01, 0.01)
CASES: tuple[tuple[Seeding, tuple[float, float]], ...] = (
    ("start", (1.0, 1.0)),
    ("start", (4.0, 4.0)),
    ("fixed", (1.0, 1.0)),
)


def compute(st: Study) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Fig. 3: the numbers (for the JSON) and the arrays its figures need."""
    out: list[dict[str, Any]] = []
    distances = []
    for seed, s0 in CASES:
        d = sensitivity(st.robots[seed], s0, OFFSET, N)
        above = np.nonzero(d > 1.0)[0]
        distances.append(d)
        out.append(
            {
                "arnold_state": seed,
                "start": list(s0),
                "n": N,
                "distance_min": float(d.min()),
                "distance_max": float(d.max()),
                "distance_end": float(d[-1]),
                "first_n_above_1": int(above[0]) if above.size else None,
            }
        )
    return out, {"distances": distances}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Fig. 3: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    out = st.res[KEY]
    doc.h(2, "Fig. 3 — sensitivity to the start")
    fig, axes = subplots(len(CASES), 2)
    for r, ((seed, s0), d) in enumerate(zip(CASES, data["distances"], strict=True)):
        robot = st.robots[seed]
        s_off = (s0[0] + OFFSET[0], s0[1] + OFFSET[1])
        a, b = robot.trajectory(s0, N), robot.trajectory(s_off, N)
        left = axes[r, 0]
        raw_path(left, a, f"{seed}: from {pt(s0, 0)} and {pt(s_off)}", label=f"s = {pt(s0, 0)}")
        left.plot(b[:, 0], b[:, 1], ":", color="purple", lw=0.8, label=f"s + {pt(OFFSET)}")
        left.plot(*b[-1], "D", color="black", ms=6)
        left.legend(fontsize=6, loc="best")
        axes[r, 1].semilogy(d)
        axes[r, 1].set_ylim(1e-3, 1e2)
        axes[r, 1].set_xlabel("n")
        axes[r, 1].set_ylabel("distance")
        axes[r, 1].set_title(f"{seed}, from {pt(s0, 0)}: distance between the paths", fontsize=9)
    rows = [
        [
            v["arnold_state"],
            pt(v["start"], 0),
            fmt_n(v["first_n_above_1"]),
            f"{v['distance_min']:.5f}",
            f"{v['distance_max']:.3f}",
            f"{v['distance_end']:.3f}",
        ]
        for v in out
    ]
    doc.p(
        f"Starts s and s + (0.01, 0.01), n = {N}; the distance between the two robot positions "
        "after each iteration (`ac.sensitivity`). The paper's pair is (1, 1) and (1.01, 1.01); "
        "it shows the figure only (the end points far apart).\n"
    )
    doc.p(
        table(
            ["arnold_state", "s", "first n with distance > 1", "min", "max", "at n = 1500"],
            rows,
        )
    )
    s1, s4, f = out
    lam = st.res["lyapunov"]["largest_by_seed"]
    doc.p(
        f'\nWith `"fixed"` the distance stays between {f["distance_min"]:.5f} and '
        f"{f['distance_max']:.5f} (the start offset, 0.01·√2 = {0.01 * math.sqrt(2):.5f}): the "
        "Arnold state does not depend on the start, so the second path is the first one moved "
        'by (0.01, 0.01) and there is no sensitivity to the start at all. With `"start"` the '
        "offset also moves the Arnold state. From (1, 1) the distance grows to "
        f"{s1['distance_max']:.3f} by n = {N} (first above 1: {fmt_n(s1['first_n_above_1'])}): "
        f"the seed (1, 1, 0) has λ1 = {lam['(1, 1, 0)']:+.4f}, "
        f"{'a regular orbit, so the separation grows slowly' if lam['(1, 1, 0)'] < 0.02 else 'chaotic'}. "
        f"From (4, 4) (λ1 = {lam['(4, 4, 0)']:+.4f}) it exceeds 1 at n = "
        f"{fmt_n(s4['first_n_above_1'])} and reaches {s4['distance_max']:.1f}: the paper's "
        "Fig. 3 behaviour needs the start to seed the flow, and a chaotic seed."
    )
    doc.save(fig, "fig03-sensitivity", "Fig. 3: sensitivity, s against s + (0.01, 0.01)")
