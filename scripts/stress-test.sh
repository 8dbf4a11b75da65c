#!/usr/bin/env bash
# Run the README test command while one busy process per core competes for the CPU, so
# that a test which depends on timing shows itself. Usage:
#   bash scripts/stress-test.sh [--repeat N] [pytest arguments ...]
# --repeat N runs the suite N times in a row (default 1) and stops at the first failure.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
repeat=1
if [ "${1:-}" = "--repeat" ]; then
    repeat="${2:?--repeat needs a count}"
    shift 2
fi
cores="$(nproc)"
hogs=()
stop_hogs() {
    for pid in "${hogs[@]}"; do kill "$pid" 2>/dev/null || true; done
    wait 2>/dev/null || true
}
trap stop_hogs EXIT
for _ in $(seq "$cores"); do
    # A pure CPU spinner at normal priority: the tests get about half of each core.
    ( while :; do :; done ) &
    hogs+=("$!")
done
echo "stress-test: $cores busy process(es) running beside the suite, $repeat run(s)"
for run in $(seq "$repeat"); do
    start=$(date +%s)
    if bash scripts/test.sh "$@"; then
        echo "stress-test: run $run/$repeat passed in $(( $(date +%s) - start )) s"
    else
        status=$?
        echo "stress-test: run $run/$repeat FAILED (exit $status) after $(( $(date +%s) - start )) s"
        exit "$status"
    fi
done
echo "stress-test: $repeat/$repeat runs passed under load"
