# Sourced by the other scripts: checks the Rust toolchain, makes .venv, installs the Python
# packages and builds the extension into it (release mode).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

NEEDS_RUST=cdpr
# shellcheck source=scripts/toolchain.sh
source scripts/toolchain.sh
# shellcheck disable=SC1091
source .venv/bin/activate
echo "== installing the Python packages into .venv" >&2
python -m pip install --quiet --disable-pip-version-check --upgrade pip
python -m pip install --quiet --disable-pip-version-check \
    "maturin>=1.7,<2" "numpy>=1.24" "tqdm>=4.60" "matplotlib>=3.7" "plotly>=5.18" "mypy>=1.10" \
    "pytest>=8" "hypothesis>=6.100" "pytest-benchmark>=4" "quadprog>=0.1.12" "scipy>=1.11" \
    "dask[distributed]>=2024.1" "pandas>=2.0" "toppra>=0.6.10,<0.7" "mcap>=1.1" "python-can>=4.3" "cantools>=39" \
    "odrive-can>=2.1; python_version >= '3.11'"
# maturin prints its progress (and pip's "Ignoring X: markers" lines) even with --quiet: keep
# them in a log and show it only when the build fails.
echo "== building the extension (maturin develop --release: seconds when it is up to date, several minutes after a Rust change or in a fresh checkout)" >&2
build_log=$(mktemp)
if ! maturin develop --release --quiet >"$build_log" 2>&1; then
    cat "$build_log" >&2
    rm -f "$build_log"
    echo "error: building the extension failed (maturin develop --release)" >&2
    exit 1
fi
rm -f "$build_log"
