"""Markov chains over a workplace's places: the field's random patrols (the random walk, the
maximal-entropy walk) and their measures in closed form (stationary distribution, hitting times,
the Kemeny constant, first-hitting and return-time distributions, the local intruder's capture).
The definitions are those of :mod:`arnold_ccpp.surveillance`, which re-exports every name.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate as v


def check_chain(P: Any, name: str = "P") -> np.ndarray:
    """``P`` as a float64 row-stochastic ``(n, n)`` matrix, or ParameterError."""
    a = np.asarray(P, dtype=np.float64)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise v.ParameterError(f"invalid {name}: shape {a.shape}; expected a square (n, n) matrix")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise v.ParameterError(f"invalid {name}: expected finite, non-negative entries")
    rows = a.sum(axis=1)
    if not np.allclose(rows, 1.0, atol=1e-9):
        worst = float(rows[np.argmax(np.abs(rows - 1))])
        raise v.ParameterError(f"invalid {name}: a row sums to {worst}; expected every row to 1")
    return a


def _adjacency(A: Any) -> np.ndarray:
    a = np.asarray(A)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
        raise v.ParameterError(f"invalid adjacency: shape {a.shape}; expected a square matrix")
    a = a.astype(bool)
    if np.any(a != a.T):
        raise v.ParameterError("invalid adjacency: expected a symmetric matrix")
    if a.shape[0] > 1 and np.any(~a.any(axis=1)):
        raise v.ParameterError("invalid adjacency: a node has no neighbour")
    seen = np.zeros(len(a), dtype=bool)
    seen[0] = True
    frontier = seen.copy()
    while frontier.any():
        frontier = a[frontier].any(axis=0) & ~seen
        seen |= frontier
    if not seen.all():
        raise v.ParameterError(
            f"invalid adjacency: not connected ({int(seen.sum())} of {len(a)} nodes reach node "
            "0); take one component (CellGraph.component)"
        )
    return a


def random_walk_chain(A: Any) -> np.ndarray:
    """The uniform random walk on the graph ``A``: ``P_ij = A_ij / deg(i)``."""
    a = _adjacency(A).astype(np.float64)
    return a / a.sum(axis=1, keepdims=True)


def max_entropy_chain(A: Any, *, tol: float = 1e-12, max_iter: int = 100_000) -> np.ndarray:
    """The maximum-entropy chain with uniform stationary distribution on ``A`` plus self-loops
    (George, Jafarpour & Bullo 2019): the Sinkhorn scaling of ``A + I`` to a doubly stochastic
    matrix (the I-projection of the uniform weights on the allowed moves onto the doubly stochastic
    matrices maximises the entropy rate under a uniform ``π``). The symmetric scaling ``D (A + I)
    D`` is iterated with ``d ← sqrt(d / ((A + I) d))`` until the rows sum to 1 within ``tol``."""
    a = _adjacency(A).astype(np.float64) + np.eye(len(A))
    d = np.ones(len(a))
    for _ in range(v.integer("max_iter", max_iter, minimum=1)):
        d = np.sqrt(d / (a @ d))
        if np.max(np.abs(d * (a @ d) - 1.0)) < tol:
            break
    p = d[:, None] * a * d[None, :]
    return p / p.sum(axis=1, keepdims=True)


def merw_chain(A: Any) -> np.ndarray:
    """The maximal-entropy random walk on ``A``: ``P_ij = A_ij ψ_j / (λ ψ_i)`` with ``λ, ψ`` the
    Perron eigenpair of ``A`` (stationary distribution ``ψ²``)."""
    a = _adjacency(A).astype(np.float64)
    w, vec = np.linalg.eigh(a)
    lam = float(w[-1])
    # On graphs where ψ localises (a maze's long corridors) its small entries are below eigh's
    # absolute precision; they follow from their neighbours by ψ = A ψ / λ, iterated on a log
    # scale from the entries eigh resolves.
    q = np.log(np.maximum(np.abs(vec[:, -1]), 1e-300))
    sp = _Sparse(a)
    mask = sp.w > 0
    for _ in range(4 * len(a)):
        nb = np.where(mask, q[sp.idx], -np.inf)
        top = nb.max(axis=1)
        new = top + np.log(np.exp(nb - top[:, None]).sum(axis=1)) - np.log(lam)
        new -= new.max()
        done = np.max(np.abs(new - q)) < 1e-12
        q = new
        if done:
            break
    ratio = np.exp(np.clip(q[None, :] - q[:, None], -700, 700))
    p = a * ratio / lam
    return p / p.sum(axis=1, keepdims=True)


def stationary(P: Any) -> np.ndarray:
    """The stationary distribution ``π`` (``π P = π``, ``Σ π = 1``) of an irreducible chain."""
    p = check_chain(P)
    n = len(p)
    m = np.vstack([(p.T - np.eye(n)), np.ones((1, n))])
    rhs = np.zeros(n + 1)
    rhs[-1] = 1.0
    pi, *_ = np.linalg.lstsq(m, rhs, rcond=None)
    return np.clip(pi, 0.0, None) / np.clip(pi, 0.0, None).sum()


def fundamental_matrix(P: Any) -> np.ndarray:
    """``Z = (I − P + 1 π^T)^{-1}``."""
    p = check_chain(P)
    pi = stationary(p)
    return np.linalg.inv(np.eye(len(p)) - p + np.outer(np.ones(len(p)), pi))


def hitting_times(P: Any) -> np.ndarray:
    """``m_ij``: expected steps from ``i`` to first reach ``j`` (the diagonal is the mean return
    time ``1/π_j``): float64 ``(n, n)``."""
    p = check_chain(P)
    pi = stationary(p)
    z = fundamental_matrix(p)
    m = (np.diag(z)[None, :] - z) / pi[None, :]
    np.fill_diagonal(m, 1.0 / pi)
    return m


def kemeny_constant(P: Any) -> float:
    """``Σ_j π_j m_ij`` with ``m_ii = 0``, the same for every ``i``: ``trace(Z) − 1``."""
    return float(np.trace(fundamental_matrix(P)) - 1.0)


class _Sparse:
    """A chain as padded neighbour lists, so a step costs the moves, not ``n²``."""

    def __init__(self, p: np.ndarray) -> None:
        nz = p > 0
        d = max(1, int(nz.sum(axis=1).max()))
        self.idx = np.zeros((len(p), d), dtype=np.int64)
        self.w = np.zeros((len(p), d))
        for i in range(len(p)):
            j = np.flatnonzero(nz[i])
            self.idx[i, : len(j)] = j
            self.w[i, : len(j)] = p[i, j]

    def left(self, h: np.ndarray) -> np.ndarray:
        """``P @ h`` for ``h`` ``(n, m)``."""
        out = np.zeros_like(h)
        for c in range(self.idx.shape[1]):
            out += self.w[:, c, None] * h[self.idx[:, c]]
        return out


def first_hitting(P: Any, kmax: int) -> np.ndarray:
    """``H[k − 1, j, i]`` = P(the chain started at ``j`` first reaches ``i`` at step ``k``), for
    ``k = 1..kmax`` (``k ≥ 1``, so ``H[k − 1, i, i]`` is the first return): float64 ``(kmax, n,
    n)``. Memory ``8 · kmax · n²`` bytes; see :func:`first_hitting_cumulative` for large chains."""
    p = check_chain(P)
    k = v.integer("kmax", kmax, minimum=1)
    sp = _Sparse(p)
    out = np.empty((k, len(p), len(p)))
    h = p.copy()
    for s in range(k):
        out[s] = h
        hz = h.copy()
        np.fill_diagonal(hz, 0.0)
        h = sp.left(hz)
    return out


def first_hitting_cumulative(
    P: Any, taus: Sequence[int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For each ``τ`` in ``taus`` (increasing): ``C[t, j, i]`` = P(reach ``i`` from ``j`` within
    ``τ`` steps, ``k ≥ 1``), the diagonal of the return distribution summed over ``2..τ``
    (``R[t, i]``), and the whole return distribution up to ``max(taus)`` (``F[k − 1, i]``)."""
    p = check_chain(P)
    ts = [v.integer("taus[]", t, minimum=1) for t in taus]
    if ts != sorted(ts):
        raise v.ParameterError(f"invalid taus = {ts}: expected increasing")
    sp = _Sparse(p)
    n = len(p)
    cum = np.zeros((n, n))
    c_out = np.zeros((len(ts), n, n))
    r_out = np.zeros((len(ts), n))
    f = np.zeros((ts[-1], n))
    h = p.copy()
    t_i = 0
    for s in range(1, ts[-1] + 1):
        cum += h
        f[s - 1] = np.diag(h)
        while t_i < len(ts) and ts[t_i] == s:
            c_out[t_i] = cum
            r_out[t_i] = f[1:s].sum(axis=0)
            t_i += 1
        hz = h.copy()
        np.fill_diagonal(hz, 0.0)
        h = sp.left(hz)
    return c_out, r_out, f


