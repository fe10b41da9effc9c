"""Fleets of the greedy planner: each robot's keyed plan counts its own region's cells."""

from __future__ import annotations

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import keys
from arnold_ccpp.fleet import measures

from .test_fleet import _dense_closest

WS = ac.Workplace(8.0, 6.0, 0.5)
KEY = bytes(range(1, 33))


def test_one_robot_fleet_is_the_single_planner() -> None:
    g = ac.Greedy()
    res = ac.Fleet(1, g).plan(WS, [(4.0, 3.0)], 0.99, key=KEY)
    single = g.plan(WS, (4.0, 3.0), 0.99, key=keys.derive(KEY, "fleet/robot", 0))
    assert res.paths[0].tobytes() == np.asarray(single.path).tobytes()
    assert res.detours == (0,) and res.makespan == pytest.approx(single.path_length)


@pytest.fixture(scope="module")
def pair() -> tuple:
    f = ac.Fleet(2, ac.Greedy())
    return f, f.plan(WS, [(1.0, 1.0), (7.0, 5.0)], 0.99, key=KEY)


def test_greedy_fleet_covers_and_keeps_apart(pair) -> None:
    _, res = pair
    m = measures.measure(WS, res)
    assert m.union_coverage >= 0.99
    assert _dense_closest(list(res.paths), list(res.times), res.spacing / 50) >= res.spacing - 1e-6
    for i, p in enumerate(res.plans):
        # Each robot's own plan reaches the target over its region's cells.
        hit = (np.asarray(WS.visit_counts(p.path)) > 0) & (res.regions == i)
        assert hit.sum() / (res.regions == i).sum() >= 0.99


def test_greedy_fleet_is_reproducible_on_any_thread_count(pair) -> None:
    _, res = pair
    g1 = ac.Greedy(threads=1)
    again = ac.Fleet(2, g1, workers=1).plan(WS, [(1.0, 1.0), (7.0, 5.0)], 0.99, key=KEY)
    for a, b in zip(res.paths + res.times, again.paths + again.times, strict=True):
        assert a.tobytes() == b.tobytes()


def test_one_flipped_key_bit_changes_every_robot(pair) -> None:
    f, res = pair
    flipped = bytes([KEY[0] ^ 0x80]) + KEY[1:]
    other = f.plan(WS, [(1.0, 1.0), (7.0, 5.0)], 0.99, key=flipped)
    for a, b in zip(res.plans, other.plans, strict=True):
        n = min(len(a.path), len(b.path))
        assert not np.array_equal(np.asarray(a.path)[:n], np.asarray(b.path)[:n])


def test_greedy_fleet_patrols_its_regions_with_the_ages_strategy() -> None:
    # Each robot's patrol is the age-aware one over its own region: its rounds end when every
    # place of its region was visited again, so two rounds each cover the whole workplace
    # together; the robots keep their spacing at equal times.
    starts = [(1.0, 1.0), (7.0, 5.0)]
    res = ac.Fleet(2, ac.Greedy()).patrol(WS, starts, key=KEY, passes=2)
    assert all(r.planner["patrol"]["strategy"] == "ages" for r in res.patrols)
    for i, r in enumerate(res.patrols):
        assert len(r.passes) == 2 and all(p.status == "reached" for p in r.passes)
        own = res.regions == i
        # Every cell of the robot's region is visited in each of its rounds (an independent count
        # of the cells the round's rows touch).
        for info in r.passes:
            rows = np.asarray(r.path)[info.first_index : info.first_index + info.steps + 1]
            assert (np.asarray(WS.visit_counts(rows))[own] > 0).all()
    union = sum(np.asarray(WS.visit_counts(p)) > 0 for p in res.paths)
    assert (union > 0).all()
    assert _dense_closest(list(res.paths), list(res.times), res.spacing / 50) >= res.spacing - 1e-6


def test_an_ages_patrol_with_a_region_counts_only_its_places() -> None:
    region = np.zeros(WS.shape, dtype=bool)
    region[:, : WS.shape[1] // 2] = True  # the left half
    p = ac.patrol(WS, ac.Greedy(), (1.0, 1.0), key=KEY, passes=2, region=region)
    assert len(p.passes) == 2 and all(x.status == "reached" for x in p.passes)
    seen = np.asarray(WS.visit_counts(np.asarray(p.path))) > 0
    assert seen[region].all()
    # A round ends once the left half is visited again, well before the right half would be:
    # the robot may cross the right half but it is not asked to cover it.
    assert p.passes[0].coverage == 1.0
    with pytest.raises(ac.ParameterError, match="region"):
        ac.patrol(WS, ac.Greedy(), (1.0, 1.0), key=KEY, passes=1, region=region[:, :3])
    with pytest.raises(ac.ParameterError, match="region"):
        ac.patrol(WS, ac.Greedy(), (1.0, 1.0), key=KEY, passes=1, strategy="passes",
                  region=region)  # fmt: skip
    with pytest.raises(ac.ParameterError, match="region"):
        ac.patrol(WS, ac.Greedy(), (1.0, 1.0), key=KEY, passes=1,
                  region=np.zeros(WS.shape, dtype=bool))  # fmt: skip


def test_fleet_patrol_strategies() -> None:
    starts = [(1.0, 1.0), (7.0, 5.0)]
    res = ac.Fleet(2, ac.Greedy()).patrol(WS, starts, key=KEY, passes=1, strategy="passes")
    assert all(r.planner["patrol"]["strategy"] == "passes" for r in res.patrols)
    with pytest.raises(ac.ParameterError, match="strategy"):
        ac.Fleet(2, ac.Greedy()).patrol(WS, starts, key=KEY, passes=1, strategy="tour")
    with pytest.raises(ac.ParameterError, match="strategy = 'ages'"):
        ac.Fleet(2, ac.Sweep()).patrol(WS, starts, key=None, passes=1, strategy="ages")
