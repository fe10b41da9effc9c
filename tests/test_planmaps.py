"""Planning on map workplaces: every plan is held to the collision checker, its coverage of the
reachable free cells never decreases and its status tells the truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import maps

DATA = Path(__file__).parent / "data" / "maps"
ROBOT = ac.ChaoticRobot()


def check_plan(
    ws: maps.MapWorkplace, p: ac.Plan, start: tuple[float, float], target: float
) -> None:
    """The properties every plan on a map must have."""
    path = np.asarray(p.path)
    assert path.shape[1] == 2 and path.shape[0] == p.iterations + 1
    assert tuple(path[0]) == pytest.approx(start, abs=1e-9)
    # Collision-free for the robot radius, segment by segment (the exact checker).
    hits = ws.collisions(path)
    assert len(hits.segment) == 0, f"{len(hits.segment)} collisions, first at {hits.point[:1]}"
    # Coverage of the reachable free cells, recomputed from the path, never decreases, and the
    # plan reports exactly it.
    curve = ws.coverage_curve(path)
    assert np.all(np.diff(curve) >= 0)
    assert p.coverage == pytest.approx(curve[-1], abs=1e-12)
    reached = curve[-1] >= target
    assert (p.status == "reached") == reached
    if reached:
        assert p.reason == "target reached"
        assert p.reached_at == int(np.flatnonzero(curve >= target)[0])
    else:
        assert p.reached_at is None and p.reason != "target reached"
    # Sections and transits tile the path in order, and the transit length is theirs.
    pieces = sorted(
        [(s.first_index, s.used) for s in p.sections] + list(p.transits), key=lambda t: t[0]
    )
    at = 0
    for first, steps in pieces:
        assert first == at
        at += steps
    assert at == p.iterations
    seg = np.hypot(*np.diff(path, axis=0).T)
    tl = sum(seg[a : a + n].sum() for a, n in p.transits)
    assert p.transit_length == pytest.approx(tl, rel=1e-9, abs=1e-12)
    # Transits are sampled at most every half cell.
    for a, n in p.transits:
        assert np.all(seg[a : a + n] <= ws.cell / 2 + 1e-9)


MAPS = [
    ("l_room", lambda: ac.Workplace.from_ros_map(DATA / "l_room" / "map.yaml", cell=0.5,
                                                 robot_radius=0.2), (1.0, 1.0)),
    ("door", lambda: ac.Workplace.from_ros_map(DATA / "door" / "map.yaml", cell=0.5,
                                               robot_radius=0.2), (1.0, 2.0)),
    ("corridor", lambda: ac.Workplace.from_ros_map(DATA / "corridor" / "map.yaml", cell=0.5,
                                                   robot_radius=0.2), (2.0, 3.0)),
    ("field", lambda: ac.Workplace.from_polygon(DATA / "field.geojson", cell=1.0,
                                                robot_radius=0.3), (2.0, 2.0)),
]  # fmt: skip


@pytest.mark.parametrize("selection", ["greedy", "nearest"])
@pytest.mark.parametrize(("name", "make", "start"), MAPS, ids=[m[0] for m in MAPS])
def test_every_planner_on_every_test_map(name: str, make, start, selection: str) -> None:
    ws = make()
    target = 0.99 if selection == "greedy" else 0.9
    p = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=target, selection=selection)
    check_plan(ws, p, start, target)
    # Both planners reach their target on these maps: a transit always covers a new cell.
    assert p.status == "reached", p.reason


def test_a_shipped_mrpb_map_to_99_percent() -> None:
    ws = ac.Workplace.from_ros_map(DATA / "mrpb" / "room02" / "map.yaml", cell=0.5,
                                   robot_radius=0.2)  # fmt: skip
    start = (float(ws.origin[0] + ws.width / 2), float(ws.origin[1] + ws.height / 2))
    if not ws.is_clear([start])[0]:
        pix = ws.clear_pixels()
        iy, ix = np.nonzero(pix)
        start = tuple(
            ws.to_map([[(ix[0] + 0.5) * ws.resolution, (iy[0] + 0.5) * ws.resolution]])[0]
        )
    p = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=0.99, selection="greedy")
    check_plan(ws, p, start, 0.99)
    assert p.status == "reached"
    # The chaotic sections are the bulk of the path.
    assert p.transit_length < 0.5 * p.path_length


def test_a_plan_that_runs_out_says_so() -> None:
    ws = MAPS[1][1]()
    p = ac.plan_coverage(ws=ws, robot=ROBOT, start=(1.0, 2.0), target=0.99, selection="greedy",
                         max_sections=3)  # fmt: skip
    check_plan(ws, p, (1.0, 2.0), 0.99)
    assert p.status == "not reached" and p.reason == "max_sections exhausted"
    assert len(p.sections) == 3


def test_the_rectangle_plans_as_before_without_transits() -> None:
    ws = ac.Workplace(20.0, 20.0, 1.0)
    p = ac.plan_coverage(ws=ws, robot=ROBOT, start=(10.0, 10.0), target=0.9, selection="greedy")
    assert p.transits == () and p.transit_length == 0.0
    assert p.status == "reached"


@st.composite
def random_maps(draw: st.DrawFn) -> tuple[maps.MapWorkplace, tuple[float, float]]:
    """Random rectangles and discs as obstacles on a 10 m x 8 m map (0.1 m pixels), a random
    robot radius and a random clear start."""
    nx, ny, res = 100, 80, 0.1
    occ = np.zeros((ny, nx), dtype=bool)
    yy, xx = np.mgrid[0:ny, 0:nx]
    for _ in range(draw(st.integers(0, 4))):
        x0, y0 = draw(st.integers(0, nx - 1)), draw(st.integers(0, ny - 1))
        w, h = draw(st.integers(1, 40)), draw(st.integers(1, 40))
        occ[y0 : y0 + h, x0 : x0 + w] = True
    for _ in range(draw(st.integers(0, 4))):
        cx, cy, r = draw(st.floats(0, nx)), draw(st.floats(0, ny)), draw(st.floats(1, 12))
        occ |= (xx + 0.5 - cx) ** 2 + (yy + 0.5 - cy) ** 2 <= r * r
    # 0 and 0.05 (half a pixel) put pixel corners and neighbouring pixels at exactly the radius
    # from pixel centres: ties the planner's clear-pixel routes must get right.
    radius = draw(st.sampled_from([0.0, 0.05, 0.12, 0.17, 0.25]))
    ws = ac.Workplace.from_array(occ, resolution=res, origin=(-2.0, 1.0), cell=0.5,
                                 robot_radius=radius)  # fmt: skip
    clear = ws.clear_pixels()
    iy, ix = np.nonzero(clear)
    if ix.size == 0:
        from hypothesis import reject

        reject()
    i = draw(st.integers(0, ix.size - 1))
    start = ws.to_map([[(ix[i] + 0.5) * res, (iy[i] + 0.5) * res]])[0]
    return ws, (float(start[0]), float(start[1]))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_maps(), st.sampled_from(["greedy", "nearest"]), st.sampled_from([0.6, 0.95]))
def test_random_maps_hold_the_same_properties(
    m: tuple[maps.MapWorkplace, tuple[float, float]], selection: str, target: float
) -> None:
    ws, start = m
    p = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=target, selection=selection,
                         k=60)  # fmt: skip
    check_plan(ws, p, start, target)
    assert p.status == "reached", p.reason


# Baselines on maps ---------------------------------------------------------------------------------


@pytest.mark.parametrize(("name", "make", "start"), MAPS, ids=[m[0] for m in MAPS])
def test_baselines_on_every_test_map_are_collision_free(name: str, make, start) -> None:
    ws = make()
    # The sweep covers every reachable cell, with points at most speed * step apart.
    sweep = ac.boustrophedon(ws, start, target=None)
    assert tuple(sweep[0]) == pytest.approx(start)
    assert len(ws.collisions(sweep).segment) == 0
    assert ws.coverage(sweep) == 1.0
    assert np.all(np.hypot(*np.diff(sweep, axis=0).T) <= 0.1 + 1e-9)
    part = ac.boustrophedon(ws, start, target=0.5)
    assert ws.coverage(part) >= 0.5 and ws.coverage(part[:-1]) < 0.5
    # The random walk and mirror mapping (both modes) reflect at obstacles: no collision.
    walk = ac.random_walk(ws, start, target=None, max_iterations=3000, seed=3)
    assert len(ws.collisions(walk).segment) == 0
    # Steps keep at most their length (bounce points split a step, never lengthen it).
    assert np.all(np.hypot(*np.diff(walk, axis=0).T) <= 0.1 + 1e-9)
    for mode in ("position", "fold"):
        run = ac.mirror_mapping(ws, ROBOT, start, n=3000, mirror_mode=mode)
        assert len(ws.collisions(run.path).segment) == 0
        assert run.reflections > 0
        np.testing.assert_array_equal(run.path[0], start)
        # Each reflection point is a row of the path.
        rows = {tuple(p) for p in run.path}
        assert all(tuple(p) in rows for p in run.reflection_points)
    first = ac.mirror_mapping(ws, ROBOT, start, n=3000, mirror_mode="fold", until_reflections=2)
    assert first.reflections == 2
    np.testing.assert_array_equal(first.path[-1], first.reflection_points[-1])


@pytest.mark.parametrize(("name", "make", "start"), MAPS, ids=[m[0] for m in MAPS])
def test_the_sweeps_transits_are_its_only_moves_off_the_lanes(name: str, make, start) -> None:
    # After its first move onto a cell centre, the sweep moves along x or y between
    # neighbouring cell centres, except on its transits: every later segment outside the
    # reported transits is axis-parallel, and the transit length is the length of those spans
    # (within the path cut at the target).
    from arnold_ccpp.baselines import _map_sweep, boustrophedon_transit_length

    ws = make()
    path, transits = _map_sweep(ws, start, 0.1)
    np.testing.assert_array_equal(path, ac.boustrophedon(ws, start, target=None))
    d = np.diff(path, axis=0)
    k = (path - np.asarray(ws.origin)) / ws.cell - 0.5
    first_centre = int(np.flatnonzero(np.all(np.abs(k - np.round(k)) < 1e-9, axis=1))[0])
    off_lane = np.ones(len(d), dtype=bool)
    off_lane[:first_centre] = False
    for a, n in transits:
        assert 0 <= a and a + n <= len(d)
        off_lane[a : a + n] = False
    assert np.all(np.min(np.abs(d[off_lane]), axis=1) <= 1e-9)
    assert transits, "the sweep drove no transit here: the test proves little"
    inside = np.concatenate([d[a : a + n] for a, n in transits])
    assert np.any(np.min(np.abs(inside), axis=1) > 1e-6), "no transit left the lanes"
    for target in (None, 0.6):
        cut, length = boustrophedon_transit_length(ws, start, target=target)
        np.testing.assert_array_equal(cut, ac.boustrophedon(ws, start, target=target))
        seg = np.hypot(*np.diff(cut, axis=0).T)
        want = sum(seg[a : min(a + n, len(seg))].sum() for a, n in transits if a < len(seg))
        assert length == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert 0.0 <= length <= seg.sum()


def test_the_rectangle_sweep_has_no_transit() -> None:
    from arnold_ccpp.baselines import boustrophedon_transit_length

    ws = ac.Workplace(20.0, 20.0, 1.0)
    path, length = boustrophedon_transit_length(ws, (10.0, 10.0))
    np.testing.assert_array_equal(path, ac.boustrophedon(ws, (10.0, 10.0)))
    assert length == 0.0


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(random_maps(), st.integers(0, 2**32 - 1))
def test_baselines_on_random_maps(
    m: tuple[maps.MapWorkplace, tuple[float, float]], seed: int
) -> None:
    ws, start = m
    sweep = ac.boustrophedon(ws, start, target=None)
    assert len(ws.collisions(sweep).segment) == 0
    assert ws.coverage(sweep) == 1.0
    walk = ac.random_walk(ws, start, target=None, max_iterations=1500, seed=seed % 1000)
    assert len(ws.collisions(walk).segment) == 0
    run = ac.mirror_mapping(ws, ROBOT, start, n=1500, mirror_mode="fold")
    assert len(ws.collisions(run.path).segment) == 0


def section_steps(p: ac.Plan) -> np.ndarray:
    """The lengths of the steps inside the plan's chaotic sections (transits left out)."""
    seg = np.hypot(*np.diff(np.asarray(p.path), axis=0).T)
    return np.concatenate([seg[s.first_index : s.first_index + s.used] for s in p.sections])


