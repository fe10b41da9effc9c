"""Every capability with flows other than the Arnold flow: map workplaces, patrols, studies,
compare, the reproduction's sections and the command line (``--flow``, ``compare --flows``)."""

import json
import os
import pickle
import tempfile

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp.cli import main
from arnold_ccpp.flows import FLOWS, flow_by_name
from arnold_ccpp.maps import from_ros_map

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
L_ROOM = os.path.join(ROOT, "tests", "data", "maps", "l_room", "map.yaml")
KEY = b"flows everywhere"


@pytest.fixture(scope="module")
def l_room():
    return from_ros_map(L_ROOM)


def robot(name):
    return ac.ChaoticRobot(flow=flow_by_name(name))


# Map workplaces ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", [n for n in FLOWS if n != "arnold"])
def test_greedy_covers_a_map_with_every_flow_without_touching_a_wall(l_room, name):
    plan = ac.Greedy(robot(name)).plan(l_room, target=0.99)
    assert plan.status == "reached" and plan.coverage >= 0.99
    assert len(l_room.collisions(plan.path)) == 0
    assert plan.planner["robot"]["system"] == flow_by_name(name).params()["system"]
    # the flow drives it: another flow's plan from the same start is another path
    other = ac.Greedy(robot("arnold")).plan(l_room, target=0.99)
    assert len(plan.path) != len(other.path) or not np.array_equal(plan.path, other.path)


def test_mirror_and_keyed_plans_on_a_map_with_another_flow(l_room):
    r = robot("rossler")
    m = ac.Mirror(r, max_iterations=3000).plan(l_room, target=0.5)
    assert len(l_room.collisions(m.path)) == 0 and m.coverage > 0.2
    a = ac.Greedy(r).plan(l_room, target=0.9, key=KEY)
    b = ac.Greedy(r).plan(l_room, target=0.9, key=KEY)
    c = ac.Greedy(r).plan(l_room, target=0.9, key=KEY + b"!")
    np.testing.assert_array_equal(a.path, b.path)
    assert a.key_fingerprint == ac.fingerprint(KEY) and not np.array_equal(a.path, c.path)
    assert len(l_room.collisions(a.path)) == 0 and a.coverage >= 0.9


# Patrols ----------------------------------------------------------------------------------------


def test_patrol_with_another_flow_is_keyed_continuous_and_clear(l_room):
    planner = ac.Greedy(robot("lorenz"))
    p = ac.patrol(l_room, planner, key=KEY, passes=2, target=0.95)
    again = ac.patrol(l_room, planner, key=KEY, passes=2, target=0.95)
    np.testing.assert_array_equal(p.path, again.path)
    assert len(p.passes) == 2 and p.planner["robot"]["system"] == "lorenz"
    assert len(l_room.collisions(p.path)) == 0
    # continuous: consecutive points are within a step of the path (no jumps between passes)
    steps = np.linalg.norm(np.diff(p.path, axis=0), axis=1)
    assert steps.max() <= l_room.cell + 1e-9
    other = ac.patrol(l_room, planner, key=KEY + b"?", passes=2, target=0.95)
    assert not np.array_equal(p.path[: len(other.path)], other.path[: len(p.path)])


# Studies ----------------------------------------------------------------------------------------


def test_a_study_of_flows_gives_the_same_rows_in_a_process_pool(tmp_path):
    planners = [ac.Greedy(robot("chen")), ac.Mirror(robot("chua"), max_iterations=4000)]
    s = ac.Study([L_ROOM], planners, starts=2, keys=[KEY, 7], targets=0.8)
    assert len(s) == 2 * 2 * 2  # both planners keyed, 2 starts, 2 keys
    rep = s.run(tmp_path, executor="processes", workers=2, progress=False)
    assert rep.done == len(s) and rep.failed == 0
    df = ac.read_results(tmp_path).sort_values("task_id").reset_index(drop=True)
    ref = s.run_inline()
    by_id = {r["task_id"]: r for r in ref}
    for _, row in df.iterrows():
        mine = by_id[row["task_id"]]
        assert row["coverage"] == mine["coverage"] and row["iterations"] == mine["iterations"]
    assert len(ref) == len(df)
    # the rows say which flow drove each planner
    systems = {json.loads(p)["robot"]["system"] for p in df["planner_params"]}
    assert systems == {"chen", "chua"}


def test_planners_over_every_flow_pickle_to_equal_objects():
    for name in FLOWS:
        g = ac.Greedy(robot(name))
        assert pickle.loads(pickle.dumps(g)) == g


# Compare ----------------------------------------------------------------------------------------


