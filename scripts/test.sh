#!/usr/bin/env bash
# Installs everything and runs every test: the Rust core (without Python), then pytest.
# Extra arguments go to pytest (e.g. scripts/test.sh -k fk, or --benchmark-enable).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cargo test --release --quiet
python -m pytest -q "$@"
