"""Hostile input on the study verbs: limits checked before any work, missing map files, planners
that do not pickle, planners that hang (a per-task timeout), flows that diverge.

Each test is small (a few cells, a handful of tasks); the process-pool tests use one worker.
"""

import os
import pickle
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import study as st
from arnold_ccpp.study import study as study_mod

ROOT = Path(__file__).resolve().parents[1]
DOOR = ROOT / "tests" / "data" / "maps" / "door" / "map.yaml"
SMALL = ac.Workplace(4.0, 4.0, 1.0)


@pytest.fixture
def worker_path(monkeypatch):
    """Spawned workers import this module: the repository root on their PYTHONPATH."""
    paths = [str(ROOT), os.environ.get("PYTHONPATH", "")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in paths if p))


class Columns:
    """A quick planner of one's own: the cell centres column by column."""

    name = "columns"

    def params(self) -> dict[str, Any]:
        return {"name": self.name}

    def plan(self, ws, start=None, target=0.9, **_: Any):
        ny, nx = ws.shape
        pts = [(ix + 0.5, iy + 0.5) for ix in range(nx) for iy in range(ny)]
        return ac.Plan.from_path(ws, np.array(pts) * ws.cell, target, planner=self.params())


class Spin(Columns):
    """Never returns on its own: a busy loop in Python."""

    name = "spin"

    def plan(self, ws, start=None, target=0.9, **_: Any):
        while True:
            pass


class Stubborn(Columns):
    """Never returns and swallows every Exception, the timeout's too."""

    name = "stubborn"

    def plan(self, ws, start=None, target=0.9, **_: Any):
        while True:
            try:
                time.sleep(0.01)
            except Exception:
                pass


class Held(Columns):
    """Returns only once ``release`` is set (a hang that ends when the test is done)."""

    name = "held"
    release = threading.Event()

    def plan(self, ws, start=None, target=0.9, **kw: Any):
        self.release.wait(60)
        return super().plan(ws, start, target)


class Unpicklable(Columns):
    name = "unpicklable"

    def __init__(self) -> None:
        self.score = lambda x: x  # a lambda does not pickle


# Limits before any work ------------------------------------------------------------------------


