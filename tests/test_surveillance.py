"""The surveillance measures against closed forms, brute force and Monte Carlo."""

import numpy as np
import pytest

import arnold_ccpp as ac
from arnold_ccpp import surveillance as s


def cycle(n):
    a = np.zeros((n, n), dtype=bool)
    for i in range(n):
        a[i, (i + 1) % n] = a[(i + 1) % n, i] = True
    return a


def strip(n):
    a = np.zeros((n, n), dtype=bool)
    for i in range(n - 1):
        a[i, i + 1] = a[i + 1, i] = True
    return a


def random_chain(n, seed):
    r = np.random.default_rng(seed).random((n, n)) + 0.05
    return r / r.sum(axis=1, keepdims=True)


def test_kac_mean_return_time_is_one_over_pi():
    p = random_chain(5, 1)
    pi = s.stationary(p)
    assert np.allclose(pi @ p, pi)
    m = s.hitting_times(p)
    assert np.allclose(np.diag(m), 1 / pi)
    # Monte Carlo mean return time of node 0.
    walk = s.chain_walk(p, 0, 60_000, np.random.default_rng(2))
    times = np.diff(np.flatnonzero(walk == 0))
    assert abs(times.mean() - 1 / pi[0]) < 0.05 * (1 / pi[0])


def test_hitting_times_against_a_linear_solve_per_target():
    p = random_chain(6, 3)
    m = s.hitting_times(p)
    for j in range(6):
        others = [i for i in range(6) if i != j]
        q = p[np.ix_(others, others)]
        h = np.linalg.solve(np.eye(5) - q, np.ones(5))
        assert np.allclose(m[others, j], h)


@pytest.mark.parametrize("n", [5, 7, 10])
def test_kemeny_constant_of_a_cycle(n):
    # The simple random walk on C_n has eigenvalues cos(2 pi k / n): K = sum 1/(1 - cos) =
    # (n^2 - 1) / 6.
    p = s.random_walk_chain(cycle(n))
    assert s.kemeny_constant(p) == pytest.approx((n * n - 1) / 6, rel=1e-9)
    # The same from every start, from the hitting times.
    m = s.hitting_times(p)
    np.fill_diagonal(m, 0)
    assert np.allclose(m @ s.stationary(p), (n * n - 1) / 6)


def test_first_hitting_distribution_sums_to_hitting_times():
    p = random_chain(4, 5)
    h = s.first_hitting(p, 400)
    k = np.arange(1, 401)[:, None, None]
    assert np.allclose(h.sum(axis=0), 1.0, atol=1e-9)
    assert np.allclose((k * h).sum(axis=0), s.hitting_times(p), rtol=1e-6)


def test_return_time_entropy_of_an_iid_chain_is_the_geometric_entropy():
    pi = np.array([0.5, 0.3, 0.2])
    p = np.tile(pi, (3, 1))  # every step independent: the return time of i is geometric(pi_i)
    ent, mass = s.return_time_entropy(p, 300)
    geo = [(-(1 - q) * np.log2(1 - q) - q * np.log2(q)) / q for q in pi]
    assert mass > 1 - 1e-12
    assert ent == pytest.approx(float(pi @ geo), rel=1e-9)


def test_a_deterministic_tour_has_zero_entropy_and_all_or_nothing_capture():
    n = 6
    p = np.roll(np.eye(n), 1, axis=1)  # i -> i + 1
    ent, _ = s.return_time_entropy(p, 20)
    assert ent == pytest.approx(0.0, abs=1e-12)
    m = s.chain_measures(p, taus=[n - 2, n - 1, n], lookaheads=[3])
    assert np.all(m.capture_local[n - 1] == 0) and np.allclose(m.capture_local[n], 1)
    assert m.predictor[3] == pytest.approx(1.0)
    # Knowing the robot is at j, the intruder attacks j - 1, which it reaches after n - 1 steps.
    assert m.capture_stackelberg[n - 2] == 0.0 and m.capture_stackelberg[n - 1] == 1.0


