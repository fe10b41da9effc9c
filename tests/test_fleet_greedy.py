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
    assert (other.regions == res.regions).all()  # the split does not depend on the key
    for a, b in zip(res.plans, other.plans, strict=True):
        n = min(len(a.path), len(b.path))
        assert not np.array_equal(np.asarray(a.path)[:n], np.asarray(b.path)[:n])
