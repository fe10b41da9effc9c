"""Patrols against the field's baselines: idleness, the local intruder and the informed predictor.

For the 20 x 20 rectangle (cell 1) and each shipped map (cell 0.5 m, robot radius 0.2 m), from
the workplace's default start: T is the time of one sweep pass at the same speed. Rows:

- sweep back and forth: the sweep from each pass's end (on a rectangle it runs back along its
  lanes);
- greedy without a key, and keyed greedy (``--keys`` keys), each pass to 100 %;
- the uniform random walk, the maximum-entropy chain (Sinkhorn) and MERW on the cell graph, for
  as long as the keyed patrol, from the start's cell (one cell per unit of path length).

Columns (docs/patrol.md defines each): pass length / T (median, max), worst idleness / T, average
idleness / T, the local intruder caught within T/2 (worst place / 10th percentile) and within T
(worst place), the informed predictor at Δ = 2 and Δ = 20 (the keyed greedy's from ``--refs``
other keys' patrols over its first two passes; the chains' in closed form), the
constant-velocity adversary at Δ = 2 on the same path, seconds per keyed pass, places never
visited.

    python benches/bench_patrol.py --pass-table [--passes 10] [--keys 2] [--refs 8] [--maps NAME ...]
    python benches/bench_patrol.py --stackelberg

By default (no --pass-table) it prints the front of the ages strategy: for the rectangle and each
shipped map (``--maps``; ``--rect-only`` for the rectangle alone), patrols of ``--duration`` T
with ``--keys`` independent keys at each ``--surprise`` setting, beside the sweep driven back and
forth, the pass patrol (same keys) and the three chains; worst idleness (median over keys, and
the largest), average idleness, the local intruder caught within T/2 estimated over the keys
(:func:`arnold_ccpp.surveillance.capture_over_keys`: worst place with its 95 % interval, 10th
percentile), and a priority-4 block's mean gap over the others'; the figure (``--figure``) is the
front, worst idleness against capture.

    python benches/bench_patrol.py [--duration 3] [--keys 8] [--surprise 0 0.33 0.67 1] [--figure docs/patrol_front.png]
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
import time
from typing import Any

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp import metrics, surveillance
from arnold_ccpp.patrol import patrol as run_patrol

ROOT = os.path.join(os.path.dirname(__file__), "..")


def greedy() -> Any:
    return ac.Greedy()


class _Sweep:
    """The sweep as a patrol's planner: each pass from the previous pass's end, without a key."""

    name = "sweep"

    def params(self) -> dict[str, Any]:
        return ac.Sweep().params()

    def plan(self, ws: Any, start: Any, target: float, *, key: Any = None) -> Any:
        return ac.Sweep().plan(ws, start, target)


def workplaces(names: list[str] | None) -> list[tuple[str, Any]]:
    out = [("rectangle 20 x 20", ac.Workplace(20.0, 20.0, 1.0))]
    for y in sorted(glob.glob(os.path.join(ROOT, "tests/data/maps/**/map.yaml"), recursive=True)):
        name = os.path.basename(os.path.dirname(y))
        if names and name not in names:
            continue
        out.append((name, ac.Workplace.from_ros_map(y, cell=0.5, robot_radius=0.2)))
    return out


def row(name: str, ws: Any, path: np.ndarray, T: float, graph: Any, **extra: Any) -> dict[str, Any]:
    m = surveillance.measure(ws, path, taus=(T / 2, T), graph=graph)
    spacing = ws.cell / 4
    cv, _, _ = metrics.hit_rates(ws, metrics.resample(path, spacing), round(2.0 / spacing))
    return {
        "planner": name,
        "worst": m.worst_idleness / T,
        "average": m.average_idleness / T,
        "c2_worst": m.capture_worst(T / 2),
        "c2_p10": m.capture_p10(T / 2),
        "c1_worst": m.capture_worst(T),
        "cv2": cv,
        "unvisited": m.unvisited,
        "collisions": len(ws.collisions(path)) if isinstance(ws, ac.MapWorkplace) else 0,
        "_measures": m,
        "_path": path,
        **extra,
    }


def fmt(x: Any, pct: bool = False) -> str:
    if x is None:
        return "–"
    if isinstance(x, str):
        return x
    return f"{100 * x:.1f} %" if pct else f"{x:.2f}"


def bench(label: str, ws: Any, args: argparse.Namespace) -> list[dict[str, Any]]:
    start = ws.default_start()
    graph = surveillance.cell_graph(ws, start)
    sweep = _Sweep().plan(ws, start, 1.0)
    T = float(sweep.path_length)
    rows = []
    sw = run_patrol(ws, _Sweep(), start, key=None, passes=args.passes, strategy="passes")
    lens = [p.path_length / T for p in sw.passes]
    rows.append(row("sweep back and forth", ws, sw.path, T, graph, pass_len=lens,
                    pred2=1.0, pred20=1.0))  # fmt: skip
    un = run_patrol(ws, greedy(), start, key=None, passes=args.passes, strategy="passes")
    rows.append(row("greedy, no key", ws, un.path, T, graph,
                    pass_len=[p.path_length / T for p in un.passes], pred2=1.0, pred20=1.0))  # fmt: skip
    refs = [
        run_patrol(ws, greedy(), start, key=f"reference {r}", passes=2, strategy="passes").path
        for r in range(args.refs)
    ]
    keyed_dur = []
    for k in range(args.keys):
        t0 = time.perf_counter()
        p = run_patrol(
            ws, greedy(), start, key=f"bench key {k}", passes=args.passes, strategy="passes"
        )
        per_pass = (time.perf_counter() - t0) / args.passes
        head = p.path[: p.passes[2].first_index + 1] if len(p.passes) > 2 else p.path
        p2 = surveillance.informed_predictor(ws, head, refs, 2.0)
        p20 = surveillance.informed_predictor(ws, head, refs, 20.0)
        rows.append(row(f"keyed greedy ({k + 1})", ws, p.path, T, graph,
                        pass_len=[q.path_length / T for q in p.passes], pred2=p2.best,
                        pred20=p20.best, plan_s=per_pass))  # fmt: skip
        keyed_dur.append(p.duration)
    steps = int(np.median(keyed_dur) * ac.ChaoticRobot().speed / ws.cell)
    # The chains walk the places connected to the start's cell by shared edges (on a map a few
    # reachable cells may touch the rest only at a corner); the other places count as unvisited.
    s0 = int(graph.node_of(ws.cell_indices(np.array([start])))[0])
    comp = graph.component(s0)
    s0 = int(comp.node_of(ws.cell_indices(np.array([start])))[0])
    for name, make in (("uniform random walk", surveillance.random_walk_chain),
                       ("max-entropy chain (Sinkhorn)", surveillance.max_entropy_chain),
                       ("MERW", surveillance.merw_chain)):  # fmt: skip
        P = make(comp.adjacency)
        walk = surveillance.chain_walk(P, s0, steps, np.random.default_rng(2019))
        # A self-loop holds the robot in place, which a path (time = length / speed) cannot
        # show: the path is the chain's moves.
        moves = walk[np.concatenate([[True], walk[1:] != walk[:-1]])]
        path = surveillance.chain_path(comp, moves)
        cm = surveillance.chain_measures(P, lookaheads=(round(2 / ws.cell), round(20 / ws.cell)))
        rows.append(row(name, ws, path, T, graph, pass_len=None,
                        pred2=cm.predictor[round(2 / ws.cell)],
                        pred20=cm.predictor[round(20 / ws.cell)]))  # fmt: skip
    print(f"\n### {label}: {graph.n} places, T = {T:.1f}, {args.passes} passes\n")
    print("| planner | pass length / T (median, max) | worst idleness / T | average idleness / T "
          "| caught within T/2, worst / p10 | within T, worst | informed Δ=2 | informed Δ=20 "
          "| constant velocity Δ=2 | s per pass | unvisited | collisions |")  # fmt: skip
    print("|---" * 12 + "|")
    for r in rows:
        pl = r["pass_len"]
        pls = "–" if pl is None else f"{np.median(pl):.2f}, {max(pl):.2f}"
        print(f"| {r['planner']} | {pls} | {fmt(r['worst'])} | {fmt(r['average'])} | "
              f"{fmt(r['c2_worst'])} / {fmt(r['c2_p10'])} | {fmt(r['c1_worst'])} | "
              f"{fmt(r['pred2'], True)} | {fmt(r['pred20'], True)} | {fmt(r['cv2'], True)} | "
              f"{fmt(r.get('plan_s'))} | {r['unvisited']} | {r['collisions']} |")  # fmt: skip
    sys.stdout.flush()
    if args.figure and label.startswith("rectangle"):
        figure(ws, rows, T, graph, args.figure)
    return rows


def figure(ws: Any, rows: list[dict[str, Any]], T: float, graph: Any, out: str) -> None:
    """The worst and the mean wait of every place, in T, for three patrols."""
    from matplotlib.figure import Figure

    pick = [r for r in rows if r["planner"] in
            ("sweep back and forth", "keyed greedy (1)", "max-entropy chain (Sinkhorn)")]  # fmt: skip
    fig = Figure(figsize=(12.0, 7.4))
    axes = fig.subplots(2, len(pick))
    for j, r in enumerate(pick):
        m = r["_measures"]
        for i, (values, what, vmax) in enumerate(((m.worst_gap, "worst wait", 4.0),
                                                  (m.mean_wait, "mean wait", 1.5))):  # fmt: skip
            grid = np.full(graph.shape[0] * graph.shape[1], np.nan)
            grid[graph.cells] = values / T
            ax = axes[i, j]
            im = ax.imshow(grid.reshape(graph.shape), origin="lower", cmap="magma_r", vmin=0,
                           vmax=vmax, extent=(0, ws.width, 0, ws.height))  # fmt: skip
            ax.set_title(f"{r['planner']}: {what}\n(max {np.nanmax(grid):.2f} T)", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
            if j == len(pick) - 1:
                fig.colorbar(im, ax=ax, label=f"{what} / T")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"\nwrote {out}")


def stackelberg(args: argparse.Namespace) -> None:
    """The intruder who knows the robot's current cell, on the 10 x 10 rectangle: the patrols'
    worst pair measured on their paths, the chains' in closed form (one step per cell)."""
    ws = ac.Workplace(10.0, 10.0, 1.0)
    start = ws.default_start()
    graph = surveillance.cell_graph(ws)
    T = float(ac.Sweep().plan(ws, start, 1.0).path_length)
    taus = (T / 2, T)
    print(f"\n### Stackelberg intruder, 10 x 10 rectangle: T = {T:.1f}, {args.passes} passes\n")
    print("| planner | caught within T/2 (worst pair) | within T (worst pair) | how |")
    print("|---|---|---|---|")
    runs = [("sweep back and forth", _Sweep(), None), ("greedy, no key", greedy(), None),
            ("keyed greedy", greedy(), "stackelberg key")]  # fmt: skip
    for name, planner, key in runs:
        p = run_patrol(ws, planner, start, key=key, passes=args.passes, strategy="passes")
        vis = p.visits(ws)
        caps = [surveillance.stackelberg_capture(vis, t)[0] for t in taus]
        print(f"| {name} | {caps[0]:.2f} | {caps[1]:.2f} | measured on the path |")
    for name, make in (("uniform random walk", surveillance.random_walk_chain),
                       ("max-entropy chain (Sinkhorn)", surveillance.max_entropy_chain),
                       ("MERW", surveillance.merw_chain)):  # fmt: skip
        cm = surveillance.chain_measures(make(graph.adjacency), taus=[round(t) for t in taus])
        caps = [cm.capture_stackelberg[round(t)] for t in taus]
        print(f"| {name} | {caps[0]:.2f} | {caps[1]:.2f} | closed form |")


