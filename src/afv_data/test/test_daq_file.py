"""ASCII/CSV recording reader: layouts, units and every malformed input it must name."""
from __future__ import annotations

import json
import re
import warnings

import numpy as np
import pytest
from afv_data.bags import read_imu_series
from afv_data.daq import (
    STANDARD_GRAVITY,
    DaqError,
    DaqFileError,
    DaqWarning,
    ImportOptions,
    import_recording,
    scale_to_si,
)
from afv_data.daq.ascii_file import detect_layout, read_file, scan_file


def _write(path, lines):
    path.write_text('\n'.join(lines) + '\n')
    return path


@pytest.mark.parametrize('separator', [',', ';', ' ', '\t', '  '])
def test_time_and_value_columns_any_separator(tmp_path, separator):
    t = np.arange(50) / 1000.0
    x = np.sin(2 * np.pi * 7 * t)
    lines = ['# DAQ export', 'time [s]; accel [g]'] + [
        f'{float(a)!r}{separator}{float(b)!r}' for a, b in zip(t, x, strict=True)]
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
    assert warning.line == 2
    assert 'rate.csv, line 2: 1 header line(s) parse as numbers' in str(warning)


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
    assert re.search(r'line 2: column 1: non-finite value nan',
                     str(_scan_error(f, sample_rate_hz=1e3)))
    f = _write(tmp_path / 'c.csv', ['Info', '0.0,NaN', '0.001,1.0'])
    assert re.search(r'line 2: column 2: non-finite value NaN',
                     str(_scan_error(f, time_column=True)))
    f = _write(tmp_path / 'd.csv', ['0.0,1.0', '0.001,Inf'])
    assert re.search(r'line 2: column 2: non-finite value Inf',
                     str(_scan_error(f, time_column=True)))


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


# --- silent cases of issue 8: each one a clear error, a warning or the right result ------------

SINE = [repr(float(v)) for v in 0.5 * np.sin(2 * np.pi * 5 * np.arange(200) / 1000.0)]


@pytest.mark.parametrize('encoding', ['utf-8-sig', 'utf-16'])
def test_byte_order_mark_keeps_the_first_sample(tmp_path, encoding):
    f = tmp_path / 'bom.txt'
    f.write_text('\n'.join(SINE) + '\n', encoding=encoding)      # the BOM, then the 1st sample
    scan, _, x = read_file(f, sample_rate_hz=1000.0)
    assert scan.layout.header_lines == 0 and scan.sample_count == len(SINE)
    np.testing.assert_array_equal(x, [float(v) for v in SINE])
    # two columns with a header line, through the importer
    f = tmp_path / 'bom.csv'
    f.write_text('0.0,1.5\n' + '\n'.join(f'{i / 1000!r},{v}' for i, v in enumerate(SINE[1:], 1)),
                 encoding=encoding)
    report = import_recording(f, tmp_path / f'bag_{encoding}', ImportOptions(
        time_column=True, recording_start_ns=0, progress=False, remove_offset=False))
    assert report.sample_count == len(SINE) and report.header_lines == 0


def _import_error(tmp_path, lines, name='rec.txt', **options):
    f = _write(tmp_path / name, lines)
    options.setdefault('sample_rate_hz', 1000.0)
    options.setdefault('recording_start_ns', 0)
    bag = tmp_path / f'bag_{name}'
    with pytest.raises(DaqFileError) as info:
        import_recording(f, bag, ImportOptions(progress=False, **options))
    assert not bag.exists()             # refused before a bag exists (or the bag removed)
    return info.value


def test_huge_finite_value_is_refused_with_file_line_and_value(tmp_path):
    lines = list(SINE)
    lines[6] = '1e160'                   # line 7
    err = _import_error(tmp_path, lines)
    assert err.line == 7 and "rec.txt, line 7: column 1: '1e160' is beyond any accelerometer" \
        in str(err) and '2e+06 m/s^2' in str(err)
    # in g the limit is 2e6 / g0 = 203943 g: 3e5 g is refused, 1e5 g is a (huge) reading
    lines[6] = '3e5'
    assert "'3e5' is beyond" in str(_import_error(tmp_path, lines, 'g.txt', units='g'))
    lines[6] = '1e5'
    f = _write(tmp_path / 'ok_g.txt', lines)
    import_recording(f, tmp_path / 'ok_g', ImportOptions(sample_rate_hz=1000.0, units='g',
                                                         recording_start_ns=0, progress=False))
    # a declared sensor range (file units) is the limit when given
    lines[6] = '-50.5'
    err = _import_error(tmp_path, lines, 'range.txt', units='g', full_scale=50.0)
    assert err.line == 7 and "'-50.5' is beyond the declared sensor range 50 g" in str(err)
    # only the acceleration column is limited, not time
    t = [f'{1e7 + i / 1000:.3f},{v}' for i, v in enumerate(SINE)]
    t[9] = t[9].split(',')[0] + ',-7e6'
    err = _import_error(tmp_path, t, 'timed.csv', sample_rate_hz=None, time_column=True)
    assert err.line == 10 and "column 2: '-7e6' is beyond" in str(err)


