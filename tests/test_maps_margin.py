"""A robot where it really is: a start clear for the robot's body but inside the safety margin
plans from where it is (the plan begins with the shortest body-clear move out of the margin, a
transit); only a start not clear for the body is refused. And one strict clearance rule: the
checker, in the map frame, accepts every plan, also at corners of walls on cell lines and with
origins of UTM size (where ``x + origin − origin`` rounds by more than the tangency margin)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import drive as dr
from arnold_ccpp import maps
from arnold_ccpp.study import Study

RADIUS, MARGIN, RES, CELL = 0.2, 0.04, 0.05, 0.5
BIG = RADIUS + MARGIN


def room(origin: tuple[float, float] = (0.0, 0.0)) -> maps.MapWorkplace:
    """A 4 m room with walls 0.5 m thick (faces at 0.5 and 3.5: cell lines) and a pillar
    occupying [1.5, 2.0] x [2.0, 2.5] (its corners on cell lines), pixels of 5 cm."""
    occ = np.zeros((80, 80), dtype=bool)
    occ[:10, :] = occ[-10:, :] = occ[:, :10] = occ[:, -10:] = True
    occ[40:50, 30:40] = True
    return ac.Workplace.from_array(occ, resolution=RES, origin=origin, cell=CELL,
                                   robot_radius=RADIUS, safety_margin=MARGIN)  # fmt: skip


WS = room()

# (start, the shortest move's length by closed form): beside the left wall, R − d; in the room's
# lower-left corner, to the corner of the clear quadrant, hypot(R − dx, R − dy); beside the
# pillar's lower-left corner, along its diagonal, R − d.
D = (0.21, 0.225, 0.2399)
SINGLE = [((0.5 + d, 1.7), BIG - d) for d in D]
CORNER = [((0.5 + d, 0.5 + e), math.hypot(BIG - d, BIG - e)) for d, e in [(0.21, 0.23), (0.24 - 1e-4, 0.22)]]  # fmt: skip
PILLAR = [((1.5 - d / math.sqrt(2), 2.0 - d / math.sqrt(2)), BIG - d) for d in D]
CASES = SINGLE + CORNER + PILLAR


def body_clearance(ws: maps.MapWorkplace, p) -> float:
    return float(ws.body.clearance([p])[0])


@pytest.mark.parametrize(("start", "length"), CASES)
def test_the_move_out_of_the_margin_is_the_shortest(start, length) -> None:
    d = body_clearance(WS, start)
    assert RADIUS < d < BIG  # clear for the body, inside the margin
    e = WS.leave_margin(start)
    assert e.moved and e.start == start
    assert WS.is_clear([e.point])[0]
    assert WS.body.is_collision_free([start, e.point])
    # No move is shorter than the lower bound R − d; a single wall or a convex corner reaches it
    # (to rounding), a concave corner within the 0.5° direction grid.
    assert e.length >= BIG - d - 1e-9
    tol = 1e-9 if (start, length) not in CORNER else 1e-7
    assert e.length == pytest.approx(length, abs=tol)


def test_a_clear_start_does_not_move_and_a_body_collision_is_refused() -> None:
    e = WS.leave_margin((2.5, 1.0))
    assert not e.moved and e.length == 0.0
    with pytest.raises(ac.ParameterError, match=r"robot_radius = 0\.2 \(the robot's body") as err:
        WS.check_inside("start", (0.5 + 0.19, 1.7))
    assert "robot_radius + safety_margin" not in str(err.value)


def test_the_core_names_the_quantity_it_checks() -> None:
    # The plan's clearance check (no margin move): robot_radius + safety_margin, not robot_radius.
    with pytest.raises(ac.ParameterError, match=r"robot_radius \+ safety_margin = 0\.24"):
        WS._handle.check_start((0.5 + 0.22, 1.7), "start")


def check_from_margin(ws: maps.MapWorkplace, path: np.ndarray, start) -> None:
    """A path from a start inside the margin: it begins at the start, its first segment is the
    move (body-clear, ending clear), and the rest passes the plan's checker."""
    path = np.asarray(path)
    assert tuple(path[0]) == tuple(start)
    assert ws.body.is_collision_free(path[:2])
    assert ws.is_clear(path[1:2])[0]
    assert ws.is_collision_free(path[1:]), ws.collisions(path[1:]).to_json_dict(3)
    assert ws.body.is_collision_free(path)