def test_local_and_stackelberg_capture_against_monte_carlo():
    p = s.random_walk_chain(strip(5))
    tau = 6
    m = s.chain_measures(p, taus=[tau], lookaheads=[2])
    walk = s.chain_walk(p, 2, 200_000, np.random.default_rng(7))
    # Local: departures from node 0 followed by a return within tau steps.
    at = np.flatnonzero(walk == 0)
    ret = np.diff(at)
    assert abs(np.mean(ret <= tau) - m.capture_local[tau][0]) < 0.01
    # Stackelberg: from node 4, reach node 0 within tau steps.
    starts = np.flatnonzero(walk[:-tau] == 4)[:20_000]
    hit = [np.any(walk[t + 1 : t + tau + 1] == 0) for t in starts]
    assert abs(np.mean(hit) - m.capture_stackelberg[tau]) < 0.015
    # Predictor: the most likely cell two steps ahead.
    p2 = p @ p
    guess = p2.argmax(axis=1)
    assert abs(np.mean(guess[walk[:-2]] == walk[2:]) - m.predictor[2]) < 0.01


def test_sinkhorn_chain_is_doubly_stochastic_on_the_allowed_moves():
    a = strip(6)
    p = s.max_entropy_chain(a)
    assert np.allclose(p.sum(axis=0), 1) and np.allclose(p.sum(axis=1), 1)
    assert np.all(p[~(a | np.eye(6, dtype=bool))] == 0)
    assert np.allclose(s.stationary(p), 1 / 6)
    # On a regular graph the scaling is uniform over the moves and the stay.
    assert np.allclose(s.max_entropy_chain(cycle(5)), (cycle(5) + np.eye(5)) / 3)


def test_merw_stationary_is_psi_squared_and_regular_graphs_give_the_random_walk():
    a = strip(7)
    p = s.merw_chain(a)
    w, vec = np.linalg.eigh(a.astype(float))
    psi = np.abs(vec[:, -1])
    assert np.allclose(s.stationary(p), psi**2 / (psi**2).sum())
    assert np.allclose(s.merw_chain(cycle(6)), s.random_walk_chain(cycle(6)))
    # MERW maximises the entropy rate over chains on the graph: above the uniform walk's.
    rate = s.chain_measures(p, taus=[1]).entropy_rate
    assert rate >= s.chain_measures(s.random_walk_chain(a), taus=[1]).entropy_rate
    assert rate == pytest.approx(np.log2(w[-1]), rel=1e-9)


def test_cell_graph_of_a_rectangle_and_a_map():
    ws = ac.Workplace(4.0, 3.0, 1.0)
    g = s.cell_graph(ws)
    assert g.n == 12
    assert g.adjacency.sum() == 2 * (3 * 3 + 4 * 2)  # horizontal + vertical edges, both ways
    assert np.allclose(g.centres[5], (1.5, 1.5))
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[:, 18:22] = 100  # a wall splits the map in two
    m = ac.Workplace.from_array(occ, resolution=0.1, cell=0.5, robot_radius=0.05)
    gm = s.cell_graph(m, (0.5, 0.5))
    assert 0 < gm.n < m.n_cells
    assert np.all(gm.centres[:, 0] < 2.0)  # only the left half is reachable


def test_visits_gaps_and_idleness_of_a_there_and_back_path():
    ws = ac.Workplace(3.0, 1.0, 1.0)
    path = np.array([[0.5, 0.5], [2.5, 0.5], [0.5, 0.5]])
    m = s.measure(ws, path, taus=[3.0, 3.2])
    vs = s.visits(ws, path)
    assert vs.node.tolist() == [0, 1, 2, 1, 0]
    gaps = vs.gaps()
    # Cell 0: last sample in it at s = 0.45, first back at s = 3.55 (samples every 0.05).
    assert gaps[0] == pytest.approx([3.1])
    assert m.duration == 4.0 and m.unvisited == 0
    # Worst: cell 0's closed gap; cell 2's open gaps are 1.5 and 1.5.
    assert m.worst_idleness == pytest.approx(3.1)
    assert m.worst_gap[2] == pytest.approx(1.5)
    assert m.capture[3.0][0] == 0.0 and m.capture[3.2][0] == 1.0
    # Cell 2 is left once with 1.5 < tau to go: not counted, so never defended.
    assert m.capture[3.0][2] == 0.0


