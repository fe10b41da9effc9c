"""The Python contract: names, defaults, shapes, dtypes, frozen results and exceptions."""

import dataclasses
import importlib
import inspect
import pkgutil
import threading
from pathlib import Path

import numpy as np
import pytest

import arnold_ccpp as ac


def test_public_names():
    for name in ac.__all__:
        assert hasattr(ac, name), name
    assert ac.__version__ == "0.1.0"


def test_robot_defaults_are_the_papers():
    r = ac.ChaoticRobot()
    assert r.system == ac.Arnold(a=1.0, b=0.5, c=0.5)
    assert (r.heading, r.speed, r.step, r.integrator, r.arnold_state) == (
        "z",
        1.0,
        0.1,
        "heun",
        "start",
    )


def test_trajectory_shape_dtype_and_start():
    r = ac.ChaoticRobot()
    t = r.trajectory(start=(1.0, 1.0), n=800)
    assert t.shape == (801, 2) and t.dtype == np.float64 and t.flags.c_contiguous
    assert tuple(t[0]) == (1.0, 1.0)
    s = r.states(start=(1.0, 1.0), n=800)
    assert s.shape == (801, 5) and s.dtype == np.float64
    assert tuple(s[0]) == (1.0, 1.0, 0.0, 1.0, 1.0)  # arnold_state="start"
    assert tuple(ac.ChaoticRobot(arnold_state="fixed").states((1.0, 1.0), 1)[0]) == (
        4.0,
        3.5,
        0.0,
        1.0,
        1.0,
    )


def test_speed_is_the_step_length():
    r = ac.ChaoticRobot(speed=2.0, step=0.05, integrator="euler")
    steps = np.diff(r.trajectory((5.0, 5.0), 100), axis=0)
    np.testing.assert_allclose(np.hypot(*steps.T), 0.1, rtol=1e-12)


def test_workplace_api():
    ws = ac.Workplace(width=20.0, height=20.0, cell=1.0)
    assert ws.shape == (20, 20) and ws.n_cells == 400
    path = ac.ChaoticRobot().trajectory((1.0, 1.0), 800)
    m = ws.compress(path)
    assert m.shape == path.shape and m.dtype == np.float64
    assert m[:, 0].min() == 0.0 and m[:, 0].max() == 20.0
    assert m[:, 1].min() == 0.0 and m[:, 1].max() == 20.0
    cov = ws.coverage(m)
    assert isinstance(cov, float) and 0.0 < cov <= 1.0
    curve = ws.coverage_curve(m)
    assert curve.shape == (801,) and curve[-1] == cov and curve[0] == 1 / 400
    counts = ws.visit_counts(m)
    assert counts.shape == (20, 20) and counts.dtype == np.uint32 and counts.sum() == 801
    c = ws.contract(m, onto=(11.0, 11.0))
    assert c.shape == m.shape and tuple(c[0]) == (11.0, 11.0)


def test_partial_cells_and_far_edge():
    ws = ac.Workplace(2.5, 1.0, 1.0)
    assert ws.shape == (1, 3)
    counts = ws.visit_counts(
        np.array([[2.5, 1.0], [0.0, 0.0], [2.2, 0.5], [-0.1, 0.5], [2.6, 0.5]])
    )
    assert counts.tolist() == [[1, 0, 2]]


def test_inputs_are_coerced():
    ws = ac.Workplace()
    pts = np.array([[1, 1], [5, 5]], dtype=np.int32)
    assert ws.coverage(pts) == 2 / 400
    fortran = np.asfortranarray(np.array([[1.5, 1.5], [2.5, 3.5], [9.0, 9.0]]))
    strided = np.array([[1.5, 1.5, 0], [2.5, 3.5, 0], [9.0, 9.0, 0]])[:, :2]
    assert ws.coverage(fortran) == ws.coverage(strided) == 3 / 400
    assert ws.coverage([[1.0, 2.0]]) == 1 / 400


def test_results_are_frozen(paper_plan):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_plan.coverage = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        paper_plan.path[0, 0] = 3.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        ac.ChaoticRobot().speed = 3.0  # type: ignore[misc]