def _chain_runs(ws: Any, graph: Any, start: Any, steps: int) -> list[tuple[str, Any, Any]]:
    """The three chains' paths over ``steps`` moves from the start's cell (see :func:`bench`), with
    their informed predictor at Δ = 2 and 20 in closed form."""
    s0 = int(graph.node_of(ws.cell_indices(np.array([start])))[0])
    comp = graph.component(s0)
    s0 = int(comp.node_of(ws.cell_indices(np.array([start])))[0])
    out = []
    for name, make in (("uniform random walk", surveillance.random_walk_chain),
                       ("max-entropy chain (Sinkhorn)", surveillance.max_entropy_chain),
                       ("MERW", surveillance.merw_chain)):  # fmt: skip
        P = make(comp.adjacency)
        walk = surveillance.chain_walk(P, s0, steps, np.random.default_rng(2019))
        moves = walk[np.concatenate([[True], walk[1:] != walk[:-1]])]
        la = (round(2 / ws.cell), round(20 / ws.cell))
        cm = surveillance.chain_measures(P, lookaheads=la)
        out.append((name, surveillance.chain_path(comp, moves), tuple(cm.predictor[x] for x in la)))
    return out


def front(label: str, ws: Any, args: argparse.Namespace) -> list[dict[str, Any]]:
    """The ages strategy's table and front on ``ws`` (see the module documentation)."""
    start = ws.default_start()
    graph = surveillance.cell_graph(ws, start)
    T = float(_Sweep().plan(ws, start, 1.0).path_length)
    dur = args.duration * T
    rows: list[dict[str, Any]] = []

    spacing = ws.cell / 4

    def add(name: str, runs: list[Any], secs: float | None, pred: Any = None) -> None:
        ms = [surveillance.measure(ws, r, taus=(T / 2,), graph=graph) for r in runs]
        vis = [surveillance.visits(ws, r, graph=graph) for r in runs]
        worst = [m.worst_idleness / T for m in ms]
        cap = surveillance.capture_over_keys(vis, T / 2) if len(runs) > 1 else None
        m0 = ms[0]
        cv, _, _ = metrics.hit_rates(ws, metrics.resample(runs[0], spacing), round(2.0 / spacing))
        if pred is None and len(runs) > 1:
            # The informed predictor on the first key's first 2 T, from the other keys' patrols.
            head = runs[0][: int(np.searchsorted(metrics.cumulative_length(runs[0]), 2 * T)) + 1]
            pred = tuple(surveillance.informed_predictor(ws, head, runs[1:], h).best
                         for h in (2.0, 20.0))  # fmt: skip
        rows.append({
            "pred2": None if pred is None else pred[0],
            "pred20": None if pred is None else pred[1], "cv2": cv,
            "planner": name, "keys": len(runs), "worst": float(np.median(worst)),
            "worst_max": max(worst), "average": float(np.mean([m.average_idleness / T for m in ms])),
            "c2_worst": cap.worst if cap else m0.capture_worst(T / 2),
            "c2_p10": cap.p10 if cap else m0.capture_p10(T / 2),
            "c2_ci": cap.worst_interval if cap else None, "secs": secs,
            "unvisited": max(m.unvisited for m in ms),
            "collisions": sum(len(ws.collisions(r)) for r in runs)
            if isinstance(ws, ac.MapWorkplace) else 0,
        })  # fmt: skip

    sw = run_patrol(ws, _Sweep(), start, key=None, duration=dur, strategy="passes")
    add("sweep back and forth", [sw.path], None, (1.0, 1.0))
    steps = int(dur * ac.ChaoticRobot().speed / ws.cell)
    for name, path, pred in _chain_runs(ws, graph, start, steps):
        add(name, [path], None, pred)
    settings: list[tuple[str, str, float]] = [("pass patrol (keyed)", "passes", 0.0)]
    settings += [(f"ages, surprise {x:g}", "ages", x) for x in args.surprise]
    for name, strategy, x in settings:
        t0 = time.perf_counter()
        runs = [run_patrol(ws, greedy(), start, key=f"front key {k}", duration=dur,
                           strategy=strategy, surprise=x).path for k in range(args.keys)]  # fmt: skip
        add(name, runs, (time.perf_counter() - t0) / args.keys)
    # A priority-4 block: the places in the top-left quarter-by-quarter of the grid (on a map,
    # those of them that are places; skipped if none).
    ny, nx = graph.shape
    prio = np.ones((ny, nx))
    prio[ny - max(ny // 4, 1) :, : max(nx // 4, 1)] = 4.0
    hot = prio.reshape(-1)[graph.cells] == 4.0
    ratios, waits = [], []
    for k in range(min(args.keys, args.priority_keys) if hot.any() else 0):
        p = run_patrol(ws, greedy(), start, key=f"priority key {k}", duration=dur, priority=prio)
        gaps = p.visits(ws, graph=graph).gaps()
        mean = [np.mean(np.concatenate([gaps[i] for i in np.flatnonzero(sel)]))
                for sel in (hot, ~hot)]  # fmt: skip
        ratios.append(mean[0] / mean[1])
        mw = np.asarray(surveillance.measure(ws, p.path, graph=graph).mean_wait)
        waits.append(float(mw[hot].mean() / mw[~hot].mean()))
    print(
        f"\n### {label}: {graph.n} places, T = {T:.1f} (one sweep pass), patrols of "
        f"{args.duration:g} T, {args.keys} keys per keyed row\n"
    )
    print(
        "| planner | keys | worst idleness / T (median, max) | average idleness / T | caught "
        "within T/2: worst place [95 % CI] / p10 | informed Δ=2 | informed Δ=20 | constant "
        "velocity Δ=2 | s per patrol | unvisited | collisions |"
    )
    print("|---" * 11 + "|")
    for r in rows:
        ci = "" if r["c2_ci"] is None else f" [{r['c2_ci'][0]:.2f}, {r['c2_ci'][1]:.2f}]"
        print(f"| {r['planner']} | {r['keys']} | {r['worst']:.2f}, {r['worst_max']:.2f} | "
              f"{r['average']:.3f} | {r['c2_worst']:.3f}{ci} / {r['c2_p10']:.3f} | "
              f"{fmt(r['pred2'], True)} | {fmt(r['pred20'], True)} | {fmt(r['cv2'], True)} | "
              f"{fmt(r['secs'])} | {r['unvisited']} | {r['collisions']} |")  # fmt: skip
    print(
        f"\npriority-4 block ({int(hot.sum())} places), ages surprise 0, {len(ratios)} keys: "
        f"mean gap / the others' = {', '.join(f'{x:.2f}' for x in ratios)}; mean wait (time-"
        f"averaged idleness) / the others' = {', '.join(f'{x:.2f}' for x in waits)}"
    )
    sys.stdout.flush()
    return rows


def front_figure(fronts: list[tuple[str, list[dict[str, Any]]]], out: str) -> None:
    """Worst idleness against capture within T/2 (worst place, p10), one panel per workplace."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5.0 * len(fronts), 4.2))
    axes = np.atleast_1d(fig.subplots(1, len(fronts)))
    for ax, (label, rows) in zip(axes, fronts, strict=True):
        ages = [r for r in rows if r["planner"].startswith("ages")]
        for what, mark in (("c2_worst", "o"), ("c2_p10", "s")):
            ax.plot([r["worst"] for r in ages], [r[what] for r in ages], mark + "-",
                    label=f"ages ({'worst place' if what == 'c2_worst' else 'p10'})")  # fmt: skip
        for r in rows:
            if not r["planner"].startswith("ages"):
                ax.plot(r["worst"], r["c2_worst"], "kx")
                ax.annotate(r["planner"], (r["worst"], r["c2_worst"]), fontsize=7)
        ax.set_xlabel("worst idleness / T (median over keys)")
        ax.set_ylabel("caught within T/2")
        ax.set_title(label, fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"\nwrote {out}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--pass-table",
        action="store_true",
        help="the pass patrol's table against the baselines (the earlier bench)",
    )
    ap.add_argument("--duration", type=float, default=3.0, help="front: patrol length in T")
    ap.add_argument("--surprise", type=float, nargs="*", default=[0.0, 0.33, 0.67, 1.0])
    ap.add_argument("--rect-only", action="store_true", help="front: the rectangle only")
    ap.add_argument("--passes", type=int, default=10)
    ap.add_argument("--keys", type=int, default=2)
    ap.add_argument("--priority-keys", type=int, default=4,
                    help="front: keys of the priority-4 block's patrols (at most --keys)")  # fmt: skip
    ap.add_argument("--refs", type=int, default=8)
    ap.add_argument("--maps", nargs="*", default=None, help="map names (default: all)")
    ap.add_argument("--no-rectangle", action="store_true")
    ap.add_argument("--figure", default=None, help="write the rectangle's wait maps here (PNG)")
    ap.add_argument("--stackelberg", action="store_true",
                    help="only the intruder who knows the robot's cell, on 10 x 10")  # fmt: skip
    args = ap.parse_args()
    if args.stackelberg:
        stackelberg(args)
        return
    if not args.pass_table:
        import platform

        print(f"arnold-ccpp {ac.__version__}, {platform.processor() or platform.machine()}; "
              f"{' '.join(sys.argv[1:]) or 'defaults'}")  # fmt: skip
        keys = args.keys
        args.keys = keys if "--keys" in sys.argv else 8
        fronts = []
        for label, ws in workplaces(args.maps):
            if args.rect_only and not label.startswith("rectangle"):
                continue
            if args.no_rectangle and label.startswith("rectangle"):
                continue
            fronts.append((label, front(label, ws, args)))
        if args.figure:
            front_figure(fronts, args.figure)
        return
    for label, ws in workplaces(args.maps):
        if args.no_rectangle and label.startswith("rectangle"):
            continue
        bench(label, ws, args)


if __name__ == "__main__":
    main()
