#!/usr/bin/env bash
# Set up from nothing and run every test (unit tests of each package + tests/ integration).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
# DDS stays on the loopback; this run gets its own domain (tests derive theirs from it).
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 80) + 10 ))}"
export MPLBACKEND=Agg
exec .venv/bin/python -m pytest -q -p no:cacheprovider src/afv_dynamics/test src/afv_terrain/test src/afv_seat_opt/test src/afv_ride/test tests "$@"
