"""Algorithm 1 in full: a numba kernel (what a competent user writes in an afternoon) against the
package's fast mode, side by side in one process, at 1 and 2 threads. Prints times and ratios.

    python benches/compare_numba.py [--step 0.1] [--repeat 3] [--simd avx2|avx512|scalar]

The numba peer integrates the paper's robot (Heun, h = 0.1, Arnold A = 1, B = C = 0.5, v = 1,
heading z) with a polynomial sincos (Cody-Waite reduction by pi/2, the fdlibm kernels) over
structure-of-arrays lanes of 16 starts, ``prange`` over the blocks, keeps each block's positions
and bins every horizon's Map into a per-lane grid (the workload of docs/conventions.md#candidates:
10,201 starts x 1,900 steps, 12 coverages each). Its records are not expected to equal the
package's bit for bit (another sincos, chaos); their number is printed beside the package's as a
sanity check. ``--simd`` sets ``ARNOLD_SIMD`` for the package before it is imported (the path
fast mode uses; default: the detected one); ``--simd avx2`` also compiles the numba peer for a
Haswell (``NUMBA_CPU_NAME=haswell``: AVX2 and FMA, no AVX-512), so on an AVX-512 machine both
sides run what an AVX2-only machine would (a ``NUMBA_CPU_NAME`` already set is kept). numba is in
the ``bench`` extra
(``pip install 'numba==0.68.1'``); without it the script prints one line and exits 0.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

LANES = 16


def build_numba():
    import numba
    from numba import njit, prange

    # fdlibm's __kernel_sin / __kernel_cos coefficients; pi/2 split in three for the reduction.
    s1, s2, s3 = (
        -1.66666666666666324348e-01,
        8.33333333332248946124e-03,
        -1.98412698298579493134e-04,
    )
    s4, s5, s6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
    c1, c2, c3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
    c4, c5, c6 = (
        -2.75573143513906633035e-07,
        2.08757232129817482790e-09,
        -1.13596475577881948265e-11,
    )
    p1, p2, p3 = 1.57079632673412561417e00, 6.07710050650619224932e-11, 2.02226624879595063154e-21
    inv = 6.36619772367581382433e-01

    @njit(inline="always", fastmath=True)
    def sincos(x):
        q = np.floor(x * inv + 0.5)
        r = ((x - q * p1) - q * p2) - q * p3
        z = r * r
        s = r + r * z * (s1 + z * (s2 + z * (s3 + z * (s4 + z * (s5 + z * s6)))))
        c = 1.0 - 0.5 * z + z * z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * (c5 + z * c6)))))
        # branch-free quadrant (selects, so the lane loops vectorise): swap for odd k, then
        # the signs of quadrants 2-3 (sin) and 1-2 (cos)
        k = np.int64(q) & 3
        odd = (k & 1) == 1
        sn = c if odd else s
        cs = s if odd else c
        sn = -sn if k >= 2 else sn
        cs = -cs if (k == 1 or k == 2) else cs
        return sn, cs

    @njit(fastmath=True, parallel=True, cache=True)
    def algorithm1(sx, sy, horizons, threshold, w, h, cell, nx, ny):
        a, b, c, v, dt = 1.0, 0.5, 0.5, 1.0, 0.1
        n_max = horizons.max()
        n_start = sx.shape[0]
        n_blocks = (n_start + LANES - 1) // LANES
        nh = horizons.shape[0]
        cov = np.zeros((n_start, nh))
        for blk in prange(n_blocks):
            lo = blk * LANES
            m = min(LANES, n_start - lo)
            x = np.zeros(LANES)
            y = np.zeros(LANES)
            z = np.zeros(LANES)
            px = np.zeros(LANES)
            py = np.zeros(LANES)
            for ln in range(m):
                x[ln] = sx[lo + ln]
                y[ln] = sy[lo + ln]
                px[ln] = sx[lo + ln]
                py[ln] = sy[lo + ln]
            posx = np.empty((n_max + 1, LANES))
            posy = np.empty((n_max + 1, LANES))
            posx[0, :] = px
            posy[0, :] = py
            k1 = np.empty((5, LANES))
            for i in range(1, n_max + 1):
                for ln in range(LANES):
                    sxl, cxl = sincos(x[ln])
                    syl, cyl = sincos(y[ln])
                    szl, czl = sincos(z[ln])
                    k1[0, ln] = dt * (a * szl + c * cyl)
                    k1[1, ln] = dt * (b * sxl + a * czl)
                    k1[2, ln] = dt * (c * syl + b * cxl)
                    k1[3, ln] = dt * (v * czl)
                    k1[4, ln] = dt * (v * szl)
                for ln in range(LANES):
                    sxl, cxl = sincos(x[ln] + k1[0, ln])
                    syl, cyl = sincos(y[ln] + k1[1, ln])
                    szl, czl = sincos(z[ln] + k1[2, ln])
                    x[ln] += (k1[0, ln] + dt * (a * szl + c * cyl)) * 0.5
                    y[ln] += (k1[1, ln] + dt * (b * sxl + a * czl)) * 0.5
                    z[ln] += (k1[2, ln] + dt * (c * syl + b * cxl)) * 0.5
                    px[ln] += (k1[3, ln] + dt * (v * czl)) * 0.5
                    py[ln] += (k1[4, ln] + dt * (v * szl)) * 0.5
                posx[i, :] = px
                posy[i, :] = py
            seen = np.zeros(nx * ny, dtype=np.int32)
            stamp = 0
            for ln in range(m):
                for j in range(nh):
                    n = horizons[j]
                    x0, x1, y0, y1 = posx[0, ln], posx[0, ln], posy[0, ln], posy[0, ln]
                    for i in range(1, n + 1):
                        x0 = min(x0, posx[i, ln])
                        x1 = max(x1, posx[i, ln])
                        y0 = min(y0, posy[i, ln])
                        y1 = max(y1, posy[i, ln])
                    fx = w / (x1 - x0) / cell if x1 > x0 else 0.0
                    fy = h / (y1 - y0) / cell if y1 > y0 else 0.0
                    stamp += 1
                    count = 0
                    for i in range(n + 1):
                        ix = min(int((posx[i, ln] - x0) * fx) if x1 > x0 else nx // 2, nx - 1)
                        iy = min(int((posy[i, ln] - y0) * fy) if y1 > y0 else ny // 2, ny - 1)
                        q = iy * nx + ix
                        if seen[q] != stamp:
                            seen[q] = stamp
                            count += 1
                    cov[lo + ln, j] = count / (nx * ny)
        keep = cov[:, 0] >= threshold
        return cov, keep

    return numba, algorithm1


def timed(fn, repeat):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--step", type=float, default=0.1, help="start grid step (paper: 0.1)")
    ap.add_argument("--repeat", type=int, default=3, help="best of N for every run")
    ap.add_argument("--simd", choices=["avx2", "avx512", "scalar"], default=None,
                    help="the package's fast-mode path (ARNOLD_SIMD), set before import")  # fmt: skip
    a = ap.parse_args()
    if a.simd:
        os.environ["ARNOLD_SIMD"] = a.simd
    if a.simd == "avx2":
        os.environ.setdefault("NUMBA_CPU_NAME", "haswell")  # read when numba is imported
    import arnold_ccpp as ac

    try:
        numba, algorithm1 = build_numba()
    except ImportError:
        print("compare_numba: numba is not installed (pip install 'numba==0.68.1'); skipped")
        return
    cpu = next((ln.split(":", 1)[1].strip() for ln in open("/proc/cpuinfo")
                if ln.startswith("model name")), platform.processor())  # fmt: skip
    print(f"machine: {cpu}, {os.cpu_count()} cores; numba {numba.__version__}; "
          f"NUMBA_CPU_NAME={os.environ.get('NUMBA_CPU_NAME', 'host')}; "
          f"arnold-ccpp {ac.__version__}; ARNOLD_SIMD={os.environ.get('ARNOLD_SIMD', 'unset')}; "
          f"step={a.step} repeat={a.repeat}")  # fmt: skip
    ws = ac.Workplace()
    starts = ac.start_grid(0.0, 10.0, a.step)
    horizons = np.array(ac.PAPER_HORIZONS, dtype=np.int64)
    sx, sy = np.ascontiguousarray(starts[:, 0]), np.ascontiguousarray(starts[:, 1])
    t0 = time.perf_counter()
    algorithm1(sx[:LANES], sy[:LANES], horizons, 0.40, 20.0, 20.0, 1.0, 20, 20)
    print(f"numba compile: {time.perf_counter() - t0:.1f} s (not timed below)")
    robot = ac.ChaoticRobot(mode="fast")
    print(f"{'threads':>7} {'numba s':>9} {'package s':>10} {'numba / package':>16} "
          f"{'numba kept':>11} {'package kept':>13}")  # fmt: skip
    for threads in (1, 2):
        numba.set_num_threads(threads)
        t_nb, (cov, keep) = timed(lambda: algorithm1(sx, sy, horizons, 0.40, 20.0, 20.0, 1.0,
                                                     20, 20), a.repeat)  # fmt: skip
        t_ac, c = timed(lambda th=threads: ac.build_candidates(ws, robot, starts, list(horizons),
                                                               0.40, threads=th), a.repeat)  # fmt: skip
        kept = len(np.unique(np.asarray(c.starts), axis=0))
        print(f"{threads:7d} {t_nb:9.3f} {t_ac:10.3f} {t_nb / t_ac:15.2f}x "
              f"{int(keep.sum()):11d} {kept:13d}", flush=True)  # fmt: skip
    sys.stdout.flush()


if __name__ == "__main__":
    main()
