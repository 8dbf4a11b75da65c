"""`afv-ride compare` on two small bags written here (known gain and delay)."""
from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from afv_data.bags import BagWriter
from afv_data.bags.messages import IMU_TYPE, imu_bytes

from afv_ride.cli.main import main

RATE = 1000.0
EPOCH_NS = 1_700_000_000_000_000_000


def burst(t):
    envelope = np.exp(-((t - 0.75) / 0.2) ** 2)
    return envelope * (np.sin(2 * np.pi * 3.0 * t) + 0.4 * np.sin(2 * np.pi * 9.0 * t))


def write_bag(path, topics: dict[str, np.ndarray], start_ns: int = 0, custom_data=None):
    with BagWriter(path, custom_data=custom_data) as writer:
        for topic in topics:
            writer.add_topic(topic, IMU_TYPE)
        for topic, values in topics.items():
            for k, z in enumerate(values):
                stamp = start_ns + k * 1_000_000
                writer.write(topic, stamp, imu_bytes(stamp, float(z), 'crew_seat'))
    return path


@pytest.fixture
def bags(tmp_path):
    t = np.arange(0, 1.5, 1 / RATE)
    gain, delay = 1.25, 0.0203
    daq = write_bag(tmp_path / 'daq', {'/daq/seat/imu': gain * burst(t - delay)}, EPOCH_NS)
    sim = write_bag(tmp_path / 'sim', {'/dynamics/seat/imu': burst(t)})
    return daq, sim, gain, delay


def run_json(capsys, *argv):
    assert main(['compare', *map(str, argv), '--json']) == 0
    return json.loads(capsys.readouterr().out)


def test_json_recovers_gain_and_lag(bags, capsys):
    daq, sim, gain, delay = bags
    out = run_json(capsys, daq, sim)
    assert out['a']['topic'] == '/daq/seat/imu' and out['b']['topic'] == '/dynamics/seat/imu'
    assert out['stamp_alignment'] == 'start'
    assert out['lag_s'] == pytest.approx(delay, abs=0.05 / RATE)
    assert out['weighted_rms_ratio'] == pytest.approx(gain, rel=1e-3)
    assert out['correlation'] == pytest.approx(1.0, abs=1e-4)
    swapped = run_json(capsys, sim, daq)
    assert swapped['lag_s'] == pytest.approx(-delay, abs=0.05 / RATE)
    assert swapped['weighted_rms_ratio'] == pytest.approx(1 / gain, rel=1e-3)


def test_no_align_and_max_lag(bags, capsys):
    daq, sim, _, delay = bags
    out = run_json(capsys, daq, sim, '--no-align')
    assert out['aligned'] is False and out['lag_s'] == 0.0 and out['correlation'] < 0.99
    limited = run_json(capsys, daq, sim, '--max-lag-s', 0.01)
    assert limited['lag_at_search_limit'] is True


def test_table_and_png(bags, capsys, tmp_path):
    daq, sim, _, _ = bags
    png = tmp_path / 'fig8.png'
    assert main(['compare', str(daq), str(sim), '--png', str(png)]) == 0
    text = capsys.readouterr().out
    assert 'Wk a_w ratio A/B' in text and 'crest factor' in text and 'VDV' in text
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_topic_choice(tmp_path, capsys):
    t = np.arange(0, 1.5, 1 / RATE)
    two = write_bag(tmp_path / 'two', {'/x/imu': burst(t), '/y/imu': 2 * burst(t)})
    assert main(['compare', str(two), str(two)]) == 2
    assert '/x/imu, /y/imu' in capsys.readouterr().err
    out = run_json(capsys, two, two, '--topic-a', '/y/imu', '--topic-b', '/x/imu')
    assert out['weighted_rms_ratio'] == pytest.approx(2.0, rel=1e-6)
    assert main(['compare', str(two), str(two), '--topic-a', '/none']) == 2
    assert '/none' in capsys.readouterr().err


def test_csv_against_bag(bags, tmp_path, capsys):
    daq, _, gain, delay = bags
    t = np.arange(0, 1.5, 1 / RATE)
    csv = tmp_path / 'sim.csv'
    np.savetxt(csv, np.column_stack([t, burst(t)]), delimiter=',', header='time_s,accel',
               comments='')
    out = run_json(capsys, daq, csv)
    assert out['lag_s'] == pytest.approx(delay, abs=0.05 / RATE)
    assert out['weighted_rms_ratio'] == pytest.approx(gain, rel=1e-3)
    assert main(['compare', str(tmp_path / 'missing.csv'), str(csv)]) == 2
    assert 'missing.csv' in capsys.readouterr().err


