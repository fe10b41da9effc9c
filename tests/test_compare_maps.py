"""arnold-ccpp compare on a map workplace: every planner collision-free, the map's metrics
(collisions, transit share, turns) and targets, the outputs, and the CLI's default start on a
map."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import _io, cli, maps, metrics
from arnold_ccpp import compare as C

DATA = Path(__file__).parent / "data" / "maps"
N_RANDOM = 2
SMALL = {"n_random": N_RANDOM, "greedy_grid": (0.0, 10.0, 1.0), "baseline_iterations": 20_000}


def small_map() -> maps.MapWorkplace:
    """A 7 m x 4 m room (0.1 m pixels, origin (-3, 2)): a wall from the top that leaves a 1.5 m
    gap at the bottom, and a pillar; 100 reachable cells of 0.5 m for a 0.2 m robot."""
    occ = np.zeros((40, 70), dtype=bool)
    occ[15:40, 30:36] = True
    occ[5:9, 50:56] = True
    return ac.Workplace.from_array(occ, resolution=0.1, origin=(-3.0, 2.0), cell=0.5,
                                   robot_radius=0.2)  # fmt: skip


@pytest.fixture(scope="module")
def ws() -> maps.MapWorkplace:
    return small_map()


@pytest.fixture(scope="module")
def result(ws: maps.MapWorkplace) -> C.Comparison:
    return C.compare(ws, ac.ChaoticRobot(), **SMALL)  # type: ignore[arg-type]


def test_the_map_defaults(ws: maps.MapWorkplace, result: C.Comparison) -> None:
    p = result.parameters
    assert tuple(p["start"]) == ws.suggest_start()
    assert p["target"] == C.MAP_TARGET == 0.99
    assert p["spacing"] == ws.cell / 4
    assert p["reachable_cells"] == ws.reachability(ws.suggest_start()).n_reachable == 100
    assert result.on_map and p["workplace"]["kind"] == "map"


def test_every_run_of_every_planner_is_collision_free(
    ws: maps.MapWorkplace, result: C.Comparison
) -> None:
    runs = (*result.mission, *result.random)
    assert [r.planner for r in result.mission] == list(C.PLANNERS)
    assert len(result.random) == N_RANDOM * len(C.PLANNERS)
    for r in runs:
        assert len(ws.collisions(r.path)) == 0, (r.planner, r.start)
        assert r.metrics.collisions == 0
        assert tuple(r.path[0]) == pytest.approx(r.start, abs=1e-9)
    for x in C.PLANNERS:
        assert result.median_row(x)["collisions"] == 0


def test_random_starts_are_clear_reachable_and_seeded(ws: maps.MapWorkplace) -> None:
    a = C.map_starts(ws, 5, 2019)
    assert a.shape == (5, 2)
    assert np.array_equal(a, C.map_starts(ws, 5, 2019))
    assert not np.array_equal(a, C.map_starts(ws, 5, 2020))
    assert ws.is_clear(a).all()
    assert all(ws.reachability(tuple(s)).n_reachable > 0 for s in a)
    # Clear pixel centres, drawn without replacement.
    pix = (a - np.array(ws.origin)) / ws.resolution - 0.5
    assert np.allclose(pix, np.round(pix)) and len({tuple(s) for s in a}) == 5


def test_coverage_curves_never_decrease_and_are_the_workplaces(
    ws: maps.MapWorkplace, result: C.Comparison
) -> None:
    for r in (*result.mission, *result.random):
        m = r.metrics
        assert np.all(np.diff(m.curve_coverage) >= 0)
        assert np.all(np.diff(m.curve_length) >= 0)
        np.testing.assert_array_equal(m.curve_coverage, ws.coverage_curve(r.path))
        assert (r.status == "reached") == (m.curve_coverage[-1] >= 0.99)
        assert (r.status == "reached") == (r.reason == "target reached")


def test_a_run_that_misses_the_target_says_why(result: C.Comparison) -> None:
    # The wall-hugging mirror mode covers little from the random starts within its cap.
    missed = [r for r in result.random if r.status == "not reached"]
    assert missed
    for r in missed:
        assert r.reason and r.reason != "target reached"
        assert r.metrics.length_to_target is None
    assert any("max_iterations exhausted (20000)" == r.reason for r in missed)


def test_transit_share(ws: maps.MapWorkplace, result: C.Comparison) -> None:
    for r in (*result.mission, *result.random):
        share = r.metrics.transit_share
        assert share is not None and 0.0 <= share <= 1.0
        if r.planner in (C.MIRROR_POSITION, C.MIRROR_FOLD, C.RANDOM_WALK):
            assert share == 0.0
    # The greedy's is its plan's transit length over its path length.
    g = result.mission[0]
    robot = ac.ChaoticRobot()
    cands = ac.greedy_candidates(ws, robot, ac.start_grid(0.0, 10.0, 1.0))
    p = ac.plan_coverage(ws, robot, g.start, 0.99, cands, selection="greedy")
    np.testing.assert_array_equal(p.path, g.path)
    assert g.metrics.transit_share == pytest.approx(p.transit_length / p.path_length)
    # The sweep's is its transits' length over its path's (the wall makes it drive some).
    from arnold_ccpp.baselines import boustrophedon_transit_length

    b = next(r for r in result.mission if r.planner == C.BOUSTROPHEDON)
    path, length = boustrophedon_transit_length(ws, b.start, target=0.99)
    np.testing.assert_array_equal(path, b.path)
    assert length > 0
    assert b.metrics.transit_share == pytest.approx(
        length / np.hypot(*np.diff(path, axis=0).T).sum()
    )


def _reference_turns(path: np.ndarray, threshold: float) -> tuple[int, float]:
    """Angles between consecutive non-zero steps from their cross and dot products."""
    d = np.diff(path, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > 0]
    angles = [abs(math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1]))
              for a, b in zip(d[:-1], d[1:], strict=True)]  # fmt: skip
    return sum(x > threshold for x in angles), float(sum(angles))


def test_turns_of_hand_made_paths() -> None:
    # A square walked once around: three corners of π/2 (the start is not a turn), each corner
    # kept when the sides are sampled finely, a repeated point ignored.
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], dtype=float)
    assert metrics.turns(square) == (3, pytest.approx(1.5 * math.pi))
    fine = metrics.resample(square, 0.1)
    fine = np.insert(fine, 5, fine[5], axis=0)
    assert metrics.turns(fine) == (3, pytest.approx(1.5 * math.pi))
    # Going back the way it came is one turn of π; a straight line none.
    assert metrics.turns(np.array([[0, 0], [2, 0], [1, 0]], dtype=float)) == (
        1, pytest.approx(math.pi))  # fmt: skip
    assert metrics.turns(np.column_stack([np.arange(5.0), np.arange(5.0)])) == (0, 0.0)
    # The threshold: a zigzag of ±30° turns counts them above 0.5 rad, not above 0.6.
    zig = np.array([[0, 0], [1, 0], [1 + math.cos(math.pi / 6), math.sin(math.pi / 6)],
                    [2 + math.cos(math.pi / 6), math.sin(math.pi / 6)]])  # fmt: skip
    assert metrics.turns(zig, 0.5) == (2, pytest.approx(math.pi / 3))
    assert metrics.turns(zig, 0.6)[0] == 0
    # A random path against the reference.
    rng = np.random.default_rng(7)
    walk = np.cumsum(rng.normal(size=(300, 2)), axis=0)
    for th in (0.0, 0.1, 1.0):
        n, total = metrics.turns(walk, th)
        ref_n, ref_total = _reference_turns(walk, th)
        assert n == ref_n and total == pytest.approx(ref_total, rel=1e-12)
    with pytest.raises(ac.ParameterError, match="turn_threshold"):
        metrics.turns(square, -1.0)


def test_turns_in_the_comparison_are_those_of_the_path_to_the_target(
    result: C.Comparison,
) -> None:
    for r in result.mission:
        m = r.metrics
        head = r.path if m.iterations_to_target is None else r.path[: m.iterations_to_target + 1]
        assert (m.turns, m.turning) == metrics.turns(head)


def test_evenness_on_a_map_is_over_the_reachable_cells(
    ws: maps.MapWorkplace, result: C.Comparison
) -> None:
    r = result.mission[0]
    m = r.metrics
    head = r.path[: m.iterations_to_target + 1]
    visits = metrics.visit_sequence(ws, metrics.resample(head, m.spacing))
    ny, nx = ws.shape
    counts = np.zeros((ny, nx))
    for ix, iy in visits:
        counts[iy, ix] += 1
    reach = ws.reachability(r.start).status == maps.REACHABLE
    assert reach.sum() < ws.n_cells  # the wall and the pillar block cells
    on = counts[reach]
    assert m.evenness_cv == pytest.approx(on.std() / on.mean())


def test_the_map_targets_state_what_the_rows_say(result: C.Comparison) -> None:
    targets = result.targets()
    assert len(targets) == 10 and {t["scope"] for t in targets} == {"mission", "median"}
    for t in targets:
        row = result.mission_row if t["scope"] == "mission" else result.median_row
        g, b = row(C.GREEDY), row(C.BOUSTROPHEDON)
        name = t["target"]
        if name.startswith("greedy reaches"):
            if t["scope"] == "mission":
                value, met = g["coverage"], g["status"] == "reached"
            else:
                value, met = g["reached"], g["reached"] == N_RANDOM
        elif "collisions" in name:
            value = sum(row(x)["collisions"] for x in C.PLANNERS)
            met = value == 0
        elif name.startswith("greedy length"):
            value = g["length_to_target"] / b["length_to_target"]
            met = value <= C.MAP_LENGTH_RATIO
        else:
            key = "hit_rate_velocity" if "constant velocity" in name else "hit_rate_markov"
            value, met = g[key], g[key] <= C.MAP_HIT_RATE_RATIO * b[key]
        assert t["value"] == pytest.approx(value) and t["met"] == met, t


def test_a_collision_fails_its_target(result: C.Comparison) -> None:
    """A run that collides (made up: the report only reads the metrics) fails the target."""
    import dataclasses

    r = result.mission[4]
    bad = dataclasses.replace(r, metrics=dataclasses.replace(r.metrics, collisions=3))
    c = dataclasses.replace(result, mission=(*result.mission[:4], bad, *result.mission[5:]))
    t = next(t for t in c.targets() if "collisions" in t["target"] and t["scope"] == "mission")
    assert (t["value"], t["met"]) == (3, False) and "random walk: 3" in t["shown"]
    assert "| mission | 0 collisions, every planner | 3 (random walk: 3) | NO |" in C.to_markdown(c)


def test_outputs_on_a_map(ws: maps.MapWorkplace, result: C.Comparison, tmp_path: Path) -> None:
    run = _io.run_info(["compare", "--map", "x.yaml"])
    files = C.write(result, ws, str(tmp_path), run)
    assert sorted(files) == sorted(p.name for p in tmp_path.iterdir())
    assert "map.png" in files and (tmp_path / "map.png").stat().st_size > 10_000
    md = (tmp_path / "compare.md").read_text()
    for head in ("collisions", "transit share", "turns", "total turning (rad)", "status"):
        assert f"| {head} |" in md
    assert md.count("| NO |") == sum(not t["met"] for t in result.targets())
    with open(tmp_path / "compare.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert {"collisions", "transit_share", "turns", "turning", "status"} <= set(rows[0])
    assert [r["collisions"] for r in rows if r["scope"] != "median"] == ["0"] * (
        (1 + N_RANDOM) * len(C.PLANNERS))  # fmt: skip
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["run"]["command_line"] == "arnold-ccpp compare --map x.yaml"
    assert report["parameters"]["workplace"]["kind"] == "map"
    assert len(report["random_starts"]) == N_RANDOM


def test_bad_values_are_named(ws: maps.MapWorkplace) -> None:
    with pytest.raises(ac.ParameterError, match="n_random"):
        C.compare(ws, n_random=0)
    with pytest.raises(ac.ParameterError, match="target"):
        C.compare(ws, target=1.5)
    with pytest.raises(ac.ParameterError, match="start"):
        C.compare(ws, start=(-2.95, 2.05))  # within the robot radius of the map's edge
    walled = ac.Workplace.from_array(np.ones((10, 10), dtype=bool), resolution=0.1)
    with pytest.raises(ac.ParameterError, match="no clear point"):
        maps.default_start(walled)


MAP = str(DATA / "l_room" / "map.yaml")
MAP_ARGS = ["--map", MAP, "--cell", "0.5", "--robot-radius", "0.2"]


def test_compare_cli_on_a_map(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cmp"
    argv = ["compare", *MAP_ARGS, "--random-starts", "1", "--greedy-grid", "0", "10", "2",
            "--baseline-iterations", "20000", "--out", str(out), "--quiet"]  # fmt: skip
    assert cli.main(argv) == cli.EXIT_OK
    text = capsys.readouterr().out
    assert "## Targets" in text and "0 collisions, every planner" in text
    for name in ("compare.md", "compare.csv", "report.json", "coverage.png", "paths.png",
                 "map.png"):  # fmt: skip
        assert (out / name).stat().st_size > 0
    report = json.loads((out / "report.json").read_text())
    ws = maps.from_ros_map(MAP, 0.5, 0.2)
    assert tuple(report["parameters"]["start"]) == ws.suggest_start()
    assert report["parameters"]["target"] == 0.99
    assert report["run"]["command_line"].startswith("arnold-ccpp compare --map")
    assert all(row["collisions"] == 0 for row in report["mission"])
    # Checked before the folder is made.
    fresh = tmp_path / "never"
    for bad in (["--random-starts", "0"], ["--target", "2"]):
        assert cli.main(["compare", *MAP_ARGS, *bad, "--out", str(fresh)]) == cli.EXIT_USAGE
        assert bad[0] in capsys.readouterr().err
    assert not fresh.exists()


def test_the_rectangle_compare_report_has_its_run(tmp_path: Path) -> None:
    out = tmp_path / "rect"
    argv = ["compare", "--out", str(out), "--quiet", "--target", "0.3", "--random-starts", "1",
            "--nearest-grid", "0", "10", "2", "--greedy-grid", "0", "10", "2",
            "--max-iterations", "2000", "--baseline-iterations", "2000"]  # fmt: skip
    assert cli.main(argv) == cli.EXIT_OK
    report = json.loads((out / "report.json").read_text())
    assert report["run"]["command_line"].startswith("arnold-ccpp compare --out")
    assert report["parameters"]["start"] == [10.0, 10.0]
    assert not (out / "map.png").exists()


@pytest.mark.parametrize("verb", ["plan", "mirror"])
def test_plan_and_mirror_on_a_map_start_at_the_suggested_start(
    verb: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = (["--selection", "nearest", "--grid", "0", "10", "2", "--target", "0.3"]
             if verb == "plan" else ["--n", "200"])  # fmt: skip
    out = tmp_path / verb
    assert cli.main([verb, *MAP_ARGS, *extra, "--out", str(out), "--quiet"]) == cli.EXIT_OK
    text = capsys.readouterr().out
    ws = maps.from_ros_map(MAP, 0.5, 0.2)
    s = ws.suggest_start()
    assert s is not None and not (10.0, 10.0) == s
    path = _io.read_path_csv(out / "path.csv")
    assert tuple(path[0]) == s
    first = text.splitlines()[0]
    assert f"start ({s[0]:.2f}, {s[1]:.2f}) (not given:" in first
    # A given start is used as given, and said as given.
    assert cli.main([verb, *MAP_ARGS, *extra, "--start", "1", "1", "--out", str(out),
                     "--quiet"]) == cli.EXIT_OK  # fmt: skip
    first = capsys.readouterr().out.splitlines()[0]
    assert "start (1, 1)" in first and "not given" not in first
    assert tuple(_io.read_path_csv(out / "path.csv")[0]) == (1.0, 1.0)
