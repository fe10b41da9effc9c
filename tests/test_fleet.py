"""Fleets: splits, spacing, keys, measures and hostile input (small rectangles and maps; the
greedy's region plans are tested in test_fleet_greedy.py)."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import keys
from arnold_ccpp.errors import LimitError, ParameterError
from arnold_ccpp.fleet import measures, spacing
from arnold_ccpp.fleet.sweep import RegionSweep
from arnold_ccpp.planner import Plan


class KeyedStub:
    """A region planner for tests: the region's sweep, every point but the first moved by a keyed
    offset of at most a millimetre (so the path depends on the key, bit for bit)."""

    name = "stub"
    uses_key = True

    def __init__(self) -> None:
        self.sweep = RegionSweep()

    def params(self) -> dict:
        return {"name": self.name}

    def plan(self, ws, start=None, target=0.99, *, key=None, region=None, **_):
        p = np.array(self.sweep.plan(ws, start, target, region=region).path)
        if key is not None:
            u = keys.uniform(key, "stub/offset", 2)
            p[1:] += 1e-3 * (u - 0.5)
        return Plan.from_path(ws, p, target, planner=self.params(), start=tuple(p[0]))


def _connected(cells: set[tuple[int, int]]) -> bool:
    """4-neighbour connectivity by breadth-first search (independent of the package's)."""
    if not cells:
        return False
    first = next(iter(cells))
    seen, todo = {first}, deque([first])
    while todo:
        y, x = todo.popleft()
        for n in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
            if n in cells and n not in seen:
                seen.add(n)
                todo.append(n)
    return len(seen) == len(cells)


WS = ac.Workplace(10.0, 6.0, 0.5)


@pytest.mark.parametrize("split", ["darp", "kmeans"])
@pytest.mark.parametrize("k", [2, 3, 4])
def test_regions_partition_the_cells_and_are_connected(split: str, k: int) -> None:
    lay = ac.Fleet(k, KeyedStub(), split=split).layout(WS)
    r = lay.regions
    assert r.shape == WS.shape
    assert set(np.unique(r).tolist()) == set(range(k))  # every cell in exactly one region
    for i in range(k):
        cells = {(int(y), int(x)) for y, x in zip(*np.nonzero(r == i), strict=True)}
        assert _connected(cells), (split, k, i)
    sizes = np.bincount(r.ravel(), minlength=k)
    fair = WS.n_cells / k
    assert np.abs(sizes - fair).max() <= 0.1 * fair, sizes


def test_darp_regions_hold_their_robots_starts() -> None:
    starts = [(0.75, 0.75), (9.25, 5.25), (9.25, 0.75)]
    lay = ac.Fleet(3, KeyedStub()).layout(WS, starts)
    for i, (x, y) in enumerate(starts):
        assert lay.regions[int(y / 0.5), int(x / 0.5)] == i


def test_regions_on_a_map_partition_the_reachable_cells() -> None:
    occ = np.zeros((60, 100), dtype=bool)  # 6 m x 10 m at 0.1 m, a wall with a door
    occ[:, 48:52] = True
    occ[25:35, 48:52] = False
    ws = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=0.2)
    for split in ("darp", "kmeans"):
        f = ac.Fleet(2, KeyedStub(), split=split)
        lay = f.layout(ws, [(1.0, 1.0), (9.0, 5.0)])
        reach = ws.cell_status((1.0, 1.0)) == ac.maps.REACHABLE
        assert ((lay.regions >= 0) == reach).all()
        res = f.plan(ws, [(1.0, 1.0), (9.0, 5.0)])
        m = measures.measure(ws, res)
        assert m.union_coverage == 1.0


def _dense_closest(paths: list[np.ndarray], times: list[np.ndarray], dt: float) -> float:
    """Closest approach at equal times by linear interpolation every ``dt`` (its own code)."""
    end = max(float(t[-1]) for t in times)
    ts = np.arange(0.0, end + dt, dt)
    pos = []
    for p, t in zip(paths, times, strict=True):
        # Waits repeat times: interpolate on the strictly increasing times, later point kept.
        keep = np.concatenate([t[1:] > t[:-1], [True]])
        x = np.interp(ts, t[keep], p[keep, 0])
        y = np.interp(ts, t[keep], p[keep, 1])
        pos.append(np.column_stack([x, y]))
    return min(float(np.hypot(*(pos[i] - pos[j]).T).min())
               for i in range(len(pos)) for j in range(i + 1, len(pos)))  # fmt: skip


