"""A bug inside a command is said to be one: status 1, one line naming the exception and
the file that holds its traceback. A refused input stays one line and status 2.
"""
from __future__ import annotations

import re
import tempfile
from pathlib import Path

import pytest

from afv_ride.cli.main import main

TRACEBACK_FILE = re.compile(r'; the full traceback is in (?P<path>\S+)$')


@pytest.fixture
def temp_dir(tmp_path, monkeypatch):
    """Traceback files go under this test's own folder."""
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))
    return tmp_path


@pytest.mark.parametrize('exc', [ZeroDivisionError('division by zero'),
                                 RuntimeError('solver diverged'),
                                 ValueError('operands could not be broadcast'),
                                 OSError(28, 'No space left on device')])
def test_an_unexpected_exception_in_a_computation_is_status_1_and_names_its_traceback(
        temp_dir, capsys, monkeypatch, exc):
    import afv_dynamics.model.modal as modal

    def broken(model):
        raise exc
    monkeypatch.setattr(modal, 'damped_modes', broken)
    assert main(['modes']) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith(f'afv-ride modes: internal error: {type(exc).__name__}: {exc}; '
                               'the full traceback is in '), lines
    path = Path(TRACEBACK_FILE.search(lines[0])['path'])
    assert path.parent == temp_dir / 'afv_ride'
    text = path.read_text()
    assert text.startswith('Traceback (most recent call last):')
    assert 'in broken' in text and 'cli/modes.py' in text
    assert text.rstrip().endswith(f'{type(exc).__name__}: {exc}')


def test_an_input_error_is_still_one_line_and_status_2(temp_dir, capsys):
    assert main(['modes', '--preset', 'no_such_preset']) == 2
    err = capsys.readouterr().err
    assert err.startswith('afv-ride modes: error: ') and err.count('\n') == 1, err
    assert 'no_such_preset' in err
    assert not (temp_dir / 'afv_ride').exists()


def test_an_unwritable_temp_dir_puts_the_traceback_on_stderr(tmp_path, capsys, monkeypatch):
    import afv_dynamics.model.modal as modal
    blocker = tmp_path / 'a_file'
    blocker.write_text('')
    monkeypatch.setattr(tempfile, 'tempdir', str(blocker))      # no folder can go under it

    def broken(model):
        raise RuntimeError('solver diverged')
    monkeypatch.setattr(modal, 'damped_modes', broken)
    assert main(['modes']) == 1
    err = capsys.readouterr().err
    assert err.startswith('afv-ride modes: internal error: RuntimeError: solver diverged; the '
                          'traceback could not be written to a file (')
    assert 'Traceback (most recent call last):' in err and 'in broken' in err


def _not_text(tmp_path):
    path = tmp_path / 'preset.yaml'
    path.write_bytes(b'vehicle:\n  chassis_mass: \xf0\x28\x8c\x28\n')   # 0xf0 at byte 9 + 16
    return path


@pytest.mark.parametrize('argv, line', [
    # a library's UnicodeDecodeError (a ValueError) on a user's file: refused where it is read
    (lambda tmp: ['modes', '--preset', str(_not_text(tmp))],
     lambda tmp: f'afv-ride modes: error: {_not_text(tmp)}: cannot read parameter file: not '
                 'UTF-8 text (invalid continuation byte at byte 25); expected a YAML '
                 'parameter file'),
    # matplotlib's FileNotFoundError (an OSError) on a user's output path
    (lambda tmp: ['freqresp', '--png', str(tmp / 'no_such_dir' / 'bode.png')],
     lambda tmp: f'afv-ride freqresp: error: {tmp / "no_such_dir" / "bode.png"}: cannot write '
                 'the plot: No such file or directory'),
])
def test_a_library_error_on_a_users_file_is_converted_where_the_file_is_used(
        temp_dir, capsys, argv, line):
    assert main(argv(temp_dir)) == 2
    assert capsys.readouterr().err == line(temp_dir) + '\n'
    assert not (temp_dir / 'afv_ride').exists()        # no traceback file: not a bug


def test_a_command_without_ros_is_one_line_naming_ros_not_a_bug(capsys, monkeypatch):
    """Where rclpy cannot be imported (Python 3.12 here), a graph command says ROS 2 is
    needed (exit 2), not 'internal error'.
    """
    import afv_ride.cli.ride as ride

    def no_ros(args):
        raise ModuleNotFoundError("No module named 'rclpy'", name='rclpy')
    monkeypatch.setattr(ride, 'run', no_ros)
    assert main(['ride', '--duration-s', '1']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'needs ROS 2 Jazzy' in err and 'internal error' not in err
