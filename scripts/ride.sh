#!/usr/bin/env bash
# Set up from nothing and run the main job: the live ride graph on the embedded default
# (the paper's sinusoidal track at 40 km/h), recorded to a bag under bags/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup.sh
# DDS on the loopback (the project's Fast DDS profile unless the caller set one)
eval "$(.venv/bin/python -m afv_interfaces.executables)"
export MPLBACKEND=Agg
exec .venv/bin/afv-ride ride "$@"
