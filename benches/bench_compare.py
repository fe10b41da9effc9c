"""Benchmark of ``arnold-ccpp compare``: wall time of the whole comparison and of each part.

    python benches/bench_compare.py                  # the default: paper mission + 20 starts
    python benches/bench_compare.py --random-starts 5 --repeat 3

Prints one line per repeat and the per-part times of the last run (candidate sets, and each
planner summed over the mission and the random starts: its path and Lyapunov estimate,
without the metrics). Not a test: timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import time

import arnold_ccpp as ac
from arnold_ccpp.compare import compare


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--random-starts", type=int, default=20)
    p.add_argument("--repeat", type=int, default=1)
    p.add_argument("--threads", type=int, default=None)
    args = p.parse_args()
    result = None
    for i in range(args.repeat):
        t = time.perf_counter()
        result = compare(ac.Workplace(), ac.ChaoticRobot(), n_random=args.random_starts,
                         threads=args.threads)  # fmt: skip
        print(f"run {i + 1}: {time.perf_counter() - t:.2f} s "
              f"(mission + {args.random_starts} random starts)")  # fmt: skip
    assert result is not None
    for part, secs in result.parameters["timing_s"].items():
        print(f"  {part:18s} {secs:8.2f} s")


if __name__ == "__main__":
    main()
