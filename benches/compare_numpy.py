"""Algorithm 1 in full: a NumPy implementation vectorised across all starts against the package,
side by side in one process, on this machine. Prints a table of times and ratios.

    python benches/compare_numpy.py            # the paper's workload: 10,201 starts x 1,900 steps
    python benches/compare_numpy.py --step 0.5 # a smaller grid (441 starts)

The NumPy version follows Algorithm 1 (docs/conventions.md#candidates) with the operation order of
the package's exact mode, so its records must equal the exact mode's bit for bit (checked and
printed).
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import arnold_ccpp as ac


def numpy_algorithm1(starts, horizons, threshold, w=20.0, h=20.0, cell=1.0, chunk=2048):
    """Records (start index, n, coverage) of Algorithm 1; integration vectorised over starts."""
    a, b, c, v, dt = 1.0, 0.5, 0.5, 1.0, 0.1
    nx, ny = int(round(w / cell)), int(round(h / cell))
    n_max = max(horizons)
    out = []
    for lo in range(0, len(starts), chunk):
        st = starts[lo : lo + chunk]
        k = len(st)
        s = np.zeros((5, k))
        s[0], s[1], s[3], s[4] = st[:, 0], st[:, 1], st[:, 0], st[:, 1]
        pos = np.empty((n_max + 1, 2, k))
        pos[0] = s[3:5]

        def f(u):
            x, y, z = u[0], u[1], u[2]
            return np.stack(
                [
                    a * np.sin(z) + c * np.cos(y),
                    b * np.sin(x) + a * np.cos(z),
                    c * np.sin(y) + b * np.cos(x),
                    v * np.cos(z),
                    v * np.sin(z),
                ]
            )

        for i in range(1, n_max + 1):
            k1 = dt * f(s)
            k2 = dt * f(s + k1)
            s = s + (k1 + k2) / 2.0
            pos[i] = s[3:5]
        keep = np.ones(k, dtype=bool)
        for j, n in enumerate(horizons):
            p = pos[: n + 1]
            lo_, hi_ = p.min(axis=0), p.max(axis=0)
            span = hi_ - lo_
            mapped = (p - lo_) / np.where(span > 0, span, 1.0) * np.array([w, h])[:, None]
            mapped = np.where(span > 0, mapped, np.array([w, h])[:, None] / 2.0)
            ix = np.minimum((mapped[:, 0] / cell).astype(np.int64), nx - 1)
            iy = np.minimum((mapped[:, 1] / cell).astype(np.int64), ny - 1)
            seen = np.zeros((k, nx * ny), dtype=bool)
            seen[np.arange(k)[None, :], iy * nx + ix] = True
            cov = seen.sum(axis=1) / (nx * ny)
            if j == 0:
                keep = cov >= threshold
            for q in np.flatnonzero(keep):
                out.append((lo + q, n, cov[q]))
    out.sort(key=lambda r: (r[0], r[1]))
    return out


def timed(fn, repeat=1):
    best = float("inf")
    result = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t0)
    return best, result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.1, help="start grid step (paper: 0.1)")
    ap.add_argument("--repeat", type=int, default=3, help="best of N for the package runs")
    ap.add_argument("--skip-numpy", action="store_true")
    args = ap.parse_args()
    ws = ac.Workplace()
    starts = ac.start_grid(0.0, 10.0, args.step)
    horizons = list(ac.PAPER_HORIZONS)
    steps = len(starts) * max(horizons)
    cpu = next(
        (
            ln.split(":", 1)[1].strip()
            for ln in open("/proc/cpuinfo")
            if ln.startswith("model name")
        ),
        platform.processor(),
    )
    print(
        f"machine: {cpu}, {os.cpu_count()} cores; numpy {np.__version__}; arnold-ccpp {ac.__version__}"
    )
    print(
        f"workload: {len(starts)} starts x {max(horizons)} steps ({steps / 1e6:.1f} M steps), {len(horizons)} coverages each\n"
    )
    rows = []
    if not args.skip_numpy:
        t_np, ref = timed(lambda: numpy_algorithm1(starts, horizons, 0.40))
        rows.append(("numpy, vectorised over starts", t_np))
    runs = {}
    for mode in ("exact", "fast"):
        robot = ac.ChaoticRobot(mode=mode)
        for threads in (1, 2):
            t, c = timed(
                lambda r=robot, th=threads: ac.build_candidates(
                    ws, r, starts, horizons, 0.40, threads=th
                ),
                args.repeat,
            )
            rows.append((f"arnold-ccpp {mode}, {threads} thread{'s' if threads > 1 else ''}", t))
            runs[(mode, threads)] = c
    base = rows[0][1]
    print(f"{'method':<36} {'time (s)':>9} {'starts/s':>10} {'vs numpy':>9}")
    for name, t in rows:
        print(f"{name:<36} {t:9.3f} {len(starts) / t:10.0f} {base / t:8.1f}x")
    ex, fa = runs[("exact", 1)], runs[("fast", 1)]
    print()
    if not args.skip_numpy:
        same = len(ref) == len(ex) and all(
            r[1] == n and r[2] == cv for r, n, cv in zip(ref, ex.horizons, ex.coverage, strict=True)
        )
        print(f"numpy records == exact mode records, bit for bit: {same}")
    for mode in ("exact", "fast"):
        a, b = runs[(mode, 1)], runs[(mode, 2)]
        print(
            f"{mode}: 1 thread == 2 threads bit for bit: {np.array_equal(a.coverage, b.coverage) and np.array_equal(a.mapped_starts, b.mapped_starts)}; 2-thread speed-up {rows_time(rows, mode, 1) / rows_time(rows, mode, 2):.2f}x"
        )
    # Fast vs exact: the share of (start, horizon) coverage values that differ.
    key_e = {
        (tuple(s), int(n)): cv for s, n, cv in zip(ex.starts, ex.horizons, ex.coverage, strict=True)
    }
    key_f = {
        (tuple(s), int(n)): cv for s, n, cv in zip(fa.starts, fa.horizons, fa.coverage, strict=True)
    }
    keys = key_e.keys() | key_f.keys()
    changed = sum(key_e.get(k) != key_f.get(k) for k in keys)
    print(
        f"fast vs exact: {changed} of {len(keys)} (start, horizon) coverage values differ ({100 * changed / len(keys):.3f} %)"
    )


def rows_time(rows, mode, threads):
    name = f"arnold-ccpp {mode}, {threads} thread{'s' if threads > 1 else ''}"
    return next(t for n, t in rows if n == name)


if __name__ == "__main__":
    main()
