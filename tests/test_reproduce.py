"""The reproduction study: ``arnold-ccpp reproduce --quick`` writes the report, its JSON and every
figure, and the numbers it prints are the API's."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import cli, reproduce

from . import reference as ref

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro") / "out"
    status = cli.main(["reproduce", "--out", str(out), "--quick", "--quiet"])
    assert status == 0
    text = (out / "REPORT.md").read_text(encoding="utf-8")
    res = json.loads((out / "REPORT.json").read_text(encoding="utf-8"))
    return out, text, res


def _row(text: str, *first: str, nth: int = 0) -> list[str]:
    """Cells of the ``nth`` Markdown table row whose first cells are ``first``."""
    prefix = "| " + " | ".join(first) + " |"
    rows = [line for line in text.splitlines() if line.startswith(prefix)]
    assert len(rows) > nth, f"no row {prefix!r} #{nth}"
    return [c.strip() for c in rows[nth].strip("|").split("|")]


def _pct(frac: float) -> str:
    return f"{100 * frac:.2f}"


def test_report_and_every_figure_exist(study):
    out, text, res = study
    assert text.startswith("# Reproducing Li et al. (2019)")
    assert "`arnold-ccpp reproduce --out" in text.splitlines()[2]
    figs = sorted(p.name for p in (out / "figures").iterdir())
    assert figs == sorted(res["figures"])
    assert len(figs) >= 14
    for name in figs:
        data = (out / "figures" / name).read_bytes()
        assert data.startswith(PNG_MAGIC) and len(data) > 1000, name
        assert f"](figures/{name})" in text, name
    for heading in ("Fig. 1", "Lyapunov", "Fig. 2", "Fig. 3", "Tables 1 and 2", "Figs. 4–5",
                    "Table 3", "Figs. 8–11", "Fig. 13", "Fig. 14", "Figs. 15–16",
                    "What matches, what does not, and why"):  # fmt: skip
        assert re.search(rf"^## .*{re.escape(heading)}", text, re.M), heading
    assert res["quick"] is True


def test_table1_agrees_with_the_api(study):
    _, text, res = study
    ws = ac.Workplace(20.0, 20.0, 1.0)
    for k, seed in enumerate(("start", "fixed")):
        for hd in ("x", "y", "z"):
            robot = ac.ChaoticRobot(heading=hd, arnold_state=seed, mode=reproduce.MODE)
            api = [ws.coverage(ws.compress(robot.trajectory((i, i), 800))) for i in range(10)]
            assert res["table1"][seed][hd] == api
        for i in range(10):
            cells = _row(text, f"({i}, {i})", nth=k)
            ours = [res["table1"][seed][hd][i] for hd in ("x", "y", "z")]
            assert (
                cells[2] == _pct(ours[0])
                and cells[4] == _pct(ours[1])
                and cells[6] == _pct(ours[2])
            )
            assert cells[1] == f"{reproduce.PAPER['table1']['x'][i]:.2f}"
        mean = np.mean(res["table1"][seed]["z"])
        assert res["table1"]["stats"][seed]["z"]["mean"] == pytest.approx(mean)
        assert _row(text, "**sample SD**", nth=k)[6] == _pct(
            np.std(res["table1"][seed]["z"], ddof=1)
        )
    # docs/conventions.md#seeding: with "fixed" every start is equivalent.
    assert {hd: _pct(res["table1"]["fixed"][hd][0]) for hd in "zxy"} == {
        "z": "29.75", "x": "37.50", "y": "26.75"
    }  # fmt: skip
    assert all(np.ptp(res["table1"]["fixed"][hd]) == 0 for hd in "xyz")
    assert res["table1"]["paper_table2_reproduced"] is True
    assert res["table1"]["paper_off_grid_entries"] == [["x", 0, 56.76]]


def test_lyapunov_agrees_with_the_api(study):
    _, text, res = study
    cfg = reproduce.config(quick=True)
    api = ac.lyapunov_exponents(state=(4.0, 3.5, 0.0), time=cfg.lyapunov_time)
    assert res["lyapunov"]["ours"] == api.tolist()
    assert 0.05 < api[0] < 0.15 and abs(api.sum()) < 1e-6
    assert f"**{api[0]:+.4f} per unit time**" in text


def test_mirror_agrees_with_the_api(study):
    _, text, res = study
    ws = ac.Workplace(20.0, 20.0, 1.0)
    robot = ac.ChaoticRobot(arnold_state="fixed", mode=reproduce.MODE)
    run = ac.mirror_mapping(ws, robot, (10.0, 10.0), 1_000_000, "position", until_reflections=20)
    d = res["mirror"]["fixed"]["position"][0]
    assert (d["nf"], d["reflections"], d["n"], d["coverage"]) == (
        20, 20, run.iterations, run.coverage
    )  # fmt: skip
    # The independent NumPy reference of position-mode mirroring gives the same run.
    want_path, want_steps = ref.mirror_position(
        (10.0, 10.0), 1_000_000, until_reflections=20, arnold_state="fixed"
    )
    assert run.reflection_steps.tolist() == want_steps
    assert (run.iterations, run.coverage) == (len(want_path) - 1, ref.coverage(want_path))
    assert f"n = {run.iterations}, {_pct(run.coverage)} %" in text


def test_plan_agrees_with_the_api(study):
    _, text, res = study
    cfg = reproduce.config(quick=True)
    ws = ac.Workplace(20.0, 20.0, 1.0)
    robot = ac.ChaoticRobot(mode=reproduce.MODE)
    cands = ac.build_candidates(ws, robot, ac.start_grid(0.0, 10.0, cfg.grid_step), cfg.horizons)
    runs = [d for d in res["plan"]["runs"] if d["arnold_state"] == "start"]
    assert {d["rule"] for d in runs} == {"literal", "package"}
    for d in runs:
        plan = ac.plan_coverage(ws, robot, (10.0, 10.0), 0.90, cands,
                                max_iterations=cfg.plan_max_iterations, selection="nearest",
                                **reproduce.PLAN_RULES[d["rule"]])  # fmt: skip
        assert d["records"] == len(cands)
        assert (d["sections"], d["iterations"], d["coverage"], d["status"]) == (
            len(plan.sections), plan.iterations, plan.coverage, plan.status
        )  # fmt: skip
        cells = _row(text, "start", d["label"], d["rule"])
        assert cells[4:8] == [str(len(plan.sections)), str(plan.iterations),
                              reproduce._text.fmt_n(plan.reached_at), _pct(plan.coverage)]  # fmt: skip
    assert res["plan"]["fixed_40"].startswith("EmptyCandidatesError")


def test_table3_n200_and_curves(study):
    _, _, res = study
    t3 = res["table3"]
    expected = 1 - (399 / 400) ** 201
    assert t3["n200"]["random_points_expected"] == pytest.approx(expected)
    assert t3["n200"]["best_random_state"] < 0.4625
    ws = ac.Workplace(20.0, 20.0, 1.0)
    api = ac.coverage_vs_iterations(
        ws, ac.ChaoticRobot(mode=reproduce.MODE), (10.0, 10.0), reproduce.TABLE3_N
    )
    assert t3["start"]["table3"] == api["coverage"].tolist()
    # "fixed": the curves from (10, 10) and (3, 3) are identical (translations).
    assert t3["fixed"]["curves"]["(10, 10)"] == t3["fixed"]["curves"]["(3, 3)"]


def test_sensitivity_fixed_is_a_translation(study):
    _, _, res = study
    f = next(v for v in res["fig3"] if v["arnold_state"] == "fixed")
    assert f["distance_min"] == pytest.approx(0.01 * math.sqrt(2), rel=1e-9)
    assert f["distance_max"] == pytest.approx(0.01 * math.sqrt(2), rel=1e-9)


def test_eq8_literal_is_a_straight_line(study):
    _, _, res = study
    ws = ac.Workplace(20.0, 20.0, 1.0)
    path = reproduce.eq8_literal_trajectory((4.0, 3.5, 0.0, 1.0, 1.0), 800)
    assert path.shape == (801, 2) and path[0].tolist() == [1.0, 1.0]

    # The heading freezes: over the last 400 steps the direction of travel stays within a quarter
    # turn, where the model (Eq. 6 with Heun) from the same state sweeps more than a full turn.
    def turning(p):
        d = np.diff(p[-401:], axis=0)
        return np.ptp(np.unwrap(np.arctan2(d[:, 1], d[:, 0])))

    model = ac.ChaoticRobot(arnold_state=(4.0, 3.5, 0.0), mode="exact").trajectory((1.0, 1.0), 800)
    assert turning(path) < np.pi / 2 < 2 * np.pi < turning(model)
    # So the path is nearly straight and the Map stretches it corner to corner: its coverage is
    # the same from every start (with the fixed state (4, 3.5, 0) starts are translations), far
    # below the model's.
    cov = ws.coverage(ws.compress(path))
    for start in [(0.0, 0.0), (7.0, 2.0)]:
        other = reproduce.eq8_literal_trajectory((4.0, 3.5, 0.0, *start), 800)
        assert ws.coverage(ws.compress(other)) == cov
    assert 3 * cov < ws.coverage(ws.compress(model))
    # And the study reports this value at every start (docs/conventions.md#model: 9.75 %).
    assert set(res["table1"]["eq8_literal_z"]["fixed"]) == {cov}


def test_closing_sorts_every_claim(study):
    _, text, res = study
    closing = res["closing"]
    assert closing
    # Each claim is listed under the verdict it was given, and only there.
    section = text[text.index("## What matches, what does not, and why") :]
    matches, rest = section.split("**Does not match.**")
    mismatches = rest.split("**Why.**")[0]
    for c in closing:
        line = f"- {c['text']}\n"
        assert (line in matches, line in mismatches) == (c["ok"], not c["ok"]), c["text"]
    # Two verdicts the study's own numbers fix: Table 2 is recomputed from Table 1, and Eq. 8 as
    # printed is never a match.
    verdict = {c["text"].split(" ")[0] + " " + c["text"].split(" ")[1]: c["ok"] for c in closing}
    assert verdict["Table 2"] == res["table1"]["paper_table2_reproduced"]
    assert verdict["Eq. 8"] is False


def test_refuses_a_non_empty_folder_without_force(tmp_path, capsys):
    (tmp_path / "x.txt").write_text("keep")
    assert cli.main(["reproduce", "--out", str(tmp_path), "--quick", "--quiet"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert cli.main(["reproduce", "--out", str(tmp_path / "d"), "--report", "../r.md"]) == 2
    assert not (tmp_path / "d").exists()