def test_compare_planners_with_another_flow_measures_that_flow():
    ws = ac.Workplace(20.0, 20.0, 1.0)
    r = robot("lorenz")
    c = ac.compare_planners(
        ws, [ac.Greedy(r), ac.Mirror(r, max_iterations=5000), ac.Sweep()], starts=2
    )
    rows = {row["planner"]: row for row in (c.mission_row(n) for n in c.names)}
    assert rows["greedy"]["coverage"] >= 0.9
    # the generator's largest exponent is the Lorenz flow's (0.906 per flow time), seen per
    # robot time (x the time scale): an Arnold robot's would be about 0.1
    lam = rows["greedy"]["lyapunov"]
    assert lam == pytest.approx(0.906 * r.time_scale, rel=0.2)


def test_the_default_planners_over_another_flow_all_plan():
    # the paper's rule gets a set even where the paper's threshold leaves none: the Lorenz robot
    # reaches 40 % of 20 x 20 from no start of the paper's grid, so its set has threshold 0;
    # on 12 x 12 some starts reach 40 % and the paper's set is kept as it is
    def nearest_set(ws):
        planners = ac.compare.default_planners(ws, robot("lorenz"), max_iterations=4000,
                                               baseline_iterations=4000)  # fmt: skip
        assert planners[1].name == "nearest"
        return planners, planners[1].candidates

    assert nearest_set(ac.Workplace(12.0, 12.0, 1.0))[1].threshold == 0.4
    planners, cands = nearest_set(ac.Workplace(20.0, 20.0, 1.0))
    assert cands.threshold == 0.0 and len(cands) > 0
    c = ac.compare_planners(ac.Workplace(20.0, 20.0, 1.0), planners, starts=1)
    assert {r.planner for r in c.mission} == set(ac.compare.PLANNERS)


# The reproduction's sections --------------------------------------------------------------------


def test_the_reproduction_sections_run_with_another_flow():
    from arnold_ccpp.reproduce import MODE, SEEDINGS, config
    from arnold_ccpp.reproduce.report import Report, Study
    from arnold_ccpp.reproduce.sections import SECTIONS

    pytest.importorskip("matplotlib")

    def run(name):
        study = Study(cfg=config(True), robots={
            s: ac.ChaoticRobot(flow=flow_by_name(name), arnold_state=s, mode=MODE)
            for s in SEEDINGS})  # fmt: skip
        doc = Report(tempfile.mkdtemp())
        for section in SECTIONS:
            numbers, arrays = section.compute(study)
            study.res[section.KEY] = numbers
            section.write(doc, study, arrays)
        return study.res, doc

    res, doc = run("lorenz")
    assert len(doc.figures) > 5 and all(
        os.path.exists(os.path.join(doc.figdir, f)) for f in doc.figures
    )
    # the robot's flow drives the sections: Figs. 4-5's compressed coverage from (10, 10) is the
    # Lorenz robot's, computed here independently, and not the Arnold robot's
    ws = ac.Workplace(20.0, 20.0, 1.0)
    n = res["fig4_5"]["start"]["n"][-1]

    def mapped(r):
        return ws.coverage(ws.compress(r.trajectory((10.0, 10.0), n)))

    got = res["fig4_5"]["start"]["mapped"][-1]
    assert got == pytest.approx(mapped(ac.ChaoticRobot(flow=ac.Lorenz(), mode=MODE)))
    assert got != pytest.approx(mapped(ac.ChaoticRobot(mode=MODE)))
    # every plan of the planner section reached its target or says why not
    for r in res["plan"]["runs"]:
        assert r["coverage"] >= 0.9 or r["status"] != "reached"


# Command line -----------------------------------------------------------------------------------


def _run(args, capsys):
    try:
        code = main(args)
    except SystemExit as exc:  # argparse's refusals
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_cli_plan_with_another_flow_reports_it(tmp_path, capsys):
    out = tmp_path / "p"
    code, so, err = _run(["plan", "--flow", "lorenz", "--flow-params", "rho=35",
                          "--target", "0.6", "--out", str(out), "--quiet"], capsys)  # fmt: skip
    assert code == 0, err
    assert "robot: lorenz (rho 35), heading z, time scale 0.0125" in so
    rep = json.loads((out / "report.json").read_text())
    robot_params = rep["parameters"]["robot"]
    assert robot_params["system"] == "lorenz" and robot_params["rho"] == 35.0
    assert robot_params["time_scale"] == 0.0125


def test_cli_patrol_with_another_flow_says_so(tmp_path, capsys):
    code, so, err = _run(["patrol", "--flow", "rossler", "--passes", "1", "--no-key",
                          "--target", "0.8", "--out", str(tmp_path / "p"), "--quiet"],
                         capsys)  # fmt: skip
    assert code == 0, err
    assert "robot: rossler, heading y, time scale 0.1625" in so
    rep = json.loads((tmp_path / "p" / "report.json").read_text())
    assert "rossler" in json.dumps(rep)


def test_cli_mirror_and_heading_and_time_scale_options(tmp_path, capsys):
    code, so, err = _run(["mirror", "--flow", "chua", "--heading", "x", "--time-scale", "0.05",
                          "--n", "500", "--out", str(tmp_path / "m"), "--quiet"], capsys)  # fmt: skip
    assert code == 0, err
    assert "chua" in so and "heading x" in so and "time scale 0.05" in so


