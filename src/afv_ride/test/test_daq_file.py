"""ASCII/CSV recording reader: layouts, units and every malformed input it must name."""
from __future__ import annotations

import json
import re
import warnings

import numpy as np
import pytest

from afv_ride.daq import (STANDARD_GRAVITY, DaqError, DaqFileError, DaqWarning, ImportOptions,
                          import_recording, scale_to_si)
from afv_ride.daq.ascii_file import detect_layout, read_file, scan_file


def _write(path, lines):
    path.write_text('\n'.join(lines) + '\n')
    return path


@pytest.mark.parametrize('separator', [',', ';', ' ', '\t', '  '])
def test_time_and_value_columns_any_separator(tmp_path, separator):
    t = np.arange(50) / 1000.0
    x = np.sin(2 * np.pi * 7 * t)
    lines = ['# DAQ export', 'time [s]; accel [g]'] + [f'{float(a)!r}{separator}{float(b)!r}' for a, b in zip(t, x)]
    f = _write(tmp_path / 'rec.csv', lines)
    scan, tt, xx = read_file(f, time_column=True)
    assert scan.layout.header_lines == 2
    assert scan.layout.first_data_line == 3
    np.testing.assert_array_equal(tt, t)       # byte-for-byte: repr round-trips floats
    np.testing.assert_array_equal(xx, x)
    assert scan.sample_rate_hz == pytest.approx(1000.0, rel=1e-12)


def test_one_column_with_rate_and_blank_lines(tmp_path):
    f = _write(tmp_path / 'rec.txt', ['header', '', '1.5', '-2.25', '', '3.0'])
    scan, t, x = read_file(f, sample_rate_hz=100_000.0)
    np.testing.assert_array_equal(x, [1.5, -2.25, 3.0])
    np.testing.assert_allclose(t, [0.0, 1e-5, 2e-5])
    assert scan.layout.header_lines == 2 and scan.blank_lines == 1
    assert scan.mean == pytest.approx((1.5 - 2.25 + 3.0) / 3)


def test_units():
    assert scale_to_si('g') == 9.80665 == STANDARD_GRAVITY
    assert scale_to_si('m/s2') == 1.0
    # 100 mV/g sensor: 0.5 V = 5 g
    assert scale_to_si('V', 100.0) * 0.5 == pytest.approx(5 * 9.80665, rel=1e-15)
    with pytest.raises(DaqError, match='sensitivity'):
        scale_to_si('V')
    with pytest.raises(DaqError, match='sensitivity_mv_per_g.*-3'):
        scale_to_si('V', -3.0)
    with pytest.raises(DaqError, match="'furlong'"):
        scale_to_si('furlong')


def _scan_error(f, **kwargs):
    with pytest.raises(DaqFileError) as info:
        scan_file(f, **kwargs)
    return info.value


def test_non_finite_value_names_file_line_value(tmp_path):
    f = _write(tmp_path / 'nan.txt', ['h', '1.0', '2.0', 'nan', '3.0'])
    err = _scan_error(f, sample_rate_hz=1000.0)
    assert err.line == 4 and 'nan.txt' in str(err) and 'non-finite' in str(err)
    assert re.search(r'line 4: column 1: non-finite value nan', str(err))
    f = _write(tmp_path / 'inf.csv', ['0.0,1.0', '0.001,inf'])
    assert _scan_error(f, time_column=True).line == 2


def test_unparsable_and_wrong_field_count(tmp_path):
    f = _write(tmp_path / 'bad.csv', ['t,a', '0.0,1.0', '0.001,1.x', '0.002,1.0'])
    err = _scan_error(f, time_column=True)
    assert err.line == 3 and "'1.x' is not a number" in str(err)
    f = _write(tmp_path / 'short.csv', ['0.0,1.0', '0.001,1.0', '0.002', '0.003,1.0'])
    err = _scan_error(f, time_column=True)
    assert err.line == 3 and '1 fields, expected 2' in str(err)
    f = _write(tmp_path / 'late_header.txt', ['1.0', '2.0', 'END OF DATA'])
    assert _scan_error(f, sample_rate_hz=10.0).line == 3
    # words that start like numbers, once data has started, are errors naming line and value
    f = _write(tmp_path / 'late_info.txt', ['Info: channel 1', '1.0', '2.0', 'Info:', '3.0'])
    err = _scan_error(f, sample_rate_hz=10.0)
    assert err.line == 4 and "late_info.txt, line 4: column 1: 'Info:' is not a number" in str(err)


DATA_2 = [(0.0, 1.5), (0.001, -2.0), (0.002, 0.25), (0.003, 0.125)]


