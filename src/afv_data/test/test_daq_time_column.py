"""Which column is time: named by the header, found in the data, or refused (issue 11).

Without ``time_column`` and ``value_column`` the importer takes column 1 of a file of
several columns as time when the last header line names it, or when it increases with a
uniform step over the whole file, and says so (report, bag metadata, CLI stderr). Oracles:
the times and values written into each file, and the first irregular interval computed
here from the written times.
"""
from __future__ import annotations

import numpy as np
import pytest
from afv_data.bags import read_custom_data, read_imu_series
from afv_data.daq import DaqFileError, ImportOptions, import_recording
from afv_data.daq.ascii_file import read_file, scan_file

RATE_HZ = 1000.0
N = 600


def _values(n=N):
    return 0.5 * np.sin(2 * np.pi * 7 * np.arange(n) / RATE_HZ)


def _write(path, header, t, x, separator=','):
    lines = list(header) + [f'{a!r}{separator}{b!r}' for a, b in zip(t.tolist(), x.tolist(),
                                                                      strict=True)]
    path.write_text('\n'.join(lines) + '\n')
    return path


def _import(path, bag, **options):
    options.setdefault('recording_start_ns', 0)
    return import_recording(path, bag, ImportOptions(progress=False, **options))


@pytest.mark.parametrize('header, separator', [
    ('time,accel', ','), ('t,a', ','), ('time_s,acceleration_m_s2', ','),
    ('# time_s acceleration_m_s2', ' '), ('#time;a', ';'), ('Time [s];Accel [g]', ';'),
    ('time (s)\taccel', '\t'), ('"time","accel"', ','), ('TIME_S a', ' '), ('# t  a', ' '),
    ('t_s,a', ','), ('time_sec,a', ','), ('# Time [ s ] , a', ',')])
def test_a_header_that_names_column_1_as_time(tmp_path, header, separator):
    t = 0.25 + np.arange(N) / RATE_HZ
    x = _values()
    src = _write(tmp_path / 'rec.txt', ['# DAQ export, channel 3', header], t, x, separator)
    report = _import(src, tmp_path / 'bag')
    assert report.time_column and report.sample_count == N
    assert report.sample_rate_hz == pytest.approx(RATE_HZ, rel=1e-9)
    # the header rule took it (line 2), not the data rule
    assert report.time_column_note.startswith('column 1 is time [s]: the header (line 2) names')
    custom = read_custom_data(tmp_path / 'bag')
    assert custom['time_column'] == 'detected'
    assert custom['time_column_note'] == report.time_column_note
    stamps, _ = read_imu_series(tmp_path / 'bag', '/daq/seat/imu')
    assert stamps[0] == pytest.approx(0.25, abs=1e-9)          # the time column's start
    _, tt, xx = read_file(src, time_column=None)
    np.testing.assert_array_equal(tt, t)
    np.testing.assert_array_equal(xx, x)


def test_a_named_time_column_is_checked_as_time(tmp_path):
    """Named by the header, column 1 is time: an irregular step is that error, with its line."""
    t = np.arange(N) / RATE_HZ
    t[400] += 0.3e-3                 # the interval before line 403 (index 400, 2 header lines)
    src = _write(tmp_path / 'rec.csv', ['# export', 'time_s,accel'], t, _values())
    with pytest.raises(DaqFileError) as info:
        _import(src, tmp_path / 'bag')
    assert info.value.line == 403 and 'irregular sampling' in str(info.value)
    assert 'say which one' not in str(info.value) and not (tmp_path / 'bag').exists()


@pytest.mark.parametrize('header, unit', [('time_ms,a', 'ms'), ('t [us],a', 'us'),
                                          ('Time (ms);a', 'ms'), ('# time_ns a', 'ns')])
def test_a_time_name_in_other_units_is_refused(tmp_path, header, unit):
    separator = ';' if ';' in header else (' ' if header.startswith('#') else ',')
    src = _write(tmp_path / 'rec.txt', [header], np.arange(N) * 1.0, _values(), separator)
    with pytest.raises(DaqFileError) as info:
        _import(src, tmp_path / 'bag')
    assert info.value.line == 1
    assert f'time in {unit}; the time column must be in seconds' in str(info.value)
    assert '--value-column N --sample-rate-hz HZ' in str(info.value)


@pytest.mark.parametrize('header', ['timestamp,a', 'temperature,a', 'tick,a', 'T1,a', 'ta,a'])
def test_words_that_only_start_like_time_name_nothing(tmp_path, header):
    # uniform: found by the data rule (the note says so); irregular: refused
    src = _write(tmp_path / 'uniform.csv', [header], np.arange(N) / RATE_HZ, _values())
    report = _import(src, tmp_path / 'bag')
    assert 'uniform step' in report.time_column_note and 'header' not in report.time_column_note
    t = np.cumsum(np.random.default_rng(1).uniform(0.5e-3, 1.5e-3, N))
    src = _write(tmp_path / 'irregular.csv', [header], t, _values())
    with pytest.raises(DaqFileError, match='say which one is the acceleration'):
        _import(src, tmp_path / 'bag2')