BAD_VALUES = [
    (lambda: ac.ChaoticRobot(speed=0.0), "speed"),
    (lambda: ac.ChaoticRobot(speed=-1.0), "speed"),
    (lambda: ac.ChaoticRobot(step=float("nan")), "step"),
    (lambda: ac.ChaoticRobot(heading="w"), "heading"),
    (lambda: ac.ChaoticRobot(integrator="rk45"), "integrator"),
    (lambda: ac.ChaoticRobot(mode="turbo"), "mode"),
    (lambda: ac.ChaoticRobot(arnold_state="random"), "arnold_state"),
    (lambda: ac.ChaoticRobot(arnold_state=(1.0, 2.0)), "arnold_state"),
    (lambda: ac.ChaoticRobot(arnold_state=(1.0, 2.0, float("inf"))), "arnold_state"),
    (lambda: ac.Arnold(a=float("inf")), "a"),
    (lambda: ac.Workplace(0.0, 20.0), "width"),
    (lambda: ac.Workplace(20.0, -1.0), "height"),
    (lambda: ac.Workplace(20.0, 20.0, 0.0), "cell"),
    (lambda: ac.ChaoticRobot().trajectory((1.0, 1.0), 0), "n"),
    (lambda: ac.ChaoticRobot().trajectory((float("nan"), 1.0), 5), "start"),
    (lambda: ac.Workplace().coverage(np.zeros((0, 2))), "path"),
    (lambda: ac.Workplace().coverage(np.zeros((3, 3))), "path"),
    (lambda: ac.Workplace().coverage(np.array([[0.0, np.nan]])), "path"),
    (lambda: ac.Workplace().contract(np.array([[1.0, 1.0]]), (21.0, 1.0)), "onto"),
    (lambda: ac.Workplace().contract(np.array([[1.0, 1.0], [30.0, 1.0]]), (2.0, 1.0)), "path"),
    (
        lambda: ac.build_candidates(ac.Workplace(), ac.ChaoticRobot(), [[0.0, 0.0]], [800], 1.5),
        "threshold",
    ),
    (
        lambda: ac.build_candidates(ac.Workplace(), ac.ChaoticRobot(), [[0.0, 0.0]], [900, 800]),
        "horizons",
    ),
    (lambda: ac.build_candidates(ac.Workplace(), ac.ChaoticRobot(), [[0.0, 0.0]], []), "horizons"),
    (lambda: ac.mirror_mapping(ac.Workplace(), ac.ChaoticRobot(), (25.0, 1.0), 10), "start"),
    (
        lambda: ac.mirror_mapping(
            ac.Workplace(), ac.ChaoticRobot(), (5.0, 5.0), 10, mirror_mode="bounce"
        ),
        "mode",
    ),
    (lambda: ac.lyapunov_exponents(state=(1.0, 2.0)), "state"),
    (lambda: ac.Workplace().coverage([[1.0, 1.0]], method="area"), "method"),
    (lambda: ac.Workplace().coverage([[1.0, 1.0]], method="footprint"), "radius"),
    (lambda: ac.Workplace().coverage([[1.0, 1.0]], method="footprint", radius=-1.0), "radius"),
    (lambda: ac.Workplace().coverage_curve([[1.0, 1.0]], radius=1.0), "radius"),
    (lambda: ac.lyapunov_exponents(time=-1.0), "time"),
]


@pytest.mark.parametrize(("call", "name"), BAD_VALUES)
def test_bad_values_raise_parameter_error_naming_the_parameter(call, name):
    with pytest.raises(ac.ParameterError) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert name in str(info.value)


BAD_TYPES = [
    lambda: ac.ChaoticRobot(speed="fast"),
    lambda: ac.ChaoticRobot(heading=3),
    lambda: ac.ChaoticRobot().trajectory((1.0, 1.0), 2.5),
    lambda: ac.ChaoticRobot().trajectory((1.0, 1.0), True),
    lambda: ac.ChaoticRobot().trajectory("ab", 3),
    lambda: ac.Workplace().coverage(np.array([["a", "b"]])),
    lambda: ac.Workplace().coverage(np.array([[1 + 2j, 0]])),
    lambda: ac.build_candidates("robot", ac.Workplace()),
    lambda: ac.plan_coverage(ac.Workplace(), ac.ChaoticRobot(), candidates=[1, 2]),
]


@pytest.mark.parametrize("call", BAD_TYPES)
def test_bad_types_raise_type_error(call):
    with pytest.raises(TypeError):
        call()


def test_limits_are_checked_before_allocating():
    with pytest.raises(ac.LimitError, match="limit"):
        ac.ChaoticRobot().trajectory((1.0, 1.0), 10**12)
    with pytest.raises(ac.LimitError):
        ac.start_grid(0.0, 10.0, 1e-4)
    with pytest.raises(ac.LimitError):
        ac.Workplace(1e6, 1e6, 1e-3)
    # the limit can be raised explicitly
    assert ac.ChaoticRobot().trajectory((1.0, 1.0), 20, max_points=21).shape == (21, 2)
    with pytest.raises(ac.LimitError):
        ac.ChaoticRobot().trajectory((1.0, 1.0), 20, max_points=20)


def test_empty_candidate_set_is_a_clear_error():
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    empty = ac.build_candidates(ws, robot, [[0.0, 0.0]], [800], threshold=1.0)
    assert len(empty) == 0
    with pytest.raises(ac.EmptyCandidatesError, match="empty"):
        ac.plan_coverage(ws, robot, (10.0, 10.0), 0.9, empty)


