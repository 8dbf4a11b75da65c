"""``daq_replay_node`` refuses bad start input like every node: one line, exit 2.

It used to start with a missing bag, log ``[ERROR]`` and exit 1, and to report "bag_path is
empty" for ``-p playback_rate:=badvalue`` (bag_path was declared, and refused, first).
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

EXE = Path(sys.executable).parent / 'daq_replay_node'


def _refusal(*ros_args: str) -> str:
    done = subprocess.run([str(EXE), '--ros-args', *ros_args], capture_output=True,
                          text=True, timeout=90,
                          env=dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST'))
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('daq_replay_node: error: '), done.stderr
    assert '[ERROR]' not in done.stderr and 'Traceback' not in done.stderr
    return lines[0]


@pytest.fixture
def bag(tmp_path):
    from afv_data.bags import BagWriter
    from afv_data.bags.messages import imu_bytes
    with BagWriter(tmp_path / 'daq') as writer:
        writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
        writer.write('/daq/seat/imu', 10**9, imu_bytes(10**9, 0.1, 'crew_seat'))
    return writer.path


def test_a_missing_bag_is_one_line_and_exit_2(tmp_path):
    missing = tmp_path / 'nonexistent'
    line = _refusal('-p', f'bag_path:={missing}')
    assert line == f'daq_replay_node: error: bag {missing} does not exist'


@pytest.mark.parametrize('with_bag', [False, True])
def test_a_bad_playback_rate_is_named_whether_or_not_a_bag_is_given(bag, with_bag):
    line = _refusal('-p', 'playback_rate:=badvalue',
                    *(['-p', f'bag_path:={bag}'] if with_bag else []))
    assert 'playback_rate' in line and "'badvalue'" in line and 'bag_path' not in line, line


def test_no_bag_path_says_how_to_give_it():
    line = _refusal()
    assert 'bag_path: not set' in line and '-p bag_path:=BAG' in line, line
