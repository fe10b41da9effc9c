"""The report's summary table and its closing section: every claim of the paper checked against
the numbers the other sections measured, sorted into matches and mismatches."""

from __future__ import annotations

from typing import Any

from .._text import fmt_n, pct, pt, table
from ..report import Report, Study
from ..setting import PAPER, SEEDINGS

KEY = "closing"
LABEL = "closing section"


def summary(st: Study) -> str:
    """The summary table at the head of the report: each item, the paper's number, ours."""
    r = st.res
    t1, t3, c13 = r["table1"], r["table3"], r["fig13"]
    plan = r["plan"]["runs"]
    mir = r["mirror"]

    def mcell(seed: str, i: int) -> str:
        d = mir[seed]["position"][i]
        return f"n = {d['n']}, {pct(d['coverage'])} %"

    def plan_cell(d: dict[str, Any]) -> str:
        return (
            f"{d['sections']} sections, n = {d['iterations']}, {pct(d['coverage'])} % "
            f"({d['label']}, {d['rule']} rule, {d['status']})"
        )

    start_plans = "; ".join(plan_cell(d) for d in plan if d["arnold_state"] == "start")
    rows = [
        [
            "λmax (Lyapunov)",
            "3.8362e-6",
            f"{r['lyapunov']['ours'][0]:+.4f} per unit time, from (4, 3.5, 0) (both)",
            "same",
        ],
        [
            "Fig. 3: paths from s and s + (0.01, 0.01)",
            "end far apart",
            "; ".join(
                f"from {pt(v['start'], 0)}: max distance {v['distance_max']:.2f}"
                for v in r["fig3"]
                if v["arnold_state"] == "start"
            ),
            "distance constant "
            + " / ".join(
                f"{v['distance_max']:.4f}" for v in r["fig3"] if v["arnold_state"] == "fixed"
            ),
        ],
        [
            "Table 1, mean coverage z / x / y %",
            "47.60 / 45.43 / 39.75",
            " / ".join(pct(t1["stats"]["start"][hd]["mean"]) for hd in "zxy"),
            " / ".join(pct(t1["stats"]["fixed"][hd]["mean"]) for hd in "zxy"),
        ],
        [
            "Table 1, entries matching (of 30)",
            "—",
            str(t1["agreement"]["start"]["exact_matches"]),
            str(t1["agreement"]["fixed"]["exact_matches"]),
        ],
        [
            "Table 2 (mean x / y / z %) from the paper's Table 1",
            "45.426 / 39.75 / 47.60",
            "reproduced with the sample SD" if t1["paper_table2_reproduced"] else "not reproduced",
            "(the paper's own numbers)",
        ],
        [
            "Table 3, n = 200 from (10, 10) %",
            "46.25",
            pct(t3["start"]["table3"][0]),
            pct(t3["fixed"]["table3"][0]),
        ],
        [
            "Table 3, entries matching (of 20)",
            "—",
            str(t3["start"]["exact_matches"]),
            str(t3["fixed"]["exact_matches"]),
        ],
        [
            "Fig. 8: (0, 0), n = 800, mapped %",
            "41.25",
            pct(r["candidates"]["start"]["fig8_coverage"]),
            pct(r["candidates"]["fixed"]["fig8_coverage"]),
        ],
        ["Fig. 13: (8, 8) mapped % / to (11, 11) / to (15, 16)", "49 / 41 / 25"]
        + [
            " / ".join([pct(c13[s]["mapped"])] + [pct(t["coverage"]) for t in c13[s]["targets"]])
            for s in SEEDINGS
        ],
        [
            "Fig. 14: plan from (10, 10) to 90 %",
            "6 sections, n = 7100, 91 %",
            start_plans,
            "cannot run (empty set)" if r["plan"]["fixed_40"] != "ran" else "ran",
        ],
        ["Fig. 16a: mirror, n_f = 20", "n = 418, 12 %", mcell("start", 0), mcell("fixed", 0)],
        [
            "Fig. 16d: mirror, n_f = 1500",
            "n = 7121, 62.5 %",
            mcell("start", -1),
            mcell("fixed", -1),
        ],
    ]
    return table(["item", "paper", 'ours, arnold_state = "start"', 'ours, "fixed"'], rows)


