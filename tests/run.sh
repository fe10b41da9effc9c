#!/usr/bin/env bash
# The project's test command: the Rust core's tests, then the Python suite against the installed
# package. Run from anywhere; needs the package installed with its test extras
# (pip install '.[test]').
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --release
python -m pytest "$@"
