"""Fig. 14: the complete-coverage plan from (10, 10) to 90 %, under the paper's literal nearest
rule and the package's rule (docs/conventions.md#planner)."""

from __future__ import annotations

from typing import Any

from ... import plot
from ...candidates import CandidateSet, build_candidates, start_grid
from ...errors import EmptyCandidatesError
from ...planners import plan_coverage
from .._text import fmt_n, pct, table
from ..models import plan_summary
from ..report import Report, Study, subplots
from ..setting import PAPER, PLAN_RULES, Seeding

KEY = "plan"
LABEL = "Fig. 14: the plan"


def compute(st: Study) -> tuple[dict[str, Any], dict[str, Any]]:
    """Plans on the candidate sets of the Figs. 8–11 section (``st.cands``) and on further grids."""
    ws, cfg = st.ws, st.cfg
    sets = [_usable(st, cfg.grid_step, st.cands["start"])]
    for step in cfg.extra_plan_grids:
        progress = st.progress_for(f"candidates, start, grid {step:g}")
        grid = start_grid(0.0, 10.0, step)
        c = build_candidates(ws, st.robots["start"], grid, cfg.horizons, progress=progress)
        sets.append(_usable(st, step, c))
    runs: list[tuple[Seeding, str, str, CandidateSet]] = [
        ("start", label, rule, c) for label, c in sets for rule in PLAN_RULES
    ]
    out: dict[str, Any] = {"runs": []}
    try:
        plan_coverage(
            ws, st.robots["fixed"], (10.0, 10.0), 0.90, st.cands["fixed"], selection="nearest"
        )
        out["fixed_40"] = "ran"
    except EmptyCandidatesError as exc:
        out["fixed_40"] = f"EmptyCandidatesError: {exc}"
    grid = start_grid(0.0, 10.0, cfg.grid_step)
    zero = build_candidates(ws, st.robots["fixed"], grid, cfg.horizons, 0.0)
    runs.append(("fixed", f"grid {cfg.grid_step:g}, threshold 0", "package", zero))
    plans = []
    for seed, label, rule, cands in runs:
        p = plan_coverage(ws, st.robots[seed], (10.0, 10.0), 0.90, cands,
                          max_iterations=cfg.plan_max_iterations, selection="nearest",
                          **PLAN_RULES[rule])  # fmt: skip
        plans.append(p)
        out["runs"].append({"arnold_state": seed, "label": label, "rule": rule,
                            "records": len(cands), **plan_summary(ws, p)})  # fmt: skip
    return out, {"plans": plans}


def _usable(st: Study, step: float, c: CandidateSet) -> tuple[str, CandidateSet]:
    """``c`` and its label; a set the paper's threshold left empty (a flow other than the
    Arnold flow may reach 40 % from no start) is searched again at threshold 0, and says so."""
    label = f"grid {step:g}"
    if len(c):
        return label, c
    grid = start_grid(0.0, 10.0, step)
    zero = build_candidates(st.ws, st.robots["start"], grid, st.cfg.horizons, 0.0)
    return f"{label}, threshold 0 (no start reached the paper's)", zero


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """Fig. 14: its Markdown and figures, from ``st.res[KEY]`` and ``data``."""
    ws, cfg, out, pp = st.ws, st.cfg, st.res[KEY], PAPER["plan"]
    doc.h(2, "Fig. 14 — the complete-coverage plan from (10, 10) to 90 %")
    fig, axes = subplots(2, len(out["runs"]), 3.8)
    for col, (d, p) in enumerate(zip(out["runs"], data["plans"], strict=True)):
        title = (f"{d['arnold_state']}, {d['label']}, {d['rule']} rule:\n{len(p.sections)} "
                 f"sections, n = {p.iterations}, {pct(p.coverage)} %")  # fmt: skip
        plot.plot_path(ws, p.path, ax=axes[0, col], title=title)
        curve = ws.coverage_curve(p.path)
        axes[1, col].plot(curve * 100, lw=0.8)
        axes[1, col].axhline(90, color="0.5", ls=":")
        if len(p.sections) <= 60:
            for sec in p.sections:
                axes[1, col].axvline(sec.first_index, color="0.85", lw=0.5, zorder=0)
        scale = "log" if p.iterations > 50_000 else "linear"
        axes[1, col].set(xlabel="iteration", ylabel="coverage %", xscale=scale)
        axes[1, col].set_title(f"{p.status}: {p.reason}", fontsize=8)
        axes[0, col].title.set_fontsize(8)
    rows: list[list[Any]] = [["paper", "0.1", "paper", "—", pp["sections"], pp["iterations"],
                              "—", f"{pp['coverage']:.2f}", "reached", "—"]]  # fmt: skip
    for d in out["runs"]:
        rows.append([d["arnold_state"], d["label"], d["rule"], d["records"], d["sections"],
                     d["iterations"], fmt_n(d["reached_at"]), pct(d["coverage"]),
                     f"{d['status']} ({d['reason']})", d["sections_with_zero_factor"]])  # fmt: skip
    doc.p(
        "Each candidate used once, target 90 %, at most "
        f"{cfg.plan_max_iterations:,} iterations. Two selection rules: *literal*, the paper's — "
        "the candidate whose mapped start is nearest the current end "
        "(`avoid_walls=False, min_factor=0`); *package*, `ac.Nearest()`'s default — the "
        "nearest candidate whose contracted end stays off the walls and whose factors are both "
        "≥ 0.5, falling back in tiers.\n"
    )
    header = ["arnold_state", "candidate set", "rule", "records", "sections", "iterations",
              "90 % first reached at", "coverage %", "status", "sections with a zero factor"]  # fmt: skip
    doc.p(table(header, rows))
    text = (
        f'\nWith "fixed" and the paper\'s 40 % threshold the planner cannot run: '
        f"{out['fixed_40']}. Lowering the threshold to 0 lets it run, but the plan stalls at "
        f"{pct(out['runs'][-1]['coverage'])} %: every raw start gives the same mapped "
        "trajectory at a given horizon, so the sections repeat a few shapes.\n"
    )
    trapped = [d for d in out["runs"] if d["rule"] == "literal" and d["status"] != "reached"
               and d["end_on_boundary"]]  # fmt: skip
    if trapped:
        d = trapped[0]
        fix = next(x for x in out["runs"] if x["label"] == d["label"] and x["rule"] == "package")
        ends = st.res["candidates"]["start"]["set"]["mapped_ends_on_boundary"] or 0.0
        text += (
            f"\n**The boundary trap.** With the literal rule on the {d['label']} set the plan "
            f"stops at {pct(d['coverage'])} %. From section {d['first_zero_factor_section']} on, "
            "the current end lies on the boundary of Ω: a section ended at its own minimum or "
            f"maximum of x or y, which the Map puts on ∂Ω ({pct(ends)} % of the records end "
            "there). Contracting any candidate whose mapped start is not on that same edge then "
            "has factor 0 on that axis (`ex == W` with `sx < W` collapses the axis onto W), so "
            "every later section is squeezed onto the edge and the end never leaves it: "
            f"{d['sections_with_zero_factor']} of {d['sections']} sections have a zero factor. "
            "The paper does not discuss the case. The package's rule avoids it: on the same set "
            f"it {'reaches' if fix['status'] == 'reached' else 'does not reach'} 90 % with "
            f"{fix['sections']} sections, n = {fix['iterations']}, {pct(fix['coverage'])} %.\n"
        )
    doc.p(text)
    doc.save(
        fig,
        "fig14-plan",
        "Fig. 14: the plan from (10, 10) to 90 % and its coverage against iterations",
    )
