"""Bags written the way ``ros2 bag record`` writes them: read, read_series, recover, compare.

The bags come from :mod:`afv_data.bags.testing` (several files, metadata.yaml versions
4 to 9, /rosout and /parameter_events with their QoS, many messages sharing one
receive time). Every expectation is the generator's own record of what it wrote;
counts and values are checked again with a second reader, the ``mcap`` library with
``mcap-ros2-support`` decoding the CDR, file by file.
"""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from afv_data.bags import (
    BagError,
    BagTruncatedError,
    BagWriter,
    bag_info,
    read_imu_series,
    read_messages,
    read_series,
    recover_bag,
)
from afv_data.bags.messages import IMU_TYPE, imu_bytes
from afv_data.bags.testing import (
    DISCOVERED_DATA_QOS,
    LOG_TYPE,
    METADATA_VERSIONS,
    PARAMETER_EVENT_TYPE,
    PARAMETER_EVENTS_TOPIC,
    ROSOUT_QOS,
    ROSOUT_TOPIC,
    Rosbag2Topic,
    foxy_qos,
    qos_text,
    record_all_bag,
    write_rosbag2_bag,
)
from afv_data.bags.writer import jazzy_typestore
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader
from ruamel.yaml import YAML

from afv_ride.cli.main import main

T0 = 1_700_000_000_000_000_000
IMU_TOPIC = '/vehicle/seat/imu'
IMU = Rosbag2Topic(IMU_TOPIC, IMU_TYPE)


def imu_data(n: int, share: int, z=None):
    """``n`` Imu samples at 1 kHz (header stamps), received in groups of ``share`` that
    share one receive time (a recorder on a coarse clock).
    """
    z = np.arange(n) * 0.01 if z is None else z
    return [(T0 + (i // share) * share * 1_000_000, imu_bytes(T0 + i * 1_000_000, float(z[i]),
                                                               'crew_seat'))
            for i in range(n)]


def bag_order(messages):
    """The bag's order: receive time, equal times in the order they were written."""
    return sorted(messages, key=lambda m: m[1])


def second_reader(bag_dir, files=None):
    """Per topic: count, and the decoded Imu z values in log-time order, via mcap."""
    counts, imu_z = {}, []
    for file in files or sorted(bag_dir.glob('*.mcap')):
        with file.open('rb') as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            for _, channel, _, msg in reader.iter_decoded_messages(log_time_order=True):
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
                if channel.topic == IMU_TOPIC:
                    imu_z.append(msg.linear_acceleration.z)
    return counts, imu_z


# --- reading -------------------------------------------------------------------------------
@pytest.mark.parametrize('split', [None, 700], ids=['one_file', 'split'])
@pytest.mark.parametrize('version', METADATA_VERSIONS)
def test_record_all_bag_is_read_whole_in_order(tmp_path, version, split):
    """`ros2 bag record -a`: /rosout, /parameter_events and the data; every message, in the
    bag's order, counts and times as the files hold them.
    """
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(2000, share=40), version=version,
                         messages_per_file=split)
    assert len(bag.files) == (1 if split is None else 4)
    got = [(topic, t, raw) for topic, _, t, raw in read_messages(bag.path)]
    assert got == bag_order(bag.messages)
    info = bag_info(bag.path)
    assert {t: s.message_count for t, s in info.topics.items()} == bag.counts
    assert info.topics[ROSOUT_TOPIC].msgtype == LOG_TYPE
    assert info.topics[PARAMETER_EVENTS_TOPIC].msgtype == PARAMETER_EVENT_TYPE
    times = [t for _, t, _ in bag.messages]
    assert (info.start_ns, info.end_ns) == (min(times), max(times))
    counts, imu_z = second_reader(bag.path)
    assert counts == bag.counts
    t, z = read_imu_series(bag.path, IMU_TOPIC)
    np.testing.assert_array_equal(z, imu_z)
    np.testing.assert_array_equal(z, np.arange(2000) * 0.01)
    np.testing.assert_allclose(t, (T0 + np.arange(2000) * 1_000_000) * 1e-9, rtol=0, atol=1e-6)


