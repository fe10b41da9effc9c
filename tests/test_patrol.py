"""Keyed plans and patrols: reproducibility, continuity, timing, bounded idleness, collisions,
and the key never written anywhere."""

import json
import os

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import keys, metrics, surveillance
from arnold_ccpp.patrol import patrol as run_patrol

MAPS = os.path.join(os.path.dirname(__file__), "data", "maps")
KEY = bytes(range(100, 132))


@pytest.fixture(scope="module")
def greedy():
    return ac.Greedy()


@pytest.fixture(scope="module")
def small():
    return ac.Workplace(10.0, 10.0, 1.0)


def flip(raw, bit=0):
    b = bytearray(raw)
    b[bit // 8] ^= 1 << (bit % 8)
    return bytes(b)


def test_same_key_same_plan_and_one_flipped_bit_another(greedy, small):
    a = greedy.plan(small, (5.0, 5.0), 0.9, key=KEY)
    b = greedy.plan(small, (5.0, 5.0), 0.9, key=KEY)
    c = greedy.plan(small, (5.0, 5.0), 0.9, key=flip(KEY, 200))
    assert np.array_equal(a.path, b.path)
    first_a = a.path[: a.sections[1].first_index + 1]
    first_c = c.path[: c.sections[1].first_index + 1]
    assert first_a.shape != first_c.shape or not np.allclose(first_a, first_c)
    assert a.coverage >= 0.9 and c.coverage >= 0.9


def test_no_key_is_todays_plan(greedy, small):
    # key=None searches the paper's grid itself: the same plan as the set built by hand.
    given = ac.Greedy(candidates=ac.greedy_candidates(small, ac.ChaoticRobot()))
    assert np.array_equal(greedy.plan(small, (5.0, 5.0), 0.9, key=None).path,
                          given.plan(small, (5.0, 5.0), 0.9).path)  # fmt: skip
    # The paper's mission keeps the result the README states: 66 sections, 1,140 iterations,
    # 90.25 %.
    mission = greedy.plan(ac.Workplace(), (10.0, 10.0), 0.9, key=None)
    assert (len(mission.sections), mission.iterations, mission.coverage) == (66, 1140, 0.9025)


def test_patrol_is_continuous_timed_and_reproducible(greedy, small):
    p = run_patrol(small, greedy, (5.0, 5.0), key=KEY, passes=3, strategy="passes")
    again = run_patrol(small, greedy, (5.0, 5.0), key=KEY, passes=3, strategy="passes")
    other = run_patrol(small, greedy, (5.0, 5.0), key=flip(KEY, 3), passes=3, strategy="passes")
    assert np.array_equal(p.path, again.path)
    assert not np.array_equal(p.path[:200], other.path[:200])
    assert len(p.passes) == 3 and p.passes[0].first_index == 0
    assert np.allclose(p.time, metrics.cumulative_length(p.path) / p.speed)
    # Each pass starts at the row where the last one ended and covers the whole workplace; every
    # pass counts the rows after its start row, the first one too.
    steps = np.array([q.steps for q in p.passes])
    assert np.array_equal(p.pass_starts[1:], np.cumsum(steps)[:-1])
    assert steps.sum() == len(p.path) - 1
    for q in p.passes:
        seg = p.path[q.first_index : q.first_index + q.steps + 1]
        assert small.coverage(seg) == 1.0 and q.status == "reached"
    # Fresh randomness per pass: the passes differ from one another.
    lens = [q.path_length for q in p.passes]
    assert len(set(lens)) == 3


def test_patrol_idleness_is_bounded_by_two_passes(greedy, small):
    p = run_patrol(small, greedy, (5.0, 5.0), key=KEY, passes=4, strategy="passes")
    m = p.measures(small)
    durs = [q.path_length / p.speed for q in p.passes]
    bound = max(a + b for a, b in zip(durs, durs[1:], strict=False))
    assert m.unvisited == 0
    assert m.worst_idleness <= bound + 1e-9
    # A random walk on the cell graph for as long leaves some place waiting longer.
    g = surveillance.cell_graph(small)
    walk = surveillance.chain_walk(
        surveillance.random_walk_chain(g.adjacency), 55, int(p.duration), np.random.default_rng(1)
    )
    rw = surveillance.measure(small, surveillance.chain_path(g, walk))
    assert rw.worst_idleness > m.worst_idleness


def test_patrol_for_a_duration_ends_on_time(greedy, small):
    for strategy in ("passes", "ages"):
        seen: list = []
        p = run_patrol(small, greedy, (5.0, 5.0), key=KEY, duration=150.0, strategy=strategy,
                       progress=lambda d, t, seen=seen: seen.append((d, t)))  # fmt: skip
        assert p.duration == pytest.approx(150.0, abs=1e-9)
        assert p.time[-1] == pytest.approx(150.0, abs=1e-9)
        # The progress of a duration is a real bar: time done over the duration, to the end.
        assert seen[-1] == (1000, 1000) and all(t == 1000 for _, t in seen)
        assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_keyed_patrol_on_a_map_is_collision_free(greedy):
    ws = ac.Workplace.from_ros_map(os.path.join(MAPS, "door", "map.yaml"), cell=0.5,
                                   robot_radius=0.2)  # fmt: skip
    start = ws.default_start()
    p = run_patrol(ws, greedy, start, key=KEY, passes=2, target=0.99, strategy="passes")
    assert ws.is_collision_free(p.path)
    for q in p.passes:
        assert q.coverage >= 0.99


def test_the_key_is_never_in_a_report(greedy, small):
    secret = "correct horse battery staple"
    p = run_patrol(small, greedy, (5.0, 5.0), key=secret, passes=1)
    text = json.dumps(p.to_json_dict())
    assert secret not in text and keys.fingerprint(secret) in text
    assert secret not in repr(p)


def test_bad_arguments_name_the_parameter(greedy, small):
    with pytest.raises(ac.ParameterError, match="exactly one"):
        run_patrol(small, greedy, key=None)
    with pytest.raises(ac.ParameterError, match="exactly one"):
        run_patrol(small, greedy, key=None, passes=1, duration=1.0)
    with pytest.raises(ac.ParameterError, match="passes"):
        run_patrol(small, greedy, key=None, passes=0)
    with pytest.raises(ac.ParameterError, match="duration"):
        run_patrol(small, greedy, key=None, duration=-1.0)
    with pytest.raises(TypeError, match="plan"):
        run_patrol(small, object(), key=None, passes=1)


def _all_text(folder):
    out = []
    for root, _, files in os.walk(folder):
        for f in files:
            with open(os.path.join(root, f), "rb") as fh:
                out.append(fh.read())
    return b"\n".join(out)


def test_cli_key_new_and_patrol_never_write_or_print_the_key(tmp_path, capsys, monkeypatch):
    from arnold_ccpp import cli

    monkeypatch.delenv(keys.KEY_ENV, raising=False)
    kf = tmp_path / "patrol.key"
    assert cli.main(["key", "new", str(kf)]) == 0
    secret = kf.read_text().strip()
    assert len(bytes.fromhex(secret)) == 32 and (kf.stat().st_mode & 0o777) == 0o600
    said = capsys.readouterr()
    assert secret not in said.out + said.err and keys.fingerprint(bytes.fromhex(secret)) in said.out
    assert cli.main(["key", "new", str(kf)]) == 2  # never overwrites a key without --force
    out = tmp_path / "out"
    argv = ["patrol", "--width", "8", "--height", "8", "--start", "4", "4", "--passes", "2",
            "--key-file", str(kf), "--out", str(out), "--quiet"]  # fmt: skip
    assert cli.main(argv) == 0
    said = capsys.readouterr()
    blob = _all_text(out)
    for form in (secret, secret.upper()):
        assert form.encode() not in blob and form not in said.out + said.err
    assert bytes.fromhex(secret) not in blob
    report = json.loads((out / "report.json").read_text())
    assert report["patrol"]["key_fingerprint"] == keys.fingerprint(bytes.fromhex(secret))
    assert len(report["patrol"]["passes"]) == 2
    table = np.genfromtxt(out / "path.csv", delimiter=",", names=True, skip_header=1)
    assert np.allclose(table["time"], table["arc_length"])  # speed 1
    assert set(np.unique(table["pass"]).tolist()) == {0.0, 1.0}
    # The same key from the environment gives the same patrol, bit for bit.
    monkeypatch.setenv(keys.KEY_ENV, secret)
    out2 = tmp_path / "out2"
    assert cli.main([*argv[:-5], "--out", str(out2), "--quiet"]) == 0
    assert (out / "path.csv").read_bytes() == (out2 / "path.csv").read_bytes()


def test_cli_patrol_without_a_key_says_how_to_give_one(tmp_path, capsys, monkeypatch):
    from arnold_ccpp import cli

    monkeypatch.delenv(keys.KEY_ENV, raising=False)
    argv = ["patrol", "--width", "6", "--height", "6", "--start", "3", "3", "--passes", "1",
            "--out", str(tmp_path / "o"), "--quiet"]  # fmt: skip
    assert cli.main(argv) == 2
    assert "--key-file" in capsys.readouterr().err
    assert cli.main([*argv, "--no-key"]) == 0


def test_every_planner_takes_a_key_or_says_why_not(small):
    for planner in (ac.Mirror(mode="fold", max_iterations=3000), ac.RandomWalk(max_iterations=3000),
                    ac.Nearest()):  # fmt: skip
        a = planner.plan(small, (5.0, 5.0), 0.5, key=KEY)
        b = planner.plan(small, (5.0, 5.0), 0.5, key=KEY)
        c = planner.plan(small, (5.0, 5.0), 0.5, key=flip(KEY, 9))
        plain = planner.plan(small, (5.0, 5.0), 0.5)
        assert np.array_equal(a.path, b.path), planner.name
        assert not np.array_equal(a.path[:50], c.path[:50]), planner.name
        assert not np.array_equal(a.path[:50], plain.path[:50]), planner.name
        assert a.planner["key_fingerprint"] == keys.fingerprint(KEY)
        assert KEY.hex() not in json.dumps(a.to_json_dict(), default=str)
    with pytest.raises(ac.ParameterError, match="key"):
        ac.Sweep().plan(small, (5.0, 5.0), key=KEY)
    given = ac.greedy_candidates(small, ac.ChaoticRobot())
    with pytest.raises(ac.ParameterError, match="CandidateSet"):
        ac.Greedy(candidates=given).plan(small, (5.0, 5.0), key=KEY)


def _test_maps():
    import glob

    out = sorted(glob.glob(os.path.join(MAPS, "**", "map.yaml"), recursive=True))
    return [pytest.param(p, id=os.path.basename(os.path.dirname(p))) for p in out]


@pytest.mark.parametrize("path", _test_maps())
def test_keyed_plans_on_every_test_map_are_collision_free_and_reach_the_target(path, greedy):
    # 95 %: today's planner reaches it on every test map (docs/planning-on-maps.md reaches 99 %),
    # at a third of the time of 99 % on the larger maps.
    ws = ac.Workplace.from_ros_map(path, cell=0.5, robot_radius=0.2)
    keyed = greedy.plan(ws, None, 0.95, key=KEY)
    assert ws.is_collision_free(keyed.path)
    assert keyed.status == "reached" and keyed.coverage >= 0.95
    first = keyed.sections[0]
    plain = greedy.plan(ws, None, 0.95, max_iterations=first.used + 1)
    assert not np.array_equal(keyed.path[:20], plain.path[:20])


def test_a_keyed_plan_does_not_depend_on_the_thread_count(small):
    one = ac.Greedy(threads=1).plan(small, (5.0, 5.0), 0.9, key=KEY)
    two = ac.Greedy(threads=2).plan(small, (5.0, 5.0), 0.9, key=KEY)
    assert np.array_equal(one.path, two.path)


@pytest.mark.slow
@pytest.mark.parametrize("path", _test_maps())
def test_keyed_patrols_on_every_test_map_are_collision_free_and_cover_each_pass(path, greedy):
    ws = ac.Workplace.from_ros_map(path, cell=0.5, robot_radius=0.2)
    p = run_patrol(ws, greedy, ws.default_start(), key=KEY, passes=2, target=0.9,
                   strategy="passes")  # fmt: skip
    assert ws.is_collision_free(p.path)
    assert all(q.coverage >= 0.9 for q in p.passes)
    # continuous: the second pass starts on the row where the first one ended, and no segment
    # of the joined path jumps
    a, b = p.passes
    assert b.first_index == a.first_index + a.steps
    assert np.hypot(*np.diff(p.path, axis=0).T).max() < 2 * ws.cell
