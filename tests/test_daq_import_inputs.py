"""`afv-ride daq import`: bad inputs refused in one line before any work, and the column
it takes as the acceleration said on stderr and in the bag.

Refusals: exit 2, one line ``afv-ride daq: error: ...`` naming the path given and what is
wrong, no traceback, nothing created. Tests run as root here, so an unwritable ``--out``
is made without permission bits: under a regular file, or under /proc.
"""
from __future__ import annotations

import errno
import json
from pathlib import Path

import numpy as np
import pytest
from afv_data.bags import read_custom_data, read_imu_series
from afv_data.daq import ascii_file, importer

from afv_ride.cli.main import main

RATE_HZ = 1000.0
N = 20_000


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith('afv-ride daq: error: '), err
    assert 'Traceback' not in err
    return lines[0]


def _three_columns(path: Path, header: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """time, a 3 Hz channel and a 7 Hz one (the acceleration, last), no header by default."""
    t = np.arange(N) / RATE_HZ
    second = 0.3 * np.sin(2 * np.pi * 3.0 * t)
    third = np.sin(2 * np.pi * 7.0 * t)
    lines = [f'{a:.3f} {b:.6f} {c:.6f}' for a, b, c in zip(t, second, third, strict=True)]
    path.write_text('\n'.join(([header] if header else []) + lines) + '\n')
    return second, third


@pytest.fixture
def source(tmp_path):
    path = tmp_path / 'three.txt'
    _three_columns(path)
    return path


@pytest.fixture
def no_work(monkeypatch):
    """Reading the recording fails the test: a refusal must come before any work."""
    def scan(*args, **kwargs):
        raise AssertionError('the file was read before the refusal')
    monkeypatch.setattr(ascii_file, 'scan_file', scan)


def _listing(root: Path) -> list[str]:
    return sorted(str(p.relative_to(root)) for p in root.rglob('*'))


def test_a_directory_is_not_a_recording_file(tmp_path, capsys, no_work):
    folder = tmp_path / 'recordings'
    folder.mkdir()
    (folder / 'seat.txt').write_text('0.1\n0.2\n')
    before = _listing(tmp_path)
    assert main(['daq', 'import', str(folder), '--out', str(tmp_path / 'bag'),
                 '--sample-rate-hz', '1000', '--no-progress']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f'afv-ride daq: error: {folder}: is a directory; a recording file was '
                    'expected (give the file inside it)')
    assert 'does not exist' not in line
    assert _listing(tmp_path) == before


@pytest.mark.parametrize('where', ['under_a_file', 'deeper_under_a_file'])
def test_out_under_a_regular_file_names_the_out_path(tmp_path, source, capsys, no_work, where):
    blocker = tmp_path / 'notes.txt'
    blocker.write_text('not a directory\n')
    out = blocker / 'bag' if where == 'under_a_file' else blocker / 'runs' / 'bag'
    before = _listing(tmp_path)
    assert main(['daq', 'import', str(source), '--out', str(out), '--no-progress']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f'afv-ride daq: error: output bag {out}: {blocker}')
    assert 'is not a directory' in line and '--out' in line
    assert 'afv-daq-import' not in line and 'Errno' not in line     # no temporary file named
    assert _listing(tmp_path) == before and blocker.read_text() == 'not a directory\n'


@pytest.mark.parametrize('out', ['/proc/afv_bag', '/proc/afv_runs/bag'])
def test_out_where_no_directory_can_be_made(source, capsys, no_work, out):
    """/proc takes no new directories, whoever asks (root too)."""
    assert main(['daq', 'import', str(source), '--out', out, '--no-progress']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f'afv-ride daq: error: output bag {out}: cannot create a directory '
                           'in /proc')
    assert 'afv-daq-import' not in line and '--out' in line
    assert not Path('/proc/afv_bag').exists() and not Path('/proc/afv_runs').exists()


def test_out_in_a_directory_without_permission(tmp_path, source, capsys, no_work, monkeypatch):
    """What a non-root user gets in a read-only directory (root ignores the bits: the
    creation is made to fail as the OS would make it fail).
    """
    def refuse(*args, **kwargs):
        raise PermissionError(errno.EACCES, 'Permission denied')
    monkeypatch.setattr(importer.tempfile, 'mkdtemp', refuse)
    out = tmp_path / 'locked' / 'bag'
    assert main(['daq', 'import', str(source), '--out', str(out), '--no-progress']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f'afv-ride daq: error: output bag {out}: cannot create a directory in '
                    f'{tmp_path} (its nearest existing parent): permission denied; choose a '
                    'writable place (--out)')
    assert not (tmp_path / 'locked').exists()


@pytest.mark.parametrize('separator', [';', ' ', '\t'])
def test_decimal_commas_named_whatever_the_separator(tmp_path, capsys, separator):
    """20,000 lines `0,001 0,52`: the hint of the `;` file, not 'no numeric data line' alone."""
    src = tmp_path / 'de.txt'
    src.write_text(''.join(f'{i / RATE_HZ:.3f}{separator}{0.5 + 0.01 * (i % 7):.2f}\n'
                           .replace('.', ',') for i in range(N)))
    assert src.read_text().startswith(f'0,000{separator}0,50\n0,001{separator}0,51\n')
    before = _listing(tmp_path)
    assert main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'),
                 '--no-progress']) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f'afv-ride daq: error: {src}: no numeric data line found (only header or '
                    'blank lines; a data line has a number in every field, separated by '
                    'semicolons, commas or whitespace); line 1 has numbers with decimal commas '
                    '(such as 0,5): this importer needs decimal points (0.5), convert the file '
                    'first')
    assert _listing(tmp_path) == before


