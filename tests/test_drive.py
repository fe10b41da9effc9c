"""Drivable trajectories: limits, closed forms, tracking, outputs, the 6-D robot of Eq. 4, the CLI."""

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import drive as dr

BASE = dr.DiffDrive()
REL = 1e-9  # relative slack for rounding in the limit checks


def assert_within_limits(samples, base):
    s = np.asarray(samples)
    assert np.all(np.abs(s[:, 6:8]) <= base.max_wheel_speed * (1 + REL))
    dt = np.diff(s[:, 0])
    assert np.all(dt > 0)
    assert np.all(np.abs(np.diff(s[:, 4])) / dt <= base.max_accel * (1 + REL) + 1e-9)
    assert np.all(np.abs(np.diff(s[:, 5])) / dt <= base.max_angular_accel * (1 + REL) + 1e-9)
    # Eq. 5 ties the columns together.
    np.testing.assert_allclose(s[:, 4], 0.5 * (s[:, 6] + s[:, 7]), atol=1e-15)
    np.testing.assert_allclose(s[:, 5], (s[:, 7] - s[:, 6]) / base.wheel_base, atol=1e-12)


bases = st.builds(
    dr.DiffDrive,
    wheel_base=st.floats(0.1, 0.6),
    max_wheel_speed=st.floats(0.1, 1.5),
    max_accel=st.floats(0.1, 3.0),
    max_angular_accel=st.floats(0.3, 5.0),
    min_turn_radius=st.one_of(st.none(), st.floats(0.05, 0.5)),
)
steps = st.lists(
    st.tuples(st.floats(0.0, 2 * math.pi), st.floats(0.01, 1.0)), min_size=1, max_size=25
)


@given(base=bases, steps=steps, corners=st.sampled_from(["round", "turn"]),
       tol=st.floats(0.0, 0.2))  # fmt: skip
def test_limits_are_never_exceeded_on_random_plans(base, steps, corners, tol):
    pts = [(0.0, 0.0)]
    for a, r in steps:
        pts.append((pts[-1][0] + r * math.cos(a), pts[-1][1] + r * math.sin(a)))
    tr = dr.trajectory(
        np.array(pts),
        base,
        profile=dr.Profile(corners=corners, tolerance=tol),
        limits=dr.Limits(headroom=0.0),
    )
    assert_within_limits(tr.samples, base)
    # Starts and ends at rest at the plan's ends.
    assert tr.v[0] == 0.0 and abs(tr.v[-1]) < 1e-12 and tr.w[0] == 0.0
    np.testing.assert_allclose(tr.path[[0, -1]], np.array(pts)[[0, -1]], atol=1e-9)
    assert tr.t[-1] == tr.duration and np.all(np.abs(tr.yaw) <= math.pi)


def test_straight_line_closed_form():
    tr = dr.trajectory([(0.0, 0.0), (3.0, 4.0)], limits=dr.Limits(headroom=0.0))
    v, a = BASE.max_wheel_speed, BASE.max_accel
    # Continuous optimum L/v + v/a; the profile grid (ds) costs at most ds / v per switch.
    opt = 5.0 / v + v / a
    assert opt - 1e-12 <= tr.duration <= opt + 2 * 0.01 / v
    assert tr.turns == 0 and tr.total_turn == 0.0 and tr.length == pytest.approx(5.0, abs=1e-12)
    np.testing.assert_allclose(4.0 * tr.x, 3.0 * tr.y, atol=1e-12)
    np.testing.assert_allclose(tr.yaw, math.atan2(4, 3), atol=1e-15)
    assert np.max(tr.v) == pytest.approx(v, abs=1e-12) and np.all(tr.w == 0)


def test_turn_in_place_closed_form_and_totals():
    square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)]
    tr = dr.trajectory(
        square, profile=dr.Profile(corners="turn", tolerance=0.0), limits=dr.Limits(headroom=0.0)
    )
    assert (tr.turns, tr.spins, tr.rounded) == (3, 3, 0)
    assert tr.total_turn == pytest.approx(3 * math.pi / 2, abs=1e-14)
    spin = tr.samples[np.abs(tr.v) == 0.0]
    spin = spin[np.abs(spin[:, 5]) > 0]
    # Turning in place: wheels opposite, never faster than 2 v_max / L.
    np.testing.assert_array_equal(spin[:, 6], -spin[:, 7])
    assert np.max(np.abs(spin[:, 5])) <= BASE.max_turn_rate * (1 + REL)
    wm, al = BASE.max_turn_rate, BASE.max_angular_accel
    th = math.pi / 2
    t_spin = th / wm + wm / al if th >= wm * wm / al else 2 * math.sqrt(th / al)
    v, a = BASE.max_wheel_speed, BASE.max_accel
    opt = 4 * (1 / v + v / a) + 3 * t_spin
    assert opt - 1e-12 <= tr.duration <= opt + 4 * 2 * 0.01 / v


