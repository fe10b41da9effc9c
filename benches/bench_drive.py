"""Benchmark of the drive pipeline on the paper's mission (20 x 20 m, start (10, 10), 90 %).

    python benches/bench_drive.py               # default TurtleBot3 Burger, dt 0.05 s
    python benches/bench_drive.py --repeat 5

Times, best of ``--repeat``: the plan (candidates + planner, for scale), the timed trajectory
(simplification, clothoid corners, time-optimal profile, sampling) and the closed-loop tracking
simulation (Rust), beside the same tracking loop written in NumPy/Python in this file, whose
result is checked against the Rust one. Not a test: timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import arnold_ccpp as ac
from arnold_ccpp import drive as dr


def track_numpy(ref: np.ndarray, base: dr.DiffDrive, gains: tuple[float, float, float],
                start: tuple[float, float, float]) -> np.ndarray:  # fmt: skip
    """Kanayama tracking with the limits of :func:`arnold_ccpp.drive.track`, one Python step per
    row (no noise): the position after each row, float64 (K, 2)."""
    kx, ky, kt = gains
    x, y, th = start
    vp = wp = 0.0
    L, vmax = base.wheel_base, base.max_wheel_speed  # noqa: N806
    out = np.empty((len(ref), 2))
    for k in range(len(ref)):
        t, xr, yr, thr, vr, wr = ref[k]
        out[k] = (x, y)
        dx, dy = xr - x, yr - y
        s, c = math.sin(th), math.cos(th)
        ex, ey = c * dx + s * dy, -s * dx + c * dy
        eth = math.atan2(math.sin(thr - th), math.cos(thr - th))
        v = vr * math.cos(eth) + kx * ex
        w = wr + vr * (ky * ey + kt * math.sin(eth))
        m = max(abs(v - w * L / 2), abs(v + w * L / 2))
        if m > vmax:
            v, w = v * vmax / m, w * vmax / m
        dt = ref[k + 1, 0] - t if k + 1 < len(ref) else 0.0
        dv, dw = v - vp, w - wp
        f = 1.0
        if abs(dv) > base.max_accel * dt:
            f = min(f, base.max_accel * dt / abs(dv))
        if abs(dw) > base.max_angular_accel * dt:
            f = min(f, base.max_angular_accel * dt / abs(dw))
        v, w = vp + f * dv, wp + f * dw
        vp, wp = v, w
        half = 0.5 * w * dt
        sinc = 1.0 - half * half / 6.0 if abs(half) < 1e-4 else math.sin(half) / half
        chord = v * dt * sinc
        x, y = x + chord * math.cos(th + half), y + chord * math.sin(th + half)
        th += 2 * half
    return out


def best(fn, repeat: int) -> tuple[float, object]:  # type: ignore[no-untyped-def]
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--dt", type=float, default=0.05)
    args = p.parse_args()
    ws, robot = ac.Workplace(), ac.ChaoticRobot()
    t_plan, plan = best(
        lambda: ac.plan_coverage(
            ws=ws, robot=robot, start=(10.0, 10.0), target=0.90, selection="nearest"
        ),
        1,
    )
    base = dr.DiffDrive()
    t_traj, tr = best(
        lambda: dr.trajectory(plan, base, profile=dr.Profile(dt=args.dt)), args.repeat
    )
    assert isinstance(tr, dr.Trajectory)
    offset = (0.1, -0.1, 0.2)
    t_track, tk = best(lambda: dr.track(tr, base, offset=offset), args.repeat)
    assert isinstance(tk, dr.Track)
    s0 = tuple(tr.samples[0, 1:4] + np.array(offset))
    t_np, ref_xy = best(
        lambda: track_numpy(np.array(tr.samples[:, :6]), base, dr.DEFAULT_GAINS, s0), 1
    )
    diff = float(np.abs(np.asarray(ref_xy) - tk.path).max())
    s = tr.summary()
    print(f"paper mission: {plan.path.shape[0]} plan points, {s['length_m']:.0f} m, "
          f"{s['turns']} turns -> {s['samples']} samples ({s['duration_s']:.0f} s at dt {args.dt})")  # fmt: skip
    print(f"  plan (candidates + planner)       {t_plan:8.3f} s")
    print(f"  trajectory (Rust)                 {t_traj:8.3f} s")
    print(f"  tracking (Rust)                   {t_track:8.3f} s")
    print(f"  tracking (NumPy/Python loop)      {t_np:8.3f} s  ({t_np / t_track:.0f}x the Rust)")
    print(f"  max |Rust - NumPy| position       {diff:.1e} m")


if __name__ == "__main__":
    main()
