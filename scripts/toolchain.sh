# Sourced by env.sh and wheel.sh (from the repository root): finds cargo and makes .venv if it is
# missing. Set NEEDS_RUST to what needs Rust, for the error message.

if ! command -v cargo >/dev/null 2>&1 && [ -f "$HOME/.cargo/env" ]; then
    # shellcheck disable=SC1091
    source "$HOME/.cargo/env"
fi
if ! command -v cargo >/dev/null 2>&1; then
    echo "error: cargo not found. ${NEEDS_RUST} needs Rust >= 1.89 (install it with rustup)." >&2
    exit 1
fi
PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
