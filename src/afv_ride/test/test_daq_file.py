"""ASCII/CSV recording reader: layouts, units and every malformed input it must name."""
from __future__ import annotations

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
    f = _write(tmp_path / 'short.csv', ['0.0,1.0', '0.001', '0.002,1.0'])
    err = _scan_error(f, time_column=True)
    assert err.line == 2 and '1 fields, expected 2' in str(err)
    f = _write(tmp_path / 'late_header.txt', ['1.0', '2.0', 'END OF DATA'])
    assert _scan_error(f, sample_rate_hz=10.0).line == 3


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


def test_clipping_is_reported_by_the_importer_and_kept_in_the_data(tmp_path):
    x = np.sin(2 * np.pi * 10 * np.arange(20_000) / 10_000.0)
    x = np.clip(x, -0.8, 0.8)    # flat tops at +-0.8, the largest |value|
    f = _write(tmp_path / 'clip.txt', [repr(float(v)) for v in x])
    with pytest.warns(DaqWarning, match=r'clip.txt, line \d+: clipped samples'):
        report = import_recording(f, tmp_path / 'bag', ImportOptions(
            sample_rate_hz=10_000.0, recording_start_ns=0, progress=False))
    assert report.sample_count == len(x) and len(report.warnings) == 1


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
