"""The package against the independent NumPy reference in ``reference.py``."""

import numpy as np
import pytest

import arnold_ccpp as ac

from . import reference as ref


@pytest.mark.parametrize("mode", ["exact", "fast"])
@pytest.mark.parametrize("heading", ["z", "x", "y"])
@pytest.mark.parametrize("integrator", ["heun", "rk4", "euler"])
@pytest.mark.parametrize("arnold_state", ["start", "fixed", (0.3, -1.2, 2.0)])
def test_short_trajectory_matches_numpy(heading, integrator, arnold_state, mode):
    robot = ac.ChaoticRobot(
        heading=heading, integrator=integrator, arnold_state=arnold_state, mode=mode
    )
    got = robot.states((1.0, 1.0), 200)
    want = ref.states(
        np.array([[1.0, 1.0]]), 200, heading=heading, integrator=integrator,
        arnold_state=arnold_state,
    )[:, 0]  # fmt: skip
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    if mode == "exact":
        # Exact mode follows the reference's operation order: equal bit for bit.
        assert np.array_equal(got, want)


def test_trajectory_is_the_position_columns_of_states():
    robot = ac.ChaoticRobot()
    assert np.array_equal(robot.trajectory((2.5, 5.0), 300), robot.states((2.5, 5.0), 300)[:, 3:])


def test_parameters_reach_the_core():
    robot = ac.ChaoticRobot(system=ac.Arnold(0.7, 0.9, 1.3), speed=2.0, step=0.05, mode="exact")
    got = robot.states((3.0, 4.0), 100)
    want = ref.states(np.array([[3.0, 4.0]]), 100, a=0.7, b=0.9, c=1.3, v=2.0, h=0.05)[:, 0]
    assert np.array_equal(got, want)


@pytest.fixture(scope="module")
def mapped_paths():
    robot = ac.ChaoticRobot()
    return [
        robot.trajectory(s, n)
        for s, n in [((1.0, 1.0), 800), ((8.0, 8.0), 400), ((0.0, 0.0), 1900)]
    ]


def test_map_matches_numpy(mapped_paths):
    ws = ac.Workplace(20.0, 15.0, 1.0)
    for raw in mapped_paths:
        assert np.array_equal(ws.compress(raw), ref.compress(raw, 20.0, 15.0))


@pytest.mark.parametrize("cell", [1.0, 0.5, 0.7, 3.0])
def test_coverage_matches_numpy(mapped_paths, cell):
    ws = ac.Workplace(20.0, 20.0, cell)
    for raw in mapped_paths:
        for path in (raw, ws.compress(raw)):  # raw paths leave Ω: outside points are ignored
            assert ws.coverage(path) == ref.coverage(path, 20.0, 20.0, cell)
            assert np.array_equal(
                ws.coverage_curve(path), ref.coverage_curve(path, 20.0, 20.0, cell)
            )
            assert np.array_equal(ws.visit_counts(path), ref.visit_counts(path, 20.0, 20.0, cell))


@pytest.mark.parametrize(
    "target", [(11.0, 11.0), (15.0, 16.0), (0.0, 0.0), (20.0, 20.0), (0.0, 20.0)]
)
def test_contraction_matches_numpy(mapped_paths, target):
    ws = ac.Workplace()
    for raw in mapped_paths:
        mapped = ws.compress(raw)
        got = ws.contraction(mapped, target)
        want, factors = ref.contract(mapped, target)
        np.testing.assert_allclose(got.path, want, rtol=0, atol=1e-12)
        assert got.factors == pytest.approx(factors, abs=0)
        assert tuple(got.path[0]) == target