def test_split_bag_with_equal_receive_times_across_files_and_chunks(tmp_path):
    """6074 messages, 25 sharing each receive time, over 7 files of small chunks: the
    groups straddle chunk and file boundaries and all come out, in record order.
    """
    bag = write_rosbag2_bag(
        tmp_path / 'split', [IMU], [(IMU_TOPIC, t, raw) for t, raw in imu_data(6074, 25)],
        messages_per_file=900, chunk_size_bytes=2048)
    assert len(bag.files) == 7
    got = list(read_messages(bag.path))
    assert len(got) == 6074 == bag_info(bag.path).message_count
    assert [raw for *_, raw in got] == [raw for *_, raw in bag.messages]
    stamps_ns = read_series(bag.path, IMU_TOPIC, 'linear_acceleration.z', stamps_ns=True)[0]
    assert np.all(np.diff(stamps_ns) == 1_000_000)      # header stamps: no gap, no repeat
    receive = read_series(bag.path, IMU_TOPIC, 'linear_acceleration.z', stamp='receive',
                          stamps_ns=True)[0]
    assert len(set(receive.tolist())) == -(-6074 // 25)


def test_ten_files_and_more_in_rosbag2_order(tmp_path):
    """Files _0 .. _11: _10 and _11 come after _9 (by their number, not as text)."""
    bag = write_rosbag2_bag(tmp_path / 'many', [IMU],
                            [(IMU_TOPIC, t, raw) for t, raw in imu_data(240, 7)],
                            messages_per_file=20, write_metadata=False)
    assert len(bag.files) == 12
    recover_bag(bag.path)
    listed = YAML(typ='safe').load((bag.path / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']['relative_file_paths']
    assert listed == [f.name for f in bag.files]
    assert [raw for *_, raw in read_messages(bag.path)] == [raw for *_, raw in bag.messages]


def test_reindexed_foxy_bag_qos_text_differs_from_metadata(tmp_path):
    """A Foxy recording whose metadata.yaml a later rosbag2 rebuilt (``ros2 bag reindex``):
    the channels keep Foxy's integer QoS text with its "infinite", metadata.yaml holds
    the normalised version-9 list. rosbag2 matches topics by name; so does this reader
    (rosbags' directory reader matched the QoS too and read 0 messages).
    """
    topics = [Rosbag2Topic(t.name, t.msgtype, t.offered_qos,
                           channel_qos=tuple(foxy_qos(q) for q in t.offered_qos))
              for t in (Rosbag2Topic(ROSOUT_TOPIC, LOG_TYPE, (ROSOUT_QOS,)), IMU)]
    messages = [(IMU_TOPIC, t, raw) for t, raw in imu_data(20, 1)]
    bag = write_rosbag2_bag(tmp_path / 'foxy', topics, messages, version=9,
                            channel_qos_version=4)
    with bag.files[0].open('rb') as f:
        channel = next(c for c in make_reader(f).get_summary().channels.values()
                       if c.topic == IMU_TOPIC)
    assert channel.metadata['offered_qos_profiles'] == qos_text([foxy_qos(DISCOVERED_DATA_QOS)],
                                                                4)
    assert 'sec: 2147483647' in channel.metadata['offered_qos_profiles']
    assert [raw for *_, raw in read_messages(bag.path)] == [raw for *_, raw in bag.messages]
    assert bag_info(bag.path).topics[IMU_TOPIC].message_count == 20


def test_single_mcap_file_is_a_bag(tmp_path):
    bag = write_rosbag2_bag(tmp_path / 'one', [IMU], [(IMU_TOPIC, t, raw)
                                                      for t, raw in imu_data(50, 5)])
    file = bag.files[0]
    info = bag_info(file)
    assert info.topics[IMU_TOPIC].message_count == 50 and info.metadata_version is None
    assert [raw for *_, raw in read_messages(file)] == [raw for *_, raw in bag.messages]


def test_metadata_count_that_the_files_do_not_hold_is_refused(tmp_path):
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(40, 4), messages_per_file=20)
    meta = bag.path / 'metadata.yaml'
    text = meta.read_text()
    meta.write_text(text.replace(f'message_count: {bag.counts[IMU_TOPIC]}\n',
                                 f'message_count: {bag.counts[IMU_TOPIC] + 3}\n'))
    with pytest.raises(BagError, match=rf'{IMU_TOPIC}: metadata.yaml says 43 messages, the '
                                       r'files hold 40'):
        bag_info(bag.path)


def test_a_file_left_out_of_metadata_is_refused(tmp_path):
    """metadata.yaml that lists fewer files than the bag holds would lose their messages."""
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(60, 4), messages_per_file=25)
    meta = bag.path / 'metadata.yaml'
    meta.write_text(meta.read_text().replace(f'    - {bag.files[-1].name}\n', ''))
    with pytest.raises(BagError) as error:
        list(read_messages(bag.path))
    text = str(error.value)
    assert bag.files[-1].name in text and f'afv-ride daq recover {bag.path}' in text


def test_a_listed_file_missing_is_refused(tmp_path):
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(60, 4), messages_per_file=25)
    bag.files[1].unlink()
    with pytest.raises(BagTruncatedError, match=bag.files[1].name):
        bag_info(bag.path)


