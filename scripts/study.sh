#!/usr/bin/env bash
# Installs everything and runs the main job: the seed's tracking-error study.
# Extra arguments go to `python -m cdpr study` (see --help).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
python -m cdpr study "$@"