def test_too_many_tasks_are_refused_before_expansion(tmp_path):
    # 10^7 random starts x 3 planners: counted (3 x 10^7), never drawn or expanded.
    s = ac.Study(SMALL, [ac.Sweep(), Columns(), ac.RandomWalk()], starts=10**7)
    assert s.count() == 3 * 10**7
    t0 = time.perf_counter()
    with pytest.raises(ac.LimitError) as e:
        s.tasks()
    msg = str(e.value)
    assert "30,000,000 tasks" in msg and "max_tasks = 1,000,000" in msg
    assert "several studies" in msg and "options={'max_tasks': N}" in msg
    with pytest.raises(ac.LimitError):
        s.run(tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()  # nothing written
    assert time.perf_counter() - t0 < 30  # a hang guard, not a speed test
    # The limit is the study's option: raised, a smaller study expands.
    ok = ac.Study(SMALL, [ac.Sweep(), Columns()], starts=3, options={"max_tasks": 6})
    assert len(ok.tasks()) == 6
    with pytest.raises(ac.LimitError, match="max_tasks = 5"):
        ac.Study(SMALL, [ac.Sweep(), Columns()], starts=3, options={"max_tasks": 5}).tasks()


def test_keys_multiply_only_the_keyed_planners_in_the_count():
    s = ac.Study(SMALL, [ac.Greedy(), ac.Sweep()], starts=2, keys=[1, 2, 3], targets=[0.5, 0.6])
    # per start and target: the greedy once per key, the sweep once
    assert s.count() == 2 * 2 * (3 + 1) == len(s.tasks())


def test_paths_of_the_running_tasks_are_checked_against_max_memory(tmp_path):
    # A mirror run of 10^8 iterations may hold max_points = 50 M points (the core's cap).
    mirror = ac.Mirror(max_iterations=10**8)
    s = ac.Study(SMALL, [mirror, ac.Sweep()], starts=1)
    assert s.points_per_task()["mirror (position)"] == mirror.max_points == 50_000_000
    assert s.points_per_task()["boustrophedon"] is None  # no guard to count
    assert s.memory(workers=2) == 2 * 50_000_000 * 32
    with pytest.raises(ac.LimitError) as e:
        s.run(tmp_path / "out", executor="threads", workers=2, progress=False)
    msg = str(e.value)
    assert "3,052 MiB" in msg and "max_memory = 2,048 MiB" in msg  # 3.2e9 B / 2^20
    assert "'mirror (position)'" in msg and "workers=" in msg and "max_memory" in msg
    assert not (tmp_path / "out").exists()
    # The study's max_iterations bounds every path: 10^4 iterations are 10^4 + 1 points.
    short = ac.Study(SMALL, [mirror], starts=1, options={"max_iterations": 10_000})
    assert short.points_per_task() == {"mirror (position)": 10_001}
    short.check_limits(workers=64)
    # A candidate planner without its own guard: the workplace's default (1,000,000 here).
    g = ac.Study(SMALL, [ac.Greedy()], starts=1).points_per_task()["greedy"]
    assert g == ac.defaults.max_iterations_for(SMALL) + 1


def test_limit_options_are_checked():
    with pytest.raises(ac.ParameterError, match="max_tasks = 0"):
        ac.Study(SMALL, [ac.Sweep()], options={"max_tasks": 0})
    with pytest.raises(TypeError, match="max_memory"):
        ac.Study(SMALL, [ac.Sweep()], options={"max_memory": 1.5})
    with pytest.raises(ac.ParameterError, match="timeout"):
        ac.Study(SMALL, [ac.Sweep()], starts=1).run("unused", timeout=-1.0, progress=False)


# Missing files -------------------------------------------------------------------------------


def test_a_missing_map_file_is_named_before_any_task(tmp_path):
    for name in ("nowhere/map.yaml", "field.geojson", "room.wkt"):
        with pytest.raises(ac.ParameterError) as e:
            ac.Study([SMALL, str(tmp_path / name)], [ac.Sweep()], starts=1)
        assert "no such file" in str(e.value) and str(tmp_path / name) in str(e.value)
    with pytest.raises(ac.ParameterError, match="no such file"):
        ac.Study(tmp_path / "gone.yaml", [ac.Sweep()], starts=1)  # a Path too


def test_a_map_whose_image_is_missing_is_named(tmp_path):
    y = tmp_path / "map.yaml"
    y.write_text(DOOR.read_text())  # names map.pgm, which is not beside it
    with pytest.raises(ac.ParameterError) as e:
        ac.Study(str(y), [ac.Sweep()], starts=1)
    assert "its image 'map.pgm' is not a file" in str(e.value)


def test_the_command_line_names_a_missing_map_with_exit_2(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        textwrap.dedent("""
        [study]
        starts = 1
        [[workplaces]]
        map = "missing/map.yaml"
        [[planners]]
        type = "sweep"
    """)
    )
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "arnold_ccpp", "study", str(spec), "--out",
                        str(out), "--quiet"], capture_output=True, text=True, timeout=120)  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "missing/map.yaml" in lines[0], r.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("extra", "args", "message"),
    [
        ("max_tasks = 5", [], "over the limit max_tasks = 5"),
        ("", ["--timeout", "-1"], "invalid --timeout = -1.0"),
    ],
)
def test_the_command_line_refuses_limits_with_exit_2(tmp_path, extra, args, message):
    spec = tmp_path / "spec.toml"
    spec.write_text(f"[study]\nstarts = 10\n{extra}\n[[workplaces]]\nrectangle = [4, 4, 1]\n"
                    "[[planners]]\ntype = 'sweep'\n")  # fmt: skip
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "arnold_ccpp", "study", str(spec), "--out",
                        str(out), "--quiet", *args], capture_output=True, text=True,
                       timeout=120)  # fmt: skip
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], r.stderr
    assert not out.exists()


# Planners the workers cannot receive -----------------------------------------------------------


def test_a_planner_that_does_not_pickle_is_named_before_work(tmp_path):
    bad = Unpicklable()
    with pytest.raises(Exception):  # noqa: B017 (the reference: it really does not pickle)
        pickle.dumps(bad)
    s = ac.Study(SMALL, {"mine": bad, "sweep": ac.Sweep()}, starts=1)
    with pytest.raises(ac.ParameterError) as e:
        s.run(tmp_path / "out", executor="processes", workers=1, progress=False)
    msg = str(e.value)
    assert "'mine'" in msg and "does not pickle" in msg and "executor='threads'" in msg
    assert not (tmp_path / "out").exists()
    # Threads share the objects: no pickling, the study runs.
    rep = s.run(tmp_path / "threads", executor="threads", workers=1, progress=False)
    assert rep.done == 2 and rep.failed == 0


# Planners that hang ----------------------------------------------------------------------------


def test_a_hanging_task_inline_becomes_a_timeout_row():
    task = ac.Study(SMALL, [Spin()], starts=1).tasks()[0]
    t0 = time.perf_counter()
    row = st.run_task(task, timeout=0.2)
    assert time.perf_counter() - t0 < 30  # a hang guard
    assert row["status"] == "error" and row["error"] == "TaskTimeout"
    assert "timeout = 0.2 s" in row["reason"]
    # The core is stopped the same way (it checks for signals as for Ctrl-C).
    big = ac.Study(ac.Workplace(80.0, 80.0, 0.5), [ac.Greedy()], starts=1, metrics=()).tasks()[0]
    row = st.run_task(big, timeout=0.2)
    assert row["error"] == "TaskTimeout"
    # No timer is left behind: a task within its time is untouched.
    ok = st.run_task(ac.Study(SMALL, [Columns()], starts=1).tasks()[0], timeout=5.0)
    assert ok["status"] == "reached"
    time.sleep(0.3)  # an alarm left armed would fire here


def test_a_hanging_task_on_a_process_pool_is_an_error_row_and_the_study_goes_on(
    tmp_path, worker_path
):
    s = ac.Study(SMALL, [Spin(), Columns()], starts=2)
    rep = s.run(tmp_path / "out", executor="processes", workers=1, progress=False, timeout=0.5)
    assert (rep.done, rep.failed) == (4, 2)
    rows = st.read_results(tmp_path / "out")
    by = dict(zip(rows["planner"], rows.groupby("planner")["error"].first(), strict=False))
    assert set(rows.loc[rows["planner"] == "spin", "error"]) == {"TaskTimeout"}
    assert set(rows.loc[rows["planner"] == "columns", "status"]) == {"reached"}
    assert by  # both planners have rows


def test_a_task_that_swallows_the_timer_is_given_up_and_its_pool_replaced(
    tmp_path, worker_path, monkeypatch
):
    monkeypatch.setattr(study_mod, "TIMEOUT_GRACE", 0.3)
    s = ac.Study(SMALL, [Stubborn(), Columns()], starts=1)
    t0 = time.perf_counter()
    rep = s.run(tmp_path / "out", executor="processes", workers=1, progress=False, timeout=0.3)
    assert time.perf_counter() - t0 < 60  # a hang guard
    assert (rep.done, rep.failed, rep.abandoned) == (2, 1, 0)  # the process was stopped
    rows = st.read_results(tmp_path / "out").set_index("planner")
    assert rows.loc["stubborn", "error"] == "TaskTimeout"
    assert "given up after 0.6 s" in rows.loc["stubborn", "reason"]
    assert rows.loc["columns", "status"] == "reached"  # ran in the replaced pool


def test_threads_give_up_on_a_hanging_task_without_waiting_for_it(tmp_path, monkeypatch):
    monkeypatch.setattr(study_mod, "TIMEOUT_GRACE", 0.2)
    Held.release.clear()
    try:
        s = ac.Study(SMALL, [Held(), Columns()], starts=1)
        rep = s.run(tmp_path / "out", executor="threads", workers=2, progress=False, timeout=0.2)
        assert not Held.release.is_set()  # the run returned while the thread still waits
        assert (rep.done, rep.failed, rep.abandoned) == (2, 1, 1)
        rows = st.read_results(tmp_path / "out").set_index("planner")
        assert rows.loc["held", "error"] == "TaskTimeout"
        assert rows.loc["columns", "status"] == "reached"
    finally:
        Held.release.set()  # lets the abandoned thread end


def test_the_command_line_on_threads_exits_despite_a_thread_that_never_returns(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text("[study]\nstarts = 1\n[[workplaces]]\nrectangle = [4, 4, 1]\n"
                    "[[planners]]\nclass = 'tests.test_hostile_verbs:Held'\n"
                    "[[planners]]\ntype = 'sweep'\n")  # fmt: skip
    out = tmp_path / "out"
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "arnold_ccpp", "study", str(spec), "--out",
                        str(out), "--quiet", "--executor", "threads", "--timeout", "0.2"],
                       capture_output=True, text=True, timeout=120, cwd=ROOT)  # fmt: skip
    # Held waits 60 s for a release that never comes; the grace is 5 s.
    assert time.perf_counter() - t0 < 50
    assert r.returncode == 1, r.stderr
    assert "1 of 2 tasks raised" in r.stderr
    rows = st.read_results(out).set_index("planner")
    assert rows.loc["held", "error"] == "TaskTimeout"
    assert rows.loc["boustrophedon", "status"] == "reached"


def test_timeout_none_waits(tmp_path):
    s = ac.Study(SMALL, [Columns()], starts=1)
    rep = s.run(tmp_path / "out", executor="threads", progress=False, timeout=None)
    assert rep.done == 1 and rep.failed == 0


# Flows that diverge ----------------------------------------------------------------------------

DIVERGING = [
    ac.Rossler(c=-100.0),  # z' = b + z(x + 100): z grows like e^(100 t)
    ac.Lorenz(sigma=1e200),  # the first steps overflow
    ac.Lorenz(rho=-1e6),
]


@pytest.mark.parametrize("flow", DIVERGING, ids=repr)
def test_a_diverging_flow_is_a_non_finite_error_not_a_hang(flow):
    robot = ac.ChaoticRobot(flow=flow)
    with pytest.raises(ac.NonFiniteError, match="non-finite state at step"):
        ac.Greedy(robot).plan(SMALL, target=0.5)
    with pytest.raises(ac.NonFiniteError):
        ac.Mirror(robot, max_iterations=10_000).plan(SMALL, target=0.5)
    # The reference: the same flow's raw trajectory leaves the finite numbers.
    with pytest.raises(ac.NonFiniteError):
        robot.trajectory((1.0, 1.0), 100_000)


def test_a_diverging_flow_in_a_study_is_an_error_row():
    robot = ac.ChaoticRobot(flow=ac.Rossler(c=-100.0))
    s = ac.Study(SMALL, {"diverging": ac.Greedy(robot), "fine": Columns()}, starts=1)
    rows = {r["planner"]: r for r in s.run_inline()}
    assert rows["diverging"]["error"] == "NonFiniteError"
    assert rows["fine"]["status"] == "reached"
