#!/usr/bin/env bash
# The tests that need no ROS 2, under Python 3.12 (what a real Jazzy install on Ubuntu 24.04
# runs), in a second virtual environment at .venv-py312/. ROS test modules are reported as
# skipped (conftest.py). Says so and exits 0 when no Python 3.12 is on this machine.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
is_312() { "$@" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 12))' >/dev/null 2>&1; }
python="${AFV_PYTHON312:-}"
if [ -z "$python" ]; then
    # A plain python3.12 on the PATH, else pyenv's (a pyenv shim needs PYENV_VERSION).
    if is_312 python3.12; then
        python="$(python3.12 -c 'import sys; print(sys.executable)')"
    elif PYENV_VERSION=3.12.1 is_312 python3.12; then
        python="$(PYENV_VERSION=3.12.1 python3.12 -c 'import sys; print(sys.executable)')"
    fi
fi
if [ -z "$python" ] || ! is_312 "$python"; then
    echo "test-py312: skipped: no CPython 3.12 here (set AFV_PYTHON312 to one)"
    exit 0
fi
venv=.venv-py312
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
stamp="$venv/.afv-setup-stamp"
want="$(cat requirements.txt src/*/setup.py src/*/setup.cfg src/*/package.xml | sha256sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    # The same pins as the main environment, less what exists for CPython 3.11 only (the
    # ROS 2 wheels), the colcon tooling, and setuptools 65 (it predates Python 3.12): the
    # setuptools of Ubuntu 24.04 (python3-setuptools 68.1.2) instead.
    grep -vE '^(ros-jazzy-|colcon-|setuptools==)' requirements.txt > "$venv/requirements-core.txt"
    echo 'setuptools==68.1.2' >> "$venv/requirements-core.txt"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$venv/requirements-core.txt"
    for manifest in src/*/package.xml; do
        "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e "$(dirname "$manifest")"
    done
    echo "$want" > "$stamp"
fi
# The executables land in $venv/lib/<package>/ (the colcon layout, setup.cfg): link them as
# scripts/setup.sh does for .venv, so that the CLI tests find $venv/bin/afv-ride.
for exe in "$venv"/lib/afv_*/*; do
    [ -f "$exe" ] && ln -sf "../lib/$(basename "$(dirname "$exe")")/$(basename "$exe")" "$venv/bin/$(basename "$exe")"
done
echo "test-py312: $("$venv/bin/python" --version), tests that need no ROS 2"
export MPLBACKEND=Agg
status=0
"$venv/bin/python" -m pytest -q -p no:cacheprovider -n "${AFV_TEST_WORKERS:-3}" src/*/test tests "$@" || status=$?
if [ "$status" -eq 5 ]; then
    # Selection arguments (-k ...) passed through may pick only ROS tests: nothing to run here.
    echo "test-py312: no test selected that runs without ROS 2"
    status=0
fi
exit "$status"