def test_headroom_scales_every_limit():
    rng = np.random.default_rng(5)
    plan = np.cumsum(rng.normal(scale=0.3, size=(30, 2)), axis=0)
    tr = dr.trajectory(plan, limits=dr.Limits(headroom=0.25))
    scaled = dr.DiffDrive(
        max_wheel_speed=0.75 * BASE.max_wheel_speed, max_accel=0.75 * BASE.max_accel,
        max_angular_accel=0.75 * BASE.max_angular_accel,
    )  # fmt: skip
    assert_within_limits(tr.samples, scaled)
    assert np.abs(tr.samples[:, 6:8]).max() == pytest.approx(scaled.max_wheel_speed)
    assert tr.parameters["headroom"] == 0.25


def test_rounded_corners_stay_within_the_tolerance():
    rng = np.random.default_rng(3)
    plan = np.cumsum(rng.normal(scale=0.3, size=(60, 2)), axis=0)
    for tol in (0.02, 0.1):
        tr = dr.trajectory(plan, profile=dr.Profile(tolerance=tol, dt=0.01))
        assert tr.rounded > 0
        # Every plan point lies within tol of the reference; samples are at most v_max dt apart,
        # so the sampled distance may exceed it by half of that.
        d = np.sqrt(((plan[:, None, :] - tr.path[None, :, :]) ** 2).sum(-1)).min(1)
        assert d.max() <= tol + 0.5 * BASE.max_wheel_speed * 0.01 + 1e-12


def test_a_plan_that_doubles_back_is_driven_back():
    tr = dr.trajectory([(0.0, 0.0), (1.0, 0.0), (0.0, 0.0), (1.0, 0.0)])
    assert tr.spins == 2 and tr.length == pytest.approx(3.0, abs=1e-12)
    assert tr.x.min() == 0.0 and not np.any(tr.v < 0)  # it turns round, never reverses
    assert np.sum(np.diff(np.sign(np.diff(tr.x))) != 0) >= 2  # out, back, out


def test_the_reference_is_smooth_when_rounded():
    tr = dr.trajectory([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)], profile=dr.Profile(tolerance=0.4))
    assert (tr.rounded, tr.spins) == (1, 0)
    assert tr.total_turn == pytest.approx(math.pi / 2, abs=1e-15)
    assert np.all(tr.v[1:-1] > 0)  # never stops on the way


def test_min_turn_radius_without_turns_in_place_is_an_error():
    base = dr.DiffDrive(min_turn_radius=2.0)
    with pytest.raises(ac.ParameterError, match="min_turn_radius"):
        dr.trajectory(
            [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], base, profile=dr.Profile(turn_in_place=False)
        )
    tr = dr.trajectory([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], base)
    assert tr.spins == 1


def circle_reference(r=0.8, v=0.15, dt=0.05, n=1600):
    t = np.arange(n) * dt
    w = v / r
    th = w * t
    return np.column_stack(
        [t, r * np.sin(th), r * (1 - np.cos(th)), th, np.full(n, v), np.full(n, w)]
    )


def test_controller_converges_on_a_straight_line():
    tr = dr.trajectory([(0.0, 0.0), (8.0, 0.0)])
    tk = dr.track(tr, offset=(-0.1, 0.15, 0.3))
    assert tk.error[0] == pytest.approx(math.hypot(0.1, 0.15))
    # Converged while cruising (before the final stop), to a thousandth of the offset.
    cruise = (tr.t > 15) & (tr.t < 30)
    assert np.all(tk.error[cruise] < 1e-3 * tk.error[0])
    assert tk.max_error >= tk.error[0] and tk.rms_error < tk.max_error
    assert tk.max_error_after(15.0) == tk.error[tr.t >= 15.0].max()
    assert tk.max_error_after(1e9) == 0.0
    assert_within_limits(tk.samples, BASE)


