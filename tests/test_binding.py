"""The typed binding from outside: hand-made candidate sets, huge greedy ``k``, results that
cannot be edited at any depth, one message per rule, and the unified ``(ws, robot)`` order with
the deprecated names that still work."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import _arnold

WS = ac.Workplace(20.0, 20.0, 1.0)
ROBOT = ac.ChaoticRobot()
SMALL = ac.build_candidates(WS, ROBOT, ac.start_grid(0, 10, 2.5), (100, 200), 0.0)


def _with(**changes: object) -> ac.CandidateSet:
    """``SMALL`` with some record arrays replaced (validated again, like any hand-made set)."""
    return dataclasses.replace(SMALL, **changes)  # type: ignore[arg-type]


# --- a hand-made CandidateSet is validated by the core -------------------------------------------


@pytest.mark.parametrize(
    ("horizon", "error", "words"),
    [
        (10**13, ac.LimitError, ["horizons", "100000000"]),
        (-5, ac.ParameterError, ["horizons", "-5", ">= 1"]),
        (0, ac.ParameterError, ["horizons", ">= 1"]),
    ],
)
def test_hand_made_horizons_are_checked(horizon: int, error: type, words: list[str]) -> None:
    h = SMALL.horizons.copy()
    h[3] = horizon
    with pytest.raises(error) as info:
        _with(horizons=h)
    for w in words:
        assert w in str(info.value)
    assert "record 3" in str(info.value) or error is ac.LimitError


@pytest.mark.parametrize(
    ("field", "bad"),
    [
        ("starts", np.nan),
        ("starts", np.inf),
        ("mapped_starts", -1e-9),
        ("mapped_starts", np.nan),
        ("mapped_ends", 20.000001),
        ("mapped_ends", 1e308),
        ("coverage", 1.5),
        ("coverage", -0.0 - 1e-300),
        ("coverage", np.nan),
    ],
)
def test_hand_made_values_are_checked(field: str, bad: float) -> None:
    arr = np.array(getattr(SMALL, field), dtype=np.float64)
    arr.reshape(-1)[-1] = bad
    with pytest.raises(ac.ParameterError, match=field):
        _with(**{field: arr})


def test_hand_made_shapes_and_types() -> None:
    with pytest.raises(ac.ParameterError, match="one per record"):
        _with(coverage=SMALL.coverage[:-1])
    with pytest.raises(ac.ParameterError, match="one per record"):
        _with(horizons=SMALL.horizons[:-1])
    with pytest.raises(TypeError, match="integers"):
        _with(horizons=SMALL.horizons.astype(np.float64))
    with pytest.raises(TypeError, match="shape"):
        _with(starts=SMALL.starts.ravel())
    with pytest.raises(TypeError):
        _with(coverage="0.5")
    with pytest.raises(ac.ParameterError, match="headings"):
        _with(headings=np.array(["zz"] * len(SMALL)))
    with pytest.raises(TypeError):
        _with(robot="robot")


def test_a_valid_hand_made_set_plans_like_the_built_one() -> None:
    # Copies of the arrays (writable, other dtypes) give the same records and the same plan.
    same = _with(
        starts=np.array(SMALL.starts, dtype=np.float32).astype(np.float64),
        horizons=SMALL.horizons.astype(np.int32),
    )
    assert same.records.headings == SMALL.records.headings
    a = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=20)
    b = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, same, selection="greedy", k=20)
    np.testing.assert_array_equal(a.path, b.path)


def test_editing_a_copy_of_the_records_cannot_change_a_plan() -> None:
    before = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=20)
    for name in ("starts", "horizons", "mapped_starts", "mapped_ends", "coverage", "headings"):
        arr = getattr(SMALL, name)
        assert not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[0] = arr[1]
    # Even a caller who forces an array writable only edits a copy: the plan reads the records.
    forced = np.array(SMALL.starts)
    forced[:] = 0.0
    after = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=20)
    np.testing.assert_array_equal(before.path, after.path)


def test_a_plan_whose_longest_candidate_exceeds_max_points_is_refused_before_work() -> None:
    with pytest.raises(ac.LimitError, match="longest candidate"):
        ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, max_iterations=10, max_points=100)


# --- the greedy k is bounded by the set, never by an allocation ---------------------------------


@pytest.mark.parametrize("k", [10**12, 2**62, 2**63 - 1])
def test_a_huge_k_evaluates_every_candidate(k: int) -> None:
    every = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=len(SMALL))
    huge = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=k)
    np.testing.assert_array_equal(every.path, huge.path)
    assert huge.parameters["greedy"]["k"] == k


@pytest.mark.parametrize(("k", "error"), [(2**64, ac.LimitError), (-1, ac.ParameterError)])
def test_k_outside_the_range_is_one_clear_error(k: int, error: type) -> None:
    with pytest.raises(error, match="k"):
        ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=k)


# --- one message per rule: the core's ------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: ac.ChaoticRobot(speed=-1.0), "invalid speed = -1: expected a finite number > 0"),
        (lambda: ac.ChaoticRobot(heading="w"), 'invalid heading = "w"'),
        (lambda: ac.ChaoticRobot(mode="turbo"), "mode"),
        (lambda: WS.coverage([[1.0, 1.0]], method="area"), 'invalid method = "area"'),
        (lambda: WS.coverage([[1.0, 1.0]], method="footprint"), "radius = None"),
        (lambda: WS.coverage([[1.0, 1.0]], radius=1.0), "None unless method"),
        (
            lambda: ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, max_sections=-3),
            "invalid max_sections = -3: expected an integer >= 1",
        ),
        (
            lambda: ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=0),
            "invalid k = 0: expected an integer >= 1",
        ),
        (lambda: ac.build_candidates(WS, ROBOT, horizons=[5, 3]), "strictly increasing"),
        (lambda: ac.build_candidates(WS, ROBOT, horizons=[-5]), "invalid horizons = [-5]"),
    ],
)
def test_the_core_message_reaches_the_user(call, message: str) -> None:
    with pytest.raises(ac.ParameterError) as info:
        call()
    assert message in str(info.value)


def test_defaults_come_from_the_core() -> None:
    import inspect

    sig = inspect.signature(ac.plan_coverage).parameters
    core, greedy = _arnold.PlanOptions(), _arnold.GreedyOptions()
    g, n = ac.Greedy(), ac.Nearest()
    assert g.k == greedy.k == 400
    assert g.min_section == greedy.min_section and g.margin == greedy.margin
    assert n.min_factor == core.min_factor and n.avoid_walls == core.avoid_walls
    assert sig["target"].default == core.target == 0.90
    # the guards are sized from the workplace; on the paper's they are the core's defaults
    assert g.max_sections is None and g.max_iterations is None
    assert ac.defaults.max_sections_for(ac.Workplace()) == core.max_sections
    assert ac.defaults.max_iterations_for(ac.Workplace()) == core.max_iterations
    assert g.max_points == n.max_points == core.max_points


def test_the_python_helpers_are_the_core_rules() -> None:
    from arnold_ccpp import metrics as M

    pts = np.array([[0.0, 0.0], [19.999, 0.5], [20.0, 20.0], [7.3, 11.9], [-1.0, 3.0]])
    idx = WS.cell_indices(pts)
    np.testing.assert_array_equal(idx, [0, 19, 399, 11 * 20 + 7, -1])
    for st, start, want in [
        ("start", (1.5, 2.5), (1.5, 2.5, 0.0)),
        ("fixed", (1.5, 2.5), (4.0, 3.5, 0.0)),
        ((0.1, 0.2, 0.3), (1.5, 2.5), (0.1, 0.2, 0.3)),
    ]:
        robot = ac.ChaoticRobot(arnold_state=st)  # type: ignore[arg-type]
        assert M.flow_state(robot, start) == want
        assert tuple(robot.states(start, 1)[0, :3]) == want


# --- every result is immutable at every depth ---------------------------------------------------


def _assert_frozen_mapping(m: object) -> None:
    assert isinstance(m, dict)
    with pytest.raises(TypeError):
        m["new"] = 1  # type: ignore[index]
    with pytest.raises(TypeError):
        m.update(x=1)  # type: ignore[attr-defined]
    for value in m.values():
        if isinstance(value, dict):
            _assert_frozen_mapping(value)
        assert not isinstance(value, list)


def test_plan_is_immutable_all_the_way_down() -> None:
    p = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=20)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.coverage = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        p.path[0, 0] = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.sections[0].n = 1  # type: ignore[misc]
    _assert_frozen_mapping(p.parameters)
    with pytest.raises(TypeError):
        p.parameters["robot"]["speed"] = 2.0
    # The report is a fresh, editable copy: editing it leaves the plan as it was.
    report = p.to_json_dict()
    report["parameters"]["robot"]["speed"] = 2.0
    report["parameters"]["start"].append(0)
    report["sections"][0]["n"] = -1
    assert p.parameters["robot"]["speed"] == 1.0
    assert p.parameters["start"] == (10.0, 10.0)
    assert p.to_json_dict()["sections"][0]["n"] == p.sections[0].n
    json.dumps(p.to_json_dict())
    json.dumps(p.parameters)


def test_mirror_run_contraction_and_curve_are_immutable() -> None:
    run = ac.mirror_mapping(WS, ROBOT, (10, 10), 200, "fold")
    for arr in (run.path, run.reflection_steps, run.reflection_points):
        assert not arr.flags.writeable
    _assert_frozen_mapping(run.parameters)
    report = run.to_json_dict()
    report["parameters"]["n"] = 0
    assert run.parameters["n"] == 200
    c = WS.contraction(WS.compress(ROBOT.trajectory((1, 1), 50)), (5.0, 5.0))
    with pytest.raises(ValueError):
        c.path[0, 0] = 1.0
    curve = ac.coverage_vs_iterations(WS, ROBOT, (1.0, 1.0), [10, 20])
    with pytest.raises(dataclasses.FrozenInstanceError):
        curve.n = np.zeros(2)  # type: ignore[misc]
    for arr in (curve.n, curve.coverage):
        with pytest.raises(ValueError):
            arr[0] = 0
    np.testing.assert_array_equal(curve["coverage"], curve.coverage)
    m = ac.measure(WS, run.path)
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.coverage = 0.0  # type: ignore[misc]
    for arr in (m.curve_coverage, m.curve_length):
        with pytest.raises(ValueError):
            arr[0] = 0.0


# --- one argument order, renamed parameters, deprecated aliases ---------------------------------


def test_the_former_argument_order_still_works() -> None:
    starts = ac.start_grid(0, 10, 5.0)
    new = ac.build_candidates(WS, ROBOT, starts, (100,), 0.0)
    old = ac.build_candidates(WS, ROBOT, starts, (100,), 0.0)  # type: ignore[arg-type]
    np.testing.assert_array_equal(new.mapped_ends, old.mapped_ends)
    kw = ac.build_candidates(robot=ROBOT, ws=WS, starts=starts, horizons=(100,), threshold=0.0)
    np.testing.assert_array_equal(new.coverage, kw.coverage)
    g_new = ac.greedy_candidates(WS, ROBOT, starts, horizons=(100,))
    g_old = ac.greedy_candidates(WS, ROBOT, starts, horizons=(100,))  # type: ignore[arg-type]
    np.testing.assert_array_equal(g_new.coverage, g_old.coverage)
    a = ac.coverage_vs_iterations(WS, ROBOT, (1.0, 1.0), [10, 20])
    b = ac.coverage_vs_iterations(WS, ROBOT, (1.0, 1.0), [10, 20])  # type: ignore[arg-type]
    np.testing.assert_array_equal(a.coverage, b.coverage)
    with pytest.raises(TypeError, match="ws must be"):
        ac.build_candidates(ROBOT, ROBOT)  # type: ignore[arg-type]


def test_renamed_names_and_their_deprecated_aliases() -> None:
    with pytest.warns(DeprecationWarning, match="spacing"):
        old_grid = ac.start_grid(0, 1, step=0.5)
    np.testing.assert_array_equal(ac.start_grid(0, 1, spacing=0.5), old_grid)
    a = ac.mirror_mapping(WS, ROBOT, (10, 10), 300, mirror_mode="fold")
    with pytest.warns(DeprecationWarning, match="mirror_mode"):
        b = ac.mirror_mapping(WS, ROBOT, (10, 10), 300, mode="fold")
    np.testing.assert_array_equal(a.path, b.path)
    with pytest.warns(DeprecationWarning, match="mirror_mode"):
        assert a.mirror_mode == a.mode == "fold" and a.to_json_dict()["mirror_mode"] == "fold"
    with pytest.raises(TypeError):
        ac.mirror_mapping(WS, ROBOT, (10, 10), 300, mirror_mode="fold", mode="fold")
    path = WS.compress(ROBOT.trajectory((1, 1), 50))
    c = WS.contraction(path, onto=(5.0, 6.0))
    with pytest.warns(DeprecationWarning, match="onto"):
        np.testing.assert_array_equal(c.path, WS.contract(path, target=(5.0, 6.0)))
    with pytest.warns(DeprecationWarning, match="onto"):
        assert c.onto == c.target == (5.0, 6.0)
    p = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL, selection="greedy", k=20)
    s = p.sections[0]
    with pytest.warns(DeprecationWarning, match="Section"):
        assert (s.start, s.target, s.coverage) == (s.raw_start, s.onto, s.coverage_after)
    with pytest.warns(DeprecationWarning, match="path_length"):
        assert p.length == p.path_length
    # Field names are the JSON keys.
    report = p.to_json_dict()
    assert report["path_length"] == p.path_length
    assert set(report["sections"][0]) == {f.name for f in dataclasses.fields(ac.Section)}
    for f in dataclasses.fields(ac.Section):
        got = report["sections"][0][f.name]
        want = getattr(s, f.name)
        assert got == (list(want) if isinstance(want, tuple) else want)


def test_compare_is_exported_and_cancelled_error_is_gone() -> None:
    import arnold_ccpp.compare as module

    # Exported under a name that does not shadow the module arnold_ccpp.compare.
    assert ac.compare_planners is module.compare_planners
    assert "compare_planners" in ac.__all__ and "Comparison" in ac.__all__
    assert ac.compare is module
    assert not hasattr(ac, "CancelledError")


def test_results_and_candidate_sets_pickle() -> None:
    # multiprocessing sends them to workers: the native records are rebuilt and revalidated.
    import pickle

    back = pickle.loads(pickle.dumps(SMALL))
    assert back.records is not SMALL.records
    assert back.records.headings == SMALL.records.headings
    np.testing.assert_array_equal(back.mapped_ends, SMALL.mapped_ends)
    a = ac.plan_coverage(WS, ROBOT, (10, 10), 0.5, SMALL)
    b = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(a.path, b.path)
    assert b.parameters == a.parameters
    with pytest.raises(TypeError):
        b.parameters["target"] = 0.0  # type: ignore[index]
    c = ac.plan_coverage(WS, pickle.loads(pickle.dumps(ROBOT)), (10, 10), 0.5, back)
    np.testing.assert_array_equal(a.path, c.path)
