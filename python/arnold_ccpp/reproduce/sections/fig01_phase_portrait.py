"""Fig. 1: the phase portrait of the Arnold flow from (4, 3.5, 0)."""

from __future__ import annotations

from typing import Any

from ...robot import ChaoticRobot
from ..report import Report, Study, figure
from ..setting import MODE

KEY = "fig1"
LABEL = "Fig. 1: phase portrait"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Fig. 1: the numbers (for the JSON) and the arrays its figures need."""
    robot = ChaoticRobot(arnold_state=(4.0, 3.5, 0.0), mode=MODE)
    s = robot.states((0.0, 0.0), 2000)[:, :3]
    lo, hi = s.min(axis=0), s.max(axis=0)
    return {"min": lo.tolist(), "max": hi.tolist(), "n": 2000, "step": 0.1}, {"states": s}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Fig. 1: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    r, s = st.res[KEY], data["states"]
    doc.h(2, "Fig. 1 — phase portrait of the Arnold flow")
    doc.p(
        "From (x0, y0, z0) = (4, 3.5, 0), h = 0.1, n = 2000, Heun (the paper's RK2). The "
        "portrait is the same for both seedings: it starts from (4, 3.5, 0) by definition. "
        "Ranges: "
        + ", ".join(
            f"{c} in [{a:.2f}, {b:.2f}]" for c, a, b in zip("xyz", r["min"], r["max"], strict=True)
        )
        + ". The paper gives the figure only (no numbers)."
    )
    fig = figure(figsize=(9, 8))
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
    doc.save(fig, "fig01-phase-portrait", "Fig. 1: phase portrait from (4, 3.5, 0), n = 2000")