def test_controller_converges_on_a_circle():
    ref = circle_reference()
    tk = dr.track(ref, offset=(0.1, -0.1, -0.2))
    assert np.all(tk.error[-400:] < 1e-3)
    # Driven circle: distance to the centre (0, r) approaches r.
    rad = np.hypot(tk.x[-400:], tk.y[-400:] - 0.8)
    np.testing.assert_allclose(rad, 0.8, atol=1e-3)


def test_noiseless_tracking_of_a_smooth_reference_stays_close():
    # Bound: 2 cm, a fifth of the Burger's footprint radius. The only error source is holding
    # each command for dt while the reference accelerates and turns.
    rng = np.random.default_rng(11)
    plan = np.cumsum(rng.normal(scale=0.5, size=(80, 2)), axis=0)
    tr = dr.trajectory(plan, profile=dr.Profile(tolerance=0.2))
    tk = dr.track(tr)
    assert tk.error[0] == 0.0
    assert tk.max_error < 0.02


def test_noise_is_seeded_and_echoed():
    ref = circle_reference(n=200)
    a = dr.track(ref, controller=dr.Controller(noise=0.01, seed=5))
    b = dr.track(ref, controller=dr.Controller(noise=0.01, seed=5))
    c = dr.track(ref, controller=dr.Controller(noise=0.01, seed=6))
    np.testing.assert_array_equal(a.samples, b.samples)
    assert not np.array_equal(a.samples, c.samples)
    assert a.parameters["seed"] == 5 and a.parameters["noise"] == 0.01
    assert a.parameters["gains"] == {"kx": 2.0, "ky": 25.0, "ktheta": 10.0}


def test_progress_is_reported_to_the_end():
    seen = []
    dr.trajectory([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], progress=lambda d, t: seen.append((d, t)))
    assert seen and seen[-1][0] == seen[-1][1] > 0


def test_results_are_frozen_and_echo_their_parameters():
    base = dr.DiffDrive.turtlebot3_waffle_pi()
    tr = dr.trajectory(
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], base, profile=dr.Profile(tolerance=0.1)
    )
    with pytest.raises(ValueError):
        tr.samples[0, 0] = 1.0
    with pytest.raises(AttributeError):
        tr.duration = 0.0  # type: ignore[misc]
    p = tr.parameters
    assert p["base"]["wheel_base"] == 0.287 and p["tolerance"] == 0.1
    assert p["version"] == ac.__version__ and p["corners"] == "round"
    assert tr.samples.dtype == np.float64 and tr.samples.shape[1] == 8
    assert tr.plan_index.dtype == np.int64 and len(tr.plan_index) == len(tr.samples)


def test_outputs_csv_and_nav_path(tmp_path):
    tr = dr.trajectory([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)], profile=dr.Profile(tolerance=0.1))
    tr.write_csv(tmp_path / "t.csv")
    rows = (tmp_path / "t.csv").read_text().splitlines()
    assert rows[0] == "t,x,y,yaw,v,w,v_left,v_right" and len(rows) == len(tr.samples) + 1
    np.testing.assert_array_equal(
        np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1), tr.samples
    )
    tr.write_nav_path(tmp_path / "p.json", frame_id="odom", stamp=100.25)
    msg = json.loads((tmp_path / "p.json").read_text())
    assert msg["header"]["frame_id"] == "odom" and len(msg["poses"]) == len(tr.samples)
    k = len(tr.samples) // 2
    pose = msg["poses"][k]
    t = 100.25 + tr.t[k]
    assert pose["header"]["stamp"]["sec"] + pose["header"]["stamp"]["nanosec"] * 1e-9 == (
        pytest.approx(t, abs=1e-9)
    )
    q = pose["pose"]["orientation"]
    assert 2 * math.atan2(q["z"], q["w"]) == pytest.approx(tr.yaw[k], abs=1e-12)
    assert q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 == pytest.approx(1.0)
    sub = tr.to_nav_path(stride=7)["poses"]
    assert len(sub) == len(range(0, len(tr.samples), 7)) + (len(tr.samples) % 7 != 1)
    assert sub[1]["pose"]["position"]["x"] == tr.x[7]
    assert sub[-1]["pose"] == msg["poses"][-1]["pose"]  # the last pose is always kept
    tr.write_nav_path(tmp_path / "p.yaml", format="yaml")
    text = (tmp_path / "p.yaml").read_text()
    assert text.startswith("header:\n") and text.count("  - header:") == len(tr.samples)
    try:
        import yaml
    except ImportError:
        pass
    else:  # the YAML holds the same message as the JSON (with the same frame and stamp)
        tr.write_nav_path(tmp_path / "q.yaml", format="yaml", frame_id="odom", stamp=100.25)
        assert yaml.safe_load((tmp_path / "q.yaml").read_text()) == msg
    assert not list(tmp_path.glob(".tmp-*"))


