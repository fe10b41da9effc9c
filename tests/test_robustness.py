"""Misuse, limits and faults: only documented exceptions, interrupts, threads, files."""

import json
import math
import numbers
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import arnold_ccpp as ac
from arnold_ccpp import _io, cli

# What the package documents it raises (errors.py, the README's "Errors and limits"): its own
# exceptions (ParameterError is also a ValueError) and TypeError for wrong types. A bare
# ValueError, OverflowError or IndexError escaping from inside is a bug.
DOCUMENTED = (ac.ArnoldError, TypeError)

# The extremes the Rust proptests use: huge, subnormal, signed zeros.
EXTREME = st.sampled_from([-0.0, 5e-324, -5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                           -1.7976931348623157e308, 1e300, -1e300])  # fmt: skip
FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True), EXTREME)

anything = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**70), 2**70),
    FLOAT,
    st.text(max_size=5),
    st.tuples(FLOAT, FLOAT),
    st.tuples(st.integers(-5, 30), st.integers(-5, 30), st.integers(-5, 30)),
    st.lists(FLOAT, max_size=4),
    st.just(np.zeros((0, 2))),
    st.just(np.full((3, 2), np.nan)),
    st.just(np.ones((2, 3))),
    st.just(np.array([["x", "y"]])),
    st.just(object()),
)


def _only_documented(call):
    try:
        call()
    except DOCUMENTED as exc:
        assert str(exc), f"{type(exc).__name__} without a message"


@given(anything, anything, anything, anything)
def test_constructors_raise_only_documented_errors(a, b, c, d):
    _only_documented(lambda: ac.Workplace(a, b, c))
    _only_documented(lambda: ac.Arnold(a, b, c))
    _only_documented(lambda: ac.ChaoticRobot(heading=a, speed=b, step=c, arnold_state=d))
    _only_documented(lambda: ac.ChaoticRobot(integrator=a, mode=b))
    _only_documented(lambda: ac.start_grid(a, b, c))


ROBOT, WS = ac.ChaoticRobot(), ac.Workplace()


def _long_lyapunov(step: object, transient: object, time: object) -> bool:
    """Whether ``lyapunov_exponents(step=, transient=, time=)`` is a valid request of more than
    10^6 steps: it runs (up to the core's 10^9-step limit, minutes), and this test is about which
    errors come back, not about long runs (the step limit has its own test)."""
    vals = (step, transient, time)
    if not all(isinstance(x, numbers.Real) and not isinstance(x, bool) for x in vals):
        return False
    st, tr, tm = (float(x) for x in vals)  # type: ignore[arg-type]
    if not (math.isfinite(st) and st > 0 and math.isfinite(tr) and tr >= 0 and math.isfinite(tm)):
        return False
    work = tr / st + tm / st
    return 1e6 < work <= 1.01e9


@given(anything, anything, anything)
def test_methods_raise_only_documented_errors(a, b, c):
    _only_documented(lambda: ROBOT.trajectory(a, b, max_points=10_000))
    _only_documented(lambda: ROBOT.trajectory((1.0, 1.0), a))
    _only_documented(lambda: ROBOT.states(a, 5))
    _only_documented(lambda: WS.compress(a))
    _only_documented(lambda: WS.coverage(a))
    _only_documented(lambda: WS.coverage_curve(a))
    _only_documented(lambda: WS.visit_counts(a))
    _only_documented(lambda: WS.contraction(a, b))
    _only_documented(lambda: WS.contract(np.array([[1.0, 1.0], [2.0, 3.0]]), a))
    _only_documented(lambda: ac.lyapunov_exponents(state=a, time=1.0))
    if not _long_lyapunov(a, b, c):
        _only_documented(lambda: ac.lyapunov_exponents(step=a, transient=b, time=c))
    _only_documented(lambda: ac.sensitivity(ROBOT, a, b, 10))
    _only_documented(
        lambda: ac.coverage_vs_iterations(WS, ROBOT, (1.0, 1.0), [10, 20][: 1 + (a is True)])
    )
    _only_documented(lambda: ac.mirror_mapping(WS, ROBOT, a, 10))
    _only_documented(
        lambda: ac.mirror_mapping(WS, ROBOT, (5.0, 5.0), a, mirror_mode=b, until_reflections=c)
    )


SMALL = ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [300, 400], 0.0)


