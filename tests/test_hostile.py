"""Hostile input and hard stops: bounded memory, prompt Ctrl-C, fork safety, no silent inf/NaN.

Calls that could abort, exhaust memory or hang run in a child process (with a memory ceiling where
it matters and a timeout), so a failure fails the test instead of killing or blocking pytest.
"""

import itertools
import json
import os
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import arnold_ccpp as ac

ROBOT, WS = ac.ChaoticRobot(), ac.Workplace()

#: What a child may use: generous for every call below, far below what the defects allocated.
CEILING = 3 << 30


def run_child(code: str, *, timeout: float = 120, ceiling: int | None = CEILING, env=None):
    """Runs `code` in a fresh interpreter under an address-space ceiling; returns the process."""
    prelude = textwrap.dedent(
        f"""
        import resource
        if {ceiling!r} is not None:
            resource.setrlimit(resource.RLIMIT_AS, ({ceiling!r}, {ceiling!r}))
        """
    )
    return subprocess.run(
        [sys.executable, "-c", prelude + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )


def last_json(proc) -> dict:
    assert proc.returncode == 0, (proc.returncode, proc.stdout, proc.stderr)
    return json.loads(proc.stdout.strip().splitlines()[-1])


# --- Memory -----------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_a_long_horizon_search_runs_in_memory_that_does_not_scale_with_the_block(mode):
    # 16 lanes x 3e7 rows x 24 bytes = 11.5 GB in the old fast block; 0.5 GB now (one trajectory).
    proc = run_child(
        f"""
        import json, arnold_ccpp as ac
        c = ac.build_candidates(ac.Workplace(), ac.ChaoticRobot(mode={mode!r}), [[1.0, 1.0]],
                                [3 * 10**7], 0.0, threads=1)
        print(json.dumps({{"records": len(c), "n": int(c.horizons[0])}}))
        """,
        ceiling=2 << 30,
    )
    assert last_json(proc) == {"records": 1, "n": 3 * 10**7}


def test_the_search_memory_budget_is_checked_first_and_can_be_raised():
    t0 = time.perf_counter()
    with pytest.raises(ac.LimitError, match="max_memory"):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [10**8], 0.0, max_memory=10**9)
    assert time.perf_counter() - t0 < 1.0  # refused before any integration
    # 1e8 steps need 1.6 GB per thread (16 bytes per step): two threads pass the default 2 GiB,
    # unless only one block of starts exists (one worker then).
    with pytest.raises(ac.LimitError, match="working memory"):
        ac.build_candidates(WS, ROBOT, np.ones((32, 2)), [10**8], 0.0, threads=2)
    small = ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [300], 0.0, max_memory=10**6)
    assert len(small) == 1
    with pytest.raises(ac.LimitError):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [300], 0.0, max_memory=1000)


@pytest.mark.parametrize(
    "horizons",
    [range(1, 10**10), range(1, 10**30), range(10**40, 1, -1), itertools.count(1)],
    ids=["range-1e10", "range-1e30", "reversed-1e40", "endless-generator"],
)
def test_horizons_are_not_materialised_past_the_records_limit(horizons):
    t0 = time.perf_counter()
    with pytest.raises(ac.LimitError, match="records"):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], horizons, 0.0, max_records=1000)
    assert time.perf_counter() - t0 < 1.0


def test_the_default_records_limit_bounds_a_huge_range_arithmetically():
    t0 = time.perf_counter()
    with pytest.raises(ac.LimitError, match="records"):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], range(1, 10**10))
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize("mode", ["position", "fold"])
def test_mirror_reflections_are_bounded_before_they_are_recorded(mode):
    # A step of 1e6 on a 1 x 1 workplace reflects about 1e6 times per step and axis; with speed
    # 1e200 the old position mode looped for ever.
    for speed, limit in [(1e7, 1000), (1e200, 10**6)]:
        proc = run_child(
            f"""
            import json, arnold_ccpp as ac
            r = ac.ChaoticRobot(speed={speed!r}, step=0.1)
            try:
                ac.mirror_mapping(ac.Workplace(1.0, 1.0, 0.5), r, (0.5, 0.5), 100, mirror_mode={mode!r},
                                  max_points={limit})
            except ac.LimitError as e:
                print(json.dumps({{"error": str(e)}}))
            """,
            timeout=30,
        )
        assert "reflections" in last_json(proc)["error"]