def test_candidates_must_match_the_robot():
    ws = ac.Workplace()
    cands = ac.build_candidates(ws, ac.ChaoticRobot(), [[1.0, 1.0]], [800])
    with pytest.raises(ac.ParameterError, match="different robot"):
        ac.plan_coverage(ws, ac.ChaoticRobot(heading="x"), (10.0, 10.0), 0.9, cands)


def test_candidate_search_is_independent_of_thread_count():
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    starts = ac.start_grid(0.0, 10.0, 0.5)
    one = ac.build_candidates(ws, robot, starts, threads=1)
    two = ac.build_candidates(ws, robot, starts, threads=2)
    for field in ("starts", "horizons", "mapped_starts", "mapped_ends", "coverage"):
        assert np.array_equal(getattr(one, field), getattr(two, field)), field


def test_candidate_set_layout():
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    few = ac.build_candidates(
        ws,
        robot,
        starts=np.array([[0.0, 0.0], [2.5, 5.0]]),
        horizons=range(800, 2000, 100),
        threshold=0.40,
    )
    assert len(few) % 12 == 0 and len(few) > 0
    assert few.starts.shape == (len(few), 2) and few.mapped_starts.shape == (len(few), 2)
    assert few.horizons.shape == (len(few),) and few.coverage.shape == (len(few),)
    assert few.horizons[:12].tolist() == list(range(800, 2000, 100))
    assert few.coverage[0] >= 0.40
    # exactly the starts whose own n = 800 mapped coverage reaches 40 % are kept, in order
    kept = [
        s for s in [(0.0, 0.0), (2.5, 5.0)]
        if ws.coverage(ws.compress(robot.trajectory(s, 800))) >= 0.40
    ]  # fmt: skip
    assert [tuple(x) for x in few.starts[::12]] == kept


def test_progress_callback_reports_completion():
    calls = []
    ac.build_candidates(
        ac.Workplace(),
        ac.ChaoticRobot(),
        ac.start_grid(0, 10, 1.0),
        progress=lambda d, t: calls.append((d, t)),
    )
    assert calls and calls[-1] == (121, 121)


def test_long_calls_release_the_gil():
    """A Python thread keeps running while a search runs in another thread."""
    robot, ws = ac.ChaoticRobot(), ac.Workplace()
    ticks = []
    done = threading.Event()

    def search():
        ac.build_candidates(ws, robot, ac.start_grid(0, 10, 0.25), threads=1)
        done.set()

    t = threading.Thread(target=search)
    t.start()
    while not done.is_set():
        ticks.append(1)
        done.wait(0.001)
    t.join()
    assert len(ticks) > 5


def test_lyapunov_exponents():
    ex = ac.lyapunov_exponents(ac.Arnold(), state=(4.0, 3.5, 0.0))
    assert ex.shape == (3,) and ex[0] >= ex[1] >= ex[2]
    assert 0.05 < ex[0] < 0.13  # +0.0955 measured; finite-time estimates vary
    assert abs(ex.sum()) < 0.01  # the ABC flow preserves volume


def test_sensitivity_grows_from_a_chaotic_start():
    d = ac.sensitivity(ac.ChaoticRobot(), (4.0, 3.5), (0.01, 0.01), 3000)
    assert d.shape == (3001,)
    assert d[0] == pytest.approx(np.hypot(0.01, 0.01))
    assert d[-500:].mean() > 100 * d[0]


def test_the_papers_sensitivity_start_is_in_a_regular_island():
    """Measured: with arnold_state="start", (1, 1) seeds (1, 1, 0), which lies on a regular
    (KAM) region of the ABC flow: its largest exponent is ~0, unlike (4, 3.5, 0)."""
    assert abs(ac.lyapunov_exponents(state=(1.0, 1.0, 0.0))[0]) < 0.01
    d = ac.sensitivity(ac.ChaoticRobot(), (1.0, 1.0), (0.01, 0.01), 3000)
    assert d.max() < 2.0


def test_coverage_vs_iterations():
    r, ws = ac.ChaoticRobot(), ac.Workplace()
    out = ac.coverage_vs_iterations(ws, r, (10.0, 10.0), [100, 800, 3000])
    assert out["n"].tolist() == [100, 800, 3000]
    full = r.trajectory((10.0, 10.0), 800)
    assert out["coverage"][1] == ws.coverage(ws.compress(full))


def test_versions_agree():
    import pathlib
    import re
    import tomllib

    root = pathlib.Path(__file__).resolve().parents[1]
    py = tomllib.loads((root / "pyproject.toml").read_text())["project"]["version"]
    cargo = tomllib.loads((root / "Cargo.toml").read_text())["workspace"]["package"]["version"]
    assert py == cargo == ac.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", py)


