"""The command line: the paper's mission end to end, outputs, exit codes."""

import csv
import json
import subprocess
import sys

import pytest

import arnold_ccpp as ac
from arnold_ccpp.cli import main


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "arnold_ccpp", *args], capture_output=True, text=True, timeout=600
    )


def test_plan_writes_path_report_and_picture(tmp_path):
    out = tmp_path / "mission"
    r = run("plan", "--out", str(out), "--grid", "0", "10", "0.5")
    assert r.returncode == 0, r.stderr
    assert "status: reached" in r.stdout
    with open(out / "path.csv") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["x", "y"]
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "reached" and report["coverage"] >= 0.90
    assert len(rows) - 1 == report["n_points"] == report["iterations"] + 1
    assert report["version"] == ac.__version__
    assert report["parameters"]["start_grid"] == [0.0, 10.0, 0.5]
    assert report["parameters"]["workplace"] == {"width": 20.0, "height": 20.0, "cell": 1.0}
    png = (out / "plan.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert not list(out.glob(".tmp-*"))


def test_report_matches_the_api(tmp_path):
    assert main(["plan", "--out", str(tmp_path / "o"), "--grid", "0", "10", "1.0", "--quiet"]) == 0
    report = json.loads((tmp_path / "o" / "report.json").read_text())
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    p = ac.plan_coverage(
        ws, robot, (10.0, 10.0), 0.9, ac.build_candidates(robot, ws, ac.start_grid(0, 10, 1.0))
    )
    assert report["coverage"] == p.coverage and report["iterations"] == p.iterations
    assert report["path_length"] == p.length


def test_mirror_command(tmp_path):
    out = tmp_path / "m"
    r = run("mirror", "--out", str(out), "--arnold-state", "fixed", "--until-reflections", "20")
    assert r.returncode == 0, r.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["reflections"] == 20
    assert (out / "plan.png").exists() and (out / "path.csv").exists()


def test_refuses_a_non_empty_out_without_force(tmp_path):
    (tmp_path / "keep.txt").write_text("precious")
    r = run("mirror", "--out", str(tmp_path), "--n", "50")
    assert r.returncode == 2 and "not empty" in r.stderr and "--force" in r.stderr
    assert (tmp_path / "keep.txt").read_text() == "precious"
    assert run("mirror", "--out", str(tmp_path), "--n", "50", "--force").returncode == 0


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
        ["plan", "--threshold", "-0.1"],
        ["plan", "--horizons", "900,800"],
        ["plan", "--grid", "0", "10", "0"],
        ["plan", "--arnold-state", "1,2"],
        ["nonsense"],
    ],
)
def test_bad_arguments_exit_2_with_one_line(args):
    r = run(*args)
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "Traceback" not in r.stderr
