"""Hostile inputs to patrols: every bad key, strategy, surprise, priority and duration is refused
with a ParameterError / LimitError naming the parameter, before any work."""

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


def test_the_cli_refuses_a_huge_duration_with_exit_2_and_one_line(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "arnold_ccpp", "patrol", "--duration", "1e9", "--no-key",
         "--out", str(tmp_path / "p")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "duration" in lines[0] and "pieces" in lines[0]


def test_pieces_with_first_pass_continue_one_patrol(greedy):
    key = b"k" * 32
    whole = run_patrol(WS, greedy, (3.0, 3.0), key=key, passes=2, strategy="passes")
    a = run_patrol(WS, greedy, (3.0, 3.0), key=key, passes=1, strategy="passes")
    end = tuple(a.path[-1])
    b = run_patrol(WS, greedy, end, key=key, passes=1, strategy="passes", first_pass=1)
    assert np.array_equal(np.vstack([a.path, b.path[1:]]), whole.path)