@pytest.mark.parametrize('header', [
    'Info: channel 1', 'Inf = overload marker', 'Infinity norm 2', 'INF.', 'inf:',
    '2024-01-01 12:00 recorded', '2024-01-01,12:00,recorded', '12:00:00 start',
    'NaN values: none', 'nan handling; interpolated', '1st channel: seat', '-- end of header --'])
@pytest.mark.parametrize('separator', [',', ' '])
def test_header_lines_that_only_start_like_numbers(tmp_path, header, separator):
    lines = ['# export', header] + [f'{t!r}{separator}{a!r}' for t, a in DATA_2]
    f = _write(tmp_path / 'rec.csv', lines)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        scan, t, x = read_file(f, time_column=True)
    assert scan.layout.header_lines == 2 and scan.layout.first_data_line == 3
    assert scan.layout.columns == 2 and scan.warnings == []
    np.testing.assert_array_equal(t, [d[0] for d in DATA_2])
    np.testing.assert_array_equal(x, [d[1] for d in DATA_2])
    # one-column data after the same header
    f = _write(tmp_path / 'one.txt', [header, '0.5', '-0.5', '0.75'])
    scan, _, x = read_file(f, sample_rate_hz=1000.0)
    assert scan.layout.header_lines == 1 and scan.warnings == []
    np.testing.assert_array_equal(x, [0.5, -0.5, 0.75])


@pytest.mark.parametrize('number_line', ['100000', '  100000  ', '1e5', 'NaN', '-inf'])
@pytest.mark.parametrize('separator', [',', ';', ' ', '\t'])
def test_lone_number_before_two_columns_is_a_header(tmp_path, number_line, separator):
    """A line of numbers followed by a line of another shape is a header line (with a warning)."""
    lines = ['sample rate', number_line] + [f'{t!r}{separator}{a!r}' for t, a in DATA_2]
    f = _write(tmp_path / 'rate.csv', lines)
    scan, t, x = read_file(f, time_column=True)
    assert scan.layout.header_lines == 2 and scan.layout.first_data_line == 3
    assert scan.layout.numeric_header_lines == (2,)
    np.testing.assert_array_equal(x, [d[1] for d in DATA_2])
    assert scan.sample_count == 4
    [warning] = scan.warnings
    assert warning.line == 2 and 'rate.csv, line 2: 1 header line(s) parse as numbers' in str(warning)


def test_numeric_header_decisions(tmp_path):
    # a truncated first sample is taken as header too (with the line before it): a warning says so
    f = _write(tmp_path / 'trunc.csv', ['t,a', '0.0,1.0', '0.001', '0.002,1.0', '0.003,1.0'])
    scan = scan_file(f, time_column=True)
    assert scan.layout.first_data_line == 4 and scan.sample_count == 2
    assert scan.layout.numeric_header_lines == (2, 3)
    assert 'lines 2, 3' in str(scan.warnings[0]) and 'from line 4' in str(scan.warnings[0])
    # the documented limit: two numeric header lines of one shape are data
    f = _write(tmp_path / 'two.csv', ['100000', '2', '0.0,1.0', '0.001,1.0'])
    err = _scan_error(f, sample_rate_hz=1000.0)
    assert err.line == 3 and "'0.0,1.0' is not a number" in str(err)
    # a one-line record is data
    f = _write(tmp_path / 'single.txt', ['Info', '', '2.5', ''])
    scan, _, x = read_file(f, sample_rate_hz=1000.0)
    assert scan.layout.first_data_line == 3 and x.tolist() == [2.5] and scan.blank_lines == 1


def test_nan_in_data_is_an_error_not_a_header(tmp_path):
    # NaN as a header word is a header; nan as a value (even the first one) is the non-finite error
    f = _write(tmp_path / 'a.txt', ['NaN values: none', '1.0', 'nan', '2.0'])
    err = _scan_error(f, sample_rate_hz=1000.0)
    assert err.line == 3 and re.search(r'a.txt, line 3: column 1: non-finite value nan', str(err))
    f = _write(tmp_path / 'b.txt', ['NaN values: none', 'nan', '1.0', '2.0'])
    assert re.search(r'line 2: column 1: non-finite value nan', str(_scan_error(f, sample_rate_hz=1e3)))
    f = _write(tmp_path / 'c.csv', ['Info', '0.0,NaN', '0.001,1.0'])
    assert re.search(r'line 2: column 2: non-finite value NaN', str(_scan_error(f, time_column=True)))
    f = _write(tmp_path / 'd.csv', ['0.0,1.0', '0.001,Inf'])
    assert re.search(r'line 2: column 2: non-finite value Inf', str(_scan_error(f, time_column=True)))