def test_max_scale_bounds_how_far_a_section_stretches_the_robot() -> None:
    # A section's step is its raw step (at most v·h long) stretched by the Map and shrunk by the
    # contraction, axis by axis; max_scale caps the product of the two, so no section step is
    # longer than max_scale · v·h. Without a limit the Map stretches this map's sections.
    ws = MAPS[0][1]()
    start = MAPS[0][2]
    vh = ROBOT.speed * ROBOT.step
    unlimited = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=0.9,
                                 selection="greedy", max_scale=float("inf"))  # fmt: skip
    check_plan(ws, unlimited, start, 0.9)
    assert section_steps(unlimited).max() > 1.5 * vh, "the Map never stretched: proves nothing"
    for scale in (1.0, 0.4):
        p = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=0.9, selection="greedy",
                             max_scale=scale)  # fmt: skip
        check_plan(ws, p, start, 0.9)
        assert p.status == "reached"
        assert p.parameters["greedy"]["max_scale"] == scale
        assert section_steps(p).max() <= scale * vh * (1 + 1e-9)
        # The limit binds: some steps are near it (a cap applied twice would halve them).
        assert section_steps(p).max() > 0.8 * scale * vh


def test_max_scale_defaults_to_the_robots_own_scale_on_maps_only() -> None:
    ws = MAPS[0][1]()
    start = MAPS[0][2]

    def plan(w: ac.Workplace, s: tuple[float, float], **kw: float) -> ac.Plan:
        return ac.plan_coverage(ws=w, robot=ROBOT, start=s, target=0.9, selection="greedy", **kw)

    default = plan(ws, start)
    assert default.parameters["greedy"]["max_scale"] is None
    np.testing.assert_array_equal(default.path, plan(ws, start, max_scale=1.0).path)
    assert not np.array_equal(default.path, plan(ws, start, max_scale=float("inf")).path)
    rect = ac.Workplace(20.0, 20.0, 1.0)
    default = plan(rect, (10.0, 10.0))
    np.testing.assert_array_equal(default.path, plan(rect, (10.0, 10.0), max_scale=np.inf).path)
    assert not np.array_equal(default.path, plan(rect, (10.0, 10.0), max_scale=1.0).path)