def test_average_idleness_against_brute_force():
    ws = ac.Workplace(4.0, 2.0, 1.0)
    rng = np.random.default_rng(4)
    path = rng.uniform([0, 0], [4, 2], size=(30, 2))
    m = s.measure(ws, path)
    # Brute force: the instantaneous idleness at every sample, integrated by trapezoids.
    dense, at = s._dense(path, s.VISIT_SPACING)
    cells = ws.cell_indices(dense)
    total = 0.0
    for c in range(8):
        last, idle = 0.0, np.empty(len(at))
        for k, t in enumerate(at):
            if cells[k] == c:
                last = t
            idle[k] = t - last
        total += float(((idle[1:] + idle[:-1]) / 2 * np.diff(at)).sum())
    brute = total / 8 / at[-1]
    assert m.average_idleness == pytest.approx(brute, rel=0.03)


def test_path_capture_of_a_walk_matches_the_chain():
    ws = ac.Workplace(5.0, 1.0, 1.0)
    g = s.cell_graph(ws)
    p = s.random_walk_chain(g.adjacency)
    walk = s.chain_walk(p, 2, 100_000, np.random.default_rng(11))
    path = s.chain_path(g, walk)
    m = s.measure(ws, path, taus=[5.5])
    closed = s.chain_measures(p, taus=[6]).capture_local[6]
    # A return k steps after the departure is a gap of k - 1 (one cell per unit of time).
    assert np.allclose(m.capture[5.5], closed, atol=0.02)
    assert m.mean_gap == pytest.approx(np.mean(1 / s.stationary(p)[walk[:-1]] - 1), rel=0.1)


def test_informed_predictor_predicts_a_known_path_exactly_and_others_not():
    ws = ac.Workplace(10.0, 10.0, 1.0)
    path = ac.boustrophedon(ws, (5.0, 5.0), target=None)
    r = s.informed_predictor(ws, path, [path], 2.0)
    assert r.aligned == 1.0 and r.best == 1.0
    other = ac.random_walk(ws, (5.0, 5.0), seed=3, target=None, max_iterations=3000)
    walk = ac.random_walk(ws, (5.0, 5.0), seed=4, target=None, max_iterations=3000)
    assert s.informed_predictor(ws, walk, [other], 20.0).best < 0.2


def test_bad_inputs_name_the_parameter():
    with pytest.raises(ac.ParameterError, match="P"):
        s.stationary(np.ones((2, 3)))
    with pytest.raises(ac.ParameterError, match="row sums"):
        s.kemeny_constant(np.ones((2, 2)))
    with pytest.raises(ac.ParameterError, match="symmetric"):
        s.random_walk_chain(np.triu(np.ones((3, 3)), 1))
    with pytest.raises(ac.ParameterError, match="taus"):
        s.measure(ac.Workplace(2.0, 2.0, 1.0), [[0.5, 0.5], [1.5, 0.5]], taus=[-1])


def test_path_stackelberg_capture_of_a_walk_matches_the_chain():
    ws = ac.Workplace(4.0, 1.0, 1.0)
    g = s.cell_graph(ws)
    p = s.random_walk_chain(g.adjacency)
    walk = s.chain_walk(p, 1, 40_000, np.random.default_rng(5))
    vis = s.visits(ws, s.chain_path(g, walk))
    cap, j, i = s.stackelberg_capture(vis, 5.5)
    closed = s.chain_measures(p, taus=[5]).capture_stackelberg[5]
    # The worst pair is the strip's two ends; entering a cell k steps later takes k time units.
    assert {j, i} == {0, 3}
    assert cap == pytest.approx(closed, abs=0.02)


