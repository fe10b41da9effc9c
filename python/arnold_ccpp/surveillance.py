"""The robotic-surveillance measures of a patrol and the field's Markov-chain baselines.

A patrol is judged by how long each place waits between visits (idleness, Machado et al., MABS
2002) and by the chance that an intruder is caught (capture probability; George, Jafarpour &
Bullo, IEEE TAC 2019; Duan, George & Bullo, IEEE TAC 2020; Duan, Paccagnan & Bullo, 2020). This
module measures both on any path, in closed form on Markov chains over the workplace's cell graph,
and provides the field's random patrols as such chains.

**Places** are the coverage cells the patrol must visit: every cell of a rectangle; on a map the
free cells reachable from the start (``MapWorkplace.cell_status``). The **cell graph** joins two
places that share an edge (4-neighbours).

Definitions on a path (``path`` float ``(N, 2)``, driven at ``speed``: time = path length /
speed):

- **visit**: the path entering a cell, seen on the path's own points and on points every
  ``spacing`` (default 0.05) of path length along it; a visit lasts from its first to its last
  sample in the cell. The path's first point is a visit at time 0.
- **gap** of a cell: the time from the end of one of its visits to the start of the next.
  *Open gaps* are the time from 0 to its first visit (for a cell that is not the start's) and
  from its last visit to the end of the patrol ``D``; a cell never visited has one open gap ``D``.
- **worst idleness**: the longest gap of any place, open gaps included.
- **average idleness** (Machado's): the instantaneous idleness of a place at time ``t`` is the time
  since the robot was last in it (since 0 if never); its time average over ``[0, D]``, averaged
  over the places: ``mean over places of sum(g**2 / 2 for every gap g) / D``.
- **return times**: the closed gaps; their **entropy** is the plug-in entropy (bits) of the gaps
  binned by ``bin`` (default one cell at the speed), per place, averaged with weights equal to the
  places' numbers of closed gaps (the empirical stationary distribution).
- **local intruder** (attacks a place for ``τ`` the moment the robot leaves it): it is caught when
  the robot comes back within ``τ``, so the capture probability of a place is the share of its
  departures followed by a return within ``τ`` (a last departure with less than ``τ`` left is not
  counted; a place never left is never defended: 0). Reported: the worst place and the 10th
  percentile over places.
- **informed predictor** (knows the code, the workplace, the start, the options and the path so
  far, not the key): it runs the planner with other keys (``references``) and, at every sample of
  the path (spacing ``spacing_pred``), guesses the cell ``Δ`` of path length ahead as the most
  frequent cell ``Δ`` ahead in the references: *aligned*, among the references that are in the
  same cell at the same path length (all of them if none is); *state*, over every moment the
  references were in the same cell with the same heading (one of 8 sectors). Its hit rate is the
  better of the two (a planner without a key is predicted exactly by the aligned model).

Definitions on a chain (``P`` row-stochastic ``(n, n)`` over the places, one step per cell
travelled, self-loops meaning the robot stays a step):

- ``π``: the stationary distribution; **mean return time** ``1/π_i`` (Kac's lemma);
- **hitting times** ``m_ij`` (expected steps from ``i`` to first reach ``j``, ``m_ii`` the mean
  return time), from the fundamental matrix ``Z = (I − P + 1π^T)^{-1}``: ``m_ij = (z_jj −
  z_ij)/π_j``; the **Kemeny constant** ``Σ_j π_j m_ij`` (``m_ii`` taken as 0), the same from every
  ``i``, ``trace(Z) − 1``;
- **first-hitting distributions** by the recursion ``H_1 = P``, ``H_{k+1}[j, i] = Σ_{l≠i} P[j, l]
  H_k[l, i]`` (``H_k[j, i]`` = P(first reach ``i`` at step ``k`` from ``j``)); the **return-time
  distribution** of ``i`` is ``H_k[i, i]`` and its entropy, weighted by ``π``, is the return-time
  entropy (bits, truncated at ``kmax`` steps);
- **local intruder**: P(the return after a departure from ``i`` takes at most ``τ`` steps) =
  ``Σ_{2≤k≤τ} H_k[i, i] / (1 − P_ii)``;
- **Stackelberg intruder** (knows the robot's current cell ``j``, attacks ``i ≠ j`` for ``τ``
  steps): caught with ``Σ_{k≤τ} H_k[j, i]``; the intruder picks the worst pair;
- **informed predictor** (knows ``P`` and the current cell): ``Σ_i π_i max_j (P^m)[i, j]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate as v
from .chains import ChainMeasures as ChainMeasures
from .chains import chain_measures as chain_measures
from .chains import chain_walk as chain_walk
from .chains import (  # the chains live in their own module; these names stay here too
    check_chain as check_chain,
)
from .chains import first_hitting as first_hitting
from .chains import first_hitting_cumulative as first_hitting_cumulative
from .chains import fundamental_matrix as fundamental_matrix
from .chains import hitting_times as hitting_times
from .chains import kemeny_constant as kemeny_constant
from .chains import max_entropy_chain as max_entropy_chain
from .chains import merw_chain as merw_chain
from .chains import random_walk_chain as random_walk_chain
from .chains import return_time_entropy as return_time_entropy
from .chains import stationary as stationary
from .metrics import bounds, cumulative_length
from .workplace import Workplace

#: Arc length between the samples that find visits (path-length units).
VISIT_SPACING = 0.05
#: Heading sectors of the informed predictor's state model.
SECTORS = 8


# The cell graph ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class CellGraph:
    """The places of a workplace and their 4-neighbour graph.

    Attributes
    ----------
    shape : ``(ny, nx)`` of the coverage grid.
    cells : int64 ``(n,)``, the row-major grid index ``iy * nx + ix`` of each place.
    adjacency : bool ``(n, n)``, symmetric, no self-loops.
    centres : float64 ``(n, 2)``, cell centres in the workplace's frame.
    cell : the cell size.
    """

    shape: tuple[int, int]
    cells: np.ndarray
    adjacency: np.ndarray
    centres: np.ndarray
    cell: float

    @property
    def n(self) -> int:
        return int(len(self.cells))

    def node_of(self, grid_index: np.ndarray) -> np.ndarray:
        """Node of each grid index (``-1`` for a cell that is not a place): int64."""
        lut = np.full(self.shape[0] * self.shape[1] + 1, -1, dtype=np.int64)
        lut[self.cells] = np.arange(self.n)
        g = np.asarray(grid_index, dtype=np.int64)
        return lut[np.where(g < 0, len(lut) - 1, g)]

    def component(self, node: int) -> CellGraph:
        """The places connected to ``node`` through the graph, as a graph of their own (chains
        need a connected graph)."""
        seen = np.zeros(self.n, dtype=bool)
        seen[v.integer("node", node, minimum=0, maximum=self.n - 1)] = True
        frontier = seen.copy()
        while frontier.any():
            frontier = self.adjacency[frontier].any(axis=0) & ~seen
            seen |= frontier
        keep = np.flatnonzero(seen)
        return CellGraph(self.shape, self.cells[keep], self.adjacency[np.ix_(keep, keep)],
                         self.centres[keep], self.cell)  # fmt: skip

    def places(self) -> np.ndarray:
        """Bool ``(ny, nx)``: which grid cells are places."""
        m = np.zeros(self.shape[0] * self.shape[1], dtype=bool)
        m[self.cells] = True
        return m.reshape(self.shape)


def places_mask(ws: Workplace, start: tuple[float, float] | None = None) -> np.ndarray:
    """The places of ``ws`` (bool ``(ny, nx)``): every cell of a rectangle, the free cells
    reachable from ``start`` on a map workplace (``start`` required there)."""
    from .maps import REACHABLE, MapWorkplace

    if isinstance(ws, MapWorkplace):
        if start is None:
            raise v.ParameterError("invalid start = None: a map workplace needs a start")
        return np.asarray(ws.cell_status(start) == REACHABLE)
    return np.ones(ws.shape, dtype=bool)


def cell_graph(ws: Workplace, start: tuple[float, float] | None = None) -> CellGraph:
    """The places of ``ws`` (see :func:`places_mask`) and their 4-neighbour graph."""
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    mask = places_mask(ws, start)
    ny, nx = mask.shape
    cells = np.flatnonzero(mask.ravel())
    lut = np.full(ny * nx, -1, dtype=np.int64)
    lut[cells] = np.arange(len(cells))
    iy, ix = np.divmod(cells, nx)
    adj = np.zeros((len(cells), len(cells)), dtype=bool)
    for dx, dy in ((1, 0), (0, 1)):
        jx, jy = ix + dx, iy + dy
        ok = (jx < nx) & (jy < ny)
        nb = np.full(len(cells), -1, dtype=np.int64)
        nb[ok] = lut[jy[ok] * nx + jx[ok]]
        a = np.flatnonzero(nb >= 0)
        adj[a, nb[a]] = True
        adj[nb[a], a] = True
    lo, _ = bounds(ws)
    centres = lo + (np.column_stack([ix, iy]) + 0.5) * ws.cell
    return CellGraph((ny, nx), cells, adj, centres, float(ws.cell))


# Chains -------------------------------------------------------------------------------------------


def chain_path(graph: CellGraph, nodes: np.ndarray) -> np.ndarray:
    """The path through the centres of the visited places (a self-loop holds the robot still for
    one step: a repeated point)."""
    return np.ascontiguousarray(graph.centres[np.asarray(nodes, dtype=np.int64)])


# Measures of a path -------------------------------------------------------------------------------


def _dense(path: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """The path's own points and points every ``spacing`` along it, with their path lengths."""
    s = cumulative_length(path)
    grid = np.arange(0.0, s[-1], spacing) if s[-1] > 0 else np.zeros(1)
    at = np.union1d(s, grid)
    pts = np.column_stack([np.interp(at, s, path[:, 0]), np.interp(at, s, path[:, 1])])
    return pts, at


