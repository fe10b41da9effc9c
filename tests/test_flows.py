"""The robot over flows other than the Arnold flow: equations against an independent NumPy
reference, every capability end to end, a user's flow from Python callables, the Arnold robot
unchanged, and bad input."""

import math
import pickle

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp.flows import FLOWS, flow_by_name

WS = ac.Workplace(20.0, 20.0, 1.0)


def reference_rhs(f, u):
    """The vector fields written out independently of the core."""
    x, y, z = u
    if isinstance(f, ac.Lorenz):
        return [f.sigma * (y - x), x * (f.rho - z) - y, x * y - f.beta * z]
    if isinstance(f, ac.Chen):
        return [f.a * (y - x), (f.c - f.a) * x - x * z + f.c * y, x * y - f.b * z]
    if isinstance(f, ac.Lu):
        return [f.a * (y - x), -x * z + f.c * y, x * y - f.b * z]
    if isinstance(f, ac.Rossler):
        return [-y - z, x + f.a * y, f.b + z * (x - f.c)]
    if isinstance(f, ac.Chua):
        if f.diode == "cubic":
            g = f.c3 * x**3 + f.c1 * x
        else:
            g = f.m1 * x + 0.5 * (f.m0 - f.m1) * (abs(x + 1) - abs(x - 1))
        return [f.alpha * (y - x - g), x - y + z, -f.beta * y]
    if isinstance(f, ac.Sprott):
        return [y * z, x - y, 1 - x * y] if f.case == "B" else [y * z, x - y, 1 - x * x]
    assert isinstance(f, ac.Arnold)
    return [f.a * math.sin(z) + f.c * math.cos(y), f.b * math.sin(x) + f.a * math.cos(z),
            f.c * math.sin(y) + f.b * math.cos(x)]  # fmt: skip


@pytest.mark.parametrize("name", list(FLOWS))
def test_field_and_jacobian(name):
    f = flow_by_name(name)
    u = (0.3, -1.7, 2.2)
    np.testing.assert_allclose(f.rhs(u), reference_rhs(f, u), rtol=1e-14, atol=1e-14)
    h = 1e-6
    fd = np.column_stack([
        (np.asarray(reference_rhs(f, np.add(u, e))) - reference_rhs(f, np.subtract(u, e)))
        / (2 * h) for e in h * np.eye(3)
    ])  # fmt: skip
    np.testing.assert_allclose(f.jacobian(u), fd, rtol=1e-6, atol=1e-6)


def heun_reference(robot, start, n):
    """The robot's 5-D Heun steps in NumPy: flow scaled by τ, xr' = v cos θ, yr' = v sin θ."""
    f, tau, v, h = robot.flow, robot.time_scale, robot.speed, robot.step
    k = "xyz".index(robot.heading)

    def rhs(s):
        fx = tau * np.asarray(reference_rhs(f, s[:3]))
        return np.array([*fx, v * math.cos(s[k]), v * math.sin(s[k])])

    s = np.array([*f.seed(start), *start])
    out = [s[3:].copy()]
    for _ in range(n):
        k1 = rhs(s)
        k2 = rhs(s + h * k1)
        s = s + 0.5 * h * (k1 + k2)
        out.append(s[3:].copy())
    return np.array(out)


@pytest.mark.parametrize("name", ["lorenz", "rossler", "chua", "sprott-b"])
def test_short_trajectory_matches_numpy(name):
    robot = ac.ChaoticRobot(flow=flow_by_name(name))
    path = robot.trajectory((3.0, 7.0), 100)
    assert path.shape == (101, 2) and path.dtype == np.float64
    np.testing.assert_allclose(path, heun_reference(robot, (3.0, 7.0), 100), atol=1e-9)


def test_defaults_and_seeding():
    r = ac.ChaoticRobot(flow=ac.Lorenz())
    assert (r.heading, r.time_scale) == (ac.Lorenz().default_heading, 0.0125)
    assert r.states((0.5, 2.0), 1)[0, :3].tolist() == list(ac.Lorenz().seed((0.5, 2.0)))
    fixed = ac.ChaoticRobot(flow=ac.Lorenz(), arnold_state="fixed")
    assert fixed.states((0.5, 2.0), 1)[0, :3].tolist() == [1.0, 1.0, 1.0]
    assert ac.ChaoticRobot(flow=ac.Rossler(), heading="x").heading == "x"
    assert r.params()["system"] == "lorenz" and r.params()["time_scale"] == 0.0125