def test_two_robots_pass_in_a_corridor() -> None:
    # A corridor 2 m wide: two robots drive its centre line towards each other.
    a = spacing.timed(np.array([[0.5, 1.0], [9.5, 1.0]]), 1.0)
    b = spacing.timed(np.array([[9.5, 1.0], [0.5, 1.0]]), 1.0)
    assert _dense_closest([a.points, b.points], [a.times, b.times], 0.01) < 0.1
    gap = 0.5

    def clear(p: np.ndarray, q: np.ndarray) -> bool:
        return bool(0.25 <= q[0] <= 9.75 and 0.25 <= q[1] <= 1.75)

    (a2, b2), detours = spacing.separate([a, b], gap, [1.0, 1.0], clear)
    assert sum(detours) >= 1
    assert _dense_closest([a2.points, b2.points], [a2.times, b2.times], 0.002) >= gap - 1e-9
    for t in (a2, b2):
        assert (np.diff(t.times) >= 0).all()
        assert (t.points[:, 1] >= 0.25).all() and (t.points[:, 1] <= 1.75).all()
    # Each still drives its whole path: the same end points, in the same order.
    np.testing.assert_array_equal(a2.points[-1], a.points[-1])
    np.testing.assert_array_equal(b2.points[-1], b.points[-1])


def test_a_robot_parked_in_anothers_way_moves_aside() -> None:
    # Robot a ends at (5, 1) at t = 4.5; robot b (longer, so taken first and never delayed)
    # ends at t = 16.8, 0.3 from that spot, and stays there. No wait, and no step aside that
    # returns, helps a parked robot: it drives on from its end to a clear spot of the
    # step-aside ring and parks there.
    a = spacing.timed(np.array([[0.5, 1.0], [5.0, 1.0]]), 1.0)
    b = spacing.timed(np.array([[5.0, 9.0], [9.5, 9.0], [9.5, 5.0], [5.0, 5.0], [5.0, 1.3]]), 1.0)
    gap = 0.5

    def clear(p: np.ndarray, q: np.ndarray) -> bool:
        return all(0.25 <= v <= 9.75 for v in (*p, *q))

    (a2, b2), _ = spacing.separate([a, b], gap, [1.0, 1.0], clear)
    assert _dense_closest([a2.points, b2.points], [a2.times, b2.times], 0.002) >= gap - 1e-9
    np.testing.assert_array_equal(b2.points, b.points)  # the first robot is never moved
    np.testing.assert_array_equal(b2.times, b.times)
    # a drives its whole path as it was, then one straight move to its new spot.
    np.testing.assert_array_equal(a2.points[: len(a.points)], a.points)
    moved = float(np.hypot(*(a2.points[-1] - a.points[-1])))
    assert 0 < moved <= max(spacing.DODGE_RADII) * gap + 1e-12
    assert clear(a2.points[-2], a2.points[-1])


def test_corridor_map_fleet_keeps_spacing() -> None:
    occ = np.zeros((20, 120), dtype=bool)  # a 12 m x 2 m corridor
    ws = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=0.2)
    res = ac.Fleet(2, KeyedStub()).plan(ws, [(1.0, 1.0), (11.0, 1.0)])
    gap = res.spacing
    assert gap == pytest.approx(2 * ws.clearance_radius)
    got = _dense_closest(list(res.paths), list(res.times), gap / 50)
    assert got >= gap - 1e-6
    assert measures.measure(ws, res).collisions == 0


def test_dock_starts_keep_spacing_and_cover() -> None:
    dock = [(0.5 + 0.6 * i, 0.5) for i in range(3)]
    res = ac.Fleet(3, KeyedStub()).plan(WS, dock)
    assert _dense_closest(list(res.paths), list(res.times), res.spacing / 50) >= res.spacing - 1e-6
    m = measures.measure(WS, res)
    assert m.union_coverage == 1.0
    assert m.makespan == pytest.approx(max(float(t[-1]) for t in res.times))
    assert m.balance == pytest.approx(max(m.ends) / min(m.ends))


def test_each_robot_plans_with_its_own_derived_key() -> None:
    key = bytes(range(32))
    stub = KeyedStub()
    res = ac.Fleet(3, stub).plan(WS, key=key)
    for i in range(3):
        own = stub.plan(WS, res.starts[i], 0.99, key=keys.derive(key, "fleet/robot", i),
                        region=res.regions == i)  # fmt: skip
        np.testing.assert_array_equal(res.plans[i].path, own.path)
    flipped = bytes([key[0] ^ 1]) + key[1:]
    other = ac.Fleet(3, stub).plan(WS, key=flipped)
    for a, b in zip(res.plans, other.plans, strict=True):
        assert not np.array_equal(a.path, b.path)
    again = ac.Fleet(3, stub, workers=1).plan(WS, key=key)
    for a, b in zip(res.paths + res.times, again.paths + again.times, strict=True):
        assert a.tobytes() == b.tobytes()
    text = str(res.to_json_dict())
    assert key.hex() not in text and keys.fingerprint(key) in text


