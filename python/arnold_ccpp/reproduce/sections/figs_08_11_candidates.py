"""Figs. 8–11: building the candidate set (the paper's Algorithm 1)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plot
from ...candidates import PAPER_HORIZONS, PAPER_THRESHOLD, build_candidates, start_grid
from .._text import pct, table
from ..models import on_boundary
from ..report import Report, Study, raw_path, subplots
from ..setting import PAPER, SEEDINGS

KEY = "candidates"
LABEL = "Figs. 8-11: candidate set"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Fills ``st.cands`` with the set of each seeding, for the planner section."""
    ws, cfg = st.ws, st.cfg
    out: dict[str, Any] = {}
    data: dict[str, Any] = {}
    for seed in SEEDINGS:
        robot = st.robots[seed]
        raw = robot.trajectory((0.0, 0.0), 800)
        m = ws.compress(raw)
        one = build_candidates(ws, robot, [[0.0, 0.0]], PAPER_HORIZONS, 0.0)
        out[seed] = {
            "fig8_coverage": ws.coverage(m),
            "horizons": one.horizons.tolist(),
            "coverage_12": one.coverage.tolist(),
            "mapped_starts_12": one.mapped_starts.tolist(),
        }
        data[seed] = {"raw": raw, "mapped": m, "one": one}
    starts = start_grid(0.0, 10.0, cfg.grid_step)
    for seed in SEEDINGS:
        robot = st.robots[seed]
        c = build_candidates(
            ws,
            robot,
            starts,
            cfg.horizons,
            PAPER_THRESHOLD,
            progress=st.progress_for(f"candidates, {seed}"),
        )
        st.cands[seed] = c
        shown, note = c, f"threshold {PAPER_THRESHOLD:.0%}"
        if len(c) == 0:
            shown = build_candidates(ws, robot, starts, cfg.horizons, 0.0)
            note = "threshold 0; at 40 %: none"
        distinct = int(np.unique(np.round(shown.mapped_starts, 9), axis=0).shape[0])
        out[seed]["set"] = {
            "grid_step": cfg.grid_step,
            "horizons": list(cfg.horizons),
            "n_starts": c.n_starts,
            "selected_starts": c.n_selected,
            "records": len(c),
            "cells_with_mapped_start": ws.coverage(c.mapped_starts) if len(c) else 0.0,
            "mapped_starts_on_boundary": float(np.mean(on_boundary(ws, c.mapped_starts)))
            if len(c)
            else None,
            "mapped_ends_on_boundary": float(np.mean(on_boundary(ws, c.mapped_ends)))
            if len(c)
            else None,
            "shown": note,
            "shown_records": len(shown),
            "shown_distinct_mapped_starts": distinct,
            "shown_cells_with_mapped_start": ws.coverage(shown.mapped_starts),
        }
        data[seed]["shown"] = shown
    return out, data


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Figs. 8–11: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    cfg, out = st.cfg, st.res[KEY]
    doc.h(2, "Figs. 8–11 — building the candidate set (Algorithm 1)")
    fig9 = _figs_8_10(doc, st, data)
    rows = [
        [
            seed,
            pct(out[seed]["fig8_coverage"]),
            f"{PAPER['fig8_coverage']:.2f}",
            ", ".join(pct(c) for c in out[seed]["coverage_12"]),
        ]
        for seed in SEEDINGS
    ]
    doc.p(
        table(
            [
                "arnold_state",
                "(0, 0), n = 800, mapped %",
                "paper %",
                "coverage % at n = 800, 900, …, 1900",
            ],
            rows,
        )  # fmt: skip
    )
    doc.save(fig9, "fig09-10-horizons-00", "Figs. 9–10: the 12 horizons of (0, 0)")
    fig11 = _fig_11(st, data)
    rows = []
    for seed in SEEDINGS:
        d = out[seed]["set"]
        rows.append(
            [
                seed,
                d["n_starts"],
                d["selected_starts"],
                d["records"],
                pct(d["cells_with_mapped_start"]),
                *(
                    "—" if d[k] is None else pct(d[k])
                    for k in ("mapped_starts_on_boundary", "mapped_ends_on_boundary")
                ),
            ]
        )
    doc.p(
        f"\nThe set: raw starts on [0, 10]² step {cfg.grid_step:g} "
        f"({'the paper' if cfg.grid_step == 0.1 else 'reduced; the paper: 0.1'}), horizons "
        f"{cfg.horizons[0]}..{cfg.horizons[-1]} ({len(cfg.horizons)}), threshold 40 %.\n"
    )
    doc.p(
        table(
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
        )  # fmt: skip
    )
    ss = out["start"]["set"]
    if ss["records"]:
        doc.p(
            f'\nWith "start", {pct(ss["mapped_starts_on_boundary"])} % of the mapped starts '
            "lie on ∂Ω (a raw start is often the extreme of its own trajectory along x or y, "
            "which the Map sends to the edge) and they reach "
            f"{pct(ss['cells_with_mapped_start'])} % of the cells: the set does not cover Ω "
            "evenly, which the paper itself lists as future work 1."
        )
    fs = out["fixed"]["set"]
    doc.p(
        f'\nWith "fixed" no start reaches 40 % (each covers the same '
        f"{pct(out['fixed']['coverage_12'][0])} % at n = 800), so the set is empty and the "
        f"planner cannot run. Even at threshold 0, its {fs['shown_records']:,} records have only "
        f"{fs['shown_distinct_mapped_starts']} distinct mapped starts: the Map erases the "
        "translation, so every raw start lands on the same points. The paper's Fig. 11 (mapped "
        "starts spread over Ω) needs the start to seed the flow. The paper gives no count for "
        "its set."
    )
    doc.save(
        fig11,
        "fig11-candidate-set",
        "Fig. 11: the candidate set — raw starts, mapped starts, their density over Ω",
    )


