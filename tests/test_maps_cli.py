"""The command line on map workplaces: --map, --polygon, --wkt, --robot-radius, and the map-aware
outputs (path.geojson, nav_path.json, map facts and collisions in report.json, the plot)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from arnold_ccpp import _io, cli, maps, plot

DATA = Path(__file__).parent / "data" / "maps"
# The nearest planner on the paper's set, as these tests were written for; the CLI's default is
# now the greedy planner, which on a map can end "not reached" (exit 3) where nearest reaches.
QUICK = ["--selection", "nearest", "--candidates", "paper", "--grid", "0", "10", "1",
         "--horizons", "800:900:100", "--threshold", "0.2", "--max-iterations", "20000",
         "--quiet"]  # fmt: skip


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = cli.main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_on_a_ros_map_writes_every_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["plan", "--map", str(DATA / "door" / "map.yaml"), "--cell", "0.5",
            "--robot-radius", "0.2", "--start", "1", "2", "--target", "0.5", "--out", str(out),
            *QUICK]  # fmt: skip
    code, text, _ = run(argv, capsys)
    assert code == 0
    assert "narrower than the robot" in text and "collisions:" in text
    path = _io.read_path_csv(out / "path.csv")
    assert tuple(path[0]) == (1.0, 2.0)  # the start, in the map frame
    report = json.loads((out / "report.json").read_text())
    reach = report["map"]["reachability"]
    assert reach["unreachable_cells"]["narrow_passage"] > 0
    assert reach["unreachable_cells"]["enclosed"] > 0
    assert report["map"]["workplace"]["origin"] == [-2.0, -1.0]
    ws = maps.from_ros_map(DATA / "door" / "map.yaml", 0.5, 0.2)
    assert report["collisions"]["count"] == len(ws.collisions(path))
    assert report["coverage"] == pytest.approx(ws.coverage(path))
    feat = json.loads((out / "path.geojson").read_text())
    np.testing.assert_array_equal(np.array(feat["geometry"]["coordinates"]), path)
    assert feat["properties"]["parameters"]["workplace"]["robot_radius"] == 0.2
    nav = json.loads((out / "nav_path.json").read_text())
    assert nav["header"]["frame_id"] == "map" and len(nav["poses"]) == len(path)
    assert (out / "plan.png").stat().st_size > 10_000


@pytest.mark.parametrize("kind", ["polygon", "wkt"])
def test_plan_on_a_polygon(tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str) -> None:
    src = (["--polygon", str(DATA / "field.geojson")] if kind == "polygon" else
           ["--wkt", "POLYGON ((0 0, 12 0, 12 8, 0 8, 0 0), (5 3, 7 3, 7 5, 5 5, 5 3))"])  # fmt: skip
    argv = ["plan", *src, "--cell", "1", "--robot-radius", "0.3", "--start", "2", "2",
            "--target", "0.3", "--out", str(tmp_path / kind), *QUICK]  # fmt: skip
    code, text, _ = run(argv, capsys)
    assert code == 0, text
    report = json.loads((tmp_path / kind / "report.json").read_text())
    assert report["map"]["workplace"]["source"]["type"] == "polygon"


def test_mirror_on_a_map_runs_in_the_map_frame(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["mirror", "--map", str(DATA / "l_room" / "map.yaml"), "--cell", "0.5", "--start",
            "1", "1", "--n", "300", "--out", str(tmp_path / "m"), "--quiet"]  # fmt: skip
    code, text, _ = run(argv, capsys)
    assert code == 0, text
    pts = _io.read_path_csv(tmp_path / "m" / "path.csv")
    assert tuple(pts[0]) == (1.0, 1.0)
    # The L-room map spans [-1, 11] x [-2, 8]: the run stays in that rectangle.
    assert pts[:, 0].min() >= -1.0 and pts[:, 0].max() <= 11.0
    assert pts[:, 1].min() >= -2.0 and pts[:, 1].max() <= 8.0


@pytest.mark.parametrize(
    ("extra", "code", "needle"),
    [
        (["--map", "/nonexistent/map.yaml"], 1, "cannot read"),
        (
            ["--map", str(DATA / "door" / "map.yaml"), "--wkt", "POLYGON ((0 0, 1 0, 1 1, 0 0))"],
            2,
            "give one workplace",
        ),
        (["--robot-radius", "0.3"], 2, "--robot-radius"),
        (
            ["--map", str(DATA / "door" / "map.yaml"), "--start", "-1.5", "-0.5"],
            2,
            "a clear start is",
        ),
        (["--wkt", "LINESTRING (0 0, 1 1)"], 2, "POLYGON"),
    ],
)
def test_map_arguments_fail_with_one_line(
    capsys: pytest.CaptureFixture[str], extra: list[str], code: int, needle: str
) -> None:
    got, out, err = run(["plan", *extra, *QUICK], capsys)
    assert got == code
    assert needle in err and len(err.strip().splitlines()) == 1


def test_plot_map_names_every_layer() -> None:
    ws = maps.from_ros_map(DATA / "door" / "map.yaml", 0.5, 0.2)
    path = np.array([[1.0, 2.0], [2.0, 2.5], [3.0, 2.0], [4.5, 2.0]])
    ax = plot.plot_path(ws, path, title="door")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for want in ("free", "occupied", "unknown", "within robot radius",
                 "free, unreachable: passage narrower than the robot",
                 "free, unreachable: walled off", "path", "start", "end"):  # fmt: skip
        assert want in labels
    assert any(s.startswith("covered cells") for s in labels)
    assert any(s.startswith("collisions (") for s in labels)  # the last step enters the wall
    assert ax.get_xlim() == (-2.0, 14.0)
    import matplotlib.pyplot as plt

    plt.close(ax.figure)
