"""What a new user meets first: defaults that fit any workplace, starts from which coverage is
possible, a margin between the plan and the walls, geographic field boundaries, reflections that
stay inside, errors that say what to do, deprecations that name the new spelling."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import cli, maps

DATA = Path(__file__).parent / "data" / "maps"
MRPB = ("maze", "narrow_graph", "office01add", "office02", "room02")
ROOT = Path(__file__).resolve().parent.parent


def shipped(name: str) -> Path:
    return DATA / ("mrpb/" if name in MRPB else "") / name / "map.yaml"


# --- defaults ----------------------------------------------------------------------------------


@pytest.mark.parametrize("width", [5, 7, 50, 120])
def test_plan_with_every_default_reaches_its_target_on_any_square(
    width: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "o"
    w = str(width)
    assert cli.main(["plan", "--width", w, "--height", w, "--out", str(out), "--quiet"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    c = width / 2
    assert f"start ({c:g}, {c:g}) (not given: the workplace's centre)" in first
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "reached" and report["parameters"]["start"] == [c, c]
    assert report["planner"]["name"] == "greedy"


def test_the_default_start_is_the_centre_and_the_papers_on_its_workplace() -> None:
    assert ac.Workplace().default_start() == (10.0, 10.0)
    assert ac.Workplace(5.0, 3.0, 1.0).default_start() == (2.5, 1.5)
    p = ac.plan_coverage(ac.Workplace(6.0, 4.0, 1.0), target=0.8)
    assert tuple(p.path[0]) == (3.0, 2.0) and p.status == "reached"


# --- suggested starts --------------------------------------------------------------------------


def slot_field() -> ac.MapWorkplace:
    """Two 9 x 10 m rooms joined by a 0.6 m slot whose middle is the field's centre: clear
    width 0.2 m for a 0.2 m robot, no coverage cell inside."""
    wkt = ("POLYGON ((0 0, 9 0, 9 4.7, 11 4.7, 11 0, 20 0, 20 10, 11 10, 11 5.3, 9 5.3, 9 10, "
           "0 10, 0 0))")  # fmt: skip
    return ac.Workplace.from_polygon(wkt, cell=0.5, robot_radius=0.2, resolution=0.05)


def test_the_suggested_start_lies_in_a_coverable_cell_with_room_around_it() -> None:
    ws = slot_field()
    s = ws.suggest_start()
    # the old rule (the clear pixel nearest the centre) lands in the slot, with nothing to cover
    assert not (9.0 <= s[0] <= 11.0), s
    r = ws.reachability(s)
    assert r.n_reachable >= 300  # one room: 9 x 10 m of 0.5 m cells, less the walls' ring
    ix, iy = int((s[0] - ws.origin[0]) // ws.cell), int((s[1] - ws.origin[1]) // ws.cell)
    assert r.status[iy, ix] == maps.REACHABLE
    assert ws.clearance([s])[0] >= ws.clearance_radius + ws.cell / 2
    # from the slot mirror mapping covered nothing in 60,000 steps; from here it moves on
    assert ac.mirror_mapping(ws, ac.ChaoticRobot(), s, 6000).coverage > 0.0
    assert ac.plan_coverage(ws, start=s, target=0.9).status == "reached"


def test_the_suggested_start_picks_the_largest_reachable_region() -> None:
    # A 2 x 2 m pocket at the centre, walled off from a large L-shaped hall around it.
    occ = np.zeros((120, 120), dtype=bool)
    occ[45:75, 45:75] = True
    occ[50:70, 50:70] = False  # the pocket, enclosed by a 0.5 m wall
    ws = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=0.2)
    s = ws.suggest_start()
    pocket = ws.reachability((6.0, 6.0)).n_reachable
    assert ws.reachability(s).n_reachable > 10 * pocket > 0


def test_a_map_with_no_clear_point_says_so() -> None:
    ws = ac.Workplace.from_array(np.zeros((4, 4), dtype=bool), resolution=0.1, robot_radius=0.3)
    with pytest.raises(ac.ParameterError, match="no clear point"):
        ws.suggest_start()


# --- the safety margin -------------------------------------------------------------------------


def test_the_margin_keeps_the_plan_off_the_walls_and_the_body_checks_the_drive() -> None:
    ws = ac.Workplace.from_ros_map(shipped("door"), cell=0.5, robot_radius=0.2)
    assert ws.safety_margin == pytest.approx(maps.SAFETY_MARGIN * 0.2)
    assert ws.clearance_radius == pytest.approx(0.2 + ws.safety_margin)
    assert ws.params()["safety_margin"] == ws.safety_margin
    p = ac.plan_coverage(ws, target=0.9)
    assert ws.clearance(p.path).min() > ws.clearance_radius
    assert ws.body.safety_margin == 0.0 and ws.body.robot_radius == 0.2
    none = ac.Workplace.from_ros_map(shipped("door"), cell=0.5, robot_radius=0.2,
                                     safety_margin=0.0)  # fmt: skip
    assert none.clearance_radius == 0.2 and none == ws.body
    with pytest.raises(ac.ParameterError, match="safety_margin"):
        ac.Workplace.from_ros_map(shipped("door"), robot_radius=0.2, safety_margin=-0.1)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["door", "corridor", "l_room", *MRPB])
def test_with_the_defaults_a_driven_plan_never_touches_a_wall(name: str) -> None:
    ws = ac.Workplace.from_ros_map(shipped(name), cell=0.5, robot_radius=0.2)
    plan = ac.plan_coverage(ws, target=0.99)
    assert ws.is_collision_free(plan.path)
    report = ac.drive.drive(plan, ws)
    assert report.collisions == 0, name
    assert report.trajectory.collisions == 0, name


# --- reflections -------------------------------------------------------------------------------


@st.composite
def corner_maps(draw: Any) -> tuple[ac.MapWorkplace, tuple[float, float], np.ndarray]:
    """A room with a block whose corners sit on pixel lines, a start, and steps aimed at one of
    the block's or the room's corners (grazing ones too), some of them tiny."""
    n = draw(st.integers(20, 40))
    occ = np.zeros((n, n), dtype=bool)
    a, b = draw(st.integers(6, n // 2)), draw(st.integers(6, n // 2))
    occ[a : a + 4, b : b + 4] = True
    radius = draw(st.sampled_from([0.1, 0.2, 0.25, 0.3]))
    ws = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=radius,
                                 safety_margin=draw(st.sampled_from([0.0, None])))  # fmt: skip
    clear = np.argwhere(ws.clear_pixels())
    iy, ix = clear[draw(st.integers(0, len(clear) - 1))]
    start = ((ix + 0.5) * 0.1, (iy + 0.5) * 0.1)
    corners = [(b * 0.1, a * 0.1), ((b + 4) * 0.1, (a + 4) * 0.1), (0.0, 0.0), (n * 0.1, n * 0.1)]
    cx, cy = draw(st.sampled_from(corners))
    angle = np.arctan2(cy - start[1], cx - start[0]) + draw(st.floats(-1e-6, 1e-6))
    length = draw(st.sampled_from([1e-6, 1e-3, 0.05, 0.3]))
    steps = np.tile([length * np.cos(angle), length * np.sin(angle)], (300, 1))
    return ws, start, steps


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(corner_maps(), st.booleans())
def test_reflections_land_inside_the_clear_space(case: Any, turn: bool) -> None:
    ws, start, steps = case
    from arnold_ccpp import _arnold

    local, _ = _arnold.map_reflect(ws._obstacle_map(), start, np.ascontiguousarray(steps), turn)
    path = ws._from_planning(local)
    assert ws.is_collision_free(path)
    assert ws.is_clear(path).all()


@pytest.mark.parametrize("mode", ["position", "fold"])
def test_mirror_mapping_and_the_random_walk_stay_clear_where_walls_sit_on_cell_lines(
    mode: str,
) -> None:
    # The clearance radius 0.25 m puts the clear boundary half a cell from a wall on the cell
    # lines, where float steps land exactly: the reflected walk must stay strictly inside.
    occ = np.zeros((40, 70), dtype=bool)
    occ[15:40, 30:36] = True
    occ[5:9, 50:56] = True
    ws = ac.Workplace.from_array(occ, resolution=0.1, origin=(-3.0, 2.0), cell=0.5,
                                 robot_radius=0.2, safety_margin=0.05)  # fmt: skip
    start = ws.suggest_start()
    run = ac.mirror_mapping(ws, ac.ChaoticRobot(), start, 20_000, mode)
    assert ws.is_collision_free(run.path)
    walk = ac.random_walk(ws, start, seed=3, target=None, max_iterations=20_000)
    assert ws.is_collision_free(walk)


# --- geographic field boundaries ---------------------------------------------------------------


def wgs84_field() -> dict[str, Any]:
    """A 200 x 150 m field near (13.40° E, 52.50° N) with a 20 m square pond, in lon/lat."""
    lat0, lon0 = 52.5, 13.4
    dlat = 1.0 / 111_320.0
    dlon = 1.0 / (111_320.0 * np.cos(np.radians(lat0)))

    def ring(pts: list[tuple[float, float]]) -> list[list[float]]:
        return [[lon0 + x * dlon, lat0 + y * dlat] for x, y in pts]

    outer = ring([(0, 0), (200, 0), (200, 150), (0, 150), (0, 0)])
    pond = ring([(90, 60), (110, 60), (110, 80), (90, 80), (90, 60)])
    return {"type": "Feature", "properties": {},
            "geometry": {"type": "Polygon", "coordinates": [outer, pond]}}  # fmt: skip


def test_a_wgs84_field_is_planned_in_metres_and_written_back_in_lon_lat(tmp_path: Path) -> None:
    pytest.importorskip("pyproj")
    field = wgs84_field()
    ws = ac.Workplace.from_polygon(field, cell=5.0, robot_radius=0.5)
    crs = ws.source["crs"]
    assert crs["projected"] == "EPSG:32633" and crs["utm_zone"] == 33
    # metres, not degrees: the free area is the field's 200 x 150 m less the 20 x 20 m pond
    # (UTM turns the field by the meridian convergence, about 1.3 degrees here, so its bounding
    # box is a little larger than 200 x 150)
    free = np.count_nonzero(ws.pixel_classes() == maps.FREE) * ws.resolution**2
    assert free == pytest.approx(200 * 150 - 20 * 20, rel=0.01)
    s = ws.suggest_start()
    assert ws.reachability(s).n_reachable > 900
    f = tmp_path / "field.geojson"
    f.write_text(json.dumps(field))
    out = tmp_path / "o"
    argv = ["plan", "--polygon", str(f), "--cell", "5", "--robot-radius", "0.5", "--target",
            "0.5", "--out", str(out), "--quiet"]  # fmt: skip
    assert cli.main(argv) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["parameters"]["workplace"]["source"]["crs"]["projected"] == "EPSG:32633"
    line = json.loads((out / "path.geojson").read_text())["geometry"]["coordinates"]
    lon, lat = np.array(line).T
    assert np.all((13.39 < lon) & (lon < 13.41) & (52.49 < lat) & (lat < 52.51))
    # projected input (UTM metres) is read as metres, as before
    utm = ac.Workplace.from_polygon(
        {"type": "Polygon", "coordinates": [[[390000, 5817000], [390200, 5817000],
                                             [390200, 5817150], [390000, 5817000]]]},
        cell=5.0,
    )  # fmt: skip
    assert "crs" not in utm.source and utm.width == pytest.approx(200.0, abs=1.0)


def test_without_pyproj_a_wgs84_field_names_the_extra() -> None:
    script = ("import sys; sys.modules['pyproj'] = None\n"
              "from arnold_ccpp import cli\n"
              "sys.exit(cli.main(['plan', '--polygon', sys.argv[1], '--quiet']))")  # fmt: skip
    path = Path(os.environ.get("TMPDIR", "/tmp")) / f"wgs84-{os.getpid()}.geojson"
    path.write_text(json.dumps(wgs84_field()))
    try:
        r = subprocess.run([sys.executable, "-c", script, str(path)], capture_output=True,
                           text=True, timeout=120)  # fmt: skip
    finally:
        path.unlink()
    assert r.returncode != 0
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "[geo]" in lines[0] and "pyproj" in lines[0], r.stderr


# --- errors ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["plan", "--max-sections", "0"], "--max-sections"),
        (["plan", "--max-iterations", "0"], "--max-iterations"),
        (["plan", "--k", "0"], "--k"),
        (["plan", "--scoring", "area"], "--scoring"),
        (["plan", "--selection", "nearest", "--min-factor", "2"], "--min-factor"),
        (["plan", "--threads", "0"], "--threads"),
        (["compare", "--k", "0"], "--k"),
        (["mirror", "--n", "0"], "--n"),
    ],
)
def test_a_bad_option_costs_nothing_and_prints_one_line(
    argv: list[str], flag: str, tmp_path: Path
) -> None:
    r = subprocess.run([sys.executable, "-m", "arnold_ccpp", *argv], capture_output=True,
                       text=True, cwd=tmp_path, timeout=60)  # fmt: skip
    assert r.returncode == cli.EXIT_USAGE, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and flag in lines[0], r.stderr  # no progress: nothing ran
    assert r.stdout == ""


def test_reproduce_without_matplotlib_refuses_in_one_line(tmp_path: Path) -> None:
    script = ("import sys; sys.modules['matplotlib'] = None\n"
              "from arnold_ccpp import cli\n"
              "sys.exit(cli.main(['reproduce', '--quick', '--out', sys.argv[1], '--quiet']))")  # fmt: skip
    r = subprocess.run([sys.executable, "-c", script, str(tmp_path / "r")], capture_output=True,
                       text=True, timeout=120)  # fmt: skip
    assert r.returncode == cli.EXIT_USAGE, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "[plot]" in lines[0] and "internal error" not in lines[0]
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize(
    "call",
    [
        lambda: ac.start_grid(0, 1, step=0.5),
        lambda: ac.build_candidates(ac.ChaoticRobot(), ac.Workplace(4, 4, 1), [[1.0, 1.0]], [50]),
        lambda: ac.Workplace().contraction(np.array([[1.0, 1.0]]), target=(2.0, 2.0)),
        lambda: ac.mirror_mapping(ac.Workplace(), ac.ChaoticRobot(), n=10, mode="fold"),
        lambda: ac.mirror_mapping(ac.Workplace(), ac.ChaoticRobot(), n=10).mode,
        lambda: ac.Workplace().contraction(np.array([[1.0, 1.0]]), (2.0, 2.0)).target,
        lambda: ac.plan_coverage(ac.Workplace(4, 4, 1), target=0.3).length,
        lambda: ac.plan_coverage(ac.Workplace(4, 4, 1), target=0.3).sections[0].start,
        lambda: ac.plan_coverage(ac.Workplace(4, 4, 1), target=0.3).sections[0].target,
        lambda: ac.plan_coverage(ac.Workplace(4, 4, 1), target=0.3).sections[0].coverage,
    ],
)
def test_every_deprecated_spelling_warns_and_names_the_new_one(call: Any) -> None:
    with pytest.warns(DeprecationWarning, match="deprecated; use"):
        call()


def test_reports_record_paths_as_the_user_gave_them(tmp_path: Path) -> None:
    rel = os.path.relpath(shipped("door"), tmp_path)
    r = subprocess.run([sys.executable, "-m", "arnold_ccpp", "plan", "--map", rel, "--cell",
                        "0.5", "--robot-radius", "0.2", "--target", "0.5", "--out", "o",
                        "--quiet"], capture_output=True, text=True, cwd=tmp_path, timeout=120)  # fmt: skip
    assert r.returncode == 0, r.stderr
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    assert report["parameters"]["workplace"]["source"]["yaml"] == rel
    assert str(tmp_path) not in (tmp_path / "o" / "report.json").read_text()
