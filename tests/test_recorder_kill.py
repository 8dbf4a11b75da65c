"""A recorder killed with SIGKILL leaves a bag readable up to its last complete chunk."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from afv_dynamics import names
from afv_ride.bags import BagTruncatedError, read_messages, recover_bag

VENV_BIN = Path(sys.executable).parent


def test_killed_recorder_bag_is_recoverable(tmp_path):
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    bag = tmp_path / 'killed'
    recorder = subprocess.Popen(
        [str(VENV_BIN / 'recorder_node'), '--ros-args', '-p', f'bag_path:={bag}',
         '-p', f'topics:=[{names.WHEEL_INPUTS}]', '-p', 'discovery_period_s:=0.1'],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    terrain = subprocess.Popen(
        [str(VENV_BIN / 'terrain_node'), '--ros-args', '-p', 'duration_s:=30.0',
         '-p', 'mode:=realtime', '-p', 'min_subscribers:=1', '-p', 'start_delay_s:=0.2'],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not any(bag.glob('*.mcap')):
            time.sleep(0.1)
        time.sleep(3.0)       # about 3000 samples, several 64 KiB chunks
        recorder.send_signal(signal.SIGKILL)
        recorder.wait(timeout=10)
    finally:
        terrain.send_signal(signal.SIGINT)
        terrain.wait(timeout=20)
        if recorder.poll() is None:
            recorder.kill()
    try:
        list(read_messages(bag))
        raise AssertionError('a killed bag should need recovery')
    except BagTruncatedError as exc:
        assert str(bag) in str(exc)
    report = recover_bag(bag)
    assert report.message_count > 200       # most of ~3 s at 1 kHz, minus the open chunk
    messages = list(read_messages(bag, [names.WHEEL_INPUTS]))
    assert len(messages) == report.message_count
    stamps = [t for _, _, t, _ in messages]
    assert stamps == sorted(stamps)