@given(anything, anything, anything)
def test_search_and_planner_raise_only_documented_errors(a, b, c):
    _only_documented(lambda: ac.build_candidates(WS, ROBOT, a, [300], 0.3))
    _only_documented(lambda: ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], a, b))
    _only_documented(lambda: ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [300], 0.3, threads=a))
    _only_documented(lambda: ac.plan_coverage(WS, ROBOT, a, b, SMALL, max_sections=3))
    _only_documented(lambda: ac.plan_coverage(WS, ROBOT, (5.0, 5.0), 0.5, SMALL, max_sections=a))
    _only_documented(lambda: ac.plan_coverage(WS, ROBOT, (5.0, 5.0), 0.5, SMALL, max_iterations=a))
    _only_documented(
        lambda: ac.plan_coverage(WS, ROBOT, (5.0, 5.0), 0.5, SMALL, min_factor=a, allow_reuse=b)
    )


@pytest.mark.parametrize(
    ("call", "error", "words"),
    [
        (lambda: ROBOT.trajectory((1.0, 1.0), 10**12), ac.LimitError, ["n", "limit"]),
        (lambda: ROBOT.trajectory((1.0, 1.0), 2**80), ac.LimitError, ["n", "limit"]),
        (lambda: ac.start_grid(0.0, 10.0, 10.0 / 31622), ac.LimitError, ["start grid", "limit"]),
        (lambda: ac.build_candidates(WS, ROBOT, horizons=[10**12]), ac.LimitError, ["horizons"]),
        (
            lambda: ac.build_candidates(WS, ROBOT, np.zeros((2_000_000, 2)), range(100, 1300, 100)),
            ac.LimitError,
            ["records"],
        ),
        (lambda: ac.Workplace(1e5, 1e5, 1.0), ac.LimitError, ["cells", "limit"]),
        (lambda: ac.lyapunov_exponents(time=1e12), ac.LimitError, ["Lyapunov steps"]),
        (
            lambda: ac.plan_coverage(WS, ROBOT, (1.0, 1.0), 0.5, SMALL, max_iterations=10**9),
            ac.LimitError,
            ["max_iterations"],
        ),
        (lambda: ac.mirror_mapping(WS, ROBOT, (1.0, 1.0), 10**10), ac.LimitError, ["n"]),
    ],
)
def test_limits_fail_fast_with_a_clear_error(call, error, words):
    t0 = time.perf_counter()
    with pytest.raises(error) as info:
        call()
    for w in words:
        assert w in str(info.value)
    assert time.perf_counter() - t0 < 5.0  # nothing was allocated or computed


def test_limits_can_be_raised():
    assert ac.build_candidates(WS, ROBOT, [[1.0, 1.0]], [300], 0.0, max_records=1).n_selected == 1
    with pytest.raises(ac.LimitError):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0], [2.0, 2.0]], [300], 0.0, max_records=1)
    with pytest.raises(ac.LimitError):
        ac.build_candidates(WS, ROBOT, [[1.0, 1.0], [2.0, 2.0]], [300], 0.0, max_starts=1)


@pytest.mark.parametrize(
    ("path", "target"),
    [
        (np.array([[3.0, 4.0], [5.0, 6.0]]), (0.0, 0.0)),
        (np.array([[3.0, 4.0], [5.0, 6.0]]), (20.0, 20.0)),
        (np.array([[3.0, 4.0], [5.0, 6.0]]), (0.0, 20.0)),
        (np.array([[3.0, 4.0], [3.0, 6.0]]), (3.0, 10.0)),
        (np.array([[0.0, 0.0]]), (20.0, 0.0)),
        (np.array([[20.0, 20.0], [0.0, 0.0]]), (20.0, 20.0)),
    ],
)
def test_degenerate_contractions_are_finite_and_inside(path, target):
    c = WS.contraction(path, target)
    assert np.isfinite(c.path).all() and tuple(c.path[0]) == target
    assert ((c.path >= 0) & (c.path <= 20)).all()
    assert all(np.isfinite(f) and 0 <= f <= 1 for f in c.factors)


def test_zero_extent_axis_and_one_cell_workplace():
    flat = np.column_stack([np.linspace(0, 5, 50), np.full(50, 2.0)])
    m = WS.compress(flat)
    assert (m[:, 1] == 10.0).all() and m[:, 0].max() == 20.0
    one = ac.Workplace(1.0, 1.0, 1.0)
    assert one.shape == (1, 1)
    assert one.coverage(one.compress(ROBOT.trajectory((0.5, 0.5), 100))) == 1.0
    p = ac.plan_coverage(
        one, ROBOT, (0.5, 0.5), 1.0, ac.build_candidates(one, ROBOT, [[0.5, 0.5]], [50])
    )
    assert p.status == "reached" and p.iterations == 0