def compute(st: Study) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Every claim checked, each with its verdict (``ok``) from the measured numbers."""
    r = st.res
    t1, t3, mir, c13, lyap = r["table1"], r["table3"], r["mirror"], r["fig13"], r["lyapunov"]
    a1, n200 = t1["agreement"], t3["n200"]
    items: list[tuple[bool, str]] = []

    def add(ok: bool, text: str) -> None:
        items.append((bool(ok), text))

    add(
        t1["paper_table2_reproduced"],
        "Table 2 follows from Table 1 as printed, with the sample standard deviation (n − 1). "
        "Table 1's 56.76 is a typo for 56.75 (a coverage of 400 cells is a multiple of 0.25 %); "
        "Table 2's x mean 45.426 was computed with the typo.",
    )
    add(
        min(a1[s]["exact_matches"] for s in SEEDINGS) >= 27,
        f'Table 1: {a1["start"]["exact_matches"]} of 30 entries match with `"start"`, '
        f'{a1["fixed"]["exact_matches"]} with `"fixed"` (mean |difference| '
        f"{a1['start']['mean_abs_diff']:.1f} and {a1['fixed']['mean_abs_diff']:.1f} points). "
        f"Ranking of the headings by mean: paper z, x, y; ours {', '.join(t1['ranking']['start'])}.",
    )
    f8 = [r["candidates"][s]["fig8_coverage"] for s in SEEDINGS]
    add(
        any(abs(100 * v - PAPER["fig8_coverage"]) < 0.125 for v in f8),
        f"Fig. 8: (0, 0) at n = 800 covers {pct(f8[0])} % / {pct(f8[1])} % (start / fixed); "
        "paper 41.25 % (its Table 1 z entry).",
    )
    add(
        min(t3[s]["exact_matches"] for s in SEEDINGS) >= 18,
        f"Table 3: {t3['start']['exact_matches']} and {t3['fixed']['exact_matches']} of 20 "
        "entries match. Its n = 200 value, 46.25 %, is out of reach of a path of 201 points of "
        f"step 0.1: uniformly random points cover {pct(n200['random_points_expected'])} % on "
        f"average, and the best of {n200['random_states']:,} random Arnold states covered "
        f"{pct(n200['best_random_state'])} %.",
    )
    add(
        lyap["ours"][0] > 0 and abs(lyap["sum"]) < 1e-3,
        f"Lyapunov, sign: the largest exponent is positive ({lyap['ours'][0]:+.4f} per unit "
        f"time) and the three sum to {lyap['sum']:+.0e} (volume-preserving flow), as the "
        "paper's do.",
    )
    per_iter = lyap["paper_setup_window_per_iteration"][0]
    add(
        0.5 < per_iter / PAPER["lyapunov"]["lambda2"] < 2,
        f"Lyapunov, magnitude: the paper's 3.8362e-6 is not per unit time (ours "
        f"{lyap['ours'][0]:+.4f}); even per iteration of h = 0.001 over the paper's 10-unit "
        f"window ours is {per_iter:.2e}.",
    )
    fixed_equal = all(a1["fixed"]["all_starts_equal"].values())
    add(
        not fixed_equal,
        'The paper\'s own seeding (`"fixed"`: (4, 3.5, 0) for every start) makes every start '
        "equivalent: "
        + (
            "the same coverage at every start (Table 1 becomes constant columns), "
            "no sensitivity to the start (Fig. 3: the distance stays 0.01·√2), a "
            "candidate set that is empty at 40 % and collapses onto a few mapped "
            "starts (Fig. 11), and a planner that cannot run (Fig. 14). The "
            "paper's results need the start to seed the flow; the paper does not "
            "say how it did."
            if fixed_equal
            else "not observed here."
        ),
    )
    s4 = next(v for v in r["fig3"] if v["arnold_state"] == "start" and v["start"] == [4.0, 4.0])
    add(
        s4["first_n_above_1"] is not None,
        'Fig. 3, sensitivity: with `"start"` from a chaotic seed, (4, 4), paths 0.01 apart '
        f"separate by more than 1 after {fmt_n(s4['first_n_above_1'])} iterations. From the "
        'paper\'s (1, 1), a regular seed, they separate slowly; with `"fixed"` never.',
    )
    sat = r["fig4_5"]["raw_unchanged_4000_to_10000"]
    add(
        all(sat.values()),
        "Fig. 4: the raw path stops adding coverage after n = 4000 with "
        + ", ".join(f'`"{s}"` {"yes" if v else "no"}' for s, v in sat.items())
        + ".",
    )
    peaks = t3["peaks"]
    falls = {k: v["coverage"] - v["at_20000"] >= 0.10 for k, v in peaks.items()}
    add(
        all(falls.values()),
        "Figs. 5–7: the mapped coverage falls by 10 points or more from its peak by n = 20000 "
        "for "
        + ", ".join(f"{k}: {'yes' if v else 'no'}" for k, v in falls.items())
        + " (the paper: down to 9.75 %).",
    )
    add(
        any(abs(100 * c13[s]["mapped"] - 49) < 0.125 for s in SEEDINGS),
        "Fig. 13's numbers (49 %, mapped start (13.8, 11.6), 41 %, 25 %): ours "
        + "; ".join(
            f"{s}: {pct(c13[s]['mapped'])} %, {pt(c13[s]['mapped_start'], 1)}, "
            + ", ".join(f"{pct(t['coverage'])} %" for t in c13[s]["targets"])
            for s in SEEDINGS
        )
        + ".",
    )
    add(
        all(c13[s]["farther_lower"] for s in SEEDINGS),
        "Fig. 13, qualitatively: contraction lowers the coverage, the more the farther the "
        "target — "
        + ", ".join(f"{s}: {'yes' if c13[s]['farther_lower'] else 'no'}" for s in SEEDINGS)
        + ".",
    )
    for d in r["plan"]["runs"]:
        if d["arnold_state"] != "start":
            continue
        if d["status"] == "reached":
            add(
                True,
                f'Fig. 14: with `"start"` ({d["label"]}, {d["rule"]} rule) the planner reaches 90 % from '
                f"(10, 10): {d['sections']} sections, {d['iterations']} iterations, "
                f"{pct(d['coverage'])} % (paper: 6 sections, 7100, 91 %).",
            )
        else:
            add(
                False,
                f'Fig. 14: with `"start"` ({d["label"]}, {d["rule"]} rule) the plan stops at '
                f"{pct(d['coverage'])} % after {d['iterations']:,} iterations"
                + (
                    ": its end is caught on the boundary of Ω, where the contraction "
                    "collapses every later section onto the edge (the boundary trap)."
                    if d["end_on_boundary"]
                    else "."
                ),
            )
    add(
        r["plan"]["fixed_40"] == "ran",
        'Fig. 14 with `"fixed"`: '
        + (
            "the planner ran."
            if r["plan"]["fixed_40"] == "ran"
            else "the 40 % candidate set is empty, the planner cannot run."
        ),
    )
    fpos = mir["fixed"]["position"]
    close = []
    for d in fpos:
        pn, pc = PAPER["mirror"][d["nf"]]
        ok = abs(d["n"] - pn) <= 0.05 * pn and abs(100 * d["coverage"] - pc) <= 1.0
        close.append(ok)
        add(
            ok,
            f'Fig. 16, n_f = {d["nf"]} (position mode, `"fixed"`): n = {d["n"]}, '
            f"{pct(d['coverage'])} % (paper: n = {pn}, {pc:.2f} %; match = within 5 % in n "
            "and 1 point).",
        )
    last = fpos[-1]
    uniform = 1.0 - (st.ws.width - 2) * (st.ws.height - 2) / (st.ws.width * st.ws.height)
    add(
        last["near_wall"] > 1.5 * uniform,
        f"Fig. 16, wall-hugging: in position mode {pct(last['near_wall'])} % of the points lie "
        f"within 1 of the wall (uniform: {pct(uniform)} %), {last['per_step']:.2f} reflections "
        "per step.",
    )
    add(
        last["turns"] < 0,
        f'Fig. 16, "clockwise along the boundary": by n_f = 1500 the position-mode path '
        f'turns {last["turns"]:+.1f} times around the centre with `"fixed"` (the setting '
        f"that matches n_f = 20), {mir['start']['position'][-1]['turns']:+.1f} with "
        '`"start"` (negative: clockwise).',
    )
    eq8 = t1["eq8_literal_z"]["fixed"]
    add(
        False,
        "Eq. 8 as printed is not a working scheme: implemented literally the heading freezes "
        f"and the path is a straight line ({pct(min(eq8))} % at every start with (4, 3.5, 0)).",
    )
    return [{"ok": ok, "text": t} for ok, t in items], {}


def write(doc: Report, st: Study, data: dict[str, Any]) -> None:
    """The closing section: matches, mismatches and why, from ``st.res[KEY]``."""
    items = [(c["ok"], c["text"]) for c in st.res[KEY]]
    doc.h(2, "What matches, what does not, and why")
    doc.p("**Matches.**\n\n" + "\n".join(f"- {t}" for ok, t in items if ok))
    doc.p("\n**Does not match.**\n\n" + "\n".join(f"- {t}" for ok, t in items if not ok))
    doc.p(
        "\n**Why.** The paper's code is not published, and its printed scheme (Eq. 8) cannot be "
        "what produced its tables. The project's earlier search over dynamics, seeding, "
        "integrator, Map and coverage rule (recorded in [`conventions.md`](conventions.md#reproduction-limits)) "
        "found that no "
        "combination reproduces Table 1, Table 3 or the §5.2 example "
        "beyond chance. At n ≤ 800 two implementations of the same model still agree (they "
        "diverge after about 3800 steps), so the disagreement there is one of model or seeding, not of rounding. Beyond a "
        "few thousand steps nothing chaotic can be matched across implementations at all. What "
        "carries over "
        "are invariants, statistics and qualitative behaviour, listed above as they measure."
    )