def test_collision_check_keeps_rounding_off_obstacles():
    plan = np.array([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0)])
    # An obstacle inside the corner, 0.03 from the plan: the rounded corner (up to 0.05 inside
    # with tolerance 0.1) would pass through it.
    c = np.array([2.0, 0.0]) + 0.045 * np.array([-1.0, 1.0]) / math.sqrt(2)

    def collides(path):
        return np.hypot(*(path - c).T) < 0.02

    assert not collides(plan).any()
    free = dr.trajectory(plan, profile=dr.Profile(tolerance=0.1))
    assert free.rounded == 1 and collides(free.path).any()
    safe = dr.trajectory(plan, collides=collides, profile=dr.Profile(tolerance=0.1))
    assert safe.collisions == 0 and not collides(safe.path).any()
    assert safe.spins == 1 and safe.parameters["collision_check"]


def test_map_collisions_keep_rounding_off_obstacles():
    if not hasattr(ac.Workplace, "from_array"):
        pytest.skip("map workplaces are not available in this build")
    # 4 x 4 m at 2 cm; an obstacle 6 cm square inside the plan's corner at (3, 0.5), 0.14 m from
    # both legs: clear for a 0.1 m robot on the plan, not on a corner rounded 0.15 m inwards.
    occ = np.zeros((200, 200), dtype=bool)
    occ[32:35, 140:143] = True  # y in [0.64, 0.70], x in [2.80, 2.86]
    ws = ac.Workplace.from_array(occ, 0.02, cell=0.5, robot_radius=0.1)
    plan = np.array([(0.5, 0.5), (3.0, 0.5), (3.0, 3.0)])
    assert len(ws.collisions(plan)) == 0
    loose = dr.trajectory(plan, profile=dr.Profile(tolerance=0.3))
    assert loose.rounded == 1 and len(ws.collisions(loose.path)) > 0
    safe = dr.trajectory(plan, ws=ws, profile=dr.Profile(tolerance=0.3))
    assert safe.collisions == 0 and len(ws.collisions(safe.path)) == 0 and safe.spins == 1
    rep = dr.drive(plan, ws, profile=dr.Profile(tolerance=0.3))
    assert rep.collisions == 0


def test_drive_reports_coverage_beside_the_plan():
    ws = ac.Workplace(4.0, 4.0, 0.5)
    plan = np.array([(0.25, 0.25), (3.75, 0.25), (3.75, 1.0), (0.25, 1.0), (0.25, 1.75)])
    rep = dr.drive(
        plan, ws, offset=(0.05, 0.05, 0.1), controller=dr.Controller(noise=0.002, seed=1)
    )
    for k in ("planned", "driven"):
        assert set(rep.coverage[k]) == {"points", "footprint"}
        assert 0 < rep.coverage[k]["points"] <= rep.coverage[k]["footprint"] <= 1
    assert rep.coverage["driven"]["points"] == ws.coverage(np.array(rep.track.path))
    doc = rep.to_json_dict()
    json.dumps(doc)
    assert doc["tracking"]["max_error_m"] == rep.track.max_error
    assert doc["trajectory"]["turns"] == rep.trajectory.turns
    assert doc["parameters"]["workplace"] == ws.params() and rep.collisions is None


def test_chaotic_drive_with_loose_wheels_is_eq6_bit_for_bit():
    robot = ac.ChaoticRobot(mode="exact")
    run = dr.chaotic_drive(robot, start=(1.0, 2.0), n=2000)
    np.testing.assert_array_equal(run.states[:, :5], robot.states((1.0, 2.0), 2000))
    np.testing.assert_array_equal(run.heading_lag, 0.0)
    # Eq. 5: (v_r + v_l)/2 is the robot's speed, (v_r - v_l)/L the rate of z.
    np.testing.assert_allclose(run.wheels.mean(axis=1), robot.speed, atol=1e-15)


