"""Planners as objects: one ``plan`` method, one result type, and code that takes any planner."""

from __future__ import annotations

import ast
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import compare as C

DATA = Path(__file__).parent / "data" / "maps"
PACKAGE = Path(ac.__file__).parent
WS = ac.Workplace()
SMALL_SET = {"candidates": "greedy"}


@pytest.fixture(scope="module")
def door() -> ac.MapWorkplace:
    return ac.Workplace.from_ros_map(DATA / "door" / "map.yaml", cell=0.5, robot_radius=0.2)


def every_planner() -> list[Any]:
    return [ac.Greedy(), ac.Nearest(), ac.Mirror(), ac.Mirror(mode="fold"),
            ac.RandomWalk(), ac.Sweep()]  # fmt: skip


@pytest.mark.parametrize("planner", every_planner(), ids=lambda p: p.name)
def test_every_planner_plans_a_rectangle_and_a_map(planner: Any, door: ac.MapWorkplace) -> None:
    for ws, target in ((ac.Workplace(10.0, 8.0, 1.0), 0.8), (door, 0.6)):
        plan = planner.plan(ws, target=target)
        assert isinstance(plan, ac.Plan)
        # mirror mapping in position mode hugs the walls: it need not reach the target
        assert (plan.status == "reached") == (plan.coverage >= target)
        if plan.status != "reached":
            assert isinstance(planner, ac.Mirror) and plan.reason.startswith("max_iterations")
            continue
        assert plan.planner["name"] == planner.name == planner.params()["name"]
        # start=None is the workplace's default start
        assert tuple(plan.path[0]) == pytest.approx(ws.default_start())
        assert plan.reason == "target reached"
        assert plan.coverage == ws.coverage(plan.path)
        assert plan.iterations == len(plan.path) - 1
        seg = np.hypot(*np.diff(plan.path, axis=0).T)
        assert plan.path_length == pytest.approx(seg.sum())
        assert plan.reached_at is not None
        assert ws.coverage(plan.path[: plan.reached_at + 1]) >= target
        assert 0.0 <= plan.transit_length <= plan.path_length
        if isinstance(ws, ac.MapWorkplace):
            assert ws.is_collision_free(plan.path)
        report = plan.to_json_dict()
        assert report["planner"] == planner.params()
        if not isinstance(planner, ac.Greedy | ac.Nearest):
            assert plan.sections == ()


def test_the_objects_and_the_shortcut_plan_the_same_bits() -> None:
    robot = ac.ChaoticRobot()
    a = ac.plan_coverage(WS, robot, (10.0, 10.0), 0.9)
    b = ac.Greedy(robot).plan(WS, (10.0, 10.0), 0.9)
    c = ac.Greedy().plan(WS)  # every default: the paper's mission
    assert a == b == c
    assert a.path.tobytes() == c.path.tobytes()
    near = ac.plan_coverage(WS, robot, (10.0, 10.0), 0.9, selection="nearest")
    assert near == ac.Nearest(robot).plan(WS, (10.0, 10.0), 0.9)
    assert near.parameters["selection"] == "nearest" and a.parameters["selection"] == "greedy"


def test_the_default_planner_is_the_greedy_and_options_of_the_paper_rule_say_so() -> None:
    with pytest.raises(TypeError, match="selection='nearest'"):
        ac.plan_coverage(WS, ac.ChaoticRobot(), target=0.5, min_factor=0.0)
    with pytest.raises(TypeError, match="unknown options"):
        ac.plan_coverage(WS, ac.ChaoticRobot(), target=0.5, kk=3)


