#!/usr/bin/env bash
# Installs everything and runs the main job: the seed's tracking-error study.
# Extra arguments go to `python -m cdpr study` (see --help).
set -euo pipefail
# env.sh works in the repository; the study runs where it was called, so that output paths
# such as --plot here.png are the caller's.
CALLER_DIR=$PWD
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$CALLER_DIR"
echo "== the tracking-error study (python -m cdpr study${*:+ $*})" >&2
python -m cdpr study "$@"