def test_a_reflection_rich_run_within_the_bound_records_every_reflection():
    robot = ac.ChaoticRobot(speed=30.0, step=0.1)  # 3 per step on a 1 x 1 workplace
    run = ac.mirror_mapping(ac.Workplace(1.0, 1.0, 0.5), robot, (0.5, 0.5), 200, mirror_mode="fold")
    assert run.reflections == len(run.reflection_points) > 200
    assert ((run.path >= 0) & (run.path <= 1)).all()


def test_lyapunov_step_limit_counts_the_work_done():
    t0 = time.perf_counter()
    with pytest.raises(ac.LimitError, match="Lyapunov steps"):
        ac.lyapunov_exponents(time=1e12)
    # A renormalisation interval longer than the run does not stretch the run: 100 steps.
    assert np.all(np.isfinite(ac.lyapunov_exponents(time=1.0, renormalize_every=10**9)))
    assert time.perf_counter() - t0 < 1.0


@pytest.mark.parametrize(
    "args", [(0.0, 1e308, 1e-10), (-1e308, 1e308, 1.0), (0.0, 10.0, 5e-324), (0.0, 1e20, 1.0)]
)
def test_start_grid_overflow_is_a_limit_error(args):
    with pytest.raises(ac.LimitError, match="start grid"):
        ac.start_grid(*args)


# --- Ctrl-C -----------------------------------------------------------------------------------

INTERRUPT = """
import os, signal, sys, threading, time
# A suite started from a background job hands its children SIGINT ignored: set the handler.
signal.signal(signal.SIGINT, signal.default_int_handler)
import numpy as np
import arnold_ccpp as ac
slow = ac.ChaoticRobot(integrator="rk4", mode={mode!r})
def call(scale):
{body}
t0 = time.perf_counter()
call(1 / 40)
estimate = 40 * (time.perf_counter() - t0)
print("estimate", estimate, flush=True)
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
sent = time.perf_counter() + 0.5
try:
    call(1.0)
except KeyboardInterrupt:
    print("latency", time.perf_counter() - sent, flush=True)
    sys.exit(42)
print("finished", flush=True)
"""

LONG_CALLS = {
    # One start, one long horizon: a single block of the search is the whole work.
    "search-exact": (
        "exact",
        "ac.build_candidates(ac.Workplace(), slow, [[1.0, 1.0]], [int(2e7 * scale)], 0.0)",
    ),
    "search-fast": (
        "fast",
        "ac.build_candidates(ac.Workplace(), slow, [[1.0, 1.0]], [int(6e7 * scale)], 0.0)",
    ),
    # A fast block of 16 starts with many horizons: the scoring of one block is long.
    "search-fast-block": (
        "fast",
        "ac.build_candidates(ac.Workplace(), slow, np.ones((16, 2)), "
        "range(100_000, 100_000 + int(4000 * scale)), 0.0)",
    ),
    "trajectory": ("exact", "slow.trajectory((1.0, 1.0), int(2e7 * scale))"),
    "states": ("exact", "slow.states((1.0, 1.0), int(2.5e7 * scale))"),
    "mirror": (
        "exact",
        "ac.mirror_mapping(ac.Workplace(), slow, (10.0, 10.0), int(2e7 * scale))",
    ),
    # (A long unrenormalised stretch overflows the tangent matrix, a NonFiniteError, so the long
    # unit is the transient.)
    "lyapunov": ("exact", "ac.lyapunov_exponents(time=1.0, transient=4e5 * scale)"),
    # The greedy planner evaluating candidates whose trajectories are long.
    "plan-greedy": (
        "exact",
        "n = int(1e7 * scale); ws = ac.Workplace()\n"
        "c = ac.CandidateSet(starts=np.ones((4, 2)), horizons=np.full(4, n), "
        "mapped_starts=np.full((4, 2), 10.0), mapped_ends=np.full((4, 2), 10.0), "
        "coverage=np.full(4, 0.5), robot=slow, workplace=ws, threshold=0.0, "
        "search_horizons=(n,), n_starts=4)\n"
        "ac.plan_coverage(ws, slow, (10.0, 10.0), 0.99, c, selection='greedy')",
    ),
}


