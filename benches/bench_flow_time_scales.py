"""The time-scale scan behind each flow's default τ (docs/flows.md, "Choice of both"): for each
flow and each τ on a ladder, the raw robot's mean coverage of 20 x 20 unit cells after 10,000
mirror-mapped iterations from four starts (the literature's measure), the greedy planner's
iterations to 90 % of 20 x 20 and its coverage of 50 x 50 after the literature's 10,000
iterations (target 99 %). A flow's default is the τ of highest raw coverage among those whose
greedy reaches 99 % of 50 x 50 within 10,000 iterations (the one closest to it if none does).

Run: ``python benches/bench_flow_time_scales.py [--flows chua,chua-cubic,sprott-b,sprott-c]
[--ladder 0.25,0.5,1,2,4,8,16]`` (multiples of each flow's current default τ).
"""

import argparse
import platform
import sys
import time

import arnold_ccpp as ac
from arnold_ccpp.compare.flows import BUDGET_50, STARTS_20, raw_coverage
from arnold_ccpp.flows import flow_by_name


def scan(name: str, ladder: list[float]) -> list[dict]:
    f = flow_by_name(name)
    tau0 = ac.ChaoticRobot(flow=f).time_scale
    rows = []
    ws20, ws50 = ac.Workplace(20, 20, 1), ac.Workplace(50, 50, 1)
    for m in ladder:
        tau = tau0 * m
        robot = ac.ChaoticRobot(flow=f, time_scale=tau)
        row = {"flow": name, "tau": tau, "default": m == 1.0}
        try:
            row["raw"] = raw_coverage(ws20, robot, STARTS_20, 10_000)["mirror"]
            g = ac.Greedy(robot, max_iterations=20_000).plan(ws20, (10.0, 10.0), 0.9)
            row["g20"] = g.iterations if g.status == "reached" else None
            q = ac.Greedy(robot, max_iterations=BUDGET_50).plan(ws50, (25.0, 25.0), 0.99)
            row["g50"] = (q.status == "reached", q.coverage, q.iterations)
        except ac.NonFiniteError as exc:
            row["diverged"] = str(exc).split("(")[0].strip()
        rows.append(row)
    return rows


def line(r: dict) -> str:
    tau = f"{r['tau']:g}" + (" (default)" if r["default"] else "")
    if "diverged" in r:
        return f"| {r['flow']} | {tau} | {r['diverged']} (Heun) | | |"
    g20 = f"{r['g20']:,}" if r["g20"] is not None else "> 20,000"
    ok, cov, n = r["g50"]
    g50 = f"{n:,}" if ok else f"{100 * cov:.1f} % at {n:,}"
    return f"| {r['flow']} | {tau} | {100 * r['raw']:.1f} % | {g20} | {g50} |"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--flows", default="chua,chua-cubic,sprott-b,sprott-c")
    ap.add_argument("--ladder", default="0.25,0.5,1,2,4,8")
    args = ap.parse_args()
    ladder = [float(x) for x in args.ladder.split(",")]
    print(platform.processor() or platform.machine())
    t = time.perf_counter()
    print("| flow | τ | raw 20×20 @10k mirror | greedy 20×20 90 % | greedy 50×50 99 % (≤ 10k) |")
    print("|---|---|---|---|---|")
    for name in args.flows.split(","):
        for r in scan(name.strip(), ladder):
            print(line(r), flush=True)
    print(f"\n{time.perf_counter() - t:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