def test_chaotic_drive_with_tight_wheels_lags_and_departs():
    robot = ac.ChaoticRobot(mode="exact")
    run = dr.chaotic_drive(robot, start=(1.0, 2.0), n=2000, wheel_base=0.5, max_wheel_speed=1.1)
    assert np.all(np.abs(run.wheels) <= 1.1 * (1 + 1e-15))
    assert np.abs(run.heading_lag).max() > 1e-6
    assert not np.array_equal(run.path, robot.trajectory((1.0, 2.0), 2000))
    assert run.parameters["max_wheel_speed"] == 1.1


@pytest.mark.parametrize(
    ("call", "exc", "match"),
    [
        (lambda: dr.DiffDrive(wheel_base=0.0), ac.ParameterError, "wheel_base"),
        (lambda: dr.DiffDrive(max_accel=float("nan")), ac.ParameterError, "max_accel"),
        (lambda: dr.DiffDrive(wheel_base="x"), TypeError, "wheel_base"),
        (lambda: dr.trajectory([(0.0, 0.0)]), ac.ParameterError, "plan"),
        (lambda: dr.trajectory([(1.0, 1.0), (1.0, 1.0)]), ac.ParameterError, "plan"),
        (lambda: dr.trajectory([(0.0, 0.0), (1e-300, 0.0)]), ac.ParameterError, "plan"),
        (
            lambda: dr.trajectory([(0, 0), (1, 0)], profile=dr.Profile(corners="x")),
            ac.ParameterError,
            "corners",
        ),
        (
            lambda: dr.trajectory([(0, 0), (1, 0)], profile=dr.Profile(tolerance=-1)),
            ac.ParameterError,
            "tolerance",
        ),
        (
            lambda: dr.trajectory([(0, 0), (1, 0)], profile=dr.Profile(dt=0)),
            ac.ParameterError,
            "dt",
        ),
        (lambda: dr.trajectory([(0, 0), (1e6, 0)]), ac.LimitError, "profile points"),
        (lambda: dr.trajectory([(0, 0), (1, 0)], base=1), TypeError, "base"),
        (lambda: dr.track(np.zeros((3, 5))), ac.ParameterError, "reference"),
        (lambda: dr.track(np.zeros((3, 6))), ac.ParameterError, "reference"),
        (
            lambda: dr.track(circle_reference(n=5), controller=dr.Controller(gains=(1, 0, 1))),
            ac.ParameterError,
            "gains",
        ),
        (
            lambda: dr.track(circle_reference(n=5), controller=dr.Controller(noise=-1)),
            ac.ParameterError,
            "noise",
        ),
        (lambda: dr.chaotic_drive(n=0), ac.ParameterError, "n"),
        (lambda: dr.chaotic_drive(gain=0.0), ac.ParameterError, "gain"),
        (lambda: dr.chaotic_drive(n=10, max_points=5), ac.LimitError, "n"),
    ],
)
def test_bad_input_raises_clearly(call, exc, match):
    with pytest.raises(exc, match=match):
        call()


def test_plots_accept_and_return_axes():
    pytest.importorskip("matplotlib")
    from matplotlib.figure import Figure

    from arnold_ccpp import plot_drive

    ws = ac.Workplace(4.0, 4.0, 1.0)
    plan = np.array([(0.5, 0.5), (3.5, 0.5), (3.5, 3.5)])
    rep = dr.drive(plan, ws, offset=(0.05, 0.0, 0.0))
    ax = Figure().subplots()
    assert plot_drive.plot_drive(ws, plan, rep.track, reference=rep.trajectory, ax=ax) is ax
    assert len(ax.lines) == 5
    axes = plot_drive.plot_speeds(rep.trajectory, rep.track)
    assert len(axes) == 2 and len(axes[0].lines) == 2


def test_cli_drive_end_to_end(tmp_path):
    from arnold_ccpp.cli import main

    plan_dir = tmp_path / "plan"
    assert main(["plan", "--out", str(plan_dir), "--grid", "0", "10", "1.0", "--quiet"]) == 0
    out = tmp_path / "drive"
    args = ["drive", "--plan", str(plan_dir / "report.json"), "--out", str(out), "--quiet",
            "--offset", "0.1", "0", "0.1", "--noise", "0.001", "--seed", "3", "--dt", "0.5"]  # fmt: skip
    assert main(args) == 0
    names = {p.name for p in out.iterdir()}
    assert names == {"trajectory.csv", "driven.csv", "nav_path.json", "nav_path.yaml",
                     "drive.json", "drive.png", "speeds.png"}  # fmt: skip
    doc = json.loads((out / "drive.json").read_text())
    assert doc["version"] == ac.__version__ and doc["parameters"]["track"]["seed"] == 3
    assert doc["trajectory"]["turns"] > 0 and doc["tracking"]["max_error_m"] >= 0.1 - 1e-12
    assert main(args) == 2  # non-empty --out without --force
    bad = ["drive", "--plan", str(plan_dir / "report.json"), "--out", str(tmp_path / "b"),
           "--wheel-base", "-1"]  # fmt: skip
    assert main(bad) == 2
    # Refused inside the drive (after --out was checked): no folder is left behind.
    assert main([*bad[:5], "--dt", "0"]) == 2
    assert not (tmp_path / "b").exists()
    assert (
        main(["drive", "--plan", str(tmp_path / "missing.json"), "--out", str(tmp_path / "m")]) == 1
    )


