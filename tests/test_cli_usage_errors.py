"""Every ``afv-ride`` command refuses a bad command line in one line (no usage block), exit 2.

The README promises ``afv-ride CMD: error: ...``: argparse's default prints the whole usage
first (14 lines for ``ride``). The commands are walked from the parser itself, so a new
command is covered without listing it here.
"""
from __future__ import annotations

import pytest

from afv_ride.cli.main import build_parser, main, walk_commands

COMMANDS = sorted({argv: sub.prog for argv, sub in walk_commands(build_parser())}.items())


def _one_line_error(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert len(lines) == 1 and 'usage:' not in captured.err, captured.err
    assert captured.out == ''
    return lines[0]


def test_the_walk_finds_the_commands():
    names = {argv for argv, _ in COMMANDS}
    assert {('ride',), ('simulate',), ('daq',), ('daq', 'import'), ('daq', 'replay'),
            ('compare',), ('seat-opt',)} <= names


@pytest.mark.parametrize('argv, prog', COMMANDS, ids=[' '.join(a) for a, _ in COMMANDS])
def test_an_unknown_option_is_one_line_naming_the_command(capsys, argv, prog):
    line = _one_line_error(capsys, [*argv, '--no-such-option'])
    assert line.startswith(f'{prog}: error: '), line
    assert '--no-such-option' in line or 'required' in line or 'invalid choice' in line, line
    assert line.endswith(f'see {prog} --help'), line


@pytest.mark.parametrize('argv, fragment', [
    (['ride', '--road-seed', '1.5'], "--road-seed: invalid int value: '1.5'"),
    (['ride', '--profile', 'nosuch'], "--profile: invalid choice: 'nosuch'"),
    (['simulate', '--speed-kmh', 'fast'], "--speed-kmh: expected a number, got 'fast'"),
    (['compare', 'a', 'b', '--max-lag-s', 'x'], "--max-lag-s: expected a number, got 'x'"),
    (['nosuch'], "invalid choice: 'nosuch'"),
    ([], 'required: COMMAND'),
])
def test_a_bad_value_is_one_line(capsys, argv, fragment):
    line = _one_line_error(capsys, argv)
    assert line.startswith(f'afv-ride{" " + argv[0] if len(argv) > 1 else ""}: error: ')
    assert fragment in line, line
