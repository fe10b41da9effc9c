"""Hostile inputs to patrols: every bad key, strategy, surprise, priority and duration is refused
with a ParameterError / LimitError naming the parameter, before any work."""

import os
import subprocess
import sys

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp.patrol import MAX_PASSES, least_pass_time
from arnold_ccpp.patrol import patrol as run_patrol

WS = ac.Workplace(6.0, 6.0, 1.0)


@pytest.fixture(scope="module")
def greedy():
    return ac.Greedy()


@pytest.mark.parametrize("key", [b"", 1.5, [1, 2], {"k": 1}, -1])
def test_bad_keys_are_refused(greedy, key):
    with pytest.raises((ac.ParameterError, TypeError), match="key"):
        run_patrol(WS, greedy, key=key, passes=1)


@pytest.mark.parametrize("strategy", ["age", "", "AGES", None, 1])
def test_bad_strategies_are_refused(greedy, strategy):
    # A value of the wrong type is a TypeError (the package's rule), a wrong string a
    # ParameterError; both name the parameter.
    with pytest.raises((ac.ParameterError, TypeError), match="strategy"):
        run_patrol(WS, greedy, key=None, passes=1, strategy=strategy)


@pytest.mark.parametrize("surprise", [-0.01, 1.01, float("nan"), float("inf"), "0.5", None])
def test_surprise_outside_the_unit_interval_is_refused(greedy, surprise):
    with pytest.raises((ac.ParameterError, TypeError), match="surprise"):
        run_patrol(WS, greedy, key=None, passes=1, surprise=surprise)


def test_surprise_and_priority_belong_to_the_ages_strategy(greedy):
    with pytest.raises(ac.ParameterError, match="strategy = 'passes'"):
        run_patrol(WS, greedy, key=None, passes=1, strategy="passes", surprise=0.5)
    with pytest.raises(ac.ParameterError, match="Greedy"):
        run_patrol(WS, ac.Sweep(), key=None, passes=1, strategy="ages")


@pytest.mark.parametrize(
    "priority, match",
    [
        (np.ones((5, 6)), r"shape \(5, 6\)"),
        (np.ones((6, 6, 1)), "shape"),
        (np.ones((6, 6), dtype=bool), "dtype bool"),
        (np.full((6, 6), -1.0), r"priority\[0, 0\] = -1"),
        (np.where(np.eye(6) > 0, np.nan, 1.0), r"priority\[0, 0\] = nan"),
        (np.where(np.eye(6)[::-1] > 0, np.inf, 1.0), r"priority\[0, 5\] = inf"),
        ([((1.0, 1.0), -2.0)], "weight"),
        ([((1.0, 1.0), float("nan"))], "weight"),
        ([((1.0, 1.0), float("inf"))], "weight"),
        ([((100.0, 1.0), 2.0)], "not in the workplace"),
        ([([(0, 0), (1, 1)], 2.0)], "polygon"),
        ([(1.0, 1.0, 2.0)], "pair"),
        (3.0, "type float"),
    ],
)
def test_bad_priorities_are_refused(greedy, priority, match):
    with pytest.raises(ac.ParameterError, match=match):
        run_patrol(WS, greedy, key=None, passes=1, priority=priority)


@pytest.mark.parametrize("duration", [0.0, -1.0, float("nan"), float("inf"), "10"])
def test_bad_durations_are_refused(greedy, duration):
    with pytest.raises((ac.ParameterError, TypeError), match="duration"):
        run_patrol(WS, greedy, key=None, duration=duration)


@pytest.mark.parametrize("strategy", ["ages", "passes"])
def test_a_duration_beyond_the_pass_limit_is_refused_before_any_work(greedy, strategy):
    calls = []

    class Counting(ac.Greedy):
        def plan(self, *a, **kw):  # pragma: no cover - must not run
            calls.append(1)
            return super().plan(*a, **kw)

    with pytest.raises(ac.LimitError, match=r"duration = 1e\+09.*10000.*pieces"):
        run_patrol(WS, greedy, key=None, duration=1e9, strategy=strategy)
    # The bound: a pass over the 36 places needs at least cell · (36 / 4 - 1) = 8 of path length.
    assert least_pass_time(WS, (3.0, 3.0), 1.0) == 8.0
    ok = MAX_PASSES * 8.0
    with pytest.raises(ac.LimitError):
        run_patrol(WS, Counting(), key=None, duration=ok * 1.01, strategy="passes")
    assert calls == []


