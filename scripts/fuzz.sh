#!/usr/bin/env bash
# The full-size fuzz corpus: CDPR_FUZZ_CASES Rust cases (proptest, default 100000, shared by the
# targets of tests/fuzz.rs) and CDPR_FUZZ_EXAMPLES hypothesis examples per Python fuzz test
# (default 2000). Prints the number of cases and the time. scripts/test.sh runs a CI-sized corpus.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
export CDPR_FUZZ_CASES=${CDPR_FUZZ_CASES:-100000}
export CDPR_FUZZ_EXAMPLES=${CDPR_FUZZ_EXAMPLES:-2000}
start=$(date +%s)
cargo test --release --quiet --test fuzz -- --nocapture 2>&1 | tee /dev/stderr | grep -o 'fuzz [a-z_]*: [0-9]* cases' \
    | awk '{ total += $3 } END { printf "rust fuzz corpus: %d cases\n", total }'
rust=$(date +%s)
python -m pytest -q tests/test_fuzz.py
# The hostile classes that must run in child processes (signals, aborts, RLIMIT_AS).
python -m pytest -q tests/test_input_limits.py tests/test_feasibility_lp.py
end=$(date +%s)
echo "rust fuzz corpus: $((rust - start)) s; python corpus (${CDPR_FUZZ_EXAMPLES} examples per test): $((end - rust)) s"
