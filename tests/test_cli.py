"""The command line: the paper's mission end to end, outputs, exit codes."""

import datetime
import json
import os
import platform
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import _io, cli
from arnold_ccpp.cli import main

# A coarse start grid keeps the searches short; the planners behave the same way on it.
GRID = ["--grid", "0", "10", "0.5"]


def run(*args, cwd=None, env=None):
    return subprocess.run(
        [sys.executable, "-m", "arnold_ccpp", *args],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=cwd,
        env=env,
    )


def read_path_csv(path):
    """The CSV read as the README says: '#' lines are comments, then a header row."""
    with open(path) as fh:
        lines = fh.read().splitlines()
    assert lines[0].startswith("#")
    header = lines[1].split(",")
    rows = np.array([[float(x) for x in line.split(",")] for line in lines[2:]])
    return lines[0], header, rows


def test_plan_writes_path_report_and_picture(tmp_path):
    out = tmp_path / "mission"
    r = run("plan", "--out", str(out), *GRID)
    assert r.returncode == 0, r.stderr
    assert "status: reached" in r.stdout and "planner: greedy" in r.stdout
    assert "None" not in r.stdout
    note, header, rows = read_path_csv(out / "path.csv")
    assert header == ["index", "section", "x", "y", "arc_length", "heading"]
    assert "radians" in note and "lower-left" in note and "units" in note
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "reached" and report["coverage"] >= 0.90
    assert len(rows) == report["n_points"] == report["iterations"] + 1
    assert report["version"] == ac.__version__
    assert report["parameters"]["selection"] == "greedy"
    assert report["parameters"]["start_grid"] == [0.0, 10.0, 0.5]
    assert report["parameters"]["workplace"] == {"width": 20.0, "height": 20.0, "cell": 1.0}
    png = (out / "plan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert not list(out.glob(".tmp-*"))


def test_path_csv_columns_hold_what_they_say(tmp_path):
    out = tmp_path / "o"
    assert main(["plan", "--out", str(out), *GRID, "--quiet"]) == 0
    _, header, rows = read_path_csv(out / "path.csv")
    col = {name: rows[:, i] for i, name in enumerate(header)}
    # the README's recipe reads the same table
    table = np.genfromtxt(out / "path.csv", delimiter=",", names=True, skip_header=1)
    assert table.dtype.names == tuple(header)
    np.testing.assert_array_equal(table["x"], col["x"])
    report = json.loads((out / "report.json").read_text())
    xy = np.column_stack([col["x"], col["y"]])
    np.testing.assert_array_equal(col["index"], np.arange(len(rows)))
    # arc length: running sum of the segment lengths (an independent NumPy computation)
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    np.testing.assert_allclose(col["arc_length"], np.r_[0.0, np.cumsum(seg)], rtol=1e-12)
    assert col["arc_length"][-1] == pytest.approx(report["path_length"], rel=1e-9)
    # heading: direction of the segment leaving each moving row
    moving = seg > 0
    want = np.arctan2(np.diff(xy[:, 1]), np.diff(xy[:, 0]))
    np.testing.assert_allclose(col["heading"][:-1][moving], want[moving], rtol=0, atol=1e-12)
    assert np.all(np.abs(col["heading"]) <= np.pi)
    # section: rows from each section's first row on carry its index into report["sections"]
    firsts = [s["first_index"] for s in report["sections"]]
    for i, first in enumerate(firsts):
        end = firsts[i + 1] if i + 1 < len(firsts) else len(rows)
        assert np.all(col["section"][first:end] == i)


def test_path_columns_on_pauses_and_still_paths():
    arc, heading = _io.path_columns(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]))
    np.testing.assert_array_equal(arc, [0.0, 0.0, 1.0, 2.0])
    # the pause at row 0 takes the first direction; the last row keeps the one before it
    np.testing.assert_allclose(heading, [0.0, 0.0, np.pi / 2, np.pi / 2])
    arc, heading = _io.path_columns(np.array([[2.0, 2.0], [2.0, 2.0]]))
    np.testing.assert_array_equal(arc, [0.0, 0.0])
    np.testing.assert_array_equal(heading, [0.0, 0.0])
    arc, heading = _io.path_columns(np.array([[3.0, 1.0], [2.0, 1.0], [2.0, 1.0]]))
    np.testing.assert_allclose(heading, [np.pi, np.pi, np.pi])