def test_a_short_read_is_an_error_not_an_end(tmp_path, monkeypatch):
    """If the storage reader yields fewer messages than the bag holds, the read fails and
    says how many of how many (it used to end quietly).
    """
    from rosbags.rosbag2.storage_mcap import McapReader
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(100, 10), messages_per_file=40)
    real = McapReader.messages

    def drop_second_file(self, *args, **kwargs):
        if self.path.name == bag.files[1].name:
            return iter(())
        return real(self, *args, **kwargs)
    monkeypatch.setattr(McapReader, 'messages', drop_second_file)
    lost = bag.file_counts[1]
    with pytest.raises(BagTruncatedError, match=rf'read {len(bag.messages) - lost} of '
                                                rf'{len(bag.messages)} messages'):
        list(read_messages(bag.path))
    with pytest.raises(BagTruncatedError, match=IMU_TOPIC):
        read_imu_series(bag.path, IMU_TOPIC)


# --- recover: split bags, as ros2 bag reindex ------------------------------------------------
def _metadata(bag_dir):
    return YAML(typ='safe').load((bag_dir / 'metadata.yaml').read_text())[
        'rosbag2_bagfile_information']


def test_recover_rebuilds_metadata_of_a_split_bag(tmp_path, capsys):
    """Several complete .mcap files and no metadata.yaml (`ros2 bag reindex` rebuilds it;
    `daq recover` said "expected exactly one .mcap file").
    """
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(1500, 30), messages_per_file=400,
                         write_metadata=False)
    with pytest.raises(BagTruncatedError, match=f'afv-ride daq recover {bag.path}'):
        bag_info(bag.path)
    assert main(['daq', 'recover', str(bag.path), '--json']) == 0
    payload = json.loads(capsys.readouterr().out)
    assert payload['reindexed'] is True and payload['counts'] == bag.counts
    assert payload['messages'] == len(bag.messages) and payload['damaged_files'] == []
    meta = _metadata(bag.path)
    assert meta['version'] == 9
    assert meta['relative_file_paths'] == [f.name for f in bag.files]
    assert [f['message_count'] for f in meta['files']] == list(bag.file_counts)
    assert {t['topic_metadata']['name']: t['message_count']
            for t in meta['topics_with_message_count']} == bag.counts
    rosout = next(t['topic_metadata'] for t in meta['topics_with_message_count']
                  if t['topic_metadata']['name'] == ROSOUT_TOPIC)
    assert rosout['offered_qos_profiles'][0]['durability'] == 'transient_local'
    assert rosout['offered_qos_profiles'][0]['lifespan'] == {'sec': 10, 'nsec': 0}
    assert rosout['type_description_hash'] == jazzy_typestore().hash_rihs01(LOG_TYPE)
    got = [(topic, t, raw) for topic, _, t, raw in read_messages(bag.path)]
    assert got == bag_order(bag.messages)
    # a second reader: rosbags' own directory reader accepts the rebuilt metadata
    with AnyReader([bag.path], default_typestore=jazzy_typestore()) as reader:
        assert sum(1 for _ in reader.messages()) == len(bag.messages)
    assert second_reader(bag.path)[0] == bag.counts
    # idempotent
    assert main(['daq', 'recover', str(bag.path)]) == 0
    assert 'complete' in capsys.readouterr().out


