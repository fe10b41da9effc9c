"""Each metric against a small hand-worked case, and the baselines' invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import baselines as B
from arnold_ccpp import metrics as M


def test_resample_by_arc_length() -> None:
    # An L of length 2: (0, 0) → (1, 0) → (1, 1), with a repeated point that must not matter.
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    np.testing.assert_allclose(M.cumulative_length(path), [0.0, 1.0, 1.0, 2.0])
    s = M.resample(path, 0.5)
    np.testing.assert_allclose(s, [[0, 0], [0.5, 0], [1, 0], [1, 0.5], [1, 1]])
    np.testing.assert_allclose(M.resample(path, 0.75)[-1], [1.0, 0.5])  # 2 / 0.75: 3 samples
    np.testing.assert_array_equal(M.resample([[2.0, 3.0]], 0.1), [[2.0, 3.0]])


def test_visits_revisits_and_evenness() -> None:
    ws = ac.Workplace(2.0, 1.0, 1.0)
    # Samples in cells 0, 0, 1, 1, 0: visits 0, 1, 0 → counts [2, 1].
    samples = np.array([[0.2, 0.5], [0.7, 0.5], [1.2, 0.5], [1.7, 0.5], [0.5, 0.5]])
    visits = M.visit_sequence(ws, samples)
    np.testing.assert_array_equal(visits, [[0, 0], [1, 0], [0, 0]])
    revisits, cv = M.visit_stats(ws, visits)
    assert revisits == pytest.approx(1.5)  # 3 visits over 2 cells
    assert cv == pytest.approx(0.5 / 1.5)  # std [2, 1] = 0.5, mean 1.5
    # A 3-cell strip crossed once: every cell entered once, perfectly even; the far edge is in
    # the last cell.
    ws3 = ac.Workplace(3.0, 1.0, 1.0)
    visits = M.visit_sequence(ws3, M.resample([[0.0, 0.5], [3.0, 0.5]], 0.25))
    np.testing.assert_array_equal(visits[:, 0], [0, 1, 2])
    assert M.visit_stats(ws3, visits) == (1.0, 0.0)
    # Half the cells never entered: counts [1, 1, 0, 0] → cv = 0.5 / 0.5 = 1.
    ws4 = ac.Workplace(4.0, 1.0, 1.0)
    assert M.visit_stats(ws4, np.array([[0, 0], [1, 0]])) == (1.0, 1.0)


def test_transition_entropy() -> None:
    right, up = [1, 0], [0, 1]
    # Moves R R U R R U R R: pairs RR, RU, UR, RR, RU, UR, RR → H(pair) − H(first).
    moves = [right, right, up, right, right, up, right, right]
    visits = np.cumsum([[0, 0], *moves], axis=0)
    pairs = [3 / 7, 2 / 7, 2 / 7]
    firsts = [5 / 7, 2 / 7]

    def h(p: list[float]) -> float:
        return -sum(x * math.log2(x) for x in p)

    assert M.transition_entropy(visits) == pytest.approx(h(pairs) - h(firsts))
    # A straight line, or strictly alternating moves: the next move is fixed by the last.
    assert M.transition_entropy(np.cumsum([[0, 0], *[right] * 6], axis=0)) == 0.0
    assert M.transition_entropy(np.cumsum([[0, 0], *[right, up] * 4], axis=0)) == pytest.approx(0)
    assert M.transition_entropy(np.array([[0, 0], [1, 0]])) == 0.0


def test_hit_rates_hand_worked() -> None:
    # Samples at the centres of a 4 × 1 strip, bouncing: cells 0 1 2 3 2 1 0 1 2 3, look-ahead 1.
    ws = ac.Workplace(4.0, 1.0, 1.0)
    cells = [0, 1, 2, 3, 2, 1, 0, 1, 2, 3]
    samples = np.column_stack([np.array(cells) + 0.5, np.full(10, 0.5)])
    velocity, markov, n = M.hit_rates(ws, samples, 1)
    assert n == 8  # t = 1 .. 8
    # Constant velocity misses only at the two turns (t = 3 and t = 6).
    assert velocity == pytest.approx(6 / 8)
    # Markov, learning (c[t-1], c[t]) before guessing at t: only t = 6 hits (0 was followed by 1
    # at t = 1); t = 7 and 8 pick the latest of two tied successors and miss.
    assert markov == pytest.approx(1 / 8)
    # A straight line: velocity always right, Markov never (no cell is seen twice).
    line = np.column_stack([np.arange(40) * 0.25 + 0.1, np.full(40, 0.5)])
    v, m, _ = M.hit_rates(ac.Workplace(10.0, 1.0, 1.0), line, 4)
    assert (v, m) == (1.0, 0.0)
    assert M.hit_rates(ws, samples[:2], 1) == (0.0, 0.0, 0)


def test_measure_cuts_at_the_target() -> None:
    ws = ac.Workplace(2.0, 1.0, 1.0)
    path = [[0.5, 0.5], [1.5, 0.5], [0.5, 0.5], [1.5, 0.5]]
    m = M.measure(ws, path, planner="back and forth", target=0.9, lyapunov=0.1)
    assert (m.coverage, m.iterations, m.length) == (1.0, 3, 3.0)
    assert (m.iterations_to_target, m.length_to_target) == (1, 1.0)
    np.testing.assert_array_equal(m.curve_coverage, [0.5, 1.0, 1.0, 1.0])
    np.testing.assert_array_equal(m.curve_length, [0.0, 1.0, 2.0, 3.0])
    # Visits counted on the part up to the target: cells 0 then 1, once each.
    assert (m.revisits, m.evenness_cv) == (1.0, 0.0)
    assert m.row()["planner"] == "back and forth" and m.reached and m.lyapunov == 0.1
    never = M.measure(ws, [[0.5, 0.5], [0.6, 0.5]], target=0.9)
    assert never.iterations_to_target is None and not never.reached
    assert never.length_to_target is None and never.lyapunov is None
    with pytest.raises(ac.ParameterError, match="workplace"):
        M.measure(ws, [[0.5, 0.5], [2.5, 0.5]])
    with pytest.raises(TypeError):
        M.measure("20x20", path)  # type: ignore[arg-type]


def test_generator_lyapunov_is_a_weighted_mean() -> None:
    robot = ac.ChaoticRobot()
    cache = {(1.0, 2.0, 0.0): 0.1, (3.0, 4.0, 0.0): 0.3}
    got = M.generator_lyapunov(robot, [(1.0, 2.0), (3.0, 4.0)], [1, 3], cache=cache)
    assert got == pytest.approx((0.1 + 3 * 0.3) / 4)
    assert M.flow_state(ac.ChaoticRobot(arnold_state="fixed"), (1.0, 2.0)) == (4.0, 3.5, 0.0)
    # Computed: positive from the paper's state (+0.0955 from (4, 3.5, 0),
    # docs/conventions.md#model).
    fixed = ac.ChaoticRobot(arnold_state="fixed")
    assert 0.03 < M.generator_lyapunov(fixed, [(0.0, 0.0)]) < 0.2
    with pytest.raises(ac.ParameterError):
        M.generator_lyapunov(robot, [(1.0, 2.0)], [0.0], cache=cache)


def test_boustrophedon_sweeps_lanes_from_the_nearest_corner() -> None:
    ws = ac.Workplace(3.0, 2.0, 1.0)
    lanes = B.sweep_lanes(ws, (2.5, 1.9))
    # Mirrored to start in the top-right corner: lanes y = 1.5 then 0.5, x from 2.5 to 0.5.
    np.testing.assert_allclose(lanes, [[2.5, 1.9], [2.5, 1.5], [0.5, 1.5], [0.5, 0.5], [2.5, 0.5]])
    path = B.boustrophedon(ws, (0.5, 0.5), step=0.1, target=None)
    assert ws.coverage(path) == 1.0
    steps = np.hypot(*np.diff(path, axis=0).T)
    assert np.all(steps <= 0.1 + 1e-12) and np.mean(np.isclose(steps, 0.1)) > 0.9
    cut = B.boustrophedon(ws, (0.5, 0.5), step=0.1, target=0.5)
    assert ws.coverage(cut) == 0.5 and ws.coverage(cut[:-1]) < 0.5


def test_random_walk_is_inside_at_constant_speed_and_seeded() -> None:
    ws = ac.Workplace(5.0, 5.0, 1.0)
    a = B.random_walk(ws, (2.5, 2.5), speed=2.0, step=0.1, seed=7, target=None, max_iterations=5000)
    assert a.shape == (5001, 2)  # 5000 iterations
    assert np.all((a >= 0) & (a <= 5.0))
    steps = np.hypot(*np.diff(a, axis=0).T)
    assert np.all(steps <= 0.2 + 1e-12)
    assert np.mean(np.isclose(steps, 0.2)) > 0.95  # shorter only where a wall folds the step
    b = B.random_walk(ws, (2.5, 2.5), speed=2.0, step=0.1, seed=7, target=None, max_iterations=5000)
    np.testing.assert_array_equal(a, b)
    c = B.random_walk(ws, (2.5, 2.5), seed=7, target=0.5)
    assert ws.coverage(c) >= 0.5 > ws.coverage(c[:-1])


def test_fold_is_a_mirror() -> None:
    ws = ac.Workplace(2.0, 4.0, 1.0)
    u = np.array([-0.5, 0.5, 1.5, 2.5, 3.5])
    folded = ws.fold(np.column_stack([u, u + 4.0]))
    np.testing.assert_allclose(folded[:, 0], [0.5, 0.5, 1.5, 1.5, 0.5])
    np.testing.assert_allclose(folded[:, 1], [3.5, 3.5, 2.5, 1.5, 0.5])


def test_cell_xy_is_the_cell_coverage_counts() -> None:
    # The far edge belongs to the last cell, as in coverage; each point's cell holds it.
    ws = ac.Workplace(3.0, 2.0, 1.0)
    pts = np.array([[0.0, 0.0], [2.999, 1.5], [3.0, 2.0], [1.0, 1.0]])
    xy = M.cell_xy(ws, pts)
    np.testing.assert_array_equal(xy, [[0, 0], [2, 1], [2, 1], [1, 1]])
    for (ix, iy), p in zip(xy, pts, strict=True):
        counts = ws.visit_counts(p[None, :])
        assert counts[iy, ix] == 1 and counts.sum() == 1
