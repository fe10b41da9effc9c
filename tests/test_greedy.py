"""Selection strategies of plan_coverage: invariants of every strategy, the greedy cut, candidate
sets that mix headings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import arnold_ccpp as ac

WS = ac.Workplace(20.0, 20.0, 1.0)
ROBOT = ac.ChaoticRobot()


@pytest.fixture(scope="module")
def mixed() -> ac.CandidateSet:
    """A small set with headings z and x: 121 starts, horizons 100–300, no threshold."""
    return ac.build_candidates(
        WS, ROBOT, ac.start_grid(0, 10, 1.0), (100, 200, 300), 0.0, headings=("z", "x")
    )


def robot_step_bound(robot: ac.ChaoticRobot, raw: np.ndarray, factors: tuple[float, float]):
    """Per axis, the longest step a section can make: the robot's step v·h, stretched by the Map
    of its raw trajectory and shrunk by the contraction."""
    span = raw.max(axis=0) - raw.min(axis=0)
    vh = robot.speed * robot.step
    return np.asarray(factors) * vh * np.array([WS.width, WS.height]) / span


def check_invariants(p: ac.Plan) -> None:
    path = p.path
    assert path.shape == (p.iterations + 1, 2)
    assert tuple(path[0]) == tuple(p.parameters["start"])
    # Inside the workplace.
    assert np.all(path >= 0) and np.all(path[:, 0] <= WS.width) and np.all(path[:, 1] <= WS.height)
    # Coverage never decreases, and the report agrees with the path.
    curve = WS.coverage_curve(path)
    assert np.all(np.diff(curve) >= 0)
    assert curve[-1] == p.coverage
    if p.reached_at is not None:
        assert curve[p.reached_at] >= p.target > curve[p.reached_at - 1]
    assert sum(s.used for s in p.sections) == p.iterations
    prev = 0.0
    for k, s in enumerate(p.sections):
        end = s.first_index + s.used
        # Joins are exact: each section starts on the previous end, bit for bit.
        assert tuple(path[s.first_index]) == s.onto
        if k + 1 < len(p.sections):
            nxt = p.sections[k + 1]
            assert nxt.first_index == end
            assert nxt.onto == tuple(path[end])
        assert s.coverage_after >= prev
        prev = s.coverage_after
        # The section is its record regenerated with the record's own heading, Mapped,
        # contracted onto the previous end and cut after `used` iterations.
        r = dataclasses.replace(ROBOT, heading=s.heading)
        raw = r.trajectory(s.raw_start, s.n)
        expect = WS.contract(WS.compress(raw), s.onto)[: s.used + 1]
        np.testing.assert_array_equal(path[s.first_index : end + 1], expect)
        # Continuous: consecutive points within the robot's step after Map and contraction.
        steps = np.abs(np.diff(path[s.first_index : end + 1], axis=0))
        assert np.all(steps <= robot_step_bound(r, raw, s.factors) + 1e-9)


@pytest.mark.parametrize("selection", ["nearest", "greedy"])
def test_each_strategy_keeps_the_invariants(mixed: ac.CandidateSet, selection: str) -> None:
    p = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.7, mixed, selection=selection, k=40)
    assert p.status == "reached"
    assert p.parameters["selection"] == selection
    check_invariants(p)


def test_greedy_cuts_sections_and_ends_them_off_the_walls(mixed: ac.CandidateSet) -> None:
    p = ac.plan_coverage(WS, ROBOT, (3.0, 15.0), 0.8, mixed, selection="greedy", k=40, margin=1.0)
    check_invariants(p)
    cut = [s for s in p.sections[:-1] if s.used < s.n]
    assert cut, "no section was cut"
    for s in cut:
        end = p.path[s.first_index + s.used]
        assert 1.0 <= end[0] <= 19.0 and 1.0 <= end[1] <= 19.0
        assert s.used >= 10  # min_section
    assert {s.heading for s in p.sections} <= {"x", "z"}


def test_greedy_without_cut_appends_whole_candidates(mixed: ac.CandidateSet) -> None:
    for scoring in ("length", "iterations", "mixed"):
        p = ac.plan_coverage(
            WS, ROBOT, (10.0, 10.0), 0.6, mixed, selection="greedy", k=20, cut=False,
            scoring=scoring,
        )  # fmt: skip
        check_invariants(p)
        assert all(s.used == s.n for s in p.sections)
        assert p.parameters["greedy"]["scoring"] == scoring


def test_greedy_beats_nearest_on_the_same_set(mixed: ac.CandidateSet) -> None:
    kw = {"target": 0.8, "candidates": mixed, "max_iterations": 50_000}
    near = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), selection="nearest", **kw)
    greedy = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), selection="greedy", **kw)
    assert greedy.reached_at is not None
    assert near.reached_at is None or greedy.reached_at < near.reached_at


def test_greedy_is_the_default_and_nearest_appends_whole_candidates(
    mixed: ac.CandidateSet,
) -> None:
    z_only = ac.build_candidates(WS, ROBOT, ac.start_grid(0, 10, 1.0), (100, 200, 300), 0.0)
    default = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.5, z_only)
    assert default.parameters["selection"] == "greedy" and default.planner["name"] == "greedy"
    assert default == ac.Greedy(ROBOT, candidates=z_only).plan(WS, (10.0, 10.0), 0.5)
    p = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.5, z_only, selection="nearest")
    assert p.parameters["selection"] == "nearest" and "greedy" not in p.parameters
    assert all(s.used == s.n and s.heading == "z" for s in p.sections)
    report = p.to_json_dict()
    assert report["sections"][0]["used"] == p.sections[0].n
    assert report["sections"][0]["heading"] == "z"


def test_concat_candidates_keeps_records_and_headings() -> None:
    starts = ac.start_grid(0, 10, 2.0)
    z = ac.build_candidates(WS, ROBOT, starts, (100, 200), 0.0)
    x = ac.build_candidates(WS, dataclasses.replace(ROBOT, heading="x"), starts, (100, 200), 0.0)
    both = ac.concat_candidates(z, x)
    assert len(both) == len(z) + len(x)
    assert both.n_starts == z.n_starts + x.n_starts
    assert both.heading_set == ("x", "z")
    assert list(both.headings) == ["z"] * len(z) + ["x"] * len(x)
    np.testing.assert_array_equal(both.mapped_starts, np.vstack([z.mapped_starts, x.mapped_starts]))
    assert both.records.headings == "z" * len(z) + "x" * len(x)
    same = ac.build_candidates(WS, ROBOT, starts, (100, 200), 0.0, headings=("z", "x"))
    np.testing.assert_array_equal(same.mapped_ends, both.mapped_ends)
    assert same.params()["headings"] == ["x", "z"]
    with pytest.raises(ac.ParameterError, match="more than the heading"):
        ac.concat_candidates(z, ac.build_candidates(WS, dataclasses.replace(ROBOT, speed=2.0),
                                                    starts, (100, 200), 0.0))  # fmt: skip
    with pytest.raises(ac.ParameterError, match="workplaces"):
        ac.concat_candidates(
            z, ac.build_candidates(ac.Workplace(10, 10), ROBOT, starts, (100, 200), 0.0)
        )
    with pytest.raises(ac.ParameterError, match="horizons"):
        ac.concat_candidates(z, ac.build_candidates(WS, ROBOT, starts, (100, 300), 0.0))
    with pytest.raises(ac.ParameterError, match="distinct"):
        ac.build_candidates(WS, ROBOT, starts, (100,), 0.0, headings=("z", "z"))
    with pytest.raises(TypeError):
        ac.build_candidates(WS, ROBOT, starts, (100,), 0.0, headings="zx")


def test_max_section_bounds_the_sections_and_is_named_when_wrong(mixed: ac.CandidateSet) -> None:
    p = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.7, mixed, selection="greedy", k=40,
                         max_section=25)  # fmt: skip
    check_invariants(p)
    assert all(s.used <= 25 for s in p.sections)
    assert any(s.used == 25 for s in p.sections), "the limit never bound: the test proves nothing"
    assert p.parameters["greedy"]["max_section"] == 25
    with pytest.raises(ac.ParameterError, match=r"max_section.*-3.*>= 1"):
        ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.5, mixed, selection="greedy", max_section=-3)
    with pytest.raises(ac.ParameterError, match=r"max_section.*4.*>= 10"):
        ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.5, mixed, selection="greedy", max_section=4)


def test_sets_without_stored_bounds_plan_the_same_path(mixed: ac.CandidateSet) -> None:
    # A set made from arrays (or unpickled) has no raw bounds, so the planner integrates each
    # record to its horizon to find them; a set from the search (or concat_candidates) stored
    # them and integrates only what the greedy scores. Both give the same plan, bit for bit.
    import pickle

    by_hand = ac.CandidateSet(
        starts=mixed.starts, horizons=mixed.horizons, mapped_starts=mixed.mapped_starts,
        mapped_ends=mixed.mapped_ends, coverage=mixed.coverage, robot=mixed.robot,
        workplace=mixed.workplace, threshold=mixed.threshold,
        search_horizons=mixed.search_horizons, n_starts=mixed.n_starts, headings=mixed.headings,
    )  # fmt: skip
    kw = {"selection": "greedy", "k": 40}
    want = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.8, mixed, **kw)
    assert want.status == "reached"
    for cands in (by_hand, pickle.loads(pickle.dumps(mixed))):
        got = ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.8, cands, **kw)
        np.testing.assert_array_equal(got.path, want.path)
        assert [s.used for s in got.sections] == [s.used for s in want.sections]


def test_robot_check_allows_the_heading_to_differ_only_for_mixed_sets(mixed) -> None:
    x_robot = dataclasses.replace(ROBOT, heading="x")
    p = ac.plan_coverage(WS, x_robot, (10.0, 10.0), 0.3, mixed, selection="greedy", k=10)
    assert p.status == "reached"
    z_only = ac.build_candidates(WS, ROBOT, ac.start_grid(0, 10, 2.0), (100,), 0.0)
    with pytest.raises(ac.ParameterError, match="different robot"):
        ac.plan_coverage(WS, x_robot, (10.0, 10.0), 0.3, z_only)
    with pytest.raises(ac.ParameterError, match="different robot"):
        ac.plan_coverage(WS, dataclasses.replace(ROBOT, step=0.05), (10.0, 10.0), 0.3, mixed)


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [
        ({"selection": "best"}, ac.ParameterError),
        ({"k": 0}, ac.ParameterError),
        ({"min_section": 0}, ac.ParameterError),
        ({"scoring": "area"}, ac.ParameterError),
        ({"iteration_cost": -1.0}, ac.ParameterError),
        ({"margin": -0.5}, ac.ParameterError),
        ({"cut": "yes"}, TypeError),
        ({"k": 2.5}, TypeError),
        ({"max_section": 0}, ac.ParameterError),
        ({"max_section": 9}, ac.ParameterError),  # below min_section (10)
        ({"max_section": 1.5}, TypeError),
    ],
)
def test_bad_greedy_parameters(mixed: ac.CandidateSet, kwargs: dict, error: type) -> None:
    with pytest.raises(error):
        ac.plan_coverage(WS, ROBOT, (10.0, 10.0), 0.5, mixed, **{"selection": "greedy", **kwargs})


def test_headings_are_validated() -> None:
    z = ac.build_candidates(WS, ROBOT, ac.start_grid(0, 10, 5.0), (100,), 0.0)
    with pytest.raises(ac.ParameterError, match="headings"):
        dataclasses.replace(z, headings=np.array(["q"] * len(z)))
    with pytest.raises(ac.ParameterError, match="one per record"):
        dataclasses.replace(z, headings=np.array(["z"]))


# Regions: per-cell weights in the greedy's score ------------------------------------------------

REGION_WS = ac.Workplace(10.0, 10.0, 0.5)


def _region_coverage(ws, path, region):
    """Fraction of the region's cells the path visits (independent of the planner's count)."""
    seen = ws.visit_counts(path) > 0
    return np.count_nonzero(seen & region) / np.count_nonzero(region)


def _left_half(ws):
    ny, nx = ws.shape
    region = np.zeros((ny, nx), dtype=bool)
    region[:, : nx // 2] = True
    return region


def test_a_region_of_every_cell_is_the_plain_plan_bit_for_bit():
    g = ac.Greedy()
    plain = g.plan(REGION_WS, (5.0, 5.0), 0.9)
    every = g.plan(REGION_WS, (5.0, 5.0), 0.9, region=np.ones(REGION_WS.shape, dtype=bool))
    assert plain.path.tobytes() == every.path.tobytes()
    assert (plain.coverage, plain.iterations) == (every.coverage, every.iterations)


def test_a_region_plan_reaches_its_target_over_the_region_and_stops_there():
    region = _left_half(REGION_WS)
    p = ac.Greedy().plan(REGION_WS, (7.5, 5.0), 0.95, region=region)
    assert p.status == "reached"
    got = _region_coverage(REGION_WS, p.path, region)
    assert got >= 0.95 and p.coverage == pytest.approx(got, abs=1e-12)
    # The stop is measured over the region: one point before reaching, it was below the target.
    assert _region_coverage(REGION_WS, p.path[: p.reached_at], region) < 0.95
    # The cells outside never count: the whole workplace is far from covered when it stops.
    assert REGION_WS.coverage(p.path) < 0.8


def test_cells_outside_the_region_weigh_nothing():
    # A region of one corner block: the plan covers it and its coverage ignores every other cell,
    # however many of them the path crosses on its way.
    ny, nx = REGION_WS.shape
    region = np.zeros((ny, nx), dtype=bool)
    region[:4, :4] = True
    p = ac.Greedy().plan(REGION_WS, (8.0, 8.0), 1.0, region=region)
    assert p.status == "reached" and p.coverage == 1.0
    assert _region_coverage(REGION_WS, p.path, region) == 1.0
    # Most sections end once the block is covered: far fewer cells than the workplace has.
    assert np.count_nonzero(REGION_WS.visit_counts(p.path)) < REGION_WS.n_cells


def test_an_empty_region_is_reached_at_once():
    p = ac.Greedy().plan(REGION_WS, (5.0, 5.0), 0.9, region=np.zeros(REGION_WS.shape, dtype=bool))
    assert p.iterations == 0 and p.coverage == 1.0


@pytest.mark.parametrize(
    "bad",
    [
        np.ones((3, 3), dtype=bool),
        np.ones(REGION_WS.shape, dtype=np.int64),
        np.ones(REGION_WS.shape[::-1] + (1,), dtype=bool),
        [[True]],
    ],
)
def test_a_bad_region_names_the_parameter(bad):
    with pytest.raises(ac.ParameterError, match="invalid region.*bool array of shape"):
        ac.Greedy().plan(REGION_WS, (5.0, 5.0), 0.9, region=bad)


def test_a_region_on_a_map_counts_its_reachable_cells_and_stays_collision_free():
    import os

    path = os.path.join(os.path.dirname(__file__), "data", "maps", "l_room", "map.yaml")
    ws = ac.Workplace.from_ros_map(path, cell=0.5, robot_radius=0.2)
    region = _left_half(ws)
    p = ac.Greedy().plan(ws, None, 0.95, region=region)
    assert ws.is_collision_free(p.path)
    # Over region ∩ reachable (the plain plan's counted cells, found by a plan to 100 %).
    reach = ws.visit_counts(ac.Greedy().plan(ws, None, 1.0).path) > 0
    counted = region & reach
    got = np.count_nonzero((ws.visit_counts(p.path) > 0) & counted) / np.count_nonzero(counted)
    assert p.status == "reached" and got >= 0.95
    assert p.coverage == pytest.approx(got, abs=1e-12)