@pytest.mark.parametrize("name", list(LONG_CALLS))
def test_ctrl_c_stops_one_long_unit_of_work_within_a_second(name):
    mode, body = LONG_CALLS[name]
    body = textwrap.indent(body, "    ")
    script = INTERRUPT.format(mode=mode, body=body)
    proc = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 42, (proc.stdout, proc.stderr)
    values = dict(line.split() for line in proc.stdout.split("\n") if line)
    estimate, latency = float(values["estimate"]), float(values["latency"])
    # Stated latency: Ctrl-C ends any call within a second (measured: a few hundredths).
    assert latency < 1.0, (latency, estimate)
    # The whole call would have run far longer than it took to stop.
    assert estimate > 3.0, estimate


# --- fork -------------------------------------------------------------------------------------

FORK = """
import json, multiprocessing as mp, os, sys
import numpy as np
import arnold_ccpp as ac

def search(_):
    c = ac.build_candidates(ac.Workplace(), ac.ChaoticRobot(mode={mode!r}), ac.start_grid(0, 3, 0.5),
                            [200, 400], 0.0)
    return c.coverage.tobytes().hex() + c.mapped_ends.tobytes().hex()

def plan(_):
    ws, robot = ac.Workplace(), ac.ChaoticRobot(mode={mode!r})
    c = ac.build_candidates(ws, robot, ac.start_grid(0, 3, 0.5), [200, 400], 0.0)
    return ac.plan_coverage(ws, robot, (10.0, 10.0), 0.5, c, selection="greedy").path.tobytes().hex()

if __name__ == "__main__":
    parent = (search(0), plan(0))  # the parent's pool is now running
    out = {{}}
    for method in ("fork", "spawn"):
        with mp.get_context(method).Pool(2) as pool:
            out[method] = [pool.map(search, range(2)), pool.map(plan, range(2))]
    pid = os.fork()
    if pid == 0:
        ok = search(0) == parent[0] and plan(0) == parent[1]
        os._exit(0 if ok else 3)
    _, status = os.waitpid(pid, 0)
    same = all(r == [parent[0]] * 2 and p == [parent[1]] * 2 for r, p in out.values())
    print(json.dumps({{"same": same, "os_fork_status": status}}))
"""


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_forked_and_spawned_children_compute_the_parents_bits(mode, tmp_path):
    # From a file: spawned workers import the script's functions by name.
    script = tmp_path / "fork_check.py"
    script.write_text(FORK.format(mode=mode))
    proc = run_child(
        f"import runpy; runpy.run_path({str(script)!r}, run_name='__main__')",
        timeout=120,
        ceiling=None,
    )
    assert last_json(proc) == {"same": True, "os_fork_status": 0}


# --- Non-finite and extreme numbers -----------------------------------------------------------


@pytest.mark.parametrize("mode", ["fast", "exact"])
def test_an_overflowing_robot_raises_non_finite_naming_the_step(mode):
    wild = ac.ChaoticRobot(speed=1e308, step=10.0, mode=mode)
    for call in (
        lambda: wild.trajectory((1.0, 1.0), 5),
        lambda: wild.states((1.0, 1.0), 5),
        lambda: ac.build_candidates(WS, wild, [[1.0, 1.0], [2.0, 2.0]], [5], 0.0),
        lambda: ac.mirror_mapping(WS, wild, (10.0, 10.0), 5),
    ):
        with pytest.raises(ac.NonFiniteError, match="step 1"):
            call()
    # A non-finite error is an ArithmeticError, not a documented ValueError.
    assert issubclass(ac.NonFiniteError, ArithmeticError)