PLANNERS = {
    "greedy": lambda: ac.Greedy(),
    "nearest": lambda: ac.Nearest(),
    "mirror": lambda: ac.Mirror(max_iterations=400),
    "random_walk": lambda: ac.RandomWalk(max_iterations=400),
    "sweep": lambda: ac.Sweep(),
}


@pytest.mark.parametrize("planner", sorted(PLANNERS))
@pytest.mark.parametrize(("start", "length"), [SINGLE[1], CORNER[0], PILLAR[2]])
def test_every_planner_plans_from_inside_the_margin(planner, start, length) -> None:
    p = PLANNERS[planner]().plan(WS, start, 0.5)
    check_from_margin(WS, p.path, start)
    move = float(np.hypot(*(np.asarray(p.path[1]) - p.path[0])))
    assert move == pytest.approx(WS.leave_margin(start).length, abs=1e-12)
    assert list(p.parameters["start"]) == list(start)
    if planner in ("greedy", "nearest", "sweep"):
        assert p.transits[0] == (0, 1)
        assert p.transit_length >= move - 1e-12
    assert p.coverage == pytest.approx(WS.coverage(p.path), abs=1e-12)


def test_mirror_mapping_patrol_drive_and_studies_start_inside_the_margin() -> None:
    start = SINGLE[0][0]
    run = ac.mirror_mapping(WS, ac.ChaoticRobot(), start, 300)
    check_from_margin(WS, run.path, start)
    pat = ac.patrol(WS, ac.Greedy(), start, key=ac.new_key(), passes=1)
    check_from_margin(WS, pat.path, start)
    plan = ac.Sweep().plan(WS, start, 0.5)
    rep = dr.drive(plan, WS)
    assert rep.trajectory.collisions == 0 and rep.collisions == 0
    rows = Study(WS, [ac.Sweep()], starts=[start], targets=0.5).run_inline()
    assert len(rows) == 1 and rows[0]["coverage"] >= 0.5, rows


# One strict rule, in the map frame the user holds --------------------------------------------------

ORIGINS = [(0.0, 0.0), (-3.7, 12.1), (512_345.3, 5_123_456.7)]
ROOMS = {o: room(o) for o in ORIGINS}
# Corners of walls on cell lines (local frame): the room's inner corners and the pillar's corners.
CORNERS = [(0.5, 0.5), (3.5, 0.5), (0.5, 3.5), (3.5, 3.5), (1.5, 2.0), (2.0, 2.0), (1.5, 2.5), (2.0, 2.5)]  # fmt: skip


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(ORIGINS),
    st.sampled_from(CORNERS),
    st.floats(0.0, 2 * math.pi),
    st.floats(RADIUS + 1e-6, BIG + 0.05),
    st.sampled_from(sorted(PLANNERS)),
)
def test_plans_aimed_at_corners_pass_the_checker(origin, corner, angle, dist, planner) -> None:
    """Starts at ``dist`` from a corner on cell lines (inside the margin or just outside it),
    so the first sections, approaches and transits run along the corner's walls."""
    ws = ROOMS[origin]
    local = (corner[0] + dist * math.cos(angle), corner[1] + dist * math.sin(angle))
    start = tuple(float(x) for x in ws.to_map([local])[0])
    try:
        ws.check_inside("start", start)
    except ac.ParameterError:
        return  # not clear for the body (inside the pillar or a wall): refused, as it must be
    p = PLANNERS[planner]().plan(ws, start, 0.3)
    path = np.asarray(p.path)
    first = 1 if ws.leave_margin(start).moved else 0
    assert ws.body.is_collision_free(path)
    assert ws.is_collision_free(path[first:]), ws.collisions(path[first:]).to_json_dict(3)
    assert ws.is_clear(path[first:]).all()