def _refused_by_the_cli(tmp_path, out, *args):
    """``arnold-ccpp patrol --no-key --out out args``: exit 2, one line on stderr (returned),
    and nothing left in ``tmp_path`` (not even the folders ``--out`` named)."""
    r = subprocess.run(
        [sys.executable, "-m", "arnold_ccpp", "patrol", "--no-key", "--out", str(out), *args],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1
    assert os.listdir(tmp_path) == []
    return lines[0]


def test_the_cli_refuses_a_huge_duration_with_exit_2_and_one_line(tmp_path):
    line = _refused_by_the_cli(tmp_path, tmp_path / "p" / "q", "--duration", "1e9")
    assert "duration" in line and "pieces" in line


def test_pieces_with_first_pass_continue_one_patrol(greedy):
    key = b"k" * 32
    whole = run_patrol(WS, greedy, (3.0, 3.0), key=key, passes=2, strategy="passes")
    a = run_patrol(WS, greedy, (3.0, 3.0), key=key, passes=1, strategy="passes")
    end = tuple(a.path[-1])
    b = run_patrol(WS, greedy, end, key=key, passes=1, strategy="passes", first_pass=1)
    assert np.array_equal(np.vstack([a.path, b.path[1:]]), whole.path)


@pytest.mark.parametrize("strategy", ["ages", "passes"])
def test_passes_that_cannot_fit_max_points_are_refused_before_any_work(strategy):
    calls = []

    class Counting(ac.Greedy):
        def plan(self, *a, **kw):  # pragma: no cover - must not run
            calls.append(1)
            return super().plan(*a, **kw)

        def candidate_set(self, *a, **kw):  # pragma: no cover - must not run
            calls.append(1)
            return super().candidate_set(*a, **kw)

    # Every pass adds at least one point: passes + 1 points cannot fit 100.
    with pytest.raises(
        ac.LimitError, match=r"passes = 100\b.*max_points = 100\b.*pieces.*passes = 99"
    ):
        run_patrol(WS, Counting(), key=None, passes=100, strategy=strategy, max_points=100)
    assert calls == []
    # The planner's own max_points is the patrol's limit unless max_points= is given.
    with pytest.raises(ac.LimitError, match=r"max_points = 50\b"):
        run_patrol(WS, Counting(max_points=50), key=None, passes=60, strategy=strategy)
    assert calls == []


@pytest.mark.parametrize("strategy", ["ages", "passes"])
@pytest.mark.parametrize("span", [{"passes": 40}, {"duration": 2000.0}])
def test_a_patrol_over_max_points_is_refused_while_planning_with_nothing_returned(strategy, span):
    # A few passes fit 3,000 points on this room; 40 passes (or 2,000 time units, about 70
    # passes) do not: refused once the passes to come cannot fit, long before all are planned.
    seen = []
    what = "passes = 40" if "passes" in span else "duration = 2000"
    with pytest.raises(ac.LimitError, match=rf"{what}: .*max_points = 3000 .*pieces of at most"):
        run_patrol(WS, ac.Greedy(), key=b"k" * 32, strategy=strategy, max_points=3000,
                   progress=lambda d, t: seen.append(d), **span)  # fmt: skip
    # Refused early: after at most a few passes (or a small part of the duration).
    assert max(seen, default=0) <= (5 if "passes" in span else 250)


@pytest.mark.parametrize("strategy", ["ages", "passes"])
def test_the_running_check_stops_before_a_pass_takes_the_path_over_the_limit(strategy):
    # 1,200 points hold less than one complete pass on the 20 x 20 rectangle: the stretch or
    # pass that would go over is refused before it joins the path.
    ws = ac.Workplace(20.0, 20.0, 1.0)
    with pytest.raises(ac.LimitError, match=r"more than 1200 points.*refused after 0 pass"):
        run_patrol(ws, ac.Greedy(), key=None, passes=2, strategy=strategy, max_points=1200)


@pytest.mark.parametrize("strategy", ["ages", "passes"])
def test_a_patrol_within_max_points_is_unchanged_by_the_limit(strategy):
    a = run_patrol(WS, ac.Greedy(), key=b"k" * 32, passes=3, strategy=strategy)
    b = run_patrol(WS, ac.Greedy(), key=b"k" * 32, passes=3, strategy=strategy,
                   max_points=len(a.path))  # fmt: skip
    assert np.array_equal(a.path, b.path)
    with pytest.raises(ac.LimitError, match="max_points"):
        run_patrol(WS, ac.Greedy(), key=b"k" * 32, passes=3, strategy=strategy,
                   max_points=len(a.path) - 1)  # fmt: skip


@pytest.mark.parametrize("max_points", [1, 0, -5])
def test_bad_max_points_are_refused(greedy, max_points):
    with pytest.raises(ac.ParameterError, match="max_points"):
        run_patrol(WS, greedy, key=None, passes=1, max_points=max_points)


@pytest.mark.parametrize(
    "args",
    [["--passes", "5000", "--max-points", "1000"], ["--duration", "500", "--max-points", "1500"]],
)
def test_the_cli_refuses_a_patrol_over_max_points_with_exit_2_and_one_line(tmp_path, args):
    line = _refused_by_the_cli(tmp_path, tmp_path / "p", "--width", "6", "--height", "6",
                               "--quiet", *args)  # fmt: skip
    assert "max_points" in line and "pieces" in line