def test_candidate_sets_are_built_once_per_workplace_and_robot() -> None:
    ws = ac.Workplace(6.0, 6.0, 1.0)
    g = ac.Greedy(**SMALL_SET)  # type: ignore[arg-type]
    first = g.candidate_set(ws)
    assert g.candidate_set(ws) is first
    # another planner object with the same set and robot reuses it too
    assert ac.Greedy(k=10, **SMALL_SET).candidate_set(ws) is first  # type: ignore[arg-type]
    # a given set is used as given
    assert ac.Greedy(candidates=first).candidate_set(ws) is first


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: ac.Greedy(k=0), "k"),
        (lambda: ac.Greedy(scoring="area"), "scoring"),
        (lambda: ac.Greedy(max_sections=0), "max_sections"),
        (lambda: ac.Nearest(min_factor=2.0), "min_factor"),
        (lambda: ac.Greedy(candidates="many"), "candidates"),
        (lambda: ac.Mirror(mode="bounce"), "mode"),
        (lambda: ac.RandomWalk(step=0.0), "step"),
        (lambda: ac.Sweep(speed=-1.0), "speed"),
    ],
)
def test_options_are_checked_when_the_planner_is_built(make: Any, match: str) -> None:
    with pytest.raises(ac.ParameterError, match=match):
        make()


class Columns:
    """A planner written in a test: up and down the columns of cell centres of a rectangle
    (no sections, no robot, no start of its own)."""

    name = "columns"

    def params(self) -> dict[str, Any]:
        return {"name": self.name}

    def plan(
        self,
        ws: ac.Workplace,
        start: tuple[float, float] | None = None,
        target: float = 0.9,
        **_: Any,
    ) -> ac.Plan:
        ny, nx = ws.shape
        pts = [(ix, iy if ix % 2 == 0 else ny - 1 - iy) for ix in range(nx) for iy in range(ny)]
        path = (np.array(pts, dtype=float) + 0.5) * ws.cell
        return ac.Plan.from_path(ws, path, target, planner=self.params())


def test_a_planner_of_ones_own_runs_through_compare_and_the_metrics() -> None:
    ws = ac.Workplace(6.0, 5.0, 1.0)
    plan = Columns().plan(ws, target=0.9)
    assert plan.status == "reached" and plan.planner == {"name": "columns"}
    m = ac.measure(ws, plan)
    assert m.planner == "columns" and m.target == 0.9
    assert m.iterations_to_target == plan.reached_at
    assert m.length_to_target == pytest.approx(np.hypot(*np.diff(
        plan.path[: plan.reached_at + 1], axis=0).T).sum())  # fmt: skip
    c = ac.compare_planners(ws, [Columns(), ac.Sweep()], starts=2, target=0.9)
    assert c.names == ("columns", "boustrophedon")
    assert len(c.random) == 4
    row = c.mission_row("columns")
    assert row["reached"] and row["lyapunov"] is None  # it cannot say
    assert c.median_row("boustrophedon")["lyapunov"] == 0.0
    assert c.targets() == []  # the targets compare the greedy with the nearest rule and the sweep
    with pytest.raises(ac.ParameterError, match="repeat"):
        ac.compare_planners(ws, [Columns(), Columns()], starts=1)
    with pytest.raises(TypeError, match="plan"):
        ac.compare_planners(ws, [object()], starts=1)


def test_compare_planners_reproduces_the_comparison_from_the_objects() -> None:
    small = {"target": 0.5, "n_random": 2, "nearest_grid": (0.0, 10.0, 1.0),
             "greedy_grid": (0.0, 10.0, 2.0), "max_iterations": 5000,
             "baseline_iterations": 5000}  # fmt: skip
    old = C.compare(WS, ac.ChaoticRobot(), (10.0, 10.0), **small)  # type: ignore[arg-type]
    robot = ac.ChaoticRobot()
    greedy = ac.build_candidates(WS, robot, ac.start_grid(0, 10, 2.0), ac.GREEDY_HORIZONS, 0.0,
                                 headings=ac.GREEDY_HEADINGS)  # fmt: skip
    paper = ac.build_candidates(WS, robot, ac.start_grid(0, 10, 1.0))
    planners = [
        ac.Greedy(robot, candidates=greedy, max_iterations=5000),
        ac.Nearest(robot, candidates=paper, max_iterations=5000),
        ac.Mirror(robot, max_iterations=5000),
        ac.Mirror(robot, mode="fold", max_iterations=5000),
        ac.RandomWalk(seed=2019, max_iterations=5000),
        ac.Sweep(),
    ]
    new = ac.compare_planners(WS, planners, start=(10.0, 10.0), target=0.5, starts=2)
    assert new.names == C.PLANNERS
    for name in C.PLANNERS:
        assert new.mission_row(name) == old.mission_row(name)
        assert new.median_row(name) == old.median_row(name)
    for a, b in zip(new.random, old.random, strict=True):
        assert a.path.tobytes() == b.path.tobytes()
    assert new.targets() == old.targets()


