#!/usr/bin/env bash
# Builds the release wheel into dist/ (and nothing else there): a manylinux_2_17 (glibc >= 2.17)
# wheel, abi3 for CPython >= 3.10, linked with zig (`ziglang` from PyPI) so that it does not
# depend on the build machine's glibc. Prints `auditwheel show` of the result.
# Tools go into .venv (made if missing); the extension in .venv is left alone.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

NEEDS_RUST="Building the wheel"
# shellcheck source=scripts/toolchain.sh
source scripts/toolchain.sh
.venv/bin/python -m pip install --quiet --disable-pip-version-check "maturin>=1.7,<2" ziglang auditwheel
rm -rf dist
PATH="$PWD/.venv/bin:$PATH" .venv/bin/maturin build --release --zig --compatibility manylinux2014 \
    --out dist --quiet
.venv/bin/auditwheel show dist/*.whl