def test_chains_need_a_connected_graph_and_components_give_one():
    a = np.zeros((4, 4), dtype=bool)
    a[0, 1] = a[1, 0] = a[2, 3] = a[3, 2] = True
    with pytest.raises(ac.ParameterError, match="not connected"):
        s.merw_chain(a)
    g = s.cell_graph(ac.Workplace(3.0, 3.0, 1.0))
    adj = g.adjacency.copy()
    adj[8, :] = adj[:, 8] = False  # cut the corner cell (2, 2) off
    cut = s.CellGraph(g.shape, g.cells, adj, g.centres, g.cell)
    part = cut.component(0)
    assert part.n == 8 and 8 not in part.cells.tolist()
    assert np.allclose(s.stationary(s.merw_chain(part.adjacency)).sum(), 1.0)


def _chain_visits(graph, walk):
    """The visits of a chain sample at one step per time unit (a stay is one longer visit)."""
    change = np.concatenate([[True], walk[1:] != walk[:-1]])
    first = np.flatnonzero(change)
    last = np.concatenate([first[1:] - 1, [len(walk) - 1]])
    return s.Visits(graph=graph, node=walk[first], enter=first.astype(float),
                    leave=last.astype(float), duration=float(len(walk) - 1))  # fmt: skip


def _local_capture_closed_form(P, tau):
    """P(return within tau steps | the chain leaves i), by the first-passage recursion written
    out here: H_1 = P, H_{k+1}[j, i] = sum over l != i of P[j, l] H_k[l, i]."""
    n = len(P)
    H = P.copy()
    caught = np.zeros(n)
    for _ in range(2, tau + 1):
        nxt = np.empty_like(H)
        for i in range(n):
            mask = np.ones(n, dtype=bool)
            mask[i] = False
            nxt[:, i] = P[:, mask] @ H[mask, i]
        H = nxt
        caught += np.diag(H)
    return caught / (1 - np.diag(P))


def test_capture_over_keys_against_a_markov_chains_closed_form():
    ws = ac.Workplace(4.0, 1.0, 1.0)
    g = s.cell_graph(ws)
    P = 0.5 * s.random_walk_chain(g.adjacency) + 0.25 * np.eye(4)
    P /= P.sum(axis=1, keepdims=True)
    tau = 4
    want = _local_capture_closed_form(P, tau)
    assert np.all((want > 0.2) & (want < 0.95))
    # Many batches of 32 independent "keys" (chain samples): the estimate's error in units of its
    # standard error has mean about 0 and spread about 1 when the interval is honest.
    z = []
    rng = np.random.default_rng(5)
    for _ in range(24):
        runs = [
            _chain_visits(g, s.chain_walk(P, int(rng.integers(4)), 300, rng)) for _ in range(32)
        ]
        est = s.capture_over_keys(runs, tau + 0.5)
        assert est.keys == 32 and np.all(est.lo <= est.p) and np.all(est.p <= est.hi)
        z.append((est.p - want) / est.se)
    z = np.concatenate(z)
    assert abs(z.mean()) < 0.35
    assert 0.7 < z.std() < 1.4
    # The worst place's interval holds the closed form's worst place's value.
    lo, hi = est.worst_interval
    assert est.worst == est.p.min() and lo <= est.worst <= hi


def test_capture_over_keys_of_a_tour_is_all_or_nothing_and_needs_two_keys():
    ws = ac.Workplace(4.0, 1.0, 1.0)
    g = s.cell_graph(ws)
    tour = np.tile(np.array([0, 1, 2, 3, 2, 1]), 50)
    runs = [_chain_visits(g, tour), _chain_visits(g, tour)]
    # Gaps of 6 at the ends, 2 and 4 inside: within 6.5 every attack is caught (but a last
    # departure with 6.5 left and no return, 1 of 50), within 1.5 none.
    assert np.all(s.capture_over_keys(runs, 6.5).p >= 49 / 50)
    assert np.array_equal(s.capture_over_keys(runs, 1.5).p, np.zeros(4))
    assert np.array_equal(s.capture_over_keys(runs, 1.5).se, np.zeros(4))
    with pytest.raises(ac.ParameterError, match="runs"):
        s.capture_over_keys(runs[:1], 3.0)