def test_arnold_robot_unchanged():
    old = ac.ChaoticRobot(system=ac.Arnold())
    assert old == ac.ChaoticRobot() == ac.ChaoticRobot(ac.Arnold())
    assert old.system is old.flow
    assert "time_scale" not in old.params()
    p = old.trajectory((1.0, 1.0), 500)
    # The paper's seeding (xr0, yr0, 0) and the Arnold flow's NumPy reference over a short run.
    exact = ac.ChaoticRobot(mode="exact")
    np.testing.assert_array_equal(exact.states((1.0, 1.0), 1)[0], [1.0, 1.0, 0.0, 1.0, 1.0])
    np.testing.assert_allclose(p[:50], heun_reference(exact, (1.0, 1.0), 49), atol=1e-12)
    # A time scale other than 1 leaves the fast path: fast == exact then.
    slow = ac.ChaoticRobot(time_scale=0.5)
    np.testing.assert_array_equal(
        slow.trajectory((1.0, 1.0), 300),
        ac.ChaoticRobot(time_scale=0.5, mode="exact").trajectory((1.0, 1.0), 300),
    )


def test_every_capability_with_another_flow():
    robot = ac.ChaoticRobot(flow=ac.Chen())
    grid = ac.start_grid(0.0, 10.0, 0.5)
    greedy = ac.greedy_candidates(WS, robot, starts=grid)
    nearest = ac.build_candidates(WS, robot, starts=grid, horizons=[400, 800], threshold=0.0)
    for sel, cands in (("greedy", greedy), ("nearest", nearest)):
        plan = ac.plan_coverage(WS, robot, start=(10.0, 10.0), target=0.9, candidates=cands,
                                selection=sel)  # fmt: skip
        assert plan.status == "reached" and plan.coverage >= 0.9
        assert np.allclose(plan.path[0], (10.0, 10.0))
    run = ac.mirror_mapping(WS, robot, start=(10.0, 10.0), n=3000, mirror_mode="position")
    assert np.all((run.path >= 0) & (run.path <= 20)) and run.coverage > 0.1
    d = ac.drive.chaotic_drive(robot, start=(1.0, 1.0), n=200)
    assert np.all(np.isfinite(d.states))
    curve = ac.coverage_vs_iterations(WS, robot, (1.0, 1.0), [100, 1000])
    assert curve.coverage[0] <= curve.coverage[1]


def test_candidates_independent_of_thread_count():
    robot = ac.ChaoticRobot(flow=ac.Chua())
    grid = ac.start_grid(0.0, 20.0, 4.0)
    one = ac.build_candidates(WS, robot, starts=grid, horizons=[300], threshold=0.0, threads=1)
    two = ac.build_candidates(WS, robot, starts=grid, horizons=[300], threshold=0.0, threads=2)
    np.testing.assert_array_equal(one.coverage, two.coverage)
    np.testing.assert_array_equal(one.mapped_ends, two.mapped_ends)


def test_lyapunov_of_other_flows():
    lo = ac.Lorenz()
    ex = ac.lyapunov_exponents(lo, time=200.0)
    assert abs(ex.sum() + (lo.sigma + 1 + lo.beta)) < 2e-3  # the divergence, exactly
    assert abs(ex[0] - 0.9056) < 0.05  # Sprott (2003)
    sb = ac.lyapunov_exponents(ac.Sprott("B"), time=200.0)
    assert abs(sb.sum() + 1.0) < 1e-4


def test_renormalize_every_longer_than_the_run():
    # One step, renormalised once at its end (it used to run 10**9 steps into an overflow).
    ex = ac.lyapunov_exponents(time=0.01, step=0.01, transient=0, renormalize_every=10**9)
    assert np.all(np.isfinite(ex)) and abs(ex.sum()) < 1e-9  # the Arnold flow keeps volume
    # An interval that lets the tangent overflow is named.
    with pytest.raises(ac.ParameterError, match="renormalize_every"):
        ac.lyapunov_exponents(ac.Lorenz(), time=1000.0, transient=0, renormalize_every=10**5)


def lorenz_py(x, y, z):
    return (10.0 * (y - x), x * (28.0 - z) - y, x * y - (8.0 / 3.0) * z)