@pytest.mark.parametrize(
    "args, words",
    [
        (["plan", "--flow", "lorenz", "--a", "2"], ["--a", "lorenz", "--flow-params"]),
        (["plan", "--flow", "lorenz", "--flow-params", "foo=1"], ["'foo'", "sigma, rho, beta"]),
        (["plan", "--flow", "sprott-b", "--flow-params", "a=1"], ["'a'", "no parameters"]),
        (["plan", "--flow-params", "rho"], ["NAME=VALUE"]),
        (["plan", "--flow", "nope"], ["'nope'", "lorenz"]),
        (["compare", "--flows", "arnold,lorenz", "--flow", "chen"], ["--flow", "--flows"]),
        (["compare", "--flows", "arnold", "--heading", "x"], ["--heading", "--flows"]),
        (["compare", "--flows", "arnold,nope"], ["'nope'"]),
        (["compare", "--flows", ","], ["--flows"]),
        (["compare", "--quick"], ["--quick", "--flows"]),
    ],
)  # fmt: skip
def test_cli_flow_options_refuse_bad_input_in_one_line(args, words, capsys):
    code, so, err = _run(args, capsys)
    assert code == 2 and so == ""
    line = err.strip().splitlines()[-1]
    for w in words:
        assert w in line


def test_cli_compare_flows_writes_the_table_and_a_report(tmp_path, capsys):
    out = tmp_path / "f"
    code, so, err = _run(["compare", "--flows", "arnold,rossler", "--quick",
                          "--out", str(out)], capsys)  # fmt: skip
    assert code == 0, err
    assert "| arnold | z, 1 |" in so and "| rossler | y," in so
    assert "rossler done (2/2" in err  # progress
    data = json.loads((out / "flows.json").read_text())
    assert data["arnold_ccpp"] == ac.__version__ and data["parameters"]["flows"] == [
        "arnold",
        "rossler",
    ]
    assert data["run"]["command_line"].startswith("arnold-ccpp compare --flows")
    rows = {r["flow"]: r for r in data["rows"]}
    # the Arnold row is the package's default robot: its greedy 90 % of 20 x 20 is the
    # README's mission (1,140 iterations)
    direct = ac.Greedy().plan(ac.Workplace(20, 20, 1), (10.0, 10.0), 0.9)
    assert rows["arnold"]["g20_90"]["iterations"] == direct.iterations
    assert rows["rossler"]["time_scale"] == ac.Rossler().default_time_scale
    assert (out / "flows.md").read_text().startswith("arnold-ccpp")
    if pytest.importorskip("matplotlib"):
        assert (out / "raw-coverage.png").stat().st_size > 1000


def test_cli_compare_flows_on_a_map_plans_on_it(tmp_path, capsys):
    code, so, err = _run(["compare", "--flows", "lu", "--quick", "--map", L_ROOM, "--cell",
                          "0.5", "--quiet"], capsys)  # fmt: skip
    assert code == 0, err
    assert "greedy map 99 %" in so
    row = so.strip().splitlines()[-1]
    assert "not reached" not in row


def test_a_study_spec_gives_a_planner_another_flow(tmp_path):
    from arnold_ccpp.study.spec import load_spec

    spec = tmp_path / "spec.toml"
    spec.write_text(
        '[[workplaces]]\nrectangle = [10, 10, 1]\n\n[[planners]]\ntype = "greedy"\n'
        'robot = {flow = "lorenz", flow_params = {rho = 30.0}, time_scale = 0.02}\n'
    )
    study = load_spec(spec)
    (task,) = study.tasks()[:1]
    r = task.planner.robot
    assert r.flow == ac.Lorenz(rho=30.0) and r.time_scale == 0.02 and r.heading == "z"
    for bad, words in (('{flow = "nope"}', ["'nope'"]), ('{flow = "chen", a = 2.0}', ["a", "chen"]),
                       ('{flow = "lorenz", flow_params = 3}', ["flow_params"])):  # fmt: skip
        spec.write_text(spec.read_text().rsplit("robot = ", 1)[0] + f"robot = {bad}\n")
        with pytest.raises(ac.ParameterError) as info:
            load_spec(spec)
        assert "robot" in str(info.value) and all(w in str(info.value) for w in words)


def test_cli_compare_of_the_planners_with_another_flows_robot(tmp_path, capsys):
    # the Lorenz robot reaches the paper's 40 % from no start: the paper's rule still runs, on
    # the same grid at threshold 0, and says so
    code, so, err = _run(["compare", "--flow", "lorenz", "--random-starts", "1", "--out",
                          str(tmp_path / "c")], capsys)  # fmt: skip
    assert code == 0, err
    assert "threshold 0" in err and "| nearest |" in so
    rep = json.loads((tmp_path / "c" / "report.json").read_text())
    text = json.dumps(rep["parameters"])
    assert '"system": "lorenz"' in text