@dataclass(frozen=True)
class Visits:
    """The visits of a path to the places (see the module documentation).

    ``node``, ``enter``, ``leave``: per visit, in time order, the place and the times of its first
    and last sample in it. ``duration`` is the time of the whole path. ``graph`` names the places.
    """

    graph: CellGraph
    node: np.ndarray
    enter: np.ndarray
    leave: np.ndarray
    duration: float

    def gaps(self) -> list[np.ndarray]:
        """Per place, its closed gaps (time from one visit's end to the next's start)."""
        out: list[np.ndarray] = []
        order = np.argsort(self.node, kind="stable")
        nodes = self.node[order]
        starts = np.searchsorted(nodes, np.arange(self.graph.n + 1))
        for i in range(self.graph.n):
            sel = order[starts[i] : starts[i + 1]]
            out.append(self.enter[sel][1:] - self.leave[sel][:-1])
        return out

    def all_gaps(self) -> list[np.ndarray]:
        """Per place, every gap including the open ones (see the module documentation)."""
        out = []
        order = np.argsort(self.node, kind="stable")
        nodes = self.node[order]
        starts = np.searchsorted(nodes, np.arange(self.graph.n + 1))
        for i in range(self.graph.n):
            sel = order[starts[i] : starts[i + 1]]
            if len(sel) == 0:
                out.append(np.array([self.duration]))
                continue
            e, lv = self.enter[sel], self.leave[sel]
            out.append(np.concatenate([[e[0]], e[1:] - lv[:-1], [self.duration - lv[-1]]]))
        return out


