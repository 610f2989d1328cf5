#!/usr/bin/env bash
# Installs everything and runs every check CI runs: formatting, clippy (with and without the
# Python bindings), the benchmark build, the Rust tests (with a CI-sized fuzz corpus), then pytest
# (with a CI-sized hypothesis corpus), saying which stage it is in as it goes.
# Arguments go to pytest (e.g. scripts/test.sh -k fk, tests/test_grids.py, --benchmark-enable);
# when there are any, or with --python-only, only pytest runs (after the build).
# The full-size fuzz corpus is scripts/fuzz.sh.
set -euo pipefail
python_only=0
if [ "${1-}" = "--python-only" ]; then
    python_only=1
    shift
fi
if [ $# -gt 0 ]; then
    python_only=1
fi
stage() { echo "== $* ($(date +%H:%M:%S))" >&2; }
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
if [ "$python_only" = 0 ]; then
    stage "cargo fmt"
    cargo fmt --check
    stage "clippy (Rust core)"
    cargo clippy --release --quiet --all-targets -- -D warnings
    stage "clippy (with the Python bindings)"
    cargo clippy --release --quiet --all-targets --features python -- -D warnings
    stage "benchmark build"
    cargo bench --quiet --no-run
    cases=${CDPR_FUZZ_CASES:-10000}
    stage "Rust tests (fuzz corpus of ${cases} cases)"
    CDPR_FUZZ_CASES=$cases cargo test --release --quiet
fi
examples=${CDPR_FUZZ_EXAMPLES:-300}
stage "pytest (${examples} hypothesis examples per fuzz test)"
CDPR_FUZZ_EXAMPLES=$examples python -m pytest -q "$@"
stage "done"