def test_a_max_scale_too_small_to_leave_a_cell_is_refused() -> None:
    # 150 iterations of v·h = 0.1 at scale s span at most 15 s: below a cell (1 here) no section
    # could add a cell, and the plan would only stall.
    ws = ac.Workplace(20.0, 20.0, 1.0)
    with pytest.raises(ac.ParameterError, match=r"max_scale = 0\.001.*at least 0\.0666"):
        ac.plan_coverage(ws=ws, robot=ROBOT, selection="greedy", max_scale=1e-3)
    p = ac.plan_coverage(ws=ws, robot=ROBOT, target=0.2, selection="greedy", max_scale=0.07)
    assert p.status == "reached"


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_max_scale_must_be_positive(bad: float) -> None:
    with pytest.raises(ac.ParameterError, match=r"max_scale = (0|-1|NaN|nan).*> 0"):
        ac.plan_coverage(ws=ac.Workplace(), robot=ROBOT, selection="greedy", max_scale=bad)
    with pytest.raises(TypeError, match="max_scale"):
        ac.plan_coverage(ws=ac.Workplace(), robot=ROBOT, selection="greedy", max_scale="1")


def geodesic_to_uncovered(counted: np.ndarray, covered: np.ndarray) -> np.ndarray:
    """Reference: per cell, the 8-neighbour steps through counted cells to the nearest uncovered
    counted cell (-1 where none is reachable)."""
    from collections import deque

    ny, nx = counted.shape
    d = np.full((ny, nx), -1)
    queue = deque()
    for iy, ix in zip(*np.nonzero(counted & ~covered), strict=True):
        d[iy, ix] = 0
        queue.append((iy, ix))
    while queue:
        iy, ix = queue.popleft()
        for jy in range(max(iy - 1, 0), min(iy + 2, ny)):
            for jx in range(max(ix - 1, 0), min(ix + 2, nx)):
                if d[jy, jx] < 0 and counted[jy, jx]:
                    d[jy, jx] = d[iy, ix] + 1
                    queue.append((jy, jx))
    return d


