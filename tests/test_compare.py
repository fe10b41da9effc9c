"""arnold-ccpp compare on a small, fast mission: structure of the results and of the outputs."""

from __future__ import annotations

import csv
import json
import os

import pytest

import arnold_ccpp as ac
from arnold_ccpp import cli
from arnold_ccpp import compare as C

SMALL = {
    "target": 0.5,
    "n_random": 2,
    "nearest_grid": (0.0, 10.0, 1.0),
    "greedy_grid": (0.0, 10.0, 2.0),
    "max_iterations": 5000,
    "baseline_iterations": 5000,
}


@pytest.fixture(scope="module")
def result() -> C.Comparison:
    return C.compare(ac.Workplace(), ac.ChaoticRobot(), (10.0, 10.0), **SMALL)


def test_every_planner_runs_on_the_mission_and_the_random_starts(result: C.Comparison) -> None:
    assert [r.planner for r in result.mission] == list(C.PLANNERS)
    assert len(result.random) == 2 * len(C.PLANNERS)
    assert result.random_starts.shape == (2, 2)
    for r in (*result.mission, *result.random):
        assert r.metrics.planner == r.planner
        assert len(r.metrics.curve_coverage) == len(r.path)
    rows = {x: result.median_row(x) for x in C.PLANNERS}
    assert rows[C.BOUSTROPHEDON]["reached"] == 2
    assert rows[C.BOUSTROPHEDON]["lyapunov"] == 0.0
    assert rows[C.RANDOM_WALK]["lyapunov"] is None
    assert rows[C.GREEDY]["lyapunov"] > 0
    targets = result.targets()
    assert len(targets) == 8 and {t["scope"] for t in targets} == {"mission", "median"}
    # Each target states a claim about the rows; its verdict and value are that claim's.
    for t in targets:
        row = result.mission_row if t["scope"] == "mission" else result.median_row
        g, n, b = row(C.GREEDY), row(C.NEAREST), row(C.BOUSTROPHEDON)
        if t["target"].startswith("greedy length"):
            value, limit = g["length_to_target"], C.MAX_LENGTH
            met = value is not None and value <= limit
        elif t["target"].startswith("greedy iterations"):
            value, limit = g["iterations_to_target"], C.MAX_ITERATIONS
            met = value is not None and value <= limit
        elif "nearest" in t["target"]:
            value, met = g["hit_rate"], g["hit_rate"] <= n["hit_rate"] + C.HIT_RATE_SLACK
        else:
            assert "boustrophedon" in t["target"]
            value = g["hit_rate"]
            met = g["hit_rate"] <= b["hit_rate"] - C.HIT_RATE_BELOW_SWEEP
        assert (t["value"], t["met"]) == (value, met), t


def test_outputs(result: C.Comparison, tmp_path) -> None:
    files = C.write(result, ac.Workplace(), str(tmp_path))
    assert sorted(files) == sorted(os.listdir(tmp_path))
    md = (tmp_path / "compare.md").read_text()
    assert "## Mission" in md and "## Median over 2 random starts" in md and "## Targets" in md
    assert all(md.count(f"| {p} |") == 2 for p in C.PLANNERS)
    with open(tmp_path / "compare.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    scopes = [r["scope"] for r in rows]
    assert scopes.count("mission") == scopes.count("median") == len(C.PLANNERS)
    assert scopes.count("random start") == 2 * len(C.PLANNERS)
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["parameters"]["target"] == 0.5 and len(report["targets"]) == 8
    assert (tmp_path / "coverage.png").stat().st_size > 0


def test_cli(tmp_path, capsys) -> None:
    out = tmp_path / "cmp"
    args = ["compare", "--out", str(out), "--quiet", "--target", "0.4", "--random-starts", "1",
            "--nearest-grid", "0", "10", "1", "--greedy-grid", "0", "10", "2",
            "--max-iterations", "3000", "--baseline-iterations", "3000"]  # fmt: skip
    assert cli.main(args) == 0
    assert "## Targets" in capsys.readouterr().out
    assert (out / "compare.csv").exists() and (out / "paths.png").exists()
    # A folder compare wrote is refreshed; one holding other files needs --force; a bad option
    # is a usage error.
    assert cli.main(args) == 0
    (out / "mine.txt").write_text("not arnold-ccpp's")
    assert cli.main(args) == cli.EXIT_USAGE
    assert cli.main([*args[:3], "--scoring", "area", "--force", *args[3:]]) == cli.EXIT_USAGE
    fresh = tmp_path / "never"
    assert cli.main(["compare", "--out", str(fresh), "--k", "0"]) == cli.EXIT_USAGE
    assert not fresh.exists()  # checked before the folder is made


def test_greedy_options_are_checked_before_any_work() -> None:
    with pytest.raises(ac.ParameterError, match="scoring"):
        C.compare(greedy_options={"scoring": "area"})
    with pytest.raises(TypeError, match="unknown greedy options"):
        C.compare(greedy_options={"kk": 3})
