"""A ``ros2 param dump`` of a running recorder loads again with ``--params-file``.

The dump is made as ros2param's ``dump`` verb makes it (ros2/ros2cli,
ros2param/ros2param/verb/dump.py): ``list_parameters``, then each value through
``get_parameters``, nested at the dots under ``<node>: ros__parameters:``, written with
``yaml.dump``. With the default ``bag_path`` ('': a fresh path) the dump holds '' and a
second recorder started from it writes a bag of its own; a dump of a recorder given a
``bag_path`` is refused in one line that says what to change.
"""
from __future__ import annotations

import os
import re
import signal
import sys
from pathlib import Path

import pytest
import yaml
from afv_data.bag_options import DEFAULT_BAG_DIR
from rclpy.node import Node
from rclpy.parameter import parameter_value_to_python
from rclpy.parameter_client import AsyncParameterClient

from afv_interfaces.testing import LoggedProcess, executor_with, ros_context, spin_until

VENV_BIN = Path(sys.executable).parent
ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
RECORDING_INTO = re.compile(r'recording into (\S+) \(')


def _result(ex, future, timeout: float = 30.0):
    assert spin_until(ex, future.done, timeout), 'no answer from the recorder'
    return future.result()


def _dump(ex, probe: Node, node_name: str) -> dict:
    """The YAML document ``ros2 param dump NODE`` writes (see the module docstring)."""
    client = AsyncParameterClient(probe, node_name)
    assert client.wait_for_services(timeout_sec=60.0)
    names = sorted(_result(ex, client.list_parameters()).result.names)
    values = _result(ex, client.get_parameters(names)).values
    parameters: dict = {}
    for name, value in zip(names, values, strict=True):
        *groups, leaf = name.split('.')
        level = parameters
        for group in groups:
            level = level.setdefault(group, {})
        level[leaf] = parameter_value_to_python(value)
    return {node_name: {'ros__parameters': parameters}}


def _dump_of_a_running_recorder(tmp_path: Path, *args: str) -> tuple[dict, str]:
    """(the dump, the bag the recorder wrote) of a recorder started with ``args``."""
    with LoggedProcess([VENV_BIN / 'recorder_node', '--ros-args', *args], cwd=tmp_path,
                       env=ENV) as proc, ros_context() as ctx:
        line = proc.wait_for_line(RECORDING_INTO.pattern, timeout=120)
        assert line, proc.text
        probe = Node('dump_probe', context=ctx)
        with executor_with(ctx, probe) as ex:
            dump = _dump(ex, probe, '/recorder')
        proc.signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, proc.text
    return dump, RECORDING_INTO.search(line).group(1)


@pytest.mark.ros
def test_a_dump_of_a_recorder_with_the_default_bag_path_loads_again(tmp_path):
    dump, first_bag = _dump_of_a_running_recorder(tmp_path)
    parameters = dump['/recorder']['ros__parameters']
    assert parameters['bag_path'] == ''           # as given: '' = a fresh path
    assert first_bag.startswith(DEFAULT_BAG_DIR + os.sep), first_bag
    assert (tmp_path / first_bag / 'metadata.yaml').is_file()
    dump_file = tmp_path / 'recorder.yaml'
    dump_file.write_text(yaml.dump(dump, default_flow_style=False))
    with LoggedProcess([VENV_BIN / 'recorder_node', '--ros-args', '--params-file', dump_file],
                       cwd=tmp_path, env=ENV) as proc:
        line = proc.wait_for_line(RECORDING_INTO.pattern, timeout=120)
        assert line, proc.text
        proc.signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, proc.text
    second_bag = RECORDING_INTO.search(line).group(1)
    assert second_bag != first_bag and (tmp_path / second_bag / 'metadata.yaml').is_file()


@pytest.mark.ros
def test_a_dump_naming_the_bag_written_is_refused_saying_what_to_change(tmp_path):
    bag = tmp_path / 'given'
    dump, written = _dump_of_a_running_recorder(tmp_path, '-p', f'bag_path:={bag}')
    assert written == str(bag) and dump['/recorder']['ros__parameters']['bag_path'] == str(bag)
    dump_file = tmp_path / 'recorder.yaml'
    dump_file.write_text(yaml.dump(dump, default_flow_style=False))
    with LoggedProcess([VENV_BIN / 'recorder_node', '--ros-args', '--params-file', dump_file],
                       cwd=tmp_path, env=ENV) as proc:
        status = proc.wait(timeout=120)
    err = proc.stderr.strip()
    assert status == 2, proc.text
    assert len(err.splitlines()) == 1 and err.startswith('recorder_node: error: bag_path: '), err
    assert str(bag) in err and "bag_path ''" in err and 'Traceback' not in proc.text