def test_user_flow_matches_the_shipped_one():
    user = ac.UserFlow(lorenz_py, reference=(1.0, 1.0, 1.0), radius=(10.0, 10.0),
                       time_scale=0.0125)  # fmt: skip
    a = ac.ChaoticRobot(flow=user, mode="exact")
    b = ac.ChaoticRobot(flow=ac.Lorenz(), mode="exact")
    # Same arithmetic in the same order: the same bits over a short horizon.
    np.testing.assert_array_equal(a.trajectory((3.0, 4.0), 300), b.trajectory((3.0, 4.0), 300))
    # The Jacobian by central differences when none is given.
    np.testing.assert_allclose(user.jacobian((1, 2, 3)), ac.Lorenz().jacobian((1, 2, 3)),
                               rtol=1e-6, atol=1e-6)  # fmt: skip
    cands = ac.build_candidates(WS, a, starts=ac.start_grid(0, 10, 2.5), horizons=[300],
                                threshold=0.0)  # fmt: skip
    # 25 records of 300 iterations: a small target the planner must reach end to end.
    plan = ac.plan_coverage(WS, a, target=0.1, candidates=cands, selection="greedy")
    assert plan.status == "reached" and plan.coverage >= 0.1
    assert pickle.loads(pickle.dumps(b)) == b


def test_user_flow_failures():
    def boom(x, y, z):
        if x > 5:
            raise RuntimeError("boom")
        return (1.0, 0.0, 0.0)

    robot = ac.ChaoticRobot(flow=ac.UserFlow(boom, reference=(0.0, 0.0, 0.0), radius=(0, 0)))
    with pytest.raises(ac.NonFiniteError) as info:
        robot.trajectory((0.0, 0.0), 100)
    # the error names the callable, where it failed and its exception, which is the cause
    assert "rhs_fn failed at (x, y, z) = (" in str(info.value) and "boom" in str(info.value)
    assert isinstance(info.value.__cause__, RuntimeError)
    # a later failure of a shipped flow is not blamed on it
    with pytest.raises(ac.NonFiniteError) as info:
        ac.ChaoticRobot(flow=ac.Lorenz(sigma=1e300)).trajectory((1.0, 1.0), 100)
    assert "rhs_fn" not in str(info.value) and info.value.__cause__ is None
    bad_jacobian = ac.UserFlow(lorenz_py, jacobian_fn=lambda x, y, z: [[1.0, 2.0]],
                               reference=(1.0, 1.0, 1.0), radius=(10.0, 10.0))  # fmt: skip
    with pytest.raises(ac.NonFiniteError, match="jacobian_fn failed .* length 3"):
        ac.lyapunov_exponents(bad_jacobian, time=10.0)

    calls = []

    def interrupted(x, y, z):
        calls.append(x)
        if len(calls) > 1:  # the constructor's check passes; Ctrl-C arrives during the run
            raise KeyboardInterrupt
        return lorenz_py(x, y, z)

    # Ctrl-C that arrives inside a callable is Ctrl-C, not a non-finite state
    with pytest.raises(KeyboardInterrupt):
        ac.ChaoticRobot(flow=ac.UserFlow(interrupted)).trajectory((0.0, 0.0), 10)
    blow = ac.UserFlow(lambda x, y, z: (x * x, 0.0, 0.0), reference=(1.0, 0.0, 0.0),
                       radius=(0.0, 0.0))  # fmt: skip
    with pytest.raises(ac.NonFiniteError):
        ac.ChaoticRobot(flow=blow).states((0.0, 0.0), 1000)
    with pytest.raises(ac.ParameterError, match="rhs_fn"):
        ac.UserFlow(lambda x, y, z: (1.0, 2.0))


@pytest.mark.parametrize(
    ("make", "exc", "words"),
    [
        (lambda: ac.Lorenz(sigma=float("nan")), ac.ParameterError, ["sigma", "nan"]),
        (lambda: ac.Sprott("Z"), ac.ParameterError, ["case", "'Z'"]),
        (lambda: ac.Chua(diode="x"), ac.ParameterError, ["diode", "cubic"]),
        (lambda: ac.ChaoticRobot(flow=ac.Lorenz(), time_scale=0.0), ac.ParameterError,
         ["time_scale", "0"]),
        (lambda: ac.ChaoticRobot(flow="lorenz"), TypeError, ["flow"]),
        (lambda: ac.ChaoticRobot(flow=ac.Lorenz(), system=ac.Arnold()), TypeError, ["system"]),
        (lambda: ac.lyapunov_exponents("lorenz"), TypeError, ["system"]),
    ],
)  # fmt: skip
def test_bad_input(make, exc, words):
    with pytest.raises(exc) as info:
        make()
    for w in words:
        assert w in str(info.value)


def test_cli_flows_names_a_bad_flow(capsys):
    from arnold_ccpp.cli import main

    assert main(["flows", "--flows", "arnold,nope"]) != 0
    err = capsys.readouterr().err
    assert "'nope'" in err and "lorenz" in err