def _entropy_bits(f: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(f > 0, -f * np.log2(np.where(f > 0, f, 1.0)), 0.0)
    return terms.sum(axis=-1)


def return_time_entropy(P: Any, kmax: int) -> tuple[float, float]:
    """``(Σ_i π_i H(T_i), mass)``: the return-time entropy in bits (Duan, George & Bullo 2020),
    truncated at ``kmax`` steps, and the smallest return-time mass it saw (1 − the largest tail
    cut off)."""
    p = check_chain(P)
    _, _, f = first_hitting_cumulative(p, [v.integer("kmax", kmax, minimum=1)])
    pi = stationary(p)
    return float(pi @ _entropy_bits(f.T)), float(f.sum(axis=0).min())


@dataclass(frozen=True)
class ChainMeasures:
    """The closed-form measures of a chain (see the module documentation); ``tau`` in steps."""

    mean_return: np.ndarray
    """``1/π_i`` per place (steps)."""
    kemeny: float
    entropy_rate: float
    """``−Σ π_i P_ij log2 P_ij`` (bits per step)."""
    capture_local: dict[int, np.ndarray]
    """``τ`` → per-place capture probability of the local intruder."""
    capture_stackelberg: dict[int, float]
    """``τ`` → the worst (intruder's best) pair's capture probability."""
    predictor: dict[int, float]
    """``m`` (steps ahead) → the informed predictor's hit rate."""


def chain_measures(
    P: Any, taus: Sequence[int] = (), lookaheads: Sequence[int] = ()
) -> ChainMeasures:
    """Every closed-form measure of ``P`` (see the module documentation): the capture
    probabilities for the attack durations ``taus`` (steps; the first-hitting recursion costs
    ``n² · degree · max(taus)``) and the informed predictor for the ``lookaheads`` (steps)."""
    p = check_chain(P)
    pi = stationary(p)
    ts = sorted({v.integer("taus[]", t, minimum=1) for t in taus})
    local: dict[int, np.ndarray] = {}
    stack: dict[int, float] = {}
    if ts:
        c, r, _ = first_hitting_cumulative(p, ts)
        stay = np.diag(p)
        leave = np.where(stay < 1, 1 - stay, 1.0)
        local = {t: np.clip(r[i] / leave, 0.0, 1.0) for i, t in enumerate(ts)}
        off = ~np.eye(len(p), dtype=bool)
        stack = {t: float(c[i][off].min()) if len(p) > 1 else 1.0 for i, t in enumerate(ts)}
    with np.errstate(divide="ignore", invalid="ignore"):
        logs = np.where(p > 0, np.log2(np.where(p > 0, p, 1.0)), 0.0)
    pred = {}
    sp = _Sparse(p)
    pm, done = np.eye(len(p)), 0
    for m in sorted({v.integer("lookaheads[]", x, minimum=1) for x in lookaheads}):
        while done < m:
            pm, done = sp.left(pm), done + 1
        pred[m] = float(pi @ pm.max(axis=1))
    return ChainMeasures(
        mean_return=1.0 / pi,
        kemeny=kemeny_constant(p),
        entropy_rate=float(-(pi[:, None] * p * logs).sum()),
        capture_local=local,
        capture_stackelberg=stack,
        predictor=pred,
    )


def chain_walk(P: Any, start: int, steps: int, rng: np.random.Generator) -> np.ndarray:
    """A sample of the chain: ``steps + 1`` node indices from ``start``."""
    p = check_chain(P)
    s = v.integer("start", start, minimum=0, maximum=len(p) - 1)
    n = v.integer("steps", steps, minimum=0)
    cum = np.cumsum(p, axis=1)
    cum[:, -1] = 1.0
    u = rng.random(n)
    out = np.empty(n + 1, dtype=np.int64)
    out[0] = s
    cur = s
    for t in range(n):
        cur = int(np.searchsorted(cum[cur], u[t], side="right"))
        out[t + 1] = cur
    return out
