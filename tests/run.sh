#!/usr/bin/env bash
# The project's test command: the Rust core's tests, then the Python suite against the installed
# package. Run from anywhere; needs the package installed with its test extras
# (pip install '.[test]').
#
# `cargo test` builds the core in the dev profile of Cargo.toml: debug assertions and overflow
# checks on, the core optimised (opt-level 1) and its dependencies fully (opt-level 3), no LTO.
# It does not rebuild what `pip install` built (that is the release profile, with LTO) and
# compiles the test-only crates once; the full-search tests that are slow without optimisation
# run too (--include-ignored).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test -p arnold-core -- --include-ignored
python -m pytest "$@" || {
    status=$?
    # pytest's 5 is "no tests collected": never a pass
    if [ "$status" -eq 5 ]; then echo "tests/run.sh: pytest collected no tests" >&2; fi
    exit "$status"
}
