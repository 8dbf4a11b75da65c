"""An interrupted `afv-ride daq import` says so and leaves a bag marked `interrupted`.

The signal tests run the installed command on a large generated file, wait for evidence
that messages are being written (the bag's .mcap growing past two chunks, with a
deadline), send SIGINT or SIGTERM, and check the bag with the mcap library's reader (a
second implementation, not the rosbags code that wrote it). Replay, compare and
``ride --compare-with`` must refuse the bag unless told ``--accept-partial``.
"""
from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from afv_data.bags import BagWriter, read_custom_data, recover_bag
from afv_data.bags.messages import imu_bytes
from afv_data.daq import importer
from mcap.reader import make_reader

from afv_ride.cli.main import main

RATE_HZ = 1000.0
LINES = 400_000              # 400 s at 1 kHz: minutes of writing; the test stops it early
CHUNK_BYTES = importer.CHUNK_BYTES   # the import's chunk size: the .mcap grows by this much
DEADLINE_S = 180.0           # for evidence on a loaded machine (never a fixed sleep)


@pytest.fixture(scope='module')
def large_file(tmp_path_factory):
    path = tmp_path_factory.mktemp('daq') / 'large.txt'
    x = 0.5 * np.sin(2 * np.pi * 5.0 * np.arange(LINES) / RATE_HZ)
    np.savetxt(path, x, fmt='%.9g', header='seat accelerometer, g', comments='# ')
    return path


def _afv_ride() -> list[str]:
    script = Path(sys.executable).with_name('afv-ride')
    return [str(script)] if script.exists() else [sys.executable, '-m', 'afv_ride.cli.main']


def _mcap_messages(bag: Path) -> list[int]:
    """Log times of every message, read by the mcap library (not rosbags)."""
    [mcap] = bag.glob('*.mcap')
    with mcap.open('rb') as f:
        return [message.log_time for _, _, message in make_reader(f).iter_messages()]