@pytest.mark.parametrize('block_lines', [64, 100_000])
def test_a_headerless_uniform_first_column_is_time(tmp_path, block_lines):
    rate = 20_000.0
    t = 3.0 + np.arange(4000) / rate
    x = 0.2 * np.sin(2 * np.pi * 11 * t)
    src = _write(tmp_path / 'rec.txt', [], t, x, ' ')
    report = _import(src, tmp_path / 'bag', block_lines=block_lines)
    assert report.sample_rate_hz == pytest.approx(rate, rel=1e-9)
    assert report.time_column_note == ('column 1 is time [s]: strictly increasing with a '
                                       'uniform step of 5e-05 s (20000 Hz) over all 4000 samples')
    assert read_custom_data(tmp_path / 'bag')['time_column'] == 'detected'
    scan = scan_file(src, time_column=None, block_lines=block_lines)
    assert scan.time_column and scan.first_time_s == 3.0 and scan.last_time_s == t[-1]


def _first_irregular_line(t, tolerance=0.01, header_lines=0):
    """Oracle: the line of the first interval beyond the tolerance (1-based)."""
    dt = np.diff(t)
    nominal = np.median(dt[:1000])
    return int(np.flatnonzero(np.abs(dt - nominal) > tolerance * nominal)[0]) + 2 + header_lines


def test_an_increasing_non_uniform_first_column_is_not_time(tmp_path):
    t = np.cumsum(np.random.default_rng(7).uniform(0.9e-3, 1.1e-3, N))   # +-10 % steps
    src = _write(tmp_path / 'rec.csv', ['ch1,ch2'], t, _values())
    with pytest.raises(DaqFileError) as info:
        _import(src, tmp_path / 'bag')
    text = str(info.value)
    assert text.startswith(f'{src}, line 2: 2 columns: say which one is the acceleration '
                           '(value_column) or that the first is time (time_column); column 1 is '
                           f'not a time column (line {_first_irregular_line(t, header_lines=1)}: '
                           'irregular sampling')
    assert not (tmp_path / 'bag').exists()
    # told explicitly, the same column is read as time and refused as such
    with pytest.raises(DaqFileError, match='irregular sampling') as info:
        _import(src, tmp_path / 'bag', time_column=True)
    assert 'say which one' not in str(info.value)


def test_a_second_channel_first_is_not_time(tmp_path):
    x = _values()
    src = _write(tmp_path / 'rec.csv', [], 0.1 * np.cos(np.arange(N) * 0.05), x)
    with pytest.raises(DaqFileError) as info:
        _import(src, tmp_path / 'bag')
    assert 'column 1 is not a time column (line ' in str(info.value)
    assert 'is not after the previous sample' in str(info.value)
    # three columns, a channel first: refused the same way; --value-column with
    # --sample-rate-hz reads it
    src3 = tmp_path / 'three.csv'
    src3.write_text(''.join(f'{a!r},{b!r},{c!r}\n' for a, b, c in zip(
        (-x).tolist(), x.tolist(), (2 * x).tolist(), strict=True)))
    with pytest.raises(DaqFileError, match='3 columns: say which one'):
        _import(src3, tmp_path / 'bag3')
    report = _import(src3, tmp_path / 'bag3', value_column=1, sample_rate_hz=RATE_HZ)
    assert not report.time_column and report.time_column_note is None
    assert read_custom_data(tmp_path / 'bag3')['time_column'] == 'none'


def test_a_uniform_column_with_one_late_gap_is_not_time(tmp_path):
    """The data rule looks at the whole file, not the first block."""
    t = np.arange(3000) / RATE_HZ
    t[2500:] += 0.01                          # 10 samples missing before line 2501
    src = _write(tmp_path / 'rec.csv', [], t, _values(3000))
    with pytest.raises(DaqFileError, match=r'column 1 is not a time column \(line 2501: '
                                           r'irregular sampling'):
        _import(src, tmp_path / 'bag', block_lines=500)


def test_a_uniform_column_at_another_rate_than_given_is_not_time(tmp_path):
    src = _write(tmp_path / 'rec.csv', [], np.arange(N) * 1.0, _values())   # a sample index
    with pytest.raises(DaqFileError, match=r'column 1 is not a time column \(its step gives '
                                           r'1 Hz, not the given sample rate 1000 Hz\)'):
        _import(src, tmp_path / 'bag', sample_rate_hz=RATE_HZ)
    with pytest.raises(DaqFileError, match=r'too few to tell'):
        scan_file(_write(tmp_path / 'two.csv', [], np.arange(2) / RATE_HZ, _values(2)),
                  time_column=None)


def test_explicit_choices_and_one_column_files(tmp_path):
    t = np.arange(N) / RATE_HZ
    src = _write(tmp_path / 'rec.csv', ['time_s,a'], t, _values())
    given = _import(src, tmp_path / 'given', time_column=True)
    assert given.time_column and given.time_column_note is None
    assert read_custom_data(tmp_path / 'given')['time_column'] == 'given'
    one = tmp_path / 'one.txt'
    one.write_text('\n'.join(repr(v) for v in _values().tolist()) + '\n')
    report = _import(one, tmp_path / 'one', sample_rate_hz=RATE_HZ)
    assert not report.time_column and read_custom_data(tmp_path / 'one')['time_column'] == 'none'
    # comma-separated integers (decimal commas?): not guessed as time, refused as before
    commas = tmp_path / 'commas.txt'
    commas.write_text(''.join(f'{i},{5 * (i % 7)}\n' for i in range(N)))
    with pytest.raises(DaqFileError, match='2 columns: say which one.*only comma-separated '
                                           'integers'):
        _import(commas, tmp_path / 'commas', sample_rate_hz=RATE_HZ)