def visits(
    ws: Workplace,
    path: Any,
    *,
    speed: float = 1.0,
    spacing: float = VISIT_SPACING,
    graph: CellGraph | None = None,
) -> Visits:
    """The visits of ``path`` to the places of ``ws`` (``graph``, default :func:`cell_graph` from
    the path's first point). Samples outside every place (a cell the robot only grazes) end a
    visit without starting one."""
    if not isinstance(ws, Workplace):
        raise TypeError(f"ws must be an arnold_ccpp.Workplace, got {type(ws).__name__}")
    pts = v.points("path", path)
    sp = v.real("speed", speed, positive=True)
    d = v.real("spacing", spacing, positive=True)
    g = cell_graph(ws, tuple(pts[0])) if graph is None else graph
    dense, at = _dense(pts, d)
    node = g.node_of(ws.cell_indices(dense))
    t = at / sp
    change = np.concatenate([[True], node[1:] != node[:-1]])
    first = np.flatnonzero(change)
    last = np.concatenate([first[1:] - 1, [len(node) - 1]])
    keep = node[first] >= 0
    return Visits(
        graph=g,
        node=node[first][keep],
        enter=t[first][keep],
        leave=t[last][keep],
        duration=float(t[-1]),
    )


@dataclass(frozen=True)
class PatrolMeasures:
    """The surveillance measures of one path (see the module documentation); times in the path's
    time unit (path length / speed)."""

    duration: float
    places: int
    unvisited: int
    """Places never visited."""
    worst_idleness: float
    average_idleness: float
    mean_gap: float
    """Mean closed gap over all closed gaps."""
    return_entropy: float
    """Bits."""
    worst_gap: np.ndarray
    """Per place, its longest gap (open gaps included)."""
    mean_wait: np.ndarray
    """Per place, its time-averaged idleness."""
    capture: dict[float, np.ndarray]
    """``τ`` → per-place capture probability of the local intruder."""

    def capture_worst(self, tau: float) -> float:
        return float(self.capture[tau].min())

    def capture_p10(self, tau: float) -> float:
        return float(np.percentile(self.capture[tau], 10))