def _interrupt_import(large_file: Path, bag: Path, sig: int):
    """Start the import, wait until it is writing messages, send ``sig``; (rc, stderr)."""
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    proc = subprocess.Popen(
        _afv_ride() + ['daq', 'import', str(large_file), '--out', str(bag),
                       '--sample-rate-hz', '1000', '--units', 'g', '--start-time-ns', '0',
                       '--no-progress'],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        mcap = bag / f'{bag.name}.mcap'
        deadline = time.monotonic() + DEADLINE_S
        while not (mcap.exists() and mcap.stat().st_size > 2 * CHUNK_BYTES):
            assert proc.poll() is None, f'import ended before the signal: {proc.communicate()}'
            assert time.monotonic() < deadline, 'no messages written within the deadline'
            time.sleep(0.02)                     # polling for the evidence, not a wait-then-count
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=DEADLINE_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    return proc.returncode, out, err


@pytest.mark.parametrize('sig, code', [(signal.SIGINT, 130), (signal.SIGTERM, 130)])
def test_signal_during_import_leaves_a_bag_marked_interrupted(large_file, tmp_path, sig, code,
                                                              capsys):
    bag = tmp_path / 'partial'
    rc, out, err = _interrupt_import(large_file, bag, sig)
    assert rc == code, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and 'Traceback' not in err, err
    match = re.fullmatch(
        rf'afv-ride daq import: import of {re.escape(str(large_file))} interrupted by '
        rf'{sig.name}: (\d+) of {LINES} samples written to {re.escape(str(bag))}, marked '
        r'completeness: interrupted; remove it and import again .* --accept-partial .*',
        lines[0])
    assert match, lines[0]
    # the true count: the messages that are in the bag, counted by a second reader
    stamps = _mcap_messages(bag)
    written = len(stamps)
    assert 0 < written < LINES and int(match.group(1)) == written
    # ... and they are the first `written` samples, none skipped (1 ms apart from 0)
    np.testing.assert_array_equal(stamps, np.arange(written) * 1_000_000)
    custom = read_custom_data(bag)
    assert custom['completeness'] == 'interrupted' and custom['interrupted_by'] == sig.name
    assert custom['samples_written'] == str(written)
    assert custom['samples_expected'] == str(LINES)
    assert custom['source_sample_count'] == str(LINES)
    # `daq recover` reports it as interrupted with its counts, never as complete
    assert main(['daq', 'recover', str(bag), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['already_complete'] is False and report['completeness'] == 'interrupted'
    assert report['samples_written'] == written and report['samples_expected'] == LINES
    assert main(['daq', 'recover', str(bag)]) == 0
    text = capsys.readouterr().out
    assert f'interrupted import ({written} of {LINES} samples' in text and 'complete (' not in text
    if sig == signal.SIGINT:
        _replay_and_compare_refuse_then_accept(bag, stamps, capsys)


def _one_error_line(err: str) -> str:
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


def _replay_and_compare_refuse_then_accept(bag: Path, stamps: list[int], capsys) -> None:
    written = len(stamps)
    refusal = (f'bag {bag} is an interrupted import ({written} of {LINES} samples, stopped by '
               'SIGINT); pass --accept-partial to use it anyway')
    assert main(['compare', str(bag), str(bag)]) == 2
    assert _one_error_line(capsys.readouterr().err) == f'afv-ride compare: error: {refusal}'
    # the replay needs ROS 2 (its node's messages) even to refuse: from here on, not on 3.12
    pytest.importorskip('rclpy', reason='daq replay needs ROS 2')
    # refused, before ROS starts
    assert main(['daq', 'replay', str(bag), '--fast']) == 2
    assert _one_error_line(capsys.readouterr().err) == f'afv-ride daq: error: {refusal}'
    # accepted when asked: replay the last 20 messages (the start offset keeps it short)
    offset_ns = stamps[-20] - stamps[0]
    assert main(['daq', 'replay', str(bag), '--fast', '--json', '--accept-partial',
                 '--start-offset-s', f'{offset_ns * 1e-9:.9f}']) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['published'] == 20
    assert 'warning: ' + refusal.split(';')[0] in captured.err
    assert main(['compare', str(bag), str(bag), '--json', '--accept-partial']) == 0
    captured = capsys.readouterr()
    payload = json.loads(captured.out)
    assert payload['a']['sample_count'] == written
    assert payload['partial_sources'] == [refusal.split(';')[0]] * 2


def test_ride_compare_with_refuses_a_partial_recording_before_the_graph(tmp_path, capsys):
    from afv_data.daq import ImportInterrupted, ImportOptions, import_recording
    src = tmp_path / 'rec.txt'
    np.savetxt(src, 0.5 * np.sin(2 * np.pi * 5.0 * np.arange(5000) / RATE_HZ), fmt='%.9g')
    bag = tmp_path / 'partial'
    with pytest.raises(ImportInterrupted):
        import_recording(src, bag, ImportOptions(sample_rate_hz=RATE_HZ, progress=False),
                         should_stop=lambda n: signal.SIGINT if n >= 700 else None)
    assert main(['ride', '--duration-s', '1', '--compare-with', str(bag),
                 '--record', str(tmp_path / 'ride')]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == (f'afv-ride ride: error: bag {bag} is an interrupted import (700 of 5000 '
                    'samples, stopped by SIGINT); pass --accept-partial to use it anyway')
    assert not (tmp_path / 'ride').exists()


def test_stop_between_messages_gives_exact_counts(tmp_path):
    """The library path, stopped at a known message: the bag holds exactly those."""
    from afv_data.daq import ImportInterrupted, ImportOptions, import_recording
    src = tmp_path / 'rec.txt'
    np.savetxt(src, np.sin(np.arange(3000) * 0.01), fmt='%.9g')
    options = ImportOptions(sample_rate_hz=RATE_HZ, progress=False, recording_start_ns=0)
    with pytest.raises(ImportInterrupted) as info:
        import_recording(src, tmp_path / 'bag', options,
                         should_stop=lambda n: signal.SIGTERM if n >= 1234 else None)
    report = info.value.report
    assert report.published_count == 1234 and report.samples_expected == 3000
    assert report.completeness == 'interrupted' and report.interrupted_by == 'SIGTERM'
    assert len(_mcap_messages(tmp_path / 'bag')) == 1234
    # a stop while the file is still being checked: no bag at all
    with pytest.raises(ImportInterrupted, match='while the file was being checked; no bag'):
        import_recording(src, tmp_path / 'none', options, should_stop=lambda n: signal.SIGINT)
    assert not (tmp_path / 'none').exists()
    # not stopped: complete, and it says so
    report = import_recording(src, tmp_path / 'whole', options)
    custom = read_custom_data(tmp_path / 'whole')
    assert custom['completeness'] == 'complete' and report.completeness == 'complete'
    assert custom['samples_written'] == custom['samples_expected'] == '3000'
    assert len(_mcap_messages(tmp_path / 'whole')) == 3000


def test_a_killed_import_recovers_as_unfinished(tmp_path, capsys):
    """SIGKILL leaves no chance to mark the bag; the mark written first says 'unfinished'."""
    from afv_data.bags import BagIncompleteError, require_complete
    bag = tmp_path / 'killed'
    writer = BagWriter(bag, custom_data={'importer': 'afv_data.daq.importer',
                                         'topic': '/daq/seat/imu', 'completeness': 'unfinished',
                                         'samples_expected': '5000', 'samples_written': ''})
    writer.add_topic('/daq/seat/imu', 'sensor_msgs/msg/Imu')
    for i in range(600):
        writer.write('/daq/seat/imu', i * 1_000_000, imu_bytes(i * 1_000_000, 0.1, 'crew_seat'))
    writer.flush()              # what the chunks on disk hold when the process dies; no close
    recovered = recover_bag(bag).message_count
    assert recovered == len(_mcap_messages(bag)) == 600
    with pytest.raises(BagIncompleteError, match=r'unfinished import \(its writer stopped '
                                                 r'before the end; 600 of 5000 samples\)'):
        require_complete(bag)
    assert require_complete(bag, accept_partial=True).samples_written == 600
    assert main(['daq', 'recover', str(bag), '--json']) == 0
    report = json.loads(capsys.readouterr().out)
    assert report['completeness'] == 'unfinished' and report['already_complete'] is False


def test_bags_without_a_mark_are_complete(tmp_path):
    from afv_data.bags import require_complete
    with BagWriter(tmp_path / 'plain') as writer:
        writer.add_topic('/x', 'std_msgs/msg/String')
    assert require_complete(tmp_path / 'plain').complete
    assert require_complete(tmp_path / 'no_such_bag') is None      # the reader says why
    text = tmp_path / 'signal.csv'
    text.write_text('0.0,1.0\n')
    assert require_complete(text) is None                           # compare's text files


def test_replay_node_refuses_a_partial_bag_unless_accept_partial(tmp_path):
    from afv_data.daq import ImportInterrupted, ImportOptions, import_recording
    from rclpy.parameter import Parameter

    from afv_interfaces.testing import executor_with, ros_context, spin_until
    from afv_ride.nodes.daq_replay_node import DaqReplayNode
    src = tmp_path / 'rec.txt'
    np.savetxt(src, np.sin(np.arange(2000) * 0.01), fmt='%.9g')
    bag = tmp_path / 'partial'
    with pytest.raises(ImportInterrupted):
        import_recording(src, bag, ImportOptions(sample_rate_hz=RATE_HZ, progress=False),
                         should_stop=lambda n: signal.SIGINT if n >= 30 else None)
    from afv_data.bags import BagError
    with ros_context() as ctx:
        with pytest.raises(BagError) as refused:      # at start: one line, exit 2
            DaqReplayNode(context=ctx, parameter_overrides=[
                Parameter('bag_path', value=str(bag)), Parameter('fast', value=True)])
        assert str(refused.value) == (
            f'bag {bag} is an interrupted import (30 of 2000 samples, stopped by SIGINT); '
            'set accept_partial:=true to use it anyway')
        accepted = DaqReplayNode(context=ctx, parameter_overrides=[
            Parameter('bag_path', value=str(bag)), Parameter('fast', value=True),
            Parameter('accept_partial', value=True)])
        with executor_with(ctx, accepted) as ex:
            assert accepted.error is None
            assert spin_until(ex, lambda: accepted.done, timeout=30.0)
            assert accepted.error is None and accepted.published == 30
