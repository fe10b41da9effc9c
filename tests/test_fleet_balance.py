"""Fleets balanced by measured time: cell moves between regions, the re-balancing loop, and the
planner that shares keyed candidate sets."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import keys
from arnold_ccpp.fleet import balance
from arnold_ccpp.fleet.fleet import sharing_candidates

from .test_fleet import KeyedStub, _connected

MASK = np.ones((6, 10), dtype=bool)


def _cells(regions: np.ndarray, r: int) -> set[tuple[int, int]]:
    return {(int(y), int(x)) for y, x in zip(*np.nonzero(regions == r), strict=True)}


def _halves() -> np.ndarray:
    lab = np.zeros(MASK.shape, dtype=np.int64)
    lab[:, 5:] = 1
    return lab


def _steps(cells: set[tuple[int, int]], sources: set[tuple[int, int]]) -> dict:
    """4-neighbour steps from ``sources`` through ``cells`` (its own breadth-first search)."""
    dist = {c: 0 for c in sources}
    todo = deque(sources)
    while todo:
        y, x = todo.popleft()
        for n in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
            if n in cells and n not in dist:
                dist[n] = dist[(y, x)] + 1
                todo.append(n)
    return dist


def test_transfer_hands_the_cells_nearest_the_other_region_and_keeps_both_connected() -> None:
    lab = _halves()
    seeds = [(0, 0), (5, 9)]
    out = balance.transfer(lab, MASK, 0, 1, 12, seeds)
    assert out is not None
    sizes = np.bincount(out.ravel(), minlength=2)
    assert sizes.tolist() == [30 - 12, 30 + 12]
    for r in (0, 1):
        assert _connected(_cells(out, r))
        assert out[seeds[r]] == r
    # The cells handed are those whose steps to region 1 less their steps to the seed are least.
    a, b = _cells(lab, 0), _cells(lab, 1)
    to_b, to_seed = _steps(a | b, b), _steps(a, {seeds[0]})
    moved = {c for c in a if out[c] == 1}
    kept = a - moved
    assert max(to_b[c] - to_seed[c] for c in moved) <= min(to_b[c] - to_seed[c] for c in kept)
    # Never the whole region, never its seed.
    out = balance.transfer(lab, MASK, 0, 1, 1000, seeds)
    assert out is not None and (out == 0).sum() >= 1 and out[seeds[0]] == 0


def test_transfer_from_side_by_side_seeds_still_hands_the_cells() -> None:
    # Seeds in neighbouring cells (robots parked side by side): every cell of region 0 is as
    # near region 1 as its seed, and the band along region 1 is handed instead.
    lab = np.zeros(MASK.shape, dtype=np.int64)
    lab[3:, :] = 1
    seeds = [(2, 4), (3, 4)]
    out = balance.transfer(lab, MASK, 0, 1, 10, seeds)
    assert out is not None
    assert np.bincount(out.ravel(), minlength=2).tolist() == [20, 40]
    for r in (0, 1):
        assert _connected(_cells(out, r)) and out[seeds[r]] == r


def test_even_areas_corrects_an_unequal_split() -> None:
    lab = np.zeros(MASK.shape, dtype=np.int64)
    lab[:, 8:] = 1  # 48 and 12 cells
    out = balance.even_areas(lab, MASK, [(0, 0), (5, 9)])
    assert np.bincount(out.ravel(), minlength=2).tolist() == [30, 30]
    for r in (0, 1):
        assert _connected(_cells(out, r))


def test_neighbours_are_the_adjacent_regions() -> None:
    lab = np.zeros(MASK.shape, dtype=np.int64)
    lab[:, 4:7] = 1
    lab[:, 7:] = 2
    assert balance.neighbours(lab, 0) == [1]
    assert balance.neighbours(lab, 1) == [0, 2]
    # A bridge joins two regions that do not touch.
    flat = np.array([[0, 9]])  # cell (0, 0) to cell (0, 9)
    assert balance.neighbours(lab, 0, flat) == [1, 2]


def test_rebalance_equalises_robots_of_different_speeds() -> None:
    # A model fleet: robot r takes rate[r] per cell of its region. Equal areas give robot 1
    # twice robot 0's time; moving cells by the measured rates equalises them to a cell.
    rate = np.array([1.0, 2.0])

    def times(plans):
        return np.array([rate[r] * n for r, n in enumerate(plans)])

    def replan(regions, robots):
        return [int((regions == r).sum()) for r in robots]

    lab = _halves()
    plans = [30, 30]
    regions, got, history = balance.rebalance(lab, MASK, [(0, 0), (5, 9)], plans, times, replan, 4)
    t = times(got)
    assert history[0] == 60.0 and history[-1] <= history[0]
    assert t.max() <= history[0]
    assert t.max() / t.min() <= (40 + 1) / 40  # 40 cells for robot 0, 20 for robot 1, to a cell
    assert sorted(np.unique(regions).tolist()) == [0, 1]
    for r in (0, 1):
        assert _connected(_cells(regions, r))


def test_rebalance_feeds_the_shortest_robot_when_the_longest_cannot_move() -> None:
    # Three strips; robot 2 (the longest) gets slower whenever replanned, robot 0 (the
    # shortest) does not touch it: only the moves from robot 1 into robot 0 help.
    lab = np.zeros(MASK.shape, dtype=np.int64)
    lab[:, 3:6] = 1
    lab[:, 6:] = 2
    seen = []

    def times(plans):
        return np.asarray(plans, dtype=float)

    def replan(regions, robots):
        seen.append(tuple(robots))
        return [1000.0 if r == 2 else float((regions == r).sum()) for r in robots]

    regions, got, _ = balance.rebalance(lab, MASK, [(0, 0), (0, 4), (0, 9)], [15.0, 18.0, 30.0],
                                        times, replan, 4)  # fmt: skip
    assert (0, 1) in seen  # a move from robot 1 into robot 0 was tried
    assert got[2] == 30.0 and (regions == 2).sum() == (lab == 2).sum()
    assert balance.score(np.asarray(got)) < balance.score(np.array([15.0, 18.0, 30.0]))


def test_rebalance_keeps_the_start_when_no_move_helps() -> None:
    def times(plans):
        return np.asarray(plans, dtype=float)

    def replan(regions, robots):
        return [100.0 for _ in robots]  # every replanned robot gets slower

    lab = _halves()
    regions, got, history = balance.rebalance(lab, MASK, [(0, 0), (5, 9)], [50.0, 30.0], times,
                                              replan, 3)  # fmt: skip
    assert (regions == lab).all() and got == [50.0, 30.0]
    assert len(history) == 4 and history[0] == 50.0


def test_fleet_plan_keeps_the_best_of_its_moves() -> None:
    ws = ac.Workplace(10.0, 6.0, 0.5)
    starts = [(0.25, 0.25), (0.85, 0.25), (9.75, 5.75)]
    area = ac.Fleet(3, KeyedStub(), rebalance=0).plan(ws, starts, key=1)
    lay = ac.Fleet(3, KeyedStub()).layout(ws, starts)
    assert (area.regions == lay.regions).all() and len(area.round_makespans) == 1
    res = ac.Fleet(3, KeyedStub(), rebalance=6).plan(ws, starts, key=1)
    ends = [float(np.hypot(*np.diff(p.path, axis=0).T).sum()) for p in res.plans]
    assert res.round_makespans[0] == pytest.approx(area.round_makespans[0])
    area_ends = [float(np.hypot(*np.diff(p.path, axis=0).T).sum()) for p in area.plans]
    assert balance.score(np.array(ends)) <= balance.score(np.array(area_ends))
    assert any(max(ends) == pytest.approx(m) for m in res.round_makespans)
    assert set(np.unique(res.regions).tolist()) == {0, 1, 2}
    for r in range(3):
        assert _connected(_cells(res.regions, r))
    # Each robot's plan is its planner's in its final region with its own key.
    stub = KeyedStub()
    for i in range(3):
        own = stub.plan(ws, res.starts[i], 0.99, key=keys.derive(keys.as_key(1), "fleet/robot", i),
                        region=res.regions == i)  # fmt: skip
        np.testing.assert_array_equal(res.plans[i].path, own.path)
    assert res.to_json_dict()["round_makespans"] == list(res.round_makespans)


def test_bad_rebalance_is_refused() -> None:
    with pytest.raises(ac.errors.ParameterError, match="rebalance"):
        ac.Fleet(2, KeyedStub(), rebalance=-1)


def test_shared_candidate_sets_give_the_planners_plans_bit_for_bit() -> None:
    ws = ac.Workplace(6.0, 4.0, 0.5)
    g = ac.Greedy(threads=1)
    shared = sharing_candidates(g)
    assert isinstance(shared, ac.Greedy) and shared.params() == g.params()
    key = keys.derive(keys.as_key(5), "fleet/robot", 0)
    assert shared.keyed_candidate_set(ws, key) is shared.keyed_candidate_set(ws, key)
    region = np.zeros(ws.shape, dtype=bool)
    region[:, :6] = True
    for r in (None, region):
        a = g.plan(ws, (1.0, 1.0), 0.95, key=key, region=r)
        b = shared.plan(ws, (1.0, 1.0), 0.95, key=key, region=r)
        assert np.asarray(a.path).tobytes() == np.asarray(b.path).tobytes()
        assert a.planner == b.planner
    assert sharing_candidates(shared) is shared
    stub = KeyedStub()
    assert sharing_candidates(stub) is stub


def test_first_conflict_skips_only_robots_that_cannot_conflict() -> None:
    # The box test must give the same first conflict as sampling every other robot.
    from arnold_ccpp.fleet import spacing

    # One robot drives along y = 0; three cross it at x = 5, 10, 15, at other times.
    paths = [spacing.timed(np.array([[0.0, 0.0], [20.0, 0.0]]), 1.0)]
    paths += [spacing.timed(np.array([[5.0 * i, -8.0], [5.0 * i, 8.0], [5.0 * i, 8.0]]), 1.0,
                            t0=2.0 * i) for i in (1, 2, 3)]  # fmt: skip
    me, others = paths[0], paths[1:]
    found = 0
    for t0 in np.linspace(-1.0, me.end + 1.0, 90):
        for width in (0.3, 2.0, 15.0):
            t = spacing._grid(t0, t0 + width, 0.05)
            pos = spacing.at(me, t)
            bad = np.zeros(len(t), dtype=bool)
            for o in others:
                bad |= np.hypot(*(spacing.at(o, t) - pos).T) < 1.0
            want = float(t[int(np.argmax(bad))]) if bad.any() else None
            assert spacing.first_conflict(me, others, 1.0, 0.05, t0, t0 + width) == want
            found += want is not None
    assert found > 10  # the windows do meet conflicts


def test_even_areas_lets_a_region_give_up_a_start_in_a_corridor() -> None:
    # A corridor (row 0) into a room: robot 1 is parked at the corridor's end, robot 0 next to
    # it; robot 1's region can only grow through robot 0's start cell.
    mask = np.zeros((5, 10), dtype=bool)
    mask[0, :] = True
    mask[1:, 5:] = True
    lab = np.where(mask, 0, -1).astype(np.int64)
    lab[0, :2] = 1
    out = balance.even_areas(lab, mask, [(0, 2), (0, 1)])
    sizes = np.bincount(out[out >= 0], minlength=2)
    assert abs(int(sizes[0]) - 15) <= 1 and abs(int(sizes[1]) - 15) <= 1, sizes
    assert ((out >= 0) == mask).all()
    for r in (0, 1):
        assert _connected(_cells(out, r))
    assert out[0, 2] == 1  # robot 0's start went to robot 1's region