def measure(
    ws: Workplace,
    path: Any,
    *,
    speed: float = 1.0,
    taus: Sequence[float] = (),
    bin: float | None = None,
    spacing: float = VISIT_SPACING,
    graph: CellGraph | None = None,
    vis: Visits | None = None,
) -> PatrolMeasures:
    """Idleness, return times and the local intruder's capture probability of ``path`` (see the
    module documentation). ``taus`` are attack durations (time units)."""
    vs = visits(ws, path, speed=speed, spacing=spacing, graph=graph) if vis is None else vis
    ts = [v.real("taus[]", t, positive=True) for t in taus]
    width = v.real("bin", bin, positive=True) if bin is not None else ws.cell / speed
    closed = vs.gaps()
    every = vs.all_gaps()
    dur = vs.duration
    worst = np.array([g.max() for g in every])
    mean_wait = np.array([(g**2).sum() / 2 / dur if dur > 0 else 0.0 for g in every])
    flat = np.concatenate(closed) if closed else np.zeros(0)
    weights = np.array([len(g) for g in closed], dtype=np.float64)
    ent = np.zeros(len(closed))
    for i, g in enumerate(closed):
        if len(g):
            _, cnt = np.unique(np.floor(g / width), return_counts=True)
            q = cnt / cnt.sum()
            ent[i] = float(-(q * np.log2(q)).sum())
    capture: dict[float, np.ndarray] = {}
    for tau in ts:
        hits, total = capture_counts(vs, tau, closed)
        capture[tau] = np.divide(hits, total, out=np.zeros(vs.graph.n), where=total > 0)
    return PatrolMeasures(
        duration=dur,
        places=vs.graph.n,
        unvisited=int(vs.graph.n - len(np.unique(vs.node))),
        worst_idleness=float(worst.max()) if len(worst) else 0.0,
        average_idleness=float(mean_wait.mean()) if len(mean_wait) else 0.0,
        mean_gap=float(flat.mean()) if len(flat) else float("nan"),
        return_entropy=float(weights @ ent / weights.sum()) if weights.sum() else 0.0,
        worst_gap=worst,
        mean_wait=mean_wait,
        capture=capture,
    )


