"""Figs. 15–16: the mirror-mapping baseline, in both modes (docs/conventions.md#mirror-mapping)."""

from __future__ import annotations

from typing import Any

from ... import plot
from ...mirror import MirrorModeName, mirror_mapping
from .._text import pct, table
from ..models import wall_fraction, winding_turns
from ..report import Report, Study, subplots
from ..setting import MIRROR_NF, PAPER, SEEDINGS

KEY = "mirror"
LABEL = "Fig. 16: mirror mapping"
MODES: tuple[MirrorModeName, ...] = ("position", "fold")


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Figs. 15–16: the numbers (for the JSON) and the arrays its figures need."""
    ws, cfg = st.ws, st.cfg
    out: dict[str, Any] = {}
    runs: dict[tuple[str, str], list[Any]] = {}
    for mode in MODES:
        for seed in SEEDINGS:
            runs_nf = []
            for nf in MIRROR_NF:
                run = mirror_mapping(
                    ws, st.robots[seed], (10.0, 10.0), cfg.mirror_max_n, mode, until_reflections=nf
                )
                runs.setdefault((mode, seed), []).append(run)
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
            out.setdefault(seed, {})[mode] = runs_nf
    return out, {"runs": runs}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Figs. 15–16: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    ws, cfg, out = st.ws, st.cfg, st.res[KEY]
    doc.h(2, "Figs. 15–16 — the mirror-mapping baseline")
    for mode in MODES:
        fig, axes = subplots(2, len(MIRROR_NF), 3.4)
        for r, seed in enumerate(SEEDINGS):
            for c, run in enumerate(data["runs"][mode, seed]):
                plot.plot_path(
                    ws,
                    run.path,
                    ax=axes[r, c],
                    markers=run.reflection_points,
                    title=f"{seed}: n_f = {run.reflections}, n = {run.iterations}, "
                    f"{pct(run.coverage)} %",
                )
                axes[r, c].title.set_fontsize(8)
        doc.save(
            fig,
            f"fig16-mirror-{mode}",
            f'Fig. 16, mode "{mode}": from (10, 10) until n_f = 20, 100, 500, 1500',
        )
    uniform_wall = 1.0 - ((ws.width - 2) * (ws.height - 2)) / (ws.width * ws.height)
    rows = []
    for nf in MIRROR_NF:
        pn, pc = PAPER["mirror"][nf]
        rows.append(["paper", "(shown)", nf, pn, f"{pc:.2f}", "—", "—", "—"])
        for seed in SEEDINGS:
            for mode in MODES:
                d = next(x for x in out[seed][mode] if x["nf"] == nf)
                rows.append([seed, mode, d["reflections"], d["n"], pct(d["coverage"]),
                             f"{d['per_step']:.3f}", pct(d["near_wall"]), f"{d['turns']:+.1f}"])  # fmt: skip
    doc.p(
        "Start (10, 10); the raw dynamics run inside Ω and each step that would leave it is "
        "mirrored (one reflection). `position`: only the position is mirrored, the heading keeps "
        "its value; `fold`: the direction of travel is mirrored too. *Near wall*: points within "
        f"1 of ∂Ω (uniform: {pct(uniform_wall)} %). *Turns*: turns around the centre "
        f"(negative: clockwise). Runs stop at n_f reflections or {cfg.mirror_max_n:,} iterations.\n"
    )
    doc.p(
        table(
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
        )  # fmt: skip
    )
    d = out["fixed"]["position"][0]
    doc.p(
        f"\nThe paper's first panel (n_f = 20 at n = 418, 12 %) is matched by `position` mode with "
        f'"fixed": n = {d["n"]}, {pct(d["coverage"])} %. Position mode is what the paper shows — '
        "the robot hugs the wall (about "
        f"{out['fixed']['position'][-1]['per_step']:.2f} reflections per step, "
        f"{pct(out['fixed']['position'][-1]['near_wall'])} % of points within 1 of the wall). "
        "Later panels are chaotic horizons of several thousand steps (two algebraically equal "
        "Heun codings diverge after about 3800 steps), so they cannot be matched across implementations."
    )
