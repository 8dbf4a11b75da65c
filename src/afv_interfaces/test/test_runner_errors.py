"""What a node's failures look like through ``run_node``: a refused input is one line and
status 2; any other exception is a bug: one line naming it and the file holding its
traceback, status 1. And rcl's refusals of a command line read as one line naming the
argument (the runner reads them through a private rclpy API: this checks its wording).
"""
from __future__ import annotations

import re
import tempfile
from pathlib import Path

import pytest

from afv_interfaces.errors import InputError

TRACEBACK_FILE = re.compile(r'; the full traceback is in (?P<path>\S+)$')


@pytest.fixture
def temp_dir(tmp_path, monkeypatch):
    """Traceback files go under this test's own folder."""
    monkeypatch.setattr(tempfile, 'tempdir', str(tmp_path))
    return tmp_path


def _node_class(fail):
    from rclpy.node import Node

    class FailingNode(Node):
        executable = 'failing_node'

        def __init__(self) -> None:
            super().__init__('failing_node')
            self.create_timer(0.001, self.tick)

        def tick(self) -> None:
            fail()

    return FailingNode


def _raise(exc):
    def fail():
        raise exc
    return fail


def test_a_callback_raising_a_bug_is_status_1_with_its_traceback_in_a_file(temp_dir, capsys):
    from afv_interfaces.runner import run_node

    def fail():
        return 1 / 0                     # a bug inside a callback

    assert run_node(_node_class(fail), ['failing_node']) == 1
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    assert lines[0].startswith('failing_node: internal error: ZeroDivisionError: division by '
                               'zero; the full traceback is in '), lines
    path = Path(TRACEBACK_FILE.search(lines[0])['path'])
    assert path.parent == temp_dir / 'afv_ride'
    text = path.read_text()
    assert text.startswith('Traceback (most recent call last):')
    assert 'in fail' in text and text.rstrip().endswith('ZeroDivisionError: division by zero')


@pytest.mark.parametrize('exc', [ValueError('bad math'), OSError(5, 'disk gone')])
def test_a_library_value_or_os_error_out_of_a_callback_is_a_bug(temp_dir, capsys, exc):
    from afv_interfaces.runner import run_node
    assert run_node(_node_class(_raise(exc)), ['failing_node']) == 1
    err = capsys.readouterr().err
    assert f'failing_node: internal error: {type(exc).__name__}: ' in err
    assert TRACEBACK_FILE.search(err.strip())


def test_an_input_error_is_one_line_and_status_2(temp_dir, capsys):
    from afv_interfaces.runner import run_node

    def factory():
        raise InputError("route.csv, line 3: expected a number, got 'x'")
    factory.executable = 'failing_node'

    assert run_node(factory, ['failing_node']) == 2
    err = capsys.readouterr().err
    assert err == "failing_node: error: route.csv, line 3: expected a number, got 'x'\n"
    assert not list(temp_dir.rglob('*.txt'))


@pytest.mark.parametrize('args, line', [
    (['--bogus-flag', '--other'],
     'prog: error: unknown ROS argument(s) after --ros-args: --bogus-flag --other; expected '
     '-p NAME:=VALUE, --params-file FILE, -r FROM:=TO, --log-level LEVEL'),
    (['-p', 'mode'],
     "prog: error: bad ROS argument '-p mode': cannot parse the parameter override rule "
     '(Expected lexeme type (22) not found, search ended at index 4); expected -p '
     "NAME:=VALUE with a YAML value, e.g. -p mode:=realtime, -p topics:=['/a','/b']"),
    (['-r', 'a'],
     "prog: error: bad ROS argument '-r a': cannot parse the remap rule "
     '(Expected lexeme type (19) not found, search ended at index 1); expected -r FROM:=TO'),
])
def test_rcl_refusals_of_the_command_line_read_as_one_line(args, line, capsys):
    from afv_interfaces.runner import node_cli
    with pytest.raises(SystemExit) as end:
        node_cli(['prog', '--ros-args', *args], None, 'prog')
    assert end.value.code == 2
    assert capsys.readouterr().err == line + '\n'


def test_the_private_rclpy_classes_are_checked_at_import(monkeypatch):
    """A release that moved rcl's ROS-argument errors fails every node at import, naming why."""
    from rclpy.impl.implementation_singleton import rclpy_implementation

    from afv_interfaces import runner
    assert runner.ROS_ARGS_ERRORS == (rclpy_implementation.RCLInvalidROSArgsError,
                                      rclpy_implementation.UnknownROSArgsError)
    monkeypatch.delattr(rclpy_implementation, 'UnknownROSArgsError')
    with pytest.raises(ImportError, match='pinned in requirements.txt'):
        runner._ros_args_error_classes()