def capture_counts(
    vs: Visits, tau: float, closed: list[np.ndarray] | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Per place, the local intruder's attacks of ``tau`` on the path of ``vs`` that are caught and
    that count (see the module documentation): ``(caught, counted)``, float64 ``(places,)``."""
    gaps = vs.gaps() if closed is None else closed
    lv_last = _last_leave(vs)
    hits = np.zeros(vs.graph.n)
    total = np.zeros(vs.graph.n)
    for i, g in enumerate(gaps):
        tail = 1 if np.isfinite(lv_last[i]) and vs.duration - lv_last[i] >= tau else 0
        total[i] = len(g) + tail
        hits[i] = np.count_nonzero(g <= tau)
    return hits, total


@dataclass(frozen=True)
class CaptureOverKeys:
    """The local intruder's capture probability per place estimated over independent keys (see
    :func:`capture_over_keys`): the estimate, its standard error and a 95 % interval per place,
    with the worst place's and the 10th percentile's estimates."""

    tau: float
    keys: int
    p: np.ndarray
    se: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    @property
    def worst(self) -> float:
        return float(self.p.min())

    @property
    def p10(self) -> float:
        return float(np.percentile(self.p, 10))

    @property
    def worst_interval(self) -> tuple[float, float]:
        i = int(np.argmin(self.p))
        return float(self.lo[i]), float(self.hi[i])


def capture_over_keys(runs: Sequence[Visits], tau: float) -> CaptureOverKeys:
    """The local intruder's capture probability of every place, estimated over ``runs``: the
    visits of patrols with independent keys (>= 2), on one cell graph.

    The estimator is the ratio of the caught attacks to the counted attacks pooled over the keys,
    ``p_i = Σ_k c_ik / Σ_k n_ik``. The attacks of one patrol are not independent, the keys are: the
    standard error treats each key as a cluster (the ratio estimator's linearised variance),
    ``se_i² = K / (K − 1) · Σ_k (c_ik − p_i n_ik)² / (Σ_k n_ik)²``, and the interval is
    ``p_i ± 1.96 se_i`` clipped to [0, 1]. A place no key attacked gets 0 (never defended)."""
    t = v.real("tau", tau, positive=True)
    if len(runs) < 2:
        raise v.ParameterError(f"invalid runs: {len(runs)} patrols; expected >= 2 independent keys")
    n = runs[0].graph.n
    if any(r.graph.n != n for r in runs):
        raise v.ParameterError("invalid runs: the patrols are on different cell graphs")
    c = np.zeros((len(runs), n))
    m = np.zeros((len(runs), n))
    for k, r in enumerate(runs):
        c[k], m[k] = capture_counts(r, t)
    K = len(runs)
    tot = m.sum(axis=0)
    p = np.divide(c.sum(axis=0), tot, out=np.zeros(n), where=tot > 0)
    resid = ((c - p * m) ** 2).sum(axis=0)
    se = np.sqrt(np.divide(K / (K - 1) * resid, tot**2, out=np.zeros(n), where=tot > 0))
    return CaptureOverKeys(tau=t, keys=K, p=p, se=se, lo=np.clip(p - 1.96 * se, 0, 1),
                           hi=np.clip(p + 1.96 * se, 0, 1))  # fmt: skip


def _last_leave(vs: Visits) -> np.ndarray:
    out = np.full(vs.graph.n, -np.inf)
    np.maximum.at(out, vs.node, vs.leave)
    return out


# The informed predictor ---------------------------------------------------------------------------


def _samples(ws: Workplace, path: Any, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    from .metrics import resample

    s = resample(path, spacing)
    cells = ws.cell_indices(s)
    step = np.diff(s, axis=0)
    ang = np.arctan2(step[:, 1], step[:, 0])
    sector = np.floor((ang + np.pi) / (2 * np.pi) * SECTORS).astype(np.int64) % SECTORS
    return cells, np.concatenate([[0], sector])


def _mode(values: np.ndarray) -> int:
    u, c = np.unique(values, return_counts=True)
    return int(u[np.argmax(c)])


@dataclass(frozen=True)
class PredictorRates:
    """Hit rates of the informed predictor's two models and their better one."""

    aligned: float
    state: float
    predictions: int

    @property
    def best(self) -> float:
        return max(self.aligned, self.state)


def informed_predictor(
    ws: Workplace,
    path: Any,
    references: Sequence[Any],
    horizon: float,
    *,
    spacing: float | None = None,
) -> PredictorRates:
    """The informed predictor's hit rates on ``path`` guessing the cell ``horizon`` of path
    length ahead, from ``references`` (the planner's paths with other keys; see the module
    documentation). ``spacing`` defaults to a quarter cell."""
    d = v.real("spacing", spacing, positive=True) if spacing is not None else ws.cell / 4
    hz = v.real("horizon", horizon, positive=True)
    if len(references) == 0:
        raise v.ParameterError("invalid references: expected at least one path")
    m = max(1, round(hz / d))
    cells, sector = _samples(ws, path, d)
    refs = [_samples(ws, r, d) for r in references]
    n = len(cells)
    ts = np.arange(0, n - m)
    if len(ts) == 0:
        return PredictorRates(0.0, 0.0, 0)
    # State model: (cell, sector) -> most frequent cell m samples later, over every reference.
    nx_all = ws.shape[0] * ws.shape[1] + 1
    codes, later = [], []
    for rc, rs in refs:
        if len(rc) > m:
            codes.append(rc[:-m] * SECTORS + rs[:-m])
            later.append(rc[m:])
    table: dict[int, int] = {}
    if codes:
        code = np.concatenate(codes)
        nxt = np.concatenate(later)
        pair = code * nx_all + (nxt + 1)
        u, cnt = np.unique(pair, return_counts=True)
        uc = u // nx_all
        # For each code, the pair with the largest count (ties: the smallest cell).
        order = np.lexsort((-cnt, uc))
        firsts = order[np.concatenate([[True], uc[order][1:] != uc[order][:-1]])]
        table = dict(zip(uc[firsts].tolist(), (u[firsts] % nx_all - 1).tolist(), strict=True))
    cur_code = cells * SECTORS + sector
    state_pred = np.array([table.get(int(c), int(cells[i])) for i, c in enumerate(cur_code[ts])])
    state = float(np.mean(state_pred == cells[ts + m]))
    # Aligned model: references at the same path length.
    width = max(len(rc) for rc, _ in refs)
    grid = np.full((len(refs), width), -2, dtype=np.int64)
    for i, (rc, _) in enumerate(refs):
        grid[i, : len(rc)] = rc
    hits = 0
    for t in ts.tolist():
        if t + m >= width:
            hits += 0
            continue
        now, nxt_col = grid[:, t], grid[:, t + m]
        ok = nxt_col != -2
        same = ok & (now == cells[t])
        pool = nxt_col[same] if same.any() else nxt_col[ok]
        if len(pool) and _mode(pool) == cells[t + m]:
            hits += 1
    return PredictorRates(hits / len(ts), state, len(ts))


def stackelberg_capture(vis: Visits, tau: float, *, min_samples: int = 1) -> tuple[float, int, int]:
    """The Stackelberg intruder on a path: it knows the robot's current cell ``j`` and, the moment
    the robot enters ``j``, attacks another place ``i`` for ``tau``; it is caught if the robot
    enters ``i`` within ``tau``. Returns ``(capture, j, i)`` for the pair the intruder likes best
    (the smallest share of caught attacks over the pairs with at least ``min_samples`` attacks;
    an attack with less than ``tau`` of the path left is not counted). Costs ``places² · visits``:
    meant for small workplaces."""
    t = v.real("tau", tau, positive=True)
    n = vis.graph.n
    enters = [np.sort(vis.enter[vis.node == i]) for i in range(n)]
    best, bj, bi = 1.0, -1, -1
    for j in range(n):
        tj = enters[j][enters[j] <= vis.duration - t]
        if len(tj) < min_samples:
            continue
        for i in range(n):
            if i == j:
                continue
            e = enters[i]
            k = np.searchsorted(e, tj, side="right")
            nxt = np.where(k < len(e), e[np.minimum(k, len(e) - 1)], np.inf)
            cap = float(np.mean(nxt - tj <= t))
            if cap < best:
                best, bj, bi = cap, j, i
    return best, bj, bi
