"""The ages strategy of patrols: keyed reproducibility, collision-free on every test map, bounded
waits on a small room (walls and corners included), priorities that shorten waits."""

import os

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import surveillance
from arnold_ccpp.patrol import pass_time
from arnold_ccpp.patrol import patrol as run_patrol

MAPS = os.path.join(os.path.dirname(__file__), "data", "maps")
KEY = bytes(range(7, 39))
ROOM = ac.Workplace(8.0, 8.0, 1.0)
START = (4.0, 4.0)


def flip(raw, bit=0):
    b = bytearray(raw)
    b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


@pytest.fixture(scope="module")
def greedy():
    return ac.Greedy()


@pytest.mark.parametrize("surprise", [0.0, 0.6])
def test_same_key_same_patrol_and_one_flipped_bit_another(greedy, surprise):
    T = pass_time(ROOM, START, 1.0)
    run = lambda key: run_patrol(ROOM, greedy, START, key=key, duration=2 * T, surprise=surprise)  # noqa: E731
    a, b, c = run(KEY), run(KEY), run(flip(KEY, 77))
    assert np.array_equal(a.path, b.path)
    n = min(len(a.path), len(c.path), 300)
    assert not np.array_equal(a.path[:n], c.path[:n])
    assert a.planner["patrol"] == {"strategy": "ages", "surprise": surprise, "priority": False}


def test_surprise_changes_the_patrol(greedy):
    T = pass_time(ROOM, START, 1.0)
    calm = run_patrol(ROOM, greedy, START, key=KEY, duration=T, surprise=0.0)
    wild = run_patrol(ROOM, greedy, START, key=KEY, duration=T, surprise=1.0)
    n = min(len(calm.path), len(wild.path))
    assert not np.array_equal(calm.path[:n], wild.path[:n])


def _corners_and_walls(ws):
    ny, nx = ws.shape
    m = np.zeros((ny, nx), dtype=bool)
    m[0, :] = m[-1, :] = m[:, 0] = m[:, -1] = True
    return m


def test_an_ages_patrol_on_a_small_room_never_leaves_a_place_waiting_past_its_bound(greedy):
    # The stated bound: no place waits longer than 2 T (T = places · cell / speed, about one
    # sweep pass), here over 8 T, with the corners and walls checked on their own.
    T = pass_time(ROOM, START, 1.0)
    p = run_patrol(ROOM, greedy, START, key=KEY, duration=8 * T)
    m = p.measures(ROOM)
    g = surveillance.cell_graph(ROOM, START)
    assert m.unvisited == 0
    assert m.worst_idleness <= 2.0 * T
    edge = _corners_and_walls(ROOM).reshape(-1)[g.cells]
    assert edge.sum() == 28 and m.worst_gap[edge].max() <= 2.0 * T
    ny, nx = ROOM.shape
    corners = np.isin(g.cells, [0, nx - 1, (ny - 1) * nx, ny * nx - 1])
    assert corners.sum() == 4 and m.worst_gap[corners].max() <= 2.0 * T
    # Every round visits every place.
    assert all(q.coverage == 1.0 for q in p.passes[:-1]) and len(p.passes) >= 5


def test_an_ages_patrol_on_a_map_room_bounds_waits_at_walls(greedy):
    ws = ac.Workplace.from_ros_map(os.path.join(MAPS, "l_room", "map.yaml"), cell=0.5,
                                   robot_radius=0.2)  # fmt: skip
    s = ws.default_start()
    T = pass_time(ws, s, 1.0)
    p = run_patrol(ws, greedy, s, key=KEY, duration=4 * T)
    assert ws.is_collision_free(p.path)
    m = p.measures(ws)
    assert m.unvisited == 0 and m.worst_idleness <= 2.5 * T


def test_priorities_shorten_the_weighted_places_waits(greedy):
    T = pass_time(ROOM, START, 1.0)
    ny, nx = ROOM.shape
    prio = np.ones((ny, nx))
    prio[5:8, 0:3] = 4.0  # a 3 x 3 block in a corner, far from the start
    p = run_patrol(ROOM, greedy, START, key=KEY, duration=8 * T, priority=prio)
    g = surveillance.cell_graph(ROOM, START)
    gaps = p.visits(ROOM).gaps()
    hot = prio.reshape(-1)[g.cells] == 4.0
    mean = lambda sel: np.mean(np.concatenate([gaps[i] for i in np.flatnonzero(sel)]))  # noqa: E731
    # A priority-4 place is due after 1/16 of the due time and weighs 16 times more, so it waits
    # about a quarter as long (0.26-0.34 over 8 keys on this room, docs/patrol.md); 0.4 leaves
    # room for the key.
    assert mean(hot) <= 0.4 * mean(~hot)
    # Priority 1 everywhere is the plain patrol, bit for bit.
    plain = run_patrol(ROOM, greedy, START, key=KEY, duration=2 * T)
    ones = run_patrol(ROOM, greedy, START, key=KEY, duration=2 * T, priority=np.ones((ny, nx)))
    assert np.array_equal(plain.path, ones.path)
    # The same block given as a polygon: the same priorities.
    poly = [([(0.0, 5.0), (3.0, 5.0), (3.0, 8.0), (0.0, 8.0)], 4.0)]
    from arnold_ccpp.patrol import priority_grid

    assert np.array_equal(priority_grid(ROOM, poly), prio)
    assert priority_grid(ROOM, [((0.5, 7.5), 4.0)])[7, 0] == 4.0


def _test_maps():
    import glob

    out = sorted(glob.glob(os.path.join(MAPS, "**", "map.yaml"), recursive=True))
    return [pytest.param(p, id=os.path.basename(os.path.dirname(p))) for p in out]


@pytest.mark.parametrize("path", _test_maps())
def test_ages_patrols_on_every_test_map_are_collision_free_and_continuous(path, greedy):
    ws = ac.Workplace.from_ros_map(path, cell=0.5, robot_radius=0.2)
    s = ws.default_start()
    p = run_patrol(ws, greedy, s, key=KEY, duration=0.6 * pass_time(ws, s, 1.0), surprise=0.5)
    assert ws.is_collision_free(p.path)
    assert np.hypot(*np.diff(p.path, axis=0).T).max() < 2 * ws.cell
    assert tuple(p.path[0]) == tuple(s)
