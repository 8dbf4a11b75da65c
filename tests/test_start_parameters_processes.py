"""Start parameters no node takes, as ``ros2 run`` starts the executables (separate processes).

A typo in a parameter file or a ``-p`` used to be silently ignored (the run ran with the
default). Now: a warning naming the key and the nearest name; an error (one line, exit 2)
with ``strict_parameters``; a shared ``/**`` file may hold the other nodes' keys, of their
types. Evidence: the node's own log lines, with a deadline.
"""
from __future__ import annotations

import os
import signal
import sys
from pathlib import Path

import pytest

from afv_interfaces.testing import LoggedProcess

pytestmark = pytest.mark.ros

BIN = Path(sys.executable).parent
ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def _file(tmp_path: Path, text: str) -> Path:
    path = tmp_path / 'parameters.yaml'
    path.write_text(text)
    return path


def _warnings(proc: LoggedProcess, later: str, key: str) -> list[str]:
    """The node's warning lines about ``key``, once it has logged ``later`` (a line that
    comes after the check: the check's last warning, or one the spinning node logs).
    """
    assert proc.wait_for_line(later, 90.0), proc.text
    return [line for line in proc.stderr.splitlines() if '[WARN]' in line and key in line]


def _stop(proc: LoggedProcess) -> None:
    proc.signal(signal.SIGINT)
    assert proc.wait(60.0) == 0, proc.text


def test_a_typo_in_a_shared_file_and_in_a_node_section_is_a_warning(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    no_such_key: 1\n'
                           'terrain:\n  ros__parameters:\n    speed_kmhh: 40.0\n')
    with LoggedProcess([BIN / 'terrain_node', '--ros-args', '--params-file', path,
                        '-p', 'start_delay_s:=60.0', '-p', 'min_subscribers:=1'],
                       env=ENV) as terrain:
        # the finding of the last key is the last warning of the check
        typo = _warnings(terrain, r'\[WARN\].*speed_kmhh', 'speed_kmhh')
        assert len(typo) == 1, terrain.text
        assert (f"{path}: /terrain: 'speed_kmhh' is no parameter of terrain (did you mean "
                "'speed_kmh'?); ignored") in typo[0]
        [unknown] = _warnings(terrain, 'no_such_key', 'no_such_key')
        assert f"{path}: /**: 'no_such_key' is no parameter of any node of the graph" in unknown
        _stop(terrain)


def test_strict_parameters_refuse_a_key_of_no_node_in_one_line(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    no_such_key: 1\n'
                           '    strict_parameters: true\n')
    with LoggedProcess([BIN / 'dynamics_node', '--ros-args', '--params-file', path],
                       env=ENV) as dynamics:
        assert dynamics.wait(90.0) == 2, dynamics.text
        lines = dynamics.stderr.strip().splitlines()
        assert len(lines) == 1, dynamics.text
        assert lines[0].startswith(f"dynamics_node: error: {path}: /**: 'no_such_key' is no "
                                   'parameter of any node of the graph'), lines[0]
        assert 'strict_parameters' in lines[0] and 'Traceback' not in dynamics.text


def test_another_nodes_key_of_the_wrong_type_is_a_warning_and_of_its_type_fine(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    speed_kmh: fast\n'
                           '    gap_factor: 2.0\n    strict_parameters: false\n'
                           '/recorder:\n  ros__parameters:\n    topcs: [/a]\n')
    with LoggedProcess([BIN / 'recorder_node', '--ros-args', '--params-file', path,
                        '-p', f'bag_path:={tmp_path / "bag"}'], env=ENV) as recorder:
        started = r'\[recorder\]: recording /'       # spinning: after the check
        [wrong] = _warnings(recorder, started, 'speed_kmh')
        assert f"{path}: /**: 'speed_kmh' is string, but terrain takes double" in wrong
        [typo] = _warnings(recorder, started, 'topcs')
        assert "'topcs' is no parameter of recorder (did you mean 'topics'?)" in typo
        assert not _warnings(recorder, started, 'gap_factor')     # the dynamics node's, fine
        _stop(recorder)


def test_strict_parameters_with_a_sound_shared_file_start(tmp_path):
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    speed_kmh: 30.0\n'
                           '    gap_factor: 2.0\n    use_sim_time: false\n')
    with LoggedProcess([BIN / 'recorder_node', '--ros-args', '--params-file', path,
                        '-p', 'strict_parameters:=true', '-p',
                        f'bag_path:={tmp_path / "bag"}'], env=ENV) as recorder:
        assert not _warnings(recorder, r'\[recorder\]: recording /', '; ignored')
        _stop(recorder)


def test_a_typo_given_with_p_is_refused_under_strict_parameters():
    with LoggedProcess([BIN / 'terrain_node', '--ros-args', '-p', 'speed_kmhh:=40.0',
                        '-p', 'strict_parameters:=true'], env=ENV) as terrain:
        assert terrain.wait(90.0) == 2, terrain.text
        lines = terrain.stderr.strip().splitlines()
        assert lines == ["terrain_node: error: -p speed_kmhh: 'speed_kmhh' is no parameter of "
                         "terrain (did you mean 'speed_kmh'?) (strict_parameters is set: start "
                         'parameters that no node takes are refused)'], terrain.text


@pytest.mark.parametrize('executable', ['terrain_node', 'dynamics_node', 'recorder_node',
                                        'daq_replay_node', 'seat_optimiser_node', 'live_view'])
def test_every_executable_checks_its_start_parameters(tmp_path, executable):
    """One mechanism, in the runner: every node of the graph refuses a key of no node."""
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    with BagWriter(tmp_path / 'daq') as writer:
        writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
        writer.write('/daq/seat/imu', 10**9, imu_bytes(10**9, 0.1, 'crew_seat'))
    needs = {'recorder_node': [f'bag_path:={tmp_path / "rec"}'],
             'daq_replay_node': [f'bag_path:={writer.path}'], 'live_view': ['port:=0']}
    path = _file(tmp_path, '/**:\n  ros__parameters:\n    no_such_key: 1\n')
    rules = [w for rule in needs.get(executable, []) for w in ('-p', rule)]
    with LoggedProcess([BIN / executable, '--ros-args', '--params-file', path, *rules,
                        '-p', 'strict_parameters:=true'], env=ENV) as node:
        assert node.wait(90.0) == 2, node.text
        lines = node.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(
            f"{executable}: error: {path}: /**: 'no_such_key' is no parameter"), node.text
    assert not (tmp_path / 'rec').exists()        # refused before the recorder made its bag