def test_report_records_the_run(tmp_path):
    out = tmp_path / "o"
    before = datetime.datetime.now(datetime.UTC).replace(microsecond=0)
    args = ["plan", "--out", str(out), *GRID, "--quiet"]
    assert main(args) == 0
    info = json.loads((out / "report.json").read_text())["run"]
    assert info["python"] == platform.python_version()
    assert info["numpy"] == np.__version__
    assert info["arnold_ccpp"] == ac.__version__
    assert info["command_line"] == "arnold-ccpp " + " ".join(args)
    created = datetime.datetime.fromisoformat(info["created_utc"])
    assert before <= created <= datetime.datetime.now(datetime.UTC)


def test_report_matches_the_api(tmp_path):
    args = ["plan", "--out", str(tmp_path / "o"), "--grid", "0", "10", "1.0", "--quiet"]
    assert main([*args, "--selection", "nearest", "--candidates", "paper"]) == 0
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    p = ac.plan_coverage(
        ws,
        robot,
        (10.0, 10.0),
        0.9,
        ac.build_candidates(ws, robot, ac.start_grid(0, 10, 1.0)),
        selection="nearest",
    )
    assert report["coverage"] == p.coverage and report["iterations"] == p.iterations
    assert report["path_length"] == p.path_length
    assert report["parameters"]["candidates"]["name"] == "paper"


def test_the_default_planner_is_greedy_on_the_auto_set(tmp_path):
    assert main(["plan", "--out", str(tmp_path / "o"), *GRID, "--quiet"]) == 0
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    cands = ac.auto_candidates(ws, robot, "greedy", starts=ac.start_grid(0, 10, 0.5))
    p = ac.plan_coverage(ws, robot, (10.0, 10.0), 0.9, cands, selection="greedy")
    assert report["parameters"]["candidates"]["headings"] == ["x", "z"]
    assert report["coverage"] == p.coverage and report["iterations"] == p.iterations


def test_target_not_reached_has_its_own_exit_status(tmp_path):
    out = tmp_path / "o"
    r = run("plan", "--out", str(out), *GRID, "--target", "1.0", "--max-sections", "3", "--quiet")
    assert r.returncode == cli.EXIT_NOT_REACHED == 3, r.stderr
    assert "status: not reached (max_sections exhausted)" in r.stdout
    assert "None" not in r.stdout and "not reached" in r.stdout
    assert len(r.stderr.strip().splitlines()) == 1 and "not reached" in r.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "not reached" and report["reached_at"] is None
    assert (out / "path.csv").exists() and (out / "plan.png").exists()


def test_help_documents_every_exit_status():
    r = run("plan", "--help")
    assert r.returncode == 0
    for status, words in [(0, "success"), (1, "failed"), (2, "bad arguments"),
                          (3, "not reached"), (130, "interrupted"), (143, "terminated")]:  # fmt: skip
        assert any(line.strip().startswith(f"{status} ") and words in line
                   for line in r.stdout.splitlines()), (status, r.stdout)  # fmt: skip