@pytest.mark.parametrize('stale_metadata', [False, True], ids=['no_metadata', 'stale_metadata'])
def test_recover_a_split_bag_whose_recorder_was_killed(tmp_path, capsys, stale_metadata):
    """The last file ends inside a chunk; metadata.yaml is missing or lists only the files
    before it. Recovered: every message of the complete files and a prefix of the last
    one, at most one chunk lost; the damaged original kept.
    """
    bag = record_all_bag(tmp_path / 'rec', IMU, imu_data(1200, 20), messages_per_file=400,
                         chunk_size_bytes=4096, killed=True,
                         metadata_at_last_split=stale_metadata)
    with pytest.raises(BagError, match=f'afv-ride daq recover {bag.path}'):
        bag_info(bag.path)
    assert main(['daq', 'recover', str(bag.path)]) == 0
    out = capsys.readouterr().out
    assert f'{len(bag.files)} files re-indexed' in out and '.incomplete' in out
    kept = bag.files[-1].with_name(bag.files[-1].name + '.incomplete')
    assert kept.exists()
    got = [(topic, t, raw) for topic, _, t, raw in read_messages(bag.path)]
    complete = sum(bag.file_counts[:-1])
    last = bag.file_messages(len(bag.files) - 1)
    recovered_last = len(got) - complete
    assert got[:complete] == bag_order(bag.messages[:complete])
    assert got[complete:] == bag_order(last[:recovered_last])       # a prefix of the last
    one_chunk = 4096 // min(len(raw) for *_, raw in last) + 1     # messages in a chunk
    assert len(last) - one_chunk <= recovered_last < len(last)
    assert bag_info(bag.path).message_count == len(got)


# --- compare on a rosbag2-written Imu bag ----------------------------------------------------
def test_compare_reads_a_rosbag2_record_all_bag(tmp_path, capsys):
    """A seat signal recorded with `ros2 bag record -a` (split, coarse receive times,
    /rosout beside it) against the same signal in a bag of ours: the gain and delay
    injected into the recorded one are recovered.
    """
    rate, gain, delay = 1000.0, 1.25, 0.0203
    t = np.arange(0, 1.5, 1 / rate)

    def burst(x):
        return np.exp(-((x - 0.75) / 0.2) ** 2) * (np.sin(2 * np.pi * 3.0 * x)
                                                    + 0.4 * np.sin(2 * np.pi * 9.0 * x))
    recorded = record_all_bag(tmp_path / 'recorded', IMU,
                              imu_data(t.size, 25, z=gain * burst(t - delay)),
                              version=8, messages_per_file=500)
    reference = tmp_path / 'reference'
    with BagWriter(reference) as writer:
        writer.add_topic('/dynamics/seat/imu', IMU_TYPE)
        for k, z in enumerate(burst(t)):
            writer.write('/dynamics/seat/imu', k * 1_000_000,
                         imu_bytes(k * 1_000_000, float(z), 'crew_seat'))
    assert main(['compare', str(recorded.path), str(reference), '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['a']['topic'] == IMU_TOPIC
    assert out['lag_s'] == pytest.approx(delay, abs=0.05 / rate)
    assert out['weighted_rms_ratio'] == pytest.approx(gain, rel=1e-3)


def test_copied_bag_without_metadata_is_readable_after_recover(tmp_path):
    """Files copied from a recording machine without metadata.yaml: recover re-indexes
    them; the data are unchanged byte for byte.
    """
    source = record_all_bag(tmp_path / 'src', IMU, imu_data(300, 10), messages_per_file=100)
    copy = tmp_path / 'copy'
    copy.mkdir()
    for f in source.files:
        shutil.copy(f, copy / f.name)
    report = recover_bag(copy)
    assert report.reindexed and report.message_count == len(source.messages)
    assert list(read_messages(copy)) == list(read_messages(source.path))