def test_time_not_strictly_increasing(tmp_path):
    f = _write(tmp_path / 'back.csv', ['0.000,1', '0.001,1', '0.002,1', '0.002,1', '0.004,1'])
    err = _scan_error(f, time_column=True)
    assert err.line == 4 and 'strictly' in str(err) and '0.002' in str(err)
    # across a block boundary too
    lines = [f'{i / 1000!r},0.5' for i in range(20)]
    lines[13] = lines[12]
    f = _write(tmp_path / 'back_blocks.csv', lines)
    assert _scan_error(f, time_column=True, block_lines=7).line == 14


def test_irregular_sampling(tmp_path):
    t = list(np.arange(100) / 1000.0)
    t[60] += 0.0002        # 20 % jitter on the interval before line 61 (and after it)
    f = _write(tmp_path / 'jitter.csv', [f'{float(a)!r},0.1' for a in t])
    err = _scan_error(f, time_column=True, jitter_tolerance=0.05)
    assert err.line == 61 and 'irregular sampling' in str(err)
    scan_file(f, time_column=True, jitter_tolerance=0.5)   # within a looser tolerance


def test_clipped_samples_warning(tmp_path):
    x = list(np.sin(np.arange(200) * 0.1) * 0.9)
    x[50:62] = [1.0] * 12        # flat top at the largest |value|, lines 51..62
    x[120:135] = [0.3] * 15      # a flat run not at the maximum: not clipping
    f = _write(tmp_path / 'clip.txt', [repr(float(v)) for v in x])
    scan = scan_file(f, sample_rate_hz=1000.0, clip_run_length=10, block_lines=55)
    assert len(scan.warnings) == 1
    warning = scan.warnings[0]
    assert isinstance(warning, DaqWarning) and warning.line == 51
    assert 'clipped' in str(warning) and '1.0' in str(warning) and 'clip.txt' in str(warning)
    assert scan.clipped_runs == [(51, 12, 1.0)]
    x[50:62] = list(np.linspace(0.91, 0.99, 12))
    f = _write(tmp_path / 'noclip.txt', [repr(float(v)) for v in x])
    assert scan_file(f, sample_rate_hz=1000.0).warnings == []


def _runs(mask, min_length):
    """(start index, length) of the runs of True in mask that are at least min_length long."""
    runs, start = [], None
    for i, m in enumerate(list(mask) + [False]):
        if m and start is None:
            start = i
        elif not m and start is not None:
            if i - start >= min_length:
                runs.append((start, i - start))
            start = None
    return runs


@pytest.mark.parametrize('block_lines', [37, 100_000])
def test_asymmetric_clipping_reports_both_sides(tmp_path, block_lines):
    t = np.arange(1000) / 1000.0
    raw = 1.4 * np.sin(2 * np.pi * 5 * t) + 0.4 * np.sin(2 * np.pi * 13 * t)   # -1.8 .. 1.8
    x = np.clip(raw, -1.5, 1.2)         # a DAQ range of -1.5 .. +1.2
    f = _write(tmp_path / 'asym.txt', ['# header'] + [repr(float(v)) for v in x])
    scan = scan_file(f, sample_rate_hz=1000.0, clip_run_length=10, block_lines=block_lines)
    # oracle: where the unclipped signal is beyond each limit (line = index + 2: one header line)
    top = [(i + 2, n, 1.2) for i, n in _runs(raw > 1.2, 10)]
    bottom = [(i + 2, n, -1.5) for i, n in _runs(raw < -1.5, 10)]
    assert top and bottom
    assert scan.clipped_runs == sorted(top + bottom)
    assert scan.maximum == 1.2 and scan.minimum == -1.5 and scan.max_abs == 1.5
    high, low = scan.warnings
    assert high.line == top[0][0] and low.line == bottom[0][0]
    assert f'{len(top)} flat run(s)' in str(high) and 'at the maximum 1.2 ' in str(high)
    assert f'first: {top[0][1]} samples' in str(high) and 'asym.txt' in str(high)
    assert f'{len(bottom)} flat run(s)' in str(low) and 'at the minimum -1.5 ' in str(low)
    assert f'first: {bottom[0][1]} samples' in str(low)


