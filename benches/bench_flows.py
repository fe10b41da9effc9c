"""The flows compared on equal terms (``arnold-ccpp flows``): the same robot, workplaces, planners
and measures for every flow; prints the Markdown table docs/flows.md quotes.

Run: ``python benches/bench_flows.py [--flows arnold,lorenz,...] [--quick] [--map MAP.yaml]
[--json out.json] [--figure out.png]``.
"""

import argparse
import platform
import sys

from arnold_ccpp import _cli_flows, _io


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="verb", required=True)
    _cli_flows.add_parser(sub)
    args = ap.parse_args(["flows", *sys.argv[1:]])
    args._run_info = _io.run_info(["flows", *sys.argv[1:]])  # what the CLI records
    print(platform.processor() or platform.machine())
    return _cli_flows.run(args)


if __name__ == "__main__":
    sys.exit(main())
