"""``afv-ride --help`` and every ``afv-ride COMMAND --help`` import none of the heavy libraries.

Start-up is what a user waits for before any command does its work: every command's parser
is built at start (:func:`afv_ride.cli.main.build_parser`), so a subcommand module or a
package ``__init__`` that imports scipy, rclpy or rosbags at its top makes every command pay
for it. Each command line runs in a fresh interpreter, which reports the top-level packages
in ``sys.modules`` at the end (no timing here: bench/bench_cli_startup.py measures).
The commands are walked from the parser itself, so a new command is covered without
listing it here.
"""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from afv_ride.cli.main import build_parser, walk_commands

#: What a command imports when it runs, never to show its help.
HEAVY = ('dask', 'distributed', 'matplotlib', 'mcap', 'pyarrow', 'rclpy', 'rosbags', 'scipy')

#: Runs ``afv-ride ARGV...`` in this interpreter and prints, last, the heavy packages loaded.
PROBE = f'''
import json, sys
from afv_ride.cli.main import main
try:
    status = main(sys.argv[1:])
except SystemExit as stop:
    status = stop.code
loaded = sorted({{name.split('.')[0] for name in sys.modules}} & set({HEAVY!r}))
print(json.dumps({{'status': status, 'heavy': loaded}}))
'''

COMMANDS = [(), *sorted({argv for argv, _ in walk_commands(build_parser())})]


def heavy_imports(argv: list[str]) -> tuple[str, dict]:
    """(the help text, ``{'status', 'heavy'}``) of ``afv-ride ARGV`` in a fresh process."""
    done = subprocess.run([sys.executable, '-c', PROBE, *argv], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    *text, last = done.stdout.splitlines()
    return '\n'.join(text), json.loads(last)


def test_the_probe_sees_a_heavy_import():
    # the probe itself can fail: a command that does import scipy is reported
    done = subprocess.run([sys.executable, '-c', 'import scipy.linalg\n' + PROBE, '--help'],
                          capture_output=True, text=True, timeout=120)
    assert json.loads(done.stdout.splitlines()[-1])['heavy'] == ['scipy']


@pytest.mark.parametrize('argv', COMMANDS, ids=[' '.join(a) or 'afv-ride' for a in COMMANDS])
def test_help_imports_no_heavy_library(argv):
    text, report = heavy_imports([*argv, '--help'])
    assert report['status'] == 0 and text.startswith('usage: afv-ride'), text
    assert report['heavy'] == [], (f"afv-ride {' '.join(argv)} --help imports "
                                   f"{report['heavy']}: import them in the command's run")