def _figs_8_10(doc: Report, st: Study, data: dict[str, Any]) -> Any:
    """Saves Fig. 8 and returns Figs. 9–10 (saved after the table)."""
    ws = st.ws
    fig8, ax8 = subplots(2, 2)
    fig9, ax9 = subplots(1, 2, 4.4)
    for r, seed in enumerate(SEEDINGS):
        d = data[seed]
        m, one = d["mapped"], d["one"]
        raw_path(ax8[r, 0], d["raw"], f"{seed}: (0, 0), n = 800, raw")
        plot.plot_path(
            ws,
            m,
            ax=ax8[r, 1],
            title=f"{seed}: mapped, {pct(ws.coverage(m))} % (paper {PAPER['fig8_coverage']:.2f} %)",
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
        xlabel="n", ylabel="mapped coverage %", title="Fig. 9: coverage of (0, 0), n = 800..1900"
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
    doc.save(
        fig8, "fig08-candidate-00", "Fig. 8: the trajectory of (0, 0) at n = 800, raw and mapped"
    )
    return fig9


def _fig_11(st: Study, data: dict[str, Any]) -> Any:
    """Fig. 11: per seeding, the selected raw starts, the mapped starts and their density."""
    ws, cfg, out = st.ws, st.cfg, st.res[KEY]
    fig11, ax11 = subplots(2, 3, 3.8)
    for r, seed in enumerate(SEEDINGS):
        shown, note = data[seed]["shown"], out[seed]["set"]["shown"]
        distinct = out[seed]["set"]["shown_distinct_mapped_starts"]
        sel = shown.starts[:: len(cfg.horizons)]
        first = shown.coverage[:: len(cfg.horizons)]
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
        im = a[2].imshow(np.log10(1 + counts), origin="lower", extent=(0, 20, 0, 20), cmap="magma")
        a[2].figure.colorbar(im, ax=a[2], shrink=0.7, label="log10(1 + mapped starts in cell)")
        a[2].set_title(
            f"{seed}: cells with a mapped start {pct(ws.coverage(shown.mapped_starts))} %"
        )
        for ax in a:
            ax.title.set_fontsize(8)
    return fig11