# A search that takes minutes: exact mode, one thread, 1,002,001 starts (the paper's 10,201 take
# about 3 s this way). "ready" is printed from the first progress call, so the signal is sure to
# arrive while the Rust core is working, not before the call.
INTERRUPT_SCRIPT = textwrap.dedent(
    """
    import signal, sys, time
    # A suite started from a background job hands its children SIGINT ignored: set the handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    import arnold_ccpp as ac
    robot = ac.ChaoticRobot(mode="exact")
    starts = ac.start_grid(0, 10, 0.01)
    said = []
    def progress(done, total):
        if not said:
            said.append(done)
            print("ready", done, total, flush=True)
    t0 = time.perf_counter()
    try:
        ac.build_candidates(ac.Workplace(), robot, starts, threads=1, progress=progress)
    except KeyboardInterrupt:
        print("interrupted after", time.perf_counter() - t0, flush=True)
        sys.exit(42)
    print("finished", flush=True)
    """
)


def test_ctrl_c_stops_a_large_search():
    proc = subprocess.Popen(
        [sys.executable, "-c", INTERRUPT_SCRIPT], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout is not None
        ready = proc.stdout.readline().split()
        assert ready[0] == "ready"
        done, total = int(ready[1]), int(ready[2])
        assert done < total
        time.sleep(0.5)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        # Broken cancellation lets the search run on for minutes and KeyboardInterrupt comes only
        # at its end: the timeout turns that into a failure instead of a hang.
        out, _ = proc.communicate(timeout=30)
        stopped = time.perf_counter() - sent
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 42, out
    assert "interrupted" in out
    # The core polls for a cancel between blocks of 16 starts (milliseconds each): a few seconds
    # leave room for a loaded machine, and are far below the minutes the full search takes.
    assert stopped < 5.0, stopped


def test_concurrent_python_threads_get_sequential_results():
    starts = ac.start_grid(0, 10, 1.0)
    want_c = ac.build_candidates(WS, ROBOT, starts)
    want_t = ROBOT.trajectory((2.0, 3.0), 5000)
    got: dict[int, tuple] = {}

    def work(i):
        got[i] = (
            ac.build_candidates(WS, ROBOT, starts, threads=1 + i % 2),
            ROBOT.trajectory((2.0, 3.0), 5000),
        )

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for c, t in got.values():
        assert np.array_equal(c.coverage, want_c.coverage)
        assert np.array_equal(c.mapped_starts, want_c.mapped_starts)
        assert np.array_equal(t, want_t)


def test_a_failing_progress_callback_stops_the_search():
    # 160,801 starts in exact mode on one thread: minutes if the search ran to its end.
    calls: list[tuple[int, int]] = []

    def boom(done, total):
        calls.append((done, total))
        raise RuntimeError("stop here")

    robot = ac.ChaoticRobot(mode="exact")
    t0 = time.perf_counter()
    with pytest.raises(RuntimeError, match="stop here"):
        ac.build_candidates(WS, robot, ac.start_grid(0, 10, 0.025), threads=1, progress=boom)
    elapsed = time.perf_counter() - t0
    # Called once (the first report, about 100 ms in), mid-search, and never again.
    assert len(calls) == 1
    done, total = calls[0]
    assert done < total
    # The work stopped: far less than the full search (cancel is checked between blocks).
    assert elapsed < 10.0, elapsed


def test_atomic_write_keeps_the_old_file_on_failure(tmp_path):
    target = tmp_path / "report.json"
    _io.write_json(target, {"old": True})
    with pytest.raises(ZeroDivisionError):
        with _io.atomic_write(target) as fh:
            fh.write('{"half": ')
            1 / 0  # noqa: B018
    assert json.loads(target.read_text()) == {"old": True}
    assert sorted(os.listdir(tmp_path)) == ["report.json"]


def test_a_failure_part_way_leaves_earlier_outputs_intact(tmp_path, monkeypatch, capsys):
    from arnold_ccpp import plot

    def broken(ax, path):
        raise OSError("disk full")

    monkeypatch.setattr(plot, "save_figure", broken)
    out = tmp_path / "o"
    code = cli.main(["mirror", "--out", str(out), "--n", "200", "--quiet"])
    assert code == 1
    assert "disk full" in capsys.readouterr().err
    assert _io.written_files(str(out)) == ["path.csv", "report.json"]
    assert json.loads((out / "report.json").read_text())["iterations"] == 200
    # a '#' line on units and frame, the header, 201 points
    assert len((out / "path.csv").read_text().splitlines()) == 203


def test_out_must_be_a_folder(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert cli.main(["mirror", "--out", str(f), "--n", "10"]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_outputs_get_ordinary_permissions(tmp_path):
    target = tmp_path / "a.json"
    _io.write_json(target, {})
    umask = os.umask(0)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask
