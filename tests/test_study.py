"""Studies: expansion and stable ids, the same rows on every executor, resuming after SIGKILL,
error rows, Ctrl-C, the spec file and the command line."""

import dataclasses
import os
import pickle
import signal
import subprocess
import sys
import textwrap
import time
import types
import warnings
import zlib

import numpy as np
import pytest

pytest.importorskip("pyarrow", reason="studies need pyarrow (the [study] extra)")
pd = pytest.importorskip("pandas", reason="studies need pandas (the [study] extra)")

import arnold_ccpp as ac  # noqa: E402
from arnold_ccpp import study as st  # noqa: E402
from arnold_ccpp.baselines import boustrophedon, random_walk  # noqa: E402
from arnold_ccpp.keys import fingerprint, seed_words  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MAPS = os.path.join(ROOT, "tests", "data", "maps")
DOOR = os.path.join(MAPS, "door", "map.yaml")
L_ROOM = os.path.join(MAPS, "l_room", "map.yaml")
KEYS = [b"k" * 16, 7]
N_TASKS = 40


# User-defined planners (module level, so workers in other processes import them) ----------------


@dataclasses.dataclass(frozen=True)
class Walk:
    """A keyed random walk: the user-defined planner of these tests."""

    turn: float = 1.0
    sleep: float = 0.0
    fail_at: int | None = None
    """Raise when planning from this start's x rounded to an int (an error row)."""

    name = "test walk"

    def params(self):
        return {"turn": self.turn, "sleep": self.sleep, "fail_at": self.fail_at}

    def plan(self, ws, start=None, target=None, *, key=None, progress=None, max_iterations=None):
        if self.sleep:
            time.sleep(self.sleep)
        if self.fail_at is not None and round(start[0]) == self.fail_at:
            raise RuntimeError(f"refusing start {start}")
        seed = 0 if key is None else seed_words(key, "test walk", n=1)[0]
        path = random_walk(ws, start, turn=self.turn, seed=seed, target=target,
                           max_iterations=max_iterations or 20_000)  # fmt: skip
        reached = ws.coverage(path) >= target
        return types.SimpleNamespace(
            path=path, status="reached" if reached else "not reached", reason="walked",
            coverage=ws.coverage(path), iterations=len(path) - 1,
        )  # fmt: skip


@dataclasses.dataclass(frozen=True)
class Sweep:
    """An unkeyed planner (it takes no key, so a study runs it once per start)."""

    name = "test sweep"

    def params(self):
        return {}

    def plan(self, ws, start=None, target=None, *, progress=None, max_iterations=None):
        return types.SimpleNamespace(path=boustrophedon(ws, start, target=target))


@dataclasses.dataclass(frozen=True)
class ThreadProbe:
    """Reports the core threads its worker was given (as its plan's reason)."""

    name = "thread probe"

    def params(self):
        return {}

    def plan(self, ws, start=None, target=None, *, progress=None, max_iterations=None):
        path = boustrophedon(ws, start, target=target)
        reason = f"{os.environ.get('RAYON_NUM_THREADS')} {os.getpid()}"
        return types.SimpleNamespace(path=path, reason=reason)


def probe_threads(tmp_path, executor, **kw):
    """``{pid: RAYON_NUM_THREADS}`` of the workers that ran a few probe tasks."""
    s = st.Study(workplaces=[ac.Workplace(4, 4, 1)], planners=[ThreadProbe()], starts=6,
                 targets=0.5)  # fmt: skip
    s.run(tmp_path, executor=executor, progress=False, **kw)
    return dict(reversed(r.split()) for r in st.read_results(tmp_path)["reason"])


def planners():
    """Three planners: the package's greedy (keyed) and sweep (no key) and a keyed one of ours."""
    return [ac.Greedy(), ac.Sweep(), Walk()]


def slow_planners(sleep=0.05):
    """Planners of ours that take a while, so that a study can be stopped in the middle."""
    return [Walk(sleep=sleep), Walk(turn=2.0, sleep=sleep), Sweep()]


def small_study(**kw):
    """2 shipped maps x 3 planners x 4 starts x 2 keys (where keys exist), target 0.5."""
    args = {"workplaces": [DOOR, L_ROOM], "planners": planners(), "starts": 4, "keys": KEYS,
            "targets": [0.5], "maps": {"cell": 1.0, "robot_radius": 0.2}}  # fmt: skip
    args.update(kw)
    return st.Study(**args)


def rows(df):
    """The deterministic part of a results frame."""
    return df.drop(columns=list(st.WALL_COLUMNS)).reset_index(drop=True)


@pytest.fixture(scope="module")
def reference():
    """The small study's rows from the plain in-process loop, as a frame sorted as stored."""
    s = small_study()
    out = pd.DataFrame(s.run_inline())
    out = out.sort_values(["planner", "workplace", "start_index", "key_fingerprint", "target",
                           "task_id"], na_position="first")  # fmt: skip
    return s, out


@pytest.fixture
def worker_path(monkeypatch):
    """Workers in other processes import this module (spawned processes inherit PYTHONPATH).
    Only the tests' folder is added: the package is the installed one (the source tree's
    ``python/`` has no compiled extension unless the install is editable)."""
    paths = [ROOT, os.environ.get("PYTHONPATH", "")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in paths if p))


# Expansion ---------------------------------------------------------------------------------------


def test_expansion_counts_keys_only_for_keyed_planners():
    s = small_study()
    tasks = s.tasks()
    # 2 maps x 4 starts x (1 unkeyed planner + 2 keyed planners x 2 keys)
    assert len(tasks) == 2 * 4 * (1 + 2 + 2) == N_TASKS
    assert len({t.id for t in tasks}) == N_TASKS
    every_key = {fingerprint(k) for k in KEYS}
    for name in ("greedy", "test walk"):
        mine = [t for t in tasks if t.planner_name == name]
        assert len(mine) == 16 and {t.key_fingerprint for t in mine} == every_key
    sweeps = [t for t in tasks if t.planner_name == "boustrophedon"]
    assert len(sweeps) == 8 and all(t.key is None for t in sweeps)
    assert {t.planner_name for t in tasks} == {"greedy", "boustrophedon", "test walk"}
    assert {t.workplace_label for t in tasks} == {"door", "l_room"}
    # every package planner but the sweep draws from its key
    assert [st.study.uses_key(p) for p in (ac.Greedy(), ac.Nearest(), ac.Mirror(),
            ac.RandomWalk(), ac.Sweep())] == [True] * 4 + [False]  # fmt: skip
    # the random walk of each start is its own (seed + the start's index, as compare does)
    walks = small_study(planners=[ac.RandomWalk()]).tasks()
    assert [t.planner.seed for t in walks] == [0, 0, 1, 1, 2, 2, 3, 3] * 2
    assert {t.key_fingerprint for t in walks} == every_key
    # two planners with one name and different parameters are labelled apart
    two = small_study(planners=[Walk(), Walk(turn=2.0), Sweep()]).tasks()
    assert {t.planner_name for t in two} == {"test walk", "test walk #2", "test sweep"}
    # the starts are clear points of each map, the same each time (seeded)
    assert [t.start for t in tasks] == [t.start for t in small_study().tasks()]


def _keyed(**kw):
    """The first task of the small study with a key (``kw`` changed)."""
    return next(t for t in small_study(planners=[Walk()], **kw).tasks() if t.key is not None)


def test_ids_are_stable_and_change_with_every_input():
    a = _keyed()
    assert a.id == _keyed().id
    assert len(a.id) == 20 and int(a.id, 16) >= 0
    different = [
        _keyed(seed=1),  # another start
        _keyed(keys=[b"z" * 16, 7]),  # another key
        _keyed(targets=[0.6]),
        small_study(planners=[Walk(turn=1.5)]).tasks()[0],
        _keyed(maps={"cell": 0.5, "robot_radius": 0.2}),  # another workplace
        _keyed(options={"max_iterations": 500}),
    ]
    assert len({a.id, *(t.id for t in different)}) == 1 + len(different)
    # the id is made from the same things on every machine: recomputed from its parts
    assert a.id == st.tasks.task_id(a.workplace.digest, a.planner_name, a.planner_params, a.start,
                                    a.key_fingerprint, a.target, a.options)  # fmt: skip


def test_keys_never_leave_as_keys():
    s = small_study(planners=[Walk()])
    t = s.tasks()[0]
    assert t.key is not None
    text = repr(t) + repr(s.describe()) + repr(st.run_task(t))
    for k in KEYS:
        raw = bytes(ac.keys.as_key(k))
        assert raw.hex() not in text and repr(raw) not in text
    assert t.key_fingerprint in text


def test_study_data_pickles_to_equal_objects():
    s = small_study()
    t = s.tasks()[0]
    for obj in (t, t.workplace, t.planner, t.key, ac.Workplace(7, 5, 0.5)):
        assert pickle.loads(pickle.dumps(obj)) == obj
    # a worker rebuilds the workplace from plain data (file contents), checked by digest
    src = pickle.loads(pickle.dumps(t.workplace))
    assert src.kind == "ros_map"
    pgm = os.path.join(MAPS, "door", "map.pgm")
    with open(pgm, "rb") as fh:
        assert zlib.decompress(src.data["files"]["map.pgm"]) == fh.read()
    st.tasks._BUILT.clear()
    assert st.tasks.workplace_digest(src.build()) == t.workplace.digest
    row = st.run_task(t)
    assert pickle.loads(pickle.dumps(row)) == row
    # the package's planners and their plans, which tasks and run_inline carry
    ws = ac.Workplace(6, 6, 1)
    for p in (ac.Greedy(), ac.Nearest(), ac.Mirror(mode="position"), ac.Mirror(mode="fold"),
              ac.RandomWalk(seed=3), ac.Sweep()):  # fmt: skip
        back = pickle.loads(pickle.dumps(p))
        assert back == p and back.params() == p.params()
    plan = ac.Sweep().plan(ws, (1.0, 1.0), 0.5)
    assert pickle.loads(pickle.dumps(plan)) == plan


def test_every_kind_of_workplace_travels_as_plain_data_and_gives_the_same_row():
    occ = np.zeros((40, 60), dtype=np.int8)
    occ[10:30, 25] = 100
    wkt = "POLYGON ((0 0, 6 0, 6 4, 0 4, 0 0), (2 1, 3 1, 3 2, 2 2, 2 1))"
    entries = [
        ac.Workplace(6, 4, 1),
        DOOR,  # a ROS map file
        os.path.join(MAPS, "field.geojson"),  # a polygon file
        wkt,  # a polygon
        ac.Workplace.from_polygon(wkt, cell=0.5, robot_radius=0.1),  # a map workplace made so
        ac.Workplace.from_array(occ, 0.1, (1.0, 2.0), cell=0.5, robot_radius=0.1),
    ]
    entries.append(ac.Workplace.from_ros_map(L_ROOM, cell=1.0, robot_radius=0.2,
                                             safety_margin=0.1))  # fmt: skip
    s = st.Study(workplaces=entries, planners=[Sweep()], starts=1, targets=0.5, maps={"cell": 0.5})
    tasks = s.tasks()
    assert len(tasks) == len(entries)
    assert [t.workplace.kind for t in tasks] == [
        "rectangle",
        "ros_map",
        "polygon",
        "polygon",
        "pickle" if _pickles(entries[4]) else "array",
        "pickle" if _pickles(entries[5]) else "array",
        "ros_map",  # its file, with its own safety margin
    ]
    here = [st.run_task(t) for t in tasks]
    st.tasks._BUILT.clear()  # as in a fresh worker: rebuilt from what the task carries
    there = [st.run_task(pickle.loads(pickle.dumps(t))) for t in tasks]
    for a, b in zip(here, there, strict=True):
        assert a["status"] == "reached"
        assert {k: x for k, x in a.items() if k not in st.WALL_COLUMNS} == {
            k: x for k, x in b.items() if k not in st.WALL_COLUMNS
        }


def _pickles(x):
    try:
        return pickle.loads(pickle.dumps(x)) == x
    except TypeError:
        return False


# The same rows on every executor -----------------------------------------------------------------


def test_same_rows_on_threads_and_processes(tmp_path, reference, worker_path):
    s, ref = reference
    s.run(tmp_path / "threads", executor="threads", progress=False)
    rep = s.run(tmp_path / "processes", executor="processes", workers=2, progress=False)
    assert rep.done == N_TASKS and "process pool (2 workers" in rep.executor
    threads = st.read_results(tmp_path / "threads")
    procs = st.read_results(tmp_path / "processes")
    assert len(threads) == N_TASKS and (threads["status"] == "reached").all()
    pd.testing.assert_frame_equal(rows(threads), rows(procs))
    # ... and the plain loop's rows, column by column (dtypes as Parquet gives them back)
    plain = rows(ref)[rows(threads).columns]
    for col in plain.columns:
        a, b = plain[col].tolist(), rows(threads)[col].tolist()
        assert [None if x is None or x != x else x for x in a] == [
            None if x is None or x != x else x for x in b
        ], col
    # the processes ran the tasks in two workers
    assert procs["worker"].nunique() == 2
    # each worker of a pool of 2 got its share of the cores for the core's threads
    threads = probe_threads(tmp_path / "probe", "processes", workers=2)
    assert set(threads.values()) == {str(st.executors.core_threads(2))}
    assert os.getpid() not in {int(p) for p in threads}


def test_same_rows_on_a_dask_local_cluster(tmp_path, reference, worker_path):
    distributed = pytest.importorskip("distributed", reason="the [dask] extra is not installed")
    s, _ = reference
    s.run(tmp_path / "threads", executor="threads", progress=False)
    with warnings.catch_warnings():
        # the cluster's shutdown may report workers closing; not this package's to fix
        warnings.simplefilter("ignore", ResourceWarning)
        with (
            distributed.LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster,  # fmt: skip
            distributed.Client(cluster) as client,
        ):
            rep = s.run(tmp_path / "dask", executor=client, progress=False)
            # by address: the study connects its own Client and closes it
            few = st.Study(workplaces=[ac.Workplace(6, 6, 1)], planners=[Walk()], starts=2,
                           targets=0.5)  # fmt: skip
            by_address = few.run(tmp_path / "address", executor=cluster.scheduler_address,
                                 progress=False)  # fmt: skip
            assert client.status == "running"
            # two single-threaded workers on this machine: each gets half of its cores
            threads = probe_threads(tmp_path / "probe", client)
    assert set(threads.values()) == {str(st.executors.core_threads(2))}
    assert by_address.done == 2 and by_address.executor.startswith("Dask (2 workers")
    assert list(st.read_results(tmp_path / "address")["status"]) == ["reached"] * 2
    assert rep.done == N_TASKS and rep.executor.startswith("Dask (2 workers")
    dask_rows = st.read_results(tmp_path / "dask")
    pd.testing.assert_frame_equal(rows(st.read_results(tmp_path / "threads")), rows(dask_rows))
    assert dask_rows["worker"].nunique() == 2


@pytest.mark.slow
def test_same_rows_on_ray(tmp_path, worker_path):
    try:
        import ray  # noqa: F401
    except ImportError:
        print("ray is not installed (the [ray] extra): the Ray test is skipped")
        pytest.skip("ray is not installed (pip install 'arnold-ccpp[ray]')")
    s = small_study(planners=[*planners(), ThreadProbe()])
    s.run(tmp_path / "threads", executor="threads", progress=False)
    rep = s.run(tmp_path / "ray", executor="ray", workers=2, progress=False)
    assert rep.done == N_TASKS + 8 and rep.executor.startswith("Ray")
    on_ray = st.read_results(tmp_path / "ray")
    probe = on_ray["planner"] == "thread probe"
    assert {r.split()[0] for r in on_ray[probe]["reason"]} == {"1"}  # one task per CPU
    threads = st.read_results(tmp_path / "threads")
    pd.testing.assert_frame_equal(
        rows(threads[threads["planner"] != "thread probe"]), rows(on_ray[~probe])
    )


# Resuming, errors, Ctrl-C ------------------------------------------------------------------------


RUN_SLOW = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
from tests.test_study import small_study, slow_planners
s = small_study(planners=slow_planners())
s.run(sys.argv[1], executor="threads", workers=1, max_pending=1, progress=False)
"""


def _parquet_files(out):
    return {f: os.stat(os.path.join(d, f)) for d, _, fs in os.walk(out) for f in fs
            if f.endswith(".parquet")}  # fmt: skip


def _wait_for_files(out, n, proc, timeout=60.0):
    t0 = time.monotonic()
    while len([f for f in _parquet_files(out) if not f.startswith(".")]) < n:
        assert proc.poll() is None, "the study ended before it could be stopped"
        assert time.monotonic() - t0 < timeout, "no results appeared"
        time.sleep(0.02)


def test_killed_study_resumes_and_writes_each_task_once(tmp_path, worker_path):
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-c", RUN_SLOW, str(out)], cwd=ROOT)
    try:
        _wait_for_files(out, 5, proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        proc.kill()
    assert proc.returncode == -signal.SIGKILL
    before = {f: x for f, x in _parquet_files(out).items() if not f.startswith(".")}
    slow = small_study(planners=slow_planners())
    n = len(slow.tasks())
    assert n == 40 and 5 <= len(before) < n
    rep = slow.run(out, executor="threads", progress=False)
    assert rep.skipped == len(before) and rep.done == n - len(before)
    after = _parquet_files(out)
    # each task exactly once, the files from before the kill untouched, no temporary file left
    assert sorted(after) == sorted(f"{t.id}.parquet" for t in slow.tasks())
    for f, x in before.items():
        assert (after[f].st_ino, after[f].st_mtime_ns) == (x.st_ino, x.st_mtime_ns)
    # the same rows as the study run without stopping (the sleep is only in the parameters)
    fresh = small_study(planners=slow_planners(sleep=0.0))
    fresh.run(tmp_path / "fresh", executor="threads", progress=False)
    drop = ["task_id", "planner_params"]
    pd.testing.assert_frame_equal(
        rows(st.read_results(out)).drop(columns=drop),
        rows(st.read_results(tmp_path / "fresh")).drop(columns=drop),
    )


def test_a_task_that_raises_is_an_error_row_and_the_study_goes_on(tmp_path):
    s = st.Study(workplaces=[ac.Workplace(6, 6, 1)], planners=[Walk(fail_at=3), Sweep()],
                 starts=[(1.0, 1.0), (3.0, 2.0), (5.0, 5.0)], targets=0.5)  # fmt: skip
    rep = s.run(tmp_path, executor="threads", progress=False)
    assert (rep.done, rep.failed) == (6, 1)
    df = st.read_results(tmp_path)
    bad = df[df["status"] == "error"]
    assert len(bad) == 1
    r = bad.iloc[0]
    assert (r["planner"], r["start_x"], r["error"]) == ("test walk", 3.0, "RuntimeError")
    assert r["reason"] == "RuntimeError: refusing start (3.0, 2.0)"
    assert "refusing start" in r["traceback"] and np.isnan(r["coverage"])
    assert (df[df["status"] != "error"]["coverage"] >= 0.5).all()
    summary = s.summary()
    walk = summary[summary["planner"] == "test walk"].iloc[0]
    assert (walk["runs"], walk["errors"], walk["reached"]) == (3, 1, 2)
    # a rerun skips the error row; retry_failed runs it again
    assert s.run(tmp_path, executor="threads", progress=False).done == 0
    again = s.run(tmp_path, executor="threads", progress=False, retry_failed=True)
    assert (again.done, again.failed) == (1, 1)


def test_executor_failures_are_not_stored_and_are_retried(tmp_path):
    class Broken(st.executors.cf.ThreadPoolExecutor):
        calls = 0

        def submit(self, fn, /, *args, **kwargs):
            Broken.calls += 1
            if Broken.calls == 2:
                f = st.executors.cf.Future()
                f.set_exception(OSError("worker lost"))
                return f
            return super().submit(fn, *args, **kwargs)

    s = st.Study(workplaces=[ac.Workplace(6, 6, 1)], planners=[Sweep()], starts=3, targets=0.5)
    with (
        Broken(1) as ex,
        pytest.raises(st.StudyError, match="1 of 3 tasks did not run.*worker lost"),
    ):
        s.run(tmp_path, executor=ex, progress=False)
    assert len(st.read_results(tmp_path)) == 2
    assert s.run(tmp_path, executor="threads", progress=False).done == 1


SLOW_STUDY_TOML = """
[study]
starts = 6
targets = [0.5]
keys = [1, 2, 3]
[[workplaces]]
rectangle = [8, 8, 1]
[[planners]]
class = "tests.test_study:Walk"
sleep = 0.1
"""

CTRL_C = """
import signal, sys
signal.signal(signal.SIGINT, signal.default_int_handler)
from arnold_ccpp.cli import main
sys.exit(main(sys.argv[1:]))
"""


def test_ctrl_c_exits_130_and_leaves_no_partial_file(tmp_path, worker_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(SLOW_STUDY_TOML)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-c", CTRL_C, "study", str(spec), "--out", str(out), "--executor",
         "threads", "--workers", "1", "--quiet"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        _wait_for_files(out, 2, proc)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err
    files = _parquet_files(out)
    assert not [f for f in files if f.startswith(".")]  # no temporary file
    got = st.read_results(out)  # every file whole
    assert 2 <= len(got) < 18 and (got["status"] == "reached").all()


def test_ctrl_c_cancels_a_process_pool(tmp_path, worker_path):
    script = CTRL_C.replace(
        "from arnold_ccpp.cli import main\nsys.exit(main(sys.argv[1:]))",
        """
import threading, os, time
from tests.test_study import Walk
import arnold_ccpp as ac
s = ac.Study(ac.Workplace(8, 8, 1), [Walk(sleep=0.3)], starts=40, targets=0.5)
try:
    s.run(sys.argv[1], executor="processes", workers=2, progress=False)
except KeyboardInterrupt:
    print("stopped", flush=True)
    sys.exit(130)
""",
    )
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-c", script, str(out)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        _wait_for_files(out, 2, proc)
        t = time.monotonic()
        proc.send_signal(signal.SIGINT)
        so, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130 and "stopped" in so, err
    assert time.monotonic() - t < 10  # queued tasks were cancelled, not run
    assert 2 <= len(st.read_results(out)) < 40


# Spec file, command line, summary, bad input ----------------------------------------------------


def test_cli_runs_a_spec_and_resumes(tmp_path, worker_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        textwrap.dedent(f"""
        [study]
        starts = 2
        targets = [0.5]
        keys = [1, "two"]
        cell = 1.0
        [[workplaces]]
        map = "{DOOR}"
        [[workplaces]]
        rectangle = [6, 6, 1]
        label = "small"
        [[planners]]
        class = "tests.test_study:Walk"
        [[planners]]
        class = "tests.test_study:Sweep"
    """)
    )
    out = tmp_path / "out"
    args = [sys.executable, "-m", "arnold_ccpp", "study", str(spec), "--out", str(out),
            "--executor", "threads", "--quiet"]  # fmt: skip
    r = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "2 workplaces x 2 planners -> 12 tasks" in r.stdout
    # compare's tables, one per workplace; the map's with its map columns
    door, small = r.stdout.split("  door: ")[1].split("  small: ")
    assert door.startswith("medians over 2/4 runs per planner")
    assert "| collisions | transit share |" in door and "collisions" not in small
    walk = next(ln for ln in door.splitlines() if ln.startswith("  | test walk |"))
    assert walk.endswith("| 4 |")  # reached, of 4 runs (2 starts x 2 keys)
    df = st.read_results(out)
    assert len(df) == 12 and set(df["workplace"]) == {"door", "small"}
    r2 = subprocess.run(args, capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert r2.returncode == 0 and "0 tasks run" in r2.stdout and "12 already stored" in r2.stdout


def test_shipped_example_spec_expands():
    s = st.load_spec(os.path.join(ROOT, "examples", "study.toml"))
    tasks = s.tasks()
    # 3 workplaces x 4 starts x (greedy and random walk once per key of 2, the sweep once)
    assert len(tasks) == 3 * 4 * (2 + 2 + 1)
    assert {t.workplace_label for t in tasks} >= {"door", "l_room"}


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("[study]\nstarts = 2\n", "at least one [[workplaces]]"),
        ("[[workplaces]]\nrectangle = [5, 5, 1]\n[[planners]]\ntype = 'astar'\n", "type = 'astar'"),
        ("[[workplaces]]\nmap = 'nope.yaml'\n[[planners]]\ntype = 'sweep'\n", "no such file"),
        (
            "[study]\nstart = 2\n[[workplaces]]\nrectangle = [5, 5, 1]\n",
            "unknown [study] key 'start'",
        ),
        ("[[workplaces]\n", "not TOML"),
    ],
)
def test_bad_specs_name_the_entry(tmp_path, spec, message):
    p = tmp_path / "spec.toml"
    p.write_text(spec)
    with pytest.raises(ac.ParameterError) as e:
        st.load_spec(p)
    assert message in str(e.value) and str(p) in str(e.value)


def test_summary_takes_medians_as_compare_does(tmp_path):
    s = st.Study(workplaces=[ac.Workplace(6, 6, 1)], planners=[Walk()],
                 starts=[(1.0, 1.0), (3.0, 2.0), (5.0, 5.0)], targets=0.5,
                 options={"max_iterations": 260})  # fmt: skip
    s.run(tmp_path, executor="threads", progress=False)
    df = s.results()
    reached = df["reached"].to_numpy()
    assert reached.sum() == 2  # the cap stops one walk short of the target
    row = s.summary().iloc[0]
    assert row["reached"] == reached.sum()
    lengths = np.where(reached, df["length_to_target"], np.inf)
    assert row["length_to_target"] == np.median(lengths)
    assert row["coverage"] == np.median(df["coverage"])


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"starts": 0}, "invalid starts = 0"),
        ({"starts": []}, "invalid starts = []"),
        ({"starts": [(100.0, 100.0)]}, "invalid starts[0]"),
        ({"targets": [1.5]}, "invalid targets"),
        ({"metrics": ["speed"]}, "invalid metrics entry 'speed'"),
        ({"planners": [object()]}, "invalid planners entry"),
        ({"workplaces": [42]}, "invalid workplaces entry 42"),
        ({"keys": [b"short"]}, "invalid keys[0]"),
    ],
)
def test_bad_input_names_the_parameter(kw, message):
    args = {"workplaces": [ac.Workplace(6, 6, 1)], "planners": [Sweep()], "starts": 2}
    args.update(kw)
    with pytest.raises(ac.ParameterError) as e:
        st.Study(**args).tasks()
    assert message in str(e.value)


def test_bad_executor_and_out(tmp_path):
    s = st.Study(workplaces=[ac.Workplace(6, 6, 1)], planners=[Sweep()], starts=1)
    with pytest.raises(ac.ParameterError, match="invalid executor = 'spark'.*processes, threads"):
        s.run(tmp_path / "a", executor="spark", progress=False)
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "notes.txt").write_text("mine")
    with pytest.raises(ac.ParameterError, match="not empty and is not a study's"):
        s.run(tmp_path / "b", progress=False)
    assert s.run(tmp_path / "b", progress=False, force=True, executor="threads").done == 1


INTERACTIVE = """
import types, arnold_ccpp as ac
from arnold_ccpp.baselines import boustrophedon
class Mine:
    name = "mine"
    def params(self):
        return {}
    def plan(self, ws, start=None, target=None, max_iterations=None, progress=None):
        return types.SimpleNamespace(path=boustrophedon(ws, start, target=target))
s = ac.Study(ac.Workplace(6, 6, 1), [Mine()], starts=2, targets=0.5)
try:
    s.run(OUT, progress=False)
except ac.ParameterError as exc:
    print(exc)
print(s.run(OUT, executor="threads", progress=False).done)
"""


def test_a_planner_defined_interactively_is_refused_by_the_process_pool(tmp_path):
    script = INTERACTIVE.replace("OUT", repr(str(tmp_path / "out")))
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    first, done = r.stdout.strip().splitlines()
    assert "invalid planners entry 'mine'" in first and "executor='threads'" in first
    assert done == "2"  # threads run it


def test_metrics_chosen_and_none(tmp_path):
    ws = ac.Workplace(6, 6, 1)
    some = st.Study(ws, [Sweep()], starts=2, targets=0.5, metrics=["coverage", "hit_rate"])
    none = st.Study(ws, [Sweep()], starts=2, targets=0.5, metrics=())
    a, b = some.run_inline(), none.run_inline()
    assert all(r["coverage"] >= 0.5 and r["hit_rate"] is not None for r in a)
    assert all(r["revisits"] is None and r["length_to_target"] is None for r in a)
    assert all(r["coverage"] is None for r in b)
    # a planner that does not say whether it reached the target: the study finds out
    assert [r["status"] for r in a] == [r["status"] for r in b] == ["reached", "reached"]
    with pytest.raises(ac.ParameterError, match="invalid max_pending = 0"):
        none.run(tmp_path, executor="threads", progress=False, max_pending=0)


def test_ids_hash_the_metrics_and_a_rerun_skips_what_is_stored(tmp_path):
    ws = ac.Workplace(6, 6, 1)

    def study(metrics):
        return st.Study(ws, [Sweep()], starts=2, targets=0.5, metrics=metrics)

    some, more = study(["coverage"]), study(["coverage", "hit_rate"])
    ids = [t.id for t in some.tasks()]
    assert set(ids).isdisjoint(t.id for t in more.tasks())  # other rows, other tasks
    assert ids != [t.id for t in study(None).tasks()] != [t.id for t in study(()).tasks()]
    # the order the metrics are named in changes no row, so no id
    assert [t.id for t in study(["hit_rate", "coverage"]).tasks()] == [t.id for t in more.tasks()]
    out = tmp_path / "out"
    first = some.run(out, executor="threads", progress=False)
    assert (first.done, first.skipped) == (2, 0)
    again = study(["coverage"]).run(out, executor="threads", progress=False)
    assert (again.done, again.skipped) == (0, 2)  # the same spec: every task stored
    other = more.run(out, executor="threads", progress=False)
    assert (other.done, other.skipped) == (2, 0)  # more metrics: new rows, not the stored ones
    rows = st.read_results(out)
    assert len(rows) == 4
    assert rows["hit_rate"].isna().sum() == 2  # the first study's rows did not compute it


def test_missing_extras_name_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(ImportError, match=r"pip install 'arnold-ccpp\[dask\]'"):
        st.executors.engine("dask://127.0.0.1:1")
    with pytest.raises(ImportError, match=r"pip install 'arnold-ccpp\[ray\]'"):
        st.executors.engine("ray")


def test_core_threads_fill_the_cores_without_oversubscribing():
    assert st.executors.core_threads(2, cores=8) == 4
    assert st.executors.core_threads(3, cores=8) == 2
    assert st.executors.core_threads(16, cores=8) == 1
    env = dict(os.environ)
    try:
        st.executors.init_worker(3)
        assert os.environ["RAYON_NUM_THREADS"] == "3"
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        os.environ.clear()
        os.environ.update(env)
