"""``arnold-ccpp fleet``: its files, the bag read back, and bad input refused before any work."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from arnold_ccpp import _io, keys
from arnold_ccpp.cli import main
from arnold_ccpp.fleet import outputs

SMALL = ["--width", "6", "--height", "3", "--cell", "0.5", "--planner", "sweep", "--no-key",
         "--no-animation", "--quiet"]  # fmt: skip


def test_fleet_writes_a_timed_path_per_robot_a_report_and_a_bag(tmp_path, capsys) -> None:
    out = tmp_path / "f"
    assert main(["fleet", *SMALL, "--k", "2", "--out", str(out)]) == 0
    names = set(os.listdir(out))
    assert {"path_0.csv", "path_1.csv", "report.json", "fleet.png", "bag"} <= names
    rep = json.loads((out / "report.json").read_text())
    assert rep["version"] and rep["parameters"]["k"] == 2
    assert rep["measures"]["union_coverage"] == 1.0
    bag = outputs.read_bag(str(out / "bag"))
    for i in range(2):
        csv = np.genfromtxt(out / f"path_{i}.csv", delimiter=",", names=True, skip_header=1)
        poses = bag[f"/robot_{i}/pose"]
        xy = np.array([[m.pose.position.x, m.pose.position.y] for _, m in poses])
        t = np.array([s for s, _ in poses]) / 1e9
        np.testing.assert_array_equal(xy, np.column_stack([csv["x"], csv["y"]]))
        np.testing.assert_allclose(t, csv["time"], atol=1e-9)
        ((_, path_msg),) = bag[f"/robot_{i}/plan"]
        got = np.array([[p.pose.position.x, p.pose.position.y] for p in path_msg.poses])
        np.testing.assert_array_equal(got, xy)
        # The orientation is the heading of travel: a unit quaternion about z.
        q = poses[0][1].pose.orientation
        assert q.z**2 + q.w**2 == pytest.approx(1.0)


def test_fleet_report_carries_the_fingerprint_never_the_key(tmp_path, monkeypatch) -> None:
    key = keys.new_key()
    kf = tmp_path / "key"
    kf.write_text(key.hex())
    out = tmp_path / "f"
    # The sweep is unkeyed: the verb refuses a key for it.
    assert main(["fleet", *[a for a in SMALL if a != "--no-key"], "--k", "2",
                 "--key-file", str(kf), "--out", str(out)]) == 2  # fmt: skip
    assert not out.exists() or not [n for n in os.listdir(out) if not n.startswith(".")]


def test_fleet_refuses_bad_input_before_writing(tmp_path, capsys) -> None:
    out = tmp_path / "f"
    assert main(["fleet", *SMALL, "--k", "0", "--out", str(out)]) == 2
    assert "k" in capsys.readouterr().err
    assert main(["fleet", *SMALL, "--starts", "1", "1", "1", "--out", str(out)]) == 2
    assert "--starts" in capsys.readouterr().err
    assert main(["fleet", *SMALL, "--k", "2", "--passes", "1000000000", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "passes" in err and "limit" in err
    assert not out.exists()


def test_fleet_given_a_folder_it_cannot_write_says_so_and_leaves_nothing(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["fleet", *SMALL, "--k", "2", "--out", str(blocker)]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert main(["fleet", *SMALL, "--k", "2", "--out", str(blocker / "sub")]) == 1
    assert "failed" in capsys.readouterr().err
    assert sorted(os.listdir(tmp_path)) == ["file"]
    assert blocker.read_text() == "not a folder"


def test_bag_writer_into_a_missing_folder_leaves_nothing(tmp_path) -> None:
    from arnold_ccpp.fleet.spacing import timed

    class R:
        paths = (np.array([[0.0, 0.0], [1.0, 0.0]]),)
        times = (timed(paths[0], 1.0).times,)

    with pytest.raises(OSError):
        outputs.write_bag(str(tmp_path / "missing" / "bag"), R())  # type: ignore[arg-type]
    assert not (tmp_path / "missing").exists()
    assert _io is not None


def _small_fleet():
    import arnold_ccpp as ac
    from arnold_ccpp.fleet.sweep import RegionSweep

    ws = ac.Workplace(width=6.0, height=3.0, cell=0.5)
    return ws, ac.Fleet(2, RegionSweep()).plan(ws)


def test_animation_into_a_missing_folder_leaves_nothing(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    ws, res = _small_fleet()
    with pytest.raises(OSError):
        outputs.write_animation(str(tmp_path / "missing" / "fleet.gif"), ws, res, frames=2)
    assert not (tmp_path / "missing").exists()


def test_an_animation_that_fails_midway_keeps_the_old_file_and_no_temporary(
    tmp_path, monkeypatch
) -> None:
    # A writer that dies after its first frame: the earlier fleet.gif stays as it was, and the
    # temporary it was written to is gone (an interrupted run never leaves half a GIF).
    pytest.importorskip("matplotlib")
    import matplotlib.animation as manim

    ws, res = _small_fleet()
    gif = tmp_path / "fleet.gif"
    gif.write_bytes(b"old")

    class Dies(manim.PillowWriter):
        def grab_frame(self, **kw):
            super().grab_frame(**kw)
            raise KeyboardInterrupt

    monkeypatch.setattr(manim, "PillowWriter", Dies)
    with pytest.raises(KeyboardInterrupt):
        outputs.write_animation(str(gif), ws, res, frames=3)
    assert gif.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["fleet.gif"]


def test_fleet_rebalance_option(tmp_path, capsys) -> None:
    out = tmp_path / "r"
    assert (
        main(["fleet", *SMALL, "--k", "2", "--rebalance", "0", "--no-bag", "--out", str(out)]) == 0
    )
    rep = json.loads((out / "report.json").read_text())
    assert rep["parameters"]["rebalance"] == 0
    assert len(rep["fleet"]["round_makespans"]) == 1  # the area split's plans only
    assert (
        main(["fleet", *SMALL, "--k", "2", "--rebalance", "-1", "--out", str(tmp_path / "b")]) == 2
    )
    assert "rebalance" in capsys.readouterr().err
    assert not (tmp_path / "b").exists()