# Layout: every public module keeps the parameter rule, and no source file outgrows a room ---------

ROOT = Path(__file__).resolve().parent.parent
#: Most lines a source file may have: past it, split it by idea.
MAX_LINES = 800


def _public_modules():
    """Every module of the package whose dotted name has no part starting with ``_``."""
    out = [ac]
    for info in pkgutil.walk_packages(ac.__path__, "arnold_ccpp."):
        if any(part.startswith("_") for part in info.name.split(".")[1:]):
            continue
        if info.name.startswith("arnold_ccpp.reproduce.") or info.name == "arnold_ccpp.__main__":
            continue  # scripts of the reproduction (they run on import)
        out.append(importlib.import_module(info.name))
    return out


def _callables_of(module):
    """The public functions and classes a module defines (not re-exports), and the public
    methods of those classes."""
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isclass(obj):
            yield name, obj
            for m, f in vars(obj).items():
                if not m.startswith("_") and callable(f):
                    yield f"{name}.{m}", f
        elif inspect.isfunction(obj):
            yield name, obj


def _count(f) -> int:
    try:
        sig = inspect.signature(f)
    except (TypeError, ValueError):
        return 0
    return len([p for p in sig.parameters.values() if p.name not in ("self", "cls")
                and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)])  # fmt: skip


def test_no_public_function_of_any_public_module_takes_more_than_ten_parameters():
    mods = _public_modules()
    assert {"arnold_ccpp.drive", "arnold_ccpp.maps.build", "arnold_ccpp.study.study"} <= {
        m.__name__ for m in mods
    }
    too_many = [
        (f"{m.__name__}.{name}", _count(f))
        for m in mods
        for name, f in _callables_of(m)
        if _count(f) > 10 and not dataclasses.is_dataclass(f)
    ]
    from arnold_ccpp import _arnold  # the binding's functions too

    too_many += [
        (f"_arnold.{name}", _count(f))
        for name in dir(_arnold)
        if not name.startswith("_")
        and callable(f := getattr(_arnold, name))
        and not inspect.isclass(f)
        and _count(f) > 10
    ]
    assert too_many == []


def _sources():
    for top in ("python", "src", "crates"):
        for p in sorted((ROOT / top).rglob("*")):
            if p.suffix in (".py", ".rs") and "target" not in p.parts and p.is_file():
                yield p


@pytest.mark.skipif(
    not (ROOT / "python" / "arnold_ccpp").is_dir(),
    reason="the source tree is not here (the suite runs against an installed wheel)",
)
def test_no_source_file_is_longer_than_the_rule():
    files = list(_sources())
    assert any(p.name == "drive.py" for p in files)  # the walk finds the package
    long = [(str(p.relative_to(ROOT)), n) for p in files
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES]  # fmt: skip
    assert long == []


def test_drive_options_are_objects_and_the_old_keywords_still_work():
    from arnold_ccpp import drive as dr

    path = np.array([[0.5, 0.5], [2.0, 0.5], [2.0, 2.0]])
    new = dr.trajectory(path, profile=dr.Profile(tolerance=0.02, dt=0.1),
                        limits=dr.Limits(headroom=0.2))  # fmt: skip
    with pytest.warns(DeprecationWarning) as got:
        old = dr.trajectory(path, tolerance=0.02, dt=0.1, headroom=0.2)
    assert sorted(str(w.message) for w in got) == [
        "trajectory(headroom=...) is deprecated; use limits=Limits(headroom=...)",
        "trajectory(tolerance=..., dt=...) is deprecated; use profile=Profile(tolerance=..., dt=...)",
    ]
    assert all(w.filename == __file__ for w in got)  # points at the caller's line
    assert np.array_equal(new.samples, old.samples) and new.parameters == old.parameters
    ctl = dr.Controller(noise=0.01, seed=3)
    with pytest.warns(DeprecationWarning, match=r"controller=Controller\(noise=..., seed=...\)"):
        old_tk = dr.track(new, noise=0.01, seed=3)
    assert np.array_equal(dr.track(new, controller=ctl).samples, old_tk.samples)
    with pytest.raises(TypeError, match="not both"):
        dr.trajectory(path, profile=dr.Profile(), tolerance=0.1)
    with pytest.raises(TypeError, match="unexpected keyword"):
        dr.trajectory(path, tolerence=0.1)
    with pytest.raises(ac.ParameterError, match="headroom"):
        dr.Limits(headroom=1.0)
    with pytest.raises(ac.ParameterError, match=r"gains\[1\]"):
        dr.Controller(gains=(1.0, -1.0, 1.0))
