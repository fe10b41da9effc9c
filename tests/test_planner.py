"""The complete-coverage planner (paper §6) and the mirror-mapping baseline (§7)."""

import numpy as np
import pytest

import arnold_ccpp as ac

from . import reference as ref


def test_paper_mission_reaches_90_percent(paper_plan, paper_candidates):
    p = paper_plan
    assert p.status == "reached" and p.reason == "target reached"
    assert p.coverage >= 0.90
    assert len(paper_candidates) > 1000
    assert p.iterations == len(p.path) - 1 == sum(s.n for s in p.sections)
    assert p.reached_at is not None and p.reached_at <= p.iterations
    ws = ac.Workplace()
    assert ws.coverage(p.path) == p.coverage
    assert ws.coverage(p.path[: p.reached_at + 1]) >= 0.90 > ws.coverage(p.path[: p.reached_at])


def test_plan_invariants(paper_plan, paper_candidates):
    p, ws = paper_plan, ac.Workplace()
    assert tuple(p.path[0]) == (10.0, 10.0)
    assert (p.path >= 0).all() and (p.path[:, 0] <= 20).all() and (p.path[:, 1] <= 20).all()
    prev_end = (10.0, 10.0)
    covs = []
    for s in p.sections:
        assert tuple(p.path[s.first_index]) == prev_end == s.onto
        assert all(0.0 <= f <= 1.0 for f in s.factors)
        end = s.first_index + s.n
        prev_end = tuple(p.path[end])
        covs.append(s.coverage_after)
        assert s.coverage_after == ws.coverage(p.path[: end + 1])
        # each section is the contraction of its candidate's regenerated, mapped trajectory
        raw = paper_candidates.robot.trajectory(s.raw_start, s.n)
        want = ws.contract(ws.compress(raw), s.onto)
        assert np.array_equal(p.path[s.first_index : end + 1], want)
        assert tuple(ws.compress(raw)[0]) == s.mapped_start
    assert covs == sorted(covs)
    assert len({s.candidate for s in p.sections}) == len(p.sections)  # no reuse by default
    assert p.path_length == pytest.approx(np.hypot(*np.diff(p.path, axis=0).T).sum())


def test_first_section_is_the_nearest_candidate(paper_plan, paper_candidates):
    d = np.hypot(*(paper_candidates.mapped_starts - (10.0, 10.0)).T)
    assert paper_plan.sections[0].candidate == int(np.argmin(d))


def test_report_echoes_parameters(paper_plan):
    r = paper_plan.to_json_dict()
    assert r["version"] == ac.__version__
    assert r["parameters"]["robot"]["heading"] == "z"
    assert r["parameters"]["candidates"]["horizons"] == list(range(800, 2000, 100))
    assert r["parameters"]["start"] == [10.0, 10.0]
    assert r["n_sections"] == len(r["sections"]) == len(paper_plan.sections)


def test_unreachable_target_is_a_result_not_an_error():
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    cands = ac.build_candidates(ws, robot, ac.start_grid(0, 10, 2.0))
    p = ac.plan_coverage(ws, robot, (10.0, 10.0), 1.0, cands, selection="nearest", max_sections=2)
    assert p.status == "not reached" and p.reason == "max_sections exhausted"
    assert len(p.sections) == 2
    p = ac.plan_coverage(
        ws, robot, (10.0, 10.0), 1.0, cands, selection="nearest", max_iterations=1000
    )
    assert p.status == "not reached" and p.reason == "max_iterations exhausted"
    few = ac.build_candidates(ws, robot, [[1.0, 1.0]], [800, 900])
    p = ac.plan_coverage(ws, robot, (10.0, 10.0), 1.0, few, selection="nearest")
    assert p.status == "not reached" and p.reason == "candidates used up" and len(p.sections) == 2
    p = ac.plan_coverage(
        ws, robot, (10.0, 10.0), 1.0, few, selection="nearest", max_sections=5, allow_reuse=True
    )
    assert len(p.sections) == 5 and p.reason == "max_sections exhausted"


def test_target_zero_is_reached_at_the_start():
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    cands = ac.build_candidates(ws, robot, [[1.0, 1.0]], [800])
    p = ac.plan_coverage(ws, robot, (3.0, 4.0), 0.0, cands, selection="nearest")
    assert p.status == "reached" and p.iterations == 0 and p.path.shape == (1, 2)