def test_cli_drive_without_matplotlib_writes_the_data(tmp_path, monkeypatch, capsys):
    import sys

    from arnold_ccpp.cli import main

    plan_dir = tmp_path / "plan"
    plan_dir.mkdir()
    (plan_dir / "path.csv").write_text("x,y\n1,1\n3,1\n3,3\n")
    (plan_dir / "report.json").write_text(
        json.dumps({"parameters": {"workplace": {"width": 4.0, "height": 4.0, "cell": 1.0}}})
    )
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    out = tmp_path / "d"
    assert main(["drive", "--plan", str(plan_dir / "report.json"), "--out", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == {
        "trajectory.csv", "driven.csv", "nav_path.json", "nav_path.yaml", "drive.json"
    }  # fmt: skip
    assert "matplotlib not installed" in capsys.readouterr().out


def test_cli_drive_rejects_bad_plan_files(tmp_path):
    from arnold_ccpp.cli import main

    (tmp_path / "report.json").write_text("{not json")
    assert (
        main(["drive", "--plan", str(tmp_path / "report.json"), "--out", str(tmp_path / "o")]) == 2
    )
    (tmp_path / "report.json").write_text(json.dumps({"parameters": {}}))
    (tmp_path / "path.csv").write_text("x,y\n1,1\n2,2\n")
    assert (
        main(["drive", "--plan", str(tmp_path / "report.json"), "--out", str(tmp_path / "o")]) == 2
    )
    (tmp_path / "report.json").write_text(
        json.dumps({"parameters": {"workplace": {"width": 4.0, "height": 4.0, "cell": 1.0}}})
    )
    (tmp_path / "path.csv").write_text("x,y\n1,zz\n")
    assert (
        main(["drive", "--plan", str(tmp_path / "report.json"), "--out", str(tmp_path / "o")]) == 2
    )
    assert not (tmp_path / "o").exists() or not any((tmp_path / "o").iterdir())


def test_cli_drive_on_a_map_plan(tmp_path):
    from pathlib import Path

    from arnold_ccpp.cli import main

    if not hasattr(ac.Workplace, "from_array"):
        pytest.skip("map workplaces are not available in this build")
    door = str(Path(__file__).parent / "data" / "maps" / "door" / "map.yaml")
    plan_dir = tmp_path / "plan"
    quick = ["--grid", "0", "10", "1", "--horizons", "800:900:100", "--threshold", "0.2",
             "--max-iterations", "5000", "--quiet"]  # fmt: skip
    argv = ["plan", "--map", door, "--cell", "0.5", "--robot-radius", "0.2", "--start", "1", "2",
            "--target", "0.3", "--out", str(plan_dir), *quick]  # fmt: skip
    assert main(argv) == 0
    report = str(plan_dir / "report.json")
    # The plan was made on a map: drive needs it (and refuses another map's digest).
    assert main(["drive", "--plan", report, "--out", str(tmp_path / "a"), "--quiet"]) == 2
    out = tmp_path / "b"
    argv = ["drive", "--plan", report, "--map", door, "--robot-radius", "0.2", "--out", str(out),
            "--quiet", "--dt", "0.2"]  # fmt: skip
    assert main(argv) == 0
    doc = json.loads((out / "drive.json").read_text())
    assert isinstance(doc["driven_collisions"], int)
    assert doc["parameters"]["workplace"]["kind"] == "map"
    # The map frame: the drive starts at the plan's start (1, 2).
    first = (out / "trajectory.csv").read_text().splitlines()[1].split(",")
    assert (float(first[1]), float(first[2])) == (1.0, 2.0)
