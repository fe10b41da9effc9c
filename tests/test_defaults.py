"""Defaults chosen from the workplace: the auto threshold, the named sets and the guards."""

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import defaults

ROBOT = ac.ChaoticRobot()
COARSE = ac.start_grid(0, 10, 0.25)  # 41 x 41 starts: the searches take a fraction of a second


@pytest.mark.parametrize("shape", [(20.0, 20.0, 1.0), (50.0, 50.0, 1.0), (7.0, 13.0, 1.0)])
def test_auto_threshold_keeps_the_stated_share(shape):
    ws = ac.Workplace(*shape)
    thr = defaults.auto_threshold(ws, ROBOT, COARSE)
    first = ac.build_candidates(ws, ROBOT, COARSE, [800], 0.0).coverage
    kept = np.count_nonzero(first >= thr)
    # at least the share asked for, and the threshold is a coverage some start reaches
    assert kept >= defaults.KEEP_FRACTION * len(first)
    assert thr in first
    # one step higher would keep less than the share
    assert np.count_nonzero(first > thr) < defaults.KEEP_FRACTION * len(first)


def test_the_paper_threshold_is_the_share_on_the_paper_workplace():
    # 0.40 keeps about 70 % of the paper's grid on its workplace: the rule the auto set extends
    first = ac.build_candidates(ac.Workplace(), ROBOT, None, [800], 0.0).coverage
    assert abs(np.mean(first >= 0.40) - defaults.KEEP_FRACTION) < 0.01


def test_paper_by_name_is_algorithm_1_as_published():
    ws = ac.Workplace()
    named = defaults.named_candidates("paper", ws, ROBOT, "nearest", starts=COARSE)
    direct = ac.build_candidates(ws, ROBOT, COARSE)
    assert named.threshold == ac.PAPER_THRESHOLD
    assert named.search_horizons == ac.PAPER_HORIZONS
    np.testing.assert_array_equal(named.coverage, direct.coverage)
    np.testing.assert_array_equal(named.starts, direct.starts)


def test_auto_for_greedy_is_the_greedy_set():
    ws = ac.Workplace(30.0, 10.0, 1.0)
    auto = ac.auto_candidates(ws, ROBOT, "greedy", starts=COARSE)
    greedy = ac.greedy_candidates(ws, ROBOT, COARSE)
    assert auto.heading_set == greedy.heading_set == ("x", "z")
    np.testing.assert_array_equal(auto.coverage, greedy.coverage)


def test_overrides_replace_the_named_sets_parameters():
    ws = ac.Workplace()
    c = defaults.named_candidates(
        "greedy", ws, ROBOT, starts=COARSE, horizons=[100, 300], headings=["z"], threshold=0.1
    )
    assert c.search_horizons == (100, 300) and c.heading_set == ("z",) and c.threshold == 0.1
    auto = defaults.named_candidates("auto", ws, ROBOT, "nearest", starts=COARSE, horizons=[900])
    assert auto.threshold == defaults.auto_threshold(ws, ROBOT, COARSE, 900)
    with pytest.raises(ac.ParameterError, match="candidates"):
        defaults.named_candidates("mine", ws, ROBOT)


def test_guards_grow_with_the_workplace():
    small, big = ac.Workplace(20, 20, 1), ac.Workplace(200, 200, 1)
    assert defaults.max_sections_for(small) == defaults.BASE_MAX_SECTIONS
    assert defaults.max_sections_for(big) == 40_000 // 4
    assert defaults.max_iterations_for(small) == defaults.BASE_MAX_ITERATIONS
    assert defaults.max_iterations_for(big) == 100 * 40_000
    huge = ac.Workplace(4000, 4000, 1)
    assert defaults.max_iterations_for(huge) <= ac.robot.DEFAULT_MAX_POINTS // 2


@pytest.mark.parametrize(
    ("shape", "selection"),
    [
        ((5.0, 5.0, 1.0), "greedy"),
        ((7.0, 13.0, 1.0), "greedy"),
        ((20.0, 20.0, 0.5), "greedy"),
        ((5.0, 5.0, 1.0), "nearest"),
        ((50.0, 50.0, 1.0), "nearest"),
        ((80.0, 30.0, 1.0), "nearest"),
    ],
)
def test_defaults_reach_the_target_without_tuning(shape, selection):
    # the paper's threshold leaves 50 x 50 and 80 x 30 cells with an empty set; the defaults
    # reach 90 % there (the larger greedy cases are in benches/bench_defaults.py)
    ws = ac.Workplace(*shape)
    p = ac.plan_coverage(ws, ROBOT, (ws.width / 2, ws.height / 2), 0.90, selection=selection)
    assert p.status == "reached" and p.coverage >= 0.90