def test_without_out_plan_writes_a_default_folder_and_says_so(tmp_path):
    r = run("plan", *GRID, "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    folder = tmp_path / cli.DEFAULT_OUT["plan"]
    assert (folder / "path.csv").exists() and (folder / "report.json").exists()
    assert os.path.join(cli.DEFAULT_OUT["plan"], "path.csv") in r.stdout


def test_the_first_command_runs_twice(tmp_path):
    out = tmp_path / "out" / "paper-mission"
    for _ in range(2):
        r = run("plan", "--out", str(out), *GRID, "--quiet")
        assert r.returncode == 0, r.stderr
    marker = json.loads((out / _io.MARKER).read_text())
    assert marker["complete"] is True
    assert marker["files"] == ["path.csv", "plan.png", "report.json"]


def test_a_foreign_file_makes_the_folder_not_ours(tmp_path):
    out = tmp_path / "o"
    assert main(["mirror", "--out", str(out), "--n", "50", "--quiet"]) == 0
    (out / "notes.txt").write_text("mine")
    r = run("mirror", "--out", str(out), "--n", "50")
    assert r.returncode == 2 and "not empty" in r.stderr and "--force" in r.stderr
    assert (out / "notes.txt").read_text() == "mine"


def test_refuses_a_non_empty_out_without_force(tmp_path):
    (tmp_path / "keep.txt").write_text("precious")
    r = run("mirror", "--out", str(tmp_path), "--n", "50")
    assert r.returncode == 2 and "not empty" in r.stderr and "--force" in r.stderr
    assert (tmp_path / "keep.txt").read_text() == "precious"
    assert run("mirror", "--out", str(tmp_path), "--n", "50", "--force").returncode == 0
    # --force on a folder that holds other files does not claim it for later runs
    assert not (tmp_path / _io.MARKER).exists()


def test_a_refusal_after_out_was_made_leaves_no_folder_but_keeps_what_was_there(tmp_path):
    # The patrol checks its duration after --out is made: the folders this run made go, a
    # folder that was there before (empty, or a finished earlier run's) stays as it was.
    huge = ["patrol", "--duration", "1e12", "--no-key", "--quiet"]
    assert main([*huge, "--out", str(tmp_path / "a" / "b")]) == 2
    assert os.listdir(tmp_path) == []
    (tmp_path / "empty").mkdir()
    assert main([*huge, "--out", str(tmp_path / "empty")]) == 2
    assert os.listdir(tmp_path / "empty") == []
    done = tmp_path / "done"
    assert main(["mirror", "--out", str(done), "--n", "50", "--quiet"]) == 0
    before = {f: (done / f).read_bytes() for f in os.listdir(done)}
    assert main([*huge, "--out", str(done)]) == 2
    assert {f: (done / f).read_bytes() for f in os.listdir(done)} == before
    assert json.loads((done / _io.MARKER).read_text())["complete"] is True


def test_mirror_command(tmp_path):
    out = tmp_path / "m"
    r = run("mirror", "--out", str(out), "--arnold-state", "fixed", "--until-reflections", "20")
    assert r.returncode == 0, r.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["reflections"] == 20
    assert (out / "plan.png").exists() and (out / "path.csv").exists()
    # one key per meaning: the mirror mode is mirror_mode, mode is only the robot's sin/cos mode
    assert report["mirror_mode"] == "position" and "mode" not in report
    assert report["parameters"]["mirror_mode"] == "position"
    assert report["parameters"]["robot"]["mode"] == "fast"
    _, header, rows = read_path_csv(out / "path.csv")
    refl = rows[:, header.index("reflections")]
    assert refl[0] == 0 and refl[-1] == 20 and np.all(np.diff(refl) >= 0)


def test_mirror_until_zero_reflections_is_a_valid_run(tmp_path):
    r = run("mirror", "--out", str(tmp_path / "m"), "--until-reflections", "0")
    assert r.returncode == 0, r.stderr
    assert "reflections n_f = 0" in r.stdout


def test_an_empty_plan_prints_zero_length(tmp_path):
    r = run("plan", "--out", str(tmp_path / "o"), *GRID, "--target", "0", "--quiet")
    assert r.returncode == 0, r.stderr
    assert "path length: 0.0" in r.stdout and "-0.0" not in r.stdout


def test_rk2_is_heun(tmp_path):
    out = tmp_path / "o"
    assert main(["mirror", "--out", str(out), "--n", "30", "--integrator", "rk2", "--quiet"]) == 0
    report = json.loads((out / "report.json").read_text())
    assert report["parameters"]["robot"]["integrator"] == "heun"
    heun = ac.mirror_mapping(ac.Workplace(), ac.ChaoticRobot(integrator="heun"), n=30)
    _, header, rows = read_path_csv(out / "path.csv")
    np.testing.assert_array_equal(rows[:, header.index("x")], heun.path[:, 0])


@pytest.mark.parametrize(
    "args",
    [
        ["plan", "--target", "1.5"],
        ["plan", "--heading", "w"],
        ["plan", "--start", "30", "1"],
        ["plan", "--cell", "0"],
        ["plan", "--horizons", "a:b"],
        ["mirror", "--n", "0"],
        ["mirror", "--mirror-mode", "bounce"],
        ["mirror", "--until-reflections", "-1"],
        ["plan", "--threshold", "-0.1"],
        ["plan", "--horizons", "900,800"],
        ["plan", "--grid", "0", "10", "0"],
        ["plan", "--arnold-state", "1,2"],
        ["plan", "--integrator", "rk3"],
        ["plan", "--selection", "best"],
        ["plan", "--candidates", "mine"],
        ["plan", "--k", "0"],
        ["plan", "--scoring", "area"],
        ["plan", "--max-scale", "0"],
        ["plan", "--max-scale", "-2"],
        ["plan", "--horizons", "1:10000000000:1"],
        ["plan", "--horizons", "100:200000000:100000000"],
        ["plan", "--width", "1e9"],
        ["nonsense"],
    ],
)
def test_bad_arguments_exit_2_with_one_line(tmp_path, args):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out").exists()  # nothing was computed, no folder made


def test_max_scale_reaches_the_plan_and_its_report(tmp_path):
    import json

    out = tmp_path / "p"
    r = run("plan", "--out", str(out), *GRID, "--target", "0.5", "--max-scale", "0.5", "--quiet")
    assert r.returncode == 0, r.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["parameters"]["greedy"]["max_scale"] == 0.5
    r = run("plan", "--max-scale", "0", cwd=tmp_path)
    assert "invalid --max-scale = 0" in r.stderr and "> 0" in r.stderr
    # No limit: strict JSON has no Infinity, so the report writes the string "inf".
    r = run("plan", "--out", str(out), *GRID, "--target", "0.5", "--max-scale", "inf", "--quiet")
    assert r.returncode == 0, r.stderr

    def refuse(name: str) -> None:
        raise ValueError(f"non-standard JSON constant {name}")

    report = json.loads((out / "report.json").read_text(), parse_constant=refuse)
    assert report["parameters"]["greedy"]["max_scale"] == "inf"


def test_limit_messages_advise_only_what_can_be_raised(tmp_path):
    r = run("plan", "--width", "1e9", cwd=tmp_path)
    assert "cells" in r.stderr and "limit" in r.stderr
    assert "raise" not in r.stderr  # the cell limit is fixed: the advice is a larger cell
    assert "larger cell" in r.stderr
    with pytest.raises(ac.LimitError, match="max_points"):
        ac.ChaoticRobot().trajectory((1.0, 1.0), 10**12)


def test_empty_set_message_suggests_what_helps(tmp_path):
    r = run("plan", "--width", "50", "--height", "50", "--start", "25", "25", *GRID,
            "--selection", "nearest", "--candidates", "paper", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 2 and "empty" in r.stderr
    assert "arnold_state" not in r.stderr  # the seeding is already 'start'
    assert "--candidates auto" in r.stderr
    r = run("plan", "--arnold-state", "fixed", *GRID, "--selection", "nearest",
            "--candidates", "paper", cwd=tmp_path)  # fmt: skip
    assert r.returncode == 2 and "arnold_state='start'" in r.stderr


def test_unexpected_failures_are_one_line_with_status_1(tmp_path, monkeypatch, capsys):
    import arnold_ccpp.defaults

    def boom(*a, **k):
        raise RuntimeError("something\nbroke")

    monkeypatch.setattr(arnold_ccpp.defaults, "named_candidates", boom)
    assert main(["plan", "--out", str(tmp_path / "a"), *GRID, "--quiet"]) == cli.EXIT_FAILURE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "RuntimeError: something broke" in err[0]

    def oom(*a, **k):
        raise MemoryError

    monkeypatch.setattr(arnold_ccpp.defaults, "named_candidates", oom)
    assert main(["plan", "--out", str(tmp_path / "b"), *GRID, "--quiet"]) == cli.EXIT_FAILURE
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["arnold-ccpp: failed: out of memory"]


SIGTERM_SCRIPT = textwrap.dedent(
    """
    import os, signal, sys
    from arnold_ccpp import _io, cli

    real = _io.write_json

    def write_json(path, data):
        if path.endswith("report.json"):
            with _io.atomic_write(path) as fh:
                fh.write("{")
                os.kill(os.getpid(), signal.SIGTERM)  # arrives in the middle of the write
                fh.write("}")
        real(path, data)

    _io.write_json = write_json
    sys.exit(cli.main(sys.argv[1:]))
    """
)


def test_sigterm_during_a_write_leaves_no_partial_files(tmp_path):
    out = tmp_path / "o"
    args = ["mirror", "--out", str(out), "--n", "50", "--quiet"]
    r = subprocess.run([sys.executable, "-c", SIGTERM_SCRIPT, *args], capture_output=True,
                       text=True, timeout=120)  # fmt: skip
    assert r.returncode == 128 + signal.SIGTERM == cli.EXIT_TERMINATED, r.stderr
    assert r.stderr.strip() == "arnold-ccpp: terminated"
    assert not list(out.glob(".tmp-*")) and not (out / "report.json").exists()
    # the folder is still arnold-ccpp's: the rerun refreshes it without --force
    assert run(*args).returncode == 0


def test_sigterm_stops_a_long_search(tmp_path):
    # an exact-mode search over a fine grid takes minutes; SIGTERM must stop it promptly
    with subprocess.Popen(
        [sys.executable, "-m", "arnold_ccpp", "plan", "--out", str(tmp_path / "o"), "--mode",
         "exact", "--grid", "0", "10", "0.01", "--threads", "1"],
        stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True,
    ) as proc:  # fmt: skip
        assert proc.stderr is not None
        proc.stderr.readline()  # the first progress line: the search is running
        proc.send_signal(signal.SIGTERM)
        try:
            rc = proc.wait(timeout=20)
        finally:
            proc.kill()
        rest = proc.stderr.read()
    assert rc == cli.EXIT_TERMINATED, rest
    assert rest.strip().splitlines()[-1] == "arnold-ccpp: terminated"
    assert not list((tmp_path / "o").glob(".tmp-*"))


def test_without_matplotlib_plan_still_writes_path_and_report(tmp_path):
    script = textwrap.dedent(
        """
        import sys
        sys.modules["matplotlib"] = None  # import matplotlib now raises ImportError
        from arnold_ccpp import cli
        sys.exit(cli.main(sys.argv[1:]))
        """
    )
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, "-c", script, "plan", "--out", str(out), *GRID,
                        "--quiet"], capture_output=True, text=True, timeout=300)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert (out / "path.csv").exists() and (out / "report.json").exists()
    assert not (out / "plan.png").exists()
    assert "arnold-ccpp[plot]" in r.stderr


def test_read_path_csv_takes_both_layouts(tmp_path):
    pts = np.array([[0.5, 1.0], [2.0, 3.25], [2.0, 3.25]])
    new = tmp_path / "new.csv"
    _io.write_path_csv(new, pts, extra={"section": np.array([0, 0, 1])})
    np.testing.assert_array_equal(_io.read_path_csv(new), pts)
    old = tmp_path / "old.csv"
    old.write_text("x,y\n0.5,1.0\n2.0,3.25\n2.0,3.25\n")
    np.testing.assert_array_equal(_io.read_path_csv(old), pts)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="header"):
        _io.read_path_csv(bad)