def test_three_unnamed_columns_say_which_is_the_acceleration(tmp_path, source, capsys):
    base = ['daq', 'import', str(source), '--start-time-ns', '0', '--no-progress', '--json']
    assert main(base + ['--out', str(tmp_path / 'default')]) == 0
    captured = capsys.readouterr()
    said = [line for line in captured.err.splitlines() if 'value column' in line]
    assert said == ['afv-ride daq import: value column: 2 of 3 (0-based: the 3rd and last '
                    'column, the acceleration when value_column is not given; the 1st is time; '
                    'the 2nd is not read; --value-column N takes another)']
    report = json.loads(captured.out)
    assert (report['value_column'], report['source_columns']) == (2, 3)
    custom = read_custom_data(tmp_path / 'default')
    assert custom['value_column'] == '2' and custom['source_columns'] == '3'
    assert custom['value_column_note'] == report['value_column_note'] == (
        '0-based: the 3rd and last column, the acceleration when value_column is not given; '
        'the 1st is time; the 2nd is not read')
    # the claim checked: the bag holds what --value-column 2 gives, not column 1's data
    for column in ('1', '2'):
        assert main(base + ['--out', str(tmp_path / column), '--time-column',
                            '--value-column', column]) == 0
        captured = capsys.readouterr()
        assert 'value column' not in captured.err         # given: nothing to say
    _, chosen = read_imu_series(tmp_path / 'default', '/daq/seat/imu')
    _, given_2 = read_imu_series(tmp_path / '2', '/daq/seat/imu')
    _, given_1 = read_imu_series(tmp_path / '1', '/daq/seat/imu')
    np.testing.assert_array_equal(chosen, given_2)
    assert not np.allclose(chosen, given_1, atol=0.1)
    assert read_custom_data(tmp_path / '1')['value_column_note'] == (
        '0-based: the 2nd column, given (value_column); the 1st is time; the 3rd is not read')


def test_a_header_name_of_the_acceleration_column_is_quoted(tmp_path, capsys):
    src = tmp_path / 'named.txt'
    _three_columns(src, header='# t ax az')
    assert main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'), '--start-time-ns',
                 '0', '--no-progress']) == 0
    err = capsys.readouterr().err
    assert ("value column: 2 of 3 (0-based: the 3rd and last column, the acceleration when "
            "value_column is not given; named 'az' in the header; the 1st is time; the 2nd is "
            "not read" in err)
    assert "named 'az'" in read_custom_data(tmp_path / 'bag')['value_column_note']


def test_two_columns_say_nothing_more(tmp_path, capsys):
    src = tmp_path / 'two.txt'
    t = np.arange(N) / RATE_HZ
    src.write_text(''.join(f'{a:.3f} {np.sin(a):.6f}\n' for a in t))
    assert main(['daq', 'import', str(src), '--out', str(tmp_path / 'bag'), '--start-time-ns',
                 '0', '--no-progress']) == 0
    assert 'value column' not in capsys.readouterr().err
    custom = read_custom_data(tmp_path / 'bag')
    assert custom['value_column'] == '1' and custom['source_columns'] == '2'