@pytest.mark.parametrize("mode", ["exact", "fast"])
def test_mirror_position_mode_matches_the_reference(mode):
    """The paper's Fig. 16a setting (arnold_state fixed, start (10, 10), until the 20th reflection)
    against the independent NumPy reference (docs/conventions.md#mirror-mapping)."""
    ws = ac.Workplace()
    robot = ac.ChaoticRobot(arnold_state="fixed", mode=mode)
    run = ac.mirror_mapping(ws, robot, (10.0, 10.0), 7121, until_reflections=20)
    want, steps = ref.mirror_position(
        (10.0, 10.0), 7121, until_reflections=20, arnold_state="fixed"
    )
    assert run.reflections == 20 and run.reflection_steps.tolist() == steps
    assert run.iterations == steps[-1] == len(want) - 1
    if mode == "exact":
        assert np.array_equal(run.path, want)  # same operations in the same order
    else:
        np.testing.assert_allclose(run.path, want, rtol=0, atol=1e-9)  # a short horizon
    assert run.coverage == ref.coverage(want)


@pytest.mark.parametrize("mode", ["position", "fold"])
def test_mirror_stays_inside(mode):
    ws = ac.Workplace()
    run = ac.mirror_mapping(ws, ac.ChaoticRobot(), (10.0, 10.0), 3000, mirror_mode=mode)
    assert run.path.shape == (3001, 2)
    assert (run.path >= 0).all() and (run.path <= 20).all()
    assert run.reflections == len(run.reflection_steps) == len(run.reflection_points) > 0
    assert (np.diff(run.reflection_steps) >= 0).all()
    edge = np.minimum(run.reflection_points, 20 - run.reflection_points).min(axis=1)
    np.testing.assert_allclose(edge, 0.0, atol=1e-9)


def test_mirror_fold_is_the_raw_path_in_the_mirrors():
    ws, robot = ac.Workplace(), ac.ChaoticRobot()
    raw = robot.trajectory((10.0, 10.0), 2000)
    m = np.mod(raw, 40.0)
    folded = np.where(m > 20.0, 40.0 - m, m)
    run = ac.mirror_mapping(ws, robot, (10.0, 10.0), 2000, mirror_mode="fold")
    np.testing.assert_allclose(run.path, folded, atol=1e-12)
    crossings = np.abs(np.diff(np.floor(raw / 20.0), axis=0)).sum()
    assert run.reflections == crossings


def test_position_mode_hugs_the_wall():
    """The paper's Fig. 16: with the heading kept, about 0.2 reflections per step (paper: n_f =
    1,500 at n = 7,121); folding the direction too turns the robot back (far fewer)."""
    ws, robot = ac.Workplace(), ac.ChaoticRobot()
    run = ac.mirror_mapping(ws, robot, (10.0, 10.0), 7121)
    assert 0.15 < run.reflections / run.iterations < 0.3
    fold = ac.mirror_mapping(ws, robot, (10.0, 10.0), 7121, mirror_mode="fold")
    assert fold.reflections * 10 < run.reflections


def test_the_literal_nearest_rule_stalls_on_a_wall(paper_candidates):
    """Why the planner avoids walls: the paper's literal rule ends on x = 20 and stays there."""
    ws, robot = ac.Workplace(), ac.ChaoticRobot()
    p = ac.plan_coverage(
        ws, robot, (10.0, 10.0), 0.9, paper_candidates, selection="nearest", min_factor=0.0,
        avoid_walls=False,
        max_sections=40,
    )  # fmt: skip
    assert p.status == "not reached"
    # Once an end lies on x = W, a candidate whose mapped start has x < W contracts with factor
    # (W - W) / (W - sx) = 0: the whole section lands on x = W and ends there again, for good.
    on_wall = [i for i, s in enumerate(p.sections) if s.onto[0] == 20.0]
    assert on_wall, "the literal rule should reach the wall"
    k = on_wall[0]
    later = p.sections[k:]
    assert len(later) > 1
    assert all(s.mapped_start[0] < 20.0 for s in later)
    assert all(s.onto[0] == 20.0 and s.factors[0] == 0.0 for s in later)
    assert (p.path[later[0].first_index :, 0] == 20.0).all()
    # So the rest of the plan can only add cells of the last column (20 of the 400).
    before = p.sections[k - 1].coverage_after if k else ws.coverage(p.path[:1])
    assert p.coverage - before <= 20 / 400