def test_too_few_samples_for_the_filter_names_the_file(tmp_path):
    err = _import_error(tmp_path, SINE[:12], 'short.txt')
    assert str(err).startswith(f'{tmp_path / "short.txt"}: 12 samples are too few for the '
                               'order-4 zero-phase low-pass (it needs at least 16)')


def test_a_long_bad_line_is_quoted_cut_to_80_characters(tmp_path):
    long_line = ','.join(['0.125'] * 1000)                   # 5999 characters, 1000 fields
    err = _import_error(tmp_path, ['0.0,1.0', '0.001,1.0', long_line, '0.003,1.0'], 'long.csv',
                        sample_rate_hz=None, time_column=True)
    assert err.line == 3 and '1000 fields, expected 2' in str(err)
    assert f"{long_line[:80]!r}... ({len(long_line)} characters)" in str(err)
    assert len(str(err)) < 250
    word = 'x' * 500
    err = _import_error(tmp_path, ['1.0', '2.0', word, '3.0'], 'word.txt')
    assert f"column 1: {word[:80]!r}... (500 characters) is not a number" in str(err)


def test_mixed_field_counts_in_one_block_are_not_paired_up(tmp_path):
    # 3 + 1 fields add up to 2 + 2: each line's count is checked, not the block's total
    f = _write(tmp_path / 'mixed.txt', ['0.5 1.0', '0.6 1.5', '0.25 2.0 3.0', '4.0', '0.7 5.0'])
    err = _scan_error(f, sample_rate_hz=1000.0, value_column=1)
    assert err.line == 3 and "3 fields, expected 2 (as on line 1): '0.25 2.0 3.0'" in str(err)


def test_decimal_commas_are_named(tmp_path):
    f = _write(tmp_path / 'de.csv', ['Zeit;Beschleunigung', '0,000;0,25', '0,001;-0,5'])
    with pytest.raises(DaqFileError, match=r'de.csv: no numeric data line.*line 2 has numbers '
                                           r'with decimal commas'):
        detect_layout(f)
    f = _write(tmp_path / 'late.csv', ['0.000;0.25', '0.001;-0.5', '0.002;0,75'])
    err = _scan_error(f, time_column=True)
    assert err.line == 3 and "'0,75' is not a number (a decimal comma?" in str(err)
    # one column of decimal-comma numbers reads as two columns of integers: said so
    f = _write(tmp_path / 'one.txt', ['0,25', '-0,5', '1,75'])
    err = _scan_error(f, sample_rate_hz=1000.0)
    assert 'only comma-separated integers' in str(err) and 'decimal commas' in str(err)
    scan = scan_file(f, sample_rate_hz=1000.0, value_column=1)
    [warning] = scan.warnings
    assert warning.line == 1 and 'decimal commas' in str(warning)


def test_time_column_in_seconds_since_1970(tmp_path):
    t0 = 1_700_000_000.0
    lines = [f'{t0 + i / 1000:.3f},{v}' for i, v in enumerate(SINE)]
    err = _import_error(tmp_path, lines, 'epoch.csv', sample_rate_hz=None, time_column=True,
                        recording_start_ns=None)
    assert err.line == 1 and 'outside ROS 2 time' in str(err) and '--start-time-ns 0' in str(err)
    report = import_recording(_write(tmp_path / 'epoch.csv', lines), tmp_path / 'abs',
                              ImportOptions(time_column=True, recording_start_ns=0,
                                            progress=False))
    t, _ = read_imu_series(report.bag, report.topic)
    assert t[0] == pytest.approx(t0, abs=1e-6) and len(t) == len(SINE)


def test_an_error_while_writing_removes_the_half_written_bag(tmp_path, monkeypatch):
    from afv_data.daq import importer
    real = importer.BagWriter.write_block
    calls = []

    def failing(self, topic, stamps, data, size):      # the disk fills after 50 messages
        real(self, topic, stamps[:50 - len(calls)], data[:(50 - len(calls)) * size], size)
        calls.extend(stamps)
        if len(calls) > 50:
            raise OSError('disk full (injected)')
    monkeypatch.setattr(importer.BagWriter, 'write_block', failing)
    f = _write(tmp_path / 'ok.txt', SINE)
    with pytest.raises(OSError, match='injected'):
        import_recording(f, tmp_path / 'bag', ImportOptions(sample_rate_hz=1000.0,
                                                            progress=False))
    assert len(calls) > 50 and not (tmp_path / 'bag').exists()