def test_paper_contraction_example():
    """Fig. 13's setting: start (8, 8), n = 800, mapped, contracted onto (11, 11) and (15, 16).

    Coverage need not fall under a contraction (shrinking can split one cell's points into two), so
    the package is checked against the reference instead: the same mapped path and coverage, the
    same contracted paths (to rounding), factors and coverages.
    """
    ws = ac.Workplace()
    raw = ac.ChaoticRobot(mode="exact").trajectory((8.0, 8.0), 800)
    want_raw = ref.trajectory((8.0, 8.0), 800)
    assert np.array_equal(raw, want_raw)
    mapped, want_mapped = ws.compress(raw), ref.compress(want_raw, 20.0, 20.0)
    assert np.array_equal(mapped, want_mapped)
    assert ws.coverage(mapped) == ref.coverage(want_mapped)
    for target in [(11.0, 11.0), (15.0, 16.0)]:
        c = ws.contraction(mapped, target)
        want, factors = ref.contract(want_mapped, target)
        np.testing.assert_allclose(c.path, want, rtol=0, atol=1e-12)
        assert c.factors == pytest.approx(factors, abs=1e-15)
        assert ws.coverage(c.path) == ref.coverage(want)
        assert tuple(c.path[0]) == target


def test_fast_mode_changes_few_candidate_coverages():
    ws, starts = ac.Workplace(), ac.start_grid(0.0, 10.0, 0.5)
    exact = ac.build_candidates(ws, ac.ChaoticRobot(mode="exact"), starts)
    fast = ac.build_candidates(ws, ac.ChaoticRobot(mode="fast"), starts)

    def records(c):
        keys = zip(map(tuple, c.starts), c.horizons.tolist(), strict=True)
        return dict(zip(keys, c.coverage, strict=True))

    e, f = records(exact), records(fast)
    keys = e.keys() | f.keys()
    changed = sum(e.get(k) != f.get(k) for k in keys)
    assert changed <= 0.005 * len(keys)  # fast mode may change at most 0.5 %


def test_small_candidate_search_matches_numpy():
    robot = ac.ChaoticRobot(mode="exact")
    ws = ac.Workplace()
    starts = ac.start_grid(0.0, 10.0, 2.5)
    horizons = [300, 400, 600]
    cands = ac.build_candidates(ws, robot, starts, horizons, 0.30)
    want = ref.build_candidates(starts, horizons, 0.30)
    assert len(want) > 0, "the test needs some selected starts"
    assert len(want) < len(starts) * len(horizons), "the test needs some rejected starts"
    assert len(cands) == len(want)
    for i, (s, n, ms, me, cov) in enumerate(want):
        assert tuple(cands.starts[i]) == s
        assert cands.horizons[i] == n
        assert tuple(cands.mapped_starts[i]) == ms
        assert tuple(cands.mapped_ends[i]) == me
        assert cands.coverage[i] == cov


@pytest.mark.parametrize("radius", [0.3, 0.5, 1.7])
def test_footprint_coverage_matches_a_sampled_reference(radius):
    ws = ac.Workplace(12.0, 9.0, 1.0)
    path = ws.compress(ac.ChaoticRobot().trajectory((3.0, 3.0), 60))
    covered, ambiguous = ref.footprint_cells(path, radius, 12.0, 9.0, 1.0)
    assert not ambiguous.all()
    # Per-cell truth from the package: footprint coverage of the path with one cell at a time is
    # not exposed, so compare counts over the cells that are not ambiguous.
    got = ws.coverage(path, method="footprint", radius=radius) * ws.n_cells
    lo = (covered & ~ambiguous).sum()
    hi = (covered | ambiguous).sum()
    assert lo <= got <= hi


def test_segments_coverage_of_a_hand_worked_path():
    ws = ac.Workplace(4.0, 4.0, 1.0)
    path = np.array([[0.2, 0.1], [2.9, 1.3]])
    # y = 0.1 + (x - 0.2) * 1.2 / 2.7 reaches 1 at x = 2.225: cells (0,0), (1,0), (2,0), (2,1)
    assert ws.coverage(path) == 2 / 16
    assert ws.coverage(path, method="segments") == 4 / 16
    assert ws.coverage_curve(path, method="segments").tolist() == [1 / 16, 4 / 16]