def test_workplaces_planners_sets_and_plans_pickle_to_equal_objects(
    door: ac.MapWorkplace,
) -> None:
    ws = ac.Workplace(6.0, 6.0, 1.0)
    g = ac.Greedy(k=30, **SMALL_SET)  # type: ignore[arg-type]
    objects = [ws, door, g, ac.Nearest(min_factor=0.3), ac.Mirror(mode="fold"),
               ac.RandomWalk(seed=4), ac.Sweep(step=0.2), g.candidate_set(ws),
               g.plan(ws, target=0.6), ac.Mirror().plan(door, target=0.3)]  # fmt: skip
    for x in objects:
        y = pickle.loads(pickle.dumps(x))
        assert y == x, type(x).__name__
        assert type(y) is type(x)
    # an unpickled map plans the same bits
    again = pickle.loads(pickle.dumps(door))
    assert ac.Greedy().plan(again, target=0.5) == ac.Greedy().plan(door, target=0.5)
    plan = pickle.loads(pickle.dumps(objects[-2]))
    assert not plan.path.flags.writeable  # frozen again


# The public surface ------------------------------------------------------------------------------


def _imports(path: Path, package: str) -> set[str]:
    """Modules of ``package`` that ``path`` imports at run time (TYPE_CHECKING blocks aside)."""
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    is_init = parts[-1] == "__init__"
    here = parts[:-1] if is_init else parts[:-1]
    found: set[str] = set()

    class Visit(ast.NodeVisitor):
        def visit_If(self, node: ast.If) -> None:
            if "TYPE_CHECKING" in ast.unparse(node.test):
                for n in node.orelse:
                    self.visit(n)
                return
            self.generic_visit(node)

        def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
            if not node.level:
                return
            base = here[: len(here) - (node.level - 1)] if node.level > 1 else here
            target = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                full = f"{target}.{a.name}"
                if full in MODULES:
                    found.add(full)
                elif node.module is not None:
                    found.add(target)

    Visit().visit(ast.parse(path.read_text()))
    return found


MODULES = {
    ".".join(p.relative_to(PACKAGE.parent).with_suffix("").parts).removesuffix(".__init__"): p
    for p in PACKAGE.rglob("*.py")
}


def test_no_file_imports_a_file_that_imports_it_back() -> None:
    graph = {m: _imports(p, "arnold_ccpp") - {m} for m, p in MODULES.items()}
    cycles: list[list[str]] = []
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(m: str, stack: list[str]) -> None:
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                cycles.append([*stack[stack.index(d) :], m, d])
            elif d not in state:
                visit(d, [*stack, m])
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m, [])
    assert cycles == []


def test_a_keyed_plan_reports_the_fingerprint_and_never_the_key() -> None:
    key = bytes(range(32))
    ws = ac.Workplace(8.0, 8.0, 1.0)
    plan = ac.Greedy(candidates="greedy").plan(ws, target=0.6, key=key)
    assert plan.key_fingerprint == ac.fingerprint(key) == plan.planner["key_fingerprint"]
    assert plan.to_json_dict()["key_fingerprint"] == ac.fingerprint(key)
    assert key.hex() not in repr(plan.to_json_dict())
    assert ac.Greedy(candidates="greedy").plan(ws, target=0.6).key_fingerprint is None
