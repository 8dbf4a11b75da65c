#!/usr/bin/env bash
# Set up from nothing and run every test (unit tests of each package + tests/ integration).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
# Time per phase, printed at the end (and as each phase ends).
phases=()
started=$(date +%s)
phase_done() {
    local now; now=$(date +%s)
    phases+=("$1: $(( now - started )) s")
    echo "test.sh: phase $1 took $(( now - started )) s"
    started=$now
}
trap 'printf "test.sh: time per phase: %s\n" "${phases[*]:-none}"' EXIT
bash scripts/setup.sh
phase_done setup
# Lint first (ruff.toml: pycodestyle, pyflakes, import order, pep257, in the spirit of
# ament_flake8/ament_pep257): zero findings or the run stops here.
.venv/bin/ruff check --no-cache .
# Unused code (vulture, at 60 %: unused functions, classes, methods and attributes too);
# vulture_whitelist.py lists what a framework uses by name (callbacks, fields, fixtures).
vulture_status=0
unused=$(.venv/bin/vulture src tests bench scripts conftest.py vulture_whitelist.py \
    --min-confidence 60) || vulture_status=$?
# vulture's status 3 is "found unused code"; any other but 0 is its own failure
[ "$vulture_status" -eq 0 ] || [ "$vulture_status" -eq 3 ] \
    || { echo "$unused"; exit "$vulture_status"; }
[ -z "$unused" ] || { echo "$unused"; echo 'test.sh: unused code (vulture); remove it'; exit 1; }
# The architecture as import contracts (.importlinter: packages depend one way, the core
# needs no ROS 2, no import cycles inside a package).
.venv/bin/lint-imports --no-cache
phase_done lint
# DDS stays on the loopback: the project's Fast DDS profile unless the caller set one
# (afv_interfaces.executables.localhost_only, which every test and executable applies too);
# this run gets its own domain (tests derive theirs from it).
eval "$(.venv/bin/python -m afv_interfaces.executables)"
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 80) + 10 ))}"
export MPLBACKEND=Agg
# pytest-xdist: AFV_TEST_WORKERS processes (default 3: on 2 cores most ROS tests wait on
# processes starting, so one more worker than cores pays); each worker joins a ROS domain of
# its own (conftest.py). AFV_TEST_WORKERS=0 runs in this process.
workers="${AFV_TEST_WORKERS:-3}"
export AFV_TEST_WORKERS="$workers"
.venv/bin/python -m pytest -q -p no:cacheprovider -n "$workers" src/*/test tests "$@"
# Then the tests that need no ROS 2 under Python 3.12, as on a real Jazzy install
# (skipped, with a line saying so, where no Python 3.12 is to be had).
phase_done tests-python3.11
bash scripts/test-py312.sh "$@"
phase_done tests-python3.12