def test_fleet_idleness_merges_the_robots_visits() -> None:
    res = ac.Fleet(2, KeyedStub()).plan(WS, [(0.25, 0.25), (9.75, 5.75)])
    vs = measures.visits(WS, res)
    # Independent: per place, the union of the robots' time intervals inside it.
    dt = 0.05
    ts = np.arange(0.0, res.makespan + dt / 2, dt)
    occupied = np.zeros((len(ts), WS.n_cells), dtype=bool)
    for tp in res.timed():
        c = WS.cell_indices(spacing.at(tp, ts))
        occupied[np.arange(len(ts)), c] = True
    worst_ref = 0.0
    for cell in vs.graph.cells:
        inside = occupied[:, cell]
        assert inside.any()
        idx = np.flatnonzero(inside)
        gaps = np.diff(idx) * dt
        worst_ref = max(worst_ref, idx[0] * dt, gaps.max() if len(gaps) else 0.0,
                        ts[-1] - idx[-1] * dt)  # fmt: skip
    m = measures.patrol_measures(WS, res)
    assert m.unvisited == 0
    assert m.worst_idleness == pytest.approx(worst_ref, abs=3 * dt)


# Hostile input ------------------------------------------------------------------------------------


def test_bad_fleets_are_refused_naming_the_parameter() -> None:
    with pytest.raises(ParameterError, match="k"):
        ac.Fleet(0)
    with pytest.raises(LimitError, match="k"):
        ac.Fleet(10_000)
    with pytest.raises(ParameterError, match="split"):
        ac.Fleet(2, KeyedStub(), split="voronoi")
    tiny = ac.Workplace(1.0, 1.0, 0.5)  # 4 cells
    with pytest.raises(ParameterError, match=r"k = 5.*4 reachable cells"):
        ac.Fleet(5, KeyedStub(), spacing=0.01).plan(tiny)
    with pytest.raises(ParameterError, match=r"starts\[1\]"):
        ac.Fleet(2, KeyedStub()).plan(WS, [(1.0, 1.0), (1.0, 1.0)])
    with pytest.raises(ParameterError, match="3 points for k = 2"):
        ac.Fleet(2, KeyedStub()).plan(WS, [(1.0, 1.0), (5.0, 1.0), (8.0, 1.0)])
    with pytest.raises(ParameterError, match=r"starts\[1\]"):
        ac.Fleet(2, KeyedStub()).plan(WS, [(1.0, 1.0), (50.0, 1.0)])
    with pytest.raises(TypeError, match="region"):
        ac.Fleet(2, ac.Sweep()).plan(WS)


def test_map_starts_on_obstacles_or_in_walled_off_parts_are_refused() -> None:
    occ = np.zeros((40, 80), dtype=bool)
    occ[:, 38:42] = True  # two rooms, no door
    ws = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=0.2)
    with pytest.raises(ParameterError, match=r"starts\[1\].*walled-off"):
        ac.Fleet(2, KeyedStub()).plan(ws, [(1.0, 1.0), (7.0, 1.0)])
    with pytest.raises(ParameterError, match=r"starts\[1\]"):
        ac.Fleet(2, KeyedStub()).plan(ws, [(1.0, 1.0), (4.0, 1.0)])  # on the wall


def test_patrol_limits_are_checked_before_any_work() -> None:
    f = ac.Fleet(4, KeyedStub())
    with pytest.raises(LimitError, match="passes"):
        f.patrol(WS, key=1, passes=10**9)
    with pytest.raises(LimitError, match=r"duration.*limit.*pieces"):
        f.patrol(WS, key=1, duration=1e12)
    with pytest.raises(ParameterError, match="exactly one"):
        f.patrol(WS, key=1)


def test_patrol_keeps_spacing_and_counts_passes() -> None:
    res = ac.Fleet(2, KeyedStub()).patrol(WS, [(0.25, 0.25), (9.75, 5.75)], key=7, passes=2)
    assert all(len(p.passes) == 2 for p in res.patrols)
    assert _dense_closest(list(res.paths), list(res.times), res.spacing / 50) >= res.spacing - 1e-6
    m = measures.patrol_measures(WS, res)
    assert m.unvisited == 0
    d = res.to_json_dict()
    assert d["passes"] == 2 and len(d["robots"]) == 2


def test_a_study_takes_a_fleet_like_any_planner(tmp_path) -> None:
    study = ac.Study(WS, [ac.Fleet(2, KeyedStub())], starts=[(1.0, 1.0)], keys=[1, 2],
                     targets=0.99, metrics=("coverage",))  # fmt: skip
    rep = study.run(str(tmp_path / "s"), progress=False)
    assert rep.failed == 0 and rep.done == 2
    rows = ac.read_results(str(tmp_path / "s"))
    assert list(rows["status"]) == ["reached", "reached"]
    direct = ac.Fleet(2, KeyedStub()).plan(WS, start=(1.0, 1.0), target=0.99, key=1)
    assert direct.starts == ((1.0, 1.0), (1.6, 1.0))  # parked side by side at the dock
    assert direct.coverage == 1.0 and direct.status == "reached"
    assert list(rows["plan_coverage"]) == [1.0, 1.0]