def test_one_sided_clipping_below_the_largest_value(tmp_path):
    t = np.arange(1000) / 1000.0
    raw = 1.4 * np.sin(2 * np.pi * 5 * t) + 0.4 * np.sin(2 * np.pi * 13 * t)
    x = np.minimum(raw, 1.2)            # clipped at +1.2 only; the signal reaches -1.8 unclipped
    f = _write(tmp_path / 'top.txt', [repr(float(v)) for v in x])
    scan = scan_file(f, sample_rate_hz=1000.0, clip_run_length=10, block_lines=64)
    top = [(i + 1, n, 1.2) for i, n in _runs(raw > 1.2, 10)]
    assert scan.clipped_runs == top and scan.max_abs == float(np.max(np.abs(x))) > 1.2
    [warning] = scan.warnings
    assert warning.line == top[0][0] and 'maximum 1.2' in str(warning)
    # the other way round: clipped at -1.5 only
    f = _write(tmp_path / 'bottom.txt', [repr(float(v)) for v in np.maximum(raw, -1.5)])
    scan = scan_file(f, sample_rate_hz=1000.0, clip_run_length=10, block_lines=64)
    assert scan.clipped_runs == [(i + 1, n, -1.5) for i, n in _runs(raw < -1.5, 10)]
    [warning] = scan.warnings
    assert 'minimum -1.5' in str(warning)


def test_constant_records(tmp_path):
    f = _write(tmp_path / 'zero.txt', ['0.0'] * 30)
    assert scan_file(f, sample_rate_hz=1000.0).warnings == []
    f = _write(tmp_path / 'stuck.txt', ['0.5'] * 30)       # stuck at one value: one run, once
    scan = scan_file(f, sample_rate_hz=1000.0, block_lines=7)
    assert scan.clipped_runs == [(1, 30, 0.5)] and len(scan.warnings) == 1


def test_clipping_is_reported_by_the_importer_and_kept_in_the_data(tmp_path):
    x = np.sin(2 * np.pi * 10 * np.arange(20_000) / 10_000.0)
    x = np.clip(x, -0.8, 0.8)    # flat tops at +-0.8, the largest |value|
    f = _write(tmp_path / 'clip.txt', [repr(float(v)) for v in x])
    with pytest.warns(DaqWarning, match=r'clip.txt, line \d+: clipped samples'):
        report = import_recording(f, tmp_path / 'bag', ImportOptions(
            sample_rate_hz=10_000.0, recording_start_ns=0, progress=False))
    assert report.sample_count == len(x) and len(report.warnings) == 2
    assert 'at the maximum 0.8 ' in report.warnings[0]
    assert 'at the minimum -0.8 ' in report.warnings[1]
    assert json.loads(report.custom_data['warnings']) == report.warnings


def test_implausible_rate_and_missing_rate(tmp_path):
    f = _write(tmp_path / 'one.txt', ['1.0'] * 100)
    with pytest.raises(DaqFileError, match='one.txt.*sample rate'):
        scan_file(f)
    with pytest.raises(DaqFileError, match=r'implausible sample rate 150 Hz.*100 Hz low-pass'):
        import_recording(f, tmp_path / 'b1', ImportOptions(sample_rate_hz=150.0, progress=False))
    with pytest.raises(DaqFileError, match=r'implausible sample rate 5e\+07 Hz'):
        import_recording(f, tmp_path / 'b2', ImportOptions(sample_rate_hz=5e7, progress=False))
    # from a time column: 1 s steps = 1 Hz
    f = _write(tmp_path / 'slow.csv', [f'{i}.0,0.1' for i in range(10)])
    with pytest.raises(DaqFileError, match=r'slow.csv: implausible sample rate 1 Hz'):
        import_recording(f, tmp_path / 'b3', ImportOptions(time_column=True, progress=False))
    assert not (tmp_path / 'b3').exists()


def test_layout_errors(tmp_path):
    with pytest.raises(DaqFileError, match='absent.txt: file does not exist'):
        detect_layout(tmp_path / 'absent.txt')
    f = _write(tmp_path / 'text.txt', ['only', 'words'])
    with pytest.raises(DaqFileError, match='no numeric data line'):
        detect_layout(f)
    f = _write(tmp_path / 'three.csv', ['0,1,2', '1,2,3'])
    with pytest.raises(DaqFileError, match=r'three.csv, line 1: 3 columns'):
        scan_file(f, sample_rate_hz=1000.0)
    f = _write(tmp_path / 'onecol.txt', ['1', '2'])
    with pytest.raises(DaqFileError, match='time_column needs 2 columns'):
        scan_file(f, time_column=True)


def test_nothing_dropped_warning_free_file(tmp_path):
    f = _write(tmp_path / 'ok.txt', [repr(float(v)) for v in np.linspace(-1, 1, 1000)])
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        scan = scan_file(f, sample_rate_hz=1000.0)
    assert scan.sample_count == 1000 and scan.max_abs == 1.0