def test_sections_that_add_no_cell_approach_uncovered_space() -> None:
    # On a map, when no candidate adds a cell, the greedy first tries a chaotic *approach*: a
    # section that ends nearer, through the reachable cells, to an uncovered one. Checked
    # against a breadth-first reference: every section that adds no cell ends strictly nearer
    # than it started (on every test map; at least one approach happens on one of them).
    from arnold_ccpp.maps import REACHABLE
    from arnold_ccpp.metrics import cell_xy

    approaches = 0
    for _name, make, start in MAPS[2:]:
        ws = make()
        p = ac.plan_coverage(ws=ws, robot=ROBOT, start=start, target=0.99, selection="greedy")
        check_plan(ws, p, start, 0.99)
        counted = ws.reachability(start).status == REACHABLE
        cells = cell_xy(ws, np.asarray(p.path))
        curve = ws.coverage_curve(p.path)
        for s in p.sections:
            if s.coverage_after == curve[s.first_index]:
                covered = np.zeros_like(counted)
                head = cells[: s.first_index + 1]
                covered[head[:, 1], head[:, 0]] = True
                d = geodesic_to_uncovered(counted, covered)
                (ax, ay), (bx, by) = cells[s.first_index], cells[s.first_index + s.used]
                assert 0 <= d[by, bx] < d[ay, ax] or d[ay, ax] < 0 <= d[by, bx]
                approaches += 1
    assert approaches > 0, "no section approached: the test proves nothing"
