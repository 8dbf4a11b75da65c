#!/usr/bin/env bash
# Create (or refresh) the project's virtual environment at .venv/ with pinned packages,
# and install the five ament_python packages into it. Idempotent: does nothing when the
# pins and package metadata are unchanged since the last run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
python="${AFV_PYTHON:-python3}"
if ! "$python" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "setup: the ROS 2 Jazzy wheels need CPython 3.11; '$python' is $("$python" --version 2>&1)" >&2
    exit 1
fi
[ -x .venv/bin/python ] || "$python" -m venv .venv
stamp=.venv/.afv-setup-stamp
want="$(cat requirements.txt src/*/setup.py src/*/setup.cfg src/*/package.xml | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    .venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
    # Editable installs: console scripts land in .venv/bin (setup.cfg's lib/<pkg> paths are for colcon).
    # Every package under src/ (a folder with a package.xml); --no-deps: order does not matter.
    for manifest in src/*/package.xml; do
        .venv/bin/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e "$(dirname "$manifest")"
    done
    echo "$want" > "$stamp"
fi
# Make the executables installed under .venv/lib/<package>/ (the colcon layout) callable from .venv/bin.
for exe in .venv/lib/afv_*/*; do
    [ -f "$exe" ] && ln -sf "../lib/$(basename "$(dirname "$exe")")/$(basename "$exe")" ".venv/bin/$(basename "$exe")"
done