def test_stamps_are_one_clock_only_when_the_bags_say_so(tmp_path, capsys):
    """Overlapping stamps 0.3 s apart: one clock within one bag or one graph run (run_id in
    run_metadata), else the first samples are lined up (the lag is then the content's).
    """
    t = np.arange(0, 1.5, 1 / RATE)
    delay, apart_ns = 0.0203, 300_000_000
    same = write_bag(tmp_path / 'same', {'/a/imu': burst(t - delay), '/b/imu': burst(t)})
    out = run_json(capsys, same, same, '--topic-a', '/a/imu', '--topic-b', '/b/imu')
    assert out['stamp_alignment'] == 'absolute' and 'the bag' in out['stamp_reason']
    assert out['lag_s'] == pytest.approx(delay, abs=0.05 / RATE)

    def pair(name, run_a, run_b):
        meta = [None if r is None else {'run_metadata': json.dumps({'run_id': r})}
                for r in (run_a, run_b)]
        return (write_bag(tmp_path / f'{name}_a', {'/daq/seat/imu': burst(t - delay)},
                          EPOCH_NS + apart_ns, meta[0]),
                write_bag(tmp_path / f'{name}_b', {'/daq/seat/imu': burst(t)}, EPOCH_NS,
                          meta[1]))
    one_run = run_json(capsys, *pair('run', 'ride-7', 'ride-7'))
    assert one_run['stamp_alignment'] == 'absolute' and "'ride-7'" in one_run['stamp_reason']
    assert one_run['lag_s'] == pytest.approx(0.3 + delay, abs=0.05 / RATE)
    for name, runs in (('none', (None, None)), ('other', ('ride-7', 'ride-8'))):
        out = run_json(capsys, *pair(name, *runs))
        assert out['stamp_alignment'] == 'start'
        assert out['lag_s'] == pytest.approx(delay, abs=0.05 / RATE)
    told = run_json(capsys, *pair('told', None, None), '--stamps', 'absolute')
    assert told['lag_s'] == pytest.approx(0.3 + delay, abs=0.05 / RATE)


def test_text_output_says_how_sure_the_alignment_is(bags, capsys):
    daq, sim, _, _ = bags
    assert main(['compare', str(daq), str(sim), '--strict']) == 0
    text = capsys.readouterr().out
    assert 'first samples lined up' in text and 'alignment: confident: peak correlation' in text


@pytest.mark.parametrize('kind', ['csv', 'bag'])
def test_a_huge_value_is_refused_in_one_line(tmp_path, capsys, kind):
    """1e160 m/s^2 (squares overflow): one line naming the source and the value, exit 2,
    no numpy warning.
    """
    t = np.arange(0, 1.5, 1 / RATE)
    values = burst(t)
    values[700] = 1e160
    if kind == 'csv':
        huge = tmp_path / 'huge.csv'
        np.savetxt(huge, np.column_stack([t, values]), delimiter=',', header='time_s,accel',
                   comments='')
    else:
        huge = write_bag(tmp_path / 'huge', {'/daq/seat/imu': values})
    normal = write_bag(tmp_path / 'normal', {'/dynamics/seat/imu': burst(t)})
    for argv in ([huge, normal], [normal, huge]):
        with warnings.catch_warnings():
            warnings.simplefilter('error')       # any RuntimeWarning fails the test
            assert main(['compare', *map(str, argv)]) == 2
        captured = capsys.readouterr()
        assert captured.out == ''
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and 'afv-ride compare: error:' in lines[0]
        assert str(huge) in lines[0] and '1e+160' in lines[0] and 't = 0.7 s' in lines[0]


def test_compare_option_defaults_are_the_comparison_s_own():
    import inspect

    from afv_data.compare.comparison import compare_signals

    from afv_ride.cli.main import build_parser
    args = build_parser().parse_args(['compare', 'a.csv', 'b.csv'])
    keywords = inspect.signature(compare_signals).parameters
    assert args.stamps is keywords['stamps'].default
    assert args.weighting is keywords['weighting'].default
    assert args.highpass_order is keywords['highpass_b_order'].default