def test_a_plan_never_holds_nan():
    # Records scored by a sane robot, regenerated by one whose speed overflows.
    cands = ac.build_candidates(WS, ROBOT, ac.start_grid(0, 2, 1.0), [100], 0.0)
    wild = ac.ChaoticRobot(speed=1e308, step=10.0)
    wild_set = ac.CandidateSet(
        starts=cands.starts, horizons=cands.horizons, mapped_starts=cands.mapped_starts,
        mapped_ends=cands.mapped_ends, coverage=cands.coverage, robot=wild, workplace=WS,
        threshold=0.0, search_horizons=(100,), n_starts=cands.n_starts,
    )  # fmt: skip
    for selection in ("nearest", "greedy"):
        with pytest.raises(ac.NonFiniteError):
            ac.plan_coverage(WS, wild, (10.0, 10.0), 0.9, wild_set, selection=selection)


def test_huge_flow_states_move_as_far_as_the_equations_allow():
    # |d(x, y, z)/dt| <= |A| + |B| + |C| per component and the robot moves at speed v, so one
    # Heun step changes z by at most h (|B| + |C|) and the position by at most v h.
    for robot, start in [
        (ac.ChaoticRobot(), (1e18, 0.5)),
        (ac.ChaoticRobot(), (-3e15, 7.0)),
        (ac.ChaoticRobot(ac.Arnold(a=1e17)), (1.0, 1.0)),
        (ac.ChaoticRobot(ac.Arnold(a=1e17), integrator="rk4"), (1.0, 1.0)),
    ]:
        s = robot.states(start, 200)
        assert np.isfinite(s).all()
        dz = np.abs(np.diff(s[:, 2]))
        assert dz.max() <= robot.step * (robot.system.b + robot.system.c) * (1 + 1e-12)
        dp = np.hypot(*np.diff(s[:, 3:], axis=0).T)
        assert dp.max() <= robot.speed * robot.step * (1 + 1e-12)
        # Fast mode's sines and cosines of huge arguments are std's, so fast follows exact (with
        # A = 1e17 the two differ in the last bits of x ~ 1e16, whose cosines then differ).
        if robot.system.a == 1.0:
            exact = ac.ChaoticRobot(robot.system, integrator=robot.integrator, mode="exact")
            e = exact.states(start, 3)
            assert np.allclose(s[:4, 1:], e[:, 1:], rtol=0, atol=1e-12)


def _exact_segment_cells(ws: ac.Workplace, a, b) -> int:
    """Cells whose closed box meets the segment a -> b, in exact rational arithmetic."""
    from fractions import Fraction as Fr

    a, b = [Fr(v) for v in a], [Fr(v) for v in b]
    nx, ny = ws.shape[1], ws.shape[0]
    c = Fr(ws.cell)
    count = 0
    for iy in range(ny):
        for ix in range(nx):
            box = [
                ix * c,
                min((ix + 1) * c, Fr(ws.width)),
                iy * c,
                min((iy + 1) * c, Fr(ws.height)),
            ]
            t0, t1, hit = Fr(0), Fr(1), True
            for k in range(2):
                d = b[k] - a[k]
                lo, hi = box[2 * k], box[2 * k + 1]
                if d == 0:
                    hit &= lo <= a[k] <= hi
                    continue
                u, v = sorted(((lo - a[k]) / d, (hi - a[k]) / d))
                t0, t1 = max(t0, u), min(t1, v)
            count += hit and t0 <= t1
    return count


@pytest.mark.parametrize("scale", [1e16, 1e100, 1e300])
def test_segment_coverage_of_far_endpoints_matches_an_exact_reference(scale):
    rng = np.random.default_rng(2019)
    ws = ac.Workplace(8.0, 6.0, 1.0)
    for _ in range(40):
        p = rng.uniform([0.0, 0.0], [8.0, 6.0])
        angle = rng.uniform(0, 2 * np.pi)
        d = np.array([np.cos(angle), np.sin(angle)])
        a, b = p - scale * rng.uniform(1, 3) * d, p + scale * rng.uniform(1, 3) * d
        got = round(ws.coverage(np.array([a, b]), method="segments") * 48)
        assert got == _exact_segment_cells(ws, a, b), (a, b)
